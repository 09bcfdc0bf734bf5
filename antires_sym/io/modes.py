"""Modal models from files: NumPy ``.npz``, UFF dataset 55 (with 15/82 geometry), Nastran OP2 eigenvectors.

:func:`load_modes` reads (format from the extension, or ``format=``) the
modes of a structure into a :class:`~antires_sym.hosts.modal.ModalModel`, the data
of the modal host (``--modes FILE``):

- a **NumPy archive** (``.npz``): ``eigenvalues`` (lambda_r = w_r^2, rad^2/s^2),
  ``shapes`` (n_dof x n_modes, mass-normalised), optional ``labels`` (one
  string per DOF), ``damping`` (modal damping ratios zeta_r),
  ``residual_flexibility`` (n_dof x n_dof, or its diagonal), or
  ``residual_stiffness`` / ``residual_mass`` (per DOF, or matrices), over
  the DOF ``residual_dofs`` (labels) when given, else over every DOF,
  ``modal_mass`` (when the shapes are not mass-normalised), ``units`` (a unit
  system name: SI, US, none) and ``M`` (the mass matrix at these DOF, for the
  orthogonality check of ``antires model --modes``); read safely
  (:func:`~antires_sym.io.npz.read_npz`: headers checked, never unpickled,
  size-limited);
- a **universal file** (``.uff``, ``.unv``): datasets 55 of normal modes
  (analysis type 2, real data; record 7: the frequency in Hz, the modal mass
  and the viscous damping ratio), one per mode, with DOF ``"node:dir"``
  (3 or 6 per node); nodes of dataset 15 and trace lines of dataset 82 are
  kept as the geometry; read with pyuff;
- a **Nastran OP2** (``.op2``): the real eigenvectors (OUGV1, SOL 103) and,
  when present, the generalized masses of the eigenvalue table (LAMA), read
  with pyNastran; DOF ``"grid:component"`` for the components 1-6 that are
  nonzero in some mode (a scalar point is ``"spoint:0"``).

Exactness: ``.npz`` and OP2 hold binary floats, converted exactly (their
binary value) or rounded to ``digits`` significant digits first, as every
reader of the package does.  UFF 55 values are decimal text (``E13.5``):
each is read exactly as the decimal it is (its float's shortest repr, which
is that text).  A UFF mode gives its frequency f_r in Hz, so
lambda_r = (2 pi f_r)^2 is taken correctly rounded to 30 significant digits
(stated in the model's conversion).

Errors (all :class:`~antires_sym.errors.InputError`) name the file and the
culprit: a wrong shape, a missing array, a complex or non-modal dataset, a
special file (a FIFO, a device) instead of a regular one, a file above the
size limit (``--max-megabytes``).

Examples
--------
>>> import os, tempfile
>>> import numpy as np
>>> path = os.path.join(tempfile.mkdtemp(), "modes.npz")
>>> np.savez(path, eigenvalues=[100.0, 400.0], shapes=[[0.5, 0.25], [0.5, -0.25]], labels=["1:3", "2:3"])
>>> m = load_modes(path)
>>> m.n_modes, m.labels, m.eigenvalues
(2, ('1:3', '2:3'), (100, 400))
"""

import math
import os
import stat

from ..errors import FileFormatError, InputError, MissingDataError, UnitError, WorkLimitError
from .matrices import check_digits, megabytes_limit

__all__ = ["load_modes", "MODES_FORMATS", "from_modes_npz", "from_uff55", "from_op2", "write_uff55",
           "modes_format"]

MODES_FORMATS = {"npz": (".npz",), "uff": (".uff", ".unv", ".uf", ".55"), "op2": (".op2",)}
"""Modal-model formats and their extensions."""

NPZ_KEYS = ("eigenvalues", "shapes", "labels", "damping", "residual_flexibility", "residual_stiffness",
            "residual_mass", "residual_dofs", "modal_mass", "units", "M")


def modes_format(path):
    """The format of a modes file from its extension (:data:`MODES_FORMATS`)."""
    ext = os.path.splitext(os.fspath(path))[1].lower()
    for fmt, exts in MODES_FORMATS.items():
        if ext in exts:
            return fmt
    known = ", ".join(e for exts in MODES_FORMATS.values() for e in exts)
    raise InputError(f"{path}: unknown modes format {ext or '(no extension)'!r}; use {known} (or name it: format=)")


def _regular(path, max_megabytes=None):
    """Refuse a missing path, a special file (FIFO, device, directory) and a file above the size limit."""
    try:
        st = os.stat(path)
    except FileNotFoundError:
        raise InputError(f"modes file {path} does not exist") from None
    except OSError as exc:
        raise InputError(f"cannot read {path}: {exc.strerror or exc}") from None
    if not stat.S_ISREG(st.st_mode):
        raise InputError(f"{path} is not a regular file (a directory, FIFO or device): a modes file is read "
                         "from a regular file only")
    limit = megabytes_limit(max_megabytes)
    if st.st_size / 1e6 > limit:
        raise WorkLimitError(f"{path} is {st.st_size / 1e6:.0f} MB, above the limit of {limit} MB (--max-megabytes)")


def load_modes(path, digits=None, *, format=None, max_megabytes=None):
    """The modal model of a file: ``.npz``, UFF 55 or Nastran OP2 (module docstring).

    Parameters
    ----------
    path : str or os.PathLike
    digits : int, optional
        Round binary floats (``.npz``, OP2) to this many significant digits
        before the exact conversion; ``None`` converts each exactly.
    format : {"npz", "uff", "op2"}, optional
        By default from the extension.
    max_megabytes : float, optional
        Refuse files (and ``.npz`` arrays) above this size.

    Returns
    -------
    ModalModel
    """
    check_digits(digits)
    path = os.fspath(path)
    if format is None:
        if not os.path.exists(path):
            raise InputError(f"modes file {path} does not exist")
        format = modes_format(path)
    elif format not in MODES_FORMATS:
        raise InputError(f"unknown modes format {format!r}; choose one of {', '.join(MODES_FORMATS)}")
    _regular(path, max_megabytes)
    if format == "npz":
        return from_modes_npz(path, digits, max_megabytes=max_megabytes)
    if format == "uff":
        return from_uff55(path)
    return from_op2(path, digits)


# -- .npz ------------------------------------------------------------------------------------

def from_modes_npz(path, digits=None, *, max_megabytes=None):
    """A :class:`~antires_sym.hosts.modal.ModalModel` from an ``.npz`` archive (module docstring)."""
    import numpy as np

    from ..hosts.modal import ModalModel
    from ..units import Units
    from .npz import read_npz

    z = read_npz(path, max_megabytes)
    name = os.path.basename(path)
    unknown = sorted(set(z) - set(NPZ_KEYS))
    if unknown:
        raise InputError(f"{name}: unknown array{'s' if len(unknown) > 1 else ''} {', '.join(map(repr, unknown))} "
                         f"(a modes archive has {', '.join(NPZ_KEYS)})")
    for key in ("eigenvalues", "shapes"):
        if key not in z:
            raise MissingDataError(f"{name} has no array {key!r}: a modes archive needs eigenvalues (w_r^2, "
                                   "rad^2/s^2) and shapes (n_dof x n_modes, mass-normalised)")
    lam = np.asarray(z["eigenvalues"])
    if lam.ndim != 1:
        raise InputError(f"{name}: eigenvalues have shape {lam.shape}, expected (n_modes,)")
    if lam.dtype.kind not in "fiu":
        raise InputError(f"{name}: eigenvalues have dtype {lam.dtype}; they are real numbers w_r^2")
    shapes = np.asarray(z["shapes"])
    if shapes.ndim == 1 and len(lam) == 1:
        shapes = shapes.reshape(-1, 1)
    labels = None
    if "labels" in z:
        lab = np.asarray(z["labels"])
        if lab.ndim != 1 or lab.dtype.kind not in "USiu":
            raise InputError(f"{name}: labels must be one string (or number) per DOF, got shape {lab.shape}, "
                             f"dtype {lab.dtype}")
        labels = [str(x) for x in lab]
    units = "none"
    if "units" in z:
        u = np.asarray(z["units"])
        units = str(u.item() if u.ndim == 0 else u[0])
        Units.of(units)  # a named error for an unknown system
    extra = {}
    for key in ("damping", "modal_mass"):
        if key in z:
            v = np.asarray(z[key])
            if v.ndim != 1 or v.dtype.kind not in "fiu":
                raise InputError(f"{name}: {key} must be one real number per mode, got shape {v.shape}, "
                                 f"dtype {v.dtype}")
            extra[key] = [x for x in v]
    for key in ("residual_flexibility", "residual_stiffness", "residual_mass"):
        if key in z:
            extra[key] = z[key]
    if "residual_dofs" in z:
        extra["residual_dofs"] = [str(x) for x in np.asarray(z["residual_dofs"]).ravel()]
    mass = z.get("M")
    return ModalModel(list(lam), shapes, labels=labels, units=units, digits=digits, name=name, mass=mass,
                      **extra)


# -- UFF 55 ----------------------------------------------------------------------------------

def _text_value(v):
    """A UFF text field's value exactly: pyuff's float of an E13.5 field, read through its shortest repr."""
    from ..rational import as_rational

    return as_rational(float(v), "UFF value")


def from_uff55(path):
    """A :class:`~antires_sym.hosts.modal.ModalModel` from the datasets 55 (normal modes) of a universal file.

    Raises
    ------
    FileFormatError
        Not a universal file, no dataset 55, a mode whose nodes differ from the first's.
    UnitError
        A dataset 55 that is not normal modes (analysis type 2) of real displacement shapes.
    """
    import mpmath
    import numpy as np

    from .._optional import require
    from ..hosts.modal import ModalModel
    from ..rational import as_rational

    pyuff = require("pyuff", "formats")
    name = os.path.basename(path)
    try:
        uff = pyuff.UFF(path)
        types = [int(t) for t in uff.get_set_types()]
    except Exception as exc:  # pyuff raises bare Exception on unreadable files
        raise FileFormatError(f"{path} is not a readable universal file: {exc}") from None
    idx = [i for i, t in enumerate(types) if t == 55]
    if not idx:
        raise FileFormatError(f"{path} has no dataset 55 (data at nodes: mode shapes); its datasets are "
                              f"{', '.join(str(t) for t in types) or 'none'}")
    geometry, lines = {}, []
    modes = []
    for i, t in enumerate(types):
        where = f"{path}, dataset {i + 1} ({t})"
        if t not in (15, 82, 55, 2411):
            continue
        try:
            ds = uff.read_sets(i)
        except Exception as exc:
            raise FileFormatError(f"{where} cannot be read: {exc}") from None
        if t in (15, 2411):
            for n, x, y, z in zip(ds["node_nums"], ds["x"], ds["y"], ds["z"]):
                geometry[int(n)] = (float(x), float(y), float(z))
            continue
        if t == 82:
            lines.append([int(n) for n in np.asarray(ds.get("nodes", []))])
            continue
        at = int(ds.get("analysis_type", 0))
        if at != 2:
            kind = {3: "complex modes", 7: "complex modes", 5: "a frequency response",
                    1: "static data"}.get(at, f"type {at}")
            raise UnitError(f"{where}: analysis type {at} ({kind}), not normal modes (2): a modal host takes real "
                            "normal modes with modal damping ratios")
        spec = int(ds.get("spec_data_type", 0))
        if spec != 8:
            raise UnitError(f"{where}: the shapes are of specific data type {spec}, not displacement (8)")
        if np.iscomplexobj(ds.get("r1")) and np.any(np.imag(ds.get("r1")) != 0):
            raise UnitError(f"{where}: complex mode shapes; give real normal modes")
        ndata = int(ds.get("n_data_per_node", 3))
        comps = ["r1", "r2", "r3"] + (["r4", "r5", "r6"] if ndata == 6 else [])
        nodes = [int(n) for n in ds["node_nums"]]
        vals = {c: list(np.real(np.asarray(ds[c]))) for c in comps}
        modes.append((i, ds, nodes, comps, vals))
    nodes0, comps0 = modes[0][2], modes[0][3]
    for i, _, nodes, comps, _ in modes[1:]:
        if nodes != nodes0 or comps != comps0:
            raise FileFormatError(f"{path}, dataset {i + 1}: its nodes or components differ from the first mode's "
                                  "(every mode must give the same DOF)")
    labels = [f"{n}:{k + 1}" for n in nodes0 for k in range(len(comps0))]
    shapes = [[_text_value(vals[c][j]) for _, _, _, _, vals in modes] for j in range(len(nodes0)) for c in comps0]
    lam, zeta, mm = [], [], []
    with mpmath.workdps(40):
        for i, ds, *_ in modes:
            f = _text_value(ds.get("freq", 0))
            if f < 0:
                raise UnitError(f"{path}, dataset {i + 1}: a negative frequency {f} Hz")
            w = 2 * mpmath.pi * mpmath.mpf(int(f.numerator)) / int(f.denominator)
            lam.append(as_rational(mpmath.nstr(w * w, 30, min_fixed=-math.inf, max_fixed=math.inf)))
            zeta.append(_text_value(ds.get("modal_damp_vis", 0)))
            m = _text_value(ds.get("modal_m", 0))
            mm.append(m if m != 0 else 1)  # 0: not given, the shapes are mass-normalised
    return ModalModel(lam, shapes, labels=labels, damping=zeta if any(zeta) else None, name=name,
                      modal_mass=mm, geometry={"nodes": geometry, "lines": lines} if geometry or lines else None,
                      conversion="decimal text, exact; lambda_r = (2 pi f_r)^2 to 30 digits")


def write_uff55(path, nodes, freqs_hz, shapes, *, damping=None, modal_mass=None, geometry=None, dofs_per_node=3):
    """Write normal modes as UFF 55 datasets (and dataset 15 nodes) with pyuff, for tests and examples.

    ``shapes[r]`` is mode r as a list of ``dofs_per_node`` values per node, in ``nodes`` order.
    """
    import numpy as np

    from .._optional import require

    pyuff = require("pyuff", "formats")
    sets = []
    if geometry is not None:
        xyz = np.asarray([geometry[n] for n in nodes], dtype=float)
        sets.append(pyuff.prepare_15(node_nums=list(nodes), def_cs=[0] * len(nodes), disp_cs=[0] * len(nodes),
                                     color=[1] * len(nodes), x=xyz[:, 0], y=xyz[:, 1], z=xyz[:, 2]))
    for r, (f, phi) in enumerate(zip(freqs_hz, shapes)):
        a = np.asarray(phi, dtype=float).reshape(len(nodes), dofs_per_node)
        comps = {f"r{k + 1}": a[:, k] for k in range(dofs_per_node)}
        sets.append(pyuff.prepare_55(model_type=1, analysis_type=2, data_ch=2 if dofs_per_node == 3 else 3,
                                     spec_data_type=8, data_type=2, n_data_per_node=dofs_per_node,
                                     load_case=1, mode_n=r + 1, freq=float(f),
                                     modal_m=0.0 if modal_mass is None else float(modal_mass[r]),
                                     modal_damp_vis=0.0 if damping is None else float(damping[r]),
                                     modal_damp_his=0.0, node_nums=np.asarray(nodes), **comps))
    from .._output import atomic_path

    with atomic_path(path) as tmp:  # a temporary file renamed into place: never half written
        pyuff.UFF(tmp).write_sets(sets, mode="add")
    return path


# -- Nastran OP2 -----------------------------------------------------------------------------

def _op2():
    """pyNastran's OP2 class.  pyNastran 1.4 still calls ``numpy.in1d``, removed in NumPy 2.4: the alias to
    its documented replacement ``numpy.isin`` is set (only when missing) so that the reader imports."""
    import numpy as np

    from .._optional import require

    if not hasattr(np, "in1d"):
        np.in1d = np.isin
    return require("pyNastran.op2.op2", "formats").OP2


def from_op2(path, digits=None, *, subcase=None):
    """A :class:`~antires_sym.hosts.modal.ModalModel` from the real eigenvectors of a Nastran OP2 file.

    The shapes are the eigenvectors (OUGV1) of one subcase (the only one, or
    ``subcase``), eigenvalues from their table headers; modal masses from the
    eigenvalue table (LAMA) when present (1 for MASS normalisation).  DOF are
    ``"grid:component"`` for the components that move in some mode.
    """
    import numpy as np

    from ..hosts.modal import ModalModel

    name = os.path.basename(path)
    OP2 = _op2()
    op2 = OP2(debug=None, log=None, mode=None)
    try:
        op2.read_op2(path, build_dataframe=False)
    except Exception as exc:  # pyNastran raises assorted types on a corrupt or foreign file
        raise FileFormatError(f"{path} is not a readable Nastran OP2 file: {type(exc).__name__}: {exc}") from None
    vecs = op2.eigenvectors
    if not vecs:
        raise MissingDataError(f"{path} has no real eigenvectors (OUGV1 of a SOL 103 run); its results: "
                               f"{', '.join(op2.get_table_types()[:8]) if hasattr(op2, 'get_table_types') else '?'}")
    if subcase is None:
        if len(vecs) > 1:
            raise InputError(f"{path} has eigenvectors of subcases {', '.join(str(k) for k in vecs)}; name one "
                             "(subcase=)")
        subcase = next(iter(vecs))
    if subcase not in vecs:
        raise InputError(f"{path} has no eigenvectors of subcase {subcase} (subcases: "
                         f"{', '.join(str(k) for k in vecs)})")
    v = vecs[subcase]
    if getattr(v, "is_complex", False):
        raise UnitError(f"{path}: complex eigenvectors (SOL 107/110); give real normal modes")
    data = np.asarray(v.data)  # (n_modes, n_nodes, 6)
    ng = np.asarray(v.node_gridtype)
    moving = np.any(data != 0, axis=0)  # (n_nodes, 6)
    labels, cols = [], []
    for j, (grid, gtype) in enumerate(ng):
        if int(gtype) == 2:  # a scalar point: one component
            if moving[j, 0]:
                labels.append(f"{int(grid)}:0")
                cols.append((j, 0))
            continue
        for c in range(6):
            if moving[j, c]:
                labels.append(f"{int(grid)}:{c + 1}")
                cols.append((j, c))
    if not cols:
        raise MissingDataError(f"{path}: every eigenvector is zero")
    shapes = np.stack([data[:, j, c].astype(float) for j, c in cols])  # float32 values, exactly
    eig = [float(x) for x in np.asarray(v.eigns)]
    mm = None
    lama = list(op2.eigenvalues.values())
    if lama:
        gm = np.asarray(getattr(lama[0], "generalized_mass", []), dtype=float)
        if len(gm) == len(eig):
            mm = [float(x) for x in gm]
    return ModalModel(eig, shapes, labels=labels, digits=digits, name=name, modal_mass=mm,
                      conversion=("binary floats, exact" if digits is None else
                                  f"binary floats rounded to {digits} digits") + " (OP2)")

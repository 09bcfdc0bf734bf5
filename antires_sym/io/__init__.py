"""User models from files: TOML beam descriptions, NumPy, Matrix Market, Nastran and Abaqus matrices.

:func:`load_structure` reads (format from the extension, or ``format=``)

- a **TOML** description (``.toml``): beam chains, springs, point masses,
  dampers and loads by DOF number, or a ``[matrices]`` table naming matrix
  files; every number stays exact (below);
- a **NumPy archive** (``.npz``): arrays ``M``, ``K``, optional ``C``, ``f``,
  ``labels`` and modification matrices ``D_<n>``;
- a **directory** of Matrix Market files ``M.mtx``, ``K.mtx``, optional
  ``C.mtx``, ``f.mtx`` and ``D_<n>.mtx`` (read with ``scipy.io.mmread``);
- **Nastran** DMIG cards (``.pch``, ``.bdf``, ``.dat``, ...: ``PARAM,EXTOUT,DMIGPCH``
  output KAAX, MAAX, BAAX, K4AAX, PAX) and **OP4** files (``.op4``, ASCII or
  binary), DOF labelled ``"grid:component"`` (:mod:`~antires_sym.io.nastran`);
- **Abaqus** ``*MATRIX GENERATE`` output, a ``<job>_STIF<n>.mtx`` /
  ``<job>_MASS<n>.mtx`` pair, DOF labelled ``"node:dof"``
  (:mod:`~antires_sym.io.abaqus`).

:func:`load_frf` reads measured receptances (UFF 58, :mod:`~antires_sym.io.uff`); :func:`load_modes`
reads modal models (``.npz``, UFF 55, Nastran OP2; :mod:`~antires_sym.io.modes`).

Exactness
---------
TOML numbers are read as *text* (``tomllib``'s ``parse_float`` hook hands over
the decimal string), so ``m0 = 0.296`` is exactly 37/125, as everywhere in
this package; integers are exact anyway, and a fraction can be written as a
string, ``EI1 = "1/3"``.

Matrix Market and NumPy files hold binary floats (``mmread`` parses the
decimal text of a ``.mtx`` into doubles).  Each double *is* a rational, and by
default (``digits=None``) it is converted exactly: 0.1 becomes
3602879701896397/36028797018963968, the value the file really holds.  With
``digits=d`` each double is first rounded to d significant decimal digits and
that decimal is read exactly: with ``digits=15``, 0.1 becomes 1/10.  The choice
changes the result: the exact conversion keeps the float model (the float
path and the exact path then describe the same matrices, and symmetry of a
symmetric float matrix is kept), but its denominators are powers of two of up
to ~1074 bits, which makes the exact polynomials' coefficients longer; rounding
recovers the decimal model a user typed (when it had at most d significant
digits) and keeps the numbers short, but a value that was computed in floating
point (not typed) is changed by up to half a unit in its d-th digit, which
moves the roots by about that relative amount times their condition.
Integer-valued files (Matrix Market ``integer`` field, integer arrays) are
exact either way.

Modifications name elements of the TOML element table (``antires alpha
--elements 3 4``) or, for matrix files, are given as matrices D directly:
``D_<n>`` (an N x N symmetric matrix) becomes element ``n`` of the element
table with base stiffness *and* base mass D on the DOF it touches; Method 1
then scales K by alpha D (``property="stiffness"``) or M by alpha D
(``"mass"``).  A D element is a modification direction only: K and M are the
file's, not sums of the element table.  :func:`with_modification_matrix`
does the same for a D from any source.

One module per format (``toml``, ``npz``, ``mtx``, ``nastran``, ``abaqus``,
``uff``), behind two front doors, :func:`load_structure` and :func:`load_frf`,
that pick the reader from the path; the conversions they share (floats to
rationals, checks, :func:`from_matrices`, labelled entries) are in
``matrices``.

Errors (all :class:`~antires_sym.errors.InputError`, CLI exit status 2) name
the file and the culprit: a wrong shape, a non-square or asymmetric matrix
(with the first asymmetric entry), NaN or infinity (with its position), an
unknown DOF (with the table entry), an unknown key (a typo), a DOF that no
element, spring or mass touches.
"""

import os

from ..errors import InputError
from ._files import input_file
from .abaqus import from_abaqus, is_abaqus_name
from .matrices import check_digits, float_to_rational, from_matrices, to_domain, with_modification_matrix
from .modes import MODES_FORMATS, load_modes
from .mtx import from_matrix_market, mmread
from .nastran import from_dmig, from_op4
from .npz import from_npz, read_npy, read_npz
from .toml import from_toml
from .uff import from_uff

__all__ = ["load_structure", "load_frf", "FRF_FORMATS", "from_uff", "load_matrix", "model_format", "FORMATS",
           "from_toml", "from_npz", "from_matrix_market", "from_dmig", "from_op4", "from_abaqus", "from_matrices",
           "with_modification_matrix", "float_to_rational", "load_modes", "MODES_FORMATS"]


def load_matrix(path, digits=None, *, key="D"):
    """One exact matrix from ``.mtx``, ``.npy`` or ``.npz`` (array ``key``)."""
    check_digits(digits)
    path = input_file(path, "matrix file")
    ext = os.path.splitext(path)[1].lower()
    try:
        if ext == ".mtx":
            A = mmread(path)
        elif ext == ".npy":
            A = read_npy(path)
        elif ext == ".npz":
            z = read_npz(path)
            if key not in z:
                raise InputError(f"{path} has no array {key!r} (arrays: {', '.join(sorted(z))})")
            A = z[key]
        else:
            raise InputError(f"{path}: a matrix file must be .mtx, .npy or .npz, got {ext or 'no extension'!r}")
    except FileNotFoundError:
        raise InputError(f"matrix file {path} does not exist") from None
    return to_domain(A, digits, path)


FORMATS = {
    "toml": (".toml",),
    "npz": (".npz",),
    "mtx": (),
    "nastran": (".pch", ".bdf", ".dat", ".nas", ".blk", ".bulk", ".dmig"),
    "op4": (".op4",),
    "abaqus": (),
}
"""Model formats and their extensions (``mtx``: a directory of Matrix Market files; ``abaqus``: a
``<job>_STIF<n>.mtx`` / ``<job>_MASS<n>.mtx`` pair)."""


def model_format(path):
    """The format of a model file from its extension (and, for ``.mtx``, its name); see :data:`FORMATS`."""
    path = os.fspath(path)
    if os.path.isdir(path):
        return "mtx"
    ext = os.path.splitext(path)[1].lower()
    for fmt, exts in FORMATS.items():
        if ext in exts:
            return fmt
    if ext == ".mtx":
        if is_abaqus_name(path):
            return "abaqus"
        raise InputError(f"{path}: a Matrix Market model is a directory of M.mtx, K.mtx (C.mtx, f.mtx), "
                         "or a TOML file with a [matrices] table; an Abaqus model is a <job>_STIF<n>.mtx / "
                         "<job>_MASS<n>.mtx pair (or give --format abaqus)")
    if not os.path.exists(path):
        raise InputError(f"model file {path} does not exist")
    known = ", ".join(e for exts in FORMATS.values() for e in exts)
    raise InputError(f"{path}: unknown model format {ext or '(no extension)'!r}; use {known}, a directory of "
                     ".mtx files or an Abaqus _STIF/_MASS .mtx pair, or name the format (--format)")


def load_structure(path, digits=None, *, load=None, format=None, w=None, allow_outside=False):
    """Load a user model: TOML, NumPy, Matrix Market, Nastran (DMIG, OP4) or Abaqus matrices.

    Parameters
    ----------
    path : str or os.PathLike
    digits : int, optional
        Round binary floats (``.npz``, ``.mtx``, ``.npy``, binary OP4) to this
        many significant decimal digits before the exact conversion; ``None``
        (the default) converts each float exactly.  Text values (TOML, DMIG,
        ASCII OP4, Abaqus) are always exact from their text.
    load : dict, optional
        ``{dof: value}`` point loads (1-based) for a model file without a load.
    format : str, optional
        One of :data:`FORMATS`; by default from the extension
        (:func:`model_format`).
    w : rational-like, optional
        The design frequency, for a Nastran K4 or Abaqus ``_DMPS`` structural
        damping matrix (taken as C = K4 / w, exact at that w).
    allow_outside : bool
        Let a TOML ``[matrices]`` table name files outside the TOML file's
        folder (``../``, absolute paths, symbolic links out of it); refused by
        default, so that a model file cannot make the program read elsewhere.

    Returns
    -------
    Structure
        Exact over QQ, with sparse matrices; its element table holds the TOML
        elements or the ``D_<n>`` modification matrices.

    Examples
    --------
    >>> import pathlib
    >>> s = load_structure(pathlib.Path(__file__).parents[2] / "examples" / "cantilever.toml")
    >>> s.N, [e.number for e in s.elements][:3]
    (8, [1, 2, 3])
    """
    path = os.fspath(path)
    if format is None:
        format = model_format(path)
    elif format not in FORMATS:
        raise InputError(f"unknown model format {format!r}; choose one of {', '.join(FORMATS)}")
    if format != "mtx" and not os.path.exists(path):
        raise InputError(f"model file {path} does not exist")
    if format == "mtx":
        if not os.path.isdir(path):
            raise InputError(f"{path}: a Matrix Market model is a directory of M.mtx, K.mtx (C.mtx, f.mtx)")
        return from_matrix_market(path, digits, load=load)
    if format == "toml":
        return from_toml(path, digits, load=load, allow_outside=allow_outside)
    if format == "npz":
        return from_npz(path, digits, load=load)
    if format == "nastran":
        return from_dmig(path, digits, load=load, w=w)
    if format == "op4":
        return from_op4(path, digits, load=load, w=w)
    return from_abaqus(path, digits, load=load, w=w)


FRF_FORMATS = {"uff": (".uff", ".unv", ".uf", ".58", ".58b")}
"""Measured-FRF formats and their extensions."""


def load_frf(path, digits=None, *, format=None):
    """Measured FRFs from a file: UFF datasets 58 (ASCII) and 58b (binary), read with pyuff.

    Parameters
    ----------
    path : str or os.PathLike
    digits : int, optional
        Round binary values (58b) to this many significant digits before the
        exact conversion; ASCII values are exact from their text.
    format : str, optional
        ``"uff"``; by default from the extension (:data:`FRF_FORMATS`).

    Returns
    -------
    FRFData
        :meth:`~antires_sym.hosts.measured.FRFData.at` takes it at an excitation
        frequency; the result's ``host(load)`` is the host of Methods 2 and 3.
    """
    path = os.fspath(path)
    if format is None:
        ext = os.path.splitext(path)[1].lower()
        if ext not in FRF_FORMATS["uff"]:
            if not os.path.exists(path):
                raise InputError(f"FRF file {path} does not exist")
            raise InputError(f"{path}: unknown FRF format {ext or '(no extension)'!r}; use a universal file "
                             f"({', '.join(FRF_FORMATS['uff'])})")
    elif format not in FRF_FORMATS:
        raise InputError(f"unknown FRF format {format!r}; choose one of {', '.join(FRF_FORMATS)}")
    return from_uff(path, digits)

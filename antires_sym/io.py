"""User models from files: TOML beam descriptions, Matrix Market and NumPy matrices.

:func:`load_structure` reads

- a **TOML** description (``.toml``): beam chains, springs, point masses,
  dampers and loads by DOF number, or a ``[matrices]`` table naming matrix
  files; every number stays exact (below);
- a **NumPy archive** (``.npz``): arrays ``M``, ``K``, optional ``C``, ``f``,
  ``labels`` and modification matrices ``D_<n>``;
- a **directory** of Matrix Market files ``M.mtx``, ``K.mtx``, optional
  ``C.mtx``, ``f.mtx`` and ``D_<n>.mtx`` (read with ``scipy.io.mmread``).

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

TOML schema (units lb, ft, s, slug, rad/s)
------------------------------------------
::

    name = "cantilever"          # optional
    dofs = 8                     # optional: N; default the largest DOF named
    mass_model = "consistent"    # optional default: consistent | consistent-no-rotary | lumped

    [[chain]]                    # beam elements along a chain of nodes (Euler-Bernoulli, paper Table 1)
    nodes = [[0, 0], [1, 2], [3, 4], [5, 6], [7, 8]]   # (w, theta) DOF per node, 1-based; 0 = fixed
    first_element = 1            # optional: element numbers first_element, +1, ...; default next free
    EI1 = 1.5e6                  # lb ft^2, a scalar or one value per element
    EI2 = 0                      # optional: EI(xi) = EI1 + EI2 xi
    L = 4                        # ft, scalar or list
    m0 = 1                       # slug/ft, scalar or list
    mass_model = "lumped"        # optional, overrides the default
    label = "beam"               # optional: DOF labels "beam node 1 w", ...

    [[spring]]                   # stiffness k between two DOF, or from one DOF to ground
    element = 10                 # optional element number (default next free)
    dofs = [7]                   # or [7, 9]
    k = 1e4

    [[mass]]                     # point mass m on one DOF
    element = 11
    dof = 7
    m = 0.5

    [[damper]]                   # viscous damper c (C matrix; not an element)
    dofs = [7]
    c = 2

    [[load]]                     # point force amplitude on one DOF
    dof = 7
    value = 1

    [[line_load]]                # uniform line load q on beam elements (consistent nodal loads)
    elements = [1, 2, 3, 4]
    q = 1

    [matrices]                   # instead of (or besides nothing but) loads: matrix files
    M = "M.mtx"                  # relative to the TOML file; .mtx or .npy
    K = "K.mtx"
    C = "C.mtx"                  # optional
    f = "f.mtx"                  # optional ([[load]] tables may give the load instead)
    D = { 1 = "D1.mtx" }         # optional modification matrices, element number -> file

Errors (all :class:`~antires_sym.errors.InputError`, CLI exit status 2) name
the file and the culprit: a wrong shape, a non-square or asymmetric matrix
(with the first asymmetric entry), NaN or infinity (with its position), an
unknown DOF (with the table entry), an unknown key (a typo), a DOF that no
element, spring or mass touches.
"""

import math
import os
from fractions import Fraction

import numpy as np
import scipy.io
import scipy.sparse

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10: the same parser as the tomli package
    import tomli as tomllib
from sympy import QQ
from sympy.polys.matrices import DomainMatrix

from . import fe
from .errors import InputError, InvalidValueError, UnknownDOFError
from .model import Element, Structure
from .models.chain import beam_elements, from_elements
from .rational import as_rational

__all__ = ["load_structure", "load_matrix", "from_toml", "from_npz", "from_matrix_market",
           "from_matrices", "with_modification_matrix", "float_to_rational"]


# -- floats to rationals ------------------------------------------------------------

def float_to_rational(x, digits=None, where="value"):
    """A binary float as an exact rational, or rounded to ``digits`` significant digits first.

    Examples
    --------
    >>> float_to_rational(0.1)
    3602879701896397/36028797018963968
    >>> float_to_rational(0.1, digits=15)
    1/10
    """
    x = float(x)
    if not math.isfinite(x):
        raise InvalidValueError(f"{where} is {x!r}: matrices must be finite")
    if digits is None:
        p, q = x.as_integer_ratio()
        return QQ(p, q)
    fr = Fraction(f"{x:.{digits - 1}e}")
    return QQ(fr.numerator, fr.denominator)


def _check_digits(digits):
    if digits is not None and (isinstance(digits, bool) or not isinstance(digits, int) or not 1 <= digits <= 17):
        raise InvalidValueError(f"digits must be an integer 1..17 or None (exact), got {digits!r}")


def _to_domain(A, digits, where):
    """numpy array / scipy sparse / list -> sparse DomainMatrix over QQ, exactly (or rounded)."""
    if scipy.sparse.issparse(A):
        C = scipy.sparse.coo_matrix(A)
        shape, r, c, v = C.shape, C.row, C.col, C.data
    else:
        a = np.asarray(A)
        if a.ndim == 1:
            a = a.reshape(-1, 1)
        if a.ndim != 2:
            raise InputError(f"{where} has {a.ndim} dimensions, expected a matrix")
        shape = a.shape
        r, c = np.nonzero(a)
        v = a[r, c]
    if v.dtype.kind == "c":
        if np.any(v.imag != 0):
            raise InputError(f"{where} is complex: M, K, C, f and D must be real")
        v = v.real
    if v.dtype.kind not in "iuf b":
        raise InputError(f"{where} has entries of type {v.dtype}, expected numbers")
    if v.dtype.kind == "f":
        bad = ~np.isfinite(v)
        if np.any(bad):
            k = int(np.argmax(bad))
            raise InvalidValueError(f"{where}: entry ({int(r[k]) + 1}, {int(c[k]) + 1}) is {float(v[k])}; "
                                    "matrices must be finite (no NaN or infinity)")
    rows, cache = {}, {}
    integer = v.dtype.kind in "iub"
    for i, j, x in zip(r.tolist(), c.tolist(), v.tolist(), strict=True):
        if x == 0:
            continue
        q = cache.get(x)
        if q is None:
            q = QQ(int(x)) if integer else float_to_rational(x, digits, where)
            cache[x] = q
        rows.setdefault(i, {})[j] = rows.get(i, {}).get(j, QQ(0)) + q
    return DomainMatrix(rows, tuple(int(n) for n in shape), QQ)


def _check_symmetric(A, name, where):
    rows = A.rep.to_sdm() if hasattr(A.rep, "to_sdm") else A.to_sparse().rep
    for i, row in rows.items():
        for j, v in row.items():
            w = rows.get(j, {}).get(i, QQ(0))
            if w != v:
                raise InputError(f"{where}: {name} is not symmetric: entry ({i + 1}, {j + 1}) is {v} "
                                 f"but ({j + 1}, {i + 1}) is {w}")


def from_matrices(M, K, f=None, C=None, *, D=None, labels=None, name="user model", where=None,
                  digits=None, load=None):
    """A :class:`Structure` from matrices (arrays, scipy sparse or DomainMatrix), checked.

    Parameters
    ----------
    M, K, C : array-like or DomainMatrix
        N x N, symmetric; C optional.
    f : array-like, optional
        Length-N load; or give ``load``.
    D : dict, optional
        ``{element number: N x N symmetric matrix}``: modification matrices
        (:func:`with_modification_matrix`).
    load : dict, optional
        ``{dof: value}`` (1-based): the load, when ``f`` is not given.
    digits : int, optional
        Round floats to this many significant digits before the exact
        conversion (module docstring); ``None`` converts them exactly.
    where : str
        The source, for messages (e.g. the file name).
    """
    _check_digits(digits)
    where = where or name
    mats = {}
    for key, A in (("M", M), ("K", K), ("C", C)):
        if A is None:
            continue
        Aq = A if isinstance(A, DomainMatrix) else _to_domain(A, digits, f"{where}: {key}")
        r, c = Aq.shape
        if r != c:
            raise InputError(f"{where}: {key} is {r} x {c}, not square")
        mats[key] = Aq
    if "M" not in mats or "K" not in mats:
        raise InputError(f"{where}: the mass matrix M and the stiffness matrix K are required")
    N = mats["K"].shape[0]
    for key, Aq in mats.items():
        if Aq.shape != (N, N):
            raise InputError(f"{where}: {key} is {Aq.shape[0]} x {Aq.shape[1]} but K is {N} x {N}")
        _check_symmetric(Aq, key, where)
    if f is not None:
        fq = f if isinstance(f, DomainMatrix) else _to_domain(f, digits, f"{where}: f")
        if fq.shape == (1, N) and N != 1:
            fq = fq.transpose()
        if fq.shape != (N, 1):
            raise InputError(f"{where}: the load f has shape {fq.shape}, expected {N} entries (N = {N})")
        if load:
            raise InputError(f"{where}: both a load vector f and point loads are given")
    elif load:
        col = {}
        for dof, value in load.items():
            if isinstance(dof, bool) or not isinstance(dof, int) or not 1 <= dof <= N:
                raise UnknownDOFError(f"{where}: a load names DOF {dof!r}; DOF are 1..{N}")
            col[dof - 1] = {0: as_rational(value, f"load on DOF {dof}")}
        fq = DomainMatrix(col, (N, 1), QQ)
    else:
        raise InputError(f"{where}: no load: give f (a vector of N = {N} entries) or point loads")
    if labels is not None:
        labels = tuple(str(x) for x in labels)
        if len(labels) != N:
            raise InputError(f"{where}: {len(labels)} DOF labels for N = {N} DOF")
    s = Structure(M=mats["M"], K=mats["K"], f=fq, C=mats.get("C"), labels=labels, name=name)
    for n, Dn in sorted((D or {}).items()):
        Dq = Dn if isinstance(Dn, DomainMatrix) else _to_domain(Dn, digits, f"{where}: D_{n}")
        s = with_modification_matrix(s, Dq, n, where=f"{where}: D_{n}")
    return s


def with_modification_matrix(structure, D, number=None, *, where=None):
    """A copy of ``structure`` with D as element ``number`` (a modification direction).

    D is N x N and symmetric (or n x n with ``dofs``); the element carries D
    restricted to the DOF it touches as both its base stiffness and its base
    mass, so ``Modification((number,), "stiffness")`` scales K by alpha D and
    ``"mass"`` scales M by alpha D (then -w^2 alpha D enters the impedance).
    ``number`` defaults to one more than the largest element number.

    Examples
    --------
    >>> from antires_sym.models.chain import beam_chain
    >>> s = beam_chain(2)
    >>> D = DomainMatrix({0: {0: QQ(5)}}, (4, 4), QQ)
    >>> s2 = with_modification_matrix(s, D)
    >>> e = s2.element(3); e.dofs, e.kind
    ((1,), 'matrix')
    """
    where = where or "the modification matrix D"
    N = structure.N
    if not isinstance(D, DomainMatrix):
        D = _to_domain(D, None, where)
    if D.shape != (N, N):
        raise InputError(f"{where} is {D.shape[0]} x {D.shape[1]}, expected {N} x {N} (the model's N)")
    if D.domain != QQ:
        raise InputError(f"{where} must be over QQ, got {D.domain}")
    _check_symmetric(D, "D", where)
    rows = D.rep.to_sdm() if hasattr(D.rep, "to_sdm") else D.to_sparse().rep
    touched = sorted({i for i, row in rows.items() for j, v in row.items() if v} |
                     {j for row in rows.values() for j, v in row.items() if v})
    if not touched:
        raise InputError(f"{where} is zero: it modifies nothing")
    local = DomainMatrix([[rows.get(i, {}).get(j, QQ(0)) for j in touched] for i in touched],
                         (len(touched), len(touched)), QQ)
    numbers = [e.number for e in structure.elements]
    if number is None:
        number = max(numbers, default=0) + 1
    if isinstance(number, bool) or not isinstance(number, int):
        raise InputError(f"{where}: the element number must be an integer, got {number!r}")
    if number in numbers:
        raise InputError(f"{where}: element number {number} is already an element of {structure.name}")
    e = Element(number, tuple(d + 1 for d in touched), local, local, (), "matrix")
    return Structure(M=structure.M, K=structure.K, f=structure.f, C=structure.C, labels=structure.labels,
                     elements=tuple(structure.elements) + (e,), name=structure.name)


# -- files ----------------------------------------------------------------------------------

def load_matrix(path, digits=None, *, key="D"):
    """One exact matrix from ``.mtx``, ``.npy`` or ``.npz`` (array ``key``)."""
    _check_digits(digits)
    path = os.fspath(path)
    ext = os.path.splitext(path)[1].lower()
    try:
        if ext == ".mtx":
            A = _mmread(path)
        elif ext == ".npy":
            A = np.load(path, allow_pickle=False)
        elif ext == ".npz":
            with np.load(path, allow_pickle=False) as z:
                if key not in z.files:
                    raise InputError(f"{path} has no array {key!r} (arrays: {', '.join(z.files)})")
                A = z[key]
        else:
            raise InputError(f"{path}: a matrix file must be .mtx, .npy or .npz, got {ext or 'no extension'!r}")
    except FileNotFoundError:
        raise InputError(f"matrix file {path} does not exist") from None
    return _to_domain(A, digits, path)


def _mmread(path):
    try:
        return scipy.io.mmread(path)
    except FileNotFoundError:
        raise
    except (ValueError, OSError, IndexError) as exc:
        raise InputError(f"{path} is not a valid Matrix Market file: {exc}") from None


def from_matrix_market(directory, digits=None, *, load=None):
    """A structure from a directory holding M.mtx, K.mtx, optional C.mtx, f.mtx, D_<n>.mtx."""
    _check_digits(digits)
    directory = os.fspath(directory)
    found = {}
    for name in sorted(os.listdir(directory)):
        stem, ext = os.path.splitext(name)
        if ext.lower() == ".mtx":
            found[stem] = os.path.join(directory, name)
    missing = [k for k in ("M", "K") if k not in found]
    if missing:
        raise InputError(f"{directory}: no {' or '.join(k + '.mtx' for k in missing)} "
                         f"(Matrix Market files found: {', '.join(sorted(found)) or 'none'})")
    arrays = {k: _mmread(p) for k, p in found.items() if k in ("M", "K", "C", "f")}
    D = {_d_number(k, directory): _mmread(p) for k, p in found.items() if k.startswith("D_")}
    unknown = [k for k in found if k not in ("M", "K", "C", "f") and not k.startswith("D_")]
    if unknown:
        raise InputError(f"{directory}: unknown matrix file(s) {', '.join(u + '.mtx' for u in unknown)} "
                         "(expected M, K, C, f, D_<element number>)")
    return from_matrices(arrays["M"], arrays["K"], arrays.get("f"), arrays.get("C"), D=D, digits=digits,
                         where=directory, name=os.path.basename(os.path.normpath(directory)), load=load)


def _d_number(key, where):
    try:
        return int(key[2:])
    except ValueError:
        raise InputError(f"{where}: modification matrix {key!r} must be named D_<element number>") from None


def from_npz(path, digits=None, *, load=None):
    """A structure from a NumPy ``.npz``: arrays M, K, optional C, f, labels, D_<n>.

    Sparse matrices can be stored as COO triplets ``K_row``, ``K_col``,
    ``K_data`` (0-based indices) with ``N`` (the number of DOF).
    """
    _check_digits(digits)
    path = os.fspath(path)
    try:
        z = np.load(path, allow_pickle=False)
    except FileNotFoundError:
        raise InputError(f"model file {path} does not exist") from None
    except (ValueError, OSError) as exc:
        raise InputError(f"{path} is not a NumPy .npz archive: {exc}") from None
    with z:
        files = set(z.files)
        arrays, used = {}, set()
        for key in ("M", "K", "C", "f"):
            if key in files:
                arrays[key] = z[key]
                used.add(key)
            elif {f"{key}_row", f"{key}_col", f"{key}_data"} <= files:
                if "N" not in files:
                    raise InputError(f"{path}: COO triplets for {key} need the array N (the number of DOF)")
                N = int(z["N"])
                r, c, v = z[f"{key}_row"], z[f"{key}_col"], z[f"{key}_data"]
                if not (r.shape == c.shape == v.shape) or r.ndim != 1:
                    raise InputError(f"{path}: {key}_row, {key}_col, {key}_data must be 1-D of one length")
                if r.size and (r.min() < 0 or c.min() < 0 or r.max() >= N or c.max() >= N):
                    raise UnknownDOFError(f"{path}: {key} has an index outside 0..{N - 1} (N = {N})")
                shape = (N, 1) if key == "f" else (N, N)
                arrays[key] = scipy.sparse.coo_matrix((v, (r, c)), shape=shape)
                used |= {f"{key}_row", f"{key}_col", f"{key}_data", "N"}
        labels = [str(x) for x in z["labels"]] if "labels" in files else None
        used |= {"labels"} & files
        D = {_d_number(k, path): z[k] for k in files if k.startswith("D_")}
        used |= {k for k in files if k.startswith("D_")}
        unknown = sorted(files - used - {"N"})
        if unknown:
            raise InputError(f"{path}: unknown array(s) {', '.join(unknown)} "
                             "(expected M, K, C, f, labels, D_<n>, or COO triplets)")
        if "M" not in arrays or "K" not in arrays:
            raise InputError(f"{path}: the arrays M and K are required (found: {', '.join(sorted(files))})")
        return from_matrices(arrays["M"], arrays["K"], arrays.get("f"), arrays.get("C"), D=D, labels=labels,
                             digits=digits, where=path, load=load,
                             name=os.path.splitext(os.path.basename(path))[0])


_TOP = {"name", "dofs", "mass_model", "chain", "spring", "mass", "damper", "load", "line_load", "matrices"}
_KEYS = {
    "chain": {"nodes", "first_element", "EI1", "EI2", "L", "m0", "mass_model", "label"},
    "spring": {"element", "dofs", "k"},
    "mass": {"element", "dof", "m"},
    "damper": {"dofs", "c"},
    "load": {"dof", "value"},
    "line_load": {"elements", "q"},
    "matrices": {"M", "K", "C", "f", "D"},
}


def _table(where, kind, k, item):
    if not isinstance(item, dict):
        raise InputError(f"{where}: [[{kind}]] entries must be tables, got {item!r}")
    unknown = sorted(set(item) - _KEYS[kind])
    if unknown:
        raise InputError(f"{where}: [[{kind}]] #{k + 1} has unknown key(s) {', '.join(unknown)} "
                         f"(allowed: {', '.join(sorted(_KEYS[kind]))})")
    return item


def _need(where, kind, k, item, key):
    if key not in item:
        raise InputError(f"{where}: [[{kind}]] #{k + 1} needs {key!r}")
    return item[key]


def _dof(where, what, d, N=None):
    if isinstance(d, bool) or not isinstance(d, int) or d < 1:
        raise UnknownDOFError(f"{where}: {what} names DOF {d!r}; DOF numbers are integers >= 1")
    if N is not None and d > N:
        raise UnknownDOFError(f"{where}: {what} names DOF {d}, but the model has dofs = {N}")
    return d


def from_toml(path, digits=None, *, load=None):
    """A structure from a TOML description (schema in the module docstring), exactly."""
    _check_digits(digits)
    path = os.fspath(path)
    try:
        with open(path, "rb") as fh:
            doc = tomllib.load(fh, parse_float=str)  # decimal text, read exactly by as_rational
    except FileNotFoundError:
        raise InputError(f"model file {path} does not exist") from None
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"{path} is not valid TOML: {exc}") from None
    unknown = sorted(set(doc) - _TOP)
    if unknown:
        raise InputError(f"{path}: unknown key(s) {', '.join(unknown)} (allowed: {', '.join(sorted(_TOP))})")
    name = str(doc.get("name", os.path.splitext(os.path.basename(path))[0]))
    if "matrices" in doc:
        return _toml_matrices(path, doc, name, digits, load)
    N = doc.get("dofs")
    if N is not None and (isinstance(N, bool) or not isinstance(N, int) or N < 1):
        raise InputError(f"{path}: dofs must be a positive integer, got {N!r}")
    default_mass = doc.get("mass_model", "consistent")
    if default_mass not in fe.MASS_MODELS:
        raise InputError(f"{path}: unknown mass_model {default_mass!r}; choose one of {', '.join(fe.MASS_MODELS)}")
    elements, labels, C_parts, loads, beam_nodes = [], {}, [], [], {}

    def number(requested, what):
        n = requested if requested is not None else max((e.number for e in elements), default=0) + 1
        if isinstance(n, bool) or not isinstance(n, int):
            raise InputError(f"{path}: {what}: element number must be an integer, got {n!r}")
        if any(e.number == n for e in elements):
            raise InputError(f"{path}: {what}: element number {n} is used twice")
        return n

    for k, c in enumerate(doc.get("chain", [])):
        c = _table(path, "chain", k, c)
        what = f"[[chain]] #{k + 1}"
        nodes = _need(path, "chain", k, c, "nodes")
        if not isinstance(nodes, list):
            raise InputError(f"{path}: {what}: nodes must be a list of [w, theta] pairs")
        for nd in nodes:
            if not isinstance(nd, list) or len(nd) != 2:
                raise InputError(f"{path}: {what}: node {nd!r} must be a [w, theta] pair (0 = fixed)")
            for d in nd:
                if d != 0:
                    _dof(path, what, d, N)
        mm = c.get("mass_model", default_mass)
        if mm not in fe.MASS_MODELS:
            raise InputError(f"{path}: {what}: unknown mass_model {mm!r}; choose one of {', '.join(fe.MASS_MODELS)}")
        first = number(c.get("first_element"), what)
        els = beam_elements(nodes, _need(path, "chain", k, c, "EI1"), c.get("EI2", 0),
                            _need(path, "chain", k, c, "L"), _need(path, "chain", k, c, "m0"),
                            first=first, mass_model=mm, name=f"{path}: {what}")
        for j, e in enumerate(els):
            number(e.number, what)
            elements.append(e)
            beam_nodes[e.number] = tuple(nodes[j]) + tuple(nodes[j + 1])  # with 0 = fixed, for line loads
        label = c.get("label", f"chain {k + 1}")
        for i, (dw, dt) in enumerate(nodes):
            for d, comp in ((dw, "w"), (dt, "theta")):
                if d:
                    labels.setdefault(d, f"{label} node {i} {comp}")
    for k, sp in enumerate(doc.get("spring", [])):
        sp = _table(path, "spring", k, sp)
        what = f"[[spring]] #{k + 1}"
        dofs = _need(path, "spring", k, sp, "dofs")
        if not isinstance(dofs, list) or len(dofs) not in (1, 2):
            raise InputError(f"{path}: {what}: dofs must be [dof] (to ground) or [dof1, dof2], got {dofs!r}")
        dofs = tuple(_dof(path, what, d, N) for d in dofs)
        if len(dofs) == 2 and dofs[0] == dofs[1]:
            raise InputError(f"{path}: {what}: a spring between DOF {dofs[0]} and itself")
        kq = as_rational(_need(path, "spring", k, sp, "k"), f"{path}: {what}: k", positive=True)
        Ke = fe.spring(kq) if len(dofs) == 2 else DomainMatrix([[kq]], (1, 1), QQ)
        elements.append(Element(number(sp.get("element"), what), dofs, Ke,
                                DomainMatrix.zeros(Ke.shape, QQ).to_dense(), (("k", kq),), "spring"))
    for k, ms in enumerate(doc.get("mass", [])):
        ms = _table(path, "mass", k, ms)
        what = f"[[mass]] #{k + 1}"
        d = _dof(path, what, _need(path, "mass", k, ms, "dof"), N)
        mq = as_rational(_need(path, "mass", k, ms, "m"), f"{path}: {what}: m", positive=True)
        elements.append(Element(number(ms.get("element"), what), (d,), DomainMatrix([[QQ(0)]], (1, 1), QQ),
                                DomainMatrix([[mq]], (1, 1), QQ), (("m", mq),), "mass"))
    for k, dp in enumerate(doc.get("damper", [])):
        dp = _table(path, "damper", k, dp)
        what = f"[[damper]] #{k + 1}"
        dofs = _need(path, "damper", k, dp, "dofs")
        if not isinstance(dofs, list) or len(dofs) not in (1, 2):
            raise InputError(f"{path}: {what}: dofs must be [dof] (to ground) or [dof1, dof2], got {dofs!r}")
        dofs = tuple(_dof(path, what, d, N) for d in dofs)
        cq = as_rational(_need(path, "damper", k, dp, "c"), f"{path}: {what}: c", positive=True)
        C_parts.append((dofs, fe.spring(cq) if len(dofs) == 2 else DomainMatrix([[cq]], (1, 1), QQ)))
    for k, ld in enumerate(doc.get("load", [])):
        ld = _table(path, "load", k, ld)
        what = f"[[load]] #{k + 1}"
        d = _dof(path, what, _need(path, "load", k, ld, "dof"), N)
        loads.append((d, as_rational(_need(path, "load", k, ld, "value"), f"{path}: {what}: value")))
    by_number = {e.number: e for e in elements}
    for k, ll in enumerate(doc.get("line_load", [])):
        ll = _table(path, "line_load", k, ll)
        what = f"[[line_load]] #{k + 1}"
        q = as_rational(_need(path, "line_load", k, ll, "q"), f"{path}: {what}: q")
        els = _need(path, "line_load", k, ll, "elements")
        if not isinstance(els, list) or not els:
            raise InputError(f"{path}: {what}: elements must be a non-empty list of beam element numbers")
        for n in els:
            e = by_number.get(n)
            if e is None or n not in beam_nodes:
                raise InputError(f"{path}: {what}: element {n!r} is not a beam element of the model")
            # consistent nodal loads; those on fixed DOF (0) go to the support
            for d, v in zip(beam_nodes[n], fe.line_load(q, dict(e.properties)["L"]), strict=True):
                if d:
                    loads.append((d, v))
    if not elements:
        raise InputError(f"{path}: no [[chain]], [[spring]] or [[mass]]: the model is empty")
    named = {d for e in elements for d in e.dofs} | {d for d, _ in loads} | {d for ds, _ in C_parts for d in ds}
    N = N if N is not None else max(named)
    touched = {d for e in elements for d in e.dofs}
    loose = [d for d in range(1, N + 1) if d not in touched]
    if loose:
        raise UnknownDOFError(f"{path}: DOF {', '.join(map(str, loose[:10]))}{' ...' if len(loose) > 10 else ''} "
                              f"of 1..{N} belong to no chain, spring or mass (check the DOF numbering)")
    if load:
        if loads:
            raise InputError(f"{path}: the file has [[load]] tables and other point loads were given too")
        loads = [(_dof(path, "a load", d, N), as_rational(v, f"load on DOF {d}")) for d, v in load.items()]
    if not loads:
        raise InputError(f"{path}: no [[load]] or [[line_load]]: the structure is not excited")
    lab = tuple(labels.get(d, f"DOF {d}") for d in range(1, N + 1))
    C = [([d for d in ds], Ce) for ds, Ce in C_parts]
    return from_elements(N, elements, loads, C_parts=C, labels=lab, name=name)


def _toml_matrices(path, doc, name, digits, load):
    base = os.path.dirname(os.path.abspath(path))
    mt = doc["matrices"]
    if not isinstance(mt, dict):
        raise InputError(f"{path}: [matrices] must be a table of file names")
    unknown = sorted(set(mt) - _KEYS["matrices"])
    if unknown:
        raise InputError(f"{path}: [matrices] has unknown key(s) {', '.join(unknown)} (allowed: M, K, C, f, D)")
    other = sorted(set(doc) - {"name", "matrices", "load"})
    if other:
        raise InputError(f"{path}: with [matrices] only 'name' and [[load]] are allowed, found {', '.join(other)}")

    def read(rel, what):
        if not isinstance(rel, str):
            raise InputError(f"{path}: [matrices] {what} must be a file name, got {rel!r}")
        p = os.path.join(base, rel)
        ext = os.path.splitext(p)[1].lower()
        try:
            if ext == ".mtx":
                return _mmread(p)
            if ext == ".npy":
                return np.load(p, allow_pickle=False)
        except FileNotFoundError:
            raise InputError(f"{path}: [matrices] {what}: file {p} does not exist") from None
        raise InputError(f"{path}: [matrices] {what}: {rel!r} must be a .mtx or .npy file")

    arrays = {k: read(mt[k], k) for k in ("M", "K", "C", "f") if k in mt}
    Dt = mt.get("D", {})
    if not isinstance(Dt, dict):
        raise InputError(f"{path}: [matrices] D must be a table {{element number = file}}")
    D = {_d_number("D_" + str(k), path): read(v, f"D.{k}") for k, v in Dt.items()}
    loads = {}
    for k, ld in enumerate(doc.get("load", [])):
        ld = _table(path, "load", k, ld)
        d = _dof(path, f"[[load]] #{k + 1}", _need(path, "load", k, ld, "dof"))
        loads[d] = loads.get(d, 0) + as_rational(_need(path, "load", k, ld, "value"), f"{path}: load value")
    if load:
        if loads:
            raise InputError(f"{path}: the file has [[load]] tables and other point loads were given too")
        loads = dict(load)
    return from_matrices(arrays.get("M"), arrays.get("K"), arrays.get("f"), arrays.get("C"), D=D,
                         digits=digits, where=path, name=name, load=loads or None)


def load_structure(path, digits=None, *, load=None):
    """Load a user model: ``.toml``, ``.npz`` or a directory of ``.mtx`` files.

    Parameters
    ----------
    path : str or os.PathLike
    digits : int, optional
        Round binary floats (``.npz``, ``.mtx``, ``.npy``) to this many
        significant decimal digits before the exact conversion; ``None`` (the
        default) converts each float exactly.  TOML decimals are always exact.
    load : dict, optional
        ``{dof: value}`` point loads (1-based) for a model file without a load.

    Returns
    -------
    Structure
        Exact over QQ, with sparse matrices; its element table holds the TOML
        elements or the ``D_<n>`` modification matrices.

    Examples
    --------
    >>> import pathlib
    >>> s = load_structure(pathlib.Path(__file__).parent.parent / "examples" / "cantilever.toml")
    >>> s.N, [e.number for e in s.elements][:3]
    (8, [1, 2, 3])
    """
    path = os.fspath(path)
    if os.path.isdir(path):
        return from_matrix_market(path, digits, load=load)
    ext = os.path.splitext(path)[1].lower()
    if ext == ".toml":
        return from_toml(path, digits, load=load)
    if ext == ".npz":
        return from_npz(path, digits, load=load)
    if ext == ".mtx":
        raise InputError(f"{path}: a Matrix Market model is a directory of M.mtx, K.mtx (C.mtx, f.mtx), "
                         "or a TOML file with a [matrices] table; give that instead of one .mtx file")
    if not os.path.exists(path):
        raise InputError(f"model file {path} does not exist")
    raise InputError(f"{path}: unknown model format {ext or '(no extension)'!r}; use .toml, .npz or a directory "
                     "of .mtx files")

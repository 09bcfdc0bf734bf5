"""Matrices to an exact :class:`Structure`: floats to rationals, shape and symmetry checks.

Shared by every reader of :mod:`antires_sym.io` (the package docstring says how binary
floats become rationals).
"""

import math
import sys
from fractions import Fraction

from sympy import QQ, QQ_I
from sympy.polys.matrices import DomainMatrix

from ..errors import InputError, InvalidValueError, NotSupportedError, UnknownDOFError
from ..model import Element, Structure, check_labels
from ..rational import MAX_EXPONENT, as_rational

__all__ = ["float_to_rational", "from_matrices", "with_modification_matrix", "labelled_matrices",
           "labelled_structure", "ROLES", "check_physical", "check_magnitude"]

ROLES = {"K": "stiffness K", "M": "mass M", "B": "viscous damping B", "K4": "structural damping K4",
         "P": "load P"}
"""The matrices of a labelled (Nastran, Abaqus) model, by role."""

#: Bytes an exact entry (a rational in a sparse row) takes, for the size check of a file's matrices.
BYTES_PER_EXACT_ENTRY = 200

#: Above this size the definiteness of M and K is checked by a sparse elimination instead of eigenvalues.
DENSE_CHECK_MAX_N = 2000

#: Relative tolerance of the definiteness check: float files carry rounding in rigid-body modes.
DEFINITE_RTOL = 1e-9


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


_HIGH = QQ(10) ** MAX_EXPONENT
_LOW = 1 / _HIGH


def check_magnitude(q, where, text=None):
    """``q`` if it is 0 or within the supported magnitudes 10^-MAX_EXPONENT .. 10^MAX_EXPONENT, else a named error.

    The range of :func:`~antires_sym.rational.as_rational`'s physical values
    (``bounded=True``), for every value a reader takes from a file: beyond it
    the exact engine's numbers (and root clusters) grow with the exponent and
    the float checks overflow (Nastran's ``1.0+400``, a UFF ``1e+999``).
    ``text`` is the value as the file writes it, for the message.

    Examples
    --------
    >>> check_magnitude(QQ(10) ** 400, "K.pch, line 4: value", "1.0+400")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    antires_sym.errors.InvalidValueError: K.pch, line 4: value '1.0+400' is outside the supported range 1e-30 ...
    """
    if q and not _LOW <= abs(q) <= _HIGH:
        shown = repr(text.strip()) if isinstance(text, str) else (f"{float(q):.17g}" if abs(q) < 2 ** 1023 else
                                                                 f"about 10^{len(str(abs(int(q))))  - 1}")
        raise InvalidValueError(f"{where} {shown} is outside the supported range 1e-{MAX_EXPONENT} <= abs(value) <= "
                                f"1e+{MAX_EXPONENT} (rescale the units, or write a negligible entry as 0)")
    return q


def check_digits(digits):
    if digits is not None and (isinstance(digits, bool) or not isinstance(digits, int) or not 1 <= digits <= 17):
        raise InvalidValueError(f"digits must be an integer 1..17 or None (exact), got {digits!r}")


def to_domain(A, digits, where):
    """numpy array / scipy sparse / list -> sparse DomainMatrix over QQ, exactly (or rounded)."""
    import numpy as np
    sp = sys.modules.get("scipy.sparse")  # a SciPy sparse matrix exists only once SciPy is loaded
    if sp is not None and sp.issparse(A):
        C = sp.coo_matrix(A)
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
    check_entries(len(v), where)
    rows, cache = {}, {}
    integer = v.dtype.kind in "iub"
    for i, j, x in zip(r.tolist(), c.tolist(), v.tolist(), strict=True):
        if x == 0:
            continue
        q = cache.get(x)
        if q is None:
            q = QQ(int(x)) if integer else float_to_rational(x, digits, where)
            check_magnitude(q, f"{where}: entry ({i + 1}, {j + 1}) =", None if integer else repr(x))
            cache[x] = q
        rows.setdefault(i, {})[j] = rows.get(i, {}).get(j, QQ(0)) + q
    return DomainMatrix(rows, tuple(int(n) for n in shape), QQ)


def sparse_rows(A):
    """The nonzero entries of a DomainMatrix as ``{row: {col: value}}`` (0-based)."""
    return A.rep.to_sdm() if hasattr(A.rep, "to_sdm") else A.to_sparse().rep


def labelled_matrices(entries, where, extra=()):
    """Matrices given entry by entry on labelled DOF, assembled exactly.

    Parameters
    ----------
    entries : dict
        ``{key: (name, {(row, col): value}, symmetric)}``: rows and columns are
        DOF keys that sort in the model's DOF order (``(node, component)``
        pairs); values exact (QQ or QQ_I).  With ``symmetric`` the entries
        are one triangle (or both) of a symmetric matrix: every (i, j) also
        sets (j, i), and an entry given on both sides must agree.
    extra : iterable
        More DOF keys to include (e.g. the rows of a load).

    Returns
    -------
    (dofs, {key: DomainMatrix})
        The sorted DOF keys and one N x N matrix per key (QQ, or QQ_I when
        an entry is complex).

    Examples
    --------
    >>> dofs, m = labelled_matrices({"K": ("K", {((2, 1), (1, 1)): QQ(-1), ((1, 1), (1, 1)): QQ(2)}, True)}, "f")
    >>> dofs, m["K"].to_Matrix().tolist()
    ([(1, 1), (2, 1)], [[2, -1], [-1, 0]])
    """
    dofs = sorted({d for _, e, _ in entries.values() for pair in e for d in pair} | set(extra))
    pos = {d: k for k, d in enumerate(dofs)}
    N, out = len(dofs), {}
    gauss = type(QQ_I(0, 1))
    for key, (name, e, symmetric) in entries.items():
        rows = {}
        for (i, j), v in e.items():
            if symmetric and i != j and (j, i) in e and e[(j, i)] != v:
                raise InputError(f"{where}: {name} is not symmetric: entry ({_lab(i)}, {_lab(j)}) is {v} but "
                                 f"({_lab(j)}, {_lab(i)}) is {e[(j, i)]}")
            if v == 0:
                continue
            rows.setdefault(pos[i], {})[pos[j]] = v
            if symmetric:
                rows.setdefault(pos[j], {})[pos[i]] = v
        cplx = any(isinstance(v, gauss) for row in rows.values() for v in row.values())
        if cplx:
            rows = {i: {j: v if isinstance(v, gauss) else QQ_I(v, 0) for j, v in row.items()}
                    for i, row in rows.items()}
        out[key] = DomainMatrix(rows, (N, N), QQ_I if cplx else QQ)
    return dofs, out


def labelled_structure(path, entries, load, w, name, labels_of=None):
    """A Structure from matrices given entry by entry on (node, component) DOF.

    ``entries`` is ``{role: (matrix name, {(row, col): value}, symmetric)}``
    with the roles of :data:`ROLES` (K and M required; B viscous damping, K4
    structural damping, P a one-column load); :func:`labelled_matrices`
    assembles them.  DOF are labelled ``"node:component"`` (or by
    ``labels_of(dofs)``).  A nonzero K4 needs the design frequency ``w``:
    it becomes C = K4 / w, exact at that w (i w C = i K4).
    """
    square = {r: e for r, e in entries.items() if r != "P"}
    dofs, mats = labelled_matrices(square, path, extra=[i for i, _ in entries["P"][1]] if "P" in entries else ())
    labels = tuple(f"{g}:{c}" for g, c in dofs) if labels_of is None else labels_of(dofs)
    for role, A in mats.items():
        if A.domain != QQ:
            bad = next((i, j) for i, row in sparse_rows(A).items() for j, v in row.items() if v.y != 0)
            raise NotSupportedError(f"{path}: {ROLES[role]} {entries[role][0]} is complex (entry "
                                    f"{labels[bad[0]]}, {labels[bad[1]]} = {A[bad[0], bad[1]].element}); "
                                    "complex stiffness is structural damping: give it as K4")
    C = mats.get("B")
    K4 = mats.get("K4")
    if K4 is not None and not K4.is_zero_matrix:
        if w is None:
            raise NotSupportedError(
                f"{path}: structural damping {entries['K4'][0]} (i K4 at every frequency) is exact in this "
                "package only at one design frequency w, as C = K4 / w; give w (the CLI passes --omega)")
        wq = as_rational(w, "the design frequency w", positive=True)
        C = K4 * (1 / wq) if C is None else C + K4 * (1 / wq)
    f = None
    if "P" in entries:
        pname, pe, _ = entries["P"]
        cols = sorted({c for _, c in pe})
        if len(cols) != 1:
            raise NotSupportedError(f"{path}: the load {pname} has {len(cols)} columns "
                                    f"({', '.join(f'{g}:{c}' for g, c in cols)}); give one load vector")
        pos = {d: k for k, d in enumerate(dofs)}
        col = {}
        for (i, _), v in pe.items():
            if isinstance(v, type(QQ_I(0, 1))):
                raise NotSupportedError(f"{path}: the load {pname} is complex at {i[0]}:{i[1]}")
            col[pos[i]] = {0: v}
        f = DomainMatrix(col, (len(dofs), 1), QQ)
    return from_matrices(mats["M"], mats["K"], f, C, labels=labels, name=name, where=path, load=load)


def _lab(d):
    return ":".join(str(x) for x in d) if isinstance(d, tuple) else str(d)


def megabytes_limit(max_megabytes=None):
    """The size limit in force (MB): ``max_megabytes``, else :func:`antires_sym.work.current_limits`."""
    from ..work import current_limits

    return current_limits()[1] if max_megabytes is None else max_megabytes


def check_entries(count, where, max_megabytes=None):
    """Refuse a matrix whose exact form (``count`` nonzero rationals) is estimated above --max-megabytes."""
    from ..errors import WorkLimitError

    limit = megabytes_limit(max_megabytes)
    mb = count * BYTES_PER_EXACT_ENTRY / 1e6
    if mb > limit:
        raise WorkLimitError(f"{where}: {count} nonzero entries, about {mb:.0f} MB as exact rationals, above the "
                             f"limit of {limit} MB (--max-megabytes)")


def check_physical(M, K, where):
    """M and K of a structure: positive semidefinite, M nonzero, and every DOF with mass or stiffness.

    A mass matrix with a negative eigenvalue (negative kinetic energy) or a
    stiffness matrix with one (negative strain energy) is not a structure; a
    DOF with neither mass nor stiffness makes Z(w) singular at every w.  M
    may be singular (massless rotations of lumped or rotary-free beams) and K
    too (rigid-body modes of a free structure).  Matrices read from float
    files carry rounding, so eigenvalues down to -1e-9 times the largest are
    taken for zero (:data:`DEFINITE_RTOL`).

    Raises
    ------
    InvalidValueError
        Naming the matrix and the DOF (or the least eigenvalue).
    """
    N = K.shape[0]
    rows = {name: (A.rep.to_sdm() if hasattr(A.rep, "to_sdm") else A.to_sparse().rep) for name, A in
            (("M", M), ("K", K))}
    if not any(rows["M"].values()):
        raise InvalidValueError(f"{where}: the mass matrix M is zero")
    diag = {name: {i: r.get(i, {}).get(i, QQ(0)) for i in r} for name, r in rows.items()}
    for name in ("M", "K"):
        for i, v in sorted(diag[name].items()):
            if v < 0:
                raise InvalidValueError(f"{where}: {name} has a negative diagonal entry {v} at DOF {i + 1}: "
                                        f"{name} must be positive semidefinite")
    carried = {i for d in diag.values() for i, v in d.items() if v}
    if len(carried) < N:  # the first DOF without either lies within len(carried) + 1 steps, even for a huge N
        i = next(i for i in range(N) if i not in carried)
        raise InvalidValueError(f"{where}: DOF {i + 1} has neither mass nor stiffness (zero diagonal of M and K): "
                                f"Z(w) is singular at every w (N = {N})")
    for name in ("M", "K"):
        _check_semidefinite(rows[name], N, name, where)


def _check_semidefinite(rows, N, name, where, kind=None):
    """Refuse a symmetric matrix (sparse rows) with an eigenvalue below -DEFINITE_RTOL * its norm.

    First the LDL^T (Cholesky) of A + tau I in the natural order, sparse, in
    floats, with a work budget (a banded model passes in O(N b^2)); no pivot
    is skipped.  It succeeds in floats only if every eigenvalue of A is above
    -tau - O(N u |A|) (backward stability), and tau = RTOL max |a_ij| <= RTOL
    max |lambda|, so what it accepts the eigenvalue test accepts too.  Where it
    fails, or its fill-in exceeds the budget: up to
    :data:`DENSE_CHECK_MAX_N` DOF the eigenvalues decide (and the least one is
    named); above, the factorization with tau = RTOL times the largest row sum
    (>= max |lambda|) decides, and a matrix too dense for the budget is not
    checked (the diagonal checks still hold).  ``rows``: ``{i: {j: a_ij}}``
    (rationals or floats); ``kind`` names the matrix in the message ("mass
    matrix" for M, "stiffness matrix" otherwise).
    """
    kind = kind or ("mass matrix" if name == "M" else "stiffness matrix")
    entries = [(i, j, float(v)) for i, r in rows.items() for j, v in r.items() if v]
    scale = max((abs(v) for _, _, v in entries), default=0.0)
    if scale == 0:
        return
    budget = 20 * (len(entries) + N)
    k = _shifted_pivots(entries, N, DEFINITE_RTOL * scale, budget)
    if k is None:
        return
    if N <= DENSE_CHECK_MAX_N:
        import numpy as np

        A = np.zeros((N, N))
        for i, j, v in entries:
            A[i, j] = v
        eig = np.linalg.eigvalsh(A)
        lam = float(eig[0])
        if lam < -DEFINITE_RTOL * float(np.abs(eig).max()):
            raise InvalidValueError(f"{where}: {name} is not positive semidefinite: its least eigenvalue is "
                                    f"{lam:.6g} (a {kind} has none < 0)")
        return
    if k == "budget":
        return  # fill-in beyond the budget: not checked (the diagonal checks above still hold)
    # a zero pivot of A with a nonzero row left (|a_ij|^2 > a_ii a_jj, indefinite) used to be skipped here
    # as a rigid-body direction, so such a matrix passed
    tau = DEFINITE_RTOL * max(sum(abs(float(v)) for v in r.values()) for r in rows.values())
    k = _shifted_pivots(entries, N, tau, budget)
    if k is None or k == "budget":
        return
    raise InvalidValueError(f"{where}: {name} is not positive semidefinite: the Cholesky factorization of "
                            f"{name} + {tau:.3g} I breaks down at DOF {k + 1} (an eigenvalue below -{tau:.3g}; a "
                            f"{kind} has none < 0)")


def _shifted_pivots(entries, N, tau, budget):
    """None if the LDL^T of A + tau I has only positive pivots; the first DOF (0-based) whose pivot is not
    positive; or ``"budget"`` when the elimination's fill-in exceeds ``budget`` operations."""
    work, a = 0, {}
    for i, j, v in entries:
        a.setdefault(i, {})[j] = v
    for k in range(N):
        row = a.pop(k, {})
        d = row.pop(k, 0.0) + tau
        if not d > 0:
            return k
        rest = [(j, v) for j, v in row.items() if j > k]
        for i, vi in rest:
            ri = a.setdefault(i, {})
            ri.pop(k, None)
            f = vi / d
            for j, vj in rest:
                if j >= i:
                    ri[j] = ri.get(j, 0.0) - f * vj
                    if j != i:
                        a.setdefault(j, {})[i] = ri[j]
            work += len(rest)
        if work > budget:
            return "budget"
    return None


def check_symmetric(A, name, where):
    rows = sparse_rows(A)
    for i, row in rows.items():
        for j, v in row.items():
            w = rows.get(j, {}).get(i, QQ(0))
            if w != v:
                raise InputError(f"{where}: {name} is not symmetric: entry ({i + 1}, {j + 1}) is {v} "
                                 f"but ({j + 1}, {i + 1}) is {w}")


def d_number(key, where):
    try:
        return int(key[2:])
    except ValueError:
        raise InputError(f"{where}: modification matrix {key!r} must be named D_<element number>") from None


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
        ``{dof: value}`` (DOF 1-based, or labels of ``labels``): the load,
        when ``f`` is not given.
    digits : int, optional
        Round floats to this many significant digits before the exact
        conversion (module docstring); ``None`` converts them exactly.
    where : str
        The source, for messages (e.g. the file name).
    """
    check_digits(digits)
    where = where or name
    mats = {}
    for key, A in (("M", M), ("K", K), ("C", C)):
        if A is None:
            continue
        Aq = A if isinstance(A, DomainMatrix) else to_domain(A, digits, f"{where}: {key}")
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
        check_symmetric(Aq, key, where)
    check_physical(mats["M"], mats["K"], where)  # before anything of size N is built
    if labels is not None:
        labels = tuple(str(x) for x in labels)
        if len(labels) != N:
            raise InputError(f"{where}: {len(labels)} DOF labels for N = {N} DOF")
        check_labels(labels, where)  # a label twice, or "3" on DOF 1: refused here, naming the file
    if f is not None:
        fq = f if isinstance(f, DomainMatrix) else to_domain(f, digits, f"{where}: f")
        if fq.shape == (1, N) and N != 1:
            fq = fq.transpose()
        if fq.shape != (N, 1):
            raise InputError(f"{where}: the load f has shape {fq.shape}, expected {N} entries (N = {N})")
        if fq.is_zero_matrix:  # as a TOML model without a load: nothing is excited, every x_k is 0
            raise InputError(f"{where}: the load f is zero: the structure is not excited")
        if load:
            raise InputError(f"{where}: both a load vector f and point loads are given")
    elif load:
        col = {}
        lab = {x: k for k, x in enumerate(labels or (), 1)}
        for dof, value in load.items():
            d = lab.get(dof.strip()) if isinstance(dof, str) else dof
            if d is None and isinstance(dof, str) and dof.strip().isdigit():
                d = int(dof)
            if isinstance(d, bool) or not isinstance(d, int) or not 1 <= d <= N:
                raise UnknownDOFError(f"{where}: a load names DOF {dof!r}; DOF are 1..{N}"
                                      + (" or a DOF label" if labels is not None else ""))
            if d - 1 in col:
                raise InputError(f"{where}: two loads on DOF {dof!r}")
            col[d - 1] = {0: as_rational(value, f"load on DOF {dof}", bounded=True)}
        fq = DomainMatrix(col, (N, 1), QQ)
        if fq.is_zero_matrix:
            raise InputError(f"{where}: the point loads are all zero: the structure is not excited")
    else:
        raise InputError(f"{where}: no load: give f (a vector of N = {N} entries) or point loads")
    s = Structure(M=mats["M"], K=mats["K"], f=fq, C=mats.get("C"), labels=labels, name=name)
    for n, Dn in sorted((D or {}).items()):
        Dq = Dn if isinstance(Dn, DomainMatrix) else to_domain(Dn, digits, f"{where}: D_{n}")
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
        D = to_domain(D, None, where)
    if D.shape != (N, N):
        raise InputError(f"{where} is {D.shape[0]} x {D.shape[1]}, expected {N} x {N} (the model's N)")
    if D.domain != QQ:
        raise InputError(f"{where} must be over QQ, got {D.domain}")
    check_symmetric(D, "D", where)
    rows = sparse_rows(D)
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
                     elements=tuple(structure.elements) + (e,), name=structure.name, units=structure.units)

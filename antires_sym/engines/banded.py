"""Exact solves of large banded (sparse) impedances over QQ, with a work estimate.

A beam chain's impedance Z(w) = K - w^2 M is banded: an element couples the
four DOF (w1, theta1, w2, theta2), so the half-bandwidth is 3 with the
natural numbering.  A dense exact solve (``fmpq_mat.solve``, also with
``algorithm="dixon"``) costs O(N^3) operations on numbers of ~N digits and
takes about 15 s at N = 1000; this module solves Z X = B in O(N b (b + m))
operations instead (b the bandwidth, m the number of right-hand sides), which
is what :class:`~antires_sym.impedance.Receptance` needs: R f and a few
columns R[:, dofs].

Algorithm (fraction-free, integer only, no gcd in the elimination):

1. Rows are reordered by reverse Cuthill-McKee when that narrows the band
   (the helicopter's hub spring couples DOF 11 and 33, for instance).
2. Each row of [Z | B] is multiplied by the lcm of its denominators, giving
   an integer system A X = B' with the same solution.
3. Bareiss elimination restricted to the band.  Bareiss' step
   a_ij <- (p_k a_ij - a_ik a_kj) / p_(k-1) (exact division, p_k the k-th
   pivot) keeps every entry a minor of A, so entries grow linearly (about
   N x digits per entry) instead of doubling.  A row that has a zero in the
   pivot column is only multiplied by p_k / p_(k-1); over the steps it stays
   outside the band these factors telescope to p_(k-1) / p_s, so such rows
   are scaled once, lazily, when the band reaches them.  A zero pivot (Z is
   indefinite above the first natural frequency) is handled by a row
   exchange inside the band; no pivot anywhere in the column means Z is
   singular.
4. Fraction-free back substitution: y = det(A) x is an integer vector
   (Cramer), y_i = (det b'_i - sum_j u_ij y_j) / u_ii exactly.
5. x = y / det, reduced once per entry.

The exact result is large: every entry of R is a ratio of two numbers of up
to ``det_digits`` digits (Hadamard's bound on det A).  :func:`estimate`
reports N, the bandwidth, the digit growth, the size of the result and the
expected time *before* any work is done, and :func:`check` refuses a solve
above the limits in force (:mod:`antires_sym.work`: ``--max-seconds``,
``--max-megabytes``; :class:`~antires_sym.errors.WorkLimitError`).
"""

import math
from dataclasses import dataclass

import flint
from sympy import QQ
from sympy.polys.matrices import DomainMatrix
from sympy.polys.matrices._dfm import DFM

from .. import work
from ..errors import InputError, ResonanceError, WorkLimitError

__all__ = [
    "DEFAULT_MAX_MEGABYTES",
    "BANDED_MIN_N",
    "WorkEstimate",
    "estimate",
    "check",
    "solve_banded",
    "use_banded",
    "eliminate",
]

DEFAULT_MAX_MEGABYTES = work.DEFAULT_MAX_MEGABYTES
"""Default limit on the estimated size of an exact solution (MB of numerators
and denominators).  N = 1000 beam chain, 9 columns: about 35 MB."""

# Time models of the two exact solvers, fitted on the reference machine (work.REFERENCE) to
# beam chains of N = 200..800 with 7 right-hand sides (benchmarks/bench_large.py prints them
# beside the measured times).  Banded Bareiss: N lo (lo + up + 1 + m) updates of entries whose
# size grows to det_digits, each costing about (digits / 1000)^1.75 (GMP multiplication and exact
# division at these sizes, and the reduction of the solution to lowest terms).  Dense flint (Dixon
# lifting): N^2 m det_digits word operations.  The banded constants were refitted on the solve
# alone, beam chains N = 1000 and 2000, 7 columns (benchmarks/bench_memory.py, CPU, 2026-12-20,
# load 3-5: 4.4-4.8 s and 31.1 s, a ratio of 6.75 for N and the digits doubled, so the power 1.75
# and not 1.4; the constant from N = 2000 scaled to the idle machine, x 0.91, the ratio of the
# README's idle all-DOF figure to this run's): the power 1.4 made N = 2000 1.7x and N = 4000 1.8x low.
_BANDED_SECONDS = 3.2e-6
_BANDED_POWER = 1.75
_DENSE_SECONDS = 2.7e-10

BANDED_MIN_N = 120
"""Below this size the dense flint solve is as fast and is used instead."""

_BYTES_PER_DIGIT = math.log2(10) / 8
# Peak memory of a solve over the size of its exact result (2 N columns det_digits digits): the
# elimination's rows of growing integers and the back substitution's fractions before their
# reduction.  Peak RSS of the solve above the process's start / that size, beam chains, 7
# columns (benchmarks/bench_memory.py, 2026-12-20): banded 2.2 (N = 1000) and 2.17 (N = 2000),
# dense (flint) 2.85 (N = 1000).
_PEAK_OVER_RESULT = {"banded": 2.2, "dense": 2.9}


def _rows(Z):
    """Z as a list of {col: QQ} dicts (sparse rows)."""
    sdm = Z.to_sdm() if hasattr(Z, "to_sdm") else Z.to_sparse().rep
    N = Z.shape[0]
    return [dict(sdm.get(i, {})) for i in range(N)]


def _bands(rows, order=None):
    """(lower, upper) half-bandwidths of the rows, optionally in a symmetric order."""
    lo = up = 0
    if order is None:
        for i, r in enumerate(rows):
            if r:
                lo, up = max(lo, i - min(r)), max(up, max(r) - i)
        return lo, up
    pos = [0] * len(order)
    for new, old in enumerate(order):
        pos[old] = new
    for i, r in enumerate(rows):
        if r:
            cols = [pos[j] for j in r]
            lo, up = max(lo, pos[i] - min(cols)), max(up, max(cols) - pos[i])
    return lo, up


def _reverse_cuthill_mckee(rows):
    """The reverse Cuthill-McKee order of the pattern of Z + Z^T (``rows``: the column indices of each row).

    The permutation of :func:`scipy.sparse.csgraph.reverse_cuthill_mckee` (``symmetric_mode=True`` on the
    pattern of Z + Z^T), step for step: each connected component from the lowest-degree node left (NumPy's
    ``argsort`` of the degrees, as SciPy sorts them; the diagonal counts twice, as there), each node's
    unvisited neighbours in increasing index, sorted stably by degree.  Without SciPy, whose import costs
    more than the reordering of a model this size (``tests/test_zeros.py`` compares the two); the exact
    engines and the pencil of :mod:`antires_sym.zeros` share it.
    """
    import numpy as np

    N = len(rows)
    sym = [set() for _ in range(N)]
    for i, r in enumerate(rows):
        for j in r:
            sym[i].add(j)
            sym[j].add(i)
    adjacent = [sorted(n) for n in sym]
    degree = [len(n) + (i in n) for i, n in enumerate(sym)]
    inds = np.argsort(np.array(degree, dtype=np.int32)).astype(np.int32)
    rev = np.argsort(inds).astype(np.int32).tolist()
    inds = inds.tolist()
    order = []
    for seed in list(inds):
        if inds[rev[seed]] == -1:
            continue
        order.append(seed)
        inds[rev[seed]] = -1
        start, end = len(order) - 1, len(order)
        while start < end:
            for i in order[start:end]:
                first = len(order)
                for j in adjacent[i]:
                    if inds[rev[j]] != -1:
                        inds[rev[j]] = -1
                        order.append(j)
                order[first:] = sorted(order[first:], key=degree.__getitem__)
            start, end = end, len(order)
        if len(order) == N:
            break
    return order[::-1]


def _ordering(rows):
    """A symmetric permutation (new position -> old index) and its bandwidths.

    Reverse Cuthill-McKee on the pattern of Z + Z^T (:func:`_reverse_cuthill_mckee`), kept only when
    it narrows the band; otherwise the identity.
    """
    N = len(rows)
    natural = _bands(rows)
    if N < 3 or max(natural) <= 3:  # a beam chain's band (3) is as narrow as reordering makes it
        return None, natural
    perm = _reverse_cuthill_mckee(rows)
    bands = _bands(rows, perm)
    if max(bands) < max(natural):
        return perm, bands
    return None, natural


@dataclass(frozen=True, repr=False)
class WorkEstimate(work.EstimateDisplay):
    """What an exact solve Z X = B will cost, known before it starts.

    Attributes
    ----------
    N : int
        Size of Z.
    columns : int
        Number of right-hand sides (R f and the receptance columns).
    lower, upper : int
        Half-bandwidths of Z in the order the banded solver uses.
    entry_digits : int
        Largest number of decimal digits of an entry of a row of Z scaled to
        integers (the input size).
    det_digits : int
        Hadamard's bound on the digits of det Z (integer-scaled): every
        entry of the solution is a ratio of numbers of at most about this
        many digits, which is the digit growth (about N x entry_digits / 2
        for a beam chain, against entry_digits at the input).
    megabytes : float
        Estimated peak memory of the solve (MB above the process's own): the
        exact solution, columns x N entries each a numerator and a
        denominator of det_digits digits, times the working set measured for
        ``method`` (:data:`_PEAK_OVER_RESULT`).
    method : str
        ``"banded"`` or ``"dense"`` (see :func:`use_banded`).
    seconds : float
        Expected CPU time of the solve (a model fitted on
        :data:`antires_sym.work.REFERENCE`; see :mod:`antires_sym.work`).
    """

    N: int
    columns: int
    lower: int
    upper: int
    entry_digits: int
    det_digits: int
    megabytes: float
    method: str
    seconds: float = 0.0

    @property
    def task(self):
        return f"exact {self.method} solve (N = {self.N}, {self.columns} right-hand side(s))"

    def describe(self):
        """One line for a user, printed before a long solve."""
        return (f"exact solve: N = {self.N}, {self.columns} right-hand side(s), {self.method} "
                f"(half-bandwidths {self.lower}/{self.upper}); entries of up to {self.entry_digits} digits "
                f"grow to up to {self.det_digits} digits (Hadamard bound); peak memory about "
                f"{self.megabytes:.1f} MB, about {work._duration(self.seconds)} (estimate)")

    def with_method(self, method):
        """The estimate of the same solve by ``method`` (``"banded"`` or ``"dense"``)."""
        from dataclasses import replace

        return replace(self, method=method, seconds=_seconds(method, self.N, self.lower, self.upper,
                                                             self.columns, self.det_digits),
                       megabytes=self.megabytes / _PEAK_OVER_RESULT[self.method] * _PEAK_OVER_RESULT[method])


def _seconds(method, N, lower, upper, columns, det_digits):
    if method == "banded":
        return _BANDED_SECONDS * N * max(lower, 1) * (lower + upper + 1 + columns) * \
            (det_digits / 1000) ** _BANDED_POWER
    return _DENSE_SECONDS * N * N * columns * det_digits


def _scaled_int_rows(rows):
    """Each row times the lcm of its denominators: (integer rows, scale per row)."""
    out, scales = [], []
    for r in rows:
        d = 1
        for v in r.values():
            q = int(v.denominator)
            if q != 1:
                d = d * q // math.gcd(d, q)
        out.append({j: int(v.numerator) * (d // int(v.denominator)) for j, v in r.items()})
        scales.append(d)
    return out, scales


def use_banded(Z, bands=None):
    """True when the banded solver is the better choice for Z (large and narrow band)."""
    N = Z.shape[0]
    if N < BANDED_MIN_N:
        return False
    if bands is None:
        _, bands = _ordering(_rows(Z))
    return sum(bands) + 1 <= N // 8


def estimate(Z, columns):
    """The :class:`WorkEstimate` of solving Z X = B with ``columns`` right-hand sides.

    Costs O(nnz(Z)): the bandwidth, the integer scaling of each row and the
    log of Hadamard's bound prod_i ||A_i||_2.

    Examples
    --------
    >>> from antires_sym.models import helicopter
    >>> from antires_sym.impedance import impedance
    >>> e = estimate(impedance(helicopter(), 60), 9)
    >>> e.N, e.method, e.det_digits > 100
    (44, 'dense', True)
    """
    rows = _rows(Z)
    _, bands = _ordering(rows)
    if Z.domain != QQ:  # QQ_I (damped): bound the modulus through the real and imaginary parts
        rows = [{(j, k): part for j, v in r.items() for k, part in enumerate((v.x, v.y)) if part}
                for r in rows]
    ints, _ = _scaled_int_rows(rows)
    entry = 1
    log10_det = 0.0
    for r in ints:
        if not r:
            continue
        big = max(abs(v) for v in r.values())
        entry = max(entry, len(str(big)))
        # log10 ||r||_2 (Hadamard), in floats without overflow: shift the integers down first
        shift = max(0, big.bit_length() - 500)
        s2 = sum(float(abs(v) >> shift) ** 2 for v in r.values())
        log10_det += 0.5 * math.log10(s2) + shift * math.log10(2)
    det_digits = max(1, int(math.ceil(log10_det)))
    N = Z.shape[0]
    mb = 2 * N * columns * det_digits * _BYTES_PER_DIGIT / 1e6 * (1 if Z.domain == QQ else 2)  # QQ_I: re, im
    method = "banded" if (Z.domain == QQ and use_banded(Z, bands)) else "dense"
    mb *= _PEAK_OVER_RESULT[method]
    return WorkEstimate(N, columns, bands[0], bands[1], entry, det_digits, mb, method,
                        _seconds(method, N, bands[0], bands[1], columns, det_digits))


def check(Z, columns, max_megabytes=None, *, what="Z(w)", method=None, max_seconds=None):
    """The estimate, or :class:`~antires_sym.errors.WorkLimitError` when it exceeds a limit.

    The limits are those in force (:func:`antires_sym.work.current_limits`:
    ``work.limits``, the CLI's ``--max-seconds`` / ``--max-megabytes``,
    ``$ANTIRES_MAX_SECONDS`` / ``$ANTIRES_MAX_MEGABYTES``, default 1024 MB and
    no time limit) unless given here; ``float("inf")`` disables one.
    ``method`` (``"banded"``/``"dense"``) estimates that solver instead of
    the one :func:`use_banded` would pick.  An estimate of
    :data:`antires_sym.work.REPORT_SECONDS` or more is reported.
    """
    e = estimate(Z, columns)
    if method is not None and method != e.method:
        e = e.with_method(method)
    try:
        return work.check(e, max_seconds=max_seconds, max_megabytes=max_megabytes)
    except WorkLimitError as exc:
        raise WorkLimitError(f"{what}: {exc}; use the float path (antires_sym.engines.sparse) or raise the "
                             "limit") from None


def solve_banded(Z, B, *, what="Z(w)", progress=None):
    """Solve Z X = B exactly over QQ for a banded (sparse) Z; the module docstring's algorithm.

    Parameters
    ----------
    Z : DomainMatrix over QQ, N x N (any format; sparse is cheapest)
    B : DomainMatrix over QQ, N x m
    progress : antires_sym.work.Progress, optional
        Told the fraction done as the elimination, the back substitution and
        the reduction to lowest terms proceed (weights from their measured
        shares: 35 %, 20 %, 45 %).

    Returns
    -------
    DomainMatrix over QQ (flint-backed when available), N x m.

    Raises
    ------
    ResonanceError
        Z is singular; ``what`` names it.

    Examples
    --------
    >>> from sympy import QQ
    >>> from sympy.polys.matrices import DomainMatrix
    >>> Z = DomainMatrix({0: {0: QQ(0), 1: QQ(1)}, 1: {0: QQ(1), 1: QQ(1, 2)}}, (2, 2), QQ)
    >>> solve_banded(Z, DomainMatrix({0: {0: QQ(1)}}, (2, 1), QQ)).to_Matrix().T
    Matrix([[-1/2, 1]])
    """
    if Z.domain != QQ or B.domain != QQ:
        raise InputError(f"the banded solver works over QQ, got {Z.domain} and {B.domain}")
    N, m = Z.shape[0], B.shape[1]
    if Z.shape != (N, N) or B.shape[0] != N:
        raise InputError(f"shapes {Z.shape} and {B.shape} do not match")
    rows = _rows(Z)
    brows = _rows(B)
    order, (lo, _) = _ordering(rows)
    if order is not None:
        pos = {old: new for new, old in enumerate(order)}
        rows = [{pos[j]: v for j, v in rows[old].items()} for old in order]
        brows = [brows[old] for old in order]
    # integer rows of [Z | B], one scale per row
    full = [dict(r) for r in rows]
    for i, b in enumerate(brows):
        for j, v in b.items():
            full[i][N + j] = v
    ints, _ = _scaled_int_rows(full)
    fz = flint.fmpz
    A, Bv = [], []
    for r in ints:
        A.append({j: fz(v) for j, v in r.items() if j < N and v != 0})
        Bv.append([fz(r.get(N + c, 0)) for c in range(m)])
    Y, det = eliminate(A, Bv, lo, fz(1), what=what, progress=progress)
    return _rational_matrix(Y, det, order, N, m, progress)


def eliminate(A, Bv, lo, one, *, what="Z(w)", progress=None):
    """Steps 3-4 of the module docstring over any exact integral domain: (Y, det) with Y = det A^-1 B.

    Parameters
    ----------
    A : list of dict
        The N rows of A as ``{column: entry}`` (nonzero entries only), lower
        half-bandwidth ``lo``; changed in place.
    Bv : list of list
        The N rows of B (m entries each); changed in place.
    one : ring element
        The ring's one: ``flint.fmpz(1)`` (integer solves) or
        ``flint.fmpz_poly([1])`` (polynomial entries: :mod:`antires_sym.zeros`
        eliminates K - lambda M over ZZ[lambda] once instead of solving at
        many lambda).  Entries need +, -, *, exact ``//`` and truthiness.
    progress : antires_sym.work.Progress, optional
        Told the fraction done (the elimination up to 35 %, the back
        substitution up to 55 %: :func:`solve_banded`'s shares).

    Returns
    -------
    (Y, det)
        ``det`` is det A up to the sign of the row exchanges, and ``Y`` (rows
        as lists) is ``det`` A^-1 B: an element of the ring (Cramer), with the
        same sign, so Y / det is A^-1 B.

    Raises
    ------
    ResonanceError
        A is singular (no pivot in a column); ``what`` names it.
    """
    N, m = len(A), len(Bv[0]) if Bv else 0
    stamp = [-1] * N       # row i holds a^(stamp[i]); p[-1] = 1
    piv = {-1: one}

    def bring(i, k):
        # row i to a^(k-1): multiply by p_(k-1) / p_stamp (Bareiss' telescoped scaling)
        s = stamp[i]
        if s == k - 1:
            return
        num, den = piv[k - 1], piv[s]
        A[i] = {j: v * num // den for j, v in A[i].items()}
        Bv[i] = [v * num // den if v else v for v in Bv[i]]
        stamp[i] = k - 1

    step = max(1, N // 100)
    for k in range(N):
        if progress is not None and k % step == 0:
            progress.update(0.35 * k / N)
        hi = min(N, k + lo + 1)
        bring(k, k)
        if not A[k].get(k):
            for i in range(k + 1, hi):
                if A[i].get(k):
                    bring(i, k)
                    A[k], A[i] = A[i], A[k]
                    Bv[k], Bv[i] = Bv[i], Bv[k]
                    break
            else:
                raise ResonanceError(f"{what} is singular: the structure resonates there")
        rk, bk = A[k], Bv[k]
        pk, pprev = rk[k], piv[k - 1]
        tail = [(j, v) for j, v in rk.items() if j > k]
        for i in range(k + 1, hi):
            aik = A[i].get(k)
            if not aik:
                continue
            bring(i, k)
            ri = A[i]
            aik = ri.pop(k)
            new = {j: v * pk for j, v in ri.items()}
            for j, v in tail:
                new[j] = new.get(j, 0) - aik * v
            A[i] = {j: v // pprev for j, v in new.items() if v}
            bi = Bv[i]
            Bv[i] = [(pk * bi[c] - aik * bk[c]) // pprev for c in range(m)]
            stamp[i] = k
        piv[k] = pk
    det = piv[N - 1]
    return _back_substitute(A, Bv, det, m, progress), det


def _back_substitute(A, Bv, det, m, progress=None):
    """y = det x from the fraction-free triangle: y_i = (det b_i - sum_j u_ij y_j) / u_ii."""
    N = len(A)
    Y = [None] * N
    step = max(1, N // 50)
    for i in range(N - 1, -1, -1):
        if progress is not None and i % step == 0:
            progress.update(0.35 + 0.2 * (N - i) / N)
        ri = A[i]
        acc = [det * v for v in Bv[i]]
        for j, u in ri.items():
            if j > i:
                yj = Y[j]
                for c in range(m):
                    if yj[c]:
                        acc[c] -= u * yj[c]
        pi = ri[i]
        Y[i] = [a // pi for a in acc]
    return Y


def _rational_matrix(Y, det, order, N, m, progress=None):
    """x = y / det as a flint-backed DomainMatrix, rows back in the caller's order."""
    X = flint.fmpq_mat(N, m)
    fq = flint.fmpq
    # det carries the row scales (prod of the lcms), and most y share that factor
    # with it: dividing it out first (one gcd, then a cheap divisibility test per
    # entry) makes the per-entry gcd of fmpq's canonical form act on smaller numbers
    first = next((v for y in Y for v in y if v), None)
    G = flint.fmpz(1) if first is None else flint.fmpz.gcd(det, first)
    detG = det // G
    step = max(1, N // 50)
    for new in range(N):
        if progress is not None and new % step == 0:
            progress.update(0.55 + 0.45 * new / N)
        old = order[new] if order is not None else new
        y = Y[new]
        for c in range(m):
            v = y[c]
            if v:
                X[old, c] = fq(v // G, detG) if v % G == 0 else fq(v, det)
    return DomainMatrix.from_rep(DFM(X, (N, m), QQ))

"""Multimodular exact engine for Method 1 on large banded models (paper Eqs. 12-17, modulo primes).

The exact engine (:mod:`~antires_sym.methods.modification`) solves Z X = [f, E_m] over
QQ, where every entry of the solution is a ratio of numbers of ~N x digits
(N = 1000: ~4350 digits); the cost is in those big rationals (the
elimination, the back substitution and, mostly, reducing N x (1 + n) results
to lowest terms).  Here the same Delta and g_k are found exactly without
ever forming a big rational:

1. **Integer form.**  Each row i of [Z | D | f] is scaled by the lcm s_i of
   its denominators: A0 = S Z, A1 = S E D E^T, b = S f, integers; the
   unit columns of R[:, m] become s_i e_i.  Then

       P(alpha)   = det(A0 + alpha A1)          = det(A0) Delta(alpha),
       Q_k(alpha) = det(A0 + alpha A1 | b -> column k) = det(A0) g_k(alpha),

   integer polynomials of degree <= r = rank D (Cramer's rule; Delta(alpha)
   = det(Z + alpha D) / det Z by Sylvester's identity), so Delta = P / P(0)
   and g_k = Q_k / P(0).
2. **Modulo a prime p** (26-bit primes, so that every product of two
   residues is exact in float64 and NumPy works on all primes at once, one
   prime per array lane): a division-free elimination in the band of A0
   (row_i <- p_k row_i - a_ik row_k, the pivot p_k != 0 found by a row
   exchange inside the band), with the right-hand sides b and s_i e_i, i in
   m; det(A0) = +/- prod_k u_kk^(1 - n_k) (n_k the rows scaled at step k);
   back substitution (the pivots inverted together, Montgomery's trick) for
   the rows of the DOF asked for and of m only downwards from the first of
   them.  Then Method 1 itself in F_p: G = F R[m, m] C, w = F (R f)[m],
   Faddeev-LeVerrier (:mod:`~antires_sym.engines.leverrier`'s recursion, division by
   k in F_p), g_k = x0_k Delta - alpha R[k, m] C U(alpha), and P = det(A0)
   Delta, Q_k = det(A0) g_k mod p.  A prime that divides det(A0) (Z is
   singular mod p) or a denominator of C, F is replaced by another; when
   primes whose product exceeds 2 H all divide det(A0), det(A0) = 0 and Z is
   singular (:class:`~antires_sym.errors.ResonanceError`), decided exactly.
3. **Chinese remaindering** of the coefficients over enough primes that
   their product M exceeds 2 H, with H Hadamard's bound on every
   coefficient (Cauchy's estimate on |alpha| = 1 and Hadamard's inequality
   row by row): for every coefficient c of P or of any Q_k,

       |c| <= max_{|alpha| = 1} |det| <= prod_i sqrt(sum_j (|A0_ij| + |A1_ij|)^2 + b_i^2) = H,

   so the symmetric residue modulo M *is* c: the result is exact, not
   probabilistic (no early termination, no random primes).

This is not an evaluation at r + 1 points followed by interpolation (the
other multimodular route to Delta and g_k): modulo p the receptance columns do not depend on alpha,
so one elimination per prime with 1 + n right-hand sides replaces r + 1
eliminations per prime (with r = 4, n = 6 that is about 2.5 times less
work); the reconstruction is the same.  The cost is O(N) primes x N steps x
b (b + n) operations, O(N^2): N = 1000 in about half a second, N = 4000 in
a few seconds (``benchmarks/bench_large.py``).

The elimination has two kernels with the same arithmetic and results (==):
the NumPy reference, and the same loops compiled by numba when it is installed
(:mod:`~antires_sym.engines._modp_numba`, the ``fast`` extra; its machine code is
cached and loaded without numba by :mod:`~antires_sym.engines._modp_native`), which
``kernel="auto"`` takes where its estimate, its fixed cost included, is the
lower (:func:`kernel`).

Only the numerators of the DOF named in ``dofs`` are computed; the others
are built on first access, each by a new run for that DOF (name every DOF
you need).  Undamped structures only (Z over QQ); a damped one uses the
receptance engine.
"""

import math
from dataclasses import dataclass

import flint
from sympy import QQ

from .. import work
from ..errors import InputError, NotSupportedError, ResonanceError
from . import banded
from .modp import PRIME_BITS, _canonical, _crt, _inv, _matmul, _mul, _pow, _qq_mod, _reduce, _residues, primes
from .multimodular_cost import MultimodularEstimate, _megabytes, _numba_wins, _plan, _seconds

__all__ = ["PRIME_BITS", "primes", "MultimodularEstimate", "estimate", "delta_and_numerators", "response",
           "use_multimodular", "MULTIMODULAR_MIN_N", "build_kernel"]

MULTIMODULAR_MIN_N = 120
"""``engine="auto"`` uses this engine for a narrow-band Z of at least this many DOF."""


# -- the integer system ---------------------------------------------------------------------

@dataclass(frozen=True)
class _System:
    """The row-scaled integer system in the solver's (banded) order."""

    N: int
    lo: int
    up: int
    order: object          # new position -> old index, or None
    pos: object            # old index -> new position
    A0: list               # integer rows {col: int}, new order
    rhs: list              # per new row: {rhs column: int}; column 0 is b, 1 + t is s_i e_i of m[t]
    m_pos: tuple           # new positions of the modified DOF
    bound_bits: float      # log2 of Hadamard's bound H


def _integer_system(Z, m_idx, D, f):
    """A0 = S Z, the right-hand sides [S f, s_i e_i] and log2 H, in the banded order."""
    N = Z.shape[0]
    rows = banded._rows(Z)
    Dl = D.to_list()
    Drows = {}
    for a, i in enumerate(m_idx):
        Drows[i] = {m_idx[b]: v for b, v in enumerate(Dl[a]) if v}
    fcol = {i: r[0] for i, r in enumerate(banded._rows(f)) if r.get(0)}
    pattern = [dict(r) for r in rows]
    for i, r in Drows.items():
        for j in r:
            pattern[i].setdefault(j, QQ(1))
    order, (lo, up) = banded._ordering(pattern)
    pos = list(range(N)) if order is None else [0] * N
    if order is not None:
        for new, old in enumerate(order):
            pos[old] = new
    m_set = {i: t for t, i in enumerate(m_idx)}
    A0, rhs = [None] * N, [None] * N
    log2H = 0.0
    for i in range(N):
        den = 1
        for v in list(rows[i].values()) + list(Drows.get(i, {}).values()) + ([fcol[i]] if i in fcol else []):
            q = int(v.denominator)
            if q != 1:
                den = den * q // math.gcd(den, q)
        a0 = {pos[j]: int(v.numerator) * (den // int(v.denominator)) for j, v in rows[i].items()}
        a1 = {pos[j]: int(v.numerator) * (den // int(v.denominator)) for j, v in Drows.get(i, {}).items()}
        b = int(fcol[i].numerator) * (den // int(fcol[i].denominator)) if i in fcol else 0
        r = {0: b} if b else {}
        if i in m_set:
            r[1 + m_set[i]] = den
        A0[pos[i]] = {j: v for j, v in a0.items() if v}
        rhs[pos[i]] = r
        s2 = sum((abs(a0.get(j, 0)) + abs(a1.get(j, 0))) ** 2 for j in set(a0) | set(a1)) + b * b
        if s2 == 0:
            raise ResonanceError("Z(w) has a zero row: the structure is singular there")
        log2H += 0.5 * math.log2(s2)
    m_pos = tuple(pos[i] for i in m_idx)
    return _System(N, lo, up, order, pos, A0, rhs, m_pos, log2H)


# -- one batch of primes --------------------------------------------------------------------

KERNELS = ("auto", "numpy", "numba")
"""The per-prime elimination: the NumPy reference, or the same arithmetic compiled by numba (optional)."""


def kernel(name="auto"):
    """``name`` checked (one of :data:`KERNELS`); ``"numba"`` needs numba, the ``fast`` extra.

    ``"auto"`` is decided per run by the time model (:func:`estimate`): numba
    when it is installed and its elimination, with its fixed cost (counted
    until the kernel has been loaded in this process: the load of its cached
    machine code, or numba's compilation on an installation's first run), is
    estimated faster than NumPy's; otherwise NumPy, the reference.  Both give
    the same Delta and g_k (==).  Checking ``"numba"`` does not import numba.

    Raises
    ------
    MissingDependencyError
        ``"numba"`` without numba installed (the message names the extra).

    Examples
    --------
    >>> kernel("numpy")
    'numpy'
    """
    from .. import _optional

    if name not in KERNELS:
        raise InputError(f"unknown kernel {name!r}; choose one of {', '.join(KERNELS)}")
    if name == "numba" and not _optional.available("numba"):  # not imported: the kernel runs without it
        _optional.require("numba", "fast")                    # (_modp_native): the error naming the extra
    return name


def build_kernel():
    """Make the numba kernel ready now: built once per installation and machine (9-12 s), else loaded.

    ``kernel="auto"`` counts the build in the estimate of the run that would
    pay it, so it takes numba before the build only for a run large enough
    to repay it at once (a chain, tip DOF: N of about 10^4); calling this
    once after ``pip install "antires_sym[fast]"`` makes numba the choice
    from N of about 600 (a chain, tip DOF) in every later process.  Returns
    how this process runs the kernel: ``"built object"`` or ``"cached
    object"`` (its machine code, loaded without importing numba), or
    ``"numba's own cache (why)"`` where no safe object code could be made.

    Raises
    ------
    MissingDependencyError
        numba is not installed (the message names the ``fast`` extra).

    Examples
    --------
    >>> build_kernel() in ("built object", "cached object")  # doctest: +SKIP
    True
    """
    from . import _modp_native

    kernel("numba")
    _modp_native._kernel()
    return _modp_native.how()


def _eliminate(sy, vals, vid, bid, live, nb, kmin, rows_out, P, progress=None, frac=(0.0, 1.0), kernel="numpy"):
    """Forward elimination and back substitution for the lanes (primes) P.

    ``live[k]`` is the number of right-hand-side columns (sorted by their
    first nonzero row) that can be nonzero in the window of step k: the
    others are still zero and are not updated.  Returns (ok, det, X): ok (L,)
    bool (False where Z is singular mod p), det(A0) mod p (L,), and X
    (len(rows_out), nb, L) the solution at the rows ``rows_out`` (positions
    >= kmin), symmetric residues.
    """
    import numpy as np

    from .modp import _SUMMANDS

    N, lo, up = sy.N, sy.lo, sy.up
    Wc = lo + up + 1
    T = Wc + nb                                    # matrix columns, then the right-hand sides
    L = P.shape[0]
    p, ip = P, 1.0 / P
    pint = P.astype(np.int64)
    res = _residues(vals, P)                       # (n_values, L); row 0 is the value 0
    if kernel == "numba":
        from . import _modp_native

        out = _modp_native.eliminate(res, vid, bid, live, N, lo, up, nb, kmin, rows_out, P)
        if progress is not None:
            progress.update(frac[1])
        return out
    # window: rows k..k+lo; matrix columns k..k+Wc-1 (relative), then the nb right-hand sides
    W = np.zeros((lo + 1, T, L))
    Wn = np.zeros_like(W)
    for i in range(min(lo + 1, N)):
        shift = lo - i                             # row i's columns i - lo .. i + up, relative to k = 0
        W[i, :Wc - shift] = res[vid[i]][shift:]
        W[i, Wc:] = res[bid[i]]
    ok = np.ones(L, dtype=bool)
    sign = np.ones(L)
    dprod = np.ones(L)                             # prod_k u_kk
    full = np.ones(L)                              # prod_k u_kk over the steps that scale lo rows
    last = N - 1 - lo                              # steps k <= last scale lo rows; step k > last, N - 1 - k
    tail = []
    keep = N - kmin
    U = np.zeros((keep, T, L), dtype=np.int32)     # the triangle's rows kmin.., with their right-hand sides
    step = max(1, N // 100)
    f0, f1 = frac
    for k in range(N):
        if progress is not None and k % step == 0:
            progress.update(f0 + (f1 - f0) * 0.7 * k / N)
        rows = min(lo, N - 1 - k)                  # rows below the pivot inside the matrix
        piv = W[0, 0]
        zero = piv == 0
        if zero.any():
            for lane in np.nonzero(zero)[0]:
                for i in range(1, rows + 1):
                    if W[i, 0, lane] != 0:
                        W[[0, i], :, lane] = W[[i, 0], :, lane]
                        sign[lane] = -sign[lane]
                        break
                else:  # the whole column is zero below the diagonal: singular mod p
                    ok[lane] = False
                    W[0, 0, lane] = 1.0
            piv = W[0, 0]
        dprod = _mul(dprod, piv, p, ip)
        if k == last:
            full = dprod.copy()
        elif k > last and rows:
            tail.append((piv.copy(), rows))
        if k >= kmin:
            U[k - kmin] = W[0]
        if rows:
            c = Wc + live[k]                       # columns 1..c-1 can be nonzero
            a = W[1:rows + 1, 0]                   # (rows, L)
            x = piv * W[1:rows + 1, 1:c]
            x -= a[:, None] * W[0, 1:c][None]
            _reduce(x, p, ip)
            Wn[:rows, :Wc - 1] = x[:, :Wc - 1]
            Wn[:rows, Wc - 1] = 0.0
            Wn[:rows, Wc:c] = x[:, Wc - 1:]
            Wn[:rows, c:] = 0.0
        nxt = k + lo + 1
        if nxt < N:
            Wn[lo, :Wc] = res[vid[nxt]]
            Wn[lo, Wc:] = res[bid[nxt]]
        W, Wn = Wn, W
    # det(U) = det(A0) prod_k p_k^(n_k) (+/-): n_k = lo for k <= last, N - 1 - k after
    scale = _pow(full, np.full(L, lo, dtype=np.int64), p, ip) if last >= 0 else np.ones(L)
    for pk, n_k in tail:
        scale = _mul(scale, _pow(pk, np.full(L, n_k, dtype=np.int64), p, ip), p, ip)
    det = _mul(_mul(dprod, _inv(scale, p, ip, pint), p, ip), sign, p, ip)
    # back substitution on the stored rows, the diagonal inverted at once (Montgomery's trick)
    diag = U[:, 0].astype(np.float64)
    pre = np.empty_like(diag)
    acc = np.ones(L)
    for i in range(keep):
        pre[i] = acc
        acc = _mul(acc, diag[i], p, ip)
    inv_all = _inv(acc, p, ip, pint)
    inv = np.empty_like(diag)
    for i in range(keep - 1, -1, -1):
        inv[i] = _mul(inv_all, pre[i], p, ip)
        inv_all = _mul(inv_all, diag[i], p, ip)
    want = {}
    for t, r in enumerate(rows_out):  # a row may be asked for twice (a modified DOF that is also asked for)
        want.setdefault(r - kmin, []).append(t)
    X = np.zeros((len(rows_out), nb, L))
    R = 64 + Wc                                    # buf[top:top + Wc - 1] holds x of rows i + 1 .. i + Wc - 1
    buf = np.zeros((R, nb, L))
    top = R
    for i in range(keep - 1, -1, -1):
        if progress is not None and i % step == 0:
            progress.update(f0 + (f1 - f0) * (0.7 + 0.3 * (keep - i) / keep))
        Ui = U[i].astype(np.float64)
        span = min(Wc, keep - i)
        acc = Ui[Wc:]                              # (nb, L), a fresh array
        for j0 in range(1, span, _SUMMANDS):  # at most _SUMMANDS products between two reductions
            j1 = min(span, j0 + _SUMMANDS)
            acc -= np.einsum("jl,jcl->cl", Ui[j0:j1], buf[top + j0 - 1:top + j1 - 1])
            if j1 < span:
                _reduce(acc, p, ip)
        x = _mul(_reduce(acc, p, ip), inv[i][None], p, ip)
        if top == 0:
            buf[R - Wc + 1:] = buf[:Wc - 1]
            top = R - Wc + 1
        top -= 1
        buf[top] = x
        for t in want.get(i, ()):
            X[t] = x
    return ok, det, X


def _value_ids(sy, nb):
    """Distinct integer values, and per row their ids at relative columns and right-hand sides."""
    import numpy as np

    N, lo, up = sy.N, sy.lo, sy.up
    Wc = lo + up + 1
    ids = {0: 0}
    vals = [0]

    def vid_of(v):
        i = ids.get(v)
        if i is None:
            i = ids[v] = len(vals)
            vals.append(v)
        return i

    vid = np.zeros((N, Wc), dtype=np.int64)
    bid = np.zeros((N, nb), dtype=np.int64)
    first = [N] * nb
    for r in range(N):
        for j, v in sy.A0[r].items():
            vid[r, j - r + lo] = vid_of(v)
        for c, v in sy.rhs[r].items():
            bid[r, c] = vid_of(v)
            first[c] = min(first[c], r)
    # right-hand sides in the order of their first nonzero row: at step k the window (rows
    # k..k+lo) can hold nonzeros only in those that start at or above row k + lo
    perm = sorted(range(nb), key=lambda c: first[c])
    bid = bid[:, perm]
    starts = np.array([first[c] for c in perm])
    live = np.searchsorted(starts, np.arange(N) + lo, side="right")
    return vals, vid, bid, live, perm


# -- Method 1 modulo p ----------------------------------------------------------------------

def _method1_mod(Xm, Xk, Cq, Fq, r, P):
    """Method 1 modulo each prime, from the rows Xm (n, 1 + n, L) of m and Xk (k, 1 + n, L) asked for.

    Returns (Delta (r + 1, L), numerators (k, r + 1, L), bad (L,)): ascending coefficients mod p.
    """
    import numpy as np

    p, ip = P, 1.0 / P
    pint = P.astype(np.int64)
    L = P.shape[0]
    bad = np.zeros(L, dtype=bool)

    def modmat(M):
        out = np.zeros((len(M), len(M[0]), L))
        for i, row in enumerate(M):
            for j, v in enumerate(row):
                if v:
                    out[i, j], b = _qq_mod(v, P)
                    bad[b] = True
        return out

    Cm, Fm = modmat(Cq), modmat(Fq)                # n x r, r x n
    Rmm = Xm[:, 1:]                                # (n, n, L): R[m, m]
    x0m = Xm[:, 0]                                 # (n, L): (R f)[m]
    G = _matmul(_matmul(Fm, Rmm, p, ip), Cm, p, ip)   # r x r x L
    w = _matmul(Fm, x0m[:, None], p, ip)[:, 0]        # r x L
    # Faddeev-LeVerrier in F_p (leverrier.py): B_0 = I, c_k = -tr(G B_(k-1)) / k, B_k = G B_(k-1) + c_k I
    eye = np.zeros((r, r, L))
    for i in range(r):
        eye[i, i] = 1.0
    Bk, c, cols = eye, [np.ones(L)], []
    for k in range(1, r + 1):
        cols.append(_matmul(Bk, w[:, None], p, ip)[:, 0])
        GB = _matmul(G, Bk, p, ip)
        tr = np.zeros(L)
        for i in range(r):
            tr = _reduce(tr + GB[i, i], p, ip)
        ck = _mul(-tr, _inv(np.full(L, float(k)), p, ip, pint), p, ip)
        c.append(ck)
        Bk = _reduce(GB + ck[None, None] * eye, p, ip)
    Delta = np.stack([ck if k % 2 == 0 else -ck for k, ck in enumerate(c)])
    Ucols = [col if k % 2 == 0 else -col for k, col in enumerate(cols)]
    U = np.stack(Ucols, axis=1)                    # r x r x L: column k is the alpha^k coefficient
    CU = _matmul(Cm, U, p, ip)                     # n x r x L
    out = np.zeros((Xk.shape[0], r + 1, L))
    for t in range(Xk.shape[0]):
        x0k = Xk[t, 0]
        Pk = _matmul(Xk[t, 1:][None], CU, p, ip)[0]   # r x L: R[k, m] C U
        out[t, 0] = _mul(x0k, Delta[0], p, ip)
        for j in range(1, r + 1):
            out[t, j] = _reduce(_mul(x0k, Delta[j], p, ip) - Pk[j - 1], p, ip)
    return Delta, out, bad


def _kernel_for(name, sy, nb, kmin, count, lanes):
    """The kernel that runs for ``name``: ``"auto"`` takes numba (when installed) where it is estimated faster."""
    from .. import _optional

    if name != "auto":
        return kernel(name)
    if not _optional.available("numba"):
        return "numpy"
    return "numba" if _numba_wins(sy, nb, kmin, count, lanes) else "numpy"


def use_multimodular(Z):
    """True when ``engine="auto"`` takes this engine: Z over QQ, large, narrow band."""
    return Z.domain == QQ and Z.shape[0] >= MULTIMODULAR_MIN_N and banded.use_banded(Z)


def _prepare(structure, modification, w, dofs):
    from ..impedance import impedance
    from .rank import rank_factor

    if structure.damped:
        raise NotSupportedError(f"{structure.name} is damped (Z over QQ_I): the multimodular engine works over QQ; "
                                "use engine='dense' or 'banded'")
    m, D = modification.matrix(structure, w)
    F, pivots = rank_factor(D)
    r = len(pivots)
    if r == 0:
        raise InputError(f"the modification ({modification.describe()}) changes nothing: D = 0")
    n = len(m)
    C = D.extract(list(range(n)), list(pivots))
    Z = impedance(structure, w)
    m_idx = [d - 1 for d in m]
    sy = _integer_system(Z, m_idx, D, structure.f)
    rows_k = [sy.pos[structure.dof_index(d)] for d in dofs]
    kmin = min(list(sy.m_pos) + rows_k)
    return m, D, C.to_list(), F.to_list(), r, n, sy, rows_k, kmin


def estimate(structure, modification, w, dofs=None, *, kernel="auto"):
    """The :class:`MultimodularEstimate` of :func:`response` (costs O(nnz(Z))); ``dofs`` 1-based, None for all.

    Examples
    --------
    >>> from antires_sym.models.chain import beam_chain
    >>> from antires_sym.methods.modification import Modification
    >>> s, mod = beam_chain(500), Modification((250, 251))
    >>> tip, every = estimate(s, mod, 60, dofs=[999]), estimate(s, mod, 60)
    >>> (tip.dofs, every.dofs), every.megabytes > tip.megabytes and every.seconds > tip.seconds
    ((1, 1000), True)
    """
    dofs = list(range(1, structure.N + 1)) if dofs is None else list(dict.fromkeys(dofs))
    _, _, _, _, r, n, sy, rows_k, kmin = _prepare(structure, modification, w, dofs)
    return _estimate(sy, 1 + n, kmin, r, len(rows_k), kernel)


def _estimate(sy, nb, kmin, r, k, kernel="auto"):
    count, lanes, per_lane = _plan(sy, nb, kmin, k, r)
    kern = _kernel_for(kernel, sy, nb, kmin, count, lanes)
    return MultimodularEstimate(sy.N, sy.lo, sy.up, nb, sy.N - kmin, math.ceil(sy.bound_bits), count,
                                math.ceil(count / lanes), _seconds(sy, nb, kmin, count, lanes, r, k, kern),
                                _megabytes(sy, count, lanes, per_lane, r, k), kern, k)


_CRT_VALUES = 4096
"""Values per call of :func:`~antires_sym.engines.modp._crt` (its Python lists: ~40 bytes x primes x values)."""


def _crt_batch(res, ps):
    """One batch's residues (primes x values, int64) combined: ``(M_b, [x mod M_b, symmetric])``."""
    xs = []
    for a in range(0, res.shape[1], _CRT_VALUES):
        xs += _crt(res[:, a:a + _CRT_VALUES], ps)
    Mb = flint.fmpz(1)
    for q in ps:
        Mb *= q
    return Mb, xs


def _merge(parts):
    """The batches' ``(M_b, x_b)`` merged by a product tree: each value modulo prod M_b, symmetric.

    x = x1 + M1 ((x2 - x1) M1^-1 mod M2) is x1 mod M1 and x2 mod M2 for any
    residues x1, x2 (symmetric or not); the moduli are products of distinct primes.
    """
    while len(parts) > 1:
        nxt = []
        for a in range(0, len(parts) - 1, 2):
            (M1, x1), (M2, x2) = parts[a], parts[a + 1]
            parts[a] = parts[a + 1] = None         # each level is freed as the next is built
            inv = pow(M1 % M2, -1, M2)
            nxt.append((M1 * M2, [u + M1 * (((v - u) * inv) % M2) for u, v in zip(x1, x2, strict=True)]))
            del x1, x2
        if len(parts) % 2:
            nxt.append(parts[-1])
        parts = nxt
    M, xs = parts[0]
    half = M // 2
    xs = [x % M for x in xs]
    return [x - M if x > half else x for x in xs]


def _to_qq(p0):
    """c -> QQ(c / p0), one gcd each (flint's fmpq is QQ's element type under SymPy's flint ground types)."""
    fq = flint.fmpq
    if QQ.dtype is fq:
        return lambda c: fq(c, p0)
    return lambda c: QQ(0) if not c else QQ(int(fq(c, p0).p), int(fq(c, p0).q))


def delta_and_numerators(structure, modification, w, dofs, *, max_seconds=None, max_megabytes=None,
                         kernel="auto"):
    """Delta and g_k (k in ``dofs``) exactly, as ascending lists of QQ, by the module's algorithm.

    Returns ``(Delta, {dof: g}, rank, n, estimate)``.

    Raises
    ------
    ResonanceError
        Z(w) is singular (P(0) = det(A0) = 0).
    WorkLimitError
        The estimate exceeds the limits in force (:mod:`antires_sym.work`).
    """
    import numpy as np

    dofs = list(dict.fromkeys(dofs))
    m, D, Cq, Fq, r, n, sy, rows_k, kmin = _prepare(structure, modification, w, dofs)
    nb = 1 + n
    est = _estimate(sy, nb, kmin, r, len(rows_k), kernel)
    kern = est.kernel
    count, lanes, _ = _plan(sy, nb, kmin, len(rows_k), r)
    vals, vid, bid, live, perm = _value_ids(sy, nb)
    back = [perm.index(c) for c in range(nb)]      # column c of the solution is column back[c] of X
    rows_out = list(sy.m_pos) + rows_k             # the n modified rows, then the DOF asked for
    with work.start(est, max_seconds=max_seconds, max_megabytes=max_megabytes) as progress:
        good_p, parts = [], []
        bits, singular_bits, target = 0.0, 0.0, math.ceil(sy.bound_bits * (1 + 1e-9)) + 2
        offset = 0
        while bits < target:
            if singular_bits >= target:
                # det(A0) is divisible by primes whose product exceeds 2 H >= 2 |det(A0)|: it is 0
                raise ResonanceError(f"Z(w) of {structure.name} is singular at w={w} rad/s: the structure "
                                     "resonates there")
            batch = primes(offset + min(lanes, max(1, math.ceil((target - bits) / (PRIME_BITS - 0.01)))))[offset:]
            offset += len(batch)
            P = np.array(batch, dtype=np.float64)
            done = min(1.0, bits / target)
            ok, det, X = _eliminate(sy, vals, vid, bid, live, nb, kmin, rows_out, P, progress,
                                    (done, min(1.0, done + len(batch) * (PRIME_BITS - 0.01) / target)), kern)
            X = X[:, back]
            singular_bits += sum(math.log2(batch[i]) for i in np.nonzero(~ok)[0])
            Delta, G, bad = _method1_mod(X[:n], X[n:], Cq, Fq, r, P)
            ok &= ~bad  # p divides det(A0) (Z singular mod p) or a denominator of C, F: not used
            if not ok.any():
                continue
            # P = det(A0) Delta, Q_k = det(A0) g_k modulo p, for the good primes
            sel = np.nonzero(ok)[0]
            Pm = _mul(Delta[:, sel], det[sel][None], P[sel], 1.0 / P[sel])
            Qm = _mul(G[:, :, sel], det[sel][None, None], P[sel], 1.0 / P[sel])
            good_p += [batch[i] for i in sel]
            # this batch's residues combined now (its primes' product M_b, one integer per value): the
            # residues of every batch kept to the end were ~80 bytes per value and prime (N = 8000, all DOF:
            # over 16 GB); the integers mod M_b are about the size of the result
            parts.append(_crt_batch(_canonical(np.concatenate([Pm, Qm.reshape(-1, len(sel))], axis=0).T,
                                               P[sel].astype(np.int64)[:, None]), [batch[i] for i in sel]))
            del Pm, Qm, X, G
            bits += sum(math.log2(batch[i]) for i in sel)
        ints = _merge(parts)
    Pc = ints[:r + 1]
    if Pc[0] == 0:
        raise ResonanceError(f"Z(w) of {structure.name} is singular at w={w} rad/s: the structure resonates there")
    p0 = Pc[0]
    q = _to_qq(p0)
    Delta = [q(c) for c in Pc]
    g = {}
    for t, d in enumerate(dofs):
        g[d] = [q(c) for c in ints[r + 1 + t * (r + 1): r + 1 + (t + 1) * (r + 1)]]
    return Delta, g, r, n, est


def response(structure, modification, w, *, dofs=None, max_seconds=None, max_megabytes=None):
    """Method 1's :class:`~antires_sym.response.RationalResponse` by the multimodular engine.

    ``dofs`` (1-based; default every DOF) are computed now; any other DOF's
    numerator is computed on first access by a run of its own (a slice or an
    iteration of ``g``: one run for all those missing).  Equal (==)
    to :meth:`Modification.response <antires_sym.methods.modification.Modification.response>`
    with any other engine.

    Examples
    --------
    >>> from antires_sym.models import helicopter
    >>> from antires_sym.methods.modification import Modification
    >>> s, mod = helicopter(), Modification((12, 19))
    >>> x = response(s, mod, 60, dofs=[31])
    >>> x.Delta == mod.response(s, 60, engine="dense").Delta, x.engine
    (True, 'multimodular')
    """
    from ..rational import as_rational
    from ..response import Numerators, RationalResponse, alpha
    from ..roots import poly_from_coeffs

    def _poly(coeffs):
        return poly_from_coeffs(coeffs, alpha)

    dofs = list(range(1, structure.N + 1)) if dofs is None else [structure.dof_index(d) + 1 for d in dofs]
    Delta, g, r, n, est = delta_and_numerators(structure, modification, w, dofs, max_seconds=max_seconds,
                                               max_megabytes=max_megabytes)
    built = {d - 1: _poly(c) for d, c in g.items()}

    def build_many(ks):
        g = delta_and_numerators(structure, modification, w, [k + 1 for k in ks], max_seconds=max_seconds,
                                 max_megabytes=max_megabytes)[1]
        return {k: _poly(g[k + 1]) for k in ks}

    def build(k):
        return built[k] if k in built else build_many([k])[k]

    wq = as_rational(w, "excitation frequency w", positive=True)
    g = Numerators(structure.N, build, build_many)
    g._cache.update(built)
    return RationalResponse(param=alpha, Delta=_poly(Delta), g=g, lower=QQ(-1),
                            rank=r, formal_degree=n, labels=structure.labels,
                            description=f"{modification.describe()} on {structure.name}, w = {wq} rad/s",
                            engine="multimodular")

"""The multimodular engine's per-prime elimination compiled with numba (an optional accelerator).

The same arithmetic as :func:`antires_sym.engines.multimodular._eliminate`, the NumPy
reference: a division-free elimination in the band of A0 with the right-hand
sides (row_i <- p_k row_i - a_ik row_k, the pivot found by the same row
exchange inside the band), det(A0) = +/- prod_k u_kk^(1 - n_k), and the back
substitution of the stored rows.  Residues are symmetric, in float64 (p < 2^26,
so a sum of two products is exact), reduced by x - rint(x / p) p.  With the
same pivots the triangle is the same modulo p, and the solution and det(A0)
modulo p are unique: the results are equal (==) to the NumPy path's, which the
tests check coefficient by coefficient.

**Blocked lanes.**  One prime per lane, as the reference lays them out, but the
whole elimination (all N steps, then the back substitution) runs for a chunk
of :data:`LANES` primes at a time.  The window, a ring of lo + 1 row slots
updated in place ((lo + 1) x T x LANES float64: 4 x 14 x 64 x 8 = 28 KB for a
beam chain, T = Wc + nb columns), stays in the L1 cache; the row that enters
the window is read from the residues where it is first updated, not copied;
the stored triangle of one chunk (int32, keep x T x LANES: 7 MB at N = 4000)
is written once and read once, and a row that no row exchange reached (zero
beyond its own band, checked over the chunk's lanes) only in its columns
0..up; the back substitution keeps a ring of the last
Wc solution rows, not the whole solution.  The batch's lanes are padded to a
multiple of LANES with copies of its last prime (their results are dropped).
The lane loops have the constant trip count LANES, so LLVM vectorizes them
(AVX-512 here) without a remainder loop.  The first version ran each step
over the whole batch of primes (lanes innermost, ~1200 of them): the window
and every row of the triangle streamed through memory at each update, and its
back substitution kept the solution of every stored row of the batch (130 MB
at N = 4000); this one makes the whole engine 2.5-3.2 times faster warm at
N = 2000-8000 (``benchmarks/README.md``, section 8).  LANES = 64 measured
best (32: 1.3-1.45x slower, 16: 1.9x, 128: 1.0-1.1x); the triangle's traffic
(2 x 320 MB at N = 4000) is what remains.

**Rounding.**  rint(y) is computed as (y + 1.5 * 2^52) - 1.5 * 2^52 (ties to
even, as ``np.rint``, for |y| < 2^51): two additions that vectorize.  The code
is compiled without ``fastmath``: reassociation would fold that to y.  A
contraction of x * (1 / p) + 1.5 * 2^52 into a fused multiply-add could pick
another quotient q where x / p is within 2^-26 of a half-integer; the residue
x - q p would still be exact and congruent (|x - q p| <= p/2 + 1, products
still below 2^50), so the results would not change, but the code does not
rely on it: LLVM does not contract without the flag (``fastmath={"contract"}``
was measured: within the noise, 2 %, not taken).  The back substitution sums at
most ``_SUMMANDS`` = 7 products between two reductions, so that every partial
sum stays below 2^53 for any band.

**Compiled as one C function.**  :func:`compiled` makes :func:`_kernel` (the helpers compiled into it)
a ``numba.cfunc`` of :data:`SIGNATURE`: pointers to C-ordered arrays, every scratch array included (the
kernel allocates nothing, so it needs no numba runtime), and sizes.  ``error_model="numpy"`` (no
division-by-zero checks: no divisor here can be zero) and no bounds checks leave it no way to raise,
which lets :mod:`~antires_sym.engines._modp_native` strip the entry point's error path from its LLVM
IR, cache the object code once per installation and machine, and load it in every later process with
llvmlite alone, without importing numba (0.9 s a process before, numba's import and target context
included; about 0.05 s now).

Imported only to build that object code (:mod:`~antires_sym.engines._modp_native`), when the numba
kernel is chosen (``pip install "antires_sym[fast]"``).
"""

import numba
import numpy as np

from ._modp_native import LANES
from .modp import _SUMMANDS

__all__ = ["compiled", "SIGNATURE", "LANES"]

_ROUND = 6755399441055744.0
"""1.5 * 2^52: (y + _ROUND) - _ROUND is y rounded to the nearest integer (ties to even, as np.rint) for
|y| < 2^51, in two additions that vectorize (np.rint is a call per element here)."""


@numba.njit(error_model="numpy")
def _red(x, p, ip):
    return x - ((x * ip + _ROUND) - _ROUND) * p


@numba.njit(error_model="numpy")
def _inv(a, p):
    """a^-1 mod p (extended Euclid on integers; a != 0 mod p), as a symmetric residue."""
    r0, r1, s0, s1 = p, int(a) % p, 0, 1
    while r1:
        q = r0 // r1
        r0, r1 = r1, r0 - q * r1
        s0, s1 = s1, s0 - q * s1
    v = s0 % p
    return float(v - p if v > p // 2 else v)


@numba.njit(error_model="numpy")
def _pow(a, e, p, ip):
    r, b = 1.0, a
    while e:
        if e & 1:
            r = _red(r * b, p, ip)
        b = _red(b * b, p, ip)
        e >>= 1
    return r


@numba.njit(error_model="numpy")
def _load(W, s, rc, vid, bid, row, Wc, nb):
    """Slot s of the window <- the residues of the matrix row ``row`` and of its right-hand sides."""
    for c in range(Wc):
        v = vid[row, c]
        for l in range(LANES):
            W[s, c, l] = rc[v, l]
    for c in range(nb):
        v = bid[row, c]
        for l in range(LANES):
            W[s, Wc + c, l] = rc[v, l]


@numba.njit(error_model="numpy")
def _update(W, s0, si, Wc, c_end, piv, a, p, ip):
    """Row in slot si <- piv row_i - a_i row_k mod p (row k in slot s0), the matrix columns shifted left by one."""
    for l in range(LANES):
        a[l] = W[si, 0, l]
    for j in range(1, Wc):
        for l in range(LANES):
            x = piv[l] * W[si, j, l] - a[l] * W[s0, j, l]
            q = (x * ip[l] + _ROUND) - _ROUND      # rint(x / p): |x / p| < 2^28
            W[si, j - 1, l] = x - q * p[l]
    for l in range(LANES):
        W[si, Wc - 1, l] = 0.0
    for j in range(Wc, c_end):                     # the right-hand sides, in place
        for l in range(LANES):
            x = piv[l] * W[si, j, l] - a[l] * W[s0, j, l]
            q = (x * ip[l] + _ROUND) - _ROUND
            W[si, j, l] = x - q * p[l]


@numba.njit(error_model="numpy")
def _update_fresh(W, s0, si, rc, vid, bid, row, Wc, c_end, T, piv, a, p, ip):
    """:func:`_update` of the bottom row read from the residues (it was not copied into slot si)."""
    v = vid[row, 0]
    for l in range(LANES):
        a[l] = rc[v, l]
    for j in range(1, Wc):
        v = vid[row, j]
        for l in range(LANES):
            x = piv[l] * rc[v, l] - a[l] * W[s0, j, l]
            q = (x * ip[l] + _ROUND) - _ROUND
            W[si, j - 1, l] = x - q * p[l]
    for l in range(LANES):
        W[si, Wc - 1, l] = 0.0
    for j in range(Wc, c_end):
        v = bid[row, j - Wc]
        for l in range(LANES):
            x = piv[l] * rc[v, l] - a[l] * W[s0, j, l]
            q = (x * ip[l] + _ROUND) - _ROUND
            W[si, j, l] = x - q * p[l]
    for j in range(c_end, T):                      # still zero (the slot held another row)
        for l in range(LANES):
            W[si, j, l] = 0.0


@numba.njit(error_model="numpy")
def _kernel(res, vid, bid, live, N, lo, up, nb, kmin, wptr, widx, P, X, ok, det, W, U, wide, inv, ring,
            rc, small, acc):
    """The elimination and back substitution, :data:`LANES` primes at a time (see the module's text).

    The window is a ring of lo + 1 row slots (row i of step k in slot (k + i) mod (lo + 1)), updated
    in place: row_i <- p_k row_i - a_ik row_k, its columns shifted left by one; the slot of the
    pivot row then takes the next row of the matrix (not copied: :func:`_update_fresh` reads it from
    the residues, unless a row exchange needs it first).  The lane loops are vectorized (AVX-512
    here: eight lanes an instruction), with the overlap checks hoisted out of them.
    """
    Wc = lo + up + 1
    T = Wc + nb
    R = lo + 1
    keep = N - kmin
    last = N - 1 - lo
    nv = res.shape[0]
    for i in range(keep):
        wide[i] = 0
    p, ip, sign, dprod, full = small[0], small[1], small[2], small[3], small[4]
    tail, piv, a, run, uf = small[5], small[6], small[7], small[8], small[9]
    for l0 in range(0, P.shape[0], LANES):
        for v in range(nv):
            for l in range(LANES):
                rc[v, l] = res[v, l0 + l]
        for l in range(LANES):
            p[l] = P[l0 + l]
            ip[l] = 1.0 / p[l]
            sign[l] = 1.0
            dprod[l] = 1.0
            full[l] = 1.0
            tail[l] = 1.0
        for i in range(R):
            for c in range(T):
                for l in range(LANES):
                    W[i, c, l] = 0.0
        for i in range(min(R, N)):
            shift = lo - i
            for c in range(Wc - shift):
                v = vid[i, shift + c]
                for l in range(LANES):
                    W[i, c, l] = rc[v, l]
            for c in range(nb):
                v = bid[i, c]
                for l in range(LANES):
                    W[i, Wc + c, l] = rc[v, l]
        s0 = 0                                     # the slot of row 0 (the pivot row)
        fresh = False                              # row k + lo not yet copied into its slot (_update_fresh)
        for k in range(N):
            rows = min(lo, N - 1 - k)
            zeros = 0
            for l in range(LANES):
                zeros += W[s0, 0, l] == 0
            if zeros:                              # rare: a row exchange in some lanes
                if fresh:
                    _load(W, (s0 + lo) % R, rc, vid, bid, k + lo, Wc, nb)
                    fresh = False
                for l in range(LANES):
                    if W[s0, 0, l] == 0:
                        found = False
                        for i in range(1, rows + 1):
                            si = (s0 + i) % R
                            if W[si, 0, l] != 0:
                                for c in range(T):
                                    t = W[s0, c, l]
                                    W[s0, c, l] = W[si, c, l]
                                    W[si, c, l] = t
                                sign[l] = -sign[l]
                                found = True
                                break
                        if not found:
                            ok[l0 + l] = False
                            W[s0, 0, l] = 1.0
            for l in range(LANES):
                piv[l] = W[s0, 0, l]
                dprod[l] = _red(dprod[l] * piv[l], p[l], ip[l])
            if k == last:
                for l in range(LANES):
                    full[l] = dprod[l]
            elif k > last and rows:
                for l in range(LANES):
                    tail[l] = _red(tail[l] * _pow(piv[l], rows, p[l], ip[l]), p[l], ip[l])
            if k >= kmin:
                # without a row exchange the pivot row is zero beyond column up (its own band): those
                # columns are neither stored nor read back (a fifth less traffic, half the products)
                nz = 0
                for c in range(up + 1, Wc):
                    for l in range(LANES):
                        nz += W[s0, c, l] != 0
                wide[k - kmin] = nz > 0
                for c in range(Wc if nz else up + 1):
                    for l in range(LANES):
                        U[k - kmin, c, l] = np.int32(W[s0, c, l])
                for c in range(Wc, T):
                    for l in range(LANES):
                        U[k - kmin, c, l] = np.int32(W[s0, c, l])
            if rows:
                c_end = Wc + live[k]               # right-hand sides beyond are still zero in the window
                for i in range(1, rows + 1):
                    si = s0 + i
                    if si >= R:
                        si -= R
                    if fresh and i == lo:
                        _update_fresh(W, s0, si, rc, vid, bid, k + lo, Wc, c_end, T, piv, a, p, ip)
                    else:
                        _update(W, s0, si, Wc, c_end, piv, a, p, ip)
            nxt = k + R
            if nxt < N:                            # the pivot row's slot takes the next row
                if lo:
                    fresh = True
                else:
                    _load(W, s0, rc, vid, bid, nxt, Wc, nb)
            s0 = s0 + 1 if s0 + 1 < R else 0
        for l in range(LANES):
            scale = _pow(full[l], lo, p[l], ip[l]) if last >= 0 else 1.0
            scale = _red(scale * tail[l], p[l], ip[l])
            det[l0 + l] = _red(_red(dprod[l] * _inv(scale, np.int64(p[l])), p[l], ip[l]) * sign[l], p[l], ip[l])
        # the diagonal inverted at once (Montgomery's trick): one inversion per prime, three products per row
        for l in range(LANES):
            run[l] = 1.0
        for i in range(keep):
            for l in range(LANES):
                inv[i, l] = run[l]                 # the product of the diagonal above row i
                run[l] = _red(run[l] * U[i, 0, l], p[l], ip[l])
        for l in range(LANES):
            run[l] = _inv(run[l], np.int64(p[l]))
        for i in range(keep - 1, -1, -1):
            for l in range(LANES):
                u = U[i, 0, l]
                inv[i, l] = _red(run[l] * inv[i, l], p[l], ip[l])
                run[l] = _red(run[l] * u, p[l], ip[l])
        # back substitution; ring[s] is the solution at stored row i, ring[(s + j) mod Wc] at row i + j
        s = (keep - 1) % Wc
        for i in range(keep - 1, -1, -1):
            span = min(Wc if wide[i] else up + 1, keep - i)
            for c in range(nb):                    # every right-hand side at once: no dependency chain
                for l in range(LANES):
                    acc[c, l] = U[i, Wc + c, l]
            r = s
            n = 0
            for j in range(1, span):
                r = r + 1 if r + 1 < Wc else 0
                for l in range(LANES):
                    uf[l] = U[i, j, l]
                for c in range(nb):
                    for l in range(LANES):
                        acc[c, l] -= uf[l] * ring[r, c, l]
                n += 1
                if n == _SUMMANDS:
                    for c in range(nb):
                        for l in range(LANES):
                            acc[c, l] = _red(acc[c, l], p[l], ip[l])
                    n = 0
            for c in range(nb):
                for l in range(LANES):
                    ring[s, c, l] = _red(_red(acc[c, l], p[l], ip[l]) * inv[i, l], p[l], ip[l])
            for w in range(wptr[i], wptr[i + 1]):
                t = widx[w]
                for c in range(nb):
                    for l in range(LANES):
                        X[t, c, l0 + l] = ring[s, c, l]
            s = s - 1 if s > 0 else Wc - 1


_f64, _i64, _i32, _u8 = (numba.types.CPointer(t) for t in (numba.float64, numba.int64, numba.int32, numba.uint8))
SIGNATURE = numba.void(_f64, _i64, _i64, _i64, _i64, _i64, _f64, _f64, _u8, _f64, _f64, _i32, _u8, _f64, _f64, _f64,
                       _f64, _f64, numba.int64, numba.int64, numba.int64, numba.int64, numba.int64, numba.int64,
                       numba.int64, numba.int64)
"""The C entry point's arguments: the arrays of :func:`_kernel` as pointers (C order), then the sizes
``nv L N lo up nb kmin nout`` (:data:`ARGUMENTS` names them, in order)."""

ARGUMENTS = ("res", "vid", "bid", "live", "wptr", "widx", "P", "X", "ok", "det", "W", "U", "wide", "inv", "ring",
             "rc", "small", "acc", "nv", "L", "N", "lo", "up", "nb", "kmin", "nout")


def _entry(res, vid, bid, live, wptr, widx, P, X, ok, det, W, U, wide, inv, ring, rc, small, acc,
           nv, L, N, lo, up, nb, kmin, nout):
    Wc = lo + up + 1
    T = Wc + nb
    keep = N - kmin
    _kernel(numba.carray(res, (nv, L)), numba.carray(vid, (N, Wc)), numba.carray(bid, (N, nb)),
            numba.carray(live, (N,)), kmin=kmin, N=N, lo=lo, up=up, nb=nb,
            wptr=numba.carray(wptr, (keep + 1,)), widx=numba.carray(widx, (max(nout, 1),)),
            P=numba.carray(P, (L,)), X=numba.carray(X, (max(nout, 1), nb, L)), ok=numba.carray(ok, (L,)),
            det=numba.carray(det, (L,)), W=numba.carray(W, (lo + 1, T, LANES)),
            U=numba.carray(U, (max(keep, 1), T, LANES)), wide=numba.carray(wide, (max(keep, 1),)),
            inv=numba.carray(inv, (max(keep, 1), LANES)), ring=numba.carray(ring, (Wc, nb, LANES)),
            rc=numba.carray(rc, (nv, LANES)), small=numba.carray(small, (10, LANES)),
            acc=numba.carray(acc, (nb, LANES)))


def compiled(cache=False):
    """:func:`_kernel` compiled as a C function (:data:`SIGNATURE`): numba's ``CFunc``.

    ``cache=True``: numba's own cache beside this module (loaded in about 0.9 s a process, numba's
    import and target context included; compiled in about 10 s when absent).
    """
    return numba.cfunc(SIGNATURE, cache=cache, error_model="numpy")(_entry)

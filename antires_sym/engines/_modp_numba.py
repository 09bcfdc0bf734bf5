"""The multimodular engine's per-prime elimination compiled with numba (an optional accelerator).

The same arithmetic as :func:`antires_sym.engines.multimodular._eliminate`, the NumPy
reference, one prime at a time: a division-free elimination in the band of A0
with the right-hand sides (row_i <- p_k row_i - a_ik row_k, the pivot found by
the same row exchange inside the band), det(A0) = +/- prod_k u_kk^(1 - n_k), and
the back substitution of the stored rows, all primes of a batch at once (one
prime per lane, the lanes innermost, as the reference lays them out).  The
arithmetic is the reference's too: symmetric residues in float64 (p < 2^26, so
a sum of two products is exact), reduced by x - rint(x / p) p; a first version
in int64 with ``%`` (an integer division per update) was no faster than NumPy.
With the same pivots the triangle is the same modulo p, and the solution and
det(A0) modulo p are unique: the results are equal (==) to the NumPy path's,
which the tests check coefficient by coefficient.

NumPy makes six to eight passes over memory for every modular update of a
window (a product, a product, a difference, a quotient, a rounding, a product,
a difference); here each entry is read and written once.  The functions are
compiled on first use and cached on disk (``cache=True``), so a process pays
numba's compilation once per installation, not once per run.

Imported only by :func:`antires_sym.engines.multimodular.kernel` when numba is
installed (``pip install "antires_sym[fast]"``).
"""

import numba
import numpy as np

__all__ = ["eliminate"]

_ROUND = 6755399441055744.0
"""1.5 * 2^52: (y + _ROUND) - _ROUND is y rounded to the nearest integer (ties to even, as np.rint) for
|y| < 2^51, in two additions that vectorize (np.rint is a call per element here)."""


@numba.njit(cache=True, fastmath=False)
def _red(x, p, ip):
    return x - np.rint(x * ip) * p


@numba.njit(cache=True)
def _inv(a, p):
    """a^-1 mod p (extended Euclid on integers; a != 0 mod p), as a symmetric residue."""
    r0, r1, s0, s1 = p, int(a) % p, 0, 1
    while r1:
        q = r0 // r1
        r0, r1 = r1, r0 - q * r1
        s0, s1 = s1, s0 - q * s1
    v = s0 % p
    return float(v - p if v > p // 2 else v)


@numba.njit(cache=True)
def _pow(a, e, p, ip):
    r, b = 1.0, a
    while e:
        if e & 1:
            r = _red(r * b, p, ip)
        b = _red(b * b, p, ip)
        e >>= 1
    return r


@numba.njit(cache=True)
def _update(W0, Wi, out, j0, j1, shift, P, ip):
    """out[j + shift] = W0[0] Wi[j] - Wi[0] W0[j] mod p for j0 <= j < j1, every lane (the hot loop)."""
    L = P.shape[0]
    for j in range(j0, j1):
        for l in range(L):
            x = W0[0, l] * Wi[j, l] - Wi[0, l] * W0[j, l]
            q = (x * ip[l] + _ROUND) - _ROUND  # rint(x / p): |x / p| < 2^28, so adding 1.5 * 2^52 rounds it
            out[j + shift, l] = x - q * P[l]


@numba.njit(cache=True)
def _kernel(res, vid, bid, live, N, lo, up, nb, kmin, rows_rel, P, X, ok, det):
    L = P.shape[0]
    Wc = lo + up + 1
    T = Wc + nb
    ip = 1.0 / P
    pint = P.astype(np.int64)
    W = np.zeros((lo + 1, T, L))
    Wn = np.zeros((lo + 1, T, L))
    for i in range(min(lo + 1, N)):
        shift = lo - i
        for c in range(Wc - shift):
            W[i, c, :] = res[vid[i, shift + c]]
        for c in range(nb):
            W[i, Wc + c, :] = res[bid[i, c]]
    sign = np.ones(L)
    dprod = np.ones(L)
    full = np.ones(L)
    tail = np.ones(L)
    last = N - 1 - lo
    keep = N - kmin
    U = np.zeros((keep, T, L), dtype=np.int32)
    for k in range(N):
        rows = min(lo, N - 1 - k)
        for l in range(L):
            if W[0, 0, l] == 0:
                found = False
                for i in range(1, rows + 1):
                    if W[i, 0, l] != 0:
                        for c in range(T):
                            t = W[0, c, l]
                            W[0, c, l] = W[i, c, l]
                            W[i, c, l] = t
                        sign[l] = -sign[l]
                        found = True
                        break
                if not found:
                    ok[l] = False
                    W[0, 0, l] = 1.0
        for l in range(L):
            dprod[l] = _red(dprod[l] * W[0, 0, l], P[l], ip[l])
        if k == last:
            for l in range(L):
                full[l] = dprod[l]
        elif k > last and rows:
            for l in range(L):
                tail[l] = _red(tail[l] * _pow(W[0, 0, l], rows, P[l], ip[l]), P[l], ip[l])
        if k >= kmin:
            for c in range(T):
                for l in range(L):
                    U[k - kmin, c, l] = np.int32(W[0, c, l])
        if rows:
            c_end = Wc + live[k]
            W0 = W[0]
            for i in range(1, rows + 1):
                _update(W0, W[i], Wn[i - 1], 1, Wc, -1, P, ip)
                _update(W0, W[i], Wn[i - 1], Wc, c_end, 0, P, ip)
                Wn[i - 1, Wc - 1, :] = 0.0
                Wn[i - 1, c_end:, :] = 0.0
        nxt = k + lo + 1
        if nxt < N:
            for c in range(Wc):
                Wn[lo, c, :] = res[vid[nxt, c]]
            for c in range(nb):
                Wn[lo, Wc + c, :] = res[bid[nxt, c]]
        W, Wn = Wn, W
    for l in range(L):
        scale = _pow(full[l], lo, P[l], ip[l]) if last >= 0 else 1.0
        scale = _red(scale * tail[l], P[l], ip[l])
        det[l] = _red(_red(dprod[l] * _inv(scale, pint[l]), P[l], ip[l]) * sign[l], P[l], ip[l])
    # back substitution on the stored rows; xs[i] is the solution at stored row i
    # the diagonal inverted at once (Montgomery's trick): one inversion per prime, three products per row
    inv = np.empty((keep, L))
    run = np.ones(L)
    for i in range(keep):
        for l in range(L):
            inv[i, l] = run[l]  # the product of the diagonal above row i
            run[l] = _red(run[l] * U[i, 0, l], P[l], ip[l])
    for l in range(L):
        run[l] = _inv(run[l], pint[l])
    for i in range(keep - 1, -1, -1):
        for l in range(L):
            u = U[i, 0, l]
            inv[i, l] = _red(run[l] * inv[i, l], P[l], ip[l])
            run[l] = _red(run[l] * u, P[l], ip[l])
    xs = np.zeros((keep, nb, L))
    acc = np.empty(L)
    for i in range(keep - 1, -1, -1):
        span = min(Wc, keep - i)
        for c in range(nb):
            for l in range(L):
                acc[l] = U[i, Wc + c, l]
            for j in range(1, span):
                for l in range(L):
                    x = acc[l] - U[i, j, l] * xs[i + j, c, l]
                    acc[l] = x - np.rint(x * ip[l]) * P[l]
            for l in range(L):
                x = acc[l] * inv[i, l]
                xs[i, c, l] = x - np.rint(x * ip[l]) * P[l]
    for t in range(rows_rel.shape[0]):
        X[t] = xs[rows_rel[t]]


def eliminate(res, vid, bid, live, N, lo, up, nb, kmin, rows_out, P):
    """The compiled counterpart of the NumPy elimination: (ok, det, X) as it returns them.

    ``res`` are the values' residues (n_values, L), as
    :func:`antires_sym.engines.multimodular._residues` gives them.
    """
    L = P.shape[0]
    X = np.zeros((len(rows_out), nb, L))
    ok = np.ones(L, dtype=np.bool_)
    det = np.zeros(L)
    rows_rel = np.asarray([q - kmin for q in rows_out], dtype=np.int64)
    _kernel(np.ascontiguousarray(res, dtype=np.float64), np.ascontiguousarray(vid), np.ascontiguousarray(bid),
            np.asarray(live, dtype=np.int64), N, lo, up, nb, kmin, rows_rel, np.ascontiguousarray(P), X, ok, det)
    return ok, det, X

"""Float evaluation of rational responses at many parameter values (the ``at_float`` convention).

The float64/complex128 kernels behind every response's ``at_float`` (package docstring): coefficient
scaling, blocked Horner evaluation of the cancelled form n_k / d_k with its first-order error bound, and the
exact fallback near a pole.
"""

import flint

from ..errors import InputError
from ..roots import to_flint

_U = 2.0 ** -53
"""Unit roundoff of float64."""


def _scaled_coeffs(poly):
    """(c, e): float64 ascending coefficients with poly = 2**e * sum_i c_i p**i, max |c_i| in [1, 2).

    Each c_i is the correctly rounded quotient of the exact (shifted)
    numerator and denominator (Python's int true division), so no coefficient
    overflows or underflows whatever the size of the exact rationals.
    """
    import numpy as np

    f = to_flint(poly)
    if f.is_zero():
        return np.zeros(1), 0
    num, den = f.numer().coeffs(), int(f.denom())
    top = max(c.bit_length() for c in num if c)  # fmpz.bit_length: of abs(c)
    e = top - 1 - den.bit_length()
    c = [(int(v) << max(0, -e)) / (den << max(0, e)) for v in num]
    m = max(abs(x) for x in c)
    if m >= 2.0:  # den's leading bits above the numerator's: one binade off
        c, e = [x / 2 for x in c], e + 1
    elif m < 1.0:
        c, e = [x * 2 for x in c], e - 1
    return np.array(c), e


def _horner(C, x, out):
    """Rows of ascending coefficients C (k x (d + 1)) at the points x (m,) into out (k x m): Horner's rule."""
    import numpy as np

    d = C.shape[1] - 1
    if d == 0:
        out[...] = C[:, :1]
        return out
    np.multiply(C[:, d:d + 1], x, out=out)
    out += C[:, d - 1:d]
    for i in range(d - 2, -1, -1):
        out *= x
        out += C[:, i:i + 1]
    return out


_CHUNK = 4096
"""Points per block of :func:`ratio_rows`: the k x block work arrays stay in cache."""


def as_points(points):
    """A 1-D float64 (or complex128) array of parameter values."""
    import numpy as np

    x = np.asarray(points)
    if x.ndim == 0:
        x = x.reshape(1)
    if x.ndim != 1:
        raise InputError(f"at_float takes a 1-D array of parameter values, got shape {x.shape}")
    if not (np.issubdtype(x.dtype, np.floating) or np.issubdtype(x.dtype, np.complexfloating)
            or np.issubdtype(x.dtype, np.integer)):
        raise InputError(f"at_float takes real or complex numbers, got dtype {x.dtype}")
    return x.astype(np.complex128 if np.iscomplexobj(x) else np.float64, copy=False)


def _stack(coefs):
    """Ascending coefficient vectors as the rows of one zero-padded matrix."""
    import numpy as np

    width = max(len(c) for c in coefs)
    A = np.zeros((len(coefs), width), dtype=np.result_type(*coefs))
    for i, c in enumerate(coefs):
        A[i, :len(c)] = c
    return A


def ratio_rows(A, k, idx, x, bound=False):
    """Rows 0..k-1 of A over rows idx of A, evaluated at x: (values k x m, relative bounds or None).

    A holds ascending float coefficients (real or complex), numerators in its
    first k rows, denominators after; ``idx[i]`` is the row of the
    denominator of numerator i.  Horner's rule, a block of points at a time
    (the work arrays stay in cache).  The bound is the first-order one of
    :meth:`DofResponse.at_float`: gamma_(2 deg + 2) (kappa_n + kappa_d) + u,
    with u replaced by 4u for complex arithmetic (a complex product is within
    sqrt(2) gamma_2 of exact, Higham, Lemma 3.5).  Float responses of other
    modules (and of other parameters) evaluate through this function too.
    """
    import numpy as np

    m = x.shape[0]
    dtype = np.result_type(A, x)
    y = np.empty((k, m), dtype=dtype)
    rel = np.empty((k, m)) if bound else None
    if bound:
        u = _U * (4 if np.iscomplexobj(A) or np.iscomplexobj(x) else 1)
        deg = A.shape[1] - 1
        gam = (2 * deg + 2) * u / (1 - (2 * deg + 2) * u)
        Aabs = np.abs(A)
    work = np.empty((A.shape[0], min(m, _CHUNK)), dtype=dtype)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        for a in range(0, m, _CHUNK):
            b = min(m, a + _CHUNK)
            v = _horner(A, x[a:b], work[:, :b - a])
            np.divide(v[:k], v[idx], out=y[:, a:b])
            if bound:
                kap = _horner(Aabs, np.abs(x[a:b]), np.empty((A.shape[0], b - a))) / np.abs(v)
                np.multiply(kap[:k] + kap[idx], gam, out=rel[:, a:b])
                rel[:, a:b] += u
    if bound:
        rel[~np.isfinite(rel)] = np.inf
    return y, rel


def _quotients(nums, dens, x, bound):
    """n_k(x) / d_k(x) for lists of exact polynomials, d shared by many k: (values, bounds or None).

    Each polynomial is a Poly or a ``(re, im)`` pair of Polys (Gaussian
    coefficients).  Each distinct denominator (by identity: the DofResponse of
    DOF that cancel the same factor share one Poly object) is evaluated once.
    The scale 2**(e_n - e_d) is folded into the numerator's coefficients when
    that stays in range (|e| < 960), else applied to the row of results.
    """
    import numpy as np

    def scaled(q):
        if not isinstance(q, tuple):
            return _scaled_coeffs(q)
        (cr, er), (ci, ei) = _scaled_coeffs(q[0]), _scaled_coeffs(q[1])
        if not ci.any():
            return cr, er
        if not cr.any():
            return 1j * ci, ei
        e = max(er, ei)
        c = np.zeros(max(len(cr), len(ci)), dtype=complex)
        c[:len(cr)] += np.ldexp(cr, er - e)
        c[:len(ci)] += 1j * np.ldexp(ci, ei - e)
        return c, e

    k = len(nums)
    dkeys, dpos, dcoef, dexp = {}, [], [], []
    for d in dens:
        if id(d) not in dkeys:
            c, e = scaled(d)
            dkeys[id(d)] = len(dcoef)
            dcoef.append(c)
            dexp.append(e)
        dpos.append(dkeys[id(d)])
    ns = [scaled(n) for n in nums]
    A = _stack([c for c, _ in ns] + dcoef)
    shift = np.array([e - dexp[j] for (_, e), j in zip(ns, dpos, strict=True)], dtype=np.int64)
    inside = np.abs(shift) < 960
    A[:k][inside] = A[:k][inside] * np.ldexp(1.0, shift[inside, None])
    y, rel = ratio_rows(A, k, k + np.array(dpos, dtype=np.int64), x, bound)
    if not inside.all():
        y[~inside] = y[~inside] * np.ldexp(1.0, shift[~inside, None])
    _exact_near_poles(nums, dens, dpos, dcoef, x, y, rel)
    return y, rel


_NEAR_POLE = 1e-8
"""A denominator whose float value has a relative error bound above this is evaluated exactly."""


def _exact_near_poles(nums, dens, dpos, dcoef, x, y, rel):
    """Where float64 cannot tell a denominator from 0, evaluate the quotient exactly (in place).

    Horner's d^(p) is within gamma_(2 deg + 1) sum_i |d_i| |p|^i of d(p); where
    that bound is not below :data:`_NEAR_POLE` |d^(p)|, the float quotient may
    be +-inf (d^ = 0) or have few correct digits although the exact value is
    finite: a point within ~1e-8 (relative) of a pole.  There x_k = n(p)/d(p) is evaluated exactly (p
    is a binary float, an exact rational) and rounded once: the value is
    correctly rounded (rel = u), or +-inf only at an exact pole (d(p) = 0),
    or where the exact value is beyond the float range.
    """
    import numpy as np

    m = x.shape[0]
    if m == 0:
        return
    u = _U * (4 if np.iscomplexobj(x) or any(np.iscomplexobj(c) for c in dcoef) else 1)
    ax = np.abs(x)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        for j, c in enumerate(dcoef):
            C = np.asarray(c).reshape(1, -1)
            deg = C.shape[1] - 1
            gam = (2 * deg + 2) * u / (1 - (2 * deg + 2) * u)
            v = _horner(C, x, np.empty((1, m), dtype=np.result_type(C, x)))[0]
            a = _horner(np.abs(C), ax, np.empty((1, m)))[0]
            rows = [i for i, dp in enumerate(dpos) if dp == j]
            bad = ~(np.abs(v) * _NEAR_POLE > gam * a) | ~np.isfinite(v)
            bad |= ~np.all(np.isfinite(y[rows]), axis=0)
            for t in np.nonzero(bad)[0]:
                p = _exact_point(x[t])
                d = _eval_exact(_exact_coeffs(dens[rows[0]]), p)
                for i in rows:
                    y[i, t] = _quotient_float(_eval_exact(_exact_coeffs(nums[i]), p), d, y.dtype)
                    if rel is not None:
                        rel[i, t] = u if np.isfinite(y[i, t]) else np.inf


def _exact_point(v):
    """A float or complex float as an exact (re, im) pair of fmpq."""
    from fractions import Fraction

    z = complex(v)
    return tuple(flint.fmpq(f.numerator, f.denominator) for f in (Fraction(z.real), Fraction(z.imag)))


def _exact_coeffs(q):
    """(real, imaginary) ascending fmpq coefficients of q: a Poly over QQ, a (re, im) pair of Polys, or a
    float/complex coefficient vector (read exactly: each binary float is a rational)."""
    from fractions import Fraction

    import numpy as np

    if isinstance(q, np.ndarray):
        fr = [Fraction(float(complex(c).real)) for c in q]
        fi = [Fraction(float(complex(c).imag)) for c in q]
        return ([flint.fmpq(f.numerator, f.denominator) for f in fr],
                [flint.fmpq(f.numerator, f.denominator) for f in fi])
    parts = q if isinstance(q, tuple) else (q, None)
    return (to_flint(parts[0]).coeffs() if parts[0] is not None else [],
            to_flint(parts[1]).coeffs() if parts[1] is not None else [])


def _eval_exact(coeffs, p):
    """q(p) exactly as an (re, im) pair of fmpq, from :func:`_exact_coeffs` and an exact point."""
    cr, ci = coeffs
    n = max(len(cr), len(ci))
    zero = flint.fmpq(0)
    re, im = zero, zero
    xr, xi = p
    for i in range(n - 1, -1, -1):  # Horner over the Gaussian rationals
        re, im = re * xr - im * xi, re * xi + im * xr
        re += cr[i] if i < len(cr) else zero
        im += ci[i] if i < len(ci) else zero
    return re, im


def _quotient_float(n, d, dtype):
    """The exact (re, im) quotient n / d rounded once to float (inf at d = 0)."""
    from fractions import Fraction

    import numpy as np

    nr, ni = n
    dr, di = d
    den = dr * dr + di * di
    if den == 0:
        return complex(np.inf, 0) if np.dtype(dtype).kind == "c" else np.inf
    qr, qi = (nr * dr + ni * di) / den, (ni * dr - nr * di) / den

    def f(q):
        try:
            return float(Fraction(int(q.p), int(q.q)))
        except OverflowError:
            return float("inf") if q > 0 else float("-inf")

    if np.dtype(dtype).kind == "c":
        return complex(f(qr), f(qi))
    return f(qr)

"""Isolation and certification: every root of an exact polynomial enclosed, one irreducible factor at a time,
and exact comparison of a real root with a rational (package docstring).

The precision limits (:data:`MAX_DPS`, :data:`GUARD_DPS`, :data:`MAX_CLUSTER_BITS`) live here.
"""

import functools
from dataclasses import replace
from numbers import Integral

import flint
from sympy import QQ

from .. import work
from ..errors import InputError, InvalidValueError, PrecisionError, WorkLimitError
from ..rational import as_rational
from .root import Root, _fmpq_of_arb, _make_root, _sign, poly_key, to_flint

_MAX_BITS = 1 << 16

MAX_DPS = 1000
"""The most significant digits a caller asks for (the CLI's ``--dps`` maximum)."""

GUARD_DPS = 64
"""Guard digits a caller may add to :data:`MAX_DPS` for its own rounding (``antires zeros --dps 1000``
isolates at 1008 digits): :func:`isolate` and :func:`isolate_factors` take up to MAX_DPS + GUARD_DPS."""

MAX_CLUSTER_BITS = 1000
"""Roots of one irreducible factor that agree to more bits than this are refused (WorkLimitError)
before isolation: Arb's root isolation takes time growing about as the 8th power of those bits
(0.2 s at 660, 3 s at 960, minutes at 1300 for a quadratic, measured), and such clusters come
from input values of absurdly different magnitudes (1e400 beside 1)."""

_CLUSTER_MAX_DEGREE = 16
"""The most significant digits a root is certified to (refinements double the digits a few times
and must stay below the precision cap of 2^16 bits, about 19700 digits)."""


def _rel_ok(ball, dps):
    rad = ball.real.rad() + ball.imag.rad()
    mag = ball.abs_lower()
    return rad < mag * flint.arb(10) ** (-dps)


def _separated(zp):
    """True when Mahler's bound proves that no two roots of the squarefree zp agree to MAX_CLUSTER_BITS bits.

    Mahler (1964): the least distance between two roots of a squarefree P of
    degree d is at least sqrt(3 |disc P|) d^(-(d+2)/2) ||P||_2^(-(d-1)), and
    every root is at most 1 + max |a_i| / |a_d| in modulus (Cauchy); their
    ratio bounds the bits to which two roots agree relatively.  Integer bit
    lengths only (each rounded the safe way), no floating point roots: for
    most polynomials this settles :func:`_cluster_bits`'s question at once.
    """
    import math

    d = zp.degree()
    if d < 2:
        return True
    c = [int(x) for x in zp.coeffs()]
    disc = int(zp.discriminant())
    if disc == 0:
        return False
    log_root = 1 + max(0, max(abs(x).bit_length() for x in c[:-1]) - abs(c[-1]).bit_length() + 1)  # >= log2 R
    log_norm = sum(x * x for x in c).bit_length() / 2                                     # >= log2 ||P||_2
    log_sep = ((abs(disc).bit_length() - 1 + math.log2(3)) / 2 - (d + 2) / 2 * math.log2(d)
               - (d - 1) * log_norm)                                                      # <= log2 sep
    return log_root - log_sep < MAX_CLUSTER_BITS - 1


def _cluster_bits(zp):
    """Estimated bits to which the closest roots of the squarefree integer polynomial zp agree (0: no cluster).

    Float roots (numpy, on the coefficients scaled by the largest) find the
    candidates: pairs closer than 1e-6 relative.  Their true distance is below
    what floats resolve; it follows from the exact discriminant,
    disc = lc^(2d-2) prod_{i<j} (r_i - r_j)^2, divided by the pairs that floats
    do resolve.  Only for degree <= 16 (the discriminant is cheap, the float
    roots accurate enough); a guard against hostile input, not a bound.
    """
    import math

    import numpy as np

    d = zp.degree()
    if d < 2 or d > _CLUSTER_MAX_DEGREE:
        return 0
    c = [int(x) for x in zp.coeffs()]
    shift = max(max(abs(x).bit_length() for x in c) - 60, 0)  # a common scale: the roots do not change
    scaled = [float(x >> shift) for x in c]
    with np.errstate(all="ignore"):
        r = np.roots(scaled[::-1])
    if len(r) != d or not np.all(np.isfinite(r)):
        return 0
    scale = max(float(np.abs(r).max()), 1e-300)
    tiny, log_other = 0, 0.0
    for i in range(d):
        for j in range(i + 1, d):
            gap = abs(r[i] - r[j])
            if gap < 1e-6 * max(abs(r[i]), abs(r[j]), 1e-300):
                tiny += 1
            else:
                log_other += 2 * math.log2(gap)
    if not tiny:
        return 0
    disc = int(zp.discriminant())
    if disc == 0:
        return 0
    log_tiny = math.log2(abs(disc)) - (2 * d - 2) * math.log2(abs(c[-1])) - log_other  # log2 prod tiny gaps^2
    return max(0, int(-(log_tiny / (2 * tiny)) + math.log2(scale)))


_ESTIMATED_DEGREE = 100
"""Root isolation of a factor of at least this degree goes through :func:`antires_sym.work.check`."""


def isolation_estimate(degree, dps):
    """The expected cost of Arb's isolation of the roots of a degree-``degree`` factor at ``dps`` digits.

    A model fitted to ``fmpz_poly.complex_roots`` on random integer polynomials (python-flint 0.9, the
    reference machine of :mod:`antires_sym.work`): 0.5 s at degree 300 and 40 digits, 2.7 s at degree
    600, 10 s at degree 1000, the time growing about linearly with the working bits above ~220
    (7.4 s at degree 300 and 1000 digits).  Clustered roots cost more (refused apart, see
    :data:`MAX_CLUSTER_BITS`); the estimate is the order of magnitude, as every estimate of ``work``.

    >>> e = isolation_estimate(3000, 30)
    >>> round(e.seconds, -1), e.megabytes < 100
    (100.0, True)
    """
    bits = int(dps * 3.33) + 32
    seconds = 1e-6 * degree ** 2.3 * max(1.0, bits / 220)
    megabytes = 1 + 40 * degree * bits / 8e6  # the balls and Arb's working copies
    return work.Estimate(f"isolation of the roots of a factor of degree {degree} at {dps} digits",
                         seconds=seconds, megabytes=megabytes)


def _isolate_factor(q, dps):
    """Balls of the roots of an irreducible q (degree >= 2), relative radius < 10^-dps."""
    zp = q.numer()
    if zp.degree() >= _ESTIMATED_DEGREE:  # input can make this minutes or hours: estimated, limited
        work.check(isolation_estimate(zp.degree(), dps))
    bits = 0 if _separated(zp) else _cluster_bits(zp)
    if bits > MAX_CLUSTER_BITS:
        raise WorkLimitError(
            f"a factor of degree {zp.degree()} has roots that agree to about {int(bits / 3.32)} digits (estimated "
            f"from its discriminant); isolating them would take very long (limit {MAX_CLUSTER_BITS} bits). Such "
            "clusters come from input values of very different magnitudes")
    bits = int(dps * 3.33) + 32
    while bits <= _MAX_BITS:
        with flint.ctx.workprec(bits):
            balls = [c for c, _ in zp.complex_roots()]
            if all(_rel_ok(c, dps) for c in balls):
                return balls, bits
        bits *= 2
    raise PrecisionError(f"could not isolate the roots of {q} to {dps} digits within {_MAX_BITS} bits")


def isolate(p, dps=30, *, cache=None):
    """All distinct roots of an exact polynomial, certified to ``dps`` digits.

    Parameters
    ----------
    p : sympy.Poly over QQ, flint.fmpq_poly, or ascending coefficient list
        A nonzero polynomial.
    dps : int
        Significant digits.

    Returns
    -------
    list of Root
        Real roots in ascending order, then the complex ones by real part.

    Examples
    --------
    >>> [r.text for r in isolate([-2, 0, 1], dps=12)]
    ['-1.41421356237', '1.41421356237']
    >>> isolate([0, 0, 1, 1], dps=5)[1].multiplicity
    2

    Clustered roots, here of (x^2 - 2)(x^2 - 2 - 10^-40), are isolated and
    ordered exactly, whatever the digits asked for:

    >>> from fractions import Fraction
    >>> e = Fraction(1, 10**40)
    >>> rs = isolate([4 + 2 * e, 0, -4 - e, 0, 1], dps=3)
    >>> [r.text for r in rs]
    ['-1.41', '-1.41', '1.41', '1.41']
    >>> [r.factor(r.interval[0]) * r.factor(r.interval[1]) < 0 for r in rs]
    [True, True, True, True]
    """
    _check_dps(dps, cap=MAX_DPS + GUARD_DPS)
    fp = to_flint(p)
    if fp.is_zero():
        raise InvalidValueError("the zero polynomial has no isolated roots (every value is a root)")
    return isolate_factors(fp.factor()[1], dps, cache=cache)


def isolate_factors(factors, dps=30, *, cache=None):
    """The roots of a polynomial given by its factors ``[(q, e), ...]`` over QQ.

    Factors are merged by their monic form (multiplicities add), so the
    factor lists of g/c and of c can be passed together for g.  ``cache`` (a
    dict) keeps the roots of each irreducible factor at each dps: the factor
    that 42 of the helicopter's numerators share with Delta is isolated once.
    """
    _check_dps(dps, cap=MAX_DPS + GUARD_DPS)
    merged = {}
    for q, e in factors:
        if q.degree() < 1:
            continue
        q = q / q.leading_coefficient()
        key = poly_key(q)
        merged[key] = (q, merged.get(key, (q, 0))[1] + e)
    out = []
    for key, (q, e) in merged.items():
        roots = cache.get((key, dps)) if cache is not None else None
        if roots is None:
            roots = _factor_roots(q, dps)
            if cache is not None:
                cache[(key, dps)] = roots
        out.extend(r if e == 1 else replace(r, multiplicity=e) for r in roots)
    real = sorted((r for r in out if r.is_real), key=functools.cmp_to_key(_cmp_real))
    cplx = sorted((r for r in out if not r.is_real),
                  key=lambda r: (_fmpq_of_arb(r.enclosure.real.mid()), _fmpq_of_arb(r.enclosure.imag.mid())))
    return real + cplx


def _factor_roots(q, dps):
    """Roots (multiplicity 1) of one irreducible factor q."""
    if q.degree() == 1:
        c0, c1 = q.coeffs()
        r = -c0 / c1
        return [_make_root(_exact_ball(r, dps), 1, q, dps, exact=QQ(int(r.p), int(r.q)))]
    balls, _ = _isolate_factor(q, dps)
    return [_make_root(b, 1, q, dps) for b in balls]


def _exact_ball(q, dps):
    """The rational q as an Arb ball at the working precision of dps digits.

    flint.acb(q) rounds to the ambient precision (53 bits by default), which
    would give a rational root a relative radius near 1e-16 whatever dps is.
    """
    with flint.ctx.workprec(int(dps * 3.33) + 64):
        return flint.acb(q)


def _check_dps(dps, cap=MAX_DPS):
    """dps asked for by a caller: 1..MAX_DPS (internal refinements go further: ``cap=None``)."""
    if isinstance(dps, Integral) and not isinstance(dps, bool):
        dps = int(dps)  # a NumPy integer too
    if isinstance(dps, bool) or not isinstance(dps, int) or dps < 1 or (cap is not None and dps > cap):
        raise InvalidValueError(f"dps must be an integer 1..{cap or 'any'}, got {dps!r}")


def _bisect(q, lo, hi, s_lo):
    """Halve the isolating interval (lo, hi) of an irrational root of q, exactly."""
    mid = (lo + hi) / 2
    s = _sign(q, mid)  # != 0: an irreducible q of degree >= 2 has no rational root
    return (lo, mid) if s != s_lo else (mid, hi)


def _cmp_real(a, b):
    """Exact order of two real roots (distinct roots of a squarefree product)."""
    ar, br = a.enclosure.real, b.enclosure.real
    if ar < br:  # Arb's comparisons are rigorous: true only when certain
        return -1
    if ar > br:
        return 1
    if a.exact is not None:
        return -compare(b, a.exact) if b.exact is None else (a.exact > b.exact) - (a.exact < b.exact)
    if b.exact is not None:
        return compare(a, b.exact)
    if a.factor == b.factor and a.interval == b.interval:
        return 0
    qa, qb = a.factor, b.factor
    (alo, ahi), (blo, bhi) = ((flint.fmpq(int(x.numerator), int(x.denominator)) for x in r.interval)
                              for r in (a, b))
    sa, sb = _sign(qa, alo), _sign(qb, blo)
    for _ in range(_MAX_BITS):
        if ahi < blo:
            return -1
        if bhi < alo:
            return 1
        alo, ahi = _bisect(qa, alo, ahi, sa)
        sa = _sign(qa, alo)
        blo, bhi = _bisect(qb, blo, bhi, sb)
        sb = _sign(qb, blo)
    raise PrecisionError(f"cannot separate the real roots {a.text} and {b.text}")  # pragma: no cover


def _check_root(root, what):
    """The Root itself (a ClassifiedRoot gives its ``root``), or InputError."""
    root = getattr(root, "root", root) if not isinstance(root, Root) else root
    if isinstance(root, Root):
        return root
    raise InputError(f"{what} takes a Root (from isolate, or a ClassifiedRoot), got {root!r} "
                     f"(a {type(root).__name__})")


def compare(root, bound):
    """Sign of (root - bound) for a real root and a rational bound, decided exactly.

    Returns -1, 0 or 1 (0 only for a rational root equal to ``bound``).  No
    floating point is involved: with the isolating interval [lo, hi] of the
    root (``factor(lo)``, ``factor(hi)`` of opposite signs), a bound outside
    it is decided by the endpoints, and a bound inside by the sign of
    ``factor(bound)`` -- nonzero, because an irreducible factor of degree >= 2
    has no rational root -- against the sign at ``lo``.

    Examples
    --------
    >>> r = isolate([-2, 0, 1], dps=3)[1]
    >>> compare(r, "1.41421356237309"), compare(r, "1.41421356237310")
    (1, -1)
    >>> compare(isolate([1, 1], dps=3)[0], -1)
    0
    """
    root = _check_root(root, "compare")
    if not root.is_real:
        raise InvalidValueError(f"compare takes a real root, got {root.text}")
    bound = as_rational(bound, "bound")
    if root.exact is not None:
        return (root.exact > bound) - (root.exact < bound)
    b = flint.fmpq(int(bound.numerator), int(bound.denominator))
    x, bb = root.enclosure.real, flint.arb(b)  # bb: a ball around the bound (Arb's comparisons are rigorous)
    if x > bb:
        return 1
    if x < bb:
        return -1
    lo, hi = root.interval
    if bound <= lo:
        return 1
    if bound >= hi:
        return -1
    q = root.factor
    s_lo = _sign(q, flint.fmpq(int(lo.numerator), int(lo.denominator)))
    return 1 if _sign(q, b) == s_lo else -1

"""Working with certified roots: refine to more digits, the roots near a value, the nearest, an offset, and
decimal text rounded with a rigorous decision.
"""

import functools

import flint
import mpmath
from sympy import QQ

from ..errors import InputError, InvalidValueError, PrecisionError
from ..rational import as_rational
from .isolation import _MAX_BITS, _check_dps, _check_root, _cmp_real, _exact_ball, _isolate_factor, compare, isolate
from .root import _fmpq_of_arb, _make_root


def refine(root, dps):
    """The same root, certified to ``dps`` digits (usually more than it had).

    The new ball is chosen among the roots of ``root.factor`` at the new
    precision as the only one that meets the old enclosure; the precision is
    raised until exactly one does, so the identification is rigorous.

    Examples
    --------
    >>> r = isolate([-2, 0, 1], dps=5)[1]
    >>> refine(r, 40).text
    '1.414213562373095048801688724209698078570'
    """
    root = _check_root(root, "refine")
    _check_dps(dps, cap=None)
    dps = int(dps)
    if root.exact is not None:
        return _make_root(_exact_ball(flint.fmpq(int(root.exact.numerator), int(root.exact.denominator)), dps),
                          root.multiplicity, root.factor, dps, exact=root.exact)
    balls, bits = _isolate_factor(root.factor, dps)
    while True:
        hits = [b for b in balls if b.overlaps(root.enclosure)]
        if len(hits) == 1:
            return _make_root(hits[0], root.multiplicity, root.factor, dps)
        bits *= 2
        if bits > _MAX_BITS:  # pragma: no cover - the old ball held exactly one root
            raise PrecisionError(f"cannot identify the root {root.text} at {dps} digits")
        with flint.ctx.workprec(bits):
            balls = [c for c, _ in root.factor.numer().complex_roots()]


def nearest(roots, p0):
    """The real root nearest to the rational p0, decided in ball arithmetic.

    The distances |r - p0| are compared as Arb balls, refined (``refine``)
    until the least is separated from the others.  Roots at exactly the same
    distance on either side of p0 (r1 + r2 = 2 p0, which no ball separates)
    are a tie after four doublings of the digits, resolved to the smaller
    root.  Returns one of the given roots (not a refined copy).
    """
    original = list(roots)
    if not original:
        raise InvalidValueError("nearest() of no roots")
    q = as_rational(p0, "p0")
    c = flint.arb(flint.fmpq(int(q.numerator), int(q.denominator)))
    work, dps = original, max(r.dps for r in original)
    for _ in range(5):
        with flint.ctx.workprec(int(dps * 3.33) + 64):
            dist = [abs(r.enclosure.real - c) for r in work]
        i = min(range(len(work)), key=lambda j: float(dist[j].mid()))
        if all(j == i or dist[i] < dist[j] for j in range(len(work))):
            return original[i]
        dps *= 2
        work = [refine(r, dps) if r.exact is None else r for r in work]
    tied = [r for r, d in zip(original, dist, strict=True) if d.overlaps(dist[i])]
    return min(tied, key=functools.cmp_to_key(_cmp_real))


def near(p, center, tol, dps=30):
    """Is there a root of ``p`` within ``tol`` of ``center``?  Decided rigorously.

    Parameters
    ----------
    p : polynomial as for :func:`isolate`
    center : rational-like, or a pair (re, im) of rational-likes
        The claimed root, read exactly (decimal text is exact).
    tol : rational-like
        Absolute tolerance, >= 0.
    dps : int
        Digits of the enclosures reported.

    Returns
    -------
    (bool, list of Root)
        Whether some root r has |r - center| <= tol, and the roots that do
        (an empty list when none does).  Real roots and a real center are
        decided exactly from their isolating intervals; a complex root is
        decided on Arb balls refined until the ball lies inside or outside
        the disc (:class:`PrecisionError` if that never happens, i.e. a root
        exactly on the circle).

    Examples
    --------
    >>> ok, hits = near([-2, 0, 1], "1.41421", "1e-5")
    >>> ok, hits[0].text[:8]
    (True, '1.414213')
    >>> near([-2, 0, 1], "1.4142", "1e-5")[0]
    False
    """
    if isinstance(center, tuple):
        if len(center) != 2:
            raise InputError(f"the claimed root must be a number or a (re, im) pair, got {center!r}")
        c_re, c_im = (as_rational(c, "claimed root") for c in center)
    else:
        c_re, c_im = as_rational(center, "claimed root"), QQ(0)
    tol = as_rational(tol, "tolerance")
    if tol < 0:
        raise InvalidValueError(f"the tolerance must be >= 0, got {tol}")
    hits = [r for r in isolate(p, dps) if _within(r, c_re, c_im, tol)]
    return bool(hits), hits


def _within(r, c_re, c_im, tol):
    """|r - c| <= tol, exactly for real r and real c, else on refined Arb balls."""
    if r.exact is not None:
        d2 = (r.exact - c_re) ** 2 + c_im**2
        return d2 <= tol**2
    if r.is_real and c_im == 0:
        return compare(r, c_re - tol) >= 0 and compare(r, c_re + tol) <= 0
    c = flint.acb(flint.arb(flint.fmpq(int(c_re.numerator), int(c_re.denominator))),
                  flint.arb(flint.fmpq(int(c_im.numerator), int(c_im.denominator))))
    t = flint.arb(flint.fmpq(int(tol.numerator), int(tol.denominator)))
    dps = r.dps
    while dps * 3.33 < _MAX_BITS:
        with flint.ctx.workprec(int(dps * 3.33) + 64):
            d = (r.enclosure - c).abs_upper(), (r.enclosure - c).abs_lower()
            if d[0] <= t:
                return True
            if d[1] > t:
                return False
        dps *= 2
        r = refine(r, dps)
    raise PrecisionError(f"cannot decide whether the root {r.text} lies within {tol} of {c_re} + {c_im}j")


def offset(root, p0, dps):
    """``root - p0`` for a real root and a rational p0, to ``dps`` significant digits, certified.

    Values derived from a root (the designed ``1 + alpha``, a logarithmic
    sensitivity) need the root's distance to a bound to ``dps`` digits, not the
    root itself: alpha = -1 + 1e-24 printed to 10 digits is "-1.000000000",
    from which 1 + alpha would be 0.  The root is refined until the ball of
    ``root - p0`` has a relative radius below 10^-dps.

    Returns an mpmath ``mpf`` with at least ``dps + 10`` digits of precision
    (exactly 0 for a rational root equal to p0).

    Examples
    --------
    >>> from fractions import Fraction
    >>> e = Fraction(1, 10**30)
    >>> r = isolate([-1 + e**2, 0, 1], dps=5)[0]     # x^2 = 1 - 1e-60: the root -1 + 5e-61 ...
    >>> r.text, mpmath.nstr(offset(r, -1, 5), 5)
    ('-1.0000', '5.0e-61')
    """
    if not root.is_real:
        raise InvalidValueError(f"offset takes a real root, got {root.text}")
    _check_dps(dps, cap=None)
    q = as_rational(p0, "p0")
    if root.exact is not None:
        with mpmath.workdps(dps + 10):
            d = root.exact - q
            return mpmath.mpf(int(d.numerator)) / int(d.denominator)
    c = flint.fmpq(int(q.numerator), int(q.denominator))
    # the enclosure as it is first: Arb's balls are usually far tighter than the dps they were asked for
    work, r = root.dps, root
    while work * 3.33 < _MAX_BITS:
        if work > r.dps:
            r = refine(root, work)
        with flint.ctx.workprec(int(work * 3.33) + 64):
            d = r.enclosure.real - flint.arb(c)
            if d.rad() < abs(d).lower() * flint.arb(10) ** (-dps):
                man, exp = d.mid().man_exp()
                with mpmath.workprec(max(int(man).bit_length(), int((dps + 10) * 3.33))):
                    return +mpmath.mpf((int(man), int(exp)))
        work = dps + 5 if work < dps + 5 else work * 2
    raise PrecisionError(f"could not certify the distance of the root {root.text} to {q} to {dps} digits")


def _round_sig(x, digits):
    """(m, e): the exact rational x != 0 rounded to ``digits`` significant digits, x ~ m 10^e, half-even."""
    from fractions import Fraction

    x = Fraction(int(x.p), int(x.q))
    e = len(str(abs(x.numerator))) - len(str(x.denominator))  # 10^(e-1) < |x| < 10^(e+1)
    while abs(x) >= Fraction(10) ** e:
        e += 1
    while abs(x) < Fraction(10) ** (e - 1):
        e -= 1
    e -= digits  # now 10^(digits-1) <= |x| / 10^e < 10^digits
    m = round(x / Fraction(10) ** e)
    if abs(m) == 10**digits:
        m, e = m // 10, e + 1
    return m, e


def rounded(ball_at, digits, start=None):
    """The number enclosed by ``ball_at(dps)`` (an arb for each dps), correctly rounded to ``digits`` digits.

    A value computed from a certified root (w = sqrt(lambda), a ratio) and then
    printed to ``digits`` digits is rounded twice and can be off by nearly one
    unit in the last digit.  Here the enclosure is refined until both of its
    ends round to the same ``digits``-digit decimal, which is then the
    correctly rounded value (rounding is monotonic).  Returns the decimal text
    ``"<m>e<e>"`` (``"0"`` for an exact zero); past the precision cap (a value
    exactly half way between two decimals) the midpoint's rounding is returned.

    Examples
    --------
    >>> r = isolate([-2, 0, 1], dps=5)[1]
    >>> rounded(lambda d: refine(r, d).enclosure.real.sqrt(), 12)    # 2^(1/4), not sqrt of "1.4142"
    '118920711500e-11'
    """
    work = start or digits + 10
    while True:
        with flint.ctx.workprec(int(work * 3.33) + 64):
            b = ball_at(work)
            if b.is_zero() and b.is_exact():
                return "0"
            lo, hi = _fmpq_of_arb(b.lower()), _fmpq_of_arb(b.upper())
        if lo != 0 and hi != 0 and (lo > 0) == (hi > 0):
            a, z = _round_sig(lo, digits), _round_sig(hi, digits)
            if a == z or work * 3.33 * 2 >= _MAX_BITS:
                m, e = a if a == z else _round_sig((lo + hi) / 2, digits)
                return f"{m}e{e}"
        elif work * 3.33 * 2 >= _MAX_BITS:
            return "0"
        work *= 2

"""Roots of exact polynomials, certified, with exact decisions about them.

Every root is isolated by python-flint (Arb: ``fmpz_poly.complex_roots``), one
irreducible factor over QQ at a time, so multiple and clustered roots are
handled by the factorization and each root carries its multiplicity.  The
precision is raised until every enclosure has a relative radius below
10^-dps (:class:`PrecisionError` past a cap).  Rational roots (linear factors)
are exact.  A real root is real exactly (Arb returns real roots with an exact
zero imaginary part), and comparing a root with a rational bound is decided
exactly: every real root carries a rational isolating interval [lo, hi]
(its irreducible factor changes sign across it, checked exactly), and the
sign of (root - bound) follows from the sign of the factor at the rational
bound -- an irrational root is never equal to a rational.  Real roots are
sorted by the same exact comparisons (clustered roots of different factors
are separated by exact bisection), never by rounded midpoints.

The value reported for a root is a decimal of ``dps`` significant digits (an
mpmath number at that precision); ``radius`` bounds |value - root| rigorously.

Coefficients are ascending in this package.  :func:`mpmath_polyroots` is the
one place that adapts to mpmath's changing ``polyroots`` order (descending in
1.3, ``asc=`` in 1.4, ascending by default from 1.5).
"""

import functools
import inspect
from dataclasses import dataclass, replace
from numbers import Integral

import flint
import mpmath
from mpmath.libmp import from_man_exp
from sympy import QQ, Poly
from sympy.external.gmpy import GROUND_TYPES
from sympy.polys.polyclasses import DMP, DUP_Flint

from . import work
from ._numbers import number
from .display import Result
from .errors import InputError, InvalidValueError, PrecisionError, WorkLimitError
from .rational import as_rational

_FLINT_QQ = GROUND_TYPES == "flint"

__all__ = [
    "Root",
    "isolate",
    "isolate_factors",
    "poly_from_coeffs",
    "refine",
    "near",
    "nearest",
    "to_flint",
    "from_flint",
    "compare",
    "offset",
    "rounded",
    "MAX_DPS",
    "GUARD_DPS",
    "isolation_estimate",
    "mpmath_polyroots",
]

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


def to_flint(p):
    """A SymPy Poly (or ascending coefficient list) over QQ as ``flint.fmpq_poly``.

    Always a new object (``fmpq_poly`` is mutable).
    """
    if isinstance(p, flint.fmpq_poly):
        return p
    if isinstance(p, Poly):
        if p.get_domain() != QQ:
            p = p.set_domain(QQ)
        rep = getattr(p.rep, "_rep", None)
        if isinstance(rep, flint.fmpq_poly):  # SymPy with flint ground types holds one already
            return flint.fmpq_poly(rep)
        coeffs = p.rep.to_list()[::-1]
    else:
        if isinstance(p, (str, bytes, dict)) or not hasattr(p, "__iter__"):
            raise InputError(f"a polynomial must be a SymPy Poly, a flint.fmpq_poly or a list of ascending "
                             f"coefficients, got {p!r} (a {type(p).__name__})")
        coeffs = [as_rational(c, f"coefficient {i}") for i, c in enumerate(p)]
    return flint.fmpq_poly([flint.fmpq(int(c.numerator), int(c.denominator)) for c in coeffs])


def from_flint(p, gen):
    """``flint.fmpq_poly`` as a SymPy Poly in ``gen`` over QQ."""
    if _FLINT_QQ:  # SymPy's QQ polynomials are flint's: wrap a copy, no conversion
        return Poly.new(DUP_Flint.from_rep(flint.fmpq_poly(p), QQ), gen)
    return poly_from_coeffs([QQ(int(c.p), int(c.q)) for c in p.coeffs()], gen)


def poly_from_coeffs(coeffs, gen):
    """A Poly over QQ from *ascending* QQ coefficients (no option processing: a hot path)."""
    return Poly.new(DMP.from_list(list(coeffs)[::-1] or [QQ(0)], 0, QQ), gen)


@dataclass(frozen=True, repr=False)
class Root(Result):
    """One root of an exact polynomial, certified.

    Attributes
    ----------
    value : mpmath.mpf or mpmath.mpc
        The root to ``dps`` significant digits.
    text : str
        ``value`` as a decimal string of ``dps`` significant digits (real roots)
        or ``"re + im j"``.
    radius : mpmath.mpf
        Rigorous bound on |value - root| (includes the rounding to dps digits).
    enclosure : flint.acb
        An Arb ball that contains the root, relative radius < 10^-dps.
    multiplicity : int
    is_real : bool
        Decided exactly.
    exact : QQ element or None
        The root itself when it is rational.
    factor : flint.fmpq_poly
        The irreducible factor over QQ the root belongs to (its minimal
        polynomial, up to a constant).
    dps : int
    interval : tuple of two QQ, or None
        For a real root: an exact isolating interval ``(lo, hi)``, lo <= root
        <= hi, in which ``factor`` has no other root; for an irrational root
        ``factor(lo)`` and ``factor(hi)`` have opposite signs (checked
        exactly).  ``(exact, exact)`` for a rational root, ``None`` for a
        non-real root.
    """

    value: object
    text: str
    radius: object
    enclosure: object
    multiplicity: int
    is_real: bool
    exact: object
    factor: object
    dps: int
    interval: tuple = None

    def __str__(self):
        m = f" (x{self.multiplicity})" if self.multiplicity > 1 else ""
        return f"{self.text}{m}"

    def _summary(self):
        return f"{self}" + (" exact" if self.exact is not None else f" +/- {mpmath.nstr(self.radius, 2)}")

    def _row(self):
        return {"value": self.text, "exact": _exact_text(self.exact), "radius": self.radius,
                "multiplicity": self.multiplicity, "real": self.is_real}

    def to_dict(self):
        """JSON-ready: the value (``number``; complex: ``re``/``im``), radius, multiplicity, exact value."""
        if self.is_real:
            v = number(self.exact, dps=self.dps) if self.exact is not None else number(self.value, dps=self.dps)
            v["text"] = self.text
        else:
            v = {"re": number(mpmath.re(self.value), dps=self.dps), "im": number(mpmath.im(self.value), dps=self.dps),
                 "text": self.text}
        return {"value": v, "radius": number(self.radius, dps=3), "multiplicity": self.multiplicity,
                "real": self.is_real}

    def __reduce__(self):
        """Pickling (for Dask workers): flint's Arb ball and factor as exact (mantissa, exponent) pairs
        and coefficients; rebuilt with the same midpoint and factor, the radius rounded up by at most one
        unit of its 30-bit mantissa (still an enclosure)."""
        return (_unpickle_root, (self.value, self.text, self.radius, _acb_state(self.enclosure), self.multiplicity,
                                 self.is_real, self.exact, [flint.fmpq(c) for c in self.factor.coeffs()], self.dps,
                                 self.interval))


def _exact_text(q):
    if q is None:
        return None
    return str(q.numerator) if q.denominator == 1 else f"{q.numerator}/{q.denominator}"


def _arb_state(x):
    """An arb as exact ((mid mantissa, exponent), (radius mantissa, exponent)) integers."""
    (m, e), (rm, re) = x.mid().man_exp(), x.rad().man_exp()
    return (int(m), int(e)), (int(rm), int(re))


def _acb_state(z):
    return _arb_state(z.real), _arb_state(z.imag)


def _arb_from(state):
    (m, e), (rm, re) = state
    with flint.ctx.workprec(max(64, abs(m).bit_length() + 8)):  # the midpoint exactly, not rounded
        return flint.arb((m, e), (rm, re))


def _unpickle_root(value, text, radius, enclosure, multiplicity, is_real, exact, factor, dps, interval):
    ball = flint.acb(_arb_from(enclosure[0]), _arb_from(enclosure[1]))
    return Root(value, text, radius, ball, multiplicity, is_real, exact, flint.fmpq_poly(factor), dps, interval)


def _decimal(x, dps):
    """Decimal text of an arb midpoint to dps significant digits."""
    if x.is_zero():
        return "0"
    return _tidy(mpmath.nstr(_arb_mid_mpf(x, dps + 10), dps, min_fixed=-4, max_fixed=dps, strip_zeros=False))


def _tidy(text):
    """'-1.' (mpmath's 1-digit form) -> '-1'; '2.e+5' -> '2e+5'."""
    return text.replace(".e", "e") if ".e" in text else text.rstrip(".") if text.endswith(".") else text


def _arb_mid_mpf(x, dps):
    man, exp = x.mid().man_exp()
    with mpmath.workdps(dps):
        return +mpmath.mpf((int(man), int(exp)))


def _make_root(ball, mult, factor, dps, exact=None):
    with flint.ctx.workprec(int(dps * 3.33) + 64):
        return _make_root_prec(ball, mult, factor, dps, exact)


def _make_root_prec(ball, mult, factor, dps, exact):
    is_real = ball.imag.is_zero() and ball.imag.is_exact()
    # ``value`` is parsed with guard digits so that it is the decimal ``text``
    # to within 10^-(dps+10) (at dps digits the binary mpf could differ from
    # the text in its dps-th digit); ``radius`` bounds both |value - root| and
    # |text - root|.
    if exact is not None:
        text = _fmt_rational(exact, dps)
        with mpmath.workdps(dps + 10):
            value = mpmath.mpf(int(exact.numerator)) / int(exact.denominator)
        qe = flint.fmpq(int(exact.numerator), int(exact.denominator))
        radius = _upper(max(abs(flint.arb(text) - flint.arb(qe)), abs(_arb_of(value) - flint.arb(qe))))
        return Root(value, text, radius, ball, mult, True, exact, factor, dps, (exact, exact))
    re_text = _decimal(ball.real, dps)
    if is_real:
        text = re_text
        with mpmath.workdps(dps + 10):
            value = mpmath.mpf(text)
        approx = [flint.acb(flint.arb(text)), flint.acb(_arb_of(value))]
        interval = _isolating_interval(ball.real, factor)
    else:
        im_text = _decimal(ball.imag, dps)
        sign = "-" if im_text.startswith("-") else "+"
        text = f"{re_text} {sign} {im_text.lstrip('-')}j"
        with mpmath.workdps(dps + 10):
            value = mpmath.mpc(re_text, im_text)
        approx = [flint.acb(flint.arb(re_text), flint.arb(im_text)),
                  flint.acb(_arb_of(value.real), _arb_of(value.imag))]
        interval = None
    radius = max(_upper((a - ball).abs_upper()) for a in approx)
    return Root(value, text, radius, ball, mult, is_real, None, factor, dps, interval)


def _arb_of(x):
    """An mpmath mpf as an exact arb."""
    man, exp = x.man_exp  # not mpmath.mpf(x): that would round x to the ambient precision
    man = -int(man) if x < 0 else int(man)  # mpmath's man_exp gives |mantissa|
    return flint.arb(flint.fmpz(int(man))) * flint.arb(2) ** int(exp) if man else flint.arb(0)


def _fmpq_of_arb(x):
    """The exact rational value of an exact arb (a midpoint or an endpoint)."""
    man, exp = x.man_exp()
    man, exp = int(man), int(exp)
    return flint.fmpq(man * 2**exp) if exp >= 0 else flint.fmpq(man, 2**-exp)


def _sign(q, x):
    """Sign of the exact polynomial q at the rational x."""
    v = q(x)
    return (v > 0) - (v < 0)


def _to_qq(x):
    return QQ(int(x.p), int(x.q))


def _isolating_interval(real_ball, factor):
    """Exact rational [lo, hi] from the real ball of an irrational real root, checked.

    Arb guarantees the ball isolates one root of the squarefree factor; the
    sign change of the factor over the rational endpoints is verified here
    exactly, so the interval is an isolating interval by itself.
    """
    # mid -/+ rad exactly: lower()/upper() round to the working precision, which can widen the ball of a root
    # clustered within 2^-prec of another (w = 1e-30 on the helicopter) until it holds both
    mid, rad = _fmpq_of_arb(real_ball.mid()), _fmpq_of_arb(real_ball.rad())
    lo, hi = mid - rad, mid + rad
    if _sign(factor, lo) * _sign(factor, hi) >= 0:  # pragma: no cover - Arb's guarantee
        raise PrecisionError(f"no sign change of a factor of degree {factor.degree()} over the enclosure of its "
                             f"root near {real_ball.mid().str(10)}")
    return _to_qq(lo), _to_qq(hi)


def _upper(x):
    """An mpmath number >= the nonnegative arb x (Arb's upper bound is exact)."""
    man, exp = x.upper().mid().man_exp()
    return mpmath.mp.make_mpf(from_man_exp(int(man), int(exp)))  # exact: no rounding down


def _fmt_rational(q, dps):
    if q == 0:
        return "0"
    with mpmath.workdps(dps + 10):
        v = mpmath.mpf(int(q.numerator)) / int(q.denominator)
    return _tidy(mpmath.nstr(v, dps, min_fixed=-4, max_fixed=dps, strip_zeros=False))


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
        key = repr(q)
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
    lo, hi = root.interval
    if bound <= lo:
        return 1
    if bound >= hi:
        return -1
    q = root.factor
    b = flint.fmpq(int(bound.numerator), int(bound.denominator))
    s_lo = _sign(q, flint.fmpq(int(lo.numerator), int(lo.denominator)))
    return 1 if _sign(q, b) == s_lo else -1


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


def mpmath_polyroots(coeffs, dps=30, **kwargs):
    """mpmath.polyroots on *ascending* coefficients, whatever mpmath's version.

    An uncertified float cross-check; the package's own roots come from
    :func:`isolate`.
    """
    coeffs = list(coeffs)
    while coeffs and coeffs[-1] == 0:
        coeffs.pop()
    with mpmath.workdps(dps):
        conv = [mpmath.mpf(int(q.numerator)) / int(q.denominator)
                for q in (as_rational(c, "coefficient") for c in coeffs)]
        if "asc" in inspect.signature(mpmath.polyroots).parameters:
            return mpmath.polyroots(conv, asc=True, **kwargs)
        return mpmath.polyroots(conv[::-1], **kwargs)

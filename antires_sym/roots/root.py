"""A certified root, :class:`Root`, and the conversions around it: SymPy Poly <-> flint, mpmath's order.

A :class:`Root` carries its Arb enclosure, its decimal text at ``dps`` digits, its rigorous radius and, for a
real root, a rational isolating interval; this module builds it from a ball and converts polynomials between
SymPy, python-flint (ascending) and mpmath (:func:`mpmath_polyroots`, the one place that adapts to its order).
"""

import inspect
from dataclasses import dataclass, field

import flint
import mpmath
from mpmath.libmp import dps_to_prec, from_man_exp, to_str
from sympy import QQ, Poly
from sympy.external.gmpy import GROUND_TYPES
from sympy.polys.polyclasses import DMP, DUP_Flint

from .._numbers import number
from ..display import Result
from ..errors import InputError, PrecisionError
from ..rational import as_rational

_FLINT_QQ = GROUND_TYPES == "flint"

_LAZY = object()
"""The isolating interval of a real irrational :class:`Root` not built yet."""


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
        non-real root.  Built from ``enclosure`` when first read (a search
        writes thousands of roots and reads none of their intervals).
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
    _interval: tuple = field(default=None, repr=False, compare=False)  # _LAZY: from the enclosure when read

    @property
    def interval(self):
        if self._interval is _LAZY:  # (a function of enclosure and factor: not compared, not shown)
            object.__setattr__(self, "_interval", _isolating_interval(self.enclosure.real, self.factor))
        return self._interval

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
        """Pickling (for the worker processes): flint's Arb ball and factor as exact (mantissa, exponent) pairs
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
    return _tidy(mid_text(x, dps, min_fixed=-4, max_fixed=dps, strip_zeros=False))


def mid_text(x, dps, guard=10, **kwargs):
    """``mpmath.nstr`` of an arb's midpoint rounded to ``dps + guard`` digits, to ``dps`` digits.

    The same bytes as ``nstr(+mpf((man, exp)), dps, **kwargs)`` under ``workdps(dps + guard)``
    (round to nearest at ``dps_to_prec(dps + guard)`` bits, then mpmath's decimal conversion),
    without building the mpf or entering a precision context: this runs once per root and per
    printed number of a search.  ``tests/test_roots.py`` checks the two agree on many values.

    >>> import flint
    >>> mid_text(flint.arb(2).sqrt(), 6)
    '1.41421'
    """
    man, exp = x.mid().man_exp()
    return to_str(from_man_exp(int(man), int(exp), dps_to_prec(dps + guard), "n"), dps, **kwargs)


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
        interval = _LAZY  # Root.interval: _isolating_interval(ball.real, factor) when first read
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


def poly_key(q):
    """A hashable key of an exact ``flint.fmpq_poly``, equal exactly when the polynomials are equal.

    Its canonical form as integers, ``(denominator, *numerator coefficients)`` (``fmpz``, whose hash
    is cheap; ``fmpq_poly`` is not hashable, and a tuple of ``fmpq`` hashes slowly): the key of the
    caches of factors and roots shared by the DOF of one response, about 3x cheaper than ``repr``
    on the helicopter's large coefficients.

    >>> import flint
    >>> poly_key(flint.fmpq_poly([1, 2], 3)) == poly_key(flint.fmpq_poly([flint.fmpq(1, 3), flint.fmpq(2, 3)]))
    True
    >>> poly_key(flint.fmpq_poly([1, 2], 3)) == poly_key(flint.fmpq_poly([1, 2], 5))
    False
    """
    return (q.denom(), *q.numer().coeffs())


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

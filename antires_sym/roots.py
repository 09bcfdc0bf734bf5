"""Roots of exact polynomials, certified, with exact decisions about them.

Every root is isolated by python-flint (Arb: ``fmpz_poly.complex_roots``), one
irreducible factor over QQ at a time, so multiple and clustered roots are
handled by the factorization and each root carries its multiplicity.  The
precision is raised until every enclosure has a relative radius below
10^-dps (:class:`PrecisionError` past a cap).  Rational roots (linear factors)
are exact.  A real root is real exactly (Arb returns real roots with an exact
zero imaginary part), and comparing a root with a rational bound is decided
exactly: an irrational root is never equal to a rational, so its ball is
refined until it excludes the bound.

The value reported for a root is a decimal of ``dps`` significant digits (an
mpmath number at that precision); ``radius`` bounds |value - root| rigorously.

Coefficients are ascending in this package.  :func:`mpmath_polyroots` is the
one place that adapts to mpmath's changing ``polyroots`` order (descending in
1.3, ``asc=`` in 1.4, ascending by default from 1.5).
"""

import inspect
from dataclasses import dataclass

import flint
import mpmath
from sympy import QQ, Poly

from .errors import PrecisionError
from .rational import as_rational

__all__ = ["Root", "isolate", "to_flint", "from_flint", "compare", "mpmath_polyroots"]

_MAX_BITS = 1 << 16


def to_flint(p):
    """A SymPy Poly (or ascending coefficient list) over QQ as ``flint.fmpq_poly``."""
    if isinstance(p, flint.fmpq_poly):
        return p
    if isinstance(p, Poly):
        if p.get_domain() != QQ:
            p = p.set_domain(QQ)
        coeffs = p.rep.to_list()[::-1]
    else:
        coeffs = [as_rational(c, "coefficient") for c in p]
    return flint.fmpq_poly([flint.fmpq(int(c.numerator), int(c.denominator)) for c in coeffs])


def from_flint(p, gen):
    """``flint.fmpq_poly`` as a SymPy Poly in ``gen`` over QQ."""
    coeffs = [QQ(int(c.p), int(c.q)) for c in p.coeffs()]
    return Poly.from_list(list(reversed(coeffs)) or [QQ(0)], gen, domain=QQ)


@dataclass(frozen=True)
class Root:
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

    def __str__(self):
        m = f" (x{self.multiplicity})" if self.multiplicity > 1 else ""
        return f"{self.text}{m}"


def _decimal(x, dps):
    """Decimal text of an arb midpoint to dps significant digits."""
    if x.is_zero():
        return "0"
    return mpmath.nstr(_arb_mid_mpf(x, dps + 10), dps, min_fixed=-4, max_fixed=dps, strip_zeros=False)


def _arb_mid_mpf(x, dps):
    man, exp = x.mid().man_exp()
    with mpmath.workdps(dps):
        return +mpmath.mpf((int(man), int(exp)))


def _make_root(ball, mult, factor, dps, exact=None):
    with flint.ctx.workprec(int(dps * 3.33) + 64):
        return _make_root_prec(ball, mult, factor, dps, exact)


def _make_root_prec(ball, mult, factor, dps, exact):
    is_real = ball.imag.is_zero() and ball.imag.is_exact()
    if exact is not None:
        text = _fmt_rational(exact, dps)
        with mpmath.workdps(dps):
            value = mpmath.mpf(int(exact.numerator)) / int(exact.denominator)
        radius = _upper(abs(flint.arb(text) - flint.arb(flint.fmpq(int(exact.numerator), int(exact.denominator)))))
        return Root(value, text, radius, ball, mult, True, exact, factor, dps)
    re_text = _decimal(ball.real, dps)
    if is_real:
        text = re_text
        with mpmath.workdps(dps):
            value = mpmath.mpf(text)
        approx = flint.acb(flint.arb(text))
    else:
        im_text = _decimal(ball.imag, dps)
        sign = "-" if im_text.startswith("-") else "+"
        text = f"{re_text} {sign} {im_text.lstrip('-')}j"
        with mpmath.workdps(dps):
            value = mpmath.mpc(re_text, im_text)
        approx = flint.acb(flint.arb(re_text), flint.arb(im_text))
    radius = _upper((approx - ball).abs_upper())
    return Root(value, text, radius, ball, mult, is_real, None, factor, dps)


def _upper(x):
    """An mpmath number >= the nonnegative arb x (Arb's upper bound is exact)."""
    man, exp = x.upper().mid().man_exp()
    return mpmath.mpf((int(man), int(exp)))


def _fmt_rational(q, dps):
    if q == 0:
        return "0"
    with mpmath.workdps(dps + 10):
        v = mpmath.mpf(int(q.numerator)) / int(q.denominator)
    return mpmath.nstr(v, dps, min_fixed=-4, max_fixed=dps, strip_zeros=False)


def _rel_ok(ball, dps):
    rad = ball.real.rad() + ball.imag.rad()
    mag = ball.abs_lower()
    return rad < mag * flint.arb(10) ** (-dps)


def _isolate_factor(q, dps):
    """Balls of the roots of an irreducible q (degree >= 2), relative radius < 10^-dps."""
    zp = q.numer()
    bits = int(dps * 3.33) + 32
    while bits <= _MAX_BITS:
        with flint.ctx.workprec(bits):
            balls = [c for c, _ in zp.complex_roots()]
            if all(_rel_ok(c, dps) for c in balls):
                return balls, bits
        bits *= 2
    raise PrecisionError(f"could not isolate the roots of {q} to {dps} digits within {_MAX_BITS} bits")


def isolate(p, dps=30):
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
    """
    if dps < 1:
        raise PrecisionError(f"dps must be a positive integer, got {dps!r}")
    fp = to_flint(p)
    if fp.is_zero():
        raise ValueError("the zero polynomial has no isolated roots")
    out = []
    _, factors = fp.factor()
    for q, e in factors:
        if q.degree() == 1:
            c0, c1 = q.coeffs()
            r = -c0 / c1
            exact = QQ(int(r.p), int(r.q))
            out.append(_make_root(flint.acb(r), e, q, dps, exact=exact))
            continue
        balls, _ = _isolate_factor(q, dps)
        out.extend(_make_root(b, e, q, dps) for b in balls)
    out.sort(key=lambda r: (not r.is_real, float(r.enclosure.real.mid()), float(r.enclosure.imag.mid())))
    return out


def compare(root, bound):
    """Sign of (root - bound) for a real root and a rational bound, decided exactly.

    Returns -1, 0 or 1.  The ball is refined until it excludes ``bound`` (an
    irrational root never equals a rational).
    """
    if not root.is_real:
        raise ValueError("compare takes a real root")
    bound = as_rational(bound, "bound")
    if root.exact is not None:
        return (root.exact > bound) - (root.exact < bound)
    b = flint.fmpq(int(bound.numerator), int(bound.denominator))
    ball = root.enclosure.real
    bits = int(root.dps * 3.33) + 32
    while ball.contains(b):
        bits *= 2
        if bits > _MAX_BITS:  # pragma: no cover - cannot happen for an isolated root
            raise PrecisionError(f"cannot separate the root {root.text} from {bound}")
        with flint.ctx.workprec(bits):
            cands = [c.real for c, _ in root.factor.numer().complex_roots()
                     if c.imag.is_zero() and c.real.overlaps(ball)]
        ball = cands[0]
    return 1 if ball > b else -1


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

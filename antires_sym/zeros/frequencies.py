"""Certified, correctly rounded frequencies: w = sqrt(lambda) in rad/s and Hz from a certified root.

Every root lambda is isolated by :func:`antires_sym.roots.isolate` (Arb balls,
exact multiplicities from the factorization over QQ, exact comparisons);
w = sqrt(lambda) in rad/s and w / (2 pi) in Hz are printed *correctly rounded*
to ``dps`` significant digits: the ball of w is narrowed until both of its
ends round to the same decimal, so the printed digits are those of the true
value, and ``radius`` bounds |printed - true|.  lambda = 0 (a rigid-body mode)
is exact.  A frequency off the real axis (:class:`ComplexFrequency`) has each
part (real, imaginary) of its w, Hz and lambda correctly rounded the same way
(a part whose ball keeps containing 0 is printed as 0, the radius bounding it).
"""

from dataclasses import dataclass
from fractions import Fraction

import flint
import mpmath
from sympy import QQ

from .._numbers import Real
from ..display import Result
from ..errors import InvalidValueError, PrecisionError
from ..roots import _fmpq_of_arb, _fmt_rational, compare, refine

_GUARD = 8
"""Extra digits of the root enclosures, so that w and Hz usually round at the first try."""


_HALF = flint.fmpq(1, 2)
_LOG10_2 = 0.30102999566398120


def _pow10(e):
    """10^e as an exact fmpq (e of either sign)."""
    return flint.fmpq(flint.fmpz(10) ** e) if e >= 0 else flint.fmpq(1, flint.fmpz(10) ** -e)


def _exponent(a):
    """e with 10^e <= a < 10^(e+1), for the rational a > 0 (exactly; the bit lengths give the first guess)."""
    e = int((a.p.bit_length() - a.q.bit_length()) * _LOG10_2)
    while _pow10(e) > a:
        e -= 1
    while _pow10(e + 1) <= a:
        e += 1
    return e


def _round_sig(q, dps):
    """The rational q (an fmpq) rounded to dps significant digits, to nearest (ties to even), exactly.

    In integers (python-flint): q / 10^(e + 1 - dps) rounded to an integer, e the exponent of q.
    """
    if q == 0:
        return flint.fmpq(0)
    a = abs(q)
    unit = _pow10(_exponent(a) + 1 - dps)
    t = a / unit
    n = t.floor()
    rest = t - n
    if rest > _HALF or (rest == _HALF and n % 2 == 1):
        n += 1
    r = n * unit
    return r if q > 0 else -r


def _round_up(q, digits=2):
    """A decimal >= q >= 0 with ``digits`` significant digits (for radii: never below the bound)."""
    if q == 0:
        return flint.fmpq(0)
    r = _round_sig(q, digits)
    if r < q:
        r += _pow10(_exponent(r) + 1 - digits)
    return r


def _rounded(ball, dps):
    """(decimal, bound) when every point of the real ball rounds to one decimal, else None.

    ``decimal`` (an fmpq of dps significant digits) is then the correctly
    rounded value of every number in the ball, and ``bound`` >= |decimal - x|.
    """
    lo, hi = _fmpq_of_arb(ball.lower()), _fmpq_of_arb(ball.upper())
    r = _round_sig(lo, dps)
    if _round_sig(hi, dps) != r:
        return None
    return r, max(abs(r - lo), abs(hi - r))


def _text(q, dps):
    """The decimal text of q (an fmpq of at most ``dps`` significant digits) as ``dps`` digits.

    The text :func:`antires_sym.roots._fmt_rational` gives (mpmath's ``nstr`` with ``min_fixed=-4``,
    ``max_fixed=dps``, zeros kept), written from the digits directly: fixed-point when the leading
    digit's exponent e is -4 < e < dps, else ``d.ddde+X``; ``1.`` is ``1``.  A rational with more digits
    goes through ``_fmt_rational`` itself.
    """
    if q == 0:
        return "0"
    a = abs(q)
    e = _exponent(a)
    m = a * _pow10(dps - 1 - e)
    if m.q != 1:  # pragma: no cover - every caller passes a rounded decimal
        return _fmt_rational(QQ(int(q.p), int(q.q)), dps)
    digits = str(m.p)
    if -4 < e < dps:
        body = "0." + "0" * (-e - 1) + digits if e < 0 else digits[:e + 1] + "." + digits[e + 1:]
    else:
        body = digits[0] + "." + digits[1:] + (f"e+{e}" if e >= 0 else f"e{e}")
    if ".e" in body:
        body = body.replace(".e", "e")
    elif body.endswith("."):
        body = body[:-1]
    return "-" + body if q < 0 else body


def _mpf_up(q):
    """The rational q >= 0 (an fmpq) as an mpmath number >= q (rounded up: a bound stays a bound)."""
    return mpmath.mpf(mpmath.libmp.from_rational(int(q.p), int(q.q), 64, "u"))


def _exact_sqrt(q):
    """sqrt(q) as an fmpq when the fmpq q >= 0 is the square of a rational, else None."""
    if q.p.is_square() and q.q.is_square():
        return flint.fmpq(q.p.isqrt(), q.q.isqrt())
    return None


def _fraction(q):
    return Fraction(int(q.p), int(q.q))


@dataclass(frozen=True, repr=False)
class Frequency(Result):
    """A real frequency, certified: lambda = w^2 a certified root, w and Hz correctly rounded.

    Attributes
    ----------
    root : roots.Root
        The root lambda (rad^2/s^2), with its Arb ball, isolating interval and
        multiplicity (for a damped response: the root lambda = w^2 of the
        factor r(-lambda), q(s) = r(s^2), that puts s = +-i w on the axis).
    kind : str
        ``"antiresonance"``, ``"cancelled"`` (a pole-zero pair that cancels
        exactly) or ``"pole"`` (a natural frequency).
    w, hz : Real
        sqrt(lambda) in rad/s and sqrt(lambda) / (2 pi) in Hz, correctly
        rounded to ``dps`` significant digits: mpmath numbers whose ``.text``
        (and ``str``) is the rounded decimal and ``.exact`` the exact value when
        lambda is the square of a rational (else ``None``).
    radius, hz_radius : mpmath.mpf
        Rigorous bounds on |w - true w| (rad/s) and |hz - true Hz|.
    radius_text : str
        ``radius`` as a decimal of two digits, rounded up.
    lam_text : str
        lambda correctly rounded to ``dps`` digits.
    w_enclosure, hz_enclosure : flint.arb
        Balls that contain the true w and Hz.
    dps : int
    """

    root: object
    kind: str
    w: str
    hz: str
    radius: object
    hz_radius: object
    radius_text: str
    lam_text: str
    w_enclosure: object
    hz_enclosure: object
    dps: int

    @property
    def multiplicity(self):
        return self.root.multiplicity

    @property
    def rigid(self):
        """True for lambda = 0 exactly: a rigid-body mode (a pole), or a zero of the static response."""
        return self.root.exact is not None and self.root.exact == 0

    @property
    def value(self):
        """w as an mpmath number (the decimal ``w``)."""
        with mpmath.workdps(self.dps + 5):
            return mpmath.mpf(self.w)

    def __float__(self):
        return float(self.value)

    def name(self):
        """``"rigid-body mode"`` for a pole at lambda = 0, ``"static"`` for a zero there, else ``""``."""
        if not self.rigid:
            return ""
        return "rigid-body mode" if self.kind in ("pole", "cancelled") else "static (w = 0)"

    def to_dict(self):
        """The JSON form: ``w``, ``hz``, ``radius``, ``lambda`` as JSON numbers with their correctly
        rounded text (:func:`~antires_sym._numbers.numbers_in`), ``multiplicity``, ..."""
        from .._numbers import numbers_in

        out = {"w": str(self.w), "hz": str(self.hz), "radius": self.radius_text,
               "multiplicity": self.multiplicity, "lambda": self.lam_text}
        if self.rigid:
            out["rigid"] = True
        return numbers_in(out)

    def __str__(self):
        m = f" (x{self.multiplicity})" if self.multiplicity > 1 else ""
        tag = f"  {self.name()}" if self.rigid else ""
        return f"{self.w} rad/s  {self.hz} Hz{m}{tag}"

    @property
    def exact(self):
        """w exactly (a Fraction) when lambda is the square of a rational, else ``None``."""
        return self.w.exact

    @property
    def text(self):
        return self.w.text

    def _summary(self):
        return f"{self.kind} {self}"

    def _row(self):
        return {"kind": self.kind, "w (rad/s)": self.w, "Hz": self.hz, "radius (rad/s)": self.radius_text,
                "multiplicity": self.multiplicity, "": self.name()}


def frequency(root, kind, dps):
    """The :class:`Frequency` of a certified root lambda >= 0 (decided exactly), at ``dps`` digits."""
    if not root.is_real or compare(root, 0) < 0:
        raise InvalidValueError(f"lambda = {root.text} is not a real frequency (lambda < 0 or complex)")
    if root.exact is not None:
        q = flint.fmpq(int(root.exact.numerator), int(root.exact.denominator))
        ex = _exact_sqrt(q)
    else:
        q, ex = None, None
    r, digits = root, max(root.dps, dps + _GUARD)
    for _ in range(12):
        prec = int(digits * 3.33) + 64
        with flint.ctx.workprec(prec):
            if q is not None:
                lam_ball = flint.arb(q)
            else:
                if r.dps < digits:
                    r = refine(r, digits)
                lam_ball = r.enclosure.real
            w_ball = flint.arb(ex) if ex is not None else lam_ball.nonnegative_part().sqrt()
            hz_ball = w_ball / (2 * flint.arb.pi())
            lam_r = (_round_sig(q, dps), abs(_round_sig(q, dps) - q)) if q is not None else _rounded(lam_ball, dps)
            w_r = (_round_sig(ex, dps), abs(_round_sig(ex, dps) - ex)) if ex is not None else _rounded(w_ball, dps)
            hz_r = (flint.fmpq(0), flint.fmpq(0)) if (ex is not None and ex == 0) else _rounded(hz_ball, dps)
        if lam_r is not None and w_r is not None and hz_r is not None:
            wb, hb = _round_up(w_r[1], 2), _round_up(hz_r[1], 2)
            exact = _fraction(ex) if ex is not None else None
            return Frequency(root, kind, Real(_text(w_r[0], dps), exact=exact),
                             Real(_text(hz_r[0], dps), exact=Fraction(0) if ex == 0 else None),
                             _mpf_up(wb), _mpf_up(hb),
                             _text(wb, 2) if wb else "0", _text(lam_r[0], dps), w_ball, hz_ball, dps)
        digits *= 2
    raise PrecisionError(f"cannot round w = sqrt({root.text}) to {dps} digits")  # pragma: no cover


@dataclass(frozen=True, repr=False)
class ComplexFrequency(Result):
    """A frequency off the real axis: a damped zero or pole, or an undamped zero with lambda < 0 or complex.

    Attributes
    ----------
    root : roots.Root
        The certified root it comes from: in s = i w (damped), or in lambda
        (undamped, or a damped factor r(s^2) read as r(-lambda)).
    kind : str
        ``"zero"``, ``"cancelled"`` or ``"pole"``.
    w, hz : str
        w (rad/s) and w / (2 pi) (Hz) as ``"re + im j"`` text, each part to
        ``dps`` significant digits; undamped, w = sqrt(lambda) (principal branch).
    radius : mpmath.mpf
        A rigorous bound on |w - true w|, rad/s.
    lam_text : str
        lambda = w^2 as text.
    w_enclosure : flint.acb
        A ball that contains the true w.
    """

    root: object
    kind: str
    w: str
    hz: str
    radius: object
    radius_text: str
    lam_text: str
    w_enclosure: object
    dps: int

    @property
    def multiplicity(self):
        return self.root.multiplicity

    @property
    def value(self):
        """w as an mpmath complex number (the midpoint of ``w_enclosure``; ``w`` is its text)."""
        z = self.w_enclosure
        with mpmath.workdps(self.dps + 5):
            return mpmath.mpc(mpmath.mpf(z.real.mid().str(self.dps + 5, radius=False)),
                              mpmath.mpf(z.imag.mid().str(self.dps + 5, radius=False)))

    def __complex__(self):
        return complex(self.value)

    def to_dict(self):
        """As :meth:`Frequency.to_dict`; ``w``, ``hz`` and ``lambda`` complex (``re``, ``im``, ``text``)."""
        from .._numbers import numbers_in

        return numbers_in({"w": str(self.w), "hz": str(self.hz), "radius": self.radius_text,
                           "multiplicity": self.multiplicity, "lambda": self.lam_text})

    def __str__(self):
        m = f" (x{self.multiplicity})" if self.multiplicity > 1 else ""
        return f"w = {self.w} rad/s  (lambda = {self.lam_text}){m}"

    def _summary(self):
        return f"{self.kind} {self}"

    def _row(self):
        return {"kind": self.kind, "w (rad/s)": self.w, "Hz": self.hz, "radius (rad/s)": self.radius_text,
                "multiplicity": self.multiplicity, "": ""}


def _part_text(x, dps):
    """(text, bound): the real ball x to dps digits (its midpoint rounded) and a bound on the error."""
    if x.is_zero():
        return "0", flint.fmpq(0)
    d = _round_sig(_fmpq_of_arb(x.mid()), dps)
    lo, hi = _fmpq_of_arb(x.lower()), _fmpq_of_arb(x.upper())
    return _text(d, dps), max(abs(d - lo), abs(hi - d))


def _complex_text(z, dps):
    """(text, bound) of a complex ball, ``"re + im j"``; the bound covers both parts."""
    (re, b1), (im, b2) = _part_text(z.real, dps), _part_text(z.imag, dps)
    if im == "0":
        return re, b1
    sign = "-" if im.startswith("-") else "+"
    return f"{re} {sign} {im.lstrip('-')}j", b1 + b2


def _complex_frequency(w_ball, root, kind, dps, w_of=None):
    """The :class:`ComplexFrequency` of the ball ``w_ball`` of w (computed from ``root``).

    Each part (real, imaginary) of w, Hz and lambda is *correctly rounded* to ``dps``
    significant digits, as for real frequencies: ``w_of`` maps an enclosure of the root to the
    ball of w, and the root is refined (``roots.refine``, digits doubled) until both ends of
    every part's ball round to the same decimal.  A part whose ball keeps containing 0 (its
    true value may be 0) is printed as 0, with the radius bounding it.  ``radius`` bounds
    |printed w - true w| (both parts).
    """
    r, digits = root, max(getattr(root, "dps", dps), dps + _GUARD)
    for attempt in range(12):
        with flint.ctx.workprec(int(digits * 3.33) + 64):
            if w_of is not None and attempt:
                r = refine(r, digits) if r.exact is None else r
                w_ball = w_of(r.enclosure)
            hz = w_ball / (2 * flint.arb.pi())
            lam_ball = w_ball * w_ball
            # the ends of the balls at this precision (at the ambient 53 bits x.lower() and x.upper()
            # are rounded outwards by ~1e-16 relative: the bound was 1e-14, not 1e-30)
            parts = [_rounded_part(x, dps, settle=w_of is None or attempt >= 4)
                     for z in (w_ball, hz, lam_ball) for x in (z.real, z.imag)]
        if all(p is not None for p in parts):
            wt, ht, lt = (_join(parts[i], parts[i + 1], dps) for i in (0, 2, 4))
            bound = _round_up(parts[0][1] + parts[1][1], 2)
            return ComplexFrequency(root, kind, wt, ht, _mpf_up(bound), _text(bound, 2) if bound else "0", lt,
                                    w_ball, dps)
        digits *= 2
    raise PrecisionError(f"cannot round w of the root {root.text} to {dps} digits")  # pragma: no cover


def _rounded_part(x, dps, settle):
    """(decimal, bound) of one real part: exact 0, correctly rounded (:func:`_rounded`), or, once
    ``settle``, 0 for a ball that contains 0 and the midpoint's rounding otherwise (the bound
    covers the ball); None: refine."""
    if x.is_zero():
        return flint.fmpq(0), flint.fmpq(0)
    done = _rounded(x, dps)
    if done is not None or not settle:
        return done
    lo, hi = _fmpq_of_arb(x.lower()), _fmpq_of_arb(x.upper())
    if lo <= 0 <= hi:
        return flint.fmpq(0), max(-lo, hi)
    d = _round_sig(_fmpq_of_arb(x.mid()), dps)
    return d, max(abs(d - lo), abs(hi - d))


def _sqrt_of(root):
    """w = sqrt(lambda), principal branch, as a map of enclosures (lambda < 0 real: i sqrt(-lambda), Re w = 0)."""
    if root.is_real:
        return lambda e: flint.acb(0, (-e.real).sqrt())
    return lambda e: e.sqrt()


def _join(re, im, dps):
    rt, it = _text(re[0], dps) if re[0] else "0", _text(im[0], dps) if im[0] else "0"
    if it == "0":
        return rt
    sign = "-" if it.startswith("-") else "+"
    return f"{rt} {sign} {it.lstrip('-')}j"


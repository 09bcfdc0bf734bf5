"""Damped designs: the real parameter of least amplitude (issue: damped designs).

With damping (rotor aerodynamic damping, or a user C) g_k and Delta have
Gaussian-rational coefficients, and a real alpha (or beta) can in general not
make x_k exactly zero.  For real p,

    abs(x_k(p))^2 = P(p) / Q(p),   P = Re(g_k)^2 + Im(g_k)^2,  Q = Re(Delta)^2 + Im(Delta)^2,

a real rational function with exact QQ coefficients.  Its minimizers over the
realizable range p > lower are among

* the real common roots of Re(g_k) and Im(g_k) -- exact antiresonances that
  survive damping (amplitude exactly 0), and
* the real roots of the numerator of the derivative, S = P' Q - P Q', at
  which S changes sign from - to + (local minima; decided exactly).

All of these are exact polynomials: their roots are certified (Arb) and the
amplitude at each is evaluated in ball arithmetic, so the choice of the
minimum is decided rigorously (precision is raised until the balls separate).
The infimum may also be approached at the end of the range (p -> lower, or
p -> infinity) without being attained; that is reported beside the minimum.
"""

from dataclasses import dataclass

import flint
import mpmath

from ..display import Result
from ..errors import NoSolutionError
from ..roots import compare, isolate, to_flint

__all__ = ["DampedDesign", "identically_zero", "minimize_amplitude"]


@dataclass(frozen=True, repr=False)
class DampedDesign(Result):
    """The realizable parameter that minimizes abs(x_k) for a damped structure.

    Attributes
    ----------
    dof : int
    root : Root
        The minimizing parameter (certified), ``root.text`` at ``dps`` digits.
    amplitude : mpmath.mpf
        abs(x_k) there.
    original : mpmath.mpf
        abs(x_k) at p0 (alpha = 0 or beta = 1... for Method 1, the unmodified structure).
    reduction : mpmath.mpf or None
        100 (1 - amplitude / original), percent; None when the unmodified
        response is exactly zero (``original_zero``): the percent reduction is
        then undefined.
    exact_zero : bool
        True when Re(g_k) and Im(g_k) share the root: an exact antiresonance.
    candidates : tuple of (Root, mpmath.mpf)
        Every realizable stationary point with its amplitude, ascending in p.
    boundary : tuple of (str, mpmath.mpf or None)
        The limits of abs(x_k) at the ends of the range, ``("lower", v)`` and
        ``("infinity", v)`` (None for an infinite limit).
    global_minimum : bool
        False when an end of the range has a smaller limit: then ``root`` is the
        best local minimum and the infimum is approached, not attained, at that end.
    tied : tuple of Root
        The other minimizers whose amplitude equals ``amplitude`` (exact zeros,
        or balls that still overlap at 8 times the working precision, as for
        mirror-image minima); ``root`` is the one nearest to p0.  Empty when the
        minimum is unique.
    original_zero : bool
        True when x_k of the unmodified structure (p = p0) is exactly zero, decided
        exactly (P(p0) = 0): then ``reduction`` is None, and :meth:`note` says so.
    w : rational or None
        The excitation frequency, when the response carries it (for :meth:`note`).
    """

    dof: int
    root: object
    amplitude: object
    original: object
    reduction: object
    exact_zero: bool
    candidates: tuple
    boundary: tuple
    global_minimum: bool = True

    def _summary(self):
        kind = "exact zero" if self.exact_zero else "least amplitude"
        return f"DOF {self.dof}: {kind} at {self.root.text}, {mpmath.nstr(self.reduction, 4)} % reduction"

    def _row(self):
        return {"dof": self.dof, "parameter": self.root.value, "amplitude": self.amplitude,
                "original": self.original, "reduction %": self.reduction, "exact zero": self.exact_zero,
                "global minimum": self.global_minimum}

    def to_dict(self):
        from ..display import jsonable

        return {**jsonable(self._row()), "root": self.root.to_dict()}
    tied: tuple = ()
    original_zero: bool = False
    w: object = None

    @property
    def value(self):
        return self.root.value

    def note(self):
        """The sentence for an unmodified response that is exactly zero, or None."""
        if not self.original_zero:
            return None
        at = "" if self.w is None else f" at w = {self.w}"
        return f"DOF {self.dof}: the unmodified response is exactly zero{at}; percent reduction undefined"


def _arb_poly(fp):
    return flint.arb_poly([flint.arb(c) for c in fp.coeffs()])


def _ratio_ball(P, Q, root, bits):
    with flint.ctx.workprec(bits):
        x = root.enclosure.real if root.exact is None else flint.arb(
            flint.fmpq(int(root.exact.numerator), int(root.exact.denominator)))
        if root.exact is None and bits > int(root.dps * 3.33) + 64:
            # refine the root's ball to the working precision first
            balls = [c.real for c, _ in root.factor.numer().complex_roots()
                     if c.imag.is_zero() and c.real.overlaps(x)]
            x = balls[0]
        return _arb_poly(P)(x) / _arb_poly(Q)(x)


def _sqrt_mpf(ball, dps):
    man, exp = ball.mid().man_exp()
    with mpmath.workdps(dps):
        return mpmath.sqrt(mpmath.mpf((int(man), int(exp)))) if not ball.is_zero() else mpmath.mpf(0)


def minimize_amplitude(response, dof, *, p0=0, dps=30, w=None):
    """The realizable real parameter of least abs(x_dof), exactly decided.

    Parameters
    ----------
    response : ComplexRationalResponse
        From ``Modification(...).response(damped_structure, w)``.  (A
        RationalResponse works too: its imaginary parts are zero.)
    dof : int
        1-based DOF.
    p0 : rational-like
        The parameter of the unmodified structure (0 for alpha), for the reduction.
    dps : int
    w : rational-like, optional
        The excitation frequency of ``response``, only for the words of
        :meth:`DampedDesign.note`.

    Raises
    ------
    NoSolutionError
        When abs(x_dof) has no realizable stationary point (it is monotone on
        the range: the infimum is at an end and is not attained).

    Examples
    --------
    >>> from antires_sym.models import helicopter
    >>> from antires_sym.methods.modification import Modification
    >>> r = Modification((12, 19)).response(helicopter(damping=True), 60)
    >>> d = minimize_amplitude(r, 31, dps=8)
    >>> d.root.text, d.exact_zero  # the rotor damping does not reach this fuselage zero
    ('-0.76025257', True)
    >>> d = minimize_amplitude(r, 21, dps=8)  # a blade DOF: damping leaves a residual
    >>> d.root.text, d.exact_zero, round(float(d.reduction), 2)
    ('-0.85367499', False, 96.6)
    """
    P, Q = response.amplitude_squared(dof) if hasattr(response, "amplitude_squared") else _real_pq(response, dof)
    fP, fQ = to_flint(P), to_flint(Q)
    if not fP.is_zero():  # cancel the common factor (the part of Delta that g_k shares)
        c = fP.gcd(fQ)
        fP, fQ = fP / c, fQ / c
    lower = response.lower
    if fP.is_zero():
        raise NoSolutionError(f"x_{dof} is identically zero: every {response.param} is an antiresonance")
    if hasattr(response, "amplitude_squared"):
        re, im = response.g[dof - 1]
        common = to_flint(re).gcd(to_flint(im)) if not im.is_zero else to_flint(re)
    else:
        common = to_flint(response.g[dof - 1])
    S = fP.derivative() * fQ - fP * fQ.derivative()
    bits0 = int(dps * 3.33) + 64
    cands = []
    seen = set()
    for poly, zero in ((common, True), (S, False)):
        if poly.is_zero() or poly.degree() < 1:
            continue
        for r in isolate(poly, dps):
            if not r.is_real or compare(r, lower) <= 0 or fQ % r.factor == 0:
                continue
            key = (str(r.factor), r.text)
            if key in seen:
                continue
            seen.add(key)
            is_zero = zero and fP % r.factor == 0
            if is_zero or _is_local_min(S, r, bits0):
                cands.append((r, is_zero))
    if not cands:
        raise NoSolutionError(
            f"abs(x_{dof}) has no realizable local minimum in {response.param} > {lower}: "
            "it is monotone there or only has maxima, and its infimum lies at an end of the range")
    r0 = as_q(p0)
    zeros = [r for r, z in cands if z]
    bits = int(dps * 3.33) + 64
    tied = []
    while True:
        balls = [(r, z, flint.arb(0) if z else _ratio_ball(fP, fQ, r, bits)) for r, z in cands]
        if zeros:  # amplitude exactly 0: of these, the least change from p0
            tied = [t for t in balls if t[1]]
            best = min(tied, key=lambda t: abs(t[0].value - mpmath.mpf(int(r0.p)) / int(r0.q)))
            break
        best = min(balls, key=lambda t: float(t[2].mid()))
        if all(t is best or best[2] < t[2] for t in balls):
            break
        if bits > 8 * (int(dps * 3.33) + 64):
            # equal to within ~4 dps digits: a tie (it happens, e.g. mirror-image minima);
            # of the tied points take the least change from p0, and say which others tie
            tied = [t for t in balls if t[2].overlaps(best[2])]
            best = min(tied, key=lambda t: abs(t[0].value - mpmath.mpf(int(r0.p)) / int(r0.q)))
            break
        bits *= 2
    tied = tuple(t[0] for t in sorted(tied, key=lambda t: float(t[0].enclosure.real.mid())) if t is not best)
    # P(p0) == 0 exactly: the unmodified x_k is exactly zero, and no percentage of it is defined
    original_zero = fP(r0) == 0
    orig = mpmath.mpf(0) if original_zero else _sqrt_mpf(_arb_poly(fP)(flint.arb(r0)) / _arb_poly(fQ)(flint.arb(r0)),
                                                          dps)
    amp = _sqrt_mpf(best[2], dps)
    if original_zero:
        reduction = None
    else:
        with mpmath.workdps(dps):
            reduction = 100 * (1 - amp / orig)
    boundary = (("lower", _limit_at(fP, fQ, lower, dps)), ("infinity", _limit_inf(fP, fQ, dps)))
    ordered = sorted(balls, key=lambda t: float(t[0].enclosure.real.mid()))
    cand_out = tuple((r, _sqrt_mpf(b, dps)) for r, _, b in ordered)
    glob = best[1] or all(v is None or v >= amp for _, v in boundary)
    return DampedDesign(dof, best[0], amp, orig, reduction, best[1], cand_out, boundary, glob, tied,
                        original_zero, w)


def identically_zero(response, dof):
    """True when x_dof(p) is zero for every parameter p (its numerator g_dof is the zero polynomial).

    Then every p is an exact antiresonance of DOF ``dof``, damped or not, and
    :func:`minimize_amplitude` has nothing to choose (it raises NoSolutionError).
    """
    g = response.g[dof - 1]
    parts = g if isinstance(g, tuple) else (g,)
    return all(to_flint(q).is_zero() for q in parts)


def _is_local_min(S, root, bits):
    """Does S = Q^2 (P/Q)' change sign from - to + at the real root?  Decided in ball arithmetic.

    With S = q^e T (q the root's irreducible factor, T coprime to q), S changes
    sign iff e is odd, and then has the sign of q'(r) T(r) just right of r.
    """
    q = root.factor
    e, T = 0, S
    while T % q == 0:
        T, e = T / q, e + 1
    if e % 2 == 0:
        return False
    if root.exact is not None:
        x = flint.fmpq(int(root.exact.numerator), int(root.exact.denominator))
        return (q.derivative()(x) * T(x)) > 0
    while True:
        with flint.ctx.workprec(bits):
            balls = [c.real for c, _ in q.numer().complex_roots()
                     if c.imag.is_zero() and c.real.overlaps(root.enclosure.real)]
            v = _arb_poly(q.derivative())(balls[0]) * _arb_poly(T)(balls[0])
            if not v.contains(0):
                return v > 0
        bits *= 2


def as_q(p):
    from ..rational import as_rational

    q = as_rational(p, "p0")
    return flint.fmpq(int(q.numerator), int(q.denominator))


def _limit_at(fP, fQ, lower, dps):
    x = as_q(lower)
    q = fQ(x)
    if q == 0:
        return None
    v = fP(x) / q
    with mpmath.workdps(dps):
        return mpmath.sqrt(mpmath.mpf(int(v.p)) / int(v.q))


def _limit_inf(fP, fQ, dps):
    if fP.degree() > fQ.degree():
        return None
    if fP.degree() < fQ.degree():
        return mpmath.mpf(0)
    v = fP.leading_coefficient() / fQ.leading_coefficient()
    with mpmath.workdps(dps):
        return mpmath.sqrt(mpmath.mpf(int(v.p)) / int(v.q))


def _real_pq(response, dof):
    """P, Q for a real RationalResponse (no damping): g^2 and Delta^2."""
    g = response.g[dof - 1]
    return g**2, response.Delta**2

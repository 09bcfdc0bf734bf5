"""x_k(w) as an exact rational function of the frequency: :func:`response`, its result types, and the checks.

Undamped, x_k(lambda) = N_k(lambda) / Delta(lambda) in lambda = w^2 over QQ
(:class:`FrequencyResponse`); damped, in s = i w over QQ, read in w over QQ_I
(:class:`DampedFrequencyResponse`).  The polynomials come from the integer
pencil (:mod:`.pencil`, by the route it chooses), the common factor
c = gcd(N_k, Delta) is cancelled exactly and every root is certified
(:mod:`.frequencies`, :mod:`.spectrum`).
"""

from dataclasses import dataclass, field, replace

import flint
from sympy import QQ, Symbol

from ..display import Result, jsonable, latex_symbol, shown
from ..errors import InputError, InvalidValueError
from ..methods.appendant import lam
from ..model import Structure
from ..rational import as_rational
from ..roots import from_flint, isolate, isolate_factors, to_flint
from .frequencies import _GUARD, _complex_frequency, _sqrt_of, frequency
from .pencil import _load_column, _Pencil, _Scaled
from .spectrum import Spectrum, _in_range, _range, _real_frequency, _Table

w = Symbol("w")
"""The excitation frequency w (rad/s): the variable of a damped response."""

s_ = Symbol("s")
"""s = i w, in which a damped response is held (real coefficients)."""


def determinant(structure):
    """Delta = det(Z) as an exact polynomial: det(K - lambda M) over QQ, or det(K + s C + s^2 M) when damped.

    The true determinant (leading coefficient included), in lambda (in s = i w
    when damped), by either exact route of :func:`response`.

    Examples
    --------
    >>> from sympy import QQ
    >>> from sympy.polys.matrices import DomainMatrix
    >>> M = DomainMatrix([[QQ(2), QQ(0)], [QQ(0), QQ(1)]], (2, 2), QQ)
    >>> K = DomainMatrix([[QQ(1400), QQ(-400)], [QQ(-400), QQ(400)]], (2, 2), QQ)
    >>> s = Structure(M=M, K=K, f=DomainMatrix([[QQ(1)], [QQ(0)]], (2, 1), QQ))
    >>> determinant(s).as_expr()
    2*lambda**2 - 2200*lambda + 400000
    """
    from .. import _args, work

    _args.structure(structure)
    p = _Pencil(structure)
    with work.start(p.estimate((0,) * structure.N)) as progress:
        Delta = p.delta(progress)
    return from_flint(Delta / flint.fmpq(p.L) ** structure.N, s_ if p.damped else lam)


def response(structure, dof, *, input=None, pencil=None, method=None):
    """x_k as an exact rational function of frequency (Eq. Z1), common factors cancelled.

    Parameters
    ----------
    structure : Structure
        Undamped (a :class:`FrequencyResponse` in lambda = w^2) or damped (a
        :class:`DampedFrequencyResponse`: in s = i w over QQ, and in w over QQ_I).
    dof : int
        The response DOF k (1-based).
    input : int, optional
        The transfer receptance R[k, input]: the response to a unit force at
        DOF ``input`` instead of the structure's load f.
    pencil : optional
        The evaluated pencil of ``structure`` from an earlier call
        (``FrequencyResponse.pencil``), so that Delta is not computed again.
    method : {None, "banded", "dense", "charpoly"}
        The exact route (see ``_Pencil``): one elimination over ZZ[lambda] in
        the band, determinants at rank M + 1 points and interpolation, or
        the characteristic polynomial of M^-1 K (undamped, M invertible), the
        numerators by the determinant lemma or all at once by the adjugate's
        expansion, whichever costs less (:mod:`antires_sym.zeros.charpoly`);
        default: banded for N >= 24 with a narrow band, else charpoly where it
        applies, else dense.  All give the same polynomials (the tests compare
        them with ==).  For several DOF of one structure, :func:`responses`.

    Examples
    --------
    Two masses m1 = 2, m2 = 1 on springs k1 = 1000 (to ground), k2 = 400, load
    on mass 1: x_1 vanishes at w^2 = k2 / m2 = 400.

    >>> from sympy import QQ
    >>> from sympy.polys.matrices import DomainMatrix
    >>> M = DomainMatrix([[QQ(2), QQ(0)], [QQ(0), QQ(1)]], (2, 2), QQ)
    >>> K = DomainMatrix([[QQ(1400), QQ(-400)], [QQ(-400), QQ(400)]], (2, 2), QQ)
    >>> s = Structure(M=M, K=K, f=DomainMatrix([[QQ(1)], [QQ(0)]], (2, 1), QQ))
    >>> x = response(s, 1)
    >>> x.numerator.as_expr(), x.denominator.as_expr()
    (200 - lambda/2, lambda**2 - 1100*lambda + 200000)
    >>> [(f.w, f.w.exact) for f in x.spectrum(dps=6).antiresonances]   # a number; exact: w^2 = 400
    [(20.0000, Fraction(20, 1))]
    >>> x.at(10)            # exact, at w = 10 rad/s
    3/2000
    """
    from .. import _args

    _args.structure(structure)
    k = _args.dof(structure, dof) - 1
    if input is not None:
        input = _args.dof(structure, input, "input")
    p = pencil if pencil is not None else _Pencil(structure, method=method)
    if p.structure is not structure:
        raise InputError("the pencil given belongs to another structure")
    column, Lf = _load_column(structure, input)
    from .. import work

    with work.start(p.estimate(column)) as progress:
        share = 0.5 if p.method == "dense" and p._Delta is None else 1.0  # two determinant sweeps, or one
        # x_k = (e_k^T adj(A) Lf f) / det A with A = L Z: x_k = (L / Lf) numerator / det A
        Nk = p.numerator(column, k, _Scaled(progress, share)) * flint.fmpq(p.L, Lf)
        Delta = p.delta(_Scaled(progress, 1 - share, share))
    if Delta.is_zero():
        raise InputError(f"det Z is identically zero for {structure.name}: some combination of DOF has "
                         "neither mass, damping nor stiffness (a mechanism), so x(w) is undefined at every w")
    lc = Delta.leading_coefficient()
    Nk, Delta = Nk / lc, Delta / lc
    cls, gen = (DampedFrequencyResponse, s_) if p.damped else (FrequencyResponse, lam)
    return cls(dof, input, *_cancel(Nk, Delta, gen), structure, p)


def responses(structure, dofs=None, *, input=None, method=None):
    """x_k for several DOF of one structure (default: every DOF), one pencil for all (Eq. Z1).

    The same :class:`FrequencyResponse` objects as :func:`response` for each DOF, ``==`` them;
    Delta is computed once, the numerators together where the route can (the banded
    elimination gives every DOF's at once, the characteristic-polynomial route expands
    adj(K - lambda M) f once, :mod:`antires_sym.zeros.charpoly`), and every irreducible
    factor of Delta, shared by the responses' poles and cancelled pairs, is isolated and
    rounded once for all of them.

    Parameters
    ----------
    structure : Structure
    dofs : iterable of int or str, optional
        The response DOF (1-based numbers or labels); default every DOF, 1 .. N.
    input, method
        As for :func:`response`.

    Returns
    -------
    tuple of FrequencyResponse (DampedFrequencyResponse when damped), in the order of ``dofs``.

    Examples
    --------
    >>> from antires_sym.models import helicopter
    >>> xs = responses(helicopter())
    >>> len(xs), xs[30] == response(helicopter(), 31), [x.dof for x in xs[:3]]
    (44, True, [1, 2, 3])
    """
    from .. import _args

    _args.structure(structure)
    ks = list(range(1, structure.N + 1)) if dofs is None else \
        [_args.dof(structure, d, "dofs") for d in _args.sequence(dofs, "dofs", "DOF numbers or labels")]
    if not ks:
        raise InputError("responses: no DOF given (dofs is empty); give at least one, or None for every DOF")
    if input is not None:
        input = _args.dof(structure, input, "input")
    p = _Pencil(structure, method=method)
    p.expect(_load_column(structure, input)[0], len(set(ks)))
    return tuple(response(structure, k, input=input, pencil=p) for k in ks)


def _cancel(Nk, Delta, gen):
    """(N / c, Delta / c, c) as Polys in ``gen``, c = gcd(N, Delta) monic; (0, 1, 1) when N = 0."""
    if Nk.is_zero():
        one = from_flint(flint.fmpq_poly([1]), gen)
        return from_flint(Nk, gen), one, one
    c = Nk.gcd(Delta)
    c = c / c.leading_coefficient()
    return from_flint(Nk / c, gen), from_flint(Delta / c, gen), from_flint(c, gen)


@dataclass(frozen=True, repr=False)
class FrequencyResponse(Result):
    """x_k(lambda) = numerator / denominator exactly, lambda = w^2 (undamped; Eq. Z1).

    Attributes
    ----------
    dof : int
        The response DOF k (1-based).
    input : int or None
        The input DOF j of a transfer receptance R[k, j]; None for the load f.
    numerator, denominator : sympy.Poly
        In ``lam`` over QQ, after cancellation: x_k = numerator / denominator
        exactly, the denominator monic.
    cancelled : sympy.Poly
        The monic common factor c = gcd(N_k, Delta) that cancelled (1 when none).
    structure : Structure
    """

    dof: int
    input: object
    numerator: object
    denominator: object
    cancelled: object
    structure: object = field(repr=False)
    pencil: object = field(default=None, repr=False, compare=False)
    _cache: dict = field(default_factory=dict, repr=False, compare=False)

    variable = lam

    def __post_init__(self):  # display only: the Polys show factored, 6-digit LaTeX (antires_sym.display.Poly)
        for name in ("numerator", "denominator", "cancelled"):
            object.__setattr__(self, name, shown(getattr(self, name)))

    @property
    def identically_zero(self):
        """True when x_k vanishes at every frequency (e.g. a DOF on a plane of symmetry)."""
        return self.numerator.is_zero

    @property
    def damped(self):
        return False

    def describe(self):
        s = self.structure
        what = f"R[{self.dof}, {self.input}] (unit force at DOF {self.input})" if self.input is not None \
            else "x_k under the load f"
        return f"DOF {self.dof} ({s.labels[self.dof - 1]}) of {s.name}: {what}"

    def _roots(self, name, dps):
        """The certified roots of ``name`` (numerator, cancelled, denominator), memoized.

        With the pencil at hand, the roots of each irreducible factor are isolated once for every
        response of that pencil (``pencil.root_cache``), and the cancelled factor and the
        denominator, both divisors of Delta, are factored from Delta's factorization.
        """
        key = (name, dps)
        if key not in self._cache:
            poly = getattr(self, name)
            if poly.is_zero or poly.degree() <= 0:
                roots = []
            elif self.pencil is None:
                roots = isolate(poly, dps + _GUARD)
            else:
                fp = to_flint(poly)
                factors = self.pencil.delta_factors(fp) if name != "numerator" else None
                roots = isolate_factors(factors if factors is not None else fp.factor()[1], dps + _GUARD,
                                        cache=self.pencil.root_cache)
            self._cache[key] = roots
        return self._cache[key]

    def _frequency(self, root, kind, dps):
        """:func:`frequency` of ``root``, computed once per root for every response of the pencil."""
        if self.pencil is None:
            return frequency(root, kind, dps)
        cache, key = self.pencil.frequency_cache, (id(root.enclosure), dps)
        hit = cache.get(key)
        if hit is None or hit[0] is not root.enclosure:  # (the ball itself is kept: its id is not reused)
            hit = cache[key] = (root.enclosure, frequency(root, kind, dps))
        f = hit[1]
        return f if f.root is root and f.kind == kind else replace(f, root=root, kind=kind)

    def spectrum(self, dps=30, lo=None, hi=None):
        """The certified :class:`Spectrum` (antiresonances, cancelled pairs, poles) in [lo, hi] rad/s.

        ``lo``, ``hi`` (rational-like, read exactly) filter the real
        frequencies, decided exactly; zeros at no real frequency are always
        listed.
        """
        lo, hi = _range(lo, hi)
        sets = {}
        for kind, name in (("antiresonance", "numerator"), ("cancelled", "cancelled"), ("pole", "denominator")):
            real, other = [], []
            for r in self._roots(name, dps):
                if _real_frequency(r):
                    if _in_range(r, lo, hi):
                        real.append(self._frequency(r, kind, dps))
                else:  # lambda < 0 or complex: w = sqrt(lambda), principal branch
                    w_of = _sqrt_of(r)
                    with flint.ctx.workprec(int((dps + _GUARD) * 3.33) + 64):
                        wz = w_of(r.enclosure)
                    other.append(_complex_frequency(wz, r, "zero" if kind == "antiresonance" else kind, dps, w_of))
            sets[kind] = (real, other)
        return Spectrum(_Table(sets["antiresonance"][0]), _Table(sets["cancelled"][0] + sets["cancelled"][1]),
                        _Table(sets["pole"][0] + sets["pole"][1]), _Table(sets["antiresonance"][1]), lo, hi)

    def antiresonances(self, dps=30, lo=None, hi=None):
        """The antiresonance frequencies of x_k in [lo, hi] (certified), ascending."""
        return self.spectrum(dps, lo, hi).antiresonances

    def poles(self, dps=30, lo=None, hi=None):
        """The natural frequencies x_k shows (its resonances), ascending."""
        return self.spectrum(dps, lo, hi).poles

    def at(self, w):
        """x_k at the frequency w (rad/s, rational-like, read exactly), exact over QQ.

        Raises :class:`~antires_sym.errors.ResonanceError` at a pole.
        """
        from ..errors import ResonanceError

        q = as_rational(w, "frequency w")
        x = flint.fmpq(int(q.numerator), int(q.denominator)) ** 2
        d = to_flint(self.denominator)(x)
        if d == 0:
            raise ResonanceError(f"w = {q} rad/s is a natural frequency x_{self.dof} shows: it resonates there")
        v = to_flint(self.numerator)(x) / d
        return QQ(int(v.p), int(v.q))

    def full(self):
        """(N_k, Delta): numerator and denominator *before* cancellation (monic Delta)."""
        return self.numerator * self.cancelled, self.denominator * self.cancelled

    def to_float(self):
        """Float ascending coefficients (numerator, denominator) in the variable (lambda; s when damped)."""
        import numpy as np

        return (np.array([float(c) for c in to_flint(self.numerator).coeffs()] or [0.0]),
                np.array([float(c) for c in to_flint(self.denominator).coeffs()]))

    # -- the result protocol (antires_sym.display) --

    @property
    def units(self):
        """The unit system of the structure (:class:`~antires_sym.units.Units`)."""
        return self.structure.units

    def coeffs(self, part="numerator", order="ascending"):
        """The exact coefficients (Fractions) of ``part`` (``"numerator"``, ``"denominator"``,
        ``"cancelled"``) in the variable, in ``order`` (``"ascending"``: ours, constant first;
        ``"descending"``: python-control's and SciPy's, leading first)."""
        from ..display import coefficients

        if part not in ("numerator", "denominator", "cancelled"):
            raise InvalidValueError(f"part {part!r}: expected 'numerator', 'denominator' or 'cancelled'")
        return coefficients(getattr(self, part), order)

    def _summary(self):
        v = "s" if self.damped else "lambda"
        what = f"R[{self.dof}, {self.input}]" if self.input is not None else f"x_{self.dof}"
        return (f"{what}({v}) of {self.structure.name}: degree {self.numerator.degree()}/"
                f"{self.denominator.degree()}, {self.cancelled.degree()} cancelled")

    def _row(self):
        return {"dof": self.dof, "input": self.input, "label": self.structure.labels[self.dof - 1],
                "variable": "s" if self.damped else "λ = ω²", "numerator degree": self.numerator.degree(),
                "denominator degree": self.denominator.degree(), "cancelled degree": self.cancelled.degree(),
                "model": self.structure.name, "units": self.units.system}

    def _repr_latex_(self):
        """x_k = numerator / denominator, coefficients to six digits (the exact Polys are the attributes)."""
        from ..response import _poly_latex

        v = self.variable
        num = _poly_latex(self.numerator, v) if not self.numerator.is_zero else "0"
        what = f"R_{{{self.dof},{self.input}}}" if self.input is not None else f"x_{{{self.dof}}}"
        extra = f" \\quad (\\text{{cancelled: degree {self.cancelled.degree()}}})" if self.cancelled.degree() else ""
        return f"${what}({latex_symbol(v)}) \\approx \\frac{{{num}}}{{{_poly_latex(self.denominator, v)}}}{extra}$"

    def to_dict(self):
        """JSON-ready: exact ascending coefficients of numerator, denominator and cancelled factor."""
        return {"dof": self.dof, "input": self.input, "variable": str(self.variable), "order": "ascending",
                "numerator": jsonable(self.coeffs("numerator")),
                "denominator": jsonable(self.coeffs("denominator")),
                "cancelled": jsonable(self.coeffs("cancelled")), "model": self.structure.name,
                "units": self.units.to_dict()}

    def plot(self, ax=None, *, lo=None, hi=None, **kwargs):
        """|x_k(w)| against w (:func:`antires_sym.plots.frequency_response`); returns the Axes."""
        from ..plots import frequency_response

        return frequency_response(self.structure, self.dof, lo=lo, hi=hi, input=self.input, ax=ax, w=None,
                                  **kwargs)

    def to_control(self):
        """This response as a python-control ``TransferFunction`` in s (the ``control`` extra).

        The exact cancelled form: x_k(s) = numerator / denominator after the common factor c
        (``self.cancelled``, a pole-zero pair the load does not excite or DOF k does not see)
        was divided out exactly, so the transfer function has no near-cancelling pole and zero
        (undamped: lambda = w^2 = -s^2).  The float coefficients are descending, as python-control
        expects; the returned object's ``notes`` attribute says what cancelled.
        """
        from .._optional import require

        control = require("control", "control")

        def in_s(poly):
            asc = [float(c) for c in self.coeffs(poly)] or [0.0]
            if self.damped:
                out = asc
            else:  # lambda = -s^2: c_j lambda^j -> c_j (-1)^j s^(2j)
                out = [0.0] * (2 * len(asc) - 1)
                for j, c in enumerate(asc):
                    out[2 * j] = c * (-1) ** j
            return out[::-1]

        tf = control.tf(in_s("numerator"), in_s("denominator"))
        tf.notes = (f"exact cancellation of a common factor of degree {self.cancelled.degree()} in "
                    f"{'s' if self.damped else 'lambda = -s^2'}" if self.cancelled.degree() else "nothing cancelled")
        return tf



# -- damped: s = i w --------------------------------------------------------------------------------

def _even_part(q):
    """r with q(s) = r(s^2) when q is even (q(-s) = q(s)), else None."""
    c = q.coeffs()
    if any(c[i] != 0 for i in range(1, len(c), 2)):
        return None
    return flint.fmpq_poly(c[0::2])


def _in_w(p):
    """p(s) at s = i w: the (real, imaginary) parts as QQ polynomials in w (coefficients c_j i^j)."""
    c = p.coeffs()
    re = [c[j] * (-1) ** (j // 2) if j % 2 == 0 else 0 for j in range(len(c))]
    im = [c[j] * (-1) ** (j // 2) if j % 2 == 1 else 0 for j in range(len(c))]
    return from_flint(flint.fmpq_poly(re), w), from_flint(flint.fmpq_poly(im), w)


@dataclass(frozen=True, repr=False)
class DampedFrequencyResponse(FrequencyResponse):
    """x_k(w) of a damped structure: a rational function of w over QQ_I, cancelled exactly.

    The same attributes as :class:`FrequencyResponse`, with ``numerator``,
    ``denominator`` and ``cancelled`` polynomials in s = i w over QQ (real
    coefficients: det(K + s C + s^2 M) and e_k^T adj(K + s C + s^2 M) f);
    :attr:`numerator_w`, :attr:`denominator_w`, :attr:`cancelled_w` are the
    same in w over QQ_I, as pairs (real part, imaginary part) of QQ
    polynomials (the coefficient of w^j is c_j i^j: real for even j,
    imaginary for odd j).  Multiplicities are in w.
    """

    variable = s_

    @property
    def damped(self):
        return True

    @property
    def numerator_w(self):
        """The numerator in w: (real, imaginary) QQ polynomials."""
        return _in_w(to_flint(self.numerator))

    @property
    def denominator_w(self):
        return _in_w(to_flint(self.denominator))

    @property
    def cancelled_w(self):
        return _in_w(to_flint(self.cancelled))

    def _factor_roots(self, name, dps):
        """[(how, roots, e)] per irreducible factor q^e of a polynomial in s, decided exactly.

        ``how`` is ``"lambda"`` for q(s) = r(s^2) (roots of r(-lambda), lambda =
        w^2: real frequencies where lambda >= 0) and ``"s"`` otherwise (no root
        on the imaginary axis but s = 0: q irreducible and not even has no
        pair +-i w0, w0 > 0).
        """
        key = (name, dps)
        if key not in self._cache:
            out = []
            poly = getattr(self, name)
            if not poly.is_zero and poly.degree() > 0:
                for q, e in to_flint(poly).factor()[1]:
                    r = _even_part(q) if q.degree() > 1 else None
                    if q.degree() == 1 and q.coeffs()[0] == 0:  # s = 0: w = 0, lambda = 0
                        out.append(("lambda", isolate(flint.fmpq_poly([0, 1]), dps + _GUARD), e))
                    elif r is not None:
                        rl = flint.fmpq_poly([c * (-1) ** i for i, c in enumerate(r.coeffs())])
                        out.append(("lambda", isolate(rl, dps + _GUARD), e))
                    else:
                        out.append(("s", isolate(q, dps + _GUARD), e))
            self._cache[key] = out
        return self._cache[key]

    def _classify(self, name, kind, dps, lo, hi):
        """(real frequencies, complex frequencies w = -i s with Re w >= 0) of the roots of ``name``."""
        real, other = [], []
        label = "zero" if kind == "antiresonance" else kind
        prec = int((dps + _GUARD) * 3.33) + 64
        for how, roots, e in self._factor_roots(name, dps):
            for r in roots:
                r = replace(r, multiplicity=r.multiplicity * e)
                if how == "lambda" and _real_frequency(r):
                    if _in_range(r, lo, hi):
                        real.append(frequency(r, kind, dps))
                    continue
                if how == "lambda":  # s^2 = -lambda: both roots s, w = -i s
                    maps = [lambda e: (-e).sqrt() * flint.acb(0, -1), lambda e: -(-e).sqrt() * flint.acb(0, -1)]
                else:
                    maps = [lambda e: e * flint.acb(0, -1)]
                for w_of in maps:
                    with flint.ctx.workprec(prec):
                        wz = w_of(r.enclosure)
                    if wz.real < 0:  # Re w < 0: the mirror image -conj(w) is listed instead
                        continue
                    re = float(wz.real.mid())
                    if (lo is None or re >= float(lo)) and (hi is None or re <= float(hi)):
                        other.append(_complex_frequency(wz, r, label, dps, w_of))
        real.sort(key=lambda f: float(f.w_enclosure.mid()))
        other.sort(key=lambda f: (float(f.w_enclosure.real.mid()), float(f.w_enclosure.imag.mid())))
        return real, other

    def spectrum(self, dps=30, lo=None, hi=None):
        """As :meth:`FrequencyResponse.spectrum`; complex frequencies w = -i s with Re w >= 0."""
        lo, hi = _range(lo, hi)
        za, zo = self._classify("numerator", "antiresonance", dps, lo, hi)
        ca, co = self._classify("cancelled", "cancelled", dps, lo, hi)
        pa, po = self._classify("denominator", "pole", dps, lo, hi)
        return Spectrum(_Table(za), _Table(ca + co), _Table(pa + po), _Table(zo), lo, hi)

    def at(self, w_value):
        """x_k at the real frequency w (rational-like, exact), a QQ_I number."""
        from sympy import QQ_I

        from ..errors import ResonanceError

        q = as_rational(w_value, "frequency w")
        def val(p):
            re, im = _in_w(to_flint(p))
            return QQ_I(re.eval(q), im.eval(q))
        d = val(self.denominator)
        if d == QQ_I.zero:
            raise ResonanceError(f"w = {q} rad/s is a pole of x_{self.dof}")
        return val(self.numerator) / d


def natural_frequencies(structure, dps=30, lo=None, hi=None):
    """The natural frequencies of an undamped structure as :class:`Frequency` objects, in [lo, hi] rad/s.

    The certified roots lambda >= 0 of det(K - lambda M) from
    :func:`antires_sym.methods.appendant.natural_frequencies` (massless DOF condensed
    exactly), with w and Hz correctly rounded to ``dps`` digits; rigid-body
    modes (lambda = 0) have ``rigid`` True.

    Examples
    --------
    >>> from antires_sym.models import helicopter
    >>> [str(f) for f in natural_frequencies(helicopter(), dps=6, hi=30)]
    ['0 rad/s  0 Hz (x2)  rigid-body mode', '25.3195 rad/s  4.02973 Hz', '30.0000 rad/s  4.77465 Hz']
    """
    from .. import _args
    from ..methods.appendant import natural_frequencies as certified

    _args.structure(structure)
    dps = _args.dps(dps)
    lo, hi = _range(lo, hi)
    return _Table(frequency(nf.lam, "pole", dps) for nf in certified(structure, dps=dps + _GUARD)
                  if _in_range(nf.lam, lo, hi))


# -- structures for the checks ---------------------------------------------------------------------

def grounded(structure, dof):
    """The structure with DOF ``dof`` fixed (its row and column removed): the constrained pencil.

    By Cramer's rule the driving-point receptance R[k, k] = det(Z with row and
    column k removed) / det(Z), so the driving-point antiresonances of DOF k
    are the natural frequencies of ``grounded(structure, k)`` (up to the pairs
    that cancel).  The DOF after k move down by one; the load keeps its other
    entries and the element table is dropped.

    The labels travel with their DOF.  A label that is its own DOF's number
    (``"5"`` on DOF 5, as a model numbered by its DOF has) would read as another
    DOF's number once the numbers shift, so every such label becomes
    ``"DOF 5"``, the default label's form, naming the same DOF of the original
    structure.

    Examples
    --------
    >>> from antires_sym.models import helicopter
    >>> grounded(helicopter(), 31).N
    43
    >>> from sympy import eye
    >>> from sympy.polys.matrices import DomainMatrix
    >>> I = DomainMatrix.from_Matrix(eye(3)).convert_to(QQ)
    >>> grounded(Structure(M=I, K=I, f=I.extract([0, 1, 2], [0]), labels=("1", "2", "3")), 1).labels
    ('DOF 2', 'DOF 3')
    """
    from .. import _args

    _args.structure(structure)
    k = _args.dof(structure, dof) - 1
    keep = [i for i in range(structure.N) if i != k]

    def cut(A):
        return None if A is None else A.extract(keep, keep)

    f = structure.f.extract(keep, [0])
    labels = _carried_labels(structure.labels, keep)
    return Structure(M=cut(structure.M), K=cut(structure.K), f=f, C=cut(structure.C), labels=labels,
                     name=f"{structure.name} with DOF {dof} grounded", units=structure.units)


def _carried_labels(labels, keep):
    """The labels of the DOF ``keep`` (0-based, ascending), a label that is its own DOF number renamed ``"DOF n"``.

    A digit label equal to its DOF number is no ambiguity in the structure it names
    (:func:`antires_sym.model.check_labels`), but the DOF after a removed one move down:
    ``"5"`` on what is now DOF 4 would make ``--dof 5`` another DOF.  Renamed, it keeps
    naming the original DOF 5 (a name already taken gets a ``'`` until it is free).
    """
    from ..model import _label_number

    old = [labels[i] for i in keep]
    taken = {lab.strip() for lab in old}
    out = []
    for i, lab in zip(keep, old):
        if _label_number(lab) == i + 1:
            lab = f"DOF {i + 1}"
            while lab in taken:
                lab += "'"
            taken.add(lab)
        out.append(lab)
    return tuple(out)

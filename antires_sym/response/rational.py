"""The rational-response types: x_k(p) = g_k(p) / Delta(p), exact over QQ (paper Eqs. 17, 40).

:class:`RationalResponse` holds every DOF's numerator over one Delta, :class:`DofResponse` one DOF with its
cancelled form and classified roots, :class:`ComplexRationalResponse` the damped case over QQ(i).
"""

import html
from dataclasses import dataclass, field
from numbers import Integral

import flint
import mpmath
from sympy import QQ, Poly, Symbol, factor_list, latex

from ..display import Result, coefficients, jsonable, shown
from ..errors import InputError, ResonanceError, UnknownDOFError
from ..rational import as_rational
from ..roots import compare, from_flint, isolate, isolate_factors, to_flint
from ..roots.root import poly_key
from .classify import ClassifiedRoot, RootTable
from .latex import _factors_latex, _poly_latex
from .numerators import Numerators
from .points import _quotients, as_points


def _dof_index(dof, N):
    """0-based index of a 1-based DOF of an N-DOF response, checked."""
    if isinstance(dof, Integral) and not isinstance(dof, bool):
        dof = int(dof)  # a NumPy integer too
    if isinstance(dof, bool) or not isinstance(dof, int) or not 1 <= dof <= N:
        raise UnknownDOFError(f"DOF {dof!r} is not a DOF of this response (DOF are 1..{N})")
    return dof - 1


def horner(poly, x):
    """poly(x) in the current mpmath precision (ascending Horner, no order hazard)."""
    acc = mpmath.mpf(0)
    for c in poly.rep.to_list():  # descending domain elements
        acc = acc * x + mpmath.mpf(int(c.numerator)) / int(c.denominator)
    return acc


@dataclass(frozen=True, repr=False)
class DofResponse(Result):
    """x_k(p) for one DOF k: numerator and denominator after cancellation.

    Attributes
    ----------
    dof : int
        The paper's 1-based DOF number.
    g : Poly
        The numerator before cancellation (paper's g_k).
    numerator, denominator : Poly
        g_k / c and Delta / c with c = gcd(g_k, Delta).
    cancelled : Poly
        c, monic (1 when nothing cancels).
    Delta : Poly
        The common denominator before cancellation.
    lower : QQ
        Realizable parameters are real and > lower.
    """

    dof: int
    g: Poly
    numerator: Poly
    denominator: Poly
    cancelled: Poly
    Delta: Poly
    lower: object
    _cache: dict = field(default=None, repr=False, compare=False)

    def __post_init__(self):  # display only: the Polys show factored, 6-digit LaTeX (antires_sym.display.Poly)
        for name in ("g", "numerator", "denominator", "cancelled", "Delta"):
            object.__setattr__(self, name, shown(getattr(self, name)))

    @property
    def identically_zero(self):
        """True when x_k vanishes for every parameter value (e.g. by symmetry)."""
        return self.g.is_zero

    @property
    def param(self):
        return self.g.gen

    def roots(self, dps=30, *, cache=None):
        """Every distinct root of g_k, certified to ``dps`` digits and classified.

        The roots of the cancelled factor come first in the list order of the
        real line like all others; each has class ``"cancelled"``.

        ``cache`` (a dict) keeps the roots of each irreducible factor beyond this
        response (they depend on the factor and ``dps`` only): a search passes
        one to all its candidates, whose numerators share many factors (on the
        helicopter, 578 distinct factors among the 1907 of 111 candidates' 22 DOF),
        and the roots of each g_k / c and c met (1677 distinct numerators up to a
        constant among those 2409).  By default the roots are kept per response
        (its DOF share the cancelled factor).
        """
        if self.identically_zero:
            return RootTable((), self.param)
        # g = (g / c) c: factor the two parts (c is shared by many DOF, and its roots are cached)
        num, can = to_flint(self.numerator), to_flint(self.cancelled)
        can_key = None if self._cache is None and cache is None else poly_key(can)

        def factors():  # only when the roots are not known yet
            can_factors = None
            if self._cache is not None:  # c is shared by most DOF: factored once
                can_factors = self._cache.get(("factors", can_key))
            if can_factors is None:
                can_factors = can.factor()[1]
                if self._cache is not None:
                    self._cache[("factors", can_key)] = can_factors
            return num.factor()[1] + can_factors

        out, divides, table_key, fD = [], {}, None, []
        if cache is None:
            found = isolate_factors(factors(), dps, cache=self._cache)
        else:  # g / c and c met before (the DOF of one candidate, or of another, often share g up to a constant)
            key = ("isolated", poly_key(num / num.leading_coefficient()), can_key, dps)
            if self._cache is not None:  # this response's DOF with the same g / c and c: the same table
                table_key = ("classified",) + key[1:]
                table = self._cache.get(table_key)
                if table is not None:
                    return table
            found = cache.get(key)
            if found is None:
                found = cache[key] = isolate_factors(factors(), dps, cache=cache)
        for r in found:
            if id(r.factor) not in divides:  # the roots of one factor share it (and the answer)
                divides[id(r.factor)] = (r.factor, self._divides_Delta(fD, r.factor))
            if divides[id(r.factor)][1]:
                out.append(ClassifiedRoot(r, "cancelled", False))
            elif r.is_real and self._above_lower(r, cache):
                out.append(ClassifiedRoot(r, "antiresonance", True))
            else:
                out.append(ClassifiedRoot(r, "non-realizable", False))
        table = RootTable(out, self.param)
        if table_key is not None:
            self._cache[table_key] = table
        return table

    def _above_lower(self, r, cache):
        """The real root r > lower (exactly), kept in ``cache`` per root object: a root shared by many DOF
        and candidates is compared once."""
        if cache is None:
            return compare(r, self.lower) > 0
        key = ("above", id(r), self.lower)
        entry = cache.get(key)
        if entry is None or entry[0] is not r:  # r kept, so that its id is not reused
            entry = cache[key] = (r, compare(r, self.lower) > 0)
        return entry[1]

    def _divides_Delta(self, fD, q):
        """q | Delta, for an irreducible factor q of g_k; kept per response (its DOF share Delta and most factors).

        ``fD``: a list holding Delta as flint's polynomial once it is needed (filled here).
        """
        if not fD and self._cache is None:
            fD.append(to_flint(self.Delta))
        if self._cache is None:
            return fD[0] % q == 0
        entry = self._cache.get(("divides", id(q)))  # the roots' factors are shared objects: their id first
        if entry is not None and entry[0] is q:
            return entry[1]
        key = ("divides", poly_key(q))
        if key not in self._cache:
            if not fD:
                fD.append(to_flint(self.Delta))
            self._cache[key] = fD[0] % q == 0
        self._cache[("divides", id(q))] = (q, self._cache[key])  # q kept, so that its id is not reused
        return self._cache[key]

    def at_float(self, points, *, bound=False):
        """x_k at many parameter values in float64: numerator / denominator after cancellation.

        Parameters
        ----------
        points : array_like, shape (m,)
            Real (float64) or complex (complex128) parameter values.
        bound : bool
            Also return a bound on the relative error of each value.

        Returns
        -------
        numpy.ndarray, shape (m,)
            inf at a pole (a root of the cancelled denominator); 0 everywhere
            when x_k is identically zero.  With ``bound=True``, ``(values,
            rel)``.

        Notes
        -----
        Accuracy.  Each exact coefficient is rounded once to float64 (after an
        exact power-of-two scaling, so none overflows), then n and d are
        evaluated by Horner's rule.  For n of degree d_n, the computed value
        satisfies |n^(p) - n(p)| <= gamma_(2 d_n + 1) sum_i |n_i| |p|^i
        (Higham, *Accuracy and Stability of Numerical Algorithms*, Eq. 5.3,
        with the coefficient rounding folded in), and likewise for d, so that
        the relative error of x_k(p) is at most

            rel(p) = gamma_(2 deg + 2) (kappa_n(p) + kappa_d(p)) + u,
            kappa_q(p) = sum_i |q_i| |p|^i / |q(p)|,

        u = 2^-53, gamma_j = j u / (1 - j u), deg the larger degree; this is
        the ``rel`` returned (to first order in u).  kappa is O(1) away from
        the roots of n and d and grows like 1 / distance near them: away from
        the poles and zeros of x_k (kappa < 10^4, for the low degrees of
        Methods 1 and 3) the relative error is below 1e-10, which
        ``tests/test_at_float.py`` checks against exact rational evaluation.
        Evaluating the raw g_k / Delta instead would lose about
        log10(kappa) digits more next to a cancelled root (up to 8 on the
        paper's helicopter), which is why the cancelled form is used.

        Examples
        --------
        >>> from antires_sym.models import helicopter
        >>> from antires_sym.methods.modification import Modification
        >>> x31 = Modification((12, 19)).response(helicopter(), 60)[31]
        >>> y = x31.at_float([-0.5, 0.0, 0.5])
        >>> x0 = float(x31.g.eval(0))                 # x_31 of the unmodified structure (Delta(0) = 1)
        >>> y.shape, bool(abs(y[1] - x0) <= 1e-15 * abs(x0))
        ((3,), True)
        >>> bool(abs(x31.at_float(-0.7602525743114954)[0]) < 1e-20)      # the antiresonance
        True
        """
        import numpy as np

        x = as_points(points)
        if self.identically_zero:
            y = np.zeros(x.shape[0], dtype=x.dtype)
            return (y, np.zeros(x.shape[0])) if bound else y
        y, rel = _quotients([self.numerator], [self.denominator], x, bound)
        return (y[0], rel[0]) if bound else y[0]

    def antiresonances(self, dps=30):
        """Only the realizable antiresonances."""
        return RootTable((r for r in self.roots(dps) if r.cls == "antiresonance"), self.param)

    def factored(self):
        """(numerator factors, cancelled factors, denominator factors) as SymPy factor lists."""
        return tuple(factor_list(p.as_expr(), p.gen) if not p.is_zero else (0, [])
                     for p in (self.numerator, self.cancelled, self.denominator))

    def coeffs(self, part="numerator", order="ascending"):
        """Exact coefficients (Fractions) of ``part`` (``"g"``, ``"numerator"``, ``"denominator"``,
        ``"cancelled"``, ``"Delta"``) in ``order``: ``"ascending"`` (constant first, this package's and
        NumPy's ``polynomial`` order) or ``"descending"`` (SymPy's ``all_coeffs()``, python-control's,
        SciPy's)."""
        if part not in ("g", "numerator", "denominator", "cancelled", "Delta"):
            raise InputError(f"part {part!r}: expected g, numerator, denominator, cancelled or Delta")
        return coefficients(getattr(self, part), order)

    def _summary(self):
        a = self.param
        return (f"x_{self.dof}({a}): numerator degree {self.numerator.degree()}, denominator degree "
                f"{self.denominator.degree()}, {max(self.cancelled.degree(), 0)} cancelled")

    def _repr_html_(self):
        return f"<p>{self._repr_latex_()}</p>"

    def _row(self):
        return {"dof": self.dof, "g degree": self.g.degree(), "numerator degree": self.numerator.degree(),
                "denominator degree": self.denominator.degree(), "cancelled degree": self.cancelled.degree(),
                "lower": self.lower}

    def to_dict(self):
        """JSON-ready: exact ascending coefficients of g_k, the numerator, denominator and cancelled factor."""
        return {"dof": self.dof, "param": str(self.param), "order": "ascending", "lower": jsonable(self.lower),
                **{part: jsonable(self.coeffs(part)) for part in ("g", "numerator", "denominator", "cancelled")}}

    def _repr_latex_(self):
        """x_k = g_k / Delta, both factored; the common factor that cancels in grey.

        Coefficients are shown to 6 digits (the factorization itself is exact).
        """
        a = self.param
        if self.identically_zero:
            return f"$x_{{{self.dof}}}({latex(a)}) = 0$"
        grey = ""
        if self.cancelled.degree() > 0:
            grey = "\\,\\color{gray}{" + "\\,".join(_factors_latex(self.cancelled, a)[1]) + "}"
        num = _poly_latex(self.numerator, a, extra=grey)
        den = _poly_latex(self.denominator, a, extra=grey)
        return (f"$x_{{{self.dof}}}({latex(a)}) = \\frac{{g_{{{self.dof}}}}}{{\\Delta}} "
                f"\\approx \\frac{{{num}}}{{{den}}}$")


@dataclass(frozen=True, repr=False)
class RationalResponse(Result):
    """x(p) = g(p) / Delta(p) for every DOF of a structure (paper Eq. 17 / 40).

    Attributes
    ----------
    param : sympy.Symbol
        ``alpha`` or ``beta``.
    Delta : Poly
        det(I + p G): the common denominator; its roots are the poles.
    g : tuple of Poly
        g[k - 1] is the numerator of DOF k (before cancellation).
    lower : QQ
        Realizable parameters are real and > lower (-1 for alpha, 0 for beta).
    rank : int
        rank of the modification (the degree bound of Delta and g).
    formal_degree : int
        The paper's degree: the size of G (the number of DOF touched).
    labels : tuple of str
        DOF labels, for reports.
    description : str
    engine : str
        The exact engine that computed it: ``"dense"`` or ``"banded"`` (the
        receptance solve of :class:`~antires_sym.impedance.Receptance`) or
        ``"multimodular"`` (:mod:`~antires_sym.engines.multimodular`); ``""`` for a
        host that is not solved here (measured receptances).  Not compared by
        ``==`` (every engine gives the same response).
    """

    param: Symbol
    Delta: Poly
    g: tuple
    lower: object
    rank: int
    formal_degree: int
    labels: tuple = ()
    description: str = ""
    engine: str = field(default="", compare=False)
    _dof_cache: dict = field(default_factory=dict, init=False, repr=False, compare=False)
    _root_cache: dict = field(default_factory=dict, init=False, repr=False, compare=False)
    """Roots per (irreducible factor, dps), and (Delta / c, c) per common factor c."""

    def __post_init__(self):  # display only: Delta and g show factored, 6-digit LaTeX (antires_sym.display.Poly)
        object.__setattr__(self, "Delta", shown(self.Delta))
        g = self.g  # Numerators stay lazy: a large model's N numerators are built only when asked for
        object.__setattr__(self, "g", g.mapped(shown) if isinstance(g, Numerators) else tuple(shown(p) for p in g))

    @property
    def N(self):
        return len(self.g)

    @property
    def degree(self):
        """The actual degree of Delta (<= rank <= formal_degree)."""
        return self.Delta.degree()

    def _index(self, dof):
        return _dof_index(dof, self.N)

    def __getitem__(self, dof):
        """The :class:`DofResponse` of DOF ``dof`` (1-based), cancelled exactly."""
        k = self._index(dof)
        if dof not in self._dof_cache:
            g = self.g[k]
            if g.is_zero:
                one = Poly(1, self.param, domain=QQ)
                dr = DofResponse(dof, g, g, one, one, self.Delta, self.lower, self._root_cache)
            else:
                fg, fD = to_flint(g), to_flint(self.Delta)
                c = fg.gcd(fD)
                c = c / c.leading_coefficient()
                key = ("gcd", poly_key(c))  # most DOF share one c (the factor the load does not excite)
                if key not in self._root_cache:
                    self._root_cache[key] = (from_flint(fD / c, self.param), from_flint(c, self.param))
                den, can = self._root_cache[key]
                dr = DofResponse(dof, g, from_flint(fg / c, self.param), den, can,
                                 self.Delta, self.lower, self._root_cache)
            self._dof_cache[dof] = dr
        return self._dof_cache[dof]

    def roots(self, dof, dps=30):
        """Every classified root of g_dof; see :meth:`DofResponse.roots`."""
        return self[dof].roots(dps)

    def antiresonances(self, dof, dps=30):
        """Only the realizable antiresonances of DOF ``dof``."""
        return self[dof].antiresonances(dps)

    def poles(self, dps=30):
        """Roots of Delta: the parameters at which the modified structure resonates."""
        out = []
        for r in isolate(self.Delta, dps, cache=self._root_cache):
            ok = r.is_real and compare(r, self.lower) > 0
            out.append(ClassifiedRoot(r, "pole", ok))
        return RootTable(out, self.param)

    def at(self, p):
        """The exact response vector (list of QQ, DOF order) at a rational p.

        Raises :class:`ResonanceError` when Delta(p) = 0.
        """
        p = as_rational(p, str(self.param))
        fD = to_flint(self.Delta)
        fp = flint.fmpq(int(p.numerator), int(p.denominator))
        d = fD(fp)
        if d == 0:
            raise ResonanceError(f"{self.param} = {p} is a pole: Delta({p}) = 0, the modified structure resonates")
        return [QQ(int(v.p), int(v.q)) for v in (to_flint(gk)(fp) / d for gk in self.g)]

    def evaluate(self, p, dps=30):
        """The response vector as mpmath numbers at any (real or complex) p.

        For a root from :meth:`antiresonances` this is how "x_k is zero to the
        working precision" is checked; Horner's rule on ascending coefficients.
        """
        with mpmath.workdps(dps):
            d = horner(self.Delta, p)
            return [horner(gk, p) / d for gk in self.g]

    def at_float(self, points, dofs=None, *, bound=False):
        """x_k(p) for the DOF ``dofs`` at many parameter values p, in float64.

        Parameters
        ----------
        points : array_like, shape (m,)
            Real or complex parameter values.
        dofs : sequence of int, optional
            1-based DOF; default every DOF (1..N).
        bound : bool
            Also return the relative error bound of each value.

        Returns
        -------
        numpy.ndarray, shape (len(dofs), m)
            Row i is DOF ``dofs[i]``, evaluated from its cancelled form n_k / d_k
            (see :meth:`DofResponse.at_float` for the accuracy: within 1e-10
            relative away from poles and zeros).  With ``bound=True``,
            ``(values, rel)`` of the same shape.

        Each DOF is cancelled once (``self[k]``, cached); numerators are
        evaluated as one matrix and each distinct denominator once (most DOF
        share one), so all 44 DOF of the helicopter at 10^5 points take a few
        tens of milliseconds.

        Examples
        --------
        >>> from antires_sym.models import helicopter
        >>> from antires_sym.methods.modification import Modification
        >>> x = Modification((12, 19)).response(helicopter(), 60)
        >>> x.at_float([-0.5, 0.5]).shape, x.at_float([-0.5, 0.5], dofs=[31, 35]).shape
        ((44, 2), (2, 2))
        """
        import numpy as np

        x = as_points(points)
        dofs = list(range(1, self.N + 1)) if dofs is None else list(dofs)
        rs = [self[d] for d in dofs]
        live = [i for i, r in enumerate(rs) if not r.identically_zero]
        y = np.zeros((len(dofs), x.shape[0]), dtype=x.dtype)
        rel = np.zeros((len(dofs), x.shape[0])) if bound else None
        if live:
            v, b = _quotients([rs[i].numerator for i in live], [rs[i].denominator for i in live], x, bound)
            y[live] = v
            if bound:
                rel[live] = b
        return (y, rel) if bound else y

    def to_numpy(self):
        """Float coefficients: (Delta, g) with g an N x (deg + 1) array, ascending."""
        import numpy as np

        deg = max([self.Delta.degree()] + [gk.degree() for gk in self.g if not gk.is_zero])
        def row(p):
            c = [float(x) for x in reversed(p.rep.to_list())] if not p.is_zero else []
            return c + [0.0] * (deg + 1 - len(c))
        return np.array(row(self.Delta)), np.array([row(gk) for gk in self.g])

    def _summary(self):
        return (f"{self.description or 'response'}: {self.N} DOF, x({self.param}) of degree {self.degree} "
                f"(rank {self.rank}, formal degree {self.formal_degree})")

    def _repr_html_(self):
        return f"<p>{html.escape(self._summary())}</p><p>{self._repr_latex_()}</p>"

    def _rows(self):
        return [self[k]._row() for k in range(1, self.N + 1)]

    def to_dict(self):
        """JSON-ready: param, bound, rank, degrees, Delta and every g_k (exact ascending coefficients)."""
        return {"param": str(self.param), "description": self.description, "lower": jsonable(self.lower),
                "rank": self.rank, "formal_degree": self.formal_degree, "degree": self.degree, "order": "ascending",
                "Delta": jsonable(coefficients(self.Delta)),
                "g": [jsonable(coefficients(g)) for g in self.g], "labels": list(self.labels)}

    def plot(self, dof, ax=None, **kwargs):
        """|x_dof| against the parameter (:func:`antires_sym.plots.parameter_response`)."""
        from ..plots import parameter_response

        return parameter_response(self, dof, ax=ax, **kwargs)

    def _repr_latex_(self):
        """Delta factored (coefficients to 6 digits), with degree, rank and formal degree."""
        a = latex(self.param)
        return (f"$\\Delta({a}) \\approx {_poly_latex(self.Delta, self.param)}$ "
                f"(degree {self.degree}, rank {self.rank}, formal degree {self.formal_degree})")


@dataclass(frozen=True, repr=False)
class ComplexRationalResponse(Result):
    """x(p) = g(p) / Delta(p) with Gaussian-rational coefficients (a damped structure).

    Each polynomial is a pair ``(re, im)`` of QQ polynomials, g = re + i im, so
    that for a real parameter p, abs(x_k(p))^2 = (re^2 + im^2)(p) / |Delta|^2(p)
    is a real rational function with exact QQ coefficients.

    Attributes are those of :class:`RationalResponse`, with ``Delta`` a pair and
    ``g`` a tuple of pairs.
    """

    param: Symbol
    Delta: tuple
    g: tuple
    lower: object
    rank: int
    formal_degree: int
    labels: tuple = ()
    description: str = ""

    @property
    def N(self):
        return len(self.g)

    def _index(self, dof):
        return _dof_index(dof, self.N)

    def amplitude_squared(self, dof):
        """(P, Q): abs(x_dof(p))^2 = P(p) / Q(p) for real p, exact QQ polynomials."""
        re, im = self.g[self._index(dof)]
        dre, dim = self.Delta
        return re**2 + im**2, dre**2 + dim**2

    def evaluate(self, p, dps=30):
        """The complex response vector as mpmath numbers at a (real or complex) p."""
        with mpmath.workdps(dps):
            d = horner(self.Delta[0], p) + 1j * horner(self.Delta[1], p)
            return [(horner(re, p) + 1j * horner(im, p)) / d for re, im in self.g]

    def at_float(self, points, dofs=None, *, bound=False):
        """x_k(p) for the DOF ``dofs`` at many parameter values, complex128, shape (len(dofs), m).

        g_k / Delta as they are (a damped response is not cancelled); the
        accuracy is that of :meth:`DofResponse.at_float` with 4u for u
        (complex arithmetic).  ``bound=True`` also returns the relative error
        bounds.
        """
        import numpy as np

        x = as_points(points)
        dofs = list(range(1, self.N + 1)) if dofs is None else list(dofs)
        gs = [self.g[self._index(d)] for d in dofs]
        live = [i for i, g in enumerate(gs) if not (g[0].is_zero and g[1].is_zero)]
        y = np.zeros((len(dofs), x.shape[0]), dtype=complex)
        rel = np.zeros((len(dofs), x.shape[0])) if bound else None
        if live:
            v, b = _quotients([gs[i] for i in live], [self.Delta] * len(live), x, bound)
            y[live] = v
            if bound:
                rel[live] = b
        return (y, rel) if bound else y

    def at(self, p):
        """The exact response (list of QQ_I) at a rational p; ResonanceError at a pole."""
        from sympy import QQ_I

        p = as_rational(p, str(self.param))
        def val(pair):
            return QQ_I(pair[0].eval(p), pair[1].eval(p))
        d = val(self.Delta)
        if d == QQ_I.zero:
            raise ResonanceError(f"{self.param} = {p} is a pole: Delta({p}) = 0")
        return [val(pair) / d for pair in self.g]

    def _summary(self):
        return (f"{self.description or 'damped response'}: {self.N} DOF, x({self.param}) over QQ_I "
                f"(rank {self.rank}, formal degree {self.formal_degree})")

    def _row(self):
        return {"param": str(self.param), "N": self.N, "rank": self.rank, "formal degree": self.formal_degree,
                "Delta degree": max(self.Delta[0].degree(), self.Delta[1].degree()), "lower": self.lower}

    def to_dict(self):
        """JSON-ready: Delta and each g_k as (re, im) exact ascending coefficients."""
        def pair(p):
            return {"re": jsonable(coefficients(p[0])), "im": jsonable(coefficients(p[1]))}

        return {"param": str(self.param), "description": self.description, "lower": jsonable(self.lower),
                "rank": self.rank, "formal_degree": self.formal_degree, "order": "ascending",
                "Delta": pair(self.Delta), "g": [pair(g) for g in self.g]}

    def plot(self, dof, ax=None, **kwargs):
        """|x_dof| against the parameter (:func:`antires_sym.plots.parameter_response`)."""
        from ..plots import parameter_response

        return parameter_response(self, dof, ax=ax, **kwargs)

"""The pole-zero map of a one-parameter design, and the parameter intervals that keep a band free, exact.

For one parameter group p (alpha: Method 1, beta: Method 3) the modified
structure is the pencil K(p) - lambda M(p) (:class:`~antires_sym.spillover.Pencil`,
the appendant's interior DOF included), and, as in :mod:`.locus`,

    D(p, lambda) = det(K(p) - lambda M(p)),   N_k(p, lambda) = [adj(K(p) - lambda M(p)) f]_k,

exact polynomials over QQ.  Against p:

- the *poles* (natural frequencies) w_n(p) are the curve D = 0 in the
  (p, w = sqrt(lambda)) plane;
- the *zeros* (antiresonances of DOF k) are the curve N_k / gcd(N_k, D) = 0;
- where they cross, x_k has a pole-zero cancellation: the common points of
  N_k and D, whose frequencies are the real roots lambda* of the resultant
  Res_p(N_k, D)(lambda), certified; the parameter p* there is a common root of
  N_k(p, lambda*) and D(p, lambda*), found at 60 digits on those two
  polynomials (a marker for the picture; lambda* is exact).

The curves are sampled at rational p (every pole and zero at that p a
certified root of an exact polynomial in lambda).

Band-free intervals.  A band [LO, HI] (rad/s) stays free of natural
frequencies over the parameter intervals between the real roots of
D(p, LO^2) D(p, HI^2) (the resultants of D with the lambda-boundary
polynomials lambda - LO^2, lambda - HI^2) where the count of natural
frequencies in the band (:func:`antires_sym.sturm.count_in`, exact, at a
rational point) is 0.  That count is constant between those roots: the
eigenvalues of the symmetric definite pencil are real and continuous in p,
so one can only enter or leave [LO^2, HI^2] through an edge.  The
discriminant of D in lambda, where two natural frequencies meet, changes no
count (two real roots meet and stay real: they cross, or touch and part,
the pencil being symmetric), so it is not a critical value here; the
leading coefficient of D in lambda (det M(p) = 0, a natural frequency at
infinity) is nonzero over the realizable range (p > -1 for mass, beta > 0).
"""

from dataclasses import dataclass

import flint
import mpmath

from ..errors import InputError
from ..rational import as_rational
from ..roots import compare, isolate, refine
from .groups import as_groups
from .locus import _bivariate, _rational_between
from .resonance import band_count_exact
from .response import to_fmpq
from .targets import as_bands

__all__ = ["PoleZeroMap", "Crossing", "FreeInterval", "pole_zero_map", "band_free_intervals"]


@dataclass(frozen=True)
class Crossing:
    """A pole-zero cancellation: an antiresonance of the DOF meets a natural frequency at (p, w)."""

    p: object
    w: object
    lam: object
    """The certified root lambda* = w^2 of Res_p(N_k, D)."""


@dataclass(frozen=True)
class FreeInterval:
    """Parameter values lo < p < hi for which the band has no natural frequency (ends: Roots or rationals)."""

    lo: object
    hi: object

    @staticmethod
    def _v(x):
        if x is None:
            return None
        if hasattr(x, "value"):
            return x.value
        return mpmath.mpf(int(x.numerator)) / int(x.denominator)

    @property
    def bounds(self):
        """(lo, hi) as mpmath numbers (None: unbounded on that side)."""
        return self._v(self.lo), self._v(self.hi)

    def to_dict(self):
        lo, hi = self.bounds
        return {"from": None if lo is None else mpmath.nstr(lo, 12), "to": None if hi is None else mpmath.nstr(hi, 12)}


@dataclass(frozen=True)
class PoleZeroMap:
    """Natural frequencies and antiresonances of DOF ``dof`` against one parameter (:func:`pole_zero_map`).

    Attributes
    ----------
    group : Group
    dof : int
    N, D : fmpq_mpoly
        N_k / gcd(N_k, D) and D, in (p, lambda).
    p_range : tuple
        (lo, hi), exact.
    w_max : QQ
    samples : tuple
        (p, poles, zeros) per sampled p: floats, w in rad/s, each a certified root rounded.
    crossings : tuple of Crossing
    bands : tuple of (LO, HI)
    free : tuple of tuple of FreeInterval
        Per band, the parameter intervals (inside ``p_range``) that keep it free.
    """

    group: object
    dof: int
    N: object
    D: object
    p_range: tuple
    w_max: object
    samples: tuple
    crossings: tuple
    bands: tuple = ()
    free: tuple = ()

    def plot(self, ax=None, **kw):
        """:func:`antires_sym.plots.poles.root_locus` of this map."""
        from ..plots.poles import root_locus

        return root_locus(self, ax=ax, **kw)

    def to_dict(self):
        """JSON-ready: the crossings and the free intervals (the sampled curves are for plots)."""
        return {"parameter": self.group.name, "scales": self.group.describe(), "dof": self.dof,
                "p_range": [str(v) for v in self.p_range], "w_max": str(self.w_max),
                "crossings": [{"p": mpmath.nstr(c.p, 12), "w": mpmath.nstr(c.w, 12)} for c in self.crossings],
                "bands": [{"band": [str(lo), str(hi)], "free": [f.to_dict() for f in fr]}
                          for (lo, hi), fr in zip(self.bands, self.free)]}


def pole_zero_map(structure, group, dof, p_range, *, w_max, points=61, avoid=(), dps=15):
    """The pole-zero map of DOF ``dof`` under one parameter group, p in ``p_range``, w up to ``w_max``.

    Parameters
    ----------
    structure : Structure
    group : Modification, Appendant or Design
    dof : int
        1-based.
    p_range : (lo, hi)
        Rational-like, lo < hi; clipped to the realizable range (p > -1 or > 0).
    w_max : rational-like
        Highest frequency shown, rad/s.
    points : int
        Sampled parameter values.
    avoid : sequence of (LO, HI) or "LO:HI"
        Bands (rad/s) whose free parameter intervals are computed (:func:`band_free_intervals`).

    Examples
    --------
    >>> from antires_sym.models.chain import beam_chain
    >>> from antires_sym.methods.modification import Modification
    >>> m = pole_zero_map(beam_chain(3), Modification((2,)), 5, (-0.5, 2), w_max=400, points=5, avoid=["100:150"])
    >>> len(m.samples), all(len(poles) >= 1 for _, poles, _ in m.samples)
    (5, True)
    """
    from ..spillover import Guard

    (g,) = as_groups([group])
    lo, hi = (as_rational(v, f"parameter range end {v!r}") for v in p_range)
    if not lo < hi:
        raise InputError(f"the parameter range must have lo < hi, got {lo}, {hi}")
    if hi <= g.lower:
        raise InputError(f"the parameter range {lo}..{hi} lies below the realizable bound {g.name} > {g.lower}")
    w_max = as_rational(w_max, "w_max", positive=True)
    if isinstance(points, bool) or not isinstance(points, int) or points < 2:
        raise InputError(f"points must be an integer >= 2, got {points!r}")
    structure.dof_index(dof)
    bands = as_bands(avoid)
    pencil = Guard(structure).pencil([g.change])
    N, D = _bivariate(structure, pencil, dof)
    c = N.gcd(D)
    N = N / (c / c.leading_coefficient())
    lo = max(lo, g.lower)
    lam_max = to_fmpq(w_max) ** 2
    samples = []
    for i in range(points):
        p = lo + (hi - lo) * i / (points - 1)
        if p <= g.lower:  # the bound itself is no structure: step inside
            p = g.lower + (hi - lo) / (4 * (points - 1))
        samples.append((float(p), _omegas(D, to_fmpq(p), lam_max), _omegas(N, to_fmpq(p), lam_max)))
    crossings = _crossings(N, D, lo, hi, lam_max, dps)
    free = tuple(band_free_intervals(structure, g.change, b, (lo, hi), _D=D, _pencil=pencil, dps=dps) for b in bands)
    return PoleZeroMap(g, dof, N, D, (lo, hi), w_max, tuple(samples), crossings, bands, free)


def band_free_intervals(structure, group, band, p_range, *, dps=15, _D=None, _pencil=None):
    """The parameter intervals inside ``p_range`` over which ``band`` (LO, HI) has no natural frequency, exact.

    The ends are the real roots of D(p, LO^2) and D(p, HI^2) (certified
    :class:`~antires_sym.roots.Root` objects) or the ends of ``p_range``; see
    the module docstring for why the count is constant between them.

    Examples
    --------
    >>> from antires_sym.models import helicopter
    >>> from antires_sym.methods.modification import Modification
    >>> (f,) = band_free_intervals(helicopter(), Modification((12, 19)), (54, 66), (-0.9, 0))
    >>> [mpmath.nstr(v, 6) for v in f.bounds]
    ['-0.740418', '0.0']
    """
    from ..spillover import Guard

    (g,) = as_groups([group])
    ((blo, bhi),) = as_bands([band])
    lo, hi = (as_rational(v, "parameter range end") for v in p_range)
    lo = max(lo, g.lower)
    pencil = _pencil or Guard(structure).pencil([g.change])
    D = _D if _D is not None else _bivariate(structure, pencil, 1)[1]
    names = D.context().names()
    cuts = []
    for E in sorted({blo, bhi}):
        P = _uni_p(D.subs({names[1]: to_fmpq(E) ** 2}))
        if P.degree() < 1:
            continue
        for r in isolate(P, dps):
            if r.is_real and compare(r, lo) > 0 and compare(r, hi) < 0 and not any(_same_root(r, c) for c in cuts):
                cuts.append(r)
    cuts.sort(key=lambda r: float(r.value))
    ends = [lo] + cuts + [hi]
    out, start = [], None
    for a, b in zip(ends, ends[1:]):
        t = _between(a, b)
        free = band_count_exact(pencil, [t], blo, bhi) == 0
        if free and start is None:
            start = a
        if not free and start is not None:
            out.append(FreeInterval(start, a))
            start = None
    if start is not None:
        out.append(FreeInterval(start, hi))
    return tuple(out)


def _between(a, b):
    """A rational strictly between two ends (rationals or Roots)."""
    def q(x):
        return x if not hasattr(x, "value") else None
    qa, qb = q(a), q(b)
    if qa is not None and qb is not None:
        return to_fmpq((qa + qb) / 2)
    la = to_fmpq(qa) if qa is not None else a
    lb = to_fmpq(qb) if qb is not None else b
    return _rational_between(la, lb)


def _same_root(a, b):
    return a.text == b.text and a.factor == b.factor


def _uni_p(f):
    """A polynomial in (p, lambda) with lambda substituted: as fmpq_poly in p."""
    terms = {}
    for e, c in zip(f.monoms(), f.coeffs()):
        terms[int(e[0])] = terms.get(int(e[0]), 0) + c
    if not terms:
        return flint.fmpq_poly([])
    return flint.fmpq_poly([terms.get(i, 0) for i in range(max(terms) + 1)])


def _uni_lam(f, p):
    """f(p, lambda) at a rational p, as fmpq_poly in lambda."""
    terms = {}
    for (i, j), c in zip(f.monoms(), f.coeffs()):
        i, j = int(i), int(j)
        terms[j] = terms.get(j, 0) + c * p ** i
    if not terms:
        return flint.fmpq_poly([])
    return flint.fmpq_poly([terms.get(j, 0) for j in range(max(terms) + 1)])


def _omegas(f, p, lam_max):
    """The real roots 0 <= lambda <= lam_max of f(p, lambda), as w = sqrt(lambda) floats, certified then rounded."""
    P = _uni_lam(f, p)
    if P.degree() < 1:
        return ()
    out = []
    for r in isolate(P, 10):
        if r.is_real and compare(r, 0) >= 0 and compare(r, lam_max) <= 0:
            out.append(float(mpmath.sqrt(mpmath.re(r.value))))
    return tuple(sorted(out))


def _crossings(N, D, lo, hi, lam_max, dps):
    """Common points of N = 0 and D = 0 with lo < p < hi and 0 < lambda <= lam_max."""
    names = N.context().names()
    R = N.resultant(D, names[0])  # Res_p: a polynomial in lambda (fast: low degree in p)
    uni = flint.fmpq_poly([0])
    terms = {int(e[1]): c for e, c in zip(R.monoms(), R.coeffs())}
    if not terms:
        return ()
    uni = flint.fmpq_poly([terms.get(j, 0) for j in range(max(terms) + 1)])
    if uni.degree() < 1:
        return ()
    out = []
    for r in isolate(uni, dps):
        if not r.is_real or compare(r, 0) <= 0 or compare(r, lam_max) > 0:
            continue
        with mpmath.workdps(60):
            lam = mpmath.re(refine(r, 70).value)  # lambda* to 70 digits: N and D at it then vanish to ~60
            n_c = _p_coeffs(N, lam)
            d_c = _p_coeffs(D, lam)
            if len(d_c) < 2:
                continue
            for z in mpmath.polyroots(d_c[::-1], maxsteps=200, extraprec=200):
                if abs(mpmath.im(z)) > mpmath.mpf(10) ** -20 * max(1, abs(z)):
                    continue
                pz = mpmath.re(z)
                if not (mpmath.mpf(int(lo.numerator)) / int(lo.denominator) < pz
                        < mpmath.mpf(int(hi.numerator)) / int(hi.denominator)):
                    continue
                scale = sum(abs(c) * abs(pz) ** i for i, c in enumerate(n_c)) or 1
                if abs(mpmath.polyval(n_c[::-1], pz)) <= mpmath.mpf(10) ** -30 * scale:
                    out.append(Crossing(pz, mpmath.sqrt(lam), r))
    return tuple(sorted(out, key=lambda c: float(c.p)))


def _p_coeffs(f, lam):
    """Ascending coefficients in p of f(p, lambda) at an mpmath lambda."""
    terms = {}
    for (i, j), c in zip(f.monoms(), f.coeffs()):
        i, j = int(i), int(j)
        terms[i] = terms.get(i, 0) + mpmath.mpf(int(c.p)) / int(c.q) * lam ** j
    return [terms.get(i, mpmath.mpf(0)) for i in range(max(terms) + 1)] if terms else []

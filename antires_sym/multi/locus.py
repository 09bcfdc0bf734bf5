"""Frequency as a parameter: the antiresonance locus p*(w) of one group as an exact plane curve.

For one parameter group (alpha: Method 1, beta: Method 3) the modified
structure is the pencil K(p) - lambda M(p) (K(p) = K0 + p dK, M(p) = M0 + p dM,
assembled with the appendant's interior DOF for Method 3, as
:class:`~antires_sym.spillover.Pencil` does), and by Cramer's rule

    x_k(p, lambda) = N_k(p, lambda) / D(p, lambda),
    N_k = [adj(K(p) - lambda M(p)) f]_k,   D = det(K(p) - lambda M(p)),

both exact polynomials over QQ.  The antiresonant designs at w are the roots
p of N_k(p, lambda = w^2) (after cancelling gcd(N_k, D): where both vanish
the structure resonates): the locus is the plane curve N_k = 0.  N_k and D
are built by exact evaluation on a grid of (p, lambda) (one exact N x N solve
and determinant per point) and interpolation, with the degree bounds
deg_p <= rank of the change (N_total for the appendant's mass and stiffness
together) and deg_lambda <= N_total.

Turning points -- where two branches of antiresonances meet and vanish --
are the points of the curve with dN/dp = 0: the real positive roots of the
discriminant Res_p(N, dN/dp)(lambda), certified.  Between the critical
frequencies (turning points, branches escaping to infinity: lc_p N = 0,
branches crossing the realizability bound: N(lower, lambda) = 0, branches
meeting a resonance: Res_p(N, D) = 0) the number of realizable antiresonances
is constant; it is counted exactly at a rational frequency inside each
interval, which gives the frequency bands where a realizable antiresonance
exists.

What it needs: the model (M, K; the element table for a Method 1 group).
"""

from dataclasses import dataclass

import flint
import mpmath

from ..display import Result
from ..errors import InputError, ResonanceError
from ..rational import as_rational
from ..roots import compare, isolate
from .elimination import _uni_in
from .groups import as_groups
from .response import _interpolate, context, grid_nodes, to_fmpq

__all__ = ["Locus", "TurningPoint", "Band", "locus"]


@dataclass(frozen=True)
class TurningPoint:
    """Two antiresonance branches meet (and vanish) at w, with parameter value p."""

    w: object          # Root of the discriminant in lambda, as w = sqrt(lambda): mpmath number
    lam: object        # the certified Root of lambda
    p: object          # mpmath number: the double root of N(., lambda*)
    realizable: bool   # p above the bound

    @property
    def text(self):
        return mpmath.nstr(self.w, 10)


@dataclass(frozen=True)
class Band:
    """A frequency interval (rad/s) in which ``count`` realizable antiresonances exist."""

    lo: object
    hi: object
    count: int


@dataclass(frozen=True, repr=False)
class Locus(Result):
    """The curve N_k(p, lambda) = 0 of one group and DOF k, its turning points and bands.

    Attributes
    ----------
    group : Group
    dof : int
    curve : fmpq_mpoly
        N_k / gcd(N_k, D) in (p, lambda).
    denominator : fmpq_mpoly
        D / gcd: the resonances of the modified structure.
    turning : tuple of TurningPoint
        In [w_lo, w_hi], ascending: the folds (the number of real antiresonances
        changes by two across them); roots of the discriminant where two
        branches only cross are among ``critical``.
    bands : tuple of Band
        Maximal intervals of [w_lo, w_hi] with at least one realizable antiresonance.
    critical : tuple of mpmath numbers
        Every critical frequency in [w_lo, w_hi] (rad/s).
    w_range : (QQ, QQ)
    """

    group: object
    dof: int
    curve: object
    denominator: object
    turning: tuple
    bands: tuple
    critical: tuple
    w_range: tuple

    def _summary(self):
        return (f"{self.group.name}*(w) of DOF {self.dof} on [{self.w_range[0]}, {self.w_range[1]}] rad/s: "
                f"{len(self.turning)} turning points, {len(self.bands)} realizable bands")

    def _rows(self):
        return [{"what": "turning point", "w (rad/s)": t.w, "value": t.p if not isinstance(t.p, mpmath.mpc) else
                 complex(t.p), "realizable": t.realizable} for t in self.turning] + \
               [{"what": "band", "w (rad/s)": f"{mpmath.nstr(b.lo, 6)} .. {mpmath.nstr(b.hi, 6)}", "count": b.count}
                for b in self.bands]

    def plot(self, ax=None, **kwargs):
        """:func:`antires_sym.plots.locus` of this locus."""
        from ..plots import locus

        return locus(self, ax=ax, **kwargs)

    def roots_at(self, w, dps=15):
        """The certified real roots p of the curve at frequency w, with their realizability."""
        lam = as_rational(w, "w", positive=True) ** 2
        return _realizable_roots(self.curve, self.denominator, to_fmpq(lam), self.group.lower, dps)

    def to_dict(self):
        """JSON-ready, every number a JSON number with its text (:func:`~antires_sym._numbers.numbers_in`)."""
        from .._numbers import numbers_in

        return numbers_in({"parameter": self.group.name, "dof": self.dof,
                "w_range": [str(self.w_range[0]), str(self.w_range[1])],
                "turning_points": [{"w": mpmath.nstr(t.w, 12), "value": mpmath.nstr(t.p, 12),
                                    "realizable": t.realizable} for t in self.turning],
                "bands": [{"from": mpmath.nstr(b.lo, 12), "to": mpmath.nstr(b.hi, 12), "count": b.count}
                          for b in self.bands]})


def locus(structure, group, dof, w_lo, w_hi, *, dps=15):
    """The antiresonance locus of DOF ``dof`` under one parameter group, for w in [w_lo, w_hi].

    Examples
    --------
    >>> from antires_sym.models.chain import beam_chain
    >>> from antires_sym.methods.modification import Modification
    >>> s = beam_chain(3)
    >>> L = locus(s, Modification((2,)), 5, 10, 400)
    >>> len(L.bands) >= 1, all(b.count >= 1 for b in L.bands)
    (True, True)
    """
    from ..spillover import Guard

    (g,) = as_groups([group])
    w_lo = as_rational(w_lo, "w_lo", positive=True)
    w_hi = as_rational(w_hi, "w_hi", positive=True)
    if not w_lo < w_hi:
        raise InputError(f"the frequency range must have w_lo < w_hi, got {w_lo}, {w_hi}")
    structure.dof_index(dof)
    pencil = Guard(structure).pencil([g.change])
    N, D = _bivariate(structure, pencil, dof)
    c = N.gcd(D)
    c = c / c.leading_coefficient()
    N, D = N / c, D / c
    if N.is_zero() or N.degrees()[0] == 0:
        raise InputError(f"x_{dof} does not depend on {g.name}: no locus")
    dN = N.derivative(0)
    names = N.context().names()
    disc = _uni(N.resultant(dN, names[0]))
    lc = _uni(_leading(N))
    low = to_fmpq(g.lower)
    at_bound = _uni(N.subs({names[0]: low}))
    meet = _uni(N.resultant(D, names[0]))
    lam_lo, lam_hi = to_fmpq(w_lo) ** 2, to_fmpq(w_hi) ** 2
    crit, kinds = [], []
    for poly, kind in ((disc, "turn"), (lc, "infinity"), (at_bound, "bound"), (meet, "resonance")):
        if poly.is_zero() or poly.degree() < 1:
            continue
        for r in isolate(poly, dps):
            if not r.is_real or compare(r, lam_lo) < 0 or compare(r, lam_hi) > 0:
                continue
            same = [i for i, c in enumerate(crit) if _same(r, c)]
            if same:
                kinds[same[0]].add(kind)
            else:
                crit.append(r)
                kinds.append({kind})
    order = sorted(range(len(crit)), key=lambda i: float(crit[i].value))
    crit, kinds = [crit[i] for i in order], [kinds[i] for i in order]
    cuts = [lam_lo] + crit + [lam_hi]  # sample strictly between consecutive critical values
    counts = []  # (real roots, realizable roots) per interval
    for a, b in zip(cuts, cuts[1:]):
        roots = _realizable_roots(N, D, _rational_between(a, b), g.lower, dps)
        counts.append((sum(1 for r, _ in roots if r.is_real), sum(1 for _, ok in roots if ok)))
    turning = [_turning(N, dN, r, g, dps) for i, (r, k) in enumerate(zip(crit, kinds))
               if "turn" in k and counts[i][0] != counts[i + 1][0]]  # a fold: real roots appear or vanish
    bands, current = [], None
    for (a, b), (_, count) in zip(zip(cuts, cuts[1:]), counts):
        lo, hi = _w(a), _w(b)
        if count > 0 and current is not None and current[2] == count:
            current = (current[0], hi, count)
            continue
        if current is not None:
            bands.append(Band(*current))
        current = (lo, hi, count) if count > 0 else None
    if current is not None:
        bands.append(Band(*current))
    return Locus(g, dof, N, D, tuple(sorted(turning, key=lambda t: float(t.w))), tuple(bands),
                 tuple(_w(r) for r in crit), (w_lo, w_hi))


def _same(a, b):
    """The same real algebraic number: equal minimal polynomials and overlapping isolating intervals."""
    if a.exact is not None or b.exact is not None:
        return a.exact == b.exact
    fa, fb = a.factor / a.factor.leading_coefficient(), b.factor / b.factor.leading_coefficient()
    return fa == fb and not (a.interval[1] < b.interval[0] or b.interval[1] < a.interval[0])


def _w(x):
    """sqrt(lambda) as an mpmath number (x a Root or an fmpq)."""
    if hasattr(x, "value"):
        return mpmath.sqrt(x.value)
    return mpmath.sqrt(mpmath.mpf(int(x.p)) / int(x.q))


def _rational_between(a, b):
    """A rational strictly between a and b (fmpq or real Root), from their isolating intervals."""
    def lo_hi(x):
        if isinstance(x, flint.fmpq):
            return x, x
        lo, hi = x.interval
        return to_fmpq(lo), to_fmpq(hi)

    _, ahi = lo_hi(a)
    blo, _ = lo_hi(b)
    if ahi < blo:
        return (ahi + blo) / 2
    # clustered roots: refine by bisection of the two isolating intervals until they separate
    from ..roots import refine

    for dps in (30, 60, 120, 240):
        a2 = refine(a, dps) if not isinstance(a, flint.fmpq) else a
        b2 = refine(b, dps) if not isinstance(b, flint.fmpq) else b
        _, ahi = lo_hi(a2)
        blo, _ = lo_hi(b2)
        if ahi < blo:
            return (ahi + blo) / 2
    raise InputError("two critical frequencies coincide")  # a double critical value: same root twice


def _realizable_roots(N, D, lam, lower, dps):
    """[(root, realizable)] of N(., lam) (lam rational)."""
    names = N.context().names()
    Np = _uni_in(N.subs({names[1]: lam}), 0)
    if Np.is_zero() or Np.degree() < 1:
        return []
    Dp = _uni_in(D.subs({names[1]: lam}), 0)
    out = []
    for r in isolate(Np, dps):
        ok = r.is_real and compare(r, lower) > 0 and not (Dp.is_zero() or Dp % r.factor == 0)
        out.append((r, ok))
    return out


def _turning(N, dN, r, g, dps):
    """The fold above the root r (lambda*) of the discriminant: the double root p* of N(., lambda*).

    lambda* is refined to 2 dps digits, so the double root, which splits by
    the square root of the error, is real to about dps digits; p* is the real
    part of the root of N(., lambda*) where dN/dp is least.
    """
    from ..roots import refine

    r = refine(r, 2 * dps)
    with mpmath.workdps(2 * dps):
        lam = r.value
        roots = _polyroots(_coeffs_at(N, lam), 2 * dps)
        dcoeffs = _coeffs_at(dN, lam)
        best = min(roots, key=lambda z: abs(_horner(dcoeffs, z)))
        real = abs(mpmath.im(best)) <= mpmath.mpf(10) ** (-(dps // 2)) * max(1, abs(best))
        p = mpmath.re(best) if real else best
        ok = bool(real and p > mpmath.mpf(int(g.lower.numerator)) / int(g.lower.denominator))
        return TurningPoint(mpmath.sqrt(lam), r, p, ok)


def _coeffs_at(f, lam):
    """Ascending coefficients in p of f(p, lam) (mpmath)."""
    d = int(f.degrees()[0])
    c = [mpmath.mpf(0)] * (d + 1)
    for (i, j), v in zip(f.monoms(), f.coeffs()):
        c[int(i)] += mpmath.mpf(int(v.p)) / int(v.q) * lam**int(j)
    return c


def _horner(c, z):
    acc = 0
    for v in reversed(c):
        acc = acc * z + v
    return acc


def _polyroots(c, dps):
    from ..roots import mpmath_polyroots

    while c and c[-1] == 0:
        c.pop()
    with mpmath.workdps(dps):
        conv = list(c)
        return mpmath_polyroots([_as_q(v) for v in conv], dps, maxsteps=200, extraprec=4 * dps)


def _as_q(v):
    from fractions import Fraction

    man, exp = mpmath.mpf(v).man_exp
    man = int(man) * (-1 if v < 0 else 1)
    return Fraction(man) * Fraction(2) ** int(exp)


def _leading(f):
    """The leading coefficient of f in its first variable, as a polynomial in the second."""
    d = f.degrees()[0]
    ctx = f.context()
    return ctx.from_dict({(0, j): v for (i, j), v in zip(f.monoms(), f.coeffs()) if i == d})


def _uni(f):
    """An fmpq_mpoly in (p, lambda) that depends on lambda only, as fmpq_poly in lambda."""
    if f.is_zero():
        return flint.fmpq_poly([])
    terms = {}
    for e, c in zip(f.monoms(), f.coeffs()):
        if e[0]:
            raise ValueError("expected a polynomial in lambda only")
        terms[e[1]] = c
    d = max(terms)
    return flint.fmpq_poly([terms.get(i, 0) for i in range(d + 1)])


def _bivariate(structure, pencil, dof):
    """(N_k, D) in QQ[p, lambda] by exact evaluation on a grid and interpolation."""
    Nt = pencil.N
    (dK, dM), = pencil.terms
    hK, hM = pencil.guard.exact_lists()
    n = structure.N
    K0 = [[flint.fmpq(0)] * Nt for _ in range(Nt)]
    M0 = [[flint.fmpq(0)] * Nt for _ in range(Nt)]
    for i in range(n):
        for j in range(n):
            if hK[i][j]:
                K0[i][j] = to_fmpq(hK[i][j])
            if hM[i][j]:
                M0[i][j] = to_fmpq(hM[i][j])
    for dst, src in zip((K0, M0), pencil._extra0):
        for (i, j), v in src.items():
            dst[i][j] += to_fmpq(v)
    f = [to_fmpq(r[0]) for r in structure.f.to_list()] + [flint.fmpq(0)] * (Nt - n)
    k = dof - 1
    deg_p = min(Nt, _rank(dK, dM, Nt))
    deg_l = Nt
    p_nodes = grid_nodes(deg_p)
    l_nodes = _lambda_nodes(deg_l)
    vN, vD = {}, {}
    fm = flint.fmpq_mat(Nt, 1, f)
    for a, pv in enumerate(p_nodes):
        Kp = [row[:] for row in K0]
        Mp = [row[:] for row in M0]
        for (i, j), v in dK.items():
            Kp[i][j] += pv * to_fmpq(v)
        for (i, j), v in dM.items():
            Mp[i][j] += pv * to_fmpq(v)
        for b, lv in enumerate(l_nodes):
            Z = flint.fmpq_mat(Nt, Nt, [Kp[i][j] - lv * Mp[i][j] for i in range(Nt) for j in range(Nt)])
            d = Z.det()
            if d == 0:
                x_k = _cramer(Z, fm, k)
            else:
                x_k = Z.solve(fm)[k, 0] * d
            vN[(a, b)], vD[(a, b)] = x_k, d
    ctx = context((pencil_name(pencil), "lambda"))
    degs, nodes = (deg_p, deg_l), [p_nodes, l_nodes]
    return ctx.from_dict(_interpolate(vN, degs, nodes)), ctx.from_dict(_interpolate(vD, degs, nodes))


def pencil_name(pencil):
    return "alpha" if pencil.kinds[0] == "alpha" else "beta"


def _lambda_nodes(d):
    """d + 1 distinct rational lambda: 0, 1, -1, ... scaled (any distinct values interpolate exactly)."""
    return [v * 7 for v in grid_nodes(d)]


def _rank(dK, dM, Nt):
    from sympy import QQ
    from sympy.polys.matrices import DomainMatrix

    rows = sorted({i for d in (dK, dM) for i, _ in d})
    if not rows:
        raise ResonanceError("the group changes nothing")
    idx = {r: a for a, r in enumerate(rows)}
    A = [[QQ(0)] * (2 * len(rows)) for _ in rows]
    for (i, j), v in dK.items():
        A[idx[i]][idx[j]] += v
    for (i, j), v in dM.items():
        A[idx[i]][len(rows) + idx[j]] += v
    Kr = DomainMatrix([r[:len(rows)] for r in A], (len(rows), len(rows)), QQ).rank()
    Mr = DomainMatrix([r[len(rows):] for r in A], (len(rows), len(rows)), QQ).rank()
    return Kr + Mr


def _cramer(Z, f, k):
    """[adj(Z) f]_k = det(Z with column k replaced by f)."""
    n = Z.nrows()
    Zk = flint.fmpq_mat(n, n, [f[i, 0] if c == k else Z[i, c] for i in range(n) for c in range(n)])
    return Zk.det()

"""Every solution of a square polynomial system over QQ, exactly: resultants and number-field back-substitution.

For p = 1, 2, 3 equations E_j(p_1..p_p) = 0 (python-flint ``fmpq_mpoly``):

1. A separating linear form t = p_1 + c_2 p_2 + .. + c_p p_p replaces p_1
   (first c = 0; other small integers when a fibre turns out to hold more than
   one solution).
2. Elimination (python-flint's ``fmpq_mpoly.resultant``, in C):
   p = 1: S = E_1;  p = 2: S = Res_p2(E_1, E_2);  p = 3: R_12 = Res_p3(E_1, E_2),
   R_13 = Res_p3(E_1, E_3), and S = Res_p2(R_12', R_13').  A resultant vanishes
   at the projection of every common root, so S(t) = 0 at the t of every
   solution.  R_12 and R_13 share a factor h when the three surfaces share a
   curve -- for three targets at one w, the curve where Delta = 0 and the load
   does not excite the mode that resonates (every g_k vanishes there: a
   *spurious component*); R' is R with the factors of h removed (saturation
   by h), after checking exactly, on a random rational slice of each factor of
   h, that its curve lies in Delta = 0 (otherwise the targets admit a whole
   curve of designs: :class:`~antires_sym.errors.InputError`).
3. S is factored over QQ; for each irreducible factor q and theta a root of q
   (all conjugates behave alike), the fibre is found exactly over the number
   field K = QQ(theta) with the modular gcd of :func:`.numberfield.gcd_modular`
   (primes, CRT, rational reconstruction, proven by an exact check):
   p = 2: gcd over K of E_1(theta, y), E_2(theta, y);
   p = 3: the gcd of R_12'(theta, y), R_13'(theta, y) gives y = Y(theta), then
   z = Z(theta) is the gcd over K of the equations themselves at (theta, Y),
   E_j(theta, Y(theta), z) -- not a second projection Res_p2(E_1, E_j), which
   can vanish on the whole fibre above theta (when E_2 does not involve p_3
   and its leading coefficients vanish there: the helicopter's x_27 = 0 at
   60 rad/s makes x_31 at 60 independent of a point mass on DOF 27).  The
   (t, p_3) projection is built only when the (t, p_2) fibre holds several
   points: no common root of it there means no solution above q.  A gcd of
   degree 0 means q is extraneous (no solution above it); degree 1 gives the
   solution as polynomials in theta (each coordinate n(theta) / q'(theta):
   Rouillier's form, whose coefficients are about the size of q's); degree
   >= 2 means t does not separate, and the form changes.

The result: classes (q, coordinates as polynomials mod q), each standing for
deg q conjugate solutions -- a rational univariate representation, exact.
The number of complex solutions is the sum of the degrees.  Exact decisions
follow: whether Delta vanishes at a solution (Delta(coords) mod q = 0), whether
an extra equation vanishes (over-determined systems), the sign of p_i - bound
at a real root (a nonzero element of K has a sign decided on refined balls).

Completeness: every solution with Delta != 0 is found, except in one
non-generic situation for p = 3 -- a solution whose projection to the
(t, p_2) plane lies on the projection of a removed spurious curve; the random
choice of the form makes that a probability-zero event, and it is not checked.
"""

import random
from dataclasses import dataclass

import flint

from .. import work
from ..display import Result
from ..errors import InputError, PrecisionError
from . import numberfield as nf

__all__ = ["SolutionClass", "Elimination", "eliminate", "bezout_bounds", "univariate", "NotSeparatedError",
           "DependentEquationsError"]

_FORMS = 6
"""Linear forms tried before the system is declared not separable."""


class NotSeparatedError(PrecisionError):
    """A fibre holds more than one solution: another linear form is needed (caught inside :func:`eliminate`)."""


@dataclass(frozen=True, repr=False)
class SolutionClass(Result):
    """deg q conjugate solutions: p_i = n_i(theta) / d_i(theta) for each root theta of q.

    Attributes
    ----------
    q : flint.fmpq_poly
        Monic, irreducible over QQ: the minimal polynomial of t = form . p.
    coords : tuple of (flint.fmpq_poly, flint.fmpq_poly)
        (n_i, d_i) per parameter, reduced mod q, d_i != 0 mod q.
    verified : bool
        True when every root of q is proven to give a solution (the
        coordinates are common roots of the equations themselves, checked
        exactly over K); False for a candidate still to be proven or refuted
        by :mod:`.solve` (not made by :func:`eliminate` since the third
        coordinate comes from the equations).
    """

    q: object
    coords: tuple
    verified: bool = True
    """False when the class is a candidate still to be checked against the equations (p = 3)."""

    @property
    def degree(self):
        return self.q.degree()

    def _summary(self):
        return f"{self.degree} conjugate solutions" + ("" if self.verified else " (candidate)")

    def _row(self):
        return {"degree": self.degree, "verified": self.verified, "q": str(self.q)}

    def vanishes(self, f):
        """True when f (an fmpq_mpoly in the parameters) is zero at every solution of the class, exactly."""
        return nf.vanishes_at(f, list(self.coords), self.q)


@dataclass(frozen=True, repr=False)
class Elimination(Result):
    """Every complex solution of the system, as exact :class:`SolutionClass` objects.

    Attributes
    ----------
    classes : tuple of SolutionClass
    form : tuple of int
        t = sum form[i] p_i, the separating linear form used.
    eliminant : flint.fmpq_poly
        S(t), a multiple of the minimal polynomial of t over all solutions.
    removed : tuple of fmpq_mpoly
        The factors h of spurious curves saturated out (p = 3).
    """

    classes: tuple
    form: tuple
    eliminant: object
    removed: tuple = ()

    @property
    def count(self):
        """The number of distinct complex solutions."""
        return sum(c.degree for c in self.classes)

    def _summary(self):
        return f"{self.count} complex solutions in {len(self.classes)} classes, form {tuple(self.form)}"

    def _rows(self):
        return [c._row() for c in self.classes]


def univariate(f):
    """A fmpq_mpoly in which only the first variable appears, as flint.fmpq_poly."""
    if f.is_zero():
        return flint.fmpq_poly([])
    terms = {}
    for e, c in zip(f.monoms(), f.coeffs()):
        if any(e[1:]):
            raise ValueError("univariate: more than one variable")
        terms[e[0]] = c
    d = max(terms)
    return flint.fmpq_poly([terms.get(i, 0) for i in range(d + 1)])


def bezout_bounds(equations):
    """(total-degree Bezout bound, multi-homogeneous bound) on the number of isolated solutions.

    The multi-homogeneous bound with one group per variable is the permanent of
    the degree matrix [deg_{p_i} E_j].

    Examples
    --------
    >>> ctx = flint.fmpq_mpoly_ctx.get(("x", "y"), "lex")
    >>> x, y = ctx.gens()
    >>> bezout_bounds([x**2 * y - 1, x * y**2 - 2])
    (9, 5)
    """
    import itertools

    total = 1
    for e in equations:
        total *= int(e.total_degree())
    D = [[int(d) for d in e.degrees()] for e in equations]
    p = len(D)
    perm = sum(_prod(D[j][s[j]] for j in range(p)) for s in itertools.permutations(range(p)))
    return int(total), int(perm)


def _prod(xs):
    out = 1
    for x in xs:
        out *= x
    return out


def _sheared(f, ctx, form):
    """f with p_1 = t - sum_{i>1} form[i] p_i (variable 0 now holds t)."""
    if all(c == 0 for c in form[1:]):
        return f
    g = ctx.gens()
    first = g[0]
    for c, v in zip(form[1:], g[1:]):
        first = first - v * c
    return f.compose(first, *g[1:])


def eliminate(equations, ctx, *, denominators=(), seed=0):
    """Every complex solution of the square system ``equations`` (p = 1, 2 or 3), exactly.

    Parameters
    ----------
    equations : sequence of fmpq_mpoly
        p polynomials in the p variables of ``ctx``.
    ctx : fmpq_mpoly_ctx
    denominators : sequence of fmpq_mpoly
        The Delta of each target frequency: a common curve of the equations
        must lie in their zero set to be removed as spurious (p = 3).
    seed : int
        Seed of the random linear forms (reproducible).

    Raises
    ------
    InputError
        A variable appears in no equation, or two equations share a factor,
        or the equations share a curve off Delta = 0: the solutions are not
        isolated (a whole curve of designs).
    PrecisionError
        No separating linear form found in :data:`_FORMS` tries.

    Examples
    --------
    >>> ctx = flint.fmpq_mpoly_ctx.get(("x", "y"), "lex")
    >>> x, y = ctx.gens()
    >>> el = eliminate([x**2 + y**2 - 5, x * y - 2], ctx)
    >>> def value(c, i):  # a linear q: the solution is rational, n(theta) / d(theta) at theta = -q(0)
    ...     n, d = c.coords[i]
    ...     return n(-c.q(0)) / d(-c.q(0))
    >>> el.count, sorted((int(value(c, 0)), int(value(c, 1))) for c in el.classes)
    (4, [(-2, -1), (-1, -2), (1, 2), (2, 1)])
    """
    E = list(equations)
    p = ctx.nvars()
    if len(E) != p:
        raise InputError(f"a square system needs {p} equations, got {len(E)}")
    if p > 3:
        raise InputError(f"{p} parameters: the exact elimination handles at most 3")
    for i, name in enumerate(ctx.names()):
        if all(e.degrees()[i] == 0 for e in E):
            raise InputError(f"no target depends on {name}: it is free, the solutions form a curve")
    for i in range(p):
        if E[i].is_zero():
            raise InputError(f"equation {i + 1} is identically zero")
        for j in range(i + 1, p):
            h = E[i].gcd(E[j])
            if not h.is_constant():
                raise DependentEquationsError(i, j, h)
    rng = random.Random(seed)
    forms = [tuple([1] + [0] * (p - 1))]
    while len(forms) < _FORMS:
        forms.append(tuple([1] + [rng.choice([-3, -2, -1, 1, 2, 3]) for _ in range(p - 1)]))
    for form in forms:
        work.tick()
        Et = [_sheared(e, ctx, form) for e in E]
        Dt = [_sheared(d, ctx, form) for d in denominators]
        try:
            classes, S, removed = _triangular(Et, Dt, ctx, rng)
        except NotSeparatedError:
            continue
        return Elimination(tuple(_unshear(c, form) for c in classes), form, S, removed)
    raise PrecisionError(f"no separating linear form found in {_FORMS} tries: the system has solutions that "
                         "no random projection separates (not isolated?)")


class DependentEquationsError(InputError):
    """Two equations share a factor h: their solutions are not isolated (the caller names the targets)."""

    def __init__(self, i, j, h):
        super().__init__(f"equations {i + 1} and {j + 1} share the factor {h}")
        self.pair, self.factor = (i, j), h



_ONE = flint.fmpq_poly([1])


def _t(q):
    return flint.fmpq_poly([0, 1]) % q


def _unshear(cls, form):
    """Back to the original variables: p_1 = t - sum form[i] p_i, as one fraction over K."""
    q = cls.q
    if all(c == 0 for c in form[1:]):
        return cls
    den = _ONE
    for _, d in cls.coords[1:]:
        den = (den * d) % q
    # p_1 = t - sum c_i n_i / d_i = (t D - sum c_i n_i D / d_i) / D with D = prod d_i
    num = (_t(q) * den) % q
    for i, (c, (n, _)) in enumerate(zip(form[1:], cls.coords[1:])):
        others = _ONE
        for j, (_, dj) in enumerate(cls.coords[1:]):
            if j != i:
                others = (others * dj) % q
        num = (num - n * others * c) % q
    return SolutionClass(q, ((num, den),) + tuple(cls.coords[1:]), cls.verified)


def _factors(S):
    """Monic irreducible factors of S over QQ."""
    return [f / f.leading_coefficient() for f, _ in S.factor()[1] if f.degree() >= 1]


def _triangular(E, Dens, ctx, rng):
    p = len(E)
    names = ctx.names()
    if p == 1:
        S = univariate(E[0])
        return [SolutionClass(q, ((_t(q), _ONE),)) for q in _factors(S)], S, ()
    if p == 2:
        S = univariate(E[0].resultant(E[1], names[1]))
        if S.is_zero():  # pragma: no cover - the gcd check above excludes it
            raise InputError("the two equations share a curve of solutions")
        out = []
        for q in _factors(S):
            work.tick()
            G = nf.gcd_modular([nf.from_mpoly(E[0], 0, 1), nf.from_mpoly(E[1], 0, 1)], q)
            if not G:
                raise InputError("both equations vanish on a whole line of the second parameter: the solutions "
                                 "are not isolated")
            if len(G) <= 1:
                continue  # no solution above q (its roots come from leading coefficients)
            if len(G) > 2:
                raise NotSeparatedError
            out.append(SolutionClass(q, ((_t(q), _ONE), ((-G[0]) % q, G[1]))))
        return out, S, ()
    R12, R13, removed = _eliminated(E, Dens, ctx, rng, 2, 1)  # in (t, p2): p3 eliminated
    S = univariate(R12.resultant(R13, names[1]))
    if S.is_zero():  # pragma: no cover - the common factors were removed
        raise InputError("the equations share a curve of solutions")
    out, other = [], []  # other: the (t, p3) projection, built only when a (t, p2) fibre holds several points
    for q in _factors(S):
        work.tick()
        G = nf.gcd_modular([nf.from_mpoly(R12, 0, 1), nf.from_mpoly(R13, 0, 1)], q)
        if len(G) == 1:
            continue  # no common root of the projections above theta: no solution above q
        if len(G) != 2:
            # a whole fibre, or several candidates above theta: none of them solves when the (t, p3)
            # projection has no common root there; else another linear form
            if not other:
                other.extend(_eliminated(E, Dens, ctx, rng, 1, 2))
                removed = removed + other[2]
            Gz = nf.gcd_modular([nf.from_mpoly(other[0], 0, 2), nf.from_mpoly(other[1], 0, 2)], q)
            if len(Gz) == 1:
                continue
            raise NotSeparatedError
        # y = Y(theta), the one candidate; z from the equations themselves at (theta, Y): their gcd over K.
        # (Not from a second projection Res_p2(E_1, E_j): it can vanish on the whole fibre above theta,
        # e.g. when E_2 does not involve p3 and its leading coefficients vanish there.)
        rows = [nf.rows_in_z(e, 0, 1, 2) for e in E]
        F = [[nf.linear_value(P, G) for P in R] for R in rows]  # E_j(theta, Y, z) times d^deg_y E_j, exact
        H = nf.gcd_modular(F, q, images=nf.substitute_images(rows, G))
        if len(H) == 1:
            continue  # (theta, Y) is no solution: its z-polynomials share no root
        if len(H) != 2:
            raise NotSeparatedError  # every z above (theta, Y) solves (a vertical line), or several do
        coords = [(_t(q), _ONE), ((-G[0]) % q, G[1]), ((-H[0]) % q, H[1])]
        out.append(SolutionClass(q, tuple(coords)))  # proven: H divides every E_j(theta, Y, z) over K
    return out, S, removed


def _eliminated(E, Dens, ctx, rng, var, keep):
    """Res_var(E1, E2), Res_var(E1, E3) with their common factors (spurious curves) removed."""
    names = ctx.names()
    A = E[0].resultant(E[1], names[var])
    B = E[0].resultant(E[2], names[var])
    h = A.gcd(B)
    removed = ()
    if not h.is_constant():
        removed = tuple(f for f, _ in h.factor()[1] if not f.is_constant())
        for f in removed:
            _check_spurious(f, E, Dens, ctx, rng, keep, var)
            A, B = _strip(A, f), _strip(B, f)
    return A, B, removed


def _strip(R, f):
    """R with every power of the factor f removed."""
    while True:
        g = R.gcd(f)
        if g.is_constant():
            return R
        R = R / f


def _check_spurious(f, E, Dens, ctx, rng, keep=1, var=2):
    """The curve of V(E_1, E_2) over the factor f of gcd(Res(E_1, E_2), Res(E_1, E_3)) must lie in a Delta = 0.

    f is a polynomial in t (variable 0) and p_keep, the resultants having
    eliminated p_var.  Decided exactly on a random rational slice t = t0:
    over each irreducible factor u of f(t0, p_keep), the common roots of E_1,
    E_2 in p_var (a gcd over QQ[p_keep]/(u)) must be roots of the product of
    the Deltas.
    """
    names = ctx.names()
    for _ in range(20):
        t0 = flint.fmpq(rng.randint(-97, 97), rng.randint(1, 13))
        ft = f.subs({names[0]: t0})
        if ft.degrees()[keep] == f.degrees()[keep] and ft.degrees()[keep] > 0:
            break
    else:  # pragma: no cover - a random slice meets the curve
        raise PrecisionError(f"no good slice of the common curve {f}")
    fy = _uni_in(ft, keep)
    D = ctx.constant(1)
    for d in Dens:
        D = D * d
    for u, _ in fy.factor()[1]:
        if u.degree() < 1:
            continue
        u = u / u.leading_coefficient()
        A = nf.from_mpoly(E[0].subs({names[0]: t0}), keep, var, u)
        B = nf.from_mpoly(E[1].subs({names[0]: t0}), keep, var, u)
        G = nf.gcd(A, B, u)
        if len(G) <= 1:
            continue
        Dz = nf.from_mpoly(D.subs({names[0]: t0}), keep, var, u) if not D.is_constant() else []
        if not Dz or len(nf.gcd(G, Dz, u)) != len(G):
            raise InputError(
                "the targets are not independent: they are all zero along a whole curve of parameter values "
                f"(a factor of degrees {tuple(f.degrees())} in the eliminated plane) on which the structure does "
                "not resonate -- a curve of designs, not isolated ones; drop a target or a parameter")


def _uni_in(f, index):
    """fmpq_mpoly in which only variable ``index`` appears, as fmpq_poly."""
    terms = {}
    for e, c in zip(f.monoms(), f.coeffs()):
        terms[e[index]] = c
    if not terms:
        return flint.fmpq_poly([])
    d = max(terms)
    return flint.fmpq_poly([terms.get(i, 0) for i in range(d + 1)])

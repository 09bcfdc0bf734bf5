"""Least-cost designs of under-determined systems: the exact Lagrange critical-point equations.

With m targets E_1..E_m = 0 and p > m parameters the designs form a
(p - m)-dimensional set; the engine picks the realizable design of least cost

* ``weights`` c_i > 0:  f(p) = sum_i c_i p_i^2  (the size of the change), or
* ``mass``:  f(p) = sum_i mu_i p_i, the mass added (mu_i: the base mass that
  parameter i scales -- m0 L of the elements of a Method 1 mass group, the
  appendant's mass for a Method 3 group, 0 for a stiffness group).

A minimizer on the smooth part of the design set is a critical point of f on
it: grad f and grad E_1..grad E_m are linearly dependent (Lagrange), i.e. every
(m + 1)-minor of the matrix [grad f; grad E_1; ...; grad E_m] vanishes.  With
p - m = 1 that is one determinant, and {E_1..E_m, det} is square.  For m = 1,
p = 3 the two minors with the first column give a square system whose extra
solutions (where the first column vanishes) the third minor removes (checked
by the caller).  The critical points are then found by the same exact
elimination and certification as a square system.

Examples
--------
>>> import flint
>>> ctx = flint.fmpq_mpoly_ctx.get(("alpha1", "alpha2"), "lex")
>>> a1, a2 = ctx.gens()
>>> eqs, extra = lagrange([a1 + a2 - 1], ctx, Cost.weighted((1, 1)))
>>> eqs[1]                                   # 2 a1 dE/da2 - 2 a2 dE/da1
2*alpha1 - 2*alpha2
"""

from dataclasses import dataclass

from ..errors import InputError
from ..rational import as_rational

__all__ = ["Cost", "lagrange", "added_mass"]


@dataclass(frozen=True)
class Cost:
    """A design cost: ``kind`` "weights" (sum c_i p_i^2) or "mass" (sum mu_i p_i).

    ``coefficients`` are the c_i or the mu_i (exact QQ).
    """

    kind: str
    coefficients: tuple

    @classmethod
    def weighted(cls, weights):
        """sum c_i p_i^2 with weights c_i > 0."""
        return cls("weights", tuple(as_rational(c, "cost weight", positive=True, bounded=True) for c in weights))

    @classmethod
    def mass(cls, groups, structure=None):
        """The added mass sum mu_i p_i of the groups (see :func:`added_mass`)."""
        return cls("mass", tuple(added_mass(g, structure) for g in groups))

    def polynomial(self, ctx):
        """f as an fmpq_mpoly in the parameters."""
        gens = ctx.gens()
        if len(self.coefficients) != len(gens):
            raise InputError(f"{len(self.coefficients)} cost coefficients for {len(gens)} parameters")
        f = ctx.constant(0)
        for c, x in zip(self.coefficients, gens):
            cq = _fmpq(c)
            f += x * x * cq if self.kind == "weights" else x * cq
        return f

    def describe(self):
        cs = ", ".join(str(c) for c in self.coefficients)
        return (f"weighted sum of squares (weights {cs})" if self.kind == "weights"
                else f"added mass (per unit parameter: {cs})")


def _fmpq(q):
    import flint

    return flint.fmpq(int(q.numerator), int(q.denominator))


def added_mass(group, structure=None):
    """mu: the mass that one unit of the group's parameter adds (slug).

    Method 1 mass group: sum of m0 L over its elements (m for a point mass),
    read from ``structure``'s element table; stiffness group: 0; appendant:
    m0 L of a beam, m of a point mass or an absorber, 0 of a spring.
    """
    from sympy import QQ

    if group.kind == "alpha":
        if group.change.property == "stiffness":
            return QQ(0)
        if structure is None:
            raise InputError(f"cost 'mass': {group.name} needs the host's element table for its mass")
        return sum((_mass_of(dict(structure.element(n).properties), f"element {n}")
                    for n in group.change.elements), QQ(0))
    return _mass_of(dict(group.change.properties), group.change.name)


def _mass_of(props, what):
    from sympy import QQ

    if "m0" in props and "L" in props:
        return props["m0"] * props["L"]
    if "m" in props:
        return props["m"]
    if "k" in props:
        return QQ(0)
    raise InputError(f"cost 'mass': the mass of {what} is not known (no m0 and L, no m)")


def lagrange(equations, ctx, cost):
    """(square system, extra conditions) whose solutions hold every critical point of ``cost``.

    Parameters
    ----------
    equations : sequence of fmpq_mpoly
        The m target equations, m < p.
    ctx : fmpq_mpoly_ctx
    cost : Cost

    Returns
    -------
    (list of fmpq_mpoly, list of fmpq_mpoly)
        p equations, and the minors every critical point must also satisfy
        (empty unless m = 1 and p = 3).
    """
    p, m = ctx.nvars(), len(equations)
    if not 0 < m < p:
        raise InputError(f"an under-determined system has fewer targets than parameters: {m} for {p}")
    f = cost.polynomial(ctx)
    grad = [[f.derivative(i) for i in range(p)]] + [[e.derivative(i) for i in range(p)] for e in equations]
    if p - m == 1:
        return list(equations) + [_det(grad)], []
    if (m, p) == (1, 3):
        def minor(i, j):
            return grad[0][i] * grad[1][j] - grad[0][j] * grad[1][i]
        return list(equations) + [minor(0, 1), minor(0, 2)], [minor(1, 2)]
    raise InputError(f"least cost with {m} targets and {p} parameters is not supported (p <= 3)")


def _det(M):
    """Determinant of a small square matrix of polynomials (Laplace expansion along the first row)."""
    n = len(M)
    if n == 1:
        return M[0][0]
    if n == 2:
        return M[0][0] * M[1][1] - M[0][1] * M[1][0]
    total = None
    for j in range(n):
        sub = [row[:j] + row[j + 1:] for row in M[1:]]
        term = M[0][j] * _det(sub)
        total = term if total is None else (total + term if j % 2 == 0 else total - term)
    return total

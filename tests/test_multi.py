"""The several-parameter response and its exact elimination (antires_sym.multi).

Independent routes: SymPy's symbolic solve of (Z + sum p_i D_i) x = f over
QQ(p_1, p_2) on small structures (no receptance, no interpolation); Method 1
and Method 3 for one parameter (==); SymPy's solve_poly_system for the
solution counts; direct exact solves of the modified structure at each design.
"""

import functools

import flint
import numpy as np
import pytest
import sympy
from hypothesis import given
from hypothesis import strategies as st
from strategies import examples, structures
from structures import chain
from sympy import QQ, Matrix, Rational, symbols

from antires_sym.errors import InputError, UnknownDOFError
from antires_sym.methods.appendant import absorber, beam, point_mass
from antires_sym.methods.design import Design
from antires_sym.methods.modification import Modification
from antires_sym.multi import multi_response
from antires_sym.multi.elimination import bezout_bounds, eliminate
from antires_sym.multi.groups import as_groups


def sympy_response(s, w, mods, values):
    """x = (K - w^2 M + sum p_i D_i)^-1 f with SymPy, p_i symbols (an independent route)."""
    K, M, f = (Matrix(A.to_Matrix()) for A in (s.K, s.M, s.f))
    Z = K - Rational(w) ** 2 * M
    for (elements, prop), p in zip(mods, values):
        m, D = s.modification_matrix(elements, prop)
        scale = 1 if prop == "stiffness" else -Rational(w) ** 2
        for a, i in enumerate(m):
            for b, j in enumerate(m):
                Z[i - 1, j - 1] += p * scale * Rational(str(D[a, b].element))
    return Z.LUsolve(f)


def to_sympy(f, gens):
    return sum(Rational(int(c.p), int(c.q)) * sympy.Mul(*[g**e for g, e in zip(gens, m)])
               for m, c in zip(f.monoms(), f.coeffs()))


def test_two_groups_equal_sympys_symbolic_solve():
    s = chain([1, 2, 3], [1, 2, 1])
    a1, a2 = symbols("alpha1 alpha2")
    x = multi_response(s, 2, [Modification((2,)), Modification((101,), "mass")])
    ref = sympy_response(s, 2, [((2,), "stiffness"), ((101,), "mass")], (a1, a2))
    for k in (1, 2, 3):
        dr = x[k]
        mine = to_sympy(dr.numerator, (a1, a2)) / to_sympy(dr.denominator, (a1, a2))
        assert sympy.cancel(mine - ref[k - 1]) == 0


def test_degrees_are_the_ranks(heli):
    x = multi_response(heli, 60, [Modification((12, 19)), Modification((14,), "mass")])
    assert x.ranks == (4, 4)
    assert x.Delta.degrees() == (4, 4)
    assert all(d <= r for d, r in zip(x.g(27).degrees(), x.ranks))
    assert x.Delta(flint.fmpq(0), flint.fmpq(0)) == 1


@pytest.mark.parametrize("mod", [Modification((12, 19)), Modification((14,), "mass"), Modification((11, 20))])
def test_one_group_is_method_1_exactly(heli, host, mod):
    ref = mod.response(heli, 60)
    mine = multi_response(host, None, [mod]).to_response()
    assert mine.Delta == ref.Delta
    assert all(mine.g[k] == ref.g[k] for k in range(heli.N))


@pytest.mark.parametrize("make", [lambda s: beam(s, (29, 30), (37, 38), 4, "3e7", 1), lambda s: absorber(31, 3000, 1),
                                  lambda s: point_mass(33, 2)])
def test_one_appendant_is_method_3_exactly(heli, host, make):
    a = make(heli)
    ref = Design(a).response(heli, 60)
    mine = multi_response(host, None, [a]).to_response()
    assert mine.Delta == ref.Delta
    assert all(mine.g[k] == ref.g[k] for k in range(heli.N))


def test_mixed_groups_against_direct_exact_solves(heli, host):
    x = multi_response(host, None, [Modification((12, 19)), point_mass(27, 1)])
    from antires_sym.impedance import Receptance
    from antires_sym.methods.appendant import assemble_coupled

    for a1, b2 in (("-1/2", "1/3"), ("1/4", "2")):
        s = assemble_coupled(heli.with_scaled((12, 19), "stiffness", a1), [point_mass(27, 1).scaled(b2)])
        direct = [r[0] for r in Receptance(s, 60).response().to_list()][:heli.N]
        assert x.at([a1, b2]) == direct


def test_at_float_accuracy(heli, host):
    """at_float against exact rational values: within its own bound (which must be small away from poles),
    real and complex points; the shape convention of RationalResponse.at_float (DOF rows, point columns)."""
    x = multi_response(host, None, [Modification((12, 19)), Modification((14,), "mass")])
    pts = [(QQ(-1, 2), QQ(1, 3)), (QQ(1, 4), QQ(-1, 5)), (QQ(3), QQ(1, 7)), (QQ(-1, 1024), QQ(5, 2))]
    dofs = [23, 31, 40]
    F, rel = x.at_float([[float(a), float(b)] for a, b in pts], dofs=dofs, bound=True)
    assert F.shape == rel.shape == (3, 4)
    for j, pt in enumerate(pts):
        exact = x.at([QQ(*float(v).as_integer_ratio()) for v in pt])  # at the float point, exactly
        for i, k in enumerate(dofs):
            e = exact[k - 1]
            assert rel[i, j] < 1e-9
            assert abs(QQ(*float(F[i, j]).as_integer_ratio()) - e) <= QQ(*float(rel[i, j]).as_integer_ratio()) * abs(e)
    # complex points: x_k(a + ib) from the exact polynomials in Gaussian arithmetic (sympy)
    z = np.array([[0.5 + 0.25j, -0.25 + 0.5j]])
    Fz, rz = x.at_float(z, dofs=[31], bound=True)
    a1, a2 = sympy.symbols("alpha1 alpha2")
    num, den = (to_sympy(f, (a1, a2)) for f in (x[31].numerator, x[31].denominator))
    sub = {a1: sympy.Rational(1, 2) + sympy.I / 4, a2: -sympy.Rational(1, 4) + sympy.I / 2}
    ez = complex(sympy.N(num.subs(sub) / den.subs(sub), 30))
    assert abs(Fz[0, 0] - ez) <= rz[0, 0] * abs(ez) and rz[0, 0] < 1e-9
    assert x.at_float([0.0, 0.0], dofs=[31]).shape == (1, 1)
    with pytest.raises(InputError):
        x.at_float([[0.0, np.nan]])


def test_bezout_bounds_and_the_chain_by_hand():
    # 3 masses (m = 1), springs k1 = 1 (ground), k2 = 2, k3 = 3, load on DOF 1; alpha1 scales k2, alpha2 k3.
    # x2 = k2' (k3' - w^2) f / det: zero at w = 1 for k3' = 1, alpha2 = -2/3 (alpha1 = -1 cuts mass 1 loose, and
    # the host's k1 = w^2 m1 resonates there: a component shared with Delta, cancelled).  x1 at w = 2:
    # (k2' + k3' - 4)(k3' - 4) = k3'^2 gives k2' = 8/3, alpha1 = 1/3.
    s = chain([1, 2, 3], [1, 1, 1])
    x1, x2 = multi_response(s, 1, [Modification((2,)), Modification((3,))]), \
        multi_response(s, 2, [Modification((2,)), Modification((3,))])
    E = [x1[2].numerator, x2[1].numerator]
    assert not x1[2].cancelled.is_constant()  # the alpha1 = -1 component
    el = eliminate(E, x1.ctx, denominators=[x1.Delta, x2.Delta])
    assert el.count == 1
    (c,) = el.classes
    assert c.q.degree() == 1
    assert [n(0) / d(0) for n, d in c.coords] == [flint.fmpq(1, 3), flint.fmpq(-2, 3)]
    # E1 = 2 + 3 alpha2 (after the cancellation), E2 = 6 alpha1 alpha2 - 2 alpha1 + ... of degrees (1, 1):
    # Bezout 1 * 2, multi-homogeneous per(([0, 1], [1, 1])) = 1 -- attained
    assert bezout_bounds(E) == (2, 1)


def test_elimination_counts_solutions_of_a_textbook_system():
    ctx = flint.fmpq_mpoly_ctx.get(("x", "y", "z"), "lex")
    x, y, z = ctx.gens()
    el = eliminate([x**2 + y**2 + z**2 - 3, x - y, y * z - 1], ctx)
    assert el.count == 4  # x = y, z = 1/x: 2 x^4 - 3 x^2 + 1 = 0, x^2 = 1 or 1/2
    sols = sympy.solve([sympy.Symbol("x")**2 + sympy.Symbol("y")**2 + sympy.Symbol("z")**2 - 3,
                        sympy.Symbol("x") - sympy.Symbol("y"), sympy.Symbol("y") * sympy.Symbol("z") - 1])
    assert len(sols) == el.count


@given(s=structures(min_n=2, max_n=3, max_elements=3))
@examples(16)
def test_random_structures_count_against_solve_poly_system(s):
    """Two groups, two targets: the complex solution count equals SymPy's (an independent elimination)."""
    nums = [e.number for e in s.elements]
    if len(nums) < 2:
        return
    groups = [Modification((nums[0],)), Modification((nums[1],))]
    try:
        x = multi_response(s, QQ(1, 2), groups)
    except InputError:
        return  # a group that changes nothing at w, or dependent groups: refused by name
    dofs = [k for k in range(1, s.N + 1) if not x[k].identically_zero and not x[k].numerator.is_constant()]
    if len(dofs) < 2:
        return
    E = [x[dofs[0]].numerator, x[dofs[1]].numerator]
    try:
        el = eliminate(E, x.ctx, denominators=[x.Delta])
    except InputError:
        return  # the solutions are not isolated (a free parameter, a shared factor): refused by name
    a1, a2 = symbols("alpha1 alpha2")
    ref = sympy.solve_poly_system([to_sympy(e, (a1, a2)) for e in E], a1, a2) or []
    assert len(set(ref)) == el.count


def test_groups_that_change_nothing_or_repeat(heli):
    s = chain([1, 2, 3], [1, 1, 1])
    with pytest.raises(InputError, match="no mass"):
        multi_response(s, 1, [Modification((2,), "mass"), Modification((3,))])
    with pytest.raises(InputError, match="in proportion"):
        multi_response(heli, 60, [Modification((12, 19)), Modification((19, 12))])
    with pytest.raises(InputError, match="in proportion"):
        multi_response(heli, 60, [point_mass(33, 1), point_mass(33, 3)])
    with pytest.raises(InputError, match="linearly dependent"):
        multi_response(heli, 60, [Modification((12,)), Modification((19,)), Modification((12, 19))])
    with pytest.raises(UnknownDOFError, match="DOF 99"):
        multi_response(heli, 60, [point_mass(99, 1)])
    with pytest.raises(InputError, match="Modification"):
        as_groups(["12,19"])
    with pytest.raises(UnknownDOFError):
        multi_response(heli, 60, [Modification((12, 19))])[45]


def test_one_dof_at_float_is_its_row_and_within_its_bound(heli, host):
    """DofMultiResponse.at_float: shape (m,), the row of MultiResponse.at_float, within its bound of the exact value,
    and named errors for points of the wrong width."""
    x = multi_response(host, None, [Modification((12, 19)), Modification((14,), "mass")])
    pts = np.array([[-0.5, 1 / 3], [0.25, -0.2], [3.0, 1 / 7]])
    y, rel = x[31].at_float(pts, bound=True)
    assert y.shape == rel.shape == (3,)
    assert (y == x.at_float(pts, dofs=[31])[0]).all()
    for j, pt in enumerate(pts):
        e = x.at([QQ(*float(v).as_integer_ratio()) for v in pt])[30]
        assert rel[j] < 1e-9
        assert abs(QQ(*float(y[j]).as_integer_ratio()) - e) <= QQ(*float(rel[j]).as_integer_ratio()) * abs(e)
    assert x[31].params == ("alpha1", "alpha2")
    with pytest.raises(InputError, match="2 coordinates"):
        x[31].at_float([[0.0, 0.0, 0.0]])


# -- the modular gcd over a number field (multi/numberfield.py) --------------------------------------

_FIELDS = [sympy.sqrt(2), sympy.sqrt(-3), sympy.root(2, 3), sympy.sqrt(2) + sympy.sqrt(3)]


@functools.cache
def _field(i):
    """(SymPy's QQ(theta), theta's minimal polynomial q as flint.fmpq_poly); built once (SymPy is slow at it)."""
    K = QQ.algebraic_field(_FIELDS[i])
    q = flint.fmpq_poly([flint.fmpq(int(c.numerator), int(c.denominator)) for c in reversed(K.mod.to_list())])
    return K, q


@st.composite
def _gcd_cases(draw):
    """A field and polynomials A = G U, B = G V over it, with small integer coordinates."""
    i = draw(st.integers(0, len(_FIELDS) - 1))
    n = _field(i)[1].degree()
    elem = st.lists(st.integers(-3, 3), min_size=n, max_size=n)
    poly = st.lists(elem, min_size=1, max_size=3)
    return i, draw(poly), draw(poly), draw(poly)


@given(case=_gcd_cases())
@examples(25)
def test_modular_gcd_equals_sympys_gcd_over_an_algebraic_field(case):
    """gcd_modular (primes, CRT, rational reconstruction, exact check) == SymPy's gcd over QQ(theta)."""
    from hypothesis import assume

    from antires_sym.multi import numberfield as nf

    i, G, U, V = case
    K, q = _field(i)
    y = sympy.Symbol("y")

    theta = K.from_sympy(K.ext.as_expr())  # the primitive element, a root of K.mod = q

    def to_k(c):  # coordinates in the power basis of theta (ascending)
        return sum((K(v) * theta**j for j, v in enumerate(c)), K.zero)

    def sym(P):
        return sympy.Poly([to_k(c) for c in reversed(P)], y, domain=K)

    A, B = sym(G) * sym(U), sym(G) * sym(V)
    assume(not A.is_zero and not B.is_zero)

    def to_nf(P):  # SymPy's K elements (each in terms of K.ext, descending) -> fmpq_poly in theta, ascending
        return [flint.fmpq_poly([flint.fmpq(int(r.numerator), int(r.denominator)) for r in reversed(c.to_list())])
                for c in reversed(P.rep.to_list())]

    ref = sympy.gcd(A, B).monic()
    H = nf.gcd_modular([to_nf(A), to_nf(B)], q)
    assert len(H) - 1 == ref.degree()
    if ref.degree() == 0:
        assert H == [flint.fmpq_poly([1])]
        return
    dq = q.derivative()
    assert H[-1] == dq % q  # q' times the monic gcd
    assert H == [(c * dq) % q for c in to_nf(ref)]
    assert all(nf.divides(H, P, q) for P in (to_nf(A), to_nf(B)))


def test_modular_gcd_drops_bad_primes_and_checks_exactly():
    from antires_sym.multi import numberfield as nf

    t, one = flint.fmpq_poly([0, 1]), flint.fmpq_poly([1])
    # q = (t - 1)^2 + 7 is irreducible over QQ, and (t - 1)^2 mod 7: not squarefree, the prime is dropped
    with pytest.raises(nf._BadPrimeError):
        nf._Field(flint.fmpq_poly([8, -2, 1]), 7)
    # t^2 - 2 mod 7 = (t - 3)(t + 3): F_7[t]/(q) has zero divisors; t - 3 has no inverse
    F = nf._Field(flint.fmpq_poly([-2, 0, 1]), 7)
    with pytest.raises(nf._BadPrimeError):
        F.inverse(F.element(t - 3))
    assert F.inverse(F.element(t)) * F.element(t) % F.q == F.one
    # divides and is_zero decide exactly: y - sqrt 2 divides y^2 - 2, y - 2 does not
    q = flint.fmpq_poly([-2, 0, 1])
    A = [-2 * one, 0 * one, one]
    assert nf.divides([-t, one], A, q) and not nf.divides([-2 * one, one], A, q)
    assert nf.is_zero(t * t - 2, q) and not nf.is_zero(t * t - 3, q)
    # a denominator p divides: that prime is skipped, the gcd still comes out
    assert nf.gcd_modular([[-t / nf._prime(0), one / nf._prime(0)], A], q) == [-4 * one, 2 * t]


def test_third_coordinate_from_the_equations_when_a_projection_vanishes_on_a_fibre():
    """E_2 does not involve z: Res_y(E_1, E_2) vanishes identically above x = 1 (every z), so that projection
    cannot give z there; z comes from the equations at (1, Y) instead, with the first form (no restart)."""
    ctx = flint.fmpq_mpoly_ctx.get(("x", "y", "z"), "lex")
    x, y, z = ctx.gens()
    E = [(x - 1) * z + (x**2 - 1) + (y - x**2) * z**2, y - x**2, z - x - y]
    Q12 = E[0].resultant(E[1], "y")
    assert Q12.subs({"x": 1}).is_zero()  # the degenerate projection
    el = eliminate(E, ctx)
    assert el.form == (1, 0, 0) and el.count == 2
    assert all(c.verified for c in el.classes)  # proven by the gcd over K of the E_j at (theta, Y)
    pts = sorted(tuple(n(-c.q(0)) / d(-c.q(0)) for n, d in c.coords) for c in el.classes)
    assert pts == [(-1, 1, 0), (1, 1, 2)]

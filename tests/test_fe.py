"""Exact element matrices against hand-derived integrals, compared with ==."""

import pytest
import sympy as sp
from sympy import QQ, Rational

from antires_sym import fe
from antires_sym.errors import InputError, InvalidValueError
from antires_sym.rational import as_rational

xi = sp.Symbol("xi")


def hermite(L):
    """Hermite cubics in xi for DOF (w1, theta1, w2, theta2)."""
    return [1 - 3 * xi**2 + 2 * xi**3, L * (xi - 2 * xi**2 + xi**3),
            3 * xi**2 - 2 * xi**3, L * (xi**3 - xi**2)]


def integral_matrix(weight, L, order):
    """int_0^L weight(xi) N_i^(order) N_j^(order) dx by sympy.integrate (x = xi L)."""
    N = hermite(L)
    d = [sp.diff(n, xi, order) / L**order for n in N]
    return sp.Matrix(4, 4, lambda i, j: sp.integrate(weight * d[i] * d[j] * L, (xi, 0, 1)))


CASES = [(Rational(20000), 0, 5), (Rational(1500000), Rational(3750000), 4),
         (Rational(12750000), Rational(-3750000), 4), (Rational(7, 3), Rational(1, 5), Rational(3, 2))]


@pytest.mark.parametrize("EI1, EI2, L", CASES)
def test_beam_stiffness_is_the_integral(EI1, EI2, L):
    expected = integral_matrix(EI1 + EI2 * xi, L, 2)
    assert fe.beam_stiffness(EI1, EI2, L).to_Matrix() == expected


def test_beam_stiffness_matches_paper_table_1():
    L = sp.Symbol("L")
    EI1, EI2, Lv = 3, 5, Rational(7, 2)
    K0 = sp.Matrix([[12, 6 * L, -12, 6 * L], [6 * L, 4 * L**2, -6 * L, 2 * L**2],
                    [-12, -6 * L, 12, -6 * L], [6 * L, 2 * L**2, -6 * L, 4 * L**2]])
    K1 = sp.Matrix([[6, 2 * L, -6, 4 * L], [2 * L, L**2, -2 * L, L**2],
                    [-6, -2 * L, 6, -4 * L], [4 * L, L**2, -4 * L, 3 * L**2]])
    expected = ((EI1 * K0 + EI2 * K1) / L**3).subs(L, Lv)
    assert fe.beam_stiffness(EI1, EI2, Lv).to_Matrix() == expected


@pytest.mark.parametrize("m0, m1, L", [(Rational(296, 1000), 0, 5), (16, 0, 4), (3, Rational(2, 7), Rational(5, 3))])
def test_consistent_mass_is_the_integral(m0, m1, L):
    expected = integral_matrix(m0 + m1 * xi, L, 0)
    assert fe.beam_mass(m0, L, m1=m1).to_Matrix() == expected


def test_consistent_mass_matches_paper_table_1():
    m0, L = Rational(37, 125), 5
    expected = m0 * L * sp.Matrix([
        [Rational(13, 35), Rational(11, 210) * L, Rational(9, 70), -Rational(13, 420) * L],
        [Rational(11, 210) * L, Rational(1, 105) * L**2, Rational(13, 420) * L, -Rational(1, 140) * L**2],
        [Rational(9, 70), Rational(13, 420) * L, Rational(13, 35), -Rational(11, 210) * L],
        [-Rational(13, 420) * L, -Rational(1, 140) * L**2, -Rational(11, 210) * L, Rational(1, 105) * L**2]])
    assert fe.beam_mass("0.296", 5).to_Matrix() == expected


def test_mass_variants():
    L = 4
    full = fe.beam_mass(2, L).to_Matrix()
    no_rot = fe.beam_mass(2, L, "consistent-no-rotary").to_Matrix()
    for i in range(4):
        for j in range(4):
            assert no_rot[i, j] == (full[i, j] if i % 2 == 0 and j % 2 == 0 else 0)
    assert fe.beam_mass(2, L, "lumped").to_Matrix() == sp.diag(4, 0, 4, 0)
    # every model carries the element's total mass m0 L in rigid translation
    for model in fe.MASS_MODELS:
        M = fe.beam_mass(2, L, model).to_Matrix()
        t = sp.Matrix([1, 0, 1, 0])
        assert (t.T * M * t)[0] == 2 * L


@pytest.mark.parametrize("t, L", [((5, 0, 0), 3), ((0, 7, 0), 2), ((0, 0, 11), Rational(5, 2)),
                                  ((Rational(1, 3), -2, Rational(3, 4)), 5)])
def test_geometric_stiffness_is_the_integral(t, L):
    expected = integral_matrix(t[0] + t[1] * xi + t[2] * xi**2, L, 1)
    assert fe.geometric_stiffness(*t, L).to_Matrix() == expected


def test_centrifugal_tension_is_the_quadratic_law():
    m0, Omega, R, x1, L = Rational(37, 125), 30, 25, -15, 5
    t0, t1, t2 = fe.centrifugal_tension(m0, Omega, R, x1, L)
    T = m0 * Omega**2 * (R**2 - (x1 + xi * L) ** 2) / 2
    assert sp.expand(T) == sp.expand(t0 + t1 * xi + t2 * xi**2)
    # zero at the tip, largest at the hub
    assert fe.centrifugal_tension(m0, Omega, R, 20, 5)[0] + sum(fe.centrifugal_tension(m0, Omega, R, 20, 5)[1:]) == 0


def test_line_load_is_the_integral():
    q, L = Rational(3, 2), 5
    expected = [sp.integrate(q * n * L, (xi, 0, 1)) for n in hermite(L)]
    assert list(fe.line_load(q, L)) == expected
    assert list(fe.line_load(1, 5)) == [Rational(5, 2), Rational(25, 12), Rational(5, 2), -Rational(25, 12)]


def test_spring_and_assembly():
    k = fe.spring("1e10")
    assert k.to_Matrix() == sp.Matrix([[10**10, -10**10], [-10**10, 10**10]])
    A = fe.assemble(3, [([0, 2], k), ([2, 1], [[QQ(1), QQ(2)], [QQ(2), QQ(3)]])])
    assert A.to_Matrix() == sp.Matrix([[10**10, 0, -10**10], [0, 3, 2], [-10**10, 2, 10**10 + 1]])


def test_decimal_text_is_exact():
    assert as_rational("0.296") == QQ(37, 125)
    assert as_rational("3e7") == QQ(30000000)
    assert as_rational(0.1) == QQ(1, 10)  # the float's shortest decimal text, not its binary value
    assert fe.beam_mass(0.296, 5).to_Matrix() == fe.beam_mass("0.296", 5).to_Matrix()


@pytest.mark.parametrize("call, culprit", [
    (lambda: fe.beam_stiffness(1, 0, 0), "length"),
    (lambda: fe.beam_stiffness(1, 0, -2), "length"),
    (lambda: fe.beam_stiffness(1, -2, 1), "EI"),
    (lambda: fe.beam_mass(0, 1), "mass"),
    (lambda: fe.beam_mass("nan", 1), "m0"),
    (lambda: fe.beam_mass(1, float("inf")), "length"),
    (lambda: fe.spring(0), "spring"),
])
def test_bad_values_raise_named_errors(call, culprit):
    with pytest.raises(InvalidValueError, match=culprit):
        call()


def test_unknown_mass_model():
    with pytest.raises(InputError, match="mass model"):
        fe.beam_mass(1, 1, "diagonal")

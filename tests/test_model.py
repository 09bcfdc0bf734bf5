"""The 44-DOF helicopter model: shapes, symmetry, the element table, Omega dependence."""

import pytest
from sympy import QQ, Matrix, Rational, zeros

from antires_sym.errors import InputError, UnknownDOFError, UnknownElementError
from antires_sym.models import helicopter


def mirror():
    """Permutation-with-signs P of the mirror about the hub / DOF 33: node i <-> 12 - i, theta -> -theta."""
    P = zeros(44, 44)
    for base in (0, 22):  # rotor nodes 1..11 on DOF 1..22, fuselage nodes 1..11 on DOF 23..44
        for i in range(1, 12):
            j = 12 - i
            P[base + 2 * (j - 1), base + 2 * (i - 1)] = 1
            P[base + 2 * (j - 1) + 1, base + 2 * (i - 1) + 1] = -1
    return P


def test_shapes_and_labels(heli):
    assert heli.N == 44
    assert heli.M.shape == heli.K.shape == (44, 44) and heli.f.shape == (44, 1)
    assert heli.C is None and not heli.damped
    assert heli.labels[10] == "rotor node 6 w" and heli.labels[32] == "fuselage node 6 w"
    assert [e.number for e in heli.elements] == list(range(1, 22))


def test_symmetric_matrices(heli):
    assert heli.M == heli.M.transpose() and heli.K == heli.K.transpose()


def test_mirror_symmetry_about_dof_33(heli):
    P = mirror()
    M, K, f = heli.M.to_Matrix(), heli.K.to_Matrix(), heli.f.to_Matrix()
    assert P * M * P.T == M
    assert P * K * P.T == K
    assert P * f == f


def test_element_table(heli):
    assert heli.element(1).dofs == (1, 2, 3, 4)
    assert heli.element(10).dofs == (19, 20, 21, 22)
    assert heli.element(11).dofs == (23, 24, 25, 26)
    assert heli.element(20).dofs == (41, 42, 43, 44)
    assert heli.element(21).dofs == (11, 33) and heli.element(21).kind == "spring"
    e14 = heli.element(14)
    assert dict(e14.properties) == {"EI1": 5250000, "EI2": 3750000, "L": 4, "m0": 16}
    assert dict(heli.element(3).properties)["m0"] == Rational(37, 125)


def test_assembly_from_element_table(heli):
    """M equals the sum of the element masses; K minus the elastic parts is the rotor's geometric stiffness."""
    Msum, Ksum = zeros(44, 44), zeros(44, 44)
    for e in heli.elements:
        idx = [d - 1 for d in e.dofs]
        Me, Ke = e.mass.to_Matrix(), e.stiffness.to_Matrix()
        for a, i in enumerate(idx):
            for b, j in enumerate(idx):
                Msum[i, j] += Me[a, b]
                Ksum[i, j] += Ke[a, b]
    assert heli.M.to_Matrix() == Msum
    Kg = heli.K.to_Matrix() - Ksum
    assert Kg[22:, :] == zeros(22, 44)  # the fuselage carries no geometric stiffness
    assert Kg[:22, :22] != zeros(22, 22)


def test_geometric_stiffness_scales_with_omega_squared():
    """K(Omega) = K_elastic + Omega^2 K_g exactly: differences scale as differences of Omega^2."""
    K30, K60, K90 = (helicopter(O).K.to_Matrix() for O in (30, 60, 90))
    assert K90 - K60 == (K60 - K30) * Rational(90**2 - 60**2, 60**2 - 30**2)
    assert (K60 - K30)[22:, :] == zeros(22, 44) and K60 != K30
    assert helicopter(30).M == helicopter(60).M


def test_load_is_on_the_blades(heli):
    f = heli.f.to_Matrix()
    assert f[:22, 0] != zeros(22, 1) and f[22:, 0] == zeros(22, 1)
    assert sum(f[i, 0] for i in range(0, 22, 2)) == 50  # total force of a unit line load over 2 x 25 ft


def test_damping_option():
    s = helicopter(damping=True)
    assert s.damped and s.C == s.C.transpose()
    C = s.C.to_Matrix()
    assert C[22:, :] == zeros(22, 44)
    # c(r) = rho a c Omega r / 2 integrated over the blades: total = rho a c Omega R^2 / 2
    t = Matrix([1 if i % 2 == 0 else 0 for i in range(44)])
    rho, a, c, Om, R = Rational(2377, 10**6), Rational(573, 100), Rational(7, 4), 30, 25
    assert (t.T * C * t)[0] == rho * a * c * Om * R**2 / 2
    assert helicopter(40, damping=True).C.to_Matrix() == C * Rational(40, 30)


def test_errors(heli):
    with pytest.raises(UnknownElementError, match="element 99"):
        heli.element(99)
    with pytest.raises(UnknownDOFError, match="DOF 45"):
        heli.dof_index(45)
    with pytest.raises(UnknownDOFError, match="DOF 0"):
        heli.dof_index(0)
    with pytest.raises(InputError, match="property"):
        heli.modification_matrix((12,), "density")
    with pytest.raises(InputError, match="at least one"):
        heli.modification_matrix((), "stiffness")
    with pytest.raises(InputError, match="twice"):
        heli.modification_matrix((12, 12), "stiffness")
    with pytest.raises(InputError, match="no mass"):
        heli.modification_matrix((21,), "mass")


def test_structure_validates():
    s = helicopter()
    from dataclasses import replace
    with pytest.raises(InputError, match="symmetric"):
        replace(s, K=s.K + s.K.eye(44, QQ).extract(list(range(44)), list(range(1, 44)) + [0]))
    with pytest.raises(InputError, match="shape"):
        replace(s, M=s.M.extract(list(range(43)), list(range(43))))


def test_with_scaled_and_copies(heli):
    s2 = heli.with_scaled((12, 19), "stiffness", "-0.5")
    assert s2.K != heli.K and s2.M == heli.M and heli.K == helicopter().K  # original untouched
    D = s2.K.to_Matrix() - heli.K.to_Matrix()
    Ke = heli.element(12).stiffness.to_Matrix()
    assert D[24:28, 24:28] == -Ke / 2
    assert heli.with_load([0] * 43 + [1]).f.to_Matrix()[43, 0] == 1

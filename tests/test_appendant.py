"""Method 2 (appendant.py): boundary impedance, coupling, coupled natural frequencies.

Every exact result is checked against an independent route with ``==``: the
host and its appendants scattered into one impedance here in the test (not by
``assemble_coupled``) and solved directly.
"""

import numpy as np
import pytest
from sympy import QQ, QQ_I, Matrix
from sympy.polys.matrices import DomainMatrix

from antires_sym import fe
from antires_sym.errors import (
    InputError,
    InvalidValueError,
    ResonanceError,
    UnknownDOFError,
)
from antires_sym.impedance import Receptance, impedance, solve
from antires_sym.methods.appendant import (
    Appendant,
    absorber,
    assemble_coupled,
    beam,
    beam_length,
    boundary_impedance,
    characteristic_polynomial,
    combine,
    couple,
    natural_frequencies,
    point_mass,
    spring,
)
from antires_sym.methods.modification import Modification
from antires_sym.model import Element, Structure
from antires_sym.models import helicopter

W = 60


def direct(structure, designs, w):
    """Scatter host Z and every appendant's Y into one matrix and solve it (no Method 2)."""
    N = structure.N
    total = N + sum(len(a.interior) for a in designs)
    Z = impedance(structure, w)
    K = Z.domain
    for a in designs:
        K = K.unify(a.impedance(w).domain)
    rows = [[K.zero] * total for _ in range(total)]
    for i, row in enumerate(Z.convert_to(K).to_list()):
        rows[i][:N] = row
    off = N
    for a in designs:
        g = dict((loc, h - 1) for loc, h in a.boundary)
        for loc in a.interior:
            g[loc] = off
            off += 1
        Y = a.impedance(w).convert_to(K).to_list()
        for r in range(a.n):
            for c in range(a.n):
                rows[g[r + 1]][g[c + 1]] += Y[r][c]
    f = structure.f.convert_to(K).to_list() + [[K.zero]] * (total - N)
    X = solve(DomainMatrix(rows, (total, total), K), DomainMatrix(f, (total, 1), K))
    return [r[0] for r in X.to_list()], DomainMatrix(rows, (total, total), K)


@pytest.mark.parametrize("model", fe.MASS_MODELS)
def test_beam_coupling_equals_direct_solve(heli, host, model):
    b = beam(heli, (29, 30), (37, 38), 4, "3e7", "0.5", model)
    r = couple(host, [b])
    x, Ztot = direct(heli, [b], W)
    assert r.full() == x
    assert r.boundary == (29, 30, 37, 38)
    assert [r.x[d - 1] for d in r.boundary] == r.x_B
    assert len(r.interior) == 1 and len(r.interior[0]) == 6
    # Eq. 34 from the Schur pieces equals the bordered solve's interior
    YII, YIB, _, _ = b.partition(W)
    xB = DomainMatrix([[v] for v in r.x_B], (4, 1), QQ)
    assert [v[0] for v in (-(solve(YII, YIB) * xB)).to_list()] == r.interior[0]
    # det(Z_coupled) = det(Z) det(bordered) = det(Z) det(I + R H) det(Y_II)
    assert Ztot.det() == host.Z.det() * r.determinant
    assert r.determinant == r.characteristic() * YII.det()


def test_host_is_solved_once(heli):
    rc = Receptance(heli, W)
    couple(rc, [beam(heli, (29, 30), (37, 38), 4, "3e7", "0.5")])
    n = rc.solves
    assert n == 5  # R f and the 4 boundary columns
    for EI, m in (("1e7", "0.2"), ("5e8", "3")):
        couple(rc, [beam(heli, (29, 30), (37, 38), 2, EI, m, "lumped")])
    couple(rc, [absorber(29, 1000, 1), spring(30, "1e5", 38)])
    assert rc.solves == n


def test_schur_complement_against_sympy_inverse(heli):
    b = beam(heli, (29, 30), (37, 38), 3, "3e7", "0.5")
    Y = b.impedance(W).to_Matrix()
    I = [k - 1 for k in b.interior]
    B = [a - 1 for a, _ in b.boundary]
    H = Y.extract(B, B) - Y.extract(B, I) * Y.extract(I, I).inv() * Y.extract(I, B)
    assert boundary_impedance(b, W).to_Matrix() == H
    # n = 1: no interior, H_BB = Y_BB
    b1 = beam(heli, (29, 30), (37, 38), 1, "3e7", "0.5")
    assert b1.interior == () and boundary_impedance(b1, W) == b1.impedance(W)


def test_combine_adds_expanded_impedances(heli, host):
    """Eq. 23: H over the union of boundary DOF is the sum of the zero-padded H_BB."""
    b = beam(heli, (29, 30), (37, 38), 2, "3e7", "0.5")
    a = absorber(33, 2000, 1)
    sp = spring(29, "1e6", 33)
    B, H = combine([b, (a, 2), sp], W)
    assert B == (29, 30, 33, 37, 38)
    pos = {h: i for i, h in enumerate(B)}
    expect = Matrix.zeros(5, 5)
    for app in (b, a.scaled(2), sp):
        Hi = boundary_impedance(app, W).to_Matrix()
        idx = [pos[h] for h in app.host_dofs]
        for r, i in enumerate(idx):
            for c, j in enumerate(idx):
                expect[i, j] += Hi[r, c]
    assert H.to_Matrix() == expect
    r = couple(host, [b, (a, 2), sp, point_mass(41, 3)])
    x, _ = direct(heli, [b, a.scaled(2), sp, point_mass(41, 3)], W)
    assert r.full() == x


def test_scale_is_a_design():
    a = absorber(1, 5, 2).scaled("1.5")
    assert a.M[0, 0].element == QQ(3) and a.K[0, 0].element == QQ(15, 2)
    assert dict(a.properties) == {"k": QQ(15, 2), "m": QQ(3)}


def _one_dof_host(k, m, f=1):
    K = DomainMatrix([[QQ(k)]], (1, 1), QQ)
    M = DomainMatrix([[QQ(m)]], (1, 1), QQ)
    return Structure(M=M, K=K, f=DomainMatrix([[QQ(f)]], (1, 1), QQ), name="1-DOF host")


@pytest.mark.parametrize("k_a, m_a", [(3600, 1), (7200, 2), (36, "0.01")])
def test_tuned_absorber_is_antiresonant(heli, host, k_a, m_a):
    """Textbook: an undamped absorber with k_a/m_a = w^2 makes its host DOF antiresonant."""
    a = absorber(33, k_a, m_a)
    r = couple(host, [a])
    assert r.x[32] == 0
    assert r.full() == direct(heli, [a], W)[0]
    # the absorber mass then moves so that its spring force cancels the host's
    with pytest.raises(ResonanceError, match="Y_II of absorber on DOF 33"):
        boundary_impedance(a, W)


@pytest.mark.parametrize("k_a", [3599, 3601, 1000, 10**6])
def test_detuned_absorber_is_not_antiresonant(heli, host, k_a):
    a = absorber(33, k_a, 1)
    r = couple(host, [a])
    assert r.x[32] != 0
    assert r.full() == direct(heli, [a], W)[0]


def test_absorber_two_dof_closed_form():
    """Host m x'' + k x = f with an absorber: x = (k_a - w^2 m_a) f / det."""
    k, m, ka, ma, w = 5, 1, 2, QQ(1, 2), 1
    r = couple(Receptance(_one_dof_host(k, m), w), [absorber(1, ka, ma)])
    det = (k + ka - w**2 * m) * (ka - w**2 * ma) - ka**2
    assert r.x == [(ka - w**2 * ma) / det]
    assert r.interior == ([QQ(ka) / det],)


def test_alpha_tunes_detuned_absorber():
    """Method 1 on the absorber's spring: the root is linear, k_a (1 + alpha) = m_a w^2."""
    k, m, ka, ma, w = QQ(5), QQ(1), QQ(3), QQ(1, 2), QQ(2)
    ks = fe.spring(ka)
    zero = fe.assemble(2, [])
    s = Structure(
        M=DomainMatrix([[m, QQ(0)], [QQ(0), ma]], (2, 2), QQ),
        K=DomainMatrix([[k + ka, -ka], [-ka, ka]], (2, 2), QQ),
        f=DomainMatrix([[QQ(1)], [QQ(0)]], (2, 1), QQ),
        elements=(Element(1, (1, 2), ks, zero, (("k", ka),), "spring"),),
        name="host + absorber")
    resp = Modification((1,), "stiffness").response(s, w)
    dr = resp[1]
    assert dr.numerator.degree() == 1
    (root,) = dr.roots(dps=10)
    assert root.root.exact == ma * w**2 / ka - 1
    assert root.cls == "antiresonance"
    assert resp.at(root.root.exact)[0] == 0


def test_damped_coupling_equals_direct_solve(heli):
    damped = helicopter(damping=True)
    a = absorber(33, 3600, 1, c="2.5")
    rc = Receptance(damped, W)
    r = couple(rc, [a, spring(29, "1e5")])
    x, _ = direct(damped, [a, spring(29, "1e5")], W)
    assert rc.Z.domain == QQ_I
    assert r.full() == x
    assert r.x[32] != 0  # damping spoils the exact antiresonance


def test_float_path_agrees(heli, host):
    b = beam(heli, (29, 30), (37, 38), 4, "3e7", "0.5")
    r = couple(host, [b])
    S = assemble_coupled(heli, [b])
    Z = np.array(S.K.to_Matrix(), dtype=float) - W**2 * np.array(S.M.to_Matrix(), dtype=float)
    xf = np.linalg.solve(Z, np.array(S.f.to_Matrix(), dtype=float)[:, 0])
    exact = np.array([float(v) for v in r.full()])
    # Z has a 1e10 spring next to O(1e3) entries (cond ~ 1e17 by scaling alone);
    # the solution is still accurate to ~1e-8 relative to its largest entry
    assert np.max(np.abs(xf - exact)) <= 1e-7 * np.max(np.abs(exact))


def test_assemble_coupled_labels_and_order(heli):
    b = beam(heli, (29, 30), (37, 38), 4, "3e7", "0.5")
    S = assemble_coupled(heli, [b, absorber(33, 10, 1)])
    assert S.N == 44 + 6 + 1
    assert S.labels[44] == "beam 29,30:37,38: beam node 1 w"
    assert S.labels[-1].startswith("absorber on DOF 33")


# -- natural frequencies ------------------------------------------------------------

def test_characteristic_polynomial_two_dof():
    """k, m host with k_a, m_a absorber: det(K - lam M) = m m_a lam^2 - ... exactly."""
    k, m, ka, ma = QQ(5), QQ(1), QQ(2), QQ(1, 2)
    P = characteristic_polynomial(_one_dof_host(k, m), [absorber(1, ka, ma)])
    # det = (k + ka - lam m)(ka - lam ma) - ka^2, monic after dividing by m ma
    lam = P.gen
    expect = ((k + ka - lam * m) * (ka - lam * ma) - ka**2) / (m * ma)
    assert P.as_expr().expand() == expect.expand()
    nf = natural_frequencies(_one_dof_host(k, m), [absorber(1, ka, ma)], dps=20)
    assert len(nf) == 2 and nf[0].omega < nf[1].omega


@pytest.mark.parametrize("model", fe.MASS_MODELS)
def test_coupled_polynomial_matches_det_I_plus_RH(heli, model):
    """det(I + R H) det(Z) det(Y_II) = c P(w^2), the same c at every w (Eqs. 35, 33)."""
    b = beam(heli, (29, 30), (37, 38), 4, "3e7", "0.5", model)
    P = characteristic_polynomial(heli, [b])
    assert P.degree() == (44 + 6 if model == "consistent" else 44 + 3)
    ratios = []
    for w in (QQ(60), QQ(7, 3), QQ(101)):
        r = couple(Receptance(heli, w), [b])
        YII = b.partition(w)[0]
        val = r.characteristic() * impedance(heli, w).det() * YII.det()
        ratios.append(val / P.eval(w * w))
    assert ratios[0] == ratios[1] == ratios[2] != 0


def test_coupled_natural_frequencies(heli):
    b = beam(heli, (29, 30), (37, 38), 4, "3e7", "0.5", "lumped")
    nf = natural_frequencies(heli, [b], dps=15)
    host_nf = natural_frequencies(heli, dps=15)
    assert [f.omega for f in nf] == sorted(f.omega for f in nf)
    assert nf[0].rigid and nf[0].multiplicity == 2 and host_nf[0].multiplicity == 2
    assert all(float(f.hz) == pytest.approx(float(f.omega) / (2 * np.pi)) for f in nf)
    # float eigenvalues of the condensed pencil agree
    S = assemble_coupled(heli, [b])
    Mf, Kf = (np.array(A.to_Matrix(), dtype=float) for A in (S.M, S.K))
    keep = np.where(np.any(Mf != 0, axis=1))[0]
    drop = np.where(~np.any(Mf != 0, axis=1))[0]
    Kc = Kf[np.ix_(keep, keep)] - Kf[np.ix_(keep, drop)] @ np.linalg.solve(Kf[np.ix_(drop, drop)],
                                                                           Kf[np.ix_(drop, keep)])
    ev = np.sort(np.linalg.eigvals(np.linalg.solve(Mf[np.ix_(keep, keep)], Kc)).real)
    exact = [float(f.lam.value) for f in nf for _ in range(f.multiplicity)]
    assert np.allclose(ev[2:12], exact[2:12], rtol=1e-6)


# -- errors --------------------------------------------------------------------------

@pytest.mark.parametrize("ends, err, match", [
    (((29, 30), (37, 45)), UnknownDOFError, "DOF 45"),
    (((30, 31), (37, 38)), InputError, "30,31 is not a host node"),
    (((29, 31), (37, 38)), InputError, "29,31 is not a host node"),
    (((30, 29), (37, 38)), InputError, "30,29 is not a host node"),
    (((29, 30), (29, 30)), InputError, "no length"),
    (((1, 2), (29, 30)), InputError, "not on one beam line"),
    (((29,), (37, 38)), InputError, "pair"),
])
def test_bad_beam_ends(heli, ends, err, match):
    with pytest.raises(err, match=match):
        beam(heli, *ends, 4, "3e7", "0.5")


def test_beam_length_from_element_table(heli):
    assert beam_length(heli, (29, 30), (37, 38)) == (16, (29, 30), (37, 38))
    assert beam_length(heli, (23, 24), (45 - 2, 44))[0] == 40
    assert beam_length(heli, (1, 2), (11, 12))[0] == 25


@pytest.mark.parametrize("kw, err, match", [
    (dict(n_elements=0), InvalidValueError, ">= 1"),
    (dict(n_elements=2.0), InvalidValueError, ">= 1"),
    (dict(EI="0"), InvalidValueError, "EI"),
    (dict(EI="-3e7"), InvalidValueError, "EI"),
    (dict(mass="0"), InvalidValueError, "mass"),
    (dict(mass_model="rigid"), InputError, "mass model"),
])
def test_bad_beam_values(heli, kw, err, match):
    args = dict(n_elements=4, EI="3e7", mass="0.5")
    args.update(kw)
    with pytest.raises(err, match=match):
        beam(heli, (29, 30), (37, 38), **args)


def test_unknown_host_dof(host):
    with pytest.raises(UnknownDOFError, match="DOF 45"):
        couple(host, [absorber(45, 10, 1)])
    with pytest.raises(UnknownDOFError, match="DOF 0"):
        couple(host, [spring(0, 10)])


def test_coupled_impedance_singular(host):
    """A spring to ground k = -1/R_dd makes 1 + k R_dd = 0: the coupled structure resonates."""
    Rdd = host.columns([31]).to_list()[30][0]
    assert Rdd < 0
    with pytest.raises(ResonanceError, match="coupled impedance"):
        couple(host, [spring(31, -1 / Rdd)])
    couple(host, [spring(31, -2 / Rdd)])  # any other stiffness is fine


def test_bad_appendants():
    M = DomainMatrix([[QQ(1)]], (1, 1), QQ)
    with pytest.raises(InputError, match="no boundary"):
        Appendant(M, M, ())
    with pytest.raises(UnknownDOFError, match="boundary DOF 2"):
        Appendant(M, M, ((2, 5),))
    with pytest.raises(InputError, match="not symmetric"):
        A = DomainMatrix([[QQ(1), QQ(2)], [QQ(0), QQ(1)]], (2, 2), QQ)
        Appendant(A, A, ((1, 5),))
    with pytest.raises(InvalidValueError):
        absorber(3, 0, 1)
    with pytest.raises(InvalidValueError):
        point_mass(3, "-1")
    with pytest.raises(InputError, match="Receptance"):
        couple(None, [point_mass(3, 1)])
    with pytest.raises(InputError, match="no appendant"):
        combine([], 60)


def test_natural_frequencies_carry_enclosures():
    """w = sqrt(lambda) has its own rigorous ball, containing the reported value."""
    import flint
    import mpmath

    from antires_sym.methods.appendant import natural_frequencies
    from antires_sym.models import helicopter

    nfs = natural_frequencies(helicopter(), dps=20)
    assert nfs[0].rigid and nfs[0].omega_enclosure.contains(0)
    for nf in nfs[1:6]:
        assert nf.omega_enclosure.rad() < flint.arb(10) ** -15 * nf.omega_enclosure.mid()
        # the 20-digit value and the ball's midpoint agree far below float resolution
        assert abs(float(nf.omega_enclosure.mid()) - float(nf.omega)) <= 1e-15 * float(nf.omega)
        with mpmath.workdps(20):
            assert abs(nf.hz - nf.omega / (2 * mpmath.pi)) < 1e-15

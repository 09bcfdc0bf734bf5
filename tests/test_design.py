"""Method 3 (design.py): x(beta) = g(beta)/Delta(beta) against the assembled direct solve.

The check of record solves the assembled host + beta-scaled appendant system
Z_tot(beta) = Z_host + beta Y (scattered here in the test, 50 x 50) over the
field QQ(beta) and compares every coordinate with g_k/Delta as elements of
QQ(beta) with ``==``: equal as rational functions, not only at sample points.
"""

import mpmath
import numpy as np
import pytest
from sympy import QQ
from sympy.polys.matrices import DomainMatrix

from antires_sym import fe
from antires_sym.errors import InputError, NoSolutionError, NotSupportedError, UnknownDOFError
from antires_sym.impedance import Receptance, impedance, solve
from antires_sym.methods.appendant import absorber, assemble_coupled, beam, boundary_impedance, point_mass, spring
from antires_sym.methods.design import Design, beta, design_appendant, reduction
from antires_sym.models import helicopter
from antires_sym.rational import as_rational
from antires_sym.response import RationalResponse

W = 60


def scattered(structure, a, w, fixed=()):
    """(Z_host + scattered fixed Y, scattered Y of ``a``): the assembled pencil, by hand."""
    designs = (a,) + tuple(fixed)
    N = structure.N
    total = N + sum(len(d.interior) for d in designs)
    Z0 = [[QQ(0)] * total for _ in range(total)]
    Y1 = [[QQ(0)] * total for _ in range(total)]
    for i, row in enumerate(impedance(structure, w).to_list()):
        Z0[i][:N] = row
    off = N
    for n, d in enumerate(designs):
        g = {loc: h - 1 for loc, h in d.boundary}
        for loc in d.interior:
            g[loc] = off
            off += 1
        Y = d.impedance(w).to_list()
        target = Y1 if n == 0 else Z0
        for r in range(d.n):
            for c in range(d.n):
                target[g[r + 1]][g[c + 1]] += Y[r][c]
    return DomainMatrix(Z0, (total, total), QQ), DomainMatrix(Y1, (total, total), QQ)


def symbolic_direct(structure, a, w, fixed=()):
    Z0, Y1 = scattered(structure, a, w, fixed)
    K = QQ.frac_field(beta)
    Zb = Z0.convert_to(K) + Y1.convert_to(K) * K.from_sympy(beta)
    f = structure.f.to_list() + [[QQ(0)]] * (Z0.shape[0] - structure.N)
    X = Zb.lu_solve(DomainMatrix(f, (Z0.shape[0], 1), QQ).convert_to(K))
    return K, [row[0] for row in X.to_list()]


@pytest.mark.parametrize("model", fe.MASS_MODELS)
def test_method3_equals_symbolic_direct_solve(heli, host, model):
    b = beam(heli, (29, 30), (37, 38), 4, "3e7", "1", model)
    resp = Design(b).response(heli, W, receptance=host)
    assert isinstance(resp, RationalResponse)
    assert resp.param == beta and resp.lower == 0
    assert resp.rank == 4 and resp.formal_degree == 4 and resp.N == 50
    K, X = symbolic_direct(heli, b, W)
    D = K.from_sympy(resp.Delta.as_expr())
    assert [K.from_sympy(g.as_expr()) / D for g in resp.g] == X


def test_delta_is_the_coupled_determinant(heli, host):
    """det Z_tot(beta) = det Z . det(beta Y_II) . Delta(beta), Delta(0) = 1 (Eqs. 33, 35, 39)."""
    b = beam(heli, (29, 30), (37, 38), 4, "3e7", "1")
    resp = Design(b).response(heli, W, receptance=host)
    Z0, Y1 = scattered(heli, b, W)
    detZ, detYII = host.Z.det(), b.partition(W)[0].det()
    assert resp.Delta.eval(0) == 1
    for bv in (QQ(1), QQ(7, 8), QQ(9)):
        assert (Z0 + Y1 * bv).det() == detZ * bv**6 * detYII * resp.Delta.eval(bv)


def test_method3_with_fixed_appendant(heli, host):
    b = beam(heli, (29, 30), (37, 38), 2, "3e7", "1")
    fixed = (absorber(33, 2000, 1), (spring(29, "1e5", 41), 2))
    resp = Design(b, fixed).response(heli, W, receptance=host)
    assert resp.N == 44 + 2 + 1
    K, X = symbolic_direct(heli, b, W, (fixed[0], spring(29, "1e5", 41).scaled(2)))
    D = K.from_sympy(resp.Delta.as_expr())
    assert [K.from_sympy(g.as_expr()) / D for g in resp.g] == X


def test_host_reused_across_designs(heli):
    rc = Receptance(heli, W)
    Design(beam(heli, (29, 30), (37, 38), 4, "3e7", "1")).response(heli, W, receptance=rc)
    n = rc.solves
    for model in fe.MASS_MODELS:
        Design(beam(heli, (29, 30), (37, 38), 3, "1e8", "2", model)).response(heli, W, receptance=rc)
    assert rc.solves == n == 5


def test_fig7_root_and_design(heli, host):
    b = beam(heli, (29, 30), (37, 38), 4, "3e7", "1")
    a = design_appendant(heli, b, 33, W, dps=40, receptance=host)
    best = a.best()
    assert best.cls == "antiresonance" and best.root.is_real and best.value > 0
    # x_33 vanishes there to the working precision, and the design is beta EI, beta m0
    y = a.full.evaluate(best.value, 60)
    assert abs(y[32]) < mpmath.mpf(10) ** -30 * max(abs(v) for v in y[:44])
    (_, designed), = [d for d in a.designs if d[0] is best]
    assert [n for n, _, _ in designed] == ["EI", "m0"]
    with mpmath.workdps(60):  # designed values are rounded to the 40 digits asked for
        assert abs(designed[0][2] / (best.value * 30000000) - 1) < mpmath.mpf(10) ** -39
        assert abs(designed[1][2] / best.value - 1) < mpmath.mpf(10) ** -39
    # the roots shared with Delta are classified "cancelled", never antiresonances
    assert any(r.cls == "cancelled" for r in a.roots)
    assert all(r.value > 0 for r in a.realizable)


def test_exact_design_at_rational_beta(heli):
    d = Design(beam(heli, (29, 30), (37, 38), 4, "3e7", "1"))
    assert d.designed_values(QQ(7, 8)) == [("EI", QQ(30000000), QQ(26250000)), ("m0", QQ(1), QQ(7, 8))]


def test_float_path_agrees(heli, host):
    b = beam(heli, (29, 30), (37, 38), 4, "3e7", "1", "lumped")
    d = Design(b)
    exact = d.response(heli, W, receptance=host)
    fl = d.response_float(heli, W)
    assert fl.degree == exact.degree == 4
    for bv in (0.5, 0.87, 3.0):
        ye = np.array([float(v) for v in exact.evaluate(bv, 30)[:44]])
        yf = fl.at(bv)
        # float receptance of a Z with cond ~ 1e17 (1e10 spring): ~1e-8 relative
        assert np.max(np.abs(yf - ye)) <= 1e-6 * np.max(np.abs(ye))
    roots = fl.roots(33)
    target = float(design_appendant(heli, b, 33, W, dps=15, receptance=host).best().value)
    assert np.min(np.abs(roots - target)) <= 1e-5 * target


def test_absorber_beta_has_rank_one(heli, host):
    """An absorber's H_BB is 1 x 1: Delta has degree 1; its own DOF has no root in beta
    (beta scales k and m together: the tuning k/m, and so g_33 = x0_33, cannot change)."""
    a = absorber(33, 2000, 1)
    resp = Design(a).response(heli, W, receptance=host)
    assert resp.rank == 1 and resp.degree == 1
    assert resp[33].numerator.degree() == 0
    with pytest.raises(NoSolutionError):
        design_appendant(heli, a, 33, W, receptance=host).best()


def test_reduction_report_exact(heli, host):
    from antires_sym.methods.appendant import couple

    r = couple(host, [beam(heli, (29, 30), (37, 38), 4, "3e7", "0.5")])
    rep = reduction(r.x0, r.x, labels=heli.labels)
    assert [x.dof for x in rep] == list(range(23, 45))
    by = {x.dof: x for x in rep}
    assert by[34].status == "both zero" and by[34].percent is None
    assert r.x0[33] == 0 and r.x[33] == 0  # exact symmetry about DOF 33
    assert by[33].status == "increased" and by[33].increased and by[33].percent < 0
    x = by[23]
    assert x.percent == 100 * (1 - abs(x.modified) / abs(x.original))
    assert isinstance(x.percent, type(QQ(1)))
    with pytest.raises(UnknownDOFError):
        reduction(r.x0, r.x, (45,))


def test_reduction_complex():
    from sympy import QQ_I

    rep = reduction([QQ_I(3, 4)], [QQ_I(0, 1)], (1,))
    assert float(rep[0].percent) == pytest.approx(80)


def test_method3_errors(heli, host):
    with pytest.raises(NotSupportedError):
        Design(absorber(33, 10, 1, c=1)).response(heli, W)
    # a damped host gives complex g_k (for damped.minimize_amplitude); design_appendant's roots need real ones
    assert type(Design(point_mass(33, 1)).response(helicopter(damping=True), W)).__name__ == "ComplexRationalResponse"
    with pytest.raises(NotSupportedError, match="minimize_amplitude"):
        design_appendant(helicopter(damping=True), point_mass(33, 1), 33, W)
    with pytest.raises(UnknownDOFError, match="DOF 99"):
        Design(point_mass(99, 1)).response(heli, W, receptance=host)
    with pytest.raises(InputError):
        Design("beam")
    with pytest.raises(UnknownDOFError):
        design_appendant(heli, point_mass(33, 1), 51, W, receptance=host)
    # a tuned absorber (Y_II singular at W for every beta) is no error: it holds DOF 33 at rest
    assert Design(absorber(33, 3600, 1)).response(heli, W, receptance=host)[33].identically_zero


def test_scaled_boundary_impedance_is_linear(heli):
    b = beam(heli, (29, 30), (37, 38), 4, "3e7", "1")
    assert boundary_impedance(b.scaled("0.876"), W) == boundary_impedance(b, W) * QQ(876, 1000)
    S = assemble_coupled(heli, [b.scaled(2)])
    assert S.N == 50


def test_designed_appendant_by_direct_solve(heli, host):
    """The designed beam (beta at 30 certified digits, an exact rational) attached and
    solved directly: x_33 is zero to ~30 digits relative to the response."""
    b = beam(heli, (29, 30), (37, 38), 4, "3e7", "1")
    d = Design(b)
    a = design_appendant(heli, b, 33, W, dps=30, receptance=host)
    designed = d.designed(a.best())
    EI = designed.value("EI")
    assert EI / 30000000 == designed.value("m0") == as_rational(a.best().text)
    S = assemble_coupled(heli, [designed])
    x = [r[0] for r in solve(impedance(S, W), S.f).to_list()]
    scale = max(abs(v) for v in x[22:44])
    assert x[32] != 0 and abs(x[32]) < QQ(1, 10**26) * scale
    assert d.designed(QQ(1, 2)).value("m0") == QQ(1, 2)

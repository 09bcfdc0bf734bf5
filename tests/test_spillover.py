"""The spill-over guard: certified natural frequencies of modified structures and the margins to targets.

The independent route is the exact one of :mod:`antires_sym.methods.appendant`: the
characteristic polynomial of the assembled modified structure (exact over QQ,
massless DOF condensed exactly), its real roots certified by Arb.  At a
rational design the exact natural frequencies must lie in the guard's balls,
mode for mode; at an algebraic design (a certified root) the exact ones at the
root's decimal text (within the root's radius, so inside the guard's balls of
the design) must too.
"""

import flint
import pytest
from hypothesis import given
from strategies import appendants, examples, modifications, structures
from sympy import QQ

from antires_sym.errors import InputError, InvalidValueError, NotSupportedError
from antires_sym.methods.appendant import absorber, assemble_coupled, beam, natural_frequencies, point_mass
from antires_sym.methods.design import Design, design_appendant
from antires_sym.methods.modification import Modification, antiresonance
from antires_sym.models import helicopter
from antires_sym.models.chain import beam_chain
from antires_sym.roots import isolate
from antires_sym.spillover import REJECTED, Guard, Margin, Spillover, float_margins, margins


def exact_omegas(structure, appendants=()):
    """Every natural frequency (rad/s, multiplicity counted) of the structure, exact route, as arb balls."""
    out = []
    for nf in natural_frequencies(structure, appendants, dps=25):
        out.extend([nf.omega_enclosure] * nf.multiplicity)
    return out


def assert_modes_contain(sp, omegas):
    """The guard's mode k encloses the k-th exact natural frequency, for every mode."""
    assert len(sp.modes) == len(omegas)
    for mode, exact in zip(sp.modes, omegas):
        assert mode.omega.overlaps(exact), (mode.mode, mode.omega, exact)
        # the guard's balls are tight: relative radius well below the 1e-6 a margin in % needs
        if float(exact.mid()) > 1:
            assert float(mode.omega.rad()) < 1e-8 * float(exact.mid())


@pytest.fixture(scope="module")
def guard(heli):
    return Guard(heli)


def test_method1_rational_design_matches_the_exact_spectrum(heli, guard):
    sp = guard.margins([Modification((12, 19))], ["-0.76"], [60, 120])
    assert sp.certified
    assert_modes_contain(sp, exact_omegas(heli.with_scaled((12, 19), "stiffness", "-0.76")))
    m60, m120 = sp.margins
    assert (m60.below.mode, m60.above.mode) == (6, 7)
    assert m60.below.omega < 60 < m60.above.omega and m120.below.omega < 120 < m120.above.omega
    # the least margin is that of the nearer neighbour, enclosed
    for m in sp.margins:
        assert m.percent.overlaps(abs(m.nearest.margin))


def test_method1_mass_group(heli, guard):
    sp = guard.margins([Modification((14,), "mass")], ["1/2"], [60])
    assert_modes_contain(sp, exact_omegas(heli.with_scaled((14,), "mass", "1/2")))


def test_algebraic_design_from_a_certified_root(heli, guard):
    mod = Modification((12, 19))
    best = antiresonance(heli, mod, 31, w=60, dps=30).best()
    sp = guard.margins([mod], [best], [60])
    # the exact spectrum at the root's 30-digit text, which lies within the root's ball
    assert_modes_contain(sp, exact_omegas(heli.with_scaled((12, 19), "stiffness", best.text)))
    assert sp.margins[0].nearest is sp.margins[0].above  # 65.085 rad/s, 8.5 % above 60


def test_method3_appendant_adds_its_interior_modes(heli, guard):
    b = beam(heli, (29, 30), (37, 38), 4, "3e7", 1)
    a = design_appendant(heli, b, 33, 60, dps=20)
    sp = guard.margins([Design(b)], [a.best()], [60])
    assert guard.pencil([Design(b)]).N == heli.N + 6
    exact = exact_omegas(heli, [b.scaled(a.best().text)])
    assert_modes_contain(sp, exact)


def test_two_groups_mixed_kinds(heli, guard):
    b = point_mass(33, 2)
    sp = guard.margins([Modification((12, 19)), b], ["-1/2", "3/2"], [60])
    s = heli.with_scaled((12, 19), "stiffness", "-1/2")
    assert_modes_contain(sp, exact_omegas(s, [b.scaled("3/2")]))


def test_fixed_appendants_of_a_design_are_part_of_the_host(heli, guard):
    fixed = absorber(23, 3000, 1)
    d = Design(point_mass(33, 1), fixed=(fixed,))
    sp = guard.margins([d], [2], [60])
    assert_modes_contain(sp, exact_omegas(heli, [point_mass(33, 2), fixed]))


def test_massless_dof_modes_without_mass_are_left_out():
    # lumped mass: every rotation is massless; the exact route condenses them, the guard's pencil
    # has theta = 0 there (an infinite lambda) and keeps only the modes with mass
    s = beam_chain(6, mass_model="lumped")
    sp = margins(s, [Modification((2, 3))], ["1/3"], [30])
    assert_modes_contain(sp, exact_omegas(s.with_scaled((2, 3), "stiffness", "1/3")))
    assert len(sp.modes) == 6 < s.N


@given(st_data=structures(min_n=2, max_n=4).flatmap(
    lambda s: modifications(s).flatmap(lambda m: appendants(s).map(lambda a: (s, m, a)))))
@examples(15)
def test_random_structures_against_the_exact_spectrum(st_data):
    s, mod, app = st_data
    sp = margins(s, [mod, app], ["1/2", "2"], [1])
    scaled = s.with_scaled(mod.elements, mod.property, "1/2")
    omegas = exact_omegas(scaled, [app.scaled(2)])
    assert len(sp.modes) == len(omegas)
    for mode, exact in zip(sp.modes, omegas):
        assert mode.omega.overlaps(exact)


def test_band_rejects_and_accepts(heli, guard):
    mod = Modification((12, 19))
    best = antiresonance(heli, mod, 31, w=60, dps=20).best()
    near = guard.margins([mod], [best], [60], band=10)   # 65.085 rad/s is 8.5 % above 60
    far = guard.margins([mod], [best], [60], band=5)
    assert near.rejected and near.reason == REJECTED
    assert not far.rejected and far.reason == ""
    assert near.margins[0].within(10) is True and far.margins[0].within(5) is False
    assert near.worst is near.margins[0]


def test_undecided_band_edge_is_rejected_conservatively():
    ball = flint.arb(5, "1e-3")
    m = Margin(QQ(60), None, None, ball)
    assert m.within(5) is None
    sp = Spillover(("x",), (m,), QQ(5), certified=True, undecided=True)
    assert sp.rejected and "undecided" in sp.reason


def test_float_fast_path_agrees_and_is_labelled(heli, guard):
    mod = Modification((12, 19))
    cert = guard.margins([mod], ["-0.76"], [60, 120])
    fl = guard.float_margins([mod], [-0.76], [60, 120])
    assert not fl.certified and not fl.modes[0].certified
    assert len(fl.modes) == len(cert.modes)
    tau = (60**2 + 120**2) / 2
    for a, b in zip(fl.modes, cert.modes):
        # LAPACK's generalized eigensolver on M x = theta (K + tau M) x: absolute error in theta
        # ~ n eps ||theta|| = n eps / tau, so in lambda = 1/theta - tau ~ n eps (lambda + tau)^2 / tau;
        # 1e-8 (lambda + tau) is that with (lambda + tau) / tau <= 1e3 and a margin of ~1e3 on n eps
        assert abs(a.lam - float(b.lam.mid())) <= 1e-8 * (abs(a.lam) + tau)
    assert float_margins(heli, [mod], [-0.76], [60]).margins[0].nearest.mode == 7


def test_to_dict(guard):
    d = guard.margins([Modification((12, 19))], ["-0.76"], [60], band=1).to_dict()
    assert d["certified"] and not d["rejected"] and d["band"]["text"] == "1"  # numbers are JSON numbers
    t = d["targets"][0]
    assert t["w"]["text"] == "60" and t["above"]["mode"] == 7 and t["above"]["omega"]["text"] == "65.0971"
    assert t["margin_percent"] == {"value": 8.49521, "text": "8.49521"}  # 6 digits of the certified 8.4952146...


@pytest.mark.parametrize("value, match", [
    ("-1", "not realizable"), ("-3/2", "not realizable"), (float("nan"), "finite"),
])
def test_unrealizable_values_are_refused(guard, value, match):
    with pytest.raises(InvalidValueError, match=match):
        guard.margins([Modification((12, 19))], [value], [60])


def test_bad_input_names_the_culprit(heli, guard):
    with pytest.raises(InvalidValueError, match="beta of group 1"):
        guard.margins([point_mass(33, 1)], [0], [60])
    with pytest.raises(InputError, match="2 parameter values for 1"):
        guard.margins([Modification((12, 19))], [0, 1], [60])
    with pytest.raises(InputError, match="no target"):
        guard.margins([Modification((12, 19))], [0], [])
    with pytest.raises(InputError, match="Modification"):
        guard.margins(["12,19"], [0], [60])
    with pytest.raises(InvalidValueError, match="band"):
        guard.margins([Modification((12, 19))], [0], [60], band=-1)
    with pytest.raises(InvalidValueError, match="not real"):
        guard.margins([Modification((12, 19))], [isolate([1, 0, 1], dps=10)[0]], [60])
    with pytest.raises(NotSupportedError, match="damped"):
        Guard(helicopter(damping=True))

    class Measured:  # a host known by receptances only
        M = K = None
    with pytest.raises(NotSupportedError, match="mass and stiffness"):
        Guard(Measured())


def test_coupled_structure_with_absorber_is_the_same_as_assembled(heli, guard):
    a = absorber(31, 3600, 1)
    sp = guard.margins([a], ["1"], [60])
    s = assemble_coupled(heli, [a])
    assert_modes_contain(sp, exact_omegas(s))
    m = sp.margins[0]
    assert m.percent.overlaps(abs(m.nearest.margin))


# -- the fast check: residuals bounded from float64 products (Guard.margins(fast=True)) ----------

def _fast_cases(heli):
    b = beam(heli, (29, 30), (37, 38), 4, "3e7", 1)
    mod = Modification((12, 19))
    best = antiresonance(heli, mod, 31, w=60, dps=20).best()
    return [
        ([mod], ["-0.76"], [60, 120], heli.with_scaled((12, 19), "stiffness", "-0.76"), ()),
        ([Modification((14,), "mass")], ["1/2"], [60], heli.with_scaled((14,), "mass", "1/2"), ()),
        ([mod], [best], [60], heli.with_scaled((12, 19), "stiffness", best.text), ()),
        ([Design(b)], ["3/2"], [60], heli, (b.scaled("3/2"),)),
        ([Modification((12, 19)), point_mass(33, 2)], ["-1/2", "3/2"], [60],
         heli.with_scaled((12, 19), "stiffness", "-1/2"), (point_mass(33, 2).scaled("3/2"),)),
        ([absorber(31, 3600, 1)], ["1"], [60], heli, (absorber(31, 3600, 1),)),
    ]


def test_fast_check_encloses_the_exact_spectrum_without_arb_products(heli, guard, monkeypatch):
    import antires_sym.spillover.certified as spill  # the Arb check, _modes

    floats = 0
    for groups, values, targets, s, apps in _fast_cases(heli):
        slow = guard.margins(groups, values, targets)
        arb = []
        with monkeypatch.context() as m:
            m.setattr(spill, "_modes", lambda *a, arb=arb, real=spill._modes: arb.append(1) or real(*a))
            fast = guard.margins(groups, values, targets, fast=True)
        assert fast.certified
        # f is about 4e-10 on the helicopter: margins of 1 % and more are decided by the float bounds
        if all(m.percent_float >= 1 for m in slow.margins):
            assert not arb, (groups, [m.percent_float for m in slow.margins])
        floats += not arb
        exact = exact_omegas(s, apps)
        assert len(fast.modes) == len(exact)
        ws = [float(w) for w in targets]
        for mode, ex in zip(fast.modes, exact):
            assert mode.omega.overlaps(ex), (mode.mode, mode.omega, ex)
            w = float(ex.mid())
            if any(t / 3 < w < 3 * t for t in ws):  # near a target: as tight as a margin in % needs, and more
                assert float(mode.omega.rad()) < 1e-8 * w
        # the margins, which the modes near the targets decide, print the same
        for a, b in zip(fast.margins, slow.margins):
            assert a.percent.str(6, radius=False) == b.percent.str(6, radius=False)
            assert (a.below and a.below.text, a.above and a.above.text) == \
                   (b.below and b.below.text, b.above and b.above.text)
            assert a.percent.overlaps(b.percent)
    assert floats >= 4


def test_fast_check_falls_back_to_arb_when_its_bounds_are_loose(heli, guard, monkeypatch):
    import antires_sym.spillover.certified as spill
    import antires_sym.spillover.fast as fast

    calls = []
    real = spill._modes
    monkeypatch.setattr(fast, "_FLOAT_TIGHT", 0.0)  # no float bound is tight enough
    monkeypatch.setattr(spill, "_modes", lambda *a: calls.append(1) or real(*a))
    fast = guard.margins([Modification((12, 19))], ["-0.76"], [60], fast=True)
    slow = guard.margins([Modification((12, 19))], ["-0.76"], [60])
    assert calls and [repr(r) for r in fast.modes] == [repr(r) for r in slow.modes]


def test_many_designs_at_once_are_each_checked_as_alone(heli, guard):
    """margins_many (one stacked eigensolve, one stacked residual product) gives each design what margins
    gives it: the same printed margins and neighbours, certified, each mode's ball overlapping; and
    float_margins_many the float margins within the eigensolver's accuracy."""
    groups = [Modification((12, 19))]
    root = antiresonance(heli, groups[0], 31, w=60, dps=20).best()
    designs = [["-0.76"], ["-1/2"], ["3"], [root]]
    for fast in (False, True):
        many = guard.margins_many(groups, designs, [60, 120], fast=fast)
        assert len(many) == len(designs)
        for sp, v in zip(many, designs):
            one = guard.margins(groups, v, [60, 120], fast=fast)
            assert sp.certified and len(sp.modes) == len(one.modes)
            for a, b in zip(sp.margins, one.margins):
                assert a.percent.str(6, radius=False) == b.percent.str(6, radius=False)
                assert (a.below.text, a.above.text) == (b.below.text, b.above.text)
            assert all(x.omega.overlaps(y.omega) for x, y in zip(sp.modes, one.modes))
    for sp, v in zip(guard.float_margins_many(groups, [[-0.76], [-0.5]], [60]), (-0.76, -0.5)):
        (a,), (b,) = sp.margins, guard.float_margins(groups, [v], [60]).margins
        assert not sp.certified and abs(a.percent - b.percent) < 1e-9 * abs(b.percent)
    assert guard.margins_many(groups, [], [60]) == () == guard.float_margins_many(groups, [], [60])


def test_a_stack_not_solvable_at_once_is_checked_design_by_design(guard, monkeypatch):
    import numpy as np

    import antires_sym.spillover.certified as cert

    assert cert._eigh_many(np.eye(3)[None], -np.eye(3)[None]) is None          # not positive definite
    assert cert._eigh_many(np.full((1, 2, 2), np.nan), np.eye(2)[None]) is None  # not finite
    groups, designs = [Modification((12, 19))], [["-0.76"], ["-1/2"]]
    stacked = guard.margins_many(groups, designs, [60], fast=True)
    monkeypatch.setattr(cert, "_eigh_many", lambda *a: None)
    alone = guard.margins_many(groups, designs, [60], fast=True)
    assert [repr(sp.modes) for sp in alone] == [repr(guard.margins(groups, v, [60], fast=True).modes)
                                                for v in designs]
    assert [sp.margins[0].percent.str(6, radius=False) for sp in stacked] == \
        [sp.margins[0].percent.str(6, radius=False) for sp in alone]


@given(st_data=structures(min_n=2, max_n=5).flatmap(
    lambda s: modifications(s).flatmap(lambda m: appendants(s).map(lambda a: (s, m, a)))))
@examples(15)
def test_float_residual_bounds_hold_exactly(st_data):
    """f and g bound the exact residual norms, computed in rationals from the same X, theta."""
    import numpy as np

    import antires_sym.spillover.certified as spill
    from antires_sym.spillover.fast import _float_residuals, _float_residuals_many

    s, mod, app = st_data
    g = Guard(s)
    pencil = g.pencil([mod, app])
    values = ["1/3", "5/2"]
    balls = pencil.values(values)
    tau = spill._tau([QQ(1), QQ(2)])
    K, M = pencil.float_matrices([float(b.mid()) for b in balls])
    theta, X = spill._eigh(M, K + float(tau) * M, "test")
    bounds = _float_residuals(pencil, balls, tau, theta, X)
    assert bounds is not None
    f, gb = bounds
    # the exact pencil at the rational values, and X, theta as the exact rationals they are
    Xq = flint.fmpq_mat([[flint.fmpq(*x.as_integer_ratio()) for x in row] for row in X.tolist()])
    N = pencil.N

    def exact(which):
        host = g.exact_lists()[which]
        rows = [[flint.fmpq(0)] * N for _ in range(N)]
        for i, row in enumerate(host):
            for j, v in enumerate(row):
                rows[i][j] += flint.fmpq(int(v.numerator), int(v.denominator))
        for (i, j), v in pencil._extra0[which].items():
            rows[i][j] += flint.fmpq(int(v.numerator), int(v.denominator))
        for p, term in zip(values, pencil.terms):
            q = QQ(p)
            for (i, j), v in term[which].items():
                rows[i][j] += flint.fmpq(int((q * v).numerator), int((q * v).denominator))
        return flint.fmpq_mat(rows)

    Kq, Mq = exact(0), exact(1)
    t = flint.fmpq(int(tau.numerator), int(tau.denominator))
    C = Xq.transpose() * (Kq + Mq * t) * Xq
    B = Xq.transpose() * Mq * Xq
    fro_C = sum((C[i, j] - (i == j)) ** 2 for i in range(N) for j in range(N))
    th = [flint.fmpq(*float(v).as_integer_ratio()) for v in np.asarray(theta)]
    fro_B = sum((B[i, j] - (th[i] if i == j else 0)) ** 2 for i in range(N) for j in range(N))
    assert flint.fmpq(*f.as_integer_ratio()) ** 2 >= fro_C
    assert flint.fmpq(*gb.as_integer_ratio()) ** 2 >= fro_B
    # the stacked bounds (a search's designs at once) hold as well, for the same X and theta
    (fg_many,) = _float_residuals_many(pencil, [balls], tau, np.asarray(theta)[None], X[None])
    assert fg_many is not None
    assert flint.fmpq(*fg_many[0].as_integer_ratio()) ** 2 >= fro_C
    assert flint.fmpq(*fg_many[1].as_integer_ratio()) ** 2 >= fro_B


def _same_ball(a, b):
    """Two arb balls (or None) equal to the bit: midpoint and radius."""
    if a is None or b is None:
        return a is b
    return (a.is_finite() == b.is_finite() and (not a.is_finite() or (a.mid() == b.mid() and a.rad() == b.rad())))


def _same_margin(a, b):
    if not _same_ball(a.percent, b.percent) or a.w != b.w:
        return False
    for x, y in ((a.below, b.below), (a.above, b.above)):
        if (x is None) != (y is None):
            return False
        if x is not None and not (x.mode == y.mode and all(_same_ball(getattr(x, n), getattr(y, n))
                                                           for n in ("lam", "omega", "margin"))):
            return False
    return True


def test_margins_from_the_modes_near_the_targets_are_the_same_balls(heli, guard, monkeypatch):
    """margins_many(fast=True, modes=False) encloses only the modes that decide the margins (the rest
    proven farther in float64), and gives the same Margin balls, to the bit, as with every mode enclosed:
    targets below, among and above the modes, beside the rigid-body modes, several at once."""
    import antires_sym.spillover.fast as fast
    import antires_sym.spillover.near as near

    used = []
    monkeypatch.setattr(fast, "_near_margins", lambda *a: used.append(r := near._near_margins(*a)) or r)
    cases = [(g, [vals], t) for g, vals, t, _, _ in _fast_cases(heli)]
    mod = Modification((12, 19))
    cases += [([mod], [["-0.76"]], [w]) for w in ("1/100", 5, 30, "65.097", 200, 2000, 10**5)]
    cases += [([mod], [["-0.76"], ["-1/2"], ["3"]], [1, 60, 61, 900])]
    for groups, designs, targets in cases:
        few = guard.margins_many(groups, designs, targets, fast=True, modes=False)
        full = guard.margins_many(groups, designs, targets, fast=True)
        for a, b in zip(few, full):
            assert a.modes is None or all(x.mode == y.mode and _same_ball(x.omega, y.omega)
                                          for x, y in zip(a.modes, b.modes))
            assert len(a.margins) == len(b.margins)
            assert all(_same_margin(x, y) for x, y in zip(a.margins, b.margins)), (groups, targets)
    assert sum(r is not None for r in used) >= len(cases) - 2


@given(st_data=structures(min_n=2, max_n=5).flatmap(lambda s: modifications(s).map(lambda m: (s, m))))
@examples(20)
def test_margins_from_the_modes_near_the_targets_random(st_data):
    """The same on random structures, at targets spread over their spectra (or the check says why not)."""
    from antires_sym.errors import AntiresError

    s, mod = st_data
    g = Guard(s)
    groups = [mod]
    for targets in ([1], ["1/3", 2, 7]):
        try:
            full = g.margins_many(groups, [["1/2"], ["-1/3"]], targets, fast=True)
        except AntiresError:
            continue
        few = g.margins_many(groups, [["1/2"], ["-1/3"]], targets, fast=True, modes=False)
        for a, b in zip(few, full):
            assert all(_same_margin(x, y) for x, y in zip(a.margins, b.margins))


def _rigid_by_rank(pencil):
    """rigid_count by the rank of the whole stack [K0; dK_1; ...] (the route for fixed appendants)."""
    pencil._rigid, extra = None, pencil._extra0
    pencil._extra0 = ({(0, 0): QQ(0)}, extra[1])  # a zero fixed entry: the stack's route, the same K0
    try:
        return pencil.rigid_count()
    finally:
        pencil._extra0, pencil._rigid = extra, None


def test_rigid_count_from_the_hosts_kernel_is_the_stacks_rank(heli, guard):
    """The rigid-body count from ker K of the host (once per guard) and the dK on it is N - rank of the
    stack: Method 1 groups, a free appendant (new DOF), two groups, a structure without rigid modes."""
    b = beam(heli, (29, 30), (37, 38), 4, "3e7", 1)
    cases = [[Modification((12, 19))], [Modification((14,), "mass")], [Design(b)], [absorber(31, 3600, 1)],
             [Modification((12, 19)), point_mass(33, 2)], [Modification((1,))]]
    counts = []
    for groups in cases:
        p = guard.pencil(groups)
        counts.append(p.rigid_count())
        assert counts[-1] == _rigid_by_rank(p), groups
    assert 2 in counts and len(guard.kernel()) == 2
    chain = beam_chain(4)
    g = Guard(chain)
    p = g.pencil([Modification((1,))])
    assert p.rigid_count() == _rigid_by_rank(p)


@given(st_data=structures(min_n=2, max_n=5).flatmap(lambda s: modifications(s).map(lambda m: (s, m))))
@examples(20)
def test_rigid_count_from_the_kernel_random(st_data):
    s, mod = st_data
    p = Guard(s).pencil([mod])
    assert p.rigid_count() == _rigid_by_rank(p)


@pytest.mark.parametrize("prop", ["stiffness", "mass"])
def test_stacked_residual_sums_on_the_support_are_the_full_sums_bitwise(heli, guard, prop):
    """The stacked residual bounds form their sums only where the modified elements' terms are nonzero;
    the pencils, bound matrices and (f, g) are the floats of the sums over every entry, to the bit."""
    import numpy as np

    import antires_sym.spillover.certified as spill
    from antires_sym.spillover.fast import _float_residuals_many, _gamma, _sums_on_support, _up

    pencil = guard.pencil([Modification((12, 19), prop)])
    values = [["-0.76"], ["-1/2"], ["3/7"], ["12"]]
    balls_list = [pencil.values(v) for v in values]
    tau = spill._tau([QQ(60)])
    mids = np.array([[float(b.mid()) for b in balls] for balls in balls_list])
    Ks, Ms = pencil.float_matrices_many(mids)
    thetas, Xs = spill._eigh_many(Ms, Ks + float(tau) * Ms)
    support = pencil._float_support()
    assert support and len(support[0][0]) < 2 * pencil.N ** 2 // 20
    on_support = _float_residuals_many(pencil, balls_list, tau, thetas, Xs)
    pencil._support = False  # every entry summed
    assert _float_residuals_many(pencil, balls_list, tau, thetas, Xs) == on_support
    pencil._support = None
    # the arrays themselves
    P0, absP0, E0, terms = pencil._float_stacks()
    a = mids
    rho = np.array([[_up(abs(b - flint.arb(x))) for b, x in zip(balls, row)]
                    for balls, row in zip(balls_list, a.tolist())])
    Pf, R = _sums_on_support(pencil._float_support(), P0, absP0, E0, a, rho, len(values), pencil.N, 1)
    (Pi, absPi, Ei), = terms
    ai, ri = a[:, 0, None, None, None], rho[:, 0, None, None, None]
    Pf_full = P0[None] + ai * Pi
    Dl, Q = E0[None] + (np.abs(ai) * Ei + ri * (absPi + Ei)), absP0[None] + np.abs(ai) * absPi
    R_full = Dl + _gamma(2) * Q + _gamma(pencil.N) * np.abs(Pf_full)
    assert Pf.tobytes() == Pf_full.tobytes() and R.tobytes() == R_full.tobytes()


@pytest.mark.parametrize("elements, prop", [((12, 19), "stiffness"), ((1, 3), "mass"), ((10,), "stiffness")])
def test_stacked_residual_bounds_are_each_designs_own_to_the_bit(heli, guard, elements, prop):
    """The stacked (f, g) of a candidate's designs, formed with in-place steps, are the floats the
    one-design bound (:func:`_float_residuals`, the expressions as written) gives for each design."""
    import numpy as np

    import antires_sym.spillover.certified as spill
    from antires_sym.spillover.fast import _float_residuals, _float_residuals_many

    pencil = guard.pencil([Modification(elements, prop)])
    values = [["-0.76"], ["-1/2"], ["3/7"], ["12"], ["1/1000"]]
    balls_list = [pencil.values(v) for v in values]
    tau = spill._tau([QQ(60)])
    mids = np.array([[float(b.mid()) for b in balls] for balls in balls_list])
    Ks, Ms = pencil.float_matrices_many(mids)
    thetas, Xs = spill._eigh_many(Ms, Ks + float(tau) * Ms)
    many = _float_residuals_many(pencil, balls_list, tau, thetas, Xs)
    assert all(fg is not None for fg in many)
    assert many == [_float_residuals(pencil, balls, tau, thetas[d], Xs[d]) for d, balls in enumerate(balls_list)]


@pytest.mark.parametrize("elements, prop", [((12, 19), "stiffness"), ((1, 3), "mass")])
def test_float_screens_of_a_candidates_designs_at_once_are_each_designs_own(heli, guard, elements, prop):
    """The float screens of the modes near the target formed for all of a candidate's designs at once
    (`near._screens`, what a search's stacked check uses) are, row by row, the arrays one design's
    screen forms (bitwise), and give the same margins (midpoints and radii)."""
    import numpy as np

    import antires_sym.spillover.certified as spill
    from antires_sym.spillover.fast import _float_residuals_many
    from antires_sym.spillover.near import _near_margins, _screen, _screens, _target_screens
    from antires_sym.spillover.pencil import _PREC, _qarb

    pencil = guard.pencil([Modification(elements, prop)])
    values = [["-0.76"], ["-1/2"], ["3/7"], ["12"], ["1/1000"]]
    balls_list = [pencil.values(v) for v in values]
    ws = (QQ(60), QQ(25))
    tau = spill._tau(ws)
    mids = np.array([[float(b.mid()) for b in balls] for balls in balls_list])
    Ks, Ms = pencil.float_matrices_many(mids)
    thetas, Xs = spill._eigh_many(Ms, Ks + float(tau) * Ms)
    fgs = _float_residuals_many(pencil, balls_list, tau, thetas, Xs)
    clear, per_target = _screens(thetas, fgs, tau, ws)
    for d, (f, g) in enumerate(fgs):
        lo, hi, c1 = _screen(thetas[d], f, g, tau)
        with np.errstate(all="ignore"):
            alone = _target_screens(np.sqrt(np.where(c1, lo, 1.0)), np.sqrt(np.where(c1, hi, 1.0)), c1, ws)
        assert clear[d].tobytes() == c1.tobytes()
        for (a, s, n), (a1, s1, n1) in zip(per_target, alone, strict=True):
            assert a[d].tobytes() == a1.tobytes() and s[d].tobytes() == s1.tobytes() and n[d].tobytes() == n1.tobytes()
        row = (clear[d], [(a[d], s[d], n[d]) for a, s, n in per_target])
        with flint.ctx.workprec(_PREC):
            one = _near_margins(pencil, thetas[d], f, g, tau, _qarb(tau), ws)
            many = _near_margins(pencil, thetas[d], f, g, tau, _qarb(tau), ws, row)
        assert one is not None and many is not None
        for m1, m2 in zip(one, many, strict=True):
            assert m1.percent.mid() == m2.percent.mid() and m1.percent.rad() == m2.percent.rad()
            assert (m1.below.mode, m1.above.mode) == (m2.below.mode, m2.above.mode)

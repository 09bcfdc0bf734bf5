"""antires_sym.multi.solve and ``antires solve``: square, over- and under-determined systems, classified.

Every realizable design is checked by a direct exact solve of the modified
structure at its decimal values (rationals of ``dps`` digits, within the
certified radius of the design): the target responses must be zero to that
precision, relative to the response's size.
"""

import json
import os

import flint
import pytest
from hypothesis import given
from strategies import examples, frequencies, structures
from structures import chain
from sympy import QQ

from antires_sym.cli import main
from antires_sym.errors import (
    InputError,
    NoSolutionError,
    ResonanceError,
    UnknownDOFError,
    WorkLimitError,
)
from antires_sym.impedance import Receptance
from antires_sym.methods.appendant import assemble_coupled, point_mass
from antires_sym.methods.modification import Modification
from antires_sym.multi import Cost, solve
from antires_sym.multi.locus import locus
from antires_sym.multi.solve import require_design
from antires_sym.rational import as_rational


def contains(ball, q):
    """The ball contains the rational q (converted at a precision above the ball's)."""
    with flint.ctx.workprec(600):
        return ball.contains(flint.arb(q))


def modified(structure, groups, values):
    """The modified structure at exact (rational) parameter values, assembled directly."""
    apps = []
    for g, v in zip(groups, values):
        if isinstance(g, Modification):
            structure = structure.with_scaled(g.elements, g.property, v)
        else:
            apps.append(g.scaled(v))
    return assemble_coupled(structure, apps) if apps else structure


def assert_zero_at(structure, groups, sol, targets, dps, lost=6):
    """x_k of the directly solved modified structure at the design's text is ~ 10^-dps of the response.

    ``lost``: the digits the rounding of the values to dps digits may lose in x_k (the condition of x_k
    in the parameters; 6 for the designs of moderate size)."""
    s = modified(structure, groups, sol.values)
    for k, w in targets:
        x = [r[0] for r in Receptance(s, w).response().to_list()]
        scale = max(abs(v) for v in x)
        assert abs(x[k - 1]) <= QQ(10) ** (-(dps - lost)) * scale, (k, w, float(x[k - 1] / scale))


def test_textbook_chain_by_hand():
    # see tests/test_multi.py: the one design alpha1 = 1/3 (k2 = 8/3), alpha2 = -2/3 (k3 = 1)
    s = chain([1, 2, 3], [1, 1, 1])
    groups = [Modification((2,)), Modification((3,))]
    r = solve(s, groups, [(2, 1), (1, 2)], dps=20)
    assert (r.system, r.complex_solutions, r.bound, r.bezout) == ("square", 1, 1, 2)
    (sol,) = r.solutions
    assert sol.cls == "realizable" and sol.certified
    assert sol.values == ("0.33333333333333333333", "-0.66666666666666666667")
    assert contains(sol.balls[0], flint.fmpq(1, 3)) and contains(sol.balls[1], flint.fmpq(-2, 3))
    assert any("alpha1 = -1" in n or "share a factor" in n for n in r.notes)  # the cancelled component
    assert_zero_at(s, groups, sol, [(2, 1), (1, 2)], 20)
    m = sol.margins
    assert m is not None and [t.w for t in m.margins] == [1, 2]
    assert require_design(r) is r


def test_helicopter_square_2x2_every_realizable_design_checked(heli):
    groups = [Modification((12, 19)), Modification((14, 17), "mass")]
    r = solve(heli, groups, ["31", "27"], omega=60, dps=20)
    assert r.system == "square" and r.complex_solutions == 12 and r.bound == 12
    assert [s.cls for s in r.solutions].count("spurious") == 6
    real = [s for s in r.solutions if s.realizable]
    assert len(real) == 6 and all(s.certified for s in real)
    for s in real:
        assert_zero_at(heli, groups, s, [(31, 60), (27, 60)], 20)
        assert s.margins.certified and len(s.margins.margins) == 1


def test_spurious_points_lie_on_delta(heli):
    groups = [Modification((12, 19)), Modification((13, 18))]
    r = solve(heli, groups, ["31", "27"], omega=60, dps=15)
    Delta = r.responses[QQ(60)].Delta
    from antires_sym.multi.certify import System

    for s in r.solutions:
        v = System([Delta]).values(list(s.balls), 200)[0]
        if s.cls == "spurious":
            assert v.contains(0)
        else:
            assert not v.contains(0)
    assert sum(s.cls == "spurious" for s in r.solutions) == 4
    assert any("share a factor" in n for n in r.notes)  # the antisymmetric component, cancelled


def test_three_parameters_three_targets_one_frequency(heli):
    groups = [Modification((12,)), Modification((14,), "mass"), Modification((19,))]
    r = solve(heli, groups, ["31", "27", "37"], omega=60, dps=15)
    assert r.system == "square" and r.complex_solutions == 12 and r.bound == 80
    assert r.elimination.removed  # the curve Delta = 0 on which every numerator vanishes, saturated out
    real = [s for s in r.solutions if s.realizable]
    assert len(real) == 5 and all(s.certified for s in real)
    for s in real[:2]:
        assert_zero_at(heli, groups, s, [(31, 60), (27, 60), (37, 60)], 15)


def test_one_dof_at_two_frequencies(heli):
    groups = [Modification((12, 19)), point_mass(27, 1)]
    r = solve(heli, groups, ["31@60", "31@120"], dps=15)
    assert len(r.responses) == 2 and r.system == "square"
    for s in r.solutions:
        if s.realizable:
            assert_zero_at(heli, groups, s, [(31, 60), (31, 120)], 15)


def test_over_determined_with_and_without_a_common_solution(heli):
    groups = [Modification((12, 19)), Modification((13, 18))]
    # DOF 35 mirrors DOF 31 (the symmetric groups): every solution of (31, 27) quiets 35 too
    yes = solve(heli, groups, ["31", "27", "35"], omega=60, dps=12)
    assert yes.system == "over" and yes.common is True and yes.complex_solutions == 8
    # the chain: DOF 2 at w = 1 and DOF 1 at w = 2 meet only at (1/3, -2/3), where x1 is not zero at w = 3
    s = chain([1, 2, 3], [1, 1, 1])
    no = solve(s, [Modification((2,)), Modification((3,))], [(2, 1), (1, 2), (1, 3)], dps=12)
    assert no.system == "over" and no.common is False and no.solutions == ()
    with pytest.raises(NoSolutionError):
        require_design(no)


def test_under_determined_least_cost_by_hand():
    # one target, x2 = 0 at w = 1: the line alpha2 = -2/3 (alpha1 = -1 is a cancelled component);
    # sum alpha_i^2 is least at (0, -2/3), 4/9; with weights (1, 4): 16/9
    s = chain([1, 2, 3], [1, 1, 1])
    groups = [Modification((2,)), Modification((3,))]
    r = solve(s, groups, [(2, 1)], dps=15)
    assert r.system == "under" and r.least_cost is not None
    assert r.least_cost.values == ("0", "-0.666666666666667")
    assert contains(r.least_cost.cost, flint.fmpq(4, 9))
    r4 = solve(s, groups, [(2, 1)], dps=15, cost=Cost.weighted((1, 4)))
    assert contains(r4.least_cost.cost, flint.fmpq(16, 9))


def test_under_determined_helicopter_least_cost(heli):
    groups = [Modification((12, 19)), Modification((14, 17), "mass")]
    r = solve(heli, groups, ["31"], omega=60, dps=15)
    best = r.least_cost
    assert best is not None and best.realizable
    assert_zero_at(heli, groups, best, [(31, 60)], 15)
    # every other realizable critical point costs more
    assert all(not (s.cost < best.cost) for s in r.solutions if s.realizable)


def test_band_rejects_designs():
    s = chain([1, 2, 3], [1, 1, 1])
    groups = [Modification((2,)), Modification((3,))]
    r = solve(s, groups, [(2, 1), (1, 2)], dps=12, band=50)
    (sol,) = r.solutions
    assert sol.rejected and sol.margins.reason.startswith("rejected: resonance within band")
    with pytest.raises(NoSolutionError):
        require_design(r)


def test_bad_input_named_errors(heli):
    s = chain([1, 2, 3], [1, 1, 1])
    with pytest.raises(InputError, match="no mass"):
        solve(s, [Modification((2,), "mass"), Modification((3,))], [(2, 1), (1, 2)])
    with pytest.raises(InputError, match="in proportion"):
        solve(heli, [Modification((12, 19)), Modification((12, 19))], ["31", "27"], omega=60)
    with pytest.raises(ResonanceError, match="target DOF 31, 27 at w = 30"):
        solve(heli, [Modification((12, 19)), Modification((13, 18))], ["31@30", "27@30"])  # the rotor's 1/rev mode
    with pytest.raises(WorkLimitError, match="4 parameters"):
        solve(heli, [Modification((12,)), Modification((13,)), Modification((18,)), Modification((19,))],
              ["31", "27", "29", "37"], omega=60)
    with pytest.raises(WorkLimitError, match="work limit of 5"):
        solve(heli, [Modification((12, 19)), Modification((14, 17), "mass")], ["31", "27"], omega=60, max_solutions=5)
    with pytest.raises(UnknownDOFError):
        solve(heli, [Modification((12, 19)), Modification((13, 18))], ["31", "99"], omega=60)
    with pytest.raises(InputError, match="twice"):
        solve(heli, [Modification((12, 19)), Modification((13, 18))], ["31", "31"], omega=60)
    with pytest.raises(InputError, match="not independent"):
        solve(heli, [Modification((12, 19)), Modification((13, 18))], ["31", "35"], omega=60)


def test_locus_matches_method_1_and_finds_folds(heli):
    mod = Modification((15,))
    L = locus(heli, mod, 25, 30, 50)
    for w in (35, 45):
        ref = [r for r in mod.response(heli, w)[25].roots(15) if r.cls != "cancelled"]
        mine = [r for r, _ in L.roots_at(w, 15)]
        assert sorted(r.text for r in mine) == sorted(r.text for r in ref)
    (fold, *_) = [t for t in L.turning if t.realizable]
    wf = float(fold.w)
    below, above = (len([r for r, _ in L.roots_at(as_rational(round(w, 4)), 15) if r.is_real])
                    for w in (wf - 0.05, wf + 0.05))
    assert abs(below - above) == 2
    assert L.bands and all(b.count > 0 for b in L.bands)


def run_cli(argv, capsys):
    code = main(argv)
    out = capsys.readouterr()
    return code, out.out, out.err


def test_cli_square_text_and_json(capsys):
    code, out, _ = run_cli(["solve", "--group", "12", "--group", "19", "--target", "31", "--target", "27",
                            "--dps", "12"], capsys)
    assert code == 0
    assert "square" in out and "realizable" in out and "-0.988271273308" in out
    code, out, _ = run_cli(["solve", "--group", "12", "--group", "19", "--target", "31", "--target", "27",
                            "--dps", "12", "--json"], capsys)
    d = json.loads(out)
    assert code == 0
    assert [p["name"] for p in d["parameters"]] == ["alpha1", "alpha2"]
    assert d["system"] == "square" and d["complex_solutions"] == 8 and d["bound"] == 8
    assert d["targets"] == [{"dof": 31, "w": {"value": 60.0, "text": "60", "exact": "60"}},
                            {"dof": 27, "w": {"value": 60.0, "text": "60", "exact": "60"}}]
    sol = d["solutions"][0]
    for key in ("values", "radius", "class", "realizable", "margins", "designed"):
        assert key in sol
    assert sol["class"] == "realizable" and sol["values"][0]["text"] == "-0.988271273308"


def test_cli_mixed_groups_band_and_exit_status(capsys, tmp_path):
    argv = ["solve", "--group", "12,19", "--point-mass", "27:1", "--target", "31", "--dps", "10",
            "--plot", str(tmp_path / "zero.png")]
    code, out, err = run_cli(argv, capsys)
    assert code == 0 and "least cost: #" in out and (tmp_path / "zero.png").exists()
    # the cantilever: tip and DOF 5 at 20 rad/s have 8 solutions, none realizable -> exit status 1
    code, out, err = run_cli(["solve", "--group", "2", "--group", "3", "--target", "7@20", "--target", "5@20",
                              "--model", "examples/cantilever.toml", "--dps", "10"], capsys)
    assert code == 1 and "no realizable design" in err and "8 complex solutions" in out
    code, _, err = run_cli(["solve", "--group", "12,19", "--group", "12,19", "--target", "31", "--target", "27"],
                           capsys)
    assert code == 2 and "in proportion" in err


def test_cli_locus(capsys):
    code, out, _ = run_cli(["solve", "--group", "15", "--target", "25", "--locus", "30:50", "--dps", "10"], capsys)
    assert code == 0 and "turning points" in out and "bands" in out


@given(s=structures(min_n=2, max_n=3, max_elements=3), w=frequencies)
@examples(12)
def test_random_structures_every_design_checked_directly(s, w):
    """Random small structures, two groups, two targets: each realizable design solves the targets exactly
    (a direct exact solve at its printed digits), and each reported solution is distinct."""
    nums = [e.number for e in s.elements]
    if len(nums) < 2:
        return
    groups = [Modification((nums[0],)), Modification((nums[1],))]
    targets = [(1, w), (s.N, w)] if s.N > 1 else None
    try:
        r = solve(s, groups, targets, dps=20)
    except InputError:
        return  # refused by name: a group that changes nothing, dependent groups or targets, a resonance
    assert len({sol.values for sol in r.solutions}) == len(r.solutions)
    assert len(r.solutions) <= r.complex_solutions <= r.bound
    for sol in r.solutions:
        assert sol.certified
        if sol.realizable:
            assert_zero_at(s, groups, sol, targets, 20)


@pytest.mark.skipif(not os.environ.get("ANTIRES_SLOW"), reason="heavy (about a minute of CPU): ANTIRES_SLOW=1 runs it")
def test_mixed_three_by_three_across_two_frequencies(heli):
    """Issue 22 item 5: stiffness 12,19 + mass 14,17 + a point mass at DOF 27; 31 @ 60, 27 @ 60, 31 @ 120.

    x_27 = 0 at 60 rad/s makes x_31 at 60 independent of the point mass, so the projection
    Res_p2(E_1, E_2) vanishes on whole fibres: the third coordinate comes from the equations.
    Every real solution certified; every realizable design checked by a direct exact solve.
    """
    groups = [Modification((12, 19)), Modification((14, 17), "mass"), point_mass(27, 1)]
    r = solve(heli, groups, ["31@60", "27@60", "31@120"], dps=30)  # at dps 15 a Krawczyk box can fail
    assert r.system == "square" and r.bound == 112 and r.complex_solutions == 108
    assert r.complex_solutions == sum(c.degree for c in r.elimination.classes)
    assert r.elimination.form == (1, 0, 0)  # no restart with a sheared form
    assert len(r.solutions) == 86 and all(s.certified for s in r.solutions)
    assert [s.cls for s in r.solutions].count("realizable") == 10
    for s in r.solutions:
        if s.realizable:
            # alpha2 up to 7392 (mass of elements 14, 17 times 7393): the 30-digit rounding of such a design
            # moves x_31 by about 10^-24 of the response (a condition of ~10^6), so 8 digits may be lost
            assert_zero_at(heli, groups, s, [(31, 60), (27, 60), (31, 120)], 30, lost=8)


def test_cli_target_with_an_empty_frequency_is_refused(capsys):
    """``--target 31@`` (also ``31@ ``) names the missing frequency; it was read as 31 at --omega, silently."""
    for t in ("31@", "31@ "):
        code, out, err = run_cli(["solve", "--elements", "12", "--target", t, "--json"], capsys)
        assert code == 2 and "no frequency after '@'" in err and repr(t) in err
        assert json.loads(out)["error"]["exit"] == 2


def test_cli_cost_weights_beyond_the_supported_range_are_refused_at_once(capsys):
    """``--cost 1e400,1`` was read exactly and solved: a degree-12 factor with roots 1199 digits apart,
    refused only after the elimination; now refused by its range, as every number is."""
    for w in ("1e400", "9" * 40, "1e-400"):
        code, out, err = run_cli(["solve", "--elements", "12", "--elements", "19", "--target", "31@55",
                                  "--cost", f"{w},1"], capsys)
        assert code == 2 and "cost weight" in err and "outside the supported range" in err

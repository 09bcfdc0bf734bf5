"""The paper's Figs. 5, 7 and 8 (docs/model.md §3): printed values beside the literal model's.

The model is never tuned to the printed numbers.  What is asserted is what the
literal model gives (certified digits), how far that is from the printed
value, and the README table being exactly the generated one.
"""

import json
import re
from pathlib import Path

import mpmath
import pytest
from sympy import QQ

from antires_sym import fe
from antires_sym.cli import main
from antires_sym.methods.appendant import couple
from antires_sym.methods.design import design_appendant, reduction
from antires_sym.paper import fig5, fig7, fig8, format_table, paper_beam, reproduce

W = 60
README = Path(__file__).resolve().parent.parent / "README.md"
BEGIN, END = "<!-- paper-table:begin -->", "<!-- paper-table:end -->"


def betas(heli, host, dof):
    return {m: design_appendant(heli, paper_beam(heli, "1", m), dof, W, dps=20, receptance=host).best()
            for m in fe.MASS_MODELS}


def test_fig5_reductions(heli, host):
    """Printed: 6 % ... 56 %, one DOF +5 %.  Literal: 5.8 % ... 57.0 %, DOF 33 +5.5 %."""
    r = couple(host, [paper_beam(heli, "0.5")])
    rep = {x.dof: x for x in reduction(r.x0, r.x)}
    red = [x.percent for x in rep.values() if x.status == "reduced"]
    assert round(float(min(red)), 1) == 5.8 and round(float(max(red)), 1) == 57.0
    assert min(red) == rep[31].percent == rep[35].percent  # symmetric about DOF 33, exactly
    assert [k for k, x in rep.items() if x.increased] == [33]
    assert round(float(-rep[33].percent), 1) == 5.5
    assert rep[34].status == "both zero"
    # within the printed rounding apart from the largest value (57.0 against 56)
    assert abs(float(min(red)) - 6) < 0.5 and abs(float(-rep[33].percent) - 5) < 1


@pytest.mark.parametrize("model, expect33, expect35", [
    ("consistent", "0.89391404562629", "8.7089433"),
    ("consistent-no-rotary", "0.87483059", "8.6890404"),
    ("lumped", "0.87345838", "8.6890586"),
])
def test_fig7_fig8_beta_per_mass_model(heli, host, model, expect33, expect35):
    for dof, expect in ((33, expect33), (35, expect35)):
        best = design_appendant(heli, paper_beam(heli, "1", model), dof, W, dps=20, receptance=host).best()
        assert best.text.startswith(expect[:-1]), (dof, best.text)


def test_fig7_against_printed(heli, host):
    """Printed beta = 0.876: the literal (consistent) model is 2.0 % above it, the
    variant without rotary inertia 0.13 % below; all other DOF below the original."""
    b = betas(heli, host, 33)
    p = mpmath.mpf("0.876")
    assert 0.020 < (b["consistent"].value - p) / p < 0.021
    assert abs(b["consistent-no-rotary"].value - p) / p < 0.0014
    a = design_appendant(heli, paper_beam(heli, "1"), 33, W, dps=30, receptance=host)
    y, x0 = a.full.evaluate(a.best().value, 30), a.full.evaluate(0, 30)
    for k in range(23, 45):
        if k not in (33, 34):
            assert abs(y[k - 1]) < abs(x0[k - 1]), k


def test_fig8_against_printed(heli, host):
    """Printed beta = 8.690 (DOF 35, DOF 31 too): literal +0.22 %, variants -0.01 %."""
    b = betas(heli, host, 35)
    p = mpmath.mpf("8.690")
    assert 0.0021 < (b["consistent"].value - p) / p < 0.0023
    assert abs(b["lumped"].value - p) / p < 0.0002
    a = design_appendant(heli, paper_beam(heli, "1"), 35, W, dps=30, receptance=host)
    assert a.full.g[30] == a.full.g[34]  # DOF 31 mirrors DOF 35 exactly


def test_rows_and_sensitivity(heli, host):
    rows = fig5(20, heli, W, host) + fig7(20, heli, W, host) + fig8(20, heli, W, host)
    assert {r.figure for r in rows} == {"Fig. 5", "Fig. 7", "Fig. 8"}
    sens = [r for r in rows if r.quantity.startswith("d beta / d w")]
    assert len(sens) == 2
    for r in sens:
        d = float(r.computed.split()[0])
        assert -0.5 < d < -0.4  # about -0.45 per rad/s: the printed beta is the model's at w = 60.04
        w_needed = float(re.search(r"w = ([0-9.]+) rad/s", r.note).group(1))
        assert 60.03 < w_needed < 60.05
    lit = [r for r in rows if r.figure == "Fig. 7" and r.quantity.startswith("beta (beam scaled")]
    assert lit[0].printed == "0.876" and "consistent-no-rotary" in lit[0].note


def test_sensitivity_by_finite_exact_evaluation(heli):
    """d beta / d w from exact designs at w -/+ delta converges as delta shrinks (O(delta^2))."""
    b = paper_beam(heli, "1")
    vals = {}
    for num in (1, 10):
        delta = QQ(num, 1000)
        lo, hi = (design_appendant(heli, b, 33, W + s * delta, dps=25).best().value for s in (-1, 1))
        vals[num] = (hi - lo) / (2 * mpmath.mpf(num) / 1000)
    assert abs(vals[1] - vals[10]) < 1e-3 * abs(vals[1])


def test_reproduce_covers_figs_5_to_8():
    rows = reproduce(15)
    assert [f for f in dict.fromkeys(r.figure for r in rows)] == ["Fig. 5", "Fig. 6", "Fig. 7", "Fig. 8"]
    assert all(r.printed and r.computed for r in rows)


def test_readme_table_is_generated(capsys):
    """The README block is `python -m antires_sym paper --markdown`, character for character."""
    assert main(["paper", "--markdown"]) == 0
    generated = capsys.readouterr().out.strip()
    text = README.read_text(encoding="utf-8")
    assert BEGIN in text and END in text, "README lacks the generated paper table block"
    block = text.split(BEGIN, 1)[1].split(END, 1)[0].strip()
    assert block == generated, "README table is stale: regenerate with `python -m antires_sym paper --markdown`"
    assert generated == format_table(reproduce(30))


# -- CLI: beta and attach ----------------------------------------------------------

def run(capsys, *argv):
    status = main(list(argv))
    out, err = capsys.readouterr()
    return status, out, err


def test_cli_beta_json(capsys):
    status, out, _ = run(capsys, "beta", "--beam", "29,30:37,38", "--n-elements", "4", "--EI", "3e7",
                         "--mass", "1", "--dof", "33", "--dps", "12", "--json")
    assert status == 0
    d = json.loads(out)
    shared_keys = {"schema", "units", "parameter", "dof", "label", "model", "omega", "rotor_speed", "dps", "rank",
                   "formal_degree", "degree", "identically_zero", "numerator", "denominator",
                   "cancelled_factor", "roots", "poles"}  # the keys of `antires alpha`, less its elements/property
    assert shared_keys <= set(d)
    assert d["parameter"] == "beta" and d["rank"] == 4 and d["appendant"]["properties"]["L"]["exact"] == "16"
    (ar,) = [r for r in d["roots"] if r["class"] == "antiresonance"]
    assert ar["value"]["text"] == "0.893914045626"
    designed = {v["name"]: v for v in ar["designed"]}  # each designed value once, with its unit
    assert designed["EI"]["value"]["text"].startswith("26817421.368") and designed["EI"]["unit"] == "lb ft^2"
    assert designed["m0"]["value"]["text"] == "0.893914045626" and designed["m0"]["unit"] == "slug/ft"
    assert {r["class"] for r in d["roots"]} == {"antiresonance", "cancelled", "non-realizable"}


@pytest.mark.parametrize("model, value", [("consistent-no-rotary", "0.874830596"), ("lumped", "0.873458384")])
def test_cli_beta_mass_model(capsys, model, value):
    status, out, _ = run(capsys, "beta", "--beam", "37,38:29,30", "--EI", "3e7", "--mass", "1", "--dof", "33",
                         "--mass-model", model, "--dps", "9")
    assert status == 0 and f"beta = {value}" in out


def test_cli_beta_text(capsys):
    status, out, _ = run(capsys, "beta", "--beam", "29,30:37,38", "--EI", "3e7", "--mass", "1", "--dof", "35",
                         "--dps", "12")
    assert status == 0 and "beta = 8.70894331" in out and "EI = 261268299." in out


def test_cli_beta_no_solution_exit_1(capsys):
    status, _, err = run(capsys, "beta", "--beam", "29,30:37,38", "--EI", "3e7", "--mass", "1", "--dof", "23")
    assert status == 1 and "no realizable antiresonance" in err


def test_cli_attach(capsys):
    status, out, _ = run(capsys, "attach", "--beam", "29,30:37,38", "--n-elements", "4", "--EI", "3e7",
                         "--mass", "0.5")
    assert status == 0
    assert re.search(r"33\s+fuselage node 6 w .* -5\.5 %  <- increased", out)
    assert re.search(r"34\s+fuselage node 6 theta .* both zero", out)
    assert re.search(r"30\s+fuselage node 4 theta .* 57\.0 %", out)
    status, out, _ = run(capsys, "attach", "--beam", "29,30:37,38", "--EI", "3e7", "--mass", "0.5", "--json")
    d = json.loads(out)
    by = {x["dof"]: x for x in d["dofs"]}
    assert len(by) == 22 and by[33]["increased"] and by[34]["status"] == "both zero"
    assert by[23]["percent_reduction"]["text"] == "28.8206"


def test_cli_attach_several_appendants_and_frequencies(capsys):
    status, out, _ = run(capsys, "attach", "--absorber", "33:3600:1", "--spring", "29,37:1e5",
                         "--point-mass", "41:2", "--dofs", "31", "33", "--frequencies", "--dps", "10", "--json")
    assert status == 0
    d = json.loads(out)
    assert d["boundary"] == [29, 33, 37, 41]
    assert [x["modified"]["exact"] for x in d["dofs"]] == ["0", "0"]  # the tuned absorber on the hub DOF
    assert d["characteristic_det_I_plus_RH"] is None  # its H_BB is unbounded (Y_II = 0)
    nf = d["natural_frequencies"]
    assert len(nf["coupled"]) > len(nf["host"]) - 1 and nf["host"][0]["multiplicity"] == 2


@pytest.mark.parametrize("argv, match", [
    (["beta", "--beam", "29,30:37,45", "--EI", "3e7", "--mass", "1", "--dof", "33"], "DOF 45"),
    (["beta", "--beam", "30,31:37,38", "--EI", "3e7", "--mass", "1", "--dof", "33"], "not a host node"),
    (["beta", "--beam", "29,31:37,38", "--EI", "3e7", "--mass", "1", "--dof", "33"], "not a host node"),
    (["beta", "--beam", "29,30", "--EI", "3e7", "--mass", "1", "--dof", "33"], "2 fields"),
    (["beta", "--beam", "29,30:37,38", "--n-elements", "0", "--EI", "3e7", "--mass", "1", "--dof", "33"], ">= 1"),
    (["beta", "--beam", "29,30:37,38", "--EI=-3e7", "--mass", "1", "--dof", "33"], "--EI must be positive"),
    (["beta", "--beam", "29,30:37,38", "--EI", "3e7", "--mass", "0", "--dof", "33"], "--mass must be positive"),
    (["beta", "--beam", "29,30:37,38", "--EI", "3e7", "--dof", "33"], "needs --mass"),
    (["beta", "--beam", "29,30:37,38", "--EI", "3e7", "--mass", "1", "--dof", "51"], "DOF 51"),
    (["attach", "--absorber", "99:10:1"], "DOF 99"),
    (["attach", "--spring", "33:-5"], "positive"),
    (["attach"], "nothing to attach"),
    (["attach", "--beam", "29,30:37,38", "--EI", "3e7", "--mass", "1", "--dofs", "45"], "DOF 45"),
])
def test_cli_bad_input_exit_2(capsys, argv, match):
    status, _, err = run(capsys, *argv)
    assert status == 2
    assert match in err


def test_cli_coupled_impedance_singular_exit_2(capsys, host):
    k = -1 / host.columns([31]).to_list()[30][0]
    status, _, err = run(capsys, "attach", "--spring", f"31:{k}")
    assert status == 2 and "coupled impedance" in err and "singular" in err


def test_finite_difference_matches_implicit_differentiation(heli, host):
    """The paper table's d beta / d w (central difference of exact designs) agrees with
    sensitivity.py's exact implicit differentiation to the O(delta^2) of the difference."""
    from antires_sym.methods.design import Design
    from antires_sym.paper import _sensitivity
    from antires_sym.sensitivity import sensitivity

    for dof in (33, 35):
        d = Design(paper_beam(heli, "1"))
        a = design_appendant(heli, d.appendant, dof, W, dps=20, receptance=host)
        (rs,) = sensitivity(heli, d, W, dof, dps=12, response=a.full, roots=a.realizable)
        exact = float(rs["w"].text)
        fd = float(_sensitivity(heli, dof, "consistent", QQ(W), 25))
        assert abs(fd - exact) < 1e-6 * abs(exact)

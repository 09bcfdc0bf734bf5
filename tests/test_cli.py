"""The antires CLI: the JSON contract of `alpha`, exit statuses 0 / 1 / 2, `paper`."""

import json
import re
import subprocess
import sys
from fractions import Fraction

import mpmath
import pytest

from antires_sym.cli import main
from antires_sym.methods.modification import Modification
from antires_sym.models import helicopter


def run(capsys, *argv):
    status = main(list(argv))
    out, err = capsys.readouterr()
    return status, out, err


def test_alpha_json_contract(capsys):
    status, out, _ = run(capsys, "alpha", "--elements", "12", "19", "--dof", "31", "--dps", "20", "--json")
    assert status == 0
    d = json.loads(out)
    for key in ("parameter", "dof", "numerator", "denominator", "cancelled_factor", "roots", "poles"):
        assert key in d
    assert d["parameter"] == "alpha" and d["dof"] == 31
    assert (d["rank"], d["formal_degree"]) == (4, 8)
    # exact coefficients, ascending, exact "p/q" beside the float, after cancellation: they reproduce the
    # engine's polynomials
    dr = Modification((12, 19)).response(helicopter(), 60)[31]
    for key, poly in (("numerator", dr.numerator), ("denominator", dr.denominator), ("cancelled_factor", dr.cancelled)):
        assert [Fraction(c["exact"]) for c in d[key]] == [Fraction(int(q.numerator), int(q.denominator))
                                                           for q in reversed(poly.rep.to_list())]
        assert all(c["value"] == float(Fraction(c["exact"])) for c in d[key])
    classes = [r["class"] for r in d["roots"]]
    assert classes == ["cancelled", "antiresonance", "cancelled", "antiresonance"]
    for r in d["roots"]:
        assert r["realizable"] == (r["class"] == "antiresonance")
        digits = r["value"]["text"].lstrip("-").replace(".", "").lstrip("0")
        assert len(digits) == 20  # --dps significant digits
    best = d["roots"][-1]
    assert best["value"]["text"].startswith("-0.76025257431149515")
    assert [v["element"] for v in best["designed"]] == [12, 19]
    assert best["designed"][0]["value"]["value"] == pytest.approx(1500000 * (1 + best["value"]["value"]))
    assert best["designed"][0]["unit"] == "lb ft^2" and d["units"]["system"] == "US" and d["schema"] == "antires/1"
    assert len(d["poles"]) == 4


def test_alpha_plain_output(capsys):
    status, out, _ = run(capsys, "alpha", "--elements", "12", "19", "--dof", "31", "--dps", "12")
    assert status == 0
    assert "rank(D) = 4" in out and "formal degree = 8" in out
    assert "-0.760252574311" in out and "antiresonance" in out and "cancelled" in out
    assert "element 12: EI1 1500000 lb ft^2 -> 359621.138533 lb ft^2" in out


def test_identically_zero_dof(capsys):
    status, out, _ = run(capsys, "alpha", "--elements", "12", "19", "--dof", "34")
    assert status == 0 and "identically zero" in out
    status, out, _ = run(capsys, "alpha", "--elements", "12", "19", "--dof", "34", "--json")
    assert json.loads(out)["identically_zero"] is True and json.loads(out)["roots"] == []


def test_no_realizable_root_exits_1(capsys):
    status, out, err = run(capsys, "alpha", "--elements", "12", "19", "--dof", "23", "--json")
    assert status == 1 and "no realizable" in err
    d = json.loads(out)  # the JSON is still printed, so the user sees why
    assert d["roots"] and not any(r["realizable"] for r in d["roots"])


@pytest.mark.parametrize("argv, culprit", [
    (["alpha", "--elements", "12", "99", "--dof", "31"], "element 99"),
    (["alpha", "--elements", "12", "19", "--dof", "45"], "DOF 45"),
    (["alpha", "--elements", "12", "19", "--dof", "31", "--omega", "nan"], "--omega"),
    (["alpha", "--elements", "12", "19", "--dof", "31", "--omega", "-60"], "--omega"),
    (["alpha", "--elements", "12", "19", "--dof", "31", "--rotor-speed", "0"], "--rotor-speed"),
    (["alpha", "--elements", "12", "19", "--dof", "31", "--dps", "0"], "--dps"),
    (["alpha", "--elements", "21", "--dof", "31", "--property", "mass"], "no mass"),
])
def test_bad_input_exits_2(capsys, argv, culprit):
    status, out, err = run(capsys, *argv)
    assert status == 2 and culprit in err and out == ""


def test_usage_error_exits_2(capsys):
    assert main(["alpha", "--dof", "31"]) == 2  # main returns the status; it does not raise SystemExit
    assert "--elements" in capsys.readouterr().err


def test_mass_and_frequency_options(capsys):
    status, out, _ = run(capsys, "alpha", "--elements", "14", "17", "--dof", "31", "--property", "mass",
                         "--omega", "55.5", "--rotor-speed", "27.75", "--json")
    d = json.loads(out)
    assert d["omega"]["exact"] == "111/2" and d["rotor_speed"]["exact"] == "111/4" and d["rank"] == 8
    assert d["omega"]["value"] == 55.5 and d["rotor_speed"]["text"] == "27.75"
    assert status in (0, 1)


def test_paper_json(capsys):
    status, out, _ = run(capsys, "paper", "--json", "--dps", "15")
    assert status == 0
    rows = json.loads(out)["examples"]
    fig6 = [r for r in rows if r["figure"] == "Fig. 6"]
    assert fig6[0]["printed"] == "-0.76" and fig6[0]["computed"].startswith("-0.76025")


def test_module_entry_point():
    p = subprocess.run([sys.executable, "-m", "antires_sym", "alpha", "--elements", "12", "19", "--dof", "31",
                        "--dps", "8", "--json"], capture_output=True, text=True, check=False)
    assert p.returncode == 0 and json.loads(p.stdout)["dof"] == 31
    p = subprocess.run([sys.executable, "-m", "antires_sym", "alpha", "--elements", "7", "--dof", "99"],
                       capture_output=True, text=True, check=False)
    assert p.returncode == 2 and "DOF 99" in p.stderr




def _decimal(q, digits):
    with mpmath.workdps(digits + 10):
        return mpmath.nstr(mpmath.mpf(int(q.numerator)) / int(q.denominator), digits, strip_zeros=False)


@pytest.mark.parametrize("opt, dof", [(["--point-mass", "37:1"], 33), (["--spring", "37:1e5"], 29),
                                      (["--spring", "33,41:1e5"], 35), (["--absorber", "37:4000:1"], 33)])
def test_beta_every_appendant_kind_on_the_helicopter(capsys, heli, host, opt, dof):
    # beta scales the whole appendant.  A one-DOF appendant has rank(H_BB) = 1: g_k is linear in beta, the
    # root rational, and the designed appendant attached by Method 2 (the bordered coupled solve, another
    # route) makes the DOF antiresonant exactly
    from sympy import QQ

    from antires_sym.cli._common import Parser, appendants_arg
    from antires_sym.cli.beta import add_parser
    from antires_sym.methods.appendant import couple

    status, out, _ = run(capsys, "beta", *opt, "--dof", str(dof), "--dps", "20", "--json")
    assert status == 0
    d = json.loads(out)
    (root,) = [r for r in d["roots"] if r["class"] == "antiresonance"]
    assert root["interval"][0] == root["interval"][1]  # a rational root, given exactly
    beta = QQ(*map(int, root["interval"][0]["exact"].split("/")))
    assert root["value"]["exact"] == root["interval"][0]["exact"]
    for v in root["designed"]:  # every value beta scales: exact beside its decimal
        base = QQ(*map(int, v["base"]["exact"].split("/")))
        assert QQ(*map(int, v["value"]["exact"].split("/"))) == beta * base
        assert v["value"]["text"] == _decimal(beta * base, 20).rstrip("0").rstrip(".")
    parser = Parser(prog="antires")
    add_parser(parser.add_subparsers())
    (a,) = appendants_arg(heli, parser.parse_args(["beta", *opt, "--dof", str(dof)]))
    assert couple(host, [a.scaled(beta)]).x[dof - 1] == 0
    status, text, _ = run(capsys, "beta", *opt, "--dof", str(dof), "--dps", "12")
    design_line = text.split("antiresonance")[1].split("\n")[1]
    assert status == 0 and not re.search(r"\d/\d", design_line)  # decimals, not 100-digit fractions
    first = root["designed"][0]
    value = _decimal(beta * QQ(first["base"]["exact"]), 12).rstrip("0").rstrip(".")
    assert f"{first['name']} = {value} {first['unit']}" in design_line


SPRINGS = """name = "two springs"
dofs = 2
[[spring]]
element = 1
dofs = [1, 2]
k = 100
[[spring]]
element = 2
dofs = [2]
k = 100
[[mass]]
dof = 1
m = 2
[[mass]]
dof = 2
m = "1/3"
[[load]]
dof = 1
value = 1
"""


def test_alpha_rational_design_printed_as_a_decimal(capsys, tmp_path):
    # x_1 = 0 where k1 + k2 (1 + alpha) = m2 w^2: alpha = 1/12 exactly, k2 -> 325/3
    path = tmp_path / "springs.toml"
    path.write_text(SPRINGS)
    argv = ["alpha", "--model", str(path), "--elements", "2", "--dof", "1", "--omega", "25", "--dps", "12"]
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "k 100 -> 108.333333333" in out and "325/3" not in out and "lb" not in out  # a "none" model: no units
    assert main(argv + ["--json"]) == 0
    (root,) = [r for r in json.loads(capsys.readouterr().out)["roots"] if r["class"] == "antiresonance"]
    (d,) = root["designed"]
    assert (d["value"]["text"], d["value"]["exact"], d["unit"]) == ("108.333333333", "325/3", "")
    assert [x["exact"] for x in root["interval"]] == ["1/12", "1/12"]


# -- the grammar (antires_sym/cli/_grammar.py) ----------------------------------------------------------

def test_lists_take_commas_spaces_and_ranges(capsys):
    outs = []
    for elements in (["12,19"], ["12", "19"], ["12", "19,19"][:1] + ["19"]):
        status, out, _ = run(capsys, "alpha", "--elements", *elements, "--dof", "31", "--dps", "8", "--json")
        assert status == 0
        outs.append(json.loads(out)["elements"])
    assert outs == [[12, 19]] * 3
    status, out, _ = run(capsys, "alpha", "--elements", "11-13,19", "--dof", "31", "--dps", "6", "--json")
    assert json.loads(out)["elements"] == [11, 12, 13, 19]
    from antires_sym.cli import build_parser

    p = build_parser()
    assert p.parse_args(["attach", "--absorber", "33:3600:1", "--dofs", "23-25", "31,33"]).dofs == \
        ("23", "24", "25", "31", "33")
    assert p.parse_args(["search", "--dof", "31", "--dof", "33-34"]).dof == ("31", "33", "34")
    groups = p.parse_args(["solve", "--elements", "12", "19:mass", "--elements", "15", "--dof", "31"]).groups
    assert groups == [("--elements", "12,19:mass"), ("--elements", "15")]


@pytest.mark.parametrize("argv, culprit", [
    (["alpha", "--elements", "12-x", "--dof", "31"], "expected element numbers"),
    (["alpha", "--elements", "19-12", "--dof", "31"], "runs downwards"),
    (["alpha", "--elements", "1-999999999", "--dof", "31"], "at most"),
    (["zeros", "--dof", "31", "--range", "0"], "expected LO:HI"),
])
def test_bad_lists_and_ranges_are_usage_errors(capsys, argv, culprit):
    status, out, err = run(capsys, *argv)
    assert status == 2 and culprit in err and out == ""


def test_no_abbreviated_options_and_json_usage_errors(capsys):
    """`--jso` is not `--json` (argparse's abbreviations are off in every command); a usage error under
    `--json` prints one JSON error object."""
    status, out, err = run(capsys, "alpha", "--elements", "12", "--dof", "31", "--jso")
    assert status == 2 and "unrecognized arguments: --jso" in err and out == ""
    assert "usage: antires alpha" in err  # the command's own usage, not the top level's
    status, out, err = run(capsys, "model", "--ran", "0:10")
    assert status == 2 and "--ran" in err
    status, out, err = run(capsys, "solve", "--elements", "12", "--json", "19x")
    d = json.loads(out)
    assert status == 2 and d == {"schema": "antires/1", "error": {"type": "UsageError", "exit": 2,
                                                                   "message": d["error"]["message"]}}
    assert "19x" in d["error"]["message"] and "antires solve --help" in d["error"]["message"]


@pytest.mark.parametrize("argv, note", [
    (["solve", "--group", "12", "--dof", "31"], "--group is now --elements"),
    (["zeros", "--dof", "31", "--range", "0", "40"], "--range LO HI is now --range LO:HI"),
    (["sweep", "--elements", "12", "--dof", "31", "--omega-range", "59", "61"], "--omega-range LO HI is now"),
    (["search", "--dof", "31", "--elements-from", "11-12"], "--elements-from is now --elements"),
    (["search", "--dof", "31", "--base-EI", "1e6", "--base-m0", "2", "--beam-elements", "3", "--base-mass", "4"],
     "--base-mass is now --base-point-mass"),
])
def test_old_spellings_work_with_a_note(capsys, argv, note):
    from antires_sym.cli import build_parser

    args = build_parser().parse_args(argv)
    err = capsys.readouterr().err
    assert f"antires: note: {note}" in err and "the old spelling goes in 0.3" in err
    assert len([line for line in err.splitlines() if note in line]) == 1
    if argv[0] == "search" and "--base-EI" in argv:
        assert (args.EI, args.mass, args.n_elements, args.base_point_mass) == ("1e6", "2", 3, "4")
    if argv[0] == "sweep":
        assert args.omega_range == ("59", "61")


def test_one_set_of_defaults():
    from antires_sym.cli import build_parser
    from antires_sym.cli._grammar import DPS, PROPERTY, WORKERS

    p = build_parser()
    for argv in (["alpha", "--elements", "12", "--dof", "31"], ["beta", "--point-mass", "33:1", "--dof", "31"],
                 ["attach"], ["solve"], ["verify", "--root", "1"], ["zeros", "--dof", "1"], ["model"],
                 ["sweep", "--elements", "1", "--dof", "1", "--omega-range", "1:2"], ["search", "--dof", "1"]):
        args = p.parse_args(argv)
        assert args.dps == DPS, argv
        if hasattr(args, "property"):
            assert args.property == PROPERTY, argv
        if hasattr(args, "workers"):
            assert args.workers == WORKERS, argv
    assert p.parse_args(["search", "--dof", "1", "--workers", "auto"]).workers is None  # one per core


def _subparsers():
    import argparse

    from antires_sym.cli import build_parser

    p = build_parser()
    (sub,) = [a for a in p._actions if isinstance(a, argparse._SubParsersAction)]
    return p, sub.choices


def test_every_help_ends_with_examples_that_parse(capsys):
    p, commands = _subparsers()
    for name, sp in commands.items():
        text = sp.format_help()
        lines = text.rstrip().splitlines()
        examples = [line.strip() for line in lines[lines.index("examples:") + 1:]]
        assert 2 <= len(examples) <= 3 and all(e.startswith(f"antires {name}") for e in examples), name
        for e in examples:
            p.parse_args(e.split()[1:])  # each example is valid command-line grammar
    assert "of the roots" not in commands["attach"].format_help().split("--dps")[1].split("\n  --")[0]


def test_a_model_without_units_prints_no_unit_names(capsys, monkeypatch):
    """An SI model never prints lb or slug; a "none" model prints no unit names; the helicopter prints lb, ft,
    slug."""
    import dataclasses

    from antires_sym.cli import _common
    from antires_sym.units import Units

    cases = (["alpha", "--model", "examples/cantilever.toml", "--elements", "2", "3", "--dof", "7"],
             ["beta", "--model", "examples/cantilever.toml", "--absorber", "3:2e4:10", "--dof", "7", "--omega", "30"],
             ["attach", "--model", "examples/cantilever.toml", "--point-mass", "7:2"],
             ["model", "--model", "examples/cantilever.toml"])
    for argv in cases:
        status, out, _ = run(capsys, *argv, "--dps", "8")
        assert status in (0, 1) and not re.search(r"\b(lb|slug|ft|kg|N/m)\b", out), argv
    real = _common.model_file
    monkeypatch.setattr(_common, "model_file", lambda args, w=None: dataclasses.replace(real(args, w),
                                                                                        units=Units("SI")))
    status, out, _ = run(capsys, *cases[1], "--dps", "8")
    assert "k = 38194.478 N/m, m = 19.097239 kg" in out and not re.search(r"\b(lb|slug|ft)\b", out)
    status, out, _ = run(capsys, *cases[0], "--dps", "8", "--json")
    d = json.loads(out)
    assert d["units"]["system"] == "SI" and {v["unit"] for r in d["roots"] for v in r.get("designed", ())} == {"N m^2"}
    status, out, _ = run(capsys, "beta", "--absorber", "33:3000:1", "--dof", "33", "--dps", "8")
    assert "k = 3000 lb/ft," in out and "m = 1 slug" in out


def test_a_constant_numerator_says_why_there_is_no_root(capsys):
    status, out, _ = run(capsys, "beta", "--absorber", "33:3000:1", "--dof", "31", "--dps", "8")
    assert status == 1
    assert "none: g_31 is a nonzero constant, so no beta makes DOF 31 antiresonant" in out
    assert "not realizable" not in out and "beta > 0" in out  # the poles: realizable / non-realizable


def test_dof_echo_never_repeats_itself(capsys, tmp_path):
    path = tmp_path / "two.toml"
    path.write_text(SPRINGS)
    status, out, _ = run(capsys, "alpha", "--model", str(path), "--elements", "2", "--dof", "1", "--omega", "25",
                         "--dps", "8")
    assert status == 0 and "DOF 1 (DOF 1)" not in out and re.search(r"; DOF 1\b", out)


def test_attach_frequencies_have_headers(capsys):
    status, out, _ = run(capsys, "attach", "--absorber", "33:3600:1", "--dofs", "31", "--frequencies", "--dps", "8")
    assert status == 0
    assert re.search(r"#\s+coupled \(rad/s\)\s+coupled \(Hz\)\s+host \(rad/s\)\s+host \(Hz\)", out)
    assert max(len(line) for line in out.splitlines()) <= 100


@pytest.mark.parametrize("argv", [["verify", "--poly=-2,0,1", "--root", "1.4142"],
                                  ["sweep", "--elements", "12,19", "--dof", "31", "--omega-range", "50:70",
                                   "--points", "3", "--dps", "8"]])
def test_text_output_fits_100_columns(capsys, argv):
    """verify's exact isolating interval (186 columns) and the sweep's title (116) were wider than 100."""
    status, out, _ = run(capsys, *argv)
    assert status in (0, 1) and max(len(line) for line in out.splitlines()) <= 100, out


def test_a_dof_number_with_leading_zeros_is_shown_as_the_number(capsys):
    # the header echoed the DOF as typed ("DOF 0031 (fuselage node 5 w)"); a label stays as typed
    code, out, _ = run(capsys, "zeros", "--dof", "0031")
    assert code == 0 and "DOF 31 (fuselage node 5 w)" in out.splitlines()[0], out.splitlines()[0]
    code, out, _ = run(capsys, "alpha", "--elements", "12", "19", "--dof", "fuselage node 5 w")
    assert "; DOF fuselage node 5 w" in out.splitlines()[1], out.splitlines()[1]


def test_a_command_imports_and_builds_only_its_own_parser():
    """`antires paper` imports paper's module alone: not the other nine commands', not the file readers or the
    executor (which their `--format` choices and `--workers` help load); its parse is that of the full parser."""
    import argparse

    from antires_sym.cli import COMMAND_NAMES, build_parser, command_of

    probe = ("import sys\nfrom antires_sym.cli import main\nmain(['-q', 'paper', '--help'])\n"
             "print(sorted(m for m in sys.modules if m.startswith(('antires_sym.cli.', 'antires_sym.io', "
             "'antires_sym.executor'))))")
    p = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True)
    assert p.stdout.splitlines()[-1] == str(["antires_sym.cli._common", "antires_sym.cli._grammar",
                                             "antires_sym.cli._options", "antires_sym.cli._printers",
                                             "antires_sym.cli.paper"])
    assert [command_of(a) for a in (["paper"], ["--debug", "-q", "zeros", "--dof", "1"], ["--quiet", "model"])] == \
        ["paper", "zeros", "model"]
    # the help, a misspelt or missing command, --, an unknown option first: every command's parser
    assert {command_of(a) for a in ([], ["--help"], ["-qh", "paper"], ["papers"], ["--", "paper"], ["--deb", "paper"],
                                    ["--version"], ["-q"])} == {None}

    def choices(parser):
        (sub,) = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
        return list(sub.choices)

    assert choices(build_parser()) == list(COMMAND_NAMES) and choices(build_parser("paper")) == ["paper"]
    for argv in (["paper", "--plots", "out", "--dps", "20"], ["zeros", "--dof", "31", "--range", "0", "40"],
                 ["-q", "search", "--dof", "31", "--workers", "auto"]):
        one, every = build_parser(command_of(argv)).parse_args(argv), build_parser().parse_args(argv)
        assert vars(one) == vars(every), argv


def test_the_command_modules_load_on_first_use():
    import antires_sym.cli as cli

    assert cli.search.__name__ == "antires_sym.cli.search" and hasattr(cli.search, "run")
    assert [m.__name__.rsplit(".", 1)[1] for m in cli.COMMANDS] == list(cli.COMMAND_NAMES)
    with pytest.raises(AttributeError, match="no attribute 'nope'"):
        cli.nope  # noqa: B018


def test_the_program_skips_tearing_down_the_libraries_at_exit():
    """`antires` as the program (main() reading sys.argv) freezes the collector's objects at the exit, so that the
    interpreter's finalization does not tear SymPy, NumPy and matplotlib down (0.4 s of `paper --plots`); a call
    main([...]) in a process that goes on does not."""
    probe = ("import atexit, gc, sys\n"
             "atexit.register(lambda: print('frozen at exit:', gc.get_freeze_count() > 0))  # runs after main's\n"
             "from antires_sym.cli import main\n"
             "sys.argv = ['antires', '--version']\n"
             "status = main(None if sys.argv[0] == 'antires' and {program} else ['--version'])\n"
             "print('frozen before exit:', gc.get_freeze_count() > 0)\n")
    for program in (True, False):
        p = subprocess.run([sys.executable, "-c", probe.format(program=program)], capture_output=True, text=True,
                           check=True)
        assert p.stdout.splitlines()[1:] == ["frozen before exit: False", f"frozen at exit: {program}"], p.stdout

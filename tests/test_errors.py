"""The one error path of the CLI and the atomic output helper.

Exit statuses: 0 ok, 1 no solution, 2 bad input, 3 internal error, 130 interrupted; with --json the
error is also a JSON object on stdout.  Output files are checked before any work and written
atomically (antires_sym._output).
"""

import json
import os
import signal
import subprocess
import sys
import time

import pytest

from antires_sym import _output
from antires_sym.cli import alpha, main
from antires_sym.errors import AntiresError, InputError, NoSolutionError, OutputError, PrecisionError

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def run(capsys, *argv):
    status = main(list(argv))
    out, err = capsys.readouterr()
    return status, out, err


def _raise(exc):
    def run(args):
        raise exc
    return run


# -- exit statuses -------------------------------------------------------------------------------

def test_exit_status_of_each_error_class():
    assert AntiresError.exit_status == InputError.exit_status == PrecisionError.exit_status == 2
    assert NoSolutionError.exit_status == 1 and OutputError.exit_status == 2


def test_internal_error_is_one_line_exit_3(capsys, monkeypatch):
    monkeypatch.setattr(alpha, "run", _raise(ZeroDivisionError("division by zero\nsecond line")))
    status, out, err = run(capsys, "alpha", "--elements", "12", "--dof", "31")
    assert status == 3 and out == ""
    lines = err.strip().splitlines()
    assert lines == ["antires: internal error: ZeroDivisionError: division by zero second line "
                     "(please report; --debug prints the traceback)"]


def test_debug_prints_the_traceback(capsys, monkeypatch):
    monkeypatch.setattr(alpha, "run", _raise(RuntimeError("boom")))
    for argv in (["--debug", "alpha"], ["alpha", "--debug"]):  # before or after the command
        status, out, err = run(capsys, *argv, "--elements", "12", "--dof", "31")
        assert status == 3 and "Traceback (most recent call last)" in err and "RuntimeError: boom" in err
        assert err.strip().splitlines()[-1].startswith("antires: internal error: RuntimeError: boom")


def test_keyboard_interrupt_exit_130(capsys, monkeypatch):
    monkeypatch.setattr(alpha, "run", _raise(KeyboardInterrupt()))
    status, out, err = run(capsys, "alpha", "--elements", "12", "--dof", "31")
    assert status == 130 and err.strip() == "antires: interrupted"
    status, out, err = run(capsys, "alpha", "--elements", "12", "--dof", "31", "--json")
    assert status == 130 and json.loads(out) == {
        "schema": "antires/1", "error": {"type": "Interrupted", "message": "interrupted", "exit": 130}}


@pytest.mark.parametrize("argv, kind, status", [
    (["alpha", "--elements", "12", "99", "--dof", "31", "--json"], "UnknownElementError", 2),
    (["alpha", "--elements", "12", "19", "--dof", "31", "--omega", "nan", "--json"], "InvalidValueError", 2),
    (["alpha", "--elements", "12", "19", "--json"], "UsageError", 2),
    (["alpha", "--elements", "12", "19", "--dof", "31", "--bogus", "--json"], "UsageError", 2),
])
def test_json_mode_errors_are_json(capsys, argv, kind, status):
    got, out, err = run(capsys, *argv)
    assert got == status and err  # the message is on stderr too
    e = json.loads(out)["error"]
    assert e["type"] == kind and e["exit"] == status and e["message"] in err


def test_json_mode_no_solution_adds_the_error_to_the_result(capsys):
    status, out, err = run(capsys, "alpha", "--elements", "12", "19", "--dof", "23", "--json", "--dps", "8")
    d = json.loads(out)  # one object: the result and the error
    assert status == 1 and d["roots"] and d["error"]["type"] == "NoSolutionError" and d["error"]["exit"] == 1


def test_json_internal_error(capsys, monkeypatch):
    monkeypatch.setattr(alpha, "run", _raise(TypeError("bad")))
    status, out, _ = run(capsys, "alpha", "--elements", "12", "--dof", "31", "--json")
    assert status == 3 and json.loads(out)["error"] == {"type": "TypeError", "message": "TypeError: bad",
                                                        "exit": 3}


def test_help_and_version_return_0(capsys):
    assert main(["--version"]) == 0 and "antires_sym" in capsys.readouterr().out
    assert main(["alpha", "--help"]) == 0 and "--elements" in capsys.readouterr().out


def test_negative_numbers_in_any_notation_are_values(capsys):
    # --EI -3e7 used to need "=": argparse took "-3e7" for an option
    status, _, err = run(capsys, "beta", "--beam", "29,30:37,38", "--EI", "-3e7", "--mass", "1", "--dof", "33")
    assert status == 2 and "--EI must be positive" in err
    status, out, _ = run(capsys, "verify", "--poly", "-2,0,1", "--root", "1.41421356", "--json")
    assert status == 0 and json.loads(out)["verified"] is True


def test_sigint_in_a_real_process_exits_130():
    """A real SIGINT during a long sweep: `interrupted`, status 130, no traceback."""
    env = dict(os.environ, PYTHONPATH=ROOT)
    p = subprocess.Popen([sys.executable, "-m", "antires_sym", "sweep", "--elements", "12", "19", "--dof", "31",
                          "--omega-range", "50:70", "--points", "100000", "--progress"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    first = p.stderr.readline()  # the progress's first line: the sweep is running
    assert first.startswith("antires sweep: "), first
    time.sleep(0.5)
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=60)
    assert p.returncode == 130, err
    assert "antires: interrupted" in err and "Traceback" not in err


@pytest.mark.parametrize("argv, status", [
    (("model",), 141), (("model", "--json"), 141),  # text as it goes / the JSON object written at the end
    (("verify", "--poly=1,2,1", "--root", "-1", "--json"), 141),
    (("alpha", "--elements", "12", "--dof", "31", "--json", "--bogus"), 2),  # a usage error keeps its status
])
def test_a_reader_that_leaves_early_is_not_an_error(argv, status):
    """`antires model --json | head`: the reader closes the pipe before the output is written."""
    env = dict(os.environ, PYTHONPATH=ROOT)
    r, w = os.pipe()
    os.close(r)  # the reader is gone before the command writes a byte
    try:
        p = subprocess.run([sys.executable, "-m", "antires_sym", *argv], stdout=w, stderr=subprocess.PIPE,
                           text=True, env=env, timeout=120)
    finally:
        os.close(w)
    assert p.returncode == status, p.stderr
    assert "Traceback" not in p.stderr and "internal error" not in p.stderr and "Exception ignored" not in p.stderr


# -- output files --------------------------------------------------------------------------------

def test_check_output_paths(tmp_path):
    assert _output.check_output(tmp_path / "a.png", suffixes=(".png",)) == str(tmp_path / "a.png")
    assert _output.check_output(tmp_path / "fig", default_suffix=".png") == str(tmp_path / "fig.png")
    for bad, msg in ((tmp_path, "is a directory"), (str(tmp_path) + os.sep, "is a directory"),
                     (tmp_path / "missing" / "a.png", "does not exist"), ("", "empty")):
        with pytest.raises(OutputError, match=msg):
            _output.check_output(bad)
    with pytest.raises(OutputError, match="names a folder"):
        _output.check_output(str(tmp_path / "new") + os.sep)  # "DIR/": no file name (was a hidden .png)
    with pytest.raises(OutputError, match="unsupported extension '.xyz'"):
        _output.check_output(tmp_path / "a.xyz", suffixes=_output.FIGURE_SUFFIXES)


@pytest.mark.skipif(os.geteuid() == 0, reason="root may write a read-only folder")
def test_check_output_read_only_folder(tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    try:
        with pytest.raises(OutputError, match="not writable"):
            _output.check_output(ro / "a.txt")
    finally:
        ro.chmod(0o700)


def test_atomic_write_keeps_the_old_file_on_failure(tmp_path):
    target = tmp_path / "out.json"
    target.write_text("old")
    with pytest.raises(KeyboardInterrupt), _output.atomic_write(target) as fh:
        fh.write("half of the new")
        raise KeyboardInterrupt
    assert target.read_text() == "old" and os.listdir(tmp_path) == ["out.json"]  # no temporary left
    with _output.atomic_write(target) as fh:
        fh.write("new")
    assert target.read_text() == "new" and os.listdir(tmp_path) == ["out.json"]
    umask = os.umask(0)
    os.umask(umask)
    assert target.stat().st_mode & 0o777 == 0o666 & ~umask  # as open() would make it, not mkstemp's 0600


def test_file_set_is_all_or_nothing(tmp_path):
    with pytest.raises(RuntimeError), _output.FileSet() as files:
        with files.open(tmp_path / "a.txt") as fh:
            fh.write("a")
        raise RuntimeError("the second file fails")
    assert os.listdir(tmp_path) == []
    files = _output.FileSet()
    with files.open(tmp_path / "a.txt") as fh:
        fh.write("a")
    with files.open(tmp_path / "c.txt") as fh:
        fh.write("c")
    (tmp_path / "c.txt").mkdir()  # the second rename will fail: a directory is in its way
    with pytest.raises(OutputError) as exc:
        files.commit()
    msg = str(exc.value)
    assert f"written: {tmp_path / 'a.txt'}" in msg and f"not written: {tmp_path / 'c.txt'}" in msg
    assert sorted(os.listdir(tmp_path)) == ["a.txt", "c.txt"] and (tmp_path / "c.txt").is_dir()


def test_plot_without_extension_reports_the_file_written(tmp_path, capsys):
    status, _, err = run(capsys, "alpha", "--elements", "12", "19", "--dof", "31", "--dps", "5",
                         "--plot", str(tmp_path / "name"))
    assert status == 0 and f"wrote {tmp_path / 'name.png'}" in err and os.listdir(tmp_path) == ["name.png"]


@pytest.mark.parametrize("target, msg", [
    ("x.foo", "unsupported extension '.foo'"),
    ("sub/", "names a folder"),
    ("missing/x.png", "does not exist"),
])
def test_bad_plot_paths_fail_before_any_work(tmp_path, capsys, monkeypatch, target, msg):
    monkeypatch.setattr(alpha, "run", _raise(AssertionError("the work started")))
    status, out, err = run(capsys, "alpha", "--elements", "12", "19", "--dof", "31",
                           "--plot", f"{tmp_path}{os.sep}{target}")  # pathlib would drop the "/"
    assert status == 2 and msg in err and os.listdir(tmp_path) == []


def test_sweep_plot_to_a_missing_folder_fails_first(capsys, monkeypatch, tmp_path):
    import antires_sym.sweep as sw

    monkeypatch.setattr(sw, "sweep", _raise(AssertionError("the sweep ran")))
    status, _, err = run(capsys, "sweep", "--elements", "12", "19", "--dof", "31", "--omega-range", "59", "61",
                         "--plot", str(tmp_path / "missing" / "x.png"))
    assert status == 2 and "does not exist" in err


def test_paper_plots_checked_before_the_work(tmp_path, capsys, monkeypatch):
    import antires_sym.paper as paper

    d = tmp_path / "figs"
    d.mkdir()
    (d / "fig7.png").mkdir()  # a target that is a directory (was: a traceback after writing some figures)
    monkeypatch.setattr(paper, "reproduce", _raise(AssertionError("the work started")))
    status, _, err = run(capsys, "paper", "--plots", str(d))
    assert status == 2 and "fig7.png" in err and "is a directory" in err
    assert os.listdir(d) == ["fig7.png"]
    f = tmp_path / "file"
    f.write_text("")
    status, _, err = run(capsys, "paper", "--plots", str(f))
    assert status == 2 and "not a directory" in err
    status, out, err = run(capsys, "paper", "--plots", "")  # was exit 0 with the tables and nothing written
    assert status == 2 and "directory name is empty" in err and out == ""


def test_tuned_absorber_is_antiresonant_for_every_beta(capsys):
    """A tuned absorber, K/M = w^2 at the response DOF was "Y_II singular"; beta cannot retune it (exact)."""
    from sympy import QQ

    from antires_sym.impedance import Receptance
    from antires_sym.methods.appendant import absorber, assemble_coupled
    from antires_sym.methods.design import Design, design_appendant
    from antires_sym.models import helicopter

    s = helicopter()
    a = design_appendant(s, absorber(33, 3600, 1), 33, 60, dps=10)
    assert a.tuned is not None and a.tuned.every_beta and a.response.identically_zero
    assert "DOF 33 is antiresonant for every beta > 0" in a.tuned.text()
    b = design_appendant(s, absorber(33, 3600, 1), 21, 60, dps=10)
    assert not b.tuned.every_beta and b.realizable == ()
    r = Design(absorber(33, 3600, 1)).response(s, 60)
    for beta in (QQ(1), QQ(7, 3)):  # the direct solve of the assembled structure, host and interior DOF
        x = Receptance(assemble_coupled(s, [absorber(33, 3600, 1).scaled(beta)]), 60).response().to_list()
        assert [v[0] for v in x] == list(r.at(beta))
    assert run(capsys, "beta", "--absorber", "33:3600:1", "--dof", "33")[0] == 0
    status, out, _ = run(capsys, "beta", "--absorber", "33:3600:1", "--dof", "33", "--json")
    d = json.loads(out)
    assert status == 0 and d["tuned"]["every_beta"] is True and d["identically_zero"] is True
    status, out, _ = run(capsys, "beta", "--absorber", "33:3600:1", "--dof", "21")
    assert status == 1 and "no beta makes DOF 21 antiresonant" in out


def test_rigid_body_modes_are_exactly_zero():
    """w_n of a rigid-body mode was a ball's midpoint (1e-7 .. 2.2e-6); K has 2 exact zero modes."""
    from antires_sym.methods.modification import Modification
    from antires_sym.models import helicopter
    from antires_sym.spillover import float_margins, margins

    s = helicopter()
    for sp in (margins(s, [Modification((12, 19), "mass")], [10**8], ["1/20"]),
               float_margins(s, [Modification((12, 19), "mass")], [10**8], ["1/20"])):
        lowest = sp.modes[:3]
        assert [float(r.omega) for r in lowest[:2]] == [0.0, 0.0] and float(lowest[2].omega) > 0
        assert lowest[0].text in ("0", "0.0")
    sp = margins(s, [Modification((12, 19), "mass")], [10**8], ["1/20"])
    assert sp.modes[1].text == "0" and sp.modes[0].lam.is_exact() and sp.modes[0].lam.is_zero()


def test_at_float_is_finite_next_to_a_pole():
    """at_float gave +-inf within ~1e-13 of a pole where the exact value is finite; now the
    quotient is evaluated exactly where float64 cannot tell the denominator from 0 (correctly rounded)."""
    from fractions import Fraction

    import numpy as np
    from sympy import Rational

    from antires_sym.methods.modification import Modification
    from antires_sym.models import helicopter
    from antires_sym.roots import isolate

    s = helicopter()
    r = Modification((12, 19)).response(s, 60)
    fr = Modification((12, 19)).response_float(s, 60)
    x = r[31]
    p = min((float(q.value) for q in isolate(x.denominator, 20) if q.is_real), key=lambda v: abs(v + 0.996))
    pts = [p]
    for _ in range(12):
        pts.append(np.nextafter(pts[-1], np.inf))
    pts = np.array(pts + [p + k * 1e-14 for k in range(-20, 21, 3)])
    y, rel = x.at_float(pts, bound=True)
    exact = [x.numerator.eval(Rational(Fraction(t))) / x.denominator.eval(Rational(Fraction(t))) for t in pts]
    assert np.isfinite(y).all()
    for v, e, b in zip(y, exact, rel):  # within the documented bound, here correctly rounded
        assert abs(Fraction(v) - Fraction(int(e.p), int(e.q))) <= b * abs(Fraction(int(e.p), int(e.q)))
    assert np.isfinite(fr.at_float(pts, dofs=[31])).all()
    assert np.isinf(x.at_float(np.array([0.0]))).sum() == 0


def test_verify_poly_beyond_python_int_digit_limit(capsys):
    """verify --poly=-1e-20000,1 was an internal error (Python's 4300-digit int-to-str limit)."""
    status, out, _ = run(capsys, "verify", "--poly=-1e-20000,1", "--root", "0")
    assert status == 0 and "|root - claimed| <= 1.01e-20000" in out
    status, out, _ = run(capsys, "verify", "--poly=-1e-20000,1", "--root", "0", "--json")
    assert status == 0 and [d["text"] for d in json.loads(out)["distance"]] == ["1.0e-20000", "1.01e-20000"]
    from sympy import QQ

    from antires_sym.cli.verify import _bound_text

    assert (_bound_text(QQ(1, 3), True), _bound_text(QQ(1, 3), False)) == ("0.334", "0.333")


@pytest.mark.parametrize("argv, culprit", [
    (["zeros", "--dof", "1_0", "--range", "0:50"], "DOF '1_0' is not a DOF"),
    (["zeros", "--dof", "\u0663\u0661", "--range", "0:50"], "is not a DOF"),
    (["zeros", "--dofs", "\u0663\u0661-\u0663\u0663", "--range", "0:50"], "is not a DOF"),
    (["alpha", "--elements", "1_2", "--dof", "31"], "--elements '1_2': expected element numbers"),
    (["alpha", "--elements", "\u0661\u0662", "--dof", "31"], "expected element numbers"),
    (["zeros", "--dof", "31", "--dps", "1_0"], "--dps: must be an integer"),
    (["zeros", "--dof", "31", "--dps", "\uff11\uff10"], "--dps: must be an integer"),
])
def test_dof_element_and_digit_numbers_are_ascii_digits(capsys, argv, culprit):
    # was: Python's int() read `1_0` as 10 and Arabic-Indic or full-width digits as numbers, so `--dof 1_0`
    # was DOF 10 (echoed "DOF 1_0"), `--elements 1_2` element 12, while --omega refused the same texts
    code, out, err = run(capsys, *argv)
    assert code == 2 and culprit in err


def test_dof_number_of_a_text_reads_ascii_digits_only():
    from antires_sym.errors import UnknownDOFError
    from antires_sym.models import helicopter

    s = helicopter()
    assert s.dof_number("31") == s.dof_number(" 31 ") == s.dof_number("+31") == 31
    for text in ("1_0", "\u0663\u0661", "\uff13\uff11"):
        with pytest.raises(UnknownDOFError, match="neither a DOF number"):
            s.dof_number(text)


@pytest.mark.parametrize("argv", [
    ["zeros", "--dof", "31", "--range", "0:50", "--max-megabytes", "\u0663\u0661"],
    ["zeros", "--dof", "31", "--range", "0:50", "--max-seconds", "1_0"],
    ["beta", "--absorber", "33:3600:1", "--dof", "31", "--n-elements", "\uff11\uff10"],
    ["sweep", "--elements", "12", "--dof", "31", "--omega-range", "50:60", "--points", "\u0663"],
])
def test_positive_numbers_of_options_are_ascii(capsys, argv):
    # was: float()/int() read them (31 MB, 10 s, 10 elements, 3 points) while --omega refused the same texts
    code, out, err = run(capsys, *argv)
    assert code == 2 and "must be a" in err and repr(argv[-1]) in err

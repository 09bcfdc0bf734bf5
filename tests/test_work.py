"""The long-work mechanism (antires_sym.work): limits refuse, estimates and progress are reported.

Nothing here measures speed (benchmarks do that): the estimates' numbers are only
compared with the limits, never with a clock.  The deadline of work without an
estimate (work.deadline) is checked against CPU time by design; its tests use work
that takes several times its limit.
"""

import json
import re
import time

import pytest

from antires_sym import work
from antires_sym.cli import main
from antires_sym.engines import banded
from antires_sym.errors import InputError, WorkLimitError
from antires_sym.impedance import Receptance
from antires_sym.models.chain import beam_chain


def test_limits_refuse_and_restore():
    e = work.Estimate("a task", seconds=50.0, megabytes=10.0)
    assert work.check(e, max_seconds=100) is e
    with work.limits(max_seconds=20):
        with pytest.raises(WorkLimitError, match="a task.*above the limit of 20 s"):
            work.check(e)
        with work.limits(max_megabytes=5):  # nested: the time limit stays in force
            assert work.current_limits() == (20.0, 5.0)
            with pytest.raises(WorkLimitError, match="above the limit of 5 MB"):
                work.check(work.Estimate("small", 1.0, 10.0))
        assert work.current_limits()[1] == work.DEFAULT_MAX_MEGABYTES
    assert work.current_limits()[0] == float("inf")
    with work.limits(max_seconds=float("inf")):
        work.check(work.Estimate("huge", 1e9, 1.0))


@pytest.mark.parametrize("bad", [0, -1, float("nan"), "10", True])
def test_limits_must_be_positive_numbers(bad):
    with pytest.raises(InputError, match="max_seconds"):
        with work.limits(max_seconds=bad):
            pass


def test_environment_limits(monkeypatch):
    monkeypatch.setenv("ANTIRES_MAX_SECONDS", "2.5")
    monkeypatch.setenv("ANTIRES_MAX_MEGABYTES", "64")
    assert work.current_limits() == (2.5, 64.0)
    with work.limits(max_seconds=7):  # an explicit limit wins over the environment
        assert work.current_limits() == (7.0, 64.0)
    monkeypatch.setenv("ANTIRES_MAX_SECONDS", "soon")
    with pytest.raises(InputError, match="ANTIRES_MAX_SECONDS='soon'"):
        work.current_limits()


def test_report_above_the_threshold_only():
    lines = []
    with work.reporting(lines.append):
        work.check(work.Estimate("quick", work.REPORT_SECONDS / 10, 1.0))
        assert lines == []
        work.check(work.Estimate("slow", 10 * work.REPORT_SECONDS, 1.0))
    assert len(lines) == 1 and lines[0].startswith("slow: about")


def test_progress_lines(monkeypatch):
    monkeypatch.setenv("ANTIRES_PROGRESS_INTERVAL", "0")  # a line at every update (antires_sym.progress)
    lines = []
    with work.reporting(lines.append):
        with work.start(work.Estimate("slow", 10 * work.REPORT_SECONDS, 1.0)) as p:
            p.update(0.25)
            p.update(0.5)
        with work.start(work.Estimate("quick", 0.01, 1.0)) as p:  # not reported: silent
            p.update(0.5)
    assert lines[0].startswith("slow: about")
    assert lines[1].startswith("slow: 25 %, ") and "elapsed" in lines[1] and "left" in lines[1]
    assert lines[2].startswith("slow: 50 %, ")
    assert lines[3].startswith("slow: done in")
    assert len(lines) == 4


def test_receptance_refused_before_any_work():
    s = beam_chain(150)  # N = 300: the banded exact path, estimated first
    rc = Receptance(s, 60)
    with work.limits(max_seconds=1e-6):
        with pytest.raises(WorkLimitError, match=r"Z\(w\) of .*exact solve: N = 300.*above the limit of 1e-06 s"):
            rc.response()
    assert rc.solves == 0 and rc._x0 is None
    e = banded.estimate(rc.Z, 7)
    assert e.method == "banded" and e.seconds > 0 and e.with_method("dense").seconds > 0


def test_cli_max_seconds(tmp_path, capsys):
    n = 150
    nodes = ", ".join(f"[{2 * i - 1 if i else 0}, {2 * i if i else 0}]" for i in range(n + 1))
    model = tmp_path / "chain.toml"
    model.write_text(f'name = "chain"\n[[chain]]\nnodes = [{nodes}]\nEI1 = 1.5e6\nEI2 = 0\nL = 4\nm0 = 1\n'
                     f'[[load]]\ndof = {2 * n - 1}\nvalue = 1\n')
    status = main(["alpha", "--model", str(model), "--elements", "75", "76", "--dof", str(2 * n - 1),
                   "--max-seconds", "0.000001"])
    err = capsys.readouterr().err
    assert status == 2 and "above the limit of 1e-06 s" in err and "N = 300" in err
    status = main(["alpha", "--model", str(model), "--elements", "75", "--dof", "1", "--max-seconds", "-3"])
    assert status == 2 and "argument --max-seconds: must be a number > 0, got '-3'" in capsys.readouterr().err


def test_beta_long_appendant_estimated_and_refused(capsys):
    # Method 3 with a 130-element beam (interior N = 258): one estimate of the whole command (the interior's
    # exact solve and the sensitivities), checked before any solve; a short beam needs none
    from antires_sym.cli.beta import method3_estimate
    from antires_sym.methods.appendant import beam
    from antires_sym.models import helicopter

    s = helicopter()
    assert method3_estimate(beam(s, (29, 30), (37, 38), 4, "3e7", "1"), 60) is None
    long = beam(s, (29, 30), (37, 38), 130, "3e7", "1")
    with_sens, design_only = method3_estimate(long, 60), method3_estimate(long, 60, sensitivities=False)
    assert "interior N = 258" in with_sens.task and with_sens.seconds > design_only.seconds > 0
    status = main(["beta", "--beam", "29,30:37,38", "--n-elements", "130", "--EI", "3e7", "--mass", "1",
                   "--dof", "33", "--max-seconds", "0.000001"])
    err = capsys.readouterr().err
    assert status == 2 and "Method 3 and the sensitivities with beam 29,30:37,38 (interior N = 258)" in err
    assert "above the limit of 1e-06 s" in err


def test_deadline_ticks_refuse_after_the_limit_only_inside_the_block():
    with work.limits(max_seconds=0.05):
        with work.deadline("a loop without an estimate"):
            work.tick()  # nothing spent yet
            t0 = time.process_time()
            with pytest.raises(WorkLimitError, match="a loop without an estimate: stopped after .* limit of 0.05 s"):
                while time.process_time() - t0 < 5:
                    sum(range(10**4))
                    work.tick()
        work.tick()  # outside the block: no deadline
    with work.deadline("no limit in force"):
        sum(range(10**5))
        work.tick()


def test_solve_elimination_stopped_by_max_seconds(capsys):
    # a 3 x 3 system on the helicopter: 0.3-0.4 s of CPU of exact elimination since the modular gcds over the
    # eliminant's number fields (it was about 2 s; a limit of 0.3 s then let it finish under some loads), which
    # has no estimate in advance: --max-seconds stops it while it runs, exit 2
    argv = ["solve", "--group", "12", "--group", "14:mass", "--group", "19", "--target", "31", "--target", "27",
            "--target", "37", "--omega", "60", "--dps", "15", "--max-seconds", "0.05"]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "exact elimination of 3 equations in alpha1, alpha2, alpha3: stopped after" in err


# -- issue 19: the environment's limits checked at the start; work without ticks stopped ----------

@pytest.mark.parametrize("name, value, match", [
    ("ANTIRES_MAX_SECONDS", "-5", r"ANTIRES_MAX_SECONDS='-5' must be a positive number"),
    ("ANTIRES_MAX_MEGABYTES", "lots", r"ANTIRES_MAX_MEGABYTES='lots' is not a number"),
    ("ANTIRES_MAX_MEGABYTES", "nan", r"must be a positive number"),
    ("ANTIRES_MAX_SECOND", "5", r"ANTIRES_MAX_SECOND is not a limit of antires \(known: ANTIRES_MAX_SECONDS"),
])
def test_bad_environment_limits_are_refused_at_the_start(monkeypatch, capsys, name, value, match):
    """They were ignored unless a limit was consulted: `verify` of a quadratic never consults one."""
    monkeypatch.setenv(name, value)
    status = main(["verify", "--poly=-2,0,1", "--root", "1.414", "--json"])
    out, err = capsys.readouterr()
    assert status == 2 and re.search(match, err), err
    assert json.loads(out)["error"]["exit"] == 2
    with pytest.raises(InputError, match=match):
        work.check_environment()
    monkeypatch.delenv(name)
    work.check_environment()
    monkeypatch.setenv("ANTIRES_MAX_SECONDS", "inf")  # no limit, explicitly: fine
    work.check_environment()


def test_deadline_with_interrupt_stops_work_that_never_ticks():
    """`antires model` runs code of other modules that calls no tick(): a CPU-time timer stops it."""
    t = time.process_time()
    with pytest.raises(WorkLimitError, match=r"a busy loop: stopped after 0.2 s of CPU time"):
        with work.limits(max_seconds=0.2), work.deadline("a busy loop", interrupt=True):
            while time.process_time() - t < 30:
                pass
    assert time.process_time() - t < 5
    import signal

    assert signal.getitimer(signal.ITIMER_PROF) == (0.0, 0.0)  # disarmed on the way out
    with work.deadline("no limit", interrupt=True):  # no limit in force: no timer
        assert signal.getitimer(signal.ITIMER_PROF) == (0.0, 0.0)

    swallowed = []
    t = time.process_time()
    with pytest.raises(WorkLimitError):  # code that catches the error once is stopped again a CPU second later
        with work.limits(max_seconds=0.2), work.deadline("a stubborn loop", interrupt=True):
            while time.process_time() - t < 30:
                try:
                    while time.process_time() - t < 30:
                        pass
                except WorkLimitError:
                    if swallowed:
                        raise
                    swallowed.append(time.process_time() - t)
    assert len(swallowed) == 1 and time.process_time() - t < 8


def test_a_huge_max_seconds_arms_no_timer(capsys):
    """`model --max-seconds 1e40` was an internal error (OverflowError from setitimer: timestamp out of range
    for time_t); a limit beyond about 32 years never trips, and the work runs."""
    from antires_sym import work

    with work.limits(max_seconds=1e40), work.deadline("work", interrupt=True):
        assert sum(range(10)) == 45
    assert main(["model", "--max-seconds", "1e40"]) == 0 and "N = 44 DOF" in capsys.readouterr().out

"""Progress reaches the person waiting: a bar on a terminal, a line every few seconds elsewhere, none with --quiet;
a search stopped early prints what it finished and the exact --resume command.

No test asserts a duration: the plain lines are tested with a fake clock, the heartbeat by polling with a
generous bound, the subprocesses with ``$ANTIRES_PROGRESS_INTERVAL=0`` (a line at every step), on content only.
"""

import io
import json
import os
import re
import shlex
import subprocess
import sys
import time

import pytest

from antires_sym import executor, progress, work
from antires_sym.cli import main
from antires_sym.errors import InputError
from antires_sym.progress import Bar

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SEARCH = ["search", "--dof", "31", "--elements", "11-15", "--pairs-symmetric", "--property", "stiffness",
          "--workers", "0", "--batch-size", "1", "--margins", "none", "--dps", "10", "--top", "3"]
LINE = re.compile(r"^antires search: (\d+)/5 batches, (\d+) %, \d+ s elapsed, about \d+ s left$")


class Clock:
    def __init__(self):
        self.t = 100.0

    def __call__(self):
        return self.t


def lines_bar(**kw):
    out, clock = [], Clock()
    return Bar("task", mode="lines", file=out.append, clock=clock, heartbeat=False, **kw), out, clock


def test_plain_lines_come_at_most_every_interval_with_counts_percent_and_time_left():
    bar, out, clock = lines_bar(unit="points", interval=5.0)
    clock.t += 1.0
    bar(1, 10)  # before FIRST_LINE: silent
    assert out == []
    clock.t += 1.5
    bar(2, 10, "w = 3.5  ETA 12 s")  # 2.5 s: the first line; the caller's ETA replaced by the bar's own
    clock.t += 1.0
    bar(3, 10)  # 1 s after the last line: silent
    clock.t += 4.5
    bar(5, 10)
    clock.t += 7.0
    bar(10, 10)
    assert out == ["task: 2/10 points, 20 %, 2 s elapsed, about 10 s left (w = 3.5)",
                   "task: 5/10 points, 50 %, 8 s elapsed, about 8 s left",
                   "task: 10/10 points, done in 15 s"]
    bar(10, 10)  # after the end: nothing more
    assert len(out) == 3


def test_short_work_writes_nothing():
    bar, out, clock = lines_bar()
    for i in range(1, 4):
        clock.t += 0.1
        bar(i, 3)
    assert out == []


def test_fraction_pulse_and_done_lines():
    bar, out, clock = lines_bar(interval=5.0)
    with bar:
        clock.t += 3.0
        bar.update(0.25)
        clock.t += 6.0
        bar.update(1.0)  # the end of a fraction-driven task is the block's end
    assert out == ["task: 25 %, 3 s elapsed, about 9 s left", "task: done in 9 s"]
    bar, out, clock = lines_bar(interval=5.0)
    clock.t += 2.5
    bar.pulse("step 1")
    assert out == ["task: 2 s elapsed (step 1)"]
    bar, out, clock = lines_bar(interval=5.0, eta=False, unit="steps")
    clock.t += 3.0
    bar(1, 4, "figures")
    assert out == ["task: 1/4 steps, 25 %, 3 s elapsed (figures)"]


def test_an_error_writes_no_done_line():
    bar, out, clock = lines_bar(interval=0.0)
    with pytest.raises(ZeroDivisionError), bar:
        bar.update(0.5)
        clock.t += 10
        raise ZeroDivisionError
    assert out == ["task: 50 %, 0 s elapsed, about 0 s left"]


def test_heartbeat_repeats_the_state_while_one_step_is_long():
    out = []
    bar = Bar("task", unit="steps", mode="lines", file=out.append, interval=0.05)
    bar(0, 2, "a slow step")
    deadline = time.monotonic() + 30  # generous: the thread only needs to be scheduled
    while len(out) < 2 and time.monotonic() < deadline:
        time.sleep(0.02)
    bar(2, 2)
    assert len(out) >= 3, out
    assert all(line.startswith("task: 0/2 steps, 0 %, ") and line.endswith("elapsed (a slow step)")
               for line in out[:-1]) and out[-1].startswith("task: 2/2 steps, done in ")
    assert bar._stop.is_set()


def test_a_stream_gets_the_prefix_and_reporting_none_silences_every_bar(monkeypatch):
    buf = io.StringIO()
    bar = Bar("search", unit="batches", mode="auto", file=buf, interval=0.0, heartbeat=False)
    assert bar.mode == "lines"  # a StringIO is not a terminal
    bar(1, 2)
    assert buf.getvalue() == "antires search: 1/2 batches, 50 %, 0 s elapsed, about 0 s left\n"
    monkeypatch.setenv("ANTIRES_PROGRESS_INTERVAL", "0")
    with work.reporting(None):
        bar = Bar("quiet")
        bar(1, 2)
        with work.start(work.Estimate("slow", 10 * work.REPORT_SECONDS, 1.0)) as p:
            p.update(0.5)
        with work.deadline("unknown length"):
            pass
    assert bar.file is None and not bar._written


def test_a_terminal_gets_a_tqdm_bar():
    class Tty(io.StringIO):
        def isatty(self):
            return True

    tty = Tty()
    bar = executor.ProgressBar(tty, label="sweep", unit="points")
    assert bar.mode == "bar"
    for i in range(1, 4):
        bar(i, 3, f"w = {i}  ETA 1 s")
    text = tty.getvalue()
    assert "\r" in text and "sweep" in text and "3/3" in text and "100%" in text and "w = 3" in text
    assert "ETA" not in text


def test_work_progress_lines(monkeypatch):
    monkeypatch.setenv("ANTIRES_PROGRESS_INTERVAL", "0")
    lines = []
    with work.reporting(lines.append):
        with work.start(work.Estimate("slow", 10 * work.REPORT_SECONDS, 1.0)) as p:
            p.update(0.25)
            p.update(0.5)
        with work.start(work.Estimate("quick", 0.01, 1.0)) as p:  # not reported: silent
            p.update(0.5)
    assert lines[0].startswith("slow: about")
    assert re.fullmatch(r"slow: 25 %, \d+ s elapsed, about \d+ s left", lines[1]), lines
    assert re.fullmatch(r"slow: 50 %, \d+ s elapsed, about \d+ s left", lines[2]), lines
    assert lines[3].startswith("slow: done in") and len(lines) == 4


def test_the_interval_comes_from_the_environment(monkeypatch):
    monkeypatch.setenv("ANTIRES_PROGRESS_INTERVAL", "0.5")
    assert progress.line_interval() == 0.5 and Bar("x", file=[].append).interval == 0.5
    monkeypatch.delenv("ANTIRES_PROGRESS_INTERVAL")
    assert progress.line_interval() == progress.LINE_INTERVAL == 5.0
    for bad in ("soon", "-1", "inf", "nan"):
        monkeypatch.setenv("ANTIRES_PROGRESS_INTERVAL", bad)
        with pytest.raises(InputError, match="ANTIRES_PROGRESS_INTERVAL"):
            progress.line_interval()
    with pytest.raises(ValueError, match="progress mode"):
        Bar("x", mode="widget")


def _antires(args, **env):
    e = dict(os.environ, PYTHONPATH=ROOT + os.pathsep + os.environ.get("PYTHONPATH", ""), **env)
    return subprocess.run([sys.executable, "-m", "antires_sym", *args], capture_output=True, text=True, env=e,
                          timeout=600, cwd=ROOT)


def test_cli_progress_reaches_a_redirected_stderr_and_quiet_silences_it():
    # stderr is a pipe (as in a file, a CI log or Jupyter's !antires): plain lines, one per step with interval 0
    run = _antires(SEARCH, ANTIRES_PROGRESS_INTERVAL="0")
    assert run.returncode == 0, run.stderr
    lines = run.stderr.splitlines()
    steps = [LINE.match(line) for line in lines[:-1]]
    assert steps and all(steps), lines
    counts = [int(m.group(1)) for m in steps]
    assert counts == sorted(counts) and counts[0] >= 1 and counts[-1] <= 4
    assert lines[-1].startswith("antires search: 5/5 batches, done in ")
    assert "\r" not in run.stderr and "\x1b" not in run.stderr
    quiet = _antires(SEARCH + ["--quiet"], ANTIRES_PROGRESS_INTERVAL="0")
    assert quiet.returncode == 0 and quiet.stderr == "" and quiet.stdout == run.stdout.replace(
        _elapsed(run.stdout), _elapsed(quiet.stdout))
    before = _antires(["--quiet"] + SEARCH + ["--json"], ANTIRES_PROGRESS_INTERVAL="0")  # before the command too
    assert before.returncode == 0 and before.stderr == "" and json.loads(before.stdout)["complete"]
    no = _antires(SEARCH + ["--no-progress"], ANTIRES_PROGRESS_INTERVAL="0")
    assert no.returncode == 0 and no.stderr == ""


def _elapsed(text):
    return re.search(r"0 resumed, [0-9.]+ s", text).group(0)


def test_quiet_is_an_option_of_every_command(capsys):
    from antires_sym.cli import build_parser

    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    for name, p in sub.choices.items():
        assert "--quiet" in p._option_string_actions, name
    assert main(["zeros", "--dof", "31", "--range", "0:30", "--dps", "8", "--quiet"]) == 0
    assert capsys.readouterr().err == ""


def test_a_search_stopped_at_max_seconds_prints_its_table_and_the_exact_resume_command(capsys, tmp_path):
    out = str(tmp_path / "run")
    assert main(SEARCH + ["--out", out, "--max-seconds", "1e-9"]) == 2
    text, err = capsys.readouterr()
    assert "[INTERRUPTED: finished batches only]" in text and "1 batch computed serially" in text
    hint = re.search(r"continue \(without --max-seconds\) with: (antires .*)$", err, re.M)
    assert hint, err
    cmd = shlex.split(hint.group(1))
    assert cmd == ["antires"] + SEARCH + ["--resume", out]
    assert "stopped at --max-seconds: 1 of 5 batches finished" in err
    assert main(cmd[1:]) == 0
    resumed, _ = capsys.readouterr()
    assert "4 batches computed serially in this process, 1 resumed" in resumed
    fresh_dir = str(tmp_path / "fresh")
    assert main(SEARCH + ["--out", fresh_dir]) == 0
    fresh, _ = capsys.readouterr()
    assert resumed.splitlines()[:-2] == fresh.splitlines()[:-2]  # the table (the lines of paths and times differ)
    for name in ("results.jsonl", "results.csv"):
        with open(os.path.join(out, name)) as a, open(os.path.join(fresh_dir, name)) as b:
            assert a.read() == b.read()


def test_a_search_stopped_without_out_says_how_to_keep_its_batches(capsys):
    assert main(SEARCH + ["--max-seconds", "1e-9"]) == 2
    text, err = capsys.readouterr()
    assert "[INTERRUPTED: finished batches only]" in text
    assert "nothing is kept to resume from: run with --out DIR" in err


def test_an_interrupted_search_prints_the_exact_resume_command(capsys, tmp_path, interrupt_search):
    interrupt_search(3)
    out = str(tmp_path / "run")
    assert main(SEARCH + ["--out=" + out]) == 130
    _, err = capsys.readouterr()
    hint = re.search(r"kept in \S+; continue with: (antires .*)$", err, re.M)
    assert hint and shlex.split(hint.group(1)) == ["antires"] + SEARCH + ["--resume", out], err


def test_python_progress_true_and_the_heartbeat_stops_with_an_error(heli, monkeypatch):
    from antires_sym.methods.modification import Modification
    from antires_sym.sweep import sweep

    monkeypatch.setenv("ANTIRES_PROGRESS_INTERVAL", "0")
    lines = []
    with work.reporting(lines.append):
        sweep(heli, Modification((12, 19)), 31, ["59", "60"], dps=6, progress=True)
    assert lines[-1].startswith("sweep: 2/2 points, done in ") and lines[0].startswith("sweep: 1/2 points, 50 %")
    bars = []
    real_init = Bar.__init__

    def keep(self, *a, **kw):
        real_init(self, *a, **kw)
        bars.append(self)

    monkeypatch.setattr(Bar, "__init__", keep)
    import antires_sym.sweep as sweep_mod

    def fail(ctx, payload):
        if payload[0] == 1:
            raise RuntimeError("a failing point")
        return real_batch(ctx, payload)

    real_batch = sweep_mod.driver._batch
    monkeypatch.setattr(sweep_mod.driver, "_batch", fail)
    with work.reporting([].append), pytest.raises(RuntimeError, match="a failing point"):
        sweep(heli, Modification((12, 19)), 31, ["59", "60", "61"], dps=6, progress=True)
    assert bars and all(b.closed and b._stop.is_set() for b in bars)


def test_work_of_no_estimate_shows_its_elapsed_time(monkeypatch):
    # work.deadline (solve's elimination): no fraction is known, the heartbeat writes the elapsed time
    monkeypatch.setattr(progress, "FIRST_LINE", 0.0)
    monkeypatch.setenv("ANTIRES_PROGRESS_INTERVAL", "0.05")
    lines = []
    with work.reporting(lines.append), work.deadline("exact elimination of g"):
        deadline = time.monotonic() + 30
        while not lines and time.monotonic() < deadline:
            time.sleep(0.02)
    assert lines and all(re.fullmatch(r"exact elimination of g: \d+ s elapsed", ln) for ln in lines[:-1]), lines
    assert lines[-1].startswith("exact elimination of g: done in ")
    with work.reporting(lines.append), work.deadline("a search", progress=False):
        pass
    assert not any(ln.startswith("a search") for ln in lines)

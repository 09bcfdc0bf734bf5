"""What the package writes and how it stops: checkpoints with checksums, whole result files, SIGTERM, stdout, Dask.

Issue 19's "lost data" and "crashes" of the output side: each test fails without its fix.
"""

import hashlib
import json
import os
import signal
import socket
import stat
import subprocess
import sys
import threading
import time

import pytest

from antires_sym import executor
from antires_sym._output import FileSet, atomic_write, check_output, save_figure
from antires_sym.cli import EXIT_IO, EXIT_TERMINATED, main
from antires_sym.errors import InputError, OutputError
from antires_sym.io import load_structure
from antires_sym.search import candidates, search

ROOT = os.path.join(os.path.dirname(__file__), "..")
EXAMPLE = os.path.join(ROOT, "examples", "cantilever.toml")
KW = dict(dofs=[7], ws=["60"], margins="none", batch_size=3, dps=8)
ENV = {**os.environ, "PYTHONPATH": os.path.abspath(ROOT)}


@pytest.fixture(scope="module")
def cantilever():
    return load_structure(EXAMPLE)


@pytest.fixture(scope="module")
def fresh(cantilever, tmp_path_factory):
    """A complete run with --out: its rows and the bytes of every file it wrote."""
    out = str(tmp_path_factory.mktemp("fresh") / "run")
    res = search(cantilever, candidates(cantilever), out=out, **KW)
    return res, _files(out)


def _files(out):
    return {os.path.relpath(os.path.join(d, n), out): open(os.path.join(d, n), "rb").read()
            for d, _, names in os.walk(out) for n in names}


def _run(cantilever, out, **kw):
    return search(cantilever, candidates(cantilever), out=out, **{**KW, **kw})


def _batch(out, k=1):
    folder = os.path.join(out, "batches")
    return os.path.join(folder, sorted(os.listdir(folder))[k])


def _rehash(path, edit):
    """Edit the rows of a batch file and give it a header that matches (a damage no checksum catches)."""
    head, *rows = open(path).read().splitlines(keepends=True)
    rows = edit(rows)
    body = "".join(rows)
    header = {**json.loads(head), "rows": len(rows), "sha256": hashlib.sha256(body.encode()).hexdigest()}
    open(path, "w").write(json.dumps(header) + "\n" + body)


def _flip_digit(text):
    i = text.index('"value": "') + len('"value": "') + 2
    return text[:i] + ("7" if text[i] != "7" else "3") + text[i + 1:]


def _edit(path, fn):
    text = open(path).read()
    open(path, "w").write(fn(text))


DAMAGES = {
    "empty": lambda p: open(p, "w").close(),
    "truncated": lambda p: os.truncate(p, os.path.getsize(p) // 2),
    "binary": lambda p: open(p, "wb").write(bytes(range(256)) * 4),
    "a changed digit": lambda p: _edit(p, _flip_digit),
    "a row dropped": lambda p: _edit(p, lambda t: "".join(t.splitlines(keepends=True)[:-1])),
    "no header (format 1)": lambda p: _edit(p, lambda t: "".join(t.splitlines(keepends=True)[1:])),
    "wrong keys, checksum made to match": lambda p: _rehash(p, lambda rows: [r.replace('"value"', '"valve"')
                                                                              for r in rows]),
    "another batch's file": lambda p: _edit(p, lambda t: open(_batch(os.path.dirname(os.path.dirname(p)), 0)).read()),
}


REASONS = {"empty": "it is empty", "truncated": "truncated", "binary": "not UTF-8 text",
           "a changed digit": "its checksum does not match its rows", "a row dropped": "checksum does not match",
           "no header (format 1)": "its first line is not a checkpoint header",
           "wrong keys, checksum made to match": "a row cannot be read (KeyError: 'value')",
           "another batch's file": "it holds batch 'p0000-c000000'"}


@pytest.mark.parametrize("damage", list(DAMAGES))
def test_resume_recomputes_a_damaged_batch_and_names_it(cantilever, fresh, tmp_path, damage):
    # was: an empty file taken as a finished batch (rows missing, exit 0), a truncated, binary or wrong-key
    # one an internal error (exit 3), a changed digit merged without a word
    out = str(tmp_path / "run")
    _run(cantilever, out)
    path = _batch(out)
    DAMAGES[damage](path)
    notes = []
    res = _run(cantilever, out, resume=True, note=notes.append)
    name = "batches/" + os.path.basename(path)
    assert REASONS[damage] in notes[0]
    assert len(notes) == 1 and name in notes[0] and "damaged" in notes[0] and "computing that batch again" in notes[0]
    assert res.report.done == 1 and res.report.skipped == res.report.total - 1
    assert res.rows == fresh[0].rows
    assert _files(out) == fresh[1]  # byte-identical to a fresh run: batches, manifest, results


def test_resume_refuses_a_batch_it_cannot_replace(cantilever, tmp_path):
    out = str(tmp_path / "run")
    _run(cantilever, out)
    path = _batch(out)
    os.remove(path)
    os.mkdir(path)
    with pytest.raises(InputError, match=r"batches/p0000-c000003\.jsonl is a directory, not a regular file: it "
                                         r"cannot be replaced .*; remove it"):
        _run(cantilever, out, resume=True)
    os.rmdir(path)
    os.mkfifo(path)
    args = ["search", "--model", EXAMPLE, "--dof", "7", "--workers", "0", "--margins", "none", "--property", "both",
            "--batch-size", "3",
            "--dps", "8", "--max-size", "1", "--resume", out]
    proc = subprocess.run([sys.executable, "-m", "antires_sym", *args], capture_output=True, text=True,
                          timeout=120, env=ENV)  # a FIFO would block a reader: refused before it is opened
    assert proc.returncode == 2 and "is a FIFO (named pipe), not a regular file" in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1 and stat.S_ISFIFO(os.stat(path).st_mode)


MANIFESTS = {
    "[]": (b"[]", "it is a JSON list, not an object"),
    "empty": (b"", "it is not JSON"),
    "binary": (bytes(range(200, 256)), "not UTF-8 text"),
    "truncated": (None, "it is not JSON"),
    "a changed digit": ("digit", "its checksum does not match"),
    "format 1 (no checksum)": ("old", "no checksum: written by an earlier version"),
    "a number": (b"3", "it is a JSON int, not an object"),
}


@pytest.mark.parametrize("case", list(MANIFESTS))
def test_a_damaged_manifest_is_a_named_error(cantilever, tmp_path, capsys, case):
    # was: exit 3 (an internal error) for `[]`, a crash or silent use for the others
    out = str(tmp_path / "run")
    _run(cantilever, out)
    path = os.path.join(out, "manifest.json")
    text, msg = MANIFESTS[case]
    if text is None:
        text = open(path, "rb").read()[:40]
    elif text == "digit":
        text = open(path, "rb").read().replace(b'"batches": 4', b'"batches": 5')
    elif text == "old":
        d = json.load(open(path))
        text = json.dumps({k: d[k] for k in ("kind", "fingerprint", "batches", "parameters")}).encode()
    open(path, "wb").write(text)
    with pytest.raises(InputError, match="manifest.json is damaged") as info:
        _run(cantilever, out, resume=True)
    assert msg in str(info.value) and "start the run again with a new --out" in str(info.value)
    args = ["search", "--model", EXAMPLE, "--dof", "7", "--workers", "0", "--margins", "none", "--batch-size", "3",
            "--dps", "8", "--resume", out]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "manifest.json is damaged" in err and msg in err


def test_result_files_only_when_complete(cantilever, fresh, tmp_path):
    # was: after Ctrl-C, results.csv/.jsonl held the finished rows under their final names, with no marker
    out = str(tmp_path / "run")
    calls = []

    def progress(i, n, text):
        calls.append(i)
        if len(calls) == 2:
            raise KeyboardInterrupt

    with pytest.raises(executor.Interrupted):
        _run(cantilever, out, progress=progress)
    assert sorted(os.listdir(out)) == ["batches", "manifest.json"]
    manifest = json.load(open(os.path.join(out, "manifest.json")))
    assert manifest["status"] == "incomplete" and manifest["results"] == {}
    _run(cantilever, out, resume=True)
    manifest = json.load(open(os.path.join(out, "manifest.json")))
    assert manifest["status"] == "complete"
    for name in ("results.jsonl", "results.csv"):
        data = open(os.path.join(out, name), "rb").read()
        assert manifest["results"][name] == {"sha256": hashlib.sha256(data).hexdigest(), "bytes": len(data)}
    assert _files(out) == fresh[1]
    # a complete run whose batch is found damaged is incomplete again until that batch is computed
    DAMAGES["truncated"](_batch(out))
    calls.clear()

    def stop(i, n, text):
        raise KeyboardInterrupt

    with pytest.raises(executor.Interrupted):
        _run(cantilever, out, resume=True, progress=stop)
    assert "results.jsonl" not in os.listdir(out)
    assert json.load(open(os.path.join(out, "manifest.json")))["status"] == "incomplete"


def test_out_layout_is_checked_before_any_work(tmp_path, capsys):
    # was: an existing `batches` file under --out: an internal error (FileExistsError) after loading the model
    out = tmp_path / "run"
    out.mkdir()
    (out / "batches").write_text("not a folder")
    args = ["search", "--model", "/nonexistent/model.toml", "--dof", "7", "--workers", "0"]
    assert main(args + ["--out", str(out)]) == 2  # the model (missing) is never read
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "batches' exists and is not a directory" in err
    (out / "batches").unlink()
    (out / "batches").mkdir()
    (out / "batches" / "p0000-c000000.jsonl").write_text("{}\n")
    assert main(args + ["--out", str(out)]) == 2
    assert "holds files of an earlier run but there is no manifest.json" in capsys.readouterr().err
    os.mkfifo(out / "results.csv")
    (out / "batches" / "p0000-c000000.jsonl").unlink()
    assert main(args + ["--out", str(out)]) == 2
    assert "results.csv' exists and is a FIFO (named pipe), not a regular file" in capsys.readouterr().err


# -- special output targets ----------------------------------------------------------------

@pytest.fixture
def fifo(tmp_path):
    path = tmp_path / "fig.png"
    os.mkfifo(path)
    return str(path)


def test_plot_onto_a_fifo_or_a_device_is_refused(fifo, tmp_path, capsys):
    # was: `--plot FIFO` (or a link to /dev/null) replaced by a regular file
    device = tmp_path / "null.png"
    device.symlink_to(os.devnull)
    for path, kind in ((fifo, "a FIFO (named pipe)"), (str(device), "a character device")):
        assert main(["alpha", "--elements", "12", "19", "--dof", "31", "--plot", path]) == 2
        err = capsys.readouterr().err
        assert f"{path!r} exists and is {kind}, not a regular file: it is never replaced" in err
    assert stat.S_ISFIFO(os.stat(fifo).st_mode) and os.path.islink(device)
    with pytest.raises(OutputError, match="FIFO"):  # the library's writers check again when they write
        with atomic_write(fifo) as fh:
            fh.write("x")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = plt.figure()
    with pytest.raises(OutputError, match="FIFO"):
        save_figure(fig, fifo)
    with pytest.raises(OutputError, match="FIFO"), FileSet() as files:
        files.figure(fig, fifo)
    plt.close(fig)
    assert stat.S_ISFIFO(os.stat(fifo).st_mode) and sorted(os.listdir(tmp_path)) == ["fig.png", "null.png"]


def test_a_link_to_a_regular_file_is_followed(tmp_path):
    real = tmp_path / "real.json"
    real.write_text("old")
    link = tmp_path / "link.json"
    link.symlink_to(real)
    with atomic_write(check_output(str(link))) as fh:
        fh.write("new")
    assert os.path.islink(link) and real.read_text() == "new" and sorted(os.listdir(tmp_path)) == \
        ["link.json", "real.json"]


# -- signals ------------------------------------------------------------------------------------

_SLOW_PLOTS = """
import sys, time
sys.path.insert(0, {root!r})
import antires_sym._output as out, antires_sym.plots.paper as plots, antires_sym.paper as paper
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
real = out._write_figure
def slow(fig, tmp, path, dpi):  # each figure written, then a pause: the signal comes while temporaries exist
    real(fig, tmp, path, dpi)
    time.sleep(0.2)
out._write_figure = slow
plots.paper_figures = lambda **kw: {{name: plt.figure() for name in plots.PAPER_FIGURES}}
paper.reproduce = lambda dps, progress=None: paper.PaperReport([])
from antires_sym.cli import main
sys.exit(main(["paper", "--plots", {out!r}]))
"""


def test_sigterm_during_paper_plots_leaves_nothing(tmp_path):
    # was: a SIGTERM while the figures were written left a partial hidden temporary file (no cleanup ran)
    out = str(tmp_path / "plots")
    proc = subprocess.Popen([sys.executable, "-c", _SLOW_PLOTS.format(root=ROOT, out=out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and not (os.path.isdir(out) and len(os.listdir(out)) >= 2):
        time.sleep(0.01)
    assert len(os.listdir(out)) >= 2 and all(n.endswith(".tmp") for n in os.listdir(out))  # mid-set
    proc.send_signal(signal.SIGTERM)
    stdout, stderr = proc.communicate(timeout=60)
    assert proc.returncode == EXIT_TERMINATED == 143, stderr
    assert stderr == "antires: terminated\n" and os.listdir(out) == []


def test_sigterm_during_a_search_then_resume_is_identical(cantilever, fresh, tmp_path):
    out = str(tmp_path / "run")
    args = [sys.executable, "-m", "antires_sym", "search", "--model", EXAMPLE, "--dof", "7", "--workers", "0",
            "--margins", "none", "--property", "both", "--batch-size", "1", "--dps", "8", "--out", out]
    proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=ENV)
    folder = os.path.join(out, "batches")
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and not (os.path.isdir(folder) and len(os.listdir(folder)) >= 2):
        time.sleep(0.005)
    proc.send_signal(signal.SIGTERM)
    stdout, stderr = proc.communicate(timeout=60)
    if proc.returncode == 0:  # pragma: no cover - the machine was faster than the poll
        pytest.skip("the search finished before the signal")
    assert proc.returncode == 143, stderr
    assert stderr.endswith("antires: terminated\n") and "terminated: " in stderr and f"--resume {out}" in stderr
    assert "results.jsonl" not in os.listdir(out) and not any(n.startswith(".") for n in os.listdir(folder))
    search(cantilever, candidates(cantilever), out=out, resume=True, **{**KW, "batch_size": 1})
    one = str(tmp_path / "one")
    search(cantilever, candidates(cantilever), out=one, **{**KW, "batch_size": 1})
    assert _files(out) == _files(one)


# -- standard output ----------------------------------------------------------------------------

@pytest.mark.parametrize("redirect", [">&-", "> /dev/full"])
def test_unwritable_stdout_is_a_named_error(redirect):
    # was: `>&-` a traceback (AttributeError), `> /dev/full` an internal error (exit 3) or a traceback
    if redirect == "> /dev/full" and not os.path.exists("/dev/full"):
        pytest.skip("no /dev/full")
    cmds = [f"model --model {EXAMPLE}"] + ([f"model --model {EXAMPLE} --json"] if "full" in redirect else [])
    for cmd in cmds:  # a closed stdout is found before any work: --json takes the same path
        proc = subprocess.run(f"{sys.executable} -m antires_sym {cmd} {redirect}", shell=True, capture_output=True,
                              text=True, timeout=120, env=ENV)
        assert proc.returncode == EXIT_IO == 74, proc.stderr
        assert proc.stderr.startswith("antires: error: standard output cannot be written (")
        assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr
    proc = subprocess.run(f"{sys.executable} -m antires_sym model --model {EXAMPLE} | head -c 1 > /dev/null; "
                          "exit ${PIPESTATUS[0]}",
                          shell=True, executable="/bin/bash", capture_output=True, text=True, timeout=120, env=ENV)
    assert proc.returncode in (0, 141) and proc.stderr == ""  # a reader that leaves: 141 quietly, as before


# -- Dask ---------------------------------------------------------------------------------------

class _Service:
    """A plain TCP server on 127.0.0.1 that is not Dask: an HTTP server (waits for a request) or a banner."""

    def __init__(self, banner=None):
        self.sock = socket.socket()
        self.sock.bind(("127.0.0.1", 0))
        self.sock.listen(8)
        self.banner, self.address = banner, f"tcp://127.0.0.1:{self.sock.getsockname()[1]}"
        threading.Thread(target=self._serve, daemon=True).start()

    def _serve(self):
        while True:
            try:
                conn, _ = self.sock.accept()
            except OSError:
                return
            with conn:
                try:
                    if self.banner:
                        conn.sendall(self.banner)
                    conn.settimeout(10)
                    if conn.recv(4096):
                        conn.sendall(b"HTTP/1.1 400 Bad Request\r\nContent-Length: 0\r\n\r\n")
                except OSError:
                    pass

    def close(self):
        self.sock.close()


@pytest.mark.parametrize("banner", [None, b"SSH-2.0-OpenSSH_9.6\r\n"])
def test_a_service_that_is_not_dask_is_named(banner):
    # was: a MemoryError of "3.07 EiB" (exit 3), then a traceback from the half-made Client's finalizer
    pytest.importorskip("distributed")
    service = _Service(banner)
    try:
        started = time.monotonic()
        with pytest.raises(InputError, match=f"no Dask scheduler answered at '{service.address}'"):
            executor.run(executor._sum, 0, [executor.Batch("b", (1,))], scheduler=service.address, connect_timeout=2)
        assert time.monotonic() - started < 10
        proc = subprocess.run([sys.executable, "-m", "antires_sym", "search", "--model", EXAMPLE, "--dof", "7",
                               "--scheduler", service.address], capture_output=True, text=True, timeout=120, env=ENV)
        assert proc.returncode == 2 and proc.stderr.count("\n") == 1, proc.stderr
        assert proc.stderr.startswith(f"antires: error: no Dask scheduler answered at '{service.address}'")
    finally:
        service.close()


def test_workers_are_bounded_at_parse_time(capsys):
    # was: no upper bound (about 130 MB a worker): --workers 1000 started 1000 processes
    top = executor.max_workers()
    assert 1 <= top <= executor.WORKERS_PER_CORE * executor.default_workers()
    for cmd in (["search", "--dof", "31"], ["sweep", "--elements", "12", "--dof", "31", "--omega-range", "55", "60"]):
        assert main(cmd + ["--workers", str(top + 1)]) == 2
        assert f"argument --workers: must be an integer >= 0 and <= {top}, got '{top + 1}'" in capsys.readouterr().err
    assert main(["search", "--help"]) == 0
    assert f"at most {top} here" in " ".join(capsys.readouterr().out.split())
    with pytest.raises(InputError, match=f"at most {top} here"):
        executor.run(executor._sum, 0, [executor.Batch("b", (1,))], workers=top + 1)


_TASK_ERROR = '''
import sys
from antires_sym import executor
from antires_sym.errors import InputError
import refuse

if __name__ == "__main__":
    try:
        executor.run(refuse.refuse, None, [executor.Batch(f"b{i}", i) for i in range(4)], workers=1)
    except InputError as exc:
        print(f"antires: error: {exc}", file=sys.stderr)
'''


def test_a_task_error_on_the_local_workers_is_one_line(tmp_path):
    # was (on a Dask LocalCluster): the workers' "Compute Failed" ERROR records, each with a traceback
    (tmp_path / "refuse.py").write_text("from antires_sym.errors import InputError\n\n\ndef refuse(ctx, payload):\n"
                                        "    raise InputError(f'batch {payload} refused')\n")
    env = {**ENV, "PYTHONPATH": os.pathsep.join([os.path.abspath(ROOT), str(tmp_path)])}
    proc = subprocess.run([sys.executable, "-c", _TASK_ERROR], capture_output=True, text=True, timeout=180, env=env,
                          cwd=tmp_path)
    assert proc.returncode == 0 and proc.stderr.count("\n") == 1, proc.stderr[-3000:]
    assert proc.stderr.startswith("antires: error: batch ") and "refused" in proc.stderr


def test_a_signal_waits_for_the_end_of_a_critical_section(tmp_path):
    from antires_sym._signals import Terminated, critical, handling

    reached, before = [], signal.getsignal(signal.SIGTERM)
    with handling():
        with pytest.raises(Terminated):
            with critical():
                os.kill(os.getpid(), signal.SIGTERM)
                time.sleep(0.05)  # the handler has run by now: it only recorded the signal
                reached.append("end of the section")
        assert reached == ["end of the section"]
        path = tmp_path / "x.txt"
        with pytest.raises(Terminated):
            with atomic_write(path) as fh:
                fh.write("partial")
                os.kill(os.getpid(), signal.SIGTERM)
                time.sleep(0.05)
        assert os.listdir(tmp_path) == []  # the temporary file removed, nothing under the name
        with pytest.raises(KeyboardInterrupt):
            with FileSet() as files:
                with files.open(path) as fh:
                    fh.write("partial")
                os.kill(os.getpid(), signal.SIGINT)
                time.sleep(0.05)
        assert os.listdir(tmp_path) == []
    assert signal.getsignal(signal.SIGTERM) == before  # restored


def test_cli_resume_names_the_damaged_batch_on_stderr(tmp_path, capsys):
    out = str(tmp_path / "run")
    args = ["search", "--model", EXAMPLE, "--dof", "7", "--workers", "0", "--margins", "none", "--property", "both",
            "--batch-size", "3",
            "--dps", "8", "--max-size", "1", "--json"]
    assert main(args + ["--out", out]) == 0
    fresh = capsys.readouterr().out
    path = _batch(out, 2)
    open(path, "w").close()  # was: taken as finished, its rows missing, exit 0
    assert main(args + ["--resume", out]) == 0
    text, err = capsys.readouterr()
    assert err == f"antires: --resume {out}: batches/{os.path.basename(path)} is damaged (it is empty): computing " \
                  "that batch again\n"
    d, f = json.loads(text), json.loads(fresh)
    assert d["rows"] == f["rows"] and d["results"] == f["results"] and d["batches"]["computed"] == 1


_EMPTY_SCHEDULER = '''
import asyncio, sys
import distributed

async def main():
    async with distributed.Scheduler(host="127.0.0.1", port=0, dashboard_address=None) as s:
        print(s.address, flush=True)
        await asyncio.sleep(120)

asyncio.run(main())
'''


def test_a_scheduler_without_workers_is_one_line(tmp_path):
    # a named scheduler error, then the client's shutdown: only the error line on stderr
    pytest.importorskip("distributed")
    server = subprocess.Popen([sys.executable, "-c", _EMPTY_SCHEDULER], stdout=subprocess.PIPE,
                              stderr=subprocess.DEVNULL, text=True, env=ENV)
    try:
        address = server.stdout.readline().strip()
        assert address.startswith("tcp://127.0.0.1:")
        proc = subprocess.run([sys.executable, "-m", "antires_sym", "search", "--model", EXAMPLE, "--dof", "7",
                               "--scheduler", address], capture_output=True, text=True, timeout=120, env=ENV)
        assert proc.returncode == 2 and proc.stderr == f"antires: error: the Dask scheduler at {address!r} has no " \
                                                      "workers: nothing would run\n", proc.stderr
    finally:
        server.kill()
        server.wait()


@pytest.mark.parametrize("option", ["--out", "--resume"])
def test_search_with_an_empty_folder_name_is_refused(option, tmp_path, monkeypatch, capsys):
    # was: `search --out ''` (or `--resume ''`) exit 0 with nothing written and nothing said
    monkeypatch.chdir(tmp_path)
    assert main(["search", "--dof", "31", "--elements", "11", "--margins", "none", option, "", "--json"]) == 2
    cap = capsys.readouterr()
    assert f"{option} '': the folder name is empty" in cap.err
    assert json.loads(cap.out)["error"]["type"] == "OutputError" and not os.listdir(tmp_path)


@pytest.mark.parametrize("option", ["--out", "--resume"])
def test_search_out_dash_is_not_a_folder(option, tmp_path, monkeypatch, capsys):
    # was: `search --out -` wrote the rows into a new folder named '-' (a reader expects standard output)
    monkeypatch.chdir(tmp_path)
    assert main(["search", "--dof", "31", "--elements", "11", "--margins", "none", option, "-"]) == 2
    assert "takes a folder (DIR), not standard output" in capsys.readouterr().err and not os.listdir(tmp_path)

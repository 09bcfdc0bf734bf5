"""The local workers (antires_sym.executor.pool): results, errors, a lost worker, Ctrl-C and a killed parent.

Each test starts a pool of its own; the tasks are this module's functions (the workers import them by name).
"""

import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

from antires_sym import executor
from antires_sym.errors import InputError, WorkerLostError
from antires_sym.executor import pool

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
HERE = os.path.dirname(os.path.abspath(__file__))


def _where(context, payload):
    """Task: what the worker is (pid, the context's identity, BLAS threads, SIGINT) and the payload doubled."""
    return (os.getpid(), id(context), os.environ.get("OPENBLAS_NUM_THREADS"),
            signal.getsignal(signal.SIGINT) == signal.SIG_IGN, 2 * payload)


def _odd_refused(context, payload):
    if payload % 2:
        raise InputError(f"batch {payload} is odd")
    return payload


def _dies_at_3(context, payload):
    if payload == 3:
        os._exit(9)  # as a worker killed by the kernel's OOM killer
    time.sleep(0.1)
    return payload


def _two_fast(context, payload):
    """Task: batches 0 and 1 return their worker's pid at once, the others write theirs and sleep."""
    if payload < 2:
        return os.getpid()
    with open(os.path.join(context, f"{os.getpid()}.pid"), "w") as fh:
        fh.write(str(os.getpid()))
    time.sleep(120)


def _gone(pid, within=10.0):
    """True once ``pid`` is no process (within ``within`` seconds)."""
    end = time.monotonic() + within
    while time.monotonic() < end:
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return True
        time.sleep(0.05)
    return False


def _batches(n):
    return [executor.Batch(f"b{i}", i) for i in range(n)]


def test_the_pool_runs_every_batch_once_with_the_context_sent_once_per_worker():
    got = {}
    report = executor.run(_where, {"model": "x"}, _batches(7), workers=2, on_result=lambda b, r: got.update({b.key: r}))
    assert report.mode == pool.MODE == "process pool" and report.workers == 2 and report.done == 7 and report.complete
    assert {k: r[4] for k, r in got.items()} == {f"b{i}": 2 * i for i in range(7)}
    by_pid = {}
    for pid, ctx_id, _, sigint_ignored, _ in got.values():
        by_pid.setdefault(pid, set()).add(ctx_id)
        assert sigint_ignored  # Ctrl-C is the parent's
    assert os.getpid() not in by_pid and 1 <= len(by_pid) <= 2
    assert all(len(ids) == 1 for ids in by_pid.values())  # the context unpickled once in each worker


_BLAS = """
import os, sys
sys.path[:0] = [{root!r}, {here!r}]
from antires_sym import executor
import test_pool

if __name__ == "__main__":
    got = {{}}
    executor.run(test_pool._where, None, [executor.Batch("b", 0)], workers=1, on_result=lambda b, r: got.update(b=r))
    print(got["b"][2], os.environ.get("OPENBLAS_NUM_THREADS"))
"""


@pytest.mark.parametrize("setting", [None, "3"])
def test_the_workers_have_one_blas_thread_unless_the_user_says(tmp_path, setting):
    # the server (and so every worker) starts with the environment of the first pool of a process
    script = tmp_path / "blas.py"
    script.write_text(_BLAS.format(root=ROOT, here=HERE))
    env = {k: v for k, v in os.environ.items() if k not in pool.ONE_THREAD}
    if setting is not None:
        env["OPENBLAS_NUM_THREADS"] = setting
    proc = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=120, env=env)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert proc.stdout.split() == (["1", "None"] if setting is None else [setting, setting])  # this process unchanged


def test_no_more_workers_than_batches():
    report = executor.run(_where, None, _batches(1), workers=2)
    assert report.workers == 1 and report.done == 1
    report = executor.run(_where, None, _batches(3), workers=2, skip={"b0", "b1", "b2"})
    assert report.workers == 0 and report.done == 0 and report.skipped == 3 and report.complete


def test_a_task_error_is_raised_here_as_raised_in_the_worker():
    got = {}
    executor.run(_odd_refused, None, [executor.Batch("b4", 4)], workers=1,
                 on_result=lambda b, r: got.update({b.key: r}))
    assert got == {"b4": 4}
    with pytest.raises(InputError, match="batch 3 is odd"):
        executor.run(_odd_refused, None, [executor.Batch("b3", 3)], workers=1)


def test_a_lost_worker_is_an_error_not_a_hang():
    started = time.monotonic()
    with pytest.raises(WorkerLostError, match=r"a worker process of the local pool of 2 ended before its batch "
                                              r"was finished \(\d of 6 batches not finished\)"):
        executor.run(_dies_at_3, None, _batches(6), workers=2)
    assert time.monotonic() - started < 60
    assert WorkerLostError.exit_status == 2


def test_ctrl_c_keeps_the_finished_batches_and_ends_the_workers(tmp_path):
    finished, shown = [], []

    def on_result(batch, pid):
        if finished:
            raise KeyboardInterrupt  # Ctrl-C while the second batch is handed over: that one is not finished
        finished.append((batch.key, pid))

    started = time.monotonic()
    with pytest.raises(executor.Interrupted) as info:
        executor.run(_two_fast, str(tmp_path), _batches(4), workers=2, on_result=on_result,
                     progress=lambda i, n, text: shown.append(i))
    assert time.monotonic() - started < 60  # the sleeping batches were not waited for
    report = info.value.report
    assert report.done == 1 and report.interrupted and report.mode == "process pool" and shown == [1]
    assert str(info.value) == "interrupted after 1 of 4 batches"
    ((key, pid),) = finished
    assert key in ("b0", "b1") and _gone(pid)
    for name in os.listdir(tmp_path):  # the workers that had started a sleeping batch
        assert _gone(int(name.split(".")[0]))


def test_a_batch_interrupted_while_handed_over_is_not_counted_serially():
    # was: counted before on_result ran, so a run stopped inside it (a checkpoint's save) said one more batch
    # was finished and kept than its directory held
    def on_result(batch, result):
        if batch.key == "b2":
            raise KeyboardInterrupt

    with pytest.raises(executor.Interrupted) as info:
        executor.run(_odd_refused, None, [executor.Batch(f"b{i}", 2 * i) for i in range(4)], workers=0,
                     on_result=on_result)
    assert info.value.report.done == 2 and str(info.value) == "interrupted after 2 of 4 batches"


_PARENT = """
import sys
sys.path[:0] = [{root!r}, {here!r}]
from antires_sym import executor
import test_pool

if __name__ == "__main__":
    executor.run(test_pool._two_fast, {out!r}, [executor.Batch(f"b{{i}}", i + 2) for i in range(2)], workers=2)
"""


def test_the_workers_end_with_a_killed_parent(tmp_path):
    script = tmp_path / "parent.py"
    out = tmp_path / "pids"
    out.mkdir()
    script.write_text(textwrap.dedent(_PARENT.format(root=ROOT, here=HERE, out=str(out))))
    proc = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        end = time.monotonic() + 120
        while len(os.listdir(out)) < 2 and time.monotonic() < end and proc.poll() is None:
            time.sleep(0.05)
        pids = [int(name.split(".")[0]) for name in os.listdir(out)]
        assert len(pids) == 2, "the two workers did not start"
    finally:
        proc.kill()  # SIGKILL: no cleanup in the parent
        proc.wait()
    assert all(_gone(pid) for pid in pids)


def test_the_start_method_is_not_fork():
    # a fork would copy this process's threads' locks (a notebook's, a progress bar's) into each worker
    assert pool.start_method() in ("forkserver", "spawn")


_NO_GUARD = """
import sys
sys.path[:0] = [{root!r}, {here!r}]
from antires_sym import executor
from antires_sym.errors import WorkerLostError
import test_pool

try:  # at the top level, not under if __name__ == "__main__": each worker runs this again on start
    executor.run(test_pool._where, None, [executor.Batch(f"b{{i}}", i) for i in range(2)], workers=2)
except WorkerLostError as exc:
    print(exc)
"""


def test_a_script_without_the_main_guard_is_told_why(tmp_path):
    script = tmp_path / "noguard.py"
    script.write_text(_NO_GUARD.format(root=ROOT, here=HERE))
    proc = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert "ended before its batch was finished (2 of 2 batches not finished)" in proc.stdout
    assert 'could not start (from a script, the code that starts workers must run under if __name__ == ' \
           '"__main__":' in proc.stdout


def test_max_seconds_stops_the_pool_between_batches_and_says_where(tmp_path):
    from antires_sym import work
    from antires_sym.errors import WorkLimitError

    with pytest.raises(WorkLimitError, match="beyond the limit") as info:
        with work.limits(max_seconds=1e-9), work.deadline("the test's run", progress=False):
            executor.run(_two_fast, str(tmp_path), _batches(4), workers=2)
    report = info.value.report
    assert report.mode == "process pool" and report.workers == 2 and report.interrupted and report.done == 1
    for name in os.listdir(tmp_path):  # the sleeping batches were cancelled, their workers ended
        assert _gone(int(name.split(".")[0]))


def test_a_tasks_own_limit_is_its_error_not_a_stop():
    # a task's WorkLimitError (a size limit in the worker) is raised as the task's: no report of a stop
    from antires_sym.errors import WorkLimitError

    with pytest.raises(WorkLimitError, match="too big") as info:
        executor.run(_refuses_size, None, _batches(2), workers=1)
    assert not hasattr(info.value, "report")


def _refuses_size(context, payload):
    from antires_sym.errors import WorkLimitError

    raise WorkLimitError(f"batch {payload}: too big")


def test_a_lambda_factory_runs_on_the_workers(heli):
    # was (the pool's first version): PicklingError, where Dask's cloudpickle had sent the lambda by value
    pytest.importorskip("cloudpickle")
    from antires_sym.methods.modification import Modification
    from antires_sym.models.helicopter import helicopter
    from antires_sym.sweep import sweep_rotor_speed

    def roots(workers):
        (locus,) = sweep_rotor_speed(lambda Omega: helicopter(Omega=Omega), Modification((12, 19)), 31,
                                     ["29", "31"], dps=8, workers=workers, batch_size=1, route="solve")
        return [[(str(r.root.factor), r.text) for r in p.roots] for p in locus.points]

    assert roots(2) == roots(0)


def test_without_cloudpickle_a_lambda_is_refused_by_name(monkeypatch):
    monkeypatch.setitem(sys.modules, "cloudpickle", None)  # import cloudpickle: ImportError
    with pytest.raises(InputError, match=r"the run cannot be sent to worker processes: .*lambda.*; the functions a "
                                         r"run takes \(such as a rotor-speed factory\) must be importable"):
        executor.run(_where, lambda x: x, _batches(2), workers=2)


_MAIN_FUNCTION = """
import sys
sys.modules["cloudpickle"] = None  # plain pickle: a function of __main__ goes by reference
sys.path[:0] = [{root!r}]
from antires_sym import executor
from antires_sym.errors import InputError

def task(context, payload):
    return payload

try:
    executor.run(task, None, [executor.Batch("b", 1)], workers=1)
except InputError as exc:
    print(exc)
"""


def test_a_function_the_worker_cannot_import_is_an_input_error():
    # python -c (as a notebook): the worker has no such __main__.task to load
    proc = subprocess.run([sys.executable, "-c", _MAIN_FUNCTION.format(root=ROOT)], capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert proc.stdout.startswith("a worker process cannot load the run: ") and "task" in proc.stdout
    assert "define them at the top level of a module, or pip install cloudpickle" in proc.stdout


def _run_in_a_daemon(_):
    """In a multiprocessing pool's (daemonic) worker: executor.run on local workers, the error's type and text."""
    try:
        executor.run(_where, None, _batches(2), workers=2)
    except Exception as exc:
        return type(exc).__name__, str(exc)
    return None


def test_workers_inside_a_daemonic_process_are_refused_by_name():
    import multiprocessing

    with multiprocessing.get_context("spawn").Pool(1) as outer:
        (got,) = outer.map(_run_in_a_daemon, [0])
    assert got == ("InputError", "2 local workers cannot start here: this process is itself a daemonic worker "
                                 "process (of a multiprocessing pool), which may not have children; run with workers=0")

"""Local workers: the batches on a pool of processes of this machine, from the standard library.

``run(..., workers=N)`` runs the batches on N processes of a
:class:`concurrent.futures.ProcessPoolExecutor`, started by
``multiprocessing``'s *forkserver* where the platform has one (Linux, macOS)
and by *spawn* elsewhere:

- a worker is a fresh Python process forked from the server (never from this
  process, whose threads, a notebook's or a progress bar's, could hold a lock
  at the fork); the server imports the task's module once (``preload``), and a
  later pool of the same process starts from it without importing again (and
  with the environment of the first: set ``OPENBLAS_NUM_THREADS`` and the like
  before it);
- ``fn`` and ``context`` are pickled once here and unpickled once in each
  worker, by its first task; each task carries only its payload and returns
  its result as the pool pickles it.  They are pickled by ``cloudpickle`` where
  it is installed (it comes with the ``dask`` extra), as Dask does: a lambda or
  a notebook's function (a rotor-speed ``factory``) travels by value; without
  it, such a function is refused here by name
  (:class:`~antires_sym.errors.InputError`), and one the worker cannot import
  is an InputError of its first task;
- the task runs in the worker's main thread, with nothing else in that process
  (a Dask worker runs it in a thread beside its event loop, its heartbeats and
  monitors, which slowed a search's batches);
- a worker has one BLAS thread (``OMP_NUM_THREADS``, ``OPENBLAS_NUM_THREADS`` and
  ``MKL_NUM_THREADS`` are 1 unless this process sets them, as Dask's workers
  have): the workers are the parallelism, and a threaded BLAS on the small
  eigenproblems of the margins only contends for the cores;
- a worker ignores SIGINT (Ctrl-C is this process's, which cancels the rest and
  ends the workers) and exits when this process ends, even by SIGKILL (a thread
  waits on the parent's sentinel);
- a worker that dies (killed, out of memory) ends the run with
  :class:`~antires_sym.errors.WorkerLostError`, not a hang.

As with every ``multiprocessing`` program that is not forked, a script that
runs workers keeps its top-level work under ``if __name__ == "__main__":``
(the workers import the script's module).

Examples
--------
>>> from antires_sym.executor.batches import Batch, _sum
>>> got = {}
>>> report = run_pool(_sum, 10, [Batch("b0", (1, 2)), Batch("b1", (3,))], 2,
...                   lambda b, r: got.update({b.key: r}), lambda mode, n, stop=False: (mode, n))
>>> sorted(got.items()), report
([('b0', 13), ('b1', 13)], ('process pool', 2))
"""

import concurrent.futures as cf
import contextlib
import multiprocessing
import multiprocessing.connection
import os
import pickle
import signal
import threading

from ..errors import InputError, WorkerLostError
from .batches import Interrupted, _one_line, _signum, tick

__all__ = ["run_pool", "MODE", "start_method"]

MODE = "process pool"
"""The :attr:`RunReport.mode <antires_sym.executor.RunReport>` of a run on local workers."""

ONE_THREAD = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")
"""The workers' BLAS threads: 1 for each of these unless this process's environment sets it."""

JOIN_SECONDS = 10
"""How long an interrupted run waits for each terminated worker to end."""

_JOB = {}
"""In a worker: the pickled (fn, context) until its first task unpickles them, then both."""


def start_method():
    """How the workers start: "forkserver" where the platform has it, else "spawn".

    >>> start_method() in ("forkserver", "spawn")
    True
    """
    return "forkserver" if "forkserver" in multiprocessing.get_all_start_methods() else "spawn"


def _start(blob):
    """A worker's initializer: Ctrl-C left to the parent, the job kept pickled, exit with the parent."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _JOB["blob"] = blob
    parent = multiprocessing.parent_process()
    if parent is not None:
        threading.Thread(target=_exit_with, args=(parent.sentinel,), name="antires-parent-watch",
                         daemon=True).start()


def _exit_with(sentinel):
    """Wait for the parent's sentinel (ready when the parent ends), then end this worker at once."""
    multiprocessing.connection.wait([sentinel])
    os._exit(1)


def _call(payload):
    """A task: ``fn(context, payload)``; the job unpickled by the first task, its error raised as a task's."""
    if "fn" not in _JOB:
        try:
            _JOB["fn"], _JOB["context"] = pickle.loads(_JOB["blob"])
        except Exception as exc:  # e.g. a function of __main__ pickled by reference: not in the worker's __main__
            raise InputError(f"a worker process cannot load the run: {_one_line(exc)}; {_BY_NAME}") from None
        del _JOB["blob"]
    return _JOB["fn"](_JOB["context"], payload)


_BY_NAME = ("the functions a run takes (such as a rotor-speed factory) must be importable by the workers: define "
            "them at the top level of a module, or pip install cloudpickle (it sends a lambda or a notebook's "
            "function by value), or run with workers=0")


def _dumps(job):
    """``job`` pickled for the workers: by cloudpickle where it is installed, else by pickle (an InputError if not)."""
    try:
        import cloudpickle
    except ImportError:
        cloudpickle = None
    try:
        return (cloudpickle or pickle).dumps(job, protocol=pickle.HIGHEST_PROTOCOL)
    except (pickle.PicklingError, TypeError, AttributeError) as exc:
        raise InputError(f"the run cannot be sent to worker processes: {_one_line(exc)}; {_BY_NAME}") from None


@contextlib.contextmanager
def _one_thread():
    """The environment the server and the workers start with: :data:`ONE_THREAD` set to 1 where unset."""
    added = [name for name in ONE_THREAD if name not in os.environ]
    os.environ.update(dict.fromkeys(added, "1"))
    try:
        yield
    finally:
        for name in added:
            os.environ.pop(name, None)


def _pool(fn, context, todo, workers):
    """The pool, its server and workers started, and a future per batch of ``todo``."""
    mp = multiprocessing.get_context(start_method())
    blob = _dumps((fn, context))
    with _one_thread():
        if mp.get_start_method() == "forkserver":
            # the server imports the task's module once, for every worker (only at the server's first start; a
            # module that cannot be imported there is imported by each worker instead)
            mp.set_forkserver_preload([fn.__module__])
        pool = cf.ProcessPoolExecutor(workers, mp_context=mp, initializer=_start, initargs=(blob,))
        try:
            return pool, {pool.submit(_call, b.payload): b for b in todo}  # the first submit starts the workers
        except BaseException:
            _close(pool, now=True)
            raise


def _close(pool, now):
    """Shut the pool down; ``now`` (batches left after an error or Ctrl-C): cancel them, end the workers."""
    if not now:
        pool.shutdown(wait=True)
        return
    procs = list((getattr(pool, "_processes", None) or {}).values())  # no public handle before Python 3.14
    pool.shutdown(wait=False, cancel_futures=True)
    for p in procs:
        p.terminate()
    for p in procs:
        p.join(JOIN_SECONDS)
    pool.shutdown(wait=True)


def run_pool(fn, context, todo, workers, finished, report):
    """Run ``fn(context, b.payload)`` for every batch of ``todo`` on ``workers`` local processes.

    ``finished(batch, result)`` is called here, in completion order;
    ``report(mode, workers, interrupted=False)`` makes what is returned (and
    what :class:`~antires_sym.executor.Interrupted` carries on Ctrl-C).  No
    more processes start than there are batches.
    """
    workers = max(1, min(workers, len(todo)))
    if not todo:
        return report(MODE, 0)
    if multiprocessing.current_process().daemon:  # multiprocessing's own assertion otherwise, at the first start
        raise InputError(f"{workers} local worker{'s' if workers != 1 else ''} cannot start here: this process is "
                         "itself a daemonic worker process (of a multiprocessing pool), which may not have children; "
                         "run with workers=0")
    pool, pending = _pool(fn, context, todo, workers)
    try:
        for fut in cf.as_completed(pending):
            b = pending.pop(fut)
            try:
                result = fut.result()  # re-raises the task's exception
            except cf.process.BrokenProcessPool:
                left = len(pending) + 1
                why = "it was killed, or ran out of memory; try fewer --workers"
                if left == len(todo):  # nothing came back: perhaps no worker could start
                    why = ("it was killed, ran out of memory, or could not start (from a script, the code that "
                           'starts workers must run under if __name__ == "__main__":, as for every '
                           "multiprocessing program)")
                raise WorkerLostError(f"a worker process of the local pool of {workers} ended before its batch "
                                      f"was finished ({left} of {len(todo)} batches not finished): {why}") from None
            finished(b, result)
            tick(report, MODE, workers, wall=True)  # the workers spend the CPU time: the elapsed time here
        return report(MODE, workers)
    except KeyboardInterrupt as exc:
        raise Interrupted(report(MODE, workers, True), _signum(exc)) from None
    finally:
        _close(pool, now=bool(pending))


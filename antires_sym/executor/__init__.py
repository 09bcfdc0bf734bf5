"""Independent batches of exact work: serial, on local processes or on Dask, streamed, interruptible, resumable.

``antires search`` and ``antires sweep`` cut their work into *batches*: a
batch is one task, and the work inside it shares what is expensive (the host
solve at one frequency).  This module runs the batches and knows nothing of
what they compute:

``run(fn, context, batches, ...)``
    calls ``fn(context, batch.payload)`` for every batch, serially in this
    process (``workers=0``), on ``workers`` local processes
    (:mod:`~antires_sym.executor.pool`: the standard library's process pool,
    no Dask needed), or as Dask tasks on an existing cluster at
    ``scheduler="tcp://HOST:PORT"`` (:mod:`~antires_sym.executor.cluster`).
    ``context`` (the model, the candidates, the options) reaches each worker
    once (the pool's initializer; Dask's ``Client.scatter(broadcast=True)``),
    each task carries only its small payload.  Results come back as they
    finish and are handed to ``on_result(batch, result)`` in this process, in
    completion order; a progress callback sees batches done / total with an
    ETA.  Ctrl-C (or SIGTERM under the CLI, :mod:`antires_sym._signals`)
    cancels the remaining tasks, ends the local workers (or the Dask
    client) and raises :class:`Interrupted` (a KeyboardInterrupt) carrying
    what was finished; an error in a task cancels the rest and is raised
    here as it was raised in the worker.
:class:`Checkpoint`
    the resume bookkeeping: finished batches are written to a directory, one
    file per batch, atomically (a temporary file renamed into place), each
    with its row count and the SHA-256 of its rows, under a manifest that
    fingerprints the run (with its own checksum and a ``status``: the result
    files exist only once it is ``"complete"``); ``--resume DIR`` skips the
    batches found there whole, computes a damaged one again (naming it),
    and refuses a directory written by a different run or a damaged manifest.

Batches are made by :func:`chunks` with a fixed size, never from the number
of workers, so that a run's batches (and a checkpoint's keys) are the same
whatever runs them, and results do not depend on where they were computed.

Dask is the optional ``dask`` extra, for a scheduler only: without it a run asked for
one raises :class:`~antires_sym.errors.MissingDependencyError`.

Examples
--------
>>> bs = [Batch(f"b{i}", c) for i, c in enumerate(chunks(range(7), 3))]
>>> [b.payload for b in bs]
[(0, 1, 2), (3, 4, 5), (6,)]
>>> got = {}
>>> report = run(_sum, 10, bs, workers=0, on_result=lambda b, r: got.update({b.key: r}))
>>> got, report.done, report.mode
({'b0': 13, 'b1': 22, 'b2': 16}, 3, 'serial')

The package: :func:`run` here; :mod:`~antires_sym.executor.batches` (batches, worker bounds, the report and the
interrupt, progress), :mod:`~antires_sym.executor.pool` (local workers), :mod:`~antires_sym.executor.cluster`
(a Dask scheduler) and
:mod:`~antires_sym.executor.checkpoint` (the resume bookkeeping).
"""

import time

from ..errors import InputError
from .batches import (
    WORKER_MEGABYTES,
    Batch,
    Interrupted,
    ProgressBar,
    RunReport,
    _signum,
    chunks,
    default_workers,
    eta,
    max_workers,
    tick,
    workers_help,
)
from .batches import WORKERS_PER_CORE as WORKERS_PER_CORE
from .batches import _sum as _sum  # the doctest's task
from .checkpoint import Checkpoint, fingerprint
from .cluster import CONNECT_TIMEOUT, _run_dask
from .cluster import _pickled as _pickled  # tests/test_search.py: one pickled result
from .pool import run_pool

__all__ = ["Batch", "chunks", "default_workers", "max_workers", "RunReport", "Interrupted", "run", "ProgressBar",
           "Checkpoint", "fingerprint", "eta"]


def run(fn, context, batches, *, workers=0, scheduler=None, on_result=None, progress=None, skip=(),
        connect_timeout=CONNECT_TIMEOUT):
    """Run ``fn(context, batch.payload)`` for every batch not in ``skip``; see the module docstring.

    Parameters
    ----------
    fn : callable
        A module-level function (the workers import it by name).
    context : object
        Shared by every batch; sent to each worker once (picklable).
    batches : sequence of Batch
    workers : int or None
        0: serial, in this process.  N >= 1: N local worker processes
        (:mod:`~antires_sym.executor.pool`; no more than there are batches).
        None: one worker per core (:func:`default_workers`).
    scheduler : str, optional
        Address of an existing Dask scheduler (``workers`` is then ignored).
    on_result : callable, optional
        ``on_result(batch, result)`` in this process, as each batch finishes.
    progress : callable, optional
        ``progress(i, n, text)`` after each batch (e.g. :class:`ProgressBar`);
        ``i`` counts skipped batches too, ``text`` holds the ETA.
    skip : collection of str
        Keys of batches already finished (not run again).
    connect_timeout : float
        Seconds to wait for ``scheduler``.

    Returns
    -------
    RunReport

    Raises
    ------
    Interrupted
        On Ctrl-C; the batches handed to ``on_result`` before it are kept.
    InputError
        The scheduler cannot be reached (within ``connect_timeout``) or has no workers.
    WorkerLostError
        A local worker process ended before its batch was finished (killed, out of memory).
    WorkLimitError
        The ``--max-seconds`` limit in force (:func:`antires_sym.work.deadline`) was passed
        between two batches: ``exc.report`` says what ran, and where.
    """
    batches = list(batches)
    skip = set(skip)
    keys = [b.key for b in batches]
    if len(set(keys)) != len(keys):
        raise InputError("batch keys must be unique")
    todo = [b for b in batches if b.key not in skip]
    state = {"done": 0, "skipped": len(batches) - len(todo), "started": time.monotonic()}
    total = len(batches)
    if workers is None:
        workers = default_workers()
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 0:
        raise InputError(f"the number of workers must be an integer >= 0, got {workers!r}")
    if scheduler is None and workers > max_workers():
        raise InputError(f"{workers} local workers: {workers_help()} (about {WORKER_MEGABYTES} MB each)")

    def finished(batch, result):
        # counted once handed over (a checkpoint saved it): Ctrl-C or SIGTERM inside on_result leaves it uncounted,
        # so an interrupted run never says more batches are finished (and kept) than were
        if on_result is not None:
            on_result(batch, result)
        state["done"] += 1
        if progress is not None:
            i = state["done"] + state["skipped"]
            progress(i, total, eta(state["started"], state["done"], total - i))

    def report(mode, nworkers, interrupted=False):
        return RunReport(total, state["done"], state["skipped"], nworkers, mode,
                         time.monotonic() - state["started"], interrupted)

    if scheduler is None and workers == 0:
        try:
            for b in todo:
                finished(b, fn(context, b.payload))
                tick(report, "serial", 0)  # --max-seconds under work.deadline: stops between batches, the finished kept
        except KeyboardInterrupt as exc:
            raise Interrupted(report("serial", 0, True), _signum(exc)) from None
        return report("serial", 0)
    if scheduler is None:
        return run_pool(fn, context, todo, workers, finished, report)
    return _run_dask(fn, context, todo, scheduler, finished, report, connect_timeout)


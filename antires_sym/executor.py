"""Independent batches of exact work: serial or on Dask, streamed, interruptible, resumable.

``antires search`` and ``antires sweep`` cut their work into *batches*: a
batch is one task, and the work inside it shares what is expensive (the host
solve at one frequency).  This module runs the batches and knows nothing of
what they compute:

``run(fn, context, batches, ...)``
    calls ``fn(context, batch.payload)`` for every batch, serially in this
    process (``workers=0``) or as Dask tasks (``dask.distributed``: an embedded
    ``LocalCluster`` of ``workers`` single-threaded processes, started and
    closed here, or an existing cluster at ``scheduler="tcp://HOST:PORT"``).
    ``context`` (the model, the candidates, the options) is sent to each
    worker once (``Client.scatter(broadcast=True)``), each task carries only
    its small payload, and its result comes back pickled in one piece
    (:func:`_pickled`).  Results come back as they finish
    (``distributed.as_completed``) and are handed to ``on_result(batch,
    result)`` in this process, in completion order; a progress callback sees
    batches done / total with an ETA.  Ctrl-C cancels the remaining tasks,
    closes the cluster and raises :class:`Interrupted` (a KeyboardInterrupt)
    carrying what was finished; an error in a task cancels the rest and is
    raised here as it was raised on the worker.
:class:`Checkpoint`
    the resume bookkeeping: finished batches are written to a directory, one
    file per batch, atomically (a temporary file renamed into place), under a
    manifest that fingerprints the run; ``--resume DIR`` skips the batches
    found there and refuses a directory written by a different run.

Batches are made by :func:`chunks` with a fixed size, never from the number
of workers, so that a run's batches (and a checkpoint's keys) are the same
whatever runs them, and results do not depend on where they were computed.

Dask is the optional ``dask`` extra; without it a run asked for workers runs
serially and says so (``note``), a run asked for a scheduler raises
:class:`~antires_sym.errors.MissingDependencyError`.

Examples
--------
>>> bs = [Batch(f"b{i}", c) for i, c in enumerate(chunks(range(7), 3))]
>>> [b.payload for b in bs]
[(0, 1, 2), (3, 4, 5), (6,)]
>>> got = {}
>>> report = run(_sum, 10, bs, workers=0, on_result=lambda b, r: got.update({b.key: r}))
>>> got, report.done, report.mode
({'b0': 13, 'b1': 22, 'b2': 16}, 3, 'serial')
"""

import hashlib
import json
import os
import pickle
import time
import uuid
from dataclasses import dataclass

from . import work
from ._optional import available, require
from .errors import InputError
from .progress import Bar

__all__ = ["Batch", "chunks", "default_workers", "RunReport", "Interrupted", "run", "ProgressBar",
           "Checkpoint", "fingerprint", "eta"]

CONNECT_TIMEOUT = 5
"""Seconds to wait for a Dask scheduler before giving up with an error."""


@dataclass(frozen=True)
class Batch:
    """One task: a stable ``key`` (checkpoint file name, Dask key) and a small picklable ``payload``."""

    key: str
    payload: object


def chunks(items, size):
    """``items`` cut into consecutive tuples of ``size`` (the last one shorter).

    Examples
    --------
    >>> chunks("abcde", 2)
    [('a', 'b'), ('c', 'd'), ('e',)]
    """
    if isinstance(size, bool) or not isinstance(size, int) or size < 1:
        raise InputError(f"the batch size must be an integer >= 1, got {size!r}")
    items = tuple(items)
    return [items[i:i + size] for i in range(0, len(items), size)]


def default_workers():
    """The cores this process may use (the default number of local Dask workers)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


@dataclass(frozen=True)
class RunReport:
    """What a :func:`run` did.

    ``total`` batches, ``done`` of them computed in this run, ``skipped``
    (found finished, e.g. by ``--resume``), ``workers`` that ran them (0 for
    serial), ``mode`` ("serial", "local cluster", "scheduler tcp://..."),
    ``elapsed_s`` (wall-clock seconds) and ``interrupted``.
    """

    total: int
    done: int
    skipped: int
    workers: int
    mode: str
    elapsed_s: float
    interrupted: bool = False

    @property
    def complete(self):
        return self.done + self.skipped == self.total


class Interrupted(KeyboardInterrupt):
    """Ctrl-C during :func:`run`: the remaining tasks were cancelled; ``report`` says what finished."""

    def __init__(self, report):
        super().__init__(f"interrupted after {report.done + report.skipped} of {report.total} batches")
        self.report = report


class ProgressBar(Bar):
    """The progress callback ``progress(i, n, text)`` of :func:`run`: a :class:`antires_sym.progress.Bar`.

    A tqdm bar when ``stream`` (stderr by default) is a terminal, elsewhere a
    plain line every few seconds (no control characters in logs); ``label``
    starts the line, ``unit`` names what is counted.  ``width`` and ``every``
    (of the hand-written bar this replaces) are accepted and ignored.
    """

    def __init__(self, stream=None, width=None, every=None, label="sweep", unit="", mode="auto"):
        super().__init__(label, unit=unit, mode=mode, file=stream)


def eta(started, done, left):
    """"ETA 12 s": ``left`` more steps at the mean time per step of the ``done`` ones since ``started``.

    ``started`` is a :func:`time.monotonic` reading; "" before the first step.

    Examples
    --------
    >>> eta(time.monotonic() - 10, 5, 15)
    'ETA 30 s'
    >>> eta(time.monotonic() - 60, 1, 9)
    'ETA 9.0 min'
    >>> eta(time.monotonic(), 0, 9)
    ''
    """
    if done == 0:
        return ""
    secs = (time.monotonic() - started) / done * left
    return f"ETA {secs:.0f} s" if secs < 120 else f"ETA {secs / 60:.1f} min"


def run(fn, context, batches, *, workers=0, scheduler=None, on_result=None, progress=None, skip=(),
        note=None, connect_timeout=CONNECT_TIMEOUT):
    """Run ``fn(context, batch.payload)`` for every batch not in ``skip``; see the module docstring.

    Parameters
    ----------
    fn : callable
        A module-level function (Dask workers import it by name).
    context : object
        Shared by every batch; sent to each Dask worker once.
    batches : sequence of Batch
    workers : int or None
        0: serial, in this process.  N >= 1: a LocalCluster of N worker
        processes.  None: one worker per core (:func:`default_workers`).
    scheduler : str, optional
        Address of an existing Dask scheduler (``workers`` is then ignored).
    on_result : callable, optional
        ``on_result(batch, result)`` in this process, as each batch finishes.
    progress : callable, optional
        ``progress(i, n, text)`` after each batch (e.g. :class:`ProgressBar`);
        ``i`` counts skipped batches too, ``text`` holds the ETA.
    skip : collection of str
        Keys of batches already finished (not run again).
    note : callable, optional
        ``note(message)`` for what the user should know (no Dask: serial).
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
    if scheduler is None and workers > 0 and not available("distributed"):
        if note is not None:
            note('dask is not installed (pip install "antires_sym[dask]"): running serially in this process')
        workers = 0

    def finished(batch, result):
        state["done"] += 1
        if on_result is not None:
            on_result(batch, result)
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
                work.tick()  # --max-seconds under work.deadline: stops between batches, the finished ones kept
        except KeyboardInterrupt:
            raise Interrupted(report("serial", 0, True)) from None
        return report("serial", 0)
    return _run_dask(fn, context, todo, workers, scheduler, finished, report, connect_timeout)


def _connect(distributed, workers, scheduler, timeout):
    """(client, cluster or None, mode)."""
    if scheduler is not None:
        try:
            client = distributed.Client(scheduler, timeout=timeout, set_as_default=False)
        except (OSError, TimeoutError, ValueError, TypeError) as exc:
            raise InputError(f"cannot reach the Dask scheduler at {scheduler!r} within {timeout} s: {exc}") from None
        return client, None, f"scheduler {scheduler}"
    import logging

    import dask

    # The workers share the cores with this process (scheduler, nannies, client): their background
    # work only slows the batches, and no dashboard is served to show what it measures.  Off: the
    # statistical profiler (the running task's stack sampled every 10 ms on the worker's event loop,
    # under the GIL: 4-5 % of a batch's wall time on SymPy's deep stacks).  Rarer: the event-loop
    # tick (20 ms -> 1 s; it still reports a loop blocked > 3 s) and the system monitor's samples
    # (0.5 -> 5 s).  An idle 2-worker cluster then costs this process 2 % of a core instead of 4.4 %
    # and each worker 1 % instead of 2.2 %.  The memory limits are watched as often as before.
    # Each Nanny keeps the configuration it was made with (for the worker it starts or restarts).
    quiet = {"distributed.worker.profile.enabled": False, "distributed.admin.tick.interval": "1s",
             "distributed.admin.system-monitor.interval": "5s"}
    with dask.config.set(quiet):
        cluster = distributed.LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                           dashboard_address=None, silence_logs=logging.ERROR)
    try:
        client = distributed.Client(cluster, set_as_default=False)
    except BaseException:
        cluster.close()
        raise
    return client, cluster, "local cluster"


def _pickled(fn, context, payload):
    """The Dask task: ``fn(context, payload)`` pickled into one bytes object, in the task's thread.

    Dask sends a list result element by element (a batch of 2020 search rows: 2020 pickle
    calls, 2022 frames, 34 ms), on the worker's event loop, under the GIL, while the next
    batch runs there, and this process unpacks the 2022 frames.  One pickle here costs 3 ms,
    and the bytes travel as one frame.

    Examples
    --------
    >>> pickle.loads(_pickled(_sum, 10, (1, 2)))
    13
    """
    return pickle.dumps(fn(context, payload), protocol=pickle.HIGHEST_PROTOCOL)


def _run_dask(fn, context, todo, workers, scheduler, finished, report, timeout):
    distributed = require("distributed", "dask")
    client, cluster, mode = _connect(distributed, workers, scheduler, timeout)
    nworkers = 0
    pending = {}
    try:
        nworkers = len(client.scheduler_info().get("workers", {}))
        if nworkers == 0:
            raise InputError(f"the Dask scheduler at {scheduler!r} has no workers: nothing would run")
        if todo:
            ctx = client.scatter(context, broadcast=True, hash=False)
            tag = uuid.uuid4().hex[:8]
            pending = {client.submit(_pickled, fn, ctx, b.payload, key=f"antires-{tag}-{b.key}", pure=False): b
                       for b in todo}
            for fut in distributed.as_completed(list(pending), loop=client.loop):
                b = pending.pop(fut)
                result = pickle.loads(fut.result())  # re-raises the task's exception
                fut.release()
                finished(b, result)
                work.tick(wall=True)  # the workers spend the CPU time: the elapsed time is the measure here
        return report(mode, nworkers)
    except KeyboardInterrupt:
        raise Interrupted(report(mode, nworkers, True)) from None
    finally:
        if pending:
            client.cancel(list(pending), force=True)
        client.close()
        if cluster is not None:
            cluster.close()


# -- resume bookkeeping --------------------------------------------------------------------

def fingerprint(parameters):
    """A short, stable digest of a JSON-ready description of a run.

    Examples
    --------
    >>> fingerprint({"b": 1, "a": [2, 3]}) == fingerprint({"a": [2, 3], "b": 1})
    True
    """
    text = json.dumps(parameters, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:32]


def _write_atomic(path, text):
    """Write ``text`` to ``path`` through a temporary file in the same folder, renamed when complete."""
    from ._output import atomic_write

    with atomic_write(path) as fh:
        fh.write(text)


class Checkpoint:
    """Finished batches of one run, kept in a directory so that a later run can skip them.

    Layout: ``DIR/manifest.json`` (``kind``, ``fingerprint``, ``batches``,
    ``parameters``) and ``DIR/batches/<key>.jsonl`` (the batch's records, one
    JSON object per line), each file written atomically: a batch is either
    complete on disk or absent, also after a killed run.

    Parameters
    ----------
    directory : str
    kind : str
        What wrote it ("search", "sweep").
    parameters : dict
        JSON-ready description of the run (its :func:`fingerprint` must match on resume).
    total : int
        The number of batches of the run.
    resume : bool
        False: a new run; ``directory`` must not hold a run already.
        True: ``directory`` must hold this same run; its batches are kept.

    Examples
    --------
    >>> import tempfile
    >>> d = tempfile.mkdtemp()
    >>> cp = Checkpoint(d, "demo", {"x": 1}, total=2)
    >>> cp.save("b0", [{"v": 1}])
    >>> Checkpoint(d, "demo", {"x": 1}, total=2, resume=True).done()
    {'b0'}
    >>> Checkpoint(d, "demo", {"x": 2}, total=2, resume=True)
    Traceback (most recent call last):
    ...
    antires_sym.errors.InputError: ... was written by a different demo (its parameters differ: x); ...
    """

    MANIFEST = "manifest.json"

    def __init__(self, directory, kind, parameters, total, *, resume=False):
        self.directory, self.kind, self.total = os.fspath(directory), kind, total
        self.parameters = parameters
        self.fingerprint = fingerprint(parameters)
        self.folder = os.path.join(self.directory, "batches")
        manifest = os.path.join(self.directory, self.MANIFEST)
        if resume:
            if not os.path.isfile(manifest):
                raise InputError(f"--resume {self.directory!r}: no {kind} to resume there (no {self.MANIFEST})")
            with open(manifest, encoding="utf-8") as fh:
                try:
                    old = json.load(fh)
                except json.JSONDecodeError as exc:
                    raise InputError(f"--resume {self.directory!r}: {self.MANIFEST} is not JSON: {exc}") from None
            if old.get("kind") != kind or old.get("fingerprint") != self.fingerprint:
                diff = sorted(k for k in set(parameters) | set(old.get("parameters", {}))
                              if parameters.get(k) != old.get("parameters", {}).get(k))
                raise InputError(f"--resume {self.directory!r} was written by a different {kind} (its parameters "
                                 f"differ: {', '.join(diff) or 'kind'}); give the same options, or a new --out")
            return
        if os.path.exists(manifest):
            raise InputError(f"{self.directory!r} already holds a run ({self.MANIFEST}); continue it with "
                             f"--resume {self.directory}, or give another --out")
        from ._output import check_directory

        check_directory(self.directory, what="--out")
        os.makedirs(self.folder, exist_ok=True)
        _write_atomic(manifest, json.dumps({"kind": kind, "fingerprint": self.fingerprint, "batches": total,
                                            "parameters": parameters}, indent=1, sort_keys=True) + "\n")

    def _path(self, key):
        return os.path.join(self.folder, f"{key}.jsonl")

    def done(self):
        """Keys of the batches found finished."""
        if not os.path.isdir(self.folder):
            return set()
        return {name[:-6] for name in os.listdir(self.folder) if name.endswith(".jsonl")}

    def save(self, key, records):
        """Write one batch's records (JSON-ready dicts) atomically."""
        os.makedirs(self.folder, exist_ok=True)
        _write_atomic(self._path(key), "".join(json.dumps(r) + "\n" for r in records))

    def load(self, key):
        """The records of a finished batch."""
        with open(self._path(key), encoding="utf-8") as fh:
            return [json.loads(line) for line in fh if line.strip()]

    def write(self, name, text):
        """Write a result file ``DIR/name`` atomically; returns its path."""
        path = os.path.join(self.directory, name)
        _write_atomic(path, text)
        return path


def _sum(offset, items):
    """Doctest task: offset + sum of the batch."""
    return offset + sum(items)

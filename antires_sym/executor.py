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
    batches done / total with an ETA.  Ctrl-C (or SIGTERM under the CLI,
    :mod:`antires_sym._signals`) cancels the remaining tasks, closes the
    cluster and raises :class:`Interrupted` (a KeyboardInterrupt) carrying
    what was finished; an error in a task cancels the rest and is
    raised here as it was raised on the worker.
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

import contextlib
import hashlib
import json
import os
import pickle
import signal
import sys
import time
import uuid
import warnings
from dataclasses import dataclass

from . import work
from ._optional import available, require
from .errors import InputError, OutputError
from .progress import Bar

__all__ = ["Batch", "chunks", "default_workers", "max_workers", "RunReport", "Interrupted", "run", "ProgressBar",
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


WORKERS_PER_CORE = 2
"""Local workers per core at most: the batches are CPU-bound, more only share the cores and cost memory."""

WORKER_MEGABYTES = 150
"""Memory of one local Dask worker process with the package loaded (about 130 MB measured), rounded up."""


def _memory_megabytes():
    """Physical memory (or the cgroup's limit, when lower), MB; None when unknown."""
    total = None
    with contextlib.suppress(ValueError, OSError, AttributeError):
        total = os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    with contextlib.suppress(ValueError, OSError):
        with open("/sys/fs/cgroup/memory.max", encoding="ascii") as fh:
            limit = fh.read(64).strip()
        if limit.isdigit():
            total = min(total, int(limit)) if total else int(limit)
    return None if not total else total // 2**20


def max_workers():
    """The most local Dask workers: :data:`WORKERS_PER_CORE` per core and one per :data:`WORKER_MEGABYTES`.

    At least 1.  ``antires search --workers`` and ``antires sweep --workers``
    are refused above it at parse time, and :func:`run` refuses it too.

    Examples
    --------
    >>> 1 <= max_workers() <= WORKERS_PER_CORE * default_workers()
    True
    """
    bound = WORKERS_PER_CORE * default_workers()
    mb = _memory_megabytes()
    if mb is not None:
        bound = min(bound, mb // WORKER_MEGABYTES)
    return max(1, bound)


def workers_help():
    """The --workers bound in words, for ``--help``."""
    mb = _memory_megabytes()
    return (f"at most {max_workers()} here: {WORKERS_PER_CORE} per core on {default_workers()} cores"
            + (f" and one per {WORKER_MEGABYTES} MB of {mb / 1024:.1f} GB of memory" if mb else ""))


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
    """Ctrl-C during :func:`run`: the remaining tasks were cancelled; ``report`` says what finished.

    ``signum`` is the signal that stopped the run: SIGINT, or SIGTERM turned
    into :class:`antires_sym._signals.Terminated` by the CLI.
    """

    def __init__(self, report, signum=signal.SIGINT):
        word = "terminated" if signum == signal.SIGTERM else "interrupted"
        super().__init__(f"{word} after {report.done + report.skipped} of {report.total} batches")
        self.report, self.signum = report, signum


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
    if scheduler is None and workers > max_workers():
        raise InputError(f"{workers} local workers: {workers_help()} (about {WORKER_MEGABYTES} MB each)")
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
        except KeyboardInterrupt as exc:
            raise Interrupted(report("serial", 0, True), _signum(exc)) from None
        return report("serial", 0)
    return _run_dask(fn, context, todo, workers, scheduler, finished, report, connect_timeout)


def _signum(exc):
    """The signal behind a KeyboardInterrupt: SIGTERM for the CLI's Terminated, else SIGINT."""
    return getattr(exc, "signum", signal.SIGINT)


MAX_HANDSHAKE_BYTES = 1 << 20
"""The largest first message a Dask scheduler may send (its handshake is a few hundred bytes)."""


def _tcp_address(scheduler):
    """(host, port) of a ``tcp://HOST:PORT`` (or ``HOST:PORT``) address, None for another protocol."""
    text = str(scheduler)
    scheme, sep, rest = text.partition("://")
    if not sep:
        scheme, rest = "tcp", text
    if scheme != "tcp":
        return None
    host, _, port = rest.rpartition(":")
    host = host.strip("[]")
    if not host or not port.isdigit() or not 0 < int(port) < 65536:
        return None  # not HOST:PORT: Dask's own parser says what is wrong with it
    return host, int(port)


def _probe(scheduler, timeout):
    """A bounded handshake: is a Dask scheduler at ``scheduler``?  Raises InputError naming the address if not.

    A Dask server writes its handshake first, as soon as it accepts a
    connection (``distributed.comm.core.Listener.on_connection``): an 8-byte
    length, then that many bytes.  This reads it within ``timeout`` seconds
    and at most :data:`MAX_HANDSHAKE_BYTES`, writing nothing, before Dask's
    own client connects: Dask reads whatever length another service's first
    bytes spell (``HTTP/1.1`` is 3.07 EiB) and allocates it, or waits without
    a bound.  Only for ``tcp://`` (a TLS or other transport is Dask's alone).
    """
    import socket
    import struct

    address = _tcp_address(scheduler)
    if address is None:
        return
    deadline = time.monotonic() + timeout
    try:
        sock = socket.create_connection(address, timeout=timeout)
    except OSError as exc:
        raise InputError(f"cannot reach the Dask scheduler at {scheduler!r} within {timeout} s: "
                         f"{exc.strerror or exc}") from None

    def read(n):
        data = b""
        while len(data) < n:
            left = deadline - time.monotonic()
            if left <= 0:
                raise TimeoutError
            sock.settimeout(left)
            chunk = sock.recv(min(n - len(data), 65536))
            if not chunk:
                raise EOFError
            data += chunk
        return data

    not_dask = f"no Dask scheduler answered at {scheduler!r}"
    with sock:
        try:
            head = read(8)
            (n,) = struct.unpack("<Q", head)
            if not 0 < n <= MAX_HANDSHAKE_BYTES:
                raise InputError(f"{not_dask}: the service there sent {head!r}, not a Dask handshake; give the "
                                 "address of a Dask scheduler (tcp://HOST:8786 by default)")
            read(n)
        except TimeoutError:
            raise InputError(f"{not_dask} within {timeout} s: the service there accepted the connection but sent no "
                             "Dask handshake; give the address of a Dask scheduler (tcp://HOST:8786 by "
                             "default)") from None
        except EOFError:
            raise InputError(f"{not_dask}: the service there closed the connection during the handshake") from None
        except OSError as exc:
            raise InputError(f"{not_dask}: {exc.strerror or exc}") from None


@contextlib.contextmanager
def _quiet_shutdown():
    """Dask's own log lines while a client or cluster closes after an error (the error is what is said)."""
    import logging

    loggers = [logging.getLogger(name) for name in ("distributed", "tornado", "asyncio")]
    levels = [lg.level for lg in loggers]
    for lg in loggers:
        lg.setLevel(logging.CRITICAL + 1)
    try:
        yield
    finally:
        for lg, level in zip(loggers, levels, strict=True):
            lg.setLevel(level)


def _client_class(distributed):
    class Client(distributed.Client):
        """A Client whose finalizer, after a failed start, closes it without a traceback on stderr."""

        def __del__(self):
            with contextlib.suppress(Exception), _quiet_shutdown():
                super().__del__()

    return Client


def _connect(distributed, workers, scheduler, timeout):
    """(client, cluster or None, mode)."""
    if scheduler is not None:
        _probe(scheduler, timeout)
        try:
            client = _client_class(distributed)(scheduler, timeout=timeout, set_as_default=False)
        except (OSError, TimeoutError, ValueError, TypeError, MemoryError) as exc:
            raise InputError(f"cannot reach the Dask scheduler at {scheduler!r} within {timeout} s: "
                             f"{_one_line(exc)}") from None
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
    # silence_logs CRITICAL: a task's error is raised here as it was raised on the worker (one named line from
    # the CLI); the workers' own "Compute Failed" ERROR records with its traceback would only repeat it
    # The scheduler's HTTP server (metrics) binds 8787 even without a dashboard, and warns over another
    # cluster's port ("Port 8787 is already in use ... Hosting the HTTP server on port N instead"): none is served.
    with dask.config.set(quiet), warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="Port .* is already in use", category=UserWarning)
        cluster = distributed.LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                           dashboard_address=None, silence_logs=logging.CRITICAL)
    try:
        client = distributed.Client(cluster, set_as_default=False)
    except BaseException:
        cluster.close()
        raise
    return client, cluster, "local cluster"


def _one_line(exc):
    return " ".join(str(exc).split())[:300] or type(exc).__name__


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
    except KeyboardInterrupt as exc:
        raise Interrupted(report(mode, nworkers, True), _signum(exc)) from None
    finally:  # in order: the tasks, the client, the cluster; Dask's shutdown logs silenced after an error
        with _quiet_shutdown() if sys.exc_info()[0] is not None else contextlib.nullcontext():
            if pending:
                with contextlib.suppress(Exception):
                    client.cancel(list(pending), force=True)
            with contextlib.suppress(Exception):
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


def _sha256(text):
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def _canonical(obj):
    return json.dumps(obj, sort_keys=True, separators=(",", ":"))


FORMAT = 2
"""The checkpoint layout: 2 = every file carries a SHA-256 checksum (format 1, before it, had none)."""

MAX_CHECKPOINT_BYTES = 1 << 30
"""The largest checkpoint file read back (1 GiB): a larger one is damaged, not read."""


class DamagedError(Exception):
    """A checkpoint file that cannot be trusted; ``str()`` says why (internal: turned into a note or an error)."""


class Checkpoint:
    """Finished batches of one run, kept in a directory so that a later run can skip them.

    Layout (format 2):

    ``DIR/manifest.json``
        ``kind``, ``fingerprint`` (of ``parameters``), ``batches`` (their
        number), ``parameters``, ``status`` (``"incomplete"`` until every batch
        is finished and the result files are written, then ``"complete"``),
        ``results`` (name -> ``sha256`` and ``bytes`` of each result file, once
        complete), ``format`` and ``sha256``: the checksum of the canonical JSON
        of every other member.
    ``DIR/batches/<key>.jsonl``
        a header line ``{"batch": key, "fingerprint": ..., "rows": n,
        "sha256": ...}`` (the checksum of the lines after it), then the
        batch's ``n`` records, one JSON object per line.
    ``DIR/<result files>``
        written by :meth:`finish` only when the run is complete: a result file
        under its final name is always a whole one (an interrupted run has
        none; its rows are in ``batches/``).

    Every file is written atomically (:func:`antires_sym._output.atomic_write`):
    complete on disk or absent, also after a killed run.  On resume a batch
    file that is empty, truncated, binary, changed (its checksum or row count
    does not match), of another batch or another run, or whose rows cannot be
    read, is never merged: ``note`` names it and the batch is computed again
    (and rewritten).  One that cannot be replaced (a directory, a FIFO) is an
    :class:`~antires_sym.errors.InputError` naming it, as is a damaged manifest.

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
    results : sequence of str
        The names of the result files :meth:`finish` writes (removed when a run
        resumes its unfinished batches, so that none outlives its rows).
    note : callable, optional
        ``note(message)``: a damaged batch file found on resume.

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
    FOLDER = "batches"

    def __init__(self, directory, kind, parameters, total, *, resume=False, results=(), note=None):
        self.directory, self.kind, self.total = os.fspath(directory), kind, total
        self.parameters, self.results, self.note = parameters, tuple(results), note
        self.fingerprint = fingerprint(parameters)
        self.folder = os.path.join(self.directory, self.FOLDER)
        old = self.check(self.directory, kind, resume=resume, results=self.results)
        if resume:
            if old["fingerprint"] != self.fingerprint:
                diff = sorted(k for k in set(parameters) | set(old["parameters"])
                              if parameters.get(k) != old["parameters"].get(k))
                raise InputError(f"--resume {self.directory!r} was written by a different {kind} (its parameters "
                                 f"differ: {', '.join(diff) or 'kind'}); give the same options, or a new --out")
            self.status = old["status"]
            return
        os.makedirs(self.folder, exist_ok=True)
        self.status = None
        self._manifest("incomplete")

    # -- checks before any work -----------------------------------------------------------

    @classmethod
    def check(cls, directory, kind, *, resume, results=()):
        """The directory of a run, checked before any work; returns the manifest read on resume (else None).

        A new run (``resume=False``): ``directory`` is made if needed; it must
        not hold a manifest or a non-empty ``batches`` folder, and ``batches``
        must not be a file.  A resumed one: the manifest must be whole (its
        checksum) and of a ``kind`` run, ``batches`` a writable folder.  In
        both, an existing result file must be a regular file.

        Raises
        ------
        InputError, OutputError
            Naming the file and what to do.
        """
        from ._output import _check_regular, check_directory

        directory = os.fspath(directory)
        what = "--resume" if resume else "--out"
        check_directory(directory, what=what, create=not resume)
        manifest = os.path.join(directory, cls.MANIFEST)
        folder = os.path.join(directory, cls.FOLDER)
        old = None
        if resume:
            if not os.path.lexists(manifest):
                raise InputError(f"--resume {directory!r}: no {kind} to resume there (no {cls.MANIFEST})")
            old = cls.read_manifest(directory, kind)
        elif os.path.lexists(manifest):
            raise InputError(f"{directory!r} already holds a run ({cls.MANIFEST}); continue it with "
                             f"--resume {directory}, or give another --out")
        if os.path.lexists(folder):
            if not os.path.isdir(folder):  # a link to a folder is one
                raise OutputError(f"{what} {directory!r}: {folder!r} exists and is not a directory; the finished "
                                  f"batches are kept in that folder: remove it, or give another {what}")
            if not resume and os.listdir(folder):
                raise OutputError(f"--out {directory!r}: {folder!r} holds files of an earlier run but there is no "
                                  f"{cls.MANIFEST}: they cannot be matched to a run; remove the folder, or give "
                                  "another --out")
            if not os.access(folder, os.W_OK | os.X_OK):
                raise OutputError(f"{what} {directory!r}: the folder {folder!r} is not writable")
        for name in results:
            _check_regular(os.path.join(directory, name), what)
        return old

    @classmethod
    def read_manifest(cls, directory, kind):
        """The manifest of the run in ``directory``, verified; a damaged one is an InputError saying what to do."""
        path = os.path.join(os.fspath(directory), cls.MANIFEST)
        try:
            text = _read_text(path)
            try:
                old = json.loads(text)
            except ValueError as exc:
                raise DamagedError(f"it is not JSON: {exc}") from None
            if not isinstance(old, dict):
                raise DamagedError(f"it is a JSON {type(old).__name__}, not an object")
            if old.get("format") != FORMAT:
                raise DamagedError("it has no checksum: written by an earlier version of antires_sym, whose "
                              "checkpoints cannot be verified" if "format" not in old else
                              f"its format is {old.get('format')!r}, not {FORMAT}")
            body = {k: v for k, v in old.items() if k != "sha256"}
            if old.get("sha256") != _sha256(_canonical(body)):
                raise DamagedError("its checksum does not match its content (changed or damaged)")
            for name, types in (("kind", str), ("fingerprint", str), ("batches", int), ("parameters", dict),
                                ("status", str), ("results", dict)):
                if not isinstance(old.get(name), types) or isinstance(old.get(name), bool):
                    raise DamagedError(f"its member {name!r} is missing or of the wrong type")
            if old["status"] not in ("incomplete", "complete"):
                raise DamagedError(f"its status {old['status']!r} is neither 'incomplete' nor 'complete'")
        except DamagedError as exc:
            raise InputError(f"--resume {os.fspath(directory)!r}: {cls.MANIFEST} is damaged ({exc}); the batches "
                             "there cannot be matched to a run without it: start the run again with a new --out "
                             f"(or remove {os.fspath(directory)!r})") from None
        if old["kind"] != kind:
            raise InputError(f"--resume {os.fspath(directory)!r} was written by a different {kind} (it holds a "
                             f"{old['kind']}); give the same options, or a new --out")
        return old

    # -- the manifest and the result files ------------------------------------------------

    def _manifest(self, status, results=None):
        body = {"kind": self.kind, "fingerprint": self.fingerprint, "batches": self.total,
                "parameters": self.parameters, "status": status, "results": results or {}, "format": FORMAT}
        body["sha256"] = _sha256(_canonical(body))
        _write_atomic(os.path.join(self.directory, self.MANIFEST), json.dumps(body, indent=1, sort_keys=True) + "\n")
        self.status = status

    def begin(self):
        """Batches are to be computed: the run is incomplete, and no result file is left under its name."""
        if self.status != "incomplete":
            self._manifest("incomplete")
        for name in self.results:
            with contextlib.suppress(FileNotFoundError):
                os.remove(os.path.join(self.directory, name))

    def finish(self, files):
        """Every batch is finished: write ``files`` (name -> text) together, then mark the run complete.

        Returns the paths written.  The manifest records each file's
        ``sha256`` and size; until it says ``"complete"`` the run is not.
        """
        from ._output import FileSet
        from ._signals import critical

        fs = FileSet()
        try:
            for name, text in files.items():
                with fs.open(os.path.join(self.directory, name)) as fh:
                    fh.write(text)
            with critical():  # the files and the manifest that says they are complete: a signal waits for both
                fs.commit()
                self._manifest("complete", {name: {"sha256": _sha256(text), "bytes": len(text.encode("utf-8"))}
                                            for name, text in files.items()})
        except BaseException:
            fs.discard()
            raise
        return fs.written

    # -- batches --------------------------------------------------------------------------

    def _path(self, key):
        return os.path.join(self.folder, f"{key}.jsonl")

    def _name(self, key):
        return f"{self.FOLDER}/{key}.jsonl"

    def save(self, key, records):
        """Write one batch's records (JSON-ready dicts) atomically, under a header with their checksum."""
        os.makedirs(self.folder, exist_ok=True)
        body = "".join(json.dumps(r) + "\n" for r in records)
        header = {"batch": key, "fingerprint": self.fingerprint, "rows": len(records), "sha256": _sha256(body)}
        _write_atomic(self._path(key), json.dumps(header) + "\n" + body)

    def _verified(self, key):
        """The records of batch ``key`` as written by :meth:`save`, or :class:`DamagedError` saying why not."""
        text = _read_text(self._path(key))
        if not text:
            raise DamagedError("it is empty")
        head, sep, body = text.partition("\n")
        try:
            header = json.loads(head)
        except ValueError:
            header = None
        if not isinstance(header, dict) or not {"batch", "rows", "sha256"} <= set(header):
            raise DamagedError("its first line is not a checkpoint header (written by an earlier version, or damaged)")
        if header["batch"] != key:
            raise DamagedError(f"it holds batch {header['batch']!r}")
        if header.get("fingerprint") != self.fingerprint:
            raise DamagedError("it belongs to another run")
        lines = body.splitlines(keepends=True)
        if not sep or _sha256(body) != header["sha256"]:
            raise DamagedError(f"its checksum does not match its rows ({len(lines)} of the {header['rows']} its header "
                          "declares): changed, truncated or damaged")
        if len(lines) != header["rows"]:
            raise DamagedError(f"it holds {len(lines)} rows, its header declares {header['rows']}")
        try:
            records = [json.loads(line) for line in lines]
        except ValueError as exc:
            raise DamagedError(f"a row is not JSON: {exc}") from None
        if not all(isinstance(r, dict) for r in records):
            raise DamagedError("a row is not a JSON object")
        return records

    def _refuse(self, key, exc):
        raise InputError(f"--resume {self.directory!r}: {self._name(key)} {exc}: it cannot be replaced by the "
                         "batch computed again; remove it") from None

    def resumed(self, keys, parse=None):
        """The finished batches among ``keys``: key -> records (each through ``parse``), verified.

        A batch file that is damaged (see the class docstring) or whose rows
        ``parse`` refuses (any ``Exception``) is left out, so that the batch is
        computed again, and ``note`` says so, naming the file.  A batch path
        that is not a regular file is an :class:`~antires_sym.errors.InputError`.
        """
        import stat

        out = {}
        for key in keys:
            path = self._path(key)
            try:
                mode = os.lstat(path).st_mode
            except FileNotFoundError:
                continue
            if not stat.S_ISREG(mode):
                from ._output import _kind

                self._refuse(key, f"is {'a symbolic link' if stat.S_ISLNK(mode) else _kind(mode)}, not a "
                                  "regular file")
            try:
                records = self._verified(key)
                if parse is not None:
                    try:
                        records = [parse(r) for r in records]
                    except Exception as exc:  # noqa: BLE001 - any refusal of a row: the batch is not trusted
                        raise DamagedError(f"a row cannot be read ({type(exc).__name__}: {exc})") from None
            except DamagedError as exc:
                if self.note is not None:
                    self.note(f"--resume {self.directory}: {self._name(key)} is damaged ({exc}): computing that "
                              "batch again")
                continue
            except OSError as exc:
                self._refuse(key, f"cannot be read ({exc.strerror or exc})")
            out[key] = records
        return out

    def done(self):
        """Keys of the batches found finished (and whole: see :meth:`resumed`)."""
        if not os.path.isdir(self.folder):
            return set()
        keys = sorted(name[:-6] for name in os.listdir(self.folder)
                      if name.endswith(".jsonl") and not name.startswith("."))
        return set(self.resumed(keys))

    def load(self, key):
        """The records of a finished batch, verified; a damaged one is an InputError naming it."""
        try:
            return self._verified(key)
        except DamagedError as exc:
            raise InputError(f"--resume {self.directory!r}: {self._name(key)} is damaged ({exc})") from None

    def write(self, name, text):
        """Write a result file ``DIR/name`` atomically; returns its path."""
        path = os.path.join(self.directory, name)
        _write_atomic(path, text)
        return path


def _read_text(path):
    """The UTF-8 text of a checkpoint file: a regular file of at most MAX_CHECKPOINT_BYTES, else DamagedError."""
    import stat

    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOFOLLOW", 0))
    except OSError as exc:
        if os.path.islink(path):
            raise DamagedError("it is a symbolic link, not a regular file") from None
        raise DamagedError(f"it cannot be read: {exc.strerror or exc}") from None
    with os.fdopen(fd, "rb") as fh:
        info = os.fstat(fh.fileno())
        if not stat.S_ISREG(info.st_mode):
            from ._output import _kind

            raise DamagedError(f"it is {_kind(info.st_mode)}, not a regular file")
        if info.st_size > MAX_CHECKPOINT_BYTES:
            raise DamagedError(f"it has {info.st_size} bytes, more than the {MAX_CHECKPOINT_BYTES} a checkpoint "
                               "file may")
        data = fh.read(MAX_CHECKPOINT_BYTES + 1)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise DamagedError(f"it is not UTF-8 text (binary?): {exc.reason} at byte {exc.start}") from None


def _sum(offset, items):
    """Doctest task: offset + sum of the batch."""
    return offset + sum(items)

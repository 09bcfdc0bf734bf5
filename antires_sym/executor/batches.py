"""Batches and what a run reports: the fixed-size chunks, the worker bounds, the report, the interrupt, progress."""

import contextlib
import os
import signal
import time
from dataclasses import dataclass

from .. import work
from ..errors import InputError, WorkLimitError
from ..progress import Bar


@dataclass(frozen=True)
class Batch:
    """One task: a stable ``key`` (checkpoint file name, task key) and a small picklable ``payload``."""

    key: str
    payload: object


def check_batch_size(size):
    """``size`` if it is a batch size (an integer >= 1), else :class:`~antires_sym.errors.InputError`.

    >>> check_batch_size(16)
    16
    """
    if isinstance(size, bool) or not isinstance(size, int) or size < 1:
        raise InputError(f"the batch size must be an integer >= 1, got {size!r}")
    return size


def chunks(items, size):
    """``items`` cut into consecutive tuples of ``size`` (the last one shorter).

    Examples
    --------
    >>> chunks("abcde", 2)
    [('a', 'b'), ('c', 'd'), ('e',)]
    """
    check_batch_size(size)
    items = tuple(items)
    return [items[i:i + size] for i in range(0, len(items), size)]


def default_workers():
    """The cores this process may use (the default number of local workers)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


WORKERS_PER_CORE = 2
"""Local workers per core at most: the batches are CPU-bound, more only share the cores and cost memory."""

WORKER_MEGABYTES = 150
"""Memory of one local worker process with the package loaded, rounded up (a Dask worker's 130 MB; a pool
worker shares the pages its server imported)."""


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
    """The most local workers: :data:`WORKERS_PER_CORE` per core and one per :data:`WORKER_MEGABYTES`.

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
    serial), ``mode`` ("serial", "process pool", "scheduler tcp://..."),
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


def tick(report, mode, workers, *, wall=False):
    """:func:`antires_sym.work.tick` between two batches; past ``--max-seconds`` its error carries what ran.

    The :class:`~antires_sym.errors.WorkLimitError` of the deadline gets
    ``report = report(mode, workers, True)`` (a task's own error, such as a
    size limit, does not); ``wall``: elapsed time, for work done by workers.
    """
    try:
        work.tick(wall=wall)
    except WorkLimitError as exc:
        exc.report = report(mode, workers, True)
        raise


def _one_line(exc):
    """An exception's text on one line, at most 300 characters (its type's name when it has none)."""
    return " ".join(str(exc).split())[:300] or type(exc).__name__


def _signum(exc):
    """The signal behind a KeyboardInterrupt: SIGTERM for the CLI's Terminated, else SIGINT."""
    return getattr(exc, "signum", signal.SIGINT)


def _sum(offset, items):
    """Doctest task: offset + sum of the batch."""
    return offset + sum(items)

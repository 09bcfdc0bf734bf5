"""Long work says so: an estimate before it starts, progress while it runs, limits that refuse it.

Exact work on a large model can take minutes (the result itself is large: at
N = 1000 a receptance entry is a ratio of two ~4350-digit integers).  Every
long task of the package goes through this module, in three steps:

1. **Estimate** before any work: an object with ``seconds`` (expected CPU
   time on the reference machine, :data:`REFERENCE`), ``megabytes`` (the size
   of the result and working set) and ``describe()`` (one line for a user).
   :class:`Estimate` is the generic one; :class:`~antires_sym.engines.banded.WorkEstimate`
   carries the numbers of an exact solve (bandwidth, digit growth) and has
   the same three members.
2. **Check** it: :func:`check` raises :class:`~antires_sym.errors.WorkLimitError`
   when it exceeds the limits in force (:func:`limits`, the CLI's
   ``--max-seconds`` / ``--max-megabytes``, or ``$ANTIRES_MAX_SECONDS`` /
   ``$ANTIRES_MAX_MEGABYTES``), and reports the estimate (standard error by
   default, see :func:`reporting`) when it is above :data:`REPORT_SECONDS`.
3. **Progress**: :func:`start` does step 2 and returns a :class:`Progress`;
   the task calls ``progress.update(fraction)`` as it goes (cheap: a bar on a
   terminal or in a notebook, elsewhere a line at most every :data:`INTERVAL`
   seconds, see :mod:`antires_sym.progress`; only for reported work) and uses
   it as a context manager, which writes the final time.

How another module uses it::

    from . import work

    est = work.Estimate("exact search over 400 points", seconds=40.0, megabytes=120.0)
    with work.start(est) as progress:
        for i, point in enumerate(points):
            ...
            progress.update((i + 1) / len(points))

Estimates are models fitted to measurements on the reference machine
(``benchmarks/bench_large.py`` prints them beside the measured times); they
are a guide to the order of magnitude (within about 2x on an idle machine;
other load makes the work slower, not the estimate).
"""

import contextlib
import contextvars
import math
import os
import sys
import time
from dataclasses import dataclass, fields

from .display import Result, jsonable
from .errors import InputError, WorkLimitError

__all__ = ["Estimate", "EstimateDisplay", "Progress", "limits", "current_limits", "check", "start", "reporting",
           "deadline", "tick",
           "REPORT_SECONDS", "INTERVAL", "REFERENCE", "DEFAULT_MAX_MEGABYTES", "check_environment", "ENVIRONMENT"]

REPORT_SECONDS = 3.0
"""Work estimated at or above this many seconds prints its estimate and its progress."""

INTERVAL = 5.0
"""Least time between two plain progress lines, seconds (:data:`antires_sym.progress.LINE_INTERVAL`;
``$ANTIRES_PROGRESS_INTERVAL`` sets another)."""

REFERENCE = "2-core x86-64 machine of benchmarks/README.md (Python 3.11, python-flint 0.9)"
"""Where the estimates' constants were measured."""

DEFAULT_MAX_MEGABYTES = 1024
"""Default limit on the estimated size of exact work (MB); no default time limit."""


class EstimateDisplay(Result):
    """The result protocol of an estimate (:mod:`antires_sym.display`): a short ``repr``, a one-row HTML table
    in Jupyter, ``to_dict`` and ``to_frame``.  An estimate class is a frozen dataclass (``repr=False``)
    with ``task``, ``seconds`` and ``megabytes`` and a :meth:`describe` line."""

    __slots__ = ()

    def _summary(self):
        return f"{self.task}: about {_duration(self.seconds)}, {self.megabytes:.3g} MB"

    def _row(self):
        row = {"task": self.task, "seconds": self.seconds, "megabytes": self.megabytes}
        row.update((f.name, getattr(self, f.name)) for f in fields(self) if f.name not in row)
        return row

    def to_dict(self):
        return jsonable({"type": type(self).__name__, **self._row(), "describe": self.describe()})


@dataclass(frozen=True, repr=False)
class Estimate(EstimateDisplay):
    """The expected cost of a task, known before it starts.

    Attributes
    ----------
    task : str
        What is done, for a user ("exact banded solve of Z(w) of ..., N = 1000").
    seconds : float
        Expected CPU time on :data:`REFERENCE`.
    megabytes : float
        Expected size of the result and working set.
    detail : str
        The numbers behind the estimate (sizes, digits), optional.

    Examples
    --------
    >>> Estimate("a long task", 12.5, 300).describe()
    'a long task: about 12 s and 300 MB (estimate)'
    >>> Estimate("a long task", 12.5, 300)
    <Estimate a long task: about 12 s, 300 MB>
    """

    task: str
    seconds: float
    megabytes: float
    detail: str = ""

    def describe(self):
        """One line for a user, printed before a long task."""
        extra = f"; {self.detail}" if self.detail else ""
        return f"{self.task}: about {_duration(self.seconds)} and {self.megabytes:.0f} MB (estimate){extra}"


def _duration(s):
    if s < 1:
        return f"{s:.2g} s"
    if s < 120:
        return f"{s:.0f} s"
    if s < 7200:
        return f"{s / 60:.0f} min"
    return f"{s / 3600:.1f} h"


_LIMITS = contextvars.ContextVar("antires_work_limits", default=(None, None))
_REPORT = contextvars.ContextVar("antires_work_report", default="stderr")


@contextlib.contextmanager
def limits(*, max_seconds=None, max_megabytes=None):
    """Limits for the work done inside the ``with`` block (``None``: keep the one in force).

    ``float("inf")`` removes a limit.  The CLI's ``--max-seconds`` and
    ``--max-megabytes`` set them for one command.

    Examples
    --------
    >>> with limits(max_seconds=10):  # doctest: +ELLIPSIS
    ...     check(Estimate("a 40 s task", 40, 1))
    Traceback (most recent call last):
    ...
    antires_sym.errors.WorkLimitError: a 40 s task: about 40 s and 1 MB (estimate), above the limit of 10 s ...
    """
    check_environment()  # a bad $ANTIRES_MAX_* is refused here, at the start, not when a limit is consulted
    old = _LIMITS.get()
    as_limit(max_seconds, "max_seconds")
    as_limit(max_megabytes, "max_megabytes")
    token = _LIMITS.set((old[0] if max_seconds is None else float(max_seconds),
                         old[1] if max_megabytes is None else float(max_megabytes)))
    try:
        yield
    finally:
        _LIMITS.reset(token)


def as_limit(v, name):
    """A limit given by a caller (``max_seconds``, ``max_megabytes``): ``None`` (the one in force) or a
    positive number (``float("inf")``: no limit), as a float; anything else is an
    :class:`~antires_sym.errors.InputError` naming ``name``.

    >>> as_limit(None, "max_megabytes"), as_limit(512, "max_megabytes")
    (None, 512.0)
    >>> as_limit(-1, "max_megabytes")
    Traceback (most recent call last):
    ...
    antires_sym.errors.InputError: max_megabytes must be a positive number, got -1
    """
    if v is None:
        return None
    if not isinstance(v, (int, float)) or isinstance(v, bool) or math.isnan(v) or v <= 0:
        raise InputError(f"{name} must be a positive number, got {v!r}")
    return float(v)


def _env(name, environ=None):
    text = (os.environ if environ is None else environ).get(name)
    if not text:
        return None
    try:
        v = float(text)
    except ValueError:
        raise InputError(f"{name}={text!r} is not a number") from None
    if math.isnan(v) or v <= 0:
        raise InputError(f"{name}={text!r} must be a positive number")
    return v


ENVIRONMENT = ("ANTIRES_MAX_SECONDS", "ANTIRES_MAX_MEGABYTES")
"""The limits that the environment can set (each a positive number; ``inf`` for no limit)."""


def check_environment(environ=None):
    """Refuse a bad ``$ANTIRES_MAX_*`` now: each must be a known name with a positive number.

    Called when limits are set (:func:`limits`, which the CLI enters before
    any work), so that ``ANTIRES_MAX_SECONDS=-5`` or a misspelt
    ``ANTIRES_MAX_SECOND=5`` is a named error at once, not a value ignored
    until (or unless) a limit is consulted.

    Examples
    --------
    >>> check_environment({"ANTIRES_MAX_SECONDS": "-5"})
    Traceback (most recent call last):
    ...
    antires_sym.errors.InputError: ANTIRES_MAX_SECONDS='-5' must be a positive number
    >>> check_environment({"ANTIRES_MAX_SECOND": "5"})  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    antires_sym.errors.InputError: ANTIRES_MAX_SECOND is not a limit of antires (known: ANTIRES_MAX_SECONDS, ...)
    """
    environ = os.environ if environ is None else environ
    for name in sorted(environ):
        if not name.startswith("ANTIRES_MAX_"):
            continue
        if name not in ENVIRONMENT:
            raise InputError(f"{name} is not a limit of antires (known: {', '.join(ENVIRONMENT)})")
        _env(name, environ)


def current_limits():
    """(max_seconds, max_megabytes) in force: :func:`limits`, else the environment, else (inf, default)."""
    sec, mb = _LIMITS.get()
    if sec is None:
        sec = _env("ANTIRES_MAX_SECONDS")
    if mb is None:
        mb = _env("ANTIRES_MAX_MEGABYTES")
    return (math.inf if sec is None else sec), (DEFAULT_MAX_MEGABYTES if mb is None else mb)


@contextlib.contextmanager
def reporting(to):
    """Where estimates and progress lines go inside the block.

    ``to`` is ``"stderr"`` (the default), ``None`` (silent: the CLI's
    ``--quiet``), a file object, or a callable taking one line (e.g.
    ``list.append``).  Progress bars and lines (:mod:`antires_sym.progress`)
    go to the same place.
    """
    token = _REPORT.set(to)
    try:
        yield
    finally:
        _REPORT.reset(token)


def _emit(line, *, end="\n"):
    to = _REPORT.get()
    if to is None:
        return
    if callable(to) and not hasattr(to, "write"):
        to(line)
        return
    stream = sys.stderr if to == "stderr" else to
    try:
        stream.write(f"antires: {line}{end}")
        stream.flush()
    except (OSError, ValueError):  # a closed or broken stream: reporting is best effort
        pass


def check(estimate, *, max_seconds=None, max_megabytes=None):
    """``estimate`` if it is within the limits, else :class:`~antires_sym.errors.WorkLimitError`.

    Explicit ``max_seconds`` / ``max_megabytes`` take precedence over the
    limits in force (:func:`current_limits`).  An estimate at or above
    :data:`REPORT_SECONDS` is reported before the work starts.
    """
    sec, mb = current_limits()
    sec = sec if max_seconds is None else as_limit(max_seconds, "max_seconds")
    mb = mb if max_megabytes is None else as_limit(max_megabytes, "max_megabytes")
    if estimate.seconds > sec:
        raise WorkLimitError(f"{estimate.describe()}, above the limit of {sec:g} s "
                             "(--max-seconds / work.limits(max_seconds=...))")
    if estimate.megabytes > mb:
        raise WorkLimitError(f"{estimate.describe()}, above the limit of {mb:g} MB "
                             "(--max-megabytes / work.limits(max_megabytes=...))")
    if estimate.seconds >= REPORT_SECONDS:
        _emit(estimate.describe())
    return estimate


class Progress:
    """Progress of one task: ``update(fraction)`` while it runs; a context manager.

    Silent unless the estimate was reported (at or above :data:`REPORT_SECONDS`)
    or under ``reporting(None)``.  Shown by :class:`antires_sym.progress.Bar`:
    a tqdm bar on a terminal or in a notebook, elsewhere a line at most every
    :data:`INTERVAL` seconds ("task: 40 %, 12 s elapsed, about 18 s left");
    leaving the block writes "task: done in 31 s" after such lines.
    """

    def __init__(self, estimate, *, quiet=None):
        self.estimate = estimate
        self.quiet = (estimate.seconds < REPORT_SECONDS) if quiet is None else quiet
        self.t0 = time.perf_counter()
        self.fraction = 0.0
        self._bar = None
        if not self.quiet and _REPORT.get() is not None:
            from .progress import Bar

            self._bar = Bar(self._task)

    @property
    def _task(self):
        return getattr(self.estimate, "task", None) or "exact work"

    def update(self, fraction):
        """The task is ``fraction`` (0..1) done."""
        self.fraction = fraction
        if self._bar is not None:
            self._bar.update(fraction)

    def __enter__(self):
        return self

    def __exit__(self, kind, value, tb):
        if self._bar is not None:
            self._bar.__exit__(kind, value, tb)
        return False


def start(estimate, *, max_seconds=None, max_megabytes=None):
    """:func:`check` the estimate (refuse or report it) and return its :class:`Progress`."""
    check(estimate, max_seconds=max_seconds, max_megabytes=max_megabytes)
    return Progress(estimate)


_DEADLINE = contextvars.ContextVar("antires_work_deadline", default=None)


@contextlib.contextmanager
def deadline(task, *, interrupt=False, progress=True):
    """For work that has no estimate in advance: ``--max-seconds`` enforced while it runs.

    Inside the block, :func:`tick` (called by the work between its steps)
    raises :class:`~antires_sym.errors.WorkLimitError` once the CPU time
    spent in the block exceeds the limit in force (:func:`current_limits`).
    The work is then refused after the limit rather than before it: the check
    is as fine as the steps (one exact gcd, one factorization).  Without a
    limit, ticks cost one context-variable lookup.

    With ``interrupt=True`` the limit holds also for work that calls no
    :func:`tick` (code of other modules, or of libraries): a CPU-time timer
    (``SIGPROF``) raises the error in the main thread once the limit is spent
    -- between two Python steps, so a single long call into a C library ends
    first.  Where the timer is not available (another thread, Windows) only
    the ticks check.

    With ``progress`` (the default), work that runs longer than a couple of
    seconds shows its elapsed time (:meth:`antires_sym.progress.Bar.pulse`:
    a line every :data:`INTERVAL` seconds off a terminal); work that reports
    its own progress passes ``progress=False``.

    Examples
    --------
    >>> with limits(max_seconds=1e-9), deadline("a long search"):  # doctest: +ELLIPSIS
    ...     sum(range(10**5)) and tick()
    Traceback (most recent call last):
    ...
    antires_sym.errors.WorkLimitError: a long search: stopped after ... s of CPU time, beyond the limit of 1e-09 s ...
    """
    sec = current_limits()[0]
    token = _DEADLINE.set(None if math.isinf(sec) else (task, sec, time.process_time(), time.monotonic()))
    cancel = _cpu_timer(task, sec) if interrupt and not math.isinf(sec) else None
    bar = None
    if progress and _REPORT.get() is not None:
        from .progress import Bar

        bar = Bar(task)
        bar.pulse()
    try:
        if bar is None:
            yield
        else:
            with bar:
                yield
    finally:
        if cancel is not None:
            cancel()
        _DEADLINE.reset(token)


_TIMER_MAX = 1e9
"""The longest CPU-time timer armed, s (about 32 years); a larger --max-seconds is checked between steps only."""


def _cpu_timer(task, sec):
    """Arm a CPU-time timer that raises WorkLimitError after ``sec`` s; returns its cancel, or None."""
    import signal
    import threading

    if not hasattr(signal, "setitimer") or threading.current_thread() is not threading.main_thread():
        return None
    if sec > _TIMER_MAX:  # setitimer's time_t overflows (1e40 s was an internal error); such a limit never trips
        return None

    def expired(signum, frame):
        raise WorkLimitError(f"{task}: stopped after {sec:g} s of CPU time, the limit (--max-seconds; the "
                             "estimate was below it, the work was not)")

    previous = signal.signal(signal.SIGPROF, expired)
    signal.setitimer(signal.ITIMER_PROF, sec, 1.0)  # again every CPU second, should code swallow the error

    def cancel():
        signal.setitimer(signal.ITIMER_PROF, 0)
        signal.signal(signal.SIGPROF, previous)
    return cancel


def tick(*, wall=False):
    """Between two steps of work under :func:`deadline`: raise if its limit is exceeded.

    The CPU time of this process is compared with the limit, or, with
    ``wall=True``, the elapsed time (for work done by other processes, such
    as the local workers, while this one waits).
    """
    d = _DEADLINE.get()
    if d is None:
        return
    task, sec, t0, w0 = d
    spent = (time.monotonic() - w0) if wall else (time.process_time() - t0)
    if spent > sec:
        raise WorkLimitError(f"{task}: stopped after {spent:.3g} s of {'elapsed' if wall else 'CPU'} time, "
                             f"beyond the limit of {sec:g} s (--max-seconds; this work has no estimate in "
                             "advance, so the limit is checked while it runs)")

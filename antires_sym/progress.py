"""Progress for the person waiting: a bar on a terminal or in a notebook, a plain line every few seconds elsewhere.

One class, :class:`Bar`, serves every long task of the package:

- ``bar(i, n, text)``: step ``i`` of ``n`` is done (the callback of
  :func:`antires_sym.executor.run`, of ``search`` and ``sweep``);
- ``bar.update(fraction)``: the task is ``fraction`` (0..1) done (what
  :class:`antires_sym.work.Progress` calls from inside an exact solve).

Where it goes is decided once, when the bar is made (``mode``):

``"bar"``
    a tqdm bar (``tqdm.auto``: an ipywidgets bar in a Jupyter kernel, a
    ``\\r`` bar on a terminal);
``"lines"``
    one plain line at most every :data:`LINE_INTERVAL` seconds, the first
    after :data:`FIRST_LINE` seconds, for a file, a pipe, a CI log or
    Jupyter's ``!antires`` (no control characters)::

        antires search: 120/441 candidates, 27 %, 41 s elapsed, about 110 s left

``"auto"`` (the default)
    ``"bar"`` when the stream is a terminal or the code runs in a notebook
    kernel, else ``"lines"``.

The stream is the one :func:`antires_sym.work.reporting` names (standard
error by default); ``work.reporting(None)`` (the CLI's ``--quiet``) silences
every bar, as it silences the estimates.  Work that ends within
:data:`FIRST_LINE` seconds writes no line at all.

Examples
--------
>>> lines, now = [], [0.0]
>>> bar = Bar("search", unit="candidates", mode="lines", file=lines.append, clock=lambda: now[0], heartbeat=False)
>>> for i in range(1, 5):
...     now[0] += 3.0
...     bar(i, 4)
>>> for line in lines:
...     print(line)
search: 1/4 candidates, 25 %, 3 s elapsed, about 9 s left
search: 3/4 candidates, 75 %, 9 s elapsed, about 3 s left
search: 4/4 candidates, done in 12 s
"""

import importlib.util
import math
import os
import re
import sys
import threading
import time

__all__ = ["Bar", "LINE_INTERVAL", "FIRST_LINE", "line_interval", "in_notebook"]

LINE_INTERVAL = 5.0
"""Least time between two plain progress lines, seconds."""

FIRST_LINE = 2.0
"""The first plain line comes this many seconds after the start (shorter work writes none)."""

_ETA = re.compile(r"\s*ETA [0-9.]+ (?:s|min)\s*$")


def line_interval():
    """Seconds between two plain lines: ``$ANTIRES_PROGRESS_INTERVAL`` (0: every step), else :data:`LINE_INTERVAL`."""
    text = os.environ.get("ANTIRES_PROGRESS_INTERVAL")
    if not text:
        return LINE_INTERVAL
    try:
        v = float(text)
    except ValueError:
        v = math.nan
    if not v >= 0 or math.isinf(v):
        from .errors import InputError

        raise InputError(f"ANTIRES_PROGRESS_INTERVAL={text!r} must be a number of seconds >= 0")
    return v


def in_notebook():
    """True inside a Jupyter (IPython kernel) session, where ``tqdm.auto`` draws a widget."""
    shell = sys.modules.get("IPython")
    if shell is None:
        return False
    try:
        ip = shell.get_ipython()
    except AttributeError:  # pragma: no cover - a stub IPython module
        return False
    return ip is not None and "IPKernelApp" in getattr(ip, "config", {})


def _tqdm_class():
    """tqdm.auto's class (a widget in a notebook), or tqdm's text bar where ipywidgets is missing (no warning)."""
    if in_notebook() and importlib.util.find_spec("ipywidgets") is None:
        from tqdm.std import tqdm
    else:
        from tqdm.auto import tqdm
    return tqdm


def _shape(stream):
    """{} (tqdm follows the terminal's size), or 80 x 24 for a terminal that reports none (tqdm would draw nothing)."""
    try:
        size = os.get_terminal_size(stream.fileno())
    except (AttributeError, OSError, ValueError):
        return {}
    return {"ncols": 80, "nrows": 24} if size.columns <= 0 or size.lines <= 0 else {}


def _duration(s):
    if s < 120:
        return f"{s:.0f} s"
    if s < 7200:
        return f"{s / 60:.1f} min"
    return f"{s / 3600:.1f} h"


class Bar:
    """The progress of one task (see the module docstring).

    Parameters
    ----------
    label : str
        What runs ("search", "sweep", "exact banded solve of ...").
    unit : str
        What ``i`` and ``n`` count ("candidates", "points"); none for a fraction.
    mode : {"auto", "bar", "lines"}
    file : stream, callable or None, optional
        Where to write: a stream, a callable taking one line (without the
        ``antires`` prefix), or None for the stream of
        :func:`antires_sym.work.reporting` (silent under ``reporting(None)``).
    interval : float, optional
        Seconds between two plain lines (default :func:`line_interval`: 5 s, or
        ``$ANTIRES_PROGRESS_INTERVAL``).
    clock : callable
        The time source (tests pass a fake one).
    eta : bool
        Lines say "about ... left" (from the mean time per step so far); off
        for steps of very different lengths.
    heartbeat : bool
        A background thread repeats the last state every ``interval`` (and
        refreshes a bar's elapsed time) while one step takes long, so that a
        line comes every few seconds even when the steps are slow.  Started
        at the first step, stopped by :meth:`close` or the last step.
    """

    def __init__(self, label, *, unit="", mode="auto", file=None, interval=None, clock=time.monotonic,
                 heartbeat=True, eta=True):
        from . import work

        if mode not in ("auto", "bar", "lines"):
            raise ValueError(f"unknown progress mode {mode!r}; choose auto, bar or lines")
        self.label, self.unit, self.clock = label, unit, clock
        self.interval = line_interval() if interval is None else interval
        self.file = work._REPORT.get() if file is None else file
        if self.file == "stderr":
            self.file = sys.stderr
        self._call = callable(self.file) and not hasattr(self.file, "write")
        if mode == "auto":
            tty = not self._call and self.file is not None and getattr(self.file, "isatty", lambda: False)()
            mode = "bar" if (tty or (self.file is sys.stderr and in_notebook())) else "lines"
        self.mode = mode
        self.t0 = clock()
        self._next = self.t0 + min(FIRST_LINE, self.interval)
        self._written = False
        self._tqdm = None
        self._state = None  # (i, n, text, fraction) of the last step
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._thread = None
        self._heartbeat = heartbeat
        self.eta = eta
        self.closed = False

    # -- the two ways to report ---------------------------------------------------------------

    def __call__(self, i, n, text=""):
        """Step ``i`` of ``n`` done; ``text`` is shown beside (a trailing "ETA ..." is replaced by the bar's own)."""
        self._show(i, n, _ETA.sub("", text or ""), None)

    def update(self, fraction):
        """The task is ``fraction`` (0..1) done."""
        self._show(None, None, "", min(max(float(fraction), 0.0), 1.0))

    def pulse(self, text=""):
        """Work of unknown length is running: the elapsed time is shown (a line every ``interval``)."""
        self._show(None, None, text, None)

    def close(self):
        """The task ended (also on error): the heartbeat stops, a bar is closed."""
        self._stop.set()
        with self._lock:
            if self._tqdm is not None and not self.closed:
                self._tqdm.close()
            self.closed = True

    def __enter__(self):
        return self

    def __exit__(self, kind, value, tb):
        with self._lock:
            if kind is None and not self.closed and self.mode == "lines" and self.file is not None and \
                    (self._written or self.clock() - self.t0 >= FIRST_LINE):
                self._line(f"{self.label}: done in {_duration(self.clock() - self.t0)}")
        self.close()
        return False

    # -- internals ----------------------------------------------------------------------------

    def _show(self, i, n, text, fraction):
        if self.file is None or self.closed:
            return
        with self._lock:
            if self.closed:
                return
            self._state = (i, n, text, fraction)
            if self.mode == "bar":
                self._bar(i, n, text, fraction)
            else:
                self._plain(i, n, text, fraction, self.clock())
        if self._heartbeat and self._thread is None and not self.closed:
            self._thread = threading.Thread(target=self._beat, name=f"antires progress: {self.label}", daemon=True)
            self._thread.start()

    def _beat(self):
        while not self._stop.wait(min(self.interval, 1.0) or 0.1):
            with self._lock:
                if self.closed or self._state is None:
                    return
                if self.mode == "bar":
                    if self._tqdm is not None:
                        self._tqdm.refresh()
                    continue
                i, n, text, fraction = self._state
                if (i is None or i < n) and (fraction is None or fraction < 1.0):
                    self._plain(i, n, text, fraction, self.clock())

    def _plain(self, i, n, text, fraction, now):
        if fraction is not None and fraction >= 1.0:
            return  # a fraction-driven task ends in __exit__ ("done in ...")
        if i is not None and i >= n:
            if self._written or now - self.t0 >= FIRST_LINE:
                self._line(f"{self.label}: {i}/{n}{' ' + self.unit if self.unit else ''}, done in "
                           f"{_duration(now - self.t0)}")
            self.closed = True
            self._stop.set()
            return
        if now < self._next:
            return
        self._next = now + self.interval
        spent = now - self.t0
        if i is None and fraction is None:  # pulse(): no total, the elapsed time only
            self._line(f"{self.label}: {_duration(spent)} elapsed" + (f" ({text.strip()})" if text.strip() else ""))
            return
        f = fraction if fraction is not None else (i / n if n else 0.0)
        count = "" if i is None else f"{i}/{n}{' ' + self.unit if self.unit else ''}, "
        left = f", about {_duration(spent * (1 - f) / f)} left" if f > 0 and self.eta else ""
        self._line(f"{self.label}: {count}{100 * f:.0f} %, {_duration(spent)} elapsed{left}"
                   + (f" ({text.strip()})" if text.strip() else ""))

    def _line(self, line):
        self._written = True
        if self._call:
            self.file(line)
            return
        try:
            self.file.write(f"antires {line}\n")
            self.file.flush()
        except (OSError, ValueError):  # a closed or broken stream: progress is best effort
            pass

    def _bar(self, i, n, text, fraction):
        if self._tqdm is None:
            tqdm = _tqdm_class()

            if i is None and fraction is None:  # pulse(): elapsed time only
                self._tqdm = tqdm(total=None, desc=self.label, file=self.file, mininterval=0.5, leave=True,
                                  bar_format="{desc}: {elapsed} elapsed{postfix}", **_shape(self.file))
            else:
                shape = _shape(self.file)
                self._tqdm = tqdm(total=100 if i is None else n, desc=self.label, unit=self.unit or "%",
                                  file=self.file, mininterval=0.5, leave=True, dynamic_ncols=not shape,
                                  bar_format=None if i is not None else "{l_bar}{bar}| {elapsed}<{remaining}",
                                  **shape)
        t = self._tqdm
        if i is None and fraction is None:
            if text:
                t.set_postfix_str(text.strip(), refresh=False)
            return
        done = round(100 * fraction) if i is None else i
        if text:
            t.set_postfix_str(text.strip(), refresh=False)
        if done > t.n:
            t.update(done - t.n)
        if i is not None and i >= n:
            t.close()
            self.closed = True
            self._stop.set()

"""SIGTERM (and SIGINT) as an orderly stop, and the short sections a signal must not cut.

A process killed by the default SIGTERM action runs no Python code: a file
being written under a temporary name stays behind, half written.  The
``antires`` command (:func:`antires_sym.cli.main`) therefore installs
:func:`handling` for its run: SIGTERM raises :class:`Terminated` (a
``KeyboardInterrupt``, so every cleanup path that Ctrl-C takes runs: the
temporary files of :func:`~antires_sym._output.atomic_write` and
:class:`~antires_sym._output.FileSet` are removed, the local workers are ended,
the finished batches of a search are kept), and the command exits with status
143 (128 + 15) and one line ``antires: terminated``.

:func:`critical` marks a few statements that must run whole: a temporary file
created *and* registered for its cleanup, a set of renames.  While one runs,
the handler only records the signal; it is raised when the section ends, so
the cleanup sees every temporary file there is.  Outside :func:`handling`
(the package used as a library, with Python's default handlers) the sections
cost a counter and change nothing.

Examples
--------
>>> with critical():
...     pass
>>> issubclass(Terminated, KeyboardInterrupt)
True
"""

import contextlib
import signal
import threading

__all__ = ["Terminated", "critical", "handling"]


class Terminated(KeyboardInterrupt):
    """SIGTERM (``signum`` 15) turned into an exception by :func:`handling`."""

    signum = signal.SIGTERM

    def __init__(self, signum=signal.SIGTERM):
        super().__init__("terminated")
        self.signum = signum


_state = {"depth": 0, "pending": None}


def _deliver(exc):
    if _state["depth"]:
        if _state["pending"] is None:
            _state["pending"] = exc
        return
    raise exc


def _on_sigterm(signum, frame):
    _deliver(Terminated(signum))


def _on_sigint(signum, frame):
    _deliver(KeyboardInterrupt())


@contextlib.contextmanager
def critical():
    """A section that a signal handled by :func:`handling` does not cut: it is raised at the end."""
    _state["depth"] += 1
    try:
        yield
    finally:
        _state["depth"] -= 1
        if _state["depth"] == 0 and _state["pending"] is not None:
            exc, _state["pending"] = _state["pending"], None
            raise exc


@contextlib.contextmanager
def handling():
    """SIGTERM raises :class:`Terminated`, SIGINT ``KeyboardInterrupt``, both deferred in :func:`critical`.

    Installed only in the main thread (``signal.signal`` works nowhere else);
    a SIGINT handler set by the caller (not Python's default) is left alone.
    The previous handlers come back at the end.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old_term = signal.signal(signal.SIGTERM, _on_sigterm)
    old_int = signal.getsignal(signal.SIGINT)
    if old_int is signal.default_int_handler:
        signal.signal(signal.SIGINT, _on_sigint)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, old_term)
        if old_int is signal.default_int_handler:
            signal.signal(signal.SIGINT, old_int)
        _state["pending"] = None

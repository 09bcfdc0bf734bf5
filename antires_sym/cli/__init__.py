"""The ``antires`` console script (also ``python -m antires_sym``).

One module per command (``alpha``, ``beta``, ``attach``, ``solve``, ``verify``, ``sweep``,
``search``, ``zeros``, ``model``, ``paper``), each with ``add_parser(subparsers)`` and ``run(args)``; the
options and printers they share are in ``_common``.  :func:`build_parser` only collects
them, and a command's module is imported when the command runs: ``antires paper`` imports
and builds only ``paper``'s parser (not the file readers, the executor or the other nine
commands' modules, which ``--format`` choices and ``--workers`` help would load); a command
line whose command is not plain (``antires --help``, an unknown command, an option before
it other than ``--debug`` or ``-q``) gets the parser of every command, as before.

Exit status (one error path, :func:`main`, for every command):

- 0: success;
- 1: no realizable solution (:class:`~antires_sym.errors.NoSolutionError`), or
  ``verify``'s "not verified";
- 2: bad input (every other :class:`~antires_sym.errors.AntiresError`, and
  argparse's usage errors): one line ``antires: error: ...`` naming the culprit;
- 3: an internal error (any other exception): one line ``antires: internal
  error: ... (please report)``; the traceback only with ``--debug``;
- 74: standard output cannot be written (closed, ``>&-``; a full device,
  ``> /dev/full``; an I/O error): one line ``antires: error: standard output
  cannot be written ...``.  Not 2: the command line was right and the same
  command succeeds once its output can be delivered; 74 is ``EX_IOERR`` of
  BSD's ``sysexits.h`` ("an error occurred while doing I/O on some file"),
  so a script can tell it from bad input (2) and from our bugs (3).  A closed
  standard output is found before any work;
- 130: interrupted (SIGINT, Ctrl-C): ``antires: interrupted``; what was
  finished and printed is kept;
- 141: standard output was closed early (``antires paper | head``), quietly, as
  for a program stopped by SIGPIPE;
- 143: terminated (SIGTERM): ``antires: terminated``, after the same orderly
  stop as Ctrl-C (:mod:`antires_sym._signals`): no file is left half written,
  the finished batches of a search are kept.

With ``--json`` standard output is one JSON object, ``"schema": "antires/1"`` first
(``antires_sym/schemas/<command>.json``); on a failure it carries
``{"error": {"type": ..., "message": ..., "exit": N}}`` (added to the command's
own object when it printed one, as ``alpha`` does for "no realizable root"); a usage
error under ``--json`` prints ``{"schema": ..., "error": ...}`` too.
"""

import argparse
import contextlib
import importlib
import io
import json
import os
import sys
import traceback

from .. import __version__, _signals, work
from ..errors import AntiresError, UsageError
from ._grammar import SCHEMA, Parser

__all__ = ["main", "build_parser", "EXIT_OK", "EXIT_NO_SOLUTION", "EXIT_INPUT", "EXIT_INTERNAL",
           "EXIT_INTERRUPTED", "EXIT_PIPE", "EXIT_IO", "EXIT_TERMINATED"]

#: The commands, in the order ``antires --help`` lists them; each is the module ``antires_sym.cli.<name>``,
#: imported by :func:`build_parser` when it is needed (``antires_sym.cli.COMMANDS`` gives the modules).
COMMAND_NAMES = ("alpha", "beta", "attach", "solve", "verify", "sweep", "search", "zeros", "model", "paper")

#: The top-level options that may stand before the command in a line whose command is found without argparse.
_TOP_FLAGS = ("--debug", "-q", "--quiet")

EXIT_OK, EXIT_NO_SOLUTION, EXIT_INPUT, EXIT_INTERNAL, EXIT_INTERRUPTED, EXIT_PIPE = 0, 1, 2, 3, 130, 141
EXIT_IO, EXIT_TERMINATED = 74, 143  # sysexits.h EX_IOERR; 128 + SIGTERM


def __getattr__(name):
    # ``antires_sym.cli.alpha`` and the others without importing them first (they load lazily), and the old
    # ``COMMANDS``: the command modules in order
    if name in COMMAND_NAMES:
        return importlib.import_module(f".{name}", __name__)
    if name == "COMMANDS":
        return tuple(importlib.import_module(f".{c}", __name__) for c in COMMAND_NAMES)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def command_of(argv):
    """The command that ``argv`` runs, when it can be told without argparse; else None.

    Only the plain form: ``[--debug] [-q | --quiet] COMMAND ...`` with COMMAND one of
    :data:`COMMAND_NAMES`.  Anything else before the command (``--help``, ``--version``, ``--``, an
    option argparse would refuse) and an unknown or missing command give None: :func:`build_parser`
    then builds every command's parser, so that the help, the usage and every error are argparse's own.

    >>> command_of(["--debug", "paper", "--plots", "out"]), command_of(["--help"]), command_of(["papers"])
    ('paper', None, None)
    """
    for a in argv:
        if a in _TOP_FLAGS:
            continue
        return a if a in COMMAND_NAMES else None
    return None


def build_parser(command=None):
    """The argparse parser of ``antires``.

    ``command`` (a name of :data:`COMMAND_NAMES`, or None): only that command's subparser is built, and
    only its module imported; the parse of a command line that runs it (:func:`command_of`) is the
    same as with every command's parser.  None: every command (``antires --help`` lists them).
    """
    parser = Parser(prog="antires", description="Exact design of antiresonances by structural modification.",
                    epilog="Exit status: 0 success, 1 no realizable solution, 2 bad input, 3 internal error "
                           "(please report), 130 interrupted.")
    parser.add_argument("--version", action="version", version=f"antires_sym {__version__}")
    parser.add_argument("--debug", action="store_true", help="print the traceback of an error")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name in COMMAND_NAMES if command is None else (command,):
        importlib.import_module(f".{name}", __name__).add_parser(sub)
    parser.add_argument("-q", "--quiet", action="store_true",
                        help="no progress and no work estimates on stderr (results and errors still print)")
    for p in sub.choices.values():  # `antires CMD ... --debug` too, for every command
        if "--debug" not in p._option_string_actions:
            p.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                           help="print the traceback of an error")
        if "--quiet" not in p._option_string_actions:
            p.add_argument("-q", "--quiet", action="store_true", default=argparse.SUPPRESS,
                           help="no progress and no work estimates on stderr (results and errors still print)")
    return parser


def _one_line(text):
    return " ".join(str(text).split())


class _StdoutUnwritableError(Exception):
    """Standard output cannot be written (closed, a full device, an I/O error); not a pipe whose reader left."""

    def __init__(self, exc=None):
        why = "it is closed" if exc is None else (getattr(exc, "strerror", None) or str(exc) or type(exc).__name__)
        super().__init__(f"standard output cannot be written ({why}); the output was not delivered")


class _Guarded:
    """Standard output whose write errors are :class:`_StdoutUnwritableError` (a closed pipe stays BrokenPipeError)."""

    def __init__(self, stream):
        self._stream = stream

    def _call(self, name, *args):
        try:
            return getattr(self._stream, name)(*args)
        except BrokenPipeError:
            raise
        except (OSError, ValueError) as exc:  # ValueError: "I/O operation on closed file"
            raise _StdoutUnwritableError(exc) from None

    def write(self, text):
        return self._call("write", text)

    def flush(self):
        return self._call("flush")

    def __getattr__(self, name):
        return getattr(self._stream, name)


def _failure(exc):
    """(exit status, JSON type name, message, stderr line) of an exception that ended a command."""
    if isinstance(exc, _StdoutUnwritableError):
        return EXIT_IO, "OutputError", str(exc), f"antires: error: {exc}"
    if getattr(exc, "signum", None) == _signals.Terminated.signum:  # SIGTERM, also as a search's Interrupted
        return EXIT_TERMINATED, "Terminated", "terminated", "antires: terminated"
    if isinstance(exc, KeyboardInterrupt):
        return EXIT_INTERRUPTED, "Interrupted", "interrupted", "antires: interrupted"
    msg = _one_line(exc)
    if isinstance(exc, AntiresError):
        status = exc.exit_status
        kind = "no solution" if status == EXIT_NO_SOLUTION else "error"
        return status, type(exc).__name__, msg, f"antires: {kind}: {msg}"
    msg = f"{type(exc).__name__}{': ' + msg if msg else ''}"
    return (EXIT_INTERNAL, type(exc).__name__, msg,
            f"antires: internal error: {msg} (please report; --debug prints the traceback)")


def _emit_json(buffered, error, out):
    """The command's JSON output with the error object added (or after it, if it is not one object)."""
    if error is None:
        out.write(buffered)
        return
    text = buffered.strip()
    if text:
        try:
            obj = json.loads(text)
        except ValueError:
            obj = None
        if isinstance(obj, dict) and "error" not in obj:
            obj["error"] = error
            out.write(json.dumps({"schema": SCHEMA, **obj}, indent=2) + "\n")
            return
        out.write(buffered if buffered.endswith("\n") else buffered + "\n")
    out.write(json.dumps({"schema": SCHEMA, "error": error}, indent=2) + "\n")


def _silence_stdout():
    """Point stdout at /dev/null so that the interpreter's final flush does not fail again."""
    with contextlib.suppress(Exception):
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())


@contextlib.contextmanager
def _reader_gone():
    """Writing a failure's JSON object to a closed pipe or an unwritable stdout: quietly dropped (the exit status
    is the failure's)."""
    try:
        yield
    except (OSError, _StdoutUnwritableError):  # a closed pipe, a full device
        _silence_stdout()


def main(argv=None):
    """Run ``antires``; returns the exit status (module docstring), never raises.

    A usage error (an unknown option, a missing argument, an output path
    refused at parse time) prints the usage and returns 2; ``--help`` and
    ``--version`` print and return 0.  Standard output closed by its reader
    (``antires model --json | head``: also while the JSON object, an error
    object or the last buffered lines are written) returns 141 quietly.

    ``argv`` None (the program itself: the ``antires`` console script, ``python -m antires_sym``)
    also has the interpreter's exit skip tearing down the objects of the imported libraries
    (:func:`_exit_quickly`).
    """
    if argv is None:
        _exit_quickly()
    with _signals.handling():  # SIGTERM: an orderly stop (exit 143), every cleanup path run
        try:
            if sys.stdout is None:  # `antires ... >&-`: Python found no file descriptor 1
                raise _StdoutUnwritableError()
            status = _main(argv)
            _Guarded(sys.stdout).flush()  # here, not at the interpreter's exit, where an error is "ignored"
            return status
        except BrokenPipeError:
            _silence_stdout()
            return EXIT_PIPE
        except (_StdoutUnwritableError, KeyboardInterrupt) as exc:  # before or after the command's own error path
            status, _, _, line = _failure(exc)
            if isinstance(exc, _StdoutUnwritableError):
                _silence_stdout()
            with contextlib.suppress(Exception):
                print(line, file=sys.stderr)
            return status


def _exit_quickly():
    """At the interpreter's exit, before its own clean-up, move every object to the collector's permanent
    generation (``gc.freeze``): the collections of the interpreter's finalization then skip the world of
    objects that SymPy, NumPy, mpmath, python-flint and matplotlib made, which the process's end hands back
    to the system anyway.

    Tearing them down cost 0.4-0.45 s of CPU after ``antires paper --plots`` had finished (0.03 s frozen)
    and 0.1-0.13 s after ``antires paper`` (benchmarks/README.md, ``bench_plots.py``).  Only what the
    collector would free is skipped: the ``atexit`` functions registered before this one run after it (its
    turn is at the exit), the standard streams are flushed, and files are closed by the commands
    themselves, as always.  Registered by :func:`main` run as the program (``argv`` None), not by a call
    ``main([...])`` from a process that goes on (a test, a notebook).
    """
    import atexit
    import gc

    atexit.unregister(gc.freeze)  # once, however often main() is called
    atexit.register(gc.freeze)


def _main(argv):
    argv = sys.argv[1:] if argv is None else [os.fspath(a) for a in argv]
    debug = "--debug" in argv
    parser = build_parser(command_of(argv))  # only the command's own module and parser, when it is plain
    try:
        with contextlib.redirect_stdout(_Guarded(sys.stdout)):  # --help > /dev/full: exit 74 (main)
            args, extra = parser.parse_known_args(argv)
        if extra:  # reported by the command's own parser, with its usage (not the top level's)
            sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
            sub.choices[args.command].error(f"unrecognized arguments: {' '.join(extra)} (see antires "
                                            f"{args.command} --help)")
    except UsageError as exc:
        exc.parser.print_usage(sys.stderr)
        print(f"{exc.parser.prog}: error: {_one_line(exc)}", file=sys.stderr)
        if "--json" in (argv[:argv.index("--")] if "--" in argv else argv):
            with _reader_gone():
                print(json.dumps({"schema": SCHEMA, "error": {"type": "UsageError", "message": _one_line(exc),
                                                              "exit": EXIT_INPUT}}, indent=2), flush=True)
        return EXIT_INPUT
    except SystemExit as exc:  # --help, --version
        return exc.code if isinstance(exc.code, int) else EXIT_OK
    args.argv = argv  # the command as given (a stopped search prints the exact --resume command)
    want_json = bool(getattr(args, "json", False))
    out = _Guarded(sys.stdout)
    buffer = io.StringIO() if want_json else None
    error = None
    try:
        with work.limits(max_seconds=getattr(args, "max_seconds", None),  # --max-seconds, --max-megabytes
                         max_megabytes=getattr(args, "max_megabytes", None)), \
                (work.reporting(None) if getattr(args, "quiet", False) else contextlib.nullcontext()), \
                contextlib.redirect_stdout(buffer if want_json else out):
            status = args.run(args)
        status = EXIT_OK if status is None else status
    except BrokenPipeError:  # `antires ... | head`: the reader left; not an error of ours
        _silence_stdout()
        return EXIT_PIPE
    except (Exception, KeyboardInterrupt) as exc:  # the one error path: every failure ends here
        status, kind, message, line = _failure(exc)
        if debug:
            traceback.print_exc(file=sys.stderr)
        if isinstance(exc, _StdoutUnwritableError):  # no JSON object either: stdout is what failed
            _silence_stdout()
            print(line, file=sys.stderr)
            return status
        with contextlib.suppress(Exception):
            sys.stdout.flush()
        print(line, file=sys.stderr)
        if want_json:
            error = {"type": kind, "message": message, "exit": status}
    if want_json:
        if error is None:
            _emit_json(buffer.getvalue(), error, out)  # a closed pipe here: 141 (main)
        else:
            with _reader_gone():  # the failure's own status stands (its line is on stderr)
                _emit_json(buffer.getvalue(), error, out)
                out.flush()
    return status

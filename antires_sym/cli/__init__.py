"""The ``antires`` console script (also ``python -m antires_sym``).

One module per command (``alpha``, ``beta``, ``attach``, ``verify``, ``sweep``,
``paper``), each with ``add_parser(subparsers)`` and ``run(args)``; the options
and printers they share are in ``_common``.  :func:`build_parser` only collects
them.

Exit status: 0 success, 1 no realizable solution, 2 bad input (the message
names the culprit).  ``--json`` prints one JSON object on standard output.
"""

import os
import sys

from .. import __version__
from ..errors import AntiresError, InputError, NoSolutionError
from . import alpha, attach, beta, paper, sweep, verify
from ._common import Parser

__all__ = ["main", "build_parser"]

#: The commands, in the order ``antires --help`` lists them.
COMMANDS = (alpha, beta, attach, verify, sweep, paper)


def build_parser():
    """The argparse parser of ``antires``."""
    parser = Parser(prog="antires", description="Exact design of antiresonances by structural modification.")
    parser.add_argument("--version", action="version", version=f"antires_sym {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for command in COMMANDS:
        command.add_parser(sub)
    return parser


def main(argv=None):
    """Run ``antires``; returns the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    limit = getattr(args, "max_megabytes", None)
    saved = os.environ.get("ANTIRES_MAX_MEGABYTES")
    try:
        if limit is not None:  # banded.check reads it; restored below
            os.environ["ANTIRES_MAX_MEGABYTES"] = str(limit)
        return args.run(args)
    except NoSolutionError as exc:
        print(f"antires: no solution: {exc}", file=sys.stderr)
        return 1
    except InputError as exc:
        print(f"antires: error: {exc}", file=sys.stderr)
        return 2
    except AntiresError as exc:
        print(f"antires: error: {exc}", file=sys.stderr)
        return 2
    finally:
        if limit is not None:
            if saved is None:
                os.environ.pop("ANTIRES_MAX_MEGABYTES", None)
            else:
                os.environ["ANTIRES_MAX_MEGABYTES"] = saved

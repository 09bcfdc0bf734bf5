"""``antires paper``."""

import contextlib
import gc
import os
import sys

from ._common import dps_arg, emit
from ._grammar import add_json, examples


def add_parser(subparsers):
    pp = subparsers.add_parser(
        "paper", help="reproduce the paper's examples: printed value beside computed value",
        description="The paper's numerical examples, with the printed and the computed values.",
        epilog=examples("antires paper", "antires paper --markdown", "antires paper --plots out/"))
    pp.add_argument("--dps", type=dps_arg, default=30, metavar="D",
                    help="working digits of the computed values (default 30; the other commands' --dps is the "
                         "digits they print)")
    fmt = pp.add_mutually_exclusive_group()
    add_json(fmt)
    fmt.add_argument("--markdown", action="store_true",
                    help="print only the Markdown table (the README's 'Reproducing the paper' block)")
    pp.add_argument("--plots", default=None, metavar="DIR",
                    help="also write the paper's figures as PNG files in DIR (created if needed): fig5.png ... "
                         "fig8.png, the design curves fig6_alpha, fig7_beta, fig8_beta and the frequency "
                         "responses fig6_frf, fig7_frf, fig8_frf")
    pp.set_defaults(run=run)


def run(args):
    from ..paper import format_table, reproduce

    if args.plots is not None:  # every target checked before the work (an empty name is refused)
        from ..plots import paper_figure_paths

        paper_figure_paths(args.plots)
    from ..paper import STEPS
    from ..progress import Bar

    n = len(STEPS) + (1 if args.plots is not None else 0)  # progress: a bar on a terminal, a line every 5 s elsewhere
    with Bar("paper", unit="steps", eta=False) as bar, _frozen() as freeze:  # the steps differ too much for an ETA
        rows = reproduce(args.dps, progress=lambda i, _, text: bar(i, n, text))
        if args.plots is not None:
            from ..display import figure_class
            from ..plots import save_paper_figures

            bar(len(STEPS), n, "figures")
            figure_class()  # matplotlib imported now, and its modules' objects frozen too
            freeze()
            paths = save_paper_figures(args.plots, dps=min(args.dps, 30))
            bar(n, n)
    if args.plots is not None:
        print(f"antires: wrote {len(paths)} figures to {args.plots}: "
              f"{', '.join(os.path.basename(p) for p in paths)}", file=sys.stderr)
    if args.json:
        from ..units import Units

        emit({"examples": [r.to_dict() for r in rows]}, units=Units("US"))  # the paper's helicopter
    elif args.markdown:
        print(format_table(rows))
    else:
        print("The paper's examples: printed value beside the value of the literal model (docs/model.md §2)")
        print(text_table(rows))
    return 0


@contextlib.contextmanager
def _frozen():
    """Keep the objects alive now out of the cyclic garbage collector while the work runs, then hand them back.

    ``gc.freeze`` moves every object the collector tracks (the modules imported: SymPy's, NumPy's, mpmath's,
    about 150,000 objects) to a permanent generation that its collections do not traverse; the work's own
    objects are collected as before.  ``paper --plots`` spent 0.15-0.2 s of CPU in three full collections
    that went through the imported modules again and again (0.02-0.03 s in one now: benchmarks/README.md,
    bench_plots.py).  Yields a function that freezes what is alive then too (after matplotlib's import).
    ``gc.unfreeze`` at the end puts them all back in the oldest generation, so that a caller's process
    (``main([...])`` in a test or a notebook) keeps its usual collections; a process that froze objects
    itself (a preforking server) is left as it is.
    """
    if gc.get_freeze_count():  # the caller's own frozen objects: not ours to unfreeze
        yield lambda: None
        return
    gc.freeze()
    try:
        yield gc.freeze
    finally:
        gc.unfreeze()


def text_table(rows, width=100):
    """The examples for a terminal, within ``width`` columns: one block per example (``--markdown``
    gives the Markdown table, whose lines are as long as its cells)."""
    import textwrap

    out = []
    for r in rows:
        out.append("")
        out.extend(textwrap.wrap(f"{r.figure}: {r.quantity}", width, subsequent_indent="    "))
        for label, text in (("paper", r.printed), ("computed", r.computed), ("difference", r.difference),
                            ("note", r.note)):
            if text:
                out.extend(textwrap.wrap(f"{label:>10}: {text}", width, subsequent_indent=" " * 14))
    return "\n".join(out)

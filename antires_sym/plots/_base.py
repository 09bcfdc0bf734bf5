"""What every figure family shares: the colours, the self-showing Figure, markers on the axes' edges.

Nothing here imports matplotlib at import time: a Figure is made (and matplotlib
loaded) by the first function that draws.
"""

import numpy as np

from ..display import new_figure as _new_figure


def Figure(**kwargs):
    """A new Figure that shows itself in Jupyter (:func:`antires_sym.display.figure_class`)."""
    return _new_figure(**kwargs)


COLORS = {
    "original": "#1f77b4",
    "modified": "#d95f02",
    "reduced": "#1f77b4",
    "increased": "#d62728",
    "antiresonance": "#1b9e77",
    "non-realizable": "#7f7f7f",
    "cancelled": "#7570b3",
    "pole": "#d62728",
    "realizable": "#1b9e77",
}
"""The colours of the plots (explicit, so no style state is read or changed)."""

_MORE = ("#7570b3", "#e7298a", "#66a61e", "#e6ab02", "#a6761d")


def _axes(ax, figsize=(8.0, 4.5)):
    if ax is not None:
        return ax
    fig = Figure(figsize=figsize, layout="constrained")
    return fig.add_subplot()


def _amplitude(v):
    """abs(v) as a float for QQ, QQ_I, mpmath, Python and NumPy numbers."""
    if hasattr(v, "x") and hasattr(v, "y") and not isinstance(v, (complex, np.generic)):
        return float(np.hypot(float(v.x), float(v.y)))  # a QQ_I element
    return float(abs(v))


def _param_name(param):
    s = str(param)
    return {"alpha": "α", "beta": "β"}.get(s, s)


def _mark_top(ax, x, **kw):
    """Markers at data x, on the top edge of the axes."""
    return ax.plot(x, [1.0] * len(x), transform=ax.get_xaxis_transform(), clip_on=False,
                   linestyle="none", **kw)


def _mark_bottom(ax, x, **kw):
    return ax.plot(x, [0.0] * len(x), transform=ax.get_xaxis_transform(), clip_on=False,
                   linestyle="none", **kw)


def _line(*args, **kwargs):
    """A legend handle (:class:`matplotlib.lines.Line2D`, imported here: on first use)."""
    from matplotlib.lines import Line2D

    return Line2D(*args, **kwargs)


def _patch(**kwargs):
    """A legend handle (:class:`matplotlib.patches.Patch`, imported on first use)."""
    from matplotlib.patches import Patch

    return Patch(**kwargs)


_SUPERSCRIPT = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")
_LOG_FORMATTER = []


def _plain_text(label):
    r"""matplotlib's mathtext tick label as plain text: ``$\mathdefault{2\times10^{-5}}$`` -> ``2×10⁻⁵``."""
    import re

    if not label.startswith("$"):
        return label
    body = label.removeprefix("$").removesuffix("$")
    body = body.removeprefix(r"\mathdefault{").removesuffix("}")
    body = re.sub(r"\^\{(-?\d+)\}", lambda m: m.group(1).translate(_SUPERSCRIPT), body)
    body = body.replace(r"\times", "×")
    return "−" + body[1:] if body.startswith("-") else body


def log_formatter(**kwargs):
    """matplotlib's log-axis formatter (:class:`~matplotlib.ticker.LogFormatterSciNotation`: the same ticks
    labelled, the same numbers) writing plain text, ``10⁻⁵``, instead of mathtext, ``$10^{-5}$``.

    The labels are the same numbers in the same place; a plain text is laid out and drawn as one
    string, where a formula is parsed and set box by box, which was about a fifth of the time taken
    to draw the paper's figures.
    """
    if not _LOG_FORMATTER:
        from matplotlib.ticker import LogFormatterSciNotation

        class PlainLogFormatter(LogFormatterSciNotation):
            """:class:`~matplotlib.ticker.LogFormatterSciNotation` in plain text (superscript digits)."""

            def __call__(self, x, pos=None):
                return _plain_text(super().__call__(x, pos))

            def format_data(self, value):
                return _plain_text(super().format_data(value))

        _LOG_FORMATTER.append(PlainLogFormatter)
    return _LOG_FORMATTER[0](**kwargs)


def log_scale(ax, axis="y"):
    """Put ``axis`` ("x" or "y") of ``ax`` on a log scale whose tick labels are plain text (:func:`log_formatter`)."""
    getattr(ax, f"set_{axis}scale")("log")
    a = getattr(ax, f"{axis}axis")
    a.set_major_formatter(log_formatter())
    a.set_minor_formatter(log_formatter(labelOnlyBase=False))  # as matplotlib's default minor formatter
    return ax


def _in_view(interval_t, loc_t, rtol=1e-10):
    """matplotlib's test of a tick to draw (``transforms._interval_contains_close``, which is private):
    ``loc_t`` in the transformed view interval, widened by ``rtol`` of its length."""
    a, b = sorted(interval_t)
    tol = (b - a) * rtol
    return a - tol <= loc_t <= b + tol


def fix_ticks(fig):
    """Give every axis of ``fig`` fixed tick locators and formatters: the ticks it would draw now, labelled
    as now; returns ``fig``.

    For a figure that is complete and about to be written once (the paper's ten: :func:`save_paper_figures
    <antires_sym.plots.paper.save_paper_figures>`).  matplotlib asks each axis's locator and formatter again
    every time it measures or draws the axis (about nine times a figure: the title's place, the axis label's,
    the tick labels' boxes, the drawing), and makes a :class:`~matplotlib.axis.Tick` (five artists) for every
    location the locator returns, also those outside the view that are never drawn (a log axis's minor
    locator returns whole decades: 28 ticks for the 10 drawn on the frequency axes).  Here the locations and
    labels are computed once, with the view limits final (the autoscaling done), as matplotlib's
    ``Axis._update_ticks`` computes them: the major labels with every major location (a formatter chooses
    its format from all of them), the minor locations without those of major ticks, then only the ticks
    inside the view are kept (``_interval_contains_close``'s test, :func:`_in_view`), and the major
    formatter's offset text (``1e-5`` above a linear axis) is kept too (an axis whose ticks were set by
    ``set_xticks``, a ``FixedLocator`` beside an automatic formatter, gets its labels fixed).  The same
    ticks, the same strings and the same offset: the same pixels (``tests/test_plots.py`` compares the
    files byte for byte).
    An interactive figure would not retick when zoomed: do not use this on a figure handed to a user.

    Examples
    --------
    >>> from antires_sym.plots import response_vs_dof
    >>> ax = response_vs_dof([1, -2, 3], [1, 0, 1], dofs=(1, 2, 3))
    >>> [float(t) for t in ax.yaxis.get_majorticklocs()][-2:]  # the automatic locator: 3.5 is above the view
    [3.0, 3.5]
    >>> ax = fix_ticks(ax.figure).axes[0]
    >>> type(ax.yaxis.get_major_locator()).__name__, [t.get_text() for t in ax.get_yticklabels()][-2:]
    ('FixedLocator', ['2.5', '3.0'])
    """
    from matplotlib.ticker import FixedFormatter, FixedLocator, NullLocator

    for ax in fig.axes:
        for axis in (ax.xaxis, ax.yaxis):
            lo, hi = sorted(axis.get_view_interval())  # the autoscaling done, as the first draw does it
            t = axis.get_transform()
            interval_t = t.transform([lo, hi])
            fixed = {}
            for which, locs_of in (("major", axis.get_majorticklocs), ("minor", axis.get_minorticklocs)):
                ticker = getattr(axis, which)
                if isinstance(ticker.locator, NullLocator) or isinstance(ticker.formatter, FixedFormatter):
                    continue  # nothing drawn, or fixed already (set_xticks' FixedLocator keeps its formatter)
                locs = np.asarray(locs_of())  # the minor ones without the major ones (remove_overlapping_locs)
                labels = ticker.formatter.format_ticks(locs)
                offset = ticker.formatter.get_offset()
                keep = [i for i, x in enumerate(locs) if _in_view(interval_t, t.transform(x))]
                fixed[which] = ([locs[i] for i in keep], [labels[i] for i in keep], offset)
            for which, (locs, labels, offset) in fixed.items():  # set after both are read: minor reads major
                formatter = FixedFormatter(labels)
                formatter.set_offset_string(offset)
                getattr(axis, f"set_{which}_locator")(FixedLocator(locs))
                getattr(axis, f"set_{which}_formatter")(formatter)
    return fig


def save(fig, path, *, dpi=110):
    """Write ``fig`` to ``path`` atomically (a temporary file renamed); an unwritable path is an
    :class:`~antires_sym.errors.OutputError`.  Returns ``path``."""
    from .._output import FIGURE_SUFFIXES, check_output, save_figure

    save_figure(fig, check_output(path, what="plot", suffixes=FIGURE_SUFFIXES), dpi=dpi)
    return path


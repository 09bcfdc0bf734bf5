"""The pole-zero map of a one-parameter design, drawn: natural frequencies and antiresonances against p.

Matplotlib's object-oriented API only, as :mod:`antires_sym.plots` (which
re-exports :func:`root_locus`): the function draws on the Axes given, or on a
new self-showing Figure (:func:`antires_sym.display.new_axes`: it displays in Jupyter with no magic),
and returns the Axes.

- poles (natural frequencies w_n(p)) and zeros (antiresonances of the DOF) as
  sampled curves, every point a certified root of an exact polynomial;
- pole-zero cancellations (a zero meets a pole) circled;
- avoidance bands shaded across the plot, and under them the parameter
  intervals that keep each band free of natural frequencies (exact ends).
"""

from ._base import _line, _patch

__all__ = ["root_locus", "mark_free_intervals"]

_POLE, _ZERO, _BAND, _FREE = "#d62728", "#1b9e77", "#ff7f0e", "#1f77b4"


def root_locus(pz, *, title=None, ax=None):
    """Natural frequencies and antiresonances of a DOF against one parameter, on one plot.

    ``pz`` is a :class:`~antires_sym.multi.poles.PoleZeroMap`.

    Examples
    --------
    >>> from antires_sym.models.chain import beam_chain
    >>> from antires_sym.methods.modification import Modification
    >>> from antires_sym.multi.poles import pole_zero_map
    >>> m = pole_zero_map(beam_chain(3), Modification((2,)), 5, (-0.5, 2), w_max=400, points=5)
    >>> ax = root_locus(m)
    >>> ax.get_xlabel()[:6], len(ax.lines) >= 2
    ('alpha1', True)
    """
    from ..display import new_axes

    ax = new_axes(ax, figsize=(8.0, 4.5))
    pp, pw, zp, zw = [], [], [], []
    for p, poles, zeros in pz.samples:
        pp += [p] * len(poles)
        pw += list(poles)
        zp += [p] * len(zeros)
        zw += list(zeros)
    ax.plot(pp, pw, "x", ms=3, color=_POLE)
    ax.plot(zp, zw, "o", ms=2.5, color=_ZERO)
    for c in pz.crossings:
        ax.plot([float(c.p)], [float(c.w)], "o", ms=10, mfc="none", color="k")
    for (lo, hi), free in zip(pz.bands, pz.free):
        ax.axhspan(float(lo), float(hi), color=_BAND, alpha=0.12, lw=0)
        mark_free_intervals(ax, free, pz.p_range, axis="x")
    g = pz.group
    ax.set_xlim(float(pz.p_range[0]), float(pz.p_range[1]))
    ax.set_ylim(0, float(pz.w_max))
    ax.set_xlabel(f"{g.name}: {g.describe()}", fontsize=8)
    ax.set_ylabel("ω (rad/s)")
    handles = [_line([], [], marker="x", color=_POLE, ls="none", label="natural frequencies (poles)"),
               _line([], [], marker="o", color=_ZERO, ls="none", label=f"antiresonances of DOF {pz.dof} (zeros)"),
               _line([], [], marker="o", color="k", mfc="none", ls="none", label="pole-zero cancellation")]
    if pz.bands:
        handles += [_patch(color=_BAND, alpha=0.3, label="avoidance band"),
                    _patch(color=_FREE, alpha=0.3, label="parameter keeps the band free")]
    ax.legend(handles=handles, fontsize=7, loc="upper right")
    ax.set_title(title or f"pole-zero map of DOF {pz.dof}", fontsize=9)
    return ax


def mark_free_intervals(ax, free, p_range, *, axis="x", label=None):
    """Shade the parameter intervals ``free`` (FreeInterval objects) along ``axis`` ("x" or "y") of ``ax``.

    On :func:`antires_sym.plots.locus` (p on the y axis) use ``axis="y"``; ``label`` is written beside the
    widest interval.
    """
    widest = None
    for f in free:
        lo, hi = f.bounds
        a = float(lo) if lo is not None else float(p_range[0])
        b = float(hi) if hi is not None else float(p_range[1])
        if axis == "x":
            ax.axvspan(a, b, ymin=0, ymax=0.04, color=_FREE, alpha=0.6, lw=0)
        else:
            ax.axhspan(a, b, xmin=0, xmax=0.03, color=_FREE, alpha=0.6, lw=0)
        if widest is None or b - a > widest[1] - widest[0]:
            widest = (a, b)
    if label and widest is not None:
        lo, hi = ax.get_ylim() if axis == "y" else ax.get_xlim()
        mid = (max(widest[0], lo) + min(widest[1], hi)) / 2
        if axis == "y":
            ax.annotate(label, (0.035, mid), xycoords=("axes fraction", "data"), fontsize=7, color=_FREE,
                        rotation=90, va="center")
        else:
            ax.annotate(label, (mid, 0.05), xycoords=("data", "axes fraction"), fontsize=7, color=_FREE,
                        ha="center")
    return ax

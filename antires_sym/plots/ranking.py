"""The ranking of a search (:class:`~antires_sym.search.SearchResult`) as horizontal bars."""

import mpmath
import numpy as np

from ._base import COLORS, _axes, _param_name, _patch, log_scale


def search_ranking(result, *, by="change", top=15, ax=None, title=None):
    """The best ``top`` candidates of a :class:`~antires_sym.search.SearchResult` as horizontal bars
    (|alpha| or beta, or the margin), best at the top; returns the Axes."""
    rows = result.ranked(by)[:top]
    ax = _axes(ax, (8.0, 0.6 + 0.32 * max(len(rows), 1)))
    if not rows:
        ax.text(0.5, 0.5, "no realizable antiresonance", transform=ax.transAxes, ha="center")
        return ax
    if by == "margin":
        vals, label = [float(r.margin) for r in rows], "margin to the nearest resonance (%)"
    elif by == "sensitivity":
        vals, label = [abs(float(r.sensitivity)) for r in rows], "|dp/dω|"
    else:
        vals = [abs(float(r.value)) if r.param == "alpha" else float(r.value) for r in rows]
        label = "change: |α| (Method 1) or β (Method 3)"
    names = [f"{r.name} → DOF {r.dof} at ω = {r.w}" for r in rows]
    y = np.arange(len(rows))[::-1]
    colors = [COLORS["antiresonance"] if r.param == "alpha" else COLORS["modified"] for r in rows]
    ax.barh(y, vals, color=colors)
    positive = [v for v in vals if v > 0]
    if positive and max(positive) / min(positive) > 100:  # several decades: a log axis shows them all
        log_scale(ax, "x")
    for yi, v, r in zip(y, vals, rows, strict=True):
        ax.annotate(f"{_param_name(r.param)} = {mpmath.nstr(mpmath.mpf(r.value), 4)}", (v, yi), xytext=(3, 0),
                    textcoords="offset points", va="center", fontsize=6)
    ax.set_yticks(y, names, fontsize=7)
    ax.margins(x=0.15)
    handles = [_patch(color=COLORS[k], label=t) for k, t, p in
               (("antiresonance", "Method 1 (α)", "alpha"), ("modified", "Method 3 (β)", "beta"))
               if any(r.param == p for r in rows)]
    ax.legend(handles=handles, fontsize=7, loc="upper right")
    ax.set_xlabel(label)
    ax.set_title(title or f"search: best {len(rows)} by {by}", fontsize=9)
    return ax


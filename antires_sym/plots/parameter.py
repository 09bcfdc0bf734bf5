"""The design curve: abs(x_k) against the design parameter (alpha for Method 1, beta for Method 3)."""

import mpmath
import numpy as np

from ..errors import InputError
from ._base import COLORS, _axes, _mark_bottom, _param_name, log_scale

# -- amplitude against the design parameter -------------------------------------------------

def _default_span(dr_roots, poles, lower, p0):
    """The bound, p = 0 and the realizable roots; realizable poles close by; a 25 % margin."""
    pts = [float(lower), float(p0)] + [float(r.value) for r in dr_roots if r.cls == "antiresonance"]
    lo, hi = min(pts), max(pts)
    width = hi - lo if hi > lo else 1.0
    near = [float(p.value) for p in poles if p.realizable and lo - width / 2 <= float(p.value) <= hi + width / 2]
    lo, hi = min([lo] + near), max([hi] + near)
    pad = 0.25 * (hi - lo) if hi > lo else 1.0
    return lo - pad, hi + pad


def parameter_response(response, dof, *, lo=None, hi=None, samples=1500, dps=15, title=None, ax=None):
    """abs(x_k) against the design parameter, log scale (Method 1: alpha, Method 3: beta).

    Realizable antiresonances (green), non-realizable real roots (grey) and
    cancelled roots of g_k (g_k = Delta = 0, violet crosses: not zeros of x_k)
    are marked on the curve's axis; every real pole of the response (a root of
    Delta) is a dashed red line; the realizable range (alpha > -1, beta > 0)
    is shaded and the unmodified structure (alpha = 0, beta = 0) is a thin
    black line.  The curve is x_k = numerator / denominator after the exact
    cancellation, so it is finite at cancelled roots.

    For a damped structure (a
    :class:`~antires_sym.response.ComplexRationalResponse`) the curve is
    abs(x_k) = sqrt(P / Q) and the marker is the realizable parameter of
    least amplitude (:func:`antires_sym.methods.damped.minimize_amplitude`), gid
    ``"minimum"``.

    Parameters
    ----------
    response : RationalResponse, ComplexRationalResponse or Antiresonance
        An :class:`~antires_sym.methods.modification.Antiresonance` uses its ``full``.
    dof : int
    lo, hi : float, optional
        The parameter range; default: the realizable bound, the unmodified
        value, every realizable antiresonance and the realizable poles close
        to them, with a 25 % margin.
    samples : int
        Grid points (the grid is refined geometrically next to each root and
        pole, so the dips and spikes are drawn deep).
    dps : int
        Digits of the certified roots written in the legend.

    Returns
    -------
    matplotlib.axes.Axes
        The curve is the line labelled ``"|x_k|"``; markers are labelled by
        class (``"antiresonance ..."`` with the value, ``"cancelled"``,
        ``"non-realizable"``), the first pole line ``"pole (Δ = 0)"``.

    Examples
    --------
    >>> from antires_sym.models import helicopter
    >>> from antires_sym.methods.modification import Modification
    >>> x = Modification((12, 19)).response(helicopter(), 60)
    >>> ax = parameter_response(x, 31)
    >>> [l.get_label() for l in ax.lines if l.get_label().startswith(("antires", "cancelled"))]
    ['antiresonance α = -0.993563', 'cancelled', 'antiresonance α = -0.760253']
    >>> ax.get_yscale(), [float(v) for v in ax.get_xlim()]
    ('log', [-1.25, 0.25])
    """
    full = getattr(response, "full", response)
    if not hasattr(full, "poles"):  # a ComplexRationalResponse: a damped structure
        return _damped_parameter_response(full, dof, lo=lo, hi=hi, samples=samples, dps=dps, title=title, ax=ax)
    dr = full[dof]
    ax = _axes(ax)
    name = _param_name(full.param)
    p0 = 0
    roots = dr.roots(dps)
    poles = full.poles(dps)
    if lo is None or hi is None:
        dlo, dhi = _default_span(roots, poles, full.lower, p0)
        lo = dlo if lo is None else lo
        hi = dhi if hi is None else hi
    if not hi > lo:
        raise InputError(f"empty parameter range: lo = {lo}, hi = {hi}")
    span = hi - lo
    real_roots = [r for r in roots if r.root.is_real and lo <= float(r.value) <= hi]
    real_poles = [float(p.value) for p in poles if p.root.is_real and lo <= float(p.value) <= hi]
    special = [float(r.value) for r in real_roots] + real_poles
    grid = [np.linspace(lo, hi, samples)]
    for c in special:
        offs = span * np.logspace(-9, -2, 30)
        grid.append(c - offs)
        grid.append(c + offs)
    p = np.unique(np.clip(np.concatenate(grid), lo, hi))
    p = p[~np.isin(p, special)]
    label = f"|x_{dof}|"
    if dr.identically_zero:
        ax.text(0.5, 0.5, f"x_{dof} ≡ 0 for every {name}", transform=ax.transAxes, ha="center")
    else:
        y = np.abs(dr.at_float(p))  # the cancelled form: finite at cancelled roots
        # break the line at the poles of x_k so that it does not join +inf to +inf
        for c in real_poles:
            i = np.searchsorted(p, c)
            p, y = np.insert(p, i, c), np.insert(y, i, np.nan)
        ax.plot(p, y, color=COLORS["original"], linewidth=1.3, label=label)
        log_scale(ax, "y")
    ax.axvspan(max(float(full.lower), lo), hi, color=COLORS["realizable"], alpha=0.08, linewidth=0,
               label=f"realizable ({name} > {full.lower})")
    if lo <= p0 <= hi:
        ax.axvline(p0, color="black", linewidth=0.7, label=f"unmodified ({name} = {p0})")
    for i, c in enumerate(real_poles):
        ax.axvline(c, color=COLORS["pole"], linestyle="--", linewidth=0.9,
                   label="pole (Δ = 0)" if i == 0 else "_nolegend_")
    style = {"antiresonance": dict(marker="v", markersize=10),
             "non-realizable": dict(marker="v", markersize=7),
             "cancelled": dict(marker="x", markersize=9, markeredgewidth=2)}
    seen = set()
    for r in real_roots:
        v = float(r.value)
        if r.cls == "antiresonance":  # one legend entry per realizable root, with its value
            lab = f"antiresonance {name} = {mpmath.nstr(r.value, min(dps, 6))}"
            ax.axvline(v, color=COLORS["antiresonance"], linestyle=":", linewidth=1.0)
        else:
            lab = r.cls if r.cls not in seen else "_nolegend_"
        seen.add(r.cls)
        _mark_bottom(ax, [v], color=COLORS[r.cls], label=lab, **style[r.cls])
    return _finish_parameter_axes(ax, lo, hi, name, dof, title)


def _finish_parameter_axes(ax, lo, hi, name, dof, title):
    """Range, labels, legend and title of an abs(x_k)-against-parameter plot."""
    ax.set_xlim(lo, hi)
    ax.set_xlabel(f"design parameter {name}")
    ax.set_ylabel(f"|x_{dof}({name})|")
    ax.legend(fontsize=7, loc="best")
    if title:
        ax.set_title(title, fontsize=10)
    return ax


def _damped_parameter_response(full, dof, *, lo, hi, samples, dps, title, ax):
    """abs(x_k) = sqrt(P / Q) of a damped design, its least-amplitude parameter marked."""
    from ..errors import NoSolutionError
    from ..methods.damped import minimize_amplitude

    ax = _axes(ax)
    name = _param_name(full.param)
    try:
        best = minimize_amplitude(full, dof, dps=dps)
    except NoSolutionError:
        best = None
    if lo is None or hi is None:
        pts = [float(full.lower), 0.0] + ([float(best.value)] if best is not None else [])
        pad = 0.25 * (max(pts) - min(pts))
        lo = min(pts) - pad if lo is None else lo
        hi = max(pts) + pad if hi is None else hi
    if not hi > lo:
        raise InputError(f"empty parameter range: lo = {lo}, hi = {hi}")
    p = np.linspace(lo, hi, samples)
    if best is not None and lo <= float(best.value) <= hi:  # refine next to the minimum
        offs = (hi - lo) * np.logspace(-9, -2, 30)
        p = np.unique(np.clip(np.concatenate([p, float(best.value) - offs, float(best.value) + offs]), lo, hi))
    y = np.abs(full.at_float(p, dofs=[dof])[0])
    ax.plot(p, y, color=COLORS["original"], linewidth=1.3, label=f"|x_{dof}| (damped)")
    log_scale(ax, "y")
    ax.axvspan(max(float(full.lower), lo), hi, color=COLORS["realizable"], alpha=0.08, linewidth=0,
               label=f"realizable ({name} > {full.lower})")
    if lo <= 0 <= hi:
        ax.axvline(0, color="black", linewidth=0.7, label=f"unmodified ({name} = 0)")
    if best is not None:
        kind = "exact zero" if best.exact_zero else "least amplitude"
        _mark_bottom(ax, [float(best.value)], color=COLORS["antiresonance"], marker="v", markersize=10,
                     label=f"{kind} {name} = {mpmath.nstr(best.value, min(dps, 6))}", gid="minimum")
    return _finish_parameter_axes(ax, lo, hi, name, dof, title)


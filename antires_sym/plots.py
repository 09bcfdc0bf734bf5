"""Plots of responses and designs: the paper's Figs. 5-8 and the design curves behind them.

Matplotlib's object-oriented API only: every function draws on the Axes it is
given, or on a new :class:`matplotlib.figure.Figure` (never pyplot, no rcParams
changed), and returns that Axes (``ax.figure`` is its Figure); the two-panel
and paper functions return Figures.  Nothing in the engine imports this module.

- :func:`response_vs_dof` -- amplitude per DOF, original and modified, the
  antiresonant DOF marked (paper Figs. 6-8);
- :func:`percent_reduction` -- 100 (1 - abs(x_mod) / abs(x_orig)) per DOF,
  increases in another colour (Fig. 5);
- :func:`parameter_response` -- abs(x_k) against alpha or beta on a log scale,
  antiresonances, cancelled roots and poles marked, the realizable range shaded;
- :func:`frequency_response` -- abs(x_k(w)) against the excitation frequency on
  a log scale, several structures, the exact resonances, antiresonances and
  cancelled pairs marked (:mod:`antires_sym.zeros`);
- :func:`design_figure`, :func:`coupled_figure` -- one Figure of two panels for
  a Method 1/3 design or a Method 2 coupling (what ``antires ... --plot`` writes);
- :func:`paper_figures` -- all of the above for the paper's examples
  (``antires paper --plots DIR`` writes them with :func:`save_paper_figures`).

Every Figure made here shows itself in Jupyter (it has ``_repr_png_``, and so do its Axes):
no ``%matplotlib`` magic and no pyplot call are needed, and outside Jupyter nothing changes.
Axis titles carry the model's units (:attr:`Structure.units <antires_sym.model.Structure.units>`).

Amplitudes are drawn in float64: they are pictures of exact results, not
results.  The numbers written on the figures (roots, designs) are the exact
engine's certified values.
"""

import mpmath
import numpy as np
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from .display import new_figure as _new_figure
from .errors import InputError, UnknownDOFError
from .models.helicopter import FUSELAGE_DOFS, PAPER_W


def Figure(**kwargs):
    """A new Figure that shows itself in Jupyter (:func:`antires_sym.display.figure_class`)."""
    return _new_figure(**kwargs)

__all__ = [
    "response_vs_dof",
    "percent_reduction",
    "parameter_response",
    "frequency_response",
    "resonances",
    "design_figure",
    "coupled_figure",
    "paper_figures",
    "save_paper_figures",
    "save",
    "COLORS",
    "zero_curves",
    "locus",
]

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


# -- Figs. 6-8: amplitude per DOF -----------------------------------------------------------

def response_vs_dof(original, modified=None, *, dofs=None, antiresonant=(),
                    labels=("original", "modified"), title=None, ax=None, helicopter_labels=None):
    """Response amplitude against DOF number, original and modified (paper Figs. 6-8).

    Parameters
    ----------
    original, modified : sequence
        Response vectors in DOF order (index k - 1 is DOF k): QQ, QQ_I, mpmath
        or float entries, e.g. ``RationalResponse.evaluate(0)`` and
        ``.evaluate(root.value)``.  ``modified`` may be None.
    dofs : sequence of int
        The DOF on the x axis (default the helicopter's fuselage DOF 23-44;
        odd: translations w in ft, even: rotations theta in rad).
    antiresonant : sequence of int
        DOF marked as antiresonant (a vertical line and a marker at zero).
    labels : (str, str)
    title : str, optional
    ax : matplotlib Axes, optional

    Returns
    -------
    matplotlib.axes.Axes
        Lines labelled ``labels[0]`` / ``labels[1]`` hold (DOF, amplitude);
        the markers of the antiresonant DOF have gid ``"antiresonant"``.

    Examples
    --------
    >>> ax = response_vs_dof([1, -2, 3], [1, 0, 1], dofs=(1, 2, 3), antiresonant=(2,))
    >>> [(l.get_label(), [float(y) for y in l.get_ydata()]) for l in ax.lines[:2]]
    [('original', [1.0, 2.0, 3.0]), ('modified', [1.0, 0.0, 1.0])]
    """
    ax = _axes(ax)
    if dofs is None:  # the helicopter's fuselage when the vector is the helicopter's, else every DOF
        dofs = range(1, len(original) + 1)
    dofs = tuple(dofs)
    if helicopter_labels is None:
        helicopter_labels = dofs == FUSELAGE_DOFS
    vectors = [(original, labels[0], COLORS["original"], "o")]
    if modified is not None:
        vectors.append((modified, labels[1], COLORS["modified"], "s"))
    for vec, lab, color, marker in vectors:
        n = len(vec)
        for k in dofs:
            if isinstance(k, bool) or not isinstance(k, int) or not 1 <= k <= n:
                raise UnknownDOFError(f"DOF {k!r} is not in the response (DOF are 1..{n})")
        ax.plot(dofs, [_amplitude(vec[k - 1]) for k in dofs], marker=marker, color=color,
                label=lab, markersize=4.5, linewidth=1.4)
    for i, k in enumerate(antiresonant):
        if k not in dofs:
            raise UnknownDOFError(f"antiresonant DOF {k!r} is not on the plot (DOF {dofs[0]}..{dofs[-1]})")
        ax.axvline(k, color=COLORS["antiresonance"], linestyle=":", linewidth=1.2)
        ax.plot([k], [0.0], marker="v", markersize=9, linestyle="none", color=COLORS["antiresonance"],
                label="antiresonant DOF" if i == 0 else "_nolegend_", zorder=5, gid="antiresonant")
        ax.annotate(f"DOF {k}", (k, 1.0), xycoords=("data", "axes fraction"), xytext=(0, 2),
                    textcoords="offset points", ha="center", va="bottom", fontsize=8,
                    color=COLORS["antiresonance"])
    ax.set_xticks(dofs)
    ax.tick_params(axis="x", labelsize=7)
    ax.set_xlabel("fuselage DOF (odd: translation w, ft; even: rotation θ, rad)"
                  if dofs == FUSELAGE_DOFS and helicopter_labels else "DOF")
    ax.set_ylabel("response amplitude |x|")
    ax.set_ylim(bottom=0)
    ax.legend(fontsize=8, loc="upper center")  # fuselage responses are smallest mid-fuselage
    if title:
        ax.set_title(title, fontsize=10, pad=14 if antiresonant else 6)
    return ax


# -- Fig. 5: percent reduction ------------------------------------------------------------

def percent_reduction(reductions, *, title=None, ax=None):
    """Percent reduction per DOF as bars, increases in another colour (paper Fig. 5).

    Parameters
    ----------
    reductions : sequence of design.Reduction
        From :func:`antires_sym.methods.design.reduction`.  A DOF whose original
        response is zero (percent None) is written "0/0" (or "from 0") on the
        axis instead of a bar.

    Returns
    -------
    matplotlib.axes.Axes
        ``ax.patches`` are the bars, in DOF order, height = percent reduction.

    Examples
    --------
    >>> from sympy import QQ
    >>> from antires_sym.methods.design import reduction
    >>> red = reduction([QQ(2), QQ(1), QQ(0)], [QQ(1), QQ(3, 2), QQ(0)], (1, 2, 3))
    >>> ax = percent_reduction(red)
    >>> [(float(b.get_x() + b.get_width() / 2), float(b.get_height())) for b in ax.patches]
    [(1.0, 50.0), (2.0, -50.0)]
    """
    ax = _axes(ax)
    shown = [r for r in reductions if r.percent is not None]
    x = [r.dof for r in shown]
    h = [float(r.percent) for r in shown]
    colors = [COLORS["increased"] if r.increased else COLORS["reduced"] for r in shown]
    ax.bar(x, h, color=colors, width=0.7)
    for r, v in zip(shown, h, strict=True):
        if r.increased:
            ax.annotate(f"{v:.1f} %", (r.dof, v), xytext=(0, -3), textcoords="offset points",
                        ha="center", va="top", fontsize=7, color=COLORS["increased"])
    for r in reductions:
        if r.percent is None:
            ax.annotate("0/0" if r.status == "both zero" else "from 0", (r.dof, 0), xytext=(0, 3),
                        textcoords="offset points", ha="center", va="bottom", fontsize=7, rotation=90)
    ax.axhline(0, color="black", linewidth=0.8)
    if h:
        ax.set_ylim(min(min(h) * 1.8, -8), max(max(h) * 1.1, 5))
    ax.set_xticks([r.dof for r in reductions])
    ax.tick_params(axis="x", labelsize=7)
    ax.set_xlabel("DOF")
    ax.set_ylabel("percent reduction  100 (1 − |x_mod| / |x_orig|)")
    ax.legend(handles=[Patch(color=COLORS["reduced"], label="reduced"),
                       Patch(color=COLORS["increased"], label="increased")], fontsize=8)
    if title:
        ax.set_title(title, fontsize=10)
    return ax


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
        ax.set_yscale("log")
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
    from .errors import NoSolutionError
    from .methods.damped import minimize_amplitude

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
    ax.set_yscale("log")
    ax.axvspan(max(float(full.lower), lo), hi, color=COLORS["realizable"], alpha=0.08, linewidth=0,
               label=f"realizable ({name} > {full.lower})")
    if lo <= 0 <= hi:
        ax.axvline(0, color="black", linewidth=0.7, label=f"unmodified ({name} = 0)")
    if best is not None:
        kind = "exact zero" if best.exact_zero else "least amplitude"
        _mark_bottom(ax, [float(best.value)], color=COLORS["antiresonance"], marker="v", markersize=10,
                     label=f"{kind} {name} = {mpmath.nstr(best.value, min(dps, 6))}", gid="minimum")
    return _finish_parameter_axes(ax, lo, hi, name, dof, title)


# -- frequency response ---------------------------------------------------------------------

def _float_matrices(structure):
    K = np.array(structure.K.to_Matrix(), dtype=float)
    M = np.array(structure.M.to_Matrix(), dtype=float)
    C = np.array(structure.C.to_Matrix(), dtype=float) if structure.damped else None
    f = np.array(structure.f.to_Matrix(), dtype=float)[:, 0]
    return K, M, C, f


def resonances(structure, lo=0.0, hi=np.inf, *, dof=None, rtol=1e-6, exact=True):
    """Undamped natural frequencies (rad/s) in [lo, hi]: det(K - w^2 M) = 0, as floats for plotting.

    Exact by default: the certified roots of det(K - lambda M)
    (:func:`antires_sym.methods.appendant.natural_frequencies`), or with ``dof`` the
    poles that x_dof shows after the exact cancellation
    (:func:`antires_sym.zeros.response`): a mode that the load does not
    excite, or that does not move DOF k (an antisymmetric mode under a
    symmetric load), cancels exactly and gives no peak.  A damped structure's
    damping is left out here (its resonances are those of the undamped
    structure).

    ``exact=False`` (a float-only picture) takes the generalized eigenvalues
    of (K, M) in float64 that are finite, real and nonnegative, and with
    ``dof`` keeps the modes whose participation phi_k (phi . f) / (phi . M
    phi) exceeds ``rtol`` times the largest one.

    Examples
    --------
    >>> from antires_sym.models import helicopter
    >>> [round(float(w), 4) for w in resonances(helicopter(), 1, 40)]
    [25.3195, 30.0, 31.6329]
    >>> [round(float(w), 4) for w in resonances(helicopter(), 1, 40, dof=31)]
    [25.3195, 31.6329]
    """
    if exact:
        from .zeros import Frequency, natural_frequencies, response

        s = structure.with_damping(None) if structure.damped else structure
        band = dict(lo=_qq_or_none(lo), hi=_qq_or_none(hi))
        found = response(s, dof).poles(dps=15, **band) if dof is not None \
            else natural_frequencies(s, dps=15, **band)
        return np.array(sorted(float(f) for f in found if isinstance(f, Frequency)))
    K, M, _, f = _float_matrices(structure)
    import scipy.linalg  # lazily: a figure without float resonances does not load SciPy

    lam, phi = scipy.linalg.eig(K, M)
    keep = np.isfinite(lam) & (np.abs(lam.imag) <= 1e-9 * np.maximum(1.0, np.abs(lam.real)))
    lam, phi = lam[keep].real, phi[:, keep].real
    if dof is not None:
        k = structure.dof_index(dof)
        part = np.abs(phi[k] * (f @ phi)) / np.abs(np.einsum("ij,ik,kj->j", phi, M, phi))
        keep = part > rtol * part.max()
        lam = lam[keep]
    w = np.sqrt(np.clip(lam, 0, None))
    return np.sort(w[(w >= lo) & (w <= hi)])


def _qq_or_none(x):
    """A float range end as an exact rational (its shortest decimal), None for 0 / infinity."""
    return None if x is None or not np.isfinite(x) else repr(float(x))


def _frf(K, M, C, f, k, w):
    """x_k at each w by direct solves (batched LAPACK)."""
    Z = K[None, :, :] - (w ** 2)[:, None, None] * M[None, :, :]
    if C is not None:
        Z = Z + 1j * w[:, None, None] * C[None, :, :]
    F = np.broadcast_to(f, (len(w), len(f)))[..., None]
    return np.linalg.solve(Z, F)[:, k, 0]


def _exact_markers(structure, dof, lo, hi, pencils=None):
    """(resonances, antiresonances, cancelled, damped zeros) in [lo, hi], from the exact roots.

    Undamped: the certified poles, zeros and cancelled pairs of x_k
    (:mod:`antires_sym.zeros`).  Damped: the exact real zeros as
    antiresonances, and Re w of the complex poles and zeros (the peaks and
    dips sit there when the damping is light).  ``pencils`` (a dict, or
    None): the evaluated pencil of each structure, kept by identity beside
    the structure itself and reused, so that det Z is built once per structure.
    """
    from .zeros import Frequency, response

    kept = pencils.get(id(structure)) if pencils is not None else None
    x = response(structure, dof, pencil=kept[1] if kept is not None and kept[0] is structure else None)
    if pencils is not None:
        pencils[id(structure)] = (structure, x.pencil)  # the structure is held: its id is not reused
    sp = x.spectrum(dps=15, lo=_qq_or_none(lo), hi=_qq_or_none(hi))

    def real(items):
        return np.array([float(f) for f in items if isinstance(f, Frequency)])

    def re(items):
        return np.array([float(f.w_enclosure.real.mid()) for f in items if not isinstance(f, Frequency)])

    def band(x):
        return x[(x >= lo) & (x <= hi)]

    res = np.sort(np.concatenate([real(sp.poles), band(re(sp.poles))]))
    # an undamped structure's zeros at no real frequency (lambda < 0 or complex) are not damped zeros:
    # no dip sits near Re w, so they are not drawn (they are listed by the Spectrum)
    damped = np.sort(band(re(sp.other_zeros))) if x.damped else np.array([])
    return res, real(sp.antiresonances), real(sp.cancelled), damped


def _float_markers(structure, dof, lo, hi, rtol=1e-6):
    """The same from float64 alone: the bordered pencil's real zeros (:func:`antires_sym.engines.pencil.frequencies`)
    and the eigenvalues of (K, M); a zero within 1e-6 (relative) of a mode x_k does not show is called cancelled."""
    from .engines.pencil import frequencies

    res = resonances(structure, lo, hi, dof=dof, rtol=rtol, exact=False)
    modes = resonances(structure, lo, hi, exact=False)
    hidden = np.array([m for m in modes if not np.any(np.abs(res - m) <= 1e-9 * max(m, 1.0))])
    lam = frequencies(structure, dof).real()
    z = np.sqrt(lam[lam >= 0])
    z = z[(z >= lo) & (z <= hi)]
    near = np.array([bool(len(hidden)) and bool(np.any(np.abs(hidden - x) <= 1e-6 * max(x, 1.0))) for x in z],
                    dtype=bool)
    return res, z[~near], z[near], np.array([])


def frequency_response(structures, dof, *, lo=None, hi=None, samples=1500, w=None, title=None, ax=None,
                       exact=True, input=None, pencils=None):
    """abs(x_k(w)) against the excitation frequency, log scale, for several structures.

    The curve of each structure is solved directly in float64 at every
    frequency (Z(w) x = f, as :mod:`antires_sym.engines.numeric`): a picture.  The
    markers are the exact engine's (:mod:`antires_sym.zeros`): its resonances
    (the natural frequencies x_k shows) with ``^`` on the top edge, its
    antiresonances (exact zeros of x_k, also those closer to a resonance than
    any grid step) with ``v`` on the bottom edge, and its cancelled pairs (a
    mode that the load does not excite or that DOF k does not see: no peak and
    no zero) with ``x`` on the bottom edge, in the curve's colour.  A damped
    structure's complex zeros are hollow ``v`` at Re w.  The excitation
    frequency ``w`` of the design is a dashed black line.

    Parameters
    ----------
    structures : Structure, or sequence of (label, Structure), or dict
        E.g. ``[("original", s), ("modified", s.with_scaled(...))]``; a
        coupled structure from :func:`~antires_sym.methods.appendant.assemble_coupled`.
    dof : int
    lo, hi : float, optional
        Frequency range, rad/s (lo > 0: a free-free structure has rigid-body
        modes at w = 0); by default from the first structure's natural
        frequencies (a third of the lowest nonzero one to 1.5 times the highest, at most
        three decades).
    samples : int
    w : number, optional
        The design's excitation frequency, marked with a dashed line; none by default.
    exact : bool
        False: markers from float64 only (the bordered pencil in lambda and
        the eigenvalues of (K, M), :func:`_float_markers`), for a picture of a
        model that should not be solved exactly.
    input : int, optional
        Draw the receptance R[dof, input] (a unit force at DOF ``input``)
        instead of the response to each structure's load.
    pencils : dict, optional
        Shared between calls (e.g. ``{}`` for a set of figures): the exact
        pencil of each structure drawn is kept there and reused, so that
        several DOF or figures of one structure build det(K - w^2 M) once
        (the markers are the same as without it).

    Returns
    -------
    matplotlib.axes.Axes
        One line per structure, labelled with its label, data (w, |x_k|);
        the markers are the lines labelled ``"<label>: antiresonance"``,
        ``"<label>: resonance"``, ``"<label>: cancelled"`` (and
        ``"<label>: damped zero"``), x data: their frequencies.

    Examples
    --------
    Two masses, load on the first: x_1 = 0 at w^2 = k_2 / m_2 = 400.

    >>> from sympy import QQ
    >>> from sympy.polys.matrices import DomainMatrix
    >>> K = DomainMatrix([[QQ(1400), QQ(-400)], [QQ(-400), QQ(400)]], (2, 2), QQ)
    >>> M = DomainMatrix([[QQ(2), QQ(0)], [QQ(0), QQ(1)]], (2, 2), QQ)
    >>> from antires_sym.model import Structure
    >>> s = Structure(M=M, K=K, f=DomainMatrix([[QQ(1)], [QQ(0)]], (2, 1), QQ))
    >>> ax = frequency_response([("two masses", s)], 1, lo=1, hi=100, w=None)
    >>> [float(x) for l in ax.lines if l.get_label() == "two masses: antiresonance" for x in l.get_xdata()]
    [20.0]
    """
    if hasattr(structures, "M"):
        structures = [("", structures)]
    elif isinstance(structures, dict):
        structures = list(structures.items())
    if lo is None or hi is None:
        dlo, dhi = _default_range(structures[0][1])
        lo = dlo if lo is None else lo
        hi = dhi if hi is None else hi
    if not 0 < lo < hi:
        raise InputError(f"frequency range must satisfy 0 < lo < hi, got lo = {lo}, hi = {hi}")
    ax = _axes(ax)
    units = getattr(structures[0][1], "units", None)
    palette = (COLORS["original"], COLORS["modified"]) + _MORE
    base = np.geomspace(lo, hi, samples)
    for i, (label, s) in enumerate(structures):
        k = s.dof_index(dof)
        if input is not None:
            j = s.dof_index(input)
            s = s.with_load([1 if r == j else 0 for r in range(s.N)])
        color = palette[i % len(palette)]
        K, M, C, f = _float_matrices(s)
        res, zeros, cancelled, damped_zeros = _exact_markers(s, dof, lo, hi, pencils) if exact else \
            _float_markers(s, dof, lo, hi)
        # refine next to each marked frequency so that peaks and dips are drawn deep
        special = np.concatenate([res, zeros, cancelled, damped_zeros])
        near = [r * (1 + sgn * np.logspace(-8, -2, 16)) for r in special for sgn in (-1, 1)]
        ws = np.unique(np.concatenate([base] + near)) if near else base
        ws = ws[(ws >= lo) & (ws <= hi) & ~np.isin(ws, np.concatenate([res, cancelled]))]
        amp = np.abs(_frf(K, M, C, f, k, ws))
        for r in res:
            j = np.searchsorted(ws, r)
            ws, amp = np.insert(ws, j, r), np.insert(amp, j, np.nan)
        name = label or s.name
        ax.plot(ws, amp, color=color, linewidth=1.2, label=name)
        _mark_top(ax, res, marker="^", markersize=6, color=color, label=f"{name}: resonance", gid="resonance")
        _mark_bottom(ax, zeros, marker="v", markersize=7, color=color, label=f"{name}: antiresonance",
                     gid="antiresonance")
        _mark_bottom(ax, cancelled, marker="x", markersize=7, markeredgewidth=1.6, color=color,
                     label=f"{name}: cancelled", gid="cancelled")
        if len(damped_zeros):
            _mark_bottom(ax, damped_zeros, marker="v", markersize=7, markerfacecolor="none", color=color,
                         label=f"{name}: damped zero", gid="damped zero")
    if w is not None and lo <= float(w) <= hi:
        ax.axvline(float(w), color="black", linestyle="--", linewidth=0.9, label=f"ω = {w} rad/s")
    marks = ("resonance", "antiresonance", "cancelled", "damped zero")
    handles = [h for h in ax.lines if h.get_gid() not in marks]
    drawn = {h.get_gid() for h in ax.lines if h.get_gid() in marks and len(h.get_xdata())}
    for gid, m, text, extra in (("resonance", "^", "resonance (peak of x_k)", {}),
                                ("antiresonance", "v", "antiresonance (x_k = 0)", {}),
                                ("cancelled", "x", "cancelled pair (mode not excited or not seen)", {}),
                                ("damped zero", "v", "damped zero (Re ω)", {"markerfacecolor": "none"})):
        if gid in drawn:  # a legend lists only what is drawn
            handles.append(Line2D([], [], marker=m, linestyle="none", color="0.4", label=text, **extra))
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlim(lo, hi)
    if hi / lo < 100:  # two decades or less: plain numbers on the minor ticks too (20, 30, ...; not 5.9 x 10^1)
        from matplotlib.ticker import LogFormatter

        for axis_formatter in (ax.xaxis.set_major_formatter, ax.xaxis.set_minor_formatter):
            axis_formatter(LogFormatter(labelOnlyBase=False, minor_thresholds=(2, 0.5)))
    ax.set_xlabel("excitation frequency ω (rad/s)")
    ax.set_ylabel(_units_axis(units, f"|x_{dof}(ω)|", "receptance" if input is not None else None))
    ax.legend(handles=handles, fontsize=7, loc="best")
    if title:
        ax.set_title(title, fontsize=10)
    return ax


def _units_axis(units, text, quantity):
    return units.axis(text, quantity) if units is not None and quantity is not None else text


def _default_range(structure):
    """(lo, hi) rad/s around a structure's natural frequencies (float eigenvalues of (K, M))."""
    import scipy.linalg

    K, M, _, _ = _float_matrices(structure)
    try:
        lam = scipy.linalg.eigh(K, M, eigvals_only=True)
    except (np.linalg.LinAlgError, ValueError):
        lam = np.linalg.eigvals(np.linalg.solve(M, K)).real
    w = np.sqrt(lam[lam > 1e-9 * max(np.max(np.abs(lam)), 1.0)])
    if not len(w):
        return 0.1, 100.0
    lo, hi = float(np.min(w)) / 3, float(np.max(w)) * 1.5
    return lo, min(hi, lo * 1e3)


def spectrum_plot(spectrum, *, ax=None, title=None):
    """The real frequencies of a :class:`~antires_sym.zeros.Spectrum` on a line: antiresonances (v),
    cancelled pairs (x), poles (^); returns the Axes."""
    ax = _axes(ax, (8.0, 2.2))
    style = {"antiresonance": ("v", COLORS["antiresonance"]), "cancelled": ("x", COLORS["cancelled"]),
             "pole": ("^", COLORS["pole"])}
    for kind, items in (("antiresonance", spectrum.antiresonances), ("cancelled", spectrum.cancelled),
                        ("pole", spectrum.poles)):
        xs = [float(f.w) for f in items if hasattr(f, "hz_radius")]
        if xs:
            m, c = style[kind]
            ax.plot(xs, [0.0] * len(xs), m, color=c, linestyle="none", markersize=8, label=f"{kind} ({len(xs)})")
    ax.set_yticks([])
    ax.set_xlabel("ω (rad/s)")
    if ax.lines:
        ax.legend(fontsize=7, loc="best")
    if title:
        ax.set_title(title, fontsize=9)
    return ax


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
        ax.set_xscale("log")
    for yi, v, r in zip(y, vals, rows, strict=True):
        ax.annotate(f"{_param_name(r.param)} = {mpmath.nstr(mpmath.mpf(r.value), 4)}", (v, yi), xytext=(3, 0),
                    textcoords="offset points", va="center", fontsize=6)
    ax.set_yticks(y, names, fontsize=7)
    ax.margins(x=0.15)
    handles = [Patch(color=COLORS[k], label=t) for k, t, p in
               (("antiresonance", "Method 1 (α)", "alpha"), ("modified", "Method 3 (β)", "beta"))
               if any(r.param == p for r in rows)]
    ax.legend(handles=handles, fontsize=7, loc="upper right")
    ax.set_xlabel(label)
    ax.set_title(title or f"search: best {len(rows)} by {by}", fontsize=9)
    return ax


# -- one design, one coupling ----------------------------------------------------------------

def _zero_dofs(y, x0, dofs, dps):
    """DOF whose modified response is zero to the working precision while the original is not."""
    scale = max(_amplitude(y[k - 1]) for k in dofs)
    tol = scale * 10.0 ** (-(dps // 2))
    return tuple(k for k in dofs if _amplitude(y[k - 1]) <= tol and _amplitude(x0[k - 1]) > tol)


def _default_dofs(full):
    """The helicopter's fuselage DOF 23-44 for the helicopter (its labels say so), else every DOF."""
    labels = tuple(getattr(full, "labels", ()) or ())
    if len(labels) >= FUSELAGE_DOFS[-1] and labels[FUSELAGE_DOFS[0] - 1] == "fuselage node 1 w":
        return FUSELAGE_DOFS
    return tuple(range(1, full.N + 1))


def design_figure(result, *, dofs=None, dps=15, title=None):
    """A design at a glance: abs(x_k) against its parameter, and the response per DOF at the design.

    Parameters
    ----------
    result : Antiresonance
        From :func:`~antires_sym.methods.modification.antiresonance` (alpha) or
        :func:`~antires_sym.methods.design.design_appendant` (beta).
    dofs : sequence of int, optional
        DOF of the right panel (default the fuselage DOF 23-44 for the
        helicopter, else every DOF of the response).
    dps : int
        Digits of the evaluation at the design.

    Returns
    -------
    matplotlib.figure.Figure
        Left: :func:`parameter_response`; right: :func:`response_vs_dof` at
        ``result.best()`` (only the original when nothing is realizable).
    """
    full = result.full
    dofs = tuple(dofs) if dofs is not None else _default_dofs(full)
    fig = Figure(figsize=(12.0, 4.2), layout="constrained")
    left, right = fig.subplots(1, 2)
    name = _param_name(full.param)
    parameter_response(result, result.dof, dps=dps, ax=left, title=f"DOF {result.dof} against {name}")
    x0 = full.evaluate(0, dps)
    if result.realizable:
        best = result.best()
        y = full.evaluate(best.value, dps)
        response_vs_dof(x0, y, dofs=dofs, antiresonant=_zero_dofs(y, x0, dofs, dps),
                        labels=("original", f"{name} = {mpmath.nstr(best.value, 6)}"), ax=right,
                        title=f"response at the design nearest to no change ({name} = {mpmath.nstr(best.value, 6)})")
    else:
        response_vs_dof(x0, dofs=dofs, ax=right, title=f"original response (no realizable {name})")
    fig.suptitle(title or full.description, fontsize=10)
    return fig


def coupled_figure(coupled, *, dofs=None, labels=None, dps=15, title=None):
    """Method 2 at a glance: original and modified response per DOF, and the percent reduction.

    ``coupled`` is a :class:`~antires_sym.methods.appendant.CoupledResponse`;
    returns a :class:`matplotlib.figure.Figure` with two Axes.
    """
    from .methods.design import reduction

    fig = Figure(figsize=(12.0, 4.2), layout="constrained")
    left, right = fig.subplots(1, 2)
    if dofs is None:
        host = getattr(getattr(coupled, "_host", None), "structure", None)
        dofs = _default_dofs(host) if host is not None else tuple(range(1, len(coupled.x) + 1))
    response_vs_dof(coupled.x0, coupled.x, dofs=dofs, labels=("original", "with appendants"), ax=left,
                    antiresonant=_zero_dofs(coupled.x, coupled.x0, dofs, dps))
    percent_reduction(reduction(coupled.x0, coupled.x, dofs, labels, dps=dps), ax=right)
    fig.suptitle(title or f"{', '.join(a.name for a in coupled.appendants)} at ω = {coupled.w} rad/s", fontsize=10)
    return fig


# -- the paper's figures ---------------------------------------------------------------------

PRINTED = {
    "fig5": "reductions 6 % ... 56 %, one DOF +5 %",
    "fig6": "stiffness reduced by 76 %",
    "fig7": "EI = 2.628e7, m0 = 0.8760",
    "fig8": "EI = 2.607e8, m0 = 8.690",
}
"""What the paper prints for each figure (docs/model.md §3), written on the figures beside our values."""


def _fmt(x, n=4):
    return mpmath.nstr(x, n)


def _sci(x, n=4):
    """2.682e7, not mpmath's 2.682e+7."""
    return mpmath.nstr(x, n, min_fixed=0, max_fixed=0).replace("e+", "e")


def _paper_axes():
    """One Axes on a Figure of the default size without a layout engine (see :func:`_fit`)."""
    return Figure(figsize=(8.0, 4.5)).add_subplot()


def _fit(ax):
    """Fixed margins for a single-Axes figure of 8 x 4.5 in, the top one from the title's lines.

    The paper's ten figures share one shape, so their margins are known in
    advance: a layout engine (constrained layout) would measure every text
    for each figure before drawing it, which costs as much as the drawing.
    """
    lines = ax.get_title().count("\n") + 1 if ax.get_title() else 0
    ax.figure.subplots_adjust(left=0.095, right=0.985, bottom=0.12, top=0.97 - 0.052 * lines)
    return ax.figure


def paper_figures(structure=None, *, dps=15, mass_model="consistent"):
    """The paper's Figs. 5-8 and the design curves behind them, as Figures.

    Parameters
    ----------
    structure : Structure, optional
        The host (default the literal 44-DOF helicopter at Omega = 30 rad/s).
    dps : int
        Digits of the certified roots.
    mass_model : str
        Mass model of the attached beam (Figs. 5, 7, 8).

    Returns
    -------
    dict of str to matplotlib.figure.Figure
        ``fig5`` (percent reduction), ``fig6``, ``fig7``, ``fig8`` (response
        per fuselage DOF, original and modified), ``fig6_alpha``,
        ``fig7_beta``, ``fig8_beta`` (abs(x_k) against the design parameter),
        ``fig6_frf``, ``fig7_frf``, ``fig8_frf`` (abs(x_k(w)) before and after).
        Titles give the computed values beside the printed ones.

    Notes
    -----
    The frequency responses mark their resonances, antiresonances and
    cancelled pairs from the exact roots (:mod:`antires_sym.zeros`, the
    frequencies ``antires zeros`` prints), the pencil of the original
    helicopter built once for its three DOF (``pencils``).  All ten figures
    share one shape, so their margins are fixed (:func:`_fit`) instead of a
    layout engine measuring every text before drawing.
    """
    from .impedance import Receptance
    from .methods.appendant import assemble_coupled, couple
    from .methods.design import design_appendant, reduction
    from .methods.modification import Modification, antiresonance
    from .models.helicopter import PAPER_OMEGA, helicopter
    from .paper import FIG5_MASS, FIG78_MASS, paper_beam

    s = structure if structure is not None else helicopter(PAPER_OMEGA)
    w = PAPER_W
    host = Receptance(s, w)
    figs = {}
    pencils = {}  # the exact pencil of each structure, shared by its frequency responses

    c5 = couple(host, [paper_beam(s, FIG5_MASS, mass_model)])
    red = reduction(c5.x0, c5.x, FUSELAGE_DOFS, dps=dps)
    shown = [r for r in red if r.percent is not None]
    dec = [r for r in shown if not r.increased]
    inc = ", ".join(f"DOF {r.dof} +{-float(r.percent):.1f} %" for r in shown if r.increased) or "no increase"
    ax = percent_reduction(red, ax=_paper_axes(), title=(
        f"Fig. 5 — beam EI = 3e7, m0 = {FIG5_MASS} attached at DOF 29,30 and 37,38 ({mass_model} mass)\n"
        f"computed: reductions {min(float(r.percent) for r in dec):.1f} % … {max(float(r.percent) for r in dec):.1f} %"
        f", {inc}\npaper: {PRINTED['fig5']}"))
    figs["fig5"] = _fit(ax)

    a6 = antiresonance(s, Modification((12, 19), "stiffness"), 31, w, dps=dps)
    b6 = a6.best()
    x0 = a6.full.evaluate(0, dps)
    y6 = a6.full.evaluate(b6.value, dps)
    ax = response_vs_dof(x0, y6, dofs=FUSELAGE_DOFS, antiresonant=_zero_dofs(y6, x0, FUSELAGE_DOFS, dps),
                         ax=_paper_axes(),
                         labels=("original", f"EI of elements 12, 19 × (1 + α), α = {_fmt(b6.value)}"),
                         title=f"Fig. 6 — elements 12 and 19 modified to make DOF 31 antiresonant\n"
                               f"computed: α = {_fmt(b6.value, 6)}, stiffness reduced by "
                               f"{-100 * float(b6.value):.1f} %\npaper: {PRINTED['fig6']}")
    figs["fig6"] = _fit(ax)
    figs["fig6_alpha"] = _fit(parameter_response(
        a6, 31, dps=dps, ax=_paper_axes(),
        title="Fig. 6 design: |x_31| against α (EI of elements 12, 19 scaled by 1 + α)"))
    s6 = s.with_scaled((12, 19), "stiffness", mpmath.nstr(b6.value, 15))
    figs["fig6_frf"] = _fit(frequency_response(
        [("original", s), (f"α = {_fmt(b6.value)}", s6)], 31, lo=10, hi=150, w=w, ax=_paper_axes(), pencils=pencils,
        title="Fig. 6 design: frequency response of DOF 31, before and after"))

    for key, dof in (("fig7", 33), ("fig8", 35)):
        base = paper_beam(s, FIG78_MASS, mass_model)
        a = design_appendant(s, base, dof, w, dps=dps, receptance=host)
        b = a.best()
        x0 = a.full.evaluate(0, dps)
        y = a.full.evaluate(b.value, dps)
        values = dict((n, v) for n, _, v in a.designs[a.realizable.index(b)][1])
        ax = response_vs_dof(
            x0, y, dofs=FUSELAGE_DOFS, antiresonant=_zero_dofs(y, x0, FUSELAGE_DOFS, dps), ax=_paper_axes(),
            labels=("original", f"beam β × (EI = 3e7, m0 = {FIG78_MASS}), β = {_fmt(b.value)}"),
            title=f"Fig. {key[-1]} — a beam added to the fuselage to make DOF {dof} antiresonant ({mass_model} mass)\n"
                  f"computed: β = {_fmt(b.value)}, EI = {_sci(values['EI'])}, m0 = {_fmt(values['m0'])}"
                  f"\npaper: {PRINTED[key]}")
        figs[key] = _fit(ax)
        figs[f"{key}_beta"] = _fit(parameter_response(
            a, dof, dps=dps, ax=_paper_axes(), title=f"Fig. {key[-1]} design: |x_{dof}| against β (beam β EI, β m0)"))
        coupled = assemble_coupled(s, [(base, mpmath.nstr(b.value, 15))])
        figs[f"{key}_frf"] = _fit(frequency_response(
            [("original", s), (f"with the beam, β = {_fmt(b.value)}", coupled)], dof, lo=10, hi=150, w=w,
            ax=_paper_axes(), pencils=pencils,
            title=f"Fig. {key[-1]} design: frequency response of DOF {dof}, before and after"))
    return figs


#: The figures of :func:`paper_figures`, in the order :func:`save_paper_figures` writes them.
PAPER_FIGURES = ("fig5", "fig6", "fig6_alpha", "fig6_frf", "fig7", "fig7_beta", "fig7_frf",
                 "fig8", "fig8_beta", "fig8_frf")


def paper_figure_paths(directory):
    """The files :func:`save_paper_figures` writes in ``directory``, checked (and the folder made).

    Call it before the work: a target that is a directory, or a folder that
    cannot be written, is an :class:`~antires_sym.errors.OutputError` at once.
    """
    import os

    from ._output import check_directory, check_output

    check_directory(directory, what="plot directory")
    return [check_output(os.path.join(directory, f"{name}.png"), what="--plots", suffixes=(".png",))
            for name in PAPER_FIGURES]


def save_paper_figures(directory, *, dps=15, dpi=110, mass_model="consistent"):
    """Write :func:`paper_figures` as ``<directory>/<name>.png``, all or none; returns the paths written.

    The paths are checked before the figures are computed; the files are
    written under temporary names and renamed together once all are complete
    (:class:`antires_sym._output.FileSet`), so a failure leaves no partial set.
    """
    from ._output import FileSet

    paths = paper_figure_paths(directory)
    figs = paper_figures(dps=dps, mass_model=mass_model)
    with FileSet() as files:
        for name, path in zip(PAPER_FIGURES, paths, strict=True):
            files.figure(figs[name], path, dpi=dpi)
    return files.written


def save(fig, path, *, dpi=110):
    """Write ``fig`` to ``path`` atomically (a temporary file renamed); an unwritable path is an
    :class:`~antires_sym.errors.OutputError`.  Returns ``path``."""
    from ._output import FIGURE_SUFFIXES, check_output, save_figure

    save_figure(fig, check_output(path, what="plot", suffixes=FIGURE_SUFFIXES), dpi=dpi)
    return path


# -- several parameters (antires_sym.multi) ---------------------------------------------------

def _plane_window(result, span):
    """(lo1, hi1, lo2, hi2): the solutions and the no-change point, padded, clipped to ``span``."""
    pts = [[float(b.mid()) for b in s.balls] for s in result.solutions
           if all(abs(float(b.mid())) < span for b in s.balls)]
    base = [0.0 if g.kind == "alpha" else 1.0 for g in result.groups]
    pts.append(base)
    lows = [float(g.lower) for g in result.groups]
    out = []
    for i in range(2):
        xs = [p[i] for p in pts] + [lows[i]]
        lo, hi = min(xs), max(xs)
        pad = 0.15 * (hi - lo) + 0.05
        out += [lo - pad, hi + pad]
    return out


def zero_curves(result, *, window=None, samples=400, span=10.0, title=None, ax=None):
    """The targets' zero curves E_j(p1, p2) = 0 in the plane of two parameters (antires_sym.multi).

    Each target's curve (its numerator after cancellation) is drawn in its own
    colour, the poles (Delta = 0 at each target frequency) dashed grey, the
    realizable region (alpha > -1, beta > 0) shaded; the certified solutions
    are marked by class, and an under-determined result's least-cost point with
    the level set of the cost through it.  ``window``: (lo1, hi1, lo2, hi2).
    Curves are contours of float evaluations of the exact polynomials (a
    picture of exact results); the marked points are the certified ones.
    """
    from .multi.response import scaled_values

    if len(result.groups) != 2:
        raise InputError(f"zero_curves draws two parameters; this result has {len(result.groups)}")
    ax = _axes(ax, (6.5, 5.5))
    lo1, hi1, lo2, hi2 = window or _plane_window(result, span)
    A1, A2 = np.meshgrid(np.linspace(lo1, hi1, samples), np.linspace(lo2, hi2, samples))
    P = np.column_stack([A1.ravel(), A2.ravel()])
    g1, g2 = result.groups
    l1, l2 = float(g1.lower), float(g2.lower)
    ax.axvspan(max(l1, lo1), hi1, ymin=max(0.0, (l2 - lo2) / (hi2 - lo2)), ymax=1, color="#1b9e77", alpha=0.07,
               lw=0)
    ax.axvline(l1, color="#7f7f7f", lw=0.8, ls=":")
    ax.axhline(l2, color="#7f7f7f", lw=0.8, ls=":")
    handles = [Patch(color="#1b9e77", alpha=0.2, label="realizable region")]

    def contour(f, **kw):
        v = scaled_values(f, P).reshape(A1.shape)
        scale = np.max(np.abs(v)) or 1.0
        return ax.contour(A1, A2, v / scale, levels=[0.0], **kw)

    for resp in result.responses.values():
        contour(resp.Delta, colors="#bbbbbb", linestyles="dashed", linewidths=0.9)
    handles.append(Line2D([], [], color="#bbbbbb", ls="--", label="Δ = 0 (resonance)"))
    for i, (t, e) in enumerate(zip(result.targets, result.equations)):
        col = (COLORS["modified"], COLORS["original"], *_MORE)[i % 7]
        contour(e, colors=col, linewidths=1.6)
        handles.append(Line2D([], [], color=col, label=f"x_{t.dof} = 0 at ω = {t.w}"))
    marks = {"realizable": ("o", COLORS["realizable"]), "non-realizable": ("x", "#7f7f7f"),
             "spurious": ("s", COLORS["cancelled"])}
    for cls, (m, col) in marks.items():
        pts = [[float(b.mid()) for b in s.balls] for s in result.solutions if s.cls == cls]
        pts = [p for p in pts if lo1 <= p[0] <= hi1 and lo2 <= p[1] <= hi2]
        if pts:
            ax.plot(*zip(*pts), m, color=col, ms=7, mfc="none" if m != "x" else col, mew=1.6, linestyle="none")
            handles.append(Line2D([], [], marker=m, color=col, ls="none", mfc="none", label=cls))
    best = result.least_cost
    if best is not None:
        b = [float(v.mid()) for v in best.balls]
        ax.plot(*b, "*", color="#e6ab02", ms=16, mec="k", mew=0.8, zorder=5)
        handles.append(Line2D([], [], marker="*", color="#e6ab02", mec="k", ls="none", ms=12,
                              label=f"least cost ({', '.join(best.values[i].text[:8] for i in range(2))})"))
        if result.cost is not None and result.cost.kind == "weights":
            c1, c2 = (float(c) for c in result.cost.coefficients)
            level = float(best.cost.mid())
            ax.contour(A1, A2, c1 * A1**2 + c2 * A2**2 - level, levels=[0.0], colors="#e6ab02",
                       linestyles="dotted", linewidths=1.0)
    ax.set_xlim(lo1, hi1)
    ax.set_ylim(lo2, hi2)
    ax.set_xlabel(f"{result.groups[0].name}: {result.groups[0].describe()}", fontsize=8)
    ax.set_ylabel(f"{result.groups[1].name}: {result.groups[1].describe()}", fontsize=8)
    ax.legend(handles=handles, fontsize=7, loc="best")
    ax.set_title(title or f"zero curves on {result.model}", fontsize=9)
    return ax


def locus(result, *, samples=400, title=None, ax=None):
    """The antiresonance locus p*(ω) of one group (antires_sym.multi.locus): branches, folds, bands.

    The real roots of N(p, λ = ω²) are sampled in float along ω (exact
    polynomial, float roots: a picture); the turning points and band edges are
    the certified ones, the bands with a realizable antiresonance shaded.
    """
    ax = _axes(ax)
    lo, hi = (float(v) for v in result.w_range)
    ws = np.linspace(lo, hi, samples)
    f = result.curve
    deg = int(f.degrees()[0])
    pts_w, pts_p = [], []
    E = np.array(f.monoms(), dtype=float)
    c = np.array([float(v) for v in f.coeffs()])
    for w in ws:
        coeffs = np.zeros(deg + 1)
        np.add.at(coeffs, E[:, 0].astype(int), c * (w * w) ** E[:, 1])
        if not np.any(coeffs):
            continue
        r = np.polynomial.polynomial.polyroots(np.trim_zeros(coeffs, "b")) if np.count_nonzero(coeffs) > 1 else []
        for z in r:
            if abs(z.imag) <= 1e-9 * max(1.0, abs(z)):
                pts_w.append(w)
                pts_p.append(z.real)
    g = result.group
    ax.plot(pts_w, pts_p, ".", ms=1.5, color=COLORS["antiresonance"])
    ax.axhline(float(g.lower), color="#7f7f7f", lw=0.8, ls=":")
    for b in result.bands:
        ax.axvspan(float(b.lo), float(b.hi), color="#1b9e77", alpha=0.08, lw=0)
    for t in result.turning:
        ax.plot([float(t.w)], [float(mpmath.re(t.p))], "o", color="#d62728", mfc="none", ms=8)
    finite = [p for p in pts_p if abs(p) < 50]
    if finite:
        ax.set_ylim(min(finite + [float(g.lower)]) - 0.1, max(finite) + 0.1)
    ax.set_xlim(lo, hi)
    ax.set_xlabel("ω (rad/s)")
    ax.set_ylabel(f"{g.name}*: {g.describe()}", fontsize=8)
    ax.legend(handles=[Line2D([], [], marker=".", color=COLORS["antiresonance"], ls="none", label="antiresonances"),
                       Line2D([], [], marker="o", color="#d62728", mfc="none", ls="none", label="turning point"),
                       Patch(color="#1b9e77", alpha=0.2, label="realizable antiresonance exists")], fontsize=7)
    ax.set_title(title or f"locus of DOF {result.dof}", fontsize=9)
    return ax

from .plots_poles import root_locus  # noqa: E402,F401  (the pole-zero map: antires_sym/plots_poles.py)

"""Amplitude per DOF: the response before and after (paper Figs. 6-8), the percent reduction (Fig. 5),
and the two-panel figures of one design or one coupling (what ``antires ... --plot`` writes)."""

import mpmath

from ..errors import UnknownDOFError
from ..models.helicopter import FUSELAGE_DOFS
from ._base import COLORS, Figure, _amplitude, _axes, _param_name, _patch
from .parameter import parameter_response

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
    ax.legend(handles=[_patch(color=COLORS["reduced"], label="reduced"),
                       _patch(color=COLORS["increased"], label="increased")], fontsize=8)
    if title:
        ax.set_title(title, fontsize=10)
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
    from ..methods.design import reduction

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


"""The paper's Figs. 5-8 and the design curves behind them (``antires paper --plots DIR``)."""

import mpmath

from ..models.helicopter import FUSELAGE_DOFS, PAPER_W
from ._base import Figure, fix_ticks
from ._renderer import share_renderer
from .dofs import _zero_dofs, percent_reduction, response_vs_dof
from .frequency import frequency_response
from .parameter import parameter_response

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
    from ..impedance import Receptance
    from ..methods.appendant import assemble_coupled, couple
    from ..methods.design import design_appendant, reduction
    from ..methods.modification import Modification, antiresonance
    from ..models.helicopter import PAPER_OMEGA, helicopter
    from ..paper import FIG5_MASS, FIG78_MASS, paper_beam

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

    from .._output import check_directory, check_output

    check_directory(directory, what="plot directory")
    return [check_output(os.path.join(directory, f"{name}.png"), what="--plots", suffixes=(".png",))
            for name in PAPER_FIGURES]


def save_paper_figures(directory, *, dps=15, dpi=110, mass_model="consistent"):
    """Write :func:`paper_figures` as ``<directory>/<name>.png``, all or none; returns the paths written.

    The paths are checked before the figures are computed; the files are
    written under temporary names and renamed together once all are complete
    (:class:`antires_sym._output.FileSet`), so a failure leaves no partial set.
    """
    from .._output import FileSet

    paths = paper_figure_paths(directory)
    figs = paper_figures(dps=dps, mass_model=mass_model)
    for name in PAPER_FIGURES:  # complete, written once: the ticks computed once, not at every measure
        fix_ticks(figs[name])
    share_renderer([figs[name] for name in PAPER_FIGURES])  # one shape: texts measured once for all ten
    with FileSet() as files:
        for name, path in zip(PAPER_FIGURES, paths, strict=True):
            files.figure(figs[name], path, dpi=dpi)
    return files.written


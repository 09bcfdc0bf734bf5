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
  (``antires paper --plots DIR`` writes them with :func:`save_paper_figures`);
- :func:`zero_curves`, :func:`locus` -- several parameters (:mod:`antires_sym.multi`);
  :func:`root_locus` -- the pole-zero map of one parameter;
- :func:`spectrum_plot`, :func:`search_ranking` -- a spectrum on a line, a search's ranking.

One module per figure family: :mod:`~antires_sym.plots.dofs` (amplitude per DOF, Figs. 5-8, the
two-panel figures), :mod:`~antires_sym.plots.parameter` (the design curves),
:mod:`~antires_sym.plots.frequency` (frequency responses and their exact markers),
:mod:`~antires_sym.plots.paper` (the paper's ten figures), :mod:`~antires_sym.plots.plane` (several
parameters), :mod:`~antires_sym.plots.poles` (pole-zero maps), :mod:`~antires_sym.plots.ranking`
(search rankings); :mod:`~antires_sym.plots._base` holds what they share.  Importing this package
does not import matplotlib: the first figure drawn does.

Every Figure made here shows itself in Jupyter (it has ``_repr_png_``, and so do its Axes):
no ``%matplotlib`` magic and no pyplot call are needed, and outside Jupyter nothing changes.
Axis titles carry the model's units (:attr:`Structure.units <antires_sym.model.Structure.units>`).

Amplitudes are drawn in float64: they are pictures of exact results, not
results.  The numbers written on the figures (roots, designs) are the exact
engine's certified values.
"""

from ._base import COLORS, Figure, save
from .dofs import coupled_figure, design_figure, percent_reduction, response_vs_dof
from .frequency import frequency_response, resonances, spectrum_plot
from .paper import PAPER_FIGURES, PRINTED, paper_figure_paths, paper_figures, save_paper_figures
from .parameter import parameter_response
from .plane import locus, zero_curves
from .poles import mark_free_intervals, root_locus
from .ranking import search_ranking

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
    "root_locus",
    "mark_free_intervals",
    "spectrum_plot",
    "search_ranking",
    "paper_figure_paths",
    "PAPER_FIGURES",
    "PRINTED",
    "Figure",
]

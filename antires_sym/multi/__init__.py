"""Several parameters, several targets: simultaneous antiresonances solved exactly (``antires solve``).

One module per concept:

- :mod:`.groups` -- parameter groups: Method 1 (alpha, a property of elements
  scaled by 1 + alpha) or Method 3 (beta, an appendant scaled by beta);
- :mod:`.response` -- x_k(p_1..p_p) = g_k / Delta as exact multivariate
  polynomials over QQ, the host solved once per frequency;
- :mod:`.targets` -- (DOF, w) targets;
- :mod:`.elimination` -- every complex solution of a square system, exactly
  (resultants, number-field back-substitution: :mod:`.numberfield`);
- :mod:`.certify` -- Krawczyk boxes that hold exactly one solution (Arb);
- :mod:`.cost` -- least-cost designs: the Lagrange critical-point equations;
- :mod:`.solve` -- square, over- and under-determined systems, classified,
  with the spill-over margins of every design;
- :mod:`.locus` -- one group, frequency as a parameter: the curve
  g_k(alpha, lambda = w^2) = 0, its turning points and realizable bands;
- :mod:`.resonance` -- natural frequencies of a design counted exactly (which
  mode a resonance target assigns, how many lie in an avoidance band);
- :mod:`.poles` -- one group: the pole-zero map (natural frequencies and
  antiresonances against the parameter) and the parameter intervals that keep
  a band free of natural frequencies.
"""

from .cost import Cost
from .groups import Group, as_groups
from .response import DofMultiResponse, MultiResponse, multi_response
from .solve import Solution, SolveResult, solve
from .targets import ResonanceTarget, Target

__all__ = ["Cost", "Group", "as_groups", "MultiResponse", "DofMultiResponse", "multi_response", "Solution",
           "SolveResult", "solve", "Target", "ResonanceTarget"]

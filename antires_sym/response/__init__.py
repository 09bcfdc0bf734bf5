"""Responses that are rational functions of a design parameter (paper Eqs. 17, 40).

x_k(p) = g_k(p) / Delta(p), exact over QQ, p = alpha (Method 1) or beta
(Method 3).  Coefficients are ascending.  For each DOF the common factor of
g_k and Delta is cancelled exactly; every root of g_k is classified exactly:

``antiresonance``
    real, above the realizability bound (alpha > -1, beta > 0), Delta != 0;
``non-realizable``
    complex, or at or below the bound;
``cancelled``
    a root of Delta as well: the modified structure resonates there, and the
    root is never an antiresonance (the paper's criterion g_k = 0 alone would
    accept it).

Float evaluation (the convention every response of the package follows)
------------------------------------------------------------------------
``at_float(points, dofs=None)`` evaluates a response at many parameter
values at once in float64 (complex128 for complex points or coefficients)
and returns a NumPy array of shape ``(len(dofs), len(points))``: row i is
DOF ``dofs[i]`` (1-based; ``None``: every DOF in order), column j is
``points[j]``.  A one-DOF response (:class:`DofResponse`) returns shape
``(len(points),)``.  ``points`` is one-dimensional here (one parameter); a
response of several parameters takes ``points`` of shape
``(len(points), n_parameters)`` and keeps the same output shape.  Exact
responses are evaluated from the *cancelled* form n_k / d_k (g_k and Delta
with their common factor removed exactly), so a cancelled pole costs no
digits; a pole gives inf, and an identically zero DOF is 0 everywhere.  ``bound=True`` also returns an array of the same
shape with a rigorous-to-first-order bound on each value's relative error
(:meth:`DofResponse.at_float` says how it is derived); the values are within
1e-10 relative of the exact response wherever that bound is, i.e. away from
the poles and zeros of x_k.
"""

from .classify import CLASSES, ClassifiedRoot, RootTable
from .latex import _poly_latex as _poly_latex
from .numerators import FloatResponse, Numerators, alpha
from .points import _exact_near_poles as _exact_near_poles
from .points import as_points as as_points
from .points import ratio_rows
from .rational import ComplexRationalResponse, DofResponse, RationalResponse
from .rational import _dof_index as _dof_index
from .rational import horner as horner

# the names imported as themselves are outside __all__: the methods, display and zeros modules import them from here
__all__ = ["ClassifiedRoot", "RootTable", "DofResponse", "RationalResponse", "ComplexRationalResponse", "CLASSES",
           "ratio_rows", "Numerators", "FloatResponse", "alpha"]

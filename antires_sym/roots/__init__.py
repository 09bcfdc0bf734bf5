"""Roots of exact polynomials, certified, with exact decisions about them.

Every root is isolated by python-flint (Arb: ``fmpz_poly.complex_roots``), one
irreducible factor over QQ at a time, so multiple and clustered roots are
handled by the factorization and each root carries its multiplicity.  The
precision is raised until every enclosure has a relative radius below
10^-dps (:class:`PrecisionError` past a cap).  Rational roots (linear factors)
are exact.  A real root is real exactly (Arb returns real roots with an exact
zero imaginary part), and comparing a root with a rational bound is decided
exactly: every real root carries a rational isolating interval [lo, hi]
(its irreducible factor changes sign across it, checked exactly), and the
sign of (root - bound) follows from the sign of the factor at the rational
bound -- an irrational root is never equal to a rational.  Real roots are
sorted by the same exact comparisons (clustered roots of different factors
are separated by exact bisection), never by rounded midpoints.

The value reported for a root is a decimal of ``dps`` significant digits (an
mpmath number at that precision); ``radius`` bounds |value - root| rigorously.

Coefficients are ascending in this package.  :func:`mpmath_polyroots` is the
one place that adapts to mpmath's changing ``polyroots`` order (descending in
1.3, ``asc=`` in 1.4, ascending by default from 1.5).
"""

from .isolation import _MAX_BITS as _MAX_BITS
from .isolation import GUARD_DPS, MAX_DPS, compare, isolate, isolate_factors, isolation_estimate
from .isolation import MAX_CLUSTER_BITS as MAX_CLUSTER_BITS
from .isolation import _cluster_bits as _cluster_bits
from .isolation import _separated as _separated
from .refinement import near, nearest, offset, refine, rounded
from .root import Root, from_flint, mpmath_polyroots, poly_from_coeffs, to_flint
from .root import _fmpq_of_arb as _fmpq_of_arb
from .root import _fmt_rational as _fmt_rational

# the names imported as themselves are outside __all__: other modules of the package and the tests import them from here
__all__ = [
    "Root",
    "isolate",
    "isolate_factors",
    "poly_from_coeffs",
    "refine",
    "near",
    "nearest",
    "to_flint",
    "from_flint",
    "compare",
    "offset",
    "rounded",
    "MAX_DPS",
    "GUARD_DPS",
    "isolation_estimate",
    "mpmath_polyroots",
]

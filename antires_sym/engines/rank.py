"""Exact rank factorization D = C F of a modification's matrix (paper Eqs. 12-14, reduced to rank r).

D[m, m] (n x n, the impedance change per unit parameter on the n touched DOF)
has rank r < n in general: a beam's stiffness has two rigid-body modes, so
two elements give r = 4 of n = 8.  With F the r nonzero rows of rref(D) and C
its r pivot columns, D = C F exactly, and Method 1's n x n system
(I + alpha G) u = w becomes the r x r system (I + alpha F R[m, m] C) v = F w.
Every exact engine (dense, banded, multimodular) starts from this factorization,
so it lives below them and below Method 1 (:mod:`antires_sym.methods.modification`).
"""

__all__ = ["rank_factor"]

_RANK_FACTORS = {}
"""rref rows and pivots by the entries of D scaled to a leading 1 (a sweep or a search meets the same D,
or a multiple of it -- a mass change is -w^2 M_e -- at every point); cleared when it holds 256."""


def rank_factor(D):
    """Exact rank factorization D = C F: (F the nonzero rows of rref(D), pivots).

    C is ``D.extract(rows, pivots)``, D's pivot columns.  rref(c D) = rref(D)
    for c != 0, so the result is kept by the entries of D divided by its first
    nonzero one (a few microseconds for the small D of a modification, against
    a millisecond for the rref).  Callers must not modify the F returned (it is
    shared).

    Examples
    --------
    >>> from sympy import QQ
    >>> from sympy.polys.matrices import DomainMatrix
    >>> D = DomainMatrix([[QQ(2), QQ(-2)], [QQ(-2), QQ(2)]], (2, 2), QQ)   # a spring: rank 1
    >>> F, pivots = rank_factor(D)
    >>> F.to_Matrix(), pivots
    (Matrix([[1, -1]]), (0,))
    >>> D.extract([0, 1], list(pivots)) * F == D
    True
    """
    Df = D.to_field()
    rows = Df.to_list()
    lead = next((x for row in rows for x in row if x), None)
    key = (D.shape, str(Df.domain),
           None if lead is None else tuple(tuple(x / lead for x in row) for row in rows))
    hit = _RANK_FACTORS.get(key)
    if hit is None:
        R, pivots = Df.rref()
        r = len(pivots)
        hit = (R.extract(list(range(r)), list(range(D.shape[1]))), tuple(pivots))
        if len(_RANK_FACTORS) >= 256:
            _RANK_FACTORS.clear()
        _RANK_FACTORS[key] = hit
    return hit

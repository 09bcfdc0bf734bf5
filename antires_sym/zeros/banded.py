"""The banded route: one fraction-free elimination of the integer pencil over ZZ[lambda] inside its band.

A long model with a narrow band (after reverse Cuthill-McKee) is eliminated
once, [L Z(lambda) | column] over ZZ[lambda] (ZZ[s] damped), by
:func:`antires_sym.engines.banded.eliminate` with polynomial entries: det(L Z)
and y = adj(L Z) column, every DOF's numerator at once, in O(N b^2)
polynomial operations (b the half-bandwidth).
"""

import flint

from ..errors import PrecisionError, ResonanceError
from .pencil import _Scaled


def eliminate(pencil, column, progress=None):
    """y = adj(A) column for every DOF (and det A, kept on the pencil) by one elimination over ZZ[lambda]."""
    from ..engines import banded

    if column in pencil._solved:
        return pencil._solved[column]
    N, P = pencil.structure.N, flint.fmpz_poly
    order = pencil.order if pencil.order is not None else list(range(N))
    pos = {old: new for new, old in enumerate(order)}
    Kr, Mr = pencil.rows[0], pencil.rows[1]
    Cr = pencil.rows[2] if pencil.damped else None
    A = []
    for old in order:  # the rows are sparse: O(nnz)
        row = {}
        for j in sorted(set(Kr[old]) | set(Mr[old]) | (set(Cr[old]) if Cr is not None else set())):
            if pencil.damped:
                c = [Kr[old].get(j, 0), Cr[old].get(j, 0), Mr[old].get(j, 0)]
            else:
                c = [Kr[old].get(j, 0), -Mr[old].get(j, 0)]
            if any(c):
                row[pos[j]] = P(c)
        A.append(row)
    Bv = [[P([column[old]])] for old in order]
    try:
        Y, det = banded.eliminate(A, Bv, pencil.lower, P([1]), what="Z", progress=_Scaled(progress, 1 / 0.55))
    except ResonanceError:
        det, Y = P([]), None
    if pencil._Delta is None:
        pencil._Delta = flint.fmpq_poly(det)
    elif flint.fmpq_poly(det) != pencil._Delta:  # pragma: no cover - the row exchanges depend on A alone
        raise PrecisionError("two eliminations of one pencil disagree on its determinant")
    out = [flint.fmpq_poly(Y[pos[i]][0]) if Y is not None else flint.fmpq_poly([]) for i in range(N)]
    pencil._solved[column] = out
    return out

"""The dense route: determinants of the integer pencil at rank M + 1 points, and Newton interpolation.

The coefficient of t^j in det(A + t B) is a sum of products of j x j minors of
B with complementary minors of A: it vanishes for j > rank B.  So the degree
of Delta and of every N_k is at most rank M undamped (N + rank M damped, in s),
and their values at that many + 1 integer points determine them.  Each value
is an exact integer determinant (python-flint ``fmpz_mat.det``, multimodular,
in C); Newton's divided differences over QQ give the polynomial exactly.  The
numerator is the bordered determinant -det [[A(t), column], [e_k^T, 0]] =
e_k^T adj(A(t)) column (Cramer).  Any model, damped or not, of any rank M.
"""

import flint


def determinant(pencil, progress=None):
    """det A(lambda) of the integer pencil, by its values at ``pencil.points``."""
    values = []
    for i, t in enumerate(pencil.points):
        values.append(pencil.at(t).det())
        if progress is not None:
            progress.update((i + 1) / len(pencil.points))
    return _interpolate(pencil.points, values)


def numerator(pencil, column, k, progress=None):
    """e_k^T adj(A) column of the integer pencil A (column: N integers, k 0-based), by its values."""
    N = pencil.structure.N
    values = []
    for i, t in enumerate(pencil.points):  # -det [[A(t), column], [e_k^T, 0]] = e_k^T adj(A(t)) column
        A = pencil.at(t)
        B = flint.fmpz_mat(N + 1, N + 1)
        for r in range(N):
            for j in range(N):
                B[r, j] = A[r, j]
            B[r, N] = column[r]
        B[N, k] = 1
        values.append(-B.det())
        if progress is not None:
            progress.update((i + 1) / len(pencil.points))
    return _interpolate(pencil.points, values)


def _interpolate(xs, ys):
    """The polynomial of degree < len(xs) through (xs, ys), exactly (Newton, over QQ)."""
    c = [flint.fmpq(y) for y in ys]
    n = len(c)
    for j in range(1, n):
        for i in range(n - 1, j - 1, -1):
            c[i] = (c[i] - c[i - 1]) / (xs[i] - xs[i - j])
    p = flint.fmpq_poly([c[-1]])
    for i in range(n - 2, -1, -1):
        p = p * flint.fmpq_poly([-xs[i], 1]) + c[i]
    return p

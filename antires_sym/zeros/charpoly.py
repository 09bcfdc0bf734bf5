"""The characteristic-polynomial route: undamped, M invertible.

det(K - lambda M) = det(M) (-1)^N det(lambda I - M^-1 K): one characteristic
polynomial over QQ (python-flint, multimodular in C) instead of rank M + 1
determinants.  The numerator follows from the matrix determinant lemma,
det(A + c e_k^T) = det A + e_k^T adj(A) c: N_k is the difference of two such
determinants.
"""

import flint


def charpoly(pencil, column=None, k=None):
    """det(K + column e_k^T - lambda M) of the integer pencil (det(K - lambda M) without a column).

    M is invertible here, so det(A - lambda M) = det(M) (-1)^N charpoly(M^-1 A)(lambda), one
    characteristic polynomial over QQ (python-flint, multimodular in C) instead of rank M + 1
    determinants; M^-1 (K + column e_k^T) = M^-1 K + (M^-1 column) e_k^T is a rank-one change of
    M^-1 K, kept.  The matrix determinant lemma, det(A + c e_k^T) = det A + e_k^T adj(A) c, then
    gives the numerator as the difference of two such determinants.
    """
    N = pencil.structure.N
    if pencil._X is None:
        pencil._X = pencil.M.solve(pencil.K)
        pencil._scale = flint.fmpq(pencil.M.det() * (-1) ** N)
    X = pencil._X
    if column is not None:
        X = flint.fmpq_mat(X)
        c = pencil.M.solve(flint.fmpz_mat([[v] for v in column]))
        for i in range(N):
            X[i, k] += c[i, 0]
    return X.charpoly() * pencil._scale

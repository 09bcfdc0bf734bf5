"""The characteristic-polynomial route: undamped, M invertible.

With X = M^-1 K (``fmpz_mat.solve``, exact over QQ),

    Delta(lambda) = det(K - lambda M) = det(M) (-1)^N p(lambda),   p = det(lambda I - X),      (C1)

one characteristic polynomial over QQ (python-flint, multimodular in C) instead of
rank M + 1 determinants.  The numerators N_k = e_k^T adj(K - lambda M) f come one of
two ways, whichever costs less for the DOF asked (:func:`costs`):

- *the determinant lemma*, one DOF at a time: det(A + c e_k^T) = det A + e_k^T adj(A) c
  with A = lambda I - X, c = M^-1 f, so N_k = Delta - det(M) (-1)^N det(lambda I - X - c e_k^T),
  one more characteristic polynomial per DOF (:func:`charpoly`);
- *the adjugate's expansion*, every DOF at once: adj(K - lambda M) = adj(X - lambda I) adj(M) and
  adj(lambda I - X) = sum_j lambda^j B_j with B_{N-1} = a_N I, B_{j-1} = a_j I + X B_j
  (p = sum_j a_j lambda^j; Cayley-Hamilton gives the recurrence), so

      N(lambda) = det(M) (-1)^(N-1) sum_j lambda^j u_j,   u_{N-1} = a_N c,  u_{j-1} = a_j c + X u_j,   (C2)

  N - 1 products X u over QQ give the coefficient vectors u_j, whose k-th entries are the
  coefficients of N_k: every DOF's numerator for about the price of one characteristic polynomial
  (:func:`adjugate_column`).

Both give the same polynomials exactly (tests compare them with ==).
"""

import flint


def _prepare(pencil):
    """X = M^-1 K and the scale det(M) (-1)^N of (C1), once per pencil."""
    if pencil._X is None:
        N = pencil.structure.N
        pencil._X = pencil.M.solve(pencil.K)
        pencil._scale = flint.fmpq(pencil.M.det() * (-1) ** N)
    return pencil._X


def charpoly(pencil, column=None, k=None):
    """det(K + column e_k^T - lambda M) of the integer pencil (det(K - lambda M) without a column).

    M is invertible here, so det(A - lambda M) = det(M) (-1)^N charpoly(M^-1 A)(lambda), one
    characteristic polynomial over QQ (python-flint, multimodular in C) instead of rank M + 1
    determinants; M^-1 (K + column e_k^T) = M^-1 K + (M^-1 column) e_k^T is a rank-one change of
    M^-1 K, kept.  The matrix determinant lemma, det(A + c e_k^T) = det A + e_k^T adj(A) c, then
    gives the numerator as the difference of two such determinants.
    """
    X = _prepare(pencil)
    if column is not None:
        N = pencil.structure.N
        X = flint.fmpq_mat(X)
        c = pencil.M.solve(flint.fmpz_mat([[v] for v in column]))
        for i in range(N):
            X[i, k] += c[i, 0]
    return X.charpoly() * pencil._scale


def adjugate_column(pencil, column):
    """Every DOF's numerator e_k^T adj(A) column, k = 0 .. N - 1, by the expansion (C2) (A the integer pencil).

    Delta's characteristic polynomial is computed here when it is not known yet (and kept); the
    sign of the numerators is that of :meth:`~antires_sym.zeros.pencil._Pencil.delta`.
    """
    N = pencil.structure.N
    X = _prepare(pencil)
    if pencil._Delta is None:
        pencil._Delta = X.charpoly() * pencil._scale
    a = (pencil._Delta / pencil._scale).coeffs()  # p = det(lambda I - X), monic, ascending
    c = pencil.M.solve(flint.fmpz_mat([[v] for v in column]))
    u = c * a[N]
    rows = [None] * N
    rows[N - 1] = u
    for j in range(N - 1, 0, -1):
        u = X * u + c * a[j]
        rows[j - 1] = u
    scale = -pencil._scale  # det(M) (-1)^(N-1)
    return [flint.fmpq_poly([rows[j][k, 0] for j in range(N)]) * scale for k in range(N)]


def costs(N, H):
    """(seconds of one characteristic polynomial, seconds of the expansion (C2)) for size N, H digits.

    Fitted on cantilever beam chains, N = 20 .. 160, python-flint 0.9 (the reference machine of
    :mod:`antires_sym.work`, under load; ``benchmarks/bench_zeros.py`` prints both beside the measured
    times): 4.5e-11 N^3.7 H and 4e-9 N^2.7 H, within about 1.5x there (the helicopter's pencil takes
    about half of either).  Their ratio, 89 / N, decides the route: the expansion is worth its price
    for one DOF from N ~ 90, and for a few DOF of any model.
    """
    return 4.5e-11 * N**3.7 * H, 4e-9 * N**2.7 * H

"""The characteristic-polynomial route: undamped, M invertible.

With X = M^-1 K (``fmpz_mat.solve``, exact over QQ),

    Delta(lambda) = det(K - lambda M) = det(M) (-1)^N p(lambda),   p = det(lambda I - X),      (C1)

one characteristic polynomial instead of rank M + 1 determinants, computed modulo word-size
primes (:func:`pencil_det`: X mod p by an ``nmod_mat`` solve, its characteristic polynomial in C,
the residues combined by the Chinese remainder theorem up to Hadamard's bound on the coefficients of
det(K - lambda M)).  Over QQ, ``fmpq_mat.charpoly`` of X bounds the coefficients from X's entries,
whose common denominator det M makes that bound about N times too large (the helicopter with a beam:
four times the time).  The numerators N_k = e_k^T adj(K - lambda M) f come one of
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

import math

import flint

from ..errors import InputError

_PRIMES = []
"""The primes below 2^62 used by :func:`pencil_det`, largest first, found once (as many as were needed)."""


def _primes():
    """The primes below 2^62, largest first (each found once for the session, then reused)."""
    i = 0
    while True:
        if i == len(_PRIMES):
            p = _PRIMES[-1] - 2 if _PRIMES else (1 << 62) - 1
            while not flint.fmpz(p).is_prime():
                p -= 2
            _PRIMES.append(p)
        yield _PRIMES[i]
        i += 1


def _bound_bits(K, M):
    """Bits of B = prod_i (||K_i|| + ||M_i||) (rows, integers rounded up): every coefficient of
    det(K - lambda M) is at most B in absolute value.

    By multilinearity in the rows, the coefficient of lambda^j is a sum over the row sets S of size j
    of +- det(rows M_i, i in S, and K_i elsewhere), each at most prod ||row|| (Hadamard); the sum over
    every S of those products is B.
    """
    N = K.nrows()
    bits = 0.0
    for i in range(N):
        k = math.isqrt(sum(int(K[i, j]) ** 2 for j in range(N))) + 1
        m = math.isqrt(sum(int(M[i, j]) ** 2 for j in range(N))) + 1
        bits += math.log2(k + m)
    return math.ceil(bits) + 1


def pencil_det(K, M, primes=None):
    """det(K - lambda M) of integer matrices (``fmpz_mat``, M invertible) as an ``fmpq_poly``, exactly.

    Modulo each prime p not dividing det M: det(K - lambda M) = det(M) (-1)^N charpoly(M^-1 K) (C1),
    with M^-1 K an ``nmod_mat`` solve and its characteristic polynomial (python-flint, C); the residues
    are combined by the Chinese remainder theorem until the primes' product exceeds twice the bound of
    :func:`_bound_bits` on every coefficient (symmetric residues).  The result is the polynomial, not
    an approximation: no coefficient can differ below that bound.  ``primes``: an iterable of distinct
    primes to use instead of those below 2^62 (the tests use small ones, so that some divide det M).

    >>> K = flint.fmpz_mat([[1400, -400], [-400, 400]]); M = flint.fmpz_mat([[2, 0], [0, 1]])
    >>> pencil_det(K, M)
    2*x^2 + (-2200)*x + 400000
    """
    N = K.nrows()

    def residue(p):
        Mp = flint.nmod_mat(M, p)
        d = Mp.det()
        if d == 0:  # p divides det M: M is not invertible modulo p
            return None
        return Mp.solve(flint.nmod_mat(K, p)).charpoly() * (d if N % 2 == 0 else -d)

    return _by_primes(residue, _bound_bits(K, M) + 1, primes)


def _by_primes(residue, need, primes=None):
    """The polynomial whose residue modulo each prime p is ``residue(p)`` (an ``nmod_poly``, or None: skip p),
    by the Chinese remainder theorem once the primes' product has more than ``need`` bits (symmetric residues)."""
    residues, used, modulus = [], [], 1
    for p in (primes if primes is not None else _primes()):
        r = residue(p)
        if r is None:
            continue
        residues.append([int(c) for c in r.coeffs()])  # degree N exactly: the leading coefficient is det M mod p
        used.append(p)
        modulus *= p
        if modulus.bit_length() > need:
            break
    else:
        raise InputError("pencil_det: the primes given ran out before Hadamard's bound was reached")
    half = modulus >> 1
    return flint.fmpq_poly([c - modulus if c > half else c for c in _crt(residues, used, modulus)])


def _crt(residues, primes, modulus):
    """The integers 0 <= c_j < ``modulus`` = prod ``primes`` with c_j = residues[i][j] mod primes[i].

    c = sum_i r_i w_i mod ``modulus``, w_i = (modulus / p_i) ((modulus / p_i)^-1 mod p_i) (the Chinese
    remainder theorem), for every coefficient j at once: one ``fmpz_mat`` product in C (the residues,
    one row a coefficient, times the column of weights), where combining the primes one at a time in
    Python cost a quarter of :func:`pencil_det` (N = 50, 59 primes).

    >>> _crt([[2, 1], [3, 0]], [5, 7], 35)
    [17, 21]
    """
    weights = []
    for p in primes:
        q = modulus // p
        weights.append(q * pow(q % p, -1, p))
    n, k = len(residues[0]), len(primes)
    R = flint.fmpz_mat(n, k, [r[j] for j in range(n) for r in residues])
    c = R * flint.fmpz_mat(k, 1, weights)
    return [int(c[j, 0]) % modulus for j in range(n)]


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
    characteristic polynomial (:func:`pencil_det`, modulo word-size primes) instead of rank M + 1
    determinants, with A = K + column e_k^T for a numerator.  The matrix determinant lemma,
    det(A + c e_k^T) = det A + e_k^T adj(A) c, then gives the numerator as the difference of two
    such determinants.

    Modulo each prime, +-det M, M and X = M^-1 K are kept on the pencil (``pencil._modular``: two
    N x N word matrices a prime, about as much memory as the rational X of the expansion), so every
    bordered determinant of the pencil takes X + (M^-1 column) e_k^T, a solve for one column, instead
    of a solve for N: the helicopter's numerators (N = 44-50) in about 0.6 of the time.  The residues, hence
    the polynomials, are those of :func:`pencil_det` of K + column e_k^T and M (tests/test_zeros.py).
    """
    K, M, N = pencil.K, pencil.M, pencil.structure.N
    if column is not None:
        K = flint.fmpz_mat(K)
        for i, v in enumerate(column):
            K[i, k] += v
    kept = pencil._modular

    def residue(p):
        # +-det M and X = M^-1 K mod p are kept on the pencil for each prime: Delta's are reused by every
        # numerator, whose matrix M^-1 (K + column e_k^T) is X + (M^-1 column) e_k^T (a solve for one column
        # instead of N); the residues are those of pencil_det(K + column e_k^T, M), so the result is ==
        if p not in kept:
            Mp = flint.nmod_mat(M, p)
            d = Mp.det()  # 0: p divides det M (skipped)
            kept[p] = None if d == 0 else (d if N % 2 == 0 else -d, Mp, Mp.solve(flint.nmod_mat(pencil.K, p)))
        if kept[p] is None:
            return None
        sign_det, Mp, X = kept[p]
        if column is not None:
            v = Mp.solve(flint.nmod_mat(N, 1, list(column), p))
            X = X + v * flint.nmod_mat(1, N, [int(j == k) for j in range(N)], p)
        return X.charpoly() * sign_det

    return _by_primes(residue, _bound_bits(K, M) + 1)


def adjugate_column(pencil, column):
    """Every DOF's numerator e_k^T adj(A) column, k = 0 .. N - 1, by the expansion (C2) (A the integer pencil).

    Delta's characteristic polynomial is computed here when it is not known yet (and kept); the
    sign of the numerators is that of :meth:`~antires_sym.zeros.pencil._Pencil.delta`.
    """
    N = pencil.structure.N
    X = _prepare(pencil)
    if pencil._Delta is None:
        pencil._Delta = pencil_det(pencil.K, pencil.M)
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

    Fitted on cantilever beam chains, python-flint 0.9 (the reference machine of :mod:`antires_sym.work`,
    under load; ``benchmarks/bench_zeros.py`` prints both beside the measured times): one determinant
    by :func:`pencil_det` 8.9e-9 N^2.16 H (N = 40 .. 160; within 15 % there and on the helicopter), the
    expansion 4e-9 N^2.7 H (N = 20 .. 160, within about 1.5x; the helicopter's takes 0.6x).  Their
    ratio, 0.45 N^0.54 (3.4 for the helicopter, 5 at N = 80), is how many DOF one at a time the
    expansion is worth.  (Before :func:`pencil_det`, ``fmpq_mat.charpoly`` of M^-1 K took
    4.5e-11 N^3.7 H: the expansion was worth it for one DOF from N ~ 90.)
    """
    return 8.9e-9 * N**2.16 * H, 4e-9 * N**2.7 * H

"""Sturm-sequence counts: how many natural frequencies of a structure lie below a frequency, exactly.

For the undamped pencil K - lambda M (K, M symmetric, M >= 0, the stiffness of
the DOF without mass positive definite) the number of eigenvalues lambda_j < L
equals the number of negative eigenvalues of K - L M (Sylvester's law of
inertia; with massless DOF, Haynsworth's inertia additivity applied to the
static condensation).  Symmetric Gaussian elimination, A = P^T L D L^T P,
gives that inertia as the signs of the pivots d_k = det A_k / det A_(k-1):
this is the *Sturm sequence check* of structural dynamics (the signs of the
leading principal minors of K - L M form a Sturm sequence of the
characteristic polynomial Delta(lambda) = det(K - lambda M); Wittrick and
Williams 1971, Bathe *Finite Element Procedures* Sect. 11.4.3).  It counts
the roots of Delta(lambda) below L with multiplicity, without finding them.

Two arithmetics, both exact in their decisions:

- :func:`inertia` -- rational matrices, in exact rational arithmetic (``fmpq``);
  a zero pivot is met by symmetric pivoting, and a 2 x 2 block pivot
  [[0, b], [b, c]] (one positive and one negative eigenvalue) when every
  remaining diagonal entry is zero;
- :func:`inertia_arb` -- Arb ball matrices that contain the exact one (the
  parameters at an algebraic design, as certified balls): the elimination in
  ball arithmetic contains the exact pivots, so a pivot ball that excludes 0
  has its sign; a ball that does not (too little precision) gives ``None``,
  and the caller refines.  At a design that puts a natural frequency exactly
  at L (a resonance target: det(K - L M) = 0 proven exactly elsewhere) the
  caller passes ``nullity=1``: when every pivot but the last is decided, the
  last one is det A / det A_(N-1) = 0 exactly, and L is a simple eigenvalue.

Examples
--------
>>> import flint
>>> K = [[flint.fmpq(2), flint.fmpq(-1)], [flint.fmpq(-1), flint.fmpq(1)]]
>>> M = [[flint.fmpq(1), flint.fmpq(0)], [flint.fmpq(0), flint.fmpq(1)]]
>>> count_below(K, M, flint.fmpq(1, 2))        # eigenvalues (3 -+ sqrt 5) / 2 = 0.38, 2.62
1
>>> count_in(K, M, flint.fmpq(0), flint.fmpq(3)), count_in(K, M, flint.fmpq(1), flint.fmpq(2))
(2, 0)
"""

import flint

from .errors import InputError

__all__ = ["inertia", "inertia_arb", "count_below", "count_in", "shifted"]


def shifted(K, M, L):
    """K - L M as a list of rows (exact rationals, or arb when K, M are arb_mat)."""
    if isinstance(K, flint.arb_mat):
        return K - M * L
    return [[k - L * m for k, m in zip(rk, rm)] for rk, rm in zip(_rows(K), _rows(M))]


def _rows(A):
    if hasattr(A, "to_list"):
        A = A.to_list()
    return [[v if isinstance(v, flint.fmpq) else flint.fmpq(int(v.numerator), int(v.denominator))
             for v in row] for row in A]


def inertia(A):
    """(negative, zero, positive) eigenvalue counts of the symmetric rational matrix A, exactly.

    Parameters
    ----------
    A : list of rows of rationals (fmpq, QQ, int) or DomainMatrix

    Examples
    --------
    >>> import flint
    >>> inertia([[flint.fmpq(0), flint.fmpq(1)], [flint.fmpq(1), flint.fmpq(0)]])
    (1, 0, 1)
    >>> inertia([[1, 2], [2, 4]])
    (0, 1, 1)
    """
    A = [list(r) for r in _rows(A)]
    n = len(A)
    if any(len(r) != n for r in A):
        raise InputError(f"inertia: the matrix is not square ({n} rows)")
    idx = list(range(n))
    neg = zero = pos = 0
    while idx:
        k = next((i for i in idx if A[i][i] != 0), None)
        if k is not None:
            d = A[k][k]
            idx.remove(k)
            neg, pos = neg + (d < 0), pos + (d > 0)
            row = A[k]
            for i in idx:
                if row[i] != 0:
                    f = row[i] / d
                    Ai = A[i]
                    for j in idx:
                        if row[j] != 0:
                            Ai[j] -= f * row[j]
            continue
        pair = next(((i, j) for i in idx for j in idx if j > i and A[i][j] != 0), None)
        if pair is None:  # what remains is zero
            zero += len(idx)
            break
        i0, j0 = pair  # [[0, b], [b, 0]] after the step above: det = -b^2 < 0, one - and one +
        b = A[i0][j0]
        idx.remove(i0)
        idx.remove(j0)
        neg, pos = neg + 1, pos + 1
        # Schur complement of the block B = [[0, b], [b, 0]], B^-1 = [[0, 1/b], [1/b, 0]]
        ui, uj = A[i0], A[j0]
        for r in idx:
            for c in idx:
                A[r][c] -= (ui[r] * uj[c] + uj[r] * ui[c]) / b
    return neg, zero, pos


def inertia_arb(A, nullity=0):
    """(negative, zero, positive) of every symmetric matrix in the Arb ball matrix A, or None (undecided).

    Parameters
    ----------
    A : flint.arb_mat
    nullity : int
        0, or 1 when the exact matrix is known (proven elsewhere) to be
        singular: then the last pivot, if every other is decided, is zero.

    Returns
    -------
    tuple of int or None
        None when a pivot ball contains 0 (more precision is needed) other
        than the one ``nullity`` allows.

    Examples
    --------
    >>> import flint
    >>> inertia_arb(flint.arb_mat([[1, 2], [2, 1]]))
    (1, 0, 1)
    >>> inertia_arb(flint.arb_mat([[1, 2], [2, 4]])) is None, inertia_arb(flint.arb_mat([[1, 2], [2, 4]]), 1)
    (True, (0, 1, 1))
    """
    n = A.nrows()
    B = [[A[i, j] for j in range(n)] for i in range(n)]
    nz = [{j for j in range(n) if not B[i][j].is_zero()} for i in range(n)]  # the pattern, grown by fill-in
    idx = list(range(n))
    neg = pos = 0
    while idx:
        # natural order while its pivot's sign is decided (keeps a banded K - L M banded: little fill-in);
        # else the diagonal entry farthest from 0
        best = idx[0]
        d = B[best][best]
        if not (d > 0 or d < 0):
            best, size = None, None
            for i in idx:
                d = B[i][i]
                if d > 0 or d < 0:
                    lo = abs(d).lower()
                    if best is None or lo > size:
                        best, size = i, lo
            if best is None:
                if len(idx) == 1 and nullity == 1:
                    return neg, 1, pos
                return None
            d = B[best][best]
        idx.remove(best)
        if d > 0:
            pos += 1
        else:
            neg += 1
        row = B[best]
        alive = set(idx)
        cols = [j for j in nz[best] if j != best and j in alive]  # row[j] = 0 elsewhere: nothing to update
        for i in cols:
            f = row[i] / d
            Bi = B[i]
            for j in cols:
                Bi[j] = Bi[j] - f * row[j]
            nz[i].update(cols)
    return (neg, 0, pos) if nullity == 0 else None


def count_below(K, M, L):
    """The number of eigenvalues lambda < L of K - lambda M (rational K, M, L), exactly (with multiplicity).

    Examples
    --------
    >>> count_below([[4]], [[1]], 4), count_below([[4]], [[1]], 5)
    (0, 1)
    """
    return inertia(shifted(K, M, _q(L)))[0]


def count_in(K, M, lo, hi):
    """The number of eigenvalues of K - lambda M in the closed interval [lo, hi], exactly.

    Examples
    --------
    >>> count_in([[4]], [[1]], 4, 9), count_in([[4]], [[1]], 1, 3)
    (1, 0)
    """
    lo, hi = _q(lo), _q(hi)
    if hi < lo:
        raise InputError(f"the interval [{lo}, {hi}] is empty")
    n_hi, z_hi, _ = inertia(shifted(K, M, hi))
    return n_hi + z_hi - count_below(K, M, lo)


def _q(v):
    if isinstance(v, flint.fmpq):
        return v
    if isinstance(v, int):
        return flint.fmpq(v)
    return flint.fmpq(int(v.numerator), int(v.denominator))

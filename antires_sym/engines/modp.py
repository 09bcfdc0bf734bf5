"""Arithmetic modulo word-size primes for the multimodular engine: the primes, residues, products, inverses, CRT.

Every operation is exact: float64 lanes hold residues below 2^26 and products are reduced below 2^53
(:func:`_reduce`); the CRT (:func:`_crt`) rebuilds the integers from their images, a block of primes at a time.
"""

import flint

PRIME_BITS = 26
"""Primes below 2^26: a product of two residues is below 2^52, exact in float64."""


_PRIME_CACHE = []


def primes(count):
    """The ``count`` largest primes below 2^PRIME_BITS, descending (deterministic).

    Examples
    --------
    >>> primes(3)
    [67108859, 67108837, 67108819]
    """
    n = (1 << PRIME_BITS) - 1 if not _PRIME_CACHE else _PRIME_CACHE[-1] - 2
    while len(_PRIME_CACHE) < count:
        if n % 2 == 0:
            n -= 1
        if flint.fmpz(n).is_prime():
            _PRIME_CACHE.append(n)
        n -= 2
    return _PRIME_CACHE[:count]


def _residues(values, P):
    """values (Python ints) modulo each prime of P (float64 array): float64 (len(values), len(P))."""
    import numpy as np

    out = np.zeros((len(values), P.shape[0]))
    for i, v in enumerate(values):
        a = abs(v)
        if a < (1 << 52):
            r = np.fmod(float(a), P)
        else:  # 24-bit limbs, Horner modulo p (each step below 2^50)
            limbs = []
            while a:
                limbs.append(a & 0xFFFFFF)
                a >>= 24
            r = np.zeros(P.shape[0])
            for limb in reversed(limbs):
                r = np.fmod(r * 16777216.0 + limb, P)
        if v < 0:
            r = np.where(r == 0, 0.0, P - r)
        out[i] = r
    return out


# -- arithmetic modulo the lanes' primes (float64, exact below 2^53) ------------------------
#
# A residue is kept as its symmetric representative in [-p/2, p/2] (p < 2^26): a product of two is
# below 2^50 and a sum or difference of a few products below 2^53, so every operation is exact in
# float64, and one reduction x - rint(x / p) p (the quotient is off by at most one only when x / p is
# within 2^-26 of a half-integer, which leaves the result within p/2 + 1) brings it back.

_SUMMANDS = 7
"""Products of two symmetric residues summed before a reduction: |acc| <= p/2 + 1 plus 7 (p/2 + 1)^2 stays
below 2^53, exact in float64 (the back substitution of a band with lo + up > 7, e.g. the helicopter's
8 + 8, would otherwise sum up to 16 products, up to 2^54, and could be rounded)."""


def _reduce(x, p, ip):
    """x (exact integers, |x| < 2^53) reduced in place to its symmetric residue."""
    import numpy as np

    q = np.multiply(x, ip)
    np.rint(q, out=q)
    q *= p
    x -= q
    return x


def _mul(a, b, p, ip):
    return _reduce(a * b, p, ip)


def _pow(a, e, p, ip):
    """a^e mod p per lane (e: int64 array of exponents, one per lane)."""
    import numpy as np

    res = np.ones_like(a)
    base = a.copy()
    e = e.copy()
    while e.any():
        odd = (e & 1).astype(bool)
        if odd.any():
            res = np.where(odd, _mul(res, base, p, ip), res)
        base = _mul(base, base, p, ip)
        e >>= 1
    return res


def _inv(a, p, ip, pint):
    """a^-1 mod p (Fermat: a^(p - 2)); a must be nonzero mod p."""
    return _pow(a, pint - 2, p, ip)


def _canonical(x, pint):
    """Symmetric residues as int64 in [0, p)."""
    import numpy as np

    return np.mod(np.rint(x).astype(np.int64), pint)


# -- rationals and matrices modulo p -------------------------------------------------------

def _qq_mod(q, P):
    """A rational modulo each prime of P: (float64 (L,), bad (L,) where p divides its denominator)."""
    import numpy as np

    ip = 1.0 / P
    if int(q.denominator) == 1:                    # an integer: no inversion (26 squarings a lane)
        return _reduce(_residues([int(q.numerator)], P)[0], P, ip), np.zeros(P.shape[0], dtype=bool)
    num, den = _residues([int(q.numerator), int(q.denominator)], P)
    bad = den == 0
    inv = _inv(np.where(bad, 1.0, den), P, ip, P.astype(np.int64))
    return _mul(num, inv, P, ip), bad


def _matmul(A, B, p, ip):
    """(a x b x L) @ (b x c x L) modulo p per lane."""
    import numpy as np

    a, b, c = A.shape[0], A.shape[1], B.shape[1]
    out = np.zeros((a, c, A.shape[2]))
    for j in range(b):
        out += _mul(A[:, j][:, None], B[j][None], p, ip)
        _reduce(out, p, ip)
    return out


_CRT_BLOCK = 32
"""Primes combined at once by a matrix product before the product tree (see :func:`_crt`)."""


def _crt(residues, moduli):
    """Symmetric CRT of each column of ``residues`` (rows: one per modulus): list of fmpz.

    Blocks of :data:`_CRT_BLOCK` primes first, each by one ``fmpz_mat``
    product (in C): x = sum_i r_i (M_b / p_i) ((M_b / p_i)^-1 mod p_i) mod M_b;
    then a product tree over the blocks, pairs merged level by level,
    x = x1 + M1 ((x2 - x1) M1^-1 mod M2).  Measured at N = 1000 (all DOF, 5005
    values, 910 primes): 1.45 s against 4.2 s for the product tree from single
    primes (Python-level operations on every value at every level).
    """
    fz = flint.fmpz
    rows = residues.tolist()
    level = []
    for b in range(0, len(moduli), _CRT_BLOCK):
        ps = [int(q) for q in moduli[b:b + _CRT_BLOCK]]
        Mb = fz(1)
        for q in ps:
            Mb *= q
        W = flint.fmpz_mat([[(Mb // q) * pow(int((Mb // q) % q), -1, q)] for q in ps])
        X = flint.fmpz_mat([list(col) for col in zip(*rows[b:b + _CRT_BLOCK], strict=True)]) * W
        level.append((Mb, [X[v, 0] % Mb for v in range(X.nrows())]))
    while len(level) > 1:
        nxt = []
        for a in range(0, len(level) - 1, 2):
            (M1, x1), (M2, x2) = level[a], level[a + 1]
            inv = pow(M1 % M2, -1, M2)
            nxt.append((M1 * M2, [u + M1 * (((v - u) * inv) % M2) for u, v in zip(x1, x2, strict=True)]))
        if len(level) % 2:
            nxt.append(level[-1])
        level = nxt
    M, xs = level[0]
    half = M // 2
    return [x - M if x > half else x for x in xs]

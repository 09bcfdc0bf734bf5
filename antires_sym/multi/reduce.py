"""A solution class's coordinates in their canonical form c(theta), recovered by primes and proven exactly.

The back-substitution of :mod:`.elimination` gives a coordinate as a fraction
p_i = n(theta) / d(theta) over K = QQ[t]/(q): the linear gcd over K of two
polynomials is known only up to a factor in K (fraction-free Euclid), and that
factor can be enormous.  On the helicopter (two resonance targets, 50 and 100
rad/s, stiffness of 12, 19 and mass of 14, 17) q has coefficients of 1000-2600
bits but n and d of 1.5-4 million bits; evaluating n(theta) / d(theta) in ball
arithmetic then cancels about a million digits, so no enclosure of the
solution is found at any practical precision.

The element n / d of K has a canonical form c(theta), c of degree < deg q with
rational coefficients, c = n d^-1 mod q, of the size of the solution itself
(the rational univariate representation).  It is found here without the
exact inverse (whose coefficients are as large as d's, and slow to get):

1. for primes P (62 bits) with q, n, d reduced mod P, c_P = n_P d_P^-1 mod q_P
   (python-flint ``nmod_poly``; a prime that divides a denominator, or where
   d_P and q_P are not coprime, is skipped); the primes come in blocks that
   double, and n and d are first reduced modulo the product of a block (one
   large division per coefficient, not one per prime);
2. the images are combined by the Chinese remainder theorem; after each
   block, each coefficient is recovered by rational reconstruction (Wang's
   half-extended Euclid), sharing the denominator found so far;
3. a reconstruction is proven before it is returned: Q divides c d - n
   exactly, Q the integer form of q (pseudo-division over the integers, no
   fractions); a wrong one (the modulus still too small) is not returned,
   and more primes are taken.

On the helicopter case the canonical forms have 10-26 kbit coefficients
(against 1.5-4 Mbit for n, d) and evaluate at a few dozen digits.  When c is
not found below :data:`_MAX_MODULUS_BITS` (or below twice the bits of n / d:
it would be no smaller) the fraction is kept, and its evaluation says how
many digits it needs.  Everything is exact; the primes only find the
candidate.

Examples
--------
>>> import flint
>>> q = flint.fmpq_poly([-2, 0, 1])                       # K = QQ(sqrt 2)
>>> n, d = flint.fmpq_poly([3, 1]), flint.fmpq_poly([1, 1])  # (3 + sqrt 2) / (1 + sqrt 2) = 2 sqrt 2 - 1
>>> canonical(n, d, q)
2*x + (-1)
"""

import flint

from .. import work

__all__ = ["canonical", "reduced", "is_large"]

_PRIME_BITS = 62
_LARGE_BITS = 1 << 16
_LARGE_RATIO = 64
"""Coordinates whose coefficients exceed _LARGE_BITS bits and q's height _LARGE_RATIO times are put in
canonical form (the failing helicopter case: 1.5-4 Mbit against 1-2.6 kbit, a ratio of 1500; a fraction
only ten times q's height evaluates at a few thousand digits, as it is)."""
_MAX_MODULUS_BITS = 1 << 18
"""The primes' product is not grown beyond this many bits (256 kbit: canonical forms of up to ~60 kbit of
numerator and denominator; the helicopter's largest needs 105 kbit; the pure-Python rational reconstruction
grows quadratically beyond)."""


def _height(p):
    """Bits of the largest integer of p (numerators over the common denominator)."""
    return max(int(p.numer().height_bits()), int(p.denom()).bit_length())


def is_large(n, d, q):
    """Does the fraction n / d carry much larger coefficients than q (so that its canonical form is worth finding)?"""
    h = max(_height(n), _height(d))
    return h > _LARGE_BITS and h > _LARGE_RATIO * _height(q)


def _ratrec(a, m, bound):
    """r / s = a mod m with |r|, 0 < s <= bound (Wang), or None."""
    r0, r1, s0, s1 = m, a % m, 0, 1
    while r1 > bound:
        k = r0 // r1
        r0, r1 = r1, r0 - k * r1
        s0, s1 = s1, s0 - k * s1
    if s1 == 0 or abs(s1) > bound:
        return None
    if s1 < 0:
        r1, s1 = -r1, -s1
    return r1, s1


def _reconstruct(C, m):
    """The rational coefficients of the residues C mod m (one shared denominator grown as found), or None."""
    bound = int(flint.fmpz(m // 2).isqrt())
    den, out = 1, []
    for a in C:
        v = (a * den) % m
        if v > m // 2:
            v -= m
        if abs(v) <= bound // den:  # already a numerator over the denominator found
            out.append(flint.fmpq(v, den))
            continue
        rs = _ratrec(a, m, bound)
        if rs is None:
            return None
        r, s = rs
        out.append(flint.fmpq(r, s))
        den = den * s // _gcd(den, s)
        if den > bound:
            return None
    return out


def _gcd(a, b):
    return int(flint.fmpz(a).gcd(flint.fmpz(b)))


def _divides(Q, X):
    """Q | X in QQ[t] for integer polynomials (fmpz_poly): pseudo-division by Q, exactly over the integers."""
    if X.is_zero():
        return True
    k = X.degree() - Q.degree() + 1
    if k <= 0:
        return False
    _, R = divmod(X * Q.leading_coefficient() ** k, Q)
    return R.is_zero()


def canonical(n, d, q):
    """c of degree < deg q with c = n / d in QQ[t]/(q), exactly (q irreducible, d != 0 mod q).

    Parameters
    ----------
    n, d, q : flint.fmpq_poly

    Returns
    -------
    flint.fmpq_poly or None
        None when c is not found with a modulus of twice the bits of n / d (it is then no smaller) or of
        :data:`_MAX_MODULUS_BITS`.
    """
    N = q.degree()
    if N == 1:  # K = QQ: the value itself
        th = -q[0] / q[1]
        return flint.fmpq_poly([n(th) / d(th)])
    Q = q.numer()
    dn, dd = n.denom(), d.denom()
    nz, dz = n.numer(), d.numer()  # n / d = (nz dd) / (dz dn)
    bad = int(Q.leading_coefficient()) * int(dn) * int(dd)
    big = [Q.coeffs(), dz.coeffs(), nz.coeffs()]
    limit = min(_MAX_MODULUS_BITS, 2 * max(_height(n), _height(d)) + 2 * _height(q) + 256)
    primes = _primes()
    C, m, block = None, 1, 16
    while True:
        ps = []
        while len(ps) < block:
            P = next(primes)
            if bad % P:
                ps.append(P)
        Mb = flint.fmpz(1)
        for P in ps:
            Mb *= P
        small = [[c % Mb for c in cs] for cs in big]  # one big division per coefficient for the whole block
        for P in ps:
            qp, dp, np_ = (flint.nmod_poly(cs, P) for cs in small)
            g, s, _ = (dp * int(dn)).xgcd(qp)
            if g.degree() != 0:
                continue  # d and q not coprime mod P (one of finitely many bad primes)
            cp = (np_ * int(dd) * s * pow(int(g[0]), -1, P)) % qp
            image = [int(cp[i]) for i in range(N)]
            if C is None:
                C, m = image, P
            else:  # CRT: x = C mod m, x = image mod P
                inv = pow(m % P, -1, P)
                C = [c + m * (((v - c) * inv) % P) for c, v in zip(C, image)]
                m *= P
        work.tick()
        block *= 2
        cand = _reconstruct(C, m) if C is not None else None
        if cand is not None:
            c = flint.fmpq_poly(cand)
            den = int(c.denom())
            X = (c * den).numer() * dz * dn - nz * dd * den  # (c d - n) dn dd den, integer
            if _divides(Q, flint.fmpz_poly(X)):
                return c
        if m.bit_length() > limit:
            return None  # c is not smaller than n / d (or beyond the cap): keep the fraction


def _primes():
    """The primes below 2^62, descending."""
    x = (1 << _PRIME_BITS) - 1
    while True:
        if flint.fmpz(x).is_prime():
            yield x
        x -= 2


def reduced(cls):
    """The class with every large fractional coordinate n / d replaced by its canonical form c / 1."""
    from .elimination import SolutionClass

    one = flint.fmpq_poly([1])
    coords, changed = [], False
    for n, d in cls.coords:
        c = canonical(n, d, cls.q) if is_large(n, d, cls.q) else None
        coords.append((n, d) if c is None else (c, one))
        changed = changed or c is not None
    return SolutionClass(cls.q, tuple(coords), cls.verified) if changed else cls

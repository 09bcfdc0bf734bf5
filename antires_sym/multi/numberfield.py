"""Polynomials in one variable over a number field K = QQ[t]/(q), q irreducible: exact gcds.

The back-substitution of :mod:`.elimination` asks, at a root theta of an
irreducible factor q of an eliminant, for the common roots of polynomials in
the next variable whose coefficients are polynomials in theta: their gcd over
K = QQ(theta) = QQ[t]/(q).  An element of K is a python-flint ``fmpq_poly``
(reduced mod q, or not: a polynomial in t stands for its residue); a
polynomial over K is a list of them, ascending.

:func:`gcd_modular` is the gcd the elimination uses: Euclid's algorithm
modulo primes p in F_p[t]/(q mod p)[y] (python-flint ``nmod_poly``), the
images combined by the Chinese remainder theorem and rational
reconstruction, and the result proven by an exact division over K
(Langemyr and McCallum; Encarnacion).  Exact arithmetic over K with the
helicopter's fields (degree 6 to 46, coefficients of q of 400 to 3,200 bits)
grows the coefficients: the fraction-free Euclid :func:`gcd` (pseudo-
remainders made primitive; an inverse in K has tens of thousands of digits)
took 3.5 s for one gcd at degree 6 where the modular gcd takes 0.04 s, and
did not finish at degree 46 (4 s modular).  :func:`gcd` is kept as an
independent route for the tests.  A root of a linear gcd g_0 + g_1 y is
kept as the fraction y = -g_0 / g_1; values of polynomials at fractions are
homogenized (multiplied by the denominators' powers), which decides
vanishing exactly.  Everything is exact.

Examples
--------
>>> import flint
>>> q = flint.fmpq_poly([-2, 0, 1])                      # K = QQ(sqrt 2)
>>> t = flint.fmpq_poly([0, 1])
>>> one = flint.fmpq_poly([1])
>>> A = [-2 * one, 0 * one, one]                         # y^2 - 2
>>> B = [-t, one]                                        # y - sqrt 2
>>> G = gcd(A, B, q)                                     # y - sqrt 2, up to a factor in K
>>> len(G) - 1, (G[0] + t * G[1]) % q == 0
(1, True)
>>> len(gcd(A, [t, one, one], q)) - 1                     # y^2 + y + sqrt 2 has no root +-sqrt 2
0
"""

import flint

from .. import work
from ..errors import PrecisionError

__all__ = ["trim", "gcd", "gcd_modular", "divides", "linear_value", "is_zero", "substitute", "rows_in_z",
           "substitute_images", "from_mpoly", "homogenized", "vanishes_at", "degree"]


_ONE = flint.fmpq_poly([1])


def trim(P, q):
    """P with every coefficient reduced mod q and the zero leading ones dropped."""
    P = [c % q for c in P]
    while P and P[-1].is_zero():
        P.pop()
    return P


def degree(P):
    """Degree of a trimmed polynomial over K (-1 for zero)."""
    return len(P) - 1


def _primitive(P):
    """P divided by the rational content of all its coefficients (same gcd over K)."""
    den = flint.fmpz(1)
    for c in P:
        den = den * c.denom() // den.gcd(c.denom())
    ints = [(c * den).numer() for c in P]
    g = flint.fmpz(0)
    for c in ints:
        for v in c.coeffs():
            g = g.gcd(v)
            if g == 1:
                break
    if g == 0:
        return P
    return [flint.fmpq_poly(c) / g for c in ints]


def _prem(A, B, q):
    """Pseudo-remainder lc(B)^k A mod B over K, trimmed."""
    A = list(A)
    nb, lb = len(B) - 1, B[-1]
    while A and len(A) - 1 >= nb:
        la, shift = A[-1], len(A) - 1 - nb
        A = [(c * lb) % q for c in A]
        for i in range(nb + 1):
            A[shift + i] = (A[shift + i] - la * B[i]) % q
        A.pop()
        while A and A[-1].is_zero():
            A.pop()
    return A


def gcd(A, B, q):
    """gcd over K = QQ[t]/(q) of two polynomials over K, up to a nonzero factor in K ([] if both are 0)."""
    A, B = trim(A, q), trim(B, q)
    if len(A) < len(B):
        A, B = B, A
    if not B:
        return _primitive(A) if A else []
    A, B = _primitive(A), _primitive(B)
    while B:
        work.tick()
        R = _prem(A, B, q)
        A, B = B, (_primitive(R) if R else [])
    return A


def from_mpoly(f, t_index, y_index, q=None):
    """The fmpq_mpoly f (only variables t and y present) as a polynomial in y over K = QQ[t]/(q).

    With ``q`` None the coefficients are the polynomials in t as they are (not
    reduced; what :func:`gcd_modular` takes), trailing zero ones dropped.
    """
    coeffs = {}
    for e, c in zip(f.monoms(), f.coeffs()):
        if any(v for i, v in enumerate(e) if i not in (t_index, y_index)):
            raise ValueError("from_mpoly: f has other variables than t and y")
        coeffs.setdefault(e[y_index], {})[e[t_index]] = c
    if not coeffs:
        return []
    out = []
    for j in range(max(coeffs) + 1):
        terms = coeffs.get(j, {})
        if not terms:
            out.append(flint.fmpq_poly([]))
            continue
        d = max(terms)
        c = flint.fmpq_poly([terms.get(i, 0) for i in range(d + 1)])
        out.append(c % q if q is not None else c)
    if q is None:
        while out and out[-1].is_zero():
            out.pop()
        return out
    return trim(out, q)


def rows_in_z(f, t_index, y_index, z_index):
    """f (t, y, z only) as a list over the powers of z of lists over y (deg_y f + 1 of them) of fmpq_poly in t."""
    by_z = {}
    Dy = f.degrees()[y_index]
    for e, c in zip(f.monoms(), f.coeffs()):
        if any(v for i, v in enumerate(e) if i not in (t_index, y_index, z_index)):
            raise ValueError("rows_in_z: f has other variables than t, y and z")
        by_z.setdefault(e[z_index], {}).setdefault(e[y_index], {})[e[t_index]] = c
    out = []
    for k in range(max(by_z) + 1 if by_z else 0):
        rows = by_z.get(k, {})
        out.append([flint.fmpq_poly([rows[j].get(i, 0) for i in range(max(rows[j]) + 1)]) if j in rows
                    else flint.fmpq_poly([]) for j in range(Dy + 1)])
    return out


def substitute_images(rows, G):
    """The images in K_p of :func:`substitute` (up to a unit), from ``rows`` (:func:`rows_in_z`): for gcd_modular."""
    def images(F):
        y = (-F.element(G[0]) * F.inverse(F.element(G[1]))) % F.q
        out = []
        for R in rows:
            P = []
            for row in R:
                acc = F.element(row[-1])
                for c in reversed(row[:-1]):
                    acc = (acc * y + F.element(c)) % F.q
                P.append(acc)
            out.append(P)
        return out
    return images


def substitute(f, t_index, y_index, z_index, G):
    """f(t, Y, z) d^deg_y f as a polynomial in z over QQ[t] (not reduced), Y = n / d the root of G.

    (n, d as in :func:`linear_value`.)

    f is an fmpq_mpoly in t, y and z only; G = g_0 + g_1 y over K
    (:func:`gcd_modular`).  Zero in K exactly where f(theta, Y(theta), z) is.
    """
    out = [linear_value(P, G) for P in rows_in_z(f, t_index, y_index, z_index)]
    while out and out[-1].is_zero():
        out.pop()
    return out


def vanishes_at(f, values, q):
    """f = 0 at the fractions ``values`` = [(n_i, d_i)] of K, decided exactly.

    :func:`homogenized`, computed in Z[t] without reducing mod q on the way (a
    q of large coefficients makes each reduction costly) by a homogeneous
    Horner scheme nested over the variables (the last one outermost), and
    tested once by an exact division (:func:`is_zero`).
    """
    degs = [int(d) for d in f.degrees()]
    ints = [(n.numer() * d.denom(), d.numer() * n.denom()) for n, d in values]  # n_i/d_i = N_i/D_i in Z[t]
    L = flint.fmpz(1)
    for c in f.coeffs():
        L = L * c.q // L.gcd(c.q)
    terms = {tuple(int(v) for v in e): flint.fmpz_poly([c.p * (L // c.q)]) for e, c in zip(f.monoms(), f.coeffs())}

    def value(terms, k):
        # sum over the monomials of c * prod_{i < k} N_i^e_i D_i^(deg_i - e_i), Horner in variable k - 1
        if k == 0:
            return terms.get((), flint.fmpz_poly([]))
        groups = {}
        for e, c in terms.items():
            groups.setdefault(e[k - 1], {})[e[:k - 1]] = c
        N, D = ints[k - 1]
        acc, power = None, flint.fmpz_poly([1])
        for j in range(degs[k - 1], -1, -1):
            v = value(groups[j], k - 1) if j in groups else None
            if acc is None:
                acc = v if v is not None else flint.fmpz_poly([])
                continue
            power = power * D
            acc = acc * N + (v * power if v is not None else 0)
        return acc

    return is_zero(value(terms, len(degs)), q)


def homogenized(f, values, q):
    """f at the fractions ``values`` = [(n_i, d_i)] of K, times prod_i d_i^deg_i(f): zero iff f vanishes there.

    The d_i are nonzero in K; the powers are reduced mod q on the way.
    """
    degs = f.degrees()
    cache = {}

    def pw(i, which, e):
        key = (i, which, e)
        if key not in cache:
            base = values[i][which]
            cache[key] = flint.fmpq_poly([1]) if e == 0 else (pw(i, which, e - 1) * base) % q
        return cache[key]

    total = flint.fmpq_poly([])
    for e, c in zip(f.monoms(), f.coeffs()):
        term = flint.fmpq_poly([c])
        for i, ei in enumerate(e):
            if degs[i]:
                term = (term * pw(i, 0, ei) * pw(i, 1, degs[i] - ei)) % q
        total += term
    return total % q


# -- the modular gcd over K (Langemyr-McCallum; Encarnacion) -------------------------------

_PRIME_TOP = (1 << 62) - 1
_primes = []


def _prime(i):
    """The i-th prime below 2^62, descending (generated on demand, kept)."""
    n = _PRIME_TOP if not _primes else _primes[-1] - 2
    while len(_primes) <= i:
        if flint.fmpz(n).is_prime():
            _primes.append(n)
        n -= 2
    return _primes[i]


class _BadPrimeError(Exception):
    """The prime divides a denominator or a leading coefficient, q mod p is not squarefree, or a zero divisor
    of F_p[t]/(q) turned up: the prime is dropped (internal)."""


class _Field:
    """K_p = F_p[t]/(q mod p) for one prime p; q mod p squarefree (a product of fields)."""

    def __init__(self, q, p):
        Q = q.numer()  # q times the lcm of its denominators, in Z[t]; same roots
        if Q.leading_coefficient() % p == 0:
            raise _BadPrimeError
        self.p = p
        self.q = flint.nmod_poly(Q, p)
        if self.q.gcd(self.q.derivative()).degree() != 0:
            raise _BadPrimeError
        self.one = flint.nmod_poly([1], p)

    def element(self, c):
        """The image of c (fmpq_poly) in K_p."""
        d = c.denom() % self.p
        if d == 0:
            raise _BadPrimeError
        return (flint.nmod_poly(c.numer(), self.p) * pow(int(d), -1, self.p)) % self.q

    def inverse(self, a):
        """a^-1 in K_p; a zero divisor (not a unit in every factor field) drops the prime."""
        g, s, _ = a.xgcd(self.q)
        if g.degree() != 0:
            raise _BadPrimeError
        return s * pow(int(g.coeffs()[0]), -1, self.p) % self.q

    def monic(self, P):
        inv = self.inverse(P[-1])
        return [(c * inv) % self.q for c in P[:-1]] + [self.one]

    def rem(self, A, B):
        """A mod B for B monic over K_p, trimmed."""
        A = list(A)
        nb = len(B) - 1
        while len(A) - 1 >= nb:
            la, shift = A[-1], len(A) - 1 - nb
            if not la.is_zero():
                for i in range(nb):
                    A[shift + i] = (A[shift + i] - la * B[i]) % self.q
            A.pop()
        while A and A[-1].is_zero():
            A.pop()
        return A

    def gcd(self, polys):
        """Monic gcd in K_p[y] of nonzero polynomials whose leading coefficients are units (Euclid)."""
        G = None
        for P in polys:
            P = self.monic(P)
            if G is None:
                G = P
                continue
            A, B = (G, P) if len(G) >= len(P) else (P, G)
            while len(B) > 1:
                R = self.rem(A, B)
                if not R:
                    break
                A, B = B, self.monic(R)
            else:
                B = [self.one]
            G = B
            if len(G) == 1:
                break
        return G


def _rational(a, m, bound):
    """n/d = a mod m with |n| <= bound, 0 < d <= bound (Wang's reconstruction), or None."""
    a %= m
    r0, r1, s0, s1 = m, a, 0, 1
    while r1 > bound:
        qt = r0 // r1
        r0, r1, s0, s1 = r1, r0 - qt * r1, s1, s0 - qt * s1
    if s1 == 0 or abs(s1) > bound:
        return None
    n, d = (r1, s1) if s1 > 0 else (-r1, -s1)
    if flint.fmpz(n).gcd(d) != 1:
        return None
    return flint.fmpq(n, d)


def _reconstruct(X, M, shape):
    """The list of fmpq coefficients congruent to the residues X mod M, or None (not enough primes yet).

    A common denominator is carried: most coefficients of a number-field gcd share
    one, so after the first reconstruction the others are mostly small residues.
    """
    bound = flint.fmpz(M // 2).isqrt()
    out, den = [], flint.fmpz(1)
    for x in X:
        y = (x * den) % M
        if y > M // 2:
            y -= M
        if abs(y) <= bound:
            out.append(flint.fmpq(y, 1) / den)
            continue
        r = _rational(int(x * den % M), M, int(bound) // int(den) if den > 1 else int(bound))
        if r is None:
            return None
        out.append(r / den)
        den = den * r.denom()
    n, d = shape
    return [flint.fmpq_poly(out[i * n:(i + 1) * n]) for i in range(d)]


def divides(G, P, q):
    """True when G (leading coefficient a unit of K) divides P over K = QQ[t]/(q), exactly.

    The pseudo-remainder lc(G)^k P mod G is zero, decided over QQ.
    """
    G = trim(G, q)
    if len(G) == 2:
        return not P or is_zero(linear_value(P, G), q)
    P = trim(P, q)
    if not P:
        return True
    return not _prem(P, G, q)


def linear_value(P, G):
    """P(y) d^deg P at the root y = n / d of G = g_0 + g_1 y, over QQ[t], not reduced mod q.

    n / d = -g_0 / g_1 with n, d in Z[t] (the numerators, cross-multiplied by
    the denominators); P is a list of fmpq_poly (len(P) - 1 the degree used).
    A homogeneous Horner scheme in Z[t]: no reduction modulo q on the way
    (reducing by a q with large coefficients at each step costs far more than
    one exact division at the end, :func:`is_zero`).
    """
    if not P:
        return flint.fmpq_poly([])
    n0, e0 = -G[0].numer(), G[0].denom()
    n1, e1 = G[1].numer(), G[1].denom()
    num, den = n0 * e1, n1 * e0  # the root is num / den
    L = flint.fmpz(1)
    for c in P:
        L = L * c.denom() // L.gcd(c.denom())
    C = [(c * L).numer() for c in P]
    acc, power = C[-1], flint.fmpz_poly([1])
    for c in reversed(C[:-1]):
        power = power * den
        acc = acc * num + c * power
    return flint.fmpq_poly(acc) / L


def is_zero(E, q):
    """E (fmpz_poly or fmpq_poly, any degree) is 0 in K = QQ[t]/(q): the primitive q.numer() divides it in Z[t]."""
    if isinstance(E, flint.fmpq_poly):
        E = E.numer()
    return E.is_zero() or divmod(E, q.numer())[1].is_zero()


def gcd_modular(polys, q, *, images=None, max_primes=100000):
    """The gcd over K = QQ[t]/(q) of polynomials over K, by primes, with leading coefficient q'(theta); proven.

    Parameters
    ----------
    polys : sequence of lists of fmpq_poly
        Polynomials in y over K, ascending; the coefficients are polynomials in
        t of any degree (reduced mod q inside, modulo each prime).
    q : fmpq_poly
        Irreducible over QQ.
    images : callable, optional
        F -> the images of ``polys`` in K_p (``F.p``, ``F.element``, ``F.inverse``,
        each image a list of ``nmod_poly`` mod ``F.q``, up to a unit factor per
        polynomial): cheaper than reducing large ``polys`` at every prime
        (:func:`substitute_images`).  ``polys`` are still what is proven.

    Returns
    -------
    list of fmpq_poly
        H = h_0 + .. + h_{d-1} y^{d-1} + q'(t) y^d, the h_i reduced mod q
        (q' times the monic gcd); [1] when the gcd is 1, [] when every
        polynomial is 0.  The factor q' (a unit of K: q is squarefree) is
        Rouillier's and Dahan-Schost's: q' g_i has coefficients of about the
        size of q's, while the monic g_i are deg q times larger (measured on
        the helicopter's degree-46 field: 83,000 bits monic).

    Notes
    -----
    Modulo a prime p that divides no denominator nor lc(q), with q mod p
    squarefree, K_p = F_p[t]/(q) is a product of finite fields; the leading
    coefficients must be units there (a nonzero element of K is a unit
    modulo all but finitely many p), and Euclid's algorithm in K_p[y], made
    monic at each step, either meets a zero divisor (the prime is dropped) or
    gives the monic gcd G_p, of one degree d_p in every factor field.  The
    images of the gcd G_K over K divide G_p: Z_(p)[theta] is integrally
    closed (the discriminant of q is a unit at p), so the monic divisor
    G_K of a polynomial whose leading coefficient is a unit at p has
    p-integral coefficients; hence deg G_K <= d_p.  The G_p of least degree
    are combined (times q') by the Chinese remainder theorem and rational
    reconstruction (Wang) gives a candidate G; one more prime must agree,
    then G is checked to divide every polynomial exactly over K.  Then G divides G_K and
    deg G = d_p >= deg G_K: G = G_K.  No randomness decides the result
    (Langemyr and McCallum 1989; Encarnacion 1995).  A gcd of degree 0 needs
    one prime.

    Examples
    --------
    >>> q = flint.fmpq_poly([-2, 0, 1])                  # K = QQ(sqrt 2)
    >>> t, one = flint.fmpq_poly([0, 1]), flint.fmpq_poly([1])
    >>> A = [-2 * one, 0 * one, one]                     # y^2 - 2
    >>> B = [-3 * t, 3 * one]                            # 3 y - 3 sqrt 2
    >>> gcd_modular([A, B], q) == [-4 * one, 2 * t]      # q' (y - sqrt 2) = 2 sqrt 2 y - 4
    True
    >>> gcd_modular([A, [t, one, one]], q) == [one]      # y^2 + y + sqrt 2 shares no root
    True
    """
    P, keep = [], []
    for i, A in enumerate(polys):
        A = list(A)
        while A and is_zero(A[-1], q):
            A.pop()
        if A:
            P.append(A)
            keep.append(i)
    if not P:
        return []
    n = q.degree()
    dq = q.derivative()
    d_best, X, M, cand, used = None, None, None, None, 0
    attempt = 1
    for i in range(max_primes):
        work.tick()
        try:
            F = _Field(q, _prime(i))
            if images is None:
                Ps = [[F.element(c) for c in A] for A in P]
            else:  # the coefficients above the exact degree are 0 in K, so in K_p too
                im = images(F)
                Ps = [im[i][:len(A)] for i, A in zip(keep, P)]
            G = F.gcd(Ps)
        except _BadPrimeError:
            continue
        d = len(G) - 1
        if d == 0:
            return [flint.fmpq_poly([1])]
        try:
            s = F.element(dq)
        except _BadPrimeError:
            continue
        G = [(g * s) % F.q for g in G[:-1]]
        if d_best is not None and d > d_best:
            continue  # an unlucky prime (its images share more)
        if d_best is None or d < d_best:
            d_best, X, M, cand, used, attempt = d, None, None, None, 0, 1
        if cand is not None:
            try:
                agrees = [F.element(c) for c in cand[:-1]] == G
            except _BadPrimeError:
                agrees = False
            if agrees and all(divides(cand, A, q) for A in P):
                return cand
            cand = None
        r = flint.fmpz_poly([int(c) for g in G for c in _padded(g, n)])
        if X is None:
            X, M = r, flint.fmpz(F.p)
        else:
            diff = (flint.nmod_poly(r, F.p) - flint.nmod_poly(X, F.p)) * pow(int(M % F.p), -1, F.p)
            X = X + flint.fmpz_poly([int(c) for c in diff.coeffs()]) * M
            M = M * F.p
        used += 1
        if used >= attempt:
            attempt = max(attempt + 1, int(attempt * 1.5))
            cand = _reconstruct(_padded(X, n * d), M, (n, d))
            if cand is not None:
                cand = [c % q for c in cand] + [dq % q]
    raise PrecisionError(f"the modular gcd over QQ[t]/(q), deg q = {n}, did not settle in {max_primes} primes")


def _padded(a, n):
    """The n coefficients of a (nmod_poly or fmpz_poly of degree < n), zeros appended."""
    c = [int(v) for v in a.coeffs()]
    return c + [0] * (n - len(c))

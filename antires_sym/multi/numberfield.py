"""Polynomials in one variable over a number field K = QQ[t]/(q), q irreducible: exact gcds.

The back-substitution of :mod:`.elimination` asks, at a root theta of an
irreducible factor q of an eliminant, for the common roots of polynomials in
the next variable whose coefficients are polynomials in theta: their gcd over
K = QQ(theta) = QQ[t]/(q).  An element of K is a python-flint ``fmpq_poly`` of
degree < deg q (reduced mod q); a polynomial over K is a list of them,
ascending.  K is a field (q irreducible), so Euclid's algorithm applies.  It
runs fraction-free -- pseudo-remainders lc(B)^k A mod B, each made primitive
by its rational content -- because an inverse in K of an element with the
helicopter's coefficients has tens of thousands of digits (measured: 37 s for
one inverse against 0.8 s for a whole fraction-free gcd).  So the gcd is known
up to a factor in K, and a root of a linear gcd g_0 + g_1 y is kept as the
fraction y = -g_0 / g_1; values of polynomials at fractions are homogenized
(multiplied by the denominators' powers), which decides vanishing exactly.
Everything is exact.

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

__all__ = ["trim", "gcd", "from_mpoly", "homogenized", "degree"]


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


def from_mpoly(f, t_index, y_index, q):
    """The fmpq_mpoly f (only variables t and y present) as a polynomial in y over K = QQ[t]/(q)."""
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
        out.append(flint.fmpq_poly([terms.get(i, 0) for i in range(d + 1)]) % q)
    return trim(out, q)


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

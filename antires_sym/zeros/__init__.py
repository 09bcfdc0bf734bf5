"""Frequency as the unknown: the exact zeros and poles of a response x_k(w).

For a structure (M, K, C, f) under the load f e^{iwt} the steady response is
x(w) = Z(w)^-1 f with Z = K - w^2 M + i w C (paper Eqs. 2-4).  Undamped, with
lambda = w^2, Cramer's rule gives every coordinate as one ratio of exact
polynomials over QQ,

    x_k(lambda) = N_k(lambda) / Delta(lambda),      Delta = det(K - lambda M),
    N_k(lambda) = -det [[K - lambda M, f], [e_k^T, 0]] = e_k^T adj(K - lambda M) f,      (Z1)

and the transfer receptance R[k, j] (the response at DOF k to a unit force at
DOF j) is the same with f = e_j.  The roots of N_k are the antiresonance
frequencies of DOF k, the roots of Delta its natural frequencies.

**Construction.**  Delta and N_k are determinants of a matrix pencil
A + lambda B, and the coefficient of lambda^j in det(A + lambda B) is a sum of
products of j x j minors of B with complementary minors of A: it vanishes for
j > rank B.  So d = rank M bounds the degree of both (the border row and
column of Z1 do not depend on lambda), and d + 1 values determine them.  The
pencil is scaled to integers (L K, L M, L = the lcm of the denominators), its
determinants at the d + 1 integer points -d/2 .. d/2 are computed exactly by
python-flint (``fmpz_mat.det``, multimodular, in C), and Newton interpolation
over QQ gives the polynomials -- exactly, with no conditioning question: the
hub spring of the helicopter (10^10 lb/ft, which costs a float solve about
ten digits) costs nothing here.  A long model with a narrow band (after
reverse Cuthill-McKee) is instead eliminated once over ZZ[lambda], fraction
free inside the band (:func:`antires_sym.engines.banded.eliminate` with polynomial
entries): det(L Z) and adj(L Z) f for every DOF at once, in O(N b^2)
polynomial operations.  Any other undamped model with an invertible M (the
helicopter, a structure with an appendant) takes one characteristic
polynomial instead of d + 1 determinants: det(K - lambda M) =
det(M) (-1)^N det(lambda I - M^-1 K), and N_k is the difference of two such
determinants by the matrix determinant lemma, det(A + f e_k^T) =
det A + e_k^T adj(A) f (about 4x faster on the paper's designs), or, for
several DOF, every N_k at once from the expansion of adj(lambda I - M^-1 K)
in powers of lambda (:mod:`.charpoly`: N - 1 matrix-vector products over QQ),
whichever a cost model finds cheaper; :func:`responses` gives several DOF from
one pencil.  The three routes give equal polynomials (tests).  The work is
estimated, reported and limited through :mod:`antires_sym.work`.

**Cancellation.**  c = gcd(N_k, Delta) is taken exactly (monic).  A root of c
is a natural frequency whose mode the load does not excite or DOF k does not
see (phi_k (phi^T f) = 0): a *cancelled pair*, neither a resonance of x_k nor
an antiresonance.  Cancelled pairs are reported on their own, never dropped;
the roots of N_k / c are the antiresonances, those of Delta / c the
resonances that x_k shows.

**Certified frequencies.**  Every root lambda is isolated by
:func:`antires_sym.roots.isolate` (Arb balls, exact multiplicities from the
factorization over QQ, exact comparisons); w = sqrt(lambda) in rad/s and
w / (2 pi) in Hz are printed *correctly rounded* to ``dps`` significant digits:
the ball of w is narrowed until both of its ends round to the same decimal,
so the printed digits are those of the true value, and ``radius`` bounds
|printed - true|.  lambda = 0 (a rigid-body mode) is exact.  Zeros with
lambda < 0 or complex lambda are zeros at no real frequency and are listed
apart; each part (real, imaginary) of their w, Hz and lambda is correctly
rounded the same way (a part whose ball keeps containing 0 is printed as 0,
the radius bounding it).

**Damped** (C != 0): with s = i w, det(K + s C + s^2 M) and the numerators
are polynomials in s over QQ (degree <= N + rank M, by the same routes); in w
their coefficients are Gaussian rationals (QQ_I), c_j i^j.  A zero at a real
frequency w0 > 0 needs s = +-i w0, i.e. an irreducible factor q(s) = r(s^2)
over QQ with r(-w0^2) = 0: decided exactly per factor, so a damped structure
keeps the exact real antiresonances the damping cannot reach (the
helicopter's DOF 31 keeps its fuselage zeros, 23.67 and 77.89 rad/s, when the
rotor is damped, and its hub zeros, 52.03 and 96.59 rad/s, move off the
axis).  The other zeros and the poles are complex frequencies w = -i s,
certified.

**Independent check** (driving point, f = e_k): N_kk(lambda) is the
determinant of K - lambda M with row and column k removed, the characteristic
polynomial of the structure with DOF k grounded (the constrained-eigenvalue
theorem): :func:`grounded` builds that structure, and the tests compare
:func:`antires_sym.methods.appendant.characteristic_polynomial` of it with N_kk,
exactly.

**Layout** (one module per concept, as :mod:`antires_sym.engines` is for solves):
:mod:`.pencil` (the integer pencil and the choice of route), one module per
route (:mod:`.dense`, :mod:`.banded`, :mod:`.charpoly`), :mod:`.frequencies`
(certified, correctly rounded frequencies), :mod:`.spectrum` (the zeros and
poles of one response) and :mod:`.frequency_response` (:func:`response`, its
result types, :func:`grounded`); every public name is re-exported here.

Examples
--------
>>> from antires_sym.models import helicopter
>>> x = response(helicopter(), 31)
>>> x.numerator.degree(), x.denominator.degree(), x.cancelled.degree()
(20, 22, 22)
>>> sp = x.spectrum(dps=10, lo=40, hi=100)
>>> [f.w for f in sp.antiresonances], [f.w for f in sp.cancelled]    # numbers (mpmath), printed as their text
([52.03028691, 77.88566097, 96.59491227], [40.80964097, 73.96305787])
"""

from .frequencies import ComplexFrequency, Frequency, frequency
from .frequency_response import (
    DampedFrequencyResponse,
    FrequencyResponse,
    determinant,
    grounded,
    lam,
    natural_frequencies,
    response,
    responses,
    w,
)
from .frequency_response import _cancel as _cancel  # used by hosts.modal
from .frequency_response import s_ as s_
from .pencil import _load_column as _load_column  # used by benchmarks/bench_zeros.py
from .pencil import _Pencil as _Pencil
from .spectrum import Spectrum

__all__ = [
    "lam",
    "w",
    "Frequency",
    "ComplexFrequency",
    "Spectrum",
    "FrequencyResponse",
    "DampedFrequencyResponse",
    "response",
    "responses",
    "determinant",
    "grounded",
    "frequency",
    "natural_frequencies",
]


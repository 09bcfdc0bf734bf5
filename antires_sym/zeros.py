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
det A + e_k^T adj(A) f (about 4x faster on the paper's designs).  The three
routes give equal polynomials (tests).  The work is estimated, reported and
limited through :mod:`antires_sym.work`.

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

from dataclasses import dataclass, field, replace
from fractions import Fraction
from math import lcm

import flint
import mpmath
from sympy import QQ, Symbol

from ._numbers import Real
from .display import Result, jsonable, latex_symbol, shown
from .errors import InputError, InvalidValueError, PrecisionError
from .methods.appendant import lam
from .model import Structure
from .rational import as_rational
from .roots import _fmpq_of_arb, _fmt_rational, compare, from_flint, isolate, refine, to_flint

__all__ = [
    "lam",
    "w",
    "Frequency",
    "ComplexFrequency",
    "Spectrum",
    "FrequencyResponse",
    "DampedFrequencyResponse",
    "response",
    "determinant",
    "grounded",
    "frequency",
    "natural_frequencies",
]

w = Symbol("w")
"""The excitation frequency w (rad/s): the variable of a damped response."""

s_ = Symbol("s")
"""s = i w, in which a damped response is held (real coefficients)."""

_GUARD = 8
"""Extra digits of the root enclosures, so that w and Hz usually round at the first try."""

_BYTES_PER_DIGIT = 0.4152
"""log2(10) / 8: bytes per decimal digit of an integer."""

_BANDED_MIN_N = 24
"""From this size a narrow-band pencil is eliminated over ZZ[lambda] instead of interpolated."""


# -- exact construction ----------------------------------------------------------------------

def _integer_rows(A, scale):
    return [[int(v * scale) for v in row] for row in A.to_list()]


def _denominators(A):
    out = 1
    for row in A.to_list():
        for v in row:
            out = lcm(out, int(v.denominator))
    return out


class _Pencil:
    """The integer pencil L K, L M (L C) of a structure, and its three exact routes.

    *Banded* (the band of K, M, C, after reverse Cuthill-McKee, is narrow):
    one fraction-free elimination of [L Z(lambda) | f] over ZZ[lambda]
    (:func:`antires_sym.engines.banded.eliminate` with polynomial entries) gives
    det(L Z) and y = adj(L Z) f, every DOF's numerator at once, in
    O(N b^2) polynomial operations.  *Dense*: determinants at ``degree`` + 1
    integer points and interpolation (module docstring).  *Charpoly*
    (undamped, M invertible): det(M) (-1)^N charpoly(M^-1 (K + f e_k^T)),
    :meth:`_charpoly`.  Default: banded when the band is narrow (N >= 24),
    else charpoly when it applies, else dense.  Results are memoized per
    load column, so Delta is computed once for every DOF of one pencil.
    """

    def __init__(self, structure, *, method=None):
        from .engines import banded

        self.structure = structure
        self.damped = structure.damped
        mats = [structure.K, structure.M] + ([structure.C] if self.damped else [])
        L = 1
        for A in mats:
            L = lcm(L, _denominators(A))
        self.L = L
        self.rows = [_integer_rows(A, L) for A in mats]
        N = structure.N
        pattern = [{j for A in self.rows for j, v in enumerate(A[i]) if v} for i in range(N)]
        self.order, bands = banded._ordering([dict.fromkeys(r, 1) for r in pattern])
        self.lower = bands[0]
        if method not in (None, "banded", "dense", "charpoly"):
            raise InputError(f"unknown method {method!r}: 'banded', 'dense' or 'charpoly'")
        ints = [flint.fmpz_mat(A) if N else flint.fmpz_mat(0, 0) for A in self.rows]
        self.K, self.M = ints[0], ints[1]
        self.C = ints[2] if self.damped else None
        rank_M = self.M.rank()
        invertible = not self.damped and N > 0 and rank_M == N
        if method is None:
            method = "banded" if N >= _BANDED_MIN_N and sum(bands) + 1 <= N // 4 else \
                "charpoly" if invertible else "dense"
        if method == "charpoly" and not invertible:
            raise InputError(f"method 'charpoly' needs an undamped structure with an invertible M; {structure.name} "
                             f"is {'damped' if self.damped else f'of rank M = {rank_M} < N = {N}'} "
                             "(use 'dense' or 'banded')")
        self.method = method
        self._X = None  # M^-1 K, the charpoly route's matrix
        # deg det(K + s C + s^2 M) <= 2 m + c over the m columns taken from M (m <= rank M) and the
        # c from C (m + c <= N): at most N + rank M.  Undamped (in lambda): rank M.
        self.degree = N + rank_M if self.damped else rank_M
        d = self.degree
        self.points = [flint.fmpz(t) for t in range(-(d // 2), d - d // 2 + 1)]
        self._Delta = None
        self._solved = {}

    def at(self, t):
        """The integer matrix of the pencil at the point t (lambda, or s when damped)."""
        if self.damped:
            return self.K + self.C * t + self.M * (t * t)
        return self.K - self.M * t

    def estimate(self, column):
        """The :class:`~antires_sym.work.Estimate` of Delta and the numerator for ``column`` (what is not memoized).

        Time models fitted on the reference machine (beam chains N = 40..160 and
        the helicopter; within about 2x): dense, 9e-9 N^1.6 (d + 1) H s per
        determinant sweep (d + 1 points, H the digits of Hadamard's bound on the
        integer pencil's coefficients); banded, 1.4e-8 N^2.5 H (b + 1) / 4 (d + 1) / (N + 1)
        s (b the lower half-bandwidth); charpoly, 1.7e-9 N^3 H s per characteristic
        polynomial (beam chains N = 40..160; the helicopter's pencils take a third
        of that).  Memory: the banded route keeps every DOF's numerator,
        N (d + 1) H digits; the dense one two polynomials; the charpoly one also
        M^-1 K, at most N^2 H digits.
        """
        from . import work

        N, d = self.structure.N, self.degree
        H = max(1.0, self._hadamard_digits())
        if self.method == "banded":
            todo = tuple(column) not in self._solved
            seconds = 1.4e-8 * N**2.5 * H * (self.lower + 1) / 4 * (d + 1) / (N + 1) if todo else 0.0
            mb = N * (d + 1) * H * _BYTES_PER_DIGIT / 1e6 if todo else 0.0
        elif self.method == "charpoly":
            seconds = ((self._Delta is None) + 1) * 1.7e-9 * N**3 * H
            mb = (2 * (d + 1) + N * N) * H * _BYTES_PER_DIGIT / 1e6
        else:
            sweeps = (self._Delta is None) + 1
            seconds = sweeps * 9e-9 * N**1.6 * (d + 1) * H
            mb = 2 * (d + 1) * H * _BYTES_PER_DIGIT / 1e6
        what = "s = i w" if self.damped else "lambda = w^2"
        return work.Estimate(f"exact zeros of {self.structure.name} ({self.method}, N = {N}, in {what})",
                             seconds, mb, f"degree <= {d}, coefficients of up to about {H:.0f} digits")

    def _hadamard_digits(self):
        """log10 of prod_i (||K_i|| + ||C_i|| + ||M_i||) over the integer rows, plus the points' powers (d/2)^d."""
        import math

        total = 0.0
        for i in range(self.structure.N):
            norm = sum(math.sqrt(sum(float(v) ** 2 for v in A[i] if v)) for A in self.rows)
            if norm:
                total += math.log10(norm)
        return total + self.degree * math.log10(max(2, self.degree))

    def _charpoly(self, column=None, k=None):
        """det(K + column e_k^T - lambda M) of the integer pencil (det(K - lambda M) without a column).

        M is invertible here, so det(A - lambda M) = det(M) (-1)^N charpoly(M^-1 A)(lambda), one
        characteristic polynomial over QQ (python-flint, multimodular in C) instead of rank M + 1
        determinants; M^-1 (K + column e_k^T) = M^-1 K + (M^-1 column) e_k^T is a rank-one change of
        M^-1 K, kept.  The matrix determinant lemma, det(A + c e_k^T) = det A + e_k^T adj(A) c, then
        gives the numerator as the difference of two such determinants.
        """
        N = self.structure.N
        if self._X is None:
            self._X = self.M.solve(self.K)
            self._scale = flint.fmpq(self.M.det() * (-1) ** N)
        X = self._X
        if column is not None:
            X = flint.fmpq_mat(X)
            c = self.M.solve(flint.fmpz_mat([[v] for v in column]))
            for i in range(N):
                X[i, k] += c[i, 0]
        return X.charpoly() * self._scale

    def delta(self, progress=None):
        """det of the integer pencil as an exact polynomial (L^N Delta; its sign is the route's)."""
        if self._Delta is None:
            if self.method == "charpoly":
                self._Delta = self._charpoly()
            elif self.method == "banded":
                self._eliminate((0,) * self.structure.N, progress)
            else:
                values = []
                for i, t in enumerate(self.points):
                    values.append(self.at(t).det())
                    if progress is not None:
                        progress.update((i + 1) / len(self.points))
                self._Delta = _interpolate(self.points, values)
        return self._Delta

    def numerator(self, column, k, progress=None):
        """e_k^T adj(A) column as an exact polynomial (A the integer pencil; column: N integers, k 0-based).

        The sign is that of :meth:`delta`: their ratio is (A^-1 column)_k.
        """
        if self.method == "banded":
            return self._eliminate(tuple(column), progress)[k]
        if self.method == "charpoly":  # two characteristic polynomials (one when Delta is known)
            bordered = self._charpoly(column, k)
            if progress is not None:
                progress.update(0.5 if self._Delta is None else 1.0)
            out = bordered - self.delta()
            if progress is not None:
                progress.update(1.0)
            return out
        N = self.structure.N
        values = []
        for i, t in enumerate(self.points):  # -det [[A(t), column], [e_k^T, 0]] = e_k^T adj(A(t)) column
            A = self.at(t)
            B = flint.fmpz_mat(N + 1, N + 1)
            for r in range(N):
                for j in range(N):
                    B[r, j] = A[r, j]
                B[r, N] = column[r]
            B[N, k] = 1
            values.append(-B.det())
            if progress is not None:
                progress.update((i + 1) / len(self.points))
        return _interpolate(self.points, values)

    def _eliminate(self, column, progress=None):
        """y = adj(A) column for every DOF (and det A) by one elimination over ZZ[lambda] (or ZZ[s])."""
        from .engines import banded
        from .errors import ResonanceError

        if column in self._solved:
            return self._solved[column]
        N, P = self.structure.N, flint.fmpz_poly
        order = self.order if self.order is not None else list(range(N))
        pos = {old: new for new, old in enumerate(order)}
        Kr, Mr = self.rows[0], self.rows[1]
        Cr = self.rows[2] if self.damped else None
        A = []
        for old in order:
            row = {}
            for j in range(N):
                if self.damped:
                    c = [Kr[old][j], Cr[old][j], Mr[old][j]]
                else:
                    c = [Kr[old][j], -Mr[old][j]]
                if any(c):
                    row[pos[j]] = P(c)
            A.append(row)
        Bv = [[P([column[old]])] for old in order]
        try:
            Y, det = banded.eliminate(A, Bv, self.lower, P([1]), what="Z", progress=_Scaled(progress, 1 / 0.55))
        except ResonanceError:
            det, Y = P([]), None
        if self._Delta is None:
            self._Delta = flint.fmpq_poly(det)
        elif flint.fmpq_poly(det) != self._Delta:  # pragma: no cover - the row exchanges depend on A alone
            raise PrecisionError("two eliminations of one pencil disagree on its determinant")
        out = [flint.fmpq_poly(Y[pos[i]][0]) if Y is not None else flint.fmpq_poly([]) for i in range(N)]
        self._solved[column] = out
        return out


class _Scaled:
    """A progress that reports ``start + factor * fraction`` (banded.eliminate reports 0 .. 0.55)."""

    def __init__(self, progress, factor, start=0.0):
        self.progress, self.factor, self.start = progress, factor, start

    def update(self, fraction):
        if self.progress is not None:
            self.progress.update(min(1.0, self.start + fraction * self.factor))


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


def _load_column(structure, input):
    """(integer column, its scale Lf): f (or e_input) times the lcm of its denominators."""
    N = structure.N
    if input is not None:
        j = structure.dof_index(input)
        return [1 if i == j else 0 for i in range(N)], 1
    f = [row[0] for row in structure.f.to_list()]
    Lf = 1
    for v in f:
        Lf = lcm(Lf, int(v.denominator))
    return [int(v * Lf) for v in f], Lf


def determinant(structure):
    """Delta = det(Z) as an exact polynomial: det(K - lambda M) over QQ, or det(K + s C + s^2 M) when damped.

    The true determinant (leading coefficient included), in lambda (in s = i w
    when damped), by either exact route of :func:`response`.

    Examples
    --------
    >>> from sympy import QQ
    >>> from sympy.polys.matrices import DomainMatrix
    >>> M = DomainMatrix([[QQ(2), QQ(0)], [QQ(0), QQ(1)]], (2, 2), QQ)
    >>> K = DomainMatrix([[QQ(1400), QQ(-400)], [QQ(-400), QQ(400)]], (2, 2), QQ)
    >>> s = Structure(M=M, K=K, f=DomainMatrix([[QQ(1)], [QQ(0)]], (2, 1), QQ))
    >>> determinant(s).as_expr()
    2*lambda**2 - 2200*lambda + 400000
    """
    from . import _args, work

    _args.structure(structure)
    p = _Pencil(structure)
    with work.start(p.estimate((0,) * structure.N)) as progress:
        Delta = p.delta(progress)
    return from_flint(Delta / flint.fmpq(p.L) ** structure.N, s_ if p.damped else lam)


def response(structure, dof, *, input=None, pencil=None, method=None):
    """x_k as an exact rational function of frequency (Eq. Z1), common factors cancelled.

    Parameters
    ----------
    structure : Structure
        Undamped (a :class:`FrequencyResponse` in lambda = w^2) or damped (a
        :class:`DampedFrequencyResponse`: in s = i w over QQ, and in w over QQ_I).
    dof : int
        The response DOF k (1-based).
    input : int, optional
        The transfer receptance R[k, input]: the response to a unit force at
        DOF ``input`` instead of the structure's load f.
    pencil : optional
        The evaluated pencil of ``structure`` from an earlier call
        (``FrequencyResponse.pencil``), so that Delta is not computed again.
    method : {None, "banded", "dense", "charpoly"}
        The exact route (see ``_Pencil``): one elimination over ZZ[lambda] in
        the band, determinants at rank M + 1 points and interpolation, or
        characteristic polynomials of M^-1 K and its rank-one changes (undamped,
        M invertible); default: banded for N >= 24 with a narrow band, else
        charpoly where it applies, else dense.  All give the same polynomials
        (the tests compare them with ==).

    Examples
    --------
    Two masses m1 = 2, m2 = 1 on springs k1 = 1000 (to ground), k2 = 400, load
    on mass 1: x_1 vanishes at w^2 = k2 / m2 = 400.

    >>> from sympy import QQ
    >>> from sympy.polys.matrices import DomainMatrix
    >>> M = DomainMatrix([[QQ(2), QQ(0)], [QQ(0), QQ(1)]], (2, 2), QQ)
    >>> K = DomainMatrix([[QQ(1400), QQ(-400)], [QQ(-400), QQ(400)]], (2, 2), QQ)
    >>> s = Structure(M=M, K=K, f=DomainMatrix([[QQ(1)], [QQ(0)]], (2, 1), QQ))
    >>> x = response(s, 1)
    >>> x.numerator.as_expr(), x.denominator.as_expr()
    (200 - lambda/2, lambda**2 - 1100*lambda + 200000)
    >>> [(f.w, f.w.exact) for f in x.spectrum(dps=6).antiresonances]   # a number; exact: w^2 = 400
    [(20.0000, Fraction(20, 1))]
    >>> x.at(10)            # exact, at w = 10 rad/s
    3/2000
    """
    from . import _args

    _args.structure(structure)
    k = _args.dof(structure, dof) - 1
    if input is not None:
        input = _args.dof(structure, input, "input")
    p = pencil if pencil is not None else _Pencil(structure, method=method)
    if p.structure is not structure:
        raise InputError("the pencil given belongs to another structure")
    column, Lf = _load_column(structure, input)
    from . import work

    with work.start(p.estimate(column)) as progress:
        share = 0.5 if p.method == "dense" and p._Delta is None else 1.0  # two determinant sweeps, or one
        # x_k = (e_k^T adj(A) Lf f) / det A with A = L Z: x_k = (L / Lf) numerator / det A
        Nk = p.numerator(column, k, _Scaled(progress, share)) * flint.fmpq(p.L, Lf)
        Delta = p.delta(_Scaled(progress, 1 - share, share))
    if Delta.is_zero():
        raise InputError(f"det Z is identically zero for {structure.name}: some combination of DOF has "
                         "neither mass, damping nor stiffness (a mechanism), so x(w) is undefined at every w")
    lc = Delta.leading_coefficient()
    Nk, Delta = Nk / lc, Delta / lc
    cls, gen = (DampedFrequencyResponse, s_) if p.damped else (FrequencyResponse, lam)
    return cls(dof, input, *_cancel(Nk, Delta, gen), structure, p)


def _cancel(Nk, Delta, gen):
    """(N / c, Delta / c, c) as Polys in ``gen``, c = gcd(N, Delta) monic; (0, 1, 1) when N = 0."""
    if Nk.is_zero():
        one = from_flint(flint.fmpq_poly([1]), gen)
        return from_flint(Nk, gen), one, one
    c = Nk.gcd(Delta)
    c = c / c.leading_coefficient()
    return from_flint(Nk / c, gen), from_flint(Delta / c, gen), from_flint(c, gen)


# -- certified, correctly rounded frequencies ------------------------------------------------------

def _round_sig(q, dps):
    """q (a Fraction) rounded to dps significant digits, to nearest (ties to even), exactly."""
    if q == 0:
        return Fraction(0)
    a = abs(q)
    e = len(str(a.numerator)) - len(str(a.denominator))
    while Fraction(10) ** e > a:
        e -= 1
    while Fraction(10) ** (e + 1) <= a:
        e += 1
    unit = Fraction(10) ** (e + 1 - dps)
    n = round(a / unit)
    return (n * unit) if q > 0 else -(n * unit)


def _round_up(q, digits=2):
    """A decimal >= q >= 0 with ``digits`` significant digits (for radii: never below the bound)."""
    if q == 0:
        return Fraction(0)
    r = _round_sig(q, digits)
    if r < q:
        e = len(str(r.numerator)) - len(str(r.denominator))
        while Fraction(10) ** e > r:
            e -= 1
        r += Fraction(10) ** (e + 1 - digits)
    return r


def _frac(x):
    return Fraction(int(x.p), int(x.q))


def _rounded(ball, dps):
    """(decimal, bound) when every point of the real ball rounds to one decimal, else None.

    ``decimal`` (a Fraction of dps significant digits) is then the correctly
    rounded value of every number in the ball, and ``bound`` >= |decimal - x|.
    """
    lo, hi = _frac(_fmpq_of_arb(ball.lower())), _frac(_fmpq_of_arb(ball.upper()))
    r = _round_sig(lo, dps)
    if _round_sig(hi, dps) != r:
        return None
    return r, max(abs(r - lo), abs(hi - r))


def _text(q, dps):
    return _fmt_rational(QQ(q.numerator, q.denominator), dps)


def _mpf_up(q):
    """The Fraction q >= 0 as an mpmath number >= q (rounded up: a bound stays a bound)."""
    return mpmath.mpf(mpmath.libmp.from_rational(q.numerator, q.denominator, 64, "u"))


def _exact_sqrt(q):
    """sqrt(q) as a Fraction when q >= 0 is the square of a rational, else None."""
    n, d = flint.fmpz(q.numerator), flint.fmpz(q.denominator)
    if n.is_square() and d.is_square():
        return Fraction(int(n.isqrt()), int(d.isqrt()))
    return None


@dataclass(frozen=True, repr=False)
class Frequency(Result):
    """A real frequency, certified: lambda = w^2 a certified root, w and Hz correctly rounded.

    Attributes
    ----------
    root : roots.Root
        The root lambda (rad^2/s^2), with its Arb ball, isolating interval and
        multiplicity (for a damped response: the root lambda = w^2 of the
        factor r(-lambda), q(s) = r(s^2), that puts s = +-i w on the axis).
    kind : str
        ``"antiresonance"``, ``"cancelled"`` (a pole-zero pair that cancels
        exactly) or ``"pole"`` (a natural frequency).
    w, hz : Real
        sqrt(lambda) in rad/s and sqrt(lambda) / (2 pi) in Hz, correctly
        rounded to ``dps`` significant digits: mpmath numbers whose ``.text``
        (and ``str``) is the rounded decimal and ``.exact`` the exact value when
        lambda is the square of a rational (else ``None``).
    radius, hz_radius : mpmath.mpf
        Rigorous bounds on |w - true w| (rad/s) and |hz - true Hz|.
    radius_text : str
        ``radius`` as a decimal of two digits, rounded up.
    lam_text : str
        lambda correctly rounded to ``dps`` digits.
    w_enclosure, hz_enclosure : flint.arb
        Balls that contain the true w and Hz.
    dps : int
    """

    root: object
    kind: str
    w: str
    hz: str
    radius: object
    hz_radius: object
    radius_text: str
    lam_text: str
    w_enclosure: object
    hz_enclosure: object
    dps: int

    @property
    def multiplicity(self):
        return self.root.multiplicity

    @property
    def rigid(self):
        """True for lambda = 0 exactly: a rigid-body mode (a pole), or a zero of the static response."""
        return self.root.exact is not None and self.root.exact == 0

    @property
    def value(self):
        """w as an mpmath number (the decimal ``w``)."""
        with mpmath.workdps(self.dps + 5):
            return mpmath.mpf(self.w)

    def __float__(self):
        return float(self.value)

    def name(self):
        """``"rigid-body mode"`` for a pole at lambda = 0, ``"static"`` for a zero there, else ``""``."""
        if not self.rigid:
            return ""
        return "rigid-body mode" if self.kind in ("pole", "cancelled") else "static (w = 0)"

    def to_dict(self):
        """The JSON form: ``w``, ``hz``, ``radius``, ``lambda`` as JSON numbers with their correctly
        rounded text (:func:`~antires_sym._numbers.numbers_in`), ``multiplicity``, ..."""
        from ._numbers import numbers_in

        out = {"w": str(self.w), "hz": str(self.hz), "radius": self.radius_text,
               "multiplicity": self.multiplicity, "lambda": self.lam_text}
        if self.rigid:
            out["rigid"] = True
        return numbers_in(out)

    def __str__(self):
        m = f" (x{self.multiplicity})" if self.multiplicity > 1 else ""
        tag = f"  {self.name()}" if self.rigid else ""
        return f"{self.w} rad/s  {self.hz} Hz{m}{tag}"

    @property
    def exact(self):
        """w exactly (a Fraction) when lambda is the square of a rational, else ``None``."""
        return self.w.exact

    @property
    def text(self):
        return self.w.text

    def _summary(self):
        return f"{self.kind} {self}"

    def _row(self):
        return {"kind": self.kind, "w (rad/s)": self.w, "Hz": self.hz, "radius (rad/s)": self.radius_text,
                "multiplicity": self.multiplicity, "": self.name()}


def frequency(root, kind, dps):
    """The :class:`Frequency` of a certified root lambda >= 0 (decided exactly), at ``dps`` digits."""
    if not root.is_real or compare(root, 0) < 0:
        raise InvalidValueError(f"lambda = {root.text} is not a real frequency (lambda < 0 or complex)")
    if root.exact is not None:
        q = Fraction(int(root.exact.numerator), int(root.exact.denominator))
        ex = _exact_sqrt(q)
    else:
        q, ex = None, None
    r, digits = root, max(root.dps, dps + _GUARD)
    for _ in range(12):
        prec = int(digits * 3.33) + 64
        with flint.ctx.workprec(prec):
            if q is not None:
                lam_ball = flint.arb(flint.fmpq(q.numerator, q.denominator))
            else:
                if r.dps < digits:
                    r = refine(r, digits)
                lam_ball = r.enclosure.real
            w_ball = flint.arb(flint.fmpq(ex.numerator, ex.denominator)) if ex is not None \
                else lam_ball.nonnegative_part().sqrt()
            hz_ball = w_ball / (2 * flint.arb.pi())
            lam_r = (_round_sig(q, dps), abs(_round_sig(q, dps) - q)) if q is not None else _rounded(lam_ball, dps)
            w_r = (_round_sig(ex, dps), abs(_round_sig(ex, dps) - ex)) if ex is not None else _rounded(w_ball, dps)
            hz_r = (Fraction(0), Fraction(0)) if (ex is not None and ex == 0) else _rounded(hz_ball, dps)
        if lam_r is not None and w_r is not None and hz_r is not None:
            wb, hb = _round_up(w_r[1], 2), _round_up(hz_r[1], 2)
            return Frequency(root, kind, Real(_text(w_r[0], dps), exact=ex),
                             Real(_text(hz_r[0], dps), exact=Fraction(0) if ex == 0 else None),
                             _mpf_up(wb), _mpf_up(hb),
                             _text(wb, 2) if wb else "0", _text(lam_r[0], dps), w_ball, hz_ball, dps)
        digits *= 2
    raise PrecisionError(f"cannot round w = sqrt({root.text}) to {dps} digits")  # pragma: no cover


@dataclass(frozen=True, repr=False)
class ComplexFrequency(Result):
    """A frequency off the real axis: a damped zero or pole, or an undamped zero with lambda < 0 or complex.

    Attributes
    ----------
    root : roots.Root
        The certified root it comes from: in s = i w (damped), or in lambda
        (undamped, or a damped factor r(s^2) read as r(-lambda)).
    kind : str
        ``"zero"``, ``"cancelled"`` or ``"pole"``.
    w, hz : str
        w (rad/s) and w / (2 pi) (Hz) as ``"re + im j"`` text, each part to
        ``dps`` significant digits; undamped, w = sqrt(lambda) (principal branch).
    radius : mpmath.mpf
        A rigorous bound on |w - true w|, rad/s.
    lam_text : str
        lambda = w^2 as text.
    w_enclosure : flint.acb
        A ball that contains the true w.
    """

    root: object
    kind: str
    w: str
    hz: str
    radius: object
    radius_text: str
    lam_text: str
    w_enclosure: object
    dps: int

    @property
    def multiplicity(self):
        return self.root.multiplicity

    @property
    def value(self):
        """w as an mpmath complex number (the midpoint of ``w_enclosure``; ``w`` is its text)."""
        z = self.w_enclosure
        with mpmath.workdps(self.dps + 5):
            return mpmath.mpc(mpmath.mpf(z.real.mid().str(self.dps + 5, radius=False)),
                              mpmath.mpf(z.imag.mid().str(self.dps + 5, radius=False)))

    def __complex__(self):
        return complex(self.value)

    def to_dict(self):
        """As :meth:`Frequency.to_dict`; ``w``, ``hz`` and ``lambda`` complex (``re``, ``im``, ``text``)."""
        from ._numbers import numbers_in

        return numbers_in({"w": str(self.w), "hz": str(self.hz), "radius": self.radius_text,
                           "multiplicity": self.multiplicity, "lambda": self.lam_text})

    def __str__(self):
        m = f" (x{self.multiplicity})" if self.multiplicity > 1 else ""
        return f"w = {self.w} rad/s  (lambda = {self.lam_text}){m}"

    def _summary(self):
        return f"{self.kind} {self}"

    def _row(self):
        return {"kind": self.kind, "w (rad/s)": self.w, "Hz": self.hz, "radius (rad/s)": self.radius_text,
                "multiplicity": self.multiplicity, "": ""}


def _part_text(x, dps):
    """(text, bound): the real ball x to dps digits (its midpoint rounded) and a bound on the error."""
    if x.is_zero():
        return "0", Fraction(0)
    d = _round_sig(_frac(_fmpq_of_arb(x.mid())), dps)
    lo, hi = _frac(_fmpq_of_arb(x.lower())), _frac(_fmpq_of_arb(x.upper()))
    return _text(d, dps), max(abs(d - lo), abs(hi - d))


def _complex_text(z, dps):
    """(text, bound) of a complex ball, ``"re + im j"``; the bound covers both parts."""
    (re, b1), (im, b2) = _part_text(z.real, dps), _part_text(z.imag, dps)
    if im == "0":
        return re, b1
    sign = "-" if im.startswith("-") else "+"
    return f"{re} {sign} {im.lstrip('-')}j", b1 + b2


def _complex_frequency(w_ball, root, kind, dps, w_of=None):
    """The :class:`ComplexFrequency` of the ball ``w_ball`` of w (computed from ``root``).

    Each part (real, imaginary) of w, Hz and lambda is *correctly rounded* to ``dps``
    significant digits, as for real frequencies: ``w_of`` maps an enclosure of the root to the
    ball of w, and the root is refined (``roots.refine``, digits doubled) until both ends of
    every part's ball round to the same decimal.  A part whose ball keeps containing 0 (its
    true value may be 0) is printed as 0, with the radius bounding it.  ``radius`` bounds
    |printed w - true w| (both parts).
    """
    r, digits = root, max(getattr(root, "dps", dps), dps + _GUARD)
    for attempt in range(12):
        with flint.ctx.workprec(int(digits * 3.33) + 64):
            if w_of is not None and attempt:
                r = refine(r, digits) if r.exact is None else r
                w_ball = w_of(r.enclosure)
            hz = w_ball / (2 * flint.arb.pi())
            lam_ball = w_ball * w_ball
            # the ends of the balls at this precision (at the ambient 53 bits x.lower() and x.upper()
            # are rounded outwards by ~1e-16 relative: the bound was 1e-14, not 1e-30)
            parts = [_rounded_part(x, dps, settle=w_of is None or attempt >= 4)
                     for z in (w_ball, hz, lam_ball) for x in (z.real, z.imag)]
        if all(p is not None for p in parts):
            wt, ht, lt = (_join(parts[i], parts[i + 1], dps) for i in (0, 2, 4))
            bound = _round_up(parts[0][1] + parts[1][1], 2)
            return ComplexFrequency(root, kind, wt, ht, _mpf_up(bound), _text(bound, 2) if bound else "0", lt,
                                    w_ball, dps)
        digits *= 2
    raise PrecisionError(f"cannot round w of the root {root.text} to {dps} digits")  # pragma: no cover


def _rounded_part(x, dps, settle):
    """(decimal, bound) of one real part: exact 0, correctly rounded (:func:`_rounded`), or, once
    ``settle``, 0 for a ball that contains 0 and the midpoint's rounding otherwise (the bound
    covers the ball); None: refine."""
    if x.is_zero():
        return Fraction(0), Fraction(0)
    done = _rounded(x, dps)
    if done is not None or not settle:
        return done
    lo, hi = _frac(_fmpq_of_arb(x.lower())), _frac(_fmpq_of_arb(x.upper()))
    if lo <= 0 <= hi:
        return Fraction(0), max(-lo, hi)
    d = _round_sig(_frac(_fmpq_of_arb(x.mid())), dps)
    return d, max(abs(d - lo), abs(hi - d))


def _sqrt_of(root):
    """w = sqrt(lambda), principal branch, as a map of enclosures (lambda < 0 real: i sqrt(-lambda), Re w = 0)."""
    if root.is_real:
        return lambda e: flint.acb(0, (-e.real).sqrt())
    return lambda e: e.sqrt()


def _join(re, im, dps):
    rt, it = _text(re[0], dps) if re[0] else "0", _text(im[0], dps) if im[0] else "0"
    if it == "0":
        return rt
    sign = "-" if it.startswith("-") else "+"
    return f"{rt} {sign} {it.lstrip('-')}j"


# -- the spectrum of one response --------------------------------------------------------------------

class _Table(tuple):
    """A tuple of frequencies that prints as a table."""

    def __str__(self):
        if not self:
            return "(none)"
        return "\n".join(str(f) for f in self)

    def _repr_pretty_(self, p, cycle):
        p.text(str(self))


@dataclass(frozen=True, repr=False)
class Spectrum(Result):
    """The certified zeros and poles of one response, in a frequency range.

    Attributes
    ----------
    antiresonances : tuple of Frequency
        Real frequencies where x_k = 0 exactly (roots of N_k / c), ascending.
    cancelled : tuple of Frequency or ComplexFrequency
        The cancelled pairs (roots of c = gcd(N_k, Delta)): natural
        frequencies x_k does not show.  Neither peaks nor zeros.
    poles : tuple of Frequency or ComplexFrequency
        The natural frequencies x_k shows (roots of Delta / c): its resonances.
    other_zeros : tuple of ComplexFrequency
        Zeros at no real frequency: lambda < 0 or complex (undamped: always
        listed, whatever the range), or the complex zeros of a damped response
        (w = -i s with Re w >= 0, filtered by Re w).
    lo, hi : QQ or None
        The range (rad/s) the lists were filtered to.
    """

    antiresonances: tuple
    cancelled: tuple
    poles: tuple
    other_zeros: tuple
    lo: object = None
    hi: object = None

    def __str__(self):
        out = []
        for title, items in (("antiresonances", self.antiresonances), ("cancelled pairs", self.cancelled),
                             ("poles (resonances)", self.poles), ("zeros at no real frequency", self.other_zeros)):
            out.append(f"{title}:")
            out.extend(f"  {f}" for f in items)
            if not items:
                out.append("  (none)")
        return "\n".join(out)

    def _repr_pretty_(self, p, cycle):
        p.text(str(self))

    def _summary(self):
        rng = "" if self.lo is None and self.hi is None else \
            f" in [{self.lo if self.lo is not None else 0}, {self.hi if self.hi is not None else 'inf'}] rad/s"
        return (f"{len(self.antiresonances)} antiresonances, {len(self.cancelled)} cancelled, "
                f"{len(self.poles)} poles, {len(self.other_zeros)} zeros off the axis{rng}")

    def _rows(self):
        return [f._row() for items in (self.antiresonances, self.cancelled, self.poles, self.other_zeros)
                for f in items]

    def to_dict(self):
        """JSON-ready: each list as :meth:`Frequency.to_dict`, the range as numbers."""
        return {"antiresonances": [f.to_dict() for f in self.antiresonances],
                "cancelled": [f.to_dict() for f in self.cancelled], "poles": [f.to_dict() for f in self.poles],
                "other_zeros": [f.to_dict() for f in self.other_zeros],
                "lo": jsonable(self.lo), "hi": jsonable(self.hi)}

    def plot(self, ax=None, **kwargs):
        """The frequencies on a line (w, rad/s): antiresonances, cancelled pairs, poles."""
        from .plots import spectrum_plot

        return spectrum_plot(self, ax=ax, **kwargs)

    def _repr_html_(self):
        colors = {"antiresonance": "#1b9e77", "cancelled": "#7570b3", "pole": "#d62728", "zero": "#555"}
        rows = []
        for items in (self.antiresonances, self.cancelled, self.poles, self.other_zeros):
            for f in items:
                tag = f.name() if isinstance(f, Frequency) and f.rigid else ""
                rows.append(f"<tr><td style='color:{colors.get(f.kind, '#555')}'>{f.kind}</td>"
                            f"<td style='font-family:monospace'>{f.w}</td><td style='font-family:monospace'>"
                            f"{f.hz}</td><td>{f.multiplicity}</td><td>{tag}</td></tr>")
        head = "".join(f"<th>{h}</th>" for h in ("kind", "w (rad/s)", "Hz", "multiplicity", ""))
        if not rows:
            rows = ["<tr><td colspan='5'><i>no frequencies</i></td></tr>"]
        return f"<table><thead><tr>{head}</tr></thead><tbody>{''.join(rows)}</tbody></table>"


def _range(lo, hi):
    lo = None if lo is None else as_rational(lo, "lower end of the frequency range")
    hi = None if hi is None else as_rational(hi, "upper end of the frequency range")
    if lo is not None and lo < 0:
        raise InvalidValueError(f"the frequency range must start at w >= 0, got {lo}")
    if lo is not None and hi is not None and hi < lo:
        raise InvalidValueError(f"empty frequency range: lo = {lo} > hi = {hi}")
    return lo, hi


def _in_range(root, lo, hi):
    """lo <= sqrt(lambda) <= hi for a root lambda >= 0, decided exactly (lambda against lo^2, hi^2)."""
    return (lo is None or compare(root, lo * lo) >= 0) and (hi is None or compare(root, hi * hi) <= 0)


def _real_frequency(root):
    return root.is_real and compare(root, 0) >= 0


@dataclass(frozen=True, repr=False)
class FrequencyResponse(Result):
    """x_k(lambda) = numerator / denominator exactly, lambda = w^2 (undamped; Eq. Z1).

    Attributes
    ----------
    dof : int
        The response DOF k (1-based).
    input : int or None
        The input DOF j of a transfer receptance R[k, j]; None for the load f.
    numerator, denominator : sympy.Poly
        In ``lam`` over QQ, after cancellation: x_k = numerator / denominator
        exactly, the denominator monic.
    cancelled : sympy.Poly
        The monic common factor c = gcd(N_k, Delta) that cancelled (1 when none).
    structure : Structure
    """

    dof: int
    input: object
    numerator: object
    denominator: object
    cancelled: object
    structure: object = field(repr=False)
    pencil: object = field(default=None, repr=False, compare=False)
    _cache: dict = field(default_factory=dict, repr=False, compare=False)

    variable = lam

    def __post_init__(self):  # display only: the Polys show factored, 6-digit LaTeX (antires_sym.display.Poly)
        for name in ("numerator", "denominator", "cancelled"):
            object.__setattr__(self, name, shown(getattr(self, name)))

    @property
    def identically_zero(self):
        """True when x_k vanishes at every frequency (e.g. a DOF on a plane of symmetry)."""
        return self.numerator.is_zero

    @property
    def damped(self):
        return False

    def describe(self):
        s = self.structure
        what = f"R[{self.dof}, {self.input}] (unit force at DOF {self.input})" if self.input is not None \
            else "x_k under the load f"
        return f"DOF {self.dof} ({s.labels[self.dof - 1]}) of {s.name}: {what}"

    def _roots(self, name, dps):
        key = (name, dps)
        if key not in self._cache:
            poly = getattr(self, name)
            self._cache[key] = isolate(poly, dps + _GUARD) if not poly.is_zero and poly.degree() > 0 else []
        return self._cache[key]

    def spectrum(self, dps=30, lo=None, hi=None):
        """The certified :class:`Spectrum` (antiresonances, cancelled pairs, poles) in [lo, hi] rad/s.

        ``lo``, ``hi`` (rational-like, read exactly) filter the real
        frequencies, decided exactly; zeros at no real frequency are always
        listed.
        """
        lo, hi = _range(lo, hi)
        sets = {}
        for kind, name in (("antiresonance", "numerator"), ("cancelled", "cancelled"), ("pole", "denominator")):
            real, other = [], []
            for r in self._roots(name, dps):
                if _real_frequency(r):
                    if _in_range(r, lo, hi):
                        real.append(frequency(r, kind, dps))
                else:  # lambda < 0 or complex: w = sqrt(lambda), principal branch
                    w_of = _sqrt_of(r)
                    with flint.ctx.workprec(int((dps + _GUARD) * 3.33) + 64):
                        wz = w_of(r.enclosure)
                    other.append(_complex_frequency(wz, r, "zero" if kind == "antiresonance" else kind, dps, w_of))
            sets[kind] = (real, other)
        return Spectrum(_Table(sets["antiresonance"][0]), _Table(sets["cancelled"][0] + sets["cancelled"][1]),
                        _Table(sets["pole"][0] + sets["pole"][1]), _Table(sets["antiresonance"][1]), lo, hi)

    def antiresonances(self, dps=30, lo=None, hi=None):
        """The antiresonance frequencies of x_k in [lo, hi] (certified), ascending."""
        return self.spectrum(dps, lo, hi).antiresonances

    def poles(self, dps=30, lo=None, hi=None):
        """The natural frequencies x_k shows (its resonances), ascending."""
        return self.spectrum(dps, lo, hi).poles

    def at(self, w):
        """x_k at the frequency w (rad/s, rational-like, read exactly), exact over QQ.

        Raises :class:`~antires_sym.errors.ResonanceError` at a pole.
        """
        from .errors import ResonanceError

        q = as_rational(w, "frequency w")
        x = flint.fmpq(int(q.numerator), int(q.denominator)) ** 2
        d = to_flint(self.denominator)(x)
        if d == 0:
            raise ResonanceError(f"w = {q} rad/s is a natural frequency x_{self.dof} shows: it resonates there")
        v = to_flint(self.numerator)(x) / d
        return QQ(int(v.p), int(v.q))

    def full(self):
        """(N_k, Delta): numerator and denominator *before* cancellation (monic Delta)."""
        return self.numerator * self.cancelled, self.denominator * self.cancelled

    def to_float(self):
        """Float ascending coefficients (numerator, denominator) in the variable (lambda; s when damped)."""
        import numpy as np

        return (np.array([float(c) for c in to_flint(self.numerator).coeffs()] or [0.0]),
                np.array([float(c) for c in to_flint(self.denominator).coeffs()]))

    # -- the result protocol (antires_sym.display) --

    @property
    def units(self):
        """The unit system of the structure (:class:`~antires_sym.units.Units`)."""
        return self.structure.units

    def coeffs(self, part="numerator", order="ascending"):
        """The exact coefficients (Fractions) of ``part`` (``"numerator"``, ``"denominator"``,
        ``"cancelled"``) in the variable, in ``order`` (``"ascending"``: ours, constant first;
        ``"descending"``: python-control's and SciPy's, leading first)."""
        from .display import coefficients

        if part not in ("numerator", "denominator", "cancelled"):
            raise InvalidValueError(f"part {part!r}: expected 'numerator', 'denominator' or 'cancelled'")
        return coefficients(getattr(self, part), order)

    def _summary(self):
        v = "s" if self.damped else "lambda"
        what = f"R[{self.dof}, {self.input}]" if self.input is not None else f"x_{self.dof}"
        return (f"{what}({v}) of {self.structure.name}: degree {self.numerator.degree()}/"
                f"{self.denominator.degree()}, {self.cancelled.degree()} cancelled")

    def _row(self):
        return {"dof": self.dof, "input": self.input, "label": self.structure.labels[self.dof - 1],
                "variable": "s" if self.damped else "λ = ω²", "numerator degree": self.numerator.degree(),
                "denominator degree": self.denominator.degree(), "cancelled degree": self.cancelled.degree(),
                "model": self.structure.name, "units": self.units.system}

    def _repr_latex_(self):
        """x_k = numerator / denominator, coefficients to six digits (the exact Polys are the attributes)."""
        from .response import _poly_latex

        v = self.variable
        num = _poly_latex(self.numerator, v) if not self.numerator.is_zero else "0"
        what = f"R_{{{self.dof},{self.input}}}" if self.input is not None else f"x_{{{self.dof}}}"
        extra = f" \\quad (\\text{{cancelled: degree {self.cancelled.degree()}}})" if self.cancelled.degree() else ""
        return f"${what}({latex_symbol(v)}) \\approx \\frac{{{num}}}{{{_poly_latex(self.denominator, v)}}}{extra}$"

    def to_dict(self):
        """JSON-ready: exact ascending coefficients of numerator, denominator and cancelled factor."""
        return {"dof": self.dof, "input": self.input, "variable": str(self.variable), "order": "ascending",
                "numerator": jsonable(self.coeffs("numerator")),
                "denominator": jsonable(self.coeffs("denominator")),
                "cancelled": jsonable(self.coeffs("cancelled")), "model": self.structure.name,
                "units": self.units.to_dict()}

    def plot(self, ax=None, *, lo=None, hi=None, **kwargs):
        """|x_k(w)| against w (:func:`antires_sym.plots.frequency_response`); returns the Axes."""
        from .plots import frequency_response

        return frequency_response(self.structure, self.dof, lo=lo, hi=hi, input=self.input, ax=ax, w=None,
                                  **kwargs)

    def to_control(self):
        """This response as a python-control ``TransferFunction`` in s (the ``control`` extra).

        The exact cancelled form: x_k(s) = numerator / denominator after the common factor c
        (``self.cancelled``, a pole-zero pair the load does not excite or DOF k does not see)
        was divided out exactly, so the transfer function has no near-cancelling pole and zero
        (undamped: lambda = w^2 = -s^2).  The float coefficients are descending, as python-control
        expects; the returned object's ``notes`` attribute says what cancelled.
        """
        from ._optional import require

        control = require("control", "control")

        def in_s(poly):
            asc = [float(c) for c in self.coeffs(poly)] or [0.0]
            if self.damped:
                out = asc
            else:  # lambda = -s^2: c_j lambda^j -> c_j (-1)^j s^(2j)
                out = [0.0] * (2 * len(asc) - 1)
                for j, c in enumerate(asc):
                    out[2 * j] = c * (-1) ** j
            return out[::-1]

        tf = control.tf(in_s("numerator"), in_s("denominator"))
        tf.notes = (f"exact cancellation of a common factor of degree {self.cancelled.degree()} in "
                    f"{'s' if self.damped else 'lambda = -s^2'}" if self.cancelled.degree() else "nothing cancelled")
        return tf



# -- damped: s = i w --------------------------------------------------------------------------------

def _even_part(q):
    """r with q(s) = r(s^2) when q is even (q(-s) = q(s)), else None."""
    c = q.coeffs()
    if any(c[i] != 0 for i in range(1, len(c), 2)):
        return None
    return flint.fmpq_poly(c[0::2])


def _in_w(p):
    """p(s) at s = i w: the (real, imaginary) parts as QQ polynomials in w (coefficients c_j i^j)."""
    c = p.coeffs()
    re = [c[j] * (-1) ** (j // 2) if j % 2 == 0 else 0 for j in range(len(c))]
    im = [c[j] * (-1) ** (j // 2) if j % 2 == 1 else 0 for j in range(len(c))]
    return from_flint(flint.fmpq_poly(re), w), from_flint(flint.fmpq_poly(im), w)


@dataclass(frozen=True, repr=False)
class DampedFrequencyResponse(FrequencyResponse):
    """x_k(w) of a damped structure: a rational function of w over QQ_I, cancelled exactly.

    The same attributes as :class:`FrequencyResponse`, with ``numerator``,
    ``denominator`` and ``cancelled`` polynomials in s = i w over QQ (real
    coefficients: det(K + s C + s^2 M) and e_k^T adj(K + s C + s^2 M) f);
    :attr:`numerator_w`, :attr:`denominator_w`, :attr:`cancelled_w` are the
    same in w over QQ_I, as pairs (real part, imaginary part) of QQ
    polynomials (the coefficient of w^j is c_j i^j: real for even j,
    imaginary for odd j).  Multiplicities are in w.
    """

    variable = s_

    @property
    def damped(self):
        return True

    @property
    def numerator_w(self):
        """The numerator in w: (real, imaginary) QQ polynomials."""
        return _in_w(to_flint(self.numerator))

    @property
    def denominator_w(self):
        return _in_w(to_flint(self.denominator))

    @property
    def cancelled_w(self):
        return _in_w(to_flint(self.cancelled))

    def _factor_roots(self, name, dps):
        """[(how, roots, e)] per irreducible factor q^e of a polynomial in s, decided exactly.

        ``how`` is ``"lambda"`` for q(s) = r(s^2) (roots of r(-lambda), lambda =
        w^2: real frequencies where lambda >= 0) and ``"s"`` otherwise (no root
        on the imaginary axis but s = 0: q irreducible and not even has no
        pair +-i w0, w0 > 0).
        """
        key = (name, dps)
        if key not in self._cache:
            out = []
            poly = getattr(self, name)
            if not poly.is_zero and poly.degree() > 0:
                for q, e in to_flint(poly).factor()[1]:
                    r = _even_part(q) if q.degree() > 1 else None
                    if q.degree() == 1 and q.coeffs()[0] == 0:  # s = 0: w = 0, lambda = 0
                        out.append(("lambda", isolate(flint.fmpq_poly([0, 1]), dps + _GUARD), e))
                    elif r is not None:
                        rl = flint.fmpq_poly([c * (-1) ** i for i, c in enumerate(r.coeffs())])
                        out.append(("lambda", isolate(rl, dps + _GUARD), e))
                    else:
                        out.append(("s", isolate(q, dps + _GUARD), e))
            self._cache[key] = out
        return self._cache[key]

    def _classify(self, name, kind, dps, lo, hi):
        """(real frequencies, complex frequencies w = -i s with Re w >= 0) of the roots of ``name``."""
        real, other = [], []
        label = "zero" if kind == "antiresonance" else kind
        prec = int((dps + _GUARD) * 3.33) + 64
        for how, roots, e in self._factor_roots(name, dps):
            for r in roots:
                r = replace(r, multiplicity=r.multiplicity * e)
                if how == "lambda" and _real_frequency(r):
                    if _in_range(r, lo, hi):
                        real.append(frequency(r, kind, dps))
                    continue
                if how == "lambda":  # s^2 = -lambda: both roots s, w = -i s
                    maps = [lambda e: (-e).sqrt() * flint.acb(0, -1), lambda e: -(-e).sqrt() * flint.acb(0, -1)]
                else:
                    maps = [lambda e: e * flint.acb(0, -1)]
                for w_of in maps:
                    with flint.ctx.workprec(prec):
                        wz = w_of(r.enclosure)
                    if wz.real < 0:  # Re w < 0: the mirror image -conj(w) is listed instead
                        continue
                    re = float(wz.real.mid())
                    if (lo is None or re >= float(lo)) and (hi is None or re <= float(hi)):
                        other.append(_complex_frequency(wz, r, label, dps, w_of))
        real.sort(key=lambda f: float(f.w_enclosure.mid()))
        other.sort(key=lambda f: (float(f.w_enclosure.real.mid()), float(f.w_enclosure.imag.mid())))
        return real, other

    def spectrum(self, dps=30, lo=None, hi=None):
        """As :meth:`FrequencyResponse.spectrum`; complex frequencies w = -i s with Re w >= 0."""
        lo, hi = _range(lo, hi)
        za, zo = self._classify("numerator", "antiresonance", dps, lo, hi)
        ca, co = self._classify("cancelled", "cancelled", dps, lo, hi)
        pa, po = self._classify("denominator", "pole", dps, lo, hi)
        return Spectrum(_Table(za), _Table(ca + co), _Table(pa + po), _Table(zo), lo, hi)

    def at(self, w_value):
        """x_k at the real frequency w (rational-like, exact), a QQ_I number."""
        from sympy import QQ_I

        from .errors import ResonanceError

        q = as_rational(w_value, "frequency w")
        def val(p):
            re, im = _in_w(to_flint(p))
            return QQ_I(re.eval(q), im.eval(q))
        d = val(self.denominator)
        if d == QQ_I.zero:
            raise ResonanceError(f"w = {q} rad/s is a pole of x_{self.dof}")
        return val(self.numerator) / d


def natural_frequencies(structure, dps=30, lo=None, hi=None):
    """The natural frequencies of an undamped structure as :class:`Frequency` objects, in [lo, hi] rad/s.

    The certified roots lambda >= 0 of det(K - lambda M) from
    :func:`antires_sym.methods.appendant.natural_frequencies` (massless DOF condensed
    exactly), with w and Hz correctly rounded to ``dps`` digits; rigid-body
    modes (lambda = 0) have ``rigid`` True.

    Examples
    --------
    >>> from antires_sym.models import helicopter
    >>> [str(f) for f in natural_frequencies(helicopter(), dps=6, hi=30)]
    ['0 rad/s  0 Hz (x2)  rigid-body mode', '25.3195 rad/s  4.02973 Hz', '30.0000 rad/s  4.77465 Hz']
    """
    from . import _args
    from .methods.appendant import natural_frequencies as certified

    _args.structure(structure)
    dps = _args.dps(dps)
    lo, hi = _range(lo, hi)
    return _Table(frequency(nf.lam, "pole", dps) for nf in certified(structure, dps=dps + _GUARD)
                  if _in_range(nf.lam, lo, hi))


# -- structures for the checks ---------------------------------------------------------------------

def grounded(structure, dof):
    """The structure with DOF ``dof`` fixed (its row and column removed): the constrained pencil.

    By Cramer's rule the driving-point receptance R[k, k] = det(Z with row and
    column k removed) / det(Z), so the driving-point antiresonances of DOF k
    are the natural frequencies of ``grounded(structure, k)`` (up to the pairs
    that cancel).  The DOF after k move down by one; the load keeps its other
    entries and the element table is dropped.

    Examples
    --------
    >>> from antires_sym.models import helicopter
    >>> grounded(helicopter(), 31).N
    43
    """
    from . import _args

    _args.structure(structure)
    k = _args.dof(structure, dof) - 1
    keep = [i for i in range(structure.N) if i != k]

    def cut(A):
        return None if A is None else A.extract(keep, keep)

    f = structure.f.extract(keep, [0])
    labels = tuple(structure.labels[i] for i in keep)
    return Structure(M=cut(structure.M), K=cut(structure.K), f=f, C=cut(structure.C), labels=labels,
                     name=f"{structure.name} with DOF {dof} grounded", units=structure.units)

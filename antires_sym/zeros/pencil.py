"""The integer pencil of a structure, and the choice of the exact route that expands its determinants.

Delta = det(Z) and N_k = e_k^T adj(Z) f (paper Eqs. 2-4 with the frequency as
the unknown, :mod:`antires_sym.zeros` Eq. Z1) are determinants of the pencil
Z = K - lambda M (undamped) or K + s C + s^2 M (damped, s = i w).  Scaled by
L, the lcm of the denominators of K, M, C, the pencil has integer entries;
:class:`_Pencil` holds it and hands the work to one of three routes, one
module each:

- :mod:`.dense`: integer determinants at rank M + 1 points, Newton interpolation;
- :mod:`.banded`: one fraction-free elimination over ZZ[lambda] inside the band;
- :mod:`.charpoly`: the characteristic polynomial of M^-1 K (undamped, M invertible).

Results are memoized per load column, so Delta is computed once for every DOF
of one pencil.
"""

from math import lcm

import flint

from ..engines.banded import _ordering
from ..errors import InputError

_BYTES_PER_DIGIT = 0.4152
"""log2(10) / 8: bytes per decimal digit of an integer."""

_BANDED_MIN_N = 24
"""From this size a narrow-band pencil is eliminated over ZZ[lambda] instead of interpolated."""

METHODS = ("banded", "dense", "charpoly")
"""The exact routes, by name (``response(..., method=...)``)."""


def _sparse(A):
    """The nonzero entries of a DomainMatrix as ``{i: {j: a_ij}}`` (O(nnz) for a sparse one)."""
    rep = A.rep
    return rep if isinstance(rep, dict) else A.to_sparse().rep


def _integer_rows(A, scale, N):
    """The rows of ``scale A`` as N dicts ``{j: int}`` of their nonzero entries."""
    S = _sparse(A)
    return [{j: int(v * scale) for j, v in S[i].items() if v} if i in S else {} for i in range(N)]


def _denominators(A):
    out = 1
    for row in _sparse(A).values():
        for v in row.values():
            out = lcm(out, int(v.denominator))
    return out


def _dense(rows, N):
    """An fmpz_mat from sparse integer rows."""
    if not N:
        return flint.fmpz_mat(0, 0)
    A = flint.fmpz_mat(N, N)
    for i, r in enumerate(rows):
        for j, v in r.items():
            A[i, j] = v
    return A


class _Pencil:
    """The integer pencil L K, L M (L C) of a structure, and its three exact routes.

    *Banded* (the band of K, M, C, after reverse Cuthill-McKee, is narrow):
    one fraction-free elimination of [L Z(lambda) | f] over ZZ[lambda]
    (:func:`antires_sym.engines.banded.eliminate` with polynomial entries) gives
    det(L Z) and y = adj(L Z) f, every DOF's numerator at once, in
    O(N b^2) polynomial operations.  *Dense*: determinants at ``degree`` + 1
    integer points and interpolation (module docstring).  *Charpoly*
    (undamped, M invertible): det(M) (-1)^N charpoly(M^-1 (K + f e_k^T)),
    :func:`.charpoly.charpoly`, one DOF at a time, or every DOF's numerator at once
    (:func:`.charpoly.adjugate_column`), as :meth:`_charpoly_plan` finds cheaper.
    Default: banded when the band is narrow (N >= 24),
    else charpoly when it applies, else dense.  Results are memoized per
    load column, so Delta is computed once for every DOF of one pencil.
    """

    def __init__(self, structure, *, method=None):
        self.structure = structure
        self.damped = structure.damped
        mats = [structure.K, structure.M] + ([structure.C] if self.damped else [])
        L = 1
        for A in mats:
            L = lcm(L, _denominators(A))
        self.L = L
        N = structure.N
        # sparse integer rows (O(nnz): a large banded model never makes an N x N list); the dense
        # fmpz_mat of K, M, C only for the routes that need them (dense, charpoly, ``at``)
        self.rows = [_integer_rows(A, L, N) for A in mats]
        pattern = [dict.fromkeys(sorted({j for A in self.rows for j in A[i]}), 1) for i in range(N)]
        self.order, bands = _ordering(pattern)
        self.lower = bands[0]
        if method not in (None,) + METHODS:
            raise InputError(f"unknown method {method!r}: 'banded', 'dense' or 'charpoly'")
        self._ints = {}
        narrow = N >= _BANDED_MIN_N and sum(bands) + 1 <= N // 4
        if method == "banded" or (method is None and narrow):
            # rank M <= its nonzero rows: the degree bound of the estimate, without an O(N^3) rank
            rank_M = sum(1 for r in self.rows[1] if r)
            invertible = None
        else:
            rank_M = self.M.rank()
            invertible = not self.damped and N > 0 and rank_M == N
        if method is None:
            method = "banded" if narrow else "charpoly" if invertible else "dense"
        if method == "charpoly" and not invertible:
            raise InputError(f"method 'charpoly' needs an undamped structure with an invertible M; {structure.name} "
                             f"is {'damped' if self.damped else f'of rank M = {rank_M} < N = {N}'} "
                             "(use 'dense' or 'banded')")
        self.method = method
        self._X = None  # M^-1 K, the charpoly route's matrix
        self._modular = {}  # prime -> (+-det M, M, M^-1 K) modulo it, or None (charpoly.charpoly)
        # deg det(K + s C + s^2 M) <= 2 m + c over the m columns taken from M (m <= rank M) and the
        # c from C (m + c <= N): at most N + rank M.  Undamped (in lambda): rank M.
        self.degree = N + rank_M if self.damped else rank_M
        d = self.degree
        self.points = [flint.fmpz(t) for t in range(-(d // 2), d - d // 2 + 1)]
        self._Delta = None
        self._solved = {}
        self._delta_factors = None
        self._H = None
        self._expected = {}  # load column -> how many DOF a caller will ask (responses)
        self._lemma = {}  # load column -> numerators computed one DOF at a time so far (charpoly route)
        self.root_cache = {}  # the roots of each irreducible factor at each dps (roots.isolate_factors' cache)
        self.frequency_cache = {}  # the certified frequency of each root at each dps (frequency_response)

    def _int(self, k):
        if k not in self._ints:
            self._ints[k] = _dense(self.rows[k], self.structure.N)
        return self._ints[k]

    K = property(lambda self: self._int(0), doc="L K as an fmpz_mat (built on first use).")
    M = property(lambda self: self._int(1), doc="L M as an fmpz_mat (built on first use).")
    C = property(lambda self: self._int(2) if self.damped else None, doc="L C as an fmpz_mat, or None.")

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
        s (b the lower half-bandwidth); charpoly, :func:`.charpoly.costs` per
        characteristic polynomial and for the adjugate's expansion.  Memory: the
        banded route keeps every DOF's numerator,
        N (d + 1) H digits; the dense one two polynomials; the charpoly one also
        M^-1 K, at most N^2 H digits.
        """
        from .. import work

        N, d = self.structure.N, self.degree
        H = self._digits()
        route = self.method
        if self.method == "banded":
            todo = tuple(column) not in self._solved
            seconds = 1.4e-8 * N**2.5 * H * (self.lower + 1) / 4 * (d + 1) / (N + 1) if todo else 0.0
            mb = N * (d + 1) * H * _BYTES_PER_DIGIT / 1e6 if todo else 0.0
        elif self.method == "charpoly":
            from .charpoly import costs

            one, expansion = costs(N, H)
            plan = self._charpoly_plan(tuple(column))
            route = {"solved": "charpoly", "expansion": "charpoly, every DOF's numerator by the adjugate's "
                     "expansion", "lemma": "charpoly, the numerator by the determinant lemma"}[plan]
            seconds = (self._Delta is None) * one + {"solved": 0.0, "expansion": expansion, "lemma": one}[plan]
            mb = (2 * (d + 1) + N * N * (1 + (plan == "expansion"))) * H * _BYTES_PER_DIGIT / 1e6
        else:
            sweeps = (self._Delta is None) + 1
            seconds = sweeps * 9e-9 * N**1.6 * (d + 1) * H
            mb = 2 * (d + 1) * H * _BYTES_PER_DIGIT / 1e6
        what = "s = i w" if self.damped else "lambda = w^2"
        return work.Estimate(f"exact zeros of {self.structure.name} ({route}, N = {N}, in {what})",
                             seconds, mb, f"degree <= {d}, coefficients of up to about {H:.0f} digits")

    def _digits(self):
        """H of the time models: the digits of Hadamard's bound (at least 1), computed once."""
        if self._H is None:
            self._H = max(1.0, self._hadamard_digits())
        return self._H

    def expect(self, column, count):
        """Say that ``count`` DOF's numerators for the load ``column`` will be asked (a route may do them at once)."""
        self._expected[tuple(column)] = max(count, self._expected.get(tuple(column), 0))

    def _charpoly_plan(self, column):
        """How the charpoly route gets the next numerator for ``column``: ``"solved"`` (every DOF's is
        known), ``"expansion"`` (every DOF's at once, :func:`.charpoly.adjugate_column`) or ``"lemma"``
        (this DOF's, :func:`.charpoly.charpoly`).

        The expansion costs a few characteristic polynomials (:func:`.charpoly.costs`; 3.4 at N = 44):
        it is taken when the DOF announced (:meth:`expect`) would cost more one at a time, and, when
        DOF come one call at a time, once the lemma has spent as much as the expansion would cost
        (never more than twice the better choice).
        """
        if column in self._solved:
            return "solved"
        from .charpoly import costs

        one, expansion = costs(self.structure.N, self._digits())
        count = max(self._expected.get(column, 1), self._lemma.get(column, 0) + 1)
        return "expansion" if expansion <= count * one else "lemma"

    def _hadamard_digits(self):
        """log10 of prod_i (||K_i|| + ||C_i|| + ||M_i||) over the integer rows, plus the points' powers (d/2)^d."""
        import math

        total = 0.0
        for i in range(self.structure.N):
            norm = sum(math.sqrt(sum(float(v) ** 2 for v in A[i].values())) for A in self.rows)
            if norm:
                total += math.log10(norm)
        return total + self.degree * math.log10(max(2, self.degree))

    def delta(self, progress=None):
        """det of the integer pencil as an exact polynomial (L^N Delta; its sign is the route's)."""
        if self._Delta is None:
            if self.method == "charpoly":
                from .charpoly import charpoly

                self._Delta = charpoly(self)
            elif self.method == "banded":
                from .banded import eliminate

                eliminate(self, (0,) * self.structure.N, progress)
            else:
                from .dense import determinant

                self._Delta = determinant(self, progress)
        return self._Delta

    def delta_factors(self, divisor):
        """The factorization [(q, e), ...] of ``divisor`` (an fmpq_poly dividing Delta) from Delta's, or None.

        Delta is factored once over QQ (monic irreducible q); a divisor of it, such as the cancelled
        factor c = gcd(N_k, Delta) or Delta / c of every response of this pencil, is a product of
        those q, found by exact division.  None when ``divisor`` does not divide Delta.
        """
        if self._delta_factors is None:
            self._delta_factors = [(q / q.leading_coefficient(), e) for q, e in self.delta().factor()[1]]
        rest, out = divisor / divisor.leading_coefficient(), []
        for q, e in self._delta_factors:
            j = 0
            while j < e and rest.degree() >= q.degree():
                quotient, remainder = divmod(rest, q)
                if remainder != 0:
                    break
                rest, j = quotient, j + 1
            if j:
                out.append((q, j))
        return out if rest.degree() == 0 else None

    def numerator(self, column, k, progress=None):
        """e_k^T adj(A) column as an exact polynomial (A the integer pencil; column: N integers, k 0-based).

        The sign is that of :meth:`delta`: their ratio is (A^-1 column)_k.
        """
        if self.method == "banded":
            from .banded import eliminate

            return eliminate(self, tuple(column), progress)[k]
        if self.method == "charpoly":
            from .charpoly import adjugate_column, charpoly

            column = tuple(column)
            plan = self._charpoly_plan(column)
            if plan == "expansion":
                self._solved[column] = adjugate_column(self, column)
                if progress is not None:
                    progress.update(1.0)
            if plan != "lemma":
                return self._solved[column][k]
            self._lemma[column] = self._lemma.get(column, 0) + 1  # two characteristic polynomials (one with Delta)
            bordered = charpoly(self, column, k)
            if progress is not None:
                progress.update(0.5 if self._Delta is None else 1.0)
            out = bordered - self.delta()
            if progress is not None:
                progress.update(1.0)
            return out
        from .dense import numerator

        return numerator(self, column, k, progress)


class _Scaled:
    """A progress that reports ``start + factor * fraction`` (banded.eliminate reports 0 .. 0.55)."""

    def __init__(self, progress, factor, start=0.0):
        self.progress, self.factor, self.start = progress, factor, start

    def update(self, fraction):
        if self.progress is not None:
            self.progress.update(min(1.0, self.start + fraction * self.factor))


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

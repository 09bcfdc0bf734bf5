"""The modal data, exactly: input numbers as rationals, w_r = sqrt(lambda_r), residual matrices, the truncation.

The numbers of :class:`~antires_sym.hosts.modal.ModalModel` (package docstring, Eq. M1): every input number
becomes an exact rational, w_r is exact when lambda_r is a rational square (else :data:`SQRT_DIGITS` digits),
and a residual term is a :class:`_Matrix` whose exact entries are taken on demand.
"""

import math
from dataclasses import dataclass

import mpmath
from sympy import QQ, QQ_I
from sympy.polys.matrices import DomainMatrix

from ...errors import InputError, InvalidValueError, NotSupportedError
from ...rational import as_rational

SQRT_DIGITS = 40
"""Significant digits of sqrt(lambda_r) in the damped term 2 zeta_r w_r when lambda_r is not a rational square."""

_GAUSS = type(QQ_I(0, 1))


def _exact(v, digits, where):
    """An input number as an exact rational: floats by their binary value (or rounded to ``digits``)."""
    import numpy as np

    from ...io.matrices import float_to_rational

    if isinstance(v, (float, np.floating)):
        return float_to_rational(float(v), digits, where)
    if isinstance(v, np.integer):
        return QQ(int(v))
    if isinstance(v, np.str_):
        v = str(v)
    return as_rational(v, where)


def _sqrt(q):
    """sqrt(q) exactly when q is a rational square, else correctly rounded to SQRT_DIGITS digits (exact text)."""
    p, d = int(q.numerator), int(q.denominator)
    rp, rd = math.isqrt(p), math.isqrt(d)
    if rp * rp == p and rd * rd == d:
        return QQ(rp, rd), True
    with mpmath.workdps(SQRT_DIGITS + 10):
        r = mpmath.sqrt(mpmath.mpf(p) / d)
        return as_rational(mpmath.nstr(r, SQRT_DIGITS, min_fixed=-math.inf, max_fixed=math.inf)), False


class _Matrix:
    """A square matrix over the model's DOF, exact entries on demand: dense float array, sparse, or a vector
    (the diagonal).  ``inverse``: the entries are those of the exact inverse (a residual stiffness/mass)."""

    def __init__(self, A, n, digits, where, inverse=False, local=None):
        import numpy as np

        self.local = local  # {model DOF (0-based): row of A} when A is over some DOF only

        sp = None
        try:
            import scipy.sparse as sp
        except ImportError:  # scipy is a dependency; a sparse input cannot exist without it
            pass
        self.where, self.digits, self.n = where, digits, n
        self.diagonal = False
        if sp is not None and sp.issparse(A):
            A = sp.csr_matrix(A)
            if A.shape != (n, n):
                raise InputError(f"{where} has shape {A.shape}, expected ({n}, {n}) (one row and column per DOF)")
            self.A = A
            self.kind = "sparse"
        else:
            A = np.asarray(A) if not isinstance(A, (list, tuple)) or not A or isinstance(A[0], (list, tuple)) \
                else np.asarray(A, dtype=object)
            if A.ndim == 1:
                if A.shape[0] != n:
                    raise InputError(f"{where} has {A.shape[0]} entries, expected {n} (one per DOF: the diagonal)")
                self.diagonal = True
            elif A.shape != (n, n):
                raise InputError(f"{where} has shape {A.shape}, expected ({n}, {n}) or ({n},)")
            self.A = A
            self.kind = "dense"
        if A.dtype.kind in "fc" and not np.all(np.isfinite(A.data if self.kind == "sparse" else A)):
            raise InvalidValueError(f"{where} has a NaN or infinite entry")
        if A.dtype.kind == "c":
            raise InputError(f"{where} is complex: residual terms are real")
        self.inverse = inverse
        self._cache = {}
        self._inv = None
        if not self.diagonal and self.kind == "dense" and A.dtype != object and not np.array_equal(A, A.T):
            raise InputError(f"{where} is not symmetric")

    def check_semidefinite(self, name, kind):
        """Refuse the matrix when it has a negative eigenvalue (beyond the rounding of floats, as M and K
        of a model file: :func:`antires_sym.io.matrices.check_physical`); a vector, a negative entry."""
        import numpy as np

        from ...io.matrices import _check_semidefinite

        if self.diagonal:
            for i in range(self.n):
                v = self._value(i, i)
                if v < 0:
                    raise InvalidValueError(f"{self.where}[{i}] = {float(v):.6g} < 0: a {kind} is positive "
                                            "semidefinite (the upper residual of the modes left out)")
            return
        if self.kind == "sparse":
            A = self.A.tocoo()
            pairs = zip(A.row.tolist(), A.col.tolist(), A.data.tolist())
        elif self.A.dtype.kind not in "fiub":  # exact input (texts, fractions): the exact entries
            pairs = ((i, j, self._value(i, j)) for i in range(self.n) for j in range(self.n))
        else:
            pairs = ((int(i), int(j), self.A[i, j]) for i, j in zip(*np.nonzero(self.A)))
        rows = {}
        for i, j, v in pairs:
            rows.setdefault(i, {})[j] = float(v)
        _check_semidefinite(rows, self.n, name, self.where, kind)

    def _value(self, i, j):
        if self.diagonal:
            return _exact(self.A[i], self.digits, f"{self.where}[{i}]") if i == j else QQ(0)
        v = self.A[i, j]
        return _exact(v, self.digits, f"{self.where}[{i}, {j}]")

    def entry(self, i, j):
        """Exact entry (0-based model DOF) of the matrix, or of its inverse when ``inverse``."""
        if self.local is not None:
            if i not in self.local or j not in self.local:
                return QQ(0)
            i, j = self.local[i], self.local[j]
        key = (min(i, j), max(i, j))
        if key in self._cache:
            return self._cache[key]
        if not self.inverse:
            v = self._value(i, j)
        elif self.diagonal:
            d = self._value(i, i)
            if i != j:
                v = QQ(0)
            elif d <= 0:
                raise InvalidValueError(f"{self.where}[{i}] = {d}: a residual stiffness or mass is positive")
            else:
                v = 1 / d
        else:
            v = self._inverse()[i][j]
        self._cache[key] = v
        return v

    def _inverse(self):
        if self._inv is None:
            if self.n > 2000:
                raise NotSupportedError(f"{self.where}: the exact inverse of a {self.n} x {self.n} residual matrix "
                                        "is not taken; give the residual as a flexibility matrix (its inverse) or "
                                        "per DOF (a vector)")
            rows = [[self._value(i, j) for j in range(self.n)] for i in range(self.n)]
            A = DomainMatrix(rows, (self.n, self.n), QQ)
            try:
                self._inv = A.inv().to_list()
            except Exception as exc:  # DMNonInvertibleMatrixError
                raise InputError(f"{self.where} is singular: its inverse (a residual flexibility) does not "
                                 f"exist ({type(exc).__name__})") from None
        return self._inv


@dataclass(frozen=True)
class Truncation:
    """Where the kept modes stop, against the design frequency.

    ``w_max`` (rad/s) is the highest natural frequency kept, ``ratio`` = w /
    w_max; ``residual`` names the residual term used ("none", "residual
    flexibility", "residual stiffness and mass").
    """

    modes: int
    w_min: object
    w_max: object
    w: object
    residual: str

    @property
    def ratio(self):
        with mpmath.workdps(20):
            return mpmath.mpf(int(self.w.numerator)) / int(self.w.denominator) / self.w_max

    def text(self):
        above = "" if self.ratio < 1 else " (w is ABOVE the highest mode kept: the modes left out dominate)"
        return (f"{self.modes} modes kept, {mpmath.nstr(self.w_min, 6)} .. {mpmath.nstr(self.w_max, 6)} rad/s; "
                f"w = {mpmath.nstr(self.ratio, 3)} x the highest ({mpmath.nstr(self.w_max / (2 * mpmath.pi), 6)} "
                f"Hz){above}; residual: {self.residual}")

    def to_dict(self):
        return {"modes": self.modes, "w_min": mpmath.nstr(self.w_min, 10), "w_max": mpmath.nstr(self.w_max, 10),
                "w_over_w_max": mpmath.nstr(self.ratio, 6), "residual": self.residual}

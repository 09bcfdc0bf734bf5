"""Impedance Z(w) = -w^2 M + i w C + K and receptance solves (paper Eqs. 2-4).

Exact: Z over QQ (undamped) or over the Gaussian rationals QQ_I (damped), as a
SymPy DomainMatrix; with python-flint the QQ solves run in C (``fmpq_mat``).
Only the receptance columns a method needs are computed -- R f and R[:, m], one
elimination for the n + 1 right-hand sides -- unless the full inverse is asked
for.  Float: the same in complex128/float64 with NumPy/SciPy.

A singular Z (the structure resonates at w) raises :class:`ResonanceError`.
"""

import warnings

from sympy import QQ, QQ_I
from sympy.external.gmpy import GROUND_TYPES
from sympy.polys.matrices import DomainMatrix
from sympy.polys.matrices._dfm import DFM
from sympy.polys.matrices.exceptions import DMNonInvertibleMatrixError

from . import work
from .engines import banded
from .errors import InputError, ResonanceError
from .rational import as_rational

__all__ = [
    "impedance",
    "solve",
    "ColumnCache",
    "Receptance",
    "receptance_matrix",
    "impedance_float",
    "receptance_columns_float",
]


def impedance(structure, w):
    """Exact impedance Z(w) of ``structure`` (Eq. 3).

    Over QQ when the structure is undamped, over QQ_I (a + b i, a, b rational)
    when it has a damping matrix.

    Examples
    --------
    >>> from antires_sym.models import helicopter
    >>> Z = impedance(helicopter(), 60)
    >>> Z.shape, Z.domain
    ((44, 44), QQ)
    """
    if not all(hasattr(structure, a) for a in ("K", "M", "damped")):
        from . import _args

        _args.structure(structure)  # a named error that names the argument (a Structure is expected)
    w = as_rational(w, "excitation frequency w", positive=True)
    Z = structure.K - structure.M * (w * w)
    if structure.damped:
        Z = Z.convert_to(QQ_I) + structure.C.convert_to(QQ_I) * QQ_I(0, w)
    return Z


SOLVERS = ("auto", "dense", "banded")
"""The exact solvers of :func:`solve`: ``auto`` picks banded for a large narrow band (banded.use_banded)."""


def solve(Z, B, *, what="Z(w)", method="auto", max_megabytes=None, report=None):
    """Solve Z X = B exactly (DomainMatrix in, DomainMatrix out).

    A large Z (N >= :data:`~antires_sym.engines.banded.BANDED_MIN_N`) is estimated
    first (:func:`antires_sym.engines.banded.check`: refused above the limits in
    force, reported when long, see :mod:`antires_sym.work`), and the banded
    solver reports its progress.

    Parameters
    ----------
    method : {"auto", "dense", "banded"}
        ``banded`` (fraction-free elimination in the band, QQ only) or
        ``dense`` (flint's ``fmpq_mat.solve``, or SymPy over QQ_I); ``auto``
        takes banded for a large narrow band.
    max_megabytes : float, optional
        A size limit for this solve instead of the one in force.
    report : callable, optional
        Called with the :class:`~antires_sym.engines.banded.WorkEstimate` before a
        large solve starts.

    Raises
    ------
    ResonanceError
        When Z is singular; ``what`` names the matrix in the message.
    """
    if method not in SOLVERS:
        raise InputError(f"unknown exact solver {method!r}; choose one of {', '.join(SOLVERS)}")
    exact_qq = Z.domain == QQ and B.domain == QQ
    if method == "banded" and not exact_qq:
        raise InputError(f"the banded solver works over QQ; {what} is over {Z.domain} (use dense or auto)")
    est = None
    if Z.shape[0] >= banded.BANDED_MIN_N:
        est = banded.check(Z, B.shape[1], max_megabytes, what=what,
                           method=None if method == "auto" else method)
        if report is not None:
            report(est)
        if method == "auto":
            method = est.method
    elif method == "auto":
        method = "dense"
    if method == "banded":  # large and banded: O(N b (b + m)), see banded.py
        with work.Progress(est or banded.estimate(Z, B.shape[1]).with_method("banded")) as progress:
            return banded.solve_banded(Z, B, what=what, progress=progress)
    if exact_qq and GROUND_TYPES == "flint":
        try:
            X = Z.to_dfm().rep.solve(B.to_dfm().rep)
        except ZeroDivisionError:
            raise ResonanceError(f"{what} is singular: the structure resonates there") from None
        return DomainMatrix.from_rep(DFM(X, (X.nrows(), X.ncols()), QQ))
    K = Z.domain.unify(B.domain)
    try:
        # dense both: SymPy 1.14's lu_solve fails (KeyError) on a sparse right-hand
        # side such as the identity columns of Receptance.prepare over QQ_I
        return Z.convert_to(K).to_dense().lu_solve(B.convert_to(K).to_dense())
    except DMNonInvertibleMatrixError:
        raise ResonanceError(f"{what} is singular: the structure resonates there") from None


class ColumnCache:
    """R f and R[:, dofs] solved on demand and kept: the protocol of the receptance objects.

    Subclasses hold ``structure``, ``_x0 = None``, ``_cols = {}`` and give the
    representation: ``_rhs(with_f, idx)`` (the right-hand sides: f first when
    asked, then the unit columns of the 0-based ``idx``), ``_solve(B)``,
    ``_split(X)`` (its columns as a list) and ``_stack(cols)``.
    """

    def prepare(self, dofs):
        """Solve for R f and the missing columns of ``dofs`` (1-based) in one solve."""
        missing = [d for d in dict.fromkeys(dofs) if d not in self._cols]
        idx = [self.structure.dof_index(d) for d in missing]
        with_f = self._x0 is None
        if not idx and not with_f:
            return
        cols = self._split(self._solve(self._rhs(with_f, idx)))
        if with_f:
            self._x0 = cols.pop(0)
        for d, col in zip(missing, cols, strict=True):
            self._cols[d] = col

    def response(self):
        """x0 = R f, the response of the unmodified structure."""
        if self._x0 is None:
            self.prepare([])
        return self._x0

    def columns(self, dofs):
        """R[:, dofs] (N x len(dofs)); ``dofs`` are 1-based."""
        dofs = list(dofs)
        self.prepare(dofs)
        return self._stack([self._cols[d] for d in dofs])


class Receptance(ColumnCache):
    """Receptance columns of one structure at one frequency, computed on demand.

    The host of Methods 1-3 is solved here once: ``response()`` is R f and
    ``columns(dofs)`` is R[:, dofs]; columns already computed are reused, so
    changing a modification or an appendant never solves Z again for them.

    Parameters
    ----------
    structure : Structure
    w : rational-like
        Excitation frequency, rad/s.
    max_megabytes : float, optional
        Refuse (:class:`~antires_sym.errors.WorkLimitError`) an exact solve of a
        large Z (N >= :data:`~antires_sym.engines.banded.BANDED_MIN_N`) whose result is
        estimated above this size; default :data:`~antires_sym.engines.banded.DEFAULT_MAX_MEGABYTES`.
    report : callable, optional
        Called with a one-line :class:`~antires_sym.engines.banded.WorkEstimate`
        description before each large exact solve starts.
    method : {"auto", "dense", "banded"}
        The exact solver (:func:`solve`).
    """

    def __init__(self, structure, w, *, max_megabytes=None, report=None, method="auto"):
        if method not in SOLVERS:
            raise InputError(f"unknown exact solver {method!r}; choose one of {', '.join(SOLVERS)}")
        self.structure = structure
        self.method = method
        self.w = as_rational(w, "excitation frequency w", positive=True)
        self.Z = impedance(structure, self.w)
        self._cols = {}
        self._x0 = None
        self.solves = 0  # right-hand sides solved so far, for benchmarks and tests
        self.max_megabytes = work.as_limit(max_megabytes, "max_megabytes")  # refused now, not at a large solve
        self.report = report
        self.estimate = None  # the WorkEstimate of the last large solve

    def _what(self):
        return f"Z(w) of {self.structure.name} at w={self.w} rad/s"

    @property
    def engine(self):
        """The solver of its exact solves, ``"dense"`` or ``"banded"`` (known before the first)."""
        if self.method != "auto":
            return self.method
        if self.estimate is not None:
            return self.estimate.method
        if self.structure.N < banded.BANDED_MIN_N or self.Z.domain != QQ:
            return "dense"
        return "banded" if banded.use_banded(self.Z) else "dense"

    def _solve(self, B):
        def report(estimate):
            self.estimate = estimate
            if self.report is not None:
                self.report(estimate.describe())

        X = solve(self.Z, B, what=self._what(), method=self.method, max_megabytes=self.max_megabytes,
                  report=report)
        self.solves += B.shape[1]
        return X

    def _rhs(self, with_f, idx):
        N, K = self.structure.N, self.Z.domain
        parts = ([self.structure.f.convert_to(K)] if with_f else []) + \
            ([DomainMatrix.eye(N, K).extract(list(range(N)), idx)] if idx else [])
        return parts[0] if len(parts) == 1 else parts[0].hstack(*parts[1:])

    def _split(self, X):
        X, rows = X.to_dense(), list(range(self.structure.N))
        return [X.extract(rows, [c]) for c in range(X.shape[1])]

    def _stack(self, cols):
        if not cols:
            return DomainMatrix.zeros((self.structure.N, 0), self.Z.domain)
        return cols[0].hstack(*cols[1:]) if len(cols) > 1 else cols[0]


def receptance_matrix(structure, w):
    """The full receptance R = Z^-1, exact (only when it is really wanted)."""
    Rc = Receptance(structure, w)
    return Rc._solve(DomainMatrix.eye(structure.N, Rc.Z.domain))


def impedance_float(structure, w):
    """Z(w) in float64 (undamped) or complex128 (damped)."""
    import numpy as np
    w = float(as_rational(w, "excitation frequency w", positive=True))
    K = np.array(structure.K.to_Matrix(), dtype=float)
    M = np.array(structure.M.to_Matrix(), dtype=float)
    Z = K - w * w * M
    if structure.damped:
        Z = Z + 1j * w * np.array(structure.C.to_Matrix(), dtype=float)
    return Z


def receptance_columns_float(structure, w, dofs):
    """Float (R f, R[:, dofs]) from one LU factorization of Z(w)."""
    import numpy as np
    import scipy.linalg  # lazily: `import antires_sym` stays cheap (SciPy costs ~0.3 s)

    Z = impedance_float(structure, w)
    idx = [structure.dof_index(d) for d in dofs]
    B = np.zeros((structure.N, 1 + len(idx)), dtype=Z.dtype)
    B[:, 0] = np.array(structure.f.to_Matrix(), dtype=float)[:, 0]
    for c, i in enumerate(idx):
        B[i, 1 + c] = 1
    with warnings.catch_warnings():
        warnings.simplefilter("error", scipy.linalg.LinAlgWarning)
        try:
            lu, piv = scipy.linalg.lu_factor(Z, check_finite=True)
        except scipy.linalg.LinAlgWarning:
            lu = None
    if lu is None or np.any(np.diag(lu) == 0):
        raise ResonanceError(f"Z(w) of {structure.name} is singular at w={w} rad/s (float LU)")
    X = scipy.linalg.lu_solve((lu, piv), B)
    return X[:, 0], X[:, 1:]

"""Modal models as the host of Methods 2 and 3: design on the modes of a large FE model or a modal test.

A finite-element model of 10^4-10^6 DOF, or a modal test, reaches the
designer as its modes: eigenvalues lambda_r = w_r^2 (rad^2/s^2), shapes phi_r
(mass-normalised, phi_r^T M phi_r = 1) at the DOF of interest, perhaps modal
damping ratios zeta_r.  The receptance they define is

    R(w) = sum_r phi_r phi_r^T / (w_r^2 - w^2 + 2 i zeta_r w_r w) + R_res(w),      (M1)

the modal superposition of the paper's R = Z^-1 (Eqs. 2-4: with every mode,
Phi^T M Phi = I and Phi^T K Phi = Lambda give Z^-1 = Phi (Lambda - w^2 I)^-1
Phi^T exactly), plus an optional residual for the modes left out:

- a residual flexibility F (the *upper residual* of the modes above the
  band, constant in w): R_res = F;
- or a residual stiffness and mass pair K_R, M_R (ME'scope's upper and lower
  residuals): R_res = K_R^-1 - M_R^-1 / w^2 (per DOF when given as vectors,
  the inverse matrices when given as matrices).

Methods 2 and 3 need of the host only R f and the receptance columns of the
boundary DOF (paper Eqs. 24-25, 38), so :class:`ModalReceptance` is the host
protocol of :func:`antires_sym.methods.appendant.is_host` over the modes: it computes
(M1) *only at the DOF the design touches* (its boundary, its target DOF and
the load), exactly, and ``couple`` (Method 2), ``Design``/``design_appendant``
(Method 3), :func:`antires_sym.multi.solve` and :func:`antires_sym.search.search`
run on it unchanged.  It is a :class:`~antires_sym.hosts.measured.MeasuredReceptance`
whose entries are synthesised from the modes on demand instead of read from a
file, so every command that takes ``--frf`` takes ``--modes`` as well.

Exactness, stated honestly
--------------------------
Every input number is an exact rational: decimal text read exactly, a binary
double converted exactly (or rounded to ``digits`` significant digits first,
as :func:`antires_sym.io.float_to_rational` does for every reader of the
package).  (M1) is then evaluated exactly over QQ (undamped) or the Gaussian
rationals (damped), so a design is *exact for the modal model as given*:

- with every mode of a model kept (and no residual), R is exactly the model's
  Z^-1, and a design equals the one on the full M, K model, ``==`` (tests);
- with modes left out, the design is exact for the truncated model (M1).
  :meth:`ModalReceptance.summary` states the truncation: the highest mode kept
  against w, and whether a residual was used;
  :meth:`ModalReceptance.data_sensitivity` gives the first-order effect of a
  relative error in the modal data (eigenvalues, shapes, damping, residual)
  and the change of the design when the residual term is left out.
- The damped term 2 zeta_r w_r needs w_r = sqrt(lambda_r): it is exact when
  lambda_r is the square of a rational, else sqrt(lambda_r) is taken
  correctly rounded to :data:`SQRT_DIGITS` significant digits (stated in the
  summary).

What it will not do
-------------------
Method 1 scales elements of the model's element table, which a modal model
no longer has: a Method 1 group is refused by name; a point mass, a spring
or an absorber (appendants) at the DOF is the modal-model way to change it.
A beam appendant needs the distance between its end nodes (``length=``).

Examples
--------
A two-DOF model with rational modes: every mode kept, the modal host gives
the same exact receptances as the model's M and K.

>>> from antires_sym.methods.appendant import absorber, couple
>>> from antires_sym.impedance import Receptance
>>> model = ModalModel([100, 400], [["1/2", "1/3"], ["1/2", "-1/3"]])
>>> s = model.to_structure({"2": 1})                    # M = Phi^-T Phi^-1, K = Phi^-T Lambda Phi^-1
>>> host = model.host(60, {"2": 1})
>>> couple(host, [absorber(2, 3600, 1)]).x == couple(Receptance(s, 60), [absorber(2, 3600, 1)]).x
True
>>> host.columns([1]).to_list() == Receptance(s, 60).columns([1]).to_list()
True
"""

import math
from collections.abc import Mapping
from dataclasses import dataclass

import mpmath
from sympy import QQ, QQ_I
from sympy.polys.matrices import DomainMatrix

from ..errors import InputError, InvalidValueError, NotSupportedError, ResonanceError, UnknownDOFError
from ..rational import as_rational
from ..search.evaluate import _BatchHost
from .measured import (
    DataSensitivity,
    MeasuredDOFs,
    MeasuredReceptance,
    Receptances,
    _coupled_derivatives,
    _mpc,
)

__all__ = ["ModalModel", "ModalReceptance", "ModalDOFs", "ModalSensitivity", "Truncation", "modal_candidates",
           "search", "coupled_structure", "coupled_natural_frequencies", "SQRT_DIGITS", "ALL_ROWS"]

SQRT_DIGITS = 40
"""Significant digits of sqrt(lambda_r) in the damped term 2 zeta_r w_r when lambda_r is not a rational square."""

ALL_ROWS = 200
"""A model of at most this many DOF is a host over every DOF (its DOF numbers are the host's); a larger one
is a host over the DOF the design touches only (boundary, targets, load)."""

_GAUSS = type(QQ_I(0, 1))


def _exact(v, digits, where):
    """An input number as an exact rational: floats by their binary value (or rounded to ``digits``)."""
    import numpy as np

    from ..io.matrices import float_to_rational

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


class ModalModel:
    """Modes of a structure: the data of a modal host (module docstring, Eq. M1).

    Parameters
    ----------
    eigenvalues : sequence
        lambda_r = w_r^2, rad^2/s^2, one per mode (>= 0; 0 is a rigid-body mode).
    shapes : array_like, n_dof x n_modes
        Mass-normalised mode shapes (column r is phi_r).  A float array is kept
        as it is and its entries converted exactly only where a design needs
        them (a 10^5 x 200 array costs nothing until then); a list of exact
        numbers (text, fractions) is read exactly.
    labels : sequence of str, optional
        One per DOF (``"node:dir"`` for FE and test data); default "1".."n_dof".
    damping : sequence, optional
        Modal damping ratios zeta_r >= 0.
    residual_flexibility : array_like, optional
        F (n_dof x n_dof, sparse, or the diagonal as a vector): R_res = F.
    residual_stiffness, residual_mass : array_like, optional
        K_R and M_R together (vectors: per DOF; matrices: inverted exactly):
        R_res = K_R^-1 - M_R^-1 / w^2.  Either pair member may be given alone.
    residual_dofs : sequence of str, optional
        The DOF (labels) the residual arrays are over, when not every DOF: an
        FE code gives the residual flexibility at the connection DOF only.
    units : str
        The unit system's name (``antires_sym.units``), for messages.
    digits : int, optional
        Round binary floats to this many significant digits first.
    name, conversion : str
        For messages and the summary (how the numbers became rationals).
    mass : array_like, optional
        The model's mass matrix at these DOF, for :meth:`orthogonality`.
    geometry : dict, optional
        Node coordinates ``{node: (x, y, z)}`` (UFF dataset 15), for the description.
    modal_mass : sequence, optional
        m_r = phi_r^T M phi_r when the shapes are not mass-normalised (UFF 55's
        modal mass, Nastran's generalized mass): each term of (M1) is divided
        by m_r, exactly.
    """

    def __init__(self, eigenvalues, shapes, *, labels=None, damping=None, residual_flexibility=None,
                 residual_stiffness=None, residual_mass=None, units="none", digits=None, name="modal model",
                 conversion=None, mass=None, geometry=None, modal_mass=None, residual_dofs=None):
        import numpy as np

        from ..io.matrices import check_digits

        check_digits(digits)
        self.name, self.digits, self.units = name, digits, units
        lam = [_exact(v, digits, f"{name}: eigenvalue {r + 1}") for r, v in enumerate(eigenvalues)]
        if not lam:
            raise InputError(f"{name}: no modes")
        for r, v in enumerate(lam):
            if v < 0:
                raise InvalidValueError(f"{name}: eigenvalue {r + 1} is {v} < 0: lambda_r = w_r^2 of a "
                                        "structure is >= 0 (0 for a rigid-body mode)")
        self.eigenvalues = tuple(lam)
        m = len(lam)
        exact_input = isinstance(shapes, (list, tuple))
        if exact_input:
            rows = [list(r) for r in shapes]
            if any(len(r) != m for r in rows):
                raise InputError(f"{name}: the shapes need one column per mode ({m}); a row has "
                                 f"{next(len(r) for r in rows if len(r) != m)}")
            self._exact_rows = [[_exact(v, digits, f"{name}: shape[{i}, {r}]") for r, v in enumerate(row)]
                                for i, row in enumerate(rows)]
            self.shapes = None
            n = len(rows)
        else:
            A = np.asarray(shapes)
            if A.ndim != 2 or A.shape[1] != m:
                raise InputError(f"{name}: shapes have shape {A.shape}, expected (n_dof, {m}) (one column per mode)")
            if A.dtype.kind not in "fiu":
                raise InputError(f"{name}: shapes have dtype {A.dtype}; real mode shapes are real numbers "
                                 "(complex modes are not supported: give real normal modes and modal damping)")
            if not np.all(np.isfinite(A)):
                i, r = map(int, np.argwhere(~np.isfinite(A))[0])
                raise InvalidValueError(f"{name}: shape[{i}, {r}] is {A[i, r]!r}: shapes must be finite")
            self.shapes = A
            self._exact_rows = None
            n = A.shape[0]
        if n == 0:
            raise InputError(f"{name}: the shapes have no DOF")
        self.n_dof, self.n_modes = n, m
        labels = tuple(str(x).strip() for x in labels) if labels is not None else tuple(str(k) for k in range(1, n + 1))
        if len(labels) != n:
            raise InputError(f"{name}: {len(labels)} labels for {n} DOF")
        index = {}
        for k, lab in enumerate(labels):
            if lab in index:
                raise InputError(f"{name}: DOF label {lab!r} is given twice (DOF {index[lab] + 1} and {k + 1})")
            index[lab] = k
        self.labels, self._index = labels, index
        if damping is not None:
            z = [_exact(v, digits, f"{name}: damping ratio {r + 1}") for r, v in enumerate(damping)]
            if len(z) != m:
                raise InputError(f"{name}: {len(z)} damping ratios for {m} modes")
            for r, v in enumerate(z):
                if v < 0:
                    raise InvalidValueError(f"{name}: damping ratio zeta_{r + 1} = {v} < 0")
            self.damping = tuple(z) if any(z) else None
        else:
            self.damping = None
        if residual_flexibility is not None and (residual_stiffness is not None or residual_mass is not None):
            raise InputError(f"{name}: give a residual flexibility or a residual stiffness and mass, not both")
        local, nres = None, n
        if residual_dofs is not None:
            local = {}
            for k, lab in enumerate(residual_dofs):
                lab = str(lab).strip()
                if lab not in index:
                    raise UnknownDOFError(f"{name}: residual DOF {lab!r} is not a DOF of the shapes")
                if index[lab] in local:
                    raise InputError(f"{name}: residual DOF {lab!r} is given twice")
                local[index[lab]] = k
            nres = len(local)
        self._F = None if residual_flexibility is None else \
            _Matrix(residual_flexibility, nres, digits, f"{name}: residual_flexibility", local=local)
        self._KR = None if residual_stiffness is None else \
            _Matrix(residual_stiffness, nres, digits, f"{name}: residual_stiffness", inverse=True, local=local)
        self._MR = None if residual_mass is None else \
            _Matrix(residual_mass, nres, digits, f"{name}: residual_mass", inverse=True, local=local)
        self.conversion = conversion or ("exact input" if exact_input else
                                         "binary doubles, exact" if digits is None else
                                         f"binary doubles rounded to {digits} digits")
        self.mass = mass
        self.geometry = geometry
        if modal_mass is not None:
            mm = [_exact(v, digits, f"{name}: modal mass {r + 1}") for r, v in enumerate(modal_mass)]
            if len(mm) != m:
                raise InputError(f"{name}: {len(mm)} modal masses for {m} modes")
            for r, v in enumerate(mm):
                if v <= 0:
                    raise InvalidValueError(f"{name}: modal mass m_{r + 1} = {v} must be positive")
            self.modal_mass = None if all(v == 1 for v in mm) else tuple(mm)
        else:
            self.modal_mass = None
        self._rows = {}
        self._w_r = {}

    # -- the data ---------------------------------------------------------------------------

    @property
    def damped(self):
        return self.damping is not None

    @property
    def residual(self):
        """The residual term used: "none", "residual flexibility" or "residual stiffness and mass"."""
        if self._F is not None:
            return "residual flexibility"
        if self._KR is not None or self._MR is not None:
            return "residual " + " and ".join(n for n, A in (("stiffness", self._KR), ("mass", self._MR))
                                              if A is not None)
        return "none"

    def index(self, dof):
        """The 0-based DOF of a label, or of a 1-based DOF number (the label wins when both fit)."""
        text = str(dof).strip()
        if text in self._index:
            return self._index[text]
        try:
            k = int(text)
        except ValueError:
            k = None
        if k is None or not 1 <= k <= self.n_dof:
            raise UnknownDOFError(f"DOF {text!r} is not a DOF of {self.name} (DOF 1..{self.n_dof}, or labels "
                                  f"{', '.join(self.labels[:4])}{', ...' if self.n_dof > 4 else ''})")
        return k - 1

    def phi(self, i):
        """Row i (0-based) of the shapes: (phi_1[i], ..., phi_m[i]), exact."""
        row = self._rows.get(i)
        if row is None:
            if self._exact_rows is not None:
                row = tuple(self._exact_rows[i])
            else:
                from ..io.matrices import float_to_rational

                row = tuple(float_to_rational(float(v), self.digits, f"{self.name}: shape[{i}, {r}]")
                            for r, v in enumerate(self.shapes[i]))
            self._rows[i] = row
        return row

    def natural_frequency(self, r):
        """w_r = sqrt(lambda_r) as an mpmath number (rad/s)."""
        with mpmath.workdps(30):
            q = self.eigenvalues[r]
            return mpmath.sqrt(mpmath.mpf(int(q.numerator)) / int(q.denominator))

    def truncation(self, w):
        """The :class:`Truncation` of these modes at w."""
        w = as_rational(w, "excitation frequency w", positive=True)
        with mpmath.workdps(30):
            ws = [self.natural_frequency(r) for r in range(self.n_modes)]
        return Truncation(self.n_modes, min(ws), max(ws), w, self.residual)

    def _damping_term(self, r):
        """2 zeta_r w_r, exact when lambda_r is a rational square (else w_r to SQRT_DIGITS digits)."""
        if r not in self._w_r:
            self._w_r[r] = _sqrt(self.eigenvalues[r])
        wr, _ = self._w_r[r]
        return 2 * self.damping[r] * wr

    @property
    def damping_exact(self):
        """True when every damped mode's w_r is rational (the damped terms are exact)."""
        if not self.damped:
            return True
        return all(_sqrt(self.eigenvalues[r])[1] for r in range(self.n_modes) if self.damping[r])

    def modal_factors(self, w):
        """1 / (lambda_r - w^2 + 2 i zeta_r w_r w) per mode, exact (QQ, or QQ_I when damped).

        Raises
        ------
        ResonanceError
            An undamped mode with lambda_r = w^2: the receptance is infinite there.
        """
        w = as_rational(w, "excitation frequency w", positive=True)
        w2 = w * w
        out = []
        for r, lam in enumerate(self.eigenvalues):
            a = lam - w2
            b = self._damping_term(r) * w if self.damped and self.damping[r] else QQ(0)
            if a == 0 and b == 0:
                raise ResonanceError(f"{self.name}: w = {w} rad/s is the natural frequency of mode {r + 1} "
                                     f"(lambda = {lam}), which is undamped: the receptance is infinite there")
            mr = self.modal_mass[r] if self.modal_mass is not None else QQ(1)
            if self.damped:
                den = (a * a + b * b) * mr
                out.append(QQ_I(a / den, -b / den))
            else:
                out.append(1 / (a * mr))
        return out

    def residual_entry(self, i, j, w):
        """R_res[i, j](w), exact (0-based DOF)."""
        v = QQ(0)
        if self._F is not None:
            v += self._F.entry(i, j)
        if self._KR is not None:
            v += self._KR.entry(i, j)
        if self._MR is not None:
            w = as_rational(w, "excitation frequency w", positive=True)
            v -= self._MR.entry(i, j) / (w * w)
        return v

    def entry(self, i, j, factors, w, residual=True):
        """R[i, j] (0-based) from the modal factors at w (Eq. M1), exact."""
        pi, pj = self.phi(i), self.phi(j)
        if self.damped:
            re = sum((a * b * d.x for a, b, d in zip(pi, pj, factors) if a and b), QQ(0))
            im = sum((a * b * d.y for a, b, d in zip(pi, pj, factors) if a and b), QQ(0))
            v = QQ_I(re, im)
            if residual:
                v = v + QQ_I(self.residual_entry(i, j, w), 0)
            return v
        v = sum((a * b * d for a, b, d in zip(pi, pj, factors) if a and b), QQ(0))
        if residual:
            v += self.residual_entry(i, j, w)
        return v

    # -- the host ---------------------------------------------------------------------------

    def at(self, w, *, interpolate=None, residual=True):
        """The receptances at w, computed on demand: a :class:`~antires_sym.hosts.measured.Receptances`."""
        if interpolate is not None:
            raise InputError(f"{self.name}: a modal model is known at every w; --interpolate is for measured FRFs")
        w = as_rational(w, "excitation frequency w", positive=True)
        return _ModalReceptances(w, _Entries(self, w, residual), self.labels, self.name, None, self.conversion,
                                 {}, self, None)

    def host(self, w, load, *, rows=None, columns=(), residual=True):
        """The host of Methods 2 and 3 at w: a :class:`ModalReceptance`.

        Parameters
        ----------
        w : rational-like
            rad/s.
        load : dict
            ``{dof: force}`` (DOF label or 1-based number).
        rows : sequence, optional
            The host's DOF (labels or numbers): every DOF for a model of at
            most :data:`ALL_ROWS` DOF, else the ``columns`` and the load.
        columns : sequence
            DOF whose receptance columns the design needs (its boundary).
        residual : bool
            Include the residual term (False: the truncated modes alone).
        """
        rec = self.at(w, residual=residual)
        if not load:
            raise InputError(f"{self.name}: give the load (the excited DOF and its force)")
        f = {}
        for dof, value in load.items():
            lab = self.labels[self.index(dof)]
            if lab in f:
                raise InputError(f"{self.name}: two loads on DOF {lab}")
            f[lab] = as_rational(value, f"load on DOF {lab}")
        cols = [self.labels[self.index(c)] for c in columns]
        if rows is None:
            rows = self.labels if self.n_dof <= ALL_ROWS else tuple(dict.fromkeys(cols + list(f)))
        else:
            rows = tuple(dict.fromkeys(self.labels[self.index(r)] for r in rows))
        return ModalReceptance(rec, rows, f, needed=list(dict.fromkeys(cols + list(f))), residual=residual)

    def view(self):
        """The DOF of the whole model as a host's ``structure`` (resolves DOF numbers and labels)."""
        return ModalDOFs(self.at(1), self.labels, False, [])

    # -- frequency as the unknown (antires_sym.zeros) ---------------------------------------------

    def response(self, dof, load=None, *, input=None):
        """x_k(lambda), lambda = w^2, as an exact rational function: a :class:`antires_sym.zeros.FrequencyResponse`.

        Undamped modes: x_k = sum_r phi_kr (phi_r^T f) / (m_r (lambda_r - lambda)) + R_res[k, :] f, with
        R_res = F + K_R^-1 - M_R^-1 / lambda, put over the common denominator prod_r (lambda_r - lambda)
        (times lambda with a residual mass) and cancelled by the exact gcd, so that ``spectrum()`` gives
        the certified antiresonance and natural frequencies of the modal model as given.  ``load``
        (``{dof: force}``) or ``input`` (a unit force at that DOF, the transfer receptance R[k, input]).
        """
        import flint

        from ..methods.appendant import lam as lam_
        from ..zeros import FrequencyResponse, _cancel

        if self.damped:
            raise NotSupportedError(f"{self.name}: the frequency response of damped modes is complex; "
                                    "antires_sym.zeros takes the undamped modes (give damping=None)")
        if (load is None) == (input is None):
            raise InputError("give the load ({dof: force}) or input (a DOF), one of them")
        k = self.index(dof)
        f = {self.index(input): QQ(1)} if input is not None else \
            {self.index(d): as_rational(v, f"load on DOF {d}") for d, v in load.items()}
        pk = self.phi(k)
        c = []
        for r in range(self.n_modes):
            mr = self.modal_mass[r] if self.modal_mass is not None else QQ(1)
            c.append(pk[r] * sum((self.phi(i)[r] * v for i, v in f.items()), QQ(0)) / mr)

        def fq(q):
            return flint.fmpq(int(q.numerator), int(q.denominator))

        x = flint.fmpq_poly([0, 1])
        # sum_r c_r / (lambda_r - lambda) as N / D, by halves (balanced products: no quadratic growth)
        def split(lo, hi):
            if hi - lo == 1:
                return flint.fmpq_poly([fq(c[lo])]), flint.fmpq_poly([fq(self.eigenvalues[lo])]) - x
            mid = (lo + hi) // 2
            (n1, d1), (n2, d2) = split(lo, mid), split(mid, hi)
            return n1 * d2 + n2 * d1, d1 * d2
        N, D = split(0, self.n_modes)
        res_f = sum(((self._F.entry(k, i) if self._F is not None else 0) +
                     (self._KR.entry(k, i) if self._KR is not None else 0)) * v for i, v in f.items()) \
            if self.residual != "none" else QQ(0)
        N = N + fq(QQ(res_f)) * D
        if self._MR is not None:  # - M_R^-1 f / lambda: multiply through by lambda
            g = sum((self._MR.entry(k, i) * v for i, v in f.items()), QQ(0))
            N, D = N * x - fq(g) * D, D * x
        lc = D.leading_coefficient()
        Nk, Delta = N / lc, D / lc
        view = ModalDOFs(self.at(1), self.labels, False, [])
        return FrequencyResponse(k + 1, None if input is None else self.index(input) + 1,
                                 *_cancel(Nk, Delta, lam_), view, None)

    # -- exact full models (for tests and small examples) -------------------------------------

    def _exact_matrix(self):
        return DomainMatrix([list(self.phi(i)) for i in range(self.n_dof)], (self.n_dof, self.n_modes), QQ)

    def mass_matrix(self):
        """M = Phi^-T Phi^-1 (square Phi: every mode of an n-DOF model), exact, as lists."""
        Pinv = self._square_inverse()
        return (Pinv.transpose() * Pinv).to_list()

    def stiffness_matrix(self):
        """K = Phi^-T Lambda Phi^-1 (square Phi), exact, as lists."""
        Pinv = self._square_inverse()
        L = DomainMatrix.diag(list(self.eigenvalues), QQ)
        return (Pinv.transpose() * L * Pinv).to_list()

    def to_structure(self, load, name=None):
        """The exact :class:`~antires_sym.model.Structure` (M, K) of these modes, every mode kept (square Phi)."""
        from ..model import Structure

        M = DomainMatrix(self.mass_matrix(), (self.n_dof, self.n_dof), QQ)
        K = DomainMatrix(self.stiffness_matrix(), (self.n_dof, self.n_dof), QQ)
        f = [[QQ(0)] for _ in range(self.n_dof)]
        for dof, v in load.items():
            f[self.index(dof)][0] = as_rational(v, "load")
        return Structure(M, K, DomainMatrix(f, (self.n_dof, 1), QQ), labels=self.labels,
                         name=name or f"M, K of {self.name}")

    def _square_inverse(self):
        if self.n_dof != self.n_modes:
            raise NotSupportedError(f"{self.name}: M and K follow from the modes only when every mode is kept "
                                    f"(a square Phi); {self.n_dof} DOF, {self.n_modes} modes")
        return self._exact_matrix().inv()

    # -- description ------------------------------------------------------------------------

    def orthogonality(self, M=None):
        """max |Phi^T M Phi - I| over the entries (float64): how mass-normalised the shapes are; None without M."""
        import numpy as np

        M = self.mass if M is None else M
        if M is None:
            return None
        P = self.shapes if self.shapes is not None else \
            np.array([[float(v) for v in self.phi(i)] for i in range(self.n_dof)])
        G = P.T @ (M @ P)
        return float(np.max(np.abs(np.asarray(G) - np.eye(self.n_modes))))

    def to_dict(self):
        with mpmath.workdps(20):
            ws = [self.natural_frequency(r) for r in range(self.n_modes)]
        orth = self.orthogonality()
        return {"model": self.name, "modes": self.n_modes, "dofs": self.n_dof, "units": self.units,
                "conversion": self.conversion,
                "frequency_range_rad_s": [mpmath.nstr(min(ws), 10), mpmath.nstr(max(ws), 10)],
                "frequency_range_hz": [mpmath.nstr(min(ws) / (2 * mpmath.pi), 10),
                                       mpmath.nstr(max(ws) / (2 * mpmath.pi), 10)],
                "damping": None if not self.damped else [str(z) for z in self.damping],
                "residual": self.residual,
                "orthogonality": None if orth is None else f"{orth:.3g}",
                "geometry_nodes": None if self.geometry is None else len(self.geometry.get("nodes", {})),
                "natural_frequencies_rad_s": [mpmath.nstr(x, 10) for x in ws],
                "labels": list(self.labels[:20]) + (["..."] if self.n_dof > 20 else [])}

    def __repr__(self):
        return f"<ModalModel {self.name}: {self.n_modes} modes at {self.n_dof} DOF, residual {self.residual}>"


class _Entries(Mapping):
    """R[i, j] of a modal model at w, by label pair, computed on first use and kept."""

    def __init__(self, model, w, residual):
        self.model, self.w, self.residual = model, w, residual
        self._factors = None
        self._done = {}

    def factors(self):
        if self._factors is None:
            self._factors = self.model.modal_factors(self.w)
        return self._factors

    def __contains__(self, key):
        try:
            i, j = key
        except (TypeError, ValueError):
            return False
        return i in self.model._index and j in self.model._index

    def __getitem__(self, key):
        if key in self._done:
            return self._done[key]
        if key not in self:
            raise KeyError(key)
        i, j = (self.model._index[x] for x in key)
        other = (key[1], key[0])
        v = self._done[other] if other in self._done else \
            self.model.entry(i, j, self.factors(), self.w, self.residual)  # R is symmetric
        self._done[key] = v
        return v

    def __iter__(self):
        return iter(list(self._done))

    def __len__(self):
        return len(self._done)


@dataclass(frozen=True)
class _ModalReceptances(Receptances):
    """Receptances of a modal model at one w: every pair exists, computed on demand (:class:`_Entries`)."""

    @property
    def complex(self):
        return self.origin.damped

    def label(self, dof):
        return self.origin.labels[self.origin.index(dof)]

    def missing(self, rows, columns, reciprocity=False):
        return []

    def source(self, i, j, reciprocity=False):
        return (i, j) if (i, j) in self.entries else None

    def check_lines(self, pairs):
        return None

    def complete_rows(self, columns, reciprocity=False):
        return self.dofs


class ModalDOFs(MeasuredDOFs):
    """The ``structure`` of a modal host: its DOF (the ones the design touches), labels, name.

    Also what :func:`antires_sym.search.search` needs of a host without
    matrices: no M, K or element table (the spill-over guard and Method 1
    refuse it by name), the load ``f`` on its DOF, and :meth:`batch_host`.
    """

    M = K = C = None

    def __init__(self, data, rows, reciprocity, needed, load=None):
        super().__init__(data, rows, reciprocity, needed)
        self.model = data.origin
        from ..units import Units

        self.units = Units.of(getattr(self.model, "units", "none") or "none")
        self._load = dict(load or {})

    @property
    def f(self):
        return DomainMatrix([[self._load.get(lab, QQ(0))] for lab in self.labels], (self.N, 1), QQ)

    def dof_number(self, dof):
        """The host's 1-based DOF of a DOF given by label or by its number in the modal model."""
        lab = self.data.label(dof)
        if lab not in self._pos:
            raise UnknownDOFError(f"DOF {lab} of {self.name} is not a DOF of this design's host (the DOF it "
                                  f"touches: {', '.join(self.labels[:8])}{', ...' if self.N > 8 else ''}); the "
                                  "host of a large modal model holds only the DOF of the design's appendants, "
                                  "targets and load")
        return self._pos[lab]

    def element(self, n):
        from ..errors import UnknownElementError

        raise UnknownElementError(f"{self.name} is a modal model: it has no element table, so element {n} (a "
                                  "Method 1 change) does not exist; change the structure with a point mass, a "
                                  "spring or an absorber at the DOF (Method 3)")

    def modification_matrix(self, *args, **kwargs):
        raise NotSupportedError(_METHOD1)

    def batch_host(self, w, need, max_megabytes=None):
        """The search's host of one batch at w (:class:`_ModalBatchHost`)."""
        return _ModalBatchHost(self, w, need)


_METHOD1 = ("a modal model has no element table: Method 1 (--elements, --group) scales elements it no longer "
            "has; change it with a point mass, a spring or an absorber at the DOF (--point-mass, --spring, "
            "--absorber: Method 2 or 3)")


class ModalReceptance(MeasuredReceptance):
    """The host protocol over a modal model's receptances (module docstring, Eq. M1).

    ``response()`` is R f and ``columns(dofs)`` is R[:, dofs] on the host's
    DOF, each entry synthesised exactly from the modes on first use (no
    solve); :meth:`at` is the same host at another w (``antires solve``'s
    targets at several frequencies), :meth:`without_residual` the same
    without the residual term, :meth:`summary` what the design is exact for.
    """

    def __init__(self, data, rows, load, reciprocity=False, *, needed=None, residual=True):
        super().__init__(data, rows, load, reciprocity, needed=needed)
        self.model = data.origin
        self.residual = residual
        self.structure = ModalDOFs(data, rows, reciprocity, list(needed or load), load=self.load)

    def at(self, w):
        """The same host (rows, load) at another excitation frequency w."""
        return ModalReceptance(self.model.at(w, residual=self.residual), self.structure.labels, self.load,
                               needed=self.structure._needed, residual=self.residual)

    def without_residual(self):
        """The same host without the residual term (the truncated modes alone)."""
        return ModalReceptance(self.model.at(self.w, residual=False), self.structure.labels, self.load,
                               needed=self.structure._needed, residual=False)

    def truncation(self):
        return self.model.truncation(self.w)

    def summary(self):
        """One paragraph: what the design is exact for, the truncation, and how the numbers were read."""
        m = self.model
        damp = ""
        if m.damped:
            damp = ("; modal damping, 2 zeta_r w_r exact" if m.damping_exact else
                    f"; modal damping, w_r = sqrt(lambda_r) taken to {SQRT_DIGITS} digits in 2 zeta_r w_r")
        res = "" if self.residual else " (residual left out)"
        return (f"exact for the modal model as given: {m.name} ({m.conversion}), receptances at "
                f"{self.structure.N} DOF synthesised from its modes{res}; truncation: {self.truncation().text()}"
                f"{damp}")

    def modal_json(self):
        """The --modes block of the JSON output."""
        return {"modes": self.model.n_modes, "model_dofs": self.model.n_dof, "truncation": self.truncation().to_dict(),
                "residual_used": self.residual, "damped": self.model.damped}

    # -- sensitivity to the modal data ------------------------------------------------------

    def data_sensitivity(self, appendants, dof, *, beta=None, designed=0, dps=30):
        """First-order effect of a relative error in the modal data on a design (a :class:`ModalSensitivity`).

        The derivatives with respect to the receptance entries R_ij used
        (:func:`antires_sym.hosts.measured.data_sensitivity`, derived there) are
        carried to the modal data by the chain rule through (M1), with
        d_r = lambda_r - w^2 + 2 i zeta_r w_r w:

            dR_ij/dlambda_r = -phi_ir phi_jr / d_r^2 (1 + i zeta_r w / w_r),
            dR_ij/dphi_ir = phi_jr / d_r (twice for i = j),
            dR_ij/dzeta_r = -2 i w_r w phi_ir phi_jr / d_r^2,

        and each residual entry enters R_ij with derivative 1.  The bound is
        sum over the data e of abs(dq/de) abs(e): a relative error eps in
        every eigenvalue, shape entry, damping ratio and residual entry used
        moves q by at most that times eps.  For a Method 3 root beta it also
        gives the beta of the same design without the residual term (the
        change the residual makes), when a residual is given; for a coupled
        response (Method 2), x_k without the residual.
        """
        from ..methods.appendant import _designs

        apps = list(_designs(appendants))
        with mpmath.workdps(dps + 10):
            if beta is None:
                q, grads, _, klab = _coupled_derivatives(self, apps, [mpmath.mpf(1)] * len(apps), dof)
                name, scale = f"x_{klab}", mpmath.mpf(1)
            else:
                b = beta if isinstance(beta, (mpmath.mpf, mpmath.mpc)) else _mpc(as_rational(beta, "beta"))
                scales = [b if i == designed else mpmath.mpf(1) for i in range(len(apps))]
                _, grads, dscale, _ = _coupled_derivatives(self, apps, scales, dof)
                if dscale[designed] == 0:
                    raise NotSupportedError(f"beta = {mpmath.nstr(b, 10)} is a multiple root: it has no "
                                            "derivative with respect to the data")
                q, name, scale = b, "beta", -1 / dscale[designed]
            absolute, counts = self._modal_bound(grads, scale)
            rel = absolute / abs(q) if q != 0 else None
            without = None
            if self.model.residual != "none" and self.residual:
                if beta is not None:
                    without = self._beta_without_residual(apps, designed, dof, q, dps)
                else:  # Method 2: the coupled x_k of the same appendants without the residual
                    from ..methods.appendant import couple

                    without = _mpc(couple(self.without_residual(), apps).x[self.structure.dof_index(dof)])
            return ModalSensitivity(name, q, absolute, rel, counts["entries"],
                                    {k: g * scale for k, g in grads.items()}, counts, without,
                                    self.truncation(), self._last_gradient)

    def _modal_bound(self, grads, scale):
        m = self.model
        w = self.w
        wf = _mpc(w)
        fac = [_mpc(d) for d in _Entries(m, w, False).factors()]
        n_modes = m.n_modes
        g_lam = [mpmath.mpf(0)] * n_modes
        g_zeta = [mpmath.mpf(0)] * n_modes
        g_phi = {}
        g_res = mpmath.mpf(0)
        for (il, jl), g in grads.items():
            g = g * scale
            i, j = m._index[il], m._index[jl]
            pi, pj = m.phi(i), m.phi(j)
            for r in range(n_modes):
                a, b = _mpc(pi[r]), _mpc(pj[r])
                if a == 0 and b == 0:
                    continue
                d = fac[r]  # 1 / (m_r d_r)
                dd = d * d * (_mpc(m.modal_mass[r]) if m.modal_mass is not None else 1)  # 1 / (m_r d_r^2)
                if m.damped and m.damping[r]:
                    wr = m.natural_frequency(r)
                    g_lam[r] += g * (-a * b * dd) * (1 + 1j * _mpc(m.damping[r]) * wf / wr)
                    g_zeta[r] += g * (-2j * wr * wf * a * b * dd)
                else:
                    g_lam[r] += g * (-a * b * dd)
                g_phi[(i, r)] = g_phi.get((i, r), 0) + g * b * d
                g_phi[(j, r)] = g_phi.get((j, r), 0) + g * a * d
            if self.residual and m.residual != "none":
                g_res += abs(g) * abs(_mpc(m.residual_entry(i, j, w)))
        total = sum((abs(x) * abs(_mpc(m.eigenvalues[r])) for r, x in enumerate(g_lam)), mpmath.mpf(0))
        total += sum((abs(x) * abs(_mpc(m.phi(i)[r])) for (i, r), x in g_phi.items()), mpmath.mpf(0))
        if m.damped:
            total += sum((abs(x) * abs(_mpc(m.damping[r])) for r, x in enumerate(g_zeta)), mpmath.mpf(0))
        total += g_res
        counts = {"entries": len(grads), "eigenvalues": sum(1 for x in g_lam if x != 0),
                  "shape_entries": sum(1 for x in g_phi.values() if x != 0)}
        self._last_gradient = {"eigenvalues": g_lam, "shapes": g_phi, "damping": g_zeta if m.damped else None}
        return total, counts

    def _beta_without_residual(self, apps, designed, dof, beta, dps):
        from ..methods.design import design_appendant

        if len(apps) != 1:
            return None
        host = self.without_residual()
        a = design_appendant(host.structure, apps[0], dof, self.w, dps=min(dps, 30), receptance=host)
        real = [cr for cr in a.roots if cr.root.is_real]
        if not real:
            return None
        return min(real, key=lambda cr: abs(cr.root.value - beta)).root.value


@dataclass(frozen=True)
class ModalSensitivity(DataSensitivity):
    """:class:`~antires_sym.hosts.measured.DataSensitivity` over modal data, with the truncation and its effect.

    ``counts``: the receptance entries, eigenvalues and shape entries the
    quantity depends on; ``without_residual``: beta of the same design with
    the residual term left out (None without a residual); ``truncation``;
    ``modal_gradient``: the derivatives with respect to the modal data.
    """

    counts: dict = None
    without_residual: object = None
    truncation: Truncation = None
    modal_gradient: dict = None
    """dq/dlambda_r (``"eigenvalues"``, per mode), dq/dphi_ir (``"shapes"``, {(0-based DOF, mode): value}),
    dq/dzeta_r (``"damping"``, or None): mpmath numbers."""

    def residual_change(self):
        """Relative change of beta when the residual is left out, (beta_0 - beta) / beta; None without one."""
        if self.without_residual is None or self.value == 0:
            return None
        return (self.without_residual - self.value) / abs(self.value)

    def to_dict(self, digits=6):
        out = super().to_dict(digits)
        out.update(eigenvalues=self.counts["eigenvalues"], shape_entries=self.counts["shape_entries"])
        if self.without_residual is not None:
            out["without_residual"] = mpmath.nstr(self.without_residual, digits)
            out["residual_change"] = mpmath.nstr(self.residual_change(), 3)
        if self.truncation is not None:
            out["truncation"] = self.truncation.to_dict()
        return out

    def text(self):
        c = self.counts
        what = f"the modal data used ({c['eigenvalues']} eigenvalues, {c['shape_entries']} shape entries)"
        if self.relative is None:
            out = f"a relative error eps in {what} changes {self.quantity} (= 0) by up to " \
                  f"{mpmath.nstr(self.absolute, 3)} eps"
        else:
            out = f"a relative error eps in {what} moves {self.quantity} by up to {mpmath.nstr(self.relative, 3)} " \
                  "eps (relative, first order)"
        if self.without_residual is not None:
            out += (f"; without the residual term {self.quantity} = {mpmath.nstr(self.without_residual, 8)} "
                    f"({mpmath.nstr(100 * self.residual_change(), 3)} %)")
        return out


# -- the coupled modal model: its natural frequencies -------------------------------------------

def coupled_structure(view, appendants, name=None):
    """The modes with appendants coupled, as an exact :class:`~antires_sym.model.Structure`.

    In the coordinates (q, u_I) -- the modal coordinates q (one per mode) and
    the appendants' interior DOF -- a boundary DOF h of the host is
    x_h = phi_h q, so with T mapping (q, u_I) to each appendant's local DOF,

        M_c = diag(m_r) + sum T^T M_A T,      K_c = diag(m_r lambda_r) + sum T^T K_A T,

    exactly (the modal model's kinetic and strain energies plus the
    appendants').  Its natural frequencies are those of the coupled modal
    model; the residual term is not in it (the modes left out are absent).
    ``view`` numbers the appendants' host DOF (a host's ``structure``);
    ``appendants``: Appendant objects or (appendant, scale) pairs.
    """
    from ..methods.appendant import _designs
    from ..model import Structure

    m = view.model
    apps = []
    for a in appendants:
        a, sc = (a if isinstance(a, tuple) else (a, 1))
        apps.append(a.scaled(sc) if sc != 1 else a)
    apps = list(_designs(apps))
    nm = m.n_modes
    n = nm + sum(len(a.interior) for a in apps)
    mm = m.modal_mass or (QQ(1),) * nm
    Ml = [[QQ(0)] * n for _ in range(n)]
    Kl = [[QQ(0)] * n for _ in range(n)]
    for r in range(nm):
        Ml[r][r] = mm[r]
        Kl[r][r] = mm[r] * m.eigenvalues[r]
    off = nm
    for a in apps:
        host = dict(a.boundary)
        T = []  # one row per local DOF: its coefficients on the n coordinates (sparse: {col: value})
        interior = {k: off + i for i, k in enumerate(a.interior)}
        for k in range(1, a.n + 1):
            if k in host:
                row = m.phi(m._index[view.labels[host[k] - 1]])
                T.append({r: v for r, v in enumerate(row) if v})
            else:
                T.append({interior[k]: QQ(1)})
        off += len(a.interior)
        for A, out in ((a.M.to_list(), Ml), (a.K.to_list(), Kl)):
            for i, Ti in enumerate(T):
                for j, Tj in enumerate(T):
                    v = A[i][j]
                    if not v:
                        continue
                    for p, x in Ti.items():
                        for q, y in Tj.items():
                            out[p][q] += x * v * y
    f = DomainMatrix([[QQ(0)] for _ in range(n)], (n, 1), QQ)
    labels = tuple(f"mode {r + 1}" for r in range(nm)) + tuple(
        f"{a.name}: {a.labels[k - 1]}" for a in apps for k in a.interior)
    return Structure(DomainMatrix(Ml, (n, n), QQ), DomainMatrix(Kl, (n, n), QQ), f, labels=labels,
                     name=name or f"{m.name} with {', '.join(a.name for a in apps)} (modal coordinates)")


def coupled_natural_frequencies(view, appendants):
    """The natural frequencies (rad/s, float64, ascending) of the modal model with ``appendants`` coupled.

    The float eigenvalues of :func:`coupled_structure` (``scipy.linalg.eigh``):
    uncertified; for certified ones give that structure to
    :func:`antires_sym.zeros.natural_frequencies`.
    """
    import numpy as np
    import scipy.linalg

    s = coupled_structure(view, appendants)
    K = np.array([[float(v) for v in row] for row in s.K.to_list()])
    M = np.array([[float(v) for v in row] for row in s.M.to_list()])
    lam = scipy.linalg.eigh(K, M, eigvals_only=True)
    return np.sqrt(np.clip(lam, 0, None))


def _float_margins(res, view, ws):
    """The search rows with the float margin to the nearest natural frequency of each coupled design."""
    from dataclasses import replace

    by_index = {c.index: c for c in res.candidates}
    rows = []
    for r in res.rows:
        if r.cls != "antiresonance" or not r.realizable:
            rows.append(r)
            continue
        d = by_index[r.candidate].design(view)
        w = float(as_rational(r.w))
        fr = coupled_natural_frequencies(view, [(d.appendant, as_rational(r.value))])
        near = min(fr, key=lambda x: abs(x - w))
        rows.append(replace(r, margin=f"{100 * abs(near - w) / w:.6g}", resonance=f"{near:.6g}"))
    return replace(res, rows=tuple(rows))


# -- search on a modal host ------------------------------------------------------------------

class _ModalBatchHost(_BatchHost):
    """The search's host of one batch on a modal model: R f, R[:, need] and the Gram matrix W.

    W plays the part of X^T M X in :class:`antires_sym.search._BatchHost`:
    the search's dp/dw needs h^T M x = (1 / 2w) d/dw (e_k^T R f), and from
    (M1) (undamped) d R_ij / dw = 2 w sum_r phi_ir phi_jr / d_r^2 + 2 M_R^-1_ij / w^3,
    so W_ij = sum_r phi_ir phi_jr / d_r^2 + M_R^-1_ij / w^4 over X = [f, e_need...].
    """

    def __init__(self, view, w, need):
        load = {lab: view._load[lab] for lab in view._load}
        self.structure = view
        self.host = ModalReceptance(view.model.at(w), view.labels, load, needed=view._needed)
        self.host.structure = view
        self.w = self.host.w
        self.need = list(need)
        self.pos = {d: i + 1 for i, d in enumerate(self.need)}
        X = self.host.response().hstack(self.host.columns(self.need))
        self._X = X
        self.X = X.to_list()
        self._W = None
        self._balls = {}

    def _gram(self):
        m, v = self.structure.model, self.structure
        fac = m.modal_factors(self.w)
        sq = [d * d * (m.modal_mass[r] if m.modal_mass is not None else 1) for r, d in enumerate(fac)]
        # the modal load of each mode, phi_r^T f, and the shape rows of the needed DOF
        load = [(m._index[lab], val) for lab, val in v._load.items()]
        def vec(c):
            if c == 0:
                return [sum((m.phi(i)[r] * val for i, val in load), QQ(0)) for r in range(m.n_modes)]
            return list(m.phi(m._index[v.labels[c - 1]]))
        cols = [0] + self.need
        vecs = [vec(c) for c in cols]
        W = [[sum((a * b * s for a, b, s in zip(vecs[p], vecs[q], sq) if a and b), QQ(0))
              for q in range(len(cols))] for p in range(len(cols))]
        if m._MR is not None:
            w4 = self.w ** 4
            idx = [None if c == 0 else m._index[v.labels[c - 1]] for c in cols]
            for p in range(len(cols)):
                for q in range(len(cols)):
                    if idx[p] is not None and idx[q] is not None:
                        W[p][q] += m._MR.entry(idx[p], idx[q]) / w4
                    elif idx[p] is None and idx[q] is None:
                        W[p][q] += sum((m._MR.entry(i, j) * a * b for i, a in load for j, b in load), QQ(0)) / w4
                    else:
                        k = idx[q] if idx[p] is None else idx[p]
                        W[p][q] += sum((m._MR.entry(i, k) * a for i, a in load), QQ(0)) / w4
        return W


def modal_candidates(view, kinds=("mass", "spring", "absorber"), dofs=None, bases=None):
    """Method 3 candidates of :func:`antires_sym.search.search` at DOF of a modal host.

    A point mass, a grounded spring or an absorber at each of ``dofs``
    (host DOF numbers of ``view``; default every DOF of the view), from the
    base designs ``bases`` (:class:`antires_sym.search.Bases`).  A beam needs
    an element table (its length between host nodes) and is refused.
    """
    from ..search import APPENDANTS, Bases, Candidate

    bases = bases if bases is not None else Bases()
    for k in kinds:
        if k not in APPENDANTS:
            raise InputError(f"unknown appendant {k!r}; choose from {', '.join(APPENDANTS)}")
        if k == "beam":
            raise NotSupportedError("a beam candidate needs the host's element table (the distance between its "
                                    "end nodes); a modal model has none: search point masses, springs or absorbers")
    dofs = list(range(1, view.N + 1)) if dofs is None else [view.dof_number(d) if isinstance(d, str) else d
                                                             for d in dofs]
    for d in dofs:
        view.dof_index(d)
    out = [(k, d) for k in kinds for d in dofs]
    if not out:
        raise InputError("the candidate set is empty")
    return tuple(Candidate(i, k, where=(d,), bases=bases) for i, (k, d) in enumerate(out))


def search(model, dofs, ws, load, *, at=None, kinds=("mass", "spring", "absorber"), bases=None, dps=15,
           margins="none", **kwargs):
    """:func:`antires_sym.search.search` on a modal model: every appendant candidate at every target.

    Parameters
    ----------
    model : ModalModel
    dofs : sequence
        Target DOF (labels or the model's 1-based numbers).
    ws : sequence of rational-like
        Target frequencies, rad/s.
    load : dict
        ``{dof: force}``.
    at : sequence, optional
        DOF where candidates go (default the targets).
    kinds : sequence of str
        From point masses ("mass"), grounded springs ("spring"), absorbers.
    margins : {"none", "float"}
        The margin to the nearest natural frequency of each design's coupled
        modal model (:func:`coupled_natural_frequencies`, float64, the
        residual left out); certified margins (from M and K) are refused by
        name.

    Returns
    -------
    (SearchResult, ModalDOFs)
        The rows name the host's DOF numbers; the view maps them to labels.
    """
    from ..search import search as _search

    if margins not in ("none", "float"):
        raise NotSupportedError("the search's certified margins to resonance are computed from the model's M and "
                                "K, which a modal model does not have: search it with margins='float' (the coupled "
                                "modal model's natural frequencies, coupled_natural_frequencies) or 'none'")
    if model.damped:
        raise NotSupportedError(f"{model.name} is damped: a real beta cannot in general make a DOF exactly zero; "
                                "search the undamped modes")
    targets = [model.labels[model.index(d)] for d in dofs]
    places = targets if at is None else [model.labels[model.index(d)] for d in at]
    cols = list(dict.fromkeys(places + targets))
    rows = None if model.n_dof <= ALL_ROWS else \
        list(dict.fromkeys(cols + [model.labels[model.index(d)] for d in load]))
    host = model.host(ws[0], load, rows=rows, columns=cols)
    view = host.structure
    cands = modal_candidates(view, kinds, [view.dof_number(p) for p in places], bases)
    res = _search(view, cands, [view.dof_number(t) for t in targets], ws, dps=dps, margins="none", **kwargs)
    if margins == "float":
        res = _float_margins(res, view, ws)
    return res, view

"""The modes of a structure, :class:`ModalModel`: the data of a modal host and the hosts it makes (Eq. M1).
"""

import mpmath
from sympy import QQ, QQ_I
from sympy.polys.matrices import DomainMatrix

from ...errors import InputError, InvalidValueError, NotSupportedError, ResonanceError, UnknownDOFError
from ...rational import as_rational
from .data import Truncation, _exact, _Matrix, _sqrt
from .host import ModalDOFs, ModalReceptance, _Entries, _ModalReceptances

ALL_ROWS = 200
"""A model of at most this many DOF is a host over every DOF (its DOF numbers are the host's); a larger one
is a host over the DOF the design touches only (boundary, targets, load)."""


def _per_mode(value, name, what):
    """A vector of numbers, one per mode, as a list: a 1-D array or a sequence (not a text, a number or a
    matrix: ``"14"`` is not the eigenvalues 1 and 4)."""
    import numpy as np

    from ... import _args

    if isinstance(value, np.ndarray):
        if value.ndim != 1:
            raise InputError(f"{name}: {what} must be a vector (one number per mode), got an array of shape "
                             f"{value.shape}")
        return list(value)
    return list(_args.sequence(value, f"{name}: {what}", "a sequence of numbers, one per mode"))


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

        from ...io.matrices import check_digits

        check_digits(digits)
        self.name, self.digits, self.units = name, digits, units
        lam = [_exact(v, digits, f"{name}: eigenvalue {r + 1}")
               for r, v in enumerate(_per_mode(eigenvalues, name, "the eigenvalues"))]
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
            from ... import _args

            rows = [list(_args.sequence(r, f"{name}: row {i + 1} of the shapes", "a sequence of numbers, one per mode"))
                    for i, r in enumerate(shapes)]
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
        from ...model import check_labels

        check_labels(labels, name)  # a digit label that reads as another DOF's number ("1" on DOF 2) is refused
        self.labels, self._index = labels, index
        if damping is not None:
            z = [_exact(v, digits, f"{name}: damping ratio {r + 1}")
                 for r, v in enumerate(_per_mode(damping, name, "the damping ratios"))]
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
        for A, short, kind in ((self._F, "F", "residual flexibility"), (self._KR, "K_R", "residual stiffness"),
                               (self._MR, "M_R", "residual mass")):
            if A is not None:  # the upper residual sum of phi phi^T / lambda over the modes left out is >= 0
                A.check_semidefinite(short, kind)
        self.conversion = conversion or ("exact input" if exact_input else
                                         "binary doubles, exact" if digits is None else
                                         f"binary doubles rounded to {digits} digits")
        if mass is not None and tuple(np.shape(mass)) != (n, n):
            raise InputError(f"{name}: the mass matrix M has shape {tuple(np.shape(mass))}, expected ({n}, {n}) "
                             "(the shapes' DOF)")
        self.mass = mass
        self.geometry = geometry
        if modal_mass is not None:
            mm = [_exact(v, digits, f"{name}: modal mass {r + 1}")
                  for r, v in enumerate(_per_mode(modal_mass, name, "the modal masses"))]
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
        from ...model import _label_number

        k = _label_number(text)  # ASCII digits only: "1_0" is not DOF 10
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
                from ...io.matrices import float_to_rational

                row = tuple(float_to_rational(float(v), self.digits, f"{self.name}: shape[{i}, {r}]")
                            for r, v in enumerate(self.shapes[i]))
            self._rows[i] = row
        return row

    def natural_frequency(self, r):
        """w_r = sqrt(lambda_r) as an mpmath number (rad/s); ``r`` counts from 0 (mode r + 1)."""
        if not (isinstance(r, int) and 0 <= r < self.n_modes):
            from ... import _args

            _args.integer(r, "mode index r (0-based)", lo=0, hi=self.n_modes - 1)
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
        if not hasattr(load, "items"):
            raise InputError(f"{self.name}: the load must be a dict {{dof: force}}, got {load!r}")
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

        from ...methods.appendant import lam as lam_
        from ...zeros import FrequencyResponse, _cancel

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
        from ...model import Structure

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
        if tuple(np.shape(M)) != (self.n_dof, self.n_dof):
            raise InputError(f"{self.name}: the mass matrix M has shape {tuple(np.shape(M))}, expected "
                             f"({self.n_dof}, {self.n_dof}) (the shapes' DOF)")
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
        residual = self.residual if self.residual != "none" else "no residual"
        modes = f"{self.n_modes} mode{'s' if self.n_modes != 1 else ''}"
        return f"<ModalModel {self.name}: {modes} at {self.n_dof} DOF, {residual}>"

"""The appendant system: exact M_A, K_A (optionally C_A) and the boundary that attaches it to a host.

:class:`Appendant` is one appendant (package docstring): its matrices over QQ, its boundary pairs (local DOF,
host DOF) and its interior DOF, scaled by beta as a whole (Method 3).
"""

from dataclasses import dataclass, replace

from sympy import QQ, QQ_I
from sympy.polys.matrices import DomainMatrix

from ...display import Result, cell, jsonable
from ...errors import InputError, UnknownDOFError
from ...impedance import solve
from ...rational import as_rational

_SCALED = ("EI", "m0", "k", "m", "c")
"""Defining values that scale with the appendant (beta M_A, beta K_A, beta C_A)."""


def _check_square(name, A, n):
    if A.shape != (n, n):
        raise InputError(f"{name} has shape {A.shape}, expected {(n, n)}")
    if A.domain != QQ:
        raise InputError(f"{name} must be over QQ, got {A.domain}")
    if A != A.transpose():
        raise InputError(f"{name} is not symmetric")


@dataclass(frozen=True, repr=False)
class Appendant(Result):
    """An appendant structure: exact M_A, K_A (C_A) and its boundary map.

    Attributes
    ----------
    M, K : DomainMatrix
        n x n mass and stiffness over QQ, symmetric, in the appendant's own DOF
        order (local DOF 1..n).
    boundary : tuple of (int, int)
        ``(local, host)`` pairs: local DOF ``local`` (1-based) is rigidly
        attached to host DOF ``host`` (1-based, the paper's numbering).  The
        other local DOF are interior, in increasing order.
    C : DomainMatrix or None
        Damping over QQ, or ``None``.
    labels : tuple of str
        One label per local DOF.
    name : str
    properties : tuple of (str, value) pairs
        Defining values (``EI``, ``m0``, ``L``, ``k``, ``m``, ...); those named
        in ``EI, m0, k, m, c`` scale with :meth:`scaled`.

    Examples
    --------
    >>> from antires_sym.methods.appendant import absorber
    >>> a = absorber(33, k=3600, m=1)
    >>> a.interior, a.boundary
    ((1,), ((2, 33),))
    >>> a.impedance(60).to_Matrix()
    Matrix([
    [    0, -3600],
    [-3600,  3600]])
    """

    M: DomainMatrix
    K: DomainMatrix
    boundary: tuple
    C: DomainMatrix = None
    labels: tuple = None
    name: str = "appendant"
    properties: tuple = ()

    def _summary(self):
        props = ", ".join(f"{n}={cell(v, 6)}" for n, v in self.properties)
        at = ", ".join(str(h) for _, h in self.boundary)
        return f"{self.name!r}: {self.M.shape[0]} DOF on host DOF {at}" + (f"; {props}" if props else "")

    def _row(self):
        return {"name": self.name, "DOF": self.M.shape[0], "host DOF": tuple(h for _, h in self.boundary),
                **dict(self.properties)}

    def to_dict(self):
        """JSON-ready: name, boundary, defining values (exact); not the matrices."""
        return {"name": self.name, "n": self.M.shape[0], "boundary": [list(b) for b in self.boundary],
                "damped": self.C is not None, "properties": {n: jsonable(v) for n, v in self.properties}}

    def __post_init__(self):
        n = self.M.shape[0]
        for name, A in (("M_A", self.M), ("K_A", self.K), ("C_A", self.C)):
            if A is not None:
                _check_square(f"{name} of {self.name}", A, n)
        pairs = tuple(sorted(dict(self.boundary).items())) if isinstance(self.boundary, dict) \
            else _pairs(self.boundary, self.name)
        if not pairs:
            raise InputError(f"{self.name} has no boundary DOF: it is not attached to the host")
        locs, hosts = [a for a, _ in pairs], [b for _, b in pairs]
        for a in locs:
            if not 1 <= a <= n:
                raise UnknownDOFError(f"{self.name}: boundary DOF {a} is not a local DOF (1..{n})")
        if len(set(locs)) != len(locs):
            raise InputError(f"{self.name}: a local DOF is attached twice in {pairs}")
        if len(set(hosts)) != len(hosts):
            raise InputError(f"{self.name}: two local DOF are attached to the same host DOF in {pairs}")
        object.__setattr__(self, "boundary", pairs)
        labels = self.labels or tuple(f"{self.name} DOF {k}" for k in range(1, n + 1))
        if len(labels) != n:
            raise InputError(f"{self.name}: {len(labels)} labels for {n} DOF")
        object.__setattr__(self, "labels", tuple(labels))
        object.__setattr__(self, "_condensed", {})  # w -> Y_II^-1 Y_IB (not a field: not compared)

    @property
    def n(self):
        """Number of local DOF."""
        return self.M.shape[0]

    @property
    def interior(self):
        """Interior local DOF (1-based), increasing."""
        b = {a for a, _ in self.boundary}
        return tuple(k for k in range(1, self.n + 1) if k not in b)

    @property
    def host_dofs(self):
        """The host DOF of the boundary, in boundary order."""
        return tuple(h for _, h in self.boundary)

    @property
    def damped(self):
        return self.C is not None and not self.C.is_zero_matrix

    def impedance(self, w):
        """Y = -w^2 M_A + i w C_A + K_A (Eqs. 26, 36); over QQ_I when damped."""
        w = as_rational(w, "excitation frequency w", positive=True)
        Y = self.K - self.M * (w * w)
        if self.damped:
            Y = Y.convert_to(QQ_I) + self.C.convert_to(QQ_I) * QQ_I(0, w)
        return Y

    def partition(self, w):
        """(Y_II, Y_IB, Y_BI, Y_BB) at w (Eq. 29), boundary in boundary order."""
        Y = self.impedance(w)
        I = [k - 1 for k in self.interior]
        B = [a - 1 for a, _ in self.boundary]
        return Y.extract(I, I), Y.extract(I, B), Y.extract(B, I), Y.extract(B, B)

    def condensation(self, w):
        """S = Y_II^-1 Y_IB at w (interior x boundary, boundary order): u_I = -S x_B (Eq. 34).

        Solved once per w and kept (the last two frequencies): H_BB, the
        interior's numerators and the sensitivities all need it, and for a
        long appendant it is a large exact solve.

        Raises
        ------
        ResonanceError
            Y_II is singular: the interior, clamped at the boundary, resonates.
        """
        w = as_rational(w, "excitation frequency w", positive=True)
        if w not in self._condensed:
            YII, YIB, _, _ = self.partition(w)
            S = solve(YII, YIB, what=f"Y_II of {self.name} at w={w} rad/s (its interior, clamped at the "
                                     "boundary, resonates: H_BB is unbounded)")
            while len(self._condensed) >= 2:
                self._condensed.pop(next(iter(self._condensed)))
            self._condensed[w] = S
        return self._condensed[w]

    def scaled(self, beta):
        """The appendant with beta M_A, beta K_A, beta C_A (Eq. 37), beta > 0."""
        beta = as_rational(beta, "scale beta", positive=True)
        props = tuple((k, v * beta if k in _SCALED else v) for k, v in self.properties)
        return replace(self, M=self.M * beta, K=self.K * beta,
                       C=None if self.C is None else self.C * beta, properties=props)

    def scaled_values(self):
        """The defining values that scale with beta, as (name, base) pairs."""
        return tuple((k, v) for k, v in self.properties if k in _SCALED)

    def value(self, name):
        """The defining value ``name`` (e.g. ``"EI"``), or InputError."""
        for k, v in self.properties:
            if k == name:
                return v
        raise InputError(f"{self.name} has no property {name!r}")


def _pairs(boundary, name):
    """The (local, host) pairs of a boundary as ints (NumPy integers too), each checked."""
    from ... import _args

    out = []
    for item in _args.sequence(boundary, f"{name}: boundary", "a sequence of (local, host) DOF pairs"):
        pair = _args.sequence(item, f"{name}: boundary entry", "a (local, host) DOF pair")
        if len(pair) != 2:
            raise InputError(f"{name}: boundary entry {item!r} is not a (local, host) DOF pair")
        a, b = (_args.integer(v, f"{name}: boundary DOF") for v in pair)
        if b < 1:
            raise UnknownDOFError(f"{name}: host DOF {b} is not a DOF (DOF are numbered from 1)")
        out.append((a, b))
    return tuple(out)

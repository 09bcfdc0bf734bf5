"""Method 2: local modification with appendant systems (paper Eqs. 19-35).

An *appendant* is any structure with exact M_A, K_A (optionally C_A) whose DOF
are split into interior DOF I and boundary DOF B, each boundary DOF attached
rigidly to one DOF of the host.  At the excitation frequency w its impedance
is Y = -w^2 M_A + i w C_A + K_A (Eq. 36), partitioned as in Eq. 29, and it acts
on the host only through its boundary impedance (Eq. 33, a Schur complement)

    H_BB = Y_BB - Y_BI Y_II^-1 Y_IB.

Several appendants combine into one H over the union of their boundary DOF by
adding their H_BB (Eq. 23).  With R the host receptance, w = (R f)[B] and
G = R[B, B] H, the boundary response solves x_B + G x_B = w (Eq. 25); then
x = R f - R[:, B] H x_B (Eq. 24) and u_I = -Y_II^-1 Y_IB x_B (Eq. 34).

The host is a :class:`~antires_sym.impedance.Receptance`: it solves Z(w) once
for R f and caches every receptance column it is asked for, so coupling other
appendants on the same boundary DOF solves nothing new on the host
(``Receptance.solves`` counts the right-hand sides).  Everything after that is
of boundary-plus-interior size.

The coupled solve here does not form Y_II^-1: it solves the bordered system

    [ I + R_BB sum E^T Y_BB E    R_BB E^T Y_BI ] [x_B]   [w]
    [ Y_IB E                     Y_II          ] [u_I] = [0]

(E maps an appendant's boundary onto the union B; one block row and column per
appendant), which is Eqs. 25 and 30 together.  Eliminating u_I gives Eq. 25,
so the two are the same equations when every Y_II is invertible, and the
bordered form also covers an appendant whose interior resonates at w (a tuned
absorber: Y_II = 0, H_BB unbounded, x_B = 0).  Its determinant is
det(Z_coupled) / det(Z) = det(I + R H) prod det(Y_II): it vanishes exactly
when the coupled structure resonates (Eq. 35), and that raises
:class:`~antires_sym.errors.ResonanceError`.

The coupled natural frequencies come from the assembled coupled structure
(:func:`assemble_coupled`): det(K - lambda M) is, up to a constant, the
polynomial det(I + R H) det(Z) det(Y_II) in lambda = w^2.  Units: lb, ft, s.
"""

from dataclasses import dataclass, replace
from numbers import Integral

import flint
import mpmath
from sympy import QQ, QQ_I, Poly, Symbol
from sympy.polys.matrices import DomainMatrix

from .. import fe
from ..display import Result, cell, jsonable
from ..errors import InputError, InvalidValueError, NotSupportedError, UnknownDOFError
from ..impedance import solve
from ..model import Structure
from ..rational import as_rational
from ..roots import compare, isolate, refine, rounded

__all__ = [
    "Appendant",
    "beam",
    "absorber",
    "point_mass",
    "spring",
    "beam_length",
    "boundary_impedance",
    "combine",
    "couple",
    "is_host",
    "CoupledResponse",
    "assemble_coupled",
    "characteristic_polynomial",
    "natural_frequencies",
    "NaturalFrequency",
    "lam",
]

lam = Symbol("lambda")
"""lambda = w^2, the variable of the coupled characteristic polynomial."""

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


# -- built-in appendants ---------------------------------------------------------

def _node_pairs(host):
    """Map (w DOF, theta DOF) -> signed coordinate along the host's beam lines.

    Coordinates are found by walking the beam elements (node 1 -> node 2 adds
    the element length L); one coordinate system per connected line.
    """
    edges = {}
    for e in host.elements:
        if e.kind != "beam" or len(e.dofs) != 4:
            continue
        L = dict(e.properties).get("L")
        if L is None:
            continue
        a, b = tuple(e.dofs[:2]), tuple(e.dofs[2:])
        edges.setdefault(a, []).append((b, L))
        edges.setdefault(b, []).append((a, -L))
    return edges


def _pairs(boundary, name):
    """The (local, host) pairs of a boundary as ints (NumPy integers too), each checked."""
    from .. import _args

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


def _end(host, end):
    """A beam end as a (w, theta) pair of host DOF, checked."""
    from .. import _args

    if not hasattr(host, "dof_index"):
        _args.structure(host, "host")
    try:
        pair = tuple(_args.integer(d, "beam end DOF") for d in _args.sequence(end, "beam end"))
    except InputError:
        raise InputError(f"a beam end must be a (w, theta) pair of host DOF, got {end!r}") from None
    if len(pair) != 2:
        raise InputError(f"a beam end must be a (w, theta) pair of host DOF, got {end!r}")
    for d in pair:
        host.dof_index(d)
    return pair


MAX_BEAM_ELEMENTS = 2000
"""The most elements of one beam appendant (2 (n + 1) local DOF, dense exact matrices): the CLI's bound too."""


def beam_length(host, end1, end2):
    """Distance along the host's beam line between two host nodes.

    ``end1``, ``end2`` are ``(w, theta)`` pairs of host DOF (1-based) that are
    nodes of the host's beam elements (the element table).  Returns
    ``(L, first, second)`` with L > 0 exact and the two ends ordered along
    the host's axis, so that the attached beam's rotations are the host's.

    Examples
    --------
    >>> from antires_sym.models import helicopter
    >>> beam_length(helicopter(), (37, 38), (29, 30))
    (16, (29, 30), (37, 38))
    """
    ends = [_end(host, end1), _end(host, end2)]
    edges = _node_pairs(host)
    for pair in ends:
        if pair not in edges:
            raise InputError(
                f"beam end {pair[0]},{pair[1]} is not a host node: (w, theta) DOF of one node of the "
                f"host's beam elements are expected (e.g. 29,30; the w DOF first)")
    if ends[0] == ends[1]:
        raise InputError(f"both beam ends are host node {ends[0][0]},{ends[0][1]}: the beam has no length")
    x = {ends[0]: QQ(0)}
    todo = [ends[0]]
    while todo:
        a = todo.pop()
        for b, L in edges[a]:
            if b not in x:
                x[b] = x[a] + L
                todo.append(b)
    if ends[1] not in x:
        raise InputError(f"host nodes {ends[0]} and {ends[1]} are not on one beam line of {host.name}")
    d = x[ends[1]]
    return (abs(d), ends[0], ends[1]) if d > 0 else (abs(d), ends[1], ends[0])


def beam(host, end1, end2, n_elements, EI, mass, mass_model="consistent", *, name=None, length=None):
    """A uniform beam rigidly attached between two host nodes (paper Fig. 4).

    w and theta are shared with the host at both ends; the beam's length is
    the host's distance between the two nodes, split into ``n_elements``
    equal elements, which gives 2 (n_elements - 1) interior DOF.

    Parameters
    ----------
    host : Structure
        The host, for its element table (node pairs and lengths).
    end1, end2 : (int, int)
        Host ``(w, theta)`` DOF of the two ends, e.g. ``(29, 30)``, ``(37, 38)``.
    n_elements : int
        Number of beam elements, >= 1.
    EI, mass : rational-like
        Bending stiffness (lb ft^2) and mass per length (slug/ft), > 0.
    mass_model : str
        One of :data:`antires_sym.fe.MASS_MODELS`.
    length : rational-like, optional
        The beam's length (ft), for a host without an element table (a matrix
        model, measured receptances): the ends are then taken in the order
        given, ``end1`` at x = 0, and their rotations must be measured about
        the same axis.  By default the length is the host's distance between
        the two nodes (:func:`beam_length`).

    Examples
    --------
    >>> from antires_sym.models import helicopter
    >>> b = beam(helicopter(), (29, 30), (37, 38), 4, "3e7", "0.5")
    >>> b.n, b.interior, b.host_dofs
    (10, (3, 4, 5, 6, 7, 8), (29, 30, 37, 38))
    >>> beam(helicopter(), (29, 30), (37, 38), 4, "3e7", "0.5", length=16) == b
    True
    """
    from .. import _args

    if isinstance(n_elements, bool) or not isinstance(n_elements, Integral) or not 1 <= n_elements <= MAX_BEAM_ELEMENTS:
        raise InvalidValueError(f"the number of beam elements must be an integer >= 1 (at most "
                                f"{MAX_BEAM_ELEMENTS}), got {n_elements!r}")
    n_elements = int(n_elements)
    if not isinstance(mass_model, str):
        raise InputError(f"mass_model must be one of {', '.join(fe.MASS_MODELS)}, got {mass_model!r}")
    if not hasattr(host, "dof_index"):
        _args.structure(host, "host")
    EI = as_rational(EI, "beam EI", positive=True, bounded=True)
    mass = as_rational(mass, "beam mass per length", positive=True, bounded=True)
    if mass_model not in fe.MASS_MODELS:
        raise InputError(f"unknown mass model {mass_model!r}; choose one of {', '.join(fe.MASS_MODELS)}")
    if length is None:
        L, a, b = beam_length(host, end1, end2)
    else:
        L, a, b = as_rational(length, "beam length", positive=True), _end(host, end1), _end(host, end2)
        if a == b:
            raise InputError(f"both beam ends are host DOF {a[0]},{a[1]}: the beam has no length")
    n, Le = n_elements, L / n_elements
    Ke, Me = fe.beam_stiffness(EI, 0, Le), fe.beam_mass(mass, Le, mass_model)
    N = 2 * (n + 1)
    parts = [(list(range(2 * j, 2 * j + 4)),) for j in range(n)]
    K = fe.assemble(N, [(p[0], Ke) for p in parts])
    M = fe.assemble(N, [(p[0], Me) for p in parts])
    labels = tuple(f"beam node {i} {'w' if c == 0 else 'theta'}" for i in range(n + 1) for c in (0, 1))
    boundary = ((1, a[0]), (2, a[1]), (N - 1, b[0]), (N, b[1]))
    name = name or f"beam {a[0]},{a[1]}:{b[0]},{b[1]}"
    props = (("EI", EI), ("m0", mass), ("L", L), ("n_elements", n), ("mass_model", mass_model))
    return Appendant(M, K, boundary, labels=labels, name=name, properties=props)


def absorber(dof, k, m, *, c=None, name=None):
    """A spring-mass absorber on host DOF ``dof``: mass m on a spring k (damper c).

    Local DOF 1 is the absorber mass (interior), local DOF 2 the attachment.
    Undamped and tuned (k/m = w^2) it makes host DOF ``dof`` antiresonant.

    Examples
    --------
    >>> a = absorber(33, k=2000, m=1)
    >>> a.interior, a.host_dofs, dict(a.properties)
    ((1,), (33,), {'k': 2000, 'm': 1})
    >>> boundary_impedance(a, 60).to_Matrix()   # -w^2 m k / (k - w^2 m)
    Matrix([[4500]])
    """
    k = as_rational(k, "absorber stiffness k", positive=True, bounded=True)
    m = as_rational(m, "absorber mass m", positive=True, bounded=True)
    K = fe.spring(k)
    M = DomainMatrix([[m, QQ(0)], [QQ(0), QQ(0)]], (2, 2), QQ)
    C = None if c is None else fe.spring(as_rational(c, "absorber damping c", positive=True, bounded=True))
    props = (("k", k), ("m", m)) + ((("c", C[0, 0].element),) if C is not None else ())
    return Appendant(M, K, ((2, dof),), C=C, labels=("absorber mass w", "absorber attachment"),
                     name=name or f"absorber on DOF {dof}", properties=props)


def point_mass(dof, m, *, name=None):
    """A point mass m on host DOF ``dof`` (no interior DOF).

    Examples
    --------
    >>> boundary_impedance(point_mass(33, 2), 60).to_Matrix()
    Matrix([[-7200]])
    """
    m = as_rational(m, "point mass m", positive=True, bounded=True)
    return Appendant(DomainMatrix([[m]], (1, 1), QQ), DomainMatrix([[QQ(0)]], (1, 1), QQ), ((1, dof),),
                     labels=("point mass",), name=name or f"point mass on DOF {dof}", properties=(("m", m),))


def spring(dof1, k, dof2=None, *, name=None):
    """A linear spring k between host DOF ``dof1`` and ``dof2``, or to ground (``dof2=None``).

    Examples
    --------
    >>> spring(29, 10, 37).host_dofs, spring(29, 10).host_dofs
    ((29, 37), (29,))
    >>> boundary_impedance(spring(29, 10, 37), 60).to_Matrix()
    Matrix([
    [ 10, -10],
    [-10,  10]])
    """
    k = as_rational(k, "spring stiffness k", positive=True, bounded=True)
    if dof2 is None:
        return Appendant(DomainMatrix([[QQ(0)]], (1, 1), QQ), DomainMatrix([[k]], (1, 1), QQ), ((1, dof1),),
                         labels=("spring end",), name=name or f"spring DOF {dof1} to ground",
                         properties=(("k", k),))
    zero = fe.assemble(2, [])
    return Appendant(zero, fe.spring(k), ((1, dof1), (2, dof2)), labels=("spring end 1", "spring end 2"),
                     name=name or f"spring DOF {dof1}-{dof2}", properties=(("k", k),))


# -- boundary impedance and coupling -------------------------------------------------

def boundary_impedance(appendant, w):
    """H_BB = Y_BB - Y_BI Y_II^-1 Y_IB at w (Eq. 33), boundary in boundary order.

    Raises
    ------
    ResonanceError
        When Y_II is singular: the appendant's interior, clamped at its
        boundary, resonates at w (a tuned absorber); H_BB is then unbounded.
        :func:`couple` still solves such a coupling.

    Examples
    --------
    >>> boundary_impedance(absorber(1, k=2, m=1), 1).to_Matrix()
    Matrix([[-2]])
    """
    if not isinstance(appendant, Appendant):
        raise InputError(f"boundary_impedance takes an Appendant (beam, absorber, spring, point_mass), got "
                         f"{appendant!r} (a {type(appendant).__name__})")
    YII, YIB, YBI, YBB = appendant.partition(w)
    if YII.shape[0] == 0:
        return YBB
    return YBB - YBI * appendant.condensation(w)


def _real_or_text(v):
    """A real response entry as itself, a complex one (QQ_I, mpc) as its text."""
    if hasattr(v, "x") and hasattr(v, "y"):
        return v.x if v.y == 0 else str(v)
    if hasattr(v, "imag") and not isinstance(v, (int, float)) and getattr(v, "imag", 0) != 0:
        return str(v)
    return v


def _entries(appendants):
    """Normalize ``appendants`` to ((Appendant, scale or None), ...)."""
    from .. import _args

    out = []
    if isinstance(appendants, Appendant):
        appendants = (appendants,)
    for item in _args.sequence(appendants, "appendants", "a sequence of appendants or (appendant, scale) pairs"):
        if isinstance(item, Appendant):
            out.append((item, None))
            continue
        try:
            a, s = item
        except (TypeError, ValueError):
            raise InputError(f"an appendant or an (appendant, scale) pair is expected, got {item!r}") from None
        if not isinstance(a, Appendant):
            raise InputError(f"an appendant or an (appendant, scale) pair is expected, got {item!r}")
        out.append((a, None if s is None else as_rational(s, f"scale of {a.name}", positive=True)))
    if not out:
        raise InputError("no appendant given")
    return tuple(out)


def _designs(appendants):
    return tuple(a if s is None else a.scaled(s) for a, s in _entries(appendants))


def union_boundary(appendants):
    """Sorted union of the host DOF of the appendants' boundaries (Eq. 23)."""
    return tuple(sorted({h for a in _designs(appendants) for h in a.host_dofs}))


def combine(appendants, w):
    """(B, H): the union B of the boundary DOF and H = sum of the expanded H_BB (Eq. 23).

    ``appendants`` holds :class:`Appendant` objects or ``(appendant, scale)``
    pairs (the appendant with scale x M_A, K_A, C_A).

    Examples
    --------
    >>> B, H = combine([spring(29, 10, 33), (point_mass(33, 1), 2)], 60)
    >>> B, H.to_Matrix()
    ((29, 33), Matrix([
    [ 10,   -10],
    [-10, -7190]]))
    """
    designs = _designs(appendants)
    B = union_boundary(designs)
    pos = {h: i for i, h in enumerate(B)}
    parts = []
    for a in designs:
        parts.append((a, boundary_impedance(a, w)))
    K = QQ_I if any(Hi.domain == QQ_I for _, Hi in parts) else QQ
    rows = [[K.zero] * len(B) for _ in B]
    for a, Hi in parts:
        idx = [pos[h] for h in a.host_dofs]
        local = Hi.convert_to(K).to_list()
        for r, i in enumerate(idx):
            for c, j in enumerate(idx):
                rows[i][j] += local[r][c]
    return B, DomainMatrix(rows, (len(B), len(B)), K)


@dataclass(frozen=True, repr=False)
class CoupledResponse(Result):
    """The response of the host coupled to its appendants at one frequency (Eqs. 24-25, 34).

    Attributes
    ----------
    boundary : tuple of int
        The union B of boundary DOF (host DOF, sorted).
    x_B : list
        Boundary response (exact), in ``boundary`` order.
    x : list
        Host response x (N entries, host DOF order), Eq. 24.
    x0 : list
        The host response without appendants, R f.
    interior : tuple of list
        u_I of each appendant (Eq. 34), in its interior order.
    appendants : tuple of Appendant
        The designs coupled (scales applied).
    determinant : QQ or QQ_I element
        det(bordered system) = det(Z_coupled) / det(Z(w)) = det(I + R H) prod det(Y_II).
    w : QQ
    """

    boundary: tuple
    x_B: list
    x: list
    x0: list
    interior: tuple
    appendants: tuple
    determinant: object
    w: object
    _host: object = None

    def _summary(self):
        return f"{len(self.x)} host DOF with {', '.join(a.name for a in self.appendants)} at w = {self.w}"

    def _rows(self):
        return [{"dof": k, "original": a, "modified": b} for k, (a, b) in enumerate(zip(self.x0, self.x), 1)]

    def to_dict(self):
        """JSON-ready: w, boundary, the host response before and after (exact numbers where real)."""
        return {"w": jsonable(self.w), "boundary": list(self.boundary),
                "appendants": [a.to_dict() for a in self.appendants],
                "x0": [jsonable(_real_or_text(v)) for v in self.x0], "x": [jsonable(_real_or_text(v)) for v in self.x]}

    def plot(self, **kwargs):
        """The original and modified response per DOF and the percent reduction (a Figure)."""
        from ..plots import coupled_figure

        return coupled_figure(self, **kwargs)

    def full(self):
        """Host response followed by every appendant's interior: the assembled DOF order."""
        return list(self.x) + [v for u in self.interior for v in u]

    def H(self):
        """The combined H over ``boundary`` (Eq. 23); ResonanceError if an interior resonates."""
        return combine(self.appendants, self.w)[1]

    def characteristic(self):
        """det(I + R H) at w (Eq. 35): zero exactly when the coupled structure resonates."""
        B, H = combine(self.appendants, self.w)
        RBB = self._host.columns(B).extract([d - 1 for d in B], list(range(len(B))))
        K = RBB.domain.unify(H.domain)
        G = RBB.convert_to(K) * H.convert_to(K)
        return (DomainMatrix.eye(len(B), K) + G).det()


def is_host(host):
    """True when ``host`` follows the host protocol of Methods 2 and 3.

    The protocol (written once in :class:`~antires_sym.impedance.ColumnCache`):
    ``host.w`` (rad/s, exact), ``host.response()`` (R f, N x 1),
    ``host.columns(dofs)`` (R[:, dofs], 1-based DOF) and ``host.structure``
    (``N``, ``dof_index``, ``labels``, ``name``, ``damped``).  Methods 2 and 3
    use nothing else, so a host need not be a model: measured receptances
    serve as well.

    >>> from antires_sym.models import helicopter
    >>> from antires_sym.impedance import Receptance
    >>> is_host(Receptance(helicopter(), 60)), is_host(helicopter())
    (True, False)
    """
    return all(hasattr(host, name) for name in ("w", "response", "columns", "structure"))


def couple(host, appendants):
    """Couple ``appendants`` to the host and solve (Eqs. 24-25, 30, 34).

    Parameters
    ----------
    host : Receptance
        The host solved once at w (``Receptance(structure, w)``): its R f and
        receptance columns are cached and reused by every later coupling.  Any
        object of the host protocol (:func:`is_host`) will do, e.g. measured
        receptances (:class:`~antires_sym.hosts.measured.MeasuredReceptance`).
    appendants : sequence
        :class:`Appendant` objects or ``(appendant, scale)`` pairs.

    Returns
    -------
    CoupledResponse

    Raises
    ------
    UnknownDOFError
        A boundary DOF is not a host DOF.
    ResonanceError
        The coupled structure resonates at w (the coupled impedance is singular).

    Examples
    --------
    >>> from antires_sym.models import helicopter
    >>> from antires_sym.impedance import Receptance
    >>> host = Receptance(helicopter(), 60)
    >>> r = couple(host, [absorber(33, k=3600, m=1)])
    >>> r.x[32]
    0
    >>> n = host.solves
    >>> r2 = couple(host, [absorber(33, k=3000, m=1)])
    >>> host.solves == n
    True
    """
    if not is_host(host):
        raise InputError(f"the host must be a Receptance (the host solved at w) or another object of the host "
                         f"protocol (w, response(), columns(dofs), structure), got {type(host).__name__}")
    designs = _designs(appendants)
    s = host.structure
    for a in designs:
        for h in a.host_dofs:
            try:
                s.dof_index(h)
            except UnknownDOFError:
                raise UnknownDOFError(f"{a.name} is attached to DOF {h!r}, which is not a DOF of {s.name} "
                                      f"(DOF are 1..{s.N})") from None
    w = host.w
    B = union_boundary(designs)
    nB = len(B)
    pos = {h: i for i, h in enumerate(B)}
    x0 = host.response()
    RB = host.columns(B)                                  # N x nB, cached in the host
    RBB = RB.extract([d - 1 for d in B], list(range(nB)))
    parts = [a.partition(w) for a in designs]
    K = x0.domain
    for P in parts:
        for Y in P:
            K = K.unify(Y.domain)
    # bordered system: unknowns [x_B, u_I(1), u_I(2), ...]
    sizes = [P[0].shape[0] for P in parts]
    n = nB + sum(sizes)
    A = [[K.zero] * n for _ in range(n)]
    for i in range(nB):
        A[i][i] = K.one
    R = RBB.convert_to(K).to_list()
    off = nB
    for a, (YII, YIB, YBI, YBB), nI in zip(designs, parts, sizes):
        idx = [pos[h] for h in a.host_dofs]
        YBBl, YBIl = YBB.convert_to(K).to_list(), YBI.convert_to(K).to_list()
        YIBl, YIIl = YIB.convert_to(K).to_list(), YII.convert_to(K).to_list()
        for i in range(nB):
            Ri = R[i]
            for r, p in enumerate(idx):  # R_BB E^T Y_BB E and R_BB E^T Y_BI
                if Ri[p] == 0:
                    continue
                for c, q in enumerate(idx):
                    A[i][q] += Ri[p] * YBBl[r][c]
                for c in range(nI):
                    A[i][off + c] += Ri[p] * YBIl[r][c]
        for r in range(nI):
            for c, q in enumerate(idx):
                A[off + r][q] += YIBl[r][c]
            for c in range(nI):
                A[off + r][off + c] += YIIl[r][c]
        off += nI
    Am = DomainMatrix(A, (n, n), K)
    wB = [row[0] for row in x0.convert_to(K).extract([d - 1 for d in B], [0]).to_list()]
    rhs = DomainMatrix([[v] for v in wB] + [[K.zero] for _ in range(n - nB)], (n, 1), K)
    names = ", ".join(a.name for a in designs)
    X = solve(Am, rhs, what=f"the coupled impedance of {s.name} with {names} at w={w} rad/s")
    Xl = [row[0] for row in X.to_list()]
    xB = Xl[:nB]
    # host force of the appendants: f = sum E^T (Y_BB E x_B + Y_BI u_I); x = R f0 - R[:, B] f
    f = [K.zero] * nB
    off = nB
    interior = []
    for a, (_YII, _YIB, YBI, YBB), nI in zip(designs, parts, sizes):
        idx = [pos[h] for h in a.host_dofs]
        u = Xl[off:off + nI]
        YBBl, YBIl = YBB.convert_to(K).to_list(), YBI.convert_to(K).to_list()
        for r, p in enumerate(idx):
            f[p] += sum((YBBl[r][c] * xB[q] for c, q in enumerate(idx)), K.zero) \
                + sum((YBIl[r][c] * u[c] for c in range(nI)), K.zero)
        interior.append(u)
        off += nI
    fm = DomainMatrix([[v] for v in f], (nB, 1), K)
    x = x0.convert_to(K) - RB.convert_to(K) * fm
    return CoupledResponse(
        boundary=B, x_B=xB, x=[row[0] for row in x.to_list()],
        x0=[row[0] for row in x0.to_list()], interior=tuple(interior),
        appendants=designs, determinant=Am.det(), w=w, _host=host)


# -- the assembled coupled structure and its natural frequencies ------------------

def assemble_coupled(structure, appendants):
    """The host and its appendants assembled into one :class:`Structure`.

    Host DOF keep their numbers 1..N; the interior DOF of each appendant follow,
    appendant by appendant, in interior order (the order of
    :meth:`CoupledResponse.full`).  The load stays on the host.  This is the
    direct route that Method 2 avoids; it is what the tests check Method 2/3
    against, and what :func:`natural_frequencies` uses.

    Examples
    --------
    >>> from antires_sym.models import helicopter
    >>> S = assemble_coupled(helicopter(), [absorber(33, 10, 1)])
    >>> S.N, S.labels[-1]
    (45, 'absorber on DOF 33: absorber mass w')
    """
    from .. import _args

    _args.structure(structure)
    designs = _designs(appendants)
    N = structure.N
    for a in designs:
        for h in a.host_dofs:
            structure.dof_index(h)
    total = N + sum(len(a.interior) for a in designs)
    maps, off = [], N
    for a in designs:
        gl = {}
        for loc, h in a.boundary:
            gl[loc] = h - 1
        for loc in a.interior:
            gl[loc] = off
            off += 1
        maps.append([gl[k] for k in range(1, a.n + 1)])

    def grow(A, pick):
        rows = [[QQ(0)] * total for _ in range(total)]
        if A is not None:
            for i, row in enumerate(A.to_list()):
                rows[i][:N] = row
        for a, m in zip(designs, maps):
            Aa = pick(a)
            if Aa is None:
                continue
            loc = Aa.to_list()
            for r, i in enumerate(m):
                for c, j in enumerate(m):
                    rows[i][j] += loc[r][c]
        return DomainMatrix(rows, (total, total), QQ)

    damped = structure.C is not None or any(a.C is not None for a in designs)
    names = [a.name for a in designs]  # two appendants of one name (two equal absorbers): numbered apart
    names = [f"{n} #{names[:i].count(n) + 1}" if names.count(n) > 1 else n for i, n in enumerate(names)]
    labels = tuple(structure.labels) + tuple(
        f"{name}: {a.labels[k - 1]}" for a, name in zip(designs, names, strict=True) for k in a.interior)
    f = structure.f.to_list() + [[QQ(0)] for _ in range(total - N)]
    return Structure(
        M=grow(structure.M, lambda a: a.M), K=grow(structure.K, lambda a: a.K),
        f=DomainMatrix(f, (total, 1), QQ),
        C=grow(structure.C, lambda a: a.C) if damped else None,
        labels=labels, elements=structure.elements,
        name=f"{structure.name} + {', '.join(a.name for a in designs)}", units=structure.units)


def characteristic_polynomial(structure, appendants=()):
    """P(lambda), lambda = w^2, with det(K - lambda M) = c P(lambda), c != 0, exact.

    For the coupled structure (host plus ``appendants``; the host alone when
    none is given).  DOF without mass (zero rows of M: rotations of a lumped
    or no-rotary beam, a spring end) are condensed statically first, which is
    exact: det(K - lambda M) = det(K_bb) det(K_c - lambda M_aa).  P is the
    characteristic polynomial of M_aa^-1 K_c (monic).  Undamped only.

    Examples
    --------
    >>> from sympy import QQ
    >>> from sympy.polys.matrices import DomainMatrix
    >>> host = Structure(M=DomainMatrix([[QQ(1)]], (1, 1), QQ), K=DomainMatrix([[QQ(5)]], (1, 1), QQ),
    ...                  f=DomainMatrix([[QQ(1)]], (1, 1), QQ))
    >>> characteristic_polynomial(host, [absorber(1, 2, "0.5")]).as_expr()
    lambda**2 - 11*lambda + 20
    """
    from .. import _args

    _args.structure(structure)
    s = assemble_coupled(structure, appendants) if appendants else structure
    if s.damped:
        raise NotSupportedError("coupled natural frequencies of a damped structure (a quadratic eigenproblem)")
    Ml = s.M.to_list()
    massless = [i for i, row in enumerate(Ml) if all(v == 0 for v in row)]
    keep = [i for i in range(s.N) if i not in set(massless)]
    Kaa = s.K.extract(keep, keep)
    if massless:
        Kbb = s.K.extract(massless, massless)
        Kab = s.K.extract(keep, massless)
        X = solve(Kbb, Kab.transpose(), what=f"the stiffness of the massless DOF of {s.name}")
        Kaa = Kaa - Kab * X
    Maa = s.M.extract(keep, keep)
    Minv_K = solve(Maa, Kaa, what=f"the mass matrix of {s.name}")
    c = Minv_K.charpoly()  # descending
    return Poly.from_list([QQ(v) for v in c], lam, domain=QQ)


@dataclass(frozen=True, repr=False)
class NaturalFrequency(Result):
    """One natural frequency: lambda = w^2 certified, w in rad/s and Hz to dps digits."""

    lam: object
    omega: object
    hz: object
    multiplicity: int
    omega_enclosure: object = None
    """An Arb ball that contains the true w = sqrt(lambda), rad/s (from lambda's ball)."""
    hz_enclosure: object = None
    """An Arb ball that contains w / (2 pi), Hz."""

    @property
    def rigid(self):
        """True for a rigid-body mode (lambda = 0 exactly)."""
        return self.lam.exact is not None and self.lam.exact == 0

    def _summary(self):
        mult = f" x{self.multiplicity}" if self.multiplicity > 1 else ""
        return f"{cell(self.omega)} rad/s ({cell(self.hz)} Hz){mult}"

    def _row(self):
        return {"w (rad/s)": self.omega, "Hz": self.hz, "multiplicity": self.multiplicity, "rigid": self.rigid}

    def to_dict(self):
        return jsonable(self._row())


def natural_frequencies(structure, appendants=(), dps=30):
    """Natural frequencies of the coupled structure, ascending (Eq. 35).

    The real nonnegative roots lambda of :func:`characteristic_polynomial`,
    certified, and w = sqrt(lambda) (rad/s), w / (2 pi) (Hz) at ``dps`` digits.

    Examples
    --------
    >>> from antires_sym.models import helicopter
    >>> [mpmath.nstr(nf.omega, 6) for nf in natural_frequencies(helicopter(), dps=10)[:3]]
    ['0.0', '25.3195', '30.0']
    """
    from .. import _args

    dps = _args.dps(dps)
    P = characteristic_polynomial(structure, appendants)
    out = []
    for r in isolate(P, dps):
        if not r.is_real or compare(r, 0) < 0:  # decided exactly
            continue  # not expected for symmetric M > 0, K >= 0; kept out of the list
        with flint.ctx.workprec(int(dps * 3.33) + 64):
            om_ball = r.enclosure.real.nonnegative_part().sqrt()
            hz_ball = om_ball / (2 * flint.arb.pi())

        def omega_at(d, r=r):
            if r.exact is not None:  # at the working precision, not the dps of r's ball
                return flint.arb(flint.fmpq(int(r.exact.numerator), int(r.exact.denominator))).sqrt()
            return (r if d <= r.dps else refine(r, d)).enclosure.real.nonnegative_part().sqrt()

        # correctly rounded to dps digits from refined balls (sqrt of the dps-digit lambda is rounded twice)
        om_text = rounded(omega_at, dps)
        hz_text = rounded(lambda d: omega_at(d) / (2 * flint.arb.pi()), dps)
        with mpmath.workdps(dps + 10):
            om, hz = mpmath.mpf(om_text), mpmath.mpf(hz_text)
        out.append(NaturalFrequency(r, om, hz, r.multiplicity, om_ball, hz_ball))
    return tuple(out)

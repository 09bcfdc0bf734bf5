"""The built-in appendants: a beam between two host nodes, an absorber, a point mass, a grounded spring.
"""

from numbers import Integral

from sympy import QQ
from sympy.polys.matrices import DomainMatrix

from ... import fe
from ...errors import InputError, InvalidValueError
from ...rational import as_rational
from .system import Appendant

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


def _end(host, end):
    """A beam end as a (w, theta) pair of host DOF, checked."""
    from ... import _args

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
    from ... import _args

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
    >>> from antires_sym.methods.appendant import boundary_impedance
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
    >>> from antires_sym.methods.appendant import boundary_impedance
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
    >>> from antires_sym.methods.appendant import boundary_impedance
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

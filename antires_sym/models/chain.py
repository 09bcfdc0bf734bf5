"""Beam chains and other element-table structures, assembled sparsely over QQ.

The helicopter model (:mod:`.helicopter`) is one fixed structure; this module
builds any structure from an element table: beam elements along a chain of
nodes, springs, dampers, point masses.  Matrices are assembled as *sparse*
DomainMatrix (SymPy's SDM, a dict of dicts over QQ), so a chain of thousands
of DOF costs memory in proportion to its nonzeros, and the banded exact solve
(:mod:`antires_sym.banded`) and the sparse float path
(:mod:`antires_sym.sparse`) can use the structure directly.

A node is a pair ``(w, theta)`` of 1-based DOF numbers; DOF number ``0``
means *fixed* (clamped, grounded): the element matrices lose those rows and
columns.  ``beam_chain`` generates the common case, a uniform chain.
"""

from sympy import QQ
from sympy.polys.matrices import DomainMatrix

from .. import fe
from ..errors import InputError, InvalidValueError, UnknownDOFError
from ..model import Element, Structure
from ..rational import as_rational

__all__ = ["sparse_matrix", "sparse_vector", "beam_elements", "from_elements", "beam_chain"]


def sparse_matrix(N, parts):
    """Assemble an N x N sparse DomainMatrix over QQ from ``(dofs, matrix)`` pairs.

    ``dofs`` are 0-based indices; ``matrix`` is a DomainMatrix or a list of
    lists.  Entries that cancel to zero are dropped.

    Examples
    --------
    >>> A = sparse_matrix(3, [((0, 1), fe.spring(2)), ((1, 2), fe.spring(3))])
    >>> A.rep.fmt, A.to_Matrix().tolist()
    ('sparse', [[2, -2, 0], [-2, 5, -3], [0, -3, 3]])
    """
    rows, lists, zero = {}, {}, QQ(0)
    for dofs, Me in parts:
        if isinstance(Me, DomainMatrix):  # elements of a uniform chain share one matrix object
            local = lists.get(id(Me))
            if local is None:
                local = lists[id(Me)] = (Me, Me.to_list())
            local = local[1]
        else:
            local = Me
        for a, i in enumerate(dofs):
            row, lrow = rows.setdefault(i, {}), local[a]
            for b, j in enumerate(dofs):
                v = lrow[b]
                if v:
                    row[j] = row.get(j, zero) + v
    clean = {}
    for i, row in rows.items():
        r = {j: v for j, v in row.items() if v}
        if r:
            clean[i] = r
    return DomainMatrix(clean, (N, N), QQ)


def sparse_vector(N, parts):
    """An N x 1 sparse DomainMatrix over QQ from ``(dofs, values)`` pairs (0-based)."""
    col = {}
    for dofs, values in parts:
        for i, v in zip(dofs, values, strict=True):
            col[i] = col.get(i, QQ(0)) + as_rational(v, "load")
    return DomainMatrix({i: {0: v} for i, v in col.items() if v}, (N, 1), QQ)


def _restrict(Me, keep):
    rows = Me.to_list()
    return DomainMatrix([[rows[a][b] for b in keep] for a in keep], (len(keep), len(keep)), QQ)


def _values(name, value, n):
    """A scalar for every element, or a list of one value per element."""
    if isinstance(value, (list, tuple)):
        if len(value) != n:
            raise InputError(f"{name} lists {len(value)} values for {n} elements")
        return list(value)
    return [value] * n


def beam_elements(nodes, EI1, EI2, L, m0, *, first=1, mass_model="consistent", name="beam"):
    """Beam elements along a chain of nodes.

    Parameters
    ----------
    nodes : sequence of (int, int)
        ``(w, theta)`` DOF of each node, 1-based, ``0`` for a fixed DOF; n + 1
        nodes give n elements, element j joining nodes j and j + 1.
    EI1, EI2, L, m0 : rational-like or list
        Per element (a list) or for all (a scalar): EI(xi) = EI1 + EI2 xi,
        length, mass per length (paper Table 1 notation).
    first : int
        Number of the first element; the others follow consecutively.
    mass_model : str
        One of :data:`antires_sym.fe.MASS_MODELS`.
    name : str
        Used in messages.

    Returns
    -------
    tuple of Element
        Each with its free DOF only (fixed rows and columns removed).
    """
    try:
        nodes = [tuple(int(d) for d in nd) for nd in nodes]
    except (TypeError, ValueError):
        raise InputError(f"{name}: nodes must be (w, theta) pairs of DOF numbers, got {nodes!r}") from None
    for nd in nodes:
        if len(nd) != 2 or any(d < 0 for d in nd):
            raise InputError(f"{name}: node {nd} must be a (w, theta) pair of DOF numbers >= 0 (0 = fixed)")
    n = len(nodes) - 1
    if n < 1:
        raise InputError(f"{name}: a beam chain needs at least two nodes, got {len(nodes)}")
    cols = [_values(f"{name}: {k}", v, n) for k, v in (("EI1", EI1), ("EI2", EI2), ("L", L), ("m0", m0))]
    cache, out, seen = {}, [], {}
    for j in range(n):
        raw = tuple(c[j] for c in cols)
        try:
            vals = seen.get(raw)
        except TypeError:  # an unhashable value: converted below, and rejected there
            vals = None
        if vals is None:
            vals = tuple(as_rational(v, f"{name}: {k} of element {first + j}", bounded=True)
                         for v, k in zip(raw, ("EI1", "EI2", "L", "m0"), strict=True))
            try:
                seen[raw] = vals
            except TypeError:
                pass
        key = vals
        if key not in cache:
            try:
                cache[key] = (fe.beam_stiffness(vals[0], vals[1], vals[2]), fe.beam_mass(vals[3], vals[2], mass_model))
            except InvalidValueError as exc:
                raise InvalidValueError(f"{name}, element {first + j}: {exc}") from None
        Ke, Me = cache[key]
        dofs = nodes[j] + nodes[j + 1]
        keep = [a for a, d in enumerate(dofs) if d != 0]
        if not keep:
            raise InputError(f"{name}, element {first + j}: every DOF is fixed")
        free = [dofs[a] for a in keep]
        if len(set(free)) != len(free):  # a node joined to itself, or one DOF used twice
            twice = sorted({d for d in free if free.count(d) > 1})
            raise InputError(f"{name}, element {first + j}: joins node {nodes[j]} to node {nodes[j + 1]}, "
                             f"which share DOF {', '.join(map(str, twice))}: a beam element needs two distinct nodes")
        if len(keep) < 4:
            Ke, Me = _restrict(Ke, keep), _restrict(Me, keep)
        props = tuple(zip(("EI1", "EI2", "L", "m0"), vals, strict=True))
        out.append(Element(first + j, tuple(dofs[a] for a in keep), Ke, Me, props))
    return tuple(out)


def from_elements(N, elements, f, *, C_parts=(), labels=None, name="structure"):
    """The :class:`Structure` with K = sum of element stiffnesses, M = sum of element masses.

    ``f`` is a list of ``(dof, value)`` pairs (1-based); ``C_parts`` are
    ``(dofs, matrix)`` pairs with 1-based DOF.
    """
    for e in elements:
        for d in e.dofs:
            if not 1 <= d <= N:
                raise UnknownDOFError(f"element {e.number} of {name} names DOF {d}; DOF are 1..{N}")
    K = sparse_matrix(N, [([d - 1 for d in e.dofs], e.stiffness) for e in elements])
    M = sparse_matrix(N, [([d - 1 for d in e.dofs], e.mass) for e in elements])
    for dof, _ in f:
        if isinstance(dof, bool) or not isinstance(dof, int) or not 1 <= dof <= N:
            raise UnknownDOFError(f"a load of {name} names DOF {dof!r}; DOF are 1..{N}")
    fv = sparse_vector(N, [([d - 1 for d, _ in f], [v for _, v in f])])
    C = sparse_matrix(N, [([d - 1 for d in dofs], Ce) for dofs, Ce in C_parts]) if C_parts else None
    return Structure(M=M, K=K, f=fv, C=C, labels=labels, elements=tuple(elements), name=name)


def beam_chain(n_elements, EI1="1500000", EI2=0, L=4, m0=1, *, clamped=True, load="tip", q=1,
               mass_model="consistent", name=None):
    """A uniform beam chain of ``n_elements`` elements (a cantilever by default).

    Node i (i = 0..n) has DOF (w, theta) = (2i - 1, 2i) when clamped (node 0
    is fixed, N = 2n), (2i + 1, 2i + 2) when free-free (N = 2n + 2).

    Parameters
    ----------
    load : {"tip", "uniform"}
        A unit force q at the last node's w, or a uniform line load q
        (consistent nodal loads) on every element.

    Examples
    --------
    >>> s = beam_chain(3)
    >>> s.N, [e.dofs for e in s.elements]
    (6, [(1, 2), (1, 2, 3, 4), (3, 4, 5, 6)])
    """
    if isinstance(n_elements, bool) or not isinstance(n_elements, int) or n_elements < 1:
        raise InvalidValueError(f"n_elements must be an integer >= 1, got {n_elements!r}")
    off = -1 if clamped else 1
    nodes = [(0, 0)] if clamped else [(1, 2)]
    nodes += [(2 * i + off, 2 * i + off + 1) for i in range(1, n_elements + 1)]
    N = 2 * n_elements + (0 if clamped else 2)
    elements = beam_elements(nodes, EI1, EI2, L, m0, mass_model=mass_model, name="beam chain")
    if load == "tip":
        f = [(nodes[-1][0], as_rational(q, "q"))]
    elif load == "uniform":
        acc = {}
        Lq = as_rational(L, "L")
        for a, b in zip(nodes[:-1], nodes[1:], strict=True):
            for d, v in zip(a + b, fe.line_load(q, Lq), strict=True):
                if d:
                    acc[d] = acc.get(d, QQ(0)) + v
        f = sorted(acc.items())
    else:
        raise InputError(f"load must be 'tip' or 'uniform', got {load!r}")
    labels = tuple(f"node {i} {c}" for i in range(0 if not clamped else 1, n_elements + 1) for c in ("w", "theta"))
    kind = "cantilever" if clamped else "free-free beam"
    return from_elements(N, elements, f, labels=labels,
                         name=name or f"{kind} of {n_elements} elements ({N} DOF)")

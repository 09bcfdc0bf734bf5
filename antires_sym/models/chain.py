"""Beam chains and other element-table structures, assembled sparsely over QQ.

The helicopter model (:mod:`.helicopter`) is one fixed structure; this module
builds any structure from an element table: beam elements along a chain of
nodes, springs, dampers, point masses.  Matrices are assembled as *sparse*
DomainMatrix (SymPy's SDM, a dict of dicts over QQ), so a chain of thousands
of DOF costs memory in proportion to its nonzeros, and the banded exact solve
(:mod:`antires_sym.engines.banded`) and the sparse float path
(:mod:`antires_sym.engines.sparse`) can use the structure directly.

A node is a pair ``(w, theta)`` of 1-based DOF numbers; DOF number ``0``
means *fixed* (clamped, grounded): the element matrices lose those rows and
columns.  ``beam_chain`` generates the common case, a uniform chain.
"""

from collections.abc import Sequence

from sympy import QQ
from sympy.polys.matrices import DomainMatrix

from .. import fe
from ..errors import InputError, InvalidValueError, UnknownDOFError
from ..model import Element, Structure
from ..rational import as_rational

__all__ = ["sparse_matrix", "sparse_vector", "beam_elements", "from_elements", "beam_chain", "ChainTable",
           "beam_chain_float"]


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


# -- large chains for the float path ---------------------------------------------------------

class _Lazy(Sequence):
    """A read-only sequence whose items are made on access (a chain's labels, its element table)."""

    def __init__(self, n, item):
        self._n, self._item = n, item

    def __len__(self):
        return self._n

    def __getitem__(self, k):
        if isinstance(k, slice):
            return tuple(self._item(i) for i in range(*k.indices(self._n)))
        if k < 0:
            k += self._n
        if not 0 <= k < self._n:
            raise IndexError(k)
        return self._item(k)


class ChainTable:
    """A uniform beam chain's DOF numbering and element table, without its assembled matrices.

    What the float path (:mod:`antires_sym.engines.sparse`) and Methods 1-3 ask of a
    structure besides M, K and f -- ``N``, ``dof_index``, ``labels``,
    ``element(n)``, ``modification_matrix`` (exact, element-sized) -- for a
    chain too large to assemble exactly (N = 10^6: the exact assembly alone
    takes about half a minute).  Elements are made on demand, exactly as
    :func:`beam_chain` makes them (same numbering, fixed DOF removed).
    """

    damped = False

    def __init__(self, n_elements, EI1, EI2, L, m0, clamped, mass_model, name):
        self.n_elements, self.clamped, self.mass_model = n_elements, clamped, mass_model
        self.values = (EI1, EI2, L, m0)
        self.N = 2 * n_elements + (0 if clamped else 2)
        self.name = name
        first = 1 if clamped else 0
        self.labels = _Lazy(self.N, lambda k: f"node {k // 2 + first} {('w', 'theta')[k % 2]}")
        self.elements = _Lazy(n_elements, lambda k: self.element(k + 1))

    def _node(self, i):
        if self.clamped:
            return (0, 0) if i == 0 else (2 * i - 1, 2 * i)
        return (2 * i + 1, 2 * i + 2)

    def dof_index(self, dof):
        """0-based index of a 1-based DOF, checked (as :meth:`Structure.dof_index`)."""
        if isinstance(dof, bool) or not isinstance(dof, int) or not 1 <= dof <= self.N:
            raise UnknownDOFError(f"DOF {dof!r} is not a DOF of {self.name} (DOF are 1..{self.N})")
        return dof - 1

    def element(self, number):
        """Element ``number`` (1..n_elements), exact, as in :func:`beam_chain`."""
        from ..errors import UnknownElementError

        if isinstance(number, bool) or not isinstance(number, int) or not 1 <= number <= self.n_elements:
            raise UnknownElementError(f"element {number!r} is not an element of {self.name} "
                                      f"(elements: 1..{self.n_elements})")
        EI1, EI2, L, m0 = self.values
        return beam_elements([self._node(number - 1), self._node(number)], EI1, EI2, L, m0, first=number,
                             mass_model=self.mass_model, name="beam chain")[0]

    modification_matrix = Structure.modification_matrix  # the same D from the same element table


def beam_chain_float(n_elements, EI1="1500000", EI2=0, L=4, m0=1, *, clamped=True, load="tip", q=1,
                     mass_model="consistent", name=None):
    """The chain of :func:`beam_chain` assembled in float64, directly as SciPy sparse matrices.

    For the float path only (:mod:`antires_sym.engines.sparse`): the exact element
    matrices are rounded once to float64 and scattered with NumPy straight
    into the seven diagonals of the band (16 strided additions), so N = 10^6
    takes a fraction of a second instead of the exact assembly's half minute.  Exact work
    uses :func:`beam_chain`.  Each entry differs from ``SparseModel.from_structure
    (beam_chain(...))``'s by at most the rounding of the sum of two rounded
    element entries (a few units in the last place).

    Returns
    -------
    antires_sym.engines.sparse.SparseModel
        ``structure`` is a :class:`ChainTable` (numbering, labels, element
        table), M and K are CSC float64, f an array.

    Examples
    --------
    >>> m = beam_chain_float(3)
    >>> m.N, m.K.shape, m.structure.element(2).dofs
    (6, (6, 6), (1, 2, 3, 4))
    """
    import numpy as np
    import scipy.sparse

    from ..engines.sparse import SparseModel

    if isinstance(n_elements, bool) or not isinstance(n_elements, int) or n_elements < 1:
        raise InvalidValueError(f"n_elements must be an integer >= 1, got {n_elements!r}")
    vals = tuple(as_rational(v, k) for v, k in zip((EI1, EI2, L, m0), ("EI1", "EI2", "L", "m0"), strict=True))
    try:
        Ke = fe.beam_stiffness(vals[0], vals[1], vals[2])
        Me = fe.beam_mass(vals[3], vals[2], mass_model)
    except InvalidValueError as exc:
        raise InvalidValueError(f"beam chain: {exc}") from None
    table = ChainTable(n_elements, *vals, clamped, mass_model,
                       name or f"{'cantilever' if clamped else 'free-free beam'} of {n_elements} elements "
                               f"({2 * n_elements + (0 if clamped else 2)} DOF, float)")
    N = table.N
    first = 1 if clamped else 0                     # element 1 of a cantilever has its first node clamped

    def assemble(Ae):
        # scatter straight into the 7 diagonals (scipy's DIA layout: entry (i, i + d) at data[d, i + d]);
        # element j (0-based) puts local (a, b) at (2j + a, 2j + b), shifted by -2 when clamped
        a_loc = np.array(Ae.to_Matrix().tolist(), dtype=float)
        shift = -2 if clamped else 0
        data = np.zeros((7, N))
        for a in range(4):
            for b in range(4):
                j0 = first if clamped and (a < 2 or b < 2) else 0
                start = 2 * j0 + shift + b
                data[b - a + 3, start:2 * n_elements + shift + b:2] += a_loc[a, b]
        A = scipy.sparse.dia_matrix((data, np.arange(-3, 4)), shape=(N, N)).tocsr()
        # symmetric: the CSR arrays of A are the CSC arrays of A^T = A (no transposing conversion)
        return scipy.sparse.csc_matrix((A.data, A.indices, A.indptr), shape=(N, N))

    dofs = np.arange(n_elements)[:, None] * 2 + np.arange(4)[None] + (-2 if clamped else 0)
    f = np.zeros(N)
    if load == "tip":
        f[N - 2] = float(as_rational(q, "q"))
    elif load == "uniform":
        fl = np.array([float(v) for v in fe.line_load(q, vals[2])])
        np.add.at(f, dofs[dofs[:, 0] >= 0].ravel(), np.tile(fl, int((dofs[:, 0] >= 0).sum())))
        if clamped:  # the first element's free end: its node-1 entries
            f[0:2] += fl[2:]
    else:
        raise InputError(f"load must be 'tip' or 'uniform', got {load!r}")
    return SparseModel(table, assemble(Me), assemble(Ke), None, f)

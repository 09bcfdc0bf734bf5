"""The candidates of a search (Method 1 subsets of elements, Method 3 appendant places) and its targets.

:func:`candidates` lists every change a search tries, :func:`points` every
target frequency (or rotor speed); see :mod:`antires_sym.search`.
"""

import builtins
import itertools
import math
from dataclasses import dataclass

from sympy import QQ
from sympy.polys.matrices import DomainMatrix

from ..errors import InputError, UnknownElementError, WorkLimitError
from ..methods.appendant import _node_pairs, absorber, beam, beam_length, point_mass, spring
from ..methods.design import Design
from ..methods.modification import Modification
from ..model import PROPERTIES
from ..rational import as_rational

__all__ = ["APPENDANTS", "MAX_CANDIDATES", "Bases", "Candidate", "Point", "candidates", "element_range", "mirrors",
           "points"]

APPENDANTS = ("beam", "mass", "spring", "absorber")
"""Kinds of Method 3 candidates."""


# -- candidates -----------------------------------------------------------------------------

@dataclass(frozen=True)
class Bases:
    """The base designs (beta = 1) of the appendant candidates; beta scales them (Eq. 37).

    ``EI``, ``m0``, ``n_elements``, ``mass_model``: the uniform beam (the
    paper's Fig. 7 base by default: EI = 3e7 lb ft^2, m0 = 1 slug/ft, 4
    elements); ``span``: the longest beam tried (None: every pair of nodes on
    one line); ``mass``: the point mass (slug); ``spring``: the grounded
    spring (lb/ft); ``absorber``: (k, m) of the spring-mass absorber (its
    tuning sqrt(k/m), 84.85 rad/s by default, is kept by the scaling).
    """

    EI: object = "3e7"
    m0: object = 1
    n_elements: int = 4
    mass_model: str = "consistent"
    span: object = None
    mass: object = 1
    spring: object = "1e5"
    absorber: tuple = (7200, 1)

    def __post_init__(self):
        for name in ("EI", "m0", "mass", "spring"):
            object.__setattr__(self, name, as_rational(getattr(self, name), f"base {name}", positive=True))
        if self.span is not None:
            object.__setattr__(self, "span", as_rational(self.span, "beam span", positive=True))
        k, m = self.absorber
        object.__setattr__(self, "absorber", (as_rational(k, "base absorber k", positive=True),
                                              as_rational(m, "base absorber m", positive=True)))

    def to_dict(self):
        return {"EI": str(self.EI), "m0": str(self.m0), "n_elements": self.n_elements,
                "mass_model": self.mass_model, "span": None if self.span is None else str(self.span),
                "mass": str(self.mass), "spring": str(self.spring),
                "absorber": [str(self.absorber[0]), str(self.absorber[1])]}


@dataclass(frozen=True)
class Candidate:
    """One change to try.

    ``kind`` is ``"modification"`` (Method 1: ``elements`` scaled together,
    ``property``) or one of :data:`APPENDANTS` (Method 3) placed at
    ``where``: ``(dof,)`` for a mass, spring or absorber, ``((w1, t1), (w2,
    t2))`` for a beam between two host nodes, scaled from its base design
    ``bases``.  ``index`` is its position in the candidate list.
    """

    index: int
    kind: str
    elements: tuple = ()
    property: str = None
    where: tuple = ()
    bases: Bases = None

    @builtins.property  # the field `property` shadows the builtin here
    def name(self):
        if self.kind == "modification":
            els = ", ".join(str(e) for e in self.elements)
            return f"{self.property} of element{'s' if len(self.elements) > 1 else ''} {els}"
        if self.kind == "beam":
            (a, b), (c, d) = self.where
            return f"beam {a},{b}:{c},{d}"
        return {"mass": "point mass", "spring": "grounded spring", "absorber": "absorber"}[self.kind] + \
            f" on DOF {self.where[0]}"

    def design(self, structure):
        """The :class:`~.methods.modification.Modification` or :class:`~.methods.design.Design`."""
        if self.kind == "modification":
            return Modification(self.elements, self.property)
        bases = self.bases if self.bases is not None else Bases()
        if self.kind == "beam":
            a = beam(structure, *self.where, bases.n_elements, bases.EI, bases.m0, bases.mass_model,
                     name=self.name)
        elif self.kind == "mass":
            a = point_mass(self.where[0], bases.mass, name=self.name)
        elif self.kind == "spring":
            a = spring(self.where[0], bases.spring, name=self.name)
        else:
            a = absorber(self.where[0], *bases.absorber, name=self.name)
        return Design(a)

    def to_dict(self):
        out = {"candidate": self.index, "kind": self.kind}
        if self.kind == "modification":
            out.update(elements=list(self.elements), property=self.property)
        else:
            out.update(appendant=self.name, where=[list(x) if isinstance(x, tuple) else x for x in self.where])
        return out


def element_range(structure, text):
    """The elements of ``structure`` named by ``"A-B"`` (inclusive) or ``"A"``; every one must exist.

    Examples
    --------
    >>> from antires_sym.models import helicopter
    >>> element_range(helicopter(), "11-14")
    (11, 12, 13, 14)
    >>> element_range(helicopter(), "19-23")
    Traceback (most recent call last):
    ...
    antires_sym.errors.UnknownElementError: element range 19-23: 22, 23 are not elements of ... (elements: 1..21)
    """
    parts = str(text).split("-")
    try:
        lo, hi = (int(parts[0]), int(parts[-1])) if len(parts) in (1, 2) else (None, None)
    except ValueError:
        lo = hi = None
    if lo is None or hi < lo:
        raise InputError(f"element range {text!r}: expected A-B with integers A <= B (e.g. 11-20)")
    known = {e.number for e in structure.elements}
    missing = [n for n in range(lo, hi + 1) if n not in known]
    if missing:
        shown = ", ".join(str(n) for n in missing[:8]) + (", ..." if len(missing) > 8 else "")
        span = f"{min(known)}..{max(known)}" if known else "none"
        raise UnknownElementError(f"element range {text}: {shown} {'is' if len(missing) == 1 else 'are'} not "
                                  f"element{'s' if len(missing) > 1 else ''} of {structure.name} (elements: {span})")
    return tuple(range(lo, hi + 1))


def _lines(structure):
    """{node (w, theta): (line id, coordinate)} along each connected beam line of the element table."""
    edges = _node_pairs(structure)
    out = {}
    for start in sorted(edges):
        if start in out:
            continue
        line = len({lid for lid, _ in out.values()})
        out[start] = (line, QQ(0))
        todo = [start]
        while todo:
            a = todo.pop()
            for b, L in edges[a]:
                if b not in out:
                    out[b] = (line, out[a][1] + L)
                    todo.append(b)
    return out


_REFLECT = DomainMatrix([[QQ(0), QQ(0), QQ(1), QQ(0)], [QQ(0), QQ(0), QQ(0), QQ(-1)],
                         [QQ(1), QQ(0), QQ(0), QQ(0)], [QQ(0), QQ(-1), QQ(0), QQ(0)]], (4, 4), QQ)
"""(w1, t1, w2, t2) of a beam element seen in a mirror: (w2, -t2, w1, -t1)."""


def mirrors(structure):
    """{element: mirror element} for the beam elements that have a mirror image.

    The mirror of element e is the element at the reflected position about
    the middle of e's beam line (coordinates from the element lengths) whose
    stiffness and mass matrices are e's reflected exactly (so EI1 + EI2 xi is
    reversed, m0 and L equal).  An element at the middle of its line, or
    whose reflection is not an element of the model, has no entry.

    Examples
    --------
    >>> from antires_sym.models import helicopter
    >>> m = mirrors(helicopter())
    >>> m[12], m[13], m[1], 21 in m
    (19, 18, 10, False)
    """
    nodes = _lines(structure)
    extent = {}
    for lid, x in nodes.values():
        lo, hi = extent.get(lid, (x, x))
        extent[lid] = (min(lo, x), max(hi, x))
    at = {}
    for e in structure.elements:
        if e.kind != "beam" or len(e.dofs) != 4:
            continue
        a, b = tuple(e.dofs[:2]), tuple(e.dofs[2:])
        if a in nodes and b in nodes:
            at[(nodes[a][0], nodes[a][1], nodes[b][1])] = e
    out = {}
    for (lid, xa, xb), e in at.items():
        lo, hi = extent[lid]
        c2 = lo + hi  # twice the middle
        other = at.get((lid, c2 - xb, c2 - xa))
        if other is None or other.number == e.number:
            continue
        P = _REFLECT
        if other.stiffness == P * e.stiffness * P and other.mass == P * e.mass * P:
            out[e.number] = other.number
    return out


def _translations(structure, elements):
    """The w DOF (translations) of the nodes of the beam elements among ``elements``, sorted."""
    out = set()
    for n in elements:
        e = structure.element(n)
        if e.kind == "beam" and len(e.dofs) == 4:
            out.update((e.dofs[0], e.dofs[2]))
    return sorted(out)


def _beam_ends(structure, elements, span):
    """Pairs of nodes (of the element set) on one beam line, within ``span``, ordered."""
    nodes = set()
    for n in elements:
        e = structure.element(n)
        if e.kind == "beam" and len(e.dofs) == 4:
            nodes.update((tuple(e.dofs[:2]), tuple(e.dofs[2:])))
    lines = _lines(structure)
    out = []
    for a, b in itertools.combinations(sorted(nodes), 2):
        if lines[a][0] != lines[b][0]:
            continue
        L, first, second = beam_length(structure, a, b)
        if span is None or L <= span:
            out.append((first, second))
    return sorted(set(out))


MAX_CANDIDATES = 100_000
"""The most Method 1 candidates one search makes (each is an exact response and a root isolation
at every target)."""


def candidates(structure, *, max_size=1, elements=None, properties=PROPERTIES, pairs_symmetric=False,
               appendants=(), bases=None, method1=True):
    """Every candidate change, in a fixed order (their ``index``).

    Parameters
    ----------
    structure : Structure
    max_size : int
        Method 1: subsets of 1..max_size units (elements, or mirror pairs).
    elements : sequence of int, optional
        The element set (default every element); also where appendants go.
    properties : sequence of {"stiffness", "mass"}
        Method 1 properties; an element is a candidate for a property it has.
    pairs_symmetric : bool
        An element and its mirror image (:func:`mirrors`) form one unit,
        even when the mirror is outside ``elements``.
    appendants : sequence of str
        Method 3 kinds, from :data:`APPENDANTS`.
    bases : Bases, optional
    method1 : bool
        False: appendants only.

    Returns
    -------
    tuple of Candidate
        Method 1 first (by subset size, then the units in increasing order,
        then the property), then the appendants by kind and place.

    Raises
    ------
    InputError
        An unknown property or appendant kind, max_size < 1, or no candidate at all.
    """
    bases = bases if bases is not None else Bases()
    if isinstance(max_size, bool) or not isinstance(max_size, int) or max_size < 1:
        raise InputError(f"the largest subset size must be an integer >= 1, got {max_size!r}")
    for p in properties:
        if p not in PROPERTIES:
            raise InputError(f"unknown property {p!r}; choose from {', '.join(PROPERTIES)}")
    for a in appendants:
        if a not in APPENDANTS:
            raise InputError(f"unknown appendant {a!r}; choose from {', '.join(APPENDANTS)}")
    els = tuple(e.number for e in structure.elements) if elements is None else tuple(elements)
    for n in els:
        structure.element(n)
    out = []
    if method1:
        pair = mirrors(structure) if pairs_symmetric else {}
        count = 0
        for prop in properties:
            have = [n for n in els if not _zero(structure.element(n).base(prop))]
            units = sorted({tuple(sorted({n, pair.get(n, n)})) for n in have
                            if not _zero(structure.element(pair.get(n, n)).base(prop))})
            count += sum(math.comb(len(units), k) for k in range(1, min(max_size, len(units)) + 1))
            if count > MAX_CANDIDATES:  # counted before any is made: subsets grow as C(units, size)
                raise WorkLimitError(f"subsets of up to {max_size} of {len(units)} units make {count} Method 1 "
                                     f"candidates, above {MAX_CANDIDATES}; lower --max-size or narrow the "
                                     "element set (--elements)")
            for size in range(1, min(max_size, len(units)) + 1):
                for combo in itertools.combinations(units, size):
                    out.append((size, combo, prop))
        out.sort(key=lambda t: (t[0], t[1], PROPERTIES.index(t[2])))
        out = [Candidate(0, "modification", tuple(sorted(n for u in combo for n in u)), prop)
               for _, combo, prop in out]
    for kind in APPENDANTS:
        if kind not in appendants:
            continue
        if kind == "beam":
            out.extend(Candidate(0, kind, where=ends, bases=bases) for ends in _beam_ends(structure, els, bases.span))
        else:
            out.extend(Candidate(0, kind, where=(d,), bases=bases) for d in _translations(structure, els))
    if not out:
        raise InputError("the candidate set is empty: no element of the set has the properties asked for"
                         + (" and no appendant place was found" if appendants else ""))
    return tuple(Candidate(i, c.kind, c.elements, c.property, c.where, c.bases) for i, c in enumerate(out))


def _zero(A):
    return A.is_zero_matrix


# -- targets --------------------------------------------------------------------------------

@dataclass(frozen=True)
class Point:
    """One target frequency: ``w`` (rad/s), and ``Omega`` for a rotor-speed search (w = n Omega)."""

    index: int
    w: object
    Omega: object = None


def points(ws=None, Omegas=None, harmonic=2):
    """The target points: frequencies ``ws``, or rotor speeds ``Omegas`` with w = harmonic x Omega."""
    if (ws is None) == (Omegas is None):
        raise InputError("give the target frequencies or the rotor speeds, not both")
    from numbers import Number

    from .. import _args

    def listed(v, name):  # one number (or its text) alone is one point, not its digits; None is no sequence
        if isinstance(v, (str, Number)) and not isinstance(v, bool):
            return (v,)
        return _args.sequence(v, name, "a sequence of frequencies (rad/s)")

    if Omegas is not None:
        Omegas = listed(Omegas, "Omegas")
        if isinstance(harmonic, bool) or not isinstance(harmonic, int) or harmonic < 1:
            raise InputError(f"the harmonic n (w = n Omega) must be an integer >= 1, got {harmonic!r}")
        Os = [as_rational(O, "rotor speed Omega", positive=True) for O in Omegas]
        out = [Point(i, harmonic * O, O) for i, O in enumerate(Os)]
    else:
        out = [Point(i, as_rational(w, "excitation frequency w", positive=True))
               for i, w in enumerate(listed(ws, "ws"))]
    if not out:
        raise InputError("no target frequency")
    return tuple(out)


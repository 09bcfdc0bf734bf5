"""Which change?  Every candidate modification searched, certified and ranked.

The paper picked elements 12 and 19 by hand.  :func:`search` tries every
candidate change -- each one an exact Method 1 or Method 3 design -- at every
target (DOF k, frequency w) and reports every root of g_k, classified, with,
for each realizable antiresonance, the designed property values, the
sensitivity dp/dw and the margin to the nearest resonance of the modified
structure; :meth:`SearchResult.ranked` orders the antiresonances by the
least change, the widest margin or the least sensitivity.

Candidates (:func:`candidates`)
    Method 1: every subset of size 1..s of an element set (default every
    element of the model), each property (stiffness: EI, or k of a spring
    element; mass: the mass per length) that the elements have, the subset's
    elements scaled together by (1 + alpha).  With ``pairs_symmetric`` an
    element and its mirror image (:func:`mirrors`) are one unit: subsets are
    of units, so symmetric designs stay symmetric.  Method 3 (appendants
    scaled by beta > 0 from a base design, :class:`Bases`): a uniform beam
    between every pair of nodes on one beam line of the element set (within
    ``span``), a point mass, a grounded spring or a spring-mass absorber at
    every translation DOF of those nodes.
Targets
    DOF x frequencies w, or a rotor-speed range (w = n Omega, the model
    rebuilt at each Omega by a factory such as the built-in helicopter).
What one candidate costs
    The work is cut into batches (:mod:`~antires_sym.executor`): a batch is
    a run of candidates at one frequency and solves the host there once
    (R f and every receptance column its candidates and targets touch, one
    elimination); each candidate then costs one Method 1 (or Method 3)
    response -- an r x r resolvent, r = rank of D -- whose numerators give
    every target DOF; the roots of each g_k are certified per irreducible
    factor (the factor g_k shares with Delta is shared by most DOF and
    isolated once).  The sensitivity comes from the same resolvent: with
    x = g / Delta and h = Z(p)^-1 e_k = g^(k) / Delta,

        dp/dw = N_w(p*) / (Delta(p*) g_k'(p*)),   N_w = g^(k)T (dZ/dw) g

    (:mod:`~antires_sym.sensitivity`), and g^(k)T M g needs only the Gram
    matrix X^T M X of the host columns X = [R f, R e_j ...] (once per batch)
    and r-sized products per candidate: no second response per DOF.

Rows (:class:`Row`)
    One per (candidate, target, root), in the canonical order (target point,
    candidate, DOF, root), whatever ran them; a (candidate, target) without
    roots has one row with a ``note`` ("no root", "identically zero", or the
    resonance that stopped it).  Values are decimal text of ``dps`` digits,
    so results are reproducible and equal across executors.

Examples
--------
>>> from antires_sym.models import helicopter
>>> s = helicopter()
>>> cands = candidates(s, max_size=2, elements=(12, 19), properties=("stiffness",))
>>> [c.name for c in cands]
['stiffness of element 12', 'stiffness of element 19', 'stiffness of elements 12, 19']
>>> res = search(s, cands, dofs=[31], ws=[60], dps=8)
>>> best = res.ranked()[0]
>>> best.name, best.dof, best.value, best.cls, best.sensitivity
('stiffness of elements 12, 19', 31, '-0.76025257', 'antiresonance', '0.019261916')
"""

import builtins
import csv
import hashlib
import io
import itertools
import json
import math
import time
from dataclasses import dataclass, field

import flint
import mpmath
from sympy import QQ
from sympy.polys.matrices import DomainMatrix

from . import executor, work
from ._numbers import decimal_text
from .display import Result
from .errors import (
    InputError,
    NotSupportedError,
    PrecisionError,
    ResonanceError,
    UnknownElementError,
    WorkLimitError,
)
from .impedance import Receptance
from .methods.appendant import _node_pairs, absorber, beam, beam_length, combine, point_mass, spring
from .methods.design import Design
from .methods.modification import Modification, _rank_factor, design_value
from .model import PROPERTIES
from .rational import as_rational
from .roots import _MAX_BITS
from .sensitivity import _dH
from .spillover import Guard

__all__ = ["APPENDANTS", "RANKS", "MARGINS", "Bases", "Candidate", "Point", "Row", "SearchResult", "candidates",
           "element_range", "mirrors", "points", "search", "evaluate_batch", "BATCH_SIZE"]

APPENDANTS = ("beam", "mass", "spring", "absorber")
"""Kinds of Method 3 candidates."""

RANKS = ("change", "margin", "sensitivity")
"""Ranking keys of :meth:`SearchResult.ranked`."""

MARGINS = ("certified", "float", "none")
"""How :func:`search` computes the margins to resonance (:mod:`~antires_sym.spillover`)."""

BATCH_SIZE = 16
"""Candidates per batch (a task): large enough that a host solve is shared, small enough to spread."""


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
    if Omegas is not None:
        if isinstance(harmonic, bool) or not isinstance(harmonic, int) or harmonic < 1:
            raise InputError(f"the harmonic n (w = n Omega) must be an integer >= 1, got {harmonic!r}")
        Os = [as_rational(O, "rotor speed Omega", positive=True) for O in Omegas]
        out = [Point(i, harmonic * O, O) for i, O in enumerate(Os)]
    else:
        out = [Point(i, as_rational(w, "excitation frequency w", positive=True)) for i, w in enumerate(ws)]
    if not out:
        raise InputError("no target frequency")
    return tuple(out)


# -- rows -----------------------------------------------------------------------------------

@dataclass(frozen=True, repr=False)
class Row(Result):
    """One (candidate, target, root) of a search.

    ``value`` is the root (decimal text of ``dps`` digits; ``a + bj`` when
    complex), ``cls`` its class (:data:`~antires_sym.response.CLASSES`),
    ``designed`` the designed values ``((name, text), ...)`` of a realizable
    antiresonance, ``sensitivity`` its dp/dw (text; ``"inf"`` for a multiple
    root), ``margin`` the distance in % of w to the nearest natural frequency
    of the modified structure and ``resonance`` that frequency (rad/s).  A
    (candidate, target) without roots has ``root = None`` and a ``note``.
    """

    point: int
    candidate: int
    kind: str
    name: str
    dof: int
    w: str
    Omega: str = None
    elements: tuple = ()
    property: str = None
    root: int = None
    value: str = None
    cls: str = None
    realizable: bool = False
    multiplicity: int = None
    radius: str = None
    designed: tuple = ()
    sensitivity: str = None
    margin: str = None
    resonance: str = None
    note: str = ""
    in_band: str = None
    """With avoidance bands: the number of natural frequencies of the design in them (exact Sturm count, text;
    ``"undecided"`` at a band edge), None without bands."""

    @builtins.property  # the field `property` shadows the builtin here
    def param(self):
        return "alpha" if self.kind == "modification" else "beta"

    def _summary(self):
        what = f"{self.param} = {self.value} {self.cls}" if self.value is not None else self.note
        return f"{self.name}, DOF {self.dof} at w = {self.w}: {what}"

    def _row(self):
        return self.to_record()

    def to_dict(self):
        """JSON-ready, every number a JSON number (:func:`~antires_sym._numbers.numbers_in`: ``value``,
        ``text``, ``exact``); the keys of ``antires search --json``'s ``results``."""
        from ._numbers import numbers_in

        return numbers_in(self.to_record())

    def to_record(self):
        """The row as written to the checkpoints and ``results.*`` files: numbers as their decimal text
        (read back exactly by :meth:`from_dict`)."""
        out = {"point": self.point, "candidate": self.candidate, "kind": self.kind}
        if self.kind == "modification":
            out.update(elements=list(self.elements), property=self.property)
        else:
            out["appendant"] = self.name
        out.update(dof=self.dof, w=self.w, Omega=self.Omega, parameter=self.param, root=self.root,
                   value=self.value, **{"class": self.cls}, realizable=self.realizable,
                   multiplicity=self.multiplicity, radius=self.radius, designed=dict(self.designed),
                   sensitivity=self.sensitivity, margin=self.margin, resonance=self.resonance, note=self.note)
        if self.in_band is not None:
            out["in_band"] = self.in_band
        return out

    @classmethod
    def from_dict(cls, d):
        """The inverse of :meth:`to_record` (rows read back from a checkpoint)."""
        modification = d["kind"] == "modification"
        els = tuple(d.get("elements") or ())
        name = _method1_name(els, d["property"]) if modification else d["appendant"]
        row = cls(d["point"], d["candidate"], d["kind"], name, d["dof"], d["w"], d.get("Omega"), els,
                  d.get("property"), d["root"], d["value"], d["class"], d["realizable"], d["multiplicity"],
                  d["radius"], tuple(d["designed"].items()), d["sensitivity"], d["margin"], d["resonance"],
                  d["note"], d.get("in_band"))
        # a row is trusted only if it reads back exactly as written: an unknown, missing or renamed key
        # (even one whose value would default to the same null) marks the batch as damaged
        if row.to_record() != d:
            raise ValueError(f"the row does not read back as written (keys {sorted(d)})")
        return row

    @builtins.property  # the field `property` shadows the builtin here
    def order(self):
        """The canonical order: (target point, candidate, DOF, root)."""
        return (self.point, self.candidate, self.dof, -1 if self.root is None else self.root)


def _method1_name(elements, prop):
    return Candidate(0, "modification", tuple(elements), prop).name


CSV_FIELDS = ("point", "candidate", "kind", "elements", "property", "appendant", "dof", "w", "Omega",
              "parameter", "root", "value", "class", "realizable", "multiplicity", "radius", "designed",
              "sensitivity", "margin", "resonance", "note", "in_band")
"""Columns of ``results.csv`` (``elements`` space-separated, ``designed`` as ``name=value;...``)."""


RESULTS = ("results.jsonl", "results.csv")
"""The files a search with ``out=DIR`` writes there once complete (every row, canonical order)."""


def _csv_row(row):
    d = row.to_record()
    d["elements"] = " ".join(str(e) for e in row.elements)
    d["designed"] = ";".join(f"{k}={v}" for k, v in row.designed)
    return {k: ("" if d.get(k) is None else d.get(k)) for k in CSV_FIELDS}


# -- evaluation of one batch ----------------------------------------------------------------

@dataclass(frozen=True)
class _Context:
    """What every batch of a search shares (sent to each Dask worker once)."""

    structure: object
    factory: object
    candidates: tuple
    dofs: tuple
    points: tuple
    dps: int
    max_megabytes: object = None
    margins: str = "certified"
    avoid: tuple = ()


_BUILT = {}


def _structure_at(ctx, point):
    if point.Omega is None:
        return ctx.structure
    key = (ctx.factory, point.Omega)
    if key not in _BUILT:
        _BUILT.clear()  # one rotor speed at a time is enough: batches of a point are consecutive
        _BUILT[key] = ctx.factory(point.Omega)
    return _BUILT[key]


def evaluate_batch(ctx, payload):
    """The rows of one batch: ``payload = (point index, candidate indices)`` (the executor's task).

    The host is solved once at the point's w for every column the batch's
    candidates and targets need; a singular Z(w) gives one noted row per
    (candidate, DOF).
    """
    point = ctx.points[payload[0]]
    by_index = {c.index: c for c in ctx.candidates}
    cands = [by_index[i] for i in payload[1]]
    s = _structure_at(ctx, point)
    w = point.w
    designs = [c.design(s) for c in cands]
    need = set(ctx.dofs)
    for d in designs:
        need.update(d.matrix(s, w)[0] if isinstance(d, Modification) else d.appendant.host_dofs)
    try:
        # a host without matrices (a modal model) builds its own batch host
        host = getattr(s, "batch_host", lambda *a: _BatchHost(s, *a))(w, sorted(need), ctx.max_megabytes)
    except ResonanceError as exc:
        return [_noted(point, c, k, f"host resonance: {exc}") for c in cands for k in ctx.dofs]
    guard = Guard(s) if ctx.margins != "none" else None
    rows = []
    for c, d in zip(cands, designs):
        rows.extend(_evaluate(ctx, point, s, host, guard, c, d))
    return rows


def _base_row(point, c, k):
    return dict(point=point.index, candidate=c.index, kind=c.kind, name=c.name, dof=k, w=str(point.w),
                Omega=None if point.Omega is None else str(point.Omega), elements=c.elements,
                property=c.property)


def _noted(point, c, k, note):
    return Row(**_base_row(point, c, k), note=note)


def _evaluate(ctx, point, s, host, guard, c, d):
    w, dps = point.w, ctx.dps
    try:
        resp = d.response(s, w, receptance=host)
    except ResonanceError as exc:
        return [_noted(point, c, k, f"resonance: {exc}") for k in ctx.dofs]
    deriv = margin = None
    rows = []
    for k in ctx.dofs:
        dr = resp[k]
        if dr.identically_zero:
            rows.append(_noted(point, c, k, "identically zero"))
            continue
        roots = dr.roots(dps)
        if not roots:
            rows.append(_noted(point, c, k, "no root"))
            continue
        for i, cr in enumerate(roots):
            r = cr.root
            extra = {}
            if cr.cls == "antiresonance":
                if deriv is None:
                    deriv = _WDerivative(host, d, s, w, ctx.dofs)
                    margin = _Margins(guard, d, w, ctx.margins) if guard is not None else None
                # from the certified root, not its dps-digit text (as alpha/beta: near alpha = -1 they differ)
                extra["designed"] = _designed(d, s, design_value(r, resp.lower, dps), dps)
                extra["sensitivity"] = deriv.at(k, cr, resp, dps)
                if margin is not None:
                    extra["margin"], extra["resonance"] = margin.at(cr)
                if ctx.avoid:
                    extra["in_band"] = _in_band(guard if guard is not None else Guard(s), d, cr, ctx.avoid)
            rows.append(Row(**_base_row(point, c, k), root=i, cls=cr.cls, realizable=cr.realizable,
                            value=r.text.replace(" ", "") if not r.is_real else r.text,
                            multiplicity=r.multiplicity, radius=mpmath.nstr(r.radius, 3), **extra))
    return rows


def _in_band(guard, design, cr, bands):
    """Natural frequencies of the design at the root ``cr`` in the avoidance bands, counted exactly (text).

    The Sturm count of :mod:`antires_sym.multi.resonance` on the root's refined
    enclosures; a band edge the count cannot separate from a natural frequency
    gives ``"undecided"`` (the row is dropped from a ranking with bands).
    """
    from .errors import NotSupportedError
    from .multi.resonance import Counter
    from .roots import refine

    r = cr.root
    if not r.is_real:
        return None

    def enclose(dps):
        rr = r if r.dps >= dps else refine(r, dps)
        return [flint.arb(rr.enclosure.real)]

    try:
        c = Counter(guard.pencil([design]))
        return str(sum(c.in_band(enclose, lo, hi, lambda w: False) for lo, hi in bands))
    except PrecisionError:
        return "undecided"
    except NotSupportedError:
        return None


class _Margins:
    """The margin to the nearest natural frequency of the modified structure, per root of one candidate.

    :meth:`antires_sym.spillover.Guard.margins` (``kind="certified"``, with
    ``fast=True``: the eigenbasis checked by float64 bounds, Arb when they are
    not tight) or
    :meth:`~antires_sym.spillover.Guard.float_margins` (``"float"``) on the
    candidate's pencil, built once; a root shared by several DOF (the same
    root of the same factor: symmetric DOF, or every fuselage DOF under a
    rotor change) is checked once.
    """

    def __init__(self, guard, design, w, kind):
        self.guard, self.pencil, self.w, self.kind = guard, guard.pencil([design]), w, kind
        self._done = {}

    def at(self, cr):
        """(margin %, nearest natural frequency rad/s) as text, 6 digits."""
        key = (repr(cr.root.factor), cr.root.text)
        if key not in self._done:
            if self.kind == "certified":
                (m,) = self.guard.margins(self.pencil, [cr], [self.w], fast=True).margins
            else:
                (m,) = self.guard.float_margins(self.pencil, [cr], [self.w]).margins
            near = m.nearest
            if self.kind == "certified":
                pct = m.percent.str(6, radius=False) if m.percent.is_finite() else "inf"
            else:
                pct = f"{m.percent:.6g}"
            self._done[key] = (pct, None if near is None else near.text)
        return self._done[key]


def _designed(d, s, value, dps):
    if isinstance(d, Modification):
        return tuple((f"{name} of element {n}", mpmath.nstr(v, dps)) for n, name, _, v in
                     d.designed_values(s, value, dps))
    return tuple((name, mpmath.nstr(v, dps)) for name, _, v in d.designed_values(value, dps))


class _BatchHost:
    """The host of one batch: R f and R[:, need] from one solve, kept as rows of rationals.

    It has the host protocol (``structure``, ``w``, ``Z``, ``response()``,
    ``columns(dofs)``) for :meth:`Modification.response` and
    :meth:`Design.response`, and serves every candidate's columns as a new
    small matrix of the kept rows (instead of stacking column matrices per
    call), and the Gram matrix W = X^T M X of X = [R f, R[:, need]] for the
    sensitivities.
    """

    def __init__(self, structure, w, need, max_megabytes=None):
        rc = Receptance(structure, w, max_megabytes=max_megabytes)
        rc.prepare(need)
        self.structure, self.w, self.Z, self.need = structure, rc.w, rc.Z, list(need)
        self.pos = {d: i + 1 for i, d in enumerate(self.need)}
        X = rc.response().hstack(rc.columns(self.need))
        self._X = X
        self.X = X.to_list()      # row i: [x0_i, R[i, need...]]
        self._W = None
        self._balls = {}

    def response(self):
        return self.block(range(1, self.structure.N + 1), [0])

    def columns(self, dofs):
        return self.block(range(1, self.structure.N + 1), dofs)

    def block(self, rows, cols):
        """R f (col 0) and receptance columns (DOF) restricted to ``rows`` (DOF), exact."""
        c = self.index(cols)
        rows = list(rows)
        return DomainMatrix([[self.X[i - 1][j] for j in c] for i in rows], (len(rows), len(c)), QQ)

    def index(self, dofs):
        return [0 if d == 0 else self.pos[d] for d in dofs]

    def W(self, prec):
        """The Gram matrix X^T M X as lists of arb at ``prec`` bits (exact flint.fmpq for prec None)."""
        if prec not in self._balls:
            if self._W is None:
                self._W = self._gram()
            if prec is None:
                self._balls[prec] = [[_fq(v) for v in row] for row in self._W]
            else:
                with flint.ctx.workprec(prec):
                    self._balls[prec] = [[flint.arb(_fq(v)) for v in row] for row in self._W]
        return self._balls[prec]

    def _gram(self):
        """X^T M X, exact (a list of rows): a host without M (a modal model) computes it otherwise."""
        return (self._X.transpose() * (self.structure.M * self._X)).to_list()


def _fq(c):
    """A QQ element as flint.fmpq (itself under SymPy's flint ground types)."""
    return c if type(c) is flint.fmpq else flint.fmpq(int(c.numerator), int(c.denominator))


def _arb_mat(A):
    """An exact DomainMatrix (or list of lists) over QQ as flint.arb_mat at the current precision."""
    rows = A.to_list() if hasattr(A, "to_list") else A
    return flint.arb_mat([[v if isinstance(v, flint.arb) else flint.arb(_fq(v)) for v in row] for row in rows])


class _WDerivative:
    """dp/dw at the realizable roots of every target DOF of one candidate, in Arb.

    Z(p) = Z + p E D E^T with D = D[m, m] (Method 1) or H_BB (Method 3), and
    dZ/dw = -2 w M + p E A1 E^T, A1 = dD/dw: 0 (stiffness), 2 D / w (mass,
    D = -w^2 M_D), dH_BB/dw (an appendant).  At a simple root p* of g_k, with
    x = Z(p*)^-1 f and h = Z(p*)^-1 e_k (Z symmetric),

        dp/dw = -(h^T (dZ/dw) x) / (h_m^T D x_m),

    the implicit derivative of x_k(p, w) = 0 (:mod:`~antires_sym.sensitivity`
    derives the same ratio as N_w / (Delta g_k')).  Through the host
    receptance, with D = C F and G = F R_mm C,

        x = R f - p R[:, m] C (I + p G)^-1 F x0_m,
        h = R e_k - p R[:, m] C (I + p G)^-1 F R_mk,

    so h^T M x needs only the batch's Gram matrix W = X^T M X and r x r
    solves.  Everything is evaluated in ball arithmetic on the root's
    enclosure, the precision raised until the result's relative radius is
    below 10^-dps: a certified enclosure, without the exact polynomial N_w.
    """

    def __init__(self, host, design, s, w, dofs):
        if isinstance(design, Modification):
            m, D = design.matrix(s, w)
            A1 = D * (2 / w) if design.property == "mass" else None
        else:
            a = design.appendant
            m, D = combine([a], w)
            A1 = _dH(a, w, a.M * (-2 * w))
        self.m, self.w, self.gram, self.dofs = list(m), w, host, list(dofs)
        self.design, self.structure = design, s
        n = len(m)
        F, piv = _rank_factor(D)
        self.exact = dict(C=D.extract(list(range(n)), list(piv)), F=F, D=D, A1=A1, Rmm=host.block(m, m),
                          x0m=host.block(m, [0]), RTm=host.block(m, self.dofs))
        self._at = {}

    def _numbers(self, prec):
        """The matrices as flint.arb_mat at ``prec`` bits, or as flint.fmpq_mat (exact) for prec None."""
        if prec not in self._at:
            conv = _fmpq_mat if prec is None else _arb_mat
            with flint.ctx.workprec(prec or 53):
                b = {name: None if A is None else conv(A) for name, A in self.exact.items()}
                W, wi = self.gram.W(prec), self.gram.index(self.m)
                b["G"] = b["F"] * b["Rmm"] * b["C"]
                b["Wmm"] = conv([[W[i][j] for j in wi] for i in wi])
                b["W0m"] = conv([[W[0][j] for j in wi]])
                b["WTm"] = conv([[W[i][j] for j in wi] for i in self.gram.index(self.dofs)])
                b["WT0"] = [W[i][0] for i in self.gram.index(self.dofs)]
                b["eye"] = conv([[int(i == j) for j in range(b["G"].nrows())] for i in range(b["G"].nrows())])
            self._at[prec] = b
        return self._at[prec]

    def _ratio(self, k, p, prec):
        """-(h^T Z_w x) / (h_m^T D x_m) at p: a ball (``prec`` bits) or exact (prec None, p rational)."""
        b = self._numbers(prec)
        j = self.dofs.index(k)
        X0 = _hstack(b["x0m"], b["RTm"], j)                        # [x0_m, R_mk]
        CV = b["C"] * (b["eye"] + b["G"] * p).solve(b["F"] * X0)   # C [v, v_k]
        WCV = b["Wmm"] * CV
        Wk = _row(b["WTm"], j)
        # h^T M x = W_k0 - p W_km C v - p (C v_k)^T W_m0 + p^2 (C v_k)^T W_mm C v
        hMx = (b["WT0"][j] - p * (Wk * _col(CV, 0))[0, 0] - p * (b["W0m"] * _col(CV, 1))[0, 0]
               + p * p * (_col(CV, 1).transpose() * _col(WCV, 0))[0, 0])
        Xm = X0 - b["Rmm"] * CV * p                                # [x_m, h_m]
        xm, hmT = _col(Xm, 0), _col(Xm, 1).transpose()
        hZx = hMx * (-2 * _fq(self.w))
        if b["A1"] is not None:
            hZx += p * (hmT * b["A1"] * xm)[0, 0]
        return -hZx / (hmT * b["D"] * xm)[0, 0]

    def at(self, k, cr, resp, dps):
        """dp/dw at the realizable root ``cr`` of g_k, certified to ``dps`` digits (text)."""
        r = cr.root
        if r.multiplicity > 1:
            return "inf"
        if r.exact is not None:  # a rational root: the ratio exactly
            with flint.ctx.workprec(int(dps * 3.33) + 64):
                return _text(flint.arb(self._ratio(k, _fq(r.exact), None)), dps)
        work = dps + 10
        while work * 3.33 < _MAX_BITS:
            prec = int(work * 3.33) + 64
            with flint.ctx.workprec(prec):
                p = _tighten(r, work)
                val = None
                if p is not None:
                    try:
                        val = self._ratio(k, p, prec)
                    except ZeroDivisionError:  # the ball too wide for the r x r solve: more precision
                        pass
                if val is not None and val.is_finite():
                    if val.rad() < abs(val).lower() * flint.arb(10) ** (-dps):
                        return _text(val, dps)
                    if val.contains(0):  # maybe exactly zero: the exact polynomial route decides
                        from .sensitivity import sensitivity

                        (rs,) = sensitivity(self.structure, self.design, self.w, k, dps=dps, response=resp,
                                            roots=[cr])
                        return rs["w"].text
            work *= 2
        raise PrecisionError(f"could not certify dp/dw at the root {r.text} of DOF {k} to {dps} digits")


def _text(ball, dps):
    """The decimal text of a certified ball's midpoint, as :mod:`~antires_sym.sensitivity` prints it."""
    man, exp = ball.mid().man_exp()
    with mpmath.workdps(dps + 10):
        return mpmath.nstr(mpmath.mpf((int(man), int(exp))), dps)


def _tighten(root, digits):
    """An arb ball around the simple real root ``root`` of its irreducible factor, relative radius
    < 10^-digits, by interval Newton steps at the current precision (None if they stall).

    The enclosure isolates the root, q' has no zero on it, so every step
    N(X) = m - q(m) / q'(X) (m the midpoint) contains the root and X n N(X)
    is again an enclosure (the interval Newton theorem).
    """
    if not root.is_real:
        return None
    X = root.enclosure.real
    tol = flint.arb(10) ** (-digits)
    if X.rad() < abs(X).lower() * tol:  # the usual case: Arb's ball is already that tight
        return X
    q = flint.arb_poly([flint.arb(c) for c in root.factor.coeffs()])
    dq = q.derivative()
    for _ in range(64):
        if X.rad() < abs(X).lower() * tol:
            return X
        d = dq(X)
        if d.contains(0):
            return None
        m = flint.arb(X.mid())
        Y = (m - q(m) / d).intersection(X)
        if not Y.rad() < X.rad():
            return None
        X = Y
    return None


def _hstack(A, B, j):
    """[A | B[:, j]] (one column of A, one of B)."""
    return type(A)([[A[i, 0], B[i, j]] for i in range(A.nrows())])


def _col(A, j):
    return type(A)([[A[i, j]] for i in range(A.nrows())])


def _row(A, i):
    return type(A)([[A[i, j] for j in range(A.ncols())]])


def _fmpq_mat(A):
    rows = A.to_list() if hasattr(A, "to_list") else A
    return flint.fmpq_mat([[v if isinstance(v, flint.fmpq) else _fq(v) for v in row] for row in rows])


# -- the search -----------------------------------------------------------------------------

@dataclass(frozen=True, repr=False)
class SearchResult(Result):
    """Every row of a search (canonical order), what was searched and how it ran.

    ``report`` is the executor's :class:`~antires_sym.executor.RunReport`
    (``complete`` False after an interruption: ``rows`` then hold the
    finished batches).
    """

    rows: tuple
    candidates: tuple
    dofs: tuple
    points: tuple
    report: object = None
    dps: int = 15
    parameters: dict = field(default=None, compare=False)
    units: object = field(default=None, compare=False)
    """The searched structure's :class:`~antires_sym.units.Units` (the designed values' units)."""

    def ranked(self, by="change"):
        """The realizable antiresonances, best first.

        ``by="change"``: least |alpha| (Method 1) or least beta (appendants);
        ``"margin"``: widest margin to the nearest resonance first;
        ``"sensitivity"``: least |dp/dw| first.  Rows without the key go last;
        ties keep the canonical order.  With avoidance bands (``search(avoid=...)``)
        a design with a natural frequency in a band (``in_band`` not ``"0"``) is left out.
        """
        if by not in RANKS:
            raise InputError(f"unknown ranking {by!r}; choose from {', '.join(RANKS)}")
        good = [r for r in self.rows if r.cls == "antiresonance" and r.in_band in (None, "0")]
        with mpmath.workdps(self.dps + 10):
            def key(r):
                if by == "change":
                    v = abs(mpmath.mpf(r.value))
                elif by == "margin":
                    v = None if r.margin is None else -mpmath.mpf(r.margin)
                else:
                    v = None if r.sensitivity is None else abs(mpmath.mpf(r.sensitivity))
                return (v is None, v if v is not None else 0, r.order)
            return sorted(good, key=key)

    def _summary(self):
        good = sum(r.cls == "antiresonance" for r in self.rows)
        return (f"{len(self.candidates)} candidates x {len(self.dofs)} DOF x {len(self.points)} points: "
                f"{len(self.rows)} rows, {good} realizable antiresonances")

    def _rows(self, by="change", top=20):
        """The ranking (best first, ``top`` rows): name, DOF, w, value, margin, sensitivity, designed values."""
        from .display import cell, property_unit
        from .units import Units

        units = self.units if self.units is not None else Units("none")
        out = []
        for i, r in enumerate(self.ranked(by)[:top], 1):
            designed = []
            for n, v in r.designed:
                unit = property_unit(units, str(n).split(" ")[0])
                designed.append(f"{n} = {cell(_number(v))}" + (f" {unit}" if unit else ""))
            out.append({"rank": i, "candidate": r.name, "dof": r.dof, "w (rad/s)": _number(r.w),
                        "parameter": r.param, "value": _number(r.value), "margin %": _number(r.margin),
                        "resonance (rad/s)": _number(r.resonance), "dp/dw": _number(r.sensitivity),
                        "designed": "; ".join(designed)})
        return out

    def to_frame(self, by="change"):
        """Every realizable antiresonance, ranked ``by`` (pandas DataFrame)."""
        from .display import frame

        return frame(self._rows(by, top=None))

    def to_dict(self):
        """JSON-ready: what was searched, every row (as :meth:`Row.to_dict`)."""
        return {"candidates": len(self.candidates), "dofs": list(self.dofs), "points": len(self.points),
                "dps": self.dps, "rows": [r.to_dict() for r in self.rows]}

    def plot(self, ax=None, by="change", top=15, **kwargs):
        """The ranking as horizontal bars (:func:`antires_sym.plots.search_ranking`)."""
        from .plots import search_ranking

        return search_ranking(self, ax=ax, by=by, top=top, **kwargs)

    def to_jsonl(self):
        """Every row as JSON Lines, canonical order."""
        return "".join(json.dumps(r.to_record()) + "\n" for r in self.rows)

    def to_csv(self):
        """Every row as CSV (:data:`CSV_FIELDS`), canonical order."""
        buf = io.StringIO()
        wr = csv.DictWriter(buf, fieldnames=CSV_FIELDS, lineterminator="\n")
        wr.writeheader()
        for r in self.rows:
            wr.writerow(_csv_row(r))
        return buf.getvalue()


def _number(text):
    """A row's decimal or "p/q" text as a number (:class:`~antires_sym._numbers.Real`, exact for p/q)."""
    from fractions import Fraction

    from ._numbers import Real

    if text is None or text == "":
        return None
    try:
        if "/" in str(text):
            q = Fraction(str(text))
            return Real(decimal_text(q, 15), exact=q)
        return Real(str(text))
    except (ValueError, ZeroDivisionError, TypeError):
        return str(text)


def model_digest(structure):
    """A digest of a structure's exact data (M, K, C, f, element table), for checkpoints."""
    h = hashlib.sha256()
    for A in (structure.M, structure.K, structure.C, structure.f):
        h.update(b"|" if A is None else repr(A.to_list()).encode())
    for e in structure.elements:
        h.update(repr((e.number, e.dofs, e.kind, e.properties)).encode())
    return h.hexdigest()[:32]


def search(structure, candidates, dofs, ws=None, *, Omegas=None, factory=None, harmonic=2, dps=15,
           margins="certified", batch_size=BATCH_SIZE, workers=0, scheduler=None, out=None, resume=False,
           progress=None, note=None, max_megabytes=None, on_batch=None, avoid=()):
    """Evaluate every candidate at every target; the rows of all (candidate, target, root).

    Parameters
    ----------
    structure : Structure
        The host (for a rotor-speed search: the model at the first speed, for
        the DOF and element checks; each speed is built by ``factory``).
    candidates : sequence of Candidate
        From :func:`candidates`.
    dofs : sequence of int
        Target DOF (1-based).
    ws : sequence of rational-like, optional
        Target frequencies (rad/s).
    Omegas : sequence of rational-like, optional
        Rotor speeds instead, w = harmonic x Omega, the structure rebuilt by
        ``factory(Omega)`` at each.
    dps : int
        Digits of the roots, designed values and sensitivities.
    margins : {"certified", "float", "none"}
        The margin to the nearest natural frequency of each design
        (:mod:`~antires_sym.spillover`): certified enclosures
        (``Guard.margins(fast=True)``), the float fast path (uncertified), or
        none.
    batch_size : int
        Candidates per batch (one task, one host solve).
    workers, scheduler :
        Where the batches run (:func:`antires_sym.executor.run`): 0 serial,
        N a LocalCluster of N processes, None one per core, or a scheduler address.
    out : str, optional
        A directory: every finished batch is written there (a
        :class:`~antires_sym.executor.Checkpoint`, each file with its
        checksum), so that an interrupted or killed search can be continued
        with ``resume=True``; once every batch is finished, every row goes to
        ``results.jsonl`` and ``results.csv`` there (:data:`RESULTS`) and the
        manifest says ``"status": "complete"``.  An unfinished run has no
        result file.  On resume a damaged batch file is named (``note``) and
        its batch computed again.
    progress, note :
        Callbacks, see :func:`antires_sym.executor.run`; ``progress=True`` shows
        a bar (tqdm.auto: a widget in a notebook) or plain lines off a terminal.
    on_batch : callable, optional
        ``on_batch(rows)`` after each batch, in this process.
    avoid : sequence of (LO, HI) or "LO:HI", optional
        Avoidance bands, rad/s: each realizable row gets ``in_band``, the
        number of natural frequencies of its design in the bands (exact Sturm
        count, :mod:`antires_sym.multi.resonance`); :meth:`SearchResult.ranked`
        leaves out the designs with one.

    Returns
    -------
    SearchResult

    Raises
    ------
    antires_sym.executor.Interrupted
        On Ctrl-C; ``exc.result`` is the SearchResult of the finished batches.
    antires_sym.errors.WorkLimitError
        The ``--max-seconds`` limit in force (:func:`antires_sym.work.limits`)
        was passed between two batches; ``exc.result`` is the SearchResult of
        the finished batches (kept in ``out`` for ``resume=True``).

    Notes
    -----
    The margins' float work is one small generalized eigensolver per design
    (LAPACK through SciPy).  A threaded BLAS makes it up to ~10 x slower on a
    busy machine, so for serial searches from Python set
    ``OMP_NUM_THREADS=1`` and ``OPENBLAS_NUM_THREADS=1`` before NumPy is
    imported (``antires search`` does; Dask's workers have one thread each).
    """
    candidates = tuple(candidates)
    if not candidates:
        raise InputError("the candidate set is empty")
    if isinstance(progress, bool):  # True: a notebook-aware bar, or plain lines off a terminal (progress.Bar)
        progress = executor.ProgressBar(label="search", unit="batches") if progress else None
    if len({c.index for c in candidates}) != len(candidates):
        raise InputError("two candidates have the same index: make them with search.candidates()")
    dofs = tuple(dict.fromkeys(dofs))
    if not dofs:
        raise InputError("no target DOF")
    for k in dofs:
        structure.dof_index(k)
    if isinstance(dps, bool) or not isinstance(dps, int) or dps < 1:
        raise InputError(f"dps must be a positive integer, got {dps!r}")
    if margins not in MARGINS:
        raise InputError(f"unknown margins {margins!r}; choose from {', '.join(MARGINS)}")
    if structure.damped:
        raise NotSupportedError(f"{structure.name} is damped: a real alpha or beta cannot in general make a DOF "
                                "exactly zero; search an undamped model")
    pts = points(ws, Omegas, harmonic)
    if Omegas is not None and factory is None:
        raise InputError("a rotor-speed search needs the factory that builds the model at each Omega")
    from .multi.targets import as_bands

    avoid = as_bands(avoid)
    ctx = _Context(structure if Omegas is None else None, factory, candidates, dofs, pts, dps, max_megabytes,
                   margins, avoid)
    batches = [executor.Batch(f"p{p.index:04d}-c{ch[0]:06d}", (p.index, ch))
               for p in pts for ch in executor.chunks([c.index for c in candidates], batch_size)]
    params = _parameters(structure, factory, candidates, dofs, pts, dps, batch_size, margins)
    if avoid:
        params["avoid"] = [[str(lo), str(hi)] for lo, hi in avoid]
    checkpoint, results = None, {}
    if out is not None:
        checkpoint = executor.Checkpoint(out, "search", params, len(batches), resume=resume, results=RESULTS,
                                         note=note)
        if resume:  # verified batch files only; a damaged one is named (note) and computed again
            results = checkpoint.resumed([b.key for b in batches], Row.from_dict)
        if len(results) < len(batches):
            checkpoint.begin()  # incomplete: no result file under its name until the run is complete
    done = set(results)

    def on_result(batch, rows):
        if checkpoint is not None:
            checkpoint.save(batch.key, [r.to_record() for r in rows])
        results[batch.key] = rows
        if on_batch is not None:
            on_batch(rows)

    def result(report):
        rows = tuple(sorted((r for rows in results.values() for r in rows), key=lambda r: r.order))
        return SearchResult(rows, candidates, dofs, pts, report, dps, params, units=getattr(structure, "units", None))

    started = time.monotonic()
    try:
        # no estimate of a whole search exists (its cost varies with the candidates' ranks and roots):
        # --max-seconds is enforced between batches; the batches finished are kept (--out, --resume)
        with work.deadline(f"search of {len(candidates)} candidates in {len(batches)} batches", progress=False):
            report = executor.run(evaluate_batch, ctx, batches, workers=workers, scheduler=scheduler,
                                  on_result=on_result, progress=progress, skip=done, note=note)
    except executor.Interrupted as exc:
        exc.result = result(exc.report)
        raise
    except WorkLimitError as exc:  # stopped by --max-seconds between batches: what finished, for the caller
        exc.result = result(executor.RunReport(len(batches), len(results) - len(done), len(done),
                                               executor.default_workers() if workers is None else workers,
                                               "stopped at --max-seconds",
                                               time.monotonic() - started, True))
        raise
    finally:
        if hasattr(progress, "close"):  # a progress.Bar: its heartbeat stops with the run (also on an error)
            progress.close()
    res = result(report)
    if checkpoint is not None:
        checkpoint.finish({RESULTS[0]: res.to_jsonl(), RESULTS[1]: res.to_csv()})
    return res


def _parameters(structure, factory, candidates, dofs, pts, dps, batch_size, margins):
    bases = {json.dumps(c.bases.to_dict(), sort_keys=True) for c in candidates if c.bases is not None}
    model = model_digest(structure) if factory is None else \
        f"{getattr(factory, '__module__', '')}.{getattr(factory, '__qualname__', factory)}"
    return {"model": model, "candidates": [c.name for c in candidates], "dofs": list(dofs),
            "points": [[str(p.w), None if p.Omega is None else str(p.Omega)] for p in pts],
            "dps": dps, "batch_size": batch_size, "bases": sorted(bases), "margins": margins}

"""The evaluation of one batch of a search: the host solved once, every candidate's rows.

:func:`evaluate_batch` is the executor's task (:mod:`antires_sym.executor`):
one :class:`_BatchHost` (R f and every receptance column the batch needs, one
elimination), then per candidate one Method 1 or Method 3 response, the
certified roots of every target DOF, the designed values, dp/dw
(:mod:`.derivative`) and the margins to resonance (:mod:`antires_sym.spillover`).
"""

from dataclasses import dataclass

import flint
import mpmath
from sympy import QQ
from sympy.polys.matrices import DomainMatrix

from ..errors import NotSupportedError, PrecisionError, ResonanceError
from ..impedance import Receptance
from ..methods.modification import Modification, design_value
from ..roots.root import poly_key
from ..spillover import Guard
from .derivative import _fq, _WDerivative
from .rows import Row

__all__ = ["evaluate_batch"]


# -- evaluation of one batch ----------------------------------------------------------------

@dataclass(frozen=True)
class _Context:
    """What every batch of a search shares (sent to each worker once)."""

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

_FACTOR_ROOTS = {}
"""The certified roots of each irreducible factor at each dps (:func:`~antires_sym.roots.isolate_factors`'s
cache, keyed by the factor's exact form), of each numerator met (:meth:`DofResponse.roots
<antires_sym.response.DofResponse.roots>`), and each root's texts and design value (:class:`_RootTexts`):
shared by every candidate a process evaluates, because the numerators of different candidates share
factors (those of a subset that the other elements' change leaves alone: on the helicopter 1907
factors of 111 candidates are 578 distinct ones, their 3282 realizable roots 1510 distinct ones).
Each entry is a function of its key only, so the rows do not depend on what came before."""

_FACTOR_ROOTS_MAX = 50_000
"""Entries kept at most (all cleared when full): some tens of MB at most."""


def _factor_roots():
    if len(_FACTOR_ROOTS) > _FACTOR_ROOTS_MAX:
        _FACTOR_ROOTS.clear()
    return _FACTOR_ROOTS


_HOST = {}
"""The last batch host (structure, w, size limit) -> :class:`_BatchHost`, kept for the next batch: the
batches of a point are consecutive and share its solve (every entry is exact, so a host with more
columns gives the same numbers).  Cleared when a search ends, as :data:`_FACTOR_ROOTS`."""


def _batch_host(s, w, need, max_megabytes=None):
    """The :class:`_BatchHost` of ``need`` at w: the last one when it has those columns, else one for the union
    of its columns and ``need`` from one more solve (of the missing columns only) when the union is at
    most twice ``need`` (on the helicopter: two hosts for the 28 batches of a point), else one for ``need``."""
    entry = _HOST.get("last")
    rc = None
    if entry is not None and entry[0] is s and entry[1] == (w, max_megabytes):
        host = entry[2]
        if all(d in host.pos for d in need):
            return host
        union = sorted(set(host.need) | set(need))
        if len(union) <= 2 * len(need):
            need, rc = union, host.receptance
    host = _BatchHost(s, w, need, max_megabytes, receptance=rc)
    _HOST["last"] = (s, (w, max_megabytes), host)
    return host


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
        host = getattr(s, "batch_host", lambda *a: _batch_host(s, *a))(w, sorted(need), ctx.max_megabytes)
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
        resp = d.response(s, w, receptance=host, **({"dofs": ctx.dofs} if isinstance(d, Modification) else {}))
    except ResonanceError as exc:
        return [_noted(point, c, k, f"resonance: {exc}") for k in ctx.dofs]
    deriv = margin = None
    shared = _factor_roots()
    texts = _RootTexts(d, s, resp.lower, dps, shared)
    table = [(k, None if dr.identically_zero else dr.roots(dps, cache=shared)) for k, dr in
             ((k, resp[k]) for k in ctx.dofs)]
    sharing = {}  # id(root) -> the DOF at whose g_k it is a realizable antiresonance (dp/dw shares its solve)
    for k, roots in table:
        for cr in roots or ():
            if cr.cls == "antiresonance":
                sharing.setdefault(id(cr.root), []).append(k)
    rows = []  # (Row or its fields, the root whose margin the row takes)
    for k, roots in table:
        if roots is None:
            rows.append((_noted(point, c, k, "identically zero"), None))
            continue
        if not roots:
            rows.append((_noted(point, c, k, "no root"), None))
            continue
        for i, cr in enumerate(roots):
            r = cr.root
            extra, wants = {}, None
            if cr.cls == "antiresonance":
                if deriv is None:
                    deriv = _WDerivative(host, d, s, w, ctx.dofs)
                    margin = _Margins(guard, d, w, ctx.margins) if guard is not None else None
                extra["designed"] = texts.designed(r)
                extra["sensitivity"] = deriv.at(k, cr, resp, dps, share=sharing[id(r)])
                if margin is not None:
                    margin.want(cr)
                    wants = cr
                if ctx.avoid:
                    extra["in_band"] = _in_band(guard if guard is not None else Guard(s), d, cr, ctx.avoid)
            rows.append((dict(_base_row(point, c, k), root=i, cls=cr.cls, realizable=cr.realizable,
                              value=texts.value(r), multiplicity=r.multiplicity, radius=texts.radius(r), **extra),
                         wants))
    if margin is not None:
        margin.compute()  # every design of the candidate at once (one stacked eigensolve)
    out = []
    for row, cr in rows:
        if isinstance(row, dict):
            if cr is not None:
                row["margin"], row["resonance"] = margin.at(cr)
            row = Row(**row)
        out.append(row)
    return out


class _RootTexts:
    """The texts of each distinct root of one candidate's response, formatted once.

    A root shared by several DOF (the same root object of the same factor:
    symmetric DOF, or the factor g_k shares with Delta), or by several
    candidates (``shared``: the roots of a factor are isolated once per
    process), gets its value and radius texts and the value its designed
    values come from once; the designed values once per candidate.  They come
    from the certified root, not its dps-digit text (as alpha or beta: near
    alpha = -1 they differ).
    """

    def __init__(self, design, structure, lower, dps, shared=None):
        self.design, self.structure, self.lower, self.dps = design, structure, lower, dps
        self._shared = {} if shared is None else shared  # ("texts", id(root)) -> (root, {what: text})
        self._done = {}  # id(root) -> (root, designed values); the root kept, so that its id is not reused

    def _texts(self, r):
        key = ("texts", id(r))
        entry = self._shared.get(key)
        if entry is None or entry[0] is not r:
            entry = self._shared[key] = (r, {})
        return entry[1]

    def value(self, r):
        t = self._texts(r)
        if "value" not in t:
            t["value"] = r.text.replace(" ", "") if not r.is_real else r.text
        return t["value"]

    def radius(self, r):
        t = self._texts(r)
        if "radius" not in t:
            t["radius"] = mpmath.nstr(r.radius, 3)
        return t["radius"]

    def designed(self, r):
        entry = self._done.get(id(r))
        if entry is None or entry[0] is not r:
            t = self._texts(r)
            key = ("design value", self.lower, self.dps)
            if key not in t:
                t[key] = design_value(r, self.lower, self.dps)
            entry = self._done[id(r)] = (r, _designed(self.design, self.structure, t[key], self.dps))
        return entry[1]


def _in_band(guard, design, cr, bands):
    """Natural frequencies of the design at the root ``cr`` in the avoidance bands, counted exactly (text).

    The Sturm count of :mod:`antires_sym.multi.resonance` on the root's refined
    enclosures; a band edge the count cannot separate from a natural frequency
    gives ``"undecided"`` (the row is dropped from a ranking with bands).
    """
    from ..multi.resonance import Counter
    from ..roots import refine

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

    :meth:`antires_sym.spillover.Guard.margins_many` (``kind="certified"``,
    with ``fast=True``: the eigenbases checked by float64 bounds, Arb when
    they are not tight) or
    :meth:`~antires_sym.spillover.Guard.float_margins_many` (``"float"``) on the
    candidate's pencil, built once: every root asked for (:meth:`want`) is
    checked in one call (:meth:`compute`: one stacked eigensolve and residual
    product over the candidate's designs); a root shared by several DOF (the
    same root of the same factor: symmetric DOF, or every fuselage DOF under a
    rotor change) is checked once.
    """

    def __init__(self, guard, design, w, kind):
        self.guard, self.pencil, self.w, self.kind = guard, guard.pencil([design]), w, kind
        self._done, self._wanted, self._reprs = {}, {}, {}

    def _key(self, cr):
        f = cr.root.factor
        entry = self._reprs.get(id(f))
        if entry is None or entry[0] is not f:  # the factor kept, so that its id is not reused
            entry = self._reprs[id(f)] = (f, poly_key(f))
        return (entry[1], cr.root.text)

    def want(self, cr):
        """Ask for the margin at the root ``cr`` (computed by the next :meth:`compute`)."""
        key = self._key(cr)
        if key not in self._done:
            self._wanted.setdefault(key, cr)

    def compute(self):
        """The margins of every root asked for, in one stacked check."""
        if not self._wanted:
            return
        keys, crs = list(self._wanted), [[cr] for cr in self._wanted.values()]
        self._wanted = {}
        if self.kind == "certified":
            sps = self.guard.margins_many(self.pencil, crs, [self.w], fast=True, modes=False)
        else:
            sps = self.guard.float_margins_many(self.pencil, crs, [self.w])
        for key, sp in zip(keys, sps):
            (m,) = sp.margins
            near = m.nearest
            if self.kind == "certified":
                pct = m.percent.str(6, radius=False) if m.percent.is_finite() else "inf"
            else:
                pct = f"{m.percent:.6g}"
            self._done[key] = (pct, None if near is None else near.text)

    def at(self, cr):
        """(margin %, nearest natural frequency rad/s) as text, 6 digits."""
        key = self._key(cr)
        if key not in self._done:
            self.want(cr)
            self.compute()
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

    def __init__(self, structure, w, need, max_megabytes=None, receptance=None):
        rc = Receptance(structure, w, max_megabytes=max_megabytes) if receptance is None else receptance
        rc.prepare(need)
        self.receptance = rc  # its solved columns, for a host of more columns at the same w (_batch_host)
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



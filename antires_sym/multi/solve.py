"""Several targets, several parameters: every design, certified and classified (``antires solve``).

:func:`solve` takes a host, p parameter groups (:mod:`.groups`) and targets
(k, w) (:mod:`.targets`), builds the exact response at each target frequency
(:mod:`.response`, one host solve per w), and solves the equations
E_j = numerator of x_kj at w_j (after cancelling its common factor with that
w's Delta) = 0:

``square`` (as many targets as parameters)
    every complex solution by exact elimination (:mod:`.elimination`), the
    count beside the Bezout and multi-homogeneous bounds; every real solution
    enclosed exactly (its class: the minimal polynomial of a separating
    coordinate and the others as fractions of it) and isolated by a Krawczyk
    box (:mod:`.certify`) proven to contain exactly one solution, refined to
    ``dps`` digits.
``over`` (more targets)
    a square subsystem solved as above; each of its solutions is kept when the
    other equations vanish there, decided exactly on its class.
``under`` (fewer targets)
    the realizable design of least cost (:mod:`.cost`) from the exact
    Lagrange critical-point equations, certified like a square system.

Classes of a solution:

``realizable``
    real, every alpha_i > -1 and beta_i > 0, and Delta != 0 at every target w;
``non-realizable``
    real but at or beyond a bound (complex solutions are counted, not listed);
``spurious``
    a Delta vanishes there: the numerators and Delta share it (the structure
    resonates; the response is not zero) -- never a design.

For each realizable design the spill-over guard (:mod:`~antires_sym.spillover`)
gives the natural frequencies of the modified structure nearest each target
and the margins; ``band`` rejects designs with a resonance within +/- band %.
"""

import contextlib
import itertools
import time
from dataclasses import dataclass, field, replace

import flint
import mpmath

from .. import work
from .._numbers import Real
from ..display import Result, jsonable, property_unit
from ..errors import (
    InputError,
    NoSolutionError,
    PrecisionError,
    ResonanceError,
    WorkLimitError,
)
from ..impedance import Receptance
from ..rational import as_rational
from ..roots import MAX_DPS, isolate, refine
from . import elimination as elim
from .certify import System
from .cost import Cost, lagrange
from .groups import as_groups
from .reduce import reduced
from .resonance import Counter
from .response import multi_response
from .targets import ResonanceTarget, Target, as_bands, as_resonances, as_targets

__all__ = ["Solution", "SolveResult", "solve", "MAX_PARAMETERS", "MAX_SOLUTIONS"]

MAX_PARAMETERS = 3
"""The exact elimination handles up to three parameters."""
MAX_SOLUTIONS = 2000
"""Work limit: the multi-homogeneous bound of the system to eliminate (complex solutions it may have)."""


@dataclass(frozen=True, repr=False)
class Solution(Result):
    """One real solution (design) of the system, certified.

    Attributes
    ----------
    values : tuple of Real
        The parameters to ``dps`` significant digits, in group order: mpmath numbers
        (:class:`~antires_sym._numbers.Real`) whose ``.text`` is the decimal (``str(v)`` too).
    balls : tuple of flint.arb
        Enclosures of the parameters (from the exact class of the solution).
    radius : mpmath.mpf
        Rigorous bound on |values[i] - p_i| for every i.
    cls : str
        ``"realizable"``, ``"non-realizable"`` or ``"spurious"``.
    reason : str
        Why it is not realizable (the bound it violates, or the Delta that vanishes).
    certified : bool
        A Krawczyk box proves it is the only solution in ``box``.
    box : tuple of flint.arb or None
    degree : int
        The degree of its class (the number of conjugate solutions it stands for).
    cost : flint.arb or None
        The design's cost (under-determined systems).
    margins : Spillover or None
        Natural frequencies of the modified structure near each target (realizable designs).
    designed : tuple
        Per group, the designed property values.
    """

    values: tuple
    balls: tuple
    radius: object
    cls: str
    reason: str = ""
    certified: bool = False
    box: tuple = None
    degree: int = 1
    cost: object = None
    margins: object = None
    designed: tuple = ()
    modes: tuple = ()
    """Per resonance target: (W, j), the design's natural frequency at W is the j-th (1 = lowest, rigid-body
    modes included), counted exactly (Sturm; :mod:`.resonance`)."""
    in_bands: tuple = ()
    """Per avoidance band: (LO, HI, n), n natural frequencies of the design in [LO, HI], counted exactly."""

    @property
    def realizable(self):
        return self.cls == "realizable"

    @property
    def rejected(self):
        """True when the spill-over band rejects this design, or a natural frequency lies in an avoidance band."""
        return (self.margins is not None and self.margins.rejected) or any(n for _, _, n in self.in_bands)

    @property
    def reject_reason(self):
        """Why :attr:`rejected` ("" when not)."""
        if self.margins is not None and self.margins.rejected:
            return self.margins.reason
        bad = [f"{n} natural frequenc{'y' if n == 1 else 'ies'} in {lo}..{hi} rad/s" for lo, hi, n in self.in_bands
               if n]
        return "rejected: " + "; ".join(bad) if bad else ""

    def value(self, i, dps=None):
        """Parameter i (0-based) as an mpmath number (at the precision of ``values``)."""
        with mpmath.workdps(dps or len(self.values[i].text) + 5):
            return mpmath.mpf(self.values[i].text)

    @property
    def texts(self):
        """The values as decimal text (what ``values`` held before they were numbers)."""
        return tuple(v.text for v in self.values)

    def _summary(self):
        return f"{self.cls} ({', '.join(self.texts)})" + (" rejected" if self.rejected else "")

    def _row(self):
        row = {f"p{i + 1}": v for i, v in enumerate(self.values)}
        row.update({"class": self.cls, "cost": None if self.cost is None else _arb_mid(self.cost),
                    "radius": self.radius, "certified": self.certified,
                    "margin %": None if self.margins is None else self.margins.worst.percent_float,
                    "rejected": self.rejected, "reason": self.reason or (self.margins.reason if self.rejected else "")})
        return row

    def to_dict(self):
        return jsonable({k: v for k, v in self._row().items()})


@dataclass(frozen=True, repr=False)
class SolveResult(Result):
    """Everything :func:`solve` found.

    Attributes
    ----------
    groups : tuple of Group
    targets : tuple of Target
    system : str
        ``"square"``, ``"under"`` or ``"over"``.
    responses : dict
        {w: MultiResponse}.
    equations : tuple of fmpq_mpoly
        The target equations (cancelled numerators), in target order.
    complex_solutions : int
        Distinct complex solutions of the system solved (square: the targets'
        system; over: the common solutions; under: the critical points).
    bound, bezout : int
        Multi-homogeneous and total-degree Bezout bounds of the system solved.
    solutions : tuple of Solution
        Every real solution, sorted by class (realizable first) then value.
    least_cost : Solution or None
        Under-determined: the realizable, not rejected, critical point of least cost.
    common : bool or None
        Over-determined: whether a common solution exists off every Delta = 0
        (decided exactly; the spurious points where Delta and every numerator
        at one w vanish are common to all targets at that w, and do not count).
    notes : tuple of str
    cost : Cost or None
    band : QQ or None
    dps : int
    """

    groups: tuple
    targets: tuple
    system: str
    responses: dict
    equations: tuple
    complex_solutions: int
    bound: int
    bezout: int
    solutions: tuple
    least_cost: object = None
    common: object = None
    notes: tuple = ()
    cost: object = None
    band: object = None
    dps: int = 30
    model: str = ""
    elimination: object = field(default=None, repr=False, compare=False)
    timings: dict = field(default_factory=dict, repr=False, compare=False)
    """CPU seconds per stage: response, elimination, certification, spillover (and sturm: the counts of
    resonance targets and avoidance bands, when there are any)."""
    resonances: tuple = ()
    """The resonance targets (:class:`~antires_sym.multi.targets.ResonanceTarget`)."""
    avoid: tuple = ()
    """The avoidance bands (LO, HI), rad/s."""
    infimum: object = None
    """Under-determined with avoidance bands: a design on a band edge cheaper than :attr:`least_cost`
    (the infimum over the designs free of the bands, not attained), or None."""
    units: object = field(default=None, compare=False)
    """The model's :class:`~antires_sym.units.Units`: the designed values' units."""

    def _units(self):
        from ..units import Units

        return self.units if self.units is not None else Units("none")

    @property
    def params(self):
        return tuple(g.name for g in self.groups)

    @property
    def designs(self):
        """The realizable solutions the band does not reject."""
        return tuple(s for s in self.solutions if s.realizable and not s.rejected)

    def to_dict(self):
        """JSON-ready, every number a JSON number with its text (:func:`~antires_sym._numbers.numbers_in`):
        the keys of ``antires solve --json``."""
        from .._numbers import numbers_in

        def sol(s):
            out = {"values": list(s.texts), "radius": mpmath.nstr(s.radius, 3), "class": s.cls,
                   "realizable": s.realizable, "certified": s.certified, "degree": s.degree,
                   "box": [b.str(8, radius=True) for b in s.box] if s.box else None,
                   "margins": s.margins.to_dict() if s.margins is not None else None,
                   "rejected": s.rejected,
                   "designed": [{"parameter": g.name, "what": str(what), "name": n, "base": str(base),
                                 "value": _num(v, self.dps), "unit": property_unit(self._units(), n)}
                                for g, rows in zip(self.groups, s.designed) for what, n, base, v in rows]}
            if s.reason:
                out["reason"] = s.reason
            if s.rejected:
                out["reason"] = s.reject_reason
            if s.modes:
                out["modes"] = [{"w": str(w), "mode": j} for w, j in s.modes]
            if s.in_bands:
                out["in_bands"] = [{"band": [str(lo), str(hi)], "count": n} for lo, hi, n in s.in_bands]
            if s.cost is not None:
                out["cost"] = s.cost.str(12, radius=False)
            return out

        out = {"model": self.model, "parameters": [g.to_dict() for g in self.groups],
               "targets": [t.to_dict() for t in self.targets], "system": self.system,
               "complex_solutions": self.complex_solutions,
               "real_solutions": len(self.solutions), "bound": self.bound, "bezout": self.bezout,
               "dps": self.dps, "band": None if self.band is None else str(self.band),
               "cost": None if self.cost is None else {"kind": self.cost.kind,
                                                       "coefficients": [str(c) for c in self.cost.coefficients]},
               "solutions": [sol(s) for s in self.solutions], "notes": list(self.notes),
               "units": self._units().to_dict()}
        if self.resonances:
            out["resonances"] = [str(r.w) for r in self.resonances]
        if self.avoid:
            out["avoid"] = [[str(lo), str(hi)] for lo, hi in self.avoid]
        if self.system == "under":
            out["least_cost"] = None if self.least_cost is None else self.solutions.index(self.least_cost)
            if self.infimum is not None:
                out["infimum"] = sol(self.infimum)
        if self.system == "over":
            out["common_solution"] = self.common
        return numbers_in(out)

    # -- the result protocol (antires_sym.display): the CLI's solve table in Python --

    def _change(self, s):
        """The squared distance of a solution from no change (alpha = 0, beta = 1), for sorting."""
        return sum((float(b.mid()) - (0.0 if g.kind == "alpha" else 1.0)) ** 2 for g, b in zip(self.groups, s.balls))

    def ranked(self):
        """The solutions best first: realizable and not rejected, then by cost (the least-cost
        criterion when one is given, else the distance from no change), then the others."""
        def key(s):
            cost = float(s.cost.mid()) if s.cost is not None else self._change(s)
            return (not s.realizable, s.rejected, {"realizable": 0, "non-realizable": 1}.get(s.cls, 2), cost)

        return tuple(sorted(self.solutions, key=key))

    def _summary(self):
        return (f"{self.system} system in {', '.join(self.params)} for DOF "
                f"{', '.join(str(t.dof) for t in self.targets)}: {len(self.solutions)} real solutions, "
                f"{len(self.designs)} designs")

    def _rows(self):
        rows = []
        units = self._units()
        for s in self.ranked():
            row = {g.name: v for g, v in zip(self.groups, s.values)}
            for values in s.designed:
                for what, n, _base, v in values:
                    unit = property_unit(units, n)
                    where = f"element {what}" if str(what).isdigit() else str(what)
                    row[f"{n} of {where}" + (f" ({unit})" if unit else "")] = v
            row.update({"class": s.cls, "cost": None if s.cost is None else _arb_mid(s.cost),
                        "change": self._change(s), "certified": s.certified,
                        "margin %": None if s.margins is None else s.margins.worst.percent_float,
                        "rejected": s.rejected, "reason": s.reason or (s.margins.reason if s.rejected else "")})
            rows.append(row)
        return rows

    def plot(self, ax=None, **kwargs):
        """The zero curves in the plane of two parameters (:func:`antires_sym.plots.zero_curves`)."""
        from ..plots import zero_curves

        return zero_curves(self, ax=ax, **kwargs)


def _arb_mid(b):
    return mpmath.mpf(b.mid().str(20, radius=False)) if hasattr(b, "mid") else b


def _num(v, dps):
    if isinstance(v, mpmath.mpf):
        return mpmath.nstr(v, dps)
    return str(v)


# -- the solver ----------------------------------------------------------------------------

def solve(model, groups, targets=(), *, cost=None, dps=30, band=None, omega=None, max_solutions=None,
          resonances=(), avoid=()):
    """Every design that makes each target DOF antiresonant at its frequency, certified and classified.

    Parameters
    ----------
    model : Structure, receptance host, or callable
        A :class:`~antires_sym.model.Structure` (solved here at each target
        w), a host with the receptance protocol (``host.w``,
        ``host.response()``, ``host.columns(dofs)``, ``host.structure``; its
        one w), or a callable w -> host.
    groups : sequence
        The parameter groups: Modification (alpha), Appendant or Design (beta).
    targets : sequence
        Target objects, (dof, w) pairs, or "K@W" / "K" texts (K at ``omega``).
    cost : Cost, sequence of weights, "mass", or None
        Under-determined systems: the cost to minimize (default: unit weights).
    dps : int
        Significant digits of the reported values.
    band : rational-like, optional
        Percent: reject designs with a natural frequency within +/- band % of
        a target (spill-over guard).
    omega : rational-like, optional
        The frequency of targets given without one.
    max_solutions : int, optional
        Work limit on the multi-homogeneous bound (default :data:`MAX_SOLUTIONS`).
    resonances : sequence of rational-like
        Resonance targets W (rad/s): the modified structure has a natural
        frequency at W, det Z(W; p) = 0, i.e. Delta(p) = 0 at W.  Each counts
        as one equation beside the antiresonance targets; each design says
        which natural frequency (by order) it puts at W (``Solution.modes``).
    avoid : sequence of (LO, HI) or "LO:HI"
        Avoidance bands, rad/s: a design with a natural frequency in
        [LO, HI] is rejected (counted exactly: ``Solution.in_bands``).

    Returns
    -------
    SolveResult

    Raises
    ------
    WorkLimitError
        More than :data:`MAX_PARAMETERS` parameters, or a bound above the limit.
    InputError
        Bad groups (changing nothing, dependent), targets (unknown DOF, at a
        host resonance, dependent), or a cost of the wrong length.

    Examples
    --------
    >>> from antires_sym.models import helicopter
    >>> from antires_sym.methods.modification import Modification
    >>> r = solve(helicopter(), [Modification((12, 19)), Modification((13, 18))], ["31", "27"], omega=60, dps=12)
    >>> r.system, r.complex_solutions, r.bound
    ('square', 8, 8)
    """
    from .. import _args
    from ..model import Structure

    dps = _args.dps(dps)
    if not (isinstance(model, Structure) or callable(model) or (hasattr(model, "columns") and hasattr(model, "w"))):
        raise InputError(f"model must be a Structure, a receptance host (w, response(), columns(dofs), structure) "
                         f"or a callable w -> host, got {model!r} (a {type(model).__name__})")
    groups = as_groups(groups)
    resonances = as_resonances(resonances)
    avoid = as_bands(avoid)
    none_given = targets is None or (hasattr(targets, "__len__") and len(targets) == 0)  # not bool(): arrays
    targets = () if (resonances and none_given) else as_targets(targets, omega)
    for r in resonances:
        if any(t.w == r.w for t in targets):
            raise InputError(f"resonance target w = {r.w} rad/s is also an antiresonance target's frequency: a "
                             "DOF cannot be antiresonant where the structure resonates")
    p = len(groups)
    if p > MAX_PARAMETERS:
        raise WorkLimitError(f"{p} parameters: the exact elimination is limited to {MAX_PARAMETERS} "
                             "(the number of solutions grows as p! prod rank(D_i))")
    limit = MAX_SOLUTIONS if max_solutions is None else max_solutions
    band = None if band is None else as_rational(band, "band (percent)")
    structure = model if isinstance(model, Structure) else None
    hosts = _hosts(model, tuple(targets) + resonances)
    notes = []
    responses = {}
    times = {"response": 0.0, "elimination": 0.0, "certification": 0.0, "spillover": 0.0}
    for w, host in hosts.items():
        try:
            with _stage(times, "response"):
                responses[w] = multi_response(host, None, groups)
        except ResonanceError as exc:
            ks = ", ".join(str(t.dof) for t in targets if t.w == w)
            if not ks:
                raise ResonanceError(f"resonance target w = {w} rad/s: the host itself resonates at w ({exc}), "
                                     "so Delta at w is not defined; choose another frequency") from None
            raise ResonanceError(f"target DOF {ks} at w = {w} rad/s: the host resonates at w ({exc}); "
                                 "choose another frequency") from None
    if structure is None:
        structure = next(iter(hosts.values())).structure
    ctx = next(iter(responses.values())).ctx
    eqs, active = [], []
    for t in targets:
        dr = responses[t.w][t.dof]
        if dr.identically_zero:
            notes.append(f"{t}: x_{t.dof} is zero for every design (dropped from the system)")
            continue
        if not dr.cancelled.is_constant():
            notes.append(f"{t}: g_{t.dof} and Delta share a factor of degrees {tuple(dr.cancelled.degrees())} "
                         "(a spurious component: the structure resonates there), cancelled")
        eqs.append(dr.numerator)
        active.append(t)
    for r in resonances:
        eqs.append(responses[r.w].Delta)
        active.append(r)
    if not eqs:
        raise InputError("every target is zero for every design: there is nothing to solve")
    ar_ws = sorted({t.w for t in active if not isinstance(t, ResonanceTarget)})
    dens = [responses[w].Delta for w in ar_ws]
    m = len(eqs)
    kind = "square" if m == p else "under" if m < p else "over"
    ctxinfo = _Context(groups, active, dens, dps, structure, band, ctx, times, ar_ws, resonances, avoid, model)
    if any(e.is_constant() for e in eqs):
        bad = [str(t) for t, e in zip(active, eqs) if e.is_constant() and not isinstance(t, ResonanceTarget)]
        if bad:
            notes.append(f"{'; '.join(bad)}: the numerator is a nonzero constant, never zero")
        bad = [str(t.w) for t, e in zip(active, eqs) if e.is_constant() and isinstance(t, ResonanceTarget)]
        if bad:
            notes.append(f"Delta at w = {', '.join(bad)} rad/s is a nonzero constant: no design puts a natural "
                         "frequency there")
        return SolveResult(groups, targets, kind, responses, tuple(eqs), 0, 0, 0, (), None,
                           False if kind == "over" else None, tuple(notes), None, band, dps, structure.name,
                           resonances=resonances, avoid=avoid, units=getattr(structure, "units", None))
    if kind == "square":
        system = eqs
        _check_limit(system, limit)
        with _stage(times, "elimination"):
            el = _eliminate(system, ctx, dens, active)
        sols, count = _solutions(el, system, ctxinfo, notes)
        return _result(groups, targets, kind, responses, eqs, count, system, sols, notes, None, None, band, dps,
                       structure, el, times=times, info=ctxinfo)
    if kind == "over":
        return _over(groups, targets, responses, eqs, ctxinfo, notes, band, dps, structure, limit)
    if cost is None:
        cost = Cost.weighted([1] * p)
    elif isinstance(cost, str):
        if cost != "mass":
            raise InputError(f"unknown cost {cost!r}: give weights (e.g. 1,4) or 'mass'")
        cost = Cost.mass(groups, structure)
    elif not isinstance(cost, Cost):
        cost = Cost.weighted(cost)
    if len(cost.coefficients) != p:
        raise InputError(f"the cost has {len(cost.coefficients)} coefficients for {p} parameters")
    system, extra = lagrange(eqs, ctx, cost)
    _check_limit(system, limit)
    with _stage(times, "elimination"):
        el = _eliminate(system, ctx, dens, active, lagrange_system=True)
    classes = [c for c in el.classes if all(_vanishes(c, e, ctxinfo) for e in extra)]
    el = elim.Elimination(tuple(classes), el.form, el.eliminant, el.removed)
    f = cost.polynomial(ctx)
    sols, count = _solutions(el, system, ctxinfo, notes, cost=f)
    feasible = [s for s in sols if s.realizable and not s.rejected]
    best = min(feasible, key=lambda s: float(s.cost.mid())) if feasible else None
    if best is not None:
        ties = [s for s in feasible if s is not best and s.cost.overlaps(best.cost)]
        if ties:
            notes.append(f"{len(ties)} other critical point(s) have a cost not separated from the least one's "
                         "at this precision")
        notes.extend(_boundary_note(eqs, ctx, groups, f, best, ctxinfo))
    edge = _band_edge(eqs, active, ctx, dens, f, best, ctxinfo, notes, limit) if avoid else None
    out = _result(groups, targets, kind, responses, eqs, count, system, sols, notes, best, None, band, dps,
                  structure, el, cost, times=times, info=ctxinfo)
    return replace(out, infimum=edge) if edge is not None else out


def _band_edge(eqs, active, ctx, dens, f, best, info, notes, limit):
    """Under-determined with avoidance bands: the least cost on a band's edge, when below ``best``'s.

    The designs free of the bands form an open part of the target set; its
    boundary is where a natural frequency sits on a band edge E (Delta_E = 0).
    With one equation fewer than parameters, {targets, Delta_E = 0} is square:
    its realizable solutions with no other natural frequency in the bands
    (exactly one in the closed bands: the one at E) are limits of free
    designs, and the least cost over the free designs is the least of
    ``best`` and theirs.  A cheaper edge design is returned (and noted): the
    infimum, not attained (a natural frequency exactly at E is in the band).
    """
    if len(eqs) + 1 != len(info.groups):
        notes.append("avoidance bands with two or more parameters beyond the targets: only the critical points "
                     "of the cost are checked (the band edges are not searched)")
        return None
    found = None
    for lo, hi in info.avoid:
        for E in sorted({lo, hi}):
            if E == 0:
                continue
            D = info.edge_delta(E)
            if D is None or D.is_constant():
                continue
            system = list(eqs) + [D]
            try:
                _check_limit(system, limit)
                with _stage(info.times, "elimination"):
                    el = _eliminate(system, ctx, dens, list(active) + [ResonanceTarget(E)])
            except WorkLimitError:
                notes.append(f"the band edge w = {E} rad/s was not searched (above the work limit)")
                continue
            except InputError:
                continue  # the targets and Delta_E share a component: no isolated edge point
            sub = _Context(info.groups, list(active) + [ResonanceTarget(E)], info.dens, info.dps, info.structure,
                           info.band, ctx, info.times, info.ar_ws, info.resonances, info.avoid, info.model)
            sub._guard, sub._counter, sub._pencil, sub._edges = info._guard, info._counter, info._pencil, info._edges
            sols, _ = _solutions(el, system, sub, [], cost=f)
            for x in sols:
                if (x.realizable and not (x.margins is not None and x.margins.rejected)
                        and sum(n for _, _, n in x.in_bands) == 1
                        and (found is None or x.cost < found[0].cost)):
                    found = (x, E)
    if found is None or (best is not None and not found[0].cost < best.cost):
        return None
    x, E = found
    notes.append(f"the least cost over the designs free of the bands is not attained: it is approached at a band "
                 f"edge, ({', '.join(map(str, x.values))}) with a natural frequency at exactly w = {E} rad/s, cost "
                 f"{x.cost.str(10, radius=False)} (SolveResult.infimum)")
    return x


class _Context:
    """What the certification of every solution needs (and the spill-over guard, built once)."""

    def __init__(self, groups, targets, dens, dps, structure, band, ctx, times, ar_ws=None, resonances=(),
                 avoid=(), model=None):
        self.groups, self.targets, self.dens, self.dps = groups, targets, dens, dps
        self.structure, self.band, self.ctx, self.times = structure, band, ctx, times
        self.ar_ws = sorted({t.w for t in targets}) if ar_ws is None else ar_ws
        self.resonances, self.avoid, self.model = resonances, avoid, model
        self._guard = self._counter = self._pencil = None
        self._edges = {}
        self._roots = {}

    def isolated(self, q, dps=None):
        """The roots of q isolated at ``dps`` digits (default dps + 10), once per q and digits (a degree-46 q
        with 3,000-bit coefficients takes seconds, and each class asks several times: its Deltas, its real
        roots)."""
        key = (str(q), self.dps + 10 if dps is None else dps)
        if key not in self._roots:
            self._roots[key] = isolate(q, key[1])
        return self._roots[key]

    def counter(self):
        """The Sturm counter of the modified structure (:mod:`.resonance`)."""
        if self._counter is None:
            self._counter = Counter(self.pencil())
        return self._counter

    def pencil(self):
        """The pencil of the host with the groups, built once: its float, Arb and rigid-body parts are
        computed once for every design's spill-over check and Sturm count."""
        if self._pencil is None:
            self._pencil = self.guard().pencil([g.change for g in self.groups])
        return self._pencil

    def edge_delta(self, w):
        """Delta(p) at w (an avoidance band's edge), or None when the host resonates at w."""
        if w not in self._edges:
            try:
                self._edges[w] = multi_response(_hosts(self.model, (Target(0, w),))[w], None, self.groups).Delta
            except InputError:  # the host resonates at w, or is known at another w only
                self._edges[w] = None
        return self._edges[w]

    def guard(self):
        from ..spillover import Guard

        if self._guard is None:
            self._guard = Guard(self.structure)
        return self._guard


@contextlib.contextmanager
def _stage(times, name):
    """Add the CPU time of the block to times[name]."""
    t0 = time.process_time()
    try:
        yield
    finally:
        times[name] = times.get(name, 0.0) + time.process_time() - t0


def _hosts(model, targets):
    ws = sorted({t.w for t in targets})
    if hasattr(model, "columns") and hasattr(model, "w"):
        other = [w for w in ws if w != model.w]
        if other:
            raise InputError(f"the host is known at w = {model.w} rad/s only; targets at w = "
                             f"{', '.join(str(w) for w in other)} need a model or a host per frequency")
        return {model.w: model}
    if callable(model) and not hasattr(model, "M"):
        return {w: model(w) for w in ws}
    return {w: Receptance(model, w) for w in ws}


def _check_limit(system, limit):
    total, perm = elim.bezout_bounds(system)
    if perm > limit:
        raise WorkLimitError(f"the system may have up to {perm} solutions (multi-homogeneous bound; total-degree "
                             f"Bezout {total}), above the work limit of {limit}: fewer or smaller parameter groups "
                             "(rank of each change), or a higher limit")


def _eliminate(system, ctx, dens, active, lagrange_system=False):
    # no estimate of the elimination exists (its cost is the gcds over the eliminant's number fields): the
    # --max-seconds limit is enforced while it runs, between its steps
    what = "the critical-point equations" if lagrange_system else f"{len(system)} equations"
    try:
        with work.deadline(f"exact elimination of {what} in {', '.join(ctx.names())}"):
            el = elim.eliminate(system, ctx, denominators=dens)
            # a coordinate n/d whose coefficients dwarf q's (fraction-free Euclid over K) cannot be evaluated
            # at any practical precision: its canonical form c(theta) can (:mod:`.reduce`)
            classes = tuple(reduced(c) for c in el.classes)
            if any(a is not b for a, b in zip(classes, el.classes)):
                el = elim.Elimination(classes, el.form, el.eliminant, el.removed)
            return el
    except elim.DependentEquationsError as d:
        i, j = d.pair
        if lagrange_system or max(i, j) >= len(active):
            raise InputError(f"the critical-point equations share the factor {d.factor}: the least-cost problem "
                             "has a curve of critical points") from None
        raise InputError(f"targets {active[i]} and {active[j]} are not independent: their numerators share "
                         f"the factor of degrees {tuple(d.factor.degrees())} -- every design on it quiets both; "
                         "drop one of them") from None


def _result(groups, targets, kind, responses, eqs, count, system, sols, notes, best, common, band, dps, structure,
            el, cost=None, times=None, info=None):
    total, perm = elim.bezout_bounds(system)
    return SolveResult(groups, targets, kind, responses, tuple(eqs), count, perm, total, tuple(sols), best, common,
                       tuple(notes), cost, band, dps, structure.name, el, dict(times or {}),
                       info.resonances if info else (), info.avoid if info else (),
                       units=getattr(structure, "units", None))


def _over(groups, targets, responses, eqs, info, notes, band, dps, structure, limit):
    p = len(groups)
    last = None
    for pick in itertools.combinations(range(len(eqs)), p):
        system = [eqs[i] for i in pick]
        try:
            _check_limit(system, limit)
            with _stage(info.times, "elimination"):
                el = _eliminate(system, info.ctx, info.dens, [info.targets[i] for i in pick])
        except InputError as exc:
            if isinstance(exc, WorkLimitError):
                raise
            last = exc
            continue
        rest = [eqs[i] for i in range(len(eqs)) if i not in pick]
        kept = []
        for c in el.classes:
            if not c.verified and not _verify(c, system, info):
                continue
            c = elim.SolutionClass(c.q, c.coords, True)
            if all(_vanishes(c, e, info) for e in rest):
                kept.append(c)
        el2 = elim.Elimination(tuple(kept), el.form, el.eliminant, el.removed)
        sols, count = _solutions(el2, system, info, notes)
        genuine = sum(c.degree for c in kept if not any(_vanishes(c, d, info) for d in info.dens))
        names = ", ".join(str(info.targets[i]) for i in pick)
        notes.append(f"square subsystem solved: {names} ({el.count} complex solutions); {count} of them satisfy "
                     f"every other target (decided exactly), {genuine} off Delta = 0")
        return _result(groups, targets, "over", responses, eqs, count, system, sols, notes, None, genuine > 0, band,
                       dps, structure, el2, times=info.times, info=info)
    raise last or InputError("no independent square subsystem of the targets")


# -- classes to certified real solutions -----------------------------------------------------

def _prec(dps):
    return int(dps * 3.33) + 64


def _enclose(cls, root, dps):
    """The coordinates of the solution of ``cls`` at ``root`` (a Root of cls.q), as arb/acb balls.

    Relative radius below 10^-dps: the root is refined (and the precision
    raised) until the evaluation of the fractions n(theta)/d(theta), which can
    cancel many digits, delivers them.  The digits an evaluation falls short
    by are measured on its balls, and the next precision covers them (one
    refinement, not a doubling per missing factor of two).
    """
    return _enclose_root(cls, root, dps)[0]


def _enclose_root(cls, root, dps):
    """(the balls of :func:`_enclose`, the root refined as far as they needed)."""
    rd = max(dps, root.dps)
    while True:
        if root.dps < rd:
            root = refine(root, rd)
        vals, need = _evaluate(cls, root, rd, dps)
        if need is None:
            return vals, root
        if rd >= _ENCLOSE_MAX_DPS:
            heights = max(int(max(n.numer().height_bits(), d.numer().height_bits())) for n, d in cls.coords)
            raise PrecisionError(f"could not enclose the solution above the root {root.text[:30]}... to {dps} digits: "
                                 f"its coordinates (fractions over QQ(theta) with {heights}-bit coefficients) lose "
                                 f"more than {_ENCLOSE_MAX_DPS} digits when evaluated")
        rd = min(_ENCLOSE_MAX_DPS, max(need, rd + rd // 4))


def _evaluate(cls, root, rd, dps):
    """(coordinate balls at the root's ball, working at ``rd`` digits; None when they have ``dps`` digits, else
    the digits of the root that would give them: those of its ball plus what the balls miss)."""
    with flint.ctx.workprec(_prec(rd)):
        if root.is_real:
            th, P = flint.arb(root.enclosure.real), flint.arb_poly
        else:
            th, P = flint.acb(root.enclosure), flint.acb_poly
        vals = [P(n)(th) / P(d)(th) for n, d in cls.coords]
        if all(_rel_small(v, dps) for v in vals):
            return vals, None
        shorts = [_shortfall(v, dps) for v in vals]
        if None in shorts:
            return vals, 2 * rd
        have = _shortfall(th, 0)  # minus the digits of theta's own ball
        return vals, max(rd, -have if have else rd) + max(shorts) + 10


_ENCLOSE_MAX_DPS = 4000
"""Digits beyond which a coordinate is not evaluated (a root's decimal text above Python's 4300-digit
int-to-str limit is not formed; a coordinate that needs more is put in canonical form by :mod:`.reduce`)."""


def _shortfall(v, dps):
    """Digits by which the ball v misses the radius :func:`_rel_small` asks for (None: not finite)."""
    if not v.is_finite():
        return None
    rad = v.real.rad() + v.imag.rad() if isinstance(v, flint.acb) else v.rad()
    if rad.is_zero():
        return 0
    mag = max(flint.arb(1), flint.arb(v.abs_upper() if isinstance(v, flint.acb) else abs(v).upper()))
    return int(float((rad / mag).log() / flint.arb(10).log()) + dps) + 1


def _rel_small(v, dps):
    """Relative radius below 10^-dps (absolute below 10^-dps near zero)."""
    if not v.is_finite():
        return False
    rad = v.real.rad() + v.imag.rad() if isinstance(v, flint.acb) else v.rad()
    return rad <= flint.arb(10) ** (-dps) * max(1, float(v.abs_upper() if isinstance(v, flint.acb)
                                                        else abs(v).upper()))


def _vanishes(cls, f, info):
    """f = 0 at the solutions of cls, decided: a ball that excludes 0 at one root, else exactly."""
    roots = info.isolated(cls.q)
    try:
        vals = _enclose(cls, roots[0], 20)
    except PrecisionError:
        vals = None
    if vals is not None:
        v = System([f]).values(vals, _prec(20))[0]
        if not v.contains(0):
            return False
    return cls.vanishes(f)


def _verify(cls, system, info):
    """Does the candidate class (p = 3) solve the system?  Krawczyk existence or ball exclusion, else exactly."""
    roots = info.isolated(cls.q)
    S = System(system)
    r = roots[0]
    for dps in (20, 40, 80):
        r = refine(r, dps)
        try:
            vals = _enclose(cls, r, dps)
        except PrecisionError:
            break
        if S.excludes(vals, _prec(dps)):
            return False
        center = [v.mid() for v in vals]
        rad = [flint.arb(10) ** (-dps // 2) * max(1, float(abs(c).upper() if isinstance(c, flint.arb)
                                                       else c.abs_upper())) for c in center]
        if S.krawczyk(center, rad, _prec(dps)) is not None:
            return True
    return all(cls.vanishes(e) for e in system)


def _solutions(el, system, info, notes, cost=None):
    """Certified real solutions of every class; the number of complex solutions."""
    t0 = time.process_time()
    s0 = info.times.get("spillover", 0.0) + info.times.get("sturm", 0.0)
    try:
        return _certified_solutions(el, system, info, notes, cost)
    finally:  # certification = the whole, less the spill-over checks and Sturm counts counted inside
        inside = info.times.get("spillover", 0.0) + info.times.get("sturm", 0.0) - s0
        info.times["certification"] += time.process_time() - t0 - inside


def _certified_solutions(el, system, info, notes, cost):
    out, count, spurious = [], 0, 0
    S = System(system)
    for cls in el.classes:
        if not cls.verified and not _verify(cls, system, info):
            continue
        count += cls.degree
        vanish = [i for i, d in enumerate(info.dens) if _vanishes(cls, d, info)]
        if vanish:
            spurious += cls.degree
        for r in _real_roots(cls, info):
            out.append(_solution(cls, r, S, info, vanish, cost))
    if spurious:
        notes.append(f"{spurious} of the {count} complex solutions lie on Delta = 0 (spurious: the structure "
                     "resonates there)")
    out.sort(key=lambda s: (("realizable", "non-realizable", "spurious").index(s.cls),
                            [float(b.mid()) for b in s.balls]))
    return out, count


def _real_roots(cls, info):
    """The real roots of cls.q, isolated once at the digits the class's coordinates need at info.dps + 10.

    The digits lost in evaluating the coordinates are about the same at every root of the class: they are
    measured at every real root of the first isolation, and the roots isolated at once at the most any of
    them needs (one isolation of q, not one refinement per root; :meth:`_Context.isolated` keeps each).
    """
    dps = info.dps + 10
    real = [r for r in info.isolated(cls.q, dps) if r.is_real]
    if len(real) > 1:
        need = max((_evaluate(cls, r, dps, dps)[1] or 0) for r in real)
        if dps < need <= MAX_DPS:
            real = [r for r in info.isolated(cls.q, need) if r.is_real]
    return real


def _solution(cls, root, S, info, vanish, cost):
    dps = info.dps
    vals = _enclose(cls, root, dps + 10)
    box = _box(S, vals, dps)
    texts, radius = [], mpmath.mpf(0)
    for v in vals:
        t, rad = _text(v, dps)
        texts.append(t)
        radius = max(radius, rad)
    if vanish:
        ws = info.ar_ws
        which = ", ".join(f"w = {ws[i]}" for i in vanish) if len(ws) == len(info.dens) else "a target w"
        cls_name, reason = "spurious", f"Delta vanishes ({which}): the modified structure resonates there"
    else:
        cls_name, reason = "realizable", ""
        for i, g in enumerate(info.groups):
            side = _side(cls, root, i, g.lower, vals[i], dps)
            if side <= 0:
                cls_name = "non-realizable"
                reason = f"{g.name} {'=' if side == 0 else '<'} {g.lower} (realizable: {g.name} > {g.lower})"
                break
    cost_ball = None
    if cost is not None:
        cost_ball = System([cost]).values(vals, _prec(dps + 10))[0]
    margins, designed, modes, bands = None, (), (), ()
    if cls_name == "realizable":
        margins = _margins(info, vals)
        designed = tuple(tuple(g.designed_values(info.structure, _mpf(v, dps), dps)) for g, v in
                         zip(info.groups, vals))
        modes, bands = _counts(info, cls, root, vals, dps + 10)
    return Solution(tuple(Real(t) for t in texts), tuple(vals), radius, cls_name, reason, box is not None, box,
                    cls.degree, cost_ball, margins, designed, modes, bands)


def _counts(info, cls, root, vals, vals_dps):
    """(modes, in_bands) of a realizable design: the Sturm counts of :mod:`.resonance`, exact.

    ``vals`` are the design's enclosures at ``vals_dps`` digits (used for the levels they cover).
    """
    if not info.resonances and not info.avoid:
        return (), ()
    from ..errors import NotSupportedError

    def enclose(d):
        return vals if d <= vals_dps else _enclose(cls, root, d)

    def singular(w):
        D = info.edge_delta(w)
        return D is not None and cls.vanishes(D)

    try:
        c = info.counter()
    except NotSupportedError:
        return (), ()  # a host known by receptances only: no M, K
    with _stage(info.times, "sturm"):
        modes = tuple((r.w, c.mode(enclose, r.w)) for r in info.resonances)
        bands = tuple((lo, hi, c.in_band(enclose, lo, hi, singular)) for lo, hi in info.avoid)
    return modes, bands


def _side(cls, root, i, lower, v, dps):
    """Sign of p_i - lower at the real root (-1, 0, 1), decided exactly."""
    n, d = cls.coords[i]
    low = flint.fmpq(int(lower.numerator), int(lower.denominator))
    if ((n - d * low) % cls.q).is_zero():
        return 0
    for _ in range(8):
        with flint.ctx.workprec(_prec(dps)):
            if v > low:
                return 1
            if v < low:
                return -1
        dps *= 2
        v = _enclose(cls, refine(root, dps), dps)[i]
    raise PrecisionError(f"cannot decide the sign of a parameter minus {lower}")  # pragma: no cover


def _box(S, vals, dps):
    """A Krawczyk box around the solution, or None when the test fails (a multiple solution)."""
    center = [v.mid() for v in vals]
    for k in (4, 2, 0):
        rad = [flint.arb(10) ** (-(dps + k)) * max(1, float(abs(c).upper())) for c in center]
        out = S.krawczyk(center, rad, _prec(dps + 10))
        if out is not None:
            return tuple(flint.arb(c, r) for c, r in zip(center, rad))
    return None


def _text(v, dps):
    """(decimal text of dps digits, bound on |text - true value|) for the ball v."""
    man, exp = v.mid().man_exp()
    with mpmath.workdps(dps + 10):
        x = mpmath.mpf((int(man), int(exp))) if int(man) else mpmath.mpf(0)
    t = "0" if x == 0 else mpmath.nstr(x, dps, min_fixed=-4, max_fixed=dps, strip_zeros=False)
    t = t.replace(".e", "e") if ".e" in t else t.rstrip(".") if t.endswith(".") else t
    with flint.ctx.workprec(_prec(dps + 10)):
        err = (abs(flint.arb(t) - v) + v.rad()).upper()
    man, exp = err.mid().man_exp()
    with mpmath.workprec(max(53, int(man).bit_length() + 2)):
        rad = mpmath.mpf((int(man), int(exp))) if int(man) else mpmath.mpf(0)
    return t, rad


def _mpf(v, dps):
    man, exp = v.mid().man_exp()
    with mpmath.workdps(dps + 5):
        return mpmath.mpf((int(man), int(exp))) if int(man) else mpmath.mpf(0)


def _margins(info, vals):
    from ..errors import NotSupportedError

    try:
        if not info.ar_ws:
            return None  # resonance targets only: no antiresonance to keep resonances away from
        with _stage(info.times, "spillover"):
            return info.guard().margins(info.pencil(), list(vals), info.ar_ws, band=info.band)
    except NotSupportedError:
        return None  # a host without M and K (measured receptances): no spill-over check


def _boundary_note(eqs, ctx, groups, f, best, info):
    """p = 2, one target: does the cost decrease towards a bound of the realizable region?"""
    if len(groups) != 2 or len(eqs) != 1:
        return []
    out = []
    E = eqs[0]
    names = ctx.names()
    for i, g in enumerate(groups):
        low = flint.fmpq(int(g.lower.numerator), int(g.lower.denominator))
        Ei = E.subs({names[i]: low})
        if Ei.is_zero() or Ei.is_constant():
            continue
        other = 1 - i
        uni = elim._uni_in(Ei, other)
        for r in isolate(uni, 15) if uni.degree() > 0 else []:
            if not r.is_real:
                continue
            og = groups[other]
            with flint.ctx.workprec(_prec(15)):
                x = flint.arb(r.enclosure.real)
                if not x > flint.fmpq(int(og.lower.numerator), int(og.lower.denominator)):
                    continue
                pt = [None, None]
                pt[i], pt[other] = flint.arb(low), x
                c = System([f]).values(pt, _prec(15))[0]
                if c < best.cost:
                    out.append(f"the cost falls below the least critical point's towards {g.name} -> {g.lower} "
                               f"({names[other]} -> {r.text}): that limit is not realizable, so the least-cost "
                               "design reported is the best critical point, not an infimum")
                    return out
    return out


def require_design(result):
    """Raise NoSolutionError when ``result`` has no realizable, unrejected design (exit status 1)."""
    if not result.designs:
        what = "realizable design" + (" outside the band" if result.band is not None else "")
        if result.avoid:
            what += " with no natural frequency in " + ", ".join(f"{lo}..{hi}" for lo, hi in result.avoid) + " rad/s"
        goals = [str(t) for t in tuple(result.targets) + tuple(result.resonances)]
        raise NoSolutionError(f"no {what} for {', '.join(goals)}")
    return result

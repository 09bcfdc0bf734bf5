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

import itertools
from dataclasses import replace

import flint

from .. import work
from ..errors import (
    InputError,
    NoSolutionError,
    ResonanceError,
    WorkLimitError,
)
from ..impedance import Receptance
from ..rational import as_rational
from ..roots import isolate
from . import elimination as elim
from .certify import System
from .cost import Cost, lagrange
from .groups import as_groups
from .reduce import reduced
from .resonance import Counter
from .response import multi_response
from .result import Solution, SolveResult
from .solutions import _prec, _solutions, _stage, _vanishes, _verify
from .targets import ResonanceTarget, Target, as_bands, as_resonances, as_targets

__all__ = ["Solution", "SolveResult", "solve", "MAX_PARAMETERS", "MAX_SOLUTIONS"]

MAX_PARAMETERS = 3
"""The exact elimination handles up to three parameters."""
MAX_SOLUTIONS = 2000
"""Work limit: the multi-homogeneous bound of the system to eliminate (complex solutions it may have)."""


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

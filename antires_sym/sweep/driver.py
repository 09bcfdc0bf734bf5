"""The sweeps themselves: :func:`sweep` over frequencies, :func:`sweep_rotor_speed` over Omega, their points
in batches on :mod:`~antires_sym.executor`, and :func:`frequencies` (the grid).
"""

import time
from dataclasses import dataclass, replace

import flint
import mpmath
from sympy import QQ

from .. import executor
from ..errors import InputError, NotSupportedError, UnknownDOFError
from ..executor import ProgressBar
from ..methods.design import Design
from ..methods.modification import Modification
from ..rational import as_rational
from .locus import Locus
from .routes import _at, _fixed, _pencil_and_view, _pencil_at, _rotor_pencil, _route


def frequencies(start, stop, points):
    """``points`` exact rationals from ``start`` to ``stop`` inclusive, equally spaced.

    Examples
    --------
    >>> frequencies("40", "80", 5)
    [40, 50, 60, 70, 80]
    """
    a = as_rational(start, "start of the sweep", positive=True, bounded=True)
    b = as_rational(stop, "end of the sweep", positive=True, bounded=True)
    if isinstance(points, bool) or not isinstance(points, int) or points < 1:
        raise InputError(f"the number of sweep points must be an integer >= 1, got {points!r}")
    if points == 1:
        if a != b:  # one point cannot span start..stop: say so instead of dropping stop
            raise InputError(f"one sweep point cannot run from {a} to {b}: give 2 or more points (or start = stop)")
        return [a]
    if b <= a:
        raise InputError(f"the sweep must run upwards: start {a} >= stop {b}")
    return [a + (b - a) * QQ(i, points - 1) for i in range(points)]


def _designs(designs):
    out = []
    for d in (designs if isinstance(designs, (list, tuple)) else [designs]):
        if isinstance(d, Modification) or isinstance(d, Design):
            out.append(d)
        elif type(d).__name__ == "Appendant":
            out.append(Design(d))
        else:
            raise InputError(f"a sweep takes Modification, Design or Appendant objects, got {type(d).__name__}")
    if not out:
        raise InputError("a sweep needs at least one design")
    return out


def _dofs(dofs):
    return list(dofs) if isinstance(dofs, (list, tuple)) else [dofs]


def _check_dofs(structure, designs, dofs):
    """Every DOF is a host DOF, or an interior DOF (numbered after the host's) of every design's appendants."""
    for k in dofs:
        if isinstance(k, bool) or not isinstance(k, int) or k < 1:
            raise UnknownDOFError(f"DOF {k!r} is not a DOF number (1-based)")
        for d in designs:
            extra = 0 if isinstance(d, Modification) else \
                sum(len(a.interior) for a in [d.appendant] + _fixed(d))
            if k > structure.N + extra:
                raise UnknownDOFError(f"DOF {k} is not a DOF of {structure.name} (DOF are 1..{structure.N}"
                                      + (f", and {structure.N + 1}..{structure.N + extra} inside the appendants"
                                         if extra else "") + ")")


# -- the sweep, on the executor ------------------------------------------------------------

@dataclass(frozen=True)
class _Context:
    """What every batch of a sweep shares (sent to each worker once)."""

    variable: str
    structure: object
    factory: object
    harmonic: int
    designs: tuple
    dofs: tuple
    xs: tuple
    dps: int
    max_megabytes: object
    pencil: object = None
    view: object = None


def _batch(ctx, indices):
    """[(point index, [[LocusPoint per DOF] per design])] of one batch of points (the executor's task)."""
    out = []
    for i in indices:
        x = ctx.xs[i]
        w = x if ctx.variable == "w" else ctx.harmonic * x
        if ctx.pencil is not None:
            out.append((i, _pencil_at(ctx, x, w)))
            continue
        s = ctx.structure if ctx.variable == "w" else ctx.factory(x)
        out.append((i, _at(s, list(ctx.designs), list(ctx.dofs), x, w, ctx.dps,
                           {"max_megabytes": ctx.max_megabytes})))
    return out


BATCH_POINTS = 25
"""Sweep points per batch (one task) when the sweep runs on workers (serially: one point a batch)."""


def _run(ctx, progress, workers, scheduler, batch_size):
    """Run the points of ``ctx`` on the executor; the points by (design, dof), in the order of xs."""
    n = len(ctx.xs)
    if isinstance(progress, bool):  # True: a notebook-aware bar, or plain lines off a terminal (progress.Bar)
        progress = ProgressBar(label="sweep", unit="points") if progress else None
    # serially one point a batch (progress and Ctrl-C per point), on workers BATCH_POINTS (fewer round trips)
    size = batch_size or (BATCH_POINTS if (workers or scheduler) else 1)
    batches = [executor.Batch(f"x{ch[0]:06d}", ch) for ch in executor.chunks(range(n), size)]
    done, state = {}, {"points": 0, "started": time.monotonic()}

    def on_result(batch, rows):
        for i, row in rows:
            done[i] = row
            state["points"] += 1
            if progress is not None:
                x = ctx.xs[i]
                progress(state["points"], n, f"{ctx.variable} = {_dec(x)}  "
                                             f"{executor.eta(state['started'], state['points'], n - state['points'])}")

    def loci():
        idx = sorted(done)
        return [[[done[i][a][b] for i in idx] for b in range(len(ctx.dofs))] for a in range(len(ctx.designs))]

    from .. import work
    from ..errors import WorkLimitError

    try:
        # --max-seconds: checked between batches (executor.run ticks), the points finished kept
        with work.deadline(f"sweep of {n} points", progress=False):
            executor.run(_batch, ctx, batches, workers=workers, scheduler=scheduler, on_result=on_result)
    except (executor.Interrupted, WorkLimitError) as exc:
        if isinstance(exc, executor.Interrupted) or getattr(exc, "report", None) is not None:
            exc.points = loci()  # a stop (Ctrl-C, --max-seconds), not a point's own size limit
        raise
    finally:
        if hasattr(progress, "close"):  # a progress.Bar: its heartbeat stops with the run (also on an error)
            progress.close()
    return loci()


def _dec(q):
    return mpmath.nstr(mpmath.mpf(int(q.numerator)) / int(q.denominator), 6)


def _loci(pts, designs, dofs, variable, param_desc, harmonic, dps):
    return tuple(Locus(variable, "alpha" if isinstance(d, Modification) else "beta", k, param_desc(d),
                       tuple(pts[a][b]), harmonic, dps)
                 for a, d in enumerate(designs) for b, k in enumerate(dofs))


def _check_run(max_megabytes, batch_size):
    """The run's limits checked before any work: ``max_megabytes`` (None or > 0, as a float) and ``batch_size``
    (None or an integer >= 1; 0 was taken as the default)."""
    from .. import work
    from ..executor.batches import check_batch_size

    if batch_size is not None:
        check_batch_size(batch_size)
    return work.as_limit(max_megabytes, "max_megabytes")


def sweep(structure, designs, dofs, ws, *, dps=15, progress=None, max_megabytes=None, workers=0, scheduler=None,
          batch_size=None, route="auto", avoid=()):
    """alpha*(w) / beta*(w) over the frequencies ``ws``: one :class:`Locus` per (design, DOF).

    Parameters
    ----------
    structure : Structure
        Built once and reused at every frequency.
    designs : Modification, Design or Appendant, or a sequence of them
        All share the host at each frequency.
    dofs : int or sequence of int
        The DOF to make antiresonant (1-based).
    ws : sequence of rational-like
        Excitation frequencies, rad/s (see :func:`frequencies`).
    dps : int
        Digits of the certified roots.
    progress : callable or bool, optional
        ``progress(i, n, text)`` after each frequency (e.g. :class:`ProgressBar`);
        ``True``: a bar (tqdm.auto: a widget in a notebook) or plain lines off a terminal.
    max_megabytes : float, optional
        Passed to each :class:`Receptance` (large exact models).
    workers, scheduler : optional
        Where the points run (:func:`antires_sym.executor.run`): 0 (default)
        serially in this process, N local worker processes, or a Dask
        scheduler address; points go in batches of :data:`BATCH_POINTS`.
    route : {"auto", "pencil", "solve"}
        ``"solve"``: the host solved at each point.  ``"pencil"``: the
        receptance entries the designs and DOF need, as exact rational
        functions of w^2 built once (:class:`_Pencil`, N + 1 solves), then
        evaluated at each point -- the same rationals.  ``"auto"``: the pencil
        for an undamped model of at most 200 DOF when there are more than
        2 (N + 1) points.
    avoid : sequence of (LO, HI) or "LO:HI", optional
        Avoidance bands, rad/s: each realizable root gets the number of
        natural frequencies of its design in them (``Locus.in_band``, an
        exact Sturm count: :mod:`antires_sym.multi.resonance`).

    Returns
    -------
    tuple of Locus
        In the order (design 0, dof 0), (design 0, dof 1), ..., (design 1, dof 0), ...

    Raises
    ------
    antires_sym.executor.Interrupted
        On Ctrl-C; ``exc.loci`` holds the loci of the points finished.
    """
    from numbers import Number

    from .. import _args

    designs, dofs = _designs(designs), _dofs(dofs)
    max_megabytes = _check_run(max_megabytes, batch_size)
    if isinstance(ws, (str, Number)) and not isinstance(ws, bool):
        ws = (ws,)  # one frequency alone (was a TypeError)
    ws = [as_rational(w, "excitation frequency w", positive=True)
          for w in _args.sequence(ws, "ws", "a sequence of frequencies (rad/s)")]
    if not ws:
        raise InputError("sweep: no frequency given (ws is empty)")
    _check_dofs(structure, designs, dofs)
    pencil = view = None
    if ws and _route(route, structure, designs, len(ws)):
        pencil, view = _pencil_and_view(structure, structure.K, structure.M, structure.f, designs, dofs, ws[0])
    ctx = _Context("w", structure, None, None, tuple(designs), tuple(dofs), tuple(ws), dps, max_megabytes,
                   pencil, view)

    def describe(d):
        return f"{d.describe()} on {structure.name}"
    from ..multi.targets import as_bands

    avoid = as_bands(avoid)
    loci = _run_loci(ctx, describe, progress, workers, scheduler, batch_size)
    if not avoid:
        return loci
    return tuple(_with_bands(L, structure, designs[i // len(dofs)], avoid) for i, L in enumerate(loci))


def _with_bands(locus, structure, design, bands):
    """The locus with the exact count of natural frequencies in ``bands`` at each realizable root."""
    from ..errors import PrecisionError
    from ..multi.resonance import Counter
    from ..roots import refine
    from ..spillover import Guard

    counter = Counter(Guard(structure).pencil([design]))
    out = []
    for p in locus.points:
        row = []
        for cr in p.realizable:
            r = cr.root

            def enclose(dps, r=r):
                rr = r if r.dps >= dps else refine(r, dps)
                return [flint.arb(rr.enclosure.real)]
            try:
                row.append(sum(counter.in_band(enclose, lo, hi, lambda w: False) for lo, hi in bands))
            except PrecisionError:
                row.append(None)
        out.append(tuple(row))
    return replace(locus, bands=bands, in_band=tuple(out))


def sweep_rotor_speed(factory, designs, dofs, Omegas, *, harmonic=2, dps=15, progress=None, max_megabytes=None,
                      workers=0, scheduler=None, batch_size=None, route="auto"):
    """alpha*/beta* over rotor speeds Omega with w = harmonic x Omega (the rotor's n/rev forcing).

    ``factory(Omega)`` builds the structure at each Omega (e.g.
    :func:`~antires_sym.models.helicopter.helicopter`: the centrifugal
    stiffness depends on Omega); the host is solved once per Omega for all
    designs, or, by the pencil route (see :func:`sweep`), its entries are
    rational functions of Omega^2 when K(Omega) = K0 + Omega^2 K2 with M and f
    fixed (checked exactly at three speeds).  Returns one :class:`Locus` per
    (design, DOF), ``variable="Omega"``; the other parameters are those of
    :func:`sweep`.

    Examples
    --------
    >>> from antires_sym.models import helicopter
    >>> (locus,) = sweep_rotor_speed(helicopter, Modification((12, 19)), 31, ["30"], dps=6)
    >>> locus.points[0].w, [r.text for r in locus.points[0].realizable]
    (60, ['-0.993563', '-0.760253'])
    """
    if isinstance(harmonic, bool) or not isinstance(harmonic, int) or harmonic < 1:
        raise InputError(f"the harmonic n (w = n Omega) must be an integer >= 1, got {harmonic!r}")
    designs, dofs = _designs(designs), _dofs(dofs)
    max_megabytes = _check_run(max_megabytes, batch_size)
    Omegas = [as_rational(O, "rotor speed Omega", positive=True) for O in Omegas]
    first = factory(Omegas[0]) if Omegas else None
    if first is not None:
        _check_dofs(first, designs, dofs)
    pencil = view = None
    if Omegas and _route(route, first, designs, len(Omegas)):
        parts = _rotor_pencil(factory, harmonic, Omegas[0])
        if parts is None:
            if route == "pencil":
                raise NotSupportedError("the pencil route needs K(Omega) = K0 + Omega^2 K2 with M and f fixed")
        else:
            A0, A1, f, s1 = parts
            pencil, view = _pencil_and_view(s1, A0, A1, f, designs, dofs, harmonic * Omegas[0])
    ctx = _Context("Omega", None, factory, harmonic, tuple(designs), tuple(dofs), tuple(Omegas), dps,
                   max_megabytes, pencil, view)
    name = first.name if first is not None else ""

    # the model's name carries the first Omega ("helicopter (Omega=28 rad/s)"): name the swept range instead
    span = f"Omega = {min(Omegas)}..{max(Omegas)} rad/s" if len(Omegas) else ""
    name = _without_omega(name)

    def describe(d):
        return f"{d.describe()} on {name} (w = {harmonic} Omega, {span})"
    return _run_loci(ctx, describe, progress, workers, scheduler, batch_size)


def _run_loci(ctx, describe, progress, workers, scheduler, batch_size):
    """Run the sweep's points and group them into loci (also those finished before a Ctrl-C)."""
    from ..errors import WorkLimitError

    try:
        pts = _run(ctx, progress, workers, scheduler, batch_size)
    except (executor.Interrupted, WorkLimitError) as exc:  # Ctrl-C, --max-seconds: the points finished
        if hasattr(exc, "points"):
            exc.loci = _loci(exc.points, ctx.designs, ctx.dofs, ctx.variable, describe, ctx.harmonic, ctx.dps)
        raise
    return _loci(pts, ctx.designs, ctx.dofs, ctx.variable, describe, ctx.harmonic, ctx.dps)


def _without_omega(name):
    """A model name without its ``Omega=...`` part (a rotor sweep's models differ only there)."""
    import re

    return re.sub(r"\s*\(\s*Omega\s*=\s*[^()]*\)", "", name).strip() or name

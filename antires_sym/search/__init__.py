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
    elimination; the next batch at the same frequency in the same process
    reuses that solve, adding only the columns it lacks); each candidate then costs one Method 1 (or Method 3)
    response -- an r x r resolvent, r = rank of D -- whose numerators give
    every target DOF; the roots of each g_k are certified per irreducible
    factor (the factor g_k shares with Delta is shared by most DOF and
    isolated once).  The sensitivity comes from the same resolvent: with
    x = g / Delta and h = Z(p)^-1 e_k = g^(k) / Delta,

        dp/dw = N_w(p*) / (Delta(p*) g_k'(p*)),   N_w = g^(k)T (dZ/dw) g

    (:mod:`~antires_sym.sensitivity`), and g^(k)T M g needs only the Gram
    matrix X^T M X of the host columns X = [R f, R e_j ...] (once per host)
    and r-sized products per candidate: no second response per DOF (a root
    that several target DOF share takes one r x r solve for all of them).  The
    margins of all the candidate's realizable roots are checked at once (one
    stacked eigensolve and one stacked residual bound,
    :meth:`~antires_sym.spillover.Guard.margins_many`), and a root shared by
    several DOF gets its texts, designed values and margin once.
Modules
    :mod:`.candidates` (candidates and targets), :mod:`.evaluate` (one
    batch), :mod:`.derivative` (dp/dw in Arb), :mod:`.rows` (rows, their
    written forms and the ranking); :func:`search` here.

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

import json

from .. import executor, work
from ..errors import InputError, NotSupportedError, WorkLimitError
from .candidates import (  # noqa: F401  (MAX_CANDIDATES: a public constant of the module)
    APPENDANTS,
    MAX_CANDIDATES,
    Bases,
    Candidate,
    Point,
    candidates,
    element_range,
    mirrors,
    points,
)

# _BatchHost (the modal host's base) and _Context (the tests' batches) are used from here
from .evaluate import _FACTOR_ROOTS, _HOST, _BatchHost, _Context, evaluate_batch  # noqa: F401
from .rows import CSV_FIELDS, RANKS, RESULTS, Row, SearchResult, model_digest  # noqa: F401

__all__ = ["APPENDANTS", "RANKS", "MARGINS", "Bases", "Candidate", "Point", "Row", "SearchResult", "candidates",
           "element_range", "mirrors", "points", "search", "evaluate_batch", "BATCH_SIZE"]

MARGINS = ("certified", "float", "none")
"""How :func:`search` computes the margins to resonance (:mod:`~antires_sym.spillover`)."""

BATCH_SIZE = 16
"""Candidates per batch (a task): large enough that a host solve is shared, small enough to spread."""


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
        N local worker processes, None one per core, or a Dask scheduler address.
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
    The margins' float work is one stacked eigensolve per candidate over all
    its designs (:meth:`~antires_sym.spillover.Guard.margins_many`: NumPy's
    LAPACK on the stack of small pencils).  A threaded BLAS makes it up to ~10 x slower on a
    busy machine, so for serial searches from Python set
    ``OMP_NUM_THREADS=1`` and ``OPENBLAS_NUM_THREADS=1`` before NumPy is
    imported (``antires search`` does; the worker processes have one thread each).
    """
    from numbers import Integral

    from .. import _args

    candidates = _args.sequence(candidates, "candidates", "a sequence of candidates (search.candidates())")
    if not candidates:
        raise InputError("the candidate set is empty")
    if isinstance(progress, bool):  # True: a notebook-aware bar, or plain lines off a terminal (progress.Bar)
        progress = executor.ProgressBar(label="search", unit="batches") if progress else None
    if len({c.index for c in candidates}) != len(candidates):
        raise InputError("two candidates have the same index: make them with search.candidates()")
    if isinstance(dofs, (str, Integral)) and not isinstance(dofs, bool):
        dofs = (dofs,)  # one DOF alone ("31" was the DOF '3' and '1')
    dofs = tuple(dict.fromkeys(dofs))
    if not dofs:
        raise InputError("no target DOF")
    for k in dofs:
        structure.dof_index(k)
    if isinstance(dps, bool) or not isinstance(dps, int) or dps < 1:
        raise InputError(f"dps must be a positive integer, got {dps!r}")
    if margins not in MARGINS:
        raise InputError(f"unknown margins {margins!r}; choose from {', '.join(MARGINS)}")
    max_megabytes = work.as_limit(max_megabytes, "max_megabytes")
    if structure.damped:
        raise NotSupportedError(f"{structure.name} is damped: a real alpha or beta cannot in general make a DOF "
                                "exactly zero; search an undamped model")
    pts = points(ws, Omegas, harmonic)
    if Omegas is not None and factory is None:
        raise InputError("a rotor-speed search needs the factory that builds the model at each Omega")
    from ..multi.targets import as_bands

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

    try:
        # no estimate of a whole search exists (its cost varies with the candidates' ranks and roots):
        # --max-seconds is enforced between batches; the batches finished are kept (--out, --resume)
        with work.deadline(f"search of {len(candidates)} candidates in {len(batches)} batches", progress=False):
            report = executor.run(evaluate_batch, ctx, batches, workers=workers, scheduler=scheduler,
                                  on_result=on_result, progress=progress, skip=done)
    except executor.Interrupted as exc:
        exc.result = result(exc.report)
        raise
    except WorkLimitError as exc:  # stopped by --max-seconds between batches: what finished, for the caller
        if getattr(exc, "report", None) is not None:  # (a task's own size limit is an error, not a stop)
            exc.result = result(exc.report)
        raise
    finally:
        if hasattr(progress, "close"):  # a progress.Bar: its heartbeat stops with the run (also on an error)
            progress.close()
        _FACTOR_ROOTS.clear()  # the roots this process kept for the candidates (serial: all of them)
        _HOST.clear()  # and the last batch's host solve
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

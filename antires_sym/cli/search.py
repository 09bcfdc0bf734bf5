"""``antires search``: every candidate change, ranked (:mod:`antires_sym.search`)."""

import argparse
import json
import os
import sys

from ..errors import InputError, NoSolutionError, NotSupportedError, WorkLimitError
from ..fe import MASS_MODELS
from ..models.helicopter import PAPER_OMEGA, helicopter
from ..rational import as_rational
from ._common import dps_arg, model_options, positive_arg, rotor_speed, split_fields, structure
from .sweep import MAX_POINTS

RESULTS = ("results.jsonl", "results.csv")
"""The files ``--out DIR`` gets beside its checkpoint (every row, canonical order)."""

# antires_sym.search's APPENDANTS, RANKS, MARGINS, BATCH_SIZE (tests/test_search.py checks that they agree),
# written here so that building the parser imports no engine module (and no NumPy)
APPENDANTS, RANKS, MARGINS, BATCH_SIZE = ("beam", "mass", "spring", "absorber"), ("change", "margin", "sensitivity"), \
    ("certified", "float", "none"), 16


MAX_BEAM_ELEMENTS = 100
"""The most elements per beam candidate (--beam-elements): every beam candidate is built and condensed
at this size (the helicopter's beam candidates take ~40 s at 20 elements, ~170 s at 60, serially), so
the bound keeps a hostile value from running for hours; a longer beam is a job for ``antires beta``."""


def add_parser(subparsers):
    ps = subparsers.add_parser(
        "search", help="which change? every candidate modification at every target, certified and ranked",
        description="Try every candidate change -- Method 1: every subset of 1..S elements (--elements-from, "
                    "--pairs-symmetric), each property; Method 3 (--appendants): beams between node pairs, point "
                    "masses, grounded springs, absorbers at the translation DOF -- at every target DOF x w, and "
                    "rank the realizable antiresonances.  The work runs in batches (one host solve per batch) on "
                    "Dask: an embedded local cluster (one worker per core) by default, --workers N, --scheduler "
                    "ADDR, or --workers 0 (serial, in this process).  Exit 1 if no candidate has a realizable "
                    "antiresonance.")
    ps.add_argument("--dof", action="append", required=True, metavar="K",
                    help="target DOF (1-based); repeat it, or give a range A-B (e.g. --dof 23-44)")
    tg = ps.add_mutually_exclusive_group()
    tg.add_argument("--omega", nargs="+", default=None, metavar="W",
                    help="target frequencies w, rad/s (default 60); decimal text is read exactly")
    tg.add_argument("--rotor-speed-range", nargs=2, metavar=("START", "STOP"),
                    help="target rotor speeds Omega from START to STOP with w = n Omega (built-in model)")
    ps.add_argument("--points", type=positive_arg("--points", integer=True, maximum=MAX_POINTS), default=5,
                    help="rotor speeds of --rotor-speed-range (default 5)")
    ps.add_argument("--harmonic", type=positive_arg("--harmonic", integer=True), default=2,
                    help="n of w = n Omega (default 2)")
    ps.add_argument("--rotor-speed", default=None,
                    help=f"rotor speed of the built-in model for --omega targets (default {PAPER_OMEGA})")
    ps.add_argument("--max-size", type=int, default=1, metavar="S",
                    help="Method 1: subsets of 1..S elements (or mirror pairs) modified together (default 1)")
    ps.add_argument("--elements-from", default=None, metavar="A-B",
                    help="the element set (default every element); appendants go on its nodes")
    ps.add_argument("--pairs-symmetric", action="store_true",
                    help="an element and its mirror image count as one unit (symmetric designs)")
    ps.add_argument("--property", choices=("stiffness", "mass", "both", "none"), default="both",
                    help="Method 1 properties (default both; none: appendants only)")
    ps.add_argument("--appendants", default=None, metavar="KINDS",
                    help=f"Method 3 candidates too, comma-separated from {','.join(APPENDANTS)}")
    ps.add_argument("--rank", choices=RANKS, default="change",
                    help="least |alpha| (least beta) / widest margin to resonance / least |dp/dw| first "
                         "(default change)")
    ps.add_argument("--avoid", action="append", default=[], metavar="LO:HI",
                    help="leave out designs with a natural frequency in [LO, HI] rad/s (counted exactly, Sturm; "
                         "column 'in band' of results.csv / in_band); repeatable")
    ps.add_argument("--top", type=int, default=10, metavar="N", help="rows of the ranked table (default 10)")
    ps.add_argument("--margins", choices=MARGINS, default="certified",
                    help="margins to the nearest resonance: certified enclosures (default), the float fast path "
                         "(uncertified, ~10x faster), or none")
    ps.add_argument("--out", default=None, metavar="DIR",
                    help="write every row to DIR/results.jsonl and DIR/results.csv; finished batches are kept "
                         "in DIR as they come, for --resume")
    ps.add_argument("--resume", default=None, metavar="DIR",
                    help="continue the search written to DIR (same options): its finished batches are skipped")
    ex = ps.add_mutually_exclusive_group()
    ex.add_argument("--workers", type=positive_arg("--workers", integer=True, minimum=0), default=None, metavar="N",
                    help="local Dask workers (default: one per core); 0 runs serially in this process")
    ex.add_argument("--scheduler", default=None, metavar="ADDR",
                    help="an existing Dask scheduler, e.g. tcp://HOST:8786 (its workers need antires_sym)")
    ps.add_argument("--batch-size", type=int, default=BATCH_SIZE,
                    help=f"candidates per task, sharing one host solve (default {BATCH_SIZE})")
    ps.add_argument("--dps", type=dps_arg, default=15, help="significant digits of the results (default 15)")
    ps.add_argument("--json", action="store_true", help="print one JSON object instead of the table")
    ps.add_argument("--progress", action=argparse.BooleanOptionalAction, default=None,
                    help="a progress bar on stderr (default: when stderr is a terminal)")
    base = ps.add_argument_group("base designs of the appendants (beta scales them)")
    base.add_argument("--base-EI", default="3e7", metavar="EI", help="beam EI, lb ft^2 (default 3e7)")
    base.add_argument("--base-m0", default="1", metavar="M0", help="beam mass per length, slug/ft (default 1)")
    base.add_argument("--beam-elements", type=positive_arg("--beam-elements", integer=True, maximum=MAX_BEAM_ELEMENTS),
                      default=4, metavar="N", help=f"elements per beam (default 4, at most {MAX_BEAM_ELEMENTS})")
    base.add_argument("--mass-model", choices=MASS_MODELS, default="consistent",
                      help="beam mass matrix (default consistent)")
    base.add_argument("--span", default=None, metavar="L", help="longest beam tried, ft (default: no limit)")
    base.add_argument("--base-mass", default="1", metavar="M", help="point mass, slug (default 1)")
    base.add_argument("--base-spring", default="1e5", metavar="K", help="grounded spring, lb/ft (default 1e5)")
    base.add_argument("--base-absorber", default="7200:1", metavar="K:M",
                      help="absorber stiffness and mass (default 7200:1, tuned at 84.85 rad/s)")
    model_options(ps)
    ps.set_defaults(run=run)


def _dofs(texts, s):
    out = []
    for text in texts:
        for part in str(text).split(","):
            a, sep, b = part.strip().partition("-")
            try:
                lo, hi = int(a), int(b) if sep else int(a)
            except ValueError:
                try:  # a DOF label, such as 1001:3 of a Nastran model
                    lo = hi = s.dof_number(part.strip())
                except InputError:
                    raise InputError(f"--dof {text!r}: expected a DOF number, a DOF label or a range A-B") from None
            if hi < lo:
                raise InputError(f"--dof {text!r}: the range runs downwards")
            for k in range(lo, hi + 1):
                s.dof_index(k)
                out.append(k)
    return tuple(dict.fromkeys(out))


def _setup(args):
    """(structure, factory, ws, Omegas) of the targets."""
    from ..sweep import frequencies

    if args.rotor_speed_range:
        if args.model is not None:
            raise NotSupportedError("--rotor-speed-range needs the built-in helicopter (a --model file has no "
                                    "rotor speed); give --omega")
        Omegas = frequencies(*args.rotor_speed_range, args.points)
        return helicopter(Omegas[0]), helicopter, None, Omegas
    ws = [as_rational(w, "--omega", positive=True, bounded=True) for w in (args.omega or ["60"])]
    args.omega = str(ws[0])  # the work estimate of a large --model
    return structure(args, rotor_speed(args)), None, ws, None


def _directory(args):
    """(out directory or None, resume?), checked before any work."""
    from .._output import check_directory

    if args.resume and args.out and args.out != args.resume:
        raise InputError(f"--out {args.out!r} and --resume {args.resume!r}: a resumed search is written where it "
                         "was (give one of them)")
    if args.resume:
        return check_directory(args.resume, what="--resume", create=False), True
    if args.out:
        return check_directory(args.out, what="--out"), False
    return None, False


_ONE_THREAD = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")
"""The margins' only float work is a small eigensolver per design (LAPACK through SciPy); a threaded BLAS
costs it ~10x on a loaded machine, and the search's parallelism is its Dask workers (one thread each, as
Dask sets them), so the command asks for one BLAS thread unless the user set these."""


def run(args):
    for name in _ONE_THREAD:  # before NumPy is first imported (building the parser does not import it)
        os.environ.setdefault(name, "1")
    from .. import executor
    from ..search import Bases, candidates, search

    for name, v, least in (("--top", args.top, 1), ("--batch-size", args.batch_size, 1),
                           ("--points", args.points, 1)):
        if v < least:
            raise InputError(f"{name} must be an integer >= {least}, got {v}")
    out, resume = _directory(args)
    s, factory, ws, Omegas = _setup(args)
    dofs = _dofs(args.dof, s)
    els = None
    if args.elements_from:
        from ..search import element_range

        els = element_range(s, args.elements_from)
    kinds = tuple(k.strip() for k in args.appendants.split(",") if k.strip()) if args.appendants else ()
    k, m = split_fields(args.base_absorber, "--base-absorber", 2)
    bases = Bases(args.base_EI, args.base_m0, args.beam_elements, args.mass_model, args.span, args.base_mass,
                  args.base_spring, (k, m))
    props = {"both": ("stiffness", "mass"), "none": ()}.get(args.property, (args.property,))
    cands = candidates(s, max_size=args.max_size, elements=els, properties=props or ("stiffness",),
                       pairs_symmetric=args.pairs_symmetric, appendants=kinds, bases=bases,
                       method1=bool(props))
    show = args.progress if args.progress is not None else sys.stderr.isatty()
    bar = executor.ProgressBar(label="search") if show else None

    def note(msg):
        print(f"antires: {msg}", file=sys.stderr)

    try:
        res = search(s, cands, dofs, ws, Omegas=Omegas, factory=factory, harmonic=args.harmonic, dps=args.dps,
                     margins=args.margins, batch_size=args.batch_size, workers=args.workers,
                     scheduler=args.scheduler, out=out, resume=resume, progress=bar, note=note,
                     avoid=getattr(args, "avoid", ()))
    except executor.Interrupted as exc:  # keep and show what finished; main() exits 130
        _report(args, s, exc.result, out)
        note(f"interrupted: {exc.report.done + exc.report.skipped} of {exc.report.total} batches finished"
             + (f", kept in {out} (continue with --resume {out})" if out else ""))
        raise
    except WorkLimitError:  # --max-seconds reached between batches: the finished ones are in --out
        if out:
            note(f"the batches finished are kept in {out} (continue with --resume {out})")
        raise
    _report(args, s, res, out)
    if not any(r.cls == "antiresonance" for r in res.rows):
        raise NoSolutionError(f"no candidate makes DOF {', '.join(map(str, dofs))} antiresonant with a realizable "
                              "change")
    return 0


def _report(args, s, res, out):
    if out is not None:
        from .._output import FileSet

        with FileSet() as files:
            for name, text in zip(RESULTS, (res.to_jsonl(), res.to_csv())):
                with files.open(f"{out}/{name}") as fh:
                    fh.write(text)
    ranked = res.ranked(args.rank)
    rep = res.report
    if args.json:
        print(json.dumps(_json(s, res, ranked[:args.top], args, out), indent=2))
        return
    print(_table(s, res, ranked[:args.top], args))
    if out is not None:
        print(f"  every row: {out}/{RESULTS[0]}, {out}/{RESULTS[1]}")
    where = "serially in this process" if rep.workers == 0 else \
        f"on a {rep.mode} of {rep.workers} worker{'s' if rep.workers != 1 else ''}"
    print(f"  {rep.done} batch{'es' if rep.done != 1 else ''} computed {where}, {rep.skipped} resumed, "
          f"{rep.elapsed_s:.1f} s")


def _targets(res):
    return [{"dof": k, "w": str(p.w), **({"Omega": str(p.Omega)} if p.Omega is not None else {})}
            for p in res.points for k in res.dofs]


def _json(s, res, top, args, out):
    rep = res.report
    return {"model": s.name, "candidates": len(res.candidates), "targets": _targets(res), "rank": args.rank,
            "margins": args.margins, "dps": args.dps,
            **({"avoid": res.parameters.get("avoid")} if res.parameters and res.parameters.get("avoid") else {}),
            "results": [{"rank": i + 1, **r.to_dict()} for i, r in enumerate(top)],
            "realizable": sum(r.cls == "antiresonance" for r in res.rows), "rows": len(res.rows),
            "batches": {"total": rep.total, "computed": rep.done, "resumed": rep.skipped},
            "complete": rep.complete, "out": out, "elapsed_s": round(rep.elapsed_s, 3), "workers": rep.workers,
            "executor": rep.mode}


_RANK_TEXT = {"change": "least |alpha| or beta", "margin": "widest margin to resonance",
              "sensitivity": "least |dp/dw|"}


def _table(s, res, top, args):
    good = sum(r.cls == "antiresonance" for r in res.rows)
    npts = len(res.points)
    lines = [f"search on {s.name}: {len(res.candidates)} candidates x {len(res.dofs)} DOF x {npts} "
             f"{'rotor speed' if res.points[0].Omega is not None else 'frequenc'}"
             f"{('ies' if npts > 1 else 'y') if res.points[0].Omega is None else ('s' if npts > 1 else '')}: "
             f"{good} realizable antiresonances ({len(res.rows)} rows)"
             + ("" if res.report.complete else "  [INTERRUPTED: finished batches only]"),
             f"  ranked by {args.rank} ({_RANK_TEXT[args.rank]}), top {len(top)}; margins {args.margins}"
             + (f"; no natural frequency in {', '.join(a.replace(':', '..') for a in args.avoid)} rad/s"
                if getattr(args, "avoid", None) else "")]
    head = ("#", "change", "DOF", "w", "value", "margin %", "w_n", "dp/dw")
    body = [(str(i + 1), r.name, str(r.dof), r.w + (f" (Omega {r.Omega})" if r.Omega else ""),
             f"{r.param} = {r.value}", r.margin or "-", r.resonance or "-", r.sensitivity or "-")
            for i, r in enumerate(top)]
    width = [max(len(row[c]) for row in [head] + body) for c in range(len(head))]
    for row in [head] + body:
        lines.append("  " + "  ".join(v.ljust(width[c]) if c in (1, 4) else v.rjust(width[c])
                                      for c, v in enumerate(row)).rstrip())
    for i, r in enumerate(top):
        if r.designed:
            lines.append(f"  {i + 1:>{width[0]}}: " + ", ".join(f"{n} = {v}" for n, v in r.designed))
    if not top:
        lines.append("  (no realizable antiresonance)")
    return "\n".join(lines)

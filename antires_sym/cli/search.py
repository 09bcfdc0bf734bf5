"""``antires search``: every candidate change, ranked (:mod:`antires_sym.search`)."""

import argparse
import os
import sys

from ..errors import InputError, NoSolutionError, NotSupportedError, OutputError, WorkLimitError
from ..models.helicopter import PAPER_OMEGA, helicopter
from ..rational import as_rational
from ._common import (
    MAX_OMEGA_DIGITS,
    emit,
    model_options,
    num,
    numbers_in,
    omega_arg,
    positive_arg,
    rotor_speed,
    split_fields,
    structure,
    with_unit,
)
from ._grammar import (
    PROPERTY,
    RENAMED,
    add_beam,
    add_dofs,
    add_dps,
    add_elements,
    add_json,
    add_property,
    add_range,
    add_workers,
    examples,
    resolve_dofs,
)
from .sweep import MAX_POINTS

RESULTS = ("results.jsonl", "results.csv")
"""The files ``--out DIR`` gets beside its checkpoint (every row, canonical order)."""

# antires_sym.search's APPENDANTS, RANKS, MARGINS, BATCH_SIZE (tests/test_search.py checks that they agree),
# written here so that building the parser imports no engine module (and no NumPy)
APPENDANTS, RANKS, MARGINS, BATCH_SIZE = ("beam", "mass", "spring", "absorber"), ("change", "margin", "sensitivity"), \
    ("certified", "float", "none"), 16


MAX_BEAM_ELEMENTS = 100
"""The most elements per beam candidate (--n-elements): every beam candidate is built and condensed
at this size (the helicopter's beam candidates take ~40 s at 20 elements, ~170 s at 60, serially), so
the bound keeps a hostile value from running for hours; a longer beam is a job for ``antires beta``."""


def add_parser(subparsers):
    ps = subparsers.add_parser(
        "search", help="which change? every candidate modification at every target, certified and ranked",
        description="Try every candidate change -- Method 1: every subset of 1..S elements (--elements, "
                    "--pairs-symmetric), each property; Method 3 (--appendants): beams between node pairs, point "
                    "masses, grounded springs, absorbers at the translation DOF -- at every target DOF x w, and "
                    "rank the realizable antiresonances.  The work runs in batches (one host solve per batch): "
                    "serially in this process by default (--workers 0), on --workers N local processes "
                    "(auto: one per core), or on a Dask cluster (--scheduler ADDR).  Exit 1 if no candidate has a "
                    "realizable antiresonance.",
        renamed=RENAMED["search"],
        epilog=examples("antires search --dof 31 --elements 11-15 --pairs-symmetric",
                        "antires search --dof 23-44 --appendants mass,absorber --property none --top 5",
                        "antires search --dof 31 --rotor-speed-range 28:32 --points 3 --workers auto --out run1"))
    add_dofs(ps, "--dof", required=True,
             help="target DOF: numbers or labels, 31,33 or 31 33, ranges 23-44; repeatable")
    tg = ps.add_mutually_exclusive_group()
    tg.add_argument("--omega", nargs="+", default=None, metavar="W", type=omega_arg,
                    help="target frequencies w, rad/s (default 60); decimal text is read exactly "
                         f"(at most {MAX_OMEGA_DIGITS} digits above and below its fraction p/q)")
    add_range(ps, "--rotor-speed-range", group=tg,
              help="target rotor speeds Omega from LO to HI rad/s with w = n Omega (built-in model)")
    ps.add_argument("--points", type=positive_arg("--points", integer=True, maximum=MAX_POINTS), default=5,
                    help="rotor speeds of --rotor-speed-range (default 5)")
    ps.add_argument("--harmonic", type=positive_arg("--harmonic", integer=True), default=2,
                    help="n of w = n Omega (default 2)")
    ps.add_argument("--rotor-speed", default=None,
                    help=f"rotor speed of the built-in model for --omega targets (default {PAPER_OMEGA})")
    ps.add_argument("--max-size", type=int, default=1, metavar="S",
                    help="Method 1: subsets of 1..S elements (or mirror pairs) modified together (default 1)")
    add_elements(ps, help="the element set: 11-15, 11,12,13 or 11 12 13 (default every element); appendants go on "
                          "its nodes (formerly --elements-from)")
    ps.add_argument("--pairs-symmetric", action="store_true",
                    help="an element and its mirror image count as one unit (symmetric designs)")
    add_property(ps, ("stiffness", "mass", "both", "none"),
                 help=f"Method 1 properties: stiffness, mass, both, or none (appendants only); default {PROPERTY}")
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
    add_workers(ps, group=ex)
    ex.add_argument("--scheduler", default=None, metavar="ADDR",
                    help="an existing Dask scheduler, e.g. tcp://HOST:8786 (its workers need antires_sym)")
    ps.add_argument("--batch-size", type=int, default=BATCH_SIZE,
                    help=f"candidates per task, sharing one host solve (default {BATCH_SIZE})")
    add_dps(ps)
    add_json(ps)
    ps.add_argument("--progress", action=argparse.BooleanOptionalAction, default=None,
                    help="progress on stderr (default on: a bar on a terminal, elsewhere a line every 5 s; "
                         "--no-progress or --quiet: none)")
    base = ps.add_argument_group("base designs of the appendants (beta scales them)")
    add_beam(ps, beam=False, length=False, max_elements=MAX_BEAM_ELEMENTS, defaults=("3e7", "1"), group=base)
    base.add_argument("--span", default=None, metavar="L",
                      help="longest beam tried, in the model's length unit (default: no limit)")
    base.add_argument("--base-point-mass", default="1", metavar="M",
                      help="point mass, in the model's units (default 1; formerly --base-mass)")
    base.add_argument("--base-spring", default="1e5", metavar="K",
                      help="grounded spring, in the model's units (default 1e5)")
    base.add_argument("--base-absorber", default="7200:1", metavar="K:M",
                      help="absorber stiffness and mass (default 7200:1, tuned at 84.85 rad/s)")
    model_options(ps)
    ps.set_defaults(run=run)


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
    for option, value in (("--out", args.out), ("--resume", args.resume)):
        if value is not None and not value.strip():  # '' was no output at all, silently
            raise OutputError(f"{option} {value!r}: the folder name is empty; give a folder (DIR)")
        if value == "-":  # '-' reads as standard output, and was a folder named '-'
            raise OutputError(f"{option} '-': {option} takes a folder (DIR), not standard output; --json prints "
                              "the rows on standard output")
    if args.resume and args.out and args.out != args.resume:
        raise InputError(f"--out {args.out!r} and --resume {args.resume!r}: a resumed search is written where it "
                         "was (give one of them)")
    from ..executor import Checkpoint

    if args.resume or args.out:  # the layout and the manifest checked here; batch files on resume
        directory = args.resume or args.out
        Checkpoint.check(directory, "search", resume=bool(args.resume), results=RESULTS)
        return directory, bool(args.resume)
    return None, False


def run(args):
    from ..executor.pool import ONE_THREAD

    # The margins' only float work is a small eigensolver per design (LAPACK through SciPy): a threaded BLAS
    # costs it ~10x on a loaded machine, and a search's parallelism is its worker processes (one BLAS thread
    # each), so this process too asks for one BLAS thread unless the user set these, before NumPy is first
    # imported (building the parser and importing the executor do not import it)
    for name in ONE_THREAD:
        os.environ.setdefault(name, "1")
    from .. import executor
    from ..search import Bases, candidates, search

    for name, v, least in (("--top", args.top, 1), ("--batch-size", args.batch_size, 1),
                           ("--points", args.points, 1)):
        if v < least:
            raise InputError(f"{name} must be an integer >= {least}, got {v}")
    out, resume = _directory(args)
    s, factory, ws, Omegas = _setup(args)
    dofs = resolve_dofs(s, args.dof, "--dof")
    els = None
    if args.elements:
        known = {e.number for e in s.elements}
        missing = [e for e in args.elements if e not in known]
        if missing:
            from ..errors import UnknownElementError

            shown = ", ".join(map(str, missing[:8])) + (", ..." if len(missing) > 8 else "")
            span = f"{min(known)}..{max(known)}" if known else "none"
            what = "is not an element" if len(missing) == 1 else "are not elements"
            raise UnknownElementError(f"--elements: {shown} {what} of {s.name} (elements: {span})")
        els = args.elements
    kinds = tuple(k.strip() for k in args.appendants.split(",") if k.strip()) if args.appendants else ()
    k, m = split_fields(args.base_absorber, "--base-absorber", 2)
    bases = Bases(args.EI, args.mass, args.n_elements, args.mass_model, args.span, args.base_point_mass,
                  args.base_spring, (k, m))
    props = {"both": ("stiffness", "mass"), "none": ()}.get(args.property, (args.property,))
    cands = candidates(s, max_size=args.max_size, elements=els, properties=props or ("stiffness",),
                       pairs_symmetric=args.pairs_symmetric, appendants=kinds, bases=bases,
                       method1=bool(props))
    show = args.progress is not False and not getattr(args, "quiet", False)
    bar = executor.ProgressBar(label="search", unit="batches") if show else None

    def note(msg):
        print(f"antires: {msg}", file=sys.stderr)

    try:
        res = search(s, cands, dofs, ws, Omegas=Omegas, factory=factory, harmonic=args.harmonic, dps=args.dps,
                     margins=args.margins, batch_size=args.batch_size, workers=args.workers,
                     scheduler=args.scheduler, out=out, resume=resume, progress=bar, note=note,
                     avoid=getattr(args, "avoid", ()))
    except executor.Interrupted as exc:  # keep and show what finished; main() exits 130
        _report(args, s, exc.result, out)
        note(f"{str(exc).split()[0]}: {exc.report.done + exc.report.skipped} of {exc.report.total} batches "
             "finished; " + _resume_hint(args, out))
        raise
    except WorkLimitError as exc:  # --max-seconds reached between batches: show what finished, then exit 2
        if getattr(exc, "result", None) is not None:
            _report(args, s, exc.result, out)
            rep = exc.result.report
            note(f"stopped at --max-seconds: {rep.done + rep.skipped} of {rep.total} batches finished; "
                 + _resume_hint(args, out, drop_limit=True))
        raise
    _report(args, s, res, out)
    if not any(r.cls == "antiresonance" for r in res.rows):
        raise NoSolutionError(f"no candidate makes DOF {', '.join(map(str, dofs))} antiresonant with a realizable "
                              "change")
    return 0


def _resume_hint(args, out, drop_limit=False):
    """The exact command that continues a stopped search (its --out DIR as --resume DIR), or how to get one."""
    import shlex

    argv = list(getattr(args, "argv", None) or sys.argv[1:])
    if out is None:
        return ("nothing is kept to resume from: run with --out DIR to keep the finished batches "
                "(then --resume DIR continues)")
    cmd, i = [], 0
    while i < len(argv):
        a = argv[i]
        name = a.split("=", 1)[0]
        if name in ("--out", "--resume") or (drop_limit and name == "--max-seconds"):
            i += 1 if "=" in a else 2
            continue
        cmd.append(a)
        i += 1
    cmd += ["--resume", out]
    extra = " (without --max-seconds)" if drop_limit and any(a.split("=", 1)[0] == "--max-seconds"
                                                             for a in argv) else ""
    return f"kept in {out}; continue{extra} with: antires {shlex.join(cmd)}"


def _report(args, s, res, out):
    # DIR/results.* are written by search() itself, once the run is complete (an unfinished run has none)
    ranked = res.ranked(args.rank)
    rep = res.report
    if args.json:
        emit(_json(s, res, ranked[:args.top], args, out), s)
        return
    print(_table(s, res, ranked[:args.top], args))
    if out is not None and rep.complete:
        print(f"  every row: {out}/{RESULTS[0]}, {out}/{RESULTS[1]}")
    where = "serially in this process" if rep.workers == 0 else \
        f"on a {rep.mode} of {rep.workers} worker{'s' if rep.workers != 1 else ''}"
    print(f"  {rep.done} batch{'es' if rep.done != 1 else ''} computed {where}, {rep.skipped} resumed, "
          f"{rep.elapsed_s:.1f} s")


def _targets(res):
    return [{"dof": k, "w": num(p.w), **({"Omega": num(p.Omega)} if p.Omega is not None else {})}
            for p in res.points for k in res.dofs]


def _json(s, res, top, args, out):
    rep = res.report
    return {"model": s.name, "candidates": len(res.candidates), "targets": _targets(res), "rank": args.rank,
            "margins": args.margins, "dps": args.dps,
            **({"avoid": res.parameters.get("avoid")} if res.parameters and res.parameters.get("avoid") else {}),
            "results": [{"rank": i + 1, **numbers_in(r.to_dict())} for i, r in enumerate(top)],
            "realizable": sum(r.cls == "antiresonance" for r in res.rows), "rows": len(res.rows),
            "batches": {"total": rep.total, "computed": rep.done, "resumed": rep.skipped},
            "complete": rep.complete, "out": out, "elapsed_s": round(rep.elapsed_s, 3), "workers": rep.workers,
            "executor": rep.mode}


def plural(n, word):
    return f"{n} {word}{'' if n == 1 else 's'}"


_RANK_TEXT = {"change": "least |alpha| or beta", "margin": "widest margin to resonance",
              "sensitivity": "least |dp/dw|"}


def _table(s, res, top, args):
    import mpmath

    good = sum(r.cls == "antiresonance" for r in res.rows)
    npts = len(res.points)
    whats = ("rotor speed" if npts == 1 else "rotor speeds") if res.points[0].Omega is not None else \
        ("frequency" if npts == 1 else "frequencies")
    lines = [f"search on {s.name}: {plural(len(res.candidates), 'candidate')} x {len(res.dofs)} DOF x {npts} "
             f"{whats}" + ("" if res.report.complete else "  [INTERRUPTED: finished batches only]"),
             f"  {plural(good, 'realizable antiresonance')} ({plural(len(res.rows), 'row')})",
             f"  ranked by {args.rank} ({_RANK_TEXT[args.rank]}), top {len(top)}; margins {args.margins}"
             + (f"; no natural frequency in {', '.join(a.replace(':', '..') for a in args.avoid)} rad/s"
                if getattr(args, "avoid", None) else "")]
    params = {r.param for r in top}
    head = ("#", "change", "DOF", "w", params.pop() if len(params) == 1 else "value", "margin %", "w_n", "dp/dw")

    def short(text):  # dp/dw to 6 digits in the table (every digit is in --json and --out)
        try:
            return mpmath.nstr(mpmath.mpf(text), 6)
        except (ValueError, TypeError):
            return text
    body = [(str(i + 1), r.name, str(r.dof), r.w + (f" (Omega {r.Omega})" if r.Omega else ""),
             r.value if head[4] != "value" else f"{r.param} = {r.value}", r.margin or "-", r.resonance or "-",
             short(r.sensitivity) if r.sensitivity else "-")
            for i, r in enumerate(top)]
    width = [max(len(row[c]) for row in [head] + body) for c in range(len(head))]
    for row in [head] + body:
        lines.append("  " + "  ".join(v.ljust(width[c]) if c in (1, 4) else v.rjust(width[c])
                                      for c, v in enumerate(row)).rstrip())
    for i, r in enumerate(top):
        if r.designed:
            items = [f"{n} = {with_unit(s, n.split()[0], v)}" for n, v in r.designed]
            line = f"  {i + 1:>{width[0]}}: "
            indent = " " * len(line)
            for k, item in enumerate(items):  # whole items per line, within 100 columns
                sep = "" if k == 0 else ", "
                if k and len(line) + len(sep) + len(item) > 100:
                    lines.append(line + ",")
                    line, sep = indent, ""
                line += sep + item
            lines.append(line)
    if not top:
        lines.append("  (no realizable antiresonance)")
    return "\n".join(lines)

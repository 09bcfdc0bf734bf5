"""``antires sweep``."""

import argparse
import sys

from ..errors import InputError, NoSolutionError, WorkLimitError
from ..methods.modification import Modification
from ..models.helicopter import PAPER_OMEGA, helicopter
from ._common import (
    beam_arg,
    beam_options,
    dof_arg,
    emit,
    model_options,
    numbers_in,
    plot_option,
    positive_arg,
    rotor_speed,
    structure,
    write_plot,
)
from ._grammar import add_dof, add_dps, add_elements, add_json, add_property, add_range, add_workers, examples
from .beta import design_dof

#: The most points of one sweep (each is an exact solve and a root isolation).
MAX_POINTS = 100_000


def add_parser(subparsers):
    ps = subparsers.add_parser(
        "sweep", help="the locus alpha*(w) or beta*(w) over frequencies or rotor speeds: "
                      "table, JSON, plot",
        description="Sweep the excitation frequency (--omega-range) or the rotor speed "
                    "(--rotor-speed-range, w = n Omega) and report, at each point, the "
                    "certified roots of g_k: Method 1 (--elements) or Method 3 (--beam). "
                    "The host is solved once per point (or, for many points, its receptance entries are "
                    "built once as exact rational functions of w^2).  --workers runs the points "
                    "on local processes, --scheduler on a Dask cluster.  Exit 1 if no point has a realizable "
                    "antiresonance.",
        epilog=examples("antires sweep --elements 12,19 --dof 31 --omega-range 50:70 --points 11",
                        "antires sweep --elements 12 19 --dof 31 --rotor-speed-range 28:32 --json",
                        "antires sweep --beam 29,30:37,38 --EI 3e7 --mass 1 --dof 33 --omega-range 55:65"))
    add_elements(ps, help="Method 1: element numbers modified together: 12,19 or 12 19, ranges 11-20")
    add_property(ps)
    beam_options(ps, required=False)
    add_dof(ps)
    rng = ps.add_mutually_exclusive_group(required=True)
    add_range(ps, "--omega-range", group=rng,
              help="excitation frequencies w from LO to HI rad/s (decimal text, exact)")
    add_range(ps, "--rotor-speed-range", group=rng,
              help="rotor speeds Omega from LO to HI rad/s with w = n Omega (built-in model)")
    ps.add_argument("--harmonic", type=positive_arg("--harmonic", integer=True), default=2,
                    help="n of w = n Omega (default 2: the paper's 2/rev)")
    ps.add_argument("--rotor-speed", default=None,
                    help=f"rotor speed of a frequency sweep of the built-in model (default {PAPER_OMEGA}); "
                         "refused with --model")
    ps.add_argument("--points", type=positive_arg("--points", integer=True, minimum=2, maximum=MAX_POINTS),
                    default=21, help=f"sweep points, equally spaced (default 21; 2..{MAX_POINTS})")
    add_dps(ps, what="of the roots")
    ps.add_argument("--avoid", action="append", default=[], metavar="LO:HI",
                    help="count, for each realizable root, the natural frequencies of its design in [LO, HI] "
                         "rad/s (exact, Sturm; shown as [n]); repeatable; frequency sweeps; with --poles, the "
                         "parameter intervals that keep the band free")
    ps.add_argument("--poles", default=None, metavar="PLO:PHI",
                    help="instead of the sweep: the pole-zero map for the parameter from PLO to PHI -- natural "
                         "frequencies and antiresonances of --dof against it, w up to the --omega-range end, "
                         "the pole-zero cancellations (--points samples; --plot draws it)")
    add_json(ps)
    ps.add_argument("--progress", action=argparse.BooleanOptionalAction, default=None,
                    help="progress on stderr (default on: a bar on a terminal, elsewhere a line every 5 s; "
                         "--no-progress or --quiet: none)")
    ex = ps.add_mutually_exclusive_group()
    add_workers(ps, group=ex)
    ex.add_argument("--scheduler", default=None, metavar="ADDR",
                    help="run the points on an existing Dask scheduler, e.g. tcp://HOST:8786")
    plot_option(ps, "the locus: the roots against the swept variable")
    model_options(ps)
    ps.set_defaults(run=run)


def run(args):
    from .. import executor
    from ..errors import NotSupportedError
    from ..methods.design import Design
    from ..sweep import ProgressBar, frequencies, sweep, sweep_rotor_speed

    if bool(args.elements) == bool(args.beam):
        raise InputError("give exactly one of --elements (Method 1) or --beam (Method 3)")
    show = args.progress is not False and not getattr(args, "quiet", False)
    bar = ProgressBar(label="sweep", unit="points") if show else None
    if args.rotor_speed_range:
        if args.model is not None:
            raise NotSupportedError("--rotor-speed-range needs the built-in helicopter (a --model file has "
                                    "no rotor speed); sweep --omega-range instead")
        if args.rotor_speed is not None:
            raise InputError("--rotor-speed does not apply to a --rotor-speed-range sweep (Omega is swept)")
        if getattr(args, "avoid", None):
            raise NotSupportedError("--avoid is for --omega-range sweeps (a rotor-speed sweep rebuilds the model "
                                    "at each Omega)")
        rotor_speed(args)  # refuses --digits, --allow-outside without a --model
        Omegas = frequencies(*args.rotor_speed_range, args.points)
        s = helicopter(Omegas[0])
    else:
        ws = frequencies(*args.omega_range, args.points)
        args.omega = str(ws[0])  # for the work estimate of a large --model
        s = structure(args, rotor_speed(args))
    args.dof = dof_arg(s, args.dof, "--dof") if args.elements else design_dof(s, beam_arg(s, args), args.dof)
    design = Modification(tuple(args.elements), args.property) if args.elements else Design(beam_arg(s, args))
    if getattr(args, "poles", None) is not None:
        return _run_poles(args, s, design)
    run_on = dict(dps=args.dps, progress=bar, workers=args.workers, scheduler=args.scheduler)
    try:
        if args.rotor_speed_range:
            (locus,) = sweep_rotor_speed(helicopter, design, args.dof, Omegas, harmonic=args.harmonic, **run_on)
        else:
            (locus,) = sweep(s, design, args.dof, ws, avoid=getattr(args, "avoid", ()), **run_on)
    except executor.Interrupted as exc:  # print the points finished; main() then exits 130
        (locus,) = exc.loci
        _show(args, s, locus, complete=False)
        print(f"antires: interrupted: {len(locus.points)} of {args.points} points finished (shown)", file=sys.stderr)
        raise
    except WorkLimitError as exc:  # --max-seconds reached between points: show them, then exit 2
        if getattr(exc, "loci", None):
            (locus,) = exc.loci
            _show(args, s, locus, complete=False)
            print(f"antires: stopped at --max-seconds: {len(locus.points)} of {args.points} points finished "
                  "(shown; a sweep keeps no checkpoint: run again with fewer --points or a larger limit)",
                  file=sys.stderr)
        raise
    _show(args, s, locus)
    write_plot(args, lambda plots: locus.plot().figure)
    if not any(p.realizable or p.note == "identically zero" for p in locus.points):
        raise NoSolutionError(f"DOF {args.dof} has no realizable antiresonance at any point of the sweep")
    return 0


def _show(args, s, locus, complete=True):
    if args.json:
        emit({"model": s.name, **numbers_in(locus.to_dict()), "complete": complete}, s)
    else:
        print(locus.table() + ("" if complete else "\n  [INTERRUPTED: the points finished so far]"))


def _run_poles(args, s, design):
    """--poles PLO:PHI: the pole-zero map (antires_sym.multi.poles) instead of the sweep."""
    import mpmath

    from ..multi.poles import pole_zero_map

    if args.rotor_speed_range:
        raise InputError("--poles takes --omega-range (its end is the highest frequency shown)")
    lo, sep, hi = args.poles.partition(":")
    if not sep:
        raise InputError(f"--poles {args.poles!r}: expected PLO:PHI (the parameter range)")
    pz = pole_zero_map(s, design, args.dof, (lo, hi), w_max=args.omega_range[1], points=min(args.points, 400),
                       avoid=args.avoid, dps=min(args.dps, 30))
    write_plot(args, lambda plots: plots.root_locus(pz).figure)
    if args.json:
        emit({"model": s.name, "poles": numbers_in(pz.to_dict())}, s)
        return 0
    g = pz.group
    print(f"pole-zero map of DOF {pz.dof} on {s.name}: {g.name} = {g.describe()}, {g.name} from {pz.p_range[0]} "
          f"to {pz.p_range[1]}, w up to {pz.w_max} rad/s")
    print("  pole-zero cancellations (an antiresonance meets a natural frequency):" if pz.crossings else
          "  no pole-zero cancellation in the window")
    for c in pz.crossings:
        print(f"    {g.name} = {mpmath.nstr(c.p, 10)}, w = {mpmath.nstr(c.w, 10)} rad/s")
    for (blo, bhi), free in zip(pz.bands, pz.free):
        ranges = ", ".join(f"{mpmath.nstr(f.bounds[0], 8)} .. {mpmath.nstr(f.bounds[1], 8)}" for f in free)
        print(f"  band {blo}..{bhi} rad/s free of natural frequencies for {g.name} in: {ranges or 'nowhere'}")
    return 0

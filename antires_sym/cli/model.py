"""``antires model``: look inside a model before choosing ``--elements`` or ``--dof``."""


from .. import work
from ..rational import as_rational
from ._common import designed_unit, dof_text, emit, model_file, model_options, num, numbers_in, rotor_speed
from ._grammar import add_dps, add_json, add_range, examples

#: The element table's columns: the defining values of beams, springs and point masses.
COLUMNS = ("EI1", "EI2", "L", "m0", "k", "m", "c")
LIST_LIMIT = 20
"""The most natural frequencies printed without --range (the rest are counted)."""


def add_parser(subparsers):
    pm = subparsers.add_parser(
        "model", help="the element table, DOF labels, load and certified natural frequencies of a model",
        description="Look inside the built-in helicopter or a --model file: the element table (number, kind, "
                    "DOF, EI1, EI2, L, m0, or the matrix an element came from), the DOF labels, the load and "
                    "the natural frequencies (certified, correctly rounded).",
        epilog=examples("antires model --range 0:100", "antires model --model examples/cantilever.toml --json"))
    pm.add_argument("--rotor-speed", default=None,
                    help="rotor speed Omega of the built-in helicopter, rad/s (default 30); refused with --model")
    add_dps(pm, what="of the natural frequencies")
    add_range(pm, help="only the natural frequencies in [LO, HI] rad/s")
    add_json(pm)
    pm.add_argument("--modes", default=None, metavar="FILE",
                    help="describe a modal model instead (.npz, UFF 55, Nastran OP2): its modes, DOF, frequency "
                         "range, damping, residual, units, and the orthogonality Phi^T M Phi = I when the file "
                         "gives M")
    model_options(pm)
    pm.set_defaults(run=run)


def run_modes(args):
    """``antires model --modes FILE``: what was read."""
    import mpmath

    from ..errors import InputError
    from ..io import load_modes

    if args.model is not None:
        raise InputError("give either --model or --modes, not both")
    m = load_modes(args.modes, digits=args.digits, max_megabytes=args.max_megabytes)
    d = m.to_dict()
    with mpmath.workdps(30):
        ws = [m.natural_frequency(r) for r in range(m.n_modes)]
    lo, hi = (as_rational(x, "--range") for x in args.range) if args.range is not None else (None, None)
    shown = [(r, x) for r, x in enumerate(ws) if (lo is None or x >= float(lo)) and (hi is None or x <= float(hi))]
    if args.json:
        from ..units import Units

        d = numbers_in({k: v for k, v in d.items() if k not in ("units", "natural_frequencies_rad_s")})
        d["labels"] = list(m.labels)
        d["natural_frequencies"] = [{"mode": r + 1, "w": num(x, args.dps)} for r, x in shown]
        emit(d, units=Units.of(m.units))
        return 0
    print(f"{m.name}: modal model, {m.n_modes} modes at {m.n_dof} DOF ({m.conversion}); units: {m.units}")
    print(f"  frequency range {d['frequency_range_rad_s'][0]} .. {d['frequency_range_rad_s'][1]} rad/s "
          f"({d['frequency_range_hz'][0]} .. {d['frequency_range_hz'][1]} Hz)")
    print(f"  damping: {'none (undamped modes)' if not m.damped else 'modal damping ratios zeta_r'}; "
          f"residual: {m.residual}"
          + ("" if m.modal_mass is None else "; modal masses given (shapes not mass-normalised)"))
    orth = d["orthogonality"]
    print("  orthogonality: " + (f"max |Phi^T M Phi - I| = {orth}" if orth is not None else
                                 "not checked (the file gives no mass matrix M)"))
    if m.geometry is not None:
        print(f"  geometry: {len(m.geometry.get('nodes', {}))} nodes, {len(m.geometry.get('lines', []))} trace lines")
    shown_labels = m.labels[:12]
    print(f"  DOF: {', '.join(shown_labels)}{f', ... ({m.n_dof} in all)' if m.n_dof > 12 else ''}")
    band = f" in [{args.range[0]}, {args.range[1]}] rad/s" if args.range else ""
    print(f"  natural frequencies{band} (w_r = sqrt(lambda_r)), {args.dps} digits:")
    print(f"    {'mode':>5}  {'w (rad/s)':<{args.dps + 8}} {'Hz':<{args.dps + 8}}" +
          ("  zeta" if m.damped else ""))
    for r, x in shown:
        z = f"  {mpmath.nstr(mpmath.mpf(int(m.damping[r].numerator)) / int(m.damping[r].denominator), 6)}" \
            if m.damped else ""
        print(f"    {r + 1:>5}  {mpmath.nstr(x, args.dps):<{args.dps + 8}} "
              f"{mpmath.nstr(x / (2 * mpmath.pi), args.dps):<{args.dps + 8}}{z}")
    return 0


def element_rows(s):
    """One dict per element: number, kind, DOF and its defining values (exact text), or its matrix."""
    out = []
    for e in s.elements:
        values = {name: num(v) for name, v in e.properties if name in COLUMNS}
        row = {"number": e.number, "kind": e.kind, "dofs": list(e.dofs), "properties": values}
        if not values:  # a modification matrix D_<n> read from a file: no defining values, the matrix itself
            row["matrix"] = f"D_{e.number}"
        out.append(row)
    return out


def _cell(v):
    """An exact value for the table: its decimal when it has a finite one (37/125 -> 0.296), else p/q."""
    if v is None:
        return "-"
    q = as_rational(v)
    d, twos, fives = int(q.denominator), 0, 0
    while d % 2 == 0:
        d, twos = d // 2, twos + 1
    while d % 5 == 0:
        d, fives = d // 5, fives + 1
    if d != 1 or q.denominator == 1:
        return v
    places = max(twos, fives)
    n = int(q.numerator) * 10**places // int(q.denominator)  # exact: the denominator divides 10^places
    sign, digits = ("-" if n < 0 else ""), str(abs(n)).rjust(places + 1, "0")
    return f"{sign}{digits[:-places]}.{digits[-places:]}"


def estimate(s, dps):
    """The expected cost of the certified natural frequencies of ``s`` at ``dps`` digits (before any work).

    P(lambda) = det(K - lambda M) has degree n, the DOF with mass.  A model of
    what :func:`antires_sym.zeros.natural_frequencies` does: the characteristic
    polynomial of M^-1 K (Berkowitz, about 1e-6 n^3 s: 0.87 s at n = 100), one
    isolation of its roots and up to two refinements per root for the
    correctly rounded w and Hz, each an isolation of the degree-n factor
    (:func:`antires_sym.roots.isolation_estimate`).  Measured on the reference
    machine (:mod:`antires_sym.work`): the helicopter (n = 44) 0.58 s
    (estimate 0.55 s); chains n = 50, 75, 100: 0.41, 2.4, 13 s (estimates
    0.9, 3.3, 9 s); dense integer models n = 50, 75: 4.5, 28 s (the
    estimate is low by up to 9x for large coefficients: the limit is also
    enforced while the work runs).

    >>> from antires_sym.models.helicopter import helicopter
    >>> e = estimate(helicopter(), 12); e.seconds < 3
    True
    """
    from ..io.matrices import BYTES_PER_EXACT_ENTRY, sparse_rows
    from ..roots import GUARD_DPS, isolation_estimate

    n = sum(1 for row in sparse_rows(s.M).values() if any(row.values()))
    iso = isolation_estimate(max(n, 1), dps + GUARD_DPS)
    seconds = 1e-6 * n ** 3 + iso.seconds * (1 + 2 * n)
    megabytes = iso.megabytes + n * n * BYTES_PER_EXACT_ENTRY / 1e6  # M^-1 K is dense
    return work.Estimate(f"certified natural frequencies of {s.name} (N = {s.N}, P of degree {n})", seconds,
                         megabytes, detail=f"{dps} digits")


def run(args):
    from ..models.helicopter import helicopter
    from ..zeros import natural_frequencies

    if args.modes is not None:
        return run_modes(args)
    if args.model is not None:
        rotor_speed(args)  # refuses an explicit --rotor-speed: a --model file has no rotor
        s = model_file(args)
    else:
        s = helicopter(rotor_speed(args))
    lo, hi = args.range if args.range is not None else (None, None)
    und = s.with_damping(None) if s.damped else s
    est = estimate(und, args.dps)
    # refused at once above --max-seconds / --max-megabytes; and stopped at --max-seconds if it runs longer
    with work.start(est) as progress, work.deadline(est.task, interrupt=True):
        nfs = natural_frequencies(und, dps=args.dps, lo=lo, hi=hi)
        progress.update(1.0)
    rows = element_rows(s)
    load = [(k, v) for k, v in enumerate((row[0] for row in s.f.to_list()), start=1) if v != 0]
    if args.json:
        out = {"model": s.name, "N": s.N, "damped": s.damped,
               "elements": rows,
               "dofs": [{"dof": k, "label": lab} for k, lab in enumerate(s.labels, start=1)],
               "load": [{"dof": k, "value": num(v)} for k, v in load],
               "natural_frequencies": [numbers_in(f.to_dict()) for f in nfs],
               "natural_frequencies_note": "undamped (C left out)" if s.damped else None}
        emit(out, s)
        return 0
    print(f"{s.name}: N = {s.N} DOF{', damped (C given)' if s.damped else ''}, {len(s.elements)} elements")
    if rows:
        used = [c for c in COLUMNS if any(c in r["properties"] for r in rows)]
        units = "; ".join(f"{c} in {designed_unit(s, c)}" for c in used if designed_unit(s, c))
        print(f"  elements (exact values{'; ' + units if units else ''}):")
        dw = max([4] + [len(",".join(str(d) for d in r["dofs"])) for r in rows]) + 1
        head = f"    {'number':>6}  {'kind':<8} {'DOF':<{dw}}" + "".join(f" {c:>12}" for c in used)
        print(head + ("  matrix" if any("matrix" in r for r in rows) else ""))
        for r in rows:
            dofs = ",".join(str(d) for d in r["dofs"])
            cells = "".join(f" {_cell(r['properties'][c]['exact'] if c in r['properties'] else None):>12}"
                            for c in used)
            matrix = f"  {r['matrix']}" if "matrix" in r else ""
            print(f"    {r['number']:>6}  {r['kind']:<8} {dofs:<{dw}}{cells}{matrix}")
    print("  DOF:")
    for k, lab in enumerate(s.labels, start=1):
        print(f"    {k:>4}  {lab}")
    print("  load f (nonzero entries):")
    for k, v in load:
        print(f"    {dof_text(s, k)}: {_cell(str(v))}")
    if not load:
        print("    (none: f = 0)")
    band = f" in [{lo}, {hi}] rad/s" if args.range else ""
    note = " (undamped: C left out)" if s.damped else ""
    print(f"  natural frequencies{band}{note}, {args.dps} digits, certified and correctly rounded:")
    width = args.dps + 8
    print(f"    {'w (rad/s)':<{width}} {'Hz':<{width}} radius (rad/s)")
    shown = nfs if args.range else nfs[:LIST_LIMIT]
    for f in shown:
        m = f"  x{f.multiplicity}" if f.multiplicity > 1 else ""
        tag = "  rigid-body mode" if f.rigid else ""
        print(f"    {f.w:<{width}} {f.hz:<{width}} +/- {f.radius_text}{m}{tag}")
    if len(shown) < len(nfs):
        print(f"    ... and {len(nfs) - len(shown)} more, above {shown[-1].w} rad/s: use --range LO:HI")
    return 0

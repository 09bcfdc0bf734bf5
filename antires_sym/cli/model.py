"""``antires model``: look inside a model before choosing ``--elements`` or ``--dof``."""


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
    model_options(pm)
    pm.set_defaults(run=run)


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


def run(args):
    from ..models.helicopter import helicopter
    from ..zeros import natural_frequencies

    if args.model is not None:
        rotor_speed(args)  # refuses an explicit --rotor-speed: a --model file has no rotor
        s = model_file(args)
    else:
        s = helicopter(rotor_speed(args))
    lo, hi = args.range if args.range is not None else (None, None)
    und = s.with_damping(None) if s.damped else s
    nfs = natural_frequencies(und, dps=args.dps, lo=lo, hi=hi)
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

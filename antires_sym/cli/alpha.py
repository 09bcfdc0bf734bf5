"""``antires alpha``."""


import mpmath

from ..errors import InputError, NoSolutionError
from ..methods.modification import ENGINES, Modification, antiresonance, choose_engine
from ..models.helicopter import helicopter
from ._common import (
    announce_engine,
    announce_estimates,
    announce_solve,
    common_options,
    designed_unit,
    dof_arg,
    dof_text,
    emit,
    engine_option,
    factor_lines,
    json_rotor_speed,
    num,
    number_text,
    numbers_in,
    plot_option,
    polynomial_json,
    print_identically_zero,
    print_roots,
    root_json,
    root_value,
    sensitivities,
    setup,
    shown_dofs,
    with_unit,
    write_plot,
)
from ._common import num as jnum  # the damped branch has its own text helper num
from ._grammar import add_dof, add_elements, add_property, examples


def add_parser(subparsers):
    pa = subparsers.add_parser(
        "alpha", help="Method 1: scale EI or mass of elements by (1 + alpha) for an antiresonance",
        description="Method 1 (paper Eqs. 7-18) on the built-in 44-DOF helicopter model "
                    "or a --model file.",
        epilog=examples("antires alpha --elements 12,19 --dof 31",
                        "antires alpha --elements 12 19 --dof 21 --damping --dps 12",
                        "antires alpha --model examples/cantilever.toml --elements 2-3 --dof 7 --json"))
    add_elements(pa, required=True)
    add_dof(pa)
    add_property(pa)
    plot_option(pa, "|x_k| against alpha, and the response per DOF at the design")
    common_options(pa)
    engine_option(pa, ENGINES)
    pa.add_argument("--damping", action="store_true",
                    help="rotor aerodynamic damping on (built-in model): print the realizable alpha of least "
                         "abs(x_k) beside the undamped design; a --model with a C matrix is treated the same way")
    pa.set_defaults(run=run)


def run(args):
    w, Omega, s = setup(args, announce=False)
    given, args.dof = args.dof, dof_arg(s, args.dof, "--dof")
    args.dof_text = dof_text(s, args.dof, given)
    mod = Modification(tuple(args.elements), args.property)
    if args.damping and getattr(args, "model", None) is None:
        s = helicopter(Omega, damping=True)
    engine = choose_engine(s, w, args.engine, modification=mod, dofs=[args.dof])
    if engine != "multimodular" and getattr(args, "model", None) is not None:
        announce_solve(args, s, w, engine)
    announce_engine(args, s, engine)
    announce_estimates(args, s, mod, w, [args.dof], engine)
    if s.damped:
        return _run_alpha_damped(args, s, mod, w, Omega, engine)
    a = antiresonance(s, mod, args.dof, w, dps=args.dps, engine=engine)
    dr, full = a.response, a.full
    designs = {id(r): d for r, d in a.designs}
    sens = sensitivities(s, mod, w, args.dof, a, Omega, args.dps) if not dr.identically_zero else {}
    write_plot(args, lambda plots: plots.design_figure(a, dofs=shown_dofs(args, s), dps=min(args.dps, 30)))
    if args.json:
        roots = []
        for cr in a.roots:
            obj = root_json(cr, args.dps)
            if id(cr) in designs:
                obj["designed"] = [{"element": n, "name": name, "base": num(base, args.dps), "value": num(v, args.dps),
                                    "unit": designed_unit(s, name)}
                                   for n, name, base, v in designs[id(cr)]]
            if id(cr) in sens:
                obj["sensitivity"] = numbers_in(sens[id(cr)].to_dict())
            roots.append(obj)
        out = {
            "parameter": str(full.param), "dof": args.dof, "label": s.labels[args.dof - 1], "model": s.name,
            "elements": list(mod.elements), "property": mod.property,
            "omega": num(w), "rotor_speed": json_rotor_speed(Omega), "dps": args.dps, "engine": full.engine,
            **polynomial_json(a, args.dps), "roots": roots,
        }
        emit(out, s)
    else:
        print(f"Method 1 on {s.name}, w = {w} rad/s")
        print(f"  {mod.describe()}; {args.dof_text}")
        print(f"  rank(D) = {full.rank}  (degree of Delta = {full.degree}; "
              f"the paper's formal degree = {full.formal_degree})")
        if dr.identically_zero:
            print(f"  x_{args.dof} is identically zero: DOF {args.dof} is antiresonant for every alpha")
            return 0
        print(f"  numerator degree {dr.g.degree()}, after cancelling a common factor of degree "
              f"{dr.cancelled.degree()} with Delta: {dr.numerator.degree()} / {dr.denominator.degree()}")
        print("  factored (monic factors, 6 digits; a = alpha):")
        for line in factor_lines(dr.numerator, f"g_{args.dof} / gcd") + factor_lines(dr.cancelled, "gcd(g, Delta)"):
            print(line)
        print(f"  roots of g_{args.dof} ({args.dps} digits):")
        print_roots(a, "alpha", "alpha > -1", "modified", args.dps, sens, lambda cr: [
            f"        element {n}: {name} {with_unit(s, name, base)} -> "
            f"{with_unit(s, name, number_text(v, min(args.dps, 12)))}"
            for n, name, base, v in designs.get(id(cr), ())], dof=args.dof)
    if not a.realizable and not dr.identically_zero:
        raise NoSolutionError(f"DOF {args.dof} has no realizable antiresonance for {mod.describe()}")
    return 0


def _run_alpha_damped(args, s, mod, w, Omega, engine):
    """Method 1 with damping: the alpha of least abs(x_k), beside the undamped design."""
    from ..methods.damped import identically_zero, minimize_amplitude

    if engine == "multimodular":
        raise InputError("--engine multimodular works on undamped models (Z over QQ); this one is damped: "
                         "use --engine auto, dense or banded")
    undamped = antiresonance(s.with_damping(None), mod, args.dof, w, dps=args.dps,
                             engine=args.engine if engine == "dense" and args.engine == "dense" else "auto")
    resp = mod.response(s, w, engine=engine)
    if identically_zero(resp, args.dof):
        return print_identically_zero(args, s, w, args.dof, "alpha")
    try:
        d = minimize_amplitude(resp, args.dof, dps=args.dps, w=w)
    except NoSolutionError as exc:
        d, why = None, str(exc)
    dig = min(args.dps, 12)

    def num(x):
        return None if x is None else mpmath.nstr(x, dig)

    if args.json:
        out = {"parameter": "alpha", "dof": args.dof, "label": s.labels[args.dof - 1], "model": s.name,
               "elements": list(mod.elements),
               "property": mod.property, "omega": jnum(w), "rotor_speed": json_rotor_speed(Omega), "dps": args.dps,
               "damped": None if d is None else {
                   "value": root_value(d.root, args.dps), "radius": jnum(d.root.radius, 3),
                   "amplitude": jnum(d.amplitude, dig), "original_amplitude": jnum(d.original, dig),
                   "reduction_percent": jnum(d.reduction, dig), "original_zero": d.original_zero,
                   "note": d.note(), "exact_zero": d.exact_zero,
                   "global_minimum": d.global_minimum, "tied_with": [root_value(r, dig) for r in d.tied],
                   "boundary": {k: jnum(v, dig) for k, v in d.boundary},
                   "local_minima": [{"value": root_value(r, dig), "amplitude": jnum(v, dig)} for r, v in d.candidates]},
               "undamped": {"roots": [root_json(cr, args.dps) for cr in undamped.roots]}}
        emit(out, s)
    else:
        print(f"Method 1 on {s.name}, w = {w} rad/s")
        print(f"  {mod.describe()}; {args.dof_text}")
        print("  damped: the realizable alpha that minimizes abs(x_k) (exact: roots of P'Q - PQ')")
        if d is None:
            print(f"    none: {why}")
        else:
            kind = "exact zero (survives the damping)" if d.exact_zero else "least amplitude"
            print(f"    alpha = {d.root.text}  {kind}")
            print(f"    abs(x_{args.dof}) = {num(d.amplitude)} (unmodified {num(d.original)}): "
                  + ("reduction undefined" if d.reduction is None else f"reduction {mpmath.nstr(d.reduction, 6)} %"))
            if d.original_zero:
                print(f"    {d.note()}")
            if d.tied:
                others = ", ".join(r.text for r in d.tied)
                print(f"    (a tie: alpha = {others} {'has' if len(d.tied) == 1 else 'have'} the same least "
                      "amplitude; shown is the one nearest alpha = 0)")
            if not d.global_minimum:
                print("    (an end of the range has a smaller limit: this is the best local minimum)")
        print("  undamped design (same model, C = 0):")
        for cr in undamped.roots:
            print(f"    alpha = {cr.text:<{args.dps + 8}} {cr.cls}")
    if d is None:
        raise NoSolutionError(why)
    return 0


"""``antires beta``."""

import json

import mpmath

from ..errors import NoSolutionError
from ._common import (
    beam_arg,
    beam_options,
    common_options,
    plot_option,
    polynomial_json,
    print_roots,
    root_json,
    sensitivities,
    setup,
    shown_dofs,
    write_plot,
)


def add_parser(subparsers):
    pb = subparsers.add_parser(
        "beta", help="Method 3: scale an attached beam by beta for an antiresonance",
        description="Method 3 (paper Eqs. 36-40): a uniform beam rigidly attached between two "
                    "host nodes, scaled by beta (beta EI, beta m0); the beta > 0 that make DOF k "
                    "antiresonant, on the built-in 44-DOF helicopter model or a --model file.")
    beam_options(pb, required=True)
    pb.add_argument("--dof", type=int, required=True,
                    help="DOF to make antiresonant (1-based, as in the paper; the beam's interior DOF follow "
                         "the host's: 45, 46, ... for the helicopter)")
    plot_option(pb, "|x_k| against beta, and the response per DOF at the design")
    common_options(pb)
    pb.set_defaults(run=run)


def run(args):
    from ..design import Design, design_appendant

    w, Omega, s = setup(args)
    b = beam_arg(s, args)
    a = design_appendant(s, b, args.dof, w, dps=args.dps)
    dr, full = a.response, a.full
    sens = sensitivities(s, Design(b), w, args.dof, a, Omega, args.dps) if not dr.identically_zero else {}
    write_plot(args, lambda plots: plots.design_figure(a, dofs=shown_dofs(args, s), dps=min(args.dps, 30)))
    designs = {id(r): dict((name, v) for name, _, v in d) for r, d in a.designs}
    base = dict(b.scaled_values())
    if args.json:
        roots = []
        for cr in a.roots:
            obj = root_json(cr, args.dps)
            if id(cr) in designs:
                d = designs[id(cr)]
                obj["designed"] = [{"name": n, "base": str(base[n]),
                                    "value": mpmath.nstr(v, args.dps, strip_zeros=False)}
                                   for n, v in d.items()]
                obj["EI"] = mpmath.nstr(d["EI"], args.dps, strip_zeros=False)
                obj["mass"] = mpmath.nstr(d["m0"], args.dps, strip_zeros=False)
            if id(cr) in sens:
                obj["sensitivity"] = sens[id(cr)].to_dict()
            roots.append(obj)
        out = {
            "parameter": str(full.param), "dof": args.dof, "model": s.name,
            "elements": [], "property": "appendant (beta M_A, beta K_A)",
            "appendant": {"kind": "beam", "ends": [list(p) for p in (b.host_dofs[:2], b.host_dofs[2:])],
                          "length": str(b.value("L")), "n_elements": args.n_elements,
                          "EI": str(base["EI"]), "mass": str(base["m0"]), "mass_model": args.mass_model},
            "omega": str(w), "rotor_speed": str(Omega), "dps": args.dps,
            **polynomial_json(a, args.dps), "roots": roots,
        }
        print(json.dumps(out, indent=2))
    else:
        print(f"Method 3 on {s.name}, w = {w} rad/s")
        print(f"  {Design(b).describe()}: L = {b.value('L')} ft, {args.n_elements} elements, "
              f"EI = {base['EI']}, m0 = {base['m0']}, {args.mass_model} mass; DOF {args.dof} "
              f"({full.labels[args.dof - 1]})")
        print(f"  rank(H_BB) = {full.rank}  (degree of Delta = {full.degree}; |B| = {full.formal_degree})")
        if dr.identically_zero:
            print(f"  x_{args.dof} is identically zero: DOF {args.dof} is antiresonant for every beta")
            return 0
        print(f"  numerator degree {dr.g.degree()}, after cancelling a common factor of degree "
              f"{dr.cancelled.degree()} with Delta: {dr.numerator.degree()} / {dr.denominator.degree()}")
        print(f"  roots of g_{args.dof} ({args.dps} digits):")
        dig = min(args.dps, 12)
        print_roots(a, "beta", "beta > 0", "coupled", args.dps, sens, lambda cr: [
            f"        EI = {mpmath.nstr(designs[id(cr)]['EI'], dig)} lb ft^2, "
            f"m0 = {mpmath.nstr(designs[id(cr)]['m0'], dig)} slug/ft"] if id(cr) in designs else [])
    if not a.realizable and not dr.identically_zero:
        raise NoSolutionError(f"DOF {args.dof} has no realizable antiresonance (beta > 0) for {b.name}")
    return 0

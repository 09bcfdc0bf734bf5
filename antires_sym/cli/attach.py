"""``antires attach``."""

import json

import mpmath

from .. import appendant
from ..errors import InputError
from ._common import (
    beam_arg,
    beam_options,
    common_options,
    dec,
    dof_number,
    plot_option,
    setup,
    shown_dofs,
    split_fields,
    write_plot,
)


def add_parser(subparsers):
    pt = subparsers.add_parser(
        "attach", help="Method 2: attach appendants; original and modified response, percent reduction",
        description="Method 2 (paper Eqs. 19-35): couple appendants (a beam, absorbers, springs, "
                    "point masses) to the built-in 44-DOF helicopter model; print the original and "
                    "modified response and 100 (1 - |x_mod|/|x_orig|) per DOF (paper Fig. 5).")
    beam_options(pt, required=False)
    pt.add_argument("--absorber", action="append", default=[], metavar="DOF:K:M",
                    help="a spring-mass absorber (stiffness K, mass M) on host DOF; repeatable")
    pt.add_argument("--spring", action="append", default=[], metavar="DOF[,DOF2]:K",
                    help="a spring K from host DOF to ground, or between two host DOF; repeatable")
    pt.add_argument("--point-mass", action="append", default=[], metavar="DOF:M",
                    help="a point mass M on host DOF; repeatable")
    pt.add_argument("--dofs", type=int, nargs="+", default=None, metavar="D",
                    help="DOF reported (default the fuselage DOF 23-44)")
    pt.add_argument("--frequencies", action="store_true",
                    help="also print the natural frequencies of the coupled structure and of the host")
    plot_option(pt, "original and modified response per DOF, and the percent reduction (paper Fig. 5)")
    common_options(pt)
    pt.set_defaults(run=run)


def run(args):
    from ..design import reduction
    from ..impedance import Receptance

    w, Omega, s = setup(args)
    apps = [beam_arg(s, args)] if args.beam else []
    for text in args.absorber:
        d, k, m = split_fields(text, "--absorber", 3)
        apps.append(appendant.absorber(dof_number(d, "--absorber"), k, m))
    for text in args.spring:
        ds, k = split_fields(text, "--spring", 2)
        ds = [dof_number(d, "--spring") for d in ds.split(",")]
        if len(ds) > 2:
            raise InputError(f"--spring {text!r}: one or two host DOF")
        apps.append(appendant.spring(ds[0], k, ds[1] if len(ds) == 2 else None))
    for text in args.point_mass:
        d, m = split_fields(text, "--point-mass", 2)
        apps.append(appendant.point_mass(dof_number(d, "--point-mass"), m))
    if not apps:
        raise InputError("nothing to attach: give --beam, --absorber, --spring or --point-mass")
    dofs = tuple(args.dofs) if args.dofs else shown_dofs(args, s)  # every DOF of a --model
    for d in dofs:
        s.dof_index(d)
    r = appendant.couple(Receptance(s, w), apps)
    rep = reduction(r.x0, r.x, dofs, s.labels, dps=args.dps)
    write_plot(args, lambda plots: plots.coupled_figure(r, dofs=dofs, labels=s.labels, dps=min(args.dps, 30)))
    freqs = None
    if args.frequencies:
        freqs = (appendant.natural_frequencies(s, apps, dps=args.dps), appendant.natural_frequencies(s, dps=args.dps))

    def num(v):
        return dec(v) if isinstance(v, type(r.w)) else str(v)

    if args.json:
        out = {
            "model": s.name, "omega": str(w), "rotor_speed": str(Omega), "dps": args.dps,
            "appendants": [{"name": a.name, "boundary": list(a.host_dofs), "interior": len(a.interior),
                            "properties": {k: str(v) for k, v in a.properties}} for a in r.appendants],
            "boundary": list(r.boundary),
            "characteristic_det_I_plus_RH": num(r.characteristic()) if _all_invertible(r, w) else None,
            "dofs": [{"dof": x.dof, "label": x.label, "original": num(x.original), "modified": num(x.modified),
                      "original_exact": str(x.original), "modified_exact": str(x.modified),
                      "percent_reduction": None if x.percent is None else
                      dec(x.percent, 6) if isinstance(x.percent, type(r.w)) else mpmath.nstr(x.percent, 6),
                      "status": x.status, "increased": x.increased} for x in rep],
        }
        if freqs:
            out["natural_frequencies"] = {
                name: [{"omega": mpmath.nstr(f.omega, args.dps), "hz": mpmath.nstr(f.hz, args.dps),
                        "multiplicity": f.multiplicity} for f in fs]
                for name, fs in (("coupled", freqs[0]), ("host", freqs[1]))}
        print(json.dumps(out, indent=2))
        return 0
    print(f"Method 2 on {s.name}, w = {w} rad/s")
    for a in r.appendants:
        props = ", ".join(f"{k} = {v}" for k, v in a.properties)
        print(f"  {a.name}: boundary DOF {', '.join(map(str, a.host_dofs))}; {len(a.interior)} interior DOF; {props}")
    print(f"  boundary B = {', '.join(map(str, r.boundary))}; the host was solved once (R f and {len(r.boundary)} "
          "receptance columns)")
    print(f"  {'DOF':>4}  {'label':<22} {'original':>14} {'modified':>14} {'reduction':>10}")
    for x in rep:
        pct = "both zero" if x.status == "both zero" else "from zero" if x.percent is None \
            else f"{float(x.percent):.1f} %"
        flag = "  <- increased" if x.increased else ""
        print(f"  {x.dof:>4}  {x.label:<22} {float(x.original):>14.6g} {float(x.modified):>14.6g} {pct:>10}{flag}")
    if freqs:
        print("  natural frequencies, coupled (host), rad/s and Hz:")
        for i in range(max(len(freqs[0]), len(freqs[1]))):
            c = freqs[0][i] if i < len(freqs[0]) else None
            h = freqs[1][i] if i < len(freqs[1]) else None
            def fmt(f):
                return "" if f is None else f"{mpmath.nstr(f.omega, 8):>14} {mpmath.nstr(f.hz, 8):>12}" + \
                    (f" (x{f.multiplicity})" if f.multiplicity > 1 else "")
            print(f"    {fmt(c):<34} ({fmt(h).strip()})")
    return 0


def _all_invertible(r, w):
    return all(a.partition(w)[0].shape[0] == 0 or a.partition(w)[0].det() != 0 for a in r.appendants)

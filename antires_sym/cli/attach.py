"""``antires attach``."""

import json

import mpmath

from .. import appendant
from ..errors import InputError, NotSupportedError
from ..impedance import SOLVERS
from ._common import (
    announce_engine,
    appendant_options,
    appendants_arg,
    common_options,
    dec,
    dof_arg,
    dof_json,
    engine_option,
    frf_json,
    frf_options,
    json_rotor_speed,
    measured,
    plot_option,
    setup_host,
    shown_dofs,
    write_plot,
)


def add_parser(subparsers):
    pt = subparsers.add_parser(
        "attach", help="Method 2: attach appendants; original and modified response, percent reduction",
        description="Method 2 (paper Eqs. 19-35): couple appendants (a beam, absorbers, springs, "
                    "point masses) to the built-in 44-DOF helicopter model, a --model file or measured "
                    "FRFs (--frf); print the original and modified response and 100 (1 - |x_mod|/|x_orig|) "
                    "per DOF (paper Fig. 5).")
    appendant_options(pt)
    pt.add_argument("--dofs", nargs="+", default=None, metavar="D",
                    help="DOF reported, numbers or labels (default the fuselage DOF 23-44; every DOF of a "
                         "--model or --frf host)")
    pt.add_argument("--frequencies", action="store_true",
                    help="also print the natural frequencies of the coupled structure and of the host (a model)")
    plot_option(pt, "original and modified response per DOF, and the percent reduction (paper Fig. 5)")
    common_options(pt)
    frf_options(pt)
    engine_option(pt, SOLVERS)
    pt.set_defaults(run=run)


def run(args):
    from ..design import reduction

    w, Omega, s, host = setup_host(args)
    if not measured(host):
        announce_engine(args, s, host.engine)
    apps = appendants_arg(s, args)
    if not apps:
        raise InputError("nothing to attach: give --beam, --absorber, --spring or --point-mass")
    # every DOF of a --model or --frf host by default
    dofs = tuple(dof_arg(s, d, "--dofs") for d in args.dofs) if args.dofs else shown_dofs(args, s)
    r = appendant.couple(host, apps)
    rep = reduction(r.x0, r.x, dofs, s.labels, dps=args.dps)
    write_plot(args, lambda plots: plots.coupled_figure(r, dofs=dofs, labels=s.labels, dps=min(args.dps, 30)))
    freqs = None
    if args.frequencies:
        if measured(host):
            raise NotSupportedError("--frequencies needs a model: measured FRFs give the response at the measured "
                                    "lines, not the coupled structure's natural frequencies")
        freqs = (appendant.natural_frequencies(s, apps, dps=args.dps), appendant.natural_frequencies(s, dps=args.dps))
    data_sens = {}
    if measured(host):
        from ..measured import data_sensitivity

        data_sens = {x.dof: data_sensitivity(host, apps, x.dof, dps=min(args.dps, 15)) for x in rep}

    def num(v):
        return dec(v) if isinstance(v, type(r.w)) else str(v)

    if args.json:
        out = {
            "model": s.name, "omega": str(w), "rotor_speed": json_rotor_speed(Omega), "dps": args.dps,
            **({"frf": frf_json(host)} if measured(host) else {}),
            "appendants": [{"name": a.name, "boundary": list(a.host_dofs), "interior": len(a.interior),
                            "properties": {k: str(v) for k, v in a.properties}} for a in r.appendants],
            "boundary": list(r.boundary),
            "characteristic_det_I_plus_RH": num(r.characteristic()) if _all_invertible(r, w) else None,
            "dofs": [{"dof": x.dof, "label": x.label, **dof_json(s, host, x.dof), "original": num(x.original),
                      "modified": num(x.modified), "original_exact": str(x.original),
                      "modified_exact": str(x.modified),
                      "percent_reduction": None if x.percent is None else
                      dec(x.percent, 6) if isinstance(x.percent, type(r.w)) else mpmath.nstr(x.percent, 6),
                      "status": x.status, "increased": x.increased,
                      **({"note": _zero_note(x, w)} if x.percent is None else {}),
                      **({"data_sensitivity": data_sens[x.dof].to_dict()} if x.dof in data_sens else {})}
                     for x in rep],
        }
        if freqs:
            out["natural_frequencies"] = {
                name: [{"omega": mpmath.nstr(f.omega, args.dps), "hz": mpmath.nstr(f.hz, args.dps),
                        "multiplicity": f.multiplicity} for f in fs]
                for name, fs in (("coupled", freqs[0]), ("host", freqs[1]))}
        print(json.dumps(out, indent=2))
        return 0
    def name(d):
        return s.labels[d - 1] if measured(host) else str(d)

    print(f"Method 2 on {s.name}, w = {w} rad/s")
    if measured(host):
        print(f"  {host.summary()}")
    for a in r.appendants:
        props = ", ".join(f"{k} = {v}" for k, v in a.properties)
        print(f"  {a.name}: boundary DOF {', '.join(name(d) for d in a.host_dofs)}; {len(a.interior)} interior DOF; "
              f"{props}")
    what = "read from the measured entries" if measured(host) else "the host was solved once"
    print(f"  boundary B = {', '.join(name(d) for d in r.boundary)}; {what} (R f and {len(r.boundary)} "
          "receptance columns)")
    print(f"  {'DOF':>4}  {'label':<22} {'original':>14} {'modified':>14} {'reduction':>10}"
          + ("  data sensitivity (relative)" if data_sens else ""))
    for x in rep:
        pct = "both zero" if x.status == "both zero" else "from zero" if x.percent is None \
            else _percent(x.percent)
        flag = "  <- increased" if x.increased else ""
        ds = data_sens.get(x.dof)
        cond = "" if ds is None else f"  {mpmath.nstr(ds.relative, 3) if ds.relative is not None else 'x = 0':>8}"
        n = dof_json(s, host, x.dof)["dof"]
        print(f"  {n:>4}  {x.label:<22} {_show(x.original):>14} {_show(x.modified):>14} {pct:>10}{cond}{flag}")
    for x in rep:
        if x.percent is None:
            print(f"  {_zero_note(x, w)}")
    if data_sens:
        print("  data sensitivity: a relative error eps in the measured entries moves x by up to (this) x eps, "
              "to first order")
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


def _zero_note(x, w):
    """The words for an exactly zero unmodified response (no percentage of it is defined)."""
    after = "stays exactly zero" if x.status == "both zero" else "is not"
    return (f"DOF {x.dof}: the unmodified response is exactly zero at w = {w}; percent reduction undefined "
            f"(the modified response {after})")


def _show(v):
    """A response value for the table: real, or complex as its modulus with the phase in degrees."""
    try:
        return f"{float(v):.6g}"
    except TypeError:
        if v.x == 0 and v.y == 0:
            return "0"  # exactly zero: no phase
        z = complex(float(v.x), float(v.y))
        return f"{abs(z):.4g}<{float(mpmath.degrees(mpmath.arg(z))):.0f}d"


def _percent(p):
    """A percentage to 0.1, never "-0.0": a change that rounds to zero is shown to 2 significant digits."""
    v = float(p)
    text = f"{v:.1f}"
    if float(text) == 0:
        text = "0.0" if v == 0 else f"{v:.2g}"
    return f"{text} %"


def _all_invertible(r, w):
    return all(a.partition(w)[0].shape[0] == 0 or a.partition(w)[0].det() != 0 for a in r.appendants)

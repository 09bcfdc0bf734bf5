"""``antires attach``."""


import mpmath

from ..errors import InputError, NotSupportedError
from ..impedance import SOLVERS
from ..methods import appendant
from ._common import (
    announce_engine,
    appendant_options,
    appendants_arg,
    common_options,
    dof_json,
    emit,
    engine_option,
    frf_json,
    frf_options,
    json_rotor_speed,
    measured,
    num,
    numbers_in,
    plot_option,
    setup_host,
    shown_dofs,
    with_unit,
    wrap_items,
    write_plot,
)
from ._grammar import add_dofs, examples, resolve_dofs
from .beta import properties_json


def add_parser(subparsers):
    pt = subparsers.add_parser(
        "attach", help="Method 2: attach appendants; original and modified response, percent reduction",
        description="Method 2 (paper Eqs. 19-35): couple appendants (a beam, absorbers, springs, "
                    "point masses) to the built-in 44-DOF helicopter model, a --model file or measured "
                    "FRFs (--frf); print the original and modified response and 100 (1 - |x_mod|/|x_orig|) "
                    "per DOF (paper Fig. 5).",
        epilog=examples("antires attach --beam 29,30:37,38 --EI 3e7 --mass 1 --dofs 23-44",
                        "antires attach --absorber 33:3600:1 --dofs 31,33 --frequencies",
                        "antires attach --model examples/cantilever.toml --point-mass 7:2 --json"))
    appendant_options(pt)
    add_dofs(pt, help="DOF reported: numbers or labels, 31,33 or 31 33, ranges 23-44 (default the fuselage "
                      "DOF 23-44; every DOF of a --model or --frf host)")
    pt.add_argument("--frequencies", action="store_true",
                    help="also print the natural frequencies of the coupled structure and of the host (a model)")
    plot_option(pt, "original and modified response per DOF, and the percent reduction (paper Fig. 5)")
    common_options(pt, dps_what="of the responses and natural frequencies")
    frf_options(pt)
    engine_option(pt, SOLVERS)
    pt.set_defaults(run=run)


def run(args):
    from ..methods.design import reduction

    w, Omega, s, host = setup_host(args)
    if not measured(host):
        announce_engine(args, s, host.engine)
    apps = appendants_arg(s, args)
    if not apps:
        raise InputError("nothing to attach: give --beam, --absorber, --spring or --point-mass")
    # every DOF of a --model or --frf host by default
    dofs = resolve_dofs(s, args.dofs, "--dofs") if args.dofs else shown_dofs(args, s)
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
        from ..hosts.measured import data_sensitivity

        data_sens = {x.dof: data_sensitivity(host, apps, x.dof, dps=min(args.dps, 15)) for x in rep}

    if args.json:
        out = {
            "model": s.name, "omega": num(w), "rotor_speed": json_rotor_speed(Omega), "dps": args.dps,
            **({"frf": frf_json(host)} if measured(host) else {}),
            "appendants": [{"name": a.name, "boundary": list(a.host_dofs), "interior": len(a.interior),
                            "properties": properties_json(a)} for a in r.appendants],
            "boundary": list(r.boundary),
            "characteristic_det_I_plus_RH": num(r.characteristic(), args.dps) if _all_invertible(r, w) else None,
            "dofs": [{"dof": x.dof, "label": x.label, **dof_json(s, host, x.dof),
                      "original": num(x.original, args.dps), "modified": num(x.modified, args.dps),
                      "percent_reduction": num(x.percent, 6),
                      "status": x.status, "increased": x.increased,
                      **({"note": _zero_note(x, w)} if x.percent is None else {}),
                      **({"data_sensitivity": numbers_in(data_sens[x.dof].to_dict())} if x.dof in data_sens else {})}
                     for x in rep],
        }
        if freqs:
            out["natural_frequencies"] = {
                name: [{"omega": num(f.omega, args.dps), "hz": num(f.hz, args.dps),
                        "multiplicity": f.multiplicity} for f in fs]
                for name, fs in (("coupled", freqs[0]), ("host", freqs[1]))}
        emit(out, s)
        return 0

    def name(d):
        return s.labels[d - 1] if measured(host) else str(d)

    print(f"Method 2 on {s.name}, w = {w} rad/s")
    if measured(host):
        print(f"  {host.summary()}")
    for a in r.appendants:
        props = [f"{k} = {with_unit(s, k, v)}" for k, v in a.properties]
        print(wrap_items(f"  {a.name}: ", [f"boundary DOF {', '.join(name(d) for d in a.host_dofs)}",
                                            f"{len(a.interior)} interior DOF", *props], indent="    "))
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
        print("  natural frequencies, ascending (the coupled structure beside the host alone):")
        print(f"    {'#':>3}  {'coupled (rad/s)':>16} {'coupled (Hz)':>14}  {'host (rad/s)':>16} {'host (Hz)':>14}")

        def cells(f):
            if f is None:
                return f"{'':>16} {'':>14}"
            m = f" x{f.multiplicity}" if f.multiplicity > 1 else ""
            return f"{mpmath.nstr(f.omega, 8) + m:>16} {mpmath.nstr(f.hz, 8):>14}"
        for i in range(max(len(freqs[0]), len(freqs[1]))):
            c = freqs[0][i] if i < len(freqs[0]) else None
            h = freqs[1][i] if i < len(freqs[1]) else None
            print(f"    {i + 1:>3}  {cells(c)}  {cells(h)}".rstrip())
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

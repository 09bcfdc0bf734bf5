"""``antires beta``."""


import mpmath

from ..errors import InputError, NoSolutionError
from ..impedance import SOLVERS
from ._common import (
    announce_engine,
    appendant_options,
    appendants_arg,
    common_options,
    designed_unit,
    dof_json,
    dof_text,
    emit,
    engine_option,
    frf_json,
    frf_options,
    json_rotor_speed,
    measured,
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
    setup_host,
    shown_dofs,
    with_unit,
    wrap_items,
    write_plot,
)
from ._common import num as jnum  # the damped branch has its own text helper num
from ._grammar import add_dof, examples

SCALED = ("EI", "m0", "k", "m", "c")
"""The defining values that beta scales (their units are the model's: :func:`._common.designed_unit`)."""

KINDS = {"beam": "beam", "absorber": "absorber", "spring": "spring", "point mass": "point-mass"}


def add_parser(subparsers):
    pb = subparsers.add_parser(
        "beta", help="Method 3: scale an appendant (beam, absorber, spring, point mass) by beta for an antiresonance",
        description="Method 3 (paper Eqs. 36-40): one appendant -- a uniform beam rigidly attached between two "
                    "host nodes (--beam), a spring-mass absorber (--absorber), a spring (--spring) or a point "
                    "mass (--point-mass) -- scaled as a whole by beta (beta M_A, beta K_A); the beta > 0 that make "
                    "DOF k antiresonant, on the built-in 44-DOF helicopter model, a --model file or measured "
                    "FRFs (--frf).",
        epilog=examples("antires beta --beam 29,30:37,38 --EI 3e7 --mass 1 --dof 33",
                        "antires beta --absorber 37:4000:1 --dof 33 --dps 12",
                        "antires beta --model examples/cantilever.toml --absorber 3:2e4:10 --dof 7 --omega 30"))
    appendant_options(pb)
    add_dof(pb, help="DOF to make antiresonant: a host DOF (1-based, as in the paper, or a label such as "
                         "1001:3), or an interior DOF of the appendant, numbered after the host's: N + 1, N + 2, "
                         "... in the appendant's interior order (45, 46, ... for a beam on the helicopter: the "
                         "w and theta of the beam's first interior node, ...), or by the label the output "
                         "prints for it ('beam 29,30:37,38: beam node 1 w' is 45: the beam's nodes are 0 at "
                         "its first end to n at its second)")
    plot_option(pb, "|x_k| against beta, and the response per DOF at the design")
    common_options(pb)
    frf_options(pb)
    engine_option(pb, SOLVERS)
    pb.set_defaults(run=run)


def designed_appendant(s, args):
    """The one appendant of --beam, --absorber, --spring or --point-mass that beta scales."""
    apps = appendants_arg(s, args)
    if len(apps) != 1:
        raise InputError(f"beta scales one appendant: give exactly one of --beam, --absorber, --spring or "
                         f"--point-mass (got {len(apps)})")
    return apps[0]


def design_dof(s, a, text, what="--dof"):
    """A host DOF (number or label) or an interior DOF of appendant ``a`` (N + 1, ..., or its label)."""
    from ..errors import UnknownDOFError

    interior = [f"{a.name}: {a.labels[k - 1]}" for k in a.interior]
    t = str(text).strip()
    if t in interior:
        return s.N + 1 + interior.index(t)
    if t.isdigit() and s.N < int(t) <= s.N + len(interior):
        return int(t)
    try:
        return s.dof_number(t)
    except UnknownDOFError as exc:
        raise UnknownDOFError(f"{what}: {exc}; the interior DOF of {a.name} are {s.N + 1}.."
                              f"{s.N + len(interior)}" if interior else f"{what}: {exc}") from None


def kind(a):
    return next(v for k, v in KINDS.items() if a.name.startswith(k))


def properties_json(a):
    """An appendant's defining values: numbers (exact), counts as integers, names as text."""
    return {k: v if isinstance(v, (str, int)) else num(v) for k, v in a.properties}


def appendant_json(s, a, args):
    """The designed appendant in --json: its kind, where it is attached, its base values (each once)."""
    host = [s.labels[h - 1] if ":" in s.labels[h - 1] else h for h in a.host_dofs]
    out = {"kind": kind(a), "name": a.name, "boundary": host, "properties": properties_json(a)}
    if out["kind"] == "beam":
        out["ends"] = [host[:2], host[2:]]
    return out


DESIGN_SHARE = 0.45
"""The design's share of ``beta``'s exact work on a long appendant (the sensitivities are the rest)."""


def method3_estimate(appendant, w, *, sensitivities=True):
    """The :class:`~antires_sym.work.Estimate` of Method 3 with ``appendant`` at w (and its sensitivities).

    None for a short appendant (interior below
    :data:`~antires_sym.engines.banded.BANDED_MIN_N` DOF: a fraction of a second).
    Above, the exact solve of the interior, Y_II^-1 Y_IB, sets the cost:
    measured on the helicopter with beams of 100..300 elements, the design
    takes 1.3x the solve's estimate and the sensitivities 1.6x more (both
    plus a fraction of a second), so that ``antires beta`` with a
    300-element beam (about 7 s) says so before it starts, and
    ``--max-seconds`` refuses it before any solve.
    """
    from .. import work
    from ..engines import banded

    if len(appendant.interior) < banded.BANDED_MIN_N:
        return None
    YII, YIB, _, _ = appendant.partition(w)
    solve = banded.estimate(YII, YIB.shape[1])
    factor, extra = (2.9, 0.4) if sensitivities else (1.3, 0.15)
    what = "Method 3 and the sensitivities" if sensitivities else "Method 3"
    return work.Estimate(f"{what} with {appendant.name} (interior N = {YII.shape[0]})",
                         factor * solve.seconds + extra, solve.megabytes,
                         f"the interior's exact solve: {solve.method}, about {solve.seconds:.2g} s")


def run(args):
    from ..methods.design import Design, design_appendant

    w, Omega, s, host = setup_host(args)
    b = designed_appendant(s, args)
    dof = design_dof(s, b, args.dof)
    if not measured(host):
        announce_engine(args, s, host.engine)
    if s.damped:  # complex receptances: a damped model, or measured FRFs
        return _run_beta_damped(args, s, host, b, dof, w, Omega)
    from .. import work

    est = None if measured(host) else method3_estimate(b, w, sensitivities=dof <= s.N)
    with work.start(est or work.Estimate("Method 3", 0.0, 0.0)) as progress:
        a = design_appendant(s, b, dof, w, dps=args.dps, receptance=host)
        progress.update(DESIGN_SHARE if dof <= s.N else 1.0)
        if a.tuned is not None:  # beta cannot retune: x_k does not depend on beta
            return _tuned(args, s, host, b, dof, w, Omega, a.tuned)
        dr, full = a.response, a.full
        sens, data_sens = {}, {}
        if not dr.identically_zero and measured(host):
            from ..hosts.measured import data_sensitivity

            if dof <= s.N:
                data_sens = {id(cr): data_sensitivity(host, [b], dof, beta=cr.root.value, dps=min(args.dps, 15))
                             for cr in a.realizable if cr.root.multiplicity == 1}
        elif not dr.identically_zero and dof <= s.N:
            sens = sensitivities(s, Design(b), w, dof, a, Omega, args.dps)
    write_plot(args, lambda plots: plots.design_figure(a, dofs=shown_dofs(args, s), dps=min(args.dps, 30)))
    designs = {id(r): dict((name, v) for name, _, v in d) for r, d in a.designs}
    base = dict(b.scaled_values())
    if args.json:
        roots = []
        for cr in a.roots:
            obj = root_json(cr, args.dps)
            if id(cr) in designs:
                d = designs[id(cr)]
                obj["designed"] = [{"name": n, "base": num(base[n], args.dps), "value": num(v, args.dps),
                                    "unit": designed_unit(s, n)} for n, v in d.items()]
            if id(cr) in sens:
                obj["sensitivity"] = numbers_in(sens[id(cr)].to_dict())
            if id(cr) in data_sens:
                obj["data_sensitivity"] = numbers_in(data_sens[id(cr)].to_dict())
            roots.append(obj)
        out = {
            "parameter": str(full.param), "dof": dof_json(s, host, dof)["dof"], "label": full.labels[dof - 1],
            "model": s.name, "appendant": appendant_json(s, b, args),
            "omega": num(w), "rotor_speed": json_rotor_speed(Omega), "dps": args.dps, "engine": full.engine,
            **({"frf": frf_json(host)} if measured(host) and dof <= s.N else {}),
            **polynomial_json(a, args.dps), "roots": roots,
        }
        emit(out, s)
    else:
        print(f"Method 3 on {s.name}, w = {w} rad/s")
        if measured(host):
            print(f"  {host.summary()}")
        vals = ", ".join(f"{k} = {with_unit(s, k, v)}" for k, v in b.properties if k in SCALED or k == "L")
        extra = f", {args.n_elements} elements, {args.mass_model} mass" if kind(b) == "beam" else ""
        items = vals.split(", ") + (extra.lstrip(", ").split(", ") if extra else [])
        items[-1] += f"; {dof_text(full, dof, args.dof)}"
        print(wrap_items(f"  {Design(b).describe()}: ", items, indent="    "))
        print(f"  rank(H_BB) = {full.rank}  (degree of Delta = {full.degree}; |B| = {full.formal_degree})")
        if dr.identically_zero:
            print(f"  x_{args.dof} is identically zero: DOF {args.dof} is antiresonant for every beta")
            return 0
        print(f"  numerator degree {dr.g.degree()}, after cancelling a common factor of degree "
              f"{dr.cancelled.degree()} with Delta: {dr.numerator.degree()} / {dr.denominator.degree()}")
        print(f"  roots of g_{args.dof} ({args.dps} digits):")
        dig = min(args.dps, 12)

        def lines(cr):
            if id(cr) not in designs:
                return []
            out = ["        " + ", ".join(f"{n} = {with_unit(s, n, number_text(v, dig))}"
                                          for n, v in designs[id(cr)].items())]
            if id(cr) in data_sens:
                out.append(f"        data: {data_sens[id(cr)].text()}")
            return out

        print_roots(a, "beta", "beta > 0", "coupled", args.dps, sens, lines, dof=args.dof)
    if not a.realizable and not dr.identically_zero:
        raise NoSolutionError(f"DOF {args.dof} has no realizable antiresonance (beta > 0) for {b.name}")
    return 0


def _run_beta_damped(args, s, host, b, dof, w, Omega):
    """Method 3 on a damped host (complex receptances): the beta of least abs(x_k), decided exactly."""
    from ..methods.damped import identically_zero, minimize_amplitude
    from ..methods.design import Design

    design = Design(b)
    resp = design.response(s, w, receptance=host)
    if identically_zero(resp, dof):
        return print_identically_zero(args, s, w, dof, "beta")
    try:
        d = minimize_amplitude(resp, dof, p0=0, dps=args.dps, w=w)
    except NoSolutionError as exc:
        d, why = None, str(exc)
    dig = min(args.dps, 12)

    def num(x):
        return None if x is None else mpmath.nstr(x, dig)

    values = [] if d is None else design.designed_values(d.root.value, args.dps)
    if args.json:
        out = {"parameter": "beta", "dof": dof_json(s, host, dof)["dof"], "label": s.labels[dof - 1]
               if dof <= s.N else None, "model": s.name,
               "appendant": appendant_json(s, b, args), "omega": jnum(w), "rotor_speed": json_rotor_speed(Omega),
               "dps": args.dps,
               **({"frf": frf_json(host)} if measured(host) and dof <= s.N else {}),
               "damped": None if d is None else {
                   "value": root_value(d.root, args.dps), "radius": jnum(d.root.radius, 3),
                   "amplitude": jnum(d.amplitude, dig), "original_amplitude": jnum(d.original, dig),
                   "reduction_percent": jnum(d.reduction, dig), "original_zero": d.original_zero,
                   "note": d.note(), "exact_zero": d.exact_zero,
                   "global_minimum": d.global_minimum, "boundary": {k: jnum(v, dig) for k, v in d.boundary},
                   "designed": [{"name": n, "base": jnum(base, args.dps), "value": jnum(v, args.dps),
                                 "unit": designed_unit(s, n)} for n, base, v in values],
                   "local_minima": [{"value": root_value(r, dig), "amplitude": jnum(v, dig)}
                                    for r, v in d.candidates]}}
        emit(out, s)
    else:
        print(f"Method 3 on {s.name}, w = {w} rad/s (damped: complex receptances)")
        if measured(host):
            print(f"  {host.summary()}")
        print(f"  {design.describe()}; DOF {args.dof}")
        print("  damped: the realizable beta that minimizes abs(x_k) (exact: roots of P'Q - PQ'; "
              "a real beta cannot in general zero a complex x_k)")
        if d is None:
            print(f"    none: {why}")
        else:
            kind = "exact zero (survives the damping)" if d.exact_zero else "least amplitude"
            print(f"    beta = {d.root.text}  {kind}")
            print("        " + ", ".join(f"{n} = {with_unit(s, n, number_text(v, dig))}" for n, _, v in values))
            print(f"    abs(x_{args.dof}) = {num(d.amplitude)} (without the appendant {num(d.original)}): "
                  + ("reduction undefined" if d.reduction is None else f"reduction {mpmath.nstr(d.reduction, 6)} %"))
            if d.original_zero:
                print(f"    {d.note()}")
            if not d.global_minimum:
                print("    (an end of the range has a smaller limit: this is the best local minimum)")
    if d is None:
        raise NoSolutionError(why)
    return 0



def _tuned(args, s, host, b, dof, w, Omega, t):
    """A tuned appendant (interior resonant at w): antiresonant for every beta (exit 0) or for none (exit 1)."""
    text = t.text()
    if args.json:
        emit({"parameter": "beta", "dof": dof_json(s, host, dof)["dof"], "model": s.name,
              "appendant": appendant_json(s, b, args), "omega": num(w),
              "rotor_speed": json_rotor_speed(Omega), "dps": args.dps,
              "identically_zero": t.every_beta, "roots": [],
              "tuned": {"boundary": t.boundary, "every_beta": t.every_beta, "value": num(t.value),
                        "note": text}}, s)
    else:
        print(f"Method 3 on {s.name}, w = {w} rad/s")
        print(f"  {text}")
    if not t.every_beta:
        raise NoSolutionError(f"no beta makes DOF {args.dof} antiresonant: {b.name} is tuned to w = {w} rad/s and "
                              f"fixes x_{args.dof} = {float(t.value):.6g} whatever beta is")
    return 0

"""``antires solve``: several parameters, several targets, every design (antires_sym.multi)."""

import argparse
import copy
import re

import mpmath

from ..errors import InputError
from ._common import (
    appendants_arg,
    common_options,
    dof_arg,
    dof_json,
    dof_text,
    emit,
    frf_json,
    frf_options,
    measured,
    num,
    numbers_in,
    plot_option,
    positive_arg,
    setup_host,
    with_unit,
    wrap_items,
    write_plot,
)
from ._grammar import PROPERTY, RENAMED, add_beam, add_property, examples, int_list

MAX_BEAM_ELEMENTS = 200


class _Group(argparse.Action):
    """Keeps every parameter-group option in one list, in command-line order (the parameter order)."""

    def __call__(self, parser, namespace, values, option_string=None):
        groups = list(getattr(namespace, "groups", None) or [])
        if isinstance(values, list):  # --elements 12 19:mass -> "12,19:mass"
            values = ",".join(values)
        groups.append(("--elements" if option_string == "--group" else option_string, values))
        namespace.groups = groups


def add_parser(subparsers):
    ps = subparsers.add_parser(
        "solve", help="several parameters, several targets: every design, exactly (certified, classified)",
        renamed=RENAMED["solve"],
        epilog=examples("antires solve --elements 12 --elements 19 --dof 31 --dof 27 --dps 12",
                        "antires solve --elements 12,19 --point-mass 27:1 --dof 31",
                        "antires solve --elements 15 --dof 25 --locus 30:50"),
        description="Several parameter groups (one parameter each: --elements with their property "
                    "scaled by 1 + alpha_i, Method 1; --beam/--absorber/--spring/--point-mass an appendant "
                    "scaled by beta_i, Method 3), several targets (--dof K, or --target K@W: DOF K antiresonant at "
                    "w = W rad/s).  Square systems: every solution by exact elimination, each real one "
                    "certified in a Krawczyk box and classified (realizable, non-realizable, spurious); "
                    "more targets than parameters: whether a common solution exists, decided exactly; fewer: "
                    "the realizable design of least cost (--cost).  Every design gets the natural frequencies "
                    "of the modified structure nearest each target and the margin in percent (--band rejects).")
    ps.add_argument("--elements", action=_Group, dest="groups", nargs="+", metavar="E",
                    help="a Method 1 parameter: the elements scaled together by (1 + alpha_i) -- 12,19 or 12 19, "
                         "ranges 11-20 -- their stiffness (default, or --property) or, with a last ':mass' "
                         "(12,19:mass), their mass; repeatable, one per parameter (formerly --group)")
    add_property(ps, help=f"the property of --elements entries without ':stiffness' or ':mass' "
                          f"(default {PROPERTY})")
    ps.add_argument("--beam", action=_Group, dest="groups", metavar="W1,T1:W2,T2",
                    help="a Method 3 parameter: a uniform beam between two host nodes (as in `antires beta`, "
                         "with --EI, --mass, --n-elements, --mass-model) scaled by beta_i; repeatable")
    ps.add_argument("--absorber", action=_Group, dest="groups", metavar="DOF:K:M",
                    help="a Method 3 parameter: a spring-mass absorber scaled by beta_i; repeatable")
    ps.add_argument("--spring", action=_Group, dest="groups", metavar="DOF[,DOF2]:K",
                    help="a Method 3 parameter: a spring (to ground or between two DOF) scaled by beta_i")
    ps.add_argument("--point-mass", action=_Group, dest="groups", metavar="DOF:M",
                    help="a Method 3 parameter: a point mass scaled by beta_i; repeatable")
    add_beam(ps, beam=False, max_elements=MAX_BEAM_ELEMENTS)
    ps.add_argument("--target", "--dof", action="append", default=[], metavar="K[@W]", dest="target",
                    help="DOF K (a number or a label) antiresonant at --omega, or at w = W rad/s (K@W); "
                         "repeatable, one per equation (--dof K is the same option)")
    ps.add_argument("--resonance", action="append", default=[], metavar="W",
                    help="a natural frequency of the modified structure at w = W rad/s (det Z(W; p) = 0), one "
                         "equation beside the --target ones; each design says which mode it puts there; "
                         "repeatable")
    ps.add_argument("--avoid", action="append", default=[], metavar="LO:HI",
                    help="reject designs with a natural frequency in [LO, HI] rad/s (counted exactly, Sturm); "
                         "repeatable")
    ps.add_argument("--cost", default=None, metavar="C1,C2,...|mass",
                    help="fewer targets than parameters: minimize sum c_i p_i^2 with these weights (default all 1), "
                         "or 'mass', the mass added")
    ps.add_argument("--band", default=None, metavar="PCT",
                    help="reject designs with a natural frequency of the modified structure within +/- PCT %% of a "
                         "target frequency ('rejected: resonance within band')")
    ps.add_argument("--locus", default=None, metavar="LO:HI",
                    help="one group and one target: the antiresonance locus p*(w) for w in [WLO, WHI] -- turning "
                         "points (from the discriminant) and the bands with a realizable antiresonance")
    ps.add_argument("--max-solutions", type=positive_arg("--max-solutions", integer=True), default=None,
                    metavar="N", help="work limit: refuse systems whose multi-homogeneous bound exceeds N "
                                      "(default 2000)")
    plot_option(ps, "two parameters: the zero curves in the (p1, p2) plane, the realizable region and the "
                    "solutions or the least-cost point; with --locus, p*(w)")
    common_options(ps)
    frf_options(ps)
    ps.set_defaults(run=run, groups=None)


def groups_arg(s, args):
    """The parameter groups of the command line, in order: Modification or Appendant objects."""
    from ..methods.modification import Modification

    out = []
    for opt, text in args.groups or ():
        if opt == "--elements":
            els, _, prop = text.partition(":")
            prop = prop.strip() or args.property
            if prop not in ("stiffness", "mass"):
                raise InputError(f"--elements {text!r}: the property is 'stiffness' or 'mass', got {prop!r}")
            try:
                elements = int_list(els, "--elements")
            except argparse.ArgumentTypeError as exc:
                raise InputError(f"{exc} (e.g. 12,19 or 12,19:mass)") from None
            for e in elements:
                s.element(e)
            out.append(Modification(elements, prop))
            continue
        one = copy.copy(args)
        one.beam, one.absorber, one.spring, one.point_mass = None, [], [], []
        key = opt.lstrip("-").replace("-", "_")
        setattr(one, key, text if key == "beam" else [text])
        out.extend(appendants_arg(s, one))
    if not out:
        raise InputError("no parameter group: give --elements, --beam, --absorber, --spring or --point-mass "
                         "(one per parameter)")
    return out


def targets_arg(s, args, w):
    from ..multi.targets import Target
    from ..rational import as_rational

    if not args.target:
        if getattr(args, "resonance", None):
            return []
        raise InputError("no target: give --dof K (at --omega) or --target K@W, or --resonance W, one per "
                         "equation")
    out = []
    for text in args.target:
        dof, at, wt = text.partition("@")
        if at and not wt.strip():
            # "31@" is not "31": a frequency was meant and is missing (never --omega silently)
            raise InputError(f"--target {text!r}: no frequency after '@'; write K@W (rad/s), or K alone for "
                             "--omega")
        k = dof_arg(s, dof.strip(), f"--target {text!r}")
        out.append(Target(k, as_rational(wt, f"--target {text!r}", positive=True, bounded=True) if at else w))
    return out


def host_setup(args):
    """(w, Omega, s, hosts, groups, targets): the host of ``solve`` and what is read against it, in one place.

    The host comes from :func:`._common.setup_host` (the model's Receptance at
    --omega, or a host that satisfies the same protocol); ``hosts(v)`` is the
    host at a target frequency v: the same one at its own w, ``host.at(v)``
    for a host that has it (measured data), else a Receptance of ``s`` at v
    with the same solver options.  Groups and targets are read against
    ``s = host.structure``; ``columns`` tells setup_host which host columns
    the groups need (the appendants' boundary DOF), for a host built from
    data.
    """
    from ..impedance import Receptance

    if getattr(args, "frf", None) is not None:
        _frf_only_receptances(args)

    def columns(view):
        return [d for g in groups_arg(view, args) if hasattr(g, "host_dofs") for d in g.host_dofs]

    w, Omega, s, host = setup_host(args, columns=columns)
    groups = groups_arg(s, args)
    targets = targets_arg(s, args, w)

    def hosts(v):
        if v == host.w:
            return host
        if hasattr(host, "at"):
            return host.at(v)
        return Receptance(s, v, max_megabytes=getattr(host, "max_megabytes", None),
                          method=getattr(host, "method", "auto"))
    return w, Omega, s, hosts, groups, targets


def _frf_only_receptances(args):
    """--frf: refuse, by name, what needs more of the host than measured receptances at the lines."""
    if any(opt == "--elements" for opt, _ in args.groups or ()):
        raise InputError("--elements (Method 1) scales elements of a model's element table; measured FRFs (--frf) "
                         "have none: give appendant groups (--beam, --absorber, --spring, --point-mass)")
    if args.locus is not None:
        raise InputError("--locus follows the design over a continuous range of w; measured FRFs (--frf) are "
                         "known at their lines only: give --target K@W at measured lines")
    if getattr(args, "avoid", None):
        raise InputError("--avoid counts the natural frequencies of the modified structure, which need the "
                         "model's M and K; measured FRFs (--frf) have none")
    if args.band is not None:
        raise InputError("--band checks the natural frequencies of the modified structure, which need the "
                         "model's M and K; measured FRFs (--frf) have none")


def run(args):
    from ..multi import Cost, solve
    from ..multi.solve import require_design

    w, Omega, s, hosts, groups, targets = host_setup(args)
    if args.locus is not None:
        return _run_locus(args, s, groups, targets)
    cost = None
    if args.cost is not None:
        cost = "mass" if args.cost.strip() == "mass" else Cost.weighted([c for c in args.cost.split(",")])
    r = solve(hosts, groups, targets, cost=cost, dps=args.dps, band=args.band, max_solutions=args.max_solutions,
              resonances=[_resonance_arg(t) for t in args.resonance], avoid=args.avoid)
    if args.plot:
        if len(r.groups) != 2:
            raise InputError("--plot draws the (p1, p2) plane: it needs exactly two parameter groups")
        write_plot(args, lambda plots: plots.zero_curves(r).figure)
    host = hosts(w)
    data_sens = _data_sensitivities(r, hosts, args.dps) if measured(host) else {}
    if args.json:
        out = numbers_in(r.to_dict())
        out["rotor_speed"] = num(Omega)
        if measured(host):
            out["frf"] = frf_json(host)
            for t, obj in zip(r.targets, out["targets"]):  # the data's DOF number (as --target takes it), and label
                obj.update(dof_json(s, host, t.dof))
            for i, sens in data_sens.items():
                out["solutions"][i]["data_sensitivity"] = [numbers_in(x.to_dict()) for x in sens]
        emit(out, s)
    else:
        _print(r, args.dps, s)
        if measured(host):
            print(f"  {host.summary()}; no spill-over margins (measured FRFs have no M and K)")
            print("  targets: " + ", ".join(f"host DOF {t.dof} = {s.labels[t.dof - 1]} (DOF "
                                            f"{dof_json(s, host, t.dof)['dof']} of the data)" for t in r.targets))
            for i, sens in data_sens.items():
                print(f"  data, design #{i + 1}: a relative error eps in the measured entries used moves "
                      + ", ".join(f"{x.quantity} by up to {mpmath.nstr(x.relative, 3)} eps" for x in sens)
                      + " (relative, first order)")
    require_design(r)
    return 0


def _resonance_arg(text):
    from ..rational import as_rational

    return as_rational(text, f"--resonance {text!r} (rad/s)", positive=True, bounded=True)


def _data_sensitivities(r, hosts, dps):
    """{solution index: [DataSensitivity per parameter]} of the realizable designs of a square system on
    measured data (:func:`antires_sym.hosts.measured.several_data_sensitivity`)."""
    from ..errors import NotSupportedError
    from ..hosts.measured import several_data_sensitivity

    if r.system != "square" or len(r.equations) != len(r.groups) or r.resonances:
        return {}
    out = {}
    for i, sol in enumerate(r.solutions):
        if not sol.realizable:
            continue
        try:
            out[i] = several_data_sensitivity(hosts, [g.change for g in r.groups],
                                              [(t.dof, t.w) for t in r.targets],
                                              [sol.value(j) for j in range(len(r.groups))],
                                              names=r.params, dps=min(dps, 15))
        except NotSupportedError:
            continue  # a multiple solution: no derivative
    return out


def plural(n, word):
    """``1 equation``, ``2 equations``."""
    return f"{n} {word}{'' if n == 1 else 's'}"


def _print(r, dps, model=None):
    print(f"antires solve on {r.model}")
    for g in r.groups:
        print(f"  {g.name}: {g.describe()}")
    print(f"  targets: {'; '.join([_target_text(t, model) for t in r.targets] + [str(t) for t in r.resonances])}")
    if r.avoid:
        print("  avoid: " + ", ".join(f"{lo}..{hi} rad/s" for lo, hi in r.avoid)
              + " (no natural frequency there; counted exactly)")
    kinds = {"square": "square", "under": "under-determined", "over": "over-determined"}
    print(f"  system: {kinds[r.system]} ({plural(len(r.equations), 'equation')}, "
          f"{plural(len(r.groups), 'parameter')}): {plural(r.complex_solutions, 'complex solution')}")
    print(f"    (multi-homogeneous bound {r.bound}, Bezout {r.bezout}), {len(r.solutions)} real")
    if r.system == "over":
        print(f"  common solution: {'yes' if r.common else 'no'} (decided exactly)")
    if r.system == "under" and r.cost is not None:
        print(f"  cost: {r.cost.describe()}; real critical points below")
    if r.solutions:
        w = max(dps + 8, 12)
        head = "  #  " + "".join(f"{n:<{w}}" for n in r.params) + f"{'class':<16}{'radius':<10}margin"
        print(head)
        for i, s in enumerate(r.solutions, start=1):
            mark = " *" if s is r.least_cost else ""
            row = f"  {i:<3}" + "".join(f"{v:<{w}}" for v in s.values) + f"{s.cls:<16}{mpmath.nstr(s.radius, 2):<10}"
            if len(row + _margin_text(s) + mark) <= 100:
                print(f"{row}{_margin_text(s)}{mark}")
            else:  # the margin on its own line: rows stay within 100 columns
                print(f"{row.rstrip()}{mark}")
                print(f"       margin {_margin_text(s)}")
            if s.reason and s.cls != "realizable":
                print(f"       {s.reason}")
            if s.cost is not None and s.realizable:
                print(f"       cost {s.cost.str(10, radius=False)}")
            if s.modes:
                print("       " + "; ".join(f"the {_ordinal(j)} natural frequency at w = {w} rad/s"
                                            for w, j in s.modes))
            if s.in_bands:
                print("       " + "; ".join(f"{n} natural frequenc{'y' if n == 1 else 'ies'} in {lo}..{hi}"
                                            for lo, hi, n in s.in_bands))
            for g, rows in zip(r.groups, s.designed):
                shown = [f"{what} {n} {with_unit(model, n, base)} -> {with_unit(model, n, mpmath.nstr(v, 10))}"
                         for what, n, base, v in rows]
                if shown:
                    print(wrap_items(f"       {g.name}: ", shown, indent="         "))
    if r.system == "under":
        print("  least cost: " + (f"#{r.solutions.index(r.least_cost) + 1}" if r.least_cost is not None
                                  else "none (no realizable critical point outside the band)"))
    for n in r.notes:
        print(f"  note: {n}")


def _target_text(t, s):
    """A target as the user named it: ``DOF 4 (4:3) at w = 1 rad/s`` (its label beside the number)."""
    if s is None:
        return str(t)
    lab = s.labels[t.dof - 1] if t.dof <= len(s.labels) else ""
    given = lab if re.fullmatch(r"\d+:\d+", lab) else None  # a file DOF NODE:COMP, as it is typed
    return f"{dof_text(s, t.dof, given)} at w = {t.w} rad/s"


def _ordinal(j):
    return f"{j}{'th' if 10 <= j % 100 <= 20 else {1: 'st', 2: 'nd', 3: 'rd'}.get(j % 10, 'th')}"


def _margin_text(s):
    if s.margins is None:
        return f"-  {s.reject_reason}" if s.rejected else "-"
    m = s.margins.worst
    near = m.nearest
    where = f" ({near.text} rad/s, w = {m.w})" if near is not None else ""
    text = f"{m.percent_float:.3g} %{where}"
    return f"{text}  {s.reject_reason}" if s.rejected else text


def _run_locus(args, s, groups, targets):
    from ..errors import NoSolutionError
    from ..multi.locus import locus
    from ..rational import as_rational

    if len(groups) != 1 or len(targets) != 1:
        raise InputError("--locus takes one parameter group and one target (its DOF; the frequency varies)")
    lo, _, hi = args.locus.partition(":")
    if not hi:
        raise InputError(f"--locus {args.locus!r}: expected WLO:WHI (rad/s)")
    L = locus(s, groups[0], targets[0].dof, as_rational(lo, "--locus low", positive=True, bounded=True),
              as_rational(hi, "--locus high", positive=True, bounded=True), dps=min(args.dps, 30))
    free = _locus_free(args, s, L)

    def figure(plots):
        ax = plots.locus(L)
        if free:
            from ..plots.poles import mark_free_intervals

            for (lo, hi), f in zip(_bands(args), free):
                mark_free_intervals(ax, f, (L.group.lower, _LOCUS_P_MAX), axis="y",
                                    label=f"no natural frequency in {lo}-{hi} rad/s")
        return ax.figure
    write_plot(args, figure)
    if args.json:
        out = numbers_in(L.to_dict())
        if free:
            out["avoid"] = [{"band": [num(lo), num(hi)], "free": [numbers_in(x.to_dict()) for x in f]}
                            for (lo, hi), f in zip(_bands(args), free)]
        emit({"model": s.name, "locus": out}, s)
    else:
        g = L.group
        print(f"antires solve --locus on {s.name}: DOF {L.dof}, {g.name}: {g.describe()}")
        print(f"  w from {L.w_range[0]} to {L.w_range[1]} rad/s; the curve N(p, lambda = w^2) = 0 has degrees "
              f"{tuple(L.curve.degrees())}")
        print("  turning points (two antiresonances meet and vanish):" if L.turning else "  no turning point")
        for t in L.turning:
            print(f"    w = {t.text} rad/s, {g.name} = {mpmath.nstr(t.p, 10)}"
                  f"{'' if t.realizable else '  (not realizable)'}")
        for (lo, hi), f in zip(_bands(args), free):
            print(f"  band {lo}..{hi} rad/s free of natural frequencies for {g.name} in: "
                  + (", ".join(f"{mpmath.nstr(x.bounds[0], 8)} .. {mpmath.nstr(x.bounds[1], 8)}" for x in f)
                     or "nowhere") + f" (searched {g.lower} < {g.name} < {_LOCUS_P_MAX})")
        print("  bands with a realizable antiresonance:" if L.bands else "  no realizable antiresonance")
        for b in L.bands:
            print(f"    {mpmath.nstr(b.lo, 8)} .. {mpmath.nstr(b.hi, 8)} rad/s: {b.count}")
    if not L.bands:
        raise NoSolutionError(f"no realizable antiresonance of DOF {L.dof} for w in {args.locus}")
    return 0


_LOCUS_P_MAX = 50
"""The parameter range searched for the free intervals of --avoid bands with --locus (the locus plot's own)."""


def _bands(args):
    from ..multi.targets import as_bands

    return as_bands(getattr(args, "avoid", None) or ())


def _locus_free(args, s, L):
    """--locus with --avoid: per band, the parameter intervals that keep it free (antires_sym.multi.poles)."""
    from ..multi.poles import band_free_intervals

    return [band_free_intervals(s, L.group.change, b, (L.group.lower, _LOCUS_P_MAX)) for b in _bands(args)]

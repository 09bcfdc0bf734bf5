"""The ``antires`` console script (also ``python -m antires_sym``).

Exit status: 0 success, 1 no realizable solution, 2 bad input (the message
names the culprit).  ``--json`` prints one JSON object on standard output.
"""

import argparse
import json
import os
import sys

import mpmath

from . import __version__, appendant, fe
from .errors import AntiresError, InputError, NoSolutionError
from .models.helicopter import PAPER_OMEGA, PAPER_W, helicopter
from .modification import Modification, antiresonance
from .rational import as_rational
from .roots import to_flint

__all__ = ["main", "build_parser"]


class _Parser(argparse.ArgumentParser):
    """argparse exits with status 2 on bad usage already; keep its messages."""


def _common(p):
    p.add_argument("--omega", default=str(PAPER_W),
                   help=f"excitation frequency w, rad/s (default {PAPER_W}); decimal text is read exactly")
    p.add_argument("--rotor-speed", default=str(PAPER_OMEGA),
                   help=f"rotor speed Omega, rad/s (default {PAPER_OMEGA})")
    p.add_argument("--dps", type=int, default=30, help="significant digits of the roots (default 30)")
    p.add_argument("--json", action="store_true", help="print one JSON object instead of text")
    _model_options(p)


def _model_options(p):
    p.add_argument("--model", default=None, metavar="FILE",
                   help="a user model instead of the built-in helicopter: .toml (beam chains, springs, masses, "
                        "loads; or [matrices]), .npz (M, K, C, f, D_<n>) or a directory of .mtx files; "
                        "--rotor-speed then does not apply (see antires_sym.io)")
    p.add_argument("--digits", type=int, default=None, metavar="D",
                   help="round the binary floats of .npz/.mtx models to D significant digits before the exact "
                        "conversion (default: each float converted exactly)")
    p.add_argument("--max-megabytes", type=float, default=None, metavar="MB",
                   help="refuse an exact solve of a large model whose result is estimated above MB "
                        "(default: $ANTIRES_MAX_MEGABYTES or 1024)")


def _structure(args, Omega):
    """The structure of a command: the --model file, or the built-in helicopter at Omega.

    For a large model the work expected of the exact solve is reported on
    stderr before it starts, and refused above --max-megabytes.
    """
    if getattr(args, "model", None) is None:
        return helicopter(Omega)
    from . import banded
    from .impedance import impedance
    from .io import load_structure

    s = load_structure(args.model, digits=args.digits)
    if s.N >= banded.BANDED_MIN_N:
        w = as_rational(args.omega, "--omega", positive=True)
        touched = {d for n in (getattr(args, "elements", None) or ()) for d in s.element(n).dofs}
        e = banded.check(impedance(s, w), 1 + (len(touched) or 8), args.max_megabytes,
                         what=f"Z(w) of {s.name} at w={w} rad/s")
        print(f"antires: {s.name}: {e.describe()}", file=sys.stderr)
    return s


def _rotor(s, Omega):
    """(helicopter, Omega) for dp/dOmega on the built-in model; None for a --model file (no rotor)."""
    return (helicopter, Omega) if s.name.startswith("44-DOF helicopter") else None


def build_parser():
    """The argparse parser of ``antires``."""
    parser = _Parser(prog="antires", description="Exact design of antiresonances by structural modification.")
    parser.add_argument("--version", action="version", version=f"antires_sym {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)

    pa = sub.add_parser("alpha", help="Method 1: scale EI or mass of elements by (1 + alpha) for an antiresonance",
                        description="Method 1 (paper Eqs. 7-18) on the built-in 44-DOF helicopter model "
                                    "or a --model file.")
    pa.add_argument("--elements", type=int, nargs="+", required=True, metavar="E",
                    help="element numbers modified together (paper Fig. 1 numbering)")
    pa.add_argument("--dof", type=int, required=True, help="DOF to make antiresonant (1-based, as in the paper)")
    pa.add_argument("--property", choices=("stiffness", "mass"), default="stiffness",
                    help="scale EI (stiffness) or the mass per length (mass); default stiffness")
    _plot_option(pa, "|x_k| against alpha, and the response per DOF at the design")
    _common(pa)
    pa.add_argument("--damping", action="store_true",
                    help="rotor aerodynamic damping on (built-in model): print the realizable alpha of least "
                         "abs(x_k) beside the undamped design; a --model with a C matrix is treated the same way")
    pa.set_defaults(run=_run_alpha)

    pb = sub.add_parser("beta", help="Method 3: scale an attached beam by beta for an antiresonance",
                        description="Method 3 (paper Eqs. 36-40): a uniform beam rigidly attached between two "
                                    "host nodes, scaled by beta (beta EI, beta m0); the beta > 0 that make DOF k "
                                    "antiresonant, on the built-in 44-DOF helicopter model or a --model file.")
    _beam_options(pb, required=True)
    pb.add_argument("--dof", type=int, required=True,
                    help="DOF to make antiresonant (1-based, as in the paper; the beam's interior DOF follow "
                         "the host's: 45, 46, ... for the helicopter)")
    _plot_option(pb, "|x_k| against beta, and the response per DOF at the design")
    _common(pb)
    pb.set_defaults(run=_run_beta)

    pt = sub.add_parser("attach", help="Method 2: attach appendants; original and modified response, percent reduction",
                        description="Method 2 (paper Eqs. 19-35): couple appendants (a beam, absorbers, springs, "
                                    "point masses) to the built-in 44-DOF helicopter model; print the original and "
                                    "modified response and 100 (1 - |x_mod|/|x_orig|) per DOF (paper Fig. 5).")
    _beam_options(pt, required=False)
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
    _plot_option(pt, "original and modified response per DOF, and the percent reduction (paper Fig. 5)")
    _common(pt)
    pt.set_defaults(run=_run_attach)

    pv = sub.add_parser("verify", help="is a claimed root really a root? decided rigorously, with its enclosure",
                        description="Say whether a true root of a polynomial -- given by its exact ascending "
                                    "coefficients (--poly), or g_k of a Method 1 (--elements) or Method 3 (--beam) "
                                    "design -- lies within --tol of the claimed root.  Exit 0 if verified, 1 if "
                                    "not, 2 on bad input.")
    pv.add_argument("--poly", default=None, metavar="C0,C1,...",
                    help="ascending exact coefficients, comma separated (decimal or p/q text, read exactly); "
                         "write --poly=-2,0,1 when the first one is negative")
    pv.add_argument("--elements", type=int, nargs="+", default=None, metavar="E",
                    help="Method 1: element numbers modified together (as for 'alpha')")
    pv.add_argument("--property", choices=("stiffness", "mass"), default="stiffness",
                    help="Method 1: scale EI or the mass per length (default stiffness)")
    _beam_options(pv, required=False)
    pv.add_argument("--dof", type=int, default=None, help="the antiresonant DOF of the design (1-based)")
    pv.add_argument("--root", required=True,
                    help="the claimed root, decimal text read exactly; complex as 're+imj'")
    pv.add_argument("--tol", default=None,
                    help="absolute tolerance (default: half a unit in the last digit of --root)")
    _common(pv)
    pv.set_defaults(run=_run_verify)

    ps = sub.add_parser("sweep", help="the locus alpha*(w) or beta*(w) over frequencies or rotor speeds: "
                                      "table, JSON, plot",
                        description="Sweep the excitation frequency (--omega-range) or the rotor speed "
                                    "(--rotor-speed-range, w = n Omega) and report, at each point, the "
                                    "certified roots of g_k: Method 1 (--elements) or Method 3 (--beam). "
                                    "The host is solved once per point.  Exit 1 if no point has a realizable "
                                    "antiresonance.")
    ps.add_argument("--elements", type=int, nargs="+", default=None, metavar="E",
                    help="Method 1: element numbers modified together")
    ps.add_argument("--property", choices=("stiffness", "mass"), default="stiffness",
                    help="Method 1: scale EI or the mass per length (default stiffness)")
    _beam_options(ps, required=False)
    ps.add_argument("--dof", type=int, required=True, help="DOF to make antiresonant (1-based)")
    rng = ps.add_mutually_exclusive_group(required=True)
    rng.add_argument("--omega-range", nargs=2, metavar=("START", "STOP"),
                     help="excitation frequencies w from START to STOP rad/s (decimal text, exact)")
    rng.add_argument("--rotor-speed-range", nargs=2, metavar=("START", "STOP"),
                     help="rotor speeds Omega from START to STOP rad/s with w = n Omega (built-in model)")
    ps.add_argument("--harmonic", type=int, default=2, help="n of w = n Omega (default 2: the paper's 2/rev)")
    ps.add_argument("--rotor-speed", default=str(PAPER_OMEGA),
                    help=f"rotor speed of a frequency sweep of the built-in model (default {PAPER_OMEGA})")
    ps.add_argument("--points", type=int, default=21, help="sweep points, equally spaced (default 21)")
    ps.add_argument("--dps", type=int, default=15, help="significant digits of the roots (default 15)")
    ps.add_argument("--json", action="store_true", help="print one JSON object instead of the table")
    ps.add_argument("--progress", action=argparse.BooleanOptionalAction, default=None,
                    help="a progress bar on stderr (default: when stderr is a terminal)")
    _plot_option(ps, "the locus: the roots against the swept variable")
    _model_options(ps)
    ps.set_defaults(run=_run_sweep)

    pp = sub.add_parser("paper", help="reproduce the paper's examples: printed value beside computed value",
                        description="The paper's numerical examples, with the printed and the computed values.")
    pp.add_argument("--dps", type=int, default=30, help="working digits (default 30)")
    pp.add_argument("--json", action="store_true", help="print one JSON object instead of text")
    pp.add_argument("--markdown", action="store_true",
                    help="print only the Markdown table (the README's 'Reproducing the paper' block)")
    pp.add_argument("--plots", default=None, metavar="DIR",
                    help="also write the paper's figures as PNG files in DIR (created if needed): fig5.png ... "
                         "fig8.png, the design curves fig6_alpha, fig7_beta, fig8_beta and the frequency "
                         "responses fig6_frf, fig7_frf, fig8_frf")
    pp.set_defaults(run=_run_paper)
    return parser


def _coeffs(poly):
    """Exact ascending coefficients as "p/q" strings."""
    return [str(c) if c.q != 1 else f"{c.p}/1" for c in to_flint(poly).coeffs()] or ["0/1"]


def _print_roots(a, param, bound, which, dps, sens, design_lines):
    """The text table of `alpha`/`beta`: each root with class and radius, its design, its
    sensitivity, then the poles."""
    for cr in a.roots:
        m = f" (multiplicity {cr.root.multiplicity})" if cr.root.multiplicity > 1 else ""
        print(f"    {param} = {cr.text:<{dps + 8}} {cr.cls}{m}  (+/- {mpmath.nstr(cr.root.radius, 2)})")
        for line in design_lines(cr):
            print(line)
        if id(cr) in sens and cr.cls == "antiresonance":
            print(_sensitivity_line(sens[id(cr)], param))
    print(f"  poles (roots of Delta; the {which} structure resonates at w):")
    for p in a.poles:
        print(f"    {param} = {p.text:<{dps + 8}} {bound if p.realizable else 'not realizable'}")


def _polynomial_json(a, dps):
    """The keys `alpha` and `beta` share: degrees, exact coefficients after cancellation, poles."""
    full, dr = a.full, a.response
    return {"rank": full.rank, "formal_degree": full.formal_degree, "degree": full.degree,
            "identically_zero": dr.identically_zero,
            "numerator": _coeffs(dr.numerator), "denominator": _coeffs(dr.denominator),
            "cancelled_factor": _coeffs(dr.cancelled),
            "poles": [_root_json(p, dps) for p in a.poles]}


def _root_json(cr, dps):
    r = cr.root
    value = r.text.replace(" ", "") if not r.is_real else r.text
    out = {"value": value, "class": cr.cls, "realizable": cr.realizable, "real": r.is_real,
           "multiplicity": r.multiplicity, "radius": mpmath.nstr(r.radius, 3),
           "enclosure": _ball(r)}
    if r.interval is not None:  # exact rational isolating interval of a real root
        out["interval"] = [str(r.interval[0]), str(r.interval[1])]
    return out


def _ball(r):
    """The root's Arb ball as text, with enough digits to show its radius (< 10^-dps relative)."""
    return r.enclosure.str(r.dps + 5, radius=True)


def _sensitivities(s, mod, w, dof, a, Omega, dps):
    """{id(classified root): RootSensitivity} for the non-cancelled roots of ``a`` (an Antiresonance)."""
    from .sensitivity import sensitivity

    sens = sensitivity(s, mod, w, dof, dps=min(dps, 15), rotor=_rotor(s, Omega), response=a.full, roots=a.roots)
    return {id(rs.root): rs for rs in sens}


def _sensitivity_line(rs, param):
    """One human line: the derivatives and how fragile the design is."""
    if rs.infinite:
        return "        sensitivity: infinite (a multiple root is not a differentiable function of the data)"
    def short(name):  # "EI1 of element 12" -> "EI1(e12)", "w" -> "w"
        return name.replace(" of element ", "(e").replace(" of ", "(") + (")" if " of " in name else "")

    shown = ", ".join(f"d{param}/d{short(d.name)} = {mpmath.nstr(d.value, 6)}" for d in rs.derivatives)
    worst = max(rs.derivatives, key=lambda d: abs(d.logarithmic))
    what = "1 + alpha" if param == "alpha" else "beta"
    frag = float(abs(worst.logarithmic))
    note = "  FRAGILE" if frag > 10 else ""
    return (f"        sensitivity: {shown}\n        a 1 % change of {worst.name} changes {what} by "
            f"{frag:.3g} %{note}")


def _factor_lines(poly, label):
    """Human summary of the irreducible factors of a polynomial (monic, 6 digits)."""
    if poly.is_zero:
        return [f"  {label} = 0"]
    f = to_flint(poly)
    lc, factors = f.leading_coefficient(), f.factor()[1]  # factor()[0] is the content, not lc
    parts = []
    for q, e in factors:
        qm = q / q.leading_coefficient()
        terms = " ".join(f"{'+' if c >= 0 else '-'} {mpmath.nstr(abs(mpmath.mpf(int(c.p)) / int(c.q)), 6)}"
                         f"{'' if i == 0 else ' a' if i == 1 else f' a^{i}'}"
                         for i, c in enumerate(qm.coeffs()) if c != 0)
        parts.append(f"({terms.lstrip('+ ')})" + (f"^{e}" if e > 1 else ""))
    return [f"  {label} = {mpmath.nstr(mpmath.mpf(int(lc.p)) / int(lc.q), 6)} * " + " * ".join(parts)]


def _plot_option(p, what):
    p.add_argument("--plot", default=None, metavar="FILE",
                   help=f"also write a figure to FILE (PNG; another extension picks another format): {what}")


def _write_plot(args, make):
    """--plot FILE: write ``make(plots)``; matplotlib is imported only when a plot is asked for."""
    if getattr(args, "plot", None):
        from . import plots

        plots.save(make(plots), args.plot)
        print(f"antires: wrote {args.plot}", file=sys.stderr)


def _shown_dofs(args, s):
    """DOF of the per-DOF panels: the fuselage for the built-in helicopter, else every DOF."""
    from .models.helicopter import FUSELAGE_DOFS

    return FUSELAGE_DOFS if getattr(args, "model", None) is None else tuple(range(1, s.N + 1))


def _run_alpha(args):
    w = as_rational(args.omega, "--omega", positive=True)
    Omega = as_rational(args.rotor_speed, "--rotor-speed", positive=True)
    if args.dps < 1:
        raise InputError(f"--dps must be a positive integer, got {args.dps}")
    s = _structure(args, Omega)
    s.dof_index(args.dof)
    mod = Modification(tuple(args.elements), args.property)
    if args.damping and getattr(args, "model", None) is None:
        s = helicopter(Omega, damping=True)
    if s.damped:
        return _run_alpha_damped(args, s, mod, w, Omega)
    a = antiresonance(s, mod, args.dof, w, dps=args.dps)
    dr, full = a.response, a.full
    designs = {id(r): d for r, d in a.designs}
    sens = _sensitivities(s, mod, w, args.dof, a, Omega, args.dps) if not dr.identically_zero else {}
    _write_plot(args, lambda plots: plots.design_figure(a, dofs=_shown_dofs(args, s), dps=min(args.dps, 30)))
    if args.json:
        roots = []
        for cr in a.roots:
            obj = _root_json(cr, args.dps)
            if id(cr) in designs:
                obj["designed"] = [{"element": n, "name": name, "base": str(base),
                                    "value": mpmath.nstr(v, args.dps, strip_zeros=False)}
                                   for n, name, base, v in designs[id(cr)]]
            if id(cr) in sens:
                obj["sensitivity"] = sens[id(cr)].to_dict()
            roots.append(obj)
        out = {
            "parameter": str(full.param), "dof": args.dof, "model": s.name,
            "elements": list(mod.elements), "property": mod.property,
            "omega": str(w), "rotor_speed": str(Omega), "dps": args.dps,
            **_polynomial_json(a, args.dps), "roots": roots,
        }
        print(json.dumps(out, indent=2))
    else:
        print(f"Method 1 on {s.name}, w = {w} rad/s")
        print(f"  {mod.describe()}; DOF {args.dof} ({s.labels[args.dof - 1]})")
        print(f"  rank(D) = {full.rank}  (degree of Delta = {full.degree}; "
              f"the paper's formal degree = {full.formal_degree})")
        if dr.identically_zero:
            print(f"  x_{args.dof} is identically zero: DOF {args.dof} is antiresonant for every alpha")
            return 0
        print(f"  numerator degree {dr.g.degree()}, after cancelling a common factor of degree "
              f"{dr.cancelled.degree()} with Delta: {dr.numerator.degree()} / {dr.denominator.degree()}")
        print("  factored (monic factors, 6 digits; a = alpha):")
        for line in _factor_lines(dr.numerator, f"g_{args.dof} / gcd") + _factor_lines(dr.cancelled, "gcd(g, Delta)"):
            print(line)
        print(f"  roots of g_{args.dof} ({args.dps} digits):")
        _print_roots(a, "alpha", "alpha > -1", "modified", args.dps, sens, lambda cr: [
            f"        element {n}: {name} {base} -> {mpmath.nstr(v, min(args.dps, 12))}"
            for n, name, base, v in designs.get(id(cr), ())])
    if not a.realizable and not dr.identically_zero:
        raise NoSolutionError(f"DOF {args.dof} has no realizable antiresonance for {mod.describe()}")
    return 0


def _run_alpha_damped(args, s, mod, w, Omega):
    """Method 1 with damping: the alpha of least abs(x_k), beside the undamped design."""
    from .damped import minimize_amplitude

    undamped = antiresonance(s.with_damping(None), mod, args.dof, w, dps=args.dps)
    resp = mod.response(s, w)
    try:
        d = minimize_amplitude(resp, args.dof, dps=args.dps)
    except NoSolutionError as exc:
        d, why = None, str(exc)
    dig = min(args.dps, 12)

    def num(x):
        return None if x is None else mpmath.nstr(x, dig)

    if args.json:
        out = {"parameter": "alpha", "dof": args.dof, "model": s.name, "elements": list(mod.elements),
               "property": mod.property, "omega": str(w), "rotor_speed": str(Omega), "dps": args.dps,
               "damped": None if d is None else {
                   "value": d.root.text, "radius": mpmath.nstr(d.root.radius, 3),
                   "amplitude": num(d.amplitude), "original_amplitude": num(d.original),
                   "reduction_percent": num(d.reduction), "exact_zero": d.exact_zero,
                   "global_minimum": d.global_minimum,
                   "boundary": {k: num(v) for k, v in d.boundary},
                   "local_minima": [{"value": r.text, "amplitude": num(v)} for r, v in d.candidates]},
               "undamped": {"roots": [_root_json(cr, args.dps) for cr in undamped.roots]}}
        print(json.dumps(out, indent=2))
    else:
        print(f"Method 1 on {s.name}, w = {w} rad/s")
        print(f"  {mod.describe()}; DOF {args.dof} ({s.labels[args.dof - 1]})")
        print("  damped: the realizable alpha that minimizes abs(x_k) (exact: roots of P'Q - PQ')")
        if d is None:
            print(f"    none: {why}")
        else:
            kind = "exact zero (survives the damping)" if d.exact_zero else "least amplitude"
            print(f"    alpha = {d.root.text}  {kind}")
            print(f"    abs(x_{args.dof}) = {num(d.amplitude)} (unmodified {num(d.original)}): "
                  f"reduction {mpmath.nstr(d.reduction, 6)} %")
            if not d.global_minimum:
                print("    (an end of the range has a smaller limit: this is the best local minimum)")
        print("  undamped design (same model, C = 0):")
        for cr in undamped.roots:
            print(f"    alpha = {cr.text:<{args.dps + 8}} {cr.cls}")
    if d is None:
        raise NoSolutionError(why)
    return 0


def _beam_options(p, required):
    p.add_argument("--beam", required=required, metavar="W1,T1:W2,T2",
                   help="host (w, theta) DOF of the beam's two end nodes, e.g. 29,30:37,38 (paper Fig. 4)")
    p.add_argument("--n-elements", type=int, default=4, help="beam elements (default 4)")
    p.add_argument("--EI", default=None, help="beam bending stiffness EI, lb ft^2 (decimal text, read exactly)")
    p.add_argument("--mass", default=None, help="beam mass per length m0, slug/ft (decimal text, read exactly)")
    p.add_argument("--mass-model", choices=fe.MASS_MODELS, default="consistent",
                   help="beam mass matrix (default consistent, as the paper's Table 1)")


def _split(text, what, n):
    parts = text.split(":")
    if len(parts) != n or not all(p.strip() for p in parts):
        raise InputError(f"{what} {text!r}: expected {n} fields separated by ':'")
    return parts


def _dof(text, what):
    try:
        return int(text)
    except ValueError:
        raise InputError(f"{what}: {text!r} is not a DOF number") from None


def _beam_arg(s, args):
    """The --beam appendant, checked (ends are host nodes, n >= 1, EI and mass > 0)."""
    ends = []
    for end in _split(args.beam, "--beam", 2):
        pair = end.split(",")
        if len(pair) != 2:
            raise InputError(f"--beam {args.beam!r}: each end is 'w,theta' (two host DOF), got {end!r}")
        ends.append(tuple(_dof(d, "--beam") for d in pair))
    for opt, val in (("--EI", args.EI), ("--mass", args.mass)):
        if val is None:
            raise InputError(f"--beam needs {opt}")
    return appendant.beam(s, ends[0], ends[1], args.n_elements, as_rational(args.EI, "--EI", positive=True),
                          as_rational(args.mass, "--mass", positive=True), args.mass_model)


def _setup(args):
    w = as_rational(args.omega, "--omega", positive=True)
    Omega = as_rational(args.rotor_speed, "--rotor-speed", positive=True)
    if args.dps < 1:
        raise InputError(f"--dps must be a positive integer, got {args.dps}")
    return w, Omega, _structure(args, Omega)


def _dec(q, digits=15):
    return mpmath.nstr(mpmath.mpf(int(q.numerator)) / int(q.denominator), digits)


def _run_beta(args):
    from .design import Design, design_appendant

    w, Omega, s = _setup(args)
    b = _beam_arg(s, args)
    a = design_appendant(s, b, args.dof, w, dps=args.dps)
    dr, full = a.response, a.full
    sens = _sensitivities(s, Design(b), w, args.dof, a, Omega, args.dps) if not dr.identically_zero else {}
    _write_plot(args, lambda plots: plots.design_figure(a, dofs=_shown_dofs(args, s), dps=min(args.dps, 30)))
    designs = {id(r): dict((name, v) for name, _, v in d) for r, d in a.designs}
    base = dict(b.scaled_values())
    if args.json:
        roots = []
        for cr in a.roots:
            obj = _root_json(cr, args.dps)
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
            **_polynomial_json(a, args.dps), "roots": roots,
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
        _print_roots(a, "beta", "beta > 0", "coupled", args.dps, sens, lambda cr: [
            f"        EI = {mpmath.nstr(designs[id(cr)]['EI'], dig)} lb ft^2, "
            f"m0 = {mpmath.nstr(designs[id(cr)]['m0'], dig)} slug/ft"] if id(cr) in designs else [])
    if not a.realizable and not dr.identically_zero:
        raise NoSolutionError(f"DOF {args.dof} has no realizable antiresonance (beta > 0) for {b.name}")
    return 0


def _run_attach(args):
    from .design import reduction
    from .impedance import Receptance

    w, Omega, s = _setup(args)
    apps = [_beam_arg(s, args)] if args.beam else []
    for text in args.absorber:
        d, k, m = _split(text, "--absorber", 3)
        apps.append(appendant.absorber(_dof(d, "--absorber"), k, m))
    for text in args.spring:
        ds, k = _split(text, "--spring", 2)
        ds = [_dof(d, "--spring") for d in ds.split(",")]
        if len(ds) > 2:
            raise InputError(f"--spring {text!r}: one or two host DOF")
        apps.append(appendant.spring(ds[0], k, ds[1] if len(ds) == 2 else None))
    for text in args.point_mass:
        d, m = _split(text, "--point-mass", 2)
        apps.append(appendant.point_mass(_dof(d, "--point-mass"), m))
    if not apps:
        raise InputError("nothing to attach: give --beam, --absorber, --spring or --point-mass")
    dofs = tuple(args.dofs) if args.dofs else _shown_dofs(args, s)  # every DOF of a --model
    for d in dofs:
        s.dof_index(d)
    r = appendant.couple(Receptance(s, w), apps)
    rep = reduction(r.x0, r.x, dofs, s.labels, dps=args.dps)
    _write_plot(args, lambda plots: plots.coupled_figure(r, dofs=dofs, labels=s.labels, dps=min(args.dps, 30)))
    freqs = None
    if args.frequencies:
        freqs = (appendant.natural_frequencies(s, apps, dps=args.dps), appendant.natural_frequencies(s, dps=args.dps))

    def num(v):
        return _dec(v) if isinstance(v, type(r.w)) else str(v)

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
                      _dec(x.percent, 6) if isinstance(x.percent, type(r.w)) else mpmath.nstr(x.percent, 6),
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


def _claimed(text):
    """(re, im) decimal texts of a claimed root 'x', 'a+bj' or 'a-bj'."""
    import re

    t = text.strip().replace(" ", "")
    if not t.endswith("j"):
        return t, "0"
    m = re.fullmatch(r"([+-]?[0-9.]+(?:[eE][+-]?[0-9]+)?)([+-][0-9.]*(?:[eE][+-]?[0-9]+)?)j", t)
    if not m:
        raise InputError(f"--root {text!r}: expected a decimal number or 're+imj'")
    im = m.group(2)
    return m.group(1), (im + "1" if im in "+-" else im)


def _half_ulp(*texts):
    """Half a unit in the last decimal digit of the claimed root's texts."""
    from decimal import Decimal, InvalidOperation

    exps = []
    for t in texts:
        try:
            exps.append(Decimal(t).as_tuple().exponent)
        except InvalidOperation:
            raise InputError(f"--root: {t!r} is not a decimal number") from None
    from fractions import Fraction
    return Fraction(10) ** min(exps) / 2


def _run_verify(args):
    from .roots import near

    if args.dps < 1:
        raise InputError(f"--dps must be a positive integer, got {args.dps}")
    modes = [m for m, on in (("--poly", args.poly), ("--elements", args.elements), ("--beam", args.beam)) if on]
    if len(modes) != 1:
        raise InputError("give exactly one of --poly, --elements (Method 1) or --beam (Method 3)"
                         + (f"; got {', '.join(modes)}" if modes else ""))
    re_t, im_t = _claimed(args.root)
    c_re, c_im = as_rational(re_t, "--root"), as_rational(im_t, "--root (imaginary part)")
    tol = as_rational(args.tol, "--tol") if args.tol is not None else _half_ulp(re_t, im_t)
    if tol < 0:
        raise InputError(f"--tol must be >= 0, got {args.tol}")
    classes = {}
    if args.poly:
        coeffs = [as_rational(c, f"--poly coefficient {i}") for i, c in enumerate(args.poly.split(","))]
        if all(c == 0 for c in coeffs):
            raise InputError("--poly is the zero polynomial: every number is a root")
        poly, what = coeffs, "the polynomial"
    else:
        if args.dof is None:
            raise InputError("--dof is required with --elements or --beam")
        w, Omega, s = _setup(args)
        s.dof_index(args.dof)
        if args.elements:
            resp = Modification(tuple(args.elements), args.property).response(s, w)
        else:
            from .design import Design

            resp = Design(_beam_arg(s, args)).response(s, w)
        dr = resp[args.dof]
        if dr.identically_zero:
            raise InputError(f"x_{args.dof} is identically zero: every {resp.param} is a root")
        poly, what = dr.g, f"g_{args.dof}({resp.param}) of {resp.description}"
        classes = {(str(r.root.factor), r.root.text): r.cls for r in dr.roots(args.dps)}
    ok, hits = near(poly, (c_re, c_im), tol, args.dps)
    from .roots import isolate

    allr = isolate(poly, args.dps)
    with mpmath.workdps(args.dps + 10):
        c = mpmath.mpc(mpmath.mpf(int(c_re.numerator)) / int(c_re.denominator),
                       mpmath.mpf(int(c_im.numerator)) / int(c_im.denominator))
        nearest = min(allr, key=lambda r: abs(r.value - c), default=None)
        dist = abs(nearest.value - c) if nearest is not None else None

    def rj(r):
        out = {"value": r.text.replace(" ", ""), "radius": mpmath.nstr(r.radius, 3), "enclosure": _ball(r),
               "multiplicity": r.multiplicity, "real": r.is_real}
        if r.interval is not None:
            out["interval"] = [str(r.interval[0]), str(r.interval[1])]
        cls = classes.get((str(r.factor), r.text))
        if cls:
            out["class"] = cls
        return out

    if args.json:
        print(json.dumps({"verified": ok, "claimed": args.root, "tol": str(tol), "of": what,
                          "within_tol": [rj(r) for r in hits],
                          "nearest": rj(nearest) if nearest is not None else None,
                          "distance": mpmath.nstr(dist, 6) if dist is not None else None}, indent=2))
    else:
        verdict = "verified" if ok else "NOT verified"
        print(f"{verdict}: {'a' if ok else 'no'} root of {what} lies within {_dec(tol, 6)} of {args.root}")
        for r in hits or ([nearest] if nearest is not None else []):
            label = "root" if ok else "nearest root"
            cls = classes.get((str(r.factor), r.text))
            print(f"  {label} {r.text}{f' (x{r.multiplicity})' if r.multiplicity > 1 else ''}"
                  f"{' ' + cls if cls else ''}, |root - claimed| <= "
                  f"{mpmath.nstr(abs(r.value - c) + r.radius, 3)}; Arb enclosure {_ball(r)}")
            if r.interval is not None and r.exact is None:
                print(f"    exact isolating interval [{r.interval[0]}, {r.interval[1]}]")
    return 0 if ok else 1


def _run_sweep(args):
    from .design import Design
    from .errors import NotSupportedError
    from .sweep import ProgressBar, frequencies, sweep, sweep_rotor_speed

    if args.dps < 1:
        raise InputError(f"--dps must be a positive integer, got {args.dps}")
    if bool(args.elements) == bool(args.beam):
        raise InputError("give exactly one of --elements (Method 1) or --beam (Method 3)")
    show = args.progress if args.progress is not None else sys.stderr.isatty()
    bar = ProgressBar() if show else None
    if args.rotor_speed_range:
        if args.model is not None:
            raise NotSupportedError("--rotor-speed-range needs the built-in helicopter (a --model file has "
                                    "no rotor speed); sweep --omega-range instead")
        Omegas = frequencies(*args.rotor_speed_range, args.points)
        s = helicopter(Omegas[0])
    else:
        ws = frequencies(*args.omega_range, args.points)
        args.omega = str(ws[0])  # for the work estimate of a large --model
        s = _structure(args, as_rational(args.rotor_speed, "--rotor-speed", positive=True))
    design = Modification(tuple(args.elements), args.property) if args.elements else Design(_beam_arg(s, args))
    if args.rotor_speed_range:
        (locus,) = sweep_rotor_speed(helicopter, design, args.dof, Omegas, harmonic=args.harmonic,
                                     dps=args.dps, progress=bar)
    else:
        (locus,) = sweep(s, design, args.dof, ws, dps=args.dps, progress=bar)
    if args.json:
        print(json.dumps({"model": s.name, **locus.to_dict()}, indent=2))
    else:
        print(locus.table())
    _write_plot(args, lambda plots: locus.plot().figure)
    if not any(p.realizable or p.note == "identically zero" for p in locus.points):
        raise NoSolutionError(f"DOF {args.dof} has no realizable antiresonance at any point of the sweep")
    return 0


def _run_paper(args):
    from .paper import format_table, reproduce

    if args.dps < 1:
        raise InputError(f"--dps must be a positive integer, got {args.dps}")
    rows = reproduce(args.dps)
    if args.plots:
        from .plots import save_paper_figures

        paths = save_paper_figures(args.plots, dps=min(args.dps, 30))
        print(f"antires: wrote {len(paths)} figures to {args.plots}: "
              f"{', '.join(os.path.basename(p) for p in paths)}", file=sys.stderr)
    if args.json:
        print(json.dumps({"examples": [r.to_dict() for r in rows]}, indent=2))
    elif args.markdown:
        print(format_table(rows))
    else:
        print("The paper's examples: printed value beside the value of the literal model (SPEC §2)")
        print(format_table(rows))
    return 0


def main(argv=None):
    """Run ``antires``; returns the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    limit = getattr(args, "max_megabytes", None)
    saved = os.environ.get("ANTIRES_MAX_MEGABYTES")
    try:
        if limit is not None:  # banded.check reads it; restored below
            os.environ["ANTIRES_MAX_MEGABYTES"] = str(limit)
        return args.run(args)
    except NoSolutionError as exc:
        print(f"antires: no solution: {exc}", file=sys.stderr)
        return 1
    except InputError as exc:
        print(f"antires: error: {exc}", file=sys.stderr)
        return 2
    except AntiresError as exc:
        print(f"antires: error: {exc}", file=sys.stderr)
        return 2
    finally:
        if limit is not None:
            if saved is None:
                os.environ.pop("ANTIRES_MAX_MEGABYTES", None)
            else:
                os.environ["ANTIRES_MAX_MEGABYTES"] = saved


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

"""``antires zeros``: the exact antiresonance frequencies of one response, or of several (:mod:`antires_sym.zeros`)."""


from ..errors import InputError, InvalidValueError
from ..rational import as_rational
from ..roots import to_flint
from ._common import (
    appendant_options,
    appendants_arg,
    coeffs_json,
    dof_arg,
    dof_text,
    emit,
    model_file,
    model_options,
    num,
    numbers_in,
    plot_option,
    rotor_speed,
    write_plot,
)
from ._grammar import (
    PROPERTY,
    add_dof,
    add_dofs,
    add_dps,
    add_elements,
    add_json,
    add_property,
    add_range,
    examples,
    resolve_dofs,
)


def add_parser(subparsers):
    pz = subparsers.add_parser(
        "zeros", help="exact antiresonance frequencies (zeros of x_k(w)), cancelled pairs and resonances",
        description="The response x_k(w) of DOF k to the load f (or the receptance R[k, J] with --input J) as "
                    "an exact rational function of lambda = w^2, common factors cancelled: every antiresonance "
                    "frequency and natural frequency certified, the cancelled pairs (modes the load does not "
                    "excite or DOF k does not see) listed apart.  On the built-in helicopter, a --model file, "
                    "a Method 1 design (--elements E ... --alpha A), appendants attached as given (Method 2: "
                    "--beam, --absorber, --spring, --point-mass, repeatable) or one appendant scaled by beta "
                    "(Method 3: --beta B).",
        epilog=examples("antires zeros --dof 31 --range 0:100 --dps 12",
                        "antires zeros --dofs 23-44 --absorber 33:3600:1 --range 50:70",
                        "antires zeros --dof 31 --elements 12,19 --alpha -0.76 --json"))
    which = pz.add_mutually_exclusive_group(required=True)
    add_dof(which, required=False,
            help="the response DOF k: its 1-based number (as in the paper) or its label (such as 1001:3)")
    add_dofs(which, help="several response DOF at once, one pencil and one Delta for all (zeros.responses): "
                         "23-44, 31,33, labels, or all")
    pz.add_argument("--input", default=None, metavar="J",
                    help="the transfer receptance R[k, J]: a unit force at DOF J instead of the load f")
    add_range(pz, help="only the frequencies in [LO, HI] rad/s (decided exactly; decimal text read exactly)")
    add_dps(pz, what="of w and Hz")
    add_json(pz)
    pz.add_argument("--rotor-speed", default=None,
                    help="rotor speed Omega of the built-in helicopter, rad/s (default 30); refused with --model")
    pz.add_argument("--damping", action="store_true",
                    help="the built-in helicopter with its rotor aerodynamic damping: x_k(w) over QQ_I; the exact "
                         "real zeros that survive it are the antiresonances, the others complex")
    add_elements(pz, help="a Method 1 design: the elements whose property is scaled by (1 + alpha), with --alpha: "
                          "12,19 or 12 19, ranges 11-20")
    add_property(pz, help=f"the property --alpha scales (default {PROPERTY})")
    pz.add_argument("--alpha", default=None, help="the design's alpha (> -1; decimal text read exactly)")
    appendant_options(pz)
    pz.add_argument("--beta", default=None,
                    help="scale of the one appendant given (--beam: beta EI, beta m0; --absorber, --spring, "
                         "--point-mass: beta times its stiffness and mass; > 0); without --beta every appendant "
                         "is attached as given (Method 2)")
    plot_option(pz, "|x_k(w)| with the exact antiresonances, resonances and cancelled pairs marked "
                    "(the unmodified structure beside a design)")
    model_options(pz)
    pz.set_defaults(run=run)


def build(args):
    """(structure, original or None, description of the design): the structure the command looks at."""
    from ..methods.appendant import assemble_coupled
    from ..models.helicopter import helicopter

    if args.model is not None:
        if args.damping:
            raise InputError("--damping is the built-in helicopter's rotor damping; a --model file brings its own C")
        rotor_speed(args)  # refuses an explicit --rotor-speed: a --model file has no rotor
        s = model_file(args)
    else:
        s = helicopter(rotor_speed(args), damping=args.damping)
    original, what = s, []
    if (args.elements is None) != (args.alpha is None):
        raise InputError("a Method 1 design needs both --elements and --alpha")
    if args.elements is not None:
        a = as_rational(args.alpha, "--alpha", bounded=True)
        if a <= -1:
            raise InvalidValueError(f"--alpha must be > -1 (the property is scaled by 1 + alpha > 0), got {args.alpha}")
        s = s.with_scaled(tuple(args.elements), args.property, a)
        els = ", ".join(str(e) for e in args.elements)
        what.append(f"{args.property} of element{'s' if len(args.elements) > 1 else ''} {els} scaled by (1 + alpha), "
                    f"alpha = {args.alpha.strip()}")
    apps = appendants_arg(s, args)
    if args.beta is not None and len(apps) != 1:
        raise InputError(f"--beta scales one appendant: give exactly one of --beam, --absorber, --spring or "
                         f"--point-mass (got {len(apps)})")
    if apps:
        beta = as_rational(args.beta, "--beta", positive=True, bounded=True) if args.beta is not None else 1
        s = assemble_coupled(s, [(a, beta) for a in apps])
        what.append("; ".join(a.name for a in apps) + (f" scaled by beta = {args.beta.strip()}"
                                                        if args.beta is not None else " attached"))
    return s, (original if what else None), "; ".join(what)


LIST_LIMIT = 12
"""The most frequencies a section prints without --range (the rest are counted: "use --range")."""


def _frequency_lines(items, dps, unit_width, limited=False):
    from ..zeros import Frequency

    items = list(items)
    shown = items[:LIST_LIMIT] if limited else items
    for f in shown:
        m = f"  x{f.multiplicity}" if f.multiplicity > 1 else ""
        if isinstance(f, Frequency):
            tag = f"  {f.name()}" if f.rigid else ""
            yield f"    {f.w:<{unit_width}} {f.hz:<{unit_width}} +/- {f.radius_text}{m}{tag}"
        else:
            yield f"    w = {f.w}  (lambda = {f.lam_text}){m}"
    if len(shown) < len(items):
        last = shown[-1].w if isinstance(shown[-1], Frequency) else None
        where = f"above {last} rad/s" if last is not None else "after these"
        yield f"    ... and {len(items) - len(shown)} more, {where}: use --range LO:HI"


def _coefficients(x, dps):
    """Exact ascending coefficients as JSON numbers (in lambda), or (damped, in w) complex numbers c_j i^j."""
    if not x.damped:
        return coeffs_json(x.numerator, dps), coeffs_json(x.denominator, dps), coeffs_json(x.cancelled, dps)

    def in_w(pair):
        re, im = (list(to_flint(p).coeffs()) for p in pair)
        n = max(len(re), len(im), 1)
        re += [0] * (n - len(re))
        im += [0] * (n - len(im))
        return [num(r, dps) if i == 0 else num((r, i), dps) for r, i in zip(re, im)]

    return in_w(x.numerator_w), in_w(x.denominator_w), in_w(x.cancelled_w)


def run(args):
    from .. import zeros

    lo, hi = args.range if args.range is not None else (None, None)
    s, original, design = build(args)
    args.input = None if args.input is None else dof_arg(s, args.input, "--input")
    if args.dofs is not None:
        if args.plot:
            raise InputError("--plot draws one response: give --dof K, not --dofs")
        ks = resolve_dofs(s, args.dofs, "--dofs")
        xs = zeros.responses(s, ks, input=args.input)
        spectra = [x.spectrum(dps=args.dps, lo=lo, hi=hi) for x in xs]
        if args.json:
            emit({"dofs": list(ks), "input": args.input, "model": s.name, "design": design or None,
                  "dps": args.dps, "range": _range_json(spectra[0], args),
                  "responses": [_response_json(x, sp, s, args, design) for x, sp in zip(xs, spectra)]}, s)
            return 0
        for i, (k, x, sp) in enumerate(zip(ks, xs, spectra)):
            if i:
                print()
            _print_response(x, sp, s, k, str(k), args, design)
        return 0
    given, args.dof = args.dof, dof_arg(s, args.dof, "--dof")
    x = zeros.response(s, args.dof, input=args.input)
    sp = x.spectrum(dps=args.dps, lo=lo, hi=hi)
    if args.plot:
        plot_lo, plot_hi = _plot_range(sp, lo, hi)
        # the unmodified structure beside a design (when DOF k is one of its DOF: not a beam's interior)
        curves = [("design" if original is not None else "", s)]
        if original is not None and args.dof <= original.N and args.input is None:
            curves.insert(0, ("original", original))
        title = f"x_{args.dof}(ω) of {s.name}" + (f"\n{design}" if design else "")
        if args.input is not None:
            title = f"R[{args.dof}, {args.input}](ω) of {s.name}" + (f"\n{design}" if design else "")
        write_plot(args, lambda plots: plots.frequency_response(curves, args.dof, input=args.input, lo=plot_lo,
                                                                hi=plot_hi, w=None, title=title).figure)
    if args.json:
        emit(_response_json(x, sp, s, args, design), s)
        return 0
    _print_response(x, sp, s, args.dof, given, args, design)
    return 0


def _range_json(sp, args):
    return [num(v) for v in (sp.lo, sp.hi)] if args.range else None


def _response_json(x, sp, s, args, design):
    """One response's JSON object (without the envelope: ``schema`` and ``units`` are the command's)."""
    numer, den, can = _coefficients(x, args.dps)
    return {"dof": x.dof, "label": s.labels[x.dof - 1], "input": args.input, "model": s.name,
            "design": design or None,
            "variable": "w" if x.damped else "lambda", "damped": x.damped, "dps": args.dps,
            "range": _range_json(sp, args),
            "identically_zero": x.identically_zero,
            "numerator": numer, "denominator": den, "cancelled_factor": can,
            "antiresonances": [numbers_in(f.to_dict()) for f in sp.antiresonances],
            "cancelled": [numbers_in(f.to_dict()) for f in sp.cancelled],
            "poles": [numbers_in(f.to_dict()) for f in sp.poles],
            "other_zeros": [numbers_in(f.to_dict()) for f in sp.other_zeros]}


def _print_response(x, sp, s, k, given, args, design):
    """One response's text: its exact degrees, then its antiresonances, cancelled pairs and poles."""
    what = f"R[{k}, {args.input}] (unit force at DOF {args.input})" if args.input is not None else "load f"
    print(f"x_{k}(w) of {s.name}: {dof_text(s, k, given)}, {what}")
    if design:
        print(f"  design: {design}")
    if x.identically_zero:
        print(f"  x_{k} is identically zero: DOF {k} does not move at any frequency")
        return
    var = "w (exact over QQ_I)" if x.damped else "lambda = w^2 (exact over QQ)"
    dn, dd, dc = (p.degree() for p in (x.numerator, x.denominator, x.cancelled))
    print(f"  x_{k} = numerator / denominator in {var}: degrees {dn} / {dd}")
    print(f"    after cancelling a common factor of degree {dc}")
    band = f" in [{sp.lo}, {sp.hi}] rad/s" if args.range else ""
    width = args.dps + 8
    head = f"    {'w (rad/s)':<{width}} {'Hz':<{width}} radius (rad/s)"
    print(f"  antiresonances (x_{k} = 0){band}, {args.dps} digits, correctly rounded:")
    print(head)
    for line in _frequency_lines(sp.antiresonances, args.dps, width, not args.range):
        print(line)
    where = " in this range" if args.range else ""
    if not sp.antiresonances:
        print(f"    (none: no real frequency{where} makes x_{k} zero)")
    print(f"  cancelled pairs{band}: no peak, no zero")
    print(f"  (modes the load does not excite or DOF {k} does not see):")
    for line in _frequency_lines(sp.cancelled, args.dps, width, not args.range):
        print(line)
    if not sp.cancelled:
        print(f"    (none: the numerator and the denominator have no common factor{where})")
    print(f"  natural frequencies x_{k} shows (poles: its resonances){band}:")
    for line in _frequency_lines(sp.poles, args.dps, width, not args.range):
        print(line)
    if not sp.poles:
        print(f"    (none: x_{k} has no resonance{where})")
    if sp.other_zeros:
        print("  zeros at no real frequency (" + ("complex w" if x.damped else "lambda < 0 or complex") + "):")
        for line in _frequency_lines(sp.other_zeros, args.dps, width, not args.range):
            print(line)


def _plot_range(sp, lo, hi):
    """The plotted band: --range, else around the lowest dozen nonzero frequencies of the spectrum."""
    if lo is not None and hi is not None:
        a, b = float(as_rational(lo)), float(as_rational(hi))
        return (a if a > 0 else b / 1000), b
    from ..zeros import Frequency

    def where(f):  # w, or Re w of a complex (damped) frequency
        return float(f) if isinstance(f, Frequency) else float(f.w_enclosure.real.mid())

    ws = sorted(v for v in (where(f) for f in list(sp.antiresonances) + list(sp.poles) + list(sp.cancelled))
                if v > 0)[:12]
    if not ws:
        return 1.0, 100.0
    return ws[0] / 2, ws[-1] * 1.3

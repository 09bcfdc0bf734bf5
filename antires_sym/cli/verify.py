"""``antires verify``."""

import textwrap

import mpmath

from ..errors import InputError, NotSupportedError
from ..methods.modification import ENGINES, Modification, _check_named, choose_engine
from ..rational import as_rational
from ._common import (
    announce_engine,
    announce_estimates,
    announce_solve,
    appendant_options,
    ball,
    common_options,
    dec,
    emit,
    engine_option,
    frf_options,
    measured,
    num,
    root_value,
    setup_host,
    units_of,
)
from ._grammar import add_dof, add_elements, add_property, examples


def add_parser(subparsers):
    pv = subparsers.add_parser(
        "verify", help="is a claimed root really a root? decided rigorously, with its enclosure",
        description="Say whether a true root of a polynomial -- given by its exact ascending "
                    "coefficients (--poly), or g_k of a Method 1 (--elements) or Method 3 design (one "
                    "appendant: --beam, --absorber, --spring or --point-mass, on a model or measured FRFs, "
                    "--frf) -- lies within --tol of the claimed root.  Exit 0 if verified, 1 if not, 2 on "
                    "bad input.",
        epilog=examples("antires verify --poly=-2,0,1 --root 1.41421356",
                        "antires verify --elements 12,19 --dof 31 --root -0.760252574311",
                        "antires verify --absorber 37:4000:1 --dof 33 --root 0.4022160605 --json"))
    pv.add_argument("--poly", default=None, metavar="C0,C1,...",
                    help="ascending exact coefficients, comma separated (decimal or p/q text, read exactly); "
                         "write --poly=-2,0,1 when the first one is negative")
    add_elements(pv, help="Method 1: element numbers modified together (as for 'alpha'): 12,19 or 12 19, "
                          "ranges 11-20")
    add_property(pv)
    appendant_options(pv)
    add_dof(pv, required=False, help="the antiresonant DOF of the design (1-based or a label; for Method 3 also "
                                     "an interior DOF of the appendant, N + 1, ...)")
    pv.add_argument("--root", required=True,
                    help="the claimed root, decimal text read exactly; complex as 're+imj'")
    pv.add_argument("--tol", default=None,
                    help="absolute tolerance (default: half a unit in the last digit of --root)")
    common_options(pv)
    frf_options(pv)
    engine_option(pv, ENGINES)
    pv.set_defaults(run=run)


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


def _distance_bounds(r, c_re, c_im, tol, verified):
    """Exact rational bounds (lo, hi) on |root - claimed|, refined until they show the verdict.

    Verified: refined until hi <= tol (the root lies within tol, decided exactly
    by ``near``; the bound printed must say so too).  Not verified: until
    lo > tol.  A handful of doublings of the digits; the bounds are rigorous
    whatever the number of rounds.
    """
    import flint

    from ..roots import _fmpq_of_arb, refine

    t = flint.fmpq(int(tol.numerator), int(tol.denominator))
    if r.exact is not None:
        d2 = (r.exact - c_re) ** 2 + c_im**2
        d = mpmath.sqrt(mpmath.mpf(int(d2.numerator)) / int(d2.denominator))
        return flint.fmpq(*_ratio(d, down=True)), flint.fmpq(*_ratio(d, down=False))
    c = flint.acb(flint.arb(flint.fmpq(int(c_re.numerator), int(c_re.denominator))),
                  flint.arb(flint.fmpq(int(c_im.numerator), int(c_im.denominator))))
    dps = r.dps
    for _ in range(6):
        with flint.ctx.workprec(int(dps * 3.33) + 64):
            d = r.enclosure - c
            lo, hi = _fmpq_of_arb(d.abs_lower()), _fmpq_of_arb(d.abs_upper())
        if (verified and hi <= t) or (not verified and lo > t):
            break
        dps *= 2
        r = refine(r, dps)
    return lo, hi


def _ratio(x, down):
    """An mpmath number as (p, q) just below (down) or above it: 1e-20 relative."""
    from fractions import Fraction

    with mpmath.workdps(40):
        f = Fraction(mpmath.nstr(x * (1 - mpmath.mpf(10) ** -20 if down else 1 + mpmath.mpf(10) ** -20), 30))
    return f.numerator, f.denominator


def _bound_text(q, up):
    """A positive exact rational to 3 significant digits, rounded up (an upper bound) or down."""
    from fractions import Fraction

    x = Fraction(int(q.p), int(q.q))
    if x == 0:
        return "0"
    # the decimal exponent from bit lengths (str() of a >4300-digit int is refused by Python, and slow)
    e = int((x.numerator.bit_length() - x.denominator.bit_length()) * 0.30103) - 3
    while x / Fraction(10) ** e >= 1000:
        e += 1
    while x / Fraction(10) ** e < 100:
        e -= 1
    y = x / Fraction(10) ** e
    m = -(-y.numerator // y.denominator) if up else y.numerator // y.denominator
    if m == 1000:
        m, e = 100, e + 1
    return mpmath.nstr(mpmath.mpf(m) * mpmath.mpf(10) ** e, 3)  # m has 3 digits: printed as they are


def _bound_json(q, up):
    """A rigorous bound on a distance in JSON: 3 digits rounded outward (the text), and its exact value."""
    text = _bound_text(q, up)
    from .._numbers import exact_text

    return {"value": float(text), "text": text, "exact": exact_text(q)}


def _print_interval(interval, width=100):
    """The exact isolating interval: on one line when it fits ``width`` columns, else one end a line (the
    ends are exact rationals, printed whole; --json has them too)."""
    from .._numbers import exact_text

    lo, hi = (exact_text(x) for x in interval)
    line = f"    exact isolating interval [{lo}, {hi}]"
    if len(line) <= width:
        print(line)
    else:
        print(f"    exact isolating interval [lo, hi]:\n      lo = {lo}\n      hi = {hi}")


def run(args):
    from ..roots import near

    s = None

    method3 = bool(args.beam or args.absorber or args.spring or args.point_mass)
    modes = [m for m, on in (("--poly", args.poly), ("--elements", args.elements),
                             ("an appendant", method3)) if on]
    if len(modes) != 1:
        raise InputError("give exactly one of --poly, --elements (Method 1) or one appendant (--beam, --absorber, "
                         "--spring or --point-mass: Method 3)" + (f"; got {', '.join(modes)}" if modes else ""))
    if args.elements and getattr(args, "frf", None):
        raise InputError("--elements (Method 1) needs a model's element table; with --frf give an appendant")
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
            raise InputError("--dof is required with --elements or an appendant")
        w, Omega, s, host = setup_host(args, announce=False)
        if args.engine == "multimodular" and not args.elements:
            raise InputError("--engine multimodular is Method 1's (--elements); an appendant (Method 3) uses "
                             "auto, dense or banded")
        if args.elements:
            dof = s.dof_number(args.dof)
            mod = Modification(tuple(args.elements), args.property)
            engine = "measured" if measured(host) else choose_engine(s, w, args.engine, modification=mod, dofs=[dof])
            if engine in ("dense", "banded") and getattr(args, "model", None) is not None:
                announce_solve(args, s, w, engine)
            if engine != "measured":
                announce_engine(args, s, engine)
                announce_estimates(args, s, mod, w, [dof], engine)
            if engine in ("dense", "banded"):  # the host's solve below: the engine's estimate within the limits
                _check_named(s, mod, w, [dof], engine)
            resp = mod.response(s, w, engine=engine, dofs=[dof]) if engine == "multimodular" else \
                mod.response(s, w, receptance=host)
        else:
            from ..methods.design import Design
            from .beta import design_dof, designed_appendant

            if not measured(host):
                if getattr(args, "model", None) is not None:
                    announce_solve(args, s, w, args.engine)
                announce_engine(args, s, host.engine)
            a = designed_appendant(s, args)
            dof = design_dof(s, a, args.dof)
            resp = Design(a).response(s, w, receptance=host)
        if not hasattr(resp, "__getitem__"):
            raise NotSupportedError(f"{s.name} is damped: g_{args.dof} has complex coefficients; verify takes the real "
                                    "polynomials of an undamped design (damped designs: antires_sym.methods.damped)")
        dr = resp[dof]
        if dr.identically_zero:
            raise InputError(f"x_{args.dof} is identically zero: every {resp.param} is a root")
        poly, what = dr.g, f"g_{args.dof}({resp.param}) of {resp.description}"
        classes = {(str(r.root.factor), r.root.text): r.cls for r in dr.roots(args.dps)}
    ok, hits = near(poly, (c_re, c_im), tol, args.dps)
    from ..roots import isolate

    allr = isolate(poly, args.dps)
    with mpmath.workdps(args.dps + 10):
        c = mpmath.mpc(mpmath.mpf(int(c_re.numerator)) / int(c_re.denominator),
                       mpmath.mpf(int(c_im.numerator)) / int(c_im.denominator))
        nearest = min(allr, key=lambda r: abs(r.value - c), default=None)
    shown = hits or ([nearest] if nearest is not None else [])
    bounds = {id(r): _distance_bounds(r, c_re, c_im, tol, ok) for r in shown}

    def rj(r):
        out = {"value": root_value(r, args.dps), "radius": num(r.radius, 3), "enclosure": ball(r),
               "multiplicity": r.multiplicity, "real": r.is_real}
        if r.interval is not None:
            out["interval"] = [num(r.interval[0], args.dps), num(r.interval[1], args.dps)]
        cls = classes.get((str(r.factor), r.text))
        if cls:
            out["class"] = cls
        return out

    if args.json:
        emit({"verified": ok, "claimed": num(c_re) if c_im == 0 else num((c_re, c_im)), "tol": num(tol, 6),
              "of": what, "within_tol": [rj(r) for r in hits],
              "nearest": rj(nearest) if nearest is not None else None,
              "distance": None if nearest is None else
              [_bound_json(b, up) for b, up in zip(_distance_bounds(nearest, c_re, c_im, tol, ok),
                                                   (False, True), strict=True)]},
             units=units_of(s) if not args.poly else None)
    else:
        verdict = "verified" if ok else "NOT verified"
        print(textwrap.fill(f"{verdict}: {'a' if ok else 'no'} root of {what} lies within {dec(tol, 6)} of {args.root}",
                            100, subsequent_indent="  ", break_on_hyphens=False))
        for r in shown:
            label = "root" if ok else "nearest root"
            cls = classes.get((str(r.factor), r.text))
            lo, hi = bounds[id(r)]
            evidence = f"<= {_bound_text(hi, True)}" if ok else f">= {_bound_text(lo, False)}"
            print(f"  {label} {r.text}{f' (x{r.multiplicity})' if r.multiplicity > 1 else ''}"
                  f"{' ' + cls if cls else ''}, |root - claimed| {evidence}")
            print(f"    Arb enclosure {ball(r)}")
            if r.interval is not None and r.exact is None:
                _print_interval(r.interval)
    return 0 if ok else 1

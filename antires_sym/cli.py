"""The ``antires`` console script (also ``python -m antires_sym``).

Exit status: 0 success, 1 no realizable solution, 2 bad input (the message
names the culprit).  ``--json`` prints one JSON object on standard output.
"""

import argparse
import json
import sys

import mpmath

from . import __version__
from .errors import AntiresError, InputError, NoSolutionError
from .models.helicopter import PAPER_OMEGA, PAPER_W, helicopter
from .modification import Modification, antiresonance
from .rational import as_rational
from .roots import from_flint, to_flint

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


def build_parser():
    """The argparse parser of ``antires``."""
    parser = _Parser(prog="antires", description="Exact design of antiresonances by structural modification.")
    parser.add_argument("--version", action="version", version=f"antires_sym {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)

    pa = sub.add_parser("alpha", help="Method 1: scale EI or mass of elements by (1 + alpha) for an antiresonance",
                        description="Method 1 (paper Eqs. 7-18) on the built-in 44-DOF helicopter model.")
    pa.add_argument("--elements", type=int, nargs="+", required=True, metavar="E",
                    help="element numbers modified together (paper Fig. 1 numbering)")
    pa.add_argument("--dof", type=int, required=True, help="DOF to make antiresonant (1-based, as in the paper)")
    pa.add_argument("--property", choices=("stiffness", "mass"), default="stiffness",
                    help="scale EI (stiffness) or the mass per length (mass); default stiffness")
    _common(pa)
    pa.set_defaults(run=_run_alpha)

    pp = sub.add_parser("paper", help="reproduce the paper's examples: printed value beside computed value",
                        description="The paper's numerical examples, with the printed and the computed values.")
    pp.add_argument("--dps", type=int, default=30, help="working digits (default 30)")
    pp.add_argument("--json", action="store_true", help="print one JSON object instead of text")
    pp.set_defaults(run=_run_paper)
    return parser


def _coeffs(poly):
    """Exact ascending coefficients as "p/q" strings."""
    return [str(c) if c.q != 1 else f"{c.p}/1" for c in to_flint(poly).coeffs()] or ["0/1"]


def _root_json(cr, dps):
    r = cr.root
    value = r.text.replace(" ", "") if not r.is_real else r.text
    return {"value": value, "class": cr.cls, "realizable": cr.realizable, "real": r.is_real,
            "multiplicity": r.multiplicity, "radius": mpmath.nstr(r.radius, 3)}


def _factor_lines(poly, label):
    """Human summary of the irreducible factors of a polynomial (monic, 6 digits)."""
    if poly.is_zero:
        return [f"  {label} = 0"]
    lc, factors = to_flint(poly).factor()
    parts = []
    for q, e in factors:
        qm = q / q.leading_coefficient()
        terms = " ".join(f"{'+' if c >= 0 else '-'} {mpmath.nstr(abs(mpmath.mpf(int(c.p)) / int(c.q)), 6)}"
                         f"{'' if i == 0 else ' a' if i == 1 else f' a^{i}'}"
                         for i, c in enumerate(qm.coeffs()) if c != 0)
        parts.append(f"({terms.lstrip('+ ')})" + (f"^{e}" if e > 1 else ""))
    return [f"  {label} = {mpmath.nstr(mpmath.mpf(int(lc.p)) / int(lc.q), 6)} * " + " * ".join(parts)]


def _run_alpha(args):
    w = as_rational(args.omega, "--omega", positive=True)
    Omega = as_rational(args.rotor_speed, "--rotor-speed", positive=True)
    if args.dps < 1:
        raise InputError(f"--dps must be a positive integer, got {args.dps}")
    s = helicopter(Omega)
    s.dof_index(args.dof)
    mod = Modification(tuple(args.elements), args.property)
    a = antiresonance(s, mod, args.dof, w, dps=args.dps)
    dr, full = a.response, a.full
    designs = {id(r): d for r, d in a.designs}
    if args.json:
        roots = []
        for cr in a.roots:
            obj = _root_json(cr, args.dps)
            if id(cr) in designs:
                obj["designed"] = [{"element": n, "name": name, "base": str(base),
                                    "value": mpmath.nstr(v, args.dps, strip_zeros=False)}
                                   for n, name, base, v in designs[id(cr)]]
            roots.append(obj)
        out = {
            "parameter": str(full.param), "dof": args.dof, "model": s.name,
            "elements": list(mod.elements), "property": mod.property,
            "omega": str(w), "rotor_speed": str(Omega), "dps": args.dps,
            "rank": full.rank, "formal_degree": full.formal_degree, "degree": full.degree,
            "identically_zero": dr.identically_zero,
            "numerator": _coeffs(dr.numerator), "denominator": _coeffs(dr.denominator),
            "cancelled_factor": _coeffs(dr.cancelled),
            "roots": roots, "poles": [_root_json(p, args.dps) for p in a.poles],
        }
        print(json.dumps(out, indent=2))
    else:
        print(f"Method 1 on {s.name}, w = {w} rad/s")
        print(f"  {mod.describe()}; DOF {args.dof} ({s.labels[args.dof - 1]})")
        print(f"  rank(D) = {full.rank}  (degree of Delta = {full.degree}; the paper's formal degree = {full.formal_degree})")
        if dr.identically_zero:
            print(f"  x_{args.dof} is identically zero: DOF {args.dof} is antiresonant for every alpha")
            return 0
        print(f"  numerator degree {dr.g.degree()}, after cancelling a common factor of degree "
              f"{dr.cancelled.degree()} with Delta: {dr.numerator.degree()} / {dr.denominator.degree()}")
        print("  factored (monic factors, 6 digits; a = alpha):")
        for line in _factor_lines(dr.numerator, f"g_{args.dof} / gcd") + _factor_lines(dr.cancelled, "gcd(g, Delta)"):
            print(line)
        print(f"  roots of g_{args.dof} ({args.dps} digits):")
        for cr in a.roots:
            m = f" (multiplicity {cr.root.multiplicity})" if cr.root.multiplicity > 1 else ""
            print(f"    alpha = {cr.text:<{args.dps + 8}} {cr.cls}{m}")
            for n, name, base, v in designs.get(id(cr), ()):
                print(f"        element {n}: {name} {base} -> {mpmath.nstr(v, min(args.dps, 12))}")
        print("  poles (roots of Delta; the modified structure resonates at w):")
        for p in a.poles:
            print(f"    alpha = {p.text:<{args.dps + 8}} {'alpha > -1' if p.realizable else 'not realizable'}")
    if not a.realizable and not dr.identically_zero:
        raise NoSolutionError(f"DOF {args.dof} has no realizable antiresonance for {mod.describe()}")
    return 0


def _run_paper(args):
    from .paper import format_table, reproduce

    if args.dps < 1:
        raise InputError(f"--dps must be a positive integer, got {args.dps}")
    rows = reproduce(args.dps)
    if args.json:
        print(json.dumps({"examples": [r.to_dict() for r in rows]}, indent=2))
    else:
        print("The paper's examples: printed value beside the value of the literal model (SPEC §2)")
        print(format_table(rows))
    return 0


def main(argv=None):
    """Run ``antires``; returns the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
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


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

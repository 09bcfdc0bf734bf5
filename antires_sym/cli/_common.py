"""Options, model set-up and printers shared by the ``antires`` commands."""

import argparse
import re
import sys

import mpmath

from .. import appendant, fe, work
from ..errors import InputError, UsageError
from ..models.helicopter import PAPER_OMEGA, PAPER_W, helicopter
from ..rational import as_rational
from ..roots import to_flint


class Parser(argparse.ArgumentParser):
    """argparse with usage errors as :class:`UsageError` (``main`` reports them, exit status 2), and
    negative numbers in any notation (``--EI -3e7``, ``--poly -2,0,1``) taken as values, not options."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        # argparse's own pattern (-1, -1.5) misses -3e7 and -2,0,1; no option of antires starts with a digit
        self._negative_number_matcher = re.compile(r"^-\.?[0-9]")

    def error(self, message):
        exc = UsageError(message)
        exc.parser = self
        raise exc


def common_options(p):
    p.add_argument("--omega", default=str(PAPER_W),
                   help=f"excitation frequency w, rad/s (default {PAPER_W}); decimal text is read exactly")
    p.add_argument("--rotor-speed", default=str(PAPER_OMEGA),
                   help=f"rotor speed Omega, rad/s (default {PAPER_OMEGA})")
    p.add_argument("--dps", type=int, default=30, help="significant digits of the roots (default 30)")
    p.add_argument("--json", action="store_true", help="print one JSON object instead of text")
    model_options(p)


def model_options(p):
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
    p.add_argument("--max-seconds", type=float, default=None, metavar="S",
                   help="refuse exact work estimated above S seconds of CPU time (default: $ANTIRES_MAX_SECONDS "
                        "or no limit); work estimated above a few seconds prints its estimate and its progress "
                        "on stderr")


def structure(args, Omega):
    """The structure of a command: the --model file, or the built-in helicopter at Omega.

    For a large model the work expected of the exact solve is reported on
    stderr before it starts, and refused above --max-megabytes.
    """
    if getattr(args, "model", None) is None:
        return helicopter(Omega)
    from .. import banded
    from ..impedance import impedance
    from ..io import load_structure

    s = load_structure(args.model, digits=args.digits)
    if s.N >= banded.BANDED_MIN_N:
        w = as_rational(args.omega, "--omega", positive=True)
        touched = {d for n in (getattr(args, "elements", None) or ()) for d in s.element(n).dofs}
        e = banded.check(impedance(s, w), 1 + (len(touched) or 8), args.max_megabytes,
                         what=f"Z(w) of {s.name} at w={w} rad/s")
        if e.seconds < work.REPORT_SECONDS:  # a longer one was reported by the check
            print(f"antires: {s.name}: {e.describe()}", file=sys.stderr)
    return s


def rotor(s, Omega):
    """(helicopter, Omega) for dp/dOmega on the built-in model; None for a --model file (no rotor)."""
    return (helicopter, Omega) if s.name.startswith("44-DOF helicopter") else None


def coeffs(poly):
    """Exact ascending coefficients as "p/q" strings."""
    return [str(c) if c.q != 1 else f"{c.p}/1" for c in to_flint(poly).coeffs()] or ["0/1"]


def print_roots(a, param, bound, which, dps, sens, design_lines):
    """The text table of `alpha`/`beta`: each root with class and radius, its design, its
    sensitivity, then the poles."""
    for cr in a.roots:
        m = f" (multiplicity {cr.root.multiplicity})" if cr.root.multiplicity > 1 else ""
        print(f"    {param} = {cr.text:<{dps + 8}} {cr.cls}{m}  (+/- {mpmath.nstr(cr.root.radius, 2)})")
        for line in design_lines(cr):
            print(line)
        if id(cr) in sens and cr.cls == "antiresonance":
            print(sensitivity_line(sens[id(cr)], param))
    print(f"  poles (roots of Delta; the {which} structure resonates at w):")
    for p in a.poles:
        print(f"    {param} = {p.text:<{dps + 8}} {bound if p.realizable else 'not realizable'}")


def polynomial_json(a, dps):
    """The keys `alpha` and `beta` share: degrees, exact coefficients after cancellation, poles."""
    full, dr = a.full, a.response
    return {"rank": full.rank, "formal_degree": full.formal_degree, "degree": full.degree,
            "identically_zero": dr.identically_zero,
            "numerator": coeffs(dr.numerator), "denominator": coeffs(dr.denominator),
            "cancelled_factor": coeffs(dr.cancelled),
            "poles": [root_json(p, dps) for p in a.poles]}


def root_json(cr, dps):
    r = cr.root
    value = r.text.replace(" ", "") if not r.is_real else r.text
    out = {"value": value, "class": cr.cls, "realizable": cr.realizable, "real": r.is_real,
           "multiplicity": r.multiplicity, "radius": mpmath.nstr(r.radius, 3),
           "enclosure": ball(r)}
    if r.interval is not None:  # exact rational isolating interval of a real root
        out["interval"] = [str(r.interval[0]), str(r.interval[1])]
    return out


def ball(r):
    """The root's Arb ball as text, with enough digits to show its radius (< 10^-dps relative)."""
    return r.enclosure.str(r.dps + 5, radius=True)


def sensitivities(s, mod, w, dof, a, Omega, dps):
    """{id(classified root): RootSensitivity} for the non-cancelled roots of ``a`` (an Antiresonance)."""
    from ..sensitivity import sensitivity

    sens = sensitivity(s, mod, w, dof, dps=min(dps, 15), rotor=rotor(s, Omega), response=a.full, roots=a.roots)
    return {id(rs.root): rs for rs in sens}


def sensitivity_line(rs, param):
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


def factor_lines(poly, label):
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


def output_file(what, suffixes=None, default_suffix=None):
    """An argparse ``type`` for an output file: checked at parse time, before any work
    (:func:`antires_sym._output.check_output`); the value is the path that will be written."""
    from .._output import check_output
    from ..errors import OutputError

    def convert(text):
        try:
            return check_output(text, what="", suffixes=suffixes, default_suffix=default_suffix)
        except OutputError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None

    convert.__name__ = what.lstrip("-")  # argparse names the type in some messages
    return convert


def plot_option(p, what):
    from .._output import FIGURE_SUFFIXES

    p.add_argument("--plot", default=None, metavar="FILE", type=output_file("--plot", FIGURE_SUFFIXES, ".png"),
                   help=f"also write a figure to FILE (PNG, also without an extension; .pdf, .svg, ... pick "
                        f"another format): {what}")


def write_plot(args, make):
    """--plot FILE: write ``make(plots)`` atomically; matplotlib is imported only when a plot is asked for."""
    if getattr(args, "plot", None):
        from .. import plots

        plots.save(make(plots), args.plot)
        print(f"antires: wrote {args.plot}", file=sys.stderr)


def shown_dofs(args, s):
    """DOF of the per-DOF panels: the fuselage for the built-in helicopter, else every DOF."""
    from ..models.helicopter import FUSELAGE_DOFS

    return FUSELAGE_DOFS if getattr(args, "model", None) is None else tuple(range(1, s.N + 1))


def beam_options(p, required):
    p.add_argument("--beam", required=required, metavar="W1,T1:W2,T2",
                   help="host (w, theta) DOF of the beam's two end nodes, e.g. 29,30:37,38 (paper Fig. 4)")
    p.add_argument("--n-elements", type=int, default=4, help="beam elements (default 4)")
    p.add_argument("--EI", default=None, help="beam bending stiffness EI, lb ft^2 (decimal text, read exactly)")
    p.add_argument("--mass", default=None, help="beam mass per length m0, slug/ft (decimal text, read exactly)")
    p.add_argument("--mass-model", choices=fe.MASS_MODELS, default="consistent",
                   help="beam mass matrix (default consistent, as the paper's Table 1)")


def split_fields(text, what, n):
    parts = text.split(":")
    if len(parts) != n or not all(p.strip() for p in parts):
        raise InputError(f"{what} {text!r}: expected {n} fields separated by ':'")
    return parts


def dof_number(text, what):
    try:
        return int(text)
    except ValueError:
        raise InputError(f"{what}: {text!r} is not a DOF number") from None


def beam_arg(s, args):
    """The --beam appendant, checked (ends are host nodes, n >= 1, EI and mass > 0)."""
    ends = []
    for end in split_fields(args.beam, "--beam", 2):
        pair = end.split(",")
        if len(pair) != 2:
            raise InputError(f"--beam {args.beam!r}: each end is 'w,theta' (two host DOF), got {end!r}")
        ends.append(tuple(dof_number(d, "--beam") for d in pair))
    for opt, val in (("--EI", args.EI), ("--mass", args.mass)):
        if val is None:
            raise InputError(f"--beam needs {opt}")
    return appendant.beam(s, ends[0], ends[1], args.n_elements, as_rational(args.EI, "--EI", positive=True),
                          as_rational(args.mass, "--mass", positive=True), args.mass_model)


def setup(args):
    w = as_rational(args.omega, "--omega", positive=True)
    Omega = as_rational(args.rotor_speed, "--rotor-speed", positive=True)
    if args.dps < 1:
        raise InputError(f"--dps must be a positive integer, got {args.dps}")
    return w, Omega, structure(args, Omega)


def dec(q, digits=15):
    return mpmath.nstr(mpmath.mpf(int(q.numerator)) / int(q.denominator), digits)

"""Options, model set-up and printers shared by the ``antires`` commands."""

import argparse
import re
import sys

import mpmath

from .. import work
from .._numbers import EXACT_KEYS, TEXT_KEYS, numbers_in  # noqa: F401 - the one encoding, used by every command
from ..errors import InputError
from ..methods import appendant
from ..models.helicopter import PAPER_OMEGA, PAPER_W, helicopter
from ..rational import as_rational
from ..roots import to_flint
from ._grammar import DPS, SCHEMA, Parser, add_beam, add_dps, add_json  # noqa: F401  (Parser: the commands' parser)

#: The most elements of a --beam appendant.  Its interior is solved exactly by the banded solver,
#: estimated first (500 elements: about 10 s, printed with its progress) and refused above
#: --max-seconds / --max-megabytes; this bound only keeps the matrices built before that estimate
#: small.
MAX_BEAM_ELEMENTS = 2000


def dps_arg(text):
    """argparse ``type`` of --dps: an integer 1..MAX_DPS (the message says the maximum)."""
    from ..roots import MAX_DPS

    try:
        d = int(text)
    except ValueError:
        d = None
    if d is None or not 1 <= d <= MAX_DPS:
        raise argparse.ArgumentTypeError(f"must be an integer 1..{MAX_DPS} (significant digits), got {text!r}")
    return d


#: The most digits of the numerator and of the denominator of an exact --omega: the exact work grows
#: about with the square of its size (alpha on the helicopter: 1 s at 16 digits, 3.6 s at 80, 7 s at 120,
#: minutes at 500), and a design frequency is never known to more digits.
MAX_OMEGA_DIGITS = 64


def omega_arg(text):
    """argparse ``type`` of --omega: a positive value in the supported range whose exact p/q has at most
    :data:`MAX_OMEGA_DIGITS` digits above and below (the message says the maximum); the text is kept.

    >>> omega_arg("1e-30"), omega_arg("60")
    ('1e-30', '60')
    """
    from ..errors import InvalidValueError

    try:  # bounded work: at most MAX_DIGITS digits are parsed
        q = as_rational(text, "--omega", positive=True, bounded=True)
    except InvalidValueError:
        return text  # not a valid --omega: refused, with its own message, where it is read (:func:`omega`)
    def digits(n):  # str() of an int above 4300 digits is refused by Python: count from the bits there
        n = abs(int(n))
        return len(str(n)) if n.bit_length() < 4000 else int(n.bit_length() * 0.30103) + 1

    p, d = digits(q.numerator), digits(q.denominator)
    if max(p, d) > MAX_OMEGA_DIGITS:
        raise argparse.ArgumentTypeError(
            f"{text[:40] + '...' if len(text) > 40 else text!r} is the exact fraction p/q of {p} + {d} digits; at "
            f"most {MAX_OMEGA_DIGITS} digits each are accepted (the exact work grows with them)")
    return text


def positive_arg(what, *, integer=False, minimum=None, maximum=None, infinite=False):
    """argparse ``type`` of a positive number (--max-megabytes, --points, --n-elements, ...), checked at parse."""
    import math

    def convert(text):
        try:
            v = int(text) if integer else float(text)
        except ValueError:
            v = None
        lo = minimum if minimum is not None else (1 if integer else 0)
        ok = v is not None and (math.isfinite(v) or (infinite and v == math.inf)) \
            and (v >= lo if integer or minimum is not None else v > lo) and (maximum is None or v <= maximum)
        if not ok:
            kind = "an integer" if integer else "a number"
            rng = f">= {lo}" if integer or minimum is not None else "> 0"
            raise argparse.ArgumentTypeError(f"must be {kind} {rng}"
                                             f"{f' and <= {maximum}' if maximum is not None else ''}, got {text!r}")
        return v

    convert.__name__ = what
    return convert


def common_options(p, dps_what="of the roots and designed values"):
    p.add_argument("--omega", default=str(PAPER_W), type=omega_arg,
                   help=f"excitation frequency w, rad/s (default {PAPER_W}); decimal text is read exactly "
                        f"(1e-30 to 1e30, at most {MAX_OMEGA_DIGITS} digits above and below its fraction p/q)")
    p.add_argument("--rotor-speed", default=None,
                   help=f"rotor speed Omega of the built-in helicopter, rad/s (default {PAPER_OMEGA}); "
                        "refused with --model")
    add_dps(p, what=dps_what)
    add_json(p)
    model_options(p)


def model_options(p):
    from ..io import FORMATS

    p.add_argument("--model", default=None, metavar="FILE",
                   help="a user model instead of the built-in helicopter: .toml (beam chains, springs, masses, "
                        "loads; or [matrices]), .npz (M, K, C, f, D_<n>), a directory of .mtx files, Nastran "
                        "DMIG cards (.pch, .bdf, .dat) or OP4 (.op4), an Abaqus <job>_STIF<n>.mtx/_MASS<n>.mtx "
                        "pair; --rotor-speed then does not apply (see antires_sym.io)")
    p.add_argument("--format", default=None, choices=tuple(FORMATS), dest="model_format",
                   help="the --model file's format (default: from its extension)")
    p.add_argument("--load", action="append", default=[], metavar="DOF[=F]",
                   help="a point load F (default 1) on DOF (a number or a label such as 1001:3), for a --model "
                        "file without a load (Nastran, Abaqus, matrices without f); repeatable")
    p.add_argument("--digits", type=positive_arg("--digits", integer=True, maximum=17), default=None, metavar="D",
                   help="round the binary floats of .npz/.mtx/binary OP4 models (and of UFF 58b FRFs) to D "
                        "significant digits before the exact conversion (default: each float converted exactly; "
                        "text values are exact)")
    p.add_argument("--allow-outside", action="store_true",
                   help="let a TOML model's [matrices] name files outside the model's folder")
    p.add_argument("--max-megabytes", type=positive_arg("--max-megabytes", infinite=True), default=None, metavar="MB",
                   help="refuse an exact solve of a large model whose result is estimated above MB "
                        "(default: $ANTIRES_MAX_MEGABYTES or 1024)")
    p.add_argument("--max-seconds", type=float, default=None, metavar="S",
                   help="refuse exact work estimated above S seconds of CPU time (default: $ANTIRES_MAX_SECONDS "
                        "or no limit); work estimated above a few seconds prints its estimate and its progress "
                        "on stderr")


ENGINE_HELP = ("exact engine: dense or banded (exact receptance columns, flint's dense solve or the fraction-free "
               "banded elimination), multimodular (Method 1 only: Delta and g_k modulo word-size primes, "
               "undamped narrow-band models), auto (default: the engine of least estimated time for the model's size, "
               "band and digits and the DOF asked for; dense below 120 DOF or when damped; --verbose prints every "
               "estimate); the engine used is printed on stderr and under 'engine' in --json")

RECEPTANCE_ENGINE_HELP = ("exact solver of the host's receptance columns: dense (flint's fmpq_mat.solve), banded "
                          "(fraction-free elimination in the band, undamped models) or auto (default: banded for a "
                          "narrow band of >= 120 DOF, else dense); the engine used is printed on stderr")


def engine_option(p, choices):
    """--engine: every engine of Method 1, or (Methods 2 and 3) the receptance solvers only."""
    p.add_argument("--engine", choices=choices, default="auto",
                   help=ENGINE_HELP if "multimodular" in choices else RECEPTANCE_ENGINE_HELP)
    if "multimodular" in choices:
        p.add_argument("--verbose", action="store_true",
                       help="print Method 1's engine choice and every engine's estimated CPU time on stderr")


def announce_estimates(args, s, mod, w, dofs, engine):
    """--verbose: every exact engine's estimate for Method 1 (the cost model of auto) and the one that runs."""
    if not getattr(args, "verbose", False):
        return
    from ..methods.modification import engine_estimates

    est = engine_estimates(s, mod, w, dofs)
    shown = ", ".join(f"{e} {work._duration(t)}" for e, t in est.items())
    why = "the least estimate" if getattr(args, "engine", "auto") == "auto" else "--engine"
    print(f"antires: engine estimates (CPU, this machine's model; {len(dofs)} DOF): {shown}; running {engine} "
          f"({why})", file=sys.stderr)


def announce_engine(args, s, engine):
    """The engine a command runs, on stderr (for a --model file, or an --engine given explicitly)."""
    if getattr(args, "model", None) is not None or getattr(args, "engine", "auto") != "auto":
        print(f"antires: engine: {engine}", file=sys.stderr)


def model_only(args, *options):
    """Refuse options that apply only to a --model file when there is none (they would be silently ignored)."""
    if getattr(args, "model", None) is not None:
        return
    for opt in options:
        value = getattr(args, opt.lstrip("-").replace("-", "_"), None)
        if value not in (None, False):
            raise InputError(f"{opt} applies to a --model file; the built-in helicopter is exact and has none")


def rotor_speed(args):
    """Omega (exact) for the built-in helicopter; None with a --model file, which has no rotor
    (an explicit --rotor-speed is then refused, not ignored)."""
    if getattr(args, "model", None) is not None:
        if getattr(args, "rotor_speed", None) is not None:
            raise InputError("--rotor-speed applies to the built-in helicopter; a --model file has no rotor")
        return None
    model_only(args, "--digits", "--allow-outside")
    text = args.rotor_speed if getattr(args, "rotor_speed", None) is not None else str(PAPER_OMEGA)
    return as_rational(text, "--rotor-speed", positive=True, bounded=True)


def omega(args):
    """--omega, exact and within the supported magnitudes."""
    return as_rational(args.omega, "--omega", positive=True, bounded=True)


def structure(args, Omega, *, announce=True):
    """The structure of a command: the --model file, or the built-in helicopter at Omega.

    For a large model the work expected of the exact receptance solve is
    reported on stderr before it starts, and refused above the limits
    (``announce=False``: a command whose engine does no such solve reports
    its own estimate).
    """
    if getattr(args, "model", None) is None:
        if getattr(args, "load", None):
            raise InputError("--load is for a --model file (or --frf) without a load; the built-in helicopter "
                             "has its rotor load")
        return helicopter(Omega)
    # one design frequency: a structural damping matrix K4 is C = K4 / w there (a sweep has none)
    w = None if getattr(args, "omega_range", None) else omega(args)
    s = model_file(args, w)
    if announce:
        announce_solve(args, s, omega(args), getattr(args, "engine", None))
    return s


def announce_solve(args, s, w, method=None):
    """Estimate (stderr) and check the exact receptance solve of a large model before it starts."""
    from ..engines import banded
    from ..impedance import impedance

    if s.N < banded.BANDED_MIN_N:
        return
    touched = {d for n in (getattr(args, "elements", None) or ()) for d in s.element(n).dofs}
    e = banded.check(impedance(s, w), 1 + (len(touched) or 8), args.max_megabytes,
                     what=f"Z(w) of {s.name} at w={w} rad/s",
                     method=method if method in ("dense", "banded") else None)
    if e.seconds < work.REPORT_SECONDS:  # a longer one was reported by the check
        print(f"antires: {s.name}: {e.describe()}", file=sys.stderr)


def model_file(args, w=None):
    """The --model file, read with --digits, --format and --load (``w``: the one design frequency, for a
    structural damping matrix K4, taken as C = K4 / w)."""
    from ..io import load_structure

    return load_structure(args.model, digits=args.digits, load=load_arg(args) or None,
                          format=getattr(args, "model_format", None), w=w,
                          allow_outside=getattr(args, "allow_outside", False))


def rotor(s, Omega):
    """(helicopter, Omega) for dp/dOmega on the built-in model; None for a --model file (no rotor)."""
    return (helicopter, Omega) if s.name.startswith("44-DOF helicopter") else None


def coeffs(poly):
    """Exact ascending coefficients as "p/q" strings."""
    return [str(c) if c.q != 1 else f"{c.p}/1" for c in to_flint(poly).coeffs()] or ["0/1"]


def print_roots(a, param, bound, which, dps, sens, design_lines, dof=None):
    """The text table of `alpha`/`beta`: each root with class and radius, its design, its
    sensitivity, then the poles (classes named as in Python: :data:`antires_sym.response.CLASSES`;
    a pole is realizable or non-realizable, ``bound`` says which values are)."""
    if not a.roots:
        k = "k" if dof is None else dof
        if a.response.numerator.degree() <= 0:
            print(f"    none: g_{k} is a nonzero constant, so no {param} makes DOF {k} antiresonant "
                  f"(the {'appendant' if param == 'beta' else 'modification'} changes only the denominator of "
                  f"x_{k})")
        else:
            print(f"    none: g_{k} has no root")
    for cr in a.roots:
        m = f" (multiplicity {cr.root.multiplicity})" if cr.root.multiplicity > 1 else ""
        print(f"    {param} = {cr.text:<{dps + 8}} {cr.cls}{m}  (+/- {mpmath.nstr(cr.root.radius, 2)})")
        for line in design_lines(cr):
            print(line)
        if id(cr) in sens and cr.cls == "antiresonance":
            print(sensitivity_line(sens[id(cr)], param))
    print(f"  poles (roots of Delta; the {which} structure resonates at w; realizable: {bound}):"
          if a.poles else f"  poles: none (Delta is a nonzero constant: the {which} structure does not resonate "
                          f"at w for any {param})")
    for p in a.poles:
        print(f"    {param} = {p.text:<{dps + 8}} {'realizable' if p.realizable else 'non-realizable'}")


def polynomial_json(a, dps):
    """The keys `alpha` and `beta` share: degrees, exact coefficients after cancellation, poles."""
    full, dr = a.full, a.response
    return {"rank": full.rank, "formal_degree": full.formal_degree, "degree": full.degree,
            "identically_zero": dr.identically_zero,
            "numerator": coeffs_json(dr.numerator, dps), "denominator": coeffs_json(dr.denominator, dps),
            "cancelled_factor": coeffs_json(dr.cancelled, dps),
            "poles": [root_json(p, dps) for p in a.poles]}


#: The quantity (antires_sym.units) of each defining value a design scales or reports.
QUANTITY_OF = {"EI": "EI", "EI1": "EI", "EI2": "EI", "m0": "mass_per_length", "k": "stiffness", "m": "mass",
               "c": "damping", "L": "length"}


def units_of(s):
    """The :class:`~antires_sym.units.Units` of a structure (``"none"`` when it declares none)."""
    from ..units import Units

    return Units.of(getattr(s, "units", None))


def designed_unit(s, name):
    """The unit of the defining value ``name`` (EI1, m0, k, m, ...) in the model's units; "" when none."""
    q = QUANTITY_OF.get(name)
    return units_of(s).name(q) if q else ""


def dof_text(s, k, given=None):
    """``DOF 31 (fuselage node 5 w)``: a DOF as given (its number, or the label the user typed) and its
    label when that says more; never ``DOF 1 (DOF 1)``."""
    labels = getattr(s, "labels", None) or ()
    lab = labels[k - 1] if 0 < k <= len(labels) else ""
    shown = str(given).strip() if given is not None else str(k)
    if not lab or lab in (shown, str(k), f"DOF {k}", f"DOF {shown}"):
        return f"DOF {shown}"
    return f"DOF {shown} ({lab})"


def with_unit(s, name, text):
    """``text`` followed by the unit of ``name`` in the model's units (nothing for a "none" model)."""
    u = designed_unit(s, name)
    return f"{text} {u}" if u else text


def emit(out, s=None, units=None):
    """Print a command's JSON object: ``"schema"`` and the model's ``"units"`` first, then ``out``."""
    import json

    u = units if units is not None else units_of(s)
    print(json.dumps({"schema": SCHEMA, "units": u.to_dict(), **out}, indent=2))


def print_identically_zero(args, s, w, dof, param):
    """A damped x_dof that is zero for every value of ``param`` (alpha or beta): every value is an exact
    antiresonance, said in words (exit 0, as for an undamped structure)."""
    text = f"x_{dof} is identically zero: DOF {dof} is antiresonant for every {param} (damped or not)"
    if args.json:
        emit({"parameter": param, "dof": dof, "model": s.name, "omega": num(w), "dps": args.dps,
              "identically_zero": True, "note": text}, s)
    else:
        print(text)
    return 0


def num(v, dps=15):
    """A value in JSON (:func:`antires_sym._numbers.value`): a number with its text, exact where it is;
    None stays None."""
    from .._numbers import value

    return None if v is None else value(v, dps=dps)


def coeffs_json(poly, dps=15):
    """Exact ascending coefficients, each a JSON number with its text and its exact ``p/q``."""
    from .._numbers import number

    return [number(c, dps=dps) for c in to_flint(poly).coeffs()] or [number(0, dps=dps)]


def root_value(r, dps):
    """A certified root in JSON: a number (exact ``p/q`` for a rational root) with the certified text."""
    from .._numbers import complex_number, number

    if r.is_real:
        out = number(r.exact if r.exact is not None else r.value, dps=dps)
        out["text"] = r.text
        return out
    out = complex_number(r.value, dps=dps)
    out["text"] = r.text
    return out


def root_json(cr, dps):
    r = cr.root
    out = {"value": root_value(r, dps), "class": cr.cls, "realizable": cr.realizable, "real": r.is_real,
           "multiplicity": r.multiplicity, "radius": num(r.radius, 3),
           "enclosure": ball(r)}
    if r.interval is not None:  # exact rational isolating interval of a real root
        out["interval"] = [num(r.interval[0], dps), num(r.interval[1], dps)]
    return out


def ball(r):
    """The root's Arb ball as text, with enough digits to show its radius (< 10^-dps relative)."""
    return r.enclosure.str(r.dps + 5, radius=True)


SENSITIVITY_MAX_N = 400
"""Above this many DOF `alpha` and `beta` skip the sensitivities: they need every DOF's numerator
of two responses (the load and a unit load at the DOF), which costs N times the design itself."""


def sensitivities(s, mod, w, dof, a, Omega, dps):
    """{id(classified root): RootSensitivity} for the non-cancelled roots of ``a`` (an Antiresonance).

    Empty, with a note on stderr, above :data:`SENSITIVITY_MAX_N` DOF.
    """
    from ..sensitivity import sensitivity

    if s.N > SENSITIVITY_MAX_N:
        print(f"antires: sensitivities skipped: {s.name} has {s.N} DOF (> {SENSITIVITY_MAX_N}); they need every "
              "DOF's numerator of two responses", file=sys.stderr)
        return {}
    sens = sensitivity(s, mod, w, dof, dps=min(dps, 15), rotor=rotor(s, Omega), response=a.full, roots=a.roots)
    return {id(rs.root): rs for rs in sens}


def wrap_items(lead, items, indent=None, width=100, sep=", "):
    """``lead`` and ``items`` joined by ``sep``, broken between whole items to fit ``width`` columns."""
    indent = " " * len(lead) if indent is None else indent
    lines, line = [], lead
    for k, item in enumerate(items):
        gap = "" if k == 0 else sep
        if k and len(line) + len(gap) + len(item) > width:
            lines.append(line + sep.rstrip())
            line, gap = indent, ""
        line += gap + item
    lines.append(line)
    return "\n".join(lines)


def sensitivity_line(rs, param):
    """One human line: the derivatives and how fragile the design is."""
    if rs.infinite:
        return "        sensitivity: infinite (a multiple root is not a differentiable function of the data)"
    def short(name):  # "EI1 of element 12" -> "EI1(e12)", "w" -> "w"
        return name.replace(" of element ", "(e").replace(" of ", "(") + (")" if " of " in name else "")

    shown = wrap_items("        sensitivity: ", [f"d{param}/d{short(d.name)} = {mpmath.nstr(d.value, 6)}"
                                                 for d in rs.derivatives]).lstrip()
    worst = max(rs.derivatives, key=lambda d: abs(d.logarithmic))
    what = "1 + alpha" if param == "alpha" else "beta"
    frag = float(abs(worst.logarithmic))
    note = "  FRAGILE" if frag > 10 else ""
    return (f"        {shown}\n        a 1 % change of {worst.name} changes {what} by "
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
    const = mpmath.nstr(mpmath.mpf(int(lc.p)) / int(lc.q), 6)
    return [f"  {label} = {const}" + "".join(f" * {p}" for p in parts)]  # a constant alone: no dangling "*"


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

    if getattr(args, "model", None) is None and getattr(args, "frf", None) is None \
            and getattr(args, "modes", None) is None:
        return FUSELAGE_DOFS
    return tuple(range(1, s.N + 1))


def load_arg(args):
    """--load DOF[=F] ...: {DOF token: F text}, the DOF still to be resolved on the model."""
    out = {}
    for text in getattr(args, "load", None) or ():
        dof, _, value = text.partition("=")
        if not dof.strip():
            raise InputError(f"--load {text!r}: expected DOF or DOF=F")
        if dof.strip() in out:
            raise InputError(f"--load: two loads on DOF {dof.strip()}")
        out[dof.strip()] = as_rational(value, f"--load {text!r}") if value.strip() else 1
    return out


def beam_options(p, required, max_elements=MAX_BEAM_ELEMENTS):
    add_beam(p, required=required, max_elements=max_elements)


def split_fields(text, what, n):
    parts = text.split(":")
    if len(parts) != n or not all(p.strip() for p in parts):
        raise InputError(f"{what} {text!r}: expected {n} fields separated by ':'")
    return parts


def dof_arg(s, text, what):
    """The 1-based host DOF of a DOF given as a number or a label (``1001:3``), checked on ``s``."""
    from ..errors import UnknownDOFError

    try:
        return s.dof_number(str(text))
    except UnknownDOFError as exc:
        raise UnknownDOFError(f"{what}: {exc}") from None


def beam_arg(s, args):
    """The --beam appendant, checked (ends are host nodes, n >= 1, EI and mass > 0)."""
    tokens = [t.strip() for t in re.split(r"[,:]", args.beam)]
    if len(tokens) == 8:  # four DOF labels node:dir
        tokens = [f"{tokens[i]}:{tokens[i + 1]}" for i in range(0, 8, 2)]
    if len(tokens) != 4 or not all(tokens):
        raise InputError(f"--beam {args.beam!r}: expected W1,T1:W2,T2, 2 fields (the two ends) separated by ':', "
                         "each two host DOF: numbers, or labels node:dir as in 1001:3,1001:5:1002:3,1002:5")
    d = [dof_arg(s, t, "--beam") for t in tokens]
    for opt, val in (("--EI", args.EI), ("--mass", args.mass)):
        if val is None:
            raise InputError(f"--beam needs {opt}")
    length = None if getattr(args, "length", None) is None else \
        as_rational(args.length, "--length", positive=True, bounded=True)
    if length is None and not getattr(s, "elements", ()):
        raise InputError(f"--beam on {s.name}: the host has no element table to measure the beam's length "
                         "between its ends; give --length L")
    lab = _dof_name(s)
    return appendant.beam(s, (d[0], d[1]), (d[2], d[3]), args.n_elements,
                          as_rational(args.EI, "--EI", positive=True, bounded=True),
                          as_rational(args.mass, "--mass", positive=True, bounded=True), args.mass_model,
                          length=length,
                          name=None if length is None else f"beam {lab(d[0])},{lab(d[1])}:{lab(d[2])},{lab(d[3])}")


def appendant_options(p, *, beam_required=False):
    """--beam (with its --EI, --mass, ...), --absorber, --spring, --point-mass: the appendant kinds."""
    beam_options(p, required=beam_required)
    p.add_argument("--absorber", action="append", default=[], metavar="DOF:K:M",
                   help="a spring-mass absorber (stiffness K, mass M) on host DOF; repeatable")
    p.add_argument("--spring", action="append", default=[], metavar="DOF[,DOF2]:K",
                   help="a spring K from host DOF to ground, or between two host DOF; repeatable")
    p.add_argument("--point-mass", action="append", default=[], metavar="DOF:M",
                   help="a point mass M on host DOF; repeatable")


def appendants_arg(s, args):
    """The appendants of --beam, --absorber, --spring and --point-mass, in that order.

    The values are the last ':'-separated fields, so a DOF may be a label
    (``--point-mass 1001:3:2.5`` is a mass 2.5 on DOF 1001:3).
    """
    apps = [beam_arg(s, args)] if getattr(args, "beam", None) else []
    lab = _dof_name(s)
    for text in args.absorber:
        d, k, m = _fields_from_right(text, "--absorber", 2)
        d = dof_arg(s, d, "--absorber")
        apps.append(appendant.absorber(d, k, m, name=f"absorber on DOF {lab(d)}"))
    for text in args.spring:
        ds, k = _fields_from_right(text, "--spring", 1)
        ds = [x.strip() for x in ds.split(",")]
        if len(ds) > 2 or not all(ds):
            raise InputError(f"--spring {text!r}: one or two host DOF, separated by ','")
        d = [dof_arg(s, x, "--spring") for x in ds]
        name = f"spring DOF {lab(d[0])}-{lab(d[1])}" if len(d) == 2 else f"spring DOF {lab(d[0])} to ground"
        apps.append(appendant.spring(d[0], k, d[1] if len(d) == 2 else None, name=name))
    for text in args.point_mass:
        d, m = _fields_from_right(text, "--point-mass", 1)
        d = dof_arg(s, d, "--point-mass")
        apps.append(appendant.point_mass(d, m, name=f"point mass on DOF {lab(d)}"))
    return apps


def _dof_name(s):
    """How an appendant's name shows a host DOF: its label when labels are node:component, else its number."""
    labels = getattr(s, "labels", None) or ()

    def name(d):
        text = labels[d - 1] if d <= len(labels) else ""
        return text if re.fullmatch(r"\d+:\d+", text) else str(d)
    return name


def _fields_from_right(text, what, n):
    """DOF part and the last ``n`` ':'-separated values of an appendant option."""
    parts = text.rsplit(":", n)
    if len(parts) != n + 1 or not all(p.strip() for p in parts):
        raise InputError(f"{what} {text!r}: expected {n + 1} fields separated by ':' (the DOF first)")
    return [p.strip() for p in parts]


def setup(args, *, announce=True):
    """(w, Omega, structure) of a command; Omega is None for a --model file."""
    w, Omega = omega(args), rotor_speed(args)
    return w, Omega, structure(args, Omega, announce=announce)


def frf_options(p):
    """--frf (measured FRFs as the host) and how its data are taken: for methods that need only receptances."""
    p.add_argument("--frf", default=None, metavar="FILE.uff",
                   help="measured FRFs (UFF dataset 58, ASCII, or 58b, binary) as the host instead of a model: "
                        "Methods 2 and 3 from the measured receptances R[i, j] only; --omega picks the line "
                        "(w / 2 pi within a relative 1e-6), --load the excited reference DOF")
    p.add_argument("--interpolate", choices=("nearest", "linear"), default=None,
                   help="--frf: when --omega is not a measured line, take the nearest line anyway, or "
                        "interpolate linearly in frequency (default: refuse)")
    p.add_argument("--reciprocity", action="store_true",
                   help="--frf: use R[j, i] for a missing R[i, j] (a reciprocal structure)")
    p.add_argument("--modes", default=None, metavar="FILE",
                   help="a modal model as the host instead of a model: eigenvalues w_r^2 and mass-normalised "
                        "shapes (.npz; UFF 55 .uff/.unv; Nastran OP2 .op2), optional modal damping and residual; "
                        "R(w) = sum phi_r phi_r^T / (w_r^2 - w^2 + 2 i zeta_r w_r w) + R_res at the DOF the "
                        "design touches, exact for the modes as given; --load the excited DOF (see "
                        "antires_sym.hosts.modal)")


def setup_host(args, columns=None, *, announce=True):
    """(w, Omega, s, host): the model and its Receptance, or the measured host of --frf.

    For --frf the host's DOF are the response DOF with every entry the
    design's boundary and the load need (``s`` is ``host.structure``).  The
    boundary is ``columns(view)``: the host DOF (1-based numbers on ``view``,
    a host over every DOF of the data, which resolves DOF numbers and labels
    as ``host.structure`` does) whose receptance columns the design needs; by
    default those of the appendant options (--beam, --absorber, --spring,
    --point-mass), read once against the data.  A command with other design
    options (``solve``) passes its own, then reads its options again against
    ``s``, whose DOF numbers are the host's.
    """
    from ..impedance import Receptance

    if getattr(args, "modes", None) is not None:
        return modes_host(args, columns)
    frf = getattr(args, "frf", None)
    if frf is None:
        w, Omega, s = setup(args, announce=announce)
        engine = getattr(args, "engine", "auto")  # --engine: the receptance solver (multimodular needs none)
        return w, Omega, s, Receptance(s, w, max_megabytes=getattr(args, "max_megabytes", None),
                                       method=engine if engine in ("dense", "banded") else "auto")
    if args.model is not None:
        raise InputError("give either --model or --frf, not both")
    if getattr(args, "rotor_speed", None) is not None:
        raise InputError("--rotor-speed applies to the built-in helicopter; --frf data have no rotor")
    model_only(args, "--allow-outside")
    w, Omega = omega(args), None
    from ..hosts.measured import MeasuredDOFs
    from ..io import load_frf

    rec = load_frf(frf, digits=args.digits).at(w, interpolate=args.interpolate)
    load = load_arg(args)
    if not load:
        raise InputError(f"--frf {frf}: give --load DOF[=F], the excited reference DOF of the design "
                         f"(DOF of the data: {', '.join(rec.dofs[:8])}{', ...' if len(rec.dofs) > 8 else ''})")
    view = MeasuredDOFs(rec, rec.dofs, args.reciprocity, list(load))
    dofs = columns(view) if columns is not None else [h for a in appendants_arg(view, args) for h in a.host_dofs]
    host = rec.host(load, columns=[rec.dofs[h - 1] for h in dofs], reciprocity=args.reciprocity)
    return w, Omega, host.structure, host


def modes_host(args, columns=None):
    """(w, None, s, host) of --modes: the modal host (:class:`antires_sym.hosts.modal.ModalReceptance`).

    Its DOF are every DOF of a small model (at most
    :data:`antires_sym.hosts.modal.ALL_ROWS`), else the DOF the design touches:
    the boundary (``columns(view)``, as for --frf), the load, and the DOF the
    command names (--dof, --target, --dofs).  Method 1 (--elements,
    --group), --locus and --band are refused by name.
    """
    from ..errors import UnknownDOFError
    from ..hosts.modal import _METHOD1, ALL_ROWS
    from ..io import load_modes

    for opt in ("frf", "model"):
        if getattr(args, opt, None) is not None:
            raise InputError(f"give either --{opt} or --modes, not both")
    if getattr(args, "elements", None) or any(opt == "--group" for opt, _ in getattr(args, "groups", None) or ()):
        raise InputError(f"--modes: {_METHOD1}")
    for opt, why in (("locus", "follows the design over a continuous range of w: give --target K@W"),
                     ("band", "checks the natural frequencies of the modified structure, from M and K, which a "
                              "modal model does not have")):
        if getattr(args, opt, None) is not None:
            raise InputError(f"--{opt} with --modes: it {why}")
    if getattr(args, "rotor_speed", None) is not None:
        raise InputError("--rotor-speed applies to the built-in helicopter; a modal model has no rotor")
    for opt in ("interpolate", "reciprocity"):
        if getattr(args, opt, None):
            raise InputError(f"--{opt} is for measured FRFs (--frf); a modal model is known at every w and "
                             "is symmetric")
    model_only(args, "--allow-outside")
    w = omega(args)
    model = load_modes(args.modes, digits=args.digits, max_megabytes=getattr(args, "max_megabytes", None))
    load = load_arg(args)
    if not load:
        raise InputError(f"--modes {args.modes}: give --load DOF[=F], the excited DOF of the design (DOF of the "
                         f"model: {', '.join(model.labels[:8])}{', ...' if model.n_dof > 8 else ''})")
    view = model.view()
    apps = None if columns is not None else appendants_arg(view, args)
    dofs = columns(view) if columns is not None else [h for a in apps for h in a.host_dofs]
    named = [getattr(args, "dof", None)] + [t.partition("@")[0] for t in getattr(args, "target", None) or ()] + \
        list(getattr(args, "dofs", None) or ())
    extra = []
    for t in named:
        if t is None or not isinstance(t, str):
            continue
        try:
            extra.append(view.dof_number(t.strip()))
        except UnknownDOFError:
            continue  # an interior DOF of an appendant, or a typo the command reports
    labels = model.labels
    rows = None
    if model.n_dof > ALL_ROWS:
        rows = list(dict.fromkeys([labels[d - 1] for d in dofs + extra] + [labels[model.index(d)] for d in load]))
        t = str(getattr(args, "dof", None) or "").strip()
        if t and t not in model._index and t.isdigit() and 1 <= int(t) <= model.n_dof:
            t = args.dof = labels[int(t) - 1]  # the model's DOF number: its label names it on the host
        if apps and t.isdigit() and len(rows) < int(t) <= len(rows) + len(apps[0].interior):
            raise InputError(f"--dof {t}: on this host of {len(rows)} DOF (the DOF the design touches) {t} is also "
                             f"an interior DOF of {apps[0].name}; give the model DOF labels that are not numbers")
    host = model.host(w, load, rows=rows, columns=[labels[d - 1] for d in dofs])
    return w, None, host.structure, host


def measured(host):
    """True for a host of measured data (--frf)."""
    return hasattr(host, "data") and hasattr(host, "reciprocity")


def frf_json(host):
    """The --frf block of the JSON output: the data and how exact the design is."""
    out = {"file": host.data.name, "conversion": host.data.conversion, "exactness": host.summary(),
           "reciprocity": host.reciprocity, "dofs": list(host.data.dofs),
           "load": {k: num(v) for k, v in host.load.items()}}
    if hasattr(host, "modal_json"):  # --modes: the host's DOF (not every DOF of the model) and the truncation
        out.update(dofs=list(host.structure.labels), modes=host.modal_json())
    return out


def dof_json(s, host, dof):
    """{"dof": number, "label": label} of a host DOF; for --frf the number is the data's (1-based)."""
    if measured(host) and dof <= s.N:
        lab = s.labels[dof - 1]
        return {"dof": host.data.dofs.index(lab) + 1, "label": lab}
    return {"dof": dof}


def json_rotor_speed(Omega):
    return num(Omega)


def dec(q, digits=15):
    return mpmath.nstr(mpmath.mpf(int(q.numerator)) / int(q.denominator), digits)


def number_text(v, digits, **kwargs):
    """``digits`` significant digits of a designed value: an mpmath number, or an exact rational (the
    design of a rational root), which ``mpmath.nstr`` alone would print as its whole fraction.

    >>> from sympy import QQ
    >>> number_text(QQ(2, 3), 5), number_text(mpmath.mpf(2) / 3, 5)
    ('0.66667', '0.66667')
    """
    if hasattr(v, "numerator") and hasattr(v, "denominator"):
        with mpmath.workdps(digits + 10):
            return mpmath.nstr(mpmath.mpf(int(v.numerator)) / int(v.denominator), digits, **kwargs)
    return mpmath.nstr(v, digits, **kwargs)

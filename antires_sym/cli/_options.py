"""The option types and option groups shared by the ``antires`` commands (re-exported by ``_common``).

argparse ``type`` converters (``--dps``, ``--omega``, positive numbers, DOF, beams, appendants, output files)
and the groups that add them (model, engine, appendant, ``--frf``/``--modes`` and ``--plot`` options); the
lists, ranges and DOF of the grammar are in :mod:`._grammar`.
"""

import argparse
import re

from ..errors import InputError, InvalidValueError
from ..methods import appendant
from ..models.helicopter import PAPER_OMEGA, PAPER_W
from ..rational import as_rational
from ._grammar import add_beam, add_dps, add_json

#: The most elements of a --beam appendant.  Its interior is solved exactly by the banded solver,
#: estimated first (500 elements: about 10 s, printed with its progress) and refused above
#: --max-seconds / --max-megabytes; this bound only keeps the matrices built before that estimate
#: small.
MAX_BEAM_ELEMENTS = 2000


def dps_arg(text):
    """argparse ``type`` of --dps: an integer 1..MAX_DPS (the message says the maximum)."""
    from ..roots import MAX_DPS

    d = int(text) if re.fullmatch(r"\s*\+?[0-9]{1,5}\s*", text) else None  # ASCII digits ("1_0" is not 10)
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


_ASCII_INTEGER = re.compile(r"[+-]?[0-9]+")
_ASCII_REAL = re.compile(r"[+-]?(?:(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?|inf|infinity|nan)", re.IGNORECASE)


def positive_arg(what, *, integer=False, minimum=None, maximum=None, infinite=False):
    """argparse ``type`` of a positive number (--max-megabytes, --points, --n-elements, ...), checked at parse."""
    import math

    def convert(text):
        try:
            # ASCII only: int() and float() also read "1_0" as 10 and Arabic-Indic or full-width digits
            if not (_ASCII_INTEGER if integer else _ASCII_REAL).fullmatch(text.strip()):
                raise ValueError(text)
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
    p.add_argument("--max-seconds", type=positive_arg("--max-seconds", infinite=True), default=None, metavar="S",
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


def load_arg(args):
    """--load DOF[=F] ...: {DOF token: F text}, the DOF still to be resolved on the model."""
    out = {}
    for text in getattr(args, "load", None) or ():
        dof, eq, value = text.partition("=")
        if not dof.strip():
            raise InputError(f"--load {text!r}: expected DOF or DOF=F")
        if eq and not value.strip():
            raise InputError(f"--load {text!r}: no force after '='; write DOF=F, or DOF alone for F = 1")
        if dof.strip() in out:
            raise InputError(f"--load: two loads on DOF {dof.strip()}")
        out[dof.strip()] = as_rational(value, f"--load {text!r}", bounded=True) if eq else 1
    if out and not any(out.values()):
        raise InvalidValueError(f"--load {' '.join(args.load)}: the load is zero: the structure is not excited")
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

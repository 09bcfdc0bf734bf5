"""Options, model set-up and printers shared by the ``antires`` commands.

The model and host set-up is here; the option types and groups are in :mod:`._options` and the printers in
:mod:`._printers`, and every command imports all of them from here.
"""

import sys

from .. import work
from .._numbers import EXACT_KEYS, TEXT_KEYS, numbers_in  # noqa: F401 - the one encoding, used by every command
from ..errors import InputError
from ..models.helicopter import PAPER_OMEGA, helicopter
from ..rational import as_rational
from ._grammar import DPS, SCHEMA, Parser, add_beam, add_dps, add_json  # noqa: F401  (Parser: the commands' parser)
from ._options import (  # noqa: F401 - the commands import these from _common
    ENGINE_HELP,
    MAX_BEAM_ELEMENTS,
    MAX_OMEGA_DIGITS,
    RECEPTANCE_ENGINE_HELP,
    appendant_options,
    appendants_arg,
    beam_arg,
    beam_options,
    common_options,
    dof_arg,
    dps_arg,
    engine_option,
    frf_options,
    load_arg,
    model_options,
    omega_arg,
    output_file,
    plot_option,
    positive_arg,
    split_fields,
)
from ._printers import (  # noqa: F401 - the commands import these from _common
    QUANTITY_OF,
    ball,
    coeffs,
    coeffs_json,
    dec,
    designed_unit,
    dof_json,
    dof_text,
    emit,
    factor_lines,
    frf_json,
    json_rotor_speed,
    measured,
    num,
    number_text,
    polynomial_json,
    print_identically_zero,
    print_roots,
    root_json,
    root_value,
    sensitivity_line,
    shown_dofs,
    units_of,
    with_unit,
    wrap_items,
    write_plot,
)


def announce_estimates(args, s, mod, w, dofs, engine):
    """--verbose: every exact engine's estimate for Method 1 (the cost model of auto) and the one that runs."""
    if not getattr(args, "verbose", False):
        return
    from ..engines import banded
    from ..methods.modification import _engine_costs

    est = _engine_costs(s, mod, w, dofs, every=True)
    limit = work.current_limits()[1]
    shown = ", ".join(f"{e} {work._duration(t)} {mb:.0f} MB" if mb >= 10 else f"{e} {work._duration(t)} {mb:.3g} MB"
                      for e, (t, mb) in est.items())  # a small model's estimate is not "0 MB"
    over = [e for e, (_, mb) in est.items() if mb > limit and e != engine]
    if getattr(args, "engine", "auto") != "auto":
        why = "--engine"
    elif s.N < banded.BANDED_MIN_N and not s.damped:
        why = f"auto takes dense below {banded.BANDED_MIN_N} DOF"
    else:
        why = "the least estimate"
    print(f"antires: engine estimates (CPU and peak memory, this machine's model; {len(dofs)} DOF): {shown}; "
          f"running {engine} ({why})" +
          (f"; over the memory limit of {limit:g} MB, not chosen: {', '.join(over)}" if over else "") +
          (f"; {engine} is over the memory limit of {limit:g} MB too: refused" if est.get(engine, (0, 0))[1] > limit
           else ""),
          file=sys.stderr)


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


def setup(args, *, announce=True):
    """(w, Omega, structure) of a command; Omega is None for a --model file."""
    w, Omega = omega(args), rotor_speed(args)
    return w, Omega, structure(args, Omega, announce=announce)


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
    if getattr(args, "avoid", None):  # was ignored: "no natural frequency there" said of designs with one there
        raise InputError("--avoid with --modes: it counts the natural frequencies of the modified structure, from "
                         "M and K, which a modal model does not have")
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

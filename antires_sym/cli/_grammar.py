"""The grammar of the ``antires`` command line: one spelling and one parser of every shared option.

Every command builds its options from the ``add_*`` helpers here and reads their values with the
functions here; no command redefines them.  The grammar (README, "Command line"):

- **lists** of elements or DOF: ``12,19``, ``12 19`` and ranges ``11-20``, mixed at will
  (``--elements 11-13,19``); a DOF list may hold labels (``--dofs 1001:3 1002:3``);
- **a DOF**: its 1-based number or its label (``1001:3``, node 1001 component 3 of a file
  model), echoed as given;
- **a frequency range**: ``LO:HI`` (rad/s, decimal text read exactly), the one form of
  ``--range``, ``--omega-range``, ``--rotor-speed-range`` and ``--locus``;
- **the target DOF** is ``--dof`` in every command (``solve`` also takes ``--target K[@W]``,
  its multi-target spelling, of which ``--dof`` is a synonym);
- **appendants** (``--beam W1,T1:W2,T2`` with ``--EI``, ``--mass``, ``--n-elements``,
  ``--mass-model``, ``--length``; ``--absorber DOF:K:M``, ``--spring DOF[,DOF2]:K``,
  ``--point-mass DOF:M``) are spelled the same in every command; ``search``'s base designs
  reuse ``--EI``, ``--mass``, ``--n-elements`` for its beams;
- **defaults**: ``--dps`` :data:`DPS`, ``--workers`` :data:`WORKERS` (serial), ``--property``
  :data:`PROPERTY`, each stated in ``--help``.

Old spellings (:data:`RENAMED`, two-value ranges ``--range LO HI``) keep working for one release
with a one-line note on stderr.

>>> int_list(["11-13,19", "21"], "--elements")
(11, 12, 13, 19, 21)
>>> dof_items(["23-25", "1001:3"])
('23', '24', '25', '1001:3')
>>> frequency_range("0:100", "--range")
('0', '100')
"""

import argparse
import re
import sys

#: The version of the JSON output, under ``"schema"`` in every ``--json`` object.
SCHEMA = "antires/1"
#: Default significant digits of every printed result (``paper``'s ``--dps`` is its working precision).
DPS = 15
#: Default local worker processes of ``sweep`` and ``search``: 0, serially in this process (``auto``: one per core).
WORKERS = 0
#: Default property scaled by ``(1 + alpha)``.
PROPERTY = "stiffness"
#: The release in which the old spellings go.
REMOVED_IN = "0.3"
#: The longest range ``A-B`` of a list (a guard against ``1-1000000000``).
MAX_LIST = 100_000

#: Old option spellings -> new ones, per command (the value grammar is the same).
RENAMED = {
    "solve": {"--group": "--elements"},
    "search": {"--elements-from": "--elements", "--base-EI": "--EI", "--base-m0": "--mass",
               "--beam-elements": "--n-elements", "--base-mass": "--base-point-mass"},
}
#: Options whose value is a range ``LO:HI`` (the old form was two values ``LO HI``).
RANGES = ("--range", "--omega-range", "--rotor-speed-range")

_SPAN = re.compile(r"^([0-9]+)\s*-\s*([0-9]+)$")  # ASCII digits (\d is any Unicode digit)


def note(old, new):
    """The one-line note of an old spelling, on stderr."""
    print(f"antires: note: {old} is now {new}; the old spelling goes in {REMOVED_IN}", file=sys.stderr)


class HelpFormatter(argparse.HelpFormatter):
    """Descriptions wrapped; the epilog's example lines (indented) kept as written."""

    def _fill_text(self, text, width, indent):
        out = []
        for para in text.split("\n\n"):
            if "\n" in para or para.startswith("  "):
                out.append("\n".join(indent + line for line in para.splitlines()))
            else:
                out.append(super()._fill_text(para, width, indent))
        return "\n\n".join(out)


class Parser(argparse.ArgumentParser):
    """argparse with the house rules: no abbreviated options (``--jso`` is not ``--json``), usage
    errors as :class:`~antires_sym.errors.UsageError` (``main`` reports them, exit status 2),
    negative numbers in any notation (``--EI -3e7``, ``--poly -2,0,1``) taken as values, not
    options, and the old spellings (:data:`RENAMED`, ``--range LO HI``) rewritten with a note."""

    def __init__(self, *args, renamed=None, **kwargs):
        kwargs.setdefault("allow_abbrev", False)
        kwargs.setdefault("formatter_class", HelpFormatter)
        super().__init__(*args, **kwargs)
        self._renamed = dict(renamed or {})
        # argparse's own pattern (-1, -1.5) misses -3e7 and -2,0,1; no option of antires starts with a digit
        self._negative_number_matcher = re.compile(r"^-\.?[0-9]")

    def error(self, message):
        from ..errors import UsageError

        exc = UsageError(message)
        exc.parser = self
        raise exc

    def parse_known_args(self, args=None, namespace=None):
        if args is not None and (self._renamed or any(a in RANGES for a in args)):
            args = rewrite(list(args), self._renamed)
        return super().parse_known_args(args, namespace)


def rewrite(argv, renamed):
    """``argv`` with old spellings replaced by the new ones, each noted once on stderr."""
    out, i, noted = [], 0, set()
    while i < len(argv):
        a = argv[i]
        if a == "--":
            out.extend(argv[i:])
            break
        name, eq, value = a.partition("=")
        if name in renamed:
            if name not in noted:
                note(name, renamed[name])
                noted.add(name)
            a = renamed[name] + eq + value
            name = renamed[name]
        if name in RANGES and not eq and i + 2 < len(argv) and ":" not in argv[i + 1] \
                and _value(argv[i + 1]) and _value(argv[i + 2]):
            if name not in noted:
                note(f"{name} LO HI", f"{name} LO:HI")
                noted.add(name)
            out.extend([a, f"{argv[i + 1]}:{argv[i + 2]}"])
            i += 3
            continue
        out.append(a)
        i += 1
    return out


def _value(token):
    """A token that is a value, not an option (negative numbers are values)."""
    return not token.startswith("-") or bool(re.match(r"^-\.?[0-9]", token))


def examples(*lines):
    """An epilog: ``examples:`` and the command lines, kept as written by :class:`HelpFormatter`."""
    return "examples:\n" + "\n".join(f"  {line}" for line in lines)


# -- lists ---------------------------------------------------------------------------------------

def _items(values):
    for v in values if isinstance(values, (list, tuple)) else [values]:
        for part in str(v).split(","):
            if part.strip():
                yield part.strip()


def _span(item, option):
    m = _SPAN.match(item)
    if not m:
        return None
    lo, hi = int(m.group(1)), int(m.group(2))
    if hi < lo:
        raise argparse.ArgumentTypeError(f"{option} {item!r}: the range runs downwards (write {hi}-{lo})")
    if hi - lo >= MAX_LIST:
        raise argparse.ArgumentTypeError(f"{option} {item!r}: a range of at most {MAX_LIST} numbers")
    return range(lo, hi + 1)


def int_list(values, option):
    """Element numbers of a list ``12,19`` / ``12 19`` / ``11-20`` (order kept)."""
    out = []
    for item in _items(values):
        span = _span(item, option)
        if span is not None:
            out.extend(span)
            continue
        try:
            if not re.fullmatch(r"[+-]?[0-9]+", item):  # ASCII digits: int() also reads "1_0" as 10
                raise ValueError(item)
            out.append(int(item))
        except ValueError:
            raise argparse.ArgumentTypeError(f"{option} {item!r}: expected element numbers, as in 12,19 or 12 19 "
                                             "or a range 11-20") from None
    if not out:
        raise argparse.ArgumentTypeError(f"{option}: expected at least one number")
    return tuple(out)


def dof_items(values, option="--dof"):
    """The DOF of a list, as text (numbers, labels; ranges ``23-44`` expanded), duplicates dropped."""
    out = []
    for item in _items(values):
        span = _span(item, option)
        out.extend(str(k) for k in span) if span is not None else out.append(item)
    return tuple(dict.fromkeys(out))


class Elements(argparse.Action):
    """``--elements 12,19`` / ``12 19`` / ``11-20``: a tuple of element numbers."""

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("nargs", "+")
        super().__init__(*args, **kwargs)

    def __call__(self, parser, namespace, values, option_string=None):
        try:
            setattr(namespace, self.dest, int_list(values, option_string))
        except argparse.ArgumentTypeError as exc:
            raise argparse.ArgumentError(self, str(exc)) from None


class Dofs(argparse.Action):
    """``--dofs 23-44`` / ``31,33`` / ``31 33`` / labels / ``all``; repeated options add up."""

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("nargs", "+")
        super().__init__(*args, **kwargs)

    def __call__(self, parser, namespace, values, option_string=None):
        try:
            items = dof_items(values, option_string)
        except argparse.ArgumentTypeError as exc:
            raise argparse.ArgumentError(self, str(exc)) from None
        if not items:  # '' or ',': was every DOF (attach), or an API message (zeros)
            raise argparse.ArgumentError(self, f"{option_string} {' '.join(map(repr, values))}: expected at least one "
                                               "DOF (numbers, labels, ranges 23-44, or all)")
        old = getattr(namespace, self.dest, None) or ()
        setattr(namespace, self.dest, tuple(dict.fromkeys((*old, *items))))


def resolve_dofs(s, items, option):
    """The 1-based DOF numbers of a DOF list on structure ``s`` (each checked, named in the error).

    ``all`` (alone) is every DOF, 1 .. N; on a model with a DOF labelled ``all`` it is refused as
    ambiguous, naming both readings."""
    from ..errors import InputError
    from ._common import dof_arg

    items = tuple(items)
    if any(str(t).strip().lower() == "all" for t in items):
        if len(items) > 1:
            raise InputError(f"{option} all means every DOF: give it alone, not with {', '.join(map(str, items))}")
        if any(str(lab).strip().lower() == "all" for lab in s.labels):
            raise InputError(f"{option} all is ambiguous on {s.name}: every DOF, or the DOF labelled 'all'; "
                             f"give numbers (1-{s.N}) instead")
        return tuple(range(1, s.N + 1))
    return tuple(dict.fromkeys(dof_arg(s, t, option) for t in items))


# -- ranges --------------------------------------------------------------------------------------

def frequency_range(text, option):
    """``LO:HI`` -> ``(lo, hi)`` texts (read exactly later; rad/s)."""
    from ._common import omega_arg

    lo, sep, hi = str(text).partition(":")
    if not sep or not lo.strip() or not hi.strip() or ":" in hi:
        raise argparse.ArgumentTypeError(f"{option} {text!r}: expected LO:HI (rad/s), e.g. 0:100")
    # each end bounded as --omega is (its digits), at parse time; a 0 end (from 0) is kept as it is
    return tuple(x if x == "0" else omega_arg(x) for x in (lo.strip(), hi.strip()))


def range_type(option):
    """argparse ``type`` of a ``LO:HI`` option."""
    def convert(text):
        return frequency_range(text, option)
    convert.__name__ = option.lstrip("-")
    return convert


def add_range(p, option="--range", *, help, required=False, group=None):
    """A frequency range ``LO:HI`` (the old two-value spelling is rewritten with a note)."""
    (group or p).add_argument(option, type=range_type(option), default=None, metavar="LO:HI", required=required,
                              help=help)


# -- the shared options --------------------------------------------------------------------------

def add_elements(p, *, required=False, help=None):
    p.add_argument("--elements", action=Elements, required=required, default=None, metavar="E",
                   help=help or "element numbers modified together (paper Fig. 1 numbering): 12,19 or 12 19, "
                                "ranges 11-20")


def add_dof(p, *, required=True, help=None):
    """The one target (or response) DOF: a number or a label."""
    p.add_argument("--dof", required=required, default=None, metavar="K",
                   help=help or "DOF to make antiresonant: its 1-based number (as in the paper) or its label "
                                "(such as 1001:3)")


def add_dofs(p, option="--dofs", *, required=False, help):
    p.add_argument(option, action=Dofs, required=required, default=None, metavar="D", help=help)


def add_property(p, choices=("stiffness", "mass"), *, help=None):
    p.add_argument("--property", choices=choices, default=PROPERTY,
                   help=help or f"scale EI (stiffness) or the mass per length (mass) by 1 + alpha "
                                f"(default {PROPERTY})")


def add_dps(p, *, what="of the results"):
    from ._common import dps_arg

    p.add_argument("--dps", type=dps_arg, default=DPS, metavar="D",
                   help=f"significant digits {what} (default {DPS})")


def add_json(p):
    p.add_argument("--json", action="store_true",
                   help=f"print one JSON object (schema {SCHEMA}, antires_sym/schemas) instead of text")


def workers_arg(text):
    """argparse ``type`` of --workers: an integer >= 0, or ``auto`` (one per core: None)."""
    if str(text).strip().lower() == "auto":
        return None
    from ..executor import max_workers
    from ._common import positive_arg

    return positive_arg("--workers", integer=True, minimum=0, maximum=max_workers())(text)


def add_workers(p, group=None):
    from ..executor import workers_help

    (group or p).add_argument("--workers", type=workers_arg, default=WORKERS, metavar="N",
                              help=f"local worker processes: N, or auto (one per core); default {WORKERS}: serially, "
                                   f"in this process ({workers_help()})")


def add_beam(p, *, required=False, max_elements, beam=True, length=True, defaults=(None, None), group=None):
    """--beam and its --EI, --mass, --n-elements, --mass-model, --length (values in the model's units).

    ``beam=False``: the command spells --beam itself (``solve``: one parameter per --beam);
    ``defaults``: the (EI, m0) of a base design (``search``)."""
    from .. import fe
    from ._common import positive_arg

    g = group or p
    if beam:
        g.add_argument("--beam", required=required, metavar="W1,T1:W2,T2",
                       help="host (w, theta) DOF of the beam's two end nodes, e.g. 29,30:37,38 (paper Fig. 4); "
                            "DOF labels are written node:dir, e.g. 1001:3,1001:5:1002:3,1002:5")
    if length:
        g.add_argument("--length", default=None, metavar="L",
                       help="the beam's length (the model's length unit: ft on the helicopter), for a host "
                            "without an element table; default the host's distance between the two nodes")
    ei, m0 = defaults
    g.add_argument("--n-elements", type=positive_arg("--n-elements", integer=True, maximum=max_elements),
                   default=4, metavar="N", help=f"beam elements (default 4, at most {max_elements})")
    g.add_argument("--EI", default=ei,
                   help="beam bending stiffness EI in the model's units (lb ft^2 on the helicopter; decimal text, "
                        "read exactly)" + (f"; default {ei}" if ei else ""))
    g.add_argument("--mass", default=m0, metavar="M0",
                   help="beam mass per length m0 in the model's units (slug/ft on the helicopter)"
                        + (f"; default {m0}" if m0 else ""))
    g.add_argument("--mass-model", choices=fe.MASS_MODELS, default="consistent",
                   help="beam mass matrix (default consistent, as the paper's Table 1)")

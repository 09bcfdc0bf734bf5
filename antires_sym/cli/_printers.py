"""The printers shared by the ``antires`` commands (re-exported by ``_common``): root tables, units,
sensitivities and factor lines as text, and the JSON encodings of roots, polynomials, DOF and ``--frf`` data;
``--plot`` files.
"""

import sys

import mpmath

from ..roots import to_flint
from ._grammar import SCHEMA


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
    label when that says more; never ``DOF 1 (DOF 1)``; a number typed with leading zeros is shown as
    the number (``DOF 31``, not ``DOF 0031``)."""
    labels = getattr(s, "labels", None) or ()
    lab = labels[k - 1] if 0 < k <= len(labels) else ""
    shown = str(given).strip() if given is not None else str(k)
    if shown != lab and shown.isdecimal():
        shown = str(k)  # a number as typed ("0031") is the DOF's number, not its name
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

"""The paper's numerical examples (docs/model.md §3): printed values beside computed ones.

The model is built literally as docs/model.md §2 states it; nothing is tuned to the
printed numbers.  Each example returns :class:`PaperRow` records: the quantity,
the value printed in the paper (rounded as printed), the value this package
computes, their difference, and a note on the cause where it is known.
"""

from dataclasses import asdict, dataclass

import mpmath

from .display import Result, html_table
from .fe import MASS_MODELS
from .methods.modification import Modification, antiresonance
from .models.helicopter import PAPER_OMEGA, PAPER_W, helicopter
from .rational import as_rational

__all__ = ["PaperRow", "fig5", "fig6", "fig6_sensitivity", "fig7", "fig8", "paper_beam", "reproduce",
           "format_table"]


@dataclass(frozen=True, repr=False)
class PaperRow(Result):
    """One line of the paper-versus-computed table."""

    figure: str
    quantity: str
    printed: str
    computed: str
    difference: str
    note: str = ""

    def to_dict(self):
        return asdict(self)

    def _summary(self):
        return f"{self.figure} {self.quantity}: paper {self.printed}, computed {self.computed}"

    def _row(self):
        return {"figure": self.figure, "quantity": self.quantity, "paper": self.printed, "computed": self.computed,
                "difference": self.difference, "note": self.note}


class PaperReport(list):
    """The rows of :func:`reproduce`: a list of :class:`PaperRow` that shows itself as a table."""

    def __repr__(self):
        return f"<PaperReport {len(self)} rows: Figs. {', '.join(sorted({r.figure for r in self}))}>"

    def _repr_pretty_(self, p, cycle):
        p.text(repr(self))

    def _repr_html_(self):
        return html_table([r._row() for r in self], caption="the paper's values beside the computed ones")

    def __str__(self):
        return format_table(self)

    def to_dict(self):
        return {"rows": [r.to_dict() for r in self]}

    def to_frame(self):
        from .display import frame

        return frame([r._row() for r in self])


def _num(x, digits=6):
    return mpmath.nstr(x, digits)


def fig6(dps=30, structure=None, w=PAPER_W):
    """Fig. 6: Method 1, EI of elements 12 and 19, DOF 31 antiresonant.

    Printed: stiffness reduced by 76 % (alpha ~ -0.76); DOF 35 antiresonant by
    symmetry; DOF 23 and 27 amplified.
    """
    s = structure if structure is not None else helicopter(PAPER_OMEGA)
    mod = Modification((12, 19), "stiffness")
    a = antiresonance(s, mod, 31, w, dps=dps)
    best = a.best()
    rows = []
    with mpmath.workdps(dps):
        printed = mpmath.mpf("-0.76")
        diff = best.value - printed
        rows.append(PaperRow(
            "Fig. 6", "alpha (EI of elements 12, 19 scaled by 1 + alpha; DOF 31 antiresonant)",
            "-0.76", _num(best.value, 8), _num(diff, 3),
            "within the printed rounding (76 %, to 1 %)" if abs(diff) <= mpmath.mpf("0.005")
            else "outside the printed rounding (76 %, to 1 %)"))
        others = [r for r in a.realizable if r is not best]
        if others:
            rows.append(PaperRow(
                "Fig. 6", "other realizable roots of g_31", "(not mentioned)",
                ", ".join(_num(r.value, 8) for r in others), "-",
                "also alpha > -1, but a reduction of more than 99 %; the paper reports the root nearest alpha = 0"))
        cancelled = [r for r in a.roots if r.cls == "cancelled"]
        if cancelled:
            rows.append(PaperRow(
                "Fig. 6", "roots of g_31 shared with Delta (cancelled)", "(not discussed)",
                ", ".join(_num(r.value, 8) for r in cancelled), "-",
                "g_31 = 0 there too, but so is Delta: the modified structure resonates; not an antiresonance"))
        y = a.full.evaluate(best.value, dps)
        x0 = a.full.evaluate(0, dps)
        rows.append(PaperRow(
            "Fig. 6", "abs(x_35) at that alpha (DOF 35 antiresonant by symmetry)", "0",
            _num(abs(y[34]), 3), _num(abs(y[34]), 3),
            f"zero to the working precision ({dps} digits); g_35 == g_31 exactly"
            if a.full.g[34] == a.full.g[30] else f"zero to the working precision ({dps} digits)"))
        amp = ", ".join(f"DOF {k}: x{_num(abs(y[k - 1]) / abs(x0[k - 1]), 3)}" for k in (23, 27))
        rows.append(PaperRow(
            "Fig. 6", "abs(x_mod)/abs(x_orig) at DOF 23, 27", "amplified (> 1)", amp, "-",
            "both amplified, as printed" if all(abs(y[k - 1]) > abs(x0[k - 1]) for k in (23, 27))
            else "not both amplified: differs from the paper"))
        for _, name, base, value in a.designs[a.realizable.index(best)][1][:1]:
            base = mpmath.mpf(int(base.numerator)) / int(base.denominator)
            rows.append(PaperRow(
                "Fig. 6", f"{name} of elements 12 and 19 after the change (lb ft^2)",
                mpmath.nstr(base * (1 + printed), 6, max_fixed=15), _num(value, 8),
                _num(value - base * (1 + printed), 3),
                "printed value derived from alpha = -0.76"))
    return rows


# -- Figs. 5, 7, 8: the beam attached to fuselage DOF 29,30 and 37,38 --------------------

BEAM_ENDS = ((29, 30), (37, 38))
"""The attached beam's end nodes (w, theta) on the fuselage (paper Fig. 4); 16 ft apart."""
BEAM_ELEMENTS = 4
BEAM_EI = "3e7"
FIG5_MASS = "0.5"
FIG78_MASS = "1"
SENSITIVITY_STEP = "1/1000"
"""delta of the central difference (beta(w + delta) - beta(w - delta)) / (2 delta), rad/s."""


def paper_beam(structure, mass, mass_model="consistent", EI=BEAM_EI):
    """The paper's attached beam (Fig. 4): 4 elements between fuselage nodes 29,30 and 37,38."""
    from .methods.appendant import beam

    return beam(structure, *BEAM_ENDS, BEAM_ELEMENTS, EI, mass, mass_model)


def _f(x):
    return float(x)


def _model_label(model):
    return "literal: consistent" if model == "consistent" else f"variant: {model}"


def _setup(structure, w, host):
    from .impedance import Receptance

    s = structure if structure is not None else helicopter(PAPER_OMEGA)
    if host is None or host.structure is not s or host.w != w:
        host = Receptance(s, w)
    return s, host


def fig5(dps=30, structure=None, w=PAPER_W, host=None):
    """Fig. 5: the beam (EI = 3e7, m0 = 0.5) attached; percent reduction over the fuselage DOF.

    Printed: reductions from 6 % to 56 %, one DOF increases by 5 %.
    """
    from .impedance import Receptance
    from .methods.appendant import couple
    from .methods.design import reduction
    from .models.helicopter import FUSELAGE_DOFS

    s, host = _setup(structure, w, host)
    rows = []
    for model in MASS_MODELS:
        r = couple(host, [paper_beam(s, FIG5_MASS, model)])
        rep = reduction(r.x0, r.x, FUSELAGE_DOFS, s.labels, dps=dps)
        red = [x for x in rep if x.status == "reduced"]
        lo, hi = min(red, key=lambda x: x.percent), max(red, key=lambda x: x.percent)
        inc = [x for x in rep if x.increased]
        rows.append(PaperRow(
            "Fig. 5", f"range of reductions over DOF 23-44 ({_model_label(model)} beam mass)", "6 % ... 56 %",
            f"{_f(lo.percent):.1f} % (DOF {lo.dof}) ... {_f(hi.percent):.1f} % (DOF {hi.dof})",
            f"{_f(lo.percent) - 6:+.1f}, {_f(hi.percent) - 56:+.1f} points",
            "the printed figures are rounded to 1 %" if model == "consistent" else ""))
        inc_text = ", ".join(f"DOF {x.dof}: +{-_f(x.percent):.1f} %" if x.percent is not None
                             else f"DOF {x.dof}: from zero" for x in inc) or "none"
        diff = f"{-_f(inc[0].percent) - 5:+.1f} points" if len(inc) == 1 and inc[0].percent is not None else "-"
        rows.append(PaperRow(
            "Fig. 5", f"DOF with an increase ({_model_label(model)} beam mass)", "one DOF, +5 %", inc_text, diff,
            "DOF 33, the node midway between the beam's ends" if [x.dof for x in inc] == [33] else ""))
        if model == "consistent":
            zero = [x.dof for x in rep if x.status == "both zero"]
            if zero:
                rows.append(PaperRow(
                    "Fig. 5", "DOF with zero response before and after", "(not discussed)",
                    ", ".join(f"DOF {k}" for k in zero), "-",
                    "x = 0 exactly by the symmetry about DOF 33 (a rotation at the plane of symmetry): "
                    "no percentage is defined"))
            step = as_rational("1/10")
            shifted = []
            for ws in (w - step, w + step):
                rs = couple(Receptance(s, ws), [paper_beam(s, FIG5_MASS, model)])
                (x33,) = reduction(rs.x0, rs.x, (33,), dps=dps)
                shifted.append(f"{-_f(x33.percent):+.1f} % at w = {_f(ws):g}")
            rows.append(PaperRow(
                "Fig. 5", "change at DOF 33 for w = 60 -/+ 0.1 rad/s (literal)", "-", ", ".join(shifted), "-",
                "DOF 33 is near an antiresonance of the coupled structure (Fig. 7): its percentage "
                "is very sensitive to w and to the beam's mass model, the others are not"))
    return rows


def _beta_design(s, host, dof, model, w, dps):
    from .methods.design import design_appendant

    return design_appendant(s, paper_beam(s, FIG78_MASS, model), dof, w, dps=dps, receptance=host)


def _sensitivity(s, dof, model, w, dps):
    """d beta / d w at w by the central difference of two exact designs at w -/+ delta."""
    from .methods.design import design_appendant

    delta = as_rational(SENSITIVITY_STEP)
    b = paper_beam(s, FIG78_MASS, model)
    lo, hi = (design_appendant(s, b, dof, wq, dps=dps).best().value for wq in (w - delta, w + delta))
    with mpmath.workdps(dps):
        return (hi - lo) / (2 * (mpmath.mpf(int(delta.numerator)) / int(delta.denominator)))


def _fig_beta(fig, dof, printed_beta, printed_EI, printed_m0, dps, structure, w, host):
    s, host = _setup(structure, w, host)
    rows = []
    with mpmath.workdps(dps):
        pb, pEI, pm = (mpmath.mpf(t) for t in (printed_beta, printed_EI, printed_m0))
        found = {model: _beta_design(s, host, dof, model, w, dps) for model in MASS_MODELS}
        betas = {model: a.best().value for model, a in found.items()}
        closest = min(MASS_MODELS, key=lambda m: abs(betas[m] - pb))
        lit = found["consistent"]
        best = lit.best()
        b = best.value
        rel = (b - pb) / pb * 100
        rows.append(PaperRow(
            fig, f"beta (beam scaled by beta, base EI = 3e7, m0 = 1; DOF {dof} antiresonant; literal: consistent)",
            printed_beta, _num(b, 8), f"{_num(b - pb, 3)} ({_f(rel):+.2f} %)",
            f"closest mass-model variant: {closest} ({_f((betas[closest] - pb) / pb * 100):+.2f} %)"))
        rows.append(PaperRow(fig, "designed EI = beta x 3e7 (lb ft^2; literal)", printed_EI,
                             mpmath.nstr(b * 30000000, 6), mpmath.nstr(b * 30000000 - pEI, 3), ""))
        rows.append(PaperRow(fig, "designed m0 = beta x 1 (slug/ft; literal)", printed_m0,
                             _num(b, 6), _num(b - pm, 3), ""))
        for model in MASS_MODELS[1:]:
            v = betas[model]
            rows.append(PaperRow(
                fig, f"beta ({_model_label(model)} beam mass)", printed_beta,
                f"{_num(v, 8)} (EI {mpmath.nstr(v * 30000000, 6)}, m0 {_num(v, 6)})",
                f"{_num(v - pb, 3)} ({_f((v - pb) / pb * 100):+.2f} %)", ""))
        others = [r for r in lit.realizable if r is not best]
        if others:
            rows.append(PaperRow(fig, f"other realizable roots of g_{dof} (literal)", "(not mentioned)",
                                 ", ".join(_num(r.value, 8) for r in others), "-", ""))
        cancelled = [r for r in lit.roots if r.cls == "cancelled"]
        if cancelled:
            rows.append(PaperRow(
                fig, f"roots of g_{dof} shared with Delta (cancelled; literal)", "(not discussed)",
                ", ".join(_num(r.value, 8) for r in cancelled), "-",
                "negative, and roots of Delta: never antiresonances"))
        y, x0 = lit.full.evaluate(b, dps), lit.full.evaluate(0, dps)
        d = _sensitivity(s, dof, "consistent", w, dps)
        w_needed = w + (pb - b) / d
        rows.append(PaperRow(
            fig, "d beta / d w at w = 60 (literal; central difference of exact designs at 60 -/+ 0.001)", "-",
            f"{_num(d, 4)} per rad/s", "-",
            f"the printed beta is the literal model's at w = {_num(w_needed, 6)} rad/s "
            f"({_f((w_needed - w) / w * 100):+.3f} % of w)"))
    return rows, lit, y, x0, b


def fig7(dps=30, structure=None, w=PAPER_W, host=None):
    """Fig. 7: Method 3, the Fig. 5 beam (base EI = 3e7, m0 = 1), DOF 33 antiresonant.

    Printed: EI = 2.628e7, m0 = 0.8760 (beta = 0.876); all other DOF below the original.
    """
    from .models.helicopter import FUSELAGE_DOFS

    rows, lit, y, x0, b = _fig_beta("Fig. 7", 33, "0.876", "2.628e7", "0.8760", dps, structure, w, host)
    with mpmath.workdps(dps):
        ratios = [(abs(y[k - 1]) / abs(x0[k - 1]), k) for k in FUSELAGE_DOFS if k != 33 and x0[k - 1] != 0]
        worst, k = max(ratios)
        rows.append(PaperRow(
            "Fig. 7", "largest abs(x_mod)/abs(x_orig) over the other fuselage DOF (literal)", "< 1 (all below)",
            f"{_num(worst, 4)} (DOF {k})", "-",
            "all below the original, as printed" if worst < 1 else "not all below: differs from the paper"))
    return rows


def fig8(dps=30, structure=None, w=PAPER_W, host=None):
    """Fig. 8: Method 3, the same beam, DOF 35 antiresonant.

    Printed: EI = 2.607e8, m0 = 8.690 (beta = 8.690); DOF 31 antiresonant too.
    """
    rows, lit, y, x0, b = _fig_beta("Fig. 8", 35, "8.690", "2.607e8", "8.690", dps, structure, w, host)
    with mpmath.workdps(dps):
        same = lit.full.g[30] == lit.full.g[34]
        rows.append(PaperRow(
            "Fig. 8", "abs(x_31) at that beta (DOF 31 antiresonant too)", "0", _num(abs(y[30]), 3), "-",
            f"zero to the working precision ({dps} digits); g_31 == g_35 exactly (symmetry about DOF 33)"
            if same else f"zero to the working precision ({dps} digits)"))
    return rows


def fig6_sensitivity(dps=30, structure=None, w=PAPER_W):
    """d alpha / d w for Fig. 6, by the central difference of exact Method 1 designs."""
    s = structure if structure is not None else helicopter(PAPER_OMEGA)
    delta = as_rational(SENSITIVITY_STEP)
    mod = Modification((12, 19), "stiffness")
    lo, mid, hi = (antiresonance(s, mod, 31, wq, dps=dps).best().value for wq in (w - delta, w, w + delta))
    with mpmath.workdps(dps):
        d = (hi - lo) / (2 * (mpmath.mpf(int(delta.numerator)) / int(delta.denominator)))
        w_needed = w + (mpmath.mpf("-0.76") - mid) / d
        return [PaperRow(
            "Fig. 6", "d alpha / d w at w = 60 (central difference of exact designs at 60 -/+ 0.001)", "-",
            f"{_num(d, 4)} per rad/s", "-",
            f"alpha = -0.76 exactly would be the model's at w = {_num(w_needed, 6)} rad/s; "
            "no beam is attached, so no mass-model variants")]


STEPS = ("Fig. 5", "Fig. 6", "Fig. 6 sensitivity", "Fig. 7", "Fig. 8")
"""The steps of :func:`reproduce`, in order (what its ``progress`` callback names)."""


def reproduce(dps=30, progress=None):
    """Figs. 5-8, as a list of :class:`PaperRow`.

    ``progress(i, n, text)`` (e.g. :class:`antires_sym.progress.Bar`) is
    called before each of the :data:`STEPS` (``text`` names it) and once at the end.
    """
    from .impedance import Receptance

    s = helicopter(PAPER_OMEGA)
    host = Receptance(s, PAPER_W)
    steps = (lambda: fig5(dps, s, PAPER_W, host), lambda: fig6(dps, s), lambda: fig6_sensitivity(dps, s),
             lambda: fig7(dps, s, PAPER_W, host), lambda: fig8(dps, s, PAPER_W, host))
    rows = []
    for i, (name, step) in enumerate(zip(STEPS, steps, strict=True)):
        if progress is not None:
            progress(i, len(STEPS), name)
        rows += step()
    if progress is not None:
        progress(len(STEPS), len(STEPS), "")
    return PaperReport(rows)


def format_table(rows):
    """A plain-text (Markdown) table of the rows."""
    head = ("figure", "quantity", "paper", "computed", "difference", "note")
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        lines.append("| " + " | ".join((r.figure, r.quantity, r.printed, r.computed, r.difference, r.note)) + " |")
    return "\n".join(lines)

"""The paper's numerical examples (SPEC §3): printed values beside computed ones.

The model is built literally as SPEC §2 states it; nothing is tuned to the
printed numbers.  Each example returns :class:`PaperRow` records: the quantity,
the value printed in the paper (rounded as printed), the value this package
computes, their difference, and a note on the cause where it is known.
"""

from dataclasses import asdict, dataclass

import mpmath

from .models.helicopter import PAPER_OMEGA, PAPER_W, helicopter
from .modification import Modification, antiresonance

__all__ = ["PaperRow", "fig6", "reproduce", "format_table"]


@dataclass(frozen=True)
class PaperRow:
    """One line of the paper-versus-computed table."""

    figure: str
    quantity: str
    printed: str
    computed: str
    difference: str
    note: str = ""

    def to_dict(self):
        return asdict(self)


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
        for n, name, base, value in a.designs[a.realizable.index(best)][1][:1]:
            base = mpmath.mpf(int(base.numerator)) / int(base.denominator)
            rows.append(PaperRow(
                "Fig. 6", f"{name} of elements 12 and 19 after the change (lb ft^2)",
                mpmath.nstr(base * (1 + printed), 6, max_fixed=15), _num(value, 8), _num(value - base * (1 + printed), 3),
                "printed value derived from alpha = -0.76"))
    return rows


def reproduce(dps=30):
    """All examples reproduced so far, as a list of :class:`PaperRow`."""
    return fig6(dps)


def format_table(rows):
    """A plain-text (Markdown) table of the rows."""
    head = ("figure", "quantity", "paper", "computed", "difference", "note")
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        lines.append("| " + " | ".join((r.figure, r.quantity, r.printed, r.computed, r.difference, r.note)) + " |")
    return "\n".join(lines)

"""The result of a sweep: :class:`LocusPoint` (the roots at one frequency), :class:`Locus` (one design and DOF
over the sweep) and :func:`plot_locus`.
"""

from dataclasses import dataclass

import mpmath

from ..display import Result


@dataclass(frozen=True, repr=False)
class LocusPoint(Result):
    """The roots of g_k at one point of a sweep.

    Attributes
    ----------
    x : QQ
        The swept variable: w (rad/s), or Omega for a rotor-speed sweep.
    w : QQ
        The excitation frequency there (w = x, or w = n Omega).
    roots : tuple of ClassifiedRoot
        Every distinct root of g_k, classified (as :meth:`DofResponse.roots`).
    note : str
        Why there are no roots: ``"identically zero"`` (x_k = 0 for every
        parameter) or the resonance that stopped the solve; else ``""``.
    """

    x: object
    w: object
    roots: tuple
    note: str = ""

    @property
    def realizable(self):
        """The realizable antiresonances (alpha* > -1 or beta* > 0, Delta != 0)."""
        return tuple(r for r in self.roots if r.cls == "antiresonance")

    def _summary(self):
        good = ", ".join(r.text for r in self.realizable) or self.note or "no realizable antiresonance"
        return f"at {self.x}: {good}"

    def _row(self):
        return {"x": self.x, "w": self.w, "realizable": ", ".join(r.text for r in self.realizable),
                "roots": len(self.roots), "note": self.note}

    def to_dict(self):
        from ..display import jsonable

        return {"x": jsonable(self.x), "w": jsonable(self.w), "note": self.note,
                "roots": [r.to_dict() for r in self.roots]}


@dataclass(frozen=True, repr=False)
class Locus(Result):
    """alpha*(w) or beta*(w) of one design and one DOF: a tuple of :class:`LocusPoint`.

    ``variable`` is ``"w"`` or ``"Omega"`` (then ``harmonic`` is n in w = n Omega),
    ``param`` is ``"alpha"`` (Method 1) or ``"beta"`` (Method 3).
    """

    variable: str
    param: str
    dof: int
    description: str
    points: tuple
    harmonic: int = None
    dps: int = 15
    bands: tuple = ()
    """Avoidance bands (LO, HI), rad/s (``sweep(avoid=...)``)."""
    in_band: tuple = ()
    """With bands: per point, per realizable root, the number of natural frequencies of that design in the
    bands (exact Sturm count; None when undecided at a band edge)."""

    def _summary(self):
        n = sum(bool(p.realizable) for p in self.points)
        return (f"{self.param}*({self.variable}) of DOF {self.dof}: {len(self.points)} points, "
                f"{n} with a realizable antiresonance")

    def _caption(self):
        return f"locus of {self.param}* for DOF {self.dof}: {self.description}"

    def _rows(self):
        xname = "w (rad/s)" if self.variable == "w" else "Omega (rad/s)"
        return [{xname: p.x, "w (rad/s)": p.w, f"{self.param}* (realizable)": ", ".join(r.text for r in p.realizable)
                 or p.note or "-", "other roots": sum(r.cls != "antiresonance" for r in p.roots)}
                for p in self.points]

    def table(self, realizable_only=False):
        """Plain-text table, one line per sweep point."""
        xname = "w (rad/s)" if self.variable == "w" else f"Omega (rad/s), w = {self.harmonic} Omega"
        import textwrap

        # the title wrapped to the 100 columns of every text table (a long description continues indented)
        title = textwrap.wrap(f"locus of {self.param}* for DOF {self.dof}: {self.description}", width=100,
                              subsequent_indent="    ", break_on_hyphens=False)
        lines = title + [f"  {xname:<24} {self.param}* (realizable antiresonances)" +
                         ("" if realizable_only else "   other roots of g_k")]
        if self.bands:
            lines.insert(len(title), "  [n]: natural frequencies of that design in " +
                         ", ".join(f"{lo}..{hi}" for lo, hi in self.bands) + " rad/s (exact count)")
        for i, p in enumerate(self.points):
            x = mpmath.nstr(mpmath.mpf(int(p.x.numerator)) / int(p.x.denominator), 8)
            counts = self.in_band[i] if self.bands else [None] * len(p.realizable)
            good = ", ".join(r.text + ("" if not self.bands else f" [{'?' if n is None else n}]")
                             for r, n in zip(p.realizable, counts)) or ("-" if not p.note else p.note)
            line = f"  {x:<24} {good}"
            if not realizable_only:
                other = {}
                for r in p.roots:
                    if r.cls != "antiresonance":
                        other[r.cls] = other.get(r.cls, 0) + 1
                if other:
                    line += "   " + ", ".join(f"{n} {c}" for c, n in sorted(other.items()))
            lines.append(line)
        return "\n".join(lines)

    def to_dict(self):
        """JSON-ready: the swept values (exact), roots with class and radius, every number a JSON number
        with its text (:func:`~antires_sym._numbers.numbers_in`)."""
        from .._numbers import numbers_in

        def root(r):
            v = r.root
            return {"value": v.text.replace(" ", "") if not v.is_real else v.text, "class": r.cls,
                    "realizable": r.realizable, "real": v.is_real, "multiplicity": v.multiplicity,
                    "radius": mpmath.nstr(v.radius, 3)}
        return numbers_in({
            "variable": self.variable, "harmonic": self.harmonic, "parameter": self.param, "dof": self.dof,
            "description": self.description, "dps": self.dps,
            "points": [{self.variable: str(p.x), "w": str(p.w), "note": p.note,
                        "realizable": [r.text for r in p.realizable], "roots": [root(r) for r in p.roots],
                        **({"in_band": list(self.in_band[i])} if self.bands else {})}
                       for i, p in enumerate(self.points)],
            **({"avoid": [[str(lo), str(hi)] for lo, hi in self.bands]} if self.bands else {}),
        })

    def plot(self, ax=None, **kw):
        """:func:`plot_locus` of this locus."""
        return plot_locus(self, ax=ax, **kw)


def plot_locus(locus, *, ax=None, show_other=True, title=None, ylim="auto"):
    """The locus p*(x) as points: realizable antiresonances, and the other real roots of g_k.

    Matplotlib's object-oriented API only (a new ``Figure`` when ``ax`` is
    None; no pyplot, no global state).  Realizable antiresonances are filled
    green dots, non-realizable real roots grey rings, cancelled roots (also
    roots of Delta: the modified structure resonates) violet crosses; the
    realizable bound (alpha = -1 or beta = 0) is a dashed line and frequencies
    where the host resonates are thin red lines.

    ``ylim="auto"`` frames the realizable antiresonances and the bound (other
    roots far away are then outside the frame); ``None`` leaves matplotlib's
    limits; a pair sets them.  Returns the Axes.
    """
    import textwrap

    from ..display import new_axes
    from ..plots import COLORS

    ax = new_axes(ax, (8.0, 4.5))
    xs = {c: ([], []) for c in ("antiresonance", "non-realizable", "cancelled")}
    labelled = False
    for p in locus.points:
        x = float(p.x)
        if p.note and p.note != "identically zero":
            ax.axvline(x, color=COLORS["pole"], lw=0.6, alpha=0.6,
                       label=None if labelled else "resonance (no design there)")
            labelled = True
        for r in p.roots:
            if not r.root.is_real:
                continue
            xs[r.cls][0].append(x)
            xs[r.cls][1].append(float(r.value))
    a = xs["antiresonance"]
    bound = -1.0 if locus.param == "alpha" else 0.0
    if ylim == "auto" and a[1]:
        lo, hi = min(a[1] + [bound]), max(a[1] + [bound])
        pad = 0.08 * (hi - lo or 1.0)
        frame = (lo - pad, hi + pad)
    elif ylim not in ("auto", None):
        frame = tuple(ylim)
    else:
        frame = None

    def shown(ys):  # a legend lists only what is drawn inside the frame
        return bool(ys) and (frame is None or any(frame[0] <= y <= frame[1] for y in ys))

    ax.plot(a[0], a[1], "o", ms=4, color=COLORS["antiresonance"],
            label="realizable antiresonance" if shown(a[1]) else "_nolegend_")
    if show_other:
        n = xs["non-realizable"]
        ax.plot(n[0], n[1], "o", ms=4, mfc="none", color=COLORS["non-realizable"],
                label="non-realizable root" if shown(n[1]) else "_nolegend_")
        c = xs["cancelled"]
        ax.plot(c[0], c[1], "x", ms=5, color=COLORS["cancelled"],
                label="cancelled (root of Δ too)" if shown(c[1]) else "_nolegend_")
    ax.axhline(bound, ls="--", lw=0.8, color="black", label=f"realizable bound {locus.param} = {bound:g}")
    sym = {"alpha": "α", "beta": "β"}[locus.param]
    ax.set_ylabel(f"{sym}*  (x_{locus.dof} = 0)")
    ax.set_xlabel("excitation frequency ω (rad/s)" if locus.variable == "w"
                  else f"rotor speed Ω (rad/s), ω = {locus.harmonic}Ω")
    if title is None:
        title = f"{sym}* for DOF {locus.dof}: {locus.description}"
    ax.set_title("\n".join(textwrap.wrap(title, 90)), fontsize=9)  # titles fit the figure
    if frame is not None:
        ax.set_ylim(*frame)
    ax.legend(fontsize=8, loc="best")
    return ax

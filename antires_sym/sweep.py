"""Sweeps: the antiresonant parameter alpha*(w) or beta*(w) over a range of frequencies.

For each excitation frequency w of a sweep the host is solved once
(:class:`~antires_sym.impedance.Receptance`: R f and the receptance columns
of every DOF the designs touch, one elimination), and every design of the
sweep -- Method 1 modifications (:class:`~antires_sym.modification.Modification`)
and Method 3 appendants (:class:`~antires_sym.design.Design`) -- reuses those
columns; then each DOF's numerator g_k is cancelled against Delta and its
roots are certified and classified exactly, as by
:func:`~antires_sym.modification.antiresonance` at that w.  The exact structure
(M, K over QQ) is built once for a frequency sweep; a rotor-speed sweep
(w = n Omega, the rotor's n/rev forcing) rebuilds it at each Omega, because the
centrifugal stiffness depends on Omega.

The result, a :class:`Locus` per (design, DOF), is the locus of the roots in
the (w, p) plane: :meth:`Locus.table` (text), :meth:`Locus.to_dict` (JSON),
:func:`plot_locus` (matplotlib, object-oriented API).  A frequency at which the
host itself resonates (Z(w) singular) is kept in the locus with a note and no
roots.

Examples
--------
>>> from antires_sym.models import helicopter
>>> from antires_sym.modification import Modification
>>> (locus,) = sweep(helicopter(), [Modification((12, 19))], 31, ["59", "60"], dps=6)
>>> [[r.text for r in p.realizable] for p in locus.points]
[['-0.993996', '-0.778979'], ['-0.993563', '-0.760253']]
"""

import sys
from dataclasses import dataclass

import mpmath
from sympy import QQ

from .design import Design
from .errors import InputError, NotSupportedError, ResonanceError
from .impedance import Receptance
from .modification import Modification
from .rational import as_rational

__all__ = ["LocusPoint", "Locus", "sweep", "sweep_rotor_speed", "frequencies", "ProgressBar", "plot_locus"]


def frequencies(start, stop, points):
    """``points`` exact rationals from ``start`` to ``stop`` inclusive, equally spaced.

    Examples
    --------
    >>> frequencies("40", "80", 5)
    [40, 50, 60, 70, 80]
    """
    a = as_rational(start, "start of the sweep", positive=True, bounded=True)
    b = as_rational(stop, "end of the sweep", positive=True, bounded=True)
    if isinstance(points, bool) or not isinstance(points, int) or points < 1:
        raise InputError(f"the number of sweep points must be an integer >= 1, got {points!r}")
    if points == 1:
        if a != b:  # one point cannot span start..stop: say so instead of dropping stop
            raise InputError(f"one sweep point cannot run from {a} to {b}: give 2 or more points (or start = stop)")
        return [a]
    if b <= a:
        raise InputError(f"the sweep must run upwards: start {a} >= stop {b}")
    return [a + (b - a) * QQ(i, points - 1) for i in range(points)]


@dataclass(frozen=True)
class LocusPoint:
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


@dataclass(frozen=True)
class Locus:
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

    def table(self, realizable_only=False):
        """Plain-text table, one line per sweep point."""
        xname = "w (rad/s)" if self.variable == "w" else f"Omega (rad/s), w = {self.harmonic} Omega"
        lines = [f"locus of {self.param}* for DOF {self.dof}: {self.description}",
                 f"  {xname:<24} {self.param}* (realizable antiresonances)" +
                 ("" if realizable_only else "   other roots of g_k")]
        for p in self.points:
            x = mpmath.nstr(mpmath.mpf(int(p.x.numerator)) / int(p.x.denominator), 8)
            good = ", ".join(r.text for r in p.realizable) or ("-" if not p.note else p.note)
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
        """JSON-ready: the swept values as exact text, roots as decimal text with class and radius."""
        def root(r):
            v = r.root
            return {"value": v.text.replace(" ", "") if not v.is_real else v.text, "class": r.cls,
                    "realizable": r.realizable, "real": v.is_real, "multiplicity": v.multiplicity,
                    "radius": mpmath.nstr(v.radius, 3)}
        return {
            "variable": self.variable, "harmonic": self.harmonic, "parameter": self.param, "dof": self.dof,
            "description": self.description, "dps": self.dps,
            "points": [{self.variable: str(p.x), "w": str(p.w), "note": p.note,
                        "realizable": [r.text for r in p.realizable], "roots": [root(r) for r in p.roots]}
                       for p in self.points],
        }

    def plot(self, ax=None, **kw):
        """:func:`plot_locus` of this locus."""
        return plot_locus(self, ax=ax, **kw)


class ProgressBar:
    """A plain-text progress bar on a stream (stderr by default): ``progress(i, n, text)``.

    Writes ``\\r`` updates when the stream is a terminal, otherwise one line
    every ``every`` points (no control characters in logs).  No dependency.
    """

    def __init__(self, stream=None, width=30, every=10):
        self.stream = stream if stream is not None else sys.stderr
        self.width, self.every = width, every
        self.tty = getattr(self.stream, "isatty", lambda: False)()

    def __call__(self, i, n, text=""):
        if not self.tty and i not in (1, n) and i % self.every:
            return
        k = self.width * i // max(n, 1)
        msg = f"sweep [{'#' * k}{'.' * (self.width - k)}] {i}/{n} {text}"
        if self.tty:
            self.stream.write("\r" + msg + ("\n" if i == n else ""))
        else:
            self.stream.write(msg + "\n")
        self.stream.flush()


def _designs(designs):
    out = []
    for d in (designs if isinstance(designs, (list, tuple)) else [designs]):
        if isinstance(d, Modification) or isinstance(d, Design):
            out.append(d)
        elif type(d).__name__ == "Appendant":
            out.append(Design(d))
        else:
            raise InputError(f"a sweep takes Modification, Design or Appendant objects, got {type(d).__name__}")
    if not out:
        raise InputError("a sweep needs at least one design")
    return out


def _dofs(dofs):
    return list(dofs) if isinstance(dofs, (list, tuple)) else [dofs]


def _needed(structure, designs, w):
    """Every host DOF whose receptance column a design needs at w (for one elimination)."""
    need = []
    for d in designs:
        if isinstance(d, Modification):
            need.extend(d.matrix(structure, w)[0])
        else:
            need.extend(sorted(d.appendant.host_dofs))
            for a in d.fixed:
                a = a[0] if isinstance(a, tuple) else a
                need.extend(a.host_dofs)
    return need


def _at(structure, designs, dofs, x, w, dps, receptance_options):
    """The LocusPoints of every (design, dof) at one frequency, the host solved once."""
    try:
        rc = Receptance(structure, w, **receptance_options)
        rc.prepare(_needed(structure, designs, w))
    except ResonanceError as exc:
        return [[LocusPoint(x, w, (), f"host resonance: {exc}") for _ in dofs] for _ in designs]
    out = []
    for d in designs:
        try:
            resp = d.response(structure, w, receptance=rc)
        except ResonanceError as exc:
            out.append([LocusPoint(x, w, (), f"resonance: {exc}") for _ in dofs])
            continue
        if not hasattr(resp, "__getitem__"):  # a damped structure: complex g_k, no real root to follow
            raise NotSupportedError(f"{structure.name} is damped: x_k has complex coefficients and a real "
                                    "parameter cannot in general make it zero; sweep an undamped model, or use "
                                    "antires_sym.damped.minimize_amplitude at each frequency")
        row = []
        for k in dofs:
            dr = resp[k]
            row.append(LocusPoint(x, w, (), "identically zero") if dr.identically_zero
                       else LocusPoint(x, w, dr.roots(dps)))
        out.append(row)
    return out


def _describe(d, structure):
    return f"{d.describe()} on {structure.name}"


def sweep(structure, designs, dofs, ws, *, dps=15, progress=None, max_megabytes=None):
    """alpha*(w) / beta*(w) over the frequencies ``ws``: one :class:`Locus` per (design, DOF).

    Parameters
    ----------
    structure : Structure
        Built once and reused at every frequency.
    designs : Modification, Design or Appendant, or a sequence of them
        All share the host solve at each frequency.
    dofs : int or sequence of int
        The DOF to make antiresonant (1-based).
    ws : sequence of rational-like
        Excitation frequencies, rad/s (see :func:`frequencies`).
    dps : int
        Digits of the certified roots.
    progress : callable, optional
        ``progress(i, n, text)`` after each frequency (e.g. :class:`ProgressBar`).
    max_megabytes : float, optional
        Passed to each :class:`Receptance` (large exact models).

    Returns
    -------
    tuple of Locus
        In the order (design 0, dof 0), (design 0, dof 1), ..., (design 1, dof 0), ...
    """
    designs, dofs = _designs(designs), _dofs(dofs)
    ws = [as_rational(w, "excitation frequency w", positive=True) for w in ws]
    pts = [[[] for _ in dofs] for _ in designs]
    opts = {"max_megabytes": max_megabytes}
    for i, w in enumerate(ws, 1):
        for a, row in enumerate(_at(structure, designs, dofs, w, w, dps, opts)):
            for b, p in enumerate(row):
                pts[a][b].append(p)
        if progress is not None:
            progress(i, len(ws), f"w = {mpmath.nstr(mpmath.mpf(int(w.numerator)) / int(w.denominator), 6)}")
    return tuple(Locus("w", "alpha" if isinstance(d, Modification) else "beta", k, _describe(d, structure),
                       tuple(pts[a][b]), None, dps)
                 for a, d in enumerate(designs) for b, k in enumerate(dofs))


def sweep_rotor_speed(factory, designs, dofs, Omegas, *, harmonic=2, dps=15, progress=None, max_megabytes=None):
    """alpha*/beta* over rotor speeds Omega with w = harmonic x Omega (the rotor's n/rev forcing).

    ``factory(Omega)`` builds the structure at each Omega (e.g.
    :func:`~antires_sym.models.helicopter.helicopter`: the centrifugal
    stiffness depends on Omega); the host is solved once per Omega for all
    designs.  Returns one :class:`Locus` per (design, DOF), ``variable="Omega"``.

    Examples
    --------
    >>> from antires_sym.models import helicopter
    >>> (locus,) = sweep_rotor_speed(helicopter, Modification((12, 19)), 31, ["30"], dps=6)
    >>> locus.points[0].w, [r.text for r in locus.points[0].realizable]
    (60, ['-0.993563', '-0.760253'])
    """
    if isinstance(harmonic, bool) or not isinstance(harmonic, int) or harmonic < 1:
        raise InputError(f"the harmonic n (w = n Omega) must be an integer >= 1, got {harmonic!r}")
    designs, dofs = _designs(designs), _dofs(dofs)
    Omegas = [as_rational(O, "rotor speed Omega", positive=True) for O in Omegas]
    pts = [[[] for _ in dofs] for _ in designs]
    opts = {"max_megabytes": max_megabytes}
    name = None
    for i, O in enumerate(Omegas, 1):
        s = factory(O)
        name = name or s.name
        for a, row in enumerate(_at(s, designs, dofs, O, harmonic * O, dps, opts)):
            for b, p in enumerate(row):
                pts[a][b].append(p)
        if progress is not None:
            progress(i, len(Omegas), f"Omega = {mpmath.nstr(mpmath.mpf(int(O.numerator)) / int(O.denominator), 6)}")
    return tuple(Locus("Omega", "alpha" if isinstance(d, Modification) else "beta", k,
                       f"{d.describe()} on {name} (w = {harmonic} Omega)", tuple(pts[a][b]), harmonic, dps)
                 for a, d in enumerate(designs) for b, k in enumerate(dofs))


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
    from matplotlib.figure import Figure

    from .plots import COLORS

    if ax is None:
        ax = Figure(figsize=(8.0, 4.5), layout="constrained").add_subplot()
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
    ax.plot(a[0], a[1], "o", ms=4, color=COLORS["antiresonance"], label="realizable antiresonance")
    if show_other:
        n = xs["non-realizable"]
        ax.plot(n[0], n[1], "o", ms=4, mfc="none", color=COLORS["non-realizable"], label="non-realizable root")
        c = xs["cancelled"]
        ax.plot(c[0], c[1], "x", ms=5, color=COLORS["cancelled"], label="cancelled (root of Δ too)")
    bound = -1.0 if locus.param == "alpha" else 0.0
    ax.axhline(bound, ls="--", lw=0.8, color="black", label=f"realizable bound {locus.param} = {bound:g}")
    sym = {"alpha": "α", "beta": "β"}[locus.param]
    ax.set_ylabel(f"{sym}*  (x_{locus.dof} = 0)")
    ax.set_xlabel("excitation frequency ω (rad/s)" if locus.variable == "w"
                  else f"rotor speed Ω (rad/s), ω = {locus.harmonic}Ω")
    ax.set_title(title or f"{sym}* for DOF {locus.dof}: {locus.description}", fontsize=9)
    if ylim == "auto" and a[1]:
        lo, hi = min(a[1] + [bound]), max(a[1] + [bound])
        pad = 0.08 * (hi - lo or 1.0)
        ax.set_ylim(lo - pad, hi + pad)
    elif ylim not in ("auto", None):
        ax.set_ylim(*ylim)
    ax.legend(fontsize=8, loc="best")
    return ax

"""What the spill-over guard reports: the modes (:class:`Resonance`), the margins per target, the verdict.

:func:`_enclosed` turns the Weyl-Ostrowski bounds into modes and
:func:`_margins_of` the modes into margins; both the Arb check and the fast
check (:mod:`.certified`, :mod:`.fast`) end there.
"""

from dataclasses import dataclass

import flint

from ..display import Result
from ..rational import as_rational
from .pencil import _PREC, _arb_text, _qarb

REJECTED = "rejected: resonance within band"
"""The reason given for a design with a natural frequency within the band of a target."""


@dataclass(frozen=True)
class Resonance:
    """One natural frequency of the modified structure.

    Attributes
    ----------
    mode : int
        Mode number, 1 for the lowest (rigid-body modes included), counted
        with multiplicity.
    lam, omega : flint.arb or float
        lambda = w_n^2 and w_n (rad/s): Arb balls that contain the true values
        (certified route), or floats (the float fast path).
    margin : flint.arb or float
        100 (w_n - w) / w in percent, signed (negative: below the target).
    """

    mode: int
    lam: object
    omega: object
    margin: object

    @property
    def certified(self):
        return isinstance(self.omega, flint.arb)

    @property
    def text(self):
        """w_n, rad/s, six significant digits; "0" for a proven rigid-body mode (exactly 0)."""
        if self.certified and self.omega.is_exact() and self.omega.is_zero():
            return "0"
        return _arb_text(self.omega) if self.certified else f"{self.omega:.6g}"

    @property
    def margin_float(self):
        return float(self.margin.mid()) if self.certified else float(self.margin)


@dataclass(frozen=True)
class Margin:
    """The resonances on either side of one target frequency w.

    Attributes
    ----------
    w : QQ
        The target, rad/s.
    below, above : Resonance or None
        The natural frequency just below w and just above it (None when there
        is none on that side).
    percent : flint.arb or float
        min over every mode of abs(margin), percent: an Arb ball that contains
        the least distance to any natural frequency (certified), or a float.
    """

    w: object
    below: Resonance
    above: Resonance
    percent: object

    @property
    def nearest(self):
        """The nearer of ``below`` and ``above`` (by the midpoints of their margins)."""
        sides = [r for r in (self.below, self.above) if r is not None]
        return min(sides, key=lambda r: abs(r.margin_float)) if sides else None

    @property
    def percent_float(self):
        return float(self.percent.mid()) if isinstance(self.percent, flint.arb) else float(self.percent)

    def within(self, band):
        """Is a natural frequency within +/- ``band`` % of w?  True, False, or None (undecided).

        Decided on the enclosure (certified) or on the float (fast path).
        """
        band = as_rational(band, "band (percent)")
        if not isinstance(self.percent, flint.arb):
            return self.percent <= float(band)
        with flint.ctx.workprec(_PREC):
            b = _qarb(band)
            if self.percent <= b:
                return True
            if self.percent > b:
                return False
        return None


@dataclass(frozen=True, repr=False)
class Spillover(Result):
    """The spill-over check of one design: a :class:`Margin` per target.

    Attributes
    ----------
    values : tuple
        The design's parameter values as given.
    margins : tuple of Margin
        In the order of the targets.
    band : QQ or None
        The band (percent) asked for.
    certified : bool
        True for the Arb route, False for the float fast path.
    undecided : bool
        A margin could not be separated from the band edge by the enclosures
        (rejected conservatively).
    modes : tuple of Resonance or None
        Every natural frequency of the modified structure with positive
        theta (all but the modes without mass), ascending, ``margin`` None;
        None when only the margins were asked for
        (:meth:`Guard.margins_many` with ``modes=False``).
    """

    values: tuple
    margins: tuple
    band: object = None
    certified: bool = True
    undecided: bool = False
    modes: tuple = ()

    @property
    def rejected(self):
        """True when ``band`` is given and a natural frequency lies within it of a target."""
        if self.band is None:
            return False
        return self.undecided or any(m.within(self.band) for m in self.margins)

    @property
    def reason(self):
        """:data:`REJECTED` (with "undecided at the band edge" when so), or ""."""
        if not self.rejected:
            return ""
        return REJECTED + (" (undecided at the band edge: rejected conservatively)" if self.undecided else "")

    @property
    def worst(self):
        """The :class:`Margin` with the least percent."""
        return min(self.margins, key=lambda m: m.percent_float)

    def _summary(self):
        worst = f"least margin {self.worst.percent_float:.4g} %" if self.margins else "no targets"
        band = f", band {self.band} %" if self.band is not None else ""
        return f"{worst}{band}" + (" REJECTED" if self.rejected else "") + ("" if self.certified else " (float)")

    def _rows(self):
        rows = []
        for m in self.margins:
            row = {"w (rad/s)": m.w, "below (rad/s)": None if m.below is None else m.below.text,
                   "above (rad/s)": None if m.above is None else m.above.text, "margin %": m.percent_float,
                   "within band": False if self.band is None else m.within(self.band)}
            rows.append(row)
        return rows

    def to_dict(self, digits=6):
        """JSON-ready: per target w, the modes below and above, the margin and its radius."""
        def res(r):
            if r is None:
                return None
            out = {"mode": r.mode, "omega": r.text, "margin_percent": f"{r.margin_float:.{digits}g}"}
            if r.certified:
                out["omega_radius"] = f"{float(r.omega.rad()):.3g}"
            return out

        from .._numbers import numbers_in

        return numbers_in({"certified": self.certified, "band": None if self.band is None else str(self.band),
                "rejected": self.rejected, "reason": self.reason,
                "targets": [{"w": str(m.w), "below": res(m.below), "above": res(m.above),
                             "margin_percent": f"{m.percent_float:.{digits}g}",
                             **({"margin_radius": f"{float(m.percent.rad()):.3g}"}
                                if isinstance(m.percent, flint.arb) else {})}
                            for m in self.margins]})


def _margins_of(modes, ws):
    """A :class:`Margin` per target from the modes (ascending): neighbours and the least margin."""
    out = []
    for w in ws:
        # (mode, margin) pairs; a Resonance is built only for the two neighbours kept in the Margin
        if modes and modes[0].certified:
            with flint.ctx.workprec(_PREC):
                wq = _qarb(w)
                rs = [(r, (r.omega - wq) * 100 / wq) for r in modes if r.omega.is_finite()]
                pct = flint.arb.pos_inf()
                for _, m in rs:  # the least abs(margin) over every mode, enclosed
                    pct = pct.min(abs(m))
            mids = [float(m.mid()) for _, m in rs]
        else:
            wf = float(w)
            rs = [(r, 100 * (r.omega - wf) / wf) for r in modes]
            pct = min((abs(m) for _, m in rs), default=float("inf"))
            mids = [float(m) for _, m in rs]
        below = above = None  # the last mode below w and the first at or above it (by the margins' midpoints)
        for i, m in enumerate(mids):
            if m < 0:
                below = i
            elif m >= 0 and above is None:  # (a NaN is neither)
                above = i
        below, above = (None if i is None else Resonance(rs[i][0].mode, rs[i][0].lam, rs[i][0].omega, rs[i][1])
                        for i in (below, above))
        out.append(Margin(w, below, above, pct))
    return tuple(out)


def _enclosed(th, f, g, t):
    """Weyl-Ostrowski: theta_i in [1/(1+f), 1/(1-f)] [theta'_i - g, theta'_i + g], as modes (lambda, w)."""
    c = flint.arb(1 / (1 + f)).union(1 / (1 - f))  # Ostrowski's factor, [1/(1+f), 1/(1-f)]
    lam, gball = [], flint.arb(0, g.upper())  # [-g, g], the same ball for every mode
    for v in reversed(th):  # descending theta = ascending lambda
        e = c * (v + gball)  # theta_i, enclosed
        if not e > 0:  # theta may be 0 (a mode without mass: lambda unbounded) or < 0 (unstable)
            break
        lam.append(1 / e - t)
    return tuple(Resonance(k + 1, l, l.nonnegative_part().sqrt() if not l < 0 else flint.arb.nan(), None)
                 for k, l in enumerate(lam))


def _exact_rigid(pencil, modes):
    """Modes whose enclosure of lambda contains 0, shown as the exact 0 where that is proven.

    K(p) has at least m = :meth:`Pencil.rigid_count` exact zero eigenvalues for every p.  The
    k-th enclosure contains the k-th eigenvalue (ascending), so the m zero eigenvalues lie in m
    enclosures that contain 0; when exactly m enclosures contain 0, these are they, and their
    lambda and w_n are exactly 0 (not a ball's midpoint such as 2.2e-6).  A float mode (the fast
    path) is set to 0.0 for the m values nearest 0.
    """
    if not modes:
        return modes
    certified = modes[0].certified
    if certified:
        at_zero = [i for i, r in enumerate(modes) if r.lam.contains(0)]
    else:
        at_zero = sorted(range(len(modes)), key=lambda i: abs(modes[i].lam))
    if certified and not at_zero:
        return modes
    m = pencil.rigid_count()
    if m == 0 or (certified and len(at_zero) != m):
        return modes
    zero = (flint.arb(0), flint.arb(0)) if certified else (0.0, 0.0)
    if all(modes[i].lam == 0 and modes[i].omega == 0 for i in at_zero[:m]):  # (arb == 0: exactly 0)
        return modes  # already shown so (the fast check applies it before its margins)
    out = list(modes)
    for i in at_zero[:m]:
        out[i] = Resonance(modes[i].mode, zero[0], zero[1], modes[i].margin)
    return tuple(out)

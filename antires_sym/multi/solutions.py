"""From the eliminant's classes to certified real solutions: enclosures, Krawczyk boxes, classes, modes, margins."""

import contextlib
import time

import flint
import mpmath

from .._numbers import Real
from ..errors import (
    PrecisionError,
)
from ..roots import MAX_DPS, refine
from .certify import System
from .result import Solution


@contextlib.contextmanager
def _stage(times, name):
    """Add the CPU time of the block to times[name]."""
    t0 = time.process_time()
    try:
        yield
    finally:
        times[name] = times.get(name, 0.0) + time.process_time() - t0


# -- classes to certified real solutions -----------------------------------------------------

def _prec(dps):
    return int(dps * 3.33) + 64


def _enclose(cls, root, dps):
    """The coordinates of the solution of ``cls`` at ``root`` (a Root of cls.q), as arb/acb balls.

    Relative radius below 10^-dps: the root is refined (and the precision
    raised) until the evaluation of the fractions n(theta)/d(theta), which can
    cancel many digits, delivers them.  The digits an evaluation falls short
    by are measured on its balls, and the next precision covers them (one
    refinement, not a doubling per missing factor of two).
    """
    return _enclose_root(cls, root, dps)[0]


def _enclose_root(cls, root, dps):
    """(the balls of :func:`_enclose`, the root refined as far as they needed)."""
    rd = max(dps, root.dps)
    while True:
        if root.dps < rd:
            root = refine(root, rd)
        vals, need = _evaluate(cls, root, rd, dps)
        if need is None:
            return vals, root
        if rd >= _ENCLOSE_MAX_DPS:
            heights = max(int(max(n.numer().height_bits(), d.numer().height_bits())) for n, d in cls.coords)
            raise PrecisionError(f"could not enclose the solution above the root {root.text[:30]}... to {dps} digits: "
                                 f"its coordinates (fractions over QQ(theta) with {heights}-bit coefficients) lose "
                                 f"more than {_ENCLOSE_MAX_DPS} digits when evaluated")
        rd = min(_ENCLOSE_MAX_DPS, max(need, rd + rd // 4))


def _evaluate(cls, root, rd, dps):
    """(coordinate balls at the root's ball, working at ``rd`` digits; None when they have ``dps`` digits, else
    the digits of the root that would give them: those of its ball plus what the balls miss)."""
    with flint.ctx.workprec(_prec(rd)):
        if root.is_real:
            th, P = flint.arb(root.enclosure.real), flint.arb_poly
        else:
            th, P = flint.acb(root.enclosure), flint.acb_poly
        vals = [P(n)(th) / P(d)(th) for n, d in cls.coords]
        if all(_rel_small(v, dps) for v in vals):
            return vals, None
        shorts = [_shortfall(v, dps) for v in vals]
        if None in shorts:
            return vals, 2 * rd
        have = _shortfall(th, 0)  # minus the digits of theta's own ball
        return vals, max(rd, -have if have else rd) + max(shorts) + 10


_ENCLOSE_MAX_DPS = 4000
"""Digits beyond which a coordinate is not evaluated (a root's decimal text above Python's 4300-digit
int-to-str limit is not formed; a coordinate that needs more is put in canonical form by :mod:`.reduce`)."""


def _shortfall(v, dps):
    """Digits by which the ball v misses the radius :func:`_rel_small` asks for (None: not finite)."""
    if not v.is_finite():
        return None
    rad = v.real.rad() + v.imag.rad() if isinstance(v, flint.acb) else v.rad()
    if rad.is_zero():
        return 0
    mag = max(flint.arb(1), flint.arb(v.abs_upper() if isinstance(v, flint.acb) else abs(v).upper()))
    return int(float((rad / mag).log() / flint.arb(10).log()) + dps) + 1


def _rel_small(v, dps):
    """Relative radius below 10^-dps (absolute below 10^-dps near zero)."""
    if not v.is_finite():
        return False
    rad = v.real.rad() + v.imag.rad() if isinstance(v, flint.acb) else v.rad()
    return rad <= flint.arb(10) ** (-dps) * max(1, float(v.abs_upper() if isinstance(v, flint.acb)
                                                        else abs(v).upper()))


def _vanishes(cls, f, info):
    """f = 0 at the solutions of cls, decided: a ball that excludes 0 at one root, else exactly."""
    roots = info.isolated(cls.q)
    try:
        vals = _enclose(cls, roots[0], 20)
    except PrecisionError:
        vals = None
    if vals is not None:
        v = System([f]).values(vals, _prec(20))[0]
        if not v.contains(0):
            return False
    return cls.vanishes(f)


def _verify(cls, system, info):
    """Does the candidate class (p = 3) solve the system?  Krawczyk existence or ball exclusion, else exactly."""
    roots = info.isolated(cls.q)
    S = System(system)
    r = roots[0]
    for dps in (20, 40, 80):
        r = refine(r, dps)
        try:
            vals = _enclose(cls, r, dps)
        except PrecisionError:
            break
        if S.excludes(vals, _prec(dps)):
            return False
        center = [v.mid() for v in vals]
        rad = [flint.arb(10) ** (-dps // 2) * max(1, float(abs(c).upper() if isinstance(c, flint.arb)
                                                       else c.abs_upper())) for c in center]
        if S.krawczyk(center, rad, _prec(dps)) is not None:
            return True
    return all(cls.vanishes(e) for e in system)


def _solutions(el, system, info, notes, cost=None):
    """Certified real solutions of every class; the number of complex solutions."""
    t0 = time.process_time()
    s0 = info.times.get("spillover", 0.0) + info.times.get("sturm", 0.0)
    try:
        return _certified_solutions(el, system, info, notes, cost)
    finally:  # certification = the whole, less the spill-over checks and Sturm counts counted inside
        inside = info.times.get("spillover", 0.0) + info.times.get("sturm", 0.0) - s0
        info.times["certification"] += time.process_time() - t0 - inside


def _certified_solutions(el, system, info, notes, cost):
    out, count, spurious = [], 0, 0
    S = System(system)
    for cls in el.classes:
        if not cls.verified and not _verify(cls, system, info):
            continue
        count += cls.degree
        vanish = [i for i, d in enumerate(info.dens) if _vanishes(cls, d, info)]
        if vanish:
            spurious += cls.degree
        for r in _real_roots(cls, info):
            out.append(_solution(cls, r, S, info, vanish, cost))
    if spurious:
        notes.append(f"{spurious} of the {count} complex solutions lie on Delta = 0 (spurious: the structure "
                     "resonates there)")
    out.sort(key=lambda s: (("realizable", "non-realizable", "spurious").index(s.cls),
                            [float(b.mid()) for b in s.balls]))
    return out, count


def _real_roots(cls, info):
    """The real roots of cls.q, isolated once at the digits the class's coordinates need at info.dps + 10.

    The digits lost in evaluating the coordinates are about the same at every root of the class: they are
    measured at every real root of the first isolation, and the roots isolated at once at the most any of
    them needs (one isolation of q, not one refinement per root; :meth:`_Context.isolated` keeps each).
    """
    dps = info.dps + 10
    real = [r for r in info.isolated(cls.q, dps) if r.is_real]
    if len(real) > 1:
        need = max((_evaluate(cls, r, dps, dps)[1] or 0) for r in real)
        if dps < need <= MAX_DPS:
            real = [r for r in info.isolated(cls.q, need) if r.is_real]
    return real


def _solution(cls, root, S, info, vanish, cost):
    dps = info.dps
    vals = _enclose(cls, root, dps + 10)
    box = _box(S, vals, dps)
    texts, radius = [], mpmath.mpf(0)
    for v in vals:
        t, rad = _text(v, dps)
        texts.append(t)
        radius = max(radius, rad)
    if vanish:
        ws = info.ar_ws
        which = ", ".join(f"w = {ws[i]}" for i in vanish) if len(ws) == len(info.dens) else "a target w"
        cls_name, reason = "spurious", f"Delta vanishes ({which}): the modified structure resonates there"
    else:
        cls_name, reason = "realizable", ""
        for i, g in enumerate(info.groups):
            side = _side(cls, root, i, g.lower, vals[i], dps)
            if side <= 0:
                cls_name = "non-realizable"
                reason = f"{g.name} {'=' if side == 0 else '<'} {g.lower} (realizable: {g.name} > {g.lower})"
                break
    cost_ball = None
    if cost is not None:
        cost_ball = System([cost]).values(vals, _prec(dps + 10))[0]
    margins, designed, modes, bands = None, (), (), ()
    if cls_name == "realizable":
        margins = _margins(info, vals)
        designed = tuple(tuple(g.designed_values(info.structure, _mpf(v, dps), dps)) for g, v in
                         zip(info.groups, vals))
        modes, bands = _counts(info, cls, root, vals, dps + 10)
    return Solution(tuple(Real(t) for t in texts), tuple(vals), radius, cls_name, reason, box is not None, box,
                    cls.degree, cost_ball, margins, designed, modes, bands)


def _counts(info, cls, root, vals, vals_dps):
    """(modes, in_bands) of a realizable design: the Sturm counts of :mod:`.resonance`, exact.

    ``vals`` are the design's enclosures at ``vals_dps`` digits (used for the levels they cover).
    """
    if not info.resonances and not info.avoid:
        return (), ()
    from ..errors import NotSupportedError

    def enclose(d):
        return vals if d <= vals_dps else _enclose(cls, root, d)

    def singular(w):
        D = info.edge_delta(w)
        return D is not None and cls.vanishes(D)

    try:
        c = info.counter()
    except NotSupportedError:
        return (), ()  # a host known by receptances only: no M, K
    with _stage(info.times, "sturm"):
        modes = tuple((r.w, c.mode(enclose, r.w)) for r in info.resonances)
        bands = tuple((lo, hi, c.in_band(enclose, lo, hi, singular)) for lo, hi in info.avoid)
    return modes, bands


def _side(cls, root, i, lower, v, dps):
    """Sign of p_i - lower at the real root (-1, 0, 1), decided exactly."""
    n, d = cls.coords[i]
    low = flint.fmpq(int(lower.numerator), int(lower.denominator))
    if ((n - d * low) % cls.q).is_zero():
        return 0
    for _ in range(8):
        with flint.ctx.workprec(_prec(dps)):
            if v > low:
                return 1
            if v < low:
                return -1
        dps *= 2
        v = _enclose(cls, refine(root, dps), dps)[i]
    raise PrecisionError(f"cannot decide the sign of a parameter minus {lower}")  # pragma: no cover


def _box(S, vals, dps):
    """A Krawczyk box around the solution, or None when the test fails (a multiple solution)."""
    center = [v.mid() for v in vals]
    for k in (4, 2, 0):
        rad = [flint.arb(10) ** (-(dps + k)) * max(1, float(abs(c).upper())) for c in center]
        out = S.krawczyk(center, rad, _prec(dps + 10))
        if out is not None:
            return tuple(flint.arb(c, r) for c, r in zip(center, rad))
    return None


def _text(v, dps):
    """(decimal text of dps digits, bound on |text - true value|) for the ball v."""
    man, exp = v.mid().man_exp()
    with mpmath.workdps(dps + 10):
        x = mpmath.mpf((int(man), int(exp))) if int(man) else mpmath.mpf(0)
    t = "0" if x == 0 else mpmath.nstr(x, dps, min_fixed=-4, max_fixed=dps, strip_zeros=False)
    t = t.replace(".e", "e") if ".e" in t else t.rstrip(".") if t.endswith(".") else t
    with flint.ctx.workprec(_prec(dps + 10)):
        err = (abs(flint.arb(t) - v) + v.rad()).upper()
    man, exp = err.mid().man_exp()
    with mpmath.workprec(max(53, int(man).bit_length() + 2)):
        rad = mpmath.mpf((int(man), int(exp))) if int(man) else mpmath.mpf(0)
    return t, rad


def _mpf(v, dps):
    man, exp = v.mid().man_exp()
    with mpmath.workdps(dps + 5):
        return mpmath.mpf((int(man), int(exp))) if int(man) else mpmath.mpf(0)


def _margins(info, vals):
    from ..errors import NotSupportedError

    try:
        if not info.ar_ws:
            return None  # resonance targets only: no antiresonance to keep resonances away from
        with _stage(info.times, "spillover"):
            return info.guard().margins(info.pencil(), list(vals), info.ar_ws, band=info.band)
    except NotSupportedError:
        return None  # a host without M and K (measured receptances): no spill-over check

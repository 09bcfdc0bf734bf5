"""The margins of the fast check from the modes near the targets only: the other modes proven farther in float.

:func:`_near_margins` gives the :class:`~.results.Margin` of each target that
:func:`~.results._margins_of` gives on the modes of
:func:`~.results._enclosed` (after :func:`~.results._exact_rigid`), the same
Arb balls to the bit, while enclosing in Arb only the modes that can decide
them: those whose margin can be the least, the neighbours of each target,
and the modes whose enclosure may hold 0 (rigid-body modes) or may not be
positive.  For every other mode a float64 enclosure of its margin, padded far
beyond the rounding of both float64 and Arb, proves that its Arb ball lies
above the least margin's, on a known side of the target: then its only effect
on the fold ``pct = min(pct, |margin|)`` of :func:`~.results._margins_of` is
the outward rounding of ``arb_min`` (the same as a minimum with +inf), which
is reproduced.  When a proof fails, None: the caller encloses every mode.

A search needs only the margins (the least one and the nearest natural
frequency); on the helicopter this encloses about 6 of its 44 modes.
"""

import flint
import numpy as np

from .results import Margin, Resonance, _exact_rigid

_PAD = 1e-9
"""Relative padding of the float64 enclosures (the float64 and the Arb enclosures of a tight mode
differ by < 1e-12 relatively: both within 2^-52 of the exact interval's ends, widened by at most the
square of its relative radius, < 1e-6 here)."""

_TINY = flint.arb(2) ** -100

_TIGHT = 1e-6
"""A mode is screened in float64 only when its enclosure's relative radius (f + g / theta') is below this."""


def _screen(theta, f, g, tau):
    """Float64 enclosures of lambda for the modes in the order of :func:`_enclosed` (descending theta').

    (lo, hi, clear): ``clear[k]`` when mode k's theta' is so far above g that its Arb
    enclosure of theta is positive and its lambda is positive (no 0 inside, a finite w_n).
    """
    return _bounds(np.asarray(theta, dtype=float)[::-1], f, g, float(tau))


def _bounds(v, f, g, tf):
    """(lo, hi, clear) of :func:`_screen` for theta' = ``v`` (descending; one design, or a stack of rows with
    f and g columns): elementwise IEEE operations, so a stacked row is bitwise its design's own."""
    with np.errstate(all="ignore"):
        ok = (v > 0) & (f + g / v < _TIGHT) & (f < 0.5)
        lo = (1 - f) / (v + g) - tf
        hi = (1 + f) / (v - g) - tf
        pad = _PAD * (1 / v + abs(tf))
        lo, hi = lo - pad, hi + pad
    return lo, hi, ok & (lo > 0) & np.isfinite(hi)


def _target_screens(om_lo, om_hi, clear, ws):
    """Per target: (a_lo, side, near) of the clear modes from their float omega bounds (rows or one row).

    ``side`` of a clear mode outside the window, |margin| >= ``a_lo``, ``near``: a clear mode whose
    margin may be within 2 least + 1 of the least.
    """
    out = []
    for w in ws:
        wf = float(w)
        m_lo = (om_lo - wf) * (100 / wf) - _PAD * 100
        m_hi = (om_hi - wf) * (100 / wf) + _PAD * 100
        side = np.where(m_lo > 0, 1, np.where(m_hi < 0, -1, 0))
        a_lo = np.where(side > 0, m_lo, np.where(side < 0, -m_hi, 0.0))
        least = np.where(clear, np.maximum(np.abs(m_lo), np.abs(m_hi)), np.inf).min(axis=-1)
        out.append((a_lo, side, clear & (a_lo <= 2 * np.expand_dims(least, -1) + 1)))
    return out


def _screens(thetas, fgs, tau, ws):
    """The float screens of :func:`_near_margins` for a stack of designs, row d design d's: (clear, per target
    [(a_lo, side, near)]), each row the floats :func:`_near_margins` forms for that design alone (the same
    elementwise IEEE operations, a row's minimum its own).  ``fgs[d]`` None: a row of no use."""
    v = np.asarray(thetas, dtype=float)[:, ::-1]
    fg = np.array([(np.nan, np.nan) if x is None else x for x in fgs], dtype=float).reshape(len(v), 2)
    lo, hi, clear = _bounds(v, fg[:, :1], fg[:, 1:], float(tau))
    om_lo, om_hi = np.sqrt(np.where(clear, lo, 1.0)), np.sqrt(np.where(clear, hi, 1.0))
    return clear, _target_screens(om_lo, om_hi, clear, ws)


def _near_margins(pencil, theta, f, g, tau, t, ws, screen=None):
    """The margins of every target, the same as those of all the modes enclosed; None when not proven.

    ``theta`` ascending (float), f and g the float bounds, ``tau`` the shift (QQ) and ``t`` its
    arb, ``ws`` the targets (QQ); at the caller's precision (:data:`~.pencil._PREC`).  ``screen``:
    this design's row of :func:`_screens` (a candidate's designs screened at once), else formed here.
    """
    th = np.asarray(theta, dtype=float)[::-1].tolist()
    n = len(th)
    if not n:
        return None
    if screen is None:
        lo, hi, clear = _screen(theta, f, g, tau)
        with np.errstate(all="ignore"):
            om_lo, om_hi = np.sqrt(np.where(clear, lo, 1.0)), np.sqrt(np.where(clear, hi, 1.0))
        screen = clear, _target_screens(om_lo, om_hi, clear, ws)
    clear, per_target = screen
    bounds, want = [], ~clear
    for a_lo, side, near in per_target:
        want = want | near
        for k in (np.flatnonzero((side[1:] != side[:-1]) | (side[1:] == 0)) + 1).tolist():
            want[max(k - 2, 0):k + 2] = True  # the neighbours of the target, two on each side
        bounds.append((a_lo, side))
    # the modes wanted, enclosed as _enclosed encloses them (the same operations), up to its break
    c = flint.arb(1 / (1 + flint.arb(f))).union(1 / (1 - flint.arb(f)))
    gball = flint.arb(0, flint.arb(g).upper())
    exist, keys, found = n, [], []
    for k in np.flatnonzero(want).tolist():
        e = c * (flint.arb(th[k]) + gball)
        if not e > 0:
            exist = k
            break
        lam = 1 / e - t
        keys.append(k)
        found.append(Resonance(k + 1, lam, lam.nonnegative_part().sqrt() if not lam < 0 else flint.arb.nan(), None))
    modes = dict(zip(keys, _exact_rigid(pencil, tuple(found))))
    far = np.ones(exist, dtype=bool)
    far[keys] = False
    out = []
    for w, (a_lo, side) in zip(ws, bounds):
        m = _margin(w, modes, keys, exist, far, clear[:exist], a_lo[:exist], side[:exist])
        if m is None:
            return None
        out.append(m)
    return tuple(out)


def _repeat_min_inf(pct, count):
    """``count`` times pct = min(pct, +inf) (arb_min's outward rounding), stopping at a fixed point."""
    inf = flint.arb.pos_inf()
    for _ in range(count):
        new = pct.min(inf)
        if new.mid() == pct.mid() and new.rad() == pct.rad():
            break
        pct = new
    return pct


def _margin(w, modes, keys, exist, far, clear, a_lo, side):
    """The :class:`Margin` of target w, or None when the far modes are not proven above the least margin.

    ``modes`` the enclosed modes by index (``keys``, ascending), ``far`` the others below ``exist``;
    ``clear``, ``a_lo``, ``side`` their float screens (:func:`_near_margins`).
    """
    from .pencil import _qarb

    wq = _qarb(w)
    pm = {k: (r.omega - wq) * 100 / wq for k, r in modes.items() if r.omega.is_finite()}
    if not pm:
        return None
    ab = {k: abs(m) for k, m in pm.items()}
    # the modes that decide the least margin: every ball that reaches below the highest end among them
    top = min(b.upper() for b in ab.values())
    while True:  # (a margin of 2^-100 against the outward rounding of the fold's minima)
        dec = {k for k, b in ab.items() if not b.lower() > top + abs(top) * _TINY}
        new = max(ab[k].upper() for k in dec)
        if new == top:
            break
        top = new
    topf = float(top)
    if not (clear & (a_lo > topf * (1 + _PAD) + _PAD) & (side != 0))[far].all():
        return None
    # the fold of _margins_of: skipped before the first deciding mode (it replaces every earlier
    # minimum), then a minimum with +inf for each far mode (what a ball above the least one does)
    pct, started, prev = flint.arb.pos_inf(), False, -1
    for k in keys:
        if started:
            pct = _repeat_min_inf(pct, k - prev - 1)  # the far modes between
        if k in pm:
            started = started or k in dec
            if started:
                pct = pct.min(ab[k])
        prev = k
    if started:
        pct = _repeat_min_inf(pct, exist - 1 - prev)
    # the last finite mode below w and the first at or above it, by the margins' midpoints
    mids = side.astype(float)
    for k in keys:
        mids[k] = float(pm[k].mid()) if k in pm else np.nan
    neg, pos = np.flatnonzero(mids < 0), np.flatnonzero(mids >= 0)
    sides = []
    for k in (int(neg[-1]) if len(neg) else None, int(pos[0]) if len(pos) else None):
        if k is None:
            sides.append(None)
            continue
        if k not in pm:
            return None
        r = modes[k]
        sides.append(Resonance(r.mode, r.lam, r.omega, pm[k]))
    return Margin(w, sides[0], sides[1], pct)

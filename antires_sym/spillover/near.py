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
    v = np.asarray(theta, dtype=float)[::-1]
    tf = float(tau)
    with np.errstate(all="ignore"):
        ok = (v > 0) & (f + g / v < _TIGHT) & (f < 0.5)
        lo = (1 - f) / (v + g) - tf
        hi = (1 + f) / (v - g) - tf
        pad = _PAD * (1 / v + abs(tf))
        lo, hi = lo - pad, hi + pad
    clear = ok & (lo > 0) & np.isfinite(hi)
    return lo, hi, clear


def _near_margins(pencil, theta, f, g, tau, t, ws):
    """The margins of every target, the same as those of all the modes enclosed; None when not proven.

    ``theta`` ascending (float), f and g the float bounds, ``tau`` the shift (QQ) and ``t`` its
    arb, ``ws`` the targets (QQ); at the caller's precision (:data:`~.pencil._PREC`).
    """
    th = [float(x) for x in theta][::-1]
    n = len(th)
    lo, hi, clear = _screen(theta, f, g, tau)
    with np.errstate(all="ignore"):
        om_lo, om_hi = np.sqrt(np.where(clear, lo, 1.0)), np.sqrt(np.where(clear, hi, 1.0))
    bounds, want = [], set(int(k) for k in np.flatnonzero(~clear))
    for w in ws:
        wf = float(w)
        m_lo = 100 * (om_lo - wf) / wf - _PAD * 100
        m_hi = 100 * (om_hi - wf) / wf + _PAD * 100
        a_lo = np.where(m_lo > 0, m_lo, np.where(m_hi < 0, -m_hi, 0.0))  # |margin| >= a_lo
        a_hi = np.maximum(np.abs(m_lo), np.abs(m_hi))
        least = float(np.min(np.where(clear, a_hi, np.inf))) if n else np.inf
        window = clear & (a_lo <= 2 * least + 1)
        want.update(int(k) for k in np.flatnonzero(window))
        side = np.where(m_lo > 0, 1, np.where(m_hi < 0, -1, 0))  # of a clear mode outside the window
        change = np.flatnonzero((side[1:] != side[:-1]) | (side[1:] == 0)) + 1
        for k in change.tolist():  # the neighbours of the target, two on each side
            want.update(j for j in range(k - 2, k + 2) if 0 <= j < n)
        bounds.append((a_lo.tolist(), side.tolist()))
    # the modes wanted, enclosed as _enclosed encloses them (the same operations), up to its break
    c = flint.arb(1 / (1 + flint.arb(f))).union(1 / (1 - flint.arb(f)))
    gball = flint.arb(0, flint.arb(g).upper())
    exist, modes = n, {}
    for k in sorted(want):
        e = c * (flint.arb(th[k]) + gball)
        if not e > 0:
            exist = k
            break
        lam = 1 / e - t
        modes[k] = Resonance(k + 1, lam, lam.nonnegative_part().sqrt() if not lam < 0 else flint.arb.nan(), None)
    keys = [k for k in sorted(modes) if k < exist]
    exact = _exact_rigid(pencil, tuple(modes[k] for k in keys))
    modes = dict(zip(keys, exact))
    clear = clear.tolist()
    out = []
    for w, (a_lo, side) in zip(ws, bounds):
        m = _margin(w, modes, exist, clear, a_lo, side)
        if m is None:
            return None
        out.append(m)
    return tuple(out)


def _margin(w, modes, exist, clear, a_lo, side):
    """The :class:`Margin` of target w, or None when the far modes are not proven above the least margin."""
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
    for k in range(exist):
        if k not in modes and not (clear[k] and a_lo[k] > topf * (1 + _PAD) + _PAD and side[k] != 0):
            return None
    # the fold of _margins_of: skipped before the first deciding mode (it replaces every earlier
    # minimum), a minimum with +inf for each far mode after it (what a ball above the least one does)
    inf = flint.arb.pos_inf()
    pct, started = inf, False
    signs = []  # (mode index, sign of the margin's midpoint) of every finite mode, ascending
    for k in range(exist):
        if k in pm:
            signs.append((k, float(pm[k].mid())))
            if k in dec:
                started = True
            if started:
                pct = pct.min(ab[k])
        elif k not in modes:
            signs.append((k, float(side[k])))
            if started:
                pct = pct.min(inf)
    below = above = None
    for i, (_, s) in enumerate(signs):
        if s < 0:
            below = i
        elif s >= 0 and above is None:
            above = i
    sides = []
    for i in (below, above):
        if i is None:
            sides.append(None)
            continue
        k = signs[i][0]
        if k not in pm:
            return None
        r = modes[k]
        sides.append(Resonance(r.mode, r.lam, r.omega, pm[k]))
    return Margin(w, sides[0], sides[1], pct)

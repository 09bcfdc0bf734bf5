"""Several parameters (:mod:`antires_sym.multi`): zero curves in the plane of two parameters, and the
antiresonance locus p*(w) of one group."""

import mpmath
import numpy as np

from ..errors import InputError
from ._base import _MORE, COLORS, _axes, _line, _patch

# -- several parameters (antires_sym.multi) ---------------------------------------------------

def _plane_window(result, span):
    """(lo1, hi1, lo2, hi2): the solutions and the no-change point, padded, clipped to ``span``."""
    pts = [[float(b.mid()) for b in s.balls] for s in result.solutions
           if all(abs(float(b.mid())) < span for b in s.balls)]
    base = [0.0 if g.kind == "alpha" else 1.0 for g in result.groups]
    pts.append(base)
    lows = [float(g.lower) for g in result.groups]
    out = []
    for i in range(2):
        xs = [p[i] for p in pts] + [lows[i]]
        lo, hi = min(xs), max(xs)
        pad = 0.15 * (hi - lo) + 0.05
        out += [lo - pad, hi + pad]
    return out


def zero_curves(result, *, window=None, samples=400, span=10.0, title=None, ax=None):
    """The targets' zero curves E_j(p1, p2) = 0 in the plane of two parameters (antires_sym.multi).

    Each target's curve (its numerator after cancellation) is drawn in its own
    colour, the poles (Delta = 0 at each target frequency) dashed grey, the
    realizable region (alpha > -1, beta > 0) shaded; the certified solutions
    are marked by class, and an under-determined result's least-cost point with
    the level set of the cost through it.  ``window``: (lo1, hi1, lo2, hi2).
    Curves are contours of float evaluations of the exact polynomials (a
    picture of exact results); the marked points are the certified ones.
    """
    from ..multi.response import scaled_values

    if len(result.groups) != 2:
        raise InputError(f"zero_curves draws two parameters; this result has {len(result.groups)}")
    ax = _axes(ax, (6.5, 5.5))
    lo1, hi1, lo2, hi2 = window or _plane_window(result, span)
    A1, A2 = np.meshgrid(np.linspace(lo1, hi1, samples), np.linspace(lo2, hi2, samples))
    P = np.column_stack([A1.ravel(), A2.ravel()])
    g1, g2 = result.groups
    l1, l2 = float(g1.lower), float(g2.lower)
    ax.axvspan(max(l1, lo1), hi1, ymin=max(0.0, (l2 - lo2) / (hi2 - lo2)), ymax=1, color="#1b9e77", alpha=0.07,
               lw=0)
    ax.axvline(l1, color="#7f7f7f", lw=0.8, ls=":")
    ax.axhline(l2, color="#7f7f7f", lw=0.8, ls=":")
    handles = [_patch(color="#1b9e77", alpha=0.2, label="realizable region")]

    def contour(f, **kw):
        v = scaled_values(f, P).reshape(A1.shape)
        scale = np.max(np.abs(v)) or 1.0
        return ax.contour(A1, A2, v / scale, levels=[0.0], **kw)

    for resp in result.responses.values():
        contour(resp.Delta, colors="#bbbbbb", linestyles="dashed", linewidths=0.9)
    handles.append(_line([], [], color="#bbbbbb", ls="--", label="Δ = 0 (resonance)"))
    for i, (t, e) in enumerate(zip(result.targets, result.equations)):
        col = (COLORS["modified"], COLORS["original"], *_MORE)[i % 7]
        contour(e, colors=col, linewidths=1.6)
        handles.append(_line([], [], color=col, label=f"x_{t.dof} = 0 at ω = {t.w}"))
    marks = {"realizable": ("o", COLORS["realizable"]), "non-realizable": ("x", "#7f7f7f"),
             "spurious": ("s", COLORS["cancelled"])}
    for cls, (m, col) in marks.items():
        pts = [[float(b.mid()) for b in s.balls] for s in result.solutions if s.cls == cls]
        pts = [p for p in pts if lo1 <= p[0] <= hi1 and lo2 <= p[1] <= hi2]
        if pts:
            ax.plot(*zip(*pts), m, color=col, ms=7, mfc="none" if m != "x" else col, mew=1.6, linestyle="none")
            handles.append(_line([], [], marker=m, color=col, ls="none", mfc="none", label=cls))
    best = result.least_cost
    if best is not None:
        b = [float(v.mid()) for v in best.balls]
        ax.plot(*b, "*", color="#e6ab02", ms=16, mec="k", mew=0.8, zorder=5)
        handles.append(_line([], [], marker="*", color="#e6ab02", mec="k", ls="none", ms=12,
                              label=f"least cost ({', '.join(best.values[i].text[:8] for i in range(2))})"))
        if result.cost is not None and result.cost.kind == "weights":
            c1, c2 = (float(c) for c in result.cost.coefficients)
            level = float(best.cost.mid())
            ax.contour(A1, A2, c1 * A1**2 + c2 * A2**2 - level, levels=[0.0], colors="#e6ab02",
                       linestyles="dotted", linewidths=1.0)
    ax.set_xlim(lo1, hi1)
    ax.set_ylim(lo2, hi2)
    ax.set_xlabel(f"{result.groups[0].name}: {result.groups[0].describe()}", fontsize=8)
    ax.set_ylabel(f"{result.groups[1].name}: {result.groups[1].describe()}", fontsize=8)
    ax.legend(handles=handles, fontsize=7, loc="best")
    ax.set_title(title or f"zero curves on {result.model}", fontsize=9)
    return ax


def locus(result, *, samples=400, title=None, ax=None):
    """The antiresonance locus p*(ω) of one group (antires_sym.multi.locus): branches, folds, bands.

    The real roots of N(p, λ = ω²) are sampled in float along ω (exact
    polynomial, float roots: a picture); the turning points and band edges are
    the certified ones, the bands with a realizable antiresonance shaded.
    """
    ax = _axes(ax)
    lo, hi = (float(v) for v in result.w_range)
    ws = np.linspace(lo, hi, samples)
    f = result.curve
    deg = int(f.degrees()[0])
    pts_w, pts_p = [], []
    E = np.array(f.monoms(), dtype=float)
    c = np.array([float(v) for v in f.coeffs()])
    for w in ws:
        coeffs = np.zeros(deg + 1)
        np.add.at(coeffs, E[:, 0].astype(int), c * (w * w) ** E[:, 1])
        if not np.any(coeffs):
            continue
        r = np.polynomial.polynomial.polyroots(np.trim_zeros(coeffs, "b")) if np.count_nonzero(coeffs) > 1 else []
        for z in r:
            if abs(z.imag) <= 1e-9 * max(1.0, abs(z)):
                pts_w.append(w)
                pts_p.append(z.real)
    g = result.group
    ax.plot(pts_w, pts_p, ".", ms=1.5, color=COLORS["antiresonance"])
    ax.axhline(float(g.lower), color="#7f7f7f", lw=0.8, ls=":")
    for b in result.bands:
        ax.axvspan(float(b.lo), float(b.hi), color="#1b9e77", alpha=0.08, lw=0)
    for t in result.turning:
        ax.plot([float(t.w)], [float(mpmath.re(t.p))], "o", color="#d62728", mfc="none", ms=8)
    finite = [p for p in pts_p if abs(p) < 50]
    if finite:
        ax.set_ylim(min(finite + [float(g.lower)]) - 0.1, max(finite) + 0.1)
    ax.set_xlim(lo, hi)
    ax.set_xlabel("ω (rad/s)")
    ax.set_ylabel(f"{g.name}*: {g.describe()}", fontsize=8)
    ax.legend(handles=[_line([], [], marker=".", color=COLORS["antiresonance"], ls="none", label="antiresonances"),
                       _line([], [], marker="o", color="#d62728", mfc="none", ls="none", label="turning point"),
                       _patch(color="#1b9e77", alpha=0.2, label="realizable antiresonance exists")], fontsize=7)
    ax.set_title(title or f"locus of DOF {result.dof}", fontsize=9)
    return ax


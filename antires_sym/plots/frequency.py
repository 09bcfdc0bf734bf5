"""Frequency responses: abs(x_k(w)) of several structures with the exact resonances, antiresonances and
cancelled pairs marked (:mod:`antires_sym.zeros`), the natural frequencies, and a spectrum on a line."""

import numpy as np

from ..errors import InputError
from ._base import _MORE, COLORS, _axes, _line, _mark_bottom, _mark_top, log_scale

# -- frequency response ---------------------------------------------------------------------

def _float_array(A):
    """A DomainMatrix over QQ or ZZ as float64, each entry correctly rounded (p / q of Python ints is).

    The same numbers as ``np.array(A.to_Matrix(), dtype=float)`` without the SymPy Rationals in between
    (a tenth of the time); another domain goes through ``to_Matrix``.
    """
    if A.domain.is_QQ or A.domain.is_ZZ:
        rows = [[int(v.numerator) / int(v.denominator) if A.domain.is_QQ else float(int(v)) for v in row]
                for row in A.to_list()]
        return np.array(rows, dtype=float).reshape(A.shape)
    return np.array(A.to_Matrix(), dtype=float)


def _float_matrices(structure):
    K = _float_array(structure.K)
    M = _float_array(structure.M)
    C = _float_array(structure.C) if structure.damped else None
    f = _float_array(structure.f)[:, 0]
    return K, M, C, f


def resonances(structure, lo=0.0, hi=np.inf, *, dof=None, rtol=1e-6, exact=True):
    """Undamped natural frequencies (rad/s) in [lo, hi]: det(K - w^2 M) = 0, as floats for plotting.

    Exact by default: the certified roots of det(K - lambda M)
    (:func:`antires_sym.methods.appendant.natural_frequencies`), or with ``dof`` the
    poles that x_dof shows after the exact cancellation
    (:func:`antires_sym.zeros.response`): a mode that the load does not
    excite, or that does not move DOF k (an antisymmetric mode under a
    symmetric load), cancels exactly and gives no peak.  A damped structure's
    damping is left out here (its resonances are those of the undamped
    structure).

    ``exact=False`` (a float-only picture) takes the generalized eigenvalues
    of (K, M) in float64 that are finite, real and nonnegative, and with
    ``dof`` keeps the modes whose participation phi_k (phi . f) / (phi . M
    phi) exceeds ``rtol`` times the largest one.

    Examples
    --------
    >>> from antires_sym.models import helicopter
    >>> [round(float(w), 4) for w in resonances(helicopter(), 1, 40)]
    [25.3195, 30.0, 31.6329]
    >>> [round(float(w), 4) for w in resonances(helicopter(), 1, 40, dof=31)]
    [25.3195, 31.6329]
    """
    if exact:
        from ..zeros import Frequency, natural_frequencies, response

        s = structure.with_damping(None) if structure.damped else structure
        band = dict(lo=_qq_or_none(lo), hi=_qq_or_none(hi))
        found = response(s, dof).poles(dps=15, **band) if dof is not None \
            else natural_frequencies(s, dps=15, **band)
        return np.array(sorted(float(f) for f in found if isinstance(f, Frequency)))
    K, M, _, f = _float_matrices(structure)
    import scipy.linalg  # lazily: a figure without float resonances does not load SciPy

    lam, phi = scipy.linalg.eig(K, M)
    keep = np.isfinite(lam) & (np.abs(lam.imag) <= 1e-9 * np.maximum(1.0, np.abs(lam.real)))
    lam, phi = lam[keep].real, phi[:, keep].real
    if dof is not None:
        k = structure.dof_index(dof)
        part = np.abs(phi[k] * (f @ phi)) / np.abs(np.einsum("ij,ik,kj->j", phi, M, phi))
        keep = part > rtol * part.max()
        lam = lam[keep]
    w = np.sqrt(np.clip(lam, 0, None))
    return np.sort(w[(w >= lo) & (w <= hi)])


def _qq_or_none(x):
    """A float range end as an exact rational (its shortest decimal), None for 0 / infinity."""
    return None if x is None or not np.isfinite(x) else repr(float(x))


_FRF_BLOCK = 1 << 16
"""Entries of Z(w) built at once by :func:`_frf` (512 KB of float64, 33 frequencies for N = 44): the stack
of N x N matrices is solved in blocks of frequencies that fit in a core's L2 cache (1 MB here) beside
LAPACK's copy of each matrix, not as one array of 1500 N^2 entries (26 MB for N = 44), whose first
touch of every page cost more than the solves.  4 MB blocks (270 frequencies) took 1.6-2x the time of
these (benchmarks/README.md, bench_plots.py); the values are the same to the bit whatever the block."""


def _solve_block(K, M, C, f, wb):
    """x(w) for each w of ``wb``, one row each: Z(w) x = f by one batched LAPACK solve."""
    Z = K[None, :, :] - (wb ** 2)[:, None, None] * M[None, :, :]
    if C is not None:
        Z = Z + 1j * wb[:, None, None] * C[None, :, :]
    F = np.broadcast_to(f, (len(wb), len(f)))[..., None]
    return np.linalg.solve(Z, F)[:, :, 0]


def _frf(K, M, C, f, k, w, solved=None):
    """x_k at each w by direct solves (batched LAPACK, a block of frequencies at a time).

    Each frequency's Z(w) and solve are the same operations whatever the block, so the values are
    those of one batched solve of every frequency, to the bit.  ``solved`` (a dict, optional): x(w)
    of earlier calls for this structure, by w; the frequencies found there are not solved again
    (another DOF of one structure, drawn on the same grid: the same values to the bit), the others
    are solved and added.
    """
    n = len(f)
    step = max(1, _FRF_BLOCK // max(n * n, 1))
    if solved is None:
        out = np.empty(len(w), dtype=complex if C is not None else float)
        for a in range(0, len(w), step):
            out[a:a + step] = _solve_block(K, M, C, f, w[a:a + step])[:, k]
        return out
    todo = np.array([x for x in dict.fromkeys(w.tolist()) if x not in solved], dtype=float)
    for a in range(0, len(todo), step):
        wb = todo[a:a + step]
        solved.update(zip(wb.tolist(), _solve_block(K, M, C, f, wb)))
    return np.array([solved[x][k] for x in w.tolist()], dtype=complex if C is not None else float)


def _shared(pencils, kind, structure, make):
    """``make(structure)``, kept in ``pencils`` (the dict shared by the figures of a set, or None: not
    kept) under ``kind``; the structure is held beside it, so its id is not reused."""
    if pencils is None:
        return make(structure)
    kept = pencils.get((kind, id(structure)))
    if kept is None or kept[0] is not structure:
        kept = pencils[(kind, id(structure))] = (structure, make(structure))
    return kept[1]


def _exact_markers(structure, dof, lo, hi, pencils=None):
    """(resonances, antiresonances, cancelled, damped zeros) in [lo, hi], from the exact roots.

    Undamped: the certified poles, zeros and cancelled pairs of x_k
    (:mod:`antires_sym.zeros`).  Damped: the exact real zeros as
    antiresonances, and Re w of the complex poles and zeros (the peaks and
    dips sit there when the damping is light).  ``pencils`` (a dict, or
    None): the evaluated pencil of each structure, kept by identity beside
    the structure itself and reused, so that det Z is built once per structure.
    """
    from ..zeros import Frequency, response

    kept = pencils.get(id(structure)) if pencils is not None else None
    x = response(structure, dof, pencil=kept[1] if kept is not None and kept[0] is structure else None)
    if pencils is not None:
        pencils[id(structure)] = (structure, x.pencil)  # the structure is held: its id is not reused
    sp = x.spectrum(dps=15, lo=_qq_or_none(lo), hi=_qq_or_none(hi))

    def real(items):
        return np.array([float(f) for f in items if isinstance(f, Frequency)])

    def re(items):
        return np.array([float(f.w_enclosure.real.mid()) for f in items if not isinstance(f, Frequency)])

    def band(x):
        return x[(x >= lo) & (x <= hi)]

    res = np.sort(np.concatenate([real(sp.poles), band(re(sp.poles))]))
    # an undamped structure's zeros at no real frequency (lambda < 0 or complex) are not damped zeros:
    # no dip sits near Re w, so they are not drawn (they are listed by the Spectrum)
    damped = np.sort(band(re(sp.other_zeros))) if x.damped else np.array([])
    return res, real(sp.antiresonances), real(sp.cancelled), damped


def _float_markers(structure, dof, lo, hi, rtol=1e-6):
    """The same from float64 alone: the bordered pencil's real zeros (:func:`antires_sym.engines.pencil.frequencies`)
    and the eigenvalues of (K, M); a zero within 1e-6 (relative) of a mode x_k does not show is called cancelled."""
    from ..engines.pencil import frequencies

    res = resonances(structure, lo, hi, dof=dof, rtol=rtol, exact=False)
    modes = resonances(structure, lo, hi, exact=False)
    hidden = np.array([m for m in modes if not np.any(np.abs(res - m) <= 1e-9 * max(m, 1.0))])
    lam = frequencies(structure, dof).real()
    z = np.sqrt(lam[lam >= 0])
    z = z[(z >= lo) & (z <= hi)]
    near = np.array([bool(len(hidden)) and bool(np.any(np.abs(hidden - x) <= 1e-6 * max(x, 1.0))) for x in z],
                    dtype=bool)
    return res, z[~near], z[near], np.array([])


def frequency_response(structures, dof, *, lo=None, hi=None, samples=1500, w=None, title=None, ax=None,
                       exact=True, input=None, pencils=None):
    """abs(x_k(w)) against the excitation frequency, log scale, for several structures.

    The curve of each structure is solved directly in float64 at every
    frequency (Z(w) x = f, as :mod:`antires_sym.engines.numeric`): a picture.  The
    markers are the exact engine's (:mod:`antires_sym.zeros`): its resonances
    (the natural frequencies x_k shows) with ``^`` on the top edge, its
    antiresonances (exact zeros of x_k, also those closer to a resonance than
    any grid step) with ``v`` on the bottom edge, and its cancelled pairs (a
    mode that the load does not excite or that DOF k does not see: no peak and
    no zero) with ``x`` on the bottom edge, in the curve's colour.  A damped
    structure's complex zeros are hollow ``v`` at Re w.  The excitation
    frequency ``w`` of the design is a dashed black line.

    Parameters
    ----------
    structures : Structure, or sequence of (label, Structure), or dict
        E.g. ``[("original", s), ("modified", s.with_scaled(...))]``; a
        coupled structure from :func:`~antires_sym.methods.appendant.assemble_coupled`.
    dof : int
    lo, hi : float, optional
        Frequency range, rad/s (lo > 0: a free-free structure has rigid-body
        modes at w = 0); by default from the first structure's natural
        frequencies (a third of the lowest nonzero one to 1.5 times the highest, at most
        three decades).
    samples : int
    w : number, optional
        The design's excitation frequency, marked with a dashed line; none by default.
    exact : bool
        False: markers from float64 only (the bordered pencil in lambda and
        the eigenvalues of (K, M), :func:`_float_markers`), for a picture of a
        model that should not be solved exactly.
    input : int, optional
        Draw the receptance R[dof, input] (a unit force at DOF ``input``)
        instead of the response to each structure's load.
    pencils : dict, optional
        Shared between calls (e.g. ``{}`` for a set of figures): the exact
        pencil of each structure drawn is kept there and reused, so that
        several DOF or figures of one structure build det(K - w^2 M) once,
        and so are its float matrices and its solved x(w), so that a
        frequency solved for one DOF is not solved again for another (the
        markers and curves are the same as without it, to the bit).

    Returns
    -------
    matplotlib.axes.Axes
        One line per structure, labelled with its label, data (w, |x_k|);
        the markers are the lines labelled ``"<label>: antiresonance"``,
        ``"<label>: resonance"``, ``"<label>: cancelled"`` (and
        ``"<label>: damped zero"``), x data: their frequencies.

    Examples
    --------
    Two masses, load on the first: x_1 = 0 at w^2 = k_2 / m_2 = 400.

    >>> from sympy import QQ
    >>> from sympy.polys.matrices import DomainMatrix
    >>> K = DomainMatrix([[QQ(1400), QQ(-400)], [QQ(-400), QQ(400)]], (2, 2), QQ)
    >>> M = DomainMatrix([[QQ(2), QQ(0)], [QQ(0), QQ(1)]], (2, 2), QQ)
    >>> from antires_sym.model import Structure
    >>> s = Structure(M=M, K=K, f=DomainMatrix([[QQ(1)], [QQ(0)]], (2, 1), QQ))
    >>> ax = frequency_response([("two masses", s)], 1, lo=1, hi=100, w=None)
    >>> [float(x) for l in ax.lines if l.get_label() == "two masses: antiresonance" for x in l.get_xdata()]
    [20.0]
    """
    if hasattr(structures, "M"):
        structures = [("", structures)]
    elif isinstance(structures, dict):
        structures = list(structures.items())
    if lo is None or hi is None:
        dlo, dhi = _default_range(structures[0][1])
        lo = dlo if lo is None else lo
        hi = dhi if hi is None else hi
    if not 0 < lo < hi:
        raise InputError(f"frequency range must satisfy 0 < lo < hi, got lo = {lo}, hi = {hi}")
    ax = _axes(ax)
    units = getattr(structures[0][1], "units", None)
    palette = (COLORS["original"], COLORS["modified"]) + _MORE
    base = np.geomspace(lo, hi, samples)
    for i, (label, s) in enumerate(structures):
        k = s.dof_index(dof)
        if input is not None:
            j = s.dof_index(input)
            s = s.with_load([1 if r == j else 0 for r in range(s.N)])
        color = palette[i % len(palette)]
        K, M, C, f = _shared(pencils, "float matrices", s, _float_matrices)
        res, zeros, cancelled, damped_zeros = _exact_markers(s, dof, lo, hi, pencils) if exact else \
            _float_markers(s, dof, lo, hi)
        # refine next to each marked frequency so that peaks and dips are drawn deep
        special = np.concatenate([res, zeros, cancelled, damped_zeros])
        near = [r * (1 + sgn * np.logspace(-8, -2, 16)) for r in special for sgn in (-1, 1)]
        ws = np.unique(np.concatenate([base] + near)) if near else base
        ws = ws[(ws >= lo) & (ws <= hi) & ~np.isin(ws, np.concatenate([res, cancelled]))]
        amp = np.abs(_frf(K, M, C, f, k, ws, _shared(pencils, "x(w)", s, lambda _: {})))
        for r in res:
            j = np.searchsorted(ws, r)
            ws, amp = np.insert(ws, j, r), np.insert(amp, j, np.nan)
        name = label or s.name
        ax.plot(ws, amp, color=color, linewidth=1.2, label=name)
        _mark_top(ax, res, marker="^", markersize=6, color=color, label=f"{name}: resonance", gid="resonance")
        _mark_bottom(ax, zeros, marker="v", markersize=7, color=color, label=f"{name}: antiresonance",
                     gid="antiresonance")
        _mark_bottom(ax, cancelled, marker="x", markersize=7, markeredgewidth=1.6, color=color,
                     label=f"{name}: cancelled", gid="cancelled")
        if len(damped_zeros):
            _mark_bottom(ax, damped_zeros, marker="v", markersize=7, markerfacecolor="none", color=color,
                         label=f"{name}: damped zero", gid="damped zero")
    if w is not None and lo <= float(w) <= hi:
        ax.axvline(float(w), color="black", linestyle="--", linewidth=0.9, label=f"ω = {w} rad/s")
    marks = ("resonance", "antiresonance", "cancelled", "damped zero")
    handles = [h for h in ax.lines if h.get_gid() not in marks]
    drawn = {h.get_gid() for h in ax.lines if h.get_gid() in marks and len(h.get_xdata())}
    for gid, m, text, extra in (("resonance", "^", "resonance (peak of x_k)", {}),
                                ("antiresonance", "v", "antiresonance (x_k = 0)", {}),
                                ("cancelled", "x", "cancelled pair (mode not excited or not seen)", {}),
                                ("damped zero", "v", "damped zero (Re ω)", {"markerfacecolor": "none"})):
        if gid in drawn:  # a legend lists only what is drawn
            handles.append(_line([], [], marker=m, linestyle="none", color="0.4", label=text, **extra))
    log_scale(ax, "x")
    log_scale(ax, "y")
    ax.set_xlim(lo, hi)
    if hi / lo < 100:  # two decades or less: plain numbers on the minor ticks too (20, 30, ...; not 5.9 x 10^1)
        from matplotlib.ticker import LogFormatter

        for axis_formatter in (ax.xaxis.set_major_formatter, ax.xaxis.set_minor_formatter):
            axis_formatter(LogFormatter(labelOnlyBase=False, minor_thresholds=(2, 0.5)))
    ax.set_xlabel("excitation frequency ω (rad/s)")
    ax.set_ylabel(_units_axis(units, f"|x_{dof}(ω)|", "receptance" if input is not None else None))
    ax.legend(handles=handles, fontsize=7, loc="best")
    if title:
        ax.set_title(title, fontsize=10)
    return ax


def _units_axis(units, text, quantity):
    return units.axis(text, quantity) if units is not None and quantity is not None else text


def _default_range(structure):
    """(lo, hi) rad/s around a structure's natural frequencies (float eigenvalues of (K, M))."""
    import scipy.linalg

    K, M, _, _ = _float_matrices(structure)
    try:
        lam = scipy.linalg.eigh(K, M, eigvals_only=True)
    except (np.linalg.LinAlgError, ValueError):
        lam = np.linalg.eigvals(np.linalg.solve(M, K)).real
    w = np.sqrt(lam[lam > 1e-9 * max(np.max(np.abs(lam)), 1.0)])
    if not len(w):
        return 0.1, 100.0
    lo, hi = float(np.min(w)) / 3, float(np.max(w)) * 1.5
    return lo, min(hi, lo * 1e3)


def spectrum_plot(spectrum, *, ax=None, title=None):
    """The real frequencies of a :class:`~antires_sym.zeros.Spectrum` on a line: antiresonances (v),
    cancelled pairs (x), poles (^); returns the Axes."""
    ax = _axes(ax, (8.0, 2.2))
    style = {"antiresonance": ("v", COLORS["antiresonance"]), "cancelled": ("x", COLORS["cancelled"]),
             "pole": ("^", COLORS["pole"])}
    for kind, items in (("antiresonance", spectrum.antiresonances), ("cancelled", spectrum.cancelled),
                        ("pole", spectrum.poles)):
        xs = [float(f.w) for f in items if hasattr(f, "hz_radius")]
        if xs:
            m, c = style[kind]
            ax.plot(xs, [0.0] * len(xs), m, color=c, linestyle="none", markersize=8, label=f"{kind} ({len(xs)})")
    ax.set_yticks([])
    ax.set_xlabel("ω (rad/s)")
    if ax.lines:
        ax.legend(fontsize=7, loc="best")
    if title:
        ax.set_title(title, fontsize=9)
    return ax


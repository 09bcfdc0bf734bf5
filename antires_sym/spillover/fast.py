"""The fast check: the residuals of a float eigenbasis bounded from float64 products (no Arb products).

:func:`_float_residuals` bounds ||X^T A(p) X - I|| and ||X^T M(p) X -
diag(theta')|| with Higham's a priori rounding bounds; :func:`_float_modes`
uses them when they are tight enough (else the Arb check of
:mod:`.certified` runs).  See :mod:`antires_sym.spillover`.
"""

import math

import flint
import numpy as np

from .near import _near_margins
from .pencil import _PREC, _excess, _qarb
from .results import _enclosed, _exact_rigid, _margins_of

_U = 2.0 ** -53
"""The unit roundoff of float64 (round to nearest)."""

_TINY = 2.0 ** -1000
"""An absolute term, far above what underflow can lose in one operation (2^-1074)."""

_SAFE = 1 + 2.0 ** -40
"""The rounding of the bounds' own arithmetic (chains of < 100 operations on nonnegative numbers, each
within u = 2^-53 relatively, so < 2^-46 in all): every bound is multiplied by this."""

_FLOAT_TIGHT = 2.0 ** -23
"""The float-bounded check is used when its margins and the modes beside the targets come out with a
relative radius below this (about 1.2e-7: their 6 printed digits need 1e-6); else the Arb check is run.
On the helicopter f is about 4e-10, so that margins of 1 % and more are decided by the float check."""


def _gamma(k):
    """gamma_k = k u / (1 - k u) (Higham, *Accuracy and Stability of Numerical Algorithms*, Lemma 3.1)."""
    return k * _U / (1 - k * _U)


def _up(x):
    """A float64 >= the arb x (its upper end, rounded up)."""
    hi = x.upper()
    v = float(hi)
    return math.nextafter(v, math.inf) if flint.arb(v) < hi else v


def _fro(Z, k):
    """A float64 >= ||Z||_F for the float64 matrix Z, whose entries are bounds or exact values.

    The computed sqrt(sum z^2) of k entries errs by at most gamma_(k+2)
    relatively, plus what underflowing squares lose (< k 2^-1074 in the sum).
    """
    return float(np.sqrt(np.sum(Z * Z))) * (1 + 2 * _gamma(k + 2)) + math.sqrt(k) * 2.0 ** -500


def _float_residuals(pencil, balls, tau, theta, X):
    """Upper bounds (f, g) of ||X^T A(p) X - I||_F and ||X^T M(p) X - diag(theta')||_F from float64 work.

    For every p in ``balls``, A(p) = K(p) + tau M(p), with the exact K(p), M(p)
    of the pencil.  Write P(p) = P0 + sum_i p_i P_i for K or M, P0f, P_if
    their float64 parts with exact error bounds E0 >= |P0 - P0f|, E_i >=
    |P_i - P_if| (:meth:`Pencil.float_errors`), a_i = float(mid p_i),
    rho_i >= |p_i - a_i|, and Pf = fl(P0f + sum a_i P_if) as the solver had it.
    Then entrywise

        |P(p) - Pf| <= E0 + sum |a_i| E_i + sum rho_i (|P_if| + E_i)
                       + gamma_2g (|P0f| + sum |a_i| |P_if|)   =: Delta_P,

    and S = fl(X^T Y), Y = fl(Pf X) (any order of summation, FMA or not;
    Higham Eq. 3.5 for each of the two products of length N, the second
    one's bound taken on the computed Y) satisfies

        |X^T P(p) X - S| <= |X|^T (Delta_P + gamma_N |Pf|) |X| + gamma_N |X|^T |Y|,

    whose right side is computed in float64 and inflated by
    (1 + 2 gamma_N)^2 (a product of nonnegative matrices is computed within
    gamma_N relatively), plus an absolute 2^-1000 per entry against
    underflow.  With S_K, S_M so bounded (B_K, B_M), tau_f = float(tau)
    and C_f = fl(S_K + tau_f S_M - I), G_f = fl(S_M - diag(theta')):

        f <= ||C_f|| + ||B_K|| + tau ||B_M|| + |tau - tau_f| ||S_M||
             + gamma_3 (||S_K|| + tau_f ||S_M|| + sqrt(N)),
        g <= (1 + 2u) ||G_f|| + ||B_M||,

    Frobenius norms each rounded up (:func:`_fro`); the rounding of these
    bounds' own arithmetic is covered by :data:`_SAFE`.  Unlike the Arb
    products this costs a few float64 matrix products; the bounds are looser (about N u |X|^T |A| |X|: 4e-10 on the
    helicopter, whose 10^10 lb/ft interface spring cancels in X^T K X), and
    :func:`_float_modes` falls back to Arb when they are not tight.  None
    when something is not finite.
    """
    P0, absP0, E0, terms = pencil._float_stacks()
    a = [float(b.mid()) for b in balls]
    rho = [_up(abs(b - flint.arb(x))) for b, x in zip(balls, a)]
    N, ng = pencil.N, len(balls)
    ax = np.abs(X)
    inflate = (1 + 2 * _gamma(N)) ** 2 * _SAFE
    with np.errstate(all="ignore"):
        # K and M side by side: index 0 of each stack is K, 1 is M
        Pf, Q, D = P0.copy(), absP0.copy(), E0.copy()
        for ai, ri, (Pi, absPi, Ei) in zip(a, rho, terms):
            Pf += ai * Pi  # as Pencil.float_matrices forms it
            Q += abs(ai) * absPi
            D += abs(ai) * Ei + ri * (absPi + Ei)
        R = D + _gamma(2 * ng) * Q + _gamma(N) * np.abs(Pf)
        Y = Pf @ X
        S = X.T @ Y
        B = (ax.T @ (R @ ax) + _gamma(N) * (ax.T @ np.abs(Y))) * inflate + _TINY * (1 + float(ax.sum())) ** 2
        SK, SM = S
        BK, BM = B
        tf = float(tau)
        dtau = _excess(tau, tf)
        I = np.eye(N)
        Cf = SK + tf * SM - I
        Gf = SM - np.diag(np.asarray(theta, dtype=float))
        k = N * N
        nSK, nSM = _fro(SK, k), _fro(SM, k)
        f = (_fro(Cf, k) + _fro(BK, k) + (tf + dtau) * _fro(BM, k) + dtau * nSM
             + _gamma(3) * (nSK + tf * nSM + math.sqrt(N))) * _SAFE
        g = ((1 + 2 * _U) * _fro(Gf, k) + _fro(BM, k)) * _SAFE
    if not (math.isfinite(f) and math.isfinite(g)):
        return None
    return f, g


def _float_residuals_many(pencil, balls_list, tau, thetas, Xs):
    """:func:`_float_residuals` of a stack of designs of one pencil: one stacked product for all of them.

    ``balls_list[d]`` are design d's parameter balls, ``thetas[d]``, ``Xs[d]``
    its float eigenbasis (arrays of shape (D, N) and (D, N, N)).  The same
    bounds, term by term, with a leading design axis: every elementwise step
    is the one :func:`_float_residuals` takes, and the products' bounds hold
    for any order of summation, so each (f, g) is as rigorous as one design's.
    A list of (f, g), None where something is not finite.
    """
    P0, absP0, E0, terms = pencil._float_stacks()
    D, N, ng = len(balls_list), pencil.N, len(terms)
    if D == 0:
        return []
    a = np.array([[float(b.mid()) for b in balls] for balls in balls_list], dtype=float).reshape(D, ng)
    rho = np.array([[_up(abs(b - flint.arb(x))) for b, x in zip(balls, row)]
                    for balls, row in zip(balls_list, a.tolist())], dtype=float).reshape(D, ng)
    Xs = np.asarray(Xs, dtype=float)
    ax = np.abs(Xs)
    inflate = (1 + 2 * _gamma(N)) ** 2 * _SAFE
    support = pencil._float_support() if np.isfinite(a).all() and np.isfinite(rho).all() else False
    with np.errstate(all="ignore"):
        # axes: design, K or M (0 or 1), N, N
        if support:  # the same sums on the entries the terms touch; elsewhere they are P0, |P0|, E0 exactly
            Pf, R = _sums_on_support(support, P0, absP0, E0, a, rho, D, N, ng)
        else:
            Pf, Q, Dl = P0[None], absP0[None], E0[None]  # broadcast over the designs by the first term
            for i, (Pi, absPi, Ei) in enumerate(terms):
                ai, ri = a[:, i, None, None, None], rho[:, i, None, None, None]
                Pf = Pf + ai * Pi  # as Pencil.float_matrices forms it
                Q = Q + np.abs(ai) * absPi
                Dl = Dl + (np.abs(ai) * Ei + ri * (absPi + Ei))
            if not terms:
                Pf, Q, Dl = (np.repeat(x[None], D, axis=0) for x in (P0, absP0, E0))
            R = Dl + _gamma(2 * ng) * Q + _gamma(N) * np.abs(Pf)
        X4, ax4 = Xs[:, None], ax[:, None]
        XT4, axT4 = np.swapaxes(X4, -1, -2), np.swapaxes(ax4, -1, -2)
        # The same elementwise steps and products as written in _float_residuals, in place where an
        # operand is no longer needed (each step's floats are those of the expression: elementwise
        # IEEE operations, and the products into a C-contiguous output, as they were): the (D, 2, N, N)
        # temporaries were a third of this function's time.
        Y = Pf @ X4
        S = XT4 @ Y
        np.abs(Y, out=Y)
        tiny = _TINY * (1 + ax.sum(axis=(1, 2))) ** 2
        RA = R @ ax4
        B = np.matmul(axT4, RA, out=Pf)             # |X|^T (R |X|), into Pf (no longer needed)
        AY = np.matmul(axT4, Y, out=RA)             # |X|^T |Y|
        AY *= _gamma(N)
        B += AY
        B *= inflate
        B += tiny[:, None, None, None]
        SK, SM = S[:, 0], S[:, 1]
        BK, BM = B[:, 0], B[:, 1]
        tf = float(tau)
        dtau = _excess(tau, tf)
        Cf = tf * SM
        Cf += SK
        Cf -= np.eye(N)
        Gf = SM.copy()
        idx = np.arange(N)
        Gf[:, idx, idx] -= np.asarray(thetas, dtype=float)
        k = N * N
        sq = np.empty((D, N, N))

        def fro(Z):  # _fro over the last two axes (the squares in one C-contiguous buffer, as Z * Z is)
            np.multiply(Z, Z, out=sq)
            return np.sqrt(np.sum(sq, axis=(-2, -1))) * (1 + 2 * _gamma(k + 2)) + math.sqrt(k) * 2.0 ** -500

        nSK, nSM, nBM = fro(SK), fro(SM), fro(BM)
        f = (fro(Cf) + fro(BK) + (tf + dtau) * nBM + dtau * nSM
             + _gamma(3) * (nSK + tf * nSM + math.sqrt(N))) * _SAFE
        g = ((1 + 2 * _U) * fro(Gf) + nBM) * _SAFE
    return [(float(fi), float(gi)) if math.isfinite(fi) and math.isfinite(gi) else None
            for fi, gi in zip(f.tolist(), g.tolist())]


def _sums_on_support(support, P0, absP0, E0, a, rho, D, N, ng):
    """Pf and R of :func:`_float_residuals_many` (shape (D, 2, N, N)), their sums formed on the support only.

    ``support`` from :meth:`Pencil._float_support`: off it every term is +-0, so that each sum is its
    first term exactly and R is (E0 + gamma |P0|) + gamma |P0| there, the same floats as the sums over
    every entry (``tests/test_spillover.py`` compares them bitwise).
    """
    index, (P0s, absP0s, E0s), terms = support
    Pfs, Qs, Dls = P0s[None], absP0s[None], E0s[None]
    for i, (Pi, absPi, Ei) in enumerate(terms):
        ai, ri = a[:, i, None], rho[:, i, None]
        Pfs = Pfs + ai * Pi
        Qs = Qs + np.abs(ai) * absPi
        Dls = Dls + (np.abs(ai) * Ei + ri * (absPi + Ei))
    g2, gN = _gamma(2 * ng), _gamma(N)
    Pf = np.repeat(P0[None], D, axis=0)
    Pf[(slice(None),) + index] = Pfs
    R = np.repeat((E0 + g2 * absP0 + gN * np.abs(P0))[None], D, axis=0)
    R[(slice(None),) + index] = Dls + g2 * Qs + gN * np.abs(Pfs)
    return Pf, R


_COMPUTE = object()


def _float_modes(pencil, balls, tau, theta, X, ws, fg=_COMPUTE, all_modes=True, screen=None):
    """The modes and margins of :func:`_modes` with f and g bounded from float64 products.

    ``(modes, margins)`` by :func:`_float_residuals` (or the bounds ``fg``
    given, from :func:`_float_residuals_many`); None when the bounds
    are not finite or not tight enough to report what the Arb check would:
    every margin (percent) and the modes on either side of each target must
    come out with a relative radius below :data:`_FLOAT_TIGHT` (their 6
    printed digits need 1e-6).  The caller then runs the Arb check.  With ``all_modes`` False the
    margins come from the modes near the targets only (:func:`~.near._near_margins`, the same
    balls) and ``modes`` is None.
    """
    if fg is _COMPUTE:
        fg = _float_residuals(pencil, balls, tau, theta, X)
    if fg is None or not fg[0] < _FLOAT_TIGHT:
        return None
    with flint.ctx.workprec(_PREC):
        result = None if all_modes else _near_margins(pencil, theta, fg[0], fg[1], tau, _qarb(tau), ws, screen)
        if result is not None:
            modes = None
        else:
            th = [flint.arb(float(v)) for v in theta]
            # the rigid-body modes shown as the exact 0 before the margins (which the caller would redo after)
            modes = _exact_rigid(pencil, _enclosed(th, flint.arb(fg[0]), flint.arb(fg[1]), _qarb(tau)))
            result = _margins_of(modes, ws) if modes else None
        if result is None:
            return None
        for m in result:
            balls = [m.percent] + [r.omega for r in (m.below, m.above) if r is not None]
            if not all(b.is_finite() and b.rad() < abs(b).lower() * _FLOAT_TIGHT for b in balls):
                return None
    return modes, result

"""The checks of one design: the float eigenbasis, its Arb (certified) check, the mpmath fallback, the float path.

:func:`_certified` is :meth:`Guard.margins <antires_sym.spillover.Guard.margins>`,
:func:`_float` is :meth:`Guard.float_margins <antires_sym.spillover.Guard.float_margins>`.
"""


import flint
import mpmath
import numpy as np
from sympy import QQ

from ..errors import InputError, InvalidValueError, NotSupportedError, PrecisionError
from ..rational import as_rational
from .fast import _COMPUTE, _float_modes, _float_residuals_many
from .near import _screens
from .pencil import _MP_DPS, _PREC, _mpf_arb, _qarb
from .results import Resonance, Spillover, _enclosed, _exact_rigid, _margins_of


def _targets(targets):
    out = tuple(as_rational(w, "target frequency w", positive=True) for w in targets)
    if not out:
        raise InputError("no target frequency given")
    return out


def _tau(ws):
    """A rational shift near the targets' lambda (their mean)."""
    return sum((w * w for w in ws), QQ(0)) / len(ws)


def _band(band):
    if band is None:
        return None
    b = as_rational(band, "band (percent)")
    if b < 0:
        raise InvalidValueError(f"the band must be >= 0 percent, got {band!r}")
    return b


def _eigh(M, A, what):
    """theta (ascending) and X of M x = theta A x, X^T A X = I (LAPACK dsygvd; A must be positive definite)."""
    from scipy.linalg import lapack

    if not (np.isfinite(M).all() and np.isfinite(A).all()):
        raise NotSupportedError(f"the matrices of {what} are not finite")
    theta, X, info = lapack.dsygvd(M, A)  # what scipy.linalg.eigh(M, A) calls, without its checks
    if info:  # > N: A not positive definite; 1..N: no convergence
        raise NotSupportedError(
            f"K + tau M of {what} is not positive definite: the modified structure has a mode with neither "
            "mass nor stiffness, or a negative stiffness; its natural frequencies are not a definite "
            "eigenproblem")
    return theta, X


def _float_many(pencil, values_list, targets, band):
    """:func:`_float` of many designs of one pencil: one stacked eigensolve (:func:`_eigh_many`)."""
    values_list = [tuple(v) for v in values_list]
    if not values_list:
        return []
    ws = _targets(targets)
    mids = np.array([[float(b.mid()) for b in pencil.values(v)] for v in values_list], dtype=float)
    Ks, Ms = pencil.float_matrices_many(mids)
    tau = float(_tau(ws))
    basis = _eigh_many(Ms, Ks + tau * Ms)
    if basis is None:
        return [_float(pencil, v, targets, band) for v in values_list]
    return [_float(pencil, v, targets, band, theta=th) for v, th in zip(values_list, basis[0])]


def _float(pencil, values, targets, band, theta=None):
    ws, band = _targets(targets), _band(band)
    balls = pencil.values(values)  # the checks of the certified route
    tau = float(_tau(ws))
    if theta is None:
        K, M = pencil.float_matrices([float(b.mid()) for b in balls])
        theta, _ = _eigh(M, K + tau * M, pencil.guard.structure.name)
    # ascending lambda <-> descending theta (theta > 0); theta <= 0: no mass, lambda unbounded
    lam = sorted(1 / t - tau for t in theta if t > 0)
    modes = tuple(Resonance(k + 1, float(l), float(np.sqrt(max(l, 0.0))), None) for k, l in enumerate(lam))
    modes = _exact_rigid(pencil, modes)
    return Spillover(tuple(values), _margins_of(modes, ws), band, certified=False, modes=modes)


def _eigh_many(Ms, As):
    """theta (ascending) and X of M_d x = theta A_d x for a stack of pencils (shape (D, N, N)), or None.

    The steps LAPACK's dsygvd takes for one pencil (Cholesky A = L L^T, the
    standard form L^-1 M L^-T, its symmetric eigensolver, X = L^-T Q), each
    done by NumPy on the whole stack at once.  None when a matrix is not
    finite or an A is not positive definite: the caller then solves design by
    design (:func:`_eigh`), which names the failure.
    """
    if not (np.isfinite(Ms).all() and np.isfinite(As).all()):
        return None
    try:
        L = np.linalg.cholesky(As)
    except np.linalg.LinAlgError:
        return None
    Li = np.linalg.inv(L)
    LiT = np.swapaxes(Li, -1, -2)
    theta, Q = np.linalg.eigh(Li @ Ms @ LiT)  # the lower triangle, as dsyevd reads it
    return theta, LiT @ Q


def _certified_many(pencil, values_list, targets, band, fast=False, all_modes=True):
    """:func:`_certified` of many designs of one pencil: one stacked eigensolve and residual product for all.

    The float eigenbases come from :func:`_eigh_many` and, with ``fast``, the
    float bounds of their residuals from :func:`~.fast._float_residuals_many`;
    each design is then checked as :func:`_certified` checks it (Arb where the
    float bounds are not tight, mpmath where the float basis does not do).
    """
    values_list = [tuple(v) for v in values_list]
    if not values_list:
        return []
    ws = _targets(targets)
    balls_list = [pencil.values(v) for v in values_list]
    tau = _tau(ws)
    mids = np.array([[float(b.mid()) for b in balls] for balls in balls_list], dtype=float)
    Ks, Ms = pencil.float_matrices_many(mids)
    basis = _eigh_many(Ms, Ks + float(tau) * Ms)
    if basis is None:
        return [_certified(pencil, v, targets, band, fast, all_modes=all_modes) for v in values_list]
    thetas, Xs = basis
    fgs = _float_residuals_many(pencil, balls_list, tau, thetas, Xs) if fast else [None] * len(values_list)
    screens = None
    if fast and not all_modes:  # the float screens of the modes near the targets, every design at once
        clear, per_target = _screens(thetas, fgs, tau, ws)
        screens = [(clear[d], [(a[d], s[d], n[d]) for a, s, n in per_target]) for d in range(len(values_list))]
    return [_certified(pencil, v, targets, band, fast, basis=(thetas[d], Xs[d]), fg=fgs[d], balls=balls_list[d],
                       all_modes=all_modes, screen=None if screens is None else screens[d])
            for d, v in enumerate(values_list)]


def _certified(pencil, values, targets, band, fast=False, basis=None, fg=_COMPUTE, balls=None, all_modes=True,
               screen=None):
    ws, band = _targets(targets), _band(band)
    balls = pencil.values(values) if balls is None else balls
    tau = _tau(ws)
    if basis is None:
        K, M = pencil.float_matrices([float(b.mid()) for b in balls])
        theta, X = _eigh(M, K + float(tau) * M, pencil.guard.structure.name)
    else:
        theta, X = basis
    quick = _float_modes(pencil, balls, tau, theta, X, ws, fg, all_modes, screen) if fast else None
    if quick is not None:
        modes, result = quick
    else:
        modes = _modes(pencil, balls, tau, theta, X, _PREC)
        result = None if modes is None else _margins_of(modes, ws)
    for dps in _MP_DPS:
        if result is not None and (band is None or all(m.within(band) is not None for m in result)):
            break
        theta_mp, X_mp = _mp_eigenbasis(pencil, balls, tau, dps)
        better = _modes(pencil, balls, tau, theta_mp, X_mp, int(dps * 3.33) + 64)
        if better is not None:
            modes, result = better, _margins_of(better, ws)
    if result is not None and modes is not None:
        exact = _exact_rigid(pencil, modes)
        if exact is not modes:
            modes, result = exact, _margins_of(exact, ws)
    if result is None:
        raise PrecisionError("the spill-over check could not certify the eigenbasis of the modified structure "
                             f"(||X^T A X - I|| >= 1 even at {_MP_DPS[-1]} digits)")
    undecided = band is not None and any(m.within(band) is None for m in result)
    return Spillover(tuple(values), result, band, certified=True, undecided=undecided, modes=modes)


def _to_arb_mat(X):
    """A float or mpmath matrix (list of rows or ndarray) as an exact arb_mat."""
    if isinstance(X, np.ndarray):
        return flint.arb_mat(X.tolist())
    return flint.arb_mat([[_mpf_arb(v) for v in row] for row in X])


def _diag(values):
    n = len(values)
    D = flint.arb_mat(n, n)
    for i, v in enumerate(values):
        D[i, i] = v
    return D


def _norm_upper(E):
    """An arb upper bound of ||E||_2: the Frobenius norm, enclosed (its upper end)."""
    s = flint.arb(0)
    for e in E.entries():
        s += e * e
    return flint.arb(s.upper()).sqrt()


def _modes(pencil, balls, tau, theta, X, prec):
    """Every finite mode, ascending, with Weyl-Ostrowski enclosures; None when ||C - I|| >= 1.

    The residual norms f and g are enclosed in Arb (exact products at ``prec`` bits).
    """
    with flint.ctx.workprec(prec):
        K, M = pencil.arb_matrices(balls, prec)
        t = _qarb(tau)
        Xa = _to_arb_mat(X)
        Xt = Xa.transpose()
        th = [flint.arb(float(v)) if isinstance(v, (float, np.floating)) else _mpf_arb(v) for v in theta]
        N = len(th)
        f = _norm_upper(Xt * (K + M * t) * Xa - _diag([flint.arb(1)] * N))
        if not f < 1:
            return None
        g = _norm_upper(Xt * M * Xa - _diag(th))
        return _enclosed(th, f, g, t)


def _mp_eigenbasis(pencil, balls, tau, dps):
    """(theta, X) of M x = theta (K + tau M) x in mpmath at ``dps`` digits (a better basis to check)."""
    with mpmath.workdps(dps):
        mids = []
        for b in balls:
            man, exp = b.mid().man_exp()
            mids.append(mpmath.mpf((int(man), int(exp))) if int(man) else mpmath.mpf(0))
        hK, hM = pencil.guard.exact_lists()
        N, n = pencil.N, pencil.guard.structure.N

        def dense(host, extra, which):
            A = mpmath.zeros(N, N)
            for i in range(n):
                for j in range(n):
                    v = host[i][j]
                    if v:
                        A[i, j] = mpmath.mpf(int(v.numerator)) / int(v.denominator)
            for (i, j), v in extra.items():
                A[i, j] += mpmath.mpf(int(v.numerator)) / int(v.denominator)
            for p, term in zip(mids, pencil.terms):
                for (i, j), v in term[which].items():
                    A[i, j] += p * mpmath.mpf(int(v.numerator)) / int(v.denominator)
            return A

        K = dense(hK, pencil._extra0[0], 0)
        M = dense(hM, pencil._extra0[1], 1)
        A = K + M * (mpmath.mpf(int(tau.numerator)) / int(tau.denominator))
        try:
            L = mpmath.cholesky(A)
        except ValueError:
            raise NotSupportedError("K + tau M of the modified structure is not positive definite") from None
        Linv = mpmath.inverse(L)
        S = Linv * M * Linv.T
        S = (S + S.T) / 2
        E, Q = mpmath.eigsy(S)
        order = sorted(range(N), key=lambda i: E[i])
        X = Linv.T * Q
        theta = [E[i] for i in order]
        rows = [[X[i, j] for j in order] for i in range(N)]
        return theta, rows

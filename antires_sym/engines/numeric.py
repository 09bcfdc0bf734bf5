"""Independent float oracle: direct solves of the full modified system.

Nothing here uses the exact engine (no receptance columns, no Leverrier, no
polynomials): Z(w) is built in float64/complex128 from the structure's M, K, C,
the modification's element matrices are scattered into it directly, and
(Z + alpha D) y = f is solved with LAPACK at each alpha.  (numpy.linalg.solve:
Z of the helicopter has a 10^10 interface spring, so its condition number is
about 10^17 by scaling alone; the solution is still accurate to many digits,
and scipy's ill-conditioning warning would only be noise here.)  A bug in the engine
therefore cannot hide in the check.  Imports only :mod:`model` (for the data).
"""

import numpy as np
import scipy.optimize

__all__ = ["impedance", "modification_matrix", "response", "sweep", "real_roots"]


def _f(A):
    return np.array(A.to_Matrix(), dtype=float)


def impedance(structure, w):
    """Z(w) = K - w^2 M + i w C in float64 (complex128 when damped)."""
    w = float(w)
    Z = _f(structure.K) - w * w * _f(structure.M)
    if structure.C is not None:
        C = _f(structure.C)
        if np.any(C):
            Z = Z + 1j * w * C
    return Z


def modification_matrix(structure, elements, prop, w):
    """The N x N impedance change per unit alpha, scattered from the element table."""
    N = structure.N
    D = np.zeros((N, N))
    for e in structure.elements:
        if e.number not in elements:
            continue
        local = _f(e.stiffness if prop == "stiffness" else e.mass)
        if prop == "mass":
            local = -float(w) ** 2 * local
        idx = np.array(e.dofs) - 1
        D[np.ix_(idx, idx)] += local
    return D


def response(structure, elements, prop, w, alpha):
    """y(alpha) = (Z + alpha D)^-1 f by one dense solve (N,)."""
    Z = impedance(structure, w)
    D = modification_matrix(structure, elements, prop, w)
    f = _f(structure.f)[:, 0]
    return np.linalg.solve(Z + alpha * D, f)


def sweep(structure, elements, prop, w, alphas):
    """y at each alpha: array (len(alphas), N)."""
    Z = impedance(structure, w)
    D = modification_matrix(structure, elements, prop, w)
    f = _f(structure.f)[:, 0]
    return np.array([np.linalg.solve(Z + a * D, f) for a in alphas])


def real_roots(structure, elements, prop, w, dof, lo, hi, samples=2001, rtol=1e-6):
    """Real alpha in (lo, hi) with y_dof(alpha) = 0, from sign changes and brentq.

    A sign change across a pole is rejected: at an accepted root |y_dof| must
    be below ``rtol`` times the largest |y_dof| seen on the grid.
    """
    Z = impedance(structure, w)
    D = modification_matrix(structure, elements, prop, w)
    f = _f(structure.f)[:, 0]
    k = dof - 1

    def y(a):
        return np.linalg.solve(Z + a * D, f)[k].real

    grid = np.linspace(lo, hi, samples)
    vals = np.array([y(a) for a in grid])
    scale = np.max(np.abs(vals))
    out = []
    for a, b, va, vb in zip(grid[:-1], grid[1:], vals[:-1], vals[1:]):
        if va == 0:
            out.append(a)
        elif va * vb < 0:
            r = scipy.optimize.brentq(y, a, b, xtol=1e-15, rtol=4 * np.finfo(float).eps)
            if abs(y(r)) <= rtol * scale:
                out.append(r)
    return np.array(out)

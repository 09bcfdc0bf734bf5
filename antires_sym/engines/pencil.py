"""Second float route: antiresonant parameters as eigenvalues of a bordered pencil.

DOF k of (Z + p D) y = f is zero exactly when the bordered system

    [[Z + p D, f], [e_k^T, 0]] [y; t] = 0,   t = -1,

has a solution, i.e. when p is a finite generalized eigenvalue of the pencil

    A = [[Z, f], [e_k^T, 0]],   B = -[[D, 0], [0, 0]],   A v = p B v.

Indeed det(A - p B) = det([[Z + p D, f], [e_k^T, 0]]) = -e_k^T adj(Z + p D) f
= -det(Z) g_k(p), with g_k = Delta * x_k the numerator of the exact engine
before cancellation (Delta(p) = det(Z + p D) / det(Z)).  So the finite
eigenvalues are the roots of g_k *with their multiplicities*, including the
roots shared with Delta (the "cancelled" class: t = 0, a resonance whose mode
has no DOF k component); the other N + 1 - deg g_k eigenvalues are infinite
(B has rank r = rank D).  No characteristic polynomial is formed: QZ
(``scipy.linalg.eig`` with homogeneous eigenvalues) works on A, B directly.

Method 1: D is the impedance change per unit alpha of the modified elements.
Method 3: D = E H_BB E^T, the appendant's boundary impedance (the float
Schur complement Y_BB - Y_BI Y_II^-1 Y_IB at w) scattered to the host DOF,
p = beta.  Frequency (:func:`frequencies`): Z = K, D = -M, p = lambda = w^2,
so the finite eigenvalues are the zeros of N_k(lambda) = e_k^T adj(K -
lambda M) f, the antiresonance frequencies of DOF k squared, with the
cancelled pairs among them (:mod:`antires_sym.zeros` tells them apart exactly).

Like :mod:`~antires_sym.engines.numeric`, this module imports no engine module (only
:mod:`~antires_sym.errors`; the structure's exact data are read and converted
to float), so it shares no
code, and no bug, with what it checks.

Limits, stated rather than hidden:

* Finite versus infinite is decided on the homogeneous pairs (a_i, b_i) of
  the pencil scaled to unit norm: finite when |b_i| > sqrt(eps) |a_i|.  An
  infinite eigenvalue of index 1 (the generic case deg g_k = rank D) has
  |b_i| of order eps and is never taken for finite.  When the degree drops
  (deg g_k < rank D) the infinite part has higher index, and rounding can
  turn it into a spurious *large* finite eigenvalue (|p| of order
  eps^(-1/2) times the pencil's scale ||A|| / ||B||).  The float Leverrier
  route has the same failure (a tiny leading coefficient); the exact engine
  does not.
* When x_k vanishes for every p (g_k = 0, e.g. by symmetry) the pencil is
  singular and QZ returns arbitrary numbers; :func:`eigenvalues` detects this
  from direct solves at two parameter values and reports ``singular``.
"""

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from ..errors import NotSupportedError, UnknownElementError

__all__ = ["PencilRoots", "eigenvalues", "method1", "method3", "frequencies", "bordered_pencil"]

_EPS = np.finfo(float).eps


def _f(A):
    return np.array(A.to_Matrix(), dtype=float)


@dataclass(frozen=True)
class PencilRoots:
    """Finite eigenvalues of the bordered pencil: the float roots of g_k.

    Attributes
    ----------
    finite : numpy.ndarray
        The finite eigenvalues, sorted (real part, then imaginary part).
    homogeneous : numpy.ndarray
        All N + 1 pairs (a_i, b_i), p_i = a_i / b_i, of the pencil scaled to
        unit norm (2 x (N + 1)).
    n_infinite : int
        How many eigenvalues were classified as infinite.
    singular : bool
        True when the pencil is singular (x_k identically zero); ``finite``
        is then meaningless and empty.
    scale : float
        ||A|| / ||B||, the natural size of the parameter for this pencil.
    errors : numpy.ndarray
        For each finite eigenvalue, eps * kappa_i * scale: the first-order
        change of p_i under a perturbation of the unit-norm pencil of size
        eps, with kappa_i = (1 + |p'_i|) ||x_i|| ||y_i|| / |y_i^H B' x_i| the
        eigenvalue condition number (x_i, y_i its right and left
        eigenvectors, A' = A / ||A||, B' = B / ||B||, p' = p / scale).  QZ is
        backward stable, so |error of p_i| <~ c n errors[i] with a modest c.
    """

    finite: np.ndarray
    homogeneous: np.ndarray
    n_infinite: int
    singular: bool
    scale: float
    errors: np.ndarray = None

    def real(self, imag_tol=None):
        """The finite eigenvalues with |Im p| <= imag_tol * max(1, |p|) (default sqrt(eps)), as floats."""
        tol = np.sqrt(_EPS) if imag_tol is None else imag_tol
        z = self.finite
        return np.sort(z[np.abs(z.imag) <= tol * np.maximum(1, np.abs(z))].real)


def bordered_pencil(Z, D, f, dof):
    """The pencil (A, B) for DOF ``dof`` (1-based), with the border balanced.

    The border column f and row e_k^T are scaled to the size of Z, which
    multiplies det(A - p B) by a constant and leaves the eigenvalues alone.
    """
    N = Z.shape[0]
    k = dof - 1
    sz = np.max(np.abs(Z)) or 1.0
    fmax = np.max(np.abs(f))
    A = np.zeros((N + 1, N + 1), dtype=np.result_type(Z, f, float))
    A[:N, :N] = Z
    A[:N, N] = f * (sz / fmax) if fmax else f
    A[N, k] = sz
    B = np.zeros((N + 1, N + 1), dtype=np.result_type(D, float))
    B[:N, :N] = -D
    return A, B


def eigenvalues(Z, D, f, dof, *, zero_tol=1e-9, rng=None):
    """Finite eigenvalues of the bordered pencil of (Z + p D) y = f at DOF ``dof``.

    Parameters
    ----------
    Z, D : numpy.ndarray
        N x N impedance of the host and impedance change per unit p.
    f : numpy.ndarray
        Load (N,).
    dof : int
        1-based DOF.
    zero_tol : float
        The pencil is called singular when |y_k(p)| <= zero_tol * ||y(p)||_inf
        at two random parameter values p (direct solves).  A regular pencil
        gives |y_k| of the size of the response there; a DOF that vanishes
        identically (by symmetry) gives rounding level, eps * cond.
    rng : numpy.random.Generator, optional
        For the two sample parameters (default: a fixed seed, reproducible).

    Returns
    -------
    PencilRoots

    Examples
    --------
    Two DOF, Z + p D = [[3 + p, -1 - p], [-1 - p, p]], f = e_1: x_1 = p / det,
    so DOF 1 is antiresonant at p = 0 only (the other eigenvalues are infinite).

    >>> Z = np.array([[3.0, -1.0], [-1.0, 0.0]]); D = np.array([[1.0, -1.0], [-1.0, 1.0]])
    >>> eigenvalues(Z, D, np.array([1.0, 0.0]), 1).finite.round(12) + 0
    array([0.+0.j])
    """
    A, B = bordered_pencil(Z, D, f, dof)
    nA, nB = np.linalg.norm(A), np.linalg.norm(B)
    if nB == 0:
        return PencilRoots(np.array([], dtype=complex), np.zeros((2, 0)), A.shape[0], False, np.inf)
    if _identically_zero(Z, D, f, dof, zero_tol, nA / nB, rng):
        return PencilRoots(np.array([], dtype=complex), np.zeros((2, 0)), 0, True, nA / nB)
    # QZ on the pencil scaled to unit norm; homogeneous pairs keep infinity representable
    An, Bn = A / nA, B / nB
    (a, b), vl, vr = scipy.linalg.eig(An, Bn, left=True, right=True, homogeneous_eigvals=True)
    finite = np.abs(b) > np.sqrt(_EPS) * np.abs(a)
    idx = np.where(finite)[0]
    pn = a[idx] / b[idx]
    kappa = np.array([(1 + abs(pn[j])) * np.linalg.norm(vr[:, i]) * np.linalg.norm(vl[:, i])
                      / abs(vl[:, i].conj() @ Bn @ vr[:, i]) for j, i in enumerate(idx)])
    p = pn * (nA / nB)
    order = np.lexsort((p.imag, p.real))
    return PencilRoots(p[order], np.vstack([a, b]), int(np.sum(~finite)), False, nA / nB,
                       errors=(_EPS * kappa * (nA / nB))[order])


def _identically_zero(Z, D, f, dof, tol, scale, rng):
    rng = rng if rng is not None else np.random.default_rng(20240601)
    k = dof - 1
    for _ in range(2):
        p = scale * rng.uniform(-1, 1) * 0.37  # a generic parameter of the pencil's own size
        try:
            y = np.linalg.solve(Z + p * D, f)
        except np.linalg.LinAlgError:
            return False  # a pole at a random p: certainly not identically zero there; the QZ decides
        if np.abs(y[k]) > tol * np.max(np.abs(y)):
            return False
    return True


def _impedance(structure, w):
    w = float(w)
    Z = _f(structure.K) - w * w * _f(structure.M)
    if structure.C is not None and np.any(_f(structure.C)):
        Z = Z + 1j * w * _f(structure.C)
    return Z


def _scatter(structure, elements, prop, w):
    """Method 1's D from the element table, N x N float."""
    N = structure.N
    D = np.zeros((N, N))
    found = {e.number for e in structure.elements}
    for n in elements:
        if n not in found:
            raise UnknownElementError(f"element {n!r} is not an element of {structure.name}")
    for e in structure.elements:
        if e.number in elements:
            local = _f(e.stiffness if prop == "stiffness" else e.mass)
            if prop == "mass":
                local = -float(w) ** 2 * local
            idx = np.array(e.dofs) - 1
            D[np.ix_(idx, idx)] += local
    return D


def method1(structure, elements, prop, w, dof, **kwargs):
    """Method 1's antiresonant alpha at DOF ``dof`` from the bordered pencil.

    ``elements``, ``prop`` ("stiffness" or "mass") as in
    :class:`~antires_sym.methods.modification.Modification`; ``w`` in rad/s (any
    number; exact inputs are converted to float).  Keyword arguments go to
    :func:`eigenvalues`.

    Examples
    --------
    >>> from antires_sym.models import helicopter
    >>> method1(helicopter(), (12, 19), "stiffness", 60, 31).real().round(6)
    array([-1.469001, -0.993563, -0.986835, -0.760253])
    """
    Z = _impedance(structure, w)
    D = _scatter(structure, tuple(elements), prop, w)
    f = _f(structure.f)[:, 0]
    return eigenvalues(Z, D, f, dof, **kwargs)


def boundary_impedance(appendant, w):
    """Float H_BB = Y_BB - Y_BI Y_II^-1 Y_IB of an appendant at w, boundary in host-DOF order.

    ``appendant`` is read through its attributes ``M``, ``K`` (exact, local
    DOF), ``boundary`` (``(local, host)`` pairs) and ``interior`` only.
    Returns ``(host_dofs, H)`` with host DOF sorted increasingly.
    """
    w = float(w)
    Y = _f(appendant.K) - w * w * _f(appendant.M)
    pairs = sorted(appendant.boundary, key=lambda lh: lh[1])
    Bl = [loc - 1 for loc, _ in pairs]
    I = [k - 1 for k in appendant.interior]
    H = Y[np.ix_(Bl, Bl)]
    if I:
        H = H - Y[np.ix_(Bl, I)] @ np.linalg.solve(Y[np.ix_(I, I)], Y[np.ix_(I, Bl)])
    return tuple(h for _, h in pairs), H


def method3(structure, appendant, w, dof, **kwargs):
    """Method 3's antiresonant beta at host DOF ``dof`` from the bordered pencil.

    Z x = f - beta E H_BB E^T x: the pencil with D = E H_BB E^T.  Host DOF only
    (the appendant's interior DOF follow from x_B and never define a root).

    Examples
    --------
    >>> from antires_sym.models import helicopter
    >>> from antires_sym.methods.appendant import beam
    >>> s = helicopter()
    >>> b = method3(s, beam(s, (29, 30), (37, 38), 4, "3e7", 1), 60, 33).real()
    >>> bool(np.any(np.abs(b - 0.89391405) < 1e-7))
    True
    """
    Z = _impedance(structure, w)
    hosts, H = boundary_impedance(appendant, w)
    N = structure.N
    idx = [h - 1 for h in hosts]
    D = np.zeros((N, N))
    D[np.ix_(idx, idx)] = H
    f = _f(structure.f)[:, 0]
    return eigenvalues(Z, D, f, dof, **kwargs)


def frequencies(structure, dof, *, input=None, **kwargs):
    """The zeros lambda = w^2 of x_k(w) (or of the receptance R[dof, input]) from the bordered pencil.

    The pencil ([[K, f], [e_k^T, 0]], [[M, 0], [0, 0]]) in lambda: its finite
    eigenvalues are the roots of N_k(lambda) = e_k^T adj(K - lambda M) f with
    their multiplicities, the cancelled pairs included (a root shared with
    det(K - lambda M): t = 0 in the eigenvector, a mode that the load does not
    excite or that DOF k does not see).  Undamped structures only (a damped one
    is a quadratic pencil).  Keyword arguments go to :func:`eigenvalues`.

    Examples
    --------
    >>> from antires_sym.models import helicopter
    >>> lam = frequencies(helicopter(), 31).real()
    >>> np.sqrt(lam[(lam > 2500) & (lam < 10000)]).round(4)
    array([52.0303, 73.9631, 77.8857, 96.5949])
    """
    if structure.C is not None and np.any(_f(structure.C)):
        raise NotSupportedError(f"the float frequency pencil of a damped structure ({structure.name}) is quadratic; "
                                "antires_sym.zeros handles damping exactly")
    structure.dof_index(dof)
    if input is None:
        f = _f(structure.f)[:, 0]
    else:
        f = np.zeros(structure.N)
        f[structure.dof_index(input)] = 1.0
    return eigenvalues(_f(structure.K), -_f(structure.M), f, dof, **kwargs)

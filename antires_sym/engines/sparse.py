"""The float path for large sparse models: one sparse LU of Z(w), then |B| + 1 solves.

For N in the tens of thousands the dense float path (``scipy.linalg.lu_factor``
of an N x N array, :func:`~antires_sym.impedance.receptance_columns_float`)
no longer fits in memory (N = 100,000: 80 GB).  Here Z(w) = K - w^2 M + i w C
is assembled once in CSC form, factored once by SuperLU
(``scipy.sparse.linalg.splu``; a beam chain's LU has almost no fill), and
only the right-hand sides a method needs are solved: f and the unit vectors
of the boundary / modified DOF B.  Methods 1-3 then work on |B|-sized systems
exactly as in their exact modules, in float64:

- Method 1 (:func:`modification_response`): D = C F by the numerical rank of
  D (SVD), G = F R[m, m] C, float Faddeev-LeVerrier, x(alpha) = g(alpha) /
  Delta(alpha) (paper Eqs. 12-17) -> :class:`~antires_sym.response.FloatResponse`.
- Method 2 (:func:`couple`): H = sum of the appendants' Schur complements
  Y_BB - Y_BI Y_II^-1 Y_IB (Eq. 33), (I + R_BB H) x_B = (R f)_B (Eq. 25),
  x = R f - R[:, B] H x_B (Eq. 24).
- Method 3 (:func:`design_response`): H_BB of the base appendant, factored
  by its numerical rank, as Method 1 with beta (Eqs. 37-40).

A :class:`SparseReceptance` caches its columns, so any number of
modifications and appendants on the same DOF cost no new solve (``solves``
counts them).  The exact engine stays the reference: on mid-size chains this
path agrees with it to the tolerances stated in ``tests/test_sparse.py``.
"""

from dataclasses import dataclass

import numpy as np
import scipy.sparse
import scipy.sparse.linalg

from ..errors import InputError, ResonanceError, UnknownDOFError
from ..impedance import ColumnCache
from ..rational import as_rational
from ..response import FloatResponse
from .leverrier import FLOAT, resolvent

__all__ = ["to_scipy", "SparseModel", "SparseReceptance", "modification_response", "couple",
           "CoupledFloat", "design_response"]


def to_scipy(A):
    """An exact DomainMatrix over QQ as a float64 ``scipy.sparse.csc_matrix``.

    Examples
    --------
    >>> from antires_sym import fe
    >>> to_scipy(fe.spring(2)).toarray()
    array([[ 2., -2.],
           [-2.,  2.]])
    """
    rows = A.rep.to_sdm() if hasattr(A.rep, "to_sdm") else A.to_sparse().rep
    r, c, v = [], [], []
    for i, row in rows.items():
        for j, x in row.items():
            r.append(i)
            c.append(j)
            v.append(float(x))
    return scipy.sparse.csc_matrix((np.array(v, dtype=float), (np.array(r, dtype=np.int64),
                                                               np.array(c, dtype=np.int64))), shape=A.shape)


@dataclass(frozen=True)
class SparseModel:
    """Float64 sparse M, K, C and f of a :class:`~antires_sym.model.Structure`, converted once.

    Attributes
    ----------
    structure : Structure
        The exact structure (its element table and DOF numbering are used).
    M, K : scipy.sparse.csc_matrix
    C : scipy.sparse.csc_matrix or None
    f : numpy.ndarray, shape (N,)
    """

    structure: object
    M: object
    K: object
    C: object
    f: np.ndarray

    @classmethod
    def from_structure(cls, structure):
        """Convert ``structure`` (each rational rounded to the nearest double)."""
        C = to_scipy(structure.C) if structure.damped else None
        f = np.zeros(structure.N)
        frows = structure.f.rep.to_sdm() if hasattr(structure.f.rep, "to_sdm") else structure.f.to_sparse().rep
        for i, row in frows.items():
            f[i] = float(row.get(0, 0))
        return cls(structure, to_scipy(structure.M), to_scipy(structure.K), C, f)

    @property
    def N(self):
        return self.structure.N

    def impedance(self, w):
        """Z(w) = K - w^2 M (+ i w C) in CSC, float64 or complex128."""
        w = float(as_rational(w, "excitation frequency w", positive=True))
        Z = self.K - (w * w) * self.M
        if self.C is not None:
            Z = Z + 1j * w * self.C
        return Z.tocsc()


class SparseReceptance(ColumnCache):
    """Receptance columns of a large structure at one frequency, from one sparse LU.

    The float counterpart of :class:`~antires_sym.impedance.Receptance`:
    ``response()`` is R f, ``columns(dofs)`` is R[:, dofs] (N x len(dofs)),
    computed on demand from one ``splu`` factorization and cached.

    Parameters
    ----------
    model : SparseModel or Structure
        A Structure is converted (:meth:`SparseModel.from_structure`); pass
        a SparseModel to reuse one conversion across frequencies.
    w : rational-like
        Excitation frequency, rad/s.

    Raises
    ------
    ResonanceError
        When SuperLU finds Z(w) exactly singular.
    """

    def __init__(self, model, w, *, permc_spec="COLAMD"):
        self.model = model if isinstance(model, SparseModel) else SparseModel.from_structure(model)
        self.structure = self.model.structure
        self.w = as_rational(w, "excitation frequency w", positive=True)
        Z = self.model.impedance(self.w)
        try:
            self.lu = scipy.sparse.linalg.splu(Z, permc_spec=permc_spec)
        except RuntimeError as exc:  # SuperLU: "Factor is exactly singular"
            raise ResonanceError(f"Z(w) of {self.structure.name} is singular at w={self.w} rad/s "
                                 f"(sparse LU: {exc})") from None
        self.dtype = Z.dtype
        self._cols = {}
        self._x0 = None
        self.solves = 0

    def _solve(self, B):
        self.solves += B.shape[1]
        X = self.lu.solve(B)
        if not np.all(np.isfinite(X)):
            raise ResonanceError(f"Z(w) of {self.structure.name} is numerically singular at w={self.w} rad/s")
        return X

    def _rhs(self, with_f, idx):
        B = np.zeros((self.structure.N, int(with_f) + len(idx)), dtype=self.dtype)
        if with_f:
            B[:, 0] = self.model.f
        for c, i in enumerate(idx):
            B[i, int(with_f) + c] = 1
        return B

    def _split(self, X):
        return [X[:, c].copy() for c in range(X.shape[1])]

    def _stack(self, cols):
        return np.column_stack(cols) if cols else np.zeros((self.structure.N, 0), dtype=self.dtype)


def _rank_split(D, rtol=None):
    """D = C F by the numerical rank (singular values above rtol x the largest, default n eps)."""
    U, s, Vt = np.linalg.svd(D)
    if s.size == 0 or s[0] == 0:
        return U[:, :0], Vt[:0]
    tol = (rtol if rtol is not None else D.shape[0] * np.finfo(float).eps) * s[0]
    r = int(np.sum(s > tol))
    return U[:, :r] * s[:r], Vt[:r]


def _reduced(rc, dofs, D, lower, rtol=None):
    """x(p) = R f - p R[:, dofs] C v(p), (I + p F R[dofs, dofs] C) v = F (R f)[dofs]: FloatResponse."""
    x0 = rc.response()
    Rm = rc.columns(dofs)
    idx = [d - 1 for d in dofs]
    Cf, Ff = _rank_split(D, rtol)
    if Cf.shape[1] == 0:
        raise InputError("the modification matrix is zero: the parameter changes nothing")
    G = Ff @ Rm[idx] @ Cf
    Delta, U = resolvent(G, Ff @ x0[idx], FLOAT)
    P = Rm @ (Cf @ U)
    g = np.empty((rc.structure.N, len(Delta)), dtype=np.result_type(P, x0))
    g[:, 0] = x0 * Delta[0]
    for j in range(1, len(Delta)):
        g[:, j] = x0 * Delta[j] - P[:, j - 1]
    return FloatResponse(np.array(Delta), g, lower=lower)


def modification_response(rc, modification, *, rtol=None):
    """Method 1 on the sparse float path: x(alpha) = g(alpha) / Delta(alpha), float64.

    Parameters
    ----------
    rc : SparseReceptance
    modification : Modification
        Its elements and property; D comes from the element table (exact,
        element-sized) and is rounded to float64.
    rtol : float, optional
        Relative threshold of the numerical rank of D (default n eps).

    Returns
    -------
    FloatResponse
        Degree rank(D), as the exact engine (not the formal n).

    Examples
    --------
    >>> from antires_sym.models.chain import beam_chain
    >>> from antires_sym import Modification
    >>> s = beam_chain(200)
    >>> r = modification_response(SparseReceptance(s, 60), Modification((100, 101)))
    >>> r.degree
    4
    """
    s = rc.structure
    m, D = modification.matrix(s, rc.w)
    Df = np.array(D.to_Matrix(), dtype=float)
    return _reduced(rc, m, Df, -1.0, rtol)


def _float(A):
    return np.array(A.to_Matrix(), dtype=float) if A is not None else None


def _schur(appendant, w):
    """(host DOF in boundary order, H_BB) of an appendant at w, float (Eq. 33)."""
    Y = _float(appendant.K) - w * w * _float(appendant.M)
    if appendant.damped:
        Y = Y + 1j * w * _float(appendant.C)
    I = [k - 1 for k in appendant.interior]
    Bl = [a - 1 for a, _ in appendant.boundary]
    YBB = Y[np.ix_(Bl, Bl)]
    if not I:
        return appendant.host_dofs, YBB
    YII = Y[np.ix_(I, I)]
    try:
        S = np.linalg.solve(YII, Y[np.ix_(I, Bl)])
    except np.linalg.LinAlgError:
        raise ResonanceError(f"Y_II of {appendant.name} is singular at w={w} rad/s: its interior, clamped "
                             "at the boundary, resonates (use the exact appendant.couple)") from None
    return appendant.host_dofs, YBB - Y[np.ix_(Bl, I)] @ S


def _combined(appendants, w, N):
    parts = [_schur(a, w) for a in appendants]
    for a, (hosts, _) in zip(appendants, parts, strict=True):
        for h in hosts:
            if isinstance(h, bool) or not isinstance(h, int) or not 1 <= h <= N:
                raise UnknownDOFError(f"{a.name} is attached to DOF {h!r}, which is not a host DOF (1..{N})")
    B = tuple(sorted({h for hosts, _ in parts for h in hosts}))
    pos = {h: i for i, h in enumerate(B)}
    H = np.zeros((len(B), len(B)), dtype=np.result_type(*[Hi for _, Hi in parts]))
    for hosts, Hi in parts:
        idx = [pos[h] for h in hosts]
        H[np.ix_(idx, idx)] += Hi
    return B, H


@dataclass(frozen=True)
class CoupledFloat:
    """Method 2 on the sparse float path: host response with appendants (Eqs. 24-25).

    ``x0`` and ``x`` are (N,) arrays (original and modified host response),
    ``x_B`` the boundary response in ``boundary`` order.
    """

    boundary: tuple
    x_B: np.ndarray
    x: np.ndarray
    x0: np.ndarray


def _designs(appendants):
    """Appendants (objects with ``host_dofs`` and ``scaled``) or (appendant, scale) pairs, scaled.

    Duck-typed on purpose: the engines sit below Method 2 (:mod:`antires_sym.methods.appendant`
    defines :class:`~antires_sym.methods.appendant.Appendant`) and do not import it.
    """
    def is_appendant(a):
        return hasattr(a, "host_dofs") and hasattr(a, "scaled")

    items = (appendants,) if is_appendant(appendants) else appendants
    try:
        items = tuple(items)
    except TypeError:
        raise InputError(f"appendants: a sequence of appendants or (appendant, scale) pairs is expected, "
                         f"got {appendants!r}") from None
    out = []
    for item in items:
        if is_appendant(item):
            out.append(item)
            continue
        try:
            a, s = item
        except (TypeError, ValueError):
            raise InputError(f"an appendant or an (appendant, scale) pair is expected, got {item!r}") from None
        if not is_appendant(a):
            raise InputError(f"an appendant or an (appendant, scale) pair is expected, got {item!r}")
        out.append(a if s is None else a.scaled(as_rational(s, f"scale of {a.name}", positive=True)))
    if not out:
        raise InputError("no appendant given")
    return tuple(out)


def couple(rc, appendants):
    """Couple ``appendants`` (Appendant objects, or (appendant, scale) pairs) to the host, in float."""
    designs = _designs(appendants)
    w = float(rc.w)
    B, H = _combined(designs, w, rc.structure.N)
    x0 = rc.response()
    RB = rc.columns(B)
    idx = [d - 1 for d in B]
    A = np.eye(len(B)) + RB[idx] @ H
    try:
        xB = np.linalg.solve(A, x0[idx])
    except np.linalg.LinAlgError:
        raise ResonanceError(f"the coupled structure resonates at w={rc.w} rad/s (I + R H is singular)") from None
    return CoupledFloat(B, xB, x0 - RB @ (H @ xB), x0)


def design_response(rc, appendant, *, rtol=None):
    """Method 3 on the sparse float path: x(beta) = g(beta) / Delta(beta) over the host DOF.

    Examples
    --------
    >>> from antires_sym.models.chain import beam_chain
    >>> from antires_sym.methods.appendant import beam
    >>> s = beam_chain(200)
    >>> r = design_response(SparseReceptance(s, 60), beam(s, (99, 100), (107, 108), 4, "3e6", 1))
    >>> r.degree, r.g.shape
    (4, (400, 5))
    """
    B, H = _combined((appendant,), float(rc.w), rc.structure.N)
    return _reduced(rc, B, H, 0.0, rtol)

"""Exact Euler-Bernoulli beam elements and assembly over the rationals.

Element DOF are ``(w1, theta1, w2, theta2)`` (paper Fig. 2); xi = x/L runs from
node 1 to node 2, and the Hermite shape functions are

    N1 = 1 - 3 xi^2 + 2 xi^3,   N2 = L (xi - 2 xi^2 + xi^3),
    N3 = 3 xi^2 - 2 xi^3,       N4 = L (xi^3 - xi^2).

Every matrix below is the closed form of an integral of these polynomials,
derived once (``tests/test_fe.py`` recomputes each with ``sympy.integrate`` and
compares with ``==``), so assembly does no symbolic integration.  All entries
are in SymPy's field QQ; the functions accept anything
:func:`~antires_sym.rational.as_rational` accepts.
"""

from sympy import QQ
from sympy.polys.matrices import DomainMatrix

from .errors import InputError, InvalidValueError
from .rational import as_rational

__all__ = [
    "MASS_MODELS",
    "beam_stiffness",
    "beam_mass",
    "geometric_stiffness",
    "centrifugal_tension",
    "distributed_damping",
    "spring",
    "line_load",
    "assemble",
    "assemble_vector",
]

MASS_MODELS = ("consistent", "consistent-no-rotary", "lumped")
"""Beam mass models: the consistent matrix (paper Table 1); the consistent
matrix with every entry that involves a rotation DOF set to zero (no rotary
inertia at the nodes); and the lumped matrix m0 L/2 on each translation."""

# Integer patterns, coefficient of L**p in entry (i, j) is given by the power
# list: _P[i][j] is the power of L in that entry (i + j counted over theta DOF).
_LPOW = ((0, 1, 0, 1), (1, 2, 1, 2), (0, 1, 0, 1), (1, 2, 1, 2))

# int_0^1 N_i'' N_j'' dxi * L**3 (times EI1) and int_0^1 xi N_i'' N_j'' dxi * L**3
_K0 = ((12, 6, -12, 6), (6, 4, -6, 2), (-12, -6, 12, -6), (6, 2, -6, 4))
_K1 = ((6, 2, -6, 4), (2, 1, -2, 1), (-6, -2, 6, -4), (4, 1, -4, 3))
# 420/L int N_i N_j dx and 840/L int xi N_i N_j dx
_M0 = ((156, 22, 54, -13), (22, 4, 13, -3), (54, 13, 156, -22), (-13, -3, -22, 4))
_M1 = ((72, 14, 54, -12), (14, 3, 14, -3), (54, 14, 240, -30), (-12, -3, -30, 5))
# 30 L int N_i' N_j' dx, 60 L int xi N_i' N_j' dx, 420 L int xi^2 N_i' N_j' dx
_G0 = ((36, 3, -36, 3), (3, 4, -3, -1), (-36, -3, 36, -3), (3, -1, -3, 4))
_G1 = ((36, 6, -36, 0), (6, 2, -6, -1), (-36, -6, 36, 0), (0, -1, 0, 6))
_G2 = ((144, 30, -144, -12), (30, 8, -30, -6), (-144, -30, 144, 12), (-12, -6, 12, 36))


def _pattern(terms, L):
    """sum over (scale, pattern) of scale * pattern[i][j] * L**_LPOW[i][j]."""
    rows = [
        [sum((s * p[i][j] for s, p in terms), QQ(0)) * L ** _LPOW[i][j] for j in range(4)]
        for i in range(4)
    ]
    return DomainMatrix(rows, (4, 4), QQ)


def _length(L):
    return as_rational(L, "element length L", positive=True)


def beam_stiffness(EI1, EI2, L):
    """Elastic stiffness of a beam with EI(xi) = EI1 + EI2 xi (paper Table 1, note b).

    K_e = EI1/L^3 K0 + EI2/L^3 K1, the exact integral of EI(x) N_i'' N_j''.

    Examples
    --------
    >>> beam_stiffness(1, 0, 1).to_Matrix()
    Matrix([
    [ 12,  6, -12,  6],
    [  6,  4,  -6,  2],
    [-12, -6,  12, -6],
    [  6,  2,  -6,  4]])
    """
    L = _length(L)
    EI1, EI2 = as_rational(EI1, "EI1"), as_rational(EI2, "EI2")
    for xi in (0, 1):
        if EI1 + EI2 * xi <= 0:
            raise InvalidValueError(
                f"EI must be positive along the element: EI1={EI1}, EI2={EI2} give "
                f"EI={EI1 + EI2 * xi} at xi={xi}"
            )
    return _pattern([(EI1 / L**3, _K0), (EI2 / L**3, _K1)], L)


def beam_mass(m0, L, model="consistent", *, m1=0):
    """Mass matrix of a beam with mass per length m(xi) = m0 + m1 xi.

    Parameters
    ----------
    m0 : rational-like
        Mass per unit length at node 1 (slug/ft); the paper's m_0.
    L : rational-like
        Element length.
    model : {"consistent", "consistent-no-rotary", "lumped"}
        See :data:`MASS_MODELS`.  ``"consistent"`` is the paper's Table 1
        matrix m0 L/420 [[156, 22L, 54, -13L], ...].
    m1 : rational-like
        Linear variation of the mass per length (consistent models only).

    Examples
    --------
    >>> beam_mass(1, 2, "lumped").to_Matrix()
    Matrix([
    [1, 0, 0, 0],
    [0, 0, 0, 0],
    [0, 0, 1, 0],
    [0, 0, 0, 0]])
    """
    L = _length(L)
    m0, m1 = as_rational(m0, "mass per length m0"), as_rational(m1, "mass slope m1")
    if m0 <= 0 or m0 + m1 <= 0:
        raise InvalidValueError(
            f"mass per length must be positive along the element: m0={m0}, m1={m1}"
        )
    if model == "lumped":
        if m1 != 0:
            raise InputError("the lumped mass model takes a uniform mass per length (m1 = 0)")
        half = m0 * L / 2
        return DomainMatrix.diag([half, QQ(0), half, QQ(0)], QQ)
    if model not in MASS_MODELS:
        raise InputError(f"unknown mass model {model!r}; choose one of {', '.join(MASS_MODELS)}")
    Me = _pattern([(m0 * L / 420, _M0), (m1 * L / 840, _M1)], L)
    if model == "consistent-no-rotary":
        rows = Me.to_list()
        for i in range(4):
            for j in range(4):
                if i % 2 or j % 2:
                    rows[i][j] = QQ(0)
        Me = DomainMatrix(rows, (4, 4), QQ)
    return Me


def geometric_stiffness(t0, t1, t2, L):
    """Geometric stiffness for an axial tension T(xi) = t0 + t1 xi + t2 xi^2.

    The exact integral of T(x) N_i'(x) N_j'(x) dx over the element:
    t0/(30 L) G0 + t1/(60 L) G1 + t2/(420 L) G2.
    """
    L = _length(L)
    t0, t1, t2 = (as_rational(t, "tension coefficient") for t in (t0, t1, t2))
    return _pattern([(t0 / (30 * L), _G0), (t1 / (60 * L), _G1), (t2 / (420 * L), _G2)], L)


def centrifugal_tension(m0, Omega, R, x1, L):
    """Coefficients (t0, t1, t2) of the blade tension on an element, in xi.

    A rotating blade of uniform mass per length m0, speed Omega and radius R
    carries T(r) = m0 Omega^2 (R^2 - r^2)/2 at distance r from the hub
    (docs/model.md §2).  With the element starting at signed coordinate x1 (hub at 0) and
    r^2 = (x1 + xi L)^2 the tension is a quadratic in xi on either blade.
    """
    m0, Omega, R = as_rational(m0, "m0"), as_rational(Omega, "rotor speed Omega"), as_rational(R, "R")
    x1, L = as_rational(x1, "x1"), _length(L)
    c = m0 * Omega**2 / 2
    return (c * (R**2 - x1**2), -c * 2 * x1 * L, -c * L**2)


def distributed_damping(c0, c1, L):
    """Damping matrix of a viscous line damper c(xi) = c0 + c1 xi (per unit length).

    Same integral as the consistent mass, int c(x) N_i N_j dx.
    """
    L = _length(L)
    c0, c1 = as_rational(c0, "damping c0"), as_rational(c1, "damping c1")
    return _pattern([(c0 * L / 420, _M0), (c1 * L / 840, _M1)], L)


def spring(k):
    """Linear spring of stiffness k between two DOF: k [[1, -1], [-1, 1]]."""
    k = as_rational(k, "spring stiffness k", positive=True)
    return DomainMatrix([[k, -k], [-k, k]], (2, 2), QQ)


def line_load(q, L):
    """Consistent nodal loads of a uniform line load q: (qL/2, qL^2/12, qL/2, -qL^2/12)."""
    L, q = _length(L), as_rational(q, "line load q")
    return (q * L / 2, q * L**2 / 12, q * L / 2, -q * L**2 / 12)


def assemble(N, parts):
    """Assemble an N x N matrix over QQ from ``(dofs, matrix)`` pairs.

    ``dofs`` are 0-based global indices of the rows/columns of ``matrix`` (a
    DomainMatrix or a list of lists).
    """
    rows = [[QQ(0)] * N for _ in range(N)]
    for dofs, Me in parts:
        local = Me.to_list() if isinstance(Me, DomainMatrix) else Me
        for a, i in enumerate(dofs):
            row, local_row = rows[i], local[a]
            for b, j in enumerate(dofs):
                row[j] += local_row[b]
    return DomainMatrix(rows, (N, N), QQ)


def assemble_vector(N, parts):
    """Assemble an N x 1 column over QQ from ``(dofs, values)`` pairs (0-based)."""
    col = [QQ(0)] * N
    for dofs, values in parts:
        for i, v in zip(dofs, values):
            col[i] += v
    return DomainMatrix([[v] for v in col], (N, 1), QQ)

"""Coupling appendants to a host: boundary impedance H_BB (Eq. 33), their sum (Eq. 23) and the coupled
solve (Eqs. 24-25, 30, 34) in the bordered form of the package docstring.
"""

from dataclasses import dataclass

from sympy import QQ, QQ_I
from sympy.polys.matrices import DomainMatrix

from ...display import Result, jsonable
from ...errors import InputError, UnknownDOFError
from ...impedance import solve
from ...rational import as_rational
from .system import Appendant

# -- boundary impedance and coupling -------------------------------------------------

def boundary_impedance(appendant, w):
    """H_BB = Y_BB - Y_BI Y_II^-1 Y_IB at w (Eq. 33), boundary in boundary order.

    Raises
    ------
    ResonanceError
        When Y_II is singular: the appendant's interior, clamped at its
        boundary, resonates at w (a tuned absorber); H_BB is then unbounded.
        :func:`couple` still solves such a coupling.

    Examples
    --------
    >>> from antires_sym.methods.appendant import absorber
    >>> boundary_impedance(absorber(1, k=2, m=1), 1).to_Matrix()
    Matrix([[-2]])
    """
    if not isinstance(appendant, Appendant):
        raise InputError(f"boundary_impedance takes an Appendant (beam, absorber, spring, point_mass), got "
                         f"{appendant!r} (a {type(appendant).__name__})")
    YII, YIB, YBI, YBB = appendant.partition(w)
    if YII.shape[0] == 0:
        return YBB
    return YBB - YBI * appendant.condensation(w)


def _real_or_text(v):
    """A real response entry as itself, a complex one (QQ_I, mpc) as its text."""
    if hasattr(v, "x") and hasattr(v, "y"):
        return v.x if v.y == 0 else str(v)
    if hasattr(v, "imag") and not isinstance(v, (int, float)) and getattr(v, "imag", 0) != 0:
        return str(v)
    return v


def _entries(appendants):
    """Normalize ``appendants`` to ((Appendant, scale or None), ...)."""
    from ... import _args

    out = []
    if isinstance(appendants, Appendant):
        appendants = (appendants,)
    for item in _args.sequence(appendants, "appendants", "a sequence of appendants or (appendant, scale) pairs"):
        if isinstance(item, Appendant):
            out.append((item, None))
            continue
        try:
            a, s = item
        except (TypeError, ValueError):
            raise InputError(f"an appendant or an (appendant, scale) pair is expected, got {item!r}") from None
        if not isinstance(a, Appendant):
            raise InputError(f"an appendant or an (appendant, scale) pair is expected, got {item!r}")
        out.append((a, None if s is None else as_rational(s, f"scale of {a.name}", positive=True)))
    if not out:
        raise InputError("no appendant given")
    return tuple(out)


def _designs(appendants):
    return tuple(a if s is None else a.scaled(s) for a, s in _entries(appendants))


def union_boundary(appendants):
    """Sorted union of the host DOF of the appendants' boundaries (Eq. 23)."""
    return tuple(sorted({h for a in _designs(appendants) for h in a.host_dofs}))


def combine(appendants, w):
    """(B, H): the union B of the boundary DOF and H = sum of the expanded H_BB (Eq. 23).

    ``appendants`` holds :class:`Appendant` objects or ``(appendant, scale)``
    pairs (the appendant with scale x M_A, K_A, C_A).

    Examples
    --------
    >>> from antires_sym.methods.appendant import point_mass, spring
    >>> B, H = combine([spring(29, 10, 33), (point_mass(33, 1), 2)], 60)
    >>> B, H.to_Matrix()
    ((29, 33), Matrix([
    [ 10,   -10],
    [-10, -7190]]))
    """
    designs = _designs(appendants)
    B = union_boundary(designs)
    pos = {h: i for i, h in enumerate(B)}
    parts = []
    for a in designs:
        parts.append((a, boundary_impedance(a, w)))
    K = QQ_I if any(Hi.domain == QQ_I for _, Hi in parts) else QQ
    rows = [[K.zero] * len(B) for _ in B]
    for a, Hi in parts:
        idx = [pos[h] for h in a.host_dofs]
        local = Hi.convert_to(K).to_list()
        for r, i in enumerate(idx):
            for c, j in enumerate(idx):
                rows[i][j] += local[r][c]
    return B, DomainMatrix(rows, (len(B), len(B)), K)


@dataclass(frozen=True, repr=False)
class CoupledResponse(Result):
    """The response of the host coupled to its appendants at one frequency (Eqs. 24-25, 34).

    Attributes
    ----------
    boundary : tuple of int
        The union B of boundary DOF (host DOF, sorted).
    x_B : list
        Boundary response (exact), in ``boundary`` order.
    x : list
        Host response x (N entries, host DOF order), Eq. 24.
    x0 : list
        The host response without appendants, R f.
    interior : tuple of list
        u_I of each appendant (Eq. 34), in its interior order.
    appendants : tuple of Appendant
        The designs coupled (scales applied).
    determinant : QQ or QQ_I element
        det(bordered system) = det(Z_coupled) / det(Z(w)) = det(I + R H) prod det(Y_II).
    w : QQ
    """

    boundary: tuple
    x_B: list
    x: list
    x0: list
    interior: tuple
    appendants: tuple
    determinant: object
    w: object
    _host: object = None

    def _summary(self):
        return f"{len(self.x)} host DOF with {', '.join(a.name for a in self.appendants)} at w = {self.w}"

    def _rows(self):
        return [{"dof": k, "original": a, "modified": b} for k, (a, b) in enumerate(zip(self.x0, self.x), 1)]

    def to_dict(self):
        """JSON-ready: w, boundary, the host response before and after (exact numbers where real)."""
        return {"w": jsonable(self.w), "boundary": list(self.boundary),
                "appendants": [a.to_dict() for a in self.appendants],
                "x0": [jsonable(_real_or_text(v)) for v in self.x0], "x": [jsonable(_real_or_text(v)) for v in self.x]}

    def plot(self, **kwargs):
        """The original and modified response per DOF and the percent reduction (a Figure)."""
        from ...plots import coupled_figure

        return coupled_figure(self, **kwargs)

    def full(self):
        """Host response followed by every appendant's interior: the assembled DOF order."""
        return list(self.x) + [v for u in self.interior for v in u]

    def H(self):
        """The combined H over ``boundary`` (Eq. 23); ResonanceError if an interior resonates."""
        return combine(self.appendants, self.w)[1]

    def characteristic(self):
        """det(I + R H) at w (Eq. 35): zero exactly when the coupled structure resonates."""
        B, H = combine(self.appendants, self.w)
        RBB = self._host.columns(B).extract([d - 1 for d in B], list(range(len(B))))
        K = RBB.domain.unify(H.domain)
        G = RBB.convert_to(K) * H.convert_to(K)
        return (DomainMatrix.eye(len(B), K) + G).det()


def is_host(host):
    """True when ``host`` follows the host protocol of Methods 2 and 3.

    The protocol (written once in :class:`~antires_sym.impedance.ColumnCache`):
    ``host.w`` (rad/s, exact), ``host.response()`` (R f, N x 1),
    ``host.columns(dofs)`` (R[:, dofs], 1-based DOF) and ``host.structure``
    (``N``, ``dof_index``, ``labels``, ``name``, ``damped``).  Methods 2 and 3
    use nothing else, so a host need not be a model: measured receptances
    serve as well.

    >>> from antires_sym.models import helicopter
    >>> from antires_sym.impedance import Receptance
    >>> is_host(Receptance(helicopter(), 60)), is_host(helicopter())
    (True, False)
    """
    return all(hasattr(host, name) for name in ("w", "response", "columns", "structure"))


def couple(host, appendants):
    """Couple ``appendants`` to the host and solve (Eqs. 24-25, 30, 34).

    Parameters
    ----------
    host : Receptance
        The host solved once at w (``Receptance(structure, w)``): its R f and
        receptance columns are cached and reused by every later coupling.  Any
        object of the host protocol (:func:`is_host`) will do, e.g. measured
        receptances (:class:`~antires_sym.hosts.measured.MeasuredReceptance`).
    appendants : sequence
        :class:`Appendant` objects or ``(appendant, scale)`` pairs.

    Returns
    -------
    CoupledResponse

    Raises
    ------
    UnknownDOFError
        A boundary DOF is not a host DOF.
    ResonanceError
        The coupled structure resonates at w (the coupled impedance is singular).

    Examples
    --------
    >>> from antires_sym.methods.appendant import absorber
    >>> from antires_sym.models import helicopter
    >>> from antires_sym.impedance import Receptance
    >>> host = Receptance(helicopter(), 60)
    >>> r = couple(host, [absorber(33, k=3600, m=1)])
    >>> r.x[32]
    0
    >>> n = host.solves
    >>> r2 = couple(host, [absorber(33, k=3000, m=1)])
    >>> host.solves == n
    True
    """
    if not is_host(host):
        raise InputError(f"the host must be a Receptance (the host solved at w) or another object of the host "
                         f"protocol (w, response(), columns(dofs), structure), got {type(host).__name__}")
    designs = _designs(appendants)
    s = host.structure
    for a in designs:
        for h in a.host_dofs:
            try:
                s.dof_index(h)
            except UnknownDOFError:
                raise UnknownDOFError(f"{a.name} is attached to DOF {h!r}, which is not a DOF of {s.name} "
                                      f"(DOF are 1..{s.N})") from None
    w = host.w
    B = union_boundary(designs)
    nB = len(B)
    pos = {h: i for i, h in enumerate(B)}
    x0 = host.response()
    RB = host.columns(B)                                  # N x nB, cached in the host
    RBB = RB.extract([d - 1 for d in B], list(range(nB)))
    parts = [a.partition(w) for a in designs]
    K = x0.domain
    for P in parts:
        for Y in P:
            K = K.unify(Y.domain)
    # bordered system: unknowns [x_B, u_I(1), u_I(2), ...]
    sizes = [P[0].shape[0] for P in parts]
    n = nB + sum(sizes)
    A = [[K.zero] * n for _ in range(n)]
    for i in range(nB):
        A[i][i] = K.one
    R = RBB.convert_to(K).to_list()
    off = nB
    for a, (YII, YIB, YBI, YBB), nI in zip(designs, parts, sizes):
        idx = [pos[h] for h in a.host_dofs]
        YBBl, YBIl = YBB.convert_to(K).to_list(), YBI.convert_to(K).to_list()
        YIBl, YIIl = YIB.convert_to(K).to_list(), YII.convert_to(K).to_list()
        for i in range(nB):
            Ri = R[i]
            for r, p in enumerate(idx):  # R_BB E^T Y_BB E and R_BB E^T Y_BI
                if Ri[p] == 0:
                    continue
                for c, q in enumerate(idx):
                    A[i][q] += Ri[p] * YBBl[r][c]
                for c in range(nI):
                    A[i][off + c] += Ri[p] * YBIl[r][c]
        for r in range(nI):
            for c, q in enumerate(idx):
                A[off + r][q] += YIBl[r][c]
            for c in range(nI):
                A[off + r][off + c] += YIIl[r][c]
        off += nI
    Am = DomainMatrix(A, (n, n), K)
    wB = [row[0] for row in x0.convert_to(K).extract([d - 1 for d in B], [0]).to_list()]
    rhs = DomainMatrix([[v] for v in wB] + [[K.zero] for _ in range(n - nB)], (n, 1), K)
    names = ", ".join(a.name for a in designs)
    X = solve(Am, rhs, what=f"the coupled impedance of {s.name} with {names} at w={w} rad/s")
    Xl = [row[0] for row in X.to_list()]
    xB = Xl[:nB]
    # host force of the appendants: f = sum E^T (Y_BB E x_B + Y_BI u_I); x = R f0 - R[:, B] f
    f = [K.zero] * nB
    off = nB
    interior = []
    for a, (_YII, _YIB, YBI, YBB), nI in zip(designs, parts, sizes):
        idx = [pos[h] for h in a.host_dofs]
        u = Xl[off:off + nI]
        YBBl, YBIl = YBB.convert_to(K).to_list(), YBI.convert_to(K).to_list()
        for r, p in enumerate(idx):
            f[p] += sum((YBBl[r][c] * xB[q] for c, q in enumerate(idx)), K.zero) \
                + sum((YBIl[r][c] * u[c] for c in range(nI)), K.zero)
        interior.append(u)
        off += nI
    fm = DomainMatrix([[v] for v in f], (nB, 1), K)
    x = x0.convert_to(K) - RB.convert_to(K) * fm
    return CoupledResponse(
        boundary=B, x_B=xB, x=[row[0] for row in x.to_list()],
        x0=[row[0] for row in x0.to_list()], interior=tuple(interior),
        appendants=designs, determinant=Am.det(), w=w, _host=host)

"""The several-parameter response x_k(p_1..p_p) = g_k / Delta, exact over QQ (paper Eq. 17, generalized).

With p parameter groups (:mod:`.groups`), group i changing the impedance by
p_i D_i on the DOF m_i it touches, the modified structure at w is
Z + sum_i p_i E_i D_i E_i^T.  Each D_i = C_i F_i is factored exactly by its
rank r_i (as :mod:`~antires_sym.methods.modification` does for one group), and the
factors are stacked on the union m of the touched DOF:

    C = [C_1 .. C_p]  (n x r),   F = [F_1; ..; F_p]  (r x n),   P = diag(p_1 I_r1, .., p_p I_rp),

so that sum_i p_i D_i = C P F and, by the push-through identity (Woodbury),

    x(p) = R f - R[:, m] C u(p),   u(p) = P (I + G P)^-1 F w0,   G = F R[m, m] C,  w0 = (R f)[m].

Hence Delta(p) = det(I + G P) and g_k(p) = x0_k Delta(p) - (R[k, m] C) y(p),
y = P adj(I + G P) F w0.  Delta and each y_j have degree at most r_i in p_i
(a minor of I + G P takes at most r_i columns that contain p_i, and the
factor p_i of y_j cancels one of them), so they are fixed by their values on
the grid prod_i {0, 1, -1, 2, ..}^(r_i + 1): the host is solved once (R f and
R[:, m]), each grid point costs one exact r x r determinant and solve (flint
``fmpq_mat``; Cramer's rule at a grid point where Delta = 0), and the
coefficients follow by exact tensor-product interpolation.  The numerator of
every DOF is then a combination of the same r + 1 polynomials.

Polynomials are python-flint ``fmpq_mpoly`` in the variables ``alpha<i>`` /
``beta<i>`` (lexicographic order); the common factor of g_k and Delta is
cancelled exactly (``fmpq_mpoly.gcd``).  For p = 1 the result is exactly
(``==``) today's Method 1 / Method 3 response (Delta and g are intrinsic:
det(I + p R D) and x_k Delta, whatever the factorization of D).

What the engine needs from a host (the receptance protocol of
:class:`~antires_sym.impedance.ColumnCache`): ``host.w``, ``host.response()``
(R f), ``host.columns(dofs)`` (R[:, dofs]) and ``host.structure`` for N,
``dof_index`` and ``labels`` -- and, for Method 1 groups only, the element
table.  Appendant groups use receptances only.
"""

import itertools
from dataclasses import dataclass, field

import flint
import numpy as np
from sympy import QQ

from ..display import Result
from ..errors import InputError, NotSupportedError, ResonanceError, UnknownDOFError
from ..impedance import Receptance
from ..rational import as_rational
from ..roots import poly_from_coeffs
from .groups import as_groups, impedance_changes

__all__ = ["MultiResponse", "DofMultiResponse", "multi_response", "context", "to_fmpq", "grid_nodes"]


def to_fmpq(q):
    """A QQ (SymPy/flint rational) or int as ``flint.fmpq``."""
    if isinstance(q, flint.fmpq):
        return q
    return flint.fmpq(int(q.numerator), int(q.denominator))


def context(names):
    """The ``fmpq_mpoly`` context of the parameters (lexicographic order)."""
    return flint.fmpq_mpoly_ctx.get(tuple(names), "lex")


def grid_nodes(d):
    """d + 1 distinct small integers 0, 1, -1, 2, -2, ... (interpolation nodes of degree d)."""
    out = [0]
    k = 1
    while len(out) < d + 1:
        out.append(k)
        if len(out) < d + 1:
            out.append(-k)
        k += 1
    return [flint.fmpq(v) for v in out]


def _inverse_vandermonde(nodes):
    n = len(nodes)
    V = flint.fmpq_mat(n, n, [x**e for x in nodes for e in range(n)])
    return V.inv()


def _interpolate(values, degrees, nodes=None):
    """Coefficient tensor {exponents: fmpq} from values on the grid {node indices: fmpq}.

    ``nodes[i]`` are the nodes of axis i (default :func:`grid_nodes`).
    """
    nodes = nodes or [grid_nodes(d) for d in degrees]
    invs = [_inverse_vandermonde(n) for n in nodes]
    T = values
    for ax, d in enumerate(degrees):
        new = {}
        lines = {}
        for key, v in T.items():
            lines.setdefault(key[:ax] + key[ax + 1:], [None] * (d + 1))[key[ax]] = v
        Vi = invs[ax]
        for rest, line in lines.items():
            for e in range(d + 1):
                c = flint.fmpq(0)
                for j in range(d + 1):
                    if line[j]:
                        c += Vi[e, j] * line[j]
                if c:
                    new[rest[:ax] + (e,) + rest[ax:]] = c
        T = new
    return T


@dataclass(frozen=True, repr=False)
class DofMultiResponse(Result):
    """x_k(p) of one DOF after cancellation: numerator / denominator = g_k / Delta.

    Attributes
    ----------
    dof : int
    g : fmpq_mpoly
        The numerator before cancellation.
    numerator, denominator : fmpq_mpoly
        g_k / c and Delta / c, c = gcd(g_k, Delta) (monic in the lex order).
    cancelled : fmpq_mpoly
        c (1 when nothing cancels): the modified structure resonates on c = 0
        while g_k vanishes there -- a spurious component, never a design.
    """

    dof: int
    g: object
    numerator: object
    denominator: object
    cancelled: object

    @property
    def identically_zero(self):
        return self.g.is_zero()

    def _summary(self):
        return (f"x_{self.dof}({', '.join(self.params)}): "
                f"numerator degrees {tuple(map(int, self.numerator.degrees()))}, "
                f"cancelled degrees {tuple(map(int, self.cancelled.degrees()))}")

    def _row(self):
        return {"dof": self.dof, "numerator degrees": tuple(map(int, self.numerator.degrees())),
                "denominator degrees": tuple(map(int, self.denominator.degrees())),
                "cancelled degrees": tuple(map(int, self.cancelled.degrees())),
                "terms": len(list(self.numerator.terms()))}

    def to_dict(self):
        """JSON-ready: the exact polynomials as text (SymPy-parsable), degrees per parameter."""
        return {"dof": self.dof, "params": list(self.params), "numerator": str(self.numerator),
                "denominator": str(self.denominator), "cancelled": str(self.cancelled),
                "numerator_degrees": [int(d) for d in self.numerator.degrees()]}

    @property
    def params(self):
        """Parameter names (the variables of the polynomials)."""
        return tuple(self.g.context().names())

    def at_float(self, points, *, bound=False):
        """x_k at many points in float64 (or complex128), vectorised, from the cancelled form.

        One DOF of :meth:`MultiResponse.at_float` (same points, accuracy and
        bound): shape (m,) for m points.

        Examples
        --------
        >>> from antires_sym.models import helicopter
        >>> from antires_sym.methods.modification import Modification
        >>> x = multi_response(helicopter(), 60, [Modification((12, 19)), Modification((14, 17), "mass")])
        >>> y = x[31].at_float([[0.0, 0.0], [-0.5, 0.25]])
        >>> y.shape, bool((y == x.at_float([[0.0, 0.0], [-0.5, 0.25]], dofs=[31])[0]).all())
        ((2,), True)
        """
        P = _float_points(points, self.params)
        y, rel = _ratio_float(self, P, bound)
        return (y, rel) if bound else y


@dataclass(frozen=True, repr=False)
class MultiResponse(Result):
    """x(p) = g(p) / Delta(p) for every DOF at one w, exact multivariate polynomials over QQ.

    Built by :func:`multi_response`.

    Attributes
    ----------
    groups : tuple of Group
    w : QQ
    Delta : fmpq_mpoly
        det(I + G P): the common denominator; Delta(0) = 1.
    ranks : tuple of int
        rank(D_i): the degree bound of Delta and every g_k in p_i.
    ctx : fmpq_mpoly_ctx
        Variables ``groups[i].name``.
    N : int
    labels : tuple of str
    description : str

    Examples
    --------
    >>> from antires_sym.models import helicopter
    >>> from antires_sym.methods.modification import Modification
    >>> x = multi_response(helicopter(), 60, [Modification((12, 19)), Modification((14, 17), "mass")])
    >>> x.params, x.ranks, x.Delta.degrees()
    (('alpha1', 'alpha2'), (4, 8), (4, 8))
    >>> x[31].numerator.degrees(), x[31].cancelled.degrees()
    ((2, 3), (2, 4))
    """

    groups: tuple
    w: object
    Delta: object
    ranks: tuple
    ctx: object
    N: int
    labels: tuple
    description: str
    _x0: tuple = field(repr=False, compare=False, default=())

    def _summary(self):
        return (f"{self.description or 'response'} at w = {self.w}: {self.N} DOF in "
                f"{', '.join(g.name for g in self.groups)}, ranks {tuple(self.ranks)}")

    def _repr_html_(self):
        from ..display import html_table

        return html_table(self._table(), caption=self._caption())

    def to_frame(self):
        from ..display import frame

        return frame(self._table())

    def _table(self):  # (the fields ``_row`` and ``_rows`` hold the row builders)
        return [{"w": self.w, "N": self.N, "parameters": tuple(g.name for g in self.groups), "ranks": tuple(self.ranks),
                "Delta degrees": tuple(map(int, self.Delta.degrees())), "Delta terms": len(list(self.Delta.terms()))}]

    def to_dict(self):
        """JSON-ready: w, the parameters, ranks and Delta (exact, as text)."""
        from ..display import jsonable

        return {"w": jsonable(self.w), "parameters": [g.to_dict() for g in self.groups], "N": self.N,
                "ranks": list(self.ranks), "Delta": str(self.Delta), "description": self.description}
    _Y: tuple = field(repr=False, compare=False, default=())
    _rows: object = field(repr=False, compare=False, default=None)
    _cache: dict = field(default_factory=dict, repr=False, compare=False)

    @property
    def params(self):
        """Parameter names, in group order."""
        return tuple(g.name for g in self.groups)

    @property
    def p(self):
        return len(self.groups)

    def _index(self, dof):
        if isinstance(dof, bool) or not isinstance(dof, int) or not 1 <= dof <= self.N:
            raise UnknownDOFError(f"DOF {dof!r} is not a DOF of this response (host DOF are 1..{self.N})")
        return dof - 1

    def g(self, dof):
        """g_k (before cancellation), fmpq_mpoly."""
        k = self._index(dof)
        key = ("g", dof)
        if key not in self._cache:
            c = self._rows(k)
            gk = self.Delta * self._x0[k]
            for cj, Yj in zip(c, self._Y):
                if cj:
                    gk -= Yj * cj
            self._cache[key] = gk
        return self._cache[key]

    def __getitem__(self, dof):
        """The :class:`DofMultiResponse` of DOF ``dof`` (1-based), cancelled exactly."""
        key = ("dof", dof)
        if key not in self._cache:
            gk = self.g(dof)
            if gk.is_zero():
                one = self.ctx.constant(1)
                dr = DofMultiResponse(dof, gk, gk, one, one)
            else:
                c = gk.gcd(self.Delta)
                lc = c.leading_coefficient()
                c = c / lc
                dr = DofMultiResponse(dof, gk, gk / c, self.Delta / c, c)
            self._cache[key] = dr
        return self._cache[key]

    def at(self, point):
        """The exact response vector (list of QQ, DOF order) at a rational point.

        Raises :class:`ResonanceError` when Delta = 0 there.
        """
        pt = self._point(point)
        d = self.Delta(*pt)
        if d == 0:
            raise ResonanceError(f"{self._fmt(pt)} is a pole: Delta = 0, the modified structure resonates at "
                                 f"w = {self.w} rad/s")
        return [QQ(int(v.p), int(v.q)) for v in (self.g(k)(*pt) / d for k in range(1, self.N + 1))]

    def _point(self, point):
        point = tuple(point)
        if len(point) != self.p:
            raise InputError(f"a point has {self.p} coordinates ({', '.join(self.params)}), got {len(point)}")
        return [to_fmpq(as_rational(v, n)) for v, n in zip(point, self.params)]

    def _fmt(self, pt):
        return ", ".join(f"{n} = {v}" for n, v in zip(self.params, pt))

    def at_float(self, points, dofs=None, *, bound=False):
        """x_k at many points in float64 (or complex128), vectorised, from the cancelled form.

        The same convention as :meth:`antires_sym.response.RationalResponse.at_float`
        (one row per DOF, one column per point), for p parameters; one DOF:
        :meth:`DofMultiResponse.at_float`.

        Parameters
        ----------
        points : array_like, shape (m, p)
            Real or complex parameter points, one per row (for p = 1 also a
            1-D array of m values; for p > 1 a 1-D array of p values is one point).
        dofs : sequence of int, optional
            1-based DOF (default every host DOF).
        bound : bool
            Also return a bound on the relative error of each value.

        Returns
        -------
        numpy.ndarray, shape (len(dofs), m)
            inf at a pole (where the cancelled denominator evaluates to 0); 0
            everywhere for a DOF identically zero.  With ``bound=True``,
            ``(values, rel)`` of the same shape.

        Notes
        -----
        Accuracy.  Each exact coefficient is rounded once to float64 after an
        exact power-of-two scaling of the polynomial (no coefficient overflows
        or underflows however large the rationals), the powers p_i^e by
        successive products, each term c_j prod_i p_i^e_ij by p + 1 more
        products, and the n_t terms summed.  With u = 2^-53 (4u for complex
        points), gamma_j = j u / (1 - j u) and k = n_t + D + 1 (D the total
        degree), the computed sum satisfies |q^(p) - q(p)| <= gamma_k S_q(p),
        S_q = sum_j |c_j p^e_j| (Higham, *Accuracy and Stability of Numerical
        Algorithms*, Lemma 3.1 and Eq. 4.4), so that the relative error of
        x_k is at most

            rel(p) = gamma_k (kappa_n(p) + kappa_d(p)) + u,   kappa_q = S_q / |q(p)|,

        the larger k of numerator and denominator (8u for the final complex
        division); this is the ``rel`` returned (to first order in u).  It
        grows like 1 / distance next to a zero or a pole of x_k.
        ``tests/test_multi.py`` checks it against exact rational evaluation.

        Examples
        --------
        >>> from antires_sym.models import helicopter
        >>> from antires_sym.methods.modification import Modification
        >>> x = multi_response(helicopter(), 60, [Modification((12, 19)), Modification((14, 17), "mass")])
        >>> y, rel = x.at_float([[0.0, 0.0], [-0.5, 0.25], [1.0, 2.0]], dofs=[31, 35], bound=True)
        >>> y.shape, bool((rel < 1e-12).all())
        ((2, 3), True)
        >>> x0 = float(x.at([0, 0])[30])                  # the unmodified structure
        >>> bool(abs(y[0, 0] - x0) <= rel[0, 0] * abs(x0))
        True
        """
        P = _float_points(points, self.params)
        dofs = tuple(range(1, self.N + 1)) if dofs is None else tuple(dofs)
        cplx = np.iscomplexobj(P)
        y = np.zeros((len(dofs), P.shape[0]), dtype=complex if cplx else float)
        rel = np.zeros((len(dofs), P.shape[0])) if bound else None
        dens = {}
        for row, k in enumerate(dofs):
            dr = self[k]
            key = "Delta" if dr.cancelled.is_constant() else ("c", k)  # most DOF share Delta
            y[row], r = _ratio_float(dr, P, bound, dens, key)
            if bound:
                rel[row] = r
        return (y, rel) if bound else y

    def to_response(self, gen=None):
        """For p = 1: the :class:`~antires_sym.response.RationalResponse` in one variable (``gen``).

        Equal (``==``) to Method 1's / Method 3's response of the same group
        (Delta and every host numerator).
        """
        from ..methods.design import beta as beta_symbol
        from ..methods.modification import Numerators
        from ..methods.modification import alpha as alpha_symbol
        from ..response import RationalResponse

        if self.p != 1:
            raise InputError(f"to_response is for one parameter; this response has {self.p}")
        g0 = self.groups[0]
        gen = gen or (alpha_symbol if g0.kind == "alpha" else beta_symbol)

        return RationalResponse(
            param=gen, Delta=_uni_poly(self.Delta, gen),
            g=Numerators(self.N, lambda k: _uni_poly(self.g(k + 1), gen)), lower=g0.lower,
            rank=self.ranks[0], formal_degree=self.ranks[0], labels=self.labels, description=self.description)


def _float_points(points, params):
    """``points`` as an (m, p) float64 or complex128 array, p = len(params), checked."""
    p = len(params)
    P = np.asarray(points)
    if not (np.issubdtype(P.dtype, np.number) and not np.issubdtype(P.dtype, np.timedelta64)):
        raise InputError(f"at_float takes real or complex numbers, got dtype {P.dtype}")
    if P.ndim == 0:
        P = P.reshape(1, 1)
    if P.ndim == 1:
        P = P.reshape(-1, 1) if p == 1 else P.reshape(1, -1)
    if P.ndim != 2 or P.shape[1] != p:
        raise InputError(f"points have {p} coordinates ({', '.join(params)}) per row, got shape "
                         f"{np.shape(points)}")
    P = P.astype(np.complex128 if np.iscomplexobj(P) else np.float64)
    if not np.all(np.isfinite(P)):
        raise InputError("at_float: the points must be finite")
    return P


def _ratio_float(dr, P, bound, dens=None, key=None):
    """numerator / denominator of the :class:`DofMultiResponse` ``dr`` at the rows of P: (values, rel or None).

    ``dens`` caches the evaluated denominator under ``key`` (DOF sharing Delta).
    The error bound is derived in :meth:`MultiResponse.at_float`.
    """
    cplx = np.iscomplexobj(P)
    m = P.shape[0]
    if dr.identically_zero:
        return np.zeros(m, dtype=complex if cplx else float), (np.zeros(m) if bound else None)
    n, sn, kn, en = _eval_float(dr.numerator, P)
    dens = {} if dens is None else dens
    if key not in dens:
        dens[key] = _eval_float(dr.denominator, P)
    d, sd, kd, ed = dens[key]
    rel = None
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        y = _times_power_of_two(n / d, en - ed)
        y[d == 0] = np.inf
        if bound:
            u = _U * (4 if cplx else 1)
            kk = max(kn, kd)
            g = kk * u / (1 - kk * u)
            rel = g * (sn / np.abs(n) + sd / np.abs(d)) + (2 * u if cplx else u)
            rel[d == 0] = np.inf
    return y, rel


def _univariate(f):
    """Ascending coefficients of a one-variable fmpq_mpoly."""
    if f.is_zero():
        return []
    d = f.degrees()[0]
    c = [flint.fmpq(0)] * (d + 1)
    for (e,), v in zip(f.monoms(), f.coeffs()):
        c[e] = v
    return c


def _uni_poly(f, gen):
    return poly_from_coeffs([QQ(int(c.p), int(c.q)) for c in _univariate(f)], gen)


_U = 2.0 ** -53
"""Unit roundoff of float64."""


def _float_terms(f):
    """(E, c, e): exponents (n_t x p), float64 coefficients and e with f = 2**e sum_j c_j p^E_j, max |c_j| ~ 1.

    Each c_j is the correctly rounded quotient of exactly shifted integers
    (Python's int true division), so none overflows.
    """
    coeffs = f.coeffs()
    nums = [int(c.p) for c in coeffs]
    dens = [int(c.q) for c in coeffs]
    e = max(a.bit_length() - b.bit_length() for a, b in zip(nums, dens) if a)
    c = np.array([(a << max(0, -e)) / (b << max(0, e)) for a, b in zip(nums, dens)])
    return np.array(f.monoms(), dtype=np.int64).reshape(len(coeffs), -1), c, e


def _eval_float(f, P):
    """f at the rows of P: (2**-e f(P), sum_j |2**-e c_j P^E_j|, k, e), k the rounding count of the bound.

    See :meth:`MultiResponse.at_float` for the error bound gamma_k S.
    """
    if f.is_zero():
        z = np.zeros(P.shape[0])
        return z.astype(P.dtype), z, 1, 0
    E, c, e = _float_terms(f)
    terms = np.ones((P.shape[0], len(c)), dtype=P.dtype)
    for i in range(P.shape[1]):
        top = int(E[:, i].max())
        if top == 0:
            continue
        pw = np.empty((P.shape[0], top + 1), dtype=P.dtype)
        pw[:, 0] = 1
        for j in range(1, top + 1):  # successive products: p^j with j - 1 roundings
            pw[:, j] = pw[:, j - 1] * P[:, i]
        terms *= pw[:, E[:, i]]
    with np.errstate(over="ignore", invalid="ignore"):
        terms *= c
        return terms.sum(axis=1), np.abs(terms).sum(axis=1), len(c) + int(E.sum(axis=1).max()) + 1, e


def _times_power_of_two(q, k):
    """q * 2**k without an intermediate overflow of 2**k (|k| may exceed 1023)."""
    h = k // 2
    return q * np.ldexp(1.0, h) * np.ldexp(1.0, k - h)


def scaled_values(f, P):
    """f(P) / 2**e in float64 at the rows of P, e fixed by f's coefficients (no overflow): the same zeros
    and signs as f, for pictures (the contours of :func:`antires_sym.plots.zero_curves`)."""
    return _eval_float(f, np.asarray(P, dtype=float))[0]


DAMPED_SOLVE = (
    "with damping x_k = g_k(p)/Delta(p) has complex (Gaussian-rational) coefficients, so each target is two real "
    "equations, Re g_k = 0 and Im g_k = 0, and p real parameters generically cannot meet 2 x (targets) real "
    "conditions; the exact elimination here is written for one real equation per target")


def _refuse_damped(s, x):
    """NotSupportedError for a complex host response (a damped model or complex measured FRFs), with what to do."""
    name = getattr(s, "name", "the host")
    raise NotSupportedError(
        f"solve (antires_sym.multi) on a damped host ({name}: its response at w is over {x.domain}) is not supported: "
        f"{DAMPED_SOLVE}. Instead: for one group, `antires alpha`/`beta` on the damped model give the realizable "
        "parameter of least abs(x_k), exact zeros included (antires_sym.methods.damped.minimize_amplitude); or solve "
        "the undamped model (Structure.with_damping(None))")


def multi_response(host, w=None, groups=()):
    """The exact :class:`MultiResponse` of ``groups`` on ``host`` at w.

    Parameters
    ----------
    host : Structure or receptance host
        A :class:`~antires_sym.model.Structure` (then ``w`` is required and
        the host is solved here) or an object with the receptance protocol
        (``host.w``, ``host.response()``, ``host.columns(dofs)``,
        ``host.structure``), e.g. :class:`~antires_sym.impedance.Receptance`.
    w : rational-like, optional
        Excitation frequency (rad/s) when ``host`` is a Structure.
    groups : sequence
        Modification (alpha), Appendant or Design (beta) objects, or Groups.

    Raises
    ------
    ResonanceError
        The host resonates at w (Z(w) singular), or an appendant's interior does.
    InputError
        A group that changes nothing, groups that are not independent.
    NotSupportedError
        A damped host (its response at w is complex): see :data:`DAMPED_SOLVE`.
    """
    if not hasattr(host, "columns"):
        if w is None:
            raise InputError("multi_response(structure, w, groups): the excitation frequency w is needed")
        host = Receptance(host, w)
    elif w is not None and as_rational(w, "w", positive=True) != host.w:
        raise InputError(f"w = {w} differs from the host's w = {host.w}")
    groups = as_groups(groups)
    changes = impedance_changes(groups, host)
    s = host.structure
    m = sorted({d for mi, _, _, _ in changes for d in mi})
    pos = {d: i for i, d in enumerate(m)}
    n = len(m)
    x = host.response()
    if x.domain != QQ:
        _refuse_damped(s, x)
    x0 = [to_fmpq(r[0]) for r in x.to_list()]
    Rm = host.columns(m)
    Rml = Rm.to_list()
    cols, rows, blocks = [], [], []
    for b, (mi, _, C, F) in enumerate(changes):
        Cl, Fl = C.to_list(), F.to_list()
        for j in range(len(Fl)):
            col = [flint.fmpq(0)] * n
            row = [flint.fmpq(0)] * n
            for a, d in enumerate(mi):
                col[pos[d]] = to_fmpq(Cl[a][j])
                row[pos[d]] = to_fmpq(Fl[j][a])
            cols.append(col)
            rows.append(row)
            blocks.append(b)
    r = len(blocks)
    ranks = tuple(blocks.count(b) for b in range(len(groups)))
    Cm = flint.fmpq_mat(n, r, [cols[j][i] for i in range(n) for j in range(r)])
    Fm = flint.fmpq_mat(r, n, [v for row in rows for v in row])
    Rmm = flint.fmpq_mat(n, n, [to_fmpq(Rml[d - 1][j]) for d in m for j in range(n)])
    G = Fm * Rmm * Cm
    b = Fm * flint.fmpq_mat(n, 1, [x0[d - 1] for d in m])
    values_D, values_Y = {}, [dict() for _ in range(r)]
    node_lists = [grid_nodes(d) for d in ranks]
    for idx in itertools.product(*[range(d + 1) for d in ranks]):
        pt = [node_lists[i][idx[i]] for i in range(len(ranks))]
        scale = [pt[blocks[j]] for j in range(r)]
        A = flint.fmpq_mat(r, r, [(1 if i == j else 0) + G[i, j] * scale[j] for i in range(r) for j in range(r)])
        d = A.det()
        u = _adjugate_times(A, b, d)
        values_D[idx] = d
        for j in range(r):
            values_Y[j][idx] = scale[j] * u[j]
    ctx = context([g.name for g in groups])
    Delta = ctx.from_dict(_interpolate(values_D, ranks))
    Y = tuple(ctx.from_dict(_interpolate(v, ranks)) for v in values_Y)

    def row_of(k):  # R[k, m] C: the coefficients of y in g_k
        return [sum((to_fmpq(Rml[k][i]) * Cm[i, j] for i in range(n) if Rml[k][i]), flint.fmpq(0))
                for j in range(r)]

    desc = "; ".join(g.describe() for g in groups)
    return MultiResponse(groups, host.w, Delta, ranks, ctx, s.N, tuple(s.labels),
                         f"{desc} on {s.name}, w = {host.w} rad/s", tuple(x0), Y, row_of)


def _adjugate_times(A, b, d):
    """adj(A) b exactly: d A^-1 b when d = det A != 0, else Cramer's rule column by column."""
    r = A.nrows()
    if d != 0:
        u = A.solve(b)
        return [u[j, 0] * d for j in range(r)]
    out = []
    for j in range(r):  # adj(A) b = (det A_j)_j, A_j = A with column j replaced by b
        Aj = flint.fmpq_mat(r, r, [b[i, 0] if c == j else A[i, c] for i in range(r) for c in range(r)])
        out.append(Aj.det())
    return out

"""Method 3: design an appendant for an antiresonance (paper Eqs. 36-40), and Fig. 5's report.

The appendant's impedance is a multiple of a base design,
Y = beta (-w^2 M_A + K_A), beta > 0 (Eq. 37), so its boundary impedance is
beta H_BB (Eq. 33 is homogeneous in Y) and the boundary system becomes
x_B + beta G x_B = w (Eq. 39), G = R[B, B] H_BB: the form of Method 1's Eq. 12
with beta for alpha.  As in :mod:`~antires_sym.methods.modification`, H_BB = C F is
factored exactly by its rank r, so that

    (I + beta F R_BB C) v = F w,   v = F x_B,
    x(beta) = R f - beta R[:, B] C v(beta)                        (Eq. 38)

and every coordinate is g_k(beta) / Delta(beta), Delta = det(I + beta G), of
degree r (not |B|).  The appendant's interior follows from Eq. 34, where beta
cancels: u_I = -Y_II^-1 Y_IB x_B, a fixed linear map of the g_k of B.

Appendants of a fixed design (``fixed``) are coupled to the host first: the
host's receptance on the union of boundary DOF becomes R' [:, B] =
R[:, B] (I + H_f R_BB)^-1 and its response x0' = R f - R[:, B] H_f x_B,f
(push-through identity of (Z + E H_f E^T)^-1), and beta scales only the
designed appendant.

Roots are classified by :class:`~antires_sym.response.RationalResponse`:
realizable means real, beta > 0 and Delta(beta) != 0.

:func:`reduction` is the paper's Fig. 5 measure, 100 (1 - |x_mod| / |x_orig|).
"""

from dataclasses import dataclass
from numbers import Integral

import mpmath
from sympy import QQ, Poly, Symbol
from sympy.polys.matrices import DomainMatrix

from ..display import Result, cell, jsonable
from ..engines.leverrier import EXACT, FLOAT, resolvent
from ..errors import InputError, NotSupportedError, ResonanceError, UnknownDOFError
from ..impedance import Receptance, receptance_columns_float, solve
from ..models.helicopter import FUSELAGE_DOFS
from ..rational import as_rational
from ..response import ComplexRationalResponse, RationalResponse
from ..roots import poly_from_coeffs
from .appendant import Appendant, _designs, combine, union_boundary
from .modification import Antiresonance, FloatResponse, Numerators, _rank_factor, design_value

__all__ = ["beta", "Design", "TunedAppendant", "design_appendant", "Reduction", "reduction"]

beta = Symbol("beta")


@dataclass(frozen=True, repr=False)
class TunedAppendant(Result):
    """An appendant whose interior, clamped at the boundary, resonates at w: a tuned absorber.

    Y = beta Y0 and Y_II = beta Y0_II, so Y0_II v = 0 (v its null vector) for
    every beta: scaling cannot retune it.  The interior equation
    Y0_IB x_B + Y0_II u = 0 then forces (Y0_BI v)^T x_B = 0, for one boundary
    DOF B: x_B = 0 whatever beta is.  The coupled host is the host with DOF B
    held, x = x0 - R[:, B] x0_B / R_BB, independent of beta (the force through
    the appendant, beta t Y0_BI v, takes whatever value holds B).

    Attributes
    ----------
    name : str
        The appendant.
    boundary : int
        Its boundary DOF B.
    w : rational
    dof : int
        The target DOF k.
    value : QQ element
        x_k of the coupled structure, the same for every beta > 0 (exact).
    """

    name: str
    boundary: int
    w: object
    dof: int
    value: object

    @property
    def every_beta(self):
        """True: DOF k is antiresonant for every beta > 0; False: for none."""
        return self.value == 0

    def text(self):
        """The finding in words."""
        head = (f"{self.name} is tuned to w = {self.w} rad/s (its interior, clamped at DOF {self.boundary}, "
                "resonates there: Y_II is singular for every beta, and scaling by beta cannot retune it)")
        if self.every_beta:
            why = "it holds its boundary DOF at rest" if self.dof == self.boundary else \
                "it holds DOF {self.boundary} at rest, and so DOF {self.dof} too"
            return f"{head}: DOF {self.dof} is antiresonant for every beta > 0 ({why.format(self=self)})"
        return (f"{head}: it holds DOF {self.boundary} at rest, and x_{self.dof} = {float(self.value):.6g} "
                f"whatever beta is, so no beta makes DOF {self.dof} antiresonant")

    def _summary(self):
        return (f"{self.name} tuned to w = {self.w} rad/s: DOF {self.dof} "
                + ("antiresonant for every beta > 0" if self.every_beta else "antiresonant for no beta"))

    def _row(self):
        return {"appendant": self.name, "boundary DOF": self.boundary, "w (rad/s)": cell(self.w),
                "DOF": self.dof, "x_k (every beta)": cell(self.value), "antiresonant": self.every_beta}

    def to_dict(self):
        return jsonable({"name": self.name, "boundary": self.boundary, "w": self.w, "dof": self.dof,
                         "value": self.value, "every_beta": self.every_beta, "text": self.text()})


@dataclass(frozen=True, repr=False)
class Design(Result):
    """Scale ``appendant`` by beta > 0 (Eq. 37); ``fixed`` appendants stay as given.

    Parameters
    ----------
    appendant : Appendant
        The base design (beta = 1).
    fixed : tuple
        Other appendants coupled at their own fixed design: :class:`Appendant`
        objects or ``(appendant, scale)`` pairs.

    Examples
    --------
    >>> from antires_sym.models import helicopter
    >>> from antires_sym.methods.appendant import beam
    >>> s = helicopter()
    >>> r = Design(beam(s, (29, 30), (37, 38), 4, "3e7", 1)).response(s, 60)
    >>> r.param, r.rank, r.formal_degree, r.N
    (beta, 4, 4, 50)
    """

    appendant: Appendant
    fixed: tuple = ()

    def __post_init__(self):
        if not isinstance(self.appendant, Appendant):
            raise InputError(f"Method 3 designs an Appendant, got {type(self.appendant).__name__}")
        object.__setattr__(self, "fixed", tuple(self.fixed))
        if self.fixed:
            _designs(self.fixed)  # validates the entries

    def describe(self):
        extra = f", with {', '.join(a.name for a in _designs(self.fixed))} fixed" if self.fixed else ""
        return f"{self.appendant.name} scaled by beta (beta M_A, beta K_A){extra}"

    def _summary(self):
        return self.describe()

    def _row(self):
        return {"appendant": self.appendant.name,
                "fixed": ", ".join(a.name for a in _designs(self.fixed)) if self.fixed else ""}

    def to_dict(self):
        return {"appendant": self.appendant.to_dict(),
                "fixed": [a.to_dict() for a in _designs(self.fixed)] if self.fixed else []}

    def _host(self, structure, w, receptance):
        from .. import _args

        if receptance is None:
            _args.structure(structure)
        fixed = _designs(self.fixed) if self.fixed else ()
        if self.appendant.damped or any(a.damped for a in fixed) or (structure.damped and fixed):
            raise NotSupportedError(
                "Method 3 with a damped appendant, or fixed appendants on a damped host: the paper sets "
                "C = 0 (Eq. 36); use undamped appendants")
        Rc = receptance if receptance is not None else Receptance(structure, w)
        if Rc.structure is not structure:
            raise InputError("the receptance given is not that of this structure")
        for h in self.appendant.host_dofs:
            try:
                structure.dof_index(h)
            except UnknownDOFError:
                raise UnknownDOFError(f"{self.appendant.name} is attached to DOF {h!r}, which is not a DOF "
                                      f"of {structure.name} (DOF are 1..{structure.N})") from None
        return Rc

    def _effective(self, Rc):
        """(Bd, x0', R'[:, Bd], fixed interiors map): the host with the fixed appendants coupled."""
        s, w = Rc.structure, Rc.w
        Bd = tuple(sorted(self.appendant.host_dofs))
        x0 = Rc.response()
        if not self.fixed:
            return Bd, x0, Rc.columns(Bd), None
        fixed = _designs(self.fixed)
        Bf, Hf = combine(fixed, w)
        B = union_boundary(fixed + (self.appendant,))
        pos = {h: i for i, h in enumerate(B)}
        nB = len(B)
        Hfl = [[QQ(0)] * nB for _ in B]
        loc = Hf.to_list()
        for a, p in enumerate(Bf):
            for b, q in enumerate(Bf):
                Hfl[pos[p]][pos[q]] = loc[a][b]
        HfB = DomainMatrix(Hfl, (nB, nB), QQ)
        RB = Rc.columns(B)
        RBB = RB.extract([d - 1 for d in B], list(range(nB)))
        what = f"the coupled impedance of {s.name} with the fixed appendants at w={w} rad/s"
        A = DomainMatrix.eye(nB, QQ) + HfB * RBB              # I + H_f R_BB
        xB = solve(DomainMatrix.eye(nB, QQ) + RBB * HfB, x0.extract([d - 1 for d in B], [0]), what=what)
        x0p = x0 - RB * (HfB * xB)
        Rp = RB * solve(A.transpose(), DomainMatrix.eye(nB, QQ), what=what).transpose()  # R[:, B] A^-1
        cols = [pos[h] for h in Bd]
        return Bd, x0p, Rp.extract(list(range(s.N)), cols), fixed

    def response(self, structure, w, *, receptance=None):
        """The exact :class:`RationalResponse` x(beta) (Eq. 40).

        For a damped host (complex receptances: a model with C, or measured
        FRFs) the result is a
        :class:`~antires_sym.response.ComplexRationalResponse`, for
        :func:`antires_sym.methods.damped.minimize_amplitude`.

        DOF 1..N are the host's; then the designed appendant's interior DOF,
        then each fixed appendant's interior (the order of
        :func:`~antires_sym.methods.appendant.assemble_coupled` with the designed
        appendant first).  ``receptance``: a Receptance of ``structure`` at w
        to reuse (the host is solved once for any number of designs).

        Raises
        ------
        ResonanceError
            Z(w) of the host, the appendant's interior Y_II, or the coupling of
            the fixed appendants is singular at w.
        """
        Rc = self._host(structure, w, receptance)
        w = Rc.w
        Bd, x0, RBd, fixed = self._effective(Rc)
        try:
            _, H = combine([self.appendant], w)                   # over sorted Bd
        except ResonanceError:
            tuned = self._tuned(w)
            if tuned is None:
                raise
            return self._tuned_response(structure, w, Bd, x0, RBd, fixed, tuned)
        n = len(Bd)
        F, pivots = _rank_factor(H)
        r = len(pivots)
        if r == 0:
            raise InputError(f"{self.appendant.name} has H_BB = 0 at w = {w} rad/s: beta changes nothing")
        K = x0.domain  # QQ, or QQ_I for a damped host (complex receptances)
        C = H.extract(list(range(n)), list(pivots)).convert_to(K)
        F = F.convert_to(K)
        idx = [d - 1 for d in Bd]
        G = F * RBd.extract(idx, list(range(n))) * C
        wr = F * x0.extract(idx, [0])
        Delta, U = resolvent(G.to_field(), wr, EXACT)
        x0l = [row[0] for row in x0.to_list()]
        Rrows, CUl = RBd.to_list(), (C * U).to_list()       # coefficient of beta^(j+1) of row k: -(R[k, B] C U)_j
        host = {}

        def host_row(k):  # numerator of host DOF k + 1, built when first needed
            if k not in host:
                Pk = [sum((Rrows[k][i] * CUl[i][j] for i in range(n)), K.zero) for j in range(r)]
                host[k] = [x0l[k] * Delta[0]] + [x0l[k] * Delta[j] - Pk[j - 1] for j in range(1, r + 1)]
            return host[k]

        labels = list(structure.labels)
        parts = []  # (appendant, first index, count): the interior DOF follow the host's
        for a in (self.appendant,) + (fixed or ()):
            parts.append(_Interior(a, w, len(labels), host_row))
            labels.extend(f"{a.name}: {a.labels[k - 1]}" for k in a.interior)

        def row(k):
            if k < structure.N:
                return host_row(k)
            part = next(p for p in parts if p.first <= k < p.first + p.count)
            return part.row(k - part.first)

        fields = dict(lower=QQ(0), rank=r, formal_degree=n, labels=tuple(labels),
                      description=f"{self.describe()} on {structure.name}, w = {w} rad/s")
        if K != QQ:  # damped host: g_k and Delta over QQ_I, kept as (real, imaginary) QQ polynomials
            coeffs = [row(k) for k in range(len(labels))]
            def pair(c):  # an interior numerator can hold plain QQ zeros beside QQ_I values
                return (Poly.from_list([getattr(v, "x", v) for v in c][::-1], beta, domain=QQ),
                        Poly.from_list([getattr(v, "y", QQ(0)) for v in c][::-1], beta, domain=QQ))
            return ComplexRationalResponse(param=beta, Delta=pair(Delta), g=tuple(pair(c) for c in coeffs),
                                           **fields)
        # numerators built on first access: an appendant of hundreds of elements has as many interior
        # DOF, each a combination of big rationals, and a design usually asks for one host DOF
        g = Numerators(len(labels), lambda k: poly_from_coeffs(row(k), beta))
        return RationalResponse(param=beta, Delta=poly_from_coeffs(Delta, beta), g=g,
                                engine=getattr(Rc, "engine", ""), **fields)

    def _tuned(self, w):
        """(v, c) when Y0_II(w) is singular (v its null vector, c = Y0_BI v), else None; decided exactly."""
        a = self.appendant
        YII, _, YBI, _ = a.partition(w)
        if YII.shape[0] == 0 or YII.det() != 0:
            return None
        V = YII.nullspace()  # rows: a basis of the null space
        name = a.name
        if V.shape[0] > 1 or len(a.host_dofs) > 1:
            raise NotSupportedError(
                f"{name}: its interior, clamped at the boundary, resonates at w = {w} rad/s (Y_II singular for "
                f"every beta, {V.shape[0]} interior mode(s), {len(a.host_dofs)} boundary DOF): the tuned case is "
                "decided for one interior mode on one boundary DOF (an absorber); shift w or the base design")
        v = V.transpose()
        c = (YBI * v).to_list()[0][0]
        if c == 0:
            raise ResonanceError(
                f"{name}: its interior has a mode at w = {w} rad/s that does not move its boundary: the coupled "
                "structure resonates there for every beta")
        return v, c

    def _tuned_response(self, structure, w, Bd, x0, RBd, fixed, tuned):
        """x(beta) of a tuned appendant (see :class:`TunedAppendant`): the host with DOF B held.

        With x_B = 0 the host sees the force lambda at B: x = x0 - R[:, B] lambda, lambda = x0_B / R_BB;
        the interior is u = t v with beta c t = lambda, so u = (lambda / c) v / beta.  As g / Delta with
        Delta = beta: host numerators beta x_k (the common factor beta cancels), interior lambda v_i / c.
        """
        v, c = tuned
        K = x0.domain
        (B,) = Bd
        RB = [row[0] for row in RBd.to_list()]
        RBB = RB[B - 1]
        if RBB == 0:
            raise ResonanceError(
                f"{self.appendant.name} is tuned to w = {w} rad/s and holds DOF {B} at rest, but R[{B}, {B}] = 0: "
                "the host with DOF {B} held resonates there")
        x0l = [row[0] for row in x0.to_list()]
        lam = x0l[B - 1] / RBB
        if fixed:
            raise NotSupportedError("a tuned appendant beside fixed appendants is not supported")
        if K != QQ:
            raise NotSupportedError(
                f"{self.appendant.name} is tuned to w = {w} rad/s on a damped host: not supported (it holds DOF "
                f"{B} at rest for every beta)")
        x = [x0l[k] - RB[k] * lam for k in range(structure.N)]
        vl = [row[0] for row in v.to_list()]
        labels = list(structure.labels) + [f"{self.appendant.name}: {self.appendant.labels[k - 1]}"
                                           for k in self.appendant.interior]
        coeffs = [[QQ(0), xk] for xk in x] + [[lam * vi / c, QQ(0)] for vi in vl]
        g = Numerators(len(labels), lambda k: poly_from_coeffs(coeffs[k], beta))
        resp = RationalResponse(param=beta, Delta=poly_from_coeffs([QQ(0), QQ(1)], beta), g=g,
                                lower=QQ(0), rank=1, formal_degree=len(Bd), labels=tuple(labels),
                                description=f"{self.describe()} on {structure.name}, w = {w} rad/s (tuned: "
                                            f"DOF {B} held at rest for every beta)",
                                engine=getattr(x0, "engine", ""))
        object.__setattr__(resp, "_tuned", (self.appendant.name, B, w, x))
        return resp

    def response_float(self, structure, w):
        """Method 3 in float64: float receptance, float Schur complement, float Leverrier.

        The fast path, host DOF only, without fixed appendants; G is factored
        by the numerical rank of H_BB (singular values above |B| eps times the
        largest).  Returns a :class:`~antires_sym.methods.modification.FloatResponse`.
        """
        import numpy as np
        if self.fixed:
            raise NotSupportedError("the float Method 3 path takes no fixed appendants")
        wq = as_rational(w, "excitation frequency w", positive=True)
        Bd = tuple(sorted(self.appendant.host_dofs))
        a = self.appendant
        Y = np.array(a.K.to_Matrix(), dtype=float) - float(wq) ** 2 * np.array(a.M.to_Matrix(), dtype=float)
        I = [k - 1 for k in a.interior]
        order = [a.boundary[i][0] - 1 for i in np.argsort(a.host_dofs)]
        YBB = Y[np.ix_(order, order)]
        H = YBB - Y[np.ix_(order, I)] @ np.linalg.solve(Y[np.ix_(I, I)], Y[np.ix_(I, order)]) if I else YBB
        x0, RB = receptance_columns_float(structure, wq, Bd)
        idx = [d - 1 for d in Bd]
        Us, sv, Vt = np.linalg.svd(H)
        rk = int(np.sum(sv > len(Bd) * np.finfo(float).eps * sv[0]))
        Cf, Ff = Us[:, :rk] * sv[:rk], Vt[:rk]
        Delta, U = resolvent(Ff @ RB[idx] @ Cf, Ff @ x0[idx], FLOAT)
        P = RB @ Cf @ U
        g = np.empty((structure.N, len(Delta)))
        g[:, 0] = x0 * Delta[0]
        for j in range(1, len(Delta)):
            g[:, j] = x0 * Delta[j] - P[:, j - 1]
        return FloatResponse(np.array(Delta), g, lower=0.0)

    def designed(self, beta_value):
        """The designed appendant beta M_A, beta K_A as an :class:`Appendant`.

        ``beta_value`` is a rational-like number or a root from
        :func:`design_appendant` (a ClassifiedRoot or Root); a root that is
        not rational is taken at its certified decimal text (``dps`` digits),
        so the appendant is exact and within the root's radius of the design.
        """
        root = getattr(beta_value, "root", beta_value)
        if hasattr(root, "text") and hasattr(root, "exact"):
            beta_value = root.exact if root.exact is not None else root.text
            if not root.is_real:
                raise InputError(f"beta = {root.text} is not real: no appendant")
        return self.appendant.scaled(beta_value)

    def designed_values(self, beta_value, dps=30):
        """[(name, base, beta * base)] for the values that scale with beta (EI, m0, k, m, c).

        Exact (QQ) for a rational ``beta_value``, else mpmath at ``dps`` digits.
        """
        out = []
        for name, base in self.appendant.scaled_values():
            if isinstance(beta_value, type(QQ(1))):
                out.append((name, base, base * beta_value))
                continue
            with mpmath.workdps(dps):
                out.append((name, base, beta_value * mpmath.mpf(int(base.numerator)) / int(base.denominator)))
        return out


class _Interior:
    """Numerators of an appendant's interior, u_I = -Y_II^-1 Y_IB x_B (Eq. 34), from the boundary ones.

    Y_II^-1 Y_IB is solved when the first interior DOF is asked for (a long appendant's interior
    is a large exact solve), and each row is built when asked for.
    """

    def __init__(self, a, w, first, host_row):
        self.a, self.w, self.first, self.count, self.host_row = a, w, first, len(a.interior), host_row
        self._S = None

    def row(self, t):
        a = self.a
        if self._S is None:
            self._S = a.condensation(self.w).to_list()
        Srow = self._S[t]
        c = None
        for b, h in enumerate(a.host_dofs):
            if Srow[b] == 0:
                continue
            hb = self.host_row(h - 1)
            if c is None:
                c = [QQ(0)] * len(hb)
            for j, v in enumerate(hb):
                c[j] -= Srow[b] * v
        return c if c is not None else [QQ(0)] * len(self.host_row(0))


def design_appendant(structure, appendant, dof, w, *, fixed=(), dps=30, receptance=None):
    """Make DOF ``dof`` antiresonant by Method 3: every root of g_dof(beta), classified.

    Returns a :class:`~antires_sym.methods.modification.Antiresonance` whose
    ``designs`` list, for each realizable root, the designed values
    ``(name, base, beta * base)`` (EI and m0 of a beam); ``best()`` is the
    realizable root nearest to the base design, beta = 1.

    Examples
    --------
    >>> from antires_sym.models import helicopter
    >>> from antires_sym.methods.appendant import beam
    >>> s = helicopter()
    >>> a = design_appendant(s, beam(s, (29, 30), (37, 38), 4, "3e7", 1), 33, 60, dps=8)
    >>> a.best().text
    '0.89391405'
    """
    from .. import _args

    dps = _args.dps(dps)
    dof = _args.integer(dof, "dof")
    d = Design(appendant, fixed)
    resp = d.response(structure, w, receptance=receptance)
    if isinstance(resp, ComplexRationalResponse):
        raise NotSupportedError(
            f"{structure.name} is damped: x_{dof} has complex coefficients and a real beta cannot in general make "
            "it exactly zero; use antires_sym.methods.damped.minimize_amplitude(Design(...).response(...), dof) "
            "for the beta of least amplitude")
    dr = resp[dof]
    roots = dr.roots(dps)
    designs = tuple((r, d.designed_values(design_value(r.root, resp.lower, dps), dps)) for r in roots
                    if r.cls == "antiresonance")
    tuned = getattr(resp, "_tuned", None)
    if tuned is not None:
        name, B, w_, x = tuned
        tuned = TunedAppendant(name, B, w_, dof, x[dof - 1] if dof <= len(x) else None)
    return Antiresonance(dof, dr, resp, roots, resp.poles(dps), designs, tuned,
                         units=getattr(structure, "units", None), w=w)


# -- Fig. 5: percent reduction -------------------------------------------------------------

REDUCTION_STATUS = ("reduced", "increased", "unchanged", "both zero", "from zero")


@dataclass(frozen=True, repr=False)
class Reduction(Result):
    """Percent reduction of one DOF, 100 (1 - |x_mod| / |x_orig|) (paper Fig. 5).

    ``percent`` is exact (QQ) for real responses, an mpmath number for complex
    ones, and ``None`` when x_orig = 0 (``status`` "both zero" or "from zero").
    ``status`` is one of "reduced", "increased" (flagged: percent < 0),
    "unchanged", "both zero", "from zero".
    """

    dof: int
    label: str
    original: object
    modified: object
    percent: object
    status: str

    @property
    def increased(self):
        return self.status in ("increased", "from zero")

    def _summary(self):
        pct = "" if self.percent is None else f" {cell(self.percent, 4)} %"
        return f"DOF {self.dof} ({self.label}): {self.status}{pct}"

    def _row(self):
        return {"dof": self.dof, "label": self.label, "original": self.original, "modified": self.modified,
                "percent": self.percent, "status": self.status}

    def to_dict(self):
        return jsonable(self._row())


def _abs(v, dps):
    if isinstance(v, type(QQ(1))):
        return abs(v)
    try:
        re, im = v.x, v.y  # QQ_I element
    except AttributeError:
        return abs(v)
    if im == 0:
        return abs(re)
    with mpmath.workdps(dps):
        return mpmath.hypot(_mpf(re), _mpf(im))


def _mpf(q):
    return mpmath.mpf(int(q.numerator)) / int(q.denominator)


def reduction(original, modified, dofs=FUSELAGE_DOFS, labels=None, *, dps=30):
    """Percent reduction per DOF (Fig. 5): 100 (1 - abs(x_mod) / abs(x_orig)).

    Parameters
    ----------
    original, modified : sequence
        Responses in DOF order (index k - 1 is DOF k), e.g. ``CoupledResponse.x0``
        and ``CoupledResponse.x``.
    dofs : sequence of int
        The DOF reported (default the fuselage DOF 23-44).
    labels : sequence of str, optional

    Examples
    --------
    >>> from sympy import QQ
    >>> [(r.dof, r.percent, r.status) for r in reduction([QQ(2), QQ(0), QQ(1)], [QQ(1), QQ(0), QQ(3, 2)], (1, 2, 3))]
    [(1, 50, 'reduced'), (2, None, 'both zero'), (3, -50, 'increased')]
    """
    from .. import _args

    original = _args.sequence(original, "original", "a sequence of responses (index k - 1 is DOF k)")
    modified = _args.sequence(modified, "modified", "a sequence of responses (index k - 1 is DOF k)")
    dps = _args.dps(dps)
    out = []
    n = min(len(original), len(modified))
    for k in _args.sequence(dofs, "dofs", "a sequence of DOF numbers"):
        k = int(k) if isinstance(k, Integral) and not isinstance(k, bool) else k
        if isinstance(k, bool) or not isinstance(k, int) or not 1 <= k <= n:
            raise UnknownDOFError(f"DOF {k!r} is not in the response (DOF are 1..{n})")
        o, m = _abs(original[k - 1], dps), _abs(modified[k - 1], dps)
        lab = labels[k - 1] if labels else f"DOF {k}"
        if o == 0:
            out.append(Reduction(k, lab, original[k - 1], modified[k - 1], None,
                                 "both zero" if m == 0 else "from zero"))
            continue
        with mpmath.workdps(dps):
            if isinstance(m, mpmath.mpf) != isinstance(o, mpmath.mpf):
                # one modulus exact (a real or an exactly zero value), the other an mpf: compare as mpf
                m, o = (v if isinstance(v, mpmath.mpf) else _mpf(v) for v in (m, o))
            pct = 100 * (1 - m / o)
        status = "reduced" if pct > 0 else "increased" if pct < 0 else "unchanged"
        out.append(Reduction(k, lab, original[k - 1], modified[k - 1], pct, status))
    return tuple(out)

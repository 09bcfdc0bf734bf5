"""Sensitivity of each antiresonant parameter to w, Omega and the base properties.

A root p* of g_k (p = alpha in Method 1, beta in Method 3) moves when any
quantity q of the model moves: the excitation frequency w, the rotor speed
Omega, or a base property (EI, m0, k, ...) of the modified elements.  By
implicit differentiation of x_k(p, q) = 0 at a simple root,

    dp/dq = -(d x_k / d q) / (d x_k / d p).

Derivation (exact, no finite differences).  Write Z(p, q) for the impedance
of the modified structure (Z + p D in Method 1, Z + p E H_BB E^T in Method
3); x = Z(p, q)^-1 f.  Differentiating Z x = f,

    d x / d q = -Z^-1 (dZ/dq) x,   so   d x_k / d q = -h^T (dZ/dq) x,

with h = Z^-1 e_k (Z is symmetric), which is the response of the *same*
modified structure to a unit load at DOF k.  Both are rational functions of
p over the same Delta: x = g / Delta, h = g^(k) / Delta (the engine run with
load e_k).  At a root of g_k, d x_k / d p = g_k'(p) / Delta(p).  Hence

    dp/dq = N_q(p*) / (Delta(p*) g_k'(p*)),    N_q(p) = g^(k)(p)^T (dZ/dq)(p) g(p),

where N_q is an exact polynomial over QQ: dZ/dq is itself polynomial in p
with exact coefficients,

* w, Method 1:  dZ/dw = -2 w M  (stiffness)  or  -2 w (M + p M_D)  (mass;
  D = -w^2 M_D);
* w, Method 3:  dZ/dw = -2 w M + p E (dH_BB/dw) E^T with, for
  H = Y_BB - Y_BI S, S = Y_II^-1 Y_IB and Y' = dY/dw = -2 w M_A,
  dH = Y'_BB - Y'_BI S - S^T Y'_IB + S^T Y'_II S (exact over QQ);
* Omega: dK/dOmega = 2 Omega K_2 for a model K(Omega) = K_0 + Omega^2 K_2
  (the centrifugal stiffness); K_2 is recovered exactly from the model at two
  speeds, and the quadratic form is *checked* exactly at a third;
* a base property c of a modified element e (Method 1): dZ/dc = (1 + p)
  dK_e/dc (stiffness) or -w^2 (1 + p) dM_e/dc (mass), dK_e/dEI1 and dK_e/dEI2
  exact (K_e is linear in EI1, EI2);  of the appendant (Method 3):
  dZ/dc = p E (dH_BB/dc) E^T with dY = K_A / EI or -w^2 M_A / m0.

Only the value N_q(p*) / (Delta(p*) g_k'(p*)) at the algebraic number p* is
not rational; it is evaluated in Arb on the root's certified ball, refined
until the result's relative radius is below 10^-dps, so each sensitivity is
a certified enclosure too.  Euler's identity for homogeneous scaling (all base
values of the modified elements scaled by s moves p to (1 + p)/s - 1, resp.
p / s) gives sum_c c dp/dc = -(1 + p) (Method 1) and -p (Method 3) exactly;
the tests check it.

Multiple roots (g_k'(p*) = 0) have no derivative: p* is not a differentiable
function of q (it splits); they are reported with ``infinite=True``.  Roots
shared with Delta (class "cancelled") are skipped.
"""

from dataclasses import dataclass

import flint
import mpmath
from sympy import QQ
from sympy.polys.matrices import DomainMatrix
from sympy.polys.matrices._dfm import DFM

from . import fe
from .display import Result
from .errors import InputError, NotSupportedError, PrecisionError
from .rational import as_rational
from .roots import _MAX_BITS, offset, refine, to_flint

__all__ = ["Derivative", "RootSensitivity", "sensitivity"]


@dataclass(frozen=True, repr=False)
class Derivative(Result):
    """dp/dq for one quantity q, certified.

    Attributes
    ----------
    name : str
        "w", "Omega", or "<property> of element <n>" / "<property> of <appendant>".
    value : mpmath.mpf or mpmath.mpc
        dp/dq at ``dps`` digits.
    text : str
    radius : mpmath.mpf
        Rigorous bound on |value - dp/dq| (the ball's radius plus the rounding).
    enclosure : flint.acb
    base : QQ
        The current value of q.
    logarithmic : mpmath number
        d ln(p - lower) / d ln q = q / (p - lower) dp/dq: the relative change of
        the designed quantity (1 + alpha, or beta) per relative change of q.
        |logarithmic| >> 1 means a fragile design.
    """

    name: str
    value: object
    text: str
    radius: object
    enclosure: object
    base: object
    logarithmic: object

    def to_dict(self, digits=6):
        return {"name": self.name, "value": self.text, "radius": mpmath.nstr(self.radius, 3),
                "base": str(self.base), "logarithmic": mpmath.nstr(self.logarithmic, digits)}

    def _summary(self):
        return f"dp/d({self.name}) = {self.text} (logarithmic {mpmath.nstr(self.logarithmic, 4)})"

    def _row(self):
        return {"q": self.name, "dp/dq": self.value, "radius": self.radius, "base": self.base,
                "logarithmic": self.logarithmic}


@dataclass(frozen=True, repr=False)
class RootSensitivity(Result):
    """The sensitivities of one root of g_k.

    ``derivatives`` is empty and ``infinite`` True for a multiple root.
    """

    root: object
    derivatives: tuple
    infinite: bool = False

    def __getitem__(self, name):
        for d in self.derivatives:
            if d.name == name:
                return d
        raise InputError(f"no sensitivity named {name!r}; have {[d.name for d in self.derivatives]}")

    @property
    def fragility(self):
        """max |d ln(p - lower) / d ln q| over all q (inf for a multiple root)."""
        if self.infinite:
            return mpmath.inf
        return max((abs(d.logarithmic) for d in self.derivatives), default=mpmath.mpf(0))

    def _summary(self):
        what = "multiple root: infinite" if self.infinite else \
            f"{len(self.derivatives)} derivatives, fragility {mpmath.nstr(self.fragility, 4)}"
        return f"of {getattr(self.root, 'text', self.root)}: {what}"

    def _rows(self):
        return [d._row() for d in self.derivatives]

    def to_dict(self, digits=6):
        if self.infinite:
            return {"infinite": True, "reason": "multiple root: not differentiable", "derivatives": []}
        return {"infinite": False, "fragility": mpmath.nstr(self.fragility, digits),
                "derivatives": [d.to_dict(digits) for d in self.derivatives]}


# -- exact pieces ---------------------------------------------------------------------------

def _coeff_matrix(polys, deg):
    """N x (deg + 1) DomainMatrix of ascending coefficients."""
    rows = []
    for p in polys:
        c = [QQ(int(x.p), int(x.q)) for x in to_flint(p).coeffs()] if not p.is_zero else []
        rows.append(c + [QQ(0)] * (deg + 1 - len(c)))
    return DomainMatrix(rows, (len(polys), deg + 1), QQ)


def _quadratic_form(Hc, A, Gc):
    """The polynomial h(p)^T A g(p) (A constant, N x N) as flint.fmpq_poly."""
    P = (Hc.transpose() * (A * Gc)).to_list()
    d = len(P)
    out = [QQ(0)] * (2 * d - 1)
    for a in range(d):
        for b in range(d):
            out[a + b] += P[a][b]
    return flint.fmpq_poly([flint.fmpq(int(c.numerator), int(c.denominator)) for c in out])


def _numerator(Hc, Gc, A0, A1):
    """N_q(p) = h^T (A0 + p A1) g."""
    N = _quadratic_form(Hc, A0, Gc) if A0 is not None else flint.fmpq_poly([])
    if A1 is not None:
        N += flint.fmpq_poly([0, 1]) * _quadratic_form(Hc, A1, Gc)
    return N


def _scatter(N, dofs, local):
    """A local matrix on 1-based ``dofs`` as an N x N DomainMatrix."""
    rows = [[QQ(0)] * N for _ in range(N)]
    L = local.to_list()
    for a, i in enumerate(dofs):
        for b, j in enumerate(dofs):
            rows[i - 1][j - 1] += L[a][b]
    return DomainMatrix(rows, (N, N), QQ)


def _property_derivatives(element, prop):
    """[(name, value, d base matrix / d value)] for the scaling values of one element, exact."""
    vals = element.property_values(prop)
    base = element.base(prop)
    if not vals:  # a D_<n> matrix element has no defining values: only w (and Omega) move the root
        return []
    if len(vals) == 1:
        name, v = vals[0]
        return [(name, v, base * (1 / v))]
    props = dict(element.properties)
    if prop == "stiffness" and {n for n, _ in vals} == {"EI1", "EI2"} and "L" in props:
        # K_e = EI1 K_e(1, 0) + EI2 K_e(0, 1): linear in (EI1, EI2), so the partials are exact
        dEI1 = fe.beam_stiffness(1, 0, props["L"])
        dEI2 = (base - dEI1 * props["EI1"]) * (1 / props["EI2"])
        return [("EI1", props["EI1"], dEI1), ("EI2", props["EI2"], dEI2)]
    raise NotSupportedError(f"element {element.number}: the split of its {prop} matrix between "
                            f"{[n for n, _ in vals]} is not known")


def _dH(appendant, w, dY):
    """Exact d H_BB for a change dY of the appendant impedance, boundary sorted by host DOF."""
    pairs = sorted(appendant.boundary, key=lambda lh: lh[1])
    Bl = [loc - 1 for loc, _ in pairs]
    I = [k - 1 for k in appendant.interior]
    if not I:
        return dY.extract(Bl, Bl)
    order = sorted(range(len(appendant.boundary)), key=lambda b: appendant.boundary[b][1])
    S = appendant.condensation(w)  # solved once per w for H_BB, the interior and every derivative
    S = S.extract(list(range(S.shape[0])), order)
    dBB, dBI, dIB, dII = dY.extract(Bl, Bl), dY.extract(Bl, I), dY.extract(I, Bl), dY.extract(I, I)
    if S.domain.is_QQ and dY.domain.is_QQ:
        # over a common denominator each: integer products in C (flint's fmpz_mat), one division at
        # the end, instead of n_I^2 |B| products of big rationals (a long beam's interior)
        Sn, d = S.to_dfm().rep.numer_denom()
        Dn, e = dII.to_dfm().rep.numer_denom()
        nB = S.shape[1]
        quad = DomainMatrix.from_rep(DFM(flint.fmpq_mat(Sn.transpose() * (Dn * Sn)) / (d * d * e), (nB, nB), QQ))
        St = S.transpose()
        return dBB - dBI * S - St * dIB + quad
    St = S.transpose()
    return dBB - dBI * S - St * dIB + St * dII * S


def _omega_stiffness(rotor, structure):
    """dK/dOmega at the structure's Omega for K(Omega) = K0 + Omega^2 K2, checked exactly."""
    factory, Omega = rotor
    Omega = as_rational(Omega, "rotor speed Omega", positive=True)
    s1, s2, s3 = (factory(Omega * c) for c in (1, QQ(1, 2), 2))
    if s1.M != structure.M or s1.K != structure.K or s1.f != structure.f:
        raise InputError(f"the rotor model at Omega = {Omega} is not the structure given")
    if s2.M != s1.M or s3.M != s1.M or s2.f != s1.f or s3.f != s1.f:
        raise NotSupportedError("dalpha/dOmega: the model's M or f depends on Omega")
    K2 = (s1.K - s2.K) * (1 / (Omega * Omega * QQ(3, 4)))
    if s3.K - s1.K != K2 * (3 * Omega * Omega):
        raise NotSupportedError("dalpha/dOmega: K(Omega) is not of the form K0 + Omega^2 K2")
    return K2 * (2 * Omega)


# -- Arb evaluation ---------------------------------------------------------------------------

def _horner(poly, z):
    acc = flint.acb(0)
    for c in reversed(poly.coeffs()):
        acc = acc * z + flint.acb(c)
    return acc


def _rel_small(x, dps):
    rad = x.real.rad() + x.imag.rad()
    return rad < x.abs_lower() * flint.arb(10) ** (-dps) or (x.is_zero() and x.is_exact())


def _certified_ratio(root, Nq, den, dps):
    """N_q(p*) / den(p*) on a refined ball, relative radius < 10^-dps (or exactly 0)."""
    work = dps + 10
    while work * 3.33 < _MAX_BITS:
        r = refine(root, work)
        with flint.ctx.workprec(int(work * 3.33) + 64):
            z = r.enclosure
            num, d = _horner(Nq, z), _horner(den, z)
            if Nq.is_zero():
                return flint.acb(0)
            if not d.contains(0):
                val = num / d
                if _rel_small(val, dps) or (num.contains(0) and _zero_exactly(Nq, r)):
                    return val if not num.contains(0) or not _zero_exactly(Nq, r) else flint.acb(0)
        work *= 2
    raise PrecisionError(f"could not certify a sensitivity at the root {root.text} to {dps} digits")


def _zero_exactly(poly, root):
    """poly(p*) == 0 exactly: the root's irreducible factor divides poly."""
    return poly % root.factor == 0


def _make(name, ball, base, p_minus_lower, dps):
    with flint.ctx.workprec(int(dps * 3.33) + 64):
        is_real = ball.imag.is_zero()
        with mpmath.workdps(dps + 10):
            def mp(x):
                man, exp = x.mid().man_exp()
                return mpmath.mpf((int(man), int(exp)))
            value = mp(ball.real) if is_real else mpmath.mpc(mp(ball.real), mp(ball.imag))
            q = mpmath.mpf(int(base.numerator)) / int(base.denominator)
            logarithmic = q * value / p_minus_lower if p_minus_lower != 0 else mpmath.inf
        text = mpmath.nstr(value, dps)
        rad = ball.real.rad() + ball.imag.rad()
        man, exp = rad.upper().mid().man_exp() if not rad.is_zero() else (0, 0)
        with mpmath.workdps(dps + 10):
            radius = mpmath.mpf((int(man), int(exp))) + abs(value) * mpmath.mpf(10) ** (-dps - 8)
    return Derivative(name, value, text, radius, ball, base, logarithmic)


# -- public -------------------------------------------------------------------------------------

def sensitivity(structure, modification, w, dof, *, dps=15, rotor=None, response=None, roots=None):
    """Sensitivities dp/dq of every non-cancelled root of g_dof.

    Parameters
    ----------
    structure : Structure
    modification : Modification (Method 1) or Design (Method 3)
    w : rational-like
        Excitation frequency (rad/s).
    dof : int
        The antiresonant DOF (1-based, a host DOF).
    dps : int
        Digits of each certified sensitivity.
    rotor : (callable, Omega), optional
        ``(factory, Omega)`` with ``factory(Omega)`` building the structure at
        rotor speed Omega (e.g. ``(helicopter, 30)``), for dp/dOmega.
    response : RationalResponse, optional
        ``modification.response(structure, w)``, when already computed.
    roots : sequence of ClassifiedRoot, optional
        The roots to differentiate (default: ``response[dof].roots(dps)``).

    Returns
    -------
    tuple of RootSensitivity
        One per root that is not of class "cancelled", in the roots' order.

    Examples
    --------
    >>> from antires_sym.models import helicopter
    >>> from antires_sym.methods.modification import Modification
    >>> s = sensitivity(helicopter(), Modification((12, 19)), 60, 31, dps=8, rotor=(helicopter, 30))
    >>> [d.name for d in s[-1].derivatives]
    ['w', 'Omega', 'EI1 of element 12', 'EI1 of element 19']
    >>> s[-1]["w"].text
    '0.019261916'
    """
    from . import _args
    from .methods.design import Design
    from .methods.modification import Modification

    _args.structure(structure)
    _args.instance(modification, (Modification, Design), "modification",
                   "a Modification (Method 1) or a Design (Method 3)")
    dof = _args.dof(structure, dof)
    dps = _args.dps(dps)
    w = as_rational(w, "excitation frequency w", positive=True)
    resp = response if response is not None else modification.response(structure, w)
    N = structure.N
    e_k = [0] * N
    e_k[dof - 1] = 1
    resp_k = modification.response(structure.with_load(e_k), w)
    if resp_k.Delta != resp.Delta:  # pragma: no cover - Delta does not depend on the load
        raise ArithmeticError("Delta depends on the load")
    deg = max([p.degree() for p in resp.g[:N] + resp_k.g[:N] if not p.is_zero] + [0])
    Gc, Hc = _coeff_matrix(resp.g[:N], deg), _coeff_matrix(resp_k.g[:N], deg)
    terms = _terms(structure, modification, w, rotor)
    numerators = [(name, base, _numerator(Hc, Gc, A0, A1)) for name, base, A0, A1 in terms]
    gk = to_flint(resp.g[dof - 1])
    den = to_flint(resp.Delta) * gk.derivative()
    lower = resp.lower
    out = []
    for cr in (roots if roots is not None else resp[dof].roots(dps)):
        if cr.cls == "cancelled":
            continue
        r = cr.root
        if r.multiplicity > 1:
            out.append(RootSensitivity(cr, (), True))
            continue
        if r.is_real:  # p - lower certified to dps digits, not from the dps-digit text (0 at p = -1 + 1e-24)
            pml = offset(r, lower, dps)
        else:
            with mpmath.workdps(dps + 10):
                pml = r.value - (mpmath.mpf(int(lower.numerator)) / int(lower.denominator))
        ders = tuple(_make(name, _certified_ratio(r, Nq, den, dps), base, pml, dps)
                     for name, base, Nq in numerators)
        out.append(RootSensitivity(cr, ders))
    return tuple(out)


def _terms(structure, modification, w, rotor):
    """[(name, base value, A0, A1)] with dZ/dq = A0 + p A1 (exact N x N, or None)."""
    N = structure.N
    out = []
    if hasattr(modification, "appendant"):
        a = modification.appendant
        if modification.fixed:
            raise NotSupportedError("sensitivities of a Method 3 design with fixed appendants")
        hosts = tuple(sorted(a.host_dofs))

        def on_host(dH):
            return _scatter(N, hosts, dH)
        out.append(("w", w, structure.M * (-2 * w), on_host(_dH(a, w, a.M * (-2 * w)))))
        if rotor is not None:
            out.append(("Omega", as_rational(rotor[1]), _omega_stiffness(rotor, structure), None))
        for name, v in a.scaled_values():
            if name in ("EI", "k"):
                dY = a.K * (1 / v)
            elif name in ("m0", "m"):
                dY = a.M * (-(w * w) / v)
            else:
                continue
            out.append((f"{name} of {a.name}", v, None, on_host(_dH(a, w, dY))))
        return out
    prop = modification.property
    if prop == "stiffness":
        out.append(("w", w, structure.M * (-2 * w), None))
    else:
        m, MD = structure.modification_matrix(modification.elements, "mass")
        out.append(("w", w, structure.M * (-2 * w), _scatter(N, m, MD) * (-2 * w)))
    if rotor is not None:
        out.append(("Omega", as_rational(rotor[1]), _omega_stiffness(rotor, structure), None))
    for n in modification.elements:
        e = structure.element(n)
        for name, v, dB in _property_derivatives(e, prop):
            A = _scatter(N, e.dofs, dB) * (-(w * w) if prop == "mass" else QQ(1))
            out.append((f"{name} of element {n}", v, A, A))  # (1 + p) dB
    return out

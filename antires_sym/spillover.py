"""Spill-over guard: the natural frequencies of a modified structure nearest each target, certified.

A design that makes a DOF antiresonant at w can move a natural frequency of
the modified structure close to w: the antiresonance is then useless in
practice (the neighbouring DOF, or the same DOF at w +/- a few %, resonate).
For a design -- values of the parameters of Method 1 groups (alpha, the
property scaled by 1 + alpha) and of Method 3 appendants (beta, the appendant
scaled by beta) -- this module encloses the natural frequencies of the
modified structure, the undamped symmetric pencil

    K(p) - lambda M(p),   K(p) = K0 + sum_i p_i dK_i,   M(p) = M0 + sum_i p_i dM_i,

(lambda = w_n^2; a Method 1 stiffness group adds dK = D, a mass group
dM = D, an appendant dK = E K_A E^T and dM = E M_A E^T on the host DOF and
its own interior DOF), and reports for each target w the resonances on
either side and the margin 100 (w_n - w) / w in percent.

Certified route (:meth:`Guard.margins`)
---------------------------------------
With tau > 0 (the mean of the targets' lambda), A(p) = K(p) + tau M(p) is
positive definite for a physical design, and the pencil M x = theta A x
has theta = 1 / (lambda + tau): the modes near the targets have theta near
1 / (2 tau), and a mode without mass (a rotation of a lumped beam) has
theta = 0 instead of an infinite lambda.  A float generalized eigensolver
(LAPACK, through SciPy) gives theta' (ascending) and X with X^T A X ~ I,
X^T M X ~ diag(theta').  Then, in Arb ball arithmetic, with the parameter
values as balls (a certified root's enclosure),

    C = X^T A(p) X,   B = X^T M(p) X,   f >= ||C - I||_2,   g >= ||B - diag(theta')||_2

(Frobenius norms, enclosed).  If f < 1, C is positive definite, so X is
nonsingular and the pencil (B, C) has the eigenvalues of (M, A) (congruence).
Weyl's inequality puts the i-th eigenvalue of B within g of theta'_i, and
Ostrowski's theorem (Horn & Johnson, Thm. 4.5.9) the i-th eigenvalue of
C^-1/2 B C^-1/2 at c_i times it, c_i in [1/(1 + f), 1/(1 - f)]:

    theta_i in [1/(1 + f), 1/(1 - f)] * [theta'_i - g, theta'_i + g],

index by index, for every parameter value in the balls.  That encloses every
natural frequency with its mode number (no eigenvalue is missed or counted
twice), and the least margin over all modes is enclosed from them.  The
accuracy is relative, about 1e-11 on the helicopter whatever its 10^10 lb/ft
interface spring does to the rest of the spectrum.  When f >= 1 or a
decision (a band edge) is not reached, X is recomputed in mpmath at more
digits (Cholesky of A, then a symmetric eigensolver) and checked the same way.

With ``fast=True`` (what ``antires search`` uses for its thousands of
designs) f and g are first bounded without Arb: the products are done in
float64 and their rounding errors bounded a priori (Higham's gamma_N bounds,
the exact errors of the float64 parts; :func:`_float_residuals`).  These
bounds are looser (about N u |X|^T |A| |X|, 4e-10 on the helicopter), so the
Arb check is still run whenever the margins or the modes beside a target
would come out with a relative radius above 2^-23.

Float fast path (:meth:`Guard.float_margins`)
---------------------------------------------
The same eigensolver alone, in float64: uncertified, labelled so
(``Spillover.certified`` is False), a few times faster.

What the guard needs from a host: the model (``structure.M``, ``.K``, the
element table for Method 1 groups, the DOF for appendants).  A host known
only by measured receptances has no M and K, and the guard says so
(:class:`~antires_sym.errors.NotSupportedError`).

Examples
--------
>>> from antires_sym.models import helicopter
>>> from antires_sym.methods.modification import Modification, antiresonance
>>> s, mod = helicopter(), Modification((12, 19))
>>> design = antiresonance(s, mod, 31, w=60, dps=20).best()
>>> sp = margins(s, [mod], [design], [60])
>>> m = sp.margins[0]
>>> m.below.text, m.above.text                   # rad/s, the modes on either side of 60
('31.305', '65.0851')
>>> sp.certified, m.percent.str(6, radius=False)  # the nearest is 8.48 % away, enclosed
(True, '8.47511')
>>> margins(s, [mod], [design], [60], band=10).rejected
True
"""

import math
from dataclasses import dataclass
from fractions import Fraction

import flint
import mpmath
import numpy as np
from sympy import QQ

from .display import Result
from .errors import InputError, InvalidValueError, NotSupportedError, PrecisionError
from .rational import as_rational

__all__ = ["Guard", "Pencil", "Resonance", "Margin", "Spillover", "margins", "float_margins", "REJECTED"]

REJECTED = "rejected: resonance within band"
"""The reason given for a design with a natural frequency within the band of a target."""

_PREC = 128
"""Bits of the Arb checks of a float eigenbasis (its entries are exact binary numbers)."""
_MP_DPS = (40, 80)
"""Digits of the mpmath eigenbases tried when the float one does not decide."""


def _qarb(q):
    """A QQ (or int) as an arb at the current precision."""
    return flint.arb(q if type(q) is flint.fmpq else flint.fmpq(int(q.numerator), int(q.denominator)))


def _mpf_arb(x):
    """An mpmath mpf as an exact arb (mantissa and exponent, no rounding)."""
    man, exp = x.man_exp
    man = int(man)
    if not man:
        return flint.arb(0)
    return flint.arb(flint.fmpz(-man if x < 0 else man)) * flint.arb(2) ** int(exp)


def _value_arb(v, what):
    """A parameter value as an arb ball that contains it.

    Accepts a certified root (``ClassifiedRoot`` / ``Root``: its enclosure), an
    arb or a real acb ball, a rational-like (exact), an mpmath mpf or a float
    (each exactly the binary number it is).
    """
    root = getattr(v, "root", v)
    if hasattr(root, "enclosure") and hasattr(root, "is_real"):
        if not root.is_real:
            raise InvalidValueError(f"{what} = {root.text} is not real: not a design")
        if root.exact is not None:
            return _qarb(root.exact)
        return flint.arb(root.enclosure.real)
    if isinstance(v, flint.arb):
        return flint.arb(v)
    if isinstance(v, flint.acb):
        if not (v.imag.is_zero() and v.imag.is_exact()):
            raise InvalidValueError(f"{what} = {v} is not real: not a design")
        return flint.arb(v.real)
    if isinstance(v, mpmath.mpf):
        if not mpmath.isfinite(v):
            raise InvalidValueError(f"{what} must be finite, got {v}")
        return _mpf_arb(v)
    if isinstance(v, float):
        if v != v or v in (float("inf"), float("-inf")):
            raise InvalidValueError(f"{what} must be finite, got {v!r}")
        return _mpf_arb(mpmath.mpf(v))
    return _qarb(as_rational(v, what))


def _arb_text(x, digits=6):
    """Decimal text of an arb's midpoint, ``digits`` significant digits."""
    if not x.is_finite():
        return "inf"
    man, exp = x.mid().man_exp()
    with mpmath.workdps(digits + 10):
        v = mpmath.mpf((int(man), int(exp))) if int(man) else mpmath.mpf(0)
    return mpmath.nstr(v, digits)


# -- the modified pencil -------------------------------------------------------------------

def _group_kind(g):
    """("alpha", lower bound) for a Method 1 group, ("beta", 0) for an appendant."""
    from .methods.appendant import Appendant
    from .methods.design import Design
    from .methods.modification import Modification

    if isinstance(g, Modification):
        return "alpha", QQ(-1)
    if isinstance(g, (Design, Appendant)):
        return "beta", QQ(0)
    raise InputError(f"a parameter group is a Modification (Method 1), a Design or an Appendant "
                     f"(Method 3), got {type(g).__name__}")


def _sparse(A, rows):
    """{(i, j): q} of the nonzero entries of the small exact matrix A on global ``rows``."""
    out = {}
    for a, row in enumerate(A.to_list()):
        for b, v in enumerate(row):
            if v != 0:
                key = (rows[a], rows[b])
                out[key] = out.get(key, QQ(0)) + v
    return out


class Pencil:
    """K(p) - lambda M(p) of a host with parameter groups (see the module docstring).

    Built by :meth:`Guard.pencil`.  ``N`` is the number of DOF of the modified
    structure: the host's, then the interior DOF of each appendant group in
    order, then those of the fixed appendants of Method 3 designs.

    Attributes
    ----------
    groups : tuple
    kinds : tuple of str
        ``"alpha"`` or ``"beta"`` per group.
    lower : tuple of QQ
        Realizable values are > lower (-1 for alpha, 0 for beta).
    N : int
    """

    def __init__(self, guard, groups):
        from .methods.appendant import Appendant, _designs
        from .methods.design import Design

        self.guard, self.groups = guard, tuple(groups)
        if not self.groups:
            raise InputError("a spill-over check needs at least one parameter group")
        s = guard.structure
        kinds = [_group_kind(g) for g in self.groups]
        self.kinds = tuple(k for k, _ in kinds)
        self.lower = tuple(b for _, b in kinds)
        N = s.N
        terms, fixed_parts = [], []
        for g in self.groups:
            if self.kinds[len(terms)] == "alpha":
                m, D = s.modification_matrix(g.elements, g.property)
                d = _sparse(D, [x - 1 for x in m])
                terms.append((d, {}) if g.property == "stiffness" else ({}, d))
                continue
            a = g.appendant if isinstance(g, Design) else g
            if isinstance(g, Design) and g.fixed:
                fixed_parts.extend(_designs(g.fixed))
            rows, N = self._appendant_rows(a, N)
            terms.append((_sparse(a.K, rows), _sparse(a.M, rows)))
        K0, M0 = {}, {}
        for a in fixed_parts:
            if not isinstance(a, Appendant):  # pragma: no cover - _designs returns appendants
                raise InputError(f"a fixed appendant is expected, got {a!r}")
            rows, N = self._appendant_rows(a, N)
            for dst, src in ((K0, a.K), (M0, a.M)):
                for key, v in _sparse(src, rows).items():
                    dst[key] = dst.get(key, QQ(0)) + v
        self.N, self.terms, self._extra0 = N, tuple(terms), (K0, M0)
        self._float = self._float_errors = self._stacks = None
        self._arb = {}
        self._rigid = None

    def _appendant_rows(self, a, N):
        """Global rows of the appendant's local DOF: boundary -> host DOF, interior -> new DOF."""
        s = self.guard.structure
        if a.damped:
            raise NotSupportedError(f"{a.name} is damped: natural frequencies of a damped structure "
                                    "(a quadratic eigenproblem) are not computed")
        loc = {}
        for l, h in a.boundary:
            loc[l] = s.dof_index(h)
        for l in a.interior:
            loc[l] = N
            N += 1
        return [loc[k] for k in range(1, a.n + 1)], N

    # -- the matrices at given values, float and Arb

    def _float_parts(self):
        if self._float is None:
            N, n = self.N, self.guard.structure.N
            K0, M0 = np.zeros((N, N)), np.zeros((N, N))
            K0[:n, :n], M0[:n, :n] = self.guard.float_matrices()
            for dst, src in zip((K0, M0), self._extra0):
                for (i, j), v in src.items():
                    dst[i, j] += float(v)
            terms = []
            for dK, dM in self.terms:
                pair = []
                for d in (dK, dM):
                    A = np.zeros((N, N))
                    for (i, j), v in d.items():
                        A[i, j] = float(v)
                    pair.append(A)
                terms.append(tuple(pair))
            self._float = (K0, M0, tuple(terms))
        return self._float

    def float_errors(self):
        """Entrywise upper bounds of |exact - float| for the parts of :meth:`float_matrices`.

        ``(E_K0, E_M0, ((E_dK_1, E_dM_1), ...))``, float64 arrays, each entry
        >= the distance from the exact rational entry to the float64 one that
        the float parts hold (computed exactly, rounded up); zero where both
        are zero.  These are what :func:`_float_residuals` needs to bound
        products with the exact matrices.
        """
        if self._float_errors is None:
            K0f, M0f, terms = self._float_parts()
            N, n = self.N, self.guard.structure.N
            E0 = []
            for which, (F, extra) in enumerate(zip((K0f, M0f), self._extra0)):
                E = np.zeros((N, N))
                E[:n, :n] = self.guard.float_errors()[which]
                for (i, j) in extra:  # an appendant's fixed part adds to host entries: recomputed there
                    host = self.guard.exact_lists()[which][i][j] if i < n and j < n else QQ(0)
                    E[i, j] = _excess(host + extra[(i, j)], F[i, j])
                E0.append(E)
            Et = []
            for (dK, dM), pair in zip(self.terms, terms):
                errs = []
                for d, F in zip((dK, dM), pair):
                    E = np.zeros((N, N))
                    for (i, j), v in d.items():
                        E[i, j] = _excess(v, F[i, j])
                    errs.append(E)
                Et.append(tuple(errs))
            self._float_errors = (E0[0], E0[1], tuple(Et))
        return self._float_errors

    def _float_stacks(self):
        """The float parts and their errors with K and M stacked (shape (2, N, N)), for :func:`_float_residuals`.

        ``(P0, |P0|, E0, ((P_i, |P_i|, E_i), ...))``.
        """
        if self._stacks is None:
            K0f, M0f, terms = self._float_parts()
            EK0, EM0, eterms = self.float_errors()
            P0 = np.stack([K0f, M0f])
            parts = tuple((P, np.abs(P), np.stack(e)) for P, e in
                          ((np.stack(t), e) for t, e in zip(terms, eterms)))
            self._stacks = (P0, np.abs(P0), np.stack([EK0, EM0]), parts)
        return self._stacks

    def float_matrices(self, values):
        """(K(p), M(p)) in float64 at float ``values``."""
        K0, M0, terms = self._float_parts()
        K, M = K0.copy(), M0.copy()
        for v, (dK, dM) in zip(values, terms):
            K += v * dK
            M += v * dM
        return K, M

    def _arb_parts(self, prec):
        if prec not in self._arb:
            N, n = self.N, self.guard.structure.N
            with flint.ctx.workprec(prec):
                hK, hM = self.guard.exact_lists()
                parts = []
                for host, extra in zip((hK, hM), self._extra0):
                    rows = [[flint.arb(0)] * N for _ in range(N)]
                    for i in range(n):
                        rows[i][:n] = [_qarb(v) if v else flint.arb(0) for v in host[i]]
                    for (i, j), v in extra.items():
                        rows[i][j] += _qarb(v)
                    parts.append(flint.arb_mat(rows))
                terms = []
                for dK, dM in self.terms:
                    pair = []
                    for d in (dK, dM):
                        A = flint.arb_mat(N, N)
                        for (i, j), v in d.items():
                            A[i, j] = _qarb(v)
                        pair.append(A if d else None)
                    terms.append(tuple(pair))
            self._arb[prec] = (parts[0], parts[1], tuple(terms))
        return self._arb[prec]

    def arb_matrices(self, balls, prec=_PREC):
        """(K(p), M(p)) as Arb matrices that contain the exact matrices for every p in ``balls``."""
        K0, M0, terms = self._arb_parts(prec)
        with flint.ctx.workprec(prec):
            K, M = K0, M0
            for b, (dK, dM) in zip(balls, terms):
                if dK is not None:
                    K = K + dK * b
                if dM is not None:
                    M = M + dM * b
        return K, M

    def rigid_count(self):
        """The number of exactly zero eigenvalues (rigid-body modes) of K(p) - lambda M(p) for every p, exact.

        ker K(p) contains ker K0 and every ker dK_i together, whatever the parameter values: its
        dimension is at least N - rank([K0; dK_1; ...; dK_p]), decided over QQ (flint).  Computed
        once per pencil, on the first call (only when a mode's enclosure contains 0).
        """
        if self._rigid is None:
            N, n = self.N, self.guard.structure.N
            rows = [[QQ(0)] * N for _ in range(N)]
            hK = self.guard.exact_lists()[0]
            for i in range(n):
                rows[i][:n] = list(hK[i])
            for (i, j), v in self._extra0[0].items():
                rows[i][j] += v
            stack = [r for r in rows if any(r)]
            for dK, _ in self.terms:
                extra = {}
                for (i, j), v in dK.items():
                    extra.setdefault(i, [QQ(0)] * N)[j] = v
                stack.extend(r for r in extra.values() if any(r))
            if not stack:
                self._rigid = N
            else:
                A = flint.fmpq_mat([[flint.fmpq(int(v.numerator), int(v.denominator)) for v in r] for r in stack])
                self._rigid = N - A.rank()
        return self._rigid

    def values(self, values):
        """The parameter values as Arb balls, checked: one per group, realizable (decided on the balls)."""
        values = tuple(values)
        if len(values) != len(self.groups):
            raise InputError(f"{len(values)} parameter values for {len(self.groups)} parameter groups")
        out = []
        with flint.ctx.workprec(_PREC):
            for i, (v, kind, low) in enumerate(zip(values, self.kinds, self.lower), start=1):
                b = _value_arb(v, f"{kind} of group {i}")
                if not b.is_finite():
                    raise InvalidValueError(f"{kind} of group {i} is not finite: {b}")
                if not b > _qarb(low):
                    raise InvalidValueError(
                        f"{kind} of group {i} = {_arb_text(b, 12)} is not realizable ({kind} > {low} is "
                        f"required, decided on its enclosure {b.str(5, radius=True)}): no modified structure")
                out.append(b)
        return tuple(out)


# -- the results ---------------------------------------------------------------------------

@dataclass(frozen=True)
class Resonance:
    """One natural frequency of the modified structure.

    Attributes
    ----------
    mode : int
        Mode number, 1 for the lowest (rigid-body modes included), counted
        with multiplicity.
    lam, omega : flint.arb or float
        lambda = w_n^2 and w_n (rad/s): Arb balls that contain the true values
        (certified route), or floats (the float fast path).
    margin : flint.arb or float
        100 (w_n - w) / w in percent, signed (negative: below the target).
    """

    mode: int
    lam: object
    omega: object
    margin: object

    @property
    def certified(self):
        return isinstance(self.omega, flint.arb)

    @property
    def text(self):
        """w_n, rad/s, six significant digits; "0" for a proven rigid-body mode (exactly 0)."""
        if self.certified and self.omega.is_exact() and self.omega.is_zero():
            return "0"
        return _arb_text(self.omega) if self.certified else f"{self.omega:.6g}"

    @property
    def margin_float(self):
        return float(self.margin.mid()) if self.certified else float(self.margin)


@dataclass(frozen=True)
class Margin:
    """The resonances on either side of one target frequency w.

    Attributes
    ----------
    w : QQ
        The target, rad/s.
    below, above : Resonance or None
        The natural frequency just below w and just above it (None when there
        is none on that side).
    percent : flint.arb or float
        min over every mode of abs(margin), percent: an Arb ball that contains
        the least distance to any natural frequency (certified), or a float.
    """

    w: object
    below: Resonance
    above: Resonance
    percent: object

    @property
    def nearest(self):
        """The nearer of ``below`` and ``above`` (by the midpoints of their margins)."""
        sides = [r for r in (self.below, self.above) if r is not None]
        return min(sides, key=lambda r: abs(r.margin_float)) if sides else None

    @property
    def percent_float(self):
        return float(self.percent.mid()) if isinstance(self.percent, flint.arb) else float(self.percent)

    def within(self, band):
        """Is a natural frequency within +/- ``band`` % of w?  True, False, or None (undecided).

        Decided on the enclosure (certified) or on the float (fast path).
        """
        band = as_rational(band, "band (percent)")
        if not isinstance(self.percent, flint.arb):
            return self.percent <= float(band)
        with flint.ctx.workprec(_PREC):
            b = _qarb(band)
            if self.percent <= b:
                return True
            if self.percent > b:
                return False
        return None


@dataclass(frozen=True, repr=False)
class Spillover(Result):
    """The spill-over check of one design: a :class:`Margin` per target.

    Attributes
    ----------
    values : tuple
        The design's parameter values as given.
    margins : tuple of Margin
        In the order of the targets.
    band : QQ or None
        The band (percent) asked for.
    certified : bool
        True for the Arb route, False for the float fast path.
    undecided : bool
        A margin could not be separated from the band edge by the enclosures
        (rejected conservatively).
    modes : tuple of Resonance
        Every natural frequency of the modified structure with positive
        theta (all but the modes without mass), ascending, ``margin`` None.
    """

    values: tuple
    margins: tuple
    band: object = None
    certified: bool = True
    undecided: bool = False
    modes: tuple = ()

    @property
    def rejected(self):
        """True when ``band`` is given and a natural frequency lies within it of a target."""
        if self.band is None:
            return False
        return self.undecided or any(m.within(self.band) for m in self.margins)

    @property
    def reason(self):
        """:data:`REJECTED` (with "undecided at the band edge" when so), or ""."""
        if not self.rejected:
            return ""
        return REJECTED + (" (undecided at the band edge: rejected conservatively)" if self.undecided else "")

    @property
    def worst(self):
        """The :class:`Margin` with the least percent."""
        return min(self.margins, key=lambda m: m.percent_float)

    def _summary(self):
        worst = f"least margin {self.worst.percent_float:.4g} %" if self.margins else "no targets"
        band = f", band {self.band} %" if self.band is not None else ""
        return f"{worst}{band}" + (" REJECTED" if self.rejected else "") + ("" if self.certified else " (float)")

    def _rows(self):
        rows = []
        for m in self.margins:
            row = {"w (rad/s)": m.w, "below (rad/s)": None if m.below is None else m.below.text,
                   "above (rad/s)": None if m.above is None else m.above.text, "margin %": m.percent_float,
                   "within band": False if self.band is None else m.within(self.band)}
            rows.append(row)
        return rows

    def to_dict(self, digits=6):
        """JSON-ready: per target w, the modes below and above, the margin and its radius."""
        def res(r):
            if r is None:
                return None
            out = {"mode": r.mode, "omega": r.text, "margin_percent": f"{r.margin_float:.{digits}g}"}
            if r.certified:
                out["omega_radius"] = f"{float(r.omega.rad()):.3g}"
            return out

        from ._numbers import numbers_in

        return numbers_in({"certified": self.certified, "band": None if self.band is None else str(self.band),
                "rejected": self.rejected, "reason": self.reason,
                "targets": [{"w": str(m.w), "below": res(m.below), "above": res(m.above),
                             "margin_percent": f"{m.percent_float:.{digits}g}",
                             **({"margin_radius": f"{float(m.percent.rad()):.3g}"}
                                if isinstance(m.percent, flint.arb) else {})}
                            for m in self.margins]})


# -- the guard -----------------------------------------------------------------------------

class Guard:
    """The host's matrices, converted once, for the spill-over checks of many designs.

    Parameters
    ----------
    structure : Structure
        The host model (M and K are needed; a measured-receptance host without
        them raises NotSupportedError).

    Examples
    --------
    >>> from antires_sym.models import helicopter
    >>> from antires_sym.methods.modification import Modification
    >>> guard = Guard(helicopter())
    >>> sp = guard.margins([Modification((12, 19))], ["-0.76"], [60, 120])
    >>> [m.nearest.text for m in sp.margins]
    ['65.0971', '120.521']
    >>> guard.float_margins([Modification((12, 19))], [-0.76], [60]).margins[0].nearest.text
    '65.0971'
    """

    def __init__(self, structure):
        if getattr(structure, "M", None) is None or getattr(structure, "K", None) is None:
            raise NotSupportedError(
                "the spill-over guard needs the model's mass and stiffness matrices (M, K); a host known "
                "only by measured receptances has none")
        if structure.damped:
            raise NotSupportedError(f"{structure.name} is damped: natural frequencies of a damped structure "
                                    "(a quadratic eigenproblem) are not computed; the guard uses K and M")
        self.structure = structure
        self._lists = None
        self._float = self._float_errors = None

    def exact_lists(self):
        """(K, M) of the host as lists of QQ rows."""
        if self._lists is None:
            self._lists = (self.structure.K.to_list(), self.structure.M.to_list())
        return self._lists

    def float_matrices(self):
        """(K, M) of the host in float64 (copies are made by the pencils)."""
        if self._float is None:
            self._float = tuple(np.array([[float(v) for v in row] for row in A], dtype=float)
                                for A in self.exact_lists())
        return self._float

    def float_errors(self):
        """Entrywise upper bounds of |K - float(K)| and |M - float(M)| (see :meth:`Pencil.float_errors`)."""
        if self._float_errors is None:
            out = []
            for A, F in zip(self.exact_lists(), self.float_matrices()):
                E = np.zeros(F.shape)
                for i, row in enumerate(A):
                    for j, v in enumerate(row):
                        if v:
                            E[i, j] = _excess(v, F[i, j])
                out.append(E)
            self._float_errors = tuple(out)
        return self._float_errors

    def pencil(self, groups):
        """The :class:`Pencil` of the host with ``groups`` (Modification, Design or Appendant objects)."""
        return Pencil(self, groups)

    def margins(self, groups, values, targets, *, band=None, fast=False):
        """The certified spill-over check of one design.

        Parameters
        ----------
        groups : sequence
            The parameter groups: :class:`~antires_sym.methods.modification.Modification`
            (alpha), :class:`~antires_sym.methods.design.Design` or
            :class:`~antires_sym.methods.appendant.Appendant` (beta).
        values : sequence
            One value per group: a certified root (ClassifiedRoot/Root: its
            ball is used), an arb ball, a rational-like, an mpmath number or a
            float (exactly the binary number it is).
        targets : sequence of rational-like
            Target frequencies w, rad/s.
        band : rational-like, optional
            Percent; :attr:`Spillover.rejected` says whether a natural
            frequency lies within +/- band % of a target.
        fast : bool
            Bound the residuals of the eigenbasis from float64 products
            first (:func:`_float_residuals`), instead of Arb products: a few
            times faster and still certified, but the enclosures are only
            guaranteed tight (relative radius below 2^-23) for the margins and
            the modes on either side of each target; far from them (the
            highest modes) they may be wider than the Arb check's.  The Arb
            check is run when the float bounds are not tight.  The margins,
            which only the modes near the targets decide, are the same;
            ``antires search`` uses this.

        Returns
        -------
        Spillover

        Raises
        ------
        InvalidValueError
            A value that is not realizable (alpha <= -1, beta <= 0, not real).
        NotSupportedError
            A damped structure or appendant, or K + tau M not positive
            definite (a mode with neither mass nor stiffness).
        """
        pencil = groups if isinstance(groups, Pencil) else self.pencil(groups)
        return _certified(pencil, values, targets, band, fast)

    def float_margins(self, groups, values, targets, *, band=None):
        """The same check in float64 only: uncertified (``certified=False``), faster."""
        pencil = groups if isinstance(groups, Pencil) else self.pencil(groups)
        return _float(pencil, values, targets, band)


def margins(structure, groups, values, targets, *, band=None):
    """The certified spill-over check of one design; see :meth:`Guard.margins`.

    For many designs on one host make one :class:`Guard` and call its methods:
    the host's matrices are then converted once.
    """
    return Guard(structure).margins(groups, values, targets, band=band)


def float_margins(structure, groups, values, targets, *, band=None):
    """The float fast path of :func:`margins` (uncertified); see :meth:`Guard.float_margins`."""
    return Guard(structure).float_margins(groups, values, targets, band=band)


# -- the computations ----------------------------------------------------------------------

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


def _float(pencil, values, targets, band):
    ws, band = _targets(targets), _band(band)
    balls = pencil.values(values)  # the checks of the certified route
    K, M = pencil.float_matrices([float(b.mid()) for b in balls])
    tau = float(_tau(ws))
    theta, _ = _eigh(M, K + tau * M, pencil.guard.structure.name)
    # ascending lambda <-> descending theta (theta > 0); theta <= 0: no mass, lambda unbounded
    lam = sorted(1 / t - tau for t in theta if t > 0)
    modes = tuple(Resonance(k + 1, float(l), float(np.sqrt(max(l, 0.0))), None) for k, l in enumerate(lam))
    modes = _exact_rigid(pencil, modes)
    return Spillover(tuple(values), _margins_of(modes, ws), band, certified=False, modes=modes)


def _certified(pencil, values, targets, band, fast=False):
    ws, band = _targets(targets), _band(band)
    balls = pencil.values(values)
    tau = _tau(ws)
    K, M = pencil.float_matrices([float(b.mid()) for b in balls])
    theta, X = _eigh(M, K + float(tau) * M, pencil.guard.structure.name)
    quick = _float_modes(pencil, balls, tau, theta, X, ws) if fast else None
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
    if result is not None:
        exact = _exact_rigid(pencil, modes)
        if exact is not modes:
            modes, result = exact, _margins_of(exact, ws)
    if result is None:
        raise PrecisionError("the spill-over check could not certify the eigenbasis of the modified structure "
                             f"(||X^T A X - I|| >= 1 even at {_MP_DPS[-1]} digits)")
    undecided = band is not None and any(m.within(band) is None for m in result)
    return Spillover(tuple(values), result, band, certified=True, undecided=undecided, modes=modes)


def _exact_rigid(pencil, modes):
    """Modes whose enclosure of lambda contains 0, shown as the exact 0 where that is proven.

    K(p) has at least m = :meth:`Pencil.rigid_count` exact zero eigenvalues for every p.  The
    k-th enclosure contains the k-th eigenvalue (ascending), so the m zero eigenvalues lie in m
    enclosures that contain 0; when exactly m enclosures contain 0, these are they, and their
    lambda and w_n are exactly 0 (not a ball's midpoint such as 2.2e-6).  A float mode (the fast
    path) is set to 0.0 for the m values nearest 0.
    """
    if not modes:
        return modes
    certified = modes[0].certified
    if certified:
        at_zero = [i for i, r in enumerate(modes) if r.lam.contains(0)]
    else:
        at_zero = sorted(range(len(modes)), key=lambda i: abs(modes[i].lam))
    if certified and not at_zero:
        return modes
    m = pencil.rigid_count()
    if m == 0 or (certified and len(at_zero) != m):
        return modes
    zero = (flint.arb(0), flint.arb(0)) if certified else (0.0, 0.0)
    out = list(modes)
    for i in at_zero[:m]:
        out[i] = Resonance(modes[i].mode, zero[0], zero[1], modes[i].margin)
    return tuple(out)


def _margins_of(modes, ws):
    """A :class:`Margin` per target from the modes (ascending): neighbours and the least margin."""
    out = []
    for w in ws:
        if modes and modes[0].certified:
            with flint.ctx.workprec(_PREC):
                wq = _qarb(w)
                rs = [Resonance(r.mode, r.lam, r.omega, (r.omega - wq) * 100 / wq)
                      for r in modes if r.omega.is_finite()]
                pct = flint.arb.pos_inf()
                for r in rs:  # the least abs(margin) over every mode, enclosed
                    pct = pct.min(abs(r.margin))
        else:
            wf = float(w)
            rs = [Resonance(r.mode, r.lam, r.omega, 100 * (r.omega - wf) / wf) for r in modes]
            pct = min((abs(r.margin) for r in rs), default=float("inf"))
        below = [r for r in rs if r.margin_float < 0]
        above = [r for r in rs if r.margin_float >= 0]
        out.append(Margin(w, below[-1] if below else None, above[0] if above else None, pct))
    return tuple(out)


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


def _float_modes(pencil, balls, tau, theta, X, ws):
    """The modes and margins of :func:`_modes` with f and g bounded from float64 products.

    ``(modes, margins)`` by :func:`_float_residuals`; None when the bounds
    are not finite or not tight enough to report what the Arb check would:
    every margin (percent) and the modes on either side of each target must
    come out with a relative radius below :data:`_FLOAT_TIGHT` (their 6
    printed digits need 1e-6).  The caller then runs the Arb check.
    """
    fg = _float_residuals(pencil, balls, tau, theta, X)
    if fg is None or not fg[0] < _FLOAT_TIGHT:
        return None
    with flint.ctx.workprec(_PREC):
        th = [flint.arb(float(v)) for v in theta]
        modes = _enclosed(th, flint.arb(fg[0]), flint.arb(fg[1]), _qarb(tau))
        result = _margins_of(modes, ws) if modes else None
        if result is None:
            return None
        for m in result:
            balls = [m.percent] + [r.omega for r in (m.below, m.above) if r is not None]
            if not all(b.is_finite() and b.rad() < abs(b).lower() * _FLOAT_TIGHT for b in balls):
                return None
    return modes, result


def _enclosed(th, f, g, t):
    """Weyl-Ostrowski: theta_i in [1/(1+f), 1/(1-f)] [theta'_i - g, theta'_i + g], as modes (lambda, w)."""
    c = flint.arb(1 / (1 + f)).union(1 / (1 - f))  # Ostrowski's factor, [1/(1+f), 1/(1-f)]
    lam = []
    for v in reversed(th):  # descending theta = ascending lambda
        e = c * (v + flint.arb(0, g.upper()))  # theta_i, enclosed
        if not e > 0:  # theta may be 0 (a mode without mass: lambda unbounded) or < 0 (unstable)
            break
        lam.append(1 / e - t)
    return tuple(Resonance(k + 1, l, l.nonnegative_part().sqrt() if not l < 0 else flint.arb.nan(), None)
                 for k, l in enumerate(lam))


# -- the float64 bound of the residuals ------------------------------------------------------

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


def _excess(q, f):
    """A float64 >= |q - f| for a rational q and a float f: the exact difference, rounded up."""
    if not math.isfinite(f):
        return math.inf
    d = abs(Fraction(int(q.numerator), int(q.denominator)) - Fraction(f))
    x = float(d)
    return math.nextafter(x, math.inf) if Fraction(x) < d else x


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

"""The two exact routes to the host's receptance at each point of a sweep (package docstring): ``solve``
(:func:`_at`, Z(w) solved once per point) and ``pencil`` (:class:`_Pencil`, the entries as rational functions
of t built once, evaluated per point on the restricted host :class:`_Restricted`).
"""

from dataclasses import replace
from math import gcd, lcm

import flint
from sympy import QQ
from sympy.polys.matrices import DomainMatrix
from sympy.polys.matrices._dfm import DFM

from ..errors import InputError, NotSupportedError, ResonanceError, UnknownDOFError
from ..impedance import Receptance, solve
from ..methods.design import Design
from ..methods.modification import Modification
from .locus import LocusPoint


def _fixed(d):
    return [a[0] if isinstance(a, tuple) else a for a in d.fixed]


def _needed(structure, designs, w):
    """Every host DOF whose receptance column a design needs at w (for one elimination)."""
    need = []
    for d in designs:
        if isinstance(d, Modification):
            need.extend(d.matrix(structure, w)[0])
        else:
            need.extend(sorted(d.appendant.host_dofs))
            for a in _fixed(d):
                need.extend(a.host_dofs)
    return need


def _points(designs, dofs, x, w, responses, dps):
    """The LocusPoints of every (design, dof) from ``responses(design)`` (a response, or a note string)."""
    out = []
    for d in designs:
        resp = responses(d)
        if isinstance(resp, str):
            out.append([LocusPoint(x, w, (), resp) for _ in dofs])
            continue
        resp, pos = resp
        if not hasattr(resp, "__getitem__"):  # a damped structure: complex g_k, no real root to follow
            raise NotSupportedError("the structure is damped: x_k has complex coefficients and a real "
                                    "parameter cannot in general make it zero; sweep an undamped model, or use "
                                    "antires_sym.methods.damped.minimize_amplitude at each frequency")
        row = []
        for k in dofs:
            dr = resp[pos(k)]
            row.append(LocusPoint(x, w, (), "identically zero") if dr.identically_zero
                       else LocusPoint(x, w, dr.roots(dps)))
        out.append(row)
    return out


def _at(structure, designs, dofs, x, w, dps, receptance_options):
    """The LocusPoints of every (design, dof) at one frequency, the host solved once."""
    try:
        rc = Receptance(structure, w, **receptance_options)
        rc.prepare(_needed(structure, designs, w))
    except ResonanceError as exc:
        return [[LocusPoint(x, w, (), f"host resonance: {exc}") for _ in dofs] for _ in designs]

    def responses(d):
        try:
            return d.response(structure, w, receptance=rc), (lambda k: k)
        except ResonanceError as exc:
            return f"resonance: {exc}"
    return _points(designs, dofs, x, w, responses, dps)


# -- the pencil route: the host's receptance entries as rational functions, built once ------------

_PENCIL_MAX_N = 200
"""Largest model for which the pencil route is chosen (its set-up is N + 1 exact solves)."""


class _Pencil:
    """The receptance entries a sweep needs, as exact rational functions of one variable t.

    Along a frequency sweep Z = K - t M (t = w^2); along a rotor-speed sweep of
    a model with K(Omega) = K0 + Omega^2 K2 and w = n Omega,
    Z = K0 - t (n^2 M - K2) (t = Omega^2).  Either way Z(t) = A0 - t A1, so
    by Cramer's rule every entry of R(t) = Z(t)^-1 is adj(Z(t))_ij / det Z(t),
    polynomials of degree <= N - 1 and <= N: N + 1 exact solves at integer t
    and one exact Vandermonde solve give them (on the ``rows`` and ``cols``
    the designs and DOF need: R f and R[:, cols] on ``rows``).  A sweep point
    then costs len(rows) (1 + len(cols)) polynomial evaluations instead of a
    solve of Z, and the entries are the same rationals (exactly), so every
    root is the same as by a solve at that point.  ``coeffs`` holds
    picklable coefficient lists (the pencil goes to the workers).
    """

    def __init__(self, A0, A1, f, rows, cols, what):
        self.rows, self.cols, self.what = tuple(rows), tuple(cols), what
        N = A0.shape[0]
        # integer pencil L Z(t) = L A0 - t L A1 and load Lf f: adj(L Z) and det(L Z) have integer coefficients
        L = 1
        for A in (A0, A1):
            for row in A.to_list():
                for v in row:
                    L = lcm(L, int(v.denominator))
        Lf = 1
        for (v,) in f.to_list():
            Lf = lcm(Lf, int(v.denominator))
        self.scale = (QQ(L), QQ(L, Lf))  # R = L adj / det,  R f = (L / Lf) adj (Lf f) / det
        A0, A1, f = A0 * QQ(L), A1 * QQ(L), f * QQ(Lf)
        B = f.hstack(DomainMatrix.eye(N, QQ).extract(list(range(N)), [c - 1 for c in self.cols])) \
            if self.cols else f
        ridx = [r - 1 for r in self.rows]
        ts, values, t = [], [], 0
        while len(ts) < N + 1:  # integer points 0, 1, -1, 2, -2, ...; a singular Z(t) is skipped
            Z = A0 - A1 * QQ(t)
            det = Z.det()
            if det != 0:
                X = solve(Z, B, what=what).extract(ridx, list(range(B.shape[1]))).to_list()
                ts.append(QQ(t))
                values.append([det] + [det * v for row in X for v in row])  # integers: det(LZ) (LZ)^-1 B
            t = -t if t > 0 else 1 - t
        # the polynomials (degree <= N) through those values: one exact Vandermonde solve, integer results
        V = DomainMatrix([[tj ** i for i in range(N + 1)] for tj in ts], (N + 1, N + 1), QQ)
        C = solve(V, DomainMatrix(values, (N + 1, len(values[0])), QQ), what="the Vandermonde matrix").to_list()
        if any(c.denominator != 1 for row in C for c in row):  # pragma: no cover - Cramer's rule
            raise ArithmeticError("an adjugate of the integer pencil has a non-integer coefficient")
        content = 0  # common to every polynomial: dividing it out leaves every ratio to det Z(t) as it is
        for row in C:
            for v in row:
                content = gcd(content, int(v))
        self.coeffs = [[int(C[i][j]) // content for i in range(N + 1)] for j in range(len(values[0]))]
        self._C = None

    def at(self, t):
        """``(Y, c)`` at t: c R f and c R[:, cols] on ``rows`` (an exact flint.fmpq_mat, len(rows) x
        (1 + len(cols))), all over one denominator c (a flint.fmpq): R = Y / c.

        Every polynomial is evaluated at t = p / q homogeneously (times q^N),
        as one integer matrix-vector product in C; c is det Z(t) (so scaled),
        the receptance columns of Y are integers and R f's have the load's
        small denominator.  ResonanceError when det Z(t) = 0.
        """
        if self._C is None:
            self._C = flint.fmpz_mat(self.coeffs)
        C, (sR, sf) = self._C, self.scale
        p, q = int(t.numerator), int(t.denominator)
        d = C.ncols() - 1
        ps, qs = [1], [1]
        for _ in range(d):
            ps.append(ps[-1] * p)
            qs.append(qs[-1] * q)
        y = C * flint.fmpz_mat([[ps[i] * qs[d - i]] for i in range(d + 1)])
        det = y[0, 0]
        if det == 0:
            raise ResonanceError(f"{self.what} is singular: the structure resonates there")
        n, width = len(self.rows), 1 + len(self.cols)
        # R = sR y / det and R f = sf y / det: with c = det / sR, c R = y and c R f = (sf / sR) y
        ratio = flint.fmpq(int((sf / sR).numerator), int((sf / sR).denominator))
        Y = flint.fmpq_mat(n, width)
        for e in range(1, C.nrows()):
            i, j = divmod(e - 1, width)
            Y[i, j] = y[e, 0] * ratio if j == 0 else y[e, 0]
        return Y, flint.fmpq(det) / flint.fmpq(int(sR.numerator), int(sR.denominator))


class _Restricted:
    """The DOF ``rows`` of a structure, renumbered 1..n: what Methods 1 and 3 read of their host.

    x_k(p) for k in ``rows`` depends on the host only through R f and
    R[:, m] on those rows (m, the modified or boundary DOF, among them), so a
    response computed on this view equals, DOF for DOF, the response of the
    whole structure.  ``pos`` maps a DOF of the structure to its number here.
    """

    damped = False

    def __init__(self, structure, rows):
        self.base, self.rows = structure, tuple(rows)
        self.pos = {d: i + 1 for i, d in enumerate(self.rows)}
        self.N, self.name = len(self.rows), structure.name
        self.labels = tuple(structure.labels[d - 1] for d in self.rows)

    def dof_index(self, dof):
        if isinstance(dof, bool) or not isinstance(dof, int) or not 1 <= dof <= self.N:
            raise UnknownDOFError(f"DOF {dof!r} is not a DOF of the restricted {self.name}")
        return dof - 1

    def number(self, dof):
        """The number here of a DOF of a response on the whole structure (an appendant's interior DOF,
        numbered after the host's, keeps its place after the kept DOF)."""
        return self.pos[dof] if dof <= self.base.N else self.N + dof - self.base.N

    def element(self, number):
        return self.base.element(number)

    def modification_matrix(self, elements, prop):
        m, D = self.base.modification_matrix(elements, prop)
        return tuple(self.pos[d] for d in m), D

    def design(self, d):
        """``d`` with its appendants attached to the renumbered DOF (a Modification is unchanged)."""
        if isinstance(d, Modification):
            return d

        def moved(a):
            return replace(a, boundary=tuple((loc, self.pos[h]) for loc, h in a.boundary))
        fixed = tuple((moved(f[0]), f[1]) if isinstance(f, tuple) else moved(f) for f in d.fixed)
        return Design(moved(d.appendant), fixed)


class _Domain:
    domain = QQ


class _PointHost:
    """The host protocol on the restricted DOF at one point: ``response()``, ``columns(dofs)``, and
    ``scaled_columns(dofs)`` (the pencil's entries over their one denominator, for Method 1)."""

    Z = _Domain()

    def __init__(self, structure, w, cols, Y, c):
        self.structure, self.w, self.Y, self.c, self._X = structure, w, Y, c, None
        self._col = {c: j + 1 for j, c in enumerate(cols)}

    @staticmethod
    def _take(X, idx):
        n = X.nrows()
        A = flint.fmpq_mat(n, len(idx))
        for i in range(n):
            for a, j in enumerate(idx):
                A[i, a] = X[i, j]
        return DomainMatrix.from_rep(DFM(A, (n, len(idx)), QQ))

    def _idx(self, dofs):
        return [self._col[self.structure.rows[d - 1]] for d in dofs]

    @property
    def X(self):
        """[R f, R[:, cols]] on the rows (reduced fractions, made on first use: Method 3)."""
        if self._X is None:
            self._X = self.Y / self.c
        return self._X

    def response(self):
        return self._take(self.X, [0])

    def columns(self, dofs):
        return self._take(self.X, self._idx(dofs))

    def scaled_columns(self, dofs):
        """(c, c R f, c R[:, dofs]) as QQ and DomainMatrix: see :meth:`Modification.response`."""
        return QQ(int(self.c.p), int(self.c.q)), self._take(self.Y, [0]), self._take(self.Y, self._idx(dofs))


def _pencil_at(ctx, x, w):
    """The LocusPoints of every (design, dof) at one point by the pencil route."""
    view = ctx.view
    try:
        Y, c = ctx.pencil.at(w * w if ctx.variable == "w" else x * x)
    except ResonanceError:  # the words of a solve at that point (Receptance)
        what = f"Z(w) of {view.name} at w={w} rad/s"
        return [[LocusPoint(x, w, (), f"host resonance: {what} is singular: the structure resonates there")
                 for _ in ctx.dofs] for _ in ctx.designs]
    host = _PointHost(view, w, ctx.pencil.cols, Y, c)

    def responses(d):
        try:
            return view.design(d).response(view, w, receptance=host), view.number
        except ResonanceError as exc:
            return f"resonance: {exc}"
    return _points(ctx.designs, ctx.dofs, x, w, responses, ctx.dps)


def _rotor_pencil(factory, harmonic, Omega):
    """(A0, A1, f, structure) with Z(t) = A0 - t A1 at t = Omega^2, or None when K, M, f are not of that form."""
    s1, s2, s3 = (factory(Omega * c) for c in (1, 2, 3))
    if s1.damped or s2.M != s1.M or s3.M != s1.M or s2.f != s1.f or s3.f != s1.f:
        return None
    O2 = Omega * Omega
    K2 = (s2.K - s1.K) * (1 / (3 * O2))
    K0 = s1.K - K2 * O2
    if s3.K != K0 + K2 * (9 * O2):
        return None
    return K0, s1.M * (harmonic * harmonic) - K2, s1.f, s1


def _route(route, structure, designs, npoints):
    if route not in ("auto", "pencil", "solve"):
        raise InputError(f"unknown route {route!r}; choose auto, pencil or solve")
    possible = not structure.damped and structure.N <= _PENCIL_MAX_N
    if route == "pencil" and not possible:
        raise NotSupportedError(f"the pencil route needs an undamped model of at most {_PENCIL_MAX_N} DOF")
    return route == "pencil" or (route == "auto" and possible and npoints > 2 * (structure.N + 1))


def _pencil_and_view(structure, A0, A1, f, designs, dofs, w0):
    """The pencil of the entries a sweep needs (rows: the DOF asked for and those the designs touch) and
    the restricted structure each point's host shows."""
    need = set(_needed(structure, designs, w0))
    rows = sorted({k for k in dofs if k <= structure.N} | need)
    return _Pencil(A0, A1, f, rows, sorted(need), f"Z(w) of {structure.name}"), _Restricted(structure, rows)

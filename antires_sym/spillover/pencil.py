"""The pencil K(p) - lambda M(p) of a modified structure, exact, in float64 (with error bounds) and in Arb.

:class:`Pencil` holds the host's K and M with every parameter group's terms
(Method 1 groups, Method 3 appendants and their interior DOF); see
:mod:`antires_sym.spillover`.
"""

import functools
import math
from fractions import Fraction

import flint
import mpmath
import numpy as np
from sympy import QQ

from ..errors import InputError, InvalidValueError, NotSupportedError
from ..rational import as_rational
from ..roots.root import mid_text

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
    return mid_text(x, digits)  # nstr(mpf(mid)) at digits + 10, without the mpf


def _excess(q, f):
    """A float64 >= |q - f| for a rational q and a float f: the exact difference, rounded up."""
    if not math.isfinite(f):
        return math.inf
    return _excess_of(int(q.numerator), int(q.denominator), f)


@functools.lru_cache(maxsize=1 << 16)
def _excess_of(p, q, f):
    """:func:`_excess` of p/q (kept: a search's pencils share their element matrices' entries)."""
    d = abs(Fraction(p, q) - Fraction(f))
    x = float(d)
    return math.nextafter(x, math.inf) if Fraction(x) < d else x


def _group_kind(g):
    """("alpha", lower bound) for a Method 1 group, ("beta", 0) for an appendant."""
    from ..methods.appendant import Appendant
    from ..methods.design import Design
    from ..methods.modification import Modification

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
        from ..methods.appendant import Appendant, _designs
        from ..methods.design import Design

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
        self._float = self._float_errors = self._stacks = self._support = None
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

    def _float_support(self):
        """Where the terms of :meth:`_float_stacks` are not zero, for :func:`~.fast._float_residuals_many`.

        ``(index, (P0, |P0|, E0) there, ((P_i, |P_i|, E_i) there, ...))`` with ``index`` the
        (K or M, row, column) arrays of every entry at which some P_i, |P_i| or E_i is nonzero (the
        modified elements' DOF: 16 of the 2 x 44 x 44 on a helicopter element).  Elsewhere every sum
        of the residual bounds is its P0, |P0| or E0 term exactly (x + a 0 = x for a finite x that is
        not -0).  False when that does not hold: a term or P0 not finite, or a -0 in P0.
        """
        if self._support is None:
            P0, absP0, E0, terms = self._float_stacks()
            arrays = [P0, absP0, E0] + [x for t in terms for x in t]
            ok = bool(terms) and all(np.isfinite(x).all() for x in arrays) and \
                not (np.signbit(P0) & (P0 == 0)).any()
            if not ok:
                self._support = False
            else:
                index = np.nonzero(np.logical_or.reduce([x != 0 for t in terms for x in t]))
                self._support = (index, tuple(x[index] for x in (P0, absP0, E0)),
                                 tuple(tuple(x[index] for x in t) for t in terms))
        return self._support

    def float_matrices(self, values):
        """(K(p), M(p)) in float64 at float ``values``."""
        K0, M0, terms = self._float_parts()
        K, M = K0.copy(), M0.copy()
        for v, (dK, dM) in zip(values, terms):
            K += v * dK
            M += v * dM
        return K, M

    def float_matrices_many(self, values):
        """(K(p), M(p)) in float64 for each row of the float array ``values`` (shape (D, groups)): stacks
        (D, N, N), each entry formed as :meth:`float_matrices` forms it."""
        K0, M0, terms = self._float_parts()
        values = np.asarray(values, dtype=float).reshape(-1, len(terms))
        D = values.shape[0]
        K, M = K0[None], M0[None]  # broadcast: the first term's sums are new (D, N, N) arrays
        for i, (dK, dM) in enumerate(terms):
            v = values[:, i, None, None]
            K = K + v * dK
            M = M + v * dM
        if not terms:
            K, M = np.repeat(K0[None], D, axis=0), np.repeat(M0[None], D, axis=0)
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
        if self._rigid is None and not self._extra0[0]:
            # ker K(p) for all p = ker K0 n ker dK_1 n ...; with K0 the host's K padded by zeros, ker K0 is
            # ker K (the guard's, once per host) + the new DOF: its dimension less the rank of the dK_i on it
            N, n = self.N, self.guard.structure.N
            basis = [z + [flint.fmpq(0)] * (N - n) for z in self.guard.kernel()]
            basis += [[flint.fmpq(int(i == j)) for i in range(N)] for j in range(n, N)]
            rows = []
            for dK, _ in self.terms:
                by_row = {}
                for (i, j), v in dK.items():
                    by_row.setdefault(i, []).append((j, flint.fmpq(int(v.numerator), int(v.denominator))))
                for entries in by_row.values():
                    rows.append([sum((v * b[j] for j, v in entries), flint.fmpq(0)) for b in basis])
            rows = [r for r in rows if any(r)]
            self._rigid = len(basis) - (flint.fmpq_mat(rows).rank() if rows and basis else 0)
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

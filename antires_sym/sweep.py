"""Sweeps: the antiresonant parameter alpha*(w) or beta*(w) over a range of frequencies.

At each point of a sweep every design -- Method 1 modifications
(:class:`~antires_sym.methods.modification.Modification`) and Method 3 appendants
(:class:`~antires_sym.methods.design.Design`) -- gets its exact response from the
host's receptance at that frequency, and only the requested DOF's numerators
g_k are built, cancelled against Delta and their roots certified and
classified, as by :func:`~antires_sym.methods.modification.antiresonance` at that w.
The host's receptance comes by one of two exact routes:

``solve``
    Z(w) solved once per point (:class:`~antires_sym.impedance.Receptance`:
    R f and the columns every design touches, one elimination), shared by
    all designs and DOF.
``pencil``
    Z = A0 - t A1 along the sweep (t = w^2 for a frequency sweep; for a
    rotor-speed sweep with K(Omega) = K0 + Omega^2 K2 and w = n Omega,
    t = Omega^2 and A1 = n^2 M - K2), so the receptance entries the designs
    and DOF need are adj(Z(t))_ij / det Z(t), polynomials in t built once
    from N + 1 exact solves (:class:`_Pencil`); each point then evaluates
    them (one integer matrix-vector product) on the DOF it needs only, and
    the designs run on that restricted host (:class:`_Restricted`: x_k for
    the kept DOF depends on nothing else; Method 1 takes the entries over
    their one denominator, without a fraction per entry).  The same rationals, so the same
    roots, at a fraction of a solve's cost; chosen for undamped models of at
    most 200 DOF when a sweep has more than 2 (N + 1) points.

The points are independent: they run in batches on the executor of
:mod:`~antires_sym.executor` (serially by default, or on Dask with
``workers``/``scheduler``), and Ctrl-C keeps the points finished
(``Interrupted.loci``).  The exact structure (M, K over QQ) is built once for
a frequency sweep; a rotor-speed sweep without the pencil rebuilds it at each
Omega (the centrifugal stiffness depends on Omega).

The result, a :class:`Locus` per (design, DOF), is the locus of the roots in
the (w, p) plane: :meth:`Locus.table` (text), :meth:`Locus.to_dict` (JSON),
:func:`plot_locus` (matplotlib, object-oriented API).  A frequency at which the
host itself resonates (Z(w) singular) is kept in the locus with a note and no
roots.

Examples
--------
>>> from antires_sym.models import helicopter
>>> from antires_sym.methods.modification import Modification
>>> (locus,) = sweep(helicopter(), [Modification((12, 19))], 31, ["59", "60"], dps=6)
>>> [[r.text for r in p.realizable] for p in locus.points]
[['-0.993996', '-0.778979'], ['-0.993563', '-0.760253']]
"""

import time
from dataclasses import dataclass, replace
from math import gcd, lcm

import flint
import mpmath
from sympy import QQ
from sympy.polys.matrices import DomainMatrix
from sympy.polys.matrices._dfm import DFM

from . import executor
from .display import Result
from .errors import InputError, NotSupportedError, ResonanceError, UnknownDOFError
from .executor import ProgressBar
from .impedance import Receptance, solve
from .methods.design import Design
from .methods.modification import Modification
from .rational import as_rational

__all__ = ["LocusPoint", "Locus", "sweep", "sweep_rotor_speed", "frequencies", "ProgressBar", "plot_locus"]


def frequencies(start, stop, points):
    """``points`` exact rationals from ``start`` to ``stop`` inclusive, equally spaced.

    Examples
    --------
    >>> frequencies("40", "80", 5)
    [40, 50, 60, 70, 80]
    """
    a = as_rational(start, "start of the sweep", positive=True, bounded=True)
    b = as_rational(stop, "end of the sweep", positive=True, bounded=True)
    if isinstance(points, bool) or not isinstance(points, int) or points < 1:
        raise InputError(f"the number of sweep points must be an integer >= 1, got {points!r}")
    if points == 1:
        if a != b:  # one point cannot span start..stop: say so instead of dropping stop
            raise InputError(f"one sweep point cannot run from {a} to {b}: give 2 or more points (or start = stop)")
        return [a]
    if b <= a:
        raise InputError(f"the sweep must run upwards: start {a} >= stop {b}")
    return [a + (b - a) * QQ(i, points - 1) for i in range(points)]


@dataclass(frozen=True, repr=False)
class LocusPoint(Result):
    """The roots of g_k at one point of a sweep.

    Attributes
    ----------
    x : QQ
        The swept variable: w (rad/s), or Omega for a rotor-speed sweep.
    w : QQ
        The excitation frequency there (w = x, or w = n Omega).
    roots : tuple of ClassifiedRoot
        Every distinct root of g_k, classified (as :meth:`DofResponse.roots`).
    note : str
        Why there are no roots: ``"identically zero"`` (x_k = 0 for every
        parameter) or the resonance that stopped the solve; else ``""``.
    """

    x: object
    w: object
    roots: tuple
    note: str = ""

    @property
    def realizable(self):
        """The realizable antiresonances (alpha* > -1 or beta* > 0, Delta != 0)."""
        return tuple(r for r in self.roots if r.cls == "antiresonance")

    def _summary(self):
        good = ", ".join(r.text for r in self.realizable) or self.note or "no realizable antiresonance"
        return f"at {self.x}: {good}"

    def _row(self):
        return {"x": self.x, "w": self.w, "realizable": ", ".join(r.text for r in self.realizable),
                "roots": len(self.roots), "note": self.note}

    def to_dict(self):
        from .display import jsonable

        return {"x": jsonable(self.x), "w": jsonable(self.w), "note": self.note,
                "roots": [r.to_dict() for r in self.roots]}


@dataclass(frozen=True, repr=False)
class Locus(Result):
    """alpha*(w) or beta*(w) of one design and one DOF: a tuple of :class:`LocusPoint`.

    ``variable`` is ``"w"`` or ``"Omega"`` (then ``harmonic`` is n in w = n Omega),
    ``param`` is ``"alpha"`` (Method 1) or ``"beta"`` (Method 3).
    """

    variable: str
    param: str
    dof: int
    description: str
    points: tuple
    harmonic: int = None
    dps: int = 15
    bands: tuple = ()
    """Avoidance bands (LO, HI), rad/s (``sweep(avoid=...)``)."""
    in_band: tuple = ()
    """With bands: per point, per realizable root, the number of natural frequencies of that design in the
    bands (exact Sturm count; None when undecided at a band edge)."""

    def _summary(self):
        n = sum(bool(p.realizable) for p in self.points)
        return (f"{self.param}*({self.variable}) of DOF {self.dof}: {len(self.points)} points, "
                f"{n} with a realizable antiresonance")

    def _caption(self):
        return f"locus of {self.param}* for DOF {self.dof}: {self.description}"

    def _rows(self):
        xname = "w (rad/s)" if self.variable == "w" else "Omega (rad/s)"
        return [{xname: p.x, "w (rad/s)": p.w, f"{self.param}* (realizable)": ", ".join(r.text for r in p.realizable)
                 or p.note or "-", "other roots": sum(r.cls != "antiresonance" for r in p.roots)}
                for p in self.points]

    def table(self, realizable_only=False):
        """Plain-text table, one line per sweep point."""
        xname = "w (rad/s)" if self.variable == "w" else f"Omega (rad/s), w = {self.harmonic} Omega"
        import textwrap

        # the title wrapped to the 100 columns of every text table (a long description continues indented)
        title = textwrap.wrap(f"locus of {self.param}* for DOF {self.dof}: {self.description}", width=100,
                              subsequent_indent="    ", break_on_hyphens=False)
        lines = title + [f"  {xname:<24} {self.param}* (realizable antiresonances)" +
                         ("" if realizable_only else "   other roots of g_k")]
        if self.bands:
            lines.insert(len(title), "  [n]: natural frequencies of that design in " +
                         ", ".join(f"{lo}..{hi}" for lo, hi in self.bands) + " rad/s (exact count)")
        for i, p in enumerate(self.points):
            x = mpmath.nstr(mpmath.mpf(int(p.x.numerator)) / int(p.x.denominator), 8)
            counts = self.in_band[i] if self.bands else [None] * len(p.realizable)
            good = ", ".join(r.text + ("" if not self.bands else f" [{'?' if n is None else n}]")
                             for r, n in zip(p.realizable, counts)) or ("-" if not p.note else p.note)
            line = f"  {x:<24} {good}"
            if not realizable_only:
                other = {}
                for r in p.roots:
                    if r.cls != "antiresonance":
                        other[r.cls] = other.get(r.cls, 0) + 1
                if other:
                    line += "   " + ", ".join(f"{n} {c}" for c, n in sorted(other.items()))
            lines.append(line)
        return "\n".join(lines)

    def to_dict(self):
        """JSON-ready: the swept values (exact), roots with class and radius, every number a JSON number
        with its text (:func:`~antires_sym._numbers.numbers_in`)."""
        from ._numbers import numbers_in

        def root(r):
            v = r.root
            return {"value": v.text.replace(" ", "") if not v.is_real else v.text, "class": r.cls,
                    "realizable": r.realizable, "real": v.is_real, "multiplicity": v.multiplicity,
                    "radius": mpmath.nstr(v.radius, 3)}
        return numbers_in({
            "variable": self.variable, "harmonic": self.harmonic, "parameter": self.param, "dof": self.dof,
            "description": self.description, "dps": self.dps,
            "points": [{self.variable: str(p.x), "w": str(p.w), "note": p.note,
                        "realizable": [r.text for r in p.realizable], "roots": [root(r) for r in p.roots],
                        **({"in_band": list(self.in_band[i])} if self.bands else {})}
                       for i, p in enumerate(self.points)],
            **({"avoid": [[str(lo), str(hi)] for lo, hi in self.bands]} if self.bands else {}),
        })

    def plot(self, ax=None, **kw):
        """:func:`plot_locus` of this locus."""
        return plot_locus(self, ax=ax, **kw)


def _designs(designs):
    out = []
    for d in (designs if isinstance(designs, (list, tuple)) else [designs]):
        if isinstance(d, Modification) or isinstance(d, Design):
            out.append(d)
        elif type(d).__name__ == "Appendant":
            out.append(Design(d))
        else:
            raise InputError(f"a sweep takes Modification, Design or Appendant objects, got {type(d).__name__}")
    if not out:
        raise InputError("a sweep needs at least one design")
    return out


def _dofs(dofs):
    return list(dofs) if isinstance(dofs, (list, tuple)) else [dofs]


def _check_dofs(structure, designs, dofs):
    """Every DOF is a host DOF, or an interior DOF (numbered after the host's) of every design's appendants."""
    for k in dofs:
        if isinstance(k, bool) or not isinstance(k, int) or k < 1:
            raise UnknownDOFError(f"DOF {k!r} is not a DOF number (1-based)")
        for d in designs:
            extra = 0 if isinstance(d, Modification) else \
                sum(len(a.interior) for a in [d.appendant] + _fixed(d))
            if k > structure.N + extra:
                raise UnknownDOFError(f"DOF {k} is not a DOF of {structure.name} (DOF are 1..{structure.N}"
                                      + (f", and {structure.N + 1}..{structure.N + extra} inside the appendants"
                                         if extra else "") + ")")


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
    picklable coefficient lists (the pencil goes to Dask workers).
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


# -- the sweep, on the executor ------------------------------------------------------------

@dataclass(frozen=True)
class _Context:
    """What every batch of a sweep shares (sent to each Dask worker once)."""

    variable: str
    structure: object
    factory: object
    harmonic: int
    designs: tuple
    dofs: tuple
    xs: tuple
    dps: int
    max_megabytes: object
    pencil: object = None
    view: object = None


def _batch(ctx, indices):
    """[(point index, [[LocusPoint per DOF] per design])] of one batch of points (the executor's task)."""
    out = []
    for i in indices:
        x = ctx.xs[i]
        w = x if ctx.variable == "w" else ctx.harmonic * x
        if ctx.pencil is not None:
            out.append((i, _pencil_at(ctx, x, w)))
            continue
        s = ctx.structure if ctx.variable == "w" else ctx.factory(x)
        out.append((i, _at(s, list(ctx.designs), list(ctx.dofs), x, w, ctx.dps,
                           {"max_megabytes": ctx.max_megabytes})))
    return out


BATCH_POINTS = 25
"""Sweep points per batch (one task) when the sweep runs on Dask (serially: one point a batch)."""


def _route(route, structure, designs, npoints):
    if route not in ("auto", "pencil", "solve"):
        raise InputError(f"unknown route {route!r}; choose auto, pencil or solve")
    possible = not structure.damped and structure.N <= _PENCIL_MAX_N
    if route == "pencil" and not possible:
        raise NotSupportedError(f"the pencil route needs an undamped model of at most {_PENCIL_MAX_N} DOF")
    return route == "pencil" or (route == "auto" and possible and npoints > 2 * (structure.N + 1))


def _run(ctx, progress, workers, scheduler, batch_size, note):
    """Run the points of ``ctx`` on the executor; the points by (design, dof), in the order of xs."""
    n = len(ctx.xs)
    if isinstance(progress, bool):  # True: a notebook-aware bar, or plain lines off a terminal (progress.Bar)
        progress = ProgressBar(label="sweep", unit="points") if progress else None
    # serially one point a batch (progress and Ctrl-C per point), on Dask BATCH_POINTS (fewer round trips)
    size = batch_size or (BATCH_POINTS if (workers or scheduler) else 1)
    batches = [executor.Batch(f"x{ch[0]:06d}", ch) for ch in executor.chunks(range(n), size)]
    done, state = {}, {"points": 0, "started": time.monotonic()}

    def on_result(batch, rows):
        for i, row in rows:
            done[i] = row
            state["points"] += 1
            if progress is not None:
                x = ctx.xs[i]
                progress(state["points"], n, f"{ctx.variable} = {_dec(x)}  "
                                             f"{executor.eta(state['started'], state['points'], n - state['points'])}")

    def loci():
        idx = sorted(done)
        return [[[done[i][a][b] for i in idx] for b in range(len(ctx.dofs))] for a in range(len(ctx.designs))]

    from . import work
    from .errors import WorkLimitError

    try:
        # --max-seconds: checked between batches (executor.run ticks), the points finished kept
        with work.deadline(f"sweep of {n} points", progress=False):
            executor.run(_batch, ctx, batches, workers=workers, scheduler=scheduler, on_result=on_result, note=note)
    except (executor.Interrupted, WorkLimitError) as exc:
        exc.points = loci()
        raise
    finally:
        if hasattr(progress, "close"):  # a progress.Bar: its heartbeat stops with the run (also on an error)
            progress.close()
    return loci()


def _dec(q):
    return mpmath.nstr(mpmath.mpf(int(q.numerator)) / int(q.denominator), 6)


def _loci(pts, designs, dofs, variable, param_desc, harmonic, dps):
    return tuple(Locus(variable, "alpha" if isinstance(d, Modification) else "beta", k, param_desc(d),
                       tuple(pts[a][b]), harmonic, dps)
                 for a, d in enumerate(designs) for b, k in enumerate(dofs))


def sweep(structure, designs, dofs, ws, *, dps=15, progress=None, max_megabytes=None, workers=0, scheduler=None,
          batch_size=None, route="auto", note=None, avoid=()):
    """alpha*(w) / beta*(w) over the frequencies ``ws``: one :class:`Locus` per (design, DOF).

    Parameters
    ----------
    structure : Structure
        Built once and reused at every frequency.
    designs : Modification, Design or Appendant, or a sequence of them
        All share the host at each frequency.
    dofs : int or sequence of int
        The DOF to make antiresonant (1-based).
    ws : sequence of rational-like
        Excitation frequencies, rad/s (see :func:`frequencies`).
    dps : int
        Digits of the certified roots.
    progress : callable or bool, optional
        ``progress(i, n, text)`` after each frequency (e.g. :class:`ProgressBar`);
        ``True``: a bar (tqdm.auto: a widget in a notebook) or plain lines off a terminal.
    max_megabytes : float, optional
        Passed to each :class:`Receptance` (large exact models).
    workers, scheduler : optional
        Where the points run (:func:`antires_sym.executor.run`): 0 (default)
        serially in this process, N a local Dask cluster of N workers, or a
        scheduler address; points go in batches of :data:`BATCH_POINTS`.
    route : {"auto", "pencil", "solve"}
        ``"solve"``: the host solved at each point.  ``"pencil"``: the
        receptance entries the designs and DOF need, as exact rational
        functions of w^2 built once (:class:`_Pencil`, N + 1 solves), then
        evaluated at each point -- the same rationals.  ``"auto"``: the pencil
        for an undamped model of at most 200 DOF when there are more than
        2 (N + 1) points.
    avoid : sequence of (LO, HI) or "LO:HI", optional
        Avoidance bands, rad/s: each realizable root gets the number of
        natural frequencies of its design in them (``Locus.in_band``, an
        exact Sturm count: :mod:`antires_sym.multi.resonance`).

    Returns
    -------
    tuple of Locus
        In the order (design 0, dof 0), (design 0, dof 1), ..., (design 1, dof 0), ...

    Raises
    ------
    antires_sym.executor.Interrupted
        On Ctrl-C; ``exc.loci`` holds the loci of the points finished.
    """
    designs, dofs = _designs(designs), _dofs(dofs)
    ws = [as_rational(w, "excitation frequency w", positive=True) for w in ws]
    _check_dofs(structure, designs, dofs)
    pencil = view = None
    if ws and _route(route, structure, designs, len(ws)):
        pencil, view = _pencil_and_view(structure, structure.K, structure.M, structure.f, designs, dofs, ws[0])
    ctx = _Context("w", structure, None, None, tuple(designs), tuple(dofs), tuple(ws), dps, max_megabytes,
                   pencil, view)

    def describe(d):
        return f"{d.describe()} on {structure.name}"
    from .multi.targets import as_bands

    avoid = as_bands(avoid)
    loci = _run_loci(ctx, describe, progress, workers, scheduler, batch_size, note)
    if not avoid:
        return loci
    return tuple(_with_bands(L, structure, designs[i // len(dofs)], avoid) for i, L in enumerate(loci))


def _with_bands(locus, structure, design, bands):
    """The locus with the exact count of natural frequencies in ``bands`` at each realizable root."""
    from .errors import PrecisionError
    from .multi.resonance import Counter
    from .roots import refine
    from .spillover import Guard

    counter = Counter(Guard(structure).pencil([design]))
    out = []
    for p in locus.points:
        row = []
        for cr in p.realizable:
            r = cr.root

            def enclose(dps, r=r):
                rr = r if r.dps >= dps else refine(r, dps)
                return [flint.arb(rr.enclosure.real)]
            try:
                row.append(sum(counter.in_band(enclose, lo, hi, lambda w: False) for lo, hi in bands))
            except PrecisionError:
                row.append(None)
        out.append(tuple(row))
    return replace(locus, bands=bands, in_band=tuple(out))


def sweep_rotor_speed(factory, designs, dofs, Omegas, *, harmonic=2, dps=15, progress=None, max_megabytes=None,
                      workers=0, scheduler=None, batch_size=None, route="auto", note=None):
    """alpha*/beta* over rotor speeds Omega with w = harmonic x Omega (the rotor's n/rev forcing).

    ``factory(Omega)`` builds the structure at each Omega (e.g.
    :func:`~antires_sym.models.helicopter.helicopter`: the centrifugal
    stiffness depends on Omega); the host is solved once per Omega for all
    designs, or, by the pencil route (see :func:`sweep`), its entries are
    rational functions of Omega^2 when K(Omega) = K0 + Omega^2 K2 with M and f
    fixed (checked exactly at three speeds).  Returns one :class:`Locus` per
    (design, DOF), ``variable="Omega"``; the other parameters are those of
    :func:`sweep`.

    Examples
    --------
    >>> from antires_sym.models import helicopter
    >>> (locus,) = sweep_rotor_speed(helicopter, Modification((12, 19)), 31, ["30"], dps=6)
    >>> locus.points[0].w, [r.text for r in locus.points[0].realizable]
    (60, ['-0.993563', '-0.760253'])
    """
    if isinstance(harmonic, bool) or not isinstance(harmonic, int) or harmonic < 1:
        raise InputError(f"the harmonic n (w = n Omega) must be an integer >= 1, got {harmonic!r}")
    designs, dofs = _designs(designs), _dofs(dofs)
    Omegas = [as_rational(O, "rotor speed Omega", positive=True) for O in Omegas]
    first = factory(Omegas[0]) if Omegas else None
    if first is not None:
        _check_dofs(first, designs, dofs)
    pencil = view = None
    if Omegas and _route(route, first, designs, len(Omegas)):
        parts = _rotor_pencil(factory, harmonic, Omegas[0])
        if parts is None:
            if route == "pencil":
                raise NotSupportedError("the pencil route needs K(Omega) = K0 + Omega^2 K2 with M and f fixed")
        else:
            A0, A1, f, s1 = parts
            pencil, view = _pencil_and_view(s1, A0, A1, f, designs, dofs, harmonic * Omegas[0])
    ctx = _Context("Omega", None, factory, harmonic, tuple(designs), tuple(dofs), tuple(Omegas), dps,
                   max_megabytes, pencil, view)
    name = first.name if first is not None else ""

    # the model's name carries the first Omega ("helicopter (Omega=28 rad/s)"): name the swept range instead
    span = f"Omega = {min(Omegas)}..{max(Omegas)} rad/s" if len(Omegas) else ""
    name = _without_omega(name)

    def describe(d):
        return f"{d.describe()} on {name} (w = {harmonic} Omega, {span})"
    return _run_loci(ctx, describe, progress, workers, scheduler, batch_size, note)


def _pencil_and_view(structure, A0, A1, f, designs, dofs, w0):
    """The pencil of the entries a sweep needs (rows: the DOF asked for and those the designs touch) and
    the restricted structure each point's host shows."""
    need = set(_needed(structure, designs, w0))
    rows = sorted({k for k in dofs if k <= structure.N} | need)
    return _Pencil(A0, A1, f, rows, sorted(need), f"Z(w) of {structure.name}"), _Restricted(structure, rows)


def _run_loci(ctx, describe, progress, workers, scheduler, batch_size, note):
    """Run the sweep's points and group them into loci (also those finished before a Ctrl-C)."""
    from .errors import WorkLimitError

    try:
        pts = _run(ctx, progress, workers, scheduler, batch_size, note)
    except (executor.Interrupted, WorkLimitError) as exc:  # Ctrl-C, --max-seconds: the points finished
        exc.loci = _loci(exc.points, ctx.designs, ctx.dofs, ctx.variable, describe, ctx.harmonic, ctx.dps)
        raise
    return _loci(pts, ctx.designs, ctx.dofs, ctx.variable, describe, ctx.harmonic, ctx.dps)


def _without_omega(name):
    """A model name without its ``Omega=...`` part (a rotor sweep's models differ only there)."""
    import re

    return re.sub(r"\s*\(\s*Omega\s*=\s*[^()]*\)", "", name).strip() or name


def plot_locus(locus, *, ax=None, show_other=True, title=None, ylim="auto"):
    """The locus p*(x) as points: realizable antiresonances, and the other real roots of g_k.

    Matplotlib's object-oriented API only (a new ``Figure`` when ``ax`` is
    None; no pyplot, no global state).  Realizable antiresonances are filled
    green dots, non-realizable real roots grey rings, cancelled roots (also
    roots of Delta: the modified structure resonates) violet crosses; the
    realizable bound (alpha = -1 or beta = 0) is a dashed line and frequencies
    where the host resonates are thin red lines.

    ``ylim="auto"`` frames the realizable antiresonances and the bound (other
    roots far away are then outside the frame); ``None`` leaves matplotlib's
    limits; a pair sets them.  Returns the Axes.
    """
    import textwrap

    from .display import new_axes
    from .plots import COLORS

    ax = new_axes(ax, (8.0, 4.5))
    xs = {c: ([], []) for c in ("antiresonance", "non-realizable", "cancelled")}
    labelled = False
    for p in locus.points:
        x = float(p.x)
        if p.note and p.note != "identically zero":
            ax.axvline(x, color=COLORS["pole"], lw=0.6, alpha=0.6,
                       label=None if labelled else "resonance (no design there)")
            labelled = True
        for r in p.roots:
            if not r.root.is_real:
                continue
            xs[r.cls][0].append(x)
            xs[r.cls][1].append(float(r.value))
    a = xs["antiresonance"]
    bound = -1.0 if locus.param == "alpha" else 0.0
    if ylim == "auto" and a[1]:
        lo, hi = min(a[1] + [bound]), max(a[1] + [bound])
        pad = 0.08 * (hi - lo or 1.0)
        frame = (lo - pad, hi + pad)
    elif ylim not in ("auto", None):
        frame = tuple(ylim)
    else:
        frame = None

    def shown(ys):  # a legend lists only what is drawn inside the frame
        return bool(ys) and (frame is None or any(frame[0] <= y <= frame[1] for y in ys))

    ax.plot(a[0], a[1], "o", ms=4, color=COLORS["antiresonance"],
            label="realizable antiresonance" if shown(a[1]) else "_nolegend_")
    if show_other:
        n = xs["non-realizable"]
        ax.plot(n[0], n[1], "o", ms=4, mfc="none", color=COLORS["non-realizable"],
                label="non-realizable root" if shown(n[1]) else "_nolegend_")
        c = xs["cancelled"]
        ax.plot(c[0], c[1], "x", ms=5, color=COLORS["cancelled"],
                label="cancelled (root of Δ too)" if shown(c[1]) else "_nolegend_")
    ax.axhline(bound, ls="--", lw=0.8, color="black", label=f"realizable bound {locus.param} = {bound:g}")
    sym = {"alpha": "α", "beta": "β"}[locus.param]
    ax.set_ylabel(f"{sym}*  (x_{locus.dof} = 0)")
    ax.set_xlabel("excitation frequency ω (rad/s)" if locus.variable == "w"
                  else f"rotor speed Ω (rad/s), ω = {locus.harmonic}Ω")
    if title is None:
        title = f"{sym}* for DOF {locus.dof}: {locus.description}"
    ax.set_title("\n".join(textwrap.wrap(title, 90)), fontsize=9)  # titles fit the figure
    if frame is not None:
        ax.set_ylim(*frame)
    ax.legend(fontsize=8, loc="best")
    return ax

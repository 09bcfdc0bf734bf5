"""Check a float implementation against the exact engine (for pytest).

A user who writes their own float code for the paper's methods -- Leverrier
in float64, a bordered eigenproblem, a frequency sweep -- can call these
helpers from a test.  Each compares the float numbers with the exact ones
(rational coefficients, exact responses, certified roots) and returns a
:class:`Report`: one row per compared item with its error and its tolerance,
the worst row first in the printout, and ``assert_ok()`` to fail a test with
that printout.

Tolerances are ``C * eps * condition``: ``eps`` the float64 unit roundoff, C
a stated constant (``rtol`` overrides ``C * eps``), and ``condition`` a
stated condition number, printed in the report:

* coefficients and responses: the 2-norm condition number of the impedance
  the float route solves (Z(w) for coefficients, Z + p D at each sampled p
  for responses) -- a backward-stable solve loses at most that factor; for
  Method 3 plus that of the appendant's float Schur complement
  (:func:`data_condition`);
* roots: the condition of each root as a root of the exact polynomial g_k,
  kappa(r) = sum_i |c_i| |r|^i / (|r| |g_k'(r)|) (Wilkinson), times the data
  condition (:func:`data_condition`):
  a relative error delta in the coefficients moves a simple root by about
  kappa * delta relative.  A root of multiplicity m moves by about
  (delta * kappa_m)^(1/m) with kappa_m built from g_k^(m) (the m-th
  derivative); such roots get that looser tolerance.  Root errors are
  absolute below |p| = 1 (alpha and beta are relative changes of a design:
  an absolute error in p is an error relative to the base property).

The default C (100 n, n the size of the float problem) is a generous
multiple of the backward error of LU and QZ, which are backward stable: for
the bordered pencil and the direct solves the tolerance is a bound (to first
order).  Faddeev-LeVerrier in floating point is *not* backward stable: its
coefficients are sums of traces of A^k whose terms can be far larger than the
result, so their error is not bounded by C eps cond and can exceed it by
orders of magnitude (a random Method 3 case was seen 5.4e3 times over;
``tests/test_cross_check.py`` keeps such cases as explicit examples).  For
that route the same formula is a yardstick, not a bound: :class:`CrossCheck`
reports its disagreement (:attr:`CrossCheck.ok`, the printout) and
``assert_ok(stable_only=True)`` asserts only the backward-stable routes
(:data:`BACKWARD_STABLE`).  Violations are raised as ``AssertionError`` by
:meth:`Report.assert_ok` -- a test failure, not a package error, so pytest
shows the report.

Method 1 (:class:`~antires_sym.methods.modification.Modification`) and Method 3
(:class:`~antires_sym.methods.design.Design`) are both accepted as ``modification``.
"""

from dataclasses import dataclass

import flint
import mpmath
import numpy as np

from .engines import numeric, pencil
from .errors import ResonanceError
from .rational import as_rational
from .roots import isolate, to_flint

__all__ = ["Row", "Report", "CrossCheck", "check_coefficients", "check_response", "check_roots", "check_frequencies",
           "cross_check", "root_tolerance", "float_roots_leverrier", "polynomial_roots", "data_condition",
           "BACKWARD_STABLE"]

EPS = np.finfo(float).eps

#: The routes of :func:`cross_check` whose tolerance is a bound: backward-stable computations (QZ on the
#: bordered pencil; LU solves of Z + p D, and brentq on their signs).  The float Leverrier route is not
#: backward stable (module docstring): its disagreement is reported, never hidden, but it is no bug.
BACKWARD_STABLE = ("pencil", "brute-force roots", "brute-force response")


@dataclass(frozen=True)
class Row:
    """One compared item: ``error`` against ``tolerance`` (ratio <= 1 passes)."""

    where: str
    error: float
    tolerance: float
    exact: str = ""
    got: str = ""

    @property
    def ratio(self):
        if self.error == 0:
            return 0.0
        if self.tolerance == 0 or not np.isfinite(self.error):
            return float("inf")
        return float(self.error / self.tolerance)


@dataclass(frozen=True)
class Report:
    """The outcome of one check.

    Attributes
    ----------
    title : str
    rows : tuple of Row
    condition : str
        What the tolerance was scaled by, in words and numbers.
    """

    title: str
    rows: tuple
    condition: str = ""

    @property
    def ok(self):
        return all(r.ratio <= 1 for r in self.rows)

    @property
    def worst(self):
        """The row with the largest error / tolerance (None when nothing was compared)."""
        return max(self.rows, key=lambda r: r.ratio, default=None)

    @property
    def worst_error(self):
        w = self.worst
        return 0.0 if w is None else w.error

    def __str__(self):
        head = f"{self.title}: {'OK' if self.ok else 'FAILED'} ({len(self.rows)} compared"
        head += f"; {self.condition})" if self.condition else ")"
        if not self.rows:
            return head
        lines = [head, f"  {'where':<34} {'error':>10} {'tolerance':>10} {'ratio':>8}  exact / float"]
        for r in sorted(self.rows, key=lambda r: -r.ratio)[:12]:
            lines.append(f"  {r.where:<34} {r.error:>10.3g} {r.tolerance:>10.3g} {r.ratio:>8.2g}  "
                         f"{r.exact} / {r.got}")
        if len(self.rows) > 12:
            lines.append(f"  ... {len(self.rows) - 12} more rows within the ratios above")
        return "\n".join(lines)

    def assert_ok(self):
        """Raise AssertionError with the readable report when some row exceeds its tolerance."""
        if not self.ok:
            raise AssertionError(str(self))
        return self


def _fl(q):
    return float(q.numerator) / float(q.denominator) if abs(q.numerator) < 10**300 else float(
        mpmath.mpf(int(q.numerator)) / int(q.denominator))


def _coeffs(poly):
    """Ascending float coefficients of an exact Poly."""
    return np.array([_fl(c) for c in reversed(poly.rep.to_list())]) if not poly.is_zero else np.zeros(1)


def _float_D(structure, modification, w):
    """(N x N float D, size of the float problem) for Method 1 or Method 3."""
    if hasattr(modification, "appendant"):
        hosts, H = pencil.boundary_impedance(modification.appendant, w)
        D = np.zeros((structure.N, structure.N))
        idx = [h - 1 for h in hosts]
        D[np.ix_(idx, idx)] = H
        return D
    return pencil._scatter(structure, tuple(modification.elements), modification.property, w)


def _cond(A):
    return float(np.linalg.cond(A))


def data_condition(structure, modification, w):
    """The condition number that scales the accuracy of the float data of a route.

    Method 1: cond(Z(w)) (2-norm), what a backward-stable solve of the host
    loses.  Method 3 adds the float Schur complement H_BB = Y_BB - Y_BI
    Y_II^-1 Y_IB of the appendant: its error relative to ||H_BB|| is about
    eps cond(Y_II) ||Y|| / ||H_BB||, so that term is added.
    """
    kappa = _cond(numeric.impedance(structure, w))
    if hasattr(modification, "appendant"):
        a = modification.appendant
        wf = float(w)
        Y = np.array(a.K.to_Matrix(), dtype=float) - wf * wf * np.array(a.M.to_Matrix(), dtype=float)
        interior = [k - 1 for k in a.interior]
        if interior:
            _, H = pencil.boundary_impedance(a, w)
            nH = np.linalg.norm(H, 2)
            kappa += _cond(Y[np.ix_(interior, interior)]) * np.linalg.norm(Y, 2) / nH if nH else np.inf
    return kappa


def _dofs(resp, dofs, N):
    if dofs is None:
        return tuple(range(1, N + 1))
    return tuple(dofs)


def check_coefficients(structure, modification, w, float_response, *, dofs=None, rtol=None, condition=None,
                       response=None):
    """Float polynomial coefficients (Delta and g_k, ascending) against the exact ones.

    Parameters
    ----------
    structure : Structure
    modification : Modification or Design
    w : rational-like
        Excitation frequency.
    float_response : object with ``Delta`` (ascending) and ``g`` (N x (d + 1))
        e.g. ``Modification.response_float(...)``, or a ``(Delta, g)`` pair.
        Extra trailing float coefficients (a formal degree above the exact
        one) are compared with exact zeros.
    dofs : sequence of int, optional
        DOF whose g_k are compared (default all host DOF).
    rtol : float, optional
        Replaces C * eps (C = 100 n).
    condition : float, optional
        Replaces :func:`data_condition` (cond(Z(w)) for Method 1).

    Each polynomial's error is ||c_float - c_exact||_inf / ||c_exact||_inf (the
    largest exact g_k norm when g_k = 0): a normwise relative error.
    """
    w = as_rational(w, "excitation frequency w", positive=True)
    Delta, g = (float_response.Delta, float_response.g) if hasattr(float_response, "Delta") else float_response
    resp = response if response is not None else modification.response(structure, w)
    n = resp.formal_degree
    kappa = condition if condition is not None else data_condition(structure, modification, w)
    tol = (rtol if rtol is not None else 100 * n * EPS) * kappa
    items = [("Delta", resp.Delta, np.asarray(Delta))]
    items += [(f"g_{k}", resp.g[k - 1], np.asarray(g)[k - 1]) for k in _dofs(resp, dofs, structure.N)]
    gscale = max(np.max(np.abs(_coeffs(p))) for _, p, _ in items)
    rows = []
    for name, p, cf in items:
        ce = _coeffs(p)
        m = max(len(ce), len(cf))
        ce, cf = np.pad(ce, (0, m - len(ce))), np.pad(np.asarray(cf, dtype=complex).real
                                                    if np.isrealobj(cf) else cf, (0, m - len(cf)))
        scale = np.max(np.abs(ce)) or gscale
        err = float(np.max(np.abs(cf - ce)) / scale)
        rows.append(Row(name, err, tol, f"deg {len(ce) - 1}", f"{m} coeffs"))
    return Report(f"coefficients of {resp.description}", tuple(rows),
                  f"tol = {tol:.3g} = C eps x condition {kappa:.3g} (see data_condition)")


def check_response(structure, modification, w, func, params, *, dofs=None, rtol=None, condition=None,
                   response=None):
    """A float response function ``func(p) -> array (N,)`` against the exact x(p).

    ``params`` are read exactly (decimal text or floats through their repr);
    ``func`` receives them as floats.  A pole of the exact response (Delta(p) =
    0) is reported as a row with infinite error.  The tolerance at each p is
    C eps cond(Z + p D) (2-norm; for Method 3 plus the Schur complement's term
    of :func:`data_condition`), C = 100 N, unless ``rtol`` / ``condition``
    are given.  ``response``: the exact response, when already computed.
    """
    w = as_rational(w, "excitation frequency w", positive=True)
    resp = response if response is not None else modification.response(structure, w)
    Z = numeric.impedance(structure, w)
    D = _float_D(structure, modification, w)
    extra = data_condition(structure, modification, w) - _cond(Z)  # Method 3: the Schur complement's term
    ks = [k - 1 for k in _dofs(resp, dofs, structure.N)]
    rows = []
    for p in params:
        pq = as_rational(p, str(resp.param))
        pf = _fl(pq)
        kappa = condition if condition is not None else _cond(Z + pf * D) + extra
        tol = (rtol if rtol is not None else 100 * structure.N * EPS) * kappa
        try:
            exact = np.array([_fl(v) for v in resp.at(pq)])[: structure.N]
        except ResonanceError:
            rows.append(Row(f"{resp.param} = {pq} (pole)", float("inf"), tol))
            continue
        got = np.asarray(func(pf))[: structure.N]
        scale = np.max(np.abs(exact)) or 1.0
        err = np.abs(got[ks] - exact[ks]) / scale
        i = int(np.argmax(err))
        rows.append(Row(f"{resp.param} = {pf:.6g}, worst DOF {ks[i] + 1}", float(err[i]), tol,
                        f"{exact[ks[i]]:.6g}", f"{got[ks[i]]:.6g}"))
    return Report(f"response of {resp.description}", tuple(rows),
                  "tol = C eps x cond(Z + p D) at each p" if condition is None else f"condition {condition:.3g}")


def root_tolerance(root, poly, delta):
    """Tolerance for a float root matched to the exact ``root`` of ``poly``.

    ``delta`` is the relative accuracy of the float data; see the module
    docstring: max(1, |r|) * (delta * kappa_m(r))^(1/m).
    """
    m = root.multiplicity
    c = [mpmath.mpf(int(q.numerator)) / int(q.denominator) for q in reversed(poly.rep.to_list())]
    with mpmath.workdps(40):
        z = mpmath.mpc(root.value)
        az = abs(z)
        num = sum(abs(ci) * az**i for i, ci in enumerate(c))
        dm = mpmath.polyval(list(reversed(_derivative(c, m))), z) if m <= len(c) - 1 else 0
        if az == 0:  # an exact zero root: c_0..c_{m-1} = 0, perturbed by delta sum|c_i|, against c_m
            kappa = sum(abs(ci) for ci in c) / abs(c[m]) if c[m] else mpmath.inf
            return float(min(mpmath.mpf(1), (delta * kappa) ** (mpmath.mpf(1) / m)))
        kappa = mpmath.factorial(m) * num / (az**m * abs(dm)) if dm else mpmath.inf
        return float(max(1, az) * min(mpmath.mpf(1), (delta * kappa) ** (mpmath.mpf(1) / m)))


def _derivative(c, m):
    """Ascending coefficients of the m-th derivative."""
    for _ in range(m):
        c = [i * c[i] for i in range(1, len(c))]
    return c


def check_roots(structure, modification, w, dof, float_roots, *, rtol=None, condition=None,
                classes=None, dps=30, huge=None, response=None, estimates=None):
    """Float roots of g_dof against the certified exact roots, matched one to one.

    Parameters
    ----------
    float_roots : sequence of complex
        All the roots the float route found (with repetitions for multiple
        roots).
    classes : set of str, optional
        Compare only exact roots of these classes ("antiresonance",
        "non-realizable", "cancelled"); default all.
    huge : float, optional
        Float roots left unmatched with |p| above ``huge`` are reported as
        "infinite" (rounding of an infinite eigenvalue or of a vanishing
        leading coefficient) with error 0; below it they are failures.
        Default 1e6 max(1, largest exact root).
    estimates : sequence of float, optional
        The float route's own first-order error estimate for each float root
        (e.g. :attr:`antires_sym.engines.pencil.PencilRoots.errors`, eps times the
        eigenvalue condition number).  The tolerance of the exact root it is
        matched to becomes max(tolerance, 10 n estimate): a route is held to
        its own conditioning where that is worse than the polynomial's (a QZ
        eigenvalue can be worse conditioned than the same number as a root of
        g_k, e.g. at a cancelled root).

    Each exact root of multiplicity m is matched to its m nearest unmatched
    float roots (exact roots with the smallest tolerance first).
    """
    w = as_rational(w, "excitation frequency w", positive=True)
    resp = response if response is not None else modification.response(structure, w)
    dr = resp[dof]
    kappa = condition if condition is not None else data_condition(structure, modification, w)
    delta = (rtol if rtol is not None else 100 * resp.formal_degree * EPS) * kappa
    if dr.identically_zero:
        rows = tuple(Row(f"extra root {complex(z):.6g} (g = 0)", float("inf"), 0.0) for z in float_roots)
        return Report(f"roots of g_{dof}: identically zero", rows, f"delta = {delta:.3g}")
    exact = [r for r in dr.roots(dps) if classes is None or r.cls in classes]
    left = [complex(z) for z in float_roots]
    est = list(estimates) if estimates is not None else [0.0] * len(left)
    wide = 10 * (resp.formal_degree if resp.formal_degree else 1)
    pending = sorted(((root_tolerance(r.root, dr.g, delta), f"{r.text[:18]} ({r.cls})", r.root, r.text[:14])
                      for r in exact), key=lambda t: t[0])
    rows = _match(pending, left, est, wide)
    big = huge if huge is not None else 1e6 * max([1.0] + [abs(complex(r.root.value)) for r in exact])
    for z in left:
        if classes is not None and abs(z) < big:
            continue  # a root of an excluded class
        rows.append(Row(f"extra float root {z:.6g}", 0.0 if abs(z) >= big else float("inf"), 0.0, "-", f"{z:.6g}"))
    return Report(f"roots of g_{dof} ({resp.description})", tuple(rows),
                  f"tol = max(1,|r|) (delta kappa_m(r))^(1/m), delta = C eps x data condition = {delta:.3g}")


def _match(pending, left, est, wide, copies=1):
    """Match each exact root (multiplicity m) to its m * copies nearest unmatched float roots.

    ``pending`` holds ``(tolerance, where, root, text)``, the smallest
    tolerance first; the matched float roots are removed from ``left`` (and
    their estimates from ``est``); a row's tolerance is max(tolerance,
    wide * estimate).
    """
    rows = []
    for tol, where, root, text in pending:
        ze = complex(root.value)
        for _ in range(root.multiplicity * copies):
            if not left:
                # a root whose tolerance reaches max(1, |r|) cannot be resolved by float data at all
                # (delta kappa >= 1, e.g. a nearly vanishing leading coefficient): not a disagreement
                err = 0.0 if tol >= max(1.0, abs(ze)) else float("inf")
                rows.append(Row(f"{where} unmatched", err, tol, text, "-"))
                continue
            i = int(np.argmin([abs(z - ze) for z in left]))
            z, e = left.pop(i), est.pop(i)
            rows.append(Row(where, abs(z - ze), max(tol, wide * e), text, f"{z:.10g}"))
    return rows


def check_frequencies(structure, dof, float_zeros, estimates, *, input=None, variable="lambda", dps=30,
                      huge=None, response=None):
    """Float zeros of x_k(w) (or of the receptance R[dof, input]) against the exact ones, one to one.

    Every root of N_k = e_k^T adj(K - lambda M) f *before* cancellation --
    the antiresonances, the zeros at no real frequency and the cancelled pairs
    (:mod:`antires_sym.zeros`) -- must be matched by a float zero within its
    tolerance, and no float zero may be left over: a float route that does not
    cancel (a bordered pencil, a state-space transmission-zero routine) finds
    the antiresonances plus exactly the cancelled pairs.

    Parameters
    ----------
    float_zeros : sequence of complex
        lambda = w^2 (``variable="lambda"``), or s = i w (``variable="s"``,
        e.g. ``control.zeros`` of the state-space form): each exact lambda is
        then matched twice, by s = +-i sqrt(lambda), compared as lambda = -s^2.
    estimates : sequence of float
        The route's first-order error bound for each float zero (in its own
        variable): eps times the eigenvalue condition number times the scale
        of its pencil (:attr:`antires_sym.engines.pencil.PencilRoots.errors` for the
        bordered pencil).  The tolerance of a match is 10 n times it (n the
        size of the structure), in lambda: 2 |s| times it for s.
    huge : float, optional
        Unmatched float zeros above it are the rounding of infinite
        eigenvalues (error 0); default 1e6 times the largest exact |lambda|.
    """
    from .zeros import response as frequency_response

    x = response if response is not None else frequency_response(structure, dof, input=input)
    left = [complex(z) for z in float_zeros]
    est = [float(e) for e in estimates]
    if len(est) != len(left):
        raise ValueError(f"{len(est)} estimates for {len(left)} float zeros")
    copies = 1
    if variable == "s":
        est = [2 * abs(z) * e for z, e in zip(left, est)]
        left = [-(z * z) for z in left]
        copies = 2
    elif variable != "lambda":
        raise ValueError(f"variable must be 'lambda' or 's', got {variable!r}")
    wide = 10 * max(1, structure.N)
    if x.identically_zero:
        rows = tuple(Row(f"extra zero {z:.6g} (x_k = 0)", float("inf"), 0.0) for z in left)
        return Report(f"zeros of x_{dof}: identically zero", rows)
    pending = []
    for kind, poly in (("zero", x.numerator), ("cancelled", x.cancelled)):
        if poly.degree() > 0:
            pending += [(0.0, f"{r.text[:18]} ({kind})", r, r.text[:14]) for r in isolate(poly, dps)]
    exact = [abs(complex(r.value)) for _, _, r, _ in pending]
    rows = _match(pending, left, est, wide, copies)
    big = huge if huge is not None else 1e6 * max([1.0] + exact)
    for z in left:
        rows.append(Row(f"extra float zero {z:.6g}", 0.0 if abs(z) >= big else float("inf"), 0.0, "-", f"{z:.6g}"))
    return Report(f"zeros of {x.describe()}", tuple(rows), f"tol = {wide} x the route's own estimate")


def polynomial_roots(c, delta):
    """Roots of a float polynomial (ascending ``c``) whose coefficients are accurate to ``delta``.

    Trailing coefficients with |c_i| <= delta max |c| are indistinguishable
    from zero at that accuracy and are dropped before the companion-matrix
    solve: keeping a rounding-level leading coefficient would put a root near
    -c_{d-1}/c_d ~ 1/delta and, through the companion matrix's backward error
    (relative to the largest root), spoil the small roots by ~ eps/delta.
    """
    c = np.asarray(c)
    if c.size == 0 or not np.any(c):
        return np.array([], dtype=complex)
    big = np.max(np.abs(c))
    d = len(c) - 1
    while d > 0 and abs(c[d]) <= delta * big:
        d -= 1
    return np.polynomial.polynomial.polyroots(c[: d + 1]) if d > 0 else np.array([], dtype=complex)


def float_roots_leverrier(structure, modification, w):
    """The float Leverrier route of the engine (rank-reduced): a FloatResponse."""
    if hasattr(modification, "appendant"):
        return modification.response_float(structure, w)
    return modification.response_float(structure, w, reduce_rank=True)


def _method3_oracle(structure, appendant, w, beta):
    """Brute force for Method 3: the coupled host + beta * appendant system, one dense solve."""
    wf = float(w)
    Z = numeric.impedance(structure, wf)
    KA = np.array(appendant.K.to_Matrix(), dtype=float)
    Y = beta * (KA - wf * wf * np.array(appendant.M.to_Matrix(), dtype=float))
    N, n = structure.N, appendant.n
    pos = {loc - 1: host - 1 for loc, host in appendant.boundary}
    interior = [k - 1 for k in appendant.interior]
    glob = {loc: pos[loc] if loc in pos else N + interior.index(loc) for loc in range(n)}
    T = np.zeros((N + len(interior), N + len(interior)))
    T[:N, :N] = Z
    for a in range(n):
        for b in range(n):
            T[glob[a], glob[b]] += Y[a, b]
    f = np.zeros(N + len(interior))
    f[:N] = numeric._f(structure.f)[:, 0]
    return np.linalg.solve(T, f)[:N]


@dataclass(frozen=True)
class CrossCheck:
    """Disagreements of the float routes with the exact engine.

    ``reports`` maps a route ("leverrier", "pencil", "brute-force roots",
    "brute-force response") to its :class:`Report`; ``worst`` is the largest
    error / tolerance ratio over all of them, ``worst_error`` the largest
    absolute root error (parameter units) seen by any route.  ``ok``: every
    route within its tolerance; ``stable_ok``: every backward-stable route
    (:data:`BACKWARD_STABLE`) within its tolerance, which is a bound for them
    (the float Leverrier route's is not).
    """

    reports: dict

    @property
    def ok(self):
        return all(r.ok for r in self.reports.values())

    @property
    def stable_ok(self):
        return all(r.ok for k, r in self.reports.items() if k in BACKWARD_STABLE)

    @property
    def worst(self):
        return float(max((r.worst.ratio for r in self.reports.values() if r.worst is not None), default=0.0))

    @property
    def worst_error(self):
        return float(max((row.error for r in self.reports.values() for row in r.rows
                          if np.isfinite(row.error) and "response" not in r.title), default=0.0))

    def __str__(self):
        head = f"cross-check: {'OK' if self.ok else 'FAILED'}, worst error/tolerance = {self.worst:.3g}"
        if not self.ok and self.stable_ok:
            head += " (only routes that are not backward stable disagree: " + ", ".join(
                k for k, r in self.reports.items() if not r.ok) + ")"
        return "\n".join([head] + [f"[{k}]{'' if k in BACKWARD_STABLE else ' (not backward stable)'} {v}"
                                   for k, v in self.reports.items()])

    def assert_ok(self, stable_only=False):
        """Raise AssertionError with the printout when a route disagrees beyond its tolerance.

        ``stable_only=True``: only the backward-stable routes (:data:`BACKWARD_STABLE`) count; the
        others' disagreement stays in the printout and in :attr:`ok`.
        """
        if not (self.stable_ok if stable_only else self.ok):
            raise AssertionError(str(self))
        return self


def cross_check(structure, modification, w, dofs=None, *, dps=30, params=None):
    """The largest disagreement between exact, float Leverrier, pencil and brute force.

    For each DOF in ``dofs`` (default: all host DOF): the certified roots of
    g_k against the roots of the float Leverrier polynomials and against the
    finite eigenvalues of the bordered pencil (:mod:`~antires_sym.engines.pencil`)
    (Leverrier roots by :func:`polynomial_roots`, which drops leading
    coefficients below the stated accuracy);
    the real roots of x_k found by brentq on direct float solves
    (:mod:`~antires_sym.engines.numeric`'s matrices for Method 1; a coupled dense
    solve for Method 3), each bracketed between the midpoints to its
    neighbouring exact roots and poles, against the exact non-cancelled real
    roots of odd multiplicity; and the brute-force response at ``params``
    (default three values above the bound) against the exact one.

    Returns
    -------
    CrossCheck

    Examples
    --------
    >>> from antires_sym.models import helicopter
    >>> from antires_sym.methods.modification import Modification
    >>> c = cross_check(helicopter(), Modification((12, 19)), 60, dofs=(31,))
    >>> c.ok, c.worst < 1, c.worst_error < 1e-9
    (True, True, True)
    """
    w = as_rational(w, "excitation frequency w", positive=True)
    resp = modification.response(structure, w)
    ks = _dofs(resp, dofs, structure.N)
    lev = float_roots_leverrier(structure, modification, w)
    method3 = hasattr(modification, "appendant")
    kappa = data_condition(structure, modification, w)
    delta = 100 * resp.formal_degree * EPS * kappa
    reports = {}
    rows_l, rows_p, rows_b = [], [], []
    lo = float(resp.lower)
    for k in ks:
        if resp[k].identically_zero:
            continue
        rep = check_roots(structure, modification, w, k, polynomial_roots(lev.g[k - 1], delta), dps=dps,
                          condition=kappa, response=resp)
        rows_l += [Row(f"DOF {k}: {r.where}", r.error, r.tolerance, r.exact, r.got) for r in rep.rows]
        pr = pencil.method3(structure, modification.appendant, w, k) if method3 else \
            pencil.method1(structure, modification.elements, modification.property, w, k)
        rep = check_roots(structure, modification, w, k, pr.finite, dps=dps, condition=kappa, response=resp,
                          estimates=pr.errors)
        rows_p += [Row(f"DOF {k}: {r.where}", r.error, r.tolerance, r.exact, r.got) for r in rep.rows]
    reports["leverrier"] = Report("float Leverrier roots vs exact", tuple(rows_l), "see check_roots")
    reports["pencil"] = Report("bordered-pencil eigenvalues vs exact", tuple(rows_p), "see check_roots")
    # brute force: each real root of odd multiplicity is bracketed by the midpoints to its
    # neighbouring critical points (real roots of g_k and real poles of x_k), so the direct
    # float solve changes sign exactly once inside and brentq must find it there
    if not method3:
        Zf, Df = numeric.impedance(structure, w), numeric.modification_matrix(
            structure, tuple(modification.elements), modification.property, w)
        ff = numeric._f(structure.f)[:, 0]
    for k in ks:
        dr = resp[k]
        if dr.identically_zero:
            continue
        crit = sorted({float(r.root.value) for r in dr.roots(dps) if r.root.is_real}
                      | {float(p.value) for p in _real_roots(dr.denominator, dps)}
                      | ({0.0} if method3 else set()))  # the coupled solve is singular at beta = 0 (beta Y_II)
        for cr in dr.roots(dps):
            if not cr.root.is_real or cr.cls == "cancelled" or cr.root.multiplicity % 2 == 0:
                continue
            z = float(cr.root.value)
            i = crit.index(z)
            left = (crit[i - 1] + z) / 2 if i > 0 else z - max(1.0, abs(z))
            right = (crit[i + 1] + z) / 2 if i + 1 < len(crit) else z + max(1.0, abs(z))
            if method3:
                def y(p, k=k):
                    return _method3_oracle(structure, modification.appendant, w, p)[k - 1]
            else:
                def y(p, k=k):
                    return np.linalg.solve(Zf + p * Df, ff)[k - 1].real
            tol = root_tolerance(cr.root, dr.g, delta)
            found = _bracketed_root(y, left, right)
            if found is None:
                rows_b.append(Row(f"DOF {k}: {cr.text[:18]} no sign change", float("inf"), tol, cr.text[:14], "-"))
            else:
                rows_b.append(Row(f"DOF {k}: {cr.text[:18]}", abs(found - z), tol, cr.text[:14], f"{found:.12g}"))
    reports["brute-force roots"] = Report("brute-force (direct solves, brentq) vs exact real roots", tuple(rows_b),
                                          f"tol as check_roots, delta = {delta:.3g}")
    if params is None:  # three values above the bound, moved off the poles (exactly)
        params = []
        for p in ([lo + 0.5, lo + 1.25, lo + 3] if not method3 else ["0.5", "1", "2"]):
            p = as_rational(p)
            while to_flint(resp.Delta)(flint.fmpq(int(p.numerator), int(p.denominator))) == 0:
                p += as_rational("1/997")
            params.append(p)
    if method3:
        def func(p):
            return _method3_oracle(structure, modification.appendant, w, p)
    else:
        def func(p):
            return numeric.response(structure, tuple(modification.elements), modification.property, float(w), p)
    reports["brute-force response"] = check_response(structure, modification, w, func,
                                                     [as_rational(p) for p in params], dofs=ks, response=resp)
    return CrossCheck(reports)


def _real_roots(poly, dps):
    return [r for r in isolate(poly, dps) if r.is_real] if poly.degree() > 0 else []


def _bracketed_root(y, a, b):
    """The root of the scalar y in (a, b) by brentq, or None without a sign change."""
    import scipy.optimize

    try:
        ya, yb = y(a), y(b)
        if not ya * yb < 0:
            return None
        return scipy.optimize.brentq(y, a, b, xtol=1e-15, rtol=4 * EPS, maxiter=1000)
    except np.linalg.LinAlgError:  # exactly singular in float: the bracket met a pole
        return None
    except RuntimeError:  # brentq's iteration cap: finish by plain bisection on the float signs
        ya = y(a)
        for _ in range(200):
            m = (a + b) / 2
            if m in (a, b):
                break
            ym = y(m)
            if ym == 0:
                return m
            a, b, ya = (m, b, ym) if (ym > 0) == (ya > 0) else (a, m, ya)
        return (a + b) / 2

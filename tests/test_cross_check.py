"""Property-based cross-checks on random small structures (hypothesis).

* the exact engine equals SymPy's direct solve over QQ(alpha) / QQ(beta):
  equality of rational functions, compared with ==;
* the certified roots agree with the backward-stable float routes -- the
  bordered pencil (QZ) and brute-force direct solves (LU, brentq) -- within
  condition-scaled tolerances that bound their error
  (:func:`antires_sym.testing.cross_check`, ``assert_ok(stable_only=True)``);
  the float Leverrier route is not backward stable, so its disagreement is
  reported by the kit (and recorded in the stats), not asserted: a
  derandomized run of the full suite found a Method 3 case where its root was 5.4e3 times the
  tolerance off while the pencil agreed; a case of the same kind found here is kept
  as an explicit ``@example`` and as a test that the kit reports it;
* enclosures contain the roots recomputed at twice the precision;
* the classes are consistent with exact evaluation.

Strategies are in ``tests/strategies.py``; the number of examples comes from
its profile (``ANTIRES_HYPOTHESIS_PROFILE=ci`` by default).  Set
``ANTIRES_CROSS_CHECK_STATS=path.json`` to get the number of cases run and
the worst disagreements seen.
"""

import json
import os

import pytest
from hypothesis import assume, example, given
from hypothesis import strategies as st
from strategies import appendants, examples, frequencies, modifications, structures
from sympy import QQ
from sympy.polys.matrices import DomainMatrix

from antires_sym.errors import InputError, ResonanceError
from antires_sym.impedance import impedance
from antires_sym.methods.appendant import Appendant
from antires_sym.methods.design import Design, beta
from antires_sym.methods.modification import alpha
from antires_sym.model import Element, Structure
from antires_sym.roots import compare, isolate, to_flint
from antires_sym.testing import check_coefficients, cross_check

STATS = {"cases": {}, "worst_ratio": {}, "worst_error": {}}


def _record(test, ratio=None, error=None):
    STATS["cases"][test] = STATS["cases"].get(test, 0) + 1
    if ratio is not None:
        STATS["worst_ratio"][test] = max(STATS["worst_ratio"].get(test, 0.0), ratio)
    if error is not None:
        STATS["worst_error"][test] = max(STATS["worst_error"].get(test, 0.0), error)


@pytest.fixture(scope="module", autouse=True)
def _stats():
    yield
    path = os.environ.get("ANTIRES_CROSS_CHECK_STATS")
    if path:
        with open(path, "w") as fh:
            json.dump(STATS, fh, indent=2)


def _nonresonant(structure, w):
    Z = impedance(structure, w)
    return Z.det() != 0


@st.composite
def method1_cases(draw):
    s = draw(structures())
    w = draw(frequencies)
    assume(_nonresonant(s, w))
    return s, draw(modifications(s)), w


@st.composite
def method3_cases(draw):
    s = draw(structures(max_n=4, max_elements=3))
    w = draw(frequencies)
    assume(_nonresonant(s, w))
    a = draw(appendants(s))
    YII = a.partition(w)[0]
    assume(YII.shape[0] == 0 or YII.det() != 0)
    return s, Design(a), w


def _response(mod, s, w):
    try:
        return mod.response(s, w)
    except InputError:  # D = 0 or H_BB = 0 at this w: nothing to design
        assume(False)


def _direct(T, f, var):
    """Solve T(var) y = f over the field QQ(var), exactly."""
    K = QQ.frac_field(var)
    A = DomainMatrix([[K.from_sympy(v) for v in row] for row in T], (len(T), len(T)), K)
    b = DomainMatrix([[K.from_sympy(v)] for v in f], (len(f), 1), K)
    return K, A.lu_solve(b)


def _check_rational_functions(resp, K, y, N):
    D = K.from_sympy(resp.Delta.as_expr())
    assert D != K.zero
    for k in range(N):
        assert K.from_sympy(resp.g[k].as_expr()) / D == y.to_list()[k][0], f"DOF {k + 1}"


@given(method1_cases())
@examples(250)
def test_method1_equals_direct_solve_over_QQ_alpha(case):
    s, mod, w = case
    resp = _response(mod, s, w)
    m, Dm = mod.matrix(s, w)
    Z = impedance(s, w).to_Matrix()
    T = Z.copy()
    for a, i in enumerate(m):
        for b, j in enumerate(m):
            T[i - 1, j - 1] += alpha * Dm.to_Matrix()[a, b]
    K, y = _direct(T.tolist(), [v[0] for v in s.f.to_Matrix().tolist()], alpha)
    _check_rational_functions(resp, K, y, s.N)
    # and Delta is det(I + alpha G) = det(Z + alpha D) / det(Z), exactly
    detT = DomainMatrix([[K.from_sympy(v) for v in row] for row in T.tolist()], (s.N, s.N), K).det()
    assert K.from_sympy(resp.Delta.as_expr()) == detT / K.from_sympy(Z.det())
    assert resp.degree <= resp.rank <= resp.formal_degree
    _record("method1 exact == QQ(alpha) solve")


@given(method3_cases())
@examples(120)
def test_method3_equals_direct_solve_over_QQ_beta(case):
    s, d, w = case
    resp = _response(d, s, w)
    a = d.appendant
    N, nI = s.N, len(a.interior)
    Y = a.impedance(w).to_Matrix()
    glob = {}
    for loc, host in a.boundary:
        glob[loc - 1] = host - 1
    for j, loc in enumerate(a.interior):
        glob[loc - 1] = N + j
    Z = impedance(s, w).to_Matrix()
    T = [[(Z[i, j] if i < N and j < N else 0) for j in range(N + nI)] for i in range(N + nI)]
    for p in range(a.n):
        for q in range(a.n):
            T[glob[p]][glob[q]] += beta * Y[p, q]
    f = [v[0] for v in s.f.to_Matrix().tolist()] + [0] * nI
    K, y = _direct(T, f, beta)
    _check_rational_functions(resp, K, y, N + nI)
    _record("method3 exact == QQ(beta) solve")


def _cross(s, mod, w, test):
    c = cross_check(s, mod, w)
    ratio = c.worst
    if ratio > STATS["worst_ratio"].get(test, -1.0):
        route, rep = max(((k, r) for k, r in c.reports.items() if r.worst is not None),
                         key=lambda kr: kr[1].worst.ratio, default=(None, None))
        STATS.setdefault("worst_case", {})[test] = {
            "route": route, "row": str(rep.worst) if rep else None, "structure": repr(s), "w": str(w),
            "modification": repr(mod)}
    _record(test, ratio, c.worst_error)
    if not c.reports["leverrier"].ok:
        _record(test + ": leverrier beyond the yardstick")
    c.assert_ok(stable_only=True)  # pencil and brute force: backward stable, their tolerance is a bound
    return c


def _q(text):
    p, _, q = str(text).partition("/")
    return QQ(int(p), int(q or 1))


def _m(rows):
    return DomainMatrix([[_q(v) for v in row] for row in rows], (len(rows), len(rows[0])), QQ)


def _leverrier_unstable_case():
    """A Method 3 case (found by hypothesis, seed 1 of the thorough profile) where float Leverrier is
    7.7 times the kit's yardstick off at a cancelled root of g_4 (33.5922619 vs 33.592261904761904,
    error 2.6e-9), while the pencil agrees to 7e-15 (the first such case seen, 5.4e3 times off, came from a
    module set that no longer exists: hypothesis then mixed constants mined from the imported modules
    into its draws, see tests/strategies.py)."""
    z1, z3 = DomainMatrix.zeros((1, 1), QQ), DomainMatrix.zeros((3, 3), QQ)
    s = Structure(M=_m([["7/8", 0, 0, 0], [0, "11/8", 0, 0], [0, 0, "1/4", 0], [0, 0, 0, "5/8"]]),
                  K=_m([["55/4", 0, 0, 0], [0, "7/2", 0, 0], [0, 0, "27/8", 0], [0, 0, 0, "7/2"]]),
                  f=_m([[0], [0], [0], [1]]),
                  elements=(Element(1, (1,), _m([["27/2"]]), z1, (("k", QQ(1)),), "random"),
                            Element(2, (1, 2, 3), _m([[0, 0, 0], [0, "13/4", 0], [0, 0, 0]]), z3,
                                    (("k", QQ(1)),), "random")),
                  name="random 4-DOF structure")
    a = Appendant(_m([["1/4", 0, 0], [0, "3/4", 0], [0, 0, "213/7"]]), _m([["1/4", 0, 0], [0, "5/4", 1], [0, 1, 5]]),
                  ((1, 1), (2, 3), (3, 2)), name="random appendant", properties=(("k", QQ(1)), ("m", QQ(1))))
    return s, Design(a), QQ(17, 11)


@given(method1_cases())
@examples(150)
def test_method1_float_routes_agree_with_exact(case):
    s, mod, w = case
    _response(mod, s, w)
    _cross(s, mod, w, "method1 cross-check (leverrier, pencil, brute force)")
    # the float Leverrier coefficients: not backward stable, so C eps cond(Z) is a yardstick, not a bound:
    # recorded in the stats, not asserted
    rep = check_coefficients(s, mod, w, mod.response_float(s, w, reduce_rank=True))
    _record("method1 float coefficients", rep.worst.ratio if rep.worst else 0.0, rep.worst_error)


@given(method3_cases())
@example(case=_leverrier_unstable_case())
@examples(80)
def test_method3_float_routes_agree_with_exact(case):
    s, d, w = case
    _response(d, s, w)
    _cross(s, d, w, "method3 cross-check (leverrier, pencil, brute force)")


def test_the_kit_reports_the_disagreement_of_float_leverrier():
    s, d, w = _leverrier_unstable_case()
    c = cross_check(s, d, w)
    lev, pen = c.reports["leverrier"], c.reports["pencil"]
    assert not lev.ok and not c.ok and c.stable_ok  # reported, not hidden; the stable routes agree
    assert lev.worst.where == "DOF 4: 33.592261904761904 (cancelled)" and lev.worst.ratio > 5
    assert max(r.error for r in pen.rows) < 1e-13 and len(pen.rows) == len(lev.rows) == 3
    assert c.assert_ok(stable_only=True) is c
    with pytest.raises(AssertionError, match=r"only routes that are not backward stable disagree: leverrier"):
        c.assert_ok()


@given(method1_cases(), st.integers(3, 40))
@examples(120)
def test_enclosures_contain_roots_at_twice_the_precision(case, dps):
    s, mod, w = case
    resp = _response(mod, s, w)
    for k in range(1, s.N + 1):
        g = resp.g[k - 1]
        if g.is_zero:
            continue
        rs, rs2 = isolate(g, dps), isolate(g, 2 * dps)
        assert sum(r.multiplicity for r in rs) == g.degree()
        for r2 in rs2:
            hits = [r for r in rs if r.enclosure.contains(r2.enclosure)]
            assert len(hits) == 1 and hits[0].multiplicity == r2.multiplicity
    _record("enclosures at 2x precision")


@given(method1_cases())
@examples(120)
def test_classes_are_consistent_with_exact_evaluation(case):
    s, mod, w = case
    resp = _response(mod, s, w)
    for k in range(1, s.N + 1):
        dr = resp[k]
        for cr in dr.roots(15):
            r = cr.root
            on_delta = to_flint(resp.Delta) % r.factor == 0
            assert (cr.cls == "cancelled") == on_delta
            if cr.cls == "antiresonance":
                assert r.is_real and compare(r, -1) == 1
                if r.exact is not None:  # rational root: x_k is exactly zero there
                    assert resp.at(r.exact)[k - 1] == 0
            if cr.cls == "non-realizable" and r.is_real:
                assert compare(r, -1) <= 0
            if r.exact is not None and cr.cls == "cancelled":
                with pytest.raises(ResonanceError):
                    resp.at(r.exact)
    _record("classes vs exact evaluation")


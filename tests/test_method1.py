"""Method 1 (paper Eqs. 7-18): exact engine vs direct solves, the oracle, and float Leverrier."""

import mpmath
import numpy as np
import pytest
from structures import chain
from sympy import QQ, Matrix, Poly, Rational, cancel

from antires_sym.engines import numeric
from antires_sym.errors import InputError, NotSupportedError, ResonanceError, UnknownDOFError, UnknownElementError
from antires_sym.impedance import Receptance
from antires_sym.methods.modification import Modification, alpha, antiresonance
from antires_sym.models import helicopter
from antires_sym.roots import mpmath_polyroots

W = 60
MOD = Modification((12, 19), "stiffness")


@pytest.fixture(scope="module")
def resp(heli):
    return MOD.response(heli, W)


def test_degree_is_rank_not_size(resp):
    assert (resp.rank, resp.formal_degree, resp.degree) == (4, 8, 4)
    assert all(g.degree() <= 4 for g in resp.g)
    assert resp.Delta.eval(0) == 1  # det(I + 0 G)


def test_mass_modification_has_full_rank(heli):
    r = Modification((14, 17), "mass").response(heli, W)
    assert (r.rank, r.formal_degree, r.degree) == (8, 8, 8)


@pytest.mark.parametrize("a", ["-0.5", "1/3", "2", "-0.76"])
def test_exact_response_equals_direct_solve(heli, resp, a):
    """x(alpha) from g/Delta equals (Z + alpha D)^-1 f solved directly over QQ, for every DOF."""
    s2 = heli.with_scaled(MOD.elements, "stiffness", a)
    direct = Receptance(s2, W).response().to_Matrix()
    assert resp.at(a) == list(direct)


def test_at_zero_is_the_original_response(heli, resp):
    assert resp.at(0) == list(Receptance(heli, W).response().to_Matrix())


def test_small_structure_equals_sympy_rational_functions():
    """On a 4-DOF chain, g_k/Delta equals SymPy's LUsolve over QQ(alpha), as rational functions."""
    s = chain([3, 5, 2, 7], [1, 2, Rational(1, 2), 3], load=[1, 0, 2, 0])
    w = QQ(3, 2)
    for elements, prop in [((2, 3), "stiffness"), ((101,), "mass"), ((1, 4), "stiffness")]:
        r = Modification(elements, prop).response(s, w)
        Z = (s.K - s.M * (w * w)).to_Matrix()
        m, D = Modification(elements, prop).matrix(s, w)
        Dfull = Matrix.zeros(4, 4)
        for a_, i in enumerate(m):
            for b_, j in enumerate(m):
                Dfull[i - 1, j - 1] = D.to_Matrix()[a_, b_]
        x = (Z + alpha * Dfull).LUsolve(s.f.to_Matrix())
        for k in range(1, 5):
            assert cancel(r.g[k - 1].as_expr() / r.Delta.as_expr() - x[k - 1]) == 0
            dr = r[k]
            assert cancel(dr.numerator.as_expr() / dr.denominator.as_expr() - x[k - 1]) == 0


def test_detuned_absorber_spring_root_is_linear_and_exact():
    """Host m1 on k1, absorber ma on ka: DOF 1 is antiresonant iff ka (1 + alpha) = ma w^2."""
    k1, ka, m1, ma, w = 100, 9, 2, 1, 4  # ma w^2 = 16, so alpha = 16/9 - 1 = 7/9
    s = chain([k1, ka], [m1, ma])
    a = antiresonance(s, Modification((2,), "stiffness"), 1, w, dps=20)
    assert [r.root.exact for r in a.roots] == [QQ(7, 9)]
    assert [r.cls for r in a.roots] == ["antiresonance"]
    # the absorber mass can do it too: ka = ma (1 + alpha) w^2 -> alpha = 9/16 - 1
    b = antiresonance(s, Modification((101,), "mass"), 1, w, dps=20)
    assert [r.root.exact for r in b.roots] == [QQ(-7, 16)]


def test_pole_is_a_resonance_error():
    s = chain([4], [1])
    r = Modification((1,), "stiffness").response(s, 3)  # Delta(alpha) = 1 + 4 alpha / (4 - 9)
    assert r.Delta == Poly(1 - Rational(4, 5) * alpha, alpha, domain=QQ)
    with pytest.raises(ResonanceError, match="pole"):
        r.at(Rational(5, 4))
    (p,) = r.poles(10)
    assert p.root.exact == QQ(5, 4) and p.realizable


def test_symmetry_dof_35_mirrors_31_and_dof_34_is_zero(resp):
    assert resp.g[34] == resp.g[30]
    assert resp[34].identically_zero and resp.antiresonances(34) == ()
    assert not resp[31].identically_zero


def test_cancellation_and_classes(resp):
    dr = resp[31]
    assert dr.g == dr.numerator * dr.cancelled
    assert resp.Delta == dr.denominator * dr.cancelled
    assert dr.cancelled.degree() == 2 and dr.numerator.degree() == 2
    roots = dr.roots(30)
    assert [r.cls for r in roots] == ["cancelled", "antiresonance", "cancelled", "antiresonance"]
    poles = {r.text for r in resp.poles(30)}
    assert all(r.text in poles for r in roots if r.cls == "cancelled")
    best = [r for r in roots if r.cls == "antiresonance"][-1]
    assert mpmath.nstr(best.value, 6) == "-0.760253"


def test_roots_make_the_response_zero(resp):
    """x_k at each reported antiresonance, evaluated with 60 digits, is zero to the root's 50 digits."""
    x0 = max(abs(v) for v in resp.evaluate(0, 60))
    for k in (23, 25, 29, 31, 37, 41):
        for r in resp.antiresonances(k, dps=50):
            with mpmath.workdps(60):
                xk = resp.evaluate(r.value, 60)[k - 1]
                assert abs(xk) < mpmath.mpf(10) ** -45 * x0


def test_roots_agree_with_mpmath_polyroots(resp):
    for k in (31, 29, 37):
        dr = resp[k]
        exact = sorted(float(r.value.real) for r in dr.roots(30) if r.root.is_real)
        # mpmath's polyroots needs more iterations than its default for these coefficients
        mp = sorted(float(mpmath.re(z)) for z in mpmath_polyroots(list(reversed(dr.g.rep.to_list())), 30,
                                                                     maxsteps=500, extraprec=200)
                    if abs(mpmath.im(z)) < 1e-20)
        assert np.allclose(exact, mp, rtol=1e-12)


def test_roots_agree_with_brute_force_oracle(heli, resp):
    exact = [float(r.value) for r in resp.antiresonances(31, 30)]
    oracle = numeric.real_roots(heli, (12, 19), "stiffness", W, 31, -0.9999, 2.0, samples=1500)
    # root of a smooth scalar function, brentq to ~1e-15; cond(Z) limits the float response, not the root
    assert np.allclose(sorted(exact), sorted(oracle), rtol=1e-8)


def test_float_engine_vs_oracle_and_exact(heli, resp):
    fr = MOD.response_float(heli, W, reduce_rank=True)
    assert fr.degree == 4
    for a in (-0.9, -0.5, 0.3, 2.0):
        brute = numeric.response(heli, (12, 19), "stiffness", W, a)
        exact = np.array([float(v) for v in resp.evaluate(a, 30)])
        # both float routes inherit cond(Z) ~ 1e17 from the 1e10 spring, but the
        # error is concentrated in the stiff direction; observed ~1e-9 relative
        assert np.max(np.abs(fr.at(a) - exact)) / np.max(np.abs(exact)) < 1e-6
        assert np.max(np.abs(brute - exact)) / np.max(np.abs(exact)) < 1e-6


def test_float_leverrier_gives_spurious_roots_exact_does_not(heli, resp):
    """The paper's route in float64 (Leverrier on the 8 x 8 G) has degree 8, not 4.

    Rounding leaves the coefficients of alpha^5..alpha^8 nonzero, and their
    roots are spurious: far from every exact root, and the exact g_31 is not
    small there.  The exact engine has exactly 4 roots.
    """
    fr = MOD.response_float(heli, W)  # formal n x n G
    assert fr.degree == 8 and np.all(fr.Delta[5:] != 0)
    froots = fr.roots(31)
    assert len(froots) == 8
    exact = [complex(r.value) for r in resp[31].roots(30)]
    assert len(exact) == 4 and resp[31].g.degree() == 4
    spurious = [z for z in froots if min(abs(z - e) for e in exact) > 1e-3 * max(1, abs(z))]
    assert len(spurious) == 4
    g = resp[31].g
    for z in spurious:
        with mpmath.workdps(40):
            val = abs(mpmath.polyval([mpmath.mpf(int(c.numerator)) / int(c.denominator) for c in g.rep.to_list()], z))
            ref = abs(mpmath.polyval([mpmath.mpf(int(c.numerator)) / int(c.denominator) for c in g.rep.to_list()], 0))
        assert val > ref  # |g_31| there exceeds its value at alpha = 0: nowhere near a root


def test_reuse_of_receptance(heli):
    Rc = Receptance(heli, W)
    r1 = Modification((12, 19)).response(heli, W, receptance=Rc)
    n1 = Rc.solves
    r2 = Modification((12, 19), "mass").response(heli, W, receptance=Rc)
    assert Rc.solves == n1 and r1.g != r2.g  # same DOF touched: no new solves


def test_designed_values(heli):
    a = antiresonance(heli, MOD, 31, W, dps=20)
    root, values = a.designs[-1]
    assert [(n, name) for n, name, _, _ in values] == [(12, "EI1"), (19, "EI1")]
    # from the certified root, not its 20-digit text: within 10^-20 relative of base (1 + alpha) at 40 digits
    from antires_sym.roots import refine

    with mpmath.workdps(40):
        want = (1 + refine(root.root, 40).value) * 1500000
        assert abs(values[0][3] - want) <= abs(want) * mpmath.mpf(10) ** -20
    assert MOD.designed_values(heli, QQ(-1, 2))[0][3] == QQ(750000)


@pytest.mark.parametrize("make, err, culprit", [
    (lambda s: Modification((12, 99)).response(s, W), UnknownElementError, "element 99"),
    (lambda s: Modification((12,), "density"), InputError, "density"),
    (lambda s: Modification(()).response(s, W), InputError, "at least one"),
    (lambda s: MOD.response(s, W)[45], UnknownDOFError, "DOF 45"),
    (lambda s: MOD.response(s, "nan"), InputError, "nan"),
    (lambda s: antiresonance(helicopter(damping=True), MOD, 31, W), NotSupportedError, "damped"),
])
def test_bad_input(heli, make, err, culprit):
    with pytest.raises(err, match=culprit):
        make(heli)


def test_resonant_host_is_an_error():
    s = chain([4, 1], [1, 1])
    # w^2 = eigenvalue of K: choose one with rational eigenvalues: K = [[5,-1],[-1,1]] -> not rational;
    # use a single-DOF host instead
    s1 = chain([4], [1])
    with pytest.raises(ResonanceError):
        Modification((1,)).response(s1, 2)
    assert Modification((1,)).response(s, 3).rank == 1


def test_antiresonance_shows_itself_in_jupyter(heli):
    a = antiresonance(heli, MOD, 31, W, dps=8)
    html = a._repr_html_()
    assert "DOF 31" in html and "-0.76025257" in html and "cancelled" in html and "<table" in html


def test_receptance_engines_build_numerators_on_demand(monkeypatch):
    # a large model's N numerators are built only when asked for: the response's display wrapper once
    # built all of them at construction (N = 1000: 24 s instead of 3 s for the tip DOF alone)
    from antires_sym import work
    from antires_sym.engines import banded
    from antires_sym.models.chain import beam_chain

    s, mod = beam_chain(110), Modification((55, 56))  # N = 220 > 200: rows on demand
    with work.reporting(None):
        x = mod.response(s, 60, engine="banded", dofs=[219])
        assert len(x.g._cache) == 0
        tip = x.g[218]
        assert len(x.g._cache) == 1 and x.g[218] is tip
        sl = x.g[10:13]  # a slice: its rows in one product, == one at a time
    assert len(x.g._cache) == 4
    ref = mod.response(s, 60, engine="dense")
    assert sl == tuple(ref.g[k] for k in range(10, 13)) and tip == ref.g[218]
    # R f and R[:, m] come from one elimination (they were two: response() then columns(m))
    calls = []
    inner = banded.solve_banded
    monkeypatch.setattr(banded, "solve_banded", lambda *a, **k: calls.append(a[1].shape) or inner(*a, **k))
    with work.reporting(None):
        mod.response(s, 60, engine="banded")
    assert calls == [(220, 1 + 6)]

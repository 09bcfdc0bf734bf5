"""The bordered pencil: its finite eigenvalues are the roots of g_k, with no polynomial formed."""

import numpy as np
import pytest
from structures import chain

from antires_sym.engines import numeric, pencil
from antires_sym.errors import UnknownElementError
from antires_sym.methods.appendant import beam
from antires_sym.methods.design import Design
from antires_sym.methods.modification import Modification
from antires_sym.testing import check_roots, polynomial_roots

MOD = Modification((12, 19))


@pytest.fixture(scope="module")
def resp(heli):
    return MOD.response(heli, 60)


@pytest.mark.parametrize("dof", [1, 23, 29, 31, 33, 40])
def test_method1_eigenvalues_are_the_exact_roots(heli, resp, dof):
    pr = pencil.method1(heli, (12, 19), "stiffness", 60, dof)
    assert not pr.singular
    # every root of g_k, the cancelled ones included (det(A - pB) = -det Z g_k), one eigenvalue each
    assert len(pr.finite) == resp[dof].g.degree()
    check_roots(heli, MOD, 60, dof, pr.finite, response=resp).assert_ok()


def test_pencil_agrees_with_the_float_leverrier_route(heli, resp):
    fr = MOD.response_float(heli, 60, reduce_rank=True)
    for dof in (23, 31, 33):
        lev = np.sort_complex(polynomial_roots(fr.g[dof - 1], 1e-9))
        pen = np.sort_complex(pencil.method1(heli, (12, 19), "stiffness", 60, dof).finite)
        # both float routes start from data accurate to ~cond(Z) eps ~ 3e-9; observed agreement ~1e-11
        assert np.allclose(lev, pen, rtol=1e-8, atol=0)


def test_determinant_is_proportional_to_g(heli, resp):
    """det(A - p B) / g_k(p) is the same constant at every p (the derivation in pencil's docstring)."""
    Z = numeric.impedance(heli, 60)
    D = numeric.modification_matrix(heli, (12, 19), "stiffness", 60)
    f = numeric._f(heli.f)[:, 0]
    A, B = pencil.bordered_pencil(Z, D, f, 31)
    g = resp[31].g
    ratios = []
    for p in (-0.3, 0.2, 1.7):
        sign, logdet = np.linalg.slogdet(A - p * B)
        gp = float(g.eval(p))
        ratios.append((sign * np.sign(gp), logdet - np.log(abs(gp))))
    assert len({s for s, _ in ratios}) == 1
    logs = [v for _, v in ratios]
    assert max(logs) - min(logs) < 1e-6  # LU determinant to ~1e-9 relative; the log of a constant


def test_identically_zero_dof_gives_a_singular_pencil(heli, resp):
    assert resp[34].identically_zero
    pr = pencil.method1(heli, (12, 19), "stiffness", 60, 34)
    assert pr.singular and pr.finite.size == 0
    assert not pencil.method1(heli, (12, 19), "stiffness", 60, 33).singular


def test_degree_drop_leaves_no_spurious_moderate_eigenvalue():
    # spring 1 grounds DOF 1 and is the modification: x_1 = f1 / (Z_11 + alpha k) in a 1-DOF view,
    # so g_1 = Delta x_1 has degree 0 < rank D = 1
    s = chain([4, 1], [1, 1])  # (at w = 1 DOF 2 would be a tuned absorber: x_1 = 0 for every alpha)
    m = Modification((1,))
    r = m.response(s, "1/2")
    assert r[1].g.degree() == 0 and r.rank == 1
    pr = pencil.method1(s, (1,), "stiffness", 0.5, 1)
    assert np.all(np.abs(pr.finite) > 1e6)  # only the rounding of an infinite eigenvalue, if anything
    check_roots(s, m, "1/2", 1, pr.finite, response=r).assert_ok()


def test_method3_eigenvalues(heli):
    b = beam(heli, (29, 30), (37, 38), 4, "3e7", 1)
    d = Design(b)
    r = d.response(heli, 60)
    for dof in (31, 33, 35):
        pr = pencil.method3(heli, b, 60, dof)
        assert len(pr.finite) == r[dof].g.degree()
        check_roots(heli, d, 60, dof, pr.finite, response=r).assert_ok()
    assert np.any(np.abs(pencil.method3(heli, b, 60, 33).real() - 0.8939140456) < 1e-8)


def test_real_filter_and_scale(heli):
    pr = pencil.method1(heli, (12, 19), "stiffness", 60, 31)
    assert pr.real().dtype == float and len(pr.real()) == 4
    assert pr.scale > 0 and pr.n_infinite == heli.N + 1 - 4


def test_unknown_element_is_named(heli):
    with pytest.raises(UnknownElementError, match="element 99"):
        pencil.method1(heli, (12, 99), "stiffness", 60, 31)


@pytest.mark.parametrize("dof", [1, 23, 30, 31, 33, 40])
def test_error_is_within_the_eigenvalue_condition_estimate(heli, resp, dof):
    """QZ is backward stable: |p_pencil - p_exact| <= c n eps kappa(p), here with c n = 10 (N + 1).

    A far tighter check than cond(Z): the observed errors are below 1 % of eps kappa on this model,
    so a relative slip of 1e-7 in the pencil's data (below) is caught.
    """
    pr = pencil.method1(heli, (12, 19), "stiffness", 60, dof)
    exact = [complex(c.root.value) for c in resp[dof].roots(30)]
    for z, err in zip(pr.finite, pr.errors):
        assert min(abs(z - e) for e in exact) <= 10 * (heli.N + 1) * err


def test_the_condition_estimate_catches_a_small_slip(heli, resp, monkeypatch):
    orig = pencil.bordered_pencil

    def slipped(Z, D, f, dof):
        A, B = orig(Z, D, f, dof)
        return A, B * (1 + 1e-7)

    monkeypatch.setattr(pencil, "bordered_pencil", slipped)
    pr = pencil.method1(heli, (12, 19), "stiffness", 60, 31)
    exact = [complex(c.root.value) for c in resp[31].roots(30)]
    assert any(min(abs(z - e) for e in exact) > 10 * (heli.N + 1) * err for z, err in zip(pr.finite, pr.errors))

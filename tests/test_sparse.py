"""The sparse float path against the exact engine on a mid-size chain (stated tolerances)."""

import numpy as np
import pytest
from sympy import QQ
from sympy.polys.matrices import DomainMatrix

from antires_sym import Modification, Receptance
from antires_sym.engines.sparse import (
    SparseModel,
    SparseReceptance,
    couple,
    design_response,
    modification_response,
    to_scipy,
)
from antires_sym.errors import ResonanceError, UnknownDOFError
from antires_sym.methods.appendant import absorber, beam
from antires_sym.methods.appendant import couple as couple_exact
from antires_sym.methods.design import Design
from antires_sym.model import Structure
from antires_sym.models.chain import beam_chain

EPS = np.finfo(float).eps


@pytest.fixture(scope="module")
def chain():
    return beam_chain(60)  # N = 120: the exact reference uses the banded solver


@pytest.fixture(scope="module")
def host(chain):
    return Receptance(chain, 60)


def fl(A):
    return np.array(A.to_Matrix(), dtype=float)


def cond(s, w):
    Z = fl(s.K) - w * w * fl(s.M)
    return np.linalg.cond(Z)


def test_to_scipy_is_the_rounded_exact_matrix(chain):
    assert np.array_equal(to_scipy(chain.K).toarray(), fl(chain.K))
    m = SparseModel.from_structure(chain)
    assert np.array_equal(m.f, fl(chain.f)[:, 0])


def test_receptance_columns_agree(chain, host):
    rc = SparseReceptance(chain, 60)
    dofs = [59, 60, 119]
    X = rc.columns(dofs)
    Xe = fl(host.columns(dofs))
    x0e = fl(host.response())[:, 0]
    # backward-stable LU: relative error <= c eps cond(Z); c = 100 covers the growth factor of SuperLU
    tol = 100 * EPS * cond(chain, 60)
    assert np.linalg.norm(X - Xe) <= tol * np.linalg.norm(Xe)
    assert np.linalg.norm(rc.response() - x0e) <= tol * np.linalg.norm(x0e)
    assert rc.solves == 4
    rc.columns([60, 59])
    assert rc.solves == 4  # cached: no new solve


def test_method1_agrees_with_exact(chain, host):
    mod = Modification((30, 31))
    exact = mod.response(chain, 60, receptance=host)
    rc = SparseReceptance(chain, 60)
    fr = modification_response(rc, mod)
    assert fr.degree == exact.degree == 4
    # the response at rational alphas, against the exact value: relative error <= 1e3 eps cond(Z + alpha D)
    for a in ("-1/2", "1/3", "2"):
        xe = np.array([float(v) for v in exact.at(a)])
        xf = fr.at(float(QQ(a)))
        Za = fl(chain.K) - 3600 * fl(chain.M)
        m, D = mod.matrix(chain, 60)
        for i, di in enumerate(m):
            for j, dj in enumerate(m):
                Za[di - 1, dj - 1] += float(QQ(a)) * float(D.to_Matrix()[i, j])
        assert np.linalg.norm(xf - xe) <= 1e3 * EPS * np.linalg.cond(Za) * np.linalg.norm(xe)
    # realizable antiresonances of the tip DOF: the float roots are within 1e-8 of the certified ones
    # (observed 2e-11: simple roots, coefficients with relative errors ~ eps cond(Z) ~ 1e-12, two roots
    # 0.004 apart near alpha = -1 amplify that by ~ 1/gap)
    tip = chain.N - 1
    certified = [float(r.value) for r in exact.antiresonances(tip, dps=20)]
    fl_roots = fr.roots(tip)
    for r in certified:
        assert np.min(np.abs(fl_roots - r)) <= 1e-8 * max(1, abs(r))
    assert rc.solves == 1 + 6  # f and the 6 DOF the two elements touch, once


def test_method2_agrees_with_exact(chain, host):
    apps = [beam(chain, (39, 40), (47, 48), 4, "3e6", 1), absorber(119, k=1800, m=1)]
    exact = couple_exact(host, apps)
    rc = SparseReceptance(chain, 60)
    r = couple(rc, apps)
    xe = np.array([float(v) for v in exact.x])
    assert r.boundary == exact.boundary
    # Schur complements are small dense solves; same c eps cond(Z) bound as the receptance, x 10
    assert np.linalg.norm(r.x - xe) <= 1e3 * EPS * cond(chain, 60) * np.linalg.norm(xe)


def test_method3_agrees_with_exact(chain, host):
    b = beam(chain, (39, 40), (47, 48), 4, "3e6", 1)
    exact = Design(b).response(chain, 60, receptance=host)
    fr = design_response(SparseReceptance(chain, 60), b)
    assert fr.degree == exact.degree
    for beta in ("1/2", "1", "3"):
        xe = np.array([float(v) for v in exact.at(beta)])[: chain.N]
        assert np.linalg.norm(fr.at(float(QQ(beta))) - xe) <= 1e4 * EPS * cond(chain, 60) * np.linalg.norm(xe)


def test_singular_and_unknown_dof():
    one = DomainMatrix([[QQ(1)]], (1, 1), QQ)
    s = Structure(M=one, K=one * QQ(4), f=one)
    with pytest.raises(ResonanceError, match="singular at w=2"):
        SparseReceptance(s, 2)
    rc = SparseReceptance(beam_chain(3), 60)
    with pytest.raises(UnknownDOFError):
        rc.columns([7])
    with pytest.raises(UnknownDOFError, match="DOF 9"):
        couple(rc, [absorber(9, k=1, m=1)])

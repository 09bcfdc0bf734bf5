"""Faddeev-LeVerrier against SymPy's charpoly and adjugate, exact and float backends."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from sympy import QQ, Matrix, Poly, Rational, Symbol, eye
from sympy.polys.matrices import DomainMatrix

from antires_sym.engines.leverrier import EXACT, FLOAT, faddeev_leverrier, resolvent

a = Symbol("alpha")

rationals = st.fractions(min_value=-20, max_value=20, max_denominator=12)


@st.composite
def square(draw, max_n=6):
    n = draw(st.integers(1, max_n))
    entries = draw(st.lists(st.one_of(st.just(0), rationals), min_size=n * n, max_size=n * n))
    return Matrix(n, n, [Rational(e.numerator, e.denominator) if e else 0 for e in entries])


@settings(max_examples=50, deadline=None)
@given(square(6))
def test_charpoly_and_adjugate_exact(A):
    G = DomainMatrix.from_Matrix(A).convert_to(QQ)
    c, B = faddeev_leverrier(G)
    assert c == G.charpoly()
    # adj(lam I - A) = sum_k lam^(n-1-k) B_k: a matrix polynomial of degree n - 1, so
    # agreement at n distinct rational points proves the identity
    n = A.shape[0]
    for lam in (Rational(j, 3) for j in range(1, n + 1)):
        adj = sum((lam ** (n - 1 - k) * Bk.to_Matrix() for k, Bk in enumerate(B)), Matrix.zeros(n, n))
        assert adj == (lam * eye(n) - A).adjugate()


@settings(max_examples=40, deadline=None)
@given(square(4), st.data())
def test_resolvent_is_det_and_adjugate_times_w(A, data):
    n = A.shape[0]
    w = Matrix([data.draw(st.integers(-5, 5)) for _ in range(n)])
    G = DomainMatrix.from_Matrix(A).convert_to(QQ)
    Delta, U = resolvent(G, DomainMatrix.from_Matrix(w).convert_to(QQ))
    IaG = eye(n) + a * A
    assert Poly(list(reversed(Delta)), a) == Poly(IaG.det(), a)
    num = U.to_Matrix() * Matrix([a**k for k in range(n)])
    assert (num - IaG.adjugate() * w).expand() == Matrix.zeros(n, 1)


def test_float_backend_matches_numpy():
    rng = np.random.default_rng(1)
    for n in (1, 3, 7):
        G = rng.standard_normal((n, n))
        c, _ = faddeev_leverrier(G, FLOAT)
        assert np.allclose(c, np.poly(G), rtol=1e-10, atol=1e-10)  # both well conditioned for these sizes
        w = rng.standard_normal(n)
        Delta, U = resolvent(G, w, FLOAT)
        alpha = 0.37
        lhs = (U @ alpha ** np.arange(n)) / np.polyval(Delta[::-1], alpha)
        assert np.allclose(lhs, np.linalg.solve(np.eye(n) + alpha * G, w), rtol=1e-10)


def test_same_text_both_backends():
    A = Matrix([[1, 2], [3, 4]])
    ce, _ = faddeev_leverrier(DomainMatrix.from_Matrix(A).convert_to(QQ), EXACT)
    cf, _ = faddeev_leverrier(np.array([[1.0, 2.0], [3.0, 4.0]]), FLOAT)
    assert [float(x) for x in ce] == list(cf)


def test_leverrier_on_gaussian_rationals():
    from sympy import QQ_I
    G = DomainMatrix([[QQ_I(1, 1), QQ_I(0, 2)], [QQ_I(3, 0), QQ_I(0, -1)]], (2, 2), QQ_I)
    c, _ = faddeev_leverrier(G)
    assert c == G.charpoly()


@pytest.mark.parametrize("n", [0])
def test_empty(n):
    Delta, U = resolvent(np.zeros((0, 0)), np.zeros(0), FLOAT)
    assert list(Delta) == [1.0]


@settings(max_examples=40, deadline=None)
@given(square(6), st.data())
def test_resolvent_from_flint_charpoly_equals_faddeev_leverrier(A, data):
    """A G and w held by flint (what Method 1 and 3 pass) take the charpoly + matrix-vector route
    (`_resolvent_flint`); Delta and U are == to the recursion's own, for one and two right-hand sides."""
    from antires_sym.engines import leverrier

    n = A.shape[0]
    m = data.draw(st.integers(1, 2))
    W = Matrix(n, m, [data.draw(st.integers(-5, 5)) for _ in range(n * m)])
    G, w = (DomainMatrix.from_rep(DomainMatrix.from_Matrix(X).convert_to(QQ).to_dense().rep.to_dfm()) for X in (A, W))
    fast = leverrier._resolvent_flint(G, w)
    assert fast is not None
    c, Bs = faddeev_leverrier(G)
    Delta = [c[k] if k % 2 == 0 else -c[k] for k in range(n + 1)]
    cols = [Bk * w if k % 2 == 0 else -(Bk * w) for k, Bk in enumerate(Bs)]
    U = cols[0].hstack(*cols[1:]) if n > 1 else cols[0]
    assert fast[0] == Delta and fast[1] == U
    assert resolvent(G, w) == fast
    assert leverrier._resolvent_flint(G.to_sparse(), w) is None  # not flint's matrix: the recursion runs

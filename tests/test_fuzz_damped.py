"""Fuzz of damped models: random rational C, and responses that are exactly zero.

The generator takes a random exact structure (``strategies.structures``), adds a random rational
damping matrix C (positive semidefinite, random rank, on the host DOF) and, half of the time, a
*tuned* absorber at a random host DOF j: a new DOF of mass m_a on a spring k_a = w^2 m_a to DOF j
(element 99).  At that w its interior equation -k_a x_j + (k_a - w^2 m_a) u = 0 forces x_j = 0
exactly, whatever the damping, so the unmodified response of DOF j is an exact zero.

Properties, for Method 1 (alpha), Method 2 (attach) and several parameters (solve):

* nothing but a named error (AntiresError) escapes;
* an exactly zero unmodified response is said (``original_zero``, reduction None, the note), and a
  modification of the host's elements keeps x_j identically zero; detuning the absorber's own spring
  keeps the exact zero at alpha = 0;
* the least amplitude agrees with an independent float solve at the design (numeric.response);
* a damped ``multi.solve`` is refused by name (NotSupportedError).
"""

from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from strategies import examples, psd, structures
from sympy import QQ
from sympy.polys.matrices import DomainMatrix

from antires_sym.engines import numeric
from antires_sym.errors import AntiresError, NoSolutionError, NotSupportedError
from antires_sym.impedance import Receptance
from antires_sym.methods.appendant import absorber, couple, point_mass
from antires_sym.methods.damped import identically_zero, minimize_amplitude
from antires_sym.methods.design import reduction
from antires_sym.methods.modification import Modification
from antires_sym.model import Element, Structure

W = st.fractions(min_value=Fraction(1, 2), max_value=3, max_denominator=4)


def _q(x):
    return QQ(x.numerator, x.denominator)


@st.composite
def damped_models(draw):
    """(structure, w, j): a damped structure, a frequency, and the DOF held at zero (None when no absorber)."""
    s = draw(structures(min_n=2, max_n=4, max_elements=3))
    N = s.N
    C = draw(psd(N))
    w = _q(draw(W))
    if not draw(st.booleans()):
        return s.with_damping(C), w, None
    j = draw(st.integers(1, N))
    ma = _q(draw(st.fractions(min_value=Fraction(1, 4), max_value=2, max_denominator=4)))
    ka = w * w * ma
    K, M, Cl = s.K.to_list(), s.M.to_list(), C.to_list()
    n = N + 1

    def grow(A):
        return [row + [QQ(0)] for row in A] + [[QQ(0)] * n]

    K, M, Cl = grow(K), grow(M), grow(Cl)
    K[j - 1][j - 1] += ka
    K[j - 1][N] -= ka
    K[N][j - 1] -= ka
    K[N][N] += ka
    M[N][N] += ma
    Ke = DomainMatrix([[ka, -ka], [-ka, ka]], (2, 2), QQ)
    spring = Element(99, (j, n), Ke, DomainMatrix.zeros((2, 2), QQ), (("k", ka),), "spring")
    f = s.f.to_list() + [[QQ(0)]]
    t = Structure(M=DomainMatrix(M, (n, n), QQ), K=DomainMatrix(K, (n, n), QQ), f=DomainMatrix(f, (n, 1), QQ),
                  C=DomainMatrix(Cl, (n, n), QQ), elements=s.elements + (spring,), name=f"{s.name} + tuned absorber")
    return t, w, j


def _is_zero(v):
    """An exact value (QQ or QQ_I: SymPy's QQ_I(0, 0) == 0 is False) is zero."""
    return getattr(v, "x", v) == 0 and getattr(v, "y", 0) == 0


def _amplitude_check(s, mod, w, dof, d):
    """|x_dof| at the design by a direct float solve of (Z + alpha D) x = f (shares no code with the engine)."""
    a = float(d.root.value)
    y = abs(numeric.response(s, mod.elements, mod.property, w, a)[dof - 1])
    assert y == pytest.approx(float(d.amplitude), rel=1e-6, abs=1e-9 * max(1.0, float(d.original)))


@examples(25)
@given(damped_models(), st.data())
def test_damped_alpha_never_crashes(model, data):
    s, w, j = model
    e = data.draw(st.sampled_from([el.number for el in s.elements]))
    mod = Modification((e,))
    dof = j if j is not None else data.draw(st.integers(1, s.N))
    try:
        resp = mod.response(s, w)
    except AntiresError:
        return  # a resonance of the host at w, or a change that does nothing: named
    if j is not None and e != 99:
        assert identically_zero(resp, j)  # the tuned absorber holds DOF j for every host change
        return
    if identically_zero(resp, dof):
        return
    try:
        d = minimize_amplitude(resp, dof, w=w, dps=12)
    except NoSolutionError:
        return
    if j is not None:  # detuning the absorber's spring: the exact zero stays at alpha = 0
        assert d.original_zero and d.reduction is None and d.original == 0
        assert d.exact_zero and d.root.exact == 0
        assert d.note() == f"DOF {j}: the unmodified response is exactly zero at w = {w}; percent reduction undefined"
        return
    assert not d.original_zero or d.reduction is None
    if d.root.is_real and d.root.radius < 1e-8:
        _amplitude_check(s, mod, w, dof, d)


@examples(25)
@given(damped_models(), st.data())
def test_damped_attach_never_crashes(model, data):
    s, w, j = model
    target = data.draw(st.integers(1, s.N))
    a = data.draw(st.sampled_from(["absorber", "mass"]))
    k = _q(data.draw(st.fractions(min_value=Fraction(1, 4), max_value=4, max_denominator=4)))
    app = absorber(target, k, 1) if a == "absorber" else point_mass(target, k)
    try:
        host = Receptance(s, w)
        r = couple(host, [app])
        rep = reduction(r.x0, r.x, tuple(range(1, s.N + 1)), dps=15)
    except AntiresError:
        return
    for x in rep:
        zero = _is_zero(x.original)
        assert (x.percent is None) == zero
        if zero:
            assert x.status in ("both zero", "from zero")
        else:
            assert x.status in ("reduced", "increased", "unchanged")
    if j is not None:
        assert _is_zero(rep[j - 1].original)  # the tuned absorber's exact zero, exactly


@examples(10)
@given(damped_models())
def test_damped_solve_is_refused_by_name(model):
    from antires_sym.multi import solve

    s, w, _ = model
    if not any(v != 0 for row in s.C.to_list() for v in row):
        return
    e = s.elements[0].number
    try:
        solve(s, [Modification((e,))], [(1, w)], dps=8)
    except NotSupportedError as exc:
        assert "two real equations" in str(exc)
    except AntiresError:
        pass  # the host resonates at w, or the change does nothing: named before the damping is looked at
    else:  # pragma: no cover - a damped host must not be solved as if undamped
        pytest.fail("multi.solve accepted a damped host")


def test_generator_makes_exact_zeros():
    """The tuned absorber really zeroes DOF j exactly, damped (a check of the generator itself)."""
    from structures import chain

    s = chain([2, 2], [1, 2]).with_damping(DomainMatrix([[QQ(1), QQ(0)], [QQ(0), QQ(0)]], (2, 2), QQ))
    x = Receptance(s, 1).response().to_list()
    assert _is_zero(x[0][0]) and not _is_zero(x[1][0])  # k2 = 2 = w^2 m2 at w = 1: DOF 1 held
    assert np.isfinite(float(abs(complex(float(x[1][0].x), float(x[1][0].y)))))

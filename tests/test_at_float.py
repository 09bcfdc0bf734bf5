"""Vectorised float evaluation (at_float) against exact rational evaluation.

A float64 parameter value is a dyadic rational, so the exact response at that
very value is available (``RationalResponse.at``, flint over QQ, from the raw
g_k / Delta: a route that shares nothing with at_float's cancelled form and
Horner's rule).  Two claims of the docstrings are checked: the returned
relative bound holds at every point (also next to poles and zeros, where it
is large), and the relative error is below 1e-10 away from the poles and
zeros of x_k.
"""

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st
from strategies import examples, frequencies, modifications, structures
from sympy import QQ, QQ_I

from antires_sym.errors import InputError, UnknownDOFError
from antires_sym.impedance import impedance
from antires_sym.methods.appendant import beam
from antires_sym.methods.design import Design
from antires_sym.methods.modification import Modification
from antires_sym.models import helicopter


def _exact(resp, p, dofs):
    """The exact x_k(p) at the float p (read as the rational it is), as floats, or None at a pole."""
    try:
        v = resp.at(QQ(*float(p).as_integer_ratio()))
    except Exception:  # noqa: BLE001 - ResonanceError: p is a pole of the raw form
        return None
    return np.array([float(v[d - 1]) for d in dofs])


def _check(resp, points, dofs, away=None):
    """Bound holds everywhere; error <= 1e-10 where ``away`` (a mask over points) is True."""
    y, rel = resp.at_float(points, dofs, bound=True)
    assert y.shape == rel.shape == (len(dofs), len(points))
    worst = 0.0
    for j, p in enumerate(points):
        ex = _exact(resp, p, dofs)
        if ex is None:
            continue
        err = np.abs(y[:, j] - ex)
        scale = np.abs(ex)
        # the bound is first order in u: allow its own second-order term (rel^2) and
        # the float conversion of the exact value (u |x|)
        assert np.all(err <= (1.01 * rel[:, j] + rel[:, j] ** 2 + 2.0 ** -52) * scale + 1e-300), (p, err / scale)
        if away is not None and away[j]:
            nz = scale > 0
            worst = max(worst, float(np.max(err[nz] / scale[nz], initial=0.0)))
    return worst


def _distance_to_roots(resp, dofs, points):
    """Per point: the distance to the nearest root or pole (real or complex) of any DOF's cancelled form."""
    import mpmath

    special = []
    for d in dofs:
        dr = resp[d]
        for poly in (dr.numerator, dr.denominator):
            if poly.degree() > 0:
                c = [float(x) for x in poly.all_coeffs()]
                special += [complex(r) for r in mpmath.polyroots(c, maxsteps=200, extraprec=200)]
    special = np.array(special)
    return np.min(np.abs(points[:, None] - special[None, :]), axis=1) if special.size else np.full(len(points), np.inf)


def test_helicopter_all_dofs_within_1e_10_away_from_poles(heli):
    x = Modification((12, 19)).response(heli, 60)
    dofs = list(range(1, 45))
    pts = np.linspace(-0.999, 1.0, 241)
    pts = np.concatenate([pts, [-0.7602525743114954, -1.4690010627594, -0.98683539785513]])  # a root, two poles
    away = _distance_to_roots(x, dofs, pts) > 1e-3
    assert away.sum() > 200
    assert _check(x, pts, dofs, away) <= 1e-10


def test_method3_response(heli):
    r = Design(beam(heli, (29, 30), (37, 38), 4, "3e7", 1)).response(heli, 60)
    dofs = [31, 33, 35, 45, 50]
    pts = np.linspace(0.01, 12.0, 121)
    away = _distance_to_roots(r, dofs, pts) > 1e-3
    assert _check(r, pts, dofs, away) <= 1e-10


@st.composite
def cases(draw):
    s = draw(structures())
    w = draw(frequencies)
    assume(impedance(s, w).det() != 0)
    mod = draw(modifications(s))
    pts = draw(st.lists(st.floats(-3, 3, allow_nan=False), min_size=1, max_size=8))
    return s, mod, w, np.array(pts)


@examples(40)
@given(cases())
def test_bound_holds_on_random_structures(case):
    s, mod, w, pts = case
    try:
        resp = mod.response(s, w)
    except InputError:  # D = 0: nothing to evaluate
        assume(False)
    _check(resp, pts, list(range(1, s.N + 1)))


def test_shapes_and_conventions(heli):
    x = Modification((12, 19)).response(heli, 60)
    assert x.at_float([0.1, 0.2, 0.3]).shape == (44, 3)
    assert x.at_float(0.1, dofs=[31]).shape == (1, 1)
    assert x[31].at_float([0.1, 0.2]).shape == (2,)
    # DOF order is the order asked for
    a = x.at_float([0.1, 0.2], dofs=[35, 31])
    assert np.array_equal(a[0], x[35].at_float([0.1, 0.2])) and np.array_equal(a[1], x[31].at_float([0.1, 0.2]))
    # identically zero DOF (34, symmetry): zeros; complex points give complex values
    assert np.all(x.at_float([0.1, -0.5], dofs=[34]) == 0)
    z = x[31].at_float([0.1 + 0.2j])
    assert z.dtype == np.complex128
    ex = x[31].numerator.eval(QQ(1, 10)) / x[31].denominator.eval(QQ(1, 10))
    assert abs(x[31].at_float([0.1 + 0j])[0] - float(ex)) <= 1e-14 * abs(float(ex))


def test_pole_is_inf_and_bad_input(heli):
    x = Modification((12, 19)).response(heli, 60)
    dr = x[31]
    with pytest.raises(UnknownDOFError):
        x.at_float([0.1], dofs=[45])
    with pytest.raises(InputError):
        dr.at_float(np.zeros((2, 2)))
    with pytest.raises(InputError):
        dr.at_float(["a"])
    from dataclasses import replace

    # the helicopter's poles are irrational: a hand-made x = 1 / p has its pole at the float 0.0
    one_over_p = replace(dr, numerator=dr.numerator.one, denominator=dr.numerator.gen.as_poly(domain=QQ),
                         g=dr.numerator.one)
    y = one_over_p.at_float([0.0, 0.5])
    assert np.isinf(y[0]) and y[1] == 2.0


def test_damped_response_against_exact():
    s = helicopter(damping=True)
    x = Modification((12, 19)).response(s, 60)
    pts = np.linspace(-0.9, 0.9, 7)
    y, rel = x.at_float(pts, dofs=[21, 31], bound=True)
    for j, p in enumerate(pts):
        ex = x.at(QQ(*float(p).as_integer_ratio()))
        for i, d in enumerate((21, 31)):
            v = ex[d - 1]
            assert isinstance(v, type(QQ_I(1, 1)))
            e = complex(float(v.x), float(v.y))
            assert abs(y[i, j] - e) <= (1.01 * rel[i, j] + 2.0 ** -51) * abs(e)
            assert abs(y[i, j] - e) <= 1e-10 * abs(e)  # the raw (not cancelled) damped form, away from roots


def test_float_response_at_float_matches_at(heli):
    fr = Modification((12, 19)).response_float(heli, 60, reduce_rank=True)
    pts = np.array([-0.5, 0.0, 0.25])
    y = fr.at_float(pts)
    for j, p in enumerate(pts):
        assert np.allclose(y[:, j], fr.at(p), rtol=1e-13, atol=0)  # same float coefficients, Horner vs powers
    assert fr.at_float(pts, dofs=[31, 1]).shape == (2, 3)

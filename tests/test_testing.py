"""antires_sym.testing: the helpers catch wrong float code, pass right float code, and say why."""

import numpy as np
import pytest
from structures import chain

from antires_sym.engines import numeric, pencil
from antires_sym.methods.appendant import beam
from antires_sym.methods.design import Design
from antires_sym.methods.modification import Modification
from antires_sym.models import helicopter
from antires_sym.testing import (
    Report,
    Row,
    check_coefficients,
    check_response,
    check_roots,
    cross_check,
    polynomial_roots,
)

S = chain([3, 2, 1], [1, 2, 1], load=[0, 0, 1])
MOD = Modification((2,))  # the spring between DOF 1 and 2
W = "1/2"


def test_right_float_coefficients_pass_and_wrong_ones_fail():
    fr = MOD.response_float(S, 0.5, reduce_rank=True)
    good = check_coefficients(S, MOD, W, fr)
    assert good.ok and good.worst.ratio < 1e-2
    bad_g = fr.g.copy()
    bad_g[1, 0] *= 1 + 1e-8  # one coefficient of g_2 off by 1e-8 relative
    bad = check_coefficients(S, MOD, W, (fr.Delta, bad_g))
    assert not bad.ok and bad.worst.where == "g_2"
    with pytest.raises(AssertionError, match="FAILED") as exc:
        bad.assert_ok()
    assert "g_2" in str(exc.value) and "condition" in str(exc.value)


def test_stated_condition_scales_the_tolerance():
    fr = MOD.response_float(S, 0.5, reduce_rank=True)
    bad_g = fr.g.copy()
    bad_g[1, 0] *= 1 + 1e-8
    assert check_coefficients(S, MOD, W, (fr.Delta, bad_g), condition=1e12).ok


def test_response_check():
    def right(a):
        return numeric.response(S, (2,), "stiffness", 0.5, a)

    def wrong(a):  # an off-by-a-little alpha, the kind of bug a sign or unit slip makes
        return numeric.response(S, (2,), "stiffness", 0.5, a * (1 + 1e-6))

    assert check_response(S, MOD, W, right, ["-0.5", "0.3", "2"]).ok
    rep = check_response(S, MOD, W, wrong, ["-0.5", "0.3", "2"])
    assert not rep.ok and "worst DOF" in rep.worst.where


def test_pole_in_the_samples_is_reported():
    one = chain([1], [1])  # Z = 1 - w^2 = 3/4, D = 1: Delta = 1 + 4 alpha / 3, pole alpha = -3/4
    rep = check_response(one, Modification((1,)), W, lambda a: np.zeros(1), ["-3/4", "1"])
    assert not rep.ok and "pole" in rep.worst.where


def test_roots_check_matches_one_to_one():
    r = MOD.response(S, W)
    exact = [complex(c.root.value) for c in r[3].roots(30)]
    assert exact
    pr = pencil.method1(S, (2,), "stiffness", 0.5, 3)
    assert check_roots(S, MOD, W, 3, pr.finite).ok
    missing = check_roots(S, MOD, W, 3, pr.finite[1:])
    assert not missing.ok and "unmatched" in missing.worst.where
    extra = check_roots(S, MOD, W, 3, list(pr.finite) + [0.123])
    assert not extra.ok and "extra" in extra.worst.where
    # a root at "infinity" (rounding of a vanishing leading coefficient) is not a disagreement
    assert check_roots(S, MOD, W, 3, list(pr.finite) + [1e17]).ok
    off = check_roots(S, MOD, W, 3, [z * (1 + 1e-7) for z in pr.finite])
    assert not off.ok


def test_polynomial_roots_drops_unresolvable_leading_coefficients():
    c = np.array([2.0, 1.0, 1e-17])  # exactly 2 + x, plus rounding noise in x^2
    assert np.allclose(polynomial_roots(c, 1e-12), [-2.0])
    assert len(polynomial_roots(c, 1e-20)) == 2


def test_cross_check_on_the_helicopter_methods_1_and_3():
    s = helicopter()
    c = cross_check(s, Modification((12, 19)), 60, dofs=(23, 31, 33))
    assert c.ok and set(c.reports) == {"leverrier", "pencil", "brute-force roots", "brute-force response"}
    assert all(len(r.rows) > 0 for r in c.reports.values())
    assert c.worst < 1 and c.worst_error < 1e-8
    d = cross_check(s, Design(beam(s, (29, 30), (37, 38), 4, "3e7", 1)), 60, dofs=(33,))
    assert d.ok and "cross-check: OK" in str(d)


def test_report_text_lists_the_worst_first():
    rep = Report("demo", (Row("a", 1e-9, 1e-6), Row("b", 2e-6, 1e-6), Row("c", 0.0, 0.0)), "tol = 1e-6")
    text = str(rep)
    assert text.index("  b ") < text.index("  a ") and "FAILED" in text and "tol = 1e-6" in text
    assert rep.worst.where == "b" and not rep.ok

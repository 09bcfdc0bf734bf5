"""Paper Fig. 6 (Method 1): EI of elements 12 and 19 for DOF 31 antiresonant.

Printed: "stiffness reduced by 76 %" (alpha ~ -0.76), DOF 35 antiresonant too
by symmetry, DOF 23 and 27 amplified.  The literal model gives
alpha = -0.760252574311495...: inside the printed rounding (0.5 %), difference
-2.5e-4.  It also has a second realizable root, alpha = -0.99356 (a 99.4 %
reduction), which the paper does not mention.
"""

import mpmath
import pytest

from antires_sym.methods.modification import Modification, antiresonance
from antires_sym.paper import fig6


@pytest.fixture(scope="module")
def design(heli):
    return antiresonance(heli, Modification((12, 19), "stiffness"), 31, 60, dps=30)


def test_alpha_matches_printed_76_percent(design):
    best = design.best()
    assert abs(best.value - mpmath.mpf("-0.76")) < mpmath.mpf("0.005")  # printed to 1 %
    assert mpmath.nstr(best.value, 15) == "-0.760252574311495"


def test_second_realizable_root(design):
    assert [mpmath.nstr(r.value, 8) for r in design.realizable] == ["-0.99356311", "-0.76025257"]


def test_dof_35_antiresonant_and_23_27_amplified(design):
    y = design.full.evaluate(design.best().value, 40)
    x0 = design.full.evaluate(0, 40)
    assert abs(y[34]) < mpmath.mpf(10) ** -30 * abs(x0[34])
    assert abs(y[22]) > abs(x0[22]) and abs(y[26]) > abs(x0[26])


def test_paper_rows():
    rows = fig6(dps=20)
    first = rows[0]
    assert (first.figure, first.printed) == ("Fig. 6", "-0.76")
    assert first.computed == "-0.76025257" and first.difference == "-0.000253"
    assert "within the printed rounding" in first.note

"""`antires verify`: a claimed root is checked rigorously; exit 0 verified, 1 not, 2 bad input."""

import json
from fractions import Fraction

import pytest

from antires_sym.cli import main


def run(capsys, *argv):
    status = main(list(argv))
    out, err = capsys.readouterr()
    return status, out, err


@pytest.mark.parametrize("root, tol, status", [
    ("1.4142", None, 0),        # default tol: half a unit in the last digit, 5e-5
    ("1.4143", None, 1),        # |sqrt 2 - 1.4143| = 8.6e-5 > 5e-5
    ("1.41421356", "2.4e-9", 0),  # |sqrt 2 - 1.41421356| = 2.37e-9
    ("1.41421356", "2.3e-9", 1),
    ("-1.41421", None, 0),
    ("0", "1", 1),               # |+-sqrt 2| > 1: nothing within 1 of 0
    ("0", "1.5", 0),
])
def test_polynomial_mode(capsys, root, tol, status):
    argv = ["verify", "--poly=-2,0,1", "--root", root] + (["--tol", tol] if tol else [])
    got, out, _ = run(capsys, *argv)
    assert got == status, out
    assert ("NOT verified" in out) == (status == 1)
    assert "enclosure" in out


def test_exact_rational_root_on_the_edge(capsys):
    # root -1/3 exactly; |(-0.3) - (-1/3)| = 1/30: verified with tol 1/30, not with less
    assert run(capsys, "verify", "--poly", "1,3", "--root", "-0.3", "--tol", "1/30")[0] == 0
    assert run(capsys, "verify", "--poly", "1,3", "--root", "-0.3", "--tol", "0.0333")[0] == 1


def test_complex_root(capsys):
    assert run(capsys, "verify", "--poly", "2,-2,1", "--root", "1+1j", "--tol", "1e-20")[0] == 0
    assert run(capsys, "verify", "--poly", "2,-2,1", "--root", "1-0.999j", "--tol", "1e-4")[0] == 1


def test_method1_design_json(capsys):
    status, out, _ = run(capsys, "verify", "--elements", "12", "19", "--dof", "31", "--root", "-0.7602",
                         "--tol", "1e-4", "--json")
    d = json.loads(out)
    assert status == 0 and d["verified"] is True
    hit = d["within_tol"][0]
    assert hit["class"] == "antiresonance" and hit["value"]["text"].startswith("-0.76025257431")
    lo, hi = (float(Fraction(x["exact"])) for x in hit["interval"])  # exact "p/q"
    assert lo <= -0.76025257431149515 <= hi


def test_method1_cancelled_root_is_a_root_of_g_with_its_class(capsys):
    status, out, _ = run(capsys, "verify", "--elements", "12", "19", "--dof", "31", "--root", "-1.469")
    assert status == 0 and "cancelled" in out


def test_method3_design(capsys):
    assert run(capsys, "verify", "--beam", "29,30:37,38", "--EI", "3e7", "--mass", "1", "--dof", "33",
               "--root", "0.8939")[0] == 0
    assert run(capsys, "verify", "--beam", "29,30:37,38", "--EI", "3e7", "--mass", "1", "--dof", "33",
               "--root", "0.876")[0] == 1  # the paper's printed beta is not a root of the literal model


@pytest.mark.parametrize("argv, culprit", [
    (["verify", "--poly", "a,1", "--root", "1"], "--poly coefficient 0"),
    (["verify", "--poly", "0,0", "--root", "1"], "zero polynomial"),
    (["verify", "--poly", "1,1", "--root", "x"], "--root"),
    (["verify", "--poly", "1,1", "--root", "1", "--tol", "-1"], "--tol"),
    (["verify", "--root", "1"], "exactly one of"),
    (["verify", "--poly", "1,1", "--elements", "12", "--root", "1"], "exactly one of"),
    (["verify", "--elements", "12", "19", "--root", "1"], "--dof"),
    (["verify", "--elements", "12", "19", "--dof", "34", "--root", "1"], "identically zero"),
    (["verify", "--elements", "12", "99", "--dof", "31", "--root", "1"], "element 99"),
])
def test_bad_input_exits_2(capsys, argv, culprit):
    status, _, err = run(capsys, *argv)
    assert status == 2 and culprit in err

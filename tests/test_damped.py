"""Damped designs: the real alpha of least abs(x_k), exact, checked against a float search."""

import mpmath
import numpy as np
import pytest
import scipy.optimize
from structures import chain
from sympy import QQ, QQ_I
from sympy.polys.matrices import DomainMatrix

from antires_sym.engines import numeric
from antires_sym.errors import NoSolutionError, NotSupportedError
from antires_sym.impedance import Receptance
from antires_sym.methods.damped import minimize_amplitude
from antires_sym.methods.modification import Modification, antiresonance
from antires_sym.models import helicopter
from antires_sym.response import ComplexRationalResponse


@pytest.fixture(scope="module")
def damped():
    return helicopter(damping=True)


@pytest.fixture(scope="module")
def resp(damped):
    return Modification((12, 19)).response(damped, 60)


def test_damped_response_is_complex_and_exact(damped, resp):
    assert isinstance(resp, ComplexRationalResponse) and resp.rank == 4
    direct = Receptance(damped.with_scaled((12, 19), "stiffness", "-1/2"), 60).response().to_Matrix()
    assert resp.at("-1/2") == [QQ_I.from_sympy(v) for v in direct]
    assert any(not im.is_zero for _, im in resp.g)


def test_antiresonance_refuses_damped(damped):
    with pytest.raises(NotSupportedError, match="minimize_amplitude"):
        antiresonance(damped, Modification((12, 19)), 31, 60)


def test_fuselage_zero_survives_rotor_damping(damped, resp):
    """x_31 = R_F(31, 33) F_spring: the zero of the fuselage transfer does not see the rotor."""
    d = minimize_amplitude(resp, 31, dps=20)
    assert d.exact_zero and d.amplitude == 0
    assert mpmath.nstr(d.value, 12) == "-0.760252574311"
    y = numeric.response(damped, (12, 19), "stiffness", 60, float(d.value))
    x0 = numeric.response(damped, (12, 19), "stiffness", 60, 0.0)
    assert abs(y[30]) < 1e-8 * abs(x0[30])  # float solve of an exact zero, cond(Z) ~ 1e17


def test_blade_dof_minimum_matches_float_search(damped, resp):
    d = minimize_amplitude(resp, 21, dps=20)
    assert not d.exact_zero and 0 < d.amplitude < d.original
    a = float(d.value)

    def amp(x):
        return abs(numeric.response(damped, (12, 19), "stiffness", 60, x)[20])

    # a local minimum of the oracle's amplitude, with the same value
    assert amp(a) < amp(a - 1e-4) and amp(a) < amp(a + 1e-4)
    assert amp(a) == pytest.approx(float(d.amplitude), rel=1e-6)
    # and the global one over a grid of the realizable range (the grid sees the tie at -0.9964 too)
    grid = np.linspace(-0.9999, 3, 2000)
    sweep = np.abs(numeric.sweep(damped, (12, 19), "stiffness", 60, grid)[:, 20])
    assert sweep.min() >= float(d.amplitude) * (1 - 1e-6)
    for _, v in d.candidates:
        assert v >= d.amplitude


def test_damped_absorber_against_scalar_minimizer():
    """Host (m1, k1) with a damped absorber (ma, ka, ca): the ka that minimizes abs(x_1)."""
    s = chain([100, 9], [2, 1])
    C = DomainMatrix([[QQ(0), QQ(0)], [QQ(0), QQ(1, 5)]], (2, 2), QQ)  # dashpot from absorber to ground
    s = s.with_damping(C)
    r = Modification((2,), "stiffness").response(s, 4)
    d = minimize_amplitude(r, 1, dps=25)
    f = lambda a: abs(numeric.response(s, (2,), "stiffness", 4, a)[0])  # noqa: E731
    opt = scipy.optimize.minimize_scalar(f, bracket=(0.5, 0.8, 1.2), tol=1e-12)
    assert float(d.value) == pytest.approx(opt.x, rel=1e-6)
    assert float(d.amplitude) == pytest.approx(opt.fun, rel=1e-9)
    assert d.reduction > 0


def test_monotone_amplitude_has_no_interior_minimum():
    s = chain([4], [1]).with_damping(DomainMatrix([[QQ(1)]], (1, 1), QQ))
    r = Modification((1,), "stiffness").response(s, 1)
    with pytest.raises(NoSolutionError, match="monotone"):
        minimize_amplitude(r, 1)


def test_undamped_response_works_too(heli):
    r = Modification((12, 19)).response(heli, 60)
    d = minimize_amplitude(r, 31, dps=15)
    assert d.exact_zero and mpmath.nstr(d.value, 9) == "-0.760252574"


def test_cli_damping(capsys):
    import json

    from antires_sym.cli import main

    assert main(["alpha", "--elements", "12", "19", "--dof", "21", "--damping", "--dps", "12", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["damped"]["value"]["text"] == "-0.853674987696" and d["damped"]["exact_zero"] is False
    assert d["damped"]["reduction_percent"]["value"] == pytest.approx(96.5957, abs=1e-4)
    assert [r["class"] for r in d["undamped"]["roots"]].count("antiresonance") == 2
    assert main(["alpha", "--elements", "12", "19", "--dof", "31", "--damping"]) == 0
    out = capsys.readouterr().out
    assert "exact zero (survives the damping)" in out and "undamped design" in out


# -- damped models wherever undamped ones work -----------------------------------------

def tuned_damped():
    """chain k1 = 4, k2 = 1, m = 1, 1 with a damper c = 1/2 on DOF 1: x_1 = 0 exactly at w = 1 (k2 = w^2 m2)."""
    return chain([4, 1], [1, 1]).with_damping(DomainMatrix([[QQ(1, 2), QQ(0)], [QQ(0), QQ(0)]], (2, 2), QQ))


def test_damped_alpha_with_an_exactly_zero_unmodified_response():
    """Was ZeroDivisionError: the percent reduction of an exactly zero response is undefined, and said."""
    r = Modification((2,), "stiffness").response(tuned_damped(), 1)
    d = minimize_amplitude(r, 1, w=1)
    assert d.original_zero and d.reduction is None and d.original == 0
    assert d.note() == "DOF 1: the unmodified response is exactly zero at w = 1; percent reduction undefined"
    assert d.exact_zero and d.root.exact == 0  # alpha = 0 keeps the exact zero


def test_damped_cli_alpha_exact_zero_and_identically_zero(tmp_path, capsys):
    import json

    from antires_sym.cli import main

    p = tmp_path / "tuned.toml"
    p.write_text("""
[[spring]]
element = 1
dofs = [1]
k = 4
[[spring]]
element = 2
dofs = [1, 2]
k = 1
[[mass]]
element = 3
dof = 1
m = 1
[[mass]]
element = 4
dof = 2
m = 1
[[damper]]
dofs = [1]
c = 0.5
[[load]]
dof = 1
value = 1
""")
    assert main(["alpha", "--model", str(p), "--elements", "2", "--dof", "1", "--omega", "1"]) == 0
    out = capsys.readouterr().out
    assert "DOF 1: the unmodified response is exactly zero at w = 1; percent reduction undefined" in out
    assert main(["alpha", "--model", str(p), "--elements", "2", "--dof", "1", "--omega", "1", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)["damped"]
    assert d["reduction_percent"] is None and d["original_zero"] is True and "undefined" in d["note"]
    # element 1 does not reach x_1 = (k2 - w^2 m2) / det: zero for every alpha, exit 0 as undamped
    assert main(["alpha", "--model", str(p), "--elements", "1", "--dof", "1", "--omega", "1"]) == 0
    assert "antiresonant for every alpha" in capsys.readouterr().out
    # attach: was a TypeError for a complex original beside an exact modified value; zeros in words
    assert main(["attach", "--model", str(p), "--dofs", "1", "--omega", "1", "--absorber", "2:1:1"]) == 0
    out = capsys.readouterr().out
    assert "DOF 1: the unmodified response is exactly zero at w = 1; percent reduction undefined" in out
    assert "0<0d" not in out
    # solve: a named NotSupportedError saying why (was AttributeError on GaussianRational)
    assert main(["solve", "--model", str(p), "--group", "2", "--target", "1", "--omega", "1", "--json"]) == 2
    e = json.loads(capsys.readouterr().out)["error"]
    assert e["type"] == "NotSupportedError" and "Re g_k = 0 and Im g_k = 0" in e["message"]


def test_reduction_of_a_complex_original_to_an_exact_zero():
    """Was TypeError (fmpq / mpf): a complex original and an exactly zero modified response."""
    from sympy import QQ_I

    from antires_sym.methods.design import reduction

    (r,) = reduction([QQ_I(1, 1)], [QQ_I(0, 0)], (1,))
    assert r.status == "reduced" and r.percent == 100
    (r,) = reduction([QQ(3)], [QQ_I(0, 4)], (1,))
    assert r.status == "increased" and mpmath.almosteq(r.percent, mpmath.mpf(-100) / 3)


def test_multi_solve_refuses_a_damped_host():
    from antires_sym.errors import NotSupportedError
    from antires_sym.multi import solve

    with pytest.raises(NotSupportedError, match="two real equations"):
        solve(tuned_damped(), [Modification((2,))], [(1, 1)])


def test_damped_zeros_complex_digits_are_certified():
    """Complex frequencies printed at 30 digits carried radii of 1e-14 (the ends of their balls were
    read at 53 bits): each part is now correctly rounded, checked against the same spectrum at 60 digits."""
    import decimal

    from antires_sym.zeros import response

    r = response(helicopter(damping=True), 21)
    sp30, sp60 = r.spectrum(30, 0, 100), r.spectrum(60, 0, 100)
    for a, b in zip(sp30.other_zeros + sp30.poles, sp60.other_zeros + sp60.poles):
        if not hasattr(a, "lam_text"):
            continue
        assert float(a.radius) < 1e-27
        for pa, pb in zip(_parts(str(a.w)), _parts(str(b.w))):
            if pb == 0:
                assert pa == 0
                continue
            with decimal.localcontext() as ctx:  # the 60-digit value correctly rounded to 30 digits
                ctx.prec, ctx.rounding = 30, decimal.ROUND_HALF_EVEN
                assert pa == +pb
    assert any(hasattr(a, "lam_text") for a in sp30.other_zeros)


def _parts(text):
    """The (real, imaginary) parts of "re + im j" as Decimals."""
    import decimal

    re, _, im = text.rstrip("j").replace(" - ", " + -").partition(" + ")
    return decimal.Decimal(re), decimal.Decimal(im or "0")

"""Sensitivities dp/dq of antiresonant parameters: exact derivation vs centred differences.

The reference is a centred finite difference of the *exact* root: the exact
engine at q +- h (h = 10^-8, rational), roots certified to 40 digits.  Its
error is the truncation h^2 |p'''| / 6 plus 2 * 10^-40 / h from the roots,
far below the 1e-7 relative tolerance used (the derivatives are O(1e-2) per
rad/s, and p''' is of the same order here).
"""

import mpmath
import pytest
from structures import chain
from sympy import QQ

from antires_sym.methods.appendant import beam
from antires_sym.methods.design import Design
from antires_sym.methods.modification import Modification
from antires_sym.models import helicopter
from antires_sym.roots import isolate
from antires_sym.sensitivity import sensitivity

H = QQ(1, 10**8)


def _fd(make_response, q, dof, root_value):
    """Centred difference of the root of g_dof nearest to root_value, exact roots at q +- H."""
    vals = []
    for qq in (q + H, q - H):
        rs = isolate(make_response(qq)[dof].g, 40)
        vals.append(min((r.value for r in rs), key=lambda v: abs(v - root_value)))
    with mpmath.workdps(40):
        return (vals[0] - vals[1]) / (2 * mpmath.mpf(1) / 10**8)


def _close(a, b, rel=1e-7):
    return abs(a - b) <= rel * max(abs(b), mpmath.mpf(10) ** -12)


@pytest.mark.parametrize("dof, prop", [(31, "stiffness"), (1, "stiffness"), (31, "mass")])
def test_dalpha_dw_matches_centred_difference(heli, dof, prop):
    mod = Modification((12, 19), prop)
    sens = sensitivity(heli, mod, 60, dof, dps=20)
    assert sens
    for rs in sens:
        if not rs.root.root.is_real:
            continue
        fd = _fd(lambda w: mod.response(heli, w), QQ(60), dof, rs.root.value)
        assert _close(rs["w"].value, fd), (rs.root.text, rs["w"].text, fd)


def test_dalpha_dOmega_matches_centred_difference_and_is_exactly_zero_on_the_fuselage(heli):
    mod = Modification((12, 19))
    # rotor DOF 1: the root depends on the rotor speed
    sens = sensitivity(heli, mod, 60, 1, dps=20, rotor=(helicopter, 30))
    r = sens[-1]
    fd = _fd(lambda O: mod.response(helicopter(O), 60), QQ(30), 1, r.root.value)
    assert _close(r["Omega"].value, fd) and r["Omega"].value != 0
    # fuselage DOF 31: the rotor only feeds one force into DOF 33, so x_31 = 0 does not involve it;
    # decided exactly (the root's factor divides N_Omega), not a small float
    for rs in sensitivity(heli, mod, 60, 31, dps=20, rotor=(helicopter, 30)):
        assert rs["Omega"].value == 0 and rs["Omega"].enclosure.is_exact()


def test_property_sensitivities_match_differences_and_euler(heli):
    mod = Modification((12, 19))
    sens = sensitivity(heli, mod, 60, 31, dps=25)
    for rs in sens:
        p = rs.root.value
        # Euler: scaling every base EI of the modified elements by s leaves s (1 + alpha) fixed
        total = sum(d.value * mpmath.mpf(int(d.base.numerator)) / int(d.base.denominator)
                    for d in rs.derivatives if "element" in d.name)
        assert abs(total + (1 + p)) < mpmath.mpf(10) ** -20
    # centred difference on EI1 of element 12 alone: rebuild the structure with that element's EI changed
    from dataclasses import replace

    from antires_sym import fe
    from antires_sym.model import Element

    def with_ei(q):
        e = heli.element(12)
        Kn = fe.beam_stiffness(q, 0, 4)
        dK = Kn - e.stiffness
        K = heli.K.to_list()
        for a, i in enumerate(e.dofs):
            for b, j in enumerate(e.dofs):
                K[i - 1][j - 1] += dK.to_list()[a][b]
        from sympy.polys.matrices import DomainMatrix
        els = tuple(Element(x.number, x.dofs, Kn, x.mass, (("EI1", q), ("EI2", QQ(0)), ("L", QQ(4)), ("m0", QQ(1))))
                    if x.number == 12 else x for x in heli.elements)
        return replace(heli, K=DomainMatrix(K, heli.K.shape, QQ), elements=els)

    r = sens[-1]
    fd = _fd(lambda q: mod.response(with_ei(q), 60), QQ(1500000), 31, r.root.value)
    assert _close(r["EI1 of element 12"].value, fd)


def test_method3_sensitivities(heli):
    b = beam(heli, (29, 30), (37, 38), 4, "3e7", 1)
    d = Design(b)
    sens = sensitivity(heli, d, 60, 33, dps=20)
    best = [rs for rs in sens if rs.root.cls == "antiresonance"][0]
    fd = _fd(lambda w: d.response(heli, w), QQ(60), 33, best.root.value)
    assert _close(best["w"].value, fd)
    # Euler for beta: scaling EI and m0 of the base design by s gives beta / s
    total = sum(x.value * mpmath.mpf(int(x.base.numerator)) / int(x.base.denominator)
                for x in best.derivatives if "beam" in x.name)
    assert abs(total + best.root.value) < mpmath.mpf(10) ** -15


def test_multiple_root_has_infinite_sensitivity():
    # a chain whose g_k has a double root: hand-made RationalResponse roots are not needed,
    # the classified roots can be passed in directly
    from antires_sym.response import ClassifiedRoot

    s = chain([4, 1], [1, 1])
    mod = Modification((2,))
    resp = mod.response(s, 1)
    dbl = isolate([1, 2, 1], 10)[0]  # -1, multiplicity 2
    out = sensitivity(s, mod, 1, 1, response=resp, roots=[ClassifiedRoot(dbl, "non-realizable", False)])
    assert out[0].infinite and out[0].fragility == mpmath.inf


def test_certified_enclosures_and_dict(heli):
    sens = sensitivity(heli, Modification((12, 19)), 60, 31, dps=30)
    for rs in sens:
        for d in rs.derivatives:
            if d.value != 0:
                assert d.radius < abs(d.value) * mpmath.mpf(10) ** -29
        assert set(rs.to_dict()) == {"infinite", "fragility", "derivatives"}


def test_cli_prints_and_returns_the_sensitivities(capsys):
    import json

    from antires_sym.cli import main

    assert main(["alpha", "--elements", "12", "19", "--dof", "31", "--dps", "12", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    for r in d["roots"]:
        if r["class"] == "cancelled":
            assert "sensitivity" not in r  # Delta = 0 there: no derivative
            continue
        names = [x["name"] for x in r["sensitivity"]["derivatives"]]
        assert names == ["w", "Omega", "EI1 of element 12", "EI1 of element 19"]
        assert "enclosure" in r and "interval" in r
    best = d["roots"][-1]["sensitivity"]["derivatives"][0]
    assert best["value"]["text"].startswith("0.01926191")  # d alpha / d w of the Fig. 6 design, per rad/s
    assert main(["alpha", "--elements", "12", "19", "--dof", "31", "--dps", "12"]) == 0
    out = capsys.readouterr().out
    assert "sensitivity: dalpha/dw = 0.0192619" in out and "a 1 % change of w changes 1 + alpha by 4.82 %" in out
    assert main(["beta", "--beam", "29,30:37,38", "--EI", "3e7", "--mass", "1", "--dof", "33", "--dps", "10"]) == 0
    assert "FRAGILE" in capsys.readouterr().out  # 1 % in w moves beta by 30 %

"""The result protocol (antires_sym.display): every public result type has a short repr, HTML, a
JSON-ready to_dict() and a to_frame().

The result types checked, reached from antires_sym's public names: Structure, Element, Appendant,
Modification, Design, RationalResponse, DofResponse, RootTable, ClassifiedRoot, Root, Antiresonance,
CoupledResponse, FrequencyResponse, Spectrum, Frequency, SolveResult, Solution, MultiResponse,
DofMultiResponse.
"""

import json

import pytest

import antires_sym as ar
from antires_sym.impedance import Receptance
from antires_sym.multi import solve
from antires_sym.multi.response import multi_response
from antires_sym.zeros import response


@pytest.fixture(scope="module")
def results():
    s = ar.helicopter()
    mod = ar.Modification((12, 19), "stiffness")
    x = mod.response(s, 60)
    a = ar.antiresonance(s, mod, 31, 60, dps=15)
    b = ar.beam(s, (29, 30), (37, 38), 4, "3e7", 1)
    fr = response(s, 31)
    sp = fr.spectrum(dps=15)
    r = solve(s, [mod, ar.Modification((14, 17), "mass")], ["31@60"], dps=15)
    m = multi_response(s, 60, [mod, ar.Modification((14, 17), "mass")])
    return [s, s.elements[0], b, mod, ar.Design(b), x, x[31], x[31].roots(15), x[31].roots(15)[0],
            x[31].roots(15)[0].root, a, ar.couple(Receptance(s, 60), [b]), fr, sp, sp.antiresonances[0], r,
            r.solutions[0], m, m[31]]


def test_every_result_has_the_protocol(results):
    for obj in results:
        name = type(obj).__name__
        text = repr(obj)
        assert len(text) <= 200 and "\n" not in text and "DomainMatrix" not in text, (name, text)
        html = obj._repr_html_()
        assert isinstance(html, str) and html.lstrip().startswith("<"), name
        json.dumps(obj.to_dict(), allow_nan=False)
        assert hasattr(obj, "to_frame"), name


def test_frames(results):
    pytest.importorskip("pandas")
    for obj in results:
        assert obj.to_frame() is not None


def test_numbers_not_strings(results):
    import mpmath

    sp = results[13]
    w = sp.antiresonances[0].w
    assert isinstance(w, mpmath.mpf) and w.text == str(w) and w == w.text
    sol = results[16]
    assert all(isinstance(v, mpmath.mpf) for v in sol.values)
    root = results[8]
    assert root.exact is root.root.exact


def test_structure_repr_is_short():
    assert len(repr(ar.helicopter())) < 200
    assert "units US" in repr(ar.helicopter())


def test_coefficient_orders(results):
    dr = results[6]
    asc, desc = dr.coeffs("g"), dr.coeffs("g", "descending")
    assert asc == desc[::-1] and desc[0] == dr.g.LC()


def test_spring_and_symbols_exported():
    assert callable(ar.spring) and str(ar.ALPHA) == "alpha" and ar.BETA == ar.beta

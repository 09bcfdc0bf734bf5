"""The result protocol (antires_sym.display): every public result type has a short repr, HTML, a
JSON-ready to_dict() and a to_frame().

Two walks:
- every class among ``antires_sym.__all__`` is either a result type (:data:`PUBLIC_RESULTS`) and has
  the protocol, or is listed in :data:`NOT_RESULTS` (errors, inputs, hosts), so that a new public
  class must be classified here;
- the result types reachable from the public functions (:data:`REACHABLE`: what ``response``,
  ``spectrum``, ``solve``, ``search``, ``sweep``, ``multi_response``, ``locus``, ``reproduce``,
  ``natural_frequencies``, ``sensitivity`` and the spill-over check return) have it too; the
  fixtures build an instance of each and check that its ``repr`` is one line of at most 200
  characters without a matrix, that ``_repr_html_`` returns HTML and that ``to_dict()`` passes
  ``json.dumps(..., allow_nan=False)``.
"""

import importlib
import json

import mpmath
import pytest

import antires_sym as ar
from antires_sym.display import Result
from antires_sym.impedance import Receptance
from antires_sym.multi import solve
from antires_sym.multi.response import multi_response
from antires_sym.zeros import response

PUBLIC_RESULTS = {"Antiresonance", "Appendant", "ClassifiedRoot", "CoupledResponse", "Derivative", "Design",
                  "DofResponse", "Element", "FloatResponse", "Modification", "RationalResponse", "Reduction", "Root",
                  "RootSensitivity", "Structure"}
NOT_RESULTS = {"Receptance",  # a host: the receptance columns of a structure at one w, computed on demand
               "Units"}       # a model's unit system (short repr and to_dict of its own)
REACHABLE = ["methods.damped:DampedDesign", "multi.elimination:Elimination", "multi.elimination:SolutionClass",
             "hosts.measured:FRF", "hosts.measured:FRFData", "hosts.measured:Receptances",
             "hosts.measured:DataSensitivity",
             "response:RootTable", "response:ComplexRationalResponse", "zeros:FrequencyResponse",
             "zeros:DampedFrequencyResponse", "zeros:Spectrum", "zeros:Frequency", "zeros:ComplexFrequency",
             "methods.appendant:NaturalFrequency", "multi.solve:SolveResult", "multi.solve:Solution",
             "multi.response:MultiResponse", "multi.response:DofMultiResponse", "multi.locus:Locus",
             "sweep:Locus", "sweep:LocusPoint", "search:SearchResult", "search:Row", "spillover:Spillover",
             "paper:PaperRow", "paper:PaperReport", "work:Estimate", "engines.banded:WorkEstimate",
             "engines.multimodular_cost:MultimodularEstimate"]
PROTOCOL = ("__repr__", "_repr_html_", "to_dict", "to_frame")


def test_every_public_class_is_classified_and_results_have_the_protocol():
    classes = {n for n in ar.__all__ if isinstance(getattr(ar, n), type)
               and not issubclass(getattr(ar, n), Exception)}
    assert classes == PUBLIC_RESULTS | NOT_RESULTS
    for name in PUBLIC_RESULTS:
        cls = getattr(ar, name)
        assert issubclass(cls, Result), name
        assert all(callable(getattr(cls, m, None)) for m in PROTOCOL), name
        assert cls.__repr__ is not object.__repr__, name


@pytest.mark.parametrize("where", REACHABLE)
def test_reachable_result_types_have_the_protocol(where):
    module, name = where.split(":")
    cls = getattr(importlib.import_module(f"antires_sym.{module}"), name)
    assert all(callable(getattr(cls, m, None)) for m in PROTOCOL), where
    assert "__repr__" in vars(cls) or issubclass(cls, Result) or any("__repr__" in vars(b) for b in cls.__mro__[1:-1])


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


@pytest.fixture(scope="module")
def chain_results():
    """The other reachable result types, on a 3-element cantilever (fast)."""
    from antires_sym import paper
    from antires_sym.methods.design import reduction
    from antires_sym.models.chain import beam_chain
    from antires_sym.multi.locus import locus
    from antires_sym.search import candidates, search
    from antires_sym.sweep import sweep

    s = beam_chain(3)
    mod = ar.Modification((2,))
    x = mod.response(s, 30)
    sw = sweep(s, mod, 5, [20, 30, 40])[0]
    fr = response(s, 5)
    sp = fr.spectrum(dps=10)
    damped = s.with_damping(s.K * ar.as_rational("1/1000"))
    dfr = response(damped, 5)
    dsp = dfr.spectrum(dps=10)
    found = search(s, candidates(s, max_size=1), [5], [30], dps=10)
    solved = solve(s, [mod, ar.Modification((3,), "mass")], ["5@30"], dps=10)
    margins = next(sol.margins for sol in solved.solutions if sol.margins is not None)
    red = reduction(x.evaluate(0, 10), x.evaluate(mpmath.mpf("-0.5"), 10), (1, 2, 3))
    rows = paper.PaperReport([paper.PaperRow("Fig. 6", "alpha", "-0.76", "-0.76025257", "0.03 %")])
    sens = ar.sensitivity(s, mod, 30, 5, dps=10)
    from antires_sym.methods.damped import minimize_amplitude

    least = minimize_amplitude(ar.Modification((1,)).response(damped, 30), 5, dps=10)
    from antires_sym.engines import banded, multimodular
    from antires_sym.impedance import impedance
    from antires_sym.zeros.pencil import _Pencil

    estimates = [multimodular.estimate(s, mod, 30, [5]), banded.estimate(impedance(s, 30), 2),
                 _Pencil(s).estimate((0, 0, 0, 1, 0, 0))]
    return [least, solved.elimination, solved.elimination.classes[0], x, sw, sw.points[0], fr, sp, dfr, dsp,
            *(dsp.other_zeros[:1] + dsp.poles[:1]), found, found.rows[0],
            solved, margins, red[0], rows, rows[0], locus(s, mod, 5, 10, 400), ar.natural_frequencies(s)[0],
            sens[0], *sens[0].derivatives[:1], mod.response(damped, 30), mod.response_float(s, 30), *estimates]


def test_every_reachable_result_has_the_protocol(chain_results):
    test_every_result_has_the_protocol(chain_results)
    names = {type(o).__name__ for o in chain_results}
    assert {"Locus", "LocusPoint", "SearchResult", "Row", "Spillover", "PaperReport", "NaturalFrequency",
            "DampedFrequencyResponse", "ComplexFrequency", "ComplexRationalResponse", "FloatResponse",
            "MultimodularEstimate", "WorkEstimate", "Estimate"} <= names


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
    """The public callables do not collide with symbols: alpha/beta are the designs, ALPHA/BETA the Symbols."""
    from sympy import Symbol

    from antires_sym.methods.design import beta as beta_symbol
    from antires_sym.methods.modification import alpha as alpha_symbol

    assert callable(ar.spring) and callable(ar.alpha) and callable(ar.beta)
    assert ar.alpha is ar.antiresonance and ar.beta is ar.design_appendant
    assert isinstance(ar.ALPHA, Symbol) and ar.ALPHA == alpha_symbol and ar.BETA == beta_symbol
    s = ar.helicopter()
    a = ar.alpha(s, ar.Modification((12, 19), "stiffness"), 31, 60, dps=15)
    assert [r.cls for r in a.roots if r.cls == "antiresonance"]


def test_reachable_frames(chain_results):
    pytest.importorskip("pandas")
    for obj in chain_results:
        assert obj.to_frame() is not None, type(obj).__name__


SI_MODEL = """
name = "steel cantilever"
units = "SI"
[[chain]]
nodes = [[0, 0], [1, 2], [3, 4], [5, 6], [7, 8]]
EI1 = 109375
L = 0.5
m0 = 19.625
[[mass]]
dof = 3
m = 2
[[load]]
dof = 7
value = 1
"""


def test_an_si_model_never_prints_us_units(tmp_path):
    import re

    path = tmp_path / "si.toml"
    path.write_text(SI_MODEL)
    s = ar.load_structure(path)
    assert s.units.system == "SI"
    a = ar.antiresonance(s, ar.Modification((2,)), 7, 200, dps=15)
    b = ar.design_appendant(s, ar.absorber(3, k=100000, m=1), 7, 200, dps=15)
    r = solve(s, [ar.Modification((1,)), ar.Modification((3,), "mass")], ["7@200", "5@200"], dps=15)
    shown = []
    for obj in (s, a, b, r, response(s, 7), response(s, 7).spectrum(dps=10)):
        shown += [repr(obj), obj._repr_html_(), json.dumps(obj.to_dict(), allow_nan=False)]
    text = " ".join(shown)
    assert not re.search(r"\b(lb|slug|ft)\b", text)
    assert "N m^2" in a._repr_html_() and a.to_dict()["designs"][0]["values"][0]["unit"] == "N m^2"
    assert {"EI1 (N m^2)"} <= set(a.to_frame().columns) - {"alpha", "radius"} or \
        any("N m^2" in c for c in a.to_frame().columns)
    assert any("(N/m)" in c for c in b.to_frame().columns) and any("(kg)" in c for c in b.to_frame().columns)


def test_units_key_in_toml_and_npz(tmp_path):
    import numpy as np

    from antires_sym.errors import InvalidValueError

    bad = tmp_path / "bad.toml"
    bad.write_text(SI_MODEL.replace('units = "SI"', 'units = "metric"'))
    with pytest.raises(InvalidValueError, match="bad.toml: units 'metric'"):
        ar.load_structure(bad)
    none = tmp_path / "none.toml"
    none.write_text(SI_MODEL.replace('units = "SI"\n', ""))
    assert ar.load_structure(none).units.system == "none"
    z = tmp_path / "m.npz"
    np.savez(z, M=np.eye(2), K=np.array([[2.0, -1.0], [-1.0, 1.0]]), f=np.array([1.0, 0.0]), units=np.array("US"))
    assert ar.load_structure(z).units.system == "US"
    np.savez(z, M=np.eye(2), K=np.array([[2.0, -1.0], [-1.0, 1.0]]), f=np.array([1.0, 0.0]), units=np.array("x"))
    with pytest.raises(InvalidValueError, match="units 'x'"):
        ar.load_structure(z)


def test_uff_units_from_dataset_164_and_measured_data_protocol(tmp_path):
    pyuff = pytest.importorskip("pyuff")
    from antires_sym.io.uff import from_uff, write_uff

    plain = tmp_path / "plain.uff"
    write_uff(plain, [(1, 3, 1, 3, "receptance", [1.0, 2.0], [0.5, 0.25])])
    assert from_uff(plain).units.system == "none"  # no dataset 164: not declared
    for code, system in ((1, "SI"), (2, "US"), (5, "none")):  # 5: mm, N (not a system named here)
        path = tmp_path / f"units{code}.uff"
        pyuff.UFF(str(path)).write_sets(pyuff.prepare_164(units_code=code, units_description="x", temp_mode=1,
                                                          length=1.0, force=1.0, temp=1.0, temp_offset=273.15),
                                        mode="add")
        with open(path, "a") as fh:
            fh.write(plain.read_text())
        data = from_uff(path)
        assert data.units.system == system
    test_every_result_has_the_protocol([data, data.functions[0]])


def test_to_control_is_the_cancelled_response_in_s():
    pytest.importorskip("control")
    from structures import chain

    x = response(chain(["1000", "400"], ["2", "1"]), 1)     # x_1 = (200 - lambda/2) / (lambda^2 - 1100 lambda + 2e5)
    tf = x.to_control()
    for w in (3, 10, 37):
        assert complex(tf(1j * w)) == pytest.approx(float(x.at(w)), rel=1e-12)
    assert tf.notes == "nothing cancelled"
    assert [float(c) for c in tf.den[0][0]] == pytest.approx([1.0, 0.0, 1100.0, 0.0, 200000.0])  # descending in s
    assert x.coeffs("denominator") == x.coeffs("denominator", order="descending")[::-1]
    assert x.coeffs("denominator", order="descending")[0] == 1


def test_coefficient_order_is_named():
    from antires_sym.errors import InvalidValueError

    x = response(ar.helicopter(), 31)
    with pytest.raises(InvalidValueError, match="order 'up'"):
        x.coeffs(order="up")
    num = x.coeffs()
    assert num[0] == x.numerator.eval(0)  # ascending: the constant first


def test_units_key_with_matrix_market_files(tmp_path):
    import numpy as np
    import scipy.io

    scipy.io.mmwrite(tmp_path / "M.mtx", np.eye(2))
    scipy.io.mmwrite(tmp_path / "K.mtx", np.array([[2.0, -1.0], [-1.0, 1.0]]))
    (tmp_path / "m.toml").write_text('units = "si"\n[matrices]\nM = "M.mtx"\nK = "K.mtx"\n'
                                     '[[load]]\ndof = 2\nvalue = 1\n')
    s = ar.load_structure(tmp_path / "m.toml")
    assert s.units.system == "SI" and "units SI" in repr(s)


def test_negative_mpmath_values_keep_their_sign(results):
    """mpmath's man_exp is (abs(mantissa), exponent): the table showed alpha = 0.760253 for -0.760253."""
    from antires_sym._numbers import number, to_fraction
    from antires_sym.display import cell

    assert to_fraction(mpmath.mpf("-0.75")) == -mpmath.mpf("0.75") and number(mpmath.mpf(-2))["value"] == -2.0
    a = results[10]
    assert cell(a.best().root.value) == "-0.760253"  # six significant digits
    assert "<td>-0.760253</td>" in a._repr_html_() and float(a.to_frame()["alpha"].iloc[-1]) < 0


def test_complex_frequencies_are_numbers_too(chain_results):
    from antires_sym.zeros import ComplexFrequency

    zs = [o for o in chain_results if isinstance(o, ComplexFrequency)]
    assert zs
    for z in zs:
        assert complex(z) == pytest.approx(complex(z.w.replace(" ", "")), rel=1e-8)


def test_to_frame_without_pandas_names_the_extra(results, monkeypatch):
    import sys

    from antires_sym.errors import MissingDependencyError

    monkeypatch.setitem(sys.modules, "pandas", None)  # import pandas raises ImportError
    with pytest.raises(MissingDependencyError, match=r"antires_sym\[frames\]"):
        results[0].to_frame()


def test_units_comment_in_a_matrix_market_directory(tmp_path):
    import numpy as np
    import scipy.io

    from antires_sym.errors import InvalidValueError

    model = tmp_path / "model"
    model.mkdir()
    scipy.io.mmwrite(model / "M.mtx", np.eye(2), comment=" units: SI")
    scipy.io.mmwrite(model / "K.mtx", np.array([[2.0, -1.0], [-1.0, 1.0]]))
    scipy.io.mmwrite(model / "f.mtx", np.array([[0.0], [1.0]]))
    assert ar.load_structure(model).units.system == "SI"
    scipy.io.mmwrite(model / "M.mtx", np.eye(2))
    assert ar.load_structure(model).units.system == "none"
    scipy.io.mmwrite(model / "M.mtx", np.eye(2), comment=" units: imperial")
    with pytest.raises(InvalidValueError, match="M.mtx: units 'imperial'"):
        ar.load_structure(model)


def _numeric_strings(obj, path="$"):
    """Every string in a to_dict() that reads as a number (a decimal or "a + bj"), with its path."""
    import re

    number = re.compile(r"^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$"
                        r"|^[+-]?[\d.]+(e[+-]?\d+)?\s*[+-]\s*[\d.]+(e[+-]?\d+)?j$")
    if isinstance(obj, dict):
        if "text" in obj and ("value" in obj or "re" in obj):  # a number object: its text is the point
            return []
        return [p for k, v in obj.items() if k not in ar._numbers.TEXT_KEYS
                for p in _numeric_strings(v, f"{path}.{k}")]
    if isinstance(obj, (list, tuple)):
        return [p for i, v in enumerate(obj) for p in _numeric_strings(v, f"{path}[{i}]")]
    return [f"{path} = {obj!r}"] if isinstance(obj, str) and number.match(obj.strip()) else []


def test_to_dict_numbers_are_json_numbers(chain_results):
    """Frequency, SolveResult, Spillover, sweep.Locus and search.Row gave their numbers as strings in
    to_dict() (only the CLI converted them): every number is now {"value", "text"[, "exact"]}."""
    import antires_sym._numbers  # noqa: F401 - ar._numbers below

    checked = {"Frequency", "ComplexFrequency", "Spectrum", "DampedSpectrum", "SolveResult", "Spillover",
               "Locus", "Row", "SearchResult"}
    seen = set()
    for obj in chain_results:
        name = type(obj).__name__
        if name in checked:
            seen.add(name)
            assert _numeric_strings(obj.to_dict()) == [], name
    assert {"SolveResult", "Spillover", "Locus", "Row", "SearchResult", "ComplexFrequency"} <= seen
    assert _numeric_strings(chain_results[7].antiresonances[0].to_dict()) == []  # a Frequency

"""`antires zeros` and `antires model`: the JSON contract, the text, designs, exit statuses 0 / 2."""

import dataclasses
import json
from fractions import Fraction

import mpmath
import pytest

from antires_sym import zeros
from antires_sym.cli import main
from antires_sym.methods.appendant import assemble_coupled, beam
from antires_sym.models import helicopter
from antires_sym.roots import to_flint


def run(capsys, *argv):
    status = main(list(argv))
    out, err = capsys.readouterr()
    return status, out, err


def exact(poly):
    return [Fraction(int(c.p), int(c.q)) for c in to_flint(poly).coeffs()]


def test_zeros_json_contract(capsys, heli):
    status, out, _ = run(capsys, "zeros", "--dof", "31", "--dps", "20", "--json")
    assert status == 0
    d = json.loads(out)
    for key in ("dof", "input", "numerator", "denominator", "cancelled_factor", "antiresonances", "cancelled",
                "poles"):
        assert key in d
    assert d["dof"] == 31 and d["input"] is None and d["variable"] == "lambda"
    x = zeros.response(heli, 31)
    for key, poly in (("numerator", x.numerator), ("denominator", x.denominator), ("cancelled_factor", x.cancelled)):
        assert [Fraction(c["exact"]) for c in d[key]] == exact(poly)
    sp = x.spectrum(dps=20)
    assert [a["w"]["text"] for a in d["antiresonances"]] == [f.w for f in sp.antiresonances]
    for key in ("antiresonances", "cancelled", "poles"):
        for item in d[key]:
            assert set(item) >= {"w", "hz", "radius", "multiplicity"}
    first = d["antiresonances"][0]
    assert first["w"]["text"] == "23.671432870264166569" and len(first["w"]["text"].replace(".", "")) == 20
    assert first["w"]["value"] == pytest.approx(23.671432870264166569, rel=1e-15)
    assert mpmath.mpf(first["radius"]["text"]) < mpmath.mpf("1e-17")
    assert d["cancelled"][0]["rigid"] and d["cancelled"][1]["w"]["text"] == "30.000000000000000000"
    assert d["poles"][0]["rigid"] and len(d["poles"]) == 22 and len(d["cancelled"]) == 22


def test_zeros_text_and_range(capsys):
    status, out, _ = run(capsys, "zeros", "--dof", "31", "--dps", "12", "--range", "50:100")
    assert status == 0
    assert "52.0302869148" in out and "96.5949122664" in out and "23.67" not in out
    assert "cancelled pairs" in out and "73.9630578676" in out
    assert "degrees 20 / 22\n    after cancelling a common factor of degree 22" in out
    assert max(len(line) for line in out.splitlines()) <= 100


def test_zeros_long_lists_are_cut_without_range(capsys):
    """Without --range each section stops after a dozen frequencies and says how many more, and how to see
    them; the old two-value range still works, with a note."""
    status, out, _ = run(capsys, "zeros", "--dof", "31", "--dps", "12")
    assert status == 0 and "... and 7 more, above 536.205823814 rad/s: use --range LO:HI" in out
    status, out, err = run(capsys, "zeros", "--dof", "31", "--dps", "12", "--range", "50", "100")
    assert status == 0 and "more" not in out and "--range LO HI is now --range LO:HI" in err


def test_zeros_transfer_receptance(capsys, heli):
    status, out, _ = run(capsys, "zeros", "--dof", "33", "--input", "31", "--json", "--dps", "10")
    assert status == 0
    d = json.loads(out)
    x = zeros.response(heli, 33, input=31)
    assert d["input"] == 31 and [Fraction(c["exact"]) for c in d["numerator"]] == exact(x.numerator)
    # reciprocity: R[33, 31] = R[31, 33]
    _, out2, _ = run(capsys, "zeros", "--dof", "31", "--input", "33", "--json", "--dps", "10")
    assert json.loads(out2)["numerator"] == d["numerator"]


def test_zeros_on_a_method1_design(capsys, heli):
    # the Fig. 6 design (alpha to 15 digits): w = 60 rad/s is an antiresonance of DOF 31, to those digits
    status, out, _ = run(capsys, "zeros", "--dof", "31", "--elements", "12", "19", "--alpha", "-0.760252574311495",
                         "--range", "59:61", "--json", "--dps", "12")
    assert status == 0
    d = json.loads(out)
    assert [a["w"]["text"] for a in d["antiresonances"]] == ["60.0000000000"]
    s = heli.with_scaled((12, 19), "stiffness", "-0.760252574311495")
    assert [Fraction(c["exact"]) for c in d["numerator"]] == exact(zeros.response(s, 31).numerator)


def test_zeros_on_a_beam_design(capsys, heli):
    status, out, _ = run(capsys, "zeros", "--dof", "33", "--beam", "29,30:37,38", "--EI", "3e7", "--mass", "1",
                         "--beta", "0.893914", "--range", "59:61", "--dps", "9", "--json")
    assert status == 0
    d = json.loads(out)
    sc = assemble_coupled(heli, [(beam(heli, (29, 30), (37, 38), 4, "3e7", 1), "0.893914")])
    assert [Fraction(c["exact"]) for c in d["denominator"]] == exact(zeros.response(sc, 33).denominator)
    assert [a["w"]["text"][:6] for a in d["antiresonances"]] == ["60.000"]
    assert "beta = 0.893914" in d["design"]


def test_zeros_with_an_absorber(capsys, heli):
    """An undamped absorber (k, m) pins its host DOF at w^2 = k/m whatever the host (H_BB is infinite there):
    lambda = 3600, w = 60 is an exact antiresonance of DOF 33 with the absorber, and not without it."""
    status, out, _ = run(capsys, "zeros", "--dof", "33", "--absorber", "33:3600:1", "--range", "50:70",
                         "--dps", "12", "--json")
    assert status == 0
    d = json.loads(out)
    def sixty(doc):
        return [a for a in doc["antiresonances"] if Fraction(a["w"]["text"]) == 60]
    assert len(sixty(d)) == 1 and "absorber on DOF 33 attached" in d["design"]
    # scaled by beta = 2 (k and m doubled): the same k/m, the same pinned frequency, other poles
    status, out2, _ = run(capsys, "zeros", "--dof", "33", "--absorber", "33:3600:1", "--beta", "2", "--range",
                          "50:70", "--dps", "12", "--json")
    d2 = json.loads(out2)
    assert status == 0 and len(sixty(d2)) == 1 and "beta = 2" in d2["design"]
    assert d2["denominator"] != d["denominator"]
    status, out3, _ = run(capsys, "zeros", "--dof", "33", "--range", "50:70", "--dps", "12", "--json")
    assert sixty(json.loads(out3)) == []


def test_zeros_damped(capsys):
    status, out, _ = run(capsys, "zeros", "--dof", "31", "--damping", "--range", "20:60", "--json", "--dps", "10")
    assert status == 0
    d = json.loads(out)
    assert d["damped"] and d["variable"] == "w"
    # coefficients c_j i^j: real for even j, imaginary (a complex number with a zero real part) for odd j
    assert all(("re" in c) == (j % 2 == 1) for j, c in enumerate(d["numerator"]) if c.get("exact") != "0")
    assert all(c["exact"][0] == "0" for c in d["numerator"] if "re" in c)
    assert [a["w"]["text"] for a in d["antiresonances"]] == ["23.67143287"]
    assert any(z["w"]["text"].startswith("50.02120398 + ") for z in d["other_zeros"])


def test_zeros_plot(capsys, tmp_path):
    path = tmp_path / "frf.png"
    status, _, err = run(capsys, "zeros", "--dof", "31", "--elements", "12", "19", "--alpha", "-0.76",
                         "--plot", str(path), "--dps", "6")
    assert status == 0 and path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and "wrote" in err


def test_zeros_several_dofs_equal_one_at_a_time(capsys, heli):
    """--dofs: one pencil and one Delta for all; every response the same JSON object, and the same text, as
    --dof gives it alone; the envelope once; the schema's --dofs branch."""
    from antires_sym import schemas

    common = ["--range", "40:70", "--dps", "11"]
    status, out, _ = run(capsys, "zeros", "--dofs", "33", "31", "fuselage node 6 theta", *common, "--json")
    assert status == 0
    d = json.loads(out)
    schemas.validate("zeros", d)
    assert d["dofs"] == [33, 31, heli.dof_number("fuselage node 6 theta")]
    assert [r["dof"] for r in d["responses"]] == d["dofs"]
    assert all("schema" not in r and "units" not in r for r in d["responses"])
    for k, r in zip(d["dofs"], d["responses"]):
        status, one, _ = run(capsys, "zeros", "--dof", str(k), *common, "--json")
        alone = json.loads(one)
        assert status == 0 and {key: v for key, v in alone.items() if key not in ("schema", "units")} == r
    status, text, _ = run(capsys, "zeros", "--dofs", "31-33", *common)
    blocks = []
    for k in (31, 32, 33):
        blocks.append(run(capsys, "zeros", "--dof", str(k), *common)[1])
    assert status == 0 and text == "\n".join(blocks)


def test_zeros_all_dofs(capsys, heli):
    status, out, _ = run(capsys, "zeros", "--dofs", "all", "--range", "59:61", "--dps", "8", "--json")
    assert status == 0
    d = json.loads(out)
    assert d["dofs"] == list(range(1, heli.N + 1)) and len(d["responses"]) == heli.N
    x = zeros.response(heli, 44)
    assert [Fraction(c["exact"]) for c in d["responses"][43]["numerator"]] == exact(x.numerator)


@pytest.mark.parametrize("argv, message", [
    (["--dofs", "all", "31"], "--dofs all means every DOF: give it alone"),
    (["--dofs", "31", "--plot", "x.png"], "--plot draws one response: give --dof K"),
    (["--dofs", "45"], "--dofs: DOF 45 is not a DOF"),
])
def test_zeros_several_dofs_refused(capsys, argv, message):
    status, out, err = run(capsys, "zeros", *argv)
    assert status == 2 and message in err and out == ""


def test_zeros_dof_and_dofs_exclusive(capsys):
    assert main(["zeros", "--dof", "31", "--dofs", "33"]) == 2
    assert "not allowed with argument --dof" in capsys.readouterr().err
    assert main(["zeros"]) == 2
    assert "one of the arguments --dof --dofs is required" in capsys.readouterr().err


def test_dofs_all_is_ambiguous_on_a_model_with_a_dof_labelled_all():
    from antires_sym.cli._grammar import resolve_dofs
    from antires_sym.errors import InputError

    s = helicopter()
    assert resolve_dofs(s, ["all"], "--dofs") == tuple(range(1, s.N + 1))
    labelled = dataclasses.replace(s, labels=("all",) + tuple(s.labels[1:]))
    with pytest.raises(InputError, match="ambiguous"):
        resolve_dofs(labelled, ["all"], "--dofs")


def test_zeros_identically_zero(capsys):
    status, out, _ = run(capsys, "zeros", "--dof", "34")
    assert status == 0 and "identically zero" in out
    status, out, _ = run(capsys, "zeros", "--dof", "34", "--json")
    d = json.loads(out)
    assert d["identically_zero"] and d["antiresonances"] == [] and d["numerator"] == [{"value": 0.0, "text": "0",
                                                                                         "exact": "0"}]


@pytest.mark.parametrize("argv, culprit", [
    (["--dof", "45"], "DOF 45"),
    (["--dof", "31", "--input", "0"], "DOF 0"),
    (["--dof", "31", "--alpha", "-0.5"], "--elements and --alpha"),
    (["--dof", "31", "--elements", "12", "--alpha", "-1"], "--alpha must be > -1"),
    (["--dof", "31", "--elements", "99", "--alpha", "0.1"], "element 99"),
    (["--dof", "31", "--beta", "2"], "--beta scales one appendant"),
    (["--dof", "31", "--point-mass", "33:1", "--spring", "31:5", "--beta", "2"], "got 2"),
    (["--dof", "31", "--beam", "29,30:37,38", "--EI", "3e7", "--mass", "1", "--beta", "-1"], "--beta"),
    (["--dof", "31", "--range", "10:abc"], "frequency range"),
    (["--dof", "31", "--range", "10:5"], "empty frequency range"),
    (["--dof", "31", "--range", "10", "abc"], "frequency range"),  # the old spelling, read the same
    (["--dof", "31", "--range", "10"], "expected LO:HI"),
    (["--dof", "31", "--dps", "0"], "--dps"),
    (["--dof", "7", "--model", "examples/cantilever.toml", "--damping"], "--damping"),
    (["--dof", "1", "--model", "no/such/file.toml"], "no/such/file.toml"),
])
def test_zeros_bad_input_exits_2(capsys, argv, culprit):
    status, _, err = run(capsys, "zeros", *argv)
    assert status == 2 and culprit in err


def test_model_text(capsys):
    status, out, _ = run(capsys, "model", "--dps", "8", "--range", "0:32")
    assert status == 0
    assert "44-DOF helicopter" in out and "N = 44 DOF, 21 elements" in out
    assert "12750000" in out and "-3750000" in out and "0.296" in out and "10000000000" in out
    assert "fuselage node 5 w" in out and "rigid-body mode" in out
    assert "25.319523" in out and "30.000000" in out and "31.632902" in out and "40.80" not in out


def test_model_json(capsys, heli):
    status, out, _ = run(capsys, "model", "--json", "--dps", "10")
    assert status == 0
    d = json.loads(out)
    assert d["N"] == 44 and len(d["dofs"]) == 44 and d["dofs"][30] == {"dof": 31, "label": "fuselage node 5 w"}
    e16 = next(e for e in d["elements"] if e["number"] == 16)
    assert e16["dofs"] == [33, 34, 35, 36]
    assert {k: v["exact"] for k, v in e16["properties"].items()} == {"EI1": "12750000", "EI2": "-3750000", "L": "4",
                                                                      "m0": "16"}
    assert next(e for e in d["elements"] if e["number"] == 21)["kind"] == "spring"
    assert sum(Fraction(v["value"]["exact"]) for v in d["load"]) == 2 * 25  # a unit line load on two 25 ft blades
    nf = d["natural_frequencies"]
    assert nf[0]["rigid"] and nf[0]["multiplicity"] == 2 and len(nf) == 43
    assert [f["w"]["text"] for f in nf[1:4]] == ["25.31952279", "30.00000000", "31.63290195"]
    assert d["units"]["EI"] == "lb ft^2"


def test_model_user_file_and_matrix_elements(capsys, tmp_path):
    status, out, _ = run(capsys, "model", "--model", "examples/cantilever.toml", "--json")
    assert status == 0
    d = json.loads(out)
    assert d["N"] == 8 and {e["kind"] for e in d["elements"]} == {"beam", "spring", "mass"}
    # an element that came from a modification matrix D_<n> names that matrix
    import numpy as np

    s = helicopter()
    K, M = (np.array(A.to_Matrix(), dtype=float) for A in (s.K, s.M))
    D = np.zeros((44, 44))
    D[30, 30] = 1.0
    path = tmp_path / "m.npz"
    np.savez(path, K=K, M=M, f=np.array(s.f.to_Matrix(), dtype=float)[:, 0], D_7=D)
    status, out, _ = run(capsys, "model", "--model", str(path), "--json", "--range", "0:30")
    assert status == 0
    d = json.loads(out)
    assert d["elements"] == [{"number": 7, "kind": "matrix", "dofs": [31], "properties": {}, "matrix": "D_7"}]


def test_model_bad_input(capsys):
    assert run(capsys, "model", "--dps", "0")[0] == 2
    assert run(capsys, "model", "--model", "nope.toml")[0] == 2


def test_empty_sections_say_why(capsys):
    status, out, _ = run(capsys, "zeros", "--dof", "31", "--range", "1000:1001", "--dps", "8")
    assert status == 0
    assert "(none: no real frequency in this range makes x_31 zero)" in out
    assert "(none: x_31 has no resonance in this range)" in out and "    (none)\n" not in out


@pytest.mark.parametrize("argv", [
    ["attach", "--absorber", "33:3600:1", "--dofs", ""],
    ["zeros", "--dofs", ",", "--range", "0:50"],
    ["zeros", "--dofs", "", "--range", "0:50"],
    ["search", "--dof", "", "--elements", "11"],
])
def test_an_empty_dof_list_is_refused_at_parse(argv, capsys):
    # was: `attach --dofs ''` printed every DOF (exit 0); `zeros --dofs ''` the API's "responses: no DOF given
    # ... or None for every DOF", not naming the option
    from antires_sym.cli import main

    assert main(argv) == 2
    assert "expected at least one DOF" in capsys.readouterr().err

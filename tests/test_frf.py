"""Model-free design from measured FRFs (UFF 58/58b): the round trip model -> receptances -> file -> designs.

The designs from the file equal the designs on the model exactly when the data were written exactly (a
model whose receptances are integers), and to the data precision otherwise (a tolerance from the design's
own data sensitivity).  Bad files give named errors, exit status 2.
"""

import json
import os
from dataclasses import replace

import mpmath
import numpy as np
import pytest
from sympy import QQ
from sympy.polys.matrices import DomainMatrix

from antires_sym.cli import main
from antires_sym.cli._common import num, numbers_in
from antires_sym.errors import FileFormatError, FrequencyLineError, InputError, MissingDataError, UnitError
from antires_sym.hosts.measured import FRFData, data_sensitivity
from antires_sym.impedance import Receptance
from antires_sym.io import load_frf
from antires_sym.methods.appendant import absorber, beam, couple, point_mass, spring
from antires_sym.methods.design import Design, design_appendant
from antires_sym.model import Structure
from antires_sym.models.chain import beam_chain
from antires_sym.rational import as_rational

pyuff = pytest.importorskip("pyuff")
from antires_sym.io.uff import write_uff  # noqa: E402  (needs pyuff)


def run(capsys, *argv):
    status = main(list(argv))
    out, err = capsys.readouterr()
    return status, out, err


def unimodular():
    """4 DOF, M = I, K = Z + I with Z = K - M unimodular: at w = 1 every receptance is an integer
    (R = Z^-1 has entries min(i, j)), so a file holds the data exactly.  DOF labelled node:3."""
    Z = [[2, -1, 0, 0], [-1, 2, -1, 0], [0, -1, 2, -1], [0, 0, -1, 1]]
    K = DomainMatrix([[QQ(Z[i][j] + (i == j)) for j in range(4)] for i in range(4)], (4, 4), QQ)
    f = DomainMatrix([[QQ(0)], [QQ(0)], [QQ(0)], [QQ(1)]], (4, 1), QQ)
    return Structure(M=DomainMatrix.eye(4, QQ), K=K, f=f, labels=tuple(f"{n}:3" for n in range(1, 5)),
                     name="unimodular chain")


W1 = QQ(1)
LINE1 = 0.159155  # Hz: 1 / (2 pi) = 0.1591549..., within 4e-7 relative, as a 6-digit ASCII abscissa


def write_model(path, s, w, line, *, kind="receptance", binary=False, pairs=None):
    """The model's exact receptances at w written as UFF at the lines (line - 1%, line, line + 1%)."""
    R = Receptance(s, w).columns(range(1, s.N + 1)).to_list()
    fns = []
    for i in range(1, s.N + 1):
        for j in range(1, s.N + 1):
            if pairs is not None and (i, j) not in pairs:
                continue
            v = R[i - 1][j - 1]
            x = float(v) if kind == "receptance" else -float(v * w * w) if kind == "accelerance" \
                else 1j * float(v * w)
            fns.append((i, 3, j, 3, kind, [line * 0.99, line, line * 1.01], [x, x, x]))
    return write_uff(path, fns, binary=binary)


def appendants_on(s, host_dof):
    """One of each kind, on host DOF given by label (a measured host numbers its DOF its own way)."""
    d = host_dof
    return {
        "point mass": point_mass(d("2:3"), "3/7"),
        "grounded spring": spring(d("2:3"), 3),
        "spring between DOF": spring(d("1:3"), 2, d("3:3")),
        "absorber": absorber(d("2:3"), 5, 2),
        "beam": beam(s, (d("1:3"), d("2:3")), (d("3:3"), d("4:3")), 2, "1/3", "1/5", length=2),
    }


@pytest.fixture(scope="module")
def model():
    return unimodular()


@pytest.mark.parametrize("kind, binary", [("receptance", False), ("receptance", True), ("mobility", False),
                                          ("accelerance", True)])
def test_round_trip_exact_designs(tmp_path, model, kind, binary):
    path = write_model(tmp_path / f"m.{'58b' if binary else 'uff'}", model, W1, LINE1, kind=kind, binary=binary)
    data = load_frf(path)
    assert data.dofs == model.labels and {fn.kind for fn in data.functions} == {kind}
    rec = data.at(W1)
    mhost = Receptance(model, W1)
    for name, a_model in appendants_on(model, model.dof_number).items():
        columns = [model.labels[h - 1] for h in a_model.host_dofs]
        host = rec.host({"4:3": 1}, columns=columns)
        a = appendants_on(host.structure, host.structure.dof_number)[name]
        rows = [model.dof_number(lab) for lab in host.structure.labels]
        # Method 2: the coupled response, entry by entry, exactly
        x, xm = couple(host, [a]).x, couple(mhost, [a_model]).x
        assert x == [xm[r - 1] for r in rows], name
        # Method 3: the same g_k(beta), Delta(beta) and roots, exactly
        for lab in ("1:3", "4:3"):
            k = host.structure.dof_number(lab)
            r, rm = Design(a).response(host.structure, W1, receptance=host), Design(a_model).response(model, W1)
            assert r[k].g == rm[model.dof_number(lab)].g and r.Delta == rm.Delta, (name, lab)


def test_exact_host_protocol_without_a_file():
    s = beam_chain(2)
    w = as_rational("60")
    host = FRFData.from_structure(s, [w], dofs=(1, 2, 3, 4)).at(w).host({"3": 1})
    a_exact = design_appendant(s, absorber(1, 1000, 1), 3, w, dps=20)
    a = design_appendant(host.structure, absorber(1, 1000, 1), 3, w, dps=20, receptance=host)
    assert a.response.g == a_exact.response.g and [r.text for r in a.roots] == [r.text for r in a_exact.roots]
    assert host.solves == 0  # data, not a solve


def test_designs_to_the_data_precision(tmp_path):
    # a general model: its receptances have no short decimal; the ASCII file holds 12 digits, 58b the doubles
    s = beam_chain(2)
    w = as_rational("20")
    with mpmath.workdps(30):
        line = float(mpmath.mpf(20) / (2 * mpmath.pi))
    exact = design_appendant(s, absorber(1, 1000, 1), 3, w, dps=30).best()
    for binary, rounding in ((False, 5e-12), (True, 2 ** -53)):
        path = write_model(tmp_path / f"g{binary}.uff", s, w, line, binary=binary)
        host = load_frf(path).at(w).host({"3:3": 1}, columns=["1:3"])
        a = absorber(host.structure.dof_number("1:3"), 1000, 1)
        k = host.structure.dof_number("3:3")
        got = design_appendant(host.structure, a, k, w, dps=30, receptance=host).best()
        sens = data_sensitivity(host, [a], k, beta=got.root.value)
        with mpmath.workdps(30):
            rel = abs(got.root.value - exact.root.value) / abs(exact.root.value)
        # each entry is within a relative `rounding` of the model's; to first order beta moves by at most
        # sens.relative * rounding; a factor 2 covers the second-order terms of so small a perturbation
        assert rel <= 2 * sens.relative * rounding, (binary, rel, sens.relative)
        assert rel > 0 or binary  # the 12-digit file really is not the model


def test_data_sensitivity_is_the_derivative():
    s = beam_chain(2)
    w = QQ(20)
    rec = FRFData.from_structure(s, [w], dofs=(1, 2, 3, 4)).at(w)
    host = rec.host({"3": 1}, columns=["1"])
    a = absorber(1, 1000, 1)
    beta = design_appendant(host.structure, a, 3, w, dps=40, receptance=host).best().root.value
    sens = data_sensitivity(host, [a], 3, beta=beta, dps=40)
    # Euler: scaling every receptance by c scales the design beta by 1/c, so sum_e (dbeta/de) e = -beta
    with mpmath.workdps(40):
        euler = sum(g * mpmath.mpf(int(rec.entries[e].numerator)) / int(rec.entries[e].denominator)
                    for e, g in sens.gradient.items())
        assert abs(euler + beta) < mpmath.mpf(10) ** -30 * abs(beta)
    # and one entry perturbed exactly: the exact designs' difference quotient is the gradient
    key, h = ("3", "1"), QQ(1, 10**25)
    rec2 = replace(rec, entries={**rec.entries, key: rec.entries[key] * (1 + h)})
    host2 = rec2.host({"3": 1}, columns=["1"])
    beta2 = design_appendant(host2.structure, a, 3, w, dps=40, receptance=host2).best().root.value
    with mpmath.workdps(40):
        fd = (beta2 - beta) / (mpmath.mpf(int(h.numerator)) / int(h.denominator) * float(rec.entries[key]))
        assert abs(fd - sens.gradient[key]) < mpmath.mpf(10) ** -15 * abs(sens.gradient[key])
    # Method 2: the coupled response's gradient, by the same exact difference quotient
    xs = data_sensitivity(host, [a], 3)
    x, x2 = couple(host, [a]).x[2], couple(host2, [a]).x[2]
    with mpmath.workdps(40):
        fd = mpmath.mpf(int(((x2 - x) / (rec.entries[key] * h)).numerator)) / \
            int(((x2 - x) / (rec.entries[key] * h)).denominator)
        assert abs(fd - xs.gradient[key]) < mpmath.mpf(10) ** -15 * abs(xs.gradient[key])


def test_missing_entries_listed_and_reciprocity(tmp_path, model):
    upper = {(i, j) for i in range(1, 5) for j in range(1, 5) if i <= j}
    path = write_model(tmp_path / "upper.uff", model, W1, LINE1, pairs=upper)
    rec = load_frf(path).at(W1)
    host = rec.host({"4:3": 1}, rows=model.labels)
    with pytest.raises(MissingDataError, match=r"R\[2:3, 1:3\], R\[3:3, 1:3\], R\[4:3, 1:3\]"):
        host.columns([1])
    host = rec.host({"4:3": 1}, rows=model.labels, reciprocity=True)
    a, am = point_mass(1, 2), point_mass(1, 2)
    assert couple(host, [a]).x == couple(Receptance(model, W1), [am]).x
    assert "by reciprocity" in host.summary()


def test_frequency_lines(tmp_path, model):
    path = write_model(tmp_path / "m.uff", model, W1, LINE1)
    data = load_frf(path)
    with pytest.raises(FrequencyLineError, match="not a measured line"):
        data.at(QQ(11, 10))
    near = data.at(QQ(11, 10), interpolate="nearest")
    assert near.lines[("1:3", "1:3")][0] == as_rational("0.160747")  # line * 1.01 = 0.16074655, written to 6 digits
    lin = data.at(QQ(1001, 1000), interpolate="linear")
    assert lin.entries[("2:3", "3:3")] == 2  # the three lines carry the same value


def uff_set(path, **over):
    fields = dict(func_type=4, rsp_node=1, rsp_dir=3, ref_node=1, ref_dir=3, x=np.array([0.1, 0.2]),
                  data=np.array([1.0, 2.0]), abscissa_spacing=0, abscissa_spec_data_type=18,
                  ordinate_spec_data_type=8, orddenom_spec_data_type=13)
    fields.update(over)
    return pyuff.prepare_58(**fields)


@pytest.mark.parametrize("sets, error, match", [
    ([dict(func_type=2)], UnitError, "auto spectrum"),
    ([dict(ordinate_spec_data_type=0)], UnitError, "the kind is not guessed"),
    ([dict(abscissa_spec_data_type=17)], UnitError, "the abscissa is time"),
    ([dict(ref_node=0)], MissingDataError, "no reference node"),
    ([dict(ordinate_axis_units_lab="m/N"), dict(rsp_node=2, ordinate_axis_units_lab="mm/N")], UnitError,
     "unit mismatch"),
    ([dict(abscissa_axis_units_lab="RPM")], UnitError, "must be in Hz"),
    ([dict(), dict()], InputError, r"R\[1:3, 1:3\] is given twice"),
])
def test_bad_files_named_errors(tmp_path, capsys, sets, error, match):
    path = str(tmp_path / "bad.uff")
    pyuff.UFF(path).write_sets([uff_set(path, **s) for s in sets], mode="overwrite")
    with pytest.raises(error, match=match):
        load_frf(path)
    status, _, err = run(capsys, "attach", "--frf", path, "--load", "1:3", "--point-mass", "1:3:1")
    assert status == 2 and "error" in err


def test_wrong_dataset_type_and_corrupt_files(tmp_path, capsys):
    nodes = str(tmp_path / "nodes.uff")
    pyuff.UFF(nodes).write_sets([pyuff.prepare_15(node_nums=[1, 2], def_cs=[0, 0], disp_cs=[0, 0], color=[1, 1],
                                                  x=[0.0, 1.0], y=[0.0, 0.0], z=[0.0, 0.0])], mode="overwrite")
    with pytest.raises(FileFormatError, match="has no dataset 58"):
        load_frf(nodes)
    good = str(tmp_path / "good.uff")
    pyuff.UFF(good).write_sets([uff_set(good)], mode="overwrite")
    text = open(good).read()
    for name, body in (("cut.uff", text[: len(text) // 2]), ("junk.uff", "not a universal file\n\x00\x01"),
                       ("bad.uff", text.replace("1.00000000000e+00", "1.0000000x000e+00"))):
        path = str(tmp_path / name)
        with open(path, "w") as fh:
            fh.write(body)
        with pytest.raises(FileFormatError):
            load_frf(path)
        status, _, err = run(capsys, "beta", "--frf", path, "--load", "1:3", "--point-mass", "1:3:1",
                             "--dof", "1:3")
        assert status == 2 and name in err
    (tmp_path / "x.csv").write_text("0.1, 1.0\n")
    with pytest.raises(InputError, match="unknown FRF format '.csv'"):
        load_frf(tmp_path / "x.csv")


def test_cli_attach_beta_verify_on_measured_frfs(tmp_path, capsys, model):
    path = write_model(tmp_path / "m.uff", model, W1, LINE1, kind="accelerance")
    common = ["--frf", path, "--omega", "1", "--load", "4:3"]
    status, out, _ = run(capsys, "attach", *common, "--absorber", "2:3:5:2", "--spring", "1:3,3:3:2", "--json")
    assert status == 0
    d = json.loads(out)
    xm = couple(Receptance(model, W1), [absorber(2, 5, 2), spring(1, 2, 3)]).x
    assert [r["modified"]["exact"] for r in d["dofs"]] == [num(v)["exact"] for v in xm]
    assert [r["label"] for r in d["dofs"]] == list(model.labels)
    assert "exact for the data as given" in d["frf"]["exactness"] and "data_sensitivity" in d["dofs"][0]
    status, out, _ = run(capsys, "attach", *common, "--point-mass", "2:3:3/7", "--dofs", "1:3", "4")
    assert status == 0 and "exact for the data as given" in out and "data sensitivity" in out
    # beta with every appendant kind; numbers and labels name the same DOF
    for opt in (["--point-mass", "2:3:3/7"], ["--absorber", "2:3:5:2"], ["--spring", "1:3,3:3:2"],
                ["--beam", "1:3,2:3:3:3,4:3", "--length", "2", "--EI", "1/3", "--mass", "1/5", "--n-elements",
                 "2"]):
        status, out, _ = run(capsys, "beta", *common, *opt, "--dof", "1:3", "--dps", "15", "--json")
        assert status in (0, 1), opt
        d = json.loads(out)
        apps = appendants_on(model, model.dof_number)
        a = {"--point-mass": apps["point mass"], "--absorber": apps["absorber"],
             "--spring": apps["spring between DOF"], "--beam": apps["beam"]}[opt[0]]
        exact = design_appendant(model, a, 1, W1, dps=15)
        assert [r["value"]["text"] for r in d["roots"]] == [r.text for r in exact.roots], opt
        assert d["dof"] == 1 and d["label"] == "1:3"
        for r in d["roots"]:
            if r["class"] == "antiresonance":
                assert "data_sensitivity" in r
                status, out, _ = run(capsys, "verify", *common, *opt, "--dof", "1", "--root", r["value"]["text"])
                assert status == 0 and "verified" in out


def test_cli_missing_load_and_rows(tmp_path, capsys, model):
    path = write_model(tmp_path / "m.uff", model, W1, LINE1, pairs={(i, 1) for i in range(1, 5)})
    status, _, err = run(capsys, "attach", "--frf", path, "--omega", "1", "--point-mass", "1:3:1")
    assert status == 2 and "--load" in err
    status, _, err = run(capsys, "attach", "--frf", path, "--omega", "1", "--load", "1:3", "--point-mass", "2:3:1")
    assert status == 2 and "R[1:3, 2:3]" in err  # the boundary column 2:3 was never excited
    status, _, err = run(capsys, "beta", "--frf", path, "--load", "1:3", "--point-mass", "1:3:1", "--omega", "2",
                         "--dof", "1:3")
    assert status == 2 and "not a measured line" in err


def test_example_file_is_reproducible_and_gives_the_models_design(tmp_path):
    import importlib.util

    root = os.path.join(os.path.dirname(__file__), "..", "examples")
    spec = importlib.util.spec_from_file_location("make_frf", os.path.join(root, "make_cantilever_frf.py"))
    make = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(make)
    path = make.main(str(tmp_path / "again.uff"))
    with open(path, "rb") as a, open(os.path.join(root, "cantilever_frf.uff"), "rb") as b:
        assert a.read() == b.read()
    from antires_sym.io import load_structure

    s = load_structure(os.path.join(root, "cantilever.toml"))
    with mpmath.workdps(30):
        w = as_rational(mpmath.nstr(2 * mpmath.pi * mpmath.mpf("4.77465"), 25))  # the line, as written
    host = load_frf(path).at(w).host({"4:3": 1}, columns=["2:3"])
    a = absorber(host.structure.dof_number("2:3"), "2e4", 10)
    got = design_appendant(host.structure, a, host.structure.dof_number("4:3"), w, dps=20,
                           receptance=host).best()
    exact = design_appendant(s, absorber(3, "2e4", 10), 7, w, dps=20).best()
    kappa = data_sensitivity(host, [a], host.structure.dof_number("4:3"), beta=got.root.value).relative
    with mpmath.workdps(20):
        rel = abs(got.root.value - exact.root.value) / exact.root.value
    assert 0 < rel <= 2 * kappa * 5e-12  # 12 significant digits: relative rounding <= 5e-12 per entry


def test_complex_measured_data_method2_exact_method3_refused(tmp_path, capsys):
    s = beam_chain(2)
    C = DomainMatrix({0: {0: QQ(3)}, 2: {2: QQ(1, 2)}}, (4, 4), QQ)
    sd = s.with_damping(C)  # a damped structure: complex receptances over QQ_I
    w = QQ(20)
    rec = FRFData.from_structure(sd, [w], dofs=(1, 2, 3, 4)).at(w)
    assert rec.complex
    host = rec.host({"3": 1})
    a = absorber(1, 1000, 1)
    assert couple(host, [a]).x == couple(Receptance(sd, w), [a]).x
    assert data_sensitivity(host, [a], 3).relative is not None
    R = Receptance(sd, w).columns([1, 3]).to_list()
    fns = [(i, 3, j, 3, "receptance", [3.0, float(w) / (2 * np.pi), 3.4],
            [complex(float(R[i - 1][c].x), float(R[i - 1][c].y))] * 3)
           for i in (1, 2, 3, 4) for c, j in enumerate((1, 3))]
    path = write_uff(tmp_path / "damped.uff", fns, binary=True)
    status, out, _ = run(capsys, "attach", "--frf", str(path), "--omega", "20", "--load", "3:3", "--absorber",
                         "1:3:1000:1")
    assert status == 0 and "<" in out  # complex responses shown as modulus < phase
    # Method 3 on complex data: the beta of least amplitude; the file holds the model's receptances as
    # doubles (relative error 1e-16 per entry), so the design is the model's to the 10 digits asked for
    status, out, _ = run(capsys, "beta", "--frf", str(path), "--omega", "20", "--load", "3:3", "--absorber",
                         "1:3:1000:1", "--dof", "3:3", "--dps", "10", "--json")
    assert status == 0
    from antires_sym.methods.damped import minimize_amplitude

    exact = minimize_amplitude(Design(a).response(sd, w), 3, dps=10)
    got = json.loads(out)["damped"]
    assert got["value"]["text"] == exact.root.text and not got["exact_zero"]
    assert got["reduction_percent"]["text"] == mpmath.nstr(exact.reduction, 10)


def test_method3_on_a_damped_host_is_exact():
    # x(beta) of a damped host from Design.response equals the assembled coupled structure's direct
    # solve at a rational beta, exactly, at host and interior DOF (the complex branch of Method 3)
    from sympy import I

    from antires_sym.methods.appendant import assemble_coupled

    s = beam_chain(2).with_damping(DomainMatrix({0: {0: QQ(3)}, 2: {2: QQ(1, 2)}}, (4, 4), QQ))
    a = absorber(1, 1000, 1)
    r = Design(a).response(s, 20)
    b = QQ(7, 3)
    x = Receptance(assemble_coupled(s, [a.scaled(b)]), 20).response().to_list()
    for k in (1, 3, 5):
        (re, im), (dre, dim) = r.g[k - 1], r.Delta
        got = (re.eval(b) + I * im.eval(b)) / (dre.eval(b) + I * dim.eval(b))
        assert (got - (x[k - 1][0].x + I * x[k - 1][0].y)).expand() == 0


def test_damped_host_named_errors_for_real_root_commands(tmp_path, capsys):
    # verify and sweep follow real roots of real g_k: a damped model is refused by name (exit 2), not a crash
    path = tmp_path / "d.toml"
    path.write_text('name = "damped"\n[[chain]]\nnodes = [[0, 0], [1, 2], [3, 4]]\nEI1 = 1.5e6\nL = 4\nm0 = 1\n'
                    '[[damper]]\ndofs = [1]\nc = 3\n[[load]]\ndof = 3\nvalue = 1\n')
    for argv in (["verify", "--absorber", "1:1000:1", "--dof", "3", "--root", "480", "--omega", "20"],
                 ["verify", "--elements", "1", "--dof", "3", "--root", "1", "--omega", "20"],
                 ["sweep", "--elements", "1", "--dof", "3", "--omega-range", "10", "20", "--points", "2"],
                 ["sweep", "--beam", "1,2:3,4", "--EI", "1e5", "--mass", "1", "--dof", "3", "--omega-range", "10",
                  "20", "--points", "2"]):
        status, _, err = run(capsys, *argv, "--model", str(path))
        assert status == 2 and "damped" in err, argv
    status, out, _ = run(capsys, "beta", "--model", str(path), "--absorber", "1:1000:1", "--dof", "3", "--omega",
                         "20", "--dps", "10")
    assert status == 0 and "least amplitude" in out and "beta = 480.0044168" in out


def test_measured_host_equals_the_model_on_random_structures():
    # the host protocol over exact "measurements" (every R[i, j]) gives Methods 2 and 3 of the model itself,
    # polynomial for polynomial, on random structures and appendants (tests/strategies.py)
    from hypothesis import assume, given
    from hypothesis import strategies as st
    from strategies import appendants, examples, frequencies, structures

    from antires_sym.errors import ResonanceError

    @examples(20)
    @given(st.data())
    def check(data):
        s = data.draw(structures())
        a = data.draw(appendants(s))
        w = data.draw(frequencies)
        try:
            rm = Design(a).response(s, w)
            xm = couple(Receptance(s, w), [a]).x
        except ResonanceError:
            assume(False)
        f = [row[0] for row in s.f.to_list()]
        host = FRFData.from_structure(s, [w]).at(w).host({str(i + 1): v for i, v in enumerate(f) if v})
        assert host.structure.labels == tuple(str(k) for k in range(1, s.N + 1))
        r = Design(a).response(host.structure, w, receptance=host)
        assert r.Delta == rm.Delta and tuple(r.g) == tuple(rm.g)
        assert couple(host, [a]).x == xm

    check()


def _dataset58(ord_type, even, values, x0="1.00000e+00", dx="5.00000e-01", num=8, den=13, rsp=(7, -3), ref=(7, 3)):
    """One dataset 58 written by hand in the documented format (records 1-12), for the cases pyuff's writer
    does not produce (single precision, even spacing)."""
    n = len(values) // ({2: 1, 4: 1, 5: 2, 6: 2}[ord_type] + (0 if even else 1))
    head = ["    -1", "    58", *["NONE"] * 5,
            f"{4:5d}{0:10d}{0:5d}{0:10d} {'NONE':>10}{rsp[0]:10d}{rsp[1]:4d} {'NONE':>10}{ref[0]:10d}{ref[1]:4d}",
            f"{ord_type:10d}{n:10d}{int(even):10d}{x0:>13}{dx:>13}{'0.00000e+00':>13}",
            *(f"{t:10d}{0:5d}{0:5d}{0:5d} {'NONE':<20} {u:<20}" for t, u in ((18, "Hz"), (num, "NONE"),
                                                                                (den, "NONE"), (0, "NONE")))]
    width, per_line = (13, 6) if ord_type in (2, 5) else (20, 4)
    data = ["".join(f"{v:>{width}}" for v in values[i:i + per_line]) for i in range(0, len(values), per_line)]
    return "\n".join(head + data + ["    -1"]) + "\n"


def test_hand_written_single_precision_and_even_spacing(tmp_path):
    # real single precision, even spacing (6E13.5): x = 1.0, 1.5, 2.0 from record 7's text; the response
    # direction -3 flips the sign; complex double, even (4E20.12); every value exact from its text
    text = _dataset58(2, True, ["1.25000e-03", "-2.50000e-03", "3.12500e-04"]) + \
        _dataset58(6, True, ["1.00000000000e+00", "-5.00000000000e-01", "2.00000000000e+00", "0.00000000000e+00"],
                   num=11, rsp=(8, 3), x0="1.00000e+00", dx="2.50000e-01")
    path = tmp_path / "hand.uff"
    path.write_text(text)
    data = load_frf(path)
    (fa, fb) = sorted(data.functions, key=lambda f: f.response)
    assert fa.response == "7:3" and fa.lines == (1, QQ(3, 2), 2)
    assert fa.values == (QQ(-1, 800), QQ(1, 400), QQ(-1, 3200))  # sign of the -Z response folded in
    assert fb.kind == "mobility" and fb.lines == (1, QQ(5, 4)) and fb.values[1] == 2
    # at w = 2 pi * 1.5 Hz only the first function has a line: the other is offline, named if a design needs it
    rec = data.at(3 * QQ(314159265358979, 10**14))
    assert rec.entries == {("7:3", "7:3"): QQ(1, 400)} and ("8:3", "7:3") in rec.offline
    with pytest.raises(FrequencyLineError, match=r"not a measured line of R\[8:3, 7:3\]"):
        rec.host({"7:3": 1}, rows=["7:3", "8:3"]).response()


def test_host_at_another_frequency_keeps_its_dofs(tmp_path, model):
    s = beam_chain(2)
    data = FRFData.from_structure(s, [QQ(20), QQ(30)], dofs=(1, 2, 3, 4))
    host = data.at(20).host({"3": 1}, columns=["1"])
    other = host.at(30)
    assert other.w == 30 and other.structure.labels == host.structure.labels
    a = absorber(1, 1000, 1)
    assert couple(other, [a]).x == couple(Receptance(s, 30), [a]).x


def test_binary_doubles_exact_or_rounded_with_digits(tmp_path, capsys):
    # 58b holds doubles: converted exactly by default (0.1 is the double nearest 1/10), or rounded to
    # --digits significant digits first, which recovers the decimals a measurement system printed
    from antires_sym.hosts.measured import FRF

    decimals = {(1, 1): "0.1", (2, 1): "-0.3", (1, 2): "-0.3", (2, 2): "0.7"}
    lines = [1.5, 2.0]
    fns = [(i, 3, j, 3, "receptance", lines, [float(v)] * 2) for (i, j), v in decimals.items()]
    path = write_uff(tmp_path / "d.58b", fns, binary=True)
    exact, rounded = load_frf(path), load_frf(path, digits=15)
    assert exact.function("1:3", "1:3").values[0] == QQ(*(0.1).as_integer_ratio())
    assert rounded.function("1:3", "1:3").values[0] == QQ(1, 10) and "rounded to 15 digits" in rounded.conversion
    # the design on the rounded file is the design on the decimal data, exactly
    data = FRFData(tuple(FRF(f"{i}:3", f"{j}:3", "receptance", (QQ(3, 2), QQ(2)), (as_rational(v),) * 2)
                         for (i, j), v in decimals.items()))
    w = 2 * QQ(314159265358979, 10**14) * 2  # 2 pi 2 Hz to 15 digits: within 1e-6 of the 2 Hz line
    want = couple(data.at(w).host({"1:3": 1}, columns=["2:3"]), [point_mass(2, 5)]).x
    status, out, _ = run(capsys, "attach", "--frf", str(path), "--digits", "15", "--omega", str(w), "--load", "1:3",
                         "--point-mass", "2:3:5", "--json")
    assert status == 0
    d = json.loads(out)
    assert [r["modified"]["exact"] for r in d["dofs"]] == [num(v)["exact"] for v in want]
    assert "rounded to 15 digits" in d["frf"]["conversion"]
    status, out, _ = run(capsys, "attach", "--frf", str(path), "--omega", str(w), "--load", "1:3",
                         "--point-mass", "2:3:5", "--json")
    assert status == 0 and [r["modified"]["exact"] for r in json.loads(out)["dofs"]] != [num(v)["exact"] for v in want]


def dense_model():
    """4 DOF, M = I, K = R^-1 + I for a dense positive definite integer R: at w = 1 the receptances are R
    itself (integers, held exactly by any file) and several-parameter designs exist.  DOF labelled node:3."""
    from sympy import Matrix

    R = Matrix([[3, 1, -1, 0], [1, 2, 0, -1], [-1, 0, 3, 1], [0, -1, 1, 2]])
    K = DomainMatrix.from_Matrix(R.inv() + Matrix.eye(4)).convert_to(QQ)
    f = DomainMatrix([[QQ(0)], [QQ(0)], [QQ(0)], [QQ(1)]], (4, 1), QQ)
    return Structure(M=DomainMatrix.eye(4, QQ), K=K, f=f, labels=tuple(f"{n}:3" for n in range(1, 5)),
                     name="dense 4-DOF")


SOLVE_GROUPS = [["--point-mass", "3:3:1", "--spring", "1:3,3:3:1"], ["--spring", "1:3,2:3:1", "--absorber", "3:3:2:1"]]


@pytest.mark.parametrize("kind, binary", [("receptance", False), ("accelerance", True)])
@pytest.mark.parametrize("groups", SOLVE_GROUPS)
def test_solve_on_measured_frfs_gives_the_models_designs(tmp_path, capsys, kind, binary, groups):
    # two appendants scaled by beta1, beta2, two targets: the measured host (the model's exact receptances in
    # a UFF file) and the model host give the same system, the same solutions, classes and designed values
    from antires_sym.cli import build_parser
    from antires_sym.cli.solve import groups_arg
    from antires_sym.multi import solve

    s = dense_model()
    path = write_model(tmp_path / "d.uff", s, W1, LINE1, kind=kind, binary=binary)
    status, out, _ = run(capsys, "solve", "--frf", str(path), "--omega", "1", "--load", "4:3", *groups,
                         "--target", "4:3", "--target", "1:3", "--dps", "15", "--json")
    assert status == 0
    got = json.loads(out)
    apps = groups_arg(s, build_parser().parse_args(["solve", *groups, "--target", "4", "--target", "1"]))
    want = numbers_in(solve(s, apps, ["4", "1"], omega=1, dps=15).to_dict())
    assert [(x["values"], x["class"], x["designed"]) for x in got["solutions"]] == \
        [(x["values"], x["class"], x["designed"]) for x in want["solutions"]]
    assert any(x["realizable"] for x in got["solutions"]) and got["complex_solutions"] == want["complex_solutions"]
    assert "exact for the data as given" in got["frf"]["exactness"]
    one = {"value": 1.0, "text": "1", "exact": "1"}
    assert got["targets"] == [{"dof": 4, "label": "4:3", "w": one}, {"dof": 1, "label": "1:3", "w": one}]
    for x in got["solutions"]:  # each design's first-order sensitivity to the data, per parameter
        assert ("data_sensitivity" in x) == x["realizable"]
        if x["realizable"]:
            assert [d["quantity"] for d in x["data_sensitivity"]] == ["beta1", "beta2"]
            assert all(d["relative"]["value"] > 0 for d in x["data_sensitivity"])


def test_solve_targets_at_two_frequencies_on_a_measured_host():
    # targets at two lines: the measured host at the other frequency is host.at(w) (the same DOF), and the
    # designs are the model's, exactly (exact "measurements" at both frequencies)
    from antires_sym.multi import solve
    from antires_sym.multi.targets import Target

    s = dense_model()
    groups = [point_mass(3, 1), spring(1, 1, 3)]
    host = FRFData.from_structure(s, [1, 2]).at(1).host({"4": 1}, columns=["3", "1"])
    targets = [Target(4, QQ(1)), Target(1, QQ(2))]
    got = solve(lambda v: host if v == host.w else host.at(v), groups, targets, dps=15).to_dict()
    want = solve(s, groups, targets, dps=15).to_dict()
    assert got["solutions"] == [dict(x, margins=None) for x in want["solutions"]] and got["solutions"]
    assert got["complex_solutions"] == want["complex_solutions"]


def test_solve_on_measured_frfs_refuses_what_needs_a_model(tmp_path, capsys):
    path = write_model(tmp_path / "d.uff", dense_model(), W1, LINE1)
    common = ["solve", "--frf", str(path), "--omega", "1", "--load", "4:3", "--target", "4:3"]
    for extra, why in ((["--group", "1"], "--group"), (["--point-mass", "3:3:1", "--locus", "1:2"], "--locus"),
                       (["--point-mass", "3:3:1", "--band", "5"], "--band")):
        status, _, err = run(capsys, *common, *extra)
        assert status == 2 and why in err, extra
    status, _, err = run(capsys, *common, "--point-mass", "3:3:1", "--omega", "1.5")
    assert status == 2 and "not a measured line" in err


def test_several_parameter_data_sensitivity_is_the_derivative():
    # d beta / d R = -J^-1 G at a solution of two targets in two appendants: checked by Euler's identity
    # (every receptance times c is every appendant impedance times c: each beta_i becomes beta_i / c, so
    # sum_e (d beta_i / d R_e) R_e = -beta_i) and by exact designs on data with one entry perturbed
    from antires_sym.hosts.measured import several_data_sensitivity
    from antires_sym.multi import solve

    s = dense_model()
    rec = FRFData.from_structure(s, [1]).at(1)
    groups = [point_mass(3, 1), spring(1, 1, 3)]

    def design(r):
        host = r.host({"4": 1}, columns=["3", "1"])
        (sol,) = solve(host, groups, ["4", "1"], omega=1, dps=60).designs  # 60 digits: the quotient keeps 35
        return host, [sol.value(i, 60) for i in range(2)]

    host, beta = design(rec)
    sens = several_data_sensitivity(lambda w: host, groups, [(4, QQ(1)), (1, QQ(1))], beta, dps=40)
    assert [x.quantity for x in sens] == ["beta1", "beta2"] and all(x.relative > 0 for x in sens)
    with mpmath.workdps(40):
        for x, b in zip(sens, beta):
            euler = sum(g * int(rec.entries[e].numerator) / mpmath.mpf(int(rec.entries[e].denominator))
                        for e, g in x.gradient.items())
            assert abs(euler + b) < mpmath.mpf(10) ** -30 * abs(b)
    key, h = ("1", "3"), QQ(1, 10**25)
    _, beta2 = design(replace(rec, entries={**rec.entries, key: rec.entries[key] * (1 + h)}))
    with mpmath.workdps(40):
        step = mpmath.mpf(int((rec.entries[key] * h).numerator)) / int((rec.entries[key] * h).denominator)
        for x, b, b2 in zip(sens, beta, beta2):
            assert abs((b2 - b) / step - x.gradient[key]) < mpmath.mpf(10) ** -15 * abs(x.gradient[key])


def test_solve_one_group_data_sensitivity_is_betas(capsys):
    # one appendant, one target: solve's design and its data sensitivity are those of beta
    path = os.path.join(os.path.dirname(__file__), "..", "examples", "cantilever_frf.uff")
    common = ["--frf", path, "--omega", "30", "--load", "4:3", "--absorber", "2:3:2e4:10", "--dps", "12", "--json"]
    status, out, _ = run(capsys, "solve", *common, "--target", "4:3")
    assert status == 0
    (sol,) = json.loads(out)["solutions"]
    status, out, _ = run(capsys, "beta", *common, "--dof", "4:3")
    (root,) = [r for r in json.loads(out)["roots"] if r["class"] == "antiresonance"]
    assert [v["text"] for v in sol["values"]] == [root["value"]["text"]]
    assert sol["data_sensitivity"][0]["relative"] == root["data_sensitivity"]["relative"]

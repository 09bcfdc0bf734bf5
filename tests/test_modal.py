"""Modal models as hosts (antires_sym.hosts.modal, antires_sym.io.modes, --modes).

Exactness: the test models have rational mode shapes Phi and eigenvalues
Lambda, and their full matrices are built here, independently of the module,
as M = Phi^-T Phi^-1 and K = Phi^-T Lambda Phi^-1 (C = Phi^-T diag(2 zeta_r
w_r) Phi^-1 for modal damping), so that with every mode kept the modal host
and the full model must give ``==`` the same receptances and designs.
"""

import importlib.util
import json
import os
import pathlib
import subprocess
import sys

import mpmath
import numpy as np
import pytest
from sympy import QQ, QQ_I, Rational
from sympy import Matrix as SMatrix
from sympy.polys.matrices import DomainMatrix

from antires_sym.errors import (
    FileFormatError,
    InputError,
    InvalidValueError,
    MissingDataError,
    NotSupportedError,
    ResonanceError,
    UnitError,
)
from antires_sym.hosts.measured import data_sensitivity
from antires_sym.hosts.modal import ModalModel, ModalSensitivity
from antires_sym.hosts.modal import search as modal_search
from antires_sym.impedance import Receptance
from antires_sym.io import load_modes
from antires_sym.io.modes import from_op2, write_uff55
from antires_sym.methods.appendant import absorber, couple, point_mass, spring
from antires_sym.methods.design import design_appendant
from antires_sym.model import Structure

ROOT = pathlib.Path(__file__).resolve().parents[1]
PHI = [["1/2", "1/3", "1/5", "0"], ["1/2", "-1/3", "1/7", "1/4"], ["1/4", "1/6", "-1/3", "1/2"],
       ["0", "1", "1/2", "-1"]]
LAM = ["100", "400", "900", "1600"]      # w_r = 10, 20, 30, 40 rad/s: rational, so damping is exact too
ZETA = ["1/50", "1/40", "1/100", "1/20"]


def full_structure(phi=PHI, lam=LAM, load=3, zeta=None):
    """M, K (and C) from Phi and Lambda with SymPy matrices, independently of antires_sym.hosts.modal."""
    P = SMatrix([[Rational(x) for x in row] for row in phi])
    Pi = P.inv()
    L = SMatrix.diag(*[Rational(x) for x in lam])
    n = P.shape[0]

    def dm(A):
        return DomainMatrix([[QQ(int(A[i, j].p), int(A[i, j].q)) for j in range(n)] for i in range(n)], (n, n), QQ)

    C = None
    if zeta is not None:
        C = dm(Pi.T * SMatrix.diag(*[2 * Rational(z) * Rational(x) ** Rational(1, 2)
                                     for z, x in zip(zeta, lam)]) * Pi)
    f = DomainMatrix([[QQ(int(i == load - 1))] for i in range(n)], (n, 1), QQ)
    return Structure(dm(Pi.T * Pi), dm(Pi.T * L * Pi), f, C=C, labels=tuple(str(k) for k in range(1, n + 1)))


def modal(**kw):
    return ModalModel(LAM, PHI, **kw)


# -- exactness: every mode kept == the full model -----------------------------------------------

@pytest.mark.parametrize("w", [25, "35/2", 45])
def test_every_mode_kept_gives_the_full_models_receptances(w):
    s = full_structure()
    host = modal().host(w, {"3": 1})
    rc = Receptance(s, w)
    assert host.columns([1, 2, 3, 4]) == rc.columns([1, 2, 3, 4])
    assert host.response() == rc.response()


@pytest.mark.parametrize("make", [lambda d: point_mass(d, 1), lambda d: spring(d, 100),
                                  lambda d: absorber(d, 700, 1)])
def test_every_mode_kept_gives_the_same_method3_design(make):
    s, w = full_structure(), 25
    host = modal().host(w, {"3": 1})
    a_modal = design_appendant(host.structure, make(1), 2, w, dps=20, receptance=host)
    a_full = design_appendant(s, make(1), 2, w, dps=20)
    assert a_modal.response.numerator == a_full.response.numerator
    assert a_modal.response.denominator == a_full.response.denominator
    assert [r.text for r in a_modal.roots] == [r.text for r in a_full.roots]


def test_every_mode_kept_gives_the_same_method2_coupling_and_solve():
    from antires_sym.multi import solve

    s, w = full_structure(), 25
    host = modal().host(w, {"3": 1})
    apps = [absorber(1, 700, 1), spring(4, 250)]
    assert couple(host, apps).x == couple(Receptance(s, w), apps).x
    groups = [spring(1, 100), point_mass(4, 1)]
    r_modal = solve(lambda v: host.at(v), groups, [(2, 25), (2, 31)], dps=15)
    r_full = solve(lambda v: Receptance(s, v), groups, [(2, 25), (2, 31)], dps=15)
    assert [str(e) for e in r_modal.equations] == [str(e) for e in r_full.equations]
    assert [sol.to_dict() for sol in r_modal.solutions] == [sol.to_dict() for sol in r_full.solutions]


def test_every_mode_kept_search_gives_the_full_models_rows():
    from antires_sym.search import Bases, Candidate, search

    s = full_structure()
    res, view = modal_search(modal(), ["2"], [25], {"3": 1}, at=["1", "2", "4"], dps=12, workers=0)
    assert view.labels == ("1", "2", "3", "4")  # a small model: the host is every DOF, numbered as the model
    cands = tuple(Candidate(i, k, where=(d,), bases=Bases()) for i, (k, d) in
                  enumerate((k, d) for k in ("mass", "spring", "absorber") for d in (1, 2, 4)))
    full = search(s, cands, [2], [25], dps=12, margins="none", workers=0)
    key = ("name", "dof", "cls", "value", "radius", "designed", "sensitivity", "note")
    assert [[getattr(r, k) for k in key] for r in res.rows] == [[getattr(r, k) for k in key] for r in full.rows]
    assert any(r.cls == "antiresonance" for r in res.rows)


def test_modal_damping_is_exact_when_the_natural_frequencies_are_rational():
    s, w = full_structure(zeta=ZETA), 25
    host = modal(damping=ZETA).host(w, {"3": 1})
    assert host.structure.damped and host.domain == QQ_I
    rc = Receptance(s, w)
    assert host.columns([1, 2, 3, 4]) == rc.columns([1, 2, 3, 4]).convert_to(QQ_I)
    assert "2 zeta_r w_r exact" in host.summary()
    apps = [absorber(1, 700, 1)]
    assert couple(host, apps).x == couple(rc, apps).x


def test_modal_damping_with_irrational_w_r_is_stated():
    m = ModalModel(["2", "3"], [["1", "0"], ["0", "1"]], damping=["1/10", "1/10"])
    host = m.host(1, {"1": 1})
    assert "taken to 40 digits" in host.summary()
    wr = m._damping_term(0) / 2 / QQ(1, 10)  # sqrt(2), correctly rounded to 40 digits
    assert abs(mpmath.mpf(int(wr.numerator)) / int(wr.denominator) - mpmath.sqrt(2)) < mpmath.mpf(10) ** -39


# -- truncation and residuals -------------------------------------------------------------------

def _truncated(residual=None, **kw):
    return ModalModel(LAM[:3], [row[:3] for row in PHI], residual_flexibility=residual, **kw)


def test_truncated_model_is_the_modal_sum_exactly():
    w = QQ(25)
    host = _truncated().host(w, {"3": 1})
    R = host.columns([1, 2, 3, 4]).to_list()
    for i in range(4):
        for j in range(4):
            expect = sum(Rational(PHI[i][r]) * Rational(PHI[j][r]) / (Rational(LAM[r]) - 625) for r in range(3))
            assert R[i][j] == QQ(int(expect.p), int(expect.q))
    t = host.truncation()
    assert t.modes == 3 and mpmath.almosteq(t.w_max, 30) and mpmath.almosteq(t.ratio, mpmath.mpf(25) / 30)
    assert "3 modes kept" in host.summary() and "residual: none" in host.summary()


def test_static_residual_moves_the_design_towards_the_full_model():
    # the residual of the mode left out: its static part phi_4 phi_4^T / lambda_4
    phi4 = np.array([float(Rational(row[3])) for row in PHI])
    F = np.outer(phi4, phi4) / 1600
    s, w = full_structure(), 12
    full = design_appendant(s, spring(1, 100), 2, w, dps=20)
    host = _truncated(F).host(w, {"3": 1})
    with_res = design_appendant(host.structure, spring(1, 100), 2, w, dps=20, receptance=host)
    bare = host.without_residual()
    without = design_appendant(bare.structure, spring(1, 100), 2, w, dps=20, receptance=bare)
    (b_full,), (b_res,), (b_bare,) = ([r.root.value for r in a.roots if r.root.is_real] for a in
                                      (full, with_res, without))
    assert abs(b_res - b_full) < abs(b_bare - b_full) / 10
    sens = data_sensitivity(host, [spring(1, 100)], 2, beta=b_res)
    assert isinstance(sens, ModalSensitivity)
    assert mpmath.almosteq(sens.without_residual, b_bare, 1e-25)
    assert "without the residual term" in sens.text() and sens.to_dict()["residual_change"]


def test_residual_stiffness_and_mass_pair():
    m = ModalModel(["100"], [["1"], ["1/2"]], residual_stiffness=["1000", "4000"], residual_mass=["2", "8"])
    host = m.host(5, {"1": 1})
    R = host.columns([1, 2]).to_list()
    assert R[0][0] == QQ(1, 75) + QQ(1, 1000) - QQ(1, 2 * 25)
    assert R[1][1] == QQ(1, 4 * 75) + QQ(1, 4000) - QQ(1, 8 * 25)
    assert R[0][1] == QQ(1, 2 * 75)
    mm = ModalModel(["100"], [["1"], ["1/2"]], residual_stiffness=[["2", "1"], ["1", "3"]])
    R = mm.host(5, {"1": 1}).columns([1, 2]).to_list()
    assert R[0][0] - QQ(1, 75) == QQ(3, 5) and R[0][1] - QQ(1, 150) == QQ(-1, 5)  # inverse of [[2, 1], [1, 3]]
    with pytest.raises(InputError, match="not both"):
        ModalModel(["100"], [["1"]], residual_flexibility=["1"], residual_mass=["1"])


@pytest.mark.parametrize("kw, msg", [
    ({"residual_flexibility": ["1/100", "-1/1000"]}, r"residual_flexibility\[1\] = -0.001 < 0"),
    ({"residual_flexibility": np.array([[1.0, 2], [2, 1]]) * 1e-3}, "F is not positive semidefinite: its least "
     "eigenvalue is -0.001"),
    ({"residual_flexibility": [["1", "2"], ["2", "1"]]}, "F is not positive semidefinite"),
    ({"residual_stiffness": [["1", "2"], ["2", "1"]]}, "K_R is not positive semidefinite"),
])
def test_a_negative_residual_is_refused(kw, msg):
    # a residual flexibility is the sum of phi phi^T / lambda over the modes left out: >= 0; a negative one
    # (a sign slip in a file) was taken, and shifted every response
    with pytest.raises(InvalidValueError, match=msg):
        ModalModel(["100"], [["1"], ["1/2"]], **kw)
    ModalModel(["100"], [["1"], ["1/2"]], residual_flexibility=[["2", "1"], ["1", "1/2"]])  # singular, >= 0


def test_residual_over_some_dofs_only():
    m = ModalModel(LAM[:3], [row[:3] for row in PHI], residual_flexibility=[["1/100", "1/200"], ["1/200", "1/50"]],
                   residual_dofs=["2", "4"])
    bare = ModalModel(LAM[:3], [row[:3] for row in PHI])
    R, R0 = (x.host(25, {"3": 1}).columns([1, 2, 4]).to_list() for x in (m, bare))
    assert R[1][1] - R0[1][1] == QQ(1, 100) and R[3][2] - R0[3][2] == QQ(1, 50)
    assert R[3][1] - R0[3][1] == QQ(1, 200) and R[0][0] == R0[0][0] and R[2][1] == R0[2][1]


# -- sensitivity to the modal data --------------------------------------------------------------

def test_modal_sensitivity_matches_finite_differences():
    w, app = 25, spring(1, 100)
    host = modal().host(w, {"3": 1})
    a = design_appendant(host.structure, app, 2, w, dps=30, receptance=host)
    (cr,) = [r for r in a.roots if r.root.is_real]
    sens = data_sensitivity(host, [app], 2, beta=cr.root.value, dps=30)
    h = QQ(1, 10**12)
    for r in range(4):
        lam = [QQ(int(x)) for x in LAM]
        lam[r] *= 1 + h
        hp = ModalModel(lam, PHI).host(w, {"3": 1})
        ap = design_appendant(hp.structure, app, 2, w, dps=30, receptance=hp)
        (bp,) = [x.root.value for x in ap.roots if x.root.is_real]
        fd = (bp - cr.root.value) / (mpmath.mpf(1) / 10**12 * int(LAM[r]))
        assert mpmath.almosteq(fd, sens.modal_gradient["eigenvalues"][r].real, 1e-8)
    # the bound: a relative error eps in every datum moves beta by at most relative * eps (first order)
    assert sens.relative > 0 and sens.counts["eigenvalues"] == 4


def test_method2_sensitivity_and_the_residuals_effect():
    host = modal().host(25, {"3": 1})
    sens = data_sensitivity(host, [absorber(1, 700, 1)], 2)
    assert sens.quantity == "x_2" and sens.counts["shape_entries"] > 0 and sens.without_residual is None
    F = [["1/1000", "0", "0", "0"], ["0", "1/2000", "0", "0"], ["0", "0", "1/3000", "0"], ["0", "0", "0", "1/4000"]]
    h = _truncated(F).host(25, {"3": 1})
    s2 = data_sensitivity(h, [absorber(1, 700, 1)], 2)
    x0 = couple(h.without_residual(), [absorber(1, 700, 1)]).x[1]
    with mpmath.workdps(40):  # the sensitivity works at dps + 10 = 40 digits
        assert mpmath.almosteq(s2.without_residual, mpmath.mpf(int(x0.numerator)) / int(x0.denominator), 1e-35)
    assert s2.value != s2.without_residual


# -- scale (small): a plate, its lowest modes, the float sparse path on the full model -------------

def _bench():
    spec = importlib.util.spec_from_file_location("bench_modal", ROOT / "benchmarks" / "bench_modal.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_plate_modes_file_to_designs_agrees_with_the_float_sparse_path(tmp_path):
    res = _bench().run(50, 40, 20, 300, out=str(tmp_path / "plate.npz"), search_places=3, log=lambda *a: None)
    assert res["N"] == 2000 and res["w"] / res["w_max"] < 0.5
    for name, b in res["betas"].items():
        assert b["modal"], name
        # 20 modes and the static residual of the rest: the truncation error left is the dynamic part of
        # the modes above w_max = 2.5 w, of order (w / w_r)^2 ~ 1e-2 of their share; 3 % bounds it here
        assert b["rel_diff"] and max(b["rel_diff"]) < 0.03, (name, b)
    assert res["search"]["antiresonances"] > 0 and res["solve"]["system"] == "square"


# -- readers ------------------------------------------------------------------------------------

def test_npz_reader_exact_and_rounded(tmp_path):
    p = tmp_path / "m.npz"
    np.savez(p, eigenvalues=[100.0, 400.0], shapes=[[0.1, 0.5], [0.5, -0.25]], labels=["1:3", "2:3"],
             damping=[0.0, 0.0], units="SI")
    m = load_modes(p)
    assert m.phi(0)[0] == QQ(3602879701896397, 36028797018963968)  # 0.1 as the double it is
    assert load_modes(p, digits=15).phi(0)[0] == QQ(1, 10)
    assert m.units == "SI" and m.damping is None and m.labels == ("1:3", "2:3")


@pytest.mark.parametrize("arrays, error, match", [
    ({"shapes": np.ones((2, 1))}, MissingDataError, "no array 'eigenvalues'"),
    ({"eigenvalues": [1.0], "shapes": np.ones((2, 1)), "eigenvalue": [1.0]}, InputError, "unknown array 'eigenvalue'"),
    ({"eigenvalues": [1.0, 4.0], "shapes": np.ones((2, 3))}, InputError, "expected \\(n_dof, 2\\)"),
    ({"eigenvalues": [-1.0], "shapes": np.ones((2, 1))}, InvalidValueError, "eigenvalue 1 is -1 < 0"),
    ({"eigenvalues": [1.0], "shapes": np.array([[np.nan], [1.0]])}, InvalidValueError, "shape\\[0, 0\\]"),
    ({"eigenvalues": [1.0], "shapes": np.ones((2, 1)), "labels": ["a", "a"]}, InputError, "given twice"),
    ({"eigenvalues": [1.0], "shapes": np.ones((2, 1)), "damping": [-0.1]}, InvalidValueError, "zeta_1"),
    ({"eigenvalues": [1.0], "shapes": np.ones((2, 1), dtype=complex)}, InputError, "complex modes"),
    ({"eigenvalues": [1.0], "shapes": np.ones((2, 1)), "units": "furlongs"}, InputError, "furlongs"),
])
def test_npz_reader_named_errors(tmp_path, arrays, error, match):
    p = tmp_path / "bad.npz"
    np.savez(p, **arrays)
    with pytest.raises(error, match=match):
        load_modes(p)


def test_npz_object_array_and_special_file_refused(tmp_path):
    p = tmp_path / "obj.npz"
    np.savez(p, eigenvalues=np.array([1.0]), shapes=np.array([[{"x": 1}]], dtype=object))
    with pytest.raises(InputError, match="never unpickled"):
        load_modes(p)
    fifo = tmp_path / "modes.npz"
    os.mkfifo(fifo)
    with pytest.raises(InputError, match="not a regular file"):
        load_modes(fifo)
    with pytest.raises(InputError, match="does not exist"):
        load_modes(tmp_path / "none.npz")
    with pytest.raises(InputError, match="unknown modes format"):
        (tmp_path / "m.txt").write_text("x")
        load_modes(tmp_path / "m.txt")


def test_uff55_reader_with_geometry_and_damping(tmp_path):
    p = tmp_path / "modes.uff"
    write_uff55(p, [1, 2], [1.5, 3.25], [[0.5, 0, 0.25, 0.125, 0, -0.5], [0.5, 0, -0.25, 1, 0, 0.75]],
                damping=[0.02, 0.01], geometry={1: (0, 0, 0), 2: (1.5, 0, 0)})
    m = load_modes(p)
    assert m.labels == ("1:1", "1:2", "1:3", "2:1", "2:2", "2:3")
    assert m.phi(2) == (QQ(1, 4), QQ(-1, 4)) and m.phi(3) == (QQ(1, 8), QQ(1))  # the E13.5 text, exactly
    assert m.damping == (QQ(1, 50), QQ(1, 100))
    assert m.geometry["nodes"][2] == (1.5, 0.0, 0.0)
    with mpmath.workdps(30):  # lambda_r = (2 pi f_r)^2 to 30 digits
        assert mpmath.almosteq(m.natural_frequency(1), 2 * mpmath.pi * mpmath.mpf("3.25"), 1e-25)
    with_mass = tmp_path / "mass.uff"
    write_uff55(with_mass, [1], [2.0], [[1.0, 0, 0]], modal_mass=[4.0])
    mm = load_modes(with_mass)
    R = mm.host(1, {"1:1": 1}).columns([1]).to_list()
    assert R[0][0] == 1 / (4 * (mm.eigenvalues[0] - 1))  # phi phi^T / (m_r (lambda_r - w^2))


def test_uff_without_modes_or_with_complex_modes_refused(tmp_path):
    import pyuff

    p = tmp_path / "frf.uff"
    ds = pyuff.prepare_58(func_type=4, rsp_node=1, rsp_dir=3, ref_node=1, ref_dir=3, x=np.array([9.5, 9.55]),
                          data=np.array([-2.5e-3, 1.25e-3]), abscissa_spacing=0, abscissa_spec_data_type=18,
                          ordinate_spec_data_type=8, orddenom_spec_data_type=13)
    pyuff.UFF(str(p)).write_sets([ds], mode="overwrite")
    with pytest.raises(FileFormatError, match="no dataset 55"):
        load_modes(p)
    c = tmp_path / "complex.uff"
    ds = pyuff.prepare_55(model_type=1, analysis_type=3, data_ch=2, spec_data_type=8, data_type=5,
                          n_data_per_node=3, load_case=1, mode_n=1, eig=-1 + 10j, modal_a=1 + 0j, modal_b=1 + 0j,
                          node_nums=np.array([1]), r1=np.array([1 + 1j]), r2=np.array([0j]), r3=np.array([0j]))
    open(c, "w").close()
    pyuff.UFF(str(c)).write_sets([ds], mode="add")
    with pytest.raises(UnitError, match="complex modes"):
        load_modes(c)


def test_op2_reader_on_a_file_pyNastran_writes(tmp_path):
    from antires_sym.io.modes import _op2

    OP2 = _op2()
    from pyNastran.op2.tables.oug.oug_eigenvectors import RealEigenvectorArray

    data = np.zeros((2, 3, 6), dtype="float32")
    data[:, :, 2] = [[0.5, 0.25, 0.125], [0.5, -0.25, 1.5]]
    data[1, 2, 4] = 0.75
    vec = RealEigenvectorArray.add_modal_case("OUGV1", np.array([[11, 1], [12, 1], [13, 1]]), data, 1,
                                              np.array([1, 2]), np.array([100.0, 400.0]),
                                              np.sqrt([100.0, 400.0]) / (2 * np.pi), is_sort1=True)
    vec.table_code = 7  # real eigenvectors (pyNastran's writer otherwise marks them as displacements)
    op2 = OP2(debug=None, log=None)
    op2.set_mode("msc")
    op2.eigenvectors[1] = vec
    p = tmp_path / "modes.op2"
    op2.write_op2(str(p), post=-1, endian=b"<")
    m = from_op2(str(p))
    assert m.labels == ("11:3", "12:3", "13:3", "13:5")
    assert m.eigenvalues == (100, 400) and m.phi(2) == (QQ(1, 8), QQ(3, 2)) and m.phi(3) == (0, QQ(3, 4))
    assert load_modes(p).n_modes == 2
    bad = tmp_path / "bad.op2"
    bad.write_bytes(b"not an op2 file at all" * 10)
    with pytest.raises(FileFormatError, match="not a readable Nastran OP2"):
        load_modes(bad)


def test_model_refusals():
    with pytest.raises(ResonanceError, match="mode 2"):
        modal().host(20, {"1": 1}).columns([1])
    with pytest.raises(NotSupportedError, match="every mode is kept"):
        _truncated().to_structure({"1": 1})
    view = modal().view()
    with pytest.raises(InputError, match="no element table"):
        view.element(3)
    with pytest.raises(NotSupportedError, match="M and K"):
        modal_search(modal(), ["2"], [25], {"3": 1}, margins="certified")
    from antires_sym.spillover import Guard

    with pytest.raises(NotSupportedError, match="mass and stiffness"):
        Guard(view)


# -- the command line ---------------------------------------------------------------------------

class _Run:
    def __init__(self, returncode, stdout, stderr):
        self.returncode, self.stdout, self.stderr = returncode, stdout, stderr


def _cli(*args):
    """``antires ARGS`` in this process (main returns the exit status, prints as the console script)."""
    import contextlib
    import io

    from antires_sym.cli import main

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(list(args))
    return _Run(code, out.getvalue(), err.getvalue())


def test_console_script_takes_modes(tmp_path):
    p = tmp_path / "one.npz"
    np.savez(p, eigenvalues=[100.0], shapes=[[1.0]], labels=["1:3"])
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    r = subprocess.run([sys.executable, "-m", "antires_sym", "model", "--modes", str(p)], capture_output=True,
                       text=True, env=env, timeout=300)
    assert r.returncode == 0 and "1 modes at 1 DOF" in r.stdout


@pytest.fixture()
def modes_file(tmp_path):
    p = tmp_path / "four.npz"
    P = np.array([[float(Rational(x)) for x in row] for row in PHI])
    np.savez(p, eigenvalues=np.array([100.0, 400.0, 900.0, 1600.0]), shapes=P, labels=["1:3", "2:3", "3:3", "4:3"],
             M=np.linalg.inv(P).T @ np.linalg.inv(P))
    return p


def test_cli_beta_on_modes_equals_the_python_design(modes_file):
    r = _cli("beta", "--modes", str(modes_file), "--load", "3:3", "--spring", "1:3:100", "--dof", "2:3",
             "--omega", "25", "--json", "--dps", "20")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    m = load_modes(modes_file)
    host = m.host(25, {"3:3": 1})
    a = design_appendant(host.structure, spring(1, 100), 2, 25, dps=20, receptance=host)
    assert [x["value"]["text"] for x in out["roots"]] == [cr.text for cr in a.roots]
    assert out["frf"]["modes"]["modes"] == 4 and "exact for the modal model" in out["frf"]["exactness"]
    assert "data_sensitivity" in out["roots"][0] and out["roots"][0]["data_sensitivity"]["eigenvalues"] == 4
    t = _cli("beta", "--modes", str(modes_file), "--load", "3:3", "--spring", "1:3:100", "--dof", "2", "--omega", "25")
    assert t.returncode == 0 and "truncation: 4 modes kept" in t.stdout and "modal data used" in t.stdout


def test_cli_refusals_name_what_to_do(modes_file):
    r = _cli("solve", "--modes", str(modes_file), "--load", "3:3", "--elements", "1", "--property", "stiffness",
             "--dof", "2:3")
    assert r.returncode == 2 and "no element table" in r.stderr and "point mass" in r.stderr
    r = _cli("verify", "--modes", str(modes_file), "--load", "3:3", "--elements", "1", "--dof", "2", "--root", "1")
    assert r.returncode == 2 and "no element table" in r.stderr
    r = _cli("beta", "--modes", str(modes_file), "--spring", "1:3:100", "--dof", "2")
    assert r.returncode == 2 and "give --load" in r.stderr
    r = _cli("beta", "--modes", str(modes_file), "--frf", "x.uff", "--load", "1", "--spring", "1:3:100", "--dof", "2")
    assert r.returncode == 2 and "either --frf or --modes" in r.stderr
    r = _cli("beta", "--modes", str(modes_file), "--load", "3:3", "--spring", "1:3:100", "--dof", "2", "--omega", "20")
    assert r.returncode == 2 and "mode 2" in r.stderr
    r = _cli("beta", "--modes", str(modes_file), "--load", "3:3", "--spring", "1:3:100", "--dof", "2",
             "--interpolate", "linear")
    assert r.returncode == 2 and "--interpolate is for measured FRFs" in r.stderr


def test_cli_attach_and_solve_on_modes(modes_file):
    r = _cli("attach", "--modes", str(modes_file), "--load", "3:3", "--absorber", "1:3:700:1", "--omega", "25")
    assert r.returncode == 0, r.stderr
    assert "exact for the modal model" in r.stdout
    r = _cli("solve", "--modes", str(modes_file), "--load", "3:3", "--spring", "1:3:100", "--point-mass", "4:3:1",
             "--target", "2:3@25", "--target", "2:3@31", "--json")
    assert r.returncode in (0, 1), r.stderr
    assert json.loads(r.stdout)["frf"]["modes"]["modes"] == 4


def test_cli_model_describes_a_modes_file(modes_file):
    r = _cli("model", "--modes", str(modes_file))
    assert r.returncode == 0, r.stderr
    assert "4 modes at 4 DOF" in r.stdout and "10.0 .. 40.0 rad/s" in r.stdout
    assert "max |Phi^T M Phi - I|" in r.stdout
    j = json.loads(_cli("model", "--modes", str(modes_file), "--json").stdout)
    assert j["modes"] == 4 and j["dofs"] == 4 and j["orthogonality"]["value"] < 1e-12
    assert j["schema"] == "antires/1" and [f["mode"] for f in j["natural_frequencies"]] == [1, 2, 3, 4]
    from antires_sym.schemas import validate

    validate("model", j)


def test_large_modal_host_holds_only_the_dofs_the_design_touches(tmp_path):
    rng = np.random.default_rng(1)
    p = tmp_path / "big.npz"
    np.savez(p, eigenvalues=(np.arange(1, 11) * 10.0) ** 2, shapes=rng.standard_normal((400, 10)),
             labels=[f"{k}:3" for k in range(1, 401)])
    r = _cli("beta", "--modes", str(p), "--load", "300:3", "--spring", "7:3:1e3", "--dof", "250", "--omega", "25",
             "--json")  # the default --dps 15
    assert r.returncode in (0, 1), r.stderr
    out = json.loads(r.stdout)
    assert out["frf"]["dofs"] == ["7:3", "250:3", "300:3"] and out["label"] == "250:3"
    m = load_modes(p)
    host = m.host(25, {"300:3": 1}, rows=["7:3", "250:3", "300:3"], columns=["7:3"])
    a = design_appendant(host.structure, spring(1, 1000), 2, 25, dps=15, receptance=host)
    assert [x["value"]["text"] for x in out["roots"]] == [cr.text for cr in a.roots]


# -- frequency as the unknown (zeros) -----------------------------------------------------------

@pytest.mark.parametrize("dof", [1, 2, 3, 4])
def test_every_mode_kept_gives_the_full_models_frequency_response(dof):
    from antires_sym.zeros import response

    a, b = modal().response(str(dof), {"3": 1}), response(full_structure(), dof)
    assert (a.numerator, a.denominator, a.cancelled) == (b.numerator, b.denominator, b.cancelled)
    t = modal().response(str(dof), input="2")
    assert t.numerator * response(full_structure(), dof, input=2).denominator == \
        response(full_structure(), dof, input=2).numerator * t.denominator


def test_truncated_frequency_response_with_residuals_matches_the_host():
    m = ModalModel(LAM[:3], [row[:3] for row in PHI], residual_stiffness=["1000", "2000", "3000", "4000"],
                   residual_mass=["5", "6", "7", "8"])
    x = m.response("2", {"3": 1})
    for w in (7, 25, "45/2"):
        assert x.at(w) == m.host(w, {"3": 1}).response().to_list()[1][0]
    sp = x.spectrum(dps=12, lo=0, hi=100)
    assert [p.w for p in sp.poles][:3] == ["10.0000000000", "20.0000000000", "30.0000000000"]
    with pytest.raises(NotSupportedError, match="damped"):
        modal(damping=ZETA).response("2", {"3": 1})


def test_uff55_geometry_trace_lines_of_dataset_82(tmp_path):
    import pyuff

    p = tmp_path / "geo.uff"
    sets = [pyuff.prepare_15(node_nums=[1, 2], def_cs=[0, 0], disp_cs=[0, 0], color=[1, 1], x=[0.0, 1.0],
                             y=[0.0, 0.0], z=[0.0, 0.0]),
            pyuff.prepare_82(trace_num=1, n_nodes=2, color=1, id="line", nodes=np.array([1, 2])),
            pyuff.prepare_55(model_type=1, analysis_type=2, data_ch=2, spec_data_type=8, data_type=2,
                             n_data_per_node=3, load_case=1, mode_n=1, freq=2.0, modal_m=0.0, modal_damp_vis=0.0,
                             modal_damp_his=0.0, node_nums=np.array([1, 2]), r1=np.array([0.0, 0.0]),
                             r2=np.array([0.0, 0.0]), r3=np.array([0.5, 1.0]))]
    open(p, "w").close()
    pyuff.UFF(str(p)).write_sets(sets, mode="add")
    m = load_modes(p)
    assert m.geometry["lines"] == [[1, 2]] and sorted(m.geometry["nodes"]) == [1, 2]
    assert m.modal_mass is None and m.phi(m.index("2:3")) == (QQ(1),)
    assert _cli("model", "--modes", str(p)).stdout.count("geometry: 2 nodes, 1 trace lines") == 1


# -- the coupled modal model's natural frequencies (spill-over) ------------------------------------

def test_coupled_modal_structure_has_the_full_coupled_models_natural_frequencies():
    from antires_sym.hosts.modal import coupled_natural_frequencies, coupled_structure
    from antires_sym.methods.appendant import assemble_coupled
    from antires_sym.zeros import natural_frequencies

    s, view = full_structure(), modal().view()
    c = coupled_structure(view, [absorber(1, 700, 1), (spring(4, 250), 2)])
    full = assemble_coupled(s, [absorber(1, 700, 1), spring(4, 500)])
    assert [f.w for f in natural_frequencies(c, dps=15)] == [f.w for f in natural_frequencies(full, dps=15)]
    fl = coupled_natural_frequencies(view, [absorber(1, 700, 1), (spring(4, 250), 2)])
    assert np.allclose(fl, [float(f.w) for f in natural_frequencies(full, dps=15)], rtol=1e-12)


def test_search_float_margins_equal_the_full_models():
    from antires_sym.search import Bases, Candidate, search

    res, _ = modal_search(modal(), ["2"], [25], {"3": 1}, at=["1", "2", "4"], dps=12, workers=0, margins="float")
    cands = tuple(Candidate(i, k, where=(d,), bases=Bases()) for i, (k, d) in
                  enumerate((k, d) for k in ("mass", "spring", "absorber") for d in (1, 2, 4)))
    full = search(full_structure(), cands, [2], [25], dps=12, margins="float", workers=0)
    ours = [(r.name, r.value, r.margin, r.resonance) for r in res.rows if r.cls == "antiresonance"]
    assert ours and all(m is not None for _, _, m, _ in ours)
    theirs = [(r.name, r.value, r.margin, r.resonance) for r in full.rows if r.cls == "antiresonance"]
    assert [(a, b) for a, b, _, _ in ours] == [(a, b) for a, b, _, _ in theirs]
    for (_, _, m1, w1), (_, _, m2, w2) in zip(ours, theirs):  # float eigensolvers of two pencils: 6 digits
        assert abs(float(m1) - float(m2)) <= 1e-4 * max(1.0, abs(float(m2))) and abs(float(w1) / float(w2) - 1) < 1e-5


# -- hostile arguments (the campaign of round 3, session 4) ------------------------------------------

def test_modal_model_refuses_texts_numbers_and_wrong_shapes_by_name():
    """A text is not a vector ("14" was the eigenvalues 1 and 4, "01" the damping ratios 0 and 1, silently),
    a number or None is not a sequence (TypeError), a mass matrix of the wrong shape (ValueError from
    NumPy's matmul in the summary) and a load that is not a dict (AttributeError) are named."""
    P = [[1, 0], [0, 1]]
    with pytest.raises(InputError, match="the eigenvalues must be a sequence"):
        ModalModel("14", P)
    for bad in (4.0, None):
        with pytest.raises(InputError, match="the eigenvalues must be a sequence"):
            ModalModel(bad, P)
    with pytest.raises(InputError, match="must be a vector"):
        ModalModel(np.array([[100.0, 400.0]]), P)
    with pytest.raises(InputError, match="the damping ratios must be a sequence"):
        ModalModel([100, 400], P, damping="01")
    with pytest.raises(InputError, match="the modal masses must be a sequence"):
        ModalModel([100, 400], P, modal_mass=2)
    with pytest.raises(InputError, match="row 1 of the shapes"):
        ModalModel([100, 400], [1, 2])
    with pytest.raises(InputError, match=r"mass matrix M has shape \(3, 3\), expected \(2, 2\)"):
        ModalModel([100, 400], P, mass=np.eye(3))
    m = ModalModel([100, 400], P)
    with pytest.raises(InputError, match=r"mass matrix M has shape \(3, 3\)"):
        m.orthogonality(np.eye(3))
    with pytest.raises(InputError, match="must be a dict"):
        m.host(15, ["1"])
    with pytest.raises(InvalidValueError, match="0..1, got 2"):
        m.natural_frequency(2)
    assert m.natural_frequency(1) == 20 and ModalModel(np.array([100.0, 400.0]), np.eye(2)).n_modes == 2


def test_cli_modes_file_with_a_mass_matrix_of_the_wrong_shape(tmp_path):
    """`antires model --modes F.npz` with M of 3 x 3 for 4 DOF was an internal error (exit 3)."""
    p = tmp_path / "m.npz"
    P = np.array([[float(Rational(x)) for x in row] for row in PHI])
    np.savez(p, eigenvalues=[100.0, 400.0, 900.0, 1600.0], shapes=P, M=np.eye(3))
    r = _cli("model", "--modes", str(p), "--json")
    assert r.returncode == 2 and "the mass matrix M has shape (3, 3), expected (4, 4)" in r.stderr
    assert json.loads(r.stdout)["error"]["exit"] == 2


def test_modal_digit_labels_that_read_as_another_dofs_number_are_refused(tmp_path):
    """Labels 2, 1, 3, 4 made `--dof 1` DOF 2 (the label won), silently; a Structure refuses them, and so
    does a modal model now.  Labels equal to their own numbers are fine."""
    with pytest.raises(InputError, match="label '2' is ambiguous: label '2' is DOF 1, and DOF number 2"):
        ModalModel([100, 400], [[1, 0], [0, 1]], labels=["2", "1"])
    assert ModalModel([100, 400], [[1, 0], [0, 1]], labels=["1", "2"]).index("2") == 1
    p = tmp_path / "m.npz"
    np.savez(p, eigenvalues=[100.0, 400.0], shapes=np.eye(2), labels=["2", "1"])
    r = _cli("model", "--modes", str(p))
    assert r.returncode == 2 and "is ambiguous" in r.stderr


@pytest.mark.parametrize("loads, message", [
    (["3:3=0"], "the load is zero: the structure is not excited"),
    (["3:3=0", "2:3=0"], "the load is zero"),
    (["3:3="], "no force after '='"),
    (["3:3=1e400"], "outside the supported range"),
])
def test_cli_modes_load_zero_empty_or_out_of_range_is_refused(modes_file, loads, message):
    """`--load 3:3=0` on a modal host was exit 0 (a response identically zero), `3:3=` was F = 1 and
    `3:3=1e400` was accepted, silently."""
    argv = ["beta", "--modes", str(modes_file), "--spring", "1:3:100", "--dof", "2:3", "--omega", "25", "--json"]
    for ld in loads:
        argv += ["--load", ld]
    r = _cli(*argv)
    assert r.returncode == 2 and message in r.stderr
    assert json.loads(r.stdout)["error"]["exit"] == 2


def test_cli_solve_modes_with_avoid_is_refused(modes_file):
    """`solve --modes F --resonance 15 --avoid 14:16` was exit 0: the band was ignored (a modal model has no M
    and K to count natural frequencies with), and the output said "avoid: 14..16 rad/s (no natural frequency
    there; counted exactly)" of a design that puts one at 15.  Refused as --band is, and as --frf refuses it."""
    r = _cli("solve", "--modes", str(modes_file), "--load", "3:3", "--spring", "1:3:100", "--resonance", "15",
             "--avoid", "14:16", "--json")
    assert r.returncode == 2 and "--avoid with --modes" in r.stderr and "M and K" in r.stderr
    assert json.loads(r.stdout)["error"]["exit"] == 2

"""Every item of the reliability issue, each with its test: hostile input bounded, physical checks,
derived values from certified roots, the small output fixes.  (The error path and the output
files are in test_errors.py, random input in test_fuzz*.py.)"""

import json
import os
import re
import time
from fractions import Fraction

import mpmath
import numpy as np
import pytest

from antires_sym.cli import main
from antires_sym.errors import InvalidValueError, UnknownDOFError, WorkLimitError
from antires_sym.io import load_structure

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
EXAMPLE = os.path.join(ROOT, "examples", "cantilever.toml")


def run(capsys, *argv):
    status = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return status, out, err


M3 = np.diag([2.0, 1.0, 1.0])
K3 = np.array([[2.0, -1, 0], [-1, 2, -1], [0, -1, 1]]) * 100
D3 = np.array([[0.0, 0, 0], [0, 1, -1], [0, -1, 1]])


@pytest.fixture
def npz(tmp_path):
    """Write an .npz of the 3-DOF chain with the arrays given (defaults M, K, f, D_1)."""
    def make(name="m.npz", **arrays):
        base = {"M": M3, "K": K3, "f": np.array([1.0, 0, 0]), "D_1": D3}
        base.update(arrays)
        path = tmp_path / name
        np.savez(path, **{k: v for k, v in base.items() if v is not None})
        return path
    return make


def toml(tmp_path, text, name="m.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


# -- the bug: sensitivities of D_<n> elements --------------------------------------------------

@pytest.mark.parametrize("extra", [(), ("--json",), ("--damping",)])
def test_alpha_on_a_matrix_model_prints_its_sensitivity(capsys, npz, extra):
    status, out, err = run(capsys, "alpha", "--model", npz(), "--elements", "1", "--dof", "1", "--dps", "10", *extra)
    assert status == 0, err
    if "--json" in extra:
        (root,) = [r for r in json.loads(out)["roots"] if r["class"] == "antiresonance"]
        assert [d["name"] for d in root["sensitivity"]["derivatives"]] == ["w"]  # D has no defining values
    else:
        assert "dalpha/dw =" in out and "a 1 % change of w changes 1 + alpha" in out


def test_alpha_on_a_matrix_market_directory(capsys, tmp_path):
    import scipy.io

    d = tmp_path / "mm"
    d.mkdir()
    for name, A in (("M", M3), ("K", K3), ("f", np.array([[1.0], [0], [0]])), ("D_1", D3)):
        scipy.io.mmwrite(str(d / f"{name}.mtx"), A)
    status, out, err = run(capsys, "alpha", "--model", d, "--elements", "1", "--dof", "1", "--dps", "8")
    assert status == 0 and "sensitivity: dalpha/dw" in out, err


# -- files that used to give tracebacks or unsafe advice ----------------------------------------

def test_damaged_npz_files_are_named_errors(capsys, npz, tmp_path):
    good = npz().read_bytes()
    (tmp_path / "trunc.npz").write_bytes(good[: len(good) // 2])
    np.savez(tmp_path / "obj.npz", M=np.array([object(), 1], dtype=object), K=K3)
    (tmp_path / "text.npz").write_text("hello\n")
    for name, msg in (("trunc.npz", "damaged or truncated"), ("obj.npz", "holds Python objects"),
                      ("text.npz", "is not a NumPy .npz archive")):
        status, out, err = run(capsys, "alpha", "--model", tmp_path / name, "--elements", "1", "--dof", "1")
        assert status == 2 and msg in err and "Traceback" not in err, err
        assert "allow_pickle" not in err and "pickle.load" not in err  # never suggest loading unsafely


def test_npz_declared_size_is_checked_before_reading(tmp_path):
    import zipfile

    header = np.lib.format.header_data_from_array_1_0(np.zeros((2, 2)))
    header["shape"] = (10**6, 10**6)  # 8 TB declared, a few bytes stored
    buf = __import__("io").BytesIO()
    np.lib.format.write_array_header_1_0(buf, header)
    with zipfile.ZipFile(tmp_path / "huge.npz", "w") as zf:
        zf.writestr("M.npy", buf.getvalue() + b"\0" * 32)
        zf.writestr("K.npy", buf.getvalue() + b"\0" * 32)
    with pytest.raises(WorkLimitError, match="above the limit"):
        load_structure(tmp_path / "huge.npz")


def test_npy_in_matrices_with_objects(tmp_path):
    np.save(tmp_path / "M.npy", np.array([1, object()], dtype=object), allow_pickle=True)
    np.save(tmp_path / "K.npy", K3)
    p = toml(tmp_path, '[matrices]\nM = "M.npy"\nK = "K.npy"\n[[load]]\ndof = 1\nvalue = 1\n')
    with pytest.raises(Exception, match="holds Python objects"):
        load_structure(p)


# -- bounded work --------------------------------------------------------------------------------

@pytest.mark.parametrize("argv, msg", [
    (["alpha", "--elements", "12", "19", "--dof", "31", "--omega", "1e-400"], "outside the supported range"),
    (["alpha", "--elements", "12", "19", "--dof", "31", "--omega", "1e100000000"], "exponent"),
    (["alpha", "--elements", "12", "19", "--dof", "31", "--omega", "1" * 30000], "more than 20000 digits"),
    (["beta", "--beam", "29,30:37,38", "--EI", "3e7", "--mass", "1", "--dof", "33", "--n-elements", "500",
      "--max-seconds", "1"], "above the limit of 1 s"),  # estimated first (work.check): about 20 s here
    (["beta", "--beam", "29,30:37,38", "--EI", "3e7", "--mass", "1", "--dof", "33", "--n-elements", "100000"],
     "--n-elements"),
    (["attach", "--point-mass", "100000000000:1"], "DOF 100000000000"),
    (["attach", "--absorber", "33:1e400:1"], "outside the supported range"),
    (["sweep", "--elements", "12", "19", "--dof", "31", "--omega-range", "1e-40", "60"], "outside"),
    (["verify", "--poly=" + ",".join(str(c) for c in (10**700 + 1, 2 * 10**700, 10**700)), "--root", "-1"],
     "agree to about"),  # (x + 1)^2 + 10^-700: two roots 2e-350 apart
])
def test_hostile_magnitudes_fail_fast(capsys, argv, msg):
    t = time.process_time()
    status, out, err = run(capsys, *argv)
    assert status == 2 and msg in err, err
    assert time.process_time() - t < 30  # validation, not minutes of work (generous: CI machines are shared)


def test_toml_hostile_values(tmp_path):
    base = "[[chain]]\nnodes = [[0, 0], [1, 2]]\nEI1 = {EI}\nL = 1\nm0 = 1\n[[load]]\ndof = 1\nvalue = 1\n"
    with pytest.raises(InvalidValueError, match="outside the supported range"):
        load_structure(toml(tmp_path, base.format(EI="1e400")))
    with pytest.raises(InvalidValueError, match="exponent"):
        load_structure(toml(tmp_path, base.format(EI="1e100000000")))
    far = "[[mass]]\ndof = 100000000000\nm = 1\n[[load]]\ndof = 1\nvalue = 1\n"
    t = time.process_time()
    with pytest.raises(UnknownDOFError, match="belong to no chain"):  # was 11.5 GB in 33 s
        load_structure(toml(tmp_path, far))
    with pytest.raises(UnknownDOFError, match="belong to no chain"):
        load_structure(toml(tmp_path, "dofs = 100000000000\n" + base.format(EI=1)))
    assert time.process_time() - t < 5


def test_huge_coo_dof_count_is_refused_before_allocation(tmp_path):
    np.savez(tmp_path / "coo.npz", N=np.array(10**11), M_row=np.array([0]), M_col=np.array([0]),
             M_data=np.array([1.0]), K_row=np.array([0]), K_col=np.array([0]), K_data=np.array([1.0]),
             f_row=np.array([0]), f_col=np.array([0]), f_data=np.array([1.0]))
    with pytest.raises(InvalidValueError, match="DOF 2 has neither mass nor stiffness"):
        load_structure(tmp_path / "coo.npz")


def test_as_rational_never_builds_what_the_text_does_not_hold():
    from sympy import QQ

    from antires_sym.rational import as_rational

    assert as_rational("1e20000") == QQ(10**20000) and as_rational("-2.5e-3") == QQ(-1, 400)
    assert as_rational("1" * 5000 + "/7") == QQ((10**5000 - 1) // 9, 7)  # beyond Python's 4300-digit limit
    for bad in ("1e20001", "1e-99999999999", "1/0", "1e", ".", "0x10", "nan", "inf"):
        with pytest.raises(InvalidValueError):
            as_rational(bad)
    assert as_rational("1e30", bounded=True) == 10**30 and as_rational("0", bounded=True) == 0
    with pytest.raises(InvalidValueError, match="outside"):
        as_rational("1e-31", bounded=True)


def test_root_cluster_guard_estimates_the_agreement():
    import flint

    from antires_sym.roots import _cluster_bits

    for k in (10, 100, 290):  # (x + 1)^2 - 10^-2k: roots 2 10^-k apart
        e = flint.fmpz(10) ** (2 * k)
        bits = _cluster_bits(flint.fmpz_poly([e - 1, 2 * e, e]))
        assert abs(bits - k * 3.32) < 4
    assert _cluster_bits(flint.fmpz_poly([-2, 0, 1])) == 0


def test_mahler_separation_settles_the_cluster_guard_only_when_it_proves_it():
    import flint

    from antires_sym.roots import MAX_CLUSTER_BITS, _cluster_bits, _separated

    for k in (10, 100, 290):  # roots 2 10^-k apart, about 3.32 k bits of agreement (< 1000)
        e = flint.fmpz(10) ** (2 * k)
        p = flint.fmpz_poly([e - 1, 2 * e, e])
        assert _separated(p)  # Mahler's bound is tight enough here to prove it ...
        assert _cluster_bits(p) < MAX_CLUSTER_BITS  # ... and the estimate agrees
    e = flint.fmpz(10) ** 700  # (x + 1)^2 = 10^-700: roots 2 10^-350 apart, ~1160 bits > MAX_CLUSTER_BITS
    p = flint.fmpz_poly([e - 1, 2 * e, e])
    assert not _separated(p) and _cluster_bits(p) > MAX_CLUSTER_BITS
    assert _separated(flint.fmpz_poly([-2, 0, 1])) and _separated(flint.fmpz_poly([1, 1]))
    # tiny roots (|r| < 1): the root bound is then 2, still an upper bound
    assert _separated(flint.fmpz_poly([1, 0, 10**6]))


# -- derived values from the certified root, not its display -------------------------------------

def test_dps_1_designs_and_sensitivities_come_from_the_certified_root(capsys):
    status, out, _ = run(capsys, "alpha", "--elements", "12", "19", "--dof", "31", "--dps", "1", "--json")
    assert status == 0
    roots = [r for r in json.loads(out)["roots"] if r["class"] == "antiresonance"]
    true = {"-1": -0.993563110972529, "-0.8": -0.760252574311495}  # the two antiresonances
    for r in roots:
        alpha = true[r["value"]["text"]]
        designed = r["designed"][0]["value"]["value"]
        assert designed == pytest.approx(1500000 * (1 + alpha), rel=0.5)  # 1 digit: was 0.0 for alpha "-1"
        logs = [d["logarithmic"]["value"] for d in r["sensitivity"]["derivatives"]]
        assert all(np.isfinite(logs)), logs  # was inf (1 + alpha from the text "-1")


def test_offset_near_minus_one():
    from antires_sym.roots import isolate, offset

    e = Fraction(1, 10**30)
    r = isolate([-1 + e**2, 0, 1], dps=5)[0]  # -sqrt(1 - 1e-60) = -1 + 5e-61 + ...
    assert r.text == "-1.0000"
    assert offset(r, -1, 10) == pytest.approx(mpmath.mpf("5e-61"), rel=1e-10)


# -- physical checks -----------------------------------------------------------------------------

@pytest.mark.parametrize("arrays, msg", [
    ({"M": np.array([[1.0, 2, 0], [2, 1, 0], [0, 0, 1]])}, "M is not positive semidefinite"),  # diag > 0
    ({"K": -K3}, "K has a negative diagonal entry"),
    ({"K": np.array([[1.0, 3, 0], [3, 1, 0], [0, 0, 1]]) * 100}, "K is not positive semidefinite"),
    ({"M": np.zeros((3, 3))}, "M is zero"),
    ({"M": np.diag([1.0, 1, 0]), "K": np.diag([1.0, 1, 0])}, "DOF 3 has neither mass nor stiffness"),
    ({"f": np.zeros(3)}, "the load f is zero"),
])
def test_physical_checks_of_matrix_files(npz, arrays, msg):
    with pytest.raises(InvalidValueError if "load" not in msg else Exception, match=msg):
        load_structure(npz(**arrays))


def test_singular_but_semidefinite_matrices_are_accepted(npz):
    # a free chain (K with a rigid-body mode) and a massless rotation (lumped beams) are structures
    K = np.array([[1.0, -1, 0], [-1, 2, -1], [0, -1, 1]]) * 100
    s = load_structure(npz(K=K, M=np.diag([1.0, 1, 0]) + np.diag([0, 0, 1e-3])))
    assert s.N == 3
    load_structure(npz(K=K + 1e-14 * np.eye(3)))  # float rounding of a rigid-body mode: not refused


@pytest.mark.parametrize("N", [100, 2100])  # the dense eigenvalue route (<= 2000 DOF) and the sparse one above
def test_semidefinite_check_large_and_small(N):
    # above 2000 DOF the sparse elimination skipped a zero pivot as a rigid-body direction, so an indefinite K
    # with a zero diagonal entry ([[0, 1], [1, 1]]: eigenvalue -0.618) passed; up to 2000 DOF every model paid
    # two dense eigenvalue problems (5 s at N = 1500), now only one that the shifted Cholesky does not accept
    from sympy import QQ
    from sympy.polys.matrices import DomainMatrix

    from antires_sym.io.matrices import check_physical

    def dm(rows):
        return DomainMatrix({i: {j: QQ(Fraction(v).numerator, Fraction(v).denominator) for j, v in r.items()}
                             for i, r in rows.items()}, (N, N), QQ)

    M = dm({i: {i: 1} for i in range(N)})
    K = {i: {i: 1} for i in range(N)}
    K[0], K[1] = {0: 0, 1: 1}, {0: 1, 1: 1}
    with pytest.raises(InvalidValueError, match="K is not positive semidefinite"):
        check_physical(M, dm(K), "model")
    # a free spring chain (one rigid-body mode), exactly and with float rounding of it (-1e-12): accepted
    free = {i: {i: 2} for i in range(N)}
    free[0][0] = free[N - 1][N - 1] = 1
    for i in range(N - 1):
        free[i][i + 1] = free[i + 1][i] = -1
    check_physical(M, dm(free), "model")
    rounded = {i: {j: v - (Fraction(1, 10**12) if i == j else 0) for j, v in r.items()} for i, r in free.items()}
    check_physical(M, dm(rounded), "model")
    # an indefinite one without a zero diagonal: the chain minus 1e-3 I (its least eigenvalue -1e-3)
    shifted = {i: {j: v - (Fraction(1, 1000) if i == j else 0) for j, v in r.items()} for i, r in free.items()}
    with pytest.raises(InvalidValueError, match="K is not positive semidefinite"):
        check_physical(M, dm(shifted), "model")


def test_toml_physical_checks(tmp_path):
    self_loop = "[[chain]]\nnodes = [[0, 0], [1, 2], [1, 2]]\nEI1 = 1e4\nL = 1\nm0 = 1\n[[load]]\ndof = 1\nvalue = 1\n"
    with pytest.raises(Exception, match="needs two distinct nodes"):
        load_structure(toml(tmp_path, self_loop))
    zero = "[[chain]]\nnodes = [[0, 0], [1, 2]]\nEI1 = 1e4\nL = 1\nm0 = 1\n" \
           "[[load]]\ndof = 1\nvalue = 1\n[[load]]\ndof = 1\nvalue = -1\n"
    with pytest.raises(Exception, match="add up to zero"):
        load_structure(toml(tmp_path, zero, "z.toml"))


def test_matrices_paths_are_confined_to_the_model_folder(tmp_path):
    import scipy.io

    inside, outside = tmp_path / "model", tmp_path / "elsewhere"
    inside.mkdir()
    outside.mkdir()
    for d in (inside, outside):
        scipy.io.mmwrite(str(d / "M.mtx"), M3)
        scipy.io.mmwrite(str(d / "K.mtx"), K3)
    (inside / "link.mtx").symlink_to(outside / "K.mtx")
    tail = '[[load]]\ndof = 1\nvalue = 1\n'
    ok = toml(inside, f'[matrices]\nM = "M.mtx"\nK = "K.mtx"\n{tail}', "ok.toml")
    assert load_structure(ok).N == 3
    for i, ref in enumerate(("../elsewhere/K.mtx", str(outside / "K.mtx"), "link.mtx")):
        p = toml(inside, f'[matrices]\nM = "M.mtx"\nK = "{ref}"\n{tail}', f"bad{i}.toml")
        with pytest.raises(Exception, match="outside the model's folder"):
            load_structure(p)
        assert load_structure(p, allow_outside=True).N == 3


def test_allow_outside_from_the_cli(tmp_path, capsys):
    import scipy.io

    (tmp_path / "m").mkdir()
    scipy.io.mmwrite(str(tmp_path / "M.mtx"), M3)
    scipy.io.mmwrite(str(tmp_path / "K.mtx"), K3)
    scipy.io.mmwrite(str(tmp_path / "D.mtx"), D3)
    p = toml(tmp_path / "m", '[matrices]\nM = "../M.mtx"\nK = "../K.mtx"\nD = { 1 = "../D.mtx" }\n'
                             '[[load]]\ndof = 1\nvalue = 1\n')
    status, _, err = run(capsys, "alpha", "--model", p, "--elements", "1", "--dof", "1", "--dps", "6")
    assert status == 2 and "--allow-outside" in err
    status, _, err = run(capsys, "alpha", "--model", p, "--elements", "1", "--dof", "1", "--dps", "6",
                         "--allow-outside")
    assert status == 0, err


# -- the small ones ------------------------------------------------------------------------------

def test_natural_frequencies_are_correctly_rounded():
    from antires_sym.methods.appendant import characteristic_polynomial, natural_frequencies
    from antires_sym.models import helicopter
    from antires_sym.roots import isolate

    s = helicopter()
    with mpmath.workdps(90):  # reference: sqrt of lambda certified to 80 digits
        ref = [mpmath.sqrt(r.value) for r in isolate(characteristic_polynomial(s, ()), 80)
               if r.is_real and r.value >= 0]
    for dps in (4, 9, 15):  # sqrt of the dps-digit lambda, printed to dps digits, was off in 5-12 of 43
        got = [mpmath.nstr(f.omega, dps) for f in natural_frequencies(s, dps=dps)]
        with mpmath.workdps(90):
            assert got == [mpmath.nstr(x, dps) for x in ref]


def test_attach_frequencies_json_strings_are_correctly_rounded(capsys):
    from antires_sym.methods.appendant import absorber, characteristic_polynomial
    from antires_sym.models import helicopter
    from antires_sym.roots import isolate

    status, out, _ = run(capsys, "attach", "--absorber", "33:1e5:10", "--frequencies", "--json", "--dps", "12")
    assert status == 0
    got = [f["omega"]["text"] for f in json.loads(out)["natural_frequencies"]["coupled"]]
    P = characteristic_polynomial(helicopter(), [absorber(33, "1e5", 10)])
    with mpmath.workdps(80):
        want = [mpmath.nstr(mpmath.sqrt(r.value), 12) for r in isolate(P, 70) if r.is_real and r.value >= 0]
    from decimal import Decimal

    assert [Decimal(v) for v in got] == [Decimal(v) for v in want]  # the same digits ("30" is 30.0)


def test_damped_tie_is_said(capsys):
    status, out, _ = run(capsys, "alpha", "--elements", "12", "19", "--dof", "31", "--damping", "--dps", "12")
    assert status == 0 and "a tie: alpha = -0.993563110973 has the same least amplitude" in out
    status, out, _ = run(capsys, "alpha", "--elements", "12", "19", "--dof", "31", "--damping", "--dps", "12",
                         "--json")
    assert [r["text"] for r in json.loads(out)["damped"]["tied_with"]] == ["-0.993563110973"]


def test_constant_gcd_has_no_dangling_star(capsys, npz):
    status, out, _ = run(capsys, "alpha", "--model", npz(), "--elements", "1", "--dof", "1", "--dps", "8")
    assert status == 0
    (line,) = [ln for ln in out.splitlines() if "gcd(g, Delta) =" in ln]
    assert line.strip() == "gcd(g, Delta) = 1.0" and not re.search(r"\*\s*$", out, re.M)


def test_percent_never_negative_zero():
    from antires_sym.cli.attach import _percent

    assert _percent(Fraction(-1, 100)) == "-0.01 %" and _percent(0) == "0.0 %"
    assert _percent(Fraction(-3, 1000)) != "-0.0 %" and _percent(Fraction(123, 10)) == "12.3 %"


def test_user_models_have_no_rotor_speed(capsys):
    status, out, _ = run(capsys, "alpha", "--model", EXAMPLE, "--elements", "2", "3", "--dof", "7", "--json",
                         "--dps", "8")
    assert status == 0 and json.loads(out)["rotor_speed"] is None
    status, _, err = run(capsys, "alpha", "--model", EXAMPLE, "--elements", "2", "3", "--dof", "7",
                         "--rotor-speed", "30")
    assert status == 2 and "--rotor-speed applies to the built-in helicopter" in err
    status, out, _ = run(capsys, "alpha", "--elements", "12", "19", "--dof", "31", "--json", "--dps", "8")
    assert json.loads(out)["rotor_speed"] == {"value": 30.0, "text": "30", "exact": "30"}


@pytest.mark.parametrize("argv, msg", [
    (["paper", "--json", "--markdown"], "not allowed with"),
    (["alpha", "--elements", "12", "--dof", "31", "--max-megabytes", "-1"], "must be a number > 0"),
    (["alpha", "--elements", "12", "--dof", "31", "--max-megabytes", "nan"], "must be a number > 0"),
    (["alpha", "--elements", "12", "--dof", "31", "--digits", "5"], "--digits applies to a --model"),
    (["sweep", "--elements", "12", "--dof", "31", "--omega-range", "50", "60", "--points", "1"], ">= 2"),
    (["alpha", "--elements", "12", "--dof", "31", "--dps", "100000"], "1..1000"),
    (["sweep", "--elements", "12", "--dof", "31", "--rotor-speed-range", "25", "30", "--rotor-speed", "30"],
     "does not apply"),
])
def test_options_that_were_accepted_or_ignored(capsys, argv, msg):
    status, out, err = run(capsys, *argv)
    assert status == 2 and msg in err
    assert out == "" if "--json" not in argv else json.loads(out)["error"]["exit"] == 2


def test_max_megabytes_environment_is_checked(monkeypatch):
    from antires_sym.errors import InputError
    from antires_sym.io.matrices import megabytes_limit

    monkeypatch.setenv("ANTIRES_MAX_MEGABYTES", "-5")
    with pytest.raises(InputError, match="must be a positive number"):
        megabytes_limit()


def test_sweep_of_one_point_must_not_span_a_range():
    from antires_sym.errors import InputError
    from antires_sym.sweep import frequencies

    assert frequencies("60", "60", 1) == [60]
    with pytest.raises(InputError, match="one sweep point cannot run"):
        frequencies("50", "60", 1)


@pytest.mark.parametrize("poly, root, dps, tol", [("-2,0,1", "1.41421356", "5", None),
                                                  ("-2,0,1", "1.4142", "30", "0.00002"),
                                                  ("-2,0,1", "1.4142", "3", "0.0000136")])
def test_verify_evidence_is_within_the_tolerance(capsys, poly, root, dps, tol):
    argv = ["verify", f"--poly={poly}", "--root", root, "--dps", dps] + (["--tol", tol] if tol else [])
    status, out, _ = run(capsys, *argv)
    assert status == 0
    bound = float(re.search(r"\|root - claimed\| <= ([0-9.e+-]+)", out).group(1))
    claimed_tol = float(re.search(r"lies within ([0-9.e+-]+) of", out).group(1))
    assert bound <= claimed_tol  # was 2.7e-5 for a tolerance of 5e-9


def test_verify_not_verified_gives_a_lower_bound(capsys):
    status, out, _ = run(capsys, "verify", "--poly=-4,0,1", "--root", "2.00001", "--dps", "3", "--json")
    d = json.loads(out)
    assert status == 1 and d["verified"] is False
    lo, hi = (Fraction(x["text"]) for x in d["distance"])  # 3 digits, rounded outward
    assert lo <= Fraction(1, 10**5) <= hi and lo > Fraction(d["tol"]["exact"])
    assert all(Fraction(x["exact"]) >= lo for x in d["distance"][:1]) and Fraction(d["distance"][1]["exact"]) <= hi


def test_docs_cite_what_the_repository_has():
    spec = open(os.path.join(ROOT, "docs", "model.md"), encoding="utf-8").read()
    sections = set(re.findall(r"^## (§\d+)", spec, re.M))
    assert sections >= {"§1", "§2", "§3"}
    cited = set()
    for base, _, files in os.walk(ROOT):
        if any(part in base for part in (".git", "__pycache__", ".venv")):
            continue
        for name in files:
            if not name.endswith((".py", ".md", ".ipynb", ".toml")) or name == "test_reliability.py":
                continue
            text = open(os.path.join(base, name), encoding="utf-8").read()
            assert not re.search(r"\bSPEC §|\bSTYLE B\d|\(issue \d", text), name  # not in the repository
            cited |= set(re.findall(r"docs/model\.md (§\d+)", text))
    assert cited and cited <= sections


@pytest.mark.parametrize("argv, msg", [
    (["search", "--dof", "31", "--workers", "0", "--max-size", "100"], "Method 1 candidates, above 100000"),
    (["search", "--dof", "31", "--workers", "0", "--omega", "1e-400"], "outside the supported range"),
    (["search", "--dof", "31", "--workers", "0", "--rotor-speed-range", "20", "40", "--points", "10000000"],
     "--points"),
    (["zeros", "--dof", "31", "--elements", "12", "19", "--alpha", "1e400"], "outside the supported range"),
    (["zeros", "--model", EXAMPLE, "--dof", "7", "--rotor-speed", "3"], "a --model file has no rotor"),
    (["model", "--model", EXAMPLE, "--rotor-speed", "3"], "a --model file has no rotor"),
    (["model", "--rotor-speed", "1e-400"], "outside the supported range"),
    # refused at parse, before a model is built or a Dask cluster started
    (["zeros", "--dof", "31", "--dps", "100000"], "1..1000"),
    (["model", "--dps", "0"], "1..1000"),
    (["search", "--dof", "31", "--dps", "100000"], "1..1000"),
    (["search", "--dof", "31", "--workers", "-1"], "--workers: must be an integer >= 0"),
    (["search", "--dof", "31", "--appendants", "beam", "--mass-model", "bogus"], "invalid choice: 'bogus'"),
    (["search", "--dof", "31", "--appendants", "beam", "--beam-elements", "100000"], "<= 100"),
])
def test_other_commands_bound_their_input(capsys, argv, msg):
    t = time.process_time()
    status, _, err = run(capsys, *argv)
    assert status == 2 and msg in err, err
    assert time.process_time() - t < 30


def test_search_candidate_count_is_checked_before_they_are_made():
    from antires_sym.models import helicopter
    from antires_sym.search import MAX_CANDIDATES, candidates

    s = helicopter()
    assert len(candidates(s, max_size=2, elements=tuple(range(11, 21)))) == 2 * (10 + 45)  # stiffness, mass
    t = time.process_time()
    with pytest.raises(WorkLimitError, match=f"above {MAX_CANDIDATES}"):
        candidates(s, max_size=20)  # 2^21 - 1 subsets: refused from their count
    assert time.process_time() - t < 5


def test_dps_at_the_maximum_leaves_room_for_guard_digits(capsys):
    """zeros and model round at --dps from roots isolated at a few more digits (was: 'got 1008')."""
    from antires_sym.roots import GUARD_DPS, MAX_DPS, isolate

    assert isolate([-2, 0, 1], MAX_DPS + GUARD_DPS)[1].text.startswith("1.41421356")
    with pytest.raises(InvalidValueError, match="1..1064"):
        isolate([-2, 0, 1], MAX_DPS + GUARD_DPS + 1)
    status, out, err = run(capsys, "model", "--model", EXAMPLE, "--dps", str(MAX_DPS), "--json")
    assert status == 0, err
    w = json.loads(out)["natural_frequencies"][0]["w"]["text"]
    assert len(w.replace(".", "").lstrip("0")) == MAX_DPS


def test_root_isolation_of_a_high_degree_factor_is_estimated_and_limited(capsys):
    """verify --poly of degree 3000 ran for minutes with no estimate; now its isolation is estimated first."""
    from antires_sym.roots import isolation_estimate

    small, large = isolation_estimate(300, 30), isolation_estimate(1000, 30)
    assert 0.1 < small.seconds < 3 and 3 < large.seconds < 40  # measured 0.5 s and 10 s
    assert isolation_estimate(300, 1000).seconds > 5 * small.seconds  # measured 7.4 s
    poly = ",".join(str((-1) ** i * (i + 3)) for i in range(201))  # degree 200, irreducible
    t = time.process_time()
    status, _, err = run(capsys, "verify", f"--poly={poly}", "--root", "0.5", "--max-seconds", "0.001")
    assert status == 2 and "degree 200" in err and "above the limit of 0.001 s" in err, err
    assert time.process_time() - t < 10


# -- issue 19, the input side: --omega's size, its documented lower bound, `model` on matrix models ----

@pytest.mark.parametrize("digits", [300, 19990])
def test_omega_with_hundreds_of_decimals_is_refused_at_parse_with_the_maximum(capsys, digits):
    """200-500 decimals ran for minutes, 20,000 were accepted."""
    from antires_sym.cli._common import MAX_OMEGA_DIGITS

    t = time.process_time()
    status, _, err = run(capsys, "alpha", "--elements", "12", "19", "--dof", "31", "--omega", "30." + "7" * digits)
    assert status == 2 and f"at most {MAX_OMEGA_DIGITS} digits each" in err, err
    assert time.process_time() - t < 2
    assert err.count("\n") <= 12  # usage and one line


@pytest.mark.parametrize("argv", [["search", "--dof", "31", "--elements", "12", "--omega", "30." + "7" * 300],
                                  ["sweep", "--elements", "12", "19", "--dof", "31", "--omega-range",
                                   "50:70." + "1" * 300],
                                  ["zeros", "--dof", "31", "--range", "0:1." + "3" * 300]])
def test_every_frequency_option_is_bounded_at_parse(capsys, argv):
    """search's --omega and the LO:HI ranges had no digit bound (only alpha/beta/attach/solve's --omega)."""
    from antires_sym.cli._common import MAX_OMEGA_DIGITS

    t = time.process_time()
    status, _, err = run(capsys, *argv)
    assert status == 2 and f"at most {MAX_OMEGA_DIGITS} digits each" in err, err
    assert time.process_time() - t < 2


def test_omega_at_its_documented_lower_bound_works_end_to_end(capsys):
    """--omega 1e-30 failed with a 2.7 kB PrecisionError: Arb's ball, rounded to the working precision, held
    two roots that agree to ~50 digits; the isolating interval is now the ball's exact mid -/+ rad."""
    status, out, err = run(capsys, "alpha", "--elements", "12", "19", "--dof", "31", "--omega", "1e-30", "--dps", "12")
    assert status in (0, 1) and "error" not in err, err
    assert "alpha = " in out
    status, out, err = run(capsys, "alpha", "--elements", "12", "19", "--dof", "31", "--omega", "1e-31")
    assert status == 2 and "outside the supported range 1e-30" in err and len(err.splitlines()[-1]) < 200


def test_model_on_a_matrix_model_is_estimated_and_refused_under_max_seconds(tmp_path, capsys):
    """`antires model` on a 2000-DOF .npz ran more than 120 s with --max-seconds 5; now estimated first."""
    n = 400
    K = 2 * np.eye(n) - np.eye(n, k=1) - np.eye(n, k=-1)
    np.savez(tmp_path / "chain.npz", M=np.eye(n), K=K, f=np.eye(n)[0])
    t = time.process_time()
    status, _, err = run(capsys, "model", "--model", tmp_path / "chain.npz", "--max-seconds", "5")
    assert status == 2 and "natural frequencies of chain (N = 400, P of degree 400)" in err, err
    assert "above the limit of 5 s" in err
    assert time.process_time() - t < 10  # refused before the work (the file is read and checked)
    status, out, err = run(capsys, "model", "--model", EXAMPLE, "--max-seconds", "5")  # a small one runs
    assert status == 0 and "natural frequencies" in out and "estimate" not in err

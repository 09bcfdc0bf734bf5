"""User models: TOML beams equal fe-built beams, exact float conversion, round trips, named errors."""

import json
import os

import numpy as np
import pytest
import scipy.io
import scipy.sparse
from sympy import QQ
from sympy.polys.matrices import DomainMatrix

from antires_sym import Modification, fe
from antires_sym.cli import main
from antires_sym.errors import InputError, InvalidValueError, UnknownDOFError
from antires_sym.io import float_to_rational, load_matrix, load_structure, with_modification_matrix

HERE = os.path.dirname(__file__)
EXAMPLE = os.path.join(HERE, "..", "examples", "cantilever.toml")


def dense(A):
    return A.to_Matrix().tolist()


def fe_cantilever():
    """examples/cantilever.toml built directly with fe.assemble (node 0 clamped: drop its two DOF)."""
    EI = ["1.5e6", "1.5e6", "1.0e6", "1.0e6"]
    K_parts, M_parts = [], []
    for j in range(4):
        full = [2 * j - 2, 2 * j - 1, 2 * j, 2 * j + 1]  # 0-based, -2/-1 = the clamped node
        keep = [a for a, d in enumerate(full) if d >= 0]
        Ke, Me = fe.beam_stiffness(EI[j], 0, 4).to_list(), fe.beam_mass("0.296", 4).to_list()
        K_parts.append(([full[a] for a in keep], [[Ke[a][b] for b in keep] for a in keep]))
        M_parts.append(([full[a] for a in keep], [[Me[a][b] for b in keep] for a in keep]))
    K_parts.append(([6], [[QQ(25000)]]))
    M_parts.append(([6], [[QQ(1, 2)]]))
    f = fe.assemble_vector(8, [([6], [QQ(1)])])
    return fe.assemble(8, K_parts), fe.assemble(8, M_parts), f


def test_toml_beam_equals_fe_beam():
    s = load_structure(EXAMPLE)
    K, M, f = fe_cantilever()
    assert (s.N, s.name) == (8, "cantilever")
    assert dense(s.K) == dense(K) and dense(s.M) == dense(M) and dense(s.f) == dense(f)
    assert dict(s.element(1).properties)["m0"] == QQ(37, 125)  # 0.296 from its decimal text
    assert s.labels[6] == "beam node 4 w"
    assert [(e.number, e.kind) for e in s.elements][-2:] == [(5, "spring"), (6, "mass")]


def test_toml_method1_equals_direct_structure():
    # the same Method 1 on the loaded structure and on a Structure of the fe-built matrices
    s = load_structure(EXAMPLE)
    r = Modification((2, 3)).response(s, 60)
    K, M, f = fe_cantilever()
    from antires_sym.model import Structure

    s2 = Structure(M=M, K=K, f=f, elements=s.elements)
    r2 = Modification((2, 3)).response(s2, 60)
    assert r.Delta == r2.Delta and r.g == r2.g


def write_toml(tmp_path, text, name="m.toml"):
    p = tmp_path / name
    p.write_text(text)
    return str(p)


def test_toml_line_load_and_fractions(tmp_path):
    p = write_toml(tmp_path, """
[[chain]]
nodes = [[0, 0], [1, 2], [3, 4]]
EI1 = "1/3"
L = 2.5
m0 = 1
[[line_load]]
elements = [1, 2]
q = 0.5
""")
    s = load_structure(p)
    q, L = QQ(1, 2), QQ(5, 2)
    nodal = fe.line_load(q, L)  # (qL/2, qL^2/12, qL/2, -qL^2/12); the clamped node's share goes to the support
    expect = [nodal[2] + nodal[0], nodal[3] + nodal[1], nodal[2], nodal[3]]
    assert [row[0] for row in dense(s.f)] == expect
    assert dict(s.element(1).properties)["EI1"] == QQ(1, 3)


def test_float_conversion_exact_or_rounded(tmp_path):
    assert float_to_rational(0.1) == QQ(3602879701896397, 36028797018963968)
    assert float_to_rational(0.1, digits=15) == QQ(1, 10)
    p = str(tmp_path / "m.npz")
    np.savez(p, M=np.array([[0.1]]), K=np.array([[2.0]]), f=np.array([1.0]))
    assert load_structure(p).M.to_Matrix()[0, 0] == QQ(3602879701896397, 36028797018963968)
    assert load_structure(p, digits=15).M.to_Matrix()[0, 0] == QQ(1, 10)


def test_npz_and_mtx_round_trip_exact(tmp_path):
    # dyadic floats and integers are exact either way: loading gives back the very same matrices
    s = load_structure(EXAMPLE)
    scale = 2**40  # make the example's rationals dyadic floats we can write
    Kf = np.array(dense(s.K), dtype=object)
    K = np.array([[float(round(float(v) * scale)) / scale for v in row] for row in Kf])
    K = (K + K.T) / 2
    M = np.diag([1.0, 0.5, 0.25, 3.0])
    f = np.array([1.0, 0, 0, 0.125])
    K4 = K[:4, :4]
    p = str(tmp_path / "m.npz")
    np.savez(p, M=M, K=K4, f=f, labels=np.array(["a", "b", "c", "d"]))
    s1 = load_structure(p)
    assert dense(s1.K) == [[QQ(*float(v).as_integer_ratio()) for v in row] for row in K4]
    assert dense(s1.M) == [[QQ(*float(v).as_integer_ratio()) for v in row] for row in M]
    assert s1.labels == ("a", "b", "c", "d")
    d = tmp_path / "mm"
    d.mkdir()
    scipy.io.mmwrite(str(d / "M.mtx"), scipy.sparse.coo_matrix(M))
    scipy.io.mmwrite(str(d / "K.mtx"), K4)
    scipy.io.mmwrite(str(d / "f.mtx"), f.reshape(-1, 1))
    s2 = load_structure(str(d))
    assert dense(s2.K) == dense(s1.K) and dense(s2.M) == dense(s1.M) and dense(s2.f) == dense(s1.f)
    # COO triplets
    C = scipy.sparse.coo_matrix(K4)
    p3 = str(tmp_path / "coo.npz")
    np.savez(p3, N=4, K_row=C.row, K_col=C.col, K_data=C.data, M=M, f=f)
    assert dense(load_structure(p3).K) == dense(s1.K)


def test_integer_mtx_is_exact(tmp_path):
    d = tmp_path / "int"
    d.mkdir()
    scipy.io.mmwrite(str(d / "M.mtx"), np.array([[2, 0], [0, 3]]), field="integer")
    scipy.io.mmwrite(str(d / "K.mtx"), np.array([[5, -1], [-1, 4]]), field="integer")
    s = load_structure(str(d), load={2: "0.5"})
    assert dense(s.K) == [[5, -1], [-1, 4]] and dense(s.f) == [[0], [QQ(1, 2)]]


LUMPED = """
mass_model = "lumped"
[[chain]]
nodes = [[0, 0], [1, 2], [3, 4], [5, 6]]
EI1 = [2e6, 1.5e6, 1e6]
L = 4
m0 = 0.25
[[load]]
dof = 5
value = 1
"""


def test_modification_matrix_from_file_equals_element(tmp_path):
    # D given directly (D_7 in the .npz) = element 2's stiffness: the same Method 1 polynomials.
    # Lumped mass and these values are dyadic, so the float file holds the model exactly (digits=None).
    s = load_structure(write_toml(tmp_path, LUMPED))
    e = s.element(2)
    D = np.zeros((6, 6))
    for a, i in enumerate(e.dofs):
        for b, j in enumerate(e.dofs):
            D[i - 1, j - 1] = float(e.stiffness.to_Matrix()[a, b])
    p = str(tmp_path / "m.npz")
    np.savez(p, M=np.array(s.M.to_Matrix(), dtype=float), K=np.array(s.K.to_Matrix(), dtype=float),
             f=np.array(s.f.to_Matrix(), dtype=float)[:, 0], D_7=D)
    s2 = load_structure(p)
    assert dense(s2.K) == dense(s.K) and dense(s2.M) == dense(s.M) and dense(s2.f) == dense(s.f)
    assert s2.element(7).kind == "matrix" and s2.element(7).dofs == e.dofs
    r1, r2 = Modification((2,)).response(s, 60), Modification((7,)).response(s2, 60)
    assert r1.Delta == r2.Delta and r1.g == r2.g
    # the mass direction: D taken as a mass change enters the impedance as -w^2 alpha D
    r3 = Modification((7,), "mass").response(s2, 60)
    assert r3.rank == r2.rank
    with pytest.raises(InputError, match="already an element"):
        with_modification_matrix(s2, DomainMatrix({0: {0: QQ(1)}}, (6, 6), QQ), 7)


def test_rounding_changes_a_non_decimal_model(tmp_path):
    # the consistent mass has entries like 3848/4375 (no finite decimal): a float file cannot hold
    # them, digits=15 rounds them to 15 digits, the exact conversion keeps the double's value
    s = load_structure(EXAMPLE)
    p = str(tmp_path / "m.npz")
    Mf = np.array(s.M.to_Matrix(), dtype=float)
    np.savez(p, M=Mf, K=np.array(s.K.to_Matrix(), dtype=float), f=np.array(s.f.to_Matrix(), dtype=float)[:, 0])
    m_exact, m_15 = load_structure(p).M.to_Matrix()[0, 0], load_structure(p, digits=15).M.to_Matrix()[0, 0]
    assert s.M.to_Matrix()[0, 0] == QQ(3848, 4375)
    assert m_exact == QQ(*Mf[0, 0].as_integer_ratio()) and m_15 == QQ(879542857142857, 10**15)
    assert dense(load_structure(p, digits=15).K) == dense(s.K)  # K's entries are short decimals: recovered


@pytest.mark.parametrize("arrays, err, match", [
    ({"M": np.eye(2), "K": np.ones((2, 3))}, InputError, "K is 2 x 3, not square"),
    ({"M": np.eye(3), "K": np.eye(2), "f": [1, 0]}, InputError, "M is 3 x 3 but K is 2 x 2"),
    ({"M": np.eye(2), "K": [[2.0, 1.0], [0.5, 2.0]], "f": [1, 0]}, InputError, r"K is not symmetric: entry \(1, 2\)"),
    ({"M": [[1.0, np.nan], [np.nan, 1.0]], "K": np.eye(2), "f": [1, 0]}, InvalidValueError, r"entry \(1, 2\) is nan"),
    ({"M": np.eye(2), "K": [[np.inf, 0.0], [0.0, 1.0]], "f": [1, 0]}, InvalidValueError, "inf"),
    ({"M": np.eye(2), "K": np.eye(2), "f": [1, 0, 0]}, InputError, "load f has shape"),
    ({"M": np.eye(2), "K": np.eye(2)}, InputError, "no load"),
    ({"M": np.eye(2), "K": np.eye(2), "f": [1, 0], "X": np.eye(2)}, InputError, "unknown array"),
    ({"M": np.eye(2), "K": np.eye(2), "f": [1, 0], "D_1": np.ones((3, 3))}, InputError, "D_1 is 3 x 3"),
])
def test_bad_npz(tmp_path, arrays, err, match):
    p = str(tmp_path / "bad.npz")
    np.savez(p, **{k: np.asarray(v) for k, v in arrays.items()})
    with pytest.raises(err, match=match) as info:
        load_structure(p)
    assert "bad.npz" in str(info.value)  # the file is named


@pytest.mark.parametrize("text, err, match", [
    ("[[chain]]\nnodes=[[0,0],[1,2]]\nEI1=1\nL=1\nm0=1\n[[load]]\ndof=3\nvalue=1\n", UnknownDOFError, "DOF 3"),
    ("dofs=2\n[[chain]]\nnodes=[[0,0],[1,5]]\nEI1=1\nL=1\nm0=1\n", UnknownDOFError, "DOF 5"),
    ("[[chain]]\nnodes=[[0,0],[1,4]]\nEI1=1\nL=1\nm0=1\n[[load]]\ndof=1\nvalue=1\n", UnknownDOFError,
     "DOF 2, 3 of 1..4 belong to no"),
    ("[[chain]]\nnodes=[[0,0],[1,2]]\nEI=1\nL=1\nm0=1\n", InputError, "unknown key.*EI"),
    ("[[chain]]\nnodes=[[0,0],[1,2]]\nEI1=1\nL=1\nm0=nan\n[[load]]\ndof=1\nvalue=1\n", InvalidValueError, "m0"),
    ("[[chain]]\nnodes=[[0,0],[1,2]]\nEI1=1\nL=-1\nm0=1\n", InvalidValueError, "length"),
    ("[[spring]]\ndofs=[1]\nk=1\n[[mass]]\ndof=1\nm=1\n", InputError, "no \\[\\[load\\]\\]"),
    ("[[spring]]\nelement=1\ndofs=[1]\nk=1\n[[mass]]\nelement=1\ndof=1\nm=1\n", InputError, "used twice"),
    ("[[chain]\n", InputError, "not valid TOML"),
    ("[[line_load]]\nelements=[9]\nq=1\n[[mass]]\ndof=1\nm=1\n", InputError, "element 9 is not a beam"),
])
def test_bad_toml(tmp_path, text, err, match):
    p = write_toml(tmp_path, text, "bad.toml")
    with pytest.raises(err, match=match):
        load_structure(p)


def test_toml_matrices_manifest(tmp_path):
    scipy.io.mmwrite(str(tmp_path / "M.mtx"), np.array([[2, 0], [0, 1]]), field="integer")
    scipy.io.mmwrite(str(tmp_path / "K.mtx"), np.array([[3, -1], [-1, 1]]), field="integer")
    np.save(str(tmp_path / "D.npy"), np.array([[1.0, -1.0], [-1.0, 1.0]]))
    p = write_toml(tmp_path, 'name = "two"\n[matrices]\nM = "M.mtx"\nK = "K.mtx"\nD = { 4 = "D.npy" }\n'
                             '[[load]]\ndof = 1\nvalue = 0.25\n')
    s = load_structure(p)
    assert s.name == "two" and dense(s.f) == [[QQ(1, 4)], [0]] and s.element(4).dofs == (1, 2)
    assert dense(load_matrix(str(tmp_path / "D.npy"))) == [[1, -1], [-1, 1]]


def test_unknown_format_and_digits(tmp_path):
    with pytest.raises(InputError, match="unknown model format"):
        p = tmp_path / "x.csv"
        p.write_text("1")
        load_structure(str(p))
    with pytest.raises(InputError, match="directory of M.mtx"):
        load_structure(str(tmp_path / "K.mtx"))
    with pytest.raises(InvalidValueError, match="digits"):
        load_structure(EXAMPLE, digits=0)


def test_cli_model(capsys, tmp_path):
    status = main(["alpha", "--model", EXAMPLE, "--elements", "2", "3", "--dof", "7", "--dps", "12", "--json"])
    out = capsys.readouterr().out
    assert status == 0
    d = json.loads(out)
    assert d["model"] == "cantilever" and d["elements"] == [2, 3]
    exact = Modification((2, 3)).response(load_structure(EXAMPLE), 60)[7]
    assert [r["class"] for r in d["roots"]] == [r.cls for r in exact.roots(12)]
    # bad model files: exit status 2, the culprit named on stderr
    p = str(tmp_path / "bad.npz")
    np.savez(p, M=np.eye(2), K=np.array([[1.0, 2.0], [3.0, 1.0]]), f=np.ones(2))
    assert main(["alpha", "--model", p, "--elements", "1", "--dof", "1"]) == 2
    assert "not symmetric" in capsys.readouterr().err
    assert main(["alpha", "--model", EXAMPLE, "--elements", "9", "--dof", "1"]) == 2
    assert "element 9" in capsys.readouterr().err
    assert main(["alpha", "--model", EXAMPLE, "--elements", "1", "--dof", "99"]) == 2
    assert "DOF 99" in capsys.readouterr().err


def test_bad_matrix_market(tmp_path):
    d = tmp_path / "mm"
    d.mkdir()
    (d / "M.mtx").write_text("%%MatrixMarket matrix coordinate real general\n2 2 1\n1 1 nonsense\n")
    scipy.io.mmwrite(str(d / "K.mtx"), np.eye(2))
    with pytest.raises(InputError, match="not a valid Matrix Market file"):
        load_structure(str(d), load={1: 1})
    scipy.io.mmwrite(str(d / "M.mtx"), np.array([[1.0, 0.5], [0.25, 1.0]]))
    with pytest.raises(InputError, match=r"M is not symmetric: entry \(1, 2\) is 1/2 but \(2, 1\) is 1/4"):
        load_structure(str(d), load={1: 1})
    scipy.io.mmwrite(str(d / "M.mtx"), np.eye(2))
    with pytest.raises(UnknownDOFError, match="DOF 3"):
        load_structure(str(d), load={3: 1})
    (d / "X.mtx").write_text((d / "K.mtx").read_text())
    with pytest.raises(InputError, match="unknown matrix file"):
        load_structure(str(d), load={1: 1})
    (d / "X.mtx").unlink()
    (d / "M.mtx").unlink()
    with pytest.raises(InputError, match="no M.mtx"):
        load_structure(str(d), load={1: 1})


def test_cli_other_commands_take_model(capsys):
    assert main(["attach", "--model", EXAMPLE, "--absorber", "7:1800:1", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["model"] == "cantilever"
    assert main(["beta", "--model", EXAMPLE, "--beam", "1,2:5,6", "--EI", "1e6", "--mass", "0.5", "--dof", "7",
                 "--dps", "10", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert [r["class"] for r in d["roots"]].count("antiresonance") == 2


def test_effect_of_the_float_conversion_on_the_roots(tmp_path):
    # README "User models": the antiresonances of the example, saved as floats, move by ~1e-18
    # (exact conversion), ~1e-16 (digits=15), ~1e-14 (digits=12) from those of the decimal model
    import mpmath

    s = load_structure(EXAMPLE)
    D = np.zeros((8, 8))
    for n in (2, 3):
        e = s.element(n)
        for a, i in enumerate(e.dofs):
            for b, j in enumerate(e.dofs):
                D[i - 1, j - 1] += float(e.stiffness.to_Matrix()[a, b])
    p = str(tmp_path / "c.npz")
    np.savez(p, M=np.array(s.M.to_Matrix(), dtype=float), K=np.array(s.K.to_Matrix(), dtype=float),
             f=np.array(s.f.to_Matrix(), dtype=float)[:, 0], D_9=D)
    ref = [r.value for r in Modification((2, 3)).response(s, 60).antiresonances(7, dps=30)]
    shift = {}
    for d in (None, 15, 12):
        got = [r.value for r in Modification((9,)).response(load_structure(p, digits=d), 60).antiresonances(7, dps=30)]
        assert len(got) == len(ref) == 3
        shift[d] = max(abs(a - b) for a, b in zip(got, ref, strict=True))
    assert 0 < shift[None] < mpmath.mpf("1e-17") and shift[15] < mpmath.mpf("1e-15") < shift[12] < mpmath.mpf("1e-13")

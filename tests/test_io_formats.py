"""Nastran (DMIG punch/bulk, OP4) and Abaqus (*MATRIX GENERATE) models: exact from their text,
round trips through pyNastran's writers, the same designs as the model they describe, named errors."""

import json
import os
from fractions import Fraction

import numpy as np
import pytest
from sympy import QQ
from sympy.polys.matrices import DomainMatrix

from antires_sym.cli import main
from antires_sym.errors import FileFormatError, InputError, MissingDataError, NotSupportedError
from antires_sym.impedance import Receptance
from antires_sym.io import load_structure, model_format
from antires_sym.io.abaqus import from_abaqus
from antires_sym.io.nastran import from_dmig, from_op4, nastran_number, read_op4_text, write_op4_binary
from antires_sym.methods.appendant import absorber, couple, point_mass, spring
from antires_sym.methods.design import design_appendant
from antires_sym.model import Structure
from antires_sym.models.chain import beam_chain

pyNastran = pytest.importorskip("pyNastran")


def run(capsys, *argv):
    status = main(list(argv))
    out, err = capsys.readouterr()
    return status, out, err


def write(path, text):
    with open(path, "w") as fh:
        fh.write(text)
    return str(path)


def dense(A):
    return A.to_Matrix().tolist()


# a lumped-mass cantilever: every entry of K and M a short decimal, so a text file holds it exactly
CHAIN = beam_chain(2, mass_model="lumped")
GRIDS = [(101, 3), (101, 5), (102, 3), (102, 5)]  # (grid, component) of DOF 1..4: w and theta of two grids


def dmig_small(A, name):
    """A DMIG matrix in small-field format, lower triangle, several entries per column card (continuations)."""
    lines = [f"DMIG    {name:<8}{0:>8}{6:>8}{1:>8}{0:>8}"]
    rows = A.to_list()
    for j, (gj, cj) in enumerate(GRIDS):
        entries = [(GRIDS[i], rows[i][j]) for i in range(j, len(GRIDS)) if rows[i][j] != 0]
        if not entries:
            continue
        fields = [f"{gj:>8}", f"{cj:>8}", " " * 8]
        for (gi, ci), v in entries:
            fields += [f"{gi:>8}", f"{ci:>8}", f"{_short(v):>8}", " " * 8]
        line, rest = "DMIG    " + f"{name:<8}" + "".join(fields[:7]), fields[7:]
        lines.append(line)
        while rest:
            lines.append("+       " + "".join(rest[:8]))
            rest = rest[8:]
    return "\n".join(lines) + "\n"


def _short(v):
    """A real in 8 characters: '562500.', or Nastran's exponent without a letter ('-1.125+6')."""
    fr = Fraction(int(v.numerator), int(v.denominator))
    text = f"{float(fr):.10g}"
    if "e" not in text and len(text) < 8:
        return text if "." in text else text + "."
    m, e = f"{float(fr):.6e}".split("e")
    m = m.rstrip("0")
    text = f"{m}{int(e):+d}"
    assert len(text) <= 8, text
    return text


def test_nastran_numbers_exact_from_their_text():
    assert nastran_number("1.5D+06") == 1500000
    assert nastran_number("-2.5E5") == -250000
    assert nastran_number("1.25+3") == 1250
    assert nastran_number("-.5-3") == QQ(-1, 2000)
    assert nastran_number("7") == 7
    assert nastran_number("0.1") == QQ(1, 10)  # not 3602879701896397/36028797018963968
    with pytest.raises(FileFormatError, match="'1.2.3'"):
        nastran_number("1.2.3")


def test_dmig_small_field_with_continuations_is_the_exact_model(tmp_path):
    text = dmig_small(CHAIN.K, "KAAX") + dmig_small(CHAIN.M, "MAAX")
    assert "\n+       " in text  # columns continued on a second line
    s = from_dmig(write(tmp_path / "chain.pch", "$ punch\n" + text), load={"102:3": 1})
    assert s.labels == ("101:3", "101:5", "102:3", "102:5")
    assert dense(s.K) == dense(CHAIN.K) and dense(s.M) == dense(CHAIN.M)  # lower triangle expanded
    assert dense(s.f) == dense(CHAIN.f)


def test_dmig_large_and_free_field_and_punch_quirks(tmp_path):
    # large field: DMIG* and '*' continuations; the component abuts the value (Nastran's punch writes
    # them so) and D exponents; free field with a ',' continuation; both equal the small-field file
    large = (
        "DMIG    KAAX           0       6       2       0                       2\n"
        "DMIG*   KAAX                         101               3\n"
        "*                    101               3 2.000000000D+00\n"
        "*                    102               3-1.000000000D+00\n"
        "DMIG*   KAAX                         102               3\n"
        "*                    102               31.500000000D+00\n"
        "DMIG,MAAX,0,6,1,0\n"
        "DMIG,MAAX,101,3,,101,3,.1\n"
        "DMIG,MAAX,102,3,,102,3,2.5-1\n"
        "DMIG,BAAX,0,6,1\n"
        "DMIG,BAAX,102,3,,101,3,-1.\n"
        ",102,3,1.,\n"
        "DMIG,BAAX,101,3,,101,3,1.\n"
        "DMIG    PAX            0       9       1\n"
        "DMIG    PAX            1       0             102       3      1.\n"
    )
    s = from_dmig(write(tmp_path / "two.bdf", "BEGIN BULK\nGRID,101,,0.,0.,0.\n" + large + "ENDDATA\n"))
    assert s.labels == ("101:3", "102:3")
    assert dense(s.K) == [[2, -1], [-1, QQ(3, 2)]]
    assert dense(s.M) == [[QQ(1, 10), 0], [0, QQ(1, 4)]]
    assert dense(s.C) == [[1, -1], [-1, 1]]  # BAAX, lower triangle given on a continuation line
    assert dense(s.f) == [[0], [1]]  # PAX


def test_dmig_written_by_pynastran_round_trips(tmp_path):
    from pyNastran.bdf.cards.dmig import DMIG

    cards = []
    for name, A in (("KAAX", CHAIN.K), ("MAAX", CHAIN.M)):
        gi, gj, vals = [], [], []
        for j in range(4):
            for i in range(j, 4):
                v = A[i, j].element
                if v != 0:
                    gi.append(GRIDS[i])
                    gj.append(GRIDS[j])
                    vals.append(float(v))
        cards.append(DMIG(name, 6, 2, 0, 0, None, gj, gi, vals))
    for size, double in ((8, False), (16, True)):
        text = "".join(c.write_card(size=size, is_double=double) for c in cards)
        s = from_dmig(write(tmp_path / f"pyn{size}.pch", text), load={"102:3": 1})
        assert dense(s.K) == dense(CHAIN.K) and dense(s.M) == dense(CHAIN.M), size
        assert s.labels == ("101:3", "101:5", "102:3", "102:5")


def test_dmig_text_is_exact_not_the_nearest_double(tmp_path):
    text = ("DMIG    KAAX           0       6       1\nDMIG    KAAX       1       1               1       1     0.1\n"
            "DMIG    MAAX           0       6       1\nDMIG    MAAX       1       1               1       1      3.\n")
    s = from_dmig(write(tmp_path / "one.dat", text), load={1: 1})
    assert s.K[0, 0].element == QQ(1, 10) and s.labels == ("1:1",)


def test_structural_damping_k4_at_the_design_frequency(tmp_path):
    text = ("DMIG    KAAX           0       6       1\nDMIG    KAAX       1       1               1       1     10.\n"
            "DMIG    MAAX           0       6       1\nDMIG    MAAX       1       1               1       1      1.\n"
            "DMIG    K4AAX          0       6       1\nDMIG    K4AAX      1       1               1       1      2.\n")
    path = write(tmp_path / "k4.pch", text)
    with pytest.raises(NotSupportedError, match="K4AAX"):
        from_dmig(path, load={1: 1})
    s = from_dmig(path, load={1: 1}, w=4)
    assert s.C[0, 0].element == QQ(1, 2)  # i w C = i K4 at w = 4


@pytest.mark.parametrize("text, error, match", [
    ("DMIG    KAAX           0       6       1\nDMIG    KAAX       1       1               1       1    1.x\n"
     "DMIG    MAAX           0       6       1\nDMIG    MAAX       1       1               1       1      1.\n",
     FileFormatError, "line 2: DMIG KAAX, column 1:1, row 1:1: value '1.x'"),
    ("DMIG    KAAX           0       6       1\nDMIG    KAAX       1       1               1       1      1.\n",
     MissingDataError, "no pair of stiffness and mass"),
    ("DMIG    KAAX       1       1               1       1      1.\n", FileFormatError, "before the header"),
    ("DMIG    KAAX           0       6       1\nDMIG    KAAX       1       1               2       1      1.\n"
     "DMIG    KAAX       2       1               1       1      2.\n"
     "DMIG    MAAX           0       6       1\nDMIG    MAAX       1       1               1       1      1.\n",
     InputError, "KAAX is not symmetric: entry \\(2:1, 1:1\\) is 1 but \\(1:1, 2:1\\) is 2"),
    ("DMIG    KAAX           0       6       1\nDMIG    KAAX       1       1               1       1      1.\n"
     "DMIG    KAAX       1       1               1       1      1.\n"
     "DMIG    MAAX           0       6       1\nDMIG    MAAX       1       1               1       1      1.\n",
     FileFormatError, "given twice"),
    ("DMIG    KAAX           0       6       3\nDMIG    KAAX       1       1               1       1      1.     2.\n"
     "DMIG    MAAX           0       6       1\nDMIG    MAAX       1       1               1       1      1.\n",
     NotSupportedError, "complex"),
    ("DMIG    KAAX           0       6       1\n" + "".join(f"{x:>8}" for x in ("DMIG    ", "KAAX", 1, 1, "", 1, 1,
                                                                            "1.+99999")) + "\n"
     "DMIG    MAAX           0       6       1\nDMIG    MAAX       1       1               1       1      1.\n",
     FileFormatError, "exponent .* is beyond"),  # refused at once, not a 10^5-digit integer
])
def test_dmig_bad_input_named_errors(tmp_path, text, error, match):
    with pytest.raises(error, match=match):
        from_dmig(write(tmp_path / "bad.pch", text), load={1: 1})


def test_op4_ascii_dense_and_sparse_exact_and_binary(tmp_path):
    from pyNastran.op4.op4 import read_op4, write_op4
    from scipy.sparse import coo_matrix

    K = np.array([[2.0, -1, 0], [-1, 2, -1 / 3], [0, -1 / 3, 1 / 3]])  # positive definite (minors 2, 3, 7/9)
    M = np.diag([0.1, 0.25, 0.5])
    write_op4(str(tmp_path / "d.op4"), {"KAAX": (6, K), "MAAX": (6, M)}, is_binary=False)
    write_op4(str(tmp_path / "s.op4"), {"KAAX": (6, coo_matrix(K)), "MAAX": (6, coo_matrix(M))}, is_binary=False)
    write_op4_binary(tmp_path / "b.op4", {"KAAX": (6, K), "MAAX": (6, M)})
    d, sp, b = (from_op4(tmp_path / f"{n}.op4", load={1: 1}) for n in "dsb")
    # ASCII: the 17-digit decimal text exactly (1/3 is written 3.3333333333333331E-01), and as floats what
    # pyNastran reads; binary: the doubles themselves, exactly
    assert d.K[2, 2].element == QQ(33333333333333331, 10**17) and d.M[0, 0].element == QQ(10000000000000001, 10**17)
    assert dense(d.K) == dense(sp.K) and dense(d.M) == dense(sp.M)
    for name in ("d", "s"):
        ref = read_op4(str(tmp_path / f"{name}.op4"))["KAAX"].data
        ref = ref.toarray() if hasattr(ref, "toarray") else ref
        assert np.array_equal(np.array(d.K.to_Matrix(), dtype=float), ref)
    assert b.K[2, 2].element == QQ(*(1 / 3).as_integer_ratio()) and b.M[0, 0].element == QQ(*(0.1).as_integer_ratio())
    assert from_op4(tmp_path / "b.op4", 15, load={1: 1}).K[2, 2].element == QQ(333333333333333, 10**15)
    assert b.labels == ("DOF 1", "DOF 2", "DOF 3")
    raw = read_op4_text(tmp_path / "s.op4")
    assert raw["KAAX"][0] == 6 and raw["KAAX"][3][(1, 0)] == -1  # form, and entry (2, 1)


def test_op4_corrupt_named_error(tmp_path):
    path = write(tmp_path / "bad.op4", "       2       2       6       2KAAX    1P,3E23.16\n"
                                       "       1       1       2\n 1.0000000000000000E+00 x.0\n")
    with pytest.raises(FileFormatError, match="bad.op4"):
        from_op4(path, load={1: 1})


def abaqus_pair(folder, job="job", triangle="lower", step=1):
    for tag, A in (("STIF", CHAIN.K), ("MASS", CHAIN.M)):
        rows = A.to_list()
        lines = ["** *MATRIX GENERATE output"]
        for i in range(4):
            for j in range(4):
                keep = {"lower": i >= j, "upper": i <= j, "full": True}[triangle]
                if keep and rows[i][j] != 0:
                    ni, di = divmod(i, 2)
                    nj, dj = divmod(j, 2)
                    v = Fraction(int(rows[i][j].numerator), int(rows[i][j].denominator))
                    lines.append(f"{ni + 1},{2 * di + 2}, {nj + 1},{2 * dj + 2}, {float(v):.13e}")
        write(os.path.join(folder, f"{job}_{tag}{step}.mtx"), "\n".join(lines) + "\n")
    return os.path.join(folder, f"{job}_STIF{step}.mtx")


@pytest.mark.parametrize("triangle", ["lower", "upper", "full"])
def test_abaqus_pair_is_the_exact_model(tmp_path, triangle):
    s = from_abaqus(abaqus_pair(tmp_path, triangle=triangle), load={"2:2": 1})
    assert s.labels == ("1:2", "1:4", "2:2", "2:4") and s.name == "job"
    assert dense(s.K) == dense(CHAIN.K) and dense(s.M) == dense(CHAIN.M) and dense(s.f) == dense(CHAIN.f)
    assert dense(load_structure(os.path.join(tmp_path, "job_MASS1.mtx"), load={"2:2": 1}).K) == dense(CHAIN.K)


def test_abaqus_bad_input(tmp_path):
    path = abaqus_pair(tmp_path)
    os.remove(os.path.join(tmp_path, "job_MASS1.mtx"))
    with pytest.raises(MissingDataError, match="job_MASS1.mtx not found"):
        from_abaqus(path, load={1: 1})
    write(tmp_path / "c_STIF1.mtx", "1, 1, 2.0\n")
    write(tmp_path / "c_MASS1.mtx", "1,1, 1,1, 1.\n")
    with pytest.raises(FileFormatError, match="FORMAT=COORDINATE"):
        from_abaqus(tmp_path / "c_STIF1.mtx", load={1: 1})
    write(tmp_path / "d_STIF1.mtx", "1,1, 2,1, 2.\n2,1, 1,1, 3.\n1,1, 1,1, 1.\n2,1, 2,1, 1.\n")
    write(tmp_path / "d_MASS1.mtx", "1,1, 1,1, 1.\n")
    with pytest.raises(InputError, match="not symmetric"):
        from_abaqus(tmp_path / "d_STIF1.mtx", load={1: 1})



def test_designs_on_an_abaqus_pair_through_the_cli(tmp_path, capsys):
    # `--model job_STIF1.mtx` (either file of the pair) is the chain; labels node:dof name its DOF
    path = abaqus_pair(tmp_path)
    a = design_appendant(CHAIN, absorber(1, 1000, 1), 3, 30, dps=20)
    for model in (path, os.path.join(tmp_path, "job_MASS1.mtx")):
        status, out, _ = run(capsys, "beta", "--model", model, "--load", "2:2", "--absorber", "1:2:1000:1", "--dof",
                             "2:2", "--omega", "30", "--dps", "20", "--json")
        assert status in (0, 1)
        d = json.loads(out)
        assert [r["value"]["text"] for r in d["roots"]] == [r.text for r in a.roots] and d["dof"] == 3
    status, out, _ = run(capsys, "attach", "--model", path, "--load", "2:2", "--spring", "1:2,2:4:5000",
                         "--dofs", "2:2", "--omega", "30", "--json")
    assert status == 0
    x = couple(Receptance(CHAIN, 30), [spring(1, 5000, 4)]).x
    assert [r["modified"]["exact"] for r in json.loads(out)["dofs"]] == [str(x[2])]

def test_front_door_by_extension_and_format(tmp_path):
    text = dmig_small(CHAIN.K, "KAAX") + dmig_small(CHAIN.M, "MAAX")
    assert model_format(write(tmp_path / "m.pch", text)) == "nastran"
    odd = write(tmp_path / "m.txt", text)
    with pytest.raises(InputError, match="unknown model format '.txt'"):
        load_structure(odd)
    assert dense(load_structure(odd, format="nastran", load={3: 1}).K) == dense(CHAIN.K)
    assert model_format(abaqus_pair(tmp_path)) == "abaqus"
    with pytest.raises(InputError, match="Abaqus model is a <job>_STIF"):
        model_format(write(tmp_path / "K.mtx", "%%MatrixMarket matrix coordinate real general\n"))


def test_designs_on_a_nastran_model_equal_the_designs_on_the_model(tmp_path, capsys):
    path = write(tmp_path / "chain.pch", dmig_small(CHAIN.K, "KAAX") + dmig_small(CHAIN.M, "MAAX"))
    s = from_dmig(path, load={"102:3": 1})
    w = 30
    # Method 2 with every appendant kind, on the loaded model and on the chain itself: equal exactly
    apps = [absorber(1, 1000, 1), spring(1, 5000, 3), spring(3, 2000), point_mass(1, "0.5")]
    assert couple(Receptance(s, w), apps).x == couple(Receptance(CHAIN, w), apps).x
    # Method 3 through the CLI: labels and numbers name the same DOF, and the roots are the model's
    a = design_appendant(CHAIN, absorber(1, 1000, 1), 3, w, dps=20)
    for dof_args in (["--absorber", "101:3:1000:1", "--dof", "102:3"], ["--absorber", "1:1000:1", "--dof", "3"]):
        status, out, _ = run(capsys, "beta", "--model", path, "--load", "102:3", *dof_args, "--omega", "30",
                             "--dps", "20", "--json")
        assert status in (0, 1)
        d = json.loads(out)
        assert [r["value"]["text"] for r in d["roots"]] == [r.text for r in a.roots]
        assert d["appendant"]["kind"] == "absorber" and d["dof"] == 3
    status, out, _ = run(capsys, "attach", "--model", path, "--load", "102:3=2", "--point-mass", "102:3:0.5",
                         "--dofs", "102:3", "101:3", "--omega", "30", "--json")
    assert status == 0
    x = couple(Receptance(CHAIN.with_load([0, 0, 2, 0]), w), [point_mass(3, "0.5")]).x
    assert [r["modified"]["exact"] for r in json.loads(out)["dofs"]] == [str(x[2]), str(x[0])]


def test_structure_dof_labels():
    s = Structure(M=DomainMatrix.eye(2, QQ), K=DomainMatrix.eye(2, QQ), f=DomainMatrix([[QQ(1)], [QQ(0)]], (2, 1), QQ),
                  labels=("7:1", "7:2"))
    assert s.dof_number("7:2") == 2 and s.dof_number("1") == 1 and s.dof_number(2) == 2
    with pytest.raises(InputError, match="'7:3' is not a DOF"):
        s.dof_number("7:3")


def test_model_and_zeros_commands_read_nastran_with_load_and_labels(tmp_path, capsys):
    path = write(tmp_path / "chain.pch", dmig_small(CHAIN.K, "KAAX") + dmig_small(CHAIN.M, "MAAX"))
    status, out, _ = run(capsys, "model", "--model", path, "--load", "102:3", "--json")
    assert status == 0 and [d["label"] for d in json.loads(out)["dofs"]] == ["101:3", "101:5", "102:3", "102:5"]
    by_label = run(capsys, "zeros", "--model", path, "--load", "102:3", "--dof", "101:3", "--input", "102:5",
                   "--json")
    by_number = run(capsys, "zeros", "--model", path, "--load", "102:3", "--dof", "1", "--input", "4", "--json")
    assert by_label[0] == 0 and json.loads(by_label[1]) == json.loads(by_number[1])


def test_search_takes_dof_labels(tmp_path, capsys):
    path = write(tmp_path / "chain.pch", dmig_small(CHAIN.K, "KAAX") + dmig_small(CHAIN.M, "MAAX"))
    outs = [run(capsys, "search", "--model", path, "--load", "102:3", "--dof", d, "--omega", "30", "--appendants",
                "mass", "--property", "none", "--workers", "0", "--json", "--no-progress") for d in ("102:3", "3")]
    assert outs[0][:2] == outs[1][:2] and "--dof" not in outs[0][2]

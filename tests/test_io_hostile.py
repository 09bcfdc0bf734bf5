"""Hostile model files (the input side of the third reliability round): ambiguous labels, duplicated
or encrypted archive members, values beyond the supported magnitudes, TOML scalars and deep nesting,
special files, files above the size limit.  Each is a named error at load (exit 2 from the CLI), at once."""

import os
import subprocess
import sys
import zipfile

import numpy as np
import pytest
from sympy import QQ
from sympy.polys.matrices import DomainMatrix

from antires_sym.cli import main
from antires_sym.errors import InputError, InvalidValueError, WorkLimitError
from antires_sym.io import load_frf, load_structure
from antires_sym.model import Structure


def run(capsys, *argv):
    status = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return status, out, err


def chain_npz(path, n=3, **extra):
    K = 2 * np.eye(n) - np.eye(n, k=1) - np.eye(n, k=-1)
    np.savez(path, M=np.eye(n), K=K, f=np.eye(n)[0], **extra)
    return path


def three():
    I3 = DomainMatrix.eye(3, QQ)
    f = DomainMatrix([[QQ(1)], [QQ(0)], [QQ(0)]], (3, 1), QQ)
    return I3, I3 * 2, f


# -- labels ----------------------------------------------------------------------------------------

def test_duplicated_labels_are_refused_naming_both_dof(tmp_path, capsys):
    M, K, f = three()
    with pytest.raises(InputError, match=r"DOF 1 and DOF 3 have the same label 'tip'"):
        Structure(M=M, K=K, f=f, labels=("tip", "mid", "tip"))
    with pytest.raises(InputError, match=r"DOF 2 and DOF 3 have the same label 'b'"):
        Structure(M=M, K=K, f=f, labels=("a", "b", " b"))  # read as --dof reads them: without blanks
    path = chain_npz(tmp_path / "dup.npz", labels=np.array(["tip", "mid", "tip"]))
    with pytest.raises(InputError, match=r"dup\.npz: DOF 1 and DOF 3 have the same label"):
        load_structure(path)
    status, _, err = run(capsys, "model", "--model", path)
    assert status == 2 and "same label 'tip'" in err


def test_digit_labels_that_read_as_another_dof_number_are_refused(tmp_path, capsys):
    """Labels "3", "2", "1" made --dof 1 mean DOF 3: refused, naming both readings."""
    M, K, f = three()
    with pytest.raises(InputError, match=r"label '3' is DOF 1, and DOF number 3 is another DOF \(label '1'\)"):
        Structure(M=M, K=K, f=f, labels=("3", "2", "1"))
    path = chain_npz(tmp_path / "digits.npz", labels=np.array(["3", "2", "1"]))
    status, _, err = run(capsys, "alpha", "--model", path, "--elements", "1", "--dof", "1")
    assert status == 2 and "label '3' is DOF 1" in err
    # a digit label equal to its own number, and digits beyond N, are no ambiguity
    s = Structure(M=M, K=K, f=f, labels=("1", "x", "3"))
    assert [s.dof_number(t) for t in ("1", "3", "x", "2")] == [1, 3, 2, 2]
    s = Structure(M=M, K=K, f=f, labels=("100", "0", "7"))
    assert s.dof_number("100") == 1 and s.dof_number("2") == 2
    from antires_sym.model import check_labels

    check_labels(("a", "b"))


# -- archives ------------------------------------------------------------------------------------

def _npy(a):
    import io

    buf = io.BytesIO()
    np.save(buf, a)
    return buf.getvalue()


def test_npz_with_two_members_of_one_name_is_refused(tmp_path):
    path = tmp_path / "two.npz"
    n = 2
    with zipfile.ZipFile(path, "w") as zf, pytest.warns(UserWarning, match="Duplicate name"):
        zf.writestr("M.npy", _npy(np.eye(n)))
        zf.writestr("K.npy", _npy(2 * np.eye(n)))
        zf.writestr("f.npy", _npy(np.ones(n)))
        zf.writestr("K.npy", _npy(5 * np.eye(n)))  # numpy.load would silently take this one
    with pytest.raises(InputError, match=r"two members named 'K\.npy'"):
        load_structure(path)


def test_npz_with_an_encrypted_member_is_a_named_error(tmp_path, capsys):
    path = chain_npz(tmp_path / "enc.npz", n=2)
    raw = bytearray(path.read_bytes())
    for sig, off in ((b"PK\x03\x04", 6), (b"PK\x01\x02", 8)):  # the encryption bit of every header
        i = raw.find(sig)
        while i >= 0:
            raw[i + off] |= 0x1
            i = raw.find(sig, i + 4)
    path.write_bytes(bytes(raw))
    with pytest.raises(InputError, match=r"member 'M\.npy' is encrypted"):
        load_structure(path)
    status, _, err = run(capsys, "model", "--model", path)
    assert status == 2 and "encrypted" in err


# -- values beyond the supported magnitudes ---------------------------------------------------------

DMIG = """DMIG,KAAX,0,6,1
DMIG,KAAX,101,1,,101,1,2.
DMIG,KAAX,102,1,,101,1,-1.
DMIG,KAAX,102,1,,102,1,{value}
DMIG,MAAX,0,6,1
DMIG,MAAX,101,1,,101,1,.1
DMIG,MAAX,102,1,,102,1,.25
"""


def test_dmig_value_beyond_the_float_range_names_file_line_and_value(tmp_path, capsys):
    pytest.importorskip("pyNastran")
    path = tmp_path / "big.pch"
    path.write_text(DMIG.format(value="1.0+400"))  # Nastran's exponent without E: 10^400, exact but absurd
    with pytest.raises(InvalidValueError, match=r"big\.pch, line 4: .*value '1\.0\+400' is outside the supported "
                                                r"range 1e-30 <= abs\(value\) <= 1e\+30"):
        load_structure(path, load={1: 1})
    status, _, err = run(capsys, "model", "--model", path, "--load", "1")
    assert status == 2 and "'1.0+400'" in err
    path.write_text(DMIG.format(value="1.5+0"))
    assert load_structure(path, load={1: 1}).K[1, 1].element == QQ(3, 2)


def test_uff_value_beyond_the_float_range_is_a_named_error(tmp_path):
    pytest.importorskip("pyuff")
    from antires_sym.io.uff import write_uff

    path = write_uff(tmp_path / "a.uff", [(1, 3, 1, 3, "receptance", [1.0, 2.0], [1e-3, 2e-3])])
    text = open(path).read()
    assert "   1.00000000000e-03" in text
    bad = tmp_path / "b.uff"
    bad.write_text(text.replace("   1.00000000000e-03", "  1.00000000000e+999"))  # the field's 20 columns
    with pytest.raises(InvalidValueError, match=r"b\.uff, dataset 1 \(58\), data line 1: value '1\.00000000000e\+999'"):
        load_frf(bad)


def test_npz_floats_beyond_the_supported_magnitudes_name_the_entry(tmp_path):
    n = 2
    np.savez(tmp_path / "k.npz", M=np.eye(n), K=np.array([[2e300, -1.0], [-1.0, 2.0]]), f=np.ones(n))
    with pytest.raises(InvalidValueError, match=r"k\.npz: K: entry \(1, 1\) = '2e\+300' is outside"):
        load_structure(tmp_path / "k.npz")


# -- TOML shapes -----------------------------------------------------------------------------------

CHAIN = """[[chain]]
nodes = [[1, 2], [3, 4]]
EI1 = 1
L = 1
m0 = 1
[[load]]
dof = 1
value = 1
"""


@pytest.mark.parametrize("key", ["damper", "chain", "line_load", "spring", "mass", "load"])
def test_toml_scalar_where_an_array_of_tables_belongs_names_the_key(tmp_path, key):
    path = tmp_path / "m.toml"
    body = CHAIN if key != "chain" else ""
    if key == "load":
        body = body.replace("[[load]]\ndof = 1\nvalue = 1\n", "")
    path.write_text(f"{key} = 0\n" + body)
    with pytest.raises(InputError, match=rf"'{key}' must be an array of tables \(\[\[{key}\]\] entries\), got 0"):
        load_structure(path)


def test_toml_nested_5000_deep_names_the_key(tmp_path, capsys):
    path = tmp_path / "deep.toml"
    path.write_text(CHAIN + "x = " + "[" * 5000 + "]" * 5000 + "\n")
    with pytest.raises(InputError, match=r"deep\.toml, line 9: 'x' nests arrays or tables more than 32 deep"):
        load_structure(path)
    status, _, err = run(capsys, "model", "--model", path)
    assert status == 2 and "internal error" not in err
    path.write_text('name = "[[[[ # ]]"  # [[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[\n' + CHAIN)
    assert load_structure(path).name == "[[[[ # ]]"  # brackets in strings and comments are not nesting


# -- special files and sizes -----------------------------------------------------------------------

def cli(*argv, timeout=120, env=None):
    """antires in a subprocess: a blocking open would hang it, and the timeout fails the test."""
    return subprocess.run([sys.executable, "-m", "antires_sym", *map(str, argv)], capture_output=True, text=True,
                          timeout=timeout, env=env)


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="FIFOs are POSIX")
def test_fifo_model_matrix_entry_and_mtx_member_are_refused_before_open(tmp_path):
    fifo = tmp_path / "model.toml"
    os.mkfifo(fifo)
    r = cli("model", "--model", fifo)
    assert r.returncode == 2 and "is a FIFO (named pipe), not a regular file" in r.stderr, r.stderr
    d = tmp_path / "m"
    d.mkdir()
    os.mkfifo(d / "M.mtx")
    (d / "model.toml").write_text('[matrices]\nM = "M.mtx"\nK = "M.mtx"\n[[load]]\ndof = 1\nvalue = 1\n')
    r = cli("model", "--model", d / "model.toml")
    assert r.returncode == 2 and "M.mtx is a FIFO" in r.stderr, r.stderr
    import scipy.io

    scipy.io.mmwrite(d / "K.mtx", np.eye(1))
    r = cli("model", "--model", d)  # a directory of Matrix Market files
    assert r.returncode == 2 and "M.mtx is a FIFO" in r.stderr, r.stderr


def test_dev_zero_through_a_symlink_and_a_directory_are_refused(tmp_path):
    link = tmp_path / "model.npz"
    link.symlink_to("/dev/zero")
    with pytest.raises(InputError, match=r"model\.npz \(a link to /dev/zero\) is a character device"):
        load_structure(link)
    d = tmp_path / "dir.toml"
    d.mkdir()
    with pytest.raises(InputError, match=r"dir\.toml is a directory, not a regular file"):
        load_structure(d, format="toml")  # (by its name alone, a directory is a Matrix Market model)
    (tmp_path / "m.toml").write_text('[matrices]\nM = "z.npy"\nK = "z.npy"\n')
    (tmp_path / "z.npy").symlink_to("/dev/zero")
    with pytest.raises(InputError, match=r"z\.npy \(a link to /dev/zero\) is a character device"):
        load_structure(tmp_path / "m.toml", allow_outside=True)  # a link out of the folder, allowed


def test_a_file_above_the_size_limit_is_refused_before_it_is_read(tmp_path, monkeypatch):
    path = tmp_path / "big.toml"
    with open(path, "wb") as fh:  # a sparse 3 MB file: nothing is written, nothing must be read
        fh.truncate(3_000_000)
    monkeypatch.setenv("ANTIRES_MAX_MEGABYTES", "2")
    with pytest.raises(WorkLimitError, match=r"big\.toml is 3 MB, above the limit of 2 MB \(--max-megabytes"):
        load_structure(path)
    monkeypatch.delenv("ANTIRES_MAX_MEGABYTES")
    with pytest.raises(InputError, match="not valid TOML"):  # within the default limit: read, and parsed
        load_structure(path)


def test_two_appendants_of_one_name_give_distinct_labels_to_the_coupled_structure():
    """With labels checked, two equal absorbers on one DOF (`attach --frequencies`) must still couple."""
    from antires_sym.methods.appendant import absorber, assemble_coupled
    from antires_sym.models.chain import beam_chain

    s = beam_chain(2)
    S = assemble_coupled(s, [absorber(3, 100, 1), absorber(3, 200, 2)])
    assert S.N == s.N + 2 and len(set(S.labels)) == S.N
    assert S.labels[-2:] == ("absorber on DOF 3 #1: absorber mass w", "absorber on DOF 3 #2: absorber mass w")

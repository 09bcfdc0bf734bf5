"""Fuzz suite: random TOML documents, random .npz contents and random command lines into `antires`.

The property, for every input: ``main`` returns 0, 1 or 2; a failure is a named error (one line
``antires: error: ...`` / ``antires: no solution: ...``, or argparse's usage line), never a
traceback or an internal error; with --json standard output is one JSON object (with ``error`` on a
failure); and the work stays bounded: at most :data:`CPU_SECONDS` of CPU time and
:data:`MEGABYTES` of new address space per input.

The bounds are enforced, not only measured (:func:`guarded`): the address space is limited with
``RLIMIT_AS`` to the current size plus :data:`MEGABYTES` (an allocation beyond it is a
``MemoryError``, which ``main`` would report as an internal error: a failure here), a SIGALRM
timer interrupts Python code after :data:`WALL_SECONDS`, and ``faulthandler`` ends the whole
worker after four times that if C code (flint, LAPACK) never returns, which fails the test too.

Sizes of legitimate work are kept small on purpose (sweep points, --dps, beam elements): a
valid request for a long computation is not a fault.  Beyond-the-limit sizes (10^6 points,
--dps 10^5, 500 beam elements) are drawn, and must be refused at once.

Budget: about a minute for the whole file under the ``ci`` profile on two cores (derandomized,
so CI runs are reproducible); ``ANTIRES_HYPOTHESIS_PROFILE=thorough`` runs about 8 times more.
With ``ANTIRES_FUZZ_LOG=FILE`` every input's category and outcome is appended to FILE as one
JSON line (``python tests/test_fuzz.py FILE`` prints the table of tests/README.md from it).
"""

import contextlib
import io
import json
import os
import re
import signal
import sys
import time

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from antires_sym.cli import main

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from strategies import PROFILE  # noqa: E402

CPU_SECONDS = 10.0
"""Most CPU time one input may take (a few seconds of work, with room for a loaded CI machine)."""

WALL_SECONDS = 60.0
"""Wall time after which the SIGALRM guard interrupts Python code (the machine is shared)."""

MEGABYTES = 600
"""Most new address space one input may take (a few hundred MB)."""

pytestmark = pytest.mark.skipif(not hasattr(signal, "setitimer"), reason="POSIX timers needed")


def _settings(n_ci):
    scale = PROFILE.max_examples / 120
    return settings(PROFILE, max_examples=max(1, int(n_ci * scale)), deadline=None,
                    suppress_health_check=list(HealthCheck))


class Overrun(BaseException):
    """Raised by the guard's timer: not an Exception, so that ``main`` cannot swallow it."""


def _address_space():
    with open("/proc/self/statm") as fh:
        return int(fh.read().split()[0]) * os.sysconf("SC_PAGE_SIZE")


@contextlib.contextmanager
def _limits(seconds, megabytes):
    import faulthandler
    import resource

    soft, hard = resource.getrlimit(resource.RLIMIT_AS)
    cap = _address_space() + megabytes * 2**20
    resource.setrlimit(resource.RLIMIT_AS, (cap if hard == resource.RLIM_INFINITY else min(cap, hard), hard))

    def alarm(signum, frame):
        raise Overrun(f"more than {seconds} s of wall time")

    old = signal.signal(signal.SIGALRM, alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    faulthandler.dump_traceback_later(4 * seconds, exit=True)  # a hang inside C code: end the worker
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)
        faulthandler.cancel_dump_traceback_later()
        resource.setrlimit(resource.RLIMIT_AS, (soft, hard))


_LAST = []


def guarded(argv):
    """Run ``main(argv)`` under the limits; (status, stdout, stderr, cpu seconds).

    The exception type behind a failure is kept in ``_LAST`` (for the table).
    """
    import antires_sym.cli as cli

    failure = cli._failure

    def seen(exc):
        _LAST.append(type(exc).__name__)
        return failure(exc)

    _LAST.clear()
    out, err = io.StringIO(), io.StringIO()
    cpu = time.process_time()
    cli._failure = seen
    try:
        with _limits(WALL_SECONDS, MEGABYTES), contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            status = main([str(a) for a in argv])
    finally:
        cli._failure = failure
    return status, out.getvalue(), err.getvalue(), time.process_time() - cpu


_NAMED = re.compile(r"^antires( [a-z]+)?: (error|no solution): \S", re.M)


def check(category, argv):
    """The fuzz property for one command line; logs the outcome when ANTIRES_FUZZ_LOG is set."""
    status, out, err, cpu = guarded(argv)
    kind = None
    if "--json" in argv and out.strip():
        try:
            obj = json.loads(out)
        except ValueError:
            pytest.fail(f"--json output is not one JSON object: {argv}\n{out[:500]}")
        if status not in (0, 1) or "error" in obj:  # verify's "not verified" (1) is a result, no error
            assert isinstance(obj.get("error"), dict) and obj["error"]["exit"] == status, (argv, out[:500])
            kind = obj["error"]["type"]
    _log(category, argv, status, err, kind, cpu)
    assert "Traceback" not in err, (argv, err)
    assert "internal error" not in err, (argv, err)
    assert status in (0, 1, 2), (argv, status, err)
    if status == 2 or (status == 1 and "no solution" in err):
        assert _NAMED.search(err), (argv, err)
    assert cpu < CPU_SECONDS, (argv, cpu)
    return status, out, err


def _log(category, argv, status, err, kind, cpu):
    path = os.environ.get("ANTIRES_FUZZ_LOG")
    if not path:
        return
    m = re.search(r"antires(?: [a-z]+)?: (?:error|no solution): (.*)", err)
    if kind is None:
        kind = _LAST[-1] if _LAST else "UsageError" if re.search(r"^antires( [a-z]+)?: error:", err, re.M) \
            else "none"
    line = json.dumps({"category": category, "status": status, "kind": kind, "cpu": round(cpu, 3),
                       "message": m.group(1)[:160] if m else "", "argv": [str(a) for a in argv][:40]})
    fd = os.open(path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
    try:
        os.write(fd, (line + "\n").encode())
    finally:
        os.close(fd)


# -- values: a mix of good and hostile numbers, as text ---------------------------------------------

GOOD_NUMBERS = ["1", "2", "0.5", "1.5e6", "3e7", "0.296", "4", "60", "1/3", "16"]
BAD_NUMBERS = ["0", "-1", "-3e7", "1e400", "1e-400", "1e100000000", "1e-31", "nan", "inf", "-inf", "",
               "abc", "1/0", "0x10", "1e", ".", "1" * 5000, "9" * 25000, "1e20001", "--", "1,2", "1:2"]
numbers = st.one_of(st.sampled_from(GOOD_NUMBERS), st.sampled_from(BAD_NUMBERS),
                    st.integers(-10**6, 10**6).map(str),
                    st.floats(allow_nan=True, allow_infinity=True).map(repr),
                    st.fractions(max_denominator=10**6).map(str))


# -- random TOML documents -------------------------------------------------------------------------

def _toml_value(v):
    """TOML text of a value: int, str (quoted), raw token (a number's text), list, dict (inline)."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, tuple) and v and v[0] == "raw":
        return v[1]
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{json.dumps(str(k))} = {_toml_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(v)


def toml_text(doc):
    lines = []
    for key, value in doc.items():
        if isinstance(value, list) and value and all(isinstance(x, dict) for x in value) and key != "dofs":
            for table in value:
                lines.append(f"[[{key}]]")
                lines += [f"{json.dumps(str(k))} = {_toml_value(x)}" for k, x in table.items()]
        elif isinstance(value, dict) and key == "matrices":
            lines.append("[matrices]")
            lines += [f"{json.dumps(str(k))} = {_toml_value(x)}" for k, x in value.items()]
        else:
            lines.insert(0, f"{json.dumps(str(key))} = {_toml_value(value)}")
    return "\n".join(lines) + "\n"


_TOML_NUMBER = re.compile(r"[+-]?(inf|nan)|[+-]?(0|[1-9][0-9]*)(\.[0-9]+)?([eE][+-]?[0-9]+)?")
toml_numbers = st.one_of(numbers.map(lambda t: ("raw", t) if _TOML_NUMBER.fullmatch(t) else t),  # else a string
                         st.integers(-10**30, 10**30), st.integers(1, 10))
dof_numbers = st.one_of(st.integers(0, 8), st.integers(-3, 10**12), st.sampled_from([("raw", "1.5"), "2", True]))


def _valid_toml(draw):
    """A working model: a cantilever chain of 1..4 elements with a tip load (and maybe springs, masses)."""
    n = draw(st.integers(1, 4))
    doc = {"chain": [{"nodes": [[0, 0]] + [[2 * i + 1, 2 * i + 2] for i in range(n)],
                      "EI1": draw(st.sampled_from([("raw", "1.5e6"), 20000, ("raw", "0.5")])),
                      "L": draw(st.sampled_from([4, ("raw", "2.5"), "1/3"])),
                      "m0": draw(st.sampled_from([1, ("raw", "0.296"), 16]))}],
           "load": [{"dof": 2 * n - 1, "value": 1}]}
    if draw(st.booleans()):
        doc["spring"] = [{"dofs": [2 * n - 1], "k": ("raw", "1e4")}]
    if draw(st.booleans()):
        doc["mass"] = [{"dof": 1, "m": ("raw", "0.5")}]
    return doc, 2 * n


_DEFECTS = ("value", "value", "value", "drop", "junk key", "dofs", "node", "table", "matrices")


def _defect(draw, doc, N):
    """One random defect in a document: a hostile value, a missing or unknown key, bad DOF, a bad table."""
    kind = draw(st.sampled_from(_DEFECTS))
    tables = [(k, t) for k, v in doc.items() if isinstance(v, list) for t in v if isinstance(t, dict)]
    if kind in ("value", "drop", "junk key") and tables:
        _, t = draw(st.sampled_from(tables))
        key = draw(st.sampled_from(sorted(t)))
        if kind == "value":
            t[key] = draw(st.one_of(toml_numbers, dof_numbers, st.lists(toml_numbers, max_size=3),
                                    st.sampled_from(["lumped", "nope", ("raw", "true"), {"a": 1}])))
        elif kind == "drop":
            del t[key]
        else:
            t[draw(st.sampled_from(["typo", "EI", "dof", "k", "value", "mass_model", "first_element"]))] = \
                draw(toml_numbers)
    elif kind == "dofs":
        doc["dofs"] = draw(st.one_of(st.integers(-1, 2 * N + 2), st.just(10**11), toml_numbers))
    elif kind == "node":
        nodes = doc["chain"][0].get("nodes") if "chain" in doc else None
        if isinstance(nodes, list) and nodes:  # (a previous defect may have replaced the list)
            i = draw(st.integers(0, len(nodes) - 1))
            nodes[i] = draw(st.one_of(st.lists(dof_numbers, min_size=1, max_size=3), st.just(nodes[i - 1])))
    elif kind == "table":
        kind2 = draw(st.sampled_from(["spring", "mass", "damper", "load", "line_load", "unknown"]))
        t = {"spring": {"dofs": draw(st.lists(dof_numbers, max_size=3)), "k": draw(toml_numbers)},
             "mass": {"dof": draw(dof_numbers), "m": draw(toml_numbers)},
             "damper": {"dofs": draw(st.lists(dof_numbers, max_size=3)), "c": draw(toml_numbers)},
             "load": {"dof": draw(dof_numbers), "value": draw(toml_numbers)},
             "line_load": {"elements": draw(st.lists(st.integers(-1, 5), max_size=3)), "q": draw(toml_numbers)},
             "unknown": {"x": 1}}[kind2]
        doc.setdefault(kind2, []).append(t)
    else:
        doc["matrices"] = {k: draw(st.sampled_from(["M.mtx", "../M.mtx", "/etc/passwd", "K.npy", "x.txt",
                                                    "missing.mtx"])) for k in ("M", "K")}


@st.composite
def toml_documents(draw):
    """A working model with 0..3 defects, then maybe a broken text (truncated, a character changed)."""
    doc, N = _valid_toml(draw)
    for _ in range(draw(st.integers(0, 3))):
        _defect(draw, doc, N)
    text = toml_text(doc)
    mutation = draw(st.integers(0, 19))
    if mutation == 0:  # truncated
        text = text[: len(text) * draw(st.integers(1, 99)) // 100]
    elif mutation == 1:  # a random character replaced
        i = draw(st.integers(0, max(0, len(text) - 1)))
        text = text[:i] + draw(st.sampled_from(["=", "[", "\x00", "é", "\"", "\n", "1e999"])) + text[i + 1:]
    return text


def _model_commands(path, draw):
    return draw(st.sampled_from([
        ["alpha", "--model", path, "--elements", "1", "--dof", "1", "--dps", "8"],
        ["alpha", "--model", path, "--elements", "1", "2", "--dof", "3", "--dps", "8", "--json"],
        ["attach", "--model", path, "--point-mass", "1:0.5", "--dps", "8"],
        ["model", "--model", path, "--dps", "6", "--json"],
    ]))


@_settings(90)
@given(data=st.data())
def test_fuzz_toml_documents(tmp_path_factory, data):
    d = tmp_path_factory.mktemp("toml")
    path = d / "model.toml"
    path.write_text(data.draw(toml_documents(), label="toml"), encoding="utf-8")
    check("TOML document", _model_commands(path, data.draw))


# -- random .npz contents --------------------------------------------------------------------------

@st.composite
def arrays(draw, n):
    import numpy as np

    kind = draw(st.integers(0, 11))
    shape = draw(st.one_of(st.just((n, n)), st.just((n,)), st.tuples(st.integers(0, 4), st.integers(0, 4)),
                           st.just(()), st.just((n, n, 1))))
    if kind == 0:  # a healthy SPD matrix (or vector)
        A = np.eye(n) * draw(st.sampled_from([1.0, 2.0, 1e3]))
        return A if len(shape) == 2 else np.ones(n)
    if kind == 1:
        return np.full(shape, draw(st.sampled_from([np.nan, np.inf, -np.inf, 1e308, 5e-324, -1.0, 0.0])))
    if kind == 2:
        return np.zeros(shape, dtype=draw(st.sampled_from(["float32", "int64", "uint8", "bool", "complex128",
                                                            "float16"]))) + 1
    if kind == 3:
        return np.array(["a", "b"][: max(1, n)], dtype=str)
    if kind == 4:
        return np.array([object(), 1], dtype=object)
    if kind == 5:  # symmetric random
        vals = draw(st.lists(st.floats(-1e6, 1e6, allow_nan=False), min_size=n * n, max_size=n * n))
        A = np.array(vals).reshape(n, n)
        return A + A.T
    if kind == 6:
        return np.array(draw(st.lists(st.floats(allow_nan=True, allow_infinity=True), max_size=9)))
    if kind == 7:  # indefinite but symmetric: a physical check must catch it
        return np.array([[1.0, 2.0], [2.0, 1.0]]) if n == 2 else -np.eye(n)
    if kind == 8:
        return np.array(draw(st.integers(-2**63, 2**63 - 1)))
    return np.eye(n) + draw(st.floats(0, 1)) * np.ones((n, n))


@st.composite
def npz_files(draw, directory):
    """A working matrix model (SPD M, K of N = 1..4, a load, D_1) with 0..3 defects (an array replaced by
    a hostile one, a key dropped or added), saved, then maybe truncated, a byte flipped, or replaced."""
    import numpy as np

    n = draw(st.integers(1, 4))
    content = {"M": np.diag(np.arange(1.0, n + 1)), "K": 4 * np.eye(n) - np.eye(n, k=1) - np.eye(n, k=-1),
               "f": np.eye(n)[0], "D_1": np.eye(n)}
    for _ in range(draw(st.integers(0, 3))):
        kind = draw(st.integers(0, 3))
        keys = sorted(content)
        if kind <= 1 and keys:
            content[draw(st.sampled_from(keys))] = draw(arrays(n))
        elif kind == 2 and keys:
            del content[draw(st.sampled_from(keys))]
        else:
            content[draw(st.sampled_from(["C", "labels", "N", "K_row", "K_col", "K_data", "D_2", "D_x",
                                          "junk"]))] = draw(arrays(n))
    path = directory / "model.npz"
    np.savez(path, **content)  # object arrays are pickled: the reader must refuse them, not load them
    raw = path.read_bytes()
    mutation = draw(st.integers(0, 11))
    if mutation == 0:  # truncated somewhere (not only at the ends, where hypothesis likes to look)
        raw = raw[: len(raw) * draw(st.integers(1, 99)) // 100]
    elif mutation == 1 and raw:
        i = draw(st.integers(0, len(raw) - 1))
        raw = raw[:i] + bytes([raw[i] ^ draw(st.integers(1, 255))]) + raw[i + 1:]
    elif mutation == 2:
        raw = draw(st.sampled_from([b"", b"hello", b"PK\x03\x04", b"\x93NUMPY"]))
    path.write_bytes(raw)
    return path


@_settings(90)
@given(data=st.data())
def test_fuzz_npz_contents(tmp_path_factory, data):
    path = data.draw(npz_files(tmp_path_factory.mktemp("npz")), label="npz")
    check(".npz contents", data.draw(st.sampled_from([
        ["alpha", "--model", path, "--elements", "1", "--dof", "1", "--dps", "8"],
        ["alpha", "--model", path, "--elements", "1", "--dof", "1", "--dps", "8", "--json", "--digits", "6"],
        ["model", "--model", path, "--dps", "6"],
    ])))


# -- hostile files: labels, duplicated archive members, special files, overflowing values --

def _ambiguous(labels):
    """The reference rule: a label twice (without blanks), or one reading as another DOF's number."""
    texts = [lab.strip() for lab in labels]
    if len(set(texts)) < len(texts):
        return True
    for k, t in enumerate(texts, 1):
        try:
            n = int(t)
        except ValueError:
            continue
        if n != k and 1 <= n <= len(texts):
            return True
    return False


LABEL_TOKENS = ["1", "2", "3", "4", " 2", "03", "+1", "0", "-1", "99", "tip", "root", "1001:3", "", "a", "tip "]


@st.composite
def label_files(draw, directory):
    """A 3..4-DOF .npz model whose labels are drawn from digits, duplicates and names; (path, ambiguous)."""
    import numpy as np

    n = draw(st.integers(3, 4))
    labels = draw(st.one_of(st.permutations([str(k) for k in range(1, n + 1)]),
                            st.lists(st.sampled_from(LABEL_TOKENS), min_size=n, max_size=n)))
    K = 4 * np.eye(n) - np.eye(n, k=1) - np.eye(n, k=-1)
    path = directory / "labels.npz"
    np.savez(path, M=np.eye(n), K=K, f=np.eye(n)[0], D_1=np.eye(n), labels=np.array(labels))
    return path, _ambiguous(labels)


@st.composite
def duplicated_archives(draw, directory):
    """An .npz (a zip) in which one member name appears twice, the second copy different."""
    import io
    import warnings
    import zipfile

    import numpy as np

    def npy(a):
        buf = io.BytesIO()
        np.save(buf, a)
        return buf.getvalue()

    n = 2
    members = {"M": np.eye(n), "K": 2 * np.eye(n), "f": np.ones(n), "D_1": np.eye(n)}
    twice = draw(st.sampled_from(sorted(members)))
    path = directory / "dup.npz"
    with zipfile.ZipFile(path, "w") as zf, warnings.catch_warnings():
        warnings.simplefilter("ignore")  # zipfile warns of the duplicate name: that is the point
        for key, a in members.items():
            zf.writestr(f"{key}.npy", npy(a))
        zf.writestr(f"{twice}.npy", npy(draw(st.sampled_from([5.0, -1.0, 0.0])) * members[twice]))
    return path


SPECIAL_NAMES = ["model.toml", "model.npz", "model.pch", "model.op4", "job_STIF1.mtx"]


@st.composite
def special_files(draw, directory):
    """A FIFO, a link to /dev/zero or /dev/urandom, or a directory, met as the model, as a [matrices]
    entry (with --allow-outside) or as a member of a Matrix Market directory; returns the command line."""
    where = draw(st.sampled_from(["model", "matrices", "mtx member"]))
    kind = draw(st.sampled_from(["fifo", "dev zero", "dev urandom", "directory"]))

    def make(path):
        if kind == "fifo":
            os.mkfifo(path)
        elif kind == "directory":
            os.mkdir(path)
        else:
            os.symlink("/dev/zero" if kind == "dev zero" else "/dev/urandom", path)
        return path

    if where == "model":
        name = draw(st.sampled_from(SPECIAL_NAMES))
        if name == "job_STIF1.mtx":  # the pair's other half is a regular file
            (directory / "job_MASS1.mtx").write_text("1,1,1,1,1.0\n")
        path = make(directory / name)
        fmt = ["--format", "toml"] if kind == "directory" and name.endswith(".toml") else []
        return ["model", "--model", path, "--load", "1", "--dps", "6"] + fmt
    if where == "matrices":
        ext = draw(st.sampled_from([".mtx", ".npy"]))
        make(directory / f"M{ext}")
        (directory / "m.toml").write_text(f'[matrices]\nM = "M{ext}"\nK = "M{ext}"\n[[load]]\ndof = 1\nvalue = 1\n')
        return ["model", "--model", directory / "m.toml", "--allow-outside", "--dps", "6"]
    d = directory / "mtx"
    d.mkdir()
    (d / "K.mtx").write_text("%%MatrixMarket matrix array real general\n1 1\n2.0\n")
    make(d / draw(st.sampled_from(["M.mtx", "f.mtx", "D_1.mtx"])))
    if not (d / "M.mtx").exists() and not (d / "M.mtx").is_symlink():
        (d / "M.mtx").write_text("%%MatrixMarket matrix array real general\n1 1\n1.0\n")
    return ["model", "--model", d, "--load", "1", "--dps", "6"]


OVERFLOWING = ["1.0+400", "1.0-400", "-2.5D+999", "1e31", "1e-31", "9.99999+30", "1.0+30", "1.0E+308", "1.0+4000"]


def _in_range(text):
    from antires_sym.io.nastran import nastran_number

    try:
        nastran_number(text)
    except Exception:
        return False
    return True


@st.composite
def overflowing_files(draw, directory):
    """A model holding one value beyond (or at) the supported magnitudes: DMIG, UFF, TOML or .npz.
    Returns (command line, value within the supported range)."""
    import numpy as np

    fmt = draw(st.sampled_from(["dmig", "uff", "toml", "npz"]))
    value = draw(st.sampled_from(OVERFLOWING))
    if fmt == "dmig":
        path = directory / "big.pch"
        path.write_text("DMIG,KAAX,0,6,1\nDMIG,KAAX,101,1,,101,1,2.\nDMIG,KAAX,102,1,,101,1,-1.\n"
                        f"DMIG,KAAX,102,1,,102,1,{value}\nDMIG,MAAX,0,6,1\nDMIG,MAAX,101,1,,101,1,.1\n"
                        "DMIG,MAAX,102,1,,102,1,.25\n")
        return ["model", "--model", path, "--load", "1", "--dps", "6"], _in_range(value)
    if fmt == "toml":
        # as TOML writes it: Nastran's exponent without a letter, or its D, as e
        text = value.replace("D", "e") if re.search("[DE]", value) else re.sub(r"(?<=[0-9.])([+-])", r"e\1", value)
        key = draw(st.sampled_from(["EI1", "L", "m0"]))
        values = {"EI1": "1", "L": "1", "m0": "1", key: text}
        path = directory / "big.toml"
        path.write_text("[[chain]]\nnodes = [[0, 0], [1, 2]]\n" + "".join(f"{k} = {v}\n" for k, v in values.items())
                        + "[[load]]\ndof = 1\nvalue = 1\n")
        return ["model", "--model", path, "--dps", "6"], None  # (L = 1e-31 and such are fine to refuse too)
    if fmt == "npz":
        x = draw(st.sampled_from([1e300, -1e300, 5e-324, 1e-40, 1e31, 1e30, 1.7976931348623157e308]))
        K = np.array([[2.0, -1.0], [-1.0, 2.0]])
        K[0, 0] = x if x > 0 else K[0, 0]
        np.savez(directory / "big.npz", M=np.eye(2), K=K, f=np.array([1.0, 0.0]) * (x if x < 0 else 1))
        return ["model", "--model", directory / "big.npz", "--dps", "6"], None
    pytest.importorskip("pyuff")
    from antires_sym.io.uff import write_uff

    path = write_uff(directory / "big.uff", [(1, 3, 1, 3, "receptance", [1.0, 2.0], [1e-3, 2e-3])])
    exp = draw(st.sampled_from(["+999", "+308", "+31", "-999", "-03"]))
    with open(path) as fh:
        text = fh.read().replace("   1.00000000000e-03", f"{'1.00000000000e' + exp:>20}")  # 20 columns
    with open(path, "w") as fh:
        fh.write(text)
    return ["attach", "--frf", path, "--load", "1:3", "--omega", "6.283185307179586", "--interpolate", "nearest",
            "--point-mass", "1:3:1", "--dps", "6"], None


@_settings(48)
@given(data=st.data())
def test_fuzz_hostile_files(tmp_path_factory, data):
    """Labels, duplicated archive members, special files and overflowing values: a named error (or a right
    answer) at once; an ambiguous label is always refused, naming the label."""
    d = tmp_path_factory.mktemp("hostile")
    what = data.draw(st.sampled_from(["labels", "duplicated member", "special file", "overflowing value",
                                      "overflowing value"]))  # four formats: drawn twice as often
    if what == "labels":
        path, ambiguous = data.draw(label_files(d), label="labels")
        dof = data.draw(st.sampled_from(["1", "2", "3", "tip", "03"]))
        status, _, err = check("labels", ["alpha", "--model", path, "--elements", "1", "--dof", dof, "--dps", "6"])
        if ambiguous:
            assert status == 2 and "label" in err, err
    elif what == "duplicated member":
        path = data.draw(duplicated_archives(d), label="archive")
        status, _, err = check("duplicated archive member", ["model", "--model", path, "--dps", "6"])
        assert status == 2 and "two members named" in err, err
    elif what == "special file":
        if not hasattr(os, "mkfifo"):
            return
        argv = data.draw(special_files(d), label="special")
        status, _, err = check("special file", argv)
        assert status == 2 and ("not a regular file" in err or "Matrix Market" in err), err
    else:
        argv, ok = data.draw(overflowing_files(d), label="overflow")
        status, _, err = check("overflowing value", argv)
        if ok is False:
            assert status == 2 and "outside the supported range" in err, err


# -- random command lines --------------------------------------------------------------------------

SMALL_INTS = ["1", "2", "12", "19", "31", "33", "35", "44", "45", "0", "-1", "99", "100000000000", "x", ""]
DOFS = st.sampled_from(SMALL_INTS + ["1001:3", "31.5", "-31"])


@st.composite
def option_values(draw, option):
    if option in ("--elements", "--dofs"):
        return draw(st.lists(st.sampled_from(SMALL_INTS), min_size=0, max_size=3))
    if option in ("--dof", "--input"):
        return [draw(DOFS)]
    if option == "--dps":
        return [draw(st.sampled_from(["1", "5", "15", "40", "0", "-3", "1001", "100000", "x"]))]
    if option in ("--points",):
        return [draw(st.sampled_from(["2", "3", "1", "0", "1000001", "x"]))]
    if option == "--n-elements":
        return [draw(st.sampled_from(["1", "2", "4", "0", "100000", "-1"]))]
    if option in ("--omega-range", "--rotor-speed-range", "--range"):  # LO:HI, or the old two values
        lo, hi = draw(numbers), draw(numbers)
        return draw(st.sampled_from([[f"{lo}:{hi}"], [lo, hi], [f"{lo}:"], [lo]]))
    if option == "--beam":
        return [draw(st.sampled_from(["29,30:37,38", "29,30:29,30", "1,2:3", "x", "29,30:37,38:1", "0,0:37,38",
                                      "23,24:43,44"]))]
    if option in ("--absorber",):
        return [f"{draw(DOFS)}:{draw(numbers)}:{draw(numbers)}"]
    if option in ("--spring", "--point-mass"):
        return [f"{draw(DOFS)}:{draw(numbers)}"]
    if option == "--poly":
        return ["--poly=" + ",".join(draw(st.lists(numbers, min_size=0, max_size=4)))]
    if option == "--plot":  # relative: the test runs in a scratch folder holding a_file; none may be written
        return [draw(st.sampled_from(["no/such/dir/x.png", "x.unknownext", "a_file/x.png", "sub/", ""]))]
    if option == "--property":
        return [draw(st.sampled_from(["stiffness", "mass", "density"]))]
    if option == "--out":  # only folders that must be refused (a valid one would be created)
        return [draw(st.sampled_from(["a_file", "a_file/x", ""]))]
    if option == "--max-size":
        return [draw(st.sampled_from(["1", "2", "0", "-1", "100", "x"]))]
    if option == "--top":
        return [draw(st.sampled_from(["1", "3", "0", "-1", "x"]))]
    if option == "--elements-from":
        return [draw(st.sampled_from(["11-12", "12-12", "12-11", "1-99", "x", "0-3"]))]
    if option == "--omega" and draw(st.booleans()):
        return draw(st.lists(numbers, min_size=1, max_size=2))
    if option == "--model":
        return [draw(st.sampled_from(["no_such_model.toml", "a_file", "/", "x.npz", "a_file/m.toml"]))]
    if option == "--group":
        return [draw(st.sampled_from(["12", "19", "12,19", "12:mass", "12,12", "0", "99", "x", "12:density", ""]))]
    if option == "--target":
        return [draw(st.one_of(DOFS, numbers.map(lambda w: f"31@{w}"), st.sampled_from(["31@", "@60", "x@y"])))]
    if option == "--locus":
        return [f"{draw(numbers)}:{draw(numbers)}"]
    if option == "--cost":
        return [draw(st.sampled_from(["mass", "1,2", "1", "-1,1", "nan,1", "x"]))]
    if option == "--beam-elements":
        return [draw(st.sampled_from(["1", "4", "0", "101", "100000", "x"]))]
    if option == "--mass-model":
        return [draw(st.sampled_from(["consistent", "lumped", "bogus", ""]))]
    if option in ("--json", "--damping", "--frequencies", "--debug", "--markdown", "--allow-outside"):
        return []
    return [draw(numbers)]


COMMAND_OPTIONS = {
    "alpha": ["--elements", "--dof", "--property", "--omega", "--rotor-speed", "--dps", "--json", "--damping",
              "--plot", "--model", "--digits", "--max-megabytes", "--allow-outside"],
    "beta": ["--beam", "--EI", "--mass", "--dof", "--n-elements", "--omega", "--dps", "--json", "--absorber",
             "--point-mass", "--spring"],
    "attach": ["--beam", "--EI", "--mass", "--absorber", "--spring", "--point-mass", "--dofs", "--frequencies",
               "--omega", "--dps", "--json"],
    "verify": ["--poly", "--root", "--tol", "--elements", "--dof", "--dps", "--json", "--omega"],
    "sweep": ["--elements", "--dof", "--omega-range", "--rotor-speed-range", "--points", "--dps", "--json",
              "--harmonic", "--plot"],
    "zeros": ["--dof", "--input", "--range", "--dps", "--json", "--elements", "--alpha", "--rotor-speed", "--model"],
    "model": ["--dps", "--range", "--json", "--rotor-speed", "--model"],
    "search": ["--dof", "--max-size", "--omega", "--points", "--rotor-speed-range", "--top", "--dps", "--json",
               "--out", "--property", "--elements-from", "--rotor-speed", "--harmonic", "--beam-elements",
               "--mass-model"],
    "solve": ["--group", "--target", "--cost", "--band", "--locus", "--max-solutions", "--omega", "--dps",
              "--json", "--plot", "--absorber", "--point-mass", "--spring", "--model", "--rotor-speed"],
    "paper": ["--dps", "--json", "--markdown", "--plots"],
}
# paper runs only with an argument it must refuse before its work (it takes ~10 s when valid)
PAPER_BAD = [["--dps", "0"], ["--json", "--markdown"], ["--plots", "a_file/x"], ["--plots", "a_file"],
             ["--dps", "100000"], ["--bogus"]]


TEMPLATES = {
    "alpha": [["--elements", "12", "19"], ["--dof", "31"]],
    "beta": [["--beam", "29,30:37,38"], ["--EI", "3e7"], ["--mass", "1"], ["--dof", "33"]],
    "attach": [["--absorber", "33:1e5:10"]],
    "verify": [["--poly=-2,0,1"], ["--root", "1.414"]],
    "sweep": [["--elements", "12", "19"], ["--dof", "31"], ["--omega-range", "59", "61"], ["--points", "2"]],
    "zeros": [["--dof", "31"], ["--range", "50", "70"]],
    "model": [["--range", "20", "40"]],
    "search": [["--dof", "31"], ["--elements-from", "11-12"], ["--no-progress"]],
    "solve": [["--group", "12"], ["--target", "31"]],
}


@st.composite
def command_lines(draw):
    """A working command line of one command, then 0..3 mutations: a value replaced, an option dropped,
    an option added (good or hostile values); or a command that does not exist."""
    cmd = draw(st.sampled_from(sorted(COMMAND_OPTIONS) + ["bogus"]))
    if cmd == "paper":
        return ["paper"] + draw(st.sampled_from(PAPER_BAD))
    if cmd == "bogus":
        return [draw(st.sampled_from(["bogus", "", "-x", "--json", "ALPHA"]))]
    opts = [list(o) for o in TEMPLATES[cmd]]
    for _ in range(draw(st.integers(0, 3))):
        what = draw(st.integers(0, 2))
        if what == 0 and opts:  # replace a value
            i = draw(st.integers(0, len(opts) - 1))
            name = opts[i][0].split("=")[0]
            values = draw(option_values(name))
            opts[i] = values if name == "--poly" else [name] + values
        elif what == 1 and opts:  # drop an option
            del opts[draw(st.integers(0, len(opts) - 1))]
        else:  # add one
            name = draw(st.sampled_from(COMMAND_OPTIONS[cmd] + ["--bogus"]))
            values = draw(option_values(name))
            opts.append(values if name == "--poly" else [name] + values)
    argv = [cmd] + [x for o in opts for x in o]
    if cmd == "search":
        if "--elements-from" not in argv:
            argv += ["--elements-from", "11-12"]  # every element, in subsets, is a long (valid) search
        argv += ["--workers", "0"]  # serial: Dask's worker processes would not start under RLIMIT_AS
    if "--dps" not in argv:
        argv += ["--dps", "8"]  # valid work kept small
    return argv


@_settings(70)
@given(argv=command_lines())
def test_fuzz_command_lines(argv, tmp_path_factory):
    d = tmp_path_factory.mktemp("cli")
    (d / "a_file").write_text("not a folder, not a model\n")
    cwd = os.getcwd()
    os.chdir(d)  # relative paths stay in a scratch folder
    try:
        check("command line", argv)
    finally:
        os.chdir(cwd)
    written = sorted(p.name for p in d.rglob("*") if p.name != "a_file")
    assert not written, (argv, written)  # every output path of these command lines is refused


def test_guard_catches_a_hang_and_a_blow_up(monkeypatch):
    """The harness itself: a slow command is interrupted, a large allocation fails (so the property can fail)."""
    from antires_sym.cli import alpha

    def slow(args):
        while True:
            time.sleep(0.01)

    monkeypatch.setattr(alpha, "run", slow)
    monkeypatch.setattr(sys.modules[__name__], "WALL_SECONDS", 1.0)
    t = time.monotonic()
    with pytest.raises(Overrun):
        guarded(["alpha", "--elements", "12", "--dof", "31"])
    assert time.monotonic() - t < 10

    def greedy(args):
        return len(bytearray(4 * MEGABYTES * 2**20))

    monkeypatch.setattr(alpha, "run", greedy)
    status, _, err, _ = guarded(["alpha", "--elements", "12", "--dof", "31"])
    assert status == 3 and "MemoryError" in err  # the property (status in 0, 1, 2) would fail on it


def _table(path):
    """The tests/README.md table from an ANTIRES_FUZZ_LOG file."""
    from collections import Counter

    rows = [json.loads(line) for line in open(path, encoding="utf-8")]
    by = Counter((r["category"], r["status"], r["kind"]) for r in rows)
    cats = Counter(r["category"] for r in rows)
    print(f"{len(rows)} inputs; slowest {max(r['cpu'] for r in rows):.2f} s CPU\n")
    print("| inputs | exit | outcome | count |\n|---|---|---|---|")
    for (cat, status, kind), n in sorted(by.items(), key=lambda kv: (kv[0][0], kv[0][1], -kv[1])):
        print(f"| {cat} ({cats[cat]}) | {status} | {kind} | {n} |")

    def shape(msg):  # the kind of message: file names, numbers and quoted values replaced
        msg = re.sub(r"\S*/\S+", "FILE", msg)
        msg = re.sub(r"'[^']*'|\"[^\"]*\"", "'...'", msg)
        return re.sub(r"\b\d[\d.e+-]*\b", "N", msg)[:90]

    print("\n| inputs | most frequent messages (count) |\n|---|---|")
    for cat in sorted(cats):
        top = Counter(shape(r["message"]) for r in rows if r["category"] == cat and r["message"]).most_common(8)
        print(f"| {cat} | " + "; ".join(f"{m.rstrip()} ({n})" for m, n in top) + " |")


if __name__ == "__main__":
    _table(sys.argv[1])

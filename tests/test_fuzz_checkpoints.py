"""Fuzz of what the package reads back and writes over: damaged checkpoints and special output targets.

Issue 19 item 5.  Two generators:

- **checkpoint damage**: a complete ``search --out`` directory (4 batch files, a manifest, the result
  files), then 1-3 damages, each to a batch file or the manifest: truncation at any offset, a flipped
  bit anywhere, random bytes, an empty file, rows with a key renamed (the checksum made to match, or
  not), another batch's content, a directory or a FIFO in its place, a file deleted; the manifest
  replaced by JSON of every shape (``[]``, numbers, strings, objects with members dropped, retyped or
  added).  Property of ``--resume``: a damaged manifest, or a batch path that cannot be replaced, is an
  :class:`~antires_sym.errors.InputError` naming the file; otherwise every damaged batch file is named on
  the note channel and computed again, and the directory ends byte-identical to a fresh run.  A damaged
  batch is never merged.
- **special output targets**: the target of :func:`atomic_write`, :func:`save_figure` or a
  :class:`FileSet` is absent, a regular file, a directory, a FIFO, a link to a FIFO, to ``/dev/null``,
  to a regular file, or a dangling link.  Property: a target that is not a regular file (a link
  followed) is refused with an :class:`~antires_sym.errors.OutputError` and left as it was; otherwise
  the file (the one a link names) holds the new content, the link is kept, and no temporary file is left.
"""

import hashlib
import json
import os
import random
import shutil
import stat
import sys

import pytest
from hypothesis import given
from hypothesis import strategies as st

from antires_sym._output import FileSet, atomic_write, check_output, save_figure
from antires_sym.errors import InputError, OutputError
from antires_sym.io import load_structure
from antires_sym.search import candidates, search

sys.path.insert(0, os.path.dirname(__file__))
from strategies import examples  # noqa: E402

ROOT = os.path.join(os.path.dirname(__file__), "..")
EXAMPLE = os.path.join(ROOT, "examples", "cantilever.toml")
KW = dict(dofs=[7], ws=["60"], margins="none", batch_size=3, dps=8)


@pytest.fixture(scope="module")
def pristine(tmp_path_factory):
    s = load_structure(EXAMPLE)
    out = str(tmp_path_factory.mktemp("pristine") / "run")
    res = search(s, candidates(s), out=out, **KW)
    return s, out, res.rows, _files(out)


def _files(out):
    return {os.path.relpath(os.path.join(d, n), out): open(os.path.join(d, n), "rb").read()
            for d, _, names in os.walk(out) for n in names}


# -- checkpoint damage --------------------------------------------------------------------------

def _json_values():
    leaf = st.one_of(st.none(), st.booleans(), st.integers(-10, 10**20), st.floats(allow_nan=False),
                     st.text(max_size=8))
    return st.recursive(leaf, lambda inner: st.one_of(st.lists(inner, max_size=3),
                                                      st.dictionaries(st.text(max_size=6), inner, max_size=3)),
                        max_leaves=6)


@st.composite
def manifest_shapes(draw, manifest):
    """A JSON text in place of the manifest: another shape, or the real one with members changed."""
    kind = draw(st.sampled_from(["value", "drop", "retype", "add", "status"]))
    if kind == "value":
        return json.dumps(draw(_json_values()))
    d = dict(manifest)
    name = draw(st.sampled_from(sorted(d)))
    if kind == "drop":
        del d[name]
    elif kind == "retype":
        d[name] = draw(_json_values().filter(lambda v: v != manifest[name]))
    elif kind == "add":
        d[draw(st.text(min_size=1, max_size=6).filter(lambda k: k not in manifest))] = draw(_json_values())
    else:
        d["status"] = draw(st.sampled_from(["complete", "incomplete", "done", ""]).filter(lambda v: v != d["status"]))
    return json.dumps(d)


BATCH_DAMAGES = ("truncate", "flip", "bytes", "empty", "rename key", "rename key, rehash", "swap", "directory",
                 "fifo", "delete")
MANIFEST_DAMAGES = ("truncate", "flip", "bytes", "empty", "shape")


@st.composite
def damages(draw, batches, manifest):
    """1-3 (target, damage, data) with target a batch file name or "manifest.json"."""
    out = []
    for _ in range(draw(st.integers(1, 3))):
        if draw(st.integers(0, 4)) == 0:
            what = draw(st.sampled_from(MANIFEST_DAMAGES))
            data = draw(manifest_shapes(manifest)) if what == "shape" else draw(st.randoms(use_true_random=False))
            out.append(("manifest.json", what, data))
        else:
            out.append((draw(st.sampled_from(batches)), draw(st.sampled_from(BATCH_DAMAGES)),
                        draw(st.randoms(use_true_random=False))))
    return out


def _apply(out, target, what, data, names):
    """Damage ``target`` in ``out`` (nothing when it is no longer a regular file)."""
    path = os.path.join(out, target) if target == "manifest.json" else os.path.join(out, "batches", target)
    if not os.path.isfile(path) or os.path.islink(path):
        return False
    raw = open(path, "rb").read()
    rnd = data if isinstance(data, random.Random) else None
    if not raw and what in ("truncate", "flip"):
        return False
    if what == "truncate":
        new = raw[:rnd.randrange(len(raw))]
    elif what == "flip":
        i = rnd.randrange(len(raw))
        new = raw[:i] + bytes([raw[i] ^ (1 << rnd.randrange(8))]) + raw[i + 1:]
    elif what == "bytes":
        new = bytes(rnd.randrange(256) for _ in range(rnd.randrange(1, 300)))
    elif what == "empty":
        new = b""
    elif what == "shape":
        new = data.encode()
    elif what.startswith("rename key"):
        try:
            head, *rows = raw.decode().splitlines(keepends=True)
            key = rnd.choice(sorted(json.loads(rows[0])))
        except (ValueError, IndexError, TypeError):  # already damaged beyond rows to rename
            return False
        rows = [r.replace(f'"{key}":', f'"{key}_":', 1) for r in rows]
        if what.endswith("rehash"):
            body = "".join(rows)
            head = json.dumps({**json.loads(head), "sha256": hashlib.sha256(body.encode()).hexdigest()}) + "\n"
        new = (head + "".join(rows)).encode()
    elif what == "swap":
        others = [n for n in names if n != target and os.path.isfile(os.path.join(out, "batches", n))]
        if not others:
            return False
        new = open(os.path.join(out, "batches", rnd.choice(others)), "rb").read()
    elif what in ("directory", "fifo", "delete"):
        os.remove(path)
        if what == "directory":
            os.mkdir(path)
        elif what == "fifo":
            os.mkfifo(path)
        return what != "delete"
    if new == raw:
        return False
    open(path, "wb").write(new)
    return True


_counter = [0]


@examples(40)
@given(data=st.data())
def test_resume_never_merges_a_damaged_checkpoint(pristine, tmp_path_factory, data):
    s, source, rows, files = pristine
    names = sorted(os.listdir(os.path.join(source, "batches")))
    manifest = json.load(open(os.path.join(source, "manifest.json")))
    _counter[0] += 1
    out = str(tmp_path_factory.getbasetemp() / f"fuzz{_counter[0]}")
    shutil.copytree(source, out)
    for target, what, arg in data.draw(damages(names, manifest)):
        _apply(out, target, what, arg, names)
    # what the damage left: a changed manifest, changed batch files, batch paths that are not files
    manifest_damaged = _read(out, "manifest.json") != files["manifest.json"]
    damaged, unreplaceable = set(), set()
    for n in names:
        path = os.path.join(out, "batches", n)
        if os.path.lexists(path) and not stat.S_ISREG(os.lstat(path).st_mode):
            unreplaceable.add(n)
        elif os.path.exists(path) and _read(out, f"batches/{n}") != files[f"batches/{n}"]:
            damaged.add(n)
    notes = []
    try:
        res = search(s, candidates(s), out=out, resume=True, note=notes.append, **KW)
    except InputError as exc:
        msg = str(exc)
        assert manifest_damaged or unreplaceable, msg
        if manifest_damaged:
            assert "manifest.json is damaged" in msg or "different search" in msg, msg
        else:
            assert any(f"batches/{n}" in msg for n in unreplaceable) and "not a regular file" in msg, msg
        return
    assert not manifest_damaged and not unreplaceable
    named = {n for n in names if any(f"batches/{n} is damaged" in note for note in notes)}
    assert named == damaged and len(notes) == len(damaged), notes
    assert res.rows == rows and _files(out) == files  # recomputed, never merged: byte-identical to a fresh run
    shutil.rmtree(out)


def _read(out, name):
    path = os.path.join(out, name)
    return open(path, "rb").read() if os.path.isfile(path) else None


# -- special output targets ---------------------------------------------------------------------

TARGETS = ("absent", "regular", "directory", "fifo", "link to fifo", "link to /dev/null", "link to regular",
           "dangling link")
WRITERS = ("atomic_write", "save_figure", "FileSet", "check_output")


def _make(folder, kind):
    path = os.path.join(folder, "out.png")
    real = os.path.join(folder, "real.png")
    if kind == "regular":
        open(path, "wb").write(b"old")
    elif kind == "directory":
        os.mkdir(path)
    elif kind == "fifo":
        os.mkfifo(path)
    elif kind == "link to fifo":
        os.mkfifo(real)
        os.symlink(real, path)
    elif kind == "link to /dev/null":
        os.symlink(os.devnull, path)
    elif kind == "link to regular":
        open(real, "wb").write(b"old")
        os.symlink(real, path)
    elif kind == "dangling link":
        os.symlink(real, path)
    return path


def _state(folder):
    return {n: (stat.S_IFMT(os.lstat(os.path.join(folder, n)).st_mode),
                open(os.path.join(folder, n), "rb").read() if os.path.isfile(os.path.join(folder, n))
                and not os.path.islink(os.path.join(folder, n)) else None)
            for n in sorted(os.listdir(folder))}


@pytest.fixture(scope="module")
def figure():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(1, 1))
    yield fig
    plt.close(fig)


@examples(40)
@given(kind=st.sampled_from(TARGETS), writer=st.sampled_from(WRITERS))
def test_special_output_targets_are_never_replaced(tmp_path_factory, figure, kind, writer):
    folder = str(tmp_path_factory.mktemp("target"))
    path = _make(folder, kind)
    before = _state(folder)
    try:
        if writer == "check_output":
            check_output(path)
        elif writer == "atomic_write":
            with atomic_write(path, "wb") as fh:
                fh.write(b"new")
        elif writer == "save_figure":
            save_figure(figure, path, dpi=10)
        else:
            with FileSet() as files:
                with files.open(path, "wb") as fh:
                    fh.write(b"new")
    except OutputError:
        assert _state(folder) == before  # refused: nothing changed, no temporary file
        assert kind in ("directory", "fifo", "link to fifo", "link to /dev/null"), kind
        return
    assert kind not in ("directory", "fifo", "link to fifo", "link to /dev/null"), kind
    assert not any(n.startswith(".") for n in os.listdir(folder))
    if writer == "check_output":
        assert _state(folder) == before
        return
    assert os.path.islink(path) == (kind in ("link to regular", "dangling link"))  # a link is kept
    real = os.path.realpath(path)
    assert stat.S_ISREG(os.stat(real).st_mode)
    content = open(real, "rb").read()
    assert content == b"new" if writer != "save_figure" else content.startswith(b"\x89PNG")

"""Abaqus matrices: ``*MATRIX GENERATE`` output, ``<job>_STIF<n>.mtx`` with ``<job>_MASS<n>.mtx``.

``*MATRIX GENERATE, STIFFNESS, MASS`` with ``*MATRIX OUTPUT, STIFFNESS, MASS,
FORMAT=MATRIX INPUT`` (the default format) writes one text file per matrix,
``<job>_STIF<n>.mtx`` and ``<job>_MASS<n>.mtx`` (``_DMPV<n>`` viscous damping,
``_DMPS<n>`` structural damping when asked for), each a list of nonzero
entries, one per line::

    ** comments start with two asterisks
    1,1, 1,1, 2.1000000000000e+06
    2,1, 1,1, -1.0500000000000e+06

(row node, row DOF, column node, column DOF, value).  The matrices are
symmetric (``TYPE=SYMMETRIC``) and may be written as the lower triangle, the
upper triangle or in full: every (i, j) also sets (j, i), and an entry given
on both sides must agree.  Values are read exactly from their text.  The DOF
are the (node, DOF) pairs of the files, sorted, labelled ``"node:dof"``
(``--dof 12:2``, or the 1-based index).  Structural damping (``_DMPS``) is
i K4 at every frequency and enters as C = K4 / w at the design frequency, as
for Nastran's K4 (:mod:`antires_sym.io.nastran`).  The files have no load:
give it as ``load={dof: value}`` (``--load 12:2``).

Give either file of the pair (``load_structure("job_STIF1.mtx")``); the
others are found beside it.

Examples
--------
>>> import os, tempfile
>>> d = tempfile.mkdtemp()
>>> files = {"STIF": "1,1, 1,1, 2.\\n2,1, 1,1, -1.\\n2,1, 2,1, 1.5\\n", "MASS": "1,1, 1,1, 0.1\\n2,1, 2,1, 0.25\\n"}
>>> for tag, text in files.items():
...     with open(os.path.join(d, f"job_{tag}1.mtx"), "w") as fh:
...         _ = fh.write("** Abaqus\\n" + text)
>>> s = from_abaqus(os.path.join(d, "job_STIF1.mtx"), load={1: 1})
>>> s.labels, s.K.to_Matrix().tolist(), s.M[0, 0].element
(('1:1', '2:1'), [[2, -1], [-1, 3/2]], 1/10)
"""

import os
import re

from ..errors import FileFormatError, InputError, InvalidValueError, MissingDataError
from ..rational import as_rational
from ._files import input_file
from .matrices import check_digits, check_magnitude, labelled_structure

__all__ = ["from_abaqus", "abaqus_files", "read_abaqus_matrix", "is_abaqus_name"]

TAGS = {"STIF": "K", "MASS": "M", "DMPV": "B", "DMPS": "K4"}
"""Abaqus file tags and the matrix each holds."""

_NAME = re.compile(r"^(?P<job>.*)_(?P<tag>STIF|MASS|DMPV|DMPS)(?P<step>\d*)\.mtx$", re.IGNORECASE)


def is_abaqus_name(path):
    """True for a file named ``<job>_STIF<n>.mtx``, ``_MASS<n>``, ``_DMPV<n>`` or ``_DMPS<n>``."""
    return _NAME.match(os.path.basename(os.fspath(path))) is not None


def abaqus_files(path):
    """{role: path} of the matrix files of the job and step of ``path``."""
    path = os.fspath(path)
    m = _NAME.match(os.path.basename(path))
    if m is None:
        raise InputError(f"{path}: an Abaqus matrix file is named <job>_STIF<n>.mtx or <job>_MASS<n>.mtx "
                         "(*MATRIX GENERATE output)")
    folder = os.path.dirname(path)
    out = {}
    for tag, role in TAGS.items():
        for case in (tag, tag.lower()):
            p = os.path.join(folder, f"{m['job']}_{case}{m['step']}.mtx")
            if os.path.lexists(p):  # a FIFO or a device is found, then refused by read_abaqus_matrix
                out[role] = p
                break
    missing = [f"{m['job']}_{t}{m['step']}.mtx" for t, r in TAGS.items() if r in ("K", "M") and r not in out]
    if missing:
        raise MissingDataError(f"{path}: the Abaqus pair is incomplete: {' and '.join(missing)} not found in "
                               f"{folder or '.'}")
    return out


def read_abaqus_matrix(path):
    """The entries of one ``*MATRIX OUTPUT`` (matrix input format) file: ``{((n, d), (n, d)): value}``."""
    entries = {}
    path = input_file(path, "matrix file")
    try:
        with open(path, encoding="latin-1") as fh:
            lines = fh.readlines()
    except FileNotFoundError:
        raise InputError(f"matrix file {path} does not exist") from None
    except OSError as exc:
        raise FileFormatError(f"{path} cannot be read: {exc}") from None
    for n, raw in enumerate(lines, 1):
        line = raw.strip()
        if not line or line.startswith("**"):
            continue
        if line.startswith("*"):
            raise FileFormatError(f"{path}, line {n}: a keyword line {line[:30]!r} in a matrix file")
        parts = [p.strip() for p in line.rstrip(",").split(",")]
        if len(parts) != 5:
            hint = " (FORMAT=COORDINATE output has 3; write FORMAT=MATRIX INPUT)" if len(parts) == 3 else ""
            raise FileFormatError(f"{path}, line {n}: {len(parts)} fields, expected 5 (row node, row DOF, "
                                  f"column node, column DOF, value){hint}")
        try:
            i = (int(parts[0]), int(parts[1]))
            j = (int(parts[2]), int(parts[3]))
        except ValueError:
            raise FileFormatError(f"{path}, line {n}: node and DOF numbers must be integers, got "
                                  f"{', '.join(parts[:4])}") from None
        try:  # exact from the text; as_rational bounds the digits and the exponent
            v = as_rational(parts[4].replace("D", "E").replace("d", "e"), f"{path}, line {n}: the value")
        except InvalidValueError as exc:
            raise FileFormatError(str(exc)) from None
        check_magnitude(v, f"{path}, line {n}: the value", parts[4])
        if (i, j) in entries:
            raise FileFormatError(f"{path}, line {n}: entry ({i[0]}:{i[1]}, {j[0]}:{j[1]}) is given twice")
        entries[(i, j)] = v
    if not entries:
        raise FileFormatError(f"{path} has no matrix entries")
    return entries


def from_abaqus(path, digits=None, *, load=None, w=None):
    """A :class:`~antires_sym.model.Structure` from an Abaqus ``_STIF``/``_MASS`` pair (module docstring).

    Parameters
    ----------
    path : str or os.PathLike
        Either file of the pair.
    digits : int, optional
        Accepted for symmetry with the binary formats; the files are text,
        read exactly.
    load : dict, optional
        ``{dof: value}`` (1-based DOF): the files carry no load.
    w : rational-like, optional
        The design frequency, for a structural damping file ``_DMPS``.
    """
    check_digits(digits)
    files = abaqus_files(path)
    entries = {role: (os.path.basename(p), read_abaqus_matrix(p), True) for role, p in files.items()}
    name = _NAME.match(os.path.basename(os.fspath(path)))["job"]
    return labelled_structure(os.fspath(path), entries, load, w, name=name)

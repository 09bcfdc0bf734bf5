"""Nastran matrices: DMIG cards of punch and bulk files, and OP4 files (ASCII and binary).

DMIG (``PARAM,EXTOUT,DMIGPCH`` output, or DMIG cards in any bulk data file)
----------------------------------------------------------------------------
A DMIG matrix is a header card and one card per column (or per entry)::

    DMIG    KAAX           0       6       2       0                       3
    DMIG*   KAAX                         101               1
    *                    101               1 1.500000000D+06
    *                    102               3-2.500000000D+05

(small field, large field ``DMIG*`` with ``*`` continuations, or free field
``DMIG,KAAX,101,1,,101,1,1.5e6``; continuation lines start with ``+``, ``*``,
``,`` or a blank first field).  The header gives IFO (1 square, 6 symmetric,
2/9 rectangular) and TIN (1/2 real, 3/4 complex); each column card gives the
column's (grid GJ, component CJ) and entries (Gi, Ci, Ai[, Bi]).  A symmetric
matrix (IFO 6) stores one triangle (Nastran's punch writes the lower one, but
either is accepted): every entry (i, j) also sets (j, i), and an entry given on
both sides must agree.  The cards are split into fields by pyNastran
(``to_fields``); every *value* is read here, exactly, from its text:
``1.5D+06``, ``-2.5E5``, Nastran's ``1.5+6`` (exponent without a letter) and
``2.`` are exact rationals, so the matrices are the decimals the file holds,
not the doubles nearest to them.

The matrices are named after the punch's convention, K<x>, M<x>, B<x>,
K4<x> and the load P<x> for one suffix x (``PARAM,EXTOUT`` output names
them KAAX, MAAX, BAAX (viscous damping), K4AAX (structural damping) and PAX
(the load: the suffix without its leading A)); the suffix is found from the
file (one K and one M with the same suffix), or given (``suffix="AAX"``).  The DOF are the (grid, component)
pairs of the matrices in Nastran's internal order (grid, then component),
labelled ``"grid:component"`` (``"1001:3"``; a scalar point is ``"5001:0"``),
which ``--dof 1001:3`` accepts beside the 1-based index.

Structural damping K4 enters the impedance as i K4 at every frequency
(Z = K + i K4 - w^2 M + i w B).  This package's models carry a viscous C only,
so K4 is taken as C = K4 / w at the one design frequency ``w`` (exact there:
i w C = i K4); a model with a nonzero K4 is refused without ``w``.

OP4 (Nastran ``OUTPUT4``; ``PARAM,EXTOUT,DMIGOP4``)
------------------------------------------------
ASCII OP4 files are text: each matrix is a header (NCOL, NROW, FORM, TYPE,
NAME, the Fortran value format such as ``1P,3E23.16``) and its columns, dense
(a record ``ICOL IROW NW`` and the values from row IROW on) or sparse (IROW 0,
then strings of consecutive rows each introduced by one packed integer
IS = IROW + 65536 (L + 1), or the two integers L, IROW of a BIGMAT file).  They
are read here, values exactly from their text.  Binary OP4 files hold doubles
(or singles); they are read with pyNastran's ``read_op4`` and each value is
converted as those of an ``.npz`` (exactly, or rounded to ``digits``
significant digits).  OP4 carries no DOF map: the DOF are labelled
``"DOF 1" ... "DOF N"`` in matrix order.  The matrix names follow the DMIG
convention above (KAAX, MAAX, ... or K, M, B, P).

Examples
--------
>>> import os, tempfile
>>> text = '''DMIG    KAAX           0       6       1
... DMIG    KAAX     101       1             101       1      2.
... DMIG    KAAX     102       1             101       1     -1.
... DMIG    KAAX     102       1             102       1    1.5+0
... DMIG    MAAX           0       6       1
... DMIG    MAAX     101       1             101       1      .1
... DMIG    MAAX     102       1             102       1     .25
... '''
>>> path = os.path.join(tempfile.mkdtemp(), "model.pch")
>>> with open(path, "w") as fh:
...     _ = fh.write(text)
>>> s = from_dmig(path, load={1: 1})
>>> s.labels, s.K.to_Matrix().tolist(), s.M[0, 0].element
(('101:1', '102:1'), [[2, -1], [-1, 3/2]], 1/10)
"""

import os
import re
import struct

from sympy import QQ, QQ_I

from .._optional import require
from ..errors import FileFormatError, InputError, InvalidValueError, MissingDataError, NotSupportedError
from ..rational import as_rational
from ._files import input_file
from .matrices import ROLES, check_digits, check_magnitude, labelled_structure, sparse_rows, to_domain

__all__ = ["from_dmig", "from_op4", "nastran_number", "read_dmig", "read_op4_text", "is_op4_text"]

_NUMBER = re.compile(r"([+-]?)(\d+\.?\d*|\.\d+)(?:[EeDd]([+-]?\d+)|([+-]\d+))?")

def nastran_number(text, where="value"):
    """A Nastran real (or integer) field as an exact rational, from its text.

    Accepts ``1.5``, ``-2.5E+05``, ``1.5D+06`` (Fortran double), ``1.5+6``
    and ``-.5-3`` (Nastran's exponent without a letter), ``2.`` and ``7``.

    Examples
    --------
    >>> nastran_number("1.5D+06"), nastran_number("-.5-3"), nastran_number(" 2. ")
    (1500000, -1/2000, 2)
    >>> nastran_number("1.2.3")
    Traceback (most recent call last):
    ...
    antires_sym.errors.FileFormatError: value '1.2.3' is not a number
    """
    t = text.strip()
    m = _NUMBER.fullmatch(t)
    if not m:
        raise FileFormatError(f"{where} {text.strip()!r} is not a number")
    sign, mant, e1, e2 = m.groups()
    exp = e1 if e1 is not None else e2
    try:  # as_rational bounds the work: no exponent or digit string beyond MAX_DIGITS
        q = as_rational(f"{sign}{mant}" + (f"e{exp}" if exp else ""), where)
    except InvalidValueError as exc:
        raise FileFormatError(str(exc)) from None
    return check_magnitude(q, where, text)  # 1.0+400 is exact, but beyond the supported range


# -- DMIG -------------------------------------------------------------------------

def _cards(lines, wanted):
    """(line number, card lines) of every card named in ``wanted``; comments dropped."""
    cards, current = [], None
    for n, raw in enumerate(lines, 1):
        line = raw.rstrip("\r\n")
        if "$" in line:
            line = line[:line.index("$")]
        if not line.strip():
            continue
        first = line[0]
        if first in "+*, \t":
            if current is not None:
                current[1].append(line)
            continue
        head = re.split(r"[,\s]", line, maxsplit=1)[0].rstrip("*").upper()
        if head in wanted:
            current = (n, [line])
            cards.append(current)
        else:
            current = None
    return cards


def _int(text, where, blank=None):
    t = text.strip()
    if not t:
        if blank is None:
            raise FileFormatError(f"{where} is blank, expected an integer")
        return blank
    try:
        return int(t)
    except ValueError:
        raise FileFormatError(f"{where} {t!r} is not an integer") from None


def read_dmig(path):
    """Every DMIG matrix of a punch or bulk file, exactly: ``{name: DmigMatrix}``.

    Returns a dict name -> ``dict(ifo=, tin=, entries={((g, c), (g, c)): value})``
    with each value an exact rational (QQ) or Gaussian rational (QQ_I),
    row first; the entries are as stored (one triangle of a symmetric matrix).
    """
    to_fields = require("pyNastran.bdf.bdf_interface.utils", "formats").to_fields
    path = input_file(path, "model file")
    try:
        with open(path, encoding="latin-1") as fh:
            lines = fh.readlines()
    except FileNotFoundError:
        raise InputError(f"model file {path} does not exist") from None
    except (OSError, UnicodeError) as exc:
        raise FileFormatError(f"{path} cannot be read as a Nastran text file: {exc}") from None
    mats = {}
    for n, card in _cards(lines, {"DMIG"}):
        try:
            fields = to_fields(card, "DMIG")
        except Exception as exc:  # pyNastran's field splitter raises its own types
            raise FileFormatError(f"{path}, line {n}: a DMIG card cannot be split into fields ({exc})") from None
        fields = [f.strip() for f in fields] + [""] * 9
        name = fields[1].upper()
        where = f"{path}, line {n}: DMIG {name}"
        if not name:
            raise FileFormatError(f"{path}, line {n}: a DMIG card without a matrix name")
        if fields[2] == "0":  # the header
            if name in mats:
                raise FileFormatError(f"{where}: a second header for matrix {name}")
            ifo = _int(fields[3], f"{where}: IFO")
            tin = _int(fields[4], f"{where}: TIN")
            polar = _int(fields[6], f"{where}: POLAR", 0)
            if ifo not in (1, 2, 6, 9):
                raise NotSupportedError(f"{where}: IFO {ifo} (only 1 square, 6 symmetric, 2/9 rectangular)")
            if tin not in (1, 2, 3, 4):
                raise FileFormatError(f"{where}: TIN {tin} must be 1, 2 (real) or 3, 4 (complex)")
            if polar and tin in (3, 4):
                raise NotSupportedError(f"{where}: complex entries in amplitude/phase form (POLAR = {polar}) "
                                        "are not exact rationals; write them as real, imaginary")
            mats[name] = {"ifo": ifo, "tin": tin, "entries": {}, "line": n}
            continue
        if name not in mats:
            raise FileFormatError(f"{where}: a column card before the header of matrix {name}")
        m = mats[name]
        col = (_int(fields[2], f"{where}: GJ"), _int(fields[3], f"{where}: CJ", 0))
        complex_ = m["tin"] in (3, 4)
        k, got = 5, 0
        while k + 3 < len(fields):
            g, c, a, b = fields[k:k + 4]
            k += 4
            if not (g or c or a or b):
                continue
            at = f"{where}, column {col[0]}:{col[1]}"
            row = (_int(g, f"{at}: Gi"), _int(c, f"{at}: Ci", 0))
            if not a:
                raise FileFormatError(f"{at}, row {row[0]}:{row[1]}: the value is blank")
            re_ = nastran_number(a, f"{at}, row {row[0]}:{row[1]}: value")
            if complex_:
                im = nastran_number(b, f"{at}, row {row[0]}:{row[1]}: imaginary part") if b else QQ(0)
                v = QQ_I(re_, im) if im else re_
            elif b:
                raise FileFormatError(f"{at}, row {row[0]}:{row[1]}: a second value {b!r} in a real matrix "
                                      f"(TIN {m['tin']})")
            else:
                v = re_
            if (row, col) in m["entries"]:
                raise FileFormatError(f"{at}: entry ({row[0]}:{row[1]}, {col[0]}:{col[1]}) is given twice")
            m["entries"][(row, col)] = v
            got += 1
        if not got:
            raise FileFormatError(f"{where}, column {col[0]}:{col[1]}: a column card without entries")
    return mats


def _pick(names, suffix, where, kind):
    """{role: matrix name} for the roles K, M, B, K4, P of one suffix."""
    names = set(names)
    if suffix is None:
        cands = sorted({n[1:] for n in names if n.startswith("K") and not n.startswith("K4")} &
                       {n[1:] for n in names if n.startswith("M")})
        if len(cands) != 1:
            listed = ", ".join(sorted(names)) or "none"
            raise MissingDataError(
                f"{where}: {'no' if not cands else 'more than one'} pair of stiffness and mass matrices "
                f"K<x>, M<x> among the {kind} matrices ({listed})"
                + (f"; choose the suffix x among {', '.join(repr(c) for c in cands)}" if cands else ""))
        suffix = cands[0]
    roles = {r: r + suffix for r in ROLES if r + suffix in names}
    if "P" not in roles and suffix.startswith("A") and "P" + suffix[1:] in names:
        roles["P"] = "P" + suffix[1:]  # EXTOUT's load: PAX beside KAAX (K_AA and P_A of the matrix name AX)
    missing = [f"{r + suffix} ({ROLES[r]})" for r in ("K", "M") if r not in roles]
    if missing:
        raise MissingDataError(f"{where}: no {' and no '.join(missing)} among the {kind} matrices "
                               f"({', '.join(sorted(names)) or 'none'})")
    return roles


def from_dmig(path, digits=None, *, load=None, suffix=None, w=None):
    """A :class:`~antires_sym.model.Structure` from the DMIG matrices of a punch or bulk file.

    Parameters
    ----------
    path : str or os.PathLike
    digits : int, optional
        Accepted for symmetry with the binary formats; DMIG values are text
        and are always read exactly.
    load : dict, optional
        ``{dof: value}``, DOF 1-based, when the file has no load matrix P<x>.
    suffix : str, optional
        The matrices K<suffix>, M<suffix>, ... (default: found in the file).
    w : rational-like, optional
        The design frequency, for a structural damping matrix K4 (module docstring).
    """
    check_digits(digits)
    path = os.fspath(path)
    mats = read_dmig(path)
    roles = _pick(mats, suffix, path, "DMIG")
    entries = {}
    for role, name in roles.items():
        m = mats[name]
        if role == "P":
            if m["ifo"] not in (2, 9):
                raise FileFormatError(f"{path}: the load {name} must be rectangular (IFO 2 or 9), got {m['ifo']}")
        elif m["ifo"] not in (1, 6):
            raise FileFormatError(f"{path}: {ROLES[role]} {name} must be square or symmetric (IFO 1 or 6), "
                                  f"got IFO {m['ifo']}")
        entries[role] = (name, m["entries"], m["ifo"] == 6)
    return labelled_structure(path, entries, load, w, name=os.path.splitext(os.path.basename(path))[0])


# -- OP4 --------------------------------------------------------------------------

_FORMAT = re.compile(r"(\d+)\s*[EeDd]\s*(\d+)\s*\.\s*(\d+)")


def is_op4_text(path):
    """True when the file starts with an ASCII OP4 header (four integers, a name, a format)."""
    path = input_file(path, "model file")
    with open(path, "rb") as fh:
        head = fh.read(80)
    try:
        line = head.decode("ascii").splitlines()[0]
    except (UnicodeDecodeError, IndexError):
        return False
    return _op4_header(line) is not None


def _op4_header(line):
    if len(line) < 33:
        return None
    try:
        ints = [int(line[8 * k:8 * k + 8]) for k in range(4)]
    except ValueError:
        return None
    m = _FORMAT.search(line[40:]) or _FORMAT.search(line[32:])
    if m is None:
        return None
    return ints, line[32:40].strip().upper(), int(m.group(2))


def read_op4_text(path):
    """Every matrix of an ASCII OP4 file, exactly: ``{name: (form, nrows, ncols, {(i, j): value})}``.

    Indices are 0-based; values exact from their text (QQ, or QQ_I for the
    complex types 3 and 4).  Dense and sparse columns, small and BIGMAT.
    """
    path = input_file(path, "model file")
    try:
        with open(path, encoding="ascii") as fh:
            lines = [ln.rstrip("\r\n") for ln in fh]
    except FileNotFoundError:
        raise InputError(f"model file {path} does not exist") from None
    except (OSError, UnicodeError) as exc:
        raise FileFormatError(f"{path} is not an ASCII OP4 file: {exc}") from None
    out, k = {}, 0
    while k < len(lines):
        if not lines[k].strip():
            k += 1
            continue
        head = _op4_header(lines[k])
        if head is None:
            raise FileFormatError(f"{path}, line {k + 1}: expected an OP4 matrix header "
                                  f"(NCOL NROW FORM TYPE NAME format), got {lines[k][:40]!r}")
        (ncols, nrows, form, mtype), name, width = head
        if mtype not in (1, 2, 3, 4):
            raise FileFormatError(f"{path}, line {k + 1}: OP4 matrix {name} has type {mtype} (1-4 expected)")
        nrows = abs(nrows)  # negative: a BIGMAT file
        cplx = mtype in (3, 4)
        entries, k = _op4_columns(lines, k + 1, path, name, nrows, ncols, width, cplx)
        out[name] = (form, nrows, ncols, entries)
    return out


def _op4_columns(lines, k, path, name, nrows, ncols, width, cplx):
    entries, icol, irow, pending = {}, None, None, None
    while k < len(lines):
        line = lines[k]
        where = f"{path}, line {k + 1}: OP4 matrix {name}"
        k += 1
        if not line.strip():
            continue
        if icol is not None and icol > ncols and _op4_header(line) is not None:
            return entries, k - 1  # the next matrix's header
        if re.search(r"[EeDd]", line):  # a value line: fixed-width fields
            if icol is None:
                raise FileFormatError(f"{where}: values before the first column record")
            if icol > ncols:  # the closing record's dummy value
                continue
            for a in range(0, len(line), width):
                field = line[a:a + width]
                if not field.strip():
                    continue
                v = nastran_number(field, f"{where}: value")
                if cplx:
                    if pending is None:
                        pending = v
                        continue
                    v, pending = (QQ_I(pending, v) if v else pending), None
                if irow is None or not 0 <= irow < nrows:
                    raise FileFormatError(f"{where}: a value beyond row {nrows} of column {icol}")
                if v:
                    entries[(irow, icol - 1)] = v
                irow += 1
            continue
        try:
            ints = [int(t) for t in line.split()]
        except ValueError:
            raise FileFormatError(f"{where}: {line.strip()!r} is neither a record of integers nor values") from None
        if len(ints) == 3:
            icol, irow, _nw = ints
            if not 1 <= icol <= ncols + 1:
                raise FileFormatError(f"{where}: column {icol} outside 1..{ncols}")
            irow = irow - 1 if irow > 0 else None  # 0: sparse, the strings give their rows
        elif len(ints) == 1:  # sparse string header IS = IROW + 65536 (L + 1)
            L = ints[0] // 65536 - 1
            irow = ints[0] - 65536 * (L + 1) - 1
        elif len(ints) == 2:  # BIGMAT sparse string header (L, IROW)
            irow = ints[1] - 1
        else:
            raise FileFormatError(f"{where}: a record of {len(ints)} integers")
    if icol is None or icol <= ncols:
        raise FileFormatError(f"{path}: OP4 matrix {name} ends before its closing record (column {ncols + 1})")
    return entries, k


def _op4_binary(path, digits):
    """{name: (form, DomainMatrix)} of a binary OP4 file, through pyNastran's reader."""
    read_op4 = require("pyNastran.op4.op4", "formats").read_op4
    path = input_file(path, "model file")
    try:
        mats = read_op4(path, debug=False)
    except Exception as exc:  # pyNastran's reader raises assorted types on a corrupt file
        raise FileFormatError(f"{path} is not a readable OP4 file: {type(exc).__name__}: {exc}") from None
    out = {}
    for name, m in mats.items():
        if isinstance(m.form, list):
            raise FileFormatError(f"{path}: OP4 matrix {name} appears more than once")
        data = m.data
        out[name.upper()] = (int(m.form), to_domain(data, digits, f"{path}: OP4 matrix {name}"))
    return out


def from_op4(path, digits=None, *, load=None, suffix=None, w=None):
    """A :class:`~antires_sym.model.Structure` from an OP4 file (ASCII: exact text; binary: pyNastran).

    The matrices are named as in :func:`from_dmig` (K<x>, M<x>, B<x>, K4<x>,
    P<x>); a symmetric matrix (FORM 6) stored as one triangle is expanded.
    DOF are labelled ``"DOF 1" ... "DOF N"`` (an OP4 file has no DOF map).
    """
    check_digits(digits)
    path = os.fspath(path)
    input_file(path, "model file")
    if is_op4_text(path):
        raw = read_op4_text(path)
        mats = {n: (form, (nr, nc), e) for n, (form, nr, nc, e) in raw.items()}
    else:
        mats = {}
        for n, (form, A) in _op4_binary(path, digits).items():
            mats[n] = (form, A.shape, {(i, j): v for i, row in sparse_rows(A).items() for j, v in row.items()})
    roles = _pick(mats, suffix, path, "OP4")
    N = mats[roles["K"]][1][0]
    entries = {}
    for role, name in roles.items():
        form, shape, e = mats[name]
        if role == "P":
            if shape[0] != N:
                raise FileFormatError(f"{path}: the load {name} has {shape[0]} rows, K has {N}")
        elif shape != (N, N):
            raise FileFormatError(f"{path}: {ROLES[role]} {name} is {shape[0]} x {shape[1]}, expected {N} x {N}")
        entries[role] = (name, {((i + 1, 0), (j + 1, 0)): v for (i, j), v in e.items()}, form == 6)
    for d in range(1, N + 1):  # every DOF of K, even one whose rows are all zero
        entries["K"][1].setdefault(((d, 0), (d, 0)), QQ(0))
    return labelled_structure(path, entries, load, w, name=os.path.splitext(os.path.basename(path))[0],
                      labels_of=lambda dofs: tuple(f"DOF {i}" for i, _ in dofs))


def write_op4_binary(path, matrices):
    """Write ``{name: (form, 2-D float array)}`` as a little-endian binary OP4 (double, dense).

    Fortran unformatted records, as Nastran's ``OUTPUT4``: a header (NCOL,
    NROW, FORM, TYPE = 2, NAME), one record ICOL, IROW, NW and the column's
    values from its first to its last nonzero, and a closing record
    NCOL + 1, 1, 2 with one dummy value.  For tests and examples (pyNastran
    1.4.1 writes binary OP4 files wrongly).
    """
    import numpy as np

    def record(payload):
        return struct.pack("<i", len(payload)) + payload + struct.pack("<i", len(payload))

    from .._output import atomic_write

    with atomic_write(path, "wb") as fh:  # a temporary file renamed into place: never half written
        for name, (form, A) in matrices.items():
            A = np.asarray(A, dtype=float)
            nrows, ncols = A.shape
            fh.write(record(struct.pack("<4i8s", ncols, nrows, form, 2, f"{name:<8}".encode("ascii"))))
            for j in range(ncols):
                nz = np.nonzero(A[:, j])[0]
                if not len(nz):
                    continue
                a, b = int(nz[0]), int(nz[-1]) + 1
                fh.write(record(struct.pack("<3i", j + 1, a + 1, 2 * (b - a)) +
                                struct.pack(f"<{b - a}d", *A[a:b, j])))
            fh.write(record(struct.pack("<3i", ncols + 1, 1, 2) + struct.pack("<d", 1.0)))

"""Measured FRFs from Universal File Format dataset 58 (ASCII) and 58b (binary), read with pyuff.

A dataset 58 ("function at nodal DOF") holds one function of frequency: its
type (record 6: 4 = frequency response function), response node and
direction, reference node and direction (record 6; a single-point excitation,
load case 0), the abscissa (record 7: even spacing with a minimum and an
increment, or a value per point; record 8: specific data type 18, frequency,
in Hz) and the ordinate's numerator and denominator types (records 9 and 10).
The function kind is taken from them, never guessed:

========================  =================  ========================
numerator (record 9)      denominator (10)   kind
========================  =================  ========================
8  displacement           13 excitation      receptance  X / F
11 velocity               13 excitation      mobility    V / F = i w X / F
12 acceleration           13 excitation      accelerance A / F = -w^2 X / F
========================  =================  ========================

Anything else (function type not 4, an unknown or general ordinate, an
abscissa that is not frequency, axis units other than Hz) is refused with
:class:`~antires_sym.errors.UnitError`; datasets of one kind and one DOF type
(translation or rotation) must carry the same ordinate units label (a unit
mismatch is refused).  The data are used in their own units: give the
appendants' K, M, EI in the same units.

Directions are 1-6 (+X, +Y, +Z translations, +X, +Y, +Z rotations), 0 for
a scalar point; a negative direction is the opposite axis, so its sign is
folded into the values.  DOF are labelled ``"node:direction"`` (``"1001:3"``).

Exactness: pyuff reads every dataset (headers, and the values of binary
58b); the values of an ASCII dataset are *also* read here from their text
(fixed-width Fortran fields, ``6E13.5``, ``4E20.12``, ``2(E13.5,E20.12)``,
``E13.5,2E20.12``), exactly, and checked against pyuff's floats.  Binary
values are doubles, converted exactly or rounded to ``digits`` significant
digits.

Examples
--------
>>> import os, tempfile
>>> import numpy as np, pyuff
>>> path = os.path.join(tempfile.mkdtemp(), "frf.uff")
>>> ds = pyuff.prepare_58(func_type=4, rsp_node=1, rsp_dir=3, ref_node=1, ref_dir=3, x=np.array([9.5, 9.55]),
...     data=np.array([-2.5e-3, 1.25e-3]), abscissa_spacing=0, abscissa_spec_data_type=18,
...     ordinate_spec_data_type=8, orddenom_spec_data_type=13)
>>> pyuff.UFF(path).write_sets([ds], mode="overwrite")
>>> d = from_uff(path)
>>> d.dofs, d.functions[0].kind, d.functions[0].lines, d.functions[0].values
(('1:3',), 'receptance', (19/2, 191/20), (-1/400, 1/800))
"""

import os
import re

from sympy import QQ_I

from .._optional import require
from ..errors import FileFormatError, MissingDataError, UnitError
from ..hosts.measured import FRF, FRFData
from ._files import input_file
from .matrices import check_digits, check_magnitude, float_to_rational
from .nastran import nastran_number

__all__ = ["from_uff", "KIND_OF_NUMERATOR", "FUNCTION_TYPES"]

KIND_OF_NUMERATOR = {8: "receptance", 11: "mobility", 12: "accelerance"}
"""Record 9's specific data type -> the function kind (record 10 must be 13, excitation force)."""

FUNCTION_TYPES = {0: "general or unknown", 1: "time response", 2: "auto spectrum", 3: "cross spectrum",
                  4: "frequency response function", 5: "transmissibility", 6: "coherence",
                  7: "auto correlation", 8: "cross correlation", 9: "power spectral density",
                  10: "energy spectral density", 11: "probability density function", 12: "spectrum"}

SPEC_TYPES = {0: "unknown", 1: "general", 2: "stress", 3: "strain", 5: "temperature", 6: "heat flux",
              8: "displacement", 9: "reaction force", 11: "velocity", 12: "acceleration", 13: "excitation force",
              15: "pressure", 16: "mass", 17: "time", 18: "frequency", 19: "rpm", 20: "order"}

_WIDTHS = {  # (ordinate data type, even spacing) -> the fields of one data line (UFF 58 record 12)
    (2, True): [13] * 6, (2, False): [13] * 6, (5, True): [13] * 6, (5, False): [13] * 6,
    (4, True): [20] * 4, (4, False): [13, 20, 13, 20], (6, True): [20] * 4, (6, False): [13, 20, 20],
}


def _blocks(data, path):
    """[(type, binary, header lines, data lines or None)] of every dataset, scanned from the bytes."""
    out, pos, n = [], 0, len(data)
    delim = re.compile(rb"^ {0,5}-1[ \t]*\r?$", re.MULTILINE)
    while True:
        m = delim.search(data, pos)
        if m is None:
            break
        start = data.find(b"\n", m.end())
        if start < 0:
            break
        start += 1
        eol = data.find(b"\n", start)
        idline = data[start:eol if eol >= 0 else n].decode("latin-1").rstrip("\r")
        try:
            kind = int(idline[:6])
        except ValueError:
            raise FileFormatError(f"{path}: a dataset starts with {idline[:20]!r}, not a dataset number") from None
        binary = len(idline) > 6 and idline[6].lower() == "b"
        if binary:
            try:
                nascii, nbytes = int(idline[19:31]), int(idline[31:43])
            except ValueError:
                raise FileFormatError(f"{path}: the binary dataset {kind} header {idline!r} has no byte count") \
                    from None
            p = eol + 1
            header = []
            for _ in range(nascii):
                q = data.find(b"\n", p)
                if q < 0:
                    raise FileFormatError(f"{path}: binary dataset {kind} ends inside its header")
                header.append(data[p:q].decode("latin-1").rstrip("\r"))
                p = q + 1
            if p + nbytes > n:
                raise FileFormatError(f"{path}: binary dataset {kind} declares {nbytes} bytes, the file has "
                                      f"{n - p} left")
            out.append((kind, True, [idline] + header, None))
            # the closing -1 follows the bytes directly (or after a line break); the byte count is the one
            # record 7 implies, or the id line's (pyuff 2.5 writes num_pts * 8 there for any data case)
            sizes = [nbytes] + ([_nbytes(header[6])] if kind == 58 and len(header) > 6 else [])
            q = next((c for size in dict.fromkeys(x for x in sizes if x is not None)
                      for c in (p + size, p + size + 1, p + size + 2) if data[c:c + 6].strip() == b"-1"
                      and data[p + size:c].strip() == b""), None)
            if q is None:
                raise FileFormatError(f"{path}: binary dataset {kind} has no closing -1 after its "
                                      f"{' or '.join(str(x) for x in dict.fromkeys(sizes) if x is not None)} bytes")
            pos = q + 6
            continue
        end = delim.search(data, eol + 1 if eol >= 0 else n)
        if end is None:
            raise FileFormatError(f"{path}: dataset {kind} has no closing -1 (a truncated file?)")
        lines = data[start:end.start()].decode("latin-1").splitlines()
        out.append((kind, False, lines, lines[12:] if kind == 58 else None))
        pos = end.end()
    return out


def _nbytes(record7):
    """The bytes of a 58b dataset's values from its record 7 (data type, points, spacing)."""
    try:
        ord_type, npts, even = int(record7[0:10]), int(record7[10:20]), int(record7[20:30])
    except ValueError:
        return None
    per = {2: 1, 4: 1, 5: 2, 6: 2}.get(ord_type)
    if per is None:
        return None
    size = 4 if ord_type in (2, 5) else 8
    return npts * (per + (0 if even else 1)) * size


def _text_values(lines, ord_type, even, where):
    widths = _WIDTHS.get((ord_type, even))
    if widths is None:
        raise FileFormatError(f"{where}: ordinate data type {ord_type} (expected 2, 4, 5 or 6)")
    vals = []
    for n, line in enumerate(lines, 1):
        a, k = 0, 0
        while a < len(line):
            wdt = widths[k % len(widths)]
            field = line[a:a + wdt]
            a, k = a + wdt, k + 1
            if field.strip():
                vals.append(nastran_number(field, f"{where}, data line {n}: value"))
    return vals


def _label(node, direction, where, what):
    if node is None or int(node) <= 0:
        raise MissingDataError(f"{where}: no {what} node (got {node!r}): a receptance needs its {what} DOF")
    d = int(direction)
    if not -6 <= d <= 6:
        raise FileFormatError(f"{where}: {what} direction {d} (expected -6..6)")
    return f"{int(node)}:{abs(d)}", (-1 if d < 0 else 1)


def _blank(text):
    return text is None or str(text).strip().upper() in ("", "NONE")


def from_uff(path, digits=None):
    """The FRFs of a UFF file (datasets 58 and 58b) as :class:`~antires_sym.hosts.measured.FRFData`.

    Raises
    ------
    FileFormatError
        Not a UFF file, no dataset 58, a corrupt or truncated dataset.
    UnitError
        A dataset that is not a displacement, velocity or acceleration per
        force FRF over frequency in Hz, or units that differ between datasets.
    MissingDataError
        A dataset without its response or reference DOF.
    """
    check_digits(digits)
    path = os.fspath(path)
    path = input_file(path, "FRF file")
    pyuff = require("pyuff", "formats")
    with open(path, "rb") as fh:
        raw = fh.read()
    blocks = _blocks(raw, path)
    try:
        uff = pyuff.UFF(path)
        types = [int(t) for t in uff.get_set_types()]
    except Exception as exc:  # pyuff raises bare Exception on unreadable files
        raise FileFormatError(f"{path} is not a readable universal file: {exc}") from None
    if [b[0] for b in blocks] != types:
        raise FileFormatError(f"{path}: the datasets could not be delimited consistently (found "
                              f"{[b[0] for b in blocks]}, pyuff {types}): a corrupt file?")
    idx58 = [i for i, t in enumerate(types) if t == 58]
    if not idx58:
        raise FileFormatError(f"{path} has no dataset 58 (function at nodal DOF); its datasets are "
                              f"{', '.join(str(t) for t in types) or 'none'}")
    functions, units, any_binary, any_text = [], {}, False, False
    for i in idx58:
        where = f"{path}, dataset {i + 1} (58{'b' if blocks[i][1] else ''})"
        try:
            ds = uff.read_sets(i)
        except Exception as exc:
            raise FileFormatError(f"{where} cannot be read: {exc}") from None
        ft = int(ds.get("func_type", -1))
        if ft != 4:
            raise UnitError(f"{where} is a {FUNCTION_TYPES.get(ft, f'function of type {ft}')} (function type "
                            f"{ft}), not a frequency response function (type 4)")
        num, den = int(ds.get("ordinate_spec_data_type", 0)), int(ds.get("orddenom_spec_data_type", 0))
        if num not in KIND_OF_NUMERATOR or den != 13:
            raise UnitError(f"{where}: the ordinate is {SPEC_TYPES.get(num, num)} per {SPEC_TYPES.get(den, den)} "
                            "(records 9, 10); a receptance, mobility or accelerance is displacement (8), velocity "
                            "(11) or acceleration (12) per excitation force (13): the kind is not guessed")
        kind = KIND_OF_NUMERATOR[num]
        if int(ds.get("abscissa_spec_data_type", 0)) != 18:
            a = int(ds.get("abscissa_spec_data_type", 0))
            raise UnitError(f"{where}: the abscissa is {SPEC_TYPES.get(a, a)} (record 8 type {a}), not frequency "
                            "(18)")
        xunit = ds.get("abscissa_axis_units_lab")
        if not _blank(xunit) and str(xunit).strip().lower() != "hz":
            raise UnitError(f"{where}: the abscissa unit is {str(xunit).strip()!r}; frequency lines must be in Hz")
        if int(ds.get("load_case_id", 0)) != 0:
            raise MissingDataError(f"{where}: load case {ds.get('load_case_id')} is not a single-point "
                                   "excitation: the function has no one reference DOF")
        rsp, s1 = _label(ds.get("rsp_node"), ds.get("rsp_dir", 0), where, "response")
        ref, s2 = _label(ds.get("ref_node"), ds.get("ref_dir", 0), where, "reference")
        dof_type = tuple("rotation" if int(lab.split(":")[1]) >= 4 else "translation" for lab in (rsp, ref))
        ulab = ds.get("ordinate_axis_units_lab")
        if not _blank(ulab):
            key = (kind,) + dof_type
            first = units.setdefault(key, (str(ulab).strip(), where))
            if first[0] != str(ulab).strip():
                raise UnitError(f"unit mismatch: {where} gives the {kind} ({dof_type[0]} per {dof_type[1]}) in "
                                f"{str(ulab).strip()!r}, {first[1]} in {first[0]!r}")
        x, y = _values(ds, blocks[i], where, digits)
        any_binary |= blocks[i][1]
        any_text |= not blocks[i][1]
        sign = s1 * s2
        y = [_norm(v if sign > 0 else -v) for v in y]
        if len(set(x)) != len(x):
            raise FileFormatError(f"{where}: a frequency line appears twice")
        order = sorted(range(len(x)), key=x.__getitem__)
        functions.append(FRF(rsp, ref, kind, tuple(x[k] for k in order), tuple(y[k] for k in order), where))
    conv = " and ".join(c for c, on in (("decimal text, exact", any_text),
                                        ("binary doubles, " + ("exact" if digits is None else
                                                               f"rounded to {digits} digits"), any_binary)) if on)
    return FRFData(tuple(functions), name=os.path.basename(path), conversion=conv, units=_units(uff, types, path))


UNITS_CODES = {1: "SI", 2: "US"}
"""UFF dataset 164 unit codes this package names: 1 SI (m, N, kg), 2 BG (ft, lbf, slug: the "US" system).
Other codes (mm, inch, kgf, ...) are not one of :data:`antires_sym.units.SYSTEMS`: ``"none"``."""


def _units(uff, types, path):
    """The unit system of dataset 164 (the first, if any), else ``"none"``."""
    for i, t in enumerate(types):
        if t == 164:
            try:
                code = int(uff.read_sets(i).get("units_code", 0))
            except Exception as exc:  # pyuff raises bare Exception on unreadable sets
                raise FileFormatError(f"{path}, dataset {i + 1} (164) cannot be read: {exc}") from None
            return UNITS_CODES.get(code, "none")
    return "none"


def _norm(v):
    """QQ for a Gaussian rational with zero imaginary part."""
    if isinstance(v, type(QQ_I(0, 1))) and v.y == 0:
        return v.x
    return v


def _values(ds, block, where, digits):
    """(lines in Hz, ordinates) exact: text values for ASCII, the doubles for binary."""
    import numpy as np

    _, binary, lines, data_lines = block
    ord_type = int(ds.get("ord_data_type", 0))
    even = int(ds.get("abscissa_spacing", 0)) == 1
    cplx = ord_type in (5, 6)
    xs = np.asarray(ds.get("x"), dtype=float)
    ys = np.asarray(ds.get("data"))
    if xs.ndim != 1 or ys.ndim != 1 or len(xs) != len(ys) or not len(xs):
        raise FileFormatError(f"{where}: {len(ys)} values for {len(xs)} frequency lines")
    if even:  # record 7: abscissa minimum and increment, text in every file
        rec7 = lines[7] if len(lines) > 7 else ""
        try:
            x0, dx = nastran_number(rec7[30:43], f"{where}: abscissa minimum"), \
                nastran_number(rec7[43:56], f"{where}: abscissa increment")
        except FileFormatError:
            x0, dx = float_to_rational(ds["abscissa_min"]), float_to_rational(ds["abscissa_inc"])
        x = [x0 + k * dx for k in range(len(ys))]
        if not np.allclose([float(v) for v in x], xs, rtol=1e-12, atol=0):  # pyuff sums in float
            raise FileFormatError(f"{where}: the abscissa does not match its record 7")
    if binary:
        def exact(v, what):  # a double, exactly (or rounded), within the supported magnitudes
            return check_magnitude(float_to_rational(v, digits, f"{where}: {what}"), f"{where}: {what}", repr(float(v)))

        if not even:
            x = [exact(v, f"frequency {k + 1}") for k, v in enumerate(xs)]
        y = []
        for k, v in enumerate(ys):
            if cplx:
                re_, im = exact(v.real, f"value {k + 1}"), exact(v.imag, f"value {k + 1}")
                y.append(QQ_I(re_, im) if im else re_)
            else:
                y.append(exact(float(np.real(v)), f"value {k + 1}"))
        return x, y
    vals = _text_values(data_lines, ord_type, even, where)
    per = (1 if even else 2) if not cplx else (2 if even else 3)
    if len(vals) != per * len(ys):
        raise FileFormatError(f"{where}: {len(vals)} numbers in the data records, expected {per * len(ys)} "
                              f"({len(ys)} points)")
    groups = [vals[k:k + per] for k in range(0, len(vals), per)]
    if not even:
        x = [g[0] for g in groups]
        groups = [g[1:] for g in groups]
    y = [QQ_I(g[0], g[1]) if cplx and g[1] else g[0] for g in groups]
    # the exact text and pyuff's floats describe the same numbers (a check of both readers)
    ok = all(float(a) == b for a, b in zip(x, xs)) if not even else True
    for v, f in zip(y, ys):
        fv = complex(float(v.x), float(v.y)) if isinstance(v, type(QQ_I(0, 1))) else float(v)
        ok &= fv == (complex(f) if cplx else float(np.real(f)))
    if not ok:
        raise FileFormatError(f"{where}: the data records do not read consistently (a corrupt record?)")
    return x, y


def write_uff(path, functions, *, binary=False, mode="overwrite"):
    """Write FRFs as UFF 58 (ASCII) or 58b (binary) datasets with pyuff, for tests and examples.

    ``functions`` holds ``(rsp_node, rsp_dir, ref_node, ref_dir, kind, freqs_hz, values)``;
    the abscissa is written uneven (a value per line), the values double
    precision (real, or complex when any is complex).
    """
    import numpy as np

    pyuff = require("pyuff", "formats")
    num = {v: k for k, v in KIND_OF_NUMERATOR.items()}
    sets = []
    for rn, rd, fn, fd, kind, x, y in functions:
        y = np.asarray(y)
        sets.append(pyuff.prepare_58(
            binary=1 if binary else 0, func_type=4, rsp_node=int(rn), rsp_dir=int(rd), ref_node=int(fn),
            ref_dir=int(fd), x=np.asarray(x, dtype=float), data=y, abscissa_spacing=0,
            abscissa_spec_data_type=18, ordinate_spec_data_type=num[kind], orddenom_spec_data_type=13,
            abscissa_axis_units_lab="Hz"))
    from .._output import atomic_path

    # written to a temporary file renamed into place: never half written.  pyuff 2.5 truncates a binary
    # set's header in its "overwrite" mode, so a new file starts empty and the sets are added
    with atomic_path(path, keep=mode != "overwrite") as tmp:
        pyuff.UFF(tmp).write_sets(sets, mode="add")
    return path


"""TOML models: beam chains, springs, point masses, dampers and loads by DOF number, or ``[matrices]``.

TOML numbers are read as *text* (``tomllib``'s ``parse_float`` hook), so every
number stays exact.

TOML schema (consistent units; ``units`` names them)
----------------------------------------------------
::

    name = "cantilever"          # optional
    units = "SI"                 # optional: "SI" (N, m, kg, s), "US" (lb, ft, slug, s) or "none" (default)
    dofs = 8                     # optional: N; default the largest DOF named
    mass_model = "consistent"    # optional default: consistent | consistent-no-rotary | lumped

    [[chain]]                    # beam elements along a chain of nodes (Euler-Bernoulli, paper Table 1)
    nodes = [[0, 0], [1, 2], [3, 4], [5, 6], [7, 8]]   # (w, theta) DOF per node, 1-based; 0 = fixed
    first_element = 1            # optional: element numbers first_element, +1, ...; default next free
    EI1 = 1.5e6                  # lb ft^2, a scalar or one value per element
    EI2 = 0                      # optional: EI(xi) = EI1 + EI2 xi
    L = 4                        # ft, scalar or list
    m0 = 1                       # slug/ft, scalar or list
    mass_model = "lumped"        # optional, overrides the default
    label = "beam"               # optional: DOF labels "beam node 1 w", ...

    [[spring]]                   # stiffness k between two DOF, or from one DOF to ground
    element = 10                 # optional element number (default next free)
    dofs = [7]                   # or [7, 9]
    k = 1e4

    [[mass]]                     # point mass m on one DOF
    element = 11
    dof = 7
    m = 0.5

    [[damper]]                   # viscous damper c (C matrix; not an element)
    dofs = [7]
    c = 2

    [[load]]                     # point force amplitude on one DOF
    dof = 7
    value = 1

    [[line_load]]                # uniform line load q on beam elements (consistent nodal loads)
    elements = [1, 2, 3, 4]
    q = 1

    [matrices]                   # instead of (or besides nothing but) loads: matrix files
    M = "M.mtx"                  # relative to the TOML file, inside its folder (allow_outside=True
                                 # / --allow-outside for others); .mtx or .npy
    K = "K.mtx"
    C = "C.mtx"                  # optional
    f = "f.mtx"                  # optional ([[load]] tables may give the load instead)
    D = { 1 = "D1.mtx" }         # optional modification matrices, element number -> file
"""

import os
from dataclasses import replace

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10: the same parser as the tomli package
    import tomli as tomllib
from sympy import QQ
from sympy.polys.matrices import DomainMatrix

from .. import fe
from ..errors import InputError, InvalidValueError, UnknownDOFError
from ..model import Element, check_labels
from ..models.chain import beam_elements, from_elements
from ..rational import as_rational
from ..units import Units
from ._files import input_file
from .matrices import check_digits, check_physical, d_number, from_matrices
from .mtx import mmread
from .npz import read_npy

__all__ = ["from_toml"]


_TOP = {"name", "units", "dofs", "mass_model", "chain", "spring", "mass", "damper", "load", "line_load", "matrices"}


_KEYS = {
    "chain": {"nodes", "first_element", "EI1", "EI2", "L", "m0", "mass_model", "label"},
    "spring": {"element", "dofs", "k"},
    "mass": {"element", "dof", "m"},
    "damper": {"dofs", "c"},
    "load": {"dof", "value"},
    "line_load": {"elements", "q"},
    "matrices": {"M", "K", "C", "f", "D"},
}


#: The deepest nesting of arrays and inline tables read; tomllib recurses once per level (5000 levels
#: exhaust Python's stack), and no model needs more than 3 (``nodes = [[1, 2], ...]``).
MAX_DEPTH = 32


def _depth_check(raw, where):
    """Refuse arrays or inline tables nested deeper than :data:`MAX_DEPTH`, naming the key, before parsing.

    A scan of the bytes that skips strings and comments (enough to find the
    depth; the parser checks the syntax).
    """
    depth, key, line, i, n = 0, None, 1, 0, len(raw)
    start = 0  # where the current line's text starts, for the key of a statement
    while i < n:
        c = raw[i]
        if c == 0x0A:
            line += 1
            start = i + 1
        elif c == 0x23:  # a comment runs to the end of the line
            j = raw.find(b"\n", i)
            i = n if j < 0 else j
            continue
        elif c in (0x22, 0x27):  # a string: skip it (triple quotes and escapes)
            q = raw[i:i + 3] if raw[i:i + 3] in (b'"""', b"'''") else raw[i:i + 1]
            j = i + len(q)
            while j < n and raw[j:j + len(q)] != q:
                if raw[j] == 0x0A:
                    line += 1
                j += 2 if (raw[j] == 0x5C and q[0] == 0x22) else 1
            i = j + len(q)
            continue
        elif c in (0x5B, 0x7B):  # [ {
            if depth == 0:
                key = raw[start:i].split(b"=")[0].strip().decode("utf-8", "replace") or None
            depth += 1
            if depth > MAX_DEPTH and key is not None:
                raise InputError(f"{where}, line {line}: {key!r} nests arrays or tables more than {MAX_DEPTH} deep")
        elif c in (0x5D, 0x7D):
            depth = max(0, depth - 1)
        i += 1


def _tables(where, doc, kind):
    """The array of tables ``kind`` (``[[chain]]``, ...) of the document, checked to be an array of tables."""
    items = doc.get(kind, [])
    if not isinstance(items, list):
        raise InputError(f"{where}: {kind!r} must be an array of tables ([[{kind}]] entries), got {items!r}")
    return items


def _table(where, kind, k, item):
    if not isinstance(item, dict):
        raise InputError(f"{where}: [[{kind}]] entries must be tables, got {item!r}")
    unknown = sorted(set(item) - _KEYS[kind])
    if unknown:
        raise InputError(f"{where}: [[{kind}]] #{k + 1} has unknown key(s) {', '.join(unknown)} "
                         f"(allowed: {', '.join(sorted(_KEYS[kind]))})")
    return item


def _need(where, kind, k, item, key):
    if key not in item:
        raise InputError(f"{where}: [[{kind}]] #{k + 1} needs {key!r}")
    return item[key]


def _dof(where, what, d, N=None):
    if isinstance(d, bool) or not isinstance(d, int) or d < 1:
        raise UnknownDOFError(f"{where}: {what} names DOF {d!r}; DOF numbers are integers >= 1")
    if N is not None and d > N:
        raise UnknownDOFError(f"{where}: {what} names DOF {d}, but the model has dofs = {N}")
    return d


def from_toml(path, digits=None, *, load=None, allow_outside=False):
    """A structure from a TOML description (schema in the module docstring), exactly.

    ``[matrices]`` files must lie in the TOML file's folder (or below it)
    unless ``allow_outside`` is true.
    """
    check_digits(digits)
    path = input_file(path, "model file")
    try:
        with open(path, "rb") as fh:
            raw = fh.read()
    except OSError as exc:
        raise InputError(f"cannot read the model file {path}: {exc.strerror or exc}") from None
    _depth_check(raw, path)
    try:
        doc = tomllib.loads(raw.decode("utf-8"), parse_float=str)  # decimal text, read exactly by as_rational
    except (tomllib.TOMLDecodeError, UnicodeDecodeError, ValueError) as exc:  # ValueError: Python's int limit
        raise InputError(f"{path} is not valid TOML: {exc}") from None
    except RecursionError:  # a nesting the scan missed: still a named error
        raise InputError(f"{path}: arrays or tables nested too deep (at most {MAX_DEPTH} levels)") from None
    unknown = sorted(set(doc) - _TOP)
    if unknown:
        raise InputError(f"{path}: unknown key(s) {', '.join(unknown)} (allowed: {', '.join(sorted(_TOP))})")
    name = str(doc.get("name", os.path.splitext(os.path.basename(path))[0]))
    units = _units(path, doc.pop("units", None))
    if "matrices" in doc:
        return replace(_toml_matrices(path, doc, name, digits, load, allow_outside), units=units)
    N = doc.get("dofs")
    if N is not None and (isinstance(N, bool) or not isinstance(N, int) or N < 1):
        raise InputError(f"{path}: dofs must be a positive integer, got {N!r}")
    default_mass = doc.get("mass_model", "consistent")
    if default_mass not in fe.MASS_MODELS:
        raise InputError(f"{path}: unknown mass_model {default_mass!r}; choose one of {', '.join(fe.MASS_MODELS)}")
    elements, labels, C_parts, loads, beam_nodes = [], {}, [], [], {}

    def number(requested, what):
        n = requested if requested is not None else max((e.number for e in elements), default=0) + 1
        if isinstance(n, bool) or not isinstance(n, int):
            raise InputError(f"{path}: {what}: element number must be an integer, got {n!r}")
        if any(e.number == n for e in elements):
            raise InputError(f"{path}: {what}: element number {n} is used twice")
        return n

    for k, c in enumerate(_tables(path, doc, "chain")):
        c = _table(path, "chain", k, c)
        what = f"[[chain]] #{k + 1}"
        nodes = _need(path, "chain", k, c, "nodes")
        if not isinstance(nodes, list):
            raise InputError(f"{path}: {what}: nodes must be a list of [w, theta] pairs")
        for nd in nodes:
            if not isinstance(nd, list) or len(nd) != 2:
                raise InputError(f"{path}: {what}: node {nd!r} must be a [w, theta] pair (0 = fixed)")
            for d in nd:
                if d != 0:
                    _dof(path, what, d, N)
        mm = c.get("mass_model", default_mass)
        if mm not in fe.MASS_MODELS:
            raise InputError(f"{path}: {what}: unknown mass_model {mm!r}; choose one of {', '.join(fe.MASS_MODELS)}")
        first = number(c.get("first_element"), what)
        els = beam_elements(nodes, _need(path, "chain", k, c, "EI1"), c.get("EI2", 0),
                            _need(path, "chain", k, c, "L"), _need(path, "chain", k, c, "m0"),
                            first=first, mass_model=mm, name=f"{path}: {what}")
        for j, e in enumerate(els):
            number(e.number, what)
            elements.append(e)
            beam_nodes[e.number] = tuple(nodes[j]) + tuple(nodes[j + 1])  # with 0 = fixed, for line loads
        label = c.get("label", f"chain {k + 1}")
        for i, (dw, dt) in enumerate(nodes):
            for d, comp in ((dw, "w"), (dt, "theta")):
                if d:
                    labels.setdefault(d, f"{label} node {i} {comp}")
    for k, sp in enumerate(_tables(path, doc, "spring")):
        sp = _table(path, "spring", k, sp)
        what = f"[[spring]] #{k + 1}"
        dofs = _need(path, "spring", k, sp, "dofs")
        if not isinstance(dofs, list) or len(dofs) not in (1, 2):
            raise InputError(f"{path}: {what}: dofs must be [dof] (to ground) or [dof1, dof2], got {dofs!r}")
        dofs = tuple(_dof(path, what, d, N) for d in dofs)
        if len(dofs) == 2 and dofs[0] == dofs[1]:
            raise InputError(f"{path}: {what}: a spring between DOF {dofs[0]} and itself")
        kq = as_rational(_need(path, "spring", k, sp, "k"), f"{path}: {what}: k", positive=True, bounded=True)
        Ke = fe.spring(kq) if len(dofs) == 2 else DomainMatrix([[kq]], (1, 1), QQ)
        elements.append(Element(number(sp.get("element"), what), dofs, Ke,
                                DomainMatrix.zeros(Ke.shape, QQ).to_dense(), (("k", kq),), "spring"))
    for k, ms in enumerate(_tables(path, doc, "mass")):
        ms = _table(path, "mass", k, ms)
        what = f"[[mass]] #{k + 1}"
        d = _dof(path, what, _need(path, "mass", k, ms, "dof"), N)
        mq = as_rational(_need(path, "mass", k, ms, "m"), f"{path}: {what}: m", positive=True, bounded=True)
        elements.append(Element(number(ms.get("element"), what), (d,), DomainMatrix([[QQ(0)]], (1, 1), QQ),
                                DomainMatrix([[mq]], (1, 1), QQ), (("m", mq),), "mass"))
    for k, dp in enumerate(_tables(path, doc, "damper")):
        dp = _table(path, "damper", k, dp)
        what = f"[[damper]] #{k + 1}"
        dofs = _need(path, "damper", k, dp, "dofs")
        if not isinstance(dofs, list) or len(dofs) not in (1, 2):
            raise InputError(f"{path}: {what}: dofs must be [dof] (to ground) or [dof1, dof2], got {dofs!r}")
        dofs = tuple(_dof(path, what, d, N) for d in dofs)
        cq = as_rational(_need(path, "damper", k, dp, "c"), f"{path}: {what}: c", positive=True, bounded=True)
        C_parts.append((dofs, fe.spring(cq) if len(dofs) == 2 else DomainMatrix([[cq]], (1, 1), QQ)))
    for k, ld in enumerate(_tables(path, doc, "load")):
        ld = _table(path, "load", k, ld)
        what = f"[[load]] #{k + 1}"
        d = _dof(path, what, _need(path, "load", k, ld, "dof"), N)
        loads.append((d, as_rational(_need(path, "load", k, ld, "value"), f"{path}: {what}: value", bounded=True)))
    by_number = {e.number: e for e in elements}
    for k, ll in enumerate(_tables(path, doc, "line_load")):
        ll = _table(path, "line_load", k, ll)
        what = f"[[line_load]] #{k + 1}"
        q = as_rational(_need(path, "line_load", k, ll, "q"), f"{path}: {what}: q", bounded=True)
        els = _need(path, "line_load", k, ll, "elements")
        if not isinstance(els, list) or not els:
            raise InputError(f"{path}: {what}: elements must be a non-empty list of beam element numbers")
        for n in els:
            e = by_number.get(n)
            if e is None or n not in beam_nodes:
                raise InputError(f"{path}: {what}: element {n!r} is not a beam element of the model")
            # consistent nodal loads; those on fixed DOF (0) go to the support
            for d, v in zip(beam_nodes[n], fe.line_load(q, dict(e.properties)["L"]), strict=True):
                if d:
                    loads.append((d, v))
    if not elements:
        raise InputError(f"{path}: no [[chain]], [[spring]] or [[mass]]: the model is empty")
    named = {d for e in elements for d in e.dofs} | {d for d, _ in loads} | {d for ds, _ in C_parts for d in ds}
    N = N if N is not None else max(named)
    touched = {d for e in elements for d in e.dofs}
    # the first loose DOF lie within len(touched) + 10 of 1, however large N is (dofs = 10**11)
    loose = [] if len(touched) >= N else \
        [d for d in range(1, min(N, len(touched) + 10) + 1) if d not in touched][:10]
    if loose:
        raise UnknownDOFError(f"{path}: DOF {', '.join(map(str, loose[:10]))}{' ...' if len(loose) > 10 else ''} "
                              f"of 1..{N} belong to no chain, spring or mass (check the DOF numbering)")
    if load:
        if loads:
            raise InputError(f"{path}: the file has [[load]] tables and other point loads were given too")
        loads = [(_dof(path, "a load", d, N), as_rational(v, f"load on DOF {d}", bounded=True))
                 for d, v in load.items()]
    if not loads:
        raise InputError(f"{path}: no [[load]] or [[line_load]]: the structure is not excited")
    lab = tuple(labels.get(d, f"DOF {d}") for d in range(1, N + 1))
    check_labels(lab, path)  # two chains of one label: named here, with the file
    C = [([d for d in ds], Ce) for ds, Ce in C_parts]
    s = from_elements(N, elements, loads, C_parts=C, labels=lab, name=name)
    if s.f.is_zero_matrix:
        raise InputError(f"{path}: the loads add up to zero: the structure is not excited")
    check_physical(s.M, s.K, path)  # e.g. EI1 + EI2 xi < 0 somewhere makes K indefinite
    return replace(s, units=units)


def _units(path, value):
    """The model's ``units = "SI" | "US" | "none"`` (default ``"none"``: no unit names printed)."""
    try:
        return Units.of(value)
    except InvalidValueError as exc:
        raise InvalidValueError(f"{path}: {exc}") from None


def _toml_matrices(path, doc, name, digits, load, allow_outside=False):
    base = os.path.dirname(os.path.abspath(path))
    real_base = os.path.realpath(base)
    mt = doc["matrices"]
    if not isinstance(mt, dict):
        raise InputError(f"{path}: [matrices] must be a table of file names")
    unknown = sorted(set(mt) - _KEYS["matrices"])
    if unknown:
        raise InputError(f"{path}: [matrices] has unknown key(s) {', '.join(unknown)} (allowed: M, K, C, f, D)")
    other = sorted(set(doc) - {"name", "matrices", "load"})
    if other:
        raise InputError(f"{path}: with [matrices] only 'name' and [[load]] are allowed, found {', '.join(other)}")

    def read(rel, what):
        if not isinstance(rel, str):
            raise InputError(f"{path}: [matrices] {what} must be a file name, got {rel!r}")
        p = os.path.join(base, rel)
        real = os.path.realpath(p)  # symbolic links followed: a link out of the folder is outside
        if not allow_outside and os.path.commonpath([real_base, real]) != real_base:
            raise InputError(f"{path}: [matrices] {what}: {rel!r} lies outside the model's folder {base} "
                             "(pass allow_outside=True, or --allow-outside, to read it)")
        ext = os.path.splitext(p)[1].lower()
        try:
            if ext == ".mtx":
                return mmread(p)
            if ext == ".npy":
                return read_npy(p)
        except FileNotFoundError:
            raise InputError(f"{path}: [matrices] {what}: file {p} does not exist") from None
        raise InputError(f"{path}: [matrices] {what}: {rel!r} must be a .mtx or .npy file")

    arrays = {k: read(mt[k], k) for k in ("M", "K", "C", "f") if k in mt}
    Dt = mt.get("D", {})
    if not isinstance(Dt, dict):
        raise InputError(f"{path}: [matrices] D must be a table {{element number = file}}")
    D = {d_number("D_" + str(k), path): read(v, f"D.{k}") for k, v in Dt.items()}
    loads = {}
    for k, ld in enumerate(_tables(path, doc, "load")):
        ld = _table(path, "load", k, ld)
        d = _dof(path, f"[[load]] #{k + 1}", _need(path, "load", k, ld, "dof"))
        loads[d] = loads.get(d, 0) + as_rational(_need(path, "load", k, ld, "value"), f"{path}: load value")
    if load:
        if loads:
            raise InputError(f"{path}: the file has [[load]] tables and other point loads were given too")
        loads = dict(load)
    return from_matrices(arrays.get("M"), arrays.get("K"), arrays.get("f"), arrays.get("C"), D=D,
                         digits=digits, where=path, name=name, load=loads or None)

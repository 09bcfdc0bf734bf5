"""The exact structure: M, K, C, load f, DOF labels and an element table.

DOF numbers in this module's public API are the paper's, 1-based.  A
:class:`Structure` is frozen; modified copies come from its ``with_*`` methods.
"""

import re
from dataclasses import dataclass, field, replace

from sympy import QQ
from sympy.polys.matrices import DomainMatrix

from .display import Result, jsonable
from .errors import InputError, UnknownDOFError, UnknownElementError
from .rational import as_rational
from .units import Units

__all__ = ["Element", "Structure", "PROPERTIES", "check_labels"]

PROPERTIES = ("stiffness", "mass")
"""Element properties that Method 1 scales by (1 + alpha): EI, or mass per length."""


@dataclass(frozen=True, repr=False)
class Element(Result):
    """One entry of the element table.

    Attributes
    ----------
    number : int
        The element number (paper Fig. 1 numbering for the helicopter).
    dofs : tuple of int
        The element's global DOF, 1-based, in the order of its matrices' rows.
    stiffness, mass : DomainMatrix
        Base element matrices over QQ that scale with EI and with the mass per
        length.  A stiffness that does not scale with EI (the centrifugal
        stiffness of a rotor element) is not part of ``stiffness``.
    properties : tuple of (str, rational) pairs
        The element's defining values, e.g. ``(("EI1", ...), ("EI2", ...),
        ("L", ...), ("m0", ...))``; reported scaled after a design.
    kind : str
        ``"beam"`` or ``"spring"``.
    """

    number: int
    dofs: tuple
    stiffness: DomainMatrix
    mass: DomainMatrix
    properties: tuple = ()
    kind: str = "beam"

    def property_values(self, prop):
        """The defining values that scale with ``prop`` ("stiffness" or "mass")."""
        keys = {"stiffness": ("EI1", "EI2", "k"), "mass": ("m0", "m1", "m")}[prop]
        return tuple((name, v) for name, v in self.properties if name in keys and v != 0)

    def base(self, prop):
        """The base matrix that (1 + alpha) multiplies for ``prop``."""
        return self.stiffness if prop == "stiffness" else self.mass

    def _summary(self):
        props = ", ".join(f"{n}={jsonable(v, 6)['text'] if not isinstance(v, str) else v}" for n, v in self.properties)
        return f"{self.number} {self.kind} on DOF {', '.join(map(str, self.dofs))}" + (f": {props}" if props else "")

    def _row(self):
        return {"element": self.number, "kind": self.kind, "dofs": self.dofs, **dict(self.properties)}

    def to_dict(self):
        """JSON-ready: number, kind, DOF and the defining values (numbers, exact); not the matrices."""
        return {"number": self.number, "kind": self.kind, "dofs": list(self.dofs),
                "properties": {n: jsonable(v) for n, v in self.properties}}


@dataclass(frozen=True, repr=False)
class Structure(Result):
    """An undamped or damped linear structure over QQ, with its load.

    Attributes
    ----------
    M, K : DomainMatrix
        N x N mass and stiffness matrices over QQ, symmetric.
    f : DomainMatrix
        N x 1 load amplitude over QQ.
    C : DomainMatrix or None
        N x N damping matrix over QQ; ``None`` when undamped.
    labels : tuple of str
        One label per DOF, in DOF order (DOF k is ``labels[k - 1]``).
    elements : tuple of Element
        The element table, for modifications that name elements.
    name : str
        A short description.
    units : Units
        The unit system of the numbers (:class:`~antires_sym.units.Units`; a system name is
        accepted): ``"US"`` for the helicopter, ``"none"`` (no unit names printed) by default.
    """

    M: DomainMatrix
    K: DomainMatrix
    f: DomainMatrix
    C: DomainMatrix = None
    labels: tuple = None
    elements: tuple = ()
    name: str = "structure"
    units: Units = Units("none")
    _by_number: dict = field(default=None, init=False, repr=False, compare=False)
    _by_label: dict = field(default=None, init=False, repr=False, compare=False)

    def __post_init__(self):
        object.__setattr__(self, "units", Units.of(self.units))
        N = self.M.shape[0]
        for name, A in (("M", self.M), ("K", self.K), ("C", self.C)):
            if A is None:
                continue
            if A.shape != (N, N):
                raise InputError(f"{name} has shape {A.shape}, expected {(N, N)}")
            if A.domain != QQ:
                raise InputError(f"{name} must be over QQ, got {A.domain}")
            if A != A.transpose():
                raise InputError(f"{name} is not symmetric")
        if self.f.shape != (N, 1) or self.f.domain != QQ:
            raise InputError(f"the load f must be an {N} x 1 column over QQ, got {self.f.shape}")
        labels = self.labels or tuple(f"DOF {k}" for k in range(1, N + 1))
        if len(labels) != N:
            raise InputError(f"{len(labels)} DOF labels for {N} DOF")
        object.__setattr__(self, "labels", tuple(labels))
        check_labels(self.labels)
        by_number = {}
        for e in self.elements:
            if e.number in by_number:
                raise InputError(f"element number {e.number} appears twice")
            for d in e.dofs:
                if not 1 <= d <= N:
                    raise UnknownDOFError(f"element {e.number} names DOF {d}; DOF are 1..{N}")
            by_number[e.number] = e
        object.__setattr__(self, "_by_number", by_number)

    @property
    def N(self):
        """The number of DOF."""
        return self.M.shape[0]

    @property
    def damped(self):
        """True when the structure has a nonzero damping matrix."""
        return self.C is not None and not self.C.is_zero_matrix

    def dof_index(self, dof):
        """0-based index of the paper's 1-based DOF number, checked."""
        if isinstance(dof, bool) or not isinstance(dof, int) or not 1 <= dof <= self.N:
            raise UnknownDOFError(f"DOF {dof!r} is not a DOF of {self.name} (DOF are 1..{self.N})")
        return dof - 1

    def dof_number(self, dof):
        """The 1-based number of a DOF given by its number or its label.

        ``dof`` is a DOF number (int, or its text ``"7"``), checked as by
        :meth:`dof_index`, or a label of :attr:`labels` (``"1001:3"`` for
        grid 1001, component 3 of a Nastran model).

        Examples
        --------
        >>> from antires_sym.models import helicopter
        >>> s = helicopter()
        >>> s.dof_number("31"), s.dof_number(s.labels[30])
        (31, 31)
        """
        if isinstance(dof, str):
            text = dof.strip()
            if text in self._label_numbers():
                return self._label_numbers()[text]
            dof = _label_number(text)
            if dof is None:
                raise UnknownDOFError(f"DOF {text!r} is not a DOF of {self.name}: neither a DOF number "
                                      f"(1..{self.N}) nor a DOF label ({_some(self.labels)})")
        return self.dof_index(dof) + 1

    def _label_numbers(self):
        if self._by_label is None:
            object.__setattr__(self, "_by_label", {lab: k for k, lab in enumerate(self.labels, 1)})
        return self._by_label

    def element(self, number):
        """The element with this number, or :class:`UnknownElementError`."""
        try:
            return self._by_number[number]
        except (KeyError, TypeError):
            known = sorted(self._by_number)
            span = f"{known[0]}..{known[-1]}" if known else "none"
            raise UnknownElementError(
                f"element {number!r} is not an element of {self.name} (elements: {span})"
            ) from None

    def modification_matrix(self, elements, prop):
        """The paper's D restricted to the DOF it touches (Eq. 8).

        Returns ``(m, D_mm)``: the sorted 1-based DOF ``m`` the elements touch and
        the sum of their base ``prop`` matrices on those DOF.  For ``"mass"`` this
        is the base mass; Method 1 multiplies it by -w^2 for the impedance.
        """
        if prop not in PROPERTIES:
            raise InputError(f"unknown property {prop!r}; choose one of {', '.join(PROPERTIES)}")
        elems = [self.element(n) for n in elements]
        if not elems:
            raise InputError("a modification must name at least one element")
        if len(set(elements)) != len(elements):
            raise InputError(f"element list {list(elements)} names an element twice")
        m = sorted({d for e in elems for d in e.dofs})
        pos = {d: i for i, d in enumerate(m)}
        rows = [[QQ(0)] * len(m) for _ in m]
        for e in elems:
            local = e.base(prop).to_list()
            if all(v == 0 for row in local for v in row):
                raise InputError(f"element {e.number} has no {prop} to modify")
            for a, i in enumerate(e.dofs):
                for b, j in enumerate(e.dofs):
                    rows[pos[i]][pos[j]] += local[a][b]
        return tuple(m), DomainMatrix(rows, (len(m), len(m)), QQ)

    # -- the result protocol (antires_sym.display): size, labels, elements, load, units; never the matrices

    def _load_dofs(self):
        return tuple(k for k, v in enumerate(self.f.to_list_flat(), 1) if v != 0)

    def _summary(self):
        load = self._load_dofs()
        shown = ", ".join(map(str, load[:4])) + (", ..." if len(load) > 4 else "")
        return (f"{self.name!r}: {self.N} DOF, {len(self.elements)} elements, "
                f"{'damped' if self.damped else 'undamped'}, load on DOF {shown or 'none'}, units {self.units.system}")

    def _rows(self):
        from .display import property_unit

        def head(k):
            unit = property_unit(self.units, k)
            return f"{k} ({unit})" if unit else k

        return [{head(k): v for k, v in e._row().items()} for e in self.elements]

    def _repr_html_(self):
        from .display import html_table

        load = self._load_dofs()
        labels = ", ".join(self.labels[:4]) + (", ..." if self.N > 4 else "")
        head = (f"<p><b>{self.name}</b>: {self.N} DOF ({labels}), {len(self.elements)} elements, "
                f"{'damped' if self.damped else 'undamped'}; load on DOF {', '.join(map(str, load[:8]))}"
                f"{', ...' if len(load) > 8 else ''}; units: {self.units.system}</p>")
        return head + (html_table(self._rows()[:30], caption="elements" + (" (first 30)" if len(self.elements) > 30
                                                                         else "")) if self.elements else "")

    def to_dict(self):
        """JSON-ready summary: name, N, labels, elements, load (exact), damped, ``units``; not M, K, C."""
        return {"name": self.name, "N": self.N, "labels": list(self.labels), "damped": self.damped,
                "elements": [e.to_dict() for e in self.elements],
                "load": {str(k): jsonable(v) for k, v in zip(range(1, self.N + 1), self.f.to_list_flat())
                         if v != 0},
                "units": self.units.to_dict()}

    def to_frame(self):
        """The element table as a DataFrame (one row per element: number, kind, DOF, values)."""
        from .display import frame

        return frame(self._rows())

    def with_load(self, f):
        """A copy with another load column (DomainMatrix N x 1 or a sequence)."""
        if not isinstance(f, DomainMatrix):
            f = DomainMatrix([[as_rational(v, "load entry")] for v in f], (len(f), 1), QQ)
        return replace(self, f=f)

    def with_damping(self, C):
        """A copy with damping matrix C (or ``None``)."""
        return replace(self, C=C)

    def with_scaled(self, elements, prop, alpha):
        """A copy with ``prop`` of ``elements`` multiplied by (1 + alpha).

        The element table keeps its base matrices; only M or K change.  Used to
        check designs by a direct solve.
        """
        alpha = as_rational(alpha, "alpha")
        m, D = self.modification_matrix(elements, prop)
        idx = [d - 1 for d in m]
        target = self.K if prop == "stiffness" else self.M
        rows = target.to_list()
        Dl = D.to_list()
        for a, i in enumerate(idx):
            for b, j in enumerate(idx):
                rows[i][j] += alpha * Dl[a][b]
        new = DomainMatrix(rows, target.shape, QQ)
        return replace(self, K=new) if prop == "stiffness" else replace(self, M=new)


def _label_number(label):
    """The DOF number a label also reads as (``dof_number``'s reading of a text), or None.

    Only ASCII digits with an optional sign are a number: Python's ``int`` also reads ``"1_0"`` as 10
    and ``"\u0663\u0661"`` (Arabic-Indic digits) as 31, which a DOF number is not (``--dof 1_0`` is not DOF 10).
    """
    text = label.strip()
    if not _INTEGER.fullmatch(text):
        return None
    try:
        return int(text)
    except ValueError:  # beyond Python's digit limit
        return None


_INTEGER = re.compile(r"[+-]?[0-9]+")


def check_labels(labels, where=None):
    """Refuse DOF labels that name a DOF ambiguously: a label given twice, or one that reads as another DOF's number.

    :meth:`Structure.dof_number` takes a label or a number: a label used by
    two DOF would resolve to one of them silently, and a digit label such as
    ``"3"`` on DOF 1 would make ``--dof 3`` mean DOF 1 while DOF number 3 is
    another DOF.  A digit label equal to its own DOF number (``"3"`` on DOF 3)
    is no ambiguity.  Labels are compared as :meth:`Structure.dof_number`
    reads them, without surrounding blanks.

    Raises
    ------
    InputError
        Naming both DOF (and ``where``, the file, when given).

    Examples
    --------
    >>> check_labels(("a", "3", "b"))  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    antires_sym.errors.InputError: DOF label '3' is ambiguous: label '3' is DOF 2, and DOF number 3 is another DOF ...
    >>> check_labels(("1", "2", "3"))  # each its own number
    """
    at = f"{where}: " if where else ""
    N, seen = len(labels), {}
    for k, lab in enumerate(labels, 1):
        if not isinstance(lab, str):
            raise InputError(f"{at}the label of DOF {k} must be a string, got {lab!r}")
        text = lab.strip()
        if text in seen:
            j = seen[text]
            raise InputError(f"{at}DOF {j} and DOF {k} have the same label {text!r}: a DOF label must name one DOF")
        seen[text] = k
    for k, lab in enumerate(labels, 1):
        n = _label_number(lab)
        if n is not None and n != k and 1 <= n <= N:
            raise InputError(f"{at}DOF label {lab.strip()!r} is ambiguous: label {lab.strip()!r} is DOF {k}, and DOF "
                             f"number {n} is another DOF (label {labels[n - 1].strip()!r})")


def _some(labels, n=3):
    """The first few labels, for a message."""
    shown = ", ".join(repr(x) for x in labels[:n])
    return shown + (", ..." if len(labels) > n else "")

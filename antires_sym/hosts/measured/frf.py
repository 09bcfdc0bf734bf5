"""Measured frequency response functions: :class:`FRF` (one R[i, j](f)) and :class:`FRFData` (a set of them),
taken at one excitation frequency within :data:`LINE_TOLERANCE` or interpolated (package docstring).
"""

import math
from dataclasses import dataclass, field

import mpmath
from sympy import QQ, QQ_I

from ...display import Result
from ...errors import FrequencyLineError, InputError, MissingDataError
from ...rational import as_rational
from .host import _GAUSS, Receptances, _mpf

LINE_TOLERANCE = QQ(1, 10**6)
"""Relative distance within which a measured line is taken as the excitation frequency."""

KINDS = ("receptance", "mobility", "accelerance")
"""Function kinds: displacement, velocity or acceleration per unit force."""


@dataclass(frozen=True, repr=False)
class FRF(Result):
    """One measured function R[response, reference] at its frequency lines.

    Attributes
    ----------
    response, reference : str
        DOF labels (``"node:direction"``, direction 1-6 positive; a
        measurement along a negative axis is stored with its sign folded in).
    kind : str
        One of :data:`KINDS`.
    lines : tuple
        Frequency lines, Hz, exact rationals, increasing.
    values : tuple
        The ordinate at each line, as measured (QQ or QQ_I), in the data's units.
    source : str
        Where it came from (file and dataset number), for messages.
    """

    response: str
    reference: str
    kind: str
    lines: tuple
    values: tuple
    source: str = ""

    def __post_init__(self):
        if self.kind not in KINDS:
            raise InputError(f"{self.source}: unknown function kind {self.kind!r}; one of {', '.join(KINDS)}")
        if len(self.lines) != len(self.values) or not self.lines:
            raise InputError(f"{self.source}: {len(self.lines)} frequency lines for {len(self.values)} values")
        if any(b <= a for a, b in zip(self.lines, self.lines[1:])):
            raise InputError(f"{self.source}: the frequency lines are not increasing")

    def _summary(self):
        return (f"{self.kind} R[{self.response}, {self.reference}]: {len(self.lines)} lines, "
                f"{float(self.lines[0]):g}-{float(self.lines[-1]):g} Hz")

    def _rows(self):
        return [{"Hz": f, "value": complex(float(v.x), float(v.y)) if hasattr(v, "y") else v}
                for f, v in zip(self.lines, self.values)]

    def to_dict(self):
        """JSON-ready: the DOF, kind and the lines (exact); values as re/im numbers."""
        from ...display import jsonable

        def val(v):
            return {"re": jsonable(v.x), "im": jsonable(v.y)} if hasattr(v, "y") else jsonable(v)

        return {"response": self.response, "reference": self.reference, "kind": self.kind, "source": self.source,
                "lines": jsonable(list(self.lines)), "values": [val(v) for v in self.values]}

    def receptance(self, value, w):
        """The receptance at w from one ordinate of this function (explicit conversion)."""
        if self.kind == "receptance":
            return value
        if self.kind == "accelerance":  # H_a = -w^2 R
            return -value / (w * w)
        v = value if isinstance(value, _GAUSS) else QQ_I(value, 0)
        return QQ_I(v.y / w, -v.x / w)  # H_v = i w R  ->  R = -i H_v / w


@dataclass(frozen=True, repr=False)
class FRFData(Result):
    """Measured FRFs R[i, j](f): the model-free host's data, at every line.

    Attributes
    ----------
    functions : tuple of FRF
    name : str
    conversion : str
        How the values became rationals ("decimal text, exact", "binary
        doubles, exact", "binary doubles rounded to 12 digits").
    units : Units
        The data's unit system (a UFF file's dataset 164: ``"SI"`` or ``"US"``; ``"none"`` when not declared).
    """

    functions: tuple
    name: str = "measured FRFs"
    conversion: str = "exact"
    _by_pair: dict = field(default=None, init=False, repr=False, compare=False)
    units: object = None

    def _summary(self):
        kinds = sorted({f.kind for f in self.functions})
        return f"{self.name!r}: {len(self.functions)} functions ({', '.join(kinds)}), units {self.units.system}"

    def _rows(self):
        return [{"response": f.response, "reference": f.reference, "kind": f.kind, "lines": len(f.lines),
                 "from (Hz)": f.lines[0], "to (Hz)": f.lines[-1], "source": f.source} for f in self.functions]

    def to_dict(self):
        return {"name": self.name, "conversion": self.conversion, "units": self.units.to_dict(),
                "functions": [f.to_dict() for f in self.functions]}

    def __post_init__(self):
        from ...units import Units

        object.__setattr__(self, "units", Units.of(self.units))
        by = {}
        for fn in self.functions:
            key = (fn.response, fn.reference)
            if key in by:
                raise InputError(f"{self.name}: R[{key[0]}, {key[1]}] is given twice ({by[key].source} and "
                                 f"{fn.source})")
            by[key] = fn
        if not by:
            raise MissingDataError(f"{self.name}: no frequency response functions")
        object.__setattr__(self, "_by_pair", by)

    @property
    def dofs(self):
        """Every DOF label of the data (responses and references), sorted by (node, direction).

        The 1-based DOF numbers of the data (``--dof 3``) index this tuple.
        """
        return tuple(sorted({d for key in self._by_pair for d in key}, key=_label_key))

    @property
    def pairs(self):
        """The measured (response, reference) pairs."""
        return tuple(self._by_pair)

    def function(self, response, reference):
        return self._by_pair.get((response, reference))

    @classmethod
    def from_structure(cls, structure, ws, *, dofs=None, references=None, kind="receptance"):
        """Exact "measurements" of a model: R[i, j] at the frequencies ``ws`` (rad/s).

        For tests and examples: the lines are w / (2 pi) rounded to 12
        significant digits (as a file would store them), the values the exact
        receptances (times i w or -w^2 for ``kind`` mobility or accelerance)
        at the exact w.  ``dofs`` (1-based, default all) are the responses,
        ``references`` (default ``dofs``) the references; labels are the DOF
        numbers as text.
        """
        from ...impedance import Receptance

        dofs = tuple(dofs or range(1, structure.N + 1))
        references = tuple(references or dofs)
        ws = [as_rational(w, "w", positive=True) for w in ws]
        lines = tuple(_hz(w) for w in ws)
        cols = {}
        for w in ws:
            R = Receptance(structure, w).columns(references).to_list()
            cols[w] = R
        fns = []
        for i in dofs:
            for c, j in enumerate(references):
                vals = []
                for w in ws:
                    v = cols[w][i - 1][c]
                    vals.append(v if kind == "receptance" else -v * w * w if kind == "accelerance"
                                else QQ_I(0, v * w))
                fns.append(FRF(str(i), str(j), kind, lines, tuple(vals), f"{structure.name} R[{i},{j}]"))
        return cls(tuple(fns), name=f"receptances of {structure.name}", conversion="exact (synthesised)")

    def at(self, w, *, interpolate=None):
        """The receptances at the excitation frequency w (rad/s): :class:`Receptances`.

        Raises
        ------
        FrequencyLineError
            A function has no line within :data:`LINE_TOLERANCE` of
            w / (2 pi) and ``interpolate`` is None (or w / (2 pi) is outside
            its lines for "linear").
        """
        w = as_rational(w, "excitation frequency w", positive=True)
        if interpolate not in (None, "nearest", "linear"):
            raise InputError(f"interpolate must be None, 'nearest' or 'linear', got {interpolate!r}")
        with mpmath.workdps(40):
            f_star = mpmath.mpf(int(w.numerator)) / int(w.denominator) / (2 * mpmath.pi)
        entries, where, offline = {}, {}, {}
        for key, fn in self._by_pair.items():
            try:
                v, note = _value_at(fn, f_star, interpolate, w)
            except FrequencyLineError as exc:  # raised again if a design needs this entry
                offline[key] = str(exc)
                continue
            entries[key] = fn.receptance(v, w)
            where[key] = note
        if not entries:
            raise FrequencyLineError(next(iter(offline.values())))
        return Receptances(w, entries, self.dofs, self.name, where, self.conversion, offline, self, interpolate)


def _hz(w):
    """w / (2 pi) rounded to 12 significant digits, exactly (a file's frequency line)."""
    with mpmath.workdps(30):
        f = mpmath.mpf(int(w.numerator)) / int(w.denominator) / (2 * mpmath.pi)
        return as_rational(mpmath.nstr(f, 12, min_fixed=-math.inf, max_fixed=math.inf))


def _value_at(fn, f_star, interpolate, w):
    """(ordinate, (line Hz or None, relative distance)) of ``fn`` at f_star Hz."""
    with mpmath.workdps(40):
        dist = [abs(_mpf(f) - f_star) / f_star for f in fn.lines]
        n = min(range(len(dist)), key=dist.__getitem__)
        tol = _mpf(LINE_TOLERANCE)
        if dist[n] <= tol or interpolate == "nearest":
            return fn.values[n], (fn.lines[n], dist[n])
        if interpolate == "linear":
            fq = as_rational(mpmath.nstr(f_star, 30, min_fixed=-math.inf, max_fixed=math.inf))
            k = next((k for k in range(len(fn.lines) - 1) if fn.lines[k] <= fq <= fn.lines[k + 1]), None)
            if k is not None:
                t = (fq - fn.lines[k]) / (fn.lines[k + 1] - fn.lines[k])
                return fn.values[k] * (1 - t) + fn.values[k + 1] * t, (None, mpmath.mpf(0))
            raise FrequencyLineError(
                f"{fn.source}: w = {w} rad/s is f = {mpmath.nstr(f_star, 10)} Hz, outside the lines "
                f"{fn.lines[0]} .. {fn.lines[-1]} Hz of R[{fn.response}, {fn.reference}]: no linear interpolation")
        raise FrequencyLineError(
            f"{fn.source}: w = {w} rad/s is f = {mpmath.nstr(f_star, 10)} Hz, not a measured line of "
            f"R[{fn.response}, {fn.reference}]: the nearest line is {mpmath.nstr(_mpf(fn.lines[n]), 10)} Hz "
            f"(relative distance {mpmath.nstr(dist[n], 3)} > {mpmath.nstr(tol, 2)}); choose --omega on a line "
            "(2 pi f) or say how to interpolate (--interpolate nearest|linear)")


def _label_key(label):
    try:
        return (0, tuple(int(x) for x in label.split(":")), label)
    except ValueError:
        return (1, (), label)

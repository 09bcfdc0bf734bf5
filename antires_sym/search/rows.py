"""The rows of a search and their written forms: JSON Lines, CSV, the checkpoints' records, the ranking.

A :class:`Row` is one (candidate, target, root); :meth:`Row.to_record` is
what the checkpoints and ``results.*`` files hold (numbers as decimal text,
read back exactly by :meth:`Row.from_dict`); :class:`SearchResult` holds every
row of a search in the canonical order and ranks them.
"""

import builtins
import csv
import hashlib
import io
import json
from dataclasses import dataclass, field

import mpmath

from .._numbers import decimal_text
from ..display import Result
from ..errors import InputError
from .candidates import Candidate

__all__ = ["CSV_FIELDS", "RANKS", "RESULTS", "Row", "SearchResult", "model_digest"]

RANKS = ("change", "margin", "sensitivity")
"""Ranking keys of :meth:`SearchResult.ranked`."""


# -- rows -----------------------------------------------------------------------------------

@dataclass(frozen=True, repr=False)
class Row(Result):
    """One (candidate, target, root) of a search.

    ``value`` is the root (decimal text of ``dps`` digits; ``a + bj`` when
    complex), ``cls`` its class (:data:`~antires_sym.response.CLASSES`),
    ``designed`` the designed values ``((name, text), ...)`` of a realizable
    antiresonance, ``sensitivity`` its dp/dw (text; ``"inf"`` for a multiple
    root), ``margin`` the distance in % of w to the nearest natural frequency
    of the modified structure and ``resonance`` that frequency (rad/s).  A
    (candidate, target) without roots has ``root = None`` and a ``note``.
    """

    point: int
    candidate: int
    kind: str
    name: str
    dof: int
    w: str
    Omega: str = None
    elements: tuple = ()
    property: str = None
    root: int = None
    value: str = None
    cls: str = None
    realizable: bool = False
    multiplicity: int = None
    radius: str = None
    designed: tuple = ()
    sensitivity: str = None
    margin: str = None
    resonance: str = None
    note: str = ""
    in_band: str = None
    """With avoidance bands: the number of natural frequencies of the design in them (exact Sturm count, text;
    ``"undecided"`` at a band edge), None without bands."""

    @builtins.property  # the field `property` shadows the builtin here
    def param(self):
        return "alpha" if self.kind == "modification" else "beta"

    def _summary(self):
        what = f"{self.param} = {self.value} {self.cls}" if self.value is not None else self.note
        return f"{self.name}, DOF {self.dof} at w = {self.w}: {what}"

    def _row(self):
        return self.to_record()

    def to_dict(self):
        """JSON-ready, every number a JSON number (:func:`~antires_sym._numbers.numbers_in`: ``value``,
        ``text``, ``exact``); the keys of ``antires search --json``'s ``results``."""
        from .._numbers import numbers_in

        return numbers_in(self.to_record())

    def to_record(self):
        """The row as written to the checkpoints and ``results.*`` files: numbers as their decimal text
        (read back exactly by :meth:`from_dict`)."""
        out = {"point": self.point, "candidate": self.candidate, "kind": self.kind}
        if self.kind == "modification":
            out.update(elements=list(self.elements), property=self.property)
        else:
            out["appendant"] = self.name
        out.update(dof=self.dof, w=self.w, Omega=self.Omega, parameter=self.param, root=self.root,
                   value=self.value, **{"class": self.cls}, realizable=self.realizable,
                   multiplicity=self.multiplicity, radius=self.radius, designed=dict(self.designed),
                   sensitivity=self.sensitivity, margin=self.margin, resonance=self.resonance, note=self.note)
        if self.in_band is not None:
            out["in_band"] = self.in_band
        return out

    @classmethod
    def from_dict(cls, d):
        """The inverse of :meth:`to_record` (rows read back from a checkpoint)."""
        modification = d["kind"] == "modification"
        els = tuple(d.get("elements") or ())
        name = _method1_name(els, d["property"]) if modification else d["appendant"]
        row = cls(d["point"], d["candidate"], d["kind"], name, d["dof"], d["w"], d.get("Omega"), els,
                  d.get("property"), d["root"], d["value"], d["class"], d["realizable"], d["multiplicity"],
                  d["radius"], tuple(d["designed"].items()), d["sensitivity"], d["margin"], d["resonance"],
                  d["note"], d.get("in_band"))
        # a row is trusted only if it reads back exactly as written: an unknown, missing or renamed key
        # (even one whose value would default to the same null) marks the batch as damaged
        if row.to_record() != d:
            raise ValueError(f"the row does not read back as written (keys {sorted(d)})")
        return row

    @builtins.property  # the field `property` shadows the builtin here
    def order(self):
        """The canonical order: (target point, candidate, DOF, root)."""
        return (self.point, self.candidate, self.dof, -1 if self.root is None else self.root)


def _method1_name(elements, prop):
    return Candidate(0, "modification", tuple(elements), prop).name


CSV_FIELDS = ("point", "candidate", "kind", "elements", "property", "appendant", "dof", "w", "Omega",
              "parameter", "root", "value", "class", "realizable", "multiplicity", "radius", "designed",
              "sensitivity", "margin", "resonance", "note", "in_band")
"""Columns of ``results.csv`` (``elements`` space-separated, ``designed`` as ``name=value;...``)."""


RESULTS = ("results.jsonl", "results.csv")
"""The files a search with ``out=DIR`` writes there once complete (every row, canonical order)."""


def _csv_row(row):
    d = row.to_record()
    d["elements"] = " ".join(str(e) for e in row.elements)
    d["designed"] = ";".join(f"{k}={v}" for k, v in row.designed)
    return {k: ("" if d.get(k) is None else d.get(k)) for k in CSV_FIELDS}



@dataclass(frozen=True, repr=False)
class SearchResult(Result):
    """Every row of a search (canonical order), what was searched and how it ran.

    ``report`` is the executor's :class:`~antires_sym.executor.RunReport`
    (``complete`` False after an interruption: ``rows`` then hold the
    finished batches).
    """

    rows: tuple
    candidates: tuple
    dofs: tuple
    points: tuple
    report: object = None
    dps: int = 15
    parameters: dict = field(default=None, compare=False)
    units: object = field(default=None, compare=False)
    """The searched structure's :class:`~antires_sym.units.Units` (the designed values' units)."""

    def ranked(self, by="change"):
        """The realizable antiresonances, best first.

        ``by="change"``: least |alpha| (Method 1) or least beta (appendants);
        ``"margin"``: widest margin to the nearest resonance first;
        ``"sensitivity"``: least |dp/dw| first.  Rows without the key go last;
        ties keep the canonical order.  With avoidance bands (``search(avoid=...)``)
        a design with a natural frequency in a band (``in_band`` not ``"0"``) is left out.
        """
        if by not in RANKS:
            raise InputError(f"unknown ranking {by!r}; choose from {', '.join(RANKS)}")
        good = [r for r in self.rows if r.cls == "antiresonance" and r.in_band in (None, "0")]
        with mpmath.workdps(self.dps + 10):
            def key(r):
                if by == "change":
                    v = abs(mpmath.mpf(r.value))
                elif by == "margin":
                    v = None if r.margin is None else -mpmath.mpf(r.margin)
                else:
                    v = None if r.sensitivity is None else abs(mpmath.mpf(r.sensitivity))
                return (v is None, v if v is not None else 0, r.order)
            return sorted(good, key=key)

    def _summary(self):
        good = sum(r.cls == "antiresonance" for r in self.rows)
        return (f"{len(self.candidates)} candidates x {len(self.dofs)} DOF x {len(self.points)} points: "
                f"{len(self.rows)} rows, {good} realizable antiresonances")

    def _rows(self, by="change", top=20):
        """The ranking (best first, ``top`` rows): name, DOF, w, value, margin, sensitivity, designed values."""
        from ..display import cell, property_unit
        from ..units import Units

        units = self.units if self.units is not None else Units("none")
        out = []
        for i, r in enumerate(self.ranked(by)[:top], 1):
            designed = []
            for n, v in r.designed:
                unit = property_unit(units, str(n).split(" ")[0])
                designed.append(f"{n} = {cell(_number(v))}" + (f" {unit}" if unit else ""))
            out.append({"rank": i, "candidate": r.name, "dof": r.dof, "w (rad/s)": _number(r.w),
                        "parameter": r.param, "value": _number(r.value), "margin %": _number(r.margin),
                        "resonance (rad/s)": _number(r.resonance), "dp/dw": _number(r.sensitivity),
                        "designed": "; ".join(designed)})
        return out

    def to_frame(self, by="change"):
        """Every realizable antiresonance, ranked ``by`` (pandas DataFrame)."""
        from ..display import frame

        return frame(self._rows(by, top=None))

    def to_dict(self):
        """JSON-ready: what was searched, every row (as :meth:`Row.to_dict`)."""
        return {"candidates": len(self.candidates), "dofs": list(self.dofs), "points": len(self.points),
                "dps": self.dps, "rows": [r.to_dict() for r in self.rows]}

    def plot(self, ax=None, by="change", top=15, **kwargs):
        """The ranking as horizontal bars (:func:`antires_sym.plots.search_ranking`)."""
        from ..plots import search_ranking

        return search_ranking(self, ax=ax, by=by, top=top, **kwargs)

    def to_jsonl(self):
        """Every row as JSON Lines, canonical order."""
        return "".join(json.dumps(r.to_record()) + "\n" for r in self.rows)

    def to_csv(self):
        """Every row as CSV (:data:`CSV_FIELDS`), canonical order."""
        buf = io.StringIO()
        wr = csv.DictWriter(buf, fieldnames=CSV_FIELDS, lineterminator="\n")
        wr.writeheader()
        for r in self.rows:
            wr.writerow(_csv_row(r))
        return buf.getvalue()


def _number(text):
    """A row's decimal or "p/q" text as a number (:class:`~antires_sym._numbers.Real`, exact for p/q)."""
    from fractions import Fraction

    from .._numbers import Real

    if text is None or text == "":
        return None
    try:
        if "/" in str(text):
            q = Fraction(str(text))
            return Real(decimal_text(q, 15), exact=q)
        return Real(str(text))
    except (ValueError, ZeroDivisionError, TypeError):
        return str(text)


def model_digest(structure):
    """A digest of a structure's exact data (M, K, C, f, element table), for checkpoints."""
    h = hashlib.sha256()
    for A in (structure.M, structure.K, structure.C, structure.f):
        h.update(b"|" if A is None else repr(A.to_list()).encode())
    for e in structure.elements:
        h.update(repr((e.number, e.dofs, e.kind, e.properties)).encode())
    return h.hexdigest()[:32]


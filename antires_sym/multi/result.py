"""What :func:`~.solve.solve` returns: one certified design (:class:`Solution`) and the table (:class:`SolveResult`)."""

from dataclasses import dataclass, field

import mpmath

from ..display import Result, jsonable, property_unit


@dataclass(frozen=True, repr=False)
class Solution(Result):
    """One real solution (design) of the system, certified.

    Attributes
    ----------
    values : tuple of Real
        The parameters to ``dps`` significant digits, in group order: mpmath numbers
        (:class:`~antires_sym._numbers.Real`) whose ``.text`` is the decimal (``str(v)`` too).
    balls : tuple of flint.arb
        Enclosures of the parameters (from the exact class of the solution).
    radius : mpmath.mpf
        Rigorous bound on |values[i] - p_i| for every i.
    cls : str
        ``"realizable"``, ``"non-realizable"`` or ``"spurious"``.
    reason : str
        Why it is not realizable (the bound it violates, or the Delta that vanishes).
    certified : bool
        A Krawczyk box proves it is the only solution in ``box``.
    box : tuple of flint.arb or None
    degree : int
        The degree of its class (the number of conjugate solutions it stands for).
    cost : flint.arb or None
        The design's cost (under-determined systems).
    margins : Spillover or None
        Natural frequencies of the modified structure near each target (realizable designs).
    designed : tuple
        Per group, the designed property values.
    """

    values: tuple
    balls: tuple
    radius: object
    cls: str
    reason: str = ""
    certified: bool = False
    box: tuple = None
    degree: int = 1
    cost: object = None
    margins: object = None
    designed: tuple = ()
    modes: tuple = ()
    """Per resonance target: (W, j), the design's natural frequency at W is the j-th (1 = lowest, rigid-body
    modes included), counted exactly (Sturm; :mod:`.resonance`)."""
    in_bands: tuple = ()
    """Per avoidance band: (LO, HI, n), n natural frequencies of the design in [LO, HI], counted exactly."""

    @property
    def realizable(self):
        return self.cls == "realizable"

    @property
    def rejected(self):
        """True when the spill-over band rejects this design, or a natural frequency lies in an avoidance band."""
        return (self.margins is not None and self.margins.rejected) or any(n for _, _, n in self.in_bands)

    @property
    def reject_reason(self):
        """Why :attr:`rejected` ("" when not)."""
        if self.margins is not None and self.margins.rejected:
            return self.margins.reason
        bad = [f"{n} natural frequenc{'y' if n == 1 else 'ies'} in {lo}..{hi} rad/s" for lo, hi, n in self.in_bands
               if n]
        return "rejected: " + "; ".join(bad) if bad else ""

    def value(self, i, dps=None):
        """Parameter i (0-based) as an mpmath number (at the precision of ``values``)."""
        with mpmath.workdps(dps or len(self.values[i].text) + 5):
            return mpmath.mpf(self.values[i].text)

    @property
    def texts(self):
        """The values as decimal text (what ``values`` held before they were numbers)."""
        return tuple(v.text for v in self.values)

    def _summary(self):
        return f"{self.cls} ({', '.join(self.texts)})" + (" rejected" if self.rejected else "")

    def _row(self):
        row = {f"p{i + 1}": v for i, v in enumerate(self.values)}
        row.update({"class": self.cls, "cost": None if self.cost is None else _arb_mid(self.cost),
                    "radius": self.radius, "certified": self.certified,
                    "margin %": None if self.margins is None else self.margins.worst.percent_float,
                    "rejected": self.rejected, "reason": self.reason or (self.margins.reason if self.rejected else "")})
        return row

    def to_dict(self):
        return jsonable({k: v for k, v in self._row().items()})


@dataclass(frozen=True, repr=False)
class SolveResult(Result):
    """Everything :func:`solve` found.

    Attributes
    ----------
    groups : tuple of Group
    targets : tuple of Target
    system : str
        ``"square"``, ``"under"`` or ``"over"``.
    responses : dict
        {w: MultiResponse}.
    equations : tuple of fmpq_mpoly
        The target equations (cancelled numerators), in target order.
    complex_solutions : int
        Distinct complex solutions of the system solved (square: the targets'
        system; over: the common solutions; under: the critical points).
    bound, bezout : int
        Multi-homogeneous and total-degree Bezout bounds of the system solved.
    solutions : tuple of Solution
        Every real solution, sorted by class (realizable first) then value.
    least_cost : Solution or None
        Under-determined: the realizable, not rejected, critical point of least cost.
    common : bool or None
        Over-determined: whether a common solution exists off every Delta = 0
        (decided exactly; the spurious points where Delta and every numerator
        at one w vanish are common to all targets at that w, and do not count).
    notes : tuple of str
    cost : Cost or None
    band : QQ or None
    dps : int
    """

    groups: tuple
    targets: tuple
    system: str
    responses: dict
    equations: tuple
    complex_solutions: int
    bound: int
    bezout: int
    solutions: tuple
    least_cost: object = None
    common: object = None
    notes: tuple = ()
    cost: object = None
    band: object = None
    dps: int = 30
    model: str = ""
    elimination: object = field(default=None, repr=False, compare=False)
    timings: dict = field(default_factory=dict, repr=False, compare=False)
    """CPU seconds per stage: response, elimination, certification, spillover (and sturm: the counts of
    resonance targets and avoidance bands, when there are any)."""
    resonances: tuple = ()
    """The resonance targets (:class:`~antires_sym.multi.targets.ResonanceTarget`)."""
    avoid: tuple = ()
    """The avoidance bands (LO, HI), rad/s."""
    infimum: object = None
    """Under-determined with avoidance bands: a design on a band edge cheaper than :attr:`least_cost`
    (the infimum over the designs free of the bands, not attained), or None."""
    units: object = field(default=None, compare=False)
    """The model's :class:`~antires_sym.units.Units`: the designed values' units."""

    def _units(self):
        from ..units import Units

        return self.units if self.units is not None else Units("none")

    @property
    def params(self):
        return tuple(g.name for g in self.groups)

    @property
    def designs(self):
        """The realizable solutions the band does not reject."""
        return tuple(s for s in self.solutions if s.realizable and not s.rejected)

    def to_dict(self):
        """JSON-ready, every number a JSON number with its text (:func:`~antires_sym._numbers.numbers_in`):
        the keys of ``antires solve --json``."""
        from .._numbers import numbers_in

        def sol(s):
            out = {"values": list(s.texts), "radius": mpmath.nstr(s.radius, 3), "class": s.cls,
                   "realizable": s.realizable, "certified": s.certified, "degree": s.degree,
                   "box": [b.str(8, radius=True) for b in s.box] if s.box else None,
                   "margins": s.margins.to_dict() if s.margins is not None else None,
                   "rejected": s.rejected,
                   "designed": [{"parameter": g.name, "what": str(what), "name": n, "base": str(base),
                                 "value": _num(v, self.dps), "unit": property_unit(self._units(), n)}
                                for g, rows in zip(self.groups, s.designed) for what, n, base, v in rows]}
            if s.reason:
                out["reason"] = s.reason
            if s.rejected:
                out["reason"] = s.reject_reason
            if s.modes:
                out["modes"] = [{"w": str(w), "mode": j} for w, j in s.modes]
            if s.in_bands:
                out["in_bands"] = [{"band": [str(lo), str(hi)], "count": n} for lo, hi, n in s.in_bands]
            if s.cost is not None:
                out["cost"] = s.cost.str(12, radius=False)
            return out

        out = {"model": self.model, "parameters": [g.to_dict() for g in self.groups],
               "targets": [t.to_dict() for t in self.targets], "system": self.system,
               "complex_solutions": self.complex_solutions,
               "real_solutions": len(self.solutions), "bound": self.bound, "bezout": self.bezout,
               "dps": self.dps, "band": None if self.band is None else str(self.band),
               "cost": None if self.cost is None else {"kind": self.cost.kind,
                                                       "coefficients": [str(c) for c in self.cost.coefficients]},
               "solutions": [sol(s) for s in self.solutions], "notes": list(self.notes),
               "units": self._units().to_dict()}
        if self.resonances:
            out["resonances"] = [str(r.w) for r in self.resonances]
        if self.avoid:
            out["avoid"] = [[str(lo), str(hi)] for lo, hi in self.avoid]
        if self.system == "under":
            out["least_cost"] = None if self.least_cost is None else self.solutions.index(self.least_cost)
            if self.infimum is not None:
                out["infimum"] = sol(self.infimum)
        if self.system == "over":
            out["common_solution"] = self.common
        return numbers_in(out)

    # -- the result protocol (antires_sym.display): the CLI's solve table in Python --

    def _change(self, s):
        """The squared distance of a solution from no change (alpha = 0, beta = 1), for sorting."""
        return sum((float(b.mid()) - (0.0 if g.kind == "alpha" else 1.0)) ** 2 for g, b in zip(self.groups, s.balls))

    def ranked(self):
        """The solutions best first: realizable and not rejected, then by cost (the least-cost
        criterion when one is given, else the distance from no change), then the others."""
        def key(s):
            cost = float(s.cost.mid()) if s.cost is not None else self._change(s)
            return (not s.realizable, s.rejected, {"realizable": 0, "non-realizable": 1}.get(s.cls, 2), cost)

        return tuple(sorted(self.solutions, key=key))

    def _summary(self):
        return (f"{self.system} system in {', '.join(self.params)} for DOF "
                f"{', '.join(str(t.dof) for t in self.targets)}: {len(self.solutions)} real solutions, "
                f"{len(self.designs)} designs")

    def _rows(self):
        rows = []
        units = self._units()
        for s in self.ranked():
            row = {g.name: v for g, v in zip(self.groups, s.values)}
            for values in s.designed:
                for what, n, _base, v in values:
                    unit = property_unit(units, n)
                    where = f"element {what}" if str(what).isdigit() else str(what)
                    row[f"{n} of {where}" + (f" ({unit})" if unit else "")] = v
            row.update({"class": s.cls, "cost": None if s.cost is None else _arb_mid(s.cost),
                        "change": self._change(s), "certified": s.certified,
                        "margin %": None if s.margins is None else s.margins.worst.percent_float,
                        "rejected": s.rejected, "reason": s.reason or (s.margins.reason if s.rejected else "")})
            rows.append(row)
        return rows

    def plot(self, ax=None, **kwargs):
        """The zero curves in the plane of two parameters (:func:`antires_sym.plots.zero_curves`)."""
        from ..plots import zero_curves

        return zero_curves(self, ax=ax, **kwargs)


def _arb_mid(b):
    return mpmath.mpf(b.mid().str(20, radius=False)) if hasattr(b, "mid") else b


def _num(v, dps):
    if isinstance(v, mpmath.mpf):
        return mpmath.nstr(v, dps)
    return str(v)

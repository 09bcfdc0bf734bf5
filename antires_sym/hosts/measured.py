"""Measured receptances as the host of Methods 2 and 3: model-free design from FRFs.

Methods 2 and 3 need of the host only receptances: R f (the response to the
load) and the columns R[:, B] of the boundary DOF B (paper Eqs. 24-25, 38),
which is exactly what a vibration test measures.  :class:`MeasuredReceptance`
is the engine's host protocol (:func:`antires_sym.methods.appendant.is_host`) over
measured data: ``host.w``, ``host.response()`` = R f, ``host.columns(dofs)`` =
R[:, dofs] and ``host.structure`` (N, DOF labels, ``dof_index``), so that
:func:`~antires_sym.methods.appendant.couple` (Method 2) and
:class:`~antires_sym.methods.design.Design` (Method 3) run on it unchanged, exactly.

The data
--------
:class:`FRFData` holds measured functions R[i, j](f) (response DOF i,
reference DOF j, frequency lines f in Hz), each a receptance, mobility or
accelerance (read by :func:`antires_sym.io.load_frf`).  :meth:`FRFData.at`
takes them at one excitation frequency w (rad/s): the line nearest to
f = w / (2 pi) within a relative ``LINE_TOLERANCE`` (1e-6: files store Hz to
a few digits), else a :class:`~antires_sym.errors.FrequencyLineError` (when a
design needs that function) unless ``interpolate`` says how ("nearest": that line anyway; "linear": linear in f
between the two lines around w / (2 pi), at that frequency rounded to 30
digits).  Mobility H_v = i w R and accelerance H_a = -w^2 R are converted to
receptance explicitly, R = H_v / (i w) = -H_a / w^2, at the design w: the
data are *taken as* the receptances at w, which is the approximation a line
at a distance d (reported) from w / (2 pi) makes.

Exactness, stated honestly
--------------------------
The design is exact *for the data as given*: every value is an exact
rational (decimal text read exactly; a binary double converted exactly, or
rounded to ``digits`` significant digits first), and Methods 2 and 3 run on
them in exact arithmetic.  The data themselves carry measurement error.
:func:`data_sensitivity` gives, for each design, the first-order effect of a
relative error in the data: a relative error eps in every entry used moves
the design's beta (or the coupled response x_k) by at most kappa * eps
relative (the sum over entries of abs(d beta / d R_ij) abs(R_ij) / abs(beta)).

Missing entries raise :class:`~antires_sym.errors.MissingDataError` listing
every missing R[i, j]; reciprocity R[i, j] = R[j, i] (a linear, passive,
reciprocal structure) fills a missing entry only when asked
(``reciprocity=True``).

Examples
--------
>>> from antires_sym.models.chain import beam_chain
>>> from antires_sym.methods.appendant import absorber, couple
>>> from antires_sym.impedance import Receptance
>>> s = beam_chain(2)
>>> data = FRFData.from_structure(s, [60], dofs=(1, 3))     # "measured": exact, at 60 rad/s
>>> host = data.at(60).host(load={"3": 1})
>>> host.structure.labels
('1', '3')
>>> r = couple(host, [absorber(1, 3600, 1)])
>>> r.x[host.structure.dof_number("1") - 1]
0
>>> model = couple(Receptance(s, 60), [absorber(1, 3600, 1)])
>>> r.x[1] == model.x[2]                                    # DOF 3: the same exact number
True
"""

import math
from dataclasses import dataclass, field

import mpmath
from sympy import QQ, QQ_I
from sympy.polys.matrices import DomainMatrix

from ..display import Result
from ..errors import FrequencyLineError, InputError, MissingDataError, NotSupportedError, UnknownDOFError
from ..rational import as_rational

__all__ = ["FRF", "FRFData", "Receptances", "MeasuredDOFs", "MeasuredReceptance", "data_sensitivity",
           "several_data_sensitivity", "DataSensitivity", "LINE_TOLERANCE", "KINDS"]

LINE_TOLERANCE = QQ(1, 10**6)
"""Relative distance within which a measured line is taken as the excitation frequency."""

KINDS = ("receptance", "mobility", "accelerance")
"""Function kinds: displacement, velocity or acceleration per unit force."""

_GAUSS = type(QQ_I(0, 1))


def _is_complex(v):
    return isinstance(v, _GAUSS) and v.y != 0


def _real(v):
    return v.x if isinstance(v, _GAUSS) else v


def _mpc(v):
    if isinstance(v, _GAUSS):
        return mpmath.mpc(_mpf(v.x), _mpf(v.y))
    return _mpf(v)


def _mpf(q):
    return mpmath.mpf(int(q.numerator)) / int(q.denominator)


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
        from ..display import jsonable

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
        from ..units import Units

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
        from ..impedance import Receptance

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


@dataclass(frozen=True, repr=False)
class Receptances(Result):
    """The measured receptance entries R[i, j] at one excitation frequency w.

    Attributes
    ----------
    w : QQ
        rad/s.
    entries : dict
        ``{(response, reference): R}`` exact (QQ or QQ_I).
    dofs : tuple of str
        Every DOF label of the data (the numbering users give, 1-based).
    name : str
    lines : dict
        ``{(response, reference): (line in Hz or None when interpolated,
        relative distance to w / (2 pi))}``.
    conversion : str
    offline : dict
        ``{(response, reference): why}`` for the measured functions without a
        line at w: a design that needs one raises
        :class:`~antires_sym.errors.FrequencyLineError` with that reason.
    """

    w: object
    entries: dict
    dofs: tuple
    name: str = "measured FRFs"
    lines: dict = None
    conversion: str = "exact"
    offline: dict = field(default_factory=dict)
    origin: object = None
    """The :class:`FRFData` these were taken from (for :meth:`MeasuredReceptance.at`)."""
    interpolate: str = None

    def _summary(self):
        return f"{self.name!r} at w = {self.w} rad/s: {len(self.entries)} entries on {len(self.dofs)} DOF"

    def _rows(self):
        rows = []
        for (i, j), v in self.entries.items():
            line = (self.lines or {}).get((i, j))
            rows.append({"response": i, "reference": j,
                         "R": complex(float(v.x), float(v.y)) if hasattr(v, "y") else v,
                         "line (Hz)": None if line is None else line[0],
                         "distance": None if line is None else line[1]})
        return rows

    def to_dict(self):
        from ..display import jsonable

        def val(v):
            return {"re": jsonable(v.x), "im": jsonable(v.y)} if hasattr(v, "y") else jsonable(v)

        return {"w": jsonable(self.w), "name": self.name, "dofs": list(self.dofs),
                "entries": [{"response": i, "reference": j, "R": val(v)} for (i, j), v in self.entries.items()],
                "offline": {f"{i},{j}": why for (i, j), why in self.offline.items()}}

    def check_lines(self, pairs):
        """FrequencyLineError if a measured pair that would give one of ``pairs`` has no line at w."""
        for p in pairs:
            for q in (p, p[::-1]):
                if q in self.offline and q not in self.entries:
                    raise FrequencyLineError(self.offline[q])

    @property
    def complex(self):
        """True when an entry has a nonzero imaginary part (damped data)."""
        return any(_is_complex(v) for v in self.entries.values())

    def entry(self, i, j, reciprocity=False):
        """R[i, j] (labels), using R[j, i] when missing and ``reciprocity``; None when absent."""
        v = self.entries.get((i, j))
        if v is None and reciprocity:
            v = self.entries.get((j, i))
        return v

    def source(self, i, j, reciprocity=False):
        """The measured pair that gives R[i, j]: (i, j), or (j, i) by reciprocity, or None."""
        if (i, j) in self.entries:
            return (i, j)
        if reciprocity and (j, i) in self.entries:
            return (j, i)
        return None

    def label(self, dof):
        """The label of a DOF given by its number in :attr:`dofs` (1-based) or by its label."""
        text = str(dof).strip()
        if text in self.dofs:
            return text
        try:
            k = int(text)
        except ValueError:
            raise UnknownDOFError(f"DOF {text!r} is not a DOF of {self.name} (DOF: 1..{len(self.dofs)} or the "
                                  f"labels {', '.join(self.dofs[:4])}{', ...' if len(self.dofs) > 4 else ''})"
                                  ) from None
        if not 1 <= k <= len(self.dofs):
            raise UnknownDOFError(f"DOF {k} is not a DOF of {self.name} (DOF are 1..{len(self.dofs)})")
        return self.dofs[k - 1]

    def missing(self, rows, columns, reciprocity=False):
        """Every (row, column) label pair of ``rows`` x ``columns`` without an entry."""
        return [(i, j) for i in rows for j in columns if self.source(i, j, reciprocity) is None]

    def complete_rows(self, columns, reciprocity=False):
        """The response DOF that have every entry R[i, c], c in ``columns``."""
        cand = {i for i, _ in self.entries} | ({j for _, j in self.entries} if reciprocity else set())
        return tuple(d for d in self.dofs if d in cand and not self.missing([d], columns, reciprocity))

    def host(self, load, *, rows=None, columns=(), reciprocity=False):
        """The host of Methods 2 and 3 over these entries: :class:`MeasuredReceptance`.

        Parameters
        ----------
        load : dict
            ``{dof: force}`` (DOF number or label): the load f, on reference DOF.
        rows : sequence, optional
            The host's DOF (labels or numbers): the responses computed.  By
            default every response DOF with all the entries of ``columns``
            (and of the load's references).
        columns : sequence
            DOF whose receptance columns the design needs (its boundary).
        reciprocity : bool
            Fill a missing R[i, j] with R[j, i].
        """
        if not load:
            raise InputError(f"{self.name}: give the load (the excited reference DOF and its force)")
        f = {}
        for dof, value in load.items():
            lab = self.label(dof)
            if lab in f:
                raise InputError(f"{self.name}: two loads on DOF {lab}")
            f[lab] = as_rational(value, f"load on DOF {lab}")
        cols = [self.label(c) for c in columns]
        need = list(dict.fromkeys(cols + list(f)))
        if rows is None:
            rows = self.complete_rows(need, reciprocity)
        else:
            rows = tuple(dict.fromkeys(self.label(r) for r in rows))
        if not rows:
            self.check_lines(self.missing(self.dofs, need, reciprocity))
            raise MissingDataError(f"{self.name}: no response DOF has every entry R[i, j] for j in "
                                   f"{', '.join(need)}" + _missing_text(self, self.dofs, need, reciprocity))
        return MeasuredReceptance(self, rows, f, reciprocity, needed=need)


def _missing_text(data, rows, cols, reciprocity):
    miss = data.missing(rows, cols, reciprocity)
    if not miss:
        return ""
    shown = ", ".join(f"R[{i}, {j}]" for i, j in miss[:12])
    return f" (missing: {shown}{', ...' if len(miss) > 12 else ''})"


class MeasuredDOFs:
    """The ``structure`` of a measured host: its DOF (the responses computed), labels and name.

    DOF numbers 1..N are this host's rows (positions in ``labels``), used by
    the engine; users name DOF by label or by their number in the data
    (:meth:`dof_number` maps either to the host's number).
    """

    elements = ()

    def __init__(self, data, rows, reciprocity, needed):
        self.data = data
        self.labels = tuple(rows)
        self.name = data.name
        self.damped = data.complex
        self._pos = {lab: k for k, lab in enumerate(self.labels, 1)}
        self._reciprocity = reciprocity
        self._needed = needed

    @property
    def N(self):
        return len(self.labels)

    def dof_index(self, dof):
        if isinstance(dof, bool) or not isinstance(dof, int) or not 1 <= dof <= self.N:
            raise UnknownDOFError(f"DOF {dof!r} is not a DOF of the measured host (DOF are 1..{self.N}: "
                                  f"{', '.join(self.labels[:6])}{', ...' if self.N > 6 else ''})")
        return dof - 1

    def dof_number(self, dof):
        """The host's 1-based DOF of a DOF given by label or by its number in the data."""
        lab = self.data.label(dof)
        if lab not in self._pos:
            self.data.check_lines(self.data.missing([lab], self._needed, self._reciprocity))
            raise MissingDataError(
                f"DOF {lab} is not a response DOF of the host: {self.name} lacks entries it needs"
                + (_missing_text(self.data, [lab], self._needed, self._reciprocity) or
                   " (it is not measured as a response)"))
        return self._pos[lab]


class MeasuredReceptance:
    """The host protocol over measured receptance entries (module docstring).

    ``response()`` is R f and ``columns(dofs)`` is R[:, dofs] on the host's
    rows, built from the data (no solve); a column with entries the data
    lack raises :class:`~antires_sym.errors.MissingDataError` listing them
    all.  ``used`` collects the measured pairs read, for :func:`data_sensitivity`.
    """

    def __init__(self, data, rows, load, reciprocity=False, *, needed=None):
        self.data = data
        self.w = data.w
        self.load = dict(load)
        self.reciprocity = reciprocity
        # needed: the columns the host was built for, named when a DOF's row lacks one of them
        self.structure = MeasuredDOFs(data, rows, reciprocity, list(needed or load))
        self.domain = QQ_I if data.complex else QQ
        self.used = set()
        self.reciprocal = set()  # (i, j) taken as R[j, i]
        self._x0 = None
        self._cols = {}
        self.solves = 0  # always 0: the host is data

    def at(self, w):
        """The same host (rows, load, reciprocity) at another excitation frequency w, from the same data.

        For designs with targets at several frequencies (``antires solve``):
        the DOF numbers stay those of this host.
        """
        if self.data.origin is None:
            raise InputError(f"{self.data.name}: these receptances were given at one frequency only")
        rec = self.data.origin.at(w, interpolate=self.data.interpolate)
        return MeasuredReceptance(rec, self.structure.labels, self.load, self.reciprocity,
                                  needed=self.structure._needed)

    def _value(self, v):
        if self.domain == QQ:
            return _real(v)  # a complex entry with zero imaginary part
        return v if isinstance(v, _GAUSS) else QQ_I(v, 0)

    def _column(self, label):
        miss = self.data.missing(self.structure.labels, [label], self.reciprocity)
        self.data.check_lines(miss)
        if miss:
            raise MissingDataError(f"{self.data.name}: the design needs R[:, {label}] and the data lack "
                                   + ", ".join(f"R[{i}, {j}]" for i, j in miss)
                                   + ("" if self.reciprocity else " (--reciprocity would use R[j, i])"))
        out = []
        for i in self.structure.labels:
            src = self.data.source(i, label, self.reciprocity)
            self.used.add(src)
            if src != (i, label):
                self.reciprocal.add((i, label))
            out.append(self._value(self.data.entry(i, label, self.reciprocity)))
        return out

    def require(self, columns):
        """Check that every entry of R[:, columns] and of the load exists; list all that do not."""
        labels = [self.structure.labels[d - 1] if isinstance(d, int) else self.data.label(d) for d in columns]
        miss = self.data.missing(self.structure.labels, labels + list(self.load), self.reciprocity)
        self.data.check_lines(miss)
        if miss:
            raise MissingDataError(f"{self.data.name}: the design needs entries the data lack: "
                                   + ", ".join(f"R[{i}, {j}]" for i, j in miss))

    def response(self):
        """x0 = R f (N x 1)."""
        if self._x0 is None:
            N, K = self.structure.N, self.domain
            acc = [K.zero] * N
            for lab, fval in self.load.items():
                col = self._column(lab)
                for k in range(N):
                    acc[k] += col[k] * self._value(fval)
            self._x0 = DomainMatrix([[v] for v in acc], (N, 1), K)
        return self._x0

    def columns(self, dofs):
        """R[:, dofs] (N x len(dofs)); ``dofs`` are the host's 1-based DOF."""
        dofs = list(dofs)
        labels = []
        for d in dofs:
            self.structure.dof_index(d)
            labels.append(self.structure.labels[d - 1])
        miss = self.data.missing(self.structure.labels, [lab for lab in labels if lab not in self._cols],
                                 self.reciprocity)
        self.data.check_lines(miss)
        if miss:
            raise MissingDataError(f"{self.data.name}: the design needs entries the data lack: "
                                   + ", ".join(f"R[{i}, {j}]" for i, j in miss)
                                   + ("" if self.reciprocity else " (--reciprocity would use R[j, i])"))
        for lab in labels:
            if lab not in self._cols:
                self._cols[lab] = self._column(lab)
        N = self.structure.N
        return DomainMatrix([[self._cols[lab][k] for lab in labels] for k in range(N)], (N, len(labels)),
                            self.domain)

    def summary(self):
        """One paragraph: what the design is exact for, and where the data were taken.

        Counts the entries read so far (R f, and the columns a design asked for).
        """
        self.response()
        pairs = sorted(p for p in self.used if p is not None)
        notes = [self.data.lines[p] for p in pairs if self.data.lines and p in self.data.lines]
        exact_lines = [n for n in notes if n[0] is not None]
        worst = max((n[1] for n in notes), default=mpmath.mpf(0))
        where = (f"at the measured line{'s' if len({n[0] for n in exact_lines}) > 1 else ''} "
                 f"{', '.join(sorted({mpmath.nstr(_mpf(n[0]), 10) for n in exact_lines}))} Hz "
                 f"(relative distance to w / 2 pi at most {mpmath.nstr(worst, 3)})") if exact_lines else ""
        if len(exact_lines) < len(notes):
            where += ("; " if where else "") + "interpolated linearly to w / 2 pi between lines"
        recip = sorted(self.reciprocal)
        return (f"exact for the data as given: {len(pairs)} measured entries R[i, j] of {self.data.name} read "
                f"({self.data.conversion}), {where}"
                + (f"; by reciprocity R[{recip[0][0]}, {recip[0][1]}] = R[{recip[0][1]}, {recip[0][0]}]"
                   + (f" and {len(recip) - 1} more" if len(recip) > 1 else "") if recip else ""))


# -- sensitivity of a design to the data -------------------------------------------------

@dataclass(frozen=True, repr=False)
class DataSensitivity(Result):
    """First-order effect of a relative error in the measured data on one design quantity.

    ``absolute`` = sum over the measured entries e of abs(dq/de) abs(e): a
    relative error eps in every entry changes q by at most ``absolute`` * eps.
    ``relative`` = ``absolute`` / abs(q) (None when q = 0).  ``entries`` is
    the number of measured entries q depends on; ``gradient`` maps each
    measured pair (response, reference) to dq/dR (mpmath numbers).
    """

    quantity: str
    value: object
    absolute: object
    relative: object
    entries: int
    gradient: dict = None

    def _summary(self):
        rel = "" if self.relative is None else f", relative {mpmath.nstr(self.relative, 3)}"
        return f"{self.quantity}: absolute {mpmath.nstr(self.absolute, 3)}{rel} ({self.entries} entries)"

    def _row(self):
        return {"quantity": self.quantity, "value": self.value, "absolute": self.absolute,
                "relative": self.relative, "entries": self.entries}

    def to_dict(self, digits=6):
        return {"quantity": self.quantity, "entries": self.entries,
                "absolute": mpmath.nstr(self.absolute, digits),
                "relative": None if self.relative is None else mpmath.nstr(self.relative, digits)}

    def text(self):
        if self.relative is None:
            return (f"a relative error eps in the {self.entries} entries used changes {self.quantity} "
                    f"(= 0) by up to {mpmath.nstr(self.absolute, 3)} eps")
        return (f"a relative error eps in the {self.entries} entries used moves {self.quantity} by up to "
                f"{mpmath.nstr(self.relative, 3)} eps (relative, first order)")


def data_sensitivity(host, appendants, dof, *, beta=None, designed=0, dps=30):
    """Sensitivity of a design on a measured host to a relative error in the data.

    For Method 2 (``beta=None``): the coupled response x_dof of ``host`` with
    ``appendants``.  For Method 3: the root ``beta`` (a number) that makes
    x_dof zero, appendant ``appendants[designed]`` scaled by beta.

    Derivation: the coupled solve is the bordered system A X = b of
    :func:`~antires_sym.methods.appendant.couple`, X = [x_B, u_I], with
    A = [[I + R_BB L_B, R_BB L_I], [Y_IB E, Y_II]], b = [R_B f, 0], the
    appendants' boundary force phi = L X and x_k = R_k f - R_kB phi.  With
    y = A^-T c, c = -L^T R_kB^T, first-order perturbation gives

        dx_k/dR_kf = 1,  dx_k/dR_kB[p] = -phi_p,  dx_k/dR_Bf[i] = y_i,
        dx_k/dR_BB[i, p] = -y_i phi_p,
        dx_k/dbeta = -R_kB L_d X - y^T [R_BB L_d X; 0]

    (L_d: the designed appendant's part of L per unit beta), and
    dbeta/de = -(dx_k/de) / (dx_k/dbeta) at the root.  R_k f and R_B f are
    sums over the loaded references; a measured entry that appears in several
    places (k in B, reciprocity) gets the sum of its derivatives.

    Returns
    -------
    DataSensitivity
    """
    from ..methods.appendant import _designs

    if hasattr(host, "data_sensitivity"):  # a host whose data are not the entries themselves (a modal model)
        return host.data_sensitivity(appendants, dof, beta=beta, designed=designed, dps=dps)
    apps = list(_designs(appendants))
    with mpmath.workdps(dps + 10):
        if beta is None:
            xk, grads, _, klab = _coupled_derivatives(host, apps, [mpmath.mpf(1)] * len(apps), dof)
            absolute = _weighted(host, grads)
            rel = absolute / abs(xk) if xk != 0 else None
            return DataSensitivity(f"x_{klab}", xk, absolute, rel, len(grads), grads)
        b = beta if isinstance(beta, (mpmath.mpf, mpmath.mpc)) else _mpc(as_rational(beta, "beta"))
        scales = [b if i == designed else mpmath.mpf(1) for i in range(len(apps))]
        _, grads, dscale, _ = _coupled_derivatives(host, apps, scales, dof)
        dbeta = dscale[designed]
        if dbeta == 0:
            raise NotSupportedError(f"beta = {mpmath.nstr(b, 10)} is a multiple root: it has no derivative "
                                    "with respect to the data")
        absolute_beta = _weighted(host, grads) / abs(dbeta)
        return DataSensitivity("beta", b, absolute_beta, absolute_beta / abs(b), len(grads),
                               {key: -g / dbeta for key, g in grads.items()})


def several_data_sensitivity(hosts, appendants, targets, values, *, names=None, dps=30):
    """Sensitivity of a several-parameter design on measured hosts to a relative error in the data.

    ``appendants`` A_1..A_p are scaled by the parameters beta_1..beta_p =
    ``values``, a solution of the square system x_{k_i}(w_i; beta) = 0 for
    the ``targets`` (dof, w) (i = 1..p); ``hosts(w)`` is the measured host at
    w.  With J = d x_k / d beta (p x p) and G = d x_k / d R_e over the measured
    entries e of every target frequency (the derivatives of
    :func:`data_sensitivity`), the implicit function theorem gives
    d beta / d R = -J^-1 G, and for each beta_i the first-order bound
    sum_e abs(d beta_i / d R_e) abs(R_e) / abs(beta_i) of a relative error in
    every entry.  Entries are keyed ``(w, (response, reference))`` when the
    targets have several frequencies, else ``(response, reference)``.

    Returns
    -------
    list of DataSensitivity, one per parameter.

    Raises
    ------
    InputError
        Not a square system (as many targets as appendants).
    NotSupportedError
        J is singular at the solution (a multiple solution: no derivative).
    """
    from ..methods.appendant import _designs

    apps = list(_designs(appendants))
    targets = list(targets)
    p = len(apps)
    if len(targets) != p or len(values) != p:
        raise InputError(f"the data sensitivity of a several-parameter design needs a square system: "
                         f"{p} appendants, {len(targets)} targets, {len(values)} values")
    names = list(names or (f"beta{i + 1}" for i in range(p)))
    several = len({w for _, w in targets}) > 1
    with mpmath.workdps(dps + 10):
        b = [v if isinstance(v, (mpmath.mpf, mpmath.mpc)) else _mpc(as_rational(v, "beta")) for v in values]
        J = mpmath.matrix(p, p)
        rows, sizes = [], {}
        for i, (dof, w) in enumerate(targets):
            host = hosts(w)
            _, grads, dscale, _ = _coupled_derivatives(host, apps, b, dof)
            for j in range(p):
                J[i, j] = dscale[j]
            keyed = {((w, key) if several else key): g for key, g in grads.items()}
            rows.append(keyed)
            for key, e in zip(keyed, grads):
                sizes[key] = abs(_mpc(host.data.entries[e]))
        try:
            Jinv = mpmath.inverse(J)
        except ZeroDivisionError:
            raise NotSupportedError("the Jacobian of the targets in the parameters is singular at this solution "
                                    "(a multiple solution): it has no derivative with respect to the data") from None
        out = []
        for i in range(p):
            grad = {}
            for t, keyed in enumerate(rows):
                for key, g in keyed.items():
                    grad[key] = grad.get(key, 0) - Jinv[i, t] * g
            absolute = sum((abs(g) * sizes[key] for key, g in grad.items()), mpmath.mpf(0))
            out.append(DataSensitivity(names[i], b[i], absolute, absolute / abs(b[i]) if b[i] != 0 else None,
                                       len(grad), grad))
        return out


def _weighted(host, grads):
    """sum_e abs(dq/de) abs(e) over the measured entries e."""
    return sum((abs(g) * abs(_mpc(host.data.entries[key])) for key, g in grads.items()), mpmath.mpf(0))


def _coupled_derivatives(host, apps, scales, dof):
    """(x_k, {measured pair: dx_k/dR}, [dx_k/dscale_j], label of k) for appendants scaled by ``scales``.

    The derivation is in :func:`data_sensitivity`; mpmath at the working precision.
    """
    from ..methods.appendant import union_boundary

    s = host.structure
    labels = s.labels
    k = s.dof_index(dof)
    B = union_boundary(apps)
    nB = len(B)
    pos = {h: i for i, h in enumerate(B)}
    w = host.w
    loads = [(lab, _mpc(as_rational(v))) for lab, v in host.load.items()]

    def R(i_lab, j_lab):
        v = host.data.entry(i_lab, j_lab, host.reciprocity)
        if v is None:
            raise MissingDataError(f"{host.data.name}: R[{i_lab}, {j_lab}] is missing")
        return _mpc(v)

    blab = [labels[h - 1] for h in B]
    RBB = mpmath.matrix(nB, nB)
    for i in range(nB):
        for q in range(nB):
            RBB[i, q] = R(blab[i], blab[q])
    RBf = [sum((R(blab[i], lab) * fv for lab, fv in loads), mpmath.mpf(0)) for i in range(nB)]
    klab = labels[k]
    RkB = [R(klab, blab[q]) for q in range(nB)]
    # the bordered system; Ls[j]: appendant j's part of L per unit scale
    parts = [a.partition(w) for a in apps]
    sizes = [P[0].shape[0] for P in parts]
    n = nB + sum(sizes)
    L = mpmath.matrix(nB, n)
    Ls = [mpmath.matrix(nB, n) for _ in apps]
    A = mpmath.eye(n)
    off = nB
    for ai, (a, (YII, YIB, YBI, YBB), nI) in enumerate(zip(apps, parts, sizes)):
        idx = [pos[h] for h in a.host_dofs]
        sc = scales[ai]
        YBBl, YBIl = YBB.to_list(), YBI.to_list()
        YIBl, YIIl = YIB.to_list(), YII.to_list()
        for r, q in enumerate(idx):
            for c, q2 in enumerate(idx):
                Ls[ai][q, q2] += _mpc(YBBl[r][c])
            for c in range(nI):
                Ls[ai][q, off + c] += _mpc(YBIl[r][c])
        for r in range(nI):  # the interior rows Y_IB x_B + Y_II u_I = 0 do not depend on the scale
            for c, q in enumerate(idx):
                A[off + r, q] = _mpc(YIBl[r][c])
            for c in range(nI):
                A[off + r, off + c] = _mpc(YIIl[r][c])
        L += sc * Ls[ai]
        off += nI
    RL = RBB * L
    for i in range(nB):
        for j in range(n):
            A[i, j] += RL[i, j]
    rhs = mpmath.matrix([[v] for v in RBf] + [[0] for _ in range(n - nB)])
    X = mpmath.lu_solve(A, rhs)
    phi = L * X
    xk = sum((R(klab, lab) * fv for lab, fv in loads), mpmath.mpf(0)) - \
        sum((RkB[q] * phi[q] for q in range(nB)), mpmath.mpf(0))
    c = mpmath.matrix(n, 1)
    for j in range(n):
        c[j] = -sum((L[q, j] * RkB[q] for q in range(nB)), mpmath.mpf(0))
    y = mpmath.lu_solve(A.T, c)
    grads = {}

    def add(i_lab, j_lab, d):
        key = host.data.source(i_lab, j_lab, host.reciprocity)
        grads[key] = grads.get(key, 0) + d

    for lab, fv in loads:
        add(klab, lab, fv)
        for i in range(nB):
            add(blab[i], lab, y[i] * fv)
    for q in range(nB):
        add(klab, blab[q], -phi[q])
        for i in range(nB):
            add(blab[i], blab[q], -y[i] * phi[q])
    dscale = []
    for Lj in Ls:
        LjX = Lj * X
        RLjX = RBB * LjX
        dscale.append(-sum((RkB[q] * LjX[q] for q in range(nB)), mpmath.mpf(0))
                      - sum((y[i] * RLjX[i] for i in range(nB)), mpmath.mpf(0)))
    return xk, grads, dscale, klab

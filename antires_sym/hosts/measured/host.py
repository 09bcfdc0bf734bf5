"""Measured receptances at one excitation frequency as the host of Methods 2 and 3.

:class:`Receptances` holds the entries R[i, j] at one w (exact rationals, or Gaussian rationals when
damped); :class:`MeasuredReceptance` is the host protocol over them (``w``, ``response()``, ``columns``,
``structure``) and :class:`MeasuredDOFs` its view of the DOF (package docstring).
"""

from dataclasses import dataclass, field

import mpmath
from sympy import QQ, QQ_I
from sympy.polys.matrices import DomainMatrix

from ...display import Result
from ...errors import FrequencyLineError, InputError, MissingDataError, UnknownDOFError
from ...rational import as_rational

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
        from ...display import jsonable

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

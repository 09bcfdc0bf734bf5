"""The classes of a certified root of g_k (or of Delta), and the table of them.

Every root of a numerator is an ``antiresonance``, ``non-realizable`` or ``cancelled`` (package docstring):
:class:`ClassifiedRoot` is one root with its class, :class:`RootTable` the roots of one DOF.
"""

from dataclasses import dataclass

import mpmath

from ..display import Result, frame

CLASSES = ("antiresonance", "non-realizable", "cancelled")


@dataclass(frozen=True, repr=False)
class ClassifiedRoot(Result):
    """A certified root of a numerator (or of Delta) with its class.

    ``cls`` is one of :data:`CLASSES`, or ``"pole"`` for roots of Delta.
    ``realizable`` says whether the parameter is physically admissible
    (real and above the bound); for an antiresonance it is always True.
    """

    root: object
    cls: str
    realizable: bool

    @property
    def value(self):
        return self.root.value

    @property
    def text(self):
        return self.root.text

    @property
    def exact(self):
        """The root exactly when it is rational (a SymPy QQ element), else ``None``."""
        return self.root.exact

    def _repr_pretty_(self, p, cycle):
        p.text(f"{self.text}  {self.cls}" + (f"  (x{self.root.multiplicity})" if self.root.multiplicity > 1 else ""))

    def _summary(self):
        return f"{self.text} {self.cls}" + (f" (x{self.root.multiplicity})" if self.root.multiplicity > 1 else "")

    def _row(self):
        return {"value": self.text, "class": self.cls, "realizable": self.realizable, "radius": self.root.radius,
                "multiplicity": self.root.multiplicity}

    def to_dict(self):
        """JSON-ready: :meth:`Root.to_dict` with ``class`` and ``realizable``."""
        return {**self.root.to_dict(), "class": self.cls, "realizable": self.realizable}


class RootTable(tuple):
    """A tuple of :class:`ClassifiedRoot` that shows itself as a table (Jupyter, ``str``).

    It is a plain tuple otherwise (``==``, indexing, unpacking); ``param`` names
    the variable of the header.

    Examples
    --------
    >>> from antires_sym.models import helicopter
    >>> from antires_sym.methods.modification import Modification
    >>> t = Modification((12, 19)).response(helicopter(), 60)[31].roots(dps=8)
    >>> for line in str(t).splitlines():
    ...     print(line[:40].rstrip())
    alpha         class           realizable
    -1.4690011    cancelled       no
    -0.99356311   antiresonance   yes
    -0.98683540   cancelled       no
    -0.76025257   antiresonance   yes
    >>> t == tuple(t), t[3].cls
    (True, 'antiresonance')
    """

    def __new__(cls, roots=(), param="p"):
        self = super().__new__(cls, roots)
        self.param = str(param)
        return self

    def _rows(self):
        for r in self:
            mult = f" (x{r.root.multiplicity})" if r.root.multiplicity > 1 else ""
            yield r.text, r.cls + mult, "yes" if r.realizable else "no", mpmath.nstr(r.root.radius, 2)

    def __str__(self):
        rows = [(self.param, "class", "realizable", "radius")] + list(self._rows())
        wv = max(len(a) for a, _, _, _ in rows)
        wc = max(len(b) for _, b, _, _ in rows)
        return "\n".join(f"{a:<{wv}}   {b:<{wc}}   {c:<10}   {d}".rstrip() for a, b, c, d in rows)

    def _repr_pretty_(self, p, cycle):
        p.text(str(self) if self else "(no roots)")

    def __repr__(self):
        counts = {}
        for r in self:
            counts[r.cls] = counts.get(r.cls, 0) + 1
        what = ", ".join(f"{n} {c}" for c, n in counts.items())
        return f"<RootTable {self.param}: {len(self)} roots{' (' + what + ')' if what else ''}>"

    def to_dict(self):
        """JSON-ready: ``{"param": ..., "roots": [ClassifiedRoot.to_dict(), ...]}``."""
        return {"param": self.param, "roots": [r.to_dict() for r in self]}

    def to_frame(self):
        """One row per root: value (float), class, realizable, radius, multiplicity (pandas)."""
        return frame([{self.param: r.root.value if r.root.is_real else complex(r.root.value), "class": r.cls,
                       "realizable": r.realizable, "radius": r.root.radius, "multiplicity": r.root.multiplicity}
                      for r in self])

    def _repr_html_(self):
        colors = {"antiresonance": "#1b9e77", "cancelled": "#7570b3", "pole": "#d62728"}
        head = "".join(f"<th>{h}</th>" for h in (self.param, "class", "realizable", "radius"))
        body = "".join(
            f"<tr><td style='font-family:monospace'>{v}</td>"
            f"<td style='color:{colors.get(r.cls, '#555')}'>{c}</td>"
            f"<td>{ok}</td><td>{rad}</td></tr>"
            for r, (v, c, ok, rad) in zip(self, self._rows(), strict=True))
        return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>" if self else "<i>no roots</i>"

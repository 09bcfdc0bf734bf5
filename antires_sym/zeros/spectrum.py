"""The spectrum of one response: its certified antiresonances, cancelled pairs, poles and other zeros."""

from dataclasses import dataclass

from ..display import Result, jsonable
from ..errors import InvalidValueError
from ..rational import as_rational
from ..roots import compare
from .frequencies import Frequency


class _Table(tuple):
    """A tuple of frequencies that prints as a table."""

    def __str__(self):
        if not self:
            return "(none)"
        return "\n".join(str(f) for f in self)

    def _repr_pretty_(self, p, cycle):
        p.text(str(self))


@dataclass(frozen=True, repr=False)
class Spectrum(Result):
    """The certified zeros and poles of one response, in a frequency range.

    Attributes
    ----------
    antiresonances : tuple of Frequency
        Real frequencies where x_k = 0 exactly (roots of N_k / c), ascending.
    cancelled : tuple of Frequency or ComplexFrequency
        The cancelled pairs (roots of c = gcd(N_k, Delta)): natural
        frequencies x_k does not show.  Neither peaks nor zeros.
    poles : tuple of Frequency or ComplexFrequency
        The natural frequencies x_k shows (roots of Delta / c): its resonances.
    other_zeros : tuple of ComplexFrequency
        Zeros at no real frequency: lambda < 0 or complex (undamped: always
        listed, whatever the range), or the complex zeros of a damped response
        (w = -i s with Re w >= 0, filtered by Re w).
    lo, hi : QQ or None
        The range (rad/s) the lists were filtered to.
    """

    antiresonances: tuple
    cancelled: tuple
    poles: tuple
    other_zeros: tuple
    lo: object = None
    hi: object = None

    def __str__(self):
        out = []
        for title, items in (("antiresonances", self.antiresonances), ("cancelled pairs", self.cancelled),
                             ("poles (resonances)", self.poles), ("zeros at no real frequency", self.other_zeros)):
            out.append(f"{title}:")
            out.extend(f"  {f}" for f in items)
            if not items:
                out.append("  (none)")
        return "\n".join(out)

    def _repr_pretty_(self, p, cycle):
        p.text(str(self))

    def _summary(self):
        rng = "" if self.lo is None and self.hi is None else \
            f" in [{self.lo if self.lo is not None else 0}, {self.hi if self.hi is not None else 'inf'}] rad/s"
        return (f"{len(self.antiresonances)} antiresonances, {len(self.cancelled)} cancelled, "
                f"{len(self.poles)} poles, {len(self.other_zeros)} zeros off the axis{rng}")

    def _rows(self):
        return [f._row() for items in (self.antiresonances, self.cancelled, self.poles, self.other_zeros)
                for f in items]

    def to_dict(self):
        """JSON-ready: each list as :meth:`Frequency.to_dict`, the range as numbers."""
        return {"antiresonances": [f.to_dict() for f in self.antiresonances],
                "cancelled": [f.to_dict() for f in self.cancelled], "poles": [f.to_dict() for f in self.poles],
                "other_zeros": [f.to_dict() for f in self.other_zeros],
                "lo": jsonable(self.lo), "hi": jsonable(self.hi)}

    def plot(self, ax=None, **kwargs):
        """The frequencies on a line (w, rad/s): antiresonances, cancelled pairs, poles."""
        from ..plots import spectrum_plot

        return spectrum_plot(self, ax=ax, **kwargs)

    def _repr_html_(self):
        colors = {"antiresonance": "#1b9e77", "cancelled": "#7570b3", "pole": "#d62728", "zero": "#555"}
        rows = []
        for items in (self.antiresonances, self.cancelled, self.poles, self.other_zeros):
            for f in items:
                tag = f.name() if isinstance(f, Frequency) and f.rigid else ""
                rows.append(f"<tr><td style='color:{colors.get(f.kind, '#555')}'>{f.kind}</td>"
                            f"<td style='font-family:monospace'>{f.w}</td><td style='font-family:monospace'>"
                            f"{f.hz}</td><td>{f.multiplicity}</td><td>{tag}</td></tr>")
        head = "".join(f"<th>{h}</th>" for h in ("kind", "w (rad/s)", "Hz", "multiplicity", ""))
        if not rows:
            rows = ["<tr><td colspan='5'><i>no frequencies</i></td></tr>"]
        return f"<table><thead><tr>{head}</tr></thead><tbody>{''.join(rows)}</tbody></table>"


def _range(lo, hi):
    lo = None if lo is None else as_rational(lo, "lower end of the frequency range")
    hi = None if hi is None else as_rational(hi, "upper end of the frequency range")
    if lo is not None and lo < 0:
        raise InvalidValueError(f"the frequency range must start at w >= 0, got {lo}")
    if lo is not None and hi is not None and hi < lo:
        raise InvalidValueError(f"empty frequency range: lo = {lo} > hi = {hi}")
    return lo, hi


def _in_range(root, lo, hi):
    """lo <= sqrt(lambda) <= hi for a root lambda >= 0, decided exactly (lambda against lo^2, hi^2)."""
    return (lo is None or compare(root, lo * lo) >= 0) and (hi is None or compare(root, hi * hi) <= 0)


def _real_frequency(root):
    return root.is_real and compare(root, 0) >= 0

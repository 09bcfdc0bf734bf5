"""Targets: a DOF to make antiresonant at a frequency, (k, w).

Several DOF at one w share that w's host solve and its Delta; one DOF at
several w needs a host solve (and a Delta) per w.

Examples
--------
>>> parse_target("31@120", default_w=60), parse_target("27", default_w=60)
(Target(dof=31, w=120), Target(dof=27, w=60))
"""

from dataclasses import dataclass

from ..errors import InputError
from ..rational import as_rational

__all__ = ["Target", "parse_target", "as_targets", "ResonanceTarget", "as_resonances", "as_bands"]


@dataclass(frozen=True)
class Target:
    """DOF ``dof`` (1-based) antiresonant at ``w`` (rad/s, exact)."""

    dof: int
    w: object

    def __str__(self):
        return f"DOF {self.dof} at w = {self.w} rad/s"

    def to_dict(self):
        return {"dof": self.dof, "w": str(self.w)}


def parse_target(text, default_w):
    """``"31"`` (at ``default_w``) or ``"31@120"`` (DOF 31 at w = 120 rad/s)."""
    dof, at, w = str(text).partition("@")
    if at and not w.strip():
        raise InputError(f"target {text!r}: no frequency after '@' (expected K@W, e.g. 31@120, or K at the "
                         "default frequency)")
    try:
        k = int(dof)
    except ValueError:
        raise InputError(f"target {text!r}: {dof!r} is not a DOF number (expected K or K@W, e.g. 31@120)") from None
    return Target(k, as_rational(w if at else default_w, f"frequency of target {text!r}", positive=True))


def as_targets(targets, default_w=None):
    """Targets from Target objects, (dof, w) pairs or ``"K@W"`` / ``"K"`` texts; duplicates refused."""
    from numbers import Integral

    from .. import _args

    out = []
    if isinstance(targets, (str, Target)) or (isinstance(targets, Integral) and not isinstance(targets, bool)):
        targets = (targets,)
    for t in _args.sequence(targets, "targets", "a sequence of targets (K@W texts, (dof, w) pairs, Target)"):
        if isinstance(t, Integral) and not isinstance(t, bool):
            t = str(int(t))  # a DOF number (NumPy integers too): at ``default_w``
        if isinstance(t, Target):
            out.append(Target(t.dof, as_rational(t.w, f"frequency of {t}", positive=True)))
        elif isinstance(t, (tuple, list)) and len(t) == 2:
            d = int(t[0]) if isinstance(t[0], Integral) and not isinstance(t[0], bool) else t[0]
            out.append(Target(d, as_rational(t[1], f"frequency of target {t!r}", positive=True)))
        else:
            if default_w is None and "@" not in str(t):
                raise InputError(f"target {t!r} has no frequency (write K@W)")
            out.append(parse_target(t, default_w))
    if not out:
        raise InputError("no target given")
    for i, a in enumerate(out):
        if isinstance(a.dof, bool) or not isinstance(a.dof, int):
            raise InputError(f"target DOF {a.dof!r} is not a DOF number")
        for b in out[:i]:
            if a == b:
                raise InputError(f"target {a} is given twice")
    return tuple(out)


@dataclass(frozen=True)
class ResonanceTarget:
    """A natural frequency of the modified structure at ``w`` (rad/s, exact): det Z(w; p) = 0.

    Its equation is Delta(p) at w (:mod:`.response`): det Z(w; p) = det Z(w) Delta(p),
    the host's Z(w) nonsingular.

    Examples
    --------
    >>> as_resonances(["75", 90.5])
    (ResonanceTarget(w=75), ResonanceTarget(w=181/2))
    """

    w: object

    dof = None
    """No DOF: the whole structure resonates (for code that reads ``target.dof``)."""

    def __str__(self):
        return f"a natural frequency at w = {self.w} rad/s"

    def to_dict(self):
        return {"resonance": str(self.w)}


def as_resonances(values):
    """ResonanceTargets from frequencies (rad/s, positive, exact) or ResonanceTargets; duplicates refused.

    One frequency alone (a number, a text, a ResonanceTarget) is one target: ``"75"`` is w = 75, not 7 and 5.
    """
    from numbers import Number

    from .. import _args

    if isinstance(values, (str, Number, ResonanceTarget)) and not isinstance(values, bool):
        values = (values,)
    out = []
    for v in _args.sequence(values, "resonances", "a sequence of frequencies (rad/s)"):
        w = v.w if isinstance(v, ResonanceTarget) else v
        r = ResonanceTarget(as_rational(w, f"resonance target {v!r} (rad/s)", positive=True))
        if r in out:
            raise InputError(f"the resonance target w = {r.w} rad/s is given twice")
        out.append(r)
    return tuple(out)


def as_bands(bands):
    """Avoidance bands [(lo, hi)] (rad/s, exact, 0 <= lo <= hi) from pairs or ``"LO:HI"`` texts.

    Examples
    --------
    >>> as_bands(["54:66", (100, "110.5")])
    ((54, 66), (100, 221/2))
    """
    from .. import _args

    if isinstance(bands, str):
        bands = (bands,)  # one "LO:HI" text is one band, not its characters
    out = []
    for b in _args.sequence(bands, "avoid", "a sequence of bands ((LO, HI) pairs or 'LO:HI' texts)"):
        if isinstance(b, str):
            lo, sep, hi = b.partition(":")
            if not sep:
                raise InputError(f"avoidance band {b!r}: write LO:HI (rad/s), e.g. 54:66")
        elif isinstance(b, (tuple, list)) and len(b) == 2:
            lo, hi = b
        else:
            raise InputError(f"avoidance band {b!r}: give (LO, HI) or 'LO:HI' in rad/s")
        lo = as_rational(lo, f"lower end of the avoidance band {b!r}")
        hi = as_rational(hi, f"upper end of the avoidance band {b!r}")
        if lo < 0 or hi < lo:
            raise InputError(f"avoidance band {b!r}: need 0 <= LO <= HI (rad/s), got {lo}:{hi}")
        out.append((lo, hi))
    return tuple(out)

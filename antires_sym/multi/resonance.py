"""Natural frequencies of a design, counted exactly: which mode a resonance target assigns, and avoidance bands.

A design p* of :func:`~antires_sym.multi.solve.solve` is algebraic (a root of
the minimal polynomial of its class, :mod:`.elimination`).  The natural
frequencies of the modified structure are the roots lambda = w^2 of
Delta(lambda; p*) = det(K(p*) - lambda M(p*)) (the pencil of
:class:`~antires_sym.spillover.Pencil`, appendants' interior DOF included).
How many lie below a rational L is the number of negative pivots of
K(p*) - L M(p*) (Sturm sequence check, :mod:`antires_sym.sturm`), decided on
Arb enclosures of p* refined until every pivot's sign is known:

- a resonance target W: det(K(p*) - W^2 M(p*)) = 0 exactly (the design solves
  Delta_W = 0), so when every pivot but one is decided, W is a simple
  natural frequency and it is mode j = 1 + (number of negative pivots),
  counted from the lowest, rigid-body modes included (the numbering of
  :class:`~antires_sym.spillover.Resonance`);
- an avoidance band [LO, HI]: the count n(HI^2 +) - n(LO^2 -), a band edge
  that is itself a natural frequency being decided exactly on the class
  (Delta at that w vanishes there) and counted in.

For a rational design (sweeps, searches) the same counts are done in exact
rational arithmetic (:func:`antires_sym.sturm.count_in`).
"""

import flint

from ..errors import PrecisionError
from ..sturm import count_in, inertia_arb

__all__ = ["Counter", "band_count_exact", "DPS_LEVELS"]

DPS_LEVELS = (30, 60, 120, 240, 480)
"""Digits of the parameter enclosures tried, in turn, until every pivot's sign is decided."""


def _prec(dps):
    return int(dps * 3.33) + 64


def _lam(w):
    """w^2 as fmpq (w rational)."""
    q = flint.fmpq(int(w.numerator), int(w.denominator))
    return q * q


class Counter:
    """Sturm counts of the modified structure at algebraic designs, on one pencil.

    Parameters
    ----------
    pencil : Pencil
        The host with the groups (:meth:`antires_sym.spillover.Guard.pencil`).
    """

    def __init__(self, pencil):
        self.pencil = pencil
        self._last = (None, {})

    def _matrices(self, enclose, dps):
        """K(p*), M(p*) as Arb matrices at ``dps`` digits, kept for the design last asked about."""
        if self._last[0] is not enclose:
            self._last = (enclose, {})
        cache = self._last[1]
        if dps not in cache:
            prec = _prec(dps)
            cache[dps] = self.pencil.arb_matrices(enclose(dps), prec)
        return cache[dps]

    def below(self, enclose, w, singular=False):
        """(negative, zero) counts of K(p*) - w^2 M(p*), p* given by ``enclose(dps)`` (arb balls).

        ``singular``: det = 0 is known exactly (then zero = 1 when decided).
        Raises PrecisionError when the signs are not decided at the last level
        (a multiple natural frequency at w when ``singular``).
        """
        lam = _lam(w)
        for dps in DPS_LEVELS:
            prec = _prec(dps)
            K, M = self._matrices(enclose, dps)
            with flint.ctx.workprec(prec):
                r = inertia_arb(K - M * flint.arb(lam), 1 if singular else 0)
            if r is not None:
                return r[0], r[1]
        raise PrecisionError(f"the Sturm count at w = {w} rad/s is undecided at {DPS_LEVELS[-1]} digits"
                             + (" (a multiple natural frequency there?)" if singular else
                                " (a natural frequency at w exactly?)"))

    def mode(self, enclose, w):
        """The number j (1 = lowest) of the natural frequency at w, which the design puts there exactly."""
        neg, _ = self.below(enclose, w, singular=True)
        return neg + 1

    def in_band(self, enclose, lo, hi, edge_singular):
        """Natural frequencies in [lo, hi] at the design; ``edge_singular(w)`` decides det = 0 at an edge exactly."""
        def count(w):
            try:
                return self.below(enclose, w, singular=False)
            except PrecisionError:
                if not edge_singular(w):
                    raise
                return self.below(enclose, w, singular=True)

        n_lo, z_lo = count(lo)
        if hi == lo:
            return z_lo
        n_hi, z_hi = count(hi)
        return n_hi + z_hi - n_lo


def band_count_exact(pencil, values, lo, hi):
    """Natural frequencies of the pencil at rational ``values`` in [lo, hi] (rad/s), exactly."""
    K, M = exact_matrices(pencil, values)
    return count_in(K, M, _lam(lo), _lam(hi))


def exact_matrices(pencil, values):
    """(K(p), M(p)) of a :class:`~antires_sym.spillover.Pencil` at rational values, as lists of fmpq rows."""
    N, n = pencil.N, pencil.guard.structure.N
    hK, hM = pencil.guard.exact_lists()
    out = []
    for which, host in enumerate((hK, hM)):
        A = [[flint.fmpq(0)] * N for _ in range(N)]
        for i in range(n):
            for j, v in enumerate(host[i]):
                if v:
                    A[i][j] = flint.fmpq(int(v.numerator), int(v.denominator))
        for (i, j), v in pencil._extra0[which].items():
            A[i][j] += flint.fmpq(int(v.numerator), int(v.denominator))
        for p, term in zip(values, pencil.terms):
            pq = p if isinstance(p, flint.fmpq) else flint.fmpq(int(p.numerator), int(p.denominator))
            for (i, j), v in term[which].items():
                A[i][j] += pq * flint.fmpq(int(v.numerator), int(v.denominator))
        out.append(A)
    return out[0], out[1]

"""The multimodular engine's cost, known before it runs: its time and memory models (:class:`MultimodularEstimate`).

CPU seconds and peak megabytes of :func:`antires_sym.engines.multimodular.delta_and_numerators` for a
system (N, half-bandwidths, Hadamard's bound), the primes it needs, their batches and the kernel that
runs: the elimination per prime and step, what grows with the DOF asked for (Method 1 modulo p, the CRT,
the reduction to lowest terms), numba's fixed cost per process, and the larger of one batch of primes
and the reconstruction's copies of the coefficients.  Every constant says how it was measured
(``benchmarks/bench_memory.py``, ``benchmarks/bench_speed.py`` sections 7 and 8).  The engine
reads these through :func:`antires_sym.engines.multimodular.estimate`; the engine choice of
:mod:`antires_sym.methods.modification` compares them with the receptance engines'.
"""

import math
from dataclasses import dataclass

from .. import work
from .modp import PRIME_BITS

__all__ = ["MultimodularEstimate"]

_MEGABYTES_PER_BATCH = 192
"""Memory for the stored triangle of one batch of primes (the batch size follows from it)."""

# Time model (work.REFERENCE), fitted on beam chains N = 400..4000: per prime and step, the
# forward update of lo rows x (Wc - 1 + nb) entries, the back substitution of (Wc - 1) x nb
# entries per stored row, and the NumPy call overhead per step and batch.
_SECONDS_PER_ENTRY = 5.3e-9
_SECONDS_PER_CALL = 1.2e-6
_CALLS_PER_STEP = 40
# What follows the elimination grows with the number of DOF asked for, k: per batch, Method 1 modulo p
# per DOF and prime (_method1_mod, then P and Q, their canonical residues and X's copy), the CRT of
# each batch's V = (r + 1)(1 + k) values (_crt_batch) and of the batches (_merge, a product tree),
# and the reduction of each c / P(0) to lowest terms and its Poly.  The last two cost more per value
# and prime as the integers grow (GMP's multiplication and gcd at 24k-190k bits): a power of
# count / 1000.  Fitted on the stages timed alone (benchmarks/bench_memory.py, beam chains with every
# DOF, CPU, 2026-12-20, load 3-6 on the 2 shared cores): N = 1000 / 2000 / 4000 (910 / 1819 / 3638
# primes), per DOF and prime 6.7e-7 / 6.1e-7 / 8.2e-7 s; the CRT 4.0e-7 / 4.6e-7 / 5.65e-7 s per value
# and prime (power 0.25); the reduction and the Poly 2.8e-7 / 5.0e-7 / 7.4e-7 (power 0.65).  The
# earlier model (no power on the CRT, 0.2 on the reduction, fitted at N = 1000-2000) was 1.7x low
# at N = 2000-4000 with every DOF.
# A fixed part, from the tip-DOF runs at N = 250..1000 (measured minus the model above: 0.11, 0.07,
# 0.06 s): NumPy's first import, the integer system and its value ids.
_SECONDS_FIXED = 0.08
_SECONDS_PER_DOF_PRIME = 7.0e-7
_SECONDS_PER_VALUE_PRIME = 4.0e-7
_CRT_POWER = 0.25
_SECONDS_PER_REDUCTION = 3.0e-7
_REDUCTION_POWER = 0.65
# Memory model (MB of peak RSS above the process's own, benchmarks/bench_memory.py): the larger of
# the elimination and the reconstruction.  The elimination: a batch of primes is at most
# _MEGABYTES_PER_BATCH (_plan: the stored triangle, the windows, the solution rows and Method 1's
# residues of the DOF asked for, per lane); with several batches the heap holds about two of them
# (_BATCHES_HELD: the next is allocated before the last is given back), plus the batches' integers
# so far, one copy of the V coefficients of up to H bits.  The reconstruction: _RESULT_COPIES copies
# of them at once (the batches' integers, two levels of the product tree, the symmetric residues,
# the rationals c / P(0) and their Polys).  Measured (2026-12-20, load 3-6): beam chains with every
# DOF, N = 1000 / 2000 / 4000, peak RSS above the start 245 / 475 / 1649 MB (the model: 419 / 463 /
# 1672 MB; the elimination's at N <= 2000, the reconstruction's at 4000); tip DOF (one batch)
# N = 1000 / 2000, 54 / 169 MB (62 / 177).  Before each batch was combined as it was done the
# residues of every batch were kept to the end, ~80 bytes per value and prime: 1846 MB at N = 2000,
# and over 16.8 GB at N = 8000 (stopped there), where the model now says about 6.6 GB.
_MEGABYTES_FIXED = 20
_BATCHES_HELD = 2
_RESULT_COPIES = 7.0


# -- the estimate and the engine ------------------------------------------------------------

@dataclass(frozen=True, repr=False)
class MultimodularEstimate(work.EstimateDisplay):
    """The cost of a multimodular run, known before it starts (the :mod:`~antires_sym.work` protocol).

    Attributes
    ----------
    N, lower, upper : int
        Size and half-bandwidths (in the solver's order).
    rhs : int
        Right-hand sides per prime: R f and the n columns of the modified DOF.
    stored_rows : int
        Rows of the triangle kept for the back substitution (from the first
        DOF needed down).
    bound_bits : int
        log2 of Hadamard's bound on the integer coefficients.
    primes : int
        Primes needed (each of PRIME_BITS bits), so that their product
        exceeds twice the bound.
    batches : int
        Batches of primes (the memory of one batch is bounded).
    seconds : float
        Expected CPU seconds (the time model of the module's source, on :data:`~antires_sym.work.REFERENCE`).
    megabytes : float
        Expected peak memory above the process's own (RSS, MB): one batch of
        primes (its triangle, windows, solution rows and residues, bounded by
        the batch size) and the coefficients asked for, each of up to
        ``bound_bits`` bits, in the copies that the reconstruction holds at
        once (the batches' integers, the product tree's two levels, the
        rationals and their polynomials).  With every DOF asked for this is
        most of it: N = 8000, about 5 GB.
    kernel : str
        The elimination kernel that runs (:func:`kernel`: ``"numpy"`` or ``"numba"``).
    dofs : int
        DOF whose numerators are computed.
    """

    N: int
    lower: int
    upper: int
    rhs: int
    stored_rows: int
    bound_bits: int
    primes: int
    batches: int
    seconds: float
    megabytes: float
    kernel: str = "numpy"
    dofs: int = 1

    @property
    def task(self):
        return f"multimodular exact Method 1 (N = {self.N}, {self.primes} primes)"

    def describe(self):
        return (f"multimodular exact Method 1: N = {self.N} (half-bandwidths {self.lower}/{self.upper}), "
                f"{self.dofs} DOF asked for, {self.rhs} right-hand sides, Hadamard bound {self.bound_bits} bits -> "
                f"{self.primes} primes of {PRIME_BITS} bits in {self.batches} batch(es), {self.kernel} kernel; about "
                f"{work._duration(self.seconds)} and "
                f"{self.megabytes:.0f} MB (estimate)")


def _plan(sy, nb, kmin, k=1, r=1):
    """(primes needed, lanes per batch, megabytes per lane) for a system, ``k`` DOF asked, rank ``r``."""
    bits = math.ceil(sy.bound_bits * (1 + 1e-9)) + 2   # M > 2 H, with room for the float log2
    count = 1
    while True:  # primes just below 2^26 have log2 p > 25.99
        if count * (PRIME_BITS - 0.01) >= bits:
            break
        count += 1
    Wc = sy.lo + sy.up + 1
    keep = sy.N - kmin
    # per prime: the stored triangle (int32, keep x (Wc + nb)), the diagonal, its prefix products and
    # inverses (float64, 3 x keep), the windows and the back-substitution buffer (float64), and what the
    # batch hands on for the n + k rows kept: the solution X and X[:, back] (float64, 2 (n + k) nb) and
    # Method 1's numerators, P and Q, their concatenation and canonical residues (4 k (r + 1) x 8 bytes).
    # The last two grow with the DOF asked: with every DOF they are most of a batch, so that they are
    # counted in its budget (N = 2000, all DOF: 1163 lanes and a peak RSS of 968 MB without them).
    per_lane = (4 * keep * (Wc + nb) + 24 * keep + 8 * (3 * (sy.lo + 1) * (Wc + nb) + (64 + Wc) * nb) +
                8 * (2 * (nb - 1 + k) * nb + 4 * k * (r + 1))) / 1e6
    lanes = max(16, int(_MEGABYTES_PER_BATCH / max(per_lane, 1e-9)))
    lanes = min(lanes, count + 8)
    return count, lanes, per_lane


# The numba kernel (_modp_numba): the elimination and back substitution _NUMBA_SPEEDUP times faster
# than the NumPy reference, after a fixed _NUMBA_FIXED per process.
# benchmarks/bench_speed.py section 8, beam chains, tip DOF, 2026-12-20 22:05-22:20, load 4-6: _eliminate
# warm (second call) 149 / 21.5 ms at N = 1000, 517 / 64.7 ms at 2000, 1.94 / 0.299 s at 4000,
# 10.3 / 1.35 s at 8000 (6.5-8.0x).  The constants are in the units of the NumPy constants above, which
# are about 2x the measurements (fitted at load 7-11: 5.3 s estimated for 1.94-2.24 s measured at N = 4000).
# The fixed part: until round 3, session 5, import numba and its target context on the first call
# (0.55-0.94 s measured, _NUMBA_FIXED = 1.0); now the kernel's object code cached by _modp_native and
# loaded with llvmlite alone: import llvmlite.binding and the load, 0.05-0.06 s measured (fresh - warm
# _eliminate at N = 500-1000, 2026-12-21 03:40, load 3.6), so _NUMBA_FIXED = 0.12: the choice changes where
# the fresh processes measured break even, N ~ 600 for a chain, tip DOF (numpy 154 / numba 187 ms at
# N = 500, 358 / 218 ms at 1000).  Before the object is on disk for this machine (the first run of an
# installation) numba compiles the kernel: 13-14 s CPU measured (_modp_numba.compiled and the object
# code), _NUMBA_BUILD = 28 in the model's units.
_NUMBA_SPEEDUP = 6.5
_NUMBA_FIXED = 0.12
_NUMBA_BUILD = 28.0


def _numba_fixed():
    """0 once this process has the numba kernel; _NUMBA_FIXED when its object code is cached; else _NUMBA_BUILD."""
    from . import _modp_native

    if _modp_native.loaded():
        return 0.0
    return _NUMBA_FIXED if _modp_native.cached() else _NUMBA_BUILD


def _numba_wins(sy, nb, kmin, count, lanes):
    """True when the numba kernel's elimination is estimated faster than NumPy's, its fixed cost included.

    Where it cannot win even with its code cached, llvmlite is not imported to look for the code.
    """
    from . import _modp_native

    numpy = _elimination_seconds(sy, nb, kmin, count, lanes, "numpy")
    if not _modp_native.loaded() and numpy * (1 - 1 / _NUMBA_SPEEDUP) <= _NUMBA_FIXED:
        return False
    return _elimination_seconds(sy, nb, kmin, count, lanes, "numba") < numpy


def _elimination_seconds(sy, nb, kmin, count, lanes, kern):
    Wc = sy.lo + sy.up + 1
    keep = sy.N - kmin
    entries = count * (sy.N * max(sy.lo, 1) * (Wc - 1 + nb) * 1.0 + keep * (Wc - 1) * nb * 0.7)
    batches = math.ceil(count / lanes)
    calls = batches * (sy.N + keep) * _CALLS_PER_STEP
    numpy = _SECONDS_PER_ENTRY * entries + _SECONDS_PER_CALL * calls
    return numpy / _NUMBA_SPEEDUP + _numba_fixed() if kern == "numba" else numpy


def _seconds(sy, nb, kmin, count, lanes, r, k, kern="numpy"):
    """The time model above, for ``k`` DOF asked for and a modification of rank ``r``."""
    values = (r + 1) * (1 + k)
    after = count * (_SECONDS_PER_DOF_PRIME * k + _SECONDS_PER_VALUE_PRIME * values * (count / 1000) ** _CRT_POWER +
                     _SECONDS_PER_REDUCTION * values * (count / 1000) ** _REDUCTION_POWER)
    return _SECONDS_FIXED + _elimination_seconds(sy, nb, kmin, count, lanes, kern) + after


def _megabytes(sy, count, lanes, per_lane, r, k):
    """The memory model above: the batches, or the copies of the V = (r + 1)(1 + k) coefficients of H bits."""
    result = (r + 1) * (1 + k) * sy.bound_bits / 8e6
    batch = per_lane * min(lanes, count) * (1 if count <= lanes else _BATCHES_HELD)
    return _MEGABYTES_FIXED + max(batch + result, _RESULT_COPIES * result)

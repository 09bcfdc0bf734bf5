"""Benchmark (and cross-check) of the exact antiresonance frequencies of one DOF of the 44-DOF helicopter.

Issue 10.  Run from anywhere::

    python benchmarks/bench_zeros.py              # about 15 s
    python benchmarks/bench_zeros.py --dof 35 --repeats 5

The problem: ``helicopter()``, the response x_k(w) of one DOF (default 31) to the rotor load.
"The engine" is everything ``antires zeros --dof 31`` computes: N_k(lambda) and
Delta(lambda) exactly (``zeros.response``: determinants at 45 integer points and
interpolation, or one elimination over ZZ[lambda]), the exact cancellation, and every
root certified to 30 digits with w and Hz correctly rounded (``spectrum(dps=30)``:
antiresonances, cancelled pairs, poles, zeros at no real frequency).  Beside it:

(a) python-control with Slycot: ``control.zeros`` (AB08ND) of the state-space form
    x' = [[0, I], [-M^-1 K, 0]] x + [0; M^-1 f] u, y = x_k, in float64 (its own
    build of the state space timed with it);
(b) the bordered pencil in lambda, ``pencil.frequencies`` (QZ on
    ([[K, f], [e_k^T, 0]], [[M, 0], [0, 0]])), float64;
(c) what the FRF plots did before issue 10: sign changes of a float response
    x_k(w) = (Z(w)^-1 f)_k on a grid of 1500 frequencies in [2, 150] rad/s refined
    by brentq, skipping the intervals that hold a float natural frequency.

Both float routes (a), (b) find deg N_k zeros (42 for DOF 31): the antiresonances
*and* the cancelled pairs, which they cannot tell apart; their largest relative
error against the certified values is printed.  (c) finds only the real zeros in
its band that are sign changes on its grid; its errors near 52 and 96 rad/s come
from the 1e10 hub spring (the float solve loses about ten digits there).

Times are CPU times (``time.process_time``), the median of ``--repeats`` runs,
with the load average printed beside them (the machine is shared).
"""

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402

from antires_sym import work, zeros
from antires_sym.engines import pencil  # noqa: E402
from antires_sym.models import helicopter  # noqa: E402


def cpu(fn, repeats):
    times, out = [], None
    for _ in range(repeats):
        t = time.process_time()
        out = fn()
        times.append(time.process_time() - t)
    return statistics.median(times), out


def engine(s, dof):
    x = zeros.response(s, dof)
    return x, x.spectrum(dps=30)


def state_space_zeros(s, dof):
    import control

    N = s.N
    K = np.array(s.K.to_Matrix(), dtype=float)
    M = np.array(s.M.to_Matrix(), dtype=float)
    f = np.array(s.f.to_Matrix(), dtype=float)[:, 0]
    X = np.linalg.solve(M, np.column_stack([K, f]))
    A = np.block([[np.zeros((N, N)), np.eye(N)], [-X[:, :N], np.zeros((N, N))]])
    B = np.concatenate([np.zeros(N), X[:, N]])[:, None]
    C = np.zeros((1, 2 * N))
    C[0, dof - 1] = 1.0
    return control.zeros(control.ss(A, B, C, np.zeros((1, 1))))


def grid_zeros(s, dof, lo=2.0, hi=150.0, samples=1500):
    """The pre-issue-10 plot markers: float sign changes on a grid, refined by brentq."""
    import scipy.linalg
    import scipy.optimize

    K = np.array(s.K.to_Matrix(), dtype=float)
    M = np.array(s.M.to_Matrix(), dtype=float)
    f = np.array(s.f.to_Matrix(), dtype=float)[:, 0]
    lam = scipy.linalg.eigvals(K, M)
    res = np.sqrt(np.abs(lam[np.isfinite(lam)].real))
    k = dof - 1

    def x(w):
        return np.linalg.solve(K - w * w * M, f)[k]

    ws = np.geomspace(lo, hi, samples)
    xs = np.array([x(w) for w in ws])
    out = []
    for i in np.where(np.sign(xs[:-1]) * np.sign(xs[1:]) < 0)[0]:
        a, b = ws[i], ws[i + 1]
        if np.any((res >= a) & (res <= b)):
            continue
        out.append(scipy.optimize.brentq(x, a, b, xtol=1e-12))
    return np.array(out)


def worst_relative(float_lams, exact_lams):
    """Largest relative distance from each exact lambda to its nearest float one (one to one)."""
    left = list(float_lams)
    worst = 0.0
    for e in exact_lams:
        i = int(np.argmin([abs(z - e) for z in left]))
        z = left.pop(i)
        worst = max(worst, abs(z - e) / max(abs(e), 1.0))
    return worst, len(left)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--dof", type=int, default=31)
    ap.add_argument("--repeats", type=int, default=9)
    ap.add_argument("--chains", type=int, nargs="*", default=[20, 40, 60], metavar="N_ELEMENTS",
                    help="also time cantilever beam chains of these many elements (N = 2 x), tip DOF, both routes")
    args = ap.parse_args(argv)
    s = helicopter()
    load = os.getloadavg()
    print(f"44-DOF helicopter, DOF {args.dof}, all zeros certified to 30 digits; CPU times, median of "
          f"{args.repeats}; load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}")
    t_eng, (x, sp) = cpu(lambda: engine(s, args.dof), args.repeats)
    t_build, _ = cpu(lambda: zeros.response(s, args.dof), args.repeats)
    t_ctl, zs = cpu(lambda: state_space_zeros(s, args.dof), args.repeats)
    t_pen, pr = cpu(lambda: pencil.frequencies(s, args.dof), args.repeats)
    t_grid, gz = cpu(lambda: grid_zeros(s, args.dof), max(1, args.repeats // 3))

    n, _ = x.full()
    from antires_sym.roots import isolate

    exact = [complex(r.value) for r in isolate(n, 30) for _ in range(r.multiplicity)]
    exact2 = [z for z in exact for _ in range(2)]
    e_ctl, left_ctl = worst_relative(-(zs * zs), exact2)
    e_pen, left_pen = worst_relative(pr.finite, exact)
    band = [float(f) for f in sp.antiresonances if 2 <= float(f) <= 150]
    gerr = max((min(abs(g - b) for g in gz) for b in band), default=float("nan"))

    rows = [
        ("this engine: N_k, Delta exact, cancelled, all roots certified (30 digits)", t_eng,
         f"{len(sp.antiresonances)} antiresonances, {len(sp.cancelled)} cancelled pairs, {len(sp.poles)} poles, "
         f"{len(sp.other_zeros)} at no real frequency"),
        ("... of which the exact polynomials (zeros.response)", t_build, f"method {x.pencil.method}"),
        ("(a) python-control + Slycot: control.zeros of the state space", t_ctl,
         f"{len(zs)} zeros in s (= 2 x {len(zs) // 2}); worst rel. error in lambda {e_ctl:.1e}; "
         "cancelled pairs not told apart"),
        ("(b) bordered pencil in lambda (pencil.frequencies, QZ)", t_pen,
         f"{len(pr.finite)} finite zeros; worst rel. error {e_pen:.1e}; cancelled pairs not told apart"),
        ("(c) float grid sign changes + brentq in [2, 150] (old plot markers)", t_grid,
         f"{len(gz)} of {len(band)} antiresonances in the band; worst error {gerr:.3g} rad/s"),
    ]
    width = max(len(r[0]) for r in rows)
    print(f"{'method':<{width}}  {'CPU time':>10}  {'x engine':>8}  result")
    for name, t, note in rows:
        print(f"{name:<{width}}  {t * 1e3:>8.1f} ms  {t / t_eng:>8.2f}  {note}")
    print(f"goal: the engine under 0.5 s: {'met' if t_eng < 0.5 else 'MISSED'} ({t_eng:.3f} s)")
    if left_ctl or left_pen:
        print(f"float zeros left unmatched: control {left_ctl}, pencil {left_pen}")
    near = [(f.w, min(gz, key=lambda g, v=float(f): abs(g - v))) for f in sp.antiresonances
            if 50 < float(f) < 100]
    for w_exact, g in near:
        print(f"  exact {w_exact[:16]} rad/s   old float marker {g:.10f}   difference {g - float(w_exact):+.2e}")
    if args.chains:
        from antires_sym.models.chain import beam_chain

        print("cantilever beam chains, tip DOF: the exact polynomials by each route (equal: checked ==), then "
              "all roots certified to 30 digits; CPU s, one run each")
        for n in args.chains:
            c = beam_chain(n)
            out = {}
            for method in ("dense", "banded"):
                t = time.process_time()
                with work.reporting(None):  # the estimate and progress lines of long work: not here
                    out[method] = zeros.response(c, c.N - 1, method=method)
                out[method + " s"] = time.process_time() - t
            assert out["dense"].numerator == out["banded"].numerator
            assert out["dense"].denominator == out["banded"].denominator
            t = time.process_time()
            nsp = out["banded"].spectrum(dps=30)
            t_roots = time.process_time() - t
            est = zeros._Pencil(c, method="banded").estimate(zeros._load_column(c, None)[0])
            print(f"  N = {c.N:>4}: dense {out['dense s']:7.2f}  banded {out['banded s']:7.2f} "
                  f"(estimate {est.seconds:6.2f})  roots {t_roots:6.2f}  "
                  f"[{len(nsp.antiresonances)} antiresonances, {len(nsp.poles)} poles]")


if __name__ == "__main__":
    main()

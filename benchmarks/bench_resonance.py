"""Natural frequencies as targets on the 44-DOF helicopter: mixed antiresonance + resonance systems, exactly,
beside a float many-start Newton.

    python benchmarks/bench_resonance.py [--starts 2000] [--dps 30]

For each case: CPU time of each stage of ``antires_sym.multi.solve`` (response: the exact g_k / Delta
at every target frequency, resonance targets included; elimination; certification; spill-over: the
certified margins of every design to its antiresonance targets; sturm: the exact count of which mode
each resonance target assigns and of the natural frequencies in the avoidance band), the complex /
real / realizable solutions beside the bound, and a vectorized float64 Newton from random starts in
[-1.5, 4]^p on the same equations (``bench_multi.newton``): its time and how many of the certified
real solutions it found.  Newton has no count to stop at and says nothing of the solutions it
missed; the exact count is complete (every complex solution, the number beside the bound).  The goal:
a 2 x 2 mixed system (one antiresonance, one resonance) in < 2 s.
"""

import argparse
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))
sys.path.insert(0, os.path.dirname(__file__))

from bench_multi import newton  # noqa: E402

from antires_sym.methods.appendant import point_mass  # noqa: E402
from antires_sym.methods.modification import Modification  # noqa: E402
from antires_sym.models import helicopter  # noqa: E402
from antires_sym.multi import solve  # noqa: E402

CASES = [
    ("2x2 stiffness 12,19 + mass 14,17; DOF 31 @ 60, resonance @ 50; avoid 54:66",
     lambda: [Modification((12, 19)), Modification((14, 17), "mass")], ["31@60"], [50], ["54:66"]),
    ("2x2 stiffness 12,19 + point mass @27; DOF 31 @ 60, resonance @ 90",
     lambda: [Modification((12, 19)), point_mass(27, 1)], ["31@60"], [90], []),
    ("2x2 stiffness 12 + stiffness 19; DOF 31 @ 60, resonance @ 50",
     lambda: [Modification((12,)), Modification((19,))], ["31@60"], [50], []),
    ("1x1 stiffness 12,19; resonance @ 50",
     lambda: [Modification((12, 19))], [], [50], []),
]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--starts", type=int, default=2000)
    ap.add_argument("--dps", type=int, default=30)
    ap.add_argument("--repeat", type=int, default=3, help="repeated calls of the first case, same process")
    args = ap.parse_args()
    s = helicopter()
    rng = np.random.default_rng(1)
    print(f"load average {' '.join(f'{v:.1f}' for v in os.getloadavg())} (2 cores, shared); CPU seconds "
          f"(time.process_time); dps = {args.dps}; Newton from {args.starts} starts")
    head = (f"{'case':<76} {'resp':>6} {'elim':>6} {'certif':>6} {'spill':>6} {'sturm':>6} {'total':>6} {'wall':>6}"
            f"  {'cplx/bound':>10} {'real':>4} {'ok':>3}  {'newton':>7} {'found':>9}")
    print(head)
    for name, groups, targets, resonances, avoid in CASES:
        t0, w0 = time.process_time(), time.perf_counter()
        r = solve(s, groups(), targets, resonances=resonances, avoid=avoid, dps=args.dps)
        total, wall = time.process_time() - t0, time.perf_counter() - w0
        t = r.timings
        t1 = time.process_time()
        found = newton(r.equations, len(r.groups), args.starts, rng)
        tn = time.process_time() - t1
        exact = [np.array([float(b.mid()) for b in sol.balls]) for sol in r.solutions]
        matched = sum(1 for x in exact if any(np.allclose(x, y, rtol=1e-6, atol=1e-9) for y in found))
        ok = sum(sol.realizable for sol in r.solutions)
        print(f"{name:<76} {t['response']:6.3f} {t['elimination']:6.3f} {t['certification']:6.3f} "
              f"{t['spillover']:6.3f} {t.get('sturm', 0.0):6.3f} {total:6.3f} {wall:6.2f}  "
              f"{r.complex_solutions:>4}/{r.bound:<5} {len(r.solutions):>4} {ok:>3}  {tn:7.3f} "
              f"{matched:>3} of {len(exact):<3}")
    name, groups, targets, resonances, avoid = CASES[0]
    totals = []
    for _ in range(args.repeat):
        t0 = time.process_time()
        solve(s, groups(), targets, resonances=resonances, avoid=avoid, dps=args.dps)
        totals.append(time.process_time() - t0)
    if totals:
        print(f"{name}: repeated {args.repeat} times, CPU s {' '.join(f'{t:.3f}' for t in totals)}")
    print(f"BLAS threads: OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS', 'unset')} (process_time counts "
          "every thread: a multithreaded BLAS spinning on 44 x 44 eigenproblems adds CPU time under load)")
    print(f"load average at the end {' '.join(f'{v:.1f}' for v in os.getloadavg())}")


if __name__ == "__main__":
    main()

"""Benchmark of ``antires search`` and ``antires sweep`` on the executor: throughput, scaling, overhead.

Run from anywhere (the package need not be installed)::

    python benchmarks/bench_search.py            # about 10 minutes on 2 loaded cores
    python benchmarks/bench_search.py --quick    # a subset of every figure, about 2 minutes

Search (the search's goal): every subset of size <= 2 of the helicopter's 21
elements x each property it has (441 candidates: the hub spring has no mass)
x the 22 fuselage DOF at w = 60, every root certified, designed values,
certified dp/dw, margins; serially (``workers=0``), on a LocalCluster of 1 and
of 2 workers, with certified margins (the default of ``antires search``),
then with the float margins and none.
Printed: CPU seconds of this process (serial rows: the whole work), wall
seconds, candidates and designs (candidate x DOF) per second, the speed-up.
The task overhead per batch is measured on empty batches: serial, and Dask's
round trip per task on 1 and 2 workers; and the machine's own ceiling for two
busy processes (a pure-Python workload alone and two at once, no Dask).

Sweep (the sweep's goal): a 10,000-point frequency sweep of Method 1 (elements
12 and 19, DOF 31, w = 50..70) by the pencil route (the host's receptance
entries built once as rational functions of w^2) against a solve per point
(timed on 500 points: its cost is linear in the points), serially and on 2
workers.

Load: the machine is shared (``uptime`` is printed beside every figure); CPU
time is the measure that load disturbs least, but on two shared cores even it
varies by up to ~1.5x, and wall times of Dask runs vary more.  Speed is
measured here, never asserted in a test.
"""

import argparse
import os
import sys
import time
from pathlib import Path

for _name in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):  # as `antires search` does
    os.environ.setdefault(_name, "1")
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from antires_sym import executor  # noqa: E402
from antires_sym.methods.modification import Modification  # noqa: E402
from antires_sym.models.helicopter import FUSELAGE_DOFS, helicopter  # noqa: E402
from antires_sym.search import candidates, search  # noqa: E402
from antires_sym.sweep import frequencies, sweep  # noqa: E402


def load():
    return os.getloadavg()[0]


def timed(fn):
    l0, c0, t0 = load(), time.process_time(), time.perf_counter()
    out = fn()
    return out, time.process_time() - c0, time.perf_counter() - t0, (l0 + load()) / 2


def _noop(ctx, payload):
    return payload


def _spin(n):
    """A fixed pure-Python workload; returns the wall seconds it took in its own process."""
    t = time.perf_counter()
    x = 0
    for i in range(n):
        x += i * i % 7
    return time.perf_counter() - t


def ceiling(n=15_000_000, repeat=5):
    """What two busy processes get on this machine: 2 x (time alone) / (time side by side).

    The same workload in one process, then in two at once (spawned like Dask's
    workers), ``repeat`` times: (median, least, largest) ratio.  2.0 on two
    whole cores; a VM whose host takes CPU away when both are busy gives less,
    and no search scales better than this.
    """
    import multiprocessing
    import statistics

    ctx = multiprocessing.get_context("spawn")
    ratios = []
    with ctx.Pool(2) as pool:
        for _ in range(repeat):
            (alone,) = pool.map(_spin, [n], chunksize=1)
            both = pool.map(_spin, [n, n], chunksize=1)
            ratios.append(2 * alone / max(both))
    return statistics.median(ratios), min(ratios), max(ratios)


def overhead(n=200):
    """Seconds per empty batch: serial, and on Dask (1 and 2 workers, cluster start-up excluded)."""
    out = {}
    batches = [executor.Batch(f"b{i}", i) for i in range(n)]
    t = time.perf_counter()
    executor.run(_noop, None, batches, workers=0)
    out["serial"] = (time.perf_counter() - t) / n
    import distributed

    for w in (1, 2):
        cluster = distributed.LocalCluster(n_workers=w, threads_per_worker=1, dashboard_address=None,
                                           silence_logs=40)
        try:
            t = time.perf_counter()
            executor.run(_noop, None, batches, scheduler=cluster.scheduler_address)
            out[f"dask {w}"] = (time.perf_counter() - t) / n
        finally:
            cluster.close()
    return out


def bench_search(quick):
    s = helicopter()
    cands = candidates(s, max_size=2)
    if quick:
        cands = cands[::8]
    dofs = FUSELAGE_DOFS
    print(f"search: {len(cands)} candidates x {len(dofs)} fuselage DOF at w = 60 "
          f"({len(cands) * len(dofs)} designs), dps 15")
    print(f"  {'margins':<10} {'executor':<18} {'CPU s':>7} {'wall s':>7} {'cand/s':>7} {'designs/s':>9} "
          f"{'speed-up':>8} {'load':>5}  rows / realizable")
    runs = [("certified", 0), ("certified", 1), ("certified", 2), ("float", 0), ("float", 2), ("none", 0)]
    base = {}
    for margins, workers in runs:
        res, cpu, wall, ld = timed(lambda m=margins, w=workers: search(s, cands, dofs, ws=[60], dps=15, margins=m,
                                                                       workers=w))
        key = margins
        if workers == 0:
            base[key] = wall
        speed = f"{base[key] / wall:.2f}x" if key in base and workers else ""
        good = sum(r.cls == "antiresonance" for r in res.rows)
        where = "serial" if workers == 0 else f"LocalCluster {workers}"
        print(f"  {margins:<10} {where:<18} {cpu:>7.1f} {wall:>7.1f} {len(cands) / wall:>7.1f} "
              f"{len(cands) * len(dofs) / wall:>9.0f} {speed:>8} {ld:>5.1f}  {len(res.rows)} / {good}", flush=True)
    ov = overhead(60 if quick else 200)
    print("task overhead per batch (empty batches): " +
          ", ".join(f"{k} {v * 1e3:.2f} ms" for k, v in ov.items()))
    med, lo, hi = ceiling()
    print(f"machine ceiling: two busy processes do {med:.2f}x the work of one (median of 5, {lo:.2f}-{hi:.2f}; "
          f"pure Python, no Dask; 2.00x on two whole cores; load {load():.1f})")


def bench_sweep(quick):
    s = helicopter()
    d = Modification((12, 19))
    n = 1000 if quick else 10_000
    ws = frequencies("50", "70", n)
    print(f"sweep: Method 1, elements 12 and 19, DOF 31, {n} points w = 50..70, dps 15")
    (a,), cpu, wall, ld = timed(lambda: sweep(s, d, 31, ws, dps=15, route="pencil"))
    print(f"  pencil route, serial:       CPU {cpu:6.1f} s, wall {wall:6.1f} s  ({cpu / n * 1e3:.2f} ms CPU a point, "
          f"load {ld:.1f})", flush=True)
    m = 100 if quick else 500
    (b,), cpu_s, wall_s, ld = timed(lambda: sweep(s, d, 31, ws[:m], dps=15, route="solve"))
    print(f"  solve per point, serial:    CPU {cpu_s:6.1f} s on {m} points = {cpu_s / m * 1e3:.2f} ms a point "
          f"-> {cpu_s / m * n:.0f} s for {n} (load {ld:.1f})")
    same = all([(str(r.root.factor), r.cls, r.text) for r in p.roots] ==
               [(str(r.root.factor), r.cls, r.text) for r in q.roots] for p, q in zip(a.points[:m], b.points))
    print(f"  the two routes agree on the first {m} points: {same}")
    (c,), cpu, wall, ld = timed(lambda: sweep(s, d, 31, ws, dps=15, route="pencil", workers=2))
    print(f"  pencil route, LocalCluster 2: wall {wall:6.1f} s (this process's CPU {cpu:.1f} s, load {ld:.1f})")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="a subset of every figure")
    ap.add_argument("--only", choices=("search", "sweep"), default=None)
    args = ap.parse_args()
    print(f"load average at start: {os.getloadavg()}")
    if args.only in (None, "search"):
        bench_search(args.quick)
    if args.only in (None, "sweep"):
        bench_sweep(args.quick)


if __name__ == "__main__":
    main()

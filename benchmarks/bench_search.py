"""Benchmark of ``antires search`` and ``antires sweep`` on the executor: throughput, scaling, overhead.

Run from anywhere (the package need not be installed)::

    python benchmarks/bench_search.py            # about 10 minutes on 2 loaded cores
    python benchmarks/bench_search.py --quick    # a subset of every figure, about 2 minutes

Search (the search's goal): every subset of size <= 2 of the helicopter's 21
elements x each property it has (441 candidates: the hub spring has no mass)
x the 22 fuselage DOF at w = 60, every root certified, designed values,
certified dp/dw, margins; serially (``workers=0``), on the local process pool
of 1 and of 2 workers (``workers=N``, :mod:`antires_sym.executor.pool`), and on
a Dask LocalCluster of 2 (the previous local route, now reached by
``scheduler=``: its start and close counted, as they were), with certified
margins (the default of ``antires search``), then with the float margins and
none.  Each pool run starts its own forkserver, as a fresh ``antires search
--workers N`` does (its imports counted).
Printed: CPU seconds of this process (serial rows: the whole work), wall
seconds, candidates and designs (candidate x DOF) per second, the speed-up.
The task overhead per batch is measured on empty batches: serial, the pool's
and Dask's round trip per task on 1 and 2 workers (start-up excluded); and the
machine's own ceiling for two busy processes (a pure-Python workload alone and
two at once).

Sweep (the sweep's goal): a 10,000-point frequency sweep of Method 1 (elements
12 and 19, DOF 31, w = 50..70) by the pencil route (the host's receptance
entries built once as rational functions of w^2) against a solve per point
(timed on 500 points: its cost is linear in the points), serially and on 2
workers.

Against the previous code (``--previous DIR``: a copy of it, e.g. ``git archive main | tar -x -C DIR``):
the same certified serial search run by that copy in a child process in the same run (its CPU
seconds: the child's process time around the search), and its JSON Lines compared byte for byte
with this code's.  Against a float brute force: per candidate the float Method 1 response
(``response_float``) and the float roots of each target DOF, with the certified realizable
antiresonances it misses (no float root within 1e-3, or 1e-6, relatively) and the ones it invents.
``--goal`` runs only the search goal's rows (certified: serial, previous code, 2 workers, Dask's 2; the brute
force; ``--goal serial`` without the 2 workers; with ``--only search`` no sweep), each goal on a
line of its own: ``GOAL serial: ... MET`` (or ``MISSED``) and ``GOAL 2 workers: ... MET``.
``--methods fork,spawn`` adds the certified search on 2 workers started by those methods (the package
uses forkserver; fork inherits this process's warm caches, spawn imports in each worker).
``--ab PAIRS --previous DIR``: only the previous code and this one side by side (each pair's two
searches at the same time, in child processes) on 111 candidates, the fair comparison on a loaded machine.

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


def fresh_server():
    """Stop this process's forkserver (if one runs): the next pool starts its own, as a fresh process does."""
    import multiprocessing.forkserver

    stop = getattr(multiprocessing.forkserver._forkserver, "_stop", None)  # CPython's, for its own tests
    if stop is not None:
        stop()


def on_dask(fn, workers):
    """``fn(scheduler=ADDR)`` on a Dask LocalCluster of ``workers`` started and closed here (the previous route)."""
    import logging

    import distributed

    with distributed.LocalCluster(n_workers=workers, threads_per_worker=1, dashboard_address=None,
                                  silence_logs=logging.CRITICAL) as cluster:
        return fn(scheduler=cluster.scheduler_address)


def overhead(n=200):
    """Seconds per empty batch: serial, on the pool and on Dask (1 and 2 workers, start-up excluded)."""
    out = {}
    batches = [executor.Batch(f"b{i}", i) for i in range(n)]
    t = time.perf_counter()
    executor.run(_noop, None, batches, workers=0)
    out["serial"] = (time.perf_counter() - t) / n
    for w in (1, 2):
        executor.run(_noop, None, batches[:w], workers=w)  # the server started, the module imported
        t = time.perf_counter()
        executor.run(_noop, None, batches, workers=w)
        out[f"pool {w}"] = (time.perf_counter() - t) / n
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


_PREVIOUS = """
import os, sys, time
for n in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(n, "1")
from antires_sym.models.helicopter import FUSELAGE_DOFS, helicopter
from antires_sym.search import candidates, search
s = helicopter()
cands = candidates(s, max_size=2)[::int(sys.argv[1])]
c, t = time.process_time(), time.perf_counter()
res = search(s, cands, FUSELAGE_DOFS, ws=[60], dps=15, margins="certified", workers=0)
cpu, wall = time.process_time() - c, time.perf_counter() - t
open(sys.argv[2], "w").write(res.to_jsonl())
import antires_sym
print(cpu, wall, len(res.rows), sum(r.cls == "antiresonance" for r in res.rows), os.path.dirname(antires_sym.__file__))
"""


def previous_search(path, step):
    """The certified serial search by the previous code at ``path`` (a child process): (CPU s, wall s, rows,
    realizable, JSON Lines).  The CPU is the child's process time around the search (as this process's
    rows: imports and the model's build left out)."""
    import subprocess
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "rows.jsonl")
        env = dict(os.environ, PYTHONPATH=str(Path(path).resolve()))
        # cwd a scratch directory: ``python -c`` puts the cwd first on sys.path, before PYTHONPATH
        done = subprocess.run([sys.executable, "-c", _PREVIOUS, str(step), out], env=env, check=True,
                              capture_output=True, text=True, cwd=tmp)
        cpu, wall, rows, good, where = done.stdout.split()
        _check_code(where, path)
        with open(out) as fh:
            text = fh.read()
    return float(cpu), float(wall), int(rows), int(good), text


def _check_code(where, path):
    """The child imported antires_sym from ``path`` (not from its cwd or an installed copy)."""
    if Path(where).resolve() != (Path(path).resolve() / "antires_sym"):
        raise SystemExit(f"the child ran the code in {where}, not in {path}")


def _child(path, step, out):
    import subprocess

    env = dict(os.environ, PYTHONPATH=str(Path(path).resolve()))
    # cwd the output's directory: ``python -c`` puts the cwd first on sys.path, before PYTHONPATH
    return subprocess.Popen([sys.executable, "-c", _PREVIOUS, str(step), out], env=env, stdout=subprocess.PIPE,
                            text=True, cwd=os.path.dirname(out))


def ab(previous, pairs, step=4):
    """The previous code (A) and this one (B) side by side: each pair's two searches run at the same time,
    each in its own child process, on every ``step``-th candidate, so that both see the same load (runs one
    after the other see different loads on a shared machine: up to 1.5x apart in CPU time here)."""
    import statistics
    import tempfile

    here = Path(__file__).resolve().parents[1]
    n = len(candidates(helicopter(), max_size=2)[::step])
    print(f"A/B: {n} candidates (every {step}th) x 22 DOF, certified serial, previous (A) and this code (B) "
          f"at the same time, {pairs} pairs, CPU s of each child's search")
    ratios, same = [], True
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(pairs):
            l0 = load()
            outs = {v: os.path.join(tmp, f"{v}{i}.jsonl") for v in "AB"}
            procs = {v: _child(previous if v == "A" else here, step, outs[v]) for v in "AB"}
            got = {}
            for v, p in procs.items():
                text, _ = p.communicate()
                if p.returncode:
                    raise SystemExit(f"the {v} search failed (exit {p.returncode})")
                cpu, wall, rows, good, where = text.split()
                _check_code(where, previous if v == "A" else here)
                got[v] = (float(cpu), float(wall), rows, good)
            with open(outs["A"]) as fa, open(outs["B"]) as fb:
                same = same and fa.read() == fb.read()
            ratios.append(got["B"][0] / got["A"][0])
            print(f"  pair {i + 1}: A CPU {got['A'][0]:6.1f} s (wall {got['A'][1]:6.1f}), "
                  f"B CPU {got['B'][0]:6.1f} s (wall {got['B'][1]:6.1f}), B/A {ratios[-1]:.2f}, "
                  f"load {(l0 + load()) / 2:4.1f}, rows {got['B'][2]} / {got['B'][3]}", flush=True)
    print(f"  median B/A CPU {statistics.median(ratios):.2f} (range {min(ratios):.2f}-{max(ratios):.2f}); "
          f"JSON Lines {'identical' if same else 'DIFFERENT'} (cmp)")


def brute_force(s, cands, dofs, w, rows, tol=1e-6):
    """The float brute force: float Method 1 response and float roots per candidate and DOF.

    (seconds of CPU, certified realizable antiresonances it misses, float "antiresonances" it invents,
    certified realizable antiresonances): a certified one is found when a float root lies within ``tol``
    relatively (each float root matched once); a float root that is real (imaginary part below 1e-9 of it)
    and > -1 and matches none is invented.
    """
    import numpy as np

    truth = {}
    for r in rows:
        if r.cls == "antiresonance":
            truth.setdefault((r.candidate, r.dof), []).append(float(r.value))
    c0 = time.process_time()
    found = {}
    for c in cands:
        fr = c.design(s).response_float(s, w, reduce_rank=True)
        for k in dofs:
            z = np.asarray(fr.roots(k), dtype=complex)
            found[(c.index, k)] = [x.real for x in z if abs(x.imag) <= 1e-9 * max(1, abs(x)) and x.real > -1]
    cpu = time.process_time() - c0
    missed = invented = total = 0
    for key in set(truth) | set(found):
        t, f = truth.get(key, []), list(found.get(key, []))
        total += len(t)
        for v in t:
            hit = [x for x in f if abs(x - v) <= tol * max(1, abs(v))]
            if hit:
                f.remove(hit[0])
            else:
                missed += 1
        invented += len(f)
    return cpu, missed, invented, total


def start_method(method):
    """The pool's start method for the runs inside (``pool.start_method`` patched; None: the package's own)."""
    import contextlib

    from antires_sym.executor import pool

    @contextlib.contextmanager
    def patched():
        own = pool.start_method
        if method is not None:
            pool.start_method = lambda: method
        try:
            yield
        finally:
            pool.start_method = own

    return patched()


def bench_search(quick, previous=None, goal=False, methods=()):
    s = helicopter()
    cands = candidates(s, max_size=2)
    step = 8 if quick else 1
    cands = cands[::step]
    dofs = FUSELAGE_DOFS
    print(f"search: {len(cands)} candidates x {len(dofs)} fuselage DOF at w = 60 "
          f"({len(cands) * len(dofs)} designs), dps 15")
    print(f"  {'margins':<10} {'executor':<18} {'CPU s':>7} {'wall s':>7} {'cand/s':>7} {'designs/s':>9} "
          f"{'speed-up':>8} {'load':>5}  rows / realizable")
    runs = [("certified", 0), ("certified", 1), ("certified", 2), ("certified", "dask"), ("float", 0), ("float", 2),
            ("none", 0)]
    if goal:
        runs = [("certified", 0)] + ([("certified", 2), ("certified", "dask")] if goal != "serial" else [])
    runs += [("certified", f"2 {m}") for m in methods]
    base, serial_rows, serial_jsonl = {}, None, None
    for margins, workers in runs:
        def run(m=margins, w=workers):
            if w == "dask":
                return on_dask(lambda **kw: search(s, cands, dofs, ws=[60], dps=15, margins=m, **kw), 2)
            fresh_server()
            n, _, method = str(w).partition(" ")
            with start_method(method or None):
                return search(s, cands, dofs, ws=[60], dps=15, margins=m, workers=int(n))

        res, cpu, wall, ld = timed(run)
        key = margins
        if workers == 0:
            base[key] = wall
        elif serial_jsonl is not None and margins == "certified" and res.to_jsonl() != serial_jsonl:
            raise SystemExit(f"the rows on {workers} differ from the serial rows")
        if (margins, workers) == ("certified", 0):
            serial_rows = res.rows
            serial_jsonl = res.to_jsonl()
        speed = f"{base[key] / wall:.2f}x" if key in base and workers else ""
        good = sum(r.cls == "antiresonance" for r in res.rows)
        where = {0: "serial", "dask": "Dask LocalCluster 2"}.get(workers, f"pool {workers}")
        print(f"  {margins:<10} {where:<18} {cpu:>7.1f} {wall:>7.1f} {len(cands) / wall:>7.1f} "
              f"{len(cands) * len(dofs) / wall:>9.0f} {speed:>8} {ld:>5.1f}  {len(res.rows)} / {good}", flush=True)
        if goal and margins == "certified" and step == 1 and workers in (0, 2):
            if workers == 0:
                print(f"  GOAL serial: certified search of the 441 candidates < 30 s CPU: {cpu:.1f} s "
                      f"{'MET' if cpu < 30 else 'MISSED'} (load {ld:.1f})", flush=True)
            else:
                print(f"  GOAL {workers} workers: >= 1.6x the serial wall on an idle machine: "
                      f"{base[key] / wall:.2f}x {'MET' if base[key] / wall >= 1.6 else 'MISSED'} "
                      f"(load {ld:.1f}{'' if ld < 1.5 else ': not idle, not a measure of the goal'})", flush=True)
        if (margins, workers) == ("certified", 0) and previous is not None:
            l0 = load()
            cpu_p, wall_p, rows_p, good_p, text = previous_search(previous, step)
            same = "identical" if text == serial_jsonl else "DIFFERENT"
            print(f"  {'certified':<10} {'serial, previous':<18} {cpu_p:>7.1f} {wall_p:>7.1f} "
                  f"{len(cands) / wall_p:>7.1f} {len(cands) * len(dofs) / wall_p:>9.0f} {'':>8} "
                  f"{(l0 + load()) / 2:>5.1f}  {rows_p} / {good_p}  JSON Lines {same} (cmp); "
                  f"CPU {cpu / cpu_p:.2f}x of the previous", flush=True)
    if serial_rows is not None:
        l0 = load()
        cpu_b = None
        for tol in (1e-3, 1e-6):
            cpu, missed, invented, total = brute_force(s, cands, dofs, 60, serial_rows, tol)
            cpu_b = cpu if cpu_b is None else min(cpu_b, cpu)
            print(f"  float brute force (response_float + float roots, no margins), within {tol:g}: misses "
                  f"{missed} of {total} certified realizable antiresonances ({100 * missed / max(total, 1):.0f} %), "
                  f"invents {invented}", flush=True)
        print(f"  float brute force: CPU {cpu_b:.1f} s ({cpu_b / len(cands) * 1e3:.1f} ms a candidate), "
              f"load {(l0 + load()) / 2:.1f}", flush=True)
    if goal:
        return
    ov = overhead(60 if quick else 200)
    print("task overhead per batch (empty batches): " +
          ", ".join(f"{k} {v * 1e3:.2f} ms" for k, v in ov.items()))
    med, lo, hi = ceiling()
    print(f"machine ceiling: two busy processes do {med:.2f}x the work of one (median of 5, {lo:.2f}-{hi:.2f}; "
          f"pure Python; 2.00x on two whole cores; load {load():.1f})")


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
    fresh_server()
    (c,), cpu, wall, ld = timed(lambda: sweep(s, d, 31, ws, dps=15, route="pencil", workers=2))
    print(f"  pencil route, pool 2:       wall {wall:6.1f} s (this process's CPU {cpu:.1f} s, load {ld:.1f})")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="a subset of every figure")
    ap.add_argument("--only", choices=("search", "sweep"), default=None)
    ap.add_argument("--previous", metavar="DIR", default=None,
                    help="a copy of the previous code (git archive main | tar -x -C DIR): its search beside this one")
    ap.add_argument("--goal", nargs="?", const="all", choices=("all", "serial"), default=None,
                    help="only the search goal's rows: certified serial (and --previous), 2 workers (not with "
                         "--goal serial), brute force")
    ap.add_argument("--methods", default="", metavar="M,M",
                    help="also the certified search on 2 workers started by these multiprocessing methods "
                         "(fork, spawn, forkserver): the alternatives to the package's own")
    ap.add_argument("--ab", type=int, metavar="PAIRS", default=0,
                    help="with --previous: only PAIRS of the previous code and this one side by side (111 candidates)")
    args = ap.parse_args()
    print(f"load average at start: {os.getloadavg()}")
    if args.ab:
        if args.previous is None:
            ap.error("--ab needs --previous DIR")
        ab(args.previous, args.ab)
        return
    if args.only in (None, "search"):
        bench_search(args.quick, args.previous, args.goal, [m for m in args.methods.split(",") if m])
    if args.only in (None, "sweep"):
        bench_sweep(args.quick)


if __name__ == "__main__":
    main()

"""Exact Method 1 by stage: CPU time and memory of each engine's stages, beam chains, tip or all DOF.

Run from anywhere::

    python benchmarks/bench_memory.py                       # N = 1000, 2000; both engines; tip and all DOF
    python benchmarks/bench_memory.py --sizes 1000 --engines multimodular --dofs all

Each case runs in its own process (its peak RSS is its own).  The stages are
marked by wrapping the engine's functions (nothing else changes):

- multimodular: ``prepare`` (the integer system), ``eliminate`` (every batch:
  ``_eliminate``), ``method1`` (``_method1_mod`` and the residues kept,
  ``_canonical``), ``crt`` (``_crt``), ``rationals`` (each c / P(0) to lowest
  terms), ``polys`` (the Poly of each DOF);
- banded / dense: ``solve`` (the n + 1 receptance columns), ``method1`` (G,
  the resolvent), ``numerators`` (every row of R[:, m] C U and its Poly).

For each stage: CPU seconds, the RSS at its end and the peak RSS reached by its
end (``ru_maxrss``: the stage where the peak rises is the one that set it),
in MB, beside the engines' memory estimates (``engine_megabytes``).  These
figures are where the constants of the memory models in
``engines/multimodular.py`` and ``engines/banded.py`` come from.
"""

import argparse
import json
import math
import os
import resource
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)  # the workers import antires_sym from PYTHONPATH (this tree, or --previous)


def _rss_now():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 1e6


def _rss_peak():
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024 / 1e6


class _Stages:
    def __init__(self):
        self.rows, self.name, self.c0 = [], None, None

    def enter(self, name):
        if name == self.name:
            return
        self.close()
        self.name, self.c0 = name, time.process_time()

    def close(self):
        if self.name is not None:
            prev = [r for r in self.rows if r[0] == self.name]
            cpu = time.process_time() - self.c0
            if prev:  # a stage entered again (one per batch of primes): summed
                prev[0][1] += cpu
                prev[0][2], prev[0][3] = _rss_now(), _rss_peak()
            else:
                self.rows.append([self.name, cpu, _rss_now(), _rss_peak()])
        self.name = None


def _wrap(mod, name, stages, stage, after=None):
    inner = getattr(mod, name)

    def wrapped(*a, **k):
        stages.enter(stage)
        try:
            return inner(*a, **k)
        finally:
            if after:
                stages.enter(after)

    setattr(mod, name, wrapped)


def w_stages(engine, n_el, which):
    from antires_sym import Modification, work
    from antires_sym.models.chain import beam_chain

    s = beam_chain(n_el)
    mod = Modification((n_el // 2, n_el // 2 + 1))
    dofs = [s.N - 1] if which == "tip" else None
    try:
        from antires_sym.methods.modification import engine_megabytes
    except ImportError:  # the code before the memory model: the engines' own estimates
        from antires_sym.engines import banded, multimodular
        from antires_sym.impedance import impedance as z_of

        def engine_megabytes(s, mod, w, dofs):
            b = banded.estimate(z_of(s, w), 7).megabytes
            return {"dense": b, "banded": b, "multimodular": multimodular.estimate(s, mod, w, dofs).megabytes}
    est_mb = engine_megabytes(s, mod, 60, dofs)
    st = _Stages()
    if engine == "multimodular":
        from antires_sym.engines import multimodular as mm

        _wrap(mm, "_prepare", st, "prepare")
        _wrap(mm, "_eliminate", st, "eliminate", "method1")
        if hasattr(mm, "_merge"):  # each batch combined as it is done, the batches merged at the end
            _wrap(mm, "_crt_batch", st, "crt", "method1")
            _wrap(mm, "_merge", st, "crt", "rationals")
        else:
            _wrap(mm, "_crt", st, "crt", "rationals")
        _wrap(mm, "delta_and_numerators", st, "prepare", "polys")
    else:
        import importlib

        impedance = importlib.import_module("antires_sym.impedance")

        _wrap(impedance.ColumnCache, "prepare", st, "solve", "method1")
    base = _rss_now()
    c0 = time.process_time()
    with work.reporting(None), work.limits(max_seconds=math.inf, max_megabytes=math.inf):
        x = mod.response(s, 60, engine=engine, dofs=dofs)
        st.enter("numerators" if engine != "multimodular" else "polys")
        g = [x.g[s.N - 2]] if dofs else list(x.g)
    st.close()
    cpu = time.process_time() - c0
    assert len(g) == (1 if dofs else s.N)
    return {"cpu": cpu, "base": base, "peak": _rss_peak(), "stages": st.rows, "estimate": est_mb}


def _run(engine, n_el, which, tree=ROOT):
    p = subprocess.run([sys.executable, os.path.abspath(__file__), "--worker",
                        json.dumps(["stages", engine, n_el, which])],
                       capture_output=True, text=True, env=dict(os.environ, PYTHONPATH=tree), cwd=tempfile.gettempdir())
    if p.returncode:
        return {"error": (p.stderr.strip().splitlines() or ["?"])[-1]}
    return json.loads(p.stdout.strip().splitlines()[-1])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--worker", default=None, help=argparse.SUPPRESS)
    ap.add_argument("--sizes", type=int, nargs="+", default=[1000, 2000], help="N (DOF) of the beam chains")
    ap.add_argument("--engines", nargs="+", default=["multimodular", "banded"])
    ap.add_argument("--dofs", nargs="+", default=["tip", "all"], choices=["tip", "all"])
    ap.add_argument("--previous", default=None,
                    help="a folder holding another antires_sym (e.g. git archive of the branch's start): each "
                         "case runs there first (A), then here (B), interleaved")
    a = ap.parse_args(argv)
    if a.worker:
        name, *args = json.loads(a.worker)
        print(json.dumps(globals()[f"w_{name}"](*args)))
        return 0
    load = lambda: " ".join(f"{x:.2f}" for x in os.getloadavg())  # noqa: E731
    print(f"Exact Method 1 by stage; load average {load()}")
    trees = ([("A (previous)", a.previous)] if a.previous else []) + [("B (this tree)" if a.previous else "", ROOT)]
    worst = 1.0
    for N in a.sizes:
        for which in a.dofs:
            for e in a.engines:
                for label, tree in trees:
                    r = _run(e, N // 2, which, tree)
                    if "error" in r:
                        print(f"\n{label} {e}, N = {N}, {which} DOF: {r['error']}")
                        continue
                    est, used = r["estimate"].get(e), r["peak"] - r["base"]
                    if tree == ROOT:
                        worst = max(worst, est / used, used / est)
                    print(f"\n{label} {e}, N = {N}, {which} DOF: {r['cpu']:.2f} s CPU, peak RSS {r['peak']:.0f} MB "
                          f"({used:.0f} MB above the start); estimated {est:.0f} MB (estimate / used "
                          f"{est / used:.2f}); load {load()}")
                    for name, cpu, now, peak in r["stages"]:
                        print(f"    {name:<11} {cpu:8.2f} s   RSS at its end {now:7.0f} MB   "
                              f"peak so far {peak:7.0f} MB")
    print(f"\nGoal: the memory estimates within 2x of the peak RSS above the start, either way, on every case "
          f"here: worst {worst:.2f}x -> {'MET' if worst <= 2 else 'MISSED'}  (load {load()})")
    return 0


if __name__ == "__main__":
    sys.exit(main())

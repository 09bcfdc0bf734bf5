"""``antires paper --plots``: the previous code and this one side by side, in one run, with the load printed.

Run from anywhere::

    python benchmarks/bench_plots.py                  # about 2 minutes on 2 quiet cores
    python benchmarks/bench_plots.py --reps 5         # more runs of each (the minimum is reported)
    python benchmarks/bench_plots.py --previous REV   # another previous revision

1. **The command**: ``antires paper --plots DIR`` and ``antires paper`` (the tables alone), each in
   a fresh interpreter, the previous code and this one interleaved (each run of one beside a run of the
   other, in turn first), CPU time of the child process (user + system, ``RUSAGE_CHILDREN``) and wall
   time; the minimum and the median of ``--reps`` runs, and the per-pair differences of ``paper --plots``
   with the goal lines ``goal < 4 s: MET|MISSED`` (the minimum), ``goal < 4 s on the median: MET|MISSED``
   and ``goal >= 0.5 s less: MET|MISSED`` (the median of the per-pair differences, :data:`CUT`).
   Also ``paper --plots`` with the checkout's bytecode cached between runs (a temporary
   ``PYTHONPYCACHEPREFIX``): with ``PYTHONDONTWRITEBYTECODE=1`` (this project's sessions) every run
   compiles the ~90 modules of ``antires_sym`` it imports again, about 0.3 s of either code's CPU
   that an installed package does not spend.
2. **Where the time goes** (one fresh interpreter each): imports, the paper's tables
   (``paper.reproduce``), the ten figures built (``plots.paper_figures``; of which the exact FRF
   markers, ``plots.frequency._exact_markers``, and the float curves, ``_frf``) and written (PNG);
   whether SciPy was imported.
3. **The files**: the ten PNG files of the previous code and of this one compared byte for byte and
   pixel for pixel; for a figure that differs, the number of pixels and the box they lie in.

"The previous code" is ``--previous`` (default: main when this work started), extracted with ``git
archive`` into a temporary folder.  Speed is never asserted in a test: this prints figures.
"""

import argparse
import atexit
import json
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)

PREVIOUS = "86ff60a660824c0b5f93e3eae22bbd733029681c"
"""main before this work (round 3, session 5: "executor.batches.check_batch_size: the one batch-size check")."""

CUT = 0.5
"""The goal of round 3, session 5: ``paper --plots`` at least this many CPU seconds below the previous code,
in paired runs (the median of the per-pair differences), beside the absolute goal (< 4 s CPU, on the median
of the runs too: this VM's speed moves by about 1.5x over hours).  Session 4's goal was 0.8 s."""


def _load():
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def _secs(x):
    return f"{x:.2f} s"


def _previous_tree(rev):
    d = tempfile.mkdtemp(prefix="antires_plots_previous_")
    atexit.register(shutil.rmtree, d, True)  # removed when the script ends (a run used to leave a copy)
    tar = subprocess.run(["git", "-C", ROOT, "archive", rev, "antires_sym"], capture_output=True, check=True)
    subprocess.run(["tar", "-x", "-C", d], input=tar.stdout, check=True)
    return d


def _child(args, path, pycache=None):
    """(CPU seconds, wall seconds, stdout) of ``python args`` with ``path`` first on PYTHONPATH.

    ``pycache``: a folder for the bytecode caches (``PYTHONPYCACHEPREFIX``, ``PYTHONDONTWRITEBYTECODE``
    unset), as an installed package has them; by default the environment's setting stands (with
    ``PYTHONDONTWRITEBYTECODE=1`` every module of the checkout is compiled again at each run).
    """
    env = dict(os.environ, PYTHONPATH=path)
    if pycache is not None:
        env.pop("PYTHONDONTWRITEBYTECODE", None)
        env["PYTHONPYCACHEPREFIX"] = pycache
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t = time.perf_counter()
    # run outside the repository: with ``-m`` the working directory comes first on sys.path, and from the
    # repository's root it would shadow ``path`` (the previous code would be this one)
    p = subprocess.run([sys.executable, *args], capture_output=True, text=True, env=env, cwd=tempfile.gettempdir())
    wall = time.perf_counter() - t
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if p.returncode != 0:
        raise RuntimeError(f"{args}: exit {p.returncode}: {p.stderr.strip()[-400:]}")
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime), wall, p.stdout


def _table(rows, head):
    widths = [max(len(str(r[i])) for r in [head, *rows]) for i in range(len(head))]
    print("  " + "  ".join(str(h).ljust(w) for h, w in zip(head, widths)))
    print("  " + "  ".join("-" * w for w in widths))
    for r in rows:
        print("  " + "  ".join(str(c).ljust(w) for c, w in zip(r, widths)))


def phases(out):
    """Worker: CPU seconds of the imports, the tables, the figures built and written, in this interpreter."""
    t0 = time.process_time()
    import antires_sym.cli  # noqa: F401  (what the command imports before the work)
    import antires_sym.paper as paper
    import antires_sym.plots as plots

    t1 = time.process_time()
    paper.reproduce(30)
    t2 = time.process_time()
    module = sys.modules[plots.save_paper_figures.__module__]  # antires_sym.plots (previous), .plots.paper (now)
    built = []
    real = module.paper_figures

    def timed(**kw):
        t = time.process_time()
        figs = real(**kw)
        built.append(time.process_time() - t)
        return figs

    module.paper_figures = timed
    frequency = sys.modules.get("antires_sym.plots.frequency")
    parts = {"markers": 0.0, "curves": 0.0}
    for name, part in (("_exact_markers", "markers"), ("_frf", "curves")):
        if frequency is not None and hasattr(frequency, name):
            setattr(frequency, name, _timed(getattr(frequency, name), parts, part))
    plots.save_paper_figures(out, dps=30)
    t3 = time.process_time()
    return {"imports": t1 - t0, "tables": t2 - t1, "figures built": built[0], "figures written": t3 - t2 - built[0],
            "total": t3, **parts, "scipy": "scipy" in sys.modules}


def _timed(f, parts, part):
    def g(*args, **kwargs):
        t = time.process_time()
        try:
            return f(*args, **kwargs)
        finally:
            parts[part] += time.process_time() - t
    return g


def compare(old_dir, new_dir):
    import numpy as np
    from PIL import Image

    rows = []
    for name in sorted(os.listdir(old_dir)):
        a, b = os.path.join(old_dir, name), os.path.join(new_dir, name)
        if not os.path.exists(b):
            rows.append((name, "missing", "-", "-"))
            continue
        same_bytes = open(a, "rb").read() == open(b, "rb").read()
        A = np.asarray(Image.open(a).convert("RGBA"))
        B = np.asarray(Image.open(b).convert("RGBA"))
        if A.shape != B.shape:
            rows.append((name, "no", f"size {A.shape[1]}x{A.shape[0]} -> {B.shape[1]}x{B.shape[0]}", "-"))
            continue
        diff = np.any(A != B, axis=2)
        ys, xs = np.nonzero(diff)
        box = f"x {xs.min()}..{xs.max()}, y {ys.min()}..{ys.max()} of {A.shape[1]}x{A.shape[0]}" if diff.any() else "-"
        rows.append((name, "yes" if same_bytes else "no", int(diff.sum()), box))
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--worker", default=None, help=argparse.SUPPRESS)
    ap.add_argument("--reps", type=int, default=3, help="runs of each command and code (default 3)")
    ap.add_argument("--previous", default=PREVIOUS, help="git revision of the previous code")
    a = ap.parse_args(argv)
    if a.worker:
        print(json.dumps(phases(a.worker)))
        return 0
    prev = _previous_tree(a.previous)
    print(f"antires paper --plots; Python {sys.version.split()[0]}, {os.cpu_count()} cores, load {_load()}")
    print(f"previous code: {a.previous[:10]} in {prev}")

    print(f"\n1. The command, {a.reps} runs each, interleaved; load {_load()}")
    print(f"   (PYTHONDONTWRITEBYTECODE={os.environ.get('PYTHONDONTWRITEBYTECODE', '')!r}; the rows 'bytecode cached' "
          "keep the checkout's compiled modules between runs, as an installed package has them)")
    runs = {}
    caches = {label: tempfile.mkdtemp(prefix=f"antires_plots_pyc_{label}_") for label in ("previous", "now")}
    for label, path in (("previous", prev), ("now", ROOT)):  # warm the bytecode caches once
        with tempfile.TemporaryDirectory() as d:
            _child(["-m", "antires_sym", "paper", "--plots", d], path, caches[label])
    codes = (("previous", prev), ("now", ROOT))
    for rep in range(a.reps):
        for cmd in ("paper --plots", "paper", "paper --plots, bytecode cached"):
            for label, path in codes if rep % 2 == 0 else codes[::-1]:  # back to back, in turn first
                with tempfile.TemporaryDirectory() as d:
                    args = ["-m", "antires_sym", "paper"] + (["--plots", d] if "plots" in cmd else [])
                    cpu, wall, _ = _child(args, path, caches[label] if "cached" in cmd else None)
                runs.setdefault((cmd, label), []).append((cpu, wall))
    rows = []
    for (cmd, label), r in sorted(runs.items(), key=lambda kv: kv[0][1] == "now"):
        cpus, walls = [c for c, _ in r], [w for _, w in r]
        rows.append((f"antires {cmd}", label, _secs(min(cpus)), _secs(statistics.median(cpus)),
                     _secs(min(walls)), _secs(statistics.median(walls))))
    _table(rows, ("command", "code", "CPU min", "CPU median", "wall min", "wall median"))
    now = min(c for c, _ in runs[("paper --plots", "now")])
    old = min(c for c, _ in runs[("paper --plots", "previous")])
    print(f"  paper --plots CPU min: {old:.2f} s -> {now:.2f} s ({old / now:.2f}x); goal < 4 s: "
          f"{'MET' if now < 4 else 'MISSED'}")
    now_m = statistics.median(c for c, _ in runs[("paper --plots", "now")])
    old_m = statistics.median(c for c, _ in runs[("paper --plots", "previous")])
    print(f"  paper --plots CPU median: {old_m:.2f} s -> {now_m:.2f} s ({old_m / now_m:.2f}x); goal < 4 s on the "
          f"median: {'MET' if now_m < 4 else 'MISSED'}")
    # each run of the previous code and the next of this one ran back to back: their difference is little moved
    # by the VM's speed, which drifts by ~1.5x over hours (the minima above move with it)
    pairs = [p - n for (p, _), (n, _) in zip(runs[("paper --plots", "previous")], runs[("paper --plots", "now")])]
    cut = statistics.median(pairs)
    print(f"  paper --plots CPU, previous - now in each pair: {', '.join(f'{d:.2f}' for d in pairs)} s; "
          f"median {cut:.2f} s; goal >= {CUT} s less: {'MET' if cut >= CUT else 'MISSED'}")
    now_c = min(c for c, _ in runs[("paper --plots, bytecode cached", "now")])
    old_c = min(c for c, _ in runs[("paper --plots, bytecode cached", "previous")])
    print(f"  with the bytecode cached (as installed): {old_c:.2f} s -> {now_c:.2f} s ({old_c / now_c:.2f}x)")

    print(f"\n2. Where the time goes (CPU, one interpreter each, --dps 30); load {_load()}")
    rows = []
    for label, path in (("previous", prev), ("now", ROOT)):
        with tempfile.TemporaryDirectory() as d:
            _, _, out = _child([os.path.abspath(__file__), "--worker", d], path)
        p = json.loads(out.strip().splitlines()[-1])
        rows.append((label, *(_secs(p[k]) for k in ("imports", "tables", "figures built", "markers", "curves",
                                                     "figures written", "total")), "yes" if p["scipy"] else "no"))
    _table(rows, ("code", "imports", "tables", "figures built", "of which markers", "curves", "figures written",
                  "total", "SciPy imported"))

    print(f"\n3. The files, previous against now; load {_load()}")
    with tempfile.TemporaryDirectory() as d_old, tempfile.TemporaryDirectory() as d_new:
        _child(["-m", "antires_sym", "paper", "--plots", d_old], prev)
        _child(["-m", "antires_sym", "paper", "--plots", d_new], ROOT)
        _table(compare(d_old, d_new), ("file", "same bytes", "pixels differing", "where"))
    for d in caches.values():
        shutil.rmtree(d, ignore_errors=True)
    print(f"\nload at the end {_load()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Benchmark (and exact cross-check) of Method 1 on the 44-DOF helicopter model.

Issue 2, item 10.  Run from anywhere::

    python benchmarks/bench_method1.py            # about 2.5 minutes on 2 cores
    python benchmarks/bench_method1.py --profile  # plus a cProfile of the engine

The problem is the paper's Fig. 6 setup: ``helicopter()``, the stiffness (EI)
of elements 12 and 19 scaled by (1 + alpha), w = 60 rad/s.  "The engine" is
everything a user gets from Method 1: Delta(alpha) and all 44 g_k(alpha)
(``Modification.response``), the exact cancellation of gcd(g_k, Delta) and the
certified, classified roots of every DOF's numerator (``resp[k].roots(30)``,
k = 1..44) and of Delta (``resp.poles(30)``).  It is compared with

(a) SymPy ``Matrix.LUsolve`` of (K + alpha D - w^2 M) x = f with a symbolic
    alpha, and the normalisation of each x_k to a ratio of polynomials (needed
    before anything can be said about roots; ``QQ.frac_field(alpha).from_sympy``,
    which is much faster than ``cancel``);
(b) SymPy ``DomainMatrix`` over QQ[alpha] and Cramer's rule:
    Delta = det(Z + alpha D), g_k = det of it with column k replaced by f,
    for all 44 k (45 determinants);
(c) the float brute force of :mod:`antires_sym.engines.numeric`: dense solves at 1000
    alpha values, and the real roots of DOF 31 by ``numeric.real_roots``;

and with the engine's own n + 1 exact solves (``Receptance(s, 60)``:
``.response()`` + ``.columns(m)``), timed alone.

(a) and (b) run in subprocesses, each killed after ``--cap-a`` / ``--cap-b``
seconds (counted from the moment the worker starts its timed work); a killed
baseline is reported as a lower bound "> cap", with what it finished by then
and an extrapolation where one is meaningful.  Whatever (a) and (b) finish is
compared with the engine *exactly* (g_k * Delta_ref == g_ref * Delta in
QQ[alpha]), so the benchmark is also a correctness check.  Speed is measured
here, never asserted in a test.
"""

import argparse
import cProfile
import json
import os
import pstats
import statistics
import subprocess
import sys
import threading
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402
from sympy import QQ, Matrix, Symbol  # noqa: E402
from sympy.polys.matrices import DomainMatrix  # noqa: E402

from antires_sym.engines import numeric  # noqa: E402
from antires_sym.impedance import Receptance  # noqa: E402
from antires_sym.methods.modification import Modification  # noqa: E402
from antires_sym.models import helicopter  # noqa: E402

ELEMENTS = (12, 19)
PROPERTY = "stiffness"
W = 60
DPS = 30
DOF_ROOTS = 31  # the float oracle's root search (the paper's Fig. 6 DOF)
FLOAT_ALPHAS = np.linspace(-0.999, 1.0, 1000)
FLOAT_LO, FLOAT_HI = -0.999, 1.0  # realizable side of alpha = -1

TARGET_VS_B = 100.0  # the engine at least 100x faster than (b)
TARGET_VS_SOLVES = 5.0  # the whole engine within 5x of its own exact solves


# ---------------------------------------------------------------- problem ---

def problem():
    """(structure, modification, touched DOF m)."""
    s = helicopter()
    mod = Modification(ELEMENTS, PROPERTY)
    m, _ = mod.matrix(s, W)
    return s, mod, m


def scattered_D(s):
    """D (N x N, list of lists of QQ), scattered from the element table.

    Built here rather than taken from the engine (``Structure.modification_matrix``)
    so that the baselines share as little code with the engine as possible.
    """
    N = s.N
    D = [[QQ(0)] * N for _ in range(N)]
    for e in s.elements:
        if e.number in ELEMENTS:
            local = e.stiffness.to_list()
            for a, i in enumerate(e.dofs):
                for b, j in enumerate(e.dofs):
                    D[i - 1][j - 1] += local[a][b]
    return D


def engine(s, mod):
    """The whole engine: Delta, all g_k, cancellation, certified roots, poles."""
    resp = mod.response(s, W)
    roots = [resp[k].roots(DPS) for k in range(1, s.N + 1)]
    poles = resp.poles(DPS)
    return resp, roots, poles


def own_solves(s, m):
    """The engine's n + 1 exact solves: R f and R[:, m] (one elimination)."""
    Rc = Receptance(s, W)
    Rc.response()
    Rc.columns(m)
    return Rc


def engine_stages(s, mod, m):
    """The engine split into its stages (seconds), for the table."""
    T = {}
    t = time.perf_counter()
    Rc = own_solves(s, m)
    T["solves"] = time.perf_counter() - t
    t = time.perf_counter()
    resp = mod.response(s, W, receptance=Rc)
    T["leverrier"] = time.perf_counter() - t
    t = time.perf_counter()
    for k in range(1, s.N + 1):
        resp[k]
    T["cancel"] = time.perf_counter() - t
    t = time.perf_counter()
    for k in range(1, s.N + 1):
        resp[k].roots(DPS)
    T["roots"] = time.perf_counter() - t
    t = time.perf_counter()
    resp.poles(DPS)
    T["poles"] = time.perf_counter() - t
    return T


def median_time(fn, repeats, warmup=1):
    for _ in range(warmup):
        fn()
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times), times


def interleaved(fa, fb, repeats):
    """Medians (and all times) of fa and fb, timed alternately after one warm-up each."""
    fa(), fb()
    ta, tb = [], []
    for _ in range(repeats):
        for fn, ts in ((fa, ta), (fb, tb)):
            t = time.perf_counter()
            fn()
            ts.append(time.perf_counter() - t)
    return statistics.median(ta), statistics.median(tb), ta, tb


def ring_poly(ring, p):
    """A SymPy Poly as an element of the polynomial ring ``ring``."""
    return ring.from_expr(p.as_expr())


# ---------------------------------------------------------------- workers ---

def emit(**rec):
    print(json.dumps(rec), flush=True)


def worker_a():
    """(a) Matrix.LUsolve with a symbolic alpha, then x_k -> numerator/denominator."""
    s, mod, _ = problem()
    ref = mod.response(s, W)
    alpha = Symbol("alpha")
    A = s.K.to_Matrix() + alpha * Matrix(scattered_D(s)) - W * W * s.M.to_Matrix()
    f = s.f.to_Matrix()
    K = QQ.frac_field(alpha)
    emit(event="ready")
    t = time.perf_counter()
    x = A.LUsolve(f)
    emit(event="lusolve", time=time.perf_counter() - t)
    # back substitution builds x_44 first and x_1 last (the largest expression)
    for k in range(s.N, 0, -1):
        t = time.perf_counter()
        v = K.from_sympy(x[k - 1])
        dt = time.perf_counter() - t
        ring = v.numer.ring
        equal = v.numer * ring_poly(ring, ref.Delta) == ring_poly(ring, ref.g[k - 1]) * v.denom
        emit(event="dof", k=k, time=dt, equal=bool(equal))
    emit(event="done")


def worker_b():
    """(b) Cramer's rule over QQ[alpha]: 1 + 44 determinants of 44 x 44."""
    s, mod, _ = problem()
    ref = mod.response(s, W)
    alpha = Symbol("alpha")
    R = QQ[alpha]
    a = R(alpha)
    N = s.N
    Z = (s.K - s.M * QQ(W * W)).to_list()
    D = scattered_D(s)
    rows = [[R(Z[i][j]) + a * R(D[i][j]) for j in range(N)] for i in range(N)]
    f = [R(v[0]) for v in s.f.to_list()]
    Delta_ref = ring_poly(R.ring, ref.Delta)
    emit(event="ready")
    t = time.perf_counter()
    Delta = DomainMatrix(rows, (N, N), R).det()
    dt = time.perf_counter() - t
    # det(Z + alpha D) = det(Z) det(I + alpha G): the engine's Delta is monic at alpha = 0
    emit(event="det", k=0, time=dt, equal=bool(Delta == Delta_ref * Delta.coeff(1)))
    for k in range(1, N + 1):
        t = time.perf_counter()
        Ak = [row[:k - 1] + [f[i]] + row[k:] for i, row in enumerate(rows)]
        gk = DomainMatrix(Ak, (N, N), R).det()
        dt = time.perf_counter() - t
        equal = gk * Delta_ref == ring_poly(R.ring, ref.g[k - 1]) * Delta
        emit(event="det", k=k, time=dt, equal=bool(equal))
    emit(event="done")


def run_worker(which, cap, startup=120):
    """Run a worker in a subprocess; kill it ``cap`` s after it reports "ready".

    Returns (records, timed_out, wall seconds since ready).
    """
    proc = subprocess.Popen([sys.executable, __file__, "--worker", which],
                            stdout=subprocess.PIPE, text=True, bufsize=1)
    records, ready = [], threading.Event()

    def reader():
        for line in proc.stdout:
            try:
                rec = json.loads(line)
            except json.JSONDecodeError:
                continue
            records.append(rec)
            if rec.get("event") == "ready":
                ready.set()

    th = threading.Thread(target=reader, daemon=True)
    th.start()
    if not ready.wait(startup):
        proc.kill()
        proc.wait()
        th.join()
        return records, True, 0.0
    t0 = time.monotonic()
    try:
        proc.wait(timeout=cap)
        timed_out = not any(r.get("event") == "done" for r in records)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()
        timed_out = True
    wall = time.monotonic() - t0
    th.join()
    return records, timed_out, wall


# ------------------------------------------------------------------ report ---

def _load():
    try:
        return " ".join(f"{x:.2f}" for x in os.getloadavg())
    except OSError:  # pragma: no cover - not on every platform
        return "n/a"


def fmt_t(t, lower=False):
    if t is None:
        return "-"
    s = f"{t * 1e3:.1f} ms" if t < 1 else f"{t:.2f} s" if t < 100 else f"{t:.0f} s"
    return f"> {s}" if lower else s


def table(rows):
    head = ("method", "time", "x engine", "note")
    body = [tuple(str(c) for c in r) for r in rows]
    widths = [max(len(r[i]) for r in [head] + body) for i in range(4)]
    line = "  ".join("-" * w for w in widths)
    out = ["  ".join(h.ljust(w) for h, w in zip(head, widths, strict=True)), line]
    for r in body:
        cells = enumerate(zip(r, widths, strict=True))
        out.append("  ".join(c.ljust(w) if i in (0, 3) else c.rjust(w) for i, (c, w) in cells))
    return "\n".join(out)


def ratio(t, t_ref, lower=False):
    if t is None:
        return "-"
    r = t / t_ref
    return f"{'> ' if lower else ''}{r:.1f}" if r < 10 else f"{'> ' if lower else ''}{r:.0f}"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=15, help="repeats of the cheap timings (median), default 15")
    ap.add_argument("--cap-a", type=float, default=120.0, help="time limit of baseline (a), s (default 120)")
    ap.add_argument("--cap-b", type=float, default=120.0, help="time limit of baseline (b), s (default 120)")
    ap.add_argument("--skip-a", action="store_true", help="skip baseline (a)")
    ap.add_argument("--skip-b", action="store_true", help="skip baseline (b)")
    ap.add_argument("--profile", action="store_true", help="cProfile the engine and print where the time goes")
    ap.add_argument("--worker", choices=("a", "b"), help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.worker == "a":
        return worker_a()
    if args.worker == "b":
        return worker_b()

    print(f"Method 1 benchmark: helicopter(), Modification({ELEMENTS}, {PROPERTY!r}), w = {W}; "
          f"Python {sys.version.split()[0]}, {os.cpu_count()} cores, load average {_load()}")
    s, mod, m = problem()
    n_rep = args.repeats

    # --- the engine, cold and warm -------------------------------------------
    t = time.perf_counter()
    resp, roots, poles = engine(s, mod)
    t_cold = time.perf_counter() - t
    # interleaved, so that both see the same machine load
    t_engine, t_solves, ts_engine, ts_solves = interleaved(lambda: engine(s, mod), lambda: own_solves(s, m), n_rep)
    t_resp, _ = median_time(lambda: mod.response(s, W), n_rep)
    stages = [engine_stages(s, mod, m) for _ in range(n_rep)]
    st = {k: statistics.median(T[k] for T in stages) for k in stages[0]}
    Rc = own_solves(s, m)
    n_solves = Rc.solves

    # --- (c) float brute force -------------------------------------------------
    t_sweep, _ = median_time(lambda: numeric.sweep(s, ELEMENTS, PROPERTY, W, FLOAT_ALPHAS), max(3, n_rep // 3))
    t_rr, _ = median_time(lambda: numeric.real_roots(s, ELEMENTS, PROPERTY, W, DOF_ROOTS, FLOAT_LO, FLOAT_HI),
                          max(3, n_rep // 3))
    Y = numeric.sweep(s, ELEMENTS, PROPERTY, W, FLOAT_ALPHAS)
    fr = numeric.real_roots(s, ELEMENTS, PROPERTY, W, DOF_ROOTS, FLOAT_LO, FLOAT_HI)

    # --- (b), (a) in subprocesses ---------------------------------------------
    res_b = None if args.skip_b else run_worker("b", args.cap_b)
    res_a = None if args.skip_a else run_worker("a", args.cap_a)

    rows = [
        ("engine: Method 1, Delta + 44 g_k + 44 x roots(30) + poles(30)", fmt_t(t_engine), "1.0",
         f"median of {n_rep} (min {fmt_t(min(ts_engine))}); first call {fmt_t(t_cold)}"),
        ("  engine stage: n+1 exact solves (Receptance)", fmt_t(st["solves"]), ratio(st["solves"], t_engine),
         f"{n_solves} right-hand sides, one elimination"),
        ("  engine stage: rank factor + Leverrier + g_k", fmt_t(st["leverrier"]), ratio(st["leverrier"], t_engine),
         "response() minus the solves"),
        ("  engine stage: 44 x gcd(g_k, Delta) cancellation", fmt_t(st["cancel"]), ratio(st["cancel"], t_engine),
         "resp[k]"),
        ("  engine stage: 44 x certified roots of g_k", fmt_t(st["roots"]), ratio(st["roots"], t_engine),
         "resp[k].roots(30)"),
        ("  engine stage: certified poles", fmt_t(st["poles"]), ratio(st["poles"], t_engine), "resp.poles(30)"),
        ("engine response() only (Delta + 44 g_k, no roots)", fmt_t(t_resp), ratio(t_resp, t_engine),
         f"median of {n_rep}"),
        ("engine's own n+1 exact solves, timed alone", fmt_t(t_solves), ratio(t_solves, t_engine),
         f"Receptance(s, {W}).response() + .columns(m), median of {n_rep} (min {fmt_t(min(ts_solves))})"),
    ]

    checks = []
    # (a)
    t_a = None
    if res_a is not None:
        recs, timed_out, wall = res_a
        lu = [r for r in recs if r.get("event") == "lusolve"]
        dofs = [r for r in recs if r.get("event") == "dof"]
        t_lu = lu[0]["time"] if lu else None
        if t_lu is None:
            rows.append(("(a) SymPy Matrix.LUsolve, symbolic alpha", fmt_t(args.cap_a, True),
                         ratio(args.cap_a, t_engine, True), f"killed at the {args.cap_a:.0f} s cap"))
        else:
            rows.append(("(a) SymPy Matrix.LUsolve, symbolic alpha (raw expressions)", fmt_t(t_lu),
                         ratio(t_lu, t_engine), "unnormalised expression trees, no roots possible yet"))
            t_norm = sum(r["time"] for r in dofs)
            if timed_out:
                t_a = max(args.cap_a, wall)
                rows.append(("(a) LUsolve + x_k to g_k/Delta form, all 44 DOF", fmt_t(t_a, True),
                             ratio(t_a, t_engine, True),
                             f"killed at the cap: {len(dofs)}/44 DOF normalised in {t_norm:.0f} s "
                             f"(x_44 first; per-DOF time grows)"))
            else:
                t_a = t_lu + t_norm
                rows.append(("(a) LUsolve + x_k to g_k/Delta form, all 44 DOF", fmt_t(t_a), ratio(t_a, t_engine),
                             "finished"))
        if dofs:
            ok = sum(r["equal"] for r in dofs)
            span = f"DOF {min(r['k'] for r in dofs)}..{max(r['k'] for r in dofs)}"
            checks.append(f"(a) x_k = num/den from LUsolve: num * Delta_engine == g_k * den exactly for "
                          f"{ok}/{len(dofs)} DOF finished ({span})" + ("" if ok == len(dofs) else "  <-- MISMATCH"))
        else:
            checks.append("(a) no DOF finished: nothing to compare")

    # (b)
    t_b, b_lower = None, False
    if res_b is not None:
        recs, timed_out, wall = res_b
        dets = [r for r in recs if r.get("event") == "det"]
        t_meas = sum(r["time"] for r in dets)
        if timed_out:
            b_lower = True
            t_b = max(args.cap_b, wall)
            extra = ""
            if dets:
                t_extra = t_meas / len(dets) * 45
                extra = f"; {len(dets)}/45 dets in {t_meas:.1f} s, extrapolated {t_extra:.0f} s"
            rows.append(("(b) DomainMatrix QQ[alpha], Cramer, 45 dets", fmt_t(t_b, True), ratio(t_b, t_engine, True),
                         f"killed at the {args.cap_b:.0f} s cap{extra}"))
        else:
            t_b = t_meas
            per = statistics.median(r["time"] for r in dets)
            rows.append(("(b) DomainMatrix QQ[alpha], Cramer, 45 dets", fmt_t(t_b), ratio(t_b, t_engine),
                         f"one run; median det {fmt_t(per)}"))
        d0 = [r for r in dets if r["k"] == 0]
        if d0:
            verdict = "yes" if d0[0]["equal"] else "NO  <-- MISMATCH"
            checks.append(f"(b) det(Z + alpha D) == det(Z) * Delta_engine exactly: {verdict}")
        gs = [r for r in dets if r["k"] > 0]
        if gs:
            ok = sum(r["equal"] for r in gs)
            checks.append(f"(b) Cramer g_k * Delta_engine == g_k(engine) * det(Z + alpha D) exactly for "
                          f"{ok}/{len(gs)} DOF" + ("" if ok == len(gs) else "  <-- MISMATCH"))

    # (c)
    rows += [
        (f"(c) float brute force: dense solve at {len(FLOAT_ALPHAS)} alpha", fmt_t(t_sweep), ratio(t_sweep, t_engine),
         "numeric.sweep; uncertified"),
        (f"(c) float real roots of DOF {DOF_ROOTS} (numeric.real_roots)", fmt_t(t_rr), ratio(t_rr, t_engine),
         f"grid of 2001 + brentq on ({FLOAT_LO}, {FLOAT_HI})"),
        ("(c) float total", fmt_t(t_sweep + t_rr), ratio(t_sweep + t_rr, t_engine), "one DOF's roots only"),
    ]
    Dn, gn = resp.to_numpy()
    P = FLOAT_ALPHAS[:, None] ** np.arange(len(Dn))
    Ye = (P @ gn.T) / (P @ Dn)[:, None]
    rel = np.linalg.norm(Y - Ye, axis=1) / np.linalg.norm(Ye, axis=1)
    checks.append(f"(c) float sweep vs engine g_k/Delta at {len(FLOAT_ALPHAS)} alpha: relative difference "
                  f"median {np.median(rel):.1e}, max {rel.max():.1e} (float, no exact claim)")
    ex = [float(r.value) for r in resp[DOF_ROOTS].roots(DPS)
          if r.cls == "antiresonance" and FLOAT_LO < float(r.value) < FLOAT_HI]
    if len(ex) == len(fr):
        diff = max((abs(a - b) for a, b in zip(sorted(ex), sorted(fr), strict=True)), default=0.0)
        checks.append(f"(c) DOF {DOF_ROOTS}: float roots {', '.join(f'{v:.10f}' for v in fr)} match the certified "
                      f"antiresonances to {diff:.1e}")
    else:
        checks.append(f"(c) DOF {DOF_ROOTS}: float found {len(fr)} roots, the engine {len(ex)} antiresonances "
                      f"in ({FLOAT_LO}, {FLOAT_HI})  <-- MISMATCH")

    print()
    print(table(rows))
    print(f"(load average at the end: {_load()}; other processes on the machine inflate the medians)")
    print()
    print("Targets")
    if t_b is not None:
        r_b = t_b / t_engine
        met = r_b >= TARGET_VS_B
        print(f"  engine at least {TARGET_VS_B:.0f}x faster than (b): {'> ' if b_lower else ''}{r_b:.0f}x -> "
              f"{'MET' if met else ('NOT MET' if not b_lower else 'undecided (lower bound below target)')}")
    else:
        print(f"  engine at least {TARGET_VS_B:.0f}x faster than (b): not measured (--skip-b)")
    r_s = t_engine / t_solves
    r_min = min(ts_engine) / min(ts_solves)
    print(f"  whole engine within {TARGET_VS_SOLVES:.0f}x of its own exact solves: {r_s:.1f}x (medians; "
          f"{r_min:.1f}x from the minima) -> {'MET' if r_s <= TARGET_VS_SOLVES else 'NOT MET'}")
    print()
    print("Exact agreement")
    for c in checks:
        print("  " + c)

    if args.profile:
        print()
        print(f"cProfile of the engine ({n_rep} runs), by internal time:")
        pr = cProfile.Profile()
        pr.enable()
        for _ in range(n_rep):
            engine(s, mod)
        pr.disable()
        pstats.Stats(pr, stream=sys.stdout).strip_dirs().sort_stats("tottime").print_stats(15)
    return 0


if __name__ == "__main__":
    sys.exit(main())

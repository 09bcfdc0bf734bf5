"""Benchmark (and cross-check) of the exact antiresonance frequencies of one DOF of the 44-DOF helicopter.

Issue 10.  Run from anywhere::

    python benchmarks/bench_zeros.py              # about a minute
    python benchmarks/bench_zeros.py --dof 35 --repeats 5 --chains --all-repeats 1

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

**All 44 DOF**: x_k and its certified spectrum (15 digits, what
``antires zeros --dof k`` prints, its JSON included) for every DOF k of the helicopter, by

(1) today's code before issue 24 (``antires_sym/zeros.py`` at commit a3350cd, read from git
    and run in this process; one DOF at a time with the pencil shared, so Delta is built once);
(2) the new route, ``zeros.responses``: X = M^-1 K, Delta by one characteristic polynomial,
    every N_k by the adjugate's expansion, Delta's factors isolated and rounded once;
(3) the bare flint route of the issue: X by ``fmpq_mat.solve``, Delta and every N_k by
    ``charpoly`` and the determinant lemma (45 characteristic polynomials), gcd, roots by Arb
    (``complex_roots``), w = sqrt(lambda) printed by Arb -- nothing certified to be correctly
    rounded, no exact order, no isolating intervals.

(1) and (2) are checked equal (every polynomial, every printed digit, the JSON).  Then the 44
``antires zeros --dof k`` commands themselves, each on its own (no pencil shared), in this process.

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


BEFORE = "a3350cd"
"""The commit whose ``antires_sym/zeros.py`` is today's code for the all-DOF comparison."""


def zeros_before():
    """antires_sym/zeros.py at BEFORE, as a module of this package (None, with the reason, when git cannot give it)."""
    import importlib.util
    import subprocess

    root = Path(__file__).resolve().parents[1]
    try:
        src = subprocess.run(["git", "-C", str(root), "show", f"{BEFORE}:antires_sym/zeros.py"], capture_output=True,
                             text=True, check=True).stdout
        module = importlib.util.module_from_spec(importlib.util.spec_from_loader("antires_sym._zeros_before",
                                                                                 loader=None))
        module.__package__ = "antires_sym"
        exec(compile(src, f"antires_sym/zeros.py@{BEFORE}", "exec"), module.__dict__)
        return module, None
    except (OSError, subprocess.CalledProcessError, ImportError, SyntaxError) as exc:
        return None, f"{type(exc).__name__}: {str(exc).strip()[:120]}"


def all_dofs(module, s, dps=15, one_at_a_time=False):
    """What ``antires zeros --dof k`` computes for every k: the polynomials and the certified spectrum, as data."""
    if hasattr(module, "responses") and not one_at_a_time:
        xs = module.responses(s)
    else:  # today's code: one DOF at a time, the pencil shared
        xs, p = [], None
        for k in range(1, s.N + 1):
            xs.append(module.response(s, k, pencil=p))
            p = xs[-1].pencil
    return [(x.to_dict(), str(x.spectrum(dps=dps)), x.spectrum(dps=dps).to_dict()) for x in xs]


def bare_flint(s, dps=15):
    """The issue's bare flint route: 45 characteristic polynomials, gcd, Arb roots, Arb's decimal of sqrt(lambda)."""
    import flint

    def fq(A):
        return flint.fmpq_mat([[flint.fmpq(int(v.numerator), int(v.denominator)) for v in row] for row in A.to_list()])

    K, M, f = fq(s.K), fq(s.M), fq(s.f)
    X, c = M.solve(K), M.solve(f)
    P = X.charpoly()
    out = []
    for k in range(s.N):
        Xk = flint.fmpq_mat(X)
        for i in range(s.N):
            Xk[i, k] += c[i, 0]
        Nk = Xk.charpoly() - P
        g = Nk.gcd(P) if not Nk.is_zero() else flint.fmpq_poly([1])
        texts = []
        with flint.ctx.workprec(int((dps + 8) * 3.33) + 64):
            for q in (Nk / g if not Nk.is_zero() else flint.fmpq_poly([1]), g, P / g):
                for z, m in (q.complex_roots() if q.degree() > 0 else []):
                    w = z.real.sqrt() if z.imag == 0 and z.real >= 0 else z.sqrt()
                    texts.append((w.str(dps), m))
        out.append(texts)
    return out


def cli_all(s_module, n):
    """``antires zeros --dof k`` for k = 1 .. n, each on its own, with ``s_module`` as antires_sym.zeros."""
    import contextlib
    import io

    import antires_sym
    from antires_sym.cli import main

    saved = sys.modules["antires_sym.zeros"], antires_sym.zeros
    sys.modules["antires_sym.zeros"], antires_sym.zeros = s_module, s_module
    try:
        outs = []
        for k in range(1, n + 1):
            buf = io.StringIO()
            with contextlib.redirect_stdout(buf):
                main(["zeros", "--dof", str(k)])
            outs.append(buf.getvalue())
        return outs
    finally:
        sys.modules["antires_sym.zeros"], antires_sym.zeros = saved


def compare_all(repeats):
    s = helicopter()
    load = os.getloadavg()
    print(f"\nall {s.N} DOF of the helicopter, 15 digits (what `antires zeros --dof k` computes for every k); "
          f"CPU s, median of {repeats}; load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}")
    before, why = zeros_before()
    t_bare, _ = cpu(lambda: bare_flint(s), repeats)
    t_new, new = cpu(lambda: all_dofs(zeros, s), repeats)
    rows = [("(3) bare flint route: 45 charpolys, gcd, Arb roots, Arb decimals (not certified)", t_bare, "")]
    if before is not None:
        t_old, old = cpu(lambda: all_dofs(before, s), repeats)
        same = "== the new route's: every polynomial, printed digit and JSON" if old == new else "DIFFERENT OUTPUT"
        rows.insert(0, (f"(1) today's code ({BEFORE}): one DOF at a time, pencil shared", t_old, same))
    else:
        rows.insert(0, (f"(1) today's code ({BEFORE}): not run ({why})", float("nan"), ""))
    rows.insert(1, ("(2) new: zeros.responses, adjugate expansion, Delta's roots once", t_new,
                    f"{sum(len(sp['antiresonances']) for _, _, sp in new)} antiresonances certified"))
    t_one, one = cpu(lambda: all_dofs(zeros, s, one_at_a_time=True), repeats)
    rows.insert(2, ("(2') new code called as (1): one DOF at a time, pencil shared", t_one,
                    "== (2)" if one == new else "DIFFERENT OUTPUT"))
    width = max(len(r[0]) for r in rows)
    print(f"{'route':<{width}}  {'CPU s':>7}  {'x bare':>6}  result")
    for name, t, note in rows:
        print(f"{name:<{width}}  {t:7.2f}  {t / t_bare:6.2f}  {note}")
    print(f"goal: the new route <= 1.1 x the bare flint route: {'met' if t_new <= 1.1 * t_bare else 'MISSED'} "
          f"({t_new / t_bare:.2f} x)")
    t_cli, outs = cpu(lambda: cli_all(zeros, s.N), 1)
    line = f"`antires zeros --dof k`, k = 1 .. {s.N}, each on its own (in this process, one run): new {t_cli:.2f} s"
    if before is not None:
        t_cli_old, outs_old = cpu(lambda: cli_all(before, s.N), 1)
        line += f", today's {t_cli_old:.2f} s ({t_cli_old / t_cli:.2f} x), output {'==' if outs == outs_old else '!='}"
    print(line)
    # one DOF: the determinant lemma (today's) against the expansion, each forced, and the cost model's choice
    from antires_sym.zeros import charpoly as route

    column = tuple(zeros._load_column(s, None)[0])

    def one(plan):
        p = zeros._Pencil(s)
        if plan == "expansion":
            p.expect(column, s.N)
        return p.numerator(column, 30), p

    t_lemma, (n_lemma, _) = cpu(lambda: one("lemma"), repeats)
    t_exp, (n_exp, _) = cpu(lambda: one("expansion"), repeats)
    p = zeros._Pencil(s)
    c1, cx = route.costs(s.N, p._digits())
    print(f"one DOF (31), N_k and Delta: determinant lemma {t_lemma * 1e3:.1f} ms, expansion {t_exp * 1e3:.1f} ms "
          f"(equal: {n_lemma == n_exp}); models {2 * c1 * 1e3:.1f} / {(c1 + cx) * 1e3:.1f} ms: "
          f"the route takes the {p._charpoly_plan(column)}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--dof", type=int, default=31)
    ap.add_argument("--repeats", type=int, default=9)
    ap.add_argument("--chains", type=int, nargs="*", default=[20, 40, 60], metavar="N_ELEMENTS",
                    help="also time cantilever beam chains of these many elements (N = 2 x), tip DOF, both routes")
    ap.add_argument("--all-repeats", type=int, default=3, metavar="R",
                    help="repeats of the all-44-DOF comparison (0: skip it)")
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
        print(f"  exact {str(w_exact)[:16]} rad/s   old float marker {g:.10f}   difference {g - float(w_exact):+.2e}")
    if args.all_repeats:
        compare_all(args.all_repeats)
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

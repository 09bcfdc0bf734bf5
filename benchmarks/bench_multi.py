"""Several parameters, several targets on the 44-DOF helicopter: the exact solver, stage by stage,
beside a float many-start Newton that finds what it finds.

    python benchmarks/bench_multi.py [--starts 2000] [--dps 30] [--slow]

For each case: CPU time of each stage of ``antires_sym.multi.solve`` (response: the exact
multivariate g_k / Delta, one host solve per w; elimination: resultants and the number-field
back-substitution; certification: exact enclosures, Krawczyk boxes, classification; spill-over:
the certified margins of every design), the number of complex / real / realizable solutions
beside the bound, and a vectorized float64 Newton iteration from random starts in the box
[-1.5, 4]^p (on the same cancelled numerators, evaluated in float), its time and how many of the
exact real solutions it found (a float solution matches when it is within 1e-6 relative of a
certified one), and how many other points it converged to -- with three targets at one w, the
spurious curve Delta = 0 on which every numerator vanishes attracts many starts: each such point
"solves" the float system and is no design.  Goals (issue): 2 x 2 in < 2 s, 3 x 3 in < 30 s; the mixed
3 x 3 across 60 and 120 rad/s (``--slow``, bound 112) in < 60 s.
"""

import argparse
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))

from antires_sym.methods.appendant import point_mass  # noqa: E402
from antires_sym.methods.modification import Modification  # noqa: E402
from antires_sym.models import helicopter  # noqa: E402
from antires_sym.multi import solve  # noqa: E402

CASES = [
    ("2x2 stiffness 12,19 + mass 14,17; DOF 31, 27 @ 60",
     lambda: [Modification((12, 19)), Modification((14, 17), "mass")], ["31@60", "27@60"]),
    ("2x2 stiffness 12 + stiffness 19; DOF 31, 27 @ 60",
     lambda: [Modification((12,)), Modification((19,))], ["31@60", "27@60"]),
    ("2x2 stiffness 12,19 + point mass @27; DOF 31 @ 60 and @ 120",
     lambda: [Modification((12, 19)), point_mass(27, 1)], ["31@60", "31@120"]),
    ("3x3 stiffness 12 + mass 14 + stiffness 19; DOF 31, 27, 37 @ 60",
     lambda: [Modification((12,)), Modification((14,), "mass"), Modification((19,))], ["31@60", "27@60", "37@60"]),
]

SLOW = [  # --slow: about 45 s CPU (it did not finish in 20 min before the modular gcd over the number fields)
    ("3x3 stiffness 12,19 + mass 14,17 + point mass @27; DOF 31 @ 60, 27 @ 60, 31 @ 120",
     lambda: [Modification((12, 19)), Modification((14, 17), "mass"), point_mass(27, 1)],
     ["31@60", "27@60", "31@120"]),
]


def _compiled(f):
    E = np.array(f.monoms(), dtype=float).reshape(-1, f.context().nvars())  # a zero derivative has no terms
    c = np.array([float(v) for v in f.coeffs()])
    return E, c


def _eval(comp, X):
    E, c = comp
    return np.prod(X[:, None, :] ** E[None, :, :], axis=2) @ c


def newton(equations, p, starts, rng, iterations=60):
    """Vectorized float Newton on the polynomial system from random starts; distinct converged real roots."""
    F = [_compiled(e) for e in equations]
    J = [[_compiled(e.derivative(i)) for i in range(p)] for e in equations]
    X = rng.uniform(-1.5, 4.0, size=(starts, p))
    with np.errstate(all="ignore"):
        for _ in range(iterations):
            Fv = np.stack([_eval(f, X) for f in F], axis=1)
            Jv = np.stack([np.stack([_eval(g, X) for g in row], axis=1) for row in J], axis=1)
            ok = np.isfinite(Fv).all(axis=1) & np.isfinite(Jv).all(axis=(1, 2))
            step = np.zeros_like(X)
            good = ok & (np.abs(np.linalg.det(np.where(ok[:, None, None], Jv, np.eye(p)))) > 0)
            step[good] = np.linalg.solve(Jv[good], Fv[good][..., None])[..., 0]
            X = X - step
            X[~good] = np.nan
        Fv = np.stack([_eval(f, X) for f in F], axis=1)
        scale = np.stack([np.abs(np.prod(X[:, None, :] ** f[0][None], axis=2)) @ np.abs(f[1]) for f in F], axis=1)
        conv = np.isfinite(X).all(axis=1) & (np.abs(Fv) <= 1e-9 * scale).all(axis=1)
    found = []
    for x in X[conv]:
        if not any(np.allclose(x, y, rtol=1e-6, atol=1e-9) for y in found):
            found.append(x)
    return found


def _on_delta(r, y):
    """Is the float point y on a Delta = 0 (relative to the size of its terms)?"""
    for resp in r.responses.values():
        E, c = _compiled(resp.Delta)
        terms = np.prod(y[None, :] ** E, axis=1) * c
        if abs(terms.sum()) <= 1e-8 * np.abs(terms).sum():
            return True
    return False


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--starts", type=int, default=2000)
    ap.add_argument("--dps", type=int, default=30)
    ap.add_argument("--slow", action="store_true", help="also the mixed 3 x 3 across two frequencies (about 45 s CPU)")
    args = ap.parse_args()
    s = helicopter()
    rng = np.random.default_rng(1)
    print(f"load average {os.getloadavg()[0]:.1f} (2 cores); CPU seconds (time.process_time); dps = {args.dps}")
    head = (f"{'case':<78} {'response':>8} {'elim':>7} {'certif':>7} {'spill':>6} {'total':>7}  "
            f"{'cplx/bound':>10} {'real':>4} {'ok':>3}  {'newton':>7} {'found':>9}")
    print(head)
    for name, groups, targets in CASES + (SLOW if args.slow else []):
        t0 = time.process_time()
        r = solve(s, groups(), targets, dps=args.dps)
        total = time.process_time() - t0
        t = r.timings
        t1 = time.process_time()
        found = newton(r.equations, len(r.groups), args.starts, rng)
        tn = time.process_time() - t1
        exact = [np.array([float(b.mid()) for b in sol.balls]) for sol in r.solutions]
        matched = sum(1 for x in exact if any(np.allclose(x, y, rtol=1e-6, atol=1e-9) for y in found))
        extra = [y for y in found if not any(np.allclose(x, y, rtol=1e-6, atol=1e-9) for x in exact)]
        on_delta = sum(1 for y in extra if _on_delta(r, y))
        ok = sum(sol.realizable for sol in r.solutions)
        print(f"{name:<78} {t['response']:8.3f} {t['elimination']:7.3f} {t['certification']:7.3f} "
              f"{t['spillover']:6.3f} {total:7.3f}  {r.complex_solutions:>4}/{r.bound:<5} {len(r.solutions):>4} "
              f"{ok:>3}  {tn:7.3f} {matched:>3} of {len(exact):<3}"
              + (f" (+{len(extra)} other points: {on_delta} on Delta = 0)" if extra else ""))


if __name__ == "__main__":
    main()

"""Benchmark of large models: the sparse float path (~100,000 DOF) and the exact banded path (N <= 1000).

Issue 6, items 2 and 3.  Run from anywhere::

    python benchmarks/bench_large.py                 # a few minutes on 2 cores
    python benchmarks/bench_large.py --quick         # smaller sizes, for a smoke test
    python benchmarks/bench_large.py --dixon-1000    # also flint's dense Dixon solve at N = 1000 (~15 s)

Every case runs in its own subprocess, so that its peak resident memory
(``ru_maxrss``) is its own.  The model is a cantilevered uniform beam chain
(``antires_sym.models.chain.beam_chain``: EI = 1.5e6 lb ft^2, L = 4 ft,
m0 = 1 slug/ft, tip load), w = 60 rad/s, N = 2 x (number of elements).

**Float (item 2).**  ``SparseReceptance``: one ``splu`` of Z(w), then f and
the unit vectors of the DOF needed; Method 1 with a two-element stiffness
modification in the middle of the chain, Method 3 (and Method 2 at beta = 1)
with a 4-element beam appendant between two nodes 8 elements apart.  Checked
against an independent sparse solve of the modified system (Z + alpha D) x = f
at one alpha (a second splu, no receptance, no Leverrier) and, where it fits,
against a dense LAPACK solve (``scipy.linalg.lu_factor``) of the same columns.

**Exact (item 3).**  ``Receptance`` on the same chain: f and the 6 columns of
the DOF two elements touch in one banded fraction-free elimination
(``antires_sym.engines.banded``), then Method 1 (``Modification.response``: Delta and
the g_k built on demand) and the certified roots of the tip DOF; the banded solve is
compared (==) with flint's dense ``fmpq_mat.solve`` where that is run.
Speed is measured here, never asserted in a test.
"""

import argparse
import json
import os
import resource
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))


def _rss_mb():
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def _chain(n_el):
    from antires_sym.models.chain import beam_chain

    return beam_chain(n_el)


def case_float(n_el, dense):
    import numpy as np
    import scipy.linalg
    import scipy.sparse.linalg

    from antires_sym import Modification
    from antires_sym.engines.sparse import SparseModel, SparseReceptance, couple, design_response, modification_response
    from antires_sym.methods.appendant import beam

    out = {"case": "float", "N": 2 * n_el}
    t = time.perf_counter()
    s = _chain(n_el)
    out["build exact model"] = time.perf_counter() - t
    out["rss after build MB"] = _rss_mb()
    t0 = time.perf_counter()
    model = SparseModel.from_structure(s)
    out["to float sparse"] = time.perf_counter() - t0
    t = time.perf_counter()
    rc = SparseReceptance(model, 60)
    out["splu"] = time.perf_counter() - t
    out["LU nnz"] = int(rc.lu.L.nnz + rc.lu.U.nnz)
    mid = n_el // 2
    mod = Modification((mid, mid + 1))
    t = time.perf_counter()
    r1 = modification_response(rc, mod)
    tip = s.N - 1
    roots = r1.roots(tip)
    out["Method 1 (solves + Leverrier + roots)"] = time.perf_counter() - t
    node = 2 * mid - 1
    app = beam(s, (node, node + 1), (node + 16, node + 17), 4, "3e6", 1)
    t = time.perf_counter()
    r3 = design_response(rc, app)
    c2 = couple(rc, [app])
    out["Methods 2+3 (solves + Schur + Leverrier)"] = time.perf_counter() - t
    out["solves"] = rc.solves
    out["float path total"] = time.perf_counter() - t0
    out["rss peak MB"] = _rss_mb()
    # independent check: a second sparse LU of the modified system at alpha = -1/2
    a = -0.5
    m, D = mod.matrix(s, 60)
    Dl = np.array(D.to_Matrix(), dtype=float)
    idx = np.array(m) - 1
    Zm = model.impedance(60).tolil()
    for i, di in enumerate(idx):
        for j, dj in enumerate(idx):
            Zm[di, dj] += a * Dl[i, j]
    x_direct = scipy.sparse.linalg.splu(Zm.tocsc()).solve(model.f)
    x_m1 = r1.at(a)
    out["Method 1 vs direct sparse solve (rel)"] = float(np.linalg.norm(x_m1 - x_direct) / np.linalg.norm(x_direct))
    out["Method 2 x(beta=1) - Method 3 x(1) (rel)"] = float(np.linalg.norm(c2.x - r3.at(1.0)) / np.linalg.norm(c2.x))
    real = [float(x.real) for x in roots if abs(x.imag) < 1e-9 and x.real > -1]
    out["tip DOF realizable alpha (float)"] = ", ".join(f"{x:.9g}" for x in sorted(real)) or "none"
    if dense:
        Zd = model.impedance(60).toarray()
        t = time.perf_counter()
        lu = scipy.linalg.lu_factor(Zd, check_finite=False)
        B = np.zeros((s.N, 1 + len(m)))
        B[:, 0] = model.f
        for c, d in enumerate(m):
            B[d - 1, 1 + c] = 1
        X = scipy.linalg.lu_solve(lu, B)
        out["dense lu_factor + solves"] = time.perf_counter() - t
        Xs = np.column_stack([rc.response(), rc.columns(m)])
        out["dense vs sparse columns (rel)"] = float(np.linalg.norm(X - Xs) / np.linalg.norm(X))
        out["rss peak MB"] = _rss_mb()
    return out


def case_exact(n_el, dense, dixon):
    import flint

    from antires_sym import Modification, Receptance
    from antires_sym.impedance import impedance

    out = {"case": "exact", "N": 2 * n_el}
    t = time.perf_counter()
    s = _chain(n_el)
    out["build exact model"] = time.perf_counter() - t
    mid = n_el // 2
    mod = Modification((mid, mid + 1))
    m, _ = mod.matrix(s, 60)
    msgs = []
    t0, c0 = time.perf_counter(), time.process_time()
    rc = Receptance(s, 60, report=msgs.append)
    rc.prepare(m)  # f and the 6 columns in one elimination
    out["exact solve (banded, 1 + 6 columns)"] = time.perf_counter() - t0
    out["estimate"] = msgs[0] if msgs else ""
    x = rc.response().to_dfm().rep[s.N - 2, 0]
    out["digits of R f at the tip (num/den)"] = f"{len(str(x.p))}/{len(str(x.q))}"
    t = time.perf_counter()
    resp = mod.response(s, 60, receptance=rc)
    out["Method 1 after the solve (Leverrier; g_k on demand)"] = time.perf_counter() - t
    t = time.perf_counter()
    roots = resp[s.N - 1].roots(15)
    out["cancel + certified roots of the tip DOF"] = time.perf_counter() - t
    out["exact total"] = time.perf_counter() - t0
    out["exact total, CPU time (process_time)"] = time.process_time() - c0
    out["tip DOF antiresonances"] = ", ".join(r.text for r in roots if r.cls == "antiresonance") or "none"
    out["rss peak MB"] = _rss_mb()
    algs = (["default"] if dense else []) + (["dixon"] if dixon else [])
    if algs:
        Z = impedance(s, 60).to_dfm().rep
        Bm = flint.fmpq_mat(s.N, 1 + len(m))
        Bm[s.N - 2, 0] = 1
        for c, d in enumerate(m):
            Bm[d - 1, 1 + c] = 1
        mine = rc.response().hstack(rc.columns(m)).to_dfm().rep
        for alg in algs:
            t = time.perf_counter()
            X = Z.solve(Bm) if alg == "default" else Z.solve(Bm, algorithm="dixon")
            out[f"flint dense fmpq_mat.solve ({alg})"] = time.perf_counter() - t
            out[f"banded == dense ({alg})"] = bool(X == mine)
    return out


def _run(args):
    p = subprocess.run([sys.executable, os.path.abspath(__file__), "--worker", json.dumps(args)],
                       capture_output=True, text=True)
    if p.returncode:
        return {"case": args[0], "N": 2 * args[1], "error": p.stderr.strip().splitlines()[-1:]}
    return json.loads(p.stdout.strip().splitlines()[-1])


def _fmt(v):
    return f"{v:.3g} s" if isinstance(v, float) else str(v)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--worker", default=None, help=argparse.SUPPRESS)
    ap.add_argument("--quick", action="store_true", help="smaller sizes (smoke test)")
    ap.add_argument("--dixon-1000", action="store_true", help="also flint's Dixon solve at N = 1000 (~15 s)")
    ap.add_argument("--dense-max", type=int, default=10000, help="largest N of the dense float comparison")
    a = ap.parse_args(argv)
    if a.worker:
        spec = json.loads(a.worker)
        out = case_float(spec[1], spec[2]) if spec[0] == "float" else case_exact(spec[1], spec[2], spec[3])
        print(json.dumps(out))
        return 0
    print(f"Large-model benchmark; Python {sys.version.split()[0]}, {os.cpu_count()} cores, "
          f"load average {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    float_sizes = [1000, 2500, 5000, 50000] if not a.quick else [500, 5000]
    exact_sizes = [100, 250, 500] if not a.quick else [60, 100]
    rows = []
    for n in float_sizes:
        rows.append(_run(["float", n, 2 * n <= a.dense_max]))
    for n in exact_sizes:
        dense = 2 * n <= 500
        dixon = 2 * n <= 500 or (a.dixon_1000 and 2 * n == 1000)
        rows.append(_run(["exact", n, dense, dixon]))
    for r in rows:
        print()
        print(f"{r.pop('case')} path, N = {r.pop('N')}")
        for k, v in r.items():
            if isinstance(v, float) and "MB" in k:
                text = f"{v:.0f}"
            elif isinstance(v, float) and "rel" in k:
                text = f"{v:.2e}"
            else:
                text = _fmt(v)
            print(f"  {k:<45} {text}")
    print(f"\nload average at the end {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

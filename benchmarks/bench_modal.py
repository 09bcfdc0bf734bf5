"""A modal model as the host, end to end: a 10^5-DOF plate, its lowest modes, a modes file, certified designs.

The chain, each step timed:

1. a float-built structure: a simply supported Kirchhoff plate (steel, 2 m x
   1.25 m x 5 mm) by finite differences on an nx x ny grid of interior nodes
   (out-of-plane DOF ``node:3``), K = D h^2 L^2 (L the 5-point Laplacian with
   Dirichlet edges, which is the simply supported plate's FD operator), M =
   rho t h^2 I: scipy.sparse, 13 nonzeros per row -- not a chain;
2. its lowest k modes by ``scipy.sparse.linalg.eigsh`` in shift-invert mode
   (sigma = 0: mass-normalised, Phi^T M Phi = I);
3. the static residual flexibility of the modes left out at the DOF the
   designs touch, F = K^-1 - Phi Lambda^-1 Phi^T there (one sparse LU of K),
   as an FE code would export it;
4. the modes file (``.npz``: eigenvalues, shapes, labels, residual_flexibility,
   residual_dofs);
5. from the file: Method 3 (``beta``: a grounded spring, a point mass, an
   absorber), certified roots and the sensitivity to the modal data; a
   2-parameter ``solve``; a ``search`` of every candidate at a few DOF --
   all exact for the modal model as given;
6. the float sparse path on the full model (:mod:`antires_sym.engines.sparse`:
   one sparse LU of Z(w)) for the same designs, side by side: the difference
   is the truncation (with and without the residual).

Run: ``python benchmarks/bench_modal.py`` (10^5 DOF, 200 modes; ``--nx 50
--ny 40 --modes 20`` is the tests' size).  The machine is shared: the load
average (``os.getloadavg``) is printed beside the figures.
"""

import argparse
import contextlib
import os
import sys
import tempfile
import time

import numpy as np

E, NU, RHO, T = 210e9, 0.3, 7850.0, 0.005
A_X, A_Y = 2.0, 1.25


def plate(nx, ny):
    """(K, M, h) of the simply supported plate on an nx x ny grid of interior nodes (scipy.sparse CSC)."""
    import scipy.sparse as sp

    h = A_X / (nx + 1)
    D = E * T**3 / (12 * (1 - NU**2))

    def lap1(n):
        return sp.diags([-np.ones(n - 1), 2 * np.ones(n), -np.ones(n - 1)], [-1, 0, 1]) / h**2

    L = (sp.kron(sp.eye(ny), lap1(nx)) + sp.kron(lap1(ny), sp.eye(nx))).tocsc()
    K = (D * h * h) * (L @ L)
    K = ((K + K.T) / 2).tocsc()
    M = sp.eye(nx * ny, format="csc") * (RHO * T * h * h)
    return K, M, h


def node(nx, ny, fx, fy):
    """The DOF label of the grid node nearest to (fx a, fy b)."""
    ix, iy = round(fx * (nx + 1)) - 1, round(fy * (ny + 1)) - 1
    return f"{iy * nx + ix + 1}:3"


def lowest_modes(K, M, k):
    """(lambda, Phi) of the k lowest modes, shift-invert about 0, sorted, mass-normalised."""
    import scipy.sparse.linalg as sla

    lam, Phi = sla.eigsh(K, k=k, M=M, sigma=0, which="LM")
    order = np.argsort(lam)
    return lam[order], Phi[:, order]


def residual_flexibility(K, lam, Phi, idx):
    """F = K^-1 - Phi Lambda^-1 Phi^T at the 0-based DOF ``idx`` (the static residual of the modes left out)."""
    import scipy.sparse.linalg as sla

    lu = sla.splu(K.tocsc())
    B = np.zeros((K.shape[0], len(idx)))
    for c, i in enumerate(idx):
        B[i, c] = 1
    X = lu.solve(B)[idx, :]
    P = Phi[idx, :]
    F = X - (P / lam) @ P.T
    return (F + F.T) / 2


class _Dofs:
    """The little a float SparseReceptance needs of a structure (N, name, dof_index) for a model built in float."""

    def __init__(self, N):
        self.N, self.name = N, "plate (float, full)"

    def dof_index(self, d):
        return d - 1


def float_host(K, M, f, w):
    """The float sparse host of the full model at w: one sparse LU of Z(w) (:mod:`antires_sym.engines.sparse`)."""
    from antires_sym.engines.sparse import SparseModel, SparseReceptance

    return SparseReceptance(SparseModel(_Dofs(K.shape[0]), M, K, None, f), w)


def float_beta(rc, appendant, k):
    """The real roots of g_k(beta) on the float sparse path (full model)."""
    from antires_sym.engines.sparse import design_response

    r = design_response(rc, appendant)
    roots = r.roots(k)
    return sorted(float(x.real) for x in roots if abs(x.imag) <= 1e-9 * max(1.0, abs(x)))


def run(nx=400, ny=250, n_modes=200, w=2000, out=None, search_places=6, log=print):
    """The whole chain; returns a dict of the results and timings (seconds)."""
    import mpmath

    from antires_sym.hosts.modal import search as modal_search
    from antires_sym.io import load_modes
    from antires_sym.methods.appendant import absorber, point_mass, spring
    from antires_sym.methods.design import design_appendant
    from antires_sym.multi import solve

    t = {}
    res = {"N": nx * ny, "modes": n_modes, "w": w}

    @contextlib.contextmanager
    def timer(name):
        """(wall, CPU) seconds of the block into t[name]; the machine is shared, so both are kept."""
        w0, c0 = time.perf_counter(), time.process_time()
        yield
        t[name] = (time.perf_counter() - w0, time.process_time() - c0)

    with timer("assemble (scipy.sparse)"):
        K, M, h = plate(nx, ny)
    with timer(f"eigsh, {n_modes} modes (shift-invert)"):
        lam, Phi = lowest_modes(K, M, n_modes)
    labels = np.array([f"{i + 1}:3" for i in range(nx * ny)])
    load, target, target2 = node(nx, ny, 0.31, 0.37), node(nx, ny, 0.71, 0.63), node(nx, ny, 0.23, 0.71)
    places = [node(nx, ny, fx, fy) for fx, fy in ((0.53, 0.47), (0.61, 0.29), (0.37, 0.59), (0.83, 0.41),
                                                  (0.45, 0.83), (0.17, 0.23))][:search_places]
    touched = list(dict.fromkeys([load, target, target2] + places))
    idx = [int(lab.split(":")[0]) - 1 for lab in touched]
    with timer("static residual flexibility (splu of K)"):
        F = residual_flexibility(K, lam, Phi, idx)
    path = out or os.path.join(tempfile.mkdtemp(), "plate_modes.npz")
    with timer("write the modes file"):
        np.savez(path, eigenvalues=lam, shapes=Phi, labels=labels, residual_flexibility=F,
                 residual_dofs=np.array(touched), units="SI")
    res["file_MB"] = os.path.getsize(path) / 1e6
    res["labels"] = {"load": load, "target": target, "target2": target2, "places": places}
    res["w_max"] = float(np.sqrt(lam[-1]))
    log(f"plate {nx} x {ny} = {nx * ny} DOF, h = {h * 1e3:.2f} mm; {n_modes} modes "
        f"{np.sqrt(lam[0]):.4g} .. {np.sqrt(lam[-1]):.4g} rad/s; w = {w} rad/s = "
        f"{w / np.sqrt(lam[-1]):.3f} x the highest; file {res['file_MB']:.0f} MB")

    # -- from the modes file to certified designs ---------------------------------------------
    designs = {"spring": spring(1, "1e5"), "point mass": point_mass(1, "0.5"),
               "absorber": absorber(1, "3e6", "0.5")}  # placed on each host's DOF by _on
    betas = {}
    with timer("modes file -> 3 certified designs (goal < 5 s)"):
        with timer("  of which: load the modes file"):
            model = load_modes(path)
        for name, a in designs.items():
            with timer(f"  of which: beta, {name}"):
                host = model.host(w, {load: 1}, columns=[places[0]], rows=[places[0], target, load])
                s = host.structure
                app = _on(a, s.dof_number(places[0]))
                r = design_appendant(s, app, s.dof_number(target), w, dps=15, receptance=host)
            real = [cr for cr in r.roots if cr.root.is_real]
            betas[name] = {"exact": [cr.text for cr in real], "classes": [cr.cls for cr in real],
                           "app": app, "host": host, "response": r}
    # sensitivity to the modal data, and the design without the residual term
    sens = {}
    with timer("sensitivity to the modal data + design without residual (3)"):
        for name, b in betas.items():
            real = [cr for cr in b["response"].roots if cr.root.is_real and cr.root.multiplicity == 1]
            if real:
                cr = min(real, key=lambda c: abs(c.root.value))
                sens[name] = b["host"].data_sensitivity([b["app"]], b["host"].structure.dof_number(target),
                                                        beta=cr.root.value, dps=15)
    # a 2-parameter solve: a spring and a point mass, DOF target and target2 zero at w
    with timer("solve, 2 parameters, 2 targets"):
        h2 = model.host(w, {load: 1}, columns=places[:2],
                        rows=list(dict.fromkeys(places[:2] + [target, target2, load])))
        s2 = h2.structure
        groups = [_on(spring(1, "1e5"), s2.dof_number(places[0])),
                  _on(point_mass(1, "0.5"), s2.dof_number(places[1]))]
        sol = solve(h2, groups, [(s2.dof_number(target), w), (s2.dof_number(target2), w)], dps=15)
    res["solve"] = {"system": sol.system, "solutions": len(sol.solutions),
                    "realizable": sum(1 for x in sol.solutions if x.realizable)}
    # search: every mass/spring/absorber at the places, both targets
    with timer(f"search, {3 * len(places)} candidates x 2 targets"):
        found, view = modal_search(model, [target, target2], [w], {load: 1}, at=places, dps=12, workers=0)
    ranked = found.ranked()
    res["search"] = {"candidates": len(found.candidates), "rows": len(found.rows), "antiresonances": len(ranked),
                     "best": None if not ranked else (ranked[0].name, view.labels[ranked[0].dof - 1], ranked[0].value)}

    # -- the float sparse path on the full model ------------------------------------------------
    f = np.zeros(nx * ny)
    f[int(load.split(":")[0]) - 1] = 1
    k_full = int(target.split(":")[0])
    with timer("float sparse path (full model, 3 designs)"):
        rc = float_host(K, M, f, w)
        floats = {name: float_beta(rc, _on(a, int(places[0].split(":")[0])), k_full) for name, a in designs.items()}
    res["betas"] = {}
    for name, b in betas.items():
        ex = [float(mpmath.mpf(x)) for x in b["exact"]]
        fl = floats[name]
        ss = sens.get(name)
        res["betas"][name] = {"modal": b["exact"], "classes": b["classes"], "float_full": fl,
                              "without_residual": None if ss is None or ss.without_residual is None else
                              mpmath.nstr(ss.without_residual, 10),
                              "sensitivity": None if ss is None or ss.relative is None else mpmath.nstr(ss.relative, 3),
                              "rel_diff": [min((abs(e - x) / abs(x) for e in ex), default=None) for x in fl]}
    res["times"] = t
    return res


def _on(a, dof):
    """The same appendant on another host DOF (the host's numbering differs between the modal and full hosts)."""
    from dataclasses import replace

    return replace(a, boundary=tuple((loc, dof) for loc, _ in a.boundary))


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--nx", type=int, default=400)
    p.add_argument("--ny", type=int, default=250)
    p.add_argument("--modes", type=int, default=200)
    p.add_argument("--omega", type=float, default=2000)
    p.add_argument("--out", default=None, metavar="FILE.npz",
                   help="keep the modes file there (default: a temporary one)")
    args = p.parse_args(argv)
    load0 = os.getloadavg()
    res = run(args.nx, args.ny, args.modes, args.omega, out=args.out, log=lambda *a: print(*a, flush=True))
    load1 = os.getloadavg()
    print(f"\nload average (1, 5, 15 min) before {', '.join(f'{x:.2f}' for x in load0)}; after "
          f"{', '.join(f'{x:.2f}' for x in load1)} on {os.cpu_count()} cores shared with other engineers")
    print(f"\n{'step':<62} {'wall s':>8} {'CPU s':>8}")
    for k, (wall, cpu) in res["times"].items():
        print(f"  {k:<60} {wall:8.2f} {cpu:8.2f}")
    print("\nbeta (Method 3 at DOF", "target): modal host (exact, certified) | float sparse, full model | "
          "relative difference | without residual | sensitivity to the modal data (relative)")
    for name, b in res["betas"].items():
        print(f"  {name:<11} {', '.join(b['modal']) or '-'}  ({', '.join(b['classes'])})")
        print(f"  {'':<11} float full: {', '.join(f'{x:.10g}' for x in b['float_full']) or '-'}; rel. diff "
              f"{', '.join(f'{x:.2g}' for x in b['rel_diff'] if x is not None) or '-'}; without residual "
              f"{b['without_residual']}; sensitivity {b['sensitivity']}")
    print(f"\nDOF: {res['labels']}")
    print(f"solve: {res['solve']}")
    print(f"search: {res['search']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

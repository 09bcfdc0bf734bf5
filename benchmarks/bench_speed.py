"""Speed, round 2: every speed figure beside the previous engine and the float reference, in one run.

Run from anywhere::

    python benchmarks/bench_speed.py              # about 5 minutes on 2 cores
    python benchmarks/bench_speed.py --quick      # smaller sizes, no previous-code runs (a smoke test)

Sections (each case runs in its own subprocess, so that its peak RSS is its own
and a slow baseline can be stopped at ``--cap`` seconds):

1. **Exact Method 1 on beam chains** (``models.chain.beam_chain``, two middle
   elements' stiffness, the tip DOF): the multimodular engine (now the default
   for these models) beside the banded receptance engine (the previous default,
   still ``engine="banded"``) and the sparse float path; the results of the two
   exact engines are compared with ``==``, the float roots with the certified
   ones; the exponent is the least-squares slope of log CPU time against log N.
2. **Start-up**: ``import antires_sym`` against ``import sympy`` (fresh
   interpreters, bytecode caches warm, interleaved, CPU time of the child) and
   ``antires alpha --elements 12 19 --dof 31``, beside the previous code.
3. **Vectorised float evaluation**: ``at_float`` on 10^5 values of one DOF and
   of all 44 DOF of the helicopter, beside the previous per-point loop
   (``FloatResponse.at``) and the float brute force (``numeric.sweep``: one
   dense solve per point); accuracy against exact rational evaluation.
4. **Large float model built in float**: the 10^6-DOF chain end to end
   (``beam_chain_float`` -> ``SparseReceptance`` -> Methods 1, 2, 3) beside the
   previous route (exact assembly, then ``SparseModel.from_structure``).
5. **Long work**: Method 3 with a 300-element beam (``antires beta``) beside the
   previous code; the estimates printed before the work beside the times.
6. **``antires paper --plots``** beside the previous code (its frequency
   responses now mark the exact frequencies; the previous code's marked float ones).
7. **The engine choice** (``--only 7``): dense, banded and multimodular on beam
   chains N = 250..8000, tip DOF and all DOF, each engine's CPU time, the auto
   choice (``modification.engine_estimates``, the cost model, under the memory
   limit ``--engine-megabytes``) and its ratio to the best; each engine's peak
   RSS beside its memory estimate (``modification.engine_megabytes``); an
   engine estimated above ``--engine-cap`` is not run, one whose memory
   estimate is above ``--engine-megabytes`` is refused (as auto refuses it),
   one stopped at the cap is not run at larger N; the engines' results are
   compared (a digest of Delta and the numerators, streamed, ==).
8. **The elimination kernels** (``--only 8``): the multimodular engine with the
   NumPy reference, with the numba kernel and with the numba kernel at
   ``--kernel-previous`` (before its object code was cached and loaded without
   numba), N = 1000..8000, tip DOF, fresh processes (the code's load counted)
   and warm (the second call), whole engine and ``_eliminate`` alone; and the
   first run of an installation (the kernel built into an empty cache).

"The previous code" is the package as it was before these changes
(``--previous``, default the commit before its first change), extracted with
``git archive`` into a temporary folder.  Times are CPU time of the process
(``time.process_time`` or the child's rusage) unless marked wall; the load
average is printed at the start and the end of each section (the 2 cores are
shared).  Speed is never asserted in a test.
"""

import argparse
import atexit
import json
import math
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
sys.path.insert(0, ROOT)

PREVIOUS = "33b78d61d983e069ec9d3b89857b6baa1cef6ab3"
"""main before the speed changes (the parent of 'Lazy imports', the first of them)."""


KERNEL_PREVIOUS = "86ff60a660824c0b5f93e3eae22bbd733029681c"
"""main before the kernel's object code was cached and loaded without numba (section 8's 'numba before':
numba's own cache, loaded through its dispatcher; f14ef37 was the kernel before the chunked one)."""


def _load():
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def _rss_mb():
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def _quiet():
    from antires_sym import work

    return work.reporting(None)


# -- workers (run in a subprocess) -----------------------------------------------------------

def w_exact(engine, n_el):
    sys.set_int_max_str_digits(0)  # the coefficients are compared as text: ~10^4-digit numbers
    from antires_sym import Modification, work
    from antires_sym.engines import multimodular
    from antires_sym.models.chain import beam_chain

    s = beam_chain(n_el)
    mod = Modification((n_el // 2, n_el // 2 + 1))
    tip = s.N - 1
    lines = []
    est = multimodular.estimate(s, mod, 60, dofs=[tip]) if engine == "multimodular" else None
    c0, t0 = time.process_time(), time.perf_counter()
    with work.reporting(lines.append):
        x = mod.response(s, 60, engine=engine, dofs=[tip])
        g = x.g[tip - 1]
        roots = x[tip].roots(15)
    out = {"cpu": time.process_time() - c0, "wall": time.perf_counter() - t0, "rss": _rss_mb(),
           "estimate": est.seconds if est else None, "reported": lines[:1],
           "Delta": [str(c) for c in x.Delta.all_coeffs()], "g": [str(c) for c in g.all_coeffs()],
           "roots": [r.text for r in roots if r.root.is_real]}
    if est:
        out["primes"] = est.primes
    return out


def w_engine(engine, n_el, which):
    """One exact Method 1 run on a beam chain: CPU time, and a digest of Delta and the numerators asked for."""
    import hashlib

    sys.set_int_max_str_digits(0)
    from antires_sym import Modification, work
    from antires_sym.models.chain import beam_chain

    s = beam_chain(n_el)
    mod = Modification((n_el // 2, n_el // 2 + 1))
    dofs = [s.N - 1] if which == "tip" else None
    c0 = time.process_time()
    with work.reporting(None), work.limits(max_seconds=math.inf, max_megabytes=math.inf):
        x = mod.response(s, 60, engine=engine, dofs=dofs)
        g = [x.g[s.N - 2]] if dofs else list(x.g)
    cpu = time.process_time() - c0
    rss = _rss_mb()  # the engine's peak, before the digest
    # sha256 of str([Delta's coefficients, g's coefficients...]), streamed one polynomial at a time (the text of
    # every numerator at once would be ~2 N (r + 1) numbers of ~det digits: N = 8000, ~9 GB), each integer
    # written by GMP (fmpz): CPython's int -> str is quadratic (57,000 digits: 39 ms against 1.8 ms), which made
    # the digest of every DOF at N = 8000 about 50 min.  The same text as str(p.all_coeffs()), so the same digest.
    # The flint-backed coefficients are written as they are (str(fmpq) is "p/q" or "p", as SymPy's Rational):
    # all_coeffs() would build a SymPy Rational of each, a gcd of two ~190,000-bit integers in Python.
    import flint

    def text(c):
        p, q = int(c.p), int(c.q)
        return str(flint.fmpz(p)) if q == 1 else f"{flint.fmpz(p)}/{flint.fmpz(q)}"

    def coeffs(p):
        rep = p.rep.to_list()
        if rep and all(isinstance(c, flint.fmpq) for c in rep):
            return [str(c) for c in rep]
        return [text(c) for c in p.all_coeffs()]

    h = hashlib.sha256(b"[")
    for i, p in enumerate([x.Delta] + g):
        h.update(((", " if i else "") + "[" + ", ".join(coeffs(p)) + "]").encode())
    h.update(b"]")
    return {"cpu": cpu, "rss": rss, "digest": h.hexdigest()[:16], "engine": x.engine}


def w_choice(n_el, which, megabytes=math.inf):
    """The auto choice under a memory limit, and every engine's time and memory estimates (no engine runs)."""
    from antires_sym import Modification, work
    from antires_sym.errors import WorkLimitError
    from antires_sym.methods.modification import choose_engine, engine_estimates, engine_megabytes
    from antires_sym.models.chain import beam_chain

    s = beam_chain(n_el)
    mod, dofs = Modification((n_el // 2, n_el // 2 + 1)), [s.N - 1] if which == "tip" else None
    est, mb = engine_estimates(s, mod, 60, dofs), engine_megabytes(s, mod, 60, dofs)
    try:
        with work.limits(max_megabytes=megabytes):
            choice = choose_engine(s, 60, modification=mod, dofs=dofs)
    except WorkLimitError:
        choice = None  # no engine within the limit
    return {"choice": choice, "estimates": est, "megabytes": mb}


def w_kernel(kern, n_el, tree=None):
    """The multimodular engine with one elimination kernel, fresh process (numba's import counted), then warm.

    ``tree``: run that copy of the package (the code before this work) instead of this one.
    """
    if tree:
        sys.path.insert(0, tree)
    sys.set_int_max_str_digits(0)
    from antires_sym import Modification, work
    from antires_sym.engines import multimodular
    from antires_sym.models.chain import beam_chain

    s = beam_chain(n_el)
    mod = Modification((n_el // 2, n_el // 2 + 1))
    spent = [0.0]
    inner = multimodular._eliminate

    def timed(*args, **kw):
        t = time.process_time()
        try:
            return inner(*args, **kw)
        finally:
            spent[0] += time.process_time() - t

    multimodular._eliminate = timed
    out = {"file": multimodular.__file__}
    for run in ("fresh", "warm"):  # the second call in the same process: numba imported and its code loaded
        spent[0] = 0.0
        c0 = time.process_time()
        with work.reporting(None), work.limits(max_seconds=math.inf, max_megabytes=math.inf):
            Delta, g, *_ = multimodular.delta_and_numerators(s, mod, 60, [s.N - 1], kernel=kern)
        out[run] = {"cpu": time.process_time() - c0, "eliminate": spent[0]}
    out["cpu"], out["eliminate"] = out["fresh"]["cpu"], out["fresh"]["eliminate"]
    out["coefficients"] = [str(c) for c in Delta] + [str(c) for c in g[s.N - 1]]
    native = sys.modules.get("antires_sym.engines._modp_native")
    out["how"] = native.how() if native is not None else None
    out["numba imported"] = "numba" in sys.modules
    return out


def w_kernel_build():
    """An installation's first run of the numba kernel (an empty cache folder): numba compiles it, writes the object."""
    from antires_sym.engines import _modp_native

    def children():  # the build's trial runs in a child process (_modp_native._tried)
        r = resource.getrusage(resource.RUSAGE_CHILDREN)
        return r.ru_utime + r.ru_stime

    c0, k0 = time.process_time(), children()
    _modp_native._kernel()
    build = time.process_time() - c0 + children() - k0
    return {"build": build, "how": _modp_native.how()}


def w_float_chain(n_el):
    import numpy as np

    from antires_sym import Modification
    from antires_sym.engines.sparse import SparseReceptance, modification_response
    from antires_sym.models.chain import beam_chain_float

    c0 = time.process_time()
    m = beam_chain_float(n_el)
    r = modification_response(SparseReceptance(m, 60), Modification((n_el // 2, n_el // 2 + 1)))
    roots = r.roots(m.N - 1)
    real = sorted(float(z.real) for z in roots if abs(z.imag) < 1e-9 * max(1, abs(z)))
    return {"cpu": time.process_time() - c0, "rss": _rss_mb(), "roots": real, "finite": bool(np.isfinite(r.g).all())}


def w_at_float(points):
    import numpy as np
    from sympy import QQ

    from antires_sym import Modification, helicopter
    from antires_sym.engines import numeric
    from antires_sym.models.helicopter import PAPER_W

    s = helicopter()
    mod = Modification((12, 19))
    x = mod.response(s, 60)
    a = np.linspace(-0.999, 1.0, points)
    dr = x[31]
    dr.at_float(a[:10])
    x.at_float(a[:10])

    def best(f, reps):  # (CPU min, CPU median, wall min): CPU time is what the load changes least
        cs, ws = [], []
        for _ in range(reps):
            c, t = time.process_time(), time.perf_counter()
            f()
            cs.append(time.process_time() - c)
            ws.append(time.perf_counter() - t)
        return min(cs), statistics.median(cs), min(ws)

    one = best(lambda: dr.at_float(a), 15)
    every = best(lambda: x.at_float(a), 5)
    fr = mod.response_float(s, 60, reduce_rank=True)
    m = 10000
    c = time.perf_counter()
    for p in a[:m]:
        fr.at(p)
    loop = (time.perf_counter() - c) / m  # wall, as the issue measured it
    m2 = 300
    c = time.perf_counter()
    numeric.sweep(s, mod.elements, mod.property, PAPER_W, a[:m2])
    brute = (time.perf_counter() - c) / m2
    # accuracy: exact rational evaluation at the float points (dyadic rationals), away from poles
    pts = np.linspace(-0.999, 1.0, 201)
    y = x.at_float(pts)
    worst = 0.0
    poles = [float(r.value) for r in x.poles(15) if r.root.is_real]
    for j, p in enumerate(pts):
        if min(abs(p - q) for q in poles) < 1e-3:
            continue
        ex = np.array([float(v) for v in x.at(QQ(*float(p).as_integer_ratio()))])
        nz = ex != 0
        worst = max(worst, float(np.max(np.abs(y[nz, j] - ex[nz]) / np.abs(ex[nz]))))
    return {"one": one, "all": every, "loop_per_point": loop, "brute_per_point": brute, "points": points,
            "worst_rel": worst}


def w_float_1e6(n_el, previous):
    import numpy as np

    from antires_sym import Modification
    from antires_sym.engines.sparse import SparseModel, SparseReceptance, couple, design_response, modification_response
    from antires_sym.methods.appendant import beam

    t0, c0 = time.perf_counter(), time.process_time()
    if previous:  # the route before: exact assembly, then the float conversion
        from antires_sym.models.chain import beam_chain

        s = beam_chain(n_el)
        m = SparseModel.from_structure(s)
        host = s
    else:
        from antires_sym.models.chain import beam_chain_float

        m = beam_chain_float(n_el)
        host = m.structure
    build = time.perf_counter() - t0
    rc = SparseReceptance(m, 60)
    mid = n_el // 2
    r1 = modification_response(rc, Modification((mid, mid + 1)))
    r1.roots(m.N - 1)
    node = 2 * mid - 1
    app = beam(host, (node, node + 1), (node + 16, node + 17), 4, "3e6", 1, length=32)
    r3 = design_response(rc, app)
    c2 = couple(rc, [app])
    x1 = r3.at(1.0)
    return {"wall": time.perf_counter() - t0, "cpu": time.process_time() - c0, "build_wall": build,
            "rss": _rss_mb(), "m2_vs_m3": float(np.linalg.norm(c2.x - x1) / np.linalg.norm(c2.x))}


# -- the driver ------------------------------------------------------------------------------

def _worker(name, *args, cap=None, env=None, python_path=None, address_mb=None):
    """Run a worker in a subprocess: its JSON result, or {"error": ...}; None when stopped at the cap.

    ``address_mb`` bounds the child's address space (RLIMIT_AS): past it the child fails with a
    MemoryError instead of exhausting the machine.
    """
    e = dict(os.environ, **(env or {}))
    e["PYTHONPATH"] = python_path or ROOT

    def bound():
        if address_mb is not None:
            b = int(address_mb * 2 ** 20)
            resource.setrlimit(resource.RLIMIT_AS, (b, b))
    try:
        p = subprocess.run([sys.executable, os.path.abspath(__file__), "--worker", json.dumps([name, *args])],
                           capture_output=True, text=True, timeout=cap, env=e, preexec_fn=bound)
    except subprocess.TimeoutExpired:
        return None
    if p.returncode:
        return {"error": (p.stderr.strip().splitlines() or ["?"])[-1]}
    return json.loads(p.stdout.strip().splitlines()[-1])


def _child(cmd, *, cap=None, python_path=ROOT, cwd=None, codes=(0, 1)):
    """(CPU seconds of the child, wall seconds, stderr) of a command; None at the cap."""
    env = dict(os.environ, PYTHONPATH=python_path)
    env.pop("PYTHONDONTWRITEBYTECODE", None)  # bytecode caches warm, as after an installation
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t = time.perf_counter()
    try:
        p = subprocess.run([sys.executable, "-X", f"pycache_prefix={tempfile.gettempdir()}/antires_bench_pyc",
                            *cmd], capture_output=True, text=True, timeout=cap, env=env, cwd=cwd)
    except subprocess.TimeoutExpired:
        return None
    wall = time.perf_counter() - t
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    if p.returncode not in codes:
        raise RuntimeError(f"{cmd}: exit {p.returncode}: {p.stderr.strip()[-300:]}")
    return cpu, wall, p.stderr


def _previous_tree(rev):
    """The package at ``rev`` in a temporary folder (git archive), or None without git."""
    d = tempfile.mkdtemp(prefix="antires_previous_")
    atexit.register(shutil.rmtree, d, True)  # removed when the script ends (a run used to leave a copy)
    try:
        tar = subprocess.run(["git", "-C", ROOT, "archive", rev, "antires_sym"], capture_output=True, check=True)
        subprocess.run(["tar", "-x", "-C", d], input=tar.stdout, check=True)
    except (OSError, subprocess.CalledProcessError):
        return None
    return d


def _secs(v):
    if v is None:
        return "-"
    return f"{v * 1e3:.3g} ms" if v < 1 else f"{v:.3g} s"


def _table(rows, head):
    w = [max(len(str(r[i])) for r in rows + [head]) for i in range(len(head))]
    print("  " + "  ".join(f"{h:<{w[i]}}" for i, h in enumerate(head)))
    print("  " + "  ".join("-" * x for x in w))
    for r in rows:
        print("  " + "  ".join(f"{str(c):<{w[i]}}" for i, c in enumerate(r)))


def section_exact(a, goals):
    print(f"\n1. Exact Method 1, beam chain (two middle elements, tip DOF); load {_load()}")
    sizes = [250, 500] if a.quick else [500, 1000, 2000, 2500, 5000]  # elements: N = 1000 ... 10,000
    rows, mm = [], {}
    for n_el in sizes:
        N = 2 * n_el
        r = _worker("exact", "multimodular", n_el)
        b = _worker("exact", "banded", n_el, cap=a.cap) if N <= a.banded_max else None
        f = _worker("float_chain", n_el)
        same = "-"
        if b is not None and "error" not in b and "error" not in r:
            same = "==" if (b["Delta"], b["g"]) == (r["Delta"], r["g"]) else "DIFFER"
        froots = "-"
        if "error" not in r and f and "error" not in f:
            cert = [float(x) for x in r["roots"]]
            d = [min(abs(c - x) for x in f["roots"]) for c in cert] if f["roots"] else []
            froots = f"{max(d):.1e}" if d else "-"
        mm[N] = r.get("cpu")
        banded = _secs(b["cpu"]) if b and "error" not in b else (f"> {a.cap:.0f} s (stopped)" if N <= a.banded_max
                                                                   else "not run")
        rows.append((N, _secs(r.get("cpu")), _secs(r.get("wall")), _secs(r.get("estimate")), r.get("primes", "-"),
                     f"{r.get('rss', 0):.0f} MB", banded, same, _secs(f.get("cpu") if f else None), froots))
        print(f"    N = {N}: multimodular {_secs(r.get('cpu'))}, banded {banded}  (load {_load()})", flush=True)
    _table(rows, ("N", "multimodular CPU", "wall", "estimate", "primes", "RSS", "banded (previous) CPU",
                  "exact agree", "float path CPU", "float vs certified roots"))
    ns = [n for n in sorted(mm) if mm[n] and n >= 1000]
    if len(ns) >= 2:
        xs, ys = [math.log(n) for n in ns], [math.log(mm[n]) for n in ns]
        xb, yb = statistics.mean(xs), statistics.mean(ys)
        slope = sum((x - xb) * (y - yb) for x, y in zip(xs, ys)) / sum((x - xb) ** 2 for x in xs)
        print(f"  exponent (least squares, N = {ns[0]}..{ns[-1]}): {slope:.2f}")
        goals.append(("exact N = 1000 < 1 s", mm.get(1000), 1.0))
        goals.append(("exact N = 4000 < 20 s", mm.get(4000), 20.0))
        goals.append(("exact N = 5000 runs", mm.get(5000), math.inf))
        goals.append(("exponent <= 2", slope, 2.0))


def section_startup(a, goals, prev):
    print(f"\n2. Start-up (fresh interpreters, warm bytecode caches, interleaved); load {_load()}")
    reps = 5 if a.quick else 15
    codes = [("sympy", ["-c", "import sympy"], ROOT), ("antires_sym", ["-c", "import antires_sym"], ROOT)]
    if prev:
        codes.append(("antires_sym (previous)", ["-c", "import antires_sym"], prev))
    cli = ["-m", "antires_sym", "alpha", "--elements", "12", "19", "--dof", "31"]
    codes.append(("antires alpha --elements 12 19 --dof 31", cli, ROOT))
    if prev:
        codes.append(("antires alpha ... (previous)", cli, prev))
    res = {name: [] for name, _, _ in codes}
    for _ in range(reps):
        for name, cmd, path in codes:
            cpu, wall, _ = _child(cmd, python_path=path)
            res[name].append((cpu, wall))
    rows = []
    for name, v in res.items():
        cpus, walls = [c for c, _ in v], [w for _, w in v]
        rows.append((name, _secs(statistics.median(cpus)), _secs(min(cpus)), _secs(statistics.median(walls)),
                     _secs(min(walls))))
    _table(rows, ("command", "CPU median", "CPU min", "wall median", "wall min"))
    med = {n: statistics.median([c for c, _ in v]) for n, v in res.items()}
    ratio = med["antires_sym"] / med["sympy"]
    print(f"  import antires_sym / import sympy: {ratio:.2f} (CPU medians)"
          + (f"; previous {med['antires_sym (previous)'] / med['sympy']:.2f}" if prev else ""))
    goals.append(("import antires_sym <= 1.2 x import sympy", ratio, 1.2))
    wall = statistics.median([w for _, w in res["antires alpha --elements 12 19 --dof 31"]])
    goals.append(("antires alpha --elements 12 19 --dof 31 < 0.8 s wall", wall, 0.8))


def section_at_float(a, goals):
    print(f"\n3. Vectorised float evaluation (helicopter, elements 12 and 19, w = 60); load {_load()}")
    r = _worker("at_float", 10000 if a.quick else 100000)
    n = r["points"]
    rows = [
        (f"at_float, one DOF, {n} values", _secs(r["one"][0]), _secs(r["one"][1]), _secs(r["one"][2])),
        (f"at_float, all 44 DOF, {n} values each", _secs(r["all"][0]), _secs(r["all"][1]), _secs(r["all"][2])),
        (f"previous: FloatResponse.at loop, {n} points", _secs(r["loop_per_point"] * n), "-",
         "per point " + _secs(r["loop_per_point"])),
        (f"float brute force numeric.sweep, {n} points", _secs(r["brute_per_point"] * n), "-",
         "per point " + _secs(r["brute_per_point"])),
    ]
    _table(rows, ("what", "CPU min", "CPU median", "wall min / note"))
    print(f"  largest relative error against exact rational evaluation, 201 points, all DOF, >= 1e-3 from "
          f"a pole: {r['worst_rel']:.1e}")
    goals.append(("at_float 1e5 values, one DOF < 5 ms (CPU)", r["one"][0] * 1e5 / n, 5e-3))
    goals.append(("at_float 1e5 values, 44 DOF < 0.1 s (CPU)", r["all"][0] * 1e5 / n, 0.1))
    goals.append(("at_float relative error <= 1e-10 away from poles", r["worst_rel"], 1e-10))


def section_float_1e6(a, goals):
    n_el = 50000 if a.quick else 500000
    print(f"\n4. Float path, {2 * n_el}-DOF chain end to end; load {_load()}")
    now = _worker("float_1e6", n_el, False)
    old = _worker("float_1e6", n_el, True, cap=a.cap) if not a.quick else None
    rows = [("built in float (beam_chain_float)", _secs(now["wall"]), _secs(now["cpu"]), _secs(now["build_wall"]),
             f"{now['rss']:.0f} MB")]
    if old is not None and "error" not in old:
        rows.append(("previous: exact assembly + from_structure", _secs(old["wall"]), _secs(old["cpu"]),
                     _secs(old["build_wall"]), f"{old['rss']:.0f} MB"))
    elif not a.quick:
        rows.append(("previous: exact assembly + from_structure", f"> {a.cap:.0f} s (stopped)", "-", "-", "-"))
    _table(rows, ("route", "wall", "CPU", "of which the model (wall)", "peak RSS"))
    print(f"  Method 2 x(beta = 1) vs Method 3 x(1): relative {now['m2_vs_m3']:.1e}")
    if not a.quick:
        goals.append((f"{2 * n_el}-DOF float chain end to end < 15 s (wall)", now["wall"], 15.0))


def section_long(a, goals, prev):
    n = 60 if a.quick else 300
    print(f"\n5. Long work: Method 3 with a {n}-element beam (antires beta); load {_load()}")
    cmd = ["-m", "antires_sym", "beta", "--beam", "29,30:37,38", "--n-elements", str(n), "--EI", "3e7",
           "--mass", "1", "--dof", "33", "--dps", "12"]
    now = _child(cmd)
    rows = [("now", _secs(now[0]), _secs(now[1]))]
    if prev and not a.quick:
        old = _child(cmd, cap=a.cap, python_path=prev)
        rows.append(("previous", _secs(old[0]) if old else f"> {a.cap:.0f} s (stopped)", _secs(old[1]) if old else "-"))
    _table(rows, ("code", "CPU", "wall"))
    said = [ln for ln in now[2].splitlines() if ln.startswith("antires:")]
    print("  what it printed on stderr:" if said else "  (nothing printed on stderr: estimated below 3 s)")
    for ln in said[:6]:
        print(f"    {ln}")
    refused = _child(["-m", "antires_sym", "beta", "--beam", "29,30:37,38", "--n-elements", "500", "--EI", "3e7",
                      "--mass", "1", "--dof", "33", "--max-seconds", "1"], codes=(2,))
    print(f"  with --max-seconds 1 and 500 elements: refused after {_secs(refused[1])} wall: "
          f"{refused[2].strip().splitlines()[-1][:160]}")


def section_paper(a, goals, prev):
    print(f"\n6. antires paper --plots DIR; load {_load()}")
    reps = 1 if a.quick else 3
    rows, walls, cpus = [], [], []
    for label, path in (("now", ROOT), ("previous", prev)):
        if path is None or (a.quick and label == "previous"):
            continue
        runs = []
        for _ in range(reps):
            with tempfile.TemporaryDirectory() as d:
                runs.append(_child(["-m", "antires_sym", "paper", "--plots", d], cap=a.cap, python_path=path))
        runs = [r for r in runs if r]
        walls.append(statistics.median(w for _, w, _ in runs))
        cpus.append(min(c for c, _, _ in runs))
        rows.append((label, _secs(min(c for c, _, _ in runs)), _secs(statistics.median(w for _, w, _ in runs)),
                     _secs(min(w for _, w, _ in runs))))
    _table(rows, ("code", "CPU min", "wall median", "wall min"))
    if walls:
        goals.append(("antires paper --plots < 4 s (wall median)", walls[0], 4.0))
        goals.append(("antires paper --plots < 4 s (CPU min)", cpus[0], 4.0))


ENGINE_SIZES = (250, 500, 1000, 2000, 4000, 8000)


def section_engines(a, goals):
    """7. The engine choice: every engine's CPU time on the grid, the auto choice and its ratio to the best."""
    print(f"\n7. Engine choice, beam chain (two middle elements), tip DOF and all DOF; load {_load()}")
    sizes = (250, 500, 1000) if a.quick else ENGINE_SIZES
    engines = ("dense", "banded", "multimodular")
    rows, worst = [], 0.0
    limit = a.engine_megabytes
    for which in ("tip", "all"):
        stopped = set()  # an engine stopped at the cap is not run at larger N (its time only grows)
        for N in sizes:
            n_el = N // 2
            ch = _worker("choice", n_el, which, limit)
            t = {}
            est, mbs = ch.get("estimates", {}), ch.get("megabytes", {})
            for e in engines:
                if e in stopped:
                    t[e] = "skipped"
                    continue
                if mbs.get(e, 0) > limit:  # refused by its memory estimate: a result, as auto does
                    t[e] = "refused (est. " + (f"{mbs[e]:.0f} MB)" if mbs[e] < 1e3 else f"{mbs[e] / 1e3:.1f} GB)")
                    continue
                if est.get(e, 0) > a.engine_cap:
                    t[e] = f"not run (est. {_secs(est[e])})"
                    continue
                r = _worker("engine", e, n_el, which, cap=a.engine_cap, address_mb=limit + 4096)
                if r is None:
                    stopped.add(e)
                    t[e] = f"> {a.engine_cap:.0f} s"
                elif "error" in r:
                    t[e] = r["error"][:40]
                else:
                    t[e] = r
            done = {e: v["cpu"] for e, v in t.items() if isinstance(v, dict)}
            digests = {v["digest"] for v in t.values() if isinstance(v, dict)}
            best = min(done, key=done.get) if done else None
            auto = ch.get("choice")
            if auto in done:
                ratio = done[auto] / done[best]
                shown = f"{ratio:.2f}"
            elif auto is not None and str(t.get(auto, "")).startswith(">") and done:
                ratio, shown = math.inf, f"> {a.engine_cap / done[best]:.1f}"  # another engine finished
            else:
                ratio, shown = None, "-"
            if ratio is not None:
                worst = max(worst, ratio)
            cell = [(_secs(t[e]["cpu"]) if isinstance(t[e], dict) else t[e]) for e in engines]
            rss = " / ".join(f"{t[e]['rss']:.0f}" if isinstance(t[e], dict) else "-" for e in engines)
            rows.append((which, N, *cell, best or "-", auto or "none fits", shown,
                         " / ".join(_secs(est.get(e)) for e in engines), rss,
                         " / ".join(f"{mbs[e]:.0f}" if e in mbs else "-" for e in engines),
                         "==" if len(digests) == 1 and len(done) > 1 else ("DIFFER" if len(digests) > 1 else "-")))
            print(f"    {which} N = {N}: " + ", ".join(f"{e} {c}" for e, c in zip(engines, cell, strict=True)) +
                  f"; auto {auto} ({shown} x best)  (load {_load()})", flush=True)
    _table(rows, ("DOF", "N", "dense CPU", "banded CPU", "multimodular CPU", "best", "auto", "auto / best",
                  "estimates dense / banded / multimodular", "peak RSS MB", "estimated MB", "exact agree"))
    print(f"  an engine estimated above the cap ({a.engine_cap:.0f} s) is not run; one stopped at the cap (wall) "
          "is not run at larger N ('skipped'); one whose memory estimate is above --engine-megabytes "
          f"({limit:.0f} MB) is refused, and auto does not choose it; the ratio is to the best engine that ran; "
          "peak RSS is the worker process's (interpreter and imports included, about 70 MB)")
    goals.append(("auto engine <= 1.1 x the best on the grid", worst, 1.1))


def section_kernels(a, goals):
    """8. The per-prime elimination: the NumPy reference against the numba kernel, whole engine, tip DOF."""
    print(f"\n8. Multimodular elimination kernels, beam chain, tip DOF; load {_load()}")
    prev = None if a.quick else _previous_tree(a.kernel_previous)
    sizes = (500, 1000) if a.quick else (1000, 2000, 4000, 8000)
    # numba compiles on first use and the machine code is cached beside the module: compile both trees first
    _worker("kernel", "numba", 50)
    if prev:
        _worker("kernel", "numba", 50, prev)
    if not a.quick:  # an installation's first run: an empty cache folder
        with tempfile.TemporaryDirectory() as d:
            b = _worker("kernel_build", env={"NUMBA_CACHE_DIR": d})
        print(f"  the first run of an installation (empty cache): {_secs(b.get('build'))} CPU (its trial's child "
              f"included) to build the kernel "
              f"({b.get('how') or b.get('error')}); every later process loads the cached object", flush=True)
    rows, warm_rows = [], []
    for N in sizes:
        r = {}
        for k in ("numpy", "numba"):  # interleaved: numpy, numba, previous numba at each N
            r[k] = _worker("kernel", k, N // 2)
        if prev:
            r["before"] = _worker("kernel", "numba", N // 2, prev)
        ok = all(v and "error" not in v for v in r.values())
        same = "-"
        if ok:
            same = "==" if len({tuple(v["coefficients"]) for v in r.values()}) == 1 else "DIFFER"
            f, w = {k: v["fresh"] for k, v in r.items()}, {k: v["warm"] for k, v in r.items()}
            ratio, eratio = f["numpy"]["cpu"] / f["numba"]["cpu"], f["numpy"]["eliminate"] / f["numba"]["eliminate"]
            before = _secs(f["before"]["cpu"]) if "before" in f else "-"
            rows.append((N, _secs(f["numpy"]["cpu"]), _secs(f["numba"]["cpu"]), before, f"{ratio:.2f}",
                         _secs(f["numpy"]["eliminate"]), _secs(f["numba"]["eliminate"]), f"{eratio:.2f}", same))
            wr = w["numpy"]["cpu"] / w["numba"]["cpu"]
            warm_rows.append((N, _secs(w["numpy"]["cpu"]), _secs(w["numba"]["cpu"]),
                              _secs(w["before"]["cpu"]) if "before" in w else "-", f"{wr:.2f}",
                              _secs(w["numpy"]["eliminate"]), _secs(w["numba"]["eliminate"]),
                              f"{w['numpy']['eliminate'] / w['numba']['eliminate']:.2f}",
                              _secs(f["numba"]["cpu"] - w["numba"]["cpu"])))
            if N == 4000:
                how, imported = r["numba"].get("how"), r["numba"].get("numba imported")
                print(f"    N = 4000, this tree: the kernel's code {how}, numba imported: {imported}")
                goals.append((f"numba kernel >= 2.5 x the NumPy engine at N = 4000 (whole engine, fresh process; "
                              f"{ratio:.2f} x, shown as 2.5 / ratio)", 2.5 / ratio, 1.0))
        else:
            why = {k: v.get("error") if v else "stopped" for k, v in r.items()}
            rows.append((N, "-", "-", "-", "-", "-", "-", "-", str(why)))
        print(f"    N = {N} done (load {_load()})", flush=True)
    print("  fresh processes (the load of the kernel's cached code counted, and numba's import where it is imported); "
          f"'numba before': the kernel at {a.kernel_previous[:10]}" + ("" if prev else " (not run)"))
    _table(rows, ("N", "engine numpy CPU", "engine numba CPU", "numba before", "ratio", "_eliminate numpy",
                  "_eliminate numba", "ratio", "Delta, g_tip"))
    print("  warm: the second call in the same process; 'numba fixed' = fresh - warm numba engine (load the cached "
          "code, first-call costs)")
    _table(warm_rows, ("N", "engine numpy CPU", "engine numba CPU", "numba before", "ratio", "_eliminate numpy",
                       "_eliminate numba", "ratio", "numba fixed"))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--worker", default=None, help=argparse.SUPPRESS)
    ap.add_argument("--quick", action="store_true", help="small sizes, no previous-code runs")
    ap.add_argument("--cap", type=float, default=150.0, help="seconds after which a baseline is stopped")
    ap.add_argument("--banded-max", type=int, default=2000, help="largest N of the banded (previous) engine")
    ap.add_argument("--engine-cap", type=float, default=150.0,
                    help="wall seconds after which an engine of section 7 is stopped")
    ap.add_argument("--engine-megabytes", type=float, default=12000.0,
                    help="section 7's memory limit (MB): an engine estimated above it is refused, as auto does")
    ap.add_argument("--previous", default=PREVIOUS, help="git revision of the previous code")
    ap.add_argument("--kernel-previous", default=KERNEL_PREVIOUS,
                    help="git revision whose numba kernel section 8 shows beside this one")
    ap.add_argument("--only", default=None, help="comma-separated section numbers to run (default all)")
    a = ap.parse_args(argv)
    if a.worker:
        name, *args = json.loads(a.worker)
        print(json.dumps(globals()[f"w_{name}"](*args)))
        return 0
    print(f"Speed benchmark; Python {sys.version.split()[0]}, {os.cpu_count()} cores, load average {_load()}")
    goals = []
    only = set(a.only.split(",")) if a.only else None
    prev = None  # the previous code, for sections 2, 5 and 6 only (extracting it takes a few seconds)
    if not a.quick and (only is None or only & {"2", "5", "6"}):
        prev = _previous_tree(a.previous)
        print(f"previous code: {a.previous[:10]} " + (f"in {prev}" if prev else "(git archive failed: not run)"))
    for k, f in (("1", lambda: section_exact(a, goals)), ("2", lambda: section_startup(a, goals, prev)),
                 ("3", lambda: section_at_float(a, goals)), ("4", lambda: section_float_1e6(a, goals)),
                 ("5", lambda: section_long(a, goals, prev)), ("6", lambda: section_paper(a, goals, prev)),
                 ("7", lambda: section_engines(a, goals)), ("8", lambda: section_kernels(a, goals))):
        if only is None or k in only:
            f()
    print(f"\nGoals (load average at the end {_load()})")
    for what, value, limit in goals:
        if value is None:
            print(f"  {what}: not measured")
            continue
        ok = value <= limit
        shown = f"{value:.2g}" if value < 1e-3 else f"{value:.3g}"
        print(f"  {what}: {shown} -> {'MET' if ok else 'MISSED'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

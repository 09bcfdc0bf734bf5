"""The multimodular engine gives exactly (==) what the receptance engines give.

Compared with the dense and banded engines (exact receptance columns over QQ,
an independent route: no prime, no CRT) on the helicopter (all 44 DOF), on a
moderate beam chain, on random structures (tests/strategies.py, which also
exercise exact zero pivots of indefinite Z), and on hand-made systems that
force the engine's rare paths: a prime dividing det Z, a pivot that vanishes
modulo one prime only.  Large N is measured in benchmarks/bench_large.py, not
here.
"""

import math

import pytest
from hypothesis import assume, given
from hypothesis import strategies as st
from strategies import examples, frequencies, modifications, structures
from sympy import QQ
from sympy.polys.matrices import DomainMatrix

from antires_sym import work
from antires_sym.engines import multimodular, multimodular_cost
from antires_sym.errors import InputError, NotSupportedError, ResonanceError, WorkLimitError
from antires_sym.impedance import impedance
from antires_sym.methods.modification import Modification, antiresonance, choose_engine
from antires_sym.model import Element, Structure
from antires_sym.models import helicopter
from antires_sym.models.chain import beam_chain


def _same(a, b, dofs):
    assert a.Delta == b.Delta
    assert (a.rank, a.formal_degree, a.lower, a.param) == (b.rank, b.formal_degree, b.lower, b.param)
    for d in dofs:
        assert a.g[d - 1] == b.g[d - 1], f"DOF {d}"


@pytest.mark.parametrize("mod", [Modification((12, 19)), Modification((12, 19), "mass"), Modification((3, 4, 5))])
def test_helicopter_all_dofs(heli, mod):
    ref = mod.response(heli, 60, engine="dense")
    x = mod.response(heli, 60, engine="multimodular")
    assert x.engine == "multimodular" and ref.engine == "dense"
    assert x == ref  # every numerator, rank, degrees, labels (the engine name is not compared)


def test_helicopter_other_frequency_and_rotor_speed():
    s = helicopter(Omega=27)
    mod = Modification((20, 21))
    assert mod.response(s, 41, engine="multimodular") == mod.response(s, 41, engine="dense")


def test_chain_against_banded():
    s = beam_chain(110)  # N = 220: the banded exact solver and the multimodular engine (auto's size rule)
    mod = Modification((55, 56))
    tip, mid = s.N - 1, 110
    assert choose_engine(s, 60) == "multimodular"
    x = mod.response(s, 60, engine="multimodular", dofs=[tip, mid])
    ref = mod.response(s, 60, engine="banded")
    assert x.engine == "multimodular" and ref.engine == "banded"
    _same(x, ref, [tip, mid])
    # a DOF not asked for is built on first access, by a run of its own
    assert x.g[0] == ref.g[0]
    mm, bd = (antiresonance(s, mod, tip, 60, dps=12, engine=e) for e in ("multimodular", "banded"))
    assert [(r.text, r.cls) for r in mm.roots] == [(r.text, r.cls) for r in bd.roots]


@st.composite
def cases(draw):
    s = draw(structures())
    w = draw(frequencies)
    assume(impedance(s, w).det() != 0)
    return s, draw(modifications(s)), w


@examples(60)
@given(cases())
def test_random_structures(case):
    s, mod, w = case
    try:
        ref = mod.response(s, w, engine="dense")
    except InputError:  # D = 0: nothing to design
        assume(False)
    assert mod.response(s, w, engine="multimodular") == ref


def _structure(K, M, f, element_dofs):
    N = len(K)
    Kd = DomainMatrix([[QQ(v) for v in row] for row in K], (N, N), QQ)
    Md = DomainMatrix([[QQ(v) for v in row] for row in M], (N, N), QQ)
    n = len(element_dofs)
    Ke = DomainMatrix([[QQ(2 if i == j else -1) for j in range(n)] for i in range(n)], (n, n), QQ)
    e = Element(1, tuple(element_dofs), Ke, DomainMatrix.zeros((n, n), QQ), (("k", QQ(1)),), "spring")
    return Structure(M=Md, K=Kd, f=DomainMatrix([[QQ(v)] for v in f], (N, 1), QQ), elements=(e,), name="hand-made")


def test_prime_dividing_det_z_is_replaced():
    p1 = multimodular.primes(1)[0]
    # Z = K - M at w = 1 is diag(p1, 3, 5) + coupling: det Z = p1 * 15 - ... chosen so that p1 | det Z
    K = [[p1 + 1, 0, 0], [0, 4, 1], [0, 1, 6]]
    s = _structure(K, [[1, 0, 0], [0, 1, 0], [0, 0, 1]], [1, 1, 1], (1, 2))
    assert int(impedance(s, 1).det()) % p1 == 0
    mod = Modification((1,))
    assert mod.response(s, 1, engine="multimodular") == mod.response(s, 1, engine="dense")


def test_pivot_zero_modulo_one_prime_and_exactly():
    p1 = multimodular.primes(1)[0]
    mod = Modification((1,))
    # Z[0, 0] = p1: zero modulo the first prime only (a row exchange in that lane)
    s = _structure([[p1 + 1, 1], [1, 2]], [[1, 0], [0, 1]], [1, 2], (1, 2))
    assert mod.response(s, 1, engine="multimodular") == mod.response(s, 1, engine="dense")
    # Z[0, 0] = 0 exactly: a row exchange in every lane
    s = _structure([[1, 1], [1, 2]], [[1, 0], [0, 1]], [1, 2], (1, 2))
    assert impedance(s, 1).to_Matrix()[0, 0] == 0
    assert mod.response(s, 1, engine="multimodular") == mod.response(s, 1, engine="dense")


def test_bound_covers_the_coefficients(heli):
    # P = det(S Z) Delta: every coefficient (and those of every Q_k) lies below Hadamard's bound
    mod = Modification((12, 19))
    x = mod.response(heli, 60, engine="multimodular")
    m, D = mod.matrix(heli, 60)
    sy = multimodular._integer_system(impedance(heli, 60), [d - 1 for d in m], D, heli.f)
    Z = impedance(heli, 60)
    scale = 1
    Dl, fl = D.to_list(), heli.f.to_list()
    for i, row in enumerate(Z.to_list()):  # S: the lcm of the denominators of each row of [Z | D | f]
        extra = Dl[m.index(i + 1)] if i + 1 in m else []
        scale *= math.lcm(*[int(v.denominator) for v in list(row) + list(extra) + [fl[i][0]]])
    detA = Z.to_dfm().det() * scale
    worst = max(abs(QQ.from_sympy(c) * detA) for p in [x.Delta] + list(x.g) for c in p.all_coeffs())
    assert 0 < math.log2(worst) < sy.bound_bits


def test_errors_and_limits(heli):
    mod = Modification((12, 19))
    with pytest.raises(NotSupportedError, match="damped"):
        mod.response(helicopter(damping=True), 60, engine="multimodular")
    with pytest.raises(InputError, match="unknown engine"):
        mod.response(heli, 60, engine="fast")
    s = _structure([[2, -1], [-1, 2]], [[1, 0], [0, 1]], [1, 0], (1, 2))  # natural frequencies 1 and sqrt(3)
    with pytest.raises(ResonanceError):
        Modification((1,)).response(s, 1, engine="multimodular")
    with work.limits(max_seconds=1e-9), pytest.raises(WorkLimitError, match="multimodular"):
        mod.response(beam_chain(80), 60, engine="multimodular")
    e = multimodular.estimate(beam_chain(80), Modification((40, 41)), 60, dofs=[159])
    assert e.primes * (multimodular.PRIME_BITS - 0.01) >= e.bound_bits and e.N == 160 and e.rhs == 7


def test_choose_engine(heli):
    assert choose_engine(heli, 60) == "dense"
    assert choose_engine(helicopter(damping=True), 60) == "dense"
    assert choose_engine(beam_chain(100), 60) == "multimodular"
    assert choose_engine(heli, 60, "banded") == "banded"
    assert Modification((12, 19)).response(heli, 60, engine="banded") == Modification((12, 19)).response(heli, 60)


@pytest.mark.parametrize("elements, prop", [((2, 3), "stiffness"), ((1, 6), "mass"), ((4,), "stiffness")])
def test_example_user_model(elements, prop):
    # the repository's example user model (examples/cantilever.toml, a TOML beam with a spring), every DOF
    import os

    from antires_sym.io import load_structure

    s = load_structure(os.path.join(os.path.dirname(__file__), os.pardir, "examples", "cantilever.toml"))
    mod = Modification(elements, prop)
    for w in (7, 60):
        assert mod.response(s, w, engine="multimodular") == mod.response(s, w, engine="dense")


# -- the compiled kernel (numba, the `fast` extra): == the NumPy reference, coefficient by coefficient ----------

def _both_kernels(s, mod, w, dofs):
    pytest.importorskip("numba")
    with work.reporting(None):
        a = multimodular.delta_and_numerators(s, mod, w, dofs, kernel="numpy")
        b = multimodular.delta_and_numerators(s, mod, w, dofs, kernel="numba")
    assert a[0] == b[0]  # every coefficient of Delta, exactly
    assert a[1] == b[1]  # every coefficient of every g_k asked for
    assert (a[4].kernel, b[4].kernel) == ("numpy", "numba")


@pytest.mark.parametrize("mod", [Modification((12, 19)), Modification((3, 4, 5), "mass")])
def test_numba_kernel_equals_numpy_helicopter(heli, mod):
    _both_kernels(heli, mod, 60, list(range(1, 45)))  # reordered by RCM, band wider than a chain's


def test_numba_kernel_equals_numpy_chain_and_rare_paths():
    s = beam_chain(120)
    _both_kernels(s, Modification((60, 61)), 60, [1, 120, s.N - 1, s.N])
    p1 = multimodular.primes(1)[0]
    mod = Modification((1,))
    _both_kernels(_structure([[p1 + 1, 1], [1, 2]], [[1, 0], [0, 1]], [1, 2], (1, 2)), mod, 1, [1, 2])  # one lane
    _both_kernels(_structure([[1, 1], [1, 2]], [[1, 0], [0, 1]], [1, 2], (1, 2)), mod, 1, [1, 2])  # every lane
    _both_kernels(_structure([[p1 + 1, 0, 0], [0, 4, 1], [0, 1, 6]], [[1, 0, 0], [0, 1, 0], [0, 0, 1]], [1, 1, 1],
                             (1, 2)), mod, 1, [1, 2, 3])  # a prime dividing det Z


def _elimination(s, mod, w, dofs, P, kern):
    """_eliminate's (ok, det, X) for a structure, as delta_and_numerators calls it, canonical residues."""
    import numpy as np

    _, _, _, _, _, n, sy, rows_k, kmin = multimodular._prepare(s, mod, w, dofs)
    vals, vid, bid, live, _ = multimodular._value_ids(sy, 1 + n)
    ok, det, X = multimodular._eliminate(sy, vals, vid, bid, live, 1 + n, kmin, list(sy.m_pos) + rows_k, P,
                                         kernel=kern)
    pint = P.astype(np.int64)
    return ok, np.mod(np.rint(det).astype(np.int64), pint), np.mod(np.rint(X).astype(np.int64), pint), sy


def _kernels_agree(s, mod, w, dofs, counts, offset=0):
    """The numba kernel's (ok, det(A0), X) == the NumPy reference's, lane by lane, for batches of ``counts`` primes."""
    import numpy as np

    pytest.importorskip("numba")
    for count in counts:
        P = np.array(multimodular.primes(offset + count)[offset:], dtype=np.float64)
        a, b = _elimination(s, mod, w, dofs, P, "numpy"), _elimination(s, mod, w, dofs, P, "numba")
        assert (a[0] == b[0]).all() and (a[1] == b[1]).all() and (a[2] == b[2]).all(), f"{count} primes"
    return a


def test_numba_kernel_chunks_equal_numpy():
    from antires_sym.engines._modp_numba import LANES

    # a batch of one prime, one short of a chunk, one chunk, one over, and several chunks with a remainder
    counts = (1, LANES - 1, LANES, LANES + 1, 2 * LANES + 3)
    _kernels_agree(beam_chain(30), Modification((15, 16)), 60, [1, 31, 60], counts)
    # stored rows from the first (kmin = 0) and a DOF asked for twice (modified and asked for)
    _kernels_agree(beam_chain(12), Modification((1, 2)), 60, [1, 2, 3, 24], (LANES + 1,))


def test_numba_kernel_small_and_wide_bands():
    # N smaller than the band's width (a dense 3 x 3: lo = up = 2, Wc = 5 > N); and N = 1
    K = [[5, 1, 2], [1, 6, 1], [2, 1, 7]]
    s = _structure(K, [[1, 0, 0], [0, 1, 0], [0, 0, 1]], [1, 0, 1], (1, 2))
    sy = _kernels_agree(s, Modification((1,)), 1, [1, 2, 3], (1, 5, 70))[3]
    assert sy.N < sy.lo + sy.up + 1
    one = _structure([[3]], [[1]], [1], (1,))
    _kernels_agree(one, Modification((1,)), 1, [1], (1, 65))
    # the helicopter: lo = up = 8, so the back substitution sums 16 products (two reductions a row)
    _kernels_agree(helicopter(), Modification((12, 19)), 60, list(range(1, 45)), (67,))


def test_numba_kernel_row_exchanges():
    # Z = tridiag(0, 1): a zero pivot at every other step in every lane (row exchanges throughout)
    N = 8
    K = [[1 if i == j else (1 if abs(i - j) == 1 else 0) for j in range(N)] for i in range(N)]
    Mi = [[1 if i == j else 0 for j in range(N)] for i in range(N)]
    s = _structure(K, Mi, [0] * (N - 1) + [1], (3, 4))
    a = _kernels_agree(s, Modification((1,)), 1, [1, 5, N], (3, 66))
    assert a[0].all()
    # a pivot zero modulo one prime only (the first), exchanged in that lane alone; and a prime dividing
    # det Z (ok is False in that lane)
    p1 = multimodular.primes(1)[0]
    s = _structure([[p1 + 1, 1], [1, 2]], [[1, 0], [0, 1]], [1, 2], (1, 2))
    _kernels_agree(s, Modification((1,)), 1, [1, 2], (1, 65))
    s = _structure([[p1 + 1, 0, 0], [0, 4, 1], [0, 1, 6]], [[1, 0, 0], [0, 1, 0], [0, 0, 1]], [1, 1, 1], (1, 2))
    a = _kernels_agree(s, Modification((1,)), 1, [1, 2, 3], (1, 65))
    assert not a[0][0] and a[0][1:].all()


@examples(30)
@given(cases())
def test_numba_kernel_random_structures(case):
    # random structures (tests/strategies.py: indefinite Z with exact zero pivots, various bands), every DOF,
    # a batch of one chunk and three lanes more
    pytest.importorskip("numba")
    from antires_sym.engines._modp_numba import LANES

    s, mod, w = case
    try:
        _kernels_agree(s, mod, w, list(range(1, s.N + 1)), (LANES + 3,))
    except InputError:  # D = 0: nothing to design
        assume(False)


def test_auto_kernel_counts_numba_fixed_cost_once(monkeypatch):
    # a fresh process pays the load of the kernel's cached code (auto keeps NumPy for a 300-DOF chain, where
    # that is more than the kernel saves); once the kernel is loaded in the process, that cost is paid and
    # auto takes numba
    pytest.importorskip("numba")
    s = beam_chain(150)
    mod = Modification((75, 76))
    monkeypatch.setattr(multimodular_cost, "_numba_fixed", lambda: multimodular_cost._NUMBA_FIXED)
    assert multimodular.estimate(s, mod, 60, dofs=[s.N - 1]).kernel == "numpy"
    monkeypatch.undo()
    with work.reporting(None):
        multimodular.delta_and_numerators(beam_chain(3), Modification((1,)), 60, [1], kernel="numba")
    assert multimodular_cost._numba_fixed() == 0.0
    est = multimodular.estimate(s, mod, 60, dofs=[s.N - 1])
    assert est.kernel == "numba"
    assert est.seconds < multimodular.estimate(s, mod, 60, dofs=[s.N - 1], kernel="numpy").seconds
    # before the code is on disk for this machine, a fresh process would compile it: counted as such
    from antires_sym.engines import _modp_native

    monkeypatch.setattr(_modp_native, "loaded", lambda: False)
    monkeypatch.setattr(_modp_native, "cached", lambda: False)
    assert multimodular_cost._numba_fixed() == multimodular_cost._NUMBA_BUILD
    assert multimodular.estimate(beam_chain(2000), Modification((1000, 1001)), 60, dofs=[3999]).kernel == "numpy"


def test_numba_kernel_cached_code_runs_without_numba():
    # a later process loads the cached object code with llvmlite alone: numba is never imported, the
    # results are == the NumPy reference's
    import json
    import os
    import subprocess
    import sys

    pytest.importorskip("numba")

    assert multimodular.build_kernel() in ("built object", "cached object")  # built here if not cached yet
    code = """if True:
        import json, sys
        from antires_sym import Modification, work
        from antires_sym.engines import _modp_native, multimodular
        from antires_sym.models.chain import beam_chain
        s = beam_chain(40)
        with work.reporting(None):
            a, b = (multimodular.delta_and_numerators(s, Modification((20, 21)), 60, [1, s.N - 1], kernel=k)
                    for k in ("numba", "numpy"))
        print(json.dumps([a[0] == b[0] and a[1] == b[1], a[4].kernel, _modp_native.how(), "numba" in sys.modules]))
    """
    import antires_sym

    root = os.path.dirname(os.path.dirname(os.path.abspath(antires_sym.__file__)))
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([root, os.environ.get("PYTHONPATH", "")]))
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=300)
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout.strip().splitlines()[-1]) == [True, "numba", "cached object", False]


def test_numba_kernel_object_file_is_checked(tmp_path, monkeypatch):
    # the cache file carries a SHA-256 of its content: a truncated, altered or foreign file is not loaded
    from antires_sym.engines import _modp_native

    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))
    assert _modp_native._read("k1") is None
    assert _modp_native._write("k1", "entry", b"\x7fELF object code")
    assert _modp_native._read("k1") == ("entry", b"\x7fELF object code")
    path = tmp_path / "antires_sym" / _modp_native._file("k1")
    data = path.read_bytes()
    for bad in (data[:-1], data[:-1] + b"?", b"x" + data[1:], data[:len(_modp_native._MAGIC) + 10]):
        path.write_bytes(bad)
        assert _modp_native._read("k1") is None
    assert _modp_native._read("k2") is None  # another key: another file


def test_numba_kernel_refused_object_falls_back_to_numba(tmp_path, monkeypatch):
    # where no safe object code can be made, the process runs numba's own compilation of the same C function
    # (== NumPy), and that is written down, so that later processes load numba's cache at once
    pytest.importorskip("numba")
    from antires_sym.engines import _modp_native, _modp_numba

    compiled, calls = _modp_numba.compiled, []

    def cached(cache=False):  # numba's own cache (beside the module) is loaded, never compiled again (~13 s)
        calls.append(cache)
        return compiled(cache=True)

    monkeypatch.setattr(_modp_numba, "compiled", cached)
    monkeypatch.setattr(_modp_native, "_folders", lambda: [str(tmp_path)])  # no object code of ours there
    monkeypatch.setattr(_modp_native, "_object", lambda ll, machine, cfunc: (None, "its code still calls numba_x"))
    for run in ("first", "later"):
        monkeypatch.setattr(_modp_native, "_state", {})  # a new process
        _kernels_agree(beam_chain(20), Modification((10, 11)), 60, [1, 40], (3, 70))
        assert _modp_native.how() == "numba's own cache (its code still calls numba_x)", run
    # the first asked numba's cache, then for the IR (a compilation, since numba's cache keeps none); the
    # later one read the refusal and went to numba's cache at once
    assert calls == [True, False, True]
    ll, machine = _modp_native._target()
    assert _modp_native._read(_modp_native._key(ll, machine), "refused") == ("", b"its code still calls numba_x")
    monkeypatch.setattr(_modp_native, "_state", {})
    assert not _modp_native.cached()  # auto counts a build: the fall-back loads numba (~0.9 s a process)


def test_numba_kernel_object_refuses_runtime_calls():
    # the object code is written only if nothing in it calls numba's runtime or Python: a C function that
    # can raise (integer division, numba's default error model) keeps its error path and is refused; one
    # that cannot is stripped of it, and runs from its object code
    import ctypes

    numba = pytest.importorskip("numba")
    from antires_sym.engines import _modp_native

    sig = numba.int64(numba.int64, numba.int64)

    def div(a, b):
        return a // b

    ll, machine = _modp_native._target()
    raising = numba.cfunc(sig)(div)
    built, why = _modp_native._object(ll, machine, raising)
    assert built is None and ("numba_" in why or "Py" in why), why
    built, why = _modp_native._object(ll, machine, numba.cfunc(sig, error_model="numpy")(div))
    assert why is None
    _, fn = _modp_native._engine(ll, machine, *built, ctypes.CFUNCTYPE(ctypes.c_int64, ctypes.c_int64, ctypes.c_int64))
    assert (fn(-7, 2), fn(7, 2)) == (-4, 3)


def test_numba_kernel_object_tried_without_numba():
    # before it is written, the object runs a small system in a new process without numba, == NumPy: the
    # kernel's passes; an entry point that calls a symbol nobody defines (llvmlite leaves it at address 0:
    # the child crashes) and one that computes nothing (its results differ) fail
    pytest.importorskip("numba")
    from antires_sym.engines import _modp_native

    _modp_native._kernel()
    ll, machine = _modp_native._target()
    assert _modp_native._tried(*_modp_native._read(_modp_native._key(ll, machine))) is None
    args = ", ".join([f"ptr %a{i}" for i in range(18)] + [f"i64 %n{i}" for i in range(8)])
    for body, why in (("call void @no_such_symbol_xyz()\n  ret void", "exit"), ("ret void", "results differ")):
        ir = f"declare void @no_such_symbol_xyz()\ndefine void @entry({args}) {{\n  {body}\n}}\n"
        obj = _modp_native._machine_tm(ll, machine).emit_object(ll.parse_assembly(ir))
        got = _modp_native._tried("entry", obj)
        assert got is not None and "failed its trial without numba" in got and (why in got or "Error" in got), got


def test_kernel_names(monkeypatch):
    import sys

    from antires_sym.errors import MissingDependencyError

    assert multimodular.kernel("numpy") == "numpy"
    with pytest.raises(InputError, match="unknown kernel 'C'"):
        multimodular.kernel("C")
    monkeypatch.setitem(sys.modules, "numba", None)  # numba absent: asking for it names the extra
    with pytest.raises(MissingDependencyError, match=r"antires_sym\[fast\]"):
        multimodular.kernel("numba")
    with pytest.raises(MissingDependencyError, match=r"antires_sym\[fast\]"):
        multimodular.build_kernel()


# -- the engine choice: a cost model (the estimates only; nothing is timed) ------------------------------------

def test_engine_estimates_grow_with_the_work():
    from antires_sym.methods.modification import engine_estimates

    tip, every = [], []
    for n_el in (150, 200, 400, 800):  # N > 200 (up to 200 DOF the receptance engines build every row at once)
        s, mod = beam_chain(n_el), Modification((n_el // 2, n_el // 2 + 1))
        tip.append(engine_estimates(s, mod, 60, dofs=[s.N - 1]))
        every.append(engine_estimates(s, mod, 60))
    for e in ("dense", "banded", "multimodular"):
        assert all(a[e] < b[e] for a, b in zip(tip, tip[1:])), e          # monotone in N
        assert all(a[e] < b[e] for a, b in zip(every, every[1:])), e
        assert all(t[e] < a[e] for t, a in zip(tip, every)), e            # all N rows cost more than one
    # more DOF asked for costs more, one at a time
    s, mod = beam_chain(400), Modification((200, 201))
    est = [engine_estimates(s, mod, 60, dofs=list(range(1, k + 1)))["multimodular"] for k in (1, 10, 100, 800)]
    assert est == sorted(est) and len(set(est)) == 4
    assert engine_estimates(s, mod, 60, dofs=list(range(1, 801))) == engine_estimates(s, mod, 60)  # None: all N


def test_memory_estimates_grow_with_the_work():
    from antires_sym.methods.modification import engine_megabytes

    tip, every = [], []
    for n_el in (150, 200, 400, 800):
        s, mod = beam_chain(n_el), Modification((n_el // 2, n_el // 2 + 1))
        tip.append(engine_megabytes(s, mod, 60, dofs=[s.N - 1]))
        every.append(engine_megabytes(s, mod, 60))
    for e in ("dense", "banded", "multimodular"):
        assert all(a[e] < b[e] for a, b in zip(tip, tip[1:])), e          # monotone in N
        assert all(a[e] < b[e] for a, b in zip(every, every[1:])), e
        assert all(t[e] < a[e] for t, a in zip(tip, every)), e            # the numerators of every DOF are held
    # the memory grows with the DOF asked for, one engine and one count at a time
    s, mod = beam_chain(400), Modification((200, 201))
    for e in ("dense", "banded", "multimodular"):
        mb = [engine_megabytes(s, mod, 60, dofs=list(range(1, k + 1)))[e] for k in (1, 10, 100, 800)]
        assert mb == sorted(mb) and len(set(mb)) == 4, (e, mb)
    # every DOF of the multimodular engine: the coefficients' copies dominate, (r + 1) N values of H bits
    est = multimodular.estimate(s, mod, 60)
    assert est.dofs == 800 and est.megabytes > multimodular_cost._RESULT_COPIES * 5 * 801 * est.bound_bits / 8e6


def test_auto_never_takes_an_engine_over_the_memory_limit():
    from antires_sym.methods.modification import engine_estimates, engine_megabytes

    s, mod = beam_chain(400), Modification((200, 201))
    sec, mb = engine_estimates(s, mod, 60), engine_megabytes(s, mod, 60)
    fastest = min(sec, key=sec.get)
    assert choose_engine(s, 60, modification=mod) == fastest
    for limit in sorted(mb.values()):  # each limit leaves out the engines above it
        with work.limits(max_megabytes=limit * 1.0001):
            fits = {e: t for e, t in sec.items() if mb[e] <= limit * 1.0001}
            assert choose_engine(s, 60, modification=mod) == min(fits, key=fits.get)
    low = min(mb.values()) * 0.5
    with work.limits(max_megabytes=low):  # none fits: every engine, its estimate and the limit named
        with pytest.raises(WorkLimitError) as e:
            choose_engine(s, 60, modification=mod)
    text = str(e.value)
    assert f"memory limit of {low:g} MB" in text and "800 (every DOF)" in text
    for engine, m in mb.items():
        assert f"{engine} about {m:.0f} MB" in text
    # an engine asked for by name and over the limit refuses before any work, naming itself and the limit
    need = multimodular.estimate(s, mod, 60).megabytes
    with work.limits(max_megabytes=need / 2), pytest.raises(WorkLimitError, match=r"multimodular .* MB .*limit of"):
        mod.response(s, 60, engine="multimodular")


def test_an_engine_by_name_is_checked_at_any_size(heli):
    # below 120 DOF the solver does not estimate its solve, so --engine dense/banded ran under any limit
    # (the multimodular engine alone refused); the cost model's estimate is now checked before any work
    from antires_sym.methods.modification import _engine_costs

    mod = Modification((12, 19))
    costs = _engine_costs(heli, mod, 60, [31], every=True)
    assert set(costs) == {"dense", "banded", "multimodular"}
    assert set(_engine_costs(heli, mod, 60, [31])) == {"dense"}  # what auto considers below 120 DOF
    for engine in ("dense", "banded", "multimodular"):
        seconds, megabytes = costs[engine]
        with work.limits(max_megabytes=megabytes / 2), pytest.raises(WorkLimitError, match=rf"{engine} .*limit of"):
            mod.response(heli, 60, engine=engine, dofs=[31])
        if engine != "multimodular":
            with work.limits(max_seconds=seconds / 2), pytest.raises(WorkLimitError, match=r"limit of .* s \(--max-se"):
                mod.response(heli, 60, engine=engine, dofs=[31])
            with work.limits(max_megabytes=megabytes * 2):
                assert mod.response(heli, 60, engine=engine, dofs=[31]).engine == engine


def test_verbose_lists_every_engine_below_the_banded_size():
    # --verbose listed only dense on the helicopter even when --engine banded ran; now every engine that
    # can run, why the one that runs was taken, and a refusal of the one asked for over the limit
    import os
    import re
    import subprocess
    import sys

    cmd = [sys.executable, "-m", "antires_sym", "alpha", "--elements", "12", "19", "--dof", "31", "--verbose"]
    p = subprocess.run(cmd, capture_output=True, text=True, env=dict(os.environ), check=False)
    line = next(x for x in p.stderr.splitlines() if "engine estimates" in x)
    mb = {e: float(v) for e, v in re.findall(r"(dense|banded|multimodular) [0-9.e+-]+ \w+ ([0-9.]+) MB", line)}
    assert set(mb) == {"dense", "banded", "multimodular"}, line
    assert "running dense (auto takes dense below 120 DOF)" in line, line
    q = subprocess.run(cmd + ["--engine", "banded", "--max-megabytes", f"{mb['banded'] / 2:g}"], capture_output=True,
                       text=True, env=dict(os.environ), check=False)
    assert q.returncode == 2, q.stderr
    assert "banded is over the memory limit" in q.stderr and "banded exact Method 1" in q.stderr, q.stderr


def test_batches_combined_one_at_a_time_equal_one_batch(monkeypatch):
    # the residues of each batch of primes are combined when it is done and the batches merged at the end
    # (bounded memory); forcing the smallest batches (16 primes: an odd number of batches) changes nothing
    s, mod = beam_chain(110), Modification((55, 56))
    one = multimodular.delta_and_numerators(s, mod, 60, list(range(1, s.N + 1)))
    assert one[4].batches == 1
    monkeypatch.setattr(multimodular_cost, "_MEGABYTES_PER_BATCH", 1e-6)
    many = multimodular.delta_and_numerators(s, mod, 60, list(range(1, s.N + 1)))
    assert many[4].batches > 2 and many[4].batches % 2 == 1, many[4].batches
    assert many[:4] == one[:4]


def test_choose_engine_takes_the_cheapest(monkeypatch):
    import antires_sym.methods.modification as modification

    s, mod = beam_chain(400), Modification((200, 201))
    for dofs in ([799], None):
        est = modification.engine_estimates(s, mod, 60, dofs)
        assert choose_engine(s, 60, modification=mod, dofs=dofs) == min(est, key=est.get)
    # the choice follows the estimates, whatever they are: make each engine the cheapest in turn
    for cheapest in ("dense", "banded", "multimodular"):
        fake = {"dense": 3.0, "banded": 2.0, "multimodular": 1.0}
        fake[cheapest] = 0.5
        costs = {e: (t, 1.0) for e, t in fake.items()}  # (seconds, megabytes): every engine within the limit
        monkeypatch.setattr(modification, "_engine_costs", lambda *a, costs=costs, **k: costs)
        assert choose_engine(s, 60, modification=mod, dofs=None) == cheapest
        small = beam_chain(65)  # N = 130 >= BANDED_MIN_N: every engine is a candidate, and each runs in a moment
        assert Modification((32, 33)).response(small, 60, dofs=[129]).engine == cheapest
    monkeypatch.undo()
    # damped, or below BANDED_MIN_N: dense only (the others cannot run, or cost more than a few ms)
    assert modification.engine_estimates(helicopter(damping=True), Modification((12, 19)), 60).keys() == {"dense"}
    assert modification.engine_estimates(helicopter(), Modification((12, 19)), 60).keys() == {"dense"}
    assert choose_engine(helicopter(), 60, modification=Modification((12, 19)), dofs=[31]) == "dense"


def test_cli_verbose_prints_every_estimate_and_the_choice(tmp_path):
    import json
    import os
    import re
    import subprocess
    import sys

    n = 70  # N = 140 >= BANDED_MIN_N: every engine is a candidate
    nodes = ", ".join(f"[{2 * i - 1}, {2 * i}]" for i in range(1, n + 1))
    f = tmp_path / "chain.toml"
    f.write_text(f'name = "chain"\n[[chain]]\nnodes = [[0, 0], {nodes}]\nfirst_element = 1\n'
                 f'EI1 = {[1.5e6] * n}\nEI2 = 0\nL = 4\nm0 = 1\n[[load]]\ndof = {2 * n - 1}\nvalue = 1\n')
    cmd = [sys.executable, "-m", "antires_sym", "alpha", "--model", str(f), "--elements", "35", "36",
           "--dof", str(2 * n - 1), "--verbose", "--json"]
    p = subprocess.run(cmd, capture_output=True, text=True, env=dict(os.environ), check=False)
    assert p.returncode in (0, 1), p.stderr
    line = next(x for x in p.stderr.splitlines() if "engine estimates" in x)
    shown = dict(re.findall(r"(dense|banded|multimodular) ([0-9.e+-]+ \w+)", line))
    assert set(shown) == {"dense", "banded", "multimodular"}, line
    running = re.search(r"running (\w+) \(the least estimate\)", line).group(1)
    assert running == json.loads(p.stdout)["engine"]
    # the memory estimates are printed too; an engine over --max-megabytes is named and not chosen
    mb = {e: float(v) for e, v in re.findall(r"(dense|banded|multimodular) [0-9.e+-]+ \w+ ([0-9.]+) MB", line)}
    assert set(mb) == {"dense", "banded", "multimodular"} and "over the memory limit" not in line, line
    small = sorted(mb, key=mb.get)
    assert mb[small[0]] < mb[small[1]], mb
    limit = f"{(mb[small[0]] + mb[small[1]]) / 2:g}"  # only the engine of least memory fits
    q = subprocess.run(cmd + ["--max-megabytes", limit], capture_output=True, text=True, env=dict(os.environ),
                       check=False)
    line2 = next(x for x in q.stderr.splitlines() if "engine estimates" in x)
    over = ", ".join(e for e in mb if e != small[0])
    assert line2.endswith(f"over the memory limit of {limit} MB, not chosen: {over}"), line2
    assert json.loads(q.stdout)["engine"] == small[0], line2
    # none fits: one line naming every engine's estimate and the limit, exit 2 (a JSON error object)
    low = f"{min(mb.values()) / 2:g}"  # the model file itself is far smaller
    q = subprocess.run(cmd + ["--max-megabytes", low], capture_output=True, text=True, env=dict(os.environ),
                       check=False)
    assert q.returncode == 2, q.stderr
    err = json.loads(q.stdout)["error"]["message"]
    assert f"memory limit of {low} MB" in err and all(f"{e} about" in err for e in mb), err

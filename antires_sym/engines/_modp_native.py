"""The numba kernel's machine code, kept on disk and run without importing numba (the ``fast`` extra).

:mod:`~antires_sym.engines._modp_numba` is the per-prime elimination written for numba.  numba's own
cache (``cache=True``) loads its machine code only through a dispatcher, and a dispatcher needs numba's
whole target context first: measured on this machine, ``import numba`` 0.37 s CPU, the context's
``refresh()`` 0.5 s more (it imports every implementation module, and ``numba.np.arraymath`` imports
``scipy.linalg`` to check for BLAS), then 0.03 s to load the code: 0.9 s a process, more than the kernel
and the rest of the engine together at N = 4000 (``benchmarks/README.md``, section 8).  This module keeps
the machine code itself instead, built once per installation and machine:

1. **build** (the first run, about 15 s): numba compiles the kernel as a C function
   (:func:`~antires_sym.engines._modp_numba.compiled`, ``numba.cfunc``); its LLVM IR (``inspect_llvm``,
   numba's public API) has every function but the C entry point made internal and goes through three
   LLVM passes (interprocedural constant propagation, CFG simplification, dead globals): the internal
   functions' status code is then the constant "no error" (the kernel cannot raise: no allocation,
   numpy's error model, no bounds checks), so the entry point's error path, the only code that calls
   numba's runtime and the Python C API, is gone.  The module must then declare no function but
   LLVM intrinsics (:data:`_INTRINSICS`), or no object is written; llvmlite's target machine for this
   CPU (the one numba uses for its JIT: host CPU and features, opt 3) emits the object code, which is
   run once in a new process without numba on a small system, ``==`` NumPy (:func:`_tried`: llvmlite
   leaves an unresolved symbol at address 0), and written with a SHA-256 of itself under a name that is
   a hash of everything it depends on (:func:`_key`);
2. **load** (every later process, about 0.07 s): llvmlite alone (``import llvmlite.binding``, an MCJIT
   engine, the object file, its entry point's address, libc's ``memset`` for the zeroing loops), and the
   function is called through ``ctypes`` (which releases the GIL during the call).

Only llvmlite's public binding API and numba's public ``cfunc`` API are used; numba is not patched.  The
arithmetic is the kernel's, unchanged: the same IR, without fast-math flags, so every result is the
same as numba's own JIT of it and ``==`` the NumPy reference's (the tests check both routes).  Where the
build cannot make a safe object (another numba or LLVM that leaves a runtime call in, an llvmlite
without the new pass manager), that is written down for the key, and every process runs numba's own
compilation of the same C function from numba's cache, as before this module (``how()`` says which).

The cache is the folder named by ``NUMBA_CACHE_DIR`` if that is set, else the ``__pycache__`` beside
this module if it can be written (as numba's own cache), else ``$XDG_CACHE_HOME/antires_sym`` (default
``~/.cache/antires_sym``).
"""

import ctypes
import hashlib
import os
import re
import threading

__all__ = ["eliminate", "loaded", "cached", "how", "LANES"]

LANES = 64
"""Primes eliminated together (one chunk): the window then fits in the L1 cache (see :mod:`._modp_numba`)."""

_MAGIC = b"antires_sym modp kernel object 1\n"
_INTRINSICS = re.compile(r"llvm\.(masked\.(gather|scatter|load|store)|[su](add|sub|mul)\.with\.overflow|[su](max|min)|"
                         r"abs|fabs|assume|lifetime|mem(set|cpy|move)|vector\.reduce|expect|ctpop|ctlz|cttz)(\.|$)")
"""The declarations the object may keep: LLVM intrinsics that lower to instructions, or to libc's memset,
memcpy and memmove (registered by :func:`_engine`)."""

_N_POINTERS, _N_SIZES = 18, 8
_state = {}
_lock = threading.Lock()                           # one build or load per process, whichever thread asks first


def loaded():
    """True once this process has the kernel's machine code (its fixed cost is paid)."""
    return "fn" in _state


def cached():
    """True when this process has the kernel or its object code is on disk for this machine (no build needed).

    False where the object code was refused (numba's own cache is then loaded, about 0.9 s a process).

    It imports llvmlite (about 0.06 s CPU) for the machine's description, which the kernel needs anyway.
    """
    if loaded():
        return True
    ll, machine = _target()
    return _read(_key(ll, machine)) is not None


def how():
    """How this process runs the kernel: "cached object", "built object", "numba's own cache (why)", or None."""
    return _state.get("how")


def _source():
    """A hash of the kernel's code (its source, or its bytecode in a sourceless installation) and constants."""
    import importlib.util

    from . import modp

    h = hashlib.sha256()
    with open(importlib.util.find_spec(f"{__package__}._modp_numba").origin, "rb") as f:
        h.update(f.read())
    h.update(f"LANES={LANES} SUMMANDS={modp._SUMMANDS}".encode())
    return h


def _target():
    """llvmlite, initialised, and this machine's (triple, CPU name, features), as numba's JIT sees them."""
    import llvmlite.binding as ll

    ll.initialize_native_target()
    ll.initialize_native_asmprinter()
    try:
        features = ll.get_host_cpu_features().flatten()
    except RuntimeError:
        features = ""
    return ll, (ll.get_process_triple(), ll.get_host_cpu_name(), features)


def _key(ll, machine):
    """A hash of what the object depends on: the kernel's source and constants, llvmlite, numba, the CPU."""
    import importlib.util

    import llvmlite

    h = _source()
    spec = importlib.util.find_spec("numba")
    stamp = os.stat(spec.origin).st_mtime_ns if spec is not None and spec.origin else 0
    h.update(repr((llvmlite.__version__, stamp, *machine)).encode())
    return h.hexdigest()[:32]


def _folders():
    """Where the object may be: $NUMBA_CACHE_DIR/antires_sym, else __pycache__ beside this module, else the user's."""
    if os.environ.get("NUMBA_CACHE_DIR"):
        return [os.path.join(os.environ["NUMBA_CACHE_DIR"], "antires_sym")]
    user = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return [os.path.join(os.path.dirname(os.path.abspath(__file__)), "__pycache__"), os.path.join(user, "antires_sym")]


def _file(key, kind="kernel"):
    return f"_modp_numba.{key}.{kind}"


def _read(key, kind="kernel"):
    """(entry point's name, object code) from the first folder that has a sound file for ``key``, or None.

    ``kind="refused"``: ("", why) where the object code could not be made for ``key``.
    """
    for d in _folders():
        try:
            with open(os.path.join(d, _file(key, kind)), "rb") as f:
                data = f.read()
        except OSError:
            continue
        head = len(_MAGIC)
        if not data.startswith(_MAGIC) or hashlib.sha256(data[head + 32:]).digest() != data[head:head + 32]:
            continue                               # truncated or altered: built again
        name, _, obj = data[head + 32:].partition(b"\n")
        return name.decode(), obj
    return None


def _write(key, name, obj, kind="kernel"):
    """The object written atomically (a temporary file renamed) to the first folder that can be written."""
    import tempfile

    body = name.encode() + b"\n" + obj
    data = _MAGIC + hashlib.sha256(body).digest() + body
    for d in _folders():
        tmp = None
        try:
            os.makedirs(d, exist_ok=True)
            fd, tmp = tempfile.mkstemp(dir=d, prefix=".kernel-")
            with os.fdopen(fd, "wb") as f:
                f.write(data)
            os.chmod(tmp, 0o644)                   # readable by every user of the installation, as numba's
            os.replace(tmp, os.path.join(d, _file(key, kind)))
            return True
        except OSError:
            if tmp is not None and os.path.exists(tmp):
                os.unlink(tmp)                     # nothing half-written is left behind
            continue
    return False


def _machine_tm(ll, machine):
    triple, cpu, features = machine
    arch = ll.Target.from_triple(triple).name
    reloc = "static" if arch.startswith("x86") else "pic" if arch.startswith("ppc") else "default"
    return ll.Target.from_triple(triple).create_target_machine(cpu=cpu, features=features, opt=3, reloc=reloc,
                                                               codemodel="jitdefault", jit=True)


def _engine(ll, machine, name, obj, proto=None):
    """The entry point of the object code ``obj`` in a new MCJIT engine: (engine, ctypes function).

    ``proto``: its ctypes prototype (default the kernel's, :data:`~._modp_numba.SIGNATURE`).
    """
    for sym, fn in (("memset", ctypes.memset), ("memmove", ctypes.memmove), ("memcpy", ctypes.memmove)):
        if ll.address_of_symbol(sym) is None:
            ll.add_symbol(sym, ctypes.cast(fn, ctypes.c_void_p).value)
    empty = ll.parse_assembly("")
    empty.triple = machine[0]
    engine = ll.create_mcjit_compiler(empty, _machine_tm(ll, machine))
    engine.add_object_file(ll.ObjectFileRef.from_data(obj))
    engine.finalize_object()
    address = engine.get_function_address(name)
    if not address:
        raise LookupError(f"the kernel's object code has no entry point {name!r}")
    return engine, (proto or _prototype())(address)


def _prototype():
    """The kernel's ctypes prototype: :data:`~._modp_numba.SIGNATURE` with untyped pointers."""
    return ctypes.CFUNCTYPE(None, *[ctypes.c_void_p] * _N_POINTERS, *[ctypes.c_int64] * _N_SIZES)


def _object(ll, machine, cfunc):
    """The object code of numba's C function with its error path removed: ((name, object), None), or (None, why)."""
    name = cfunc.native_name
    try:
        module = ll.parse_assembly(cfunc.inspect_llvm())
        if name not in {f.name for f in module.functions if not f.is_declaration}:
            return None, "numba gave no IR of the entry point"
        for f in module.functions:
            if not f.is_declaration and f.name != name:
                f.linkage = "internal"
        tm = _machine_tm(ll, machine)
        pb = ll.create_pass_builder(tm, ll.create_pipeline_tuning_options(3))
        mpm = ll.create_new_module_pass_manager()
        mpm.add_ipsccp_pass()
        mpm.add_simplify_cfg_pass()
        mpm.add_global_dead_code_eliminate_pass()
        mpm.add_strip_dead_prototype_pass()
        mpm.run(module, pb)
        outside = sorted(f.name for f in module.functions if f.is_declaration and not _INTRINSICS.match(f.name))
        if outside:
            return None, f"its code still calls {', '.join(outside[:3])}"
        module.verify()
        return (name, tm.emit_object(module)), None
    except (AttributeError, RuntimeError) as exc:  # an llvmlite without these passes, or LLVM's error
        return None, f"llvmlite could not make its object code ({type(exc).__name__}: {exc})"


def _tried(name, obj):
    """None if the object code, in a new process without numba, runs a small system ``==`` NumPy; else why not.

    llvmlite's loader leaves a symbol it cannot resolve at address 0 (a crash when it is called), and the
    IR's check (:func:`_object`) cannot see the library calls that LLVM makes of intrinsics on some
    platforms: so the object is run where every later process will run it, once per build (about 1.5 s),
    before it is written.  Without an interpreter to start (an embedded Python) this is skipped.
    """
    import subprocess
    import sys
    import tempfile

    if not sys.executable:
        return None
    fd, path = tempfile.mkstemp(prefix="antires_kernel-")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(name.encode() + b"\n" + obj)
        root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
        env = dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, [root, os.environ.get("PYTHONPATH")])))
        try:
            p = subprocess.run([sys.executable, "-c", _TRIAL, path], capture_output=True, text=True, env=env,
                               timeout=300)
        except (OSError, subprocess.SubprocessError) as exc:
            return f"its object code could not be tried in a new process ({exc})"
        if p.returncode or p.stdout.strip() != "True":
            tail = (p.stderr.strip().splitlines() or [f"exit {p.returncode}" if p.returncode else "results differ"])
            return f"its object code failed its trial without numba ({tail[-1][:200]})"
        return None
    finally:
        os.unlink(path)


_TRIAL = """if True:
    import sys
    from antires_sym import Modification, work
    from antires_sym.engines import _modp_native as n, multimodular
    from antires_sym.models.chain import beam_chain
    name, _, obj = open(sys.argv[1], "rb").read().partition(b"\\n")
    n._state["engine"], n._state["fn"] = n._engine(*n._target(), name.decode(), obj)
    s = beam_chain(12)
    with work.reporting(None):
        a, b = (multimodular.delta_and_numerators(s, Modification((6, 7)), 60, [1, 23], kernel=k)
                for k in ("numba", "numpy"))
    print(a[0] == b[0] and a[1] == b[1] and "numba" not in sys.modules)
"""
"""The trial of :func:`_tried` (a child process): the object's kernel against the NumPy reference."""


def _kernel():
    """The ctypes function of the kernel, loaded (or built) once per process."""
    if "fn" in _state:
        return _state["fn"]
    with _lock:
        if "fn" not in _state:
            _load_or_build()
    return _state["fn"]


def _load_or_build():
    ll, machine = _target()
    key = _key(ll, machine)
    found = _read(key)
    if found is not None:
        try:
            _state["engine"], _state["fn"] = _engine(ll, machine, *found)
            _state["how"] = "cached object"
            return
        except (RuntimeError, LookupError):        # not loadable here after all: built again
            pass
    from . import _modp_numba

    refused = _read(key, "refused")
    cfunc = _modp_numba.compiled(cache=True)
    if refused is None:
        if cfunc.cache_hits:                       # loaded from numba's cache, which keeps no IR to inspect
            cfunc = _modp_numba.compiled()
        built, why = _object(ll, machine, cfunc)
        if built is not None:
            why = _tried(*built)
        if why is None:
            try:
                _state["engine"], _state["fn"] = _engine(ll, machine, *built)
            except (RuntimeError, LookupError) as exc:
                why = f"its object code did not load ({exc})"
            else:
                written = _write(key, *built)
                _state["how"] = "built object" + ("" if written else " (no cache folder could be written)")
                return
        _write(key, "", why.encode(), "refused")   # later processes load numba's own cache at once
        refused = ("", why.encode())
    # numba's own compilation of the same C function, from its cache (``cache=True``) after the first time
    _state["engine"], _state["fn"] = cfunc, _prototype()(cfunc.address)
    _state["how"] = f"numba's own cache ({refused[1].decode()})"


def eliminate(res, vid, bid, live, N, lo, up, nb, kmin, rows_out, P):
    """The compiled counterpart of the NumPy elimination: (ok, det, X) as it returns them.

    ``res`` are the values' residues (n_values, L), as
    :func:`antires_sym.engines.multimodular._residues` gives them.
    """
    import numpy as np

    fn = _kernel()
    L = P.shape[0]
    Lp = -(-L // LANES) * LANES                   # padded with copies of the last prime
    if Lp != L:
        P = np.concatenate([P, np.full(Lp - L, P[-1])])
        res = np.concatenate([res, np.repeat(res[:, -1:], Lp - L, axis=1)], axis=1)
    Wc = lo + up + 1
    T = Wc + nb
    keep = N - kmin
    nout = len(rows_out)
    rows_rel = np.asarray([q - kmin for q in rows_out], dtype=np.int64)
    widx = np.zeros(max(nout, 1), dtype=np.int64)  # the outputs of stored row i: widx[wptr[i]:wptr[i + 1]]
    widx[:nout] = np.argsort(rows_rel, kind="stable")
    wptr = np.zeros(keep + 1, dtype=np.int64)
    np.cumsum(np.bincount(rows_rel, minlength=keep), out=wptr[1:])
    X = np.zeros((max(nout, 1), nb, Lp))
    ok = np.ones(Lp, dtype=np.uint8)
    det = np.zeros(Lp)
    res = np.ascontiguousarray(res, dtype=np.float64)
    arrays = (res, np.ascontiguousarray(vid, dtype=np.int64), np.ascontiguousarray(bid, dtype=np.int64),
              np.ascontiguousarray(live, dtype=np.int64), wptr, widx, np.ascontiguousarray(P, dtype=np.float64), X,
              ok, det, np.zeros((lo + 1, T, LANES)), np.empty((max(keep, 1), T, LANES), dtype=np.int32),
              np.zeros(max(keep, 1), dtype=np.uint8), np.empty((max(keep, 1), LANES)), np.zeros((Wc, nb, LANES)),
              np.empty((res.shape[0], LANES)), np.empty((10, LANES)), np.empty((nb, LANES)))
    assert len(arrays) == _N_POINTERS and all(a.flags.c_contiguous for a in arrays)
    fn(*(a.ctypes.data for a in arrays), res.shape[0], Lp, N, lo, up, nb, kmin, nout)
    ok = ok.astype(bool)
    X = X[:nout]
    if Lp != L:
        return ok[:L].copy(), det[:L].copy(), np.ascontiguousarray(X[:, :, :L])
    return ok, det, X

"""`import antires_sym` stays cheap: the heavy and optional libraries are imported where they are used.

SciPy costs ~0.3 s, matplotlib ~0.3 s, NumPy ~0.1 s of start-up; SymPy (~0.45 s)
is the one the engine cannot do without, and the goal is `import antires_sym` <= 1.2 x
`import sympy` (measured by benchmarks/bench_speed.py).
Each check runs in a fresh interpreter, so what other tests imported does not count.

If this fails after your change: move the import into the function that uses
it (``import numpy as np`` as its first line), or, for a subpackage that needs
NumPy everywhere, leave it out of ``antires_sym/__init__.py`` (users import it
by name, ``from antires_sym.multi import ...``).
"""

import json
import os
import pathlib
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

#: Never imported by `import antires_sym` (nor by building the CLI's parser).
HEAVY = ("numpy", "scipy", "matplotlib", "dask", "distributed", "pyuff", "pyNastran", "control", "slycot")


def _loaded(code):
    """The top-level packages of HEAVY that ``code`` leaves in sys.modules, in a fresh interpreter."""
    probe = (f"{code}\nimport json, sys\n"
             f"print(json.dumps(sorted({{m.split('.')[0] for m in sys.modules}} & set({HEAVY!r}))))")
    env = dict(os.environ, PYTHONPATH=ROOT + os.pathsep + os.environ.get("PYTHONPATH", ""))
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, env=env, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


@pytest.mark.parametrize("code", ["import antires_sym",
                                  "from antires_sym.cli import build_parser; build_parser()"])
def test_import_loads_no_heavy_library(code):
    assert _loaded(code) == [], f"{code!r} imported {_loaded(code)}: import them lazily (see this module's docstring)"


def test_probe_sees_a_heavy_import():
    # the check itself can fail: a module that does import NumPy is reported
    assert _loaded("import antires_sym.engines.sparse") == ["numpy", "scipy"]


def test_file_readers_load_on_first_use():
    probe = ("import sys, antires_sym\n"
             "before = 'antires_sym.io' in sys.modules\n"
             "from antires_sym import load_structure\n"
             "print(before, load_structure.__module__, 'antires_sym.io' in sys.modules, "
             "antires_sym.io.load_frf.__name__)")
    env = dict(os.environ, PYTHONPATH=ROOT + os.pathsep + os.environ.get("PYTHONPATH", ""))
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, env=env, check=True)
    assert out.stdout.split() == ["False", "antires_sym.io", "True", "load_frf"]


def _imported_modules(path, package):
    """Every module the file at ``path`` (in ``package``) imports, at any depth of its AST, resolved to a full name."""
    import ast

    tree = ast.parse(open(path, encoding="utf-8").read(), path)
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            yield from (a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[:len(package.split(".")) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            yield mod
            yield from (f"{mod}.{a.name}" for a in node.names)  # `from .. import methods`


def test_engines_do_not_import_the_methods():
    # imports go one way: the methods (antires_sym.methods: Method 1, 2, 3) use the engines, never the reverse;
    # lazy imports inside functions count too (ast.walk sees them)
    folder = os.path.join(ROOT, "antires_sym", "engines")
    found = {}
    for name in sorted(os.listdir(folder)):
        if name.endswith(".py"):
            bad = sorted({m for m in _imported_modules(os.path.join(folder, name), "antires_sym.engines")
                          if m == "antires_sym.methods" or m.startswith("antires_sym.methods.")})
            if bad:
                found[name] = bad
    assert found == {}, f"engines import methods: {found}"


def test_import_walk_sees_a_relative_import(tmp_path):
    # the check can fail: a lazy relative import of the methods, two levels up, is resolved and reported
    f = tmp_path / "x.py"
    f.write_text("def g():\n    from ..methods.modification import alpha\n    from .. import methods\n")
    mods = set(_imported_modules(str(f), "antires_sym.engines"))
    assert {"antires_sym.methods.modification", "antires_sym.methods"} <= mods


def test_the_flat_layouts_module_names_still_resolve():
    # rounds 1 and 2 had these modules at the top level; the re-layout moved them into engines/, methods/ and
    # hosts/, and ``from antires_sym import <old name>`` gives the moved module itself (no copy, no shim module)
    import importlib

    import antires_sym

    for old, package in antires_sym._MOVED.items():
        moved = importlib.import_module(f"antires_sym.{package}.{old}")
        assert getattr(antires_sym, old) is moved
        assert not (pathlib.Path(antires_sym.__file__).parent / f"{old}.py").exists()
    with pytest.raises(AttributeError, match="no_such_module"):
        antires_sym.no_such_module  # noqa: B018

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

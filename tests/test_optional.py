"""Missing optional libraries: the error names the smallest extra and the exact pip command.

Each optional library is made to fail at import (``sys.modules[name] = None``
makes ``import name`` raise ImportError with ``exc.name == name``, as a
missing package does) and the function of the package that needs it is called.
"""

import re
import sys
from pathlib import Path

import pytest

try:
    import tomllib
except ImportError:  # Python 3.10
    import tomli as tomllib

from antires_sym import _optional
from antires_sym._optional import EXTRAS, install_hint, require
from antires_sym.errors import AntiresError, MissingDependencyError

ROOT = Path(__file__).resolve().parents[1]
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())
OPTIONAL = PYPROJECT["project"]["optional-dependencies"]


def _hide(monkeypatch, *names):
    for name in names:
        for mod in [m for m in sys.modules if m == name or m.startswith(name + ".")]:
            monkeypatch.delitem(sys.modules, mod)
        monkeypatch.setitem(sys.modules, name, None)


@pytest.mark.parametrize("module, extra", [("pyuff", "uff"), ("pyNastran.op4.op4", "nastran"),
                                           ("distributed", "dask"), ("dask", "dask"), ("control", "control"),
                                           ("slycot", "control"), ("pandas", "frames"), ("IPython", "notebooks")])
def test_a_missing_library_names_its_smallest_extra(monkeypatch, module, extra):
    _hide(monkeypatch, module.split(".")[0])
    with pytest.raises(MissingDependencyError) as err:
        require(module, "formats")  # a caller's old extra name: the table wins
    message = str(err.value)
    assert isinstance(err.value, AntiresError)
    assert f'pip install "antires_sym[{extra}]"' in message and "formats" not in message
    assert repr(module.split(".")[0]) in message
    if extra == "nastran":
        assert message.endswith('&& pip install --no-deps "pyNastran>=1.4"')


def test_every_extra_named_exists_and_is_the_smallest():
    for top, extra in EXTRAS.items():
        assert extra in OPTIONAL, f"{top}: extra {extra!r} is not in pyproject.toml"
        # the smallest: no other extra that is a proper subset of this one also brings the library
        assert all(not r.startswith("antires_sym[") for r in OPTIONAL[extra]), extra
    for extra in ("uff", "nastran", "dask", "control", "notebooks", "frames", "fast", "all", "test"):
        assert extra in OPTIONAL
    named = {re.split(r"[<>=\[; ]", r)[0].lower() for r in OPTIONAL["uff"] + OPTIONAL["dask"]
             + OPTIONAL["control"] + OPTIONAL["frames"] + OPTIONAL["notebooks"] + OPTIONAL["fast"]}
    for top, extra in EXTRAS.items():
        if extra != "nastran":
            assert top.lower() in named, f"{top} is in no extra"


def test_the_test_extra_holds_every_optional_library_but_jupyterlab():
    test = OPTIONAL["test"]
    nested = set(re.match(r"antires_sym\[(.*)\]", test[0]).group(1).split(","))
    assert nested == {"uff", "nastran", "dask", "control", "frames", "fast"}
    tools = {re.split(r"[<>=\[; ]", r)[0].lower() for r in test[1:]}
    assert {"pytest", "pytest-xdist", "hypothesis", "nbmake", "nbclient", "ipykernel", "jsonschema",
            "pandas"} <= tools
    assert any(r.startswith("tqdm>=") for r in PYPROJECT["project"]["dependencies"])


def test_missing_uff_reader_through_the_package(monkeypatch, tmp_path):
    _hide(monkeypatch, "pyuff")
    from antires_sym.io.uff import from_uff

    path = tmp_path / "x.uff"
    path.write_text("    -1\n    58\n    -1\n")
    with pytest.raises(MissingDependencyError, match=re.escape('pip install "antires_sym[uff]"')):
        from_uff(str(path))


def test_a_failing_import_inside_a_present_library(monkeypatch):
    # pyNastran installed with --no-deps but without the nastran extra: its own import of cpylog fails
    fake = type(sys)("fake_nastran_like")
    monkeypatch.setitem(sys.modules, "cpylog", None)

    def broken(name, *a, **k):
        if name == "pyNastran":
            import cpylog  # noqa: F401  (raises ImportError, name 'cpylog')
        return fake

    monkeypatch.setattr(_optional.importlib, "import_module", broken)
    with pytest.raises(MissingDependencyError, match=r"'pyNastran' needs the optional package 'cpylog'.*"
                       r'antires_sym\[nastran\]'):
        require("pyNastran")
    # an unrelated internal failure is not dressed up as a missing extra
    monkeypatch.setitem(sys.modules, "some_internal_thing", None)

    def broken2(name, *a, **k):
        import some_internal_thing  # noqa: F401
    monkeypatch.setattr(_optional.importlib, "import_module", broken2)
    with pytest.raises(ImportError) as err:
        require("pyuff")
    assert not isinstance(err.value, MissingDependencyError)


def test_install_hint_of_an_unknown_module():
    assert install_hint("foo.bar") == "pip install foo"
    assert install_hint("foo", "dask") == 'pip install "antires_sym[dask]"'

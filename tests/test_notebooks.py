"""The notebooks run from top to bottom without error, and are committed without outputs.

Each notebook ends with assert cells on the numbers it shows, so executing it
is its test.  Executed with nbclient on the ``python3`` kernel (ipykernel, from
the ``test`` extra); the kernel imports this checkout of antires_sym.
"""

import os
import re
from pathlib import Path

import pytest

nbformat = pytest.importorskip("nbformat")
nbclient = pytest.importorskip("nbclient")

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb"))


def test_the_notebooks_exist():
    assert [p.name for p in NOTEBOOKS] == ["01_polynomial_structure.ipynb", "02_reproducing_the_paper.ipynb",
                                           "03_design_your_own.ipynb", "04_several_parameters.ipynb",
                                           "05_your_own_structure.ipynb", "06_modal_hosts.ipynb",
                                           "07_natural_frequencies.ipynb"]


# a cell draws when its last line shows a figure: ``....figure``, ``figs["..."]``, ``x.plot(...)``, ``plots.f(...)``
DRAWS = re.compile(r"(\.figure\s*$|^(figs|norot)\[|\.plot\(|^plots\.)")


def _draws(cell):
    lines = [ln for ln in cell.source.splitlines() if ln.strip() and not ln.startswith((" ", "#"))]
    return bool(lines) and bool(DRAWS.search(lines[-1].strip()))


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_no_matplotlib_magic(path):
    """Figures show themselves (antires_sym.display): no notebook needs ``%matplotlib`` or pyplot."""
    nb = nbformat.read(path, as_version=4)
    code = "\n".join(c.source for c in nb.cells if c.cell_type == "code")
    assert "%matplotlib" not in code and "pyplot" not in code


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_committed_without_outputs(path):
    nb = nbformat.read(path, as_version=4)
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert code and all(not c.outputs and c.execution_count is None for c in code)
    assert "assert " in code[-1].source  # ends with checks on what it shows


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_notebook_executes(path, monkeypatch):
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join([str(ROOT)] + [p for p in [os.environ.get("PYTHONPATH")] if p]))
    monkeypatch.delenv("MPLBACKEND", raising=False)  # the kernel's default: figures must show without help
    nb = nbformat.read(path, as_version=4)
    client = nbclient.NotebookClient(nb, timeout=300, kernel_name="python3",
                                     resources={"metadata": {"path": str(path.parent)}})
    client.execute()  # raises CellExecutionError, with the cell and its traceback, on any error
    errors = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs if o.output_type == "error"]
    assert errors == []
    drawing = [c for c in nb.cells if c.cell_type == "code" and _draws(c)]
    assert drawing, "every notebook draws"
    for c in drawing:  # every cell that draws carries its picture
        assert any("image/png" in o.get("data", {}) for o in c.outputs), c.source
    if path.name.startswith("05"):  # the user's own SI structure: results as HTML tables, and no US unit names
        html = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs if "text/html" in o.get("data", {})]
        assert len(html) >= 5
        text = " ".join(str(o.get("data", {}).get("text/plain", "")) + str(o.get("data", {}).get("text/html", ""))
                        + str(o.get("text", "")) for c in nb.cells if c.cell_type == "code" for o in c.outputs)
        assert not re.search(r"\b(lb|slug)\b", text)

"""The test environment is pinned, and CI runs what the README says.

``constraints/ci.txt`` pins every package the README's test command and the
extras install (``constraints/update.sh`` regenerates it); ``.ci/run`` runs
that command (line 2 of the Quick start block) and ``.ci/extras``.
"""

import re
from pathlib import Path

try:
    import tomllib
except ImportError:  # Python 3.10
    import tomli as tomllib

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())


def _canonical(name):
    return re.sub(r"[-_.]+", "-", name).lower()


def _pins():
    pins = {}
    for line in (ROOT / "constraints" / "ci.txt").read_text().splitlines():
        if not line.strip() or line.startswith("#"):
            continue
        m = re.fullmatch(r"([A-Za-z0-9][A-Za-z0-9._-]*)==([0-9][A-Za-z0-9.+!-]*)", line.strip())
        assert m, f"constraints/ci.txt: {line!r} is not a name==version pin"
        pins[_canonical(m.group(1))] = m.group(2)
    return pins


def _blocks():
    quick = README.split("## Quick start", 1)[1].split("\n## ", 1)[0]
    return [b.split("```", 1)[0].strip().splitlines() for b in quick.split("```bash")[1:]]


def test_every_requirement_is_pinned():
    pins = _pins()
    project = PYPROJECT["project"]
    reqs = list(project["dependencies"])
    for items in project["optional-dependencies"].values():
        reqs += [r for r in items if not r.startswith("antires_sym[")]
    for r in reqs:
        if "python_version < '3.11'" in r:
            continue  # pinned only where it is installed (constraints/update.sh runs on 3.11)
        name = _canonical(re.split(r"[<>=!~\[; ]", r, maxsplit=1)[0])
        assert name in pins, f"{r} is not pinned in constraints/ci.txt (run constraints/update.sh)"
    for tool in ("hypothesis", "pytest", "pytest-xdist", "numpy", "pynastran", "pandas", "tqdm", "jsonschema"):
        assert tool in pins
    assert int(pins["numpy"].split(".")[0]) >= 2
    assert "antires-sym" not in pins


def test_the_readme_test_command_uses_the_pins_and_ci_runs_it():
    first, newest = _blocks()[:2]
    assert len(first) == 2 and first[0].endswith("antires paper")
    line = first[1]
    assert line.count("-c constraints/ci.txt") == 2 and '".[test]"' in line and "python -m pytest" in line
    assert "--no-deps" in line and "pyNastran" in line
    # the second command: the newest releases, no pins
    assert len(newest) == 1 and "--upgrade" in newest[0] and "constraints" not in newest[0]
    assert '".[test]"' in newest[0] and "python -m pytest" in newest[0]
    ci = (ROOT / ".ci" / "run").read_text()
    assert "sed -n 2p" in ci and "bash .ci/extras" in ci and '"$status" -eq 5' in ci
    assert (ROOT / ".ci" / "extras").exists() and (ROOT / "constraints" / "update.sh").exists()


def test_every_extra_is_checked_by_ci():
    extras = (ROOT / ".ci" / "extras").read_text()
    listed = re.search(r"\|\| extras=\(([^)]*)\)", extras).group(1).split()
    assert set(listed) == set(PYPROJECT["project"]["optional-dependencies"]) - {"test", "formats"}


def test_the_readme_names_the_extra_of_each_feature():
    table = README.split("| feature | extra | command |", 1)[1].split("\n\n", 1)[0]
    for extra in ("uff", "nastran", "dask", "control", "notebooks", "frames", "all"):
        assert f"| `{extra}` | `pip install \"antires_sym[{extra}]\"" in table

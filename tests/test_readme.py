"""The README's Quick start is what CI runs, and its commands name real entry points."""

from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def quick_start():
    text = (ROOT / "README.md").read_text()
    block = text.split("## Quick start", 1)[1].split("```bash", 1)[1].split("```", 1)[0]
    return [line for line in block.strip().splitlines() if line.strip()]


def test_quick_start_is_two_commands():
    lines = quick_start()
    assert len(lines) == 2
    assert lines[0].endswith("antires paper")
    assert "pytest" in lines[1] and ".[test]" in lines[1]


def test_ci_runs_the_readme_test_command():
    ci = (ROOT / ".ci" / "run").read_text()
    assert "## Quick start" in ci and "sed -n 2p" in ci  # extracts line 2 of the block above


def test_console_script_is_declared():
    assert 'antires = "antires_sym.cli:main"' in (ROOT / "pyproject.toml").read_text()

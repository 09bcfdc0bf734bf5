"""The README's Quick start is what CI runs, its commands name real entry points, and every shell example
prints what the README says it prints.

The examples
------------
A shell example is a fenced block (```text or ```console) whose lines start with ``$ antires``. Each such
line is run (``antires_sym.cli.main``, in the repository root, so ``examples/...`` paths resolve) and its
standard output is compared with the lines below it, up to the next ``$`` line or the block's end:

- lines are compared after collapsing runs of blanks (column alignment, indentation and the blanks around
  a number may differ);
- a number is compared to the digits printed in the README: the command's number rounded (half even) to
  the README's last decimal place must equal it (the README may show fewer digits, never other digits);
- a line ``...`` stands for any lines (none included); a line ending in ``...`` matches a line that starts
  with what comes before;
- timings are normalised: a number followed by `` s`` or `` ms`` at the end of a line (elapsed time), and
  the repository's path is removed from the output (paths print as given, relative to it);
- the exit status must be 0; standard error (progress, notes) is not compared.

A block may be left out by an HTML comment on the line just before its fence,
``<!-- readme-test: skip (reason) -->``; such exceptions are few (:data:`MAX_SKIPS`) and give a reason.
"""

import contextlib
import io
import re
import shlex
from decimal import ROUND_HALF_EVEN, Decimal
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

MAX_SKIPS = 2
"""The README blocks that may be skipped (each with its reason in the README)."""

_FENCE = re.compile(r"(?:^<!--\s*readme-test:\s*(?P<directive>[^>]*?)\s*-->\n)?^```(?P<lang>\w*)\n(?P<body>.*?)^```",
                    re.M | re.S)
_NUMBER = re.compile(r"(?<![\w.])([-+]?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?)(?![\w])")
_TIME = re.compile(r"(?<![\w.])\d+(?:\.\d+)? m?s$")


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


# -- the shell examples ------------------------------------------------------------------------

def blocks(text):
    """[(line number of the fence, directive or None, body)] of the fenced blocks with ``$ antires`` lines."""
    out = []
    for m in _FENCE.finditer(text):
        body = m.group("body")
        if m.group("lang") in ("text", "console", "") and any(ln.startswith("$ antires") for ln in body.splitlines()):
            out.append((text.count("\n", 0, m.start("lang")) + 1, m.group("directive"), body))
    return out


def examples(text):
    """[(line number, argv, expected lines)] of the blocks not skipped, and the skipped [(line, reason)]."""
    runs, skipped = [], []
    for line, directive, body in blocks(text):
        if directive is not None:
            m = re.fullmatch(r"skip\s*\((.+)\)", directive)
            assert m, f"README.md:{line}: unknown readme-test directive {directive!r} (expected 'skip (reason)')"
            skipped.append((line, m.group(1)))
            continue
        current = None
        for i, text_line in enumerate(body.splitlines(), start=line + 1):
            if text_line.startswith("$ "):
                words = shlex.split(text_line[2:])
                assert words[0] == "antires", f"README.md:{i}: a shell example runs antires, got {words[0]!r}"
                current = (i, words[1:], [])
                runs.append(current)
            else:
                assert current is not None, f"README.md:{i}: output before the first $ line"
                current[2].append(text_line)
    return runs, skipped


def _tokens(line):
    """[text, number, text, number, ..., text] with blanks collapsed in the texts."""
    parts = _NUMBER.split(line)
    return [" ".join(p.split()) if k % 2 == 0 else p for k, p in enumerate(parts)]


def _number_matches(printed, got):
    """``got`` (printed by the command) rounded to the last decimal place of ``printed`` (the README) is it."""
    if printed == got:
        return True
    pm, gm = printed.lower().split("e")[0].lstrip("+-"), got.lower().split("e")[0].lstrip("+-")
    if ("e" in printed.lower()) != ("e" in got.lower()) or len(gm) <= len(pm):
        return False  # another notation, or no more digits than the README's: only the same text matches
    try:
        return Decimal(got).quantize(Decimal(printed), rounding=ROUND_HALF_EVEN) == Decimal(printed)
    except ArithmeticError:
        return False


def line_matches(expected, actual):
    """One README line against one output line (the rules of the module docstring)."""
    expected, actual = _TIME.sub("<time>", expected.rstrip()), _TIME.sub("<time>", actual.rstrip())
    prefix = expected.endswith("...") and expected.strip() != "..."
    if prefix:
        expected = expected[:-3]
    te, ta = _tokens(expected), _tokens(actual)
    if prefix:
        if len(ta) < len(te):
            return False
        ta = ta[:len(te)]
        if not ta[-1].strip().startswith(te[-1].strip()):
            return False
        te, ta = te[:-1], ta[:-1]
    elif len(te) != len(ta):
        return False
    for k, (e, a) in enumerate(zip(te, ta)):
        if k % 2 == 0:
            if e.strip() != a.strip():  # blanks are collapsed; at the ends of a line they do not count
                return False
        elif not _number_matches(e, a):
            return False
    return True


def output_matches(expected, actual):
    """The README lines (with ``...`` lines standing for any lines) against the output lines."""
    expected = [e for e in expected if e.strip()]
    actual = [a for a in actual if a.strip()]
    memo = {}

    def match(i, j):
        if (i, j) not in memo:
            if i == len(expected):
                memo[i, j] = j == len(actual)
            elif expected[i].strip() == "...":
                memo[i, j] = match(i + 1, j) or (j < len(actual) and match(i, j + 1))
            else:
                memo[i, j] = j < len(actual) and line_matches(expected[i], actual[j]) and match(i + 1, j + 1)
        return memo[i, j]

    return match(0, 0)


def _first_difference(expected, actual):
    """The first README line that no output line matches, or what else differs."""
    actual = [a for a in actual if a.strip()]
    for e in expected:
        if e.strip() and e.strip() != "..." and not any(line_matches(e, a) for a in actual):
            return f"README: {e!r}\n  (no line printed matches it)"
    return ("every README line matches a line printed, but not in this order, or the output has more lines than "
            "the README shows (a '...' line elides lines)")


README = (ROOT / "README.md").read_text()
RUNS, SKIPPED = examples(README)


def test_the_readme_has_shell_examples_and_few_stated_exceptions():
    assert len(RUNS) >= 6
    assert len(SKIPPED) <= MAX_SKIPS and all(reason.strip() for _, reason in SKIPPED), SKIPPED


@pytest.mark.parametrize("line, argv, expected", RUNS, ids=[f"README.md:{r[0]}:{r[1][0]}" for r in RUNS])
def test_readme_shell_example(line, argv, expected, monkeypatch):
    from antires_sym.cli import main

    monkeypatch.chdir(ROOT)
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        status = main(argv)
    assert status == 0, f"README.md:{line}: exit {status}\n{err.getvalue()}"
    actual = out.getvalue().replace(f"{ROOT}/", "").splitlines()
    assert output_matches(expected, actual), (
        f"README.md:{line}: `antires {shlex.join(argv)}` prints otherwise; first difference:\n"
        f"{_first_difference(expected, actual)}\n--- printed:\n{out.getvalue()}")


# -- the comparison itself ---------------------------------------------------------------------

def test_numbers_are_compared_to_the_printed_digits():
    assert line_matches("  margin 1.64 % (59.0141 rad/s)", "margin   1.6412 % (59.01408 rad/s)")
    assert not line_matches("margin 1.64 %", "margin 1.65 %")
    assert not line_matches("margin 1.64 %", "margin 1.6 %")  # the command printed fewer digits
    assert not line_matches("alpha = -0.760252574311495", "alpha = -0.760252574311496")
    assert line_matches("x = 8.2e-5", "x = 8.19508323565e-5") and not line_matches("x = 8.2e-5", "x = 8.19e-4")
    assert not line_matches("x = 1e-5", "x = 0.00001")  # the same value written otherwise is a change of format
    assert not line_matches("EI1 of element 12", "EI1 of element 13") and not line_matches("DOF 4:3", "DOF 4:2")
    assert not line_matches("realizable", "non-realizable") and not line_matches("a b", "ab")


def test_elisions_and_timings():
    assert line_matches("sensitivity: dbeta/dw = -0.239457, ...", "sensitivity: dbeta/dw = -0.239457, dbeta/dk = 7")
    assert not line_matches("sensitivity: dbeta/dw = -0.24, ...", "sensitivity: dbeta/dw = -0.25, dbeta/dk = 7")
    assert line_matches("1 batch computed serially, 0 resumed, 2.4 s", "1 batch computed serially, 0 resumed, 31.0 s")
    assert not line_matches("1 batch computed, 2.4 s", "2 batches computed, 2.4 s")
    assert output_matches(["a", "...", "d"], ["a", "b", "c", "d"]) and output_matches(["a", "...", "b"], ["a", "b"])
    assert not output_matches(["a", "d"], ["a", "b", "d"])  # lines are elided only by '...'
    assert not output_matches(["a", "b"], ["a", "b", "c"]) and output_matches(["a", "..."], ["a", "b", "c"])


def test_blocks_directives_and_commands_are_read():
    text = ("x\n```text\n$ antires zeros --dof 3\nline 1\n...\n$ antires model\n```\n"
            "<!-- readme-test: skip (a user's own file) -->\n```text\n$ antires beta --model my.pch\n```\n"
            "```text\nantires alpha --elements E [E ...]\n```\n")
    runs, skipped = examples(text)
    assert runs == [(3, ["zeros", "--dof", "3"], ["line 1", "..."]), (6, ["model"], [])]
    assert skipped == [(9, "a user's own file")]
    with pytest.raises(AssertionError, match="unknown readme-test directive"):
        examples("<!-- readme-test: maybe -->\n```text\n$ antires model\n```\n")

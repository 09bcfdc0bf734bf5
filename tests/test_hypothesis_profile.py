"""The hypothesis profiles of ``tests/strategies.py``: the ``ci`` examples are the same in every run.

Hypothesis mines integer, float and string constants from the source of the
local modules already imported and draws them now and then; without
``strategies._no_local_constants`` a derandomized test's examples changed with
the set of modules other tests had imported first (a failure found
by the full suite under one worker order, not by the same test alone).
"""

import importlib
import sys

import pytest
import strategies
from hypothesis import Phase, given, settings
from hypothesis import strategies as st


def _draws():
    seen = []

    @settings(strategies.PROFILE, max_examples=300, database=None)
    @given(st.integers(-(10**9), 10**9))
    def collect(x):
        seen.append(x)

    collect()
    return seen


@pytest.mark.skipif(strategies.PROFILE_NAME != "ci", reason="the ci profile is the derandomized one")
def test_ci_examples_do_not_depend_on_the_modules_imported_before(tmp_path, monkeypatch):
    assert strategies.LOCAL_CONSTANTS_OFF, "this hypothesis has no local-constants pool to switch off; " \
        "update strategies._no_local_constants for its layout"
    before = _draws()
    # a new local module full of constants inside the drawn range (as another test's import would add)
    (tmp_path / "constants_galore.py").write_text(
        "VALUES = [" + ", ".join(str(7 * 10**8 + 12345 * i) for i in range(1, 400)) + "]\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    importlib.import_module("constants_galore")
    try:
        after = _draws()
    finally:
        sys.modules.pop("constants_galore", None)
    assert after == before
    assert not any(7 * 10**8 < x <= 7 * 10**8 + 12345 * 400 and (x - 7 * 10**8) % 12345 == 0 for x in after)


def test_ci_profile_is_bounded():
    ci = settings.get_profile("ci")
    assert ci.derandomize and ci.database is None
    assert ci.deadline is not None and ci.deadline.total_seconds() <= 60
    assert Phase.shrink not in ci.phases and Phase.explain not in ci.phases
    assert settings.default.derandomize == strategies.PROFILE.derandomize  # loaded as every test's default

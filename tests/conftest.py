"""Shared fixtures: the helicopter model, built once per session, and its receptance at w = 60."""

import pytest
import strategies  # noqa: F401  (loads the hypothesis profile before any test module builds its settings)

from antires_sym.impedance import Receptance
from antires_sym.models import helicopter


@pytest.fixture(scope="session")
def heli():
    return helicopter()


@pytest.fixture(scope="module")
def host(heli):
    """The helicopter's exact receptance at the paper's w = 60 (one per test module: its solve
    counter and column cache start fresh in each)."""
    return Receptance(heli, 60)


@pytest.fixture
def interrupt_search(monkeypatch):
    """``arm(n)``: Ctrl-C (KeyboardInterrupt) when a search evaluates its n-th batch, a fault injected into
    ``antires_sym.search.evaluate_batch``; ``arm`` returns ``disarm()``, which puts the real one back."""
    import antires_sym.search as search_mod

    def arm(n=3):
        real, calls = search_mod.evaluate_batch, []

        def interrupted(ctx, payload):
            calls.append(payload)
            if len(calls) == n:
                raise KeyboardInterrupt
            return real(ctx, payload)

        monkeypatch.setattr(search_mod, "evaluate_batch", interrupted)
        return lambda: monkeypatch.setattr(search_mod, "evaluate_batch", real)

    return arm

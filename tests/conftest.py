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

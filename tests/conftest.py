"""Shared fixtures: the helicopter model, built once per session."""

import pytest

from antires_sym.models import helicopter


@pytest.fixture(scope="session")
def heli():
    return helicopter()

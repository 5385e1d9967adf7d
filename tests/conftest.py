"""Shared fixtures and markers of the test suite (which uses the public surface only)."""

from __future__ import annotations

import pytest

import kirchtaylor as kt


def pytest_configure(config: pytest.Config) -> None:
    config.addinivalue_line("markers", "slow: takes over ~20 s (deselect with -m 'not slow')")


@pytest.fixture(scope="session")
def rod06() -> kt.Rod:
    """The paper's rod at omega = 0.6 omega0, alpha = 0.1: a large island around theta ~ 2.09."""
    return kt.Rod.paper(omega_ratio=0.6, alpha=0.1)


@pytest.fixture(scope="session")
def rod082() -> kt.Rod:
    """The paper's rod at omega = 0.82 omega0, just after the left island is born."""
    return kt.Rod.paper(omega_ratio=0.82, alpha=0.1)


@pytest.fixture(scope="session")
def rod_sea() -> kt.Rod:
    """omega = omega0 with alpha = 0.5: most of the map is one chaotic sea."""
    return kt.Rod.paper(omega_ratio=1.0, alpha=0.5)

"""Shared fixtures: the package under test, run outcomes reused across tests, and strict
settings for hypothesis and matplotlib."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import matplotlib
import pytest
from hypothesis import HealthCheck, settings
from hypothesis.configuration import set_hypothesis_home_dir

import guidebot

# Headless plots; set before anything imports pyplot.
matplotlib.use("Agg")

# Nothing of hypothesis's in the repository (no example database, no caches); no deadline
# (timing is for benchmarks, not tests).
set_hypothesis_home_dir(tempfile.mkdtemp(prefix="guidebot-hypothesis-"))
settings.register_profile(
    "guidebot",
    database=None,
    deadline=None,
    print_blob=True,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile("ci", parent=settings.get_profile("guidebot"), derandomize=True)
settings.load_profile("ci" if os.environ.get("CI") else "guidebot")

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def repo() -> Path:
    """The repository root."""
    return REPO


@pytest.fixture(scope="session")
def test5() -> guidebot.Scenario:
    """`table2-test5`: a fixed obstacle, a wall alongside and a person walking across."""
    return guidebot.Scenario.builtin("table2-test5")


@pytest.fixture(scope="session")
def test5_outcome(test5: guidebot.Scenario) -> guidebot.Outcome:
    """One run of `table2-test5` (treat as read-only: the arrays are)."""
    return guidebot.Simulation(test5).run()

"""Suites and generated worlds from Python: `generate` gives the scenarios `guidebot generate`
writes, `run_suite` a row per run judged on the true position, the same as single runs."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

import guidebot


def test_generate_makes_valid_worlds_that_repeat() -> None:
    worlds = guidebot.generate("doorway", count=3, seed=7)
    assert [w.name for w in worlds] == ["doorway-7", "doorway-8", "doorway-9"]
    assert all(isinstance(w, guidebot.Scenario) and w.seed == int(w.name.split("-")[1]) for w in worlds)
    again = guidebot.generate("doorway", count=1, seed=8)[0]
    assert again.source_text == worlds[1].source_text, "world 8 alone is the same world"
    assert "reference_length" in worlds[0].source_text and worlds[0].duration > 30.0
    assert guidebot.Scenario.from_toml(worlds[2].source_text).name == "doorway-9"
    dense = guidebot.generate("clutter", count=1, seed=2, density=0.2)[0]
    sparse = guidebot.generate("clutter", count=1, seed=2, density=0.02)[0]
    assert len(dense.obstacles) > len(sparse.obstacles)


def test_generate_refuses_what_it_cannot_make() -> None:
    with pytest.raises(ValueError, match="no world family `u_trap`; the families are: u-trap, doorway"):
        guidebot.generate("u_trap")
    with pytest.raises(ValueError, match="density: must be between 0 and 0.3"):
        guidebot.generate("clutter", density=0.5)
    with pytest.raises(ValueError, match="count must be 1 or more"):
        guidebot.generate("clutter", count=0)


def test_run_suite_gives_a_row_per_run_in_order() -> None:
    rows = guidebot.run_suite(["u-trap:2:0", "barn:7"], jobs=2)
    assert [r["name"] for r in rows] == ["u-trap-0", "u-trap-1", "barn-007"]
    assert [r["family"] for r in rows] == ["u-trap", "u-trap", "barn"]
    for r in rows:
        assert isinstance(r["success"], bool) and (r["failure"] is None) == r["success"]
        assert r["reference_length"] > 0 and set(r["time_in"]) == set(guidebot.BEHAVIORS)
    assert rows[0]["barn_score"] is None and rows[0]["barn_score_robot"] is None
    barn = rows[2]
    assert 0.0 <= barn["barn_score"] <= 0.5 and 0.0 <= barn["barn_score_robot"] <= 0.5
    assert (barn["barn_score"] > 0) == barn["success"]


def test_a_suites_row_is_the_run_of_its_world() -> None:
    [row] = guidebot.run_suite("doorway-3")
    world = guidebot.generate("doorway", count=1, seed=3)[0]
    m = guidebot.Simulation(world).run().metrics
    assert row["success"] == m.success and row["collisions"] == m.collisions
    assert math.isclose(row["final_error"], m.final_error, rel_tol=1e-6)
    assert math.isclose(row["path_length"], m.path_length, rel_tol=1e-6)


def test_run_suite_overrides_every_scenario(repo: Path) -> None:
    rows = guidebot.run_suite([repo / "scenarios", "crowd:1"], overrides={"duration": 1.0}, jobs=2)
    assert len(rows) == 11  # the folder's ten scenario files, then one crowd world
    assert rows[0]["family"] == "paper-sim" and rows[-1]["family"] == "crowd"
    assert all(r["time"] <= 1.0 + 1e-6 and r["failure"] == "timeout" for r in rows)
    same = guidebot.run_suite(["crowd:1"], overrides=["duration=1"])
    assert same == rows[-1:]


def test_run_suite_names_bad_sources() -> None:
    with pytest.raises(ValueError, match="no world family `dorway`"):
        guidebot.run_suite(["dorway:3"])
    with pytest.raises(ValueError, match="not a BARN world id"):
        guidebot.run_suite(["barn:300"])
    with pytest.raises(guidebot.ScenarioError, match="config.alpha"):
        guidebot.run_suite(["u-trap:1"], overrides={"config.alpha": -1.0})
    with pytest.raises(ValueError, match="jobs must be at least 1"):
        guidebot.run_suite(["u-trap:1"], jobs=0)

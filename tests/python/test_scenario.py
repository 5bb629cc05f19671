"""Scenarios from Python: the built-ins, files, TOML text and overrides, with the CLI's errors."""

from __future__ import annotations

import copy
import pickle
from pathlib import Path

import pytest

import guidebot

MINIMAL = """
name = "tiny"
duration = 5.0
[route]
goal = [1.0, 0.5]
"""


def test_names_are_the_scenario_files(repo: Path) -> None:
    files = sorted(p.stem for p in (repo / "scenarios").glob("*.toml"))
    assert sorted(guidebot.Scenario.names()) == files
    assert "table2-test5" in guidebot.Scenario.names()


def test_builtin_fields_are_readable(test5: guidebot.Scenario) -> None:
    s = test5
    assert s.name == "table2-test5" and s.origin == "builtin:table2-test5"
    assert s.description.startswith("Table 2, test 5")
    assert (s.duration, s.control_period, s.physics_substeps, s.seed) == (300.0, 0.01, 2, 1)
    assert s.start == (0.0, 0.0, 0.0)
    assert s.goal == (13.6, 8.3) and s.waypoints == [] and s.route == [(13.6, 8.3)]
    assert s.hall == {"min": [-2.0, -7.0], "max": [25.0, 15.0], "wall_thickness": 0.2}
    assert [o["kind"] for o in s.obstacles] == ["box", "wall"]
    assert s.obstacles[0]["centre"] == [7.48, 4.565]
    assert len(s.all_obstacles) == 4 + 2
    assert s.people[0]["speed"] == 0.8 and s.people[0]["mode"] == "back-and-forth"
    assert s.preset == "paper"
    assert isinstance(s.config, guidebot.Config) and s.config == guidebot.Config.paper_robot()
    assert s.body["mass"] == 20.0
    assert s.faults == {"skid": None, "crooked": None, "sensors": None, "encoders": None, "compass": None}
    assert s.lidar is None and s.dash is None and s.robots == []
    assert s.sensor_names == [f"ir{i}" for i in range(12)] + [f"us{i}" for i in range(4)]
    assert "[[people]]" in s.source_text and s.overrides == []


def test_from_file_and_from_toml_agree(tmp_path: Path) -> None:
    path = tmp_path / "tiny.toml"
    path.write_text(MINIMAL)
    a = guidebot.Scenario.from_file(path)
    b = guidebot.Scenario.from_toml(MINIMAL)
    c = guidebot.Scenario.load(str(path))
    assert a.origin == str(path) and b.origin == "<string>" and c.origin == str(path)
    for s in (a, b, c):
        assert s.name == "tiny" and s.goal == (1.0, 0.5) and s.duration == 5.0
    assert guidebot.Scenario.load("paper-sim").name == "paper-sim"


def test_irsim_display_keys_are_warnings(tmp_path: Path, test5: guidebot.Scenario) -> None:
    world = tmp_path / "drawn.yaml"
    world.write_text(
        "gui: {keyboard: {backend: 'pynput'}}\n"
        "world: {step_time: 0.02}\n"
        "robot:\n"
        "  - shape: {name: 'circle', radius: 0.2}\n"
        "    state: [1, 1, 0]\n"
        "    goal: [3, 1, 0]\n"
        "    behavior: {name: 'dash'}\n"
        "    color: 'royalblue'\n"
    )
    warnings = guidebot.Scenario.from_file(world).warnings
    assert [field for field, _ in warnings] == ["gui", "robot[0].color"]
    assert all(message.startswith("ignored (display only") for _, message in warnings)
    assert test5.warnings == []


def test_overrides_as_a_dict_or_cli_strings(test5: guidebot.Scenario) -> None:
    a = test5.with_overrides({"config.alpha": 0.6, "seed": 7, "faults.skid.friction": 0.3})
    b = test5.with_overrides(["config.alpha=0.6", "seed=7", "faults.skid.friction=0.3"])
    for s in (a, b):
        assert s.config.alpha == 0.6 and s.seed == 7
        assert s.faults["skid"]["friction"] == 0.3
        assert s.overrides == ["config.alpha=0.6", "seed=7", "faults.skid.friction=0.3"]
    assert test5.config.alpha == 0.3, "the original is unchanged"
    nested = test5.with_overrides({"config.heading_pid": {"kp": 4.0}, "route.goal": [12.0, 8.0]})
    assert nested.config.heading_pid["kp"] == 4.0 and nested.config.heading_pid["ki"] == 0.3
    assert nested.goal == (12.0, 8.0)
    import numpy as np

    assert test5.with_overrides({"config.alpha": np.float32(0.5), "seed": np.int64(3)}).seed == 3


def test_a_bad_field_raises_value_error_naming_it(test5: guidebot.Scenario) -> None:
    with pytest.raises(ValueError, match=r"config\.alpha") as info:
        test5.with_overrides({"config.alpha": 2.0})
    e = info.value
    assert isinstance(e, guidebot.ScenarioError)
    # The CLI's text: origin: field (set by `override`): problem.
    assert str(e) == "builtin:table2-test5: config.alpha (set by `config.alpha=2.0`): must be between 0 and 1"
    assert e.origin == "builtin:table2-test5"
    [p] = e.problems
    assert (p.field, p.message, p.set_by) == ("config.alpha", "must be between 0 and 1", "config.alpha=2.0")


def test_errors_point_at_line_and_column() -> None:
    text = (
        'name = "bad"\n[route]\ngoal = [1.0, 0.0]\n\n'
        '[[obstacles]]\nkind = "circle"\ncentre = [3, 3]\nradius = -1.0\n'
    )
    with pytest.raises(guidebot.ScenarioError) as info:
        guidebot.Scenario.from_toml(text, "bad.toml")
    [p] = info.value.problems
    assert p.field == "obstacles[0].radius" and (p.line, p.column) == (8, 1)
    assert str(info.value).startswith("bad.toml:8:1: obstacles[0].radius: ")


def test_every_problem_is_reported() -> None:
    text = "[route]\ngoal = [1.0, 0.0]\n[config]\nalpha = 3.0\ncruise_speed = -1.0\n"
    with pytest.raises(guidebot.ScenarioError) as info:
        guidebot.Scenario.from_toml(text, "two.toml")
    lines = str(info.value).splitlines()
    assert [p.field for p in info.value.problems] == ["config.alpha", "config.cruise_speed"]
    assert [p.line for p in info.value.problems] == [4, 5]
    assert len(lines) == 2 and all(line.startswith("two.toml:") for line in lines)


@pytest.mark.parametrize(
    ("text", "field"),
    [
        ("[route]\ngoal = [1.0, 0.0]\nspeed = 3\n", "route.speed"),
        ("[route]\ngoal = \"here\"\n", "route.goal"),
        ("[route]\ngoal = [1.0, 0.0]\n[config]\nalhpa = 0.5\n", "config.alhpa"),
        ("name = [\n", ""),
    ],
)
def test_unknown_mistyped_and_unparsable_fields(text: str, field: str) -> None:
    with pytest.raises(guidebot.ScenarioError) as info:
        guidebot.Scenario.from_toml(text, "f.toml")
    [problem] = info.value.problems
    assert problem.field == field
    prefix = f"f.toml:{problem.line}:{problem.column}: {field}: " if field else "f.toml:"
    assert str(info.value).startswith(prefix)


def test_missing_file_and_unknown_builtin(tmp_path: Path) -> None:
    with pytest.raises(guidebot.ScenarioError, match=r"no such file \(nor a built-in scenario"):
        guidebot.Scenario.from_file(tmp_path / "nope.toml")
    with pytest.raises(ValueError, match="no built-in scenario `nope`; the built-ins are: paper-sim"):
        guidebot.Scenario.builtin("nope")


def test_bad_override_arguments(test5: guidebot.Scenario) -> None:
    with pytest.raises(ValueError, match="is not key=value"):
        test5.with_overrides(["config.alpha"])
    with pytest.raises(TypeError, match="not one string"):
        test5.with_overrides("config.alpha=0.5")
    with pytest.raises(ValueError, match="cannot be a scenario value"):
        test5.with_overrides({"name": None})
    with pytest.raises(TypeError, match="cannot use a"):
        test5.with_overrides({"name": object()})
    with pytest.raises(ValueError, match="not a finite number"):
        test5.with_overrides({"config.alpha": float("nan")})


def test_scenarios_cannot_be_built_or_changed_directly(test5: guidebot.Scenario) -> None:
    with pytest.raises(TypeError):
        guidebot.Scenario()  # type: ignore[call-arg]
    with pytest.raises(AttributeError):
        test5.seed = 3  # type: ignore[misc]


def test_pickle_and_copy_keep_source_and_overrides(test5: guidebot.Scenario) -> None:
    s = test5.with_overrides({"config.alpha": 0.6})
    for t in (pickle.loads(pickle.dumps(s)), copy.deepcopy(s)):
        assert t.origin == s.origin and t.overrides == s.overrides and t.config == s.config

"""Runs from Python: built-ins reach their goals, trace columns have the documented shapes and
dtypes and agree with the metrics, runs are deterministic, and `run_many` matches single runs."""

from __future__ import annotations

import math
import pickle

import numpy as np
import pytest

import guidebot
from guidebot import COLUMNS, Trace


def test_every_builtin_reaches_its_goal_without_collisions() -> None:
    # `sysid-prbs` drives the wheels with an excitation for identification, not to a goal.
    names = [n for n in guidebot.Scenario.names() if n != "sysid-prbs"]
    metrics = guidebot.run_many(names, jobs=2)
    assert len(metrics) == len(names)
    for name, m in zip(names, metrics):
        s = guidebot.Scenario.builtin(name)
        assert m.reached, name
        assert m.collisions == 0, name
        assert m.waypoints_passed == len(s.waypoints), name
        assert m.final_error < 0.15, (name, m.final_error)
        assert m.time < s.duration, name


def test_outcome_holds_a_trace_and_metrics(test5_outcome: guidebot.Outcome) -> None:
    trace, metrics = test5_outcome
    assert isinstance(trace, Trace) and isinstance(metrics, guidebot.Metrics)
    assert trace.scenario == "table2-test5"
    assert metrics.reached and metrics.ticks == len(trace) > 1000


def test_columns_have_the_documented_shapes_and_dtypes(test5_outcome: guidebot.Outcome) -> None:
    trace = test5_outcome.trace
    ticks = len(trace)
    sizes = {"sensors": 16, "people": 1, "xy": 2, "lidar": 0}
    assert trace.sensor_names == tuple(f"ir{i}" for i in range(12)) + tuple(f"us{i}" for i in range(4))
    for name, (dtype, tail) in COLUMNS.items():
        array = getattr(trace, name)
        assert isinstance(array, np.ndarray), name
        assert array.dtype == dtype, name
        assert array.shape == (ticks, *(sizes[a] for a in tail)), name
        assert not array.flags.writeable, name
    assert trace.ranges.shape == (ticks, 16) and trace.people.shape == (ticks, 1, 2)
    assert {a.dtype for a in trace.to_dict().values()} == {np.dtype(np.float64), np.dtype(np.int64)}
    assert set(trace.to_dict()) == set(COLUMNS)


def test_columns_agree_with_the_metrics(test5: guidebot.Scenario, test5_outcome: guidebot.Outcome) -> None:
    trace, m = test5_outcome
    dt = test5.control_period
    assert np.array_equal(trace.time, np.arange(len(trace)) * np.float64(np.float32(dt)))
    assert trace.collisions.sum() == m.collisions
    assert int((trace.transition_from >= 0).sum()) == m.behavior_switches
    assert int(trace.event("waypoint").sum()) == m.waypoints_passed
    # The goal reached: the at-goal behavior from the tick the metrics give, to the end.
    at_goal = trace.behavior_names() == "at-goal"
    first = int(np.argmax(at_goal))
    assert at_goal[first:].all() and not at_goal[:first].any()
    assert m.time == pytest.approx(trace.time[first], abs=1.5 * dt)
    counts = np.bincount(trace.behavior, minlength=len(guidebot.BEHAVIORS))
    for name, seconds in m.time_in.items():
        assert seconds == pytest.approx(counts[guidebot.BEHAVIORS.index(name)] * np.float32(dt), rel=1e-9)
    # The trace's poses are each tick's start; the metrics include the last tick's motion.
    goal = np.array(test5.goal)
    assert math.hypot(trace.x[-1] - goal[0], trace.y[-1] - goal[1]) == pytest.approx(m.final_error, abs=1e-3)
    steps = np.hypot(np.diff(trace.x), np.diff(trace.y)).sum()
    assert steps <= m.path_length + 1e-3 and m.path_length - steps < 0.01
    assert math.hypot(trace.x[-1] - trace.x_est[-1], trace.y[-1] - trace.y_est[-1]) == pytest.approx(
        m.estimate_error, abs=1e-3
    )
    assert m.min_clearance > 0
    # No reading is NaN (or the infrared curve's +inf); true ranges are inf where nothing is.
    assert np.isnan(trace.ranges).any() and not np.isnan(trace.true_ranges).any()
    assert np.isfinite(trace.compass).all()
    # The calibration ticks hold the wheels at zero.
    calibrating = trace.event("calibrating")
    assert calibrating[:50].all() and not calibrating[50:].any()
    assert (trace.setpoint_left[:50] == 0).all() and (trace.setpoint_right[:50] == 0).all()


def test_metrics_to_dict_and_repr(test5_outcome: guidebot.Outcome) -> None:
    m = test5_outcome.metrics
    d = m.to_dict()
    assert d["reached"] is True and d["ticks"] == m.ticks and d["time_in"] == m.time_in
    assert d["believed_reached"] is m.believed_reached is True
    assert set(d["time_in"]) == set(guidebot.BEHAVIORS)
    assert repr(m).startswith("Metrics(success=True, reached=True, believed_reached=True, ")
    assert d["success"] is m.success is True and d["blocked"] is m.blocked is None
    assert d["waypoints_visited"] == m.waypoints_visited and d["longest_stop"] == m.longest_stop >= 0.0


def test_to_dict_has_every_metric_the_class_has(test5_outcome: guidebot.Outcome) -> None:
    # One schema: the dict's keys are the class's properties (whose stub `test_api` checks).
    properties = {n for n, v in vars(guidebot.Metrics).items() if type(v).__name__ == "getset_descriptor"}
    assert set(test5_outcome.metrics.to_dict()) == properties
    assert "min_clearance" in properties and "time_in" in properties


def test_success_is_judged_on_the_true_position() -> None:
    # The navigator believes its wheels are 4 cm; they are 5 cm: it stops 25% past the goal.
    floor = guidebot.Scenario.from_toml('[route]\ngoal = [3.0, 0.0]\n[robot]\nwheel_radius = 0.05\n')
    m = guidebot.Simulation(floor.with_overrides({"config.drive.wheel_radius": 0.04})).run().metrics
    assert m.believed_reached and not m.reached and not m.success and m.final_error > 0.5
    assert m.to_dict()["believed_reached"] is True and m.to_dict()["reached"] is False


def test_same_seed_gives_identical_arrays(test5: guidebot.Scenario) -> None:
    noisy = test5.with_overrides({"faults.sensors.ultrasonic_noise": 0.02, "faults.sensors.dropout": 0.05})
    a = guidebot.Simulation(noisy, seed=11).run().trace
    b = guidebot.Simulation(noisy, seed=11).run().trace
    c = guidebot.Simulation(noisy, seed=12).run().trace
    assert a.equals(b)
    for name in COLUMNS:
        assert np.array_equal(getattr(a, name), getattr(b, name), equal_nan=True), name
    assert not a.equals(c)
    assert not np.array_equal(a.ranges[:100], c.ranges[:100], equal_nan=True)


def test_seed_overrides_the_scenarios(test5: guidebot.Scenario) -> None:
    sim = guidebot.Simulation(test5, seed=42)
    assert sim.scenario.seed == 42 and test5.seed == 1
    assert guidebot.Simulation("paper-sim").scenario.seed == 1


def test_stepping_gives_the_same_run_as_run(test5: guidebot.Scenario, test5_outcome: guidebot.Outcome) -> None:
    sim = guidebot.Simulation(test5)
    commands = []
    while (command := sim.step()) is not None:
        commands.append(command)
    assert sim.is_done and sim.step() is None
    outcome = sim.finish()
    assert outcome.trace.equals(test5_outcome.trace)
    assert outcome.metrics == test5_outcome.metrics
    assert len(commands) == len(outcome.trace)
    assert np.array_equal([c.wheels.left for c in commands], outcome.trace.setpoint_left)
    assert [c.behavior for c in commands] == list(outcome.trace.behavior_names())


def test_a_partial_run_and_the_live_state(test5: guidebot.Scenario) -> None:
    sim = guidebot.Simulation(test5)
    assert sim.time == 0.0 and not sim.is_done
    assert sim.true_pose == guidebot.Pose(0.0, 0.0, 0.0)
    for _ in range(300):
        sim.step()
    assert sim.time == pytest.approx(3.0)
    assert sim.true_pose.x > 0.1
    assert sim.estimated_pose is not None and abs(sim.estimated_pose.x - sim.true_pose.x) < 0.05
    assert len(sim.people_positions) == 1 and sim.robot_poses == [sim.true_pose]
    assert sim.collisions == 0
    so_far = sim.trace()
    assert len(so_far) == 300 and so_far.x[-1] < sim.true_pose.x
    outcome = sim.finish()
    assert len(outcome.trace) == 300 and not outcome.metrics.reached
    assert outcome.trace.equals(so_far)
    with pytest.raises(RuntimeError, match="has finished"):
        sim.step()
    with pytest.raises(RuntimeError, match="has finished"):
        sim.run()
    with pytest.raises(RuntimeError, match="has finished"):
        _ = sim.time


def test_without_a_trace_the_metrics_are_the_same(test5: guidebot.Scenario, test5_outcome: guidebot.Outcome) -> None:
    outcome = guidebot.Simulation(test5, record=False).run()
    assert len(outcome.trace) == 0 and outcome.trace.ranges.shape == (0, 16)
    assert outcome.metrics == test5_outcome.metrics


def test_an_outside_controller_drives_with_observe_and_advance() -> None:
    sim = guidebot.Simulation("paper-sim")
    config = sim.scenario.config
    frame = sim.observe()
    assert isinstance(frame, guidebot.SensorFrame) and frame.encoders == (0, 0)
    for _ in range(100):
        assert sim.advance(config.realize(0.2, 0.0))
    assert sim.true_pose.x == pytest.approx(0.2 * 1.0, abs=0.05)
    assert sim.observe().encoders[0] > 0
    assert sim.advance((0.0, 0.0)) and sim.advance(guidebot.WheelSpeeds(0.0, 0.0))
    with pytest.raises(TypeError, match="wheel speeds"):
        sim.advance("fast")  # type: ignore[arg-type]


def test_the_duration_ends_a_run() -> None:
    s = guidebot.Scenario.builtin("table2-test1").with_overrides({"duration": 2.0})
    outcome = guidebot.Simulation(s).run()
    assert not outcome.metrics.reached and outcome.metrics.ticks == 200 == len(outcome.trace)
    sim = guidebot.Simulation(s)
    steps = 0
    while sim.advance((0.0, 0.0)):
        steps += 1
    assert steps == 200 and sim.is_done


def test_run_many_matches_single_runs_in_order(test5: guidebot.Scenario) -> None:
    noisy = test5.with_overrides({"faults.sensors.ultrasonic_noise": 0.02, "duration": 20.0})
    seeds = [3, 1, 2, 3]
    parallel = guidebot.run_many(seeds, noisy, jobs=2)
    single = [guidebot.Simulation(noisy, seed=s, record=False).run().metrics for s in seeds]
    assert parallel == single
    assert parallel[0] == parallel[3]
    mixed = guidebot.run_many([noisy, "paper-sim"], jobs=1)
    assert mixed[1] == guidebot.Simulation("paper-sim").run().metrics


def test_run_many_errors(test5: guidebot.Scenario) -> None:
    with pytest.raises(TypeError, match="a seed needs a scenario"):
        guidebot.run_many([1, 2])
    with pytest.raises(ValueError, match="jobs must be at least 1"):
        guidebot.run_many([test5], jobs=0)
    with pytest.raises(guidebot.ScenarioError, match="no built-in scenario"):
        guidebot.run_many(["nope"])
    with pytest.raises(TypeError, match="a scenario is"):
        guidebot.run_many([3.5])  # type: ignore[list-item]
    assert guidebot.run_many([]) == []


def test_to_pandas(test5_outcome: guidebot.Outcome) -> None:
    trace = test5_outcome.trace
    df = trace.to_pandas()
    assert len(df) == len(trace) and df.index.name == "time"
    assert np.array_equal(df.index.to_numpy(), trace.time)
    assert np.array_equal(df["x"].to_numpy(), trace.x)
    assert np.array_equal(df["range_ir3"].to_numpy(), trace.range_of("ir3"), equal_nan=True)
    assert np.array_equal(df["person0_y"].to_numpy(), trace.people[:, 0, 1])
    assert list(df["behavior"].astype(str)) == list(trace.behavior_names())
    assert df["transition_from"].isna().sum() == len(trace) - (trace.transition_from >= 0).sum()
    assert str(df["behavior"].dtype) == "category"


def test_trace_helpers_and_pickling(test5_outcome: guidebot.Outcome) -> None:
    trace = test5_outcome.trace
    assert pickle.loads(pickle.dumps(trace)).equals(trace)
    assert repr(trace).startswith(f"Trace({len(trace)} ticks, 16 sensors, 1 people")
    with pytest.raises(ValueError, match="no event 'nope'"):
        trace.event("nope")
    with pytest.raises(ValueError, match="no sensor 'ir99'"):
        trace.range_of("ir99")
    with pytest.raises(AttributeError, match="no column 'nope'"):
        _ = trace.nope
    with pytest.raises(ValueError, match="read-only"):
        trace.x[0] = 1.0
    columns = trace.to_dict()
    del columns["x"]
    with pytest.raises(ValueError, match="missing: x"):
        Trace(columns, sensor_names=trace.sensor_names, n_people=1)
    with pytest.raises(ValueError, match="has shape"):
        Trace({**trace.to_dict(), "x": trace.x[:-1]}, sensor_names=trace.sensor_names, n_people=1)


def test_scenario_sensor_names_are_the_traces(test5: guidebot.Scenario, test5_outcome: guidebot.Outcome) -> None:
    assert tuple(test5.sensor_names) == test5_outcome.trace.sensor_names


def test_a_lidar_a_dash_controller_and_more_robots() -> None:
    s = guidebot.Scenario.builtin("paper-sim").with_overrides(
        {"lidar.beams": 8, "dash.speed": 0.5, "dash.shuttle": False}
    )
    assert s.lidar["beams"] == 8 and s.dash["speed"] == 0.5
    sim = guidebot.Simulation(s)
    assert sim.estimated_pose is None, "no navigator: dash drives"
    outcome = sim.run()
    trace = outcome.trace
    assert trace.lidar_beams == 8 and trace.lidar.shape == (len(trace), 8)
    assert ((trace.lidar >= 0.0) & (trace.lidar <= 1.5)).all()
    assert "lidar7" in trace.to_pandas().columns
    crowd = guidebot.Scenario.builtin("table2-test1").with_overrides(
        {"robots": [{"goal": [1.0, 1.0], "start": {"x": 1.0, "y": -1.0}}]}
    )
    assert crowd.robots == [{"goal": [1.0, 1.0], "start": {"heading": 0.0, "x": 1.0, "y": -1.0}, "waypoints": []}]
    sim = guidebot.Simulation(crowd)
    sim.step()
    first, second = sim.robot_poses
    assert first == sim.true_pose and (second.x, second.y) == (1.0, -1.0)

"""The navigation core from Python, as a robot driver or a hardware-in-the-loop test calls it."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import guidebot
from guidebot import Navigator, SensorFrame

PAPER = guidebot.Config.paper_robot()
# The limits as the core holds them (float32): 0.7 is 0.699999988079071 there.
MAX_SPEED, STALL = (float(np.float32(PAPER.motors[k])) for k in ("max_speed", "stall_speed"))


@pytest.mark.parametrize("name", ["table2-test5", "table2-test4", "paper-sim"])
def test_tick_by_tick_gives_the_rust_runners_commands(name: str) -> None:
    """Feed the frames the Rust runner's navigator saw, as recorded in its trace, to a Python
    navigator built from the scenario: every command must match bit for bit, the start-up
    calibration ticks (wheels held at zero) included."""
    scenario = guidebot.Scenario.builtin(name)
    trace = guidebot.Simulation(scenario).run().trace
    nav = Navigator(scenario.config, start=scenario.start, route=scenario.route)
    dt = scenario.control_period
    n = len(trace)
    got = {k: np.empty(n) for k in ("left", "right", "x", "y", "heading", "dist", "herr")}
    behavior, events, target, transition = (np.empty(n, dtype=np.int64) for _ in range(4))
    for i in range(n):
        frame = SensorFrame(
            ranges=trace.ranges[i],
            compass=float(trace.compass[i]),
            encoders=(int(trace.encoder_left[i]), int(trace.encoder_right[i])),
        )
        c = nav.step(frame, dt)
        got["left"][i], got["right"][i] = c.wheels
        got["x"][i], got["y"][i], got["heading"][i] = c.pose
        got["dist"][i], got["herr"][i] = c.dist_to_goal, c.heading_error
        behavior[i] = guidebot.BEHAVIORS.index(c.behavior)
        events[i] = c.event_bits
        target[i] = c.target
        transition[i] = -1 if c.transition is None else guidebot.BEHAVIORS.index(c.transition[0])
        assert c.events == [e for e, bit in guidebot.EVENTS.items() if c.event_bits & bit]
    assert np.array_equal(got["left"], trace.setpoint_left)
    assert np.array_equal(got["right"], trace.setpoint_right)
    assert np.array_equal(got["x"], trace.x_est) and np.array_equal(got["y"], trace.y_est)
    assert np.array_equal(got["heading"], trace.heading_est)
    assert np.array_equal(got["dist"], trace.dist_to_goal)
    assert np.array_equal(got["herr"], trace.heading_error)
    assert np.array_equal(behavior, trace.behavior) and np.array_equal(events, trace.events)
    assert np.array_equal(target, trace.target) and np.array_equal(transition, trace.transition_from)
    calibration = scenario.config.compass_calibration_ticks
    assert (got["left"][:calibration] == 0).all() and (got["right"][:calibration] == 0).all()
    assert got["left"][calibration:].any(), "it drives after calibrating"
    assert nav.is_finished and nav.behavior == "at-goal"


def test_from_scenario_is_the_scenarios_navigator(test5: guidebot.Scenario) -> None:
    a = Navigator.from_scenario(test5)
    b = Navigator(test5.config, start=test5.start, route=test5.route)
    assert a.route == b.route == [(np.float32(13.6), np.float32(8.3))]
    assert a.config == test5.config and a.pose == guidebot.Pose(*test5.start)
    frame = SensorFrame(ranges=[1.0] * 16, compass=0.2, encoders=(0, 0))
    assert a.step(frame, 0.01) == b.step(frame, 0.01)


def test_defaults_free_space_and_command_fields() -> None:
    nav = Navigator(route=[(2.0, 0.0)])
    assert nav.config == PAPER and nav.pose == guidebot.Pose() and nav.target == 0
    frame = SensorFrame(encoders=(0, 0), compass=0.0)
    first = nav.step(frame, 0.01)
    assert first.events == ["calibrating"] and tuple(first.wheels) == (0.0, 0.0)
    for _ in range(60):
        command = nav.step(frame, 0.01)
    assert command.behavior == "go-to-goal" and command.transition is None
    assert command.wheels.left > 0 and command.wheels.left == command.wheels.right
    assert command.dist_to_goal == pytest.approx(2.0)
    assert command.target == 0 and command.measured == guidebot.WheelSpeeds(0.0, 0.0)
    v, omega = command.requested
    assert v > 0 and omega == pytest.approx(0.0, abs=1e-6)
    assert isinstance(command.heading_pid, guidebot.PidOutput)
    assert command.heading_pid.output == pytest.approx(
        command.heading_pid.proportional + command.heading_pid.integral + command.heading_pid.derivative
    )
    clone = copy.deepcopy(nav)
    assert clone.step(frame, 0.01) == nav.step(frame, 0.01)


def test_a_dict_config_and_a_start_pose() -> None:
    nav = Navigator({"compass_calibration_ticks": 0}, route=[(0.0, 3.0)], start=(1.0, 1.0, 0.5))
    assert nav.config.compass_calibration_ticks == 0
    assert nav.pose == guidebot.Pose(1.0, 1.0, 0.5)
    command = nav.step(SensorFrame(encoders=(0, 0)), 0.01)
    assert "calibrating" not in command.events
    nav.set_pose(guidebot.Pose(0.0, 0.0, 0.0))
    nav.set_route([(5.0, 0.0), (6.0, 0.0)])
    assert nav.route == [(5.0, 0.0), (6.0, 0.0)] and nav.target == 0


def test_waypoints_are_passed_then_the_goal_reached() -> None:
    nav = Navigator({"compass_calibration_ticks": 0}, route=[(0.1, 0.0), (0.04, 0.0)])
    command = nav.step(SensorFrame(), 0.01)
    assert "waypoint" in command.events and "at-goal" in command.events
    assert command.target == 1 and command.behavior == "at-goal" and nav.is_finished


def test_a_wall_ahead_is_turned_from() -> None:
    nav = Navigator({"compass_calibration_ticks": 0}, route=[(3.0, 0.0)])
    ranges = [math.nan] * 16
    for i in range(3, 9):
        ranges[i] = 0.5 + 0.01 * (8 - i)
    for _ in range(6):
        command = nav.step(SensorFrame(ranges=ranges), 0.01)
    # The wall is gone round, by a planned way (blended) or along it (follow-wall);
    # either way the robot turns in front of it instead of driving on.
    assert "at-obstacle" in command.events
    assert command.behavior in ("blended", "follow-wall-left", "follow-wall-right")
    left, right = command.wheels
    assert abs(right - left) > 0.5 and min(left, right) < 0.5 * max(left, right)
    assert nav.switches >= 1


def test_bad_input_raises() -> None:
    with pytest.raises(guidebot.ConfigError, match="^route: must hold at least one point$") as info:
        Navigator(route=[])
    assert info.value.field == "route"
    with pytest.raises(guidebot.ConfigError, match="at most 64 points"):
        Navigator(route=[(1.0, 0.0)] * 65)
    with pytest.raises(guidebot.ConfigError, match="^route: every point must be finite$"):
        Navigator(route=[(math.inf, 0.0)])
    with pytest.raises(guidebot.ConfigError, match="^start: pose must be finite$"):
        Navigator(route=[(1.0, 0.0)], start=(math.nan, 0.0, 0.0))
    with pytest.raises(guidebot.ConfigError, match="^cruise_speed: must be a positive number$") as info:
        Navigator(guidebot.Config(cruise_speed=0.0), route=[(1.0, 0.0)])
    assert info.value.field == "cruise_speed"
    with pytest.raises(TypeError, match="route"):
        Navigator()  # type: ignore[call-arg]
    with pytest.raises(TypeError, match="config must be"):
        Navigator(3, route=[(1.0, 0.0)])  # type: ignore[arg-type]
    with pytest.raises(TypeError, match="a pose is"):
        Navigator(route=[(1.0, 0.0)], start=(1.0, 2.0))  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="at most 24 ranges, not 25"):
        SensorFrame(ranges=[1.0] * 25)
    with pytest.raises(OverflowError):
        SensorFrame(encoders=(2**31, 0))
    nav = Navigator(route=[(1.0, 0.0)])
    with pytest.raises(TypeError):
        nav.step("frame", 0.01)  # type: ignore[arg-type]


def test_sensor_frame_fields() -> None:
    frame = SensorFrame(ranges=np.array([0.5, 1.5], dtype=np.float32), compass=0.25, encoders=(3, -4))
    assert len(frame.ranges) == guidebot.MAX_RANGE_SENSORS
    assert frame.ranges[:2] == [0.5, 1.5] and all(math.isnan(r) for r in frame.ranges[2:])
    assert frame.compass == 0.25 and frame.encoders == (3, -4)
    frame.ranges = [2.0]
    frame.compass = None
    frame.encoders = None
    assert frame.ranges[0] == 2.0 and math.isnan(frame.ranges[1])
    assert frame.compass is None and frame.encoders is None
    assert repr(frame) == "SensorFrame(ranges=[2.0], compass=None, encoders=None)"


def _allowed(w: float) -> bool:
    return w == 0.0 or STALL <= abs(w) <= MAX_SPEED


any_float = st.one_of(
    st.floats(-5.0, 5.0),
    st.sampled_from([math.nan, math.inf, -math.inf, 0.0, -0.0]),
    st.floats(allow_nan=True, allow_infinity=True),
)
frames = st.builds(
    SensorFrame,
    ranges=st.lists(any_float, max_size=guidebot.MAX_RANGE_SENSORS),
    compass=st.none() | any_float,
    encoders=st.none() | st.tuples(st.integers(-(2**31), 2**31 - 1), st.integers(-(2**31), 2**31 - 1)),
)
dts = st.one_of(st.just(0.01), any_float)


@given(
    calibration=st.sampled_from([0, 3, 50]),
    start=st.tuples(st.floats(-10, 10), st.floats(-10, 10), st.floats(-4, 4)),
    goal=st.tuples(st.floats(-10, 10), st.floats(-10, 10)),
    ticks=st.lists(st.tuples(frames, dts), min_size=1, max_size=40),
)
def test_arbitrary_frames_never_raise_and_stay_within_motor_limits(calibration, start, goal, ticks) -> None:
    nav = Navigator({"compass_calibration_ticks": calibration}, route=[goal], start=start)
    for frame, dt in ticks:
        command = nav.step(frame, dt)
        left, right = command.wheels
        assert _allowed(left) and _allowed(right), (left, right)
        assert all(math.isfinite(v) for v in command.pose), command.pose
        assert math.isfinite(command.dist_to_goal) and math.isfinite(command.heading_error)
        assert command.behavior in guidebot.BEHAVIORS


@given(ticks=st.lists(st.tuples(st.lists(st.one_of(st.floats(0.0, 2.0), st.just(math.nan)), min_size=16, max_size=16),
                                st.integers(-300, 300), st.integers(-300, 300)), min_size=1, max_size=80))
def test_plausible_frames_stay_within_motor_limits(ticks) -> None:
    """Encoders that move a little each tick and ranges that are mostly valid: the navigator
    switches behaviors, and every command is still one the motors can follow."""
    nav = Navigator({"compass_calibration_ticks": 0}, route=[(3.0, 1.0), (5.0, -2.0)])
    left_count = right_count = 0
    for ranges, dl, dr in ticks:
        left_count += dl
        right_count += dr
        command = nav.step(SensorFrame(ranges=ranges, compass=None, encoders=(left_count, right_count)), 0.01)
        assert _allowed(command.wheels.left) and _allowed(command.wheels.right)

"""`guidebot.plot`: the paper's figures draw what the trace and the scenario hold."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.collections import LineCollection

import guidebot
import guidebot.plot as gplot


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def test_pose_vs_time_draws_true_and_estimated_pose(test5_outcome: guidebot.Outcome, tmp_path: Path) -> None:
    trace = test5_outcome.trace
    fig = gplot.pose_vs_time(trace)
    axes = fig.axes
    assert [ax.get_ylabel() for ax in axes] == ["x [m]", "y [m]", "heading [rad]"]
    for ax, (true, est) in zip(axes, [("x", "x_est"), ("y", "y_est"), ("heading", "heading_est")]):
        lines = ax.get_lines()
        assert [line.get_label() for line in lines] == ["true", "estimate"]
        assert np.array_equal(lines[0].get_xdata(), trace.time)
        assert np.array_equal(lines[0].get_ydata(), getattr(trace, true))
        assert np.array_equal(lines[1].get_ydata(), getattr(trace, est))
    assert axes[-1].get_xlabel() == "time [s]" and axes[0].get_title() == "table2-test5"
    fig.savefig(tmp_path / "pose.png")
    assert (tmp_path / "pose.png").stat().st_size > 10_000


def test_path_over_the_world_is_coloured_by_behavior(
    test5: guidebot.Scenario, test5_outcome: guidebot.Outcome, tmp_path: Path
) -> None:
    trace = test5_outcome.trace
    ax = gplot.path(trace, test5)
    # The hall's four walls and the two obstacles.
    assert len(ax.patches) == len(test5.all_obstacles) == 6
    [path] = [c for c in ax.collections if isinstance(c, LineCollection)]
    segments = path.get_segments()
    assert len(segments) == len(trace) - 1
    assert np.allclose(segments[0][0], (trace.x[0], trace.y[0]))
    assert np.allclose(segments[-1][1], (trace.x[-1], trace.y[-1]))
    labels = {line.get_label() for line in ax.get_lines()}
    assert set(np.unique(trace.behavior_names())) <= labels
    assert {"start", "goal", "estimate", "people", "people's routes"} <= labels
    x0, x1 = ax.get_xlim()
    assert x0 <= -2.0 and x1 >= 25.0, "the whole hall is in view"
    ax.figure.savefig(tmp_path / "path.png")
    assert (tmp_path / "path.png").stat().st_size > 10_000


def test_world_alone_and_from_a_name() -> None:
    ax = gplot.world("table2-test4")
    s = guidebot.Scenario.builtin("table2-test4")
    assert len(ax.patches) == len(s.all_obstacles)
    waypoints = [line for line in ax.get_lines() if line.get_label() == "waypoints"]
    assert len(waypoints) == 1 and np.allclose(waypoints[0].get_xydata(), s.waypoints)


def test_plain_path_without_a_world(test5_outcome: guidebot.Outcome) -> None:
    ax = gplot.path(test5_outcome.trace, by_behavior=False, estimate=False, people=False)
    assert [line.get_label() for line in ax.get_lines()] == ["path"]
    assert not ax.patches


def test_every_behavior_has_a_colour() -> None:
    # A path through clutter escapes and may end blocked: each behavior the trace can hold
    # is drawn in its own colour.
    assert set(gplot.BEHAVIOR_COLORS) == set(guidebot.BEHAVIORS)
    assert len(set(gplot.BEHAVIOR_COLORS.values())) == len(gplot.BEHAVIOR_COLORS)


def test_sysid_fit_draws_measured_and_simulated_output() -> None:
    u = [4.0 if (k // 20) % 3 else -4.0 for k in range(1000)]
    y = [0.0] * len(u)
    for k in range(2, len(u)):
        y[k] = 0.84364 * y[k - 1] + 0.15636 * u[k - 2]
    result = guidebot.sysid(u, y, ts=0.01, poles=1, zeros=0, delay=2)
    ax = gplot.sysid_fit(y, result)
    measured, simulated = ax.get_lines()[:2]
    assert measured.get_label() == "measured" and simulated.get_label().startswith("simulated (fit")
    assert np.allclose(simulated.get_ydata(), result["simulated"])
    assert np.allclose(measured.get_xdata()[-1], (len(u) - 1) * 0.01)
    assert len(result["simulated"]) == len(u)
    assert ax.get_xlabel() == "time [s]"

"""The paper's figures with matplotlib (`pip install guidebot[plot]`).

- `pose_vs_time(trace)`: x, y and heading against time, true and estimated (the paper's
  figs. 21-22).
- `path(trace, scenario)`: the path driven over the world, coloured by behavior (figs. 23-30).
- `world(scenario)`: the hall, obstacles, people's routes, start, waypoints and goal.
- `sysid_fit(y, result)`: a wheel's measured speed against the identified model's simulated
  one (`guidebot.sysid`), the validation part marked.

Each function draws on the axes or figure it is given (or new ones) and returns them; nothing
is shown or saved.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any, Optional, Union

import numpy as np

try:
    import matplotlib.pyplot as plt
    from matplotlib import patches
    from matplotlib.collections import LineCollection
except ImportError as e:  # pragma: no cover - depends on the environment
    raise ImportError("guidebot.plot needs matplotlib: pip install 'guidebot[plot]'") from e

from guidebot._guidebot import BEHAVIORS, Scenario
from guidebot._trace import Trace

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["BEHAVIOR_COLORS", "path", "pose_vs_time", "sysid_fit", "world"]

#: The colour each behavior is drawn in.
BEHAVIOR_COLORS: dict[str, str] = {
    "go-to-goal": "tab:blue",
    "blended": "tab:cyan",
    "avoid-obstacles": "tab:orange",
    "follow-wall-left": "tab:green",
    "follow-wall-right": "tab:olive",
    "unsafe": "tab:red",
    "double-unsafe": "tab:purple",
    "escape": "tab:pink",
    "at-goal": "tab:gray",
    "blocked": "tab:brown",
}


def pose_vs_time(trace: Trace, *, fig: Optional[Figure] = None, estimate: bool = True) -> Figure:
    """x and y (m) and heading (rad) against time (s): the true pose, and the navigator's
    estimate dashed. Returns the figure (three axes sharing the time axis)."""
    if fig is None:
        fig = plt.figure(figsize=(8, 7))
    axes = fig.subplots(3, 1, sharex=True)
    t = trace.time
    rows = (("x", "x_est", "x [m]"), ("y", "y_est", "y [m]"), ("heading", "heading_est", "heading [rad]"))
    for ax, (true, est, label) in zip(axes, rows):
        ax.plot(t, getattr(trace, true), label="true", color="tab:blue")
        if estimate:
            ax.plot(t, getattr(trace, est), label="estimate", color="tab:orange", linestyle="--")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    axes[0].legend(loc="best")
    axes[-1].set_xlabel("time [s]")
    if trace.scenario:
        axes[0].set_title(trace.scenario)
    fig.tight_layout()
    return fig


def _obstacle_patch(o: dict[str, Any], **style: Any) -> patches.Patch:
    kind = o["kind"]
    if kind == "circle":
        return patches.Circle(o["centre"], o["radius"], **style)
    if kind == "polygon":
        return patches.Polygon(o["points"], closed=True, **style)
    if kind == "box":
        (cx, cy), (length, width), heading = o["centre"], o["size"], o.get("heading", 0.0)
    elif kind == "wall":
        (x0, y0), (x1, y1) = o["from"], o["to"]
        cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
        length, width = math.hypot(x1 - x0, y1 - y0), o.get("thickness", 0.1)
        heading = math.atan2(y1 - y0, x1 - x0)
    else:
        raise ValueError(f"unknown obstacle kind {kind!r}")
    c, s = math.cos(heading), math.sin(heading)
    corners = [(-length / 2, -width / 2), (length / 2, -width / 2), (length / 2, width / 2), (-length / 2, width / 2)]
    return patches.Polygon([(cx + c * u - s * v, cy + s * u + c * v) for u, v in corners], closed=True, **style)


def world(scenario: Union[Scenario, str], *, ax: Optional[Axes] = None) -> Axes:
    """The hall's walls and obstacles (grey), the people's routes (dotted), the start (a
    triangle), the waypoints (circles) and the goal (a star). Returns the axes."""
    if isinstance(scenario, str):
        scenario = Scenario.load(scenario)
    if ax is None:
        ax = plt.figure(figsize=(8, 7)).add_subplot()
    for o in scenario.all_obstacles:
        ax.add_patch(_obstacle_patch(o, facecolor="0.6", edgecolor="0.3", linewidth=0.5))
    for i, p in enumerate(scenario.people):
        xs, ys = zip(*p["path"])
        ax.plot(xs, ys, linestyle=":", color="tab:brown", label="people's routes" if i == 0 else None)
    x, y, heading = scenario.start
    ax.plot([x], [y], marker=(3, 0, math.degrees(heading) - 90), markersize=12, color="black",
            linestyle="none", label="start")
    if scenario.waypoints:
        wx, wy = zip(*scenario.waypoints)
        ax.plot(wx, wy, "o", color="black", fillstyle="none", markersize=9, label="waypoints")
    ax.plot([scenario.goal[0]], [scenario.goal[1]], "*", color="gold", markeredgecolor="black",
            markersize=16, label="goal")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.autoscale_view()
    return ax


def path(
    trace: Trace,
    scenario: Union[Scenario, str, None] = None,
    *,
    ax: Optional[Axes] = None,
    by_behavior: bool = True,
    estimate: bool = True,
    people: bool = True,
) -> Axes:
    """The path the robot drove, over the scenario's world if given: coloured by behavior
    (`BEHAVIOR_COLORS`), with the navigator's estimate dashed and the people's tracks thin.
    Returns the axes."""
    if ax is None:
        ax = plt.figure(figsize=(8, 7)).add_subplot()
    if scenario is not None:
        world(scenario, ax=ax)
    xy = np.column_stack([trace.x, trace.y])
    if by_behavior and len(trace) > 1:
        segments = np.stack([xy[:-1], xy[1:]], axis=1)
        codes = trace.behavior[1:]
        colors = [BEHAVIOR_COLORS[BEHAVIORS[c]] for c in codes]
        ax.add_collection(LineCollection(list(segments), colors=colors, linewidths=2))
        for code in np.unique(codes):
            name = BEHAVIORS[code]
            ax.plot([], [], color=BEHAVIOR_COLORS[name], linewidth=2, label=name)
    else:
        ax.plot(xy[:, 0], xy[:, 1], color="tab:blue", linewidth=2, label="path")
    if estimate:
        ax.plot(trace.x_est, trace.y_est, color="black", linestyle="--", linewidth=0.8, label="estimate")
    if people:
        for i in range(trace.n_people):
            ax.plot(trace.people[:, i, 0], trace.people[:, i, 1], color="tab:brown", linewidth=0.6,
                    alpha=0.6, label="people" if i == 0 else None)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.autoscale_view()
    ax.legend(loc="best", fontsize="small")
    if trace.scenario:
        ax.set_title(trace.scenario)
    return ax


def sysid_fit(y: Any, result: dict[str, Any], *, ax: Optional[Axes] = None) -> Axes:
    """The measured output `y` (rad/s) against the output `guidebot.sysid` simulated from its
    identified model, over time (s), with a line where the validation part begins and each
    part's fit % in the legend. Returns the axes."""
    if ax is None:
        _, ax = plt.subplots(figsize=(8, 4))
    measured = np.asarray(y, dtype=float)
    simulated = np.asarray(result["simulated"], dtype=float)
    t = np.arange(len(measured)) * result["ts"]
    split = result["estimation_samples"] * result["ts"]
    ax.plot(t, measured, label="measured", color="tab:blue")
    fits = f"fit {result['fit_estimation']:.1f}% / {result['fit_validation']:.1f}% validation"
    ax.plot(t, simulated, label=f"simulated ({fits})", color="tab:orange", linestyle="--")
    ax.axvline(split, color="black", linewidth=0.8)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("wheel speed [rad/s]")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best")
    return ax

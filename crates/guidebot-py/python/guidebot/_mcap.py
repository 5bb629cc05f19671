"""Reading the MCAP logs that `guidebot run SCENARIO --out run.mcap` writes.

The format is specified in `crates/guidebot-cli/LOG_FORMAT.md`: everything a trace holds is on
the `/nav/state` channel, one JSON object per tick, with the sensor names in the channel's
metadata. Only that channel is read, so only the `mcap` package is needed.
"""

from __future__ import annotations

import json
import math
import os
from typing import Any, Iterable, Union

import numpy as np

from guidebot._guidebot import BEHAVIORS, EVENTS
from guidebot._trace import Trace

__all__ = ["read_mcap"]

NAV_STATE = "/nav/state"

_BEHAVIOR_INDEX = {name: i for i, name in enumerate(BEHAVIORS)}


def _f32(values: Iterable[Any], missing: float) -> np.ndarray:
    """Numbers logged from float32 values, back to those exact values (as float64)."""
    floats = [missing if v is None else float(v) for v in values]
    return np.asarray(floats, dtype=np.float32).astype(np.float64)


def _behavior(name: str, tick: int) -> int:
    try:
        return _BEHAVIOR_INDEX[name]
    except KeyError:
        raise ValueError(f"tick {tick}: unknown behavior {name!r}") from None


def _events(names: Iterable[str], tick: int) -> int:
    bits = 0
    for name in names:
        try:
            bits |= EVENTS[name]
        except KeyError:
            raise ValueError(f"tick {tick}: unknown event {name!r}") from None
    return bits


def read_mcap(path: Union[str, os.PathLike[str]]) -> Trace:
    """The trace logged in an MCAP file written by the `guidebot` CLI.

    Columns match `Simulation.run().trace` of the same scenario and seed, bit for bit, except
    that a log leaves every non-finite value out (earlier logs wrote it as `null`): a range that
    was `+inf` (an infrared sensor with no output) reads back as NaN (both mean "no reading"),
    and a true range reads back as `+inf` ("nothing within reach"). Raises `ValueError` for a
    file that is not such a log.
    """
    try:
        from mcap.exceptions import McapError
        from mcap.reader import make_reader
    except ImportError as e:  # pragma: no cover - mcap is a dependency
        raise ImportError("guidebot.read_mcap needs the mcap package: pip install mcap") from e

    states: list[dict[str, Any]] = []
    sensor_names: list[str] | None = None
    scenario: str | None = None
    with open(path, "rb") as f:
        try:
            reader = make_reader(f)
            for _schema, channel, message in reader.iter_messages(topics=[NAV_STATE]):
                if sensor_names is None:
                    if channel.message_encoding != "json":
                        raise ValueError(
                            f"{path}: {NAV_STATE} is encoded as {channel.message_encoding!r}, not json"
                        )
                    names = channel.metadata.get("sensor_names")
                    if names is None:
                        raise ValueError(f"{path}: {NAV_STATE} has no `sensor_names` metadata")
                    sensor_names = list(json.loads(names))
                    scenario = channel.metadata.get("scenario")
                states.append(json.loads(message.data))
        except McapError as e:
            raise ValueError(f"{path}: not a readable MCAP file: {e}") from e
    if sensor_names is None:
        raise ValueError(f"{path}: no {NAV_STATE} messages: not a guidebot log")
    return _trace(states, sensor_names, scenario, str(path))


def _trace(states: list[dict[str, Any]], sensor_names: list[str], scenario: str | None,
           origin: str) -> Trace:
    ticks = [s["tick"] for s in states]
    if ticks != list(range(len(states))):
        raise ValueError(f"{origin}: {NAV_STATE} ticks are not 0, 1, 2, ...: the log is incomplete")
    n_sensors = len(sensor_names)
    n_people = len(states[0]["people"]) if states else 0
    lidar_beams = len(states[0].get("lidar") or []) if states else 0
    for s in states:
        if len(s["ranges"]) != n_sensors or len(s["true_ranges"]) != n_sensors:
            raise ValueError(f"{origin}: tick {s['tick']} has ranges for other than {n_sensors} sensors")

    def col(key: str, missing: float = math.nan) -> np.ndarray:
        return _f32((s.get(key) for s in states), missing)

    def sub(key: str, field: str) -> np.ndarray:
        return _f32((s[key].get(field) for s in states), math.nan)

    def reading(v: Any) -> Any:
        # `{"range": r}`, `{}` for none; earlier logs: `r` or `null`.
        return v.get("range") if isinstance(v, dict) else v

    def grid(key: str, width: int, missing: float) -> np.ndarray:
        flat = [reading(v) for s in states for v in (s.get(key) or [])]
        return _f32(flat, missing).reshape(len(states), width)

    def position(p: Any) -> tuple[Any, Any]:
        # `{"x": .., "y": ..}`; earlier logs: `[x, y]`.
        return (p.get("x"), p.get("y")) if isinstance(p, dict) else (p[0], p[1])

    people = [xy for s in states for person in s["people"] for xy in position(person)]
    columns = {
        "time": np.asarray([s["time"] for s in states], dtype=np.float64),
        "x": sub("true_pose", "x"),
        "y": sub("true_pose", "y"),
        "heading": sub("true_pose", "heading"),
        "x_est": sub("estimated_pose", "x"),
        "y_est": sub("estimated_pose", "y"),
        "heading_est": sub("estimated_pose", "heading"),
        "setpoint_left": sub("setpoints", "left"),
        "setpoint_right": sub("setpoints", "right"),
        "speed_left": sub("wheel_speeds", "left"),
        "speed_right": sub("wheel_speeds", "right"),
        "behavior": np.asarray([_behavior(s["behavior"], s["tick"]) for s in states], dtype=np.int64),
        "events": np.asarray([_events(s["events"], s["tick"]) for s in states], dtype=np.int64),
        "transition_from": np.asarray(
            [-1 if s.get("transition") is None else _behavior(s["transition"]["from"], s["tick"])
             for s in states],
            dtype=np.int64,
        ),
        "target": np.asarray([s["target"] for s in states], dtype=np.int64),
        "dist_to_goal": col("dist_to_goal"),
        "heading_error": col("heading_error"),
        "ranges": grid("ranges", n_sensors, math.nan),
        "true_ranges": grid("true_ranges", n_sensors, math.inf),
        "compass": col("compass"),
        "encoder_left": np.asarray([s["encoders"]["left"] for s in states], dtype=np.int64),
        "encoder_right": np.asarray([s["encoders"]["right"] for s in states], dtype=np.int64),
        "people": _f32(people, math.nan).reshape(len(states), n_people, 2),
        "collisions": np.asarray([s["collisions"] for s in states], dtype=np.int64),
        "lidar": grid("lidar", lidar_beams, math.nan),
    }
    return Trace(columns, sensor_names=sensor_names, n_people=n_people, lidar_beams=lidar_beams,
                 scenario=scenario)

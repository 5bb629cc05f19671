"""A run's record, column by column, as numpy arrays: from a simulation or from an MCAP log."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Mapping, NamedTuple, Sequence

import numpy as np

from guidebot._guidebot import BEHAVIORS, EVENTS, Metrics

if TYPE_CHECKING:
    import pandas

__all__ = ["COLUMNS", "Outcome", "Trace"]

_F = np.dtype(np.float64)
_I = np.dtype(np.int64)

#: Every column of a trace: its dtype and its shape after the tick axis (`"sensors"`: one value
#: per range sensor, `"people"`: an `(x, y)` per person, `"lidar"`: one value per lidar beam).
COLUMNS: dict[str, tuple[np.dtype[Any], tuple[str, ...]]] = {
    "time": (_F, ()),  # s
    "x": (_F, ()),  # true pose, m
    "y": (_F, ()),
    "heading": (_F, ()),  # rad
    "x_est": (_F, ()),  # the navigator's estimate
    "y_est": (_F, ()),
    "heading_est": (_F, ()),
    "setpoint_left": (_F, ()),  # wheel set-points commanded, rad/s
    "setpoint_right": (_F, ()),
    "speed_left": (_F, ()),  # wheel speeds the motors turned at, rad/s
    "speed_right": (_F, ()),
    "behavior": (_I, ()),  # index into guidebot.BEHAVIORS
    "events": (_I, ()),  # bit mask, guidebot.EVENTS
    "transition_from": (_I, ()),  # behavior left this tick, -1 if none (entered: `behavior`)
    "target": (_I, ()),  # index of the route point driven to
    "dist_to_goal": (_F, ()),  # m
    "heading_error": (_F, ()),  # rad
    "ranges": (_F, ("sensors",)),  # m, NaN = no reading
    "true_ranges": (_F, ("sensors",)),  # m, inf = nothing within reach
    "compass": (_F, ()),  # rad, NaN = no reading
    "encoder_left": (_I, ()),  # counts
    "encoder_right": (_I, ()),
    "people": (_F, ("people", "xy")),  # m
    "collisions": (_I, ()),  # contacts begun during the tick
    "lidar": (_F, ("lidar",)),  # m
}


class Trace:
    """What happened at every control tick of a run: one numpy array per column.

    Every column's first axis is the tick. Floats are float64 (the simulator's float32
    values widened exactly), integers int64; see `COLUMNS` for the list and shapes:
    `ranges` and `true_ranges` are `(ticks, n_sensors)`, `people` is `(ticks, n_people, 2)`,
    `lidar` is `(ticks, lidar_beams)`, every other column `(ticks,)`.
    """

    __slots__ = ("_columns", "sensor_names", "n_people", "lidar_beams", "scenario")

    sensor_names: tuple[str, ...]
    n_people: int
    lidar_beams: int
    scenario: str | None

    # The columns (read through `__getattr__`; annotated for type checkers).
    time: np.ndarray
    x: np.ndarray
    y: np.ndarray
    heading: np.ndarray
    x_est: np.ndarray
    y_est: np.ndarray
    heading_est: np.ndarray
    setpoint_left: np.ndarray
    setpoint_right: np.ndarray
    speed_left: np.ndarray
    speed_right: np.ndarray
    behavior: np.ndarray
    events: np.ndarray
    transition_from: np.ndarray
    target: np.ndarray
    dist_to_goal: np.ndarray
    heading_error: np.ndarray
    ranges: np.ndarray
    true_ranges: np.ndarray
    compass: np.ndarray
    encoder_left: np.ndarray
    encoder_right: np.ndarray
    people: np.ndarray
    collisions: np.ndarray
    lidar: np.ndarray

    def __init__(
        self,
        columns: Mapping[str, Any],
        *,
        sensor_names: Sequence[str],
        n_people: int,
        lidar_beams: int = 0,
        scenario: str | None = None,
    ) -> None:
        missing = [name for name in COLUMNS if name not in columns and name != "lidar"]
        if missing:
            raise ValueError(f"a trace needs every column; missing: {', '.join(missing)}")
        unknown = sorted(set(columns) - set(COLUMNS))
        if unknown:
            raise ValueError(f"unknown trace columns: {', '.join(unknown)}")
        self.sensor_names = tuple(sensor_names)
        self.n_people = int(n_people)
        self.lidar_beams = int(lidar_beams)
        self.scenario = scenario
        ticks = len(columns["time"])
        sizes = {"sensors": len(self.sensor_names), "people": self.n_people, "xy": 2,
                 "lidar": self.lidar_beams}
        self._columns: dict[str, np.ndarray] = {}
        for name, (dtype, tail) in COLUMNS.items():
            shape = (ticks, *(sizes[axis] for axis in tail))
            if name == "lidar" and name not in columns:
                array = np.empty(shape, dtype)
            else:
                array = np.asarray(columns[name])
                if array.dtype != dtype:
                    array = array.astype(dtype)
                if array.size == 0:
                    array = array.reshape(shape)
            if array.shape != shape:
                raise ValueError(f"trace column {name!r} has shape {array.shape}, expected {shape}")
            # A read-only view: the caller's own array stays writable.
            array = array.view()
            array.setflags(write=False)
            self._columns[name] = array

    def __getattr__(self, name: str) -> np.ndarray:
        if name.startswith("_"):
            raise AttributeError(name)
        try:
            return self._columns[name]
        except KeyError:
            raise AttributeError(f"Trace has no column {name!r}") from None

    def __dir__(self) -> list[str]:
        return sorted(set(super().__dir__()) | set(COLUMNS))

    def __len__(self) -> int:
        """Number of ticks recorded."""
        return len(self._columns["time"])

    def __repr__(self) -> str:
        return (
            f"Trace({len(self)} ticks, {len(self.sensor_names)} sensors, {self.n_people} people"
            + (f", scenario={self.scenario!r})" if self.scenario else ")")
        )

    def __reduce__(self) -> tuple[Any, ...]:
        return (
            _rebuild,
            (self.to_dict(), self.sensor_names, self.n_people, self.lidar_beams, self.scenario),
        )

    def to_dict(self) -> dict[str, np.ndarray]:
        """Every column by name (the arrays themselves, read-only)."""
        return dict(self._columns)

    def equals(self, other: Trace) -> bool:
        """Whether both traces hold the same values in every column (NaN equal to NaN)."""
        if not isinstance(other, Trace) or self.sensor_names != other.sensor_names:
            return False
        return all(
            np.array_equal(self._columns[k], other._columns[k], equal_nan=self._columns[k].dtype.kind == "f")
            for k in COLUMNS
        )

    def behavior_names(self) -> np.ndarray:
        """The behavior of each tick by name (`go-to-goal`, ...), an array of strings."""
        names: np.ndarray = np.asarray(BEHAVIORS)[self._columns["behavior"]]
        return names

    def event(self, name: str) -> np.ndarray:
        """Whether the event `name` (`at-obstacle`, `waypoint`, ...) fired, tick by tick."""
        try:
            bit = EVENTS[name]
        except KeyError:
            raise ValueError(f"no event {name!r}; events: {', '.join(EVENTS)}") from None
        fired: np.ndarray = (self._columns["events"] & bit) != 0
        return fired

    def range_of(self, sensor: str) -> np.ndarray:
        """The readings of one range sensor (`ir3`, `us0`, ...), m."""
        try:
            i = self.sensor_names.index(sensor)
        except ValueError:
            raise ValueError(f"no sensor {sensor!r}; sensors: {', '.join(self.sensor_names)}") from None
        return self._columns["ranges"][:, i]

    def to_pandas(self) -> pandas.DataFrame:
        """A DataFrame indexed by time, one column per value: `ranges` become
        `range_<sensor>` (and `true_range_<sensor>`), people `person<i>_x`/`_y`, lidar
        `lidar<i>`; `behavior` and `transition_from` are categoricals of behavior names.
        Needs pandas (`pip install guidebot[pandas]`)."""
        try:
            import pandas as pd
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise ImportError("Trace.to_pandas needs pandas: pip install 'guidebot[pandas]'") from e
        data: dict[str, Any] = {}
        names = list(BEHAVIORS)
        for name, array in self._columns.items():
            if name == "time":
                continue
            if name in ("ranges", "true_ranges"):
                prefix = "range" if name == "ranges" else "true_range"
                for i, sensor in enumerate(self.sensor_names):
                    data[f"{prefix}_{sensor}"] = array[:, i]
            elif name == "people":
                for i in range(self.n_people):
                    data[f"person{i}_x"] = array[:, i, 0]
                    data[f"person{i}_y"] = array[:, i, 1]
            elif name == "lidar":
                for i in range(self.lidar_beams):
                    data[f"lidar{i}"] = array[:, i]
            elif name in ("behavior", "transition_from"):
                data[name] = pd.Categorical.from_codes(array, categories=names)
            else:
                data[name] = array
        return pd.DataFrame(data, index=pd.Index(self._columns["time"], name="time"))


def _rebuild(
    columns: dict[str, np.ndarray],
    sensor_names: Sequence[str],
    n_people: int,
    lidar_beams: int,
    scenario: str | None,
) -> Trace:
    return Trace(columns, sensor_names=sensor_names, n_people=n_people, lidar_beams=lidar_beams,
                 scenario=scenario)


class Outcome(NamedTuple):
    """The result of a run: its trace and its metrics."""

    trace: Trace
    metrics: Metrics

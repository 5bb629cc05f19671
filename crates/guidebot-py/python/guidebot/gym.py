"""A gymnasium environment over a guidebot scenario (`pip install guidebot[gym]`).

A policy drives the simulated robot in place of the navigator: it sees the sensor frame and
the goal in the robot frame, and commands a forward speed and a turn rate. Importing this
module registers it as `guidebot/GuideBot-v0`::

    import gymnasium, guidebot.gym

    env = gymnasium.make("guidebot/GuideBot-v0", scenario="table2-test1")
    obs, info = env.reset(seed=0)
"""

from __future__ import annotations

import math
from typing import Any, Optional, SupportsFloat, Union

import numpy as np

try:
    import gymnasium
    from gymnasium import spaces
except ImportError as e:  # pragma: no cover - depends on the environment
    raise ImportError("guidebot.gym needs gymnasium: pip install 'guidebot[gym]'") from e

from guidebot._guidebot import Scenario, Simulation

__all__ = ["ENV_ID", "GuideBotEnv"]

#: The id `gymnasium.make` knows the environment by.
ENV_ID = "guidebot/GuideBot-v0"

_Obs = dict[str, np.ndarray]


class GuideBotEnv(gymnasium.Env[_Obs, np.ndarray]):
    """A policy in the navigator's place on one scenario's robot.

    Observation (a `Dict` of float32 arrays):

    - `ranges`: each range sensor's reading, m, in the layout's order; no valid reading (none,
      NaN, out of the sensor's range) reads as the sensor's max range, as the core treats it.
    - `compass`: `(cos, sin)` of the compass reading (`(0, 0)` with no reading).
    - `wheel_speeds`: left and right wheel speeds measured by the encoders over the last step,
      rad/s.
    - `goal`: the point being driven to (the next waypoint, then the goal) in the robot frame,
      m, from the simulator's true pose.

    Action: `(v, omega)` normalised to `[-1, 1]`: forward speed and turn rate as fractions of
    the robot's top speeds (`motors.max_speed · wheel_radius` and twice that over the axle
    length). The motors get the nearest wheel set-points they can follow (`Config.realize`).

    Reward per step: `progress_reward` per metre of progress towards the point being driven to,
    minus `collision_penalty` per contact begun, minus `time_penalty` per second, plus
    `goal_reward` on reaching the goal. The episode terminates at the goal (within
    `goal_tolerance` m; waypoints are passed within the config's `pass_radius`), or at a
    contact if `terminate_on_collision`; it is truncated when the scenario's duration is spent.
    Each step drives `ticks_per_step` control ticks. `reset(seed=...)` seeds the scenario's
    noise, so a seed replays an episode exactly.
    """

    metadata: dict[str, Any] = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(
        self,
        scenario: Union[Scenario, str] = "table2-test1",
        *,
        ticks_per_step: int = 10,
        goal_tolerance: float = 0.25,
        progress_reward: float = 10.0,
        collision_penalty: float = 1.0,
        time_penalty: float = 0.1,
        goal_reward: float = 10.0,
        terminate_on_collision: bool = False,
        render_mode: Optional[str] = None,
    ) -> None:
        if ticks_per_step < 1:
            raise ValueError("ticks_per_step must be at least 1")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']}, not {render_mode!r}")
        self.scenario = scenario if isinstance(scenario, Scenario) else Scenario.load(scenario)
        self.ticks_per_step = ticks_per_step
        self.goal_tolerance = goal_tolerance
        self.progress_reward = progress_reward
        self.collision_penalty = collision_penalty
        self.time_penalty = time_penalty
        self.goal_reward = goal_reward
        self.terminate_on_collision = terminate_on_collision
        self.render_mode = render_mode
        self.step_time = self.scenario.control_period * ticks_per_step
        self.metadata = {**self.metadata, "render_fps": max(1, round(1.0 / self.step_time))}

        config = self.scenario.config
        self._config = config
        sensors = config.sensors
        self._min_range = np.array([s["min_range"] for s in sensors], dtype=np.float64)
        self._max_range = np.array([s["max_range"] for s in sensors], dtype=np.float32)
        self._ticks_per_rev = float(config.ticks_per_rev)
        self._pass_radius = float(config.pass_radius)
        drive, motors = config.drive, config.motors
        self.max_speed = motors["max_speed"] * drive["wheel_radius"]
        self.max_turn_rate = 2.0 * self.max_speed / drive["axle_length"]
        wheel_limit = 2.0 * motors["max_speed"]
        reach = self._reach()
        self.observation_space: spaces.Dict = spaces.Dict(  # type: ignore[assignment]
            {
                "ranges": spaces.Box(np.zeros_like(self._max_range), self._max_range, dtype=np.float32),
                "compass": spaces.Box(-1.0, 1.0, (2,), dtype=np.float32),
                "wheel_speeds": spaces.Box(-wheel_limit, wheel_limit, (2,), dtype=np.float32),
                "goal": spaces.Box(-reach, reach, (2,), dtype=np.float32),
            }
        )
        self._wheel_limit = wheel_limit
        self._reach_limit = reach
        self.action_space = spaces.Box(-1.0, 1.0, (2,), dtype=np.float32)
        self._sim: Optional[Simulation] = None
        self._route = self.scenario.route
        self._target = 0
        self._last_distance = 0.0
        self._last_encoders: Optional[tuple[int, int]] = None
        self._collisions = 0
        self._path: list[tuple[float, float]] = []

    def _reach(self) -> float:
        """A bound on any distance in the world, m: the span of the hall, start and route."""
        points = [self.scenario.start[:2], *self._route_points()]
        hall = self.scenario.hall
        if hall is not None:
            points += [tuple(hall["min"]), tuple(hall["max"])]
        span = max(math.dist(a, b) for a in points for b in points)
        return float(span + 10.0)

    def _route_points(self) -> list[tuple[float, float]]:
        return list(self.scenario.route)

    # -- gymnasium API --------------------------------------------------------------------

    def reset(
        self, *, seed: Optional[int] = None, options: Optional[dict[str, Any]] = None
    ) -> tuple[_Obs, dict[str, Any]]:
        super().reset(seed=seed)
        sim_seed = int(self.np_random.integers(0, 2**63 - 1))
        self._sim = Simulation(self.scenario, seed=sim_seed, record=False)
        self._target = 0
        self._last_encoders = None
        self._collisions = 0
        pose = self._sim.true_pose
        self._path = [(pose.x, pose.y)]
        self._last_distance = self._distance(pose.x, pose.y)
        return self._observe(), self._info()

    def step(self, action: np.ndarray) -> tuple[_Obs, SupportsFloat, bool, bool, dict[str, Any]]:
        if self._sim is None:
            raise RuntimeError("call reset() before step()")
        sim = self._sim
        a = np.clip(np.asarray(action, dtype=np.float64).reshape(2), -1.0, 1.0)
        wheels = self._config.realize(float(a[0]) * self.max_speed, float(a[1]) * self.max_turn_rate)
        truncated = False
        for _ in range(self.ticks_per_step):
            if not sim.advance(wheels):
                truncated = True
                break
        pose = sim.true_pose
        self._path.append((pose.x, pose.y))
        new_collisions = sim.collisions - self._collisions
        self._collisions = sim.collisions

        distance = self._distance(pose.x, pose.y)
        reward = self.progress_reward * (self._last_distance - distance)
        while self._target + 1 < len(self._route) and distance <= self._pass_radius:
            self._target += 1
            distance = self._distance(pose.x, pose.y)
        self._last_distance = distance
        reached = self._target + 1 == len(self._route) and distance <= self.goal_tolerance
        reward -= self.collision_penalty * new_collisions + self.time_penalty * self.step_time
        if reached:
            reward += self.goal_reward
        terminated = reached or (self.terminate_on_collision and new_collisions > 0)
        return self._observe(), float(reward), terminated, truncated and not terminated, self._info()

    def render(self) -> Optional[np.ndarray]:
        """An RGB image of the world, the robot and its path so far (`render_mode="rgb_array"`)."""
        if self.render_mode != "rgb_array":
            return None
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
        from matplotlib.patches import Polygon

        from guidebot.plot import world

        fig = Figure(figsize=(4, 4), dpi=80)
        canvas = FigureCanvasAgg(fig)
        ax = fig.add_subplot()
        world(self.scenario, ax=ax)
        if self._sim is not None:
            pose = self._sim.true_pose
            body = self.scenario.body
            c, s = math.cos(pose.heading), math.sin(pose.heading)
            half_l, half_w = body["length"] / 2, body["width"] / 2
            corners = [(-half_l, -half_w), (half_l, -half_w), (half_l, half_w), (-half_l, half_w)]
            ax.add_patch(Polygon([(pose.x + c * u - s * v, pose.y + s * u + c * v) for u, v in corners],
                                 closed=True, color="tab:blue"))
            xs, ys = zip(*self._path)
            ax.plot(xs, ys, color="tab:blue", linewidth=1)
            for px, py in self._sim.people_positions:
                ax.plot([px], [py], "o", color="tab:brown")
        canvas.draw()
        return np.asarray(canvas.buffer_rgba())[:, :, :3].copy()

    def close(self) -> None:
        self._sim = None

    # -- helpers --------------------------------------------------------------------------

    def _distance(self, x: float, y: float) -> float:
        gx, gy = self._route[self._target]
        return math.hypot(gx - x, gy - y)

    def _observe(self) -> _Obs:
        assert self._sim is not None
        frame = self._sim.observe()
        n = len(self._max_range)
        raw = np.asarray(frame.ranges[:n], dtype=np.float64)
        with np.errstate(invalid="ignore"):
            valid = np.isfinite(raw) & (raw >= self._min_range) & (raw <= self._max_range)
        ranges = np.where(valid, raw, self._max_range).astype(np.float32)
        ranges = np.clip(ranges, 0.0, self._max_range)

        compass = (
            np.zeros(2, dtype=np.float32)
            if frame.compass is None or not math.isfinite(frame.compass)
            else np.array([math.cos(frame.compass), math.sin(frame.compass)], dtype=np.float32)
        )
        speeds = np.zeros(2, dtype=np.float32)
        encoders = frame.encoders
        if encoders is not None:
            if self._last_encoders is not None:
                per_count = 2.0 * math.pi / self._ticks_per_rev / self.step_time
                delta = [((new - old + 2**31) % 2**32) - 2**31 for new, old in zip(encoders, self._last_encoders)]
                speeds = np.clip(np.array(delta, dtype=np.float64) * per_count, -self._wheel_limit,
                                 self._wheel_limit).astype(np.float32)
            self._last_encoders = encoders

        pose = self._sim.true_pose
        gx, gy = self._route[self._target]
        dx, dy = gx - pose.x, gy - pose.y
        c, s = math.cos(pose.heading), math.sin(pose.heading)
        goal = np.clip(np.array([c * dx + s * dy, -s * dx + c * dy]), -self._reach_limit,
                       self._reach_limit).astype(np.float32)
        return {"ranges": ranges, "compass": compass, "wheel_speeds": speeds, "goal": goal}

    def _info(self) -> dict[str, Any]:
        assert self._sim is not None
        pose = self._sim.true_pose
        return {
            "time": self._sim.time,
            "true_pose": (pose.x, pose.y, pose.heading),
            "target": self._target,
            "distance": self._distance(pose.x, pose.y),
            "collisions": self._sim.collisions,
        }


if ENV_ID not in gymnasium.registry:
    gymnasium.register(id=ENV_ID, entry_point="guidebot.gym:GuideBotEnv")

"""`guidebot.gym.GuideBotEnv`: a gymnasium environment that passes gymnasium's own checker."""

from __future__ import annotations

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import guidebot
from guidebot.gym import ENV_ID, GuideBotEnv


def test_passes_the_env_checker() -> None:
    env = gymnasium.make(ENV_ID, scenario="paper-sim")
    check_env(env.unwrapped)  # warnings are errors here (pytest.ini)
    env.close()


def test_passes_the_env_checker_on_a_world_with_people_and_render() -> None:
    env = gymnasium.make(ENV_ID, scenario="table2-test5", render_mode="rgb_array")
    check_env(env.unwrapped)
    env.reset(seed=0)
    image = env.render()
    assert image.dtype == np.uint8 and image.ndim == 3 and image.shape[2] == 3
    assert len(np.unique(image.reshape(-1, 3), axis=0)) > 3, "not a blank image"
    env.close()


def test_a_random_policy_runs_an_episode() -> None:
    scenario = guidebot.Scenario.builtin("paper-sim").with_overrides({"duration": 20.0})
    env = GuideBotEnv(scenario)
    obs, info = env.reset(seed=3)
    env.action_space.seed(3)
    assert env.observation_space.contains(obs)
    steps, total = 0, 0.0
    terminated = truncated = False
    while not (terminated or truncated):
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        assert env.observation_space.contains(obs)
        assert np.isfinite(reward)
        total += reward
        steps += 1
    # 20 s of 0.1 s steps: the duration truncates the episode unless the goal was reached.
    assert truncated != terminated
    if truncated:
        assert steps == 201
    assert info["time"] <= 20.0 + 1e-6
    assert np.isfinite(total)


def test_driving_at_the_goal_earns_progress_and_terminates() -> None:
    env = GuideBotEnv("table2-test1", ticks_per_step=5)
    obs, info = env.reset(seed=0)
    goal = np.array(env.scenario.goal)
    assert np.allclose(obs["goal"], goal, atol=1e-5), "the goal in the robot frame at the start pose"
    rewards = []
    terminated = truncated = False
    while not (terminated or truncated):
        gx, gy = obs["goal"]
        bearing = np.arctan2(gy, gx)
        action = np.array([min(1.0, 0.5 + 0.5 * np.cos(bearing)) if abs(bearing) < 0.5 else 0.0,
                           np.clip(2.0 * bearing, -1, 1)], dtype=np.float32)
        obs, reward, terminated, truncated, info = env.step(action)
        rewards.append(reward)
    assert terminated and not truncated, info
    assert info["distance"] <= env.goal_tolerance
    assert rewards[-1] > env.goal_reward - 1.0
    assert sum(rewards) > env.progress_reward * 0.8 * np.hypot(*goal)
    assert info["collisions"] == 0


def test_the_seed_replays_an_episode() -> None:
    noisy = guidebot.Scenario.builtin("table2-test5").with_overrides({"faults.sensors.ultrasonic_noise": 0.05})
    env = GuideBotEnv(noisy)
    actions = np.random.default_rng(0).uniform(-1, 1, (30, 2)).astype(np.float32)

    def episode(seed: int) -> list[np.ndarray]:
        obs, _ = env.reset(seed=seed)
        seen = [obs["ranges"]]
        for a in actions:
            obs, *_ = env.step(a)
            seen.append(obs["ranges"])
        return seen

    a, b, c = episode(5), episode(5), episode(6)
    assert all(np.array_equal(x, y) for x, y in zip(a, b))
    assert not all(np.array_equal(x, y) for x, y in zip(a, c))


def test_bad_arguments() -> None:
    with pytest.raises(ValueError, match="ticks_per_step"):
        GuideBotEnv("paper-sim", ticks_per_step=0)
    with pytest.raises(ValueError, match="render_mode"):
        GuideBotEnv("paper-sim", render_mode="human")
    with pytest.raises(guidebot.ScenarioError):
        GuideBotEnv("no-such-scenario")
    with pytest.raises(RuntimeError, match="reset"):
        GuideBotEnv("paper-sim").step(np.zeros(2, dtype=np.float32))

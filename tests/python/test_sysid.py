"""`guidebot.sysid`: a motor identified from its set-points and speeds, as `guidebot sysid`."""

import random

import pytest

import guidebot


def _prbs(n: int, amplitude: float, bit: int, seed: int) -> list[float]:
    rng = random.Random(seed)
    u, level = [], amplitude
    for k in range(n):
        if k % bit == 0:
            level = amplitude if rng.random() < 0.5 else -amplitude
        u.append(level)
    return u


def _motor(u: list[float], dead_zone: float = 0.0) -> list[float]:
    """The paper's fast pole (eq. 4) with two samples of delay, after an optional dead zone."""
    y = [0.0] * len(u)
    for k in range(2, len(u)):
        v = u[k - 2]
        v = 0.0 if abs(v) < dead_zone else v
        y[k] = 0.84364 * y[k - 1] + 0.15636 * v
    return y


def test_a_first_order_motor_is_recovered() -> None:
    u = _prbs(3000, 4.0, 20, seed=1)
    m = guidebot.sysid(u, _motor(u), ts=0.01, poles=1, zeros=0, delay=2)
    assert m["a"] == pytest.approx([-0.84364], rel=0.02)
    assert m["b"] == pytest.approx([0.15636], rel=0.02)
    assert m["delay"] == 2 and m["ts"] == 0.01
    assert m["fit_validation"] > 95.0 and m["fit_estimation"] > 95.0
    assert m["poles"][0] == pytest.approx(complex(0.84364, 0.0), abs=0.02)
    assert m["dc_gain"] == pytest.approx(1.0, rel=0.02)
    assert len(m["std_dev"]) == 2


def test_a_dead_zone_is_fitted_better_by_hammerstein_wiener() -> None:
    rng = random.Random(3)
    u = [rng.choice([-6.0, -3.0, -1.0, 1.0, 3.0, 6.0]) for _ in range(150) for _ in range(20)]
    m = guidebot.sysid(u, _motor(u, dead_zone=2.0), ts=0.01, poles=1, zeros=0, delay=2)
    hw = m["hammerstein_wiener"]
    assert hw["fit_validation"] > m["fit_validation"] + 5.0, (hw, m["fit_validation"])
    # The levels are 1, 3 and 6: any dead zone from 1 to 3 explains the record alike.
    assert 1.0 <= hw["dead_zone"] <= 3.0, hw


def test_bad_records_and_arguments_are_value_errors() -> None:
    with pytest.raises(ValueError):
        guidebot.sysid([1.0, 2.0], [0.0, 1.0], ts=0.01)
    u = _prbs(500, 1.0, 10, seed=2)
    with pytest.raises(ValueError, match="validation"):
        guidebot.sysid(u, _motor(u), ts=0.01, validation=0.95)
    with pytest.raises(ValueError):
        guidebot.sysid(u, _motor(u)[:-1], ts=0.01)

"""`guidebot.Config`: the core's configuration read and written from Python."""

from __future__ import annotations

import copy
import pickle

import numpy as np
import pytest

import guidebot


def test_defaults_are_the_paper_robot() -> None:
    c = guidebot.Config()
    assert c == guidebot.Config.paper_robot()
    assert c.alpha == 0.3 and c.cruise_speed == 0.35 and c.compass_calibration_ticks == 50
    assert c.motors == {"max_speed": 9.0, "stall_speed": 0.7}
    assert len(c.sensors) == 16 and c.sensors[12]["kind"] == "ultrasonic"
    assert repr(c) == "Config()"
    c.validate()


def test_keywords_change_fields_and_dicts_merge() -> None:
    c = guidebot.Config(alpha=0.6, heading_pid={"kp": 4.0})
    assert c.alpha == 0.6
    assert c.heading_pid["kp"] == 4.0 and c.heading_pid["ki"] == 0.3, "other gains kept"
    assert repr(c) == (
        'Config(alpha=0.6, heading_pid={"derivative_filter": 0.03, "integral_limit": 0.5, '
        '"kd": 0.15, "ki": 0.3, "kp": 4.0, "output_limit": 1.5})'
    )
    d = guidebot.Config.paper_robot().replace(mitigations={"ramp": False})
    assert d.mitigations == {"ramp": False, "crooked_drive": True, "heading_hold": True}


def test_assignment_changes_a_field() -> None:
    c = guidebot.Config()
    c.alpha = np.float64(0.5)
    c.min_dwell = np.int64(5)
    c.crooked_pid = {"ki": 2.0}
    assert (c.alpha, c.min_dwell, c.crooked_pid["ki"], c.crooked_pid["kp"]) == (0.5, 5, 2.0, 0.3)
    assert c != guidebot.Config()
    with pytest.raises(AttributeError, match="no field `alhpa`"):
        c.alhpa = 0.5
    with pytest.raises(AttributeError, match="no field `nope`"):
        _ = c.nope
    with pytest.raises(TypeError):
        c.heading_pid["kp"] = 9.0  # a read-only view: change it with `c.heading_pid = {...}`


def test_dict_round_trip_is_exact() -> None:
    c = guidebot.Config(alpha=0.123456789, wall_distance=0.4)
    d = c.to_dict()
    assert isinstance(d, dict) and isinstance(d["heading_pid"], dict)
    assert guidebot.Config.from_dict(d) == c
    assert pickle.loads(pickle.dumps(c)) == c and copy.deepcopy(c) == c
    assert set(d) == set(guidebot.Config.fields())
    assert set(guidebot.Config.fields()) <= set(dir(c))


@pytest.mark.parametrize(
    ("fields", "field", "message"),
    [
        ({"alhpa": 0.5}, "alhpa", "unknown field `alhpa`"),
        ({"heading_pid": {"kq": 1.0}}, "heading_pid.kq", "unknown field `kq`"),
        ({"alpha": "high"}, "alpha", "invalid type: string"),
        ({"min_dwell": -1}, "min_dwell", "invalid value"),
        ({"motors": 3}, "motors", "invalid type"),
    ],
)
def test_fields_that_do_not_fit_raise_config_error(fields: dict, field: str, message: str) -> None:
    with pytest.raises(guidebot.ConfigError, match=message) as info:
        guidebot.Config(**fields)
    assert isinstance(info.value, ValueError)
    assert info.value.field == field
    assert str(info.value).startswith(f"{field}: ")


def test_validate_names_the_bad_field() -> None:
    c = guidebot.Config(alpha=1.5)
    with pytest.raises(guidebot.ConfigError, match=r"^alpha: must be between 0 and 1$") as info:
        c.validate()
    assert info.value.field == "alpha"


def test_realize_keeps_wheels_within_the_motor_limits() -> None:
    c = guidebot.Config()
    w = c.realize(0.2, 0.0)
    assert w.left == w.right == pytest.approx(0.2 / 0.05)
    assert tuple(c.realize(0.0, 0.0)) == (0.0, 0.0)
    fast = c.realize(10.0, 0.0)
    assert fast.left == fast.right == 9.0
    for v in np.linspace(-1, 1, 21):
        for omega in np.linspace(-5, 5, 21):
            for wheel in c.realize(float(v), float(omega)):
                assert wheel == 0.0 or 0.7 <= abs(wheel) <= 9.0


def test_values_that_are_not_plain_data_name_their_field() -> None:
    with pytest.raises(guidebot.ConfigError, match=r"^alpha: cannot use a object here") as info:
        guidebot.Config(alpha=object())
    assert info.value.field == "alpha"
    with pytest.raises(guidebot.ConfigError, match=r"^heading_pid: nan is not a finite number"):
        guidebot.Config(heading_pid={"kp": float("nan")})
    with pytest.raises(guidebot.ConfigError, match=r"^alpha: "):
        guidebot.Config().alpha = [1, 2]

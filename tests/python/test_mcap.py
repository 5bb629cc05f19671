"""`guidebot.read_mcap`: the CLI's logs (crates/guidebot-cli/LOG_FORMAT.md) read back as traces.

Two kinds of test: logs written here to the format's letter with the `mcap` package, which pin
the reader to the spec; and a log written by the `guidebot` CLI itself, which must read back as
the same trace as a direct run. The CLI binary is `$GUIDEBOT_CLI` if set, else built with cargo
(`cargo build --release -p guidebot-cli`, honouring `CARGO_TARGET_DIR`).
"""

from __future__ import annotations

import json
import math
import os
import shutil
import subprocess
from pathlib import Path
from typing import Any, Callable

import numpy as np
import pytest
from mcap.writer import Writer

import guidebot
from guidebot import COLUMNS, Trace


def _nulled(x: float, encode: Callable[[float], float]) -> float | None:
    return encode(x) if math.isfinite(x) else None


def _shortest_f32(x: float) -> float:
    """What serde_json writes for an f32: its shortest form (`0.1`, not `0.10000000149011612`)."""
    return float(str(np.float32(x)))


def _exact(x: float) -> float:
    """What serde_json writes for an f32 widened to f64 first."""
    return float(x)


def _numbers(encode: Callable[[float], float], **fields: float) -> dict[str, float]:
    """An object of the finite ones of `fields` (the log leaves a non-finite number out)."""
    return {k: encode(float(v)) for k, v in fields.items() if math.isfinite(float(v))}


def write_log(trace: Trace, path: Path, encode: Callable[[float], float] = _shortest_f32,
              earlier: bool = False) -> None:
    """A log of `trace` as LOG_FORMAT.md specifies the `/nav/state` channel (plus a `/tf` channel
    the reader must ignore); with `earlier`, as logs before the schema change wrote it (`null`
    for a non-finite number, plain arrays of ranges, `[x, y]` people)."""
    with path.open("wb") as f:
        w = Writer(f)
        w.start()
        schema = w.register_schema("guidebot.NavState", "jsonschema", b"{}")
        nav = w.register_channel(
            "/nav/state",
            "json",
            schema,
            {"sensor_names": json.dumps(list(trace.sensor_names)), "scenario": trace.scenario or ""},
        )
        other = w.register_channel("/tf", "json", w.register_schema("other", "jsonschema", b"{}"))
        n = lambda x: _nulled(float(x), encode)  # noqa: E731
        o = lambda **fields: _numbers(encode, **fields)  # noqa: E731
        behaviors = guidebot.BEHAVIORS
        for i in range(len(trace)):
            events = [name for name, bit in guidebot.EVENTS.items() if trace.events[i] & bit]
            tf = trace.transition_from[i]
            state: dict[str, Any] = {
                "tick": i,
                "time": float(trace.time[i]),
                "behavior": behaviors[trace.behavior[i]],
                "events": events,
                "transition": None if tf < 0 else {"from": behaviors[tf], "to": behaviors[trace.behavior[i]]},
                "target": int(trace.target[i]),
                "dist_to_goal": n(trace.dist_to_goal[i]),
                "heading_error": n(trace.heading_error[i]),
                "setpoints": o(left=trace.setpoint_left[i], right=trace.setpoint_right[i]),
                "wheel_speeds": o(left=trace.speed_left[i], right=trace.speed_right[i]),
                "true_pose": o(x=trace.x[i], y=trace.y[i], heading=trace.heading[i]),
                "estimated_pose": o(x=trace.x_est[i], y=trace.y_est[i], heading=trace.heading_est[i]),
                "ranges": [o(range=r) for r in trace.ranges[i]],
                "true_ranges": [o(range=r) for r in trace.true_ranges[i]],
                "compass": n(trace.compass[i]),
                "encoders": {"left": int(trace.encoder_left[i]), "right": int(trace.encoder_right[i])},
                "people": [o(x=p[0], y=p[1]) for p in trace.people[i]],
                "collisions": int(trace.collisions[i]),
            }
            if earlier:
                state["ranges"] = [n(r) for r in trace.ranges[i]]
                state["true_ranges"] = [n(r) for r in trace.true_ranges[i]]
                state["people"] = [[n(p[0]), n(p[1])] for p in trace.people[i]]
                for key in ("setpoints", "wheel_speeds", "true_pose", "estimated_pose"):
                    fields = ("x", "y", "heading") if "pose" in key else ("left", "right")
                    state[key] = {k: state[key].get(k) for k in fields}
            else:
                state = {k: v for k, v in state.items() if v is not None}
            t = int(round(trace.time[i] * 1e9))
            w.add_message(other, t, b"{}", t)
            w.add_message(nav, t, json.dumps(state, allow_nan=False).encode(), t)
        w.finish()


def assert_same_trace(logged: Trace, direct: Trace, *, log_time: bool = False) -> None:
    """Bit-for-bit equal, except that a log cannot tell +inf from NaN in `ranges` (both are
    `null`, both "no reading"); with `log_time`, `time` is the CLI's, `tick × control period`
    in whole nanoseconds, which the simulator's `tick × f64(control_period as f32)` differs
    from by float32 rounding (2e-8 relative at 10 ms)."""
    assert logged.sensor_names == direct.sensor_names and logged.n_people == direct.n_people
    assert len(logged) == len(direct)
    for name, (dtype, _) in COLUMNS.items():
        a, b = getattr(logged, name), getattr(direct, name)
        assert a.dtype == dtype and a.shape == b.shape, name
        if name == "ranges":
            b = np.where(np.isfinite(b), b, np.nan)
        if name == "time" and log_time:
            assert np.allclose(a, b, rtol=1e-7, atol=0), name
            assert np.array_equal(np.round(a / a[1]) if len(a) > 1 else a, np.arange(len(a))), name
            continue
        assert np.array_equal(a, b, equal_nan=dtype.kind == "f"), name


@pytest.mark.parametrize("encode", [_shortest_f32, _exact], ids=["shortest", "widened"])
def test_a_log_to_the_spec_reads_back_bit_for_bit(
    tmp_path: Path, test5_outcome: guidebot.Outcome, encode: Callable[[float], float]
) -> None:
    direct = test5_outcome.trace
    path = tmp_path / "run.mcap"
    write_log(direct, path, encode)
    logged = guidebot.read_mcap(path)
    assert logged.scenario == "table2-test5"
    assert_same_trace(logged, direct)
    assert guidebot.read_mcap(str(path)).equals(logged)


def test_infinite_true_ranges_and_missing_readings_survive_the_log(tmp_path: Path) -> None:
    trace = guidebot.Simulation("table2-test1").run().trace
    assert np.isinf(trace.true_ranges).any() and np.isnan(trace.ranges).any()
    path = tmp_path / "open.mcap"
    write_log(trace, path)
    assert_same_trace(guidebot.read_mcap(path), trace)


def test_a_log_in_the_earlier_form_still_reads(tmp_path: Path, test5_outcome: guidebot.Outcome) -> None:
    direct = test5_outcome.trace
    path = tmp_path / "earlier.mcap"
    write_log(direct, path, earlier=True)
    assert_same_trace(guidebot.read_mcap(path), direct)


def test_what_is_not_a_log_raises(tmp_path: Path) -> None:
    junk = tmp_path / "junk.mcap"
    junk.write_bytes(b"not an mcap file at all")
    with pytest.raises(ValueError, match="not a readable MCAP file"):
        guidebot.read_mcap(junk)
    empty = tmp_path / "empty.mcap"
    with empty.open("wb") as f:
        w = Writer(f)
        w.start()
        w.finish()
    with pytest.raises(ValueError, match="no /nav/state messages"):
        guidebot.read_mcap(empty)
    with pytest.raises(FileNotFoundError):
        guidebot.read_mcap(tmp_path / "missing.mcap")


def test_a_log_with_a_gap_raises(tmp_path: Path) -> None:
    path = tmp_path / "gap.mcap"
    with path.open("wb") as f:
        w = Writer(f)
        w.start()
        ch = w.register_channel("/nav/state", "json", w.register_schema("s", "jsonschema", b"{}"),
                                {"sensor_names": "[]"})
        for tick in (0, 2):
            w.add_message(ch, tick, json.dumps({"tick": tick}).encode(), tick)
        w.finish()
    with pytest.raises(ValueError, match="ticks are not 0, 1, 2"):
        guidebot.read_mcap(path)


def _cli(repo: Path) -> str:
    """The `guidebot` binary: `$GUIDEBOT_CLI`, or built with cargo."""
    if os.environ.get("GUIDEBOT_CLI"):
        return os.environ["GUIDEBOT_CLI"]
    cargo = shutil.which("cargo")
    assert cargo, "set GUIDEBOT_CLI or put cargo on PATH to build the guidebot CLI"
    build = subprocess.run(
        [cargo, "build", "--release", "-p", "guidebot-cli", "--message-format=json-render-diagnostics"],
        cwd=repo, stdout=subprocess.PIPE, text=True, check=True,
    )
    for line in build.stdout.splitlines():
        msg = json.loads(line)
        if msg.get("reason") == "compiler-artifact" and msg.get("executable") and msg["target"]["name"] == "guidebot":
            return msg["executable"]
    raise AssertionError("cargo built no `guidebot` executable")


@pytest.mark.parametrize("name", ["table2-test5", "paper-sim"])
def test_read_mcap_of_a_cli_log_matches_a_direct_run(repo: Path, tmp_path: Path, name: str) -> None:
    cli = _cli(repo)
    out = tmp_path / f"{name}.mcap"
    subprocess.run([cli, "run", name, "--out", str(out)], check=True, capture_output=True, text=True)
    logged = guidebot.read_mcap(out)
    direct = guidebot.Simulation(name).run().trace
    assert logged.scenario == name
    assert_same_trace(logged, direct, log_time=True)


@pytest.mark.parametrize("world", ["table2-test5", "benches/peer/worlds/b16.yaml"], ids=["people", "lidar"])
def test_every_message_of_a_cli_log_decodes_with_the_schemas_in_the_file(
    repo: Path, tmp_path: Path, world: str
) -> None:
    """What a reader that knows nothing of guidebot does: decode every message by the schema the
    file carries — protobuf through its file descriptor set, `/nav/state` checked against its
    JSON schema — as Foxglove does. The JSON schema keeps to what Foxglove's schema reader takes:
    one type per property, no arrays of arrays."""
    from jsonschema import Draft202012Validator
    from mcap.reader import make_reader
    from mcap_protobuf.decoder import DecoderFactory

    cli = _cli(repo)
    out = tmp_path / "run.mcap"
    source = str(repo / world) if world.endswith(".yaml") else world
    subprocess.run([cli, "run", source, "--out", str(out), "--set", "duration=4"],
                   check=True, capture_output=True, text=True)
    decoded: dict[str, int] = {}
    with out.open("rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        channels = reader.get_summary().channels.values()
        protobuf = [c.topic for c in channels if c.message_encoding == "protobuf"]
        for _schema, channel, _message, proto in reader.iter_decoded_messages(topics=protobuf):
            assert proto.ByteSize() > 0 or channel.topic == "/scene/people", channel.topic
            decoded[channel.topic] = decoded.get(channel.topic, 0) + 1
    with out.open("rb") as f:
        reader = make_reader(f)
        validator = None
        for schema, channel, message in reader.iter_messages(topics=["/nav/state"]):
            if validator is None:
                assert schema.encoding == "jsonschema"
                document = json.loads(schema.data)
                Draft202012Validator.check_schema(document)
                _foxglove_takes(document, schema.name)
                validator = Draft202012Validator(document)
            validator.validate(json.loads(message.data))
            decoded[channel.topic] = decoded.get(channel.topic, 0) + 1
    ticks = decoded["/nav/state"]
    assert ticks == 400
    for topic in ["/pose/true", "/pose/estimate", "/ranges"] + (["/lidar"] if "yaml" in world else []):
        assert decoded[topic] == ticks, (topic, decoded)


def _foxglove_takes(schema: dict[str, Any], at: str) -> None:
    """Foxglove's JSON-schema reader: an object's every property has one type (boolean, string,
    number, integer, object, array), and an array's items are not arrays."""
    assert schema["type"] == "object", at
    for name, prop in schema["properties"].items():
        kind = prop["type"]
        assert kind in ("boolean", "string", "number", "integer", "object", "array"), (f"{at}.{name}", kind)
        if kind == "object":
            _foxglove_takes(prop, f"{at}.{name}")
        if kind == "array":
            item = prop["items"]["type"]
            assert item in ("boolean", "string", "number", "integer", "object"), (f"{at}.{name}", item)
            if item == "object":
                _foxglove_takes(prop["items"], f"{at}.{name}")

"""Speed of the Python binding against the Rust runner, for BENCHMARKS.md.

    python crates/guidebot-py/bench/bench.py [--repeats N] [--scenario NAME]

Needs the package installed in release mode (`maturin develop --release` or the wheel).
Reports medians over `--repeats` runs, interleaved so the machine's noise hits both sides:

- `run()`: `guidebot.Simulation(s).run()` from Python (the run, then the trace copied into
  numpy arrays and wrapped as a `Trace`) against the Rust runner alone,
  `guidebot_sim::Simulation::new(&s)?.run()`, timed in Rust in the same process and binary
  (`guidebot._guidebot._time_rust_run`). Both record the trace; both build the world.
- `step()`: a Python loop of `Simulation.step()` over the whole run, per call, against the Rust
  runner's time per tick: the difference is the per-call overhead of stepping from Python.
- `Navigator.step()`: one navigator tick from Python on a full frame (16 ranges, compass,
  encoders), per call, against the same steps of the same navigator in Rust
  (`guidebot._guidebot._time_rust_navigator`).
- `run_many`: 8 seeded runs without traces on 1 thread and on 2.
"""

from __future__ import annotations

import argparse
import math
import platform
import statistics
import time

import guidebot
from guidebot import _guidebot


def median_ms(xs: list[float]) -> float:
    return statistics.median(xs) * 1e3


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeats", type=int, default=31)
    parser.add_argument("--scenario", default="table2-test5")
    args = parser.parse_args()
    s = guidebot.Scenario.builtin(args.scenario)

    # Warm up both paths (page faults, the first import of guidebot._trace).
    guidebot.Simulation(s).run()
    _guidebot._time_rust_run(s, 1)

    python_run, rust_run, step_loop = [], [], []
    ticks = 0
    for _ in range(args.repeats):
        start = time.perf_counter()
        outcome = guidebot.Simulation(s).run()
        python_run.append(time.perf_counter() - start)
        ticks = len(outcome.trace)
        rust_run += _guidebot._time_rust_run(s, 1)
        sim = guidebot.Simulation(s)
        step = sim.step
        start = time.perf_counter()
        while step() is not None:
            pass
        step_loop.append(time.perf_counter() - start)

    nav = guidebot.Navigator.from_scenario(s)
    frame = guidebot.SensorFrame(ranges=[0.9] * 16, compass=0.1, encoders=(0, 0))
    for _ in range(100):  # past the calibration ticks
        nav.step(frame, 0.01)
    calls = 20_000
    nav_times, nav_rust = [], []
    for _ in range(max(5, args.repeats // 3)):
        nav_rust.append(_guidebot._time_rust_navigator(nav, frame, 0.01, calls))
        start = time.perf_counter()
        for _ in range(calls):
            nav.step(frame, 0.01)
        nav_times.append((time.perf_counter() - start) / calls)

    noisy = s.with_overrides({"faults.sensors.ultrasonic_noise": 0.02})
    seeds = list(range(8))
    many = {}
    for jobs in (1, 2):
        times = []
        for _ in range(3):
            start = time.perf_counter()
            guidebot.run_many(seeds, noisy, jobs=jobs)
            times.append(time.perf_counter() - start)
        many[jobs] = statistics.median(times)

    py, rust = median_ms(python_run), median_ms(rust_run)
    per_step_py = statistics.median(step_loop) / ticks * 1e6
    per_tick_rust = statistics.median(rust_run) / ticks * 1e6
    print(f"guidebot {guidebot.__version__}, Python {platform.python_version()}, {platform.machine()}")
    print(f"scenario {args.scenario}: {ticks} ticks; medians of {args.repeats} interleaved runs")
    print(f"run(): Python {py:.2f} ms, Rust runner {rust:.2f} ms, ratio {py / rust:.3f} "
          f"({(py / rust - 1) * 100:+.1f}%)")
    print(f"step(): {per_step_py:.2f} us per call from Python, Rust runner {per_tick_rust:.2f} us per tick, "
          f"overhead {per_step_py - per_tick_rust:.2f} us per call")
    nav_py, nav_rs = statistics.median(nav_times) * 1e9, statistics.median(nav_rust) * 1e9
    print(f"Navigator.step(): {nav_py:.0f} ns per call from Python, {nav_rs:.0f} ns in Rust, "
          f"overhead {nav_py - nav_rs:.0f} ns per call")
    print(f"run_many(8 runs, no trace): jobs=1 {many[1] * 1e3:.0f} ms, jobs=2 {many[2] * 1e3:.0f} ms, "
          f"speed-up {many[1] / many[2]:.2f}x")
    assert math.isfinite(py)


if __name__ == "__main__":
    main()

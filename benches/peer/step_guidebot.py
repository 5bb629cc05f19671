"""Steps a world through guidebot's Python package a fixed number of steps, one `step()` call
from Python each, and prints how long the stepping took as one JSON line: the guidebot
(Python) side of the peer benchmark.

    python step_guidebot.py worlds/b16.yaml 20000
"""

import json
import sys
import time

from step_irsim import peak_rss_kib


def main() -> int:
    if len(sys.argv) != 3:
        print("usage: step_guidebot.py WORLD STEPS", file=sys.stderr)
        return 2
    world, steps = sys.argv[1], int(sys.argv[2])
    setup = time.perf_counter()
    import guidebot

    scenario = guidebot.Scenario.load(world)
    # Long enough for every step asked for: the run must not end early.
    duration = max(scenario.duration, (steps + 1) * scenario.control_period)
    scenario = scenario.with_overrides({"duration": duration})
    sim = guidebot.Simulation(scenario, record=False)
    setup = time.perf_counter() - setup
    start = time.perf_counter()
    for _ in range(steps):
        if sim.step() is None:
            print(f"{world}: the run ended after {sim.time:.2f} s", file=sys.stderr)
            return 1
    seconds = time.perf_counter() - start
    record = {
        "engine": f"guidebot {guidebot.__version__} (Python)",
        "world": world,
        "robots": len(sim.robot_poses),
        "steps": steps,
        "seconds": seconds,
        "setup_seconds": setup,
        "peak_rss_kib": peak_rss_kib(),
        "collisions": sim.collisions,
    }
    print(json.dumps(record))
    return 0


if __name__ == "__main__":
    sys.exit(main())

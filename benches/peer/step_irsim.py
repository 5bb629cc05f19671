"""Steps an IR-SIM world headless a fixed number of steps and prints how long the stepping took
as one JSON line: the IR-SIM side of the peer benchmark. Runs under ir-sim or irsim-x (both
install the module `irsim`), whichever the interpreter's environment holds.

    python step_irsim.py worlds/b16.yaml 20000
"""

import json
import sys
import time
from importlib import metadata


def main() -> int:
    if len(sys.argv) != 3:
        print("usage: step_irsim.py WORLD.yaml STEPS", file=sys.stderr)
        return 2
    world, steps = sys.argv[1], int(sys.argv[2])
    setup = time.perf_counter()
    import irsim

    env = irsim.make(world, display=False, log_level="WARNING")
    setup = time.perf_counter() - setup
    start = time.perf_counter()
    for _ in range(steps):
        env.step()
    seconds = time.perf_counter() - start
    engine = next(
        (f"{name} {metadata.version(name)}" for name in ("irsim-x", "ir-sim") if installed(name)),
        "irsim",
    )
    record = {
        "engine": engine,
        "world": world,
        "robots": len(env.robot_list),
        "steps": steps,
        "seconds": seconds,
        "setup_seconds": setup,
        "peak_rss_kib": peak_rss_kib(),
    }
    print(json.dumps(record))
    env.end(0)
    return 0


def peak_rss_kib() -> int | None:
    """This process's peak resident memory, KiB (Linux's VmHWM), or None where unknown."""
    try:
        with open("/proc/self/status") as f:
            return next(int(line.split()[1]) for line in f if line.startswith("VmHWM:"))
    except (OSError, StopIteration, ValueError):
        return None


def installed(name: str) -> bool:
    try:
        metadata.version(name)
    except metadata.PackageNotFoundError:
        return False
    return True


if __name__ == "__main__":
    sys.exit(main())

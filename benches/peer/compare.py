"""Times guidebot against IR-SIM on the same worlds, side by side, in fresh processes.

Each repetition runs every engine on every world once, alternating engines so that a machine
getting busier or quieter shifts them all alike; each run is a fresh process that loads the
world and steps it a fixed number of steps. The table gives the median over repetitions of the
stepping rate (set-up excluded), the time per step, the peak resident memory of the process
(the process's own `VmHWM`) and guidebot's rate over each peer's, all measured in this one run.

Standard library only: `benches/peer/run` sets up the engines and calls this script.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

HERE = Path(__file__).resolve().parent
WORLDS = ["b1", "b16", "b64", "r10"]


@dataclass
class Engine:
    """A simulator to time, and how to start one run of it."""

    name: str
    command: list[str]
    is_peer: bool

    def argv(self, world: Path, steps: int) -> list[str]:
        return [*self.command, str(world), str(steps)]


@dataclass
class Sample:
    """One run: steps per second while stepping, and the process's peak RSS."""

    steps_per_s: float
    peak_rss_mib: float


def run_once(engine: Engine, world: Path, steps: int) -> Sample:
    """Starts a fresh process of `engine` on `world` and measures it."""
    env = dict(os.environ, MPLBACKEND="Agg", PYTHONWARNINGS="ignore")
    with tempfile.TemporaryFile() as errors:
        proc = subprocess.Popen(
            engine.argv(world, steps), stdout=subprocess.PIPE, stderr=errors, env=env, cwd=HERE
        )
        # Read the output, then reap the child with wait4 for its own peak RSS.
        out = proc.stdout.read()
        _, status, usage = os.wait4(proc.pid, 0)
        proc.returncode = os.waitstatus_to_exitcode(status)
        if proc.returncode != 0:
            errors.seek(0)
            err = errors.read().decode(errors="replace")
            raise RuntimeError(f"{engine.name} on {world.name} exited {proc.returncode}:\n{err}")
    lines = [line for line in out.decode().splitlines() if line.startswith("{")]
    if not lines:
        raise RuntimeError(f"{engine.name} on {world.name} printed no result:\n{out.decode()}")
    record = json.loads(lines[-1])
    if record["steps"] != steps:
        raise RuntimeError(f"{engine.name} ran {record['steps']} steps, not {steps}")
    # The worker's own VmHWM: wait4's ru_maxrss would include this Python, which the child
    # was forked from before it exec'd. Linux reports ru_maxrss in KiB, the fallback.
    peak_kib = record.get("peak_rss_kib") or usage.ru_maxrss
    return Sample(record["steps"] / record["seconds"], peak_kib / 1024)


def machine() -> str:
    cpu = platform.processor() or "unknown CPU"
    try:
        with open("/proc/cpuinfo") as f:
            cpu = next(line.split(":", 1)[1].strip() for line in f if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    return f"{os.cpu_count()} cores (nproc), {cpu}, {platform.system()} {platform.release()}"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rust", required=True, help="the step_world example binary")
    parser.add_argument("--python", help="a Python with the guidebot package installed")
    parser.add_argument("--ir-sim", help="a Python with ir-sim installed")
    parser.add_argument("--irsim-x", help="a Python with irsim-x installed")
    parser.add_argument("--worlds", default=",".join(WORLDS), help="comma-separated (default: all)")
    parser.add_argument("--steps", type=int, default=20000, help="steps per run (default 20000)")
    parser.add_argument("--peer-steps", type=int, help="steps per peer run (default: --steps)")
    parser.add_argument("--reps", type=int, default=5, help="fresh processes per engine and world")
    parser.add_argument("--json", type=Path, help="also write every sample here")
    args = parser.parse_args()

    # The runs start in this directory: make the programs' paths absolute first.
    for name in ("rust", "python", "ir_sim", "irsim_x"):
        program = getattr(args, name)
        if program and os.sep in program:
            setattr(args, name, str(Path(program).absolute()))
    engines = [Engine("guidebot (Rust)", [args.rust], False)]
    if args.python:
        engines.append(Engine("guidebot (Python)", [args.python, "step_guidebot.py"], False))
    if args.ir_sim:
        engines.append(Engine("ir-sim", [args.ir_sim, "step_irsim.py"], True))
    if args.irsim_x:
        engines.append(Engine("irsim-x", [args.irsim_x, "step_irsim.py"], True))
    worlds = [HERE / "worlds" / f"{w}.yaml" for w in args.worlds.split(",")]
    for world in worlds:
        if not world.is_file():
            parser.error(f"no world {world}")
    peer_steps = args.peer_steps or args.steps

    print(f"machine: {machine()}")
    print(f"date: {time.strftime('%Y-%m-%d')}; {args.reps} fresh processes per engine and world")
    print(f"steps per run: guidebot {args.steps}, peers {peer_steps}\n", flush=True)
    samples: dict[tuple[str, str], list[Sample]] = {}
    for rep in range(args.reps):
        for world in worlds:
            for engine in engines:
                steps = peer_steps if engine.is_peer else args.steps
                sample = run_once(engine, world, steps)
                samples.setdefault((engine.name, world.stem), []).append(sample)
                print(
                    f"  rep {rep + 1}/{args.reps} {world.stem:>4} {engine.name:<18}"
                    f" {sample.steps_per_s:>12,.0f} steps/s {sample.peak_rss_mib:7.1f} MiB",
                    file=sys.stderr,
                    flush=True,
                )
    print(flush=True)

    def rate(name: str, world: str) -> float:
        return statistics.median(s.steps_per_s for s in samples[(name, world)])

    peers = [e.name for e in engines if e.is_peer]
    header = ["world", "engine", "steps/s", "µs/step", "peak RSS"] + [f"vs {p}" for p in peers]
    print("| " + " | ".join(header) + " |")
    print("|" + "|".join(["---"] * 2 + ["---:"] * (len(header) - 2)) + "|")
    for world in worlds:
        for engine in engines:
            key = (engine.name, world.stem)
            r = rate(*key)
            rss = statistics.median(s.peak_rss_mib for s in samples[key])
            ratios = [
                "" if engine.is_peer else f"{r / rate(p, world.stem):,.0f}×" for p in peers
            ]
            row = [world.stem, engine.name, f"{r:,.0f}", f"{1e6 / r:,.2f}", f"{rss:.1f} MiB"]
            print("| " + " | ".join(row + ratios) + " |")
    if args.json:
        raw = {f"{e}/{w}": [s.__dict__ for s in v] for (e, w), v in samples.items()}
        args.json.write_text(json.dumps({"machine": machine(), "samples": raw}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())

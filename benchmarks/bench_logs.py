"""Logging costs: recording overhead, reading speed, replay --check speed, against their targets.

    PYTHONPATH=. python benchmarks/bench_logs.py [--steps 5000] [--repeats 5]

What is measured (80-65-50 in water, Euler at 8 ms, actuator 0 ramped up and down, one core):

- overhead: the same loop (set the command, step, record) with and without a Recorder, run
  alternately `repeats` times in this process; the figure is the best run of each (the least
  disturbed by other work on a shared machine), wall clock, writer open and close included.
  "Full rate" is the default Recorder: the state of EVERY step on /mujoco/state (what re-
  simulation needs), the display channels at DISPLAY_RATE Hz of simulated time. Other display
  rates are shown for comparison, down to "every step" (display channels at every step too).
- reading: LogReader.messages() over every topic of a full-rate log, decoding each message
  with protobuf, in messages per second; and LogReader.arrays() of the state stream in steps/s.
- check: `replay --check`'s re-simulation (mujoco.rollout from the logged spec, keyframe and
  controls) against the original simulation loop without logging, in steps per second.

Targets (the issue): overhead <= 15 % at full rate; reading >= 100,000 messages/s; check at
least as fast as the simulation.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from mjsoft.logs import DISPLAY_RATE, LogReader, LogWriter, Recorder
from mjsoft.logs.replay import check
from mjsoft.model import arm_mjcf
from mjsoft.reference import load_arm
from mjsoft.sim import ArmSim
from mjsoft.units import PSI

SPEC = load_arm("80-65-50")
MJCF = arm_mjcf(SPEC)


def run(steps: int, path: Path | None, **recorder_options) -> float:
    """Wall time of one run; with `path`, logged through a Recorder (open and close included)."""
    sim = ArmSim(SPEC)
    start = time.perf_counter()
    recorder = writer = None
    if path is not None:
        writer = LogWriter(path, spec=SPEC, mjcf=MJCF, command="bench")
        recorder = Recorder(sim, writer, **recorder_options)
    peak = 12 * PSI
    for k in range(steps):
        sim.data.ctrl[0] = peak * (1.0 - abs(2.0 * k / steps - 1.0))
        sim.step()
        if recorder is not None:
            recorder.record()
    if writer is not None:
        writer.close()
    return time.perf_counter() - start


def overhead(steps: int, repeats: int, folder: Path) -> None:
    configs = {
        "no logging": None,
        "state only (display channels off)": dict(display_rate=1e-9),
        f"full rate: state every step + display {DISPLAY_RATE:g} Hz (default)": {},
        "state every step + display 25 Hz": dict(display_rate=25.0),
        "state every step + display every step": dict(every=1),
    }
    best = {name: float("inf") for name in configs}
    for _ in range(repeats):
        for name, options in configs.items():
            path = None if options is None else folder / "overhead.mcap"
            best[name] = min(best[name], run(steps, path, **(options or {})))
    base = best["no logging"]
    size = (folder / "overhead.mcap").stat().st_size
    print(f"\nLogging overhead, {steps} steps ({steps * SPEC.simulation.timestep:g} s simulated), best of {repeats}:")
    print(f"  {'configuration':58s} {'us/step':>8s} {'overhead':>9s}")
    for name, wall in best.items():
        extra = "" if name == "no logging" else f"{(wall - base) / base * 100:8.1f}%"
        print(f"  {name:58s} {wall / steps * 1e6:8.1f} {extra:>9s}")
    full = best[f"full rate: state every step + display {DISPLAY_RATE:g} Hz (default)"]
    print(f"  target: full rate <= 15 %: {'MET' if (full - base) / base <= 0.15 else 'NOT MET'} "
          f"({(full - base) / base * 100:.1f} %); last log {size / 1e6:.2f} MB")


def reading(steps: int, repeats: int, folder: Path) -> None:
    path = folder / "read.mcap"
    run(steps, path)
    reader = LogReader(path)
    n_messages = sum(c.count for c in reader.channels())
    best_msgs = best_arrays = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        count = sum(1 for _ in LogReader(path).messages())
        best_msgs = min(best_msgs, time.perf_counter() - start)
        start = time.perf_counter()
        rows = len(LogReader(path).arrays("/mujoco/state")["time"])
        best_arrays = min(best_arrays, time.perf_counter() - start)
    assert count == n_messages
    rate = count / best_msgs
    print(f"\nReading a full-rate log ({count} messages, {path.stat().st_size / 1e6:.2f} MB), best of {repeats}:")
    print(f"  LogReader.messages(), every topic, decoded: {rate:,.0f} messages/s "
          f"(target >= 100,000: {'MET' if rate >= 1e5 else 'NOT MET'})")
    print(f"  LogReader.arrays('/mujoco/state'): {rows / best_arrays:,.0f} steps/s ({rows} steps in "
          f"{best_arrays * 1e3:.1f} ms)")


def resimulation(steps: int, repeats: int, folder: Path) -> None:
    path = folder / "check.mcap"
    run(steps, path)
    best_sim = best_check = float("inf")
    deviation = None
    for _ in range(repeats):
        best_sim = min(best_sim, run(steps, None))
        result = check(path)
        best_check = min(best_check, result.wall)
        deviation = result.largest
    print(f"\nreplay --check of {steps} steps, best of {repeats}:")
    print(f"  simulation without logging: {steps / best_sim:,.0f} steps/s; re-simulation: "
          f"{steps / best_check:,.0f} steps/s ({best_sim / best_check:.2f}x); largest deviation {deviation:g}")
    print(f"  target: at least as fast as the simulation: {'MET' if best_check <= best_sim else 'NOT MET'}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--steps", type=int, default=5000)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        overhead(args.steps, args.repeats, folder)
        reading(args.steps, args.repeats, folder)
        resimulation(args.steps, args.repeats, folder)


if __name__ == "__main__":
    main()

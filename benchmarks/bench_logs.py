"""Logging costs against this issue's targets: overhead, recovery of a cut log, reading, replay --check.

    PYTHONPATH=. python benchmarks/bench_logs.py [--steps 5000] [--repeats 25] [--keyframes]

What is measured (80-65-50 in water, Euler at 8 ms, actuator 0 ramped up and down, one core):

- overhead: the same loop (set the command, step, record) with and without a Recorder, in
  rounds that run every configuration once in a shuffled order; the figure is the median over
  rounds of each logged run against the unlogged run of its round, wall clock (and CPU time),
  writer open and close included. "Full rate" is the default Recorder: the controls of EVERY
  step and full states at keyframes on /mujoco/state and /mujoco/keyframe (what re-simulation
  needs), the display channels at DISPLAY_RATE Hz of simulated time. Beside it, side by side:
  states="every_step" (every step's full state too: what format 2 logged), other display rates,
  frames written with every 1 s block, mcap's public add_message path (LogWriter(fast=False)),
  and compressed chunks.
- recovery: a full-rate log cut at many offsets (and next to every chunk boundary); for each
  cut, how much simulated time the readable states are behind what the writer had reached when
  the file was that long (the end of the block in the chunk being written).
- reading: LogReader.messages() over every topic of a full-rate log, decoding each message with
  protobuf, with mjsoft's chunk parser and with mcap's public one (LogReader(fast=False)); and
  LogReader.arrays("/mujoco/state") (every step's state, re-simulated) in steps per second.
- check: `replay --check`'s re-simulation (mujoco.rollout from the logged spec, keyframes and
  controls) against the original simulation loop without logging, in steps per second.
- --keyframes: log size, time to reach the state at a random instant (Replay.rows, the log open:
  re-simulation from the keyframe before it) and --check time for keyframe intervals from 0.25 s
  to 10 s.

Targets (issue 11): overhead <= 10 % at full rate; a killed or cut log loses at most the last
1 s of simulated time. (Issue 3's: reading >= 100,000 messages/s; check at least as fast as
the simulation.)
"""

from __future__ import annotations

import argparse
import random
import tempfile
import time
from pathlib import Path

import numpy as np

from mjsoft.build.generator import arm_mjcf
from mjsoft.logs import DISPLAY_RATE, LogReader, LogWriter, Recorder
from mjsoft.logs import messages as msg
from mjsoft.logs.recorder import BLOCK_DURATION, KEYFRAME_INTERVAL
from mjsoft.logs.replay import check
from mjsoft.logs.resim import Replay
from mjsoft.sim.arm_sim import ArmSim
from mjsoft.spec.reference import load_arm
from mjsoft.spec.units import PSI

SPEC = load_arm("80-65-50")
MJCF = arm_mjcf(SPEC)
OVERHEAD_TARGET = 10.0  # % at full rate
RECOVERY_TARGET = 1.0  # s of simulated time a killed or cut log may lose


def run(steps: int, path: Path | None, writer_options: dict | None = None, **recorder_options) -> tuple[float, float]:
    """(wall, CPU) seconds of one run; with `path`, logged through a Recorder (open and close included)."""
    sim = ArmSim(SPEC)
    start, cpu = time.perf_counter(), time.process_time()
    recorder = writer = None
    if path is not None:
        writer = LogWriter(path, spec=SPEC, mjcf=MJCF, command="bench", **(writer_options or {}))
        recorder = Recorder(sim, writer, **recorder_options)
    peak = 12 * PSI
    for k in range(steps):
        sim.data.ctrl[0] = peak * (1.0 - abs(2.0 * k / steps - 1.0))
        sim.step()
        if recorder is not None:
            recorder.record()
    if writer is not None:
        writer.close()
    return time.perf_counter() - start, time.process_time() - cpu


DEFAULT = f"full rate: controls every step, keyframes {KEYFRAME_INTERVAL:g} s, display {DISPLAY_RATE:g} Hz (default)"


def overhead(steps: int, repeats: int, folder: Path) -> None:
    configs = {
        "no logging": None,
        "controls and keyframes only (display channels off)": dict(display_rate=1e-9),
        DEFAULT: {},
        "full rate, mcap's public add_message (LogWriter(fast=False))": dict(writer_options=dict(fast=False)),
        "full rate, chunks zstd-compressed": dict(writer_options=dict(compression="zstd")),
        "full rate, chunks lz4-compressed": dict(writer_options=dict(compression="lz4")),
        "full rate, display frames written with every 1 s block": dict(frame_flush=BLOCK_DURATION),
        "states='every_step' (the state of every step: format 2)": dict(states="every_step"),
        "states='every_step', display channels off": dict(states="every_step", display_rate=1e-9),
        "display 10 Hz": dict(display_rate=10.0),
        "display 25 Hz": dict(display_rate=25.0),
        "display every step": dict(every=1),
    }
    # Runs of every configuration alternate, in a shuffled order each round, and each is compared
    # with the unlogged run of its own round: on a machine shared with other work, load changes
    # within seconds and only such paired ratios are stable. The median over rounds is reported.
    rng = random.Random(0)
    walls = {name: [] for name in configs}
    cpus = {name: [] for name in configs}
    sizes = {}
    for _ in range(repeats):
        order = list(configs)
        rng.shuffle(order)
        for name in order:
            options = configs[name]
            wall, cpu = run(steps, None if options is None else folder / "overhead.mcap", **(options or {}))
            walls[name].append(wall)
            cpus[name].append(cpu)
            if options is not None:
                sizes[name] = (folder / "overhead.mcap").stat().st_size
    base_wall, base_cpu = np.array(walls["no logging"]), np.array(cpus["no logging"])
    print(f"\nLogging overhead, {steps} steps ({steps * SPEC.simulation.timestep:g} s simulated) per run, "
          f"{repeats} rounds; median over rounds of (logged / unlogged in the same round) - 1:")
    # Two more views of the same runs: the interquartile range of the paired ratios (how much
    # the machine's load moves them), and the ratio of the fastest runs (best of rounds, as
    # timeit reports: interference only ever adds time).
    print(f"  {'configuration':66s} {'us/step':>8s} {'wall':>7s} {'CPU':>7s} {'wall IQR':>13s} {'best':>7s} {'log':>8s}")
    full = None
    for name in configs:
        per_step = np.median(walls[name]) / steps * 1e6
        if name == "no logging":
            print(f"  {name:66s} {per_step:8.1f}")
            continue
        ratios = (np.array(walls[name]) / base_wall - 1) * 100
        wall, (low, high) = np.median(ratios), np.percentile(ratios, [25, 75])
        cpu = np.median(np.array(cpus[name]) / base_cpu - 1) * 100
        best = (min(walls[name]) / base_wall.min() - 1) * 100
        print(f"  {name:66s} {per_step:8.1f} {wall:6.1f}% {cpu:6.1f}% {low:5.1f}..{high:5.1f}% {best:6.1f}% "
              f"{sizes[name] / 1e6:5.2f} MB")
        if name == DEFAULT:
            full = wall
    print(f"  target: full rate <= {OVERHEAD_TARGET:g} %: {'MET' if full <= OVERHEAD_TARGET else 'NOT MET'} "
          f"({full:.1f} % wall)")


def in_loop_share(steps: int, folder: Path) -> None:
    """A second view, less sensitive to the machine's load: within one run, the time spent in
    record() against the time spent in step(), each timed around the call itself. It leaves out
    what recording costs the step through the caches, which the paired runs above include."""
    sim = ArmSim(SPEC)
    writer = LogWriter(folder / "share.mcap", spec=SPEC, mjcf=MJCF, command="bench")
    recorder = Recorder(sim, writer)
    clock, in_step, in_record = time.perf_counter, 0.0, 0.0
    peak = 12 * PSI
    for k in range(steps):
        sim.data.ctrl[0] = peak * (1.0 - abs(2.0 * k / steps - 1.0))
        a = clock()
        sim.step()
        b = clock()
        recorder.record()
        in_step, in_record = in_step + b - a, in_record + clock() - b
    start = clock()
    writer.close()
    in_record += clock() - start
    print(f"\nIn one run of {steps} steps at the default rates: step() {in_step / steps * 1e6:.1f} us, record() "
          f"{in_record / steps * 1e6:.2f} us per step (close included): {in_record / in_step * 100:.1f} % of the "
          f"simulation time")


def recovery(steps: int, folder: Path) -> None:
    """Simulated time lost by a log cut anywhere: what the writer had reached against what reads back."""
    from mcap.data_stream import ReadDataStream
    from mcap.records import Chunk

    from mjsoft.logs.mcap_fast import chunk_records

    path = folder / "recovery.mcap"
    run(steps, path)
    full = LogReader(path)
    data = path.read_bytes()
    summary = full._summary
    state_id = next(cid for cid, c in summary.channels.items() if c.topic == "/mujoco/state")
    chunks = sorted(summary.chunk_indexes, key=lambda c: c.chunk_start_offset)
    reached, latest = [], 0.0
    with open(path, "rb") as f:
        for chunk in chunks:
            f.seek(chunk.chunk_start_offset + 9)
            for item in chunk_records(Chunk.read(ReadDataStream(f))):
                if isinstance(item, tuple) and item[1] == state_id:
                    latest = max(latest, msg.MjStateBlock.FromString(item[2]).last_time)
            reached.append(latest)
    offsets = np.linspace(chunks[0].chunk_start_offset, len(data) - 1, 200).astype(int).tolist()
    offsets += [c.chunk_start_offset + d for c in chunks for d in (-1, 1)]
    cut = folder / "cut.mcap.partial"
    losses = []
    for offset in sorted(set(offsets)):
        cut.write_bytes(data[:offset])
        rows, _, last = LogReader(cut).recorded()
        inside = [k for k, c in enumerate(chunks) if c.chunk_start_offset < offset]
        writer_at = reached[inside[-1]] if inside else 0.0
        losses.append(writer_at - (last if rows else 0.0))
    worst = max(losses)
    print(f"\nA full-rate log of {steps * SPEC.simulation.timestep:g} s ({len(data) / 1e6:.2f} MB, {len(chunks)} chunks) "
          f"cut at {len(losses)} offsets: the readable states end at most {worst:.3f} s of simulated time before "
          f"what the writer had reached (median {np.median(losses):.3f} s)")
    print(f"  target: a cut or killed log loses <= {RECOVERY_TARGET:g} s of simulated time: "
          f"{'MET' if worst <= RECOVERY_TARGET + 1e-9 else 'NOT MET'} ({worst:.3f} s)")


def reading(steps: int, repeats: int, folder: Path) -> None:
    path = folder / "read.mcap"
    steps = max(steps, 25_000)  # 200 s simulated: ~8,000 messages, so that opening the file is amortized
    run(steps, path)
    count = sum(c.count for c in LogReader(path).channels())
    times = {True: [], False: []}
    arrays = []
    for _ in range(max(3, repeats // 3)):
        for fast in (True, False):
            start = time.perf_counter()
            assert sum(1 for _ in LogReader(path, fast=fast).messages()) == count
            times[fast].append(time.perf_counter() - start)
        start = time.perf_counter()
        rows = len(LogReader(path).arrays("/mujoco/state")["time"])
        arrays.append(time.perf_counter() - start)
    rate = count / float(np.median(times[True]))
    public = count / float(np.median(times[False]))
    print(f"\nReading a full-rate log ({count} messages, {path.stat().st_size / 1e6:.2f} MB), "
          f"{len(arrays)} reads (medians):")
    print(f"  LogReader.messages(), every topic, decoded: {rate:,.0f} messages/s; with mcap's public chunk parser "
          f"(fast=False): {public:,.0f} messages/s (target >= 100,000: {'MET' if rate >= 1e5 else 'NOT MET'})")
    print(f"  LogReader.arrays('/mujoco/state'), every step's state re-simulated: {rows / np.median(arrays):,.0f} "
          f"steps/s")


def resimulation(steps: int, repeats: int, folder: Path) -> None:
    path = folder / "check.mcap"
    run(steps, path)
    sims, checks, deviation, compared = [], [], 0.0, 0
    for _ in range(repeats):  # paired, as for the overhead
        sims.append(run(steps, None)[0])
        result = check(path)
        checks.append(result.wall)
        deviation, compared = max(deviation, result.largest), result.compared
    ratio = float(np.median(np.array(sims) / np.array(checks)))
    print(f"\nreplay --check of {steps} steps, {repeats} rounds (medians):")
    print(f"  simulation without logging: {steps / np.median(sims):,.0f} steps/s; re-simulation: "
          f"{steps / np.median(checks):,.0f} steps/s; re-simulation / simulation speed {ratio:.2f}x; "
          f"largest deviation at the {compared} logged states {deviation:g}")
    print(f"  target: at least as fast as the simulation: {'MET' if ratio >= 1.0 else 'NOT MET'}")


def keyframes(steps: int, repeats: int, folder: Path) -> None:
    """What the keyframe interval trades: log size against the time to reach a given instant."""
    seconds = steps * SPEC.simulation.timestep
    rng = np.random.default_rng(0)
    print(f"\nKeyframe interval, {steps}-step runs ({seconds:g} s simulated), full rate otherwise:")
    print(f"  {'interval':>9s} {'log':>9s} {'of which keyframes':>19s} {'zstd log':>9s} {'seek to a random instant':>25s} "
          f"{'--check':>9s}")
    for interval in (0.25, 0.5, 1.0, 2.0, 5.0, 10.0):
        path = folder / f"key{interval:g}.mcap"
        run(steps, path, keyframe_interval=interval)
        packed = folder / f"key{interval:g}-zstd.mcap"
        run(steps, packed, writer_options=dict(compression="zstd"), keyframe_interval=interval)
        reader = LogReader(path)
        keys = reader.inputs().keyframes
        key_bytes = sum(k.state.nbytes + 40 for k in keys)
        # The log opened and the model built once (~0.1 s, whatever the interval): then each seek
        # re-simulates from the keyframe before the instant.
        replay = Replay(reader)
        seeks = []
        for t in rng.uniform(0.0, seconds, max(repeats, 10)):
            start = time.perf_counter()
            next(replay.rows(start=t))
            seeks.append(time.perf_counter() - start)
        start = time.perf_counter()
        check(path)
        checked = time.perf_counter() - start
        print(f"  {interval:8g}s {path.stat().st_size / 1e3:7.0f}kB {key_bytes / 1e3:13.0f} kB ({len(keys):3d}) "
              f"{packed.stat().st_size / 1e3:7.0f}kB {np.median(seeks) * 1e3:10.1f} ms (max {max(seeks) * 1e3:6.1f} ms) "
              f"{checked * 1e3:7.0f}ms")


def readings(repeats: int) -> None:
    """ArmSim's readings that the recorder's display channels share, per call."""
    sim = ArmSim(SPEC)
    sim.data.ctrl[0] = 8 * PSI
    sim.step(300)
    print("\nArmSim readings on 80-65-50, best of", repeats, "x 2000 calls:")
    for name in ("segment_shapes", "base_wrench"):
        call, best = getattr(sim, name), float("inf")
        for _ in range(repeats):
            start = time.perf_counter()
            for _ in range(2000):
                call()
            best = min(best, (time.perf_counter() - start) / 2000)
        print(f"  {name}(): {best * 1e6:.1f} us")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--steps", type=int, default=5000, help="steps per run (default 5000: 40 s simulated)")
    parser.add_argument("--repeats", type=int, default=25, help="rounds of runs (default 25: on a shared VM the median needs them)")
    parser.add_argument("--keyframes", action="store_true", help="only the keyframe-interval table")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        if args.keyframes:
            keyframes(args.steps, args.repeats, folder)
            return
        overhead(args.steps, args.repeats, folder)
        in_loop_share(max(args.steps, 20_000), folder)
        recovery(max(args.steps, 2500), folder)
        reading(args.steps, args.repeats, folder)
        resimulation(args.steps, args.repeats, folder)
    readings(args.repeats)


if __name__ == "__main__":
    main()

"""How many logs an experiment will write and about how many bytes, said before it starts.

The size of a log follows from what the recorder writes per step and per display frame, which
belongs to mjsoft.logs and changes with it; so it is measured rather than modelled: two short
probe runs of the arm (held at half its rating) are logged to a temporary folder, and the
bytes per simulated second and the fixed cost per log (spec, MJCF, scene, indexes) come from the
two sizes. The probes integrate with Euler at the arm's time step: the rows a log holds per
second do not depend on the integrator, and an arm whose own integrator diverges (which the run
will report sweep by sweep) still gets an estimate. Without compression a log's size does not
depend on what the arm does, so the estimate is close (tests check 25 %); with lz4 or zstd a
still arm compresses better than a moving one, and a held probe is rougher. A sweep's log is
probed by two short sweeps of its own protocol (`measure_sweep_log_rate`): the same ramp of the
same actuators, its samples and their noise (/sweep/*, which compresses little), so that its
estimate stays close with compression too.
"""

from __future__ import annotations

import dataclasses
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from mjsoft.build.generator import arm_mjcf
from mjsoft.experiments.sweeps import SensorNoise, SweepProtocol, run_sweep
from mjsoft.logs import DISPLAY_RATE, LogWriter, Recorder
from mjsoft.sim.arm_sim import ArmSim, SimulationUnstable
from mjsoft.sim.rollout import Hold, rollout
from mjsoft.spec.arm import ArmSpec

PROBES = (0.5, 2.0)  # s of simulated time of the two probe runs


@dataclass(frozen=True)
class LogRate:
    """A log of `seconds` of simulated time takes about fixed + per_second * seconds bytes."""

    fixed: float
    per_second: float

    def bytes(self, seconds: float) -> float:
        return self.fixed + self.per_second * seconds


def measure_log_rate(spec: ArmSpec, every: int | None = None, display_rate: float = DISPLAY_RATE,
                     compression: str = "none") -> LogRate | None:
    """The log size of `spec`'s runs, recorded as `Recorder(sim, writer, every=, display_rate=)` records;
    None if even the probe diverges."""
    spec = spec.replace(simulation=dataclasses.replace(spec.simulation, integrator="euler"))
    try:
        return _probe(spec, every, display_rate, compression)
    except SimulationUnstable:
        return None


def measure_sweep_log_rate(spec: ArmSpec, segments, protocol: SweepProtocol, noise: SensorNoise, *,
                           display_rate: float = DISPLAY_RATE, compression: str = "none",
                           config: dict | None = None) -> LogRate | None:
    """The log size of sweeps of `spec` (mjsoft.experiments.sweeps.run_sweep with a writer): two
    short sweeps of `protocol`'s ramp, with its samples and `noise`; None if even they diverge."""
    spec = spec.replace(simulation=dataclasses.replace(spec.simulation, integrator="euler"))
    # The samples need a step each: the shorter probe is long enough for them.
    shortest = max(PROBES[0], 1.5 * protocol.samples * spec.simulation.timestep)
    probes = (shortest, shortest + PROBES[1] - PROBES[0])

    def run(sim, writer, seconds):
        probe = dataclasses.replace(protocol, rest_time=0.0, hold_time=0.0, down=False, ramp_time=seconds)
        run_sweep(spec, segments, probe, noise, 0, writer=writer, display_rate=display_rate, model=sim.model)

    try:
        return _probe_runs(spec, probes, compression, run, config)
    except SimulationUnstable:
        return None


def _probe(spec: ArmSpec, every: int | None, display_rate: float, compression: str) -> LogRate:
    def run(sim, writer, seconds):
        recorder = Recorder(sim, writer, every=every, display_rate=display_rate)
        rollout(sim, Hold(0.5 * sim.pressure_ratings()), seconds, recorder=recorder)

    return _probe_runs(spec, PROBES, compression, run)


def _probe_runs(spec: ArmSpec, probes: tuple[float, float], compression: str, run, config: dict | None = None
                ) -> LogRate:
    """Log run(sim, writer, seconds) for both probe lengths; the rate from the two sizes."""
    sizes = []
    with tempfile.TemporaryDirectory(prefix="mjsoft-log-probe-") as tmp:
        for k, seconds in enumerate(probes):
            sim = ArmSim(spec)
            writer = LogWriter(Path(tmp) / f"probe{k}.mcap", spec=spec, mjcf=arm_mjcf(spec), command="probe",
                               config=config, compression=compression)
            try:
                run(sim, writer, seconds)
            except BaseException:
                writer.abandon()
                raise
            sizes.append(writer.close().stat().st_size)
    per_second = max(0.0, (sizes[1] - sizes[0]) / (probes[1] - probes[0]))
    return LogRate(fixed=max(0.0, sizes[0] - per_second * probes[0]), per_second=per_second)


@dataclass(frozen=True)
class LogBudget:
    """What a run will write: `count` logs, about `bytes` in all (None: not known)."""

    count: int
    bytes: float | None

    def __str__(self) -> str:
        size = "size not known (the probe run diverged)" if self.bytes is None else f"about {human_bytes(self.bytes)}"
        return f"{self.count:,} log{'s' if self.count != 1 else ''}, {size}"


def budget(logs: list[tuple[LogRate | None, float]]) -> LogBudget:
    """The budget of logs given as (rate of their arm, simulated seconds each)."""
    if any(rate is None for rate, _ in logs):
        return LogBudget(len(logs), None)
    return LogBudget(len(logs), float(np.sum([rate.bytes(seconds) for rate, seconds in logs])))


def human_bytes(n: float) -> str:
    for unit, size in (("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if n >= size:
            return f"{n / size:.3g} {unit}"
    return f"{n:.0f} B"

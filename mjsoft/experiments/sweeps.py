"""Pressure sweeps of one segment (or of every segment together), sampled as the lab samples them.

A sweep rests at zero pressure, ramps the commanded pressure of one actuator per driven segment
from 0 to its rating (optionally holds and ramps back down: `mjsoft.sim.schedules.Ramp`), and takes
`samples` readings evenly spaced in time from the start of the ramp to the end of the schedule.
Each reading holds, for every actuator, the commanded pressure, the actual pressure (the lagged
activation) and the pressure a sensor reads (actual + a per-sweep offset + white noise, the
N(mu, sigma^2) of 001 eq. 8), and for every segment the true curvature, arc length and bending
plane and the same fitted from plate markers with motion-capture noise added.

001's input control pressure u is the sensor-read pressure: `SweepSamples.sensor`. The command
and the noiseless actual pressure are kept beside it.

What a sweep log holds (when a LogWriter is given):
    /mujoco/state, /mujoco/keyframe   the Recorder's state stream: every step's controls, full
                                      states at keyframes (re-simulation gives the rest)
    /actuators/*, /segments, /base/wrench, /tip/pose, /tf, /scene/*
                                      the Recorder's display channels, at `display_rate` Hz
    /sweep/command, /sweep/pressure, /sweep/sensor    (Pressures) at each sample instant
    /sweep/segments (true), /sweep/mocap (measured)   (Segments) at each sample instant
The /sweep/* topics are exactly the sample arrays: `samples_from_log` reads them back bit for
bit, and `samples_from_states` makes them again from the logged state stream alone.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from mjsoft.logs import DISPLAY_RATE, LogReader, LogWriter, Recorder
from mjsoft.logs import messages as msg
from mjsoft.logs.reader import LogError
from mjsoft.logs.recorder import segments_template, vector_template  # the Recorder's encoders
from mjsoft.sim.arm_sim import ArmSim, SimulationUnstable, shapes_from_sites
from mjsoft.sim.rollout import CommandTable, Hold, rollout
from mjsoft.sim.schedules import Ramp
from mjsoft.sim.sensor_noise import NO_NOISE, SensorNoise
from mjsoft.spec.arm import ArmSpec, SpecError, quantity
from mjsoft.spec.units import PSI

SAMPLE_TOPICS = {
    "/sweep/command": msg.Pressures,
    "/sweep/pressure": msg.Pressures,
    "/sweep/sensor": msg.Pressures,
    "/sweep/segments": msg.Segments,
    "/sweep/mocap": msg.Segments,
}


@dataclass(frozen=True)
class SweepProtocol:
    """What a sweep commands and when it samples. Load from a task file with spec.from_table."""

    actuator: int = dataclasses.field(default=0, metadata={"doc": "actuator driven in each swept segment"})
    peak: float = quantity("pressure", ">=0", 0.0, doc="top of the ramp; 0: the actuator's pressure rating")
    rest_time: float = quantity("time", ">=0", 1.0, doc="at zero pressure before the ramp (settling from rest)")
    ramp_time: float = quantity("time", ">0", 8.0, doc="0 -> peak (and peak -> 0 when down)")
    hold_time: float = quantity("time", ">=0", 0.0, doc="at the peak")
    down: bool = dataclasses.field(default=False, metadata={"doc": "ramp back down to 0 after the hold"})
    samples: int = dataclasses.field(default=100, metadata={"doc": "readings per sweep, evenly spaced in time"})

    def __post_init__(self):
        if not isinstance(self.actuator, int) or self.actuator < 0:
            raise SpecError(f"protocol.actuator: must be an integer >= 0, got {self.actuator!r}")
        if not isinstance(self.samples, int) or self.samples < 2:
            raise SpecError(f"protocol.samples: must be an integer >= 2, got {self.samples!r}")
        for name in ("peak", "rest_time", "hold_time"):
            if not getattr(self, name) >= 0:
                raise SpecError(f"protocol.{name}: must be >= 0, got {getattr(self, name)!r}")
        if not self.ramp_time > 0:
            raise SpecError(f"protocol.ramp_time: must be > 0 s, got {self.ramp_time!r}")

    def ramp(self, rating: float) -> Ramp:
        """The ramp of an actuator rated `rating` Pa; a peak above the rating is an error."""
        if self.peak > rating:
            raise SpecError(f"protocol.peak: {self.peak:g} Pa ({self.peak / PSI:.4g} psi) is above the actuator's "
                            f"pressure rating, {rating:g} Pa ({rating / PSI:.4g} psi)")
        peak = self.peak if self.peak > 0 else rating
        return Ramp(peak=peak, ramp_time=self.ramp_time, hold_time=self.hold_time, down=self.down,
                    rest_time=self.rest_time)

    def check(self, spec: ArmSpec, segments) -> None:
        """SpecError naming the field if this protocol cannot sweep `segments` of `spec`: an actuator
        the segment lacks, or a peak above the rating of the swept actuator."""
        for i in segments:
            if not 0 <= i < spec.n_segments:
                raise SpecError(f"segments: {spec.name} has segments 0..{spec.n_segments - 1}, got {i}")
            seg = spec.segments[i]
            if self.actuator >= seg.n_actuators:
                raise SpecError(f"protocol.actuator: segment {i} of {spec.name} has actuators "
                                f"0..{seg.n_actuators - 1}, got {self.actuator}")
            rating = seg.actuator.pressure_rating
            if self.peak > rating:
                raise SpecError(f"protocol.peak: {self.peak:g} Pa ({self.peak / PSI:.4g} psi) is above the "
                                f"{rating:g} Pa ({rating / PSI:.4g} psi) rating of segment {i} of {spec.name}")


@dataclass(frozen=True)
class SweepSamples:
    """The readings of one sweep. Arrays are (samples, actuators) or (samples, segments); SI units.

    `sensor` is the input control pressure u of 001; `curvature` the motion-capture curvature
    kappa (signed on planar segments), `*_true` the noiseless values.
    """

    time: np.ndarray
    command: np.ndarray
    pressure: np.ndarray
    sensor: np.ndarray
    curvature: np.ndarray
    arc_length: np.ndarray
    bending_plane: np.ndarray
    curvature_true: np.ndarray
    arc_length_true: np.ndarray
    bending_plane_true: np.ndarray

    def equal(self, other: "SweepSamples") -> bool:
        """Bit for bit equal (NaN-free data: array_equal is exact)."""
        return all(np.array_equal(getattr(self, f.name), getattr(other, f.name)) for f in dataclasses.fields(self))


def sample_steps(ramp: Ramp, timestep: float, samples: int) -> tuple[int, np.ndarray]:
    """Total steps of the schedule and the step index of each reading.

    Readings are evenly spaced from the start of the ramp to the end of the schedule, each at
    the nearest step (so the spacing is even to within one step; `SweepSamples.time` is exact).
    """
    total = int(round(ramp.duration / timestep))
    start = int(round(ramp.rest_time / timestep))
    steps = np.rint(np.linspace(start, total, samples)).astype(np.int64)
    if np.any(np.diff(steps) <= 0):
        raise SpecError(f"protocol.samples: {samples} readings do not fit in the {total - start} steps of the "
                        f"ramp at a {timestep * 1000:g} ms time step; use fewer samples or a longer ramp")
    return total, steps


@dataclass(frozen=True)
class _Schedule:
    """What a sweep commands at every step, and which steps it samples."""

    driven: list[int]  # model actuator index of each driven actuator
    commands: np.ndarray  # (steps + 1, driven): the command held over the step from time k dt
    sample_at: np.ndarray  # step index of each reading


def _schedule(spec: ArmSpec, sim: ArmSim, segments, protocol: SweepProtocol) -> _Schedule:
    segments = tuple(int(s) for s in segments)
    protocol.check(spec, segments)
    dt = sim.model.opt.timestep
    # One ramp per driven segment (ratings may differ between segments).
    ramps = [protocol.ramp(spec.segments[i].actuator.pressure_rating) for i in segments]
    total, at = sample_steps(ramps[0], dt, protocol.samples)
    times = np.arange(total + 1) * dt
    return _Schedule(driven=[sim.actuator_index(i, protocol.actuator) for i in segments],
                     commands=np.stack([r.commands(times) for r in ramps], axis=1), sample_at=at)


class _Readings:
    """The raw readings at the sample instants: clock, commands, actual pressures, and the plate
    centres and first-plate orientations that ArmSim.segment_shapes fits (mjsoft.sim.arm_sim.shapes_from_sites)."""

    def __init__(self, sim: ArmSim, n: int):
        self.sim = sim
        nu, nseg = sim.model.nu, sim.spec.n_segments
        self.time, self.command, self.pressure = np.empty(n), np.empty((n, nu)), np.empty((n, nu))
        self.markers = np.empty((n, len(sim.marker_sites), 3))
        self.frames = np.empty((n, nseg, 9))

    def take(self, j: int) -> None:
        """Reading j, of the sim's current state (refreshed: that of the state itself)."""
        sim = self.sim
        sim.refresh()
        d = sim.data
        self.time[j] = d.time
        self.command[j] = d.ctrl
        self.pressure[j] = d.act
        np.take(d.site_xpos, sim.marker_sites, axis=0, out=self.markers[j])
        np.take(d.site_xmat, sim.first_marker_sites, axis=0, out=self.frames[j])


def run_sweep(spec: ArmSpec, segments, protocol: SweepProtocol, noise: SensorNoise = NO_NOISE,
              rng: np.random.Generator | np.random.SeedSequence | int | None = 0, *,
              writer: LogWriter | None = None, display_rate: float = DISPLAY_RATE,
              model: mujoco.MjModel | None = None) -> SweepSamples:
    """Sweep `protocol.actuator` of each segment in `segments` together; return the readings.

    With a `writer`, the run is logged (see the module docstring): the controls of every step and
    full states at keyframes, the display channels at `display_rate` Hz of simulated time, and
    the samples. Raises SimulationUnstable (naming the quarter second in which it happened) if the
    state goes non-finite or MuJoCo warns; a log written up to then re-simulates up to the failure.
    """
    sim = ArmSim(spec, model)
    plan = _schedule(spec, sim, segments, protocol)
    recorder = None
    if writer is not None:
        for topic, cls in SAMPLE_TOPICS.items():
            writer.channel(topic, cls)
        recorder = Recorder(sim, writer, display_rate=display_rate)
    readings = _Readings(sim, protocol.samples)
    schedule = CommandTable(plan.commands, plan.driven, sim.model.nu, sim.model.opt.timestep)
    rollout(sim, schedule, steps=len(plan.commands) - 1, recorder=recorder, sample_at=plan.sample_at,
            on_sample=readings.take)
    samples = _measure(spec, readings, noise, rng)
    if writer is not None:
        write_samples(writer, samples)
    return samples


def samples_from_states(log: str | Path | LogReader, segments, protocol: SweepProtocol,
                        noise: SensorNoise = NO_NOISE,
                        rng: np.random.Generator | np.random.SeedSequence | int | None = 0) -> SweepSamples:
    """The readings of a logged sweep, taken again from its state stream alone.

    The arm is rebuilt from the log's spec.toml and the run re-simulated from the log's
    keyframes and controls (mjsoft.logs.resim); at each sample step the state is read with
    ArmSim's readings, the commands come from the protocol's schedule, and the noise is drawn
    from `rng` as `run_sweep` draws it. With the sweep's own protocol, noise and seed the result
    equals the logged samples bit for bit: the state stream (which `mjsoft replay --check`
    checks against the logged keyframes) is the record of the sweep.
    """
    from mjsoft.logs.reader import read_spec
    from mjsoft.logs.resim import Replay

    reader = log if isinstance(log, LogReader) else LogReader(log)
    spec = read_spec(reader)
    sim = ArmSim(spec)
    plan = _schedule(spec, sim, segments, protocol)
    replay = Replay(reader, model=sim.model, data=sim.data)
    if replay.inputs.rows < len(plan.commands):
        raise LogError(f"{reader.path}: {replay.inputs.rows} logged steps, the sweep has {len(plan.commands)}")
    if np.any(replay.inputs.steps[1:len(plan.commands)] != 1):
        raise LogError(f"{reader.path}: not a sweep's log (a sweep records every step once)")
    readings = _Readings(sim, protocol.samples)
    d = sim.data
    wanted = {int(k): j for j, k in enumerate(plan.sample_at)}
    for row in replay.rows():
        j = wanted.get(row)
        if j is None:
            continue
        # The command about to act at that step, as the sweep's reading saw it (the log's row
        # holds the one that drove the step into it).
        d.ctrl[:] = 0.0
        d.ctrl[plan.driven] = plan.commands[row]
        sim.refresh(force=True)
        readings.take(j)
        if j == len(wanted) - 1:
            break
    return _measure(spec, readings, noise, rng)


def _measure(spec: ArmSpec, r: _Readings, noise: SensorNoise, rng) -> SweepSamples:
    """Add sensor noise and fit the segments, true and measured, batched over samples."""
    gen = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
    # Independent streams, drawn in full whatever the bounds, so that one bound changing does not
    # shift another's draws.
    pressure_rng, marker_rng = gen.spawn(2)
    n, nu = r.pressure.shape
    offset = pressure_rng.uniform(-1.0, 1.0, nu) * noise.pressure_offset
    sensor = r.pressure + offset + pressure_rng.standard_normal((n, nu)) * noise.pressure
    # Motion capture jitters every marker in the world (camera) frame; the fit is ArmSim's.
    jitter = marker_rng.standard_normal(r.markers.shape) * noise.marker
    true = shapes_from_sites(spec, r.markers, r.frames)
    measured = shapes_from_sites(spec, r.markers + jitter, r.frames)
    return SweepSamples(time=r.time, command=r.command, pressure=r.pressure, sensor=sensor,
                        curvature=measured.curvature, arc_length=measured.arc_length,
                        bending_plane=measured.bending_plane, curvature_true=true.curvature,
                        arc_length_true=true.arc_length, bending_plane_true=true.bending_plane)


def write_samples(writer: LogWriter, s: SweepSamples) -> None:
    """The /sweep/* topics: one message per topic and sample, encoded as the Recorder encodes."""
    for topic, cls in SAMPLE_TOPICS.items():
        writer.channel(topic, cls)
    n, nu = s.command.shape
    t = s.time[:, None]
    pressures, segments = vector_template(msg.Pressures, "pressure", nu), segments_template(s.curvature.shape[1])
    columns = [pressures.encode_many(np.hstack([t, s.command])),
               pressures.encode_many(np.hstack([t, s.pressure])),
               pressures.encode_many(np.hstack([t, s.sensor])),
               segments.encode_many(np.hstack([t, s.curvature_true, s.arc_length_true, s.bending_plane_true])),
               segments.encode_many(np.hstack([t, s.curvature, s.arc_length, s.bending_plane]))]
    topics = list(SAMPLE_TOPICS)
    writer.write_many(topics * n, [c[j] for j in range(n) for c in columns],
                      np.repeat(s.time, len(topics)).tolist())


def samples_from_log(log: str | Path | LogReader) -> SweepSamples:
    """The readings of a sweep, read back from its log's /sweep/* topics (bit for bit)."""
    reader = log if isinstance(log, LogReader) else LogReader(log)
    path = reader.path
    rows: dict[str, list] = {topic: [] for topic in SAMPLE_TOPICS}
    for topic, _, m in reader.messages(topics=list(SAMPLE_TOPICS)):
        rows[topic].append(m)
    counts = {len(v) for v in rows.values()}
    if len(counts) != 1 or 0 in counts:
        raise LogError(f"{path}: not a complete sweep log (samples per topic: "
                       f"{ {k: len(v) for k, v in rows.items()} })")
    p = lambda topic: np.array([list(m.pressure) for m in rows[topic]], dtype=float)  # noqa: E731
    seg = lambda topic, name: np.array([list(getattr(m, name)) for m in rows[topic]], dtype=float)  # noqa: E731
    return SweepSamples(time=np.array([m.time for m in rows["/sweep/command"]], dtype=float),
                        command=p("/sweep/command"), pressure=p("/sweep/pressure"), sensor=p("/sweep/sensor"),
                        curvature=seg("/sweep/mocap", "curvature"), arc_length=seg("/sweep/mocap", "arc_length"),
                        bending_plane=seg("/sweep/mocap", "bending_plane"),
                        curvature_true=seg("/sweep/segments", "curvature"),
                        arc_length_true=seg("/sweep/segments", "arc_length"),
                        bending_plane_true=seg("/sweep/segments", "bending_plane"))


# --- settling: where ramp rates and holds come from ------------------------------------------


@dataclass(frozen=True)
class StepResponse:
    """Response of every segment's curvature to a pressure step on one actuator."""

    settle_5: float  # s until every segment stays within 5 % of the swept segment's change
    settle_2: float  # the same, 2 %
    overshoot: float  # peak excursion of the swept segment over its final change (1 = none)
    final: np.ndarray  # final curvature of every segment (1/m)


def step_response(spec: ArmSpec, segment: int = 0, actuator: int = 0, pressure: float | None = None,
                  duration: float = 30.0, every: int = 2) -> StepResponse:
    """Settle at zero pressure, step the command to `pressure` (default: the rating), watch."""
    sim = ArmSim(spec)
    sim.reset(settle=True)
    before = sim.curvatures()
    seg = spec.segments[segment]
    command = np.zeros(sim.n_actuators)
    command[sim.actuator_index(segment, actuator)] = seg.actuator.pressure_rating if pressure is None else pressure
    dt = sim.model.opt.timestep
    n = int(round(duration / dt / every))
    t, kappa = np.empty(n), np.empty((n, spec.n_segments))
    start = sim.time

    def read(k: int) -> None:
        t[k], kappa[k] = sim.time - start, sim.curvatures()

    rollout(sim, Hold(command), steps=n * every, sample_at=every * np.arange(1, n + 1), on_sample=read)
    final = kappa[-1]
    change = abs(final[segment] - before[segment])

    def settle(tol):
        outside = np.any(np.abs(kappa - final) > tol * change, axis=1)
        return float(t[np.flatnonzero(outside)[-1]]) if outside.any() else 0.0

    overshoot = float(np.max(np.abs(kappa[:, segment] - before[segment])) / change)
    return StepResponse(settle(0.05), settle(0.02), overshoot, final)


def ramp_tracking_error(spec: ArmSpec, segment: int, ramp_times, actuator: int = 0,
                        levels: int = 13) -> dict[float, tuple[float, float]]:
    """How far a ramp's curvature lags the quasi-static curve, for each ramp time.

    The quasi-static curve is the settled curvature at `levels` pressures; each ramp's curvature
    is compared with it at the ramp's actual pressure. Returns {ramp time: (rms, max)} in 1/m.
    """
    sim = ArmSim(spec)
    rating = spec.segments[segment].actuator.pressure_rating
    levels_p = np.linspace(0.0, rating, levels)
    static = []
    sim.reset(settle=True)
    for p in levels_p:
        sim.set_pressure(segment, actuator, p)
        sim.settle(max_time=120.0, speed=1e-5)
        static.append(sim.curvatures()[segment])
    out = {}
    for ramp_time in ramp_times:
        protocol = SweepProtocol(actuator=actuator, rest_time=2.0, ramp_time=float(ramp_time), samples=200)
        s = run_sweep(spec, [segment], protocol, NO_NOISE, 0)
        index = sim.actuator_index(segment, actuator)
        err = s.curvature_true[:, segment] - np.interp(s.pressure[:, index], levels_p, static)
        out[float(ramp_time)] = (float(np.sqrt(np.mean(err ** 2))), float(np.max(np.abs(err))))
    return out


__all__ = ["NO_NOISE", "SAMPLE_TOPICS", "SensorNoise", "SimulationUnstable", "StepResponse", "SweepProtocol",
           "SweepSamples", "ramp_tracking_error", "run_sweep", "sample_steps", "samples_from_log",
           "samples_from_states", "step_response", "write_samples"]

"""Trajectories of a three-muscle spatial arm over its workspace, sampled as 003 samples them (3.2).

A trajectory is `points` readings `interval` apart (003: 40, then 80 points). Its path is drawn
in the arm's *drive* plane: the vector D = sum_j q_j e_j of the muscles' pressures above the
lowest one (e_j the muscles' directions about the axis), which points where the arm bends and
is, to first order, proportional to the bending vector phi (cos theta, sin theta) (003's
theta, phi). Waypoints are drawn uniformly over everything the ratings reach (a hexagon in the
drive plane) and joined by a monotone cubic (PCHIP) at a random number of points apart, so
trajectories cover the configuration space, bend direction and bending angle both, at a
spread of speeds. Three muscles for two degrees of freedom leave one redundant: the least
pressurized muscle of every point sits at `min_pressure` (003's 0.5 bar), so each drive has
one pressure triple and an inverse model has one answer to learn.

The arm starts settled at the first point's command (held for `settle_time`); each point's
command is then held over its interval (a zero-order hold, what a controller deciding once per
interval sends). Reading k is taken at the start of interval k, before command k acts: the tip
in the arm frame (m), the segment's fitted shape (the datasets' fit of the plate markers) and
the actual pressures. 003's configuration is theta = the bending plane and phi = curvature x
arc length (the bending angle).

Noise (003: "white noise N(0, 0.001) ... only added to 30 % of the dataset"): a trajectory is
noisy with probability `fraction`, drawn from its own seed; a noisy trajectory's tip, theta,
phi and command get white noise of `tip`, `angle` and `pressure` standard deviation. 003 gives
0.001 without units; it is read here as a standard deviation of 0.001 in 003's own units: 1 mm
on the tip (of a 250 mm arm), 1 mrad on the angles, 0.001 bar on the pressures (a variance of
0.001 would be a 32 mm deviation on a 250 mm arm).

What a trajectory log holds (with a LogWriter): the Recorder's streams and, at each reading,
    /trajectory/command, /trajectory/pressure   (Pressures) the command about to act, the actual pressure
    /trajectory/segments                        (Segments) the fitted shape, noiseless
    /trajectory/tip                             (Position) the tip in the arm frame, noiseless
The noise is a function of the trajectory's seed: `samples_from_log` with the same seed gives
the samples back bit for bit.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np
from scipy.interpolate import PchipInterpolator

from mjsoft.logs import DISPLAY_RATE, LogReader, LogWriter, Recorder
from mjsoft.logs import messages as msg
from mjsoft.logs.reader import LogError
from mjsoft.logs.recorder import segments_template, vector_template  # the Recorder's encoders
from mjsoft.mechanics.kinematics import world_to_arm
from mjsoft.sim.arm_sim import ArmSim
from mjsoft.sim.rollout import CommandTable, rollout
from mjsoft.spec.arm import ArmSpec, SpecError, quantity, validate
from mjsoft.spec.units import PSI

SAMPLE_TOPICS = {
    "/trajectory/command": msg.Pressures,
    "/trajectory/pressure": msg.Pressures,
    "/trajectory/segments": msg.Segments,
    "/trajectory/tip": msg.Position,
}
LOOKBACK_PAD = 10  # the fewest points a trajectory may have: one lookback window of 003's models


@dataclass(frozen=True)
class TrajectoryProtocol:
    """How trajectories are drawn and sampled. Load from a task file's [protocol] with from_table."""

    points: tuple[float, ...] = quantity("", "", (40.0, 80.0),
                                         doc="readings per trajectory; trajectory k has points[k % len(points)]")
    interval: float = quantity("time", ">0", 0.1, doc="between readings; each command is held over one")
    settle_time: float = quantity("time", ">=0", 1.0, doc="the first command held before the first reading")
    min_pressure: float = quantity("pressure", ">=0", 0.5e5,
                                   doc="the least-pressurized muscle of every point (003: 0.5 bar)")
    max_pressure: float = quantity("pressure", ">=0", 0.0, doc="the most any muscle gets (0: its rating)")
    spacing: tuple[float, ...] = quantity("", "", (4.0, 16.0),
                                          doc="points between waypoints, drawn uniformly in [low, high]")
    reach: float = quantity("", ">0", 1.0, doc="fraction of the reachable drive the waypoints are drawn from")

    def __post_init__(self):
        validate(self, "protocol")
        for name, low in (("points", LOOKBACK_PAD), ("spacing", 1)):
            values = getattr(self, name)
            if any(v != int(v) or v < low for v in values):
                raise SpecError(f"protocol.{name}: whole numbers >= {low}, got {list(values)}")
            object.__setattr__(self, name, tuple(int(v) for v in values))
        if len(self.spacing) != 2 or self.spacing[0] > self.spacing[1]:
            raise SpecError(f"protocol.spacing: [low, high] with low <= high, got {list(self.spacing)}")
        if self.reach > 1:
            raise SpecError(f"protocol.reach: a fraction in (0, 1], got {self.reach:g}")

    def points_of(self, index: int) -> int:
        return self.points[index % len(self.points)]

    def check(self, spec: ArmSpec) -> None:
        """SpecError naming the field if this protocol cannot drive `spec`."""
        if spec.n_segments != 1 or spec.segments[0].layout != "spatial":
            raise SpecError(f"arm: trajectories drive one spatial segment of three muscles; {spec.name} has "
                            f"{spec.n_segments} segment(s), {spec.segments[0].layout} first")
        rating = spec.segments[0].actuator.pressure_rating
        top = self.top(spec)
        if top > rating:
            raise SpecError(f"protocol.max_pressure: {top:g} Pa is above the {rating:g} Pa rating of {spec.name}")
        if not self.min_pressure < top:
            raise SpecError(f"protocol.min_pressure: {self.min_pressure:g} Pa leaves no range below the top, "
                            f"{top:g} Pa ({top / PSI:.4g} psi)")
        steps = self.interval / spec.simulation.timestep
        if abs(steps - round(steps)) > 1e-6 or round(steps) < 1:
            raise SpecError(f"protocol.interval: {self.interval:g} s is not a whole number of {spec.name}'s "
                            f"{spec.simulation.timestep:g} s time steps")

    def top(self, spec: ArmSpec) -> float:
        return self.max_pressure if self.max_pressure > 0 else spec.segments[0].actuator.pressure_rating


@dataclass(frozen=True)
class TrajectoryNoise:
    """003's N(0, 0.001) on a fraction of the trajectories (module docstring: the units)."""

    fraction: float = quantity("", ">=0", 0.3, doc="of the trajectories that are noisy (drawn per trajectory)")
    tip: float = quantity("length", ">=0", 1e-3, doc="standard deviation on each tip coordinate")
    angle: float = quantity("", ">=0", 1e-3, doc="standard deviation on theta and phi (rad)")
    pressure: float = quantity("pressure", ">=0", 100.0, doc="standard deviation on each command (0.001 bar)")

    def __post_init__(self):
        validate(self, "noise")
        if self.fraction > 1:
            raise SpecError(f"noise.fraction: a fraction in [0, 1], got {self.fraction:g}")


NO_NOISE = TrajectoryNoise(fraction=0.0)


@dataclass(frozen=True)
class TrajectorySamples:
    """The readings of one trajectory (points, ...), SI, arm frame. `*_true` noiseless; `tip`,
    `theta`, `phi`, `command_measured` with the noise where `noisy`."""

    time: np.ndarray
    command: np.ndarray  # (points, 3) Pa: the command held from this reading to the next
    pressure: np.ndarray  # (points, 3) Pa: the actual pressures (after the supply lag)
    tip_true: np.ndarray  # (points, 3) m
    curvature_true: np.ndarray  # (points, segments) 1/m
    arc_length_true: np.ndarray
    bending_plane_true: np.ndarray
    noisy: bool
    tip: np.ndarray
    theta: np.ndarray  # (points,) rad: 003's bending direction (measured)
    phi: np.ndarray  # (points,) rad: 003's bending angle (measured)
    command_measured: np.ndarray

    @property
    def theta_true(self) -> np.ndarray:
        return self.bending_plane_true[:, 0]

    @property
    def phi_true(self) -> np.ndarray:
        return self.curvature_true[:, 0] * self.arc_length_true[:, 0]

    def equal(self, other: "TrajectorySamples") -> bool:
        return all(np.array_equal(getattr(self, f.name), getattr(other, f.name))
                   for f in dataclasses.fields(self))


# --- the path ------------------------------------------------------------------------------------


def muscle_directions(spec: ArmSpec) -> np.ndarray:
    """(3, 2) unit vectors of the muscles about the axis, arm frame (SegmentSpec.actuator_angles)."""
    angles = np.asarray(spec.segments[0].actuator_angles())
    return np.stack([np.cos(angles), np.sin(angles)], axis=-1)


def pressures_from_drive(drive, directions: np.ndarray, low: float, top: float) -> np.ndarray:
    """(..., 3) muscle pressures of drive vectors (..., 2) (Pa): the least pressurized at `low`.

    With three unit vectors at 120 degrees, D = sum_j c_j e_j for c_j = 2/3 D . e_j, and adding
    one constant to every c_j changes nothing (sum_j e_j = 0): q_j = c_j - min_k c_k is the one
    decomposition with a muscle at zero. Drives beyond the ratings are clipped muscle by muscle.
    """
    c = (2.0 / 3.0) * np.asarray(drive, dtype=float) @ directions.T
    q = c - c.min(axis=-1, keepdims=True)
    return low + np.minimum(q, top - low)


def drive_from_pressures(pressures, directions: np.ndarray) -> np.ndarray:
    """The inverse of pressures_from_drive (within the ratings): D = sum_j p_j e_j."""
    return np.asarray(pressures, dtype=float) @ directions


def _in_hexagon(points: np.ndarray, directions: np.ndarray, radius: float) -> np.ndarray:
    c = (2.0 / 3.0) * points @ directions.T
    return (c.max(axis=-1) - c.min(axis=-1)) <= radius * (1 + 1e-12)


def drive_path(points: int, spacing: tuple[int, int], radius: float, directions: np.ndarray,
               rng: np.random.Generator) -> np.ndarray:
    """(points, 2) drives: a PCHIP through waypoints uniform over the reachable hexagon of
    `radius` (Pa: the most a muscle may get above the lowest), `spacing` points apart."""
    gaps = []
    while sum(gaps) < points - 1:
        gaps.append(int(rng.integers(spacing[0], spacing[1] + 1)))
    at = np.concatenate([[0], np.cumsum(gaps)])
    way = np.empty((len(at), 2))
    filled = 0
    while filled < len(at):  # uniform over the hexagon: uniform in its circumcircle, kept inside
        r = radius * np.sqrt(rng.uniform(size=2 * len(at)))
        a = rng.uniform(0.0, 2 * math.pi, size=2 * len(at))
        cand = np.stack([r * np.cos(a), r * np.sin(a)], axis=-1)
        cand = cand[_in_hexagon(cand, directions, radius)][:len(at) - filled]
        way[filled:filled + len(cand)] = cand
        filled += len(cand)
    path = PchipInterpolator(at, way, axis=0)(np.arange(points))
    return path


def trajectory_commands(spec: ArmSpec, protocol: TrajectoryProtocol, index: int,
                        rng: np.random.Generator) -> np.ndarray:
    """(points, 3) commands of trajectory `index` (its length from the protocol)."""
    directions = muscle_directions(spec)
    low, top = protocol.min_pressure, protocol.top(spec)
    path = drive_path(protocol.points_of(index), protocol.spacing, protocol.reach * (top - low), directions, rng)
    return pressures_from_drive(path, directions, low, top)


# --- one trajectory ------------------------------------------------------------------------------


@dataclass(frozen=True)
class _Plan:
    steps: int
    table: np.ndarray  # (steps + 1, 3): the command held over each step
    sample_at: np.ndarray  # step of each reading


def _plan(spec: ArmSpec, protocol: TrajectoryProtocol, commands: np.ndarray) -> _Plan:
    dt = spec.simulation.timestep
    per = int(round(protocol.interval / dt))
    settle = int(round(protocol.settle_time / dt))
    n = len(commands)
    steps = settle + (n - 1) * per
    rows = np.concatenate([np.full(settle, 0), np.repeat(np.arange(n), per)])[:steps + 1]
    return _Plan(steps, commands[rows], settle + per * np.arange(n))


class _Readings:
    def __init__(self, sim: ArmSim, n: int):
        self.sim = sim
        nu, nseg = sim.model.nu, sim.spec.n_segments
        self.time, self.command, self.pressure = np.empty(n), np.empty((n, nu)), np.empty((n, nu))
        self.tip = np.empty((n, 3))
        self.curvature, self.arc_length, self.plane = (np.empty((n, nseg)) for _ in range(3))

    def take(self, j: int) -> None:
        sim = self.sim
        sim.refresh()
        d = sim.data
        self.time[j] = d.time
        self.command[j] = d.ctrl
        self.pressure[j] = d.act
        shapes = sim.segment_shapes()
        self.curvature[j], self.arc_length[j], self.plane[j] = shapes.curvature, shapes.arc_length, \
            shapes.bending_plane
        self.tip[j] = world_to_arm(sim.spec, sim.tip_pose()[0])


def run_trajectory(spec: ArmSpec, protocol: TrajectoryProtocol, commands: np.ndarray,
                   noise: TrajectoryNoise = NO_NOISE, rng: np.random.Generator | int | None = 0, *,
                   writer: LogWriter | None = None, display_rate: float = DISPLAY_RATE,
                   model: mujoco.MjModel | None = None) -> TrajectorySamples:
    """Drive `spec` through `commands` (points, 3) as the protocol says; the readings (module docstring).

    Raises SimulationUnstable naming the quarter second in which the state went bad.
    """
    protocol.check(spec)
    sim = ArmSim(spec, model)
    plan = _plan(spec, protocol, np.asarray(commands, dtype=float))
    recorder = None
    if writer is not None:
        for topic, cls in SAMPLE_TOPICS.items():
            writer.channel(topic, cls)
        recorder = Recorder(sim, writer, display_rate=display_rate)
    readings = _Readings(sim, len(plan.sample_at))
    table = CommandTable(plan.table, range(sim.model.nu), sim.model.nu, sim.model.opt.timestep)
    rollout(sim, table, steps=plan.steps, recorder=recorder, sample_at=plan.sample_at, on_sample=readings.take)
    if writer is not None:
        write_samples(writer, readings)
    return measure(readings.time, readings.command, readings.pressure, readings.tip, readings.curvature,
                   readings.arc_length, readings.plane, noise, rng)


def measure(time, command, pressure, tip, curvature, arc_length, plane, noise: TrajectoryNoise,
            rng) -> TrajectorySamples:
    """The samples with 003's noise on a `noise.fraction` of trajectories (the draw is the first of `rng`)."""
    gen = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
    noisy = bool(gen.uniform() < noise.fraction)
    n = len(time)
    # Drawn in full whether or not the trajectory is noisy, so the noise of one trajectory does not
    # depend on another's draw.
    tip_noise, angle_noise, command_noise = gen.standard_normal((n, 3)), gen.standard_normal((n, 2)), \
        gen.standard_normal(command.shape)
    theta, phi = plane[:, 0], curvature[:, 0] * arc_length[:, 0]
    scale = 1.0 if noisy else 0.0
    return TrajectorySamples(
        time=time, command=command, pressure=pressure, tip_true=tip, curvature_true=curvature,
        arc_length_true=arc_length, bending_plane_true=plane, noisy=noisy,
        tip=tip + scale * noise.tip * tip_noise, theta=theta + scale * noise.angle * angle_noise[:, 0],
        phi=phi + scale * noise.angle * angle_noise[:, 1],
        command_measured=command + scale * noise.pressure * command_noise)


def write_samples(writer: LogWriter, r: _Readings) -> None:
    """The /trajectory/* topics, one message per topic and reading."""
    n, nu = r.command.shape
    nseg = r.curvature.shape[1]
    t = r.time[:, None]
    pressures = vector_template(msg.Pressures, "pressure", nu)
    columns = [pressures.encode_many(np.hstack([t, r.command])), pressures.encode_many(np.hstack([t, r.pressure])),
               segments_template(nseg).encode_many(np.hstack([t, r.curvature, r.arc_length, r.plane])),
               vector_template(msg.Position, "position", 3).encode_many(np.hstack([t, r.tip]))]
    topics = list(SAMPLE_TOPICS)
    writer.write_many(topics * n, [c[j] for j in range(n) for c in columns], np.repeat(r.time, len(topics)).tolist())


def samples_from_log(path: str | Path, noise: TrajectoryNoise = NO_NOISE,
                     rng: np.random.Generator | int | None = 0) -> TrajectorySamples:
    """A trajectory's samples from its log's /trajectory/* topics, the noise drawn again from `rng`."""
    rows: dict[str, list] = {topic: [] for topic in SAMPLE_TOPICS}
    for topic, _, m in LogReader(path).messages(topics=list(SAMPLE_TOPICS)):
        rows[topic].append(m)
    counts = {len(v) for v in rows.values()}
    if len(counts) != 1 or 0 in counts:
        raise LogError(f"{path}: not a complete trajectory log (readings per topic: "
                       f"{ {k: len(v) for k, v in rows.items()} })")

    def values(topic, name):
        return np.array([list(getattr(m, name)) for m in rows[topic]], dtype=float)

    seg = "/trajectory/segments"
    return measure(np.array([m.time for m in rows["/trajectory/command"]], dtype=float),
                   values("/trajectory/command", "pressure"), values("/trajectory/pressure", "pressure"),
                   values("/trajectory/tip", "position"), values(seg, "curvature"), values(seg, "arc_length"),
                   values(seg, "bending_plane"), noise, rng)


__all__ = ["NO_NOISE", "SAMPLE_TOPICS", "TrajectoryNoise", "TrajectoryProtocol", "TrajectorySamples",
           "drive_from_pressures", "drive_path", "measure", "muscle_directions", "pressures_from_drive",
           "run_trajectory", "samples_from_log", "trajectory_commands"]

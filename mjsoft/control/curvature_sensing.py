"""Each segment's curvature from its strain gauges, calibrated by one sweep (beyond 001).

001 calibrates once per arm with the OptiTrack and then controls on pressures alone; its
conclusion proposes soft sensors on each link so that curvature feedback no longer needs the
OptiTrack. Here the OptiTrack is used once, to calibrate the gauges (mjsoft.sim.strain_gauges),
and the controllers then read curvature from the gauges alone.

The estimator (`CurvatureEstimator`) has two stages, both fitted by least squares on one sweep:

1. each gauge's reading -> the strain of its side: a polynomial per sensor (it absorbs the
   sensor's gauge-factor error, its mount offset and the nonlinearity of dR/R0);
2. the two sides of a segment -> its curvature by the geometry of an arc: sides at +-o from the
   centre line of a segment of arc length s and curvature kappa have lengths s (1 -+ kappa o),
   so with side strains e_a (at +o) and e_b (at -o)

       kappa_g = (e_b - e_a) / ((2 + e_a + e_b) o)

   whatever the segment's shortening; then a polynomial per segment in kappa_g (it absorbs what
   the plate chain differs from an arc: a side is the fibre its fixed tendon measures, so
   kappa_g is the turning angle over the length, theta / d per interval, while the arc fitted
   through the plate centres has 2 tan(theta / 2) / d).

The calibration sweep (`calibration_sweep`): from rest, every segment's actuator 0 ramped to
its rating and back, then actuator 1 the same (each ramp `ramp_time`), so every sensor sees its
whole range once stretching and once relaxing (the up and down ramps put the lag and the
hysteresis on both sides of the fit). The reference is the motion capture of
mjsoft.control.hardware (plate markers with 0.15 mm noise, fitted as the datasets fit them):
its curvature and arc length give each side's reference strain for stage 1, its curvature the
target of stage 2. Every sweep is logged when given a writer, and seeded.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import mujoco
import numpy as np

from mjsoft.build.layout import actuator_xy
from mjsoft.errors import UsageError
from mjsoft.sim.arm_sim import ArmSim, shapes_from_sites
from mjsoft.sim.rollout import CommandTable, rollout
from mjsoft.sim.schedules import Ramp
from mjsoft.sim.sensor_noise import SensorNoise
from mjsoft.sim.strain_gauges import GaugeUnits, StrainGauges, StrainGaugeSpec
from mjsoft.spec.arm import ArmSpec, quantity, validate


@dataclass(frozen=True)
class CalibrationProtocol:
    """The calibration sweep (see the module notes) and the estimator's polynomial orders."""

    rest_time: float = quantity("time", ">=0", 1.0, doc="at zero pressure before the first ramp")
    ramp_time: float = quantity("time", ">0", 8.0, doc="each ramp, 0 -> rating and rating -> 0")
    strain_order: int = 3  # reading -> strain, per sensor
    curvature_order: int = 3  # kappa_g -> kappa, per segment

    def __post_init__(self):
        validate(self, "calibration")
        for name in ("strain_order", "curvature_order"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or not 1 <= value <= 6:
                raise UsageError(f"calibration.{name}: an integer from 1 to 6, got {value!r}")

    @property
    def duration(self) -> float:
        return self.rest_time + 4.0 * self.ramp_time


@dataclass(frozen=True)
class GaugeSweep:
    """What a calibration sweep read, at each readout sample (rows): SI, model / segment order."""

    time: np.ndarray  # (n,) s
    readings: np.ndarray  # (n, actuators) dR/R0
    kappa: np.ndarray  # (n, segments) motion-capture curvature (1/m)
    arc_length: np.ndarray  # (n, segments) motion-capture arc length (m)
    kappa_true: np.ndarray  # (n, segments) the simulator's noiseless fit
    strain_true: np.ndarray  # (n, actuators) the sides' strain from the geometry


@dataclass(frozen=True)
class CurvatureEstimator:
    """kappa per segment from dR/R0 per gauge (see the module notes); arrays in model order."""

    strain_poly: np.ndarray  # (actuators, strain_order + 1): strain = sum_j c_j r^j
    curvature_poly: np.ndarray  # (segments, curvature_order + 1): kappa = sum_j c_j kappa_g^j
    pairs: np.ndarray  # (segments, 2): model indices of the gauges at +o and at -o
    offsets: np.ndarray  # (segments,) o (m)

    def strains(self, readings) -> np.ndarray:
        r = np.asarray(readings, dtype=float)
        return _poly(self.strain_poly, r)

    def geometric(self, readings) -> np.ndarray:
        e = self.strains(readings)
        ea, eb = e[..., self.pairs[:, 0]], e[..., self.pairs[:, 1]]
        return (eb - ea) / ((2.0 + ea + eb) * self.offsets)

    def curvature(self, readings) -> np.ndarray:
        """(..., segments) 1/m from (..., actuators) readings."""
        return _poly(self.curvature_poly, self.geometric(readings))

    def to_json(self) -> dict:
        return {k: np.asarray(getattr(self, k)).tolist() for k in ("strain_poly", "curvature_poly", "pairs", "offsets")}

    @classmethod
    def from_json(cls, d: dict) -> "CurvatureEstimator":
        return cls(strain_poly=np.array(d["strain_poly"], dtype=float),
                   curvature_poly=np.array(d["curvature_poly"], dtype=float),
                   pairs=np.array(d["pairs"], dtype=int), offsets=np.array(d["offsets"], dtype=float))


def _poly(coefficients: np.ndarray, x: np.ndarray) -> np.ndarray:
    """sum_j c[i, j] x[..., i]^j for every column i (Horner)."""
    out = np.zeros_like(x)
    for j in range(coefficients.shape[1] - 1, -1, -1):
        out = out * x + coefficients[:, j]
    return out


def _fit(x: np.ndarray, y: np.ndarray, order: int) -> np.ndarray:
    """Least-squares polynomial coefficients (lowest first) of y on x, per column."""
    return np.stack([np.polynomial.polynomial.polyfit(x[:, i], y[:, i], order) for i in range(x.shape[1])])


def gauge_geometry(spec: ArmSpec, sim: ArmSim) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(pairs, offsets, x of every actuator): which gauges face each other, at what offset."""
    if not all(s.layout == "planar" for s in spec.segments):
        raise UsageError(f"{spec.name}: the curvature estimator reads planar (two-actuator) segments; "
                         f"the spatial arm's three chambers are not built")
    pairs, offsets, x = [], [], np.zeros(sim.n_actuators)
    for i, seg in enumerate(spec.segments):
        xy = actuator_xy(seg)
        index = [sim.actuator_index(i, k) for k in range(seg.n_actuators)]
        x[index] = xy[:, 0]
        order = np.argsort(-xy[:, 0])  # +o first
        pairs.append([index[order[0]], index[order[1]]])
        offsets.append(seg.offset)
    return np.array(pairs), np.array(offsets), x


def fit_estimator(spec: ArmSpec, sweep: GaugeSweep, protocol: CalibrationProtocol = CalibrationProtocol(),
                  sim: ArmSim | None = None) -> CurvatureEstimator:
    """The estimator fitted on one calibration sweep (its motion-capture reference, never the truth)."""
    sim = sim if sim is not None else ArmSim(spec)
    pairs, offsets, x = gauge_geometry(spec, sim)
    rest = sim.tendon_rest_lengths()
    segment_of = np.empty(sim.n_actuators, dtype=int)
    for i, (a, b) in enumerate(pairs):
        segment_of[[a, b]] = i
    # Each side's reference strain from the motion capture's arc: length s (1 - kappa x).
    s, k = sweep.arc_length[:, segment_of], sweep.kappa[:, segment_of]
    reference = s * (1.0 - k * x) / rest - 1.0
    strain_poly = _fit(sweep.readings, reference, protocol.strain_order)
    partial = CurvatureEstimator(strain_poly, np.tile([0.0, 1.0] + [0.0] * (protocol.curvature_order - 1),
                                                      (len(pairs), 1)), pairs, offsets)
    curvature_poly = _fit(partial.geometric(sweep.readings), sweep.kappa, protocol.curvature_order)
    return dataclasses.replace(partial, curvature_poly=curvature_poly)


def calibration_commands(spec: ArmSpec, sim: ArmSim, protocol: CalibrationProtocol) -> np.ndarray:
    """(steps + 1, actuators) the sweep's command at every step (model order)."""
    dt = sim.model.opt.timestep
    steps = int(round(protocol.duration / dt))
    times = np.arange(steps + 1) * dt
    commands = np.zeros((steps + 1, sim.n_actuators))
    for side in range(2):
        start = protocol.rest_time + 2.0 * side * protocol.ramp_time
        for i, seg in enumerate(spec.segments):
            ramp = Ramp(peak=seg.actuator.pressure_rating, ramp_time=protocol.ramp_time, down=True, rest_time=start)
            commands[:, sim.actuator_index(i, side)] = ramp.commands(times)
    return commands


def calibration_sweep(spec: ArmSpec, gauge: StrainGaugeSpec, units: GaugeUnits, seed=0,
                      protocol: CalibrationProtocol = CalibrationProtocol(), *, marker_noise: float | None = None,
                      writer=None, model: mujoco.MjModel | None = None) -> GaugeSweep:
    """Run the sweep (module notes) on the gauged arm; the gauges and motion capture at each readout sample.

    seed: the run's noise (gauges and markers, two independent streams). marker_noise: std of each
    marker coordinate (default: the controllers' motion capture, mjsoft.control.hardware). With a
    `writer` (mjsoft.logs.LogWriter) the run is logged: the Recorder's streams (re-simulation) and
    /gauges/reading, /gauges/mocap at each sample.
    """
    from mjsoft.logs import Recorder

    if marker_noise is None:
        from mjsoft.control.hardware import DATASET_NOISE

        marker_noise = DATASET_NOISE.marker
    SensorNoise(marker=marker_noise)  # the same check as every marker noise
    sim = ArmSim(spec, model)
    gauge_rng, marker_rng = np.random.default_rng(seed).spawn(2)
    gauges = StrainGauges(sim, gauge, units, gauge_rng)
    commands = calibration_commands(spec, sim, protocol)
    rows: list[tuple] = []
    d = sim.data

    def take(_: int) -> None:
        previous = gauges.channels.latest
        latest = gauges.update()  # refreshes the positions of this instant
        if latest is not None and latest is not previous:
            rows.append((latest[0], latest[1], d.site_xpos[sim.marker_sites].copy(),
                         d.site_xmat[sim.first_marker_sites].copy(), gauges.strains()))

    recorder = Recorder(sim, writer) if writer is not None else None
    steps = len(commands) - 1
    rollout(sim, CommandTable(commands, range(sim.n_actuators), sim.n_actuators, sim.model.opt.timestep),
            steps=steps, recorder=recorder, sample_at=range(steps + 1), on_sample=take)
    time = np.array([r[0] for r in rows])
    readings = np.array([r[1] for r in rows])
    markers, frames = np.array([r[2] for r in rows]), np.array([r[3] for r in rows])
    jitter = marker_rng.standard_normal(markers.shape) * marker_noise
    measured = shapes_from_sites(spec, markers + jitter, frames)
    true = shapes_from_sites(spec, markers, frames, arc_lengths=False)
    sweep = GaugeSweep(time=time, readings=readings, kappa=measured.curvature, arc_length=measured.arc_length,
                       kappa_true=true.curvature, strain_true=np.array([r[4] for r in rows]))
    if writer is not None:
        write_sweep(writer, sweep)
    return sweep


def write_sweep(writer, sweep: GaugeSweep) -> None:
    """/gauges/reading (StrainGauges) and /gauges/mocap (Segments) at every sample of a sweep."""
    from mjsoft.logs import messages as msg

    writer.channel("/gauges/reading", msg.StrainGauges)
    writer.channel("/gauges/mocap", msg.Segments)
    topics, datas, times = [], [], []
    for j, t in enumerate(sweep.time):
        t = float(t)
        topics += ["/gauges/reading", "/gauges/mocap"]
        datas += [msg.StrainGauges(time=t, reading=sweep.readings[j].tolist()).SerializeToString(),
                  msg.Segments(time=t, curvature=sweep.kappa[j].tolist(),
                               arc_length=sweep.arc_length[j].tolist()).SerializeToString()]
        times += [t, t]
    writer.write_many(topics, datas, times)


@dataclass(frozen=True)
class GaugeCalibration:
    """A calibrated gauge set: the sensors, the estimator, and how well it fitted its own sweep."""

    gauge: StrainGaugeSpec
    units_seed: int
    estimator: CurvatureEstimator
    fit_rms: np.ndarray  # (segments,) RMS of kappa_hat - motion-capture kappa on the sweep (1/m)
    protocol: CalibrationProtocol = CalibrationProtocol()

    def describe(self) -> dict:
        return {"gauge": self.gauge.describe(), "units_seed": self.units_seed, "fit_rms": self.fit_rms.tolist(),
                "protocol": dataclasses.asdict(self.protocol), "estimator": self.estimator.to_json()}

    def units(self, n: int) -> GaugeUnits:
        return GaugeUnits.draw(self.gauge, n, self.units_seed)

    @classmethod
    def from_json(cls, d: dict) -> "GaugeCalibration":
        """The calibration `describe()` wrote (extra keys ignored)."""
        return cls(gauge=StrainGaugeSpec(**d["gauge"]), units_seed=int(d["units_seed"]),
                   estimator=CurvatureEstimator.from_json(d["estimator"]), fit_rms=np.array(d["fit_rms"], dtype=float),
                   protocol=CalibrationProtocol(**d["protocol"]))


def calibrate(spec: ArmSpec, gauge: StrainGaugeSpec, units_seed: int = 0, seed=0,
              protocol: CalibrationProtocol = CalibrationProtocol(), *, writer=None,
              model: mujoco.MjModel | None = None) -> GaugeCalibration:
    """One calibration sweep of the arm's gauges (units drawn from `units_seed`), the estimator fitted on it."""
    sim = ArmSim(spec, model)
    units = GaugeUnits.draw(gauge, sim.n_actuators, units_seed)
    sweep = calibration_sweep(spec, gauge, units, seed, protocol, writer=writer, model=sim.model)
    estimator = fit_estimator(spec, sweep, protocol, sim)
    rms = np.sqrt(np.mean((estimator.curvature(sweep.readings) - sweep.kappa) ** 2, axis=0))
    return GaugeCalibration(gauge=gauge, units_seed=units_seed, estimator=estimator, fit_rms=rms, protocol=protocol)


class GaugeCurvature:
    """A controller's curvature sensor made of gauges and an estimator (the interface of
    mjsoft.control.hardware.MotionCapture: `observe(time)` -> (sample time, kappa) or None).

    The readout is taken to run on the arm's own board: a sample is seen at the step it is taken
    (no transport latency; the sensors' own lag is in the gauge model).
    """

    def __init__(self, sim: ArmSim, calibration: GaugeCalibration, rng: np.random.Generator):
        self.calibration = calibration
        self.gauges = StrainGauges(sim, calibration.gauge, calibration.units(sim.n_actuators), rng)
        self._sample = None
        self._delivered: tuple[float, np.ndarray] | None = None

    def observe(self, time: float) -> tuple[float, np.ndarray] | None:
        latest = self.gauges.update()
        if latest is not None and latest is not self._sample:
            self._sample = latest
            self._delivered = (latest[0], self.calibration.estimator.curvature(latest[1]))
        return self._delivered

    @property
    def readings(self) -> np.ndarray | None:
        """The newest readout sample's dR/R0 per gauge (None before the first)."""
        return None if self._sample is None else self._sample[1]


__all__ = ["CalibrationProtocol", "CurvatureEstimator", "GaugeCalibration", "GaugeCurvature", "GaugeSweep",
           "calibrate", "calibration_commands", "calibration_sweep", "fit_estimator", "gauge_geometry", "write_sweep"]

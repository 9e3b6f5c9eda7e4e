"""What the controllers read and drive: the lab's pressure sensors, motion capture and valve board.

001 (section IV-A) gives the hardware and little of its timing: a diaphragm pump feeding every
actuator, solenoid valves that inflate, vent or hold each one, Honeywell Basic ABP pressure
sensors, an Arduino running the board, MATLAB between the board and an OptiTrack system whose
retroreflective markers give the curvature. `Hardware` holds the numbers that paper leaves out,
each with where it comes from:

    pressure sensors   the datasets' noise (mjsoft.experiments.sweeps.SensorNoise, tasks/experiment*.toml):
                       white noise of 0.036 psi and a per-run, per-sensor offset within +-0.05 psi
    motion capture     marker noise 0.15 mm (the datasets'); capture rate 120 Hz (assumed: an
                       OptiTrack camera's default frame rate; 001 gives none); latency 30 ms
                       (assumed: exposure and Motive's processing, streaming, and MATLAB's loop)
    valve board        decides every `valve_period` (assumed 8 ms, one step of the reference
                       arms: the Arduino's loop is faster than the simulation resolves); the pump
                       is limited to the pressure rating (001: "the actuator upper bound pressure
                       ratings are known") and its speed set so that an inflating actuator is fed
                       at most `supply_margin` above its target (001: "the Arduino controls the
                       pump speed"; the margin is assumed)

Only the controllers that use motion capture (curvature feedback, the calibration) get
curvatures; the others see pressures alone, as 001's controller does once calibrated.
Everything random is drawn from one seed per run: the same seed gives the same readings.
"""

from __future__ import annotations

import dataclasses
from collections import deque
from dataclasses import dataclass

import numpy as np

from mjsoft.mechanics.kinematics import world_to_arm
from mjsoft.sim.arm_sim import ArmSim, shapes_from_sites
from mjsoft.sim.sensor_noise import SensorNoise
from mjsoft.spec.arm import SpecError, from_table, quantity, validate
from mjsoft.spec.units import PSI

# The datasets' sensors (tasks/experiment1.toml, experiment2.toml [noise]).
DATASET_NOISE = SensorNoise(marker=0.15e-3, pressure=0.036 * PSI, pressure_offset=0.05 * PSI)

# Times are compared with this slack: a schedule on a grid of 1/120 s must not miss an instant
# that lands a rounding error after a step.
_EPS = 1e-9


@dataclass(frozen=True)
class Hardware:
    """The sensors' noise and the timing of motion capture and the valve board (see the module notes)."""

    noise: SensorNoise = DATASET_NOISE
    capture_rate: float = quantity("frequency", ">0", 120.0, doc="motion-capture frames per second (assumed)")
    capture_latency: float = quantity("time", ">=0", 0.030,
                                      doc="from a frame's capture to the controller seeing it (assumed)")
    valve_period: float = quantity("time", ">0", 0.008, doc="the valve board's decision period (assumed)")
    supply_margin: float = quantity("pressure", ">0", 0.5 * PSI,
                                    doc="an inflating actuator is fed at most this much above its target "
                                        "(pump speed; the rating or more: the pump at full speed)")

    def __post_init__(self):
        if not isinstance(self.noise, SensorNoise):
            raise SpecError(f"hardware.noise: expected SensorNoise, got {type(self.noise).__name__}")
        validate(self, "hardware")

    @classmethod
    def from_table(cls, table: dict | None, noise: dict | None = None, path: str = "hardware") -> "Hardware":
        """From a task file's [hardware] and [noise] tables (either may be missing: the defaults)."""
        table = dict(table or {})
        if "noise" in table:
            raise SpecError(f"{path}.noise: give the sensor noise in its own [noise] table")
        hw = from_table(cls, table, path)
        if noise is not None:
            hw = dataclasses.replace(hw, noise=from_table(SensorNoise, noise, "noise"))
        return hw

    def describe(self) -> dict:
        return {**{f.name: getattr(self, f.name) for f in dataclasses.fields(self) if f.name != "noise"},
                "noise": dataclasses.asdict(self.noise)}


@dataclass(frozen=True)
class Readings:
    """One observation of a controlled arm: what a controller may read, and what the valves hold.

    pressure: each actuator's sensor reading (Pa, model order), noise included. curvature: the
    newest motion-capture frame that has reached the controller (1/m per segment, signed on
    planar segments), or the newest estimate from the arm's strain gauges for a controller
    that reads those, None for a controller without a curvature sensor or before the first
    frame arrives; curvature_time: when that frame was captured (s); tip: the motion-capture
    frame's tip marker (m, arm frame) for a controller that tracks the tip (None otherwise).
    held: the actual pressure of every actuator, which a closed valve keeps: the valve board's
    (mjsoft.control.valves) way to express "hold" to the simulator, never read by a control law.
    gauges: the strain gauges' newest dR/R0 (model order), for the log, when the curvature comes
    from them.
    """

    time: float
    pressure: np.ndarray
    held: np.ndarray
    curvature: np.ndarray | None = None
    curvature_time: float | None = None
    tip: np.ndarray | None = None  # the tip marker of the mocap frame (m, arm frame), when captured
    gauges: np.ndarray | None = None


class PressureSensors:
    """One pressure sensor per actuator: actual pressure + a per-run offset + white noise."""

    def __init__(self, noise: SensorNoise, n: int, rng: np.random.Generator):
        self.noise, self.rng = noise, rng
        # Drawn in full whatever the bounds, so that changing one bound does not shift the others.
        self.offset = rng.uniform(-1.0, 1.0, n) * noise.pressure_offset

    def read(self, actual: np.ndarray) -> np.ndarray:
        return actual + self.offset + self.rng.standard_normal(actual.shape) * self.noise.pressure


class MotionCapture:
    """Frames of plate markers at the capture rate, jittered, delivered after the latency.

    A frame is taken at the first observation at or after each instant of the capture grid
    (k / capture_rate), so on a simulation whose step is longer than the capture period the
    frames come once per step: 120 Hz on the reference arms' 8 ms step is 125 Hz less a frame
    in 25. The newest frame at least `latency` old is the one delivered; its curvature is fitted
    (mjsoft.sim.arm_sim.shapes_from_sites, the datasets' fit; arc lengths are not needed) only
    when it is delivered.

    With `tip`, each frame also holds a marker on the tip (jittered alike, from a generator of
    its own so the plate markers' draws are those of a capture without it), delivered with the
    frame as `tip` (m, arm frame; None before the first frame arrives).
    """

    def __init__(self, sim: ArmSim, hardware: Hardware, rng: np.random.Generator, tip: bool = False):
        self.sim, self.rng = sim, rng
        self.period, self.latency = 1.0 / hardware.capture_rate, hardware.capture_latency
        self.marker = hardware.noise.marker
        self._frames: deque = deque()  # (capture time, markers, first-plate frames, tip), oldest first
        self._next = 0.0
        self._delivered: tuple[float, np.ndarray] | None = None
        self._tip_rng = rng.spawn(1)[0] if tip else None
        self.tip: np.ndarray | None = None

    def observe(self, time: float) -> tuple[float, np.ndarray] | None:
        """Capture a frame if one is due; (capture time, curvature) of the newest delivered frame."""
        if time + _EPS >= self._next:
            d = self.sim.data
            markers = d.site_xpos[self.sim.marker_sites]
            markers = markers + self.rng.standard_normal(markers.shape) * self.marker
            tip = None
            if self._tip_rng is not None:
                tip = self.sim.tip_pose()[0] + self._tip_rng.standard_normal(3) * self.marker
            self._frames.append((time, markers, d.site_xmat[self.sim.first_marker_sites].copy(), tip))
            self._next = (np.floor(time / self.period + _EPS) + 1.0) * self.period
        newest = None
        while self._frames and self._frames[0][0] + self.latency <= time + _EPS:
            newest = self._frames.popleft()
        if newest is not None:
            captured, markers, frames, tip = newest
            self._delivered = (captured, shapes_from_sites(self.sim.spec, markers, frames, arc_lengths=False).curvature)
            if tip is not None:
                self.tip = world_to_arm(self.sim.spec, tip)
        return self._delivered


class Sensors:
    """The sensors of one controlled run: pressures always, and a curvature sensor when asked for.

    mocap: motion capture (`MotionCapture`); `tip`: motion capture with a tip marker (delivered
    as Readings.tip, its curvature the one read). curvature: instead, a
    factory (sim, rng) -> any sensor with MotionCapture's `observe(time)` (the arm's own strain
    gauges: mjsoft.control.curvature_sensing.GaugeCurvature); its `readings`, if it has them,
    are kept on the Readings as `gauges`. Each sensor draws from its own child of `seed`.
    """

    def __init__(self, sim: ArmSim, hardware: Hardware, mocap: bool, seed, curvature=None, tip: bool = False):
        if (mocap or tip) and curvature is not None:
            raise ValueError("Sensors: motion capture or another curvature sensor, not both")
        pressure_rng, mocap_rng, curvature_rng = np.random.default_rng(seed).spawn(3)
        self.sim = sim
        self.pressures = PressureSensors(hardware.noise, sim.n_actuators, pressure_rng)
        self.mocap = MotionCapture(sim, hardware, mocap_rng, tip=tip) if mocap or tip else None
        self.curvature = curvature(sim, curvature_rng) if curvature is not None else self.mocap

    def read(self) -> Readings:
        sim = self.sim
        sim.refresh()  # positions of this instant (mj_step leaves them at the previous one)
        t, actual = sim.time, np.array(sim.data.act)
        frame = self.curvature.observe(t) if self.curvature is not None else None
        gauges = getattr(self.curvature, "readings", None) if self.curvature is not self.mocap else None
        return Readings(time=t, pressure=self.pressures.read(actual), held=actual,
                        curvature=None if frame is None else frame[1],
                        curvature_time=None if frame is None else frame[0], gauges=gauges,
                        tip=None if self.mocap is None else self.mocap.tip)


__all__ = ["DATASET_NOISE", "Hardware", "MotionCapture", "PressureSensors", "Readings", "Sensors"]

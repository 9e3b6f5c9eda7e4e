"""Stretchable resistive strain gauges along the actuators: the arm's own curvature sensors (beyond 001).

001's conclusion proposes soft sensors on each link so that curvature feedback and calibration
no longer need the OptiTrack; 000 names stretchable liquid-metal sensors. Here one gauge runs
along each actuator of a segment, from its first plate to its last, so that it stretches with
that side: its strain is the actuator's (pressure tendon's) length over its rest length, less
one, read from the simulated geometry (`ArmSim.tendon_lengths`), never from the fitted
curvature. A planar segment then has two gauges, one per side; the difference of their strains
is its bending (mjsoft.control.curvature_sensing turns it into a curvature).

What a gauge reports, per sensor k, from the side's strain e (in this order):

    mount      e_m = e + zero_k                 (its unstrained length differs from the side's rest
                                                 length: a per-sensor offset, fixed for the sensor)
    lag        s: ds/dt = (e_m - s) / lag       (the sensor body creeps behind its host: a first-order
                                                 lag, integrated exactly over each step)
    hysteresis p = play(s, width = hysteresis)  (rate-independent: the reading holds until the strain
                                                 has moved half the loop width the other way)
    reading    r = gain_k gauge_factor p + quadratic p^2 + gauge_factor (drift_k + noise N(0, 1))
                                                (dR/R0; gain_k a per-sensor gauge-factor error,
                                                 drift_k the zero drift since calibration)

sampled by the readout at `sample_rate` (at the first update at or after each instant of its
grid, as the motion capture of mjsoft.control.hardware). Noise, hysteresis and drift are given
as the strain they stand for (strain-equivalent), the way a hardware designer compares sensors
of different gauge factors. The actuators contract under pressure (down to about -20 % strain on
the pressurized side), so the gauges are taken as mounted pre-stretched, always in tension: a
liquid-metal channel's resistance goes as the square of its stretch, so relative to its mount
dR/R0 = (1 + e)^2 - 1 = 2 e + e^2 whatever the pre-stretch.

The parameters (`StrainGaugeSpec`, spec-style; docs/sensors.md gives each one's source):

    LIQUID_METAL      the reference: EGaIn in a silicone channel (000's liquid-metal sensors)
    CARBON_ELASTOMER  a carbon-filled elastomer, for comparison: a larger gauge factor, more
                      hysteresis, drift and lag

Randomness: the sensors themselves (gain and zero errors: what a calibration removes) are drawn
once from a units seed, `GaugeUnits.draw`, so that the same physical sensors serve a calibration
and the runs after it; each run draws its noise, its drift since calibration and the initial
state of the hysteresis from the run's generator. The same seeds give the same readings, bit
for bit.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from mjsoft.spec.arm import SpecError, from_table, quantity, validate

# Times are compared with this slack: a readout grid of 1/100 s must not miss an instant that
# lands a rounding error after a step.
_EPS = 1e-9


@dataclass(frozen=True)
class StrainGaugeSpec:
    """One kind of stretchable resistive strain gauge (see the module notes; sources in docs/sensors.md)."""

    gauge_factor: float = quantity("", ">0", 2.0, doc="dR/R0 per unit strain at small strain")
    quadratic: float = quantity("", "", 1.0, doc="the e^2 coefficient of dR/R0 (liquid metal: 1)")
    gauge_factor_spread: float = quantity("", ">=0", 0.05,
                                          doc="each sensor's gauge factor within +-this fraction of nominal "
                                              "(fixed per sensor; a calibration removes it)")
    zero_spread: float = quantity("", ">=0", 0.01,
                                  doc="each sensor's mount offset within +-this strain (fixed per sensor; "
                                      "a calibration removes it)")
    noise: float = quantity("", ">=0", 1.0e-3, doc="white noise of a sample, strain-equivalent std")
    hysteresis: float = quantity("", ">=0", 2.0e-3, doc="width of the hysteresis loop, strain")
    drift: float = quantity("", ">=0", 1.0e-3,
                            doc="zero drift since calibration: a per-run, per-sensor offset within +-this strain")
    sample_rate: float = quantity("frequency", ">0", 100.0, doc="readout samples per second")
    lag: float = quantity("time", ">=0", 0.1, doc="time constant of the reading behind the strain")

    def __post_init__(self):
        validate(self, "gauge")

    @classmethod
    def from_table(cls, table: dict | None, base: "StrainGaugeSpec | None" = None,
                   path: str = "gauge") -> "StrainGaugeSpec":
        """`base` (default LIQUID_METAL) with the fields of a TOML table or option dict replaced."""
        table = dict(table or {})
        base = base if base is not None else LIQUID_METAL
        return from_table(cls, {**{f.name: getattr(base, f.name) for f in dataclasses.fields(cls)}, **table}, path)

    def replace(self, **changes) -> "StrainGaugeSpec":
        return dataclasses.replace(self, **changes)

    def describe(self) -> dict:
        return dataclasses.asdict(self)


# The reference sensor: EGaIn in a silicone channel. Sources and assumptions in docs/sensors.md.
LIQUID_METAL = StrainGaugeSpec()
# For comparison: a carbon-filled silicone (carbon black or nanotubes).
CARBON_ELASTOMER = StrainGaugeSpec(gauge_factor=10.0, quadratic=0.0, gauge_factor_spread=0.15, zero_spread=0.01,
                                   noise=1.0e-3, hysteresis=1.0e-2, drift=5.0e-3, sample_rate=100.0, lag=1.0)
PRESETS = {"liquid-metal": LIQUID_METAL, "carbon-elastomer": CARBON_ELASTOMER}


def preset(name: str) -> StrainGaugeSpec:
    if name not in PRESETS:
        raise SpecError(f"gauge: must be one of {', '.join(PRESETS)}, got {name!r}")
    return PRESETS[name]


@dataclass(frozen=True)
class GaugeUnits:
    """The physical sensors of one arm: each one's gauge-factor error and mount offset (fixed)."""

    gain: np.ndarray  # (n,) multiplies the nominal gauge factor
    zero: np.ndarray  # (n,) strain added to the side's strain

    @classmethod
    def draw(cls, spec: StrainGaugeSpec, n: int, seed) -> "GaugeUnits":
        rng = np.random.default_rng(seed)
        # Both drawn in full whatever the bounds, so that changing one bound does not shift the other.
        gain, zero = rng.uniform(-1.0, 1.0, n), rng.uniform(-1.0, 1.0, n)
        return cls(gain=1.0 + spec.gauge_factor_spread * gain, zero=spec.zero_spread * zero)

    @classmethod
    def ideal(cls, n: int) -> "GaugeUnits":
        return cls(gain=np.ones(n), zero=np.zeros(n))


class GaugeChannels:
    """The gauges of one run, fed with the side strains at each instant the arm is seen.

    `feed(time, strain)` advances the sensors to `time` (the strain held since the previous
    feed: exact on a simulator's steps) and takes a readout sample when one is due; it returns
    the newest sample, (sample time, dR/R0 per sensor), or None before the first. Feeding every
    simulation step is exact; feeding less often (a controller deciding every few steps) holds
    the strain over the gap, and the hysteresis sees only the strains it was fed.
    """

    def __init__(self, spec: StrainGaugeSpec, units: GaugeUnits, rng: np.random.Generator):
        n = len(units.gain)
        if len(units.zero) != n:
            raise ValueError(f"units: {n} gains and {len(units.zero)} zero offsets")
        self.spec, self.units, self.rng = spec, units, rng
        self.period = 1.0 / spec.sample_rate
        # The run's own draws, in full whatever the bounds (one bound changing shifts no other draw).
        self._drift = rng.uniform(-1.0, 1.0, n) * spec.drift
        self._play_start = rng.uniform(-0.5, 0.5, n) * spec.hysteresis
        self._lagged: np.ndarray | None = None
        self._played: np.ndarray | None = None
        self._time: float | None = None
        self._next = 0.0
        self.latest: tuple[float, np.ndarray] | None = None

    @property
    def n(self) -> int:
        return len(self.units.gain)

    def feed(self, time: float, strain: np.ndarray) -> tuple[float, np.ndarray] | None:
        spec = self.spec
        mounted = np.asarray(strain, dtype=float) + self.units.zero
        if self._lagged is None:  # the sensors start settled, somewhere inside their hysteresis loop
            self._lagged = mounted.copy()
            self._played = mounted + self._play_start
        else:
            dt = time - self._time
            if dt > 0:
                if spec.lag > 0:
                    self._lagged += (1.0 - math.exp(-dt / spec.lag)) * (mounted - self._lagged)
                else:
                    self._lagged = mounted.copy()
        half = 0.5 * spec.hysteresis
        self._played = np.clip(self._played, self._lagged - half, self._lagged + half)
        self._time = time
        if time + _EPS >= self._next:
            self.latest = (time, self._reading())
            self._next = (math.floor(time / self.period + _EPS) + 1.0) * self.period
        return self.latest

    def _reading(self) -> np.ndarray:
        spec, p = self.spec, self._played
        noise = self.rng.standard_normal(p.shape) * spec.noise
        return (self.units.gain * spec.gauge_factor * p + spec.quadratic * p * p
                + spec.gauge_factor * (self._drift + noise))


def side_strains(lengths: np.ndarray, rest_lengths: np.ndarray) -> np.ndarray:
    """Strain of every actuator's side: length over rest length, less one (model actuator order)."""
    return np.asarray(lengths, dtype=float) / rest_lengths - 1.0


def strains_of_states(sim, states: np.ndarray, state_spec: int) -> tuple[np.ndarray, np.ndarray]:
    """(times, side strains) of every row of a logged state stream (mjsoft.logs.LogReader.states):
    each row set with mj_setState and its positions and tendon lengths computed, as the arm had
    them at that instant. The gauges are passive (nothing they do changes the arm), so feeding
    these to `GaugeChannels` gives what gauges on the logged run would have read."""
    import mujoco

    m, d = sim.model, sim.data
    ids = np.array([sim.actuator_tendon(k) for k in range(sim.n_actuators)])
    rest = sim.tendon_rest_lengths()
    times, out = np.empty(len(states)), np.empty((len(states), len(ids)))
    for k, row in enumerate(states):
        mujoco.mj_setState(m, d, row, state_spec)
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        mujoco.mj_tendon(m, d)
        times[k] = d.time
        out[k] = rest + d.ten_length[ids]  # the fixed tendons measure the change of length
    sim.refresh(force=True)  # the data now hold the last row; leave them consistent
    return times, side_strains(out, rest)


class StrainGauges:
    """One gauge per actuator of a simulated arm, read from its geometry (`ArmSim.tendon_lengths`)."""

    def __init__(self, sim, spec: StrainGaugeSpec, units: GaugeUnits, rng: np.random.Generator):
        if len(units.gain) != sim.n_actuators:
            raise ValueError(f"units: {len(units.gain)} sensors for {sim.n_actuators} actuators")
        self.sim = sim
        self.rest = sim.tendon_rest_lengths()
        self.channels = GaugeChannels(spec, units, rng)

    def strains(self) -> np.ndarray:
        return side_strains(self.sim.tendon_lengths(), self.rest)

    def update(self) -> tuple[float, np.ndarray] | None:
        """Feed the sensors the arm's present strains; the newest readout sample (or None)."""
        return self.channels.feed(self.sim.time, self.strains())


__all__ = ["CARBON_ELASTOMER", "GaugeChannels", "GaugeUnits", "LIQUID_METAL", "PRESETS", "StrainGaugeSpec",
           "StrainGauges", "preset", "side_strains",
           "strains_of_states"]

"""The pressure loop under every controller: a target pressure per actuator in, the command out.

The simulator's actuator is a first-order lag from the commanded to the actual pressure (the
supply and accumulator tube, ArmSpec actuator.pressure_lag), so a valve board is written as the
command it gives each step:

    inflate   the pump's supply: min(rating, target + supply_margin) (pump speed, see hardware)
    vent      0 (open to the atmosphere)
    hold      the actuator's own pressure: a closed valve keeps it (`Readings.held`)

`OnOffValves` is 001's board (section IV-A): solenoid valves inflate, vent or hold on the sensed
pressure with a dead band; a target of zero vents. `PIPressure` is the alternative of a
proportional pressure regulator driven by a PI loop on the sensed pressure (its command is the
regulator's set point). Both see only the sensor readings; only the hold uses `held`.
Non-finite readings make the loop hold (on-off) or fall back to its feed-forward (PI); the
controller's safety layer (mjsoft.control.safety) bounds whatever comes out.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from mjsoft.control.hardware import Hardware, Readings
from mjsoft.spec.arm import quantity, validate
from mjsoft.spec.units import PSI

INFLATE, HOLD, VENT = 1, 0, -1
# The longest time an integrator takes from one decision to the next (s): a longer gap (a paused
# run, a clock that jumped) integrates as this long, not as a windup.
MAX_GAP = 0.1


@dataclass(frozen=True)
class OnOffParams:
    dead_band: float = quantity("pressure", ">=0", 0.1 * PSI,
                                doc="half-width of the band around the target in which the valves hold "
                                    "(2.8 times the sensors' white noise: benchmarks/bench_control.py --valves)")


@dataclass(frozen=True)
class PIParams:
    kp: float = quantity("", ">=0", 0.5, doc="proportional gain on the sensed pressure error")
    ki: float = quantity("frequency", ">=0", 2.0, doc="integral gain (1/s)")


class OnOffValves:
    """Inflate / hold / vent on the sensed pressure, with a dead band (001's board)."""

    name = "on-off"

    def __init__(self, ratings: np.ndarray, hardware: Hardware, params: OnOffParams = OnOffParams()):
        validate(params, "loop")
        self.ratings, self.params, self.margin = np.asarray(ratings, dtype=float), params, hardware.supply_margin

    def reset(self) -> None:
        pass  # the valves keep no state between decisions

    def valves(self, target: np.ndarray, sensed: np.ndarray) -> np.ndarray:
        """INFLATE, HOLD or VENT per actuator. A reading or target that is not finite holds (NaN
        compares false both ways); a target of zero vents, open to the atmosphere."""
        band = self.params.dead_band
        state = np.where(sensed < target - band, INFLATE, HOLD)
        state[(sensed > target + band) | (target <= 0.0)] = VENT
        return state

    def command(self, time: float, target: np.ndarray, readings: Readings) -> np.ndarray:
        state, held = self.valves(target, readings.pressure), readings.held
        supply = np.maximum(np.minimum(self.ratings, target + self.margin), held)
        out = np.where(state == INFLATE, supply, held)
        out[state == VENT] = 0.0
        return out

    def describe(self) -> dict:
        return {"loop": self.name, **dataclasses.asdict(self.params)}


class PIPressure:
    """A pressure regulator's set point from a PI loop on the sensed pressure, with feed-forward.

    u = target + kp e + ki integral(e), e = target - sensed, within [0, rating]. The integral
    stops while the command is held at 0 or the rating and the error would push it further
    (anti-windup) and while the reading is not finite (the command is then the target alone).
    A target of zero vents.
    """

    name = "pi"

    def __init__(self, ratings: np.ndarray, hardware: Hardware, params: PIParams = PIParams()):
        validate(params, "loop")
        self.ratings, self.params = np.asarray(ratings, dtype=float), params
        self.integral = np.zeros(len(self.ratings))
        self._last: float | None = None

    def reset(self) -> None:
        self.integral[:] = 0.0
        self._last = None

    def command(self, time: float, target: np.ndarray, readings: Readings) -> np.ndarray:
        kp, ki = self.params.kp, self.params.ki
        dt = 0.0 if self._last is None or not np.isfinite(time) else min(MAX_GAP, max(0.0, time - self._last))
        if np.isfinite(time):
            self._last = time
        error = target - readings.pressure
        good = np.isfinite(error)
        error = np.where(good, error, 0.0)
        u = target + kp * error + ki * self.integral
        saturated = ((u >= self.ratings) & (error > 0)) | ((u <= 0.0) & (error < 0))
        self.integral += np.where(good & ~saturated, error * dt, 0.0)
        # The integral alone never needs to exceed the range of the command.
        limit = self.ratings / ki if ki > 0 else self.ratings
        np.clip(self.integral, -limit, limit, out=self.integral)
        # The regulator's own range; a target of zero vents, as the valves do.
        u = np.clip(u, 0.0, self.ratings)
        return np.where(target <= 0.0, 0.0, np.where(good, u, target))

    def describe(self) -> dict:
        return {"loop": self.name, **dataclasses.asdict(self.params)}


LOOPS = {"on-off": (OnOffValves, OnOffParams), "pi": (PIPressure, PIParams)}


def make_loop(kind: str, ratings: np.ndarray, hardware: Hardware, params: dict | None = None):
    """The pressure loop `kind` ("on-off" or "pi") with parameters from a table (SI or with units)."""
    from mjsoft.spec.arm import SpecError, from_table

    if kind not in LOOPS:
        raise SpecError(f"loop: must be one of {', '.join(LOOPS)}, got {kind!r}")
    cls, params_cls = LOOPS[kind]
    return cls(ratings, hardware, from_table(params_cls, dict(params or {}), "loop"))


__all__ = ["HOLD", "INFLATE", "LOOPS", "MAX_GAP", "OnOffParams", "OnOffValves", "PIParams", "PIPressure", "VENT",
           "make_loop"]

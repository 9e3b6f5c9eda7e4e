"""Pressure command schedules: what a sweep or a demo sends to an actuator over time."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Ramp:
    """Rest, ramp linearly 0 -> peak, hold, and (optionally) ramp back down to 0.

    Times in s, pressure in Pa. `command(t)` is the commanded pressure at time t.
    """

    peak: float
    ramp_time: float
    hold_time: float = 0.0
    down: bool = True
    rest_time: float = 0.0

    def __post_init__(self):
        for name in ("peak", "ramp_time"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name}: must be > 0, got {getattr(self, name)!r}")
        for name in ("hold_time", "rest_time"):
            if getattr(self, name) < 0:
                raise ValueError(f"{name}: must be >= 0, got {getattr(self, name)!r}")

    @property
    def duration(self) -> float:
        return self.rest_time + self.ramp_time * (2 if self.down else 1) + self.hold_time

    def command(self, t: float) -> float:
        t = t - self.rest_time
        if t <= 0:
            return 0.0
        if t < self.ramp_time:
            return self.peak * t / self.ramp_time
        t -= self.ramp_time
        if t < self.hold_time or not self.down:
            return self.peak
        t -= self.hold_time
        return self.peak * max(0.0, 1.0 - t / self.ramp_time)

"""The measurement noise of 001's sensors (eq. 8): motion-capture markers and pressure sensors.

Shared by the sweeps and datasets (mjsoft.experiments.sweeps) and the controllers' simulated
hardware (mjsoft.control.hardware), so it lives below both.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from mjsoft.spec.arm import SpecError, quantity


@dataclass(frozen=True)
class SensorNoise:
    """Measurement noise: motion-capture markers and pressure sensors (001 eq. 8)."""

    marker: float = quantity("length", ">=0", 0.15e-3, doc="std of each marker coordinate (motion capture)")
    pressure: float = quantity("pressure", ">=0", 250.0, doc="std of a pressure reading (white)")
    pressure_offset: float = quantity("pressure", ">=0", 350.0,
                                      doc="half-width of a per-sweep, per-sensor uniform offset (the mu of eq. 8)")

    def __post_init__(self):
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            number = isinstance(value, (int, float)) and not isinstance(value, bool)
            if not (number and np.isfinite(value) and value >= 0):
                raise SpecError(f"noise.{f.name}: must be a number >= 0, got {value!r}")


NO_NOISE = SensorNoise(0.0, 0.0, 0.0)

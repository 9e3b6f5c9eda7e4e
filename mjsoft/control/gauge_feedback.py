"""Curvature feedback on the arm's own strain gauges instead of motion capture (beyond 001).

    calibration = calibrate(spec, LIQUID_METAL)           # mjsoft.control.curvature_sensing: one sweep
    controller = GaugeCurvatureFeedback(spec, Goal(curvature=(1.0, 0.5, 0.0)), calibration=calibration)

The law is `CurvatureFeedback`'s (PI or on-off, the same gains); only the curvature it feeds
back differs: each segment's estimate from its two gauges (`GaugeCurvature`), updated at every
readout sample, where the baseline reads the motion capture's newest delivered frame. The
gauges are the calibration's physical sensors (its units seed); each run draws its own noise,
drift since calibration and hysteresis state from the controller's seed. Registered as
`gauges-pi` and `gauges-onoff` (mjsoft.control.registry).
"""

from __future__ import annotations

from mjsoft.control.curvature_sensing import GaugeCalibration, GaugeCurvature
from mjsoft.control.laws import CurvatureFeedback


class GaugeCurvatureFeedback(CurvatureFeedback):
    """CurvatureFeedback with the curvature from the arm's strain gauges through a calibrated estimator."""

    uses_mocap = False
    reads_curvature = True
    curvature_sensor = "strain-gauge"

    def __init__(self, spec, goal=None, *, calibration: GaugeCalibration, mode: str = "pi", **kwargs):
        if not isinstance(calibration, GaugeCalibration):
            raise TypeError(f"calibration: a GaugeCalibration (mjsoft.control.curvature_sensing.calibrate), "
                            f"got {type(calibration).__name__}")
        self.calibration = calibration
        super().__init__(spec, goal, mode=mode, **kwargs)
        self.name = "gauges-pi" if mode == "pi" else "gauges-onoff"

    @property
    def frame_period(self) -> float:
        return 1.0 / self.calibration.gauge.sample_rate

    def _curvature_source(self):
        calibration = self.calibration
        return lambda sim, rng: GaugeCurvature(sim, calibration, rng)

    def describe(self) -> dict:
        return {**super().describe(), "curvature_sensor": self.curvature_sensor,
                "gauges": self.calibration.describe()}


__all__ = ["GaugeCurvatureFeedback"]

"""The control laws of 001 (IV-C, IV-D): curvature feedback, quasistatic only, quasistatic plus load.

    CurvatureFeedback   the baseline: motion-capture curvature fed back to each segment's drive,
                        PI or on-off (valves opened on the curvature error, as 001's board can);
    Quasistatic         u = P_qs(kappa_goal, t) per segment (mjsoft.mechanics.quasistatic), then
                        the pressure loop: no motion capture, no load;
    QuasistaticLoad     u = P_qs(kappa_goal, t) + P_load(s_hat, kappa_goal) (001 eq. 2), through a
                        load model (mjsoft.control.load) in the load state a calibration chose once.

Feedback gains are written per unit of each segment's range so that one set serves every width:
a drive of `kp` times the rating for an error of the segment's whole reach (its unloaded
reachable curvature), and so on.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from mjsoft.control.controller import Controller
from mjsoft.control.hardware import Readings
from mjsoft.control.load import LoadCalibration, LoadModel
from mjsoft.control.valves import MAX_GAP
from mjsoft.spec.arm import quantity

# Curvatures at which each segment's P_qs is tabulated (Quasistatic.quasistatic_pressure).
TABLE_POINTS = 1025


@dataclass(frozen=True)
class CurvaturePIParams:
    kp: float = quantity("", ">=0", 0.2, doc="drive per error, in ratings per reach")
    ki: float = quantity("frequency", ">=0", 0.8, doc="integral gain, ratings per reach per second")


@dataclass(frozen=True)
class CurvatureOnOffParams:
    dead_band: float = quantity("curvature", ">=0", 0.05,
                                doc="no change while |error| is within this (2.4 times the mocap curvature noise)")
    slew: float = quantity("frequency", ">0", 0.03, doc="drive change outside the band, ratings per second")
    coarse_band: float = quantity("curvature", ">=0", 0.25, doc="beyond this error the drive changes faster")
    coarse_slew: float = quantity("frequency", ">0", 0.15, doc="drive change beyond coarse_band, ratings per second")


class CurvatureFeedback(Controller):
    """Each segment's drive from its motion-capture curvature error, updated at every new frame.

    mode "pi": drive = s (kp e + ki integral e), s = rating / reach, the integral held while the
    drive is saturated in the error's direction. mode "on-off": the drive rises or falls at
    `slew` ratings per second while the error is outside the dead band, at `coarse_slew` while
    it is beyond `coarse_band`, and holds inside the dead band (the board's inflate / vent /
    hold on curvature, with a fast and a slow fill). Segments whose curvature reading is not
    finite keep their drive. A drive held at the rating is said in the status: the goal is
    beyond what the loaded segment reaches.
    """

    uses_mocap = True
    reads_curvature = True

    def __init__(self, spec, goal=None, *, mode: str = "pi", **kwargs):
        if mode not in ("pi", "on-off"):
            raise ValueError(f"mode: must be pi or on-off, got {mode!r}")
        self.mode = mode
        self.Params = CurvaturePIParams if mode == "pi" else CurvatureOnOffParams
        self.name = "curvature-pi" if mode == "pi" else "curvature-onoff"
        super().__init__(spec, goal, **kwargs)

    @property
    def frame_period(self) -> float:
        """Nominal time between curvature frames (s): the first frame's integration step."""
        return 1.0 / self.hardware.capture_rate

    def _start(self) -> None:
        n = self.spec.n_segments
        self.drive, self.integral = np.zeros(n), np.zeros(n)
        self._frame: float | None = None
        self._scale = self._segment_rating / self.reach

    def _targets(self, readings: Readings, reasons: list[str]) -> np.ndarray:
        kappa, when = readings.curvature, readings.curvature_time
        if kappa is not None and when != self._frame and np.isfinite(when):
            previous, self._frame = self._frame, when
            gap = when - previous if previous is not None and when > previous else self.frame_period
            dt = min(gap, MAX_GAP)
            self._update(np.where(self.goal.active, self.goal.kappa - kappa, 0.0), dt)
        saturated = np.abs(self.drive) >= self._segment_rating
        if saturated.any():
            reasons.append(f"goal: segments {np.flatnonzero(saturated).tolist()} driven at their rating "
                           f"(beyond what they reach loaded)")
        return self._split(self.drive)

    def _update(self, error: np.ndarray, dt: float) -> None:
        good = np.isfinite(error)
        # Two curvatures within reach differ by at most twice the reach: an error beyond is a bad reading.
        e = np.clip(np.where(good, error, 0.0), -2 * self.reach, 2 * self.reach)
        top = self._segment_rating
        if self.mode == "pi":
            p = self.params
            drive = self._scale * (p.kp * e + p.ki * self.integral)
            saturated = ((drive >= top) & (e > 0)) | ((drive <= -top) & (e < 0))
            self.integral += np.where(good & ~saturated, e * dt, 0.0)
            drive = self._scale * (p.kp * e + p.ki * self.integral)
        else:
            p = self.params
            size = np.abs(e)
            rate = np.where(size > p.coarse_band, p.coarse_slew, np.where(size > p.dead_band, p.slew, 0.0))
            drive = self.drive + np.sign(e) * rate * top * dt
        self.drive = np.where(good, np.clip(drive, -top, top), self.drive)


class Quasistatic(Controller):
    """u = P_qs(kappa_goal, t) on the actuator that bends each segment that way; the other vented."""

    name = "quasistatic"
    _tables: list | None = None  # (curvatures, P_qs) per segment, built at the first goal

    def _on_goal(self) -> None:
        kappa = None if self.goal is None else self.goal.kappa
        self.feedforward = None if kappa is None else self._feedforward(kappa)
        if self.feedforward is not None:
            self._target = self._split(self.feedforward)
            bad = np.flatnonzero(~np.isfinite(self.feedforward))
            over = np.flatnonzero(np.abs(self.feedforward) > self._segment_rating * (1 + 1e-9))
            self._reasons = ()
            if len(bad):
                self._reasons += (f"goal: no quasistatic pressure for segments {bad.tolist()}, holding them",)
            if len(over):
                self._reasons += (f"goal: segments {over.tolist()} need more than their rating, given the rating",)

    def quasistatic_pressure(self, kappa: np.ndarray) -> np.ndarray:
        """P_qs of each segment at its goal (Pa, >= 0; NaN outside its reach).

        The model is tabulated once over each segment's reach (TABLE_POINTS curvatures) and
        interpolated: the map is smooth and monotone, and the table is within 0.35 Pa of the
        model (tests/test_control.py), while solving the model anew for each goal costs a
        millisecond per segment.
        """
        if self._tables is None:
            self._tables = []
            for model in self.quasistatic:
                grid = np.linspace(-model.max_curvature, model.max_curvature, TABLE_POINTS)
                self._tables.append((grid, model.p_qs(grid)))
        out = np.empty(len(kappa))
        for i, ((grid, p), k) in enumerate(zip(self._tables, kappa)):
            out[i] = np.interp(k, grid, p, left=np.nan, right=np.nan)
        return out

    def _feedforward(self, kappa: np.ndarray) -> np.ndarray:
        """Each segment's signed drive for the goal curvatures."""
        return np.where(kappa >= 0, 1.0, -1.0) * self.quasistatic_pressure(kappa)

    def _targets(self, readings: Readings, reasons: list[str]) -> np.ndarray:
        reasons.extend(self._reasons)
        return self._target  # the same for the whole goal: the loops only read it

    def describe(self) -> dict:
        out = super().describe()
        if self._ready and self.feedforward is not None:
            out["feedforward"] = self.feedforward.tolist()
        return out


class QuasistaticLoad(Quasistatic):
    """001's controller: u = P_qs + P_load through `load_models[i]` (one per segment, None: P_qs alone)
    in the load states of `calibration` (chosen once, kept even when wrong).

    Without a calibration, or where a load model gives no finite pressure, the segment gets
    P_qs alone, 001's lower bound on the pressure a loaded segment needs, and the status says so.
    """

    name = "quasistatic-load"

    def __init__(self, spec, goal=None, *, load_models: Sequence[LoadModel | None],
                 calibration: LoadCalibration | None, **kwargs):
        n = spec.n_segments
        self.load_models = tuple(load_models)
        if len(self.load_models) != n:
            raise ValueError(f"load_models: {spec.name} has {n} segments, got {len(self.load_models)} models")
        for i, m in enumerate(self.load_models):
            if m is not None and not isinstance(m, LoadModel):
                raise TypeError(f"load_models[{i}]: needs a pressure(load_state, kappa) method")
        self.calibration = calibration
        self._load_reasons: tuple[str, ...] = ()
        super().__init__(spec, goal, **kwargs)

    def _feedforward(self, kappa: np.ndarray) -> np.ndarray:
        qs = self.quasistatic_pressure(kappa)
        u, reasons = qs.copy(), []
        states = None if self.calibration is None else tuple(self.calibration.states)
        if states is None or len(states) != len(qs):
            what = "none" if states is None else f"{len(states)} load states for {len(qs)} segments"
            reasons.append(f"calibration: {what}; P_load left out (P_qs alone, 001's lower bound)")
        else:
            for i, (model, state) in enumerate(zip(self.load_models, states)):
                if model is None or state is None:
                    continue
                value = _load_pressure(model, state, abs(float(kappa[i])))
                if value is None:
                    reasons.append(f"calibration: the load model of segment {i} gave no finite pressure; "
                                   f"P_qs alone there")
                else:
                    u[i] = value
        self._load_reasons = tuple(reasons)
        self.pressure_qs = qs
        return np.where(kappa >= 0, 1.0, -1.0) * u

    def _targets(self, readings: Readings, reasons: list[str]) -> np.ndarray:
        reasons.extend(self._load_reasons)
        return super()._targets(readings, reasons)

    def describe(self) -> dict:
        out = super().describe()
        out["calibration"] = None if self.calibration is None else self.calibration.describe()
        out["load_models"] = [None if m is None else type(m).__name__ for m in self.load_models]
        if self._ready and self.feedforward is not None:
            out["quasistatic"] = self.pressure_qs.tolist()
        return out


def _load_pressure(model: LoadModel, state, kappa: float) -> float | None:
    """The model's u at one curvature, or None when it gives nothing usable (an error, NaN, a bad shape)."""
    try:
        value = np.asarray(model.pressure(state, np.array([kappa])), dtype=float).reshape(-1)
    except Exception:  # noqa: BLE001 - a failing model must not take the arm with it; the status says so
        return None
    return float(value[0]) if value.shape == (1,) and np.isfinite(value[0]) else None


__all__ = ["CurvatureFeedback", "CurvatureOnOffParams", "CurvaturePIParams", "Quasistatic", "QuasistaticLoad"]

"""The transducer's reading of a trial, the same for the soft and the rigid arm: peaks of the
zeroed, raw and dynamic base wrench over the stroke cycles."""

from __future__ import annotations

from dataclasses import dataclass, field

import mujoco
import numpy as np

from mjsoft.sim.wrench import Wrench


def static_wrench(model: mujoco.MjModel, data: mujoco.MjData, mount: np.ndarray) -> Wrench:
    """Weight less buoyancy of every body at its centre of mass, as loads on the mount.

    What the mount would carry if the arm stood still in its current shape: the reading less this
    is the share of inertia and fluid forces.
    """
    g = np.asarray(model.opt.gravity)
    weights = ((1.0 - model.body_gravcomp) * model.body_mass)[1:, None] * g  # bodies 1.. (0 is the world)
    levers = data.xipos[1:] - mount
    return Wrench(force=weights.sum(axis=0), torque=np.cross(levers, weights).sum(axis=0))


class PeakReading:
    """Peaks of the wrench magnitudes over a window: zeroed, raw and dynamic."""

    def __init__(self, zero: Wrench):
        self.zero = zero
        self.force = self.torque = self.raw_force = self.raw_torque = 0.0
        self.dynamic_force = self.dynamic_torque = 0.0
        self._sum = np.zeros(3)
        self._n = 0

    def add(self, wrench: Wrench, static: Wrench) -> None:
        f, t = wrench.force, wrench.torque
        self.force = max(self.force, float(np.linalg.norm(f - self.zero.force)))
        self.torque = max(self.torque, float(np.linalg.norm(t - self.zero.torque)))
        self.raw_force = max(self.raw_force, float(np.linalg.norm(f)))
        self.raw_torque = max(self.raw_torque, float(np.linalg.norm(t)))
        self.dynamic_force = max(self.dynamic_force, float(np.linalg.norm(f - static.force)))
        self.dynamic_torque = max(self.dynamic_torque, float(np.linalg.norm(t - static.torque)))
        self._sum += f - self.zero.force
        self._n += 1

    @property
    def mean_force(self) -> np.ndarray:
        """Time mean of the zeroed force vector over the window."""
        return self._sum / max(self._n, 1)

    def trial(self, amplitude: float, peak_pressure: float) -> "Trial":
        """The trial this reading makes, with the tip stroke achieved (m) and the peak pressure (Pa)."""
        return Trial(force=self.force, torque=self.torque, raw_force=self.raw_force, raw_torque=self.raw_torque,
                     dynamic_force=self.dynamic_force, dynamic_torque=self.dynamic_torque, amplitude=amplitude,
                     mean_force=tuple(float(v) for v in self.mean_force), peak_pressure=peak_pressure,
                     wall_time=0.0)


@dataclass(frozen=True)
class Trial:
    """One trial: peaks (N, N m) of the zeroed, raw and dynamic readings; achieved amplitude (m)."""

    force: float
    torque: float
    raw_force: float
    raw_torque: float
    dynamic_force: float
    dynamic_torque: float
    amplitude: float
    mean_force: tuple[float, float, float]
    peak_pressure: float
    wall_time: float = field(compare=False)

    def as_dict(self) -> dict:
        """The trial in results.json and in its log's summary (SI; wall time left out)."""
        return {"force_n": self.force, "torque_nm": self.torque, "raw_force_n": self.raw_force,
                "raw_torque_nm": self.raw_torque, "dynamic_force_n": self.dynamic_force,
                "dynamic_torque_nm": self.dynamic_torque, "achieved_amplitude_m": self.amplitude,
                "mean_force_n": list(self.mean_force), "peak_pressure_pa": self.peak_pressure}

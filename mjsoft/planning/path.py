"""A plan as an arm can follow it: curvature waypoints with times, and where they are in the world.

Between waypoints the curvatures change linearly in time (the motions the planner certified
are linear in curvature), at a pace that moves no point of the arm faster than `speed`: a leg
of travel bound D (`MotionChecker.travel`) takes D / speed. What a controller tracks is
`TimedPath.at(t)`, the curvature reference at time t (1/m, per segment, base first), held at
the last waypoint after the end.

Positions are in the arm frame (x, z); `to_world(spec, points)` places them for an arm spec
(its base and pointing: the reference arms hang down, so z in the arm frame is depth below
the mount, world = base + (x, 0, -z)).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mjsoft.errors import UsageError
from mjsoft.mechanics.kinematics import arm_frame
from mjsoft.planning.motion import MotionChecker


@dataclass(frozen=True)
class TimedPath:
    """times (K,) s from 0, curvatures (K, n) 1/m: a piecewise-linear curvature trajectory."""

    times: np.ndarray
    curvatures: np.ndarray

    @property
    def duration(self) -> float:
        return float(self.times[-1]) if len(self.times) else 0.0

    def at(self, t) -> np.ndarray:
        """(..., n): the curvatures at time(s) t, linear between waypoints, held outside them."""
        t = np.asarray(t, dtype=float)
        return np.stack([np.interp(t, self.times, self.curvatures[:, i]) for i in range(self.curvatures.shape[1])],
                        axis=-1)

    def sample(self, period: float) -> tuple[np.ndarray, np.ndarray]:
        """(times, curvatures) every `period` s from 0 to the end (the end included)."""
        if not period > 0:
            raise UsageError(f"period: must be > 0 s, got {period!r}")
        t = np.r_[np.arange(0.0, self.duration, period), self.duration]
        return t, self.at(t)


def time_path(checker: MotionChecker, path, speed: float) -> TimedPath:
    """Times for a path (K, n) so that no point of the arm moves faster than `speed` (m/s)."""
    if not speed > 0:
        raise UsageError(f"speed: must be > 0 m/s, got {speed!r}")
    path = np.atleast_2d(np.asarray(path, dtype=float))
    legs = checker.travel(path[:-1], path[1:]) / speed if len(path) > 1 else np.zeros(0)
    return TimedPath(np.r_[0.0, np.cumsum(legs)], path)


def to_world(spec, points) -> np.ndarray:
    """(..., 3) world positions of arm-frame points (..., 2) given as (x, z)."""
    points = np.asarray(points, dtype=float)
    origin, rotation = arm_frame(spec)
    arm = np.stack([points[..., 0], np.zeros_like(points[..., 0]), points[..., 1]], axis=-1)
    return origin + arm @ rotation.T

"""Goal configurations for a tip target: the free solutions of the arm's inverse kinematics.

A three-segment planar arm reaching a point in its plane has a one-parameter family of
solutions (the redundancy), some blocked by obstacles. The planner gets several free ones as
its goal states: `PCCArm.inverse` (bounded least squares) started from seeded random
configurations, solutions kept when free and distinct.
"""

from __future__ import annotations

import numpy as np

from mjsoft.errors import UsageError
from mjsoft.planning.motion import MotionChecker


def goal_configurations(checker: MotionChecker, tip, tolerance: float = 0.005, attempts: int = 24,
                        seed: int = 0) -> np.ndarray:
    """(G, n) free curvature sets that put the tip within `tolerance` of `tip` (x, z), m.

    Raises UsageError when the target is out of reach or every solution found is blocked.
    """
    arm = checker.arm
    tip = np.asarray(tip, dtype=float)
    if tip.shape != (2,) or not np.all(np.isfinite(tip)):
        raise UsageError(f"goal: expected a point (x, z) in metres, got {tip!r}")
    if np.linalg.norm(tip) > arm.total_length + tolerance:  # no chord is longer than its arc
        raise UsageError(f"goal: ({tip[0]:g}, {tip[1]:g}) m is out of this arm's reach (it is "
                         f"{arm.total_length:g} m long)")
    target = np.array([tip[0], 0.0, tip[1]])
    rng = np.random.default_rng(seed)
    found, best = [], np.inf
    for attempt in range(attempts):
        initial = rng.uniform(-0.95, 0.95, arm.n_segments) * arm.bounds
        result = arm.kinematics.inverse(target, initial=initial, tolerance=min(tolerance, 1e-6), restarts=0,
                                        seed=seed + attempt)
        best = min(best, result.error)
        if result.error <= tolerance:
            found.append(result.kappa)
    if not found:
        raise UsageError(f"goal: ({tip[0]:g}, {tip[1]:g}) m is out of this arm's reach (closest tip {best:.3g} m away)")
    found = np.array(found)
    free = found[checker.free(found)]
    if len(free) == 0:
        raise UsageError(f"goal: every arm shape found with its tip at ({tip[0]:g}, {tip[1]:g}) m meets an obstacle")
    # distinct solutions only: more than 1 mm of arm motion apart
    keep = []
    for k in free:
        if all(checker.travel(k, other) > 1e-3 for other in keep):
            keep.append(k)
    return np.array(keep)

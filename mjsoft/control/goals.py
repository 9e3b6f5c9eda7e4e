"""Goals: a curvature per segment, or a tip position reached through PCC inverse kinematics.

A goal is resolved once, when it is set, into the curvature each segment is to hold:

    curvature   taken as given, each clipped to the segment's reachable range (what its rated
                pressure reaches unloaded, mjsoft.mechanics.quasistatic; a loaded segment
                reaches less, and its controller then saturates at the rating);
    tip         a position in the arm frame (origin at the base plate, +z along the straight
                arm: mjsoft.mechanics.kinematics); on a spatial arm the curvature and bending
                plane of each segment from `PCCArm.inverse` (`ResolvedGoal.phi`); on a planar
                one solved by `PCCArm.inverse` from the straight
                arm, seeded (the same goal always gives the same curvatures), first within half
                of each segment's reach, then within all of it: a redundant arm reaches a tip
                many ways, and a loaded segment reaches less than its unloaded bound. The PCC
                model has the rest lengths, so the tip is 001's "expected location before link
                shortening". A target out of reach gives the nearest reachable configuration.
    segments    (optional, curvature goals) the segments the goal controls; the others are
                left unpressurized (001's Experiment 2 controls one segment at a time).

Whatever is wrong with a goal is said in `ResolvedGoal.reasons`; a goal that cannot be resolved
at all (not finite, the wrong number of values) has no curvature, and the controllers then hold.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from mjsoft.mechanics.kinematics import PCCArm
from mjsoft.spec.arm import SpecError

# A tip goal closer than this to what IK reaches counts as reached (PCCArm.inverse's default).
IK_TOLERANCE = 1e-6
# Inverse kinematics looks for a solution within this fraction of each segment's reach first
# (with 2 random restarts), then within the whole reach (IK_RESTARTS): a goal costs 10-20 ms when
# the first look finds it, 0.1-0.3 s when it does not, 0.2-1.3 s when the tip is out of reach.
IK_FIRST_WITHIN = 0.5
IK_RESTARTS = 4


@dataclass(frozen=True)
class Goal:
    """Curvatures (1/m, one per segment, signed on planar arms) or a tip position (m, arm frame).

    segments: the segments a curvature goal controls (None: all); the others are left
    unpressurized, as 001's Experiment 2 controls one segment at a time.
    """

    curvature: tuple[float, ...] | None = None
    tip: tuple[float, float, float] | None = None
    label: str = ""
    segments: tuple[int, ...] | None = None

    def __post_init__(self):
        if (self.curvature is None) == (self.tip is None):
            raise SpecError("goal: give either curvature (one per segment) or tip (x, y, z), not both or neither")
        if self.segments is not None and self.tip is not None:
            raise SpecError("goal.segments: a tip goal drives every segment")

    @property
    def kind(self) -> str:
        return "curvature" if self.curvature is not None else "tip"

    def describe(self) -> dict:
        value = self.curvature if self.curvature is not None else self.tip
        return {"kind": self.kind, "value": [float(v) for v in value], "label": self.label,
                "segments": None if self.segments is None else list(self.segments)}


@dataclass(frozen=True)
class ResolvedGoal:
    """kappa: the curvature each segment is to hold (None: no usable goal); tip: the tip the PCC
    model puts there at rest lengths (m, arm frame; None without kappa); reasons: what was wrong;
    active: which segments the goal controls (the others are left unpressurized)."""

    goal: Goal
    kappa: np.ndarray | None
    tip: np.ndarray | None
    reasons: tuple[str, ...]
    active: np.ndarray | None = None
    phi: np.ndarray | None = None  # bending planes (rad) of a spatial arm's segments; None on planar arms


def resolve(goal: Goal, arm: PCCArm) -> ResolvedGoal:
    """The curvatures that meet `goal` on `arm` (bounded by `arm.max_curvature`)."""
    n = arm.n_segments
    bounds = np.asarray(arm.max_curvature if arm.max_curvature is not None else [np.inf] * n, dtype=float)
    value = goal.curvature if goal.curvature is not None else goal.tip
    try:
        v = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        return ResolvedGoal(goal, None, None, (f"goal: {goal.kind} {value!r} is not a list of numbers",))
    want = n if goal.kind == "curvature" else 3
    if v.shape != (want,):
        return ResolvedGoal(goal, None, None, (f"goal: {goal.kind} needs {want} values, got shape {v.shape}",))
    if not np.all(np.isfinite(v)):
        return ResolvedGoal(goal, None, None, (f"goal: {goal.kind} {v.tolist()} is not finite",))
    reasons = []
    active = np.ones(n, dtype=bool)
    if goal.segments is not None:
        chosen = [i for i in goal.segments if isinstance(i, (int, np.integer)) and 0 <= i < n]
        if len(chosen) != len(goal.segments) or not chosen:
            return ResolvedGoal(goal, None, None, (f"goal: segments {list(goal.segments)} are not among 0..{n - 1}",))
        active[:] = False
        active[chosen] = True
    if goal.kind == "curvature":
        kappa = np.clip(v, -bounds, bounds)
        for i in np.flatnonzero(kappa != v):
            reasons.append(f"goal: segment {i} curvature {v[i]:.4g} 1/m beyond its reach +-{bounds[i]:.4g} 1/m, "
                           f"clipped")
    elif arm.spatial:
        # Curvature and bending plane per segment: one segment reaches a tip one way (straight
        # down aside), several many ways; the least squares from near straight picks one.
        ik = arm.inverse(v, tolerance=IK_TOLERANCE, restarts=IK_RESTARTS)
        if not ik.success:
            reasons.append(f"goal: tip {np.round(v * 1000, 1).tolist()} mm out of reach by {ik.error * 1000:.1f} mm, "
                           f"the nearest reachable configuration taken")
        return ResolvedGoal(goal, ik.kappa, arm.tip_position(ik.kappa, ik.phi), tuple(reasons), active, ik.phi)
    else:
        # A redundant arm reaches a tip many ways: first look within a part of each segment's
        # reach (a loaded segment reaches less than its unloaded bound), then within all of it.
        inner = dataclasses.replace(arm, max_curvature=tuple(IK_FIRST_WITHIN * bounds))
        ik = inner.inverse(v, initial=np.zeros(n), tolerance=IK_TOLERANCE, restarts=2)
        if not ik.success:
            ik = arm.inverse(v, initial=np.zeros(n), tolerance=IK_TOLERANCE, restarts=IK_RESTARTS)
        kappa = np.clip(ik.kappa, -bounds, bounds)
        if not ik.success:
            reasons.append(f"goal: tip {np.round(v * 1000, 1).tolist()} mm out of reach by {ik.error * 1000:.1f} mm, "
                           f"the nearest reachable configuration taken")
    return ResolvedGoal(goal, kappa, arm.tip_position(kappa), tuple(reasons), active)


__all__ = ["Goal", "IK_FIRST_WITHIN", "IK_TOLERANCE", "ResolvedGoal", "resolve"]

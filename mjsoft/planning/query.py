"""One planning query end to end: an arm, a scene and a tip target in, a timed plan out.

The outcome is what `mjsoft plan` prints and writes, and what running a plan on the simulated
arm needs (docs/planning.md, "Running a plan"): the curvature reference `timed.at(t)` in the
arm frame, the obstacles, and where both sit in the world for the arm's spec.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from mjsoft.errors import UsageError
from mjsoft.mechanics.kinematics import arm_frame
from mjsoft.planning.arm import PlanarArm
from mjsoft.planning.goals import goal_configurations
from mjsoft.planning.motion import MotionChecker
from mjsoft.planning.path import TimedPath, time_path, to_world
from mjsoft.planning.planners import PlannerSettings, PlanResult, plan
from mjsoft.planning.scene import Scene


@dataclass(frozen=True)
class PlanOutcome:
    arm: PlanarArm
    scene: Scene
    settings: PlannerSettings
    start: np.ndarray
    goal: np.ndarray  # the tip target (x, z), m
    goals: np.ndarray  # the free goal configurations given to the planner
    result: PlanResult
    timed: TimedPath | None
    speed: float

    @property
    def tip_error(self) -> float | None:
        if not self.result.solved:
            return None
        return float(np.linalg.norm(self.arm.tip(self.result.path[-1]) - self.goal))


def plan_to_tip(arm: PlanarArm, scene: Scene, goal, start=None, settings: PlannerSettings | None = None,
                speed: float | None = None) -> PlanOutcome:
    """Plan from `start` (default: the scene's, else straight) until the tip is within the
    scene's goal tolerance of `goal` (x, z), m; time the plan at `speed` (default: the scene's)."""
    settings = settings or scene.planner
    if start is None:
        start = scene.start if scene.start is not None else np.zeros(arm.n_segments)
    start = np.asarray(start, dtype=float)
    if start.shape != (arm.n_segments,):
        raise UsageError(f"start: {scene.name} gives {start.size} curvature(s), the arm has {arm.n_segments} segments")
    checker = MotionChecker(arm, scene.obstacles, settings.margin)
    goal = np.asarray(goal, dtype=float)
    goals = goal_configurations(checker, goal, scene.goal_tolerance, seed=settings.seed)
    result = plan(checker, start, goals, settings)
    speed = speed or scene.timing.speed
    timed = time_path(checker, result.path, speed) if result.solved else None
    return PlanOutcome(arm, scene, settings, start, goal, goals, result, timed, speed)


def outcome_json(outcome: PlanOutcome, spec=None) -> dict:
    """The plan as JSON: SI units, positions (x, z) in the arm frame, and the world frame of `spec`."""
    arm, r = outcome.arm, outcome.result
    out = {
        "arm": {"spec": None if spec is None else spec.name, "lengths": list(arm.lengths),
                "dead_lengths": list(arm.dead_lengths), "thickness": list(arm.thickness),
                "max_curvature": list(arm.max_curvature)},
        "scene": {"name": outcome.scene.name, "obstacles": outcome.scene.obstacles.tolist(),
                  "goal_tolerance": outcome.scene.goal_tolerance},
        "frame": {"points": "(x, z) in the arm frame: base at the origin, z along the straight arm, "
                            "positive curvature bending towards +x"},
        "start": outcome.start.tolist(),
        "goal": {"tip": outcome.goal.tolist(), "configurations": outcome.goals.tolist()},
        "planner": dataclasses.asdict(outcome.settings),
        "solved": r.solved, "search_seconds": r.seconds, "search_cpu_seconds": r.cpu_seconds,
        "simplify_seconds": r.simplify_seconds, "motions_checked": r.motions, "states_checked": r.states,
        "tip_error": outcome.tip_error,
    }
    if spec is not None:
        origin, rotation = arm_frame(spec)
        out["frame"].update({"world_origin": origin.tolist(), "world_rotation": rotation.tolist(),
                             "world": "p_world = world_origin + world_rotation @ (x, 0, z)"})
    if outcome.timed is not None:
        tips = arm.tip(outcome.timed.curvatures)
        out["path"] = {"speed": outcome.speed, "duration": outcome.timed.duration,
                       "times": outcome.timed.times.tolist(), "curvatures": outcome.timed.curvatures.tolist(),
                       "tip": tips.tolist()}
        if spec is not None:
            out["path"]["tip_world"] = to_world(spec, tips).tolist()
    return out

"""RRT, RRT-Connect and RRT* in curvature space, through OMPL, with the arm's validity test.

The state space is the box |kappa_i| <= max_curvature_i (a spatial arm: its curvature vectors'
components, the disk |u_i| <= max_curvature_i inside it a validity condition), each axis scaled
by its segment's displacement weight w_i (m^2, `PlanarArm.displacement_weights`): q_i = w_i kappa_i,
so that distances, the tree's `range` and the goal threshold are in metres of arm motion (a step
of length d in q moves no point of the arm further than sum |dq_i| <= sqrt(n) d). OMPL's state
checks call `MotionChecker.free`, its motion checks `MotionChecker.motion_free` (the motion
certified all along, not only at sampled states).

Seeded and deterministic: OMPL's random generators are seeded from `seed` before each query,
and the run stops on a budget of motion checks, not on a clock; the same seed gives the same
path, bit for bit (tested). Every OMPL object lives inside one call (nanobind reports objects
still alive at exit as leaks).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from mjsoft.errors import MissingDependency, UsageError
from mjsoft.planning.motion import MotionChecker
from mjsoft.spec.arm import SpecError, choice, quantity, validate

PLANNERS = {"rrt": "RRT", "rrtconnect": "RRTConnect", "rrtstar": "RRTstar"}


def _ompl():
    try:
        from ompl import base, geometric, util
    except ImportError:
        raise MissingDependency("planning needs OMPL: pip install 'mjsoft[planning]' (ompl >= 2)") from None
    return base, geometric, util


@dataclass(frozen=True)
class PlannerSettings:
    """How a query is planned (a scene's [planner] table; the CLI's flags override it)."""

    planner: str = choice(tuple(PLANNERS), "rrt", doc="rrt (000's), rrtconnect or rrtstar")
    seed: int = quantity("", ">=0", 0, doc="seed of OMPL's random generators")
    budget: int = quantity("", ">0", 20000, doc="most motion checks before giving up (deterministic)")
    range: float = quantity("length", ">0", 0.25, doc="longest tree extension, in metres of arm motion")
    goal_bias: float = quantity("", "(0,1)", 0.05, doc="share of samples drawn from the goal (RRT, RRT*)")
    margin: float = quantity("length", ">0", 0.002, doc="the band grown by this much at each checked state")
    simplify: bool = True

    def __post_init__(self):
        for name in ("seed", "budget"):
            value = getattr(self, name)
            if isinstance(value, bool) or not float(value).is_integer():
                raise SpecError(f"planner.{name}: must be a whole number, got {value!r}")
            object.__setattr__(self, name, int(value))
        validate(self, "planner")


@dataclass(frozen=True)
class PlanResult:
    """One query's outcome. path: (K, n) curvatures (1/m), start first, each motion between
    consecutive rows certified free (empty when not solved); seconds: wall time of the search
    (cpu_seconds: its process time), simplify_seconds: of the shortcutting after it;
    motions: motion checks spent; length: the path's length in q (m)."""

    solved: bool
    path: np.ndarray
    planner: str
    seed: int
    seconds: float
    cpu_seconds: float
    simplify_seconds: float
    motions: int
    states: int
    length: float
    raw_waypoints: int


def plan(checker: MotionChecker, start, goals, settings: PlannerSettings = PlannerSettings()) -> PlanResult:
    """A path from `start` (n,) to any of `goals` (G, n) (curvatures, 1/m) avoiding the obstacles."""
    base, geometric, util = _ompl()
    arm = checker.arm
    n = len(arm.state_bounds)
    start = np.asarray(start, dtype=float)
    goals = np.atleast_2d(np.asarray(goals, dtype=float))
    if start.shape != (n,) or goals.ndim != 2 or goals.shape[1] != n or len(goals) == 0:
        raise UsageError(f"start, goals: expected ({n},) and (G, {n}) states, got {start.shape} and {goals.shape}")
    if not checker.free(start):
        raise UsageError("start: the arm (grown by the margin) meets an obstacle or leaves its curvature range")
    goals = goals[checker.free(goals)]
    if len(goals) == 0:
        raise UsageError("goal: every goal configuration meets an obstacle or leaves its curvature range")
    w = arm.state_scale
    motions0, states0 = checker.motions_checked, checker.states_checked

    util.setLogLevel(util.LOG_NONE)  # reseeding warns; failures come back as statuses
    util.RNG.setSeed(int(settings.seed) + 1)  # OMPL takes 0 as "pick a random seed"
    space = base.RealVectorStateSpace(n)
    bounds = base.RealVectorBounds(n)
    for i in range(n):
        bounds.setLow(i, -w[i] * arm.state_bounds[i])
        bounds.setHigh(i, w[i] * arm.state_bounds[i])
    space.setBounds(bounds)
    si = base.SpaceInformation(space)

    def kappas(state):
        return np.array([state[i] for i in range(n)]) / w

    si.setStateValidityChecker(lambda state: bool(checker.free(kappas(state))))

    class Motions(base.MotionValidator):
        def checkMotion(self, s1, s2, *last_valid):
            if last_valid:  # pragma: no cover - none of the three planners asks for it
                raise NotImplementedError("checkMotion with lastValid")
            return checker.motion_free(kappas(s1), kappas(s2))

    si.setMotionValidator(Motions(si))
    si.setup()

    def state(values):
        s = si.allocState()
        for i in range(n):
            s[i] = float(values[i])
        return s

    pdef = base.ProblemDefinition(si)
    pdef.addStartState(state(start * w))
    goal = base.GoalStates(si)
    for g in goals:
        goal.addState(state(g * w))
    goal.setThreshold(1e-9)
    pdef.setGoal(goal)
    if settings.planner == "rrtstar":
        objective = base.PathLengthOptimizationObjective(si)
        objective.setCostThreshold(objective.infiniteCost())  # any solution satisfies: stop at the first
        pdef.setOptimizationObjective(objective)
    planner = getattr(geometric, PLANNERS[settings.planner])(si)
    planner.setRange(settings.range)
    if settings.planner != "rrtconnect":
        planner.setGoalBias(settings.goal_bias)
    planner.setProblemDefinition(pdef)
    planner.setup()

    def spent() -> bool:
        return checker.motions_checked - motions0 >= settings.budget or pdef.hasExactSolution()

    wall, cpu = time.perf_counter(), time.process_time()
    planner.solve(base.PlannerTerminationCondition(spent))
    seconds, cpu_seconds = time.perf_counter() - wall, time.process_time() - cpu
    solved = bool(pdef.hasExactSolution())
    path, raw, simplify_seconds, length = np.zeros((0, n)), 0, 0.0, float("nan")
    if solved:
        geometric_path = pdef.getSolutionPath()
        raw = geometric_path.getStateCount()
        t0 = time.perf_counter()
        if settings.simplify:
            geometric.PathSimplifier(si).reduceVertices(geometric_path)
        simplify_seconds = time.perf_counter() - t0
        path = np.array([kappas(s) for s in geometric_path.getStates()])
        length = float(geometric_path.length())
    return PlanResult(solved, path, settings.planner, settings.seed, seconds, cpu_seconds, simplify_seconds,
                      checker.motions_checked - motions0, checker.states_checked - states0, length, raw)

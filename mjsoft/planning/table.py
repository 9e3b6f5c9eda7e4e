"""000's results table: RRT plans for three-segment arms of four thicknesses among obstacles.

000 ("Simulation Results") plans with SoftSim's RRT for arms of thickness 5.0, 4.0, 3.0 and
1.8 cm with maximum curvature 0.044, 0.055, 0.073 and 0.122 1/cm, and reports the successful
plans and their share of the feasible problems (95.2, 92.9, 97.6, 92.9 %: 40, 39, 41 and 39 of
42 each). It gives neither the segment lengths, the scenes, how feasibility was decided, nor a
time per plan. Chosen here (docs/planning.md):

- arms: three segments of 0.24 m (001's segments, the reference arms'), no dead sections, the
  thickness and maximum curvature of each of 000's columns (kappa_max t = 0.22 for all four,
  the same strain the reference arms reach at their rated pressure);
- scenes: `scenes` seeded scenes of `boxes` boxes each (4 segments a box: 20 obstacle
  segments), sides 4-10 cm, centres 0.3-0.7 m from the base within +-81 degrees of the
  straight arm (`random_scene`); the same scenes for every arm;
- problems: per scene and arm, seeded pairs of start and goal configurations, both free, drawn
  uniformly in the curvature box, the direct motion between them blocked (000's RRT plans to a
  goal configuration), drawn until `problems` of them are feasible (7 scenes x 6 = 000's 42 per
  arm) or `draws` were drawn (150): a fixed-length arm cannot pass an obstacle it is on the wrong side
  of, so for the stiffer arms most blocked pairs are infeasible;
- feasibility: the exhaustive grid (`mjsoft.planning.feasibility`), plus any problem a planner
  solves (its path is certified, so a proof); the rows say how many only a planner found, and
  `checks` grid-infeasible problems per scene get a planner run as a check on the grid;
- each planner gets the same budget of motion checks, seeded per problem; time per plan is the
  search's wall time (and process time) of the solved problems, before shortcutting.
"""

from __future__ import annotations

import dataclasses
import statistics
from dataclasses import dataclass

import numpy as np

from mjsoft.errors import UsageError
from mjsoft.planning.feasibility import grid_graph
from mjsoft.planning.motion import MotionChecker
from mjsoft.planning.planners import PLANNERS, PlannerSettings, plan
from mjsoft.planning.softsim import PAPER, SEGMENT_LENGTHS, softsim_arm


@dataclass(frozen=True)
class TableSettings:
    seed: int = 2019
    scenes: int = 7
    problems: int = 6  # feasible problems sought per scene and arm (7 x 6 = 000's 42 per arm)
    draws: int = 150  # most problems drawn per scene and arm while seeking them
    checks: int = 1  # grid-infeasible problems per scene and arm the first planner is run on
    boxes: int = 5  # per scene (4 obstacle segments each)
    lengths: tuple[float, ...] = SEGMENT_LENGTHS
    resolution: int = 41  # grid values per segment for the feasibility sweep
    planners: tuple[str, ...] = ("rrt", "rrtconnect", "rrtstar")
    planner: PlannerSettings = PlannerSettings(budget=5000, range=0.25)
    arms: tuple[tuple[float, float], ...] = tuple((t, k) for t, k, _, _ in PAPER)

    def __post_init__(self):
        for name in ("scenes", "problems", "draws", "boxes"):
            if getattr(self, name) < 1:
                raise UsageError(f"{name}: must be >= 1, got {getattr(self, name)}")
        if self.checks < 0:
            raise UsageError(f"checks: must be >= 0, got {self.checks}")
        unknown = [p for p in self.planners if p not in PLANNERS]
        if unknown or not self.planners:
            raise UsageError(f"planners: choose from {', '.join(PLANNERS)}, got {', '.join(self.planners) or 'none'}")


def random_scene(rng: np.random.Generator, boxes: int) -> np.ndarray:
    """(4 boxes, 4) obstacle segments: the sides of `boxes` random boxes, their centres 0.3-0.7 m
    from the base in the half-plane the arm faces (clear of the base, where a box would block
    almost every shape), sides 4-10 cm."""
    distance = rng.uniform(0.3, 0.7, boxes)
    bearing = rng.uniform(-0.45, 0.45, boxes) * np.pi  # from the straight arm's direction
    centre = np.c_[distance * np.sin(bearing), distance * np.cos(bearing)]
    half = rng.uniform(0.02, 0.05, (boxes, 2))
    x0, z0 = (centre - half).T
    x1, z1 = (centre + half).T
    sides = [np.c_[x0, z0, x1, z0], np.c_[x1, z0, x1, z1], np.c_[x1, z1, x0, z1], np.c_[x0, z1, x0, z0]]
    return np.stack(sides, axis=1).reshape(-1, 4)


def random_problem(checker: MotionChecker, rng: np.random.Generator, tries: int = 10000):
    """(start, goal): free configurations whose direct motion is blocked, or None."""
    bounds = checker.arm.state_bounds
    for _ in range(tries // 100):
        cand = rng.uniform(-1, 1, (100, len(bounds))) * bounds
        free = cand[checker.free(cand)]
        for i in range(0, len(free) - 1, 2):
            if not checker.motion_free(free[i], free[i + 1]):
                return free[i], free[i + 1]
    return None


@dataclass
class Attempt:
    planner: str
    solved: bool
    seconds: float
    cpu_seconds: float
    motions: int
    length: float
    waypoints: int
    verified: bool


@dataclass
class Problem:
    arm: int
    scene: int
    index: int
    start: np.ndarray
    goal: np.ndarray
    grid_feasible: bool
    attempts: dict

    @property
    def feasible(self) -> bool:
        return self.grid_feasible or any(a.solved for a in self.attempts.values())


@dataclass
class TableResult:
    """problems: every problem drawn; grid_seconds: {(arm, scene): seconds of its grid sweep},
    one entry per (arm, scene) finished."""

    settings: TableSettings
    scenes: list
    problems: list
    grid_seconds: dict
    complete: bool = True

    def rows(self, planner: str) -> list[dict]:
        out = []
        for i, (t, k) in enumerate(self.settings.arms):
            probs = [p for p in self.problems if p.arm == i]
            feasible = [p for p in probs if p.feasible]
            solved = [p for p in feasible if planner in p.attempts and p.attempts[planner].solved]
            seconds = [p.attempts[planner].seconds for p in solved]
            cpu = [p.attempts[planner].cpu_seconds for p in solved]
            out.append({
                "planner": planner, "thickness_cm": round(t * 100, 6), "max_curvature_per_cm": round(k / 100, 6),
                "problems": len(probs), "feasible": len(feasible),
                "feasible_grid": sum(p.grid_feasible for p in probs),
                "feasible_planner_only": sum(p.feasible and not p.grid_feasible for p in probs),
                "grid_infeasible_checked": sum(not p.grid_feasible and bool(p.attempts) for p in probs),
                "solved": len(solved),
                "solved_of_feasible": len(solved) / len(feasible) if feasible else None,
                "median_seconds": statistics.median(seconds) if seconds else None,
                "median_cpu_seconds": statistics.median(cpu) if cpu else None,
                "max_seconds": max(seconds) if seconds else None,
                "median_motions": statistics.median([p.attempts[planner].motions for p in solved]) if solved else None,
                "median_length": statistics.median([p.attempts[planner].length for p in solved]) if solved else None,
            })
        return out

    def to_json(self) -> dict:
        s = self.settings
        main = s.planners[0]
        return {
            "settings": settings_json(s),
            "complete": self.complete,
            "rows": self.rows(main),
            "planners": {p: self.rows(p) for p in s.planners},
            "paper": [{"thickness_cm": t * 100, "max_curvature_per_cm": k / 100, "solved": n, "solved_of_feasible": x,
                       "feasible": round(n / x)} for t, k, n, x in PAPER],
            "done": [{"arm": a, "scene": sc, "grid_seconds": t} for (a, sc), t in self.grid_seconds.items()],
            "scenes": [sc.tolist() for sc in self.scenes],
            "problems": [{"arm": p.arm, "scene": p.scene, "index": p.index, "start": p.start.tolist(),
                          "goal": p.goal.tolist(), "grid_feasible": p.grid_feasible,
                          "attempts": {k: dataclasses.asdict(a) for k, a in p.attempts.items()}}
                         for p in self.problems],
        }


def settings_json(s: TableSettings) -> dict:
    return {"seed": s.seed, "scenes": s.scenes, "problems_per_scene": s.problems, "draws": s.draws, "checks": s.checks,
            "boxes": s.boxes, "lengths": list(s.lengths), "resolution": s.resolution, "planners": list(s.planners),
            "planner": dataclasses.asdict(s.planner), "arms": [list(a) for a in s.arms]}


def resume_from(data: dict, settings: TableSettings) -> TableResult:
    """The finished (arm, scene) pairs of a partial table's JSON, to run the rest; its settings
    must be these (the seeds make every pair's problems the same whatever runs before it)."""
    if data.get("settings") != settings_json(settings):
        raise UsageError("--resume: the file was written with other settings; give the same options or a new --json")
    done = {(d["arm"], d["scene"]): d["grid_seconds"] for d in data.get("done", [])}
    problems = []
    for p in data.get("problems", []):
        if (p["arm"], p["scene"]) in done:
            attempts = {k: Attempt(**v) for k, v in p["attempts"].items()}
            problems.append(Problem(p["arm"], p["scene"], p["index"], np.array(p["start"]), np.array(p["goal"]),
                                    p["grid_feasible"], attempts))
    return TableResult(settings, [np.array(sc) for sc in data["scenes"]], problems, done, complete=False)


def _attempt(checker, problem_seed, start, goal, settings: PlannerSettings, name: str) -> Attempt:
    result = plan(checker, start, goal[None], dataclasses.replace(settings, planner=name, seed=problem_seed))
    verified = bool(result.solved and checker.path_free(result.path)
                    and np.allclose(result.path[0], start) and np.allclose(result.path[-1], goal))
    return Attempt(name, result.solved, result.seconds, result.cpu_seconds, result.motions, result.length,
                   len(result.path), verified)


def run_table(settings: TableSettings = TableSettings(), progress=None, checkpoint=None,
              resume: TableResult | None = None) -> TableResult:
    """Every arm in every scene: problems drawn until `problems` are feasible (or `draws` were
    drawn), every planner on each feasible one; of the grid-infeasible ones, `checks` get the
    first planner with the full budget (a check on the grid); should it solve one, the others
    run on it too and it counts as feasible. Scene by scene, every arm in each, so that a run cut
    short has all arms; `checkpoint(result so far)` is called after each (arm, scene), and
    `resume` (a partial result) skips the pairs it has.
    """
    root = np.random.SeedSequence(settings.seed)
    scenes = [random_scene(np.random.default_rng(s), settings.boxes) for s in root.spawn(settings.scenes)]
    problems = list(resume.problems) if resume is not None else []
    grid_seconds = dict(resume.grid_seconds) if resume is not None else {}
    total = len(settings.arms) * settings.scenes
    for s, obstacles in enumerate(scenes):
        for a, (thickness, kmax) in enumerate(settings.arms):
            if (a, s) in grid_seconds:
                continue
            problems.extend(_scene_problems(settings, a, s, softsim_arm(thickness, kmax, settings.lengths), obstacles,
                                            grid_seconds))
            if progress is not None:
                progress(len(grid_seconds), total)
            if checkpoint is not None and len(grid_seconds) < total:
                checkpoint(TableResult(settings, scenes, list(problems), dict(grid_seconds), complete=False))
    return TableResult(settings, scenes, problems, grid_seconds)


def _scene_problems(settings: TableSettings, a: int, s: int, arm, obstacles, grid_seconds: dict) -> list:
    checker = MotionChecker(arm, obstacles, settings.planner.margin)
    grid = grid_graph(checker, settings.resolution)
    rng = np.random.default_rng(np.random.SeedSequence(settings.seed, spawn_key=(1, a, s)))
    out = []
    feasible_count = checks = 0
    for i in range(settings.draws):
        if feasible_count >= settings.problems:
            break
        pair = random_problem(checker, rng)
        if pair is None:
            break
        start, goal = pair
        feasible, _ = grid.connects(start, goal[None])
        problem_seed = int(np.random.SeedSequence(settings.seed, spawn_key=(2, a, s, i)).generate_state(1)[0])
        attempts = {}
        if not feasible and checks < settings.checks:
            checks += 1
            first = settings.planners[0]
            attempts[first] = _attempt(checker, problem_seed, start, goal, settings.planner, first)
        if feasible or any(x.solved for x in attempts.values()):
            feasible_count += 1
            for name in settings.planners:
                if name not in attempts:
                    attempts[name] = _attempt(checker, problem_seed, start, goal, settings.planner, name)
        out.append(Problem(a, s, i, start, goal, feasible, attempts))
    grid_seconds[(a, s)] = grid.seconds
    return out


def format_table(result: TableResult) -> str:
    """Each planner's rows beside 000's: successful plans, % of feasible, time per plan."""
    lines = []
    header = f"{'':32}" + "".join(f"{t * 100:>10.1f}" for t, _ in result.settings.arms)
    lines.append(header.replace(" " * 32, f"{'arm thickness (cm)':32}", 1))
    lines.append(f"{'max curvature (1/cm)':32}" + "".join(f"{k / 100:>10.3f}" for _, k in result.settings.arms))
    lines.append(f"{'000: successful plans':32}" + "".join(f"{n:>10d}" for _, _, n, _ in PAPER))
    lines.append(f"{'000: % of feasible':32}" + "".join(f"{x * 100:>9.1f}%" for _, _, _, x in PAPER))
    rows = result.rows(result.settings.planners[0])
    lines.append(f"{'problems (feasible)':32}" + "".join(f"{r['problems']:>5d} ({r['feasible']:>2d})" for r in rows))
    for name in result.settings.planners:
        rows = result.rows(name)
        label = PLANNERS[name]

        def cell(v, fmt):
            return f"{'-':>10}" if v is None else format(v, fmt)

        lines.append(f"{label + ': successful plans':32}" + "".join(f"{r['solved']:>10d}" for r in rows))
        lines.append(f"{label + ': % of feasible':32}"
                     + "".join(cell(None if r['solved_of_feasible'] is None else r['solved_of_feasible'] * 100,
                                    ">9.1f") + ("%" if r['solved_of_feasible'] is not None else "") for r in rows))
        lines.append(f"{label + ': median s per plan':32}" + "".join(cell(r['median_seconds'], ">10.3f") for r in rows))
        # Wall time is the measure; CPU time says what it would be on an unshared core.
        lines.append(f"{label + ': median CPU s':32}" + "".join(cell(r['median_cpu_seconds'], ">10.3f") for r in rows))
    return "\n".join(lines)

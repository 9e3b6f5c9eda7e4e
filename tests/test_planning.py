"""Planning among obstacles: grown bands, certified motions, OMPL's planners, the feasibility grid,
scenes, goal shapes, timed paths and the two commands."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from mjsoft.cli import main
from mjsoft.errors import UsageError
from mjsoft.planning import PlanarArm
from mjsoft.planning.band import arc_point
from mjsoft.planning.feasibility import grid_graph
from mjsoft.planning.goals import goal_configurations
from mjsoft.planning.motion import MotionChecker
from mjsoft.planning.path import time_path, to_world
from mjsoft.planning.planners import PlannerSettings, plan
from mjsoft.planning.scene import load_scene, scene_from_dict
from mjsoft.planning.softsim import planar_arm, softsim_arm
from mjsoft.spec.arm import SpecError

pytest.importorskip("ompl")

THIN = softsim_arm(0.018, 12.2)
# A wall across the plane with a gap under the base, for the thin arm; two shapes curled up above
# it on the left, the direct motion between them blocked (found on a 25-value grid).
WALL = np.array([[-0.8, 0.3, -0.06, 0.3], [0.06, 0.3, 0.8, 0.3]])
STEP = 24.4 / 24
START = -12.2 + STEP * np.array([7, 6, 1])
GOAL = -12.2 + STEP * np.array([3, 17, 20])


def band_points(arm, kappa, rng, m):
    """m random points of the band: a piece, an arc length and an offset drawn uniformly."""
    p = arm.pieces(kappa)
    i = rng.integers(0, p.count, m)
    s = rng.uniform(0, 1, m) * p.length[i]
    k = p.curvature[i]
    a, b = arc_point(k, s)
    t0, n0 = p.tangent[i], p.normal[i]
    normal = n0 * np.cos(k * s)[:, None] - t0 * np.sin(k * s)[:, None]
    w = rng.uniform(-1, 1, m) * p.half_width[i]
    return p.start[i] + t0 * a[:, None] + n0 * b[:, None] + w[:, None] * normal


def test_a_grown_band_holds_every_point_within_its_margin():
    rng = np.random.default_rng(0)
    arm = PlanarArm((0.24, 0.2, 0.16), (0.05, 0.04, 0.03), (4.4, 5.5, 7.3), dead_lengths=(0.01, 0.01, 0.0))
    for trial in range(40):
        kappa = rng.uniform(-1, 1, 3) * arm.bounds
        grow = rng.uniform(0.001, 0.5 * arm.max_margin)
        p = band_points(arm, kappa, rng, 25)
        heading = rng.uniform(0, 2 * math.pi, 25)
        q = p + grow * rng.uniform(0, 1, 25)[:, None] * np.c_[np.cos(heading), np.sin(heading)]
        for point in q:
            assert arm.collides(kappa, np.r_[point, point][None], margin=grow), (trial, point)
    # past the tip and behind the base too
    tip = arm.tip(np.zeros(3))
    assert arm.collides(np.zeros(3), [[0.0, tip[1] + 0.004, 0.0, tip[1] + 0.004]], margin=0.005)
    assert not arm.collides(np.zeros(3), [[0.0, tip[1] + 0.004, 0.0, tip[1] + 0.004]], margin=0.003)
    assert arm.collides(np.zeros(3), [[0.0, -0.004, 0.0, -0.004]], margin=0.005)
    with pytest.raises(UsageError, match="margin"):
        arm.collides(np.zeros(3), WALL, margin=1.0)


def test_certified_motions_are_free_all_along():
    rng = np.random.default_rng(1)
    checker = MotionChecker(THIN, WALL, 0.002)
    kappa = rng.uniform(-1, 1, (3000, 3)) * THIN.bounds
    free = kappa[checker.free(kappa)]
    a, b = free[:150], free[150:300]
    ok = checker.motions_free(a, b)
    assert ok.any() and not ok.all()
    np.testing.assert_array_equal(ok, [checker.motion_free(x, y) for x, y in zip(a, b)])
    t = np.linspace(0, 1, 2001)[:, None]
    for x, y, certified in zip(a, b, ok):
        if certified:
            assert not np.any(THIN.collides(x + t * (y - x), WALL))
    # the travel bound holds: no backbone point moves further than it
    x, y = a[0], b[0]
    moved = np.linalg.norm(THIN.backbone(y, 400) - THIN.backbone(x, 400), axis=-1).max()
    assert moved <= checker.travel(x, y)


def test_a_motion_through_the_wall_is_rejected():
    checker = MotionChecker(THIN, [[0.08, 0.0, 0.08, 1.0]], 0.002)
    assert checker.free(np.zeros(3))
    bent = np.array([4.0, 0.0, 0.0])  # bends through x = 0.08 on the way
    assert not checker.free(bent) or not checker.motion_free(np.zeros(3), bent)
    assert not checker.motion_free(np.zeros(3), np.array([-4.0, 8.0, 8.0]))


@pytest.mark.parametrize("name", ["rrt", "rrtconnect", "rrtstar"])
def test_planners_solve_seeded_and_deterministic(name):
    checker = MotionChecker(THIN, WALL, 0.002)
    start, goal = START, GOAL[None]
    assert checker.free(start) and checker.free(goal[0]) and not checker.motion_free(start, goal[0])
    settings = PlannerSettings(planner=name, seed=3, budget=4000, range=0.25)
    first = plan(checker, start, goal, settings)
    again = plan(checker, start, goal, settings)
    assert first.solved
    np.testing.assert_array_equal(first.path, again.path)
    assert first.motions == again.motions
    np.testing.assert_allclose(first.path[0], start)
    np.testing.assert_allclose(first.path[-1], goal[0], atol=1e-9)
    assert checker.path_free(first.path)
    other = plan(checker, start, goal, PlannerSettings(planner=name, seed=4, budget=4000, range=0.25))
    assert other.motions != first.motions or not np.array_equal(other.path, first.path)


def test_planner_refuses_a_blocked_start_or_goal():
    checker = MotionChecker(THIN, WALL, 0.002)
    with pytest.raises(UsageError, match="start"):
        plan(checker, np.array([20.0, 0.0, 0.0]), np.zeros((1, 3)))  # beyond its reach
    bent = np.array([0.0, 12.0, 0.0])  # through the wall
    assert not checker.free(bent)
    with pytest.raises(UsageError, match="goal"):
        plan(checker, np.zeros(3), bent[None])


def test_feasibility_grid_on_a_one_segment_arm():
    # One segment, a post at x = 0.1: bending right past it is blocked; the free curvatures are
    # an interval, the grid's component must be exactly the free nodes left of the block.
    arm = PlanarArm((0.3,), 0.02, 6.0)
    post = np.array([[0.1, 0.20, 0.1, 0.26]])
    checker = MotionChecker(arm, post, 0.002)
    grid = grid_graph(checker, 61)
    kappa = grid.nodes[:, 0]
    free = grid.free.reshape(-1)
    assert not free.all() and free[0] and free[-1]
    ok, path = grid.connects(np.array([-5.0]), np.array([[1.0]]))
    assert ok and checker.path_free(path)
    assert not grid.connects(np.array([-5.0]), np.array([[5.9]]))[0]  # beyond the post
    first_blocked = kappa[~free].min()
    assert np.all(free[kappa < first_blocked])


def test_grid_agrees_with_a_planner_on_a_wall_with_a_gap():
    checker = MotionChecker(THIN, WALL, 0.002)
    grid = grid_graph(checker, 25)
    start, goal = START, GOAL
    ok, path = grid.connects(start, goal[None])
    assert ok and checker.path_free(path)
    assert np.allclose(path[0], start) and np.allclose(path[-1], goal)


def test_goal_shapes_reach_the_tip_and_avoid_the_obstacles():
    checker = MotionChecker(THIN, WALL, 0.002)
    goals = goal_configurations(checker, (-0.3, 0.2), tolerance=0.002, attempts=12)
    assert len(goals) >= 2
    np.testing.assert_allclose(THIN.tip(goals), np.broadcast_to([-0.3, 0.2], (len(goals), 2)), atol=0.002)
    assert checker.free(goals).all()
    with pytest.raises(UsageError, match="out of this arm's reach"):
        goal_configurations(checker, (0.0, 1.0), attempts=2)


def test_timed_path_keeps_every_point_below_the_speed():
    checker = MotionChecker(THIN, WALL, 0.002)
    path = np.array([[0.0, 0.0, 0.0], [3.0, -2.0, 1.0], [-3.0, 9.0, -6.0], [-3.0, 9.0, -6.0]])
    timed = time_path(checker, path, 0.05)
    t, k = timed.sample(0.05)
    pts = THIN.backbone(k, 200)
    speed = np.linalg.norm(np.diff(pts, axis=0), axis=-1).max() / 0.05
    assert speed <= 0.05 * (1 + 1e-9)
    np.testing.assert_allclose(timed.at(timed.duration), path[-1])
    np.testing.assert_allclose(timed.at(-1.0), path[0])


def test_arm_frame_points_in_the_world_of_a_hanging_arm():
    from mjsoft.spec.reference import load_arm

    spec = load_arm("80-65-50")  # base at (0, 0, 1), pointing down
    np.testing.assert_allclose(to_world(spec, [[0.1, 0.3]]), [[0.1, 0.0, 0.7]], atol=1e-15)


# --- scenes -----------------------------------------------------------------------------------------


def test_shipped_scenes_load():
    reef = load_scene("plan-reef")
    assert reef.obstacles.shape == (20, 4) and reef.start == (2.0, -2.0, 0.0)
    assert reef.planner.planner == "rrtconnect" and reef.timing.speed == pytest.approx(0.05)
    rock = load_scene("plan-rock")
    assert rock.obstacles.shape == (4, 4)


@pytest.mark.parametrize("data, message", [
    ({"obstacles": [{"box": [0, 0, 1]}]}, r"obstacles\[0\]\.box: expected 4 values"),
    ({"obstacles": [{"box": [1, 0, 0, 1]}]}, r"obstacles\[0\]\.box: needs xmin < xmax"),
    ({"obstacles": [{"segment": [0, 0, 1, 1], "box": [0, 0, 1, 1]}]}, r"obstacles\[0\]: give exactly one"),
    ({"obstacles": [{"segmnt": [0, 0, 1, 1]}]}, r"obstacles\[0\]\.segmnt: unknown field \(did you mean 'segment'"),
    ({"obstacles": [{"segment": ["1 psi", 0, 1, 1]}]}, r"obstacles\[0\]\.segment\[0\]: unit 'psi'"),
    ({"planner": {"planner": "prm"}}, r"planner\.planner: must be one of"),
    ({"planner": {"margin": "-1 mm"}}, r"planner\.margin: must be > 0"),
    ({"planner": {"budget": 2.5}}, r"planner\.budget: must be a whole number"),
    ({"start": [0, "x"]}, r"start\[1\]: expected a curvature"),
    ({"goal_tolerance": "0 mm"}, r"goal_tolerance: must be > 0"),
    ({"timing": {"speed": "5 mm"}}, r"timing\.speed: unit 'mm' is not a velocity"),
    ({"obstacle": []}, r"obstacle: unknown field \(did you mean 'obstacles'"),
])
def test_scene_errors_name_the_field(data, message):
    with pytest.raises(SpecError, match=message):
        scene_from_dict(data)


def test_scene_file_errors_name_the_file(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('[[obstacles]]\nbox = [0, 0, 1]\n')
    with pytest.raises(SpecError, match=r"bad.toml: obstacles\[0\]\.box"):
        load_scene(bad)


def test_planar_arm_names():
    arm, spec = planar_arm("softsim-3.0")
    assert spec is None and arm.thickness == (0.03,) * 3 and arm.max_curvature == (7.3,) * 3
    arm, spec = planar_arm("80-65-50")
    assert spec.name == "80-65-50" and arm.n_segments == 3
    with pytest.raises(UsageError, match="softsim-5.0"):
        planar_arm("softsim-2")


# --- commands ---------------------------------------------------------------------------------------


def test_plan_command_writes_the_plan_and_its_picture(tmp_path, capsys):
    out, png = tmp_path / "plan.json", tmp_path / "plan.png"
    code = main(["plan", "80-65-50", "plan-rock", "--goal", "-0.12", "640mm", "--json", str(out), "--png", str(png)])
    assert code == 0
    data = json.loads(out.read_text())
    assert data["solved"] and data["arm"]["spec"] == "80-65-50"
    assert data["tip_error"] <= data["scene"]["goal_tolerance"]
    path = data["path"]
    assert path["times"][0] == 0 and len(path["times"]) == len(path["curvatures"]) == len(path["tip_world"])
    np.testing.assert_allclose(path["tip_world"][-1], [-0.12, 0.0, 1.0 - 0.64], atol=0.005)
    assert png.stat().st_size > 10_000
    assert "solved in" in capsys.readouterr().out


@pytest.mark.parametrize("argv, message", [
    (["plan", "80-65-50", "plan-rock", "--goal", "0", "2"], "out of this arm's reach"),
    (["plan", "spatial-2seg", "plan-rock", "--goal", "0", "0.2"], "not a planar arm"),
    (["plan", "80-65-50", "plan-rock", "--goal", "0", "1 psi"], "--goal: unit 'psi'"),
    (["plan", "80-65-50", "plan-rock", "--goal", "0", "0.6", "--start", "0", "0"], "--start: 80-65-50 has 3"),
    (["plan", "80-65-50", "no-such-scene", "--goal", "0", "0.6"], "no-such-scene"),
])
def test_plan_command_errors(argv, message, capsys):
    assert main(argv) == 2
    assert message in capsys.readouterr().err


def test_experiment_plan_writes_the_issues_json(tmp_path, capsys):
    out = tmp_path / "table.json"
    code = main(["experiment", "plan", "--scenes", "1", "--problems", "1", "--draws", "2", "--planners", "rrtconnect",
                 "--budget", "300", "--resolution", "15", "--json", str(out)])
    assert code == 0
    data = json.loads(out.read_text())
    assert [r["thickness_cm"] for r in data["rows"]] == [5.0, 4.0, 3.0, 1.8]
    assert [r["max_curvature_per_cm"] for r in data["rows"]] == [0.044, 0.055, 0.073, 0.122]
    for row in data["rows"]:
        assert {"problems", "feasible", "solved", "solved_of_feasible", "median_seconds"} <= set(row)
        assert row["solved"] <= row["feasible"] <= row["problems"]
    assert [p["solved_of_feasible"] for p in data["paper"]] == [0.952, 0.929, 0.976, 0.929]
    assert "000: % of feasible" in capsys.readouterr().out


def test_experiment_plan_resumes_a_run_cut_short(tmp_path, capsys):
    out = tmp_path / "table.json"
    argv = ["experiment", "plan", "--scenes", "2", "--problems", "1", "--draws", "2", "--planners", "rrtconnect",
            "--budget", "200", "--resolution", "11", "--json", str(out)]
    assert main(argv) == 0
    full = json.loads(out.read_text())
    cut = dict(full, complete=False, done=full["done"][:3])
    kept = {(d["arm"], d["scene"]) for d in cut["done"]}
    cut["problems"] = [p for p in full["problems"] if (p["arm"], p["scene"]) in kept]
    out.write_text(json.dumps(cut))
    assert main(argv + ["--resume"]) == 0
    again = json.loads(out.read_text())
    assert again["complete"] and len(again["done"]) == 8
    for a, b in zip(full["rows"], again["rows"]):
        assert (a["problems"], a["feasible"], a["solved"]) == (b["problems"], b["feasible"], b["solved"])
    assert [p["start"] for p in again["problems"]] == [p["start"] for p in full["problems"]]
    assert main(argv[:-2] + ["--budget", "300", "--json", str(out), "--resume"]) == 2
    assert "other settings" in capsys.readouterr().err

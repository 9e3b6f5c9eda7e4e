"""The dm_control tasks, their Gymnasium registration, the expert's models and run-task's logs."""

from __future__ import annotations

import json

import numpy as np
import pytest

import mjsoft.envs as envs
from mjsoft.envs import arena
from mjsoft.envs.base import ActionError, environment
from mjsoft.envs.episodes import run_episodes, summary
from mjsoft.envs.expert import make_policy
from mjsoft.envs.tip_control import SpatialModel, TipController, chamber_pressures
from mjsoft.errors import MjsoftError
from mjsoft.logs import DISPLAY_RATE, LogReader
from mjsoft.logs.reader import MODEL_MJB, MODEL_MJB_ZST
from mjsoft.logs.replay import check
from mjsoft.mechanics.chambers import ChamberStatics
from mjsoft.spec.reference import load_arm


@pytest.fixture(scope="module")
def pick_env():
    return envs.load("pick_place", seed=3)


@pytest.fixture(scope="module")
def reach_env():
    return envs.load("reach", seed=3)


# --- the models the expert inverts, against the project's own -----------------------------------


def test_chamber_pressures_invert_the_statics():
    spec = load_arm("spatial-2seg")
    statics = ChamberStatics.from_segment(spec.segments[0])
    rng = np.random.default_rng(0)
    for _ in range(20):
        p = rng.uniform(0, 90e3, 3)
        p[rng.integers(3)] = 0.0
        s = statics.solve(p)
        u = s.curvature * np.array([np.cos(s.phi), np.sin(s.phi)])
        np.testing.assert_allclose(chamber_pressures(statics, u, s.arc_length), p, atol=1e-6 * 90e3)


def test_linear_statics_equal_chamber_statics():
    spec = load_arm("spatial-2seg")
    model = SpatialModel(spec, 0.0)
    p = np.random.default_rng(1).uniform(0, 90e3, (50, 2, 3))
    kappa, phi, length = model.shapes(p)
    for i, st in enumerate(model.statics):
        ref = st.solve(p[:, i])
        np.testing.assert_allclose(kappa[:, i], ref.curvature, rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(length[:, i], ref.arc_length, rtol=1e-12)
        np.testing.assert_allclose(np.cos(phi[:, i] - ref.phi), 1.0, atol=1e-10)


@pytest.mark.parametrize("arm, target", [("spatial-2seg", (0.03, -0.02, 0.36)), ("80-65-50", (-0.08, 0.0, 0.30))])
def test_damping_moves_the_model_tool_against_its_velocity(arm, target):
    """The damping term: the model's tool point displaced by -gain x the measured velocity (small,
    unbounded case), on both the spatial (pressures) and the planar (curvatures) model."""
    controller = TipController(load_arm(arm))
    controller.pressures_for(np.array(target))
    velocity = np.array([0.004, 0.0, -0.002]) if arm == "80-65-50" else np.array([0.004, -0.003, 0.002])
    before = controller.pressures.copy()
    moved = controller.damping_pressures(velocity) + before
    q = controller.q.copy()
    if controller.spatial:
        shift = controller.model.tool(moved.reshape(2, 3))[:3] - controller.model.tool(before.reshape(2, 3))[:3]
    else:  # the planar model's configuration is the curvature: compare through the solved one
        controller.q = q + np.linalg.lstsq(controller.position_jacobian(), -controller.gains.damping
                                           * (velocity @ controller.rotation), rcond=None)[0]
        shift = controller.model.tool(controller.q)[:3] - controller.model.tool(q)[:3]
        np.testing.assert_allclose(controller.model.feasible(controller.q)[0], moved, rtol=0.05, atol=20.0)
    np.testing.assert_allclose(controller.rotation @ shift, -controller.gains.damping * velocity, atol=2e-5)


def test_task_timestep_tracks_a_short_step():
    """pick_place's 4 ms step against 1 ms on the same actions (approach and grasp): the tip and the
    object follow the short step's run within 3 mm at every control instant."""
    runs, actions = [], None
    for dt in (envs.task_class("pick_place").default_timestep, 0.001):
        task = envs.make_task("pick_place", seed=0, timestep=dt)
        env = environment(task)
        policy = make_policy("expert", task, env.action_spec())
        task.seed_next_episode(1)
        step, trace, taken = env.reset(), [], []
        for k in range(200):  # 8 s: above the object, down onto it with suction, lifting
            action = policy(step) if actions is None else actions[k]
            taken.append(action)
            step = env.step(action)
            trace.append(np.r_[env.physics.tip_position(), env.physics.object_position()])
        actions = actions or taken
        runs.append(np.array(trace))
    assert env.physics.model.opt.timestep == 0.001
    error = np.abs(runs[0] - runs[1]).max()
    assert error < 0.003, error


# --- the scene ------------------------------------------------------------------------------------


def test_scene_has_contact_and_the_parts(pick_env):
    physics = pick_env.physics
    m = physics.arm.model
    assert not m.opt.disableflags & 1  # mjDSBL_CONTACT is bit 0
    for name in (arena.PAD_BODY, arena.OBJECT_BODY, arena.CUP_BODY, arena.FLOOR_GEOM, arena.SUCTION):
        assert physics.has(name)
    # the object rests on the floor after the settle, a little denser than water
    pick_env.reset()
    tank = pick_env.task.tank
    from mjsoft.envs.pick_place import OBJECT
    assert abs(physics.object_position()[2] - (tank.floor_height + OBJECT.half_height)) < 2e-3
    assert np.linalg.norm(physics.object_velocity()) < 0.01


def test_suction_lifts_the_object_by_contact_only(pick_env):
    """Adhesion at the pad's contact lifts the object against its net weight (no weld, no teleport)."""
    from mjsoft.envs.expert import make_policy

    task = pick_env.task
    policy = make_policy("expert", task, pick_env.action_spec())
    lifted = []
    for seed in (0, 1, 4):
        task.seed_next_episode(seed)
        step = pick_env.reset()
        z0, best = pick_env.physics.object_position()[2], 0.0
        for _ in range(500):
            step = pick_env.step(policy(step))
            if task.holding:
                best = max(best, pick_env.physics.object_position()[2] - z0)
        lifted.append(best)
    assert max(lifted) > 0.003, lifted
    assert pick_env.physics.arm.model.neq == 0  # no equality at all: the base sits on its mount spring


# --- actions ----------------------------------------------------------------------------------------


@pytest.mark.parametrize("bad, message", [(np.zeros(3), "expected shape"), (np.zeros(7, dtype=int), "dtype"),
                                          (np.full(7, np.nan), "not finite")])
def test_bad_actions_are_one_line_errors(pick_env, bad, message):
    pick_env.reset()
    with pytest.raises(ActionError, match=message) as info:
        pick_env.step(bad)
    assert "\n" not in str(info.value) and isinstance(info.value, MjsoftError)


def _fuzz(env, steps: int, seed: int) -> tuple[int, int]:
    rng = np.random.default_rng(seed)
    spec = env.action_spec()
    ratings = env.physics.ratings
    step, episodes, lasts = env.reset(), 1, 0
    for _ in range(steps):
        # random actions, partly out of bounds (clipped), float32 and float64
        action = rng.uniform(-0.5, 1.5, spec.shape).astype(rng.choice([np.float32, np.float64]))
        step = env.step(action)
        for value in step.observation.values():
            assert np.all(np.isfinite(value))
        assert np.all(env.physics.commanded_pressures() <= ratings) and np.all(env.physics.commanded_pressures() >= 0)
        assert np.all(env.physics.pressures() <= ratings * (1 + 1e-9))
        assert np.isfinite(step.reward)
        if step.last():
            lasts += 1
            assert step.discount in (0.0, 1.0)
            step = env.reset()
            episodes += 1
    return episodes, lasts


@pytest.mark.parametrize("task", ["reach", "pick_place"])
def test_fuzz_random_actions(task):
    """1,000 random actions: no NaN, no pressure beyond a rating, episodes end at their limit."""
    env = envs.load(task, seed=11)
    env.task.time_limit = 4.0  # several episodes within the 1,000 steps
    env = environment(env.task)
    episodes, lasts = _fuzz(env, 1000, seed=5)
    assert lasts == episodes - 1 >= 9  # 100 decisions per 4 s episode


# --- the experts --------------------------------------------------------------------------------------


def test_reach_expert_succeeds(tmp_path):
    task = envs.make_task("reach", seed=0)
    results = run_episodes(task, "expert", 2, seed=0, log_dir=tmp_path)
    out = summary(results)
    assert out["success_rate"] == 1.0
    assert all(0 < e["seconds_to_success"] < task.time_limit for e in out["episodes"])


def test_pick_place_expert_succeeds_on_a_randomized_arm():
    task = envs.make_task("pick_place", seed=0, randomize_arm=True)
    (result,) = run_episodes(task, "expert", 1, seed=1001, log_dir=None)
    assert result.success and result.seconds_to_success < task.time_limit
    assert result.object_to_cup_m < arena.CupSpec().inner_radius


def test_pick_place_log_replays_with_object_and_gripper(tmp_path):
    task = envs.make_task("pick_place", seed=0)
    task.time_limit = 3.0
    (result,) = run_episodes(task, "expert", 1, seed=2, log_dir=tmp_path)
    reader = LogReader(result.log)
    outcome = check(reader)
    assert outcome.largest == 0.0 and outcome.model_identical
    # the scene's MJB is attached compressed; display frames on the recorder's grid, not one per
    # control step (each env.step is a rollout of its own)
    assert reader.attachment(MODEL_MJB_ZST) and reader.attachment(MODEL_MJB, missing_ok=True) is None
    frames = [t for _, t, _ in reader.messages(["/tf"])]
    assert len(frames) <= task.time_limit * DISPLAY_RATE + 2
    # the scene drawn from the model holds the object, the gripper and the cup
    scene = next(msg for topic, _, msg in reader.messages(["/scene/arm"]))
    frames = {e.frame_id for e in scene.entities}
    assert {arena.PAD_BODY, arena.OBJECT_BODY, arena.CUP_BODY} <= frames
    tf = next(msg for topic, _, msg in reader.messages(["/tf"]))
    assert arena.OBJECT_BODY in {t.child_frame_id for t in tf.transforms}


def test_run_task_cli_json(tmp_path, capsys):
    from mjsoft.cli import main

    out = tmp_path / "out.json"
    rc = main(["run-task", "reach", "--episodes", "1", "--seed", "4", "--json", str(out),
               "--log-dir", str(tmp_path / "logs")])
    assert rc in (0, None)
    data = json.loads(out.read_text())
    assert set(data) == {"success_rate", "episodes"}
    assert {"seed", "success", "seconds_to_success", "object_to_cup_m"} <= set(data["episodes"][0])
    assert main(["replay", data["episodes"][0]["log"], "--check"]) in (0, None)


def test_run_task_rejects_a_planar_arm_for_pick_place():
    with pytest.raises(MjsoftError, match="spatial arm"):
        envs.make_task("pick_place", arm="80-65-50")


def test_same_seed_same_episode():
    a, b = envs.load("pick_place", seed=0), envs.load("pick_place", seed=0)
    for env in (a, b):
        env.task.seed_next_episode(7)
        env.reset()
        for _ in range(5):
            env.step(np.full(7, 0.2))
    np.testing.assert_array_equal(a.physics.data.qpos, b.physics.data.qpos)


# --- Gymnasium ------------------------------------------------------------------------------------------


@pytest.mark.parametrize("env_id", ["mjsoft/Reach-v0", "mjsoft/PickPlace-v0"])
def test_gymnasium_env_checker(env_id):
    gymnasium = pytest.importorskip("gymnasium", reason="the [gym] extra is not installed")
    from gymnasium.utils.env_checker import check_env

    import mjsoft.envs.gym  # noqa: F401 - registers the environments

    env = gymnasium.make(env_id)
    check_env(env.unwrapped, skip_render_check=True)
    obs, info = env.reset(seed=1)
    assert env.observation_space.contains(obs) and info["episode_seed"] == 1

"""Plans run on the MuJoCo arm: obstacles as geoms, the posed start, contacts and the tip's deviation."""

from __future__ import annotations

import json

import mujoco
import numpy as np
import pytest

from mjsoft.cli import main
from mjsoft.experiments.plan_run import ExecutionSettings, execute_plan, obstacles_mjspec, pose_at_rest
from mjsoft.logs.replay import check
from mjsoft.planning.path import TimedPath, to_world
from mjsoft.planning.softsim import planar_arm
from mjsoft.sim.arm_sim import ArmSim

pytest.importorskip("ompl")  # the command tests plan first

ARM, SPEC = planar_arm("80-65-50")
# A short plan: straight to a bend towards +x of every segment, in 6 s.
BEND = TimedPath(np.array([0.0, 6.0]), np.array([[0.0, 0.0, 0.0], [2.0, 2.0, 2.0]]))
# A wall at x = 0.3 m across the depths the arm sweeps through as it bends towards +x, and the
# same wall mirrored to where the arm never goes.
WALL = np.array([[0.3, 0.45, 0.3, 0.8]])
CLEAR = np.array([[-0.3, 0.45, -0.3, 0.8]])
SHORT = ExecutionSettings(lead_in=0.5, settle=2.0)


def test_obstacle_geoms_lie_on_their_segments():
    segments = np.array([[0.1, 0.3, 0.2, 0.4], [-0.2, 0.5, -0.2, 0.7]])
    model = obstacles_mjspec(SPEC, segments, wall=0.004).compile()
    assert not model.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_CONTACT
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    for k, (x0, z0, x1, z1) in enumerate(segments):
        g = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, f"obstacle_{k}")
        p0, p1 = to_world(SPEC, np.array([[x0, z0], [x1, z1]]))
        np.testing.assert_allclose(data.geom_xpos[g], (p0 + p1) / 2, atol=1e-12)
        axis = data.geom_xmat[g].reshape(3, 3)[:, 0]
        length = np.linalg.norm(p1 - p0)
        np.testing.assert_allclose(abs(axis @ (p1 - p0)), length, atol=1e-9)
        np.testing.assert_allclose(model.geom_size[g], [length / 2 + 0.002, max(ARM.thickness), 0.002])
    arm_geom = int(np.flatnonzero(model.geom_contype == 2)[0])  # every arm geom meets every obstacle
    assert model.geom_contype[arm_geom] & model.geom_conaffinity[g] or model.geom_contype[g] & model.geom_conaffinity[
        arm_geom]


def test_the_posed_arm_is_the_pcc_shape():
    sim = ArmSim(SPEC)
    kappa = np.array([-2.0, 1.0, 3.5])
    pose_at_rest(sim, kappa)
    np.testing.assert_allclose(sim.curvatures(), kappa, atol=0.01)  # 1/m, from the plates' markers
    tip = (np.asarray(sim.tip_pose()[0]) - SPEC.base.position) * [1, 1, -1]  # the arm hangs down
    np.testing.assert_allclose(tip[[0, 2]], ARM.tip(kappa), atol=1e-3)
    assert sim.pressures().max() > 0 and np.all(sim.data.qvel == 0)


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    out = tmp_path_factory.mktemp("execute")
    return {name: execute_plan(SPEC, ARM, BEND, obstacles, "quasistatic", settings=SHORT, log=out / f"{name}.mcap")
            for name, obstacles in (("clear", CLEAR), ("wall", WALL))}


def test_a_clear_plan_touches_nothing_and_follows_the_plan(runs):
    run = runs["clear"]
    assert run.contacts.steps == 0 and run.contacts.max_force == 0 and run.contacts.obstacles == ()
    assert not run.tracked[0] and run.tracked[-1]  # deviations from the plan's start on
    tracking, path = run.deviation("tracking"), run.deviation("path")
    assert 0 < path["rms"] <= tracking["rms"] <= tracking["max"]
    # The plan is the PCC model at rest lengths; the simulated segments shorten as they bend (by
    # 6 cm at the tip for this bend, measured) and lag the plan, so the tip stays centimetres off
    # it, not the decimetres a wrong frame or sign gives.
    assert tracking["max"] < 0.15 and run.end_error < 0.1


def test_a_wall_across_the_plan_is_hit_and_holds_the_arm_back(runs):
    clear, run = runs["clear"], runs["wall"]
    c = run.contacts
    assert c.steps > 0 and c.obstacles == (0,) and c.most >= 1
    assert c.max_penetration > 0 and c.max_force > 0 and SHORT.lead_in < c.first_time < SHORT.lead_in + 6.0
    # The wall stops the arm short of the plan's end (the tip still sits on the planned path,
    # where it was stopped).
    assert run.end_error > clear.end_error + 0.05
    assert run.deviation("tracking")["max"] > clear.deviation("tracking")["max"] + 0.05
    data = run.to_json()
    assert data["contacts"]["steps"] == c.steps and data["deviation"]["tracking"]["rms"] > 0


def test_an_executed_plan_replays_bit_for_bit(runs):
    result = check(runs["wall"].log)  # the obstacles are in the logged model, the posed start in its keyframe
    assert result.model_identical is not False and result.largest == 0


def test_plan_command_executes_the_plan(tmp_path, capsys):
    out, log = tmp_path / "plan.json", tmp_path / "run.mcap"
    code = main(["plan", "80-65-50", "plan-rock", "--goal", "-0.12", "640mm", "--speed", "100mm/s", "--execute",
                 "--controller", "quasistatic", "--lead-in", "0.5", "--settle", "500ms", "--log", str(log),
                 "--json", str(out)])
    assert code == 0
    run = json.loads(out.read_text())["execution"]
    assert run["controller"] == "quasistatic" and run["contacts"]["steps"] == 0
    assert run["settings"]["lead_in"] == 0.5 and run["settings"]["settle"] == 0.5
    assert 0 < run["deviation"]["path"]["rms"] < 0.08 and log.exists() and run["log"] == str(log)
    assert "contacts: none" in capsys.readouterr().out


@pytest.mark.parametrize("argv, message", [
    (["plan", "softsim-5.0", "plan-rock", "--goal", "0.1", "0.6", "--execute"], "exist only in the plane"),
    (["plan", "80-65-50", "plan-rock", "--goal", "-0.12", "0.64", "--execute", "--controller", "nope"], "nope"),
    (["plan", "80-65-50", "plan-rock", "--goal", "-0.12", "0.64", "--lead-in", "1"], "--lead-in: only with --execute"),
    (["plan", "80-65-50", "plan-rock", "--goal", "-0.12", "0.64", "--execute", "--settle", "-1"], "--settle"),
])
def test_plan_execute_errors(argv, message, capsys):
    assert main(argv) == 2
    assert message in capsys.readouterr().err

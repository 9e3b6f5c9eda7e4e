"""The generated MJCF: loadable, current with the generator, seeded variation."""

import mujoco
import numpy as np
import pytest
from conftest import MODELS, reference

from mjsoft.build.generator import arm_mjcf, arm_mjspec, arm_model, arm_model_and_mjcf
from mjsoft.sim.arm_sim import ArmSim
from mjsoft.spec.reference import REFERENCE_ARMS
from mjsoft.spec.variation import NO_VARIATION, Variation, randomize


@pytest.mark.parametrize("name", REFERENCE_ARMS)
def test_committed_mjcf_is_current_with_the_generator(name):
    committed = (MODELS / f"{name}.xml").read_text()
    assert arm_mjcf(reference(name)) == committed, (
        f"models/{name}.xml is out of date: run `mjsoft build models/*.toml`")


@pytest.mark.parametrize("name", ["80-65-50", "spatial-2seg"])
def test_committed_mjcf_loads_in_mujoco_and_dm_control(name):
    model = mujoco.MjModel.from_xml_path(str(MODELS / f"{name}.xml"))
    spec = reference(name)
    assert model.nu == sum(s.n_actuators for s in spec.segments)
    names = [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, b) for b in range(1, model.nbody)]
    plates = [n for n in names if "_drag" not in n]
    assert len(plates) == sum(s.plates - 1 for s in spec.segments) + 1
    # Round hulls (the spatial arm's body) get two drag boxes per body, the others one.
    assert len(names) - len(plates) == len(plates) * (2 if spec.segments[0].body is not None else 1)
    from dm_control import mjcf

    root = mjcf.from_xml_string((MODELS / f"{name}.xml").read_text())
    assert len(root.find_all("actuator")) == model.nu


def test_no_self_collision_and_no_contact_by_default():
    model = arm_model(reference("80-65-50"))
    assert model.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_CONTACT
    arm = [g for g in range(model.ngeom) if model.geom_bodyid[g] > 0]
    # contype/conaffinity never pair two arm geoms, even with contact enabled.
    for a in arm[:5]:
        for b in arm:
            assert not (model.geom_contype[a] & model.geom_conaffinity[b]
                        or model.geom_contype[b] & model.geom_conaffinity[a])


@pytest.mark.parametrize("name", ["80-65-50", "spatial-2seg"])
def test_every_body_meets_the_water_through_its_drag_boxes_and_floats(name):
    spec = reference(name)
    model = arm_model(spec)
    assert model.opt.density == 1000.0 and model.opt.viscosity == 0.0
    for b in range(1, model.nbody):
        geoms = range(model.body_geomadr[b], model.body_geomadr[b] + model.body_geomnum[b])
        wet = [g for g in geoms if model.geom_fluid[g, 0] > 0]
        if "_drag" in mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, b):
            # A drag box: no geom (MuJoCo's inertia-box model), weightless next to its body.
            assert not wet and model.body_mass[b] < 1e-3 * model.body_mass[model.body_parentid[b]]
            continue
        # A plate body: one ellipsoid geom, so MuJoCo gives it no inertia-box drag of its own
        # inertia; a coefficient-free speck, or the tip sphere with a sphere's drag.
        assert len(wet) == 1
        coefs = model.geom_fluid[wet[0], 1:6]
        assert np.all(coefs == 0) or (model.geom_type[wet[0]] == mujoco.mjtGeom.mjGEOM_SPHERE
                                      and coefs[0] > 0 and np.all(coefs[1:] == 0))
        assert model.body_gravcomp[b] > 0
        children = [c for c in range(model.nbody) if model.body_parentid[c] == b
                    and "_drag" in mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, c)]
        assert children


def test_same_seed_same_arm_other_seed_other_arm():
    spec = reference("80-65-50")
    a, b, c = randomize(spec, 7), randomize(spec, 7), randomize(spec, 8)
    assert a == b and a != c
    ma, mb, mc = arm_model(a), arm_model(b), arm_model(c)
    for field in ("body_mass", "jnt_stiffness", "actuator_gainprm", "actuator_dynprm", "dof_damping", "site_pos",
                  "wrap_prm"):
        assert np.array_equal(getattr(ma, field), getattr(mb, field)), field
    assert not np.array_equal(ma.jnt_stiffness, mc.jnt_stiffness)
    assert arm_mjcf(a) == arm_mjcf(b)


def test_variation_stays_within_its_bounds():
    spec = reference("80-65-50")
    bounds = Variation(stiffness=0.1, area=0.05, mass=0.05, damping=0.2, lag=0.2, offset=0.001)
    for seed in range(20):
        arm = randomize(spec, seed, bounds)
        for seg, ref in zip(arm.segments, spec.segments):
            assert abs(seg.actuator.passive_stiffness / ref.actuator.passive_stiffness - 1) <= 0.1
            assert abs(seg.actuator.pressure_lag / ref.actuator.pressure_lag - 1) <= 0.2
            assert abs(seg.plate.density / ref.plate.density - 1) <= 0.05
            assert abs(seg.offset - ref.offset) <= 0.001
    assert randomize(spec, 3, NO_VARIATION) == spec


def test_randomized_arms_simulate_the_same_bits():
    spec = randomize(reference("80-65-35"), 11)
    runs = []
    for _ in range(2):
        sim = ArmSim(spec)
        sim.set_pressure(0, 0, 60e3)
        sim.run(1.0)
        runs.append(np.concatenate([sim.data.qpos, sim.data.qvel, sim.data.act]))
    assert np.array_equal(runs[0], runs[1])


def test_readings_describe_the_state_after_the_step_and_do_not_change_it():
    """mj_step leaves positions at the state before the step; ArmSim's readings refresh them,
    and refreshing (mj_forward) leaves the trajectory bit for bit as it was."""
    spec = reference("80-65-50")
    quiet, watched = ArmSim(spec), ArmSim(spec)
    for sim in (quiet, watched):
        sim.set_pressure(0, 0, 60e3)
    for _ in range(50):
        quiet.step()
        watched.step()
        tip = watched.tip_pose()[0]
        expected = watched.data.site_xpos[watched._tip].copy()
        mujoco.mj_kinematics(watched.model, watched.data)
        assert np.array_equal(tip, watched.data.site_xpos[watched._tip]) and np.array_equal(tip, expected)
        watched.base_wrench()
    for field in ("qpos", "qvel", "act", "qacc_warmstart"):
        assert np.array_equal(getattr(quiet.data, field), getattr(watched.data, field)), field


def model_bytes(model) -> bytes:
    buffer = np.zeros(mujoco.mj_sizeModel(model), dtype=np.uint8)
    mujoco.mj_saveModel(model, None, buffer)
    return buffer.tobytes()


@pytest.mark.parametrize("name,medium", [("80-50-35", "water"), ("80-65-50", "air"), ("spatial-2seg", "water")])
def test_arms_of_one_structure_share_a_build_and_keep_their_own_bits(name, medium):
    """A randomized arm's model and MJCF, written into a structure built for another arm, are what
    its own MjSpec gives (every model field, every character), whichever arm came first."""
    from conftest import in_medium

    from mjsoft.build import structure

    spec = in_medium(reference(name), medium)
    bounds = Variation(stiffness=0.1, area=0.05, mass=0.05, damping=0.2, lag=0.2, offset=0.001)
    first, arm = randomize(spec, 1, bounds), randomize(spec, 2, bounds)
    own = arm_mjspec(arm)
    expected = model_bytes(own.compile())
    structure.forget_structures()
    cold = arm_model(arm)
    structure.forget_structures()
    arm_model(first)
    warm, mjcf = arm_model_and_mjcf(arm)
    assert model_bytes(cold) == model_bytes(warm) == expected
    assert mjcf == own.to_xml()
    assert structure.structure_key(first) == structure.structure_key(arm) != structure.structure_key(spec.replace(
        segments=spec.segments[:1]))

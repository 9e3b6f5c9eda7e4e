"""The one rollout loop and the commands it (and ArmSim) accepts: ranges, tables from any start
time, simulations other than the arm."""

import math

import mujoco
import numpy as np
import pytest
from conftest import reference

from mjsoft.experiments.hydro import RigidArmSim, RigidArmSpec, StrokeTask
from mjsoft.sim.arm_sim import ArmSim, PressureError
from mjsoft.sim.rollout import CommandTable, Hold, PolicyError, command_bounds, rollout
from mjsoft.spec.units import PSI


def test_an_arms_command_range_is_its_ratings():
    sim = ArmSim(reference("80-65-50"))
    bounds = command_bounds(sim)
    spec_ratings = np.zeros(6)
    for i, segment in enumerate(sim.spec.segments):
        for k in range(segment.n_actuators):
            spec_ratings[sim.actuator_index(i, k)] = segment.actuator.pressure_rating
    assert np.array_equal(bounds.high, spec_ratings) and np.array_equal(bounds.low, np.zeros(6))
    assert np.array_equal(sim.pressure_ratings(), spec_ratings)


@pytest.mark.parametrize("pressure", [20 * PSI, -5 * PSI, float("nan")])
def test_set_pressure_outside_the_rating_raises_naming_the_actuator(pressure):
    sim = ArmSim(reference("80-65-50"))
    with pytest.raises(PressureError, match=r"segment 1 actuator 0: pressure .* is outside \[0, 82737.1\] Pa"):
        sim.set_pressure(1, 0, pressure)
    assert sim.data.ctrl[sim.actuator_index(1, 0)] == 0.0  # nothing was commanded


def test_clip_true_clamps_to_the_rating_and_zero():
    sim = ArmSim(reference("80-65-50"))
    sim.set_pressure(0, 1, 20 * PSI, clip=True)
    assert sim.data.ctrl[sim.actuator_index(0, 1)] == sim.spec.segments[0].actuator.pressure_rating
    sim.set_pressure(0, 1, -5 * PSI, clip=True)
    assert sim.data.ctrl[sim.actuator_index(0, 1)] == 0.0
    sim.set_pressures([1e6, -1, 0, 5e3, 0, 0], clip=True)
    assert sim.data.ctrl.tolist() == [12 * PSI, 0.0, 0.0, 5e3, 0.0, 0.0]
    with pytest.raises(PressureError, match=r"pressures\[3\] \(segment 1 actuator 1\): 1e\+06 Pa"):
        sim.set_pressures([0, 0, 0, 1e6, 0, 0])
    with pytest.raises(PressureError, match="the arm has 6 actuators"):
        sim.set_pressures([0, 0])


def test_a_command_outside_the_rating_stops_the_rollout_before_it_acts():
    sim = ArmSim(reference("80"))
    with pytest.raises(PolicyError, match=r"hold at t = 0.000 s: actuator 0 commanded 1e\+06 Pa, outside \[0, 82737.1\] Pa"):
        rollout(sim, Hold([1e6, 0.0]), 0.1)
    assert sim.time == 0.0
    with pytest.raises(PolicyError, match="actuator 1 commanded nan"):
        rollout(sim, lambda t, obs: [0.0, math.nan], 0.1)


def test_a_command_table_counts_its_rows_from_the_rollouts_start():
    # Row k is held over the k-th step of this rollout, wherever the clock stands: the same
    # states as a hand-written loop from a settled arm (clock at several seconds).
    spec = reference("80")
    rows = np.linspace(0.0, 10 * PSI, 300)[:, None]
    a, b = ArmSim(spec), ArmSim(spec)
    for sim in (a, b):
        sim.reset(settle=True)
    assert a.time > 0.1
    for row in rows:
        a.data.ctrl[0] = row[0]
        mujoco.mj_step(a.model, a.data)
    rollout(b, CommandTable(rows, [0], 2, b.model.opt.timestep), steps=len(rows))
    assert np.array_equal(a.data.qpos, b.data.qpos) and np.array_equal(a.data.act, b.data.act)


def test_a_simulation_other_than_the_arm_runs_through_the_loop():
    # The rigid comparison arm: unlimited servo commands (angle, rate), the same checks.
    sim = RigidArmSim(RigidArmSpec(), reference("spatial-2seg"), StrokeTask())
    bounds = command_bounds(sim)
    assert np.all(np.isinf(bounds.high)) and bounds.unit == ""
    result = rollout(sim, Hold([0.2, 0.0]), 1.0)
    assert result.steps == 500 and sim.time == pytest.approx(1.0)
    assert sim.angle == pytest.approx(0.2, abs=1e-3)  # the servo took the link there
    with pytest.raises(PolicyError, match=r"actuator 0 commanded inf, outside \[-inf, inf\]"):
        rollout(sim, Hold([math.inf, 0.0]), 0.1)

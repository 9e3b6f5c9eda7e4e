"""Shared by the tests/test_logs*.py: a short recorded run of a reference arm, and fixtures for it."""

from __future__ import annotations

import numpy as np
import pytest

from mjsoft.build.generator import arm_mjcf
from mjsoft.logs import LogWriter, Recorder
from mjsoft.sim.arm_sim import ArmSim
from mjsoft.spec.reference import load_arm
from mjsoft.spec.units import PSI


def record_run(path, arm="80-65-50", steps=600, display_rate=10.0, every=None, live=None, states="keyframes",
               **writer_options):
    """Ramp actuator 0 of segment 0 and back, recording every step; returns the log path.

    `live`, if given, is filled with the sim's own readings at every recorded instant, by time.
    """
    spec = load_arm(arm)
    sim = ArmSim(spec)
    writer = LogWriter(path, spec=spec, mjcf=arm_mjcf(spec), command="test", seed=7, config={"steps": steps},
                       **writer_options)
    recorder = Recorder(sim, writer, every=every, display_rate=display_rate, states=states)
    peak = 10 * PSI
    for k in range(steps + 1):
        if k:
            sim.data.ctrl[0] = peak * min(k, steps - k) / (steps / 2)
            sim.data.ctrl[3] = 2 * PSI
            sim.step()
        recorder.record()
        if live is not None:
            shapes, wrench = sim.segment_shapes(), sim.base_wrench()
            pos, rot = sim.tip_pose()
            live[sim.time] = dict(qpos=sim.data.qpos.copy(), qvel=sim.data.qvel.copy(), act=sim.data.act.copy(),
                                  ctrl=sim.data.ctrl.copy(), curvature=shapes.curvature,
                                  arc_length=shapes.arc_length, plane=shapes.bending_plane, force=wrench.force,
                                  torque=wrench.torque, tip=pos, tip_rot=rot, length=sim.tendon_lengths(),
                                  xpos=sim.data.xpos[1:].copy(), xquat=sim.data.xquat[1:].copy())
    return writer.close(summary={"steps": steps})


@pytest.fixture(scope="session")
def demo_log(tmp_path_factory):
    """A 600-step run of 80-65-50 with the sim's own readings at every step."""
    live: dict[float, dict[str, np.ndarray]] = {}
    path = record_run(tmp_path_factory.mktemp("logs") / "ramp.mcap", live=live)
    return path, live

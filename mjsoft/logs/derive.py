"""The display channels recomputed from the state stream, at every recorded step.

A log records the display channels (pressures, segment shapes, base wrench, tip pose) at the
display rate only; its state stream holds every step. This sets each logged state in the model
rebuilt from spec.toml, runs mj_forward, and reads what ArmSim reads, so the channels come back
at full rate, for analysis and training. The readings are those of the state itself
(mj_forward), as the live ones are (ArmSim.refresh). One difference from the logged channels:
- the constraint solver starts from the previous row's acceleration, as in the run, so with
  every step recorded the base wrench is the run's; rows further apart (record() after run())
  or a window that starts mid-run give it to the solver's tolerance (~1e-4 of the force).
"""

from __future__ import annotations

import mujoco
import numpy as np

from mjsoft.logs.reader import LogReader, read_model, read_spec
from mjsoft.sim.arm_sim import ArmSim, shapes_from_sites
from mjsoft.sim.wrench import mount_wrench

DERIVED = ("/actuators/command", "/actuators/pressure", "/actuators/length", "/segments", "/base/wrench",
           "/tip/pose")


def derive(reader: LogReader, start: float | None = None, end: float | None = None) -> dict[str, dict[str, np.ndarray]]:
    """{topic: {field: array}} with the fields of LogReader.arrays(topic), one row per recorded step."""
    spec = read_spec(reader)
    states = reader.states()
    keep = np.ones(len(states.state), dtype=bool)
    if start is not None:
        keep &= states.time >= start
    if end is not None:
        keep &= states.time <= end
    rows = np.flatnonzero(keep)
    sim = ArmSim(spec, read_model(reader))
    m, d = sim.model, sim.data
    n = len(rows)
    sites = np.empty((n, len(sim.marker_sites), 3))
    mats = np.empty((n, len(sim.first_marker_sites), 9))
    mount, base_mat, base_pos = np.empty((n, 6)), np.empty((n, 9)), np.empty((n, 3))
    length, tip, tip_quat = np.empty((n, len(sim.tendon_lengths()))), np.empty((n, 3)), np.empty((n, 4))
    ctrl, act = np.empty((n, m.nu)), np.empty((n, m.na))
    keyframes = {k[0]: k for k in states.keyframes}
    warmstart = None
    for k, row in enumerate(rows.tolist()):
        if row in keyframes:  # the exact state, solver warm start included
            mujoco.mj_setState(m, d, keyframes[row][3], keyframes[row][2])
        else:
            mujoco.mj_setState(m, d, states.state[row], states.state_spec)
            mujoco.mj_setState(m, d, states.control[row], states.control_spec)
            if warmstart is not None:
                # As mj_step does: the constraint solver starts from the last acceleration, so
                # the forces match the run's when every step was recorded.
                d.qacc_warmstart[:] = warmstart
        mujoco.mj_forward(m, d)
        warmstart = d.qacc.copy()
        sites[k] = d.site_xpos[sim.marker_sites]
        mats[k] = d.site_xmat[sim.first_marker_sites]
        mount[k] = sim.mount_generalized_force()
        base_mat[k], base_pos[k] = d.xmat[sim._base_body], d.xpos[sim._base_body]
        length[k] = sim.tendon_lengths()
        position, rotation = sim.tip_pose()
        tip[k] = position
        mujoco.mju_mat2Quat(tip_quat[k], rotation.reshape(9))
        ctrl[k], act[k] = d.ctrl, d.act
    time = states.time[rows]
    shapes = shapes_from_sites(spec, sites, mats)
    force, torque = mount_wrench(mount, base_mat, base_pos, np.array(spec.base.position, dtype=float))
    out = {
        "/actuators/command": {"time": time, "pressure": ctrl},
        "/actuators/pressure": {"time": time, "pressure": act},
        "/actuators/length": {"time": time, "length": length},
        "/segments": {"time": time, "curvature": shapes.curvature, "arc_length": shapes.arc_length,
                      "bending_plane": shapes.bending_plane},
        "/base/wrench": {"time": time, **{f"{name}.{axis}": value[:, i] for name, value in
                                          (("force", force), ("torque", torque)) for i, axis in enumerate("xyz")}},
        "/tip/pose": {"time": time, **{f"pose.position.{axis}": tip[:, i] for i, axis in enumerate("xyz")},
                      **{f"pose.orientation.{axis}": tip_quat[:, i] for i, axis in enumerate("wxyz")}},
    }
    return out

"""The display channels recomputed from the state stream, at every recorded step.

A log records the display channels (pressures, segment shapes, base wrench, tip pose) at the
display rate only. This re-simulates the run (mjsoft.logs.resim: the log's model, from its
model.mjb or rebuilt from spec.toml, restarted from the keyframe before the window, driven by
the logged controls) and at every recorded step reads what ArmSim reads, after the mj_forward
that ArmSim.refresh runs. The solver starts from the run's own warm start, so each row's
readings are those the run itself would have logged at that instant: the logged frames are
among them, equal.
"""

from __future__ import annotations

import mujoco
import numpy as np

from mjsoft.logs.reader import LogReader, read_model, read_spec
from mjsoft.logs.resim import Replay
from mjsoft.sim.arm_sim import ArmSim, shapes_from_sites
from mjsoft.sim.wrench import mount_wrench

DERIVED = ("/actuators/command", "/actuators/pressure", "/actuators/length", "/segments", "/base/wrench",
           "/tip/pose")


def derive(reader: LogReader, start: float | None = None, end: float | None = None) -> dict[str, dict[str, np.ndarray]]:
    """{topic: {field: array}} with the fields of LogReader.arrays(topic), one row per recorded step."""
    spec = read_spec(reader)
    sim = ArmSim(spec, read_model(reader))
    m, d = sim.model, sim.data
    replay = Replay(reader, model=m, data=d)
    columns: dict[str, list] = {name: [] for name in ("time", "sites", "mats", "mount", "base_mat", "base_pos",
                                                      "length", "routes", "tip", "tip_quat", "ctrl", "act")}
    quat = np.empty(4)
    for _ in replay.rows(start, end):
        sim.refresh(force=True)
        position, rotation = sim.tip_pose()
        mujoco.mju_mat2Quat(quat, rotation.reshape(9))
        for name, value in (("time", d.time), ("sites", d.site_xpos[sim.marker_sites]),
                            ("mats", d.site_xmat[sim.first_marker_sites]), ("mount", sim.mount_generalized_force()),
                            ("base_mat", d.xmat[sim.base_body]), ("base_pos", d.xpos[sim.base_body]),
                            ("length", sim.tendon_lengths()), ("routes", d.site_xpos[sim.routing_sites]),
                            ("tip", position), ("tip_quat", quat),
                            ("ctrl", d.ctrl), ("act", d.act)):
            columns[name].append(np.array(value))
    n = len(columns["time"])
    shapes_of = {"sites": (len(sim.marker_sites), 3), "mats": (len(sim.first_marker_sites), 9), "mount": (6,),
                 "base_mat": (9,), "base_pos": (3,), "length": (len(sim.tendon_ids),),
                 "routes": (len(sim.routing_sites), 3), "tip": (3,), "tip_quat": (4,), "ctrl": (m.nu,), "act": (m.na,)}
    c = {name: (np.array(values, dtype=float).reshape((n,) + shapes_of.get(name, ())))
         for name, values in columns.items()}
    time = c["time"]
    shapes = shapes_from_sites(spec, c["sites"], c["mats"])
    force, torque = mount_wrench(c["mount"], c["base_mat"], c["base_pos"], sim.mount)
    # as ArmSim.base_wrench: the buoyancy of the actuators' inflation
    lift, moment = sim.inflation.wrench(c["length"] - sim.rest_lengths, c["routes"], sim.mount)
    force, torque = force + lift, torque + moment
    tip, tip_quat = c["tip"], c["tip_quat"]
    out = {
        "/actuators/command": {"time": time, "pressure": c["ctrl"]},
        "/actuators/pressure": {"time": time, "pressure": c["act"]},
        "/actuators/length": {"time": time, "length": c["length"]},
        "/segments": {"time": time, "curvature": shapes.curvature, "arc_length": shapes.arc_length,
                      "bending_plane": shapes.bending_plane},
        "/base/wrench": {"time": time, **{f"{name}.{axis}": value[:, i] for name, value in
                                          (("force", force), ("torque", torque)) for i, axis in enumerate("xyz")}},
        "/tip/pose": {"time": time, **{f"pose.position.{axis}": tip[:, i] for i, axis in enumerate("xyz")},
                      **{f"pose.orientation.{axis}": tip_quat[:, i] for i, axis in enumerate("wxyz")}},
    }
    return out

"""What a simulation logs each step: the streams a user of the hardware would record.

Topics and their message types (mjsoft.logs.messages, foxglove schemas):

    /actuators/command     Pressures      commanded gauge pressure (Pa)
    /actuators/pressure    Pressures      actual gauge pressure after the supply lag (Pa)
    /actuators/length      TendonLengths  actuator lengths (m)
    /segments              Segments       fitted curvature (1/m), arc length (m), bending plane (rad)
    /base/wrench           Wrench         arm on mount: force (N), torque (N m), world axes
    /tip/pose              foxglove.PoseInFrame, world frame
    /mujoco/state          MjState        qpos, qvel, act, ctrl: enough to re-simulate
"""

from __future__ import annotations

import numpy as np
from foxglove_schemas_protobuf.PoseInFrame_pb2 import PoseInFrame

from mjsoft.logs import messages as msg
from mjsoft.logs.writer import LogWriter
from mjsoft.sim import ArmSim

TOPICS = {
    "/actuators/command": msg.Pressures,
    "/actuators/pressure": msg.Pressures,
    "/actuators/length": msg.TendonLengths,
    "/segments": msg.Segments,
    "/base/wrench": msg.Wrench,
    "/tip/pose": PoseInFrame,
    "/mujoco/state": msg.MjState,
}


def _quat_from_matrix(rot: np.ndarray) -> np.ndarray:
    import mujoco

    quat = np.empty(4)
    mujoco.mju_mat2Quat(quat, rot.reshape(9))
    return quat  # w, x, y, z


class Recorder:
    """Writes the streams of one ArmSim to a LogWriter; call record() after each step to log."""

    def __init__(self, sim: ArmSim, writer: LogWriter, every: int = 1):
        if every < 1:
            raise ValueError(f"every: must be >= 1 step, got {every}")
        self.sim, self.writer, self.every = sim, writer, every
        self._calls = 0
        self._step = 0
        for topic, cls in TOPICS.items():
            writer.channel(topic, cls)

    def record(self, force: bool = False) -> None:
        """Log the current instant (every `every`-th call, or now if `force`)."""
        call = self._calls
        self._calls += 1
        if not force and call % self.every:
            return
        sim, w, t = self.sim, self.writer, self.sim.time
        d = sim.data
        w.write("/mujoco/state", msg.MjState(time=t, qpos=d.qpos, qvel=d.qvel, act=d.act, ctrl=d.ctrl, step=call), t)
        w.write("/actuators/command", msg.Pressures(time=t, pressure=d.ctrl), t)
        w.write("/actuators/pressure", msg.Pressures(time=t, pressure=d.act), t)
        w.write("/actuators/length", msg.TendonLengths(time=t, length=sim.tendon_lengths()), t)
        shapes = sim.segment_shapes()
        w.write("/segments", msg.Segments(time=t, curvature=shapes.curvature, arc_length=shapes.arc_length,
                                          bending_plane=shapes.bending_plane), t)
        wrench = sim.base_wrench()
        w.write("/base/wrench", msg.Wrench(time=t, force=msg.Vector3(x=wrench.force[0], y=wrench.force[1],
                                                                       z=wrench.force[2]),
                                            torque=msg.Vector3(x=wrench.torque[0], y=wrench.torque[1],
                                                               z=wrench.torque[2])), t)
        pos, rot = sim.tip_pose()
        pose = PoseInFrame(frame_id="world")
        pose.timestamp.FromNanoseconds(int(round(t * 1e9)))
        pose.pose.position.x, pose.pose.position.y, pose.pose.position.z = pos
        q = _quat_from_matrix(rot)
        pose.pose.orientation.w, pose.pose.orientation.x, pose.pose.orientation.y, pose.pose.orientation.z = q
        w.write("/tip/pose", pose, t)

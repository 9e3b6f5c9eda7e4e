"""What a controlled run adds to its MCAP log, beside the Recorder's streams.

    /control/goal       Segments   the curvature each segment is to hold (arc_length: rest lengths),
                                   at every reset and goal change
    /control/goal_tip   foxglove.PoseInFrame  where the PCC model puts the tip at those curvatures
                                   and rest lengths (world frame; 001's expected tip location)
    /control/sensor     Pressures  the pressure sensors' readings, every decision
    /control/mocap      Segments   the motion-capture curvature the controller saw, every decision
                                   (controllers that use it; Segments.time is the frame's capture time)
    /control/curvature  Segments   the same for a controller whose curvature comes from the arm's strain
                                   gauges (mjsoft.control.curvature_sensing): the estimate it saw
    /control/gauges     StrainGauges  those gauges' newest dR/R0, every decision
    /control/target     Pressures  the pressure loop's target, every decision (NaN: hold)
    /control/command    Pressures  the command given, every decision
    /control/status     foxglove.Log  each change of status: its reasons (WARNING), or "ok" (INFO)

and the metadata record "mjsoft.controller": the controller's name and parameters
(`Controller.describe()`, each value JSON). Decisions are buffered and written in batches (and
when the writer closes, so a failed run's log keeps them up to its end). The commands are the
controls the state stream logs too: `mjsoft replay --check` re-simulates from those.
"""

from __future__ import annotations

import json

import numpy as np
from foxglove_schemas_protobuf.Log_pb2 import Log
from foxglove_schemas_protobuf.PoseInFrame_pb2 import PoseInFrame

from mjsoft.logs import LogWriter
from mjsoft.logs import messages as msg
from mjsoft.mechanics.kinematics import arm_frame

TOPICS = {
    "/control/goal": msg.Segments,
    "/control/goal_tip": PoseInFrame,
    "/control/sensor": msg.Pressures,
    "/control/mocap": msg.Segments,
    "/control/curvature": msg.Segments,
    "/control/gauges": msg.StrainGauges,
    "/control/target": msg.Pressures,
    "/control/command": msg.Pressures,
    "/control/status": Log,
}
BATCH = 256  # decisions buffered between writes


def _stamp(message, time: float) -> None:
    ns = int(round(time * 1e9))
    message.timestamp.seconds, message.timestamp.nanos = divmod(ns, 1_000_000_000)


class ControlLog:
    """The /control/* channels of one controller's runs on `writer` (attach as `controller.log`)."""

    def __init__(self, writer: LogWriter):
        self.writer = writer
        for topic, cls in TOPICS.items():
            writer.channel(topic, cls)
        self._rows: list[tuple] = []
        self._pending: list[tuple[str, bytes, float]] = []
        self._described = False
        self._curvature_topic = "/control/mocap"
        writer.on_close(self.flush)

    def start(self, controller) -> None:
        """A run (or a new goal) starts: the controller's description once, the goal each time."""
        self._curvature_topic = "/control/mocap" if controller.uses_mocap else "/control/curvature"
        if not self._described:
            self.writer.add_metadata("mjsoft.controller", {k: json.dumps(v, default=str)
                                                           for k, v in controller.describe().items()})
            self._described = True
        self.goal(controller)

    def goal(self, controller) -> None:
        goal, time = controller.goal, controller.sensors.sim.time
        if goal is None or goal.kappa is None:
            return
        spec = controller.spec
        planes = [0.0] * spec.n_segments if getattr(goal, "phi", None) is None else goal.phi.tolist()
        self._pending.append(("/control/goal", msg.Segments(
            time=time, curvature=goal.kappa.tolist(), arc_length=[s.length for s in spec.segments],
            bending_plane=planes).SerializeToString(), time))
        origin, rot = arm_frame(spec)
        tip = origin + rot @ goal.tip
        pose = PoseInFrame(frame_id="world")
        _stamp(pose, time)
        pose.pose.position.x, pose.pose.position.y, pose.pose.position.z = (float(v) for v in tip)
        pose.pose.orientation.w = 1.0
        self._pending.append(("/control/goal_tip", pose.SerializeToString(), time))

    def decision(self, time: float, readings, target, command) -> None:
        self._rows.append((float(time), None if readings is None else readings.pressure,
                           None if readings is None else readings.curvature,
                           None if readings is None else readings.curvature_time, target, np.array(command),
                           None if readings is None else readings.gauges))
        if len(self._rows) >= BATCH:
            self.flush()

    def event(self, time: float, status: tuple[str, ...]) -> None:
        entry = Log(level=Log.WARNING if status else Log.INFO, message="; ".join(status) if status else "ok",
                    name="controller")
        _stamp(entry, time)
        self._pending.append(("/control/status", entry.SerializeToString(), float(time)))

    def flush(self) -> None:
        """Write what is buffered, in time order."""
        out = self._pending
        for time, pressure, curvature, when, target, command, gauges in self._rows:
            if pressure is not None:
                out.append(("/control/sensor", msg.Pressures(time=time, pressure=pressure.tolist()).SerializeToString(),
                            time))
            if curvature is not None:
                out.append((self._curvature_topic, msg.Segments(time=when, curvature=curvature.tolist())
                            .SerializeToString(), time))
            if gauges is not None:
                out.append(("/control/gauges", msg.StrainGauges(time=when, reading=gauges.tolist())
                            .SerializeToString(), time))
            if target is not None:
                out.append(("/control/target", msg.Pressures(time=time, pressure=target.tolist())
                            .SerializeToString(), time))
            out.append(("/control/command", msg.Pressures(time=time, pressure=command.tolist()).SerializeToString(),
                        time))
        self._rows = []
        if out:
            out.sort(key=lambda item: item[2])
            topics, datas, times = zip(*out)
            self.writer.write_many(list(topics), list(datas), list(times))
        self._pending = []


__all__ = ["ControlLog", "TOPICS"]

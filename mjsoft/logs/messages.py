"""Protobuf message types of mjsoft's own log channels.

Built at import time from a FileDescriptorProto (no protoc step), and registered in MCAP with
their full descriptor set, so any MCAP viewer can decode and plot them. The standard scene and
pose channels use Foxglove's published schemas (foxglove_schemas_protobuf).
"""

from __future__ import annotations

from google.protobuf import descriptor_pb2, descriptor_pool, message_factory

PACKAGE = "mjsoft.v1"

_DOUBLE = descriptor_pb2.FieldDescriptorProto.TYPE_DOUBLE
_INT = descriptor_pb2.FieldDescriptorProto.TYPE_INT64
_STRING = descriptor_pb2.FieldDescriptorProto.TYPE_STRING
_MESSAGE = descriptor_pb2.FieldDescriptorProto.TYPE_MESSAGE
_ONE = descriptor_pb2.FieldDescriptorProto.LABEL_OPTIONAL
_MANY = descriptor_pb2.FieldDescriptorProto.LABEL_REPEATED

# name -> [(field, type, repeated, message type name)]; field numbers follow the order.
# Append new fields at the end only: numbers are the wire format of every log already written.
_MESSAGES = {
    "Vector3": [("x", _DOUBLE, False), ("y", _DOUBLE, False), ("z", _DOUBLE, False)],
    # Gauge pressures of every actuator in model order (Pa).
    "Pressures": [("time", _DOUBLE, False), ("pressure", _DOUBLE, True)],
    # Length of every actuator (pressure tendon) in model order (m).
    "TendonLengths": [("time", _DOUBLE, False), ("length", _DOUBLE, True)],
    # Per segment: fitted curvature (1/m), arc length (m), bending-plane angle (rad).
    "Segments": [("time", _DOUBLE, False), ("curvature", _DOUBLE, True), ("arc_length", _DOUBLE, True),
                 ("bending_plane", _DOUBLE, True)],
    # dR/R0 of every strain gauge (one per actuator's side, model order): mjsoft.sim.strain_gauges.
    "StrainGauges": [("time", _DOUBLE, False), ("reading", _DOUBLE, True)],
    # Force (N) and torque (N m) of the arm on its mount, world axes, about the mount point.
    "Wrench": [("time", _DOUBLE, False), ("force", "Vector3", False), ("torque", "Vector3", False)],
    # Everything needed to restart the simulation at this instant (mj_getState, integration state)
    # and the controls applied from it.
    # Log format 1 only (one message per step); format 2 writes MjStateBlock. Kept to read old logs.
    "MjState": [("time", _DOUBLE, False), ("qpos", _DOUBLE, True), ("qvel", _DOUBLE, True),
                ("act", _DOUBLE, True), ("ctrl", _DOUBLE, True), ("step", _INT, False)],
    # Consecutive recorded steps, one message per block so that recording every step stays cheap.
    # Row k of `control` (rows x control_size, row-major) is mj_getState(control_spec) at the
    # k-th record: the inputs that drove the steps into that row; `steps[k]` is how many mj_step
    # calls that was (1 when record() follows every step; 0 where the run jumped and a keyframe
    # of that row restarts it). Row k of `state`, when the log keeps every step's state (format
    # 2, or format 3 with states="every_step"; else empty and state_spec 0), is
    # mj_getState(state_spec) of that row. `time` and `last_time` are the times of the first and
    # last rows, `first_row` the index of the first in the whole run (rows count from 0 at the
    # first record). The bit masks are MuJoCo's mjtState. Format 2 has no steps or last_time.
    "MjStateBlock": [("time", _DOUBLE, False), ("rows", _INT, False), ("state_spec", _INT, False),
                     ("control_spec", _INT, False), ("state", _DOUBLE, True), ("control", _DOUBLE, True),
                     ("first_row", _INT, False), ("steps", _INT, True), ("last_time", _DOUBLE, False)],
    # The full state of one recorded row: mj_getState(spec). With spec = mjSTATE_INTEGRATION (time,
    # qpos, qvel, act, warmstart, ctrl, applied forces, mocap, ...) an exact restart point: written
    # at the first recorded instant, periodically (Recorder.keyframe_interval of simulated time)
    # and wherever the run jumps (a reset, a change of state that no step explains). The "end"
    # keyframe holds the last row's state (mjSTATE_FULLPHYSICS when the sim had moved on by the
    # close). `row` is the index of the row it describes; `reason` says why it was written.
    "MjKeyframe": [("time", _DOUBLE, False), ("spec", _INT, False), ("state", _DOUBLE, True),
                   ("reason", _STRING, False), ("row", _INT, False)],
    # A point (m) at one instant: the tip in the arm frame (mjsoft.experiments.trajectories).
    "Position": [("time", _DOUBLE, False), ("position", _DOUBLE, True)],
}


def _build():
    fdp = descriptor_pb2.FileDescriptorProto(name="mjsoft/v1/log.proto", package=PACKAGE, syntax="proto3")
    for name, spec in _MESSAGES.items():
        msg = fdp.message_type.add(name=name)
        for number, (fname, ftype, repeated) in enumerate(spec, start=1):
            field = msg.field.add(name=fname, number=number, label=_MANY if repeated else _ONE)
            if isinstance(ftype, str):
                field.type = _MESSAGE
                field.type_name = f".{PACKAGE}.{ftype}"
            else:
                field.type = ftype
    pool = descriptor_pool.DescriptorPool()
    pool.Add(fdp)
    return {name: message_factory.GetMessageClass(pool.FindMessageTypeByName(f"{PACKAGE}.{name}"))
            for name in _MESSAGES}


_CLASSES = _build()
Vector3 = _CLASSES["Vector3"]
Pressures = _CLASSES["Pressures"]
TendonLengths = _CLASSES["TendonLengths"]
Segments = _CLASSES["Segments"]
Wrench = _CLASSES["Wrench"]
StrainGauges = _CLASSES["StrainGauges"]
MjState = _CLASSES["MjState"]
MjStateBlock = _CLASSES["MjStateBlock"]
MjKeyframe = _CLASSES["MjKeyframe"]
Position = _CLASSES["Position"]

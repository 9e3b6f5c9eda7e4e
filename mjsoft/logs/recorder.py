"""What a simulation logs: every step, for re-simulation, and at a display rate, what a user views.

Two kinds of stream, with different jobs and so different rates:

Complete, every recorded step (what `mjsoft replay --check` re-simulates from):

    /mujoco/state          MjStateBlock   blocks of consecutive steps: mj_getState(mjSTATE_FULLPHYSICS)
                                          (time, qpos, qvel, act) and the controls that produced each
    /mujoco/keyframe       MjKeyframe     exact restart points, mj_getState(mjSTATE_INTEGRATION): the
                                          first recorded instant and any jump that no step explains

At the display rate (DISPLAY_RATE Hz of simulated time by default), for plots and the 3D view:

    /actuators/command     Pressures      commanded gauge pressure (Pa)
    /actuators/pressure    Pressures      actual gauge pressure after the supply lag (Pa)
    /actuators/length      TendonLengths  actuator lengths (m)
    /segments              Segments       fitted curvature (1/m), arc length (m), bending plane (rad)
    /base/wrench           Wrench         arm on mount: force (N), torque (N m), world axes
    /tip/pose              foxglove.PoseInFrame, world frame
    /tf                    foxglove.FrameTransforms  world -> every body (frame ids: body names)
    /scene/actuators       foxglove.SceneUpdate      actuators as lines, coloured by pressure
    /scene/arm             foxglove.SceneUpdate      plates, tubes, spacers, mount: once, frame-locked

The display channels hold exactly what ArmSim's readings return at the instant they are taken
(`sim.segment_shapes()`, `sim.base_wrench()`, ...): a frame's rows of mjData are copied in one
gather (mjsoft.logs.gather), computed for a whole batch of frames at once with the same
functions (mjsoft.sim.arm_sim.shapes_from_sites, mjsoft.sim.wrench.mount_wrench) and encoded as whole MCAP records
(mjsoft.logs.frames); that is what keeps recording every step within a few microseconds.
"""

from __future__ import annotations

import functools
import hashlib
import json
import math
import time

import mujoco
import numpy as np
from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms
from foxglove_schemas_protobuf.PoseInFrame_pb2 import PoseInFrame
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate

from mjsoft.build.names import TIP_SITE
from mjsoft.logs import messages as msg
from mjsoft.logs import wire
from mjsoft.logs.frames import FrameRecords
from mjsoft.logs.gather import MjDataGather
from mjsoft.logs.scene import ActuatorLinesTemplate, TransformsTemplate, arm_scene, arm_scene_template
from mjsoft.logs.writer import LogWriter
from mjsoft.sim.arm_sim import ArmSim, shapes_from_sites
from mjsoft.sim.wrench import mount_wrench
from mjsoft.spec.arm import spec_hash

S = mujoco.mjtState
STATE_SPEC = int(S.mjSTATE_FULLPHYSICS)
KEYFRAME_SPEC = int(S.mjSTATE_INTEGRATION)
# Hz of simulated time. Each frame costs ~40-50 us (eight messages), a step's state ~2-3 us, so
# this sets the logging overhead (benchmarks/bench_logs.py): 5 Hz keeps it near 12 % of a 50 us
# step. The display channels are for looking at a run (plots of seconds-long ramps, the 3D view,
# whose transforms a viewer interpolates); analysis at full rate reads the state stream, or the
# channels recomputed at every step (replay --export --derived).
DISPLAY_RATE = 5.0
BLOCK_ROWS = 256  # steps per /mujoco/state message (2 s at 8 ms)
# Display frames are computed and written in batches of up to this many: the fits and encoders
# are vectorized over the batch, so their fixed cost per call is shared (256 measured ~2 points
# of overhead below 64 and level with 512). The batch is also written once the writer's
# flush_interval of wall time has passed since the last, so a killed run loses at most a few
# seconds of frames (and at most one block of its state stream).
FRAME_BATCH = 256

STATE_TOPIC, KEYFRAME_TOPIC = "/mujoco/state", "/mujoco/keyframe"
SCENE_TOPIC = "/scene/arm"

TOPICS = {
    STATE_TOPIC: msg.MjStateBlock,
    KEYFRAME_TOPIC: msg.MjKeyframe,
    "/actuators/command": msg.Pressures,
    "/actuators/pressure": msg.Pressures,
    "/actuators/length": msg.TendonLengths,
    "/segments": msg.Segments,
    "/base/wrench": msg.Wrench,
    "/tip/pose": PoseInFrame,
    "/tf": FrameTransforms,
    "/scene/actuators": SceneUpdate,
    SCENE_TOPIC: SceneUpdate,
}
DISPLAY_TOPICS = [t for t in TOPICS if t not in (STATE_TOPIC, KEYFRAME_TOPIC, SCENE_TOPIC)]


def model_digest(model: mujoco.MjModel) -> str:
    """SHA-256 of the model's binary (MJB) form: equal digests, identical physics."""
    buffer = np.zeros(mujoco.mj_sizeModel(model), dtype=np.uint8)
    mujoco.mj_saveModel(model, None, buffer)
    return hashlib.sha256(buffer.tobytes()).hexdigest()


# Templates depend only on the shape of a model (names, counts), so one process building many
# logs of the same arm (a dataset) builds each template once.
@functools.lru_cache(maxsize=64)
def vector_template(cls, field: str, n: int) -> wire.Template:
    """The encoder of a message of one vector field (`field`, n values) after its time."""
    return wire.Template(lambda v, s, ns: cls(time=v[0], **{field: v[1:]}), n + 1)


@functools.lru_cache(maxsize=64)
def segments_template(n: int) -> wire.Template:
    """The encoder of a Segments message of n segments (curvature, arc length, bending plane)."""
    return wire.Template(lambda v, s, ns: msg.Segments(time=v[0], curvature=v[1:n + 1], arc_length=v[n + 1:2 * n + 1],
                                                         bending_plane=v[2 * n + 1:]), 3 * n + 1)


@functools.lru_cache(maxsize=1)
def _wrench_template() -> wire.Template:
    def build(v, s, ns):
        return msg.Wrench(time=v[0], force=msg.Vector3(x=v[1], y=v[2], z=v[3]),
                          torque=msg.Vector3(x=v[4], y=v[5], z=v[6]))
    return wire.Template(build, 7)


@functools.lru_cache(maxsize=1)
def _pose_template() -> wire.Template:
    def build(v, s, ns):
        pose = PoseInFrame(frame_id="world")
        pose.timestamp.seconds, pose.timestamp.nanos = s, ns
        p, q = pose.pose.position, pose.pose.orientation
        p.x, p.y, p.z = v[0:3]
        q.w, q.x, q.y, q.z = v[3:7]
        return pose
    return wire.Template(build, 7)


_scene_templates: dict[str, wire.Template | None] = {}


def _scene_message(model: mujoco.MjModel, digest: str, stamp_ns: int) -> bytes:
    """The /scene/arm message of a model, by its digest.

    Built directly the first time a model is logged in this process (a randomized dataset logs
    each model once); from the second log of the same model on, through a template of it, which
    costs two builds to make and a few numpy calls to fill.
    """
    if digest not in _scene_templates:
        if len(_scene_templates) >= 64:
            _scene_templates.clear()
        _scene_templates[digest] = None
        return arm_scene(model, stamp_ns).SerializeToString()
    template = _scene_templates[digest]
    if template is None:
        template = _scene_templates[digest] = arm_scene_template(model)
    return template.encode([], stamp_ns)


@functools.lru_cache(maxsize=64)
def _frame_records(channels: tuple[int, ...], templates: tuple[wire.Template, ...]) -> FrameRecords:
    return FrameRecords(list(channels), list(templates))


class Recorder:
    """Writes the streams of one ArmSim to a LogWriter; call record() after each step.

    Every call logs the state (re-simulation needs every step: call record() after every step,
    or after each run() before the controls change). The display channels are written at
    `display_rate` Hz of simulated time, or at every `every`-th call if `every` is given, and
    at any call with force=True. `control_spec` (mjtState bits) is what the run drives the model
    with: the default, mjSTATE_CTRL, is the actuator commands; a task that also pushes with
    xfrc_applied adds mjSTATE_XFRC_APPLIED so that re-simulation applies it too.
    Buffered data is written every `block` steps and when the writer closes.
    """

    def __init__(self, sim: ArmSim, writer: LogWriter, every: int | None = None,
                 display_rate: float = DISPLAY_RATE, control_spec: int = int(S.mjSTATE_CTRL),
                 block: int = BLOCK_ROWS):
        if every is not None and every < 1:
            raise ValueError(f"every: must be >= 1 call, got {every}")
        if not display_rate > 0:
            raise ValueError(f"display_rate: must be > 0 Hz, got {display_rate}")
        if control_spec & ~int(S.mjSTATE_USER) or not control_spec:
            raise ValueError("control_spec: must be a non-empty combination of mjSTATE_USER bits")
        if writer.spec is not sim.spec and writer.spec_hash != spec_hash(sim.spec):
            raise ValueError(f"the log's spec ({writer.spec_hash}) is not the simulated arm's "
                             f"({spec_hash(sim.spec)}): give LogWriter the sim's spec")
        self.sim, self.writer, self.every = sim, writer, every
        self.display_rate, self.control_spec, self.block = float(display_rate), int(control_spec), int(block)
        m = sim.model
        self._dt = float(m.opt.timestep)
        self._n_state = mujoco.mj_stateSize(m, STATE_SPEC)
        self._n_control = mujoco.mj_stateSize(m, self.control_spec)
        # Where a row keeps the pressures (act) and the commands (ctrl): mj_getState orders by bit.
        start_act = mujoco.mj_stateSize(m, int(S.mjSTATE_TIME | S.mjSTATE_QPOS | S.mjSTATE_QVEL))
        self._act_at = slice(start_act, start_act + m.na)
        self._ctrl_at = (slice(self._n_state, self._n_state + m.nu)
                         if self.control_spec & int(S.mjSTATE_CTRL) else None)
        # mj_getState orders by bit: with no plugin or plasticity state, FULLPHYSICS | controls is
        # [time qpos qvel act history | controls], one call instead of two.
        self._one_call = mujoco.mj_stateSize(m, int(S.mjSTATE_PLUGIN | S.mjSTATE_PLASTIC)) == 0
        self._rows = np.empty((self.block, self._n_state + self._n_control))
        self._row_views = list(self._rows)  # indexing a list is ~5x cheaper than a 2-D array
        self._row_spec = STATE_SPEC | self.control_spec
        self._model, self._data = m, sim.data
        self._per_step = 1.0 / self._dt
        self._n_rows = 0
        self._first_row = 0  # global index of self._rows[0]
        self._last_time: float | None = None
        self._calls = 0
        self._next_frame = -math.inf
        self._scene_written = False

        self._tendons = np.array([t for seg in sim._tendons for t in seg], dtype=np.intp)
        self._lines = ActuatorLinesTemplate(m, sim.spec)
        # The arm's pressures among every activation (a task's gripper actuator has one too).
        self._arm_act = np.array([m.actuator_actadr[sim.actuator_index(i, k)] for i, seg in enumerate(sim.spec.segments)
                                  for k in range(seg.n_actuators)], dtype=np.intp)
        tip = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, TIP_SITE)
        n_markers = len(sim.marker_sites)
        self._site_ids = np.concatenate([sim.marker_sites, self._lines.site_ids, [tip]]).astype(np.intp)
        self._mat_ids = np.concatenate([sim.first_marker_sites, [tip]]).astype(np.intp)
        self._split = (n_markers, n_markers + len(self._lines.site_ids))
        self._base = sim._base_body
        self._mount = np.array(sim.spec.base.position, dtype=float)
        nu, nseg = m.nu, sim.spec.n_segments
        self._dofs = np.arange(m.nv)[sim._base_dofs]
        # What a display frame copies from mjData, in one gather (MjDataGather) into one row of a
        # preallocated buffer; time and controls come from the state row the frame describes.
        self._gather = MjDataGather(sim.data, [
            ("length", "ten_length", self._tendons), ("sites", "site_xpos", self._site_ids),
            ("mats", "site_xmat", self._mat_ids), ("spring", "qfrc_spring", self._dofs),
            ("damper", "qfrc_damper", self._dofs),
            ("qacc", "qacc", self._dofs), ("base_mat", "xmat", np.array([self._base])),
            ("body_pos", "xpos", np.arange(1, m.nbody)), ("body_quat", "xquat", np.arange(1, m.nbody))])
        shapes = {"time": (), "ctrl": (nu,), "act": (nu,), **self._gather.shapes}
        self._fields, start = {}, 0
        for name, shape in shapes.items():
            size = int(np.prod(shape))
            self._fields[name] = (slice(start, start + size), shape)
            start += size
        self._frame_buffer = np.empty((FRAME_BATCH, start))
        self._gathered = slice(self._fields["length"][0].start, start)
        self._armature = m.dof_armature[self._dofs].copy()
        self._n_frames = 0
        self._frames_written = time.perf_counter()
        self._transforms = TransformsTemplate(m)
        self._templates = {
            "/actuators/command": vector_template(msg.Pressures, "pressure", nu),
            "/actuators/pressure": vector_template(msg.Pressures, "pressure", nu),
            # the arm's actuators (a task's gripper actuator has no tendon)
            "/actuators/length": vector_template(msg.TendonLengths, "length", len(self._tendons)),
            "/segments": segments_template(nseg),
            "/base/wrench": _wrench_template(),
            "/tip/pose": _pose_template(),
        }
        for topic, cls in TOPICS.items():
            writer.channel(topic, cls)
        self._digest = model_digest(m)
        templates = {**self._templates, "/tf": self._transforms.template, "/scene/actuators": self._lines.template}
        self._frame_records = _frame_records(tuple(writer.channel(topic, TOPICS[topic]) for topic in DISPLAY_TOPICS),
                                             tuple(templates[topic] for topic in DISPLAY_TOPICS))
        writer.add_metadata("mjsoft.recorder", {
            "state_spec": STATE_SPEC, "control_spec": self.control_spec, "keyframe_spec": KEYFRAME_SPEC,
            "state_size": self._n_state, "control_size": self._n_control,
            "nq": m.nq, "nv": m.nv, "na": m.na, "nu": m.nu, "timestep": self._dt,
            "integrator": mujoco.mjtIntegrator(m.opt.integrator).name.removeprefix("mjINT_").lower(),
            "display_rate": self.display_rate, "every": "" if every is None else every,
            "model_sha256": self._digest,
            "actuators": json.dumps([mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_ACTUATOR, i) or f"actuator{i}"
                                     for i in range(m.nu)]),
            "bodies": json.dumps(self._transforms.names),
        })
        self._wall = [None]  # perf_counter at the first record
        writer.on_close(self._finish)

    # --- the hot path ------------------------------------------------------------------------

    def record(self, force: bool = False) -> None:
        """Log the current instant: its state always, the display channels when one is due."""
        n = self._n_rows
        row = self._row_views[n]
        if self._one_call:
            mujoco.mj_getState(self._model, self._data, row, self._row_spec)
        else:
            self._get_row(row)
        # The time from the row just taken: right after mj_step, reading d.time costs a third of
        # what the whole row does. MuJoCo advances time by adding the step, so one step on is
        # exactly last + dt; anything else takes the slower checks.
        t = row.item(0)
        call = self._calls
        self._calls = call + 1
        last = self._last_time
        if (last is None or t != last + self._dt) and not self._irregular(t, last, row, force, call):
            return
        self._last_time = t
        self._n_rows = n + 1
        if force:
            self._capture(t, None)
        elif self.every is not None:
            if call % self.every == 0:
                self._capture(t, self._previous_instant(t))
        elif t >= self._next_frame:
            # Due on the grid by the instant the frame will describe: one step back when MuJoCo's
            # derived data still describe the previous row (then the next call catches a frame
            # that is not due yet), this instant otherwise.
            instant = self._previous_instant(t)
            if instant is None or instant[0] >= self._next_frame:
                self._capture(t, instant)
        if n + 1 == self.block:
            self._flush_states()

    def _irregular(self, t: float, last: float | None, row: np.ndarray, force: bool, call: int) -> bool:
        """record() at other than one step after the last row: False when there is no new row to log."""
        if last is None:
            self._wall[0] = time.perf_counter()
            self._keyframe("start")
        elif t > last:
            steps = (t - last) * self._per_step
            if abs(steps - round(steps)) > 1e-6:
                self._keyframe(f"time advanced {t - last:.9g} s, not a whole number of {self._dt:g} s steps")
        elif np.array_equal(row, self._rows[self._n_rows - 1] if self._n_rows else self._last_row, equal_nan=True):
            if force or self._due(t, call):
                self._capture(t, None)
            return False  # the same instant again: nothing new to log but, perhaps, a frame
        else:
            self._keyframe("state changed without a step" if t == last else "time went back")
        return True

    def _due(self, t: float, call: int) -> bool:
        return t >= self._next_frame if self.every is None else call % self.every == 0

    def _capture(self, t: float, instant) -> None:
        """Copy what the display channels of this instant need; they are computed in batches.

        mj_step leaves MuJoCo's derived data (positions, tendon lengths, constraint forces) at the
        state the step started from. When that is the state of the previous record() call, one
        step back, the frame is stamped with that state (its time, command and pressures from its
        row) and costs no forward pass; otherwise the sim is refreshed to this instant.
        """
        d = self._data
        if instant is None:
            self.sim.refresh()
            instant = (t, d.ctrl, d.act)
        stamp, command, pressure = instant
        if self.every is None:
            period = 1.0 / self.display_rate
            # The next frame on the grid of display periods, so frames stay evenly spaced in time.
            self._next_frame = (math.floor(stamp / period + 1e-9) + 1) * period - 1e-9
        row, fields = self._frame_buffer[self._n_frames], self._fields
        row[0] = stamp
        row[fields["ctrl"][0]], row[fields["act"][0]] = command, pressure
        self._gather(row[self._gathered])
        self._n_frames += 1
        if self._n_frames == FRAME_BATCH:
            self._flush_frames()

    def _previous_instant(self, t: float):
        """(time, ctrl, act) of the state MuJoCo's derived data describe, when that is the last row."""
        if self.sim._fresh_time == self._data.time or self._ctrl_at is None:
            return None  # derived data are this instant's already (or commands are not logged)
        n = self._n_rows
        prev = self._rows[n - 2] if n >= 2 else (self._last_row if n == 1 and self._first_row else None)
        if prev is None or abs(t - self._dt - prev[0]) > 1e-9 * max(1.0, abs(t)):
            return None
        return prev[0], prev[self._ctrl_at], prev[self._act_at]

    def _get_row(self, row: np.ndarray) -> None:
        m, d = self.sim.model, self.sim.data
        if self._one_call:
            mujoco.mj_getState(m, d, row, STATE_SPEC | self.control_spec)
        else:
            mujoco.mj_getState(m, d, row[:self._n_state], STATE_SPEC)
            mujoco.mj_getState(m, d, row[self._n_state:], self.control_spec)

    def _keyframe(self, reason: str) -> None:
        m, d = self.sim.model, self.sim.data
        state = np.empty(mujoco.mj_stateSize(m, KEYFRAME_SPEC))
        mujoco.mj_getState(m, d, state, KEYFRAME_SPEC)
        row = self._first_row + self._n_rows  # the state row this call is about to write
        data = (wire.double_field(1, d.time) + wire.int_field(2, KEYFRAME_SPEC) + wire.packed_doubles(3, state)
                + wire.string_field(4, reason) + wire.int_field(5, row))
        self.writer.write_serialized(KEYFRAME_TOPIC, data, d.time)

    # --- writing ------------------------------------------------------------------------------

    def _finish(self) -> None:
        # A frame due at the very last state has not been caught by a following call.
        if (self.every is None and self._last_time is not None and self._last_time >= self._next_frame
                and self._data.time == self._last_time):
            self._capture(self._last_time, None)
        self.flush()
        first = self._wall[0]
        self.writer.add_metadata("mjsoft.recorder.end", {
            "rows": self._first_row, "calls": self._calls,
            # From the first record to the end of the last flush: what logging the run took.
            "wall_s": "" if first is None else f"{time.perf_counter() - first:.6f}",
        })

    def flush(self) -> None:
        """Write the buffered steps and display frames."""
        self._flush_states()
        self._flush_frames()

    def _flush_states(self) -> None:
        n = self._n_rows
        if n:
            rows = self._rows[:n]
            self._last_row = rows[-1].copy()
            # One copy of each column block and one join: this runs every `block` steps on ~170 kB.
            state, control = rows[:, :self._n_state].tobytes(), rows[:, self._n_state:].tobytes()
            data = b"".join((wire.double_field(1, rows[0, 0]), wire.int_field(2, n), wire.int_field(3, STATE_SPEC),
                             wire.int_field(4, self.control_spec), wire.varint(5 << 3 | 2), wire.varint(len(state)),
                             state, wire.varint(6 << 3 | 2), wire.varint(len(control)), control,
                             wire.int_field(7, self._first_row)))
            self.writer.write_serialized(STATE_TOPIC, data, rows[0, 0])
            self._first_row += n
            self._n_rows = 0
        if self._n_frames and time.perf_counter() - self._frames_written > self.writer.flush_interval:
            self._flush_frames()

    def _flush_frames(self) -> None:
        n, self._n_frames = self._n_frames, 0
        self._frames_written = time.perf_counter()
        if n:
            rows = self._frame_buffer[:n]
            self._write_frames(*(rows[:, sl].reshape((n,) + shape) for sl, shape in self._fields.values()))

    def _write_frames(self, time, ctrl, act, length, sites, mats, spring, damper, qacc, base_mat, body_pos,
                      body_quat) -> None:
        w, spec = self.writer, self.sim.spec
        stamps = np.round(time * 1e9).astype(np.int64)
        if not self._scene_written:
            w.write_serialized(SCENE_TOPIC, _scene_message(self.sim.model, self._digest, int(stamps[0])), time[0])
            self._scene_written = True
        a, b = self._split
        with np.errstate(all="ignore"):  # a diverged run still logs (NaN) up to where it failed
            shapes = shapes_from_sites(spec, sites[:, :a], mats[:, :-1])
            # The mount accelerates with the base: what it passes on is its spring and damper
            # force less its own inertial force (mjsoft.sim.wrench.mount_generalized_force).
            generalized = spring + damper - self._armature * qacc
            force, torque = mount_wrench(generalized, base_mat[:, 0], body_pos[:, self._base - 1], self._mount)
        tip_quat = np.empty((len(time), 4))
        for i, mat in enumerate(mats[:, -1]):
            mujoco.mju_mat2Quat(tip_quat[i], mat)
        t = time[:, None]
        values = {
            "/actuators/command": (t, ctrl),
            "/actuators/pressure": (t, act),
            "/actuators/length": (t, self.sim.rest_lengths + length),
            "/segments": (t, shapes.curvature, shapes.arc_length, shapes.bending_plane),
            "/base/wrench": (t, force, torque),
            "/tip/pose": (sites[:, -1], tip_quat),
            "/tf": (self._transforms.values(body_pos, body_quat),),
            "/scene/actuators": (self._lines.values(sites[:, a:b], act[:, self._arm_act]),),
        }
        w.write_records(*self._frame_records.encode(np.hstack([v for topic in DISPLAY_TOPICS for v in values[topic]]),
                                                    stamps))

"""What a simulation logs: what re-simulation needs, every step, and at a display rate, what a user views.

MuJoCo is deterministic: a run is re-simulated exactly from one full state and the inputs of
every step. So the complete record is light:

    /mujoco/state          MjStateBlock   blocks of consecutive steps: the controls of each recorded
                                          step (mj_getState(control_spec)) and how many mj_step calls
                                          it stands for; with states="every_step", the full state too
    /mujoco/keyframe       MjKeyframe     full states, mj_getState(mjSTATE_INTEGRATION): the first
                                          recorded instant, every KEYFRAME_INTERVAL of simulated time,
                                          any jump no step explains, and the last row ("end")

`mjsoft replay --check` re-simulates from the keyframes and the controls and compares at every
keyframe and at the end; readers that want every state re-simulate it (mjsoft.logs.resim). A
block of steps is written, with the display frames up to it, and its MCAP chunk closed, at
least every BLOCK_DURATION of simulated time: a killed or cut log loses at most that.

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
functions (mjsoft.sim.arm_sim.shapes_from_sites, mjsoft.sim.wrench) and encoded as whole MCAP
records (mjsoft.logs.frames); that is what keeps recording every step within a few microseconds.
The recorder reads the simulation only through ArmSim's public ids and readings.
"""

from __future__ import annotations

import functools
import hashlib
import json
import math
import time
import warnings

import mujoco
import numpy as np
from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms
from foxglove_schemas_protobuf.PoseInFrame_pb2 import PoseInFrame
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate

from mjsoft.logs import messages as msg
from mjsoft.logs import wire
from mjsoft.logs.frames import FrameRecords
from mjsoft.logs.gather import MjDataGather
from mjsoft.logs.scene import ActuatorLinesTemplate, TransformsTemplate, arm_scene, arm_scene_template
from mjsoft.logs.writer import LogWriter
from mjsoft.sim.arm_sim import ArmSim, shapes_from_sites
from mjsoft.sim.wrench import less_mount_inertia, mount_wrench
from mjsoft.spec.arm import spec_hash

S = mujoco.mjtState
STATE_SPEC = int(S.mjSTATE_FULLPHYSICS)  # a row's state (re-simulated, or stored with states="every_step")
KEYFRAME_SPEC = int(S.mjSTATE_INTEGRATION)  # an exact restart point, solver warm start and inputs included
STATES = ("keyframes", "every_step")
# Hz of simulated time. Each frame costs ~40-50 us (eight messages); this sets most of the logging
# overhead (benchmarks/bench_logs.py). The display channels are for looking at a run (plots of
# seconds-long ramps, the 3D view, whose transforms a viewer interpolates); analysis at full rate
# reads the state stream, or the channels recomputed at every step (replay --export --derived).
DISPLAY_RATE = 5.0
# s of simulated time between keyframes. Each costs ~2 kB (~1 kB compressed) and a reader that
# wants the state at some instant re-simulates from the keyframe before it, so this trades size
# against seek time (docs/logs.md, "Keyframes", measured with benchmarks/bench_logs.py --keyframes).
KEYFRAME_INTERVAL = 1.0
# s of simulated time: a block of steps is written, with the display frames up to it, and its
# MCAP chunk closed, at least this often; so a killed or cut log loses at most this much.
BLOCK_DURATION = 1.0
# Display frames are computed in batches: the fits and encoders are vectorized over the batch, so
# their fixed cost per call is shared (measured per frame: ~5x a large batch's for 5 frames,
# ~1.5x for 25, level from ~50). A batch is written when it reaches FRAME_BATCH frames, and with
# the first block of steps that ends FRAME_FLUSH of simulated time (or the writer's
# flush_interval of wall time) after its oldest frame (docs/logs.md: frames written with every
# 1 s block cost several points of overhead at 5 Hz). They are derived data: the state stream
# re-simulates them (--derived) up to BLOCK_DURATION before where a killed log ends.
FRAME_BATCH = 256
FRAME_FLUSH = 10.0

STATE_TOPIC, KEYFRAME_TOPIC = "/mujoco/state", "/mujoco/keyframe"
_STEPS_TAG = wire.varint(8 << 3 | 2)  # MjStateBlock.steps, packed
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
# The inputs MuJoCo takes from the user (mjSTATE_USER), one bit each, in mj_getState's order.
# mjtState's single bits, in mj_getState's order.
_SINGLE_BITS = sorted((bit for bit in S.__members__.values() if bin(int(bit)).count("1") == 1), key=int)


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

    Every call logs the controls (re-simulation needs every step: call record() after every
    step, or after each run() before the controls change), and full states at keyframes: the
    first call, every `keyframe_interval` s of simulated time, wherever the run jumps (a reset,
    a state changed without a step) and the last call. states="every_step" stores every call's
    full state as well (larger logs; readers then need no re-simulation). The display channels
    are written at `display_rate` Hz of simulated time, or at every `every`-th call if `every`
    is given, and at any call with force=True. `control_spec` (mjtState bits) is what the run
    drives the model with: the default, mjSTATE_CTRL, is the actuator commands; a task that also
    pushes with xfrc_applied adds mjSTATE_XFRC_APPLIED so that re-simulation applies it too (the
    recorder warns when inputs outside control_spec change between keyframes).
    Buffered data is written every `block` calls at most, at least every BLOCK_DURATION of
    simulated time, and when the writer closes.
    """

    def __init__(self, sim: ArmSim, writer: LogWriter, every: int | None = None,
                 display_rate: float = DISPLAY_RATE, control_spec: int = int(S.mjSTATE_CTRL),
                 block: int | None = None, states: str = "keyframes", keyframe_interval: float = KEYFRAME_INTERVAL,
                 frame_flush: float = FRAME_FLUSH):
        if every is not None and every < 1:
            raise ValueError(f"every: must be >= 1 call, got {every}")
        if not display_rate > 0:
            raise ValueError(f"display_rate: must be > 0 Hz, got {display_rate}")
        if control_spec & ~int(S.mjSTATE_USER) or not control_spec:
            raise ValueError("control_spec: must be a non-empty combination of mjSTATE_USER bits")
        if states not in STATES:
            raise ValueError(f"states: must be one of {', '.join(STATES)}, got {states!r}")
        if not keyframe_interval > 0:
            raise ValueError(f"keyframe_interval: must be > 0 s, got {keyframe_interval}")
        if block is not None and block < 1:
            raise ValueError(f"block: must be >= 1 call, got {block}")
        if writer.spec is not sim.spec and writer.spec_hash != spec_hash(sim.spec):
            raise ValueError(f"the log's spec ({writer.spec_hash}) is not the simulated arm's "
                             f"({spec_hash(sim.spec)}): give LogWriter the sim's spec")
        self.sim, self.writer, self.every, self.states = sim, writer, every, states
        self.display_rate, self.control_spec = float(display_rate), int(control_spec)
        self.keyframe_interval, self.frame_flush = float(keyframe_interval), float(frame_flush)
        m = sim.model
        self._dt = float(m.opt.timestep)
        # At most BLOCK_DURATION of steps a block (a row stands for one step or more: record()
        # after run() closes the block by time instead, in _irregular).
        self.block = max(1, min(block or math.inf, int(BLOCK_DURATION / self._dt + 1e-9)))
        self._capacity = self.block
        self._n_state = mujoco.mj_stateSize(m, STATE_SPEC)
        self._n_control = mujoco.mj_stateSize(m, self.control_spec)
        # Where a row keeps the pressures (act) and the commands (ctrl): mj_getState orders by bit.
        start_act = mujoco.mj_stateSize(m, int(S.mjSTATE_TIME | S.mjSTATE_QPOS | S.mjSTATE_QVEL))
        self._act_at = slice(start_act, start_act + m.na)
        self._ctrl_at = (slice(self._n_state, self._n_state + m.nu)
                         if self.control_spec & int(S.mjSTATE_CTRL) else None)
        # mj_getState orders by bit: with no plugin or plasticity state, FULLPHYSICS | controls is
        # [time qpos qvel act history | controls], one call instead of two. The full state of
        # every row is kept in memory while its block lasts (the frames, the jump checks and the
        # end keyframe read it); only the controls go to the log, unless states="every_step".
        self._one_call = mujoco.mj_stateSize(m, int(S.mjSTATE_PLUGIN | S.mjSTATE_PLASTIC)) == 0
        self._rows = np.empty((self.block, self._n_state + self._n_control))
        self._row_views = list(self._rows)  # indexing a list is ~5x cheaper than a 2-D array
        self._steps = np.ones(self.block, dtype=np.int64)  # mj_step calls into each row
        self._single_steps = True  # every row of the block in progress is one step on
        self._control_head = wire.int_field(4, self.control_spec) + wire.varint(6 << 3 | 2)
        self._row_spec = STATE_SPEC | self.control_spec
        self._model, self._data = m, sim.data
        self._per_step = 1.0 / self._dt
        self._n_rows = 0
        self._first_row = 0  # global index of self._rows[0]
        self._last_time: float | None = None
        self._last_row: np.ndarray | None = None  # the last row of the last block written
        self._calls = 0
        self._next_frame = -math.inf
        self._next_keyframe = math.inf
        self._scene_written = False
        # Inputs a run could change without logging them: compared between keyframes, where they
        # sit in the keyframe's state (mj_getState orders by bit).
        self._unlogged, at = [], 0
        for bit in _SINGLE_BITS:
            size = mujoco.mj_stateSize(m, int(bit))
            if int(bit) & int(S.mjSTATE_USER) and not int(bit) & self.control_spec and size:
                self._unlogged.append((bit, slice(at, at + size)))
            at += size
        self._unlogged_index = np.concatenate([np.arange(sl.start, sl.stop) for _, sl in self._unlogged]
                                              if self._unlogged else [np.zeros(0, np.intp)])
        self._unlogged_at_key: np.ndarray | None = None
        self._warned = False

        self._lines = ActuatorLinesTemplate(m, sim.spec)
        # The arm's pressures among every activation (a task's gripper actuator has one too).
        self._arm_act = np.array([m.actuator_actadr[sim.actuator_index(i, k)] for i, seg in enumerate(sim.spec.segments)
                                  for k in range(seg.n_actuators)], dtype=np.intp)
        n_markers = len(sim.marker_sites)
        self._site_ids = np.concatenate([sim.marker_sites, self._lines.site_ids, [sim.tip_site]]).astype(np.intp)
        self._mat_ids = np.concatenate([sim.first_marker_sites, [sim.tip_site]]).astype(np.intp)
        self._split = (n_markers, n_markers + len(self._lines.site_ids))
        self._base = sim.base_body
        self._mount = sim.mount
        nu, nseg = m.nu, sim.spec.n_segments
        self._dofs = np.arange(m.nv)[sim.base_dofs]
        # What a display frame copies from mjData, in one gather (MjDataGather) into one row of a
        # preallocated buffer; time and controls come from the state row the frame describes.
        self._gather = MjDataGather(sim.data, [
            ("length", "ten_length", sim.tendon_ids), ("sites", "site_xpos", self._site_ids),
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
            "/actuators/length": vector_template(msg.TendonLengths, "length", len(sim.tendon_ids)),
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
            "state_size": self._n_state, "control_size": self._n_control, "states": self.states,
            "keyframe_interval": self.keyframe_interval, "block_duration": BLOCK_DURATION,
            "frame_flush": self.frame_flush,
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
        """Log the current instant: its controls always, the display channels when one is due."""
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
        if t >= self._next_keyframe:
            self._keyframe("periodic", self._first_row + n)
        if n + 1 == self._capacity:
            self._flush_block()

    def _irregular(self, t: float, last: float | None, row: np.ndarray, force: bool, call: int) -> bool:
        """record() at other than one step after the last row: False when there is no new row to log."""
        n = self._n_rows
        self._single_steps = False  # (also when nothing is logged: harmless, the block just says so)
        if last is None:
            self._wall[0] = time.perf_counter()
            self._steps[n] = 0
            self._keyframe("start", self._first_row + n)
        elif t > last:
            steps = (t - last) * self._per_step
            if abs(steps - round(steps)) > 1e-6:
                self._steps[n] = 0
                self._keyframe(f"time advanced {t - last:.9g} s, not a whole number of {self._dt:g} s steps",
                               self._first_row + n)
            else:
                self._steps[n] = round(steps)
        elif np.array_equal(row, self._rows[n - 1] if n else self._last_row, equal_nan=True):
            if force or self._due(t, call):
                self._capture(t, None)
            return False  # the same instant again: nothing new to log but, perhaps, a frame
        else:
            self._steps[n] = 0
            self._keyframe("state changed without a step" if t == last else "time went back", self._first_row + n)
        if self._steps[:n + 1].sum() * self._dt >= BLOCK_DURATION - 0.5 * self._dt:
            self._capacity = n + 1  # rows of many steps each: the block is closed by simulated time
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
        if self.sim.fresh or self._ctrl_at is None:
            return None  # derived data are this instant's already (or commands are not logged)
        n = self._n_rows
        prev = self._row_views[n - 2] if n >= 2 else (self._last_row if n == 1 and self._first_row else None)
        if prev is None:
            return None
        stamp = prev.item(0)
        if abs(t - self._dt - stamp) > 1e-9 * max(1.0, abs(t)):
            return None
        return stamp, prev[self._ctrl_at], prev[self._act_at]

    def _get_row(self, row: np.ndarray) -> None:
        m, d = self.sim.model, self.sim.data
        if self._one_call:
            mujoco.mj_getState(m, d, row, STATE_SPEC | self.control_spec)
        else:
            mujoco.mj_getState(m, d, row[:self._n_state], STATE_SPEC)
            mujoco.mj_getState(m, d, row[self._n_state:], self.control_spec)

    # --- keyframes -----------------------------------------------------------------------------

    def _keyframe(self, reason: str, row: int, spec: int = KEYFRAME_SPEC, state: np.ndarray | None = None) -> None:
        """A full state of `row` (the sim's current one unless given) on /mujoco/keyframe."""
        m, d = self._model, self._data
        if state is None:
            state = np.empty(mujoco.mj_stateSize(m, spec))
            mujoco.mj_getState(m, d, state, spec)
            if spec == KEYFRAME_SPEC:
                # Steps explain the stretch before a periodic or end keyframe: the inputs outside
                # control_spec must not have changed over it. A jump restarts from its own inputs.
                self._check_unlogged_inputs(state, compare=reason in ("periodic", "end"))
        t = float(state[0])
        period = self.keyframe_interval
        self._next_keyframe = (math.floor(t / period + 1e-9) + 1) * period - 1e-9
        data = (wire.double_field(1, t) + wire.int_field(2, spec) + wire.packed_doubles(3, state)
                + wire.string_field(4, reason) + wire.int_field(5, row))
        self.writer.write_serialized(KEYFRAME_TOPIC, data, t)

    def _check_unlogged_inputs(self, state: np.ndarray, compare: bool) -> None:
        """Warn (once) when inputs that are not logged every step changed since the last keyframe:
        re-simulation holds them at each keyframe's values, so it cannot follow such a run."""
        if not self._unlogged or self._warned:
            return
        now = state[self._unlogged_index]
        before, self._unlogged_at_key = self._unlogged_at_key, now
        # Equal bytes are equal inputs (NaN included), and that is the rule: compared as bytes
        # first, since array_equal(equal_nan=True) costs ~10x more at every keyframe.
        if (not compare or before is None or before.tobytes() == now.tobytes()
                or np.array_equal(before, now, equal_nan=True)):
            return
        changed, at = [], 0
        for bit, sl in self._unlogged:
            part = slice(at, at + sl.stop - sl.start)
            if not np.array_equal(before[part], now[part], equal_nan=True):
                changed.append(bit.name)
            at = part.stop
        self._warned = True
        warnings.warn(f"Recorder: the run changed {', '.join(changed)} by t = {self._data.time:.3f} s, outside "
                      f"control_spec: re-simulation (replay --check) cannot follow it; add "
                      f"{' | '.join(changed)} to control_spec to log it at every step", RuntimeWarning, stacklevel=4)

    # --- writing ------------------------------------------------------------------------------

    def _finish(self) -> None:
        # A frame due at the very last state has not been caught by a following call.
        if (self.every is None and self._last_time is not None and self._last_time >= self._next_frame
                and self._data.time == self._last_time):
            self._capture(self._last_time, None)
        self._end_keyframe()
        self.flush()
        first = self._wall[0]
        self.writer.add_metadata("mjsoft.recorder.end", {
            "rows": self._first_row, "calls": self._calls,
            # From the first record to the end of the last flush: what logging the run took.
            "wall_s": "" if first is None else f"{time.perf_counter() - first:.6f}",
        })

    def _end_keyframe(self) -> None:
        """The last row's full state, for replay --check to compare with at the end: the exact restart
        point when the sim is still at that row, else the row's state as recorded."""
        n = self._n_rows
        last = self._rows[n - 1] if n else self._last_row
        if last is None:
            return
        row = self._first_row + n - 1
        now = np.empty(self._n_state)
        mujoco.mj_getState(self._model, self._data, now, STATE_SPEC)
        if np.array_equal(now, last[:self._n_state], equal_nan=True):
            self._keyframe("end", row)
        else:  # the sim moved on after the last record: what that record saw
            self._keyframe("end", row, STATE_SPEC, last[:self._n_state].copy())

    def flush(self) -> None:
        """Write the buffered steps and display frames, and close the MCAP chunk holding them."""
        self._flush_frames()
        self._flush_block()

    def _flush_block(self) -> None:
        n = self._n_rows
        if n:
            rows = self._rows[:n]
            self._last_row = rows[-1].copy()
            control = rows[:, self._n_state:].tobytes()
            parts = [wire.double_field(1, rows[0, 0]), wire.int_field(2, n)]
            if self.states == "every_step":
                state = rows[:, :self._n_state].tobytes()
                parts += [wire.int_field(3, STATE_SPEC), wire.varint(5 << 3 | 2), wire.varint(len(state)), state]
            # One step a row (record() after every step) is the rule: its steps are n bytes of 1.
            steps = (_STEPS_TAG + wire.varint(n) + b"\x01" * n if self._single_steps
                     else wire.packed_varints(8, self._steps[:n]))
            parts += [self._control_head, wire.varint(len(control)), control, wire.int_field(7, self._first_row),
                      steps, wire.double_field(9, rows[-1, 0])]
            self.writer.write_serialized(STATE_TOPIC, b"".join(parts), rows[0, 0])
            if not self._single_steps:
                self._steps[:n] = 1
                self._single_steps = True
            self._first_row += n
            self._n_rows = 0
            self._capacity = self.block
        # The chunk is closed: the state stream in the file is then at most BLOCK_DURATION behind
        # the run. Pending frames go with it once the oldest is frame_flush of simulated time (or
        # the writer's flush_interval of wall time) old.
        if self._n_frames and (self._last_time - self._frame_buffer[0, 0] >= self.frame_flush - 1e-9
                               or time.perf_counter() - self._frames_written >= self.writer.flush_interval):
            self._flush_frames()
        self.writer.flush()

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
            generalized = less_mount_inertia(spring + damper, self._armature, qacc)
            force, torque = mount_wrench(generalized, base_mat[:, 0], body_pos[:, self._base - 1], self._mount)
            lift, moment = self.sim.inflation.wrench(length, sites[:, a:b], self._mount)  # as ArmSim.base_wrench
            force, torque = force + lift, torque + moment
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

"""What a log holds: every channel schema'd, the state at every step, display channels equal to
the simulation's own readings, a Foxglove scene that matches the model, and fast encodings that
decode as the protobuf they claim to be."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms
from logs_support import demo_log, record_run  # noqa: F401 - demo_log is a fixture

from mjsoft.logs import LOG_FORMAT, TOPICS, LogReader, wire
from mjsoft.logs import messages as msg
from mjsoft.logs.scene import TransformsTemplate
from mjsoft.sim.arm_sim import ArmSim, shapes_from_sites
from mjsoft.sim.curvature import arc_length, circle_curvature_2d, planar_curvature
from mjsoft.spec.reference import load_arm


def _at(live, t):
    """The live readings at a log time (log times are whole nanoseconds)."""
    return live[min(live, key=lambda k: abs(k - t))]


# --- the fast encoder ------------------------------------------------------------------------


def test_template_decodes_as_protobuf_builds():
    """Random doubles (zeros, negatives, NaN) and timestamps of every varint length round-trip."""
    sim = ArmSim(load_arm("80-65-50"))
    template = TransformsTemplate(sim.model)
    rng = np.random.default_rng(3)
    n = len(template.names)
    stamps = np.array([0, 5, 999_999_999, 1_000_000_000, 127_000_000_001, 2**40 + 123, 7_000_000_000_000])
    xpos = rng.normal(size=(len(stamps), n, 3))
    xquat = rng.normal(size=(len(stamps), n, 4))
    xpos[0, 0] = 0.0
    xquat[1, 2, 1] = -0.0
    xpos[2, 3, 2] = np.nan
    encoded = template.template.encode_many(template.values(xpos, xquat), stamps)
    for k, data in enumerate(encoded):
        decoded = FrameTransforms.FromString(data)
        assert len(decoded.transforms) == n
        for i, t in enumerate(decoded.transforms):
            assert t.timestamp.seconds * 1_000_000_000 + t.timestamp.nanos == stamps[k]
            assert (t.parent_frame_id, t.child_frame_id) == ("world", template.names[i])
            got = [t.translation.x, t.translation.y, t.translation.z, t.rotation.w, t.rotation.x, t.rotation.y,
                   t.rotation.z]
            np.testing.assert_array_equal(got, np.concatenate([xpos[k, i], xquat[k, i]]))


def test_template_rejects_a_builder_that_loses_values():
    with pytest.raises(ValueError, match="exactly once"):
        wire.Template(lambda v, s, ns: msg.Pressures(time=v[0], pressure=v[1:2]), 3)


def test_hand_encoded_fields_are_protobuf():
    state = np.array([[0.5, -1.0, 0.0], [2.0, np.pi, 1e-300]])
    data = (wire.double_field(1, 0.25) + wire.int_field(2, 2) + wire.int_field(3, 24607) + wire.int_field(4, -5)
            + wire.packed_doubles(5, state) + wire.packed_doubles(6, np.zeros(0)) + wire.int_field(7, 2**40))
    block = msg.MjStateBlock.FromString(data)
    assert (block.time, block.rows, block.state_spec, block.control_spec, block.first_row) == (0.25, 2, 24607, -5,
                                                                                                2**40)
    np.testing.assert_array_equal(block.state, state.ravel())
    assert list(block.control) == []
    key = msg.MjKeyframe.FromString(wire.string_field(4, "time went back") + wire.int_field(5, 3))
    assert (key.reason, key.row) == ("time went back", 3)


# --- what the recorder writes --------------------------------------------------------------


def test_every_channel_has_a_schema(demo_log):
    reader = LogReader(demo_log[0])
    channels = {c.topic: c for c in reader.channels()}
    assert set(channels) == set(TOPICS)
    for topic, cls in TOPICS.items():
        assert channels[topic].schema == cls.DESCRIPTOR.full_name
        assert channels[topic].count > 0


def test_state_stream_holds_every_step_exactly(demo_log):
    path, live = demo_log
    states = LogReader(path).arrays("/mujoco/state")
    times = sorted(live)
    assert len(states["time"]) == len(times) == 601
    np.testing.assert_array_equal(states["time"], times)
    for name in ("qpos", "qvel", "act", "ctrl"):
        np.testing.assert_array_equal(states[name], np.array([live[t][name] for t in times]), err_msg=name)


def test_display_channels_are_the_sims_readings(demo_log):
    path, live = demo_log
    reader = LogReader(path)
    segments = reader.arrays("/segments")
    # 10 Hz of simulated time at 8 ms steps: a frame at the first step at or after each 0.1 s.
    expected = [min(t for t in live if t >= k * 0.1 - 1e-9) for k in range(int(max(live) / 0.1 + 1e-9) + 1)]
    np.testing.assert_array_equal(segments["time"], expected)
    for k, t in enumerate(segments["time"]):
        np.testing.assert_allclose(segments["curvature"][k], live[t]["curvature"], rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(segments["arc_length"][k], live[t]["arc_length"], rtol=1e-12)
    wrench = reader.arrays("/base/wrench")
    for k, t in enumerate(wrench["time"]):
        got = [wrench[f"{part}.{axis}"][k] for part in ("force", "torque") for axis in "xyz"]
        np.testing.assert_allclose(got, np.concatenate([live[t]["force"], live[t]["torque"]]), rtol=1e-12,
                                   atol=1e-15)
    for topic, key in (("/actuators/command", "ctrl"), ("/actuators/pressure", "act")):
        got = reader.arrays(topic)
        np.testing.assert_array_equal(got["pressure"], [live[t][key] for t in got["time"]])
    lengths = reader.arrays("/actuators/length")
    np.testing.assert_array_equal(lengths["length"], [live[t]["length"] for t in lengths["time"]])
    pose = reader.arrays("/tip/pose")
    for k, t in enumerate(segments["time"]):
        np.testing.assert_array_equal([pose[f"pose.position.{a}"][k] for a in "xyz"], live[t]["tip"])
        quat = [pose[f"pose.orientation.{a}"][k] for a in "wxyz"]
        rot = np.empty(9)
        mujoco.mju_quat2Mat(rot, np.array(quat))
        np.testing.assert_allclose(rot.reshape(3, 3), live[t]["tip_rot"], atol=1e-12)


def test_scene_and_transforms_draw_the_model(demo_log):
    path, live = demo_log
    reader = LogReader(path)
    spec = load_arm("80-65-50")
    model = ArmSim(spec).model
    scenes = [(t, m) for _, t, m in reader.messages(["/scene/arm"])]
    assert len(scenes) == 1
    # Written through a template of the model's scene: exactly the message arm_scene builds.
    from mjsoft.logs.scene import arm_scene
    built = arm_scene(model, int(round(scenes[0][0] * 1e9)))
    assert scenes[0][1].SerializeToString() == built.SerializeToString()
    scenes = [m for _, m in scenes]
    entities = {e.frame_id: e for e in scenes[0].entities}
    names = [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, b) for b in range(1, model.nbody)]
    # Every body with a visible geom (the drag boxes of mjsoft.build.fluid have none).
    drawn = {names[b - 1] for b in range(1, model.nbody)
             if any(model.geom_rgba[g, 3] > 0 for g in range(model.body_geomadr[b], model.body_geomadr[b] + model.body_geomnum[b]))}
    assert set(entities) == {"world"} | drawn
    assert all(e.frame_locked for e in entities.values())
    boxes = sum(len(e.cubes) for e in entities.values())
    cylinders = sum(len(e.cylinders) for e in entities.values())
    assert boxes == int(np.sum(model.geom_type == mujoco.mjtGeom.mjGEOM_BOX))
    assert cylinders == int(np.sum(model.geom_type == mujoco.mjtGeom.mjGEOM_CYLINDER))
    plate = entities["s0_p0"].cubes[0]  # 80 mm apart + 2 x 6 mm margin, 12 mm deep, 3 mm thick
    assert (plate.size.x, plate.size.y, plate.size.z) == pytest.approx((0.092, 0.012, 0.003))
    for _, t, tf in reader.messages(["/tf"]):
        assert [x.child_frame_id for x in tf.transforms] == names
        got = np.array([[x.translation.x, x.translation.y, x.translation.z] for x in tf.transforms])
        np.testing.assert_array_equal(got, _at(live, t)["xpos"])
    lines = [m for _, _, m in reader.messages(["/scene/actuators"])]
    assert len(lines[0].entities) == model.nu
    assert all(len(e.lines[0].points) == 6 for e in lines[0].entities)
    # Grey while vented, red (actuator 0's colour) as the ramp reaches 10 of 12 psi.
    first, peak = lines[0].entities[0].lines[0].color, lines[len(lines) // 2].entities[0].lines[0].color
    assert first.r == pytest.approx(0.62)
    assert peak.r > 0.8 > peak.g


def test_metadata_names_the_run(demo_log):
    reader = LogReader(demo_log[0])
    meta = reader.metadata()
    assert meta["mjsoft.run"]["arm"] == "80-65-50" and meta["mjsoft.run"]["seed"] == "7"
    assert meta["mjsoft.versions"]["log_format"] == str(LOG_FORMAT) == "3"
    assert int(meta["mjsoft.recorder"]["nq"]) == ArmSim(load_arm("80-65-50")).model.nq
    assert meta["mjsoft.recorder.end"]["rows"] == "601"
    assert reader.complete and reader.problem is None


def test_every_call_option_and_forced_frames(tmp_path):
    path = record_run(tmp_path / "every.mcap", steps=50, every=10)
    reader = LogReader(path)
    counts = {c.topic: c.count for c in reader.channels()}
    assert counts["/segments"] == 6  # calls 0, 10, ..., 50
    assert len(reader.arrays("/mujoco/state")["time"]) == 51


def test_recorder_refuses_a_log_of_another_arm(tmp_path):
    from mjsoft.logs import LogWriter, Recorder

    writer = LogWriter(tmp_path / "x.mcap", spec=load_arm("80-65-35"), mjcf="", command="test")
    with pytest.raises(ValueError, match="not the simulated arm"):
        Recorder(ArmSim(load_arm("80-65-50")), writer)
    writer.abandon()


# --- the readings the recorder shares with ArmSim (core change) ------------------------------


def test_batched_shapes_equal_per_instant_shapes():
    """The recorder fits many instants at once; each equals ArmSim's reading of that instant."""
    for arm in ("80-65-50", "spatial-2seg"):
        sim = ArmSim(load_arm(arm))
        rng = np.random.default_rng(0)
        xpos, xmat, expected = [], [], []
        for _ in range(30):  # more than the scalar-fit threshold, so the vectorized fit runs
            sim.data.ctrl[:] = rng.uniform(0, 1, sim.model.nu) * sim.model.actuator_ctrlrange[:, 1]
            sim.step(20)
            sim.refresh()
            xpos.append(sim.data.site_xpos[sim.marker_sites].copy())
            xmat.append(sim.data.site_xmat[sim.first_marker_sites].copy())
            expected.append(sim.segment_shapes())
            # The same reading, from the per-segment public functions (the pre-batching path).
            for i, seg in enumerate(sim.spec.segments):
                pts = sim.plate_positions(i, frame="segment")
                if seg.layout == "planar":
                    kappa = float(planar_curvature(pts))
                    assert expected[-1].curvature[i] == pytest.approx(kappa, rel=1e-12, abs=1e-12)
                assert expected[-1].arc_length[i] == pytest.approx(
                    float(arc_length(pts, abs(expected[-1].curvature[i]))), rel=1e-12)
        batch = shapes_from_sites(sim.spec, np.array(xpos), np.array(xmat))
        for k, shapes in enumerate(expected):
            np.testing.assert_allclose(batch.curvature[k], shapes.curvature, rtol=1e-12, atol=1e-12)
            np.testing.assert_allclose(batch.arc_length[k], shapes.arc_length, rtol=1e-12)
            np.testing.assert_allclose(batch.bending_plane[k], shapes.bending_plane, rtol=1e-12, atol=1e-12)


def test_curvature_of_points_on_a_circle_is_its_inverse_radius():
    """Closed form: plates on an arc of radius R give 1/R and the arc length R theta, batched or not."""
    radii = np.array([0.05, 0.4, 3.0, 1e4])
    theta = np.linspace(0.0, 0.24, 6)[None, :] / radii[:, None]
    pts = np.stack([radii[:, None] * (1 - np.cos(theta)), np.zeros_like(theta), radii[:, None] * np.sin(theta)], -1)
    many = np.repeat(pts, 8, axis=0)  # 32 fits: the vectorized path
    for batch, r in ((pts, radii), (many, np.repeat(radii, 8))):
        # Nearly straight (R = 10 km over 0.24 m: a 0.7 um sagitta), the fit is good to ~1e-10 1/m.
        np.testing.assert_allclose(circle_curvature_2d(batch[..., [0, 2]]), 1 / r, rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(arc_length(batch, 1 / r), 0.24, rtol=1e-9)


def test_records_appender_writes_what_add_message_writes():
    """The writer's fast path must give byte-identical files (it reaches into mcap's writer)."""
    import io

    from mcap.writer import Writer

    from mjsoft.logs.mcap_fast import message_records, records_appender

    rng = np.random.default_rng(2)
    messages = [(int(rng.integers(1, 4)), int(t), rng.bytes(int(rng.integers(0, 3000))))
                for t in np.sort(rng.integers(0, 10**10, 3000))]
    messages[5] = (2, 0, b"")  # an earlier time than the first, and an empty message
    files = []
    for fast in (False, True):
        out = io.BytesIO()
        w = Writer(out, chunk_size=50_000)
        w.start(profile="test")
        for name in ("/a", "/b", "/c"):
            w.register_channel(name, "protobuf", 0)
        append = records_appender(w)
        assert append is not None
        for start in range(0, len(messages), 97):
            batch = messages[start:start + 97]
            if fast:
                channels, stamps = [m[0] for m in batch], [m[1] for m in batch]
                append(channels, stamps, *message_records(channels, stamps, [m[2] for m in batch]))
            else:
                for channel, stamp, data in batch:
                    w.add_message(channel, stamp, data, stamp)
        w.finish()
        files.append(out.getvalue())
    assert files[0] == files[1]


def test_mjdata_gather_copies_the_rows_it_names():
    from mjsoft.logs.gather import MjDataGather

    sim = ArmSim(load_arm("80-65-50"))
    sim.data.ctrl[0] = 20_000.0
    sim.step(20)
    d = sim.data
    fields = [("length", "ten_length", [4, 0, 2]), ("sites", "site_xpos", [3, 1]), ("quat", "xquat", [1, 5]),
              ("force", "qfrc_constraint", [0, 1, 2]), ("mats", "site_xmat", [0])]
    gather = MjDataGather(d, fields)
    assert gather._view is not None  # mjData laid out as one buffer: the one-call path
    out = np.full(gather.size, np.nan)
    gather(out)
    expected = np.concatenate([getattr(d, attr)[rows].reshape(-1) for _, attr, rows in fields])
    np.testing.assert_array_equal(out, expected)
    assert gather.shapes == {"length": (3,), "sites": (2, 3), "quat": (2, 4), "force": (3,), "mats": (1, 9)}
    gather._view = None  # the copy-per-array path gives the same
    gather._parts = [(getattr(d, attr), np.asarray(rows)) for _, attr, rows in fields]
    again = np.full(gather.size, np.nan)
    gather(again)
    np.testing.assert_array_equal(again, expected)


def test_scene_of_a_model_logged_again_is_the_same_message(tmp_path):
    """The first log of a model builds /scene/arm directly, later ones fill a template of it."""
    from mjsoft.logs import recorder
    from mjsoft.logs.scene import arm_scene

    recorder._scene_templates.clear()
    model = ArmSim(load_arm("80-65-50")).model
    for k in range(3):  # direct, template made, template reused
        reader = LogReader(record_run(tmp_path / f"run{k}.mcap", steps=30))
        (_, t, scene), = list(reader.messages(["/scene/arm"]))
        assert scene.SerializeToString() == arm_scene(model, int(round(t * 1e9))).SerializeToString()
    assert all(template is not None for template in recorder._scene_templates.values())


def test_frame_records_are_the_templates_messages():
    """A whole frame's records at once are the records of each template's messages, one by one."""
    from mjsoft.logs.frames import FrameRecords
    from mjsoft.logs.mcap_fast import message_records
    from mjsoft.logs.recorder import _pose_template, vector_template

    templates = [vector_template(msg.Pressures, "pressure", 3), _pose_template(),
                 vector_template(msg.TendonLengths, "length", 1)]
    records = FrameRecords([3, 1, 2], templates)
    rng = np.random.default_rng(5)
    # Timestamps of every varint length, 0 s included, out of order, and zero values.
    stamps = np.array([0, 5, 1_000_000_000, 8_000_000, 127 * 10**9 + 999_999_999, 129 * 10**9, 3 * 10**17, 200_000_000])
    values = rng.normal(size=(len(stamps), records.n_values))
    values[2] = 0.0
    channels, times, blob, sizes = records.encode(values, stamps)
    columns, start = [], 0
    for template in templates:
        columns.append(template.encode_many(values[:, start:start + template.n_values], stamps))
        start += template.n_values
    datas = [columns[k][f] for f in range(len(stamps)) for k in range(len(templates))]
    want_blob, want_sizes = message_records([3, 1, 2] * len(stamps), np.repeat(stamps, 3), datas)
    assert channels == [3, 1, 2] * len(stamps)
    np.testing.assert_array_equal(times, np.repeat(stamps, 3))
    np.testing.assert_array_equal(sizes, want_sizes)
    assert blob == want_blob
    with pytest.raises(ValueError, match="values: expected shape"):
        records.encode(values[:, 1:], stamps)


def test_writer_without_mcaps_private_parts_writes_the_same_messages(tmp_path):
    """The public add_message path (LogWriter(fast=False), or another mcap version) gives the same
    messages in the same order, in chunks of the same boundaries."""
    fast = LogReader(record_run(tmp_path / "fast.mcap", steps=400))
    slow = LogReader(record_run(tmp_path / "slow.mcap", steps=400, fast=False))
    a, b = list(fast.messages()), list(slow.messages())
    assert len(a) == len(b) > 400 // 125 + 8 * 10
    for (topic_a, time_a, msg_a), (topic_b, time_b, msg_b) in zip(a, b):
        assert (topic_a, time_a) == (topic_b, time_b)
        assert msg_a.SerializeToString() == msg_b.SerializeToString()
    spans = [[(c.message_start_time, c.message_end_time, c.uncompressed_size) for c in reader._summary.chunk_indexes]
             for reader in (fast, slow)]
    assert spans[0] == spans[1] and len(spans[0]) >= 4  # a chunk closed with every block of steps


@pytest.mark.parametrize("compression", ["none", "lz4", "zstd"])
def test_fast_chunk_parse_gives_what_mcaps_parser_gives(tmp_path, compression):
    """mjsoft.logs.mcap_fast.chunk_records against mcap's public breakup_chunk, chunk by chunk."""
    from mcap.data_stream import ReadDataStream
    from mcap.records import Chunk

    from mjsoft.logs.mcap_fast import chunk_records, public_chunk_records

    path = record_run(tmp_path / f"{compression}.mcap", steps=300, compression=compression)
    reader = LogReader(path)
    with open(path, "rb") as f:
        for index in reader._summary.chunk_indexes:
            f.seek(index.chunk_start_offset + 9)
            chunk = Chunk.read(ReadDataStream(f))
            assert chunk.compression == ("" if compression == "none" else compression)
            fast, public = chunk_records(chunk), public_chunk_records(chunk)
            assert len(fast) == len(public) > 0
            for x, y in zip(fast, public):
                assert (x == y) if isinstance(x, tuple) else (type(x) is type(y) and x.id == y.id)
    public = [(topic, t, m.SerializeToString()) for topic, t, m in LogReader(path, fast=False).messages()]
    assert public == [(topic, t, m.SerializeToString()) for topic, t, m in reader.messages()]


@pytest.mark.parametrize("compression", ["lz4", "zstd"])
def test_compressed_logs_read_the_same(tmp_path, compression):
    plain = LogReader(record_run(tmp_path / "plain.mcap", steps=60))
    packed = LogReader(record_run(tmp_path / f"{compression}.mcap", steps=60, compression=compression))
    assert packed.size < plain.size
    for topic in ("/mujoco/state", "/segments", "/tip/pose"):
        a, b = plain.arrays(topic), packed.arrays(topic)
        assert a.keys() == b.keys()
        for key in a:
            np.testing.assert_array_equal(a[key], b[key])


class _Attachments:
    """A log's attachments by name, as LogReader.attachment gives them."""

    path = "log.mcap"

    def __init__(self, **named):
        self.named = {name.replace("_", "."): data for name, data in named.items()}

    def attachment(self, name, missing_ok=False):
        return self.named.get(name)


def test_a_task_scenes_model_reads_back_compressed_or_as_earlier_logs_attached_it():
    import zstandard

    from mjsoft.logs.reader import LogError, model_binary

    model = ArmSim(load_arm("80-65-50")).model
    mjb = np.zeros(mujoco.mj_sizeModel(model), dtype=np.uint8)
    mujoco.mj_saveModel(model, None, mjb)
    raw = mjb.tobytes()
    packed = zstandard.ZstdCompressor(level=3).compress(raw)
    assert len(packed) < len(raw) / 4
    assert model_binary(_Attachments(model_mjb_zst=packed)) == raw
    assert model_binary(_Attachments(model_mjb=raw)) == raw
    assert model_binary(_Attachments()) is None
    with pytest.raises(LogError, match=r"log.mcap: its model.mjb.zst does not decompress"):
        model_binary(_Attachments(model_mjb_zst=raw[:100]))

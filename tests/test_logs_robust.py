"""Reading what goes wrong: a killed writer, a file cut anywhere, flipped bytes, other log formats.
Each gives its readable part or a one-line error naming the file, never a traceback."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
from logs_support import record_run
from mcap.data_stream import ReadDataStream
from mcap.records import Chunk
from mcap.writer import Writer

from mjsoft.cli import main
from mjsoft.logs import LogError, LogReader
from mjsoft.logs import messages as msg
from mjsoft.logs import writer as writer_module
from mjsoft.logs.mcap_fast import chunk_records
from mjsoft.logs.replay import check

ROOT = Path(__file__).resolve().parent.parent


def _read_everything(path) -> tuple[LogReader, int]:
    """Open a log and read every message and the state stream, as replay does."""
    reader = LogReader(path)
    n = sum(1 for _ in reader.messages())
    reader.channels()
    if "mjsoft.recorder" in reader.metadata():
        reader.states()
    return reader, n


@pytest.fixture(scope="module")
def small_log(tmp_path_factory):
    # Small chunks, so that a cut or a flipped byte can land in any part of the file.
    return record_run(tmp_path_factory.mktemp("robust") / "small.mcap", steps=400, chunk_size=16_000)


def _kill_a_writer(path: Path, kill_at: int, flush_interval: float) -> LogReader:
    """A run of 80-65-50 SIGKILLed right after step `kill_at` (8 ms steps); its .partial, read."""
    script = textwrap.dedent(f"""
        import os, signal, sys
        sys.path.insert(0, {str(ROOT)!r})
        from mjsoft.logs import LogWriter, Recorder
        from mjsoft.spec.reference import load_arm
        from mjsoft.sim.arm_sim import ArmSim
        spec = load_arm("80-65-50")
        sim = ArmSim(spec)
        writer = LogWriter({str(path)!r}, spec=spec, mjcf="", command="test", flush_interval={flush_interval!r})
        recorder = Recorder(sim, writer)
        for k in range(2000):
            sim.data.ctrl[0] = 50.0 * k
            sim.step()
            recorder.record()
            if k == {kill_at}:
                os.kill(os.getpid(), signal.SIGKILL)
    """)
    result = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True)
    assert result.returncode == -signal.SIGKILL, result.stderr
    assert not path.exists()
    with pytest.raises(LogError, match="killed mid-run left"):
        LogReader(path)
    reader, _ = _read_everything(path.with_name(path.name + ".partial"))
    assert not reader.complete and "incomplete log" in reader.problem and "byte" in reader.problem
    return reader


def test_killed_writer_loses_at_most_the_last_second(tmp_path):
    """A SIGKILL (as the out-of-memory killer sends) right after step 1400 (t = 11.208 s)."""
    from mjsoft.logs.recorder import FRAME_FLUSH

    killed_at = 1401 * 0.008
    reader = _kill_a_writer(tmp_path / "killed.mcap", 1400, flush_interval=2.0)
    states = reader.states()
    # Blocks of 1 s of steps reach the file as they end (the chunk is closed with each): all but
    # the one in progress survive.
    assert killed_at - 1.0 <= states.time[-1] < killed_at and len(states.state) == 11 * 125
    result = check(reader)
    assert result.largest == 0.0 and result.rows == len(states.state) and result.compared == 11  # 1, ..., 11 s
    # The display frames are derived data, written in batches of FRAME_FLUSH of simulated time (or
    # flush_interval of wall time): the state stream re-simulates them (--derived) to its end.
    frames = reader.arrays("/segments")["time"]
    assert len(frames) >= 25 and frames[-1] >= killed_at - 1.0 - FRAME_FLUSH


def test_killed_writer_with_frames_flushed_at_once_keeps_them_too(tmp_path):
    """flush_interval=0: the frames go with every block of steps, so they reach as far."""
    reader = _kill_a_writer(tmp_path / "killed.mcap", 700, flush_interval=0.0)
    states = reader.states()
    assert len(states.state) == 5 * 125
    frames = reader.arrays("/segments")["time"]
    assert len(frames) >= 25 and frames[-1] >= states.time[-1] - 0.25


def test_a_log_cut_anywhere_loses_at_most_the_last_second(tmp_path):
    """Cut at 40 offsets spread over the file, and next to every chunk boundary: the readable
    states reach to within 1 s of simulated time of what the writer had reached when the file was
    that long (the end of the block in the chunk being written), and re-simulate exactly."""
    path = record_run(tmp_path / "long.mcap", steps=1500)  # 12 s at 8 ms
    full = LogReader(path)
    data = path.read_bytes()
    chunks = sorted(full._summary.chunk_indexes, key=lambda c: c.chunk_start_offset)
    # What the writer had reached once each chunk was out: the last row time of the blocks so far.
    blocks = {int(m.first_row): float(m.last_time) for _, _, m in full.messages(["/mujoco/state"])}
    state_id = next(cid for cid, c in full._summary.channels.items() if c.topic == "/mujoco/state")
    reached, latest = [], 0.0
    for chunk in chunks:
        with open(path, "rb") as f:
            f.seek(chunk.chunk_start_offset + 9)
            inner = chunk_records(Chunk.read(ReadDataStream(f)))
        for item in inner:
            if isinstance(item, tuple) and item[1] == state_id:
                latest = max(latest, msg.MjStateBlock.FromString(item[2]).last_time)
        reached.append(latest)
    assert len(blocks) == 13 and len(chunks) >= 13
    edges = [c.chunk_start_offset + d for c in chunks for d in (-1, 0, 1, c.chunk_length // 2)]
    offsets = sorted(set(np.linspace(chunks[0].chunk_start_offset, len(data) - 1, 40).astype(int).tolist() + edges))
    cut = tmp_path / "cut.mcap.partial"
    states_full = full.states().state
    for offset in offsets:
        cut.write_bytes(data[:offset])
        reader = LogReader(cut)
        rows, _, last = reader.recorded()
        # The chunk the cut falls in (or after): the writer had reached the end of its block.
        inside = [k for k, c in enumerate(chunks) if c.chunk_start_offset < offset]
        writer_at = reached[inside[-1]] if inside else 0.0
        assert (last if rows else 0.0) >= writer_at - 1.0 - 1e-9, (offset, last, writer_at)
        if rows:
            states = reader.states().state
            np.testing.assert_array_equal(states, states_full[:rows])
    assert check(LogReader(cut)).largest == 0.0


def test_info_counts_what_is_readable_and_an_empty_export_is_an_error(tmp_path, capsys):
    path = record_run(tmp_path / "run.mcap", steps=1000)
    data = path.read_bytes()
    cut = tmp_path / "cut.mcap.partial"
    cut.write_bytes(data[:int(len(data) * 0.75)])
    reader = LogReader(cut)
    rows = len(reader.states().state)
    assert 0 < rows < 1001 and rows % 125 == 0
    assert main(["replay", str(cut), "--info"]) == 0
    out = capsys.readouterr().out
    assert f"; {rows} steps readable recorded at 8 ms" in out and "UNFINISHED" in out
    # A window with nothing logged in it, of the whole log or of its readable part: one line, exit 2.
    for log, window in ((path, ["--start", "20", "--end", "30"]), (cut, ["--start", f"{rows * 0.008 + 1:g}"])):
        out_file = tmp_path / "empty.npz"
        assert main(["replay", str(log), "--export", str(out_file), *window]) == 2
        errors = [line for line in capsys.readouterr().err.splitlines() if "error:" in line]
        assert len(errors) == 1 and "nothing logged from" in errors[0] and "readable part spans" in errors[0]
        assert not out_file.exists()
    header_only = tmp_path / "head.mcap.partial"
    header_only.write_bytes(data[:2000])  # the header, metadata and attachments; no chunk
    assert main(["replay", str(header_only), "--export", str(tmp_path / "none.npz")]) == 2
    errors = [line for line in capsys.readouterr().err.splitlines() if "error:" in line]
    assert len(errors) == 1 and "holds no data" in errors[0] and "did not finish" in errors[0]


def test_cut_anywhere_reads_a_prefix_or_says_why(small_log):
    data = small_log.read_bytes()
    full_rows = len(LogReader(small_log).states().state)
    cut_path = small_log.with_name("cut.mcap.partial")
    rng = np.random.default_rng(11)
    offsets = sorted(set([1, 8, 9, 40, 300, len(data) // 3, len(data) // 2, len(data) - 200, len(data) - 9]
                         + rng.integers(10, len(data) - 1, 12).tolist()))
    prefixes = 0
    for offset in offsets:
        cut_path.write_bytes(data[:offset])
        try:
            reader, _ = _read_everything(cut_path)
        except LogError as exc:
            assert str(cut_path) in str(exc)
            continue
        assert not reader.complete and reader.problem
        if "mjsoft.recorder" in reader.metadata():
            rows = len(reader.states().state)
            assert rows <= full_rows
            if rows:
                assert check(reader).largest == 0.0  # the readable prefix re-simulates exactly
                prefixes += 1
    assert prefixes >= 5


def test_flipped_bytes_read_or_fail_cleanly(small_log):
    data = bytearray(small_log.read_bytes())
    rng = np.random.default_rng(5)
    bad = small_log.with_name("flipped.mcap")
    outcomes = {"read": 0, "error": 0}
    for position in rng.integers(0, len(data), 40).tolist():
        flipped = bytearray(data)
        flipped[position] ^= 0xFF
        bad.write_bytes(bytes(flipped))
        try:
            _read_everything(bad)
            outcomes["read"] += 1
        except LogError as exc:
            assert str(bad) in str(exc) and "\n" not in str(exc)
            outcomes["error"] += 1
    assert outcomes["error"] > 0  # checksums catch damage to the compressed chunks


def test_damaged_chunk_is_reported_with_its_offset(small_log):
    data = bytearray(small_log.read_bytes())
    middle = data.find(b"\x06", len(data) // 2)  # a byte inside the data section
    for k in range(middle + 40, middle + 60):
        data[k] ^= 0x55
    bad = small_log.with_name("chunk.mcap")
    bad.write_bytes(bytes(data))
    with pytest.raises(LogError, match=r"damaged.*byte [\d,]+"):
        _read_everything(bad)


def test_not_an_mcap_file(tmp_path):
    junk = tmp_path / "junk.mcap"
    junk.write_bytes(b"this is not a log at all" * 10)
    with pytest.raises(LogError, match="not an MCAP file"):
        LogReader(junk)


def test_cli_gives_one_line_errors(tmp_path, small_log, capsys):
    junk = tmp_path / "junk.mcap"
    junk.write_bytes(b"\x00" * 64)
    assert main(["replay", str(junk), "--check"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "not an MCAP file" in err and "Traceback" not in err
    assert main(["replay", str(tmp_path / "missing.mcap")]) == 2
    assert "no such log" in capsys.readouterr().err
    data = bytearray(small_log.read_bytes())
    # Inside a chunk that --check reads (one holding the state stream), half way through the file.
    summary = LogReader(small_log)._summary
    state = next(cid for cid, c in summary.channels.items() if c.topic == "/mujoco/state")
    chunks = [c for c in summary.chunk_indexes if state in c.message_index_offsets]
    middle = min(chunks, key=lambda c: abs(c.chunk_start_offset - len(data) // 2))
    start = middle.chunk_start_offset + middle.chunk_length // 2
    for k in range(start, start + 30):
        data[k] ^= 0xA5
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(bytes(data))
    assert main(["replay", str(bad), "--check"]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and str(bad) in err


def test_newer_log_format_is_recognised(tmp_path, monkeypatch):
    monkeypatch.setattr(writer_module, "LOG_FORMAT", 99)
    path = record_run(tmp_path / "future.mcap", steps=10)
    monkeypatch.undo()
    with pytest.raises(LogError, match="newer mjsoft.*log format 99.*upgrade"):
        LogReader(path)


def test_format_1_log_is_read_and_replay_says_what_it_lacks(tmp_path, capsys):
    """A log as mjsoft 0.1.0 wrote it: one MjState message per step, no keyframe."""
    path = tmp_path / "old.mcap"
    from mcap_protobuf.schema import register_schema

    with open(path, "wb") as f:
        w = Writer(f)
        w.start(profile="mjsoft")
        w.add_metadata("mjsoft.versions", {"log_format": "1", "mjsoft": "0.1.0"})
        w.add_metadata("mjsoft.run", {"arm": "80-65-50", "command": "demo", "seed": ""})
        channel = w.register_channel("/mujoco/state", "protobuf", register_schema(w, msg.MjState))
        for k in range(5):
            m = msg.MjState(time=0.008 * k, qpos=[0.1 * k, 2.0], qvel=[k], act=[], ctrl=[1.0], step=k)
            w.add_message(channel, int(8e6 * k), m.SerializeToString(), int(8e6 * k))
        w.finish()
    reader = LogReader(path)
    assert reader.format == 1 and "older" in reader.format_note
    states = reader.arrays("/mujoco/state")
    np.testing.assert_allclose(states["qpos"][:, 0], [0.0, 0.1, 0.2, 0.3, 0.4])
    assert main(["replay", str(path), "--check"]) == 2
    err = capsys.readouterr().err
    assert "log format 1" in err and "cannot run" in err


def test_reader_does_not_leave_files_open(small_log):
    before = len(os.listdir("/proc/self/fd"))
    for _ in range(5):
        _read_everything(small_log)
    assert len(os.listdir("/proc/self/fd")) <= before

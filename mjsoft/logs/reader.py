"""The one MCAP reader: metadata, attachments, decoded messages and arrays of an mjsoft log.

Reading is robust by construction:
- a finished log is read through its index (summary section): by topic, in time order;
- a log without a usable index (a writer killed mid-run leaves NAME.mcap.partial) is read front
  to back, and yields everything up to the last complete chunk; `LogReader.problem` says where
  the readable prefix ends (byte offset and the last time in it);
- a damaged log (a chunk whose checksum fails, bytes that are not MCAP) raises LogError naming
  the file, the byte offset and what is wrong, after whatever precedes the damage;
- a log written by another log format is recognised from its "mjsoft.versions" metadata:
  older formats are read where they can be (and `format_note` says what they lack), newer
  ones raise LogError asking for a newer mjsoft.
"""

from __future__ import annotations

import heapq
import struct
from dataclasses import dataclass
from pathlib import Path
from typing import Iterator, NamedTuple

import numpy as np
from google.protobuf.message import DecodeError
from mcap.data_stream import ReadDataStream
from mcap.exceptions import McapError
from mcap.reader import SeekingReader
from mcap.records import Attachment, Channel, Chunk, Footer, MessageIndex, Metadata, Schema
from mcap.stream_reader import CRCValidationError, StreamReader
from mcap_protobuf.decoder import DecoderFactory

from mjsoft.errors import MjsoftError
from mjsoft.logs.mcap_fast import chunk_records, public_chunk_records
from mjsoft.logs.writer import LOG_FORMAT

OLDEST_FORMAT = 1  # the oldest log format this mjsoft still reads
CTRL_SPEC = 64  # mujoco.mjtState.mjSTATE_CTRL
INTEGRATION_SPEC = 32767  # mujoco.mjtState.mjSTATE_INTEGRATION
MAGIC = b"\x89MCAP0\r\n"


class LogError(MjsoftError, ValueError):
    """A file that is not a readable mjsoft log; the message names the file."""


# What parsing damaged bytes raises, from mcap, zstd/lz4, struct and protobuf alike.
_DAMAGE = (McapError, CRCValidationError, DecodeError, ValueError, KeyError, IndexError, OSError, EOFError,
           UnicodeDecodeError, MemoryError, OverflowError, struct.error, TypeError, RuntimeError)


@dataclass(frozen=True)
class ChannelInfo:
    topic: str
    schema: str
    count: int
    first: float | None  # s
    last: float | None


class Keyframe(NamedTuple):
    """A logged full state of one row (see mjsoft.logs.messages.MjKeyframe)."""

    row: int
    time: float
    spec: int  # mjtState bits of `state`
    state: np.ndarray
    reason: str  # "start", "periodic", "end", or what jump it marks

    @property
    def restart(self) -> bool:
        """An exact restart point (mjSTATE_INTEGRATION: warm start and inputs included)."""
        return self.spec & INTEGRATION_SPEC == INTEGRATION_SPEC


@dataclass
class Inputs:
    """A log's state stream as written: what re-simulation starts from and drives the model with."""

    state_spec: int  # mjtState bits of a row's state (re-simulated, or `stored`)
    control_spec: int  # mjtState bits of `control`
    timestep: float
    steps: np.ndarray  # (rows,) mj_step calls into each row from the one before; 0: a keyframe restarts there
    control: np.ndarray  # (rows, mj_stateSize(control_spec)): the inputs that drove those steps
    keyframes: list[Keyframe]  # in row order, one per row at most (restart points first)
    stored: np.ndarray | None  # (rows, mj_stateSize(state_spec)) when the log keeps every row's state
    last_time: float | None  # time of the last row (None: no rows)

    @property
    def rows(self) -> int:
        return len(self.steps)

    def approximate_times(self) -> np.ndarray:
        """Each row's time from the keyframe before it and the steps since, to ~1e-12 s (MuJoCo adds
        the step at every step; the exact times come from re-simulation or `stored`)."""
        if self.stored is not None:
            return self.stored[:, 0].copy()
        out = np.full(self.rows, np.nan)
        starts = list(self.keyframes) + [None]
        for k, following in zip(starts[:-1], starts[1:]):
            end = self.rows if following is None else following.row
            out[k.row:end] = k.time + np.cumsum(np.concatenate([[0], self.steps[k.row + 1:end]])) * self.timestep
        return out


@dataclass
class States:
    """Every recorded step of a run, as MuJoCo state vectors: stored in the log or re-simulated."""

    state_spec: int
    control_spec: int
    state: np.ndarray  # (rows, mj_stateSize(state_spec)): time, qpos, qvel, act, ...
    control: np.ndarray  # (rows, mj_stateSize(control_spec))
    keyframes: list[Keyframe]  # in row order

    @property
    def time(self) -> np.ndarray:
        return self.state[:, 0]


class LogReader:
    """Read one mjsoft log (finished, or the .partial of a killed writer)."""

    def __init__(self, path: str | Path, fast: bool = True):
        self.path = Path(path)
        # Chunks parsed by mjsoft.logs.mcap_fast (several times faster), or by mcap's public parser.
        self._chunk_records = chunk_records if fast else public_chunk_records
        if not self.path.exists():
            partial = self.path.with_name(self.path.name + ".partial")
            hint = f" (a writer killed mid-run left {partial})" if partial.exists() else ""
            raise LogError(f"{self.path}: no such log{hint}")
        if self.path.is_dir():
            raise LogError(f"{self.path}: is a directory, not a log")
        self.size = self.path.stat().st_size
        self.problem: str | None = None  # set when only a prefix of the file could be read
        self._summary = None
        self._metadata: dict[str, dict[str, str]] | None = None
        self._decoders = DecoderFactory()
        self._check_magic()
        with open(self.path, "rb") as f:
            f.seek(max(0, self.size - 8))
            # A finished file ends with the magic too; in one that does, a record running past
            # the end is damage, not a writer that stopped.
            self.finished = self.size >= 16 and f.read(8) == MAGIC
        self._summary = self._read_summary() if self.finished else None
        if self._summary is None:
            self.problem = self._scan_note()
        self.format, self.format_note = self._recognise_format()

    # --- what the file is -----------------------------------------------------------------

    def _check_magic(self) -> None:
        with open(self.path, "rb") as f:
            head = f.read(8)
        if head != MAGIC:
            raise LogError(f"{self.path}: not an MCAP file (it does not start with the MCAP magic bytes)")

    def _read_summary(self):
        """The summary section, if it is there and every chunk index points at a chunk."""
        try:
            with open(self.path, "rb") as f:
                summary = SeekingReader(f, validate_crcs=True).get_summary()
                if summary is None or summary.statistics is None:
                    return None
                for index in summary.chunk_indexes:
                    f.seek(index.chunk_start_offset)
                    if f.read(1) != b"\x06":  # Opcode.CHUNK
                        return None
            return summary
        except _DAMAGE:
            return None

    @property
    def complete(self) -> bool:
        """True for a cleanly closed log (summary and index present and readable)."""
        return self._summary is not None

    def _scan_note(self) -> str:
        """Read the file front to back once: where does the readable part end, and why?"""
        last_time, end, error = None, 8, None
        with open(self.path, "rb") as f:
            try:
                for record, offset in self._stream_records(f):
                    end = offset
                    if isinstance(record, tuple):
                        t = record[0] * 1e-9
                        last_time = t if last_time is None else max(last_time, t)
            except LogError as exc:
                error = str(exc)
        where = f"messages stamped up to t = {last_time:.3f} s" if last_time is not None else "no message"
        if error is not None:
            return error
        if self.finished:
            return f"{self.path}: its index (summary section) is damaged; read front to back instead ({where})"
        return (f"{self.path}: incomplete log (the writer did not finish it): readable up to byte "
                f"{end:,} of {self.size:,}, {where}")

    def _stream_records(self, f) -> Iterator[tuple[object, int]]:
        """(record, byte offset after it) front to back, chunks opened; stops cleanly at a truncation.

        Raises LogError for damage: a record that is not MCAP, a chunk whose checksum fails.
        """
        reader = StreamReader(f, emit_chunks=True, record_size_limit=self.size)
        records = reader.records
        while True:
            start = f.tell()
            try:
                record = next(records)
            except StopIteration:
                return
            except _DAMAGE as exc:
                if not self.finished and self._truncated_at(f, start):
                    return
                raise LogError(f"{self.path}: damaged at byte {start:,} of {self.size:,} ({_describe(exc)})") from None
            if isinstance(record, Chunk):
                try:
                    inner = self._chunk_records(record)
                except _DAMAGE as exc:
                    raise LogError(f"{self.path}: damaged chunk at byte {start:,} of {self.size:,} "
                                   f"({_describe(exc)})") from None
                for item in inner:
                    yield item, f.tell()
            else:
                yield record, f.tell()
            if isinstance(record, Footer):
                return

    def _truncated_at(self, f, start: int) -> bool:
        """A record that runs past the end of the file: the file was cut, not damaged."""
        if start >= self.size:
            return True
        f.seek(start)
        header = f.read(9)
        if len(header) < 9:
            return True
        length = int.from_bytes(header[1:9], "little")
        return start + 9 + length > self.size

    def _recognise_format(self) -> tuple[int | None, str]:
        versions = self.metadata().get("mjsoft.versions")
        if versions is None:
            return None, "not written by mjsoft (no mjsoft.versions metadata): channels are readable, replay is not"
        try:
            fmt = int(versions.get("log_format", ""))
        except ValueError:
            raise LogError(f"{self.path}: mjsoft.versions has no valid log_format "
                           f"({versions.get('log_format')!r})") from None
        who = f"mjsoft {versions.get('mjsoft', '?')}"
        if fmt > LOG_FORMAT:
            raise LogError(f"{self.path}: written by a newer mjsoft ({who}, log format {fmt}); this mjsoft reads "
                           f"formats {OLDEST_FORMAT}-{LOG_FORMAT}: upgrade mjsoft to read it")
        if fmt < OLDEST_FORMAT:
            raise LogError(f"{self.path}: log format {fmt} ({who}) is older than any this mjsoft reads "
                           f"({OLDEST_FORMAT}-{LOG_FORMAT})")
        if fmt == 1:
            return fmt, (f"log format {fmt} ({who}), older than this mjsoft's {LOG_FORMAT}: its channels are "
                         f"readable; it has no keyframe (exact initial state), so replay --check cannot run")
        if fmt < LOG_FORMAT:
            return fmt, (f"log format {fmt} ({who}), older than this mjsoft's {LOG_FORMAT}: read in full "
                         f"(it stores the state of every step)")
        return fmt, f"log format {fmt} ({who})"

    # --- records ----------------------------------------------------------------------------

    def _all_records(self) -> Iterator[object]:
        with open(self.path, "rb") as f:
            for record, _ in self._stream_records(f):
                yield record

    def metadata(self) -> dict[str, dict[str, str]]:
        if self._metadata is None:
            found: dict[str, dict[str, str]] = {}
            try:
                if self._summary is not None:
                    with open(self.path, "rb") as f:
                        for m in SeekingReader(f).iter_metadata():
                            found[m.name] = dict(m.metadata)
                else:
                    for record in self._all_records():
                        if isinstance(record, Metadata):
                            found[record.name] = dict(record.metadata)
            except _DAMAGE as exc:
                raise LogError(f"{self.path}: cannot read its metadata ({_describe(exc)})") from None
            self._metadata = found
        return self._metadata

    def attachment(self, name: str, missing_ok: bool = False) -> bytes | None:
        """The bytes of an attachment; None where it is absent and `missing_ok`."""
        try:
            if self._summary is not None:
                with open(self.path, "rb") as f:
                    for att in SeekingReader(f, validate_crcs=True).iter_attachments():
                        if att.name == name:
                            return bytes(att.data)
            else:
                for record in self._all_records():
                    if isinstance(record, Attachment) and record.name == name:
                        return bytes(record.data)
        except _DAMAGE as exc:
            raise LogError(f"{self.path}: cannot read attachment {name!r} ({_describe(exc)})") from None
        if missing_ok:
            return None
        raise LogError(f"{self.path}: no attachment {name!r}")

    def _raw(self, topics: list[str] | None) -> Iterator[tuple[Schema | None, Channel, int, bytes]]:
        """(schema, channel, log time in ns, data) in log-time order (file order for an unfinished log)."""
        wanted = None if topics is None else set(topics)
        if self._summary is not None:
            yield from self._indexed(wanted)
            return
        schemas: dict[int, Schema] = {}
        channels: dict[int, Channel] = {}
        for record in self._all_records():
            if isinstance(record, tuple):
                log_time, cid, data = record
                channel = channels.get(cid)
                if channel is None:
                    raise LogError(f"{self.path}: damaged (a message on unknown channel {cid})")
                if wanted is None or channel.topic in wanted:
                    yield schemas.get(channel.schema_id), channel, log_time, data
            elif isinstance(record, Schema):
                schemas[record.id] = record
            elif isinstance(record, Channel):
                channels[record.id] = record

    def _indexed(self, wanted: set[str] | None):
        """Messages of a finished log through its chunk index, merged into log-time order.

        Chunks are opened in order of their first message time, and a chunk is opened only when
        the next message due could come from it, so at most the overlapping chunks are in memory.
        """
        s = self._summary
        ids = {cid for cid, ch in s.channels.items() if wanted is None or ch.topic in wanted}
        chunks = sorted((index for index in s.chunk_indexes
                         if not index.message_index_offsets or ids & set(index.message_index_offsets)),
                        key=lambda index: (index.message_start_time, index.chunk_start_offset))
        pending: list = []
        opened = 0
        with open(self.path, "rb") as f:
            while opened < len(chunks) or pending:
                while opened < len(chunks) and (not pending or chunks[opened].message_start_time <= pending[0][0]):
                    index = chunks[opened]
                    try:
                        f.seek(index.chunk_start_offset + 9)
                        records = self._chunk_records(Chunk.read(ReadDataStream(f)))
                    except _DAMAGE as exc:
                        raise LogError(f"{self.path}: damaged chunk at byte {index.chunk_start_offset:,} of "
                                       f"{self.size:,} ({_describe(exc)})") from None
                    for k, record in enumerate(records):
                        if isinstance(record, tuple) and record[1] in ids:
                            # (time, chunk, position) orders uniquely: data is never compared.
                            heapq.heappush(pending, (record[0], opened, k, record[1], record[2]))
                    opened += 1
                log_time, _, _, cid, data = heapq.heappop(pending)
                channel = s.channels[cid]
                yield s.schemas.get(channel.schema_id), channel, log_time, data

    def messages(self, topics: list[str] | None = None) -> Iterator[tuple[str, float, object]]:
        """(topic, time in s, decoded protobuf message); log-time order for finished logs."""
        decoders: dict[int, object] = {}
        for schema, channel, log_time, data in self._raw(topics):
            decode = decoders.get(channel.id)
            if decode is None:
                try:
                    decode = self._decoders.decoder_for(channel.message_encoding, schema)
                except _DAMAGE as exc:
                    raise LogError(f"{self.path}: damaged schema {schema.name if schema else '?'} of "
                                   f"{channel.topic} ({_describe(exc)})") from None
                if decode is None:
                    raise LogError(f"{self.path}: cannot decode topic {channel.topic} "
                                   f"(encoding {channel.message_encoding!r})")
                decoders[channel.id] = decode
            try:
                decoded = decode(data)
            except _DAMAGE as exc:
                raise LogError(f"{self.path}: damaged message on {channel.topic} at t = "
                               f"{log_time * 1e-9:.3f} s ({_describe(exc)})") from None
            yield channel.topic, log_time * 1e-9, decoded

    # --- summaries ------------------------------------------------------------------------

    def channels(self) -> list[ChannelInfo]:
        """Every channel with its schema, message count and time span."""
        if self._summary is not None and self._summary.statistics is not None:
            s = self._summary
            counts = s.statistics.channel_message_counts
            spans: dict[int, list[int]] = {}
            with open(self.path, "rb") as f:  # the message indexes hold every message's time
                for index in s.chunk_indexes:
                    for cid, offset in index.message_index_offsets.items():
                        f.seek(offset + 9)  # past the record's opcode and length
                        try:
                            times = [t for t, _ in MessageIndex.read(ReadDataStream(f)).records]
                        except _DAMAGE as exc:
                            raise LogError(f"{self.path}: damaged message index ({_describe(exc)})") from None
                        if times:
                            span = spans.setdefault(cid, [min(times), max(times)])
                            span[0], span[1] = min(span[0], min(times)), max(span[1], max(times))
            out = []
            for cid, ch in sorted(s.channels.items()):
                schema = s.schemas.get(ch.schema_id)
                span = spans.get(cid)
                out.append(ChannelInfo(ch.topic, schema.name if schema else "", counts.get(cid, 0),
                                       None if span is None else span[0] * 1e-9,
                                       None if span is None else span[1] * 1e-9))
            return out
        found: dict[str, list] = {}
        for schema, channel, log_time, _ in self._raw(None):
            entry = found.setdefault(channel.topic, [schema.name if schema else "", 0, None, None])
            t = log_time * 1e-9
            entry[1] += 1
            entry[2] = t if entry[2] is None else min(entry[2], t)
            entry[3] = t if entry[3] is None else max(entry[3], t)
        return [ChannelInfo(topic, *entry) for topic, entry in found.items()]

    def recorder(self) -> dict[str, str]:
        """The "mjsoft.recorder" metadata (what the state stream holds); LogError if absent."""
        info = self.metadata().get("mjsoft.recorder")
        if info is None:
            raise LogError(f"{self.path}: no recorded simulation (no mjsoft.recorder metadata)"
                           + (f"; {self.format_note}" if self.format != LOG_FORMAT else ""))
        return info

    def run(self) -> dict[str, str]:
        return self.metadata().get("mjsoft.run", {})

    # --- arrays -------------------------------------------------------------------------------

    def inputs(self) -> Inputs:
        """The state stream as it is in the file: controls and steps of every row, the keyframes
        (and every row's state where the log keeps it). Nothing is re-simulated."""
        if self.format is not None and self.format < 2:
            raise LogError(f"{self.path}: {self.format_note}")
        info = self.recorder()
        n_state, n_control = int(info["state_size"]), int(info["control_size"])
        dt = float(info["timestep"])
        blocks, keyframes = [], {}
        for topic, _, m in self.messages(["/mujoco/state", "/mujoco/keyframe"]):
            if topic == "/mujoco/keyframe":
                key = Keyframe(int(m.row), float(m.time), int(m.spec), np.array(m.state), m.reason)
                if key.row not in keyframes or (key.restart and not keyframes[key.row].restart):
                    keyframes[key.row] = key
                continue
            rows = int(m.rows)
            state = np.asarray(m.state, dtype=float)
            control = np.asarray(m.control, dtype=float)
            steps = np.asarray(m.steps, dtype=np.int64) if self.format >= 3 else None
            if (control.size != rows * n_control or state.size not in (0, rows * n_state)
                    or (steps is not None and steps.size != rows)):
                raise LogError(f"{self.path}: damaged state block at row {m.first_row} "
                               f"({control.size} controls for {rows} rows of {n_control})")
            blocks.append((int(m.first_row), state.reshape(-1, n_state), control.reshape(rows, n_control), steps,
                           float(m.last_time) if self.format >= 3 else (state[-n_state] if rows else None)))
        blocks.sort(key=lambda b: b[0])
        expected = 0
        for first, _, control, _, _ in blocks:
            if first != expected:
                raise LogError(f"{self.path}: state rows {expected}-{first - 1} are missing")
            expected = first + len(control)
        # A keyframe whose rows were lost is no use.
        keys = [keyframes[row] for row in sorted(keyframes) if row < expected]
        control = np.concatenate([b[2] for b in blocks]) if blocks else np.empty((0, n_control))
        kept = [b[1] for b in blocks if len(b[1])]
        stored = None
        if kept and len(kept) == len(blocks):
            stored = np.concatenate(kept)
        elif kept:
            raise LogError(f"{self.path}: some state blocks hold their states and some do not")
        if self.format >= 3:
            steps = np.concatenate([b[3] for b in blocks]) if blocks else np.zeros(0, np.int64)
        else:  # format 2: every row's state; the steps follow from the times, a keyframe restarts
            steps = np.zeros(expected, np.int64)
            if stored is not None and expected > 1:
                steps[1:] = np.rint(np.diff(stored[:, 0]) / dt).astype(np.int64)
            for k in keys:
                steps[k.row] = 0
        return Inputs(int(info["state_spec"]), int(info["control_spec"]), dt, steps, control, keys, stored,
                      blocks[-1][4] if blocks else None)

    def states(self) -> States:
        """Every recorded step's full state: as stored where the log keeps it, else re-simulated
        from the keyframes and controls (mjsoft.logs.resim; exact on the same MuJoCo build)."""
        inputs = self.inputs()
        if inputs.stored is not None or not inputs.rows:
            state = inputs.stored if inputs.stored is not None else np.empty((0, int(self.recorder()["state_size"])))
            return States(inputs.state_spec, inputs.control_spec, state, inputs.control, inputs.keyframes)
        from mjsoft.logs.resim import Replay

        return Replay(self, inputs=inputs).states()

    def iter_states(self, start: float | None = None, end: float | None = None
                    ) -> Iterator[tuple[int, np.ndarray, np.ndarray]]:
        """(row, full state, controls) of each recorded step with time in [start, end] (s), in
        row order, re-simulated from the keyframe before `start` (only as far as needed)."""
        from mjsoft.logs.resim import Replay

        replay = Replay(self)
        for row in replay.rows(start, end):
            yield row, replay.state(), replay.inputs.control[row]

    def arrays(self, topic: str) -> dict[str, np.ndarray]:
        """Numeric fields of a topic as arrays, one row per message: {"time": (n,), field: (n, ...)}.

        Nested messages flatten to dotted names ("force.x"); repeated numbers become 2-D. For
        /mujoco/state: time, qpos, qvel, act and ctrl (or `control`), one row per recorded step.
        """
        if topic == "/mujoco/state" and self.format is not None and self.format >= 2:
            return self._state_arrays()
        if not any(c.topic == topic for c in self.channels()):
            raise LogError(f"{self.path}: no topic {topic!r} (topics: "
                           f"{', '.join(c.topic for c in self.channels())})")
        columns: dict[str, list] = {"time": []}
        plan, own_time = None, False
        for _, t, m in self.messages([topic]):
            if plan is None:
                plan = _flatten_plan(m.DESCRIPTOR)
                own_time = any(name == "time" for name, _ in plan)  # mjsoft messages carry their time
                columns.update({name: [] for name, _ in plan})
            if not own_time:
                columns["time"].append(t)
            for name, path in plan:
                value = m
                for attr in path:
                    value = getattr(value, attr)
                columns[name].append(list(value) if hasattr(value, "__len__") else value)
        out = {}
        for name, values in columns.items():
            try:
                out[name] = np.array(values, dtype=float)
            except ValueError:  # a repeated field whose length changes: one array per message
                out[name] = np.array([np.asarray(v, dtype=float) for v in values], dtype=object)
        return out

    def _state_arrays(self) -> dict[str, np.ndarray]:
        info = self.recorder()
        s = self.states()
        nq, nv, na = (int(info[k]) for k in ("nq", "nv", "na"))
        out = {"time": s.state[:, 0], "qpos": s.state[:, 1:1 + nq], "qvel": s.state[:, 1 + nq:1 + nq + nv],
               "act": s.state[:, 1 + nq + nv:1 + nq + nv + na]}
        out["ctrl" if s.control_spec == CTRL_SPEC else "control"] = s.control
        return out

    def recorded(self) -> tuple[int, float | None, float | None]:
        """(rows, first time, last time) of the state stream that can be read (no re-simulation)."""
        if self.format is None or self.format < 2 or "mjsoft.recorder" not in self.metadata():
            return 0, None, None
        first, rows, last = None, 0, None
        for _, t, m in self.messages(["/mujoco/state"]):
            first = t if first is None else min(first, t)
            rows += int(m.rows)
            end = float(m.last_time) if self.format >= 3 else (m.state[-int(self.recorder()["state_size"])]
                                                                 if m.rows else t)
            last = end if last is None else max(last, end)
        return rows, first, last


def _flatten_plan(descriptor, prefix: tuple[str, ...] = ()) -> list[tuple[str, tuple[str, ...]]]:
    """(column name, attribute path) of every numeric field, nested singular messages included."""
    from google.protobuf.descriptor import FieldDescriptor as F

    numeric = {F.TYPE_DOUBLE, F.TYPE_FLOAT, F.TYPE_INT64, F.TYPE_UINT64, F.TYPE_INT32, F.TYPE_UINT32,
               F.TYPE_SINT32, F.TYPE_SINT64, F.TYPE_FIXED32, F.TYPE_FIXED64, F.TYPE_BOOL}
    plan = []
    for field in descriptor.fields:
        path = prefix + (field.name,)
        repeated = getattr(field, "is_repeated", None)
        repeated = field.label == F.LABEL_REPEATED if repeated is None else repeated
        if field.type == F.TYPE_MESSAGE:
            if not repeated:
                plan.extend(_flatten_plan(field.message_type, path))
        elif field.type in numeric:
            plan.append((".".join(path), path))
    return plan


def _describe(exc: BaseException) -> str:
    text = str(exc) or type(exc).__name__
    return text if len(text) < 200 else text[:200] + "..."


def read_spec(reader: LogReader):
    """The ArmSpec a log was recorded with, rebuilt exactly from its spec.toml attachment."""
    import tomllib

    from mjsoft.spec.arm import SpecError, spec_from_dict

    text = reader.attachment("spec.toml").decode()
    try:
        return spec_from_dict(tomllib.loads(text))
    except (tomllib.TOMLDecodeError, SpecError) as exc:
        raise LogError(f"{reader.path}: its spec.toml does not load ({exc})") from None


def model_binary(reader: LogReader) -> bytes | None:
    """The MJB of the model a log was recorded with, where it carries one (a task scene,
    mjsoft.envs): its model.mjb.zst attachment decompressed, or model.mjb as logs before the
    compressed attachment have it; None for a bare arm (rebuilt from spec.toml)."""
    packed = reader.attachment(MODEL_MJB_ZST, missing_ok=True)
    if packed is None:
        return reader.attachment(MODEL_MJB, missing_ok=True)
    import zstandard

    try:
        return zstandard.ZstdDecompressor().decompress(packed)
    except zstandard.ZstdError as exc:
        raise LogError(f"{reader.path}: its {MODEL_MJB_ZST} does not decompress ({exc})") from None


def read_model(reader: LogReader):
    """The MjModel a log was recorded with: its MJB (model_binary), exact, where the run was a
    task scene (an arm with objects attached, mjsoft.envs); otherwise rebuilt from spec.toml."""
    import mujoco

    from mjsoft.build.generator import arm_model

    mjb = model_binary(reader)
    if mjb is None:
        return arm_model(read_spec(reader))
    try:
        return mujoco.MjModel.from_binary_path(MODEL_MJB, {MODEL_MJB: mjb})
    except Exception as exc:  # noqa: BLE001 - MuJoCo raises plain errors for a bad MJB
        raise LogError(f"{reader.path}: its {MODEL_MJB} does not load ({_describe(exc)})") from None


MODEL_MJB = "model.mjb"
MODEL_MJB_ZST = "model.mjb.zst"  # zstd: a task scene's MJB is ~1.3 MB, 62 kB compressed

__all__ = ["ChannelInfo", "Inputs", "Keyframe", "LogError", "LogReader", "MODEL_MJB", "MODEL_MJB_ZST", "States",
           "model_binary", "read_model", "read_spec"]

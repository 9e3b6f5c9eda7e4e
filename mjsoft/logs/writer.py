"""The one MCAP writer. Every command that simulates logs through it.

A log holds: the arm spec (TOML) and MJCF as attachments; versions, seed and config as
metadata; one channel per stream, each with a protobuf schema. It is written to
``NAME.mcap.partial`` and renamed to ``NAME.mcap`` only when closed cleanly, so a finished log
is never confused with one whose writer was killed (whose readable prefix stays usable).
"""

from __future__ import annotations

import ctypes
import datetime as _dt
import functools
import json
import os
import platform
import sys
from pathlib import Path
from time import monotonic as _clock
from typing import Any

import mujoco
import numpy as np
import zstandard
from mcap.well_known import MessageEncoding
from mcap.writer import CompressionType, Writer
from mcap_protobuf.schema import build_file_descriptor_set

import mjsoft
from mjsoft.logs.mcap_fast import MESSAGE_HEADER, message_records, records_appender
from mjsoft.spec.arm import ArmSpec, spec_hash, spec_to_toml

# Bumped whenever a channel's meaning or schema changes incompatibly. 1: one MjState message per
# step; 2: MjStateBlock + MjKeyframe, display channels at a display rate, Foxglove scene and tf;
# 3: the state stream holds every step's controls and the full state at keyframes only (periodic,
# jumps, the end); readers re-simulate the rest (mjsoft.logs.resim).
LOG_FORMAT = 3
PROFILE = "mjsoft"
# Chunk compression. The state stream is doubles that compress little (1.33x with lz4, 1.5x with
# zstd); at every step of a simulation lz4 costs ~2 us (4 % of a 50 us step) and zstd ~10 us,
# so logs are written uncompressed by default and compressed where size matters more than time
# (LogWriter(compression="lz4"), or afterwards with the `mcap` CLI).
COMPRESSION = {"lz4": CompressionType.LZ4, "zstd": CompressionType.ZSTD, "none": CompressionType.NONE}


def _sync_file_range():
    """Linux's sync_file_range, or None: it starts writing a file's pages to disk and returns."""
    try:
        call = ctypes.CDLL(None, use_errno=True).sync_file_range
    except (OSError, AttributeError, TypeError):  # not Linux
        return None
    call.argtypes = [ctypes.c_int, ctypes.c_int64, ctypes.c_int64, ctypes.c_uint]
    return call


_START_WRITEBACK = _sync_file_range()
_SYNC_FILE_RANGE_WRITE = 2
# Bytes written between two starts of their writeback (see LogWriter._maybe_flush).
WRITEBACK_BYTES = 1 << 20


def versions() -> dict[str, str]:
    return {
        "log_format": str(LOG_FORMAT),
        "mjsoft": mjsoft.__version__,
        "mujoco": mujoco.__version__,
        "numpy": np.__version__,
        "python": sys.version.split()[0],
        "platform": platform.platform(),
    }


@functools.lru_cache(maxsize=None)
def _schema(message_class) -> tuple[str, bytes]:
    """(full name, serialized FileDescriptorSet) of a protobuf message type, built once per process."""
    return message_class.DESCRIPTOR.full_name, build_file_descriptor_set(message_class).SerializeToString()


def default_log_path(command: str, name: str, root: str | Path = "logs") -> Path:
    stamp = _dt.datetime.now(_dt.timezone.utc).strftime("%Y%m%dT%H%M%S_%fZ")
    safe = "".join(c if c.isalnum() or c in "-_." else "_" for c in name)
    return Path(root) / f"{command}-{safe}-{stamp}.mcap"


class LogWriter:
    """Write one run to MCAP. Use as a context manager, or call close().

    `model`: give the compiled model where it is not the spec's bare arm (a task scene with a
    gripper and objects); it is attached as model.mjb.zst (the MJB, zstd-compressed) so that
    replay re-simulates that model (mjsoft.logs.reader.read_model).
    """

    def __init__(self, path: str | Path, *, spec: ArmSpec, mjcf: str, command: str,
                 config: dict[str, Any] | None = None, seed: int | None = None,
                 chunk_size: int = 1 << 20, compression: str = "none", flush_interval: float = 2.0,
                 model: mujoco.MjModel | None = None, fast: bool = True):
        if compression not in COMPRESSION:
            raise ValueError(f"compression: must be one of {', '.join(COMPRESSION)}, got {compression!r}")
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.partial_path = self.path.with_name(self.path.name + ".partial")
        self._file = open(self.partial_path, "wb")
        self._fd, self._written_back = self._file.fileno(), 0
        self._writer = Writer(self._file, chunk_size=chunk_size, compression=COMPRESSION[compression])
        self._writer.start(profile=PROFILE, library=f"mjsoft {mjsoft.__version__}")
        # mcap's add_message per message, or many records at once (mjsoft.logs.mcap_fast): the same bytes.
        self._append = records_appender(self._writer) if fast else None
        self._channels: dict[str, int] = {}
        self._schema_ids: dict[str, int] = {}  # one schema record per message type
        self._before_close: list = []
        # A chunk is written when full (chunk_size) or when this many wall-clock seconds have passed
        # since the last one, so a killed run loses at most a few seconds of its log.
        self.flush_interval = flush_interval
        self._last_flush = _clock()
        self._closed = False
        self.spec, self.spec_hash = spec, spec_hash(spec)
        now = _dt.datetime.now(_dt.timezone.utc)
        self._writer.add_metadata("mjsoft.versions", versions())
        self._writer.add_metadata("mjsoft.run", {
            "command": command,
            "arm": spec.name,
            "spec_hash": self.spec_hash,
            "seed": "" if seed is None else str(seed),
            "config": json.dumps(config or {}, sort_keys=True, default=str),
            "started_utc": now.isoformat(),
            "argv": json.dumps(sys.argv),
        })
        stamp = int(now.timestamp() * 1e9)
        self._writer.add_attachment(stamp, 0, "spec.toml", "application/toml", spec_to_toml(spec).encode())
        self._writer.add_attachment(stamp, 0, "model.xml", "application/xml", mjcf.encode())
        if model is not None:
            # A model that is more than the spec's arm (a task scene): its exact binary, which
            # re-simulation loads instead of rebuilding the arm (mjsoft.logs.reader.read_model).
            # zstd-compressed: mostly zeros and repeats, 1.3 MB of a reach scene's MJB is 62 kB.
            buffer = np.zeros(mujoco.mj_sizeModel(model), dtype=np.uint8)
            mujoco.mj_saveModel(model, None, buffer)
            self._writer.add_attachment(stamp, 0, "model.mjb.zst", "application/zstd",
                                        zstandard.ZstdCompressor(level=3).compress(buffer.tobytes()))

    def channel(self, topic: str, message_class) -> int:
        """Register a topic for a protobuf message class (once); returns its channel id."""
        if topic not in self._channels:
            name, data = _schema(message_class)
            schema_id = self._schema_ids.get(name)
            if schema_id is None:
                schema_id = self._schema_ids[name] = self._writer.register_schema(name, "protobuf", data)
            self._channels[topic] = self._writer.register_channel(
                topic=topic, message_encoding=MessageEncoding.Protobuf, schema_id=schema_id)
        return self._channels[topic]

    def write(self, topic: str, message, time: float) -> None:
        """Write a protobuf message at simulation time `time` (s)."""
        channel = self._channels.get(topic)
        if channel is None:
            channel = self.channel(topic, type(message))
        self._add(channel, message.SerializeToString(), time)

    def write_serialized(self, topic: str, data: bytes, time: float) -> None:
        """Write an already encoded message on a topic registered with channel()."""
        self._add(self._channels[topic], data, time)

    def write_many(self, topics: list[str], datas: list[bytes], times: list[float]) -> None:
        """Write already encoded messages: datas[k] on topics[k] at times[k] (s), in this order."""
        channels = self._channels
        ids = [channels[topic] for topic in topics]
        stamps = np.round(np.asarray(times, dtype=float) * 1e9).astype(np.int64)
        if self._append is not None:
            self._append(ids, stamps, *message_records(ids, stamps, datas))
        else:
            add = self._writer.add_message
            for channel, stamp, data in zip(ids, stamps.tolist(), datas):
                add(channel, stamp, data, stamp)
        self._maybe_flush()

    def write_records(self, channels: list[int], stamps: np.ndarray, records: bytes, sizes: np.ndarray) -> None:
        """Write Message records encoded back to back (see MESSAGE_HEADER): records[k] is
        sizes[k] bytes on channel id channels[k] (from channel()) at stamps[k] ns."""
        if self._append is not None:
            self._append(channels, stamps, records, sizes)
        else:
            view, add, start = memoryview(records), self._writer.add_message, 0
            for channel, stamp, size in zip(channels, np.asarray(stamps).tolist(), np.asarray(sizes).tolist()):
                add(channel, stamp, bytes(view[start + MESSAGE_HEADER.itemsize:start + size]), stamp)
                start += size
        self._maybe_flush()

    def _maybe_flush(self) -> None:
        if _clock() - self._last_flush > self.flush_interval:
            self.flush()
        if _START_WRITEBACK is not None:
            # close() fsyncs the file (a finished log survives a power cut); having the kernel
            # start writing each megabyte as it is written leaves that fsync less to wait for
            # (measured on a 4 MB log: 3.4 ms down to 1.5 ms, for ~0.6 ms of starts).
            written = os.lseek(self._fd, 0, os.SEEK_CUR)
            if written - self._written_back >= WRITEBACK_BYTES:
                _START_WRITEBACK(self._fd, self._written_back, written - self._written_back, _SYNC_FILE_RANGE_WRITE)
                self._written_back = written

    def _add(self, channel: int, data: bytes, time: float) -> None:
        stamp = int(round(time * 1e9))
        self._writer.add_message(channel_id=channel, log_time=stamp, data=data, publish_time=stamp)
        self._maybe_flush()

    def flush(self) -> None:
        """Write the chunk in progress to the file now (it stays unfinished, .partial, until close)."""
        self._writer.flush()
        self._file.flush()
        self._last_flush = _clock()

    def on_close(self, callback) -> None:
        """Call `callback()` before the file is finished (or abandoned): recorders flush their buffers."""
        self._before_close.append(callback)

    def _run_before_close(self) -> None:
        callbacks, self._before_close = self._before_close, []
        for callback in callbacks:
            callback()

    def add_metadata(self, name: str, data: dict[str, str]) -> None:
        self._writer.add_metadata(name, {k: str(v) for k, v in data.items()})

    def close(self, summary: dict[str, Any] | None = None) -> Path:
        """Finish the file and move it to its final name."""
        if self._closed:
            return self.path
        self._run_before_close()
        if summary:
            self.add_metadata("mjsoft.summary", {k: json.dumps(v, default=str) for k, v in summary.items()})
        self._writer.finish()
        self._file.flush()
        os.fsync(self._file.fileno())
        self._file.close()
        os.replace(self.partial_path, self.path)
        self._closed = True
        return self.path

    def abandon(self) -> None:
        """Stop writing after a failure: keep what was produced in the .partial file, unfinished.

        Buffered data (a recorder's last steps, the chunk in progress) is written first, so the
        file's readable prefix ends where the run did; the file has no summary and keeps its
        .partial name, so it is never taken for a finished log.
        """
        if self._closed:
            return
        self._closed = True
        try:
            self._run_before_close()
            self._writer.flush()
        except Exception:  # noqa: BLE001 - the failure that led here matters more than one in salvaging
            pass
        finally:
            self._file.close()

    def __enter__(self):
        return self

    def __exit__(self, exc_type, exc, tb):
        if exc_type is None:
            self.close()
        else:
            self.abandon()

"""The one MCAP writer. Every command that simulates logs through it.

A log holds: the arm spec (TOML) and MJCF as attachments; versions, seed and config as
metadata; one channel per stream, each with a protobuf schema. It is written to
``NAME.mcap.partial`` and renamed to ``NAME.mcap`` only when closed cleanly, so a finished log
is never confused with one whose writer was killed (whose readable prefix stays usable).
"""

from __future__ import annotations

import datetime as _dt
import json
import os
import platform
import sys
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
from mcap.well_known import MessageEncoding
from mcap.writer import CompressionType, Writer
from mcap_protobuf.schema import register_schema

import mjsoft
from mjsoft.spec import ArmSpec, spec_hash, spec_to_toml

LOG_FORMAT = 1  # bumped whenever a channel's meaning or schema changes incompatibly
PROFILE = "mjsoft"


def versions() -> dict[str, str]:
    return {
        "log_format": str(LOG_FORMAT),
        "mjsoft": mjsoft.__version__,
        "mujoco": mujoco.__version__,
        "numpy": np.__version__,
        "python": sys.version.split()[0],
        "platform": platform.platform(),
    }


def default_log_path(command: str, name: str, root: str | Path = "logs") -> Path:
    stamp = _dt.datetime.now(_dt.timezone.utc).strftime("%Y%m%dT%H%M%S_%fZ")
    safe = "".join(c if c.isalnum() or c in "-_." else "_" for c in name)
    return Path(root) / f"{command}-{safe}-{stamp}.mcap"


class LogWriter:
    """Write one run to MCAP. Use as a context manager, or call close()."""

    def __init__(self, path: str | Path, *, spec: ArmSpec, mjcf: str, command: str,
                 config: dict[str, Any] | None = None, seed: int | None = None,
                 chunk_size: int = 1 << 20):
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.partial_path = self.path.with_name(self.path.name + ".partial")
        self._file = open(self.partial_path, "wb")
        self._writer = Writer(self._file, chunk_size=chunk_size, compression=CompressionType.ZSTD)
        self._writer.start(profile=PROFILE, library=f"mjsoft {mjsoft.__version__}")
        self._channels: dict[str, int] = {}
        self._closed = False
        now = _dt.datetime.now(_dt.timezone.utc)
        self._writer.add_metadata("mjsoft.versions", versions())
        self._writer.add_metadata("mjsoft.run", {
            "command": command,
            "arm": spec.name,
            "spec_hash": spec_hash(spec),
            "seed": "" if seed is None else str(seed),
            "config": json.dumps(config or {}, sort_keys=True, default=str),
            "started_utc": now.isoformat(),
            "argv": json.dumps(sys.argv),
        })
        stamp = int(now.timestamp() * 1e9)
        self._writer.add_attachment(stamp, 0, "spec.toml", "application/toml", spec_to_toml(spec).encode())
        self._writer.add_attachment(stamp, 0, "model.xml", "application/xml", mjcf.encode())

    def channel(self, topic: str, message_class) -> int:
        """Register a topic for a protobuf message class (once); returns its channel id."""
        if topic not in self._channels:
            schema_id = register_schema(self._writer, message_class)
            self._channels[topic] = self._writer.register_channel(
                topic=topic, message_encoding=MessageEncoding.Protobuf, schema_id=schema_id)
        return self._channels[topic]

    def write(self, topic: str, message, time: float) -> None:
        """Write a protobuf message at simulation time `time` (s)."""
        channel = self._channels.get(topic)
        if channel is None:
            channel = self.channel(topic, type(message))
        stamp = int(round(time * 1e9))
        self._writer.add_message(channel_id=channel, log_time=stamp, data=message.SerializeToString(),
                                 publish_time=stamp)

    def add_metadata(self, name: str, data: dict[str, str]) -> None:
        self._writer.add_metadata(name, {k: str(v) for k, v in data.items()})

    def close(self, summary: dict[str, Any] | None = None) -> Path:
        """Finish the file and move it to its final name."""
        if self._closed:
            return self.path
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
        """Stop writing after a failure: keep the .partial file (its prefix is readable) and say so."""
        if not self._closed:
            self._file.close()
            self._closed = True

    def __enter__(self):
        return self

    def __exit__(self, exc_type, exc, tb):
        if exc_type is None:
            self.close()
        else:
            self.abandon()

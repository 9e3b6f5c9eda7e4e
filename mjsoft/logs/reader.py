"""The one MCAP reader: metadata, attachments and decoded messages of an mjsoft log."""

from __future__ import annotations

from pathlib import Path
from typing import Iterator

from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory


class LogError(ValueError):
    """A file that is not a readable mjsoft log; the message names the file."""


class LogReader:
    def __init__(self, path: str | Path):
        self.path = Path(path)
        if not self.path.exists():
            raise LogError(f"{self.path}: no such log")

    def _reader(self, handle):
        return make_reader(handle, decoder_factories=[DecoderFactory()])

    def metadata(self) -> dict[str, dict[str, str]]:
        with open(self.path, "rb") as f:
            return {m.name: dict(m.metadata) for m in self._reader(f).iter_metadata()}

    def attachment(self, name: str) -> bytes:
        with open(self.path, "rb") as f:
            for att in self._reader(f).iter_attachments():
                if att.name == name:
                    return bytes(att.data)
        raise LogError(f"{self.path}: no attachment {name!r}")

    def messages(self, topics: list[str] | None = None) -> Iterator[tuple[str, float, object]]:
        """(topic, time in s, decoded message) in log-time order."""
        with open(self.path, "rb") as f:
            for _, channel, message, decoded in self._reader(f).iter_decoded_messages(topics=topics):
                yield channel.topic, message.log_time * 1e-9, decoded

"""A display frame's messages, encoded as MCAP records for a whole batch of frames at once.

A frame is one message on each of several channels at one instant, each of a fixed shape
(mjsoft.logs.wire.Template). Encoded one message at a time, each message of a batch costs a few
numpy calls and a Python-level record write (~500 of each for 64 frames of eight); here the templates
are laid side by side, each behind its MCAP Message record header (mjsoft.logs.mcap_fast.
MESSAGE_HEADER), into one template of a whole frame's records, so a batch is filled with a few
numpy calls and handed to the writer as one buffer (LogWriter.write_records).

A frame's shape depends on its timestamp only through the length of the Timestamp varints, so
there is one frame template per (seconds, nanoseconds) varint length, made when first needed.
"""

from __future__ import annotations

import numpy as np

from mjsoft.logs.mcap_fast import MESSAGE_HEADER, MESSAGE_OPCODE
from mjsoft.logs.wire import Template, fill_varints, varint_lengths

_HEADER = MESSAGE_HEADER.itemsize
_TIMES_AT = MESSAGE_HEADER.fields["log_time"][1]  # log time then publish time: 16 bytes
assert MESSAGE_HEADER.fields["publish_time"][1] == _TIMES_AT + 8


class FrameRecords:
    """Message records of channels[k] built by templates[k], for frames of values.

    A frame's values are the templates' values side by side: columns [0, n_0) go to
    templates[0], the next n_1 to templates[1], and so on.
    """

    def __init__(self, channels: list[int], templates: list[Template]):
        if len(channels) != len(templates):
            raise ValueError("one template per channel")
        self.channels, self.templates = list(channels), list(templates)
        self.n_values = sum(t.n_values for t in templates)
        self._layouts: dict[tuple[int, int], tuple] = {}

    def _layout(self, key: tuple[int, int]):
        layout = self._layouts.get(key)
        if layout is None:
            layout = self._layouts[key] = self._make(key)
        return layout

    def _make(self, key: tuple[int, int]):
        pieces, index, byte_index, sec_index, nsec_index, time_index, starts = [], [], [], [], [], [], []
        at = first_value = 0
        for channel, template in zip(self.channels, self.templates):
            proto, values, bytes_at, seconds_at, nanos_at = template._shape(key if template.stamped else (1, 1))
            header = np.zeros(1, MESSAGE_HEADER)
            header["opcode"], header["length"], header["channel"] = MESSAGE_OPCODE, _HEADER - 9 + len(proto), channel
            starts.append(at)
            pieces += [np.frombuffer(header.tobytes(), dtype=np.uint8), proto]
            time_index.append(at + _TIMES_AT + np.arange(16))
            body = at + _HEADER
            index.append(values + first_value)
            byte_index.append(bytes_at + body)
            sec_index.append(seconds_at + body)
            nsec_index.append(nanos_at + body)
            at, first_value = body + len(proto), first_value + template.n_values
        join = np.concatenate
        # Each double is written through a float64 view of the block that starts at its offset
        # modulo 8 (one element each, not eight bytes): one group of slots per such offset.
        slots, columns = join(byte_index)[::8], join(index)
        doubles = [(r, (at - r) // 8, (slots[mine] - r) // 8, columns[mine])
                   for r in range(8) if len(mine := np.flatnonzero(slots % 8 == r))]
        return (join(pieces), doubles, join(sec_index), join(nsec_index), join(time_index), np.diff(starts + [at]))

    def encode(self, values: np.ndarray, stamps_ns: np.ndarray) -> tuple[list[int], np.ndarray, bytes, np.ndarray]:
        """(channels, stamps, records, sizes) for LogWriter.write_records: frame by frame, each
        frame's messages in the order of the channels. values: (frames, n_values); stamps in ns."""
        values = np.asarray(values, dtype="<f8")
        stamps = np.asarray(stamps_ns, dtype=np.int64)
        frames = len(stamps)
        if values.shape != (frames, self.n_values):
            raise ValueError(f"values: expected shape ({frames}, {self.n_values}), got {values.shape}")
        if np.any(stamps < 0):
            raise ValueError("timestamps before 0 s cannot be written as google.protobuf.Timestamp")
        seconds, nanos = stamps // 1_000_000_000, stamps % 1_000_000_000
        codes = varint_lengths(seconds) * 16 + varint_lengths(nanos)
        frame_rows: list = [None] * frames
        sizes = np.empty((frames, len(self.channels)), dtype=np.int64)
        stamp_bytes = stamps.astype("<u8").view(np.uint8).reshape(frames, 8)
        for code in np.unique(codes).tolist():
            key = (code // 16, code % 16)
            rows = np.flatnonzero(codes == code)
            proto, doubles, sec_index, nsec_index, time_index, record_sizes = self._layout(key)
            block = np.tile(proto, (len(rows), 1))
            mine = values[rows]
            for start, width, slots, columns in doubles:
                block[:, start:start + 8 * width].view("<f8")[:, slots] = mine[:, columns]
            block[:, time_index] = np.tile(stamp_bytes[rows], (1, len(time_index) // 8))
            fill_varints(block, sec_index, seconds[rows], key[0])
            fill_varints(block, nsec_index, nanos[rows], key[1])
            raw, size = block.tobytes(), block.shape[1]
            for k, row in enumerate(rows.tolist()):
                frame_rows[row] = raw[k * size:(k + 1) * size]
            sizes[rows] = record_sizes
        return (self.channels * frames, np.repeat(stamps, len(self.channels)), b"".join(frame_rows),
                sizes.reshape(-1))

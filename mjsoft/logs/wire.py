"""Protobuf wire format, written fast: what lets a log record every step for a few microseconds.

Building a protobuf message field by field from Python costs microseconds per field (a
FrameTransforms of 16 plates takes about 65 us), far more than the simulation step it records.
The messages mjsoft writes at a high rate have a fixed shape: the same fields, the same number of
repeated elements, the same strings, and only their numbers change. A `Template` encodes such a
message once with protobuf itself, walks the bytes to find where every double (and every
google.protobuf.Timestamp varint) sits, and from then on writes new numbers into a copy of
those bytes, one frame or a whole batch of frames at a time with numpy.

The output is ordinary protobuf that any decoder reads (tests decode it with protobuf and
compare); it differs from protobuf's own bytes only in writing zero-valued doubles explicitly
instead of leaving them out, which proto3 decoders accept.
"""

from __future__ import annotations

import struct
from typing import Callable

import numpy as np
from google.protobuf import descriptor as _descriptor

_FD = _descriptor.FieldDescriptor
TIMESTAMP = "google.protobuf.Timestamp"


def varint(value: int) -> bytes:
    """Unsigned LEB128, as protobuf encodes uint64 and non-negative int64."""
    out = bytearray()
    while True:
        byte = value & 0x7F
        value >>= 7
        if value:
            out.append(byte | 0x80)
        else:
            out.append(byte)
            return bytes(out)


def read_varint(data: bytes | memoryview, pos: int) -> tuple[int, int]:
    """(value, position after it); raises ValueError on a varint running off the end."""
    result = shift = 0
    while True:
        if pos >= len(data):
            raise ValueError("varint runs past the end of the message")
        byte = data[pos]
        pos += 1
        result |= (byte & 0x7F) << shift
        if not byte & 0x80:
            return result, pos
        shift += 7
        if shift > 63:
            raise ValueError("varint longer than 10 bytes")


def packed_doubles(field_number: int, values: np.ndarray) -> bytes:
    """A packed `repeated double` field (wire type 2): tag, byte length, little-endian doubles."""
    raw = np.ascontiguousarray(values, dtype="<f8").tobytes()
    return varint(field_number << 3 | 2) + varint(len(raw)) + raw


def packed_varints(field_number: int, values: np.ndarray) -> bytes:
    """A packed `repeated int64` field of values >= 0 (wire type 2): tag, byte length, varints."""
    values = np.asarray(values, dtype=np.int64)
    if values.size and (values.min() < 0):
        raise ValueError("packed_varints: values must be >= 0")
    if not values.size or values.max() < 128:  # one byte each: the common case (1 step a row)
        raw = values.astype(np.uint8).tobytes()
    else:
        raw = b"".join(varint(v) for v in values.tolist())
    return varint(field_number << 3 | 2) + varint(len(raw)) + raw


def double_field(field_number: int, value: float) -> bytes:
    return varint(field_number << 3 | 1) + struct.pack("<d", value)


def int_field(field_number: int, value: int) -> bytes:
    """An int64 field; negative values take 10 bytes, as protobuf writes them."""
    return varint(field_number << 3) + varint(value & 0xFFFFFFFFFFFFFFFF)


def string_field(field_number: int, value: str) -> bytes:
    raw = value.encode()
    return varint(field_number << 3 | 2) + varint(len(raw)) + raw


def split_stamp(nanoseconds: int) -> tuple[int, int]:
    return nanoseconds // 1_000_000_000, nanoseconds % 1_000_000_000


def _walk(data: bytes, descriptor, base: int, doubles: list[int], seconds: list[int], nanos: list[int]) -> None:
    """Record the offsets of every double, and of every Timestamp's varints, in a message."""
    pos, end = 0, len(data)
    while pos < end:
        tag, pos = read_varint(data, pos)
        number, wire = tag >> 3, tag & 7
        field = descriptor.fields_by_number.get(number)
        if wire == 0:
            start = pos
            _, pos = read_varint(data, pos)
            if descriptor.full_name == TIMESTAMP:
                (seconds if number == 1 else nanos).append((base + start, pos - start))
        elif wire == 1:
            if field is not None and field.type == _FD.TYPE_DOUBLE:
                doubles.append(base + pos)
            pos += 8
        elif wire == 2:
            length, pos = read_varint(data, pos)
            body = data[pos:pos + length]
            if field is not None and field.type == _FD.TYPE_MESSAGE:
                _walk(body, field.message_type, base + pos, doubles, seconds, nanos)
            elif field is not None and field.type == _FD.TYPE_DOUBLE:  # packed repeated double
                doubles.extend(base + pos + 8 * k for k in range(length // 8))
            pos += length
        elif wire == 5:
            pos += 4
        else:
            raise ValueError(f"unsupported wire type {wire} in {descriptor.full_name}")


def _stamp_marker(length: int) -> int:
    """The smallest value whose varint takes `length` bytes (0 bytes: the field is left out)."""
    return 0 if length == 0 else 1 << (7 * (length - 1))


_VARINT_LIMITS = np.array([1 << (7 * k) for k in range(10)], dtype=np.uint64)


def varint_lengths(values: np.ndarray) -> np.ndarray:
    """Bytes of each value's varint, 0 for 0 (proto3 leaves zero fields out)."""
    return np.searchsorted(_VARINT_LIMITS, np.asarray(values, dtype=np.uint64), side="right")


def fill_varints(block: np.ndarray, positions: np.ndarray, numbers: np.ndarray, length: int) -> None:
    """Write numbers[r] as a `length`-byte varint into row r of `block` (uint8), at each run of
    `length` positions in `positions` (a template's Timestamp seconds or nanos slots)."""
    if length and len(positions):
        digits = (numbers[:, None] >> (7 * np.arange(length))) & 0x7F
        digits[:, :-1] |= 0x80
        block[:, positions] = np.tile(digits.astype(np.uint8), (1, len(positions) // length))


class Template:
    """A message shape whose doubles (and timestamps) change from one instance to the next.

    `build(values, seconds, nanos)` must make the protobuf message from `n_values` doubles (in
    any order it likes: the template finds where each one lands) and one timestamp shared by
    every Timestamp field. Each value must be used exactly once; other doubles it sets (a colour,
    a scale) are constants of the shape. Strings and repeated counts must not depend on the values.
    """

    def __init__(self, build: Callable[[list[float], int, int], object], n_values: int):
        self.build, self.n_values = build, n_values
        self._shapes: dict[tuple[int, int], tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = {}
        self.descriptor = build([1.0] * n_values, 0, 0).DESCRIPTOR
        # Without Timestamp fields every instance has one shape, whatever its time.
        shape = self._shape((1, 1))
        self.stamped = bool(len(shape[3]) or len(shape[4]))

    def _shape(self, key: tuple[int, int]):
        shape = self._shapes.get(key)
        if shape is None:
            shape = self._shapes[key] = self._make(*key)
        return shape

    def _make(self, seconds_len: int, nanos_len: int):
        # Distinct, non-zero, exactly representable markers: value k sits where marker k is found.
        markers = [float(k + 1) * 1.0000000001 for k in range(self.n_values)]
        sec, nsec = _stamp_marker(seconds_len), _stamp_marker(nanos_len)
        proto = self.build(markers, sec, nsec).SerializeToString()
        doubles: list[int] = []
        seconds: list[tuple[int, int]] = []
        nanos: list[tuple[int, int]] = []
        _walk(proto, self.descriptor, 0, doubles, seconds, nanos)
        order = {v: k for k, v in enumerate(markers)}
        # Doubles that are not markers are constants of the shape (a colour, a scale) and stay as built.
        slots = [(o, order[v]) for o in doubles if (v := struct.unpack_from("<d", proto, o)[0]) in order]
        index = np.array([k for _, k in slots], dtype=np.intp)
        if sorted(index.tolist()) != list(range(self.n_values)):
            raise ValueError(f"{self.descriptor.full_name}: the builder must set each of its "
                             f"{self.n_values} values exactly once")
        byte_index = (np.array([o for o, _ in slots], dtype=np.intp)[:, None] + np.arange(8)).reshape(-1)
        if any(length != seconds_len for _, length in seconds) or any(length != nanos_len for _, length in nanos):
            raise ValueError(f"{self.descriptor.full_name}: timestamps must all be the one given")
        sec_index = np.array([o + k for o, n in seconds for k in range(n)], dtype=np.intp)
        nsec_index = np.array([o + k for o, n in nanos for k in range(n)], dtype=np.intp)
        return np.frombuffer(proto, dtype=np.uint8).copy(), index, byte_index, sec_index, nsec_index

    def encode(self, values, stamp_ns: int = 0) -> bytes:
        """One message: `values` as given to `build`, the timestamp in nanoseconds."""
        return self.encode_many(np.asarray(values, dtype=float)[None, :], np.array([stamp_ns]))[0]

    def encode_many(self, values: np.ndarray, stamps_ns: np.ndarray | None = None) -> list[bytes]:
        """Messages for rows of `values` (frames x n_values) and their timestamps (ns)."""
        values = np.asarray(values, dtype="<f8")
        frames = values.shape[0]
        stamps = np.zeros(frames, dtype=np.int64) if stamps_ns is None else np.asarray(stamps_ns, dtype=np.int64)
        if np.any(stamps < 0):
            raise ValueError("timestamps before 0 s cannot be written as google.protobuf.Timestamp")
        seconds = stamps // 1_000_000_000
        nanos = stamps % 1_000_000_000
        if self.stamped:
            codes = varint_lengths(seconds) * 16 + varint_lengths(nanos)
        else:
            codes = np.full(frames, 17)
        out: list[bytes] = [b""] * frames
        for code in sorted(set(codes.tolist())):
            key = (code // 16, code % 16)
            rows = np.flatnonzero(codes == code)
            proto, index, byte_index, sec_index, nsec_index = self._shape(key)
            block = np.tile(proto, (len(rows), 1))
            block[:, byte_index] = np.ascontiguousarray(values[rows][:, index]).view(np.uint8).reshape(len(rows), -1)
            fill_varints(block, sec_index, seconds[rows], key[0])
            fill_varints(block, nsec_index, nanos[rows], key[1])
            raw, size = block.tobytes(), block.shape[1]
            for k, row in enumerate(rows.tolist()):
                out[row] = raw[k * size:(k + 1) * size]
        return out

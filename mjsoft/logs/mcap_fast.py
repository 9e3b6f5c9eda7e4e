"""The one module that reaches into mcap: writing many records at once, and parsing chunks fast.

mcap's public API costs ~4-5 us of Python per message written (`Writer.add_message`: a record
object, a dozen small writes) and builds a record object per message read (`breakup_chunk`).
At the rates a simulation logs (a display frame is eight messages) that was the largest part
of logging. So the fast paths here:

- `records_appender(writer)`: adds Message records already encoded back to back (by
  `message_records`, or an encoder that writes them whole: mjsoft.logs.frames) to mcap's Writer,
  doing its bookkeeping (statistics, message indexes, chunk boundaries) for the whole batch, with
  one write per chunk into the writer's own chunk builder: the writer's name-mangled privates
  (`_Writer__chunk_builder`, `_Writer__statistics`, ...). When they are not as expected (another
  mcap version) it returns None and LogWriter uses add_message; pyproject pins mcap < 2.
- `PackedMessageIndex`: a chunk's message index written in one pack (mcap: two calls an entry).
- `chunk_records(chunk)`: a chunk's records with the message bodies as bytes, decompressed with
  lz4 / zstandard (declared dependencies) and CRC-checked; `public_chunk_records` is the same
  through mcap's `breakup_chunk`.

Both paths stay selectable (LogWriter(fast=False), LogReader(fast=False)): benchmarks/bench_logs.py
measures them side by side (docs/logs.md, "Public or private mcap"), and tests/test_logs.py
checks that they give byte-identical files and the same records.
"""

from __future__ import annotations

import io
import struct
import zlib
from collections import Counter

import lz4.frame
import numpy as np
import zstandard
from mcap.data_stream import ReadDataStream
from mcap.opcode import Opcode
from mcap.records import Channel, Chunk, Message, MessageIndex, Schema
from mcap.stream_reader import breakup_chunk
from mcap.writer import Writer

# An MCAP Message record's header, packed: opcode, record length, channel id, sequence, log time,
# publish time (31 bytes). Encoders that write whole records (mjsoft.logs.frames) fill it in too.
MESSAGE_HEADER = np.dtype([("opcode", "u1"), ("length", "<u8"), ("channel", "<u2"), ("sequence", "<u4"),
                           ("log_time", "<u8"), ("publish_time", "<u8")])
MESSAGE_OPCODE = 0x05


def message_records(channels: list[int], stamps: list[int], datas: list[bytes]) -> tuple[bytes, np.ndarray]:
    """MCAP Message records for messages, back to back, and each record's size in bytes."""
    n, size = len(datas), MESSAGE_HEADER.itemsize
    lengths = np.fromiter(map(len, datas), dtype=np.int64, count=n)
    headers = np.zeros(n, MESSAGE_HEADER)
    headers["opcode"] = MESSAGE_OPCODE
    headers["length"] = lengths + (size - 9)
    headers["channel"] = channels
    headers["log_time"] = headers["publish_time"] = stamps
    raw = headers.tobytes()
    parts = [b""] * (2 * n)
    parts[0::2] = [raw[k:k + size] for k in range(0, size * n, size)]
    parts[1::2] = datas
    return b"".join(parts), lengths + size


class PackedMessageIndex(MessageIndex):
    """mcap's MessageIndex record, its (time, offset) entries written in one pack.

    mcap writes each entry with two Python calls (~2 us an entry, paid when a chunk is
    finished: 16 us a display frame); the bytes are the same.
    """

    def write(self, stream) -> None:
        stream.start_record(Opcode.MESSAGE_INDEX)
        stream.write2(self.channel_id)
        entries = np.array(self.records, dtype="<u8").tobytes()
        stream.write4(len(entries))
        stream.write(entries)
        stream.finish_record()


def records_appender(writer: Writer):
    """A function adding many Message records to `writer` at once, exactly as add_message would.

    mcap's add_message costs ~4-5 us of Python per message (a record object, a dozen small
    writes and seeks); the display channels write eight messages per frame, so that cost was
    the largest part of logging. This takes records already encoded back to back (from
    message_records, or an encoder that writes them whole) and does the writer's bookkeeping
    (statistics, message indexes, chunk boundaries) for the whole batch, with one write per
    chunk into the writer's own chunk builder.
    Those are mcap's private parts: when they are not as expected (another mcap version) this
    returns None and add_message is used. tests/test_logs.py checks the files come out
    byte for byte identical either way.
    """
    try:
        stats = writer._Writer__statistics
        builder = writer._Writer__chunk_builder
        finalize = writer._Writer__finalize_chunk
        chunk_size = writer._Writer__chunk_size
        if builder is None or not isinstance(builder.message_indices, dict) or builder.num_messages is None:
            return None
        builder.record_writer._buffer.tell()
    except (AttributeError, ImportError, TypeError):
        return None
    counts = stats.channel_message_counts

    def append(channels: list[int], stamps: np.ndarray, records: bytes, sizes: np.ndarray) -> None:
        """records: Message records back to back, of channels[k] at stamps[k] (ns), sizes[k] bytes."""
        n = len(channels)
        if not n:
            return
        times = np.asarray(stamps, dtype=np.int64)
        ids_all = np.asarray(channels)
        first, last = int(times.min()), int(times.max())
        stats.message_start_time = first if stats.message_count == 0 else min(stats.message_start_time, first)
        stats.message_end_time = max(stats.message_end_time, last)
        stats.message_count += n
        for channel, count in Counter(channels).items():
            counts[channel] += count
        bounds = np.concatenate([[0], np.cumsum(sizes)])
        view = memoryview(records)
        start = 0
        while start < n:
            # add_message finishes a chunk after the message that takes it past chunk_size.
            buffer = builder.record_writer._buffer
            ends = buffer.tell() + bounds[start + 1:] - bounds[start]
            over = np.flatnonzero(ends > chunk_size)
            stop = start + (int(over[0]) + 1 if len(over) else n - start)
            offsets = ends[:stop - start] - sizes[start:stop]
            span, ids = times[start:stop], ids_all[start:stop]
            low, high = int(span.min()), int(span.max())
            builder.message_start_time = low if builder.num_messages == 0 else min(builder.message_start_time, low)
            builder.message_end_time = max(builder.message_end_time, high)
            builder.num_messages += stop - start
            indices = builder.message_indices
            for channel in dict.fromkeys(channels[start:stop]):
                index = indices.get(channel)
                if not index:
                    index = indices[channel] = PackedMessageIndex(channel_id=channel, records=[])
                mine = np.flatnonzero(ids == channel)
                index.records.extend(zip(span[mine].tolist(), offsets[mine].tolist()))
            buffer.write(view[bounds[start]:bounds[stop]])
            if len(over):
                finalize()
            start = stop

    return append


_RECORD = struct.Struct("<BQ")  # opcode, length
_MESSAGE = struct.Struct("<HIQQ")  # channel id, sequence, log time, publish time
_OPCODE_SCHEMA, _OPCODE_CHANNEL, _OPCODE_MESSAGE = 0x03, 0x04, 0x05
_MAX_CHUNK = 1 << 30  # a larger uncompressed size than any writer here makes: damage


def chunk_records(chunk: Chunk) -> list:
    """The records of a chunk: messages as (log_time, channel_id, data) tuples, schemas and channels
    as mcap records. The chunk's CRC is checked. (mcap's own breakup_chunk builds a record object
    per message; this is the same parse, several times faster, for the reading hot path.)"""
    if chunk.uncompressed_size > _MAX_CHUNK:
        raise ValueError(f"chunk claims {chunk.uncompressed_size} bytes uncompressed")
    if chunk.compression == "lz4":
        data = lz4.frame.decompress(chunk.data)
    elif chunk.compression == "zstd":
        data = zstandard.decompress(chunk.data, chunk.uncompressed_size)
    elif chunk.compression == "":
        data = chunk.data
    else:
        raise ValueError(f"unknown chunk compression {chunk.compression!r}")
    if len(data) != chunk.uncompressed_size:
        raise ValueError(f"chunk holds {len(data)} bytes, its header says {chunk.uncompressed_size}")
    if chunk.uncompressed_crc and zlib.crc32(data) != chunk.uncompressed_crc:
        raise ValueError("chunk checksum (CRC) does not match")
    out, pos, end = [], 0, len(data)
    record, message = _RECORD.unpack_from, _MESSAGE.unpack_from
    while pos < end:
        opcode, length = record(data, pos)
        body, pos = pos + 9, pos + 9 + length
        if pos > end:
            raise ValueError("a record runs past the end of its chunk")
        if opcode == _OPCODE_MESSAGE:
            channel, _, log_time, _ = message(data, body)
            out.append((log_time, channel, data[body + 22:pos]))
        elif opcode in (_OPCODE_SCHEMA, _OPCODE_CHANNEL):
            stream = ReadDataStream(io.BytesIO(data[body:pos]))
            out.append(Schema.read(stream) if opcode == _OPCODE_SCHEMA else Channel.read(stream))
    return out


def public_chunk_records(chunk: Chunk) -> list:
    """What chunk_records gives, through mcap's public breakup_chunk (a record object per message)."""
    out = []
    for record in breakup_chunk(chunk, validate_crc=True):
        if isinstance(record, Message):
            out.append((record.log_time, record.channel_id, record.data))
        elif isinstance(record, (Schema, Channel)):
            out.append(record)
    return out

"""The MCAP record layer of the reader: opcodes, field decoding, chunk decompression and CRC.

Small and tolerant on purpose: each function checks every length against the bytes it was
given and raises :class:`RecordError` (with the reason) instead of reading past a record, so
:mod:`rotor_twin.bag.storage_mcap` can stop cleanly at damage and say where. The layout is the
MCAP specification's (https://mcap.dev/spec); only what a rosbag2 reader needs is decoded.
"""
from __future__ import annotations

import struct
import zlib
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import lz4.frame

from rotor_twin.bag.errors import UnsupportedBagError

try:
    from backports import zstd
except ImportError:  # pragma: no cover - Python >= 3.14
    from compression import zstd  # type: ignore[no-redef]  # the same module in the stdlib

MCAP_MAGIC = b"\x89MCAP0\r\n"
ZSTD_MAGIC = b"\x28\xb5\x2f\xfd"
FOOTER_LEN = 1 + 8 + 20 + 8  # opcode, length, footer body, magic

OP_HEADER, OP_FOOTER, OP_SCHEMA, OP_CHANNEL = 0x01, 0x02, 0x03, 0x04
OP_MESSAGE, OP_CHUNK = 0x05, 0x06
OP_MESSAGE_INDEX, OP_CHUNK_INDEX, OP_ATTACHMENT, OP_ATTACHMENT_INDEX = 0x07, 0x08, 0x09, 0x0A
OP_STATISTICS, OP_METADATA, OP_METADATA_INDEX, OP_SUMMARY_OFFSET, OP_DATA_END = (
    0x0B, 0x0C, 0x0D, 0x0E, 0x0F)
OPNAMES = {OP_HEADER: "header", OP_FOOTER: "footer", OP_SCHEMA: "schema", OP_CHANNEL: "channel",
           OP_MESSAGE: "message", OP_CHUNK: "chunk", OP_MESSAGE_INDEX: "message index",
           OP_CHUNK_INDEX: "chunk index", OP_ATTACHMENT: "attachment",
           OP_ATTACHMENT_INDEX: "attachment index", OP_STATISTICS: "statistics",
           OP_METADATA: "metadata", OP_METADATA_INDEX: "metadata index",
           OP_SUMMARY_OFFSET: "summary offset", OP_DATA_END: "data end"}
SUMMARY_OPS = {OP_CHUNK_INDEX, OP_ATTACHMENT_INDEX, OP_STATISTICS, OP_METADATA_INDEX,
               OP_SUMMARY_OFFSET, OP_FOOTER}

u16 = struct.Struct("<H").unpack_from
u32 = struct.Struct("<I").unpack_from
u64 = struct.Struct("<Q").unpack_from
msg_head = struct.Struct("<HIQQ").unpack_from  # channel, sequence, log time, publish time
chunk_head = struct.Struct("<QQQI").unpack_from  # start, end, uncompressed size, crc


class RecordError(Exception):
    """A record does not parse (internal to the reader; becomes a report entry or a BagError)."""



def read_string(b: bytes | memoryview, o: int) -> tuple[str, int]:
    """The UTF-8 string (u32 length prefix) at ``o`` and the offset after it."""
    if o + 4 > len(b):
        raise RecordError("string length beyond the record")
    (n,) = u32(b, o)
    o += 4
    if o + n > len(b):
        raise RecordError("string beyond the record")
    try:
        return bytes(b[o:o + n]).decode("utf-8"), o + n
    except UnicodeDecodeError:
        raise RecordError("string is not UTF-8") from None


def read_bytes(b: bytes | memoryview, o: int) -> tuple[bytes, int]:
    """The byte array (u32 length prefix) at ``o`` and the offset after it."""
    if o + 4 > len(b):
        raise RecordError("byte-array length beyond the record")
    (n,) = u32(b, o)
    o += 4
    if o + n > len(b):
        raise RecordError("byte array beyond the record")
    return bytes(b[o:o + n]), o + n


def read_strmap(b: bytes | memoryview, o: int) -> tuple[dict[str, str], int]:
    """The string-to-string map (u32 byte length prefix) at ``o`` and the offset after it."""
    if o + 4 > len(b):
        raise RecordError("map length beyond the record")
    (n,) = u32(b, o)
    o += 4
    end = o + n
    if end > len(b):
        raise RecordError("map beyond the record")
    out: dict[str, str] = {}
    while o < end:
        k, o = read_string(b, o)
        v, o = read_string(b, o)
        out[k] = v
    if o != end:
        raise RecordError("map length mismatch")
    return out, o


@dataclass(frozen=True)
class Schema:
    """A Schema record (op=0x03): id, type name, encoding, definition."""

    id: int
    name: str
    encoding: str
    data: bytes


@dataclass(frozen=True)
class Channel:
    """A Channel record (op=0x04): id, schema id, topic, message encoding, metadata."""

    id: int
    schema_id: int
    topic: str
    message_encoding: str
    metadata: dict[str, str]


def parse_schema(rec: bytes) -> Schema:
    """Decode a Schema record body."""
    if len(rec) < 2:
        raise RecordError("schema record too short")
    (sid,) = u16(rec, 0)
    name, o = read_string(rec, 2)
    enc, o = read_string(rec, o)
    data, o = read_bytes(rec, o)
    return Schema(sid, name, enc, data)


def parse_channel(rec: bytes) -> Channel:
    """Decode a Channel record body."""
    if len(rec) < 4:
        raise RecordError("channel record too short")
    cid, sid = u16(rec, 0)[0], u16(rec, 2)[0]
    topic, o = read_string(rec, 4)
    enc, o = read_string(rec, o)
    meta, o = read_strmap(rec, o)
    return Channel(cid, sid, topic, enc, meta)


@dataclass
class Chunk:
    """Where a chunk is and what it holds (from a chunk index or from the scan)."""

    offset: int
    length: int  # whole record, opcode and length prefix included
    start_ns: int
    end_ns: int
    counts: dict[int, int]
    compression: str
    index_offsets: dict[int, int] = field(default_factory=dict)


def decompress(compression: str, data: bytes, size: int) -> bytes:
    """``data`` decompressed as a chunk's ``compression`` says (``size``: the expected size)."""
    if compression == "":
        return data
    if compression == "lz4":
        return lz4.frame.decompress(data)
    if compression == "zstd":
        return zstd.decompress(data)
    raise UnsupportedBagError(f"chunk compression {compression!r} is not supported "
                              "(supported: none, lz4, zstd)")


def decompress_file(src: Path, dst: Path) -> None:
    """Decompress a zstd-compressed storage file (rosbag2 ``compression_mode: file``) to ``dst``.

    What was decompressed before an error stays in ``dst`` (a truncated file is salvaged).
    """
    with zstd.open(src, "rb") as f, open(dst, "wb") as out:
        while block := f.read(1 << 20):
            out.write(block)


def chunk_records(rec: bytes) -> tuple[int, int, bytes]:
    """(start, end, decompressed records) of a chunk record body, CRC checked.

    Raises ``RecordError`` with the reason when the chunk is corrupt.
    """
    if len(rec) < 28 + 4 + 8:
        raise RecordError("chunk record too short")
    start, end, usize, crc = chunk_head(rec, 0)
    compression, o = read_string(rec, 28)
    if o + 8 > len(rec):
        raise RecordError("chunk record too short")
    (csize,) = u64(rec, o)
    o += 8
    if o + csize != len(rec):
        raise RecordError(f"chunk data length {csize} does not match its record")
    if usize > 1 << 34:
        raise RecordError(f"implausible uncompressed size {usize}")
    try:
        data = decompress(compression, rec[o:o + csize], usize)
    except UnsupportedBagError:
        raise
    except Exception as e:
        raise RecordError(f"{compression} decompression failed ({type(e).__name__})") from None
    if len(data) != usize:
        raise RecordError(f"decompressed to {len(data)} bytes instead of {usize}")
    if crc and zlib.crc32(data) != crc:
        raise RecordError("CRC mismatch")
    return start, end, data


def iter_records(data: bytes) -> Iterator[tuple[int, int, int]]:
    """(opcode, body start, body end) of the records packed in ``data`` (a chunk's content)."""
    o, n = 0, len(data)
    while o < n:
        if o + 9 > n:
            raise RecordError("record header cut at the end of the chunk")
        op = data[o]
        (length,) = u64(data, o + 1)
        s = o + 9
        e = s + length
        if e > n:
            what = OPNAMES.get(op, f"opcode 0x{op:02x}")
            raise RecordError(f"{what} record overruns the chunk")
        yield op, s, e
        o = e


__all__ = [
    "FOOTER_LEN", "MCAP_MAGIC", "OPNAMES", "OP_CHANNEL", "OP_CHUNK", "OP_CHUNK_INDEX",
    "OP_DATA_END", "OP_FOOTER", "OP_HEADER", "OP_MESSAGE", "OP_MESSAGE_INDEX", "OP_METADATA",
    "OP_SCHEMA", "OP_STATISTICS", "SUMMARY_OPS", "ZSTD_MAGIC", "Channel", "Chunk",
    "RecordError", "Schema", "chunk_head", "chunk_records", "decompress", "decompress_file",
    "iter_records",
    "msg_head", "parse_channel", "parse_schema", "read_bytes", "read_string", "read_strmap",
    "u16", "u32", "u64",
]

"""The MCAP storage of a bag: each file's index (read, or rebuilt by scanning) and its messages.

An indexed file (footer, summary with statistics and chunk indexes) is read through its chunk
indexes; a chunk that fails its CRC or does not decompress is skipped (or, with
``on_corrupt_chunk="stop"``, ends the read), and the report says which and how many messages
it held. A file without a usable summary (a recorder that was killed, a writer that does not
index) is scanned record by record when it is opened: every whole chunk is kept, and the scan
stops at the first truncated or unintelligible record (the report gives its byte offset).
The record layer is :mod:`rotor_twin.bag.mcap_parse`.
"""
from __future__ import annotations

import struct
import zlib
from collections.abc import Iterator
from heapq import merge
from pathlib import Path
from typing import Any

from rotor_twin.bag.errors import EmptyBagError, NotABagError, UnsupportedBagError
from rotor_twin.bag.interfaces import ReadReport
from rotor_twin.bag.mcap_parse import (
    FOOTER_LEN,
    MCAP_MAGIC,
    OP_CHANNEL,
    OP_CHUNK,
    OP_CHUNK_INDEX,
    OP_DATA_END,
    OP_FOOTER,
    OP_HEADER,
    OP_MESSAGE,
    OP_MESSAGE_INDEX,
    OP_METADATA,
    OP_SCHEMA,
    OP_STATISTICS,
    OPNAMES,
    SUMMARY_OPS,
    Channel,
    Chunk,
    RecordError,
    Schema,
    chunk_records,
    decompress,
    iter_records,
    msg_head,
    parse_channel,
    parse_schema,
    read_string,
    read_strmap,
    u32,
    u64,
)

#: what a read does at a corrupt chunk: read on after it, or end there
ON_CORRUPT = ("skip", "stop")


class McapFile:
    """One MCAP file: its index (read or rebuilt by scanning) and its messages."""

    def __init__(self, path: Path, on_corrupt_chunk: str = "skip") -> None:
        self.path = path
        self.name = path.name
        self.on_corrupt_chunk = on_corrupt_chunk
        self.schemas: dict[int, Schema] = {}
        self.channels: dict[int, Channel] = {}
        self.chunks: list[Chunk] = []
        self.loose: list[tuple[int, int]] = []  # byte ranges of messages outside chunks
        self.counts: dict[int, int] = {}
        self.start_ns: int | None = None
        self.end_ns: int | None = None
        self.indexed = False
        self.complete = True
        self.issues: list[tuple[str, bool, int | None]] = []  # (text, loses data, offset)
        self.rosbag2_metadata: str | None = None
        self.orphans = 0
        self._skipped: list[tuple[int, str, list[int]]] = []
        self.read_damaged = False  # a chunk failed while reading (indexed files)
        try:
            self.size = path.stat().st_size
            self.f = open(path, "rb")
        except OSError as e:
            raise NotABagError(f"{path}: cannot open: {e.strerror}") from None
        try:
            self._open()
        except BaseException:
            self.f.close()
            raise
        orphan = [cid for cid in self.counts if cid not in self.channels]
        self.orphans = sum(self.counts.pop(cid) for cid in orphan)
        if self.orphans:
            self._issue(f"{self.orphans} messages of {self.name} belong to channels whose "
                        "definition was lost", loses_data=True)

    def close(self) -> None:
        self.f.close()

    def _read(self, pos: int, n: int) -> bytes:
        self.f.seek(pos)
        return self.f.read(n)

    def _issue(self, text: str, loses_data: bool, offset: int | None = None) -> None:
        self.issues.append((text, loses_data, offset))
        if loses_data:
            self.complete = False

    # -- opening ---------------------------------------------------------------------------

    def _open(self) -> None:
        if self.size == 0:
            raise EmptyBagError(f"{self.path}: the file is empty (0 bytes): no messages")
        head = self._read(0, 8)
        if head != MCAP_MAGIC[:len(head)] or (len(head) < 8 and self.size >= 8):
            raise NotABagError(f"{self.path}: not an MCAP file (bad magic bytes)")
        if self.size < 8 + 9:
            raise EmptyBagError(f"{self.path}: truncated inside the MCAP header "
                                f"({self.size} bytes): no messages")
        op = self._read(8, 1)[0]
        (hlen,) = u64(self._read(9, 8))
        if op != OP_HEADER or 17 + hlen > self.size:
            if op == OP_HEADER:
                raise EmptyBagError(f"{self.path}: truncated inside the MCAP header: no messages")
            raise NotABagError(f"{self.path}: not an MCAP file (no header record)")
        try:
            profile, _ = read_string(self._read(17, hlen), 0)
        except RecordError:
            raise NotABagError(f"{self.path}: not an MCAP file (unreadable header)") from None
        if profile not in ("ros2", ""):
            raise UnsupportedBagError(f"{self.path}: MCAP profile {profile!r} is not ROS 2 "
                                      "(rosbag2 bags use profile 'ros2')")
        self.data_start = 17 + hlen
        footer = self._footer()
        if footer is not None and footer[0]:
            why = self._read_summary(footer[0], footer[1], footer[2])
            if why is None:
                self.indexed = True
                return
            self._issue(f"{self.name}: summary section unusable ({why}): messages found by "
                        "scanning the file", loses_data=False)
        self._scan(footer)

    def _footer(self) -> tuple[int, int, int] | None:
        if self.size < self.data_start + FOOTER_LEN:
            return None
        tail = self._read(self.size - FOOTER_LEN, FOOTER_LEN)
        if tail[-8:] != MCAP_MAGIC or tail[0] != OP_FOOTER or u64(tail, 1)[0] != 20:
            return None
        start, off = u64(tail, 9)[0], u64(tail, 17)[0]
        (crc,) = u32(tail, 25)
        return start, off, crc

    def _read_summary(self, start: int, offset_start: int, crc: int) -> str | None:
        """Read the summary section; None if it is usable, else why not."""
        end = self.size - FOOTER_LEN
        if not self.data_start <= start <= end:
            return "summary offset outside the file"
        data = self._read(start, end - start)
        if crc:
            tail = struct.pack("<BQQQ", OP_FOOTER, 20, start, offset_start)
            if zlib.crc32(tail, zlib.crc32(data)) != crc:
                return "summary CRC mismatch"
        stats: tuple[int, int, int, dict[int, int]] | None = None
        chunks: list[Chunk] = []
        try:
            for op, s, e in iter_records(data):
                rec = data[s:e]
                if op == OP_SCHEMA:
                    sc = parse_schema(rec)
                    self.schemas[sc.id] = sc
                elif op == OP_CHANNEL:
                    ch = parse_channel(rec)
                    self.channels[ch.id] = ch
                elif op == OP_STATISTICS:
                    if len(rec) < 46:
                        raise RecordError("statistics record too short")
                    (count,) = u64(rec, 0)
                    t0, t1 = u64(rec, 26)[0], u64(rec, 34)[0]
                    (n,) = u32(rec, 42)
                    if 46 + n > len(rec) or n % 10:
                        raise RecordError("statistics record too short")
                    per = dict(struct.unpack_from("<HQ", rec, 46 + 10 * i) for i in range(n // 10))
                    stats = (count, t0, t1, per)
                elif op == OP_CHUNK_INDEX:
                    chunks.append(self._parse_chunk_index(rec))
        except RecordError as e:
            return str(e)
        if stats is None:
            return "no statistics record"
        count, t0, t1, per = stats
        if count and not chunks:
            return "no chunk index"
        if count and not per:  # a writer that leaves the per-channel counts out
            for c in chunks:
                for cid, n in self._index_counts(c).items():
                    per[cid] = per.get(cid, 0) + n
        if sum(per.values()) != count:
            return "statistics do not add up"
        for c in chunks:
            if not (self.data_start <= c.offset and c.offset + c.length <= start):
                return f"chunk index points outside the data section (byte {c.offset})"
            if c.compression not in ("", "lz4", "zstd"):
                raise UnsupportedBagError(f"{self.path}: chunk compression {c.compression!r} "
                                          "is not supported (supported: none, lz4, zstd)")
        self.chunks = sorted(chunks, key=lambda c: (c.start_ns, c.offset))
        self.counts = {k: v for k, v in per.items() if v}
        if count:
            self.start_ns, self.end_ns = t0, t1
        return None

    @staticmethod
    def _parse_chunk_index(rec: bytes) -> Chunk:
        if len(rec) < 32 + 4:
            raise RecordError("chunk index record too short")
        t0, t1, off, length = struct.unpack_from("<QQQQ", rec, 0)
        (n,) = u32(rec, 32)
        o = 36
        if o + n > len(rec) or n % 10:
            raise RecordError("chunk index record too short")
        offsets = dict(struct.unpack_from("<HQ", rec, o + 10 * i) for i in range(n // 10))
        o += n + 8
        comp, o = read_string(rec, o)
        return Chunk(off, length, t0, t1, {}, comp, offsets)

    def _index_counts(self, c: Chunk) -> dict[int, int]:
        out: dict[int, int] = {}
        for cid, off in c.index_offsets.items():
            head = self._read(off, 15)
            if len(head) == 15 and head[0] == OP_MESSAGE_INDEX:
                out[cid] = u32(head, 11)[0] // 16
        return out

    # -- scanning (no usable summary) ------------------------------------------------------

    def _scan(self, footer: tuple[int, int, int] | None) -> None:
        pos, size = self.data_start, self.size
        found: list[tuple[int, str, bool, int | None]] = []  # (position, text, loses, stop at)

        def stop(text: str) -> None:  # damage that ends the scan at ``pos``
            found.append((pos, text, True, pos))

        last_chunk_lost: list[int] | None = None  # lost-message counter of a skipped chunk
        loose_from: int | None = None
        reached_end = False
        while True:
            if pos >= size:
                break
            if size - pos < 9:
                stop(f"{self.name} is truncated at byte offset {pos} (a record header "
                     "is cut off)")
                break
            head = self._read(pos, 9)
            op = head[0]
            (length,) = u64(head, 1)
            end = pos + 9 + length
            name = OPNAMES.get(op, f"record 0x{op:02x}")
            if op == OP_MESSAGE:
                if end > size:
                    stop(f"{self.name} is truncated at byte offset {pos} (a message "
                         f"record needs {end - size} bytes more)")
                    break
                if loose_from is None:
                    loose_from = pos
                rec = self._read(pos + 9, min(length, 22))
                if len(rec) < 22:
                    stop(f"corrupt message record at byte offset {pos} of {self.name}: "
                         "reading stopped there")
                    break
                cid, _, t, _ = msg_head(rec, 0)
                self._count(cid, t)
                pos = end
                continue
            if loose_from is not None:
                self.loose.append((loose_from, pos))
                loose_from = None
            if op in SUMMARY_OPS or op == OP_DATA_END:
                reached_end = True
                break
            if op == OP_HEADER or (op not in OPNAMES and op < 0x80):
                stop(f"corrupt data at byte offset {pos} of {self.name} (unexpected "
                     f"{name}): reading stopped there")
                break
            if end > size:
                stop(f"{self.name} is truncated at byte offset {pos} (the {name} record "
                     f"there needs {end - size} bytes more)")
                break
            if length > 1 << 34:
                stop(f"corrupt {name} record at byte offset {pos} of {self.name} "
                     "(implausible length): reading stopped there")
                break
            if op == OP_CHUNK:
                last_chunk_lost = None
                rec = self._read(pos + 9, length)
                try:
                    chunk = self._scan_chunk(pos, 9 + length, rec)
                except RecordError as e:
                    lost = [0]
                    last_chunk_lost = lost
                    if self.on_corrupt_chunk == "stop":
                        stop(f"corrupt chunk at byte offset {pos} of {self.name} ({e}): "
                             "reading stopped there")
                        break
                    self._skipped.append((pos, str(e), lost))
                else:
                    self.chunks.append(chunk)
            elif op == OP_MESSAGE_INDEX:
                if last_chunk_lost is not None and length >= 6:
                    last_chunk_lost[0] += u32(self._read(pos + 9 + 2, 4))[0] // 16
            elif op in (OP_SCHEMA, OP_CHANNEL, OP_METADATA):
                rec = self._read(pos + 9, length)
                try:
                    self._scan_definition(op, rec)
                except RecordError as e:
                    stop(f"corrupt {name} record at byte offset {pos} of {self.name} "
                         f"({e}): reading stopped there")
                    break
            pos = end
        if loose_from is not None:
            self.loose.append((loose_from, pos))
        for off, why, lost in self._skipped:  # a skip: reading went on, no stop offset
            n = f"its {lost[0]} messages are lost" if lost[0] else "its messages are lost"
            found.append((off, f"corrupt chunk at byte offset {off} of {self.name} ({why}): "
                          f"skipped, {n}", True, None))
        stopped = any(at is not None for _, _, _, at in found)
        if not stopped and not reached_end:
            stop(f"{self.name} ends at byte {pos} without a footer (the writer did not "
                 "finish): reading stopped there")
        elif not stopped and footer is None:
            found.append((pos, f"{self.name}: the index after the data section is cut off "
                          "(every message is present)", False, None))
        elif not stopped and footer is not None and footer[0] == 0:
            # rosbag2 (and BagWriter) always close an MCAP with a summary section; a file
            # without one was not closed, even when a provisional footer makes it valid
            found.append((pos, f"{self.name} was not closed by its writer (no summary "
                          "section): messages after its last flush are missing", True, None))
        for _, text, loses, at in sorted(found, key=lambda x: x[0]):
            self._issue(text, loses, at)
        self.chunks.sort(key=lambda c: (c.start_ns, c.offset))

    def _count(self, cid: int, t: int) -> None:
        self.counts[cid] = self.counts.get(cid, 0) + 1
        self.start_ns = t if self.start_ns is None else min(self.start_ns, t)
        self.end_ns = t if self.end_ns is None else max(self.end_ns, t)

    def _scan_chunk(self, pos: int, length: int, rec: bytes) -> Chunk:
        start, end, data = chunk_records(rec)
        counts: dict[int, int] = {}
        defs: list[tuple[int, bytes]] = []
        times: list[tuple[int, int]] = []
        for op, s, e in iter_records(data):
            if op == OP_MESSAGE:
                if e - s < 22:
                    raise RecordError("message record too short")
                cid, _, t, _ = msg_head(data, s)
                counts[cid] = counts.get(cid, 0) + 1
                times.append((cid, t))
            elif op in (OP_SCHEMA, OP_CHANNEL):
                defs.append((op, data[s:e]))
        for op, body in defs:  # only once the whole chunk is known to be good
            self._scan_definition(op, body)
        for cid, t in times:
            self._count(cid, t)
        comp, _ = read_string(rec, 28)
        if times:
            start, end = min(t for _, t in times), max(t for _, t in times)
        return Chunk(pos, length, start, end, counts, comp)

    def _scan_definition(self, op: int, rec: bytes) -> None:
        if op == OP_SCHEMA:
            sc = parse_schema(rec)
            self.schemas.setdefault(sc.id, sc)
        elif op == OP_CHANNEL:
            ch = parse_channel(rec)
            self.channels.setdefault(ch.id, ch)
        elif op == OP_METADATA:
            name, o = read_string(rec, 0)
            meta, _ = read_strmap(rec, o)
            if name == "rosbag2" and "serialized_metadata" in meta:
                self.rosbag2_metadata = meta["serialized_metadata"]

    # -- messages --------------------------------------------------------------------------

    def lost_in(self, c: Chunk) -> int:
        """Messages a chunk holds, from its message indexes (0 if unknown)."""
        if not c.counts and c.index_offsets:
            c.counts = self._index_counts(c)
        return sum(c.counts.values())

    def chunk_messages(self, c: Chunk, cids: set[int] | None, start: int | None,
                       stop: int | None) -> list[tuple[int, int, int, int, bytes]]:
        """(log time, order, channel, publish time, data) of a chunk, sorted; raises RecordError."""
        rec = self._read(c.offset, c.length)
        if len(rec) != c.length or rec[0] != OP_CHUNK or u64(rec, 1)[0] != c.length - 9:
            raise RecordError("no chunk record at the indexed offset")
        _, _, data = chunk_records(rec[9:])
        out = []
        for i, (op, s, e) in enumerate(iter_records(data)):
            if op != OP_MESSAGE:
                continue
            if e - s < 22:
                raise RecordError("message record too short")
            cid, _, t, pub = msg_head(data, s)
            if (cids is None or cid in cids) and (start is None or t >= start) and (
                    stop is None or t < stop):
                out.append((t, i, cid, pub, data[s + 22:e]))
        out.sort(key=lambda m: (m[0], m[1]))
        return out

    def loose_messages(self, a: int, b: int, cids: set[int] | None, start: int | None,
                       stop: int | None) -> Iterator[tuple[int, int, int, int, bytes]]:
        data = self._read(a, b - a)
        for i, (op, s, e) in enumerate(iter_records(data)):
            if op == OP_MESSAGE and e - s >= 22:
                cid, _, t, pub = msg_head(data, s)
                if (cids is None or cid in cids) and (start is None or t >= start) and (
                        stop is None or t < stop):
                    yield (t, a + i, cid, pub, data[s + 22:e])


class McapSource:
    """The MCAP files of a bag, in order."""

    storage = "mcap"

    def __init__(self, files: list[McapFile], message_zstd: bool) -> None:
        self.files = files
        self.message_zstd = message_zstd

    def close(self) -> None:
        for f in self.files:
            f.close()

    def channel_topics(self) -> list[tuple[str, str, str, bytes, dict[str, str], int]]:
        """(topic, type, schema encoding, definition, channel metadata, count) per channel."""
        out = []
        for f in self.files:
            for cid, ch in f.channels.items():
                sc = f.schemas.get(ch.schema_id)
                out.append((ch.topic, sc.name if sc else "", sc.encoding if sc else "",
                            sc.data if sc else b"", ch.metadata, f.counts.get(cid, 0)))
        return out

    def messages(self, topics: set[str] | None, start: int | None, stop: int | None,
                 report: ReadReport) -> Iterator[tuple[str, int, int, bytes]]:
        for f in self.files:
            cids = None if topics is None else {c for c, ch in f.channels.items()
                                                if ch.topic in topics}
            known = set(f.channels)
            yield from self._file_messages(f, known if cids is None else cids, start, stop,
                                           report)
            if report._stopped:
                return

    def _file_messages(self, f: McapFile, cids: set[int], start: int | None,
                       stop: int | None, report: ReadReport
                       ) -> Iterator[tuple[str, int, int, bytes]]:
        def chunk_gen(k: int, c: Chunk) -> Iterator[tuple[int, int, int, Any]]:
            yield (c.start_ns, k, -1, None)  # sentinel: the chunk is read only when due
            if report._stopped:
                return
            try:
                msgs = f.chunk_messages(c, cids, start, stop)
            except RecordError as e:
                f.read_damaged = True
                lost = f.lost_in(c)
                n = f"its {lost} messages are lost" if lost else "its messages are lost"
                if f.on_corrupt_chunk == "stop":
                    report._add(f"corrupt chunk at byte offset {c.offset} of {f.name} ({e}): "
                                "reading stopped there", loses_data=True, offset=c.offset,
                                file=f.name)
                    report._stopped = True
                else:
                    report._add(f"corrupt chunk at byte offset {c.offset} of {f.name} ({e}): "
                                f"skipped, {n}", loses_data=True)
                return
            for t, i, cid, pub, data in msgs:
                yield (t, k, i, (cid, pub, data))

        def loose_gen(k: int, a: int, b: int) -> Iterator[tuple[int, int, int, Any]]:
            for t, i, cid, pub, data in f.loose_messages(a, b, cids, start, stop):
                yield (t, k, i, (cid, pub, data))

        gens: list[Iterator[tuple[int, int, int, Any]]] = []
        for k, c in enumerate(f.chunks):
            if stop is not None and c.start_ns >= stop:
                continue
            if start is not None and c.end_ns < start:
                continue
            present = c.counts or c.index_offsets
            if present and not (present.keys() & cids):
                continue
            gens.append(chunk_gen(k, c))
        for j, (a, b) in enumerate(f.loose):
            gens.append(loose_gen(len(f.chunks) + j, a, b))
        stream = gens[0] if len(gens) == 1 else merge(*gens)
        for t, _, i, payload in stream:
            if report._stopped:
                return
            if i < 0:
                continue
            cid, pub, data = payload
            if self.message_zstd:
                try:
                    data = decompress("zstd", data, 0)
                except Exception:
                    report._add(f"a message at t={t} ns of {f.name} does not decompress: "
                                "skipped", loses_data=True)
                    continue
            yield f.channels[cid].topic, t, pub, data


__all__ = ["ON_CORRUPT", "McapFile", "McapSource"]

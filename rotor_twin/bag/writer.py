"""Write rosbag2 bags (MCAP storage) that survive a SIGKILL up to their last flush.

Layout of a bag written here (an ordinary rosbag2 bag, version 9, storage ``mcap``)::

    <bag>/metadata.yaml      rosbag2 metadata: topics, types, QoS, counts, time range
    <bag>/<bag>_0.mcap       MCAP, profile "ros2": schemas "ros2msg", messages "cdr"

Flush policy (the loss bound). Messages are collected in an in-memory chunk; every
``flush_period_s`` (checked on every :meth:`BagWriter.write` and by a background thread, so
a quiet topic is flushed too) the chunk is closed, its message indexes are appended and the
bytes are handed to the OS in one ``pwrite`` together with a provisional end of file
(``DataEnd`` + ``Footer`` without summary + magic) that the next flush overwrites. Then
``metadata.yaml`` is rewritten atomically (temporary file + rename) with the counts so far
and ``custom_data: {rotor_twin.state: recording}``. Hence, after a SIGKILL, the bag on disk
is a valid, unindexed rosbag2 bag holding everything up to the last flush: ``rosbags`` and
the ``mcap`` reader open it as it is, and at most one flush period of data (plus the message
being written when the flush came due) is lost. Only a kill in the middle of the ``pwrite``
itself leaves a truncated last chunk, which :mod:`rotor_twin.bag.reader` recovers from.
The OS is not asked to ``fsync`` unless ``fsync=True``: a killed process loses nothing the
OS has, a power cut may.

A clean :meth:`BagWriter.close` finishes the MCAP with the full summary section (schemas,
channels, statistics, chunk indexes, metadata index, summary offsets), a ``rosbag2``
metadata record as rosbag2 writes it, and the final ``metadata.yaml``
(``rotor_twin.state: complete``).
"""
from __future__ import annotations

import operator
import os
import threading
import time
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path
from typing import Any

from mcap.writer import LIBRARY_IDENTIFIER, CompressionType, IndexType

from rotor_twin.bag.errors import BagTopicError, BagWriterError
from rotor_twin.bag.mcap_records import LeanWriter
from rotor_twin.bag.metadata import (
    STATE_COMPLETE,
    STATE_KEY,
    STATE_RECORDING,
    FileEntry,
    TopicEntry,
    bag_metadata,
    dump_yaml,
    qos_profiles_v9,
    qos_yaml,
    write_metadata,
)
from rotor_twin.bag.spool import Spool
from rotor_twin.bag.typestore import jazzy_typestore
from rotor_twin_msgs_py.qos import QosSpec

COMPRESSIONS = ("none", "lz4")


def _which(i: int, batch: list) -> str:
    """`` (message i of n, topic t)`` for an error about one message of a batch, else ``""``."""
    if len(batch) == 1:
        return ""
    t = batch[i][0]
    return f"; message {i} of {len(batch)}, topic {getattr(t, 'name', t)}"


def _library_id() -> str:
    """The MCAP header's library string: this package's version and the mcap writer's."""
    try:
        mine = version("rotor-twin")
    except PackageNotFoundError:  # pragma: no cover - running from a source tree
        mine = "0"
    return f"rotor-twin/{mine}; {LIBRARY_IDENTIFIER}"


# --------------------------------------------------------------------------- the writer


@dataclass(frozen=True)
class TopicHandle:
    """A registered topic: pass it (or its name) to :meth:`BagWriter.write`."""

    name: str
    msgtype: str
    channel_id: int
    qos: tuple[QosSpec, ...]
    qos_profiles: tuple[dict[str, Any], ...] = ()


class BagWriter:
    """Context manager writing a rosbag2 bag (MCAP storage) with a bounded loss on SIGKILL.

    Parameters
    ----------
    path:
        Bag directory to create (must not exist, or be an empty directory).
    flush_period_s:
        Longest time (wall clock) data may sit in memory before it is handed to the OS. A
        SIGKILL loses at most this much data plus the message that was being written. Small
        values cost a little file size (one chunk header and one message index per topic per
        flush, ~100 bytes) and compression ratio; 0.5 s is a good default. Range (0, 60].
    compression:
        Chunk compression: ``"none"`` (default: fastest, and a damaged byte spoils one
        message only) or ``"lz4"`` (both are read by rosbag2, rosbags and the ``mcap``
        Python reader; ``zstd`` needs the ``zstandard`` package, which is not a dependency).
    chunk_size:
        A chunk is also closed once it exceeds this many bytes (default 1 MiB), which bounds
        the work per chunk for the readers. Range [1 KiB, 256 MiB].
    fsync:
        Also ``fsync`` at each flush (survives a power cut, costs a disk sync per flush).
    background_flush:
        Run a daemon thread that flushes when a flush is due although no message arrives
        (otherwise a quiet topic's last messages would wait for the next write).
    custom_data:
        Extra ``custom_data`` strings for ``metadata.yaml``.
    """

    def __init__(self, path: str | os.PathLike[str], *, flush_period_s: float = 0.5,
                 compression: str = "none", chunk_size: int = 1 << 20, fsync: bool = False,
                 background_flush: bool = True,
                 custom_data: Mapping[str, str] | None = None) -> None:
        if not (isinstance(flush_period_s, (int, float)) and 0 < flush_period_s <= 60):
            raise BagWriterError(f"flush_period_s must be in (0, 60] s (got {flush_period_s!r})")
        if compression not in COMPRESSIONS:
            raise BagWriterError(f"compression must be one of {', '.join(COMPRESSIONS)} "
                                 f"(got {compression!r})")
        if not (isinstance(chunk_size, int) and 1024 <= chunk_size <= 256 << 20):
            raise BagWriterError(f"chunk_size must be an integer in [1024, {256 << 20}] bytes "
                                 f"(got {chunk_size!r})")
        for k, v in (custom_data or {}).items():
            if not isinstance(k, str) or not isinstance(v, str):
                raise BagWriterError(f"custom_data must map strings to strings (got {k!r}: {v!r})")
        self.path = Path(path)
        self.mcap_path = self.path / f"{self.path.name}_0.mcap"
        self.flush_period_s = float(flush_period_s)
        self.compression = compression
        self.chunk_size = chunk_size
        self.fsync = fsync
        self.background_flush = background_flush
        self.custom_data = dict(custom_data or {})
        self._lock = threading.RLock()
        self._mcap: Any = None
        self._spool: Spool | None = None
        self._fd: int | None = None
        self._closed = False
        self._topics: dict[str, TopicHandle] = {}
        self._by_channel: dict[int, TopicHandle] = {}
        self._type_hash: dict[str, str] = {}
        self._schemas: dict[str, int] = {}
        self._counts: dict[str, int] = {}
        self._start_ns: int | None = None
        self._end_ns = 0
        self._last_ts = -1
        self.out_of_order = 0
        self._unflushed = 0
        self._meta_count = -1
        self._last_flush = time.monotonic()
        self._error: BaseException | None = None
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None

    # -- lifecycle -------------------------------------------------------------------------

    def open(self) -> BagWriter:
        """Create the bag directory and the MCAP file; write the provisional metadata."""
        with self._lock:
            if self._mcap is not None or self._closed:
                raise BagWriterError(f"bag {self.path} is already open or closed")
            if self.path.exists():
                if not self.path.is_dir() or any(self.path.iterdir()):
                    raise BagWriterError(f"output {self.path} exists already: give a new bag "
                                         "directory (bags are never overwritten)")
            else:
                try:
                    self.path.mkdir(parents=True)
                except OSError as e:
                    raise BagWriterError(f"cannot create bag directory {self.path}: "
                                         f"{e.strerror}") from None
            self._fd = os.open(self.mcap_path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
            self._spool = Spool(self._fd, self.fsync)
            self._mcap = LeanWriter(self._spool, chunk_size=self.chunk_size,
                                    compression=(CompressionType.LZ4 if self.compression == "lz4"
                                                 else CompressionType.NONE),
                                    index_types=IndexType.ALL, repeat_channels=True,
                                    repeat_schemas=True, use_chunking=True, use_statistics=True,
                                    use_summary_offsets=True, enable_crcs=True)
            self._mcap.start(profile="ros2", library=_library_id())
            self._spool.commit(final=False)
            self._write_metadata(STATE_RECORDING)
            self._last_flush = time.monotonic()
        if self.background_flush:
            self._thread = threading.Thread(target=self._flusher, name="bag-flush", daemon=True)
            self._thread.start()
        return self

    def __enter__(self) -> BagWriter:
        return self.open()

    def __exit__(self, *exc: object) -> None:
        # close even after an error in the caller: what was written is worth a complete bag
        self.close()

    @property
    def closed(self) -> bool:
        """True once :meth:`close` has finished."""
        return self._closed

    @property
    def message_count(self) -> int:
        """Messages written so far (flushed or not)."""
        return sum(self._counts.values())

    @property
    def topics(self) -> dict[str, TopicHandle]:
        """The registered topics by name."""
        return dict(self._topics)

    def _check_open(self) -> None:
        if self._error is not None:
            err, self._error = self._error, None
            raise BagWriterError(f"bag {self.path}: background flush failed: {err}") from None
        if self._mcap is None:
            state = "closed" if self._closed else "not open (call open() or use 'with')"
            raise BagWriterError(f"bag {self.path} is {state}")

    # -- topics ----------------------------------------------------------------------------

    def add_topic(self, name: str, msgtype: str, qos: QosSpec | Sequence[QosSpec] | None = None,
                  *, msgdef: str | None = None, type_hash: str | None = None,
                  msgdef_encoding: str = "ros2msg",
                  offered_qos_profiles: Sequence[Mapping[str, Any]] | None = None
                  ) -> TopicHandle:
        """Register a topic (idempotent for the same type) and return its handle.

        ``msgtype`` is a ROS 2 type name (``std_msgs/msg/String``). Its definition is taken
        from the Jazzy type store and embedded as a ``ros2msg`` schema, so any reader decodes
        it without this package; for a type outside the store pass ``msgdef`` (the
        concatenated ``.msg`` text rosbag2 uses) and, if known, ``type_hash`` (RIHS01).
        ``qos`` is the offered profile (or profiles) recorded in the metadata, from which the
        player rebuilds the publisher. ``offered_qos_profiles`` (rosbag2 v9 dicts) and
        ``msgdef_encoding`` (``ros2msg`` or ``ros2idl``) let a copy keep what another
        recorder wrote, verbatim.
        """
        with self._lock:
            self._check_open()
            if not isinstance(name, str) or not name.startswith("/"):
                raise BagWriterError(f"topic name must be an absolute ROS name like /a/b "
                                     f"(got {name!r})")
            profiles = () if qos is None else ((qos,) if isinstance(qos, QosSpec) else tuple(qos))
            if not all(isinstance(q, QosSpec) for q in profiles):
                raise BagWriterError(f"topic {name}: qos must be a QosSpec or a sequence of them")
            if msgdef_encoding not in ("ros2msg", "ros2idl"):
                raise BagWriterError(f"topic {name}: msgdef_encoding must be ros2msg or ros2idl "
                                     f"(got {msgdef_encoding!r})")
            raw_profiles = (tuple(qos_profiles_v9(profiles)) if offered_qos_profiles is None
                            else tuple(dict(d) for d in offered_qos_profiles))
            old = self._topics.get(name)
            if old is not None:
                if old.msgtype != msgtype:
                    raise BagWriterError(f"topic {name} was added with type {old.msgtype}, "
                                         f"not {msgtype}")
                return old
            schema_id = self._schemas.get(msgtype)
            if schema_id is None:
                ts = jazzy_typestore()
                if msgdef is None:
                    if msgtype not in ts.types:
                        raise BagWriterError(
                            f"topic {name}: unknown message type {msgtype!r} (not a ROS 2 Jazzy "
                            "standard type; pass msgdef= to record it)")
                    msgdef, _ = ts.generate_msgdef(msgtype, ros_version=2)
                    msgdef_encoding = "ros2msg"
                    type_hash = ts.hash_rihs01(msgtype) if type_hash is None else type_hash
                schema_id = self._mcap.register_schema(name=msgtype, encoding=msgdef_encoding,
                                                       data=msgdef.encode())
                self._schemas[msgtype] = schema_id
                self._type_hash[msgtype] = type_hash or ""
            meta = {"offered_qos_profiles": qos_yaml(list(raw_profiles))}
            if self._type_hash[msgtype]:
                meta["topic_type_hash"] = self._type_hash[msgtype]
            cid = self._mcap.register_channel(topic=name, message_encoding="cdr",
                                              schema_id=schema_id, metadata=meta)
            handle = TopicHandle(name, msgtype, cid, profiles, raw_profiles)
            self._topics[name] = handle
            self._by_channel[cid] = handle
            self._counts[name] = 0
            return handle

    def _handle(self, topic: str | TopicHandle) -> TopicHandle:
        if isinstance(topic, TopicHandle):
            if self._by_channel.get(topic.channel_id) is not topic:
                raise BagTopicError(f"topic handle {topic.name} belongs to another bag")
            return topic
        h = self._topics.get(topic)
        if h is None:
            raise BagTopicError(f"topic {topic!r} was not added to bag {self.path} "
                                "(call add_topic first)")
        return h

    # -- writing ---------------------------------------------------------------------------

    def write(self, topic: str | TopicHandle, timestamp_ns: int,
              raw: bytes | bytearray | memoryview, *, publish_time_ns: int | None = None) -> None:
        """Append one message: ``raw`` is its serialized CDR, stored byte for byte.

        ``timestamp_ns`` is the receive (log) time in integer nanoseconds, as rosbag2 stores
        it; ``publish_time_ns`` defaults to it. Flushes when a flush is due.
        """
        self._write_checked([(topic, timestamp_ns, raw,
                              timestamp_ns if publish_time_ns is None else publish_time_ns)])

    def write_many(self, messages: Iterable[tuple[str | TopicHandle, int,
                                                  bytes | bytearray | memoryview]]) -> int:
        """Append ``(topic, timestamp_ns, raw)`` messages in order; returns how many.

        The same as :meth:`write` on each in turn (publish time = log time), with one lock, one
        pass of the MCAP message path and one flush check for the batch: a simulator block and
        its keyphasor pulses are written in one call. Nothing of the batch is written if one of
        its messages is invalid (the error names it).
        """
        batch = messages if isinstance(messages, list) else list(messages)
        with self._lock:
            # fast path: registered topic names, int times in range, bytes payloads (what the
            # simulator writes); anything else goes through the checks of _write_checked
            topics = self._topics
            records = []
            names = []
            ok = self._mcap is not None and self._error is None
            for topic, ts, raw in batch if ok else ():
                h = topics.get(topic) if type(topic) is str else None
                if h is None or type(ts) is not int or not 0 <= ts < 1 << 64 \
                        or type(raw) is not bytes:
                    ok = False
                    break
                records.append((h.channel_id, ts, raw, ts, 0))
                names.append(h.name)
            if ok:
                self._mcap.add_messages(records)
                self._account(names, [r[1] for r in records])
                return len(records)
        return self._write_checked([(topic, ts, raw, ts) for topic, ts, raw in batch])

    def _write_checked(self, batch: list[tuple[Any, Any, Any, Any]]) -> int:
        records = []
        handles = []
        for i, (topic, timestamp_ns, raw, publish_ns) in enumerate(batch):
            try:
                ts = operator.index(timestamp_ns)
                pub = operator.index(publish_ns)
            except TypeError:
                raise BagWriterError(f"timestamp_ns must be an integer number of nanoseconds "
                                     f"(got {type(timestamp_ns).__name__}"
                                     f"{_which(i, batch)})") from None
            if not (0 <= ts < 1 << 64 and 0 <= pub < 1 << 64):
                raise BagWriterError(f"timestamp_ns must be in [0, 2**64) (got {ts}"
                                     f"{_which(i, batch)})")
            if type(raw) is not bytes:
                if not isinstance(raw, (bytes, bytearray, memoryview)):
                    raise BagWriterError(f"raw must be the serialized message as bytes "
                                         f"(got {type(raw).__name__}{_which(i, batch)})")
                raw = bytes(raw)
            records.append((ts, raw, pub))
            handles.append(topic)
        with self._lock:
            self._check_open()
            hs = [self._handle(t) for t in handles]
            self._mcap.add_messages([(h.channel_id, ts, raw, pub, 0)
                                     for h, (ts, raw, pub) in zip(hs, records)])
            self._account([h.name for h in hs], [ts for ts, _, _ in records])
        return len(records)

    def _account(self, names: list[str], times: list[int]) -> None:
        """Counts, time range and order of messages just written; flush when one is due."""
        counts = self._counts
        for name in names:
            counts[name] += 1
        last = self._last_ts
        for ts in times:
            if ts < last:
                self.out_of_order += 1
            else:
                last = ts
        self._last_ts = last
        if times:
            lo = min(times)
            self._start_ns = lo if self._start_ns is None else min(self._start_ns, lo)
            self._end_ns = max(self._end_ns, max(times))
        self._unflushed += len(times)
        if time.monotonic() - self._last_flush >= self.flush_period_s:
            self._flush_locked()

    def write_msg(self, topic: str | TopicHandle, timestamp_ns: int, msg: Any) -> None:
        """Serialize a rosbags message object (Jazzy type store) and :meth:`write` it."""
        h = self._handle(topic)
        ts = jazzy_typestore()
        if h.msgtype not in ts.types:
            raise BagWriterError(f"topic {h.name}: write_msg needs a Jazzy standard type "
                                 f"(got {h.msgtype}); serialize it yourself and call write()")
        try:
            raw = ts.serialize_cdr(msg, h.msgtype)
        except Exception as e:  # rosbags raises several kinds for a wrong object
            raise BagWriterError(f"topic {h.name}: cannot serialize {type(msg).__name__} as "
                                 f"{h.msgtype}: {e}") from None
        self.write(h, timestamp_ns, bytes(raw))

    def flush(self) -> None:
        """Hand every message written so far to the OS and update ``metadata.yaml``."""
        with self._lock:
            self._check_open()
            self._flush_locked()

    def _flush_locked(self) -> None:
        try:
            self._mcap.flush()  # closes the chunk; Spool.flush commits it + provisional end
            self._unflushed = 0
            self._last_flush = time.monotonic()
            if self.message_count != self._meta_count:
                self._write_metadata(STATE_RECORDING)
        except OSError as e:
            raise BagWriterError(f"bag {self.path}: cannot write: {e.strerror or e}") from None

    def _flusher(self) -> None:
        while True:
            with self._lock:
                if self._mcap is None:
                    return
                due = self._last_flush + self.flush_period_s - time.monotonic()
                if due <= 0:
                    if self._unflushed:
                        try:
                            self._flush_locked()
                        except BaseException as e:  # reported by the next call in the caller
                            self._error = e
                            return
                    else:
                        self._last_flush = time.monotonic()
                    due = self.flush_period_s
            if self._stop.wait(max(0.005, due)):
                return

    def _topic_entries(self) -> list[TopicEntry]:
        return [TopicEntry(h.name, h.msgtype, h.qos_profiles, self._type_hash.get(h.msgtype, ""),
                           self._counts[h.name]) for h in self._topics.values()]

    def _write_metadata(self, state: str) -> None:
        topics = self._topic_entries()
        n = self.message_count
        files = [FileEntry(self.mcap_path.name, self._start_ns or 0, self._end_ns, n)]
        meta = bag_metadata("mcap", files, topics, {**self.custom_data, STATE_KEY: state})
        write_metadata(self.path, meta, fsync=self.fsync)
        self._meta_count = n

    def close(self) -> None:
        """Finish the MCAP (summary, indexes) and write the final ``metadata.yaml``."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join()
            self._thread = None
        with self._lock:
            if self._mcap is None:
                return
            mcap, self._mcap = self._mcap, None
            try:
                mcap.flush()
                topics = self._topic_entries()
                n = self.message_count
                files = [FileEntry(self.mcap_path.name, self._start_ns or 0, self._end_ns, n)]
                # a copy (repair) may preset its final state, e.g. "repaired"
                final = self.custom_data.get(STATE_KEY, STATE_COMPLETE)
                meta = bag_metadata("mcap", files, topics, {**self.custom_data, STATE_KEY: final})
                serialized = dump_yaml(meta["rosbag2_bagfile_information"]).strip()
                mcap.add_metadata("rosbag2", {"serialized_metadata": serialized})
                mcap.finish()
                assert self._spool is not None
                self._spool.commit(final=True)
                write_metadata(self.path, meta, fsync=self.fsync)
            finally:
                if self._fd is not None:
                    os.close(self._fd)
                    self._fd = None
                self._closed = True
        if self._error is not None:
            err, self._error = self._error, None
            raise BagWriterError(f"bag {self.path}: background flush failed: {err}")



# jazzy_typestore is re-exported: callers take the writer's type store with the writer
__all__ = ["COMPRESSIONS", "BagWriter", "TopicHandle", "jazzy_typestore"]

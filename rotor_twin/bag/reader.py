"""Read rosbag2 bags (MCAP or SQLite3 storage), damaged ones included, and say what was read.

``open_bag(path)`` accepts a bag directory (with or without ``metadata.yaml``), a single
``.mcap`` file or a single ``.db3`` file, and picks the storage source:

* MCAP files (:mod:`rotor_twin.bag.storage_mcap`, on the record layer of
  :mod:`rotor_twin.bag.mcap_parse`) are read by a small reader of this package, which stops
  cleanly at damage and says where: an indexed file through its chunk indexes (a corrupt
  chunk is skipped, or ends the read), a file without a usable summary by a scan when the bag
  is opened (every whole chunk kept, stopping at the first truncated or unintelligible
  record);
* SQLite3 bags (:mod:`rotor_twin.bag.storage_sqlite3`) are read through ``rosbags``; a database
  it cannot open (truncated, damaged pages) or one left with a write-ahead log by a killed
  recorder is salvaged row by row in recording order, stepping over damaged pages.

Messages come in log-time order (salvaged SQLite3 rows in recording order). Each
:class:`~rotor_twin.bag.interfaces.BagMessage` carries the raw CDR bytes and decodes them
lazily (``.decoded``) with the ROS 2 Jazzy type store, or with the definition embedded in the
bag for a type the store does not know (or knows with another hash;
:mod:`rotor_twin.bag.typestore`). The :class:`~rotor_twin.bag.interfaces.ReadReport` of a
reader says how many messages were read, whether the bag was complete and, if not, what is
wrong where; ``metadata.yaml`` is read by :mod:`rotor_twin.bag.metadata`.
"""
from __future__ import annotations

import dataclasses
import os
import tempfile
from collections.abc import Iterable, Iterator
from pathlib import Path, PurePath
from typing import Any

from rotor_twin.bag.errors import (
    BagDamagedError,
    BagDecodeError,
    BagError,
    BagMetadataError,
    BagNotFoundError,
    BagTopicError,
    EmptyBagError,
    NotABagError,
    UnsupportedBagError,
)
from rotor_twin.bag.interfaces import BagMessage, ReadReport
from rotor_twin.bag.mcap_parse import MCAP_MAGIC, ZSTD_MAGIC, decompress_file
from rotor_twin.bag.metadata import (
    METADATA_FILE,
    REPAIR_KEY,
    REPAIR_LOSSLESS_KEY,
    STATE_KEY,
    STATE_RECORDING,
    STATE_REPAIRED,
    BagTopic,
    ReaderMetadata,
    load_metadata,
    natural_key,
    qos_from_profiles,
)
from rotor_twin.bag.storage_mcap import ON_CORRUPT, McapFile, McapSource
from rotor_twin.bag.storage_sqlite3 import SQLITE_MAGIC, SqliteSalvage, SqliteSource, open_sqlite
from rotor_twin.bag.typestore import TypeStores


class BagReader:
    """An open bag: its topics, its time range, its messages and a :class:`ReadReport`.

    Use :func:`open_bag`. Iterating (or calling :meth:`messages`) reads the messages in log
    time order; each call is one pass and resets the report's counters, so a player may loop.
    """

    def __init__(self, path: str | os.PathLike[str], topics: Iterable[str] | None = None, *,
                 on_corrupt_chunk: str = "skip") -> None:
        if on_corrupt_chunk not in ON_CORRUPT:
            raise BagError(f"on_corrupt_chunk must be 'skip' or 'stop' (got {on_corrupt_chunk!r})")
        self.path = Path(path)
        self._tmp: tempfile.TemporaryDirectory[str] | None = None
        self._source: McapSource | SqliteSource | SqliteSalvage | None = None
        self._types = TypeStores()
        self.meta: ReaderMetadata | None = None
        self.on_corrupt_chunk = on_corrupt_chunk
        try:
            self._open(on_corrupt_chunk)
            self.default_topics = (None if topics is None
                                   else self._check_topics(topics, decode=True))
        except BaseException:
            self.close()
            raise

    # -- opening ---------------------------------------------------------------------------

    def _open(self, on_corrupt: str) -> None:
        p = self.path
        if not p.exists():
            raise BagNotFoundError(f"{p}: no such file or directory")
        notes: list[tuple[str, bool, int | None, str | None]] = []
        metadata_state = METADATA_FILE
        bag_dir = p
        if p.is_file():
            if p.name == METADATA_FILE:
                bag_dir = p.parent
            else:
                self._open_file(p, on_corrupt)
                return
        mfiles = sorted([x for x in bag_dir.iterdir() if x.name.endswith(".mcap")], key=natural_key)
        dbs = sorted(bag_dir.glob("*.db3"), key=natural_key)
        zfiles = sorted([x for x in bag_dir.iterdir() if x.name.endswith(".mcap.zstd")],
                        key=natural_key)
        meta: ReaderMetadata | None = None
        if (bag_dir / METADATA_FILE).exists():
            try:
                meta = load_metadata(bag_dir)
            except BagMetadataError as e:
                if not (mfiles or dbs):
                    raise
                metadata_state = "rebuilt from the storage files"
                notes.append((f"{e}: topics rebuilt from the storage files", False, None, None))
        else:
            if not (mfiles or dbs or zfiles):
                raise NotABagError(f"{bag_dir}: not a rosbag2 bag (no {METADATA_FILE} and no "
                                   ".mcap or .db3 file)")
            metadata_state = "rebuilt from the storage files"
            kind = "MCAP" if mfiles or zfiles else "SQLite3"
            notes.append((f"{METADATA_FILE} is missing: topics rebuilt from the {kind} "
                          "file(s) (repair_bag writes it)", False, None, None))
        self.meta = meta
        if meta is not None:
            if meta.storage not in ("mcap", "sqlite3"):
                raise UnsupportedBagError(f"{bag_dir}: storage {meta.storage!r} is not "
                                          "supported (supported: mcap, sqlite3)")
            if meta.compression_mode and meta.compression_format not in ("zstd", ""):
                raise UnsupportedBagError(f"{bag_dir}: compression format "
                                          f"{meta.compression_format!r} is not supported (zstd)")
            if meta.storage == "sqlite3":
                self._source = open_sqlite(bag_dir, [bag_dir / PurePath(x).name
                                                      for x in meta.files
                                                      if (bag_dir / PurePath(x).name).exists()])
                self._finish_open("sqlite3", notes, metadata_state)
                return
            listed = [bag_dir / PurePath(x).name for x in meta.files]
            present = [x for x in listed if x.exists()]
            missing = [x.name for x in listed if not x.exists()]
            if missing:
                if not present:
                    raise BagDamagedError(f"{bag_dir}: {METADATA_FILE} lists "
                                          f"{', '.join(missing)}, which "
                                          f"{'is' if len(missing) == 1 else 'are'} missing")
                notes.append((f"storage file(s) {', '.join(missing)} missing", True, None, None))
            paths = present
            message_zstd = meta.compression_mode == "message"
            if meta.compression_mode == "file":
                paths = [self._unzstd(x) for x in present]
        else:
            if not mfiles and not zfiles:
                self._source = open_sqlite(dbs[0], dbs) if len(dbs) == 1 else None
                if self._source is None:
                    raise UnsupportedBagError(f"{bag_dir}: {len(dbs)} .db3 files and no "
                                              f"{METADATA_FILE}: cannot tell how they belong "
                                              "together (run repair_bag on each)")
                self._finish_open("sqlite3", notes, metadata_state)
                return
            paths = mfiles + [self._unzstd(x) for x in zfiles]
            message_zstd = False
        files = [McapFile(x, on_corrupt) for x in paths]
        self._source = McapSource(files, message_zstd)
        self._finish_open("mcap", notes, metadata_state)

    def _unzstd(self, path: Path) -> Path:
        """Decompress a file-compressed storage file into a private temporary directory."""
        if self._tmp is None:
            self._tmp = tempfile.TemporaryDirectory(prefix="rotor_twin_bag_")
        out = Path(self._tmp.name) / path.name[:-len(".zstd")]
        try:
            decompress_file(path, out)
        except Exception as e:
            if not out.exists() or out.stat().st_size == 0:
                raise BagDamagedError(f"{path}: the zstd-compressed file does not decompress "
                                      f"({type(e).__name__})") from None
        return out

    def _open_file(self, p: Path, on_corrupt: str) -> None:
        try:
            with open(p, "rb") as f:
                head = f.read(16)
        except OSError as e:
            raise NotABagError(f"{p}: cannot open: {e.strerror}") from None
        if not head:
            if p.suffix in (".mcap", ".db3"):
                raise EmptyBagError(f"{p}: the file is empty (0 bytes): no messages")
            raise NotABagError(f"{p}: not a bag (an empty file)")
        if head[:8] == MCAP_MAGIC[:len(head[:8])]:
            self._source = McapSource([McapFile(p, on_corrupt)], False)
            self._finish_open("mcap", [], "none (a single MCAP file)")
        elif head == SQLITE_MAGIC:
            if p.suffix != ".db3":
                raise UnsupportedBagError(f"{p}: an SQLite3 bag file must end in .db3")
            self._source = open_sqlite(p, [p])
            self._finish_open("sqlite3", [], "none (a single .db3 file)")
        elif head[:4] == ZSTD_MAGIC and p.name.endswith(".mcap.zstd"):
            q = self._unzstd(p)
            self._source = McapSource([McapFile(q, on_corrupt)], False)
            self._finish_open("mcap", [], "none (a single MCAP file)")
        elif p.suffix == ".mcap":
            raise NotABagError(f"{p}: not an MCAP file (bad magic bytes)")
        elif p.suffix == ".db3":
            raise NotABagError(f"{p}: not an SQLite3 database (bad magic bytes)")
        else:
            raise NotABagError(f"{p}: not a bag (neither a rosbag2 directory nor an MCAP or "
                               "SQLite3 file)")

    def _finish_open(self, storage: str, notes: list[tuple[str, bool, int | None, str | None]],
                     metadata_state: str) -> None:
        src = self._source
        assert src is not None
        self.storage = storage
        self.topics = self._topics()
        counts = sum(t.message_count for t in self.topics.values())
        starts: list[int] = []
        ends: list[int] = []
        if isinstance(src, McapSource):
            for f in src.files:
                for text, loses, off in f.issues:
                    notes.append((text, loses, off, f.name))
                if f.start_ns is not None and f.end_ns is not None:
                    starts.append(f.start_ns)
                    ends.append(f.end_ns)
        else:
            notes.extend(src.issues)
            if src.start_ns is not None and src.end_ns is not None:
                starts.append(src.start_ns)
                ends.append(src.end_ns)
        if self.meta is not None:
            if (self.meta.custom.get(STATE_KEY) == STATE_RECORDING
                    and not any(loses for _, loses, _, _ in notes)):
                notes.append(("the recorder was stopped without closing the bag: messages after "
                              "its last flush are missing", True, None, None))
            if (self.meta.custom.get(STATE_KEY) == STATE_REPAIRED
                    and self.meta.custom.get(REPAIR_LOSSLESS_KEY) != "true"):
                notes.append((f"repaired bag, messages were lost before the repair "
                              f"({self.meta.custom.get(REPAIR_KEY, 'reason not recorded')})",
                              True, None, None))
            if self.meta.message_count is not None and self.meta.message_count > counts:
                notes.append((f"{METADATA_FILE} counts {self.meta.message_count} messages but "
                              f"the storage holds {counts}", True, None, None))
        self.start_ns = min(starts) if starts else None
        self.end_ns = max(ends) if ends else None
        self._open_notes = notes
        self.report = self._new_report()
        self.report.metadata = metadata_state
        if counts == 0:
            why = "; ".join(t for t, loses, _, _ in notes if loses)
            raise EmptyBagError(f"{self.path}: the bag has no messages"
                                + (f" ({why})" if why else ""))

    def _new_report(self) -> ReadReport:
        rep = ReadReport(path=self.path, storage=self.storage, complete=True,
                         expected_messages=sum(t.message_count for t in self.topics.values()),
                         start_ns=self.start_ns, end_ns=self.end_ns)
        for text, loses, off, file in self._open_notes:
            rep._add(text, loses_data=loses, offset=off, file=file)
        return rep

    def _topics(self) -> dict[str, BagTopic]:
        src = self._source
        meta_topics = self.meta.topics if self.meta is not None else {}
        out: dict[str, BagTopic] = {}
        if isinstance(src, McapSource):
            rows = src.channel_topics()
            for name, msgtype, enc, data, chmeta, count in rows:
                mt = meta_topics.get(name, {})
                qos, profiles = qos_from_profiles(mt.get("qos") or
                                                  chmeta.get("offered_qos_profiles", ""))
                prev = out.get(name)
                if prev is not None:
                    out[name] = BagTopic(name, prev.msgtype, prev.message_count + count,
                                         prev.qos, prev.qos_profiles, prev.msgdef,
                                         prev.msgdef_encoding, prev.type_hash)
                    continue
                out[name] = BagTopic(
                    name=name, msgtype=msgtype or mt.get("type", ""), message_count=count,
                    qos=qos, qos_profiles=profiles,
                    msgdef=data.decode("utf-8", "replace"), msgdef_encoding=enc,
                    type_hash=chmeta.get("topic_type_hash", "") or mt.get("hash", ""))
        else:
            assert src is not None
            for t in src.topic_list():
                prev = out.get(t.name)
                out[t.name] = (t if prev is None else dataclasses.replace(
                    prev, message_count=prev.message_count + t.message_count))
        return out

    # -- topics and decoding ---------------------------------------------------------------

    def _check_topics(self, topics: Iterable[str], decode: bool) -> set[str]:
        if isinstance(topics, str):
            topics = [topics]
        wanted = set(topics)
        missing = sorted(wanted - set(self.topics))
        if missing:
            have = ", ".join(sorted(self.topics)) or "none"
            raise BagTopicError(f"{self.path}: topic{'s' * (len(missing) > 1)} "
                                f"{', '.join(missing)} not in the bag (topics: {have})")
        if decode:
            for name in sorted(wanted):
                self._types.store_for(self.topics[name])
        return wanted

    def _decode(self, msg: BagMessage) -> Any:
        topic = self.topics[msg.topic]
        store = self._types.store_for(topic)
        try:
            return store.deserialize_cdr(msg.raw, topic.msgtype)
        except Exception as e:
            raise BagDecodeError(f"{self.path}: topic {msg.topic}: the message at "
                                 f"{msg.timestamp_ns} ns does not decode as {topic.msgtype} "
                                 f"({type(e).__name__})") from None

    # -- reading ---------------------------------------------------------------------------

    @property
    def message_count(self) -> int:
        """Messages the index (or the recovery scan) says the bag holds."""
        return sum(t.message_count for t in self.topics.values())

    @property
    def duration_s(self) -> float:
        """Time from the first to the last message [s]."""
        if self.start_ns is None or self.end_ns is None:
            return 0.0
        return (self.end_ns - self.start_ns) * 1e-9

    def messages(self, topics: Iterable[str] | None = None, *, start_ns: int | None = None,
                 stop_ns: int | None = None) -> Iterator[BagMessage]:
        """Yield the messages (of ``topics``, in [start_ns, stop_ns)) in log-time order.

        A damaged region ends or interrupts the pass as ``on_corrupt_chunk`` says; the
        report (``self.report``) records it and, at the end, sets ``finished``.
        """
        if self._source is None:
            raise BagError(f"{self.path}: the bag is closed")
        wanted = (self._check_topics(topics, decode=True) if topics is not None
                  else self.default_topics)
        report = self.report
        state = report.metadata
        report.__dict__.update(self._new_report().__dict__)
        report.metadata = state
        msgtypes = {n: t.msgtype for n, t in self.topics.items()}
        for topic, t, pub, data in self._source.messages(wanted, start_ns, stop_ns, report):
            report.messages += 1
            report.topics[topic] = report.topics.get(topic, 0) + 1
            yield BagMessage(topic, msgtypes[topic], t, data, pub, self._decode)
        report.finished = True

    def __iter__(self) -> Iterator[BagMessage]:
        return self.messages()

    def describe(self) -> str:
        """One line from the index alone (no read): counts, duration and what is wrong."""
        n = self.message_count
        text = (f"{n} message{'s' * (n != 1)} on {len(self.topics)} topics over "
                f"{self.duration_s:.3f} s, {self.storage}")
        rep = self._new_report()
        if not rep.complete:
            return f"{text}; incomplete: {rep.problem}"
        if rep.problem:
            return f"{text}; note: {rep.problem}"
        return f"{text}; complete"

    def raise_if_incomplete(self) -> None:
        """Raise :class:`BagIncompleteError` unless the last read returned every message."""
        self.report.raise_if_incomplete()

    def close(self) -> None:
        """Release the files (and any temporary decompressed copy)."""
        if self._source is not None:
            self._source.close()
            self._source = None
        if self._tmp is not None:
            self._tmp.cleanup()
            self._tmp = None

    def __enter__(self) -> BagReader:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def open_bag(path: str | os.PathLike[str], topics: Iterable[str] | None = None, *,
             on_corrupt_chunk: str = "skip") -> BagReader:
    """Open a bag for reading (directory, ``.mcap`` or ``.db3``); see :class:`BagReader`.

    ``topics`` restricts every read to these topics and checks at once that they exist and
    decode (an unknown type of a topic not requested is only an error when decoded).
    ``on_corrupt_chunk``: ``"skip"`` (default: read on after a corrupt chunk) or ``"stop"``.
    Raises a :class:`~rotor_twin.bag.errors.BagError` with a one-line message when nothing
    can be read: missing path, not a bag, no messages, unsupported storage.
    """
    return BagReader(path, topics, on_corrupt_chunk=on_corrupt_chunk)


class MessageStream:
    """Iterator over a bag's messages that closes the bag at the end; ``.report`` as it goes."""

    def __init__(self, reader: BagReader) -> None:
        self.reader = reader
        self.report = reader.report
        self._it = reader.messages()

    def __iter__(self) -> MessageStream:
        return self

    def __next__(self) -> BagMessage:
        try:
            return next(self._it)
        except StopIteration:
            self.reader.close()
            raise
        except BaseException:
            self.reader.close()
            raise


def read_messages(path: str | os.PathLike[str], topics: Iterable[str] | None = None, *,
                  on_corrupt_chunk: str = "skip") -> MessageStream:
    """Open ``path`` and iterate its messages; the stream's ``.report`` says what was read."""
    return MessageStream(open_bag(path, topics, on_corrupt_chunk=on_corrupt_chunk))


def bag_summary(path: str | os.PathLike[str]) -> str:
    """One line about a bag from its index (no full read), or the one-line error."""
    try:
        with open_bag(path) as bag:
            return bag.describe()
    except BagError as e:
        return str(e)



__all__ = ["BagReader", "MessageStream", "bag_summary", "open_bag", "read_messages"]

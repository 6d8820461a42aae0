"""The SQLite3 storage of a bag: read by ``rosbags``, or salvaged row by row when damaged.

A sound database (a directory with ``metadata.yaml`` or a lone ``.db3`` file) is read through
``rosbags`` (:class:`SqliteSource`). One that it cannot open (truncated, damaged pages) or one
left with a write-ahead log by a killed recorder is salvaged (:class:`SqliteSalvage`): on a
private copy the header gets a consistent page count, the log is applied, and the
``messages`` table is walked in recording order, stepping over damaged pages.
:func:`open_sqlite` picks between the two.
"""
from __future__ import annotations

import dataclasses
import shutil
import sqlite3
import struct
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from rosbags.rosbag2 import Reader

from rotor_twin.bag.errors import BagDamagedError, BagError
from rotor_twin.bag.interfaces import ReadReport
from rotor_twin.bag.metadata import BagTopic, natural_key, qos_from_profiles

SQLITE_MAGIC = b"SQLite format 3\x00"


class SalvageError(Exception):
    """A database cannot be salvaged (internal; the caller raises the original error)."""


class SqliteSource:
    """An SQLite3 bag (directory with metadata.yaml, or a lone .db3 file) read by rosbags."""

    storage = "sqlite3"

    def __init__(self, path: Path) -> None:
        try:
            self.reader = Reader(path)
            self.reader.open()
        except BagError:
            raise
        except Exception as e:
            raise BagDamagedError(f"{path}: cannot open the sqlite3 bag: "
                                  f"{str(e).rstrip('.') or type(e).__name__}") from None
        self.path = path
        #: names of the database files (one per split)
        self.files = ([path.name] if path.is_file()
                      else sorted((x.name for x in path.glob("*.db3")),
                                  key=lambda n: natural_key(Path(n))))
        r = self.reader
        self.start_ns = r.start_time if r.message_count else None
        self.end_ns = r.end_time - 1 if r.message_count else None
        self.issues: list[tuple[str, bool, int | None, str | None]] = []

    def close(self) -> None:
        try:
            self.reader.close()
        except Exception:  # pragma: no cover - closing a broken database
            pass

    def topic_list(self) -> list[BagTopic]:
        out = []
        for c in self.reader.connections:
            # a rosbag2 connection (ConnectionExtRosbag2) always has the profiles
            qos, profiles = qos_from_profiles(getattr(c.ext, "offered_qos_profiles", ""))
            out.append(BagTopic(
                name=c.topic, msgtype=c.msgtype, message_count=int(c.msgcount), qos=qos,
                qos_profiles=profiles, msgdef=c.msgdef.data or "",
                msgdef_encoding={"MSG": "ros2msg", "IDL": "ros2idl"}.get(c.msgdef.format.name, ""),
                type_hash=c.digest or ""))
        return out

    def messages(self, topics: set[str] | None, start: int | None, stop: int | None,
                 report: ReadReport) -> Iterator[tuple[str, int, int, bytes]]:
        conns = [c for c in self.reader.connections if topics is None or c.topic in topics]
        if not conns:
            return
        it = self.reader.messages(conns, start, stop)
        while True:
            try:
                conn, t, data = next(it)
            except StopIteration:
                return
            except Exception as e:
                report._add(f"sqlite3 database error after {report.messages} messages "
                            f"({str(e).rstrip('.') or type(e).__name__}): reading stopped there",
                            loses_data=True)
                report._stopped = True
                return
            yield conn.topic, t, t, bytes(data)


class SqliteSalvage:
    """A damaged (or unclosed) SQLite3 bag read row by row in recording order.

    On a private copy, a truncated database gets a consistent page count in its header (the
    pages that are there) and a write-ahead log left by a killed recorder is applied; then
    the ``messages`` table is walked in ``id`` (insertion) order, stepping over damaged pages.
    """

    storage = "sqlite3"

    def __init__(self, dbs: list[Path], headline: str) -> None:
        self._tmp = tempfile.TemporaryDirectory(prefix="rotor_twin_db3_")
        self.files = [d.name for d in dbs]
        self.cons: list[Any] = []
        self.topics: dict[str, BagTopic] = {}
        self._ids: list[dict[int, str]] = []
        self.issues: list[tuple[str, bool, int | None, str | None]] = []
        counts: dict[str, int] = {}
        self.start_ns: int | None = None
        self.end_ns: int | None = None
        try:
            for k, db in enumerate(dbs):
                data = bytearray(db.read_bytes())
                if len(data) < 100 or data[:16] != SQLITE_MAGIC:
                    raise SalvageError("not an SQLite3 database")
                (ps,) = struct.unpack(">H", data[16:18])
                ps = 65536 if ps == 1 else ps
                pages = len(data) // ps
                del data[pages * ps:]
                data[28:32] = struct.pack(">I", pages)
                data[92:96] = data[24:28]  # the page count above is valid for this change
                copy = Path(self._tmp.name) / f"{k}.db3"
                copy.write_bytes(bytes(data))
                wal = db.with_name(db.name + "-wal")
                if wal.exists() and wal.stat().st_size:
                    shutil.copyfile(wal, copy.with_name(copy.name + "-wal"))
                    con = sqlite3.connect(f"file:{copy}?mode=ro", uri=True)
                else:
                    con = sqlite3.connect(f"file:{copy}?mode=ro&immutable=1", uri=True)
                self.cons.append(con)
                self._ids.append(self._read_topics(con))
                n, err = 0, None
                gaps: list[tuple[int, int | None, str]] = []
                for topic_id, t in _walk(con, "topic_id, timestamp", gaps):
                    name = self._ids[k].get(topic_id)
                    if name is None:
                        continue
                    n += 1
                    counts[name] = counts.get(name, 0) + 1
                    self.start_ns = t if self.start_ns is None else min(self.start_ns, t)
                    self.end_ns = t if self.end_ns is None else max(self.end_ns, t)
                err = gaps[0][2] if gaps else None
                skipped = [(a, b) for a, b, _ in gaps if b is not None]
                lost = sum(b - a - 1 for a, b in skipped)
                ends_early = bool(gaps) and gaps[-1][1] is None
                what = (f"{len(skipped)} damaged region(s) skipped, about {lost} messages lost"
                        if skipped else "")
                if ends_early:
                    what += ("; " if what else "") + "reading stopped at the last damage"
                head = f"{headline} ({err})" if err and err not in headline else headline
                self.issues.append((f"{db.name}: {head}: {n} messages salvaged in "
                                    "recording order" + (f", {what}" if what else ""),
                                    True, None, db.name))
        except (sqlite3.DatabaseError, SalvageError, OSError, KeyError) as e:
            self.close()
            raise SalvageError(str(e)) from None
        self.topics = {name: dataclasses.replace(t, message_count=counts.get(name, 0))
                       for name, t in self.topics.items()}

    def _read_topics(self, con: Any) -> dict[int, str]:
        cur = con.execute("SELECT * FROM topics")
        cols = [d[0] for d in cur.description]
        rows = [dict(zip(cols, r)) for r in cur.fetchall()]
        defs: dict[str, tuple[str, str, str]] = {}
        try:
            for name, enc, text, h in con.execute(
                    "SELECT topic_type, encoding, encoded_message_definition, "
                    "type_description_hash FROM message_definitions"):
                defs[name] = (enc, text, h)
        except Exception:
            pass
        ids = {}
        for r in rows:
            qos, profiles = qos_from_profiles(r.get("offered_qos_profiles") or "")
            enc, text, h = defs.get(r["type"], ("", "", ""))
            self.topics.setdefault(r["name"], BagTopic(
                name=r["name"], msgtype=r["type"], message_count=0, qos=qos,
                qos_profiles=profiles, msgdef=text or "", msgdef_encoding=enc or "",
                type_hash=r.get("type_description_hash") or h or ""))
            ids[int(r["id"])] = r["name"]
        return ids

    def close(self) -> None:
        for con in self.cons:
            con.close()
        self.cons = []
        self._tmp.cleanup()

    def topic_list(self) -> list[BagTopic]:
        return list(self.topics.values())

    def messages(self, topics: set[str] | None, start: int | None, stop: int | None,
                 report: ReadReport) -> Iterator[tuple[str, int, int, bytes]]:
        for con, ids in zip(self.cons, self._ids):
            for topic_id, t, data in _walk(con, "topic_id, timestamp, data", []):
                name = ids.get(topic_id)
                if name is None or (topics is not None and name not in topics):
                    continue
                if (start is None or t >= start) and (stop is None or t < stop):
                    yield name, t, t, bytes(data)


def _walk(con: Any, columns: str, gaps: list[tuple[int, int | None, str]]
          ) -> Iterator[tuple[Any, ...]]:
    """Rows of ``messages`` in id order, stepping over damaged pages.

    After a damaged page the next readable id is found by probing ``id > last + 2**j``
    (a b-tree seek each); ``gaps`` receives (last good id, next good id or None, error).
    """
    last = 0
    while True:
        try:
            for row in con.execute(f"SELECT id, {columns} FROM messages WHERE id > ? "
                                   "ORDER BY id", (last,)):
                last = row[0]
                yield row[1:]
            return
        except sqlite3.DatabaseError as e:
            err = str(e)
        for j in range(41):
            try:
                nxt = con.execute("SELECT id FROM messages WHERE id > ? ORDER BY id LIMIT 1",
                                  (last + (1 << j),)).fetchone()
            except sqlite3.DatabaseError:
                continue
            if nxt is None:
                break
            gaps.append((last, nxt[0], err))
            last = nxt[0] - 1
            break
        else:
            nxt = None
        if nxt is None:
            gaps.append((last, None, err))
            return


def open_sqlite(path: Path, dbs: list[Path]) -> SqliteSource | SqliteSalvage:
    """rosbags' reader for a sound database, the row-by-row salvage for a damaged one."""
    wal = [d for d in dbs if (w := d.with_name(d.name + "-wal")).exists() and w.stat().st_size]
    if wal:  # rosbags opens databases immutable, which would ignore the log's rows
        try:
            return SqliteSalvage(dbs, "the recorder did not close the database (a write-ahead "
                                      "log was left, its rows are included)")
        except SalvageError:
            pass
    try:
        return SqliteSource(path)
    except BagDamagedError as e:
        reason = str(e).rsplit(": ", 1)[-1]
        if "missing" in reason or not dbs:
            raise
        try:
            return SqliteSalvage(dbs, f"the SQLite3 database is damaged ({reason})")
        except SalvageError:
            raise e from None


__all__ = ["SQLITE_MAGIC", "SqliteSalvage", "SqliteSource", "open_sqlite"]

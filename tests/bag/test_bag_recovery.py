"""Bad input: truncated, corrupt chunk, missing metadata.yaml, empty, killed writers, repair.

Each case must end with a one-line message that says what is wrong and where, and return
exactly the messages before the damage (never a damaged one, never a partial read presented
as complete).
"""
from __future__ import annotations

import random
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml
from mcap.reader import make_reader
from rosbags.rosbag2 import Reader, StoragePlugin, Writer

from rotor_twin.bag import (
    BagDamagedError,
    BagError,
    BagWriter,
    EmptyBagError,
    UnsupportedBagError,
    jazzy_typestore,
    open_bag,
    read_messages,
    rebuild_metadata,
    repair_bag,
)
from rotor_twin_msgs_py import profile

TS = jazzy_typestore()
Float64 = TS.types["std_msgs/msg/Float64"]
String = TS.types["std_msgs/msg/String"]
N_CHUNKS, PER_CHUNK = 8, 10


def _bag(path: Path, compression: str = "none") -> list[tuple[str, int, bytes]]:
    """N_CHUNKS flushes of PER_CHUNK messages (two topics); returns (topic, t, raw) written."""
    out = []
    with BagWriter(path, background_flush=False, flush_period_s=60,
                   compression=compression) as w:
        w.add_topic("/v", "std_msgs/msg/Float64", profile("sensor"))
        w.add_topic("/s", "std_msgs/msg/String", profile("latched"))
        for j in range(N_CHUNKS):
            for i in range(PER_CHUNK):
                k = j * PER_CHUNK + i
                topic, msg = (("/v", Float64(data=k * 0.25)) if i % 2 else
                              ("/s", String(data=f"text {k} " * 20)))
                raw = bytes(TS.serialize_cdr(msg, "std_msgs/msg/Float64" if i % 2
                                             else "std_msgs/msg/String"))
                w.write(topic, 1_000 + 1_000_000 * k, raw)
                out.append((topic, 1_000 + 1_000_000 * k, raw))
            w.flush()
    return out


def _chunk_ends(mcap: Path) -> list[int]:
    with open(mcap, "rb") as f:
        idx = make_reader(f).get_summary().chunk_indexes
    ends = sorted(c.chunk_start_offset + c.chunk_length for c in idx)
    assert len(ends) == N_CHUNKS
    return ends


def _chunk_starts(mcap: Path) -> list[int]:
    with open(mcap, "rb") as f:
        return sorted(c.chunk_start_offset for c in make_reader(f).get_summary().chunk_indexes)


def _read(path: Path, **kw) -> tuple[list[tuple[str, int, bytes]], object]:
    with open_bag(path, **kw) as b:
        msgs = [(m.topic, m.timestamp_ns, m.raw) for m in b]
        return msgs, b.report


def _one_line(text: str) -> str:
    assert text and "\n" not in text and "\r" not in text, text
    return text


def test_truncated_bag_returns_every_whole_chunk_before_the_cut(tmp_path):
    src = tmp_path / "src"
    sent = _bag(src)
    mcap = src / "src_0.mcap"
    ends = _chunk_ends(mcap)
    data = mcap.read_bytes()
    cuts = sorted({ends[0] + 1, ends[1] - 1, ends[1], ends[1] + 3, (ends[3] + ends[4]) // 2,
                   ends[5] + 20, ends[-1] - 1, ends[-1] + 5})
    for cut in cuts:
        bag = tmp_path / f"cut{cut}"
        bag.mkdir()
        (bag / mcap.name).write_bytes(data[:cut])  # as a killed writer leaves it: no metadata
        whole = sum(e <= cut for e in ends)
        msgs, rep = _read(bag)
        assert msgs == sent[:whole * PER_CHUNK], cut
        assert not rep.complete and rep.finished
        assert rep.damage_offset is not None and rep.damage_offset <= cut
        line = _one_line(rep.summary())
        assert f"read {whole * PER_CHUNK} messages up to byte offset" in line
        assert ("truncated" in line or "without a footer" in line) and "incomplete" in line
        assert "metadata.yaml is missing" in line


def test_truncated_before_the_first_chunk_is_an_empty_bag(tmp_path):
    src = tmp_path / "src"
    _bag(src)
    mcap = src / "src_0.mcap"
    first_end = _chunk_ends(mcap)[0]
    for cut in (0, 5, 40, first_end - 1):
        bag = tmp_path / f"cut{cut}"
        bag.mkdir()
        (bag / mcap.name).write_bytes(mcap.read_bytes()[:cut])
        with pytest.raises(EmptyBagError) as e:
            open_bag(bag)
        assert "no messages" in _one_line(str(e.value))


def _corrupt(data: bytes, at: int) -> bytes:
    b = bytearray(data)
    b[at] ^= 0xFF
    return bytes(b)


@pytest.mark.parametrize("compression", ["none", "lz4"])
def test_corrupt_chunk_is_skipped_or_stops_the_read_as_asked(tmp_path, compression):
    src = tmp_path / "src"
    sent = _bag(src, compression)
    mcap = src / "src_0.mcap"
    starts, ends = _chunk_starts(mcap), _chunk_ends(mcap)
    bad = _corrupt(mcap.read_bytes(), (starts[2] + ends[2]) // 2)  # inside chunk 2's data
    mcap.write_bytes(bad)
    msgs, rep = _read(src)
    assert msgs == sent[:2 * PER_CHUNK] + sent[3 * PER_CHUNK:]  # everything else, exactly
    assert not rep.complete and rep.finished and rep.damage_offset is None  # skipped, not stopped
    line = _one_line(rep.summary())
    assert line.startswith(f"{src}: read {len(msgs)} messages: corrupt chunk")
    assert f"corrupt chunk at byte offset {starts[2]} of src_0.mcap" in line
    assert f"skipped, its {PER_CHUNK} messages are lost" in line
    assert ("CRC mismatch" in line) or ("lz4 decompression failed" in line)
    msgs, rep = _read(src, on_corrupt_chunk="stop")
    assert msgs == sent[:2 * PER_CHUNK] and rep.damage_offset == starts[2]
    line = _one_line(rep.summary())
    assert f"read {2 * PER_CHUNK} messages up to byte offset {starts[2]} of src_0.mcap" in line
    assert "reading stopped there" in line and not rep.complete


def test_corrupt_chunk_in_an_unindexed_file_is_skipped_by_the_scan(tmp_path):
    src = tmp_path / "src"
    sent = _bag(src)
    mcap = src / "src_0.mcap"
    starts, ends = _chunk_starts(mcap), _chunk_ends(mcap)
    data = _corrupt(mcap.read_bytes(), (starts[1] + ends[1]) // 2)[:ends[5] + 10]
    bag = tmp_path / "bag"
    bag.mkdir()
    (bag / mcap.name).write_bytes(data)
    msgs, rep = _read(bag)
    assert msgs == sent[:PER_CHUNK] + sent[2 * PER_CHUNK:6 * PER_CHUNK]
    line = _one_line(rep.summary())
    assert f"corrupt chunk at byte offset {starts[1]} of src_0.mcap (CRC mismatch): skipped, " \
           f"its {PER_CHUNK} messages are lost" in line
    assert "truncated" in line and not rep.complete
    # cut at a record boundary (no partial record): still said, after the skipped chunk
    (bag / mcap.name).write_bytes(data[:starts[5]])
    msgs, rep = _read(bag)
    assert msgs == sent[:PER_CHUNK] + sent[2 * PER_CHUNK:5 * PER_CHUNK]
    line = _one_line(rep.summary())
    assert line.index("corrupt chunk") < line.index(f"ends at byte {starts[5]} without a footer")
    assert rep.damage_offset == starts[5]


def test_random_damage_never_yields_a_wrong_message_or_an_unexplained_error(tmp_path):
    """Fuzz: flipped bytes and cuts anywhere. Any outcome is a BagError or a report."""
    src = tmp_path / "src"
    sent = _bag(src)
    original = set(sent)
    data = (src / "src_0.mcap").read_bytes()
    rng = random.Random(7)
    spots = [("flip", rng.randrange(len(data))) for _ in range(60)]
    spots += [("cut", rng.randrange(len(data))) for _ in range(25)]
    outcomes = {"error": 0, "complete": 0, "partial": 0}
    for k, (kind, at) in enumerate(spots):
        bag = tmp_path / f"d{k}"
        shutil.copytree(src, bag)
        f = bag / "src_0.mcap"
        f.write_bytes(_corrupt(data, at) if kind == "flip" else data[:at])
        try:
            msgs, rep = _read(bag)
        except BagError as e:
            _one_line(str(e))
            outcomes["error"] += 1
            continue
        assert set(msgs) <= original, (kind, at)  # nothing damaged is ever returned
        assert [m[1] for m in msgs] == sorted(m[1] for m in msgs)
        _one_line(rep.summary())
        if rep.complete:
            assert msgs == sent, (kind, at)  # "complete" is never said of a partial read
            outcomes["complete"] += 1
        else:
            outcomes["partial"] += 1
    assert outcomes["partial"] > 10  # the fuzz did hit the data


def test_missing_metadata_yaml_is_rebuilt_and_repair_writes_it(tmp_path):
    bag = tmp_path / "bag"
    sent = _bag(bag)
    (bag / "metadata.yaml").unlink()
    msgs, rep = _read(bag)
    assert msgs == sent  # nothing lost: the MCAP is whole and indexed
    assert rep.complete and rep.metadata == "rebuilt from the storage files"
    assert _one_line(rep.problem) == ("metadata.yaml is missing: topics rebuilt from the MCAP "
                                      "file(s) (repair_bag writes it)")
    with open_bag(bag) as b:  # QoS comes back from the MCAP channel metadata
        assert b.topics["/s"].qos == profile("latched")
    meta = rebuild_metadata(bag)["rosbag2_bagfile_information"]
    assert meta["message_count"] == len(sent) and meta["relative_file_paths"] == ["bag_0.mcap"]
    report = repair_bag(bag)
    assert report.complete and report.messages == len(sent)
    assert not (bag / "bag_0.mcap.damaged").exists()  # an indexed file is not rewritten
    with Reader(bag) as r:  # other tools open it again, with the QoS
        assert r.message_count == len(sent)
        qos = {c.topic: c.ext.offered_qos_profiles[0] for c in r.connections}
        assert qos["/s"].durability.name == "TRANSIENT_LOCAL" and qos["/v"].depth == 20
    msgs, rep = _read(bag)
    assert msgs == sent and rep.complete and rep.problem is None  # a lossless repair: clean


def test_unreadable_metadata_yaml_falls_back_to_the_mcap(tmp_path):
    bag = tmp_path / "bag"
    sent = _bag(bag)
    (bag / "metadata.yaml").write_text("rosbag2_bagfile_information: [unclosed\n")
    msgs, rep = _read(bag)
    assert msgs == sent and rep.complete
    assert "metadata.yaml: not valid YAML at line" in _one_line(rep.problem)
    (bag / "metadata.yaml").write_text("just: a mapping\n")
    msgs, rep = _read(bag)
    assert msgs == sent and "not rosbag2 metadata" in _one_line(rep.problem)


def test_metadata_listing_a_missing_file_is_a_one_line_error(tmp_path):
    bag = tmp_path / "bag"
    _bag(bag)
    (bag / "bag_0.mcap").rename(tmp_path / "elsewhere.mcap")
    (bag / "unrelated.txt").write_text("x")
    with pytest.raises(BagDamagedError) as e:
        open_bag(bag)
    assert _one_line(str(e.value)).endswith("metadata.yaml lists bag_0.mcap, which is missing")


def test_empty_bags_say_no_messages(tmp_path):
    with BagWriter(tmp_path / "topics_only") as w:  # closed cleanly, but nothing recorded
        w.add_topic("/v", "std_msgs/msg/Float64")
    w = BagWriter(tmp_path / "killed_early").open()  # killed before the first flush
    shutil.copytree(tmp_path / "killed_early", tmp_path / "snapshot")
    w.close()
    rb = Writer(tmp_path / "rosbags_empty", version=9, storage_plugin=StoragePlugin.SQLITE3)
    with rb:
        rb.add_connection("/v", "std_msgs/msg/Float64", typestore=TS)
    for name in ("topics_only", "snapshot", "rosbags_empty"):
        with pytest.raises(EmptyBagError) as e:
            open_bag(tmp_path / name)
        assert "the bag has no messages" in _one_line(str(e.value)), name


def test_rosbags_writer_killed_before_close_recovers_and_repairs(tmp_path):
    """The case measured in the issue: rosbags' McapWriter killed before close()."""
    Arr = TS.types["std_msgs/msg/Float64MultiArray"]
    Lay = TS.types["std_msgs/msg/MultiArrayLayout"]
    w = Writer(tmp_path / "rb", version=9, storage_plugin=StoragePlugin.MCAP)
    w.open()
    c = w.add_connection("/sig", "std_msgs/msg/Float64MultiArray", typestore=TS,
                         offered_qos_profiles=[profile("signals").to_rosbags()])
    for i in range(300):
        msg = Arr(layout=Lay(dim=[], data_offset=0), data=np.full(5000, float(i)))
        w.write(c, 10**9 + i * 5 * 10**7, TS.serialize_cdr(msg, c.msgtype))
    w.storage.bio.flush()  # what a SIGKILL leaves: the bytes written so far, no metadata.yaml
    shutil.copytree(tmp_path / "rb", tmp_path / "killed")
    w.close()
    assert sorted(p.name for p in (tmp_path / "killed").iterdir()) == ["rb.mcap"]
    with open_bag(tmp_path / "rb") as b:  # the closed bag: where its chunks end
        assert b.message_count == 300
    stream = read_messages(tmp_path / "killed")
    values = [m.decoded.data[0] for m in stream]
    rep = stream.report
    n = len(values)
    # every whole chunk (1 MiB each, ~26 messages) is back; the pending one is lost
    assert 250 < n < 300 and values == [float(i) for i in range(n)]
    assert not rep.complete and "incomplete" in _one_line(rep.summary())
    report = repair_bag(tmp_path / "killed")
    assert report.messages == n and not report.complete
    assert (tmp_path / "killed/rb.mcap.damaged").exists()
    with Reader(tmp_path / "killed") as r:  # rosbags opens the repaired bag
        assert r.message_count == n
        assert r.connections[0].ext.offered_qos_profiles[0].depth == profile("signals").depth
        got = [TS.deserialize_cdr(d, c.msgtype).data[0] for c, _, d in r.messages()]
    assert got == values
    with open_bag(tmp_path / "killed") as b:  # and says the bag lost messages before repair
        assert len(list(b)) == n
        assert not b.report.complete and "repaired bag" in _one_line(b.report.problem)


def test_repair_to_a_new_bag_leaves_the_original_untouched(tmp_path):
    src = tmp_path / "src"
    sent = _bag(src)
    mcap = src / "src_0.mcap"
    ends = _chunk_ends(mcap)
    mcap.write_bytes(mcap.read_bytes()[:ends[3] + 7])
    (src / "metadata.yaml").unlink()
    before = mcap.read_bytes()
    report = repair_bag(src, output=tmp_path / "fixed")
    assert report.messages == 4 * PER_CHUNK and not report.complete
    assert mcap.read_bytes() == before and not (src / "metadata.yaml").exists()
    with Reader(tmp_path / "fixed") as r:
        assert [bytes(d) for _, _, d in r.messages()] == [m[2] for m in sent[:4 * PER_CHUNK]]
    meta = yaml.safe_load((tmp_path / "fixed/metadata.yaml").read_text())
    custom = meta["rosbag2_bagfile_information"]["custom_data"]
    assert custom["rotor_twin.state"] == "repaired"
    assert custom["rotor_twin.repair_lossless"] == "false"
    assert "truncated" in custom["rotor_twin.repair"]


def _sqlite_bag(path: Path, n: int = 3000) -> list[tuple[str, int, bytes]]:
    out = []
    with Writer(path, version=9, storage_plugin=StoragePlugin.SQLITE3) as w:
        c = w.add_connection("/v", "std_msgs/msg/Float64", typestore=TS,
                             offered_qos_profiles=[profile("sensor").to_rosbags()])
        for i in range(n):
            raw = bytes(TS.serialize_cdr(Float64(data=float(i)), c.msgtype))
            w.write(c, 10**9 + 10**6 * i, raw)
            out.append(("/v", 10**9 + 10**6 * i, raw))
    return out


def test_damaged_sqlite3_bags_are_salvaged_row_by_row(tmp_path):
    src = tmp_path / "src"
    sent = _sqlite_bag(src)
    db = src / "src.db3"
    data = db.read_bytes()
    # truncated (a recorder killed while SQLite was extending the file)
    cut = tmp_path / "cut"
    shutil.copytree(src, cut)
    (cut / "src.db3").write_bytes(data[:len(data) // 2])
    msgs, rep = _read(cut)
    assert 0 < len(msgs) < len(sent) and msgs == sent[:len(msgs)]  # an exact prefix
    line = _one_line(rep.summary())
    assert "src.db3: the SQLite3 database is damaged (database disk image is malformed)" in line
    assert "reading stopped at the last damage" in line and not rep.complete
    # a page overwritten in the middle: the rows after it are found again
    mid = tmp_path / "mid"
    shutil.copytree(src, mid)
    bad = bytearray(data)
    bad[len(data) // 2:len(data) // 2 + 4096] = b"\x55" * 4096
    (mid / "src.db3").write_bytes(bytes(bad))
    msgs, rep = _read(mid)
    assert set(msgs) <= set(sent) and len(msgs) > len(sent) // 2
    assert msgs[-1] == sent[-1]  # reading went on past the damage
    assert "damaged region(s) skipped" in _one_line(rep.summary())
    # repair writes what was salvaged into a new indexed MCAP bag; in place it refuses
    with pytest.raises(UnsupportedBagError, match="pass output="):
        repair_bag(mid)
    report = repair_bag(mid, output=tmp_path / "fixed")
    assert report.messages == len(msgs)
    with Reader(tmp_path / "fixed") as r:
        assert [bytes(d) for _, _, d in r.messages()] == [m[2] for m in msgs]


def test_an_unclosed_sqlite3_bag_includes_the_rows_of_its_write_ahead_log(tmp_path):
    import sqlite3

    sent = _sqlite_bag(tmp_path / "wal", n=100)
    con = sqlite3.connect(tmp_path / "wal/wal.db3")
    try:  # a recorder in WAL mode, killed before the log was checkpointed into the database
        assert con.execute("PRAGMA journal_mode=WAL").fetchone() == ("wal",)
        con.execute("PRAGMA wal_autocheckpoint=0")
        for _topic, t, raw in sent[:40]:
            con.execute("INSERT INTO messages(topic_id, timestamp, data) VALUES (1, ?, ?)",
                        (t + 10**9, raw))
        con.commit()
        shutil.copytree(tmp_path / "wal", tmp_path / "killed")
    finally:
        con.close()
    msgs, rep = _read(tmp_path / "killed")
    assert msgs == sent + [(tp, t + 10**9, raw) for tp, t, raw in sent[:40]]
    assert not rep.complete
    assert "the recorder did not close the database (a write-ahead log was left" in \
        _one_line(rep.summary())

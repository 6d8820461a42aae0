"""Reader: bags of other writers (rosbags MCAP/SQLite3, v8/v9, compression), topics, types."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from rosbags.rosbag2 import CompressionFormat, CompressionMode, StoragePlugin, Writer
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from rotor_twin.bag import (
    BagNotFoundError,
    BagTopicError,
    BagWriter,
    EmptyBagError,
    NotABagError,
    UnknownMessageTypeError,
    bag_summary,
    jazzy_typestore,
    open_bag,
    read_messages,
)
from rotor_twin_msgs_py import QosSpec, profile

TS = jazzy_typestore()
String = TS.types["std_msgs/msg/String"]
Float64 = TS.types["std_msgs/msg/Float64"]


def _rosbags_bag(path: Path, version: int, storage: StoragePlugin,
                 compression: CompressionMode | None = None, n: int = 30) -> None:
    """A bag as another rosbag2 writer makes it: two topics, interleaved, QoS recorded."""
    w = Writer(path, version=version, storage_plugin=storage)
    if compression is not None:
        w.set_compression(compression, CompressionFormat.ZSTD)
    with w:
        cs = w.add_connection("/text", "std_msgs/msg/String", typestore=TS,
                              offered_qos_profiles=[profile("latched").to_rosbags()])
        cf = w.add_connection("/value", "std_msgs/msg/Float64", typestore=TS,
                              offered_qos_profiles=[profile("clock").to_rosbags()])
        for i in range(n):
            t = 5_000_000_000 + i * 10_000_000
            w.write(cf, t, bytes(TS.serialize_cdr(Float64(data=i * 0.5), cf.msgtype)))
            if i % 3 == 0:
                w.write(cs, t + 1, bytes(TS.serialize_cdr(String(data=f"s{i}"), cs.msgtype)))


@pytest.mark.parametrize("version", [8, 9])
@pytest.mark.parametrize("storage", [StoragePlugin.MCAP, StoragePlugin.SQLITE3])
def test_bags_written_by_rosbags_read_decode_and_keep_their_qos(tmp_path, version, storage):
    bag = tmp_path / "other"
    _rosbags_bag(bag, version, storage)
    with open_bag(bag) as b:
        assert b.storage == storage.name.lower()
        assert set(b.topics) == {"/text", "/value"}
        assert b.topics["/value"].message_count == 30 and b.topics["/text"].message_count == 10
        assert b.topics["/text"].qos == QosSpec("reliable", "transient_local", 1)
        assert b.topics["/value"].qos.reliability == "best_effort"
        assert b.start_ns == 5_000_000_000 and b.end_ns == 5_000_000_000 + 29 * 10_000_000
        msgs = list(b)
        rep = b.report
    assert rep.complete and rep.problem is None and rep.finished and rep.messages == 40
    assert rep.topics == {"/text": 10, "/value": 30}
    stamps = [m.timestamp_ns for m in msgs]
    assert stamps == sorted(stamps)  # log-time order across topics
    assert [m.decoded.data for m in msgs if m.topic == "/value"] == [i * 0.5 for i in range(30)]
    assert ([m.decoded.data for m in msgs if m.topic == "/text"]
            == [f"s{i}" for i in range(0, 30, 3)])


@pytest.mark.parametrize("mode", [CompressionMode.STORAGE, CompressionMode.MESSAGE,
                                  CompressionMode.FILE])
def test_zstd_compressed_rosbags_mcap_bags_read(tmp_path, mode):
    bag = tmp_path / "z"
    _rosbags_bag(bag, 9, StoragePlugin.MCAP, compression=mode)
    with open_bag(bag) as b:
        vals = [m.decoded.data for m in b.messages(["/value"])]
        assert b.report.complete and b.report.problem is None
    assert vals == [i * 0.5 for i in range(30)]


def test_topic_filter_time_window_and_passes(tmp_path):
    bag = tmp_path / "b"
    _rosbags_bag(bag, 9, StoragePlugin.MCAP)
    with open_bag(bag, topics=["/text"]) as b:
        assert {m.topic for m in b} == {"/text"}
        t0 = b.start_ns
        win = list(b.messages(["/value"], start_ns=t0 + 50_000_000, stop_ns=t0 + 100_000_000))
        assert [m.decoded.data for m in win] == [2.5, 3.0, 3.5, 4.0, 4.5]
        assert b.report.messages == 5  # the report counts the current pass
        assert len(list(b)) == 10 and b.report.messages == 10  # a second pass
    with pytest.raises(BagTopicError, match=r"/nope not in the bag \(topics: /text, /value\)"):
        open_bag(bag, topics=["/nope"])


def test_read_messages_stream_reports_as_it_goes_and_bag_summary(tmp_path):
    bag = tmp_path / "b"
    _rosbags_bag(bag, 9, StoragePlugin.SQLITE3)
    stream = read_messages(bag)
    first = next(stream)
    assert stream.report.messages == 1 and not stream.report.finished
    assert first.decoded.data == 0.0
    rest = list(stream)
    assert len(rest) == 39 and stream.report.finished and stream.report.complete
    assert "complete" in stream.report.summary()
    line = bag_summary(bag)
    assert line.startswith("40 messages on 2 topics over 0.290 s, sqlite3") and "\n" not in line


def _custom_type_bag(path: Path, with_definition: bool) -> bytes:
    """Topic /probe of a non-standard type (with or without its definition) and /ok."""
    msgdef = "float64 gap\nstring label\n"
    store = get_typestore(Stores.EMPTY)
    store.register(get_types_from_msg(msgdef, "rig_msgs/msg/Probe"))
    Probe = store.types["rig_msgs/msg/Probe"]
    raw = bytes(store.serialize_cdr(Probe(gap=1.25e-4, label="DE"), "rig_msgs/msg/Probe"))
    with BagWriter(path) as w:
        w.add_topic("/probe", "rig_msgs/msg/Probe", profile("sensor"),
                    msgdef=msgdef if with_definition else "")
        w.add_topic("/ok", "std_msgs/msg/String")
        for i in range(5):
            w.write("/probe", 10 * i, raw)
            w.write_msg("/ok", 10 * i + 1, String(data=str(i)))
    return raw


def test_a_non_standard_type_decodes_from_the_definition_embedded_in_the_bag(tmp_path):
    raw = _custom_type_bag(tmp_path / "b", with_definition=True)
    with open_bag(tmp_path / "b", topics=["/probe"]) as b:
        msgs = list(b)
    assert [m.raw for m in msgs] == [raw] * 5
    assert msgs[0].decoded.gap == 1.25e-4 and msgs[0].decoded.label == "DE"


def test_unknown_type_is_an_error_only_for_the_topic_that_needs_it(tmp_path):
    _custom_type_bag(tmp_path / "b", with_definition=False)
    with pytest.raises(UnknownMessageTypeError) as e:
        open_bag(tmp_path / "b", topics=["/probe"])
    assert str(e.value) == ("topic /probe: message type rig_msgs/msg/Probe is not a ROS 2 Jazzy "
                            "standard type and the bag carries no definition for it")
    with open_bag(tmp_path / "b") as b:  # the other topic is fine, raw bytes of both are there
        msgs = list(b)
        assert b.report.complete
    assert [m.decoded.data for m in msgs if m.topic == "/ok"] == ["0", "1", "2", "3", "4"]
    probe = [m for m in msgs if m.topic == "/probe"]
    assert len(probe) == 5 and probe[0].raw
    with pytest.raises(UnknownMessageTypeError, match="rig_msgs/msg/Probe"):
        _ = probe[0].decoded


def test_paths_that_are_not_bags_give_one_line_errors(tmp_path):
    (tmp_path / "empty_dir").mkdir()
    (tmp_path / "notes.txt").write_text("hello\nworld\n")
    (tmp_path / "fake.mcap").write_bytes(b"PK\x03\x04 not an mcap at all")
    (tmp_path / "zero.mcap").write_bytes(b"")
    (tmp_path / "textdir").mkdir()
    (tmp_path / "textdir/readme.md").write_text("# no bag here")
    cases = [
        (tmp_path / "missing", BagNotFoundError, "no such file or directory"),
        (tmp_path / "empty_dir", NotABagError, "not a rosbag2 bag"),
        (tmp_path / "textdir", NotABagError, "no metadata.yaml and no .mcap or .db3"),
        (tmp_path / "notes.txt", NotABagError, "not a bag"),
        (tmp_path / "fake.mcap", NotABagError, "not an MCAP file"),
        (tmp_path / "zero.mcap", EmptyBagError, "no messages"),
    ]
    for path, exc, text in cases:
        with pytest.raises(exc) as e:
            open_bag(path)
        msg = str(e.value)
        assert text in msg and str(path) in msg and "\n" not in msg, msg


def test_our_bag_opened_as_a_single_mcap_file(tmp_path):
    with BagWriter(tmp_path / "b") as w:
        w.add_topic("/x", "std_msgs/msg/Float64", QosSpec("reliable", "volatile", 7))
        for i in range(20):
            w.write_msg("/x", 3 + i, Float64(data=float(i)))
    with open_bag(tmp_path / "b" / "b_0.mcap") as b:
        assert b.topics["/x"].qos == QosSpec("reliable", "volatile", 7)
        assert np.array_equal([m.decoded.data for m in b], np.arange(20.0))
        assert b.report.complete and b.report.problem is None

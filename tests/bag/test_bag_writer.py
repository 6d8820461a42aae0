"""BagWriter: rosbag2 MCAP bags other tools read, QoS recorded, loss on SIGKILL bounded."""
from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import textwrap
import threading
import time
from pathlib import Path

import numpy as np
import pytest
import yaml
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.rosbag2 import Reader

from rotor_twin.bag import BagTopicError, BagWriter, BagWriterError, jazzy_typestore, open_bag
from rotor_twin_msgs_py import (
    CLOCK,
    JOINT_STATES,
    SCENARIO,
    SIGNALS,
    SignalBlock,
    block_to_rosbags,
    msg_to_block,
    profile,
)

TS = jazzy_typestore()
REPO = Path(__file__).resolve().parents[2]


def _block(k: int, n: int = 50) -> SignalBlock:
    t = k * n * 1e-3 + 1e-3 * np.arange(n)
    y = np.column_stack([np.sin(t + k), np.cos(3 * t), t * k])
    return SignalBlock(t=t, y=y, names=("x_B", "y_B", "Fx_B"), units=("m", "m", "N"), dt=1e-3)


def _write_twin_bag(path: Path, n: int = 40, **kw) -> dict[str, list]:
    """A bag with the contract's topics; returns what was written per topic."""
    String = TS.types["std_msgs/msg/String"]
    JointState = TS.types["sensor_msgs/msg/JointState"]
    Header = TS.types["std_msgs/msg/Header"]
    Time = TS.types["builtin_interfaces/msg/Time"]
    Clock = TS.types["rosgraph_msgs/msg/Clock"]
    sent: dict[str, list] = {SIGNALS.name: [], JOINT_STATES.name: [], SCENARIO.name: [],
                             CLOCK.name: []}
    with BagWriter(path, **kw) as w:
        hs = w.add_topic(SIGNALS.name, SIGNALS.msgtype, profile(SIGNALS.qos))
        hj = w.add_topic(JOINT_STATES.name, JOINT_STATES.msgtype, profile(JOINT_STATES.qos))
        w.add_topic(SCENARIO.name, SCENARIO.msgtype, profile(SCENARIO.qos))
        hc = w.add_topic(CLOCK.name, CLOCK.msgtype, profile(CLOCK.qos))
        w.write_msg(SCENARIO.name, 0, String(data='{"model": "x"}'))
        sent[SCENARIO.name].append('{"model": "x"}')
        for k in range(n):
            ts = 1_000_000 + k * 50_000_000
            blk = _block(k)
            w.write_msg(hs, ts, block_to_rosbags(blk, TS))
            sent[SIGNALS.name].append(blk)
            js = JointState(header=Header(stamp=Time(sec=k, nanosec=7), frame_id="rotor_twin"),
                            name=["B"], position=np.array([float(k)]),
                            velocity=np.array([2.0 * k]), effort=np.array([-1.0]))
            w.write_msg(hj, ts + 1, js)
            sent[JOINT_STATES.name].append(float(k))
            raw = bytes(TS.serialize_cdr(Clock(clock=Time(sec=k, nanosec=0)), CLOCK.msgtype))
            w.write(hc, ts + 2, raw)
            sent[CLOCK.name].append(raw)
    return sent


def test_clean_close_is_a_complete_rosbag2_bag_that_rosbags_and_mcap_decode(tmp_path):
    bag = tmp_path / "run"
    sent = _write_twin_bag(bag, n=40, flush_period_s=0.5)
    files = sorted(p.name for p in bag.iterdir())
    assert files == ["metadata.yaml", "run_0.mcap"]

    meta = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert meta["version"] == 9 and meta["storage_identifier"] == "mcap"
    assert meta["message_count"] == 1 + 3 * 40
    assert meta["custom_data"]["rotor_twin.state"] == "complete"
    by_name = {t["topic_metadata"]["name"]: t for t in meta["topics_with_message_count"]}
    assert by_name[SIGNALS.name]["message_count"] == 40
    assert (by_name[SCENARIO.name]["topic_metadata"]["offered_qos_profiles"][0]["durability"]
            == "transient_local")
    assert (by_name[SIGNALS.name]["topic_metadata"]["type_description_hash"]
            == TS.hash_rihs01(SIGNALS.msgtype))

    # rosbags: QoS as in the contract, every value back
    with Reader(bag) as r:
        conns = {c.topic: c for c in r.connections}
        assert conns[CLOCK.name].ext.offered_qos_profiles[0].reliability.name == "BEST_EFFORT"
        assert conns[SIGNALS.name].ext.offered_qos_profiles[0].depth == profile("signals").depth
        got: dict[str, list] = {k: [] for k in sent}
        for c, _t, raw in r.messages():
            got[c.topic].append(TS.deserialize_cdr(raw, c.msgtype) if c.topic != CLOCK.name
                                else bytes(raw))
    for a, b in zip(sent[SIGNALS.name], got[SIGNALS.name], strict=True):
        blk = msg_to_block(b)
        np.testing.assert_array_equal(blk.y, a.y)
        assert blk.names == a.names and blk.dt == a.dt
    assert [m.position[0] for m in got[JOINT_STATES.name]] == sent[JOINT_STATES.name]
    assert got[CLOCK.name] == sent[CLOCK.name]  # raw bytes stored byte for byte
    assert got[SCENARIO.name][0].data == sent[SCENARIO.name][0]

    # mcap + mcap_ros2: indexed (summary, chunk indexes), CRCs valid, schemas decode
    with open(bag / "run_0.mcap", "rb") as f:
        rd = make_reader(f, validate_crcs=True, decoder_factories=[DecoderFactory()])
        summary = rd.get_summary()
        assert summary is not None and summary.statistics.message_count == 121
        assert len(summary.chunk_indexes) >= 1
        assert {s.encoding for s in summary.schemas.values()} == {"ros2msg"}
        assert {c.message_encoding for c in summary.channels.values()} == {"cdr"}
        decoded = {k: [] for k in sent}
        for _schema, ch, _msg, obj in rd.iter_decoded_messages():
            decoded[ch.topic].append(obj)
    assert [list(m.data) for m in decoded[SIGNALS.name]][:3] == \
        [list(np.column_stack([b.t, b.y]).ravel()) for b in sent[SIGNALS.name][:3]]
    assert [m.position[0] for m in decoded[JOINT_STATES.name]] == sent[JOINT_STATES.name]
    assert decoded[JOINT_STATES.name][5].header.frame_id == "rotor_twin"
    assert [m.clock.sec for m in decoded[CLOCK.name]] == list(range(40))

    # and our reader says it is complete
    with open_bag(bag) as b:
        assert len(list(b)) == 121
        assert b.report.complete and b.report.problem is None and b.report.finished


def test_raw_cdr_from_rclpy_is_stored_byte_identical(tmp_path):
    ser = pytest.importorskip("rclpy.serialization")
    from rotor_twin_msgs_py import block_to_rclpy

    raws = [ser.serialize_message(block_to_rclpy(_block(k, 200))) for k in range(5)]
    with BagWriter(tmp_path / "b") as w:
        h = w.add_topic(SIGNALS.name, SIGNALS.msgtype, profile("signals"))
        for k, raw in enumerate(raws):
            w.write(h, 10 + k, raw)
    with Reader(tmp_path / "b") as r:
        assert [bytes(d) for _, _, d in r.messages()] == raws
    with open_bag(tmp_path / "b") as b:
        msgs = list(b)
    assert [m.raw for m in msgs] == raws
    np.testing.assert_array_equal(msg_to_block(msgs[3].decoded).y, _block(3, 200).y)


def test_a_flushed_but_unclosed_bag_is_already_valid_for_other_tools(tmp_path):
    """The provisional footer and interim metadata.yaml: a copy taken before close() reads."""
    String = TS.types["std_msgs/msg/String"]
    w = BagWriter(tmp_path / "live", background_flush=False, flush_period_s=60).open()
    try:
        w.add_topic("/a", "std_msgs/msg/String", profile("events"))
        for i in range(12):
            w.write_msg("/a", 100 + i, String(data=f"m{i}"))
        w.flush()
        for i in range(12, 15):  # not flushed: must not appear
            w.write_msg("/a", 100 + i, String(data=f"m{i}"))
        shutil.copytree(tmp_path / "live", tmp_path / "snap")
    finally:
        w.close()
    meta = yaml.safe_load((tmp_path / "snap/metadata.yaml").read_text())
    assert meta["rosbag2_bagfile_information"]["custom_data"]["rotor_twin.state"] == "recording"
    with Reader(tmp_path / "snap") as r:
        assert [TS.deserialize_cdr(d, c.msgtype).data for c, _, d in r.messages()] == \
            [f"m{i}" for i in range(12)]
    with open(tmp_path / "snap/live_0.mcap", "rb") as f:
        rd = make_reader(f, decoder_factories=[DecoderFactory()])
        assert [m.decoded_message.data for m in rd.iter_decoded_messages()] == \
            [f"m{i}" for i in range(12)]
    with open_bag(tmp_path / "snap") as b:
        assert len(list(b)) == 12
        assert not b.report.complete and "not closed" in b.report.problem
    with open_bag(tmp_path / "live") as b:  # the closed original has all 15
        assert len(list(b)) == 15 and b.report.complete


def test_background_flush_writes_out_a_quiet_topic(tmp_path):
    String = TS.types["std_msgs/msg/String"]
    w = BagWriter(tmp_path / "q", flush_period_s=0.05).open()
    try:
        w.add_topic("/a", "std_msgs/msg/String")
        for i in range(3):
            w.write_msg("/a", i, String(data="x"))
        deadline = time.monotonic() + 5.0
        count = 0
        while time.monotonic() < deadline and count != 3:  # no write() call: the thread flushes
            time.sleep(0.02)
            meta = yaml.safe_load((tmp_path / "q/metadata.yaml").read_text())
            count = meta["rosbag2_bagfile_information"]["message_count"]
        assert count == 3
        shutil.copytree(tmp_path / "q", tmp_path / "snap")
    finally:
        w.close()
    with Reader(tmp_path / "snap") as r:
        assert sum(1 for _ in r.messages()) == 3


_CHILD = textwrap.dedent("""
    import sys, time
    from rotor_twin.bag import BagWriter, jazzy_typestore
    from rotor_twin_msgs_py import profile
    String = jazzy_typestore().types["std_msgs/msg/String"]
    w = BagWriter(sys.argv[1], flush_period_s=float(sys.argv[2])).open()
    w.add_topic("/count", "std_msgs/msg/String", profile("events"))
    period = float(sys.argv[3])
    i = 0
    while True:  # at most 1/period messages per second (a stalled process never bursts)
        w.write_msg("/count", 1_000_000_000 + i * int(period * 1e9), String(data=str(i)))
        print(i, flush=True)
        i += 1
        time.sleep(period)
""")


def test_sigkill_loses_at_most_one_flush_period(tmp_path):
    """10 messages/s, flush every 0.5 s, SIGKILL after ~3 s: <= 0.5 s + 1 message lost."""
    flush, period = 0.5, 0.1
    bag = tmp_path / "killed"
    env = dict(os.environ, PYTHONPATH=str(REPO))
    proc = subprocess.Popen([sys.executable, "-c", _CHILD, str(bag), str(flush), str(period)],
                            stdout=subprocess.PIPE, text=True, env=env)
    written = -1
    watchdog = threading.Timer(60.0, proc.kill)  # never hang the suite on a stuck child
    watchdog.start()
    try:
        assert proc.stdout is not None
        for line in proc.stdout:
            written = int(line)
            if written >= 29:  # ~3 s of data
                break
        proc.send_signal(signal.SIGKILL)
    finally:
        watchdog.cancel()
        proc.kill()
        proc.wait()
    assert written >= 29
    # rosbags opens the killed bag as it is (valid MCAP up to the last flush + interim metadata)
    with Reader(bag) as r:
        via_rosbags = [int(TS.deserialize_cdr(d, c.msgtype).data) for c, _, d in r.messages()]
    with open_bag(bag) as b:
        got = [int(m.decoded.data) for m in b]
        rep = b.report
    assert got == via_rosbags == list(range(len(got)))  # an exact prefix, nothing corrupt
    lost = written + 1 - len(got)  # messages whose write() had returned before the kill
    assert 0 <= lost <= round(flush / period) + 1, (written, len(got))
    assert not rep.complete and "\n" not in rep.summary()
    assert "not closed" in rep.problem


def test_lz4_chunks_and_many_chunks_read_back_everywhere(tmp_path):
    String = TS.types["std_msgs/msg/String"]
    with BagWriter(tmp_path / "z", compression="lz4", chunk_size=4096,
                   background_flush=False) as w:
        w.add_topic("/s", "std_msgs/msg/String")
        for i in range(500):
            w.write_msg("/s", i, String(data="abc" * 50 + str(i)))
    with open(tmp_path / "z/z_0.mcap", "rb") as f:
        rd = make_reader(f, validate_crcs=True, decoder_factories=[DecoderFactory()])
        assert len(rd.get_summary().chunk_indexes) > 5
        assert {c.compression for c in rd.get_summary().chunk_indexes} == {"lz4"}
        assert [m.decoded_message.data[150:] for m in rd.iter_decoded_messages()] == \
            [str(i) for i in range(500)]
    with Reader(tmp_path / "z") as r:
        assert r.message_count == 500
    with open_bag(tmp_path / "z") as b:
        assert [m.decoded.data[150:] for m in b] == [str(i) for i in range(500)]


def test_writer_rejects_misuse_with_one_line_errors(tmp_path):
    (tmp_path / "full").mkdir()
    (tmp_path / "full/x").write_text("x")
    errors = []
    with pytest.raises(BagWriterError, match="exists already") as e:
        BagWriter(tmp_path / "full").open()
    errors.append(e.value)
    for kw, match in [({"flush_period_s": 0}, "flush_period_s"),
                      ({"compression": "zstd"}, "compression"),
                      ({"chunk_size": 10}, "chunk_size")]:
        with pytest.raises(BagWriterError, match=match) as e:
            BagWriter(tmp_path / "new", **kw)
        errors.append(e.value)
    w = BagWriter(tmp_path / "ok")
    with pytest.raises(BagWriterError, match="not open") as e:
        w.add_topic("/a", "std_msgs/msg/String")
    errors.append(e.value)
    with w:
        w.add_topic("/a", "std_msgs/msg/String")
        assert w.add_topic("/a", "std_msgs/msg/String").name == "/a"  # idempotent
        for call, exc, match in [
            (lambda: w.add_topic("/a", "std_msgs/msg/Int32"), BagWriterError, "was added"),
            (lambda: w.add_topic("/b", "foo_msgs/msg/Bar"), BagWriterError, "unknown message"),
            (lambda: w.add_topic("b", "std_msgs/msg/String"), BagWriterError, "absolute"),
            (lambda: w.write("/nope", 0, b""), BagTopicError, "not added"),
            (lambda: w.write("/a", -1, b"\x00"), BagWriterError, "timestamp_ns"),
            (lambda: w.write("/a", 1.5, b"\x00"), BagWriterError, "integer"),
            (lambda: w.write("/a", 1, "text"), BagWriterError, "bytes"),
            (lambda: w.write_msg("/a", 1, 42), BagWriterError, "serialize"),
        ]:
            with pytest.raises(exc, match=match) as e:
                call()
            errors.append(e.value)
    with pytest.raises(BagWriterError, match="closed") as e:
        w.write("/a", 1, b"")
    errors.append(e.value)
    assert all("\n" not in str(x) and str(x) for x in errors)
    # the misuse did not spoil the bag: it is complete and (here) empty of messages
    meta = yaml.safe_load((tmp_path / "ok/metadata.yaml").read_text())
    assert meta["rosbag2_bagfile_information"]["message_count"] == 0

"""The lean MCAP message path writes the very bytes the stock mcap writer writes."""
from __future__ import annotations

import io

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap.writer import CompressionType, IndexType, Writer

from rotor_twin.bag import BagWriter, BagWriterError, open_bag
from rotor_twin.bag.mcap_records import LeanWriter
from rotor_twin_msgs_py import CLOCK, KEYPHASOR, SIGNALS, profile


def _messages(seed: int, n: int = 400) -> list[tuple[int, int, bytes, int, int]]:
    """Messages on 3 channels: sizes 0..3 kB, log times mostly rising, some out of order."""
    rng = np.random.default_rng(seed)
    t = np.cumsum(rng.integers(0, 2_000_000, n))
    swap = rng.integers(1, n, n // 20)
    t[swap] = t[swap - 1] - 5  # out-of-order log times (a late message)
    out = []
    for k in range(n):
        size = int(rng.choice([0, 7, 64, 700, 3000]))
        out.append((int(rng.integers(1, 4)), int(t[k]), rng.bytes(size),
                    int(t[k]) + int(rng.integers(0, 9)), int(rng.integers(0, 5))))
    return out


def _write(cls, msgs, compression, chunk_size, batched: bool) -> bytes:
    buf = io.BytesIO()
    w = cls(buf, chunk_size=chunk_size, compression=compression, index_types=IndexType.ALL,
            repeat_channels=True, repeat_schemas=True, use_chunking=True, use_statistics=True,
            use_summary_offsets=True, enable_crcs=True)
    w.start(profile="ros2", library="test")
    sid = w.register_schema(name="std_msgs/msg/String", encoding="ros2msg", data=b"string data")
    for c in range(3):
        w.register_channel(topic=f"/c{c}", message_encoding="cdr", schema_id=sid)
    half = len(msgs) // 2
    if batched:
        assert w.add_messages(msgs[:half]) == half
    else:
        for m in msgs[:half]:
            w.add_message(*m)
    w.add_metadata("mid", {"k": "v"})  # a non-message record between messages
    for m in msgs[half:]:
        w.add_message(*m)
    w.finish()
    return buf.getvalue()


@pytest.mark.parametrize("compression", [CompressionType.NONE, CompressionType.LZ4])
@pytest.mark.parametrize("chunk_size", [1 << 20, 4096])
@pytest.mark.parametrize("batched", [False, True])
def test_lean_writer_output_is_byte_identical_to_the_stock_writer(compression, chunk_size,
                                                                  batched):
    msgs = _messages(seed=chunk_size + int(batched))
    stock = _write(Writer, msgs, compression, chunk_size, batched=False)
    lean = _write(LeanWriter, msgs, compression, chunk_size, batched=batched)
    assert lean == stock
    # and it is a real file: every message reads back (summary, chunk indexes, statistics)
    reader = make_reader(io.BytesIO(lean))
    summary = reader.get_summary()
    assert summary.statistics.message_count == len(msgs)
    assert summary.statistics.message_start_time == min(m[1] for m in msgs)
    if chunk_size == 4096:
        assert summary.statistics.chunk_count > 10  # the chunk-size check closed many chunks
    got = sorted((m.log_time, m.data) for _, _, m in reader.iter_messages(log_time_order=False))
    assert got == sorted((m[1], m[2]) for m in msgs)


def _twin_bag(path, batched: bool, chunk_size: int = 1 << 20):
    """The same messages through BagWriter.write one by one, or through write_many per block."""
    rng = np.random.default_rng(5)
    with BagWriter(path, flush_period_s=60.0, background_flush=False,
                   chunk_size=chunk_size) as w:
        for t in (SIGNALS, KEYPHASOR, CLOCK):
            w.add_topic(t.name, t.msgtype, profile(t.qos))
        for k in range(60):
            ts = 10 + k * 50_000_000
            block = [(SIGNALS.name, ts, rng.bytes(900)),
                     (CLOCK.name, ts, bytearray(rng.bytes(12))),
                     (KEYPHASOR.name, ts - 3, memoryview(rng.bytes(40)))]
            if batched:
                assert w.write_many(block) == 3
            else:
                for topic, ts, raw in block:
                    w.write(topic, ts, raw)
        counts = {n: w._counts[n] for n in w.topics}
        return counts, w.out_of_order


@pytest.mark.parametrize("chunk_size", [1 << 20, 8192])
def test_write_many_writes_what_write_writes(tmp_path, chunk_size):
    one = _twin_bag(tmp_path / "one" / "bag", batched=False, chunk_size=chunk_size)
    many = _twin_bag(tmp_path / "many" / "bag", batched=True, chunk_size=chunk_size)
    assert one == many and one[1] == 60  # the keyphasor 3 ns before its block's log time
    a = (tmp_path / "one/bag/bag_0.mcap").read_bytes()
    b = (tmp_path / "many/bag/bag_0.mcap").read_bytes()
    assert a == b
    with open_bag(tmp_path / "many" / "bag") as bag:
        assert bag.message_count == 180


def test_write_many_rejects_a_bad_message_and_writes_nothing_of_its_batch(tmp_path):
    with BagWriter(tmp_path / "b", background_flush=False) as w:
        w.add_topic(SIGNALS.name, SIGNALS.msgtype, profile(SIGNALS.qos))
        w.write_many([(SIGNALS.name, 1, b"\x00" * 8)])
        for bad, match in [((SIGNALS.name, 2.5, b"x"), "message 1 of 2, topic /rotor_twin/signals"),
                           ((SIGNALS.name, -1, b"x"), r"\[0, 2\*\*64\).*message 1 of 2"),
                           ((SIGNALS.name, 3, "text"), "bytes.*message 1 of 2")]:
            with pytest.raises(BagWriterError, match=match) as e:
                w.write_many([(SIGNALS.name, 2, b"\x01" * 8), bad])
            assert "\n" not in str(e.value)
        assert w.message_count == 1
    with open_bag(tmp_path / "b") as bag:
        assert bag.message_count == 1

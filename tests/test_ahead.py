"""The model computed ahead in a second thread: same items, same order, errors where they arose."""
from __future__ import annotations

import threading
import time

import numpy as np
import pytest

from rosgraph import ROOT
from rotor_twin.ahead import ahead


def _threads() -> set[str]:
    return {t.name for t in threading.enumerate()}


def test_items_come_in_order_and_are_the_same_objects():
    items = [object() for _ in range(50)]
    got = list(ahead(iter(items), 2))
    assert len(got) == 50 and all(a is b for a, b in zip(got, items))


def test_the_iterator_runs_in_another_thread():
    names = []

    def gen():
        for i in range(3):
            names.append(threading.current_thread().name)
            yield i

    assert list(ahead(gen(), 1, name="probe-ahead")) == [0, 1, 2]
    assert names == ["probe-ahead"] * 3
    assert "probe-ahead" not in _threads()  # joined when the iterator ran out


def test_an_error_of_the_iterator_is_raised_after_the_items_before_it():
    def gen():
        yield 1
        yield 2
        raise ZeroDivisionError("block 3")

    got = []
    with pytest.raises(ZeroDivisionError, match="block 3"):
        for x in ahead(gen(), 2):
            got.append(x)
    assert got == [1, 2]


def test_stopping_early_stops_the_thread_within_depth_items():
    made = []

    def gen():
        for i in range(1000):
            made.append(i)
            yield i

    it = ahead(gen(), 2, name="early-stop-ahead")
    assert [next(it) for _ in range(3)] == [0, 1, 2]
    time.sleep(0.2)  # let it fill its queue: it must then wait, not run on
    it.close()
    assert "early-stop-ahead" not in _threads()
    assert len(made) <= 3 + 2 + 1  # consumed, queued, and the one that found the queue full


def test_an_error_of_the_consumer_stops_the_thread():
    def gen():
        i = 0
        while True:
            i += 1
            yield i

    with pytest.raises(RuntimeError, match="consumer"):
        for x in ahead(gen(), 2, name="consumer-error-ahead"):
            if x == 5:
                raise RuntimeError("consumer")
    assert "consumer-error-ahead" not in _threads()


def test_depth_must_be_positive():
    with pytest.raises(ValueError, match="depth: must be >= 1"):
        next(ahead(iter([1]), 0))


def _messages(path):
    from rotor_twin.bag.reader import read_messages

    return [(m.topic, m.timestamp_ns, bytes(m.raw)) for m in read_messages(path)]


@pytest.mark.parametrize("scenario", ["gear_pair_chaos.yaml", "spiral_bevel_chaotic.yaml"])
def test_simulate_writes_the_same_messages_with_the_model_thread_as_without(tmp_path, scenario):
    from rotor_twin.config import load_scenario
    from rotor_twin.offline import simulate_to_bag

    sc = load_scenario(ROOT / "config" / scenario)
    ra = simulate_to_bag(sc, tmp_path / "ahead", 1.5, ahead_blocks=2)
    rs = simulate_to_bag(sc, tmp_path / "seq", 1.5, ahead_blocks=0)
    a, s = _messages(tmp_path / "ahead"), _messages(tmp_path / "seq")
    assert (ra.samples, ra.messages) == (rs.samples, rs.messages)
    assert ra.samples == round(1.5 * sc.simulation.sample_rate) and ra.messages == len(a)
    assert len(a) == len(s) and a == s
    assert {t for t, _, _ in a} >= {"/rotor_twin/signals", "/clock", "/rotor_twin/keyphasor"}


def test_divergence_in_the_model_thread_is_raised_and_the_bag_stays_readable(tmp_path):
    from rotor_twin.bag.reader import read_messages
    from rotor_twin.config import load_scenario
    from rotor_twin.models.base import DivergenceError
    from rotor_twin.offline import simulate_to_bag
    from rotor_twin_msgs_py.blocks import msg_to_block

    sc = load_scenario(ROOT / "tests" / "scenarios" / "diverging.yaml")
    with pytest.raises(DivergenceError, match="diverged at t ="):
        simulate_to_bag(sc, tmp_path / "b", 5.0, ahead_blocks=2)
    assert not any(t.name.startswith("rotor-twin-ahead") for t in threading.enumerate())
    stream = read_messages(tmp_path / "b")
    msgs = list(stream)
    assert stream.report.finished and stream.report.complete, stream.report.summary()
    assert "/rotor_twin/scenario" in {m.topic for m in msgs}
    for m in msgs:  # whatever was written before the divergence is finite
        if m.topic == "/rotor_twin/signals":
            assert np.isfinite(msg_to_block(m.decoded).y).all()


def test_a_bad_ahead_blocks_is_refused_before_the_bag_is_made(tmp_path):
    from rotor_twin.config import load_scenario
    from rotor_twin.offline import simulate_to_bag

    sc = load_scenario(ROOT / "tests" / "scenarios" / "graph_short.yaml")
    for bad in (-1, 1.5, True):
        with pytest.raises(ValueError, match="ahead_blocks: must be an integer >= 0"):
            simulate_to_bag(sc, tmp_path / "b", 0.1, ahead_blocks=bad)
        assert not (tmp_path / "b").exists()

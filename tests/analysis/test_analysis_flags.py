"""Hysteresis/dwell flags and the bounded ring buffer."""

from __future__ import annotations

import json

import numpy as np
import pytest

from rotor_twin.analysis import AnalysisInputError, Flag, RingBuffer


def test_hysteresis_stops_flapping_on_noise():
    rng = np.random.default_rng(2)
    t = np.arange(2000) * 0.1
    level = np.where(t < 100, 0.5, 1.2)                 # a genuine step at t = 100 s
    value = level + 0.15 * rng.standard_normal(t.size)  # noise straddles the on threshold
    naive = value >= 1.0
    assert np.count_nonzero(np.diff(naive.astype(int))) > 50   # a single threshold flaps
    flag = Flag(on_threshold=1.0, off_threshold=0.7, min_dwell=1.0)
    states = flag.update_many(t, value)
    assert len(flag.transitions) == 1
    tr = flag.transitions[0]
    assert tr.state is True and 100.0 <= tr.t <= 105.0
    assert tr.t - tr.since >= 1.0
    assert not states[t < 100].any() and states[t > tr.t].all()


def test_min_dwell_rejects_short_excursions():
    flag = Flag(1.0, 0.5, min_dwell=2.0)
    ups = [flag.update(t, v) for t, v in [(0, 0.0), (1, 1.5), (2, 1.5), (2.5, 0.8), (3, 1.5),
                                         (4, 1.5), (4.9, 1.5), (5, 1.5)]]
    # 1..2.5 s qualified for 1.5 s only; then a value between the thresholds cancels it
    assert [u.state for u in ups] == [False] * 7 + [True]
    assert ups[-1].changed and ups[-1].transition.since == 3.0
    assert ups[4].pending_since == 3.0
    # switching off needs the off threshold for the dwell time too
    assert flag.update(6, 0.6).state is True            # between thresholds: stays on
    assert flag.update(7, 0.4).state is True            # pending off since 7
    assert flag.update(9, 0.4).state is False
    assert [tr.state for tr in flag.transitions] == [True, False]


def test_zero_dwell_direction_below_and_nan():
    low = Flag(on_threshold=0.2, off_threshold=0.3, min_dwell=0.0, direction="below")
    assert low.update(0, 0.25).state is False
    assert low.update(1, 0.1).state is True
    assert low.update(2, 0.25).state is True            # hysteresis band
    assert low.update(3, 0.35).state is False
    f = Flag(1.0, 0.5, min_dwell=1.0)
    f.update(0, 2.0)
    assert f.update(0.5, np.nan).pending_since is None  # no evidence cancels the pending change
    assert f.update(1.2, 2.0).state is False            # the dwell restarts at 1.2
    assert f.update(2.2, 2.0).state is True


def test_flag_errors_reset_and_json():
    with pytest.raises(AnalysisInputError, match="off_threshold"):
        Flag(1.0, 2.0)
    with pytest.raises(AnalysisInputError, match="min_dwell"):
        Flag(1.0, 0.5, min_dwell=-1)
    with pytest.raises(AnalysisInputError, match="direction"):
        Flag(1.0, 0.5, direction="up")
    f = Flag(1.0, 0.5, 0.0, name="combination_resonance")
    f.update(5.0, 2.0)
    with pytest.raises(AnalysisInputError, match="before the previous"):
        f.update(4.0, 0.0)
    d = f.to_dict()
    assert d["state"] is True and d["transitions"][0]["t"] == 5.0
    json.dumps(d, allow_nan=False)
    f.reset()
    assert f.state is False and f.transitions == [] and f.update(0.0, 0.0).state is False


def test_flag_history_is_bounded():
    f = Flag(1.0, 0.0, 0.0, max_history=10)
    for i in range(100):
        f.update(i, 2.0 if i % 2 == 0 else -1.0)
    assert len(f.transitions) == 10 and f.transitions[-1].t == 99


def test_ring_buffer_wraps_and_returns_ordered_windows():
    buf = RingBuffer(capacity=100, channels=["x", "y"])
    fs = 10.0
    storage = buf._x
    for k in range(25):                                  # 25 blocks of 7 samples = 175 > 100
        t = (k * 7 + np.arange(7)) / fs
        buf.append(t, np.column_stack([t, -t]))
        assert buf._x is storage                         # no reallocation: memory stays flat
    assert len(buf) == 100
    w = buf.last()
    assert np.all(np.diff(w.t) > 0) and w.t[-1] == pytest.approx(174 / fs)
    assert np.array_equal(w.channel("x"), w.t) and np.array_equal(w.channel("y"), -w.t)
    last5 = buf.last_seconds(0.5)
    assert last5.t.size == 6 and last5.t[0] == pytest.approx(16.9)
    assert buf.last(3).t.tolist() == pytest.approx([17.2, 17.3, 17.4])
    # a block bigger than the capacity keeps its newest rows
    t = 100.0 + np.arange(250) / fs
    buf.append(t, np.column_stack([t, t]))
    assert buf.last().t[0] == pytest.approx(t[150]) and len(buf) == 100
    json.dumps(buf.last(4).to_dict(), allow_nan=False)


def test_ring_buffer_rejects_bad_blocks():
    buf = RingBuffer(10, channels=2)
    buf.append([0.0, 1.0], [[0, 0], [1, 1]])
    with pytest.raises(AnalysisInputError, match="newest sample"):
        buf.append([1.0], [[2, 2]])
    with pytest.raises(AnalysisInputError, match="block must be"):
        buf.append([2.0, 3.0], [1.0, 2.0, 3.0])
    with pytest.raises(AnalysisInputError, match="channel"):
        buf.last().channel("z")
    buf.clear()
    assert len(buf) == 0 and buf.last_time is None
    buf.append([0.5], [3.0, 4.0])                         # one sample, (n_channels,)
    assert buf.last().data.tolist() == [[3.0, 4.0]]

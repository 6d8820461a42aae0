"""Playback timing: rate scaling, start/duration window, loop, /clock cadence, the sleep loop."""
from __future__ import annotations

import pytest

from rotor_twin.bag import (
    BagMessage,
    BagWriter,
    PlaybackError,
    PlaybackOptions,
    jazzy_typestore,
    open_bag,
    play,
    schedule,
)

S = 1_000_000_000
T0 = 50 * S  # bag start (log time of the first message)


def _msgs(n: int = 20, period_s: float = 0.1, topics=("/a", "/b")) -> list[BagMessage]:
    return [BagMessage(topics[i % len(topics)], "std_msgs/msg/String",
                       T0 + round(i * period_s * S), b"") for i in range(n)]


def _only_messages(events, limit: int | None = None) -> list:
    """The message events (the first ``limit`` of them: a loop never ends)."""
    out = []
    for e in events:
        if e.message is not None:
            out.append(e)
            if limit is not None and len(out) == limit:
                break
    return out


def test_rate_5_plays_in_a_fifth_of_the_time():
    msgs = _msgs(20)
    ev1 = _only_messages(schedule(msgs, PlaybackOptions(rate=1.0, clock_period_s=None)))
    ev5 = _only_messages(schedule(msgs, PlaybackOptions(rate=5.0, clock_period_s=None)))
    assert [e.message for e in ev5] == msgs
    assert [e.wall_offset_s for e in ev1] == pytest.approx([0.1 * i for i in range(20)])
    assert [e.wall_offset_s for e in ev5] == pytest.approx([0.02 * i for i in range(20)])
    assert [e.clock_ns for e in ev5] == [m.timestamp_ns for m in msgs]  # bag time, unscaled
    slow = _only_messages(schedule(msgs, PlaybackOptions(rate=0.5, clock_period_s=None)))
    assert slow[-1].wall_offset_s == pytest.approx(2 * 1.9)


def test_start_and_duration_select_a_window_measured_from_the_bag_start():
    msgs = _msgs(50)
    opt = PlaybackOptions(start_s=1.0, duration_s=2.0, clock_period_s=None)
    ev = _only_messages(schedule(msgs, opt))
    stamps = [e.message.timestamp_ns for e in ev]
    assert stamps == [T0 + round(i * 0.1 * S) for i in range(10, 30)]  # [1 s, 3 s)
    assert ev[0].wall_offset_s == pytest.approx(0.0)  # playing starts at the window start
    assert ev[-1].wall_offset_s == pytest.approx(1.9)
    # the bag start counts every topic, even when only one is played
    ev_b = _only_messages(schedule(msgs, PlaybackOptions(start_s=1.0, topics=("/b",),
                                                         clock_period_s=None)))
    assert {e.message.topic for e in ev_b} == {"/b"}
    assert ev_b[0].message.timestamp_ns == T0 + 11 * S // 10
    assert ev_b[0].wall_offset_s == pytest.approx(0.1)


def test_loop_restarts_after_each_pass_with_the_clock_back_at_the_start():
    msgs = _msgs(10)  # 0 .. 0.9 s
    taken = _only_messages(schedule(msgs, PlaybackOptions(loop=True, rate=2.0,
                                                          clock_period_s=None)), limit=30)
    assert [e.loop_index for e in taken] == [0] * 10 + [1] * 10 + [2] * 10
    assert [e.message for e in taken] == msgs * 3
    # a pass lasts from the window start to its last message: 0.9 s of bag time = 0.45 s wall
    walls = [e.wall_offset_s for e in taken]
    assert walls[10] == pytest.approx(0.45) and walls[20] == pytest.approx(0.9)
    assert walls == sorted(walls)
    assert taken[10].clock_ns == T0  # /clock jumps back at the restart
    # with a duration inside the bag, a pass lasts exactly the duration
    ev = schedule(_msgs(40), PlaybackOptions(loop=True, duration_s=1.0, clock_period_s=None))
    got = _only_messages(ev, limit=25)
    assert got[10].wall_offset_s == pytest.approx(1.0) and got[10].loop_index == 1
    assert got[20].wall_offset_s == pytest.approx(2.0)


def test_clock_ticks_every_period_of_bag_time_and_never_run_ahead_of_a_message():
    msgs = _msgs(5, period_s=0.1)  # 0 .. 0.4 s
    ev = list(schedule(msgs, PlaybackOptions(rate=4.0, clock_period_s=0.025)))
    ticks = [e for e in ev if e.message is None]
    # ticks at 0, 25, 50, 75 ms, ... but not where a message carries the clock itself
    assert [e.clock_ns - T0 for e in ticks] == [
        k * 25_000_000 for k in range(17) if k % 4][:len(ticks)]
    assert ticks[0].wall_offset_s == pytest.approx(0.025 / 4)
    clocks = [e.clock_ns for e in ev]
    assert clocks == sorted(clocks)  # within a pass /clock never goes back
    walls = [e.wall_offset_s for e in ev]
    assert walls == sorted(walls)
    for e in ev:
        assert e.wall_offset_s == pytest.approx((e.clock_ns - T0) / S / 4)
    assert ev[-1].message is msgs[-1]  # no tick after the last message without a duration
    # with a duration the ticks run to the end of the window
    ev = list(schedule(_msgs(40), PlaybackOptions(duration_s=0.5, clock_period_s=0.1)))
    assert ev[-1].clock_ns == T0 + 400_000_000 and ev[-1].message is not None
    ev = list(schedule(_msgs(40), PlaybackOptions(duration_s=0.55, clock_period_s=0.02)))
    assert [(e.clock_ns - T0, e.message is None) for e in ev[-3:]] == [
        (500_000_000, False), (520_000_000, True), (540_000_000, True)]
    # a window longer than the bag ends with the bag's last message
    ev = list(schedule(_msgs(5), PlaybackOptions(duration_s=10.0, clock_period_s=0.1)))
    assert ev[-1].message is not None and ev[-1].clock_ns == T0 + 400_000_000


def test_bad_options_and_empty_windows_are_one_line_errors():
    for kw, name in [({"rate": 0}, "rate"), ({"rate": -2}, "rate"), ({"rate": float("nan")},
                     "rate"), ({"start_s": -1}, "start"), ({"duration_s": 0}, "duration"),
                     ({"clock_period_s": 0}, "clock_period_s"), ({"topics": "/a"}, "topics")]:
        with pytest.raises(PlaybackError, match=f"^{name} must be") as e:
            PlaybackOptions(**kw)
        assert "\n" not in str(e.value)
    with pytest.raises(PlaybackError, match="no message from start=100 s"):
        list(schedule(_msgs(5), PlaybackOptions(start_s=100)))
    with pytest.raises(PlaybackError, match="on topics /zzz"):
        list(schedule(_msgs(5), PlaybackOptions(topics=("/zzz",))))
    with pytest.raises(PlaybackError, match="iterator can be played only once"):
        list(schedule(iter(_msgs(5)), PlaybackOptions(loop=True)))
    with pytest.raises(PlaybackError, match="no messages"):
        list(schedule([], PlaybackOptions()))
    # an iterator plays once, first message included
    ev = _only_messages(schedule(iter(_msgs(5)), PlaybackOptions(clock_period_s=None)))
    assert len(ev) == 5


def test_schedule_reads_a_bag_window_directly_and_play_sleeps_until_each_event(tmp_path):
    String = jazzy_typestore().types["std_msgs/msg/String"]
    with BagWriter(tmp_path / "b") as w:
        w.add_topic("/a", "std_msgs/msg/String")
        w.add_topic("/b", "std_msgs/msg/String")
        for i in range(30):
            w.write_msg("/a" if i % 2 else "/b", T0 + i * S // 10, String(data=str(i)))
    with open_bag(tmp_path / "b") as bag:
        opt = PlaybackOptions(rate=10.0, start_s=0.5, duration_s=1.0, loop=True,
                              clock_period_s=0.05)
        events = schedule(bag, opt)
        clock = [0.0]
        slept: list[float] = []
        published = []

        def sleep(dt: float) -> None:
            slept.append(dt)
            clock[0] += dt

        def publish(ev) -> None:
            published.append(ev)
            if len(published) == 5:
                clock[0] += 0.5  # a slow publisher: the player must catch up, not drift

        stats = play(events, publish, now=lambda: clock[0], sleep=sleep,
                     should_stop=lambda: sum(e.message is not None for e in published) >= 25)
    msgs = [e for e in published if e.message is not None]
    assert stats.stopped and len(msgs) == 25 and stats.messages == 25
    assert [int(e.message.decoded.data) for e in msgs[:12]] == list(range(5, 15)) + [5, 6]
    assert msgs[10].loop_index == 1 and msgs[10].wall_offset_s == pytest.approx(0.1)
    # the worst lateness is the event right after the stall
    assert stats.max_lag_s == pytest.approx(published[4].wall_offset_s + 0.5
                                            - published[5].wall_offset_s)
    # after the stall, events that were due are sent at once; later ones wait for their time
    assert all(dt > 0 for dt in slept)
    assert clock[0] == pytest.approx(max(0.5 + published[4].wall_offset_s,
                                         published[-1].wall_offset_s))

"""Playback timing, without ROS: when to publish each message and which /clock value to send.

The player node asks :func:`schedule` for :class:`PlaybackEvent` items and sleeps until each
``wall_offset_s`` (seconds after playback started), then publishes ``clock_ns`` on /clock and
the event's message, if any (:func:`play` does exactly that with an injectable clock).

Timing model. Bag time runs from ``t0 = bag start + start_s`` (the bag start is its first
message, on any topic, as ``ros2 bag play --start-offset`` counts). A message with log time
``t`` in the window ``[t0, t0 + duration_s)`` is due at wall offset
``k * T / rate + (t - t0) / rate`` in pass ``k`` (``k`` > 0 only with ``loop``), where the
pass length ``T`` is ``duration_s`` when the bag covers it and otherwise the time from ``t0``
to the window's last message, so a loop restarts right after its last message, as
``ros2 bag play --loop`` does (/clock jumps back to ``t0`` at each restart).
/clock ticks come every ``clock_period_s`` of bag time (so every ``clock_period_s / rate``
of wall time) from ``t0`` on, and every message event carries its own log time as the clock
value, so a subscriber using sim time never sees a message from its future.
"""
from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass
from typing import Any, Protocol, cast

from rotor_twin.bag.errors import PlaybackError
from rotor_twin.bag.interfaces import BagMessage


class _MessageSource(Protocol):
    """What :func:`schedule` reads of an open bag (:class:`~rotor_twin.bag.reader.BagReader`)."""

    start_ns: int | None
    end_ns: int | None

    def messages(self, topics: Iterable[str] | None = None, *, start_ns: int | None = None,
                 stop_ns: int | None = None) -> Iterator[BagMessage]: ...


@dataclass(frozen=True)
class PlaybackOptions:
    """What to play and how fast (the player's ``--rate --start --duration --loop --topics``).

    ``rate`` (0, 1000]: bag seconds per wall second (5 plays five times faster).
    ``start_s`` [0, inf): skip this much bag time after the first message.
    ``duration_s`` (0, inf) or None: play this much bag time (None: to the end).
    ``loop``: start again after the end, forever (the node stops on shutdown).
    ``topics``: only these topics (None: all).
    ``clock_period_s`` (0, 10] or None: bag time between /clock ticks (None: /clock only with
    each message). 0.01 s suits sim-time nodes; at rate R the wall cadence is period / R.
    """

    rate: float = 1.0
    start_s: float = 0.0
    duration_s: float | None = None
    loop: bool = False
    topics: tuple[str, ...] | None = None
    clock_period_s: float | None = 0.01

    def __post_init__(self) -> None:
        def bad(name: str, value: Any, allowed: str) -> PlaybackError:
            return PlaybackError(f"{name} must be {allowed} (got {value!r})")

        if not _finite(self.rate) or not 0 < self.rate <= 1000:
            raise bad("rate", self.rate, "in (0, 1000]")
        if not _finite(self.start_s) or self.start_s < 0:
            raise bad("start", self.start_s, "a number of seconds >= 0")
        if self.duration_s is not None and (not _finite(self.duration_s)
                                            or self.duration_s <= 0):
            raise bad("duration", self.duration_s, "a number of seconds > 0")
        if self.clock_period_s is not None and (not _finite(self.clock_period_s)
                                                or not 0 < self.clock_period_s <= 10):
            raise bad("clock_period_s", self.clock_period_s, "in (0, 10] s or None")
        if self.topics is not None:
            if isinstance(self.topics, str) or not all(isinstance(t, str) for t in self.topics):
                raise bad("topics", self.topics, "a sequence of topic names")
            object.__setattr__(self, "topics", tuple(self.topics))


def _finite(x: Any) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


@dataclass(frozen=True)
class PlaybackEvent:
    """At ``wall_offset_s`` after the start, publish /clock = ``clock_ns`` and ``message``.

    ``message`` is None for a clock tick. ``loop_index`` counts passes from 0.
    """

    wall_offset_s: float
    clock_ns: int
    message: BagMessage | None
    loop_index: int


def schedule(source: _MessageSource | Callable[[], Iterable[BagMessage]] | Sequence[BagMessage],
             options: PlaybackOptions | None = None, *,
             bag_start_ns: int | None = None) -> Iterator[PlaybackEvent]:
    """Yield the playback events of ``source`` in wall-time order (lazily: a bag streams).

    ``source`` is an open :class:`~rotor_twin.bag.reader.BagReader` (the window is then read
    directly, skipping chunks outside it), a function returning a fresh iterable of messages
    for each pass, or a sequence of messages. Messages must come in log-time order (the
    reader yields them so); an out-of-order one is published at once (offsets never go back).
    ``bag_start_ns`` defaults to the reader's first message, else to the first message seen.
    Raises :class:`~rotor_twin.bag.errors.PlaybackError` if the window holds no message.
    """
    opt = options or PlaybackOptions()
    topics = set(opt.topics) if opt.topics is not None else None
    is_reader = hasattr(source, "messages") and hasattr(source, "start_ns")
    bag_end: int | None = None
    if is_reader:
        reader = cast(_MessageSource, source)
        bag_start_ns = reader.start_ns if bag_start_ns is None else bag_start_ns
        bag_end = reader.end_ns
    elif not callable(source):
        msgs = cast("Sequence[BagMessage] | Iterator[BagMessage]", source)
        if iter(msgs) is msgs:  # an iterator: one pass only
            if opt.loop:
                raise PlaybackError("loop needs a bag, a sequence or a function returning the "
                                    "messages (an iterator can be played only once)")
            first = next(iter(msgs), None)  # (iter of an iterator is itself)
            if first is None:
                raise PlaybackError("nothing to play: the source holds no messages")
            source = msgs = [first, *msgs]
        stamps = [m.timestamp_ns for m in msgs]
        if not stamps:
            raise PlaybackError("nothing to play: the source holds no messages")
        bag_start_ns = min(stamps) if bag_start_ns is None else bag_start_ns
        bag_end = max(stamps)
    elif bag_start_ns is None:
        first = next(iter(source()), None)
        if first is None:
            raise PlaybackError("nothing to play: the source holds no messages")
        bag_start_ns = first.timestamp_ns
    if bag_start_ns is None:
        raise PlaybackError("nothing to play: the bag holds no messages")
    t0 = int(bag_start_ns) + round(opt.start_s * 1e9)
    window_ns = None if opt.duration_s is None else round(opt.duration_s * 1e9)
    stop = None if window_ns is None else t0 + window_ns
    period = None if opt.clock_period_s is None else round(opt.clock_period_s * 1e9)
    rate = float(opt.rate)
    base_s = 0.0
    k = 0
    while True:
        last_wall = base_s
        tick = t0
        last_t: int | None = None
        for m in _pass_messages(source, topics, t0, stop):
            t = m.timestamp_ns
            if t < t0 or (stop is not None and t >= stop):
                continue
            if topics is not None and m.topic not in topics:
                continue
            if period is not None:
                while tick < t:
                    yield PlaybackEvent(max(last_wall, base_s + (tick - t0) * 1e-9 / rate),
                                        tick, None, k)
                    tick += period
                if tick == t:
                    tick += period  # the message carries this clock value itself
            last_wall = max(last_wall, base_s + (t - t0) * 1e-9 / rate)
            last_t = t if last_t is None else max(last_t, t)
            yield PlaybackEvent(last_wall, t, m, k)
        if last_t is None:
            if k == 0:
                span = "to the end" if opt.duration_s is None else f"for {opt.duration_s:g} s"
                raise PlaybackError(f"nothing to play: no message from start={opt.start_s:g} s "
                                    f"{span}" + (f" on topics {', '.join(sorted(topics))}"
                                                 if topics else ""))
            return
        if window_ns is not None and bag_end is not None and bag_end >= t0 + window_ns:
            pass_ns = window_ns  # the bag covers the window: a pass lasts the window
        else:
            pass_ns = last_t - t0
        if window_ns is not None and period is not None:  # ticks to the end of the window
            end = t0 + pass_ns
            while tick < end:
                yield PlaybackEvent(max(last_wall, base_s + (tick - t0) * 1e-9 / rate), tick,
                                    None, k)
                tick += period
        if not opt.loop:
            return
        if pass_ns <= 0:  # a one-instant window would loop without advancing time
            raise PlaybackError("loop needs a window longer than one instant (all messages "
                                "have the same time stamp)")
        base_s += pass_ns * 1e-9 / rate
        k += 1


def _pass_messages(source: Any, topics: set[str] | None, start: int | None,
                   stop: int | None) -> Iterable[BagMessage]:
    if hasattr(source, "messages") and hasattr(source, "start_ns"):
        return source.messages(sorted(topics) if topics else None, start_ns=start, stop_ns=stop)
    if callable(source):
        return source()
    return source


@dataclass
class PlaybackStats:
    """What :func:`play` did: events and messages sent, largest lateness [s]."""

    events: int = 0
    messages: int = 0
    max_lag_s: float = 0.0
    stopped: bool = False


def play(events: Iterable[PlaybackEvent], publish: Callable[[PlaybackEvent], None], *,
         now: Callable[[], float] = time.monotonic, sleep: Callable[[float], None] = time.sleep,
         should_stop: Callable[[], bool] | None = None) -> PlaybackStats:
    """Sleep until each event is due, then ``publish(event)``; return what happened.

    A late event (the publisher or the bag read fell behind) is published at once and its
    lateness is recorded in ``max_lag_s``; the schedule is never stretched, so the replay
    catches up instead of drifting.
    """
    stats = PlaybackStats()
    t_start = now()
    for ev in events:
        if should_stop is not None and should_stop():
            stats.stopped = True
            break
        due = t_start + ev.wall_offset_s
        wait = due - now()
        if wait > 0:
            sleep(wait)
        stats.max_lag_s = max(stats.max_lag_s, now() - due)
        publish(ev)
        stats.events += 1
        stats.messages += ev.message is not None
    return stats


__all__ = ["PlaybackEvent", "PlaybackOptions", "PlaybackStats", "play", "schedule"]

"""Player node: republishes a bag with its recorded timing scaled by ``rate``, and ``/clock``.

Thin shell around :mod:`rotor_twin.bag.playback` (the timing) and
:mod:`rotor_twin.bag.reader` (any rosbag2 bag, MCAP or sqlite3, with recovery). Messages are
published as the raw CDR bytes recorded; ``/clock`` is generated from the bag's time, so nodes
with ``use_sim_time`` follow the bag.

ROS parameters: ``bag`` (path), ``rate``, ``loop``, ``topics`` (empty: all), ``start`` (s),
``duration`` (s, <= 0: to the end), ``wait_for_subscribers`` (start once this many nodes
subscribe to the signals topic), ``wait_timeout`` (s).
"""
from __future__ import annotations

import threading
import time
from typing import Any

from rclpy.node import Node
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock

from rotor_twin.bag.errors import BagError
from rotor_twin.bag.playback import PlaybackOptions, play, schedule
from rotor_twin.bag.reader import open_bag
from rotor_twin.nodes.common import EXIT_FAILED, EXIT_OK, import_msg, run
from rotor_twin_msgs_py import cdr
from rotor_twin_msgs_py import topics as T
from rotor_twin_msgs_py.qos import QosSpec, profile

NODE_NAME = "rotor_twin_player"


class PlayerNode(Node):
    """Replays a bag (see the module docstring)."""

    def __init__(self) -> None:
        super().__init__(NODE_NAME)
        self.declare_parameter("bag", "")
        self.declare_parameter("rate", 1.0)
        self.declare_parameter("loop", False)
        self.declare_parameter("topics", Parameter.Type.STRING_ARRAY)
        self.declare_parameter("start", 0.0)
        self.declare_parameter("duration", 0.0)
        self.declare_parameter("wait_for_subscribers", 0)
        self.declare_parameter("wait_timeout", 20.0)
        self.exit_code: int | None = None
        p = lambda n: self.get_parameter(n).value  # noqa: E731
        try:
            topics = list(p("topics") or [])
        except Exception:
            topics = []
        self.bag = open_bag(p("bag"))
        dur = float(p("duration"))
        self.options = PlaybackOptions(rate=float(p("rate")), start_s=float(p("start")),
                                       duration_s=dur if dur > 0 else None, loop=bool(p("loop")),
                                       topics=tuple(t for t in (topics or self.bag.topics)
                                                    if t != T.CLOCK.name))
        self.pubs: dict[str, Any] = {}
        for name in self.options.topics or ():
            if name not in self.bag.topics:
                have = ", ".join(sorted(self.bag.topics))
                raise BagError(f"{p('bag')}: no topic {name} (has: {have})")
            known = T.BY_NAME.get(name)
            qos = profile(known.qos) if known else QosSpec("reliable", "volatile", 100)
            self.pubs[name] = self.create_publisher(import_msg(self.bag.topics[name].msgtype), name,
                                                    qos.to_rclpy())
        self.clock_pub = self.create_publisher(Clock, T.CLOCK.name, profile(T.CLOCK.qos).to_rclpy())
        self.wait_n = int(p("wait_for_subscribers"))
        self.wait_timeout = float(p("wait_timeout"))
        self._stop = threading.Event()
        self.stats: Any = None
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()
        self.get_logger().info(f"playing {p('bag')} at rate {self.options.rate:g}: "
                               f"{len(self.pubs)} topics")

    def _matched(self) -> int:
        """Subscriptions matched by our signals writer (or by the first topic's)."""
        pub = self.pubs.get(T.SIGNALS.name) or next(iter(self.pubs.values()), None)
        return pub.get_subscription_count() if pub is not None else 0

    def _run(self) -> None:
        try:
            t0 = time.monotonic()
            while self.wait_n > 0 and not self._stop.is_set() and \
                    self._matched() < self.wait_n and \
                    time.monotonic() - t0 < self.wait_timeout:
                time.sleep(0.05)
            time.sleep(0.3 if self.wait_n > 0 else 0.0)

            def publish(ev: Any) -> None:
                self.clock_pub.publish(cdr.clock(ev.clock_ns * 1e-9))
                if ev.message is not None:
                    self.pubs[ev.message.topic].publish(bytes(ev.message.raw))

            self.stats = play(schedule(self.bag, self.options), publish,
                              should_stop=self._stop.is_set)
            report = self.bag.report
            self.get_logger().info(f"played {self.stats.messages} messages; {report.summary()}")
            time.sleep(0.5)  # let reliable subscribers receive the tail
            self.exit_code = EXIT_OK
        except Exception as e:
            self.get_logger().error(f"playback failed: {e}")
            self.exit_code = EXIT_FAILED

    def close(self) -> None:
        """Stop the playback thread and close the bag."""
        self._stop.set()
        self.thread.join(timeout=5)
        self.bag.close()


def main(args: list[str] | None = None) -> int:
    """Entry point of ``rotor-twin node player``."""
    return run(PlayerNode, args)

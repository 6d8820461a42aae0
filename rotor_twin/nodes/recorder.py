"""Recorder node: writes topics to a rosbag2 bag (MCAP storage) as raw CDR, with their QoS.

Thin shell around :class:`rotor_twin.bag.writer.BagWriter`, which owns the flush policy (a
SIGKILL loses at most about one flush period). Messages are stored exactly as received
(serialized CDR), stamped with the node clock: simulation time with ``use_sim_time``.

ROS parameters: ``output`` (bag directory, must not exist), ``topics`` (names; empty: every
twin topic), ``flush_period`` (s).
"""
from __future__ import annotations

import functools
from typing import Any

from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.parameter import Parameter
from std_msgs.msg import String

from rotor_twin.bag.writer import BagWriter
from rotor_twin.nodes.common import import_msg, run
from rotor_twin_msgs_py import topics as T
from rotor_twin_msgs_py.qos import QosSpec, profile

NODE_NAME = "rotor_twin_recorder"


class RecorderNode(Node):
    """Subscribes raw to each topic and hands the bytes to the bag writer."""

    def __init__(self) -> None:
        super().__init__(NODE_NAME)
        self.declare_parameter("output", "bags/run")
        self.declare_parameter("topics", Parameter.Type.STRING_ARRAY)
        self.declare_parameter("flush_period", 0.5)
        self.declare_parameter("expect", Parameter.Type.STRING_ARRAY)
        self.exit_code: int | None = None
        # start-up timers run on the wall clock: with use_sim_time the ROS clock stands still
        # until /clock arrives, and /clock comes only once we are ready
        self._wall = Clock(clock_type=ClockType.STEADY_TIME)
        out = self.get_parameter("output").value
        try:
            wanted = list(self.get_parameter("topics").value or [])
        except Exception:
            wanted = []
        self.writer = BagWriter(out, flush_period_s=float(self.get_parameter("flush_period").value))
        self.writer.open()
        self.count = 0
        self._subs: dict[str, Any] = {}
        self._pending = [t for t in (wanted or [t.name for t in T.RECORDED])]
        try:
            expect = list(self.get_parameter("expect").value or [])
        except Exception:
            expect = []
        # "topic=n": announce readiness once n publishers of topic are matched (start-up handshake)
        self._expect = {e.split("=")[0]: int(e.split("=")[1]) for e in expect}
        self._ready_pub = None
        if self._expect:
            self._ready_pub = self.create_publisher(import_msg(T.READY.msgtype), T.READY.name,
                                                    profile(T.READY.qos).to_rclpy())
            self._ready_timer = self.create_timer(0.05, self._check_ready, clock=self._wall)
            self._waiting_for = ""
            self._report_timer = self.create_timer(
                5.0, clock=self._wall, callback=self._report_waiting)
        self._subscribe_known()
        if self._pending:  # topics outside the contract: find their types on the graph
            self.create_timer(0.5, self._subscribe_known, clock=self._wall)
        self.get_logger().info(f"recording {len(self._subs)} topics to {out}")

    def _subscribe_known(self) -> None:
        graph = dict(self.get_topic_names_and_types())
        for name in list(self._pending):
            topic = T.BY_NAME.get(name)
            if topic is not None:
                msgtype, qos = topic.msgtype, profile(topic.qos)
            elif name in graph:
                msgtype, qos = graph[name][0], QosSpec("reliable", "volatile", 100)
            else:
                continue
            self.writer.add_topic(name, msgtype, qos)
            self._subs[name] = self.create_subscription(
                import_msg(msgtype), name, functools.partial(self._on_msg, name),
                qos.to_rclpy(), raw=True)
            self._pending.remove(name)

    def _report_waiting(self) -> None:
        if self._ready_pub is not None:
            self.get_logger().info(f"waiting for {self._waiting_for}")

    def _check_ready(self) -> None:
        if self._ready_pub is None:
            return
        for topic, n in self._expect.items():
            sub = self._subs.get(topic)
            have = sub.get_publisher_count() if sub is not None else 0
            if have < n:
                self._waiting_for = f"{topic}: {have} of {n} publishers"
                return
        self._ready_pub.publish(String(data=self.get_name()))
        self.get_logger().info("all expected publishers matched: ready")
        self._ready_timer.cancel()
        self._ready_pub = None

    def _on_msg(self, name: str, raw: bytes) -> None:
        self.writer.write(name, self.get_clock().now().nanoseconds, raw)
        self.count += 1

    def close(self) -> None:
        """Close the bag cleanly (complete, indexed)."""
        self.writer.close()
        self.get_logger().info(f"bag closed: {self.count} messages")


def main(args: list[str] | None = None) -> int:
    """Entry point of ``rotor-twin node recorder``."""
    return run(RecorderNode, args)

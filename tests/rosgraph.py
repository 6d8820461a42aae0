"""Helpers for tests that start the twin's graph: a launcher subprocess and a plain subscriber."""
from __future__ import annotations

import os
import re
import subprocess
import sys
import threading
import time
from collections import defaultdict
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]


def launch(*args: str, cwd: Path = ROOT) -> subprocess.Popen:
    """Start ``rotor-twin ARGS`` with the test session's environment; stdout captured."""
    return subprocess.Popen([sys.executable, "-m", "rotor_twin", *args], cwd=cwd,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            stdin=subprocess.DEVNULL, env=dict(os.environ))


def read_until(proc: subprocess.Popen, text: str, timeout: float = 60.0) -> str:
    """The launcher's output up to (and including) the first line containing ``text``."""
    buf = ""
    deadline = time.monotonic() + timeout
    while text not in buf and time.monotonic() < deadline:
        line = proc.stdout.readline()
        if not line and proc.poll() is not None:
            break
        buf += line
    return buf


def child_pids(output: str) -> dict[str, int]:
    """``{kind: pid}`` from the launcher's 'started KIND (pid N)' lines."""
    started = re.finditer(r"started (\w+) \(pid (\d+)\)", output)
    return {m.group(1): int(m.group(2)) for m in started}


def alive(pid: int) -> bool:
    """True if ``pid`` exists and is not a zombie."""
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().split(")")[-1].split()[0] != "Z"
    except OSError:
        return False


class Listener:
    """A plain rclpy node (no rotor_twin code) that records what the twin publishes."""

    def __init__(self) -> None:
        import rclpy
        from diagnostic_msgs.msg import DiagnosticArray
        from rclpy.qos import QoSProfile, ReliabilityPolicy
        from rosgraph_msgs.msg import Clock
        from sensor_msgs.msg import JointState, TimeReference
        from std_msgs.msg import Float64MultiArray, String

        self.ctx = rclpy.Context()
        rclpy.init(context=self.ctx)
        self.node = rclpy.create_node("outside_listener", context=self.ctx)
        self.msgs: dict[str, list[Any]] = defaultdict(list)
        self.subs: dict[str, Any] = {}
        self.recv_wall: dict[str, list[float]] = defaultdict(list)
        rel = QoSProfile(depth=500, reliability=ReliabilityPolicy.RELIABLE)
        be = QoSProfile(depth=50, reliability=ReliabilityPolicy.BEST_EFFORT)
        from rclpy.qos import DurabilityPolicy

        latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)
        for topic, typ, qos in (("/rotor_twin/signals", Float64MultiArray, rel),
                                ("/rotor_twin/joint_states", JointState, rel),
                                ("/rotor_twin/keyphasor", TimeReference, rel),
                                ("/rotor_twin/scenario", String, latched),
                                ("/diagnostics", DiagnosticArray, rel),
                                ("/clock", Clock, be)):
            self.subs[topic] = self.node.create_subscription(
                typ, topic, lambda m, t=topic: self._on(t, m), qos)
        from rclpy.executors import SingleThreadedExecutor

        self.ex = SingleThreadedExecutor(context=self.ctx)
        self.ex.add_node(self.node)
        self._stop = False
        self.thread = threading.Thread(target=self._spin, daemon=True)
        self.thread.start()

    def wait_matched(self, topic: str, n: int, timeout: float = 30.0) -> int:
        """Wait until ``n`` publishers of ``topic`` are matched (volatile messages published
        before the match are lost for this subscriber)."""
        deadline = time.monotonic() + timeout
        while self.subs[topic].get_publisher_count() < n and time.monotonic() < deadline:
            time.sleep(0.05)
        return self.subs[topic].get_publisher_count()

    def _on(self, topic: str, msg: Any) -> None:
        self.msgs[topic].append(msg)
        self.recv_wall[topic].append(time.monotonic())

    def _spin(self) -> None:
        while not self._stop:
            self.ex.spin_once(timeout_sec=0.05)

    def close(self) -> None:
        import rclpy

        self._stop = True
        self.thread.join(timeout=5)
        self.node.destroy_node()
        rclpy.shutdown(context=self.ctx)

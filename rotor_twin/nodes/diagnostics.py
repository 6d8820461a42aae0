"""Diagnostics node: signal blocks in, ``/diagnostics`` (+ spectrum, Poincaré points) out.

Thin shell around :class:`rotor_twin.pipeline.DiagnosticsPipeline`; works on the twin's live
streams and on replayed bags alike, since updates follow the data's simulation time.

ROS parameters: ``scenario`` (optional path: its ``diagnostics`` section; otherwise the
settings arrive with the latched scenario topic or are the defaults), ``warm_up`` (default
true: run every analysis once on a synthetic signal before subscribing, so that the first
update of a stream does not stall on loading the compiled kernels; see
:func:`rotor_twin.pipeline.warm_up`), ``use_sim_time``.
"""
from __future__ import annotations

import time
from typing import Any

import numpy as np
from rclpy.node import Node

from rotor_twin.config import load_scenario
from rotor_twin.nodes.common import import_msg
from rotor_twin.pipeline import DiagnosticsPipeline, Update, settings_from_info, warm_up
from rotor_twin.streams import stamp
from rotor_twin_msgs_py import topics as T
from rotor_twin_msgs_py.blocks import ContractError, decode_scenario, msg_to_block
from rotor_twin_msgs_py.diagnostics import to_rclpy
from rotor_twin_msgs_py.qos import profile

NODE_NAME = "rotor_twin_diagnostics"


class DiagnosticsNode(Node):
    """Runs the diagnostics pipeline on every received block (see the module docstring)."""

    def __init__(self) -> None:
        super().__init__(NODE_NAME)
        self.declare_parameter("scenario", "")
        self.exit_code: int | None = None
        path = self.get_parameter("scenario").value
        self.settings = load_scenario(path).diagnostics if path else None
        self.info: dict[str, Any] = {}
        self.hardware_id = "unknown"
        self.pipeline: DiagnosticsPipeline | None = None
        self.blocks = 0
        self.declare_parameter("warm_up", True)
        if self.get_parameter("warm_up").value:
            # before subscribing: a simulator waiting for its subscribers starts after this
            t0 = time.perf_counter()
            warm_up(self.settings)
            self.get_logger().info(f"analyses warmed up in {time.perf_counter() - t0:.2f} s")

        def pub(topic: T.Topic) -> Any:
            return self.create_publisher(import_msg(topic.msgtype), topic.name,
                                         profile(topic.qos).to_rclpy())

        self.pub_diag = pub(T.DIAGNOSTICS)
        self.pub_spec = pub(T.SPECTRUM)
        self.pub_poin = pub(T.POINCARE)
        self.create_subscription(import_msg(T.SCENARIO.msgtype), T.SCENARIO.name, self._on_scenario,
                                 profile(T.SCENARIO.qos).to_rclpy())
        self.create_subscription(import_msg(T.SIGNALS.msgtype), T.SIGNALS.name, self._on_block,
                                 profile(T.SIGNALS.qos).to_rclpy())

    def _on_scenario(self, msg: Any) -> None:
        try:
            self.info = decode_scenario(msg.data)
        except ContractError as e:
            self.get_logger().warning(f"ignoring scenario message: {e}")
            return
        self.hardware_id = str(self.info.get("scenario", "unknown"))
        if self.pipeline is not None:
            self.pipeline.info = self.info

    def _make_pipeline(self) -> DiagnosticsPipeline:
        settings = self.settings if self.settings is not None else settings_from_info(self.info)
        return DiagnosticsPipeline(settings, self.info)

    def _on_block(self, msg: Any) -> None:
        try:
            block = msg_to_block(msg)
        except ContractError as e:
            self.get_logger().warning(f"ignoring signal block: {e}")
            return
        if self.pipeline is None:
            self.pipeline = self._make_pipeline()
            self.get_logger().info(f"first signal block at t = {block.t[0]:.4g} s: "
                                   f"{len(block.names)} channels at {1 / block.dt:g} Hz")
        self.blocks += 1
        for upd in self.pipeline.feed(block):
            if self.pipeline.updates == 1:
                self.get_logger().info(f"first update at t = {upd.t:g} s on {self.pipeline.channels}")
            self._publish(upd)

    def _publish(self, upd: Update) -> None:
        from std_msgs.msg import Float64MultiArray, MultiArrayDimension

        self.pub_diag.publish(to_rclpy(upd.statuses, self.hardware_id, stamp(upd.t)))
        for data, pub, label in ((upd.spectrum, self.pub_spec, "f[Hz],A"),
                                 (upd.poincare, self.pub_poin, "x,y")):
            if data is None:
                continue
            arr = np.column_stack(data) if isinstance(data, tuple) else np.asarray(data)
            m = Float64MultiArray()
            m.layout.dim = [MultiArrayDimension(label=f"t={upd.t!r}", size=arr.shape[0],
                                                stride=arr.size),
                            MultiArrayDimension(label=label, size=arr.shape[1], stride=arr.shape[1])]
            import array

            m.data = array.array("d", np.ascontiguousarray(arr, dtype=float).tobytes())
            pub.publish(m)


def main(args: list[str] | None = None) -> int:
    """Entry point of ``rotor-twin node diagnostics``."""
    from rotor_twin.nodes.common import run

    return run(DiagnosticsNode, args)

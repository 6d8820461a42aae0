"""Diagnostics node: signal blocks in, ``/diagnostics`` (+ spectrum, Poincaré points) out.

Thin shell around :class:`rotor_twin.pipeline.DiagnosticsPipeline`; works on the twin's live
streams and on replayed bags alike, since updates follow the data's simulation time.

The analysis is set up from the latched scenario message (shaft names, base and natural
frequencies), so blocks that arrive before it (a late-joining transient-local sample can
follow the first blocks) are held, for at most ``scenario_wait`` wall seconds, and then
analysed in order: the updates are those of the offline analysis of the same data. Without a
scenario message by then the node analyses with what the blocks say (and warns).

ROS parameters: ``scenario`` (optional path: its ``diagnostics`` section; otherwise the
settings arrive with the latched scenario topic or are the defaults), ``scenario_wait``
(default 2.0 s; 0: do not wait), ``warm_up`` (default
true: run every analysis once on a synthetic signal before subscribing, so that the first
update of a stream does not stall on loading the compiled kernels; see
:func:`rotor_twin.pipeline.warm_up`), ``use_sim_time``.
"""
from __future__ import annotations

import time
from typing import Any

from rclpy.clock import Clock, ClockType
from rclpy.node import Node

from rotor_twin.config import load_scenario
from rotor_twin.nodes.common import import_msg, run
from rotor_twin.pipeline import DiagnosticsPipeline, Update, settings_from_info, warm_up
from rotor_twin.streams import stamp
from rotor_twin_msgs_py import topics as T
from rotor_twin_msgs_py.blocks import ContractError, SignalBlock, decode_scenario, msg_to_block
from rotor_twin_msgs_py.diagnostics import to_rclpy
from rotor_twin_msgs_py.qos import profile
from rotor_twin_msgs_py.tables import POINCARE_COLUMNS, SPECTRUM_COLUMNS, table_to_rclpy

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
        self.declare_parameter("scenario_wait", 2.0)
        self.scenario_wait = float(self.get_parameter("scenario_wait").value)
        self._pending: list[SignalBlock] = []  # blocks received before the scenario message
        self._wait_timer: Any = None
        self._gave_up = False  # scenario_wait passed without a scenario message

        def pub(topic: T.Topic) -> Any:
            return self.create_publisher(import_msg(topic.msgtype), topic.name,
                                         profile(topic.qos).to_rclpy())

        self.pub_diag = pub(T.DIAGNOSTICS)
        self.pub_spec = pub(T.SPECTRUM)
        self.pub_poin = pub(T.POINCARE)
        self.declare_parameter("warm_up", True)
        if self.get_parameter("warm_up").value:
            # after the publishers (their discovery runs meanwhile), before subscribing: a
            # simulator waiting for its subscribers starts after this
            t0 = time.perf_counter()
            warm_up(self.settings)
            self.get_logger().info(f"analyses warmed up in {time.perf_counter() - t0:.2f} s")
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
        elif self._pending:
            self._release_pending()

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
            if not self.info and self.scenario_wait > 0 and not self._gave_up:
                if self._wait_timer is None:
                    self._wait_timer = self.create_timer(
                        self.scenario_wait, self._stop_waiting,
                        clock=Clock(clock_type=ClockType.STEADY_TIME))
                self._pending.append(block)
                return
            self._start(block)
        self._feed(block)

    def _stop_waiting(self) -> None:
        self._gave_up = True
        if self.pipeline is None and self._pending:
            self.get_logger().warning(
                f"no scenario message within {self.scenario_wait:g} s of the first signal "
                "block: analysing without it (no shaft names, base or natural frequencies)")
            self._release_pending()
        self._cancel_wait()

    def _release_pending(self) -> None:
        self._cancel_wait()
        blocks, self._pending = self._pending, []
        self._start(blocks[0])
        for b in blocks:
            self._feed(b)

    def _cancel_wait(self) -> None:
        if self._wait_timer is not None:
            self._wait_timer.cancel()  # (may run inside the timer's own callback: no destroy)

    def _start(self, block: SignalBlock) -> None:
        self.pipeline = self._make_pipeline()
        self.get_logger().info(f"first signal block at t = {block.t[0]:.4g} s: "
                               f"{len(block.names)} channels at {1 / block.dt:g} Hz"
                               + ("" if self.info else " (no scenario message)"))

    def _feed(self, block: SignalBlock) -> None:
        assert self.pipeline is not None
        self.blocks += 1
        for upd in self.pipeline.feed(block):
            if self.pipeline.updates == 1:
                self.get_logger().info(f"first update at t = {upd.t:g} s on "
                                       f"{self.pipeline.channels}")
            self._publish(upd)

    def _publish(self, upd: Update) -> None:
        self.pub_diag.publish(to_rclpy(upd.statuses, self.hardware_id, stamp(upd.t)))
        if upd.spectrum is not None:
            self.pub_spec.publish(table_to_rclpy(upd.t, upd.spectrum, SPECTRUM_COLUMNS))
        if upd.poincare is not None:
            self.pub_poin.publish(table_to_rclpy(upd.t, upd.poincare, POINCARE_COLUMNS))


def main(args: list[str] | None = None) -> int:
    """Entry point of ``rotor-twin node diagnostics``."""
    return run(DiagnosticsNode, args)

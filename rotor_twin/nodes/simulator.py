"""Simulator node: integrates a scenario's model and publishes the twin's streams.

Thin shell around :class:`rotor_twin.simulation.Simulation`. Publishes full-rate signal blocks,
a decimated JointState, keyphasor events, the latched scenario description, ``/clock`` and, on
``/diagnostics``, the model's own Benettin exponent and any divergence.

ROS parameters: ``scenario`` (path), ``duration`` (s, <= 0: the scenario's), ``pacing``
(``realtime`` | ``fast`` | empty: the scenario's), ``speedup`` (<= 0: the scenario's),
``wait_for_subscribers`` (start once this many nodes subscribe to the signals),
``wait_timeout`` (s).
"""
from __future__ import annotations

import time
from typing import Any

import numpy as np
from rclpy.node import Node
from rclpy.parameter import Parameter

from rotor_twin.config import load_scenario
from rotor_twin.models.base import DivergenceError
from rotor_twin.nodes.common import EXIT_DIVERGED, EXIT_FAILED, EXIT_OK, import_msg, run
from rotor_twin.simulation import SimBlock, Simulation
from rotor_twin.streams import StreamEncoder, stamp
from rotor_twin_msgs_py import topics as T
from rotor_twin_msgs_py.diagnostics import ERROR, OK, Status, to_rclpy
from rotor_twin_msgs_py.qos import profile

NODE_NAME = "rotor_twin_simulator"


class SimulatorNode(Node):
    """Publishes the simulated drivetrain (see the module docstring)."""

    def __init__(self) -> None:
        super().__init__(NODE_NAME)
        self.declare_parameter("scenario", "config/default.yaml")
        self.declare_parameter("duration", 0.0)
        self.declare_parameter("pacing", "")
        self.declare_parameter("speedup", 0.0)
        self.declare_parameter("wait_for_subscribers", 0)
        self.declare_parameter("wait_timeout", 20.0)
        self.declare_parameter("wait_for_ready", Parameter.Type.STRING_ARRAY)
        self.exit_code: int | None = None
        p = self.get_parameter
        self.scenario = load_scenario(p("scenario").value)
        sim = self.scenario.simulation
        self.duration = p("duration").value if p("duration").value > 0 else sim.duration
        self.pacing = p("pacing").value or sim.pacing
        self.speedup = p("speedup").value if p("speedup").value > 0 else sim.speedup
        self.wait_n = int(p("wait_for_subscribers").value)
        self.wait_timeout = float(p("wait_timeout").value)
        try:
            self.wait_ready = set(p("wait_for_ready").value or [])
        except Exception:
            self.wait_ready = set()
        self.ready: set[str] = set()
        self.sim = Simulation(self.scenario)
        model = self.sim.model
        self.encoder = StreamEncoder(self.scenario, self.sim)
        self.total = int(round(self.duration * self.sim.fs))
        self.done = 0
        self.next_lyap = sim.lyapunov_period if sim.lyapunov_period > 0 else np.inf

        def pub(topic: T.Topic) -> Any:
            return self.create_publisher(import_msg(topic.msgtype), topic.name,
                                         profile(topic.qos).to_rclpy())

        self.pubs = {t.name: pub(t) for t in (T.SIGNALS, T.JOINT_STATES, T.KEYPHASOR, T.SCENARIO,
                                              T.CLOCK, T.DIAGNOSTICS)}
        self.pubs[T.SCENARIO.name].publish(self.encoder.scenario_msg())
        if sim.lyapunov_period > 0:  # compile the tangent integrator now, not mid-stream
            try:
                self.sim.model.lyapunov(self.sim.state.copy(), 0.0, 10.0 / self.sim.fs,
                                        self.sim.speed_at(0.0))
            except (NotImplementedError, DivergenceError):
                pass
        if self.wait_ready:
            self.create_subscription(import_msg(T.READY.msgtype), T.READY.name,
                                     self._on_ready,
                                     profile(T.READY.qos).to_rclpy())
        self.wall0: float | None = None
        self.t_wait0 = time.monotonic()
        period = sim.block_duration / self.speedup if self.pacing == "realtime" else 0.001
        self.timer = self.create_timer(min(period, 0.05), self._tick)
        self.get_logger().info(
            f"scenario {self.scenario.scenario.name}: model {model.name}, {len(model.channels)} "
            f"channels at {self.sim.fs:g} Hz, {self.duration:g} s, pacing {self.pacing}"
            + (f" x{self.speedup:g}" if self.pacing == "realtime" else ""))

    def _ready(self) -> bool:
        if self.wait_n <= 0 and not self.wait_ready:
            return True
        # matched subscriptions of our own writer (not just discovered ones): a reliable
        # reader that is only discovered may still miss the first blocks
        if self.pubs[T.SIGNALS.name].get_subscription_count() >= self.wait_n \
                and self.wait_ready <= self.ready:
            return True
        if time.monotonic() - self.t_wait0 > self.wait_timeout:
            have = self.pubs[T.SIGNALS.name].get_subscription_count()
            self.get_logger().warning(f"only {have} of {self.wait_n} subscribers after "
                                      f"{self.wait_timeout:g} s; starting")
            return True
        return False

    def _on_ready(self, msg: Any) -> None:
        self.ready.add(msg.data)  # a recorder's name (std_msgs/String)

    def _tick(self) -> None:
        if self.exit_code is not None:
            return
        if self.wall0 is None:
            if not self._ready():
                return
            time.sleep(0.3)  # let the reliable writers match the late joiners
            try:
                self.sim.settle()
            except DivergenceError as e:
                self._diverged(e)
                return
            self.wall0 = time.monotonic()
        n_blocks = 8
        if self.pacing == "realtime":
            due = (time.monotonic() - self.wall0) * self.speedup * self.sim.fs
            n_blocks = int(min(8, max(0, (due - self.done) // self.sim.block_samples + 1)))
            if due < self.done:
                return
        for _ in range(n_blocks):
            if self.done >= self.total:
                self._finish_run()
                return
            n = min(self.sim.block_samples, self.total - self.done)
            try:
                blk = self.sim.next_block(n)
            except DivergenceError as e:
                self._diverged(e)
                return
            except Exception as e:  # pragma: no cover - reported, not swallowed
                self.get_logger().error(f"simulation failed: {e!r}")
                self.exit_code = EXIT_FAILED
                return
            self.done += n
            self._publish(blk)
            if blk.t[-1] >= self.next_lyap:
                self._lyapunov(float(blk.t[-1]))

    def _diverged(self, e: DivergenceError) -> None:
        """Report a diverging integration on /diagnostics (never NaN on the streams) and stop."""
        self.get_logger().error(str(e))
        self._last_words = ([Status("model", ERROR, f"diverged: {e}", {"t_diverged": e.t})],
                            max(e.t, 0.0))
        self._diag(*self._last_words)
        self.exit_code = EXIT_DIVERGED

    def _lyapunov(self, t: float) -> None:
        sim = self.scenario.simulation
        self.next_lyap = t + sim.lyapunov_period
        try:
            lam = self.sim.model_lyapunov(sim.lyapunov_duration)
        except NotImplementedError:
            self.next_lyap = np.inf
            return
        self._diag([Status("model", OK, f"model-based λ_max = {lam:.4g} 1/s",
                           {"lambda_max_model": lam, "t": t, "method": "benettin"})], t)

    def _diag(self, statuses: list[Status], t: float | None = None) -> None:
        t = self.sim.t if t is None else t
        self.pubs[T.DIAGNOSTICS.name].publish(to_rclpy(statuses, self.scenario.scenario.name,
                                                       stamp(max(t, 0.0))))

    def _publish(self, blk: SimBlock) -> None:
        for topic, _, raw in self.encoder.block_msgs(blk):
            self.pubs[topic].publish(raw)  # serialized already: rclpy sends the bytes as they are

    def _finish_run(self) -> None:
        wall = time.monotonic() - (self.wall0 or time.monotonic())
        self._diag([Status("model", OK, "run complete", {
            "samples": self.sim.samples_out, "simulated_s": self.duration, "wall_s": wall,
            "complete": True})])
        self.get_logger().info(f"run complete: {self.sim.samples_out} samples, "
                               f"{self.duration:g} s simulated in {wall:.2f} s")
        self.exit_code = EXIT_OK

    def finish(self) -> None:
        """Give reliable subscribers a moment to receive the last blocks.

        A divergence report is repeated meanwhile (4 Hz, for 2 s): a tool that joined late, or
        whose match with this writer was still pending at the first report, must still learn
        why the twin stopped.
        """
        import rclpy

        words = getattr(self, "_last_words", None)
        end = time.monotonic() + (2.0 if words else 1.0)
        while time.monotonic() < end and rclpy.ok():
            time.sleep(0.25 if words else 0.05)
            if words:
                self._diag(*words)


def main(args: list[str] | None = None) -> int:
    """Entry point of ``rotor-twin node simulator``."""
    return run(SimulatorNode, args)

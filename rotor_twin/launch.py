"""Process supervision for ``rotor-twin up``: the graph as separate processes, one per node.

The launcher validates the scenario before anything starts, sets the DDS isolation for every
child (:mod:`rotor_twin.rosenv`), starts the simulator, diagnostics and (optionally) recorder
nodes as their own processes with a generated ROS parameter file, waits until the graph is
connected, supervises the children (a node that dies is reported with the tail of its stderr,
then restarted or the run fails, as configured) and shuts everything down cleanly on Ctrl-C or
SIGTERM. Children die with the launcher even if it is killed (``PR_SET_PDEATHSIG``), so no
process is orphaned. At the end it prints a summary: what ran, what was flagged, where the bag is.
"""
from __future__ import annotations

import ctypes
import os
import signal
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from rotor_twin import rosenv
from rotor_twin.bag.reader import bag_summary
from rotor_twin.config import Scenario, load_scenario
from rotor_twin.errors import ConfigError
from rotor_twin_msgs_py import topics as T
from rotor_twin_msgs_py.diagnostics import from_msg
from rotor_twin_msgs_py.qos import profile

STOP_TIMEOUT = 10.0
STARTUP_TIMEOUT = 60.0


def _die_with_parent() -> None:  # runs in the child between fork and exec
    try:
        libc = ctypes.CDLL("libc.so.6", use_errno=True)
        libc.prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG
    except OSError:
        pass


@dataclass
class Child:
    """A supervised node process."""

    kind: str
    cmd: list[str]
    log: Path
    proc: subprocess.Popen | None = None
    restarts: int = 0
    exit_code: int | None = None
    done: bool = False

    def start(self, env: dict[str, str]) -> None:
        fh = open(self.log, "ab")
        self.proc = subprocess.Popen(self.cmd, env=env, stdin=subprocess.DEVNULL, stdout=fh,
                                     stderr=subprocess.STDOUT, preexec_fn=_die_with_parent,
                                     start_new_session=True)
        fh.close()
        self.exit_code = None
        self.done = False

    @property
    def pid(self) -> int | None:
        """The process id (None before the first start)."""
        return None if self.proc is None else self.proc.pid

    def poll(self) -> int | None:
        if self.proc is None:
            return None
        return self.proc.poll()

    def tail(self, lines: int = 15) -> str:
        try:
            text = self.log.read_text(errors="replace").splitlines()
        except OSError:
            return ""
        return "\n".join("    " + ln for ln in text[-lines:])


@dataclass
class Summary:
    """What the launcher saw, printed at the end."""

    flags: dict[str, dict[str, Any]] = field(default_factory=dict)
    regimes: list[tuple[float, str]] = field(default_factory=list)
    last: dict[str, dict[str, Any]] = field(default_factory=dict)
    diag_messages: int = 0
    model_lambda: float | None = None

    def on_statuses(self, t: float, statuses: list[Any]) -> None:
        self.diag_messages += 1
        for s in statuses:
            if "lambda_max_model" in s.values:
                self.model_lambda = float(s.values["lambda_max_model"])
            self.last[s.name] = {"t": t, "level": s.level, "message": s.message, **s.values}
            if s.level in (1, 2):  # WARN, ERROR (STALE is 'not enough data yet')
                f = self.flags.setdefault(s.name, {"first_t": t, "count": 0, "message": s.message})
                f["count"] += 1
                f["last_t"] = t
                f["message"] = s.message
            if s.name == "regime" and s.level < 3:
                label = str(s.values.get("label", s.message))
                if not self.regimes or self.regimes[-1][1] != label:
                    self.regimes.append((t, label))


class Launcher:
    """Starts and supervises the twin's nodes (see the module docstring)."""

    def __init__(self, scenario_path: str, *, duration: float | None = None,
                 record: str | None = None, restart: str = "never", max_restarts: int = 3,
                 multi_host: bool = False, pacing: str | None = None,
                 speedup: float | None = None, run_dir: str | None = None,
                 out=sys.stdout) -> None:
        self.scenario_path = scenario_path
        self.duration = duration
        self.record = record
        self.restart = restart
        self.max_restarts = max_restarts
        self.multi_host = multi_host
        self.pacing = pacing
        self.speedup = speedup
        self.run_dir = Path(run_dir) if run_dir else None
        self.out = out
        self.children: list[Child] = []
        self.stop_signal: int | None = None
        self.summary = Summary()

    def say(self, msg: str) -> None:
        print(f"rotor-twin: {msg}", file=self.out, flush=True)

    # ---------------------------------------------------------------- set-up
    def _validate(self) -> Scenario:
        if self.duration is not None and not self.duration > 0:
            raise ConfigError(f"--duration: must be > 0 (got {self.duration:g}) [s]")
        if self.speedup is not None and not self.speedup > 0:
            raise ConfigError(f"--speedup: must be > 0 (got {self.speedup:g})")
        sc = load_scenario(self.scenario_path)
        if self.record:
            if Path(self.record).exists():
                raise ConfigError(f"--record: {self.record} exists already (a bag is never "
                                  "overwritten)")
            if not Path(self.record).absolute().parent.exists():
                raise ConfigError(f"--record: parent folder of {self.record} does not exist")
        return sc

    def _params_file(self, sc: Scenario) -> Path:
        assert self.run_dir is not None
        scen = str(Path(self.scenario_path).resolve())
        sim: dict[str, Any] = {"scenario": scen,
                               "wait_for_subscribers": 1 + (1 if self.record else 0)}
        if self.duration:
            sim["duration"] = float(self.duration)
        if self.pacing:
            sim["pacing"] = self.pacing
        if self.speedup:
            sim["speedup"] = float(self.speedup)
        params = {
            "rotor_twin_simulator": {"ros__parameters": sim},
            "rotor_twin_diagnostics": {"ros__parameters": {"scenario": scen, "use_sim_time": True}},
        }
        if self.record:
            # the recorder must have matched every publisher before the simulator starts:
            # the simulator's topics, the diagnostics node's, and /diagnostics from both
            expect = [f"{t.name}=1" for t in T.RECORDED if t is not T.DIAGNOSTICS] + \
                [f"{T.DIAGNOSTICS.name}=2"]
            params["rotor_twin_recorder"] = {"ros__parameters": {
                "output": str(Path(self.record).resolve()), "use_sim_time": True,
                "expect": expect}}
            sim["wait_for_ready"] = ["rotor_twin_recorder"]
        path = self.run_dir / "params.yaml"
        path.write_text(yaml.safe_dump(params, sort_keys=False))
        return path

    def _child(self, kind: str, params: Path) -> Child:
        assert self.run_dir is not None
        cmd = [sys.executable, "-m", "rotor_twin", "node", kind, "--ros-args",
               "--params-file", str(params)]
        return Child(kind=kind, cmd=cmd, log=self.run_dir / f"{kind}.log")

    # ---------------------------------------------------------------- run
    def run(self) -> int:
        try:
            sc = self._validate()
            env = dict(os.environ)
            settings = rosenv.apply(env, multi_host=self.multi_host)
        except ConfigError as e:
            self.say(f"error: {e}")
            return 2
        rosenv.apply(os.environ, multi_host=self.multi_host)  # the launcher's own participant
        if self.run_dir is None:
            self.run_dir = Path("runs") / time.strftime("%Y%m%d-%H%M%S")
        self.run_dir.mkdir(parents=True, exist_ok=True)
        dur = self.duration or sc.simulation.duration
        self.say(f"scenario {sc.scenario.name} ({sc.model.name}), {dur:g} s simulated")
        self.say(f"ROS_DOMAIN_ID={settings['ROS_DOMAIN_ID']} "
                 f"ROS_AUTOMATIC_DISCOVERY_RANGE={settings['ROS_AUTOMATIC_DISCOVERY_RANGE']}"
                 + (" (multi-host opt-in)"
                    if settings["ROS_AUTOMATIC_DISCOVERY_RANGE"] != "LOCALHOST" else ""))
        params = self._params_file(sc)
        kinds = ["diagnostics"] + (["recorder"] if self.record else []) + ["simulator"]
        self.children = [self._child(k, params) for k in kinds]
        old = {s: signal.signal(s, self._on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
        node = None
        code = 1
        try:
            # rclpy only now: the launcher's own participant is isolated like its children
            # (rosenv.apply above), and `rotor-twin up` with a bad scenario never loads ROS
            import rclpy
            from rclpy.signals import SignalHandlerOptions

            rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
            node = self._monitor_node()
            for ch in self.children:
                ch.start(env)
                self.say(f"started {ch.kind} (pid {ch.pid}), log {ch.log}")
            code = self._supervise(node, sc, dur)
        finally:
            self._stop_all()
            if node is not None:
                node.destroy_node()
            try:
                import rclpy

                if rclpy.ok():
                    rclpy.shutdown()
            except Exception:
                pass
            for s, h in old.items():
                signal.signal(s, h)
        self._print_summary(sc, code)
        return code

    def _on_signal(self, signum: int, frame: Any) -> None:
        self.stop_signal = signum

    def _monitor_node(self) -> Any:
        # ROS imports inside, as in run(): loaded only once the launcher's DDS is isolated
        from diagnostic_msgs.msg import DiagnosticArray
        from rclpy.node import Node

        node = Node("rotor_twin_launcher")

        def on_diag(msg: Any) -> None:
            t = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
            self.summary.on_statuses(t, from_msg(msg))

        node.create_subscription(DiagnosticArray, T.DIAGNOSTICS.name, on_diag,
                                 profile(T.DIAGNOSTICS.qos).to_rclpy())
        return node

    def _supervise(self, node: Any, sc: Scenario, dur: float) -> int:
        import rclpy
        from rclpy.executors import SingleThreadedExecutor

        ex = SingleThreadedExecutor()
        ex.add_node(node)
        speed = self.speedup or sc.simulation.speedup
        paced = (self.pacing or sc.simulation.pacing) == "realtime"
        deadline = time.monotonic() + STARTUP_TIMEOUT + (dur / speed if paced else dur * 5) + 30
        consumers = 1 + (1 if self.record else 0)
        connected = False
        t_connect = time.monotonic()
        while True:
            ex.spin_once(timeout_sec=0.1)
            if self.stop_signal is not None:
                self.say(f"{signal.Signals(self.stop_signal).name} received: shutting down")
                return 128 + self.stop_signal
            if not connected and node.count_subscribers(T.SIGNALS.name) >= consumers \
                    and node.count_publishers(T.SIGNALS.name) >= 1:
                connected = True
                self.say(f"graph connected after {time.monotonic() - t_connect:.1f} s "
                         f"({consumers} subscribers on {T.SIGNALS.name})")
            for ch in self.children:
                rc = ch.poll()
                if rc is None or ch.done:
                    continue
                ch.done, ch.exit_code = True, rc
                if ch.kind == "simulator" and rc == 0:
                    self.say("simulator finished the run")
                    end = time.monotonic() + 2.0  # let the last diagnostics arrive
                    while time.monotonic() < end:
                        ex.spin_once(timeout_sec=0.1)
                    return 0
                self.say(f"{ch.kind} (pid {ch.pid}) exited with code {rc}; last lines:\n"
                         f"{ch.tail()}")
                if self.restart == "on-failure" and ch.restarts < self.max_restarts \
                        and ch.kind != "simulator":
                    ch.restarts += 1
                    env = dict(os.environ)
                    ch.start(env)
                    self.say(f"restarted {ch.kind} (attempt {ch.restarts}/{self.max_restarts}, "
                             f"pid {ch.pid})")
                    continue
                return 1 if rc == 0 else (rc if 0 < rc < 128 else 1)
            if time.monotonic() > deadline:
                self.say("error: the run did not finish in time")
                return 1
            if not rclpy.ok():
                return 1

    def _stop_all(self) -> None:
        live = [(c, c.proc) for c in self.children if c.proc is not None and c.proc.poll() is None]
        for _, proc in live:
            try:
                os.killpg(proc.pid, signal.SIGINT)
            except ProcessLookupError:
                pass
        end = time.monotonic() + STOP_TIMEOUT
        for c, proc in live:
            try:
                c.exit_code = proc.wait(timeout=max(0.1, end - time.monotonic()))
            except subprocess.TimeoutExpired:
                self.say(f"{c.kind} did not stop in {STOP_TIMEOUT:g} s: killing it")
                os.killpg(proc.pid, signal.SIGKILL)
                c.exit_code = proc.wait()
        for c in self.children:
            if c.proc is not None and c.exit_code is None:
                c.exit_code = c.proc.poll()

    # ---------------------------------------------------------------- summary
    def _print_summary(self, sc: Scenario, code: int) -> None:
        s = self.summary
        about = (f" — {_first_sentence(sc.scenario.description)}"
                 if sc.scenario.description else "")
        lines = ["", "=== rotor-twin summary ===", f"scenario : {sc.scenario.name}{about}",
                 f"model    : {sc.model.name}"]
        for c in self.children:
            lines.append(f"node     : {c.kind:<12} exit {c.exit_code}"
                         + (f", restarted {c.restarts}x" if c.restarts else ""))
        model = s.last.get("model", {})
        if "samples" in model:
            lines.append(f"simulated: {model.get('simulated_s'):g} s, "
                         f"{model.get('samples')} samples in {model.get('wall_s', 0):.1f} s wall")
        lines.append(f"diagnostics: {s.diag_messages} /diagnostics messages received")
        for name in ("spectrum", "regime", "lyapunov", "combination"):
            if name in s.last:
                lines.append(f"  {name:<11}: {s.last[name]['message']}")
        lam = s.last.get("lyapunov", {})
        if s.model_lambda is not None and "lambda_max" in lam:
            a, u, b = float(lam["lambda_max"]), float(lam.get("uncertainty", 0.0)), s.model_lambda
            agree = abs(a - b) <= max(2 * u, 0.05 * abs(b))
            lines.append(f"λ_max    : from the signal {a:.3g} ± {u:.2g} 1/s, from the model "
                         f"(Benettin) {b:.3g} 1/s: {'agree' if agree else 'DISAGREE'}")
        if s.regimes:
            lines.append("regimes  : "
                         + " -> ".join(f"{lab} (t={t:.1f} s)" for t, lab in s.regimes))
        if s.flags:
            for name, f in s.flags.items():
                lines.append(f"flagged  : {name}: {f['message']} ({f['count']}x, "
                             f"t={f['first_t']:.1f}-{f.get('last_t', f['first_t']):.1f} s)")
        else:
            lines.append("flagged  : nothing")
        if self.record:
            lines.append(f"bag      : {Path(self.record).resolve()}" + self._bag_info())
        lines.append(f"logs     : {self.run_dir}")
        lines.append(f"result   : {'OK' if code == 0 else f'FAILED (exit {code})'}")
        print("\n".join(lines), file=self.out, flush=True)

    def _bag_info(self) -> str:
        try:
            assert self.record is not None  # (called only when recording)
            info = bag_summary(self.record)
            return f" ({info})"
        except Exception as e:  # the summary must not hide the run's result
            return f" (could not read back: {e})"


def _first_sentence(text: str, limit: int = 110) -> str:
    first = text.split(": ")[0] if len(text) > limit else text
    return first if len(first) <= limit else first[:limit - 1] + "…"

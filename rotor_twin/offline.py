"""The twin without DDS: simulate straight into a bag, and analyse a bag directly.

``simulate_to_bag`` runs a scenario as fast as the machine allows and writes the same messages
the simulator node publishes (plus the diagnostics, if asked), stamped in simulation time.
``analyze_bag`` reads any bag with the twin's standard message types and runs the very
:class:`~rotor_twin.pipeline.DiagnosticsPipeline` the diagnostics node runs, so the flags are
the same as live and on replay.
"""
from __future__ import annotations

import json
import os
import time
from collections.abc import Generator
from contextlib import closing
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from rclpy.serialization import serialize_message  # for the (rare) scenario and diagnostics

from rotor_twin.ahead import ahead
from rotor_twin.bag.reader import open_bag
from rotor_twin.bag.writer import BagWriter
from rotor_twin.config import DiagnosticsSection, Scenario
from rotor_twin.pipeline import DiagnosticsPipeline, Update, settings_from_info
from rotor_twin.progress import bar
from rotor_twin.simulation import SimBlock, Simulation
from rotor_twin.streams import StreamEncoder, stamp
from rotor_twin_msgs_py import topics as T
from rotor_twin_msgs_py.blocks import ContractError, SignalBlock, decode_scenario, msg_to_block
from rotor_twin_msgs_py.cdr import ns as _ns
from rotor_twin_msgs_py.diagnostics import to_rclpy
from rotor_twin_msgs_py.qos import profile

ANALYZE_SCHEMA = "rotor-twin/analyze/1"


@dataclass
class SimulateResult:
    """What ``simulate_to_bag`` wrote."""

    path: Path
    samples: int
    messages: int
    simulated_s: float
    wall_s: float


def simulate_to_bag(scenario: Scenario, out: str | Path, duration: float | None = None, *,
                    with_diagnostics: bool = False, progress: bool = False,
                    compression: str = "none", ahead_blocks: int | None = None) -> SimulateResult:
    """Simulate ``scenario`` into a new bag at ``out`` (no DDS); diverging raises DivergenceError.

    The model computes up to ``ahead_blocks`` blocks ahead in a second thread while this one
    encodes and writes (:mod:`rotor_twin.ahead`; the block kernels release the GIL); 0 runs
    both in this thread; None (default): 2 when this process may run on more than one CPU,
    else 0. The bag's messages are the same either way.
    """
    if ahead_blocks is None:
        ahead_blocks = 2 if len(os.sched_getaffinity(0)) > 1 else 0
    elif isinstance(ahead_blocks, bool) or not isinstance(ahead_blocks, int) or ahead_blocks < 0:
        raise ValueError(f"ahead_blocks: must be an integer >= 0 or None (got {ahead_blocks!r})")
    sim = Simulation(scenario)
    enc = StreamEncoder(scenario, sim)
    dur = duration if duration is not None else scenario.simulation.duration
    wall0 = time.perf_counter()
    topics = [T.SCENARIO, T.CLOCK, T.SIGNALS, T.KEYPHASOR, T.JOINT_STATES]
    if with_diagnostics:
        topics.append(T.DIAGNOSTICS)
    pipe = DiagnosticsPipeline(scenario.diagnostics, None) if with_diagnostics else None
    custom = {"rotor_twin": "simulate", "scenario": scenario.scenario.name}
    with BagWriter(out, compression=compression, custom_data=custom) as bag:
        for t in topics:
            bag.add_topic(t.name, t.msgtype, profile(t.qos))
        smsg = enc.scenario_msg()
        if pipe is not None:
            pipe.info = decode_scenario(smsg.data)
        bag.write(T.SCENARIO.name, 0, serialize_message(smsg))
        sim.settle()
        blocks: Generator[SimBlock, None, None] = (
            ahead(sim.blocks(dur), ahead_blocks) if ahead_blocks else sim.blocks(dur))
        # closing: on an error in this loop the model thread is stopped before the bag closes
        with bar(total=dur, unit="sim s", enabled=progress) as pbar, closing(blocks):
            for blk in blocks:
                bag.write_many([(topic, _ns(t), raw) for topic, t, raw in enc.block_msgs(blk)])
                if pipe is not None:
                    sb = SignalBlock(t=blk.t, y=blk.y, names=enc.names, units=enc.units, dt=sim.dt)
                    for upd in pipe.feed(sb):
                        bag.write(T.DIAGNOSTICS.name, _ns(upd.t), serialize_message(
                            to_rclpy(upd.statuses, scenario.scenario.name, stamp(upd.t))))
                pbar.update(len(blk.t) / sim.fs)
        n = bag.message_count
    return SimulateResult(Path(out), sim.samples_out, n, dur, time.perf_counter() - wall0)


# --------------------------------------------------------------------------- analyze


@dataclass
class AnalyzeResult:
    """The diagnostics over a whole bag, plus what the read found."""

    bag: str
    scenario: dict[str, Any]
    updates: list[Update]
    read: dict[str, Any]
    channels: list[str] = field(default_factory=list)

    def transitions(self) -> list[dict[str, Any]]:
        """Flag raised / cleared events in time order."""
        out: list[dict[str, Any]] = []
        active: set[str] = set()
        for u in self.updates:
            now = set(u.flags)
            for f in sorted(now - active):
                out.append({"t": u.t, "flag": f, "event": "raised"})
            for f in sorted(active - now):
                out.append({"t": u.t, "flag": f, "event": "cleared"})
            active = now
        return out

    def to_json(self) -> dict[str, Any]:
        """The stable, documented JSON (see docs/analyze-json.md)."""
        return {
            "schema": ANALYZE_SCHEMA,
            "bag": self.bag,
            "read": self.read,
            "scenario": {k: self.scenario.get(k) for k in ("scenario", "model", "paper")
                         if k in self.scenario},
            "channels": self.channels,
            "updates": [u.to_dict() for u in self.updates],
            "transitions": self.transitions(),
        }


def analyze_bag(path: str | Path, settings: DiagnosticsSection | None = None) -> AnalyzeResult:
    """Run the diagnostics pipeline over every signal block of a bag (no DDS)."""
    info: dict[str, Any] = {}
    pipe: DiagnosticsPipeline | None = None
    updates: list[Update] = []
    with open_bag(path) as bag:
        wanted = [t for t in (T.SCENARIO.name, T.SIGNALS.name) if t in bag.topics]
        if T.SIGNALS.name not in wanted:
            from rotor_twin.bag.errors import BagError

            raise BagError(f"{path}: no {T.SIGNALS.name} topic "
                           f"(has: {', '.join(sorted(bag.topics))})")
        for m in bag.messages(wanted):
            if m.topic == T.SCENARIO.name:
                try:
                    info = decode_scenario(m.decoded.data)
                except ContractError:
                    info = {}
                if pipe is not None:
                    pipe.info = info
                continue
            try:
                block = msg_to_block(m.decoded)
            except ContractError:
                continue
            if pipe is None:
                pipe = DiagnosticsPipeline(settings or settings_from_info(info), info)
            updates.extend(pipe.feed(block))
        report = bag.report
        read = {"complete": bool(report.complete), "messages": report.messages,
                "problem": report.problem, "summary": report.summary()}
    return AnalyzeResult(bag=str(path), scenario=info, updates=updates, read=read,
                         channels=list(pipe.channels or []) if pipe else [])


def write_json(result: AnalyzeResult, out: str | Path) -> None:
    """Write the analyze JSON."""
    Path(out).write_text(json.dumps(result.to_json(), indent=1, default=float))


def status_lines(result: AnalyzeResult) -> list[str]:
    """Human-readable lines: one per update with its regime and flags."""
    lines = []
    for u in result.updates:
        by = {s.name: s for s in u.statuses}
        reg = by.get("regime")
        spec = by.get("spectrum")
        parts = [f"t={u.t:8.2f} s"]
        if reg is not None:
            parts.append(f"regime: {reg.message}")
        if spec is not None:
            parts.append(f"spectrum: {spec.message}")
        parts.append("flags: " + (", ".join(u.flags) if u.flags else "-"))
        lines.append("  ".join(parts))
    return lines


__all__ = ["ANALYZE_SCHEMA", "AnalyzeResult", "SimulateResult", "analyze_bag",
           "simulate_to_bag", "status_lines", "write_json"]

"""What the simulator publishes, built once for the live node and the offline ``simulate``.

:class:`StreamEncoder` turns a :class:`~rotor_twin.simulation.SimBlock` into the twin's
messages (rclpy message classes, which need no running ROS graph): the full-rate signal block,
the decimated JointState, keyphasor TimeReferences and ``/clock``. The node publishes them; the
offline path serializes them to CDR and writes them into a bag, stamped in simulation time.
"""
from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np
from builtin_interfaces.msg import Time
from std_msgs.msg import String

from rotor_twin import __version__
from rotor_twin.config import Scenario, param_table
from rotor_twin.simulation import SimBlock, Simulation
from rotor_twin_msgs_py import cdr
from rotor_twin_msgs_py import topics as T
from rotor_twin_msgs_py.blocks import SignalBlock, block_to_cdr, encode_scenario


def stamp(t: float) -> Any:
    """``builtin_interfaces/Time`` for simulation time ``t`` [s] (clipped at 0)."""
    n = cdr.ns(t)
    return Time(sec=n // 1_000_000_000, nanosec=n % 1_000_000_000)


def joint_map(model: Any) -> list[tuple[str, int, int, int]]:
    """(joint, position column, velocity column, effort column) per DOF; -1 where absent."""
    joints: dict[str, list[int]] = {}
    for i, c in enumerate(model.channels):
        if not c.dof:
            continue
        slot = {"position": 0, "angle": 0, "velocity": 1, "speed": 1, "effort": 2}.get(c.quantity)
        if slot is None:
            continue
        joints.setdefault(c.dof, [-1, -1, -1])[slot] = i
    return [(k, v[0], v[1], v[2]) for k, v in joints.items()]


def scenario_info(scenario: Scenario, sim: Simulation) -> dict[str, Any]:
    """The JSON description carried by the latched scenario topic (and bag reports)."""
    model = sim.model
    info = model.describe()
    sp = scenario.speed
    info.update({
        "scenario": scenario.scenario.name,
        "description": scenario.scenario.description,
        "source": scenario.source,
        "software": f"rotor-twin {__version__}",
        "params": {r["name"]: getattr(model.params, r["name"])
                   for r in param_table(type(model.params))},
        "sample_rate": sim.fs,
        "base_frequencies_hz": model.base_frequencies(sim.speed_at(0.0)),
        "speed_profile": {"profile": sp.profile, "value": sp.value, "start": sp.start,
                          "end": sp.end, "t_start": sp.t_start, "t_end": sp.t_end},
        "diagnostics": dataclasses.asdict(scenario.diagnostics),
    })
    return info


class StreamEncoder:
    """Builds the twin's messages for each simulated block (see the module docstring)."""

    def __init__(self, scenario: Scenario, sim: Simulation) -> None:
        self.scenario = scenario
        self.sim = sim
        model = sim.model
        self.names = tuple(c.name for c in model.channels)
        self.units = tuple(c.unit for c in model.channels)
        self.joints = joint_map(model)
        self.joint_names = [j[0] for j in self.joints]
        rate = scenario.simulation.joint_state_rate
        self.decimate = max(1, int(round(sim.fs / rate))) if rate > 0 else 0
        self.samples = 0

    def scenario_msg(self) -> Any:
        """The latched scenario description."""
        return String(data=encode_scenario(scenario_info(self.scenario, self.sim)))

    def block_msgs(self, blk: SimBlock) -> list[tuple[str, float, bytes]]:
        """``(topic, simulation time, serialized message)`` for one block, in publication order.

        Serialized directly (:mod:`rotor_twin_msgs_py.cdr`): rclpy publishers take the bytes as
        they are, and the bag stores them as they are.
        """
        t_end = float(blk.t[-1])
        out: list[tuple[str, float, bytes]] = [
            (T.CLOCK.name, t_end, cdr.clock(t_end)),
            (T.SIGNALS.name, t_end, block_to_cdr(SignalBlock(
                t=blk.t, y=blk.y, names=self.names, units=self.units, dt=self.sim.dt))),
        ]
        if blk.events:
            by_shaft: dict[str, list[int]] = {}  # one vectorised encoding per shaft
            for i, (shaft, _) in enumerate(blk.events):
                by_shaft.setdefault(shaft, []).append(i)
            raws: list[bytes] = [b""] * len(blk.events)
            for shaft, idx in by_shaft.items():
                times = [blk.events[i][1] for i in idx]
                for i, raw in zip(idx, cdr.time_references(times, shaft, T.FRAME_ID)):
                    raws[i] = raw
            out += [(T.KEYPHASOR.name, te, raw) for (_, te), raw in zip(blk.events, raws)]
        if self.decimate and self.joints:
            first = (-self.samples) % self.decimate
            rows = blk.y[first::self.decimate]
            stamps = blk.t[first::self.decimate]
            cols = np.array([[j[1], j[2], j[3]] for j in self.joints])  # (joints, 3), -1: none
            vals = np.where(cols[None] >= 0, rows[:, np.maximum(cols, 0)], 0.0)  # (rows, joints, 3)
            raws = cdr.joint_states(stamps, T.FRAME_ID, self.joint_names,
                                    vals[:, :, 0], vals[:, :, 1], vals[:, :, 2])
            out += [(T.JOINT_STATES.name, float(ti), raw) for ti, raw in zip(stamps, raws)]
        self.samples += len(blk.t)
        return out

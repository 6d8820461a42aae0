"""The wire contract: every topic the twin publishes, with its standard message type and QoS.

Only standard message types from ROS 2 ``common_interfaces`` are used, so any ROS 2 tool
(Foxglove, PlotJuggler, rqt, a plain rclpy node) subscribes without this package.
"""
from __future__ import annotations

from dataclasses import dataclass

NAMESPACE = "/rotor_twin"


@dataclass(frozen=True)
class Topic:
    """A topic: name, ROS message type, QoS profile name (see :mod:`rotor_twin_msgs_py.qos`)."""

    name: str
    msgtype: str
    qos: str
    description: str


SIGNALS = Topic(f"{NAMESPACE}/signals", "std_msgs/msg/Float64MultiArray", "signals",
                "full-rate blocks of samples: column 0 is simulation time [s], the others the "
                "model's channels in SI; channel names and units in layout.dim[1].label")
JOINT_STATES = Topic(f"{NAMESPACE}/joint_states", "sensor_msgs/msg/JointState", "sensor",
                     "decimated per-sample view for plotting tools: one joint per DOF, "
                     "position [m or rad], velocity [m/s or rad/s], effort [N or N m]")
KEYPHASOR = Topic(f"{NAMESPACE}/keyphasor", "sensor_msgs/msg/TimeReference", "events",
                  "once-per-revolution event of each shaft (source = shaft name); header.stamp "
                  "and time_ref = the simulation time of the zero crossing of the shaft angle")
SCENARIO = Topic(f"{NAMESPACE}/scenario", "std_msgs/msg/String", "latched",
                 "JSON: scenario name, model, paper, channels, shafts, parameters (latched)")
SPECTRUM = Topic(f"{NAMESPACE}/spectrum", "std_msgs/msg/Float64MultiArray", "sensor",
                 "latest amplitude spectrum of the first analysed channel: "
                 "columns f [Hz], A [unit]")
POINCARE = Topic(f"{NAMESPACE}/poincare", "std_msgs/msg/Float64MultiArray", "sensor",
                 "latest stroboscopic Poincaré points of the analysed x-y pair: columns x, y [m]")
DIAGNOSTICS = Topic("/diagnostics", "diagnostic_msgs/msg/DiagnosticArray", "diagnostics",
                    "one DiagnosticStatus per analysis (spectrum, poincare, lyapunov, regime, "
                    "combination, model) with machine-readable key/values")
CLOCK = Topic("/clock", "rosgraph_msgs/msg/Clock", "clock", "simulation time")
READY = Topic(f"{NAMESPACE}/ready", "std_msgs/msg/String", "latched",
              "start-up handshake: a recorder names itself once every publisher it expects is "
              "matched, and the simulator starts only then, so a recording misses nothing")

ALL_TOPICS: tuple[Topic, ...] = (SIGNALS, JOINT_STATES, KEYPHASOR, SCENARIO, SPECTRUM, POINCARE,
                                 DIAGNOSTICS, CLOCK, READY)
RECORDED: tuple[Topic, ...] = tuple(t for t in ALL_TOPICS if t is not READY)
"""What a recorder records by default (the handshake is not data)."""
BY_NAME = {t.name: t for t in ALL_TOPICS}

# DiagnosticStatus names (hardware_id is the scenario name)
STATUS_PREFIX = "rotor_twin"
STATUS_NAMES = ("spectrum", "poincare", "lyapunov", "regime", "combination", "model")

# frame ids
FRAME_ID = "rotor_twin"

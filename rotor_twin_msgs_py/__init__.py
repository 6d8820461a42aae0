"""The rotor-twin wire contract: topics, QoS, channel encoding (no dependency on the twin)."""
from __future__ import annotations

from rotor_twin_msgs_py.blocks import (
    ContractError,
    SignalBlock,
    block_to_rclpy,
    block_to_rosbags,
    decode_scenario,
    encode_scenario,
    msg_to_block,
    parse_labels,
)
from rotor_twin_msgs_py.qos import PROFILES, QosSpec, profile
from rotor_twin_msgs_py.tables import (
    POINCARE_COLUMNS,
    SPECTRUM_COLUMNS,
    Table,
    msg_to_table,
    table_to_rclpy,
    table_to_rosbags,
)
from rotor_twin_msgs_py.topics import (
    ALL_TOPICS,
    BY_NAME,
    CLOCK,
    DIAGNOSTICS,
    JOINT_STATES,
    KEYPHASOR,
    POINCARE,
    READY,
    RECORDED,
    SCENARIO,
    SIGNALS,
    SPECTRUM,
    Topic,
)

__all__ = [
    "ALL_TOPICS", "BY_NAME", "CLOCK", "DIAGNOSTICS", "JOINT_STATES", "KEYPHASOR", "POINCARE",
    "POINCARE_COLUMNS", "PROFILES", "READY", "RECORDED", "SCENARIO", "SIGNALS", "SPECTRUM",
    "SPECTRUM_COLUMNS", "ContractError", "QosSpec", "SignalBlock", "Table", "Topic",
    "block_to_rclpy", "block_to_rosbags", "decode_scenario", "encode_scenario", "msg_to_block",
    "msg_to_table", "parse_labels", "profile", "table_to_rclpy", "table_to_rosbags",
]

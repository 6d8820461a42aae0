"""QoS profiles of the contract, as plain data, convertible to rclpy and to rosbag2 metadata."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class QosSpec:
    """A QoS profile as plain data (reliability, durability, history depth)."""

    reliability: str  # "reliable" | "best_effort"
    durability: str  # "volatile" | "transient_local"
    depth: int

    def to_rclpy(self) -> Any:
        """The equivalent ``rclpy.qos.QoSProfile``."""
        from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

        return QoSProfile(
            history=HistoryPolicy.KEEP_LAST,
            depth=self.depth,
            reliability=(ReliabilityPolicy.RELIABLE if self.reliability == "reliable"
                         else ReliabilityPolicy.BEST_EFFORT),
            durability=(DurabilityPolicy.TRANSIENT_LOCAL if self.durability == "transient_local"
                        else DurabilityPolicy.VOLATILE),
        )

    def to_rosbags(self) -> Any:
        """The equivalent ``rosbags.interfaces.Qos`` (recorded in ``metadata.yaml``)."""
        from rosbags.interfaces import (
            Qos,
            QosDurability,
            QosHistory,
            QosLiveliness,
            QosReliability,
            QosTime,
        )

        zero = QosTime(0, 0)
        return Qos(
            history=QosHistory.KEEP_LAST,
            depth=self.depth,
            reliability=(QosReliability.RELIABLE if self.reliability == "reliable"
                         else QosReliability.BEST_EFFORT),
            durability=(QosDurability.TRANSIENT_LOCAL if self.durability == "transient_local"
                        else QosDurability.VOLATILE),
            deadline=zero,
            lifespan=zero,
            liveliness=QosLiveliness.AUTOMATIC,
            liveliness_lease_duration=zero,
            avoid_ros_namespace_conventions=False,
        )


PROFILES: dict[str, QosSpec] = {
    # reliable with a deep queue: blocks are few (20/s) but must not be lost
    "signals": QosSpec("reliable", "volatile", 200),
    "sensor": QosSpec("reliable", "volatile", 20),
    "events": QosSpec("reliable", "volatile", 200),
    "latched": QosSpec("reliable", "transient_local", 1),
    "diagnostics": QosSpec("reliable", "volatile", 50),
    "clock": QosSpec("best_effort", "volatile", 1),
}


def profile(name: str) -> QosSpec:
    """The profile called ``name``."""
    return PROFILES[name]

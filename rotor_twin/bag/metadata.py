"""What a bag says about itself: ``metadata.yaml`` (read and written), topics and their QoS.

The rosbag2 metadata file (version 9, as ROS 2 Jazzy writes it) is written by
:func:`bag_metadata` + :func:`write_metadata` and read by :func:`load_metadata`; recorded
``offered_qos_profiles`` become the player's :class:`~rotor_twin_msgs_py.qos.QosSpec` through
:func:`qos_from_profiles`. The ``custom_data`` keys below record whether the recorder closed
the bag and whether (and why) it was repaired.
"""
from __future__ import annotations

import os
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml
from rosbags.interfaces import Qos
from rosbags.rosbag2.metadata import dump_qos_v9, parse_qos

from rotor_twin.bag.errors import BagMetadataError
from rotor_twin_msgs_py.qos import QosSpec

#: ``custom_data`` key that says whether the recorder closed the bag.
STATE_KEY = "rotor_twin.state"
STATE_RECORDING = "recording"
STATE_COMPLETE = "complete"
STATE_REPAIRED = "repaired"
#: ``custom_data`` keys of a repaired bag: what was wrong, and whether every message survived.
REPAIR_KEY = "rotor_twin.repair"
REPAIR_LOSSLESS_KEY = "rotor_twin.repair_lossless"
METADATA_FILE = "metadata.yaml"
ROSBAG2_VERSION = 9
ROS_DISTRO = "jazzy"


@dataclass(frozen=True)
class BagTopic:
    """A topic of a bag: type, message count, recorded QoS and embedded definition."""

    name: str
    msgtype: str
    message_count: int
    qos: QosSpec | None
    qos_profiles: tuple[dict[str, Any], ...] = ()
    msgdef: str = ""
    msgdef_encoding: str = ""
    type_hash: str = ""


def qos_from_profiles(profiles: Any) -> tuple[QosSpec | None, tuple[dict[str, Any], ...]]:
    """The player's QoS from recorded ``offered_qos_profiles`` (list, YAML text, v8 or v9)."""
    if not profiles:
        return None, ()
    try:
        qos = (list(profiles) if isinstance(profiles, (list, tuple))
               and all(isinstance(q, Qos) for q in profiles) else parse_qos(profiles))
    except Exception:
        return None, ()
    if not qos:
        return None, ()
    rel = ("reliable" if all(q.reliability.name == "RELIABLE" for q in qos) else "best_effort")
    dur = ("transient_local" if all(q.durability.name == "TRANSIENT_LOCAL" for q in qos)
           else "volatile")
    depth = max(int(q.depth) for q in qos) or 10  # rosbag2 often records depth 0 (unknown)
    return QosSpec(rel, dur, depth), tuple(dict(d) for d in dump_qos_v9(qos))


@dataclass
class ReaderMetadata:
    """The parts of ``metadata.yaml`` the reader uses."""

    storage: str
    files: list[str]
    topics: dict[str, dict[str, Any]]
    message_count: int | None
    compression_mode: str
    compression_format: str
    custom: dict[str, str]


def load_metadata(bag: Path) -> ReaderMetadata:
    """Parse ``metadata.yaml``; raise BagMetadataError (one line) if it is unusable."""
    path = bag / METADATA_FILE
    try:
        doc = yaml.safe_load(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as e:
        raise BagMetadataError(f"{path}: cannot read ({getattr(e, 'strerror', None) or e})") \
            from None
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        at = f" at line {mark.line + 1}" if mark is not None else ""
        raise BagMetadataError(f"{path}: not valid YAML{at}") from None
    try:
        info = doc["rosbag2_bagfile_information"]
        version = int(info["version"])
        if version > 9:
            raise BagMetadataError(f"{path}: rosbag2 metadata version {version} is newer than "
                                   "9 (the newest this reader knows)")
        storage = str(info["storage_identifier"])
        files = [str(x) for x in info["relative_file_paths"]]
        topics: dict[str, dict[str, Any]] = {}
        for t in info.get("topics_with_message_count") or []:
            tm = t["topic_metadata"]
            topics[str(tm["name"])] = {
                "type": str(tm["type"]),
                "serialization_format": str(tm.get("serialization_format", "cdr")),
                "qos": tm.get("offered_qos_profiles") or [],
                "hash": str(tm.get("type_description_hash") or ""),
                "count": int(t.get("message_count", 0)),
            }
        count = info.get("message_count")
        mode = str(info.get("compression_mode") or "").lower()
        custom = info.get("custom_data") or {}
        return ReaderMetadata(storage, files, topics, None if count is None else int(count),
                              "" if mode == "none" else mode,
                              str(info.get("compression_format") or ""),
                              {str(k): str(v) for k, v in dict(custom).items()})
    except BagMetadataError:
        raise
    except (KeyError, TypeError, ValueError, AttributeError) as e:
        raise BagMetadataError(f"{path}: not rosbag2 metadata (missing or invalid "
                               f"{e.args[0] if isinstance(e, KeyError) else 'entry'})") from None


def natural_key(p: Path) -> tuple[Any, ...]:
    """Sort key of storage file names in split order (``bag_2`` before ``bag_10``)."""
    return tuple(int(s) if s.isdigit() else s for s in re.split(r"(\d+)", p.name))


def qos_profiles_v9(qos: Sequence[QosSpec]) -> list[dict[str, Any]]:
    """``offered_qos_profiles`` entries (rosbag2 v9 layout) for the given profiles."""
    return [dict(d) for d in dump_qos_v9([q.to_rosbags() for q in qos])]


def qos_yaml(profiles: list[dict[str, Any]]) -> str:
    """The YAML text rosbag2 stores in an MCAP channel's ``offered_qos_profiles``."""
    if not profiles:
        return ""
    return dump_yaml(profiles).strip()


_DUMPER = getattr(yaml, "CSafeDumper", yaml.SafeDumper)
"""libyaml's emitter where PyYAML has it (10x faster than the pure-Python one; the metadata
file is rewritten at every flush of a recording)."""


def dump_yaml(data: Any) -> str:
    """YAML text in rosbag2's layout (block style, keys in insertion order)."""
    return yaml.dump(data, Dumper=_DUMPER, default_flow_style=False, sort_keys=False)


@dataclass(frozen=True)
class TopicEntry:
    """One topic as recorded in ``metadata.yaml``."""

    name: str
    msgtype: str
    qos_profiles: tuple[dict[str, Any], ...]
    type_hash: str
    message_count: int


@dataclass(frozen=True)
class FileEntry:
    """One storage file of a bag with its message count and time range (ns)."""

    path: str
    start_ns: int
    end_ns: int
    message_count: int


def bag_metadata(storage: str, files: Sequence[FileEntry], topics: Sequence[TopicEntry],
                 custom_data: Mapping[str, str] | None = None,
                 compression_mode: str = "", compression_format: str = "") -> dict[str, Any]:
    """The ``metadata.yaml`` content (rosbag2 version 9) as a plain dict."""
    counted = [f for f in files if f.message_count]
    start = min((f.start_ns for f in counted), default=0)
    end = max((f.end_ns for f in counted), default=0)
    count = sum(f.message_count for f in files)
    return {"rosbag2_bagfile_information": {
        "version": ROSBAG2_VERSION,
        "storage_identifier": storage,
        "duration": {"nanoseconds": max(0, end - start)},
        "starting_time": {"nanoseconds_since_epoch": start},
        "message_count": count,
        "topics_with_message_count": [
            {"topic_metadata": {"name": t.name, "type": t.msgtype,
                                "serialization_format": "cdr",
                                "offered_qos_profiles": [dict(q) for q in t.qos_profiles],
                                "type_description_hash": t.type_hash},
             "message_count": t.message_count} for t in topics],
        "compression_format": compression_format,
        "compression_mode": compression_mode,
        "relative_file_paths": [f.path for f in files],
        "files": [{"path": f.path,
                   "starting_time": {"nanoseconds_since_epoch":
                                     f.start_ns if f.message_count else 0},
                   "duration": {"nanoseconds": max(0, f.end_ns - f.start_ns)},
                   "message_count": f.message_count} for f in files],
        "custom_data": dict(custom_data) if custom_data else None,
        "ros_distro": ROS_DISTRO,
    }}


def write_metadata(bag_dir: str | os.PathLike[str], metadata: Mapping[str, Any],
                   fsync: bool = False) -> Path:
    """Write ``metadata.yaml`` atomically (temporary file, then rename); return its path."""
    path = Path(bag_dir) / METADATA_FILE
    tmp = path.with_name(METADATA_FILE + ".tmp")
    text = dump_yaml(dict(metadata))
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(text)
        if fsync:
            f.flush()
            os.fsync(f.fileno())
    os.replace(tmp, path)
    return path


__all__ = [
    "METADATA_FILE", "REPAIR_KEY", "REPAIR_LOSSLESS_KEY", "ROSBAG2_VERSION", "ROS_DISTRO",
    "STATE_COMPLETE", "STATE_KEY", "STATE_RECORDING", "STATE_REPAIRED", "BagTopic", "FileEntry",
    "ReaderMetadata", "TopicEntry", "bag_metadata", "dump_yaml", "load_metadata", "natural_key",
    "qos_from_profiles", "qos_profiles_v9", "qos_yaml", "write_metadata",
]

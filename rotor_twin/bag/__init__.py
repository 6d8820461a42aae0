"""rosbag2 bag I/O without ROS: record (MCAP), read (MCAP, SQLite3), recover, replay timing.

Pure Python on ``mcap``, ``rosbags`` and PyYAML; no rclpy, no DDS. The rclpy recorder and
player nodes are thin shells around :class:`BagWriter`, :func:`open_bag` and
:func:`schedule`. See ``docs/bags.md`` for the bag layout and the loss bound.

Modules (after the model of ``rosbags.rosbag2``; this ``__init__`` is the public face):

=======================  ==================================================================
``errors``               the one exception family (:class:`BagError`), one-line messages
``interfaces``           :class:`BagMessage`, :class:`ReadReport`: what a read hands out
``metadata``             ``metadata.yaml`` read and written, :class:`BagTopic`, recorded QoS
``typestore``            the type stores that decode payloads (Jazzy's, or the bag's own)
``mcap_parse``           the tolerant MCAP record layer (field decoding, chunks, CRC)
``storage_mcap``         MCAP files: read through the index or rebuilt by a scan
``storage_sqlite3``      SQLite3 databases: through ``rosbags``, or salvaged row by row
``reader``               :class:`BagReader`, :func:`open_bag`: picks the storage, reports
``mcap_records``         the writer's lean MCAP message path (same bytes as ``mcap``'s)
``spool``                the writer's file sink: a valid MCAP after every flush
``writer``               :class:`BagWriter`: recording with a bounded loss on SIGKILL
``recovery``             :func:`repair_bag`, :func:`copy_bag`, :func:`rebuild_metadata`
``playback``             :func:`schedule`, :func:`play`: the player's timing
=======================  ==================================================================
"""
from __future__ import annotations

from rotor_twin.bag.errors import (
                                   BagDamagedError,
                                   BagDecodeError,
                                   BagError,
                                   BagIncompleteError,
                                   BagMetadataError,
                                   BagNotFoundError,
                                   BagTopicError,
                                   BagWriterError,
                                   EmptyBagError,
                                   NotABagError,
                                   PlaybackError,
                                   UnknownMessageTypeError,
                                   UnsupportedBagError,
)
from rotor_twin.bag.interfaces import BagMessage, ReadReport
from rotor_twin.bag.metadata import BagTopic
from rotor_twin.bag.playback import PlaybackEvent, PlaybackOptions, PlaybackStats, play, schedule
from rotor_twin.bag.reader import BagReader, MessageStream, bag_summary, open_bag, read_messages
from rotor_twin.bag.recovery import copy_bag, rebuild_metadata, repair_bag
from rotor_twin.bag.typestore import jazzy_typestore
from rotor_twin.bag.writer import BagWriter, TopicHandle

__all__ = [
    "BagDamagedError", "BagDecodeError", "BagError", "BagIncompleteError", "BagMessage",
    "BagMetadataError", "BagNotFoundError", "BagReader", "BagTopic", "BagTopicError",
    "BagWriter", "BagWriterError", "EmptyBagError", "MessageStream", "NotABagError",
    "PlaybackError", "PlaybackEvent", "PlaybackOptions", "PlaybackStats", "ReadReport",
    "TopicHandle", "UnknownMessageTypeError", "UnsupportedBagError", "bag_summary", "copy_bag",
    "jazzy_typestore", "open_bag", "play", "read_messages", "rebuild_metadata", "repair_bag",
    "schedule",
]

"""Type stores that decode CDR payloads: ROS 2 Jazzy's standard types, or a bag's own definitions.

:func:`jazzy_typestore` is the shared rosbags store of the Jazzy standard messages (the writer
takes its definitions and hashes from it). :class:`TypeStores` picks, per topic, the store that
decodes it: Jazzy's when the type is standard and its hash matches (or is not recorded), else
one built from the definition embedded in the bag.
"""
from __future__ import annotations

from typing import Any

from rosbags.typesys import Stores, get_types_from_idl, get_types_from_msg, get_typestore

from rotor_twin.bag.errors import UnknownMessageTypeError
from rotor_twin.bag.metadata import BagTopic

_typestore: Any = None


def jazzy_typestore() -> Any:
    """The shared rosbags type store of ROS 2 Jazzy's standard messages (built once)."""
    global _typestore
    if _typestore is None:
        _typestore = get_typestore(Stores.ROS2_JAZZY)
    return _typestore


class TypeStores:
    """Picks the type store that decodes each topic: Jazzy's, or one built from the bag."""

    def __init__(self) -> None:
        self._stores: dict[tuple[str, str], Any] = {}

    def store_for(self, topic: BagTopic) -> Any:
        """The type store that decodes ``topic`` (built once per type and hash)."""
        key = (topic.msgtype, topic.type_hash)
        if key in self._stores:
            return self._stores[key]
        jz = jazzy_typestore()
        known = topic.msgtype in jz.types
        store = None
        if known and (not topic.type_hash or not topic.msgdef
                      or jz.hash_rihs01(topic.msgtype) == topic.type_hash):
            store = jz
        elif topic.msgdef:
            store = self._from_definition(topic)
        elif known:
            store = jz
        if store is None:
            raise UnknownMessageTypeError(
                f"topic {topic.name}: message type {topic.msgtype} is not a ROS 2 Jazzy "
                "standard type and the bag carries no definition for it")
        self._stores[key] = store
        return store

    @staticmethod
    def _from_definition(topic: BagTopic) -> Any:
        try:
            store = get_typestore(Stores.EMPTY)
            if topic.msgdef_encoding in ("ros2idl", "omgidl"):
                sep = "=" * 80 + "\n"
                types: dict[str, Any] = {}
                parts = (topic.msgdef.split(sep)[1:] if topic.msgdef.startswith(sep + "IDL: ")
                         else [topic.msgdef])
                for part in parts:
                    if part.startswith("IDL: "):
                        part = part.split("\n", 1)[1]
                    types.update(get_types_from_idl(part))
            else:
                types = get_types_from_msg(topic.msgdef, topic.msgtype)
            store.register(types)
        except Exception as e:
            raise UnknownMessageTypeError(
                f"topic {topic.name}: the bag's definition of {topic.msgtype} does not parse "
                f"({type(e).__name__})") from None
        if topic.msgtype not in store.types:
            raise UnknownMessageTypeError(f"topic {topic.name}: the bag's definition does not "
                                          f"define {topic.msgtype}")
        return store


__all__ = ["TypeStores", "jazzy_typestore"]

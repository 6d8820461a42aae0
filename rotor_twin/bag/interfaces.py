"""What a read hands out: :class:`BagMessage` (raw CDR, decoded lazily) and :class:`ReadReport`.

The report says how many messages a read returned, whether the bag was complete and, if not,
what is wrong where (one line); the storage sources add their findings to it as they read.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from rotor_twin.bag.errors import BagIncompleteError
from rotor_twin.bag.metadata import METADATA_FILE
from rotor_twin.bag.typestore import jazzy_typestore


class BagMessage:
    """One message: topic, type, log time [ns], raw CDR bytes and the lazily decoded object."""

    __slots__ = ("topic", "msgtype", "timestamp_ns", "raw", "publish_time_ns", "_decoder",
                 "_decoded")

    def __init__(self, topic: str, msgtype: str, timestamp_ns: int, raw: bytes,
                 publish_time_ns: int | None = None,
                 decoder: Callable[[BagMessage], Any] | None = None) -> None:
        self.topic = topic
        self.msgtype = msgtype
        self.timestamp_ns = timestamp_ns
        self.raw = raw
        self.publish_time_ns = timestamp_ns if publish_time_ns is None else publish_time_ns
        self._decoder = decoder
        self._decoded: Any = _UNSET

    @property
    def decoded(self) -> Any:
        """The message as a rosbags object (decoded on first access, then cached)."""
        if self._decoded is _UNSET:
            if self._decoder is None:
                self._decoded = jazzy_typestore().deserialize_cdr(self.raw, self.msgtype)
            else:
                self._decoded = self._decoder(self)
        return self._decoded

    def __repr__(self) -> str:
        return (f"BagMessage(topic={self.topic!r}, msgtype={self.msgtype!r}, "
                f"timestamp_ns={self.timestamp_ns}, raw=<{len(self.raw)} bytes>)")


_UNSET = object()


@dataclass
class ReadReport:
    """What a read found: counts so far, completeness and the problem (one line) if any.

    ``complete`` is final once ``finished`` is True (a corrupt chunk of an indexed bag is only
    found when it is read). ``messages`` and ``topics`` count what the current read returned.
    ``problem`` is None for a clean bag, else a one-line description of every issue; an issue
    that loses no data (a missing ``metadata.yaml``) leaves ``complete`` True.
    """

    path: Path
    storage: str
    complete: bool
    messages: int = 0
    topics: dict[str, int] = field(default_factory=dict)
    problem: str | None = None
    damage_offset: int | None = None  # where the read stopped at damage (a skip is not a stop)
    damage_file: str | None = None
    expected_messages: int | None = None
    start_ns: int | None = None
    end_ns: int | None = None
    metadata: str = METADATA_FILE
    finished: bool = False
    issues: list[str] = field(default_factory=list)
    _stopped: bool = field(default=False, repr=False)

    def _add(self, issue: str, *, loses_data: bool, offset: int | None = None,
             file: str | None = None) -> None:
        if issue not in self.issues:
            self.issues.append(issue)
        self.problem = "; ".join(self.issues)
        if loses_data:
            self.complete = False
        if offset is not None and self.damage_offset is None:
            self.damage_offset, self.damage_file = offset, file

    def summary(self) -> str:
        """One line for a user: what was read and, if anything is wrong, what and where."""
        n = f"{self.messages} message{'s' * (self.messages != 1)}"
        where = ""
        if self.damage_offset is not None:
            where = f" up to byte offset {self.damage_offset}"
            if self.damage_file:
                where += f" of {self.damage_file}"
        if not self.finished:
            return f"{self.path}: read {n} so far (the read did not reach the end of the bag)"
        if self.complete and not self.problem:
            return f"{self.path}: read {n} on {len(self.topics)} topics; the bag is complete"
        if self.complete:
            return f"{self.path}: read {n} on {len(self.topics)} topics; note: {self.problem}"
        return f"{self.path}: read {n}{where}: {self.problem}; the bag is incomplete"

    def raise_if_incomplete(self) -> None:
        """Raise :class:`BagIncompleteError` with :meth:`summary` unless every message was read."""
        if not self.finished or not self.complete:
            raise BagIncompleteError(self.summary())


__all__ = ["BagMessage", "ReadReport"]

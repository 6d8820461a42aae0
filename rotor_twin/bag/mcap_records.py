"""A leaner MCAP message path: the stock ``mcap`` writer, with Message records packed in one call.

``mcap.writer.Writer.add_message`` (mcap 1.6.0, pinned) builds a ``Message`` dataclass and
writes it field by field through ``RecordBuilder`` (five ``struct.pack`` calls, a seek back to
patch the record length), then updates the chunk's message index and the statistics: about
5 µs of Python per message. A bag of the spiral bevel model at 10 kHz holds ~700 messages per
simulated second (three keyphasors), so that alone cost ~4 ms per simulated second.

:class:`LeanWriter` overrides only the message path, for chunked output (how
:class:`rotor_twin.bag.writer.BagWriter` uses it): the record header (opcode, length,
channel id, sequence, log time, publish time) is one ``Struct.pack``, followed by the payload,
appended to the open chunk's buffer; the chunk's message index, its time range, the file's
statistics and the chunk-size check are updated exactly as the stock code does. Every other
record (schemas, channels, chunks, indexes, summary) is still written by the stock writer.
The chunk's message indexes are :class:`PackedMessageIndex` records, which write themselves in
one ``struct.pack`` instead of two calls per entry. The bytes written are identical to the
stock writer's (tested in tests/bag/test_bag_mcap_records.py by writing the same messages
through both).

The override reads three private attributes of the stock writer (``_Writer__chunk_builder``,
``_Writer__statistics``, ``_Writer__chunk_size``) and calls ``_Writer__finalize_chunk``; the
constructor checks that they exist, so an mcap release that renames them fails loudly at
``open`` (never silently with a wrong file), and the byte-identity test pins the behaviour.
"""
from __future__ import annotations

import struct
from collections.abc import Callable, Iterable
from itertools import chain
from typing import Any

from mcap.opcode import Opcode
from mcap.records import MessageIndex
from mcap.writer import Writer

__all__ = ["LeanWriter", "MESSAGE_HEADER", "PackedMessageIndex"]

#: Message record header: opcode u8, record length u64, then the Message fields channel_id u16,
#: sequence u32, log_time u64, publish_time u64 (MCAP spec, "Message (op=0x05)").
MESSAGE_HEADER = struct.Struct("<BQHIQQ")
_FIELDS = MESSAGE_HEADER.size - 9  # bytes of the fixed Message fields (22)
_OP = int(Opcode.MESSAGE)
_INDEX_HEADER = struct.Struct("<BQHI")  # opcode, record length, channel_id, records length


class PackedMessageIndex(MessageIndex):
    """``MessageIndex`` (MCAP op=0x07) that writes its record in one ``struct.pack`` call."""

    def write(self, stream: Any) -> None:
        n = len(self.records)
        stream.write(_INDEX_HEADER.pack(int(Opcode.MESSAGE_INDEX), 6 + 16 * n, self.channel_id,
                                        16 * n)
                     + struct.pack(f"<{2 * n}Q", *chain.from_iterable(self.records)))


class LeanWriter(Writer):
    """``mcap.writer.Writer`` whose chunked message path packs each record in one call."""

    # the private members of mcap 1.6's Writer that the message path uses (checked below)
    _Writer__chunk_builder: Any
    _Writer__statistics: Any
    _Writer__chunk_size: int
    _Writer__finalize_chunk: Callable[[], None]

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        for name in ("_Writer__chunk_builder", "_Writer__statistics", "_Writer__chunk_size",
                     "_Writer__finalize_chunk"):
            if not hasattr(self, name):  # pragma: no cover - guards an mcap upgrade
                raise RuntimeError(f"mcap writer has no {name}: LeanWriter needs mcap 1.6.x")

    def add_message(self, channel_id: int, log_time: int, data: bytes, publish_time: int,
                    sequence: int = 0) -> None:
        """Add one message (same contract and same bytes as the stock ``add_message``)."""
        self.add_messages(((channel_id, log_time, data, publish_time, sequence),))

    def add_messages(self, messages: Iterable[tuple[int, int, Any, int, int]]) -> int:
        """Add ``(channel_id, log_time, data, publish_time, sequence)`` tuples in order.

        Equivalent to calling the stock ``add_message`` on each, in order (the chunk is closed
        whenever it grows past ``chunk_size``, as there). Returns the number added.
        """
        cb = self._Writer__chunk_builder
        if cb is None:  # unchunked output: the stock path
            n = 0
            for cid, lt, data, pt, seq in messages:
                super().add_message(cid, lt, data, pt, seq)
                n += 1
            return n
        st = self._Writer__statistics
        chunk_size = self._Writer__chunk_size
        counts = st.channel_message_counts
        pack = MESSAGE_HEADER.pack
        head = MESSAGE_HEADER.size
        n = 0
        parts: list[Any] = []  # header, payload, header, ... of the open chunk, written at once
        buf = cb.record_writer._buffer
        offset = buf.tell()
        indices = cb.message_indices
        for cid, lt, data, pt, seq in messages:
            if st.message_count == 0 or lt < st.message_start_time:
                st.message_start_time = lt
            if lt > st.message_end_time:
                st.message_end_time = lt
            counts[cid] += 1
            st.message_count += 1
            if cb.num_messages == 0 or lt < cb.message_start_time:
                cb.message_start_time = lt
            if lt > cb.message_end_time:
                cb.message_end_time = lt
            index = indices.get(cid)
            if index is None:
                index = indices[cid] = PackedMessageIndex(channel_id=cid, records=[])
            index.records.append((lt, offset))
            cb.num_messages += 1
            size = len(data)
            parts.append(pack(_OP, _FIELDS + size, cid, seq, lt, pt))
            parts.append(data)
            offset += head + size
            n += 1
            if offset > chunk_size:
                buf.writelines(parts)
                parts.clear()
                self._Writer__finalize_chunk()
                cb = self._Writer__chunk_builder
                buf = cb.record_writer._buffer
                offset = buf.tell()
                indices = cb.message_indices
        if parts:
            buf.writelines(parts)
        return n

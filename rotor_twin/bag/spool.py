"""The file sink of the MCAP writer: the bytes so far form a valid MCAP file after every flush.

:class:`Spool` keeps what ``mcap.writer.Writer`` writes in memory and hands it to the OS in
one gathered ``pwritev`` per flush, followed by a provisional end of file (``DataEnd`` +
``Footer`` without summary + magic, :func:`provisional_end`) that the next flush overwrites.
A process killed between flushes therefore leaves a valid, unindexed MCAP file holding
everything up to the last flush (see :mod:`rotor_twin.bag.writer` for the loss bound).
"""
from __future__ import annotations

import os

from mcap.data_stream import RecordBuilder
from mcap.records import DataEnd, Footer
from mcap.writer import MCAP0_MAGIC


def provisional_end() -> bytes:
    """``DataEnd`` + ``Footer`` (no summary) + magic: makes the bytes so far a valid MCAP."""
    rb = RecordBuilder()
    DataEnd(0).write(rb)
    Footer(summary_start=0, summary_offset_start=0, summary_crc=0).write(rb)
    return rb.end() + MCAP0_MAGIC


_IOV_MAX = 512  # buffers per pwritev call (Linux allows 1024)


class Spool:
    """File-like sink for ``mcap.writer.Writer``: records stay in memory until :meth:`commit`.

    ``tell()`` is the absolute file offset the next byte will have, so the MCAP writer's
    chunk and index offsets are right. ``flush()`` (called by ``Writer.flush()``) commits the
    bytes with the provisional end; the next commit starts where that end begins.
    """

    def __init__(self, fd: int, fsync: bool) -> None:
        self._fd = fd
        self._fsync = fsync
        self._base = 0
        self._parts: list[bytes] = []  # kept as the writer hands them over: no copy
        self._len = 0
        self._end = provisional_end()

    def write(self, data: bytes | bytearray | memoryview) -> int:
        """Keep ``data`` for the next commit; returns its length."""
        self._parts.append(bytes(data))  # bytes(bytes) is the same object
        self._len += len(data)
        return len(data)

    def tell(self) -> int:
        """The file offset the next byte written will have."""
        return self._base + self._len

    def flush(self) -> None:
        """Commit what was written, followed by the provisional end."""
        self.commit(final=False)

    def commit(self, final: bool) -> None:
        """Write the kept bytes at their offset (``final``: no provisional end; cut the file)."""
        if not self._parts and not final:
            return
        # one gathered write of everything since the last commit plus the provisional end
        # (which the next commit overwrites): the file is a valid MCAP after every commit
        bufs = [memoryview(b) for b in self._parts] + ([] if final else [memoryview(self._end)])
        pos = self._base
        while bufs:
            n = os.pwritev(self._fd, bufs[:_IOV_MAX], pos)
            pos += n
            while bufs and n >= len(bufs[0]):
                n -= len(bufs[0])
                bufs.pop(0)
            if bufs and n:
                bufs[0] = bufs[0][n:]
        self._base += self._len
        self._parts.clear()
        self._len = 0
        if final:
            os.ftruncate(self._fd, self._base)
        if self._fsync:
            os.fsync(self._fd)

    def close(self) -> None:
        """Nothing to do: the writer owns the descriptor."""



__all__ = ["Spool", "provisional_end"]

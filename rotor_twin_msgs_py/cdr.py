"""Direct CDR encoding of the twin's high-rate standard messages (no message objects).

The simulator publishes several thousand small messages per simulated second (a keyphasor
event per revolution, decimated JointStates, /clock) and a signal block every 50 ms; building
rclpy message objects and serializing them costs more than the physics. These functions write
the same bytes rclpy/rosbag2 use (XCDR1, little-endian, ``\\x00\\x01\\x00\\x00`` header) for
exactly these types; ``tests/test_cdr.py`` decodes each with rclpy and with rosbags.
"""
from __future__ import annotations

import functools
import struct
from collections.abc import Sequence

import numpy as np

_HEADER = b"\x00\x01\x00\x00"  # CDR_LE encapsulation
_TIME = struct.Struct("<iI")  # builtin_interfaces/Time: sec, nanosec


class _Writer:
    """Append-only CDR buffer; alignment is relative to the end of the encapsulation header."""

    __slots__ = ("b",)

    def __init__(self) -> None:
        self.b = bytearray(_HEADER)

    def align(self, n: int) -> None:
        pad = (-(len(self.b) - 4)) % n
        if pad:
            self.b += b"\x00" * pad

    def u32(self, v: int) -> None:
        self.align(4)
        self.b += struct.pack("<I", v)

    def time(self, ns: int) -> None:
        self.align(4)
        self.b += _TIME.pack(ns // 1_000_000_000, ns % 1_000_000_000)

    def string(self, s: str) -> None:
        raw = s.encode()
        self.u32(len(raw) + 1)
        self.b += raw + b"\x00"

    def f64_seq(self, a: np.ndarray) -> None:
        self.u32(a.size)
        if a.size:
            self.align(8)
            self.b += np.ascontiguousarray(a, dtype="<f8").tobytes()

    def header(self, ns: int, frame_id: str) -> None:
        self.time(ns)
        self.string(frame_id)


def ns(t: float) -> int:
    """Seconds -> integer nanoseconds (clipped at 0, as builtin_interfaces/Time is unsigned)."""
    return max(0, int(round(t * 1e9)))


def clock(t: float) -> bytes:
    """``rosgraph_msgs/msg/Clock`` at ``t`` [s]."""
    w = _Writer()
    w.time(ns(t))
    return bytes(w.b)


def _rows_from_template(tmpl: bytes, dtype: np.dtype, times: Sequence[float] | np.ndarray,
                        stamps: Sequence[tuple[str, str]],
                        values: Sequence[tuple[str, np.ndarray]] = ()) -> list[bytes]:
    """One message per time: copies of ``tmpl`` with the varying fields filled in one pass.

    ``dtype`` (packed, ``itemsize`` = the message length) names the fields: each ``(sec,
    nanosec)`` pair of ``stamps`` gets the time (as :func:`ns`, split), each ``(name, array)``
    of ``values`` its rows. The constant bytes (strings, counts, padding) stay the template's.
    """
    rows = len(times)
    buf = bytearray(tmpl * rows)
    arr = np.frombuffer(buf, dtype=dtype)  # a writable view of the varying fields
    n = np.maximum(np.rint(np.asarray(times, dtype=float) * 1e9), 0.0).astype(np.int64)
    for sec, nanosec in stamps:
        arr[sec] = n // 1_000_000_000
        arr[nanosec] = n % 1_000_000_000
    for name, v in values:
        arr[name] = v
    L = dtype.itemsize
    return [bytes(buf[i * L:(i + 1) * L]) for i in range(rows)]


@functools.lru_cache(maxsize=256)
def _time_reference_layout(source: str, frame_id: str) -> tuple[bytes, np.dtype]:
    """The bytes of a TimeReference at t = 0 and a dtype of its two times.

    Layout: [encapsulation header] [stamp sec, nanosec] [frame_id, padding] [time_ref sec,
    nanosec] [source]; only the two times vary.
    """
    w = _Writer()
    w.header(0, frame_id)
    w.align(4)
    off = len(w.b)
    w.time(0)
    w.string(source)
    dtype = np.dtype({"names": ["s0", "n0", "s1", "n1"], "formats": ["<i4", "<u4", "<i4", "<u4"],
                      "offsets": [4, 8, off, off + 4], "itemsize": len(w.b)})
    return bytes(w.b), dtype


def time_reference(t: float, source: str, frame_id: str) -> bytes:
    """``sensor_msgs/msg/TimeReference`` with header.stamp = time_ref = ``t``."""
    return time_references([t], source, frame_id)[0]


def time_references(times: Sequence[float], source: str, frame_id: str) -> list[bytes]:
    """:func:`time_reference` of each time in ``times`` (one source), in one vectorised pass.

    One per keyphasor event (hundreds per simulated second): the layout depends only on the
    strings, so a cached template gets the two time fields written in.
    """
    if len(times) == 0:
        return []
    tmpl, dtype = _time_reference_layout(source, frame_id)
    return _rows_from_template(tmpl, dtype, times, (("s0", "n0"), ("s1", "n1")))


def joint_state(t: float, frame_id: str, names: Sequence[str], position: np.ndarray,
                velocity: np.ndarray, effort: np.ndarray) -> bytes:
    """``sensor_msgs/msg/JointState``."""
    w = _Writer()
    w.header(ns(t), frame_id)
    w.u32(len(names))
    for n in names:
        w.string(n)
    w.f64_seq(position)
    w.f64_seq(velocity)
    w.f64_seq(effort)
    return bytes(w.b)


@functools.lru_cache(maxsize=64)
def _joint_state_layout(frame_id: str, names: tuple[str, ...]) -> tuple[bytes, np.dtype]:
    """The bytes of a JointState with zero stamp and values, and a dtype of its varying fields.

    For fixed names the layout is fixed: the stamp at byte 4 and the three float64 arrays at
    offsets found while writing the template (CDR aligns the doubles relative to the end of the
    4-byte encapsulation header, so they are not 8-aligned in the buffer: the dtype is packed).
    """
    w = _Writer()
    w.header(0, frame_id)
    w.u32(len(names))
    for n in names:
        w.string(n)
    offsets = []
    for _ in range(3):
        w.u32(len(names))
        w.align(8)
        offsets.append(len(w.b))
        w.b += bytes(8 * len(names))
    k = len(names)
    dtype = np.dtype({"names": ["sec", "nanosec", "position", "velocity", "effort"],
                      "formats": ["<i4", "<u4", ("<f8", k), ("<f8", k), ("<f8", k)],
                      "offsets": [4, 8, *offsets], "itemsize": len(w.b)})
    return bytes(w.b), dtype


def joint_states(times: Sequence[float] | np.ndarray, frame_id: str, names: Sequence[str],
                 position: np.ndarray, velocity: np.ndarray, effort: np.ndarray) -> list[bytes]:
    """:func:`joint_state` for each row (time ``times[i]``, values ``position[i]``, ...), in one
    vectorised pass over a cached template (the same bytes as :func:`joint_state`)."""
    names = tuple(names)
    rows = len(times)
    if not names or rows == 0:
        return [joint_state(float(t), frame_id, names, np.asarray(p), np.asarray(v),
                            np.asarray(e)) for t, p, v, e in zip(times, position, velocity, effort)]
    tmpl, dtype = _joint_state_layout(frame_id, names)
    return _rows_from_template(tmpl, dtype, times, (("sec", "nanosec"),),
                               (("position", position), ("velocity", velocity),
                                ("effort", effort)))


@functools.lru_cache(maxsize=64)
def _multiarray_head(dims: tuple[tuple[str, int, int], ...], size: int, data_offset: int) -> bytes:
    """The bytes of a Float64MultiArray up to its first double (layout, count, padding)."""
    w = _Writer()
    w.u32(len(dims))
    for label, dim_size, stride in dims:
        w.string(label)
        w.u32(dim_size)
        w.u32(stride)
    w.u32(data_offset)
    w.u32(size)
    if size:
        w.align(8)
    return bytes(w.b)


def float64_multiarray_columns(dims: Sequence[tuple[str, int, int]], first: np.ndarray,
                               rest: np.ndarray) -> bytes:
    """:func:`float64_multiarray` of the (n, 1 + c) rows ``[first | rest]``, filled in place.

    The same bytes as ``float64_multiarray(dims, np.column_stack((first, rest)))``, with one
    copy of the values into the message instead of three (a signal block is ~80 kB).
    """
    n, c = rest.shape
    head = _multiarray_head(tuple(tuple(d) for d in dims), n * (c + 1), 0)
    buf = bytearray(len(head) + 8 * n * (c + 1))
    buf[:len(head)] = head
    if n:
        vals = np.frombuffer(buf, dtype="<f8", offset=len(head)).reshape(n, c + 1)
        vals[:, 0] = first
        vals[:, 1:] = rest
    return bytes(buf)


def float64_multiarray(dims: Sequence[tuple[str, int, int]], data: np.ndarray,
                       data_offset: int = 0) -> bytes:
    """``std_msgs/msg/Float64MultiArray`` with layout ``dims`` = [(label, size, stride)]."""
    flat = np.ascontiguousarray(np.ravel(data), dtype="<f8")
    return _multiarray_head(tuple(tuple(d) for d in dims), flat.size, data_offset) + flat.tobytes()

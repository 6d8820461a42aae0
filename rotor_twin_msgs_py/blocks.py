"""numpy blocks <-> standard messages, for both rclpy messages and the rosbags type store.

A *signal block* is ``n`` samples of ``c`` channels sent as one ``std_msgs/Float64MultiArray``:

* ``layout.dim[0]``: label ``"sample;dt=<seconds>"``, size ``n``, stride ``n * (c + 1)``
* ``layout.dim[1]``: label ``"t[s],<name>[<unit>],..."``, size ``c + 1``, stride ``c + 1``
* ``data``: row-major samples; column 0 is the simulation time of each sample [s]

so the stamp of every sample, the sample period and the channel names and units travel with the
data, and a tool that knows nothing of this package can still decode it.
"""
from __future__ import annotations

import functools
import json
from dataclasses import dataclass
from typing import Any

import numpy as np

TIME_COLUMN = "t"


class ContractError(ValueError):
    """A message does not follow the wire contract."""


@dataclass
class SignalBlock:
    """``t`` (n,) [s], ``y`` (n, c) SI values, channel names and units, sample period ``dt``."""

    t: np.ndarray
    y: np.ndarray
    names: tuple[str, ...]
    units: tuple[str, ...]
    dt: float

    def column(self, name: str) -> np.ndarray:
        """The samples of channel ``name``."""
        try:
            return self.y[:, self.names.index(name)]
        except ValueError:
            raise KeyError(f"no channel {name!r} (have: {', '.join(self.names)})") from None


@functools.lru_cache(maxsize=64)
def _labels(names: tuple[str, ...], units: tuple[str, ...]) -> str:
    for n in names:
        if any(ch in n for ch in ",[]"):
            raise ContractError(f"channel name {n!r} may not contain ',', '[' or ']'")
    return ",".join([f"{TIME_COLUMN}[s]"] + [f"{n}[{u}]" for n, u in zip(names, units)])


def parse_labels(label: str) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """Channel names and units from a ``dim[1]`` label (the time column excluded)."""
    names, units = [], []
    for item in label.split(","):
        if not item.endswith("]") or "[" not in item:
            raise ContractError(f"channel label {item!r} is not name[unit]")
        n, _, u = item[:-1].partition("[")
        names.append(n)
        units.append(u)
    if not names or names[0] != TIME_COLUMN:
        raise ContractError("first column of a signal block must be t[s]")
    return tuple(names[1:]), tuple(units[1:])


def block_labels(block: SignalBlock) -> list[tuple[str, int, int]]:
    """The two layout dimensions ``(label, size, stride)`` of a signal block."""
    n, c = block.y.shape
    return [(f"sample;dt={block.dt!r}", n, n * (c + 1)),
            (_labels(tuple(block.names), tuple(block.units)), c + 1, c + 1)]


def block_data(block: SignalBlock) -> np.ndarray:
    """The (n, c + 1) data of a signal block: time column first."""
    n, c = block.y.shape
    data = np.empty((n, c + 1))
    data[:, 0] = block.t
    data[:, 1:] = block.y
    return data


def block_to_cdr(block: SignalBlock) -> bytes:
    """The serialized Float64MultiArray of ``block`` (what a subscriber or a bag receives)."""
    from rotor_twin_msgs_py.cdr import float64_multiarray_columns

    return float64_multiarray_columns(block_labels(block), block.t, block.y)


def fill_block_msg(msg: Any, dim_cls: Any, block: SignalBlock) -> Any:
    """Fill a Float64MultiArray ``msg`` (rclpy or rosbags flavour) from ``block``."""
    data = block_data(block)
    dims = [dim_cls(label=lab, size=size, stride=stride)
            for lab, size, stride in block_labels(block)]
    msg.layout.dim = dims
    msg.layout.data_offset = 0
    flat = data.ravel()
    if isinstance(msg.data, np.ndarray):  # rosbags dataclass
        msg.data = flat
    else:  # rclpy: array.array('d') assignment from a buffer is fast
        import array

        msg.data = array.array("d", flat.tobytes())
    return msg


def block_to_rclpy(block: SignalBlock) -> Any:
    """An rclpy ``std_msgs.msg.Float64MultiArray`` carrying ``block``."""
    from std_msgs.msg import Float64MultiArray, MultiArrayDimension

    return fill_block_msg(Float64MultiArray(), MultiArrayDimension, block)


def block_to_rosbags(block: SignalBlock, typestore: Any) -> Any:
    """A rosbags ``std_msgs/msg/Float64MultiArray`` instance carrying ``block``."""
    F = typestore.types["std_msgs/msg/Float64MultiArray"]
    L = typestore.types["std_msgs/msg/MultiArrayLayout"]
    D = typestore.types["std_msgs/msg/MultiArrayDimension"]
    msg = F(layout=L(dim=[], data_offset=0), data=np.empty(0))
    return fill_block_msg(msg, D, block)


def msg_to_block(msg: Any) -> SignalBlock:
    """Decode a Float64MultiArray (either flavour) into a :class:`SignalBlock`."""
    dims = list(msg.layout.dim)
    if len(dims) != 2:
        raise ContractError(f"signal block needs 2 layout dims (got {len(dims)})")
    names, units = parse_labels(dims[1].label)
    n, c1 = int(dims[0].size), int(dims[1].size)
    if c1 != len(names) + 1:
        raise ContractError(f"layout says {c1} columns but labels name {len(names) + 1}")
    data = np.asarray(msg.data, dtype=np.float64)
    off = int(msg.layout.data_offset)
    if data.size < off + n * c1:
        raise ContractError(f"signal block holds {data.size} values, layout needs {off + n * c1}")
    arr = data[off:off + n * c1].reshape(n, c1)
    dt = float("nan")
    for part in dims[0].label.split(";"):
        if part.startswith("dt="):
            dt = float(part[3:])
    if not np.isfinite(dt) and n > 1:
        dt = float(arr[1, 0] - arr[0, 0])
    return SignalBlock(t=arr[:, 0].copy(), y=arr[:, 1:].copy(), names=names, units=units, dt=dt)


def encode_scenario(info: dict[str, Any]) -> str:
    """The JSON text carried by the latched scenario topic."""
    return json.dumps(info, sort_keys=True, default=float)


def decode_scenario(text: str) -> dict[str, Any]:
    """Inverse of :func:`encode_scenario`."""
    try:
        out = json.loads(text)
    except json.JSONDecodeError as e:
        raise ContractError(f"scenario message is not JSON ({e.msg})") from None
    if not isinstance(out, dict):
        raise ContractError("scenario message must be a JSON object")
    return out


def stamp_to_ns(stamp: Any) -> int:
    """A ``builtin_interfaces/Time`` as integer nanoseconds."""
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def seconds_to_stamp(t: float, time_cls: Any) -> Any:
    """Seconds -> a ``builtin_interfaces/Time`` of class ``time_cls`` (rclpy or rosbags)."""
    ns = int(round(t * 1e9))
    return time_cls(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)

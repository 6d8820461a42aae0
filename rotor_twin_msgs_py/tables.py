"""Result tables (the spectrum, the Poincaré points) <-> ``std_msgs/Float64MultiArray``.

A *table* is ``n`` rows of ``c`` columns computed at the simulation time ``t``:

* ``layout.dim[0]``: label ``"t=<seconds>"``, size ``n``, stride ``n * c``
* ``layout.dim[1]``: label naming the columns (``"f[Hz],A"`` for the spectrum, ``"x,y"`` for
  the Poincaré points), size ``c``, stride ``c``
* ``data``: the rows, row-major

The diagnostics node publishes its latest spectrum and Poincaré points this way on
:data:`~rotor_twin_msgs_py.topics.SPECTRUM` and :data:`~rotor_twin_msgs_py.topics.POINCARE`.
"""
from __future__ import annotations

import array
from dataclasses import dataclass
from typing import Any

import numpy as np

from rotor_twin_msgs_py.blocks import ContractError

#: column labels of the two tables the twin publishes
SPECTRUM_COLUMNS = "f[Hz],A"
POINCARE_COLUMNS = "x,y"


@dataclass
class Table:
    """``rows`` (n, c) computed at simulation time ``t`` [s], with its ``columns`` label."""

    t: float
    rows: np.ndarray
    columns: str


def table_rows(data: Any) -> np.ndarray:
    """The (n, c) float64 rows of ``data``: a tuple of columns, or an (n, c) array."""
    arr = np.column_stack(data) if isinstance(data, tuple) else np.asarray(data)
    return np.ascontiguousarray(arr, dtype=float)


def table_labels(t: float, rows: np.ndarray, columns: str) -> list[tuple[str, int, int]]:
    """The two layout dimensions ``(label, size, stride)`` of a table."""
    return [(f"t={t!r}", rows.shape[0], rows.size), (columns, rows.shape[1], rows.shape[1])]


def fill_table_msg(msg: Any, dim_cls: Any, t: float, data: Any, columns: str) -> Any:
    """Fill a Float64MultiArray ``msg`` (rclpy or rosbags flavour) with a table."""
    rows = table_rows(data)
    msg.layout.dim = [dim_cls(label=lab, size=size, stride=stride)
                      for lab, size, stride in table_labels(t, rows, columns)]
    if isinstance(msg.data, np.ndarray):  # rosbags dataclass
        msg.data = rows.ravel()
    else:  # rclpy: array.array('d') assignment from a buffer is fast
        msg.data = array.array("d", rows.tobytes())
    return msg


def table_to_rclpy(t: float, data: Any, columns: str) -> Any:
    """An rclpy ``std_msgs.msg.Float64MultiArray`` carrying a table."""
    from std_msgs.msg import Float64MultiArray, MultiArrayDimension  # ROS only when asked

    return fill_table_msg(Float64MultiArray(), MultiArrayDimension, t, data, columns)


def table_to_rosbags(t: float, data: Any, columns: str, typestore: Any) -> Any:
    """A rosbags ``std_msgs/msg/Float64MultiArray`` instance carrying a table."""
    F = typestore.types["std_msgs/msg/Float64MultiArray"]
    L = typestore.types["std_msgs/msg/MultiArrayLayout"]
    D = typestore.types["std_msgs/msg/MultiArrayDimension"]
    msg = F(layout=L(dim=[], data_offset=0), data=np.empty(0))
    return fill_table_msg(msg, D, t, data, columns)


def msg_to_table(msg: Any) -> Table:
    """Decode a table message (either flavour)."""
    dims = list(msg.layout.dim)
    if len(dims) != 2 or not dims[0].label.startswith("t="):
        raise ContractError("a table needs 2 layout dims, the first labelled t=<seconds>")
    try:
        t = float(dims[0].label[2:])
    except ValueError:
        raise ContractError(f"table time label {dims[0].label!r} is not t=<seconds>") from None
    n, c = int(dims[0].size), int(dims[1].size)
    data = np.asarray(msg.data, dtype=np.float64)
    off = int(msg.layout.data_offset)
    if data.size < off + n * c:
        raise ContractError(f"table holds {data.size} values, layout needs {off + n * c}")
    return Table(t=t, rows=data[off:off + n * c].reshape(n, c).copy(), columns=dims[1].label)


__all__ = [
    "POINCARE_COLUMNS", "SPECTRUM_COLUMNS", "Table", "fill_table_msg", "msg_to_table",
    "table_labels", "table_rows", "table_to_rclpy", "table_to_rosbags",
]

"""Round trips of the wire contract between numpy, rclpy messages, CDR bytes and rosbags."""
from __future__ import annotations

import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from rosbags.typesys import Stores, get_typestore
from std_msgs.msg import Float64MultiArray

from rotor_twin_msgs_py import (
    ALL_TOPICS,
    PROFILES,
    ContractError,
    SignalBlock,
    block_to_rclpy,
    block_to_rosbags,
    decode_scenario,
    encode_scenario,
    msg_to_block,
)
from rotor_twin_msgs_py.tables import (
    POINCARE_COLUMNS,
    SPECTRUM_COLUMNS,
    msg_to_table,
    table_to_rclpy,
    table_to_rosbags,
)

TS = get_typestore(Stores.ROS2_JAZZY)


def _block(n: int = 7) -> SignalBlock:
    rng = np.random.default_rng(1)
    t = 3.0 + 1e-4 * np.arange(1, n + 1)
    return SignalBlock(t=t, y=rng.normal(size=(n, 3)), names=("x_B", "y_B", "Fx_B"),
                       units=("m", "m", "N"), dt=1e-4)


def _same(a: SignalBlock, b: SignalBlock) -> None:
    assert a.names == b.names and a.units == b.units
    assert a.dt == b.dt
    np.testing.assert_array_equal(a.t, b.t)
    np.testing.assert_array_equal(a.y, b.y)


def test_rclpy_round_trip_through_cdr_bytes():
    blk = _block()
    raw = serialize_message(block_to_rclpy(blk))
    _same(blk, msg_to_block(deserialize_message(raw, Float64MultiArray)))


def test_rclpy_bytes_decode_with_rosbags_and_back():
    blk = _block(500)
    raw = serialize_message(block_to_rclpy(blk))
    msg = TS.deserialize_cdr(raw, "std_msgs/msg/Float64MultiArray")
    _same(blk, msg_to_block(msg))
    raw2 = TS.serialize_cdr(block_to_rosbags(blk, TS), "std_msgs/msg/Float64MultiArray")
    # the padding bytes may differ (rclpy leaves them uninitialised); the content may not
    _same(blk, msg_to_block(deserialize_message(bytes(raw2), Float64MultiArray)))
    assert len(raw2) == len(raw)


def _table_as_the_node_built_it(t: float, data, label: str) -> Float64MultiArray:
    """The diagnostics node's own construction of a table message before it moved here."""
    import array

    from std_msgs.msg import MultiArrayDimension

    arr = np.column_stack(data) if isinstance(data, tuple) else np.asarray(data)
    m = Float64MultiArray()
    m.layout.dim = [MultiArrayDimension(label=f"t={t!r}", size=arr.shape[0], stride=arr.size),
                    MultiArrayDimension(label=label, size=arr.shape[1], stride=arr.shape[1])]
    m.data = array.array("d", np.ascontiguousarray(arr, dtype=float).tobytes())
    return m


@pytest.mark.parametrize("columns", [SPECTRUM_COLUMNS, POINCARE_COLUMNS])
@pytest.mark.parametrize("as_tuple", [True, False])
def test_spectrum_and_poincare_tables_have_the_same_content_as_before_and_round_trip(columns,
                                                                                     as_tuple):
    rng = np.random.default_rng(3)
    cols = (np.linspace(0.0, 500.0, 257), rng.random(257))
    data = cols if as_tuple else np.column_stack(cols)
    t = 12.345678901234
    msg = table_to_rclpy(t, data, columns)
    before = _table_as_the_node_built_it(t, data, columns)
    # every field equal (rclpy leaves the CDR padding bytes uninitialised, so the serialised
    # bytes may differ there while the messages are the same); and of the same size on the wire
    assert msg == before
    raw = serialize_message(msg)
    assert len(raw) == len(serialize_message(before))
    for msg in (deserialize_message(raw, Float64MultiArray),
                TS.deserialize_cdr(raw, "std_msgs/msg/Float64MultiArray"),
                table_to_rosbags(t, data, columns, TS)):
        tab = msg_to_table(msg)
        assert tab.t == t and tab.columns == columns
        np.testing.assert_array_equal(tab.rows, np.column_stack(cols))
    raw2 = TS.serialize_cdr(table_to_rosbags(t, data, columns, TS),
                            "std_msgs/msg/Float64MultiArray")
    assert len(raw2) == len(raw)
    with pytest.raises(ContractError, match="t=<seconds>"):
        msg_to_table(block_to_rosbags(_block(), TS))


def test_every_topic_type_exists_in_the_jazzy_typestore_and_has_a_qos():
    for topic in ALL_TOPICS:
        assert topic.msgtype in TS.types, topic.msgtype
        assert topic.qos in PROFILES
        assert topic.name.startswith("/")


def test_malformed_blocks_are_rejected_with_a_reason():
    blk = block_to_rosbags(_block(), TS)
    blk.layout.dim[1].label = "x[m],y[m]"
    with pytest.raises(ContractError, match="t\\[s\\]"):
        msg_to_block(blk)
    short = block_to_rosbags(_block(), TS)
    short.data = short.data[:-1]
    with pytest.raises(ContractError, match="holds"):
        msg_to_block(short)
    with pytest.raises(ContractError):
        SignalBlock(t=np.zeros(1), y=np.zeros((1, 1)), names=("a,b",), units=("m",), dt=1.0)
        block_to_rclpy(SignalBlock(t=np.zeros(1), y=np.zeros((1, 1)), names=("a,b",),
                                   units=("m",), dt=1.0))


def test_scenario_json_round_trip_and_errors():
    info = {"model": "gear_coupling_rotor", "params": {"l2": 0.8}}
    assert decode_scenario(encode_scenario(info)) == info
    with pytest.raises(ContractError):
        decode_scenario("[1, 2]")
    with pytest.raises(ContractError):
        decode_scenario("{not json")


def test_qos_profiles_convert_to_rclpy_and_rosbags():
    from rclpy.qos import DurabilityPolicy, ReliabilityPolicy

    q = PROFILES["latched"].to_rclpy()
    assert q.durability == DurabilityPolicy.TRANSIENT_LOCAL
    assert q.reliability == ReliabilityPolicy.RELIABLE
    rq = PROFILES["clock"].to_rosbags()
    assert rq.depth == 1 and rq.reliability.name == "BEST_EFFORT"

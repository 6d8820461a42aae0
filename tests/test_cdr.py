"""The direct CDR encoders produce exactly what rclpy and rosbags decode."""
from __future__ import annotations

import numpy as np
from rclpy.serialization import deserialize_message
from rosbags.typesys import Stores, get_typestore

from rotor_twin_msgs_py import cdr
from rotor_twin_msgs_py.blocks import SignalBlock, block_labels, msg_to_block

TS = get_typestore(Stores.ROS2_JAZZY)


def test_clock_and_time_reference():
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import TimeReference

    c = deserialize_message(cdr.clock(12.000000321), Clock)
    assert (c.clock.sec, c.clock.nanosec) == (12, 321)
    raw = cdr.time_reference(3.25, "rotor", "rotor_twin")
    m = deserialize_message(raw, TimeReference)
    assert (m.header.stamp.sec, m.header.stamp.nanosec, m.header.frame_id) == (
        3, 250000000, "rotor_twin")
    assert (m.time_ref.sec, m.time_ref.nanosec, m.source) == (3, 250000000, "rotor")
    r = TS.deserialize_cdr(raw, "sensor_msgs/msg/TimeReference")
    assert r.source == "rotor" and r.time_ref.nanosec == 250000000


def _time_reference_by_fields(t, source, frame):
    """A TimeReference written field by field by the general CDR writer (zero padding)."""
    w = cdr._Writer()
    w.header(cdr.ns(t), frame)
    w.time(cdr.ns(t))
    w.string(source)
    return bytes(w.b)


def test_time_reference_template_equals_the_general_writer_for_every_string_alignment():
    # the cached template vs the field-by-field writer (zero padding), and rclpy
    # decodes it (rclpy's own bytes differ only in the padding, which it leaves unset)
    from rclpy.serialization import serialize_message
    from sensor_msgs.msg import TimeReference

    for frame in ("", "a", "ab", "abc", "rotor_twin"):
        for source in ("", "x", "pinion", "motor"):
            for t in (0.0, 1e-9, 3.999999999, 1234.5678):
                raw = cdr.time_reference(t, source, frame)
                assert raw == _time_reference_by_fields(t, source, frame)
                m = deserialize_message(raw, TimeReference)
                assert (m.header.frame_id, m.source) == (frame, source)
                n = m.time_ref.sec * 10**9 + m.time_ref.nanosec
                assert n == cdr.ns(t) == m.header.stamp.sec * 10**9 + m.header.stamp.nanosec
                assert len(raw) == len(serialize_message(m))


def test_joint_state_with_odd_string_lengths():
    from sensor_msgs.msg import JointState

    names = ["B", "rotor_x", "gear_p"]
    p, v, e = np.array([1.5, -2.0, 3e-6]), np.array([0.1, 0.2, 0.3]), np.array([7.0, 8.0, 9.0])
    raw = cdr.joint_state(0.02, "rotor_twin", names, p, v, e)
    m = deserialize_message(raw, JointState)
    assert list(m.name) == names
    np.testing.assert_array_equal(m.position, p)
    np.testing.assert_array_equal(m.velocity, v)
    np.testing.assert_array_equal(m.effort, e)
    r = TS.deserialize_cdr(raw, "sensor_msgs/msg/JointState")
    np.testing.assert_array_equal(r.effort, e)


def test_signal_block_bytes_decode_to_the_block():
    from std_msgs.msg import Float64MultiArray

    rng = np.random.default_rng(0)
    blk = SignalBlock(t=np.arange(1, 6) * 1e-3, y=rng.normal(size=(5, 3)),
                      names=("x", "y_ab", "Fz"), units=("m", "m", "N"), dt=1e-3)
    data = np.column_stack([blk.t, blk.y])
    raw = cdr.float64_multiarray(block_labels(blk), data)
    got = msg_to_block(deserialize_message(raw, Float64MultiArray))
    np.testing.assert_array_equal(got.y, blk.y)
    np.testing.assert_array_equal(got.t, blk.t)
    assert got.names == blk.names and got.units == blk.units and got.dt == blk.dt
    got2 = msg_to_block(TS.deserialize_cdr(raw, "std_msgs/msg/Float64MultiArray"))
    np.testing.assert_array_equal(got2.y, blk.y)


def test_joint_states_in_one_pass_equal_joint_state_row_by_row():
    rng = np.random.default_rng(2)
    for names in (["B"], ["B", "rotor_x", "gear_p"], ["ab", "c", "defg", "h", "ij", "k"]):
        for frame in ("rotor_twin", "f"):
            t = np.array([0.0, 1e-9, 0.02, 3.999999999, 1234.5678])
            P, V, E = (rng.standard_normal((t.size, len(names))) for _ in range(3))
            got = cdr.joint_states(t, frame, names, P, V, E)
            assert got == [cdr.joint_state(float(ti), frame, names, p, v, e)
                           for ti, p, v, e in zip(t, P, V, E)]
    assert cdr.joint_states([0.5], "f", [], np.empty((1, 0)), np.empty((1, 0)),
                            np.empty((1, 0))) == [cdr.joint_state(0.5, "f", [], np.empty(0),
                                                                  np.empty(0), np.empty(0))]


def test_signal_block_filled_in_place_equals_the_general_writer():
    from rotor_twin_msgs_py.blocks import block_to_cdr

    rng = np.random.default_rng(5)
    for n, c in ((1, 1), (5, 3), (500, 13), (0, 2)):
        names = tuple(f"ch{i}" * (i % 3 + 1) for i in range(c))
        blk = SignalBlock(t=np.arange(1, n + 1) * 1e-4, y=rng.normal(size=(n, c)), names=names,
                          units=("m",) * c, dt=1e-4)
        expect = cdr.float64_multiarray(block_labels(blk), np.column_stack([blk.t, blk.y])
                                        if n else np.empty((0, c + 1)))
        assert block_to_cdr(blk) == expect


def test_time_references_in_one_pass_equal_the_general_writer_row_by_row():
    for frame in ("", "a", "rotor_twin"):
        for source in ("", "pinion", "motor", "gear"):
            t = [0.0, 1e-9, 0.0123456789, 3.999999999, 1234.5678]
            assert cdr.time_references(t, source, frame) == [
                _time_reference_by_fields(x, source, frame) for x in t]
    assert cdr.time_references([], "x", "f") == []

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
    assert (m.header.stamp.sec, m.header.stamp.nanosec, m.header.frame_id) == (3, 250000000, "rotor_twin")
    assert (m.time_ref.sec, m.time_ref.nanosec, m.source) == (3, 250000000, "rotor")
    r = TS.deserialize_cdr(raw, "sensor_msgs/msg/TimeReference")
    assert r.source == "rotor" and r.time_ref.nanosec == 250000000


def test_time_reference_template_equals_the_general_writer_for_every_string_alignment():
    # the one-call Struct template vs the field-by-field writer (zero padding), and rclpy
    # decodes it (rclpy's own bytes differ only in the padding, which it leaves unset)
    from rclpy.serialization import serialize_message
    from sensor_msgs.msg import TimeReference

    for frame in ("", "a", "ab", "abc", "rotor_twin"):
        for source in ("", "x", "pinion", "motor"):
            for t in (0.0, 1e-9, 3.999999999, 1234.5678):
                w = cdr._Writer()
                w.header(cdr.ns(t), frame)
                w.time(cdr.ns(t))
                w.string(source)
                raw = cdr.time_reference(t, source, frame)
                assert raw == bytes(w.b)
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
    blk = SignalBlock(t=np.arange(1, 6) * 1e-3, y=rng.normal(size=(5, 3)), names=("x", "y_ab", "Fz"),
                      units=("m", "m", "N"), dt=1e-3)
    data = np.column_stack([blk.t, blk.y])
    raw = cdr.float64_multiarray(block_labels(blk), data)
    got = msg_to_block(deserialize_message(raw, Float64MultiArray))
    np.testing.assert_array_equal(got.y, blk.y)
    np.testing.assert_array_equal(got.t, blk.t)
    assert got.names == blk.names and got.units == blk.units and got.dt == blk.dt
    got2 = msg_to_block(TS.deserialize_cdr(raw, "std_msgs/msg/Float64MultiArray"))
    np.testing.assert_array_equal(got2.y, blk.y)

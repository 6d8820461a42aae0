"""Live, replayed and offline diagnostics agree: same statuses, same flags, same order."""
from __future__ import annotations

import subprocess
import sys
import time

import numpy as np
import pytest

from rosgraph import ROOT, Listener, launch

pytestmark = pytest.mark.ros
SCEN = str(ROOT / "tests" / "scenarios" / "graph_short.yaml")
DIAG_ANALYSES = ("spectrum", "poincare", "lyapunov", "regime", "combination")


def _key(statuses):
    """Comparable form: (name, level, message, values) of the diagnostics node's statuses."""
    return [(s.name, s.level, s.message, tuple(sorted((k, repr(v)) for k, v in s.values.items())))
            for s in statuses if s.name in DIAG_ANALYSES]


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("replay")
    proc = launch("up", SCEN, "--record", str(tmp / "bag"), "--run-dir", str(tmp / "run"))
    out, _ = proc.communicate(timeout=120)
    assert proc.returncode == 0, out
    return tmp / "bag"


def _live_from_bag(bag):
    from rotor_twin.bag.reader import open_bag
    from rotor_twin_msgs_py.diagnostics import from_msg

    seq = []
    with open_bag(bag) as b:
        for m in b.messages(["/diagnostics"]):
            st = from_msg(m.decoded)
            k = _key(st)
            if k:
                t = m.decoded.header.stamp.sec + 1e-9 * m.decoded.header.stamp.nanosec
                seq.append((round(t, 6), k))
    return seq


def test_offline_analyze_equals_the_live_run(recorded):
    from rotor_twin.offline import analyze_bag

    live = _live_from_bag(recorded)
    assert len(live) >= 5
    res = analyze_bag(recorded)
    offline = [(round(u.t, 6), _key(u.statuses)) for u in res.updates if _key(u.statuses)]
    assert offline == live
    assert res.read["complete"]


def test_replay_at_rate_5_gives_the_same_diagnostics_in_a_fifth_of_the_time(recorded):
    from rotor_twin_msgs_py.diagnostics import from_msg

    live = _live_from_bag(recorded)
    listener = Listener()
    diag = subprocess.Popen([sys.executable, "-m", "rotor_twin", "node", "diagnostics",
                             "--ros-args", "-p", "use_sim_time:=true"],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    assert listener.wait_matched("/diagnostics", 1) >= 1  # the diagnostics node's writer
    play = launch("play", str(recorded), "--rate", "5", "--topics", "/rotor_twin/signals",
                  "/rotor_twin/scenario", "--wait-for-subscribers", "2")
    out, _ = play.communicate(timeout=120)
    deadline = time.monotonic() + 60  # the diagnostics node may lag behind a fast replay
    while time.monotonic() < deadline:
        got = sum(1 for m in listener.msgs["/diagnostics"] if _key(from_msg(m)))
        if got >= len(live):
            break
        time.sleep(0.2)
    time.sleep(0.5)
    diag.terminate()
    dout, _ = diag.communicate(timeout=30)
    listener.close()
    assert play.returncode == 0, out
    replay = []
    for m in listener.msgs["/diagnostics"]:
        k = _key(from_msg(m))
        if k:
            replay.append((round(m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec, 6), k))
    assert replay == live, (out, dout)
    # timing: the signal blocks arrived over about a fifth of the 6 s recorded
    wall = np.array(listener.recv_wall["/rotor_twin/signals"])
    assert len(wall) == 120
    span = wall[-1] - wall[0]
    assert 0.6 * 6.0 / 5 < span < 2.0 * 6.0 / 5, span


def _late_scenario_run(scenario_wait: float, send_scenario: bool):
    """Blocks published to a diagnostics node before the (latched) scenario message, or none.

    Returns (the node's analysis statuses by update time, its log, the blocks, the info)."""
    import rclpy
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from std_msgs.msg import Float64MultiArray, String

    from rotor_twin.config import load_scenario
    from rotor_twin.simulation import Simulation
    from rotor_twin.streams import StreamEncoder
    from rotor_twin_msgs_py.blocks import SignalBlock, block_to_cdr, decode_scenario
    from rotor_twin_msgs_py.diagnostics import from_msg

    sc = load_scenario(SCEN)
    sim = Simulation(sc)
    enc = StreamEncoder(sc, sim)
    sim.settle()
    blocks = [SignalBlock(t=b.t, y=b.y, names=enc.names, units=enc.units, dt=sim.dt)
              for b in sim.blocks(3.0)]
    smsg = enc.scenario_msg()
    listener = Listener()
    diag = subprocess.Popen([sys.executable, "-m", "rotor_twin", "node", "diagnostics",
                             "--ros-args", "-p", f"scenario_wait:={scenario_wait}"],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    node = rclpy.create_node("late_scenario_publisher", context=ctx)
    try:
        reliable = QoSProfile(depth=200, reliability=ReliabilityPolicy.RELIABLE)
        pub_sig = node.create_publisher(Float64MultiArray, "/rotor_twin/signals", reliable)
        pub_scn = node.create_publisher(String, "/rotor_twin/scenario", QoSProfile(
            depth=1, reliability=ReliabilityPolicy.RELIABLE,
            durability=DurabilityPolicy.TRANSIENT_LOCAL))
        deadline = time.monotonic() + 60
        while (pub_sig.get_subscription_count() < 2 or pub_scn.get_subscription_count() < 2) \
                and time.monotonic() < deadline:  # the node and the listener
            time.sleep(0.05)
        assert listener.wait_matched("/diagnostics", 1) >= 1
        for b in blocks:
            pub_sig.publish(block_to_cdr(b))
        time.sleep(0.5)
        if send_scenario:
            pub_scn.publish(smsg)
        deadline = time.monotonic() + 30
        while len(listener.msgs["/diagnostics"]) < 3 and time.monotonic() < deadline:
            time.sleep(0.1)
        time.sleep(0.3)
    finally:
        node.destroy_node()
        rclpy.shutdown(context=ctx)
        diag.terminate()
        out, _ = diag.communicate(timeout=30)
        listener.close()
    got = [(round(m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec, 6), _key(from_msg(m)))
           for m in listener.msgs["/diagnostics"]]
    return [g for g in got if g[1]], out, blocks, decode_scenario(smsg.data), sc


def test_blocks_before_the_scenario_message_are_held_until_it_arrives():
    # a late-joining latched sample can follow the first signal blocks; the node must not set
    # up its analysis without it (shaft names, base frequencies): the updates are those of the
    # offline pipeline with the scenario, and not those without it
    from rotor_twin.pipeline import DiagnosticsPipeline

    got, out, blocks, info, sc = _late_scenario_run(5.0, send_scenario=True)

    def offline(info_):
        pipe = DiagnosticsPipeline(sc.diagnostics, info_)
        return [(round(u.t, 6), _key(u.statuses)) for b in blocks for u in pipe.feed(b)
                if _key(u.statuses)]

    expect, without = offline(info), offline({})
    assert len(expect) == 3 and expect != without, out
    assert got == expect, out
    assert "no scenario message" not in out


def test_without_a_scenario_message_the_node_analyses_after_scenario_wait():
    got, out, _, _, _ = _late_scenario_run(0.5, send_scenario=False)
    assert "no scenario message within 0.5 s" in out
    assert [t for t, _ in got] == [1.0, 2.0, 3.0], out

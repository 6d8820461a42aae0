"""The bag commands as a user meets them: simulate, analyze, record, and every bad input."""
from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from rosgraph import ROOT

SCEN = ROOT / "tests" / "scenarios" / "graph_short.yaml"


def _cli(*args: str, timeout: float = 120) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "rotor_twin", *args], capture_output=True,
                          text=True, timeout=timeout, stdin=subprocess.DEVNULL)


@pytest.fixture(scope="module")
def simbag(tmp_path_factory):
    out = tmp_path_factory.mktemp("cli") / "sim"
    p = _cli("simulate", str(SCEN), "--duration", "4", "-o", str(out))
    assert p.returncode == 0, p.stderr
    assert "x real time" in p.stdout
    return out


def test_simulate_then_analyze_json_is_documented_and_stable(simbag, tmp_path):
    js = tmp_path / "a.json"
    p = _cli("analyze", str(simbag), "--json", str(js))
    assert p.returncode == 0, p.stderr
    assert "the bag is complete" in p.stdout.splitlines()[-1]
    d = json.loads(js.read_text())
    assert d["schema"] == "rotor-twin/analyze/1"
    assert set(d) == {"schema", "bag", "read", "scenario", "channels", "updates", "transitions"}
    assert [u["t"] for u in d["updates"]] == [1.0, 2.0, 3.0, 4.0]
    assert d["channels"] == ["x_B", "y_B"]
    names = {s["name"] for s in d["updates"][-1]["statuses"]}
    assert names == {"spectrum", "poincare", "lyapunov", "combination", "regime"}
    p2 = _cli("analyze", str(simbag), "--json", str(tmp_path / "b.json"))
    assert p2.returncode == 0
    assert (tmp_path / "b.json").read_text() == js.read_text()  # deterministic


def _truncate(src: Path, dst: Path, keep: float) -> None:
    shutil.copytree(src, dst)
    mcap = next(dst.glob("*.mcap"))
    data = mcap.read_bytes()
    mcap.write_bytes(data[: int(len(data) * keep)])
    (dst / "metadata.yaml").unlink()


def test_truncated_bag_is_analysed_up_to_the_damage_and_says_so(tmp_path):
    long = tmp_path / "long"  # 10 s = about 2.3 MB: three 1 MiB chunks
    assert _cli("simulate", str(SCEN), "--duration", "10", "-o", str(long)).returncode == 0
    bad = tmp_path / "trunc"
    _truncate(long, bad, 0.6)
    js = tmp_path / "t.json"
    p = _cli("analyze", str(bad), "--json", str(js))
    assert p.returncode == 3, p.stdout + p.stderr
    last = p.stdout.strip().splitlines()[-1]
    assert "incomplete" in last and "Traceback" not in p.stdout + p.stderr
    d = json.loads(js.read_text())
    assert d["read"]["complete"] is False
    assert 1 <= len(d["updates"]) < 10  # the updates before the damage are there


@pytest.mark.parametrize("case", ["not_a_bag", "missing", "empty_dir", "garbage_mcap"])
def test_bad_paths_end_in_one_line(case, tmp_path):
    if case == "not_a_bag":
        target = tmp_path / "notes.txt"
        target.write_text("hello")
    elif case == "missing":
        target = tmp_path / "nope"
    elif case == "empty_dir":
        target = tmp_path / "empty"
        target.mkdir()
    else:
        target = tmp_path / "g"
        target.mkdir()
        (target / "g_0.mcap").write_bytes(os.urandom(5000))
    p = _cli("analyze", str(target))
    assert p.returncode != 0
    err = (p.stdout + p.stderr).strip()
    assert len(err.splitlines()) == 1, err
    assert "Traceback" not in err and str(target.name) in err


def test_bag_without_signals_says_so_in_one_line(tmp_path):
    from rotor_twin.bag.writer import BagWriter
    from rotor_twin_msgs_py.qos import profile

    with BagWriter(tmp_path / "b") as w:
        w.add_topic("/chatter", "std_msgs/msg/String", profile("sensor"))
        from rotor_twin.bag import jazzy_typestore

        S = jazzy_typestore().types["std_msgs/msg/String"]
        w.write_msg("/chatter", 1, S(data="hi"))
    p = _cli("analyze", str(tmp_path / "b"))
    assert p.returncode == 2
    assert "no /rotor_twin/signals topic" in p.stderr and len(p.stderr.strip().splitlines()) == 1


@pytest.mark.ros
def test_recorder_killed_mid_run_leaves_a_readable_bag_losing_at_most_a_second(tmp_path):
    from rosgraph import Listener
    from rotor_twin.bag.reader import open_bag
    from rotor_twin_msgs_py.blocks import msg_to_block

    listener = Listener()  # an outside view of what was published, to measure the loss
    rec = subprocess.Popen([sys.executable, "-m", "rotor_twin", "record", "-o", str(tmp_path / "k"),
                            "--topics", "/rotor_twin/signals", "/clock", "--flush-period", "0.5"],
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    time.sleep(2.0)
    sim = subprocess.Popen([sys.executable, "-m", "rotor_twin", "node", "simulator", "--ros-args",
                            "-p", f"scenario:={SCEN}", "-p", "duration:=30.0",
                            "-p", "wait_for_subscribers:=2"],
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    # wait until the simulator has published for a while, then note how far it got
    time.sleep(6.0)
    rec.send_signal(signal.SIGKILL)
    seen = listener.msgs["/rotor_twin/signals"]
    t_published = msg_to_block(seen[-1]).t[-1] if seen else 0.0
    rec.wait()
    listener.close()
    sim.send_signal(signal.SIGINT)
    sim.wait(timeout=30)
    with open_bag(tmp_path / "k") as bag:
        blocks = [msg_to_block(m.decoded) for m in bag.messages(["/rotor_twin/signals"])]
        report = bag.report
    assert blocks, report.summary()
    t = np.concatenate([b.t for b in blocks])
    np.testing.assert_allclose(np.diff(t), t[1] - t[0], rtol=1e-6)  # an exact prefix, no hole
    assert t_published > 1.0
    # at most the flush period (0.5 s) plus the block in flight (0.05 s) and delivery jitter lost
    assert t[-1] >= t_published - 0.5 - 0.05 - 0.2, (t[-1], t_published, report.summary())
    assert t[0] == pytest.approx(t[1] - t[0], rel=1e-6)  # from the very first sample on


def test_simulate_interrupted_leaves_a_complete_bag_of_what_it_simulated(tmp_path):
    """Ctrl-C during ``rotor-twin simulate`` (the model running ahead in its second thread)."""
    from rotor_twin.bag.reader import read_messages
    from rotor_twin_msgs_py.blocks import msg_to_block

    out = tmp_path / "int"
    proc = subprocess.Popen([sys.executable, "-m", "rotor_twin", "simulate", str(SCEN),
                             "--duration", "100000", "-o", str(out)], stdin=subprocess.DEVNULL,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 90
    while time.monotonic() < deadline:  # until some chunks are on disk
        if sum(f.stat().st_size for f in out.glob("*.mcap")) > 2_000_000:
            break
        time.sleep(0.1)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "Traceback" not in err
    stream = read_messages(out, ["/rotor_twin/signals"])
    t = np.concatenate([msg_to_block(m.decoded).t for m in stream])
    assert stream.report.finished and stream.report.complete, stream.report.summary()
    assert t[0] == pytest.approx(1 / 2000.0) and t.size > 4000  # from the first sample on; > 2 s
    np.testing.assert_allclose(np.diff(t), 1 / 2000.0, rtol=1e-6)  # no hole


def test_foreign_sqlite3_bag_from_another_writer_is_analysed(tmp_path):
    """A rosbag2 sqlite3 bag written by another tool (rosbags' own writer), no scenario topic."""
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    from rotor_twin.offline import analyze_bag
    from rotor_twin_msgs_py.blocks import SignalBlock, block_to_rosbags

    ts = get_typestore(Stores.ROS2_JAZZY)
    fs, f = 2000.0, 40.0
    t = np.arange(1, 8001) / fs
    th = 2 * np.pi * f * t
    y = np.column_stack([1e-5 * np.cos(th), 1e-5 * np.sin(th), th, np.full_like(t, 2 * np.pi * f)])
    names, units = ("x_probe", "y_probe", "theta_rig", "Omega_rig"), ("m", "m", "rad", "rad/s")
    with Writer(tmp_path / "rig", version=8, storage_plugin=StoragePlugin.SQLITE3) as w:
        c = w.add_connection("/rotor_twin/signals", "std_msgs/msg/Float64MultiArray", typestore=ts)
        for i in range(0, t.size, 100):
            blk = SignalBlock(t=t[i:i + 100], y=y[i:i + 100], names=names, units=units, dt=1 / fs)
            w.write(c, int(t[i + 99] * 1e9),
                    ts.serialize_cdr(block_to_rosbags(blk, ts), "std_msgs/msg/Float64MultiArray"))
    res = analyze_bag(tmp_path / "rig")
    assert res.read["complete"] and res.channels == ["x_probe", "y_probe"]
    last = {s.name: s for s in res.updates[-1].statuses}
    assert last["spectrum"].values["dominant_hz"] == pytest.approx(f, abs=0.01)
    assert last["spectrum"].values["lines"][0]["label"] == "1X"  # keyphasor found by name
    assert last["regime"].values["label"] == "period-1"

"""The twin end to end: separate node processes, an outside subscriber, a recorded bag."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from rosgraph import ROOT, Listener, alive, child_pids, launch, read_until

pytestmark = pytest.mark.ros
SCEN = str(ROOT / "tests" / "scenarios" / "graph_short.yaml")


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """One live run of the graph, watched by an outside subscriber."""
    tmp = tmp_path_factory.mktemp("graph")
    listener = Listener()
    time.sleep(1.0)  # let the listener's participant be discovered first
    proc = launch("up", SCEN, "--record", str(tmp / "bag"), "--run-dir", str(tmp / "run"))
    out, _ = proc.communicate(timeout=120)
    time.sleep(0.5)
    listener.close()
    return {"proc": proc, "out": out, "msgs": listener.msgs, "bag": tmp / "bag", "tmp": tmp}


def test_launcher_exits_zero_and_prints_summary(run):
    out = run["out"]
    assert run["proc"].returncode == 0, out
    assert f"ROS_DOMAIN_ID={os.environ['ROS_DOMAIN_ID']}" in out
    assert "ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST" in out
    assert "graph connected" in out
    assert "=== rotor-twin summary ===" in out and "result   : OK" in out
    assert str(run["bag"]) in out
    pids = child_pids(out)
    assert set(pids) == {"simulator", "diagnostics", "recorder"}
    assert len(set(pids.values())) == 3  # separate processes
    assert not any(alive(p) for p in pids.values())
    # the start-up handshake worked: the simulator started on the recorder's word, not on a
    # time-out (a recorder on sim time once stalled it until the 20 s fallback)
    sim_log = (run["tmp"] / "run" / "simulator.log").read_text()
    assert "starting" not in sim_log and "subscribers after" not in sim_log, sim_log
    assert "ready" in (run["tmp"] / "run" / "recorder.log").read_text()


def test_outside_subscriber_sees_continuous_stamped_blocks(run):
    from rotor_twin_msgs_py.blocks import msg_to_block

    blocks = [msg_to_block(m) for m in run["msgs"]["/rotor_twin/signals"]]
    assert blocks, run["out"]
    t = np.concatenate([b.t for b in blocks])
    dt = blocks[0].dt
    assert dt == pytest.approx(1 / 2000.0)
    np.testing.assert_allclose(np.diff(t), dt, rtol=1e-6)  # no gap, no repeat
    assert t[-1] == pytest.approx(6.0, abs=dt / 2)  # simulation time, up to the duration
    assert len(t) >= 0.9 * 6.0 * 2000  # all blocks but possibly the very first reached us
    names = blocks[0].names
    expected = {"x_B", "y_B", "vx_B", "vy_B", "Fx_B", "Fy_B", "theta_rotor", "Omega_rotor"}
    assert expected <= set(names)
    y = np.concatenate([b.y for b in blocks])
    assert np.isfinite(y).all()
    x = y[:, names.index("x_B")]
    assert 1e-7 < np.std(x) < 1e-2  # metres: micrometre-scale whirl, not nondimensional
    omega = y[:, names.index("Omega_rotor")]
    np.testing.assert_allclose(omega, 1490.6857, rtol=1e-9)


def test_joint_states_keyphasor_clock_and_scenario(run):
    msgs = run["msgs"]
    js = msgs["/rotor_twin/joint_states"]
    stamps = np.array([m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec for m in js])
    assert len(js) >= 0.9 * 6.0 * 50
    assert np.median(np.diff(stamps)) == pytest.approx(1 / 50.0, rel=1e-6)  # in simulation time
    assert "B_x" in js[0].name or any("x" in n for n in js[0].name)
    keys = msgs["/rotor_twin/keyphasor"]
    tk = np.array([k.time_ref.sec + 1e-9 * k.time_ref.nanosec for k in keys])
    assert {k.source for k in keys} == {"rotor"}
    # one event per revolution: period 2π/Ω
    assert np.median(np.diff(tk)) == pytest.approx(2 * np.pi / 1490.6857, rel=1e-3)
    clock = msgs["/clock"]
    tc = np.array([c.clock.sec + 1e-9 * c.clock.nanosec for c in clock])
    assert len(tc) > 10 and np.all(np.diff(tc) > 0)
    import json

    info = json.loads(msgs["/rotor_twin/scenario"][-1].data)
    assert info["model"] == "gear_coupling_rotor" and info["scenario"] == "graph_short"


def test_diagnostics_published_per_analysis(run):
    from rotor_twin_msgs_py.diagnostics import from_msg

    arrays = run["msgs"]["/diagnostics"]
    statuses = [s for a in arrays for s in from_msg(a)]
    names = {s.name for s in statuses}
    assert {"spectrum", "poincare", "lyapunov", "combination", "regime", "model"} <= names
    spec = [s for s in statuses if s.name == "spectrum"]
    assert spec, names
    # the torus: the self-excited line at ω_S ≈ 0.532 Ω dominates x_B (paper Sect. 4.1)
    f_shaft = 1490.6857 / (2 * np.pi)
    assert spec[-1].values["dominant_hz"] / f_shaft == pytest.approx(0.532, abs=0.01)
    # the simulator's own Benettin exponent (the twin's ground truth) is published too
    model = [s for s in statuses if s.name == "model" and "lambda_max_model" in s.values]
    assert model and abs(model[-1].values["lambda_max_model"]) < 5.0  # 1/s: ~0 on the torus
    regime = [s for s in statuses if s.name == "regime"]
    assert regime[-1].values["label"] == "quasi_periodic", regime[-1]  # the torus of Sect. 4.1


def test_bag_reads_with_rosbags_and_mcap(run):
    from rosbags.highlevel import AnyReader

    from rotor_twin_msgs_py.blocks import msg_to_block

    bag = run["bag"]
    assert (bag / "metadata.yaml").exists()
    with AnyReader([bag]) as reader:
        topics = {c.topic for c in reader.connections}
        assert {"/rotor_twin/signals", "/diagnostics", "/clock"} <= topics
        conns = [c for c in reader.connections if c.topic == "/rotor_twin/signals"]
        t = np.concatenate([msg_to_block(reader.deserialize(raw, c.msgtype)).t
                            for c, _, raw in reader.messages(connections=conns)])
    np.testing.assert_allclose(np.diff(t), 1 / 2000.0, rtol=1e-6)
    assert t[-1] == pytest.approx(6.0, abs=1e-3)
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    mcaps = sorted(bag.glob("*.mcap"))
    assert mcaps
    n = 0
    for path in mcaps:
        with open(path, "rb") as fh:
            reader = make_reader(fh, decoder_factories=[DecoderFactory()])
            for _, _, _, decoded in reader.iter_decoded_messages(topics=["/rotor_twin/signals"]):
                n += 1
                assert decoded.layout.dim[1].label.startswith("t[s],")
    assert n == len(conns) or n > 0


def test_bad_scenario_fails_before_any_node_starts(tmp_path):
    bad = tmp_path / "bad.yaml"
    cases = {
        "model:\n  name: warp_drive\nscenario: {name: x}\n": "model.name",
        "scenario: {name: x}\n": "model: missing required key",
        "scenario: {name: x}\nmodel: {name: gear_coupling_rotor}\n"
        "simulation: {sample_rate: fast}\n": "simulation.sample_rate: must be a number",
        "scenario: {name: x}\nmodel: {name: gear_coupling_rotor, params: {l2: -1.0}}\n":
            "model.params.l2",
    }
    for text, expected in cases.items():
        bad.write_text(text)
        p = subprocess.run([sys.executable, "-m", "rotor_twin", "up", str(bad), "--run-dir",
                            str(tmp_path / "r")], capture_output=True, text=True, timeout=60)
        assert p.returncode == 2, p.stdout + p.stderr
        msg = (p.stdout + p.stderr).strip()
        assert expected in msg, msg
        assert len(msg.splitlines()) == 1, msg  # one line, no traceback
        assert "started" not in msg
    p = subprocess.run([sys.executable, "-m", "rotor_twin", "up", SCEN, "--duration", "-3"],
                       capture_output=True, text=True, timeout=60)
    assert p.returncode == 2 and "--duration: must be > 0" in p.stdout + p.stderr


def test_sigterm_shuts_everything_down_cleanly(tmp_path):
    proc = launch("up", SCEN, "--duration", "60", "--record", str(tmp_path / "bag"),
                  "--run-dir", str(tmp_path / "run"))
    buf = read_until(proc, "graph connected")
    time.sleep(2.0)
    proc.send_signal(signal.SIGTERM)
    out, _ = proc.communicate(timeout=60)
    out = buf + out
    assert "SIGTERM received" in out
    pids = child_pids(out)
    assert len(pids) == 3
    time.sleep(0.5)
    assert not any(alive(p) for p in pids.values()), out
    from rosbags.highlevel import AnyReader

    with AnyReader([tmp_path / "bag"]) as reader:  # the clean stop left a complete bag
        assert reader.message_count > 0


def test_dead_node_is_reported_with_its_log_tail(tmp_path):
    proc = launch("up", SCEN, "--duration", "60", "--run-dir", str(tmp_path / "run"))
    buf = read_until(proc, "graph connected")
    pids = child_pids(buf)
    os.kill(pids["diagnostics"], signal.SIGKILL)
    out, _ = proc.communicate(timeout=60)
    out = buf + out
    assert proc.returncode != 0
    assert "diagnostics (pid" in out and "exited with code -9" in out
    assert "last lines:" in out
    time.sleep(0.5)
    assert not any(alive(p) for p in pids.values())


def test_dead_node_is_restarted_when_configured(tmp_path):
    proc = launch("up", SCEN, "--duration", "8", "--restart", "on-failure",
                  "--run-dir", str(tmp_path / "run"))
    buf = read_until(proc, "graph connected")
    pids = child_pids(buf)
    os.kill(pids["diagnostics"], signal.SIGKILL)
    out, _ = proc.communicate(timeout=90)
    out = buf + out
    assert "restarted diagnostics (attempt 1/3" in out, out
    assert proc.returncode == 0, out
    assert "restarted 1x" in out
    time.sleep(0.5)
    assert not any(alive(p) for p in child_pids(out).values())

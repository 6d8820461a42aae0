"""Nodes run one by one with standard ROS parameter files, as a user would start them."""
from __future__ import annotations

import subprocess
import sys
import time

import numpy as np
import pytest

from rosgraph import ROOT, Listener

pytestmark = pytest.mark.ros


def test_simulator_alone_with_params_file_and_overrides(tmp_path):
    listener = Listener()
    time.sleep(0.5)
    cmd = [sys.executable, "-m", "rotor_twin", "node", "simulator", "--ros-args",
           "--params-file", str(ROOT / "config" / "nodes.yaml"),
           "-p", f"scenario:={ROOT / 'tests' / 'scenarios' / 'graph_short.yaml'}",
           "-p", "duration:=1.5", "-p", "pacing:=fast", "-p", "wait_for_subscribers:=1"]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=120, cwd=ROOT)
    time.sleep(0.3)
    listener.close()
    assert p.returncode == 0, p.stderr
    from rotor_twin_msgs_py.blocks import msg_to_block

    blocks = [msg_to_block(m) for m in listener.msgs["/rotor_twin/signals"]]
    t = np.concatenate([b.t for b in blocks])
    assert t[-1] == pytest.approx(1.5, abs=1e-3)
    assert len(t) == 3000  # the simulator waited for its subscriber: nothing missed


def test_simulator_with_a_bad_scenario_parameter_fails_in_one_line(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("scenario: {name: x}\nmodel: {name: gear_coupling_rotor, params: {m_dk: abc}}\n")
    p = subprocess.run([sys.executable, "-m", "rotor_twin", "node", "simulator", "--ros-args",
                        "-p", f"scenario:={bad}"], capture_output=True, text=True, timeout=60)
    assert p.returncode == 2
    assert "model.params.m_dk: must be a number" in p.stderr
    assert "Traceback" not in p.stderr


def _run_node_main(code: str) -> subprocess.CompletedProcess:
    """Run ``code`` (calling a node's own entry point, not the CLI's error handler)."""
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=60, cwd=ROOT)


@pytest.mark.parametrize("kind", ["simulator", "diagnostics"])
def test_a_node_given_a_bad_scenario_exits_with_the_configuration_code(tmp_path, kind):
    from rotor_twin.nodes.common import EXIT_CONFIG

    bad = tmp_path / "bad.yaml"
    bad.write_text("scenario: {name: x}\nmodel: {name: gear_coupling_rotor, params: {m_dk: abc}}\n")
    p = _run_node_main(f"import sys; from rotor_twin.nodes.{kind} import main; "
                       f"sys.exit(main(['rotor-twin', '--ros-args', '-p', 'scenario:={bad}']))")
    assert p.returncode == EXIT_CONFIG == 2, p.stderr
    assert "model.params.m_dk: must be a number" in p.stderr
    assert "Traceback" not in p.stderr
    assert len(p.stderr.strip().splitlines()) == 1


def test_a_node_whose_model_diverges_exits_with_the_cli_code_for_a_model_error():
    from rotor_twin.nodes.common import EXIT_DIVERGED

    p = _run_node_main(
        "import sys\n"
        "from rotor_twin.integrate.errors import DivergenceError\n"
        "from rotor_twin.nodes.common import run\n"
        "def make():\n"
        "    raise DivergenceError('gear_pair', 1.5, 'x beyond 1e3 m')\n"
        "sys.exit(run(make, ['rotor-twin']))\n")
    assert p.returncode == EXIT_DIVERGED == 3, p.stderr
    assert "gear_pair: integration diverged at t = 1.5 s" in p.stderr
    assert "Traceback" not in p.stderr

"""``rotor-twin sweep``: the gear pair's bifurcation diagram reproduces paper 002's regime sequence.

Paper 002 (soft bearings k11 = k22 = 0.25, Figs. 2, 3, 5, 6a): period-1 at ω_i = 0.8675, the 1/3
sub-harmonic (period-3) at 1.1256, chaos over 1.2335-1.4057, and a jump near ω_i = 1.0. With the
documented choices for the unreported parameters the twin's period-3 window is 1.06-1.12 and its
chaotic band 1.24-1.40 (docs/models/gear_pair.md). The test runs the command on
config/gear_pair_period1.yaml and reads everything back from the CSV files it wrote.
"""
from __future__ import annotations

import argparse
import csv
import json
from collections import defaultdict
from pathlib import Path

import numpy as np
import pytest
from matplotlib import image as mpimg

from rotor_twin import __version__
from rotor_twin.errors import ConfigError, RotorTwinError
from rotor_twin.report.commands import add_sweep_parser, run_sweep

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / "config/gear_pair_period1.yaml"


def _args(*argv: str) -> argparse.Namespace:
    p = argparse.ArgumentParser()
    add_sweep_parser(p.add_subparsers(dest="command"))
    return p.parse_args(["sweep", *argv])


@pytest.fixture(scope="module")
def sweep_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("sweep") / "gp"
    args = _args(str(CONFIG), "--param", "omega_i", "--from", "0.88", "--to", "1.40",
                 "--steps", "27", "--both-directions", "--lyapunov", "--settle", "300",
                 "--warmup", "1000", "--record", "48", "--jobs", "1", "--no-progress",
                 "-o", str(out))
    assert run_sweep(args) == 0
    return out


def _steps(out: Path) -> dict[str, list[dict]]:
    rows = defaultdict(list)
    for r in csv.DictReader((out / "sweep_steps.csv").open()):
        rows[r["direction"]].append(r)
    for d in rows:
        rows[d].sort(key=lambda r: float(r["omega_i"]))
    return rows


def _points(out: Path) -> dict[tuple[str, float], np.ndarray]:
    pts = defaultdict(list)
    for r in csv.DictReader((out / "sweep_points.csv").open()):
        pts[(r["direction"], round(float(r["omega_i"]), 6))].append(float(r["dte"]))
    return {k: np.array(v) for k, v in pts.items()}


def _runs(labels: list[str]) -> list[str]:
    return [s for i, s in enumerate(labels) if i == 0 or s != labels[i - 1]]


def test_sweep_reproduces_the_soft_bearing_regime_sequence(sweep_dir):
    steps = _steps(sweep_dir)
    fwd = steps["forward"]
    assert len(fwd) == 27 and len(steps["backward"]) == 27
    w = np.array([float(r["omega_i"]) for r in fwd])
    reg = [r["regime"] for r in fwd]
    runs = _runs(reg)
    # period-1 -> period-3 (1/3 sub-harmonic) -> chaos, in increasing ω_i, as in the paper
    i1 = runs.index("period-1")
    i3 = runs.index("period-3", i1)
    ic = runs.index("chaotic", i3)
    assert i1 == 0 and ic > i3
    assert all(r == "chaotic" for wi, r in zip(w, reg) if wi >= 1.30)   # paper: 1.2335-1.4057
    assert all(r == "period-1" for wi, r in zip(w, reg) if wi <= 0.96)   # paper Fig. 2: 0.8675
    p3 = [wi for wi, r in zip(w, reg) if r == "period-3"]
    assert min(p3) >= 1.0 and max(p3) <= 1.2 and 1.10 in np.round(p3, 2)  # paper Fig. 3: 1.1256
    # the section points themselves (not the regime column): 1, 3 and many distinct values
    pts = _points(sweep_dir)
    scale = max(np.ptp(v) for v in pts.values())
    distinct = {k: np.unique(np.round(v / scale, 4)).size for k, v in pts.items()}
    assert distinct[("forward", 0.9)] == 1
    assert distinct[("forward", 1.1)] == 3
    assert distinct[("forward", 1.36)] > 40  # 48 recorded points, none repeating
    lam = {round(float(r["omega_i"]), 6): float(r["lyapunov_per_s"]) for r in fwd}
    assert all(lam[round(wi, 6)] > 0 for wi in w if wi >= 1.30)


def test_sweep_shows_the_jump_near_omega_1_forward_and_backward_branches_differ(sweep_dir):
    """Paper 002: "a jump at ω ≈ 1.0" (soft bearings). Forward the small period-1 branch jumps up
    between 0.96 and 1.0; backward the large branch persists below it (hysteresis)."""
    steps = _steps(sweep_dir)
    amp = {d: {round(float(r["omega_i"]), 6): float(r["amplitude_dte"]) for r in rows}
           for d, rows in steps.items()}
    ws = sorted(amp["forward"])
    ratios = [(amp["forward"][b] / amp["forward"][a], b) for a, b in zip(ws, ws[1:])]
    big, where = max(ratios)
    assert big > 2.0 and 0.9 <= where <= 1.05, ratios
    assert amp["backward"][0.9] > 2.0 * amp["forward"][0.9]


def test_sweep_writes_plots_and_provenance(sweep_dir):
    for name in ("bifurcation.png", "amplitude.png"):
        raw = (sweep_dir / name).read_bytes()
        assert raw[:8] == b"\x89PNG\r\n\x1a\n" and len(raw) > 20_000
        img = mpimg.imread(sweep_dir / name)
        assert img[..., :3].reshape(-1, 3).std(axis=0).max() > 0.05
    info = json.loads((sweep_dir / "sweep_info.json").read_text())
    assert info["software"] == f"rotor-twin {__version__}"
    assert info["model"] == "gear_pair" and info["param"] == "omega_i"
    assert info["model_params"]["k11"] == 0.25 and info["settings"]["record_periods"] == 48
    assert [r[2] for r in info["regimes"]["forward"]][0] == "period-1"


def test_bad_sweep_arguments_are_one_line_errors(tmp_path):
    with pytest.raises(ConfigError, match="--steps"):
        run_sweep(_args(str(CONFIG), "--param", "omega_i", "--from", "1", "--to", "2",
                        "--steps", "0", "-o", str(tmp_path)))
    with pytest.raises(RotorTwinError, match="param"):
        run_sweep(_args(str(CONFIG), "--param", "no_such", "--from", "1", "--to", "2",
                        "--steps", "2", "-o", str(tmp_path), "--no-progress"))
    with pytest.raises(RotorTwinError, match="not a scheduler address"):
        run_sweep(_args(str(CONFIG), "--param", "omega_i", "--from", "1", "--to", "2",
                        "--steps", "2", "-o", str(tmp_path), "--no-progress",
                        "--dask", "scheduler:8786"))


def test_sweep_on_a_local_dask_cluster_writes_what_the_local_run_writes(tmp_path):
    # the same sweep through Dask (two worker processes on 127.0.0.1) and in this process:
    # the Poincaré points file is identical
    common = [str(CONFIG), "--param", "omega_i", "--from", "0.8", "--to", "1.0", "--steps",
              "3", "--both-directions", "--settle", "40", "--warmup", "100", "--record", "24",
              "--samples-per-period", "8", "--no-progress"]
    run_sweep(_args(*common, "--jobs", "1", "-o", str(tmp_path / "here")))
    run_sweep(_args(*common, "--jobs", "2", "--dask", "local", "-o", str(tmp_path / "dask")))
    here = (tmp_path / "here" / "sweep_points.csv").read_text()
    assert here.count("\n") > 6 * 24
    assert (tmp_path / "dask" / "sweep_points.csv").read_text() == here

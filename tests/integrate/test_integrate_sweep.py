"""The bifurcation sweep: period detection, keyphasor strobing, continuation, CSV, parallel."""
from __future__ import annotations

import csv
import math
from dataclasses import dataclass

import numpy as np
import pytest
from numba import njit

from oracles.rk4 import rk4_block
from rotor_twin.integrate.errors import SweepError
from rotor_twin.integrate.sweep import (
    SweepSettings,
    bifurcation_sweep,
    classify_period,
    plan_branches,
    regime_label,
    run_branch,
)
from rotor_twin.models.base import Block, Channel, DrivetrainModel, Shaft
from rotor_twin.models.gear_pair import GearPair
from rotor_twin.parameters import param


# ------------------------------------------------------------------ a forced oscillator model
@njit(cache=True)
def _osc_rhs(t, y, s, p, dy):
    # m x'' + c x' + k x + k3 x^3 = F cos(Φ), Φ' = s (a shaft-driven forcing)
    dy[0] = y[1]
    dy[1] = (p[3] * math.cos(y[2]) - p[1] * y[1] - p[2] * y[0] - p[4] * y[0] ** 3) / p[0]
    dy[2] = s


@njit(cache=True)
def _osc_out(t, y, s, p, row):
    row[0] = y[0]
    row[1] = y[1]
    row[2] = y[2]
    row[3] = s


@dataclass(frozen=True)
class OscParams:
    """Forced (Duffing) oscillator, SI."""

    m: float = param(1.0, unit="kg", lo=0.0, lo_open=True)
    c: float = param(0.4, unit="N s/m", lo=0.0)
    k: float = param(100.0, unit="N/m")
    F: float = param(1.0, unit="N")
    k3: float = param(0.0, unit="N/m^3")
    Omega: float = param(8.0, unit="rad/s", lo=0.0)


class ForcedOscillator(DrivetrainModel):
    """Test model with the default strobe period: the sweep must strobe on its keyphasor."""

    name = "forced_oscillator_test"
    paper = "test fixture"
    params_type = OscParams
    speed_parameter = "Omega"

    @property
    def channels(self):
        return (Channel("x", "m", "position", "x"), Channel("v", "m/s", "velocity", "x"),
                Channel("theta", "rad", "angle", "shaft"),
                Channel("Omega", "rad/s", "speed", "shaft"))

    @property
    def shafts(self):
        return (Shaft("shaft", "theta", "Omega"),)

    n_state = 3

    def packed(self):
        P = self.params
        return np.array([P.m, P.c, P.k, P.F, P.k3])

    def equilibrium(self, speed=None):
        return np.zeros(3)

    def initial_state(self):
        return np.array([0.0, 0.0, 0.3])  # a phase offset: the sweep must re-align the section

    def advance(self, state, t0, n_samples, dt, speed0, speed1):
        p = self.packed()
        Y = np.empty((n_samples, 4))
        sub = max(1, int(math.ceil(dt / 2e-3)))
        rk4_block(_osc_rhs, _osc_out, state, t0, dt, n_samples, sub, p, speed0, speed1, Y, 1e9)
        return Block(t=t0 + dt * np.arange(1, n_samples + 1), y=Y)


@pytest.fixture
def osc_model():
    return ForcedOscillator


# ------------------------------------------------------------------------------ unit tests
def test_classify_period_finds_period_n_and_rejects_aperiodic_sets():
    rng = np.random.default_rng(0)
    base = rng.normal(size=(3, 2))
    pts = np.tile(base, (12, 1)) + 1e-7 * rng.normal(size=(36, 2))
    r = classify_period(pts, scale=np.ptp(pts, axis=0), n_max=12, rtol=1e-3)
    assert r.period == 3 and r.n_clusters == 3
    # a rotation by an irrational angle (quasi-periodic section) has no period <= n_max
    k = np.arange(64)
    qp = np.c_[np.cos(2 * np.pi * k * (np.sqrt(5) - 1) / 2), np.sin(2 * np.pi * k * 0.618034)]
    r = classify_period(qp, scale=2.0, n_max=12, rtol=1e-3)
    assert r.period == 0 and r.n_clusters > 50
    with pytest.raises(SweepError, match="2 n_max"):
        classify_period(pts[:10], 1.0, n_max=12)


def test_regime_labels_and_branch_planning():
    assert regime_label(2) == "period-2"
    assert regime_label(0) == "quasi/chaotic"
    assert regime_label(0, 0.05) == "chaotic"
    assert regime_label(0, 0.001) == "quasi-periodic"
    assert regime_label(0, -0.2) == "long-period"
    b = plan_branches([1.0, 2.0, 3.0, 4.0, 5.0], chunks=2)
    assert [x.direction for x in b] == ["forward", "forward", "backward", "backward"]
    assert list(b[0].values) == [1.0, 2.0, 3.0] and list(b[2].values) == [5.0, 4.0, 3.0]
    with pytest.raises(SweepError, match="chunks"):
        plan_branches([1.0, 2.0], chunks=3)
    with pytest.raises(SweepError, match="record_periods"):
        SweepSettings(record_periods=10, n_max=12).validate()


def test_keyphasor_strobe_of_a_linear_oscillator_matches_the_closed_form(osc_model):
    """Speed sweep at the default (keyphasor) strobe period: amplitude and section point exact."""
    w = np.array([6.0, 10.0, 14.0])
    s = SweepSettings(settle_periods=250, warmup_periods=250, record_periods=24,
                      samples_per_period=64, channels=("x",))
    r = bifurcation_sweep(osc_model, w, settings=s, n_workers=1, progress=False)
    assert r.param == "Omega" and len(r) == 6
    P = OscParams()
    for i in range(len(r)):
        W = r.values[i]
        H = P.F / ((P.k - P.m * W**2) + 1j * P.c * W)  # x = Re(H e^{iΦ})
        assert r.regime[i] == "period-1"
        assert r.amplitude[i] == pytest.approx(abs(H), rel=2e-3)
        # the section sits at Φ ≡ 0 (mod 2π): x = Re(H)
        assert np.allclose(r.poincare[i][:, 0], H.real, atol=2e-3 * abs(H))
    # forward and backward agree for a linear system (no coexisting attractors)
    f, b = r.branch("forward"), r.branch("backward")
    assert np.allclose(f.amplitude, b.amplitude[::-1], rtol=1e-4)


def test_a_param_sweep_detects_period_doubling_of_a_duffing_oscillator(osc_model):
    """Double-well Duffing x'' + 0.3x' - x + x³ = γ cos(1.2 t) (Guckenheimer & Holmes §2.2):
    γ = 0.20 period-1, 0.28 period-2, 0.50 chaotic (positive Lyapunov exponent by finite
    differences of two trajectories, computed here independently of the sweep)."""
    base = OscParams(m=1.0, c=0.3, k=-1.0, k3=1.0, F=0.2, Omega=1.2)
    s = SweepSettings(settle_periods=150, warmup_periods=300, record_periods=48,
                      samples_per_period=32, channels=("x", "v"))
    res = run_branch(osc_model, base, "F", [0.20, 0.28, 0.50], s)
    assert [r.period for r in res] == [1, 2, 0]
    # chaos at γ = 0.5: two trajectories 1e-9 apart separate exponentially
    m = ForcedOscillator(OscParams(m=1.0, c=0.3, k=-1.0, k3=1.0, F=0.5, Omega=1.2))
    ya = np.array([0.1, 0.0, 0.0])
    m.advance(ya, 0.0, 2000, 0.05, 1.2, 1.2)
    yb = ya + np.array([1e-9, 0.0, 0.0])
    m.advance(ya, 0.0, 3000, 0.05, 1.2, 1.2)
    m.advance(yb, 0.0, 3000, 0.05, 1.2, 1.2)
    assert np.linalg.norm(ya[:2] - yb[:2]) > 1e-3  # 1e6-fold growth in 150 s


def test_bad_sweep_inputs_name_the_knob():
    with pytest.raises(SweepError, match="param"):
        bifurcation_sweep(GearPair, [1.0], param="no_such_field", n_workers=1, progress=False)
    with pytest.raises(SweepError, match="channels"):
        bifurcation_sweep(GearPair, [1.0], param="omega_i", n_workers=1, progress=False,
                          settings=SweepSettings(channels=("nope",)))
    with pytest.raises(SweepError, match="values"):
        bifurcation_sweep(GearPair, [], param="omega_i", n_workers=1, progress=False)


def test_csv_export_round_trips(tmp_path, osc_model):
    s = SweepSettings(settle_periods=20, warmup_periods=20, record_periods=24,
                      samples_per_period=16, channels=("x", "v"))
    r = bifurcation_sweep(osc_model, [8.0, 9.0], settings=s, n_workers=1, progress=False)
    p = r.to_csv(tmp_path / "sweep.csv")
    rows = list(csv.DictReader(p.open()))
    assert len(rows) == len(r) * s.record_periods
    assert set(rows[0]) >= {"direction", "Omega", "regime", "period", "k", "x", "v"}
    assert float(rows[0]["x"]) == r.poincare[0][0, 0]
    q = r.to_csv(tmp_path / "steps.csv", points=False)
    assert len(list(csv.DictReader(q.open()))) == len(r)


def test_chunked_branches_restart_with_warmup_and_reassemble_in_order():
    """Two chunks per direction (each chunk after the first restarts from the initial state
    with its own warm-up): rows come back in plan order and match the unchunked run where the
    attractor is unique (ω = 0.6-0.75, period-1, no coexisting branch)."""
    s = SweepSettings(settle_periods=300, warmup_periods=600, record_periods=24,
                      samples_per_period=8)
    w = [0.60, 0.65, 0.70, 0.75]
    one = bifurcation_sweep(GearPair, w, param="omega_i", settings=s, n_workers=1,
                            progress=False)
    two = bifurcation_sweep(GearPair, w, param="omega_i", settings=s, n_workers=1, chunks=2,
                            progress=False)
    assert list(two.values) == w + w[::-1] and list(two.direction[:4]) == ["forward"] * 4
    assert all(r == "period-1" for r in two.regime)
    np.testing.assert_allclose(two.amplitude, one.amplitude, rtol=1e-6)
    with pytest.raises(SweepError, match="channels"):
        from rotor_twin.integrate.sweep import SweepResult
        SweepResult.from_branches(GearPair, "omega_i", SweepSettings(),
                                  plan_branches(w), [[], []])


def test_parallel_sweep_equals_the_serial_one():
    """Two spawn workers (one per direction) give bit-identical rows to the in-process run."""
    s = SweepSettings(settle_periods=40, warmup_periods=100, record_periods=24,
                      samples_per_period=8)
    w = [0.8, 0.9, 1.0]
    serial = bifurcation_sweep(GearPair, w, param="omega_i", settings=s, n_workers=1,
                               progress=False)
    par = bifurcation_sweep(GearPair, w, param="omega_i", settings=s, n_workers=2,
                            progress=False)
    assert list(par.direction) == list(serial.direction)
    for a, b in zip(serial.poincare, par.poincare):
        np.testing.assert_array_equal(a, b)
    assert serial.regime == par.regime

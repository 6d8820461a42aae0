"""The dual rotor's dedicated RK4 kernel (kernel.dr_block) reproduces the shared rk4_block path.

The reference is the shared ``rotor_twin.integrate.rk4.rk4_block`` driving the element-wise
oracle ``oracles.dual_rotor.dr_rhs`` / ``dr_out`` with the flat vector ``model.packed()``. Both
take the same RK4 steps at the same stage speeds, so outputs and states must agree to
round-off (the kernel only reorders sums).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from oracles.dual_rotor import H_ACC, dr_jac, dr_out, dr_rhs
from oracles.rk4 import benettin, rk4_block
from rotor_twin.config import load_scenario
from rotor_twin.models.base import DivergenceError
from rotor_twin.models.dual_rotor import DualRotor, DualRotorParams

CONFIG = Path(__file__).resolve().parents[3] / "config"
TOL = 1e-9


def _old_advance(m: DualRotor, y: np.ndarray, t0: float, n: int, dt: float, s0: float,
                 s1: float) -> np.ndarray:
    """The shared generic RK4 with the oracle dr_rhs / dr_out (outputs; y in place)."""
    p = m.packed()
    p[H_ACC] = (s1 - s0) / (n * dt)
    Y = np.empty((n, len(m.channels)))
    good = rk4_block(dr_rhs, dr_out, y, float(t0), float(dt), int(n), m.substeps(dt), p,
                     float(s0), float(s1), Y, 1e6)
    assert good == n
    return Y


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    """max |a − b| relative to each column's (channel's / state's) largest |a|."""
    a2 = np.atleast_2d(a)
    b2 = np.atleast_2d(b)
    scale = np.max(np.abs(a2), axis=0)
    scale[scale == 0.0] = 1.0
    return float(np.max(np.abs(a2 - b2) / scale))


def _compare(m: DualRotor, y0: np.ndarray, t0: float, n: int, dt: float, s0: float,
             s1: float) -> tuple[float, float]:
    ya = y0.copy()
    yb = y0.copy()
    Ya = _old_advance(m, ya, t0, n, dt, s0, s1)
    blk = m.advance(yb, t0, n, dt, s0, s1)
    assert blk.y.shape == Ya.shape
    assert np.array_equal(blk.t, t0 + dt * np.arange(1, n + 1))  # the times as before
    assert np.all(np.isfinite(blk.y))
    # the state's angles grow; the modal part is compared to its own size
    r = m.r
    e_state = max(float(np.max(np.abs(ya[:2 * r] - yb[:2 * r])) / np.max(np.abs(ya[:2 * r]))),
                  float(np.max(np.abs(ya[2 * r:] - yb[2 * r:]) / np.abs(ya[2 * r:]))))
    return _rel(Ya, blk.y), e_state


@pytest.fixture(scope="module")
def c2():
    sc = load_scenario(CONFIG / "dual_rotor_combination_C2.yaml")
    m = sc.make_model()
    w = sc.speed.value
    y = m.initial_state()
    m.advance(y, -0.3, 3000, 1e-4, w, w)  # off the initial transient (new path: cheap)
    return m, y, w


def test_constant_speed_C2_agrees_to_round_off(c2):
    m, y0, w = c2
    e_out, e_state = _compare(m, y0, 0.0, 600, 1e-4, w, w)
    assert e_out < TOL and e_state < TOL, (e_out, e_state)
    # the comparison can fail: a 1e-7 relative change of the speed is seen
    ya = y0.copy()
    Ya = _old_advance(m, ya, 0.0, 600, 1e-4, w, w)
    Yc = m.advance(y0.copy(), 0.0, 600, 1e-4, w * (1 + 1e-7), w * (1 + 1e-7)).y
    assert _rel(Ya, Yc) > 100 * TOL


def test_large_shaft_angles_agree(c2):
    """After ~1 h at ω₁ (θ ≈ 7e5 rad) the kernel's rotated stage angles (constant speed) still
    agree with cos/sin of the stage angle: the difference is the rounding of θ itself."""
    m, y0, w = c2
    y = y0.copy()
    y[-3:] += 7e5 * np.array([1.0, m.params.lam, m.cage_ratio])
    e_out, e_state = _compare(m, y, 3600.0, 400, 1e-4, w, w)
    assert e_out < TOL and e_state < TOL, (e_out, e_state)


def test_ramp_with_substeps_agrees_to_round_off(c2):
    """Speed ramp (tangential unbalance term, damping rebuilt per stage) and 3 substeps."""
    m, y0, w = c2
    dt = 5e-4
    assert m.substeps(dt) >= 3
    e_out, e_state = _compare(m, y0, 0.3, 300, dt, 200.0, 212.0)
    assert e_out < TOL and e_state < TOL, (e_out, e_state)


def test_general_exponent_odd_reduction_size_and_gravity_agree():
    """pow path (n ≠ 3/2), a reduction size that is not a multiple of 4, gravity preload."""
    m = DualRotor(DualRotorParams(n_exp=1.4, n_modes=11, Nb=9, g=9.81, delta0=2e-6))
    assert m.r % 4 != 0
    y0 = m.initial_state()
    w = 180.0
    m.advance(y0, -0.1, 1000, 1e-4, w, w)
    e_out, e_state = _compare(m, y0, 0.0, 400, 1e-4, w, w + 5.0)
    assert e_out < TOL and e_state < TOL, (e_out, e_state)
    # balls are in contact and out of it during the run (both branches of the ball loop)
    nc = m.advance(y0.copy(), 0.0, 400, 1e-4, w, w).y[:, m.channel_index("nc_IS")]
    assert 0 < nc.max() < m.params.Nb


def test_non_finite_state_raises_divergence(c2):
    m, y0, w = c2
    y = y0.copy()
    y[3] = np.nan
    with pytest.raises(DivergenceError):
        m.advance(y, 0.0, 10, 1e-4, w, w)


def test_x_max_divergence_reports_the_first_sample_beyond_the_bound(c2):
    """The |Δ| > x_max check (now inside the kernel) fires at the sample the old check found."""
    m, y0, w = c2
    Ya = _old_advance(m, y0.copy(), 0.0, 300, 1e-4, w, w)
    i = m.channel_index("dx_IS")
    d = np.hypot(Ya[:, i], Ya[:, i + 1])
    x_max = 0.5 * (d[:5].max() + d.max())
    first = int(np.argmax(d > x_max))
    assert first >= 5
    tight = DualRotor(DualRotorParams(x_max=x_max))
    with pytest.raises(DivergenceError) as err:
        tight.advance(y0.copy(), 0.0, 300, 1e-4, w, w)
    assert err.value.t == pytest.approx(1e-4 * (first + 1), abs=1e-12)
    m.advance(y0.copy(), 0.0, 300, 1e-4, w, w)  # the nominal bound is not reached


@pytest.mark.parametrize("params", [{}, {"n_exp": 1.4, "n_modes": 11, "Nb": 9, "g": 9.81,
                                         "delta0": 2e-6}])
def test_lyapunov_kernel_reproduces_the_shared_benettin(params):
    """DualRotor.lyapunov (kernel.dr_benettin) against the shared benettin(dr_rhs, dr_jac)."""
    m = DualRotor(DualRotorParams(**params))
    w = 205.7
    y0 = m.initial_state()
    m.advance(y0, -0.2, 2000, 1e-4, w, w)
    h = m.step_size()
    n = 1500
    v0 = np.zeros(m.n_state)
    v0[:2 * m.r] = 1.0
    p = m.packed()
    p[H_ACC] = 0.0
    ya = y0.copy()
    lam_old, ok = benettin(dr_rhs, dr_jac, ya, 0.0, h, n, 50, p, w, v0)
    assert ok
    yb = y0.copy()
    lam_new = m.lyapunov(yb, 0.0, n * h, w)
    assert abs(lam_new - lam_old) < TOL * abs(lam_old), (lam_new, lam_old)
    r = m.r
    assert np.max(np.abs(ya[:2 * r] - yb[:2 * r])) < TOL * np.max(np.abs(ya[:2 * r]))
    assert np.max(np.abs(ya[2 * r:] - yb[2 * r:])) < TOL * np.max(np.abs(ya[2 * r:]))
    # and it can fail: another speed gives another exponent
    assert abs(m.lyapunov(y0.copy(), 0.0, n * h, w + 20.0) - lam_old) > 1e-6 * abs(lam_old)

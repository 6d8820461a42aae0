"""Shooting / Floquet / continuation (rotor_twin.integrate.shooting), the capped RK4 step rule
(rotor_twin.integrate.rk4_capped) and the array-form capped RK4 block integrator of the oracles
against closed-form reference systems."""
from __future__ import annotations

import math

import numpy as np
import pytest
from numba import njit

from oracles.rk4_capped import rk4_block_capped
from rotor_twin.integrate.errors import ShootingError
from rotor_twin.integrate.rk4_capped import capped_step
from rotor_twin.integrate.shooting import (
    continue_forced,
    floquet_multipliers,
    monodromy,
    shoot_autonomous,
    shoot_forced,
)

# --------------------------------------------------------------------- forced linear oscillator
# x'' + 2 ζ ω x' + ω² x = cos Φ, Φ' = s; state (x, x', Φ); p = (ω, ζ)


@njit(cache=True)
def _osc_rhs(t, y, s, p, dy):
    dy[0] = y[1]
    dy[1] = -2.0 * p[1] * p[0] * y[1] - p[0] ** 2 * y[0] + math.cos(y[2])
    dy[2] = s


@njit(cache=True)
def _osc_jac(t, y, s, p, J):
    J[:, :] = 0.0
    J[0, 1] = 1.0
    J[1, 0] = -p[0] ** 2
    J[1, 1] = -2.0 * p[1] * p[0]
    J[1, 2] = -math.sin(y[2])


def test_forced_linear_oscillator_orbit_and_multipliers_closed_form():
    w, zeta, s = 3.0, 0.05, 2.0
    p = np.array([w, zeta])
    T = 2 * math.pi / s
    orb = shoot_forced(_osc_rhs, _osc_jac, np.array([0.0, 0.0, 0.0]), p, s, T, 2000,
                       free=(0, 1), tol=1e-12)
    # harmonic solution x = Re(H e^{iΦ}), H = 1/(ω² - s² + 2iζωs), at Φ = 0
    H = 1.0 / (w**2 - s**2 + 2j * zeta * w * s)
    assert orb.y0[0] == pytest.approx(H.real, abs=1e-9)
    assert orb.y0[1] == pytest.approx((1j * s * H).real, abs=1e-9)
    # multipliers exp(λ T), λ = -ζω ± iω sqrt(1-ζ²)
    lam = -zeta * w + 1j * w * math.sqrt(1 - zeta**2)
    expect = np.exp(lam * T)
    mu = orb.multipliers
    assert np.allclose(np.sort_complex(mu), np.sort_complex(np.array([expect, expect.conjugate()])),
                       atol=1e-8)
    assert orb.stable and orb.max_multiplier == pytest.approx(abs(expect), rel=1e-8)
    assert orb.iterations <= 2  # linear problem: Newton converges in one step


def test_monodromy_derivative_matches_finite_differences():
    p = np.array([3.0, 0.05])
    y0 = np.array([0.3, -0.2, 0.7])
    mono = monodromy(_osc_rhs, _osc_jac, y0, p, 2.0, 1.3, 500)
    eps = 1e-6
    for j in range(3):
        d = np.zeros(3)
        d[j] = eps
        yp = monodromy(_osc_rhs, _osc_jac, y0 + d, p, 2.0, 1.3, 500).y_end
        ym = monodromy(_osc_rhs, _osc_jac, y0 - d, p, 2.0, 1.3, 500).y_end
        assert np.allclose((yp - ym) / (2 * eps), mono.matrix[:, j], atol=1e-7)


def test_bad_input_is_named():
    p = np.array([3.0, 0.05])
    with pytest.raises(ValueError, match="free"):
        shoot_forced(_osc_rhs, _osc_jac, np.zeros(3), p, 2.0, 1.0, 10, free=(0, 5))
    with pytest.raises(ValueError, match="period"):
        monodromy(_osc_rhs, _osc_jac, np.zeros(3), p, 2.0, -1.0, 10)


# ------------------------------------------------------------------------------- van der Pol
# x'' - μ (1 - x²) x' + x = 0 plus z' = tr J = μ (1 - x²) (Liouville: det M = exp Δz)


@njit(cache=True)
def _vdp_rhs(t, y, s, p, dy):
    mu = p[0]
    dy[0] = y[1]
    dy[1] = mu * (1.0 - y[0] ** 2) * y[1] - y[0]
    dy[2] = mu * (1.0 - y[0] ** 2)


@njit(cache=True)
def _vdp_jac(t, y, s, p, J):
    mu = p[0]
    J[:, :] = 0.0
    J[0, 1] = 1.0
    J[1, 0] = -2.0 * mu * y[0] * y[1] - 1.0
    J[1, 1] = mu * (1.0 - y[0] ** 2)
    J[2, 0] = -2.0 * mu * y[0]


def test_van_der_pol_period_trivial_multiplier_and_liouville():
    p = np.array([1.0])
    # guess: x = 2, x' = 0 (phase condition x'(0) = 0 on the cycle), T ~ 2π
    orb = shoot_autonomous(_vdp_rhs, _vdp_jac, np.array([2.0, 0.0, 0.0]), p, 0.0, 6.3, 4000,
                           phase_index=1, free=(0, 1), tol=1e-11)
    assert orb.period == pytest.approx(6.663286859323130, rel=1e-8)  # known VdP(μ=1) period
    assert orb.y0[0] == pytest.approx(2.008619860, abs=1e-6)  # amplitude at x' = 0
    mu = orb.multipliers
    assert abs(mu[0] - 1.0) < 1e-7  # trivial multiplier
    # Liouville: μ1 μ2 = exp(∮ tr J dt)
    mono = monodromy(_vdp_rhs, _vdp_jac, orb.y0, p, 0.0, orb.period, 4000)
    assert np.prod(mu).real == pytest.approx(math.exp(mono.y_end[2] - orb.y0[2]), rel=1e-7)
    assert orb.stable and 0 < orb.max_multiplier < 1e-3


def test_shoot_autonomous_requires_phase_index_in_free():
    with pytest.raises(ValueError, match="phase_index"):
        shoot_autonomous(_vdp_rhs, _vdp_jac, np.array([2.0, 0.0, 0.0]), np.array([1.0]), 0.0,
                         6.3, 100, phase_index=2, free=(0, 1))


# ------------------------------------------------------- phase locking with exactly known folds
# θ' = ω0 - s - K sin θ (phase difference to the forcing), u' = -u + cos Φ, Φ' = s.
# The 1-revolution orbit exists iff |s - ω0| <= K (folds at ω0 ± K), stable branch cos θ > 0.


@njit(cache=True)
def _lock_rhs(t, y, s, p, dy):
    dy[0] = p[0] - s - p[1] * math.sin(y[0])
    dy[1] = -y[1] + math.cos(y[2])
    dy[2] = s


@njit(cache=True)
def _lock_jac(t, y, s, p, J):
    J[:, :] = 0.0
    J[0, 0] = -p[1] * math.cos(y[0])
    J[1, 1] = -1.0
    J[1, 2] = -math.sin(y[2])


def test_continuation_stops_at_the_exact_folds():
    w0, K = 5.0, 0.3
    p = np.array([w0, K])
    s0 = 5.05
    T = 2 * math.pi / s0
    orb = shoot_forced(_lock_rhs, _lock_jac, np.array([0.0, 0.0, 0.0]), p, s0, T, 400,
                       free=(0, 1), tol=1e-12)
    assert math.sin(orb.y0[0]) == pytest.approx((w0 - s0) / K, abs=1e-9)
    assert orb.multipliers[0] == pytest.approx(math.exp(-K * math.cos(orb.y0[0]) * T), rel=1e-6)
    up = continue_forced(_lock_rhs, _lock_jac, orb, p, lambda s: 2 * math.pi / s, 0.02, 6.0,
                         h_max=2e-3, min_step=1e-5, free=(0, 1))
    lo = continue_forced(_lock_rhs, _lock_jac, orb, p, lambda s: 2 * math.pi / s, 0.02, 4.0,
                         h_max=2e-3, min_step=1e-5, free=(0, 1))
    assert "fold" in up.end_reason and "fold" in lo.end_reason
    assert w0 + K - 2e-5 <= up.border <= w0 + K
    assert w0 - K <= lo.border <= w0 - K + 2e-5
    # the largest multiplier tends to 1 at the folds (Brommundt Fig. 10)
    assert up.max_multiplier[-1] > 0.97 and lo.max_multiplier[-1] > 0.97
    assert np.all(up.max_multiplier < 1.0)


def test_shooting_fails_loudly_outside_the_locking_interval():
    p = np.array([5.0, 0.3])
    s = 5.5  # |s - ω0| > K: θ drifts, no periodic orbit
    with pytest.raises(ShootingError):
        shoot_forced(_lock_rhs, _lock_jac, np.array([0.0, 0.0, 0.0]), p, s, 2 * math.pi / s,
                     400, free=(0, 1), max_iter=15)


def test_floquet_multipliers_sorted_by_modulus():
    mu = floquet_multipliers(np.diag([0.1, -0.9, 0.5]))
    assert np.allclose(mu, [-0.9, 0.5, 0.1])


# --------------------------------------------------------------------- capped RK4 integrator
# stiff linear decay x' = -λ x (λ = 1e4) and a slow phase; hcap = c/λ


@njit(cache=True)
def _stiff_rhs(t, y, s, p, dy):
    dy[0] = -p[0] * y[0]
    dy[1] = s


@njit(cache=True)
def _stiff_out(t, y, s, p, row):
    row[0] = y[0]
    row[1] = y[1]


@njit(cache=True)
def _cap(t, y, s, p, dy):
    return p[1] / p[0]


@njit(cache=True)
def _nocap(t, y, s, p, dy):
    return 1e300


def test_capped_rk4_is_stable_where_fixed_steps_are_not_and_lands_on_samples():
    lam = 1e4
    n, dt = 50, 1e-3
    Y = np.empty((n, 2))
    y = np.array([1.0, 0.0])
    good, steps = rk4_block_capped(_stiff_rhs, _stiff_out, _nocap, y, 0.0, dt, n, 1e-3,
                                   np.array([lam, 1.0]), 2.0, 2.0, Y, 1e6)
    assert good < n  # h λ = 10 > 2.78: the uncapped RK4 blows up
    y = np.array([1.0, 0.0])
    good, steps = rk4_block_capped(_stiff_rhs, _stiff_out, _cap, y, 0.0, dt, n, 1e-3,
                                   np.array([lam, 0.5]), 1.0, 3.0, Y, 1e6)
    assert good == n
    assert steps == n * 20  # h = 0.5/λ = 5e-5: 20 steps per output interval
    t = dt * np.arange(1, n + 1)
    assert np.max(np.abs(Y[:, 0] - np.exp(-lam * t))) < 1e-3
    # ramp 1 -> 3 over the block: the phase is its exact integral at the sample times
    assert np.allclose(Y[:, 1], t + 0.5 * (2.0 / (n * dt)) * t**2, atol=1e-12)


@njit(cache=True)
def _capped_step(h_cap, h_max, rem):
    return capped_step(h_cap, h_max, rem)


def test_capped_step_takes_the_smaller_step_and_lands_on_the_sample():
    assert _capped_step(3e-5, 2.5e-5, 1e-4) == 2.5e-5  # the accuracy step h_max
    assert _capped_step(5e-6, 2.5e-5, 1e-4) == 5e-6  # the cap
    assert _capped_step(3e-5, 2.5e-5, 2.5e-5 * (1.0 + 1e-10)) == 2.5e-5 * (1.0 + 1e-10)  # no sliver
    assert _capped_step(3e-5, 2.5e-5, 2e-5) == 2e-5  # the rest of the output interval
    assert not _capped_step(math.nan, 2.5e-5, 1e-4) > 0.0  # the caller stops
    assert not _capped_step(-1.0, 2.5e-5, 1e-4) > 0.0

"""The shared RK4 building blocks (rotor_twin.integrate.rk4) against closed-form solutions.

The tuple-state step, tangent step and Benettin driver are checked on a damped oscillator with
a driven phase; the array-form integrators of ``tests/oracles/rk4.py`` (the references of the
model kernels) are checked on the same system, and the building blocks must give their numbers
bit for bit (same operations in the same order).
"""
from __future__ import annotations

import numpy as np
from numba import njit

from oracles.rk4 import benettin as benettin_array
from oracles.rk4 import rk4_block
from rotor_twin.integrate.ramp import ramp_speed
from rotor_twin.integrate.rk4 import axpy, benettin, quotient, rk4_step, sum_of_squares


@njit(cache=True)
def _osc_rhs(t, y, s, p, dy):
    # damped oscillator x'' + 2 ζ ω x' + ω² x = 0, plus a phase angle driven at speed s
    dy[0] = y[1]
    dy[1] = -2.0 * p[1] * p[0] * y[1] - p[0] ** 2 * y[0]
    dy[2] = s


@njit(cache=True)
def _osc_out(t, y, s, p, row):
    row[0] = y[0]
    row[1] = y[2]
    row[2] = s


@njit(cache=True)
def _osc_jac(t, y, s, p, J):
    J[:, :] = 0.0
    J[0, 1] = 1.0
    J[1, 0] = -p[0] ** 2
    J[1, 1] = -2.0 * p[1] * p[0]


@njit(inline="always")
def _osc_f(y, s, k):
    w, zeta = k
    return y[1], -2.0 * zeta * w * y[1] - w**2 * y[0], s


@njit(inline="always")
def _osc_jv(y, v, s, k):
    w, zeta = k
    return v[1], -(w**2) * v[0] + -2.0 * zeta * w * v[1], 0.0


@njit(inline="always")
def _const(y, h, k, d):
    return d, d, d


@njit(cache=True)
def _osc_block(y, t0, dt, n, substeps, p, s0, s1, Y):
    k = (p[0], p[1])
    z = (y[0], y[1], y[2])
    h = dt / substeps
    T = dt * n
    for i in range(n):
        for j in range(substeps):
            t = t0 + (i * substeps + j) * h
            z = rk4_step(_osc_f, z, h, ramp_speed(t, t0, T, s0, s1),
                         ramp_speed(t + 0.5 * h, t0, T, s0, s1), ramp_speed(t + h, t0, T, s0, s1),
                         k)
        te = t0 + (i + 1) * dt
        Y[i, 0] = z[0]
        Y[i, 1] = z[2]
        Y[i, 2] = ramp_speed(te, t0, T, s0, s1)
    y[0], y[1], y[2] = z


@njit(cache=True)
def _osc_benettin(y, h, n, every, p, s, v0):
    lam, ok, z = benettin(_osc_f, _osc_jv, _const, (y[0], y[1], y[2]), (v0[0], v0[1], v0[2]), h,
                          n, every, (p[0], p[1]), s)
    y[0], y[1], y[2] = z
    return lam, ok


@njit(cache=True)
def _tuple_ops(a, b, x, d):
    return axpy(a, x, b), quotient(a, d), sum_of_squares(a)


def test_tuple_arithmetic_is_elementwise():
    a, b = (1.0, -2.0, 3.5), (0.5, 4.0, -1.0)
    s, q, n2 = _tuple_ops(a, b, 0.25, 3.0)
    assert s == (1.0 + 0.25 * 0.5, -2.0 + 0.25 * 4.0, 3.5 + 0.25 * -1.0)
    assert q == (1.0 / 3.0, -2.0 / 3.0, 3.5 / 3.0)
    assert n2 == float(np.sum(np.array(a) ** 2))


def test_rk4_block_matches_closed_form_and_ramp_phase():
    w, zeta = 2 * np.pi * 5.0, 0.02
    p = np.array([w, zeta])
    n, dt = 2000, 1e-3
    t = dt * np.arange(1, n + 1)
    wd = w * np.sqrt(1 - zeta**2)
    x = np.exp(-zeta * w * t) * (np.cos(wd * t))
    T = n * dt
    phi = 10.0 * t + 0.5 * (20.0 / T) * t**2
    for block in ("oracle", "building block"):
        y = np.array([1.0, -zeta * w, 0.0])  # x = e^{-ζωt} cos(ω_d t)
        Y = np.empty((n, 3))
        if block == "oracle":
            good = rk4_block(_osc_rhs, _osc_out, y, 0.0, dt, n, 4, p, 10.0, 30.0, Y, np.inf)
            assert good == n
        else:
            _osc_block(y, 0.0, dt, n, 4, p, 10.0, 30.0, Y)
        assert np.max(np.abs(Y[:, 0] - x)) < 1e-6
        # speed ramps linearly 10 -> 30 over 2 s: the angle is its exact integral
        assert np.max(np.abs(Y[:, 1] - phi)) < 1e-9
        assert np.allclose(Y[:, 2], 10.0 + 20.0 * t / T)


def test_rk4_step_gives_the_array_integrator_bit_for_bit():
    p = np.array([3.0, 0.1])
    ya, yb = np.array([1.0, 0.2, 0.0]), np.array([1.0, 0.2, 0.0])
    Ya, Yb = np.empty((300, 3)), np.empty((300, 3))
    rk4_block(_osc_rhs, _osc_out, ya, 0.0, 0.01, 300, 3, p, 1.0, 2.0, Ya, np.inf)
    _osc_block(yb, 0.0, 0.01, 300, 3, p, 1.0, 2.0, Yb)
    assert np.array_equal(Ya, Yb) and np.array_equal(ya, yb)


def test_rk4_block_reports_divergence():
    p = np.array([1.0, -1.0])  # negative damping: grows without bound
    y = np.array([1.0, 0.0, 0.0])
    Y = np.empty((1000, 3))
    good = rk4_block(_osc_rhs, _osc_out, y, 0.0, 0.1, 1000, 2, p, 0.0, 0.0, Y, 1e3)
    assert 0 < good < 1000


def test_rk4_step_halving_is_fourth_order():
    p = np.array([3.0, 0.1])
    errs = []
    for sub in (2, 4):
        y = np.array([1.0, 0.0, 0.0])
        Y = np.empty((100, 3))
        rk4_block(_osc_rhs, _osc_out, y, 0.0, 0.05, 100, sub, p, 0.0, 0.0, Y, np.inf)
        yr = np.array([1.0, 0.0, 0.0])
        Yr = np.empty((100, 3))
        rk4_block(_osc_rhs, _osc_out, yr, 0.0, 0.05, 100, 64, p, 0.0, 0.0, Yr, np.inf)
        errs.append(np.max(np.abs(Y[:, 0] - Yr[:, 0])))
    assert 12.0 < errs[0] / errs[1] < 20.0  # 2^4 = 16


def test_benettin_equals_damping_rate_of_linear_oscillator():
    w, zeta = 2.0, 0.1
    p = np.array([w, zeta])
    v0 = np.array([1.0, 1.0, 0.0])
    y = np.array([1.0, 0.0, 0.0])
    lam, ok = benettin_array(_osc_rhs, _osc_jac, y, 0.0, 0.01, 200_000, 10, p, 0.0, v0)
    assert ok
    assert abs(lam - (-zeta * w)) < 2e-3
    yb = np.array([1.0, 0.0, 0.0])
    lam_b, ok_b = _osc_benettin(yb, 0.01, 200_000, 10, p, 0.0, v0)
    assert ok_b and abs(lam_b - (-zeta * w)) < 2e-3
    assert abs(lam_b - lam) < 1e-12 and np.allclose(yb, y, rtol=0, atol=1e-12)

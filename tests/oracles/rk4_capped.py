"""Array-form RK4 block integrator with a state-dependent step cap and first-class functions.

The generic integrator the gear-coupling kernel was first built on (oracle): the same
function-argument style as ``oracles.rk4`` (``rhs(t, y, s, p, dydt)``, ``out(t, y, s, p, row)``)
plus a model-supplied ``hcap(t, y, s, p, dydt) -> float``, the largest RK4 step that is stable
at state ``y`` (``dydt`` is f(t, y), already computed). The production kernels use
``rotor_twin.integrate.rk4_capped.capped_step`` and ``rotor_twin.integrate.rk4.rk4_step_from``.
The functions are passed as first-class numba functions, so this is compiled in every process.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from rotor_twin.integrate.ramp import ramp_speed

__all__ = ["rk4_block_capped"]


@njit(cache=False)  # takes functions: not cacheable across processes
def rk4_block_capped(rhs, out, hcap, y, t0, dt, n_samples, h_max, p, s0, s1, Y,
                     bound):  # pragma: no cover
    """Integrate ``n_samples`` outputs of spacing ``dt`` with RK4 steps ``min(h_max, hcap)``.

    Every output interval is covered exactly: steps are ``h = min(h_max, hcap(t, y, ...),
    remaining)``, so samples land on ``t0 + (i+1) dt``; the speed ramps linearly from ``s0`` to
    ``s1`` over the block as in ``rk4_block``. How to choose the knobs: ``h_max`` is the accuracy
    step (check it by halving); ``hcap`` should return about ``2/|λ_max|`` of the local Jacobian
    (RK4's real stability limit is 2.785) and must stay > 0. Returns ``(good, steps)``: the
    number of good samples (less than ``n_samples`` if the state left ``|y_k| <= bound`` or
    became non-finite) and the number of RK4 steps taken.
    """
    m = y.shape[0]
    T = dt * n_samples
    k1 = np.empty(m)
    k2 = np.empty(m)
    k3 = np.empty(m)
    k4 = np.empty(m)
    tmp = np.empty(m)
    steps = 0
    for i in range(n_samples):
        t = t0 + i * dt
        te = t0 + (i + 1) * dt
        while True:
            rem = te - t
            if rem <= 1e-12 * dt:
                break
            sa = ramp_speed(t, t0, T, s0, s1)
            rhs(t, y, sa, p, k1)
            h = hcap(t, y, sa, p, k1)
            if h > h_max:
                h = h_max
            if not h > 0.0:
                return i, steps
            if h >= rem * (1.0 - 1e-9):
                h = rem
            sm = ramp_speed(t + 0.5 * h, t0, T, s0, s1)
            se = ramp_speed(t + h, t0, T, s0, s1)
            for q in range(m):
                tmp[q] = y[q] + 0.5 * h * k1[q]
            rhs(t + 0.5 * h, tmp, sm, p, k2)
            for q in range(m):
                tmp[q] = y[q] + 0.5 * h * k2[q]
            rhs(t + 0.5 * h, tmp, sm, p, k3)
            for q in range(m):
                tmp[q] = y[q] + h * k3[q]
            rhs(t + h, tmp, se, p, k4)
            for q in range(m):
                y[q] += h / 6.0 * (k1[q] + 2.0 * k2[q] + 2.0 * k3[q] + k4[q])
            t = t + h if h < rem else te
            steps += 1
        for q in range(m):
            if not np.isfinite(y[q]) or abs(y[q]) > bound:
                return i, steps
        out(te, y, ramp_speed(te, t0, T, s0, s1), p, Y[i])
    return n_samples, steps

"""Array-form RK4 block integrator and Benettin integrator with first-class functions (oracles).

The integrators the model kernels were checked against before each model got its own compiled
kernel built on :mod:`rotor_twin.integrate.rk4`; tests keep them as independent references.
Models supply numba-compiled functions with these signatures (all arrays float64):

* ``rhs(t, y, s, p, dydt)``: write dy/dt into ``dydt``; ``s`` is the driven speed at ``t``,
  ``p`` the model's packed parameter vector.
* ``out(t, y, s, p, row)``: write one output row (SI units) for state ``y``.
* ``jac(t, y, s, p, J)``: write the Jacobian ∂f/∂y into the (m, m) array ``J`` (tangent dynamics).

The driven speed varies linearly over a block from ``s0`` to ``s1``. The functions are passed
as first-class numba functions, so these integrators are compiled in every process (not cached).
"""
from __future__ import annotations

import numpy as np
from numba import njit

from rotor_twin.integrate.ramp import ramp_speed


@njit(cache=False)  # takes functions: not cacheable across processes
def rk4_block(rhs, out, y, t0, dt, n_samples, substeps, p, s0, s1, Y, bound):  # pragma: no cover
    """Integrate ``n_samples`` output samples of spacing ``dt`` with ``substeps`` RK4 steps each.

    ``y`` is updated in place; rows of ``Y`` receive the outputs at ``t0 + (i+1) dt``. Returns
    the number of good samples: less than ``n_samples`` if the state became non-finite or left
    ``|y_k| <= bound``.
    """
    m = y.shape[0]
    h = dt / substeps
    T = dt * n_samples
    k1 = np.empty(m)
    k2 = np.empty(m)
    k3 = np.empty(m)
    k4 = np.empty(m)
    tmp = np.empty(m)
    for i in range(n_samples):
        for j in range(substeps):
            t = t0 + (i * substeps + j) * h
            sa = ramp_speed(t, t0, T, s0, s1)
            sm = ramp_speed(t + 0.5 * h, t0, T, s0, s1)
            se = ramp_speed(t + h, t0, T, s0, s1)
            rhs(t, y, sa, p, k1)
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
        for q in range(m):
            if not np.isfinite(y[q]) or abs(y[q]) > bound:
                return i
        te = t0 + (i + 1) * dt
        out(te, y, ramp_speed(te, t0, T, s0, s1), p, Y[i])
    return n_samples


@njit(cache=False)  # takes functions: not cacheable across processes
def _tangent_rhs(rhs, jac, t, y, v, s, p, dy, dv, J):  # pragma: no cover
    rhs(t, y, s, p, dy)
    jac(t, y, s, p, J)
    m = y.shape[0]
    for a in range(m):
        acc = 0.0
        for b in range(m):
            acc += J[a, b] * v[b]
        dv[a] = acc


@njit(cache=False)  # takes functions: not cacheable across processes
def benettin(rhs, jac, y, t0, h, n_steps, renorm_every, p, s, v0):  # pragma: no cover
    """Largest Lyapunov exponent by Benettin's method (RK4 on state + one tangent vector).

    Integrates ``y' = f(t, y)`` and ``v' = J(t, y) v`` with step ``h`` for ``n_steps`` steps at
    constant speed ``s``, renormalising ``v`` every ``renorm_every`` steps and accumulating
    ``log |v|``. Returns ``(lambda, finite)`` with lambda in 1/(time unit of the rhs). ``y`` is
    advanced in place.
    """
    m = y.shape[0]
    v = v0.copy()
    nv = np.sqrt(np.sum(v * v))
    for q in range(m):
        v[q] /= nv
    ky = np.empty((4, m))
    kv = np.empty((4, m))
    ty = np.empty(m)
    tv = np.empty(m)
    J = np.empty((m, m))
    acc = 0.0
    for i in range(n_steps):
        t = t0 + i * h
        _tangent_rhs(rhs, jac, t, y, v, s, p, ky[0], kv[0], J)
        for q in range(m):
            ty[q] = y[q] + 0.5 * h * ky[0, q]
            tv[q] = v[q] + 0.5 * h * kv[0, q]
        _tangent_rhs(rhs, jac, t + 0.5 * h, ty, tv, s, p, ky[1], kv[1], J)
        for q in range(m):
            ty[q] = y[q] + 0.5 * h * ky[1, q]
            tv[q] = v[q] + 0.5 * h * kv[1, q]
        _tangent_rhs(rhs, jac, t + 0.5 * h, ty, tv, s, p, ky[2], kv[2], J)
        for q in range(m):
            ty[q] = y[q] + h * ky[2, q]
            tv[q] = v[q] + h * kv[2, q]
        _tangent_rhs(rhs, jac, t + h, ty, tv, s, p, ky[3], kv[3], J)
        for q in range(m):
            y[q] += h / 6.0 * (ky[0, q] + 2.0 * ky[1, q] + 2.0 * ky[2, q] + ky[3, q])
            v[q] += h / 6.0 * (kv[0, q] + 2.0 * kv[1, q] + 2.0 * kv[2, q] + kv[3, q])
        if (i + 1) % renorm_every == 0:
            nv = np.sqrt(np.sum(v * v))
            if not np.isfinite(nv) or nv == 0.0:
                return 0.0, False
            acc += np.log(nv)
            for q in range(m):
                v[q] /= nv
    nv = np.sqrt(np.sum(v * v))
    acc += np.log(nv)
    return acc / (n_steps * h), True

"""Test oracle: the generic event-aware RK4 on arrays (the reference of the scalar kernels).

The array form of the scheme described in :mod:`rotor_twin.integrate.switched_rk4`: the model
supplies numba functions ``rhs(t, y, s, p, r, dydt)``, ``guards(t, y, s, p, r, g, dest)`` and
``out(t, y, s, p, r, row)`` as first-class arguments; the state and the Runge-Kutta stages live in
small work arrays and the speed inside a block is
:func:`~rotor_twin.integrate.ramp.ramp_speed`. The spiral bevel model's scalar-state kernels
(:mod:`rotor_twin.models.spiral_bevel.kernel`) are the same method with the same operations
(except the rounding of the stage speeds on a speed ramp);
``tests/models/spiral_bevel/test_spiral_bevel_kernel.py`` compares them with these. Not
cacheable (they take functions), so they compile once per test process.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from rotor_twin.integrate.ramp import ramp_speed


@njit(cache=False, inline="always")  # takes functions: not cacheable
def _rk4(rhs, t, y, h, t0, T, s0, s1, p, r, ynew, k1, k2, k3, k4, tmp):  # pragma: no cover
    """One RK4 step of the frozen field of region ``r``; ``k1`` keeps f(t, y).

    The speed is the block's ramp ``ramp_speed(t, t0, T, s0, s1)``.
    """
    m = y.shape[0]
    sa = ramp_speed(t, t0, T, s0, s1)
    sm = ramp_speed(t + 0.5 * h, t0, T, s0, s1)
    se = ramp_speed(t + h, t0, T, s0, s1)
    rhs(t, y, sa, p, r, k1)
    for q in range(m):
        tmp[q] = y[q] + 0.5 * h * k1[q]
    rhs(t + 0.5 * h, tmp, sm, p, r, k2)
    for q in range(m):
        tmp[q] = y[q] + 0.5 * h * k2[q]
    rhs(t + 0.5 * h, tmp, sm, p, r, k3)
    for q in range(m):
        tmp[q] = y[q] + h * k3[q]
    rhs(t + h, tmp, se, p, r, k4)
    for q in range(m):
        ynew[q] = y[q] + h / 6.0 * (k1[q] + 2.0 * k2[q] + 2.0 * k3[q] + k4[q])


@njit(cache=True, inline="always")
def _hermite(y0, f0, y1, f1, h, th, yi):  # pragma: no cover
    h00 = (1.0 + 2.0 * th) * (1.0 - th) ** 2
    h10 = th * (1.0 - th) ** 2
    h01 = th * th * (3.0 - 2.0 * th)
    h11 = th * th * (th - 1.0)
    for q in range(y0.shape[0]):
        yi[q] = h00 * y0[q] + h10 * h * f0[q] + h01 * y1[q] + h11 * h * f1[q]


@njit(cache=False)  # takes functions: not cacheable across processes
def _step_with_events(rhs, guards, t, y, h, t0, T, s0, s1, p, r, max_events, k1, k2, k3, k4, tmp,
                  y1, f1, yi, g0, g1, gi, dest, dtmp):  # pragma: no cover
    """The step of :func:`switched_step` once a guard has changed sign (kept out of line).

    Algorithm: (1) RK4 step of the frozen field of ``r``; (2) if every guard of ``r`` is still
    positive at the step end, accept; (3) otherwise find, for each violated guard, the first
    root of the guard along the cubic Hermite interpolant of the step (Illinois false position,
    relative tolerance 1e-12), redo an RK4 step of the frozen field up to the earliest root,
    switch to its destination region and integrate the remainder of the step the same way.
    At most ``max_events`` switches are located per step; beyond that the step is accepted as is
    (a guard against chattering; the next step re-checks from a consistent start).
    """
    m = y.shape[0]
    ng = g0.shape[0]
    tc = t
    rem = h
    nev = 0
    while True:
        _rk4(rhs, tc, y, rem, t0, T, s0, s1, p, r, y1, k1, k2, k3, k4, tmp)
        te = tc + rem
        guards(te, y1, ramp_speed(te, t0, T, s0, s1), p, r, g1, dest)
        crossed = False
        for k in range(ng):
            if g1[k] < 0.0:
                crossed = True
        if not crossed or nev >= max_events:
            for q in range(m):
                y[q] = y1[q]
            return r, nev
        guards(tc, y, ramp_speed(tc, t0, T, s0, s1), p, r, g0, dest)
        rhs(te, y1, ramp_speed(te, t0, T, s0, s1), p, r, f1)
        best = 2.0
        kbest = -1
        for k in range(ng):
            if g1[k] >= 0.0:
                continue
            if g0[k] <= 0.0:
                th = 0.0
            else:
                # Illinois false position on G(th) = guard_k(hermite(th)), G(0) > 0 > G(1)
                a, b = 0.0, 1.0
                ga, gb = g0[k], g1[k]
                side = 0
                th = 1.0
                for _ in range(60):
                    th = (a * gb - b * ga) / (gb - ga)
                    _hermite(y, k1, y1, f1, rem, th, yi)
                    tt = tc + th * rem
                    guards(tt, yi, ramp_speed(tt, t0, T, s0, s1), p, r, gi, dtmp)
                    gt = gi[k]
                    if gt > 0.0:
                        a, ga = th, gt
                        if side == 1:
                            gb *= 0.5
                        side = 1
                    else:
                        b, gb = th, gt
                        if side == -1:
                            ga *= 0.5
                        side = -1
                    if b - a < 1e-12 or gt == 0.0:
                        break
                th = b  # the guard is violated (<= 0) at b: switch just past the root
            if th < best:
                best = th
                kbest = k
        newr = dest[kbest]
        hh = best * rem
        if hh > 0.0:
            _rk4(rhs, tc, y, hh, t0, T, s0, s1, p, r, y1, k1, k2, k3, k4, tmp)
            for q in range(m):
                y[q] = y1[q]
        tc += hh
        rem -= hh
        r = newr
        nev += 1
        if rem <= 1e-13 * h:
            return r, nev


@njit(cache=False, inline="always")  # takes functions: not cacheable
def switched_step(rhs, guards, t, y, h, t0, T, s0, s1, p, r, max_events, k1, k2, k3, k4, tmp,
                  y1, f1, yi, g0, g1, gi, dest, dtmp):  # pragma: no cover
    """Advance ``y`` in place by ``h`` from ``t`` starting in region ``r``; returns ``(r, events)``.

    The speed is ``ramp_speed(t, t0, T, s0, s1)``; ``k1 ... yi`` are work vectors of the state's
    length, ``g0, g1, gi`` (float) and ``dest, dtmp`` (int) have the number of guards. The common
    case (no guard changed sign) is inlined; a step with an event is redone by
    :func:`_step_with_events` (out of line, so that the hot path stays small).
    """
    m = y.shape[0]
    _rk4(rhs, t, y, h, t0, T, s0, s1, p, r, y1, k1, k2, k3, k4, tmp)
    te = t + h
    guards(te, y1, ramp_speed(te, t0, T, s0, s1), p, r, g1, dest)
    crossed = False
    for k in range(g1.shape[0]):
        if g1[k] < 0.0:
            crossed = True
    if not crossed:
        for q in range(m):
            y[q] = y1[q]
        return r, 0
    return _step_with_events(rhs, guards, t, y, h, t0, T, s0, s1, p, r, max_events, k1, k2, k3,
                             k4, tmp, y1, f1, yi, g0, g1, gi, dest, dtmp)


@njit(cache=False)  # takes functions: not cacheable across processes
def switched_block(rhs, guards, out, y, r, t0, dt, n_samples, substeps, p, s0, s1, Y, bound,
                   nbound, max_events, ng):  # pragma: no cover
    """Integrate ``n_samples`` output samples of spacing ``dt`` with ``substeps`` steps each.

    ``y`` is updated in place, ``r`` is the region at ``t0``; rows of ``Y`` receive the outputs
    at ``t0 + (i+1) dt``. ``ng`` is the number of guards per region. Returns
    ``(n_good, r_end, n_events)``: ``n_good < n_samples`` if the state became non-finite or one
    of its first ``nbound`` entries left ``|y_k| <= bound`` (unbounded entries such as shaft
    angles go last); the caller raises a divergence error.
    """
    m = y.shape[0]
    h = dt / substeps
    T = dt * n_samples
    k1, k2, k3, k4 = np.empty(m), np.empty(m), np.empty(m), np.empty(m)
    tmp, y1, f1, yi = np.empty(m), np.empty(m), np.empty(m), np.empty(m)
    g0 = np.empty(ng)
    g1 = np.empty(ng)
    gi = np.empty(ng)
    dest = np.empty(ng, dtype=np.int64)
    dtmp = np.empty(ng, dtype=np.int64)
    nev = 0
    for i in range(n_samples):
        for j in range(substeps):
            t = t0 + (i * substeps + j) * h
            r, ne = switched_step(rhs, guards, t, y, h, t0, T, s0, s1, p, r, max_events, k1, k2,
                                  k3, k4, tmp, y1, f1, yi, g0, g1, gi, dest, dtmp)
            nev += ne
        for q in range(m):
            if not np.isfinite(y[q]) or (q < nbound and abs(y[q]) > bound):
                return i, r, nev
        te = t0 + (i + 1) * dt
        out(te, y, ramp_speed(te, t0, T, s0, s1), p, r, Y[i])
    return n_samples, r, nev


@njit(cache=False)  # takes functions: not cacheable across processes
def switched_benettin(rhs_aug, guards, z, r, t0, h, n_steps, renorm_every, m, p, s,
                      max_events, ng):  # pragma: no cover
    """Largest Lyapunov exponent (Benettin) of a switched system with a continuous vector field.

    ``z`` holds the state (``z[:m]``) followed by one tangent vector (``z[m:2m]``);
    ``rhs_aug(t, z, s, p, r, dz)`` writes the frozen field of region ``r`` and its Jacobian times
    the tangent vector. Because the field is continuous across the switching surfaces, the
    saltation matrix is the identity and the tangent vector needs no jump at an event. The
    tangent vector is renormalised every ``renorm_every`` steps (choose about one forcing period)
    and ``log |v|`` accumulated. Returns ``(lambda, finite, r_end)``, lambda in 1/(time unit).
    """
    n = z.shape[0]
    k1, k2, k3, k4 = np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    tmp, y1, f1, yi = np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    g0 = np.empty(ng)
    g1 = np.empty(ng)
    gi = np.empty(ng)
    dest = np.empty(ng, dtype=np.int64)
    dtmp = np.empty(ng, dtype=np.int64)
    nv = 0.0
    for q in range(m, 2 * m):
        nv += z[q] * z[q]
    nv = np.sqrt(nv)
    for q in range(m, 2 * m):
        z[q] /= nv
    acc = 0.0
    for i in range(n_steps):
        t = t0 + i * h
        r, _ = switched_step(rhs_aug, guards, t, z, h, t0, 1.0, s, s, p, r, max_events, k1, k2, k3,
                             k4, tmp, y1, f1, yi, g0, g1, gi, dest, dtmp)
        if (i + 1) % renorm_every == 0 or i == n_steps - 1:
            nv = 0.0
            for q in range(m, 2 * m):
                nv += z[q] * z[q]
            nv = np.sqrt(nv)
            if not np.isfinite(nv) or nv == 0.0:
                return 0.0, False, r
            acc += np.log(nv)
            for q in range(m, 2 * m):
                z[q] /= nv
    return acc / (n_steps * h), True, r

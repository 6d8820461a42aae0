"""The generic array form of the edge-locating RKB5 integrator (the oracle of the model kernels).

The integrator that ``rotor_twin.integrate.events`` grew from, kept as a test oracle: state,
stages and regions in small arrays, the right-hand side ``rhs(t, y, s, p, mode, dydt)`` and the
outputs ``out(t, y, s, p, row)`` as first-class functions (compiled per process, not cached).
A model kernel built from the tuple blocks of ``rotor_twin.integrate.events`` must give its
numbers: the same operations in the same order. With ``locate=False`` the regions are re-read
at each step start (a plain fixed-step scheme, for the order-of-accuracy comparison).
"""
from __future__ import annotations

import numpy as np
from numba import njit

from rotor_twin.integrate.events import MAX_EVENTS_PER_STEP as _MAX_EVENTS_PER_STEP
from rotor_twin.integrate.events import first_exit
from rotor_twin.integrate.ramp import ramp_speed

_C2, _C3, _C4, _C5 = 0.25, 0.25, 0.5, 0.75


@njit
def set_regions(y, pos, lo, hi, mode):
    """Regions of the switching variables from the positions (+1 above hi, -1 below lo, 0 in)."""
    for j in range(pos.shape[0]):
        x = y[pos[j]]
        if x > hi[j]:
            mode[j] = 1
        elif x < lo[j]:
            mode[j] = -1
        else:
            mode[j] = 0


@njit
def rkb5_step(rhs, t, y, h, tr, ramp, p, mode, K, tmp, yout):
    """One RKB5 step of the frozen piece ``mode``: ``yout`` = y(t + h); the speed at the ramp
    time ``tr`` of the step start and after is ``ramp_speed(tr + ..., *ramp)``."""
    m = y.shape[0]
    r0, rT, s0, s1 = ramp
    k1, k2, k3, k4, k5, k6 = K[0], K[1], K[2], K[3], K[4], K[5]
    rhs(t, y, ramp_speed(tr, r0, rT, s0, s1), p, mode, k1)
    for q in range(m):
        tmp[q] = y[q] + h * 0.25 * k1[q]
    rhs(t + _C2 * h, tmp, ramp_speed(tr + _C2 * h, r0, rT, s0, s1), p,
        mode, k2)
    for q in range(m):
        tmp[q] = y[q] + h * 0.125 * (k1[q] + k2[q])
    rhs(t + _C3 * h, tmp, ramp_speed(tr + _C3 * h, r0, rT, s0, s1), p,
        mode, k3)
    for q in range(m):
        tmp[q] = y[q] + h * (k3[q] - 0.5 * k2[q])
    rhs(t + _C4 * h, tmp, ramp_speed(tr + _C4 * h, r0, rT, s0, s1), p,
        mode, k4)
    for q in range(m):
        tmp[q] = y[q] + h * (3.0 * k1[q] + 9.0 * k4[q]) / 16.0
    rhs(t + _C5 * h, tmp, ramp_speed(tr + _C5 * h, r0, rT, s0, s1), p,
        mode, k5)
    for q in range(m):
        tmp[q] = y[q] + h * (-3.0 * k1[q] + 2.0 * k2[q] + 12.0 * (k3[q] - k4[q])
                             + 8.0 * k5[q]) / 7.0
    rhs(t + h, tmp, ramp_speed(tr + h, r0, rT, s0, s1), p, mode, k6)
    for q in range(m):
        yout[q] = y[q] + h * (7.0 * (k1[q] + k6[q]) + 32.0 * (k3[q] + k5[q])
                              + 12.0 * k4[q]) / 90.0


@njit
def _may_exit(y, yn, h, pos, vel, lo, hi, mode):
    """Cheap test: can any switching position have left its region during the trial step?

    The cubic Hermite interpolant lies within [min(x0, x1) - r, max(x0, x1) + r] with
    r = 4/27 (|d0| + |d1|), so a step whose bounds stay inside the region has no exit.
    """
    for j in range(pos.shape[0]):
        x0 = y[pos[j]]
        x1 = yn[pos[j]]
        r = 0.15 * h * (abs(y[vel[j]]) + abs(yn[vel[j]]))
        mj = mode[j]
        if mj == 0:
            if max(x0, x1) + r > hi[j] or min(x0, x1) - r < lo[j]:
                return True
        elif mj > 0:
            if min(x0, x1) - r <= hi[j]:
                return True
        elif max(x0, x1) + r >= lo[j]:
            return True
    return False


@njit
def _earliest_exit(y, yn, h, pos, vel, lo, hi, mode):
    """(θ, j, level, sgn) of the earliest region exit over the trial step, θ = -1 if none."""
    best = 2.0
    bj = -1
    blev = 0.0
    bsgn = 0.0
    for j in range(pos.shape[0]):
        x0 = y[pos[j]]
        x1 = yn[pos[j]]
        d0 = h * y[vel[j]]
        d1 = h * yn[vel[j]]
        m = mode[j]
        if m == 0:
            th = first_exit(x0, d0, x1, d1, hi[j], 1.0)
            if 0.0 <= th < best:
                best, bj, blev, bsgn = th, j, hi[j], 1.0
            th = first_exit(x0, d0, x1, d1, lo[j], -1.0)
            if 0.0 <= th < best:
                best, bj, blev, bsgn = th, j, lo[j], -1.0
        elif m > 0:
            th = first_exit(x0, d0, x1, d1, hi[j], -1.0)
            if 0.0 <= th < best:
                best, bj, blev, bsgn = th, j, hi[j], -1.0
        else:
            th = first_exit(x0, d0, x1, d1, lo[j], 1.0)
            if 0.0 <= th < best:
                best, bj, blev, bsgn = th, j, lo[j], 1.0
    if bj < 0:
        return -1.0, -1, 0.0, 0.0
    return best, bj, blev, bsgn


@njit
def _switch(mode, j, sgn):
    if mode[j] == 0:
        mode[j] = 1 if sgn > 0.0 else -1
    else:
        mode[j] = 0


@njit
def _newton_edge(rhs, tc, y, rem, trc, ramp, p, mode, K, tmp, yn, th, j, lev, pos,
                 vel):
    """Refine the edge time θ (fraction of ``rem``) by Newton on the frozen-piece step."""
    tol = 1e-13 * (1.0 + abs(lev))
    for _ in range(5):
        rkb5_step(rhs, tc, y, th * rem, trc, ramp, p, mode, K, tmp, yn)
        g = yn[pos[j]] - lev
        if abs(g) <= tol:
            break
        dg = rem * yn[vel[j]]
        if dg == 0.0:
            break
        thn = th - g / dg
        if thn <= 0.0 or thn > 1.0:
            break
        th = thn
    return th


@njit
def _advance_state(rhs, t, y, h, tr, ramp, p, pos, vel, lo, hi, mode, K, tmp,
                   yn):
    """Advance the state by ``h`` locating every edge crossing; returns the number handled."""
    m = y.shape[0]
    rem = h
    tc = t
    trc = tr
    events = 0
    while rem > 0.0:
        rkb5_step(rhs, tc, y, rem, trc, ramp, p, mode, K, tmp, yn)
        th, j, lev, sgn = _earliest_exit(y, yn, rem, pos, vel, lo, hi, mode)
        if th < 0.0 or events >= _MAX_EVENTS_PER_STEP:
            for q in range(m):
                y[q] = yn[q]
            if events >= _MAX_EVENTS_PER_STEP:
                set_regions(y, pos, lo, hi, mode)
            break
        events += 1
        if th * rem <= 1e-13 * h:
            _switch(mode, j, sgn)  # already on the edge and leaving: switch, no motion
            continue
        th = _newton_edge(rhs, tc, y, rem, trc, ramp, p, mode, K, tmp, yn, th, j, lev, pos, vel)
        for q in range(m):
            y[q] = yn[q]
        _switch(mode, j, sgn)
        dt_done = th * rem
        tc += dt_done
        trc += dt_done
        rem -= dt_done
        if rem <= 1e-13 * h:
            break
    return events


@njit
def rkb5_event_block(rhs, out, y, pos, vel, lo, hi, t0, dt, n_samples, substeps, p, s0, s1, Y,
                     bound, locate):
    """Integrate ``n_samples`` output samples of spacing ``dt`` with ``substeps`` RKB5 steps each.

    The speed ramps linearly from ``s0`` at ``t0`` to ``s1`` at ``t0 + n_samples dt``
    (``rotor_twin.integrate.ramp.ramp_speed`` on the block's own clock). ``y`` is
    updated in place; row ``i`` of ``Y`` gets the outputs at ``t0 + (i+1) dt``. With ``locate``
    every clearance-edge crossing is located (module docstring); without it the regions are
    re-read at each step start (a plain fixed-step scheme, kept for comparison). Returns
    ``(good, events)``: the number of good samples (less than ``n_samples`` if the state left
    ``|y| <= bound`` or became non-finite) and the number of located edge crossings.
    """
    m = y.shape[0]
    h = dt / substeps
    T = dt * n_samples if s1 != s0 else 0.0
    ramp = (0.0, T, s0, s1)
    K = np.empty((6, m))
    tmp = np.empty(m)
    yn = np.empty(m)
    mode = np.empty(pos.shape[0], dtype=np.int64)
    set_regions(y, pos, lo, hi, mode)
    events = 0
    for i in range(n_samples):
        for k in range(substeps):
            tau = (i * substeps + k) * h
            if not locate:
                set_regions(y, pos, lo, hi, mode)  # plain fixed step: regions at the step start
            rkb5_step(rhs, t0 + tau, y, h, tau, ramp, p, mode, K, tmp, yn)
            if locate and _may_exit(y, yn, h, pos, vel, lo, hi, mode):
                events += _advance_state(rhs, t0 + tau, y, h, tau, ramp, p, pos, vel, lo, hi,
                                         mode, K, tmp, yn)
            else:
                for q in range(m):
                    y[q] = yn[q]
        for q in range(m):
            if not np.isfinite(y[q]) or abs(y[q]) > bound:
                return i, events
        te = t0 + (i + 1) * dt
        out(te, y, ramp_speed((i + 1) * dt, 0.0, T, s0, s1), p, Y[i])
    return n_samples, events

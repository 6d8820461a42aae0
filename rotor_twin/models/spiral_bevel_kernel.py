"""Specialised event-aware RK4 block kernels of the spiral bevel model (paper 003), scalar state.

The same algorithm as :func:`rotor_twin.integrate.switched_rk4.switched_block` (RK4 of the frozen
field of the current contact region, guards checked at the step end, a crossing located by
Illinois false position on the cubic Hermite interpolant of the step, the step redone up to the
crossing and continued in the destination region), with the same floating-point operations in
the same order, so that it reproduces the generic kernel to round-off (bit for bit in practice;
``tests/test_spiral_bevel_kernel.py``). What differs is the machine code:

* the state and the Runge–Kutta stages are tuples of floats (registers) instead of small work
  arrays, and the right-hand side is an ``inline="always"`` function taking and returning tuples:
  the generic kernel spends most of its time in the memory round trips through its stage arrays
  and in calls through numba first-class function values;
* the right-hand side is called directly, so every function here is ``cache=True`` (no
  per-process compilation of the block integrator);
* the guards evaluate only the mesh tables their region needs (the drive-flank GTE in drive
  contact, the coast-flank GTE in back contact, both when separated), and the edge search
  interpolates only the three state entries the guards read (``lam = y_p - y_g`` and the phase);
* a step with an event reuses the step already taken instead of redoing it.

The mesh force is the model's own :func:`rotor_twin.models.spiral_bevel._mesh` (Hermite cells of
the Fourier tables) and the outputs its ``chain_out`` / ``sdof_out``. Benettin (tangent dynamics)
still runs on the generic kernel.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from rotor_twin.models.spiral_bevel import (
    P_CTG,
    P_CTM,
    P_CTP,
    P_GTE,
    P_KTG,
    P_KTM,
    P_KTP,
    P_MUG,
    P_MUP,
    P_TEQ,
    P_TM,
    T_DEF,
    T_DER,
    T_EF,
    T_ER,
    _cell,
    _herm,
    _mesh,
    chain_out,
    sdof_out,
)

# ----------------------------------------------------------------------------- shared pieces


@njit(cache=True, inline="always")
def _guards(p, r, lam, psi):  # pragma: no cover
    """Guards of region ``r`` at deflection ``lam`` and phase ``psi``: ``(g0, g1, dest0, dest1)``.

    The values of ``spiral_bevel._guards_lam`` with ``spiral_bevel._gte``, evaluating only the
    GTE table(s) that region ``r`` uses (unused guard: ``+1``).
    """
    gte = p[P_GTE] > 0.0
    if r == 1:
        eF = 0.0
        if gte:
            i, j, f = _cell(psi)
            eF = _herm(p, T_EF, T_DEF, i, j, f)
        return lam - eF - 1.0, 1.0, 0, 1
    if r == 0:
        eF = 0.0
        eR = 0.0
        if gte:
            i, j, f = _cell(psi)
            eF = _herm(p, T_EF, T_DEF, i, j, f)
            eR = _herm(p, T_ER, T_DER, i, j, f)
        return 1.0 - (lam - eF), lam - eR + 1.0, 1, -1
    eR = 0.0
    if gte:
        i, j, f = _cell(psi)
        eR = _herm(p, T_ER, T_DER, i, j, f)
    return -1.0 - (lam - eR), 1.0, 0, -1


@njit(cache=True, inline="always")
def _guard_k(p, r, k, lam, psi):  # pragma: no cover
    """Guard ``k`` of region ``r`` alone (for the edge search)."""
    g0, g1, _, _ = _guards(p, r, lam, psi)
    if k == 0:
        return g0
    return g1


@njit(cache=True, inline="always")
def _h3(th, h, a0, fa0, b0, fb0):  # pragma: no cover
    """One entry of ``switched_rk4._hermite`` (cubic Hermite on the step, same operation order)."""
    h00 = (1.0 + 2.0 * th) * (1.0 - th) ** 2
    h10 = th * (1.0 - th) ** 2
    h01 = th * th * (3.0 - 2.0 * th)
    h11 = th * th * (th - 1.0)
    return h00 * a0 + h10 * h * fa0 + h01 * b0 + h11 * h * fb0


@njit(cache=True, inline="always")
def _illinois(p, r, k, ga, gb, h, tc, lam0, dlam0, psi0, dpsi0, lam1, dlam1, psi1,
              dpsi1):  # pragma: no cover
    """First root in (0, 1] of guard ``k`` along the step's Hermite interpolant (``G(0) > 0 > G(1)``).

    ``lam``/``psi`` and their derivatives at the two step ends enter through the interpolant of
    ``y_p``, ``y_g`` and ``psi`` (``lam`` is interpolated as ``y_p - y_g`` of the interpolated
    entries, as the generic kernel does); Illinois false position, relative tolerance 1e-12,
    at most 60 iterations; returns the right end ``b`` (guard violated there).
    """
    a, b = 0.0, 1.0
    side = 0
    for _ in range(60):
        th = (a * gb - b * ga) / (gb - ga)
        gt = _guard_k(p, r, k, _h3(th, h, lam0[0], dlam0[0], lam1[0], dlam1[0])
                      - _h3(th, h, lam0[1], dlam0[1], lam1[1], dlam1[1]),
                      _h3(th, h, psi0, dpsi0, psi1, dpsi1))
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
    return b


# ----------------------------------------------------------------------------- chain, 7 states


@njit(cache=True, inline="always")
def _rhs7(p, r, s, y):  # pragma: no cover
    """``spiral_bevel.chain_rhs`` (Eqs. 22–24) on a state tuple, returning the derivative tuple."""
    F, _, _ = _mesh(p, r, y[6], s, y[0] - y[1], y[3] - y[4])
    return (y[3], y[4], y[5],
            -p[P_MUP] * F - p[P_KTP] * (y[0] - y[2]) - 2.0 * p[P_CTP] * (y[3] - y[5]),
            p[P_MUG] * F - p[P_KTG] * y[1] - 2.0 * p[P_CTG] * y[4],
            p[P_TM] + p[P_KTM] * (y[0] - y[2]) + 2.0 * p[P_CTM] * (y[3] - y[5]),
            s)


@njit(cache=True, inline="always")
def _axpy7(y, c, k):  # pragma: no cover
    return (y[0] + c * k[0], y[1] + c * k[1], y[2] + c * k[2], y[3] + c * k[3], y[4] + c * k[4],
            y[5] + c * k[5], y[6] + c * k[6])


@njit(cache=True, inline="always")
def _comb(y, c, a, b, d, e):  # pragma: no cover
    return y + c * (a + 2.0 * b + 2.0 * d + e)


@njit(cache=True, inline="always")
def _rk47(p, r, y, h, sa, slope):  # pragma: no cover
    """``switched_rk4._rk4`` of the chain: returns ``(y_new, k1)``."""
    sm = sa + slope * 0.5 * h
    se = sa + slope * h
    hh = 0.5 * h
    k1 = _rhs7(p, r, sa, y)
    k2 = _rhs7(p, r, sm, _axpy7(y, hh, k1))
    k3 = _rhs7(p, r, sm, _axpy7(y, hh, k2))
    k4 = _rhs7(p, r, se, _axpy7(y, h, k3))
    c = h / 6.0
    yn = (_comb(y[0], c, k1[0], k2[0], k3[0], k4[0]), _comb(y[1], c, k1[1], k2[1], k3[1], k4[1]),
          _comb(y[2], c, k1[2], k2[2], k3[2], k4[2]), _comb(y[3], c, k1[3], k2[3], k3[3], k4[3]),
          _comb(y[4], c, k1[4], k2[4], k3[4], k4[4]), _comb(y[5], c, k1[5], k2[5], k3[5], k4[5]),
          _comb(y[6], c, k1[6], k2[6], k3[6], k4[6]))
    return yn, k1


@njit(cache=True)
def _events7(p, r, t, y, y1, k1, g1a, g1b, h, t0, slope, s0, max_events):  # pragma: no cover
    """The rest of a chain step whose end violates a guard (``switched_rk4._step_with_events``).

    ``y1``/``k1``/``g1a``/``g1b`` are the step already taken from ``y`` over ``h`` and its end
    guards. Returns ``(r, events, y_end)``.
    """
    tc = t
    rem = h
    nev = 0
    while True:
        if not (g1a < 0.0 or g1b < 0.0) or nev >= max_events:
            return r, nev, y1
        g0a, g0b, da, db = _guards(p, r, y[0] - y[1], y[6])
        te = tc + rem
        f1 = _rhs7(p, r, s0 + slope * (te - t0), y1)
        best = 2.0
        kbest = -1
        for k in range(2):
            gk1 = g1a if k == 0 else g1b
            if gk1 >= 0.0:
                continue
            gk0 = g0a if k == 0 else g0b
            if gk0 <= 0.0:
                th = 0.0
            else:
                th = _illinois(p, r, k, gk0, gk1, rem, tc, (y[0], y[1]), (k1[0], k1[1]), y[6],
                               k1[6], (y1[0], y1[1]), (f1[0], f1[1]), y1[6], f1[6])
            if th < best:
                best = th
                kbest = k
        newr = da if kbest == 0 else db
        hh = best * rem
        if hh > 0.0:
            y, _ = _rk47(p, r, y, hh, s0 + slope * (tc - t0), slope)
        tc += hh
        rem -= hh
        r = newr
        nev += 1
        if rem <= 1e-13 * h:
            return r, nev, y
        y1, k1 = _rk47(p, r, y, rem, s0 + slope * (tc - t0), slope)
        g1a, g1b, _, _ = _guards(p, r, y1[0] - y1[1], y1[6])


@njit(cache=True)
def chain_block(y, r, t0, dt, n_samples, substeps, p, s0, s1, Y, bound, nbound,
                max_events):  # pragma: no cover
    """Chain variant of ``switched_block(chain_rhs, chain_guards[_gte], chain_out, ...)``.

    Same arguments (without the guard count) and result ``(n_good, r_end, n_events)``; ``y``
    (length 7) is updated in place.
    """
    h = dt / substeps
    T = dt * n_samples
    slope = (s1 - s0) / T
    ys = (y[0], y[1], y[2], y[3], y[4], y[5], y[6])
    yb = np.empty(7)
    nev = 0
    good = n_samples
    for i in range(n_samples):
        for j in range(substeps):
            t = t0 + (i * substeps + j) * h
            y1, k1 = _rk47(p, r, ys, h, s0 + slope * (t - t0), slope)
            g1a, g1b, _, _ = _guards(p, r, y1[0] - y1[1], y1[6])
            if g1a < 0.0 or g1b < 0.0:
                r, ne, y1 = _events7(p, r, t, ys, y1, k1, g1a, g1b, h, t0, slope, s0, max_events)
                nev += ne
            ys = y1
        for q in range(7):
            yb[q] = ys[q]
        bad = False
        for q in range(7):
            if not np.isfinite(yb[q]) or (q < nbound and abs(yb[q]) > bound):
                bad = True
        if bad:
            good = i
            break
        te = t0 + (i + 1) * dt
        chain_out(te, yb, s0 + slope * (te - t0), p, r, Y[i])
    for q in range(7):
        y[q] = ys[q]
    return good, r, nev


# ----------------------------------------------------------------------------- SDOF, 3 states


@njit(cache=True, inline="always")
def _rhs3(p, r, s, y):  # pragma: no cover
    """``spiral_bevel.sdof_rhs`` (Eq. 28) on a state tuple, returning the derivative tuple."""
    F, _, _ = _mesh(p, r, y[2], s, y[0], y[1])
    return y[1], p[P_TEQ] - F, s


@njit(cache=True, inline="always")
def _axpy3(y, c, k):  # pragma: no cover
    return y[0] + c * k[0], y[1] + c * k[1], y[2] + c * k[2]


@njit(cache=True, inline="always")
def _rk43(p, r, y, h, sa, slope):  # pragma: no cover
    """``switched_rk4._rk4`` of the SDOF: returns ``(y_new, k1)``."""
    sm = sa + slope * 0.5 * h
    se = sa + slope * h
    hh = 0.5 * h
    k1 = _rhs3(p, r, sa, y)
    k2 = _rhs3(p, r, sm, _axpy3(y, hh, k1))
    k3 = _rhs3(p, r, sm, _axpy3(y, hh, k2))
    k4 = _rhs3(p, r, se, _axpy3(y, h, k3))
    c = h / 6.0
    yn = (_comb(y[0], c, k1[0], k2[0], k3[0], k4[0]), _comb(y[1], c, k1[1], k2[1], k3[1], k4[1]),
          _comb(y[2], c, k1[2], k2[2], k3[2], k4[2]))
    return yn, k1


@njit(cache=True)
def _events3(p, r, t, y, y1, k1, g1a, g1b, h, t0, slope, s0, max_events):  # pragma: no cover
    """SDOF counterpart of :func:`_events7` (``lam = y[0]``, phase ``y[2]``)."""
    tc = t
    rem = h
    nev = 0
    while True:
        if not (g1a < 0.0 or g1b < 0.0) or nev >= max_events:
            return r, nev, y1
        g0a, g0b, da, db = _guards(p, r, y[0], y[2])
        te = tc + rem
        f1 = _rhs3(p, r, s0 + slope * (te - t0), y1)
        best = 2.0
        kbest = -1
        for k in range(2):
            gk1 = g1a if k == 0 else g1b
            if gk1 >= 0.0:
                continue
            gk0 = g0a if k == 0 else g0b
            if gk0 <= 0.0:
                th = 0.0
            else:
                # lam = y[0] - 0.0 interpolated: the second entry is identically zero
                th = _illinois(p, r, k, gk0, gk1, rem, tc, (y[0], 0.0), (k1[0], 0.0), y[2],
                               k1[2], (y1[0], 0.0), (f1[0], 0.0), y1[2], f1[2])
            if th < best:
                best = th
                kbest = k
        newr = da if kbest == 0 else db
        hh = best * rem
        if hh > 0.0:
            y, _ = _rk43(p, r, y, hh, s0 + slope * (tc - t0), slope)
        tc += hh
        rem -= hh
        r = newr
        nev += 1
        if rem <= 1e-13 * h:
            return r, nev, y
        y1, k1 = _rk43(p, r, y, rem, s0 + slope * (tc - t0), slope)
        g1a, g1b, _, _ = _guards(p, r, y1[0], y1[2])


@njit(cache=True)
def sdof_block(y, r, t0, dt, n_samples, substeps, p, s0, s1, Y, bound, nbound,
               max_events):  # pragma: no cover
    """SDOF variant of ``switched_block(sdof_rhs, sdof_guards[_gte], sdof_out, ...)`` (see :func:`chain_block`)."""
    h = dt / substeps
    T = dt * n_samples
    slope = (s1 - s0) / T
    ys = (y[0], y[1], y[2])
    yb = np.empty(3)
    nev = 0
    good = n_samples
    for i in range(n_samples):
        for j in range(substeps):
            t = t0 + (i * substeps + j) * h
            y1, k1 = _rk43(p, r, ys, h, s0 + slope * (t - t0), slope)
            g1a, g1b, _, _ = _guards(p, r, y1[0], y1[2])
            if g1a < 0.0 or g1b < 0.0:
                r, ne, y1 = _events3(p, r, t, ys, y1, k1, g1a, g1b, h, t0, slope, s0, max_events)
                nev += ne
            ys = y1
        for q in range(3):
            yb[q] = ys[q]
        bad = False
        for q in range(3):
            if not np.isfinite(yb[q]) or (q < nbound and abs(yb[q]) > bound):
                bad = True
        if bad:
            good = i
            break
        te = t0 + (i + 1) * dt
        sdof_out(te, yb, s0 + slope * (te - t0), p, r, Y[i])
    for q in range(3):
        y[q] = ys[q]
    return good, r, nev

"""Compiled block kernels of the spiral bevel model (paper 003): event-aware RK4 and Benettin.

The scheme is the event-aware fixed-step RK4 of :mod:`rotor_twin.integrate.switched_rk4`: RK4
of the frozen field of the current contact region, the guards checked at the step end, a
crossing located by Illinois false position (:func:`~rotor_twin.integrate.switched_rk4.illinois`)
on the cubic Hermite interpolant of the step, the step redone up to the crossing and continued in
the destination region. The right-hand sides, guards and outputs are those of
:mod:`rotor_twin.models.spiral_bevel.equations`; the speed inside a block is
:func:`rotor_twin.integrate.ramp.ramp_speed`. What makes these kernels fast:

* the state and the Runge-Kutta stages are tuples of floats (registers), and the right-hand side
  is an ``inline="always"`` function taking and returning tuples;
* the second and third stages sit at the same phase when the speed is constant: their table
  lookup is shared then (the phases are compared, so the result is the same either way), and the
  tables looked up for the end-of-step guards are those of the next step's first stage;
* the guards evaluate only the mesh tables their region needs, and the edge search interpolates
  only the three state entries the guards read (``lam = y_p - y_g`` and the phase);
* a step with an event reuses the step already taken instead of redoing it.

Only the hot per-stage pieces are inlined into the block loops (tables, force, rhs, tangent rhs,
the block's own RK4 step ``_rk47``/``_rk43``); the event path (``_events*`` with its called RK4
step ``_rk7c``/``_rk3c``), the Benettin steps and the outputs are ordinary compiled functions.
Every function is ``cache=True``; :mod:`rotor_twin.numba_cache` keys the cache by the package
source, so an edit of ``equations.py`` recompiles these kernels.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from rotor_twin.integrate.ramp import ramp_speed
from rotor_twin.integrate.switched_rk4 import hermite3, illinois, renormalize
from rotor_twin.models.spiral_bevel.equations import (
    destinations,
    guard,
    out_chain,
    out_sdof,
    rhs_chain,
    rhs_sdof,
    tables,
    tables_guards,
    tangent_chain,
    tangent_sdof,
)

__all__ = ["chain_benettin", "chain_block", "sdof_benettin", "sdof_block"]

# ----------------------------------------------------------------------------- shared pieces


@njit(cache=True)
def _edge_guard(th, e):  # pragma: no cover
    """Guard ``k`` of region ``r`` on the step's Hermite interpolant at fraction ``th``.

    ``e = (p, r, k, h, lam0, dlam0, psi0, dpsi0, lam1, dlam1, psi1, dpsi1)``: ``lam0``/``lam1``
    are the pairs ``(y_p, y_g)`` at the two step ends (``(lam, 0)`` for the SDOF), ``dlam0`` /
    ``dlam1`` their derivatives, ``psi``/``dpsi`` the phase; ``lam`` is interpolated as the
    difference of the interpolated entries.
    """
    p, r, k, h, lam0, dlam0, psi0, dpsi0, lam1, dlam1, psi1, dpsi1 = e
    return guard(p, r, k, hermite3(th, h, lam0[0], dlam0[0], lam1[0], dlam1[0])
                 - hermite3(th, h, lam0[1], dlam0[1], lam1[1], dlam1[1]),
                 hermite3(th, h, psi0, dpsi0, psi1, dpsi1))


@njit(cache=True)
def _edge(ga, gb, e):  # pragma: no cover
    """The edge search on :func:`_edge_guard` (a called function: keeps the event path small)."""
    return illinois(_edge_guard, ga, gb, e)


@njit(cache=True)
def _comb(y, c, a, b, d, e):  # pragma: no cover
    return y + c * (a + 2.0 * b + 2.0 * d + e)


@njit(inline="always")
def _speeds(t, h, t0, T, s0, s1):  # pragma: no cover
    """Speed at the start, middle and end of a step of size ``h`` from ``t`` (the block's ramp).

    At constant speed the ramp is ``s0`` exactly: returned as is. On a ramp, ``ramp_speed`` is
    evaluated in block-normalised time ``u = (t - t0) / T`` (ramp from 0 to 1): one reciprocal
    per step and multiplications, where three divisions by ``T`` cost 5-10 % of a ramp block.
    """
    if s0 == s1 or not (T > 0.0):
        return s1, s1, s1
    c = 1.0 / T
    u = (t - t0) * c
    return (ramp_speed(u, 0.0, 1.0, s0, s1), ramp_speed(u + 0.5 * h * c, 0.0, 1.0, s0, s1),
            ramp_speed(u + h * c, 0.0, 1.0, s0, s1))


# ----------------------------------------------------------------------------- chain, 7 states


@njit(cache=True)
def _axpy7(y, c, k):  # pragma: no cover
    return (y[0] + c * k[0], y[1] + c * k[1], y[2] + c * k[2], y[3] + c * k[3], y[4] + c * k[4],
            y[5] + c * k[5], y[6] + c * k[6])


@njit(cache=True)
def _comb7(y, c, k1, k2, k3, k4):  # pragma: no cover
    """RK4 combination ``y + c (k1 + 2 k2 + 2 k3 + k4)`` of 7-tuples."""
    return (_comb(y[0], c, k1[0], k2[0], k3[0], k4[0]), _comb(y[1], c, k1[1], k2[1], k3[1], k4[1]),
            _comb(y[2], c, k1[2], k2[2], k3[2], k4[2]), _comb(y[3], c, k1[3], k2[3], k3[3], k4[3]),
            _comb(y[4], c, k1[4], k2[4], k3[4], k4[4]), _comb(y[5], c, k1[5], k2[5], k3[5], k4[5]),
            _comb(y[6], c, k1[6], k2[6], k3[6], k4[6]))


@njit(cache=True, inline="always")
def _rk47(p, r, y, h, sa, sm, se, tab1):  # pragma: no cover
    """RK4 step of the chain's frozen field of region ``r`` (stage speeds ``sa, sm, se``).

    ``tab1`` are the tables at ``y``; returns ``(y_new, k1)``.
    """
    hh = 0.5 * h
    k1 = rhs_chain(p, r, sa, y, tab1)
    z = _axpy7(y, hh, k1)
    tab2 = tables(p, r, z[6])
    k2 = rhs_chain(p, r, sm, z, tab2)
    z3 = _axpy7(y, hh, k2)
    tab3 = tab2
    if z3[6] != z[6]:
        tab3 = tables(p, r, z3[6])
    k3 = rhs_chain(p, r, sm, z3, tab3)
    z = _axpy7(y, h, k3)
    k4 = rhs_chain(p, r, se, z, tables(p, r, z[6]))
    return _comb7(y, h / 6.0, k1, k2, k3, k4), k1


@njit(cache=True)
def _rk7c(p, r, y, h, t, t0, T, s0, s1, tab1):  # pragma: no cover
    """:func:`_rk47` from time ``t`` as a called function (the rare event path, not inlined)."""
    sa, sm, se = _speeds(t, h, t0, T, s0, s1)
    return _rk47(p, r, y, h, sa, sm, se, tab1)


@njit(cache=True)
def _events7(p, r, t, y, y1, k1, g1a, g1b, h, t0, T, s0, s1, max_events):  # pragma: no cover
    """The rest of a chain step from ``t`` whose end violates a guard.

    ``y1``/``k1``/``g1a``/``g1b`` are the step already taken from ``y`` over ``h`` and its end
    guards. Returns ``(r, events, y_end)``.
    """
    tc = t
    rem = h
    nev = 0
    while True:
        if not (g1a < 0.0 or g1b < 0.0) or nev >= max_events:
            return r, nev, y1
        tab0, g0a, g0b = tables_guards(p, r, y[0] - y[1], y[6])
        te = tc + rem
        f1 = rhs_chain(p, r, ramp_speed(te, t0, T, s0, s1), y1, tables(p, r, y1[6]))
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
                th = _edge(gk0, gk1,
                          (p, r, k, rem, (y[0], y[1]), (k1[0], k1[1]), y[6], k1[6],
                           (y1[0], y1[1]), (f1[0], f1[1]), y1[6], f1[6]))
            if th < best:
                best = th
                kbest = k
        da, db = destinations(r)
        newr = da if kbest == 0 else db
        hh = best * rem
        if hh > 0.0:
            y, _ = _rk7c(p, r, y, hh, tc, t0, T, s0, s1, tab0)
        tc += hh
        rem -= hh
        r = newr
        nev += 1
        if rem <= 1e-13 * h:
            return r, nev, y
        y1, k1 = _rk7c(p, r, y, rem, tc, t0, T, s0, s1, tables(p, r, y[6]))
        _, g1a, g1b = tables_guards(p, r, y1[0] - y1[1], y1[6])


@njit(cache=True, nogil=True)
def chain_block(y, r, t0, dt, n_samples, substeps, p, s0, s1, Y, bound, nbound, max_events,
                states):  # pragma: no cover
    """Integrate the chain over ``n_samples`` samples of spacing ``dt`` (``substeps`` steps each).

    ``y`` (length 7) is updated in place, ``r`` is the region at ``t0``; the speed ramps from
    ``s0`` to ``s1`` over the block. Row ``i`` of ``Y`` receives, at ``t0 + (i+1) dt``, the
    outputs (``states`` False: :func:`~rotor_twin.models.spiral_bevel.equations.out_chain`) or
    the state (``states`` True). Returns ``(n_good, r_end, n_events)``: ``n_good < n_samples``
    if the state became non-finite or one of its first ``nbound`` entries left
    ``|y_k| <= bound`` (the caller raises a divergence error).
    """
    h = dt / substeps
    T = dt * n_samples
    ys = (y[0], y[1], y[2], y[3], y[4], y[5], y[6])
    tab = tables(p, r, ys[6])
    nev = 0
    good = n_samples
    for i in range(n_samples):
        for j in range(substeps):
            t = t0 + (i * substeps + j) * h
            sa, sm, se = _speeds(t, h, t0, T, s0, s1)
            y1, k1 = _rk47(p, r, ys, h, sa, sm, se, tab)
            tab, g1a, g1b = tables_guards(p, r, y1[0] - y1[1], y1[6])
            if g1a < 0.0 or g1b < 0.0:
                r, ne, y1 = _events7(p, r, t, ys, y1, k1, g1a, g1b, h, t0, T, s0, s1,
                                     max_events)
                nev += ne
                tab = tables(p, r, y1[6])
            ys = y1
        bad = False
        for q in range(7):
            if not np.isfinite(ys[q]) or (q < nbound and abs(ys[q]) > bound):
                bad = True
        if bad:
            good = i
            break
        if states:
            for q in range(7):
                Y[i, q] = ys[q]
        else:
            te = t0 + (i + 1) * dt
            out_chain(p, r, ramp_speed(te, t0, T, s0, s1), ys, tab, Y[i])
    for q in range(7):
        y[q] = ys[q]
    return good, r, nev


# ----------------------------------------------------------------------------- SDOF, 3 states


@njit(cache=True)
def _axpy3(y, c, k):  # pragma: no cover
    return y[0] + c * k[0], y[1] + c * k[1], y[2] + c * k[2]


@njit(cache=True)
def _comb3(y, c, k1, k2, k3, k4):  # pragma: no cover
    """RK4 combination ``y + c (k1 + 2 k2 + 2 k3 + k4)`` of 3-tuples."""
    return (_comb(y[0], c, k1[0], k2[0], k3[0], k4[0]), _comb(y[1], c, k1[1], k2[1], k3[1], k4[1]),
            _comb(y[2], c, k1[2], k2[2], k3[2], k4[2]))


@njit(cache=True, inline="always")
def _rk43(p, r, y, h, sa, sm, se, tab1):  # pragma: no cover
    """RK4 step of the SDOF's frozen field (see :func:`_rk47`): returns ``(y_new, k1)``."""
    hh = 0.5 * h
    k1 = rhs_sdof(p, r, sa, y, tab1)
    z = _axpy3(y, hh, k1)
    tab2 = tables(p, r, z[2])
    k2 = rhs_sdof(p, r, sm, z, tab2)
    z3 = _axpy3(y, hh, k2)
    tab3 = tab2
    if z3[2] != z[2]:
        tab3 = tables(p, r, z3[2])
    k3 = rhs_sdof(p, r, sm, z3, tab3)
    z = _axpy3(y, h, k3)
    k4 = rhs_sdof(p, r, se, z, tables(p, r, z[2]))
    return _comb3(y, h / 6.0, k1, k2, k3, k4), k1


@njit(cache=True)
def _rk3c(p, r, y, h, t, t0, T, s0, s1, tab1):  # pragma: no cover
    """:func:`_rk43` from time ``t`` as a called function (the rare event path, not inlined)."""
    sa, sm, se = _speeds(t, h, t0, T, s0, s1)
    return _rk43(p, r, y, h, sa, sm, se, tab1)


@njit(cache=True)
def _events3(p, r, t, y, y1, k1, g1a, g1b, h, t0, T, s0, s1, max_events):  # pragma: no cover
    """SDOF counterpart of :func:`_events7` (``lam = y[0]``, phase ``y[2]``)."""
    tc = t
    rem = h
    nev = 0
    while True:
        if not (g1a < 0.0 or g1b < 0.0) or nev >= max_events:
            return r, nev, y1
        tab0, g0a, g0b = tables_guards(p, r, y[0], y[2])
        te = tc + rem
        f1 = rhs_sdof(p, r, ramp_speed(te, t0, T, s0, s1), y1, tables(p, r, y1[2]))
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
                th = _edge(gk0, gk1,
                          (p, r, k, rem, (y[0], 0.0), (k1[0], 0.0), y[2], k1[2],
                           (y1[0], 0.0), (f1[0], 0.0), y1[2], f1[2]))
            if th < best:
                best = th
                kbest = k
        da, db = destinations(r)
        newr = da if kbest == 0 else db
        hh = best * rem
        if hh > 0.0:
            y, _ = _rk3c(p, r, y, hh, tc, t0, T, s0, s1, tab0)
        tc += hh
        rem -= hh
        r = newr
        nev += 1
        if rem <= 1e-13 * h:
            return r, nev, y
        y1, k1 = _rk3c(p, r, y, rem, tc, t0, T, s0, s1, tables(p, r, y[2]))
        _, g1a, g1b = tables_guards(p, r, y1[0], y1[2])


@njit(cache=True, nogil=True)
def sdof_block(y, r, t0, dt, n_samples, substeps, p, s0, s1, Y, bound, nbound, max_events,
               states):  # pragma: no cover
    """SDOF counterpart of :func:`chain_block` (``y`` of length 3)."""
    h = dt / substeps
    T = dt * n_samples
    ys = (y[0], y[1], y[2])
    tab = tables(p, r, ys[2])
    nev = 0
    good = n_samples
    for i in range(n_samples):
        for j in range(substeps):
            t = t0 + (i * substeps + j) * h
            sa, sm, se = _speeds(t, h, t0, T, s0, s1)
            y1, k1 = _rk43(p, r, ys, h, sa, sm, se, tab)
            tab, g1a, g1b = tables_guards(p, r, y1[0], y1[2])
            if g1a < 0.0 or g1b < 0.0:
                r, ne, y1 = _events3(p, r, t, ys, y1, k1, g1a, g1b, h, t0, T, s0, s1,
                                     max_events)
                nev += ne
                tab = tables(p, r, y1[2])
            ys = y1
        bad = False
        for q in range(3):
            if not np.isfinite(ys[q]) or (q < nbound and abs(ys[q]) > bound):
                bad = True
        if bad:
            good = i
            break
        if states:
            for q in range(3):
                Y[i, q] = ys[q]
        else:
            te = t0 + (i + 1) * dt
            out_sdof(p, r, ramp_speed(te, t0, T, s0, s1), ys, tab, Y[i])
    for q in range(3):
        y[q] = ys[q]
    return good, r, nev


# ----------------------------------------------------------------------------- Benettin
# The state and one tangent vector (the phase is not perturbed) at constant speed ``s``: RK4 of
# the augmented system with the same stages, the edges located on the state alone (the field is
# continuous across them: identity saltation matrix), the tangent vector renormalised every
# ``renorm_every`` steps and ``log |v|`` accumulated.


@njit(cache=True)
def _rk47a(p, r, y, v, h, s, tab1):  # pragma: no cover
    """:func:`_rk47` of the state ``y`` and tangent ``v`` at speed ``s``: ``(y_new, v_new, k1)``."""
    hh = 0.5 * h
    k1 = rhs_chain(p, r, s, y, tab1)
    l1 = tangent_chain(p, tab1[2], v)
    z = _axpy7(y, hh, k1)
    tab2 = tables(p, r, z[6])
    k2 = rhs_chain(p, r, s, z, tab2)
    l2 = tangent_chain(p, tab2[2], _axpy7(v, hh, l1))
    z3 = _axpy7(y, hh, k2)
    tab3 = tab2
    if z3[6] != z[6]:
        tab3 = tables(p, r, z3[6])
    k3 = rhs_chain(p, r, s, z3, tab3)
    l3 = tangent_chain(p, tab3[2], _axpy7(v, hh, l2))
    z = _axpy7(y, h, k3)
    tab4 = tables(p, r, z[6])
    k4 = rhs_chain(p, r, s, z, tab4)
    l4 = tangent_chain(p, tab4[2], _axpy7(v, h, l3))
    c = h / 6.0
    return _comb7(y, c, k1, k2, k3, k4), _comb7(v, c, l1, l2, l3, l4), k1


@njit(cache=True)
def _events7a(p, r, y, v, y1, v1, k1, g1a, g1b, h, s, max_events):  # pragma: no cover
    """:func:`_events7` at constant speed carrying the tangent vector: ``(r, events, y, v)``."""
    rem = h
    nev = 0
    while True:
        if not (g1a < 0.0 or g1b < 0.0) or nev >= max_events:
            return r, nev, y1, v1
        tab0, g0a, g0b = tables_guards(p, r, y[0] - y[1], y[6])
        f1 = rhs_chain(p, r, s, y1, tables(p, r, y1[6]))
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
                th = _edge(gk0, gk1,
                          (p, r, k, rem, (y[0], y[1]), (k1[0], k1[1]), y[6], k1[6],
                           (y1[0], y1[1]), (f1[0], f1[1]), y1[6], f1[6]))
            if th < best:
                best = th
                kbest = k
        da, db = destinations(r)
        newr = da if kbest == 0 else db
        hh = best * rem
        if hh > 0.0:
            y, v, _ = _rk47a(p, r, y, v, hh, s, tab0)
        rem -= hh
        r = newr
        nev += 1
        if rem <= 1e-13 * h:
            return r, nev, y, v
        y1, v1, k1 = _rk47a(p, r, y, v, rem, s, tables(p, r, y[6]))
        _, g1a, g1b = tables_guards(p, r, y1[0] - y1[1], y1[6])


@njit(cache=True)
def chain_benettin(z, r, t0, h, n_steps, renorm_every, m, p, s, max_events):  # pragma: no cover
    """Largest Lyapunov exponent of the chain at constant speed ``s`` (Benettin), 1/tau.

    ``z`` (length 14: state, tangent vector) is updated in place; ``n_steps`` steps of size
    ``h`` from ``t0`` starting in region ``r``, renormalised every ``renorm_every`` steps.
    Returns ``(lambda, finite, r_end)``.
    """
    nv = 0.0
    for q in range(m, 2 * m):
        nv += z[q] * z[q]
    nv = np.sqrt(nv)
    for q in range(m, 2 * m):
        z[q] /= nv
    y = (z[0], z[1], z[2], z[3], z[4], z[5], z[6])
    v = (z[7], z[8], z[9], z[10], z[11], z[12], z[13])
    vb = np.empty(7)
    tab = tables(p, r, y[6])
    acc = 0.0
    ok = True
    for i in range(n_steps):
        y1, v1, k1 = _rk47a(p, r, y, v, h, s, tab)
        tab, g1a, g1b = tables_guards(p, r, y1[0] - y1[1], y1[6])
        if g1a < 0.0 or g1b < 0.0:
            r, _, y1, v1 = _events7a(p, r, y, v, y1, v1, k1, g1a, g1b, h, s, max_events)
            tab = tables(p, r, y1[6])
        y = y1
        v = v1
        if (i + 1) % renorm_every == 0 or i == n_steps - 1:
            for q in range(7):
                vb[q] = v[q]
            nv, ok = renormalize(vb)
            if not ok:
                break
            acc += np.log(nv)
            v = (vb[0], vb[1], vb[2], vb[3], vb[4], vb[5], vb[6])
    for q in range(7):
        z[q] = y[q]
        z[m + q] = v[q]
    if not ok:
        return 0.0, False, r
    return acc / (n_steps * h), True, r


@njit(cache=True)
def _rk43a(p, r, y, v, h, s, tab1):  # pragma: no cover
    """:func:`_rk43` of the state ``y`` and tangent ``v`` at speed ``s``: ``(y_new, v_new, k1)``."""
    hh = 0.5 * h
    k1 = rhs_sdof(p, r, s, y, tab1)
    l1 = tangent_sdof(p, tab1[2], v)
    z = _axpy3(y, hh, k1)
    tab2 = tables(p, r, z[2])
    k2 = rhs_sdof(p, r, s, z, tab2)
    l2 = tangent_sdof(p, tab2[2], _axpy3(v, hh, l1))
    z3 = _axpy3(y, hh, k2)
    tab3 = tab2
    if z3[2] != z[2]:
        tab3 = tables(p, r, z3[2])
    k3 = rhs_sdof(p, r, s, z3, tab3)
    l3 = tangent_sdof(p, tab3[2], _axpy3(v, hh, l2))
    z = _axpy3(y, h, k3)
    tab4 = tables(p, r, z[2])
    k4 = rhs_sdof(p, r, s, z, tab4)
    l4 = tangent_sdof(p, tab4[2], _axpy3(v, h, l3))
    c = h / 6.0
    return _comb3(y, c, k1, k2, k3, k4), _comb3(v, c, l1, l2, l3, l4), k1


@njit(cache=True)
def _events3a(p, r, y, v, y1, v1, k1, g1a, g1b, h, s, max_events):  # pragma: no cover
    """:func:`_events3` at constant speed carrying the tangent vector: ``(r, events, y, v)``."""
    rem = h
    nev = 0
    while True:
        if not (g1a < 0.0 or g1b < 0.0) or nev >= max_events:
            return r, nev, y1, v1
        tab0, g0a, g0b = tables_guards(p, r, y[0], y[2])
        f1 = rhs_sdof(p, r, s, y1, tables(p, r, y1[2]))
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
                th = _edge(gk0, gk1,
                          (p, r, k, rem, (y[0], 0.0), (k1[0], 0.0), y[2], k1[2],
                           (y1[0], 0.0), (f1[0], 0.0), y1[2], f1[2]))
            if th < best:
                best = th
                kbest = k
        da, db = destinations(r)
        newr = da if kbest == 0 else db
        hh = best * rem
        if hh > 0.0:
            y, v, _ = _rk43a(p, r, y, v, hh, s, tab0)
        rem -= hh
        r = newr
        nev += 1
        if rem <= 1e-13 * h:
            return r, nev, y, v
        y1, v1, k1 = _rk43a(p, r, y, v, rem, s, tables(p, r, y[2]))
        _, g1a, g1b = tables_guards(p, r, y1[0], y1[2])


@njit(cache=True)
def sdof_benettin(z, r, t0, h, n_steps, renorm_every, m, p, s, max_events):  # pragma: no cover
    """SDOF counterpart of :func:`chain_benettin` (``z`` of length 6)."""
    nv = 0.0
    for q in range(m, 2 * m):
        nv += z[q] * z[q]
    nv = np.sqrt(nv)
    for q in range(m, 2 * m):
        z[q] /= nv
    y = (z[0], z[1], z[2])
    v = (z[3], z[4], z[5])
    vb = np.empty(3)
    tab = tables(p, r, y[2])
    acc = 0.0
    ok = True
    for i in range(n_steps):
        y1, v1, k1 = _rk43a(p, r, y, v, h, s, tab)
        tab, g1a, g1b = tables_guards(p, r, y1[0], y1[2])
        if g1a < 0.0 or g1b < 0.0:
            r, _, y1, v1 = _events3a(p, r, y, v, y1, v1, k1, g1a, g1b, h, s, max_events)
            tab = tables(p, r, y1[2])
        y = y1
        v = v1
        if (i + 1) % renorm_every == 0 or i == n_steps - 1:
            for q in range(3):
                vb[q] = v[q]
            nv, ok = renormalize(vb)
            if not ok:
                break
            acc += np.log(nv)
            v = (vb[0], vb[1], vb[2])
    for q in range(3):
        z[q] = y[q]
        z[m + q] = v[q]
    if not ok:
        return 0.0, False, r
    return acc / (n_steps * h), True, r

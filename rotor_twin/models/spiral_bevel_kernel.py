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

Compile time: only the hot per-stage pieces of the block loop are ``inline="always"`` (mesh
tables ``_tabs``/``_tabs_guards``, force, rhs, tangent rhs, the RK4 step ``_rk47``/``_rk43`` in
``chain_block``/``sdof_block``); the event location (``_illinois``, ``_guard_k``), the event
path's RK4 step (``_rk7c``/``_rk3c``), the Benettin stages (``_rk47a``/``_rk43a``) and the
outputs are ordinary called functions, compiled once and shared (LLVM may still inline them).
Inlining all of them into every entry point cost 33-49 s of cold compile per entry point; the
measured speed cost of making the block's own RK4 step a called function was about 20 %, so
that one stays inlined.

The mesh force is the model's own :func:`rotor_twin.models.spiral_bevel._mesh` (Hermite cells of
the Fourier tables) and the outputs its ``chain_out`` / ``sdof_out``. :func:`chain_benettin` / :func:`sdof_benettin`
do the same for ``switched_benettin`` (state plus one tangent vector).

numba's cache does not follow imports: after editing the helpers imported from
``spiral_bevel`` (``_cell``, ``_herm``, the packed-parameter layout, ``*_out``), touch this file
so that its cached kernels are recompiled (the bit-for-bit test fails otherwise).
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
    P_ARG,
    P_ARP,
    P_B,
    P_CTGD,
    P_CTPD,
    P_K0,
    P_KTGD,
    P_KTPD,
    P_NG,
    P_NP,
    P_W,
    P_XI,
    T_D2EF,
    T_D2ER,
    T_DEF,
    T_DER,
    T_DKF,
    T_DKR,
    T_EF,
    T_ER,
    T_KF,
    T_KR,
    _cell,
    _herm,
)

# ----------------------------------------------------------------------------- shared pieces


@njit(cache=True, inline="always")
def _tabs(p, r, psi):  # pragma: no cover
    """Mesh tables of region ``r`` at phase ``psi``: ``(e, de/dpsi, K)`` (``_mesh``'s lookups).

    ``e`` is the GTE of the flank that governs ``r`` (the drive flank when separated; 0 without
    GTE), ``K`` its stiffness (0 when separated). One Hermite cell, three interpolations.
    """
    i, j, f = _cell(psi)
    e = 0.0
    de = 0.0
    if r == -1:
        if p[P_GTE] > 0.0:
            e = _herm(p, T_ER, T_DER, i, j, f)
            de = _herm(p, T_DER, T_D2ER, i, j, f)
        K = _herm(p, T_KR, T_DKR, i, j, f)
    else:
        if p[P_GTE] > 0.0:
            e = _herm(p, T_EF, T_DEF, i, j, f)
            de = _herm(p, T_DEF, T_D2EF, i, j, f)
        if r == 1:
            K = _herm(p, T_KF, T_DKF, i, j, f)
        else:
            K = 0.0
    return e, de, K


@njit(cache=True, inline="always")
def _tabs_guards(p, r, lam, psi):  # pragma: no cover
    """:func:`_tabs` at ``psi`` plus the guards of region ``r`` at deflection ``lam``.

    Returns ``(tables, g0, g1)``: the values of ``spiral_bevel._guards_lam`` with
    ``spiral_bevel._gte`` (unused guard ``+1``); only the separated region needs a second GTE
    table (the coast flank's), the other regions' guard uses ``e`` of the tables.
    """
    i, j, f = _cell(psi)
    e = 0.0
    de = 0.0
    if r == -1:
        if p[P_GTE] > 0.0:
            e = _herm(p, T_ER, T_DER, i, j, f)
            de = _herm(p, T_DER, T_D2ER, i, j, f)
        K = _herm(p, T_KR, T_DKR, i, j, f)
        return (e, de, K), -1.0 - (lam - e), 1.0
    if p[P_GTE] > 0.0:
        e = _herm(p, T_EF, T_DEF, i, j, f)
        de = _herm(p, T_DEF, T_D2EF, i, j, f)
    if r == 1:
        K = _herm(p, T_KF, T_DKF, i, j, f)
        return (e, de, K), lam - e - 1.0, 1.0
    eR = 0.0
    if p[P_GTE] > 0.0:
        eR = _herm(p, T_ER, T_DER, i, j, f)
    return (e, de, 0.0), 1.0 - (lam - e), lam - eR + 1.0


@njit(cache=True)
def _dest(r):  # pragma: no cover
    """Regions entered through guard 0 and guard 1 of region ``r`` (``_guards_lam``'s ``dest``)."""
    if r == 1:
        return 0, 1
    if r == 0:
        return 1, -1
    return 0, -1


@njit(cache=True)
def _guard_k(p, r, k, lam, psi):  # pragma: no cover
    """Guard ``k`` of region ``r`` alone (for the edge search)."""
    _, g0, g1 = _tabs_guards(p, r, lam, psi)
    if k == 0:
        return g0
    return g1


@njit(cache=True, inline="always")
def _force(p, r, tab, Om, lam, dlam):  # pragma: no cover
    """``spiral_bevel._mesh`` from looked-up tables: ``(F, x)``, ``F = K f(x) + 2 xi (lam' - e')``."""
    e, de, K = tab
    ed = Om * de  # (0 without GTE, as in _mesh)
    x = lam - e
    if r == -1:
        fel = K * (x + 1.0)
    elif r == 1:
        fel = K * (x - 1.0)
    else:
        fel = 0.0
    return fel + 2.0 * p[P_XI] * (dlam - ed), x


@njit(cache=True)
def _h3(th, h, a0, fa0, b0, fb0):  # pragma: no cover
    """One entry of ``switched_rk4._hermite`` (cubic Hermite on the step, same operation order)."""
    h00 = (1.0 + 2.0 * th) * (1.0 - th) ** 2
    h10 = th * (1.0 - th) ** 2
    h01 = th * th * (3.0 - 2.0 * th)
    h11 = th * th * (th - 1.0)
    return h00 * a0 + h10 * h * fa0 + h01 * b0 + h11 * h * fb0


@njit(cache=True)
def _illinois(p, r, k, ga, gb, h, lam0, dlam0, psi0, dpsi0, lam1, dlam1, psi1,
              dpsi1):  # pragma: no cover
    """First root in (0, 1] of guard ``k`` along the step's Hermite interpolant (``G(0) > 0 > G(1)``).

    ``lam0``/``lam1`` are the pairs ``(y_p, y_g)`` at the two step ends, ``dlam0``/``dlam1``
    their derivatives (``lam`` is interpolated as ``y_p - y_g`` of the interpolated entries, as
    the generic kernel does), ``psi``/``dpsi`` the phase. Illinois false position, relative
    tolerance 1e-12, at most 60 iterations; returns the right end ``b`` (guard violated there).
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


@njit(cache=True)
def _comb(y, c, a, b, d, e):  # pragma: no cover
    return y + c * (a + 2.0 * b + 2.0 * d + e)


# ----------------------------------------------------------------------------- chain, 7 states


@njit(cache=True, inline="always")
def _rhs7(p, r, s, y, tab):  # pragma: no cover
    """``spiral_bevel.chain_rhs`` (Eqs. 22–24) on a state tuple with its mesh tables ``tab``."""
    F, _ = _force(p, r, tab, s, y[0] - y[1], y[3] - y[4])
    return (y[3], y[4], y[5],
            -p[P_MUP] * F - p[P_KTP] * (y[0] - y[2]) - 2.0 * p[P_CTP] * (y[3] - y[5]),
            p[P_MUG] * F - p[P_KTG] * y[1] - 2.0 * p[P_CTG] * y[4],
            p[P_TM] + p[P_KTM] * (y[0] - y[2]) + 2.0 * p[P_CTM] * (y[3] - y[5]),
            s)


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
def _rk47(p, r, y, h, sa, slope, tab1):  # pragma: no cover
    """``switched_rk4._rk4`` of the chain, ``tab1`` the tables at ``y``: returns ``(y_new, k1)``.

    The second and third stages sit at the same phase when the speed is constant: their table
    lookup is shared then (the phases are compared, so the result is the same either way).
    """
    sm = sa + slope * 0.5 * h
    se = sa + slope * h
    hh = 0.5 * h
    k1 = _rhs7(p, r, sa, y, tab1)
    z = _axpy7(y, hh, k1)
    tab2 = _tabs(p, r, z[6])
    k2 = _rhs7(p, r, sm, z, tab2)
    z3 = _axpy7(y, hh, k2)
    tab3 = tab2
    if z3[6] != z[6]:
        tab3 = _tabs(p, r, z3[6])
    k3 = _rhs7(p, r, sm, z3, tab3)
    z = _axpy7(y, h, k3)
    k4 = _rhs7(p, r, se, z, _tabs(p, r, z[6]))
    return _comb7(y, h / 6.0, k1, k2, k3, k4), k1


@njit(cache=True)
def _rk7c(p, r, y, h, sa, slope, tab1):  # pragma: no cover
    """:func:`_rk47` as a called function (the rare event path: compiled once, not inlined)."""
    return _rk47(p, r, y, h, sa, slope, tab1)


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
        tab0, g0a, g0b = _tabs_guards(p, r, y[0] - y[1], y[6])
        te = tc + rem
        f1 = _rhs7(p, r, s0 + slope * (te - t0), y1, _tabs(p, r, y1[6]))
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
                th = _illinois(p, r, k, gk0, gk1, rem, (y[0], y[1]), (k1[0], k1[1]), y[6],
                               k1[6], (y1[0], y1[1]), (f1[0], f1[1]), y1[6], f1[6])
            if th < best:
                best = th
                kbest = k
        da, db = _dest(r)
        newr = da if kbest == 0 else db
        hh = best * rem
        if hh > 0.0:
            y, _ = _rk7c(p, r, y, hh, s0 + slope * (tc - t0), slope, tab0)
        tc += hh
        rem -= hh
        r = newr
        nev += 1
        if rem <= 1e-13 * h:
            return r, nev, y
        y1, k1 = _rk7c(p, r, y, rem, s0 + slope * (tc - t0), slope, _tabs(p, r, y[6]))
        _, g1a, g1b = _tabs_guards(p, r, y1[0] - y1[1], y1[6])


@njit(cache=True)
def _out7(p, r, s, y, tab, row):  # pragma: no cover
    """``spiral_bevel.chain_out`` from the state tuple and its tables (same expressions)."""
    F, x = _force(p, r, tab, s, y[0] - y[1], y[3] - y[4])
    K = tab[2]
    b, w, k0 = p[P_B], p[P_W], p[P_K0]
    arp, arg = p[P_ARP], p[P_ARG]
    Np, Ng = p[P_NP], p[P_NG]
    row[0] = b * (y[0] - y[1])
    row[1] = b * w * (y[3] - y[4])
    row[2] = k0 * b * F
    row[3] = b * x
    row[4] = r
    row[5] = k0 * K
    row[6] = y[6]
    row[7] = s * w
    row[8] = y[6] / Np + b * y[0] / arp
    row[9] = s * w / Np + b * w * y[3] / arp
    row[10] = y[6] / Ng + b * y[1] / arg
    row[11] = s * w / Ng + b * w * y[4] / arg
    row[12] = y[6] / Np + b * y[2] / arp
    row[13] = s * w / Np + b * w * y[5] / arp
    tw = b * (y[2] - y[0]) / arp
    twd = b * w * (y[5] - y[3]) / arp
    row[14] = tw
    row[15] = twd
    row[16] = p[P_KTPD] * tw + p[P_CTPD] * twd
    tg = b * y[1] / arg
    tgd = b * w * y[4] / arg
    row[17] = tg
    row[18] = tgd
    row[19] = p[P_KTGD] * tg + p[P_CTGD] * tgd


@njit(cache=True, nogil=True)
def chain_block(y, r, t0, dt, n_samples, substeps, p, s0, s1, Y, bound, nbound,
                max_events):  # pragma: no cover
    """Chain variant of ``switched_block(chain_rhs, chain_guards[_gte], chain_out, ...)``.

    Same arguments (without the guard count) and result ``(n_good, r_end, n_events)``; ``y``
    (length 7) is updated in place. The tables looked up for the end-of-step guards are those
    of the next step's first stage (same phase, same region unless an event switched it).
    """
    h = dt / substeps
    T = dt * n_samples
    slope = (s1 - s0) / T
    ys = (y[0], y[1], y[2], y[3], y[4], y[5], y[6])
    tab = _tabs(p, r, ys[6])
    nev = 0
    good = n_samples
    for i in range(n_samples):
        for j in range(substeps):
            t = t0 + (i * substeps + j) * h
            y1, k1 = _rk47(p, r, ys, h, s0 + slope * (t - t0), slope, tab)
            tab, g1a, g1b = _tabs_guards(p, r, y1[0] - y1[1], y1[6])
            if g1a < 0.0 or g1b < 0.0:
                r, ne, y1 = _events7(p, r, t, ys, y1, k1, g1a, g1b, h, t0, slope, s0, max_events)
                nev += ne
                tab = _tabs(p, r, y1[6])
            ys = y1
        bad = False
        for q in range(7):
            if not np.isfinite(ys[q]) or (q < nbound and abs(ys[q]) > bound):
                bad = True
        if bad:
            good = i
            break
        te = t0 + (i + 1) * dt
        _out7(p, r, s0 + slope * (te - t0), ys, tab, Y[i])
    for q in range(7):
        y[q] = ys[q]
    return good, r, nev


# ----------------------------------------------------------------------------- SDOF, 3 states


@njit(cache=True, inline="always")
def _rhs3(p, r, s, y, tab):  # pragma: no cover
    """``spiral_bevel.sdof_rhs`` (Eq. 28) on a state tuple with its mesh tables ``tab``."""
    F, _ = _force(p, r, tab, s, y[0], y[1])
    return y[1], p[P_TEQ] - F, s


@njit(cache=True)
def _axpy3(y, c, k):  # pragma: no cover
    return y[0] + c * k[0], y[1] + c * k[1], y[2] + c * k[2]


@njit(cache=True)
def _comb3(y, c, k1, k2, k3, k4):  # pragma: no cover
    """RK4 combination ``y + c (k1 + 2 k2 + 2 k3 + k4)`` of 3-tuples."""
    return (_comb(y[0], c, k1[0], k2[0], k3[0], k4[0]), _comb(y[1], c, k1[1], k2[1], k3[1], k4[1]),
            _comb(y[2], c, k1[2], k2[2], k3[2], k4[2]))


@njit(cache=True, inline="always")
def _rk43(p, r, y, h, sa, slope, tab1):  # pragma: no cover
    """``switched_rk4._rk4`` of the SDOF (see :func:`_rk47`): returns ``(y_new, k1)``."""
    sm = sa + slope * 0.5 * h
    se = sa + slope * h
    hh = 0.5 * h
    k1 = _rhs3(p, r, sa, y, tab1)
    z = _axpy3(y, hh, k1)
    tab2 = _tabs(p, r, z[2])
    k2 = _rhs3(p, r, sm, z, tab2)
    z3 = _axpy3(y, hh, k2)
    tab3 = tab2
    if z3[2] != z[2]:
        tab3 = _tabs(p, r, z3[2])
    k3 = _rhs3(p, r, sm, z3, tab3)
    z = _axpy3(y, h, k3)
    k4 = _rhs3(p, r, se, z, _tabs(p, r, z[2]))
    return _comb3(y, h / 6.0, k1, k2, k3, k4), k1


@njit(cache=True)
def _rk3c(p, r, y, h, sa, slope, tab1):  # pragma: no cover
    """:func:`_rk43` as a called function (the rare event path: compiled once, not inlined)."""
    return _rk43(p, r, y, h, sa, slope, tab1)


@njit(cache=True)
def _events3(p, r, t, y, y1, k1, g1a, g1b, h, t0, slope, s0, max_events):  # pragma: no cover
    """SDOF counterpart of :func:`_events7` (``lam = y[0]``, phase ``y[2]``)."""
    tc = t
    rem = h
    nev = 0
    while True:
        if not (g1a < 0.0 or g1b < 0.0) or nev >= max_events:
            return r, nev, y1
        tab0, g0a, g0b = _tabs_guards(p, r, y[0], y[2])
        te = tc + rem
        f1 = _rhs3(p, r, s0 + slope * (te - t0), y1, _tabs(p, r, y1[2]))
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
                th = _illinois(p, r, k, gk0, gk1, rem, (y[0], 0.0), (k1[0], 0.0), y[2],
                               k1[2], (y1[0], 0.0), (f1[0], 0.0), y1[2], f1[2])
            if th < best:
                best = th
                kbest = k
        da, db = _dest(r)
        newr = da if kbest == 0 else db
        hh = best * rem
        if hh > 0.0:
            y, _ = _rk3c(p, r, y, hh, s0 + slope * (tc - t0), slope, tab0)
        tc += hh
        rem -= hh
        r = newr
        nev += 1
        if rem <= 1e-13 * h:
            return r, nev, y
        y1, k1 = _rk3c(p, r, y, rem, s0 + slope * (tc - t0), slope, _tabs(p, r, y[2]))
        _, g1a, g1b = _tabs_guards(p, r, y1[0], y1[2])


@njit(cache=True)
def _out3(p, r, s, y, tab, row):  # pragma: no cover
    """``spiral_bevel.sdof_out`` from the state tuple and its tables (same expressions)."""
    F, x = _force(p, r, tab, s, y[0], y[1])
    K = tab[2]
    b, w, k0 = p[P_B], p[P_W], p[P_K0]
    row[0] = b * y[0]
    row[1] = b * w * y[1]
    row[2] = k0 * b * F
    row[3] = b * x
    row[4] = r
    row[5] = k0 * K
    row[6] = y[2]
    row[7] = s * w
    Np, Ng = p[P_NP], p[P_NG]
    row[8] = y[2] / Np + p[P_MUP] * b * y[0] / p[P_ARP]
    row[9] = s * w / Np + p[P_MUP] * b * w * y[1] / p[P_ARP]
    row[10] = y[2] / Ng - p[P_MUG] * b * y[0] / p[P_ARG]
    row[11] = s * w / Ng - p[P_MUG] * b * w * y[1] / p[P_ARG]


@njit(cache=True, nogil=True)
def sdof_block(y, r, t0, dt, n_samples, substeps, p, s0, s1, Y, bound, nbound,
               max_events):  # pragma: no cover
    """SDOF variant of ``switched_block(sdof_rhs, sdof_guards[_gte], sdof_out, ...)`` (see :func:`chain_block`)."""
    h = dt / substeps
    T = dt * n_samples
    slope = (s1 - s0) / T
    ys = (y[0], y[1], y[2])
    tab = _tabs(p, r, ys[2])
    nev = 0
    good = n_samples
    for i in range(n_samples):
        for j in range(substeps):
            t = t0 + (i * substeps + j) * h
            y1, k1 = _rk43(p, r, ys, h, s0 + slope * (t - t0), slope, tab)
            tab, g1a, g1b = _tabs_guards(p, r, y1[0], y1[2])
            if g1a < 0.0 or g1b < 0.0:
                r, ne, y1 = _events3(p, r, t, ys, y1, k1, g1a, g1b, h, t0, slope, s0, max_events)
                nev += ne
                tab = _tabs(p, r, y1[2])
            ys = y1
        bad = False
        for q in range(3):
            if not np.isfinite(ys[q]) or (q < nbound and abs(ys[q]) > bound):
                bad = True
        if bad:
            good = i
            break
        te = t0 + (i + 1) * dt
        _out3(p, r, s0 + slope * (te - t0), ys, tab, Y[i])
    for q in range(3):
        y[q] = ys[q]
    return good, r, nev


# ----------------------------------------------------------------------------- Benettin
# ``switched_rk4.switched_benettin`` with the model's ``chain_aug`` / ``sdof_aug``: the state
# and one tangent vector (the phase is not perturbed), RK4 of the augmented system with the
# same stages, the edges located on the state alone (the field is continuous across them:
# identity saltation matrix), renormalisation of the tangent vector every ``renorm_every``
# steps.


@njit(cache=True, inline="always")
def _tan7(p, K, v):  # pragma: no cover
    """Tangent part of ``spiral_bevel.chain_aug`` (mesh stiffness ``K`` of the stage)."""
    dF = K * (v[0] - v[1]) + 2.0 * p[P_XI] * (v[3] - v[4])
    return (v[3], v[4], v[5],
            -p[P_MUP] * dF - p[P_KTP] * (v[0] - v[2]) - 2.0 * p[P_CTP] * (v[3] - v[5]),
            p[P_MUG] * dF - p[P_KTG] * v[1] - 2.0 * p[P_CTG] * v[4],
            p[P_KTM] * (v[0] - v[2]) + 2.0 * p[P_CTM] * (v[3] - v[5]),
            0.0)


@njit(cache=True)
def _rk47a(p, r, y, v, h, sa, slope, tab1):  # pragma: no cover
    """:func:`_rk47` of the state ``y`` and tangent ``v``: returns ``(y_new, v_new, k1)``."""
    sm = sa + slope * 0.5 * h
    se = sa + slope * h
    hh = 0.5 * h
    k1 = _rhs7(p, r, sa, y, tab1)
    l1 = _tan7(p, tab1[2], v)
    z = _axpy7(y, hh, k1)
    tab2 = _tabs(p, r, z[6])
    k2 = _rhs7(p, r, sm, z, tab2)
    l2 = _tan7(p, tab2[2], _axpy7(v, hh, l1))
    z3 = _axpy7(y, hh, k2)
    tab3 = tab2
    if z3[6] != z[6]:
        tab3 = _tabs(p, r, z3[6])
    k3 = _rhs7(p, r, sm, z3, tab3)
    l3 = _tan7(p, tab3[2], _axpy7(v, hh, l2))
    z = _axpy7(y, h, k3)
    tab4 = _tabs(p, r, z[6])
    k4 = _rhs7(p, r, se, z, tab4)
    l4 = _tan7(p, tab4[2], _axpy7(v, h, l3))
    c = h / 6.0
    return _comb7(y, c, k1, k2, k3, k4), _comb7(v, c, l1, l2, l3, l4), k1


@njit(cache=True)
def _events7a(p, r, t, y, v, y1, v1, k1, g1a, g1b, h, t0, slope, s0,
              max_events):  # pragma: no cover
    """:func:`_events7` carrying the tangent vector: returns ``(r, events, y_end, v_end)``."""
    tc = t
    rem = h
    nev = 0
    while True:
        if not (g1a < 0.0 or g1b < 0.0) or nev >= max_events:
            return r, nev, y1, v1
        tab0, g0a, g0b = _tabs_guards(p, r, y[0] - y[1], y[6])
        te = tc + rem
        f1 = _rhs7(p, r, s0 + slope * (te - t0), y1, _tabs(p, r, y1[6]))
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
                th = _illinois(p, r, k, gk0, gk1, rem, (y[0], y[1]), (k1[0], k1[1]), y[6],
                               k1[6], (y1[0], y1[1]), (f1[0], f1[1]), y1[6], f1[6])
            if th < best:
                best = th
                kbest = k
        da, db = _dest(r)
        newr = da if kbest == 0 else db
        hh = best * rem
        if hh > 0.0:
            y, v, _ = _rk47a(p, r, y, v, hh, s0 + slope * (tc - t0), slope, tab0)
        tc += hh
        rem -= hh
        r = newr
        nev += 1
        if rem <= 1e-13 * h:
            return r, nev, y, v
        y1, v1, k1 = _rk47a(p, r, y, v, rem, s0 + slope * (tc - t0), slope, _tabs(p, r, y[6]))
        _, g1a, g1b = _tabs_guards(p, r, y1[0] - y1[1], y1[6])


@njit(cache=True)
def _renorm(vb):  # pragma: no cover
    """``|v|`` accumulated in ``switched_benettin``'s order, and ``v / |v|`` in place."""
    nv = 0.0
    for q in range(vb.shape[0]):
        nv += vb[q] * vb[q]
    nv = np.sqrt(nv)
    if not np.isfinite(nv) or nv == 0.0:
        return nv, False
    for q in range(vb.shape[0]):
        vb[q] /= nv
    return nv, True


@njit(cache=True)
def chain_benettin(z, r, t0, h, n_steps, renorm_every, m, p, s, max_events):  # pragma: no cover
    """Chain variant of ``switched_benettin(chain_aug, chain_guards[_gte], ...)``.

    ``z`` (length 14: state, tangent) is updated in place; same arguments (without the guard
    count) and result ``(lambda, finite, r_end)``.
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
    tab = _tabs(p, r, y[6])
    acc = 0.0
    ok = True
    slope = 0.0
    for i in range(n_steps):
        t = t0 + i * h
        y1, v1, k1 = _rk47a(p, r, y, v, h, s + slope * (t - t0), slope, tab)
        tab, g1a, g1b = _tabs_guards(p, r, y1[0] - y1[1], y1[6])
        if g1a < 0.0 or g1b < 0.0:
            r, _, y1, v1 = _events7a(p, r, t, y, v, y1, v1, k1, g1a, g1b, h, t0, slope, s,
                                     max_events)
            tab = _tabs(p, r, y1[6])
        y = y1
        v = v1
        if (i + 1) % renorm_every == 0 or i == n_steps - 1:
            for q in range(7):
                vb[q] = v[q]
            nv, ok = _renorm(vb)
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


@njit(cache=True, inline="always")
def _tan3(p, K, v):  # pragma: no cover
    """Tangent part of ``spiral_bevel.sdof_aug``."""
    return v[1], -(K * v[0] + 2.0 * p[P_XI] * v[1]), 0.0


@njit(cache=True)
def _rk43a(p, r, y, v, h, sa, slope, tab1):  # pragma: no cover
    """:func:`_rk43` of the state ``y`` and tangent ``v``: returns ``(y_new, v_new, k1)``."""
    sm = sa + slope * 0.5 * h
    se = sa + slope * h
    hh = 0.5 * h
    k1 = _rhs3(p, r, sa, y, tab1)
    l1 = _tan3(p, tab1[2], v)
    z = _axpy3(y, hh, k1)
    tab2 = _tabs(p, r, z[2])
    k2 = _rhs3(p, r, sm, z, tab2)
    l2 = _tan3(p, tab2[2], _axpy3(v, hh, l1))
    z3 = _axpy3(y, hh, k2)
    tab3 = tab2
    if z3[2] != z[2]:
        tab3 = _tabs(p, r, z3[2])
    k3 = _rhs3(p, r, sm, z3, tab3)
    l3 = _tan3(p, tab3[2], _axpy3(v, hh, l2))
    z = _axpy3(y, h, k3)
    tab4 = _tabs(p, r, z[2])
    k4 = _rhs3(p, r, se, z, tab4)
    l4 = _tan3(p, tab4[2], _axpy3(v, h, l3))
    c = h / 6.0
    return _comb3(y, c, k1, k2, k3, k4), _comb3(v, c, l1, l2, l3, l4), k1


@njit(cache=True)
def _events3a(p, r, t, y, v, y1, v1, k1, g1a, g1b, h, t0, slope, s0,
              max_events):  # pragma: no cover
    """:func:`_events3` carrying the tangent vector: returns ``(r, events, y_end, v_end)``."""
    tc = t
    rem = h
    nev = 0
    while True:
        if not (g1a < 0.0 or g1b < 0.0) or nev >= max_events:
            return r, nev, y1, v1
        tab0, g0a, g0b = _tabs_guards(p, r, y[0], y[2])
        te = tc + rem
        f1 = _rhs3(p, r, s0 + slope * (te - t0), y1, _tabs(p, r, y1[2]))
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
                th = _illinois(p, r, k, gk0, gk1, rem, (y[0], 0.0), (k1[0], 0.0), y[2],
                               k1[2], (y1[0], 0.0), (f1[0], 0.0), y1[2], f1[2])
            if th < best:
                best = th
                kbest = k
        da, db = _dest(r)
        newr = da if kbest == 0 else db
        hh = best * rem
        if hh > 0.0:
            y, v, _ = _rk43a(p, r, y, v, hh, s0 + slope * (tc - t0), slope, tab0)
        tc += hh
        rem -= hh
        r = newr
        nev += 1
        if rem <= 1e-13 * h:
            return r, nev, y, v
        y1, v1, k1 = _rk43a(p, r, y, v, rem, s0 + slope * (tc - t0), slope, _tabs(p, r, y[2]))
        _, g1a, g1b = _tabs_guards(p, r, y1[0], y1[2])


@njit(cache=True)
def sdof_benettin(z, r, t0, h, n_steps, renorm_every, m, p, s, max_events):  # pragma: no cover
    """SDOF variant of ``switched_benettin(sdof_aug, sdof_guards[_gte], ...)`` (see :func:`chain_benettin`)."""
    nv = 0.0
    for q in range(m, 2 * m):
        nv += z[q] * z[q]
    nv = np.sqrt(nv)
    for q in range(m, 2 * m):
        z[q] /= nv
    y = (z[0], z[1], z[2])
    v = (z[3], z[4], z[5])
    vb = np.empty(3)
    tab = _tabs(p, r, y[2])
    acc = 0.0
    ok = True
    slope = 0.0
    for i in range(n_steps):
        t = t0 + i * h
        y1, v1, k1 = _rk43a(p, r, y, v, h, s + slope * (t - t0), slope, tab)
        tab, g1a, g1b = _tabs_guards(p, r, y1[0], y1[2])
        if g1a < 0.0 or g1b < 0.0:
            r, _, y1, v1 = _events3a(p, r, t, y, v, y1, v1, k1, g1a, g1b, h, t0, slope, s,
                                     max_events)
            tab = _tabs(p, r, y1[2])
        y = y1
        v = v1
        if (i + 1) % renorm_every == 0 or i == n_steps - 1:
            for q in range(3):
                vb[q] = v[q]
            nv, ok = _renorm(vb)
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

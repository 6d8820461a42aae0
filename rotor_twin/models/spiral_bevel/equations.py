"""The physics of the spiral bevel model (paper 003), written once, as scalar numba functions.

Nondimensional form of §2.1 (Eqs. 11-24): time ``tau = omega_n t`` (Eq. 27), displacements
along the line of action divided by the half backlash ``b``, ``p`` the packed parameter vector
of :meth:`~rotor_twin.models.spiral_bevel.params.SpiralBevelParams.packed`. States are tuples of
floats:

* SDOF, Eq. (28): ``y = (lam, lam', psi)``;
* chain, Eqs. (22)-(24): ``y = (y_p, y_g, y_m, y_p', y_g', y_m', psi)`` with the line-of-action
  coordinates ``y_i = a r_i q_i / b`` and the mesh deflection ``lam = y_p - y_g`` (Eq. 7).

``psi`` is the mesh phase (``psi' = Omega``, the nondimensional mesh frequency), ``r`` the contact
region (1 drive flank, 0 separated, -1 back flank: the pieces of the backlash function of
Eq. 9). The mesh stiffness ``K_m(psi)`` (Eq. 10) and the GTE ``e(psi)`` (Eq. 6) are the Fourier
series fitted to Table 11, tabulated at ``NT`` nodes per mesh period and interpolated by cubic
Hermite polynomials (:func:`tables`; error < 1e-9 of k0): one table lookup is about four times
cheaper than the sines and the harmonic sums.

Each right-hand side takes the tables already looked up at its stage (``tab = tables(p, r,
psi)``) so that a Runge-Kutta step can share them between stages at the same phase. The hot
pieces are ``inline="always"`` (inlined at numba-IR level: left to LLVM, calls that pass arrays
keep their reference-count updates and made a step 5-7x slower); the outputs, the single-guard
evaluation and the region destinations are ordinary compiled functions (called from the rare
paths; inlining everything into every kernel cost 33-49 s of cold compile per kernel).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from rotor_twin.models.spiral_bevel.params import (
    NT,
    P_ARG,
    P_ARP,
    P_B,
    P_CTG,
    P_CTGD,
    P_CTM,
    P_CTP,
    P_CTPD,
    P_GTE,
    P_K0,
    P_KTG,
    P_KTGD,
    P_KTM,
    P_KTP,
    P_KTPD,
    P_MUG,
    P_MUP,
    P_NG,
    P_NP,
    P_TAB,
    P_TEQ,
    P_TM,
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
)

_DPSI = 2.0 * math.pi / NT
_INV_DPSI = NT / (2.0 * math.pi)

# ----------------------------------------------------------------------------- mesh tables


@njit(cache=True, inline="always")
def cell(psi):  # pragma: no cover
    """Table cell of mesh phase ``psi``: node indices (i, i+1) mod NT and the fraction in [0, 1)."""
    u = psi * _INV_DPSI
    fl = math.floor(u)
    f = u - fl
    i = int(fl) & (NT - 1)
    return i, (i + 1) & (NT - 1), f


@njit(cache=True, inline="always")
def herm(p, row, drow, i, j, f):  # pragma: no cover
    """Cubic Hermite interpolation of table ``row`` (derivative table ``drow``) in a cell."""
    a = P_TAB + row * NT
    d = P_TAB + drow * NT
    f2 = f * f
    h01 = f2 * (3.0 - 2.0 * f)
    h10 = f * (1.0 - f) * (1.0 - f)
    h11 = f2 * (f - 1.0)
    return p[a + i] + h01 * (p[a + j] - p[a + i]) + _DPSI * (h10 * p[d + i] + h11 * p[d + j])


@njit(cache=True, inline="always")
def tables(p, r, psi):  # pragma: no cover
    """Mesh tables of region ``r`` at phase ``psi``: ``(e, de/dpsi, K)`` (Eqs. 6, 10, 21).

    ``e`` is the GTE of the flank that governs ``r`` (the drive flank when separated; 0 without
    GTE), ``K`` its stiffness ``K_m^F`` / ``K_m^R`` (0 when separated). One Hermite cell, three
    interpolations.
    """
    i, j, f = cell(psi)
    e = 0.0
    de = 0.0
    # (plain if-blocks: numba's conditional expressions here made the step ~7x slower)
    if r == -1:
        if p[P_GTE] > 0.0:
            e = herm(p, T_ER, T_DER, i, j, f)
            de = herm(p, T_DER, T_D2ER, i, j, f)
        K = herm(p, T_KR, T_DKR, i, j, f)
    else:
        if p[P_GTE] > 0.0:
            e = herm(p, T_EF, T_DEF, i, j, f)
            de = herm(p, T_DEF, T_D2EF, i, j, f)
        if r == 1:
            K = herm(p, T_KF, T_DKF, i, j, f)
        else:
            K = 0.0
    return e, de, K


@njit(cache=True, inline="always")
def gte(p, psi):  # pragma: no cover
    """Nondimensional GTE ``(e_F, e_R)`` of both flanks at mesh phase ``psi`` (Eq. 6; 0 if off)."""
    if p[P_GTE] <= 0.0:
        return 0.0, 0.0
    i, j, f = cell(psi)
    return herm(p, T_EF, T_DEF, i, j, f), herm(p, T_ER, T_DER, i, j, f)


# ----------------------------------------------------------------------------- contact regions


@njit(cache=True, inline="always")
def classify(lam, eF, eR):  # pragma: no cover
    """Contact region of deflection ``lam`` (Eq. 9): 1 drive flank, 0 separated, -1 back flank.

    1 if ``lam - e_F > 1``, -1 if ``lam - e_R < -1``, else 0.
    """
    if lam - eF > 1.0:
        return 1
    if lam - eR < -1.0:
        return -1
    return 0


@njit(cache=True, inline="always")
def tables_guards(p, r, lam, psi):  # pragma: no cover
    """:func:`tables` at ``psi`` plus the dead-zone guards of region ``r`` at deflection ``lam``.

    Returns ``(tables, g0, g1)``. The guards are positive while the state stays in ``r``
    (Eq. 20: the edges ``lam - e = +-1``; an unused guard is ``+1``): drive flank
    ``lam - e_F - 1``; separated ``1 - (lam - e_F)`` and ``lam - e_R + 1``; back flank
    ``-1 - (lam - e_R)``. Only the separated region needs a second GTE table (the coast flank's);
    the other regions' guard uses ``e`` of the tables.
    """
    i, j, f = cell(psi)
    e = 0.0
    de = 0.0
    if r == -1:
        if p[P_GTE] > 0.0:
            e = herm(p, T_ER, T_DER, i, j, f)
            de = herm(p, T_DER, T_D2ER, i, j, f)
        K = herm(p, T_KR, T_DKR, i, j, f)
        return (e, de, K), -1.0 - (lam - e), 1.0
    if p[P_GTE] > 0.0:
        e = herm(p, T_EF, T_DEF, i, j, f)
        de = herm(p, T_DEF, T_D2EF, i, j, f)
    if r == 1:
        K = herm(p, T_KF, T_DKF, i, j, f)
        return (e, de, K), lam - e - 1.0, 1.0
    eR = 0.0
    if p[P_GTE] > 0.0:
        eR = herm(p, T_ER, T_DER, i, j, f)
    return (e, de, 0.0), 1.0 - (lam - e), lam - eR + 1.0


@njit(cache=True)
def destinations(r):  # pragma: no cover
    """Regions entered through guard 0 and guard 1 of region ``r`` (see :func:`tables_guards`)."""
    if r == 1:
        return 0, 1
    if r == 0:
        return 1, -1
    return 0, -1


@njit(cache=True)
def guard(p, r, k, lam, psi):  # pragma: no cover
    """Guard ``k`` of region ``r`` alone (for the edge search)."""
    _, g0, g1 = tables_guards(p, r, lam, psi)
    if k == 0:
        return g0
    return g1


@njit(cache=True)
def region_sdof(y, p):  # pragma: no cover
    """Contact region of an SDOF state array: 1 drive flank, 0 separated, -1 back flank."""
    eF, eR = gte(p, y[2])
    return classify(y[0], eF, eR)


@njit(cache=True)
def region_chain(y, p):  # pragma: no cover
    """Contact region of a chain state array: 1 drive flank, 0 separated, -1 back flank."""
    eF, eR = gte(p, y[6])
    return classify(y[0] - y[1], eF, eR)


# ----------------------------------------------------------------------------- mesh force


@njit(cache=True, inline="always")
def force(p, r, tab, Om, lam, dlam):  # pragma: no cover
    """Nondimensional mesh force of region ``r`` (Eqs. 8, 9, 20, 21) from its tables ``tab``.

    Returns ``(F, x)``: ``F = K f(x) + 2 xi (lam' - e')`` with the deflection ``x = lam - e`` of
    the flank that governs ``r`` (the drive flank when separated), ``f`` the linear piece of the
    backlash function of region ``r`` and ``e' = Omega de/dpsi``.
    """
    e, de, K = tab
    ed = Om * de  # (0 without GTE)
    x = lam - e
    if r == -1:
        fel = K * (x + 1.0)
    elif r == 1:
        fel = K * (x - 1.0)
    else:
        fel = 0.0
    return fel + 2.0 * p[P_XI] * (dlam - ed), x


# ----------------------------------------------------------------------------- SDOF, Eq. (28)


@njit(cache=True, inline="always")
def rhs_sdof(p, r, s, y, tab):  # pragma: no cover
    """Eq. (28): ``lam'' + 2 xi (lam' - e') + K_m(tau) f(lam - e) = T_eq``; ``psi' = Omega``."""
    F, _ = force(p, r, tab, s, y[0], y[1])
    return y[1], p[P_TEQ] - F, s


@njit(cache=True, inline="always")
def tangent_sdof(p, K, v):  # pragma: no cover
    """Tangent dynamics of Eq. (28) (mesh stiffness ``K`` of the stage; phase not perturbed)."""
    return v[1], -(K * v[0] + 2.0 * p[P_XI] * v[1]), 0.0


@njit(cache=True)
def out_sdof(p, r, s, y, tab, row):  # pragma: no cover
    """SI outputs of the SDOF variant into ``row`` (see ``SpiralBevel.channels``)."""
    F, x = force(p, r, tab, s, y[0], y[1])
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
    # rigid rotation + vibratory split that conserves r_g I_p phi_p + r_p I_g theta_g
    row[8] = y[2] / Np + p[P_MUP] * b * y[0] / p[P_ARP]
    row[9] = s * w / Np + p[P_MUP] * b * w * y[1] / p[P_ARP]
    row[10] = y[2] / Ng - p[P_MUG] * b * y[0] / p[P_ARG]
    row[11] = s * w / Ng - p[P_MUG] * b * w * y[1] / p[P_ARG]


# ----------------------------------------------------------------------- chain, Eqs. (22)-(24)


@njit(cache=True, inline="always")
def rhs_chain(p, r, s, y, tab):  # pragma: no cover
    """Eqs. (22)-(24) in line-of-action coordinates (pinion, gear, motor; ``psi' = Omega``)."""
    F, _ = force(p, r, tab, s, y[0] - y[1], y[3] - y[4])
    return (y[3], y[4], y[5],
            -p[P_MUP] * F - p[P_KTP] * (y[0] - y[2]) - 2.0 * p[P_CTP] * (y[3] - y[5]),
            p[P_MUG] * F - p[P_KTG] * y[1] - 2.0 * p[P_CTG] * y[4],
            p[P_TM] + p[P_KTM] * (y[0] - y[2]) + 2.0 * p[P_CTM] * (y[3] - y[5]),
            s)


@njit(cache=True, inline="always")
def tangent_chain(p, K, v):  # pragma: no cover
    """Tangent dynamics of Eqs. (22)-(24) (mesh stiffness ``K`` of the stage; phase fixed)."""
    dF = K * (v[0] - v[1]) + 2.0 * p[P_XI] * (v[3] - v[4])
    return (v[3], v[4], v[5],
            -p[P_MUP] * dF - p[P_KTP] * (v[0] - v[2]) - 2.0 * p[P_CTP] * (v[3] - v[5]),
            p[P_MUG] * dF - p[P_KTG] * v[1] - 2.0 * p[P_CTG] * v[4],
            p[P_KTM] * (v[0] - v[2]) + 2.0 * p[P_CTM] * (v[3] - v[5]),
            0.0)


@njit(cache=True)
def out_chain(p, r, s, y, tab, row):  # pragma: no cover
    """SI outputs of the chain variant into ``row`` (see ``SpiralBevel.channels``)."""
    F, x = force(p, r, tab, s, y[0] - y[1], y[3] - y[4])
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


# ----------------------------------------------------------------------------- array adapters


@njit(cache=True)
def rhs_array(y, s, p, r):  # pragma: no cover
    """dy/dtau of a state array ``y`` (length 3: SDOF, 7: chain) in region ``r``, as an array."""
    out = np.empty(y.shape[0])
    if y.shape[0] == 3:
        d3 = rhs_sdof(p, r, s, (y[0], y[1], y[2]), tables(p, r, y[2]))
        for q in range(3):
            out[q] = d3[q]
    else:
        d7 = rhs_chain(p, r, s, (y[0], y[1], y[2], y[3], y[4], y[5], y[6]), tables(p, r, y[6]))
        for q in range(7):
            out[q] = d7[q]
    return out

"""The physics of the paper 002 gear pair, written once: eq. (11) per contact piece, its Jacobian
and the SI outputs, as scalar numba functions that the compiled kernels inline.

Eqs. (11)-(14) (dimensionless, ``x = x̄/b``, ``t = ω_n t̄``)::

    M U'' + C U' + K f(U) = F(t),   U = (x_d, x_p, x_r),   f = (f_d(x_d), f_p(x_p), f_r(x_r))

    M = [[1, 0, 0], [0, 1, 0], [-1, M32, 1]]        (M32 = 1 derived; the print shows 0)
    C = 2 [[ζ11, 0, ζ13], [0, ζ22, -ζ23], [0, 0, ζ33]],   ζ13 = k13 ζ33, ζ23 = k23 ζ33
    K = [[k11, 0, k13], [0, k22, -k23], [0, 0, 1]]
    F = (-F_d, F_p, F_Ro) - (0, 0, F_i ω²) sin(ω t + ψ_i) + (0, 0, F_o) sin(ω t + ψ_o)   (13)
    f_j(x) = x - β_j (x > β_j), 0 (|x| <= β_j), x + β_j (x < -β_j),   β_j = b_j/b      (12)

The state is ``u = (x_d, x_p, x_r, x_d', x_p', x_r', φ)`` with the mesh phase φ (φ' = ω). The
*piece* ``mode = (m_d, m_p, m_r)`` (-1/0/+1: below, inside, above each clearance) selects the
linear branch of each dead zone (``rotor_twin.models.piecewise.backlash_piece``), so that an
edge-locating integrator sees a smooth field within a step. The switching variables are the
positions ``POS`` with velocities ``VEL``.
"""
from __future__ import annotations

import math

from numba import njit

from rotor_twin.models.gear_pair.params import (
    BD,
    BP,
    BR,
    FI,
    FO,
    GD,
    GP,
    K11,
    K22,
    MD,
    ME,
    MP,
    WN,
    Z11,
    Z22,
    Z33,
    ZD,
    ZP,
    B,
)
from rotor_twin.models.piecewise import backlash, backlash_piece, backlash_region

__all__ = ["N_OUT", "N_STATE", "POS", "VEL", "coefficients", "field", "outputs", "tangent"]

N_STATE = 7
"""Length of the state vector (x_d, x_p, x_r, x_d', x_p', x_r', φ)."""
N_OUT = 19
"""Columns of an output row (GearPair.channels)."""
POS = (0, 1, 2)
"""State indices of the switching positions x_d, x_p, x_r."""
VEL = (3, 4, 5)
"""State indices of their velocities."""


@njit(inline="always")
def coefficients(p):  # pragma: no cover
    """(c, fo): the 18 coefficients of eq. (11) from the packed ``p`` and whether F_o != 0."""
    c = (p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7], p[8], p[9], p[10], p[11], p[12],
         p[13], p[14], p[15], p[16], p[17])
    return c, p[FO] != 0.0


@njit(inline="always")
def field(u, sn, s, mode, c, fo):  # pragma: no cover
    """Eq. (11) of the piece ``mode`` as a first-order system: u' at speed ``s`` = ω.

    ``sn`` = sin(φ + ψ_i), the STE phase term of eq. (13), is computed by the caller (the
    kernels share it between RKB5 stages at the same phase, or rotate it); ``c``, ``fo`` from
    :func:`coefficients`. With F_o = 0 the load-fluctuation term F_o sin(φ + ψ_o) is a signed
    zero and is skipped (adding ±0 changes no non-zero sum). The x_r'' row is the third line of
    eq. (11) solved for x_r'' with M32 (reconstruction R4 of docs/models/gear_pair.md)::

        x_d'' = -F_d - 2 ζ11 x_d' - 2 ζ13 x_r' - k11 f_d - k13 f_r
        x_p'' =  F_p - 2 ζ22 x_p' + 2 ζ23 x_r' - k22 f_p + k23 f_r
        x_r'' =  F_Ro + exc - 2 ζ33 x_r' - f_r + x_d'' - M32 x_p''
    """
    (k11, k22, k13, k23, z11, z22, z33, fi, fd_, fp_, fro, fo_, psi_i, psi_o, bd, bp, br,
     m32) = c
    x0, x1, x2, v0, v1, v2, phi = u
    fd = backlash_piece(x0, bd, mode[0])
    fp = backlash_piece(x1, bp, mode[1])
    fr = backlash_piece(x2, br, mode[2])
    exc = -fi * s * s * sn
    if fo:
        exc = exc + fo_ * math.sin(phi + psi_o)
    ad = -fd_ - 2.0 * z11 * v0 - 2.0 * k13 * z33 * v2 - k11 * fd - k13 * fr
    ap = fp_ - 2.0 * z22 * v1 + 2.0 * k23 * z33 * v2 - k22 * fp + k23 * fr
    return v0, v1, v2, ad, ap, fro + exc - 2.0 * z33 * v2 - fr + ad - m32 * ap, s


@njit(inline="always")
def jacobian(mode, c):  # pragma: no cover
    """Non-zero entries of ∂u'/∂u of :func:`field` for the piece ``mode`` (constant per piece).

    Returns ``(J30, J32, J33, J35, J41, J42, J44, J45, J50, ..., J55)`` (row, column of the
    7 x 7 matrix); rows 0-2 are the identity on the velocities. The phase φ is a clock, not a
    dynamical direction: its row and column are zero, so the tangent lives in (x, x').
    """
    (k11, k22, k13, k23, z11, z22, z33, fi, fd_, fp_, fro, fo_, psi_i, psi_o, bd, bp, br,
     m32) = c
    ad = abs(mode[0]) * 1.0
    ap = abs(mode[1]) * 1.0
    ar = abs(mode[2]) * 1.0
    j30 = -k11 * ad
    j32 = -k13 * ar
    j33 = -2.0 * z11
    j35 = -2.0 * k13 * z33
    j41 = -k22 * ap
    j42 = k23 * ar
    j44 = -2.0 * z22
    j45 = 2.0 * k23 * z33
    # row of x_r'' = ... - f_r - 2ζ33 x_r' + x_d'' - M32 x_p''
    j50 = j30 - m32 * 0.0
    j51 = 0.0 - m32 * j41
    j52 = j32 - m32 * j42 - ar
    j53 = j33 - m32 * 0.0
    j54 = 0.0 - m32 * j44
    j55 = j35 - m32 * j45 - 2.0 * z33
    return j30, j32, j33, j35, j41, j42, j44, j45, j50, j51, j52, j53, j54, j55


@njit(inline="always")
def tangent(v, mode, c):  # pragma: no cover
    """Tangent dynamics J v of the piece ``mode`` (row sums in column order)."""
    j30, j32, j33, j35, j41, j42, j44, j45, j50, j51, j52, j53, j54, j55 = jacobian(mode, c)
    v0, v1, v2, v3, v4, v5, _ = v
    return (v3, v4, v5, j30 * v0 + j32 * v2 + j33 * v3 + j35 * v5,
            j41 * v1 + j42 * v2 + j44 * v4 + j45 * v5,
            j50 * v0 + j51 * v1 + j52 * v2 + j53 * v3 + j54 * v4 + j55 * v5, 0.0)


@njit(inline="always")
def outputs(Y, i, st, s, S, C, p):  # pragma: no cover
    """Row ``i`` of ``Y``: the SI outputs of the state ``st`` at speed ``s`` (GearPair.channels).

    (S, C) = (sin, cos)(φ + ψ_i), computed by the caller. Positions x̄ = b x, velocities
    b ω_n x', bearing forces k f + c x' (eq. 4), the mesh force k_r f_r + c_r x̄_r' (eqs. 4-5),
    the contact regions, the STE of the printed eq. (13), ē = -ē0 sin(φ + ψ_i) (so that
    -ē'' = -F_i ω² sin), and the gear angles: the nominal rotation φ/z plus the split of the
    relative rotation x̄_R = x̄_r - x̄_d + x̄_p + ē (eq. 3) by the torque balance.
    """
    b = p[B]
    wn = p[WN]
    xd, xp, xr, vd, vp, vr, phi = st
    fs = wn * wn * b  # force scale per unit mass
    Y[i, 0] = xd * b
    Y[i, 1] = xp * b
    Y[i, 2] = vd * b * wn
    Y[i, 3] = vp * b * wn
    Y[i, 4] = p[MD] * fs * (p[K11] * backlash(xd, p[BD]) + 2.0 * p[Z11] * vd)
    Y[i, 5] = p[MP] * fs * (p[K22] * backlash(xp, p[BP]) + 2.0 * p[Z22] * vp)
    Y[i, 6] = xr * b
    Y[i, 7] = vr * b * wn
    Y[i, 8] = p[ME] * fs * (backlash(xr, p[BR]) + 2.0 * p[Z33] * vr)
    Y[i, 9] = backlash_region(xr, p[BR])
    Y[i, 10] = backlash_region(xd, p[BD])
    Y[i, 11] = backlash_region(xp, p[BP])
    e = -p[FI] * S
    de = -p[FI] * s * C
    Y[i, 12] = e * b
    xR = (xr - xd + xp + e) * b
    vR = (vr - vd + vp + de) * b * wn
    Y[i, 13] = phi / p[ZD] + p[GD] * xR
    Y[i, 14] = s * wn / p[ZD] + p[GD] * vR
    Y[i, 15] = phi / p[ZP] - p[GP] * xR
    Y[i, 16] = s * wn / p[ZP] - p[GP] * vR
    Y[i, 17] = phi
    Y[i, 18] = s * wn

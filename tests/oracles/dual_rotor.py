"""Reference implementations of the dual rotor's reduced Eq. (1) (Chen, Hou et al. 2024).

Written element by element, independently of the fused layout of
``rotor_twin.models.dual_rotor.equations``: the Hertz bearing with the ball angles by rotation
recurrence (``hertz_force``, ``hertz_force_jac``, ``hertz_force_dtheta``) and in numpy
(``hertz_force_numpy``), and the right-hand side, outputs and Jacobian ``dr_rhs``, ``dr_out``,
``dr_jac`` on the flat vector ``DualRotor.packed()`` (slots ``H_*`` of
``rotor_twin.models.dual_rotor.params``) for the array-form ``rk4_block`` / ``benettin`` of
``oracles.rk4``.

    q'' = Φᵀ f_g + Φᵀ f_u(θ₁, θ₂, s, s') − Tᵀ F(T q, θ_c) − K_r q − (C_r + s G_L + λ s G_H) q'

    δ_j = Δx cos θ_j + Δy sin θ_j − δ₀,    θ_j = θ_c + 2π (j−1)/N_b,
    F = C_b Σ_j H(δ_j) δ_j^n (cos θ_j, sin θ_j).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from rotor_twin.models.dual_rotor.params import (
    H_ACC,
    H_CAGE,
    H_CB,
    H_D0,
    H_LAM,
    H_N,
    H_NB,
    H_NLIN,
    H_OC,
    H_OFG,
    H_OGH,
    H_OGL,
    H_OK,
    H_OR,
    H_OT,
    H_OUHX,
    H_OUHY,
    H_OULX,
    H_OULY,
    H_PH,
    H_PL,
    H_R,
    H_UH,
    H_UL,
)

__all__ = ["H_ACC", "dr_jac", "dr_out", "dr_rhs", "hertz_force", "hertz_force_dtheta",
           "hertz_force_jac", "hertz_force_numpy"]

@njit(cache=True)
def hertz_force(dx: float, dy: float, theta_c: float, Cb: float, n_exp: float,
                delta0: float, Nb: int, out: np.ndarray) -> int:  # pragma: no cover
    """Write (F_x, F_y) into ``out[0:2]``; return the number of balls in contact."""
    fx = 0.0
    fy = 0.0
    nc = 0
    dth = 2.0 * math.pi / Nb
    cd = math.cos(dth)
    sd = math.sin(dth)
    c = math.cos(theta_c)
    s = math.sin(theta_c)
    for j in range(Nb):
        if j > 0:  # rotate (c, s) by 2π/N_b (no trig in the loop)
            c, s = c * cd - s * sd, s * cd + c * sd
        d = dx * c + dy * s - delta0
        if d > 0.0:
            f = Cb * d**n_exp
            fx += f * c
            fy += f * s
            nc += 1
    out[0] = fx
    out[1] = fy
    return nc


@njit(cache=True)
def hertz_force_jac(dx: float, dy: float, theta_c: float, Cb: float, n_exp: float,
                    delta0: float, Nb: int, out: np.ndarray,
                    J: np.ndarray) -> int:  # pragma: no cover
    """Force as :func:`hertz_force` and its 2x2 derivative ∂F/∂Δ into ``J``."""
    fx = 0.0
    fy = 0.0
    jxx = 0.0
    jxy = 0.0
    jyy = 0.0
    nc = 0
    dth = 2.0 * math.pi / Nb
    cd = math.cos(dth)
    sd = math.sin(dth)
    c = math.cos(theta_c)
    s = math.sin(theta_c)
    for j in range(Nb):
        if j > 0:
            c, s = c * cd - s * sd, s * cd + c * sd
        d = dx * c + dy * s - delta0
        if d > 0.0:
            dn1 = d**(n_exp - 1.0)
            f = Cb * dn1 * d
            fx += f * c
            fy += f * s
            kk = Cb * n_exp * dn1
            jxx += kk * c * c
            jxy += kk * c * s
            jyy += kk * s * s
            nc += 1
    out[0] = fx
    out[1] = fy
    J[0, 0] = jxx
    J[0, 1] = jxy
    J[1, 0] = jxy
    J[1, 1] = jyy
    return nc


@njit(cache=True)
def hertz_force_dtheta(dx: float, dy: float, theta_c: float, Cb: float, n_exp: float,
                       delta0: float, Nb: int, out: np.ndarray) -> None:  # pragma: no cover
    """∂(F_x, F_y)/∂θ_c into ``out[0:2]`` (tangent dynamics with respect to the cage angle)."""
    gx = 0.0
    gy = 0.0
    dth = 2.0 * math.pi / Nb
    cd = math.cos(dth)
    sd = math.sin(dth)
    c = math.cos(theta_c)
    s = math.sin(theta_c)
    for j in range(Nb):
        if j > 0:
            c, s = c * cd - s * sd, s * cd + c * sd
        d = dx * c + dy * s - delta0
        if d > 0.0:
            dn1 = d**(n_exp - 1.0)
            dd = -dx * s + dy * c
            a = Cb * n_exp * dn1 * dd
            f = Cb * dn1 * d
            gx += a * c - f * s
            gy += a * s + f * c
    out[0] = gx
    out[1] = gy


def hertz_force_numpy(dx, dy, theta_c, Cb: float, n_exp: float, delta0: float, Nb: int):
    """Vectorised (numpy) reference of :func:`hertz_force`; returns (F_x, F_y)."""
    dx = np.asarray(dx, dtype=float)
    dy = np.asarray(dy, dtype=float)
    th = np.asarray(theta_c, dtype=float)[..., None] + 2 * np.pi * np.arange(Nb) / Nb
    c, s = np.cos(th), np.sin(th)
    d = dx[..., None] * c + dy[..., None] * s - delta0
    f = Cb * np.where(d > 0, np.maximum(d, 0.0) ** n_exp, 0.0)
    return (f * c).sum(-1), (f * s).sum(-1)


@njit(cache=True)
def _unbalance(th, phi, U, s, acc, out):  # pragma: no cover
    a = th + phi
    c = math.cos(a)
    sn = math.sin(a)
    out[0] = U * (s * s * c - acc * sn)
    out[1] = U * (s * s * sn + acc * c)


@njit(cache=True)
def dr_rhs(t, y, s, p, dy):  # pragma: no cover
    """dy/dt of the reduced model (see the module docstring)."""
    r = int(p[H_R])
    lam = p[H_LAM]
    w2 = lam * s
    oK, oC, oGL, oGH = int(p[H_OK]), int(p[H_OC]), int(p[H_OGL]), int(p[H_OGH])
    oFG, oT = int(p[H_OFG]), int(p[H_OT])
    oULx, oULy, oUHx, oUHy = int(p[H_OULX]), int(p[H_OULY]), int(p[H_OUHX]), int(p[H_OUHY])
    dx = 0.0
    dyy = 0.0
    for k in range(r):
        dx += p[oT + k] * y[k]
        dyy += p[oT + r + k] * y[k]
    F = np.empty(2)
    hertz_force(dx, dyy, y[2 * r + 2], p[H_CB], p[H_N], p[H_D0], int(p[H_NB]), F)
    fl = np.empty(2)
    fh = np.empty(2)
    acc = p[H_ACC]
    _unbalance(y[2 * r], p[H_PL], p[H_UL], s, acc, fl)
    _unbalance(y[2 * r + 1], p[H_PH], p[H_UH], w2, lam * acc, fh)
    for i in range(r):
        a = (p[oFG + i] + fl[0] * p[oULx + i] + fl[1] * p[oULy + i] + fh[0] * p[oUHx + i]
             + fh[1] * p[oUHy + i] - p[oT + i] * F[0] - p[oT + r + i] * F[1])
        row = i * r
        for k in range(r):
            a -= p[oK + row + k] * y[k] + (p[oC + row + k] + s * p[oGL + row + k]
                                           + w2 * p[oGH + row + k]) * y[r + k]
        dy[i] = y[r + i]
        dy[r + i] = a
    dy[2 * r] = s
    dy[2 * r + 1] = w2
    dy[2 * r + 2] = p[H_CAGE] * s


@njit(cache=True)
def dr_out(t, y, s, p, row):  # pragma: no cover
    """One output row: linear outputs R·(q, q'), then the bearing force, angles and speeds."""
    r = int(p[H_R])
    nl = int(p[H_NLIN])
    oR, oT = int(p[H_OR]), int(p[H_OT])
    m2 = 2 * r
    for i in range(nl):
        acc = 0.0
        base = oR + i * m2
        for k in range(m2):
            acc += p[base + k] * y[k]
        row[i] = acc
    dx = 0.0
    dyy = 0.0
    for k in range(r):
        dx += p[oT + k] * y[k]
        dyy += p[oT + r + k] * y[k]
    F = np.empty(2)
    nc = hertz_force(dx, dyy, y[2 * r + 2], p[H_CB], p[H_N], p[H_D0], int(p[H_NB]), F)
    row[nl] = F[0]
    row[nl + 1] = F[1]
    row[nl + 2] = nc
    row[nl + 3] = y[2 * r]
    row[nl + 4] = y[2 * r + 1]
    row[nl + 5] = y[2 * r + 2]
    row[nl + 6] = s
    row[nl + 7] = p[H_LAM] * s


@njit(cache=True)
def dr_jac(t, y, s, p, J):  # pragma: no cover
    """Jacobian ∂f/∂y of :func:`dr_rhs` (analytic, Hertz tangent stiffness included)."""
    r = int(p[H_R])
    lam = p[H_LAM]
    w2 = lam * s
    oK, oC, oGL, oGH = int(p[H_OK]), int(p[H_OC]), int(p[H_OGL]), int(p[H_OGH])
    oT = int(p[H_OT])
    oULx, oULy, oUHx, oUHy = int(p[H_OULX]), int(p[H_OULY]), int(p[H_OUHX]), int(p[H_OUHY])
    J[:, :] = 0.0
    dx = 0.0
    dyy = 0.0
    for k in range(r):
        dx += p[oT + k] * y[k]
        dyy += p[oT + r + k] * y[k]
    F = np.empty(2)
    Jb = np.empty((2, 2))
    hertz_force_jac(dx, dyy, y[2 * r + 2], p[H_CB], p[H_N], p[H_D0], int(p[H_NB]), F, Jb)
    Fth = np.empty(2)
    hertz_force_dtheta(dx, dyy, y[2 * r + 2], p[H_CB], p[H_N], p[H_D0], int(p[H_NB]), Fth)
    acc = p[H_ACC]
    # d(unbalance)/dθ: rotate by +90°
    a1 = y[2 * r] + p[H_PL]
    a2 = y[2 * r + 1] + p[H_PH]
    UL = p[H_UL]
    UH = p[H_UH]
    dflx = UL * (-s * s * math.sin(a1) - acc * math.cos(a1))
    dfly = UL * (s * s * math.cos(a1) - acc * math.sin(a1))
    dfhx = UH * (-w2 * w2 * math.sin(a2) - lam * acc * math.cos(a2))
    dfhy = UH * (w2 * w2 * math.cos(a2) - lam * acc * math.sin(a2))
    for i in range(r):
        J[i, r + i] = 1.0
        ti0 = p[oT + i]
        ti1 = p[oT + r + i]
        g0 = ti0 * Jb[0, 0] + ti1 * Jb[1, 0]
        g1 = ti0 * Jb[0, 1] + ti1 * Jb[1, 1]
        row = i * r
        for k in range(r):
            J[r + i, k] = -p[oK + row + k] - g0 * p[oT + k] - g1 * p[oT + r + k]
            J[r + i, r + k] = -(p[oC + row + k] + s * p[oGL + row + k] + w2 * p[oGH + row + k])
        J[r + i, 2 * r] = dflx * p[oULx + i] + dfly * p[oULy + i]
        J[r + i, 2 * r + 1] = dfhx * p[oUHx + i] + dfhy * p[oUHy + i]
        J[r + i, 2 * r + 2] = -(ti0 * Fth[0] + ti1 * Fth[1])

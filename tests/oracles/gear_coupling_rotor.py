"""Reference implementations of the gear-coupling rotor's eq. (1) (Brommundt 2004).

Written independently of the scalar functions of ``rotor_twin.models.gear_coupling_rotor.equations``
(the form the model's kernels were first written in): the right-hand side ``gc_rhs``, the
Jacobian ``gc_jac``, the output row ``gc_out`` and the step cap ``gc_hcap`` on arrays, on the
packed vector ``GearCouplingRotor.packed()`` (indices ``I_*`` of
``rotor_twin.models.gear_coupling_rotor.params``), for the array-form integrators of
``oracles.rk4`` and ``oracles.rk4_capped``; and ``rhs_numpy``, eq. (1) in numpy on the
parameters themselves (not the packed vector).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from rotor_twin.models.gear_coupling_rotor.params import (
    I_AF,
    I_AX,
    I_AY,
    I_CS,
    I_DX,
    I_DY,
    I_EU,
    I_F0,
    I_G,
    I_HM,
    I_KX,
    I_KY,
    I_M,
    I_MU,
    I_VS,
    I_W,
    GearCouplingParams,
)

__all__ = ["gc_hcap", "gc_jac", "gc_out", "gc_rhs", "rhs_numpy"]


@njit(cache=True)
def _friction_gain(v, vs):  # pragma: no cover
    """tanh(v/v*)/v with its v -> 0 limit 1/v*."""
    z = v / vs
    if z < 1e-4:
        return (1.0 - z * z / 3.0) / vs
    return math.tanh(z) / v


@njit(cache=True)
def gc_rhs(t, y, s, p, dy):  # pragma: no cover
    """Eq. (1) as a first-order system, state (x, y, x', y', Φ), speed s = Ω."""
    x, yy, xd, yd, phi = y[0], y[1], y[2], y[3], y[4]
    w1 = xd + s * yy
    w2 = yd - s * x
    v = math.sqrt(w1 * w1 + w2 * w2)
    c = p[I_F0] * _friction_gain(v, p[I_VS])
    fu = p[I_EU] * p[I_MU] * s * s
    inv_m = 1.0 / p[I_M]
    dy[0] = xd
    dy[1] = yd
    dy[2] = (fu * math.cos(phi) - p[I_DX] * xd - s * p[I_G] * yd - p[I_KX] * (x - p[I_AX])
             - c * w1) * inv_m
    dy[3] = (fu * math.sin(phi) - p[I_W] - p[I_DY] * yd + s * p[I_G] * xd - p[I_KY] * (yy - p[I_AY])
             - c * w2) * inv_m
    dy[4] = s


@njit(cache=True)
def gc_jac(t, y, s, p, J):  # pragma: no cover
    """Analytic Jacobian ∂f/∂(x, y, x', y', Φ) of eq. (1) (structure of eqs. (12), (20))."""
    x, yy, xd, yd, phi = y[0], y[1], y[2], y[3], y[4]
    w1 = xd + s * yy
    w2 = yd - s * x
    v = math.sqrt(w1 * w1 + w2 * w2)
    vs = p[I_VS]
    z = v / vs
    F0 = p[I_F0]
    if z < 1e-3:
        gain = (1.0 - z * z / 3.0) / vs
        dgain = (-2.0 / 3.0 + 8.0 * z * z / 15.0) / (vs * vs * vs)  # g'(v)/v
    else:
        th = math.tanh(z)
        gain = th / v
        dgain = (1.0 - th * th) / (vs * v * v) - th / (v * v * v)
    # J_w = ∂F_f/∂w = F0 (g I + (g'/v) w wᵀ)
    a11 = F0 * (gain + dgain * w1 * w1)
    a12 = F0 * dgain * w1 * w2
    a22 = F0 * (gain + dgain * w2 * w2)
    inv_m = 1.0 / p[I_M]
    fu = p[I_EU] * p[I_MU] * s * s
    for i in range(5):
        for j in range(5):
            J[i, j] = 0.0
    J[0, 2] = 1.0
    J[1, 3] = 1.0
    # ∂w/∂(x, y, x', y') = [[0, Ω, 1, 0], [-Ω, 0, 0, 1]]
    J[2, 0] = (-p[I_KX] + a12 * s) * inv_m
    J[2, 1] = (-a11 * s) * inv_m
    J[2, 2] = (-p[I_DX] - a11) * inv_m
    J[2, 3] = (-s * p[I_G] - a12) * inv_m
    J[2, 4] = -fu * math.sin(phi) * inv_m
    J[3, 0] = (a22 * s) * inv_m
    J[3, 1] = (-p[I_KY] - a12 * s) * inv_m
    J[3, 2] = (s * p[I_G] - a12) * inv_m
    J[3, 3] = (-p[I_DY] - a22) * inv_m
    J[3, 4] = fu * math.cos(phi) * inv_m


@njit(cache=True)
def gc_hcap(t, y, s, p, dy):  # pragma: no cover
    """Largest stable RK4 step at state y: h_cap/λ_loc of the friction (for ``rk4_block_capped``).

    The friction Jacobian J_w = F0 (g I + (g'/v) w wᵀ) has the rates F0 tanh(z)/(m v)
    across and F0 sech²(z)/(m v*) along w (z = v/v*), both ≤ F0/(m v*). They are evaluated at
    the pessimistic v_eff = v - |dw/dt| h_max, so that a step cannot run into sticking unseen.
    """
    w1 = y[2] + s * y[1]
    w2 = y[3] - s * y[0]
    v = math.sqrt(w1 * w1 + w2 * w2)
    a1 = dy[2] + s * dy[1]
    a2 = dy[3] - s * dy[0]
    v_eff = v - math.sqrt(a1 * a1 + a2 * a2) * p[I_HM]
    if v_eff < 0.0:
        v_eff = 0.0
    vs = p[I_VS]
    z = v_eff / vs
    th = math.tanh(z)
    lam_par = (1.0 - th * th) / vs
    lam_perp = _friction_gain(v_eff, vs)
    lam = p[I_F0] * max(lam_par, lam_perp) / p[I_M] + max(p[I_DX], p[I_DY]) / p[I_M]
    return p[I_CS] / lam


@njit(cache=True)
def gc_out(t, y, s, p, row):  # pragma: no cover
    """One output row in SI (see GearCouplingRotor.channels)."""
    x, yy, xd, yd = y[0], y[1], y[2], y[3]
    w1 = xd + s * yy
    w2 = yd - s * x
    v = math.sqrt(w1 * w1 + w2 * w2)
    c = p[I_F0] * _friction_gain(v, p[I_VS])
    row[0] = x
    row[1] = yy
    row[2] = xd
    row[3] = yd
    row[4] = -p[I_KX] * (x - p[I_AX]) - p[I_DX] * xd
    row[5] = -p[I_KY] * (yy - p[I_AY]) - p[I_DY] * yd
    row[6] = -c * w1
    row[7] = -c * w2
    row[8] = v
    row[9] = y[4]
    row[10] = s
    row[11] = c * v * v  # friction power |F_f| v
    row[12] = math.sqrt(x * x + yy * yy) * p[I_AF]  # coupling misalignment angle


def rhs_numpy(params: GearCouplingParams, t: float, y: np.ndarray,
              speed: float | None = None) -> np.ndarray:
    """Pure-numpy eq. (1), state columns (5,) or (5, k); speed defaults to the nominal Ω."""
    P = params
    s = P.Omega if speed is None else speed
    y = np.asarray(y, dtype=float)
    x, yy, xd, yd, phi = y[0], y[1], y[2], y[3], y[4]
    w1 = xd + s * yy
    w2 = yd - s * x
    v = np.hypot(w1, w2)
    z = v / P.v_star
    with np.errstate(invalid="ignore", divide="ignore"):
        gain = np.where(z < 1e-4, (1.0 - z * z / 3.0) / P.v_star, np.tanh(z) / v)
    c = P.M_F / P.l2 * gain
    fu = P.e_U * P.m_u * s * s
    ddx = (fu * np.cos(phi) - P.d_x * xd - s * P.G * yd - P.k_x * (x - P.a_x) - c * w1) / P.m
    ddy = (fu * np.sin(phi) - P.W - P.d_y * yd + s * P.G * xd - P.k_y * (yy - P.a_y)
           - c * w2) / P.m
    return np.stack([xd, yd, ddx, ddy, np.full_like(xd, s)])

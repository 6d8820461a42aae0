"""Eq. (1) of Brommundt (2004), written once: right-hand side, tangent dynamics, step cap, outputs.

E. Brommundt, "High-Order Sub-Harmonic Synchronisation in a Rotor System with a Gear Coupling",
Technische Mechanik 24 (2004) 242-253. Equation of motion (1), in SI::

    m x'' + d_x x' + Ω (J_p/l2²) y' + k_x (x - a_x) + (M_F/l2) tanh(v/v*) (x' + Ω y)/v
        = e_U m_u Ω² cos Φ
    m y'' + d_y y' - Ω (J_p/l2²) x' + k_y (y - a_y) + (M_F/l2) tanh(v/v*) (y' - Ω x)/v
        = e_U m_u Ω² sin Φ - W
    v² = (x' + Ω y)² + (y' - Ω x)²,        Φ' = Ω

with (x, y) the displacement of bearing B and the derived constants of eq. (A.1) (see
:mod:`.params`). The state is ``(x, y, x', y', Φ)``. The physics are the scalar
``inline="always"`` functions of this module: :func:`accelerations` and the first-order form
:func:`f`, :func:`tangent` (with J·u), :func:`step_cap` and :func:`outputs`. They take the
constants as the tuple that :func:`constants` unpacks from the packed vector ``p`` once per
block; the compiled kernels of :mod:`.kernel` inline them. :func:`gc_rhs`, :func:`gc_jac` and
:func:`gc_out` are thin array adapters over the same functions, in the first-class form of
:mod:`rotor_twin.integrate.shooting` (``rhs(t, y, s, p, dydt)``, ``jac(t, y, s, p, J)``,
``out(t, y, s, p, row)``), for the shooting studies and the stationary solution.

The unbalance force uses Ω² only (the paper's Ω is constant; the tangential term e_U m_u Ω'
is neglected during speed ramps, it is < 1e-3 of Ω² for any realistic run-up).
"""
from __future__ import annotations

import math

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
)

__all__ = ["N_OUT", "accelerations", "cap_constants", "constants", "f", "friction_gain", "gc_jac",
           "gc_out", "gc_rhs", "jacobian_rows", "outputs", "pessimistic_slip", "safe_slip", "slip",
           "step_cap", "tangent"]

N_OUT = 13
"""Number of output channels (:func:`outputs`, ``GearCouplingRotor.channels``)."""


# ------------------------------------------------------------------------------- constants


@njit(inline="always")
def constants(p):  # pragma: no cover
    """The constants of eq. (1) from the packed vector ``p``, as the tuple ``q`` the scalar
    functions take: ``(e_U m_u, 1/m, d_x, d_y, J_p/l2², k_x, k_y, a_x, a_y, W, M_F/l2, v*)``."""
    return (p[I_EU] * p[I_MU], 1.0 / p[I_M], p[I_DX], p[I_DY], p[I_G], p[I_KX], p[I_KY],
            p[I_AX], p[I_AY], p[I_W], p[I_F0], p[I_VS])


@njit(inline="always")
def cap_constants(p):  # pragma: no cover
    """The constants of :func:`step_cap`: ``(M_F/l2, v*, m, max(d_x, d_y)/m, h_cap, h_max)``."""
    return (p[I_F0], p[I_VS], p[I_M], max(p[I_DX], p[I_DY]) / p[I_M], p[I_CS], p[I_HM])


# ---------------------------------------------------------------------- friction of eq. (1)


@njit(inline="always")
def slip(x, yy, xd, yd, s):  # pragma: no cover
    """Velocity w = (x' + Ω y, y' - Ω x) of B in the co-rotating frame and its modulus v (1)."""
    w1 = xd + s * yy
    w2 = yd - s * x
    return w1, w2, math.sqrt(w1 * w1 + w2 * w2)


@njit(inline="always")
def _series_gain(z, vs):  # pragma: no cover
    """g(v) = tanh(v/v*)/v for z = v/v* -> 0: (1 - z²/3)/v*."""
    return (1.0 - z * z / 3.0) / vs


@njit(inline="always")
def _series_dgain(z, vs):  # pragma: no cover
    """g'(v)/v for z = v/v* -> 0: (-2/3 + 8 z²/15)/v*³."""
    return (-2.0 / 3.0 + 8.0 * z * z / 15.0) / (vs * vs * vs)


@njit(inline="always")
def _dgain(th, v, vs):  # pragma: no cover
    """g'(v)/v = sech²(z)/(v* v²) - tanh(z)/v³, with th = tanh(z), z = v/v*."""
    return (1.0 - th * th) / (vs * v * v) - th / (v * v * v)


@njit(inline="always")
def friction_gain(v, vs):  # pragma: no cover
    """The friction gain g(v) = tanh(v/v*)/v of eq. (1), its series below v/v* = 1e-4."""
    z = v / vs
    if z < 1e-4:
        return _series_gain(z, vs)
    return math.tanh(z) / v


@njit(inline="always")
def _jacobian_gains(v, vs):  # pragma: no cover
    """(g, g'/v) for the Jacobian, the series below z = v/v* = 1e-3."""
    z = v / vs
    if z < 1e-3:
        return _series_gain(z, vs), _series_dgain(z, vs)
    th = math.tanh(z)
    return th / v, _dgain(th, v, vs)


@njit(inline="always")
def _tangent_gains(v, vs):  # pragma: no cover
    """(g of the right-hand side, g and g'/v of the Jacobian) from one tanh.

    The right-hand side switches to the series below z = 1e-4 (:func:`friction_gain`), the
    Jacobian below 1e-3 (:func:`_jacobian_gains`): both switches are kept.
    """
    z = v / vs
    if z < 1e-3:
        gj = _series_gain(z, vs)
        dg = _series_dgain(z, vs)
        if z < 1e-4:
            gr = gj
        else:
            gr = math.tanh(z) / v
    else:
        th = math.tanh(z)
        gr = th / v
        gj = gr
        dg = _dgain(th, v, vs)
    return gr, gj, dg


# ------------------------------------------------------------------------ right-hand side


@njit(inline="always")
def _accel(x, yy, xd, yd, cphi, sphi, s, c, w1, w2, q):  # pragma: no cover
    """(x'', y'') of eq. (1) for the friction coefficient c = (M_F/l2) g(v) and slip w."""
    fu0, inv_m, dx, dy, G, kx, ky, ax, ay, W, F0, vs = q
    fu = fu0 * s * s
    ddx = (fu * cphi - dx * xd - s * G * yd - kx * (x - ax) - c * w1) * inv_m
    ddy = (fu * sphi - W - dy * yd + s * G * xd - ky * (yy - ay) - c * w2) * inv_m
    return ddx, ddy


@njit(inline="always")
def accelerations(x, yy, xd, yd, cphi, sphi, s, q):  # pragma: no cover
    """Eq. (1): (x'', y'') at state (x, y, x', y') with (cos Φ, sin Φ), speed s = Ω.

    The rest of the first-order system is (x, y)' = (x', y') and Φ' = Ω (:func:`f`). ``q``
    is :func:`constants` ``(p)``.
    """
    w1, w2, v = slip(x, yy, xd, yd, s)
    c = q[10] * friction_gain(v, q[11])
    return _accel(x, yy, xd, yd, cphi, sphi, s, c, w1, w2, q)


@njit(inline="always")
def f(y, e, q):  # pragma: no cover
    """Eq. (1) as a first-order system on the tuple state y = (x, y, x', y', Φ): dy/dt.

    The right-hand side of :func:`rotor_twin.integrate.rk4.rk4_step`. The driven input is
    ``e = (Ω, cos φ_e, sin φ_e, φ_e)``: the speed and a stage angle whose cosine and sine the
    kernel has already formed; they are used when Φ equals φ_e (cos and sin are evaluated once
    per distinct angle), computed otherwise. ``q`` is :func:`constants` ``(p)``.
    """
    if y[4] == e[3]:
        cphi, sphi = e[1], e[2]
    else:
        cphi, sphi = math.cos(y[4]), math.sin(y[4])
    s = e[0]
    ddx, ddy = accelerations(y[0], y[1], y[2], y[3], cphi, sphi, s, q)
    return (y[2], y[3], ddx, ddy, s)


# ------------------------------------------------------------------------ tangent dynamics


@njit(inline="always")
def jacobian_rows(cphi, sphi, s, w1, w2, gj, dg, q):  # pragma: no cover
    """Rows 2 and 3 of the Jacobian ∂f/∂(x, y, x', y', Φ) of eq. (1) (structure of (12), (20)).

    The friction Jacobian is J_w = F0 (g I + (g'/v) w wᵀ) with ∂w/∂(x, y, x', y') =
    [[0, Ω, 1, 0], [-Ω, 0, 0, 1]]; ``gj`` = g, ``dg`` = g'/v. Rows 0 and 1 are the unit rows
    (x, y)' = (x', y'), row 4 is zero. Returns (J20, ..., J24, J30, ..., J34).
    """
    fu0, inv_m, dx, dy, G, kx, ky, ax, ay, W, F0, vs = q
    fu = fu0 * s * s
    a11 = F0 * (gj + dg * w1 * w1)
    a12 = F0 * dg * w1 * w2
    a22 = F0 * (gj + dg * w2 * w2)
    return ((-kx + a12 * s) * inv_m, (-a11 * s) * inv_m, (-dx - a11) * inv_m,
            (-s * G - a12) * inv_m, -fu * sphi * inv_m,
            (a22 * s) * inv_m, (-ky - a12 * s) * inv_m, (s * G - a12) * inv_m,
            (-dy - a22) * inv_m, fu * cphi * inv_m)


@njit(inline="always")
def tangent(x, yy, xd, yd, cphi, sphi, u0, u1, u2, u3, u4, s, q):  # pragma: no cover
    """Eq. (1) and its tangent product J·u: returns (x'', y'', (J u)_2, (J u)_3).

    The other components are (J u)_0 = u_2, (J u)_1 = u_3, (J u)_4 = 0. Rows 2 and 3 are
    summed over the five columns from 0.0 in column order (the order of a matrix product).
    The signature is the ``tangent`` of
    :func:`rotor_twin.integrate.rk4_capped.rk4_planar_tangent_step`.
    """
    w1, w2, v = slip(x, yy, xd, yd, s)
    gr, gj, dg = _tangent_gains(v, q[11])
    ddx, ddy = _accel(x, yy, xd, yd, cphi, sphi, s, q[10] * gr, w1, w2, q)
    j20, j21, j22, j23, j24, j30, j31, j32, j33, j34 = jacobian_rows(cphi, sphi, s, w1, w2,
                                                                     gj, dg, q)
    du2 = 0.0 + j20 * u0 + j21 * u1 + j22 * u2 + j23 * u3 + j24 * u4
    du3 = 0.0 + j30 * u0 + j31 * u1 + j32 * u2 + j33 * u3 + j34 * u4
    return ddx, ddy, du2, du3


# -------------------------------------------------------------------------------- step cap


@njit(inline="always")
def pessimistic_slip(x, yy, xd, yd, xdd, ydd, s, h_max):  # pragma: no cover
    """The slip velocity a step of length ``h_max`` could reach: v_eff = v - |dw/dt| h_max.

    ``(xdd, ydd)`` are the accelerations at the state (already formed by the integrator); the
    step cap is evaluated at v_eff so that a step cannot run into sticking unseen.
    """
    w1, w2, v = slip(x, yy, xd, yd, s)
    a1 = xdd + s * yd
    a2 = ydd - s * xd
    return v - math.sqrt(a1 * a1 + a2 * a2) * h_max


@njit(inline="always")
def step_cap(v_eff, c):  # pragma: no cover
    """The largest stable RK4 step h_cap/λ_loc of the friction of eq. (1) at slip v_eff.

    The friction Jacobian J_w = F0 (g I + (g'/v) w wᵀ) has the rates F0 tanh(z)/(m v)
    across and F0 sech²(z)/(m v*) along w (z = v/v*), both <= F0/(m v*); λ_loc is the larger
    plus the damping rate max(d_x, d_y)/m (RK4 is stable for h λ < 2.78). ``v_eff`` is
    :func:`pessimistic_slip` (clamped at 0 here), ``c`` is :func:`cap_constants`. Not capped
    at h_max (the caller takes the minimum).
    """
    F0, vs, M, lam_d, CS, HM = c
    if v_eff < 0.0:
        v_eff = 0.0
    z = v_eff / vs
    th = math.tanh(z)
    lam_par = (1.0 - th * th) / vs
    # friction_gain(v_eff, vs), with the tanh just computed
    if z < 1e-4:
        lam_perp = _series_gain(z, vs)
    else:
        lam_perp = th / v_eff
    lam = F0 * max(lam_par, lam_perp) / M + lam_d
    return CS / lam


@njit(inline="always")
def safe_slip(c, h_max):  # pragma: no cover
    """Slip velocity above which :func:`step_cap` is at least 2 ``h_max`` (so need not be formed).

    For z = v/v* >= 22, tanh z = 1 to double precision, λ_par <= 4 exp(-2z)/v* is negligible
    and λ_loc <= F0/(m v) + λ_d <= 0.5 h_cap/h_max (a factor-2 margin over any rounding, so the
    step is ``h_max``, the one the cap gives, bit for bit). ``c`` is :func:`cap_constants`.
    """
    F0, vs, M, lam_d, CS, HM = c
    den = 0.5 * CS / h_max - lam_d
    if den > 0.0:
        return max(22.0 * vs, F0 / (M * den))
    return math.inf


# --------------------------------------------------------------------------------- outputs


@njit(inline="always")
def outputs(x, yy, xd, yd, phi, s, q, af):  # pragma: no cover
    """The 13 output channels in SI (``GearCouplingRotor.channels``): x_B, y_B, vx_B, vy_B,
    Fx_B, Fy_B (suspension forces), Fx_f, Fy_f (friction), v_slip, Φ, Ω, the friction power
    |F_f| v and the coupling misalignment angle |u| af, af = (l3 + l4)/(l2 l4)."""
    fu0, inv_m, dx, dy, G, kx, ky, ax, ay, W, F0, vs = q
    w1, w2, v = slip(x, yy, xd, yd, s)
    c = F0 * friction_gain(v, vs)
    return (x, yy, xd, yd, -kx * (x - ax) - dx * xd, -ky * (yy - ay) - dy * yd, -c * w1,
            -c * w2, v, phi, s, c * v * v, math.sqrt(x * x + yy * yy) * af)


# ---------------------------------------------------------------------- array adapters


@njit(cache=True)
def gc_rhs(t, y, s, p, dy):  # pragma: no cover
    """Eq. (1) as a first-order system ``dy = f(y)`` (state (x, y, x', y', Φ), speed s = Ω)."""
    x, yy, xd, yd, phi = y[0], y[1], y[2], y[3], y[4]
    ddx, ddy = accelerations(x, yy, xd, yd, math.cos(phi), math.sin(phi), s, constants(p))
    dy[0] = xd
    dy[1] = yd
    dy[2] = ddx
    dy[3] = ddy
    dy[4] = s


@njit(cache=True)
def gc_jac(t, y, s, p, J):  # pragma: no cover
    """The analytic 5x5 Jacobian ∂f/∂(x, y, x', y', Φ) of eq. (1) into ``J``."""
    q = constants(p)
    w1, w2, v = slip(y[0], y[1], y[2], y[3], s)
    gj, dg = _jacobian_gains(v, q[11])
    rows = jacobian_rows(math.cos(y[4]), math.sin(y[4]), s, w1, w2, gj, dg, q)
    for i in range(5):
        for j in range(5):
            J[i, j] = 0.0
    J[0, 2] = 1.0
    J[1, 3] = 1.0
    J[2, 0], J[2, 1], J[2, 2], J[2, 3], J[2, 4] = rows[0], rows[1], rows[2], rows[3], rows[4]
    J[3, 0], J[3, 1], J[3, 2], J[3, 3], J[3, 4] = rows[5], rows[6], rows[7], rows[8], rows[9]


@njit(cache=True)
def gc_out(t, y, s, p, row):  # pragma: no cover
    """One output row in SI (:func:`outputs`)."""
    (row[0], row[1], row[2], row[3], row[4], row[5], row[6], row[7], row[8], row[9], row[10],
     row[11], row[12]) = outputs(y[0], y[1], y[2], y[3], y[4], s, constants(p), p[I_AF])

"""The equations of motion of the MHD-bearing rotor, written once (paper 001).

Paper: "2-dof nonlinear dynamics of the rotor suspended in a magneto-hydrodynamic field in the
case of soft and rigid magnetic materials" (lecture deck, J. Awrejcewicz & L. P. Dzyubak). The
deck's dimensionless equations of motion (unnumbered in the deck, "Eq. (0)" in
docs/models/mhd_bearing_rotor.md), in the twin's physical time t* [s]:

    ẍ = P_r cos φ − P_τ sin φ + F_x
    ÿ = P_r sin φ + P_τ cos φ + F_y + Q0 + Q sin Ω t

with the long-bearing π-film forces of :mod:`.oil_film` (Cartesian form
:func:`~.oil_film.film_force_xy`) and the magnetic control force

* soft material: F = −γ ẋ − λ (x − x0) (PD control about the set point (x0, y0));
* rigid material, Eq. (8): F_x = −γ ẋ − λ [δ (x − x0) + (1 − δ) z_x] with the Bouc–Wen
  hysteretic force ż_x = [k_z − (γ_BW + β_BW sgn(ẋ) sgn(z_x)) |z_x|^n] ẋ (same in y);
* quadratic formulation, Eq. (1): the soft model Taylor-expanded to second order about the
  static equilibrium (coordinates relative to it), ẍ + α x − β ẏ = −2 μ1 ẋ + Σ α_i (quadratic
  monomials), ÿ + α y + β ẋ = −2 μ2 ẏ + Σ β_i (...) + F cos(Ω t + τ).

The state, in every function here a tuple of 8 floats, is ``(x, y, u, v, z_x, z_y, θ, θ_f)``:
journal centre / c*, its velocity d(x, y)/dt* [1/s], the Bouc–Wen variables (zero and unused
unless the material is rigid), the rotor angle and the foundation excitation phase Ω* t*. The
state *vector* of the model has 8 entries for the rigid material and 6 (no z) otherwise.

The scalar functions (:func:`rhs`, :func:`tangent`, :func:`outputs`) are what the compiled
kernels of :mod:`.kernel` inline; their driven input ``e = (s, sin θ_f)`` is the rotor speed
[rad/s] and the sine of the excitation phase at the stage (the block kernel rotates it from
stage to stage instead of calling sin()), ``k`` the constants of :func:`constants`. The array
forms :func:`mhd_rhs` and :func:`mhd_jac` are thin adapters over them (for the linearisation
and the equilibrium search).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from rotor_twin.models.mhd_bearing_rotor.oil_film import film_force_jac, film_force_xy
from rotor_twin.models.mhd_bearing_rotor.params import (
    CODE_QUAD,
    CODE_RIGID,
    CODE_SOFT,
    P_ALPHA,
    P_AQ,
    P_BBW,
    P_BETA,
    P_BQ,
    P_C,
    P_CODE,
    P_CS,
    P_DELTA,
    P_DM,
    P_G0,
    P_GBW,
    P_KM,
    P_KZ,
    P_MC,
    P_MU1,
    P_MU2,
    P_NBW,
    P_OMF,
    P_OMN,
    P_QF,
    P_RHOMAX,
    P_SQ,
    P_TS,
    P_X0,
    P_Y0,
)

__all__ = ["bouc_wen_rate", "constants", "mhd_jac", "mhd_rhs", "outputs", "rhs", "state_tuple",
           "tangent"]


@njit(inline="always")
def bouc_wen_rate(u, z, kz, gbw, bbw, nbw):  # pragma: no cover
    """Bouc–Wen ż = [k_z − (γ + β sgn(u) sgn(z)) |z|^n] u (Eq. (8)) and its partials d/du, d/dz."""
    su = 1.0 if u > 0.0 else (-1.0 if u < 0.0 else 0.0)
    sz = 1.0 if z > 0.0 else (-1.0 if z < 0.0 else 0.0)
    az = abs(z)
    g = gbw + bbw * su * sz
    if nbw == 1.0:
        zn = az
        dzn = sz
    else:
        zn = az**nbw
        dzn = nbw * az ** (nbw - 1.0) * sz
    phi = kz - g * zn
    return phi * u, phi, -u * g * dzn


@njit(inline="always")
def quadratic_terms(x, y, xd, yd, p, off):  # pragma: no cover
    """Eq. (1) quadratic terms c1 x² + c2 y² + c3 x ẋ + c4 x y + c5 x ẏ + c6 y ẋ + c7 y ẏ.

    The coefficients c1..c7 are ``p[off:off+7]`` (α1..α7 at P_AQ, β1..β7 at P_BQ); ẋ, ẏ are
    dimensionless (d/dt with t = ω* t*).
    """
    return (p[off] * x * x + p[off + 1] * y * y + p[off + 2] * x * xd + p[off + 3] * x * y
            + p[off + 4] * x * yd + p[off + 5] * y * xd + p[off + 6] * y * yd)


@njit(inline="always")
def quadratic_grad(x, y, xd, yd, p, off):  # pragma: no cover
    """Partials of :func:`quadratic_terms` w.r.t. (x, y, ẋ, ẏ) (dimensionless velocities)."""
    c1 = p[off]
    c2 = p[off + 1]
    c3 = p[off + 2]
    c4 = p[off + 3]
    c5 = p[off + 4]
    c6 = p[off + 5]
    c7 = p[off + 6]
    return (2.0 * c1 * x + c3 * xd + c4 * y + c5 * yd, 2.0 * c2 * y + c4 * x + c6 * xd + c7 * yd,
            c3 * x + c6 * y, c5 * x + c7 * y)


@njit(inline="always")
def constants(p):  # pragma: no cover
    """The constants ``k = (code, squeeze code, tangential squeeze, c, p)`` of the functions here.

    ``c`` = (C ω*, γ ω*, λ ω*², x0, y0, δ, k_z, γ_BW, β_BW, n_BW, Q0 ω*², Q ω*², Ω*, ρ_max², ω*,
    α, β, μ1, μ2), unpacked once per block from the packed vector ``p`` (which stays in ``k``
    for the Eq. (1) coefficients and the SI output scales).
    """
    c = (p[P_CS], p[P_DM], p[P_KM], p[P_X0], p[P_Y0], p[P_DELTA], p[P_KZ], p[P_GBW], p[P_BBW],
         p[P_NBW], p[P_G0], p[P_QF], p[P_OMF], p[P_RHOMAX] * p[P_RHOMAX], p[P_OMN], p[P_ALPHA],
         p[P_BETA], p[P_MU1], p[P_MU2])
    return int(p[P_CODE]), int(p[P_SQ]), p[P_TS] != 0.0, c, p


@njit(inline="always")
def rhs(y, e, k):  # pragma: no cover
    """State derivative (ẋ, ẏ, u̇, v̇, ż_x, ż_y, θ̇, θ̇_f) in physical time [1/s] (Eqs. (0), (8), (1)).

    ``y`` = (x, y, u, v, z_x, z_y, θ, θ_f), ``e`` = (rotor speed s [rad/s], sin θ_f), ``k`` from
    :func:`constants`. All NaN once the journal reaches ρ_max of the clearance (contact; the
    film law is singular at ρ = 1): the kernels stop there.
    """
    x, yy, u, v, zx, zy, _, _ = y
    s, sn = e
    code, sq, ts, c, p = k
    cs, dm, km, x0, y0, dl, kz, gbw, bbw, nbw, g0, qf, omf, r2max, omn, alpha, beta, mu1, mu2 = c
    if code == CODE_QUAD:
        xa = x0 + x
        ya = y0 + yy
    else:
        xa = x
        ya = yy
    if xa * xa + ya * ya >= r2max:
        nan = np.nan
        return nan, nan, nan, nan, nan, nan, nan, nan
    exc = qf * sn
    if code == CODE_QUAD:
        xd = u / omn
        yd = v / omn
        ax = -alpha * x + beta * yd - 2.0 * mu1 * xd + quadratic_terms(x, yy, xd, yd, p, P_AQ)
        ay = -alpha * yy - beta * xd - 2.0 * mu2 * yd + quadratic_terms(x, yy, xd, yd, p, P_BQ)
        return u, v, omn * omn * ax, omn * omn * ay + exc, 0.0, 0.0, s, omf
    fx, fy = film_force_xy(x, yy, u, v, s, cs, sq, ts)
    if code == CODE_SOFT:
        mx = -dm * u - km * (x - x0)
        my = -dm * v - km * (yy - y0)
        rx = 0.0
        ry = 0.0
    else:
        mx = -dm * u - km * (dl * (x - x0) + (1.0 - dl) * zx)
        my = -dm * v - km * (dl * (yy - y0) + (1.0 - dl) * zy)
        rx, _, _ = bouc_wen_rate(u, zx, kz, gbw, bbw, nbw)
        ry, _, _ = bouc_wen_rate(v, zy, kz, gbw, bbw, nbw)
    return u, v, fx + mx, fy + my + g0 + exc, rx, ry, s, omf


@njit(inline="always")
def jacobian(y, e, k):  # pragma: no cover
    """The non-zero entries of ∂(u̇, v̇, ż_x, ż_y)/∂(x, y, u, v, z_x, z_y) of :func:`rhs`.

    Returns ``(a, b, zr)``: the rows of u̇ and v̇ over (x, y, u, v, z_x, z_y) and the Bouc–Wen
    partials (∂ż_x/∂u, ∂ż_x/∂z_x, ∂ż_y/∂v, ∂ż_y/∂z_y). The kinematic rows (ẋ = u, ẏ = v) are
    the identity; the angle columns are left out (the tangent dynamics ignores the phases, and
    a tangent vector's phase components stay zero); the angle rows are zero. The film part is
    :func:`~.oil_film.film_force_jac`; the Bouc–Wen sgn() switches contribute no delta terms
    (ż is continuous in u because sgn multiplies u).
    """
    x, yy, u, v, zx, zy, _, _ = y
    s = e[0]
    code, sq, ts, c, p = k
    cs, dm, km, x0, y0, dl, kz, gbw, bbw, nbw, g0, qf, omf, r2max, omn, alpha, beta, mu1, mu2 = c
    if code == CODE_QUAD:
        w2 = omn * omn
        xd = u / omn
        yd = v / omn
        gx = quadratic_grad(x, yy, xd, yd, p, P_AQ)
        gy = quadratic_grad(x, yy, xd, yd, p, P_BQ)
        a = (w2 * gx[0] - w2 * alpha, w2 * gx[1], omn * gx[2] - omn * 2.0 * mu1,
             omn * gx[3] + omn * beta, 0.0, 0.0)
        b = (w2 * gy[0], w2 * gy[1] - w2 * alpha, omn * gy[2] - omn * beta,
             omn * gy[3] - omn * 2.0 * mu2, 0.0, 0.0)
        return a, b, (0.0, 0.0, 0.0, 0.0)
    G = film_force_jac(x, yy, u, v, s, cs, sq, ts)
    if code == CODE_SOFT:
        a = (G[0] - km, G[1], G[2] - dm, G[3], 0.0, 0.0)
        b = (G[4], G[5] - km, G[6], G[7] - dm, 0.0, 0.0)
        return a, b, (0.0, 0.0, 0.0, 0.0)
    a = (G[0] - km * dl, G[1], G[2] - dm, G[3], -km * (1.0 - dl), 0.0)
    b = (G[4], G[5] - km * dl, G[6], G[7] - dm, 0.0, -km * (1.0 - dl))
    _, dux, dzx = bouc_wen_rate(u, zx, kz, gbw, bbw, nbw)
    _, duy, dzy = bouc_wen_rate(v, zy, kz, gbw, bbw, nbw)
    return a, b, (dux, dzx, duy, dzy)


@njit(inline="always")
def tangent(y, w, e, k):  # pragma: no cover
    """The tangent dynamics J(y) w of :func:`rhs` for a tangent vector ``w`` (8-tuple).

    Only the dynamic states move (the phase components of ``w`` stay zero); each row is summed
    over its non-zero entries in column order, the sum of the full matrix-vector product.
    """
    a, b, zr = jacobian(y, e, k)
    ru = a[0] * w[0] + a[1] * w[1] + a[2] * w[2] + a[3] * w[3]
    rv = b[0] * w[0] + b[1] * w[1] + b[2] * w[2] + b[3] * w[3]
    if k[0] == CODE_RIGID:
        ru += a[4] * w[4]
        rv += b[5] * w[5]
        return (w[2], w[3], ru, rv, zr[0] * w[2] + zr[1] * w[4], zr[2] * w[3] + zr[3] * w[5],
                0.0, 0.0)
    return w[2], w[3], ru, rv, 0.0, 0.0, 0.0, 0.0


@njit(inline="always")
def outputs(y, e, k):  # pragma: no cover
    """One SI output row (18 values; the model's channels are the first 12, 16 or 18).

    Column order of ``MHDBearingRotor.channels``: x, y [m], u, v [m/s], total bearing force
    Fx, Fy [N], ρ, foundation force Q* sin θ_f [N], θ, speed, θ_f, Ω*, then (full formulation)
    the oil-film and magnetic forces [N] and (rigid material) z_x c*, z_y c* [m].
    """
    x, yy, u, v, zx, zy, th, thf = y
    s, sn = e
    code, sq, ts, c, p = k
    cs, dm, km, x0, y0, dl, kz, gbw, bbw, nbw, g0, qf, omf, r2max, omn, alpha, beta, mu1, mu2 = c
    cc = p[P_C]
    mc = p[P_MC]
    exc = qf * sn
    ox = 0.0
    oy = 0.0
    mx = 0.0
    my = 0.0
    if code == CODE_QUAD:
        xd = u / omn
        yd = v / omn
        fx = omn * omn * (-alpha * x + beta * yd - 2.0 * mu1 * xd
                          + quadratic_terms(x, yy, xd, yd, p, P_AQ))
        fy = omn * omn * (-alpha * yy - beta * xd - 2.0 * mu2 * yd
                          + quadratic_terms(x, yy, xd, yd, p, P_BQ)) - g0
        xa = x0 + x
        ya = y0 + yy
    else:
        ox, oy = film_force_xy(x, yy, u, v, s, cs, sq, ts)
        if code == CODE_SOFT:
            mx = -dm * u - km * (x - x0)
            my = -dm * v - km * (yy - y0)
        else:
            mx = -dm * u - km * (dl * (x - x0) + (1.0 - dl) * zx)
            my = -dm * v - km * (dl * (yy - y0) + (1.0 - dl) * zy)
        fx = ox + mx
        fy = oy + my
        xa = x
        ya = yy
    return (cc * xa, cc * ya, cc * u, cc * v, mc * fx, mc * fy, math.sqrt(xa * xa + ya * ya),
            mc * exc, th, s, thf, omf, mc * ox, mc * oy, mc * mx, mc * my, cc * zx, cc * zy)


# ------------------------------------------------------------------ array adapters


@njit(inline="always")
def state_tuple(y, rigid):  # pragma: no cover
    """The 8-tuple state of the scalar functions from a state vector (6 or 8 entries)."""
    na = 6 if rigid else 4
    zx = y[4] if rigid else 0.0
    zy = y[5] if rigid else 0.0
    return (y[0], y[1], y[2], y[3], zx, zy, y[na], y[na + 1])


@njit(cache=True)
def mhd_rhs(t, y, s, p, dydt):  # pragma: no cover
    """:func:`rhs` on arrays: write dy/dt of the state vector ``y`` into ``dydt`` (s [rad/s])."""
    k = constants(p)
    rigid = k[0] == CODE_RIGID
    na = 6 if rigid else 4
    d = rhs(state_tuple(y, rigid), (s, math.sin(y[na + 1])), k)
    for q in range(4):
        dydt[q] = d[q]
    if rigid:
        dydt[4] = d[4]
        dydt[5] = d[5]
    dydt[na] = d[6]
    dydt[na + 1] = d[7]


@njit(cache=True)
def mhd_jac(t, y, s, p, J):  # pragma: no cover
    """Jacobian of :func:`mhd_rhs` into the (n, n) array ``J`` (from :func:`jacobian`).

    The excitation column ∂v̇/∂θ_f = Q ω*² cos θ_f is included; the angle rows are zero.
    """
    k = constants(p)
    rigid = k[0] == CODE_RIGID
    na = 6 if rigid else 4
    n = y.shape[0]
    for i in range(n):
        for j in range(n):
            J[i, j] = 0.0
    a, b, zr = jacobian(state_tuple(y, rigid), (s, math.sin(y[na + 1])), k)
    J[0, 2] = 1.0
    J[1, 3] = 1.0
    for j in range(4):
        J[2, j] = a[j]
        J[3, j] = b[j]
    J[3, na + 1] = p[P_QF] * math.cos(y[na + 1])
    if rigid:
        J[2, 4] = a[4]
        J[3, 5] = b[5]
        J[4, 2] = zr[0]
        J[4, 4] = zr[1]
        J[5, 3] = zr[2]
        J[5, 5] = zr[3]

"""Compiled block kernels of the reduced dual rotor: RK4 blocks and Benettin's exponent.

:func:`dr_block` integrates the reduced Eq. (1) of :mod:`.equations` with the classic RK4 at a
fixed step, the driven speed a linear ramp over the block
(:func:`rotor_twin.integrate.ramp.ramp_speed`); :func:`dr_benettin` integrates the state and
one tangent vector (Benettin's largest Lyapunov exponent). Both read the arrays of
:class:`.params.KernelData` and are ``cache=True``.

The RK4 step is written here rather than taken from :mod:`rotor_twin.integrate.rk4`: a generic
step calls the right-hand side on a flat state, while this one exploits the structure of the
model and is ~4x faster than ``rk4_block`` on the same equations (measured when the kernel was
introduced), at the same steps and stage speeds:

* D(s) is rebuilt only when the stage speed changes (once per block at constant speed).
* Δ = T q is computed once per step; the stages use Δ + c h T q'_prev, T q' coming out of the
  fused product (the spare columns of M).
* At constant speed (s0 == s1) the stage angles are θ + δ with δ = h/2 ω or h ω fixed for the
  block, so cos/sin are taken once per step and rotated by the block's (cos, sin) δ (the
  difference to cos/sin of the rounded stage angle is the rounding of θ: 2e-11 relative after
  θ = 7e5 rad, ~1 h); the bearing force and cos/sin θ_c of an output state are reused by the
  next step's first stage.
* No copies: the state is held in the padded layout of :mod:`.equations`, and the stage
  vectors and the output product use the same layout.

The tangent J v of :func:`dr_benettin` goes through the same fused product
(:func:`.equations.reduced_tangent`) instead of a dense (2r+3)² Jacobian and its product.
Both kernels agree with the shared ``rk4_block`` / ``benettin`` on the element-wise right-hand
side and Jacobian to round-off (``tests/models/dual_rotor/test_dual_rotor_kernel.py``).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from rotor_twin.integrate.ramp import ramp_speed
from rotor_twin.models.dual_rotor.equations import (
    bearing_deflection,
    build_damping,
    hertz_force,
    output_row,
    reduced_rhs,
    reduced_tangent,
    stage_trig,
)
from rotor_twin.models.dual_rotor.params import (
    N_FORCE,
    S_CAGE,
    S_CB,
    S_D0,
    S_LAM,
    S_N,
    S_N15,
    S_PH,
    S_PL,
)

__all__ = ["dr_benettin", "dr_block"]


@njit(inline="always")
def _rot(c, s, cd, sd):  # pragma: no cover
    """(cos, sin)(α + δ) from (cos, sin) α and (cos, sin) δ."""
    return c * cd - s * sd, s * cd + c * sd


@njit(cache=True, nogil=True)
def dr_block(y, t0, dt, n_samples, substeps, s0, s1, acc, sc, CT, GLT, GHT, M0, Tm, ball, Rt,
             i_q_end, i_v_begin, perm, Y, tY, bound, i_d, d_max, first_big):  # pragma: no cover
    """RK4 block of the reduced dual rotor with the contract of ``rk4_block``.

    Same steps and stage speeds as the shared ``rk4_block``; ``y`` (2r+3) is updated
    in place, row i of ``Y`` receives the outputs at ``tY[i]`` = t0 + (i+1) dt (written here for
    every i, as ``t0 + dt * np.arange(1, n + 1)``). Returns the number of good
    samples (less than ``n_samples`` if a state became non-finite or left
    ``|y_k| <= bound``; nothing non-finite is written to ``Y``). ``first_big[0]`` receives the
    first row whose channels (i_d, i_d + 1) have a norm > ``d_max`` (−1: none).

    Inside, the state is held in the padded layout z = (q, 0…, q', 0…, x-tail, θ₁, θ₂, θ_c)
    whose head is the x of the fused product (no copies). Δ = T q is computed once per step;
    the stages use Δ + c h T q'_prev, T q' coming out of the product. At constant speed
    (s0 == s1) the stage angles are θ + δ with δ = h/2 ω or h ω fixed for the block, so cos/sin
    are taken once per step and rotated by the block's (cos, sin) δ; the bearing force and
    cos/sin θ_c of an output state are reused by the next step.
    """
    m = y.shape[0]
    r = (m - 3) // 2
    rq = (M0.shape[0] - N_FORCE) // 2
    ia = 2 * rq + N_FORCE
    nz = ia + 3
    lam = sc[S_LAM]
    cage = sc[S_CAGE]
    Cb = sc[S_CB]
    n_exp = sc[S_N]
    delta0 = sc[S_D0]
    n15 = sc[S_N15] != 0.0
    M = M0.copy()
    a = np.zeros(M0.shape[1])
    o = np.zeros(Rt.shape[1])
    z = np.zeros(nz)
    k1v = np.zeros(nz)
    k2v = np.zeros(nz)
    k3v = np.zeros(nz)
    k4v = np.zeros(nz)
    tmp = np.zeros(nz)
    for i in range(r):
        z[i] = y[i]
        z[rq + i] = y[r + i]
    for i in range(3):
        z[ia + i] = y[2 * r + i]
    h = dt / substeps
    T = dt * n_samples
    const = s0 == s1
    rh = np.empty(6)
    rf = np.empty(6)
    if const:
        w = (s1, lam * s1, cage * s1)
        for q in range(3):
            dh = 0.5 * h * w[q]
            df = h * w[q]
            rh[2 * q] = math.cos(dh)
            rh[2 * q + 1] = math.sin(dh)
            rf[2 * q] = math.cos(df)
            rf[2 * q + 1] = math.sin(df)
    for i in range(n_samples):
        tY[i] = t0 + dt * (i + 1)
    s_built = math.nan
    have_out = False
    first_big[0] = -1
    Fx = 0.0
    Fy = 0.0
    cc = 0.0
    sn = 0.0
    dx = 0.0
    dyy = 0.0
    for i in range(n_samples):
        for j in range(substeps):
            t = t0 + (i * substeps + j) * h
            sa = ramp_speed(t, t0, T, s0, s1)
            sm = ramp_speed(t + 0.5 * h, t0, T, s0, s1)
            se = ramp_speed(t + h, t0, T, s0, s1)
            if sa != s_built:
                build_damping(M, CT, GLT, GHT, sa, lam * sa, r, rq)
                s_built = sa
            # stage 1
            a1 = z[ia] + sc[S_PL]
            a2 = z[ia + 1] + sc[S_PH]
            c1 = math.cos(a1)
            s1_ = math.sin(a1)
            c2 = math.cos(a2)
            s2 = math.sin(a2)
            if not have_out:
                cc = math.cos(z[ia + 2])
                sn = math.sin(z[ia + 2])
                dx, dyy = bearing_deflection(z, Tm, r)
                Fx, Fy, _ = hertz_force(dx, dyy, cc, sn, Cb, n_exp, delta0, n15, ball)
            have_out = False
            reduced_rhs(z, sa, acc, sc, M, a, k1v, r, rq, c1, s1_, c2, s2, Fx, Fy)
            ex = a[r]
            ey = a[r + 1]
            for q in range(nz):
                tmp[q] = z[q] + 0.5 * h * k1v[q]
            if sm != s_built:
                build_damping(M, CT, GLT, GHT, sm, lam * sm, r, rq)
                s_built = sm
            # stage 2
            if const:
                c1h, s1h = _rot(c1, s1_, rh[0], rh[1])
                c2h, s2h = _rot(c2, s2, rh[2], rh[3])
                cch, snh = _rot(cc, sn, rh[4], rh[5])
            else:
                c1h, s1h, c2h, s2h, cch, snh = stage_trig(tmp, sc, ia)
            Fx, Fy, _ = hertz_force(dx + 0.5 * h * ex, dyy + 0.5 * h * ey, cch, snh, Cb, n_exp,
                                    delta0, n15, ball)
            reduced_rhs(tmp, sm, acc, sc, M, a, k2v, r, rq, c1h, s1h, c2h, s2h, Fx, Fy)
            ex = a[r]
            ey = a[r + 1]
            for q in range(nz):
                tmp[q] = z[q] + 0.5 * h * k2v[q]
            # stage 3 (same angles as stage 2 at constant speed)
            if not const:
                c1h, s1h, c2h, s2h, cch, snh = stage_trig(tmp, sc, ia)
            Fx, Fy, _ = hertz_force(dx + 0.5 * h * ex, dyy + 0.5 * h * ey, cch, snh, Cb, n_exp,
                                    delta0, n15, ball)
            reduced_rhs(tmp, sm, acc, sc, M, a, k3v, r, rq, c1h, s1h, c2h, s2h, Fx, Fy)
            ex = a[r]
            ey = a[r + 1]
            for q in range(nz):
                tmp[q] = z[q] + h * k3v[q]
            if se != s_built:
                build_damping(M, CT, GLT, GHT, se, lam * se, r, rq)
                s_built = se
            # stage 4
            if const:
                c1f, s1f = _rot(c1, s1_, rf[0], rf[1])
                c2f, s2f = _rot(c2, s2, rf[2], rf[3])
                ccf, snf = _rot(cc, sn, rf[4], rf[5])
            else:
                c1f, s1f, c2f, s2f, ccf, snf = stage_trig(tmp, sc, ia)
            Fx, Fy, _ = hertz_force(dx + h * ex, dyy + h * ey, ccf, snf, Cb, n_exp, delta0, n15,
                                    ball)
            reduced_rhs(tmp, se, acc, sc, M, a, k4v, r, rq, c1f, s1f, c2f, s2f, Fx, Fy)
            for q in range(nz):
                z[q] += h / 6.0 * (k1v[q] + 2.0 * k2v[q] + 2.0 * k3v[q] + k4v[q])
        bad = False
        for q in range(r):
            if (not np.isfinite(z[q]) or abs(z[q]) > bound or not np.isfinite(z[rq + q])
                    or abs(z[rq + q]) > bound):
                bad = True
        for q in range(3):
            if not np.isfinite(z[ia + q]) or abs(z[ia + q]) > bound:
                bad = True
        if bad:
            _unpack(z, y, r, rq, ia)
            return i
        te = t0 + (i + 1) * dt
        cc = math.cos(z[ia + 2])
        sn = math.sin(z[ia + 2])
        dx, dyy = bearing_deflection(z, Tm, r)
        Fx, Fy, nc = hertz_force(dx, dyy, cc, sn, Cb, n_exp, delta0, n15, ball)
        have_out = True
        row = Y[i]
        output_row(z, ramp_speed(te, t0, T, s0, s1), sc, Rt, i_q_end, i_v_begin, perm, o, row,
                   rq, Fx, Fy, nc)
        if first_big[0] < 0 and math.hypot(row[i_d], row[i_d + 1]) > d_max:
            first_big[0] = i
    _unpack(z, y, r, rq, ia)
    return n_samples


@njit(inline="always")
def _unpack(z, y, r, rq, ia):  # pragma: no cover
    for i in range(r):
        y[i] = z[i]
        y[r + i] = z[rq + i]
    for i in range(3):
        y[2 * r + i] = z[ia + i]


@njit(inline="always")
def _norm2(v, r, rq, ia):  # pragma: no cover
    """Σ v_k² over the state entries of the padded layout (in the order q, q', angles)."""
    acc = 0.0
    for i in range(r):
        acc += v[i] * v[i]
    for i in range(r):
        acc += v[rq + i] * v[rq + i]
    for i in range(3):
        acc += v[ia + i] * v[ia + i]
    return acc


@njit(cache=True, nogil=True)
def dr_benettin(y, h, n_steps, renorm_every, s, v0, sc, CT, GLT, GHT, M0, Tm,
                ball):  # pragma: no cover
    """Largest Lyapunov exponent with the contract of :func:`rotor_twin.integrate.rk4.benettin`.

    RK4 on the state and one tangent vector at constant speed ``s`` (no angular
    acceleration), renormalised every ``renorm_every`` steps; returns ``(lambda, finite)``
    and advances ``y`` in place, as the shared integrator (same steps, sums reordered).
    """
    m = y.shape[0]
    r = (m - 3) // 2
    rq = (M0.shape[0] - N_FORCE) // 2
    ia = 2 * rq + N_FORCE
    nz = ia + 3
    M = M0.copy()
    build_damping(M, CT, GLT, GHT, s, sc[S_LAM] * s, r, rq)
    a = np.zeros(M0.shape[1])
    z = np.zeros(nz)
    v = np.zeros(nz)
    ky = np.zeros((4, nz))
    kv = np.zeros((4, nz))
    ty = np.zeros(nz)
    tv = np.zeros(nz)
    for i in range(r):
        z[i] = y[i]
        z[rq + i] = y[r + i]
        v[i] = v0[i]
        v[rq + i] = v0[r + i]
    for i in range(3):
        z[ia + i] = y[2 * r + i]
        v[ia + i] = v0[2 * r + i]
    nv = math.sqrt(_norm2(v, r, rq, ia))
    for q in range(nz):
        v[q] /= nv
    acc = 0.0
    for i in range(n_steps):
        reduced_tangent(z, v, s, 0.0, sc, M, Tm, ball, a, ky[0], kv[0], r, rq)
        for q in range(nz):
            ty[q] = z[q] + 0.5 * h * ky[0, q]
            tv[q] = v[q] + 0.5 * h * kv[0, q]
        reduced_tangent(ty, tv, s, 0.0, sc, M, Tm, ball, a, ky[1], kv[1], r, rq)
        for q in range(nz):
            ty[q] = z[q] + 0.5 * h * ky[1, q]
            tv[q] = v[q] + 0.5 * h * kv[1, q]
        reduced_tangent(ty, tv, s, 0.0, sc, M, Tm, ball, a, ky[2], kv[2], r, rq)
        for q in range(nz):
            ty[q] = z[q] + h * ky[2, q]
            tv[q] = v[q] + h * kv[2, q]
        reduced_tangent(ty, tv, s, 0.0, sc, M, Tm, ball, a, ky[3], kv[3], r, rq)
        for q in range(nz):
            z[q] += h / 6.0 * (ky[0, q] + 2.0 * ky[1, q] + 2.0 * ky[2, q] + ky[3, q])
            v[q] += h / 6.0 * (kv[0, q] + 2.0 * kv[1, q] + 2.0 * kv[2, q] + kv[3, q])
        if (i + 1) % renorm_every == 0:
            nv = math.sqrt(_norm2(v, r, rq, ia))
            if not np.isfinite(nv) or nv == 0.0:
                _unpack(z, y, r, rq, ia)
                return 0.0, False
            acc += math.log(nv)
            for q in range(nz):
                v[q] /= nv
    nv = math.sqrt(_norm2(v, r, rq, ia))
    acc += math.log(nv)
    _unpack(z, y, r, rq, ia)
    return acc / (n_steps * h), True

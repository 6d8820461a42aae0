"""Gear-coupling-specific RK4 block and Benettin kernels (Brommundt 2004, eq. (1)).

The same integrator as the shared :func:`rotor_twin.integrate.rk4_capped.rk4_block_capped`
called with ``gc_rhs`` / ``gc_out`` / ``gc_hcap`` of :mod:`rotor_twin.models.gear_coupling_rotor`,
written out for this model: the 5 SI states ``(x, y, x', y', Φ)`` and the four Runge–Kutta
stages are scalar locals (the right-hand side is an ``inline="always"`` function returning a
tuple), the parameters are read once per block, the step cap of ``gc_hcap`` is inlined (and
skipped where the slip velocity is so far above sticking that it cannot bind) and the 13 output
channels of ``gc_out`` are written straight into the output row; cos Φ and sin Φ are
evaluated once per distinct angle (stages 2 and 3, and stage 4 with the next stage 1, share the
angle at constant speed). Every floating-point operation is the one of the generic path, in the
same order (no ``fastmath``), so the two agree to the last bit
(``tests/test_gear_coupling_kernel.py`` checks outputs and step counts). The generic kernel
keeps the stages in small arrays, and every stage goes through memory; here they stay in
registers, which is what brings the kernel to plain-C speed (``benchmarks/bench_c_rk4.py``).
The kernel calls its right-hand side directly, so it is ``cache=True``: no numba compilation in
a new process once the cache exists.

The module also holds :func:`gc_benettin`, the Benettin kernel of
:meth:`GearCouplingRotor.lyapunov`: the shared ``rk4.benettin(gc_rhs, gc_jac, ...)`` written out
the same way (state, tangent vector and stages in scalar locals, J·v from the formulas of
``gc_jac`` without a matrix, ``cache=True``), returning the log-growth at the discard point and
at the end from one pass; bit-identical too (``tests/test_gear_coupling_benettin.py``).

If eq. (1) changes in ``gear_coupling_rotor.py`` (``gc_rhs``, ``_friction_gain``, ``gc_hcap``,
``gc_out``, ``gc_jac``) it must change here too; the agreement tests fail otherwise.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

# indices of the packed parameter vector p of GearCouplingParams.packed (defined here, imported by
# gear_coupling_rotor, so that the model and its kernel share one layout)
_M, _MU, _EU, _DX, _DY, _G, _KX, _KY, _AX, _AY, _W, _F0, _VS, _AF, _HM, _CS = range(16)
_NP = 16


@njit(inline="always")
def _gain(v, vs):  # pragma: no cover
    """tanh(v/v*)/v with its v -> 0 limit 1/v* (as ``_friction_gain``)."""
    z = v / vs
    if z < 1e-4:
        return (1.0 - z * z / 3.0) / vs
    return math.tanh(z) / v


@njit(inline="always")
def _rhs(x, yy, xd, yd, cphi, sphi, s, q):  # pragma: no cover
    """Eq. (1) as ``gc_rhs``: returns (x'', y''); x', y' are inputs, Φ' = s, (cphi, sphi) =
    (cos Φ, sin Φ), q the constants unpacked in ``gc_rk4_block``."""
    fu0, inv_m, dx, dy, G, kx, ky, ax, ay, W, F0, vs = q
    w1 = xd + s * yy
    w2 = yd - s * x
    v = math.sqrt(w1 * w1 + w2 * w2)
    c = F0 * _gain(v, vs)
    fu = fu0 * s * s
    ddx = (fu * cphi - dx * xd - s * G * yd - kx * (x - ax) - c * w1) * inv_m
    ddy = (fu * sphi - W - dy * yd + s * G * xd - ky * (yy - ay) - c * w2) * inv_m
    return ddx, ddy


@njit(inline="always")
def _step(x, yy, xd, yd, phi, k1c, k1d, h, sa, sm, se, q):  # pragma: no cover
    """One classical RK4 step from (x, y, x', y', Φ), stage 1 (k1c, k1d) given (as rk4_block).

    Returns the new state and the stage-4 angle with its cosine and sine. cos/sin are
    evaluated once per distinct angle: stages 2 and 3 share theirs when the angles are equal
    (constant speed), and the caller reuses the stage-4 pair for the next stage 1 when that
    angle equals the new Φ. Equal arguments give equal values, so this changes no bit.
    """
    hh = 0.5 * h
    p2 = phi + hh * sa
    c2 = math.cos(p2)
    s2 = math.sin(p2)
    p3 = phi + hh * sm
    if p3 == p2:
        c3 = c2
        s3 = s2
    else:
        c3 = math.cos(p3)
        s3 = math.sin(p3)
    p4 = phi + h * sm
    c4 = math.cos(p4)
    s4 = math.sin(p4)
    k2a = xd + hh * k1c
    k2b = yd + hh * k1d
    k2c, k2d = _rhs(x + hh * xd, yy + hh * yd, k2a, k2b, c2, s2, sm, q)
    k3a = xd + hh * k2c
    k3b = yd + hh * k2d
    k3c, k3d = _rhs(x + hh * k2a, yy + hh * k2b, k3a, k3b, c3, s3, sm, q)
    k4a = xd + h * k3c
    k4b = yd + h * k3d
    k4c, k4d = _rhs(x + h * k3a, yy + h * k3b, k4a, k4b, c4, s4, se, q)
    h6 = h / 6.0
    return (x + h6 * (xd + 2.0 * k2a + 2.0 * k3a + k4a),
            yy + h6 * (yd + 2.0 * k2b + 2.0 * k3b + k4b),
            xd + h6 * (k1c + 2.0 * k2c + 2.0 * k3c + k4c),
            yd + h6 * (k1d + 2.0 * k2d + 2.0 * k3d + k4d),
            phi + h6 * (sa + 2.0 * sm + 2.0 * sm + se),
            p4, c4, s4)


@njit(inline="always")
def _speed(t, t0, T, s0, s1, ramp):  # pragma: no cover
    """Linear speed ramp over the block (as ``rk4_capped._speed``; T > 0 here).

    At constant speed (``ramp`` False) the ramp formula gives s0 exactly; it is skipped.
    """
    if ramp:
        return s0 + (s1 - s0) * (t - t0) / T
    return s0


@njit(cache=True, nogil=True)
def gc_rk4_block(y, t0, dt, n_samples, h_max, p, s0, s1, Y, bound, capped):  # pragma: no cover
    """Integrate ``n_samples`` outputs of spacing ``dt`` with RK4 steps ``min(h_max, h_cap)``.

    With ``capped`` (what :meth:`GearCouplingRotor.advance` runs) this is
    ``rk4_block_capped(gc_rhs, gc_out, gc_hcap, y, t0, dt, n_samples, h_max, p, s0, s1, Y,
    bound)``, bit for bit: the step is ``min(h_max, h_cap/λ_loc, remaining)`` with λ_loc the
    friction rate at the pessimistic slip velocity (``gc_hcap``), so samples land on
    ``t0 + (i+1) dt``. Without ``capped`` it is the fixed-step ``rk4_block(gc_rhs, gc_out, y,
    t0, dt, n_samples, substeps, p, s0, s1, Y, bound)`` with ``substeps = ceil(dt/h_max)``
    equal steps per sample (no cap evaluated): stable only where the coupling never sticks;
    ``benchmarks/bench_c_rk4.py`` runs it against the plain C RK4 with the C file's step.
    ``y`` (5,) is advanced in place, row i of ``Y`` (n, 13) receives the outputs of
    ``gc_out`` at ``t0 + (i+1) dt``, the speed ramps linearly from ``s0`` to ``s1`` over the
    block. Returns ``(good, steps)``: the number of good samples (fewer than ``n_samples`` if
    the state became non-finite or left ``|y_k| <= bound``) and the number of RK4 steps.
    """
    inv_m = 1.0 / p[_M]
    fu0 = p[_EU] * p[_MU]
    dx, dy, G = p[_DX], p[_DY], p[_G]
    kx, ky, ax, ay, W = p[_KX], p[_KY], p[_AX], p[_AY], p[_W]
    F0, vs, AF, HM, CS = p[_F0], p[_VS], p[_AF], p[_HM], p[_CS]
    M = p[_M]
    q = (fu0, inv_m, dx, dy, G, kx, ky, ax, ay, W, F0, vs)
    lam_d = max(dx, dy) / M
    # Above the slip velocity v_safe the cap is at least 2 h_max, so the step is h_max and the cap
    # need not be evaluated: for z = v/v* >= 22, tanh z = 1 to double precision, λ_par <=
    # 4 exp(-2z)/v* is negligible and λ_loc <= F0/(M v) + λ_d <= 0.5 h_cap/h_max (factor-2 margin
    # over any rounding, so the step is the one gc_hcap gives, bit for bit).
    den = 0.5 * CS / h_max - lam_d
    v_safe = math.inf
    if den > 0.0:
        v_safe = max(22.0 * vs, F0 / (M * den))
    ramp = s1 != s0
    T = dt * n_samples
    nsub = 1
    if not capped:
        nsub = max(1, int(math.ceil(dt / h_max * (1.0 - 1e-12))))
    hf = dt / nsub
    x, yy, xd, yd, phi = y[0], y[1], y[2], y[3], y[4]
    pc, cc, sc = math.nan, 1.0, 0.0  # last angle whose cos/sin are known (none yet)
    steps = 0
    good = n_samples
    for i in range(n_samples):
        te = t0 + (i + 1) * dt
        stop = False
        if capped:
            t = t0 + i * dt
            while True:
                rem = te - t
                if rem <= 1e-12 * dt:
                    break
                sa = _speed(t, t0, T, s0, s1, ramp)
                if phi != pc:
                    pc, cc, sc = phi, math.cos(phi), math.sin(phi)
                k1c, k1d = _rhs(x, yy, xd, yd, cc, sc, sa, q)
                # gc_hcap: h_cap/λ_loc of the friction at v_eff = v - |dw/dt| h_max
                w1 = xd + sa * yy
                w2 = yd - sa * x
                v = math.sqrt(w1 * w1 + w2 * w2)
                a1 = k1c + sa * yd
                a2 = k1d - sa * xd
                v_eff = v - math.sqrt(a1 * a1 + a2 * a2) * HM
                if v_eff >= v_safe:
                    h = h_max
                else:
                    if v_eff < 0.0:
                        v_eff = 0.0
                    z = v_eff / vs
                    th = math.tanh(z)
                    lam_par = (1.0 - th * th) / vs
                    # _gain(v_eff, vs), with the tanh just computed
                    if z < 1e-4:
                        lam_perp = (1.0 - z * z / 3.0) / vs
                    else:
                        lam_perp = th / v_eff
                    lam = F0 * max(lam_par, lam_perp) / M + lam_d
                    h = CS / lam
                    if h > h_max:
                        h = h_max
                if not h > 0.0:
                    stop = True
                    break
                if h >= rem * (1.0 - 1e-9):
                    h = rem
                sm = _speed(t + 0.5 * h, t0, T, s0, s1, ramp)
                se = _speed(t + h, t0, T, s0, s1, ramp)
                x, yy, xd, yd, phi, pc, cc, sc = _step(x, yy, xd, yd, phi, k1c, k1d, h, sa, sm,
                                                       se, q)
                t = t + h if h < rem else te
                steps += 1
        else:
            for j in range(nsub):
                t = t0 + (i * nsub + j) * hf
                sa = _speed(t, t0, T, s0, s1, ramp)
                sm = _speed(t + 0.5 * hf, t0, T, s0, s1, ramp)
                se = _speed(t + hf, t0, T, s0, s1, ramp)
                if phi != pc:
                    pc, cc, sc = phi, math.cos(phi), math.sin(phi)
                k1c, k1d = _rhs(x, yy, xd, yd, cc, sc, sa, q)
                x, yy, xd, yd, phi, pc, cc, sc = _step(x, yy, xd, yd, phi, k1c, k1d, hf, sa, sm,
                                                       se, q)
            steps += nsub
        if stop:
            good = i
            break
        if not (np.isfinite(x) and np.isfinite(yy) and np.isfinite(xd) and np.isfinite(yd)
                and np.isfinite(phi)):
            good = i
            break
        if (abs(x) > bound or abs(yy) > bound or abs(xd) > bound or abs(yd) > bound
                or abs(phi) > bound):
            good = i
            break
        # gc_out at te
        s = _speed(te, t0, T, s0, s1, ramp)
        w1 = xd + s * yy
        w2 = yd - s * x
        v = math.sqrt(w1 * w1 + w2 * w2)
        c = F0 * _gain(v, vs)
        Y[i, 0] = x
        Y[i, 1] = yy
        Y[i, 2] = xd
        Y[i, 3] = yd
        Y[i, 4] = -kx * (x - ax) - dx * xd
        Y[i, 5] = -ky * (yy - ay) - dy * yd
        Y[i, 6] = -c * w1
        Y[i, 7] = -c * w2
        Y[i, 8] = v
        Y[i, 9] = phi
        Y[i, 10] = s
        Y[i, 11] = c * v * v
        Y[i, 12] = math.sqrt(x * x + yy * yy) * AF
    y[0], y[1], y[2], y[3], y[4] = x, yy, xd, yd, phi
    return good, steps


@njit(inline="always")
def _tangent(x, yy, xd, yd, cphi, sphi, u0, u1, u2, u3, u4, s, q):  # pragma: no cover
    """Eq. (1) and its tangent product J·u, as ``gc_rhs`` and ``gc_jac`` with the matrix product
    of ``rk4._tangent_rhs``: returns (x'', y'', (J u)_2, (J u)_3).

    The other components are (J u)_0 = u_2, (J u)_1 = u_3, (J u)_4 = 0 (rows 0, 1, 4 of J are
    unit rows and zero), so they are not formed. Row 2 and row 3 are summed over the five
    columns from 0.0 in column order, as the generic product does (the structural zeros of the
    generic sum add nothing). The friction gain of the right-hand side switches to its series
    below z = v/v* = 1e-4 (``_friction_gain``), the one of the Jacobian below 1e-3 (``gc_jac``):
    both switches are kept.
    """
    fu0, inv_m, dx, dy, G, kx, ky, ax, ay, W, F0, vs = q
    w1 = xd + s * yy
    w2 = yd - s * x
    v = math.sqrt(w1 * w1 + w2 * w2)
    z = v / vs
    if z < 1e-3:
        gj = (1.0 - z * z / 3.0) / vs
        dg = (-2.0 / 3.0 + 8.0 * z * z / 15.0) / (vs * vs * vs)  # g'(v)/v
        if z < 1e-4:
            gr = gj
        else:
            gr = math.tanh(z) / v
    else:
        th = math.tanh(z)
        gr = th / v
        gj = gr
        dg = (1.0 - th * th) / (vs * v * v) - th / (v * v * v)
    c = F0 * gr
    fu = fu0 * s * s
    ddx = (fu * cphi - dx * xd - s * G * yd - kx * (x - ax) - c * w1) * inv_m
    ddy = (fu * sphi - W - dy * yd + s * G * xd - ky * (yy - ay) - c * w2) * inv_m
    # gc_jac: J_w = F0 (g I + (g'/v) w wᵀ), ∂w/∂(x, y, x', y') = [[0, Ω, 1, 0], [-Ω, 0, 0, 1]]
    a11 = F0 * (gj + dg * w1 * w1)
    a12 = F0 * dg * w1 * w2
    a22 = F0 * (gj + dg * w2 * w2)
    j20 = (-kx + a12 * s) * inv_m
    j21 = (-a11 * s) * inv_m
    j22 = (-dx - a11) * inv_m
    j23 = (-s * G - a12) * inv_m
    j24 = -fu * sphi * inv_m
    j30 = (a22 * s) * inv_m
    j31 = (-ky - a12 * s) * inv_m
    j32 = (s * G - a12) * inv_m
    j33 = (-dy - a22) * inv_m
    j34 = fu * cphi * inv_m
    du2 = 0.0 + j20 * u0 + j21 * u1 + j22 * u2 + j23 * u3 + j24 * u4
    du3 = 0.0 + j30 * u0 + j31 * u1 + j32 * u2 + j33 * u3 + j34 * u4
    return ddx, ddy, du2, du3


@njit(cache=True)
def gc_benettin(y, h, n_steps, n1, renorm_every, p, s, v0):  # pragma: no cover
    """Benettin's method for eq. (1) in one pass, with the log-growth at step ``n1`` as well.

    The same integration as the shared ``rk4.benettin(gc_rhs, gc_jac, y, t0, h, n_steps,
    renorm_every, p, s, v0)``, written out for this model: state (5) and tangent vector (5)
    and the four RK4 stages of both are scalar locals, the right-hand side and the tangent
    product J·v are inlined (:func:`_tangent`, no Jacobian matrix), cos Φ and sin Φ are
    evaluated once per distinct angle (stages 2 and 3 share theirs, and stage 4 its with the
    next stage 1 when the angles are equal). Every floating-point operation is the one of the
    generic path, in the same order (no ``fastmath``), so the results agree to the last bit
    (``tests/test_gear_coupling_benettin.py``).

    RK4 with the fixed step ``h`` at constant speed ``s`` for ``n_steps`` steps; ``v`` starts as
    ``v0/|v0|`` and is renormalised every ``renorm_every`` steps, accumulating ``log |v|``.
    ``y`` (5,) is advanced in place. Returns ``(acc1, acc, fail)``: ``acc1`` the accumulated
    log-growth after step ``n1`` (``log |v|`` of the renormalised sums plus that of the current
    vector: what ``benettin`` run for ``n1`` steps returns times ``n1 h``; 0 if ``n1 = 0``),
    ``acc`` the same after ``n_steps`` (``benettin``'s lambda times ``n_steps h``), and
    ``fail`` = -1, or the step count at which ``|v|`` was non-finite or zero at a
    renormalisation (``benettin`` returns ``finite = False``; the integration stops there and
    the accumulated values are 0). ``n1`` must be in ``[0, n_steps]``.
    """
    inv_m = 1.0 / p[_M]
    fu0 = p[_EU] * p[_MU]
    q = (fu0, inv_m, p[_DX], p[_DY], p[_G], p[_KX], p[_KY], p[_AX], p[_AY], p[_W], p[_F0],
         p[_VS])
    nv = np.sqrt(0.0 + v0[0] * v0[0] + v0[1] * v0[1] + v0[2] * v0[2] + v0[3] * v0[3]
                 + v0[4] * v0[4])
    u0, u1, u2, u3, u4 = v0[0] / nv, v0[1] / nv, v0[2] / nv, v0[3] / nv, v0[4] / nv
    x, yy, xd, yd, phi = y[0], y[1], y[2], y[3], y[4]
    hh = 0.5 * h
    h6 = h / 6.0
    sp = s + 2.0 * s + 2.0 * s + s  # the Φ stages, all = s
    pc, cc, sc = math.nan, 1.0, 0.0  # last angle whose cos/sin are known (none yet)
    acc = 0.0
    acc1 = 0.0
    for i in range(n_steps):
        if phi != pc:
            cc, sc = math.cos(phi), math.sin(phi)
        k1c, k1d, l1c, l1d = _tangent(x, yy, xd, yd, cc, sc, u0, u1, u2, u3, u4, s, q)
        p2 = phi + hh * s  # stages 2 and 3: the same angle
        c2 = math.cos(p2)
        s2 = math.sin(p2)
        k2a = xd + hh * k1c
        k2b = yd + hh * k1d
        m2a = u2 + hh * l1c
        m2b = u3 + hh * l1d
        k2c, k2d, l2c, l2d = _tangent(x + hh * xd, yy + hh * yd, k2a, k2b, c2, s2,
                                      u0 + hh * u2, u1 + hh * u3, m2a, m2b, u4, s, q)
        k3a = xd + hh * k2c
        k3b = yd + hh * k2d
        m3a = u2 + hh * l2c
        m3b = u3 + hh * l2d
        k3c, k3d, l3c, l3d = _tangent(x + hh * k2a, yy + hh * k2b, k3a, k3b, c2, s2,
                                      u0 + hh * m2a, u1 + hh * m2b, m3a, m3b, u4, s, q)
        p4 = phi + h * s
        c4 = math.cos(p4)
        s4 = math.sin(p4)
        k4a = xd + h * k3c
        k4b = yd + h * k3d
        m4a = u2 + h * l3c
        m4b = u3 + h * l3d
        k4c, k4d, l4c, l4d = _tangent(x + h * k3a, yy + h * k3b, k4a, k4b, c4, s4,
                                      u0 + h * m3a, u1 + h * m3b, m4a, m4b, u4, s, q)
        x = x + h6 * (xd + 2.0 * k2a + 2.0 * k3a + k4a)
        yy = yy + h6 * (yd + 2.0 * k2b + 2.0 * k3b + k4b)
        xd = xd + h6 * (k1c + 2.0 * k2c + 2.0 * k3c + k4c)
        yd = yd + h6 * (k1d + 2.0 * k2d + 2.0 * k3d + k4d)
        phi = phi + h6 * sp
        u0 = u0 + h6 * (u2 + 2.0 * m2a + 2.0 * m3a + m4a)
        u1 = u1 + h6 * (u3 + 2.0 * m2b + 2.0 * m3b + m4b)
        u2 = u2 + h6 * (l1c + 2.0 * l2c + 2.0 * l3c + l4c)
        u3 = u3 + h6 * (l1d + 2.0 * l2d + 2.0 * l3d + l4d)
        # (J u)_4 = 0: u4 changes only by the renormalisation
        pc, cc, sc = p4, c4, s4
        k = i + 1
        if k % renorm_every == 0:
            nv = np.sqrt(0.0 + u0 * u0 + u1 * u1 + u2 * u2 + u3 * u3 + u4 * u4)
            if not np.isfinite(nv) or nv == 0.0:
                y[0], y[1], y[2], y[3], y[4] = x, yy, xd, yd, phi
                return 0.0, 0.0, k
            acc += np.log(nv)
            u0, u1, u2, u3, u4 = u0 / nv, u1 / nv, u2 / nv, u3 / nv, u4 / nv
        if k == n1:
            acc1 = acc + np.log(np.sqrt(0.0 + u0 * u0 + u1 * u1 + u2 * u2 + u3 * u3 + u4 * u4))
    nv = np.sqrt(0.0 + u0 * u0 + u1 * u1 + u2 * u2 + u3 * u3 + u4 * u4)
    acc += np.log(nv)
    y[0], y[1], y[2], y[3], y[4] = x, yy, xd, yd, phi
    return acc1, acc, -1

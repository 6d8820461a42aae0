"""Compiled block kernels of the gear-coupling rotor: the capped RK4 block and Benettin.

Both are composed of the scalar equations of :mod:`.equations` and the shared building blocks
of :mod:`rotor_twin.integrate`: the RK4 step on a tuple state (:mod:`~rotor_twin.integrate.rk4`),
the capped step and the planar-rotor tangent step (:mod:`~rotor_twin.integrate.rk4_capped`) and
the speed ramp (:mod:`~rotor_twin.integrate.ramp`). The 5 SI states ``(x, y, x', y', Φ)`` and
the Runge–Kutta stages are scalars, so they stay in registers, and cos Φ and sin Φ are
evaluated once per distinct stage angle (stages 2 and 3 share theirs at constant speed, stage 4
its with the next stage 1). The kernels call those functions as module globals, so they are
``cache=True``: no numba compilation in a new process once the cache exists. No ``fastmath``:
the operations and their order are fixed, the results reproducible to the bit (the tests
compare them with generic array integrators on an independent array form of eq. (1)).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from rotor_twin.integrate.ramp import ramp_speed
from rotor_twin.integrate.rk4 import rk4_step, rk4_step_from
from rotor_twin.integrate.rk4_capped import capped_step, rk4_planar_tangent_step
from rotor_twin.models.gear_coupling_rotor.equations import (
    N_OUT,
    accelerations,
    cap_constants,
    constants,
    f,
    outputs,
    pessimistic_slip,
    safe_slip,
    step_cap,
    tangent,
)
from rotor_twin.models.gear_coupling_rotor.params import I_AF, I_HM

__all__ = ["gc_benettin", "gc_rk4_block"]


@njit(cache=True, nogil=True)
def gc_rk4_block(y, t0, dt, n_samples, h_max, p, s0, s1, Y, bound, capped):  # pragma: no cover
    """Integrate ``n_samples`` outputs of spacing ``dt`` with RK4 steps ``min(h_max, h_cap)``.

    With ``capped`` (what :meth:`GearCouplingRotor.advance` runs) the step is
    ``min(h_max, h_cap/λ_loc, remaining)`` with λ_loc the friction rate at the pessimistic slip
    velocity (:func:`~.equations.step_cap`, skipped where the slip velocity is so far above
    sticking that it cannot bind, :func:`~.equations.safe_slip`), so samples land on
    ``t0 + (i+1) dt``. Without ``capped`` it is fixed-step RK4 with ``ceil(dt/h_max)`` equal
    steps per sample (no cap evaluated): stable only where the coupling never sticks;
    ``benchmarks/bench_c_rk4.py`` runs it against a plain C RK4 with the C file's step.
    ``y`` (5,) is advanced in place, row i of ``Y`` (n, 13) receives the outputs
    (:func:`~.equations.outputs`) at ``t0 + (i+1) dt``, the speed ramps linearly from ``s0`` to
    ``s1`` over the block. Returns ``(good, steps)``: the number of good samples (fewer than
    ``n_samples`` if the state became non-finite or left ``|y_k| <= bound``) and the number of
    RK4 steps.
    """
    q = constants(p)
    cap = cap_constants(p)
    hm = p[I_HM]
    af = p[I_AF]
    v_safe = safe_slip(cap, h_max)
    ramp = s1 != s0
    T = dt * n_samples
    nsub = 1
    if not capped:
        nsub = max(1, int(math.ceil(dt / h_max * (1.0 - 1e-12))))
    hf = dt / nsub
    z = (y[0], y[1], y[2], y[3], y[4])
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
                sa = ramp_speed(t, t0, T, s0, s1) if ramp else s0
                phi = z[4]
                if phi != pc:
                    pc, cc, sc = phi, math.cos(phi), math.sin(phi)
                ddx, ddy = accelerations(z[0], z[1], z[2], z[3], cc, sc, sa, q)
                v_eff = pessimistic_slip(z[0], z[1], z[2], z[3], ddx, ddy, sa, hm)
                h = capped_step(h_max if v_eff >= v_safe else step_cap(v_eff, cap), h_max, rem)
                if not h > 0.0:
                    stop = True
                    break
                sm = ramp_speed(t + 0.5 * h, t0, T, s0, s1) if ramp else s0
                se = ramp_speed(t + h, t0, T, s0, s1) if ramp else s0
                p2 = phi + 0.5 * h * sa
                p4 = phi + h * sm
                c4, s4 = math.cos(p4), math.sin(p4)
                z = rk4_step_from(f, z, (z[2], z[3], ddx, ddy, sa), h, (sa, cc, sc, phi),
                                  (sm, math.cos(p2), math.sin(p2), p2), (se, c4, s4, p4), q)
                pc, cc, sc = p4, c4, s4
                t = t + h if h < rem else te
                steps += 1
        else:
            for j in range(nsub):
                t = t0 + (i * nsub + j) * hf
                sa = ramp_speed(t, t0, T, s0, s1) if ramp else s0
                sm = ramp_speed(t + 0.5 * hf, t0, T, s0, s1) if ramp else s0
                se = ramp_speed(t + hf, t0, T, s0, s1) if ramp else s0
                phi = z[4]
                if phi != pc:
                    pc, cc, sc = phi, math.cos(phi), math.sin(phi)
                p2 = phi + 0.5 * hf * sa
                p4 = phi + hf * sm
                c4, s4 = math.cos(p4), math.sin(p4)
                z = rk4_step(f, z, hf, (sa, cc, sc, phi), (sm, math.cos(p2), math.sin(p2), p2),
                             (se, c4, s4, p4), q)
                pc, cc, sc = p4, c4, s4
            steps += nsub
        if stop:
            good = i
            break
        x, yy, xd, yd, phi = z
        if not (np.isfinite(x) and np.isfinite(yy) and np.isfinite(xd) and np.isfinite(yd)
                and np.isfinite(phi)):
            good = i
            break
        if (abs(x) > bound or abs(yy) > bound or abs(xd) > bound or abs(yd) > bound
                or abs(phi) > bound):
            good = i
            break
        s = ramp_speed(te, t0, T, s0, s1) if ramp else s0
        o = outputs(x, yy, xd, yd, phi, s, q, af)
        for k in range(N_OUT):
            Y[i, k] = o[k]
    y[0], y[1], y[2], y[3], y[4] = z
    return good, steps


@njit(cache=True, nogil=True)
def gc_benettin(y, h, n_steps, n1, renorm_every, p, s, v0):  # pragma: no cover
    """Benettin's method for eq. (1) in one pass, with the log-growth at step ``n1`` as well.

    RK4 with the fixed step ``h`` at constant speed ``s`` for ``n_steps`` steps of the state and
    one tangent vector v' = J v (:func:`~.equations.tangent`, J·v without a matrix); ``v``
    starts as ``v0/|v0|`` and is renormalised every ``renorm_every`` steps, accumulating
    ``log |v|``. ``y`` (5,) is advanced in place. Returns ``(acc1, acc, fail)``: ``acc1`` the
    accumulated log-growth after step ``n1`` (``log |v|`` of the renormalised sums plus that of
    the current vector; 0 if ``n1 = 0``), ``acc`` the same after ``n_steps`` (the exponent
    times ``n_steps h``), and ``fail`` = -1, or the step count at which ``|v|`` was non-finite
    or zero at a renormalisation (the integration stops there and the accumulated values are
    0). ``n1`` must be in ``[0, n_steps]``.
    """
    q = constants(p)
    nv = np.sqrt(0.0 + v0[0] * v0[0] + v0[1] * v0[1] + v0[2] * v0[2] + v0[3] * v0[3]
                 + v0[4] * v0[4])
    u0, u1, u2, u3, u4 = v0[0] / nv, v0[1] / nv, v0[2] / nv, v0[3] / nv, v0[4] / nv
    x, yy, xd, yd, phi = y[0], y[1], y[2], y[3], y[4]
    pc, cc, sc = math.nan, 1.0, 0.0  # last angle whose cos/sin are known (none yet)
    acc = 0.0
    acc1 = 0.0
    for i in range(n_steps):
        if phi != pc:
            cc, sc = math.cos(phi), math.sin(phi)
        x, yy, xd, yd, phi, u0, u1, u2, u3, pc, cc, sc = rk4_planar_tangent_step(
            tangent, x, yy, xd, yd, phi, cc, sc, u0, u1, u2, u3, u4, h, s, q)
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

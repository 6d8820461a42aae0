"""Fixed-step Runge–Kutta–Butcher (RKB5) integrator that locates clearance edges (dead zones).

For piecewise-smooth systems whose pieces are selected by *position-type* switching variables
with three regions each (below ``lo``, between, above ``hi``): gear backlash, bearing
clearances, any dead zone. Between the edges the vector field is smooth, so a fixed-step
Runge–Kutta method keeps its order only if no step straddles an edge. This integrator

1. takes a trial step with every region frozen (each piece is extended beyond its region, so
   the trial step integrates a smooth field),
2. checks, on the cubic Hermite interpolant of each switching position (end-point positions
   and velocities, no extra evaluations), whether the position left its region inside the step
   (including a grazing excursion that returns before the step ends),
3. if so, refines the earliest exit time with Newton iterations on the frozen-piece step itself
   (the derivative of the position is its velocity state), steps exactly onto the edge, switches
   that variable's region by the crossing direction, and integrates the rest of the step.

The step formula is the 6-stage fifth-order Runge–Kutta–Butcher method printed in paper 002
(eqs. 15-16)::

    y+ = y + h (7 k1 + 32 k3 + 12 k4 + 32 k5 + 7 k6) / 90,  nodes c = 0, 1/4, 1/4, 1/2, 3/4, 1.

Function arguments follow ``rotor_twin.integrate.rk4`` (numba first-class functions), with the
frozen regions added:

* ``rhs(t, y, s, p, mode, dydt)``: the vector field of the piece ``mode`` (int64 array, one
  entry -1/0/+1 per switching variable), valid also outside that piece's region.
* ``out(t, y, s, p, row)``: one output row.
* ``jac(t, y, s, p, mode, J)``: ∂f/∂y of the piece ``mode``.

Switching variable ``j`` is the state ``y[pos[j]]`` with time derivative ``y[vel[j]]`` and edges
``lo[j] <= hi[j]``. The vector field must be *continuous* across every edge (true for dead
zones: the force is continuous, only its slope jumps). Then the saltation matrix of the tangent
dynamics at an edge is the identity, so the tangent vector in :func:`rkb5_event_benettin` is
propagated with the Jacobian of the current piece and simply continues across an edge.

Numba caches each compiled function by its own file only: the cached kernels of
``rotor_twin.models.gear_pair`` (``gp_rkb5_block``) compile ``first_exit`` into themselves, so
after editing this file delete ``rotor_twin/models/__pycache__/gear_pair.*.nb[ic]``, or
they keep the old code.
"""
from __future__ import annotations

import numpy as np
from numba import njit

# Butcher tableau of the paper's RKB5 (paper 002, eq. 16)
_C2, _C3, _C4, _C5 = 0.25, 0.25, 0.5, 0.75
_MAX_EVENTS_PER_STEP = 32


@njit(cache=True)
def set_regions(y, pos, lo, hi, mode):  # pragma: no cover
    """Regions of the switching variables from the positions (+1 above hi, -1 below lo, 0 in)."""
    for j in range(pos.shape[0]):
        x = y[pos[j]]
        if x > hi[j]:
            mode[j] = 1
        elif x < lo[j]:
            mode[j] = -1
        else:
            mode[j] = 0


@njit(cache=False)  # takes functions: not cacheable across processes
def rkb5_step(rhs, t, y, h, sa, sdot, p, mode, K, tmp, yout):  # pragma: no cover
    """One RKB5 step of the frozen piece ``mode``: ``yout`` = y(t + h), speed sa + sdot (τ - t)."""
    m = y.shape[0]
    k1, k2, k3, k4, k5, k6 = K[0], K[1], K[2], K[3], K[4], K[5]
    rhs(t, y, sa, p, mode, k1)
    for q in range(m):
        tmp[q] = y[q] + h * 0.25 * k1[q]
    rhs(t + _C2 * h, tmp, sa + sdot * _C2 * h, p, mode, k2)
    for q in range(m):
        tmp[q] = y[q] + h * 0.125 * (k1[q] + k2[q])
    rhs(t + _C3 * h, tmp, sa + sdot * _C3 * h, p, mode, k3)
    for q in range(m):
        tmp[q] = y[q] + h * (k3[q] - 0.5 * k2[q])
    rhs(t + _C4 * h, tmp, sa + sdot * _C4 * h, p, mode, k4)
    for q in range(m):
        tmp[q] = y[q] + h * (3.0 * k1[q] + 9.0 * k4[q]) / 16.0
    rhs(t + _C5 * h, tmp, sa + sdot * _C5 * h, p, mode, k5)
    for q in range(m):
        tmp[q] = y[q] + h * (-3.0 * k1[q] + 2.0 * k2[q] + 12.0 * (k3[q] - k4[q])
                             + 8.0 * k5[q]) / 7.0
    rhs(t + h, tmp, sa + sdot * h, p, mode, k6)
    for q in range(m):
        yout[q] = y[q] + h * (7.0 * (k1[q] + k6[q]) + 32.0 * (k3[q] + k5[q])
                              + 12.0 * k4[q]) / 90.0


@njit(cache=True)
def _stage(y, h, K, i, out):  # pragma: no cover
    """Stage-``i`` argument y + h Σ_j a_ij K_j of the RKB5 tableau (reads only rows j < i)."""
    for q in range(y.shape[0]):
        if i == 1:
            d = 0.25 * K[0, q]
        elif i == 2:
            d = 0.125 * (K[0, q] + K[1, q])
        elif i == 3:
            d = K[2, q] - 0.5 * K[1, q]
        elif i == 4:
            d = (3.0 * K[0, q] + 9.0 * K[3, q]) / 16.0
        else:
            d = (-3.0 * K[0, q] + 2.0 * K[1, q] + 12.0 * (K[2, q] - K[3, q]) + 8.0 * K[4, q]) / 7.0
        out[q] = y[q] + h * d


@njit(cache=False)  # takes functions: not cacheable across processes
def rkb5_tangent_step(rhs, jac, t, y, v, h, sa, sdot, p, mode, K, KV, J, tmp, tv, yout,
                      vout):  # pragma: no cover
    """One RKB5 step of state and tangent vector (the exact derivative of the step map).

    Stage i evaluates f and its Jacobian at the stage state and the tangent stage
    k_v,i = J(stage_i) (v + h Σ_j a_ij k_v,j); only already computed stages are read.
    """
    m = y.shape[0]
    for i in range(6):
        if i == 0:
            ci = 0.0
            for q in range(m):
                tmp[q] = y[q]
                tv[q] = v[q]
        else:
            ci = _C2 if i == 1 else (_C3 if i == 2 else (_C4 if i == 3 else (
                _C5 if i == 4 else 1.0)))
            _stage(y, h, K, i, tmp)
            _stage(v, h, KV, i, tv)
        s = sa + sdot * ci * h
        rhs(t + ci * h, tmp, s, p, mode, K[i])
        jac(t + ci * h, tmp, s, p, mode, J)
        for a in range(m):
            acc = 0.0
            for b in range(m):
                acc += J[a, b] * tv[b]
            KV[i, a] = acc
    for q in range(m):
        yout[q] = y[q] + h * (7.0 * (K[0, q] + K[5, q]) + 32.0 * (K[2, q] + K[4, q])
                              + 12.0 * K[3, q]) / 90.0
        vout[q] = v[q] + h * (7.0 * (KV[0, q] + KV[5, q]) + 32.0 * (KV[2, q] + KV[4, q])
                              + 12.0 * KV[3, q]) / 90.0


@njit(cache=True)
def _hermite(x0, d0, x1, d1, th):  # pragma: no cover
    t2 = th * th
    t3 = t2 * th
    return ((2.0 * t3 - 3.0 * t2 + 1.0) * x0 + (t3 - 2.0 * t2 + th) * d0
            + (-2.0 * t3 + 3.0 * t2) * x1 + (t3 - t2) * d1)


@njit(cache=True)
def _hermite_d(x0, d0, x1, d1, th):  # pragma: no cover
    t2 = th * th
    return ((6.0 * t2 - 6.0 * th) * x0 + (3.0 * t2 - 4.0 * th + 1.0) * d0
            + (-6.0 * t2 + 6.0 * th) * x1 + (3.0 * t2 - 2.0 * th) * d1)


@njit(cache=True)
def first_exit(x0, d0, x1, d1, level, sgn):  # pragma: no cover
    """Earliest θ in [0, 1] where ``sgn (X(θ) - level)`` becomes > 0 on the Hermite cubic X.

    ``X`` interpolates positions ``x0, x1`` and scaled derivatives ``d0 = h v0, d1 = h v1``.
    Returns -1 if the cubic stays inside (``<= 0``) over the whole step. The cubic is split at
    its critical points into monotone pieces, which are searched in order by bisection, so an
    excursion that leaves and re-enters within one step (grazing) is found too.
    """
    # critical points: X'(θ) = a θ² + b θ + c; the piece ends 0 <= r1 < r2 <= 1 in scalars
    # (no array: this runs at every step that may cross an edge)
    a = 6.0 * x0 + 3.0 * d0 - 6.0 * x1 + 3.0 * d1
    b = -6.0 * x0 - 4.0 * d0 + 6.0 * x1 - 2.0 * d1
    c = d0
    cr1 = 1.0
    cr2 = 1.0
    n = 1
    if abs(a) > 1e-300:
        disc = b * b - 4.0 * a * c
        if disc > 0.0:
            sq = np.sqrt(disc)
            r1 = (-b - sq) / (2.0 * a)
            r2 = (-b + sq) / (2.0 * a)
            if r1 > r2:
                r1, r2 = r2, r1
            if 0.0 < r1 < 1.0:
                cr1 = r1
                n += 1
            if 0.0 < r2 < 1.0:
                if n == 1:
                    cr1 = r2
                else:
                    cr2 = r2
                n += 1
    elif abs(b) > 1e-300:
        r1 = -c / b
        if 0.0 < r1 < 1.0:
            cr1 = r1
            n += 1
    # pieces [0, cr1], [cr1, cr2], [cr2, 1] of which the first n are real (cr = 1 beyond)
    for i in range(n):
        if i == 0:
            ta = 0.0
            tb = cr1
        elif i == 1:
            ta = cr1
            tb = cr2
        else:
            ta = cr2
            tb = 1.0
        ga = sgn * (_hermite(x0, d0, x1, d1, ta) - level)
        gb = sgn * (_hermite(x0, d0, x1, d1, tb) - level)
        if ga > 0.0:
            if i == 0:
                # outside at the start: leaving now, unless moving back inside
                if sgn * d0 > 0.0 or gb > ga:
                    return 0.0
                continue
            return ta
        if gb > 0.0:
            return _bisect(x0, d0, x1, d1, level, sgn, ta, tb)
    return -1.0


@njit(cache=True)
def _bisect(x0, d0, x1, d1, level, sgn, ta, tb):  # pragma: no cover
    """Bisection for the exit on [ta, tb], g(ta) <= 0 < g(tb), to a bracket < 1e-15 (<= 60).

    Three halvings per round: the midpoint and the midpoints of both possible next brackets
    (7 cubic evaluations, independent, so they run in parallel) are evaluated first and the
    decisions taken after. The midpoints and the decisions are those of the plain one-level
    loop, so the result is the same to the last bit; only the latency per halving is shorter.
    """
    for _ in range(20):
        tm = 0.5 * (ta + tb)
        tl = 0.5 * (ta + tm)
        tr = 0.5 * (tm + tb)
        tll = 0.5 * (ta + tl)
        tlr = 0.5 * (tl + tm)
        trl = 0.5 * (tm + tr)
        trr = 0.5 * (tr + tb)
        gm = sgn * (_hermite(x0, d0, x1, d1, tm) - level)
        gl = sgn * (_hermite(x0, d0, x1, d1, tl) - level)
        gr = sgn * (_hermite(x0, d0, x1, d1, tr) - level)
        gll = sgn * (_hermite(x0, d0, x1, d1, tll) - level)
        glr = sgn * (_hermite(x0, d0, x1, d1, tlr) - level)
        grl = sgn * (_hermite(x0, d0, x1, d1, trl) - level)
        grr = sgn * (_hermite(x0, d0, x1, d1, trr) - level)
        if gm > 0.0:
            tb = tm
            t2, g2, t3a, g3a, t3b, g3b = tl, gl, tll, gll, tlr, glr
        else:
            ta = tm
            t2, g2, t3a, g3a, t3b, g3b = tr, gr, trl, grl, trr, grr
        if tb - ta < 1e-15:
            break
        if g2 > 0.0:
            tb = t2
            t3, g3 = t3a, g3a
        else:
            ta = t2
            t3, g3 = t3b, g3b
        if tb - ta < 1e-15:
            break
        if g3 > 0.0:
            tb = t3
        else:
            ta = t3
        if tb - ta < 1e-15:
            break
    return tb


@njit(cache=True)
def _may_exit(y, yn, h, pos, vel, lo, hi, mode):  # pragma: no cover
    """Cheap test: can any switching position have left its region during the trial step?

    The cubic Hermite interpolant lies within [min(x0, x1) - r, max(x0, x1) + r] with
    r = 4/27 (|d0| + |d1|), so a step whose bounds stay inside the region has no exit.
    """
    for j in range(pos.shape[0]):
        x0 = y[pos[j]]
        x1 = yn[pos[j]]
        r = 0.15 * h * (abs(y[vel[j]]) + abs(yn[vel[j]]))
        mj = mode[j]
        if mj == 0:
            if max(x0, x1) + r > hi[j] or min(x0, x1) - r < lo[j]:
                return True
        elif mj > 0:
            if min(x0, x1) - r <= hi[j]:
                return True
        elif max(x0, x1) + r >= lo[j]:
            return True
    return False


@njit(cache=True)
def _earliest_exit(y, yn, h, pos, vel, lo, hi, mode):  # pragma: no cover
    """(θ, j, level, sgn) of the earliest region exit over the trial step, θ = -1 if none."""
    best = 2.0
    bj = -1
    blev = 0.0
    bsgn = 0.0
    for j in range(pos.shape[0]):
        x0 = y[pos[j]]
        x1 = yn[pos[j]]
        d0 = h * y[vel[j]]
        d1 = h * yn[vel[j]]
        m = mode[j]
        if m == 0:
            th = first_exit(x0, d0, x1, d1, hi[j], 1.0)
            if 0.0 <= th < best:
                best, bj, blev, bsgn = th, j, hi[j], 1.0
            th = first_exit(x0, d0, x1, d1, lo[j], -1.0)
            if 0.0 <= th < best:
                best, bj, blev, bsgn = th, j, lo[j], -1.0
        elif m > 0:
            th = first_exit(x0, d0, x1, d1, hi[j], -1.0)
            if 0.0 <= th < best:
                best, bj, blev, bsgn = th, j, hi[j], -1.0
        else:
            th = first_exit(x0, d0, x1, d1, lo[j], 1.0)
            if 0.0 <= th < best:
                best, bj, blev, bsgn = th, j, lo[j], 1.0
    if bj < 0:
        return -1.0, -1, 0.0, 0.0
    return best, bj, blev, bsgn


@njit(cache=True)
def _switch(mode, j, sgn):  # pragma: no cover
    if mode[j] == 0:
        mode[j] = 1 if sgn > 0.0 else -1
    else:
        mode[j] = 0


@njit(cache=False)  # takes functions: not cacheable across processes
def _newton_edge(rhs, tc, y, rem, sc, sdot, p, mode, K, tmp, yn, th, j, lev, pos,
                 vel):  # pragma: no cover
    """Refine the edge time θ (fraction of ``rem``) by Newton on the frozen-piece step."""
    tol = 1e-13 * (1.0 + abs(lev))
    for _ in range(5):
        rkb5_step(rhs, tc, y, th * rem, sc, sdot, p, mode, K, tmp, yn)
        g = yn[pos[j]] - lev
        if abs(g) <= tol:
            break
        dg = rem * yn[vel[j]]
        if dg == 0.0:
            break
        thn = th - g / dg
        if thn <= 0.0 or thn > 1.0:
            break
        th = thn
    return th


@njit(cache=False)  # takes functions: not cacheable across processes
def _advance_state(rhs, t, y, h, sa, sdot, p, pos, vel, lo, hi, mode, K, tmp,
                   yn):  # pragma: no cover
    """Advance the state by ``h`` locating every edge crossing; returns the number handled."""
    m = y.shape[0]
    rem = h
    tc = t
    sc = sa
    events = 0
    while rem > 0.0:
        rkb5_step(rhs, tc, y, rem, sc, sdot, p, mode, K, tmp, yn)
        th, j, lev, sgn = _earliest_exit(y, yn, rem, pos, vel, lo, hi, mode)
        if th < 0.0 or events >= _MAX_EVENTS_PER_STEP:
            for q in range(m):
                y[q] = yn[q]
            if events >= _MAX_EVENTS_PER_STEP:
                set_regions(y, pos, lo, hi, mode)
            break
        events += 1
        if th * rem <= 1e-13 * h:
            _switch(mode, j, sgn)  # already on the edge and leaving: switch, no motion
            continue
        th = _newton_edge(rhs, tc, y, rem, sc, sdot, p, mode, K, tmp, yn, th, j, lev, pos, vel)
        for q in range(m):
            y[q] = yn[q]
        _switch(mode, j, sgn)
        dt_done = th * rem
        tc += dt_done
        sc += sdot * dt_done
        rem -= dt_done
        if rem <= 1e-13 * h:
            break
    return events


@njit(cache=False)  # takes functions: not cacheable across processes
def _advance_tangent(rhs, jac, t, y, v, h, s, p, pos, vel, lo, hi, mode, K, KV, J, tmp, tv, yn,
                     vn):  # pragma: no cover
    """Advance state and tangent by ``h`` at constant speed, locating every edge crossing."""
    m = y.shape[0]
    rem = h
    tc = t
    events = 0
    while rem > 0.0:
        rkb5_step(rhs, tc, y, rem, s, 0.0, p, mode, K, tmp, yn)
        if _may_exit(y, yn, rem, pos, vel, lo, hi, mode):
            th, j, lev, sgn = _earliest_exit(y, yn, rem, pos, vel, lo, hi, mode)
        else:
            th, j, lev, sgn = -1.0, -1, 0.0, 0.0
        if th < 0.0 or events >= _MAX_EVENTS_PER_STEP:
            rkb5_tangent_step(rhs, jac, tc, y, v, rem, s, 0.0, p, mode, K, KV, J, tmp, tv, yn, vn)
            for q in range(m):
                y[q] = yn[q]
                v[q] = vn[q]
            if events >= _MAX_EVENTS_PER_STEP:
                set_regions(y, pos, lo, hi, mode)
            break
        events += 1
        if th * rem <= 1e-13 * h:
            _switch(mode, j, sgn)
            continue
        th = _newton_edge(rhs, tc, y, rem, s, 0.0, p, mode, K, tmp, yn, th, j, lev, pos, vel)
        rkb5_tangent_step(rhs, jac, tc, y, v, th * rem, s, 0.0, p, mode, K, KV, J, tmp, tv, yn,
                          vn)
        for q in range(m):
            y[q] = yn[q]
            v[q] = vn[q]
        _switch(mode, j, sgn)
        dt_done = th * rem
        tc += dt_done
        rem -= dt_done
        if rem <= 1e-13 * h:
            break
    return events


@njit(cache=False)  # takes functions: not cacheable across processes
def rkb5_event_block(rhs, out, y, pos, vel, lo, hi, t0, dt, n_samples, substeps, p, s0, s1, Y,
                     bound, locate):  # pragma: no cover
    """Integrate ``n_samples`` output samples of spacing ``dt`` with ``substeps`` RKB5 steps each.

    The speed ramps linearly from ``s0`` at ``t0`` to ``s1`` at ``t0 + n_samples dt``. ``y`` is
    updated in place; row ``i`` of ``Y`` gets the outputs at ``t0 + (i+1) dt``. With ``locate``
    every clearance-edge crossing is located (module docstring); without it the regions are
    re-read at each step start (a plain fixed-step scheme, kept for comparison). Returns
    ``(good, events)``: the number of good samples (less than ``n_samples`` if the state left
    ``|y| <= bound`` or became non-finite) and the number of located edge crossings.
    """
    m = y.shape[0]
    h = dt / substeps
    T = dt * n_samples
    sdot = (s1 - s0) / T if T > 0.0 else 0.0
    K = np.empty((6, m))
    tmp = np.empty(m)
    yn = np.empty(m)
    mode = np.empty(pos.shape[0], dtype=np.int64)
    set_regions(y, pos, lo, hi, mode)
    events = 0
    for i in range(n_samples):
        for k in range(substeps):
            tau = (i * substeps + k) * h
            if not locate:
                set_regions(y, pos, lo, hi, mode)  # plain fixed step: regions at the step start
            rkb5_step(rhs, t0 + tau, y, h, s0 + sdot * tau, sdot, p, mode, K, tmp, yn)
            if locate and _may_exit(y, yn, h, pos, vel, lo, hi, mode):
                events += _advance_state(rhs, t0 + tau, y, h, s0 + sdot * tau, sdot, p, pos, vel,
                                         lo, hi, mode, K, tmp, yn)
            else:
                for q in range(m):
                    y[q] = yn[q]
        for q in range(m):
            if not np.isfinite(y[q]) or abs(y[q]) > bound:
                return i, events
        te = t0 + (i + 1) * dt
        out(te, y, s0 + sdot * (i + 1) * dt, p, Y[i])
    return n_samples, events


@njit(cache=False)  # takes functions: not cacheable across processes
def rkb5_event_benettin(rhs, jac, y, pos, vel, lo, hi, t0, h, n_steps, renorm_every, p, s, v0,
                        bound):  # pragma: no cover
    """Largest Lyapunov exponent (Benettin) of a piecewise-smooth continuous field, RKB5 + events.

    State and one tangent vector are advanced together with the same RKB5 stages (the tangent
    is the exact derivative of the discrete step map inside each piece); edges are located as in
    :func:`rkb5_event_block` and the tangent crosses them unchanged (identity saltation for a
    continuous field). ``v`` is renormalised every ``renorm_every`` steps and ``log |v|``
    accumulated. Returns ``(lambda, ok)``, lambda in 1/(time unit of ``rhs``); ``ok`` is False
    if the state or tangent stopped being finite or the state left ``|y| <= bound``.
    """
    m = y.shape[0]
    v = v0.copy()
    nv = np.sqrt(np.sum(v * v))
    for q in range(m):
        v[q] /= nv
    K = np.empty((6, m))
    KV = np.empty((6, m))
    J = np.empty((m, m))
    tmp = np.empty(m)
    tv = np.empty(m)
    yn = np.empty(m)
    vn = np.empty(m)
    mode = np.empty(pos.shape[0], dtype=np.int64)
    set_regions(y, pos, lo, hi, mode)
    acc = 0.0
    for i in range(n_steps):
        _advance_tangent(rhs, jac, t0 + i * h, y, v, h, s, p, pos, vel, lo, hi, mode, K, KV, J,
                         tmp, tv, yn, vn)
        if (i + 1) % renorm_every == 0 or i == n_steps - 1:
            nv = np.sqrt(np.sum(v * v))
            if not np.isfinite(nv) or nv == 0.0:
                return 0.0, False
            for q in range(m):
                if not np.isfinite(y[q]) or abs(y[q]) > bound:
                    return 0.0, False
            acc += np.log(nv)
            for q in range(m):
                v[q] /= nv
    return acc / (n_steps * h), True

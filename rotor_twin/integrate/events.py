"""Fixed-step Runge–Kutta–Butcher (RKB5) integration that locates clearance edges (dead zones).

For piecewise-smooth systems whose pieces are selected by *position-type* switching variables
with three regions each (below ``lo``, between, above ``hi``): gear backlash, bearing
clearances, any dead zone. Between the edges the vector field is smooth, so a fixed-step
Runge–Kutta method keeps its order only if no step straddles an edge. The building blocks here

1. take a trial step with every region frozen (each piece is extended beyond its region, so
   the trial step integrates a smooth field): :func:`rkb5_step`;
2. check, on the cubic Hermite interpolant of each switching position (end-point positions
   and velocities, no extra evaluations), whether the position left its region inside the step
   (including a grazing excursion that returns before the step ends): :func:`may_exit` (a
   cheap bound) and :func:`earliest_exit` (the root search :func:`first_exit`);
3. if so, refine the earliest exit time with Newton iterations on the frozen-piece step itself
   (the derivative of the position is its velocity state), step exactly onto the edge, switch
   that variable's region by the crossing direction, and integrate the rest of the step:
   :func:`finish_step` (state only) and :func:`tangent_advance` (state and tangent vector).

The step formula is the 6-stage fifth-order Runge–Kutta–Butcher method printed in paper 002
(eqs. 15-16)::

    y+ = y + h (7 k1 + 32 k3 + 12 k4 + 32 k5 + 7 k6) / 90,  nodes c = 0, 1/4, 1/4, 1/2, 3/4, 1.

**Tuples, not arrays.** The state, the tangent vector and the regions are numba tuples (the
state of a 7-DOF model lives in registers, with no store/load round trip per stage), so a
model's block kernel built from these blocks runs about as fast as one written out by hand (the
gear pair's: within 2 %, docs/models/gear_pair.md). The
model supplies its physics as first-class functions (``@njit(inline="always")``), called with
the model's kernel as a module global. Every block that takes a function is
``inline="always"``: inlined into the model's ``@njit(cache=True)`` kernel, the function is a
static call there, so numba caches the kernel (a function passed at run time to a compiled
callee would be a dynamic address, which numba cannot cache). A model that wants a path
compiled once (e.g. :func:`finish_step`, the rare path) wraps it in its own cached function.

* ``f(u, k, s, mode, ctx, prev) -> (du, aux)``: the vector field of the piece ``mode`` (a tuple
  of -1/0/+1, one per switching variable; the piece extended beyond its region) at stage ``k``
  (0..5) of a step, speed ``s``. ``ctx`` is the model's constant data (parameters, a rotating
  phase, ...); ``aux`` is any value the model carries from one stage to the next (``prev``: the
  previous stage's ``aux``, ``aux0`` for the first stage), e.g. a forcing term memoised on the
  phase it was computed at.
* ``jvp(u, v, mode, ctx) -> dv``: the tangent dynamics ∂f/∂u · v of the piece ``mode``.

:func:`rkb5_event_benettin` takes the model's :func:`tangent_advance` wrapped in a cached
function of its own (one compilation of the step, called from the Benettin loop).

Switching variable ``j`` is the state ``y[pos[j]]`` with time derivative ``y[vel[j]]`` and edges
``lo[j] <= hi[j]`` (``pos``, ``vel``, ``lo``, ``hi`` tuples). The speed follows
``rotor_twin.integrate.ramp.ramp_speed`` over ``ramp = (t0, T, s0, s1)`` (``T = 0``: constant
``s1``). The vector field must be *continuous* across every edge (true for dead zones: the force
is continuous, only its slope jumps). Then the saltation matrix of the tangent dynamics at an
edge is the identity, so the tangent vector in :func:`rkb5_event_benettin` is propagated with
the Jacobian of the current piece and simply continues across an edge.
"""
from __future__ import annotations

from typing import Any

import numpy as np
from numba import njit
from numba.cpython.unsafe import tuple as _unsafe_tuple

from rotor_twin.integrate.ramp import ramp_speed

__all__ = ["MAX_EVENTS_PER_STEP", "earliest_exit", "finish_step", "first_exit", "may_exit",
           "regions", "rkb5_event_benettin", "rkb5_step", "rkb5_tangent_step", "switch",
           "tangent_advance"]

# (tup, index, value) -> a copy of the tuple with one item replaced (a numba intrinsic; Any: its
# Python-level signature carries numba's typing context as the first parameter)
tuple_setitem: Any = _unsafe_tuple.tuple_setitem

# Butcher tableau of the paper's RKB5 (paper 002, eq. 16): the nodes
_C2, _C3, _C4, _C5 = 0.25, 0.25, 0.5, 0.75
MAX_EVENTS_PER_STEP = 32
"""Edge crossings located per step at most (then the regions are re-read from the state)."""


# ------------------------------------------------------------------ stage arguments (tableau)
# y + h Σ_j a_ij k_j, one function per stage of the RKB5 tableau, element by element (the
# operations and their order are those of the printed formula, so every model gets the same
# rounding).


@njit(inline="always")
def _arg2(y, h, a):  # pragma: no cover
    hq = h * 0.25
    u = y
    for q in range(len(y)):
        u = tuple_setitem(u, q, y[q] + hq * a[q])
    return u


@njit(inline="always")
def _arg3(y, h, a, b):  # pragma: no cover
    he = h * 0.125
    u = y
    for q in range(len(y)):
        u = tuple_setitem(u, q, y[q] + he * (a[q] + b[q]))
    return u


@njit(inline="always")
def _arg4(y, h, b, c):  # pragma: no cover
    u = y
    for q in range(len(y)):
        u = tuple_setitem(u, q, y[q] + h * (c[q] - 0.5 * b[q]))
    return u


@njit(inline="always")
def _arg5(y, h, a, d):  # pragma: no cover
    u = y
    for q in range(len(y)):
        u = tuple_setitem(u, q, y[q] + h * (3.0 * a[q] + 9.0 * d[q]) / 16.0)
    return u


@njit(inline="always")
def _arg6(y, h, a, b, c, d, e):  # pragma: no cover
    u = y
    for q in range(len(y)):
        u = tuple_setitem(u, q, y[q] + h * (-3.0 * a[q] + 2.0 * b[q] + 12.0 * (c[q] - d[q])
                                            + 8.0 * e[q]) / 7.0)
    return u


@njit(inline="always")
def _arg6_tangent(y, h, a, b, c, d, e):  # pragma: no cover
    """Stage 6 as the tangent step forms it: y + h ((...)/7) (stages 2-5 agree bit for bit)."""
    u = y
    for q in range(len(y)):
        u = tuple_setitem(u, q, y[q] + h * ((-3.0 * a[q] + 2.0 * b[q] + 12.0 * (c[q] - d[q])
                                             + 8.0 * e[q]) / 7.0))
    return u


@njit(inline="always")
def _update(y, h, a, c, d, e, f):  # pragma: no cover
    u = y
    for q in range(len(y)):
        u = tuple_setitem(u, q, y[q] + h * (7.0 * (a[q] + f[q]) + 32.0 * (c[q] + e[q])
                                            + 12.0 * d[q]) / 90.0)
    return u


# ----------------------------------------------------------------------------- the step


@njit(inline="always")
def rkb5_step(f, y, h, t, ramp, mode, ctx, aux0):  # pragma: no cover
    """One RKB5 step (paper 002, eqs. 15-16) of the frozen piece ``mode``: y(t + h) from y(t)."""
    t0, T, s0, s1 = ramp
    a, x = f(y, 0, ramp_speed(t, t0, T, s0, s1), mode, ctx, aux0)
    u = _arg2(y, h, a)
    s2 = ramp_speed(t + _C2 * h, t0, T, s0, s1)  # the node of stages 2 and 3 (c2 = c3)
    b, x = f(u, 1, s2, mode, ctx, x)
    u = _arg3(y, h, a, b)
    c, x = f(u, 2, s2, mode, ctx, x)
    u = _arg4(y, h, b, c)
    d, x = f(u, 3, ramp_speed(t + _C4 * h, t0, T, s0, s1), mode, ctx, x)
    u = _arg5(y, h, a, d)
    e, x = f(u, 4, ramp_speed(t + _C5 * h, t0, T, s0, s1), mode, ctx, x)
    u = _arg6(y, h, a, b, c, d, e)
    g, x = f(u, 5, ramp_speed(t + h, t0, T, s0, s1), mode, ctx, x)
    return _update(y, h, a, c, d, e, g)


@njit(inline="always")
def rkb5_tangent_step(f, jvp, y, v, h, s, mode, ctx, aux0):  # pragma: no cover
    """One RKB5 step of state and tangent vector at constant speed ``s``: (y(t+h), v(t+h)).

    The tangent is the exact derivative of the discrete step map: stage i evaluates f and the
    tangent stage k_v,i = J(stage_i) (v + h Σ_j a_ij k_v,j) of the piece ``mode``.
    """
    a, x = f(y, 0, s, mode, ctx, aux0)
    va = jvp(y, v, mode, ctx)
    u = _arg2(y, h, a)
    w = _arg2(v, h, va)
    b, x = f(u, 1, s, mode, ctx, x)
    vb = jvp(u, w, mode, ctx)
    u = _arg3(y, h, a, b)
    w = _arg3(v, h, va, vb)
    c, x = f(u, 2, s, mode, ctx, x)
    vc = jvp(u, w, mode, ctx)
    u = _arg4(y, h, b, c)
    w = _arg4(v, h, vb, vc)
    d, x = f(u, 3, s, mode, ctx, x)
    vd = jvp(u, w, mode, ctx)
    u = _arg5(y, h, a, d)
    w = _arg5(v, h, va, vd)
    e, x = f(u, 4, s, mode, ctx, x)
    ve = jvp(u, w, mode, ctx)
    u = _arg6_tangent(y, h, a, b, c, d, e)
    w = _arg6_tangent(v, h, va, vb, vc, vd, ve)
    g, x = f(u, 5, s, mode, ctx, x)
    vg = jvp(u, w, mode, ctx)
    return _update(y, h, a, c, d, e, g), _update(v, h, va, vc, vd, ve, vg)


# --------------------------------------------------------------------- regions and edges


@njit(inline="always")
def regions(y, pos, lo, hi):  # pragma: no cover
    """Regions of the switching variables from the positions (+1 above hi, -1 below lo, 0 in)."""
    mode = pos
    for j in range(len(pos)):
        x = y[pos[j]]
        r = 0
        if x > hi[j]:
            r = 1
        elif x < lo[j]:
            r = -1
        mode = tuple_setitem(mode, j, r)
    return mode


@njit(inline="always")
def switch(mode, j, sgn):  # pragma: no cover
    """Region change of variable ``j`` at its edge: enter the contact by ``sgn``, or leave it."""
    if mode[j] == 0:
        r = 1 if sgn > 0.0 else -1
    else:
        r = 0
    return tuple_setitem(mode, j, r)


@njit(cache=True)
def _hermite(x0, d0, x1, d1, th):  # pragma: no cover
    t2 = th * th
    t3 = t2 * th
    return ((2.0 * t3 - 3.0 * t2 + 1.0) * x0 + (t3 - 2.0 * t2 + th) * d0
            + (-2.0 * t3 + 3.0 * t2) * x1 + (t3 - t2) * d1)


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


@njit(inline="always")
def may_exit(y, yn, h, pos, vel, lo, hi, mode):  # pragma: no cover
    """Cheap test: can any switching position have left its region during the trial step?

    The cubic Hermite interpolant lies within [min(x0, x1) - r, max(x0, x1) + r] with
    r = 4/27 (|d0| + |d1|), so a step whose bounds stay inside the region has no exit.
    """
    for j in range(len(pos)):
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


@njit(inline="always")
def earliest_exit(y, yn, h, pos, vel, lo, hi, mode):  # pragma: no cover
    """(θ, j, level, sgn) of the earliest region exit over the trial step, θ = -1 if none."""
    best = 2.0
    bj = -1
    blev = 0.0
    bsgn = 0.0
    for j in range(len(pos)):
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


# --------------------------------------------------------------- steps across the edges


@njit(inline="always")
def _newton_edge(f, y, th, rem, t, ramp, mode, ctx, aux0, j, lev, pos,
                 vel):  # pragma: no cover
    """Newton on the frozen-piece step for the edge time θ (fraction of ``rem``).

    Returns ``(θ, y(t + θ_last rem))``: the last iterate and the step of the iterate before it
    (equal unless the five iterations ran out).
    """
    tol = 1e-13 * (1.0 + abs(lev))
    yn = y
    for _ in range(5):
        yn = rkb5_step(f, y, th * rem, t, ramp, mode, ctx, aux0)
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
    return th, yn


@njit(inline="always")
def finish_step(f, y, yn, h, t, ramp, mode, ctx, aux0, pos, vel, lo, hi):  # pragma: no cover
    """Finish a step of length ``h`` from ``y`` at ``t`` whose trial step ``yn`` may leave a region.

    Every edge crossing within the step is located (the earliest exit, Newton onto the edge,
    switch, the rest of the step), at most :data:`MAX_EVENTS_PER_STEP`. Returns
    ``(state, mode, number of located crossings)``.
    """
    rem = h
    tc = t
    events = 0
    first = True
    while rem > 0.0:
        if not first:
            yn = rkb5_step(f, y, rem, tc, ramp, mode, ctx, aux0)
        first = False
        th, j, lev, sgn = earliest_exit(y, yn, rem, pos, vel, lo, hi, mode)
        if th < 0.0 or events >= MAX_EVENTS_PER_STEP:
            y = yn
            if events >= MAX_EVENTS_PER_STEP:
                mode = regions(y, pos, lo, hi)
            break
        events += 1
        if th * rem <= 1e-13 * h:
            mode = switch(mode, j, sgn)  # already on the edge and leaving: switch, no motion
            continue
        th, yn = _newton_edge(f, y, th, rem, tc, ramp, mode, ctx, aux0, j, lev, pos, vel)
        y = yn
        mode = switch(mode, j, sgn)
        dt_done = th * rem
        tc += dt_done
        rem -= dt_done
        if rem <= 1e-13 * h:
            break
    return y, mode, events


@njit(inline="always")
def tangent_advance(f, jvp, y, v, h, s, mode, ctx, aux0, pos, vel, lo, hi):  # pragma: no cover
    """Advance state and tangent by ``h`` at constant speed ``s``, locating every edge crossing.

    Returns ``(state, tangent, mode, number of located crossings)``; the tangent crosses an edge
    unchanged (identity saltation, module docstring).
    """
    ramp = (0.0, 0.0, s, s)
    rem = h
    tc = 0.0
    events = 0
    while rem > 0.0:
        yn = rkb5_step(f, y, rem, tc, ramp, mode, ctx, aux0)
        if may_exit(y, yn, rem, pos, vel, lo, hi, mode):
            th, j, lev, sgn = earliest_exit(y, yn, rem, pos, vel, lo, hi, mode)
        else:
            th, j, lev, sgn = -1.0, -1, 0.0, 0.0
        last = th < 0.0 or events >= MAX_EVENTS_PER_STEP
        if last:
            hs = rem  # no crossing left: the rest of the step
        else:
            events += 1
            if th * rem <= 1e-13 * h:
                mode = switch(mode, j, sgn)
                continue
            th, _ = _newton_edge(f, y, th, rem, tc, ramp, mode, ctx, aux0, j, lev, pos, vel)
            hs = th * rem  # onto the edge
        y, v = rkb5_tangent_step(f, jvp, y, v, hs, s, mode, ctx, aux0)  # one call site: code size
        if last:
            if events >= MAX_EVENTS_PER_STEP:
                mode = regions(y, pos, lo, hi)
            break
        mode = switch(mode, j, sgn)
        dt_done = th * rem
        tc += dt_done
        rem -= dt_done
        if rem <= 1e-13 * h:
            break
    return y, v, mode, events


@njit(inline="always")
def rkb5_event_benettin(advance, y, v0, mode, data, h, n_steps, renorm_every,
                        bound):  # pragma: no cover
    """Largest Lyapunov exponent (Benettin) of a piecewise-smooth continuous field, RKB5 + events.

    State ``y`` and one tangent vector (``v0``, normalised first) are advanced together over
    ``n_steps`` steps ``h`` by ``advance(y, v, h, mode, data) -> (y, v, mode, events)``: the
    model's :func:`tangent_advance` (the same RKB5 stages for both, the tangent the exact
    derivative of the discrete step map inside each piece; edges located, the tangent crossing
    them unchanged: identity saltation for a continuous field), compiled once as a function of
    its own. ``mode`` is the starting piece, ``data`` the model's constant data. ``v`` is
    renormalised every ``renorm_every`` steps and ``log |v|`` accumulated. Returns
    ``(lambda, ok, end state)``, lambda in 1/(time unit of the field); ``ok`` is False if the
    state or tangent stopped being finite or the state left ``|y| <= bound``.
    """
    nv = 0.0
    for q in range(len(v0)):
        nv += v0[q] * v0[q]
    nv = np.sqrt(nv)
    v = v0
    for q in range(len(v0)):
        v = tuple_setitem(v, q, v0[q] / nv)
    acc = 0.0
    for i in range(n_steps):
        y, v, mode, _ = advance(y, v, h, mode, data)
        if (i + 1) % renorm_every == 0 or i == n_steps - 1:
            nv = 0.0
            for q in range(len(v)):
                nv += v[q] * v[q]
            nv = np.sqrt(nv)
            if not np.isfinite(nv) or nv == 0.0:
                return 0.0, False, y
            for q in range(len(y)):
                if not np.isfinite(y[q]) or abs(y[q]) > bound:
                    return 0.0, False, y
            acc += np.log(nv)
            vn = v
            for q in range(len(v)):
                vn = tuple_setitem(vn, q, v[q] / nv)
            v = vn
    return acc / (n_steps * h), True, y

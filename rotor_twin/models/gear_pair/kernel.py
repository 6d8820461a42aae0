"""Compiled block kernels of the gear pair: eq. (11) of ``equations`` on the edge-locating RKB5
building blocks of ``rotor_twin.integrate.events``.

State, stages and contact regions are scalar tuples (registers). Three kernels:

* :func:`rkb5_block`: the samples of :meth:`GearPair.advance`. At constant speed the STE phase
  term sin(φ + ψ_i) is *rotated* between the RKB5 nodes by the addition theorem (2 trig calls
  per sample instead of 5 per step; equal to sin() of the rounded stage phases to round-off);
  along a speed ramp it is evaluated at every stage phase.
* :func:`rkb5_block_exact_phase`: the same integration with sin() at every stage phase also at
  constant speed: the arithmetic of the Benettin tangent integration (:func:`lyapunov_exponent`),
  so that strobed runs and the tangent see one trajectory (the dimensionless strobe study).
* :func:`strobe_states` (period-end states of many periods in one call: the stroboscopic
  protocol and the dimensionless strobe study) and :func:`lyapunov_exponent` (Benettin).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from rotor_twin.integrate.events import (
    finish_step,
    may_exit,
    regions,
    rkb5_event_benettin,
    rkb5_step,
    tangent_advance,
)
from rotor_twin.integrate.ramp import ramp_speed
from rotor_twin.models.gear_pair.equations import (
    N_OUT,
    POS,
    VEL,
    coefficients,
    field,
    outputs,
    tangent,
)
from rotor_twin.models.gear_pair.params import BD, BP, BR, PSI_I

__all__ = ["BOUND", "X_MAX", "lyapunov_exponent", "rkb5_block", "rkb5_block_exact_phase",
           "strobe_states"]

BOUND = 1e15
"""|state| bound of the kernels (the phase φ grows; positions are bounded by the physics)."""
X_MAX = 1e6
"""|x| in units of b beyond which a run is declared diverged."""
_AUX0 = (math.nan, 0.0)  # no phase memo before the first stage


@njit(inline="always")
def _stage_sin(u, k, s, mode, ctx, prev):  # pragma: no cover
    """RKB5 stage: eq. (11) with sin(φ + ψ_i) of the stage phase (memo: the previous stage's)."""
    c, fo = ctx
    phi = u[6]
    if phi == prev[0]:  # stages 2 and 3 share the node 1/4: the same phase at constant speed
        sn = prev[1]
    else:
        sn = math.sin(phi + c[12])
    return field(u, sn, s, mode, c, fo), (phi, sn)


@njit(inline="always")
def _stage_rot(u, k, s, mode, ctx, prev):  # pragma: no cover
    """RKB5 stage at constant speed: sin(φ + ψ_i) rotated from the step start's (S, C).

    ``rot`` = (sin, cos) of s h (1/4, 1/2, 3/4, 1), the phase advances of the RKB5 nodes.
    """
    c, fo, S, C, rot = ctx
    sq, cq, sh, ch, s3, c3, s1, c1 = rot
    if k == 0:
        sn = S
    elif k <= 2:
        sn = S * cq + C * sq
    elif k == 3:
        sn = S * ch + C * sh
    elif k == 4:
        sn = S * c3 + C * s3
    else:
        sn = S * c1 + C * s1
    return field(u, sn, s, mode, c, fo), prev


@njit(inline="always")
def _tangent(u, v, mode, ctx):  # pragma: no cover
    return tangent(v, mode, ctx[0])


@njit(cache=True)
def _step_exact_phase(y, h, t, ramp, mode, c, fo):  # pragma: no cover
    """One RKB5 step with sin() at every stage phase, as a called function (ramps and the
    exact-phase kernel), so that the block kernel inlines only the rotating step."""
    return rkb5_step(_stage_sin, y, h, t, ramp, mode, (c, fo), _AUX0)


@njit(cache=True)
def _finish_exact_phase(st, yn, h, tau, ramp, mode, c, fo, lo, hi):  # pragma: no cover
    """``finish_step`` of the events module with sin() at every stage phase (a called
    function: the rare path that locates the edge crossings, compiled once)."""
    return finish_step(_stage_sin, st, yn, h, tau, ramp, mode, (c, fo), _AUX0, POS, VEL, lo, hi)


@njit(cache=True, nogil=True)
def _block(y, dt, n_samples, substeps, p, s0, s1, Y, rotate):  # pragma: no cover
    """``n_samples`` samples of spacing ``dt`` (dimensionless), ``substeps`` RKB5 steps each.

    The speed ω ramps linearly from ``s0`` to ``s1`` over the block (``ramp_speed``); every
    clearance-edge crossing is located. ``y`` is updated in place; row ``i`` of ``Y`` gets the
    outputs after sample ``i``. Returns ``(good, events)``: the samples done (fewer if the
    state became non-finite or left ``|y| <= BOUND``) and the located edge crossings.
    """
    c, fo = coefficients(p)
    lo = (-p[BD], -p[BP], -p[BR])
    hi = (p[BD], p[BP], p[BR])
    h = dt / substeps
    T = dt * n_samples if s1 != s0 else 0.0
    ramp = (0.0, T, s0, s1)
    st = (y[0], y[1], y[2], y[3], y[4], y[5], y[6])
    mode = regions(st, POS, lo, hi)
    events = 0
    const = rotate and s1 == s0
    psi = p[PSI_I]
    hs = h * s0
    rot = (math.sin(0.25 * hs), math.cos(0.25 * hs), math.sin(0.5 * hs), math.cos(0.5 * hs),
           math.sin(0.75 * hs), math.cos(0.75 * hs), math.sin(hs), math.cos(hs))
    s1r = rot[6]
    c1r = rot[7]
    S = math.sin(st[6] + psi)  # exact at every sample, rotated in between
    C = math.cos(st[6] + psi)
    for i in range(n_samples):
        for k in range(substeps):
            tau = (i * substeps + k) * h
            if const:
                yn = rkb5_step(_stage_rot, st, h, tau, ramp, mode, (c, fo, S, C, rot), _AUX0)
                S, C = S * c1r + C * s1r, C * c1r - S * s1r
            else:
                yn = _step_exact_phase(st, h, tau, ramp, mode, c, fo)
            if may_exit(st, yn, h, POS, VEL, lo, hi, mode):
                st, mode, ev = _finish_exact_phase(st, yn, h, tau, ramp, mode, c, fo, lo, hi)
                events += ev
            else:
                st = yn
        for q in range(7):
            if not np.isfinite(st[q]) or abs(st[q]) > BOUND:
                for r in range(7):
                    y[r] = st[r]
                return i, events
        S = math.sin(st[6] + psi)  # for the output row and the next sample
        C = math.cos(st[6] + psi)
        outputs(Y, i, st, ramp_speed((i + 1) * dt, 0.0, T, s0, s1), S, C, p)
    for q in range(7):
        y[q] = st[q]
    return n_samples, events


@njit(cache=True, nogil=True)
def rkb5_block(y, dt, n_samples, substeps, p, s0, s1, Y):  # pragma: no cover
    """The block of :meth:`GearPair.advance` (module docstring: the STE phase rotated)."""
    return _block(y, dt, n_samples, substeps, p, s0, s1, Y, True)


@njit(cache=True, nogil=True)
def rkb5_block_exact_phase(y, dt, n_samples, substeps, p, s0, s1, Y):  # pragma: no cover
    """:func:`rkb5_block` with sin() of every stage phase (the tangent integration's numbers)."""
    return _block(y, dt, n_samples, substeps, p, s0, s1, Y, False)


@njit(cache=True, nogil=True)
def strobe_states(y, p, dt, n_per, substeps, omega, n_periods, P, exact_phase,
                  x_max):  # pragma: no cover
    """Advance ``n_periods`` periods of ``n_per`` samples ``dt`` each; period-end states in ``P``.

    ``exact_phase`` selects the arithmetic of :func:`rkb5_block_exact_phase` over that of
    :func:`rkb5_block`. Stops at the first period whose state is non-finite, leaves ``BOUND``
    or has a position ``|x| >= x_max``; returns the periods done.
    """
    Y = np.empty((n_per, N_OUT))
    for k in range(n_periods):
        good, _ = _block(y, dt, n_per, substeps, p, omega, omega, Y, not exact_phase)
        if good < n_per:
            return k
        for q in range(6):
            if not abs(y[q]) < x_max:
                return k
        for q in range(y.shape[0]):
            P[k, q] = y[q]
    return n_periods


@njit(cache=True, nogil=True)
def _tangent_advance(y, v, h, mode, data):  # pragma: no cover
    """One Benettin step of state and tangent (``events.tangent_advance``, compiled once)."""
    s, c, fo, lo, hi = data
    return tangent_advance(_stage_sin, _tangent, y, v, h, s, mode, (c, fo), _AUX0, POS, VEL, lo,
                           hi)


@njit(cache=True, nogil=True)
def lyapunov_exponent(y, p, omega, h, n_steps, renorm_every, v0):  # pragma: no cover
    """Benettin's largest exponent [1/t] over ``n_steps`` RKB5 steps ``h`` at constant ω.

    ``y`` is advanced in place; ``v0`` is the starting tangent (normalised here). Returns
    ``(lambda, ok)`` as ``rotor_twin.integrate.events.rkb5_event_benettin``.
    """
    c, fo = coefficients(p)
    lo = (-p[BD], -p[BP], -p[BR])
    hi = (p[BD], p[BP], p[BR])
    st = (y[0], y[1], y[2], y[3], y[4], y[5], y[6])
    vt = (v0[0], v0[1], v0[2], v0[3], v0[4], v0[5], v0[6])
    lam, ok, st = rkb5_event_benettin(_tangent_advance, st, vt, regions(st, POS, lo, hi),
                                      (omega, c, fo, lo, hi), h, n_steps, renorm_every, BOUND)
    for q in range(7):
        y[q] = st[q]
    return lam, ok

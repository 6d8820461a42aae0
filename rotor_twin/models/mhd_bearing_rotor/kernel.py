"""Compiled kernels of the MHD-bearing rotor: block, stroboscopic and Benettin integrators.

All three are the shared RK4 building blocks of :mod:`rotor_twin.integrate.rk4` run on the scalar
equations of :mod:`.equations` (state and stages in registers). The excitation phase θ_f
advances at the constant rate Ω*: the block kernels take sin θ_f of the stages (θ_f, θ_f + h/2,
θ_f + h) from (sin, cos) θ_f by rotations through Ω* h/2 and recompute them exactly at every
sample; the Benettin kernel calls sin() of each stage phase.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from rotor_twin.integrate.ramp import ramp_speed
from rotor_twin.integrate.rk4 import benettin, rk4_step
from rotor_twin.models.mhd_bearing_rotor.equations import (
    constants,
    outputs,
    rhs,
    state_tuple,
    tangent,
)
from rotor_twin.models.mhd_bearing_rotor.params import CODE_QUAD, CODE_RIGID, P_OMF

__all__ = ["mhd_benettin", "mhd_rk4_block", "mhd_strobe_block"]


@njit(inline="always")
def _store(y, z, rigid):  # pragma: no cover
    """Write the 8-tuple state ``z`` back into the state vector ``y`` (6 or 8 entries)."""
    na = 6 if rigid else 4
    y[0] = z[0]
    y[1] = z[1]
    y[2] = z[2]
    y[3] = z[3]
    if rigid:
        y[4] = z[4]
        y[5] = z[5]
    y[na] = z[6]
    y[na + 1] = z[7]


@njit(inline="always")
def _finite(z):  # pragma: no cover
    """Every entry of the 8-tuple state ``z`` is finite (constant indices: no tuple switch)."""
    return (np.isfinite(z[0]) and np.isfinite(z[1]) and np.isfinite(z[2]) and np.isfinite(z[3])
            and np.isfinite(z[4]) and np.isfinite(z[5]) and np.isfinite(z[6])
            and np.isfinite(z[7]))


@njit(inline="always")
def _write_row(Y, i, r, code):  # pragma: no cover
    """The model's channels of the 18-value output tuple ``r`` into row ``i`` of ``Y``."""
    Y[i, 0] = r[0]
    Y[i, 1] = r[1]
    Y[i, 2] = r[2]
    Y[i, 3] = r[3]
    Y[i, 4] = r[4]
    Y[i, 5] = r[5]
    Y[i, 6] = r[6]
    Y[i, 7] = r[7]
    Y[i, 8] = r[8]
    Y[i, 9] = r[9]
    Y[i, 10] = r[10]
    Y[i, 11] = r[11]
    if code != CODE_QUAD:
        Y[i, 12] = r[12]
        Y[i, 13] = r[13]
        Y[i, 14] = r[14]
        Y[i, 15] = r[15]
        if code == CODE_RIGID:
            Y[i, 16] = r[16]
            Y[i, 17] = r[17]


@njit(inline="always")
def _sample(z, S, C, sh, ch, t0, T, i, substeps, h, s0, s1, k):  # pragma: no cover
    """The ``substeps`` RK4 steps of sample ``i``; (S, C) = (sin, cos) θ_f, rotated per step."""
    const = s0 == s1
    for j in range(substeps):
        if const:  # ramp_speed gives s0 + 0 (t - t0)/T = s0 exactly
            sa = s0
            sm = s0
            se = s0
        else:
            t = t0 + (i * substeps + j) * h
            sa = ramp_speed(t, t0, T, s0, s1)
            sm = ramp_speed(t + 0.5 * h, t0, T, s0, s1)
            se = ramp_speed(t + h, t0, T, s0, s1)
        S2 = S * ch + C * sh  # sin(θ_f + Ω* h/2)
        C2 = C * ch - S * sh
        S3 = S2 * ch + C2 * sh  # sin(θ_f + Ω* h): the last stage and the next step
        C3 = C2 * ch - S2 * sh
        z = rk4_step(rhs, z, h, (sa, S), (sm, S2), (se, S3), k)
        S = S3
        C = C3
    return z, S, C


@njit(cache=True, nogil=True)
def mhd_rk4_block(y, t0, dt, n_samples, substeps, p, s0, s1, Y):  # pragma: no cover
    """Integrate ``n_samples`` samples of spacing ``dt`` with ``substeps`` RK4 steps each.

    The speed ramps linearly from ``s0`` to ``s1`` over the block; ``y`` is updated in place (at
    the end of the block, or at the last good sample) and row ``i`` of ``Y`` gets the
    :func:`~.equations.outputs` row at ``t0 + (i+1) dt``. Returns the number of good samples
    (less than ``n_samples`` once the state is non-finite, i.e. the journal reached ``rho_max``).
    """
    k = constants(p)
    code = k[0]
    rigid = code == CODE_RIGID
    z = state_tuple(y, rigid)
    h = dt / substeps
    T = dt * n_samples
    sh = math.sin(0.5 * h * p[P_OMF])
    ch = math.cos(0.5 * h * p[P_OMF])
    S = math.sin(z[7])
    C = math.cos(z[7])
    for i in range(n_samples):
        z, S, C = _sample(z, S, C, sh, ch, t0, T, i, substeps, h, s0, s1, k)
        if not _finite(z):
            _store(y, z, rigid)
            return i
        S = math.sin(z[7])  # exact at every sample: the output's and the next sample's start
        C = math.cos(z[7])
        te = t0 + (i + 1) * dt
        _write_row(Y, i, outputs(z, (ramp_speed(te, t0, T, s0, s1), S), k), code)
    _store(y, z, rigid)
    return n_samples


@njit(cache=True, nogil=True)
def mhd_strobe_block(y, dt, n_samples, substeps, p, s, X):  # pragma: no cover
    """The states at the ends of ``n_samples`` samples of ``dt`` at constant speed ``s``.

    The same steps as :func:`mhd_rk4_block` (so the same states), with the state vector at
    ``(i+1) dt`` written into row ``i`` of ``X`` instead of the outputs. Returns the number of
    good samples.
    """
    k = constants(p)
    rigid = k[0] == CODE_RIGID
    z = state_tuple(y, rigid)
    h = dt / substeps
    T = dt * n_samples
    sh = math.sin(0.5 * h * p[P_OMF])
    ch = math.cos(0.5 * h * p[P_OMF])
    S = math.sin(z[7])
    C = math.cos(z[7])
    for i in range(n_samples):
        z, S, C = _sample(z, S, C, sh, ch, 0.0, T, i, substeps, h, s, s, k)
        if not _finite(z):
            _store(y, z, rigid)
            return i
        S = math.sin(z[7])
        C = math.cos(z[7])
        _store(X[i], z, rigid)
    _store(y, z, rigid)
    return n_samples


@njit(inline="always")
def _stage_inputs(z, h, k, s):  # pragma: no cover
    """(speed, sin θ_f) at the start, middle and end of the RK4 step from ``z`` (constant speed
    ``s``; the stage phases θ_f + (0, h/2, h) Ω* are those of the RK4 stage states)."""
    omf = k[3][12]
    hh = 0.5 * h
    return (s, math.sin(z[7])), (s, math.sin(z[7] + hh * omf)), (s, math.sin(z[7] + h * omf))


@njit(cache=True, nogil=True)
def mhd_benettin(y, h, n_steps, renorm_every, p, s, v0):  # pragma: no cover
    """Largest Lyapunov exponent [1/s] at constant speed ``s`` (Benettin, tangent dynamics).

    :func:`rotor_twin.integrate.rk4.benettin` on :func:`~.equations.rhs` and
    :func:`~.equations.tangent` with step ``h`` for ``n_steps`` steps, renormalising every
    ``renorm_every`` steps; ``v0`` is the initial tangent vector (state-vector layout, phase
    components zero). ``y`` is advanced in place. Returns ``(lambda, finite)``.
    """
    k = constants(p)
    rigid = k[0] == CODE_RIGID
    lam, ok, z = benettin(rhs, tangent, _stage_inputs, state_tuple(y, rigid),
                          state_tuple(v0, rigid), h, n_steps, renorm_every, k, s)
    _store(y, z, rigid)
    return lam, ok

"""Compiled block kernels of the Jeffcott rub rotor, built on the shared RK4 building blocks.

:func:`jr_block` steps :func:`.equations.f` with :func:`rotor_twin.integrate.rk4.rk4_step`
(fixed step, ``substeps`` equal steps per output sample), the driven speed a linear ramp over
the block (:func:`rotor_twin.integrate.ramp.ramp_speed`) and the shaft angle a state;
:func:`jr_benettin` is :func:`rotor_twin.integrate.rk4.benettin` on :func:`.equations.f` and
the tangent map :func:`.equations.jv` (Benettin's largest Lyapunov exponent at constant speed).
The equations are module globals of these ``cache=True`` kernels, so numba inlines them and
caches the result; the cache directory is keyed by the package's numba source
(``rotor_twin/numba_cache.py``), so an edit of ``equations.py`` recompiles them.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from rotor_twin.integrate.ramp import ramp_speed
from rotor_twin.integrate.rk4 import benettin, rk4_step
from rotor_twin.models.jeffcott_rub.equations import constant_speed, constants, f, jv, output_row

__all__ = ["jr_benettin", "jr_block"]


@njit(cache=True, nogil=True)
def jr_block(y, t0, dt, n_samples, substeps, p, s0, s1, Y, bound):  # pragma: no cover
    """``n_samples`` output rows of spacing ``dt`` (``substeps`` RK4 steps each) into ``Y``.

    ``y`` (5,) is advanced in place; the speed ramps linearly from ``s0`` at ``t0`` to ``s1``
    at the block's end; row i of ``Y`` holds the outputs at ``t0 + (i+1) dt``. Returns the
    number of good samples (fewer if the state became non-finite or left ``|y_k| <= bound``;
    ``y`` then holds the last good state and the caller raises the divergence error).
    """
    k = constants(p)
    h = dt / substeps
    T = dt * n_samples
    z = (y[0], y[1], y[2], y[3], y[4])
    for i in range(n_samples):
        for j in range(substeps):
            t = t0 + (i * substeps + j) * h
            sa = ramp_speed(t, t0, T, s0, s1)
            sm = ramp_speed(t + 0.5 * h, t0, T, s0, s1)
            se = ramp_speed(t + h, t0, T, s0, s1)
            z = rk4_step(f, z, h, sa, sm, se, k)
        for q in range(5):
            if not np.isfinite(z[q]) or abs(z[q]) > bound:
                return i
        for q in range(5):
            y[q] = z[q]
        te = t0 + (i + 1) * dt
        output_row(z, ramp_speed(te, t0, T, s0, s1), k, Y[i])
    return n_samples


@njit(cache=True, nogil=True)
def jr_benettin(y, h, n_steps, renorm_every, p, s, v0):  # pragma: no cover
    """Benettin's largest exponent [1/s] at constant speed ``s``: ``(lambda, finite)``.

    RK4 steps ``h`` on the state and one tangent vector (start ``v0``), renormalised every
    ``renorm_every`` steps (:func:`rotor_twin.integrate.rk4.benettin`); ``y`` is advanced in
    place.
    """
    k = constants(p)
    z = (y[0], y[1], y[2], y[3], y[4])
    v = (v0[0], v0[1], v0[2], v0[3], v0[4])
    lam, ok, z = benettin(f, jv, constant_speed, z, v, h, n_steps, renorm_every, k, s)
    for q in range(5):
        y[q] = z[q]
    return lam, ok

"""Building blocks of an event-aware fixed-step RK4 for piecewise-smooth ("switched") systems.

Gear meshes with backlash, clearances and contact loss have vector fields that are smooth inside
each contact *region* (drive flank, separated, back flank) but only continuous across the region
boundaries. A plain fixed-step RK4 step that straddles a boundary loses its order (the local
error becomes O(h^2)). The event-aware scheme keeps fourth order:

1. take an RK4 step with the vector field of the *current* region frozen (smoothly extended
   across the boundary);
2. if every guard of the region (positive while the state stays in it) is still positive at the
   step end, accept the step;
3. otherwise find, for each violated guard, the first root of the guard along the cubic Hermite
   interpolant of the step (:func:`hermite3`, :func:`illinois`), redo the step up to the
   earliest root, switch to the destination region and integrate the rest of the step the same
   way (at most ``max_events`` switches per step, a guard against chattering).

Benettin's method on top (state plus one tangent vector, :func:`renormalize` once per forcing
period) needs no jump of the tangent vector at an event when the field is continuous across the
switching surfaces (identity saltation matrix).

A model's kernel (e.g. :mod:`rotor_twin.models.spiral_bevel.kernel`) composes these with its
own right-hand side and guards. :func:`illinois` takes the model's guard function as a
first-class argument; it is ``inline="always"``, so the calling kernel stays cacheable
(``cache=True``) with the guard as a module global. Grazing excursions that leave and re-enter
a region inside one step are not detected (their depth is O(h^2) of the local acceleration);
choose the step so that the shortest contact episode spans several steps.
"""
from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["EDGE_MAX_ITER", "EDGE_RTOL", "hermite3", "illinois", "renormalize"]

EDGE_RTOL = 1e-12
"""Tolerance of the edge search on the step fraction (the located time is within rtol * h)."""
EDGE_MAX_ITER = 60
"""Iterations of the edge search at most (Illinois converges superlinearly: ~10 in practice)."""


@njit(cache=True)
def hermite3(th, h, a0, fa0, b0, fb0):  # pragma: no cover
    """One entry of the cubic Hermite interpolant of a step of size ``h`` at fraction ``th``.

    ``a0``/``b0`` are the values at the step's start and end, ``fa0``/``fb0`` their time
    derivatives (the right-hand side at both ends): fourth-order accurate state between them.
    """
    h00 = (1.0 + 2.0 * th) * (1.0 - th) ** 2
    h10 = th * (1.0 - th) ** 2
    h01 = th * th * (3.0 - 2.0 * th)
    h11 = th * th * (th - 1.0)
    return h00 * a0 + h10 * h * fa0 + h01 * b0 + h11 * h * fb0


@njit(inline="always")
def illinois(guard_at, ga, gb, data):  # pragma: no cover
    """First root in (0, 1] of ``G(th) = guard_at(th, data)`` with ``G(0) = ga > 0 > G(1) = gb``.

    ``guard_at`` is the model's guard evaluated on the step's Hermite interpolant at the step
    fraction ``th``; ``data`` (a tuple) carries what it needs (the step's end states and
    derivatives, the region, the guard index, the parameters). Illinois false position
    (regula falsi that halves the retained end's value when the same end is kept twice),
    tolerance :data:`EDGE_RTOL` on ``th``, at most :data:`EDGE_MAX_ITER` iterations. Returns the
    right end of the final bracket: the guard is violated (<= 0) there, so the switch happens
    just past the root.
    """
    a, b = 0.0, 1.0
    side = 0
    for _ in range(EDGE_MAX_ITER):
        th = (a * gb - b * ga) / (gb - ga)
        gt = guard_at(th, data)
        if gt > 0.0:
            a, ga = th, gt
            if side == 1:
                gb *= 0.5
            side = 1
        else:
            b, gb = th, gt
            if side == -1:
                ga *= 0.5
            side = -1
        if b - a < EDGE_RTOL or gt == 0.0:
            break
    return b


@njit(cache=True)
def renormalize(v):  # pragma: no cover
    """Benettin's renormalisation: ``|v|`` (summed in index order), and ``v / |v|`` in place.

    Returns ``(|v|, ok)``; ``ok`` is False (``v`` untouched) when the norm is zero or not finite.
    """
    nv = 0.0
    for q in range(v.shape[0]):
        nv += v[q] * v[q]
    nv = np.sqrt(nv)
    if not np.isfinite(nv) or nv == 0.0:
        return nv, False
    for q in range(v.shape[0]):
        v[q] /= nv
    return nv, True

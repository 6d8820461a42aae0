"""Building blocks of RK4 integrators with a state-dependent step cap, for rotor models.

* :func:`capped_step`: the step of an RK4 block integrator whose step is capped, step by step,
  by the model's local stability bound: ``min(h_max, h_cap)``, landed on the output samples.
  Use it for models whose stiffness comes and goes with the state (regularised friction near
  sticking, contact onset): the step is the accuracy step ``h_max`` while the state is mild
  and shrinks only where the local Jacobian demands it, instead of running the whole
  simulation at the worst-case step. How to choose the knobs: ``h_max`` is the accuracy step
  (check it by halving); ``h_cap`` should be about ``2/|λ_max|`` of the local Jacobian (RK4's
  real stability limit is 2.785). The RK4 step itself is
  :func:`rotor_twin.integrate.rk4.rk4_step_from` (the cap reads the derivative at the start,
  so the first stage is already there).
* :func:`rk4_planar_tangent_step`: one RK4 step of a *planar rotor node* and one tangent vector
  (Benettin's method), with state and stages in scalar locals. A planar rotor node is the state
  ``(x, y, x', y', Φ)``: two displacements of one node (a bearing, a disk), their velocities,
  and the shaft angle Φ driven at the speed ``s`` (Φ' = s); the model supplies the
  accelerations and the two non-trivial rows of J·v as one ``inline="always"`` function, so
  the friction or contact terms that the right-hand side and its Jacobian share are formed
  once per stage. (The generic :func:`rotor_twin.integrate.rk4.rk4_tangent_step` evaluates
  them twice, and on this model's Benettin run it measured 7-16 % slower.)

A model's kernel is an ``@njit(cache=True, nogil=True)`` function that calls these with its
equations as module globals; numba then compiles one specialised, cached kernel per model.
"""
from __future__ import annotations

import math

from numba import njit

__all__ = ["capped_step", "rk4_planar_tangent_step"]


@njit(inline="always")
def capped_step(h_cap: float, h_max: float, rem: float) -> float:  # pragma: no cover
    """The step ``min(h_max, h_cap)``, or the remainder ``rem`` of the output interval.

    A step that reaches ``rem (1 - 1e-9)`` takes ``rem`` (no sliver step is left before the
    sample), so the samples land on the output times. The caller stops where the result is
    not > 0 (a non-finite or non-positive cap).
    """
    h = h_cap
    if h > h_max:
        h = h_max
    if h >= rem * (1.0 - 1e-9):
        return rem
    return h


@njit(inline="always")
def rk4_planar_tangent_step(tangent, x, yy, xd, yd, phi, c1, s1, u0, u1, u2, u3, u4, h, s,
                            q):  # pragma: no cover
    """One RK4 step of a planar rotor node and one tangent vector ``u`` at constant speed ``s``.

    The stages are those of RK4 on the state and ``u' = J u`` together, in the order of the
    generic tangent step (so the numbers are those of an array Benettin integrator with the
    same right-hand side and Jacobian).

    ``tangent(x, y, x', y', cos Φ, sin Φ, u0, ..., u4, s, q) -> (x'', y'', (J u)_2, (J u)_3)``
    gives the accelerations and the two non-trivial rows of the tangent product J·u; the other
    rows are (J u)_0 = u_2, (J u)_1 = u_3 and (J u)_4 = 0 (Φ' = s does not depend on the state),
    so ``u4`` is constant. ``(c1, s1)`` are cos Φ and sin Φ at the start. Stages 2 and 3 share
    one angle at constant speed, so cos and sin are evaluated once for both; the stage-4 pair
    is returned for the caller to reuse as the next stage 1 when that angle equals the new Φ
    (equal arguments give equal values: no bit changes). Returns the new
    ``(x, y, x', y', Φ, u0, u1, u2, u3)`` and the stage-4 angle with its cosine and sine (cos and
    sin of the new Φ when the angles are equal).
    """
    hh = 0.5 * h
    h6 = h / 6.0
    k1c, k1d, l1c, l1d = tangent(x, yy, xd, yd, c1, s1, u0, u1, u2, u3, u4, s, q)
    p2 = phi + hh * s  # stages 2 and 3: the same angle
    c2 = math.cos(p2)
    s2 = math.sin(p2)
    k2a = xd + hh * k1c
    k2b = yd + hh * k1d
    m2a = u2 + hh * l1c
    m2b = u3 + hh * l1d
    k2c, k2d, l2c, l2d = tangent(x + hh * xd, yy + hh * yd, k2a, k2b, c2, s2,
                                 u0 + hh * u2, u1 + hh * u3, m2a, m2b, u4, s, q)
    k3a = xd + hh * k2c
    k3b = yd + hh * k2d
    m3a = u2 + hh * l2c
    m3b = u3 + hh * l2d
    k3c, k3d, l3c, l3d = tangent(x + hh * k2a, yy + hh * k2b, k3a, k3b, c2, s2,
                                 u0 + hh * m2a, u1 + hh * m2b, m3a, m3b, u4, s, q)
    p4 = phi + h * s
    c4 = math.cos(p4)
    s4 = math.sin(p4)
    k4a = xd + h * k3c
    k4b = yd + h * k3d
    m4a = u2 + h * l3c
    m4b = u3 + h * l3d
    k4c, k4d, l4c, l4d = tangent(x + h * k3a, yy + h * k3b, k4a, k4b, c4, s4,
                                 u0 + h * m3a, u1 + h * m3b, m4a, m4b, u4, s, q)
    return (x + h6 * (xd + 2.0 * k2a + 2.0 * k3a + k4a),
            yy + h6 * (yd + 2.0 * k2b + 2.0 * k3b + k4b),
            xd + h6 * (k1c + 2.0 * k2c + 2.0 * k3c + k4c),
            yd + h6 * (k1d + 2.0 * k2d + 2.0 * k3d + k4d),
            phi + h6 * (s + 2.0 * s + 2.0 * s + s),
            u0 + h6 * (u2 + 2.0 * m2a + 2.0 * m3a + m4a),
            u1 + h6 * (u3 + 2.0 * m2b + 2.0 * m3b + m4b),
            u2 + h6 * (l1c + 2.0 * l2c + 2.0 * l3c + l4c),
            u3 + h6 * (l1d + 2.0 * l2d + 2.0 * l3d + l4d),
            p4, c4, s4)

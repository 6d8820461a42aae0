"""The Jeffcott rotor with rotor–stator rub, written once: right-hand side, Jacobian, outputs.

Equation numbers are those of ``docs/models/jeffcott_rub.md`` (the classic papers write the same
model in nondimensional or complex form without numbering it this way). State
``(x, y, ẋ, ẏ, θ)`` in SI, Ω the driven speed::

    m ẍ + c ẋ + k x = m e Ω² cos θ + F_x            (1)
    m ÿ + c ẏ + k y = m e Ω² sin θ + F_y,   θ̇ = Ω
    F_N = k_s (r − δ) if r = sqrt(x² + y²) > δ, else 0                  (2)
    v_rel = R Ω + (x ẏ − y ẋ)/r                                         (3)
    F_x = −F_N (x − μ σ y)/r,   F_y = −F_N (y + μ σ x)/r,
    σ = tanh(v_rel / v_s)                                               (4)

(1) is the Jeffcott (Laval) rotor with unbalance; (2)–(4) the rub of a rigid stator ring
across the clearance annulus δ (Black 1968; Choy & Padovan 1987; Muszynska 1989): a radial
contact spring and Coulomb friction μ F_N opposing the slip velocity (3) of the disc surface
over the stator (surface speed R Ω plus whirl velocity r φ̇). Coulomb's sign function is
regularised as tanh(v_rel/v_s) (4). The tangential unbalance term m e Ω̇ is neglected during
speed ramps (it is below 1e-3 of m e Ω² for any realistic run-up).

Everything the compiled kernels use is an ``inline="always"`` function on scalars and tuples
here, in the form the building blocks of :mod:`rotor_twin.integrate.rk4` take: :func:`f`
(``f(y, s, k) -> dy/dt`` on the state tuple, ``s`` the speed at the stage, ``k`` the constants
of :func:`constants`), :func:`jv` (the tangent map J(y) v) and :func:`output_row`, all built on
:func:`contact` and :func:`contact_partials`. :func:`rhs_array` and :func:`jac_array` are thin
array adapters over them for the model's ``rhs`` / ``jacobian`` and the studies.
"""
from __future__ import annotations

import math

from numba import njit

from rotor_twin.models.jeffcott_rub.params import P_C, P_DELTA, P_E, P_K, P_KS, P_M, P_MU, P_R, P_VS

__all__ = ["N_OUT", "N_STATE", "constant_speed", "constants", "contact", "contact_partials", "f",
           "jac_array", "jacobian_rows", "jv", "output_row", "rhs_array"]

N_STATE = 5
"""State (x, y, ẋ, ẏ, θ)."""
N_OUT = 13
"""Output row: x, y, ẋ, ẏ, F_shaft x/y, F_N, F_f, F_contact x/y, v_rel, θ, Ω."""


@njit(inline="always")
def contact(x, y, xd, yd, s, delta, ks, mu, R, vs):  # pragma: no cover
    """Eqs. (2)–(4): ``(F_N, F_f, v_rel, F_x, F_y)`` of the stator on the disc.

    ``F_f = −μ F_N σ`` is the friction force along the positive (counter-clockwise) tangent
    (−y, x)/r; ``v_rel`` at r = 0 is the surface speed R Ω alone.
    """
    r = math.sqrt(x * x + y * y)
    if r > 0.0:
        vrel = R * s + (x * yd - y * xd) / r
    else:
        vrel = R * s
    if r <= delta:
        return 0.0, 0.0, vrel, 0.0, 0.0
    fn = ks * (r - delta)
    sig = math.tanh(vrel / vs)
    g = fn / r
    return fn, -mu * fn * sig, vrel, -g * (x - mu * sig * y), -g * (y + mu * sig * x)


@njit(inline="always")
def contact_partials(x, y, xd, yd, s, delta, ks, mu, R, vs):  # pragma: no cover
    """Partial derivatives of (F_x, F_y) of eq. (4) with respect to (x, y, ẋ, ẏ).

    Returns ``(fx_x, fx_y, fx_xd, fx_yd, fy_x, fy_y, fy_xd, fy_yd)``; zero without contact.
    With g = F_N/r = k_s (1 − δ/r): F_x = −g x + μ g σ y, F_y = −g y − μ g σ x,
    ∂g/∂x = k_s δ x/r³, ∂σ/∂q = (1 − σ²)/v_s ∂v_rel/∂q with
    ∂v_rel/∂(x, y, ẋ, ẏ) = (ẏ/r − L x/r³, −ẋ/r − L y/r³, −y/r, x/r), L = x ẏ − y ẋ.
    """
    r = math.sqrt(x * x + y * y)
    if r <= delta:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    L = x * yd - y * xd
    vrel = R * s + L / r
    sig = math.tanh(vrel / vs)
    g = ks * (1.0 - delta / r)
    r3 = r * r * r
    gx = ks * delta * x / r3
    gy = ks * delta * y / r3
    ds = (1.0 - sig * sig) / vs
    sx = ds * (yd / r - L * x / r3)
    sy = ds * (-xd / r - L * y / r3)
    sxd = ds * (-y / r)
    syd = ds * (x / r)
    fx_x = -gx * x - g + mu * (gx * sig * y + g * sx * y)
    fx_y = -gy * x + mu * (gy * sig * y + g * sy * y + g * sig)
    fx_xd = mu * g * sxd * y
    fx_yd = mu * g * syd * y
    fy_x = -gx * y - mu * (gx * sig * x + g * sx * x + g * sig)
    fy_y = -gy * y - g - mu * (gy * sig * x + g * sy * x)
    fy_xd = -mu * g * sxd * x
    fy_yd = -mu * g * syd * x
    return fx_x, fx_y, fx_xd, fx_yd, fy_x, fy_y, fy_xd, fy_yd



@njit(inline="always")
def constants(p):  # pragma: no cover
    """The constants tuple ``k`` of :func:`f` / :func:`jv` from the packed vector ``p``:
    ``(1/m, k/m, c/m, e, δ, k_s, μ, R, v_s)``."""
    m = p[P_M]
    return (1.0 / m, p[P_K] / m, p[P_C] / m, p[P_E], p[P_DELTA], p[P_KS], p[P_MU], p[P_R],
            p[P_VS])


@njit(inline="always")
def f(y, s, k):  # pragma: no cover
    """Eq. (1) as a first-order system: d(x, y, ẋ, ẏ, θ)/dt at speed ``s`` = Ω."""
    inv_m, k_m, c_m, e, delta, ks, mu, R, vs = k
    x, yy, xd, yd, th = y
    _, _, _, fx, fy = contact(x, yy, xd, yd, s, delta, ks, mu, R, vs)
    fu = e * s * s
    ax = fu * math.cos(th) - c_m * xd - k_m * x + fx * inv_m
    ay = fu * math.sin(th) - c_m * yd - k_m * yy + fy * inv_m
    return (xd, yd, ax, ay, s)


@njit(inline="always")
def jacobian_rows(y, s, k):  # pragma: no cover
    """Rows 3 and 4 of ∂f/∂(x, y, ẋ, ẏ, θ) (rows 1, 2 are unit rows, row 5 is zero)."""
    inv_m, k_m, c_m, e, delta, ks, mu, R, vs = k
    x, yy, xd, yd, th = y
    fx_x, fx_y, fx_xd, fx_yd, fy_x, fy_y, fy_xd, fy_yd = contact_partials(
        x, yy, xd, yd, s, delta, ks, mu, R, vs)
    fu = e * s * s
    return ((-k_m + fx_x * inv_m, fx_y * inv_m, -c_m + fx_xd * inv_m, fx_yd * inv_m,
             -fu * math.sin(th)),
            (fy_x * inv_m, -k_m + fy_y * inv_m, fy_xd * inv_m, -c_m + fy_yd * inv_m,
             fu * math.cos(th)))


@njit(inline="always")
def jv(y, v, s, k):  # pragma: no cover
    """The tangent dynamics J(y) v of :func:`f` (θ̇ = Ω does not depend on the state)."""
    a, b = jacobian_rows(y, s, k)
    return (v[2], v[3],
            a[0] * v[0] + a[1] * v[1] + a[2] * v[2] + a[3] * v[3] + a[4] * v[4],
            b[0] * v[0] + b[1] * v[1] + b[2] * v[2] + b[3] * v[3] + b[4] * v[4],
            0.0)


@njit(inline="always")
def constant_speed(y, h, k, d):  # pragma: no cover
    """Stage inputs ``(d, d, d)`` of one Benettin step at the constant speed ``d``."""
    return d, d, d


@njit(inline="always")
def output_row(y, s, k, row):  # pragma: no cover
    """One output row in SI (the column order of ``JeffcottRub.channels``)."""
    inv_m, k_m, c_m, e, delta, ks, mu, R, vs = k
    x, yy, xd, yd, th = y
    fn, ff, vrel, fx, fy = contact(x, yy, xd, yd, s, delta, ks, mu, R, vs)
    m = 1.0 / inv_m
    row[0] = x
    row[1] = yy
    row[2] = xd
    row[3] = yd
    row[4] = -(k_m * x + c_m * xd) * m   # eq. (5): shaft (bearing) force on the disc
    row[5] = -(k_m * yy + c_m * yd) * m
    row[6] = fn
    row[7] = ff
    row[8] = fx
    row[9] = fy
    row[10] = vrel
    row[11] = th
    row[12] = s


# ------------------------------------------------------------------ array adapters


@njit(cache=True)
def rhs_array(y, s, p, dydt):  # pragma: no cover
    """:func:`f` on arrays: write d(x, y, ẋ, ẏ, θ)/dt at speed ``s`` into ``dydt``."""
    d = f((y[0], y[1], y[2], y[3], y[4]), s, constants(p))
    for i in range(5):
        dydt[i] = d[i]


@njit(cache=True)
def jac_array(y, s, p, J):  # pragma: no cover
    """The 5x5 Jacobian ∂f/∂(x, y, ẋ, ẏ, θ) of :func:`f` into ``J`` (the matrix of :func:`jv`)."""
    a, b = jacobian_rows((y[0], y[1], y[2], y[3], y[4]), s, constants(p))
    for i in range(5):
        for j in range(5):
            J[i, j] = 0.0
    J[0, 2] = 1.0
    J[1, 3] = 1.0
    for j in range(5):
        J[2, j] = a[j]
        J[3, j] = b[j]

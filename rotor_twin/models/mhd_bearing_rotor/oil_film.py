"""Long-bearing (Sommerfeld) π-film oil-film forces of the magneto-hydrodynamic rotor (paper 001).

The deck prints the dynamic oil-film action as radial and tangential components
``P_r(ρ, ρ̇, φ̇)`` and ``P_τ(ρ, φ̇)`` with ``p(ρ) = 1 − ρ²`` and ``q(ρ) = 2 + ρ²`` (the
dimensionless equations of motion, unnumbered in the deck, referred to here as Eq. (0)). The
factor ``2 + ρ²`` identifies the *long* bearing with a Gümbel π-film. Solving the long-bearing
Reynolds equation on the convergent half film ψ ∈ [π, 2π] (ψ from the line of centres,
``h = c(1 − ρ cos ψ)``, ``p(π) = p(2π) = 0``)

    d/dψ (H³ dp/dψ) = (6 μ0 R²/c²) [ ρ (ω − 2φ̇) sin ψ − 2 ρ̇ cos ψ ],   H = 1 − ρ cos ψ

and integrating the pressure gives, in units of ``C* = 6 μ0 R³ L / c² = 6 μ0 R L / ψ²``:

    P_r = −2 C [ ρ² (ω − 2φ̇) / (q p)  +  ρ̇ S(ρ) / p^{3/2} ]
    P_τ =    C [ π ρ (ω − 2φ̇) / (q p^{1/2})  (+ 4 ρ ρ̇ / (q p)) ]

with ``S(ρ) = π/2 − 8/(π q)`` for the consistent π-film. The bracketed tangential squeeze term is
part of the consistent π-film solution but absent from the deck's printed argument list
``P_τ(ρ, φ̇)``; it is a switch (default off, as printed). ``S = π`` (``squeeze_law="full_film"``)
is the classic 2π-film squeeze term. (The tests check the closed form against a direct
finite-volume solution of the Reynolds equation.)

The compiled functions work in Cartesian coordinates (x = ρ cos φ, y = ρ sin φ) so the state needs
no angle φ and stays smooth for ρ → 0 (P_r ~ ρ², P_τ ~ ρ). The static equilibrium of the journal
on the film (:func:`static_equilibrium`) is the controller set point of the model.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numba import njit
from scipy.optimize import brentq

SqueezeLaw = Literal["pi_film", "full_film"]
__all__ = ["SQUEEZE_CODES", "FilmEquilibrium", "SqueezeLaw", "film_force_jac", "film_force_xy",
           "load_capacity", "static_equilibrium"]
SQUEEZE_CODES: dict[str, int] = {"pi_film": 0, "full_film": 1}


@dataclass(frozen=True)
class FilmEquilibrium:
    """Static equilibrium of the journal under the vertical load Q0 carried by the film alone."""

    rho0: float
    """Eccentricity ratio e/c."""
    attitude: float
    """Attitude angle between the load line (+y) and the line of centres [rad]."""
    x0: float
    """Horizontal journal-centre coordinate / c."""
    y0: float
    """Vertical journal-centre coordinate / c (+y along the load)."""


def load_capacity(rho: np.ndarray | float, C: float = 1.0) -> np.ndarray:
    """Static load |P| = C ρ √(4ρ² + π² p) / (q p) carried by the π-film at rest (ω = 1)."""
    rho = np.asarray(rho, dtype=float)
    p = 1.0 - rho**2
    return C * rho * np.sqrt(4.0 * rho**2 + np.pi**2 * p) / ((2.0 + rho**2) * p)


def static_equilibrium(C: float, Q0: float) -> FilmEquilibrium:
    """Journal position where the film alone carries the load Q0 along +y (ρ̇ = φ̇ = 0).

    Solves ``load_capacity(ρ0) = Q0`` (monotone in ρ, so bisection by Brent's method is exact to
    1e-14), then places the centre at the attitude angle θ = atan(π √p / (2ρ0)) from the load line,
    on the side the spin drags it (x0 < 0 for the +φ spin sense): x0 = −ρ0 sin θ, y0 = ρ0 cos θ.
    """
    if not C > 0:
        raise ValueError(f"C: must be > 0 (got {C!r})")
    if not Q0 >= 0:
        raise ValueError(f"Q0: must be >= 0 (got {Q0!r})")
    if Q0 == 0.0:
        return FilmEquilibrium(0.0, 0.5 * np.pi, 0.0, 0.0)
    hi = 1.0 - 1e-12
    rho0 = brentq(lambda r: float(load_capacity(r, C)) - Q0, 0.0, hi, xtol=1e-15, rtol=1e-14)
    att = math.atan2(np.pi * math.sqrt(1.0 - rho0**2), 2.0 * rho0)
    return FilmEquilibrium(rho0=rho0, attitude=att, x0=-rho0 * math.sin(att),
                           y0=rho0 * math.cos(att))


# ------------------------------------------------------------------ compiled Cartesian kernels


@njit(cache=True)
def film_force_xy(x, y, u, v, omega, Cs, squeeze_code, tang_squeeze):  # pragma: no cover
    """Cartesian film force (Fx, Fy) in units of Cs·rate for centre (x, y)/c and rates (u, v).

    ``omega`` is the spin speed and (u, v) = d(x, y)/dt in the same time unit; with
    ``Cs = C*/(m* c*)`` the result is the film acceleration of the journal / c*.
    Writes F = A (x, y) + B (−y, x) with a = x u + y v = ρρ̇, b = x v − y u = ρ²φ̇.
    """
    r2 = x * x + y * y
    if r2 < 1e-300:
        return 0.0, 0.0
    ir2 = 1.0 / r2
    irho = math.sqrt(ir2)
    ip = 1.0 / (1.0 - r2)
    iq = 1.0 / (2.0 + r2)
    isp = math.sqrt(ip)
    a = x * u + y * v
    b = x * v - y * u
    W = omega * r2 - 2.0 * b  # ρ² (ω − 2φ̇)
    if squeeze_code == 0:
        S = 0.5 * math.pi - (8.0 / math.pi) * iq
    else:
        S = math.pi
    A = -2.0 * Cs * (W * irho * iq * ip + a * S * ir2 * ip * isp)
    B = math.pi * Cs * W * ir2 * iq * isp
    if tang_squeeze:
        B += 4.0 * Cs * a * irho * iq * ip
    return A * x - B * y, A * y + B * x


@njit(inline="always")
def _film_jac_column(cf, dr2, da, db, dx, dy):  # pragma: no cover
    """Column (∂Fx, ∂Fy) of the film-force Jacobian for one variable.

    ``cf`` = (A, B, ∂A/∂r2, ∂A/∂a, ∂A/∂b, ∂B/∂r2, ∂B/∂a, ∂B/∂b, x, y); (dr2, da, db, dx, dy) are
    the partials of r2, a, b, x, y w.r.t. the variable.
    """
    A, B, A_r2, A_a, A_b, B_r2, B_a, B_b, x, y = cf
    dA = A_r2 * dr2 + A_a * da + A_b * db
    dB = B_r2 * dr2 + B_a * da + B_b * db
    return dA * x + A * dx - dB * y - B * dy, dA * y + A * dy + dB * x + B * dx


@njit(cache=True)
def film_force_jac(x, y, u, v, omega, Cs, squeeze_code, tang_squeeze):  # pragma: no cover
    """Partial derivatives of :func:`film_force_xy` w.r.t. (x, y, u, v).

    Returns the (2, 4) matrix row by row as 8 floats (∂Fx/∂(x, y, u, v), ∂Fy/∂(x, y, u, v)).
    Chain rule through r2 = x² + y², a = xu + yv, b = xv − yu with log-derivatives of the
    factors g1 = 1/(ρ q p), g2 = S/(r2 p^{3/2}), g3 = 1/(r2 q p^{1/2}).
    """
    r2 = x * x + y * y
    if r2 < 1e-300:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    rho = math.sqrt(r2)
    p = 1.0 - r2
    q = 2.0 + r2
    sp = math.sqrt(p)
    a = x * u + y * v
    b = x * v - y * u
    W = omega * r2 - 2.0 * b
    if squeeze_code == 0:
        S = 0.5 * math.pi - 8.0 / (math.pi * q)
        dS = 8.0 / (math.pi * q * q)
    else:
        S = math.pi
        dS = 0.0
    g1 = 1.0 / (rho * q * p)
    g1p = g1 * (-0.5 / r2 - 1.0 / q + 1.0 / p)
    g2 = S / (r2 * p * sp)
    g2p = dS / (r2 * p * sp) + g2 * (-1.0 / r2 + 1.5 / p)
    g3 = 1.0 / (r2 * q * sp)
    g3p = g3 * (-1.0 / r2 - 1.0 / q + 0.5 / p)
    A = -2.0 * Cs * (W * g1 + a * g2)
    A_r2 = -2.0 * Cs * (omega * g1 + W * g1p + a * g2p)
    A_a = -2.0 * Cs * g2
    A_b = 4.0 * Cs * g1
    B = math.pi * Cs * W * g3
    B_r2 = math.pi * Cs * (omega * g3 + W * g3p)
    B_a = 0.0
    B_b = -2.0 * math.pi * Cs * g3
    if tang_squeeze:
        B += 4.0 * Cs * a * g1
        B_r2 += 4.0 * Cs * a * g1p
        B_a += 4.0 * Cs * g1
    # columns x, y, u, v: d(r2, a, b)/d(x, y, u, v) = (2x, 2y, 0, 0), (u, v, x, y), (v, −u, −y, x)
    cf = (A, B, A_r2, A_a, A_b, B_r2, B_a, B_b, x, y)
    fxx, fyx = _film_jac_column(cf, 2.0 * x, u, v, 1.0, 0.0)
    fxy, fyy = _film_jac_column(cf, 2.0 * y, v, -u, 0.0, 1.0)
    fxu, fyu = _film_jac_column(cf, 0.0, x, -y, 0.0, 0.0)
    fxv, fyv = _film_jac_column(cf, 0.0, y, x, 0.0, 0.0)
    return fxx, fxy, fxu, fxv, fyx, fyy, fyu, fyv

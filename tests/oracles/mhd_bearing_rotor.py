"""Oracles of the MHD-bearing rotor (paper 001): the film law in polar numpy form, a direct
Reynolds solver, a pure-numpy right-hand side and the array form of the outputs.

Independent of the compiled equations of ``rotor_twin.models.mhd_bearing_rotor`` (except
:func:`mhd_out`, the array adapter over ``equations.outputs`` that the array-form RK4 oracle
drives): the tests hold the closed-form film law against the Reynolds equation and the compiled
right-hand side against :func:`rhs_numpy`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numba import njit
from scipy.linalg import solve_banded
from scipy.sparse import csr_matrix
from scipy.sparse.linalg import spsolve

from rotor_twin.models.mhd_bearing_rotor import MHDBearingRotor
from rotor_twin.models.mhd_bearing_rotor.equations import constants, outputs, state_tuple
from rotor_twin.models.mhd_bearing_rotor.oil_film import SQUEEZE_CODES, SqueezeLaw
from rotor_twin.models.mhd_bearing_rotor.params import CODE_QUAD, CODE_RIGID, CODE_SOFT
from rotor_twin.models.mhd_bearing_rotor.studies import quadratic_rotor


@dataclass(frozen=True)
class FilmForces:
    """Radial (along the eccentricity) and tangential (along the spin) film force components."""

    P_r: np.ndarray
    P_tau: np.ndarray



def squeeze_coefficient(rho: np.ndarray | float, squeeze_law: SqueezeLaw = "pi_film") -> np.ndarray:
    """Radial squeeze coefficient S(ρ): π/2 − 8/(π q) (π-film) or π (2π film)."""
    rho = np.asarray(rho, dtype=float)
    if squeeze_law == "pi_film":
        return np.pi / 2 - 8.0 / (np.pi * (2.0 + rho**2))
    if squeeze_law == "full_film":
        return np.full_like(rho, np.pi)
    raise ValueError(f"squeeze_law: must be one of {', '.join(SQUEEZE_CODES)} "
                     f"(got {squeeze_law!r})")


def film_forces_polar(rho: np.ndarray | float, rho_dot: np.ndarray | float,
                      phi_dot: np.ndarray | float, omega: float = 1.0, C: float = 1.0,
                      squeeze_law: SqueezeLaw = "pi_film",
                      tangential_squeeze: bool = False) -> FilmForces:
    """Closed-form film forces P_r, P_τ (vectorised numpy; the deck's law, see the module doc).

    ``rho`` is the eccentricity ratio (0 <= ρ < 1), ``rho_dot`` and ``phi_dot`` the rates in the
    time unit of ``omega`` (dimensionless: ω = 1); the result is in units of ``C`` times that
    rate, i.e. of ``m* ω*² c*`` when C is the deck's dimensionless C = C*/(m* ω* c*).
    """
    rho = np.asarray(rho, dtype=float)
    if np.any((rho < 0) | (rho >= 1)):
        raise ValueError("rho: must be >= 0 and < 1 (journal inside the clearance)")
    rd = np.asarray(rho_dot, dtype=float)
    w = omega - 2.0 * np.asarray(phi_dot, dtype=float)
    p = 1.0 - rho**2
    q = 2.0 + rho**2
    S = squeeze_coefficient(rho, squeeze_law)
    P_r = -2.0 * C * (rho**2 * w / (q * p) + rd * S / p**1.5)
    P_tau = C * np.pi * rho * w / (q * np.sqrt(p))
    if tangential_squeeze:
        P_tau = P_tau + 4.0 * C * rho * rd / (q * p)
    return FilmForces(P_r=P_r, P_tau=P_tau)


def reynolds_film_forces(rho: float, rho_dot: float, phi_dot: float, omega: float = 1.0,
                         C: float = 1.0, film: Literal["pi", "full"] = "pi",
                         n_cells: int = 4000) -> FilmForces:
    """Film forces by direct numerical solution of the long-bearing Reynolds equation.

    Algorithm: second-order finite volumes for d/dψ(H³ dp/dψ) = ρ(ω−2φ̇) sin ψ − 2ρ̇ cos ψ on
    ``n_cells`` cells, H³ evaluated at the cell faces; ``film="pi"`` solves on [π, 2π] with
    p = 0 at both ends (Gümbel π-film, the convergent half for ω − 2φ̇ > 0), ``film="full"`` on
    the periodic [0, 2π] with the gauge p(0) = 0 (forces are independent of the constant). The
    pressure is integrated by the trapezoid rule: P_r = −∫ p cos ψ dψ, P_τ = −∫ p sin ψ dψ
    (units of C). The discretisation error is O(n_cells⁻²): 4000 cells give ~1e-7 relative
    accuracy for ρ <= 0.9.
    """
    if not 0.0 <= rho < 1.0:
        raise ValueError(f"rho: must be >= 0 and < 1 (got {rho!r})")
    if n_cells < 16:
        raise ValueError(f"n_cells: must be >= 16 (got {n_cells!r})")
    w = omega - 2.0 * phi_dot
    if film == "pi":
        psi = np.linspace(np.pi, 2.0 * np.pi, n_cells + 1)
        d = psi[1] - psi[0]
        Hf = (1.0 - rho * np.cos(0.5 * (psi[1:] + psi[:-1]))) ** 3  # faces between nodes
        rhs = (rho * w * np.sin(psi) - 2.0 * rho_dot * np.cos(psi))[1:-1] * d * d
        n = n_cells - 1
        ab = np.zeros((3, n))
        ab[0, 1:] = Hf[1:-1]
        ab[1, :] = -(Hf[:-1] + Hf[1:])
        ab[2, :-1] = Hf[1:-1]
        p = np.zeros(n_cells + 1)
        p[1:-1] = solve_banded((1, 1), ab, rhs)
        P_r = -np.trapezoid(p * np.cos(psi), psi)
        P_tau = -np.trapezoid(p * np.sin(psi), psi)
    elif film == "full":
        psi = np.linspace(0.0, 2.0 * np.pi, n_cells, endpoint=False)
        d = 2.0 * np.pi / n_cells
        Hf = (1.0 - rho * np.cos(psi + 0.5 * d)) ** 3  # face i between node i and i+1
        idx = np.arange(n_cells)
        rows = np.concatenate([idx, idx, idx])
        cols = np.concatenate([idx, (idx + 1) % n_cells, (idx - 1) % n_cells])
        vals = np.concatenate([-(Hf + np.roll(Hf, 1)), Hf, np.roll(Hf, 1)])
        keep = rows != 0  # replace one (redundant) equation by the gauge p(0) = 0
        rows = np.concatenate([rows[keep], [0]])
        cols = np.concatenate([cols[keep], [0]])
        vals = np.concatenate([vals[keep], [1.0]])
        A = csr_matrix((vals, (rows, cols)), shape=(n_cells, n_cells))
        rhs = (rho * w * np.sin(psi) - 2.0 * rho_dot * np.cos(psi)) * d * d
        rhs[0] = 0.0
        p = spsolve(A.tocsc(), rhs)
        P_r = -np.sum(p * np.cos(psi)) * d
        P_tau = -np.sum(p * np.sin(psi)) * d
    else:
        raise ValueError(f"film: must be 'pi' or 'full' (got {film!r})")
    return FilmForces(P_r=np.asarray(C * P_r), P_tau=np.asarray(C * P_tau))


def rhs_numpy(model: MHDBearingRotor, t: float, y: np.ndarray, speed: float) -> np.ndarray:
    """Pure-numpy state derivative of ``model`` (polar film law), independent of the compiled
    equations (the state-vector layout of the model)."""
    pr = model.params
    w = pr.omega
    y = np.asarray(y, dtype=float)
    dy = np.zeros_like(y)
    code = pr.code
    na = 6 if code == CODE_RIGID else 4
    x, yy, u, v = y[:4]
    dy[0], dy[1] = u, v
    dy[na] = speed
    dy[na + 1] = pr.Omega_star
    exc = pr.Q * w * w * np.sin(y[na + 1])
    if code == CODE_QUAD:
        xd, yd = u / w, v / w
        qr = quadratic_rotor(pr)
        a, b = qr.alpha_q, qr.beta_q
        mono = np.array([x * x, yy * yy, x * xd, x * yy, x * yd, yy * xd, yy * yd])
        ax = -pr.alpha * x + pr.beta * yd - 2 * pr.mu1 * xd + np.dot(a, mono)
        ay = -pr.alpha * yy - pr.beta * xd - 2 * pr.mu2 * yd + np.dot(b, mono)
        dy[2] = w * w * ax
        dy[3] = w * w * ay + exc
        return dy
    rho = np.hypot(x, yy)
    phi = np.arctan2(yy, x)
    rho_dot = (x * u + yy * v) / rho
    phi_dot = (x * v - yy * u) / rho**2
    f = film_forces_polar(rho, rho_dot, phi_dot, omega=speed, C=pr.C * w,
                          squeeze_law=pr.squeeze_law, tangential_squeeze=pr.tangential_squeeze)
    fx = f.P_r * np.cos(phi) - f.P_tau * np.sin(phi)
    fy = f.P_r * np.sin(phi) + f.P_tau * np.cos(phi)
    ex, ey = x - model.film_equilibrium.x0, yy - model.film_equilibrium.y0
    if code == CODE_SOFT:
        mx = -pr.gamma * w * u - pr.lam * w * w * ex
        my = -pr.gamma * w * v - pr.lam * w * w * ey
    else:
        zx, zy = y[4], y[5]
        d = pr.delta
        mx = -pr.gamma * w * u - pr.lam * w * w * (d * ex + (1 - d) * zx)
        my = -pr.gamma * w * v - pr.lam * w * w * (d * ey + (1 - d) * zy)
        for k, (vel, z) in enumerate(((u, zx), (v, zy))):
            g = pr.gamma_BW + pr.beta_BW * np.sign(vel) * np.sign(z)
            dy[4 + k] = (pr.k_z - g * abs(z) ** pr.n_BW) * vel
    dy[2] = fx + mx
    dy[3] = fy + my + pr.Q0 * w * w + exc
    return dy


@njit(cache=True)
def mhd_out(t, y, s, p, row):  # pragma: no cover
    """One SI output row of state vector ``y`` into ``row`` (``equations.outputs`` on arrays)."""
    k = constants(p)
    code = k[0]
    rigid = code == CODE_RIGID
    na = 6 if rigid else 4
    r = outputs(state_tuple(y, rigid), (s, math.sin(y[na + 1])), k)
    ncol = 12 if code == CODE_QUAD else (18 if rigid else 16)
    for q in range(ncol):
        row[q] = r[q]

"""The stationary solution (10), (11) with its stability (12), and the linear modes (5), (6).

Brommundt (2004), Sects. 2 and 3.1. These are the analyses the model itself needs (its
:meth:`~.model.GearCouplingRotor.equilibrium`, initial state and natural frequencies), so they
sit below :mod:`.model`; the shooting studies of Sects. 3.2 and 4 are in :mod:`.studies`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rotor_twin.models.gear_coupling_rotor.equations import gc_jac, gc_rhs
from rotor_twin.models.gear_coupling_rotor.params import I_EU, GearCouplingParams

__all__ = ["LinearModes", "StationarySolution", "linear_modes", "stationary_solution"]


@dataclass
class StationarySolution:
    """The stationary displacement u0 of eqs. (10), (11) and its linear stability (eq. 12)."""

    x0: float
    y0: float
    rho: float
    gamma: float
    eigenvalues: np.ndarray
    sigma_max: float

    @property
    def stable(self) -> bool:
        """True when every eigenvalue of eq. (12) has a negative real part."""
        return self.sigma_max < 0.0


@dataclass
class LinearModes:
    """Eigenvalues λ_k [1/s] and eigenvectors u_k (dominant component 1) of eq. (5), (6)."""

    eigenvalues: np.ndarray
    eigenvectors: np.ndarray


def linear_modes(params: GearCouplingParams, speed: float | None = None) -> LinearModes:
    """Eigen-solutions of the linear system (M_F = 0), eqs. (5), (6), at ``speed`` [rad/s].

    Returns the two eigenvalues with positive imaginary part, mode 1 (smaller |Im|, the
    backward x-mode) first, and the eigenvectors u = (x, y) normalised so that the dominant
    component equals 1, as printed in (6). ``speed`` defaults to the nominal Ω.
    """
    P = params
    s = P.Omega if speed is None else speed
    Mi = 1.0 / P.m
    C = np.array([[P.d_x, s * P.G], [-s * P.G, P.d_y]])
    K = np.diag([P.k_x, P.k_y])
    A = np.zeros((4, 4))
    A[0:2, 2:4] = np.eye(2)
    A[2:4, 0:2] = -Mi * K
    A[2:4, 2:4] = -Mi * C
    lam, vec = np.linalg.eig(A)
    keep = np.where(lam.imag > 0)[0]
    keep = keep[np.argsort(lam[keep].imag)]
    vals = lam[keep]
    vecs = []
    for k in keep:
        u = vec[0:2, k]
        u = u / u[np.argmax(np.abs(u))]
        vecs.append(u)
    return LinearModes(eigenvalues=vals, eigenvectors=np.array(vecs))


def stationary_solution(params: GearCouplingParams,
                        speed: float | None = None) -> StationarySolution:
    """Stationary displacement u0 = (ρ cos γ, -ρ sin γ) of eqs. (10), (11) and its stability.

    Solves (k_x k_y ρ² + F²)/sqrt(k_x² ρ² + F²) = m_a W with F = (M_F/l2) tanh(Ωρ/v*)
    (the square root of eq. (11)₁) by bracketing; tan γ = k_x ρ / F. Valid for e_U = 0
    (the unbalance is ignored) and a_x = 0; for a_x ≠ 0 the two static equations are solved
    by Newton from that start. The stability follows from the eigenvalues of the Jacobian
    (eq. 12) at u0; ``sigma_max`` is the largest real part [1/s] (Fig. 5b). ``speed``
    [rad/s] defaults to the nominal Ω.
    """
    # scipy.optimize is imported on first use: importing it costs about a second of start-up
    # in every process that loads the model (nodes, CLI), most of which never need it
    from scipy.optimize import brentq, fsolve

    P = params
    s = P.Omega if speed is None else speed
    F0, vs = P.M_F / P.l2, P.v_star
    load = P.m_a * P.W
    sign = 1.0 if load >= 0 else -1.0
    L = abs(load)
    if L == 0.0:
        x0 = y0 = rho = gamma = 0.0
    else:
        def g(r: float) -> float:
            F = F0 * math.tanh(s * r / vs) if s > 0 else 0.0
            return (P.k_x * P.k_y * r * r + F * F) / math.sqrt(P.k_x ** 2 * r * r + F * F) - L

        hi = 2.0 * L / min(P.k_x, P.k_y) + 1e-12
        rho = brentq(g, 1e-30, hi, xtol=1e-30, rtol=1e-14, maxiter=500)
        F = F0 * math.tanh(s * rho / vs) if s > 0 else 0.0
        gamma = math.atan2(P.k_x * rho, F)
        x0, y0 = sign * rho * math.cos(gamma), -sign * rho * math.sin(gamma)
    p = P.packed()
    p[I_EU] = 0.0
    if P.a_x != 0.0:
        def res(u: np.ndarray) -> np.ndarray:
            yv = np.array([u[0], u[1], 0.0, 0.0, 0.0])
            d = np.empty(5)
            gc_rhs(0.0, yv, float(s), p, d)
            return d[2:4] * P.m

        sol = fsolve(res, np.array([x0 + P.a_x, y0]), xtol=1e-14)
        x0, y0 = float(sol[0]), float(sol[1])
        rho, gamma = math.hypot(x0, y0), math.atan2(-y0, x0)
    J = np.empty((5, 5))
    gc_jac(0.0, np.array([x0, y0, 0.0, 0.0, 0.0]), float(s), p, J)
    ev = np.linalg.eigvals(J[:4, :4])
    return StationarySolution(x0=x0, y0=y0, rho=rho, gamma=gamma, eigenvalues=ev,
                              sigma_max=float(ev.real.max()))

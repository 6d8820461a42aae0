"""Linear modes of the spiral bevel model (paper 003, §2.4): natural frequencies and damping.

The mean-stiffness, zero-backlash linearisation (Eqs. 29-41): the 4-DOF model with the load
inertia (Eq. 33, Tables 2-3), the 3-DOF chain that is integrated (load clamped) and the
two-inertia rigid-shaft model (Eq. 36). The model uses it for its step size and the paper's
frequency axis; :func:`modal_analysis` is also the study behind Tables 2-3.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

from rotor_twin.models.spiral_bevel.params import SpiralBevelParams

__all__ = ["ModalResult", "modal_analysis"]


@dataclass(frozen=True)
class ModalResult:
    """Linear modes of the mean-stiffness, zero-backlash system (Eqs. 29–41)."""

    dofs: tuple[str, ...]
    omega: np.ndarray
    """Undamped natural frequencies [rad/s] (Eq. 37), rigid-body modes excluded."""
    eigenvalues: np.ndarray
    """Damped eigenvalues (Duncan form, Eqs. 38–40), upper half-plane, sorted [rad/s]."""
    zeta: np.ndarray
    """Modal damping ratios -Re(lambda)/|lambda|."""
    shapes: np.ndarray
    """Undamped mode shapes (columns), each normalised by its largest entry (Table 2)."""


def _matrices(p: SpiralBevelParams,
              load: str) -> tuple[np.ndarray, np.ndarray, np.ndarray, tuple[str, ...]]:
    a2 = p.a**2
    rp, rg = p.r_p, p.r_g

    def mesh(k: float, kp: float, kg: float) -> np.ndarray:
        return np.array([
            [kp + a2 * rp * rp * k, -a2 * rp * rg * k, -kp, 0.0],
            [-a2 * rp * rg * k, kg + a2 * rg * rg * k, 0.0, -kg],
            [-kp, 0.0, kp, 0.0],
            [0.0, -kg, 0.0, kg]])

    M = np.diag([p.I_p, p.I_g, p.I_m, p.I_l])
    K = mesh(p.k0, p.K_t_p, p.K_t_g)
    C = mesh(p.C_m, p.C_t_p, p.C_t_g)
    dofs = ("phi_p", "theta_g", "phi_m", "theta_l")
    if load == "inertia":
        return M, K, C, dofs
    if load == "clamped":
        idx = [0, 1, 2]
    elif load == "sdof":
        idx = [0, 1]
        K = mesh(p.k0, 0.0, 0.0)
        C = mesh(p.C_m if p.variant == "chain" else 2 * p.xi_sdof * p.m_eq * p.omega_n, 0.0, 0.0)
    else:
        raise ValueError(f"load: must be 'inertia', 'clamped' or 'sdof' (got {load!r})")
    ix = np.ix_(idx, idx)
    return M[ix], K[ix], C[ix], tuple(dofs[i] for i in idx)


def modal_analysis(p: SpiralBevelParams, load: str = "inertia") -> ModalResult:
    """Natural frequencies, damped eigenvalues and modal damping of the linearised system.

    Linearisation of §2.4: ``K_m = k0``, zero backlash, the mesh damping ``C_m`` along the line
    of action. ``load="inertia"`` is the paper's 4-DOF model (Eq. 33, one rigid-body mode,
    Tables 2–3); ``"clamped"`` the 3-DOF chain that is integrated (``theta_l = 0``);
    ``"sdof"`` the two-inertia rigid-shaft model (Eq. 36, mesh block only). The damped problem
    is solved in Duncan's state-space form ``A y' + B y = 0`` with ``A = [[0, M], [M, C]]``,
    ``B = [[-M, 0], [0, K]]`` (Eqs. 38–40). Mode shapes are reported as in Table 2: the gear
    rotation scaled by ``r_g/r_p`` (pinion-equivalent), each mode normalised by its largest entry.
    """
    M, K, C, dofs = _matrices(p, load)
    n = M.shape[0]
    w2, V = sla.eigh(K, M)
    scale = float(np.max(np.abs(np.diag(K)) / np.diag(M)))
    keep = w2 > 1e-9 * scale
    omega = np.sqrt(w2[keep])
    V = V[:, keep]
    if "theta_g" in dofs:
        V = V.copy()
        V[dofs.index("theta_g")] *= p.r_g / p.r_p
    if "theta_l" in dofs:
        V[dofs.index("theta_l")] *= p.r_g / p.r_p
    idx = np.argmax(np.abs(V), axis=0)
    V = V / V[idx, np.arange(V.shape[1])]
    A = np.block([[np.zeros((n, n)), M], [M, C]])
    B = np.block([[-M, np.zeros((n, n))], [np.zeros((n, n)), K]])
    ev = sla.eig(-B, A, right=False)
    ev = ev[ev.imag > 1e-6 * math.sqrt(scale)]
    ev = ev[np.argsort(ev.imag)]
    return ModalResult(dofs=dofs, omega=omega, eigenvalues=ev, zeta=-ev.real / np.abs(ev),
                       shapes=V)

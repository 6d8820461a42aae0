"""Linear studies of the dual rotor: Campbell diagram, critical speeds, unbalance response.

Chen, Hou et al. (2024) place their resonances with a Campbell diagram (Fig. 3) of the
linearised system at λ = 1.2: the HP-excited P1 at ω₁ ≈ 160 rad/s and the LP-excited P2 at
ω₁ ≈ 190 rad/s (Sect. 4.1). The inter-shaft bearing is linearised at the radial load ``W_ref``
(:func:`.linear.reference_stiffness`). Each study runs either on the reduced matrices (fast) or
on the full 284-DOF ones (``reduced=False``, the check of the reduction).
"""
from __future__ import annotations

import numpy as np

from rotor_twin.models.dual_rotor import layout as L
from rotor_twin.models.dual_rotor.fe import DOF_PER_NODE
from rotor_twin.models.dual_rotor.linear import (
    CAMPBELL_GRID,
    CriticalSpeeds,
    WhirlModes,
    campbell_reduced,
    critical_speed_crossings,
    whirl_modes,
)
from rotor_twin.models.dual_rotor.model import DualRotor

__all__ = ["CriticalSpeeds", "campbell", "critical_speeds", "unbalance_response"]


def campbell(model: DualRotor, omega1: np.ndarray, k: int = 8,
             reduced: bool = True) -> list[WhirlModes]:
    """Damped whirl modes of the linearised system on a grid of ω₁ (ω₂ = λ ω₁).

    ``reduced`` uses the reduced matrices (fast); otherwise the full 284-DOF ones.
    """
    lam = model.params.lam
    if reduced:
        Kr, rxy = model.linear_reduced()
        return campbell_reduced(model.basis, Kr, lam, omega1, rxy, k)
    out = []
    asm = model.assembly
    rxy_full = L.rotor_xy_dofs()
    for w in np.atleast_1d(omega1):
        C = asm.C + w * asm.G_L + lam * w * asm.G_H
        out.append(whirl_modes(asm.M, C, model.K_lin, float(w), rxy_full, k))
    return out


def critical_speeds(model: DualRotor, omega1: np.ndarray | None = None,
                    k: int = 6) -> CriticalSpeeds:
    """Linear critical speeds at the model's λ: crossings of forward whirl modes with the
    excitation lines ω₂ = λω₁ (HP unbalance), ω₁ (LP unbalance) and 2ω₁ − ω₂ (the paper's
    dominant line of C2), by linear interpolation on a Campbell grid (default 100–300
    rad/s, 2 rad/s; reduced matrices, which match the full ones to < 0.1 %, see tests).
    """
    grid = CAMPBELL_GRID if omega1 is None else np.asarray(omega1, float)
    return critical_speed_crossings(grid, campbell(model, grid, k=3 * k), model.params.lam, k)


def unbalance_response(model: DualRotor, omega1: float,
                       reduced: bool = True) -> dict[str, complex]:
    """Linear steady unbalance response (bearing linearised at ``W_ref``), complex amplitudes.

    Solves (K_lin − ω² M + iω C(ω₁)) X = U ω² (e_x − i e_y) for the LP unbalance (ω = ω₁)
    and the HP unbalance (ω = ω₂), x = Re(X e^{iωt}); returns the x amplitudes at the LPT disk
    and of the inter-shaft relative displacement: ``LPT_LP``, ``IS_LP``, ``LPT_HP``, ``IS_HP``.
    With ``reduced`` the reduced matrices are used, else the full 284-DOF ones (the
    reduction check of the tests and the doc).
    """
    P = model.params
    lam = P.lam
    iL = DOF_PER_NODE * (L.NODE_LPT - 1)
    out = {}
    for tag, w, U, ex, ey in (("LP", omega1, P.U_LP, model.e_LPx, model.e_LPy),
                              ("HP", lam * omega1, P.U_HP, model.e_HPx, model.e_HPy)):
        f = U * w**2 * (ex - 1j * ey)
        if reduced:
            b = model.basis
            Kr = b.K + model.T.T @ model.K_b_lin @ model.T
            C = b.C + omega1 * b.G_L + lam * omega1 * b.G_H
            q = np.linalg.solve(Kr - w**2 * b.M + 1j * w * C, b.Phi.T @ f)
            X = b.Phi @ q
        else:
            a = model.assembly
            C = a.C + omega1 * a.G_L + lam * omega1 * a.G_H
            X = np.linalg.solve(model.K_lin - w**2 * a.M + 1j * w * C, f)
        out[f"LPT_{tag}"] = complex(X[iL])
        out[f"IS_{tag}"] = complex(model.B[:, 0] @ X)
    return out

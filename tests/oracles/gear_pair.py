"""Oracles of the gear pair (paper 002): an independent numpy right-hand side and the array
adapters of ``rotor_twin.models.gear_pair.equations`` for the generic array integrator
(``oracles.rkb5_events.rkb5_event_block``)."""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from rotor_twin.models.gear_pair import GearPair
from rotor_twin.models.gear_pair.equations import POS, VEL, coefficients, field, outputs
from rotor_twin.models.gear_pair.kernel import BOUND

__all__ = ["BOUND", "POS_A", "VEL_A", "edges", "gp_out", "gp_rhs", "rhs_numpy"]

POS_A = np.array(POS, dtype=np.int64)
VEL_A = np.array(VEL, dtype=np.int64)


def edges(m: GearPair) -> tuple[np.ndarray, np.ndarray]:
    """(lo, hi): the clearance edges -β, +β of x_d, x_p, x_r."""
    P = m.params
    hi = np.array([P.beta_d, P.beta_p, P.beta_r])
    return -hi, hi


@njit
def gp_rhs(t, y, s, p, mode, dy):
    """``equations.field`` on arrays: eq. (11) for the piece ``mode``, speed s = ω."""
    c, fo = coefficients(p)
    u = (y[0], y[1], y[2], y[3], y[4], y[5], y[6])
    du = field(u, math.sin(y[6] + c[12]), s, (mode[0], mode[1], mode[2]), c, fo)
    for q in range(7):
        dy[q] = du[q]


@njit
def gp_out(t, y, s, p, row):
    """``equations.outputs`` into one row."""
    st = (y[0], y[1], y[2], y[3], y[4], y[5], y[6])
    ph = y[6] + p[12]
    outputs(row.reshape((1, row.shape[0])), 0, st, s, math.sin(ph), math.cos(ph), p)


def rhs_numpy(m: GearPair, t: float, y: np.ndarray, speed: float) -> np.ndarray:
    """Pure-numpy eq. (11), written apart from ``equations``: dy/dt̄ [per second] at pinion
    speed ``speed`` with the true piecewise dead zones (no frozen piece), for reference
    integrations with ``solve_ivp`` over SI time (``y`` is the model state)."""
    P = m.params
    w = m.speed_to_omega(speed)

    def f(x, b):  # eq. (12)
        return x - np.clip(x, -b, b)

    fd, fp, fr = f(y[0], P.beta_d), f(y[1], P.beta_p), f(y[2], P.beta_r)
    exc = -P.F_i * w * w * np.sin(y[6] + P.psi_i) + P.F_o * np.sin(y[6] + P.psi_o)
    ad = -P.F_d - 2 * P.zeta11 * y[3] - 2 * P.zeta13 * y[5] - P.k11 * fd - P.k13 * fr
    ap = P.F_p - 2 * P.zeta22 * y[4] + 2 * P.zeta23 * y[5] - P.k22 * fp + P.k23 * fr
    ar = P.F_Ro + exc - 2 * P.zeta33 * y[5] - fr + ad - P.M32 * ap
    return P.omega_n * np.array([y[3], y[4], y[5], ad, ap, ar, w])

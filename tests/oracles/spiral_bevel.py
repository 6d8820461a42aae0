"""Test oracles of the spiral bevel model (paper 003).

* :func:`rhs_fourier`: the right-hand side in plain numpy, with the mesh stiffness and the GTE
  evaluated from the Fourier series of the Table 11 fits (the compiled equations interpolate
  tables of them), and the contact region classified from the state itself;
* :func:`generic_kernels`: block and Benettin kernels of the same signatures as the model's
  (``SpiralBevel._block`` / ``_lyap``) built on the generic array integrator of
  ``oracles.switched_rk4`` and array adapters over the model's ``equations``; a test makes a
  model run them with :func:`use_generic_kernels`.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from oracles.switched_rk4 import switched_benettin, switched_block
from rotor_twin.models.spiral_bevel import SpiralBevel
from rotor_twin.models.spiral_bevel.equations import (
    destinations,
    out_chain,
    out_sdof,
    rhs_chain,
    rhs_sdof,
    tables,
    tables_guards,
    tangent_chain,
    tangent_sdof,
)
from rotor_twin.models.spiral_bevel.params import P_XI


def rhs_fourier(m: SpiralBevel, t: float, y: np.ndarray, speed: float) -> np.ndarray:
    """dy/dt [1/s] of the model state at pinion speed ``speed`` from the Fourier series (numpy)."""
    q = m.params
    w = q.omega_n
    s = m.nd_speed(speed)
    y = np.asarray(y, dtype=float)
    psi = y[-1]
    ph = psi / (2.0 * np.pi)
    f = m.fits
    gs = q.gte_scale
    eF = gs * float(f.e_F(ph)) / q.b
    eR = gs * float(f.e_R(ph + q.psi_R / (2 * np.pi))) / q.b
    deF = gs * float(f.e_F.derivative(ph)) / q.b * s / (2 * np.pi)
    deR = gs * float(f.e_R.derivative(ph + q.psi_R / (2 * np.pi))) / q.b * s / (2 * np.pi)
    KF = (q.k0 + q.K_m_harmonics * (float(f.K_F(ph)) - f.K_F.c0)) / q.k0
    KR = (f.K_R.c0 + q.K_m_harmonics * (float(f.K_R(ph + q.psi_R / (2 * np.pi))) - f.K_R.c0)) / q.k0
    chain = q.variant == "chain"
    lam = y[0] - y[1] if chain else y[0]
    dlam = y[3] - y[4] if chain else y[1]
    xi = m.packed()[P_XI]
    if lam - eF > 1.0:
        F = KF * (lam - eF - 1.0) + 2 * xi * (dlam - deF)
    elif lam - eR < -1.0:
        F = KR * (lam - eR + 1.0) + 2 * xi * (dlam - deR)
    else:
        F = 2 * xi * (dlam - deF)
    if not chain:
        d = np.array([y[1], q.T_eq - F, s])
    else:
        nd = q.nondimensional()
        d = np.array([
            y[3], y[4], y[5],
            -q.mu_p * F - nd["K_t_p_bar"] * (y[0] - y[2]) - 2 * nd["C_t_p_bar"] * (y[3] - y[5]),
            q.mu_g * F - nd["K_t_g_bar"] * y[1] - 2 * nd["C_t_g_bar"] * y[4],
            nd["T_m_hat"] + nd["K_t_m_bar"] * (y[0] - y[2]) + 2 * nd["C_t_m_bar"] * (y[3] - y[5]),
            s])
    return w * d


# ----------------------------------------------------------------------------- array adapters


@njit
def _t7(y):
    return y[0], y[1], y[2], y[3], y[4], y[5], y[6]


@njit
def chain_rhs(t, y, s, p, r, dy):
    d = rhs_chain(p, r, s, _t7(y), tables(p, r, y[6]))
    for q in range(7):
        dy[q] = d[q]


@njit
def chain_aug(t, z, s, p, r, dz):
    tab = tables(p, r, z[6])
    d = rhs_chain(p, r, s, _t7(z), tab)
    v = tangent_chain(p, tab[2], _t7(z[7:]))
    for q in range(7):
        dz[q] = d[q]
        dz[7 + q] = v[q]


@njit
def chain_guards(t, y, s, p, r, g, dest):
    _, g0, g1 = tables_guards(p, r, y[0] - y[1], y[6])
    g[0] = g0
    g[1] = g1
    da, db = destinations(r)
    dest[0] = da
    dest[1] = db


@njit
def chain_out(t, y, s, p, r, row):
    out_chain(p, r, s, _t7(y), tables(p, r, y[6]), row)


@njit
def sdof_rhs(t, y, s, p, r, dy):
    d = rhs_sdof(p, r, s, (y[0], y[1], y[2]), tables(p, r, y[2]))
    for q in range(3):
        dy[q] = d[q]


@njit
def sdof_aug(t, z, s, p, r, dz):
    tab = tables(p, r, z[2])
    d = rhs_sdof(p, r, s, (z[0], z[1], z[2]), tab)
    v = tangent_sdof(p, tab[2], (z[3], z[4], z[5]))
    for q in range(3):
        dz[q] = d[q]
        dz[3 + q] = v[q]


@njit
def sdof_guards(t, y, s, p, r, g, dest):
    _, g0, g1 = tables_guards(p, r, y[0], y[2])
    g[0] = g0
    g[1] = g1
    da, db = destinations(r)
    dest[0] = da
    dest[1] = db


@njit
def sdof_out(t, y, s, p, r, row):
    out_sdof(p, r, s, (y[0], y[1], y[2]), tables(p, r, y[2]), row)


@njit
def state_row(t, y, s, p, r, row):
    for q in range(y.shape[0]):
        row[q] = y[q]


# ----------------------------------------------------------------------------- generic kernels


@njit
def _block_chain(y, r, t0, dt, n, sub, p, s0, s1, Y, bound, nbound, maxev, states):
    if states:
        return switched_block(chain_rhs, chain_guards, state_row, y, r, t0, dt, n, sub, p, s0,
                              s1, Y, bound, nbound, maxev, 2)
    return switched_block(chain_rhs, chain_guards, chain_out, y, r, t0, dt, n, sub, p, s0, s1,
                          Y, bound, nbound, maxev, 2)


@njit
def _block_sdof(y, r, t0, dt, n, sub, p, s0, s1, Y, bound, nbound, maxev, states):
    if states:
        return switched_block(sdof_rhs, sdof_guards, state_row, y, r, t0, dt, n, sub, p, s0,
                              s1, Y, bound, nbound, maxev, 2)
    return switched_block(sdof_rhs, sdof_guards, sdof_out, y, r, t0, dt, n, sub, p, s0, s1,
                          Y, bound, nbound, maxev, 2)


@njit
def _lyap_chain(z, r, t0, h, n, per, m, p, s, maxev):
    return switched_benettin(chain_aug, chain_guards, z, r, t0, h, n, per, m, p, s, maxev, 2)


@njit
def _lyap_sdof(z, r, t0, h, n, per, m, p, s, maxev):
    return switched_benettin(sdof_aug, sdof_guards, z, r, t0, h, n, per, m, p, s, maxev, 2)


def generic_kernels(variant: str):
    """(block, Benettin) kernels of ``variant`` on the generic array integrator."""
    if variant == "chain":
        return _block_chain, _lyap_chain
    return _block_sdof, _lyap_sdof


def use_generic_kernels(m: SpiralBevel) -> SpiralBevel:
    """Make ``m`` run the generic kernels (its ``advance``, ``stroboscopic``, ``lyapunov``)."""
    m._block, m._lyap = generic_kernels(m.params.variant)
    return m

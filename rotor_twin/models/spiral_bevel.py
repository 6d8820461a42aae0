"""Spiral bevel gear pair, pure torsional system with backlash (paper 003).

Paper 003: "Spiral Bevel Gears: bifurcation and chaos analyses of pure torsional system". A
helicopter-transmission spiral bevel gear (SBG) pair with backlash (contact loss and back-flank
contact), a time-varying mesh stiffness from nonlinear FE (drive and coast flank, Table 11) and
torsional shaft stiffness. Two models, selected by ``variant``:

* ``"sdof"``: the classical single-DOF model in the dynamic transmission error (DTE), Eq. (28),
  rigid shafts, damping ratio ``xi_sdof`` (paper §3.1: 0.024);
* ``"chain"``: the motor–pinion–gear chain with torsional shaft stiffness, Eqs. (22)–(24) (the
  4-DOF Eqs. (1)–(5) with the load inertia ``I_l`` taken as infinite, ``theta_l = 0``).

Mesh law, Eqs. (7)–(9): ``lambda = a (r_p phi_p - r_g theta_g)`` along the line of action, with
``a = cos(alpha) cos(beta)``; ``F_n = C_m (lambda' - e') + K_m(t) f(lambda - e)`` with the
backlash dead zone ``f`` of half-width ``b``; drive-flank stiffness ``K_m^F`` for
``lambda - e > b``, coast-flank stiffness ``K_m^R`` for ``lambda - e < -b``.

Internally the model integrates the nondimensional form of §2.1 (Eqs. 11–24): time
``tau = omega_n t`` with ``omega_n = sqrt(k0/m_eq)`` (Eq. 27), displacements along the line of
action divided by ``b``. Everything that leaves :meth:`SpiralBevel.advance` is SI. The
integrator is the event-aware RK4 of :mod:`rotor_twin.integrate.switched_rk4` (the dead-zone
edges are located, so the scheme keeps fourth order); steps are a fixed fraction of the mesh
period (``steps_per_mesh``) and of the period of the highest mode (``steps_per_mode``).
:meth:`SpiralBevel.advance` and :meth:`SpiralBevel.lyapunov` run it as the model's own
scalar-state kernels (:mod:`rotor_twin.models.spiral_bevel_kernel`: same steps and operations,
bit-identical results, about 3x faster, numba-cached); the generic ``switched_block`` /
``switched_benettin`` calls below remain as their reference.

Reconstructions of garbled or missing text are listed in ``docs/models/spiral_bevel.md``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Literal

import numpy as np
import scipy.linalg as sla
from numba import njit

from rotor_twin.parameters import param
from rotor_twin.integrate.switched_rk4 import switched_benettin, switched_block
from rotor_twin.models.base import Block, Channel, DivergenceError, DrivetrainModel, Shaft
from rotor_twin.models.mesh_stiffness import MeshFits, fit_table11, shifted
from rotor_twin.models.piecewise import backlash_piece

PAPER = ("Spiral Bevel Gears: bifurcation and chaos analyses of pure torsional system "
         "(seed 003)")

# ----------------------------------------------------------------------------- parameters


@dataclass(frozen=True)
class SpiralBevelParams:
    """Parameters of paper 003 (Appendix B, Table 9; Table 11 for the mesh tables)."""

    variant: Literal["sdof", "chain"] = param(
        "chain", source="§2.1 / §2.2",
        doc="'sdof': Eq. (28), rigid shafts; 'chain': motor-pinion-gear, Eqs. (22)-(24)")
    Omega_p: float = param(
        1800.0, unit="rad/s", symbol="Omega_p", lo=0.0, source="speed n_s (Eq. 10)",
        doc="pinion (input shaft) speed; not in the paper: default chosen so that "
            "omega_m/omega_n^No.2 ~ 1.2 for the chain (the periodic validation case of §3.4.4)")
    N_p: int = param(
        12, symbol="N_p", lo=1, hi=200, source="Appendix A (missing)",
        doc="pinion teeth; not in the extracted text: 12 is inferred (the NASA Glenn 12/36 "
            "spiral bevel test set reproduces r_p = 25.6 mm, r_g = 76.9 mm and beta = 35 deg)")
    N_g: int = param(
        36, symbol="N_g", lo=1, hi=600, source="Appendix A (missing); N_g/N_p = T_l/T_m = 3",
        doc="gear teeth; only the ratio 3 is in the paper (T_l = (N_g/N_p) T_m, Table 9)")
    alpha: float = param(20.0, unit="deg", symbol="alpha", lo=0.0, hi=45.0, lo_open=True,
                         source="Table 9", doc="normal pressure angle")
    beta: float = param(35.0, unit="deg", symbol="beta", lo=0.0, hi=60.0, source="Table 9",
                        doc="mean spiral angle")
    b: float = param(0.35e-3, unit="m", symbol="b", lo=0.0, lo_open=True, hi=0.01,
                     source="Table 9", doc="half backlash: dead zone |lambda - e| <= b (Eq. 9)")
    r_p: float = param(25.6e-3, unit="m", symbol="r_p", lo=0.0, lo_open=True, hi=1.0,
                       source="Table 9", doc="pinion mean radius at the meshing point")
    r_g: float = param(76.9e-3, unit="m", symbol="r_g", lo=0.0, lo_open=True, hi=3.0,
                       source="Table 9", doc="gear mean radius at the meshing point")
    I_p: float = param(1.7e-4, unit="kg m^2", symbol="I_p^x", lo=0.0, lo_open=True,
                       source="Table 9", doc="pinion polar inertia")
    I_g: float = param(9.5e-3, unit="kg m^2", symbol="I_g^y", lo=0.0, lo_open=True,
                       source="Table 9", doc="gear polar inertia")
    I_m: float = param(2.7e-5, unit="kg m^2", symbol="I_m", lo=0.0, lo_open=True,
                       source="Table 9", doc="motor inertia (chain variant)")
    I_l: float = param(2.84, unit="kg m^2", symbol="I_l", lo=0.0, lo_open=True,
                       source="Table 9",
                       doc="load inertia: used by the 4-DOF modal analysis (Eq. 33); the chain "
                           "dynamics take it as infinite (Eqs. 22-24)")
    K_t_p: float = param(2.76e4, unit="N m/rad", symbol="K_t^p", lo=0.0, lo_open=True,
                         source="Table 9 (Eq. 3)", doc="pinion shaft torsional stiffness")
    K_t_g: float = param(8.27e4, unit="N m/rad", symbol="K_t^g", lo=0.0, lo_open=True,
                         source="Table 9 (Eq. 3)", doc="gear shaft torsional stiffness")
    C_t_p: float = param(0.07, unit="N m s/rad", symbol="C_t^p", lo=0.0, source="Table 9",
                         doc="pinion shaft damping (the table prints N s/m)")
    C_t_g: float = param(1.25, unit="N m s/rad", symbol="C_t^g", lo=0.0, source="Table 9",
                         doc="gear shaft damping (the table prints N s/m)")
    C_m: float = param(380.0, unit="N s/m", symbol="C_m", lo=0.0, source="Table 9",
                       doc="mesh damping (chain variant; the SDOF uses xi_sdof)")
    k0: float = param(1.4478e8, unit="N/m", symbol="k_0", lo=0.0, lo_open=True,
                      source="Table 9, Eq. (10)",
                      doc="mean drive-flank mesh stiffness; the harmonics come from the Table 11 fit")
    T_m: float = param(179.04, unit="N m", symbol="T_m", lo=0.0, source="Table 9",
                       doc="input (motor) torque")
    G: float = param(77e9, unit="Pa", symbol="G", lo=0.0, lo_open=True, source="Table 9, Eq. (3)",
                     doc="shear modulus (only for the Eq. 3 shaft-stiffness check)")
    tau_max: float = param(50e6, unit="Pa", symbol="tau_max", lo=0.0, lo_open=True,
                           source="Table 9, Eq. (3)",
                           doc="maximum shaft shear stress (only for the Eq. 3 check)")
    xi_sdof: float = param(0.024, symbol="xi", lo=0.0, hi=1.0, source="§3.1",
                           doc="SDOF mesh damping ratio used in the paper's simulations (C_m alone "
                               "would give 0.0257 by Eq. 27)")
    S: int = param(5, symbol="S", lo=0, hi=9, source="Table 9, Eqs. (6), (10)",
                   doc="Fourier harmonics of K_m and e fitted to Table 11 (20 samples: S <= 9)")
    K_m_harmonics: float = param(
        1.0, lo=0.0, hi=3.0, source="reconstruction",
        doc="multiplier of the fitted stiffness harmonics (1: Table 11 fit, 0: constant k0)")
    gte_scale: float = param(
        0.2, lo=0.0, hi=2.0, source="Eq. (6); calibrated to Table 4",
        doc="multiplier of the Table 11 GTE (Eq. 6). Not in the paper: with the full Table 11 GTE "
            "(1.0) contact loss starts far too early, without it (0.0) too late; 0.2 is "
            "calibrated on one number (SDOF forward onset, Table 4 case E = 0.849) and "
            "reproduces the other Table 4 bands (see the model doc)")
    psi_R: float = param(0.0, unit="rad", symbol="psi_R", lo=-math.pi, hi=math.pi,
                         source="reconstruction",
                         doc="mesh-phase offset of the coast-flank tables; not in the paper: 0")
    steps_per_mesh: int = param(20, lo=8, hi=4096,
                                doc="numerical: RK4 steps per mesh period (at least)")
    steps_per_mode: int = param(10, lo=4, hi=4096,
                                doc="numerical: RK4 steps per period of the highest linear mode")
    max_dte: float = param(1e3, lo=1.0, doc="numerical: |state|/b beyond which the run diverged")

    def validate(self) -> None:
        """Cross-field checks."""
        if self.r_g <= 0 or self.r_p <= 0:
            raise ValueError("r_p: radii must be > 0")

    # ---- derived constants (computed, never typed in) -------------------------------------
    @property
    def a(self) -> float:
        """Line-of-action projection factor a = cos(alpha) cos(beta) (Eq. 7; Table 9: 0.76975)."""
        return math.cos(math.radians(self.alpha)) * math.cos(math.radians(self.beta))

    @property
    def m_eq(self) -> float:
        """Equivalent mass m_eq = [(r_p a)^2/I_p + (r_g a)^2/I_g]^-1 (Eq. 27) [kg]."""
        a = self.a
        return 1.0 / ((self.r_p * a) ** 2 / self.I_p + (self.r_g * a) ** 2 / self.I_g)

    @property
    def omega_n(self) -> float:
        """SDOF mesh natural frequency omega_n = sqrt(k0/m_eq) (Eq. 27) [rad/s]."""
        return math.sqrt(self.k0 / self.m_eq)

    @property
    def xi_mesh(self) -> float:
        """Mesh damping ratio from C_m, xi = C_m/(2 m_eq omega_n) (Eq. 27)."""
        return self.C_m / (2.0 * self.m_eq * self.omega_n)

    @property
    def T_l(self) -> float:
        """Output torque T_l = (N_g/N_p) T_m (Eq. 5) [N m]."""
        return self.N_g / self.N_p * self.T_m

    @property
    def T_eq(self) -> float:
        """Nondimensional static mesh load T_eq = T_m/(r_p a b m_eq omega_n^2) (Eq. 27)."""
        return self.T_m / (self.r_p * self.a * self.b * self.m_eq * self.omega_n**2)

    @property
    def mu_p(self) -> float:
        """Pinion share of the mesh mass, m_eq (a r_p)^2 / I_p (mu_p + mu_g = 1)."""
        return self.m_eq * (self.a * self.r_p) ** 2 / self.I_p

    @property
    def mu_g(self) -> float:
        """Gear share of the mesh mass, m_eq (a r_g)^2 / I_g."""
        return self.m_eq * (self.a * self.r_g) ** 2 / self.I_g

    def nondimensional(self) -> dict[str, float]:
        """The nondimensional coefficients of Eqs. (12)–(15) with omega_n of Eq. (27)."""
        w = self.omega_n
        return {
            "K_t_g_bar": self.K_t_g / (self.I_g * w**2), "C_t_g_bar": self.C_t_g / (2 * self.I_g * w),
            "K_t_p_bar": self.K_t_p / (self.I_p * w**2), "C_t_p_bar": self.C_t_p / (2 * self.I_p * w),
            "K_t_m_bar": self.K_t_p / (self.I_m * w**2), "C_t_m_bar": self.C_t_p / (2 * self.I_m * w),
            "T_m_bar": self.T_m / (self.I_m * w**2),
            "T_m_hat": self.a * self.r_p * self.T_m / (self.b * self.I_m * w**2),
            "T_eq": self.T_eq, "xi_mesh": self.xi_mesh, "mu_p": self.mu_p, "mu_g": self.mu_g,
        }


def shaft_stiffness_eq3(T: float, G: float, tau_max: float) -> float:
    """Torsional shaft stiffness of Eq. (3), K_t = T G / (10 tau_max) [N m/rad].

    Eq. (3) combines K_t = G J / l with tau_max = T d / (2 J); the factor 10 corresponds to a
    shaft of length l = 5 d designed to the stress tau_max under the torque T.
    """
    return T * G / (10.0 * tau_max)


# ----------------------------------------------------------------------------- modal analysis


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


def _matrices(p: SpiralBevelParams, load: str) -> tuple[np.ndarray, np.ndarray, np.ndarray, tuple[str, ...]]:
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


# ----------------------------------------------------------------------------- packed params

NH = 10  # maximum harmonics in the packed vector
P_XI, P_MUP, P_MUG, P_KTP, P_KTG, P_KTM, P_CTP, P_CTG, P_CTM, P_TM, P_S, P_GTE = range(12)
P_B, P_W, P_K0, P_ARP, P_ARG, P_NP, P_NG, P_KTPD, P_KTGD, P_CTPD, P_CTGD, P_TEQ = range(12, 24)
P_KF = 32
P_KR = P_KF + 2 * NH + 1
P_EF = P_KR + 2 * NH + 1
P_ER = P_EF + 2 * NH + 1
P_LEN = P_ER + 2 * NH + 1
# mesh-phase tables (cubic Hermite in psi): value and derivative rows, NT nodes per mesh period
NT = 512
T_KF, T_DKF, T_KR, T_DKR, T_EF, T_DEF, T_D2EF, T_ER, T_DER, T_D2ER = range(10)
P_TAB = P_LEN
P_TOTAL = P_TAB + 10 * NT


def pack(p: SpiralBevelParams, fits: MeshFits | None = None) -> np.ndarray:
    """Packed parameter vector of the compiled right-hand sides (nondimensional, Eqs. 11–24)."""
    if fits is None:
        fits = fit_table11(p.S)
    nd = p.nondimensional()
    v = np.zeros(P_LEN)
    v[P_XI] = p.xi_sdof if p.variant == "sdof" else p.xi_mesh
    v[P_MUP], v[P_MUG] = p.mu_p, p.mu_g
    v[P_KTP], v[P_KTG], v[P_KTM] = nd["K_t_p_bar"], nd["K_t_g_bar"], nd["K_t_m_bar"]
    v[P_CTP], v[P_CTG], v[P_CTM] = nd["C_t_p_bar"], nd["C_t_g_bar"], nd["C_t_m_bar"]
    v[P_TM] = nd["T_m_hat"]
    v[P_TEQ] = p.T_eq
    v[P_S] = p.S
    v[P_GTE] = 1.0 if p.gte_scale > 0.0 else 0.0
    v[P_B], v[P_W], v[P_K0] = p.b, p.omega_n, p.k0
    v[P_ARP], v[P_ARG] = p.a * p.r_p, p.a * p.r_g
    v[P_NP], v[P_NG] = p.N_p, p.N_g
    v[P_KTPD], v[P_KTGD], v[P_CTPD], v[P_CTGD] = p.K_t_p, p.K_t_g, p.C_t_p, p.C_t_g
    S = p.S
    for base, fit, scale, mean, amp, delta in (
            (P_KF, fits.K_F, p.k0, p.k0, p.K_m_harmonics, 0.0),
            (P_KR, fits.K_R, p.k0, fits.K_R.c0, p.K_m_harmonics, p.psi_R),
            (P_EF, fits.e_F, p.b, fits.e_F.c0 * p.gte_scale, p.gte_scale, 0.0),
            (P_ER, fits.e_R, p.b, fits.e_R.c0 * p.gte_scale, p.gte_scale, p.psi_R)):
        ca, cb = shifted(fit, delta)
        v[base] = mean / scale
        v[base + 1:base + 1 + S] = amp * ca / scale
        v[base + 1 + NH:base + 1 + NH + S] = amp * cb / scale
    # tables of the series and their psi-derivatives at NT nodes (the compiled code
    # interpolates them: one table lookup is ~4x cheaper than sin/cos and the harmonic sums)
    tab = np.zeros((10, NT))
    psi = 2.0 * np.pi * np.arange(NT) / NT
    j = np.arange(1, S + 1)
    c, sn = np.cos(np.outer(psi, j)), np.sin(np.outer(psi, j))
    for base, rows in ((P_KF, (T_KF, T_DKF, None)), (P_KR, (T_KR, T_DKR, None)),
                       (P_EF, (T_EF, T_DEF, T_D2EF)), (P_ER, (T_ER, T_DER, T_D2ER))):
        a, b = v[base + 1:base + 1 + S], v[base + 1 + NH:base + 1 + NH + S]
        tab[rows[0]] = v[base] + c @ a + sn @ b
        tab[rows[1]] = -sn @ (j * a) + c @ (j * b)
        if rows[2] is not None:
            tab[rows[2]] = -c @ (j**2 * a) - sn @ (j**2 * b)
    v = np.concatenate([v, tab.ravel()])
    return v


# ----------------------------------------------------------------------------- compiled core


_DPSI = 2.0 * math.pi / NT
_INV_DPSI = NT / (2.0 * math.pi)
# The helpers below are inlined at numba-IR level (inline="always"): left to LLVM, the calls
# that pass arrays keep their reference-count updates and made a step 5-7x slower.


@njit(cache=True, inline="always")
def _cell(psi):  # pragma: no cover
    """Table cell of mesh phase ``psi``: node indices (i, i+1) mod NT and the fraction in [0, 1)."""
    u = psi * _INV_DPSI
    fl = math.floor(u)
    f = u - fl
    i = int(fl) & (NT - 1)
    return i, (i + 1) & (NT - 1), f


@njit(cache=True, inline="always")
def _herm(p, row, drow, i, j, f):  # pragma: no cover
    """Cubic Hermite interpolation of table ``row`` (derivative table ``drow``) in a cell."""
    a = P_TAB + row * NT
    d = P_TAB + drow * NT
    f2 = f * f
    h01 = f2 * (3.0 - 2.0 * f)
    h10 = f * (1.0 - f) * (1.0 - f)
    h11 = f2 * (f - 1.0)
    return p[a + i] + h01 * (p[a + j] - p[a + i]) + _DPSI * (h10 * p[d + i] + h11 * p[d + j])


@njit(cache=True, inline="always")
def _mesh(p, r, psi, Om, lam, dlam):  # pragma: no cover
    """Nondimensional mesh force of region ``r`` (Eqs. 8, 9, 20, 21).

    Returns ``(F, K, x)``: the force ``F = K f(x) + 2 xi (lam' - e')``, the stiffness acting on
    the deflection (0 when separated) and the deflection ``x = lam - e`` of the flank that
    governs region ``r`` (the drive flank when separated). ``K_m(psi)``, ``e(psi)`` and
    ``de/dpsi`` are the S-harmonic Fourier series of Table 11, tabulated at NT = 512 nodes per
    mesh period and interpolated by cubic Hermite polynomials (error < 1e-9 of k0).
    """
    i, j, f = _cell(psi)
    e = 0.0
    ed = 0.0
    # (plain if-blocks: numba's conditional expressions here made the step ~7x slower)
    if r == -1:
        if p[P_GTE] > 0.0:
            e = _herm(p, T_ER, T_DER, i, j, f)
            ed = Om * _herm(p, T_DER, T_D2ER, i, j, f)
        x = lam - e
        K = _herm(p, T_KR, T_DKR, i, j, f)
        fel = K * backlash_piece(x, 1.0, -1)
    else:
        if p[P_GTE] > 0.0:
            e = _herm(p, T_EF, T_DEF, i, j, f)
            ed = Om * _herm(p, T_DEF, T_D2EF, i, j, f)
        x = lam - e
        if r == 1:
            K = _herm(p, T_KF, T_DKF, i, j, f)
            fel = K * backlash_piece(x, 1.0, 1)
        else:
            K = 0.0
            fel = 0.0
    return fel + 2.0 * p[P_XI] * (dlam - ed), K, x


@njit(cache=True, inline="always")
def _gte(p, psi):  # pragma: no cover
    """Nondimensional GTE (e_F, e_R) at mesh phase ``psi`` (Eq. 6; zeros when off)."""
    if p[P_GTE] <= 0.0:
        return 0.0, 0.0
    i, j, f = _cell(psi)
    return _herm(p, T_EF, T_DEF, i, j, f), _herm(p, T_ER, T_DER, i, j, f)


@njit(cache=True, inline="always")
def _classify(lam, eF, eR):  # pragma: no cover
    if lam - eF > 1.0:
        return 1
    if lam - eR < -1.0:
        return -1
    return 0


@njit(cache=True, inline="always")
def _guards_lam(lam, eF, eR, r, g, dest):  # pragma: no cover
    if r == 1:
        g[0] = lam - eF - 1.0
        dest[0] = 0
        g[1] = 1.0
        dest[1] = 1
    elif r == 0:
        g[0] = 1.0 - (lam - eF)
        dest[0] = 1
        g[1] = lam - eR + 1.0
        dest[1] = -1
    else:
        g[0] = -1.0 - (lam - eR)
        dest[0] = 0
        g[1] = 1.0
        dest[1] = -1


# --- SDOF, Eq. (28): y = (lam, lam', psi) -------------------------------------------------


@njit(cache=True)
def sdof_rhs(t, y, s, p, r, dy):  # pragma: no cover
    """Eq. (28): lam'' + 2 xi (lam' - e') + K_m(tau) f(lam - e) = T_eq; psi' = Omega."""
    F, _, _ = _mesh(p, r, y[2], s, y[0], y[1])
    dy[0] = y[1]
    dy[1] = p[P_TEQ] - F
    dy[2] = s


@njit(cache=True)
def sdof_aug(t, z, s, p, r, dz):  # pragma: no cover
    """Eq. (28) plus its tangent dynamics (the phase is not perturbed)."""
    F, K, _ = _mesh(p, r, z[2], s, z[0], z[1])
    dz[0] = z[1]
    dz[1] = p[P_TEQ] - F
    dz[2] = s
    dz[3] = z[4]
    dz[4] = -(K * z[3] + 2.0 * p[P_XI] * z[4])
    dz[5] = 0.0


@njit(cache=True)
def sdof_guards(t, y, s, p, r, g, dest):  # pragma: no cover
    """Dead-zone edges lam = +-1 (Eq. 20), without GTE."""
    _guards_lam(y[0], 0.0, 0.0, r, g, dest)


@njit(cache=True)
def sdof_guards_gte(t, y, s, p, r, g, dest):  # pragma: no cover
    """Dead-zone edges lam - e = +-1 (Eq. 20), with GTE."""
    eF, eR = _gte(p, y[2])
    _guards_lam(y[0], eF, eR, r, g, dest)


@njit(cache=True)
def sdof_classify(y, p):  # pragma: no cover
    """Contact region of a state: 1 drive flank, 0 separated, -1 back flank."""
    eF, eR = _gte(p, y[2])
    return _classify(y[0], eF, eR)


@njit(cache=True)
def sdof_out(t, y, s, p, r, row):  # pragma: no cover
    """SI outputs of the SDOF variant (see ``SpiralBevel.channels``)."""
    F, K, x = _mesh(p, r, y[2], s, y[0], y[1])
    b, w, k0 = p[P_B], p[P_W], p[P_K0]
    row[0] = b * y[0]
    row[1] = b * w * y[1]
    row[2] = k0 * b * F
    row[3] = b * x
    row[4] = r
    row[5] = k0 * K
    row[6] = y[2]
    row[7] = s * w
    Np, Ng = p[P_NP], p[P_NG]
    # rigid rotation + vibratory split that conserves r_g I_p phi_p + r_p I_g theta_g
    row[8] = y[2] / Np + p[P_MUP] * b * y[0] / p[P_ARP]
    row[9] = s * w / Np + p[P_MUP] * b * w * y[1] / p[P_ARP]
    row[10] = y[2] / Ng - p[P_MUG] * b * y[0] / p[P_ARG]
    row[11] = s * w / Ng - p[P_MUG] * b * w * y[1] / p[P_ARG]


# --- chain, Eqs. (22)-(24): y = (y_p, y_g, y_m, y_p', y_g', y_m', psi) ----------------------


@njit(cache=True)
def chain_rhs(t, y, s, p, r, dy):  # pragma: no cover
    """Eqs. (22)–(24) in line-of-action coordinates y_i = a r_i q_i / b."""
    F, _, _ = _mesh(p, r, y[6], s, y[0] - y[1], y[3] - y[4])
    dy[0] = y[3]
    dy[1] = y[4]
    dy[2] = y[5]
    dy[3] = -p[P_MUP] * F - p[P_KTP] * (y[0] - y[2]) - 2.0 * p[P_CTP] * (y[3] - y[5])
    dy[4] = p[P_MUG] * F - p[P_KTG] * y[1] - 2.0 * p[P_CTG] * y[4]
    dy[5] = p[P_TM] + p[P_KTM] * (y[0] - y[2]) + 2.0 * p[P_CTM] * (y[3] - y[5])
    dy[6] = s


@njit(cache=True)
def chain_aug(t, z, s, p, r, dz):  # pragma: no cover
    """Eqs. (22)–(24) plus their tangent dynamics (the phase is not perturbed)."""
    F, K, _ = _mesh(p, r, z[6], s, z[0] - z[1], z[3] - z[4])
    dz[0] = z[3]
    dz[1] = z[4]
    dz[2] = z[5]
    dz[3] = -p[P_MUP] * F - p[P_KTP] * (z[0] - z[2]) - 2.0 * p[P_CTP] * (z[3] - z[5])
    dz[4] = p[P_MUG] * F - p[P_KTG] * z[1] - 2.0 * p[P_CTG] * z[4]
    dz[5] = p[P_TM] + p[P_KTM] * (z[0] - z[2]) + 2.0 * p[P_CTM] * (z[3] - z[5])
    dz[6] = s
    dF = K * (z[7] - z[8]) + 2.0 * p[P_XI] * (z[10] - z[11])
    dz[7] = z[10]
    dz[8] = z[11]
    dz[9] = z[12]
    dz[10] = -p[P_MUP] * dF - p[P_KTP] * (z[7] - z[9]) - 2.0 * p[P_CTP] * (z[10] - z[12])
    dz[11] = p[P_MUG] * dF - p[P_KTG] * z[8] - 2.0 * p[P_CTG] * z[11]
    dz[12] = p[P_KTM] * (z[7] - z[9]) + 2.0 * p[P_CTM] * (z[10] - z[12])
    dz[13] = 0.0


@njit(cache=True)
def chain_guards(t, y, s, p, r, g, dest):  # pragma: no cover
    """Dead-zone edges lam = +-1 with lam = y_p - y_g (Eq. 20), without GTE."""
    _guards_lam(y[0] - y[1], 0.0, 0.0, r, g, dest)


@njit(cache=True)
def chain_guards_gte(t, y, s, p, r, g, dest):  # pragma: no cover
    """Dead-zone edges lam - e = +-1 with lam = y_p - y_g (Eq. 20), with GTE."""
    eF, eR = _gte(p, y[6])
    _guards_lam(y[0] - y[1], eF, eR, r, g, dest)


@njit(cache=True)
def chain_classify(y, p):  # pragma: no cover
    """Contact region of a state: 1 drive flank, 0 separated, -1 back flank."""
    eF, eR = _gte(p, y[6])
    return _classify(y[0] - y[1], eF, eR)


@njit(cache=True)
def chain_out(t, y, s, p, r, row):  # pragma: no cover
    """SI outputs of the chain variant (see ``SpiralBevel.channels``)."""
    F, K, x = _mesh(p, r, y[6], s, y[0] - y[1], y[3] - y[4])
    b, w, k0 = p[P_B], p[P_W], p[P_K0]
    arp, arg = p[P_ARP], p[P_ARG]
    Np, Ng = p[P_NP], p[P_NG]
    row[0] = b * (y[0] - y[1])
    row[1] = b * w * (y[3] - y[4])
    row[2] = k0 * b * F
    row[3] = b * x
    row[4] = r
    row[5] = k0 * K
    row[6] = y[6]
    row[7] = s * w
    row[8] = y[6] / Np + b * y[0] / arp
    row[9] = s * w / Np + b * w * y[3] / arp
    row[10] = y[6] / Ng + b * y[1] / arg
    row[11] = s * w / Ng + b * w * y[4] / arg
    row[12] = y[6] / Np + b * y[2] / arp
    row[13] = s * w / Np + b * w * y[5] / arp
    tw = b * (y[2] - y[0]) / arp
    twd = b * w * (y[5] - y[3]) / arp
    row[14] = tw
    row[15] = twd
    row[16] = p[P_KTPD] * tw + p[P_CTPD] * twd
    tg = b * y[1] / arg
    tgd = b * w * y[4] / arg
    row[17] = tg
    row[18] = tgd
    row[19] = p[P_KTGD] * tg + p[P_CTGD] * tgd


# --- compiled entry points -----------------------------------------------------------------
# One pair (block integrator, Benettin) per variant and GTE switch on the generic kernels: the
# reference of spiral_bevel_kernel (tests, ``_run(generic=True)``, ``lyapunov(generic=True)``).
# numba cannot cache code that passes jitted functions as values ("dynamic globals"), so these
# compile once per process (a few seconds each, on first use); the functions they call are cached.


@njit
def _block_sdof(y, r, t0, dt, n, sub, p, s0, s1, Y, bound, nbound, maxev):  # pragma: no cover
    return switched_block(sdof_rhs, sdof_guards, sdof_out, y, r, t0, dt, n, sub, p, s0, s1, Y,
                          bound, nbound, maxev, 2)


@njit
def _block_sdof_gte(y, r, t0, dt, n, sub, p, s0, s1, Y, bound, nbound, maxev):  # pragma: no cover
    return switched_block(sdof_rhs, sdof_guards_gte, sdof_out, y, r, t0, dt, n, sub, p, s0, s1,
                          Y, bound, nbound, maxev, 2)


@njit
def _block_chain(y, r, t0, dt, n, sub, p, s0, s1, Y, bound, nbound, maxev):  # pragma: no cover
    return switched_block(chain_rhs, chain_guards, chain_out, y, r, t0, dt, n, sub, p, s0, s1, Y,
                          bound, nbound, maxev, 2)


@njit
def _block_chain_gte(y, r, t0, dt, n, sub, p, s0, s1, Y, bound, nbound, maxev):  # pragma: no cover
    return switched_block(chain_rhs, chain_guards_gte, chain_out, y, r, t0, dt, n, sub, p, s0,
                          s1, Y, bound, nbound, maxev, 2)


@njit
def _lyap_sdof(z, r, t0, h, n, per, m, p, s, maxev):  # pragma: no cover
    return switched_benettin(sdof_aug, sdof_guards, z, r, t0, h, n, per, m, p, s, maxev, 2)


@njit
def _lyap_sdof_gte(z, r, t0, h, n, per, m, p, s, maxev):  # pragma: no cover
    return switched_benettin(sdof_aug, sdof_guards_gte, z, r, t0, h, n, per, m, p, s, maxev, 2)


@njit
def _lyap_chain(z, r, t0, h, n, per, m, p, s, maxev):  # pragma: no cover
    return switched_benettin(chain_aug, chain_guards, z, r, t0, h, n, per, m, p, s, maxev, 2)


@njit
def _lyap_chain_gte(z, r, t0, h, n, per, m, p, s, maxev):  # pragma: no cover
    return switched_benettin(chain_aug, chain_guards_gte, z, r, t0, h, n, per, m, p, s, maxev, 2)


_ENTRY = {("sdof", False): (_block_sdof, _lyap_sdof), ("sdof", True): (_block_sdof_gte, _lyap_sdof_gte),
          ("chain", False): (_block_chain, _lyap_chain),
          ("chain", True): (_block_chain_gte, _lyap_chain_gte)}


# ----------------------------------------------------------------------------- the model

_COMMON = (
    Channel("dte", "m", "position", "mesh", "dynamic transmission error lambda (Eq. 7)"),
    Channel("dte_dot", "m/s", "velocity", "mesh", "DTE rate"),
    Channel("F_mesh", "N", "effort", "mesh", "mesh force along the line of action F_n (Eq. 8)"),
    Channel("x_mesh", "m", "other", "mesh",
            "mesh deflection lambda - e, the backlash-function argument (Eq. 9)"),
    Channel("contact", "1", "other", "mesh", "1 drive flank, 0 separated, -1 back flank"),
    Channel("K_mesh", "N/m", "other", "mesh", "stiffness of the flank in contact (0: separated)"),
    Channel("theta_mesh", "rad", "angle", "mesh", "integrated mesh phase"),
    Channel("omega_mesh", "rad/s", "speed", "mesh", "mesh angular frequency omega_m"),
    Channel("theta_p", "rad", "angle", "pinion", "pinion rotation (rigid + vibratory)"),
    Channel("Omega_p", "rad/s", "speed", "pinion", "pinion speed"),
    Channel("theta_g", "rad", "angle", "gear", "gear rotation (rigid + vibratory)"),
    Channel("Omega_g", "rad/s", "speed", "gear", "gear speed"),
)
_CHAIN = (
    Channel("theta_m", "rad", "angle", "motor", "motor rotation (rigid + vibratory)"),
    Channel("Omega_m", "rad/s", "speed", "motor", "motor speed"),
    Channel("twist_p", "rad", "position", "shaft_p", "pinion shaft twist phi_m - phi_p"),
    Channel("twist_rate_p", "rad/s", "velocity", "shaft_p", "pinion shaft twist rate"),
    Channel("T_shaft_p", "N m", "effort", "shaft_p", "pinion shaft torque (motor -> pinion)"),
    Channel("twist_g", "rad", "position", "shaft_g", "gear shaft twist theta_g - theta_l"),
    Channel("twist_rate_g", "rad/s", "velocity", "shaft_g", "gear shaft twist rate"),
    Channel("T_shaft_g", "N m", "effort", "shaft_g", "gear shaft torque (gear -> load)"),
)


@dataclass(frozen=True)
class SweepPoint:
    """Steady response at one frequency of a sweep (recorded after the transient)."""

    ratio: float
    """omega_m / omega_ref (the paper's frequency axis, see :meth:`SpiralBevel.frequency_ratio`)."""
    x_min: float
    """min of (lambda - e)/b over the record (the paper's min(lambda-bar), Table 4)."""
    x_max: float
    """max of (lambda - e)/b over the record."""
    x_rms: float
    """RMS of lambda/b over the record (the paper's amplitude-frequency diagrams)."""
    separated: float
    """fraction of the record with contact loss (contact state 0)."""
    backside: float
    """fraction of the record in back-flank contact (contact state -1)."""
    poincare: np.ndarray
    """(n_record, 2) stroboscopic points (lambda/b, lambda'/b per tau) once per mesh period."""
    period: int
    """smallest k with P_{i+k} = P_i over the record (1: period-1, ...), 0 if none up to 32."""


@dataclass(frozen=True)
class SweepResult:
    """A quasi-static frequency sweep with continuation (forward or backward)."""

    ratio: np.ndarray
    points: list[SweepPoint]
    state: np.ndarray
    """final state (to continue the sweep)."""

    def column(self, name: str) -> np.ndarray:
        """One scalar field of all points as an array (e.g. ``"x_min"``)."""
        return np.array([getattr(q, name) for q in self.points])

    def bands(self, name: str = "x_min", below: float = 1.0) -> list[tuple[float, float]]:
        """Contiguous runs of sweep points with ``name < below``, as (first, last) ratios in sweep order."""
        v = self.column(name) < below
        out: list[tuple[float, float]] = []
        start = None
        for i, flag in enumerate(v):
            if flag and start is None:
                start = i
            if not flag and start is not None:
                out.append((float(self.ratio[start]), float(self.ratio[i - 1])))
                start = None
        if start is not None:
            out.append((float(self.ratio[start]), float(self.ratio[-1])))
        return out


def poincare_period(P: np.ndarray, scale: float, rtol: float = 1e-5, kmax: int = 32) -> int:
    """Smallest k <= kmax such that the stroboscopic sequence repeats after k points, else 0.

    ``P`` is (n, d); the test is ``max_i |P_{i+k} - P_i| <= rtol * scale``. Pass as ``scale``
    the peak-to-peak range of the sampled signal over the record (so that round-off in the
    strobe phase and the last traces of the transient do not count) and choose ``rtol`` above
    that residue; 1e-5 suits records taken after a few hundred damped mesh periods.
    """
    n = P.shape[0]
    tol = rtol * max(scale, 1e-12)
    for k in range(1, min(kmax, n - 1) + 1):
        if np.max(np.abs(P[k:] - P[:-k])) <= tol:
            return k
    return 0


class SpiralBevel(DrivetrainModel):
    """Spiral bevel gear pair with backlash: SDOF (Eq. 28) or motor–pinion–gear chain (Eqs. 22–24)."""

    name = "spiral_bevel"
    paper = PAPER
    params_type = SpiralBevelParams
    speed_parameter = "Omega_p"
    speed_unit = "rad/s"

    def __init__(self, params: SpiralBevelParams | None = None) -> None:
        params = SpiralBevelParams() if params is None else params
        params.validate()
        super().__init__(params)
        self.fits = fit_table11(params.S)
        self.p = pack(params, self.fits)
        chain = params.variant == "chain"
        self._m = 7 if chain else 3
        self._rhs = chain_rhs if chain else sdof_rhs
        self._aug = chain_aug if chain else sdof_aug
        if params.gte_scale > 0.0:
            self._guards = chain_guards_gte if chain else sdof_guards_gte
        else:
            self._guards = chain_guards if chain else sdof_guards
        # the block integrator is the model's own scalar-state kernel (same algorithm and
        # operation order as the generic switched_block, which is kept for reference and tests)
        from rotor_twin.models import spiral_bevel_kernel as _kernel

        self._block_generic, self._lyap_generic = _ENTRY[(params.variant, params.gte_scale > 0.0)]
        self._block = _kernel.chain_block if chain else _kernel.sdof_block
        self._lyap = _kernel.chain_benettin if chain else _kernel.sdof_benettin
        self._out = chain_out if chain else sdof_out
        self._classify = chain_classify if chain else sdof_classify
        self._channels = _COMMON + (_CHAIN if chain else ())
        # highest linear frequency at the stiffest mesh phase (nondimensional), for the step
        kmax = float(np.max(self.fits.K_F(np.linspace(0, 1, 200, endpoint=False))))
        kmax = params.k0 + params.K_m_harmonics * (kmax - self.fits.K_F.c0)
        from dataclasses import replace
        stiff = replace(params, k0=max(kmax, params.k0))
        if chain:
            wmax = float(modal_analysis(stiff, "clamped").omega.max())
            self.omega_ref_axis = float(modal_analysis(params, "clamped").omega[1])
        else:
            wmax = math.sqrt(stiff.k0 / params.m_eq)
            self.omega_ref_axis = params.omega_n
        self._wmax_nd = wmax / params.omega_n

    # ---- interface ------------------------------------------------------------------------
    @property
    def channels(self) -> tuple[Channel, ...]:
        """Output channels (SI); the chain adds motor and shaft channels."""
        return self._channels

    @property
    def shafts(self) -> tuple[Shaft, ...]:
        """Keyphasors: pinion, gear, the mesh phase (and the motor for the chain)."""
        s = (Shaft("pinion", "theta_p", "Omega_p"), Shaft("gear", "theta_g", "Omega_g"),
             Shaft("mesh", "theta_mesh", "omega_mesh", events=False))
        if self.params.variant == "chain":
            s += (Shaft("motor", "theta_m", "Omega_m"),)
        return s

    @property
    def n_states(self) -> int:
        """Length of the state vector (3 for the SDOF, 7 for the chain; the last is the mesh phase)."""
        return self._m

    def static_state(self) -> np.ndarray:
        """Static equilibrium in drive contact at the mean stiffness, without GTE (mesh phase 0)."""
        q = self.params
        Teq = q.T_eq
        lam = 1.0 + Teq
        if q.variant == "sdof":
            return np.array([lam, 0.0, 0.0])
        nd = q.nondimensional()
        yg = q.mu_g * Teq / nd["K_t_g_bar"]
        yp = lam + yg
        ym = yp + nd["T_m_hat"] / nd["K_t_m_bar"]
        return np.array([yp, yg, ym, 0.0, 0.0, 0.0, 0.0])

    def initial_state(self) -> np.ndarray:
        """The static equilibrium (:meth:`static_state`): nondimensional, see the module docstring."""
        return self.static_state()

    def _check_speed(self, *speeds: float) -> None:
        for v in speeds:
            if not (math.isfinite(v) and v >= 0.0):
                raise ValueError(f"speed: must be >= 0 rad/s (pinion speed Omega_p) (got {v!r})")

    def _h_max(self, s_max: float) -> float:
        """Largest step (tau units) allowed by steps_per_mesh and steps_per_mode."""
        q = self.params
        h = 2.0 * math.pi / (self._wmax_nd * q.steps_per_mode)
        if s_max > 0.0:
            h = min(h, 2.0 * math.pi / (s_max * q.steps_per_mesh))
        return h

    def nd_speed(self, speed: float) -> float:
        """Nondimensional mesh frequency Omega = N_p Omega_p / omega_n for a pinion speed [rad/s]."""
        return self.params.N_p * speed / self.params.omega_n

    def frequency_ratio(self, speed: float) -> float:
        """The paper's frequency axis omega_m/omega_ref for a pinion speed [rad/s].

        omega_ref is omega_n^SDOF (Eq. 27) for the SDOF and the second natural frequency
        omega_n^No.2 of the chain (§3) for the chain.
        """
        return self.params.N_p * speed / self.omega_ref_axis

    def speed_for_ratio(self, ratio: float) -> float:
        """Pinion speed [rad/s] that puts the mesh at ``ratio`` on the paper's frequency axis."""
        return ratio * self.omega_ref_axis / self.params.N_p

    strobe_channels = ("dte", "dte_dot")
    """Channels of the stroboscopic (Poincaré) section used by generic sweeps."""

    def strobe_period(self, speed: float) -> float:
        """Mesh period 2 pi / omega_m [s] at pinion speed ``speed`` (the Poincaré period)."""
        self._check_speed(speed)
        if speed <= 0.0:
            raise ValueError("speed: must be > 0 for a mesh period")
        return 2.0 * math.pi / (self.params.N_p * speed)

    def region(self, state: np.ndarray) -> int:
        """Contact region of ``state``: 1 drive flank, 0 separated, -1 back flank."""
        return int(self._classify(np.asarray(state, dtype=float), self.p))

    def advance(self, state: np.ndarray, t0: float, n_samples: int, dt: float,
                speed0: float, speed1: float) -> Block:
        """Integrate ``n_samples`` samples of spacing ``dt`` [s] from ``t0`` (see the base class).

        The pinion speed ramps linearly from ``speed0`` to ``speed1`` [rad/s] over the block;
        the mesh phase is a state, so the phase stays continuous. The number of RK4 substeps
        per sample is the smallest that respects ``steps_per_mesh`` at the larger speed and
        ``steps_per_mode``; dead-zone edges are located inside the steps.
        """
        if n_samples < 1 or not (dt > 0.0):
            raise ValueError(f"n_samples, dt: must be >= 1 and > 0 (got {n_samples}, {dt})")
        self._check_speed(speed0, speed1)
        if state.shape != (self._m,):
            raise ValueError(f"state: must have shape ({self._m},) (got {state.shape})")
        w = self.params.omega_n
        s0, s1 = self.nd_speed(speed0), self.nd_speed(speed1)
        dtau = w * dt
        sub = max(1, math.ceil(dtau / self._h_max(max(s0, s1)) - 1e-9))
        return self._run(state, t0, n_samples, dt, s0, s1, sub)

    def _run(self, state: np.ndarray, t0: float, n: int, dt: float, s0: float, s1: float,
             sub: int, generic: bool = False) -> Block:
        # generic=True: the generic switched_block kernel (the reference of the scalar kernel)
        w = self.params.omega_n
        Y = np.empty((n, len(self._channels)))
        r = int(self._classify(state, self.p))
        block = self._block_generic if generic else self._block
        good, _, _ = block(state, r, w * t0, w * dt, n, sub, self.p, s0, s1, Y,
                                 self.params.max_dte, self._m - 1, 4)
        if good < n:
            raise DivergenceError(self.name, t0 + (good + 1) * dt,
                                  f"|state| > max_dte = {self.params.max_dte:g} b")
        return Block(t=t0 + dt * np.arange(1, n + 1), y=Y)

    def steps_per_period(self, speed: float) -> int:
        """RK4 steps per mesh period used at constant ``speed`` (stroboscopic runs, Benettin)."""
        s = self.nd_speed(speed)
        if s <= 0.0:
            raise ValueError("speed: must be > 0 for a mesh-period-aligned run")
        return max(1, math.ceil(2.0 * math.pi / s / self._h_max(s) - 1e-9))

    def stroboscopic(self, state: np.ndarray, n_periods: int, speed: float, t0: float = 0.0,
                     per_period: int = 1, steps: int | None = None) -> Block:
        """Constant-speed run sampled ``per_period`` times per mesh period (``state`` advanced).

        With ``per_period=1`` the samples are the Poincaré section at fixed mesh phase. The
        step is aligned with the mesh period: ``steps`` (default ``steps_per_period(speed)``)
        steps per period, rounded up to a multiple of ``per_period``. Keep ``steps`` the same
        across consecutive calls so that the numerical orbit does not change between them.
        """
        self._check_speed(speed)
        s = self.nd_speed(speed)
        n = self.steps_per_period(speed) if steps is None else int(steps)
        sub = max(1, math.ceil(n / per_period))
        T = 2.0 * math.pi / s / self.params.omega_n
        return self._run(state, t0, n_periods * per_period, T / per_period, s, s, sub)

    def lyapunov(self, state: np.ndarray, t0: float, duration: float, speed: float, *,
                 generic: bool = False) -> float:
        """Largest Lyapunov exponent [1/s] by Benettin's method on the tangent dynamics.

        The state (not modified) and one tangent vector are integrated with the event-aware RK4
        at constant ``speed``; the step is aligned with the mesh period and the tangent vector
        is renormalised once per mesh period. The field is continuous across the dead-zone
        edges, so the tangent vector needs no jump there (identity saltation matrix). The
        tangent vector is first aligned over ``min(0.1 duration, 50 mesh periods)`` (discarded).
        Use a ``state`` on the attractor (after the transient) and a ``duration`` of a few
        thousand mesh periods for 1e-3/period accuracy. Divide by ``f_mesh`` for the exponent
        per mesh period. ``generic=True`` runs the generic ``switched_benettin`` kernel (the
        reference of the model's own scalar kernel, compiled on first use in each process).
        """
        self._check_speed(speed)
        lyap = self._lyap_generic if generic else self._lyap
        if not (duration > 0.0):
            raise ValueError(f"duration: must be > 0 s (got {duration!r})")
        w = self.params.omega_n
        s = self.nd_speed(speed)
        m = self._m
        if s > 0.0:
            per = self.steps_per_period(speed)
            h = 2.0 * math.pi / s / per
        else:
            h = self._h_max(0.0)
            per = 32
        z = np.zeros(2 * m)
        z[:m] = state
        rng = np.random.default_rng(12345)
        z[m:2 * m - 1] = rng.standard_normal(m - 1)
        n_total = max(per, int(round(duration * w / h)))
        n_align = min(n_total // 10, 50 * per)
        r = int(self._classify(z[:m].copy(), self.p))
        tau0 = w * t0
        if n_align > 0:
            _, ok, r = lyap(z, r, tau0, h, n_align, per, m, self.p, s, 4)
            tau0 += n_align * h
        lam, ok, _ = lyap(z, r, tau0, h, n_total, per, m, self.p, s, 4)
        if not ok or not np.all(np.isfinite(z[:m])):
            raise DivergenceError(self.name, t0 + duration, "tangent integration failed")
        return float(lam * w)

    def base_frequencies(self, speed: float | None = None) -> dict[str, float]:
        """Mesh, pinion and gear rotation frequencies [Hz] at pinion speed ``speed`` [rad/s]."""
        s = self.nominal_speed if speed is None else float(speed)
        q = self.params
        f_p = s / (2.0 * math.pi)
        return {"f_mesh": q.N_p * f_p, "f_pinion": f_p, "f_gear": f_p * q.N_p / q.N_g}

    def natural_frequencies(self) -> dict[str, float]:
        """Linear natural frequencies [Hz] of the integrated model (mean stiffness, no backlash)."""
        if self.params.variant == "sdof":
            return {"f_n": self.params.omega_n / (2.0 * math.pi)}
        om = modal_analysis(self.params, "clamped").omega
        return {f"f_{i + 1}": float(w / (2.0 * math.pi)) for i, w in enumerate(om)}

    # ---- numpy reference ------------------------------------------------------------------
    def rhs_numpy(self, t: float, y: np.ndarray, speed: float) -> np.ndarray:
        """Pure-numpy right-hand side dy/dt [1/s] of the model state at pinion speed ``speed``.

        Independent of the compiled code (vectorised Fourier series from the fits); the contact
        region is classified from the state itself, so it can be handed to ``solve_ivp``.
        """
        q = self.params
        w = q.omega_n
        s = self.nd_speed(speed)
        y = np.asarray(y, dtype=float)
        psi = y[-1]
        ph = psi / (2.0 * np.pi)
        f = self.fits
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
        xi = self.p[P_XI]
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

    # ---- sweeps ---------------------------------------------------------------------------
    def sweep(self, ratios: np.ndarray, n_transient: int = 2000, n_record: int = 200,
              state: np.ndarray | None = None, per_period: int = 64) -> SweepResult:
        """Quasi-static frequency sweep with continuation, as in the paper's §3.2.

        For each frequency ratio (in the given order: increasing = the paper's "forward",
        decreasing = "backward") the pinion speed is held constant, ``n_transient`` mesh periods
        are integrated and dropped (the paper drops 10000), then ``n_record`` periods are
        sampled ``per_period`` times per period for min/max/RMS of the mesh deflection, the
        contact fractions and the stroboscopic (Poincaré) points. The final state of each
        frequency starts the next one. ``per_period`` sets how finely min/max are resolved
        (relative error ~ (pi/per_period)^2 of the oscillation amplitude).
        """
        ratios = np.asarray(ratios, dtype=float)
        y = self.static_state() if state is None else np.array(state, dtype=float)
        b = self.params.b
        i_dte, i_x, i_c, i_v = (self.channel_index(n) for n in ("dte", "x_mesh", "contact", "dte_dot"))
        w = self.params.omega_n
        pts = []
        for rr in ratios:
            sp = self.speed_for_ratio(float(rr))
            y[-1] = math.fmod(y[-1], 2.0 * math.pi)  # keep the strobe phase exact (no round-off drift)
            n = math.ceil(self.steps_per_period(sp) / per_period) * per_period
            if n_transient > 0:
                self.stroboscopic(y, n_transient, sp, steps=n)
            blk = self.stroboscopic(y, n_record, sp, per_period=per_period, steps=n)
            x = blk.y[:, i_x] / b
            c = blk.y[:, i_c]
            d = blk.y[:, i_dte] / b
            v = blk.y[:, i_v] / (b * w)
            P = np.column_stack([blk.y[per_period - 1::per_period, i_dte] / b,
                                 blk.y[per_period - 1::per_period, i_v] / (b * w)])
            pts.append(SweepPoint(ratio=float(rr), x_min=float(x.min()), x_max=float(x.max()),
                                  x_rms=float(np.sqrt(np.mean((blk.y[:, i_dte] / b) ** 2))),
                                  separated=float(np.mean(c == 0)), backside=float(np.mean(c == -1)),
                                  poincare=P,
                                  period=poincare_period(P, max(np.ptp(d), np.ptp(v)))))
        return SweepResult(ratio=ratios, points=pts, state=y)


def params_table() -> list[tuple[str, str, object, str, str]]:
    """(name, symbol, default, unit, source) of every parameter, for the model doc."""
    out = []
    for f in fields(SpiralBevelParams):
        m = f.metadata
        out.append((f.name, m.get("symbol", ""), f.default, m.get("unit", ""), m.get("source", "")))
    return out

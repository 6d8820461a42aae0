"""Parameters of the spiral bevel gear model (paper 003): Table 9, derived constants, packing.

:class:`SpiralBevelParams` is the paper's parameter table (Appendix B, Table 9; Table 11 for the
mesh tables) with the derived constants of Eqs. (7), (27) as properties. :meth:`packed` builds
the float64 vector that the compiled kernels read: the nondimensional coefficients of §2.1
(Eqs. 11-24), the Fourier coefficients of the Table 11 fits (Eqs. 6, 10) and the mesh-phase
tables interpolated by :mod:`rotor_twin.models.spiral_bevel.equations`; the ``P_*`` / ``T_*``
constants index it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Literal

import numpy as np

from rotor_twin.models.spiral_bevel.mesh_stiffness import MeshFits, fit_table11, shifted
from rotor_twin.parameters import param

__all__ = ["NH", "NT", "P_LEN", "P_TAB", "P_TOTAL", "SpiralBevelParams", "params_table",
           "shaft_stiffness_eq3"]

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
                      doc="mean drive-flank mesh stiffness; the harmonics come from the Table 11 "
                          "fit")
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
            "K_t_g_bar": self.K_t_g / (self.I_g * w**2),
            "C_t_g_bar": self.C_t_g / (2 * self.I_g * w),
            "K_t_p_bar": self.K_t_p / (self.I_p * w**2),
            "C_t_p_bar": self.C_t_p / (2 * self.I_p * w),
            "K_t_m_bar": self.K_t_p / (self.I_m * w**2),
            "C_t_m_bar": self.C_t_p / (2 * self.I_m * w),
            "T_m_bar": self.T_m / (self.I_m * w**2),
            "T_m_hat": self.a * self.r_p * self.T_m / (self.b * self.I_m * w**2),
            "T_eq": self.T_eq, "xi_mesh": self.xi_mesh, "mu_p": self.mu_p, "mu_g": self.mu_g,
        }

    def packed(self, fits: MeshFits | None = None) -> np.ndarray:
        """Packed parameter vector of the compiled kernels (nondimensional, Eqs. 11-24).

        ``fits``: the Table 11 Fourier fits (default ``fit_table11(self.S)``). Layout: the
        ``P_*`` scalars, the four series (``P_KF``, ``P_KR``, ``P_EF``, ``P_ER``: mean, ``NH``
        cosine and ``NH`` sine coefficients) and, from ``P_TAB`` on, ten tables of ``NT``
        nodes per mesh period (``T_*`` rows: the series and their phase derivatives).
        """
        p = self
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


def shaft_stiffness_eq3(T: float, G: float, tau_max: float) -> float:
    """Torsional shaft stiffness of Eq. (3), K_t = T G / (10 tau_max) [N m/rad].

    Eq. (3) combines K_t = G J / l with tau_max = T d / (2 J); the factor 10 corresponds to a
    shaft of length l = 5 d designed to the stress tau_max under the torque T.
    """
    return T * G / (10.0 * tau_max)



def params_table() -> list[tuple[str, str, object, str, str]]:
    """(name, symbol, default, unit, source) of every parameter, for the model doc."""
    out = []
    for f in fields(SpiralBevelParams):
        m = f.metadata
        out.append((f.name, m.get("symbol", ""), f.default, m.get("unit", ""), m.get("source", "")))
    return out

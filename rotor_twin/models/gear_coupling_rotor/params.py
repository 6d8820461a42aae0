"""Parameters of the gear-coupling rotor (Brommundt 2004, Appendix 1) and the packed vector.

E. Brommundt, "High-Order Sub-Harmonic Synchronisation in a Rotor System with a Gear Coupling",
Technische Mechanik 24 (2004) 242-253.

:class:`GearCouplingParams` is the parameter table of Appendix 1 (each field with its unit,
symbol and source), the reconstruction choices of eq. (A.1) and the integrator settings; the
derived constants of eqs. (A.1), (4) and (8) are properties. :meth:`GearCouplingParams.packed`
builds the float64 vector ``p`` that the compiled functions of :mod:`.equations` and
:mod:`.kernel` read, at the indices ``I_*`` defined here (the one definition of its layout).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

from rotor_twin.parameters import param

__all__ = ["I_AF", "I_AX", "I_AY", "I_CS", "I_DX", "I_DY", "I_EU", "I_F0", "I_G", "I_HM",
           "I_KX", "I_KY", "I_M", "I_MU", "I_VS", "I_W", "N_P", "GearCouplingParams"]

# indices of the packed parameter vector p (GearCouplingParams.packed)
(I_M, I_MU, I_EU, I_DX, I_DY, I_G, I_KX, I_KY, I_AX, I_AY, I_W, I_F0, I_VS, I_AF, I_HM,
 I_CS) = range(16)
N_P = 16
"""Length of the packed parameter vector."""


@dataclass(frozen=True)
class GearCouplingParams:
    """Nominal parameters of Appendix 1 (Brommundt 2004) plus the reconstruction choices."""

    l1: float = param(0.4, unit="m", symbol="l1", source="App. 1", lo=0.0, lo_open=True,
                      doc="bearing A to turbine disk")
    l2: float = param(0.8, unit="m", symbol="l2", source="App. 1", lo=0.0, lo_open=True,
                      doc="bearing A to flexible bearing B")
    l3: float = param(1.1, unit="m", symbol="l3", source="App. 1", lo=0.0, lo_open=True,
                      doc="bearing A to gear coupling (reconstructed reading of Fig. 2 / A.1)")
    l4: float = param(0.9, unit="m", symbol="l4", source="App. 1", lo=0.0, lo_open=True,
                      doc="gear coupling to rigid bearing C (shaft 2)")
    e_U: float = param(16e-6, unit="m", symbol="e_U", source="App. 1 (e_u)", lo=0.0, hi=1e-2,
                       doc="disk eccentricity; nominal e_UN = 16 µm, Sect. 4 uses 2 e_UN")
    m_dk: float = param(100.0, unit="kg", symbol="m_dk", source="App. 1", lo=0.0, lo_open=True,
                        doc="turbine disk mass")
    J_d: float = param(1.60, unit="kg m^2", symbol="J_d", source="App. 1", lo=0.0,
                       doc="disk diametral moment of inertia")
    J_p: float = param(3.13, unit="kg m^2", symbol="J_p", source="App. 1", lo=0.0,
                       doc="disk polar moment of inertia (gyroscopic term)")
    m_gc: float = param(12.0, unit="kg", symbol="m_gc", source="App. 1", lo=0.0,
                        doc="gear coupling mass")
    g: float = param(9.81, unit="m/s^2", symbol="g", source="App. 1", lo=0.0)
    k_x: float = param(20.25e6, unit="N/m", symbol="k_x", source="App. 1", lo=0.0, lo_open=True,
                       doc="suspension stiffness of bearing B, horizontal")
    k_y: float = param(30.25e6, unit="N/m", symbol="k_y", source="App. 1", lo=0.0, lo_open=True,
                       doc="suspension stiffness of bearing B, vertical")
    d_x: float = param(2.81e3, unit="N s/m", symbol="d_x", source="App. 1", lo=0.0,
                       doc="suspension damping of bearing B, horizontal")
    d_y: float = param(4.58e3, unit="N s/m", symbol="d_y", source="App. 1", lo=0.0,
                       doc="suspension damping of bearing B, vertical")
    M_T: float = param(3920.0, unit="N m", symbol="M_T", source="App. 1", lo=0.0,
                       doc="transmitted torque")
    mu0: float = param(0.10, unit="1", symbol="mu_0", source="App. 1", lo=0.0, hi=2.0,
                       doc="tooth friction coefficient")
    d_gc: float = param(0.18, unit="m", symbol="d_gc", source="App. 1", lo=0.0, lo_open=True,
                        doc="coupling (pitch) diameter")
    v_rel: float = param(1e-5, unit="m/s", symbol="v*_rel", source="App. 1 (0.01 mm/s)",
                         lo=0.0, lo_open=True, doc="tooth sliding velocity of the tanh smoothing")
    alpha0: float = param(math.radians(20.0), unit="rad", symbol="alpha_0", source="App. 1 (20°)",
                          lo=0.0, hi=math.pi / 2, hi_open=True, doc="tooth pressure angle")
    n_N: float = param(19500.0, unit="rpm", symbol="n", source="App. 1", lo=0.0, lo_open=True,
                       doc="nominal speed; Omega_N = 2 pi n_N / 60 = 2042 rad/s (reference only)")
    Omega: float = param(0.5 * 19500.0 * 2.0 * math.pi / 60.0, unit="rad/s", symbol="Omega",
                         source="Sect. 3.2 (0.5 Omega_N)", lo=0.0, hi=2.0e4,
                         doc="rotation speed (the speed parameter); "
                         "default 0.5 Omega_N = 1021 rad/s")
    m_a: float = param(1.0, unit="1", symbol="m_a", source="eq. (8)", lo=-20.0, hi=20.0,
                       doc="misalignment load m_a W = W - a_y k_y (1: weight only, a_y = 0)")
    a_x: float = param(0.0, unit="m", symbol="a_x", source="eq. (1), App. 1", lo=-1e-2, hi=1e-2,
                       doc="horizontal offset of the suspension points (paper: 0)")
    M_F_lever: Literal["1+l3/l4", "1"] = param(
        "1+l3/l4", symbol="", source="eq. (A.1) reconstruction",
        doc="lever factor in M_F = 2/(pi cos a0) M_T mu0 * lever; '1' drops the shaft-2 tilt")
    v_star_lever: Literal["l4/(l3+l4)", "(l3+l4)/l4"] = param(
        "l4/(l3+l4)", source="eq. (A.1) reconstruction",
        doc="v* = 2 v_rel l2/d_gc * lever (kinematic reading; the other reading is 4.9x larger)")
    delta0: float = param(5e-6, unit="m", symbol="", source="Sect. 3.2 ('small perturbation')",
                          lo=0.0, hi=1e-3, doc="not in the paper: x-offset of the initial state "
                          "from the stationary solution (10), chosen so the cycle develops "
                          "in ~40 revolutions")
    h_max: float = param(2.5e-5, unit="s", lo=1e-8, hi=1e-3, doc="not in the paper: RK4 "
                         "accuracy step while the coupling slides (the stiff step 2/lambda_stiff "
                         "is used near sticking, see equations.step_cap)")
    h_cap: float = param(2.0, unit="1", lo=1e-3, hi=2.7, doc="not in the paper: RK4 step "
                         "cap h <= h_cap/lambda_loc where the friction is stiff (RK4 stable "
                         "below 2.78); halve it with h_max to check convergence")
    x_max: float = param(5e-3, unit="m", lo=0.0, lo_open=True, doc="not in the paper: |x|,|y| "
                         "beyond this raise DivergenceError (200 e_R; the coupling would fail)")

    def validate(self) -> None:
        """Cross-field checks (raise ``ValueError('key: message')``)."""
        if self.l3 <= self.l2:
            raise ValueError(f"l3: must be > l2 = {self.l2:g} (coupling beyond bearing B) "
                             f"(got {self.l3:g}) [m]")

    # ---------------------------------------------------------------- derived, eq. (A.1), (4), (8)
    @property
    def m(self) -> float:
        """Mass reduced to bearing B, m = m_dk (l1/l2)² + m_gc (l3/l2)² + J_d/l2² (A.1)."""
        return (self.m_dk * (self.l1 / self.l2) ** 2 + self.m_gc * (self.l3 / self.l2) ** 2
                + self.J_d / self.l2 ** 2)

    @property
    def m_u(self) -> float:
        """Unbalance mass reduced to B, m_u = m_dk l1/l2 (A.1)."""
        return self.m_dk * self.l1 / self.l2

    @property
    def W(self) -> float:
        """Weight reduced to B, W = g (l1 m_dk + l3 m_gc)/l2 (A.1)."""
        return self.g * (self.l1 * self.m_dk + self.l3 * self.m_gc) / self.l2

    @property
    def G(self) -> float:
        """Gyroscopic coefficient J_p/l2² of eq. (1)."""
        return self.J_p / self.l2 ** 2

    @property
    def M_F(self) -> float:
        """Friction moment M_F = 2/(π cos α0) M_T μ0 (1 + l3/l4) (A.1, reconstructed)."""
        lever = 1.0 + self.l3 / self.l4 if self.M_F_lever == "1+l3/l4" else 1.0
        return 2.0 / (math.pi * math.cos(self.alpha0)) * self.M_T * self.mu0 * lever

    @property
    def v_star(self) -> float:
        """Smoothing velocity at B, v* = 2 v_rel l2 l4 / (d_gc (l3 + l4)) (A.1, reconstructed)."""
        lever = (self.l4 / (self.l3 + self.l4) if self.v_star_lever == "l4/(l3+l4)"
                 else (self.l3 + self.l4) / self.l4)
        return 2.0 * self.v_rel * self.l2 / self.d_gc * lever

    @property
    def a_y(self) -> float:
        """Vertical suspension offset from eq. (8): a_y = (1 - m_a) W / k_y."""
        return (1.0 - self.m_a) * self.W / self.k_y

    @property
    def Omega_N(self) -> float:
        """Nominal speed Ω_N = 2π n/60 [rad/s] (App. 1: 2042 rad/s = 2.8789 ω_R)."""
        return 2.0 * math.pi * self.n_N / 60.0

    @property
    def e_UN(self) -> float:
        """Nominal eccentricity of App. 1 (16 µm), the unit of 'e_U = 2 e_UN' in Sect. 4."""
        return 16e-6

    @property
    def k_R(self) -> float:
        """Reference stiffness (k_x + k_y)/2, eq. (4)."""
        return 0.5 * (self.k_x + self.k_y)

    @property
    def omega_R(self) -> float:
        """Reference angular frequency sqrt(k_R/m), eq. (4) (709.3 rad/s)."""
        return math.sqrt(self.k_R / self.m)

    @property
    def T_R(self) -> float:
        """Reference period 2π/ω_R, eq. (4) (8.86 ms)."""
        return 2.0 * math.pi / self.omega_R

    @property
    def e_R(self) -> float:
        """Reference displacement W/k_R, eq. (4) (25.8 µm)."""
        return self.W / self.k_R

    @property
    def v_R(self) -> float:
        """Reference velocity e_R ω_R, eq. (4) (18.32 mm/s)."""
        return self.e_R * self.omega_R

    @property
    def lambda_stiff(self) -> float:
        """Stiffest decay rate [1/s] of the sticking friction, (M_F/l2)/(m v*) + max(d)/m."""
        return self.M_F / self.l2 / (self.m * self.v_star) + max(self.d_x, self.d_y) / self.m

    @property
    def h_stiff(self) -> float:
        """RK4 step [s] that is stable while the coupling sticks: h_cap/λ_stiff (≈ 5.4 µs)."""
        return self.h_cap / self.lambda_stiff

    def packed(self) -> np.ndarray:
        """The parameter vector p of the compiled right-hand side."""
        p = np.empty(N_P)
        p[I_M], p[I_MU], p[I_EU] = self.m, self.m_u, self.e_U
        p[I_DX], p[I_DY], p[I_G] = self.d_x, self.d_y, self.G
        p[I_KX], p[I_KY], p[I_AX], p[I_AY] = self.k_x, self.k_y, self.a_x, self.a_y
        p[I_W], p[I_F0], p[I_VS] = self.W, self.M_F / self.l2, self.v_star
        p[I_AF] = (self.l3 + self.l4) / (self.l2 * self.l4)  # misalignment angle per metre at B
        p[I_HM] = self.h_max
        p[I_CS] = self.h_cap
        return p

"""Parameters of the dual-rotor-bearing-casing model (Chen, Hou et al. 2024).

The paper prints only λ = ω₂/ω₁ = 1.2, the clearances δ₀ swept (0–8 µm), the topology and the
speeds of its resonances (Sects. 2 and 4); every structural number is deferred to its Ref. [1]
(MSSP 185, 2023, 109805), which we do not have. All other values are *chosen* (say so in
``doc``) and calibrated so that the linear critical speeds sit at the paper's resonances, see
docs/models/dual_rotor.md.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from rotor_twin.parameters import param

_CH = "not in the paper: chosen"
_CAL = "not in the paper: chosen and calibrated (docs/models/dual_rotor.md)"


@dataclass(frozen=True)
class DualRotorParams:
    """Parameters of :class:`DualRotor` (paper symbols where the paper has them)."""

    # ------------------------------------------------------------------ operating point
    omega1: float = param(160.0, unit="rad/s", symbol="ω₁", source="Sect. 4 (A1: 160 rad/s)",
                          lo=0.0, hi=2000.0, doc="LP rotor speed (the driven speed)")
    lam: float = param(1.2, symbol="λ", source="Sect. 2, Sect. 4", lo=0.0, lo_open=True, hi=5.0,
                       doc="speed ratio ω₂/ω₁ (co-rotating)")
    # ------------------------------------------------------------------ inter-shaft bearing
    delta0: float = param(4e-6, unit="m", symbol="δ₀", source="Sect. 4.5 (swept 0-8 µm)",
                          lo=0.0, hi=1e-4,
                          doc="radial clearance; nominal value not stated, chosen mid-sweep")
    Nb: int = param(13, symbol="N_b", source=_CH, lo=3, hi=64,
                    doc=f"number of balls ({_CH}; odd, as the half-order lines suggest)")
    Cb: float = param(1.0e10, unit="N/m^1.5", symbol="C_b", source=_CH, lo=0.0, lo_open=True,
                      doc=f"Hertz contact constant per ball ({_CH}, typical ball bearing)")
    n_exp: float = param(1.5, symbol="n", source="Sects. 1, 4.4 (fractional exponent)",
                         lo=1.0, hi=2.0, doc="Hertz exponent (3/2 for point contact)")
    cage: Literal["paper", "kinematic"] = param(
        "paper", source="Sect. 4.4",
        doc="cage speed: 'paper' (ω₁+ω₂)/2 as named in Sect. 4.4, or 'kinematic' (ω₁r+ω₂R)/(r+R)")
    r_in: float = param(0.045, unit="m", symbol="r", source=_CH, lo=0.0, lo_open=True,
                        doc=f"inner race contact radius (LP side) ({_CH})")
    R_out: float = param(0.060, unit="m", symbol="R", source=_CH, lo=0.0, lo_open=True,
                         doc=f"outer race contact radius (HP side) ({_CH})")
    W_ref: float = param(500.0, unit="N", symbol="W_ref", source=_CH, lo=0.0, lo_open=True,
                         doc="radial load at which the Hertz contact is linearised for the "
                             "Campbell diagram and the reduction basis (not in the paper: chosen "
                             "at the level of the dynamic bearing load)")
    # ------------------------------------------------------------------ excitation
    U_LP: float = param(3e-3, unit="kg m", symbol="m_L e_L", source=_CH, lo=0.0,
                        doc=f"LP unbalance at the LPT disk, node 19 ({_CH})")
    phi_LP: float = param(0.0, unit="rad", symbol="φ_L", source=_CH, doc="LP unbalance phase")
    U_HP: float = param(2e-3, unit="kg m", symbol="m_H e_H", source=_CH, lo=0.0,
                        doc=f"HP unbalance at the first HPT disk, node 33 ({_CH})")
    phi_HP: float = param(0.0, unit="rad", symbol="φ_H", source=_CH, doc="HP unbalance phase")
    g: float = param(0.0, unit="m/s^2", symbol="g", source=_CH, lo=0.0, hi=100.0,
                     doc="gravity in -y (the paper is silent; default off: a 9.81 preload "
                         "seats the HP rotor on the bearing and nearly linearises it)")
    # ------------------------------------------------------------------ structure: shafts
    E: float = param(2.07e11, unit="Pa", symbol="E", source=_CH, lo=1e9,
                     doc="Young's modulus of the shafts (steel)")
    rho: float = param(7850.0, unit="kg/m^3", symbol="ρ", source=_CH, lo=100.0,
                       doc="density of the shafts")
    nu: float = param(0.3, symbol="ν", source=_CH, lo=0.0, hi=0.5, doc="Poisson ratio")
    D_LP: float = param(0.070, unit="m", source=_CH, lo=0.0, lo_open=True, doc="LP shaft outer diameter")
    d_LP: float = param(0.050, unit="m", source=_CH, lo=0.0, doc="LP shaft inner diameter")
    D_HP: float = param(0.130, unit="m", source=_CH, lo=0.0, lo_open=True, doc="HP shaft outer diameter")
    d_HP: float = param(0.110, unit="m", source=_CH, lo=0.0, doc="HP shaft inner diameter")
    E_casing: float = param(2.0e11, unit="Pa", source=_CH, lo=1e9, doc="casing Young's modulus")
    rho_casing: float = param(8000.0, unit="kg/m^3", source=_CH, lo=100.0, doc="casing density")
    D_ic: float = param(0.45, unit="m", source=_CH, lo=0.0, lo_open=True, doc="inner casing diameter")
    t_ic: float = param(0.004, unit="m", source=_CH, lo=0.0, lo_open=True, doc="inner casing wall")
    D_oc: float = param(0.70, unit="m", source=_CH, lo=0.0, lo_open=True, doc="outer casing diameter")
    t_oc: float = param(0.005, unit="m", source=_CH, lo=0.0, lo_open=True, doc="outer casing wall")
    timoshenko: bool = param(False, source=_CH, doc="Timoshenko (shear) beam elements instead of "
                                                    "Euler-Bernoulli")
    # ------------------------------------------------------------------ structure: disks
    m_fan: float = param(30.0, unit="kg", source=_CH, lo=0.0, doc="fan disk mass (node 2)")
    r_fan: float = param(0.35, unit="m", source=_CH, lo=0.0, doc="fan disk radius")
    m_lpc: float = param(12.0, unit="kg", source=_CH, lo=0.0, doc="booster disk mass (node 4)")
    r_lpc: float = param(0.25, unit="m", source=_CH, lo=0.0, doc="booster disk radius")
    m_lpt: float = param(25.0, unit="kg", source=_CH, lo=0.0, doc="LPT disk mass (node 19)")
    r_lpt: float = param(0.30, unit="m", source=_CH, lo=0.0, doc="LPT disk radius")
    m_hpc: float = param(5.0, unit="kg", source=_CH, lo=0.0, doc="each of 6 HPC disks (nodes 22-27)")
    r_hpc: float = param(0.18, unit="m", source=_CH, lo=0.0, doc="HPC disk radius")
    m_hpt: float = param(12.0, unit="kg", source=_CH, lo=0.0, doc="each of 2 HPT disks (nodes 33, 34)")
    r_hpt: float = param(0.22, unit="m", source=_CH, lo=0.0, doc="HPT disk radius")
    # ------------------------------------------------------------------ supports k_i, c_i
    k1: float = param(2.0e7, unit="N/m", symbol="k₁", source=_CH, lo=0.0, doc="S1 LP fan bearing")
    k2: float = param(1.0e7, unit="N/m", symbol="k₂", source=_CH, lo=0.0, doc="S2 LP #2 bearing")
    k3: float = param(1.0e7, unit="N/m", symbol="k₃", source=_CH, lo=0.0, doc="S3 HP front bearing")
    k4: float = param(5.0e6, unit="N/m", symbol="k₄", source=_CH, lo=0.0, doc="S4 LPT bearing")
    k5: float = param(5.0e7, unit="N/m", symbol="k₅", source=_CH, lo=0.0, doc="S5 inner-outer casing front")
    k6: float = param(5.0e7, unit="N/m", symbol="k₆", source=_CH, lo=0.0, doc="S6 inner-outer casing rear")
    k7: float = param(7.4e6, unit="N/m", symbol="k₇", source=_CAL, lo=0.0, doc="S7 front mount")
    k8: float = param(7.4e6, unit="N/m", symbol="k₈", source=_CAL, lo=0.0, doc="S8 mid mount")
    k9: float = param(7.4e6, unit="N/m", symbol="k₉", source=_CAL, lo=0.0, doc="S9 rear mount")
    c1: float = param(2000.0, unit="N s/m", symbol="c₁", source=_CH, lo=0.0, doc="S1 damping")
    c2: float = param(2000.0, unit="N s/m", symbol="c₂", source=_CH, lo=0.0, doc="S2 damping")
    c3: float = param(2000.0, unit="N s/m", symbol="c₃", source=_CH, lo=0.0, doc="S3 damping")
    c4: float = param(2000.0, unit="N s/m", symbol="c₄", source=_CH, lo=0.0, doc="S4 damping")
    c5: float = param(1000.0, unit="N s/m", symbol="c₅", source=_CH, lo=0.0, doc="S5 damping")
    c6: float = param(1000.0, unit="N s/m", symbol="c₆", source=_CH, lo=0.0, doc="S6 damping")
    c7: float = param(2000.0, unit="N s/m", symbol="c₇", source=_CH, lo=0.0, doc="S7 damping")
    c8: float = param(2000.0, unit="N s/m", symbol="c₈", source=_CH, lo=0.0, doc="S8 damping")
    c9: float = param(2000.0, unit="N s/m", symbol="c₉", source=_CH, lo=0.0, doc="S9 damping")
    beta_s: float = param(2e-5, unit="s", symbol="β", source=_CH, lo=0.0, hi=1e-2,
                          doc="stiffness-proportional structural damping of shafts and casings")
    # ------------------------------------------------------------------ reduction, integration
    n_modes: int = param(16, source=_CH, lo=2, hi=280,
                         doc="retained normal modes of the reduced model (plus static "
                             "correction vectors)")
    h_max: float = param(0.0, unit="s", lo=0.0, hi=1e-2,
                         doc="max RK4 step (0: automatic from the highest reduced frequency)")
    x_max: float = param(0.01, unit="m", lo=0.0, lo_open=True,
                         doc="divergence bound on the inter-shaft relative displacement")

    def validate(self) -> None:
        """Cross-field checks (bore smaller than diameter, casing wall thinner than radius)."""
        if not self.d_LP < self.D_LP:
            raise ValueError(f"d_LP: must be < D_LP = {self.D_LP:g} (got {self.d_LP:g}) [m]")
        if not self.d_HP < self.D_HP:
            raise ValueError(f"d_HP: must be < D_HP = {self.D_HP:g} (got {self.d_HP:g}) [m]")
        if not self.D_LP <= self.d_HP:
            raise ValueError(f"D_LP: the LP shaft must fit in the HP bore d_HP = {self.d_HP:g} "
                             f"(got {self.D_LP:g}) [m]")
        if not 2 * self.t_ic < self.D_ic:
            raise ValueError(f"t_ic: must be < D_ic/2 = {self.D_ic / 2:g} (got {self.t_ic:g}) [m]")
        if not 2 * self.t_oc < self.D_oc:
            raise ValueError(f"t_oc: must be < D_oc/2 = {self.D_oc / 2:g} (got {self.t_oc:g}) [m]")
        if self.cage == "kinematic" and not self.r_in < self.R_out:
            raise ValueError(f"r_in: must be < R_out = {self.R_out:g} (got {self.r_in:g}) [m]")

    @property
    def omega2(self) -> float:
        """HP rotor speed ω₂ = λ ω₁ [rad/s]."""
        return self.lam * self.omega1

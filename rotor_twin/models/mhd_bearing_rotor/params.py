"""Parameters of the rotor in a magneto-hydrodynamic bearing (paper 001) and their packed vector.

The deck is nondimensional (time t = ω* t*, lengths / c*, forces / (m* ω*² c*)); the SI scaling
fields (ω*, m*, c*, R, L) are the twin's choice, each field says where its value comes from. The
twin integrates in seconds with the physical constants fixed at their values at the nominal
speed ``omega``: C* = C m ω c, λ* = λ m ω², γ* = γ m ω, Q0* = Q0 m ω² c, Q* = Q m ω² c,
Ω* = Ω ω. :meth:`MHDBearingRotorParams.packed` builds the float64 vector the compiled kernels
read; the ``P_*`` constants are its indices.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

from rotor_twin.models.mhd_bearing_rotor.oil_film import (
    SQUEEZE_CODES,
    FilmEquilibrium,
    static_equilibrium,
)
from rotor_twin.parameters import param

__all__ = ["CODE_QUAD", "CODE_RIGID", "CODE_SOFT", "G_ACC", "N_PACK", "MHDBearingRotorParams"]

G_ACC = 9.80665
"""Standard gravity [m/s²] (for the default clearance from the rotor weight)."""

# ------------------------------------------------------------------ packed parameter layout
P_CODE, P_CS, P_KM, P_DM, P_G0, P_QF, P_OMF, P_X0, P_Y0 = 0, 1, 2, 3, 4, 5, 6, 7, 8
P_DELTA, P_KZ, P_GBW, P_BBW, P_NBW, P_SQ, P_TS, P_RHOMAX = 9, 10, 11, 12, 13, 14, 15, 16
P_C, P_MC, P_OMN, P_ALPHA, P_BETA, P_MU1, P_MU2, P_AQ, P_BQ = 17, 18, 19, 20, 21, 22, 23, 24, 31
"""Indices: formulation code, film C ω*, λ ω*², γ ω*, Q0 ω*², Q ω*², Ω*, set point (x0, y0),
Bouc-Wen δ, k_z, γ_BW, β_BW, n_BW, squeeze law code, tangential squeeze flag, ρ_max, c*, m* c*,
ω*, Eq. (1) α, β, μ1, μ2, then α1..α7 at P_AQ and β1..β7 at P_BQ."""
N_PACK = 38
CODE_SOFT, CODE_RIGID, CODE_QUAD = 0, 1, 2
"""Formulation codes: soft material (PD control), rigid material (Bouc-Wen), quadratic Eq. (1)."""


@dataclass(frozen=True)
class MHDBearingRotorParams:
    """Parameters of the MHD-bearing rotor; dimensionless ones are the deck's, at ``omega``."""

    # --- formulation
    formulation: Literal["full", "quadratic"] = param(
        "full", doc="'full': oil film + magnetic law (dimensionless EOM, Eq. (8) for rigid); "
        "'quadratic': the Taylor-expanded soft model Eq. (1) of the multiple-scales analysis")
    material: Literal["soft", "rigid"] = param(
        "rigid", doc="'soft': constant permeability, PD control; 'rigid': Bouc-Wen hysteresis "
        "Eq. (8) (the deck's printed parameter set is for this case)")
    # --- SI scaling (the deck is nondimensional)
    omega: float = param(100.0 * math.pi, unit="rad/s", symbol="ω*", lo=0.0, lo_open=True,
                         source="SI scaling",
                         doc="nominal rotor speed (time scale t = ω* t*); not in the paper: "
                         "chosen 3000 rpm")
    m: float = param(12000.0, unit="kg", symbol="m*", lo=0.0, lo_open=True, source="SI scaling",
                     doc="rotor mass per bearing; not in the paper: chosen so that C = 1 is a "
                     "500 mm, L/D = 0.5 bearing with 0.02 Pa s oil")
    c: float | None = param(None, unit="m", symbol="c*", lo=0.0, lo_open=True, source="SI scaling",
                            doc="radial bearing clearance; None (default): c = g/(ω*² Q0) so "
                            "that the static load Q0* is the rotor weight m g (the deck)")
    R: float = param(0.25, unit="m", symbol="R", lo=0.0, lo_open=True, source="SI scaling",
                     doc="journal radius; not in the paper; only used to report ψ and the "
                     "implied oil viscosity")
    L: float = param(0.25, unit="m", symbol="L", lo=0.0, lo_open=True, source="SI scaling",
                     doc="total bearing length; not in the paper; only used for the implied "
                     "oil viscosity μ0 = C* ψ²/(6 R L)")
    # --- oil film
    C: float = param(1.0, symbol="C", lo=0.0, lo_open=True, source="deck, γ-Q figure (C=1)",
                     doc="oil-film constant C = C*/(m* ω* c*), C* = 6 μ0 R L/ψ²")
    squeeze_law: Literal["pi_film", "full_film"] = param(
        "pi_film", doc="radial squeeze coefficient S(ρ): consistent π-film π/2 − 8/(πq) "
        "(reconstruction; unreadable in the deck) or the 2π-film value π")
    tangential_squeeze: bool = param(
        False, doc="include the π-film tangential squeeze term 4Cρρ̇/(qp); off as printed "
        "(the deck writes P_τ(ρ, φ̇) without ρ̇)")
    # --- load and foundation excitation
    Q0: float = param(0.2, symbol="Q0", lo=0.0, lo_open=True, source="not in the paper",
                      doc="static vertical load Q0*/(m* ω*² c*); not in the paper: chosen 0.2 "
                      "(ρ0 = 0.127, an oil-whirl-unstable light load)")
    Q: float = param(0.4, symbol="Q", lo=0.0, source="not in the paper (swept axis)",
                     doc="foundation excitation amplitude Q*/(m* ω*² c*); the deck sweeps it")
    Omega: float = param(0.87, symbol="Ω", lo=0.0, lo_open=True,
                         source="deck, rigid-material figures (Ω = 0.87)",
                         doc="foundation excitation frequency Ω*/ω*")
    # --- magnetic control
    lam: float = param(500.0, symbol="λ", lo=0.0, source="deck, C-Q and γ-Q figures (λ = 500)",
                       doc="displacement gain λ*/(m* ω*²)")
    gamma: float = param(0.05, symbol="γ", lo=0.0, source="deck: swept 0 ... 0.15",
                         doc="velocity gain γ*/(m* ω*); not fixed in the paper: chosen 0.05")
    # --- Bouc-Wen (rigid material), Eq. (8)
    delta: float = param(0.0005, symbol="δ", lo=0.0, hi=1.0, source="deck, γ-Q figure",
                         doc="hysteretic dissipation mix: 1 = no hysteresis, 0 = maximal")
    k_z: float = param(5.5e-5, symbol="k_z", lo=0.0, lo_open=True, source="deck, all rigid figures",
                       doc="Bouc-Wen initial slope")
    gamma_BW: float = param(15.0, symbol="γ (Bouc-Wen)", source="deck, all rigid figures",
                            doc="Bouc-Wen loop-shape parameter (the deck reuses the letter γ)")
    beta_BW: float = param(0.25, symbol="β (Bouc-Wen)", lo=0.0, source="deck, all rigid figures",
                           doc="Bouc-Wen loop-shape parameter")
    n_BW: float = param(1.0, symbol="n", lo=1.0, hi=10.0, source="deck, all rigid figures",
                        doc="Bouc-Wen exponent (n >= 1 keeps the tangent dynamics bounded)")
    # --- quadratic soft model, Eq. (1)
    omega1: float = param(10.0, symbol="ω1", lo=0.0, lo_open=True,
                          source="inferred: 2:1 internal resonance σ2 = 0",
                          doc="Eq. (1) lower natural frequency (backward whirl), units of ω*")
    omega2: float = param(20.0, symbol="ω2", lo=0.0, lo_open=True,
                          source="inferred: Ω = 19, 20 <-> σ1 = −1, 0 in the FRC figures",
                          doc="Eq. (1) upper natural frequency (forward whirl), units of ω*")
    mu1: float = param(0.02, symbol="μ1", lo=0.0, source="not in the paper",
                       doc="Eq. (1) damping of x; chosen 0.02")
    mu2: float = param(0.02, symbol="μ2", lo=0.0, source="not in the paper",
                       doc="Eq. (1) damping of y; chosen 0.02")
    alpha1: float = param(0.0, symbol="α1", source="not in the paper", doc="Eq. (1) x: x²")
    alpha2: float = param(0.0, symbol="α2", source="not in the paper", doc="Eq. (1) x: y²")
    alpha3: float = param(0.0, symbol="α3", source="not in the paper", doc="Eq. (1) x: x ẋ")
    alpha4: float = param(30.0, symbol="α4", source="not in the paper",
                          doc="Eq. (1) x: x y; chosen 30")
    alpha5: float = param(0.0, symbol="α5", source="not in the paper", doc="Eq. (1) x: x ẏ")
    alpha6: float = param(0.0, symbol="α6", source="not in the paper", doc="Eq. (1) x: y ẋ")
    alpha7: float = param(0.0, symbol="α7", source="not in the paper", doc="Eq. (1) x: y ẏ")
    beta1: float = param(20.0, symbol="β1", source="not in the paper",
                         doc="Eq. (1) y: x²; chosen 20")
    beta2: float = param(-10.0, symbol="β2", source="not in the paper",
                         doc="Eq. (1) y: y²; chosen −10")
    beta3: float = param(0.0, symbol="β3", source="not in the paper", doc="Eq. (1) y: x ẋ")
    beta4: float = param(0.0, symbol="β4", source="not in the paper", doc="Eq. (1) y: x y")
    beta5: float = param(0.0, symbol="β5", source="not in the paper", doc="Eq. (1) y: x ẏ")
    beta6: float = param(0.0, symbol="β6", source="not in the paper", doc="Eq. (1) y: y ẋ")
    beta7: float = param(0.0, symbol="β7", source="not in the paper", doc="Eq. (1) y: y ẏ")
    # --- numerics
    h_max: float = param(0.0075, symbol="h", lo=1e-5, hi=0.1,
                         doc="largest RK4 step in units of 1/ω* (step-halving test: see docs)")
    rho_max: float = param(0.99, symbol="ρ_max", lo=0.5, hi=0.999,
                           doc="eccentricity ratio treated as contact with the sleeve "
                           "(DivergenceError); the film law is singular at ρ = 1")

    def validate(self) -> None:
        if self.formulation == "quadratic" and self.material != "soft":
            raise ValueError("material: the quadratic formulation (Eq. (1)) is the soft-material "
                             "model; set material: soft")
        if not self.omega1 < self.omega2:
            raise ValueError(f"omega1: must be < omega2 ({self.omega2:g}) (got {self.omega1:g})")
        eq = static_equilibrium(self.C, self.Q0)
        if eq.rho0 >= self.rho_max:
            raise ValueError(f"Q0: the static eccentricity ρ0 = {eq.rho0:.4f} is beyond rho_max "
                             f"({self.rho_max:g}); lower Q0 or raise C")

    # ----------------------------------------------------------------- derived constants
    @property
    def clearance(self) -> float:
        """Radial clearance c* [m] (given, or from Q0* = m g at the nominal speed)."""
        return self.c if self.c is not None else G_ACC / (self.omega**2 * self.Q0)

    @property
    def relative_clearance(self) -> float:
        """ψ = c*/R."""
        return self.clearance / self.R

    @property
    def C_star(self) -> float:
        """Dimensional film constant C* = C m* ω* c* [N s]."""
        return self.C * self.m * self.omega * self.clearance

    @property
    def oil_viscosity(self) -> float:
        """Oil viscosity μ0 implied by C* = 6 μ0 R L/ψ² [Pa s]."""
        return self.C_star * self.relative_clearance**2 / (6.0 * self.R * self.L)

    @property
    def force_scale(self) -> float:
        """m* ω*² c* [N]: the unit of the deck's dimensionless forces."""
        return self.m * self.omega**2 * self.clearance

    @property
    def lam_star(self) -> float:
        """Displacement gain λ* = λ m* ω*² [N/m]."""
        return self.lam * self.m * self.omega**2

    @property
    def gamma_star(self) -> float:
        """Velocity gain γ* = γ m* ω* [N s/m]."""
        return self.gamma * self.m * self.omega

    @property
    def Q0_star(self) -> float:
        """Static vertical load Q0* [N]."""
        return self.Q0 * self.force_scale

    @property
    def Q_star(self) -> float:
        """Foundation excitation force amplitude Q* [N]."""
        return self.Q * self.force_scale

    @property
    def Omega_star(self) -> float:
        """Foundation excitation frequency Ω* = Ω ω* [rad/s]."""
        return self.Omega * self.omega

    @property
    def alpha(self) -> float:
        """Eq. (1) stiffness α = ω1 ω2."""
        return self.omega1 * self.omega2

    @property
    def beta(self) -> float:
        """Eq. (1) gyroscopic coupling β = ω2 − ω1."""
        return self.omega2 - self.omega1

    @property
    def code(self) -> int:
        """Integer formulation code read by the compiled kernels (0 soft, 1 rigid, 2 quadratic)."""
        if self.formulation == "quadratic":
            return CODE_QUAD
        return CODE_RIGID if self.material == "rigid" else CODE_SOFT

    @property
    def n_state(self) -> int:
        """Length of the state vector: x, y, u, v, (z_x, z_y for the rigid material), θ, θ_f."""
        return 8 if self.code == CODE_RIGID else 6

    @property
    def film_equilibrium(self) -> FilmEquilibrium:
        """Static equilibrium of the journal on the film alone at the nominal speed (lengths / c*).

        The controller set point (x0, y0) of the magnets; for the quadratic formulation the origin
        of its coordinates.
        """
        return static_equilibrium(self.C, self.Q0)

    def packed(self) -> np.ndarray:
        """The float64 parameter vector of the compiled kernels (indices ``P_*``, length N_PACK)."""
        w = self.omega
        eq = self.film_equilibrium
        p = np.zeros(N_PACK)
        p[P_CODE] = self.code
        p[P_CS] = self.C * w
        p[P_KM] = self.lam * w * w
        p[P_DM] = self.gamma * w
        p[P_G0] = self.Q0 * w * w
        p[P_QF] = self.Q * w * w
        p[P_OMF] = self.Omega * w
        p[P_X0] = eq.x0
        p[P_Y0] = eq.y0
        p[P_DELTA] = self.delta
        p[P_KZ] = self.k_z
        p[P_GBW] = self.gamma_BW
        p[P_BBW] = self.beta_BW
        p[P_NBW] = self.n_BW
        p[P_SQ] = SQUEEZE_CODES[self.squeeze_law]
        p[P_TS] = 1.0 if self.tangential_squeeze else 0.0
        p[P_RHOMAX] = self.rho_max
        p[P_C] = self.clearance
        p[P_MC] = self.m * self.clearance
        p[P_OMN] = w
        p[P_ALPHA] = self.alpha
        p[P_BETA] = self.beta
        p[P_MU1] = self.mu1
        p[P_MU2] = self.mu2
        for i in range(7):
            p[P_AQ + i] = getattr(self, f"alpha{i + 1}")
            p[P_BQ + i] = getattr(self, f"beta{i + 1}")
        return p

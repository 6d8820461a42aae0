"""Rigid rotor in a magneto-hydrodynamic bearing: oil film + electromagnetic control (paper 001).

Paper: "2-dof nonlinear dynamics of the rotor suspended in a magneto-hydrodynamic field in the
case of soft and rigid magnetic materials" (lecture deck, most likely J. Awrejcewicz &
L. P. Dzyubak; see docs/models/mhd_bearing_rotor.md for every reconstruction).

A rigid rotor of mass m* sits in a long hydrodynamic journal bearing and between opposed pairs
of electromagnets driven by PD feedback; the bearing housing (foundation) moves harmonically in
the vertical direction, which the deck writes as a force Q* sin Ω* t*. The dimensionless
equations of motion (deck, unnumbered; "Eq. (0)" in the docs), time t = ω* t*, lengths / c*,
forces / (m* ω*² c*):

    ẍ = P_r cos φ − P_τ sin φ + F_x
    ÿ = P_r sin φ + P_τ cos φ + F_y + Q0 + Q sin Ω t

with the long-bearing π-film forces P_r(ρ, ρ̇, φ̇), P_τ(ρ, φ̇) of :mod:`rotor_twin.models.oil_film`
and one of three magnetic laws / formulations (parameters ``material`` and ``formulation``):

* ``soft`` (constant permeability): PD control F = −γ ẋ − λ (x − x0);
* ``rigid`` (hysteretic core, Eq. (8)): F_x = −γ ẋ − λ [δ (x − x0) + (1 − δ) z_x] with the
  Bouc–Wen hysteretic forces ż_x = [k_z − (γ_BW + β_BW sgn(ẋ) sgn(z_x)) |z_x|^n] ẋ (same in y);
  δ = 1 means no hysteresis, δ = 0 maximal hysteretic dissipation;
* ``formulation="quadratic"``: the deck's Taylor-expanded soft-material model Eq. (1), used for
  the multiple-scales analysis (internal 2:1 resonance, saturation); see
  :mod:`rotor_twin.models.mhd_perturbation`.

SI scaling (the deck is nondimensional): the twin integrates in seconds with the physical
constants fixed at their values at the nominal speed ``omega``: C* = C m ω c, λ* = λ m ω²,
γ* = γ m ω, Q0* = Q0 m ω² c, Q* = Q m ω² c, Ω* = Ω ω. A speed ramp therefore changes the
dimensionless groups as physics does (film load capacity ∝ speed); the controller set point
(x0, y0) stays at the static equilibrium of the nominal speed; the foundation frequency Ω* is
fixed. By default the clearance c is chosen so that the static load is the rotor weight
(Q0* = m g, "identified with its weight" in the deck).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numba import njit

from rotor_twin.parameters import param
from rotor_twin.integrate.rk4 import _speed, benettin
from rotor_twin.models.base import Block, Channel, DivergenceError, DrivetrainModel, Shaft
from rotor_twin.models.mhd_perturbation import QuadraticRotor
from rotor_twin.models.oil_film import (
    SQUEEZE_CODES,
    FilmEquilibrium,
    film_force_jac,
    film_force_xy,
    film_forces_polar,
    static_equilibrium,
)

G_ACC = 9.80665
"""Standard gravity [m/s²] (for the default clearance from the rotor weight)."""

# ------------------------------------------------------------------ packed parameter layout
P_CODE, P_CS, P_KM, P_DM, P_G0, P_QF, P_OMF, P_X0, P_Y0 = 0, 1, 2, 3, 4, 5, 6, 7, 8
P_DELTA, P_KZ, P_GBW, P_BBW, P_NBW, P_SQ, P_TS, P_RHOMAX = 9, 10, 11, 12, 13, 14, 15, 16
P_C, P_MC, P_OMN, P_ALPHA, P_BETA, P_MU1, P_MU2, P_AQ, P_BQ = 17, 18, 19, 20, 21, 22, 23, 24, 31
N_PACK = 38
CODE_SOFT, CODE_RIGID, CODE_QUAD = 0, 1, 2


@dataclass(frozen=True)
class MHDBearingRotorParams:
    """Parameters of the MHD-bearing rotor; dimensionless ones are the deck's, at speed ``omega``."""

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

    def quadratic_rotor(self) -> QuadraticRotor:
        """The Eq. (1) coefficients as a :class:`QuadraticRotor` for the perturbation solution."""
        return QuadraticRotor(
            omega1=self.omega1, omega2=self.omega2, mu1=self.mu1, mu2=self.mu2,
            alpha_q=tuple(getattr(self, f"alpha{i}") for i in range(1, 8)),
            beta_q=tuple(getattr(self, f"beta{i}") for i in range(1, 8)))


# ------------------------------------------------------------------ compiled kernels


@njit(cache=True)
def _bw_rate(u, z, kz, gbw, bbw, nbw):  # pragma: no cover
    """Bouc-Wen ż = [k_z − (γ + β sgn(u) sgn(z)) |z|^n] u and its partials d/du, d/dz."""
    su = 1.0 if u > 0.0 else (-1.0 if u < 0.0 else 0.0)
    sz = 1.0 if z > 0.0 else (-1.0 if z < 0.0 else 0.0)
    az = abs(z)
    g = gbw + bbw * su * sz
    if nbw == 1.0:
        zn = az
        dzn = sz
    else:
        zn = az**nbw
        dzn = nbw * az ** (nbw - 1.0) * sz
    phi = kz - g * zn
    return phi * u, phi, -u * g * dzn


@njit(cache=True)
def _quad_terms(x, y, xd, yd, p, off):  # pragma: no cover
    return (p[off] * x * x + p[off + 1] * y * y + p[off + 2] * x * xd + p[off + 3] * x * y
            + p[off + 4] * x * yd + p[off + 5] * y * xd + p[off + 6] * y * yd)


@njit(cache=True)
def _quad_grad(x, y, xd, yd, p, off):  # pragma: no cover
    """Partials of the quadratic terms w.r.t. (x, y, ẋ, ẏ) (dimensionless velocities)."""
    c1 = p[off]
    c2 = p[off + 1]
    c3 = p[off + 2]
    c4 = p[off + 3]
    c5 = p[off + 4]
    c6 = p[off + 5]
    c7 = p[off + 6]
    return (2.0 * c1 * x + c3 * xd + c4 * y + c5 * yd, 2.0 * c2 * y + c4 * x + c6 * xd + c7 * yd,
            c3 * x + c6 * y, c5 * x + c7 * y)


@njit(cache=True)
def mhd_rhs(t, y, s, p, dydt):  # pragma: no cover
    """State derivative (physical time [s]); y = [x, y, u, v, (z_x, z_y,) θ_rotor, θ_f].

    Positions are / c*, (u, v) = d(x, y)/dt* [1/s]; s is the rotor speed [rad/s].
    Writes NaN (caught by the integrator as divergence) once ρ >= rho_max (contact).
    """
    code = int(p[P_CODE])
    x = y[0]
    yy = y[1]
    u = y[2]
    v = y[3]
    na = 6 if code == CODE_RIGID else 4
    th_f = y[na + 1]
    if code == CODE_QUAD:
        xa = p[P_X0] + x
        ya = p[P_Y0] + yy
    else:
        xa = x
        ya = yy
    if xa * xa + ya * ya >= p[P_RHOMAX] * p[P_RHOMAX]:
        for i in range(y.shape[0]):
            dydt[i] = np.nan
        return
    dydt[0] = u
    dydt[1] = v
    dydt[na] = s
    dydt[na + 1] = p[P_OMF]
    exc = p[P_QF] * math.sin(th_f)
    if code == CODE_QUAD:
        wn = p[P_OMN]
        xd = u / wn
        yd = v / wn
        ax = (-p[P_ALPHA] * x + p[P_BETA] * yd - 2.0 * p[P_MU1] * xd
              + _quad_terms(x, yy, xd, yd, p, P_AQ))
        ay = (-p[P_ALPHA] * yy - p[P_BETA] * xd - 2.0 * p[P_MU2] * yd
              + _quad_terms(x, yy, xd, yd, p, P_BQ))
        dydt[2] = wn * wn * ax
        dydt[3] = wn * wn * ay + exc
        return
    fx, fy = film_force_xy(x, yy, u, v, s, p[P_CS], int(p[P_SQ]), p[P_TS] != 0.0)
    if code == CODE_SOFT:
        mx = -p[P_DM] * u - p[P_KM] * (x - p[P_X0])
        my = -p[P_DM] * v - p[P_KM] * (yy - p[P_Y0])
    else:
        d = p[P_DELTA]
        zx = y[4]
        zy = y[5]
        mx = -p[P_DM] * u - p[P_KM] * (d * (x - p[P_X0]) + (1.0 - d) * zx)
        my = -p[P_DM] * v - p[P_KM] * (d * (yy - p[P_Y0]) + (1.0 - d) * zy)
        rx, _, _ = _bw_rate(u, zx, p[P_KZ], p[P_GBW], p[P_BBW], p[P_NBW])
        ry, _, _ = _bw_rate(v, zy, p[P_KZ], p[P_GBW], p[P_BBW], p[P_NBW])
        dydt[4] = rx
        dydt[5] = ry
    dydt[2] = fx + mx
    dydt[3] = fy + my + p[P_G0] + exc


@njit(cache=True)
def mhd_jac(t, y, s, p, J):  # pragma: no cover
    """Analytic Jacobian of :func:`mhd_rhs`; angle rows are zero (tangent ignores the phases).

    The film part comes from :func:`rotor_twin.models.oil_film.film_force_jac`; the Bouc-Wen
    sgn() switches contribute no delta terms (ż is continuous in u because sgn multiplies u).
    """
    code = int(p[P_CODE])
    mdim = y.shape[0]
    for i in range(mdim):
        for j in range(mdim):
            J[i, j] = 0.0
    x = y[0]
    yy = y[1]
    u = y[2]
    v = y[3]
    na = 6 if code == CODE_RIGID else 4
    J[0, 2] = 1.0
    J[1, 3] = 1.0
    J[3, na + 1] = p[P_QF] * math.cos(y[na + 1])
    if code == CODE_QUAD:
        wn = p[P_OMN]
        w2 = wn * wn
        xd = u / wn
        yd = v / wn
        gx = _quad_grad(x, yy, xd, yd, p, P_AQ)
        gy = _quad_grad(x, yy, xd, yd, p, P_BQ)
        for j in range(2):
            J[2, j] = w2 * gx[j]
            J[3, j] = w2 * gy[j]
            J[2, 2 + j] = wn * gx[2 + j]
            J[3, 2 + j] = wn * gy[2 + j]
        J[2, 0] -= w2 * p[P_ALPHA]
        J[2, 2] -= wn * 2.0 * p[P_MU1]
        J[2, 3] += wn * p[P_BETA]
        J[3, 1] -= w2 * p[P_ALPHA]
        J[3, 3] -= wn * 2.0 * p[P_MU2]
        J[3, 2] -= wn * p[P_BETA]
        return
    G = np.empty((2, 4))
    film_force_jac(x, yy, u, v, s, p[P_CS], int(p[P_SQ]), p[P_TS] != 0.0, G)
    for j in range(4):
        J[2, j] = G[0, j]
        J[3, j] = G[1, j]
    J[2, 2] -= p[P_DM]
    J[3, 3] -= p[P_DM]
    if code == CODE_SOFT:
        J[2, 0] -= p[P_KM]
        J[3, 1] -= p[P_KM]
    else:
        d = p[P_DELTA]
        J[2, 0] -= p[P_KM] * d
        J[3, 1] -= p[P_KM] * d
        J[2, 4] -= p[P_KM] * (1.0 - d)
        J[3, 5] -= p[P_KM] * (1.0 - d)
        _, dux, dzx = _bw_rate(u, y[4], p[P_KZ], p[P_GBW], p[P_BBW], p[P_NBW])
        _, duy, dzy = _bw_rate(v, y[5], p[P_KZ], p[P_GBW], p[P_BBW], p[P_NBW])
        J[4, 2] = dux
        J[4, 4] = dzx
        J[5, 3] = duy
        J[5, 5] = dzy


@njit(cache=True)
def mhd_out(t, y, s, p, row):  # pragma: no cover
    """One SI output row (column order of :attr:`MHDBearingRotor.channels`)."""
    code = int(p[P_CODE])
    c = p[P_C]
    mc = p[P_MC]
    x = y[0]
    yy = y[1]
    u = y[2]
    v = y[3]
    na = 6 if code == CODE_RIGID else 4
    th_f = y[na + 1]
    exc = p[P_QF] * math.sin(th_f)
    ox = 0.0
    oy = 0.0
    mx = 0.0
    my = 0.0
    if code == CODE_QUAD:
        wn = p[P_OMN]
        xd = u / wn
        yd = v / wn
        fx = wn * wn * (-p[P_ALPHA] * x + p[P_BETA] * yd - 2.0 * p[P_MU1] * xd
                        + _quad_terms(x, yy, xd, yd, p, P_AQ))
        fy = wn * wn * (-p[P_ALPHA] * yy - p[P_BETA] * xd - 2.0 * p[P_MU2] * yd
                        + _quad_terms(x, yy, xd, yd, p, P_BQ)) - p[P_G0]
        xa = p[P_X0] + x
        ya = p[P_Y0] + yy
    else:
        ox, oy = film_force_xy(x, yy, u, v, s, p[P_CS], int(p[P_SQ]), p[P_TS] != 0.0)
        if code == CODE_SOFT:
            mx = -p[P_DM] * u - p[P_KM] * (x - p[P_X0])
            my = -p[P_DM] * v - p[P_KM] * (yy - p[P_Y0])
        else:
            d = p[P_DELTA]
            mx = -p[P_DM] * u - p[P_KM] * (d * (x - p[P_X0]) + (1.0 - d) * y[4])
            my = -p[P_DM] * v - p[P_KM] * (d * (yy - p[P_Y0]) + (1.0 - d) * y[5])
        fx = ox + mx
        fy = oy + my
        xa = x
        ya = yy
    row[0] = c * xa
    row[1] = c * ya
    row[2] = c * u
    row[3] = c * v
    row[4] = mc * fx
    row[5] = mc * fy
    row[6] = math.sqrt(xa * xa + ya * ya)
    row[7] = mc * exc
    row[8] = y[na]
    row[9] = s
    row[10] = th_f
    row[11] = p[P_OMF]
    if code != CODE_QUAD:
        row[12] = mc * ox
        row[13] = mc * oy
        row[14] = mc * mx
        row[15] = mc * my
        if code == CODE_RIGID:
            row[16] = c * y[4]
            row[17] = c * y[5]


# ------------------------------------------------------------------ model-specific block kernel
# The state and the RK4 stages live in scalar locals (issue #7, docs/performance.md): the
# generic ``rk4_block`` keeps them in small arrays and pays a store/load round trip per stage.
# The arithmetic below is operation for operation that of ``rk4_block`` + ``mhd_rhs`` except the
# excitation phase (rotated, not sin() of each stage phase), so both paths agree to round-off
# (tests/test_mhd_kernel.py).


@njit(inline="always")
def _mhd_f(x, yy, u, v, zx, zy, sn, s, code, sq, ts, c, p):  # pragma: no cover
    """:func:`mhd_rhs` on scalars: (ẋ, ẏ, u̇, v̇, ż_x, ż_y, θ̇_rotor, θ̇_f) (ż = 0 unless rigid).

    ``sn`` is sin θ_f (the kernel rotates it from stage to stage), ``c`` the tuple
    of constants unpacked from ``p`` by :func:`mhd_rk4_block` (a call with
    more than 30 arguments would not be inlined by numba).
    """
    cs, dm, km, x0, y0, dl, kz, gbw, bbw, nbw, g0, qf, omf, r2max, omn, alpha, beta, mu1, mu2 = c
    if code == CODE_QUAD:
        xa = x0 + x
        ya = y0 + yy
    else:
        xa = x
        ya = yy
    if xa * xa + ya * ya >= r2max:
        nan = np.nan
        return nan, nan, nan, nan, nan, nan, nan, nan
    exc = qf * sn
    if code == CODE_QUAD:
        xd = u / omn
        yd = v / omn
        ax = -alpha * x + beta * yd - 2.0 * mu1 * xd + _quad_terms(x, yy, xd, yd, p, P_AQ)
        ay = -alpha * yy - beta * xd - 2.0 * mu2 * yd + _quad_terms(x, yy, xd, yd, p, P_BQ)
        return u, v, omn * omn * ax, omn * omn * ay + exc, 0.0, 0.0, s, omf
    fx, fy = film_force_xy(x, yy, u, v, s, cs, sq, ts)
    if code == CODE_SOFT:
        mx = -dm * u - km * (x - x0)
        my = -dm * v - km * (yy - y0)
        rx = 0.0
        ry = 0.0
    else:
        mx = -dm * u - km * (dl * (x - x0) + (1.0 - dl) * zx)
        my = -dm * v - km * (dl * (yy - y0) + (1.0 - dl) * zy)
        rx, _, _ = _bw_rate(u, zx, kz, gbw, bbw, nbw)
        ry, _, _ = _bw_rate(v, zy, kz, gbw, bbw, nbw)
    return u, v, fx + mx, fy + my + g0 + exc, rx, ry, s, omf


@njit(inline="always")
def _mhd_row(Y, i, x, yy, u, v, zx, zy, th, thf, sn, s, code, sq, ts, c, p):  # pragma: no cover
    """:func:`mhd_out` on scalars into row ``i`` of ``Y`` (same arithmetic); ``sn`` = sin θ_f."""
    cs, dm, km, x0, y0, dl, kz, gbw, bbw, nbw, g0, qf, omf, r2max, omn, alpha, beta, mu1, mu2 = c
    cc = p[P_C]
    mc = p[P_MC]
    exc = qf * sn
    ox = 0.0
    oy = 0.0
    mx = 0.0
    my = 0.0
    if code == CODE_QUAD:
        xd = u / omn
        yd = v / omn
        fx = omn * omn * (-alpha * x + beta * yd - 2.0 * mu1 * xd
                          + _quad_terms(x, yy, xd, yd, p, P_AQ))
        fy = omn * omn * (-alpha * yy - beta * xd - 2.0 * mu2 * yd
                          + _quad_terms(x, yy, xd, yd, p, P_BQ)) - g0
        xa = x0 + x
        ya = y0 + yy
    else:
        ox, oy = film_force_xy(x, yy, u, v, s, cs, sq, ts)
        if code == CODE_SOFT:
            mx = -dm * u - km * (x - x0)
            my = -dm * v - km * (yy - y0)
        else:
            mx = -dm * u - km * (dl * (x - x0) + (1.0 - dl) * zx)
            my = -dm * v - km * (dl * (yy - y0) + (1.0 - dl) * zy)
        fx = ox + mx
        fy = oy + my
        xa = x
        ya = yy
    Y[i, 0] = cc * xa
    Y[i, 1] = cc * ya
    Y[i, 2] = cc * u
    Y[i, 3] = cc * v
    Y[i, 4] = mc * fx
    Y[i, 5] = mc * fy
    Y[i, 6] = math.sqrt(xa * xa + ya * ya)
    Y[i, 7] = mc * exc
    Y[i, 8] = th
    Y[i, 9] = s
    Y[i, 10] = thf
    Y[i, 11] = omf
    if code != CODE_QUAD:
        Y[i, 12] = mc * ox
        Y[i, 13] = mc * oy
        Y[i, 14] = mc * mx
        Y[i, 15] = mc * my
        if code == CODE_RIGID:
            Y[i, 16] = cc * zx
            Y[i, 17] = cc * zy


@njit(inline="always")
def _mhd_store(y, x, yy, u, v, zx, zy, th, thf, rigid, na):  # pragma: no cover
    """Write the scalar state back into the state vector ``y``."""
    y[0] = x
    y[1] = yy
    y[2] = u
    y[3] = v
    if rigid:
        y[4] = zx
        y[5] = zy
    y[na] = th
    y[na + 1] = thf


@njit(cache=True, nogil=True)
def mhd_rk4_block(y, t0, dt, n_samples, substeps, p, s0, s1, Y):  # pragma: no cover
    """RK4 block of this model with scalar state: the contract and, to round-off, the results
    of ``rk4_block(mhd_rhs, mhd_out, ...)``.

    Integrates ``n_samples`` samples of spacing ``dt`` with ``substeps`` classical RK4 steps
    each, the speed ramping linearly from ``s0`` to ``s1`` over the block; ``y`` is updated in
    place (at the end of the block) and row ``i`` of ``Y`` gets the :func:`mhd_out` row at
    ``t0 + (i+1) dt``.
    Returns the number of good samples (less than ``n_samples`` once the state is non-finite,
    i.e. the journal reached ``rho_max``).
    """
    code = int(p[P_CODE])
    rigid = code == CODE_RIGID
    na = 6 if rigid else 4
    sq = int(p[P_SQ])
    ts = p[P_TS] != 0.0
    c = (p[P_CS], p[P_DM], p[P_KM], p[P_X0], p[P_Y0], p[P_DELTA], p[P_KZ], p[P_GBW], p[P_BBW],
         p[P_NBW], p[P_G0], p[P_QF], p[P_OMF], p[P_RHOMAX] * p[P_RHOMAX], p[P_OMN], p[P_ALPHA],
         p[P_BETA], p[P_MU1], p[P_MU2])
    x = y[0]
    yy = y[1]
    u = y[2]
    v = y[3]
    zx = y[4] if rigid else 0.0
    zy = y[5] if rigid else 0.0
    th = y[na]
    thf = y[na + 1]
    h = dt / substeps
    T = dt * n_samples
    const = s0 == s1
    # θ_f advances at the constant rate Ω*: the excitation sin θ_f of the stages (θ_f, θ_f + h/2,
    # θ_f + h) comes from (sin, cos) θ_f by rotations through Ω* h/2, recomputed exactly at
    # every sample (differs from sin() of the rounded stage phase at round-off level)
    hh = 0.5 * h
    sh = math.sin(hh * p[P_OMF])
    ch = math.cos(hh * p[P_OMF])
    S = math.sin(thf)
    C = math.cos(thf)
    for i in range(n_samples):
        for j in range(substeps):
            if const:  # _speed gives s0 + 0 (t - t0)/T = s0 exactly
                sa = s0
                sm = s0
                se = s0
            else:
                t = t0 + (i * substeps + j) * h
                sa = _speed(t, t0, T, s0, s1)
                sm = _speed(t + 0.5 * h, t0, T, s0, s1)
                se = _speed(t + h, t0, T, s0, s1)
            a0, a1, a2, a3, a4, a5, a6, a7 = _mhd_f(
                x, yy, u, v, zx, zy, S, sa, code, sq, ts, c, p)
            S2 = S * ch + C * sh  # sin(θ_f + Ω* h/2)
            C2 = C * ch - S * sh
            b0, b1, b2, b3, b4, b5, b6, b7 = _mhd_f(
                x + hh * a0, yy + hh * a1, u + hh * a2, v + hh * a3, zx + hh * a4,
                zy + hh * a5, S2, sm, code, sq, ts, c, p)
            c0, c1, c2, c3, c4, c5, c6, c7 = _mhd_f(
                x + hh * b0, yy + hh * b1, u + hh * b2, v + hh * b3, zx + hh * b4,
                zy + hh * b5, S2, sm, code, sq, ts, c, p)
            S = S2 * ch + C2 * sh  # sin(θ_f + Ω* h): the last stage and the next step
            C = C2 * ch - S2 * sh
            d0, d1, d2, d3, d4, d5, d6, d7 = _mhd_f(
                x + h * c0, yy + h * c1, u + h * c2, v + h * c3, zx + h * c4,
                zy + h * c5, S, se, code, sq, ts, c, p)
            h6 = h / 6.0
            x += h6 * (a0 + 2.0 * b0 + 2.0 * c0 + d0)
            yy += h6 * (a1 + 2.0 * b1 + 2.0 * c1 + d1)
            u += h6 * (a2 + 2.0 * b2 + 2.0 * c2 + d2)
            v += h6 * (a3 + 2.0 * b3 + 2.0 * c3 + d3)
            if rigid:
                zx += h6 * (a4 + 2.0 * b4 + 2.0 * c4 + d4)
                zy += h6 * (a5 + 2.0 * b5 + 2.0 * c5 + d5)
            th += h6 * (a6 + 2.0 * b6 + 2.0 * c6 + d6)
            thf += h6 * (a7 + 2.0 * b7 + 2.0 * c7 + d7)
        if not (np.isfinite(x) and np.isfinite(yy) and np.isfinite(u) and np.isfinite(v)
                and np.isfinite(zx) and np.isfinite(zy) and np.isfinite(th)
                and np.isfinite(thf)):
            _mhd_store(y, x, yy, u, v, zx, zy, th, thf, rigid, na)
            return i
        S = math.sin(thf)  # exact at every sample: the output's and the next sample's start
        C = math.cos(thf)
        te = t0 + (i + 1) * dt
        _mhd_row(Y, i, x, yy, u, v, zx, zy, th, thf, S, _speed(te, t0, T, s0, s1), code, sq, ts,
                 c, p)
    _mhd_store(y, x, yy, u, v, zx, zy, th, thf, rigid, na)
    return n_samples


# ------------------------------------------------------------------ results and the model


@dataclass(frozen=True)
class Linearization:
    """Linearisation about the static equilibrium: Jacobian, eigenvalues [1/s], frequencies [Hz]."""

    jacobian: np.ndarray
    eigenvalues: np.ndarray
    frequencies_hz: np.ndarray
    """Damped natural frequencies |Im λ|/2π of the oscillatory pairs, ascending."""
    stable: bool
    """All non-zero eigenvalues have negative real part (zero ones: Bouc-Wen neutral directions)."""


_COMMON = (
    Channel("x_B", "m", "position", "B_x", "journal-centre horizontal displacement from the bearing centre"),
    Channel("y_B", "m", "position", "B_y", "journal-centre vertical displacement (+ along the load)"),
    Channel("vx_B", "m/s", "velocity", "B_x", "journal-centre horizontal velocity"),
    Channel("vy_B", "m/s", "velocity", "B_y", "journal-centre vertical velocity"),
    Channel("Fx_B", "N", "effort", "B_x", "total bearing force on the journal (oil film + magnets), x"),
    Channel("Fy_B", "N", "effort", "B_y", "total bearing force on the journal (oil film + magnets), y"),
    Channel("rho_B", "1", "other", "", "eccentricity ratio e/c (1 = contact with the sleeve)"),
    Channel("Q_f", "N", "effort", "", "foundation excitation force Q* sin Ω* t* (vertical)"),
    Channel("theta_rotor", "rad", "angle", "", "rotor angle (keyphasor), unwrapped"),
    Channel("Omega_rotor", "rad/s", "speed", "", "rotor speed"),
    Channel("theta_f", "rad", "angle", "", "foundation excitation phase Ω* t*, unwrapped"),
    Channel("Omega_f", "rad/s", "speed", "", "foundation excitation angular frequency"),
)
_FULL = (
    Channel("Fx_oil", "N", "effort", "", "oil-film force on the journal, x"),
    Channel("Fy_oil", "N", "effort", "", "oil-film force on the journal, y"),
    Channel("Fx_mag", "N", "effort", "", "electromagnetic control force, x"),
    Channel("Fy_mag", "N", "effort", "", "electromagnetic control force, y"),
)
_RIGID = (
    Channel("z_x", "m", "other", "", "Bouc-Wen hysteretic variable z_x × c*"),
    Channel("z_y", "m", "other", "", "Bouc-Wen hysteretic variable z_y × c*"),
)


class MHDBearingRotor(DrivetrainModel):
    """Rotor in a magneto-hydrodynamic bearing: π-film oil forces + PD / Bouc-Wen magnetic forces."""

    name = "mhd_bearing_rotor"
    paper = ("2-dof nonlinear dynamics of the rotor suspended in a magneto-hydrodynamic field in "
             "the case of soft and rigid magnetic materials (Awrejcewicz & Dzyubak, deck)")
    params_type = MHDBearingRotorParams
    speed_parameter = "omega"

    def __init__(self, params: MHDBearingRotorParams | None = None) -> None:
        params = MHDBearingRotorParams() if params is None else params
        params.validate()
        super().__init__(params)
        self._eq = static_equilibrium(params.C, params.Q0)
        self._p = self._pack()

    # --------------------------------------------------------------- packing
    @property
    def code(self) -> int:
        """Integer formulation code used by the compiled kernels (0 soft, 1 rigid, 2 quadratic)."""
        pr = self.params
        if pr.formulation == "quadratic":
            return CODE_QUAD
        return CODE_RIGID if pr.material == "rigid" else CODE_SOFT

    def _pack(self) -> np.ndarray:
        pr = self.params
        w = pr.omega
        p = np.zeros(N_PACK)
        p[P_CODE] = self.code
        p[P_CS] = pr.C * w
        p[P_KM] = pr.lam * w * w
        p[P_DM] = pr.gamma * w
        p[P_G0] = pr.Q0 * w * w
        p[P_QF] = pr.Q * w * w
        p[P_OMF] = pr.Omega * w
        p[P_X0] = self._eq.x0
        p[P_Y0] = self._eq.y0
        p[P_DELTA] = pr.delta
        p[P_KZ] = pr.k_z
        p[P_GBW] = pr.gamma_BW
        p[P_BBW] = pr.beta_BW
        p[P_NBW] = pr.n_BW
        p[P_SQ] = SQUEEZE_CODES[pr.squeeze_law]
        p[P_TS] = 1.0 if pr.tangential_squeeze else 0.0
        p[P_RHOMAX] = pr.rho_max
        p[P_C] = pr.clearance
        p[P_MC] = pr.m * pr.clearance
        p[P_OMN] = w
        p[P_ALPHA] = pr.alpha
        p[P_BETA] = pr.beta
        p[P_MU1] = pr.mu1
        p[P_MU2] = pr.mu2
        for i in range(7):
            p[P_AQ + i] = getattr(pr, f"alpha{i + 1}")
            p[P_BQ + i] = getattr(pr, f"beta{i + 1}")
        return p

    @property
    def packed(self) -> np.ndarray:
        """A copy of the packed parameter vector passed to the compiled kernels."""
        return self._p.copy()

    @property
    def n_states(self) -> int:
        """Length of the state vector."""
        return 8 if self.code == CODE_RIGID else 6

    @property
    def equilibrium(self) -> FilmEquilibrium:
        """Static equilibrium (controller set point) at the nominal speed, lengths / c*."""
        return self._eq

    # --------------------------------------------------------------- contract
    @property
    def channels(self) -> tuple[Channel, ...]:
        """Output channels: common, then oil/magnetic split (full), then Bouc-Wen states (rigid)."""
        if self.code == CODE_QUAD:
            return _COMMON
        if self.code == CODE_SOFT:
            return _COMMON + _FULL
        return _COMMON + _FULL + _RIGID

    @property
    def shafts(self) -> tuple[Shaft, ...]:
        """The rotor keyphasor and the foundation-excitation phase (for stroboscopic sections)."""
        return (Shaft("rotor", "theta_rotor", "Omega_rotor"),
                Shaft("foundation", "theta_f", "Omega_f"))

    def initial_state(self) -> np.ndarray:
        """Static equilibrium displaced by (0.01, 0.01) c* (full) or x = 0.001 c* (quadratic)."""
        y = np.zeros(self.n_states)
        if self.code == CODE_QUAD:
            y[0] = 1e-3
        else:
            y[0] = self._eq.x0 + 0.01
            y[1] = self._eq.y0 + 0.01
        return y

    def _substeps(self, dt: float, speed0: float, speed1: float) -> int:
        scale = max(self.params.omega, abs(speed0), abs(speed1))
        return max(1, int(math.ceil(dt * scale / self.params.h_max - 1e-9)))

    def advance(self, state: np.ndarray, t0: float, n_samples: int, dt: float,
                speed0: float, speed1: float) -> Block:
        """Integrate one block with the model's compiled RK4 (steps <= h_max/ω*, see the params).

        ``mhd_rk4_block`` (scalar state, cached compilation) gives the results of the shared
        ``rk4_block(mhd_rhs, mhd_out, ...)`` to round-off.

        Raises :class:`DivergenceError` when the journal reaches ``rho_max`` of the clearance
        (contact: the film law is singular there) or the state becomes non-finite.
        """
        if state.shape != (self.n_states,):
            raise ValueError(f"state: must have shape ({self.n_states},) (got {state.shape})")
        if n_samples < 1 or not dt > 0:
            raise ValueError(f"n_samples, dt: need n_samples >= 1 and dt > 0 (got {n_samples}, {dt})")
        Y = np.empty((n_samples, len(self.channels)))
        sub = self._substeps(dt, speed0, speed1)
        good = mhd_rk4_block(state, float(t0), float(dt), int(n_samples), sub, self._p,
                             float(speed0), float(speed1), Y)
        if good < n_samples:
            raise DivergenceError(self.name, t0 + (good + 1) * dt,
                                  f"journal reached rho_max = {self.params.rho_max:g} of the "
                                  "clearance (contact) or the state became non-finite")
        t = t0 + dt * np.arange(1, n_samples + 1)
        return Block(t=t, y=Y)

    def base_frequencies(self, speed: float | None = None) -> dict[str, float]:
        """Rotor speed and foundation excitation frequency [Hz]."""
        s = self.nominal_speed if speed is None else speed
        return {"f_rotor": s / (2 * np.pi), "f_foundation": self.params.Omega_star / (2 * np.pi)}

    def linearize(self, speed: float | None = None) -> Linearization:
        """Jacobian of the dynamic states at the static equilibrium and its eigen-structure.

        Uses the analytic compiled Jacobian at rest (u = v = 0, z = 0) and at the phase θ_f = 0
        with the excitation switched off. For the rigid material the two Bouc-Wen states add
        zero eigenvalues (z − k_z x is conserved by the linear dynamics); they are excluded from
        the stability verdict. For the quadratic formulation the spectrum is ω1, ω2 exactly.
        """
        s = self.nominal_speed if speed is None else float(speed)
        y = np.zeros(self.n_states)
        if self.code != CODE_QUAD:
            y[0], y[1] = self._eq.x0, self._eq.y0
        p = self._p.copy()
        p[P_QF] = 0.0
        J = np.zeros((self.n_states, self.n_states))
        mhd_jac(0.0, y, s, p, J)
        nd = self.n_states - 2
        Jd = J[:nd, :nd].copy()
        ev = np.linalg.eigvals(Jd)
        tol = 1e-9 * self.params.omega
        nz = ev[np.abs(ev) > tol]
        freqs = np.sort(np.abs(ev.imag[ev.imag > tol])) / (2 * np.pi)
        return Linearization(jacobian=Jd, eigenvalues=ev, frequencies_hz=freqs,
                             stable=bool(np.all(nz.real < 0.0)))

    def natural_frequencies(self) -> dict[str, float]:
        """Damped natural frequencies [Hz] of the linearisation at the static equilibrium."""
        f = self.linearize().frequencies_hz
        return {f"f_{i + 1}": float(v) for i, v in enumerate(f)}

    def lyapunov(self, state: np.ndarray, t0: float, duration: float, speed: float,
                 renorm_time: float | None = None) -> float:
        """Largest Lyapunov exponent [1/s] by Benettin's method on the analytic tangent dynamics.

        Algorithm: RK4 (shared ``benettin``) on the state and one tangent vector with the step
        of :meth:`advance`; the tangent has zero phase components (the rotor and foundation
        phases are excluded, so a periodic response gives a negative exponent, not 0). The vector
        is renormalised every ``renorm_time`` seconds (default: 1/20 of the excitation period,
        short enough to avoid overflow, any choice gives the same limit) and log-growths are
        averaged over ``duration``. Choose ``duration`` >= 100 excitation periods after a
        transient; |λ|/ω* below ~0.005 is not distinguishable from 0 at such lengths.
        ``state`` is not modified.
        """
        if not duration > 0:
            raise ValueError(f"duration: must be > 0 s (got {duration!r})")
        y = np.array(state, dtype=float)
        if y.shape != (self.n_states,):
            raise ValueError(f"state: must have shape ({self.n_states},) (got {y.shape})")
        sub_h = self.params.h_max / max(self.params.omega, abs(speed))
        n_steps = int(math.ceil(duration / sub_h))
        h = duration / n_steps
        if renorm_time is None:
            renorm_time = 0.05 * 2 * np.pi / self.params.Omega_star
        renorm = max(1, int(round(renorm_time / h)))
        v0 = np.zeros(self.n_states)
        v0[: self.n_states - 2] = np.linspace(1.0, 0.5, self.n_states - 2)
        v0[2:4] *= self.params.omega  # comparable weight of positions and velocities
        lam, ok = benettin(mhd_rhs, mhd_jac, y, float(t0), h, n_steps, renorm, self._p,
                           float(speed), v0)
        if not ok or not np.isfinite(lam) or not np.all(np.isfinite(y)):
            raise DivergenceError(self.name, t0 + duration, "tangent integration diverged "
                                  "(contact or non-finite state)")
        return float(lam)

    # --------------------------------------------------------------- numpy reference
    def rhs_numpy(self, t: float, y: np.ndarray, speed: float) -> np.ndarray:
        """Pure-numpy state derivative (polar film law), independent of the compiled kernel."""
        pr = self.params
        w = pr.omega
        y = np.asarray(y, dtype=float)
        dy = np.zeros_like(y)
        code = self.code
        na = 6 if code == CODE_RIGID else 4
        x, yy, u, v = y[:4]
        dy[0], dy[1] = u, v
        dy[na] = speed
        dy[na + 1] = pr.Omega_star
        exc = pr.Q * w * w * np.sin(y[na + 1])
        if code == CODE_QUAD:
            xd, yd = u / w, v / w
            a, b = pr.quadratic_rotor().alpha_q, pr.quadratic_rotor().beta_q
            mono = np.array([x * x, yy * yy, x * xd, x * yy, x * yd, yy * xd, yy * yd])
            ax = -pr.alpha * x + pr.beta * yd - 2 * pr.mu1 * xd + np.dot(a, mono)
            ay = -pr.alpha * yy - pr.beta * xd - 2 * pr.mu2 * yd + np.dot(b, mono)
            dy[2] = w * w * ax
            dy[3] = w * w * ay + exc
            return dy
        rho = np.hypot(x, yy)
        phi = np.arctan2(yy, x)
        rho_dot = (x * u + yy * v) / rho
        phi_dot = (x * v - yy * u) / rho**2
        f = film_forces_polar(rho, rho_dot, phi_dot, omega=speed, C=pr.C * w,
                              squeeze_law=pr.squeeze_law, tangential_squeeze=pr.tangential_squeeze)
        fx = f.P_r * np.cos(phi) - f.P_tau * np.sin(phi)
        fy = f.P_r * np.sin(phi) + f.P_tau * np.cos(phi)
        ex, ey = x - self._eq.x0, yy - self._eq.y0
        if code == CODE_SOFT:
            mx = -pr.gamma * w * u - pr.lam * w * w * ex
            my = -pr.gamma * w * v - pr.lam * w * w * ey
        else:
            zx, zy = y[4], y[5]
            d = pr.delta
            mx = -pr.gamma * w * u - pr.lam * w * w * (d * ex + (1 - d) * zx)
            my = -pr.gamma * w * v - pr.lam * w * w * (d * ey + (1 - d) * zy)
            for k, (vel, z) in enumerate(((u, zx), (v, zy))):
                g = pr.gamma_BW + pr.beta_BW * np.sign(vel) * np.sign(z)
                dy[4 + k] = (pr.k_z - g * abs(z) ** pr.n_BW) * vel
        dy[2] = fx + mx
        dy[3] = fy + my + pr.Q0 * w * w + exc
        return dy

    def dimensionless_groups(self, speed: float | None = None) -> dict[str, float]:
        """The deck's groups C, λ, γ, Q0, Q, Ω at ``speed`` (physical constants held fixed)."""
        pr = self.params
        s = self.nominal_speed if speed is None else float(speed)
        r = pr.omega / s
        return {"C": pr.C * r, "lam": pr.lam * r * r, "gamma": pr.gamma * r,
                "Q0": pr.Q0 * r * r, "Q": pr.Q * r * r, "Omega": pr.Omega * r}

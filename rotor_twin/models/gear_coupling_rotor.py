"""Brommundt (2004): 2-DOF rotor with a gear coupling, self-excited by tooth friction.

E. Brommundt, "High-Order Sub-Harmonic Synchronisation in a Rotor System with a Gear Coupling",
Technische Mechanik 24 (2004) 242-253.

A rigid massless shaft 1 (turbine disk ``dk`` with eccentricity ``e_U``) runs in a rigid bearing A
and a spring-dashpot suspended bearing B, and drives shaft 2 (rigid bearing C) through a crowned
gear coupling ``gc``. The Coulomb friction on the sliding coupling teeth, regularised by
``tanh(v/v*)``, acts like rotating damping and self-excites a forward whirl near the second
natural frequency; the unbalance adds forcing at the rotation speed Ω, and the two interact on a
2-torus (quasi-periodic motion or m:n frequency locking). Equation of motion (1), in SI::

    m x'' + d_x x' + Ω (J_p/l2²) y' + k_x (x - a_x) + (M_F/l2) tanh(v/v*) (x' + Ω y)/v
        = e_U m_u Ω² cos Φ
    m y'' + d_y y' - Ω (J_p/l2²) x' + k_y (y - a_y) + (M_F/l2) tanh(v/v*) (y' - Ω x)/v
        = e_U m_u Ω² sin Φ - W
    v² = (x' + Ω y)² + (y' - Ω x)²,        Φ' = Ω

with (x, y) the displacement of bearing B (x horizontal, y vertical up), the derived constants of
eq. (A.1) (computed in :class:`GearCouplingParams`) and the misalignment parameter of eq. (8),
``m_a W = W - a_y k_y``. The state is ``(x, y, x', y', Φ)`` in SI (m, m/s, rad); Φ is integrated
so that speed ramps keep a continuous phase (for constant Ω it equals Ω t as in the paper).
Reconstructions of the garbled formulas are documented in ``docs/models/gear_coupling_rotor.md``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from typing import Literal

import numpy as np
from numba import njit

from rotor_twin.parameters import param
from rotor_twin.integrate.errors import ShootingError
from rotor_twin.integrate.shooting import (Branch, PeriodicOrbit, continue_forced, shoot_autonomous,
                                           shoot_forced)
from rotor_twin.models.base import (Block, Channel, DivergenceError, DrivetrainModel, Shaft)
# the block kernel of advance(), and the indices of the packed parameter vector p (see
# GearCouplingParams.packed), whose layout is defined once, in the kernel's module
from rotor_twin.models.gear_coupling_kernel import (_AF, _AX, _AY, _CS, _DX, _DY, _EU, _F0, _G,
                                                    _HM, _KX, _KY, _M, _MU, _NP, _VS, _W,
                                                    gc_benettin, gc_rk4_block)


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
                         doc="rotation speed (the speed parameter); default 0.5 Omega_N = 1021 rad/s")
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
                         "is used near sticking, see gc_hcap)")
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

    def packed(self) -> np.ndarray:
        """The parameter vector p of the compiled right-hand side."""
        p = np.empty(_NP)
        p[_M], p[_MU], p[_EU] = self.m, self.m_u, self.e_U
        p[_DX], p[_DY], p[_G] = self.d_x, self.d_y, self.G
        p[_KX], p[_KY], p[_AX], p[_AY] = self.k_x, self.k_y, self.a_x, self.a_y
        p[_W], p[_F0], p[_VS] = self.W, self.M_F / self.l2, self.v_star
        p[_AF] = (self.l3 + self.l4) / (self.l2 * self.l4)  # misalignment angle per metre at B
        p[_HM] = self.h_max
        p[_CS] = self.h_cap
        return p


# ------------------------------------------------------------------------- compiled kernels


@njit(cache=True)
def _friction_gain(v, vs):  # pragma: no cover
    """tanh(v/v*)/v with its v -> 0 limit 1/v*."""
    z = v / vs
    if z < 1e-4:
        return (1.0 - z * z / 3.0) / vs
    return math.tanh(z) / v


@njit(cache=True)
def gc_rhs(t, y, s, p, dy):  # pragma: no cover
    """Eq. (1) as a first-order system, state (x, y, x', y', Φ), speed s = Ω."""
    x, yy, xd, yd, phi = y[0], y[1], y[2], y[3], y[4]
    w1 = xd + s * yy
    w2 = yd - s * x
    v = math.sqrt(w1 * w1 + w2 * w2)
    c = p[_F0] * _friction_gain(v, p[_VS])
    fu = p[_EU] * p[_MU] * s * s
    inv_m = 1.0 / p[_M]
    dy[0] = xd
    dy[1] = yd
    dy[2] = (fu * math.cos(phi) - p[_DX] * xd - s * p[_G] * yd - p[_KX] * (x - p[_AX])
             - c * w1) * inv_m
    dy[3] = (fu * math.sin(phi) - p[_W] - p[_DY] * yd + s * p[_G] * xd - p[_KY] * (yy - p[_AY])
             - c * w2) * inv_m
    dy[4] = s


@njit(cache=True)
def gc_jac(t, y, s, p, J):  # pragma: no cover
    """Analytic Jacobian ∂f/∂(x, y, x', y', Φ) of eq. (1) (structure of eqs. (12), (20))."""
    x, yy, xd, yd, phi = y[0], y[1], y[2], y[3], y[4]
    w1 = xd + s * yy
    w2 = yd - s * x
    v = math.sqrt(w1 * w1 + w2 * w2)
    vs = p[_VS]
    z = v / vs
    F0 = p[_F0]
    if z < 1e-3:
        gain = (1.0 - z * z / 3.0) / vs
        dgain = (-2.0 / 3.0 + 8.0 * z * z / 15.0) / (vs * vs * vs)  # g'(v)/v
    else:
        th = math.tanh(z)
        gain = th / v
        dgain = (1.0 - th * th) / (vs * v * v) - th / (v * v * v)
    # J_w = ∂F_f/∂w = F0 (g I + (g'/v) w wᵀ)
    a11 = F0 * (gain + dgain * w1 * w1)
    a12 = F0 * dgain * w1 * w2
    a22 = F0 * (gain + dgain * w2 * w2)
    inv_m = 1.0 / p[_M]
    fu = p[_EU] * p[_MU] * s * s
    for i in range(5):
        for j in range(5):
            J[i, j] = 0.0
    J[0, 2] = 1.0
    J[1, 3] = 1.0
    # ∂w/∂(x, y, x', y') = [[0, Ω, 1, 0], [-Ω, 0, 0, 1]]
    J[2, 0] = (-p[_KX] + a12 * s) * inv_m
    J[2, 1] = (-a11 * s) * inv_m
    J[2, 2] = (-p[_DX] - a11) * inv_m
    J[2, 3] = (-s * p[_G] - a12) * inv_m
    J[2, 4] = -fu * math.sin(phi) * inv_m
    J[3, 0] = (a22 * s) * inv_m
    J[3, 1] = (-p[_KY] - a12 * s) * inv_m
    J[3, 2] = (s * p[_G] - a12) * inv_m
    J[3, 3] = (-p[_DY] - a22) * inv_m
    J[3, 4] = fu * math.cos(phi) * inv_m


@njit(cache=True)
def gc_hcap(t, y, s, p, dy):  # pragma: no cover
    """Largest stable RK4 step at state y: 2/λ_loc of the friction (for ``rk4_block_capped``).

    Inlined in :func:`~rotor_twin.models.gear_coupling_kernel.gc_rk4_block` (the integrator of
    :meth:`GearCouplingRotor.advance`, which skips it where the slip velocity is so far above
    sticking that the cap exceeds 2 h_max); this first-class form is the reference the kernel is
    tested against (same steps, bit for bit).

    The friction Jacobian J_w = F0 (g I + (g'/v) w wᵀ) has the rates F0 tanh(z)/(m v)
    across and F0 sech²(z)/(m v*) along w (z = v/v*), both ≤ F0/(m v*). They are evaluated at
    the pessimistic v_eff = v - |dw/dt| h_max, so that a step cannot run into sticking unseen.
    """
    w1 = y[2] + s * y[1]
    w2 = y[3] - s * y[0]
    v = math.sqrt(w1 * w1 + w2 * w2)
    a1 = dy[2] + s * dy[1]
    a2 = dy[3] - s * dy[0]
    v_eff = v - math.sqrt(a1 * a1 + a2 * a2) * p[_HM]
    if v_eff < 0.0:
        v_eff = 0.0
    vs = p[_VS]
    z = v_eff / vs
    th = math.tanh(z)
    lam_par = (1.0 - th * th) / vs
    lam_perp = _friction_gain(v_eff, vs)
    lam = p[_F0] * max(lam_par, lam_perp) / p[_M] + max(p[_DX], p[_DY]) / p[_M]
    return p[_CS] / lam


N_OUT = 13


@njit(cache=True)
def gc_out(t, y, s, p, row):  # pragma: no cover
    """One output row in SI (see GearCouplingRotor.channels)."""
    x, yy, xd, yd = y[0], y[1], y[2], y[3]
    w1 = xd + s * yy
    w2 = yd - s * x
    v = math.sqrt(w1 * w1 + w2 * w2)
    c = p[_F0] * _friction_gain(v, p[_VS])
    row[0] = x
    row[1] = yy
    row[2] = xd
    row[3] = yd
    row[4] = -p[_KX] * (x - p[_AX]) - p[_DX] * xd
    row[5] = -p[_KY] * (yy - p[_AY]) - p[_DY] * yd
    row[6] = -c * w1
    row[7] = -c * w2
    row[8] = v
    row[9] = y[4]
    row[10] = s
    row[11] = c * v * v  # friction power |F_f| v
    row[12] = math.sqrt(x * x + yy * yy) * p[_AF]  # coupling misalignment angle


# ------------------------------------------------------------------------------------ model


@dataclass
class StationarySolution:
    """The stationary displacement u0 of eqs. (10), (11) and its linear stability (eq. 12)."""

    x0: float
    y0: float
    rho: float
    gamma: float
    eigenvalues: np.ndarray
    sigma_max: float

    @property
    def stable(self) -> bool:
        """True when every eigenvalue of eq. (12) has a negative real part."""
        return self.sigma_max < 0.0


@dataclass
class LinearModes:
    """Eigenvalues λ_k [1/s] and eigenvectors u_k (dominant component 1) of eq. (5), (6)."""

    eigenvalues: np.ndarray
    eigenvectors: np.ndarray


# ------------------------------------------------------------------ periodic orbits (Sect. 3-4)


@dataclass
class TongueTip:
    """Tip Ω0 of an m:n Arnold tongue, eq. (29): ω_S(Ω0) = (m/n) Ω0 on the autonomous cycle."""

    m: int
    n: int
    Omega0: float
    omega0: float
    orbit: PeriodicOrbit = field(repr=False)


@dataclass
class LockingInterval:
    """Locking region L(m,n) of the n-revolution sub-harmonic, eq. (21): lower < Ω < upper."""

    m: int
    n: int
    lower: float
    upper: float
    lower_step: float
    upper_step: float
    inside: PeriodicOrbit = field(repr=False)
    branches: tuple[Branch, Branch] = field(repr=False)


class _Orbits:
    """Mixin: shooting, Floquet multipliers and locking intervals of Sects. 3.2, 4.2, 4.3."""

    params: GearCouplingParams
    _p: np.ndarray

    def _p_with(self, e_U: float | None = None) -> np.ndarray:
        p = self._p.copy()
        if e_U is not None:
            p[_EU] = e_U
        return p

    def shooting_step(self) -> float:
        """Fixed RK4 step [s] of the shooting integrations: h_stiff = h_cap/λ_stiff (stable).

        The Sect. 4 orbits pass through sticking (v < v*) every cycle, so the variational
        equation needs the stiff step throughout; halving it moves the L(4,5) borders by
        < 1e-6 Ω_N (see the tests).
        """
        return self.params.h_cap / self.params.lambda_stiff

    def simulate_strobe(self, state: np.ndarray, speed: float, n_rev: int,
                        per_rev: int = 64, e_U: float | None = None,
                        align: bool = True) -> np.ndarray:
        """States at Φ = 2πk for the next n_rev revolutions (stroboscopic / Poincaré samples).

        With ``align`` the state is first integrated to the next Φ ≡ 0 (mod 2π) and Φ is
        reduced to [0, 2π) (so the samples are at the phase of :meth:`locked_orbit`). Uses the
        stability-capped RK4 of :meth:`advance` with ``per_rev`` output intervals per
        revolution (only the last of each is kept); ``state`` is advanced in place.
        """
        p = self._p_with(e_U)
        s = float(speed)
        y = np.array(state, dtype=np.float64)
        Y = np.empty((per_rev, N_OUT))
        if align:
            rem = (-y[4]) % (2.0 * math.pi)
            if rem > 1e-9:
                good, _ = gc_rk4_block(y, 0.0, rem / s, 1, self.params.h_max, p, s, s, Y, 1e12,
                                       True)
                if good < 1:
                    raise DivergenceError(GearCouplingRotor.name, 0.0, "strobe alignment")
            y[4] -= 2.0 * math.pi * round(y[4] / (2.0 * math.pi))
        dt = 2.0 * math.pi / s / per_rev
        out = np.empty((n_rev, 5))
        for k in range(n_rev):
            good, _ = gc_rk4_block(y, 0.0, dt, per_rev, self.params.h_max, p, s, s, Y, 1e12,
                                   True)
            if good < per_rev or not np.all(np.isfinite(y)):
                raise DivergenceError(GearCouplingRotor.name, 0.0, "strobe integration")
            out[k] = y
        state[:] = y
        return out

    def self_excited_cycle(self, speed: float | None = None, guess: PeriodicOrbit | None = None,
                           settle: float = 0.8, tol: float = 1e-10) -> PeriodicOrbit:
        """The limit cycle p(t) of the balanced system (9) (e_U = 0), eqs. (13), (14).

        Without ``guess``: simulate ``settle`` seconds from the stationary solution displaced by
        4 e_R in x (about the cycle amplitude: from small kicks the motion can end on a
        coexisting small, partly sticking cycle, e.g. at 0.46 Ω_N with ω = 1.17 ω_R),
        take the period from the upward zero crossings of y' and the phase condition
        y'(0) = ẏ at the last crossing (as eq. (29)); then Newton shooting
        (:func:`~rotor_twin.integrate.shooting.shoot_autonomous`) with RK4 step
        :meth:`shooting_step`. With ``guess`` (a neighbouring cycle) the shooting starts there.
        The result's ``frequency`` is ω_S [rad/s], its multipliers the one-period Floquet
        multipliers (one is the trivial 1).
        """
        s = float(self.nominal_speed if speed is None else speed)
        p = self._p_with(0.0)
        if guess is None:
            st = self.stationary(s)
            y = np.array([st.x0 + 4.0 * self.params.e_R, st.y0,
                          0.0, 0.0, 0.0])
            dt = 1e-5
            n = int(settle / dt)
            Y = np.empty((n, N_OUT))
            good, _ = gc_rk4_block(y, 0.0, dt, n, self.params.h_max, p, s, s, Y, 1e12, True)
            if good < n:
                raise DivergenceError(GearCouplingRotor.name, good * dt, "settling for cycle")
            vy = Y[n // 2:, 3]
            up = np.where((vy[:-1] < 0) & (vy[1:] >= 0))[0]
            if up.size < 4:
                raise ShootingError("self_excited_cycle: no oscillation after settling "
                                    "(the stationary solution may be stable at this speed)")
            T = float(np.mean(np.diff(up))) * dt
            i = n // 2 + up[-1] + 1
            y0 = np.array([Y[i, 0], Y[i, 1], Y[i, 2], Y[i, 3], 0.0])
        else:
            T, y0 = guess.period, guess.y0.copy()
        n_steps = int(math.ceil(T / self.shooting_step()))
        return shoot_autonomous(gc_rhs, gc_jac, y0, p, s, T, n_steps, phase_index=3,
                                free=(0, 1, 2, 3), tol=tol)

    def tongue_tip(self, m: int, n: int, bracket: tuple[float, float],
                   tol: float = 1e-9) -> TongueTip:
        """Speed Ω0 where the self-excited frequency meets (m/n) Ω, eq. (29), Remark 2.

        Solves g(Ω) = ω_S(Ω) - (m/n) Ω = 0 by the secant method from the two speeds of
        ``bracket`` (rad/s), each ω_S from :meth:`self_excited_cycle` warm-started at the
        previous cycle (equivalent to the paper's 5-unknown modified shooting). ``tol`` is the
        relative speed tolerance.
        """
        if m <= 0 or n <= 0:
            raise ValueError(f"m, n: must be positive integers (got {m}, {n})")
        r = m / n
        b, a = sorted(map(float, bracket))  # start at the upper speed (large-cycle basin)
        oa = self.self_excited_cycle(a)
        ob = self.self_excited_cycle(b, guess=oa)  # warm start: stay on the same cycle
        ga, gb = oa.frequency - r * a, ob.frequency - r * b
        for _ in range(30):
            if gb == ga:
                break
            c = b - gb * (b - a) / (gb - ga)
            oc = self.self_excited_cycle(c, guess=ob)
            a, ga, oa = b, gb, ob
            b, gb, ob = c, oc.frequency - r * c, oc
            if abs(b - a) < tol * abs(b):
                break
        return TongueTip(m=m, n=n, Omega0=b, omega0=ob.frequency, orbit=ob)

    def locked_orbit(self, n_rev: int, speed: float | None = None,
                     guess: np.ndarray | None = None, settle_rev: int = 300,
                     tol: float = 1e-10, h: float | None = None) -> PeriodicOrbit:
        """The n_rev-revolution sub-harmonic q(t; m, n_rev) of the forced system, eq. (19).

        Periodicity v(0) = v(2π n_rev/Ω) with Φ(0) = 0 fixed (stroboscopic phase), solved by
        :func:`~rotor_twin.integrate.shooting.shoot_forced` with the variational equation (20).
        Without ``guess`` the start is the stroboscopic state after ``settle_rev`` revolutions
        from :meth:`initial_state` (the orbit must be attracting, i.e. Ω inside L(m,n)).
        """
        s = float(self.nominal_speed if speed is None else speed)
        if guess is None:
            y = self.initial_state()
            pts = self.simulate_strobe(y, s, settle_rev)
            guess = pts[-1].copy()
        y0 = np.array(guess, dtype=float)
        y0[4] = 0.0
        T = n_rev * 2.0 * math.pi / s
        n_steps = int(math.ceil(T / (h or self.shooting_step())))
        return shoot_forced(gc_rhs, gc_jac, y0, self._p, s, T, n_steps, free=(0, 1, 2, 3),
                            tol=tol)

    def locking_interval(self, m: int, n: int, speed_inside: float, step: float,
                         min_step: float, guess: np.ndarray | None = None,
                         h: float | None = None) -> LockingInterval:
        """Borders of the locking region L(m,n), eq. (21), by continuation to both folds.

        From the locked n-revolution orbit at ``speed_inside``, :func:`continue_forced` traces
        the stable branch down and up in Ω with steps ``step`` (halved on failure) until the
        step is below ``min_step`` [rad/s]: the last converged speeds bracket the folds, where
        the largest multiplier reaches 1 (Fig. 10). Checks that the orbit has m self-excited
        cycles per n revolutions is left to the caller (rotation number of the strobe points).
        """
        h = h or self.shooting_step()
        inside = self.locked_orbit(n, speed_inside, guess, h=h)
        if not inside.stable:
            raise ShootingError(f"locking_interval: the orbit at {speed_inside:g} rad/s is "
                                f"unstable (max|mu| = {inside.max_multiplier:.3g})")
        branches = []
        for stop in (0.9 * speed_inside, 1.1 * speed_inside):
            branches.append(continue_forced(
                gc_rhs, gc_jac, inside, self._p, lambda s_: n * 2.0 * math.pi / s_, step, stop,
                h, min_step, free=(0, 1, 2, 3)))
        lo, up = branches
        return LockingInterval(m=m, n=n, lower=lo.border, upper=up.border,
                               lower_step=lo.last_step, upper_step=up.last_step, inside=inside,
                               branches=(lo, up))


class GearCouplingRotor(_Orbits, DrivetrainModel):
    """Brommundt (2004) gear-coupling rotor, eq. (1); state (x, y, x', y', Φ) in SI."""

    name = "gear_coupling_rotor"
    paper = ("E. Brommundt, High-Order Sub-Harmonic Synchronisation in a Rotor System with a "
             "Gear Coupling, Technische Mechanik 24 (2004) 242-253")
    params_type = GearCouplingParams
    speed_parameter = "Omega"
    speed_unit = "rad/s"

    def __init__(self, params: GearCouplingParams | None = None) -> None:
        super().__init__(params if params is not None else GearCouplingParams())
        self.params: GearCouplingParams
        self.params.validate()
        self._p = self.params.packed()
        self.last_steps = 0

    # --------------------------------------------------------------------------- contract
    @property
    def channels(self) -> tuple[Channel, ...]:
        """x_B, y_B, vx_B, vy_B, Fx_B, Fy_B, Fx_f, Fy_f, v_slip, theta_rotor, Omega_rotor, P_f, alpha_gc."""
        return (
            Channel("x_B", "m", "position", "bearing_B_x", "horizontal displacement of bearing B"),
            Channel("y_B", "m", "position", "bearing_B_y", "vertical displacement of bearing B"),
            Channel("vx_B", "m/s", "velocity", "bearing_B_x", "horizontal velocity of B"),
            Channel("vy_B", "m/s", "velocity", "bearing_B_y", "vertical velocity of B"),
            Channel("Fx_B", "N", "effort", "bearing_B_x",
                    "suspension force on the rotor at B, -k_x (x - a_x) - d_x x'"),
            Channel("Fy_B", "N", "effort", "bearing_B_y",
                    "suspension force on the rotor at B, -k_y (y - a_y) - d_y y'"),
            Channel("Fx_f", "N", "other", "",
                    "coupling friction force on the rotor, referred to B, x"),
            Channel("Fy_f", "N", "other", "",
                    "coupling friction force on the rotor, referred to B, y"),
            Channel("v_slip", "m/s", "other", "",
                    "v of eq. (1): velocity of B relative to the co-rotating frame"),
            Channel("theta_rotor", "rad", "angle", "rotor", "shaft angle Φ (unwrapped)"),
            Channel("Omega_rotor", "rad/s", "speed", "rotor", "shaft speed Ω"),
            Channel("P_f", "W", "other", "", "friction power in the coupling |F_f| v"),
            Channel("alpha_gc", "rad", "other", "",
                    "coupling misalignment angle |u| (l3 + l4)/(l2 l4)"),
        )

    @property
    def shafts(self) -> tuple[Shaft, ...]:
        """One keyphasor: the rotor (shaft 1 and 2 turn together)."""
        return (Shaft("rotor", "theta_rotor", "Omega_rotor"),)

    @property
    def h_stiff(self) -> float:
        """RK4 step [s] that is stable while the coupling sticks: 2/λ_stiff (≈ 5.4 µs nominal)."""
        return self.params.h_cap / self.params.lambda_stiff

    def initial_state(self) -> np.ndarray:
        """The stationary solution (10), (11) at the nominal Ω, offset by ``delta0`` in x."""
        st = self.stationary(self.nominal_speed)
        return np.array([st.x0 + self.params.delta0, st.y0, 0.0, 0.0, 0.0])

    def advance(self, state: np.ndarray, t0: float, n_samples: int, dt: float,
                speed0: float, speed1: float) -> Block:
        """Integrate one block: one call of the compiled, stability-capped RK4.

        The kernel is :func:`~rotor_twin.models.gear_coupling_kernel.gc_rk4_block`, this
        model's own RK4 with the state and stages in registers (bit-identical to the shared
        ``rk4_block_capped(gc_rhs, gc_out, gc_hcap, ...)``, about 2x faster, numba-cached).

        Step choice (measured, see the model doc): the accuracy step ``h_max`` (default 25 µs:
        Ω h ≤ 0.05 at Ω_N, ω_S h ≈ 0.02; halving it changes a 1 s trajectory by < 1e-6 e_R on
        the limit cycle) while the coupling slides, capped step by step by :func:`gc_hcap`
        = 2/λ_loc where the tanh friction gets stiff. Near sticking (v ≲ v*) the rotating-frame
        velocity decays at λ_stiff = (M_F/l2)/(m v*) ≈ 3.7e5 1/s, and RK4 needs h λ < 2.78, so
        the step drops to :attr:`h_stiff` ≈ 5.4 µs only during those phases (the Sect. 4 orbits
        touch v < v* briefly every cycle; the self-excited cycle never does, v ≥ 300 v*).
        ``last_steps`` holds the number of RK4 steps of the last block.

        The unbalance force uses Ω² only (the paper's Ω is constant; the tangential term
        e_U m_u Ω' is neglected during ramps, it is < 1e-3 of Ω² for any realistic run-up).
        """
        if state.shape != (5,):
            raise ValueError(f"state: must have shape (5,) (got {state.shape})")
        if n_samples < 1 or not dt > 0:
            raise ValueError(f"n_samples, dt: must be >= 1 and > 0 (got {n_samples}, {dt})")
        Y = np.empty((n_samples, N_OUT))
        y = np.array(state, dtype=np.float64)
        good, steps = gc_rk4_block(y, float(t0), float(dt), int(n_samples), self.params.h_max,
                                   self._p, float(speed0), float(speed1), Y, 1e12, True)
        self.last_steps = int(steps)
        t = t0 + dt * np.arange(1, n_samples + 1)
        if good < n_samples:
            raise DivergenceError(self.name, float(t[good]), "non-finite state")
        big = (np.abs(Y[:, 0]) > self.params.x_max) | (np.abs(Y[:, 1]) > self.params.x_max)
        if big.any():
            i = int(np.argmax(big))
            raise DivergenceError(self.name, float(t[i]),
                                  f"|u_B| > x_max = {self.params.x_max:g} m")
        state[:] = y
        return Block(t=t, y=Y)

    def base_frequencies(self, speed: float | None = None) -> dict[str, float]:
        """f_rotor = Ω/2π [Hz]."""
        s = self.nominal_speed if speed is None else speed
        return {"f_rotor": s / (2.0 * math.pi)}

    def natural_frequencies(self) -> dict[str, float]:
        """Damped natural frequencies [Hz] of the linear system (M_F = 0, eq. 6) at nominal Ω.

        ``f_1`` is mode 1 (x-dominant, backward whirl), ``f_2`` mode 2 (y-dominant, forward
        whirl; the self-excited cycle runs close to it).
        """
        lam = self.linear_modes(self.nominal_speed).eigenvalues
        return {"f_1": float(lam[0].imag / (2 * math.pi)), "f_2": float(lam[1].imag / (2 * math.pi))}

    def lyapunov(self, state: np.ndarray, t0: float, duration: float, speed: float,
                 discard: float = 0.2) -> float:
        """Largest Lyapunov exponent [1/s] by Benettin with the analytic Jacobian ``gc_jac``.

        State and one tangent vector are integrated with RK4 at the fixed step :attr:`h_stiff`
        (the tangent dynamics are as stiff as the flow near sticking), renormalised every 20
        steps. The tangent vector starts as (1, 1, Ω, Ω, 0) (velocity components scaled by Ω,
        zero Φ-component: the neutral phase direction of the forced system is excluded). The
        growth over the first ``discard`` fraction of ``duration`` (while the vector aligns
        with the leading Floquet/Lyapunov direction) is removed: the accumulated log-growth at
        the discard point (a multiple of 20 steps) is subtracted from the one at the end (the
        log-growth is additive). On a limit cycle or torus the estimate tends to 0 like
        1/duration; take ``duration`` ≥ 50 periods of the slowest motion (≥ 1 s).
        ``state`` is advanced by ``duration``.

        The integrator is :func:`~rotor_twin.models.gear_coupling_kernel.gc_benettin`, this
        model's own Benettin kernel (state, tangent vector and stages in registers, J·v
        inlined, numba-cached), which returns both log-growths from one pass. It is bit-identical
        to the shared ``rk4.benettin(gc_rhs, gc_jac, ...)`` run for the discard span and again
        for the whole span, as this method did before (``tests/test_gear_coupling_benettin.py``).
        """
        if not duration > 0:
            raise ValueError(f"duration: must be > 0 (got {duration})")
        if not 0.0 <= discard < 1.0:
            raise ValueError(f"discard: must be in [0, 1) (got {discard})")
        h = self.h_stiff
        n = max(40, 20 * int(math.ceil(duration / h / 20)))
        h = duration / n
        n1 = 20 * int(discard * n / 20)
        s = float(speed)
        v0 = np.array([1.0, 1.0, max(s, 1.0), max(s, 1.0), 0.0])
        y = np.array(state, dtype=np.float64)
        acc1, acc, fail = gc_benettin(y, h, n, n1, 20, self._p, s, v0)
        if fail >= 0:
            raise DivergenceError(self.name, t0 + fail * h, "tangent dynamics diverged")
        if not np.all(np.isfinite(y)):
            raise DivergenceError(self.name, t0 + duration, "tangent dynamics diverged")
        lam = acc / (n * h)
        lam1 = acc1 / (n1 * h) if n1 > 0 else 0.0
        state[:] = y
        return float((lam * n - lam1 * n1) / (n - n1))

    # --------------------------------------------------------------------- paper analyses
    def rhs_numpy(self, t: float, y: np.ndarray, speed: float | None = None) -> np.ndarray:
        """Pure-numpy eq. (1) (reference for benchmarks against ``solve_ivp``; accepts (5, k))."""
        P = self.params
        s = self.nominal_speed if speed is None else speed
        y = np.asarray(y, dtype=float)
        x, yy, xd, yd, phi = y[0], y[1], y[2], y[3], y[4]
        w1 = xd + s * yy
        w2 = yd - s * x
        v = np.hypot(w1, w2)
        z = v / P.v_star
        with np.errstate(invalid="ignore", divide="ignore"):
            gain = np.where(z < 1e-4, (1.0 - z * z / 3.0) / P.v_star, np.tanh(z) / v)
        c = P.M_F / P.l2 * gain
        fu = P.e_U * P.m_u * s * s
        ddx = (fu * np.cos(phi) - P.d_x * xd - s * P.G * yd - P.k_x * (x - P.a_x) - c * w1) / P.m
        ddy = (fu * np.sin(phi) - P.W - P.d_y * yd + s * P.G * xd - P.k_y * (yy - P.a_y)
               - c * w2) / P.m
        return np.stack([xd, yd, ddx, ddy, np.full_like(xd, s)])

    def jacobian(self, y: np.ndarray, speed: float | None = None, t: float = 0.0) -> np.ndarray:
        """The 5x5 Jacobian of eq. (1) at state ``y`` (the compiled ``gc_jac``)."""
        s = self.nominal_speed if speed is None else speed
        J = np.empty((5, 5))
        gc_jac(t, np.asarray(y, dtype=float), float(s), self._p, J)
        return J

    def linear_modes(self, speed: float | None = None) -> LinearModes:
        """Eigen-solutions of the linear system (M_F = 0), eqs. (5), (6).

        Returns the two eigenvalues with positive imaginary part, mode 1 (smaller |Im|, the
        backward x-mode) first, and the eigenvectors u = (x, y) normalised so that the dominant
        component equals 1, as printed in (6).
        """
        P = self.params
        s = self.nominal_speed if speed is None else speed
        Mi = 1.0 / P.m
        C = np.array([[P.d_x, s * P.G], [-s * P.G, P.d_y]])
        K = np.diag([P.k_x, P.k_y])
        A = np.zeros((4, 4))
        A[0:2, 2:4] = np.eye(2)
        A[2:4, 0:2] = -Mi * K
        A[2:4, 2:4] = -Mi * C
        lam, vec = np.linalg.eig(A)
        keep = np.where(lam.imag > 0)[0]
        keep = keep[np.argsort(lam[keep].imag)]
        vals = lam[keep]
        vecs = []
        for k in keep:
            u = vec[0:2, k]
            u = u / u[np.argmax(np.abs(u))]
            vecs.append(u)
        return LinearModes(eigenvalues=vals, eigenvectors=np.array(vecs))

    def stationary(self, speed: float | None = None) -> StationarySolution:
        """Stationary displacement u0 = (ρ cos γ, -ρ sin γ) of eqs. (10), (11) and its stability.

        Solves (k_x k_y ρ² + F²)/sqrt(k_x² ρ² + F²) = m_a W with F = (M_F/l2) tanh(Ωρ/v*)
        (the square root of eq. (11)₁) by bracketing; tan γ = k_x ρ / F. Valid for e_U = 0
        (the unbalance is ignored) and a_x = 0; for a_x ≠ 0 the two static equations are solved
        by Newton from that start. The stability follows from the eigenvalues of the Jacobian
        (eq. 12) at u0; ``sigma_max`` is the largest real part [1/s] (Fig. 5b).
        """
        from scipy.optimize import brentq, fsolve

        P = self.params
        s = self.nominal_speed if speed is None else speed
        F0, vs = P.M_F / P.l2, P.v_star
        load = P.m_a * P.W
        sign = 1.0 if load >= 0 else -1.0
        L = abs(load)
        if L == 0.0:
            x0 = y0 = rho = gamma = 0.0
        else:
            def g(r: float) -> float:
                F = F0 * math.tanh(s * r / vs) if s > 0 else 0.0
                return (P.k_x * P.k_y * r * r + F * F) / math.sqrt(P.k_x ** 2 * r * r + F * F) - L

            hi = 2.0 * L / min(P.k_x, P.k_y) + 1e-12
            rho = brentq(g, 1e-30, hi, xtol=1e-30, rtol=1e-14, maxiter=500)
            F = F0 * math.tanh(s * rho / vs) if s > 0 else 0.0
            gamma = math.atan2(P.k_x * rho, F)
            x0, y0 = sign * rho * math.cos(gamma), -sign * rho * math.sin(gamma)
        if P.a_x != 0.0:
            def res(u: np.ndarray) -> np.ndarray:
                yv = np.array([u[0], u[1], 0.0, 0.0, 0.0])
                p = self._p.copy()
                p[_EU] = 0.0
                d = np.empty(5)
                gc_rhs(0.0, yv, float(s), p, d)
                return d[2:4] * P.m

            sol = fsolve(res, np.array([x0 + P.a_x, y0]), xtol=1e-14)
            x0, y0 = float(sol[0]), float(sol[1])
            rho, gamma = math.hypot(x0, y0), math.atan2(-y0, x0)
        p = self._p.copy()
        p[_EU] = 0.0
        J = np.empty((5, 5))
        gc_jac(0.0, np.array([x0, y0, 0.0, 0.0, 0.0]), float(s), p, J)
        ev = np.linalg.eigvals(J[:4, :4])
        return StationarySolution(x0=x0, y0=y0, rho=rho, gamma=gamma, eigenvalues=ev,
                                  sigma_max=float(ev.real.max()))


def rotation_number(points: np.ndarray, weighted: bool = True) -> float:
    """Rotation number in [0, 1) of stroboscopic points on an invariant curve (x, y columns).

    The angle of each point about the centroid of the cloud advances by 2π ρ per revolution
    (mod 2π) when the curve is traversed in the positive sense, as the forward-whirling cycle
    of this model does; the increments are taken in [0, 2π) and averaged. ``weighted`` uses the
    smooth weight exp(-1/(u(1-u))) over the record (weighted Birkhoff average, Das et al. 2017),
    which converges much faster than 1/N on a quasi-periodic torus (1e-7 with ~1000 points).
    Needs a curve that is star-shaped about its centroid (true for the Sect. 4 tori).
    """
    pts = np.asarray(points, dtype=float)
    if pts.ndim != 2 or pts.shape[0] < 3:
        raise ValueError(f"points: need an (N >= 3, 2+) array (got shape {pts.shape})")
    c = pts[:, :2].mean(axis=0)
    ang = np.arctan2(pts[:, 1] - c[1], pts[:, 0] - c[0])
    inc = np.mod(np.diff(ang), 2.0 * np.pi)
    if weighted:
        u = (np.arange(inc.size) + 0.5) / inc.size
        w = np.exp(-1.0 / (u * (1.0 - u)))
        return float(np.sum(w * inc) / np.sum(w) / (2.0 * np.pi))
    return float(np.mean(inc) / (2.0 * np.pi))


def param_names() -> list[str]:
    """Names of the scenario-settable parameters."""
    return [f.name for f in fields(GearCouplingParams)]

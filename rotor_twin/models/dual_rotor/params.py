"""Parameters of the dual-rotor-bearing-casing model (Chen, Hou et al. 2024).

The paper prints only λ = ω₂/ω₁ = 1.2, the clearances δ₀ swept (0–8 µm), the topology and the
speeds of its resonances (Sects. 2 and 4); every structural number is deferred to its Ref. [1]
(MSSP 185, 2023, 109805), which we do not have. All other values are *chosen* (say so in
``doc``) and calibrated so that the linear critical speeds sit at the paper's resonances, see
docs/models/dual_rotor.md.

Beside the table: the two packed forms of the model's numbers. :func:`pack` builds the flat
vector of :meth:`DualRotor.packed` (header slots ``H_*``, then the reduced matrices);
:func:`kernel_data` lays the same numbers out for the compiled kernels (:class:`KernelData`,
scalar slots ``S_*``, padded and transposed matrices, see :mod:`.equations`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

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
    D_LP: float = param(0.070, unit="m", source=_CH, lo=0.0, lo_open=True,
                        doc="LP shaft outer diameter")
    d_LP: float = param(0.050, unit="m", source=_CH, lo=0.0, doc="LP shaft inner diameter")
    D_HP: float = param(0.130, unit="m", source=_CH, lo=0.0, lo_open=True,
                        doc="HP shaft outer diameter")
    d_HP: float = param(0.110, unit="m", source=_CH, lo=0.0, doc="HP shaft inner diameter")
    E_casing: float = param(2.0e11, unit="Pa", source=_CH, lo=1e9, doc="casing Young's modulus")
    rho_casing: float = param(8000.0, unit="kg/m^3", source=_CH, lo=100.0, doc="casing density")
    D_ic: float = param(0.45, unit="m", source=_CH, lo=0.0, lo_open=True,
                        doc="inner casing diameter")
    t_ic: float = param(0.004, unit="m", source=_CH, lo=0.0, lo_open=True, doc="inner casing wall")
    D_oc: float = param(0.70, unit="m", source=_CH, lo=0.0, lo_open=True,
                        doc="outer casing diameter")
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
    m_hpc: float = param(5.0, unit="kg", source=_CH, lo=0.0,
                         doc="each of 6 HPC disks (nodes 22-27)")
    r_hpc: float = param(0.18, unit="m", source=_CH, lo=0.0, doc="HPC disk radius")
    m_hpt: float = param(12.0, unit="kg", source=_CH, lo=0.0,
                         doc="each of 2 HPT disks (nodes 33, 34)")
    r_hpt: float = param(0.22, unit="m", source=_CH, lo=0.0, doc="HPT disk radius")
    # ------------------------------------------------------------------ supports k_i, c_i
    k1: float = param(2.0e7, unit="N/m", symbol="k₁", source=_CH, lo=0.0, doc="S1 LP fan bearing")
    k2: float = param(1.0e7, unit="N/m", symbol="k₂", source=_CH, lo=0.0, doc="S2 LP #2 bearing")
    k3: float = param(1.0e7, unit="N/m", symbol="k₃", source=_CH, lo=0.0, doc="S3 HP front bearing")
    k4: float = param(5.0e6, unit="N/m", symbol="k₄", source=_CH, lo=0.0, doc="S4 LPT bearing")
    k5: float = param(5.0e7, unit="N/m", symbol="k₅", source=_CH, lo=0.0,
                      doc="S5 inner-outer casing front")
    k6: float = param(5.0e7, unit="N/m", symbol="k₆", source=_CH, lo=0.0,
                      doc="S6 inner-outer casing rear")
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

    @property
    def cage_ratio(self) -> float:
        """κ_c = ω_c/ω₁: ``"paper"`` (1 + λ)/2 (Sect. 4.4) or ``"kinematic"`` (r + λ R)/(r + R)."""
        if self.cage == "paper":
            return 0.5 * (1.0 + self.lam)
        return (self.r_in + self.lam * self.R_out) / (self.r_in + self.R_out)


# ---------------------------------------------------------------------- the flat vector
# Header slots of the flat parameter vector of :meth:`DualRotor.packed` (scalars, then the
# offsets of the reduced matrices that follow the header).
H_R, H_NB, H_CB, H_N, H_D0, H_LAM, H_CAGE, H_UL, H_PL, H_UH, H_PH, H_ACC, H_NLIN = range(13)
H_OK, H_OC, H_OGL, H_OGH, H_OFG, H_OULX, H_OULY, H_OUHX, H_OUHY, H_OT, H_OR = range(13, 24)
HEADER = 32
N_NONLIN_OUT = 8  # Fx_IS, Fy_IS, nc_IS, theta_LP, theta_HP, theta_cage, Omega_LP, Omega_HP


def pack(r: int, Nb: int, Cb: float, n_exp: float, delta0: float, lam: float, cage: float,
         U_LP: float, phi_LP: float, U_HP: float, phi_HP: float, K: np.ndarray, C: np.ndarray,
         GL: np.ndarray, GH: np.ndarray, fg: np.ndarray, uLx: np.ndarray, uLy: np.ndarray,
         uHx: np.ndarray, uHy: np.ndarray, T: np.ndarray, R: np.ndarray) -> np.ndarray:
    """The flat vector: header (slots ``H_*``), then K, C, G_L, G_H, Φᵀf_g, the four unit
    unbalance loads Φᵀe, T = BᵀΦ and the output rows R, each row-major at its offset slot.

    ``H_ACC`` (the angular acceleration of a block) is 0 here.
    """
    blocks = [K, C, GL, GH, fg, uLx, uLy, uHx, uHy, T, R]
    sizes = [b.size for b in blocks]
    p = np.zeros(HEADER + sum(sizes))
    p[H_R], p[H_NB], p[H_CB], p[H_N], p[H_D0] = r, Nb, Cb, n_exp, delta0
    p[H_LAM], p[H_CAGE] = lam, cage
    p[H_UL], p[H_PL], p[H_UH], p[H_PH] = U_LP, phi_LP, U_HP, phi_HP
    p[H_ACC] = 0.0
    p[H_NLIN] = R.shape[0]
    off = HEADER
    for slot, b in zip(range(H_OK, H_OR + 1), blocks):
        p[slot] = off
        p[off:off + b.size] = np.ascontiguousarray(b, dtype=np.float64).ravel()
        off += b.size
    return p


# ---------------------------------------------------------------------- the kernel layout
#: padding of the vectorised dimensions (one AVX2 vector is 4 doubles, the loop body 8)
PAD = 8
#: entries of x after q' (1, four unbalance components, two bearing terms, one zero pad)
N_FORCE = 8

# slots of the scalar vector ``KernelData.sc``
S_LAM, S_CAGE, S_UL, S_PL, S_UH, S_PH, S_CB, S_N, S_D0, S_NB, S_N15 = range(11)
N_SC = 11


def _pad(n: int, k: int) -> int:
    return -(-n // k) * k


@dataclass(frozen=True)
class KernelData:
    """The arrays the compiled kernels read (layout: :mod:`.equations`), built once per model."""

    sc: np.ndarray     # scalars (slots S_*)
    CT: np.ndarray     # (r, rp) Cᵀ
    GLT: np.ndarray    # (r, rp) G_Lᵀ
    GHT: np.ndarray    # (r, rp) G_Hᵀ
    M0: np.ndarray     # (2 rq + N_FORCE, rp) the stacked matrix Mᵀ with a zero D block
    Tm: np.ndarray     # (2, r) T = BᵀΦ
    ball: np.ndarray   # (2, N_b) cos, sin of the ball angles 2π j/N_b relative to the cage
    Rt: np.ndarray     # (2 rq, nlp) output rows, reordered, transposed
    i_q_end: int       # displacement columns update output slots [0, i_q_end)
    i_v_begin: int     # velocity columns update output slots [i_v_begin, nlp)
    perm: np.ndarray   # (n_lin,) output slot j is channel perm[j]


def ball_table(Nb: int) -> np.ndarray:
    """(2, N_b): cos and sin of the ball angles 2π j/N_b relative to the cage."""
    dth = 2.0 * math.pi / Nb
    ang = dth * np.arange(Nb)
    return np.ascontiguousarray(np.vstack([np.cos(ang), np.sin(ang)]))


def kernel_data(r: int, lam: float, cage: float, U_LP: float, phi_LP: float, U_HP: float,
                phi_HP: float, Cb: float, n_exp: float, delta0: float, Nb: int,
                K: np.ndarray, C: np.ndarray, GL: np.ndarray, GH: np.ndarray, fg: np.ndarray,
                uLx: np.ndarray, uLy: np.ndarray, uHx: np.ndarray, uHy: np.ndarray,
                T: np.ndarray, R: np.ndarray) -> KernelData:
    """Kernel arrays from the reduced matrices (the same arguments as :func:`pack`)."""
    rp = _pad(r + 2, PAD)  # two spare columns: T q' (the rate of Δ)
    rq = _pad(r, 4)

    def tr(A):
        out = np.zeros((r, rp))
        out[:, :r] = A.T
        return out

    M0 = np.zeros((2 * rq + N_FORCE, rp))
    M0[:r, :r] = -K.T
    # rows 2rq: fg (x = 1), 2rq+1..2rq+4: unbalance, 2rq+5, 2rq+6: −T0, −T1, 2rq+7: zero
    M0[2 * rq:2 * rq + 7, :r] = np.vstack([fg, uLx, uLy, uHx, uHy, -T[0], -T[1]])
    M0[rq:rq + r, r] = T[0]      # a[r], a[r+1] = T q' = dΔ/dt
    M0[rq:rq + r, r + 1] = T[1]
    # outputs
    n = R.shape[0]
    has_q = np.any(R[:, :r] != 0.0, axis=1)
    has_v = np.any(R[:, r:] != 0.0, axis=1)
    group = np.where(has_q & ~has_v, 0, np.where(has_q & has_v, 1, 2))
    perm = np.lexsort((np.arange(n), group)).astype(np.int64)
    nlp = _pad(n, PAD)
    Rt = np.zeros((2 * rq, nlp))
    Rt[:r, :n] = R[perm, :r].T
    Rt[rq:rq + r, :n] = R[perm, r:].T
    n0 = int(np.sum(group == 0))
    n01 = int(np.sum(group <= 1))
    i_q_end = min(_pad(n01, PAD), nlp)
    i_v_begin = (n0 // PAD) * PAD
    sc = np.zeros(N_SC)
    sc[S_LAM], sc[S_CAGE] = lam, cage
    sc[S_UL], sc[S_PL], sc[S_UH], sc[S_PH] = U_LP, phi_LP, U_HP, phi_HP
    sc[S_CB], sc[S_N], sc[S_D0], sc[S_NB] = Cb, n_exp, delta0, Nb
    sc[S_N15] = 1.0 if n_exp == 1.5 else 0.0
    c = np.ascontiguousarray
    return KernelData(sc=sc, CT=tr(C), GLT=tr(GL), GHT=tr(GH), M0=M0, Tm=c(T, float),
                      ball=ball_table(Nb), Rt=Rt, i_q_end=i_q_end, i_v_begin=i_v_begin,
                      perm=perm)

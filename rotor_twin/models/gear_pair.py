"""Paper 002: spur gear pair on bearings with bearing clearances and gear backlash.

"Analysis on effect of excitation frequency on nonlinear characteristics of a gear pair system
based on numerical simulation" (authors and venue not in the provided text; seed 002).

Four-DOF lumped model (eq. 1, ``θ_d, θ_p, x̄_d, x̄_p``): driving gear d and driven gear p on
bearings with linear viscous damping and a stiffness acting through a clearance (dead zone),
meshing through a stiffness ``k_r`` acting through the backlash and a mesh damper ``c_r``,
excited by the static transmission error (STE) ``ē(t)``. The rigid-body rotation is removed with
``x̄_R = R_d θ_d − R_p θ_p`` (eq. 8), and eq. (10) makes the system dimensionless
(``x = x̄/b``, ``t = ω_n t̄``, ``ω_n = √(k_r/m_e)``), giving eqs. (11)-(14)::

    M U'' + C U' + K f(U) = F(t),   U = (x_d, x_p, x_r),   f = (f_d(x_d), f_p(x_p), f_r(x_r))

    M = [[1, 0, 0], [0, 1, 0], [-1, M32, 1]]        (M32 = 1 derived; the print shows 0)
    C = 2 [[ζ11, 0, ζ13], [0, ζ22, -ζ23], [0, 0, ζ33]],   ζ13 = k13 ζ33, ζ23 = k23 ζ33
    K = [[k11, 0, k13], [0, k22, -k23], [0, 0, 1]]
    F = (-F_d, F_p, F_Ro) - (0, 0, F_i ω²) sin(ω t + ψ_i) + (0, 0, F_o) sin(ω t + ψ_o)   (13)
    f_j(x) = x - β_j (x > β_j), 0 (|x| <= β_j), x + β_j (x < -β_j),   β_j = b_j/b      (12)

``x_r`` is the dynamic transmission error (DTE, eq. 3), ω the dimensionless excitation (mesh)
frequency, the paper's bifurcation parameter ``ω_i``. The state is
``(x_d, x_p, x_r, x_d', x_p', x_r', φ)`` (dimensionless, primes d/dt) with the mesh phase φ
(φ' = ω) integrated so that speed ramps keep a continuous phase. Outputs are SI through the
scaling documented in :class:`GearPairParams`. Every reconstruction is listed in
``docs/models/gear_pair.md``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from rotor_twin.parameters import param
from rotor_twin.integrate.events import (_C2, _C3, _C4, _C5, _MAX_EVENTS_PER_STEP, first_exit,
                                         rkb5_event_benettin)
from rotor_twin.models.base import Block, Channel, DivergenceError, DrivetrainModel, Shaft
from rotor_twin.models.piecewise import backlash, backlash_piece, backlash_region

# packed parameter vector p (see GearPairParams.packed)
(_K11, _K22, _K13, _K23, _Z11, _Z22, _Z33, _FI, _FD, _FP, _FRO, _FO, _PSI_I, _PSI_O, _BD, _BP,
 _BR, _M32, _B, _WN, _MD, _MP, _ME, _ZD, _ZP, _GD, _GP) = range(27)
_NP = 27

# switching variables: x_d, x_p, x_r (state indices) with velocities x_d', x_p', x_r'
_POS = np.array([0, 1, 2], dtype=np.int64)
_VEL = np.array([3, 4, 5], dtype=np.int64)
N_STATE = 7
_BOUND = 1e15  # |state| bound (the phase φ grows; positions are bounded by the physics)
_X_MAX = 1e6   # |x| in units of b beyond which the run is declared diverged


@dataclass(frozen=True)
class GearPairParams:
    """Dimensionless parameters of eqs. (10)-(14) (paper symbols) and the SI scaling.

    The paper gives only ``k11 = k22`` (0.25 soft, 1.75 stiff), ``F_i = 0.0532`` and
    ``ζ33 = 0.0516`` (Fig. 6 caption); every other value is a documented choice (see ``doc`` of
    each field and ``docs/models/gear_pair.md``). The SI scaling (``b_c``, ``omega_n``, gear
    inertias, base radius, tooth numbers) is not in the paper at all: it only maps the
    dimensionless solution onto metres, newtons and seconds.
    """

    # ---------------------------------------------------------------- dimensionless, eq. (10)
    omega_i: float = param(0.8675, unit="1", symbol="omega_i", source="Figs. 2-6", lo=0.0,
                           hi=20.0, doc="excitation (mesh) frequency / ω_n, the bifurcation "
                           "parameter; default: Fig. 2 (period-1)")
    k11: float = param(0.25, unit="1", symbol="k11", source="Figs. 2-6", lo=0.0, lo_open=True,
                       hi=100.0, doc="k_d/(m_d ω_n²): 0.25 soft (Fig. 6a), 1.75 stiff (Fig. 6b)")
    k22: float = param(0.25, unit="1", symbol="k22", source="Figs. 2-6", lo=0.0, lo_open=True,
                       hi=100.0, doc="k_p/(m_p ω_n²) (the paper always uses k22 = k11)")
    k13: float = param(0.28, unit="1", symbol="k13", source="eq. (10)", lo=0.0, lo_open=True,
                       hi=10.0, doc="m_e/m_d; not in the paper: chosen 0.28, equal solid discs "
                       "1/(4 cos² 20°) (docs/models/gear_pair.md)")
    k23: float = param(0.28, unit="1", symbol="k23", source="eq. (10)", lo=0.0, lo_open=True,
                       hi=10.0, doc="m_e/m_p; not in the paper: chosen = k13")
    zeta11: float = param(0.01, unit="1", symbol="zeta11", source="eq. (14)", lo=0.0, hi=5.0,
                          doc="c_d/(2 m_d ω_n); not in the paper: chosen 0.01 (regime search)")
    zeta22: float = param(0.01, unit="1", symbol="zeta22", source="eq. (14)", lo=0.0, hi=5.0,
                          doc="c_p/(2 m_p ω_n); not in the paper: chosen = zeta11")
    zeta33: float = param(0.0516, unit="1", symbol="zeta33", source="Fig. 6 caption (xi33)",
                          lo=0.0, hi=5.0, doc="c_r/(2 m_e ω_n), mesh damping ratio")
    F_i: float = param(0.0532, unit="1", symbol="F_i", source="Fig. 6 caption", lo=0.0, hi=100.0,
                       doc="STE amplitude ē0/b")
    F_d: float = param(0.1, unit="1", symbol="F_d", source="eq. (10)", lo=-100.0, hi=100.0,
                       doc="bearing preload F̄_d/(m_d b ω_n²); not in the paper: chosen 0.1")
    F_p: float = param(0.1, unit="1", symbol="F_p", source="eq. (10)", lo=-100.0, hi=100.0,
                       doc="bearing preload F̄_p/(m_p b ω_n²); not in the paper: chosen = F_d")
    F_Ro: float = param(0.05, unit="1", symbol="F_Ro", source="eq. (10)", lo=-100.0, hi=100.0,
                        doc="mean mesh load (T_d/R_d)/(m_e b ω_n²); not in the paper: chosen "
                        "0.05 by the regime search of docs/models/gear_pair.md")
    F_o: float = param(0.0, unit="1", symbol="F_o", source="eq. (13)", lo=-100.0, hi=100.0,
                       doc="load fluctuation at the mesh frequency; not in the paper: 0")
    psi_i: float = param(0.0, unit="rad", symbol="psi_i", source="eq. (13)", lo=-10.0, hi=10.0,
                         doc="STE phase; not in the paper: 0")
    psi_o: float = param(0.0, unit="rad", symbol="psi_o", source="eq. (13)", lo=-10.0, hi=10.0,
                         doc="load-fluctuation phase; not in the paper: 0")
    beta_d: float = param(1.0, unit="1", symbol="b_d/b", source="eq. (12)", lo=0.0, hi=1e3,
                          doc="bearing half-clearance of gear d / b; not in the paper: chosen")
    beta_p: float = param(1.0, unit="1", symbol="b_p/b", source="eq. (12)", lo=0.0, hi=1e3,
                          doc="bearing half-clearance of gear p / b; not in the paper: chosen")
    beta_r: float = param(1.0, unit="1", symbol="l/b", source="eqs. (6), (12)", lo=0.0, hi=1e3,
                          doc="half backlash / b; 1 when b is the half backlash (our choice of b)")
    M32: float = param(1.0, unit="1", symbol="M[3,2]", source="eq. (14) reconstruction", lo=0.0,
                       hi=1.0, doc="x_p'' coefficient of the DTE equation: 1 derived from eq. (9)"
                       " with eq. (3); the print shows 0")
    # ---------------------------------------------------------------- SI scaling (not in paper)
    b_c: float = param(1.0e-4, unit="m", symbol="b", source="eq. (10)", lo=0.0, lo_open=True,
                       hi=1.0, doc="characteristic length b; not in the paper: 0.1 mm (half "
                       "backlash of a module-8 pair with beta_r = 1)")
    omega_n: float = param(2.0 * math.pi * 1000.0, unit="rad/s", symbol="omega_n",
                           source="eq. (10)", lo=0.0, lo_open=True, hi=1e7,
                           doc="√(k_r/m_e); not in the paper: chosen 2π·1 kHz")
    I_d: float = param(0.2, unit="kg m^2", symbol="I_d", source="eq. (2)", lo=0.0, lo_open=True,
                       doc="driving gear inertia; not in the paper: ~solid steel disc, module 8,"
                       " 30 teeth, 80 mm face")
    I_p: float = param(1.0, unit="kg m^2", symbol="I_p", source="eq. (2)", lo=0.0, lo_open=True,
                       doc="driven gear inertia; not in the paper: ~solid steel disc, 45 teeth")
    R_d: float = param(0.11, unit="m", symbol="R_d", source="eq. (2)", lo=0.0, lo_open=True,
                       doc="base radius of the driving gear; not in the paper: chosen")
    z_d: int = param(30, unit="1", symbol="z_d", lo=1, hi=1000,
                     doc="teeth of the driving gear (mesh freq = z_d × pinion speed); chosen")
    z_p: int = param(45, unit="1", symbol="z_p", lo=1, hi=10000,
                     doc="teeth of the driven gear (R_p = R_d z_p/z_d); chosen")
    # ---------------------------------------------------------------- integrator
    steps_per_mesh: int = param(32, unit="1", lo=8, hi=4096,
                                doc="not in the paper: RKB5 steps per mesh period (at least; "
                                "also per period of the highest linear mode)")
    ic_offset: float = param(1e-3, unit="1", lo=-1.0, hi=1.0,
                             doc="not in the paper: x_p offset (in b) of the initial state from "
                             "the static equilibrium; breaks the x_p = -x_d symmetry")

    def validate(self) -> None:
        """Cross-field checks (raise ``ValueError('key: message')``)."""
        if self.M32 not in (0.0, 1.0):
            raise ValueError(f"M32: must be 0 (printed) or 1 (derived) (got {self.M32:g})")

    # ------------------------------------------------------------------ derived constants
    @property
    def R_p(self) -> float:
        """Base radius of the driven gear, R_p = R_d z_p/z_d [m] (equal base pitch)."""
        return self.R_d * self.z_p / self.z_d

    @property
    def m_e(self) -> float:
        """Equivalent mass of the relative rotation, m_e = I_d I_p/(R_d² I_p + R_p² I_d) (8)."""
        return self.I_d * self.I_p / (self.R_d ** 2 * self.I_p + self.R_p ** 2 * self.I_d)

    @property
    def k_r(self) -> float:
        """Mesh stiffness k_r = m_e ω_n² [N/m] (eq. 10)."""
        return self.m_e * self.omega_n ** 2

    @property
    def c_r(self) -> float:
        """Mesh damping c_r = 2 ζ33 m_e ω_n [N s/m]."""
        return 2.0 * self.zeta33 * self.m_e * self.omega_n

    @property
    def m_d(self) -> float:
        """Mass of gear d with its bearing-side participating mass, m_e/k13 [kg] (eq. 10)."""
        return self.m_e / self.k13

    @property
    def m_p(self) -> float:
        """Mass of gear p, m_e/k23 [kg]."""
        return self.m_e / self.k23

    @property
    def k_d(self) -> float:
        """Bearing stiffness of gear d, k11 m_d ω_n² [N/m]."""
        return self.k11 * self.m_d * self.omega_n ** 2

    @property
    def k_p(self) -> float:
        """Bearing stiffness of gear p, k22 m_p ω_n² [N/m]."""
        return self.k22 * self.m_p * self.omega_n ** 2

    @property
    def c_d(self) -> float:
        """Bearing damping of gear d, 2 ζ11 m_d ω_n [N s/m]."""
        return 2.0 * self.zeta11 * self.m_d * self.omega_n

    @property
    def c_p(self) -> float:
        """Bearing damping of gear p, 2 ζ22 m_p ω_n [N s/m]."""
        return 2.0 * self.zeta22 * self.m_p * self.omega_n

    @property
    def zeta13(self) -> float:
        """c_r/(2 m_d ω_n) = k13 ζ33 (eq. 10)."""
        return self.k13 * self.zeta33

    @property
    def zeta23(self) -> float:
        """c_r/(2 m_p ω_n) = k23 ζ33."""
        return self.k23 * self.zeta33

    @property
    def backlash(self) -> float:
        """Total backlash 2 l = 2 β_r b [m] (eq. 6)."""
        return 2.0 * self.beta_r * self.b_c

    @property
    def e0(self) -> float:
        """STE amplitude ē0 = F_i b [m]."""
        return self.F_i * self.b_c

    @property
    def T_d(self) -> float:
        """Mean input torque T_d = F̄_Ro R_d, F̄_Ro = F_Ro m_e b ω_n² [N m] (eq. 10)."""
        return self.F_Ro * self.m_e * self.b_c * self.omega_n ** 2 * self.R_d

    @property
    def Fbar_d(self) -> float:
        """Radial preload on gear d, F_d m_d b ω_n² [N]."""
        return self.F_d * self.m_d * self.b_c * self.omega_n ** 2

    @property
    def Fbar_p(self) -> float:
        """Radial preload on gear p, F_p m_p b ω_n² [N]."""
        return self.F_p * self.m_p * self.b_c * self.omega_n ** 2

    @property
    def Omega_d(self) -> float:
        """Nominal pinion speed Ω_d = ω_i ω_n / z_d [rad/s] (the model's speed parameter)."""
        return self.omega_i * self.omega_n / self.z_d

    def packed(self) -> np.ndarray:
        """The parameter vector p of the compiled right-hand side."""
        p = np.empty(_NP)
        p[_K11], p[_K22], p[_K13], p[_K23] = self.k11, self.k22, self.k13, self.k23
        p[_Z11], p[_Z22], p[_Z33] = self.zeta11, self.zeta22, self.zeta33
        p[_FI], p[_FD], p[_FP], p[_FRO], p[_FO] = self.F_i, self.F_d, self.F_p, self.F_Ro, self.F_o
        p[_PSI_I], p[_PSI_O] = self.psi_i, self.psi_o
        p[_BD], p[_BP], p[_BR], p[_M32] = self.beta_d, self.beta_p, self.beta_r, self.M32
        p[_B], p[_WN] = self.b_c, self.omega_n
        p[_MD], p[_MP], p[_ME] = self.m_d, self.m_p, self.m_e
        p[_ZD], p[_ZP] = float(self.z_d), float(self.z_p)
        p[_GD] = self.m_e * self.R_d / self.I_d   # δθ_d per metre of x̄_R
        p[_GP] = self.m_e * self.R_p / self.I_p   # -δθ_p per metre of x̄_R
        return p

    def matrices(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """M, C, K of eq. (14) (dimensionless)."""
        M = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [-1.0, self.M32, 1.0]])
        C = 2.0 * np.array([[self.zeta11, 0.0, self.zeta13], [0.0, self.zeta22, -self.zeta23],
                            [0.0, 0.0, self.zeta33]])
        K = np.array([[self.k11, 0.0, self.k13], [0.0, self.k22, -self.k23], [0.0, 0.0, 1.0]])
        return M, C, K


# ------------------------------------------------------------------------- compiled kernels


@njit(cache=True)
def gp_rhs(t, y, s, p, mode, dy):  # pragma: no cover
    """Eq. (11) for the piece ``mode`` (regions of x_d, x_p, x_r); speed s = ω (dimensionless)."""
    fd = backlash_piece(y[0], p[_BD], mode[0])
    fp = backlash_piece(y[1], p[_BP], mode[1])
    fr = backlash_piece(y[2], p[_BR], mode[2])
    phi = y[6]
    exc = -p[_FI] * s * s * math.sin(phi + p[_PSI_I]) + p[_FO] * math.sin(phi + p[_PSI_O])
    vr = y[5]
    ad = -p[_FD] - 2.0 * p[_Z11] * y[3] - 2.0 * p[_K13] * p[_Z33] * vr - p[_K11] * fd - p[_K13] * fr
    ap = p[_FP] - 2.0 * p[_Z22] * y[4] + 2.0 * p[_K23] * p[_Z33] * vr - p[_K22] * fp + p[_K23] * fr
    dy[0] = y[3]
    dy[1] = y[4]
    dy[2] = vr
    dy[3] = ad
    dy[4] = ap
    dy[5] = p[_FRO] + exc - 2.0 * p[_Z33] * vr - fr + ad - p[_M32] * ap
    dy[6] = s


@njit(cache=True)
def gp_jac(t, y, s, p, mode, J):  # pragma: no cover
    """Jacobian of :func:`gp_rhs` in (x, x') for the piece ``mode`` (constant per piece).

    The phase φ is a clock, not a dynamical direction: its row and column are zero, so the
    tangent vector lives in the 6-D (x, x') space of the non-autonomous system.
    """
    for i in range(7):
        for j in range(7):
            J[i, j] = 0.0
    ad = abs(mode[0]) * 1.0
    ap = abs(mode[1]) * 1.0
    ar = abs(mode[2]) * 1.0
    J[0, 3] = 1.0
    J[1, 4] = 1.0
    J[2, 5] = 1.0
    # row of x_d''
    J[3, 0] = -p[_K11] * ad
    J[3, 2] = -p[_K13] * ar
    J[3, 3] = -2.0 * p[_Z11]
    J[3, 5] = -2.0 * p[_K13] * p[_Z33]
    # row of x_p''
    J[4, 1] = -p[_K22] * ap
    J[4, 2] = p[_K23] * ar
    J[4, 4] = -2.0 * p[_Z22]
    J[4, 5] = 2.0 * p[_K23] * p[_Z33]
    # row of x_r'' = ... - f_r - 2ζ33 x_r' + x_d'' - M32 x_p''
    m32 = p[_M32]
    for j in range(6):
        J[5, j] = J[3, j] - m32 * J[4, j]
    J[5, 2] -= ar
    J[5, 5] -= 2.0 * p[_Z33]


N_OUT = 19


@njit(cache=True)
def gp_out(t, y, s, p, row):  # pragma: no cover
    """One output row in SI (see GearPair.channels)."""
    b = p[_B]
    wn = p[_WN]
    xd, xp, xr, vd, vp, vr, phi = y[0], y[1], y[2], y[3], y[4], y[5], y[6]
    fs = wn * wn * b  # force scale per unit mass
    row[0] = xd * b
    row[1] = xp * b
    row[2] = vd * b * wn
    row[3] = vp * b * wn
    row[4] = p[_MD] * fs * (p[_K11] * backlash(xd, p[_BD]) + 2.0 * p[_Z11] * vd)
    row[5] = p[_MP] * fs * (p[_K22] * backlash(xp, p[_BP]) + 2.0 * p[_Z22] * vp)
    row[6] = xr * b
    row[7] = vr * b * wn
    row[8] = p[_ME] * fs * (backlash(xr, p[_BR]) + 2.0 * p[_Z33] * vr)
    row[9] = backlash_region(xr, p[_BR])
    row[10] = backlash_region(xd, p[_BD])
    row[11] = backlash_region(xp, p[_BP])
    # STE of the printed eq. (13): e = -F_i sin(φ + ψ_i) (so that -e'' = -F_i ω² sin)
    e = -p[_FI] * math.sin(phi + p[_PSI_I])
    de = -p[_FI] * s * math.cos(phi + p[_PSI_I])
    row[12] = e * b
    # gear angles: nominal rotation φ/z plus the split of x̄_R = x̄_r - x̄_d + x̄_p + ē
    xR = (xr - xd + xp + e) * b
    vR = (vr - vd + vp + de) * b * wn
    row[13] = phi / p[_ZD] + p[_GD] * xR
    row[14] = s * wn / p[_ZD] + p[_GD] * vR
    row[15] = phi / p[_ZP] - p[_GP] * xR
    row[16] = s * wn / p[_ZP] - p[_GP] * vR
    row[17] = phi
    row[18] = s * wn


# ------------------------------------------------------------------ model-specific block kernel
# The event-locating RKB5 of ``rotor_twin.integrate.events`` specialised to this model, with the
# state, the six stages and the contact regions in scalar locals (issue #7, docs/performance.md:
# the generic kernel keeps them in small arrays and pays a store/load round trip per stage).
# Operation for operation the arithmetic of ``rkb5_event_block(gp_rhs, gp_out, ..., locate=True)``,
# so both give the same results to round-off (tests/test_gear_pair_kernel.py); the one saving in
# the algorithm is that the trial step is not recomputed when an edge may have been crossed.


@njit(inline="always")
def _gp_f(x0, x1, x2, v0, v1, v2, phi, sn, s, md, mp, mr, c, fo):  # pragma: no cover
    """:func:`gp_rhs` on scalars for the piece (md, mp, mr); ``c`` = p[:18], ``fo``: F_o != 0.

    ``sn`` = sin(φ + ψ_i), computed by the caller (shared by stages at the same phase).

    With F_o = 0 the load-fluctuation term F_o sin(φ + ψ_o) is a signed zero and is skipped
    (adding ±0 changes no non-zero sum).
    """
    (k11, k22, k13, k23, z11, z22, z33, fi, fd_, fp_, fro, fo_, psi_i, psi_o, bd, bp, br,
     m32) = c
    fd = backlash_piece(x0, bd, md)
    fp = backlash_piece(x1, bp, mp)
    fr = backlash_piece(x2, br, mr)
    exc = -fi * s * s * sn
    if fo:
        exc = exc + fo_ * math.sin(phi + psi_o)
    ad = -fd_ - 2.0 * z11 * v0 - 2.0 * k13 * z33 * v2 - k11 * fd - k13 * fr
    ap = fp_ - 2.0 * z22 * v1 + 2.0 * k23 * z33 * v2 - k22 * fp + k23 * fr
    return v0, v1, v2, ad, ap, fro + exc - 2.0 * z33 * v2 - fr + ad - m32 * ap, s


@njit(inline="always")
def _gp_step(y, h, sa, sdot, md, mp, mr, c, fo):  # pragma: no cover
    """One RKB5 step (paper eqs. 15-16) of the frozen piece on the 7-tuple ``y``; returns y(t+h)."""
    y0, y1, y2, y3, y4, y5, y6 = y
    psi = c[12]
    a0, a1, a2, a3, a4, a5, a6 = _gp_f(y0, y1, y2, y3, y4, y5, y6, math.sin(y6 + psi), sa, md,
                                       mp, mr, c, fo)
    hq = h * 0.25
    he = h * 0.125
    u0 = y0 + hq * a0
    u1 = y1 + hq * a1
    u2 = y2 + hq * a2
    u3 = y3 + hq * a3
    u4 = y4 + hq * a4
    u5 = y5 + hq * a5
    u6 = y6 + hq * a6
    sn2 = math.sin(u6 + psi)
    ph2 = u6
    b0, b1, b2, b3, b4, b5, b6 = _gp_f(
        u0, u1, u2, u3, u4, u5, u6, sn2, sa + sdot * _C2 * h, md, mp, mr, c, fo)
    u0 = y0 + he * (a0 + b0)
    u1 = y1 + he * (a1 + b1)
    u2 = y2 + he * (a2 + b2)
    u3 = y3 + he * (a3 + b3)
    u4 = y4 + he * (a4 + b4)
    u5 = y5 + he * (a5 + b5)
    u6 = y6 + he * (a6 + b6)
    sn = sn2 if u6 == ph2 else math.sin(u6 + psi)  # equal for a constant speed
    c0, c1, c2, c3, c4, c5, c6 = _gp_f(
        u0, u1, u2, u3, u4, u5, u6, sn, sa + sdot * _C3 * h, md, mp, mr, c, fo)
    u0 = y0 + h * (c0 - 0.5 * b0)
    u1 = y1 + h * (c1 - 0.5 * b1)
    u2 = y2 + h * (c2 - 0.5 * b2)
    u3 = y3 + h * (c3 - 0.5 * b3)
    u4 = y4 + h * (c4 - 0.5 * b4)
    u5 = y5 + h * (c5 - 0.5 * b5)
    u6 = y6 + h * (c6 - 0.5 * b6)
    d0, d1, d2, d3, d4, d5, d6 = _gp_f(
        u0, u1, u2, u3, u4, u5, u6, math.sin(u6 + psi), sa + sdot * _C4 * h, md, mp, mr, c, fo)
    u0 = y0 + h * (3.0 * a0 + 9.0 * d0) / 16.0
    u1 = y1 + h * (3.0 * a1 + 9.0 * d1) / 16.0
    u2 = y2 + h * (3.0 * a2 + 9.0 * d2) / 16.0
    u3 = y3 + h * (3.0 * a3 + 9.0 * d3) / 16.0
    u4 = y4 + h * (3.0 * a4 + 9.0 * d4) / 16.0
    u5 = y5 + h * (3.0 * a5 + 9.0 * d5) / 16.0
    u6 = y6 + h * (3.0 * a6 + 9.0 * d6) / 16.0
    e0, e1, e2, e3, e4, e5, e6 = _gp_f(
        u0, u1, u2, u3, u4, u5, u6, math.sin(u6 + psi), sa + sdot * _C5 * h, md, mp, mr, c, fo)
    u0 = y0 + h * (-3.0 * a0 + 2.0 * b0 + 12.0 * (c0 - d0) + 8.0 * e0) / 7.0
    u1 = y1 + h * (-3.0 * a1 + 2.0 * b1 + 12.0 * (c1 - d1) + 8.0 * e1) / 7.0
    u2 = y2 + h * (-3.0 * a2 + 2.0 * b2 + 12.0 * (c2 - d2) + 8.0 * e2) / 7.0
    u3 = y3 + h * (-3.0 * a3 + 2.0 * b3 + 12.0 * (c3 - d3) + 8.0 * e3) / 7.0
    u4 = y4 + h * (-3.0 * a4 + 2.0 * b4 + 12.0 * (c4 - d4) + 8.0 * e4) / 7.0
    u5 = y5 + h * (-3.0 * a5 + 2.0 * b5 + 12.0 * (c5 - d5) + 8.0 * e5) / 7.0
    u6 = y6 + h * (-3.0 * a6 + 2.0 * b6 + 12.0 * (c6 - d6) + 8.0 * e6) / 7.0
    f0, f1, f2, f3, f4, f5, f6 = _gp_f(
        u0, u1, u2, u3, u4, u5, u6, math.sin(u6 + psi), sa + sdot * h, md, mp, mr, c, fo)
    return (y0 + h * (7.0 * (a0 + f0) + 32.0 * (c0 + e0) + 12.0 * d0) / 90.0,
            y1 + h * (7.0 * (a1 + f1) + 32.0 * (c1 + e1) + 12.0 * d1) / 90.0,
            y2 + h * (7.0 * (a2 + f2) + 32.0 * (c2 + e2) + 12.0 * d2) / 90.0,
            y3 + h * (7.0 * (a3 + f3) + 32.0 * (c3 + e3) + 12.0 * d3) / 90.0,
            y4 + h * (7.0 * (a4 + f4) + 32.0 * (c4 + e4) + 12.0 * d4) / 90.0,
            y5 + h * (7.0 * (a5 + f5) + 32.0 * (c5 + e5) + 12.0 * d5) / 90.0,
            y6 + h * (7.0 * (a6 + f6) + 32.0 * (c6 + e6) + 12.0 * d6) / 90.0)


@njit(cache=True)
def _gp_step_call(y, h, sa, sdot, md, mp, mr, c, fo):  # pragma: no cover
    """:func:`_gp_step` as a called function (the rare paths: ramps, edge location), so that
    the block kernel inlines only the constant-speed step (compile time)."""
    return _gp_step(y, h, sa, sdot, md, mp, mr, c, fo)


@njit(inline="always")
def _gp_step_rot(y, h, s, S, C, rot, md, mp, mr, c, fo):  # pragma: no cover
    """:func:`_gp_step` at constant speed ``s`` with the STE phase rotated, not re-evaluated.

    (S, C) = (sin, cos)(φ + ψ_i) at the step start, ``rot`` = (sin, cos) of s h (1/4, 1/2, 3/4,
    1), the phase advances of the RKB5 nodes; the stage sines follow by the addition theorem
    (equal to sin() of the rounded stage phases to round-off).
    """
    y0, y1, y2, y3, y4, y5, y6 = y
    sq, cq, sh, ch, s3, c3, s1, c1 = rot
    s2 = S * cq + C * sq
    s4 = S * ch + C * sh
    s5 = S * c3 + C * s3
    s6 = S * c1 + C * s1
    a0, a1, a2, a3, a4, a5, a6 = _gp_f(y0, y1, y2, y3, y4, y5, y6, S, s, md, mp, mr, c, fo)
    hq = h * 0.25
    he = h * 0.125
    u0 = y0 + hq * a0
    u1 = y1 + hq * a1
    u2 = y2 + hq * a2
    u3 = y3 + hq * a3
    u4 = y4 + hq * a4
    u5 = y5 + hq * a5
    u6 = y6 + hq * a6
    b0, b1, b2, b3, b4, b5, b6 = _gp_f(u0, u1, u2, u3, u4, u5, u6, s2, s, md, mp, mr,
                                          c, fo)
    u0 = y0 + he * (a0 + b0)
    u1 = y1 + he * (a1 + b1)
    u2 = y2 + he * (a2 + b2)
    u3 = y3 + he * (a3 + b3)
    u4 = y4 + he * (a4 + b4)
    u5 = y5 + he * (a5 + b5)
    u6 = y6 + he * (a6 + b6)
    c0, c1, c2, c3, c4, c5, c6 = _gp_f(u0, u1, u2, u3, u4, u5, u6, s2, s, md, mp, mr,
                                          c, fo)
    u0 = y0 + h * (c0 - 0.5 * b0)
    u1 = y1 + h * (c1 - 0.5 * b1)
    u2 = y2 + h * (c2 - 0.5 * b2)
    u3 = y3 + h * (c3 - 0.5 * b3)
    u4 = y4 + h * (c4 - 0.5 * b4)
    u5 = y5 + h * (c5 - 0.5 * b5)
    u6 = y6 + h * (c6 - 0.5 * b6)
    d0, d1, d2, d3, d4, d5, d6 = _gp_f(u0, u1, u2, u3, u4, u5, u6, s4, s, md, mp, mr,
                                          c, fo)
    u0 = y0 + h * (3.0 * a0 + 9.0 * d0) / 16.0
    u1 = y1 + h * (3.0 * a1 + 9.0 * d1) / 16.0
    u2 = y2 + h * (3.0 * a2 + 9.0 * d2) / 16.0
    u3 = y3 + h * (3.0 * a3 + 9.0 * d3) / 16.0
    u4 = y4 + h * (3.0 * a4 + 9.0 * d4) / 16.0
    u5 = y5 + h * (3.0 * a5 + 9.0 * d5) / 16.0
    u6 = y6 + h * (3.0 * a6 + 9.0 * d6) / 16.0
    e0, e1, e2, e3, e4, e5, e6 = _gp_f(u0, u1, u2, u3, u4, u5, u6, s5, s, md, mp, mr,
                                          c, fo)
    u0 = y0 + h * (-3.0 * a0 + 2.0 * b0 + 12.0 * (c0 - d0) + 8.0 * e0) / 7.0
    u1 = y1 + h * (-3.0 * a1 + 2.0 * b1 + 12.0 * (c1 - d1) + 8.0 * e1) / 7.0
    u2 = y2 + h * (-3.0 * a2 + 2.0 * b2 + 12.0 * (c2 - d2) + 8.0 * e2) / 7.0
    u3 = y3 + h * (-3.0 * a3 + 2.0 * b3 + 12.0 * (c3 - d3) + 8.0 * e3) / 7.0
    u4 = y4 + h * (-3.0 * a4 + 2.0 * b4 + 12.0 * (c4 - d4) + 8.0 * e4) / 7.0
    u5 = y5 + h * (-3.0 * a5 + 2.0 * b5 + 12.0 * (c5 - d5) + 8.0 * e5) / 7.0
    u6 = y6 + h * (-3.0 * a6 + 2.0 * b6 + 12.0 * (c6 - d6) + 8.0 * e6) / 7.0
    f0, f1, f2, f3, f4, f5, f6 = _gp_f(u0, u1, u2, u3, u4, u5, u6, s6, s, md, mp, mr,
                                          c, fo)
    return (y0 + h * (7.0 * (a0 + f0) + 32.0 * (c0 + e0) + 12.0 * d0) / 90.0,
            y1 + h * (7.0 * (a1 + f1) + 32.0 * (c1 + e1) + 12.0 * d1) / 90.0,
            y2 + h * (7.0 * (a2 + f2) + 32.0 * (c2 + e2) + 12.0 * d2) / 90.0,
            y3 + h * (7.0 * (a3 + f3) + 32.0 * (c3 + e3) + 12.0 * d3) / 90.0,
            y4 + h * (7.0 * (a4 + f4) + 32.0 * (c4 + e4) + 12.0 * d4) / 90.0,
            y5 + h * (7.0 * (a5 + f5) + 32.0 * (c5 + e5) + 12.0 * d5) / 90.0,
            y6 + h * (7.0 * (a6 + f6) + 32.0 * (c6 + e6) + 12.0 * d6) / 90.0)


@njit(cache=True)
def _gp_may_exit(y, yn, h, md, mp, mr, bd, bp, br):  # pragma: no cover
    """``events._may_exit`` on tuples: can a switching position have left its region?"""
    for j in range(3):
        if j == 0:
            x0, x1, v0, v1, mj, hi = y[0], yn[0], y[3], yn[3], md, bd
        elif j == 1:
            x0, x1, v0, v1, mj, hi = y[1], yn[1], y[4], yn[4], mp, bp
        else:
            x0, x1, v0, v1, mj, hi = y[2], yn[2], y[5], yn[5], mr, br
        lo = -hi
        r = 0.15 * h * (abs(v0) + abs(v1))
        if mj == 0:
            if max(x0, x1) + r > hi or min(x0, x1) - r < lo:
                return True
        elif mj > 0:
            if min(x0, x1) - r <= hi:
                return True
        elif max(x0, x1) + r >= lo:
            return True
    return False


@njit(cache=True)
def _gp_earliest(y, yn, h, md, mp, mr, bd, bp, br):  # pragma: no cover
    """``events._earliest_exit`` on tuples: (θ, j, level, sgn) of the earliest exit, θ = -1."""
    best = 2.0
    bj = -1
    blev = 0.0
    bsgn = 0.0
    for j in range(3):
        if j == 0:
            x0, x1, v0, v1, m, hi = y[0], yn[0], y[3], yn[3], md, bd
        elif j == 1:
            x0, x1, v0, v1, m, hi = y[1], yn[1], y[4], yn[4], mp, bp
        else:
            x0, x1, v0, v1, m, hi = y[2], yn[2], y[5], yn[5], mr, br
        lo = -hi
        d0 = h * v0
        d1 = h * v1
        if m == 0:
            th = first_exit(x0, d0, x1, d1, hi, 1.0)
            if 0.0 <= th < best:
                best, bj, blev, bsgn = th, j, hi, 1.0
            th = first_exit(x0, d0, x1, d1, lo, -1.0)
            if 0.0 <= th < best:
                best, bj, blev, bsgn = th, j, lo, -1.0
        elif m > 0:
            th = first_exit(x0, d0, x1, d1, hi, -1.0)
            if 0.0 <= th < best:
                best, bj, blev, bsgn = th, j, hi, -1.0
        else:
            th = first_exit(x0, d0, x1, d1, lo, 1.0)
            if 0.0 <= th < best:
                best, bj, blev, bsgn = th, j, lo, 1.0
    if bj < 0:
        return -1.0, -1, 0.0, 0.0
    return best, bj, blev, bsgn


@njit(cache=True)
def _gp_switch(md, mp, mr, j, sgn):  # pragma: no cover
    """``events._switch`` on the scalar regions: enter the contact by sgn, or leave it."""
    if j == 0:
        md = (1 if sgn > 0.0 else -1) if md == 0 else 0
    elif j == 1:
        mp = (1 if sgn > 0.0 else -1) if mp == 0 else 0
    else:
        mr = (1 if sgn > 0.0 else -1) if mr == 0 else 0
    return md, mp, mr


@njit(cache=True)
def _gp_events(y, yn, h, sa, sdot, md, mp, mr, c, fo):  # pragma: no cover
    """``events._advance_state`` on tuples: finish the step of length h locating every edge.

    ``yn`` is the trial step already taken from ``y`` over ``h`` (the generic code recomputes
    it; same numbers). Returns (state, md, mp, mr, number of located crossings).
    """
    bd = c[14]
    bp = c[15]
    br = c[16]
    rem = h
    sc = sa
    events = 0
    first = True
    while rem > 0.0:
        if not first:
            yn = _gp_step_call(y, rem, sc, sdot, md, mp, mr, c, fo)
        first = False
        th, j, lev, sgn = _gp_earliest(y, yn, rem, md, mp, mr, bd, bp, br)
        if th < 0.0 or events >= _MAX_EVENTS_PER_STEP:
            y = yn
            if events >= _MAX_EVENTS_PER_STEP:
                md = backlash_region(y[0], bd)
                mp = backlash_region(y[1], bp)
                mr = backlash_region(y[2], br)
            break
        events += 1
        if th * rem <= 1e-13 * h:
            md, mp, mr = _gp_switch(md, mp, mr, j, sgn)  # on the edge and leaving: no motion
            continue
        # Newton on the frozen-piece step (events._newton_edge)
        tol = 1e-13 * (1.0 + abs(lev))
        for _ in range(5):
            yn = _gp_step_call(y, th * rem, sc, sdot, md, mp, mr, c, fo)
            g = yn[j] - lev
            if abs(g) <= tol:
                break
            dg = rem * yn[3 + j]
            if dg == 0.0:
                break
            thn = th - g / dg
            if thn <= 0.0 or thn > 1.0:
                break
            th = thn
        y = yn
        md, mp, mr = _gp_switch(md, mp, mr, j, sgn)
        dt_done = th * rem
        sc += sdot * dt_done
        rem -= dt_done
        if rem <= 1e-13 * h:
            break
    return y, md, mp, mr, events


@njit(inline="always")
def _gp_row(Y, i, st, s, S, C, p):  # pragma: no cover
    """:func:`gp_out` on the state tuple into row ``i`` of ``Y`` (same arithmetic).

    (S, C) = (sin, cos)(φ + ψ_i), computed by the caller (shared with the next sample's start).
    """
    b = p[_B]
    wn = p[_WN]
    xd, xp, xr, vd, vp, vr, phi = st
    fs = wn * wn * b
    Y[i, 0] = xd * b
    Y[i, 1] = xp * b
    Y[i, 2] = vd * b * wn
    Y[i, 3] = vp * b * wn
    Y[i, 4] = p[_MD] * fs * (p[_K11] * backlash(xd, p[_BD]) + 2.0 * p[_Z11] * vd)
    Y[i, 5] = p[_MP] * fs * (p[_K22] * backlash(xp, p[_BP]) + 2.0 * p[_Z22] * vp)
    Y[i, 6] = xr * b
    Y[i, 7] = vr * b * wn
    Y[i, 8] = p[_ME] * fs * (backlash(xr, p[_BR]) + 2.0 * p[_Z33] * vr)
    Y[i, 9] = backlash_region(xr, p[_BR])
    Y[i, 10] = backlash_region(xd, p[_BD])
    Y[i, 11] = backlash_region(xp, p[_BP])
    e = -p[_FI] * S
    de = -p[_FI] * s * C
    Y[i, 12] = e * b
    xR = (xr - xd + xp + e) * b
    vR = (vr - vd + vp + de) * b * wn
    Y[i, 13] = phi / p[_ZD] + p[_GD] * xR
    Y[i, 14] = s * wn / p[_ZD] + p[_GD] * vR
    Y[i, 15] = phi / p[_ZP] - p[_GP] * xR
    Y[i, 16] = s * wn / p[_ZP] - p[_GP] * vR
    Y[i, 17] = phi
    Y[i, 18] = s * wn


@njit(cache=True, nogil=True)
def gp_rkb5_block(y, t0, dt, n_samples, substeps, p, s0, s1, Y, rotate=True):  # pragma: no cover
    """Event-locating RKB5 block of this model: the results of ``rkb5_event_block`` (locate).

    Integrates ``n_samples`` samples of spacing ``dt`` (dimensionless time) with ``substeps``
    steps each, the speed ω ramping linearly from ``s0`` to ``s1`` over the block; every
    clearance-edge crossing is located (module ``rotor_twin.integrate.events``). ``y`` is
    updated in place (at the end of the block), row ``i`` of ``Y`` gets the :func:`gp_out` row
    at ``t0 + (i+1) dt``. Returns ``(good, events)`` like the generic kernel.

    With ``rotate`` (and a constant speed) the STE phase is rotated between the RKB5 nodes
    (:func:`_gp_step_rot`, 2 trig calls per sample instead of 5 per step; round-off level
    differences); without it the arithmetic is that of the generic kernel to the last bit.
    """
    c = (p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7], p[8], p[9], p[10], p[11], p[12],
         p[13], p[14], p[15], p[16], p[17])
    fo = p[_FO] != 0.0
    bd = p[_BD]
    bp = p[_BP]
    br = p[_BR]
    h = dt / substeps
    T = dt * n_samples
    sdot = (s1 - s0) / T if T > 0.0 else 0.0
    st = (y[0], y[1], y[2], y[3], y[4], y[5], y[6])
    md = backlash_region(st[0], bd)
    mp = backlash_region(st[1], bp)
    mr = backlash_region(st[2], br)
    events = 0
    const = rotate and sdot == 0.0
    psi = p[_PSI_I]
    hs = h * s0
    rot = (math.sin(0.25 * hs), math.cos(0.25 * hs), math.sin(0.5 * hs), math.cos(0.5 * hs),
           math.sin(0.75 * hs), math.cos(0.75 * hs), math.sin(hs), math.cos(hs))
    s1r = rot[6]
    c1r = rot[7]
    S = math.sin(st[6] + psi)  # exact at every sample, rotated in between
    C = math.cos(st[6] + psi)
    for i in range(n_samples):
        for k in range(substeps):
            tau = (i * substeps + k) * h
            sa = s0 + sdot * tau
            if const:
                yn = _gp_step_rot(st, h, s0, S, C, rot, md, mp, mr, c, fo)
                S, C = S * c1r + C * s1r, C * c1r - S * s1r
            else:
                yn = _gp_step_call(st, h, sa, sdot, md, mp, mr, c, fo)
            if _gp_may_exit(st, yn, h, md, mp, mr, bd, bp, br):
                st, md, mp, mr, ev = _gp_events(st, yn, h, sa, sdot, md, mp, mr, c, fo)
                events += ev
            else:
                st = yn
        for q in range(7):
            if not np.isfinite(st[q]) or abs(st[q]) > _BOUND:
                for r in range(7):
                    y[r] = st[r]
                return i, events
        S = math.sin(st[6] + psi)  # for the output row and the next sample
        C = math.cos(st[6] + psi)
        _gp_row(Y, i, st, s0 + sdot * (i + 1) * dt, S, C, p)
    for q in range(7):
        y[q] = st[q]
    return n_samples, events


@njit(cache=True)
def _strobe_block(y, p, omega, n_periods, n_per, substeps, P):  # pragma: no cover
    """Advance ``n_periods`` excitation periods storing the state at every period end in ``P``.

    Bit-identical to the generic ``rkb5_event_block`` (no phase rotation), the integrator of
    the Benettin tangent: studies comparing strobed runs with the tangent see one trajectory.
    """
    T = 2.0 * math.pi / omega
    Y = np.empty((n_per, N_OUT))
    for k in range(n_periods):
        good, _ = gp_rkb5_block(y, 0.0, T / n_per, n_per, substeps, p, omega, omega, Y, False)
        if good < n_per:
            return k
        for q in range(y.shape[0]):
            P[k, q] = y[q]
    return n_periods


# ------------------------------------------------------------------------------------ model


class GearPair(DrivetrainModel):
    """Spur gear pair with bearing clearances and backlash (paper 002, eqs. 11-14)."""

    name = "gear_pair"
    paper = ("Analysis on effect of excitation frequency on nonlinear characteristics of a gear "
             "pair system based on numerical simulation (seed 002)")
    params_type = GearPairParams
    speed_parameter = "Omega_d"
    speed_unit = "rad/s"
    strobe_channels = ("dte", "dte_rate")

    def __init__(self, params: GearPairParams | None = None) -> None:
        super().__init__(params if params is not None else GearPairParams())
        self.params: GearPairParams
        self.params.validate()
        self._p = self.params.packed()
        P = self.params
        self._lo = -np.array([P.beta_d, P.beta_p, P.beta_r])
        self._hi = np.array([P.beta_d, P.beta_p, P.beta_r])
        self._w_nat_max = float(np.max(self._linear_omegas()))

    # --------------------------------------------------------------------------- contract
    @property
    def channels(self) -> tuple[Channel, ...]:
        """Bearing motions and forces, DTE, mesh force, contact states, STE, gear angles, mesh."""
        return (
            Channel("x_d", "m", "position", "bearing_d", "LOA displacement of gear d (driving)"),
            Channel("x_p", "m", "position", "bearing_p", "LOA displacement of gear p (driven)"),
            Channel("vx_d", "m/s", "velocity", "bearing_d", "LOA velocity of gear d"),
            Channel("vx_p", "m/s", "velocity", "bearing_p", "LOA velocity of gear p"),
            Channel("Fx_d", "N", "effort", "bearing_d",
                    "bearing force of gear d, k_d f_d(x_d) + c_d x_d' (eq. 4)"),
            Channel("Fx_p", "N", "effort", "bearing_p",
                    "bearing force of gear p, k_p f_p(x_p) + c_p x_p' (eq. 4)"),
            Channel("dte", "m", "other", "", "dynamic transmission error x̄_r (eq. 3)"),
            Channel("dte_rate", "m/s", "other", "", "time derivative of the DTE"),
            Channel("F_mesh", "N", "other", "",
                    "dynamic mesh force k_r f_r(x̄_r) + c_r x̄_r' along the LOA (eqs. 4-5)"),
            Channel("contact", "1", "other", "",
                    "tooth contact: 1 drive flank, 0 separated (in the backlash), -1 back flank"),
            Channel("contact_d", "1", "other", "",
                    "bearing d: 1 / -1 in contact on the +/- side, 0 inside the clearance"),
            Channel("contact_p", "1", "other", "",
                    "bearing p: 1 / -1 in contact on the +/- side, 0 inside the clearance"),
            Channel("ste", "m", "other", "", "static transmission error ē(t) (excitation)"),
            Channel("theta_d", "rad", "angle", "gear_d",
                    "angle of gear d: φ/z_d plus its share of the relative rotation"),
            Channel("Omega_d", "rad/s", "speed", "gear_d", "speed of gear d"),
            Channel("theta_p", "rad", "angle", "gear_p",
                    "angle of gear p (in its own turning sense)"),
            Channel("Omega_p", "rad/s", "speed", "gear_p", "speed of gear p"),
            Channel("phi_mesh", "rad", "angle", "mesh", "mesh phase ∫ 2π f_mesh dt (unwrapped)"),
            Channel("omega_mesh", "rad/s", "speed", "mesh", "mesh angular frequency 2π f_mesh"),
        )

    @property
    def shafts(self) -> tuple[Shaft, ...]:
        """Keyphasors: the gear mesh (first: the paper's stroboscopic section), then both gears."""
        return (Shaft("mesh", "phi_mesh", "omega_mesh", events=False), Shaft("gear_d", "theta_d", "Omega_d"),
                Shaft("gear_p", "theta_p", "Omega_p"))

    @property
    def nominal_speed(self) -> float:
        """Pinion speed Ω_d = ω_i ω_n / z_d [rad/s] from the dimensionless ``omega_i``."""
        return self.params.Omega_d

    def speed_to_omega(self, speed: float) -> float:
        """Dimensionless excitation frequency ω = z_d Ω_d / ω_n of a pinion speed [rad/s]."""
        return speed * self.params.z_d / self.params.omega_n

    def omega_to_speed(self, omega: float | np.ndarray) -> float | np.ndarray:
        """Pinion speed [rad/s] of a dimensionless excitation frequency ω."""
        return omega * self.params.omega_n / self.params.z_d

    def strobe_period(self, speed: float) -> float:
        """Mesh period 2π/(z_d Ω_d) [s]: the stroboscopic (Poincaré) period of the paper."""
        if speed <= 0.0:
            raise ValueError(f"speed: must be > 0 for a stroboscopic period (got {speed:g}) "
                             "[rad/s]")
        return 2.0 * math.pi / (self.params.z_d * speed)

    def static_equilibrium(self) -> np.ndarray:
        """Static state of eq. (11) without the STE: f_r = F_Ro, k11 f_d = -F_d - k13 F_Ro, ..."""
        P = self.params

        def inv(f: float, beta: float) -> float:
            return f + math.copysign(beta, f) if f != 0.0 else 0.0

        fr = P.F_Ro
        fd = -(P.F_d + P.k13 * fr) / P.k11
        fp = (P.F_p + P.k23 * fr) / P.k22
        return np.array([inv(fd, P.beta_d), inv(fp, P.beta_p), inv(fr, P.beta_r),
                         0.0, 0.0, 0.0, 0.0])

    def initial_state(self) -> np.ndarray:
        """The static equilibrium with x_p offset by ``ic_offset`` (symmetry breaking)."""
        y = self.static_equilibrium()
        y[1] += self.params.ic_offset
        return y

    def substeps(self, dt: float, speed: float) -> int:
        """RKB5 steps per output interval ``dt`` [s]: ≥ ``steps_per_mesh`` per mesh period.

        The step is also bounded by the period of the highest linear natural frequency (all
        contacts closed), so that it stays accurate at low speed.
        """
        w = max(self.speed_to_omega(abs(speed)), self._w_nat_max)
        h_max = 2.0 * math.pi / (w * self.params.steps_per_mesh)  # dimensionless
        return max(1, int(math.ceil(dt * self.params.omega_n / h_max - 1e-9)))

    def advance(self, state: np.ndarray, t0: float, n_samples: int, dt: float,
                speed0: float, speed1: float) -> Block:
        """Integrate one block with the event-locating RKB5 (one compiled call).

        The model's own kernel ``gp_rkb5_block`` (scalar state, cached compilation) gives the
        results of the generic ``rkb5_event_block(gp_rhs, gp_out, ...)`` to round-off.

        The speed (pinion, rad/s) ramps linearly from ``speed0`` to ``speed1``; internally
        ω = z_d Ω_d/ω_n and t = ω_n t̄. The step (``substeps`` per sample) keeps at least
        ``steps_per_mesh`` steps per mesh period at the larger of the two speeds; every crossing
        of a clearance edge (|x_j| = β_j) is located, so the scheme keeps its fifth order.
        The term F_i ω̇ cos φ of a speed ramp (ω̇ = dω/dt) is neglected: it is O(ω̇/ω²) smaller
        than the STE forcing (1e-5 for a 10 s run-up to ω = 1.5 at ω_n = 2π kHz).
        """
        if n_samples < 0 or dt <= 0.0:
            raise ValueError(f"n_samples, dt: need n_samples >= 0 and dt > 0 "
                             f"(got {n_samples}, {dt:g})")
        Y = np.empty((n_samples, N_OUT))
        if n_samples == 0:
            return Block(t=np.empty(0), y=Y)
        wn = self.params.omega_n
        sub = self.substeps(dt, max(abs(speed0), abs(speed1)))
        w0, w1 = self.speed_to_omega(speed0), self.speed_to_omega(speed1)
        good, _ = gp_rkb5_block(state, t0 * wn, dt * wn, n_samples, sub, self._p, w0, w1, Y)
        t = t0 + dt * np.arange(1, n_samples + 1)
        if good < n_samples or not np.all(np.abs(state[:6]) < _X_MAX):
            tb = float(t[min(good, n_samples - 1)])
            raise DivergenceError(self.name, tb, "state non-finite or |x| > 1e6 b")
        return Block(t=t, y=Y)

    # ------------------------------------------------------------------ dimensionless tools
    def strobe(self, state: np.ndarray, omega: float, n_periods: int, n_per: int = 1,
               substeps: int | None = None) -> np.ndarray:
        """Advance ``n_periods`` excitation periods at constant ω; return the period-end states.

        Dimensionless fast path for studies and tests (no SI outputs kept): ``n_per`` output
        intervals per period times ``substeps`` steps (default: ``steps_per_mesh`` steps per
        period). ``state`` is updated in place. Returns an ``(n_periods, 7)`` array. The
        numbers are those of the generic ``rkb5_event_block`` to the last bit (the integrator
        of :meth:`lyapunov`), unlike :meth:`advance`, which rotates the STE phase.
        """
        if omega <= 0.0:
            raise ValueError(f"omega: must be > 0 (got {omega:g})")
        if substeps is None:
            substeps = max(1, int(math.ceil(self.params.steps_per_mesh / n_per)))
        P = np.empty((n_periods, N_STATE))
        done = _strobe_block(state, self._p, float(omega), int(n_periods), int(n_per),
                             int(substeps), P)
        if done < n_periods or not np.all(np.isfinite(P)):
            raise DivergenceError(self.name, 0.0, f"diverged after {done} excitation periods")
        return P

    def lyapunov(self, state: np.ndarray, t0: float, duration: float, speed: float) -> float:
        """Largest Lyapunov exponent [1/s] by Benettin on the tangent dynamics (state kept).

        Algorithm: the state and one tangent vector (in the 6-D (x, x') space) are advanced with
        the same RKB5 stages at ``steps_per_mesh`` steps per mesh period, locating every edge
        crossing; the tangent uses the constant Jacobian of the current contact piece. The
        dead-zone force is continuous, so the saltation matrix at a contact change is the
        identity and the tangent needs no jump (module ``rotor_twin.integrate.events``). The
        vector is renormalised once per mesh period and λ = Σ log|v| / duration, converted from
        1/t to 1/s by ω_n. Choose ``duration`` ≥ a few hundred mesh periods after the transient
        (pass a settled ``state``); the estimate converges like 1/duration.
        """
        if duration <= 0.0:
            raise ValueError(f"duration: must be > 0 (got {duration:g}) [s]")
        omega = self.speed_to_omega(speed)
        if omega <= 0.0:
            raise ValueError(f"speed: must be > 0 (got {speed:g}) [rad/s]")
        lam = self.lyapunov_dimensionless(state.copy(), omega, duration * self.params.omega_n)
        return lam * self.params.omega_n

    def lyapunov_dimensionless(self, state: np.ndarray, omega: float, duration: float) -> float:
        """Largest Lyapunov exponent in 1/t (t = ω_n t̄) over ``duration`` (dimensionless)."""
        N = self.params.steps_per_mesh
        h = 2.0 * math.pi / (omega * N)
        n_steps = max(N, int(round(duration / h)))
        v0 = np.array([1.0, -0.7, 0.4, 0.3, 0.2, -0.5, 0.0])
        lam, ok = rkb5_event_benettin(gp_rhs, gp_jac, state, _POS, _VEL, self._lo, self._hi, 0.0,
                                      h, n_steps, N, self._p, float(omega), v0, _BOUND)
        if not ok:
            raise DivergenceError(self.name, 0.0, "Benettin integration diverged")
        return float(lam)

    def _linear_omegas(self) -> np.ndarray:
        """Dimensionless linear natural frequencies with every contact closed (ascending)."""
        M, _, K = self.params.matrices()
        ev = np.linalg.eigvals(np.linalg.solve(M, K))
        return np.sort(np.sqrt(np.abs(ev.real)))

    def natural_frequencies(self) -> dict[str, float]:
        """Linear natural frequencies [Hz], all contacts closed (eig of M⁻¹K, eq. 14), and f_n."""
        w = self._linear_omegas() * self.params.omega_n / (2.0 * math.pi)
        out = {f"f_nat{i + 1}": float(v) for i, v in enumerate(w)}
        out["f_n"] = self.params.omega_n / (2.0 * math.pi)
        return out

    def base_frequencies(self, speed: float | None = None) -> dict[str, float]:
        """Mesh frequency and the two gear rotation frequencies [Hz]."""
        s = self.nominal_speed if speed is None else speed
        P = self.params
        return {"f_mesh": P.z_d * s / (2.0 * math.pi), "f_gear_d": s / (2.0 * math.pi),
                "f_gear_p": s * P.z_d / P.z_p / (2.0 * math.pi)}

    def rhs_numpy(self, t: float, y: np.ndarray, speed: float) -> np.ndarray:
        """Pure-numpy eq. (11): dy/dt̄ [per second] of the state at pinion speed ``speed``.

        Uses the true piecewise dead zones (no frozen piece), for reference integrations with
        ``solve_ivp`` over SI time (``y`` is the model state, as in :meth:`advance`).
        """
        P = self.params
        w = self.speed_to_omega(speed)
        f = lambda x, b: x - np.clip(x, -b, b)  # noqa: E731  (eq. 12)
        fd, fp, fr = f(y[0], P.beta_d), f(y[1], P.beta_p), f(y[2], P.beta_r)
        exc = -P.F_i * w * w * np.sin(y[6] + P.psi_i) + P.F_o * np.sin(y[6] + P.psi_o)
        ad = -P.F_d - 2 * P.zeta11 * y[3] - 2 * P.zeta13 * y[5] - P.k11 * fd - P.k13 * fr
        ap = P.F_p - 2 * P.zeta22 * y[4] + 2 * P.zeta23 * y[5] - P.k22 * fp + P.k23 * fr
        ar = P.F_Ro + exc - 2 * P.zeta33 * y[5] - fr + ad - P.M32 * ap
        return P.omega_n * np.array([y[3], y[4], y[5], ad, ap, ar, w])

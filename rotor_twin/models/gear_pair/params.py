"""Parameters of the paper 002 gear pair: the dimensionless groups of eq. (10) and the SI scaling.

The paper gives only ``k11 = k22``, ``F_i`` and ``ζ33`` (Fig. 6 caption); every other value is a
documented choice (the ``doc`` of each field, ``docs/models/gear_pair.md``). The module also
holds the layout of the packed parameter vector that the compiled kernels read.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rotor_twin.parameters import param

__all__ = ["NP", "GearPairParams"]

# packed parameter vector p (see GearPairParams.packed); the first 18 entries are the
# dimensionless coefficients of eq. (11) that the right-hand side reads (equations.coefficients)
(K11, K22, K13, K23, Z11, Z22, Z33, FI, FD, FP, FRO, FO, PSI_I, PSI_O, BD, BP, BR, M32, B, WN,
 MD, MP, ME, ZD, ZP, GD, GP) = range(27)
NP = 27
"""Length of the packed parameter vector."""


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
        """The parameter vector p of the compiled kernels (indices: the module constants)."""
        p = np.empty(NP)
        p[K11], p[K22], p[K13], p[K23] = self.k11, self.k22, self.k13, self.k23
        p[Z11], p[Z22], p[Z33] = self.zeta11, self.zeta22, self.zeta33
        p[FI], p[FD], p[FP], p[FRO], p[FO] = self.F_i, self.F_d, self.F_p, self.F_Ro, self.F_o
        p[PSI_I], p[PSI_O] = self.psi_i, self.psi_o
        p[BD], p[BP], p[BR], p[M32] = self.beta_d, self.beta_p, self.beta_r, self.M32
        p[B], p[WN] = self.b_c, self.omega_n
        p[MD], p[MP], p[ME] = self.m_d, self.m_p, self.m_e
        p[ZD], p[ZP] = float(self.z_d), float(self.z_p)
        p[GD] = self.m_e * self.R_d / self.I_d   # δθ_d per metre of x̄_R
        p[GP] = self.m_e * self.R_p / self.I_p   # -δθ_p per metre of x̄_R
        return p

    def matrices(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """M, C, K of eq. (14) (dimensionless)."""
        M = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [-1.0, self.M32, 1.0]])
        C = 2.0 * np.array([[self.zeta11, 0.0, self.zeta13], [0.0, self.zeta22, -self.zeta23],
                            [0.0, 0.0, self.zeta33]])
        K = np.array([[self.k11, 0.0, self.k13], [0.0, self.k22, -self.k23], [0.0, 0.0, 1.0]])
        return M, C, K

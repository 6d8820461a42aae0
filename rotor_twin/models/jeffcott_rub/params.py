"""Parameters of the Jeffcott rotor with rotor–stator rub, and the packed parameter vector.

The classic rub papers (Black 1968; Choy & Padovan 1987; Muszynska 1989, 2005) work with
nondimensional groups and print no single rotor, so every number here is *chosen* (each
``doc`` says so): a 10 kg disc on a shaft of 1 MN/m (ω_n = 316 rad/s, 50.3 Hz), 5 % damping
(a rotor on damped bearings), 100 µm unbalance eccentricity, a 0.2 mm radial clearance to a
rigid stator ring, a contact stiffness ten times the shaft's and a smooth contact (μ = 0.05).
With these the forward synchronous full rub is stable near ω_n, and dry friction (μ = 0.2)
turns it into backward whirl. The derived constants (ω_n, c, the contact frequency) are
properties computed from these, never typed. See ``docs/models/jeffcott_rub.md``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rotor_twin.parameters import param

__all__ = ["N_PACKED", "P_C", "P_DELTA", "P_E", "P_K", "P_KS", "P_M", "P_MU", "P_R", "P_VS",
           "JeffcottRubParams"]

_CH = "not in the papers: chosen"

# indices of the packed parameter vector p the compiled equations read (JeffcottRubParams.packed)
P_M, P_K, P_C, P_E, P_DELTA, P_KS, P_MU, P_R, P_VS = range(9)
N_PACKED = 9


@dataclass(frozen=True)
class JeffcottRubParams:
    """Parameters of :class:`~rotor_twin.models.jeffcott_rub.JeffcottRub` (SI units)."""

    m: float = param(10.0, unit="kg", symbol="m", source=_CH, lo=0.0, lo_open=True,
                     doc=f"disc mass (the shaft is massless) ({_CH})")
    k: float = param(1.0e6, unit="N/m", symbol="k", source=_CH, lo=0.0, lo_open=True,
                     doc=f"lateral shaft stiffness at the disc ({_CH}; ω_n = sqrt(k/m))")
    zeta: float = param(0.05, unit="1", symbol="ζ", source=_CH, lo=0.0, hi=1.0,
                        doc=f"viscous damping ratio, c = 2 ζ sqrt(k m) ({_CH}: a rotor on "
                            "damped bearings)")
    e: float = param(100e-6, unit="m", symbol="e", source=_CH, lo=0.0, hi=1e-2,
                     doc=f"unbalance eccentricity of the disc's mass centre ({_CH})")
    delta: float = param(0.2e-3, unit="m", symbol="δ", source=_CH, lo=0.0, lo_open=True,
                         hi=0.1, doc=f"radial clearance between disc and stator ring ({_CH})")
    k_s: float = param(1.0e7, unit="N/m", symbol="k_s", source=_CH, lo=0.0, hi=1e10,
                       doc="radial contact stiffness of the stator, F_N = k_s (r - δ) "
                           f"({_CH}: 10 k, a stiff stator ring)")
    mu: float = param(0.05, unit="1", symbol="μ", source=_CH, lo=0.0, hi=2.0,
                      doc=f"Coulomb friction coefficient at the contact ({_CH}: a smooth, "
                          "lubricated contact; dry steel on steel is 0.2-0.3)")
    R: float = param(0.05, unit="m", symbol="R", source=_CH, lo=0.0, lo_open=True,
                     doc=f"disc radius at the contact (surface speed R Ω) ({_CH})")
    v_s: float = param(0.01, unit="m/s", symbol="v_s", source=_CH, lo=0.0, lo_open=True,
                       doc="regularisation velocity of the friction law tanh(v_rel/v_s) "
                           f"({_CH}: 1/1500 of the surface speed R Ω at 300 rad/s)")
    Omega: float = param(150.0, unit="rad/s", symbol="Ω", source=_CH, lo=0.0, hi=1.0e4,
                         doc="rotation speed (the speed parameter); default about ω_n/2, "
                             "below the clearance")
    h_max: float = param(5e-5, unit="s", lo=1e-8, hi=1e-3,
                         doc="not in the papers: largest RK4 step (ω_c h = 0.052 with the "
                             "contact frequency ω_c = sqrt((k + k_s)/m) of the defaults; "
                             "two steps per sample at 10 kHz)")
    r_max: float = param(0.01, unit="m", lo=0.0, lo_open=True,
                         doc="not in the papers: a radius beyond this raises DivergenceError")

    def validate(self) -> None:
        """Cross-field checks (raise ``ValueError('key: message')``)."""
        if not self.r_max > self.delta:
            raise ValueError(f"r_max: must be > delta = {self.delta:g} (got {self.r_max:g}) [m]")

    # ---------------------------------------------------------------- derived constants
    @property
    def omega_n(self) -> float:
        """Natural frequency without contact, ω_n = sqrt(k/m) [rad/s] (eq. 6)."""
        return math.sqrt(self.k / self.m)

    @property
    def c(self) -> float:
        """Viscous damping coefficient c = 2 ζ sqrt(k m) [N s/m]."""
        return 2.0 * self.zeta * math.sqrt(self.k * self.m)

    @property
    def omega_c(self) -> float:
        """Natural frequency in deep contact, sqrt((k + k_s)/m) [rad/s] (sets the RK4 step)."""
        return math.sqrt((self.k + self.k_s) / self.m)

    def packed(self) -> np.ndarray:
        """The float64 parameter vector p of the compiled equations (indices ``P_*``)."""
        p = np.empty(N_PACKED)
        p[P_M], p[P_K], p[P_C], p[P_E] = self.m, self.k, self.c, self.e
        p[P_DELTA], p[P_KS], p[P_MU] = self.delta, self.k_s, self.mu
        p[P_R], p[P_VS] = self.R, self.v_s
        return p

"""The Jeffcott (Laval) rotor with rotor–stator rub as a :class:`DrivetrainModel`.

A disc of mass m on a massless shaft (stiffness k, viscous damping c), unbalance eccentricity e,
turning at Ω inside a rigid stator ring with radial clearance δ; beyond the clearance a contact
spring k_s and Coulomb friction μ act (eqs. (1)–(4) of :mod:`.equations`). The classic
references: H. F. Black, "Interaction of a whirling rotor with a vibrating stator across a
clearance annulus", J. Mech. Eng. Sci. 10 (1968) 1–12; F. K. Choy, J. Padovan, "Non-linear
transient analysis of rotor-casing rub events", J. Sound Vib. 113 (1987) 529–545;
A. Muszynska, "Rotor-to-stationary element rub-related vibration phenomena in rotating
machinery", Shock Vib. Dig. 21 (1989) 3–11, and "Rotordynamics" (CRC, 2005);
D. E. Bently, C. T. Hatch, "Fundamentals of Rotating Machinery Diagnostics" (2002).
The state is ``(x, y, ẋ, ẏ, θ)`` in SI; θ is integrated (θ̇ = Ω) so ramps keep a continuous phase.
"""
from __future__ import annotations

import math

import numpy as np

from rotor_twin.models.base import Block, Channel, DivergenceError, DrivetrainModel, Shaft
from rotor_twin.models.jeffcott_rub.equations import N_OUT, N_STATE, jac_array, rhs_array
from rotor_twin.models.jeffcott_rub.kernel import jr_benettin, jr_block
from rotor_twin.models.jeffcott_rub.params import JeffcottRubParams

__all__ = ["JeffcottRub"]


class JeffcottRub(DrivetrainModel):
    """Jeffcott rotor with rotor–stator rub (Black 1968; Choy & Padovan 1987; Muszynska 1989)."""

    name = "jeffcott_rub"
    paper = ("Jeffcott rotor with rotor-stator rub: H. F. Black, J. Mech. Eng. Sci. 10 (1968) "
             "1-12; F. K. Choy, J. Padovan, J. Sound Vib. 113 (1987) 529-545; A. Muszynska, "
             "Shock Vib. Dig. 21 (1989) 3-11")
    params_type = JeffcottRubParams
    speed_parameter = "Omega"
    speed_unit = "rad/s"
    strobe_channels = ("x_disc", "y_disc")

    def __init__(self, params: JeffcottRubParams | None = None) -> None:
        super().__init__(params if params is not None else JeffcottRubParams())
        self.params: JeffcottRubParams
        self.params.validate()
        self._p = self.params.packed()

    # ------------------------------------------------------------------ interface
    @property
    def channels(self) -> tuple[Channel, ...]:
        """Disc displacement, velocity, shaft force, contact forces, slip velocity, θ, Ω."""
        return (
            Channel("x_disc", "m", "position", "disc_x", "horizontal displacement of the disc"),
            Channel("y_disc", "m", "position", "disc_y", "vertical displacement of the disc"),
            Channel("vx_disc", "m/s", "velocity", "disc_x", "horizontal velocity of the disc"),
            Channel("vy_disc", "m/s", "velocity", "disc_y", "vertical velocity of the disc"),
            Channel("Fx_shaft", "N", "effort", "disc_x",
                    "shaft (bearing) force on the disc, -k x - c x' (eq. 5)"),
            Channel("Fy_shaft", "N", "effort", "disc_y",
                    "shaft (bearing) force on the disc, -k y - c y' (eq. 5)"),
            Channel("F_N", "N", "other", "", "contact normal force k_s (r - delta), eq. (2)"),
            Channel("F_f", "N", "other", "",
                    "friction force along the counter-clockwise tangent, -mu F_N sigma, eq. (4)"),
            Channel("Fx_contact", "N", "other", "", "stator force on the disc, x, eq. (4)"),
            Channel("Fy_contact", "N", "other", "", "stator force on the disc, y, eq. (4)"),
            Channel("v_rel", "m/s", "other", "",
                    "slip velocity of the disc surface over the stator, eq. (3)"),
            Channel("theta_rotor", "rad", "angle", "rotor", "shaft angle θ (unwrapped)"),
            Channel("Omega_rotor", "rad/s", "speed", "rotor", "shaft speed Ω"),
        )

    @property
    def shafts(self) -> tuple[Shaft, ...]:
        """One keyphasor: the rotor."""
        return (Shaft("rotor", "theta_rotor", "Omega_rotor"),)

    @property
    def n_state(self) -> int:
        """State (x, y, ẋ, ẏ, θ): 5."""
        return N_STATE

    def packed(self) -> np.ndarray:
        """A float64 copy of the parameter vector the kernels read."""
        return self._p.copy()

    def equilibrium(self, speed: float | None = None) -> np.ndarray:
        """The static equilibrium: the centred disc at rest, θ = 0 (no gravity in this model).

        Gravity is left out as in the classic rub analyses (a vertical rotor, or the static
        sag taken out of the clearance); the unbalance drives the whirl from here.
        """
        return np.zeros(N_STATE)

    def initial_state(self) -> np.ndarray:
        """The static equilibrium (the unbalance starts the whirl)."""
        return self.equilibrium()

    def substeps(self, dt: float) -> int:
        """RK4 steps per output interval ``dt``: ceil(dt / h_max)."""
        return max(1, int(math.ceil(dt / self.params.h_max - 1e-9)))

    def advance(self, state: np.ndarray, t0: float, n_samples: int, dt: float,
                speed0: float, speed1: float) -> Block:
        """Integrate one block with the compiled fixed-step RK4 (:func:`.kernel.jr_block`).

        ``ceil(dt/h_max)`` equal RK4 steps per output sample. The contact force (2) has a kink
        at r = δ (continuous force, jump of its slope k_s): RK4 steps across it lose their
        fourth order locally; with h ω_c ≤ 0.06 the error stays far below the tests' 1e-3
        (``tests/models/jeffcott_rub``: step halving).
        """
        if state.shape != (N_STATE,):
            raise ValueError(f"state: must have shape ({N_STATE},) (got {state.shape})")
        if n_samples < 1 or not dt > 0:
            raise ValueError(f"n_samples, dt: must be >= 1 and > 0 (got {n_samples}, {dt})")
        Y = np.empty((n_samples, N_OUT))
        y = np.array(state, dtype=np.float64)
        good = jr_block(y, float(t0), float(dt), int(n_samples), self.substeps(dt), self._p,
                        float(speed0), float(speed1), Y, 1e12)
        t = t0 + dt * np.arange(1, n_samples + 1)
        if good < n_samples:
            raise DivergenceError(self.name, float(t[good]), "non-finite state")
        rmax = self.params.r_max
        big = Y[:, 0] ** 2 + Y[:, 1] ** 2 > rmax * rmax
        if big.any():
            i = int(np.argmax(big))
            raise DivergenceError(self.name, float(t[i]), f"r > r_max = {rmax:g} m")
        state[:] = y
        return Block(t=t, y=Y)

    def lyapunov(self, state: np.ndarray, t0: float, duration: float, speed: float) -> float:
        """Largest Lyapunov exponent [1/s] by Benettin on the tangent map :func:`.equations.jv`.

        State and one tangent vector are integrated by RK4 at a step ≤ ``h_max``
        (:func:`.kernel.jr_benettin`), renormalised every 20 steps. The tangent vector starts
        as (1, 1, ω_n, ω_n, 0): its θ component is zero and stays zero (θ̇ = Ω does not depend
        on the state), so the neutral direction of the forcing phase is excluded and the result
        is the largest exponent of the orbit itself: on a stable periodic (synchronous) orbit
        the largest Floquet exponent (−ζ ω_n without contact), ≈ 0 on a self-excited whirl
        (its phase is neutral), > 0 on chaos. It converges like 1/duration; take ``duration``
        ≥ 2 s (100 periods of ω_n). ``state`` is advanced by ``duration``.
        """
        if not duration > 0:
            raise ValueError(f"duration: must be > 0 (got {duration})")
        n = max(40, 20 * int(math.ceil(duration / self.params.h_max / 20)))
        h = duration / n
        wn = self.params.omega_n
        v0 = np.array([1.0, 1.0, wn, wn, 0.0])
        y = np.array(state, dtype=np.float64)
        lam, ok = jr_benettin(y, h, n, 20, self._p, float(speed), v0)
        if not ok or not np.all(np.isfinite(y)):
            raise DivergenceError(self.name, t0 + duration, "tangent dynamics diverged")
        state[:] = y
        return float(lam)

    # ------------------------------------------------------------------ extras
    def base_frequencies(self, speed: float | None = None) -> dict[str, float]:
        """f_rotor = Ω/2π [Hz]."""
        s = self.nominal_speed if speed is None else speed
        return {"f_rotor": s / (2.0 * math.pi)}

    def natural_frequencies(self) -> dict[str, float]:
        """f_n = ω_n/2π without contact and f_c = sqrt((k + k_s)/m)/2π in deep contact [Hz]."""
        return {"f_n": self.params.omega_n / (2.0 * math.pi),
                "f_c": self.params.omega_c / (2.0 * math.pi)}

    def rhs(self, y: np.ndarray, speed: float | None = None, t: float = 0.0) -> np.ndarray:
        """d(x, y, ẋ, ẏ, θ)/dt of eq. (1) at ``y`` (the compiled :func:`.equations.rhs_array`)."""
        s = self.nominal_speed if speed is None else speed
        d = np.empty(N_STATE)
        rhs_array(np.asarray(y, dtype=np.float64), float(s), self._p, d)
        return d

    def jacobian(self, y: np.ndarray, speed: float | None = None, t: float = 0.0) -> np.ndarray:
        """The 5x5 Jacobian at state ``y`` (the compiled :func:`.equations.jac_array`)."""
        s = self.nominal_speed if speed is None else speed
        J = np.empty((N_STATE, N_STATE))
        jac_array(np.asarray(y, dtype=np.float64), float(s), self._p, J)
        return J

"""Paper 002: spur gear pair on bearings with bearing clearances and gear backlash.

"Analysis on effect of excitation frequency on nonlinear characteristics of a gear pair system
based on numerical simulation" (authors and venue not in the provided text).

Four-DOF lumped model (eq. 1, ``θ_d, θ_p, x̄_d, x̄_p``): driving gear d and driven gear p on
bearings with linear viscous damping and a stiffness acting through a clearance (dead zone),
meshing through a stiffness ``k_r`` acting through the backlash and a mesh damper ``c_r``,
excited by the static transmission error (STE) ``ē(t)``. The rigid-body rotation is removed with
``x̄_R = R_d θ_d − R_p θ_p`` (eq. 8), and eq. (10) makes the system dimensionless
(``x = x̄/b``, ``t = ω_n t̄``, ``ω_n = √(k_r/m_e)``), giving eqs. (11)-(14) (``equations``).

``x_r`` is the dynamic transmission error (DTE, eq. 3), ω the dimensionless excitation (mesh)
frequency, the paper's bifurcation parameter ``ω_i``. The state is
``(x_d, x_p, x_r, x_d', x_p', x_r', φ)`` (dimensionless, primes d/dt) with the mesh phase φ
(φ' = ω) integrated so that speed ramps keep a continuous phase. Outputs are SI through the
scaling documented in :class:`GearPairParams`. Every reconstruction is listed in
``docs/models/gear_pair.md``.
"""
from __future__ import annotations

import math

import numpy as np

from rotor_twin.models.base import Block, Channel, DivergenceError, DrivetrainModel, Shaft
from rotor_twin.models.gear_pair.equations import N_OUT, N_STATE, coefficients, field
from rotor_twin.models.gear_pair.kernel import X_MAX, lyapunov_exponent, rkb5_block, strobe_states
from rotor_twin.models.gear_pair.params import GearPairParams
from rotor_twin.models.piecewise import backlash_region

__all__ = ["GearPair"]

_FIELD = field.py_func  # the equations, run by the interpreter (rhs_numpy)
_COEFFICIENTS = coefficients.py_func
_V0 = (1.0, -0.7, 0.4, 0.3, 0.2, -0.5, 0.0)  # the tangent Benettin starts from


class GearPair(DrivetrainModel):
    """Spur gear pair with bearing clearances and backlash (paper 002, eqs. 11-14)."""

    name = "gear_pair"
    paper = ("Analysis on effect of excitation frequency on nonlinear characteristics of a gear "
             "pair system based on numerical simulation (paper 002)")
    params_type = GearPairParams
    speed_parameter = "Omega_d"
    speed_unit = "rad/s"
    strobe_channels = ("dte", "dte_rate")

    def __init__(self, params: GearPairParams | None = None) -> None:
        super().__init__(params if params is not None else GearPairParams())
        self.params: GearPairParams
        self.params.validate()
        self._p = self.params.packed()
        self._coef = _COEFFICIENTS(self._p.tolist())  # (c, fo) of equations.field
        self._w_nat_max = float(np.max(self._linear_omegas()))

    # --------------------------------------------------------------------------- contract
    @property
    def n_state(self) -> int:
        """7: (x_d, x_p, x_r, x_d', x_p', x_r', φ), dimensionless."""
        return N_STATE

    def packed(self) -> np.ndarray:
        """A copy of the parameter vector of the kernels (``GearPairParams.packed``)."""
        return self._p.copy()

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
        return (Shaft("mesh", "phi_mesh", "omega_mesh", events=False),
                Shaft("gear_d", "theta_d", "Omega_d"), Shaft("gear_p", "theta_p", "Omega_p"))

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

    def equilibrium(self, speed: float | None = None) -> np.ndarray:
        """Static state of eq. (11) without the STE: f_r = F_Ro, k11 f_d = -F_d - k13 F_Ro, ...

        The static loads do not depend on the speed, so neither does this state (φ = 0).
        """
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
        y = self.equilibrium()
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
        """Integrate one block with the event-locating RKB5 (one call of ``kernel.rkb5_block``).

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
        good, _ = rkb5_block(state, dt * wn, n_samples, sub, self._p, w0, w1, Y)
        t = t0 + dt * np.arange(1, n_samples + 1)
        if good < n_samples or not np.all(np.abs(state[:6]) < X_MAX):
            tb = float(t[min(good, n_samples - 1)])
            raise DivergenceError(self.name, tb, "state non-finite or |x| > 1e6 b")
        return Block(t=t, y=Y)

    def stroboscopic(self, state: np.ndarray, speed: float, n_periods: int,
                     t0: float = 0.0) -> np.ndarray:
        """States at the ends of ``n_periods`` mesh periods at constant ``speed`` (one call).

        The numbers of :meth:`advance` over one mesh period at a time (the base protocol), to
        the last bit, without a Python round trip per period. ``state`` is advanced in place.
        """
        if n_periods < 0:
            raise ValueError(f"n_periods: must be >= 0 (got {n_periods})")
        T = self.strobe_period(speed)
        P = np.empty((n_periods, N_STATE))
        sub = self.substeps(T, abs(speed))
        done = strobe_states(state, self._p, T * self.params.omega_n, 1, sub,
                             self.speed_to_omega(speed), int(n_periods), P, False, X_MAX)
        if done < n_periods:
            raise DivergenceError(self.name, t0 + (done + 1) * T,
                                  "state non-finite or |x| > 1e6 b")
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
        """Largest Lyapunov exponent in 1/t (t = ω_n t̄) over ``duration`` (dimensionless).

        ``state`` is advanced in place (``kernel.lyapunov_exponent``).
        """
        N = self.params.steps_per_mesh
        h = 2.0 * math.pi / (omega * N)
        n_steps = max(N, int(round(duration / h)))
        lam, ok = lyapunov_exponent(state, self._p, float(omega), h, n_steps, N, np.array(_V0))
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
        """dy/dt̄ [per second] of the state at pinion speed ``speed``, run by the interpreter.

        ``equations.field`` (not compiled) with the true regions of the dead zones (no frozen
        piece), for reference integrations with ``solve_ivp`` over SI time (``y`` is the model
        state, as in :meth:`advance`).
        """
        P = self.params
        u = tuple(float(v) for v in y)
        mode = (backlash_region(u[0], P.beta_d), backlash_region(u[1], P.beta_p),
                backlash_region(u[2], P.beta_r))
        sn = math.sin(u[6] + P.psi_i)
        du = _FIELD(u, sn, self.speed_to_omega(speed), mode, *self._coef)
        return P.omega_n * np.array(du)

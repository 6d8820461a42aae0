"""The gear-coupling rotor of Brommundt (2004) as a drivetrain model (eq. (1), SI).

E. Brommundt, "High-Order Sub-Harmonic Synchronisation in a Rotor System with a Gear Coupling",
Technische Mechanik 24 (2004) 242-253.

A rigid massless shaft 1 (turbine disk ``dk`` with eccentricity ``e_U``) runs in a rigid bearing A
and a spring-dashpot suspended bearing B, and drives shaft 2 (rigid bearing C) through a crowned
gear coupling ``gc``. The Coulomb friction on the sliding coupling teeth, regularised by
``tanh(v/v*)``, acts like rotating damping and self-excites a forward whirl near the second
natural frequency; the unbalance adds forcing at the rotation speed Ω, and the two interact on a
2-torus (quasi-periodic motion or m:n frequency locking). The equation of motion is in
:mod:`.equations`, the parameters in :mod:`.params`, the compiled kernels in :mod:`.kernel`.
The state is ``(x, y, x', y', Φ)`` in SI (m, m/s, rad); Φ is integrated so that speed ramps keep
a continuous phase (for constant Ω it equals Ω t as in the paper). The reconstructions of the
garbled formulas are documented in ``docs/models/gear_coupling_rotor.md``.
"""
from __future__ import annotations

import math

import numpy as np

from rotor_twin.models.base import Block, Channel, DivergenceError, DrivetrainModel, Shaft
from rotor_twin.models.gear_coupling_rotor.equations import N_OUT, gc_jac, gc_rhs
from rotor_twin.models.gear_coupling_rotor.kernel import gc_benettin, gc_rk4_block
from rotor_twin.models.gear_coupling_rotor.params import I_EU, GearCouplingParams
from rotor_twin.models.gear_coupling_rotor.stationary import linear_modes, stationary_solution

__all__ = ["GearCouplingRotor"]


class GearCouplingRotor(DrivetrainModel):
    """Brommundt (2004) gear-coupling rotor, eq. (1); state (x, y, x', y', Φ) in SI."""

    name = "gear_coupling_rotor"
    paper = ("E. Brommundt, High-Order Sub-Harmonic Synchronisation in a Rotor System with a "
             "Gear Coupling, Technische Mechanik 24 (2004) 242-253")
    params_type = GearCouplingParams
    speed_parameter = "Omega"
    speed_unit = "rad/s"
    strobe_channels = ("x_B", "y_B")
    """The stroboscopic points of Sect. 4 (Figs. 8, 9) are drawn in the (x, y) plane of B."""

    def __init__(self, params: GearCouplingParams | None = None) -> None:
        super().__init__(params if params is not None else GearCouplingParams())
        self.params: GearCouplingParams
        self.params.validate()
        self._p = self.params.packed()
        self.last_steps = 0

    # --------------------------------------------------------------------------- contract
    @property
    def channels(self) -> tuple[Channel, ...]:
        """x_B, y_B, vx_B, vy_B, Fx_B, Fy_B, Fx_f, Fy_f, v_slip, theta_rotor, Omega_rotor, P_f,
        alpha_gc (:func:`~.equations.outputs`)."""
        return (
            Channel("x_B", "m", "position", "bearing_B_x",
                    "horizontal displacement of bearing B"),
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
    def n_state(self) -> int:
        """5: (x, y, x', y', Φ)."""
        return 5

    def packed(self) -> np.ndarray:
        """A copy of the parameter vector p the kernels read (:meth:`GearCouplingParams.packed`)."""
        return self._p.copy()

    @property
    def h_stiff(self) -> float:
        """RK4 step [s] that is stable while the coupling sticks: h_cap/λ_stiff (≈ 5.4 µs)."""
        return self.params.h_stiff

    def equilibrium(self, speed: float | None = None) -> np.ndarray:
        """The stationary solution u0 of eqs. (10), (11) at ``speed`` as a state, Φ = 0.

        The displacement of :func:`~.stationary.stationary_solution` (of the balanced system,
        e_U = 0; it also gives the stability), with zero velocities.
        """
        st = stationary_solution(self.params, self.nominal_speed if speed is None else speed)
        return np.array([st.x0, st.y0, 0.0, 0.0, 0.0])

    def initial_state(self) -> np.ndarray:
        """The stationary solution (10), (11) at the nominal Ω, offset by ``delta0`` in x."""
        y = self.equilibrium(self.nominal_speed)
        y[0] += self.params.delta0
        return y

    def advance(self, state: np.ndarray, t0: float, n_samples: int, dt: float,
                speed0: float, speed1: float) -> Block:
        """Integrate one block: one call of the compiled, stability-capped RK4.

        The kernel is :func:`~.kernel.gc_rk4_block`, RK4 with the state and stages in
        registers (numba-cached).

        Step choice (measured, see the model doc): the accuracy step ``h_max`` (default 25 µs:
        Ω h ≤ 0.05 at Ω_N, ω_S h ≈ 0.02; halving it changes a 1 s trajectory by < 1e-6 e_R on
        the limit cycle) while the coupling slides, capped step by step by the stability bound
        h_cap/λ_loc (:func:`~.equations.step_cap`) where the tanh friction gets stiff. Near
        sticking (v ≲ v*) the rotating-frame velocity decays at λ_stiff = (M_F/l2)/(m v*)
        ≈ 3.7e5 1/s, and RK4 needs h λ < 2.78, so the step drops to :attr:`h_stiff` ≈ 5.4 µs
        only during those phases (the Sect. 4 orbits touch v < v* briefly every cycle; the
        self-excited cycle never does, v ≥ 300 v*).
        ``last_steps`` holds the number of RK4 steps of the last block.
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
        lam = linear_modes(self.params, self.nominal_speed).eigenvalues
        return {"f_1": float(lam[0].imag / (2 * math.pi)),
                "f_2": float(lam[1].imag / (2 * math.pi))}

    def lyapunov(self, state: np.ndarray, t0: float, duration: float, speed: float,
                 discard: float = 0.2) -> float:
        """Largest Lyapunov exponent [1/s] by Benettin with the analytic tangent dynamics.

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

        The integrator is :func:`~.kernel.gc_benettin` (state, tangent vector and stages in
        registers, J·v without a matrix, numba-cached), which returns both log-growths from one
        pass; it is bit-identical to the generic Benettin integrator run for the discard span
        and again for the whole span (``tests/models/gear_coupling_rotor``).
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

    def stroboscopic(self, state: np.ndarray, speed: float, n_periods: int, t0: float = 0.0,
                     per_rev: int = 1, e_U: float | None = None,
                     align: bool = False) -> np.ndarray:
        """States at the ends of the next ``n_periods`` revolutions at constant ``speed``.

        The stroboscopic (Poincaré) samples of Sect. 4, one per revolution 2π/Ω
        (:meth:`strobe_period`), from the capped RK4 kernel of :meth:`advance` with
        ``per_rev`` output intervals per revolution (only the last of each is kept; the
        default 1 gives the states of the interface's default, :meth:`advance` one period
        at a time, to round-off). With ``align`` the state is first integrated to the next
        Φ ≡ 0 (mod 2π) and Φ is reduced to [0, 2π), so the samples are at Φ = 2πk, the phase of
        :func:`~.studies.locked_orbit`. ``e_U`` overrides the eccentricity (``None``: the
        model's). ``t0`` only dates errors: the system is autonomous in t. ``state`` is
        advanced in place; returns an ``(n_periods, 5)`` array. Raises
        :class:`DivergenceError` like :meth:`advance`.
        """
        if n_periods < 0:
            raise ValueError(f"n_periods: must be >= 0 (got {n_periods})")
        if per_rev < 1:
            raise ValueError(f"per_rev: must be >= 1 (got {per_rev})")
        p = self._p.copy()
        if e_U is not None:
            p[I_EU] = e_U
        s = float(speed)
        T = self.strobe_period(s)
        x_max = self.params.x_max
        y = np.array(state, dtype=np.float64)
        Y = np.empty((per_rev, N_OUT))
        if align:
            rem = (-y[4]) % (2.0 * math.pi)
            if rem > 1e-9:
                good, _ = gc_rk4_block(y, 0.0, rem / s, 1, self.params.h_max, p, s, s, Y, 1e12,
                                       True)
                if good < 1:
                    raise DivergenceError(self.name, t0, "strobe alignment: non-finite state")
            y[4] -= 2.0 * math.pi * round(y[4] / (2.0 * math.pi))
        dt = 2.0 * math.pi / s / per_rev
        out = np.empty((n_periods, 5))
        for k in range(n_periods):
            good, _ = gc_rk4_block(y, 0.0, dt, per_rev, self.params.h_max, p, s, s, Y, 1e12,
                                   True)
            if good < per_rev or not np.all(np.isfinite(y)):
                raise DivergenceError(self.name, t0 + (k + 1) * T, "non-finite state")
            if abs(y[0]) > x_max or abs(y[1]) > x_max:
                raise DivergenceError(self.name, t0 + (k + 1) * T,
                                      f"|u_B| > x_max = {x_max:g} m")
            out[k] = y
        state[:] = y
        return out

    def rhs_numpy(self, t: float, y: np.ndarray, speed: float | None = None) -> np.ndarray:
        """dy/dt of eq. (1) as a numpy array (the compiled ``gc_rhs``; y (5,) or columns (5, k)).

        For ``scipy.integrate.solve_ivp`` and other numpy callers.
        """
        s = float(self.nominal_speed if speed is None else speed)
        y = np.asarray(y, dtype=np.float64)
        if y.ndim == 1:
            d = np.empty(5)
            gc_rhs(float(t), np.ascontiguousarray(y), s, self._p, d)
            return d
        cols = np.ascontiguousarray(y.T)
        out = np.empty_like(cols)
        for k in range(cols.shape[0]):
            gc_rhs(float(t), cols[k], s, self._p, out[k])
        return out.T

    def jacobian(self, y: np.ndarray, speed: float | None = None, t: float = 0.0) -> np.ndarray:
        """The 5x5 Jacobian of eq. (1) at state ``y`` (the compiled ``gc_jac``)."""
        s = self.nominal_speed if speed is None else speed
        J = np.empty((5, 5))
        gc_jac(t, np.asarray(y, dtype=float), float(s), self._p, J)
        return J

"""Spiral bevel gear pair, pure torsional system with backlash (paper 003): the model.

Paper 003: "Spiral Bevel Gears: bifurcation and chaos analyses of pure torsional system". A
helicopter-transmission spiral bevel gear (SBG) pair with backlash (contact loss and back-flank
contact), a time-varying mesh stiffness from nonlinear FE (drive and coast flank, Table 11) and
torsional shaft stiffness. Two models, selected by ``variant``:

* ``"sdof"``: the classical single-DOF model in the dynamic transmission error (DTE), Eq. (28),
  rigid shafts, damping ratio ``xi_sdof`` (paper §3.1: 0.024);
* ``"chain"``: the motor-pinion-gear chain with torsional shaft stiffness, Eqs. (22)-(24) (the
  4-DOF Eqs. (1)-(5) with the load inertia ``I_l`` taken as infinite, ``theta_l = 0``).

Mesh law, Eqs. (7)-(9): ``lambda = a (r_p phi_p - r_g theta_g)`` along the line of action, with
``a = cos(alpha) cos(beta)``; ``F_n = C_m (lambda' - e') + K_m(t) f(lambda - e)`` with the
backlash dead zone ``f`` of half-width ``b``; drive-flank stiffness ``K_m^F`` for
``lambda - e > b``, coast-flank stiffness ``K_m^R`` for ``lambda - e < -b``.

Internally the model integrates the nondimensional form of §2.1 (Eqs. 11-24,
:mod:`~rotor_twin.models.spiral_bevel.equations`): time ``tau = omega_n t`` with
``omega_n = sqrt(k0/m_eq)`` (Eq. 27), displacements along the line of action divided by ``b``.
Everything that leaves :meth:`SpiralBevel.advance` is SI. The integrator is the event-aware RK4
of :mod:`~rotor_twin.models.spiral_bevel.kernel` (the dead-zone edges are located, so the scheme
keeps fourth order); steps are a fixed fraction of the mesh period (``steps_per_mesh``) and of
the period of the highest mode (``steps_per_mode``).
"""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from rotor_twin.models.base import Block, Channel, DivergenceError, DrivetrainModel, Shaft
from rotor_twin.models.spiral_bevel.equations import region_chain, region_sdof, rhs_array
from rotor_twin.models.spiral_bevel.kernel import (
    chain_benettin,
    chain_block,
    sdof_benettin,
    sdof_block,
)
from rotor_twin.models.spiral_bevel.mesh_stiffness import fit_table11
from rotor_twin.models.spiral_bevel.modes import modal_analysis
from rotor_twin.models.spiral_bevel.params import SpiralBevelParams

__all__ = ["PAPER", "SpiralBevel"]

PAPER = ("Spiral Bevel Gears: bifurcation and chaos analyses of pure torsional system "
         "(seed 003)")

MAX_EVENTS = 4
"""Dead-zone edges located per RK4 step at most (a guard against chattering)."""

_COMMON = (
    Channel("dte", "m", "position", "mesh", "dynamic transmission error lambda (Eq. 7)"),
    Channel("dte_dot", "m/s", "velocity", "mesh", "DTE rate"),
    Channel("F_mesh", "N", "effort", "mesh", "mesh force along the line of action F_n (Eq. 8)"),
    Channel("x_mesh", "m", "other", "mesh",
            "mesh deflection lambda - e, the backlash-function argument (Eq. 9)"),
    Channel("contact", "1", "other", "mesh", "1 drive flank, 0 separated, -1 back flank"),
    Channel("K_mesh", "N/m", "other", "mesh", "stiffness of the flank in contact (0: separated)"),
    Channel("theta_mesh", "rad", "angle", "mesh", "integrated mesh phase"),
    Channel("omega_mesh", "rad/s", "speed", "mesh", "mesh angular frequency omega_m"),
    Channel("theta_p", "rad", "angle", "pinion", "pinion rotation (rigid + vibratory)"),
    Channel("Omega_p", "rad/s", "speed", "pinion", "pinion speed"),
    Channel("theta_g", "rad", "angle", "gear", "gear rotation (rigid + vibratory)"),
    Channel("Omega_g", "rad/s", "speed", "gear", "gear speed"),
)
_CHAIN = (
    Channel("theta_m", "rad", "angle", "motor", "motor rotation (rigid + vibratory)"),
    Channel("Omega_m", "rad/s", "speed", "motor", "motor speed"),
    Channel("twist_p", "rad", "position", "shaft_p", "pinion shaft twist phi_m - phi_p"),
    Channel("twist_rate_p", "rad/s", "velocity", "shaft_p", "pinion shaft twist rate"),
    Channel("T_shaft_p", "N m", "effort", "shaft_p", "pinion shaft torque (motor -> pinion)"),
    Channel("twist_g", "rad", "position", "shaft_g", "gear shaft twist theta_g - theta_l"),
    Channel("twist_rate_g", "rad/s", "velocity", "shaft_g", "gear shaft twist rate"),
    Channel("T_shaft_g", "N m", "effort", "shaft_g", "gear shaft torque (gear -> load)"),
)


class SpiralBevel(DrivetrainModel):
    """Spiral bevel gear pair with backlash: SDOF (Eq. 28) or motor-pinion-gear chain (Eqs. 22-24).
    """

    name = "spiral_bevel"
    paper = PAPER
    params_type = SpiralBevelParams
    speed_parameter = "Omega_p"
    speed_unit = "rad/s"
    strobe_channels = ("dte", "dte_dot")
    """Channels of the stroboscopic (Poincaré) section used by generic sweeps."""

    def __init__(self, params: SpiralBevelParams | None = None) -> None:
        params = SpiralBevelParams() if params is None else params
        params.validate()
        super().__init__(params)
        self.params: SpiralBevelParams = params
        self.fits = fit_table11(params.S)
        self._p = params.packed(self.fits)
        chain = params.variant == "chain"
        self._m = 7 if chain else 3
        self._block = chain_block if chain else sdof_block
        self._lyap = chain_benettin if chain else sdof_benettin
        self._classify = region_chain if chain else region_sdof
        self._channels = _COMMON + (_CHAIN if chain else ())
        # highest linear frequency at the stiffest mesh phase (nondimensional), for the step
        kmax = float(np.max(self.fits.K_F(np.linspace(0, 1, 200, endpoint=False))))
        kmax = params.k0 + params.K_m_harmonics * (kmax - self.fits.K_F.c0)
        stiff = replace(params, k0=max(kmax, params.k0))
        if chain:
            wmax = float(modal_analysis(stiff, "clamped").omega.max())
            self.omega_ref_axis = float(modal_analysis(params, "clamped").omega[1])
        else:
            wmax = math.sqrt(stiff.k0 / params.m_eq)
            self.omega_ref_axis = params.omega_n
        self._wmax_nd = wmax / params.omega_n

    # ---- interface ------------------------------------------------------------------------
    @property
    def channels(self) -> tuple[Channel, ...]:
        """Output channels (SI); the chain adds motor and shaft channels."""
        return self._channels

    @property
    def shafts(self) -> tuple[Shaft, ...]:
        """Keyphasors: pinion, gear, the mesh phase (and the motor for the chain)."""
        s: tuple[Shaft, ...] = (Shaft("pinion", "theta_p", "Omega_p"),
                                Shaft("gear", "theta_g", "Omega_g"),
                                Shaft("mesh", "theta_mesh", "omega_mesh", events=False))
        if self.params.variant == "chain":
            s += (Shaft("motor", "theta_m", "Omega_m"),)
        return s

    @property
    def n_state(self) -> int:
        """Length of the state vector (SDOF 3, chain 7; the last entry is the mesh phase)."""
        return self._m

    def packed(self) -> np.ndarray:
        """A float64 copy of the packed parameter vector the kernels read (see ``params.py``)."""
        return self._p.copy()

    def equilibrium(self, speed: float | None = None) -> np.ndarray:
        """Static equilibrium in drive contact at the mean stiffness, without GTE (mesh phase 0).

        Nondimensional (see the module docstring); the same at every speed (``speed`` unused).
        """
        q = self.params
        Teq = q.T_eq
        lam = 1.0 + Teq
        if q.variant == "sdof":
            return np.array([lam, 0.0, 0.0])
        nd = q.nondimensional()
        yg = q.mu_g * Teq / nd["K_t_g_bar"]
        yp = lam + yg
        ym = yp + nd["T_m_hat"] / nd["K_t_m_bar"]
        return np.array([yp, yg, ym, 0.0, 0.0, 0.0, 0.0])

    def initial_state(self) -> np.ndarray:
        """The static equilibrium (:meth:`equilibrium`)."""
        return self.equilibrium()

    def _check_speed(self, *speeds: float) -> None:
        for v in speeds:
            if not (math.isfinite(v) and v >= 0.0):
                raise ValueError(f"speed: must be >= 0 rad/s (pinion speed Omega_p) (got {v!r})")

    def _h_max(self, s_max: float) -> float:
        """Largest step (tau units) allowed by steps_per_mesh and steps_per_mode."""
        q = self.params
        h = 2.0 * math.pi / (self._wmax_nd * q.steps_per_mode)
        if s_max > 0.0:
            h = min(h, 2.0 * math.pi / (s_max * q.steps_per_mesh))
        return h

    def nd_speed(self, speed: float) -> float:
        """Nondimensional mesh frequency Omega = N_p Omega_p / omega_n at pinion speed [rad/s]."""
        return self.params.N_p * speed / self.params.omega_n

    def frequency_ratio(self, speed: float) -> float:
        """The paper's frequency axis omega_m/omega_ref for a pinion speed [rad/s].

        omega_ref is omega_n^SDOF (Eq. 27) for the SDOF and the second natural frequency
        omega_n^No.2 of the chain (§3) for the chain.
        """
        return self.params.N_p * speed / self.omega_ref_axis

    def speed_for_ratio(self, ratio: float) -> float:
        """Pinion speed [rad/s] that puts the mesh at ``ratio`` on the paper's frequency axis."""
        return ratio * self.omega_ref_axis / self.params.N_p

    def strobe_period(self, speed: float) -> float:
        """Mesh period 2 pi / omega_m [s] at pinion speed ``speed`` (the Poincaré period)."""
        self._check_speed(speed)
        if speed <= 0.0:
            raise ValueError("speed: must be > 0 for a mesh period")
        return 2.0 * math.pi / (self.params.N_p * speed)

    def region(self, state: np.ndarray) -> int:
        """Contact region of ``state``: 1 drive flank, 0 separated, -1 back flank."""
        return int(self._classify(np.asarray(state, dtype=float), self._p))

    def advance(self, state: np.ndarray, t0: float, n_samples: int, dt: float,
                speed0: float, speed1: float) -> Block:
        """Integrate ``n_samples`` samples of spacing ``dt`` [s] from ``t0`` (see the base class).

        The pinion speed ramps linearly from ``speed0`` to ``speed1`` [rad/s] over the block;
        the mesh phase is a state, so the phase stays continuous. The number of RK4 substeps
        per sample is the smallest that respects ``steps_per_mesh`` at the larger speed and
        ``steps_per_mode``; dead-zone edges are located inside the steps.
        """
        if n_samples < 1 or not (dt > 0.0):
            raise ValueError(f"n_samples, dt: must be >= 1 and > 0 (got {n_samples}, {dt})")
        self._check_speed(speed0, speed1)
        if state.shape != (self._m,):
            raise ValueError(f"state: must have shape ({self._m},) (got {state.shape})")
        w = self.params.omega_n
        s0, s1 = self.nd_speed(speed0), self.nd_speed(speed1)
        dtau = w * dt
        sub = max(1, math.ceil(dtau / self._h_max(max(s0, s1)) - 1e-9))
        Y = self._run(state, t0, n_samples, dt, s0, s1, sub, False)
        return Block(t=t0 + dt * np.arange(1, n_samples + 1), y=Y)

    def _run(self, state: np.ndarray, t0: float, n: int, dt: float, s0: float, s1: float,
             sub: int, states: bool) -> np.ndarray:
        """``n`` samples of the block kernel: the output rows, or (``states``) the states."""
        w = self.params.omega_n
        Y = np.empty((n, self._m if states else len(self._channels)))
        r = int(self._classify(state, self._p))
        good, _, _ = self._block(state, r, w * t0, w * dt, n, sub, self._p, s0, s1, Y,
                                 self.params.max_dte, self._m - 1, MAX_EVENTS, states)
        if good < n:
            raise DivergenceError(self.name, t0 + (good + 1) * dt,
                                  f"|state| > max_dte = {self.params.max_dte:g} b")
        return Y

    def steps_per_period(self, speed: float) -> int:
        """RK4 steps per mesh period used at constant ``speed`` (stroboscopic runs, Benettin)."""
        s = self.nd_speed(speed)
        if s <= 0.0:
            raise ValueError("speed: must be > 0 for a mesh-period-aligned run")
        return max(1, math.ceil(2.0 * math.pi / s / self._h_max(s) - 1e-9))

    def _aligned(self, speed: float, per_period: int,
                 steps: int | None) -> tuple[float, float, int]:
        """(nondimensional speed, sample spacing [s], substeps) of a mesh-period-aligned run."""
        self._check_speed(speed)
        s = self.nd_speed(speed)
        n = self.steps_per_period(speed) if steps is None else int(steps)
        sub = max(1, math.ceil(n / per_period))
        T = 2.0 * math.pi / s / self.params.omega_n
        return s, T / per_period, sub

    def stroboscopic(self, state: np.ndarray, speed: float, n_periods: int, t0: float = 0.0,
                     *, steps: int | None = None) -> np.ndarray:
        """States at the ends of ``n_periods`` mesh periods at constant ``speed`` (Poincaré map).

        ``state`` is advanced in place; returns an ``(n_periods, n_state)`` array (nondimensional
        states, see the module docstring). The step is aligned with the mesh period: ``steps``
        (default ``steps_per_period(speed)``, the step :meth:`advance` takes over one period)
        steps per period. Keep ``steps`` the same across consecutive calls so that the
        numerical orbit does not change between them.
        """
        if n_periods < 0:
            raise ValueError(f"n_periods: must be >= 0 (got {n_periods})")
        if n_periods == 0:
            return np.empty((0, self._m))
        s, dt, sub = self._aligned(speed, 1, steps)
        return self._run(state, t0, n_periods, dt, s, s, sub, True)

    def mesh_aligned_block(self, state: np.ndarray, speed: float, n_periods: int,
                           per_period: int = 1, t0: float = 0.0,
                           steps: int | None = None) -> Block:
        """Outputs of a constant-speed run sampled ``per_period`` times per mesh period.

        ``state`` is advanced in place. With ``per_period=1`` the samples are the Poincaré
        section at fixed mesh phase. The step is aligned with the mesh period: ``steps``
        (default ``steps_per_period(speed)``) steps per period, rounded up to a multiple of
        ``per_period``; see :meth:`stroboscopic`.
        """
        s, dt, sub = self._aligned(speed, per_period, steps)
        n = n_periods * per_period
        Y = self._run(state, t0, n, dt, s, s, sub, False)
        return Block(t=t0 + dt * np.arange(1, n + 1), y=Y)

    def lyapunov(self, state: np.ndarray, t0: float, duration: float, speed: float) -> float:
        """Largest Lyapunov exponent [1/s] by Benettin's method on the tangent dynamics.

        The state (not modified) and one tangent vector are integrated with the event-aware RK4
        at constant ``speed``; the step is aligned with the mesh period and the tangent vector
        is renormalised once per mesh period. The field is continuous across the dead-zone
        edges, so the tangent vector needs no jump there (identity saltation matrix). The
        tangent vector is first aligned over ``min(0.1 duration, 50 mesh periods)`` (discarded).
        Use a ``state`` on the attractor (after the transient) and a ``duration`` of a few
        thousand mesh periods for 1e-3/period accuracy. Divide by ``f_mesh`` for the exponent
        per mesh period.
        """
        self._check_speed(speed)
        if not (duration > 0.0):
            raise ValueError(f"duration: must be > 0 s (got {duration!r})")
        w = self.params.omega_n
        s = self.nd_speed(speed)
        m = self._m
        if s > 0.0:
            per = self.steps_per_period(speed)
            h = 2.0 * math.pi / s / per
        else:
            h = self._h_max(0.0)
            per = 32
        z = np.zeros(2 * m)
        z[:m] = state
        rng = np.random.default_rng(12345)
        z[m:2 * m - 1] = rng.standard_normal(m - 1)
        n_total = max(per, int(round(duration * w / h)))
        n_align = min(n_total // 10, 50 * per)
        r = int(self._classify(z[:m].copy(), self._p))
        tau0 = w * t0
        if n_align > 0:
            _, ok, r = self._lyap(z, r, tau0, h, n_align, per, m, self._p, s, MAX_EVENTS)
            tau0 += n_align * h
        lam, ok, _ = self._lyap(z, r, tau0, h, n_total, per, m, self._p, s, MAX_EVENTS)
        if not ok or not np.all(np.isfinite(z[:m])):
            raise DivergenceError(self.name, t0 + duration, "tangent integration failed")
        return float(lam * w)

    def base_frequencies(self, speed: float | None = None) -> dict[str, float]:
        """Mesh, pinion and gear rotation frequencies [Hz] at pinion speed ``speed`` [rad/s]."""
        s = self.nominal_speed if speed is None else float(speed)
        q = self.params
        f_p = s / (2.0 * math.pi)
        return {"f_mesh": q.N_p * f_p, "f_pinion": f_p, "f_gear": f_p * q.N_p / q.N_g}

    def natural_frequencies(self) -> dict[str, float]:
        """Linear natural frequencies [Hz] of the integrated model (mean stiffness, no backlash)."""
        if self.params.variant == "sdof":
            return {"f_n": self.params.omega_n / (2.0 * math.pi)}
        om = modal_analysis(self.params, "clamped").omega
        return {f"f_{i + 1}": float(w / (2.0 * math.pi)) for i, w in enumerate(om)}

    def rhs_numpy(self, t: float, y: np.ndarray, speed: float) -> np.ndarray:
        """dy/dt [1/s] of the model state at pinion speed ``speed``, as an array (for solve_ivp).

        An adapter over the compiled right-hand side of ``equations.py``; the contact region is
        classified from the state itself, so it can be handed to ``scipy.integrate.solve_ivp``.
        """
        y = np.ascontiguousarray(y, dtype=float)
        r = int(self._classify(y, self._p))
        return self.params.omega_n * rhs_array(y, self.nd_speed(speed), self._p, r)

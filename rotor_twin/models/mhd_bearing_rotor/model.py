"""Rigid rotor in a magneto-hydrodynamic bearing: oil film + electromagnetic control (paper 001).

Paper: "2-dof nonlinear dynamics of the rotor suspended in a magneto-hydrodynamic field in the
case of soft and rigid magnetic materials" (lecture deck, most likely J. Awrejcewicz &
L. P. Dzyubak; docs/models/mhd_bearing_rotor.md lists every reconstruction).

A rigid rotor of mass m* sits in a long hydrodynamic journal bearing and between opposed pairs
of electromagnets driven by PD feedback; the bearing housing (foundation) moves harmonically in
the vertical direction, which the deck writes as a force Q* sin Ω* t*. The equations of motion
(the π-film forces, the soft / rigid (Bouc–Wen, Eq. (8)) magnetic laws and the quadratic
formulation Eq. (1)) are in :mod:`.equations`, the parameters in :mod:`.params`, the compiled
integrators in :mod:`.kernel`, the multiple-scales solution of Eq. (1) and the linearisation in
:mod:`.studies`.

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
from typing import ClassVar

import numpy as np

from rotor_twin.models.base import (
    Block,
    Channel,
    DivergenceError,
    DrivetrainModel,
    ModelError,
    Shaft,
)
from rotor_twin.models.mhd_bearing_rotor.equations import (
    constants,
    mhd_jac,
    mhd_rhs,
    rhs,
    state_tuple,
)
from rotor_twin.models.mhd_bearing_rotor.kernel import (
    mhd_benettin,
    mhd_rk4_block,
    mhd_strobe_block,
)
from rotor_twin.models.mhd_bearing_rotor.oil_film import FilmEquilibrium
from rotor_twin.models.mhd_bearing_rotor.params import (
    CODE_QUAD,
    CODE_RIGID,
    CODE_SOFT,
    P_QF,
    MHDBearingRotorParams,
)

__all__ = ["MHDBearingRotor", "damped_frequencies"]

_RHS = rhs.py_func  # the equations, run by the interpreter (rhs_numpy)
_CONSTANTS = constants.py_func
_STATE = state_tuple.py_func

_COMMON = (
    Channel("x_B", "m", "position", "B_x",
            "journal-centre horizontal displacement from the bearing centre"),
    Channel("y_B", "m", "position", "B_y",
            "journal-centre vertical displacement (+ along the load)"),
    Channel("vx_B", "m/s", "velocity", "B_x", "journal-centre horizontal velocity"),
    Channel("vy_B", "m/s", "velocity", "B_y", "journal-centre vertical velocity"),
    Channel("Fx_B", "N", "effort", "B_x",
            "total bearing force on the journal (oil film + magnets), x"),
    Channel("Fy_B", "N", "effort", "B_y",
            "total bearing force on the journal (oil film + magnets), y"),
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


def damped_frequencies(eigenvalues: np.ndarray, omega: float) -> np.ndarray:
    """Damped natural frequencies |Im λ|/2π [Hz] of the oscillatory pairs, ascending.

    ``omega`` (the nominal speed ω* [rad/s]) sets the tolerance 1e-9 ω* below which an
    imaginary part counts as zero.
    """
    tol = 1e-9 * omega
    return np.sort(np.abs(eigenvalues.imag[eigenvalues.imag > tol])) / (2 * np.pi)


class MHDBearingRotor(DrivetrainModel):
    """Rotor in a magneto-hydrodynamic bearing: π-film oil forces + PD / Bouc-Wen magnets."""

    name = "mhd_bearing_rotor"
    paper = ("2-dof nonlinear dynamics of the rotor suspended in a magneto-hydrodynamic field in "
             "the case of soft and rigid magnetic materials (Awrejcewicz & Dzyubak, deck)")
    params_type = MHDBearingRotorParams
    speed_parameter = "omega"
    strobe_channels: ClassVar[tuple[str, ...]] = ("x_B", "y_B")

    params: MHDBearingRotorParams

    def __init__(self, params: MHDBearingRotorParams | None = None) -> None:
        params = MHDBearingRotorParams() if params is None else params
        params.validate()
        super().__init__(params)
        self._eq = params.film_equilibrium
        self._p = params.packed()

    # --------------------------------------------------------------- state and packing
    @property
    def n_state(self) -> int:
        """Length of the state vector: 8 for the rigid material (Bouc-Wen z_x, z_y), else 6."""
        return self.params.n_state

    def packed(self) -> np.ndarray:
        """A copy of the packed parameter vector that the compiled kernels read."""
        return self._p.copy()

    @property
    def film_equilibrium(self) -> FilmEquilibrium:
        """Static equilibrium of the journal on the film at the nominal speed (lengths / c*).

        The controller set point (x0, y0); the origin of the quadratic formulation's coordinates.
        """
        return self._eq

    def equilibrium(self, speed: float | None = None) -> np.ndarray:
        """The static equilibrium at ``speed`` [rad/s] (default nominal) as a state vector.

        At rest (u = v = 0, z = 0, phases 0) under the static load Q0, the foundation excitation
        off. At the nominal speed the film alone carries the load at the set point (x0, y0) (the
        quadratic formulation: its origin, at every speed); at another speed the film force
        scales with the speed and the magnets take the difference: the position is found by
        Newton's method on the force balance with the analytic Jacobian. Raises
        :class:`ModelError` if no equilibrium inside ``rho_max`` of the clearance is found.
        """
        pr = self.params
        y = np.zeros(self.n_state)
        if pr.code == CODE_QUAD:
            return y
        y[0], y[1] = self._eq.x0, self._eq.y0
        s = pr.omega if speed is None else float(speed)
        if s == pr.omega:
            return y
        p = self._p.copy()
        p[P_QF] = 0.0
        d = np.zeros(self.n_state)
        J = np.zeros((self.n_state, self.n_state))
        step = np.full(2, np.inf)
        for _ in range(60):
            mhd_rhs(0.0, y, s, p, d)
            mhd_jac(0.0, y, s, p, J)
            if not np.all(np.isfinite(d[2:4])):
                break
            step = np.linalg.solve(J[2:4, 0:2], d[2:4])
            y[0:2] -= step
            if np.max(np.abs(step)) <= 1e-14:
                break
        rho = math.hypot(y[0], y[1])
        if not (np.all(np.isfinite(y)) and rho < pr.rho_max and np.max(np.abs(step)) <= 1e-14):
            raise ModelError(f"speed: no static equilibrium inside rho_max = {pr.rho_max:g} of "
                             f"the clearance at {s:g} rad/s")
        return y

    # --------------------------------------------------------------- contract
    @property
    def channels(self) -> tuple[Channel, ...]:
        """Output channels: common, then oil/magnetic split (full), then Bouc-Wen states (rigid)."""
        code = self.params.code
        if code == CODE_QUAD:
            return _COMMON
        if code == CODE_SOFT:
            return _COMMON + _FULL
        return _COMMON + _FULL + _RIGID

    @property
    def shafts(self) -> tuple[Shaft, ...]:
        """The rotor keyphasor and the foundation-excitation phase (for stroboscopic sections)."""
        return (Shaft("rotor", "theta_rotor", "Omega_rotor"),
                Shaft("foundation", "theta_f", "Omega_f"))

    def initial_state(self) -> np.ndarray:
        """Static equilibrium displaced by (0.01, 0.01) c* (full) or x = 0.001 c* (quadratic)."""
        y = np.zeros(self.n_state)
        if self.params.code == CODE_QUAD:
            y[0] = 1e-3
        else:
            y[0] = self._eq.x0 + 0.01
            y[1] = self._eq.y0 + 0.01
        return y

    def substeps(self, dt: float, speed0: float, speed1: float) -> int:
        """RK4 steps per sample of ``dt`` [s]: steps <= h_max / max(ω*, |speed|)."""
        scale = max(self.params.omega, abs(speed0), abs(speed1))
        return max(1, int(math.ceil(dt * scale / self.params.h_max - 1e-9)))

    def _check_state(self, state: np.ndarray) -> None:
        if state.shape != (self.n_state,):
            raise ValueError(f"state: must have shape ({self.n_state},) (got {state.shape})")

    def advance(self, state: np.ndarray, t0: float, n_samples: int, dt: float,
                speed0: float, speed1: float) -> Block:
        """Integrate one block with the compiled RK4 kernel (steps <= h_max/ω*, see the params).

        Raises :class:`DivergenceError` when the journal reaches ``rho_max`` of the clearance
        (contact: the film law is singular there) or the state becomes non-finite.
        """
        self._check_state(state)
        if n_samples < 1 or not dt > 0:
            raise ValueError(f"n_samples, dt: need n_samples >= 1 and dt > 0 (got {n_samples}, "
                             f"{dt})")
        Y = np.empty((n_samples, len(self.channels)))
        sub = self.substeps(dt, speed0, speed1)
        good = mhd_rk4_block(state, float(t0), float(dt), int(n_samples), sub, self._p,
                             float(speed0), float(speed1), Y)
        if good < n_samples:
            raise DivergenceError(self.name, t0 + (good + 1) * dt, self._contact)
        t = t0 + dt * np.arange(1, n_samples + 1)
        return Block(t=t, y=Y)

    @property
    def _contact(self) -> str:
        return (f"journal reached rho_max = {self.params.rho_max:g} of the clearance (contact) "
                "or the state became non-finite")

    def strobe_period(self, speed: float) -> float:
        """The foundation excitation period 2π/Ω* [s] (the forcing; independent of the speed).

        The rotor angle does not enter the equations (the film reads the speed only), so the
        stroboscopic section of this forced system is taken at the excitation period.
        """
        if not math.isfinite(speed):
            raise ValueError(f"speed: must be finite (got {speed!r}) [{self.speed_unit}]")
        return 2.0 * math.pi / self.params.Omega_star

    def stroboscopic(self, state: np.ndarray, speed: float, n_periods: int,
                     t0: float = 0.0) -> np.ndarray:
        """States at the ends of ``n_periods`` excitation periods at constant ``speed``.

        One kernel call with the steps of :meth:`advance` run one period at a time (the same
        states, bit for bit). ``state`` is advanced in place; returns ``(n_periods, n_state)``.
        """
        if n_periods < 0:
            raise ValueError(f"n_periods: must be >= 0 (got {n_periods})")
        self._check_state(state)
        T = self.strobe_period(speed)
        X = np.empty((n_periods, self.n_state))
        if n_periods == 0:
            return X
        sub = self.substeps(T, speed, speed)
        good = mhd_strobe_block(state, T, int(n_periods), sub, self._p, float(speed), X)
        if good < n_periods:
            raise DivergenceError(self.name, t0 + (good + 1) * T, self._contact)
        return X

    def base_frequencies(self, speed: float | None = None) -> dict[str, float]:
        """Rotor speed and foundation excitation frequency [Hz]."""
        s = self.nominal_speed if speed is None else speed
        return {"f_rotor": s / (2 * np.pi), "f_foundation": self.params.Omega_star / (2 * np.pi)}

    def jacobian(self, speed: float | None = None) -> np.ndarray:
        """Jacobian [1/s] of the dynamic states (x, y, u, v (, z_x, z_y)) at :meth:`equilibrium`.

        The analytic Jacobian of :mod:`.equations` at ``speed`` (default nominal) with the
        excitation switched off and the phases 0 (the phases are left out).
        """
        s = self.nominal_speed if speed is None else float(speed)
        y = self.equilibrium(s)
        p = self._p.copy()
        p[P_QF] = 0.0
        J = np.zeros((self.n_state, self.n_state))
        mhd_jac(0.0, y, s, p, J)
        nd = self.n_state - 2
        return J[:nd, :nd].copy()

    def natural_frequencies(self) -> dict[str, float]:
        """Damped natural frequencies [Hz] of the linearisation at the static equilibrium."""
        f = damped_frequencies(np.linalg.eigvals(self.jacobian()), self.params.omega)
        return {f"f_{i + 1}": float(v) for i, v in enumerate(f)}

    def lyapunov(self, state: np.ndarray, t0: float, duration: float, speed: float,
                 renorm_time: float | None = None) -> float:
        """Largest Lyapunov exponent [1/s] by Benettin's method on the analytic tangent dynamics.

        Algorithm: RK4 (the compiled ``mhd_benettin``) on the state and one tangent vector with
        the step of :meth:`advance`; the tangent has zero phase components (the rotor and
        foundation phases are excluded, so a periodic response gives a negative exponent, not
        0). The vector is renormalised every ``renorm_time`` seconds (default: 1/20 of the
        excitation period, short enough to avoid overflow, any choice gives the same limit) and
        log-growths are averaged over ``duration``. Choose ``duration`` >= 100 excitation
        periods after a transient; |λ|/ω* below ~0.005 is not distinguishable from 0 at such
        lengths. ``state`` is not modified.
        """
        if not duration > 0:
            raise ValueError(f"duration: must be > 0 s (got {duration!r})")
        y = np.array(state, dtype=float)
        self._check_state(y)
        sub_h = self.params.h_max / max(self.params.omega, abs(speed))
        n_steps = int(math.ceil(duration / sub_h))
        h = duration / n_steps
        if renorm_time is None:
            renorm_time = 0.05 * 2 * np.pi / self.params.Omega_star
        renorm = max(1, int(round(renorm_time / h)))
        v0 = np.zeros(self.n_state)
        v0[: self.n_state - 2] = np.linspace(1.0, 0.5, self.n_state - 2)
        v0[2:4] *= self.params.omega  # comparable weight of positions and velocities
        lam, ok = mhd_benettin(y, h, n_steps, renorm, self._p, float(speed), v0)
        if not ok or not np.isfinite(lam) or not np.all(np.isfinite(y)):
            raise DivergenceError(self.name, t0 + duration, "tangent integration diverged "
                                  "(contact or non-finite state)")
        return float(lam)

    def rhs_numpy(self, t: float, y: np.ndarray, speed: float) -> np.ndarray:
        """dy/dt [1/s] of the state vector ``y`` at rotor speed ``speed``, run by the interpreter.

        :func:`.equations.rhs` not compiled (the film force and the Bouc–Wen law it calls are),
        for reference integrations with ``scipy.integrate.solve_ivp`` over SI time.
        """
        k = _CONSTANTS(self._p)
        rigid = k[0] == CODE_RIGID
        na = 6 if rigid else 4
        z = tuple(float(v) for v in _STATE(np.asarray(y, dtype=float), rigid))
        d = _RHS(z, (float(speed), math.sin(z[7])), k)
        out = np.empty(self.n_state)
        out[:4] = d[:4]
        if rigid:
            out[4:6] = d[4:6]
        out[na] = d[6]
        out[na + 1] = d[7]
        return out

    def dimensionless_groups(self, speed: float | None = None) -> dict[str, float]:
        """The deck's groups C, λ, γ, Q0, Q, Ω at ``speed`` (physical constants held fixed)."""
        pr = self.params
        s = self.nominal_speed if speed is None else float(speed)
        r = pr.omega / s
        return {"C": pr.C * r, "lam": pr.lam * r * r, "gamma": pr.gamma * r,
                "Q0": pr.Q0 * r * r, "Q": pr.Q * r * r, "Omega": pr.Omega * r}

"""Periodic orbits, tongue tips, locking intervals, rotation numbers (Brommundt 2004, Sects. 3-4).

Studies of a :class:`~.model.GearCouplingRotor`: the self-excited limit cycle of the balanced
system (Sect. 3.2, eqs. (13), (14)), the tips of the m:n Arnold tongues (eq. (29), Remark 2),
the n-revolution sub-harmonics of the forced system (eq. (19)) and the borders of their locking
regions (eq. (21), Fig. 10), by Newton shooting with the variational equation (20)
(:mod:`rotor_twin.integrate.shooting`); and the rotation number of stroboscopic points
(Sect. 4.1). The stationary solution with its stability and the linear modes are in
:mod:`.stationary`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from rotor_twin.integrate.errors import ShootingError
from rotor_twin.integrate.shooting import (
    Branch,
    PeriodicOrbit,
    continue_forced,
    shoot_autonomous,
    shoot_forced,
)
from rotor_twin.models.base import DivergenceError
from rotor_twin.models.gear_coupling_rotor.equations import N_OUT, gc_jac, gc_rhs
from rotor_twin.models.gear_coupling_rotor.kernel import gc_rk4_block
from rotor_twin.models.gear_coupling_rotor.model import GearCouplingRotor
from rotor_twin.models.gear_coupling_rotor.params import I_EU
from rotor_twin.models.gear_coupling_rotor.stationary import stationary_solution

__all__ = ["LockingInterval", "TongueTip", "locked_orbit", "locking_interval", "rotation_number",
           "self_excited_cycle", "shooting_step", "tongue_tip"]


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


def shooting_step(model: GearCouplingRotor) -> float:
    """Fixed RK4 step [s] of the shooting integrations: h_stiff = h_cap/λ_stiff (stable).

    The Sect. 4 orbits pass through sticking (v < v*) every cycle, so the variational
    equation needs the stiff step throughout; halving it moves the L(4,5) borders by
    < 1e-6 Ω_N (see the tests).
    """
    return model.params.h_stiff


def _balanced(model: GearCouplingRotor) -> np.ndarray:
    """The model's packed parameters with e_U = 0 (the balanced system (9))."""
    p = model.packed()
    p[I_EU] = 0.0
    return p


def self_excited_cycle(model: GearCouplingRotor, speed: float | None = None,
                       guess: PeriodicOrbit | None = None, settle: float = 0.8,
                       tol: float = 1e-10) -> PeriodicOrbit:
    """The limit cycle p(t) of the balanced system (9) (e_U = 0), eqs. (13), (14).

    Without ``guess``: simulate ``settle`` seconds from the stationary solution displaced by
    4 e_R in x (about the cycle amplitude: from small kicks the motion can end on a
    coexisting small, partly sticking cycle, e.g. at 0.46 Ω_N with ω = 1.17 ω_R),
    take the period from the upward zero crossings of y' and the phase condition
    y'(0) = ẏ at the last crossing (as eq. (29)); then Newton shooting
    (:func:`~rotor_twin.integrate.shooting.shoot_autonomous`) with RK4 step
    :func:`shooting_step`. With ``guess`` (a neighbouring cycle) the shooting starts there.
    The result's ``frequency`` is ω_S [rad/s], its multipliers the one-period Floquet
    multipliers (one is the trivial 1).
    """
    s = float(model.nominal_speed if speed is None else speed)
    p = _balanced(model)
    if guess is None:
        st = stationary_solution(model.params, s)
        y = np.array([st.x0 + 4.0 * model.params.e_R, st.y0, 0.0, 0.0, 0.0])
        dt = 1e-5
        n = int(settle / dt)
        Y = np.empty((n, N_OUT))
        good, _ = gc_rk4_block(y, 0.0, dt, n, model.params.h_max, p, s, s, Y, 1e12, True)
        if good < n:
            raise DivergenceError(model.name, good * dt, "settling for cycle")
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
    n_steps = int(math.ceil(T / shooting_step(model)))
    return shoot_autonomous(gc_rhs, gc_jac, y0, p, s, T, n_steps, phase_index=3,
                            free=(0, 1, 2, 3), tol=tol)


def tongue_tip(model: GearCouplingRotor, m: int, n: int, bracket: tuple[float, float],
               tol: float = 1e-9) -> TongueTip:
    """Speed Ω0 where the self-excited frequency meets (m/n) Ω, eq. (29), Remark 2.

    Solves g(Ω) = ω_S(Ω) - (m/n) Ω = 0 by the secant method from the two speeds of
    ``bracket`` (rad/s), each ω_S from :func:`self_excited_cycle` warm-started at the
    previous cycle (equivalent to the paper's 5-unknown modified shooting). ``tol`` is the
    relative speed tolerance.
    """
    if m <= 0 or n <= 0:
        raise ValueError(f"m, n: must be positive integers (got {m}, {n})")
    r = m / n
    b, a = sorted(map(float, bracket))  # start at the upper speed (large-cycle basin)
    oa = self_excited_cycle(model, a)
    ob = self_excited_cycle(model, b, guess=oa)  # warm start: stay on the same cycle
    ga, gb = oa.frequency - r * a, ob.frequency - r * b
    for _ in range(30):
        if gb == ga:
            break
        c = b - gb * (b - a) / (gb - ga)
        oc = self_excited_cycle(model, c, guess=ob)
        a, ga, oa = b, gb, ob
        b, gb, ob = c, oc.frequency - r * c, oc
        if abs(b - a) < tol * abs(b):
            break
    return TongueTip(m=m, n=n, Omega0=b, omega0=ob.frequency, orbit=ob)


def locked_orbit(model: GearCouplingRotor, n_rev: int, speed: float | None = None,
                 guess: np.ndarray | None = None, settle_rev: int = 300, tol: float = 1e-10,
                 h: float | None = None) -> PeriodicOrbit:
    """The n_rev-revolution sub-harmonic q(t; m, n_rev) of the forced system, eq. (19).

    Periodicity v(0) = v(2π n_rev/Ω) with Φ(0) = 0 fixed (stroboscopic phase), solved by
    :func:`~rotor_twin.integrate.shooting.shoot_forced` with the variational equation (20).
    Without ``guess`` the start is the stroboscopic state (at Φ = 2πk) after ``settle_rev``
    revolutions from the model's initial state (the orbit must be attracting, i.e. Ω inside
    L(m,n)). ``h`` is the RK4 step (default :func:`shooting_step`).
    """
    s = float(model.nominal_speed if speed is None else speed)
    if guess is None:
        y = model.initial_state()
        pts = model.stroboscopic(y, s, settle_rev, per_rev=64, align=True)
        guess = pts[-1].copy()
    y0 = np.array(guess, dtype=float)
    y0[4] = 0.0
    T = n_rev * 2.0 * math.pi / s
    n_steps = int(math.ceil(T / (h or shooting_step(model))))
    return shoot_forced(gc_rhs, gc_jac, y0, model.packed(), s, T, n_steps, free=(0, 1, 2, 3),
                        tol=tol)


def locking_interval(model: GearCouplingRotor, m: int, n: int, speed_inside: float,
                     step: float, min_step: float, guess: np.ndarray | None = None,
                     h: float | None = None) -> LockingInterval:
    """Borders of the locking region L(m,n), eq. (21), by continuation to both folds.

    From the locked n-revolution orbit at ``speed_inside``, :func:`continue_forced` traces
    the stable branch down and up in Ω with steps ``step`` (halved on failure) until the
    step is below ``min_step`` [rad/s]: the last converged speeds bracket the folds, where
    the largest multiplier reaches 1 (Fig. 10). Checking that the orbit has m self-excited
    cycles per n revolutions is left to the caller (:func:`rotation_number` of the strobe
    points).
    """
    h = h or shooting_step(model)
    inside = locked_orbit(model, n, speed_inside, guess, h=h)
    if not inside.stable:
        raise ShootingError(f"locking_interval: the orbit at {speed_inside:g} rad/s is "
                            f"unstable (max|mu| = {inside.max_multiplier:.3g})")
    p = model.packed()
    branches = []
    for stop in (0.9 * speed_inside, 1.1 * speed_inside):
        branches.append(continue_forced(
            gc_rhs, gc_jac, inside, p, lambda s_: n * 2.0 * math.pi / s_, step, stop,
            h, min_step, free=(0, 1, 2, 3)))
    lo, up = branches
    return LockingInterval(m=m, n=n, lower=lo.border, upper=up.border,
                           lower_step=lo.last_step, upper_step=up.last_step, inside=inside,
                           branches=(lo, up))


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

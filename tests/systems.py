"""Small reference dynamical systems for the analysis tests (shared fixture module).

Flows are integrated with scipy's DOP853 at tight tolerance (rtol 1e-10, atol 1e-12) so
that the reference trajectories are accurate independently of the twin's own integrators.
Every generator is deterministic (no random state). Tests across the suite rely on the
signatures and defaults of the generators: add new ones rather than change an existing one.

References
----------
- Lorenz, E. N. (1963) "Deterministic nonperiodic flow", J. Atmos. Sci. 20, 130-141:
  sigma=10, rho=28, beta=8/3.
- Rossler, O. E. (1976) "An equation for continuous chaos", Phys. Lett. A 57, 397-398:
  a=b=0.2, c=5.7.
- Henon, M. (1976) "A two-dimensional mapping with a strange attractor", Commun. Math.
  Phys. 50, 69-77: a=1.4, b=0.3.
- Ueda, Y. (1979/1980) "Randomly transitional phenomena in the system governed by Duffing's
  equation", J. Stat. Phys. 20, 181-196: x'' + k x' + x^3 = B cos t, k=0.05, B=7.5 (chaotic).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

RTOL = 1e-10
ATOL = 1e-12


@dataclass(frozen=True)
class Trajectory:
    """A sampled trajectory: times t (n,) and states y (n, d)."""

    t: np.ndarray
    y: np.ndarray


def _integrate(rhs, y0, t_transient: float, t_end: float, dt: float, args=()) -> Trajectory:
    """Integrate ``rhs`` from 0 to t_transient + t_end and return samples after the transient."""
    t_eval = t_transient + np.arange(int(round(t_end / dt)) + 1) * dt
    sol = solve_ivp(rhs, (0.0, t_eval[-1]), np.asarray(y0, dtype=float), method="DOP853",
                    t_eval=t_eval, rtol=RTOL, atol=ATOL, args=args)
    if not sol.success:  # pragma: no cover - reference systems are well behaved
        raise RuntimeError(sol.message)
    return Trajectory(t=sol.t - t_transient, y=sol.y.T.copy())


def _lorenz_rhs(t, u, sigma, rho, beta):
    x, y, z = u
    return [sigma * (y - x), x * (rho - z) - y, x * y - beta * z]


def lorenz(t_end: float = 50.0, dt: float = 0.01, *, sigma: float = 10.0, rho: float = 28.0,
           beta: float = 8.0 / 3.0, y0=(1.0, 1.0, 1.0), t_transient: float = 10.0) -> Trajectory:
    """Lorenz (1963) flow; largest Lyapunov exponent ~0.906 for the classic parameters."""
    return _integrate(_lorenz_rhs, y0, t_transient, t_end, dt, (sigma, rho, beta))


def _rossler_rhs(t, u, a, b, c):
    x, y, z = u
    return [-y - z, x + a * y, b + z * (x - c)]


def rossler(t_end: float = 500.0, dt: float = 0.05, *, a: float = 0.2, b: float = 0.2,
            c: float = 5.7, y0=(1.0, 1.0, 0.0), t_transient: float = 100.0) -> Trajectory:
    """Rossler (1976) flow; largest Lyapunov exponent ~0.071 for a=b=0.2, c=5.7."""
    return _integrate(_rossler_rhs, y0, t_transient, t_end, dt, (a, b, c))


def henon(n: int = 5000, *, a: float = 1.4, b: float = 0.3, x0=(0.1, 0.1),
          discard: int = 1000) -> np.ndarray:
    """Henon (1976) map iterates, shape (n, 2); largest Lyapunov exponent ~0.419 per step."""
    out = np.empty((n, 2))
    x, y = float(x0[0]), float(x0[1])
    for i in range(discard + n):
        x, y = 1.0 - a * x * x + y, b * x
        if i >= discard:
            out[i - discard] = (x, y)
    return out


def logistic(n: int = 2000, *, r: float = 4.0, x0: float = 0.4, discard: int = 1000) -> np.ndarray:
    """Logistic map x -> r x (1 - x) iterates, shape (n,); period 2 at r=3.2, 4 at r=3.5."""
    out = np.empty(n)
    x = float(x0)
    for i in range(discard + n):
        x = r * x * (1.0 - x)
        if i >= discard:
            out[i - discard] = x
    return out


def _duffing_rhs(t, u, delta, alpha, beta, gamma, omega):
    x, v = u
    return [v, gamma * np.cos(omega * t) - delta * v - alpha * x - beta * x ** 3]


def forced_duffing(n_periods: int = 200, samples_per_period: int = 64, *, delta: float = 0.05,
                   alpha: float = 0.0, beta: float = 1.0, gamma: float = 7.5, omega: float = 1.0,
                   y0=(3.0, 0.0), transient_periods: int = 100) -> Trajectory:
    """Forced Duffing x'' + delta x' + alpha x + beta x^3 = gamma cos(omega t).

    Defaults are Ueda's chaotic case (k=0.05, B=7.5). The transient is a whole number of
    forcing periods, so the returned t restarts at 0 with forcing phase omega*t.
    """
    period = 2.0 * np.pi / omega
    return _integrate(_duffing_rhs, y0, transient_periods * period, n_periods * period,
                      period / samples_per_period, (delta, alpha, beta, gamma, omega))


# ---------------------------------------------------------------------------------------------
# Compiled generators for long series (used by the Lyapunov, 0-1 and dimension tests).
# Fixed-step RK4 with ``substeps`` steps per output sample; returns plain (n, d) arrays.
# Accuracy is ample for attractor statistics (the invariant measures do not depend on the
# integration error at these step sizes), and 10^5 samples take milliseconds.
# ---------------------------------------------------------------------------------------------
from numba import njit  # noqa: E402


@njit(cache=True)
def _nb_lorenz(t, y, p, dy):  # pragma: no cover
    dy[0] = p[0] * (y[1] - y[0])
    dy[1] = y[0] * (p[1] - y[2]) - y[1]
    dy[2] = y[0] * y[1] - p[2] * y[2]


@njit(cache=True)
def _nb_rossler(t, y, p, dy):  # pragma: no cover
    dy[0] = -y[1] - y[2]
    dy[1] = y[0] + p[0] * y[1]
    dy[2] = p[1] + y[2] * (y[0] - p[2])


@njit(cache=True)
def _nb_duffing(t, y, p, dy):  # pragma: no cover
    # p = (delta, alpha, beta, gamma, omega)
    dy[0] = y[1]
    dy[1] = -p[0] * y[1] - p[1] * y[0] - p[2] * y[0] ** 3 + p[3] * np.cos(p[4] * t)


@njit(cache=True)
def _nb_vdp(t, y, p, dy):  # pragma: no cover
    dy[0] = y[1]
    dy[1] = p[0] * (1.0 - y[0] ** 2) * y[1] - y[0]


@njit(cache=True)
def _nb_rk4_run(rhs, y0, p, dt, n, substeps, n_transient):  # pragma: no cover
    m = y0.shape[0]
    y = y0.copy()
    out = np.empty((n, m))
    h = dt / substeps
    k1 = np.empty(m)
    k2 = np.empty(m)
    k3 = np.empty(m)
    k4 = np.empty(m)
    tmp = np.empty(m)
    for i in range(n_transient + n):
        for j in range(substeps):
            t = (i * substeps + j) * h
            rhs(t, y, p, k1)
            for q in range(m):
                tmp[q] = y[q] + 0.5 * h * k1[q]
            rhs(t + 0.5 * h, tmp, p, k2)
            for q in range(m):
                tmp[q] = y[q] + 0.5 * h * k2[q]
            rhs(t + 0.5 * h, tmp, p, k3)
            for q in range(m):
                tmp[q] = y[q] + h * k3[q]
            rhs(t + h, tmp, p, k4)
            for q in range(m):
                y[q] += h / 6.0 * (k1[q] + 2.0 * k2[q] + 2.0 * k3[q] + k4[q])
        if i >= n_transient:
            out[i - n_transient] = y
    return out


def lorenz_rk4(n: int, dt: float = 0.01, *, sigma: float = 10.0, rho: float = 28.0,
               beta: float = 8.0 / 3.0, y0=(1.0, 1.0, 1.0), t_transient: float = 50.0,
               substeps: int = 2) -> np.ndarray:
    """Lorenz (1963) samples, shape (n, 3), spacing dt (compiled RK4; for long series)."""
    p = np.array([sigma, rho, beta], dtype=float)
    return _nb_rk4_run(_nb_lorenz, np.asarray(y0, dtype=float), p, float(dt), int(n),
                       int(substeps), int(round(t_transient / dt)))


def rossler_rk4(n: int, dt: float = 0.1, *, a: float = 0.2, b: float = 0.2, c: float = 5.7,
                y0=(1.0, 1.0, 0.0), t_transient: float = 500.0,
                substeps: int = 4) -> np.ndarray:
    """Rossler (1976) samples, shape (n, 3), spacing dt (compiled RK4; for long series)."""
    p = np.array([a, b, c], dtype=float)
    return _nb_rk4_run(_nb_rossler, np.asarray(y0, dtype=float), p, float(dt), int(n),
                       int(substeps), int(round(t_transient / dt)))


def duffing_rk4(n: int, dt: float, *, delta: float = 0.3, alpha: float = -1.0,
                beta: float = 1.0, gamma: float = 0.5, omega: float = 1.2, y0=(1.0, 0.0),
                t_transient: float = 500.0, substeps: int = 4) -> np.ndarray:
    """Forced Duffing x'' + delta x' + alpha x + beta x^3 = gamma cos(omega t), shape (n, 2).

    Defaults: the double-well oscillator of Guckenheimer & Holmes (1983, Sec. 2.2), chaotic at
    gamma = 0.5, omega = 1.2; gamma = 0.2 gives a periodic orbit. Columns x, dx/dt.
    """
    p = np.array([delta, alpha, beta, gamma, omega], dtype=float)
    return _nb_rk4_run(_nb_duffing, np.asarray(y0, dtype=float), p, float(dt), int(n),
                       int(substeps), int(round(t_transient / dt)))


def van_der_pol(n: int, dt: float, *, mu: float = 1.0, y0=(2.0, 0.0),
                t_transient: float = 100.0, substeps: int = 4) -> np.ndarray:
    """Van der Pol oscillator x'' - mu (1 - x^2) x' + x = 0 (a limit cycle), shape (n, 2)."""
    p = np.array([mu], dtype=float)
    return _nb_rk4_run(_nb_vdp, np.asarray(y0, dtype=float), p, float(dt), int(n),
                       int(substeps), int(round(t_transient / dt)))


def torus(n: int, dt: float, *, omega1: float = 1.0, omega2: float = np.sqrt(5.0) - 1.0,
          R: float = 2.0, r: float = 1.0) -> np.ndarray:
    """Quasi-periodic flow on a 2-torus embedded in R^3, shape (n, 3); omega2/omega1 irrational."""
    t = dt * np.arange(n)
    rho = R + r * np.cos(omega2 * t)
    return np.column_stack([rho * np.cos(omega1 * t), rho * np.sin(omega1 * t),
                            r * np.sin(omega2 * t)])


def henon_fast(n: int, *, a: float = 1.4, b: float = 0.3, x0=(0.1, 0.1),
               discard: int = 1000) -> np.ndarray:
    """Henon (1976) map iterates, shape (n, 2); compiled twin of :func:`henon` for long orbits."""
    return _nb_henon(a, b, float(x0[0]), float(x0[1]), int(n), int(discard))


@njit(cache=True)
def _nb_henon(a, b, x, y, n, discard):  # pragma: no cover
    out = np.empty((n, 2))
    for i in range(discard + n):
        x, y = 1.0 - a * x * x + y, b * x
        if i >= discard:
            out[i - discard, 0] = x
            out[i - discard, 1] = y
    return out

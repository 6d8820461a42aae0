"""Shooting / Newton for periodic orbits, monodromy matrices and Floquet multipliers.

Generic over models that supply numba-compiled ``rhs(t, y, s, p, dydt)`` and
``jac(t, y, s, p, J)`` (array-form first-class functions: write dy/dt, resp. ∂f/∂y).
The flow and its variational equation Φ' = J(t, y(t)) Φ, Φ(0) = I, are integrated together by
fixed-step RK4 in one compiled call; integrating the variational equation with the same RK4
stages is *exactly* the derivative of the discrete RK4 map, so Newton converges quadratically on
the discretised problem (Deuflhard & Bornemann 2002, Sect. 8; cited by Brommundt 2004, Sect. 4.2).

* :func:`monodromy`: one period of state + Φ (the Newton matrix and the Floquet multipliers).
* :func:`shoot_forced`: T-periodic orbits of forced systems (T = n 2π/Ω known), e.g. the
  n-revolution sub-harmonics of Brommundt's eq. (19).
* :func:`shoot_autonomous`: limit cycles with unknown period and a phase condition y_k(0) = c
  (Brommundt's eq. (29) uses ẏ(0) = -c0).
* :func:`continue_forced`: natural-parameter continuation in the speed with step halving and a
  secant predictor, stopping at a fold (the border of a locking interval, where a multiplier
  reaches 1, Brommundt Fig. 10).

States may contain components that are not periodic, e.g. a shaft angle Φ that advances by
2π n: list the periodic ones in ``free``; the others are kept at their initial values at t0
(for a forced orbit with Φ in the state this fixes the stroboscopic phase).
"""
from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from rotor_twin.integrate.errors import ShootingError


@njit(cache=True)
def _matmul_into(A, B, C):  # pragma: no cover
    m = A.shape[0]
    for i in range(m):
        for j in range(m):
            acc = 0.0
            for k in range(m):
                acc += A[i, k] * B[k, j]
            C[i, j] = acc


@njit(cache=False)  # takes functions: not cacheable across processes
def rk4_flow_monodromy(rhs, jac, y, t0, T, n_steps, p, s, Phi, ymax):  # pragma: no cover
    """Integrate y and Φ' = J Φ (Φ(t0) = I) over [t0, t0 + T] with ``n_steps`` RK4 steps.

    ``y`` and ``Phi`` are overwritten with y(t0 + T) and the monodromy/transition matrix;
    ``ymax`` receives max_t |y_k(t)| over the steps (a natural scale for convergence tests).
    Returns False if the state or Φ became non-finite.
    """
    m = y.shape[0]
    h = T / n_steps
    k = np.empty((4, m))
    K = np.empty((4, m, m))
    ty = np.empty(m)
    TP = np.empty((m, m))
    J = np.empty((m, m))
    for a in range(m):
        ymax[a] = abs(y[a])
        for b in range(m):
            Phi[a, b] = 1.0 if a == b else 0.0
    for i in range(n_steps):
        t = t0 + i * h
        rhs(t, y, s, p, k[0])
        jac(t, y, s, p, J)
        _matmul_into(J, Phi, K[0])
        for a in range(m):
            ty[a] = y[a] + 0.5 * h * k[0, a]
            for b in range(m):
                TP[a, b] = Phi[a, b] + 0.5 * h * K[0, a, b]
        rhs(t + 0.5 * h, ty, s, p, k[1])
        jac(t + 0.5 * h, ty, s, p, J)
        _matmul_into(J, TP, K[1])
        for a in range(m):
            ty[a] = y[a] + 0.5 * h * k[1, a]
            for b in range(m):
                TP[a, b] = Phi[a, b] + 0.5 * h * K[1, a, b]
        rhs(t + 0.5 * h, ty, s, p, k[2])
        jac(t + 0.5 * h, ty, s, p, J)
        _matmul_into(J, TP, K[2])
        for a in range(m):
            ty[a] = y[a] + h * k[2, a]
            for b in range(m):
                TP[a, b] = Phi[a, b] + h * K[2, a, b]
        rhs(t + h, ty, s, p, k[3])
        jac(t + h, ty, s, p, J)
        _matmul_into(J, TP, K[3])
        for a in range(m):
            y[a] += h / 6.0 * (k[0, a] + 2.0 * k[1, a] + 2.0 * k[2, a] + k[3, a])
            for b in range(m):
                Phi[a, b] += h / 6.0 * (K[0, a, b] + 2.0 * K[1, a, b] + 2.0 * K[2, a, b]
                                        + K[3, a, b])
        for a in range(m):
            if not np.isfinite(y[a]):
                return False
            if abs(y[a]) > ymax[a]:
                ymax[a] = abs(y[a])
    for a in range(m):
        for b in range(m):
            if not np.isfinite(Phi[a, b]):
                return False
    return True


@njit(cache=False)  # takes functions: not cacheable across processes
def rk4_flow(rhs, y, t0, T, n_steps, p, s):  # pragma: no cover
    """Integrate y over [t0, t0 + T] with ``n_steps`` RK4 steps (in place); False if non-finite."""
    m = y.shape[0]
    h = T / n_steps
    k1 = np.empty(m)
    k2 = np.empty(m)
    k3 = np.empty(m)
    k4 = np.empty(m)
    tmp = np.empty(m)
    for i in range(n_steps):
        t = t0 + i * h
        rhs(t, y, s, p, k1)
        for q in range(m):
            tmp[q] = y[q] + 0.5 * h * k1[q]
        rhs(t + 0.5 * h, tmp, s, p, k2)
        for q in range(m):
            tmp[q] = y[q] + 0.5 * h * k2[q]
        rhs(t + 0.5 * h, tmp, s, p, k3)
        for q in range(m):
            tmp[q] = y[q] + h * k3[q]
        rhs(t + h, tmp, s, p, k4)
        for q in range(m):
            y[q] += h / 6.0 * (k1[q] + 2.0 * k2[q] + 2.0 * k3[q] + k4[q])
        for q in range(m):
            if not np.isfinite(y[q]):
                return False
    return True


# ------------------------------------------------------------------------------ results


@dataclass
class Monodromy:
    """End state, full transition matrix Φ(T) and orbit scale of one integrated period."""

    y_end: np.ndarray
    matrix: np.ndarray
    scale: np.ndarray


@dataclass
class PeriodicOrbit:
    """A periodic orbit found by shooting, with its Floquet multipliers.

    ``y0`` is the full state at ``t0``; ``period`` the period T; ``monodromy`` the
    (n_free, n_free) block of Φ(T) for the periodic components ``free``; ``multipliers`` its
    eigenvalues sorted by decreasing modulus (for an autonomous orbit one of them is the trivial
    1); ``residual`` the final scaled periodicity defect max_k |y_k(T) - y_k(0)| / scale_k.
    """

    y0: np.ndarray
    period: float
    speed: float
    free: np.ndarray
    monodromy: np.ndarray
    multipliers: np.ndarray
    scale: np.ndarray
    residual: float
    iterations: int
    autonomous: bool = False

    @property
    def max_multiplier(self) -> float:
        """Largest |μ| excluding, for an autonomous orbit, the trivial multiplier closest to 1."""
        mu = self.multipliers
        if self.autonomous:
            i = int(np.argmin(np.abs(mu - 1.0)))
            mu = np.delete(mu, i)
        return float(np.max(np.abs(mu))) if mu.size else 0.0

    @property
    def stable(self) -> bool:
        """True when every (non-trivial) multiplier lies inside the unit circle."""
        return self.max_multiplier < 1.0

    @property
    def frequency(self) -> float:
        """Angular frequency 2π/T of the orbit."""
        return 2.0 * math.pi / self.period


@dataclass
class Branch:
    """A branch of forced periodic orbits traced in the speed (see :func:`continue_forced`)."""

    speeds: np.ndarray
    orbits: list[PeriodicOrbit] = field(repr=False)
    max_multiplier: np.ndarray
    end_reason: str
    last_step: float

    @property
    def border(self) -> float:
        """Last converged speed: the fold (end of the branch) within ``last_step``."""
        return float(self.speeds[-1])


# ----------------------------------------------------------------------------- functions


def _as_free(free: Sequence[int] | None, m: int) -> np.ndarray:
    idx = np.arange(m) if free is None else np.asarray(free, dtype=np.int64)
    if idx.size == 0 or idx.min() < 0 or idx.max() >= m or len(set(idx.tolist())) != idx.size:
        raise ValueError(f"free: must be distinct state indices in [0, {m - 1}] (got {free})")
    return idx


def monodromy(rhs: Callable, jac: Callable, y0: np.ndarray, p: np.ndarray, speed: float,
              period: float, n_steps: int, t0: float = 0.0) -> Monodromy:
    """Integrate one period of the flow and its variational equation (compiled RK4).

    ``n_steps`` fixes the step h = period/n_steps: choose it for both accuracy and RK4
    stability of the stiffest Jacobian eigenvalue (h |λ| < 2.78), and check by doubling it.
    """
    if not period > 0 or n_steps < 1:
        raise ValueError(f"period, n_steps: must be > 0 and >= 1 (got {period}, {n_steps})")
    y = np.array(y0, dtype=np.float64)
    m = y.shape[0]
    Phi = np.empty((m, m))
    ymax = np.empty(m)
    ok = rk4_flow_monodromy(rhs, jac, y, float(t0), float(period), int(n_steps), p,
                            float(speed), Phi, ymax)
    if not ok:
        raise ShootingError(f"shooting: the flow became non-finite within one period "
                            f"(T = {period:g}, n_steps = {n_steps})")
    return Monodromy(y_end=y, matrix=Phi, scale=ymax)


def floquet_multipliers(matrix: np.ndarray) -> np.ndarray:
    """Eigenvalues of a monodromy matrix by decreasing modulus (the characteristic multipliers)."""
    mu = np.linalg.eigvals(matrix)
    return mu[np.argsort(-np.abs(mu), kind="stable")]


def _orbit(y0, T, speed, free, mono, res, it, autonomous) -> PeriodicOrbit:
    M = mono.matrix[np.ix_(free, free)]
    return PeriodicOrbit(y0=np.array(y0), period=float(T), speed=float(speed), free=free,
                         monodromy=M, multipliers=floquet_multipliers(M), scale=mono.scale,
                         residual=float(res), iterations=it, autonomous=autonomous)


def _defect(mono: Monodromy, y: np.ndarray, free: np.ndarray,
            scale_floor: float) -> tuple[np.ndarray, np.ndarray, float]:
    scale = np.maximum(mono.scale[free], scale_floor * max(mono.scale[free].max(), 1e-300))
    r = mono.y_end[free] - y[free]
    return r, scale, float(np.max(np.abs(r) / scale))


def _newton(evaluate, solve, z, tol, max_iter):
    """Damped Newton on z: ``evaluate(z) -> (state, defect)``, ``solve(state) -> step``."""
    st, res = evaluate(z)
    for it in range(1, max_iter + 1):
        if res < tol:
            return z, st, res, it - 1
        dz = solve(st)
        lam = 1.0
        while True:
            z_try = z + lam * dz
            try:
                st_try, res_try = evaluate(z_try)
            except ShootingError:
                st_try, res_try = None, math.inf
            if res_try < res or lam < 1.0 / 16:
                break
            lam *= 0.5
        if st_try is None:
            raise ShootingError("shooting: every damped Newton step left the finite region")
        z, st, res = z_try, st_try, res_try
    if res < tol:
        return z, st, res, max_iter
    raise ShootingError(f"shooting: Newton did not converge in {max_iter} iterations "
                        f"(scaled defect {res:.3g}, tol {tol:g})")


def shoot_forced(rhs: Callable, jac: Callable, y0: np.ndarray, p: np.ndarray, speed: float,
                 period: float, n_steps: int, free: Sequence[int] | None = None,
                 t0: float = 0.0, tol: float = 1e-10, max_iter: int = 30,
                 scale_floor: float = 1e-9) -> PeriodicOrbit:
    """Newton shooting for a T-periodic orbit of a forced system: y_free(T) = y_free(0).

    Algorithm: from the guess ``y0`` integrate one period with the variational equation; solve
    (Φ_ff - I) Δ = -(y_free(T) - y_free(0)) and update, halving Δ while the scaled defect does
    not decrease (damped Newton). Converged when the scaled defect max_k |y_k(T) - y_k(0)| /
    scale_k < ``tol``, the scale of component k being max_t |y_k(t)| on the orbit (floored at
    ``scale_floor`` times the largest one, so a vanishing component does not dominate).

    Knobs: ``period`` is the known forcing multiple (n 2π/Ω for an n-revolution sub-harmonic);
    ``n_steps`` the RK4 steps per period (see :func:`monodromy`); ``free`` the periodic state
    indices (exclude shaft angles); ``tol`` ~1e-10 is near the RK4 round-off for ~1e4 steps.
    Raises :class:`ShootingError` if Newton does not converge in ``max_iter`` iterations.
    """
    y_base = np.array(y0, dtype=np.float64)
    fi = _as_free(free, y_base.shape[0])
    n = fi.size

    def evaluate(z):
        y = y_base.copy()
        y[fi] = z
        mono = monodromy(rhs, jac, y, p, speed, period, n_steps, t0)
        r, scale, res = _defect(mono, y, fi, scale_floor)
        return (mono, r), res

    def solve(st):
        mono, r = st
        A = mono.matrix[np.ix_(fi, fi)] - np.eye(n)
        try:
            return np.linalg.solve(A, -r)
        except np.linalg.LinAlgError:
            raise ShootingError("shooting: singular Newton matrix (Φ - I); a multiplier is 1 "
                                "(fold, or an autonomous orbit: use shoot_autonomous)") from None

    z, (mono, _), res, it = _newton(evaluate, solve, y_base[fi].copy(), tol, max_iter)
    y = y_base.copy()
    y[fi] = z
    return _orbit(y, period, speed, fi, mono, res, it, False)


def shoot_autonomous(rhs: Callable, jac: Callable, y0: np.ndarray, p: np.ndarray, speed: float,
                     period: float, n_steps: int, phase_index: int,
                     free: Sequence[int] | None = None, t0: float = 0.0, tol: float = 1e-10,
                     max_iter: int = 30, scale_floor: float = 1e-9) -> PeriodicOrbit:
    """Newton shooting for a limit cycle of unknown period with the phase condition y_k(0) = c.

    Unknowns: the free components except ``phase_index`` (kept at its value in ``y0``, which
    the cycle must cross transversally, e.g. a velocity component through 0 or -c0 as in
    Brommundt eq. (29)) and the period T; equations y_free(T) = y_free(0). The Newton matrix is
    [Φ_ff - I without column k | f_free(y(T))]; the RK4 step h = T/n_steps follows T. Knobs as
    in :func:`shoot_forced`; ``period`` is the initial guess (e.g. from zero crossings of a
    simulation). One multiplier of the result is the trivial 1 (a check of the accuracy).
    """
    y_base = np.array(y0, dtype=np.float64)
    m = y_base.shape[0]
    fi = _as_free(free, m)
    if phase_index not in set(fi.tolist()):
        raise ValueError(f"phase_index: must be one of the free indices {fi.tolist()} "
                         f"(got {phase_index})")
    if not period > 0:
        raise ValueError(f"period: must be > 0 (got {period})")
    n = fi.size
    kpos = int(np.where(fi == phase_index)[0][0])
    others = np.delete(np.arange(n), kpos)
    idx = fi[others]
    T0 = float(period)
    f_end = np.empty(m)

    def unpack(z):
        y = y_base.copy()
        y[idx] = z[:n - 1]
        return y, T0 * (1.0 + z[n - 1])  # period as a relative unknown (well scaled)

    def evaluate(z):
        y, T = unpack(z)
        if not T > 0:
            raise ShootingError(f"shooting: the period became non-positive (T = {T:g})")
        mono = monodromy(rhs, jac, y, p, speed, T, n_steps, t0)
        r, scale, res = _defect(mono, y, fi, scale_floor)
        return (mono, r, T), res

    def solve(st):
        mono, r, T = st
        rhs(t0 + T, mono.y_end, float(speed), p, f_end)
        A = np.empty((n, n))
        Mff = mono.matrix[np.ix_(fi, fi)] - np.eye(n)
        A[:, :n - 1] = Mff[:, others]
        A[:, n - 1] = f_end[fi] * T0
        try:
            return np.linalg.solve(A, -r)
        except np.linalg.LinAlgError:
            raise ShootingError("shooting: singular Newton matrix; the phase condition must be "
                                "transversal to the flow (y_k' != 0 at t0)") from None

    z0 = np.zeros(n)
    z0[:n - 1] = y_base[idx]
    z, (mono, _, T), res, it = _newton(evaluate, solve, z0, tol, max_iter)
    y, T = unpack(z)
    return _orbit(y, T, speed, fi, mono, res, it, True)


def continue_forced(rhs: Callable, jac: Callable, orbit: PeriodicOrbit, p: np.ndarray,
                    period_of_speed: Callable[[float], float], step: float, stop: float,
                    h_max: float, min_step: float, free: Sequence[int] | None = None,
                    t0: float = 0.0, tol: float = 1e-10, max_points: int = 400,
                    stable_only: bool = True, max_iter: int = 8) -> Branch:
    """Natural-parameter continuation of a forced periodic orbit in the speed (the Ω of rhs).

    From ``orbit`` (a converged :func:`shoot_forced` result) the speed advances by ``step``
    toward ``stop``; each new orbit is found by Newton from a secant predictor (linear
    extrapolation of the last two points). When Newton fails, or (``stable_only``) lands on an
    orbit with max|μ| ≥ 1 (the saddle partner beyond a fold), the step is halved; the branch
    ends when the step falls below ``min_step`` (its end is then a fold, e.g. a border of a
    locking interval, located to within ``min_step``) or at ``stop``. ``period_of_speed(s)``
    gives T (n 2π/s for an n-revolution sub-harmonic); the RK4 step is at most ``h_max``.
    Choose ``step`` ~ 1/20 of the expected interval and ``min_step`` at the accuracy you need;
    ``max_iter`` (Newton iterations per point) is small because a good predictor converges in
    2-4 iterations and a failing attempt near the fold should be abandoned quickly.
    """
    direction = math.copysign(1.0, stop - orbit.speed)
    step = abs(step) * direction
    speeds = [orbit.speed]
    orbits = [orbit]
    reason = "stop reached"
    s = orbit.speed
    while len(orbits) < max_points:
        if (stop - s) * direction <= 0:
            break
        s_new = s + step
        if (s_new - stop) * direction > 0:
            s_new = stop
        if len(orbits) >= 2:
            o1, o2 = orbits[-2], orbits[-1]
            w = (s_new - o2.speed) / (o2.speed - o1.speed)
            guess = o2.y0 + w * (o2.y0 - o1.y0)
        else:
            guess = orbits[-1].y0
        T = period_of_speed(s_new)
        n_steps = max(1, int(math.ceil(T / h_max)))
        try:
            o = shoot_forced(rhs, jac, guess, p, s_new, T, n_steps, free, t0, tol, max_iter)
            ok = (not stable_only) or o.stable
        except ShootingError:
            ok = False
        if ok:
            speeds.append(s_new)
            orbits.append(o)
            s = s_new
        else:
            step *= 0.5
            if abs(step) < min_step:
                reason = "fold (Newton failed below min_step)"
                break
    else:
        reason = "max_points reached"
    return Branch(speeds=np.array(speeds), orbits=orbits,
                  max_multiplier=np.array([o.max_multiplier for o in orbits]),
                  end_reason=reason, last_step=abs(step))

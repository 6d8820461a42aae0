"""Steady-state analyses of the Jeffcott rub rotor: the closed-form whirl orbits and Floquet.

Equation numbers are those of ``docs/models/jeffcott_rub.md``:

* :func:`unbalance_response`: the synchronous orbit without contact, eq. (6);
* :func:`synchronous_rub`: the forward synchronous full annular rub, eqs. (7), (8), the
  steady state of Black (1968) and Choy & Padovan (1987) for a rigid stator;
* :func:`rolling_whirl`: the backward whirl that rolls on the stator without slip (dry
  friction whirl), eq. (9);
* :func:`sliding_whip`: the backward whirl that slides on the stator (dry friction whip),
  eq. (10);
* :func:`whirl_statistics`: radius, whirl direction and frequency of a simulated orbit;
* :func:`floquet_exponents`: the Floquet exponents of a synchronous orbit from the monodromy
  matrix of the stroboscopic map (central differences), the check of Benettin's exponent.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from rotor_twin.models.jeffcott_rub.model import JeffcottRub
from rotor_twin.models.jeffcott_rub.params import JeffcottRubParams

__all__ = ["RubOrbit", "WhirlStatistics", "floquet_exponents", "rolling_whirl", "sliding_whip",
           "synchronous_rub", "unbalance_response", "whirl_statistics"]


@dataclass(frozen=True)
class RubOrbit:
    """A circular whirl orbit z = x + i y = r exp(i φ(t)) of constant radius.

    ``omega_w``: whirl angular velocity φ̇ [rad/s] (> 0 forward, < 0 backward); ``psi``: the
    phase lag of the orbit behind the unbalance, φ = θ − ψ (synchronous orbits only, else nan);
    ``F_N``: the contact normal force [N] (0 without contact).
    """

    r: float
    psi: float
    omega_w: float
    F_N: float

    def state(self, speed: float, theta: float = 0.0) -> np.ndarray:
        """The state (x, y, ẋ, ẏ, θ) on the orbit at shaft angle ``theta`` (φ = θ − ψ)."""
        phi = theta - (self.psi if math.isfinite(self.psi) else 0.0)
        w = self.omega_w
        return np.array([self.r * math.cos(phi), self.r * math.sin(phi),
                         -self.r * w * math.sin(phi), self.r * w * math.cos(phi), theta])


def unbalance_response(params: JeffcottRubParams, speed: float) -> RubOrbit:
    """Eq. (6): r = e Ω² / sqrt((ω_n² − Ω²)² + (2 ζ ω_n Ω)²), tan ψ = 2ζω_nΩ/(ω_n² − Ω²).

    Valid while r ≤ δ (no contact).
    """
    wn, z, s = params.omega_n, params.zeta, float(speed)
    re, im = wn * wn - s * s, 2.0 * z * wn * s
    return RubOrbit(r=params.e * s * s / math.hypot(re, im), psi=math.atan2(im, re),
                    omega_w=s, F_N=0.0)


def _rub_terms(params: JeffcottRubParams, s: float, r: float) -> tuple[float, float]:
    """Real and imaginary parts of eq. (7) divided out: (A(r), B(r)) with A + iB = m e Ω² e^{iψ}."""
    P = params
    fn = P.k_s * (r - P.delta)
    sig = math.tanh((P.R + r) * s / P.v_s)
    return (P.k - P.m * s * s) * r + fn, P.c * s * r + P.mu * sig * fn


def synchronous_rub(params: JeffcottRubParams, speed: float) -> list[RubOrbit]:
    """Every forward synchronous full-annular-rub orbit at ``speed``: eqs. (7), (8).

    With z = x + i y = r exp(i(θ − ψ)), r > δ constant, whirl at Ω, eq. (1) becomes the complex
    balance (slip velocity (3) v_rel = (R + r) Ω > 0, σ = tanh(v_rel/v_s))::

        [(k − m Ω²) r + k_s (r − δ)] + i [c Ω r + μ σ k_s (r − δ)] = m e Ω² e^{iψ}      (7)

    whose modulus gives one equation in r alone, A(r)² + B(r)² = (m e Ω²)² (8), and whose
    argument the phase, ψ = atan2(B, A). The roots r > δ are bracketed on a grid of 4000
    intervals up to the radius where the contact spring alone would balance the unbalance
    force, and polished by Brent's method (scipy ``brentq``, xtol 1e-16 m). Returns them in
    increasing r (an empty list if the unbalance cannot reach the stator); the orbits are not
    necessarily stable (:func:`floquet_exponents`).
    """
    P = params
    s = float(speed)
    F = P.m * P.e * s * s

    def g(r: float) -> float:
        a, b = _rub_terms(P, s, r)
        return math.hypot(a, b) - F

    k_min = max(abs(P.k + P.k_s - P.m * s * s), P.c * s, 1e-12 * P.k_s)
    r_hi = P.delta + 4.0 * (F + P.k_s * P.delta) / k_min + 1e-3
    grid = P.delta + (r_hi - P.delta) * np.linspace(0.0, 1.0, 4001) ** 2
    vals = [g(float(r)) for r in grid]
    roots = []
    for i in range(len(grid) - 1):
        if vals[i] == 0.0:
            roots.append(float(grid[i]))
        elif vals[i] * vals[i + 1] < 0.0:
            roots.append(brentq(g, float(grid[i]), float(grid[i + 1]), xtol=1e-16,
                                rtol=1e-15, maxiter=500))
    out = []
    for r in roots:
        if r <= P.delta:
            continue
        a, b = _rub_terms(P, s, r)
        out.append(RubOrbit(r=r, psi=math.atan2(b, a), omega_w=s, F_N=P.k_s * (r - P.delta)))
    return out


def rolling_whirl(params: JeffcottRubParams, speed: float) -> RubOrbit:
    """Eq. (9): the backward whirl that rolls on the stator without slip (v_rel = 0).

    Rolling, R Ω + r φ̇ = 0 in eq. (3), with the radial balance of eq. (1) for a circular
    backward orbit, m ω² r = k r + k_s (r − δ) (ω = −φ̇ > 0), gives r = R Ω/ω and::

        m R Ω ω² + k_s δ ω − (k + k_s) R Ω = 0                                        (9)

    ω = [−k_s δ + sqrt((k_s δ)² + 4 m (k + k_s) (R Ω)²)] / (2 m R Ω). This is the dry-friction
    backward whirl of Black (1968) and Crandall (1990) with the stator's compliance lumped
    into k_s. It needs F_N > 0, i.e. ω > ω_n: R Ω/δ > ω_n. For a stiff stator at low speed
    (k_s δ ≫ m ω_c R Ω) ω → R Ω/δ, rolling on the clearance circle; at high speed
    ω → ω_c = sqrt((k + k_s)/m), the natural frequency of the rotor held by the stator.
    The tangential balance is met by a small slip velocity, v_rel = v_s artanh(c ω r/(μ F_N)),
    which the regularised friction needs; the orbit exists while c ω r < μ F_N. At the speeds
    of the scenarios r − δ is many clearances (the contact spring would have to give way by
    millimetres): the simulation leaves r_max and raises DivergenceError, as a real machine
    in dry whirl is destroyed.
    """
    P = params
    s = float(speed)
    if not s > 0:
        raise ValueError(f"speed: must be > 0 (got {s!r}) [rad/s]")
    a = P.m * P.R * s
    w = (-P.k_s * P.delta + math.sqrt((P.k_s * P.delta) ** 2 + 4.0 * a * (P.k + P.k_s) * P.R * s)
         ) / (2.0 * a)
    r = P.R * s / w
    if not r > P.delta:
        raise ValueError(f"speed: no rolling whirl at {s:g} rad/s (it needs R Ω/δ > ω_n, "
                         f"Ω > {P.delta * P.omega_n / P.R:.4g} rad/s)")
    return RubOrbit(r=r, psi=math.nan, omega_w=-w, F_N=P.k_s * (r - P.delta))


def sliding_whip(params: JeffcottRubParams, speed: float) -> RubOrbit:
    """Eq. (10): the backward whirl that slides on the stator, the dry friction whip.

    A circular backward orbit z = r exp(−i ω t) (ω > 0) in contact, with the unbalance left
    out, turns eq. (1) into [(k − m ω²) r + k_s (r − δ)] + i [−c ω r + μ σ k_s (r − δ)] = 0:
    the friction force μ F_N drives the backward whirl and its power balances the damping,
    μ σ F_N = c ω r, while the contact spring supplies the centripetal force,
    F_N = (m ω² − k) r. Eliminating F_N::

        μ σ (m ω² − k) = c ω,      r = k_s δ / (k_s − (m ω² − k))                  (10)

    with σ = tanh((R Ω − r ω)/v_s) ≈ 1 while the disc surface slides (R Ω ≫ r ω). Hence
    ω = [c/(μσ) + sqrt((c/(μσ))² + 4 m k)]/(2m) = ω_n (sqrt(1 + (ζ/μσ)²) + ζ/(μσ)): just
    above the natural frequency, the more so the larger the damping relative to the friction,
    and independent of the speed (the signature of whip, Muszynska 2005; Bently & Hatch
    2002), at a radius only F_N/k_s beyond the clearance (a light, grazing contact).
    σ is found by fixed-point iteration from σ = 1 (it changes ω by < 1e-12 here). The orbit
    needs r ω < R Ω (sliding) and m ω² < k + k_s.
    """
    P = params
    s = float(speed)
    if not P.mu > 0:
        raise ValueError(f"mu: a whip needs friction, must be > 0 (got {P.mu!r})")
    sig = 1.0
    w = r = math.nan
    for _ in range(50):
        a = P.c / (P.mu * sig)
        w = (a + math.sqrt(a * a + 4.0 * P.m * P.k)) / (2.0 * P.m)
        r = P.k_s * P.delta / (P.k_s - (P.m * w * w - P.k))
        new = math.tanh((P.R * s - r * w) / P.v_s)
        if new <= 0.0 or r <= 0.0:
            raise ValueError(f"speed: no sliding whip at {s:g} rad/s (r ω ≥ R Ω)")
        if abs(new - sig) < 1e-15:
            break
        sig = new
    return RubOrbit(r=r, psi=math.nan, omega_w=-w, F_N=P.k_s * (r - P.delta))


@dataclass(frozen=True)
class WhirlStatistics:
    """Radius, direction and frequency of a simulated orbit (``whirl_statistics``)."""

    r_mean: float        # mean radius [m]
    r_min: float
    r_max: float
    L_mean: float        # mean of x ẏ − y ẋ [m²/s] (> 0 forward, < 0 backward whirl)
    omega_w: float       # mean whirl angular velocity [rad/s] from the unwrapped angle
    contact_fraction: float  # share of samples with r > δ

    def to_dict(self) -> dict[str, float]:
        """The fields as a plain dict."""
        return dict(self.__dict__)


def whirl_statistics(model: JeffcottRub, t: np.ndarray, y: np.ndarray) -> WhirlStatistics:
    """Statistics of the output rows ``y`` (columns of ``model.channels``) at times ``t``.

    The whirl angular velocity is the growth of the unwrapped angle atan2(y, x) over the record
    divided by its length (exact for a circular orbit; the dominant whirl for a sum of orbits
    whose larger one does not shrink below the other).
    """
    x, yy = y[:, 0], y[:, 1]
    xd, yd = y[:, 2], y[:, 3]
    r = np.hypot(x, yy)
    phi = np.unwrap(np.arctan2(yy, x))
    return WhirlStatistics(r_mean=float(r.mean()), r_min=float(r.min()), r_max=float(r.max()),
                           L_mean=float(np.mean(x * yd - yy * xd)),
                           omega_w=float((phi[-1] - phi[0]) / (t[-1] - t[0])),
                           contact_fraction=float(np.mean(r > model.params.delta)))


def floquet_exponents(model: JeffcottRub, state: np.ndarray, speed: float,
                      eps: float = 1e-9) -> np.ndarray:
    """Floquet exponents [1/s] of the synchronous orbit through ``state``, largest real part first.

    The monodromy matrix of the stroboscopic map over one revolution T = 2π/Ω is built by
    central differences of :meth:`JeffcottRub.stroboscopic` in the four coordinates
    (x, y, ẋ, ẏ) (steps ``eps`` δ in position and ``eps`` δ Ω in velocity, the phase θ held);
    the exponents are log(multipliers)/T. ``state`` must lie on a period-1 orbit (the map's
    fixed point) for the result to be its Floquet spectrum.
    """
    s = float(speed)
    T = model.strobe_period(s)
    d = model.params.delta
    steps = np.array([eps * d, eps * d, eps * d * s, eps * d * s])
    M = np.empty((4, 4))
    for j in range(4):
        cols = []
        for sign in (1.0, -1.0):
            y = np.array(state, dtype=float)
            y[j] += sign * steps[j]
            cols.append(model.stroboscopic(y, s, 1)[0, :4])
        M[:, j] = (cols[0] - cols[1]) / (2.0 * steps[j])
    mult = np.linalg.eigvals(M)
    exps = np.log(mult.astype(complex)) / T
    return exps[np.argsort(-exps.real)]

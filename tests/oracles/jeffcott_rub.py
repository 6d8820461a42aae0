"""Reference forms of the Jeffcott rub rotor (docs/models/jeffcott_rub.md), written independently.

* :func:`rhs_numpy`: eqs. (1)–(4) in numpy, term by term as the doc prints them (the compiled
  ``equations.f`` is compared with it);
* :func:`full_rub_steady_state`: the forward synchronous full-annular-rub orbit, the two real
  equations of eq. (7) in the unknowns (r, ψ) solved together by ``scipy.optimize.fsolve``
  (``studies.synchronous_rub`` solves the modulus equation (8) in r alone by bracketing);
* :func:`sliding_whip_frequency`: the root of eq. (10) by ``scipy.optimize.brentq``.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq, fsolve


def rhs_numpy(P, y: np.ndarray, speed: float) -> np.ndarray:
    """d(x, y, ẋ, ẏ, θ)/dt of eqs. (1)–(4) for parameters ``P`` (a JeffcottRubParams)."""
    x, yy, xd, yd, th = (float(v) for v in y)
    r = math.hypot(x, yy)
    fx = fy = 0.0
    if r > P.delta:
        fn = P.k_s * (r - P.delta)                          # (2)
        vrel = P.R * speed + (x * yd - yy * xd) / r         # (3)
        sig = math.tanh(vrel / P.v_s)
        n = np.array([x, yy]) / r                           # outward normal
        t = np.array([-yy, x]) / r                          # counter-clockwise tangent
        f = -fn * n - P.mu * fn * sig * t                   # (4)
        fx, fy = float(f[0]), float(f[1])
    c = 2.0 * P.zeta * math.sqrt(P.k * P.m)
    fu = P.m * P.e * speed ** 2
    ax = (fu * math.cos(th) - c * xd - P.k * x + fx) / P.m  # (1)
    ay = (fu * math.sin(th) - c * yd - P.k * yy + fy) / P.m
    return np.array([xd, yd, ax, ay, speed])


def full_rub_steady_state(P, speed: float) -> tuple[float, float]:
    """(r, ψ) of the forward synchronous full rub z = r exp(i(Ωt − ψ)), r > δ: eq. (7).

    Residuals: (k − mΩ²) r + k_s (r − δ) − m e Ω² cos ψ and
    c Ω r + μ σ k_s (r − δ) − m e Ω² sin ψ, σ = tanh((R + r) Ω/v_s); started just outside the
    clearance with the phase of the contact-free response.
    """
    s = float(speed)
    c = 2.0 * P.zeta * math.sqrt(P.k * P.m)
    F = P.m * P.e * s * s

    def res(u):
        r, psi = u
        fn = P.k_s * (r - P.delta)
        sig = math.tanh((P.R + r) * s / P.v_s)
        return [(P.k - P.m * s * s) * r + fn - F * math.cos(psi),
                c * s * r + P.mu * sig * fn - F * math.sin(psi)]

    wn2 = P.k / P.m
    psi0 = math.atan2(2.0 * P.zeta * math.sqrt(wn2) * s, wn2 - s * s)
    sol, info, ier, msg = fsolve(res, [1.01 * P.delta, psi0], xtol=1e-12, full_output=True)
    assert ier == 1, msg
    return float(sol[0]), float(sol[1])


def sliding_whip_frequency(P) -> float:
    """ω > 0 of μ (m ω² − k) = c ω (eq. (10) with σ = 1), by bracketing."""
    c = 2.0 * P.zeta * math.sqrt(P.k * P.m)
    wn = math.sqrt(P.k / P.m)
    return brentq(lambda w: P.mu * (P.m * w * w - P.k) - c * w, wn, 10.0 * wn, xtol=1e-13)

"""Studies of the MHD-bearing rotor (paper 001): linearisation and the multiple-scales solution.

:func:`linearize`: the Jacobian of the model at its static equilibrium and its eigen-structure
(damped natural frequencies, stability).

The method of multiple scales for the soft-material quadratic model, Eq. (1). The deck shifts
the soft-material (PD control) equations to the static equilibrium, keeps the linear and
quadratic terms of the Taylor series, and casts them as Eq. (1)

    ẍ + α x − β ẏ = −2 μ1 ẋ + α1 x² + α2 y² + α3 x ẋ + α4 x y + α5 x ẏ + α6 y ẋ + α7 y ẏ
    ÿ + α y + β ẋ = −2 μ2 ẏ + β1 x² + β2 y² + β3 x ẋ + β4 x y + β5 x ẏ + β6 y ẋ + β7 y ẏ
                    + F cos(Ω t + τ)

(dimensionless time t = ω* t*). The linear part has the characteristic equation
ω⁴ − (2α + β²) ω² + α² = 0, so ω1 ω2 = α and ω2 − ω1 = β; the mode shapes y = Λ_n x are
Λ1 = −i (backward whirl), Λ2 = +i (forward whirl). With x = ε x1 + ε² x2, T0 = t, T1 = ε t and
damping ordered εμ_n the deck derives (all re-derived here, see docs/models/mhd_bearing_rotor.md):

* the non-resonant case, Eqs. (2)–(4): free modes decaying at ε v_n with
  v_n = 2 ω_n (μ1 + μ2) / (4 ω_n − β (Im Λ_n + 1/Im Λ_n)) plus the linear forced term Φ1, Φ2;
* primary resonance Ω = ω2 + ε σ1 without internal resonance, Eqs. (5)–(7): the linear peak
  a2 = f / (|Im Λ2| |Im K2| √(v2² + σ1²));
* primary resonance with the 2:1 internal resonance ω2 = 2 ω1 − ε σ2: the modulation equations
  in polar form and their steady states. The directly excited mode saturates at
  a2* = √(16 ω1² (μ1+μ2)² + Im²K1 (σ1 − σ2)²) / √(φ² + ψ²), independent of f; above the
  threshold f_c = |Im Λ2| a2* √(4 ω2² (μ1+μ2)² + Im²K2 σ1²) the energy goes into the Ω/2 mode,
  a1² = −p/2 ± √(p²/4 − q).

Everything is in the deck's dimensionless units with ε absorbed (ε = 1: σ1 = Ω − ω2,
σ2 = 2 ω1 − ω2, f = F); the first-order results are invariant under that rescaling.
:func:`quadratic_rotor` takes the Eq. (1) coefficients from the model's parameters.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from rotor_twin.models.mhd_bearing_rotor.model import MHDBearingRotor, damped_frequencies
from rotor_twin.models.mhd_bearing_rotor.params import MHDBearingRotorParams

__all__ = ["ForcedResponse", "LinearModes", "Linearization", "QuadraticRotor", "SaturationResult",
           "frequency_response", "internal_resonance", "linear_modes", "linearize",
           "nonresonant_forced", "primary_resonance", "quadratic_rotor", "resonant_coefficients"]


@dataclass(frozen=True)
class Linearization:
    """Linearisation about the static equilibrium: Jacobian, eigenvalues [1/s], frequencies [Hz]."""

    jacobian: np.ndarray
    eigenvalues: np.ndarray
    frequencies_hz: np.ndarray
    """Damped natural frequencies |Im λ|/2π of the oscillatory pairs, ascending."""
    stable: bool
    """All non-zero eigenvalues have negative real part (zero ones: Bouc-Wen neutral directions)."""


def linearize(model: MHDBearingRotor, speed: float | None = None) -> Linearization:
    """Jacobian of the dynamic states at the static equilibrium and its eigen-structure.

    Uses the analytic Jacobian (:meth:`MHDBearingRotor.jacobian`) at rest (u = v = 0, z = 0)
    and at the phase θ_f = 0 with the excitation switched off. For the rigid material the two
    Bouc-Wen states add zero eigenvalues (z − k_z x is conserved by the linear dynamics); they
    are excluded from the stability verdict. For the quadratic formulation the spectrum is
    ω1, ω2 exactly.
    """
    Jd = model.jacobian(speed)
    ev = np.linalg.eigvals(Jd)
    nz = ev[np.abs(ev) > 1e-9 * model.params.omega]
    return Linearization(jacobian=Jd, eigenvalues=ev,
                         frequencies_hz=damped_frequencies(ev, model.params.omega),
                         stable=bool(np.all(nz.real < 0.0)))


@dataclass(frozen=True)
class QuadraticRotor:
    """Coefficients of Eq. (1): linear spectrum (ω1, ω2), damping μ1, μ2, quadratic α1..7, β1..7."""

    omega1: float
    omega2: float
    mu1: float
    mu2: float
    alpha_q: tuple[float, ...] = field(default=(0.0,) * 7)
    """α1..α7 (x equation)."""
    beta_q: tuple[float, ...] = field(default=(0.0,) * 7)
    """β1..β7 (y equation)."""

    def __post_init__(self) -> None:
        if not 0.0 < self.omega1 < self.omega2:
            raise ValueError(f"omega1: must be > 0 and < omega2 (got {self.omega1!r}, "
                             f"{self.omega2!r})")
        if len(self.alpha_q) != 7 or len(self.beta_q) != 7:
            raise ValueError("alpha_q: alpha_q and beta_q must have 7 entries each")

    @property
    def alpha(self) -> float:
        """Linear stiffness α = ω1 ω2 of Eq. (1)."""
        return self.omega1 * self.omega2

    @property
    def beta(self) -> float:
        """Gyroscopic coupling β = ω2 − ω1 of Eq. (1)."""
        return self.omega2 - self.omega1


def quadratic_rotor(params: MHDBearingRotorParams) -> QuadraticRotor:
    """The Eq. (1) coefficients of ``params`` as a :class:`QuadraticRotor`."""
    return QuadraticRotor(
        omega1=params.omega1, omega2=params.omega2, mu1=params.mu1, mu2=params.mu2,
        alpha_q=tuple(getattr(params, f"alpha{i}") for i in range(1, 8)),
        beta_q=tuple(getattr(params, f"beta{i}") for i in range(1, 8)))


@dataclass(frozen=True)
class LinearModes:
    """Linear modes of Eq. (1): frequencies, shapes y = Λ x, solvability factors K_n, decay v_n."""

    omega: np.ndarray
    Lambda: np.ndarray
    K: np.ndarray
    v: np.ndarray


@dataclass(frozen=True)
class ForcedResponse:
    """First-order non-resonant forced term: x = −2 Im Φ1 sin(Ωt+τ), y = 2 Φ2 cos(Ωt+τ)."""

    Phi1: complex
    Phi2: complex
    x_amplitude: float
    y_amplitude: float


@dataclass(frozen=True)
class SaturationResult:
    """Steady states of the 2:1 internal resonance with primary resonance Ω ≈ ω2."""

    a2_star: float
    """Saturation amplitude of the directly excited mode (independent of f)."""
    f_c: float
    """Forcing amplitude at which the linear branch reaches a2* (onset of saturation)."""
    a2_linear: float
    """Single-mode (a1 = 0) branch amplitude at this f."""
    a1: np.ndarray
    """Positive roots a1 of the coupled branch (0, 1 or 2 values; the Ω/2 amplitude)."""
    p: float
    q: float
    gamma2: float
    """Phase γ2 of the coupled branch [rad]."""
    sigma1: float
    sigma2: float


def linear_modes(m: QuadraticRotor) -> LinearModes:
    """ω_n, Λ_n = (α − ω_n²)/(i ω_n β), K_n = −4 i ω_n + 2 β Λ_n, v_n = −2 ω_n (μ1+μ2)/Im K_n.

    K_n and v_n follow from the solvability condition R1n − Λ_n R2n = 0 (left null vector
    (1, −Λ_n) of the Hermitian linear operator) at order ε²; with Λ_n = ∓i the deck's form
    v_n = 2ω_n(μ1+μ2)/(4ω_n − β(Im Λ_n + 1/Im Λ_n)) is the same number.
    """
    w = np.array([m.omega1, m.omega2], dtype=float)
    Lam = (m.alpha - w**2) / (1j * w * m.beta)
    K = -2j * w * (1.0 - Lam**2) + 2.0 * m.beta * Lam
    v = -2.0 * w * (m.mu1 + m.mu2) / K.imag
    return LinearModes(omega=w, Lambda=Lam, K=K, v=v)


def nonresonant_forced(m: QuadraticRotor, F: float, Omega: float) -> ForcedResponse:
    """Φ1 = (i/2) F β Ω / ((α−Ω²)² − β²Ω²), Φ2 = (1/2) F (α − Ω²)/((α−Ω²)² − β²Ω²) (Eq. (4))."""
    den = (m.alpha - Omega**2) ** 2 - (m.beta * Omega) ** 2
    if abs(den) < 1e-300:
        raise ValueError(f"Omega: {Omega!r} is a natural frequency (use the resonant cases)")
    Phi1 = 0.5j * F * m.beta * Omega / den
    Phi2 = 0.5 * F * (m.alpha - Omega**2) / den
    return ForcedResponse(Phi1=complex(Phi1), Phi2=complex(Phi2),
                          x_amplitude=abs(2.0 * Phi1.imag), y_amplitude=abs(2.0 * Phi2))


def resonant_coefficients(m: QuadraticRotor) -> tuple[complex, complex]:
    """(φ + iψ, ξ + iη): projected quadratic coefficients of A2 Ā1 (mode 1) and A1² (mode 2).

    q_a, p_a multiply A1² e^{2iω1T0} in the x and y equations; q_b, p_b multiply A2 Ā1
    e^{i(ω2−ω1)T0}; each projected with the left null vector (1, −Λ_n) of its mode.
    """
    md = linear_modes(m)
    w1, w2 = md.omega
    L1, L2 = md.Lambda
    L1c = np.conj(L1)

    def quad_a(c: tuple[float, ...]) -> complex:
        c1, c2, c3, c4, c5, c6, c7 = c
        return (c1 + L1**2 * c2 + 1j * w1 * c3 + L1 * c4 + 1j * w1 * L1 * (c5 + c6)
                + 1j * w1 * L1**2 * c7)

    def quad_b(c: tuple[float, ...]) -> complex:
        c1, c2, c3, c4, c5, c6, c7 = c
        return (2 * c1 + 2 * L1c * L2 * c2 + 1j * (w2 - w1) * c3 + (L2 + L1c) * c4
                + 1j * (w2 * L2 - w1 * L1c) * c5 + 1j * (w2 * L1c - w1 * L2) * c6
                + 1j * (w2 - w1) * L1c * L2 * c7)

    phi_psi = quad_b(m.alpha_q) - L1 * quad_b(m.beta_q)
    xi_eta = quad_a(m.alpha_q) - L2 * quad_a(m.beta_q)
    return complex(phi_psi), complex(xi_eta)


def primary_resonance(m: QuadraticRotor, F: float, Omega: float) -> float:
    """Linear-branch amplitude of x (and y) at Ω ≈ ω2: F/(|Im Λ2||Im K2|√(v2² + σ1²))."""
    md = linear_modes(m)
    s1 = Omega - m.omega2
    return float(F / (abs(md.Lambda[1].imag) * abs(md.K[1].imag) * math.hypot(md.v[1], s1)))


def internal_resonance(m: QuadraticRotor, F: float, Omega: float) -> SaturationResult:
    """Steady states of the 2:1 internal resonance (Ω = ω2 + σ1, 2ω1 = ω2 + σ2).

    Algorithm: on the coupled branch (a1 ≠ 0) the mode-1 modulation equations fix a2 = a2* and
    the phase γ2 (cos γ2 = (ψA + φB)/(φ²+ψ²), sin γ2 = (φA − ψB)/(φ²+ψ²), A = −2 Im K1 v1/a2*,
    B = Im K1 (σ1 − σ2)/a2*); eliminating γ1 from the mode-2 equations leaves the quadratic
    a1⁴ + p a1² + q = 0 with the deck's p, q. Positive real roots a1 are returned; a saturated
    response exists for f > f_c (q < 0, one root) and, when p < 0, also slightly below f_c (two
    roots, the smaller unstable). No stability analysis is done here.
    """
    md = linear_modes(m)
    w1, w2 = md.omega
    k1, k2 = md.K.imag
    l2 = md.Lambda[1].imag
    v1, v2 = md.v
    s1 = Omega - w2
    s2 = 2.0 * w1 - w2
    pp, xe = resonant_coefficients(m)
    phi, psi = pp.real, pp.imag
    xi, eta = xe.real, xe.imag
    n1 = phi * phi + psi * psi
    n2 = xi * xi + eta * eta
    if n1 == 0.0 or n2 == 0.0:
        raise ValueError("alpha_q: the quadratic terms do not couple the modes (no saturation)")
    a2s = abs(k1) * math.sqrt(4.0 * v1**2 + (s1 - s2) ** 2) / math.sqrt(n1)
    A = -2.0 * k1 * v1 / a2s
    B = k1 * (s1 - s2) / a2s
    c2 = (psi * A + phi * B) / n1
    sn2 = (phi * A - psi * B) / n1
    E = eta * c2 - xi * sn2
    G = xi * c2 + eta * sn2
    p = 4.0 * k2 * a2s * (v2 * E - s1 * G) / n2
    q = 4.0 * (a2s**2 * k2**2 * (v2**2 + s1**2) - F**2 / l2**2) / n2
    fc = abs(l2) * a2s * abs(k2) * math.hypot(v2, s1)
    disc = 0.25 * p * p - q
    roots = []
    if disc >= 0.0:
        for sgn in (1.0, -1.0):
            u = -0.5 * p + sgn * math.sqrt(disc)
            if u > 0.0:
                roots.append(math.sqrt(u))
    return SaturationResult(a2_star=a2s, f_c=fc, a2_linear=primary_resonance(m, F, Omega),
                            a1=np.array(sorted(set(roots), reverse=True)), p=p, q=q,
                            gamma2=math.atan2(sn2, c2), sigma1=s1, sigma2=s2)


def frequency_response(m: QuadraticRotor, F: float,
                       Omega: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Frequency-response curves near Ω ≈ ω2: (a2, a1) on the largest-a1 coupled branch, else
    linear.

    Returns arrays of the Ω-component a2 and the Ω/2-component a1 (a1 = 0 where only the
    single-mode branch exists). This is the FRC of the deck's figure "σ2 = 0, Ω = ω2".
    """
    Om = np.atleast_1d(np.asarray(Omega, dtype=float))
    a2 = np.empty_like(Om)
    a1 = np.zeros_like(Om)
    for i, w in enumerate(Om):
        r = internal_resonance(m, F, float(w))
        if r.a1.size and r.q < 0.0:
            a2[i], a1[i] = r.a2_star, r.a1[0]
        else:
            a2[i] = r.a2_linear
    return a2, a1

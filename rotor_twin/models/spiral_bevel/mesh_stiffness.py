"""Fourier-series fit of sampled mesh stiffness and geometric transmission error (paper 003).

Paper 003 (spiral bevel gears, pure torsional system) computes the mesh stiffness ``K_m`` and the
geometric transmission error (GTE) ``e`` of the gear pair with a nonlinear FE contact analysis
(ANSOL Calyx, loaded and unloaded tooth contact analysis) at ``N_1 = 21`` positions over one mesh
period, for the drive flank ("forward motion") and the coast flank ("reverse motion"): its
Table 11. The dynamic model uses truncated Fourier series of these samples, Eqs. (6) and (10),

    K_m(t) = k0 + sum_{j=1..S} [a_j cos(j w_m t) + b_j sin(j w_m t)]          (10)
    e(t)   = e0 + sum_{j=1..S} [ea_j cos(j w_m t) + eb_j sin(j w_m t)]         (6)

with ``S = 5`` (Table 9). The paper's own coefficients (its Table 13) are missing from the
extracted text, so :func:`fit_table11` refits them from Table 11 by linear least squares (for the
20 equispaced distinct samples of one period this is the truncated discrete Fourier transform).

The phase variable is the normalized mesh phase ``s = w_m t / (2 pi)`` (mod 1): the column
"Normalize step" of Table 11. Everything here is in SI units (N/m, m).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

# Table 11 of paper 003: normalized mesh step s, GTE [um] and mesh stiffness [N/m] for the forward
# (drive flank) and the reverse (coast flank) motion. The row s = 1 repeats s = 0 and is dropped.
# The extracted text prints "089.5220" for GTE_R at s = 0.15; it is read as 89.5220.
_TABLE11 = np.array([
    # s,    GTE_F [um], MS_F [N/m],   GTE_R [um], MS_R [N/m]
    [0.00, 57.4199, 167077194.0, 57.9535, 65259864.0],
    [0.05, 66.7241, 161191031.0, 68.2185, 64663942.0],
    [0.10, 76.1594, 154213691.0, 78.7352, 63708319.0],
    [0.15, 85.7161, 146394176.0, 89.5220, 62397179.0],
    [0.20, 95.1830, 138138892.0, 100.3302, 60805706.0],
    [0.25, 102.8398, 130738422.0, 108.8252, 59282854.0],
    [0.30, 108.3649, 124235413.0, 114.4459, 57890915.0],
    [0.35, 111.6688, 119726715.0, 117.3800, 56589953.0],
    [0.40, 112.7251, 117679839.0, 117.4634, 55386935.0],
    [0.45, 111.5323, 117253906.0, 114.7359, 54497509.0],
    [0.50, 108.0861, 118398290.0, 109.3410, 54508453.0],
    [0.55, 102.3880, 121170911.0, 101.2252, 55045242.0],
    [0.60, 94.4110, 125810846.0, 90.3533, 56113207.0],
    [0.65, 84.1505, 132729405.0, 76.7455, 57757463.0],
    [0.70, 71.5909, 142560957.0, 60.4187, 60055301.0],
    [0.75, 56.7153, 156481910.0, 41.4372, 63134970.0],
    [0.80, 39.5033, 176556405.0, 19.7876, 67214271.0],
    [0.85, 30.3975, 190867745.0, 28.4547, 66492226.0],
    [0.90, 39.2444, 181912241.0, 38.0885, 65800291.0],
    [0.95, 48.2521, 173705334.0, 47.9154, 65496346.0],
])


@dataclass(frozen=True)
class MeshSamples:
    """The FE samples of Table 11 in SI units over one mesh period (20 distinct phases)."""

    s: np.ndarray
    """Normalized mesh phase in [0, 1)."""
    e_F: np.ndarray
    """GTE, forward motion (drive flank) [m]."""
    K_F: np.ndarray
    """Mesh stiffness, forward motion [N/m]."""
    e_R: np.ndarray
    """GTE, reverse motion (coast flank) [m]."""
    K_R: np.ndarray
    """Mesh stiffness, reverse motion [N/m]."""


def table11() -> MeshSamples:
    """Table 11 of paper 003 (FE GTE and mesh stiffness, forward and reverse) in SI units."""
    t = _TABLE11
    return MeshSamples(s=t[:, 0].copy(), e_F=t[:, 1] * 1e-6, K_F=t[:, 2].copy(),
                       e_R=t[:, 3] * 1e-6, K_R=t[:, 4].copy())


@dataclass(frozen=True)
class FourierFit:
    """A truncated Fourier series ``c0 + sum a_j cos(2 pi j s) + b_j sin(2 pi j s)``, fit error."""

    c0: float
    a: np.ndarray
    b: np.ndarray
    s: np.ndarray
    """Sample phases the series was fitted to."""
    values: np.ndarray
    """Sample values the series was fitted to."""
    rms_error: float
    """Root-mean-square residual at the samples (same unit as the values)."""
    max_error: float
    """Largest absolute residual at the samples."""

    @property
    def S(self) -> int:
        """Number of harmonics."""
        return int(self.a.shape[0])

    @property
    def max_rel_error(self) -> float:
        """Largest residual relative to the mean value ``c0``."""
        return self.max_error / abs(self.c0)

    @property
    def amplitudes(self) -> np.ndarray:
        """Harmonic amplitudes ``sqrt(a_j^2 + b_j^2)``."""
        return np.hypot(self.a, self.b)

    def __call__(self, s: np.ndarray | float) -> np.ndarray:
        """Evaluate the series at normalized phase ``s`` (period 1)."""
        s = np.asarray(s, dtype=float)
        j = np.arange(1, self.S + 1)
        arg = 2.0 * np.pi * s[..., None] * j
        return self.c0 + np.cos(arg) @ self.a + np.sin(arg) @ self.b

    def derivative(self, s: np.ndarray | float) -> np.ndarray:
        """d/ds of the series at normalized phase ``s``."""
        s = np.asarray(s, dtype=float)
        j = np.arange(1, self.S + 1)
        arg = 2.0 * np.pi * s[..., None] * j
        w = 2.0 * np.pi * j
        return -np.sin(arg) @ (w * self.a) + np.cos(arg) @ (w * self.b)


def fit_fourier(s: np.ndarray, values: np.ndarray, S: int) -> FourierFit:
    """Least-squares fit of an ``S``-harmonic Fourier series of period 1 to samples ``(s, values)``.

    The design matrix has columns ``1, cos(2 pi j s), sin(2 pi j s)`` for ``j = 1..S``; the
    coefficients minimise the squared residual (``numpy.linalg.lstsq``). For ``N`` equispaced
    samples over one period and ``2 S + 1 <= N`` the result equals the truncated DFT. Choose
    ``S`` as the paper does (``S = 5`` in Table 9); more harmonics chase the FE sampling noise
    and the cusp of the coast-flank GTE near ``s = 0.8``.
    """
    s = np.asarray(s, dtype=float)
    values = np.asarray(values, dtype=float)
    if s.ndim != 1 or s.shape != values.shape:
        raise ValueError("s, values: must be 1-D arrays of equal length")
    if not isinstance(S, (int, np.integer)) or S < 0:
        raise ValueError(f"S: must be an integer >= 0 (got {S!r})")
    if 2 * S + 1 > s.shape[0]:
        raise ValueError(f"S: must be <= {(s.shape[0] - 1) // 2} for {s.shape[0]} samples "
                         f"(got {S})")
    j = np.arange(1, S + 1)
    arg = 2.0 * np.pi * s[:, None] * j
    A = np.hstack([np.ones((s.shape[0], 1)), np.cos(arg), np.sin(arg)])
    coef, *_ = np.linalg.lstsq(A, values, rcond=None)
    resid = values - A @ coef
    return FourierFit(c0=float(coef[0]), a=coef[1:S + 1].copy(), b=coef[S + 1:].copy(), s=s.copy(),
                      values=values.copy(), rms_error=float(np.sqrt(np.mean(resid**2))),
                      max_error=float(np.max(np.abs(resid))))


@dataclass(frozen=True)
class MeshFits:
    """Fourier fits of Table 11: stiffness and GTE of the forward (F) and reverse (R) flank."""

    K_F: FourierFit
    K_R: FourierFit
    e_F: FourierFit
    e_R: FourierFit


def fit_table11(S: int = 5) -> MeshFits:
    """Fit ``S``-harmonic Fourier series (Eqs. 6 and 10) to the four columns of Table 11 (SI)."""
    t = table11()
    return MeshFits(K_F=fit_fourier(t.s, t.K_F, S), K_R=fit_fourier(t.s, t.K_R, S),
                    e_F=fit_fourier(t.s, t.e_F, S), e_R=fit_fourier(t.s, t.e_R, S))


def shifted(fit: FourierFit, delta: float) -> tuple[np.ndarray, np.ndarray]:
    """Coefficients ``(a', b')`` of the shifted series ``y(psi + delta)`` in cos/sin(j psi).

    ``delta`` is a mesh-phase angle [rad]. Used to put the coast-flank tables at a phase offset
    relative to the drive-flank tables.
    """
    j = np.arange(1, fit.S + 1)
    c, s = np.cos(j * delta), np.sin(j * delta)
    return fit.a * c + fit.b * s, fit.b * c - fit.a * s

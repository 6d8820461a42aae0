"""Delay-coordinate embedding of a measured scalar series: delay, dimension, neighbours.

Takens' theorem says that the delay vectors ``(x_i, x_{i+tau}, ..., x_{i+(m-1) tau})`` of a
generic scalar observable reconstruct the attractor (up to a smooth change of coordinates) once
``m`` is large enough. Two knobs must be chosen from the data:

* the delay ``tau``: the first minimum of the average mutual information (AMI) between ``x_t``
  and ``x_{t+tau}`` (Fraser & Swinney 1986, Phys. Rev. A 33, 1134). If the AMI has no minimum
  within the searched lags, the first lag at which the autocorrelation falls below 1/e is used
  instead, and :attr:`EmbeddingResult.delay_method` says so.
* the dimension ``m``: the smallest ``m`` at which the fraction of false nearest neighbours
  (FNN) drops below a threshold (Kennel, Brown & Abarbanel 1992, Phys. Rev. A 45, 3403).

Everything here is vectorised over time (numpy / ``scipy.spatial.cKDTree``) or compiled (the
Theiler-window neighbour search, :mod:`rotor_twin.analysis.neighbors`); Python loops run only
over lags or candidate dimensions.
Nothing is chosen silently: every automatic choice is returned in the result together with the
curve it was read from.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy import fft as sfft

from rotor_twin.analysis._checks import _check_int, _check_positive
from rotor_twin.analysis._results import ResultMixin
from rotor_twin.analysis.errors import AnalysisInputError, InsufficientDataError
from rotor_twin.analysis.neighbors import theiler_nearest_neighbors

__all__ = [
    "EmbeddingResult",
    "DelayResult",
    "as_series",
    "delay_embed",
    "mean_period",
    "dominant_period",
    "autocorrelation",
    "average_mutual_information",
    "choose_delay",
    "false_nearest_neighbors",
    "choose_embedding",
    "theiler_nearest_neighbors",
]


# ------------------------------------------------------------------------------------------
# input checks
# ------------------------------------------------------------------------------------------
def as_series(x, name: str = "x", min_length: int = 16) -> np.ndarray:
    """Return ``x`` as a finite 1-D float array of at least ``min_length`` samples, or raise."""
    a = np.asarray(x, dtype=float)
    if a.ndim != 1:
        raise AnalysisInputError(f"{name} must be a 1-D time series, got shape {a.shape}")
    if a.size < min_length:
        raise InsufficientDataError(
            f"{name} has {a.size} samples; at least {min_length} are needed")
    if not np.all(np.isfinite(a)):
        raise AnalysisInputError(f"{name} contains NaN or inf")
    if np.ptp(a) == 0.0:
        raise AnalysisInputError(f"{name} is constant; nothing to analyse")
    return a


# ------------------------------------------------------------------------------------------
# embedding and time scales
# ------------------------------------------------------------------------------------------
def delay_embed(x, dimension: int, delay: int) -> np.ndarray:
    """Delay vectors ``Y[i] = (x[i], x[i+delay], ..., x[i+(dimension-1) delay])``, shape (M, m).

    ``M = N - (dimension - 1) * delay``. The result is a read-only strided view of ``x`` (no
    copy); call ``np.ascontiguousarray`` if you need to write to it.
    """
    a = np.asarray(x, dtype=float)
    if a.ndim != 1:
        raise AnalysisInputError(f"x must be 1-D, got shape {a.shape}")
    m = _check_int(dimension, "dimension", 1)
    tau = _check_int(delay, "delay", 1)
    span = (m - 1) * tau + 1
    if a.size < span + 1:
        raise InsufficientDataError(
            f"delay embedding with dimension={m}, delay={tau} needs more than {span} samples, "
            f"got {a.size}")
    return np.lib.stride_tricks.sliding_window_view(a, span)[:, ::tau]


def _spectrum(x: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    xc = x - x.mean()
    n = xc.size
    win = np.hanning(n)
    P = np.abs(sfft.rfft(xc * win)) ** 2
    f = sfft.rfftfreq(n, dt)
    return f[1:], P[1:]  # drop DC


def mean_period(x, dt: float = 1.0) -> float:
    """Mean period ``1 / f_mean`` with ``f_mean = sum f P(f) / sum P(f)`` (Hann-windowed spectrum).

    This is the Theiler-window rule of Rosenstein et al. (1993): neighbours closer in time than
    one mean period are temporally, not dynamically, correlated. Units of ``dt``.
    """
    a = as_series(x)
    dt = _check_positive(dt, "dt")
    f, P = _spectrum(a, dt)
    return float(P.sum() / (f * P).sum())


def dominant_period(x, dt: float = 1.0) -> float:
    """Period of the highest peak of the (Hann-windowed) power spectrum, in units of ``dt``."""
    a = as_series(x)
    dt = _check_positive(dt, "dt")
    f, P = _spectrum(a, dt)
    return float(1.0 / f[int(np.argmax(P))])


def autocorrelation(x, max_lag: int) -> np.ndarray:
    """Normalised autocorrelation r(0..max_lag) (biased estimator, via FFT; r(0) = 1)."""
    a = as_series(x)
    max_lag = _check_int(max_lag, "max_lag", 1, a.size - 1)
    xc = a - a.mean()
    nfft = 1 << int(math.ceil(math.log2(2 * a.size)))
    F = sfft.rfft(xc, nfft)
    r = sfft.irfft(F * np.conj(F), nfft)[: max_lag + 1]
    return r / r[0]


def _rank_bins(x: np.ndarray, n_bins: int) -> np.ndarray:
    """Equiprobable bin index of every sample (rank-based; ties broken by order)."""
    ranks = np.empty(x.size, dtype=np.int64)
    ranks[np.argsort(x, kind="stable")] = np.arange(x.size)
    return (ranks * n_bins) // x.size


def average_mutual_information(x, max_lag: int, n_bins: int | None = None) -> np.ndarray:
    """Average mutual information I(lag) between x_t and x_{t+lag}, lag = 0..max_lag, in nats.

    Histogram estimator on an equiprobable (rank) partition with ``n_bins`` cells per axis:
    ``I = sum_ab p_ab ln(p_ab / (p_a p_b))`` over the pairs (x_t, x_{t+lag}). The rank partition
    makes the estimate invariant to monotone rescaling of x and robust to outliers.
    ``n_bins`` defaults to ``sqrt(N / 5)`` clipped to [4, 64] (Cellucci, Albano & Rapp 2005,
    Phys. Rev. E 71, 066208: at least ~5 samples per cell of the joint histogram on average
    keeps the bias low). Only the position of the first minimum is used to choose the delay,
    which is insensitive to the bias.
    """
    a = as_series(x)
    max_lag = _check_int(max_lag, "max_lag", 1, a.size // 2)
    if n_bins is None:
        n_bins = int(np.clip(np.sqrt(a.size / 5.0), 4, 64))
    n_bins = _check_int(n_bins, "n_bins", 2, a.size // 4)
    b = _rank_bins(a, n_bins)
    ami = np.empty(max_lag + 1)
    for lag in range(max_lag + 1):  # loop over lags only; each lag is vectorised over time
        u = b[: a.size - lag]
        v = b[lag:]
        n = u.size
        joint = np.bincount(u * n_bins + v, minlength=n_bins * n_bins).astype(float) / n
        pu = np.bincount(u, minlength=n_bins) / n
        pv = np.bincount(v, minlength=n_bins) / n
        nz = joint > 0
        outer = np.outer(pu, pv).ravel()
        ami[lag] = float(np.sum(joint[nz] * np.log(joint[nz] / outer[nz])))
    return ami


@dataclass(frozen=True)
class DelayResult(ResultMixin):
    """Delay chosen from the data, and the curves it was read from."""

    delay: int
    method: str  # "ami_first_minimum" or "autocorrelation_1/e"
    ami: np.ndarray = field(repr=False)
    autocorrelation: np.ndarray = field(repr=False)


def choose_delay(x, max_lag: int | None = None, n_bins: int | None = None,
                 seed: int = 0) -> DelayResult:
    """Embedding delay: first minimum of the AMI, else first 1/e crossing of the autocorrelation.

    Algorithm (Fraser & Swinney 1986): compute the AMI I(lag) for lag = 0..max_lag (see
    :func:`average_mutual_information`) and return the first lag ``k >= 1`` with
    ``I(k-1) > I(k) <= I(k+1)``. Coordinates that far apart are as independent as the signal
    allows without being unrelated. A minimum only counts if it is a real dip, neither in the
    estimator's bias floor nor a wiggle of a flat curve. With I_0 the AMI of a shuffled copy of
    x (zero in truth, so I_0 is the bias floor) and E = I(1) - I_0 the excess at lag 1, the
    first local minimum k must satisfy ``I(k) - I_0 > 0.1 E`` (above the floor: wiggles of an
    AMI that has decayed into it, as for mixing maps or short series, are estimation noise) and
    ``I(1) - I(k) > 0.2 E`` (a dip: for a noise-free periodic signal the histogram AMI stays
    near ln(n_bins) at every lag and only wiggles). Fallback when there is no such minimum:
    the first lag where the autocorrelation drops below 1/e (at least 1); for a map this is
    typically 1, for a sinusoid about a fifth of its period.

    ``max_lag`` defaults to ``max(20, 2 * mean period)`` samples (capped at N/4): the first AMI
    minimum of an oscillatory signal lies near a quarter of its period, so two mean periods are
    ample. Raise ``max_lag`` for signals with a long slow component.
    """
    a = as_series(x)
    if max_lag is None:
        max_lag = int(min(a.size // 4, max(20, math.ceil(2.0 * mean_period(a)))))
    max_lag = _check_int(max_lag, "max_lag", 2, a.size // 2)
    ami = average_mutual_information(a, max_lag, n_bins)
    acf = autocorrelation(a, max_lag)
    shuffled = np.random.default_rng(seed).permutation(a)
    floor = float(average_mutual_information(shuffled, 1, n_bins)[1])
    excess = ami[1] - floor
    d = np.diff(ami)
    mins = np.nonzero((d[:-1] < 0) & (d[1:] >= 0))[0] + 1
    mins = mins[(ami[mins] - floor > 0.1 * excess) & (ami[1] - ami[mins] > 0.2 * excess)]
    k = int(mins[0]) if mins.size else None
    if k is not None:
        return DelayResult(delay=k, method="ami_first_minimum", ami=ami, autocorrelation=acf)
    below = np.nonzero(acf < 1.0 / math.e)[0]
    if below.size == 0:
        raise InsufficientDataError(
            f"neither the AMI has a minimum nor does the autocorrelation fall below 1/e within "
            f"max_lag={max_lag}; raise max_lag or give the delay explicitly")
    return DelayResult(delay=max(1, int(below[0])), method="autocorrelation_1/e", ami=ami,
                       autocorrelation=acf)


# ------------------------------------------------------------------------------------------
# false nearest neighbours and the combined choice
# ------------------------------------------------------------------------------------------
def false_nearest_neighbors(x, delay: int, max_dim: int = 10, r_tol: float = 15.0,
                            a_tol: float = 2.0, theiler: int | None = None,
                            max_points: int = 20000, seed: int = 0,
                            stop_below: float | None = None) -> np.ndarray:
    """Fraction of false nearest neighbours for embedding dimensions d = 1..max_dim.

    Kennel, Brown & Abarbanel (1992), Phys. Rev. A 45, 3403. For each dimension d:

    1. Embed x with dimension d and delay tau, keeping the M = N - d tau vectors whose
       (d+1)-th coordinate ``x[i + d tau]`` exists.
    2. For each reference vector find its nearest neighbour j outside the Theiler window
       (k-d tree, :func:`theiler_nearest_neighbors`); R_d = |Y_i - Y_j|.
    3. The neighbour is false if adding the (d+1)-th coordinate separates the pair:
       criterion 1, ``|x[i+d tau] - x[j+d tau]| / R_d > r_tol``; or criterion 2,
       ``R_{d+1} / R_A > a_tol`` with R_A the standard deviation of x (a neighbour that is only
       "near" because the attractor is sparse).

    Knobs: ``r_tol`` = 15 and ``a_tol`` = 2 are Kennel et al.'s recommended values (results are
    insensitive for r_tol in 10..50). ``theiler`` defaults to ``delay`` (temporal neighbours of
    an oversampled flow are trivially "true"). ``max_points`` reference vectors (a random
    subset with ``seed``) are queried against the tree of all vectors, which keeps the cost
    bounded for long series without thinning the neighbour density. With ``stop_below`` the
    scan stops at the first d whose fraction is below it; later entries are NaN.
    """
    a = as_series(x)
    tau = _check_int(delay, "delay", 1)
    max_dim = _check_int(max_dim, "max_dim", 1, 30)
    r_tol = _check_positive(r_tol, "r_tol")
    a_tol = _check_positive(a_tol, "a_tol")
    theiler = tau if theiler is None else _check_int(theiler, "theiler", 0)
    max_points = _check_int(max_points, "max_points", 10)
    if a.size - max_dim * tau < max(50, 2 * theiler + 10):
        raise InsufficientDataError(
            f"false nearest neighbours up to max_dim={max_dim} with delay={tau} need more than "
            f"{max_dim * tau + max(50, 2 * theiler + 10)} samples, got {a.size}")
    R_A = float(np.std(a))
    rng = np.random.default_rng(seed)
    frac = np.full(max_dim, np.nan)
    for d in range(1, max_dim + 1):
        M = a.size - d * tau
        Y = np.ascontiguousarray(delay_embed(a, d, tau)[:M])
        nxt = a[d * tau: d * tau + M]
        q = np.arange(M) if M <= max_points else np.sort(rng.choice(M, max_points,
                                                                    replace=False))
        j, R = theiler_nearest_neighbors(Y, theiler, query=q)
        good = j >= 0
        qi, jj, R = q[good], j[good], R[good]
        extra = np.abs(nxt[qi] - nxt[jj])
        with np.errstate(divide="ignore", invalid="ignore"):
            c1 = np.where(R > 0, extra / R, np.where(extra > 0, np.inf, 0.0)) > r_tol
        c2 = np.sqrt(R ** 2 + extra ** 2) / R_A > a_tol
        frac[d - 1] = float(np.mean(c1 | c2)) if qi.size else np.nan
        if stop_below is not None and frac[d - 1] < stop_below:
            break
    return frac


@dataclass(frozen=True)
class EmbeddingResult(ResultMixin):
    """Embedding parameters chosen from the data, with the curves they were read from."""

    delay: int                       # samples
    dimension: int
    ami: np.ndarray = field(repr=False)           # AMI(lag), lag = 0..len-1, nats
    fnn_fraction: np.ndarray = field(repr=False)  # FNN fraction, d = 1..max_dim (NaN: not scanned)
    delay_method: str = "ami_first_minimum"
    fnn_threshold: float = 0.01
    theiler: int = 0


def choose_embedding(x, delay: int | None = None, max_dim: int = 10,
                     fnn_threshold: float = 0.01, max_lag: int | None = None,
                     r_tol: float = 15.0, a_tol: float = 2.0, theiler: int | None = None,
                     max_points: int = 20000) -> EmbeddingResult:
    """Delay (AMI first minimum) and dimension (first d with FNN fraction < threshold).

    ``fnn_threshold`` (default 1 %) is the FNN fraction regarded as "zero": noise-free
    attractors fall far below it at the right dimension; with measurement noise the FNN curve
    levels off at a few per cent, so raise the threshold (e.g. 0.05) for noisy data rather than
    accept a silly dimension. If no d <= max_dim reaches the threshold, the d with the smallest
    fraction is returned and ``fnn_fraction`` shows why (the scan stops at the chosen d, so
    later entries are NaN). Other knobs: see :func:`choose_delay`
    and :func:`false_nearest_neighbors`.
    """
    a = as_series(x)
    if not (0.0 < float(fnn_threshold) < 1.0):
        raise AnalysisInputError(f"fnn_threshold must be in (0, 1), got {fnn_threshold!r}")
    if delay is None:
        dres = choose_delay(a, max_lag=max_lag)
        tau, method, ami = dres.delay, dres.method, dres.ami
    else:
        tau = _check_int(delay, "delay", 1)
        method, ami = "given", np.empty(0)
    th = tau if theiler is None else _check_int(theiler, "theiler", 0)
    frac = false_nearest_neighbors(a, tau, max_dim=max_dim, r_tol=r_tol, a_tol=a_tol,
                                   theiler=th, max_points=max_points, stop_below=fnn_threshold)
    below = np.nonzero(frac < fnn_threshold)[0]
    dim = int(below[0] + 1) if below.size else int(np.nanargmin(frac) + 1)
    return EmbeddingResult(delay=tau, dimension=dim, ami=ami, fnn_fraction=frac,
                           delay_method=method, fnn_threshold=float(fnn_threshold), theiler=th)

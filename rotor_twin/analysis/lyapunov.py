"""Largest Lyapunov exponent of a measured time series (Rosenstein et al. 1993 type).

No model is needed: the exponent is read off the average exponential divergence of nearest
neighbours in the reconstructed phase space. The model-based (tangent-space, Benettin)
exponent lives in ``rotor_twin.integrate``; :func:`compare_exponents` puts the two side by side.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from rotor_twin.analysis._results import ResultMixin
from rotor_twin.analysis._scaling import local_slopes, longest_steady_run, ols
from rotor_twin.analysis.embedding import (
    EmbeddingResult,
    _check_int,
    _check_positive,
    as_series,
    choose_embedding,
    delay_embed,
    mean_period,
    theiler_nearest_neighbors,
)
from rotor_twin.analysis.errors import AnalysisInputError, InsufficientDataError

__all__ = ["LyapunovResult", "largest_lyapunov", "compare_exponents"]


#: pairs whose ln-distances share one logarithm (of the product of their squared distances)
_GROUP = 8
#: squared distances in [_SAFE_LO, _SAFE_HI] can be multiplied _GROUP at a time without under-
#: or overflow (every partial product stays within 1e+-296, far from the subnormal range)
_SAFE_LO = 1e-37
_SAFE_HI = 1e37


@njit(cache=True)
def _divergence_sums(YT, VT, ii, jj, ts, blk, n_blocks, k0, k1):  # pragma: no cover
    """Sums of ln|Y[i+k] - Y[j+k] - ts V[j+k]| and pair counts per block, for k0 <= k < k1.

    ``YT``, ``VT`` are the transposed (m, M) C-contiguous points and velocities, so that the
    inner loop runs over k on contiguous memory and is vectorised. The squared distances of up
    to ``_GROUP`` consecutive pairs of one block are multiplied and one logarithm is taken of
    the product (ln a + ln b = ln ab), when all of them lie in [_SAFE_LO, _SAFE_HI]; otherwise
    (a zero distance, or an extreme one) each gets its own logarithm. The squared distances
    are bit-identical to those of one logarithm per pair and step; the sums differ from its
    by round-off (~1e-15 relative; tests/analysis/test_lyapunov_speed_paths.py).
    """
    m = YT.shape[0]
    n = k1 - k0
    S = np.zeros((n_blocks, n))
    C = np.zeros((n_blocks, n))
    A = np.empty((_GROUP, n))
    P = np.empty(n)
    lo = np.empty(n)
    hi = np.empty(n)
    npairs = ii.size
    p = 0
    while p < npairs:
        b = blk[p]
        end = p + 1
        while end < npairs and end - p < _GROUP and blk[end] == b:
            end += 1
        ng = end - p
        for g in range(ng):
            i = ii[p + g] + k0
            j = jj[p + g] + k0
            t = ts[p + g]
            row = A[g]
            yi = YT[0, i:i + n]
            yj = YT[0, j:j + n]
            vj = VT[0, j:j + n]
            for k in range(n):
                d = yi[k] - yj[k] - t * vj[k]
                row[k] = d * d
            for q in range(1, m):
                yi = YT[q, i:i + n]
                yj = YT[q, j:j + n]
                vj = VT[q, j:j + n]
                for k in range(n):
                    d = yi[k] - yj[k] - t * vj[k]
                    row[k] += d * d
        for k in range(n):
            P[k] = A[0, k]
            lo[k] = A[0, k]
            hi[k] = A[0, k]
        for g in range(1, ng):
            for k in range(n):
                a = A[g, k]
                P[k] *= a
                lo[k] = min(lo[k], a)
                hi[k] = max(hi[k], a)
        for k in range(n):
            if lo[k] >= _SAFE_LO and hi[k] <= _SAFE_HI:
                S[b, k] += 0.5 * math.log(P[k])
                C[b, k] += ng
            else:
                for g in range(ng):
                    a = A[g, k]
                    if a > 0.0:
                        S[b, k] += 0.5 * math.log(a)
                        C[b, k] += 1.0
        p = end
    return S, C


@dataclass(frozen=True)
class LyapunovResult(ResultMixin):
    """Largest Lyapunov exponent from a time series, with its divergence curve and fit."""

    value: float                  # exponent, 1/s (per iteration if dt = 1)
    uncertainty: float            # combined standard uncertainty, same unit
    fit_range: tuple[int, int]    # (first, last) step k of the fitted region, inclusive
    curve_k: np.ndarray = field(repr=False)  # steps k = 0..K
    curve_d: np.ndarray = field(repr=False)  # mean ln distance <ln d(k)>
    delay: int = 1                # samples (0 if state vectors were given)
    dimension: int = 1
    dt: float = 1.0
    theiler: int = 0              # samples
    mean_period: float = float("nan")   # s
    diverging: bool = True        # False: no exponential divergence, value is the mean slope
    phase_matched: bool = False
    n_pairs: int = 0
    uncertainty_components: dict = field(default_factory=dict)
    notes: tuple[str, ...] = ()   # warnings about the reliability of this estimate
    embedding: EmbeddingResult | None = field(default=None, repr=False)

    @property
    def fit_time(self) -> tuple[float, float]:
        """Fitted region in units of ``dt`` (seconds for a sampled flow)."""
        return (self.fit_range[0] * self.dt, self.fit_range[1] * self.dt)

    @property
    def per_mean_period(self) -> float:
        """Dimensionless exponent: e-foldings of a perturbation per mean period of the signal."""
        return self.value * self.mean_period


def largest_lyapunov(x, dt: float = 1.0, *, delay: int | None = None,
                     dimension: int | None = None, theiler: int | None = None,
                     horizon: int | None = None, phase_match: bool | None = None,
                     rel_tol: float = 0.15, saturation: float = 0.5, n_blocks: int = 5,
                     min_distance: float | None = None) -> LyapunovResult:
    """Largest Lyapunov exponent from a scalar series (or state vectors) by neighbour divergence.

    Method (Rosenstein, Collins & De Luca 1993, Physica D 65, 117; refinements noted):

    1. Reconstruct the phase space: delay vectors ``Y_i`` of dimension m and delay tau
       (:func:`~rotor_twin.analysis.embedding.choose_embedding`: first AMI minimum and false
       nearest neighbours, unless given). A 2-D ``x`` of shape (N, m) is used as state vectors
       as it is (multichannel measurement, or a map's full state).
    2. For every reference point i find its nearest neighbour j (k-d tree) that is more than
       ``theiler`` samples away in time, so that the pair samples two different pieces of
       trajectory rather than one piece twice.
    3. Phase matching (flows only; our refinement): the neighbour is shifted along its own
       trajectory by the time ``t_s = (Y_i - Y_j) . v_j / |v_j|^2`` (``v`` from central
       differences) so that the initial separation is transverse to the flow, and it is followed
       as ``Y_{j+k} + t_s v_{j+k}``. Without it the along-flow part of the separation, which
       belongs to the zero exponent and does not grow, dominates ln d(k) for a time of order
       1/lambda; for weakly chaotic, phase-coherent flows (Rossler: lambda T ~ 0.4) this bends
       the curve and biases Rosenstein's estimate 10-15 % low.
    4. The divergence curve ``y(k) = < ln d_i(k) >`` (mean over pairs, k = 0..K), where
       ``d_i(k) = |Y_{i+k} - Y_{j+k}|``. For chaotic data y(k) rises linearly with slope
       ``lambda dt`` until the separations reach the attractor size and it saturates.
    5. Fit rule (documented, automatic): local slopes of y over sliding windows of one mean
       period (h = theiler samples, at least 2) average out the oscillation of the curve. The
       search is limited to the part of the curve before the smoothed curve completes
       ``saturation`` (50 %) of its total rise, where the growth of the upper tail of the
       pair distances is not yet limited by the attractor size. The fitted region is the
       longest run of windows whose local slopes are positive and agree within ``rel_tol``
       (15 %) of their mean (see ``rotor_twin.analysis._scaling``). The exponent is the
       least-squares slope over that region divided by dt.
    6. No divergence: if the curve, smoothed over one mean period, rises by less than one
       e-folding, or by less than half of the range available to it (from its start to ln of
       the rms distance between random points of the attractor), there is no exponential
       divergence to fit. ``diverging`` is then False and ``value`` is the least-squares
       slope over the whole curve (near zero for periodic and quasi-periodic signals).
    7. Uncertainty: the root sum of squares of (a) the standard error of the fitted slope,
       (b) half the spread of the slopes fitted on the first and last two thirds of the fit
       region, (c) half the spread of the slopes given by the fit rule with ``saturation``
       scaled by 0.7 / 1 / 1.3 and ``rel_tol`` by 0.67 / 1 / 1.67 (choice of region), and
       (d) the standard error of the slopes of ``n_blocks`` curves built from disjoint blocks
       of reference points (sub-series spread). The parts are in ``uncertainty_components``;
       ``notes`` warns when the data cannot support the estimate (neighbours not close: the
       curve starts less than 4 e-foldings below the attractor size).

    Choosing the knobs:

    * ``dt``: sampling interval; the exponent is returned in 1/(unit of dt). Use dt = 1 for a
      map to get the exponent per iteration.
    * ``delay``, ``dimension``: default from the data (see step 1). If you know the attractor
      dimension D, m > 2 D is safe; too large an m only costs neighbours.
    * ``theiler``: default one mean period ``T = 1 / f_mean`` of the power spectrum, in
      samples (Rosenstein's rule); larger is safe when data are plentiful.
    * ``horizon`` K (samples): default grows from 5 mean periods (doubling, up to 40 mean
      periods or a quarter of the data) until the curve has saturated.
    * ``phase_match``: default True when the mean period spans at least 10 samples (a sampled
      flow), False otherwise (maps, coarsely sampled data).
    * ``rel_tol``: steadiness tolerance of the local slopes; 0.1-0.3 give the same exponent to
      within a few per cent on clean data; raise it for short or noisy series.
    * ``saturation``: fraction of the total rise of the curve below which the fit is sought.
      Attractors with strongly non-uniform stretching (Rossler, forced Duffing) bend early,
      long before the mean separation reaches the attractor size; 0.4-0.6 works for all
      reference systems in the tests, 0.9 overestimates the linear region of such curves.
    * ``n_blocks``: sub-series for the uncertainty (d), at least 2.
    * ``min_distance``: candidates closer than this are exact repeats of the state (e.g. a
      periodic orbit sampled at a whole number of samples per period, as with per-revolution
      sampling) and carry no divergence information; they are skipped, so the neighbour is
      the nearest state that differs, and the curve of such a signal is flat. Default 1e-10
      times the rms size of the point cloud.

    Data requirements: the series should be stationary and cover many mean periods; about
    10^4 points suffice for a low-dimensional attractor (error < 10 % on Lorenz and Henon),
    10^5 are better for weak chaos (Rossler). Noise sets a floor on d(0): the linear region
    shrinks and the exponent is underestimated when the noise is not small compared with the
    attractor.

    Raises :class:`~rotor_twin.analysis.errors.AnalysisInputError` for bad parameters and
    :class:`~rotor_twin.analysis.errors.InsufficientDataError` if the data are too short for the
    embedding, Theiler window and horizon.
    """
    dt = _check_positive(dt, "dt")
    if not (0.0 < float(rel_tol) < 1.0):
        raise AnalysisInputError(f"rel_tol must be in (0, 1), got {rel_tol!r}")
    n_blocks = _check_int(n_blocks, "n_blocks", 2, 50)

    arr = np.asarray(x, dtype=float)
    emb: EmbeddingResult | None = None
    if arr.ndim == 2:
        if arr.shape[0] < 100 or not np.all(np.isfinite(arr)):
            raise AnalysisInputError(
                f"state array x must be finite with at least 100 rows, got shape {arr.shape}")
        Y = np.ascontiguousarray(arr)
        tau, m = 0, Y.shape[1]
        Tm = mean_period(arr[:, 0])  # samples
    else:
        series = as_series(arr, "x", min_length=100)
        Tm = mean_period(series)
        if delay is None or dimension is None:
            emb = choose_embedding(series, delay=delay)
            tau = _check_int(delay, "delay", 1) if delay is not None else emb.delay
            m = (_check_int(dimension, "dimension", 1, 30) if dimension is not None
                 else emb.dimension)
        else:
            tau = _check_int(delay, "delay", 1)
            m = _check_int(dimension, "dimension", 1, 30)
        Y = np.ascontiguousarray(delay_embed(series, m, tau))
    M = Y.shape[0]
    w = int(math.ceil(Tm)) if theiler is None else _check_int(theiler, "theiler", 0)
    h = max(2, w)  # local-slope window: one mean period
    if phase_match is None:
        phase_match = Tm >= 10.0
    rms = float(np.sqrt(np.sum(np.var(Y, axis=0))))
    if min_distance is None:
        min_distance = 1e-10 * rms
    elif not (math.isfinite(float(min_distance)) and float(min_distance) >= 0.0):
        raise AnalysisInputError(f"min_distance must be >= 0, got {min_distance!r}")

    if horizon is None:
        K_max = int(min(40 * h, M // 4))
        K = int(min(5 * h, K_max))
    else:
        K = K_max = _check_int(horizon, "horizon", 4)
    need = K_max + 2 * w + 2 + 50
    if M < need or K < 4 * 2:
        raise InsufficientDataError(
            f"{M} embedded points are too few for horizon={K_max} and theiler={w} "
            f"(need at least {need}); give more data or a smaller horizon / theiler")

    # neighbours: reference and neighbour indices in [1, M - K_max - 1) so that the whole
    # horizon and the central-difference velocity exist for both
    lo, hi = 1, M - K_max - 1
    jn, _ = theiler_nearest_neighbors(Y[lo:hi], w, min_distance=float(min_distance))
    ii = np.arange(lo, hi)
    good = jn >= 0
    if np.count_nonzero(good) < max(50, 0.1 * ii.size):
        raise InsufficientDataError(
            f"only {np.count_nonzero(good)} of {ii.size} points have a neighbour outside the "
            f"Theiler window ({w} samples) that is not an exact repeat of the state; give more "
            f"data or a smaller theiler")
    ii = ii[good]
    jj = jn[good] + lo
    V = np.zeros_like(Y)
    if phase_match:
        V[1:-1] = 0.5 * (Y[2:] - Y[:-2])
        vj = V[jj]
        vv = np.sum(vj * vj, axis=1)
        ts = np.where(vv > 0, np.sum((Y[ii] - Y[jj]) * vj, axis=1) / np.where(vv > 0, vv, 1.0),
                      0.0)
        ts = np.clip(ts, -1.0, 1.0)  # a shift beyond one sample means the match failed
    else:
        ts = np.zeros(ii.size)
    blk = np.minimum((np.arange(ii.size) * n_blocks) // ii.size, n_blocks - 1).astype(np.int64)

    # divergence curve, extended until saturated (auto horizon; each extension computes only
    # the new steps)
    YT = np.ascontiguousarray(Y.T)
    VT = np.ascontiguousarray(V.T)
    S, C = _divergence_sums(YT, VT, ii, jj, ts, blk, n_blocks, 0, K + 1)
    y_top = math.log(rms * math.sqrt(2.0)) if rms > 0 else 0.0
    while horizon is None and K < K_max:
        curve = S.sum(0) / np.maximum(C.sum(0), 1.0)
        if not _still_rising(curve, h, y_top):
            break
        K_new = min(2 * K, K_max)
        S2, C2 = _divergence_sums(YT, VT, ii, jj, ts, blk, n_blocks, K + 1, K_new + 1)
        S = np.concatenate([S, S2], axis=1)
        C = np.concatenate([C, C2], axis=1)
        K = K_new
    if np.any(C.sum(0) == 0):
        raise InsufficientDataError("all neighbour distances are zero at some step k")
    curve = S.sum(0) / C.sum(0)
    blocks = S / np.maximum(C, 1.0)
    k = np.arange(K + 1, dtype=float)

    # fit
    # the decision uses the curve smoothed over one mean period, so that the oscillation of
    # ln d(k) of a (quasi-)periodic signal is not mistaken for a rise
    hs = min(h, max(1, K // 4))
    ys = np.convolve(curve, np.ones(hs + 1) / (hs + 1), mode="valid")
    rise = float(ys.max() - ys[0])
    available = y_top - float(ys[0])
    diverging = rise >= 1.0 and rise >= 0.5 * available
    notes: list[str] = []
    rule_slopes: list[float] = []
    if diverging:
        a, b = _fit_region(k, curve, ys, h, rel_tol, w, saturation)
        for sat_v in (0.7 * saturation, saturation, min(0.95, 1.3 * saturation)):
            for rel_v in (0.67 * rel_tol, rel_tol, min(0.9, 1.67 * rel_tol)):
                av, bv = _fit_region(k, curve, ys, h, rel_v, w, sat_v)
                rule_slopes.append(ols(k, curve, av, bv).slope / dt)
        if available < 4.0:
            notes.append(
                f"the curve starts only {available:.1f} e-foldings below the attractor size "
                f"(< 4): nearest neighbours are not close, the divergence has no clean linear "
                f"region and the exponent is typically overestimated; use more data")
        if (b - a) < h:
            notes.append("the fitted region is shorter than one mean period")
    else:
        a, b = 0, K + 1
    fit = ols(k, curve, a, b)
    lam = fit.slope / dt

    n = b - a
    third = max(2, n // 3)
    sub = [ols(k, curve, a, b - third).slope, ols(k, curve, a + third, b).slope] \
        if n - third >= 3 else [fit.slope]
    seg_spread = (max(sub + [fit.slope]) - min(sub + [fit.slope])) / 2.0 / dt
    rule_spread = (max(rule_slopes) - min(rule_slopes)) / 2.0 if rule_slopes else 0.0
    bslopes = np.array([ols(k, blocks[q], a, b).slope for q in range(n_blocks)]) / dt
    block_se = float(np.std(bslopes, ddof=1) / math.sqrt(n_blocks))
    se = fit.stderr / dt if math.isfinite(fit.stderr) else 0.0
    unc = math.sqrt(se ** 2 + seg_spread ** 2 + rule_spread ** 2 + block_se ** 2)
    return LyapunovResult(
        value=float(lam), uncertainty=float(unc), fit_range=(int(a), int(b - 1)),
        curve_k=k.astype(np.int64), curve_d=curve, delay=int(tau), dimension=int(m),
        dt=float(dt), theiler=int(w), mean_period=float(Tm * dt), diverging=bool(diverging),
        phase_matched=bool(phase_match), n_pairs=int(ii.size),
        uncertainty_components={"fit_stderr": float(se), "fit_range_spread": float(seg_spread),
                                "fit_rule_spread": float(rule_spread),
                                "sub_series_stderr": block_se,
                                "sub_series_slopes": bslopes.tolist()},
        notes=tuple(notes), embedding=emb)


def _still_rising(curve: np.ndarray, h: int, y_top: float) -> bool:
    """Auto-horizon test: extend while the curve still climbs and is far from saturation."""
    if curve.size < 3 * h or curve.max() > y_top - 1.0:
        return False
    s = local_slopes(np.arange(curve.size, dtype=float), curve, h)
    return bool(s[-1] > 0.2 * np.max(s) and (curve[-1] - curve[0]) > 1.0)


def _fit_region(k: np.ndarray, y: np.ndarray, ys: np.ndarray, h: int, rel_tol: float,
                w: int, saturation: float) -> tuple[int, int]:
    """Fit region [a, b) of a diverging curve by the longest-steady-slope rule (see docstring).

    ``ys`` is ``y`` smoothed over ``h + 1`` points (it starts at the centre of the first window).
    """
    off = (y.size - ys.size) // 2
    i_sat = int(np.argmax(ys >= ys[0] + saturation * (ys.max() - ys[0])))
    k_sat = max(i_sat + off, 4)
    h = int(min(h, max(2, k_sat // 3)))
    s = local_slopes(k[: k_sat + 1], y[: k_sat + 1], h)
    run = longest_steady_run(s, rel_tol, abs_tol=0.05 / max(w, 1), min_len=1, valid=s > 0)
    if run is None:
        return 0, k_sat + 1
    a, b = run
    return a, b + h


def compare_exponents(series_result: LyapunovResult, model_value: float,
                      model_uncertainty: float = 0.0, coverage: float = 2.0) -> dict:
    """Agreement of a series-based exponent with a model (e.g. Benettin) exponent.

    Returns a dict with ``series``, ``model``, ``difference`` (series - model),
    ``relative_difference`` (difference / |model|, NaN if model == 0), ``combined_uncertainty``
    (root sum of squares of both standard uncertainties), ``z`` (difference / combined
    uncertainty) and ``agree``: True if |difference| <= ``coverage`` x combined uncertainty
    (coverage factor 2 ~ 95 % for Gaussian errors, as in the GUM). Both exponents must be in the
    same unit (1/s, or per iteration).
    """
    if not isinstance(series_result, LyapunovResult):
        raise AnalysisInputError(
            f"series_result must be a LyapunovResult, got {type(series_result).__name__}")
    mv = float(model_value)
    mu = float(model_uncertainty)
    if not math.isfinite(mv):
        raise AnalysisInputError(f"model_value must be finite, got {model_value!r}")
    if not (math.isfinite(mu) and mu >= 0.0):
        raise AnalysisInputError(f"model_uncertainty must be >= 0, got {model_uncertainty!r}")
    cov = _check_positive(coverage, "coverage")
    sv = series_result.value
    diff = sv - mv
    u = math.hypot(series_result.uncertainty, mu)
    return {
        "series": sv,
        "model": mv,
        "difference": diff,
        "relative_difference": diff / abs(mv) if mv != 0.0 else float("nan"),
        "combined_uncertainty": u,
        "z": diff / u if u > 0 else (0.0 if diff == 0 else math.copysign(math.inf, diff)),
        "agree": bool(abs(diff) <= cov * u),
        "coverage": cov,
    }

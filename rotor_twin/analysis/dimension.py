"""Correlation dimension D2 of an attractor from data (Grassberger & Procaccia 1983)."""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.spatial import cKDTree

from rotor_twin.analysis._results import ResultMixin
from rotor_twin.analysis._scaling import local_slopes, longest_steady_run, ols
from rotor_twin.analysis.embedding import (
    EmbeddingResult,
    _check_int,
    as_series,
    choose_embedding,
    delay_embed,
    mean_period,
)
from rotor_twin.analysis.errors import AnalysisInputError, InsufficientDataError

__all__ = ["CorrelationDimensionResult", "correlation_dimension", "correlation_sum"]


@dataclass(frozen=True)
class CorrelationDimensionResult(ResultMixin):
    """Correlation dimension with the correlation sum it was fitted on."""

    value: float                         # D2, slope of ln C against ln r in the scaling region
    uncertainty: float                   # combined standard uncertainty
    r: np.ndarray = field(repr=False)    # radii (units of the data)
    C: np.ndarray = field(repr=False)    # correlation sum C(r)
    fit_range: tuple[float, float] = (float("nan"), float("nan"))  # (r_min, r_max) of the fit
    local_slope: np.ndarray = field(default_factory=lambda: np.empty(0), repr=False)
    local_slope_r: np.ndarray = field(default_factory=lambda: np.empty(0), repr=False)
    delay: int = 0                       # samples (0: state vectors were given)
    dimension: int = 0                   # embedding dimension (number of columns)
    theiler: int = 0                     # samples
    n_points: int = 0                    # points used for pair counting
    n_pairs: int = 0                     # admissible pairs
    uncertainty_components: dict = field(default_factory=dict)
    embedding: EmbeddingResult | None = field(default=None, repr=False)


def correlation_sum(points: np.ndarray, r: np.ndarray, theiler: int = 0,
                    times: np.ndarray | None = None) -> tuple[np.ndarray, int]:
    """Correlation sum C(r): fraction of admissible pairs closer than r (Euclidean, <= r).

    ``points`` (n, m) with time indices ``times`` (default 0..n-1); pairs with
    ``|t_a - t_b| <= theiler`` are not admissible. Pair counts come from
    ``cKDTree.count_neighbors`` (dual-tree, all radii in one traversal); the Theiler pairs are
    found from the sorted time indices and subtracted. Returns ``(C, n_admissible_pairs)``.
    """
    P = np.asarray(points, dtype=float)
    n = P.shape[0]
    r = np.asarray(r, dtype=float)
    t = np.arange(n) if times is None else np.asarray(times, dtype=np.int64)
    tree = cKDTree(P)
    ordered = tree.count_neighbors(tree, r).astype(np.float64)  # includes i == j and both orders
    pairs = (ordered - n) / 2.0
    # Theiler pairs: |t_a - t_b| <= theiler
    order = np.argsort(t, kind="stable")
    ts = t[order]
    Ps = P[order]
    excl = np.zeros(r.size)
    n_excl = 0
    s = 1
    while theiler > 0 and s < n:
        close = (ts[s:] - ts[:-s]) <= theiler
        if not close.any():
            break
        idx = np.nonzero(close)[0]
        d = np.sqrt(np.sum((Ps[idx + s] - Ps[idx]) ** 2, axis=1))
        excl += np.searchsorted(np.sort(d), r, side="right")
        n_excl += idx.size
        s += 1
    n_adm = n * (n - 1) // 2 - n_excl
    if n_adm <= 0:
        raise InsufficientDataError("no admissible pairs outside the Theiler window")
    return (pairs - excl) / n_adm, int(n_adm)


def correlation_dimension(x, *, delay: int | None = None, dimension: int | None = None,
                          theiler: int | None = None, max_points: int = 10000,
                          radii: np.ndarray | None = None, n_radii: int = 40,
                          min_pairs: int = 200, c_max: float = 0.2, rel_tol: float = 0.1,
                          window: int = 4, n_subsets: int = 4,
                          seed: int = 0) -> CorrelationDimensionResult:
    """Correlation dimension D2 by the Grassberger-Procaccia algorithm with a fitted scaling region.

    Idea (Grassberger & Procaccia 1983, Physica D 9, 189): on an attractor of dimension D2 the
    fraction of point pairs closer than r scales as ``C(r) ~ r^D2`` for small r; D2 is the
    slope of ln C against ln r in the scaling region, between the scale where pair statistics
    run out (or noise and data resolution dominate) and the attractor size (saturation).

    Algorithm:

    1. Points: a 1-D ``x`` is delay-embedded (delay and dimension from
       :func:`~rotor_twin.analysis.embedding.choose_embedding` unless given; for D2 the
       dimension should exceed 2 D2, so FNN's answer is a minimum); a 2-D ``x`` (N, m) is used
       as state vectors.
    2. A random subset of ``max_points`` points (fixed ``seed``) is used for pair counting
       (all pairs within the subset, counted with ``cKDTree.count_neighbors`` for every radius in
       one dual-tree pass). Pairs closer in time than ``theiler`` samples are excluded
       (Theiler 1986, Phys. Rev. A 34, 2427): points on the same piece of a densely sampled
       trajectory would otherwise make the curve look one-dimensional at small r.
    3. Radii: ``n_radii`` log-spaced from a tenth of the median nearest-neighbour distance of
       the subset to the diameter of the point cloud (or ``radii`` as given).
    4. Scaling region (documented rule, see ``rotor_twin.analysis._scaling``): local slopes
       of ln C against ln r over sliding windows of ``window + 1`` radii; eligible radii have at
       least ``min_pairs`` pairs (relative counting error below ~7 %) and ``C <= c_max``
       (away from saturation); the fit region is the longest run of windows whose local slopes
       agree within ``rel_tol`` (10 %) of their mean. D2 is the least-squares slope of ln C
       against ln r over the radii covered by that run.
    5. Uncertainty: root sum of squares of (a) the slope's standard error, (b) half the spread
       of the slopes on the lower and upper two thirds of the region, (c) the standard error of
       the slopes obtained from ``n_subsets`` disjoint random subsets of the points over the
       same radii.

    Choosing the knobs: ``max_points`` = 10^4 gives ~5 10^7 pairs, ample for D2 <= 3 (the
    minimum data requirement grows roughly like 10^(D2/2) per decade of scaling,
    Eckmann & Ruelle 1992); ``theiler`` defaults to one mean period of the (first) signal;
    raise ``rel_tol`` for noisy or short data, lower ``c_max`` if the curve saturates early
    (thin attractors). Check the result by inspecting ``local_slope`` against
    ``local_slope_r``: a credible D2 has a plateau spanning at least a factor of ~3 in r, and a
    plateau that keeps rising with the embedding dimension indicates noise, not an attractor.
    """
    arr = np.asarray(x, dtype=float)
    emb = None
    if arr.ndim == 2:
        if arr.shape[0] < 100 or not np.all(np.isfinite(arr)):
            raise AnalysisInputError(
                f"state array x must be finite with at least 100 rows, got shape {arr.shape}")
        Y = arr
        tau, m = 0, arr.shape[1]
        Tm = mean_period(arr[:, 0])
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
        Y = delay_embed(series, m, tau)
    M = Y.shape[0]
    w = int(math.ceil(Tm)) if theiler is None else _check_int(theiler, "theiler", 0)
    max_points = _check_int(max_points, "max_points", 100)
    n_radii = _check_int(n_radii, "n_radii", 8, 1000)
    window = _check_int(window, "window", 2, n_radii // 2)
    min_pairs = _check_int(min_pairs, "min_pairs", 1)
    n_subsets = _check_int(n_subsets, "n_subsets", 2, 20)
    if not (0.0 < float(c_max) <= 1.0):
        raise AnalysisInputError(f"c_max must be in (0, 1], got {c_max!r}")
    if not (0.0 < float(rel_tol) < 1.0):
        raise AnalysisInputError(f"rel_tol must be in (0, 1), got {rel_tol!r}")

    rng = np.random.default_rng(seed)
    n = min(M, max_points)
    t = np.sort(rng.choice(M, n, replace=False)) if n < M else np.arange(M)
    P = np.ascontiguousarray(Y[t])

    if radii is None:
        d_nn, _ = cKDTree(P).query(P, k=2)
        r_nn = float(np.median(d_nn[:, 1]))
        lo_p, hi_p = P.min(axis=0), P.max(axis=0)
        r_hi = float(np.sqrt(np.sum((hi_p - lo_p) ** 2)))
        r_lo = max(0.1 * r_nn, 1e-12 * r_hi)
        if not (r_hi > r_lo > 0.0):
            raise AnalysisInputError("the point cloud is degenerate (all points coincide)")
        r = np.geomspace(r_lo, r_hi, n_radii)
    else:
        r = np.asarray(radii, dtype=float)
        if r.ndim != 1 or r.size < 8 or np.any(r <= 0) or np.any(np.diff(r) <= 0):
            raise AnalysisInputError(
                "radii must be an increasing 1-D array of >= 8 positive values")

    C, n_adm = correlation_sum(P, r, theiler=w, times=t)
    pair_counts = C * n_adm
    ok = (pair_counts >= min_pairs) & (C <= c_max) & (C > 0)
    if np.count_nonzero(ok) < window + 2:
        raise InsufficientDataError(
            f"only {np.count_nonzero(ok)} radii have >= {min_pairs} pairs and C <= {c_max}; "
            f"use more points or more radii")
    lr = np.log(r)
    with np.errstate(divide="ignore"):
        lC = np.where(C > 0, np.log(np.where(C > 0, C, 1.0)), -np.inf)
    idx = np.nonzero(ok)[0]
    i0, i1 = int(idx[0]), int(idx[-1]) + 1  # contiguous eligible band
    if not np.all(ok[i0:i1]):
        # keep the longest contiguous eligible band
        edges = np.flatnonzero(np.diff(np.concatenate(([0], ok.astype(int), [0]))))
        starts, stops = edges[0::2], edges[1::2]
        q = int(np.argmax(stops - starts))
        i0, i1 = int(starts[q]), int(stops[q])
    s = local_slopes(lr[i0:i1], lC[i0:i1], window)
    run = longest_steady_run(s, rel_tol, abs_tol=0.0, min_len=1, valid=s > 0)
    if run is None:
        raise InsufficientDataError("no positive local slope in the eligible radius band")
    a = i0 + run[0]
    b = i0 + run[1] + window  # exclusive
    fit = ols(lr, lC, a, b)
    nfit = b - a
    third = max(1, nfit // 3)
    subs = [fit.slope]
    if nfit - third >= 3:
        subs += [ols(lr, lC, a, b - third).slope, ols(lr, lC, a + third, b).slope]
    seg_spread = (max(subs) - min(subs)) / 2.0
    # disjoint random subsets
    perm = rng.permutation(n)
    sl = []
    for part in np.array_split(perm, n_subsets):
        part = np.sort(part)
        Cp, _ = correlation_sum(P[part], r[a:b], theiler=w, times=t[part])
        if np.all(Cp > 0):
            sl.append(ols(lr[a:b], np.log(Cp)).slope)
    sub_se = float(np.std(sl, ddof=1) / math.sqrt(len(sl))) if len(sl) >= 2 else float("nan")
    se = fit.stderr if math.isfinite(fit.stderr) else 0.0
    unc = math.sqrt(se ** 2 + seg_spread ** 2 + (sub_se if math.isfinite(sub_se) else 0.0) ** 2)
    centres = np.exp(0.5 * (lr[i0: i1 - window] + lr[i0 + window: i1]))
    return CorrelationDimensionResult(
        value=float(fit.slope), uncertainty=float(unc), r=r, C=C,
        fit_range=(float(r[a]), float(r[b - 1])), local_slope=s, local_slope_r=centres,
        delay=int(tau), dimension=int(m), theiler=int(w), n_points=int(n), n_pairs=int(n_adm),
        uncertainty_components={"fit_stderr": float(se), "fit_range_spread": float(seg_spread),
                                "subset_stderr": sub_se, "subset_slopes": [float(v) for v in sl]},
        embedding=emb)

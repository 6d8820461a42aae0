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
Theiler-window neighbour search); Python loops run only over lags or candidate dimensions.
Nothing is chosen silently: every automatic choice is returned in the result together with the
curve it was read from.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numba import njit
from scipy import fft as sfft
from scipy.spatial import cKDTree

from rotor_twin.analysis._results import ResultMixin
from rotor_twin.analysis.errors import AnalysisInputError, InsufficientDataError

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


def _check_int(value, name: str, lo: int, hi: int | None = None) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise AnalysisInputError(f"{name} must be an integer, got {value!r}")
    v = int(value)
    if v < lo or (hi is not None and v > hi):
        rng = f">= {lo}" if hi is None else f"in [{lo}, {hi}]"
        raise AnalysisInputError(f"{name} must be {rng}, got {v}")
    return v


def _check_positive(value, name: str) -> float:
    v = float(value)
    if not (math.isfinite(v) and v > 0.0):
        raise AnalysisInputError(f"{name} must be a finite number > 0, got {value!r}")
    return v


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
# neighbours
# ------------------------------------------------------------------------------------------
#: points per leaf of the compiled k-d tree (measured optimum 12-24 for 1-6 dimensions)
_KD_LEAFSIZE = 16
#: the compiled search handles up to this dimension: there its squared distance (a sum over
#: the coordinates in order) is bit-identical to scipy's (4-way unrolled) one
_KD_MAX_DIM = 7


def theiler_nearest_neighbors(points: np.ndarray, theiler: int,
                              query: np.ndarray | None = None,
                              tree: cKDTree | None = None,
                              min_distance: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Nearest neighbour ``j`` of each point ``i`` with ``|i - j| > theiler`` (Euclidean).

    ``points`` has shape (M, m); point indices are time indices. ``query`` (default: all) is an
    integer array of the points whose neighbour is wanted. Candidates at a distance
    ``<= min_distance`` (exact repeats of the state, when ``min_distance`` > 0) are skipped as
    well. Returns ``(j, distance)``; ``j = -1`` and ``distance = inf`` where no admissible
    neighbour exists. ``tree`` (a ``cKDTree`` of ``points``) is used for the points the compiled
    search leaves over.

    Implementation, three tiers with one result (that of the k-nearest search of tier 3 alone):

    1. A compiled k-d tree search (m <= 7) for the nearest admissible point, with the Theiler
       window and ``min_distance`` tested inside the search and, for consecutive query
       points, the successor ``j + 1`` of the previous neighbour as the first bound (along a
       sampled trajectory it is usually close). It settles a point when the nearest admissible
       distance is attained by one point only and, for ``min_distance`` = 0, no exact repeat
       outside the window was met (tier 3 caps its k at 2 theiler + 2 then; with repeats it
       may stop short); the distances are computed in scipy's order, bit for bit. It stops
       after ~50 distance evaluations per point on average (high dimensions, noise).
    2. The rest: one ``cKDTree`` query with k = 3, settling a point whose first admissible
       candidate is not the last one returned and is strictly closer than the next (then it
       is the unique nearest admissible point, which every exact k-nearest search returns).
    3. The rest (ties, repeats): :func:`_theiler_nearest_neighbors_reference`, the previous
       implementation, k-nearest queries with k = 8, 32, 128, ....
    """
    pts = np.asarray(points, dtype=float)
    if pts.ndim != 2:
        raise AnalysisInputError(f"points must have shape (M, m), got {pts.shape}")
    theiler = _check_int(theiler, "theiler", 0)
    M, m = pts.shape
    q = np.arange(M) if query is None else np.asarray(query, dtype=np.int64)
    nn = np.full(q.size, -1, dtype=np.int64)
    dist = np.full(q.size, np.inf)
    rest = np.arange(q.size)
    md = float(min_distance)
    if (q.size and M >= 2 and 1 <= m <= _KD_MAX_DIM and math.isfinite(md)
            and int(q.min()) >= 0 and int(q.max()) < M and np.all(np.isfinite(pts))):
        P = np.ascontiguousarray(pts)
        kd = _kd_build(P, _KD_LEAFSIZE)
        nn, dist, settled = _kd_theiler_nearest(P, *kd, q, theiler, md, 50 * q.size + 10_000)
        rest = np.flatnonzero(~settled)
    if rest.size:
        nn[rest], dist[rest] = _theiler_tree_nearest(pts, theiler, q[rest], tree, md)
    return nn, dist


@njit(cache=True)
def _kd_build(P, leafsize):  # pragma: no cover
    """k-d tree of the rows of P: split at the middle of the widest side of each node's box.

    Returns ``perm`` (leaf order of the points), ``Pp = P[perm]``, per node the range
    ``start:end`` into ``perm``, the split dimension (-1: leaf) and value, the children, and the
    depth of the tree. Left points are < the split value, right points >= it (if the middle
    rounds onto the smallest key, the cut goes below the largest key instead).
    """
    M, m = P.shape
    perm = np.arange(M)
    cap = 2 * M + 1
    start = np.empty(cap, np.int64)
    end = np.empty(cap, np.int64)
    dim = np.full(cap, -1, np.int64)
    split = np.zeros(cap)
    left = np.full(cap, -1, np.int64)
    right = np.full(cap, -1, np.int64)
    depth = np.zeros(cap, np.int64)
    stack = np.empty(cap, np.int64)
    n_nodes = 1
    start[0] = 0
    end[0] = M
    stack[0] = 0
    sp = 1
    max_depth = 0
    while sp > 0:
        sp -= 1
        nd = stack[sp]
        s0 = start[nd]
        e0 = end[nd]
        if e0 - s0 <= leafsize:
            continue
        best_d = 0
        best_w = -1.0
        lo_d = 0.0
        hi_d = 0.0
        for c in range(m):
            lo = np.inf
            hi = -np.inf
            for t in range(s0, e0):
                v = P[perm[t], c]
                if v < lo:
                    lo = v
                if v > hi:
                    hi = v
            if hi - lo > best_w:
                best_w = hi - lo
                best_d = c
                lo_d = lo
                hi_d = hi
        if not (best_w > 0.0):
            continue  # all points equal: one leaf
        sv = lo_d + 0.5 * (hi_d - lo_d)
        mid = _kd_partition(P, perm, s0, e0, best_d, sv)
        if mid == s0 or mid == e0:  # the middle rounded onto an end: cut below the largest key
            sv = hi_d
            mid = _kd_partition(P, perm, s0, e0, best_d, sv)
        dim[nd] = best_d
        split[nd] = sv
        lc = n_nodes
        rc = n_nodes + 1
        n_nodes += 2
        start[lc] = s0
        end[lc] = mid
        start[rc] = mid
        end[rc] = e0
        left[nd] = lc
        right[nd] = rc
        depth[lc] = depth[nd] + 1
        depth[rc] = depth[nd] + 1
        max_depth = max(max_depth, depth[nd] + 1)
        stack[sp] = lc
        stack[sp + 1] = rc
        sp += 2
    Pp = np.empty((M, m))
    for t in range(M):
        for c in range(m):
            Pp[t, c] = P[perm[t], c]
    return perm, Pp, start, end, dim, split, left, right, max_depth


@njit(cache=True)
def _kd_partition(P, perm, s0, e0, c, sv):  # pragma: no cover
    """Reorder ``perm[s0:e0]`` so that points with ``P[:, c] < sv`` come first; their count."""
    a = s0
    b = e0 - 1
    while a <= b:
        if P[perm[a], c] < sv:
            a += 1
        else:
            tmp = perm[a]
            perm[a] = perm[b]
            perm[b] = tmp
            b -= 1
    return a


@njit(cache=True)
def _kd_theiler_nearest(P, perm, Pp, start, end, dim, split, left, right, max_depth, q,
                        theiler, min_distance, budget):  # pragma: no cover
    """Nearest admissible neighbour of the points ``q`` (see tier 1 of the caller).

    Returns ``(j, distance, settled)``; unsettled points (a tie at the nearest distance, an
    exact repeat met with ``min_distance`` = 0, no admissible point, or the ``budget`` of
    distance evaluations spent) are left to the caller. Subtrees are pruned only when the
    squared gap to their splitting plane exceeds the best squared distance strictly, so every
    point at the best distance is seen; partial sums of squares only grow, so a distance is
    abandoned as soon as it exceeds the best.
    """
    M, m = P.shape
    n = q.size
    nn = np.full(n, -1, np.int64)
    best = np.full(n, np.inf)
    settled = np.zeros(n, np.bool_)
    st_node = np.empty(max_depth + 2, np.int64)
    st_gap = np.empty(max_depth + 2)
    x = np.empty(m)
    visited = 0
    prev = -1
    for r in range(n):
        if visited > budget:
            break
        i = q[r]
        for c in range(m):
            x[c] = P[i, c]
        bs = np.inf
        bj = -1
        tie = False
        repeat = False
        if prev >= 0 and r > 0 and q[r - 1] == i - 1 and prev + 1 < M \
                and abs(prev + 1 - i) > theiler:
            j = prev + 1
            s = 0.0
            for c in range(m):
                d = x[c] - P[j, c]
                s += d * d
            if min_distance > 0.0:
                if math.sqrt(s) > min_distance:
                    bs = s
                    bj = j
            elif s > 0.0 or min_distance < 0.0:
                bs = s
                bj = j
        sp = 1
        st_node[0] = 0
        st_gap[0] = 0.0
        while sp > 0:
            sp -= 1
            nd = st_node[sp]
            g = st_gap[sp]
            if g > bs:
                continue
            dd = dim[nd]
            if dd < 0:  # leaf
                for t in range(start[nd], end[nd]):
                    j = perm[t]
                    if abs(j - i) <= theiler:
                        continue
                    visited += 1
                    s = 0.0
                    for c in range(m):
                        d = x[c] - Pp[t, c]
                        s += d * d
                        if s > bs:
                            break
                    if s > bs:
                        continue
                    if min_distance > 0.0:
                        if not (math.sqrt(s) > min_distance):
                            continue
                    elif s == 0.0 and min_distance == 0.0:
                        repeat = True
                        continue
                    if s < bs:
                        bs = s
                        bj = j
                        tie = False
                    elif j != bj:
                        tie = True
                continue
            sv = split[nd]
            if x[dd] < sv:
                near = left[nd]
                far = right[nd]
                gg = sv - x[dd]
            else:
                near = right[nd]
                far = left[nd]
                gg = x[dd] - sv
            gg = max(gg * gg, g)
            st_node[sp] = far
            st_gap[sp] = gg
            st_node[sp + 1] = near
            st_gap[sp + 1] = g
            sp += 2
        prev = bj
        if bj >= 0 and not tie and not repeat:
            nn[r] = bj
            best[r] = math.sqrt(bs)
            settled[r] = True
    return nn, best, settled


def _theiler_tree_nearest(pts: np.ndarray, theiler: int, q: np.ndarray, tree: cKDTree | None,
                          min_distance: float) -> tuple[np.ndarray, np.ndarray]:
    """Tiers 2 and 3 of :func:`theiler_nearest_neighbors` (k = 3 query, then the reference)."""
    M = pts.shape[0]
    if tree is None:
        tree = cKDTree(pts)
    nn = np.full(q.size, -1, dtype=np.int64)
    dist = np.full(q.size, np.inf)
    k = min(3, M)
    if q.size == 0 or k < 2:
        return _theiler_nearest_neighbors_reference(pts, theiler, q, tree, min_distance)
    d, j = tree.query(pts[q], k=k)
    ok = (np.abs(j - q[:, None]) > theiler) & (d > min_distance) & (j < M)
    first = ok.argmax(axis=1)
    rows = np.arange(q.size)
    d_first = d[rows, first]
    settled = ok[rows, first] & (first < k - 1) & (d_first < d[rows, np.minimum(first + 1, k - 1)])
    nn[settled] = j[rows, first][settled]
    dist[settled] = d_first[settled]
    rest = np.flatnonzero(~settled)
    if rest.size:
        nn[rest], dist[rest] = _theiler_nearest_neighbors_reference(pts, theiler, q[rest], tree,
                                                                     min_distance)
    return nn, dist


def _theiler_nearest_neighbors_reference(pts: np.ndarray, theiler: int, q: np.ndarray | None,
                                         tree: cKDTree | None,
                                         min_distance: float) -> tuple[np.ndarray, np.ndarray]:
    """Theiler-window nearest neighbours by k-nearest queries with k = 8, 32, 128, ...

    Repeated only for the points whose k candidates were all inadmissible (without
    ``min_distance``, k = 2 theiler + 2 always suffices), in chunks that bound the memory.
    This was :func:`theiler_nearest_neighbors` itself; it now serves the points the faster
    tiers do not settle, and the tests as the reference.
    """
    M = pts.shape[0]
    if tree is None:
        tree = cKDTree(pts)
    q = np.arange(M) if q is None else np.asarray(q, dtype=np.int64)
    nn = np.full(q.size, -1, dtype=np.int64)
    dist = np.full(q.size, np.inf)
    todo = np.arange(q.size)
    kcap = M if min_distance > 0.0 else min(M, 2 * theiler + 2)
    k = min(8, M)
    while todo.size:
        chunk = max(1, 4_000_000 // k)
        left = []
        for c0 in range(0, todo.size, chunk):
            tc = todo[c0: c0 + chunk]
            d, j = tree.query(pts[q[tc]], k=k)
            if k == 1:
                d = d[:, None]
                j = j[:, None]
            ok = (np.abs(j - q[tc, None]) > theiler) & (d > min_distance) & (j < M)
            has = ok.any(axis=1)
            first = ok.argmax(axis=1)
            sel = tc[has]
            nn[sel] = j[has, first[has]]
            dist[sel] = d[has, first[has]]
            left.append(tc[~has])
        todo = np.concatenate(left)
        if k >= kcap:
            break
        k = min(4 * k, kcap)
    return nn, dist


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

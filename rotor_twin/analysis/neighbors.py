"""Nearest neighbours outside a Theiler window, for λ (Rosenstein), false neighbours, dimensions.

:func:`theiler_nearest_neighbors` finds, for points of a delay embedding (time-ordered rows),
the nearest point more than ``theiler`` samples away in time. ``scipy.spatial.cKDTree`` cannot
exclude the window inside its search, so a k-nearest query must ask for up to 2 theiler + 2
candidates; the compiled k-d tree here tests the window (and ``min_distance``) inside the
search instead, and hands the points it cannot settle uniquely to ``cKDTree``. The result is
that of the k-nearest search alone, bit for bit (tests/analysis/test_lyapunov_speed_paths.py).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit
from scipy.spatial import cKDTree

from rotor_twin.analysis._checks import _all_finite_2d, _check_int
from rotor_twin.analysis.errors import AnalysisInputError

__all__ = ["theiler_nearest_neighbors"]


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
    3. The rest (ties, repeats): :func:`_theiler_nearest_growing_k`, k-nearest queries with
       k = 8, 32, 128, ... until an admissible candidate is among them.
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
            and int(q.min()) >= 0 and int(q.max()) < M and _all_finite_2d(pts)):
        P = np.ascontiguousarray(pts)
        kd = _kd_build(P, _KD_LEAFSIZE)
        nn, dist, settled = _kd_theiler_nearest(  # type: ignore[call-arg]  # numba's stub
            P, *kd, q, theiler, md, 50 * q.size + 10_000)  # takes no *args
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
    """Tiers 2 and 3 of :func:`theiler_nearest_neighbors` (k = 3 query, then growing k)."""
    M = pts.shape[0]
    if tree is None:
        tree = cKDTree(pts)
    nn = np.full(q.size, -1, dtype=np.int64)
    dist = np.full(q.size, np.inf)
    k = min(3, M)
    if q.size == 0 or k < 2:
        return _theiler_nearest_growing_k(pts, theiler, q, tree, min_distance)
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
        nn[rest], dist[rest] = _theiler_nearest_growing_k(pts, theiler, q[rest], tree,
                                                          min_distance)
    return nn, dist


def _theiler_nearest_growing_k(pts: np.ndarray, theiler: int, q: np.ndarray | None,
                               tree: cKDTree | None,
                               min_distance: float) -> tuple[np.ndarray, np.ndarray]:
    """Theiler-window nearest neighbours by k-nearest queries with k = 8, 32, 128, ...

    Repeated only for the points whose k candidates were all inadmissible (without
    ``min_distance``, k = 2 theiler + 2 always suffices), in chunks that bound the memory.
    Tier 3 of :func:`theiler_nearest_neighbors`: the points the faster tiers do not settle.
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

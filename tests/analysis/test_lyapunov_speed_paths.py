"""The fast λ paths give the results of the oracles (tests/oracles/analysis.py).

* ``theiler_nearest_neighbors`` (a compiled k-d tree search, one k = 3 cKDTree query, the
  unsettled points handed to k = 8, 32, ... queries) must return the same neighbours and
  distances as k-nearest queries alone (``theiler_nearest_knn``), bit for bit, ties included,
  and the distances of a brute-force comparison with every point.
* ``_divergence_sums`` (transposed points, one logarithm per group of pairs) must give the
  same pair counts and the same log sums to round-off as one logarithm per pair and step
  (``divergence_sums_reference``).
* ``largest_lyapunov`` / ``choose_embedding`` end to end: the same neighbours, embedding and
  fit region, and the exponent to round-off, as with both oracles patched in.
"""
from __future__ import annotations

import numpy as np
import pytest

import systems
from oracles.analysis import (
    divergence_sums_reference,
    theiler_nearest_brute_force,
    theiler_nearest_knn,
)
from rotor_twin.analysis import embedding as E
from rotor_twin.analysis import lyapunov as L
from rotor_twin.analysis import neighbors as N

_NN_REF = theiler_nearest_knn
_SUMS_REF = divergence_sums_reference


def _assert_same_neighbours(P, theiler, query=None, min_distance=0.0):
    j, d = N.theiler_nearest_neighbors(P, theiler, query=query, min_distance=min_distance)
    P = np.asarray(P, dtype=float)
    q = None if query is None else np.asarray(query, dtype=np.int64)
    j0, d0 = _NN_REF(P, theiler, q, None, min_distance)
    np.testing.assert_array_equal(j, j0)
    np.testing.assert_array_equal(d, d0)
    # independent of any tree: the nearest admissible distance over all points, checked on
    # up to 400 query points spread over the set
    rows = np.unique(np.linspace(0, j.size - 1, min(j.size, 400)).astype(np.int64))
    qq = rows if q is None else q[rows]
    bf, repeats = theiler_nearest_brute_force(P, theiler, qq, min_distance)
    found = np.isfinite(d[rows])
    np.testing.assert_allclose(d[rows][found], bf[found], rtol=1e-13, atol=0)
    # no neighbour returned although one exists: only where exact repeats of the state outside
    # the window fill the k <= 2 theiler + 2 candidates of the k-nearest search (the
    # documented limit of min_distance = 0)
    short = ~found & np.isfinite(bf)
    assert min_distance == 0.0 or not short.any()
    assert np.all(repeats[short] > 0)
    return j


def _sampled_flow(n=6000, dt=0.01):
    return systems.lorenz_rk4(n, dt=dt)[:, 0]


def _tier_calls(monkeypatch):
    """Record the sizes of the point sets handed from the compiled search to the tree tiers."""
    calls = []
    tree_tiers = N._theiler_tree_nearest

    def counting(pts, theiler, q, tree, min_distance):
        calls.append((pts.shape[0], q.size))
        return tree_tiers(pts, theiler, q, tree, min_distance)
    monkeypatch.setattr(N, "_theiler_tree_nearest", counting)
    return calls


def test_neighbours_of_a_chaotic_flow_and_a_random_cloud(monkeypatch):
    calls = _tier_calls(monkeypatch)
    x = _sampled_flow()
    for m, tau in ((1, 10), (3, 10), (5, 4), (7, 3)):
        Y = np.ascontiguousarray(E.delay_embed(x, m, tau))
        _assert_same_neighbours(Y, 20)
        _assert_same_neighbours(Y, 20, min_distance=1e-10)
        _assert_same_neighbours(Y, 20, min_distance=-1.0)
        _assert_same_neighbours(Y, 20, query=np.arange(0, Y.shape[0], 7))
    assert not calls  # the compiled search settled every point of the flow
    rng = np.random.default_rng(3)
    for m in (2, 4, 6, 7, 8, 10):
        P = rng.normal(size=(1500, m))
        _assert_same_neighbours(P, 0)
        _assert_same_neighbours(P, 15, query=np.array([0, 5, 1499, 400, 5]))
        _assert_same_neighbours(P[:, :1] * np.ones((1, m)), 2)  # a line: depth, degenerate cuts
    # in high dimensions the compiled search runs out of its budget and hands points over,
    # and above 7 dimensions it is not used
    assert any(0 < n < M for M, n in calls) and (1500, 1500) in calls


def test_neighbours_with_exact_ties_and_repeats_take_the_growing_k_path(monkeypatch):
    handed_over = []
    growing_k = N._theiler_nearest_growing_k

    def counting_ref(pts, theiler, q, tree, min_distance):
        handed_over.append((pts.shape[0], q.size))
        return growing_k(pts, theiler, q, tree, min_distance)

    # integer-valued series: many exactly equal distances (ties) between different states, and
    # exact repeats (distance 0, never admissible)
    x = np.random.default_rng(4).integers(0, 40, size=3000).astype(float)
    with monkeypatch.context() as mp:
        mp.setattr(N, "_theiler_nearest_growing_k", counting_ref)
        for m in (1, 2, 3):
            Y = np.ascontiguousarray(E.delay_embed(x, m, 1))
            _assert_same_neighbours(Y, 3)
            _assert_same_neighbours(Y, 3, min_distance=1.5)  # repeats skipped: k grows past 3
    # the k = 3 query settled some points and left the others to the growing-k search
    assert any(0 < n < M for M, n in handed_over)
    # a periodic signal sampled at exactly 100 samples per period: every state recurs
    t = np.arange(5000) * 0.01
    s = np.sin(2 * np.pi * t) + 0.3 * np.sin(4 * np.pi * t)
    Y = np.ascontiguousarray(E.delay_embed(s, 3, 25))
    _assert_same_neighbours(Y, 100)
    _assert_same_neighbours(Y, 100, min_distance=1e-10 * np.std(s))


def test_neighbours_of_tiny_inputs():
    for M in (1, 2, 3, 4):
        P = np.arange(M, dtype=float)[:, None] ** 2
        for th in (0, 1, 5):
            _assert_same_neighbours(P, th)
    _assert_same_neighbours(np.zeros((5, 2)), 0, query=np.array([], dtype=np.int64))
    # k-d tree corner cases: the middle of a box side rounds onto its end (two adjacent
    # floats), a deep unbalanced tree (exponentially spaced points), repeats of one point
    rng = np.random.default_rng(6)
    two = rng.permutation(np.repeat([1.0, np.nextafter(1.0, 2.0)], 40))[:, None]
    _assert_same_neighbours(np.hstack([two, rng.normal(size=(80, 1))]), 1)
    _assert_same_neighbours(two, 1, min_distance=-1.0)
    _assert_same_neighbours(2.0 ** -np.arange(300.0)[:, None], 2)
    _assert_same_neighbours(np.ones((60, 3)), 4)
    _assert_same_neighbours(np.ones((60, 3)), 4, min_distance=-1.0)


def _pairs(Y, n_pairs, K, rng):
    M = Y.shape[0]
    ii = np.sort(rng.choice(np.arange(1, M - K - 1), n_pairs, replace=False))
    jj = rng.integers(1, M - K - 1, size=n_pairs)
    V = np.zeros_like(Y)
    V[1:-1] = 0.5 * (Y[2:] - Y[:-2])
    ts = rng.uniform(-1.0, 1.0, size=n_pairs)
    return V, ii, jj, ts


@pytest.mark.parametrize("scale", [1.0, 1e-6, 1e-21, 1e20])
def test_divergence_sums_match_one_log_per_pair(scale):
    rng = np.random.default_rng(5)
    x = _sampled_flow(4000) * scale
    Y = np.ascontiguousarray(E.delay_embed(x, 4, 8))
    K = 200
    V, ii, jj, ts = _pairs(Y, 997, K, rng)
    jj[:40] = ii[:40]  # zero distances at every k when t = 0: skipped, not counted
    ts[:40] = 0.0
    n_blocks = 5
    blk = np.minimum((np.arange(ii.size) * n_blocks) // ii.size, n_blocks - 1).astype(np.int64)
    YT, VT = np.ascontiguousarray(Y.T), np.ascontiguousarray(V.T)
    for k0, k1 in ((0, K + 1), (37, 38), (51, 163)):
        S, C = L._divergence_sums(YT, VT, ii, jj, ts, blk, n_blocks, k0, k1)
        S0, C0 = _SUMS_REF(Y, V, ii, jj, ts, blk, n_blocks, k0, k1)
        np.testing.assert_array_equal(C, C0)
        np.testing.assert_allclose(S, S0, rtol=1e-13, atol=0.0)
    # at the extreme scales most squared distances lie outside the range in which they are
    # multiplied before the logarithm (the per-pair path), at the others inside (the product)
    d2 = np.sum((Y[ii[40:]] - Y[jj[40:]]) ** 2, axis=1)
    outside = np.mean((d2 < L._SAFE_LO) | (d2 > L._SAFE_HI))
    assert outside > 0.9 if scale in (1e-21, 1e20) else outside < 0.1


@pytest.fixture
def reference_paths(monkeypatch):
    """Patch the oracle neighbour search and divergence sums into largest_lyapunov."""
    def nn_ref(points, theiler, query=None, tree=None, min_distance=0.0):
        return _NN_REF(
            np.asarray(points, dtype=float), theiler,
            None if query is None else np.asarray(query, dtype=np.int64), tree, min_distance)

    def sums_ref(YT, VT, *args):
        return _SUMS_REF(np.ascontiguousarray(YT.T), np.ascontiguousarray(VT.T), *args)

    def run(f, *a, **kw):
        with monkeypatch.context() as mp:
            mp.setattr(E, "theiler_nearest_neighbors", nn_ref)
            mp.setattr(L, "theiler_nearest_neighbors", nn_ref)
            mp.setattr(L, "_divergence_sums", sums_ref)
            return f(*a, **kw)
    return run


def _cases():
    t = np.arange(12_000) * 0.01
    quasi = np.sin(t) + np.sin((np.sqrt(5.0) - 1.0) * t)
    t2 = np.arange(8000) * 0.01
    locked = np.sin(2 * np.pi * t2) + 0.3 * np.sin(4 * np.pi * t2)
    return [
        ("lorenz", systems.lorenz_rk4(15_000, dt=0.01)[:, 0], 0.01, {}),
        ("quasi-periodic", quasi, 0.01, {"delay": 16, "dimension": 4}),
        ("locked periodic", locked, 0.01, {"delay": 25, "dimension": 3}),
        ("henon state", systems.henon_fast(6000), 1.0, {}),
    ]


@pytest.mark.parametrize("name,x,dt,kw", _cases(), ids=[c[0] for c in _cases()])
def test_largest_lyapunov_matches_the_oracle_paths(reference_paths, name, x, dt, kw):
    r = L.largest_lyapunov(x, dt=dt, **kw)
    r0 = reference_paths(L.largest_lyapunov, x, dt=dt, **kw)
    assert (r.delay, r.dimension, r.theiler, r.n_pairs) == (r0.delay, r0.dimension, r0.theiler,
                                                             r0.n_pairs)
    assert r.fit_range == r0.fit_range and r.diverging == r0.diverging
    np.testing.assert_array_equal(r.curve_k, r0.curve_k)
    # (<ln d> crosses zero for signals of order 1: round-off relative to the curve's size)
    np.testing.assert_allclose(r.curve_d, r0.curve_d, rtol=1e-13,
                               atol=1e-13 * np.abs(r0.curve_d).max())
    # the slope of a flat (non-diverging) curve is a small difference of ln-distances of
    # order 1: its round-off is relative to those, ~1e-15 / (fit length)
    scale = max(abs(r0.value), 1.0 / ((r0.fit_range[1] - r0.fit_range[0] + 1) * dt))
    assert abs(r.value - r0.value) <= 1e-11 * scale
    assert abs(r.uncertainty - r0.uncertainty) <= 1e-9 * r0.uncertainty
    if r0.embedding is not None:
        np.testing.assert_array_equal(r.embedding.fnn_fraction, r0.embedding.fnn_fraction)


def test_choose_embedding_matches_the_oracle_paths(reference_paths):
    x = systems.rossler_rk4(12_000, dt=0.1)[:, 0]
    e = E.choose_embedding(x)
    e0 = reference_paths(E.choose_embedding, x)
    assert (e.delay, e.dimension) == (e0.delay, e0.dimension)
    np.testing.assert_array_equal(e.fnn_fraction, e0.fnn_fraction)

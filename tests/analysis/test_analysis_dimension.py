"""Correlation dimension (Grassberger & Procaccia 1983) on attractors of known dimension.

Published values: Henon map (a=1.4, b=0.3) D2 = 1.21 +- 0.01 and Lorenz (sigma=10, rho=28,
beta=8/3) D2 = 2.05 +- 0.01 (Grassberger & Procaccia 1983, Physica D 9, 189, Table 1); other
estimates for Henon range to 1.26. A limit cycle has D2 = 1 and a 2-torus D2 = 2 exactly.
"""
from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.distance import pdist

import systems
from rotor_twin.analysis.dimension import (
    CorrelationDimensionResult,
    correlation_dimension,
    correlation_sum,
)
from rotor_twin.analysis.errors import AnalysisInputError, InsufficientDataError


@pytest.fixture(scope="module")
def henon():
    return systems.henon_fast(20_000)


@pytest.fixture(scope="module")
def lorenz():
    return systems.lorenz_rk4(100_000, dt=0.01)


def _check(r: CorrelationDimensionResult):
    assert isinstance(r, CorrelationDimensionResult)
    assert 0.0 < r.uncertainty < 0.1
    lo, hi = r.fit_range
    assert hi / lo > 3.0  # a scaling region worth the name: at least a factor 3 in r
    assert np.all(np.diff(r.C) >= 0) and r.C[-1] <= 1.0


def test_henon_state_vectors(henon):
    r = correlation_dimension(henon)
    _check(r)
    assert 1.15 <= r.value <= 1.27


def test_henon_from_delay_embedding_of_x(henon):
    r = correlation_dimension(henon[:, 0])
    assert r.delay == 1 and r.dimension == 2
    assert 1.15 <= r.value <= 1.27


def test_lorenz_state_vectors_within_10_percent(lorenz):
    r = correlation_dimension(lorenz)
    _check(r)
    assert abs(r.value - 2.05) / 2.05 < 0.10


def test_lorenz_from_x_within_10_percent(lorenz):
    r = correlation_dimension(lorenz[:, 0])
    _check(r)
    assert r.theiler > 100  # one mean period at dt = 0.01
    assert abs(r.value - 2.05) / 2.05 < 0.10


def test_limit_cycle_is_one_dimensional():
    r = correlation_dimension(systems.van_der_pol(50_000, dt=0.05))
    _check(r)
    assert abs(r.value - 1.0) < 0.05


def test_torus_is_two_dimensional():
    r = correlation_dimension(systems.torus(100_000, dt=0.05))
    _check(r)
    assert abs(r.value - 2.0) < 0.1


def test_white_noise_fills_the_embedding_space():
    # no low-dimensional attractor: D2 follows the embedding dimension
    x = np.random.default_rng(0).normal(size=(10_000, 3))
    r = correlation_dimension(x, theiler=0)
    assert r.value > 2.7


def test_correlation_sum_matches_brute_force_with_theiler_window():
    rng = np.random.default_rng(1)
    P = rng.normal(size=(600, 3))
    t = np.sort(rng.choice(5000, 600, replace=False))
    radii = np.geomspace(0.05, 5.0, 12)
    C, n_adm = correlation_sum(P, radii, theiler=20, times=t)
    d = pdist(P)
    ia, ib = np.triu_indices(600, 1)
    keep = np.abs(t[ia] - t[ib]) > 20
    assert n_adm == keep.sum()
    ref = np.array([(d[keep] <= rr).sum() for rr in radii]) / keep.sum()
    np.testing.assert_allclose(C, ref, rtol=0, atol=1e-12)


def test_bad_input_is_named(henon):
    with pytest.raises(AnalysisInputError, match="c_max"):
        correlation_dimension(henon, c_max=0.0)
    with pytest.raises(AnalysisInputError, match="radii"):
        correlation_dimension(henon, radii=np.array([1.0, 0.5]))
    with pytest.raises(InsufficientDataError):
        correlation_dimension(henon[:200], min_pairs=10**6)

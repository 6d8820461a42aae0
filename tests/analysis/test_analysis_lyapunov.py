"""Largest Lyapunov exponent from time series (and the embedding it rests on) vs published values.

Published exponents: Lorenz (sigma=10, rho=28, beta=8/3) 0.9056 1/s and Henon (a=1.4, b=0.3)
0.419 per iteration (Wolf, Swift, Swinney & Vastano 1985, Physica D 16, 285, Table 1); Rossler
(a=b=0.2, c=5.7) 0.0714 1/s (Sprott 2003, Chaos and Time-Series Analysis, App. A).

Criterion for "not chaotic" used below: the divergence curve shows no exponential divergence
(``diverging`` is False) and the exponent is below 0.05 e-foldings per mean period of the signal
in magnitude. The chaotic references have 0.4 (Rossler) to 1.5 (Lorenz) e-foldings per mean
period, so the criterion separates them by an order of magnitude.
"""
from __future__ import annotations

import warnings

import numpy as np
import pytest

import systems
from rotor_twin.analysis.embedding import (
    average_mutual_information,
    choose_delay,
    choose_embedding,
    delay_embed,
    false_nearest_neighbors,
    theiler_nearest_neighbors,
)
from rotor_twin.analysis.errors import AnalysisInputError, InsufficientDataError
from rotor_twin.analysis.lyapunov import LyapunovResult, compare_exponents, largest_lyapunov

LORENZ = 0.9056
ROSSLER = 0.0714
HENON = 0.419


@pytest.fixture(scope="module")
def lorenz_x():
    return systems.lorenz_rk4(100_000, dt=0.01)[:, 0]


@pytest.fixture(scope="module")
def lorenz_result(lorenz_x):
    return largest_lyapunov(lorenz_x, dt=0.01)


@pytest.fixture(scope="module")
def rossler_x():
    return systems.rossler_rk4(100_000, dt=0.1)[:, 0]


@pytest.fixture(scope="module")
def rossler_result(rossler_x):
    return largest_lyapunov(rossler_x, dt=0.1)


@pytest.fixture(scope="module")
def henon_orbit():
    return systems.henon_fast(20_000)


# --------------------------------------------------------------------------------- embedding
def test_delay_embed_is_the_textbook_matrix():
    x = np.arange(10.0)
    Y = delay_embed(x, 3, 2)
    assert Y.shape == (6, 3)
    np.testing.assert_array_equal(Y[0], [0, 2, 4])
    np.testing.assert_array_equal(Y[-1], [5, 7, 9])


def test_ami_of_independent_samples_is_small_and_of_a_copy_is_large():
    rng = np.random.default_rng(0)
    x = rng.normal(size=20_000)
    ami = average_mutual_information(x, 3, n_bins=16)
    assert ami[0] == pytest.approx(np.log(16), rel=1e-3)  # equiprobable bins: H = ln(n_bins)
    assert np.all(ami[1:] < 0.02)


def test_lorenz_embedding_delay_and_dimension(lorenz_x):
    # first AMI minimum of Lorenz x at dt = 0.01 lies near 0.16 s; FNN vanish at d = 3
    # (Kennel, Brown & Abarbanel 1992, Fig. 2)
    e = choose_embedding(lorenz_x)
    assert e.delay_method == "ami_first_minimum"
    assert 12 <= e.delay <= 20
    assert e.dimension == 3
    assert e.fnn_fraction[0] > 0.5 and e.fnn_fraction[2] < 0.01


def test_henon_embedding_is_delay_one_dimension_two(henon_orbit):
    e = choose_embedding(henon_orbit[:, 0])
    assert e.delay == 1
    assert e.dimension == 2


def test_fnn_of_white_noise_does_not_vanish():
    # noise has no finite embedding dimension: the FNN fraction has a minimum of ~15 % (the
    # distance criterion 2 of Kennel et al. takes over as d grows) and never reaches 1 %
    x = np.random.default_rng(1).normal(size=5000)
    frac = false_nearest_neighbors(x, 1, max_dim=8)
    assert np.all(frac > 0.1)
    assert frac[-1] > frac[3]


def test_theiler_neighbours_respect_the_window_and_are_nearest():
    rng = np.random.default_rng(2)
    P = rng.normal(size=(500, 2))
    j, d = theiler_nearest_neighbors(P, 10)
    i = np.arange(500)
    assert np.all(np.abs(j - i) > 10)
    D = np.linalg.norm(P[:, None, :] - P[None, :, :], axis=2)
    D[np.abs(i[:, None] - i[None, :]) <= 10] = np.inf
    np.testing.assert_allclose(d, D.min(axis=1))


def test_sinusoid_without_ami_minimum_falls_back_to_autocorrelation():
    t = np.arange(40_000) * 0.0123
    x = np.sin(2 * np.pi * t)
    d = choose_delay(x)
    assert d.method == "autocorrelation_1/e"
    # cos(2 pi k / P) = 1/e at k = 0.19 P, P = 81.3 samples
    assert abs(d.delay - 0.19 * 81.3) <= 1.5


# --------------------------------------------------------------------------------- chaotic
def test_lorenz_exponent_within_10_percent(lorenz_result):
    r = lorenz_result
    assert isinstance(r, LyapunovResult)
    assert r.diverging
    assert abs(r.value - LORENZ) / LORENZ < 0.10
    assert 0.0 < r.uncertainty < 0.1 * r.value
    k0, k1 = r.fit_range
    assert 0 <= k0 < k1 <= r.curve_k[-1]
    # the fitted region is a genuine straight piece of the curve: the fitted slope predicts the
    # rise of the curve across it
    rise = r.curve_d[k1] - r.curve_d[k0]
    assert rise == pytest.approx(r.value * (k1 - k0) * r.dt, rel=0.1)


def test_rossler_exponent_within_10_percent(rossler_result):
    r = rossler_result
    assert r.diverging and r.phase_matched
    assert abs(r.value - ROSSLER) / ROSSLER < 0.10


def test_phase_matching_removes_the_rossler_bias(rossler_x, rossler_result):
    # without phase matching the non-growing along-flow part of the separation bends the
    # divergence curve of this weakly chaotic, phase-coherent flow: plain Rosenstein is low
    plain = largest_lyapunov(rossler_x, dt=0.1, phase_match=False)
    matched = rossler_result
    assert plain.value < matched.value
    assert abs(matched.value - ROSSLER) < abs(plain.value - ROSSLER)


def test_henon_exponent_per_iteration_within_10_percent(henon_orbit):
    r = largest_lyapunov(henon_orbit[:, 0], dt=1.0)
    assert not r.phase_matched  # a map: no flow direction to match
    assert abs(r.value - HENON) / HENON < 0.10
    r2 = largest_lyapunov(henon_orbit, dt=1.0)  # full state vectors (x, y)
    assert r2.delay == 0 and r2.dimension == 2
    assert abs(r2.value - HENON) / HENON < 0.10


def test_too_short_series_is_flagged_and_its_uncertainty_covers_the_error(lorenz_x):
    # 20 s of Lorenz data: neighbours are far apart, the curve has no clean linear region
    r = largest_lyapunov(lorenz_x[:2000], dt=0.01)
    assert any("more data" in n for n in r.notes)
    assert abs(r.value - LORENZ) <= 3.0 * r.uncertainty


def test_long_series_has_no_reliability_notes(lorenz_result):
    assert lorenz_result.notes == ()


def test_exponent_scales_with_dt(henon_orbit):
    r1 = largest_lyapunov(henon_orbit[:5000, 0], dt=1.0)
    r2 = largest_lyapunov(henon_orbit[:5000, 0], dt=0.5)
    assert r2.value == pytest.approx(2.0 * r1.value, rel=1e-12)


def test_smaller_error_than_nolds_textbook_defaults():
    nolds = pytest.importorskip("nolds")
    x = systems.lorenz_rk4(10_000, dt=0.01)[:, 0]
    ours = largest_lyapunov(x, dt=0.01)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # nolds warns that sklearn (RANSAC) is missing
        theirs = nolds.lyap_r(x, tau=0.01)  # emb_dim=10, trajectory_len=20, lag/min_tsep auto
    err_ours = abs(ours.value - LORENZ) / LORENZ
    err_nolds = abs(theirs - LORENZ) / LORENZ
    assert err_ours < 0.10
    assert err_ours < err_nolds


# --------------------------------------------------------------------------------- regular
def _assert_not_chaotic(r: LyapunovResult) -> None:
    assert not r.diverging
    assert abs(r.per_mean_period) < 0.05


def test_limit_cycle_is_not_chaotic():
    x = systems.van_der_pol(40_000, dt=0.05)[:, 0]
    _assert_not_chaotic(largest_lyapunov(x, dt=0.05))


def test_quasi_periodic_signal_is_not_chaotic():
    t = np.arange(50_000) * 0.01
    x = np.sin(t) + np.sin((np.sqrt(5.0) - 1.0) * t)  # two incommensurate frequencies
    _assert_not_chaotic(largest_lyapunov(x, dt=0.01))


def test_torus_flow_is_not_chaotic():
    x = systems.torus(40_000, dt=0.05)[:, 0]
    _assert_not_chaotic(largest_lyapunov(x, dt=0.05))


def test_periodic_signal_locked_to_sampling_is_not_chaotic():
    # a whole number of samples per period (per-revolution sampling of a periodic response):
    # every state recurs to rounding error; the repeats are skipped as neighbours
    t = np.arange(20_000) * 0.01
    x = np.sin(2 * np.pi * t) + 0.3 * np.sin(4 * np.pi * t)  # exactly 100 samples per period
    _assert_not_chaotic(largest_lyapunov(x, dt=0.01, delay=25, dimension=3))
    w = systems.duffing_rk4(20_000, dt=2 * np.pi / 1.2 / 50, gamma=0.2)[:, 0]  # period-1 orbit
    _assert_not_chaotic(largest_lyapunov(w, dt=2 * np.pi / 1.2 / 50))


# --------------------------------------------------------------------------------- comparison
def test_compare_exponents(lorenz_result):
    good = compare_exponents(lorenz_result, LORENZ)
    assert good["relative_difference"] == pytest.approx((lorenz_result.value - LORENZ) / LORENZ)
    assert good["agree"] == (abs(lorenz_result.value - LORENZ) <= 2 * lorenz_result.uncertainty)
    bad = compare_exponents(lorenz_result, 2 * LORENZ, model_uncertainty=0.01)
    assert not bad["agree"] and bad["z"] < -5
    with pytest.raises(AnalysisInputError, match="model_uncertainty"):
        compare_exponents(lorenz_result, LORENZ, model_uncertainty=-1.0)


# --------------------------------------------------------------------------------- bad input
def test_bad_input_is_named():
    x = np.random.default_rng(0).normal(size=2000)
    with pytest.raises(AnalysisInputError, match="dt"):
        largest_lyapunov(x, dt=0.0)
    with pytest.raises(AnalysisInputError, match="NaN"):
        largest_lyapunov(np.r_[x, np.nan], dt=1.0)
    with pytest.raises(AnalysisInputError, match="rel_tol"):
        largest_lyapunov(x, dt=1.0, rel_tol=2.0)
    with pytest.raises(AnalysisInputError, match="dimension"):
        largest_lyapunov(x, dt=1.0, delay=1, dimension=0)
    with pytest.raises(InsufficientDataError):
        largest_lyapunov(x[:150], dt=1.0, delay=1, dimension=3, horizon=200)

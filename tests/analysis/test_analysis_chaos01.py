"""0-1 test for chaos (Gottwald & Melbourne 2004/2009) on reference chaotic and regular signals.

Expected values: K -> 1 for chaotic and K -> 0 for regular (periodic, quasi-periodic)
dynamics (Gottwald & Melbourne 2009, SIAM J. Appl. Dyn. Syst. 8, 129, Figs. 1-3: logistic
map at r = 3.97 chaotic, K ~ 1). Thresholds used here: chaotic K > 0.8, regular K < 0.2, also
with 5 % and 10 % additive white measurement noise (noise std as a fraction of the signal std).
"""
from __future__ import annotations

import math

import numpy as np
import pytest

import systems
from rotor_twin.analysis.chaos01 import Chaos01Result, chaos01_test, subsample_step
from rotor_twin.analysis.errors import AnalysisInputError, InsufficientDataError

DT_DUFFING = 2 * np.pi / 1.2 / 50  # 50 samples per forcing period


@pytest.fixture(scope="module")
def chaotic():
    return {
        "logistic r=3.97": systems.logistic(5000, r=3.97),
        "Lorenz x": systems.lorenz_rk4(60_000, dt=0.01)[:, 0],
        "Duffing chaotic": systems.duffing_rk4(100_000, dt=DT_DUFFING, gamma=0.5)[:, 0],
        "Henon x": systems.henon_fast(5000)[:, 0],
    }


@pytest.fixture(scope="module")
def regular():
    t = np.arange(100_000) * 0.01
    return {
        "van der Pol limit cycle": systems.van_der_pol(60_000, dt=0.05)[:, 0],
        "Duffing period-1": systems.duffing_rk4(100_000, dt=DT_DUFFING, gamma=0.2)[:, 0],
        "two-frequency quasi-periodic": np.sin(t) + np.sin((np.sqrt(5.0) - 1.0) * t),
        "torus flow": systems.torus(60_000, dt=0.05)[:, 0],
        "logistic period-4": systems.logistic(5000, r=3.5),
    }


def _noisy(x, level, seed):
    return x + level * np.std(x) * np.random.default_rng(seed).normal(size=x.size)


@pytest.mark.parametrize("noise", [0.0, 0.05, 0.10])
def test_chaotic_signals_give_K_near_one(chaotic, noise):
    for i, (name, x) in enumerate(chaotic.items()):
        r = chaos01_test(_noisy(x, noise, i))
        assert r.K > 0.8, f"{name}, noise {noise}: K = {r.K:.3f}"


@pytest.mark.parametrize("noise", [0.0, 0.05, 0.10])
def test_regular_flows_give_K_near_zero(regular, noise):
    for i, (name, x) in enumerate(regular.items()):
        if name.startswith("logistic") and noise > 0:
            continue  # a map cannot be low-pass filtered: see test_noise_on_a_periodic_map
        r = chaos01_test(_noisy(x, noise, 10 + i))
        assert r.K < 0.2, f"{name}, noise {noise}: K = {r.K:.3f}"


def test_noise_on_a_periodic_map_reads_as_chaos_documented_limitation(regular):
    # the 0-1 test detects a continuous spectrum; white noise has one. Without oversampling
    # there is nothing to filter: 10 % noise on a period-4 orbit already gives a large K
    x = regular["logistic period-4"]
    assert chaos01_test(x).K < 0.2
    assert chaos01_test(_noisy(x, 0.10, 3)).K > 0.5


def test_white_noise_gives_K_near_one():
    assert chaos01_test(np.random.default_rng(4).normal(size=5000)).K > 0.9


def test_oversampled_chaos_gives_false_zero_without_subsampling(chaotic):
    # GM 2009, Sec. 5: a finely sampled flow looks regular to the test
    x = chaotic["Lorenz x"][:30_000]
    assert chaos01_test(x, subsample=1).K < 0.2
    r = chaos01_test(x)
    assert r.step > 5 and r.step_rule.startswith("ami")
    assert r.K > 0.8


def test_subsample_step_is_about_a_quarter_period():
    t = np.arange(50_000) * 0.0123
    x = np.sin(2 * np.pi * t) + 0.2 * np.sin(2 * np.pi * 0.37 * t)
    step, _ = subsample_step(x)
    samples_per_period = 1 / 0.0123
    assert 2.5 <= samples_per_period / step <= 8
    assert subsample_step(systems.logistic(3000, r=3.97))[0] == 1


def test_msd_matches_the_direct_definition():
    # M_c(n) by FFT autocorrelation vs the defining double sum (GM 2009 eqs. 3.3-3.7)
    rng = np.random.default_rng(7)
    phi = rng.normal(size=400) + 0.7
    r = chaos01_test(phi, subsample=1, n_c=5, n_cut=40, seed=11)
    j = np.arange(1, phi.size + 1)
    n = np.arange(1, 41)
    for c, kc in zip(r.c, r.K_per_c):
        p = np.cumsum(phi * np.cos(j * c))
        q = np.cumsum(phi * np.sin(j * c))
        M = np.array([np.mean((p[k:] - p[:-k]) ** 2 + (q[k:] - q[:-k]) ** 2) for k in n])
        D = M - phi.mean() ** 2 * (1 - np.cos(n * c)) / (1 - np.cos(c))
        assert kc == pytest.approx(np.corrcoef(n, D)[0, 1], abs=1e-10)


def test_result_fields_and_reproducibility(chaotic):
    x = chaotic["logistic r=3.97"]
    a = chaos01_test(x, seed=3)
    b = chaos01_test(x, seed=3)
    assert isinstance(a, Chaos01Result)
    assert a.K == b.K and a.K_per_c.shape == (100,)
    assert np.all((a.c > math.pi / 5) & (a.c < 4 * math.pi / 5))
    assert a.K == pytest.approx(np.median(a.K_per_c))
    assert a.n_cut == a.n_samples // 10
    assert a.to_dict()["K"] == pytest.approx(a.K)


def test_bad_input_is_named():
    x = np.random.default_rng(0).normal(size=1000)
    with pytest.raises(AnalysisInputError, match="c_range"):
        chaos01_test(x, c_range=(0.0, 1.0))
    with pytest.raises(AnalysisInputError, match="subsample"):
        chaos01_test(x, subsample="often")
    with pytest.raises(AnalysisInputError, match="subsample"):
        chaos01_test(x, subsample=0)
    with pytest.raises(InsufficientDataError, match="at least 100"):
        chaos01_test(x, subsample=20)
    with pytest.raises(AnalysisInputError, match="constant"):
        chaos01_test(np.ones(500))


def _kc_reference(phi: np.ndarray, c: np.ndarray, n_cut: int) -> np.ndarray:
    """The textbook form of K_c: complex exponentials, MSD by the definition (O(N n_cut))."""
    N = phi.size
    j = np.arange(1, N + 1)
    z = np.cumsum(phi[None, :] * np.exp(1j * np.outer(c, j)), axis=1)
    n = np.arange(1, n_cut + 1)
    M = np.array([[np.mean(np.abs(z[r, k:] - z[r, :-k]) ** 2) for k in n] for r in range(c.size)])
    V = phi.mean() ** 2 * (1.0 - np.cos(np.outer(c, n))) / (1.0 - np.cos(c))[:, None]
    return np.array([np.corrcoef(n, M[r] - V[r])[0, 1] for r in range(c.size)])


def test_fast_kc_equals_the_definition():
    # the rotation recurrence for exp(i j c) and the short FFT correlation are exact rewrites
    from rotor_twin.analysis.chaos01 import _kc

    rng = np.random.default_rng(3)
    phi = np.sin(0.7 * np.arange(1500)) + 0.5 * rng.standard_normal(1500) + 0.3
    c = np.sort(rng.uniform(math.pi / 5, 4 * math.pi / 5, 7))
    np.testing.assert_allclose(_kc(phi, c, 150), _kc_reference(phi, c, 150), rtol=0, atol=1e-9)

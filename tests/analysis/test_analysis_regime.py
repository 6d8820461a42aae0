"""Regime classifier: forced Duffing regimes, synthetic signals, evidence combination."""

from __future__ import annotations

import functools
import json

import numpy as np
import pytest

import systems
from rotor_twin.analysis import (
    Regime,
    amplitude_spectrum,
    classify_regime,
    classify_section,
    line_structure,
    regime_from_signal,
    stroboscopic_section,
)

TP = 2 * np.pi
OMEGA = 1.2                     # double-well Duffing forcing frequency
PER = TP / OMEGA


@functools.cache
def _duffing(gamma: float):
    """Double-well Duffing x'' + 0.3 x' - x + x^3 = gamma cos(1.2 t), 200 periods after 200."""
    n = 200 * 32
    y = systems.duffing_rk4(n, PER / 32, delta=0.3, alpha=-1.0, beta=1.0, gamma=gamma,
                            omega=OMEGA, y0=(1.0, 0.0), t_transient=200 * PER)
    return np.arange(n) * PER / 32, y


def _noisy(x, level, seed=5):
    return x + level * x.std(axis=0) * np.random.default_rng(seed).standard_normal(x.shape)


# The standard double-well example (delta = 0.3, omega = 1.2; Guckenheimer & Holmes 1983
# Sec. 2.2 for the chaotic case): gamma = 0.20 period-1, 0.28 period-2 (after the first
# period doubling), 0.29 period-4, 0.37 period-5 window, 0.50 chaotic, 0.65 period-2.
DUFFING = [(0.20, Regime.PERIODIC, 1), (0.28, Regime.PERIODIC, 2), (0.29, Regime.PERIODIC, 4),
           (0.37, Regime.PERIODIC, 5), (0.50, Regime.CHAOTIC, None), (0.65, Regime.PERIODIC, 2)]


@pytest.mark.parametrize("gamma,regime,period", DUFFING)
def test_forced_duffing_regimes(gamma, regime, period):
    t, y = _duffing(gamma)
    res = regime_from_signal(t, y, excitation_period=PER)
    assert res.regime == regime and res.period == period, res.reasons
    assert res.confidence > 0.8
    assert {e.source for e in res.evidence} == {"section", "spectrum"}


@pytest.mark.parametrize("gamma,regime,period", [DUFFING[1], DUFFING[3], DUFFING[4]])
def test_forced_duffing_regimes_with_noise(gamma, regime, period):
    t, y = _duffing(gamma)
    res = regime_from_signal(t, _noisy(y, 0.02), excitation_period=PER)
    assert res.regime == regime and res.period == period, res.reasons
    assert res.confidence > 0.5


def _synthetic(kind, n_periods=300):
    t = np.arange(0, n_periods * TP, TP / 32)
    if kind == "qp":
        w = np.sqrt(2.0) - 1.0
        x, v = np.cos(t) + 0.4 * np.cos(w * t), -np.sin(t) - 0.4 * w * np.sin(w * t)
    else:
        n = int(kind[1])
        x = np.cos(t) + 0.4 * np.cos(t / n + 0.3)
        v = -np.sin(t) - 0.4 / n * np.sin(t / n + 0.3)
    return t, np.column_stack([x, v])


@pytest.mark.parametrize("kind,regime,period", [("p2", Regime.PERIODIC, 2),
                                                ("p3", Regime.PERIODIC, 3),
                                                ("qp", Regime.QUASI_PERIODIC, None)])
@pytest.mark.parametrize("noise", [0.0, 0.03])
def test_synthetic_regimes(kind, regime, period, noise):
    t, y = _synthetic(kind)
    res = regime_from_signal(t, _noisy(y, noise) if noise else y, excitation_period=TP)
    assert res.regime == regime and res.period == period, res.reasons


def test_shaft_angle_drives_the_section():
    # same p3 signal, but sectioned by an unwrapped shaft angle instead of the period
    t, y = _synthetic("p3")
    res = regime_from_signal(t, y, angle=t.copy())
    assert res.regime == Regime.PERIODIC and res.period == 3


def test_incommensurate_line_near_a_rational_is_not_a_subharmonic():
    t, y = _synthetic("qp")          # second line at 0.4142 f, 0.7 bin from 5/12 f
    ls = line_structure(amplitude_spectrum(y[:, 0], 32 / TP), forcing_frequency=1 / TP)
    assert ls.kind == "two_base", ls
    assert ls.bases[1] == pytest.approx((np.sqrt(2) - 1) / TP, rel=1e-4)


def test_ueda_chaos_section_and_spectrum_agree():
    n = 300 * 32
    y = systems.duffing_rk4(n, TP / 32, delta=0.05, alpha=0.0, beta=1.0, gamma=7.5, omega=1.0,
                            y0=(3.0, 0.0), t_transient=100 * TP)
    t = np.arange(n) * TP / 32
    res = regime_from_signal(t, _noisy(y, 0.03), excitation_period=TP)
    assert res.regime == Regime.CHAOTIC
    assert [e.vote for e in res.evidence] == ["chaotic", "chaotic"]


def test_evidence_combination_rules():
    t, y = _synthetic("p2")
    sec = classify_section(stroboscopic_section(t, y, excitation_period=TP))
    # section alone
    r = classify_regime(section=sec)
    assert r.regime == Regime.PERIODIC and r.period == 2 and r.confidence == pytest.approx(1.0)
    # agreeing regular numbers keep the confidence, a contradicting Lyapunov exponent lowers it
    agree = classify_regime(section=sec, lyapunov=0.001, lyapunov_uncertainty=0.002, chaos01_k=0.02)
    assert agree.regime == Regime.PERIODIC and agree.confidence == pytest.approx(1.0)
    conflict = classify_regime(section=sec, lyapunov=0.5, lyapunov_uncertainty=0.05, chaos01_k=0.95)
    assert conflict.regime in (Regime.UNDETERMINED, Regime.CHAOTIC)
    assert conflict.confidence < 0.7
    # numbers only: both say chaos -> chaotic; both say regular -> cannot tell which regular
    assert classify_regime(lyapunov=0.9, lyapunov_uncertainty=0.05,
                           chaos01_k=0.97).regime == Regime.CHAOTIC
    assert classify_regime(lyapunov=-0.1, chaos01_k=0.01).regime == Regime.UNDETERMINED
    # an exponent inside its own uncertainty band does not vote
    weak = classify_regime(lyapunov=0.02, lyapunov_uncertainty=0.02)
    assert weak.evidence[0].vote == "undetermined" and weak.regime == Regime.UNDETERMINED
    # nothing at all, or only too-short sections -> explicit insufficient_data
    assert classify_regime().regime == Regime.INSUFFICIENT_DATA
    short = classify_section(stroboscopic_section(t[:32 * 6], y[:32 * 6], excitation_period=TP))
    none = classify_regime(section=short)
    assert none.regime == Regime.INSUFFICIENT_DATA and none.confidence == 0.0
    # a settling section overrides the other evidence
    tt = np.arange(0, 120 * TP, TP / 32)
    d = np.exp(-0.02 * tt)
    yy = np.column_stack([np.cos(tt) + 2 * d * np.cos(np.sqrt(2) * tt),
                          -np.sin(tt) - 2 * d * np.sqrt(2) * np.sin(np.sqrt(2) * tt)])
    tr = classify_regime(section=classify_section(
                             stroboscopic_section(tt, yy, excitation_period=TP)),
                         chaos01_k=0.01)
    assert tr.regime == Regime.TRANSIENT and tr.period == 1


def test_same_data_same_result_and_json():
    t, y = _duffing(0.37)
    a = regime_from_signal(t, y, excitation_period=PER).to_dict()
    b = regime_from_signal(t.copy(), y.copy(), excitation_period=PER).to_dict()
    assert json.dumps(a, allow_nan=False) == json.dumps(b, allow_nan=False)
    assert a["regime"] == "periodic" and a["period"] == 5


def test_weak_incommensurate_line_vetoes_the_harmonic_verdict():
    t = np.arange(0, 300 * TP, TP / 32)
    w = np.sqrt(2.0) - 1.0
    x = np.cos(t) + 0.05 * np.cos(w * t)          # 0.25 % of the line power, but 60 dB up
    spec = amplitude_spectrum(x, 32 / TP)
    ls = line_structure(spec, forcing_frequency=1 / TP)
    assert ls.kind == "two_base"
    # with the veto disabled the 98 % power rule alone would call it period-1
    assert line_structure(spec, forcing_frequency=1 / TP, strict_snr_db=np.inf).kind == "harmonic"
    v = np.gradient(x, t)
    res = regime_from_signal(t, np.column_stack([x, v]), excitation_period=TP)
    assert res.regime == Regime.QUASI_PERIODIC

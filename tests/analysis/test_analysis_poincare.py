"""Poincare sections (interpolation accuracy) and the classification of section points."""

from __future__ import annotations

import functools
import json

import numpy as np
import pytest

import systems
from rotor_twin.analysis import (
    AnalysisInputError,
    classify_section,
    hyperplane_section,
    stroboscopic_section,
)

TP = 2 * np.pi
T = np.arange(0, 300 * TP, TP / 32)


def _synthetic(kind: str) -> np.ndarray:
    """(x, v) of a signal whose stroboscopic section at period 2 pi is known."""
    t = T
    if kind == "p1":
        x, v = np.cos(t) + 0.3 * np.sin(3 * t), -np.sin(t) + 0.9 * np.cos(3 * t)
    elif kind in ("p2", "p3"):
        n = int(kind[1])
        x = np.cos(t) + 0.4 * np.cos(t / n + 0.3)
        v = -np.sin(t) - 0.4 / n * np.sin(t / n + 0.3)
    elif kind == "qp":
        w = np.sqrt(2.0) - 1.0
        x = np.cos(t) + 0.4 * np.cos(w * t)
        v = -np.sin(t) - 0.4 * w * np.sin(w * t)
    return np.column_stack([x, v])


def _noisy(x: np.ndarray, level: float, seed: int = 11) -> np.ndarray:
    return x + level * x.std(axis=0) * np.random.default_rng(seed).standard_normal(x.shape)


@functools.cache
def _ueda():
    """Ueda's chaotic Duffing x'' + 0.05 x' + x^3 = 7.5 cos t, 300 forcing periods."""
    n = 300 * 32
    y = systems.duffing_rk4(n, TP / 32, delta=0.05, alpha=0.0, beta=1.0, gamma=7.5, omega=1.0,
                            y0=(3.0, 0.0), t_transient=100 * TP)
    return systems.Trajectory(t=np.arange(n) * TP / 32, y=y)


def test_stroboscopic_interpolation_accuracy_with_variable_speed():
    # shaft angle with a 20 % speed fluctuation; the signal is a function of the angle
    t = np.linspace(0.0, 40.0, 2001)
    angle = 2 * np.pi * (1.3 * t + 0.04 * np.sin(2.0 * t))
    x = np.column_stack([np.cos(angle + 0.4), np.sin(2 * angle) + t])
    for method, tol in (("cubic", 2e-4), ("linear", 2e-2)):
        sec = stroboscopic_section(t, x, angle, phase=0.25, method=method)
        k = np.arange(len(sec))
        n0 = int(np.ceil((angle[0] - 0.25) / TP))
        levels = 0.25 + TP * (n0 + k)
        assert len(sec) == int(np.floor((angle[-1] - 0.25) / TP)) - n0 + 1
        # exact crossing times from the angle law by Newton
        tc = sec.times.copy()
        for _ in range(20):
            f = 2 * np.pi * (1.3 * tc + 0.04 * np.sin(2.0 * tc)) - levels
            tc -= f / (2 * np.pi * (1.3 + 0.08 * np.cos(2.0 * tc)))
        assert np.max(np.abs(sec.times - tc)) < tol
        assert np.max(np.abs(sec.points[:, 0] - np.cos(0.25 + 0.4))) < tol
        assert np.max(np.abs(sec.points[:, 1] - (np.sin(0.5) + tc))) < 2 * tol


def test_hyperplane_section_directions_and_accuracy():
    t = 0.1 + np.linspace(0.0, 20 * TP, 20 * 12 + 1)   # only 12 samples per turn, off-grid
    x = np.column_stack([np.cos(t), np.sin(t), t])
    up = hyperplane_section(t, x, [1.0, 0.0, 0.0], 0.0, direction="positive")
    # cos t = 0 rising at t = 3 pi/2 + 2 pi k, where sin t = -1
    exact = 1.5 * np.pi + TP * np.arange(20)
    assert len(up) == 20
    err_cubic = np.max(np.abs(up.times - exact))
    assert err_cubic < 1e-3
    assert np.max(np.abs(up.points[:, 1] + 1.0)) < 2e-3
    lin = hyperplane_section(t, x, [1.0, 0.0, 0.0], method="linear")
    assert 10 * err_cubic < np.max(np.abs(lin.times - exact)) < 0.05
    down = hyperplane_section(t, x, [1.0, 0.0, 0.0], direction="negative")
    assert np.allclose(down.points[:, 1], 1.0, atol=2e-3)
    assert len(hyperplane_section(t, x, [1.0, 0.0, 0.0], direction="both")) == 40
    # offset and oblique normal: x + y = 1 crossed upwards at t = 2 pi k (+ pi/2)
    ob = hyperplane_section(t, x, [1.0, 1.0, 0.0], 1.0, direction="negative")
    # on the plane by construction
    assert np.allclose(ob.points[:, 0] + ob.points[:, 1], 1.0, atol=1e-9)


@pytest.mark.parametrize("kind,period", [("p1", 1), ("p2", 2), ("p3", 3)])
@pytest.mark.parametrize("noise", [0.0, 0.02])
def test_period_n_synthetic(kind, period, noise):
    x = _noisy(_synthetic(kind), noise) if noise else _synthetic(kind)
    cls = stroboscopic_section(T, x, excitation_period=TP).classify()
    assert cls.kind == "periodic" and cls.period == period, cls.reasons
    assert cls.cluster_centres.shape == (period, 2)
    assert cls.confidence > 0.5


@pytest.mark.parametrize("noise", [0.0, 0.02])
def test_quasi_periodic_synthetic(noise):
    x = _noisy(_synthetic("qp"), noise) if noise else _synthetic("qp")
    cls = stroboscopic_section(T, x, excitation_period=TP).classify()
    assert cls.kind == "quasi_periodic", cls.reasons
    assert cls.period is None and cls.angular_coverage > 0.9


@pytest.mark.parametrize("noise", [0.0, 0.05])
def test_ueda_chaos_is_scattered(noise):
    tr = _ueda()
    y = _noisy(tr.y, noise) if noise else tr.y
    cls = stroboscopic_section(tr.t, y, excitation_period=TP).classify()
    assert cls.kind == "scattered", cls.reasons
    assert cls.confidence > 0.5
    assert np.nanmin(cls.group_spread) > 0.2        # no period up to 16


@pytest.mark.parametrize("r,period", [(3.2, 2), (3.5, 4), (3.83, 3), (4.0, None)])
def test_logistic_map(r, period):
    x = systems.logistic(500, r=r)
    cls = classify_section(x, reference_scale=0.3)
    if period is None:
        assert cls.kind == "scattered"
    else:
        assert cls.kind == "periodic" and cls.period == period


def test_henon_is_not_an_invariant_circle():
    h = systems.henon(1000)
    cls = classify_section(h, reference_scale=float(np.sqrt(h.var(axis=0).sum())))
    assert cls.kind == "scattered", cls.reasons
    assert cls.line_fraction < 0.75


@pytest.mark.parametrize("c,period", [(2.5, 1), (3.5, 2)])
def test_rossler_limit_cycles_by_hyperplane(c, period):
    tr = systems.rossler(c=c)
    sec = hyperplane_section(tr.t, tr.y, [1.0, 0.0, 0.0], 0.0, direction="positive")
    cls = sec.classify()
    assert cls.kind == "periodic" and cls.period == period


def test_transient_and_insufficient_data():
    # damped free oscillation on top of a forced response: the section spirals in
    t = np.arange(0, 120 * TP, TP / 32)
    decay = np.exp(-0.02 * t)
    x = np.cos(t) + 2.0 * decay * np.cos(np.sqrt(2) * t)
    v = -np.sin(t) - 2.0 * decay * np.sqrt(2) * np.sin(np.sqrt(2) * t)
    cls = stroboscopic_section(t, np.column_stack([x, v]), excitation_period=TP).classify()
    assert cls.kind == "transient" and cls.period == 1, cls.reasons
    few = stroboscopic_section(T[: 32 * 3], _synthetic("p1")[: 32 * 3],
                               excitation_period=TP).classify()
    assert few.kind == "insufficient_data" and few.confidence == 0.0
    # a cloud needs many points before it is called anything
    short = stroboscopic_section(_ueda().t[: 32 * 40], _ueda().y[: 32 * 40], excitation_period=TP)
    assert short.classify().kind == "insufficient_data"


def test_bad_input_and_json():
    with pytest.raises(AnalysisInputError, match="exactly one"):
        stroboscopic_section(T, _synthetic("p1"))
    with pytest.raises(AnalysisInputError, match="monotonic"):
        stroboscopic_section(T, _synthetic("p1"), np.sin(T))
    with pytest.raises(AnalysisInputError, match="reference_scale"):
        classify_section(np.ones((50, 2)))
    with pytest.raises(AnalysisInputError, match="direction"):
        hyperplane_section(T, _synthetic("p1"), [1, 0], direction="up")
    sec = stroboscopic_section(T, _synthetic("p2"), excitation_period=TP)
    json.dumps(sec.to_dict(), allow_nan=False)
    json.dumps(sec.classify().to_dict(), allow_nan=False)


def test_small_torus_around_a_periodic_orbit_is_quasi_periodic():
    # 5 % modulation at an incommensurate frequency: the period-1 point becomes a small circle
    w = np.sqrt(2.0) - 1.0
    x = np.column_stack([np.cos(T) + 0.05 * np.cos(w * T), -np.sin(T) - 0.05 * w * np.sin(w * T)])
    cls = stroboscopic_section(T, x, excitation_period=TP).classify()
    assert cls.group_spread[0] < 0.05                 # would pass as a noisy period-1 ...
    assert cls.kind == "quasi_periodic", cls.reasons  # ... but the residue class is a circle
    # the same spread made of noise stays periodic
    noisy = _noisy(_synthetic("p1"), 0.03)
    assert stroboscopic_section(T, noisy, excitation_period=TP).classify().kind == "periodic"


def test_slow_spiral_is_transient_not_quasi_periodic():
    # a lightly damped free response stroboscoped at an incommensurate period: a spiral that
    # looks like a closed curve at each turn
    t = np.arange(0, 400 * TP, TP / 32)
    w = np.sqrt(2.0) - 1.0
    d = np.exp(-0.0004 * t)
    x = np.column_stack([d * np.cos(w * t), -d * w * np.sin(w * t)])
    cls = stroboscopic_section(t, x, excitation_period=TP).classify()
    assert cls.kind == "transient", cls.reasons

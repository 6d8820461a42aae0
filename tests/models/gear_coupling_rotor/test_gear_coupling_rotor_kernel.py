"""The gear-coupling block kernel (gear_coupling_rotor.kernel.gc_rk4_block) against the oracles.

``GearCouplingRotor.advance`` integrates Brommundt (2004) eq. (1) with its compiled RK4 kernel
(state and stages in registers, built on the scalar equations and the shared RK4 step). It must
reproduce the generic array path on the independent array form of eq. (1) (``oracles``),
``rk4_block_capped(gc_rhs, gc_out, gc_hcap, ...)``, to round-off: the same capped step sequence
(step count) and the same 13 output channels, from the same settled state; its fixed-step mode
(used by ``benchmarks/bench_c_rk4.py``) must reproduce ``rk4_block(gc_rhs, gc_out, ...)``; and a
diverging integration must still stop at the same sample and raise ``DivergenceError``.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from oracles.gear_coupling_rotor import gc_hcap, gc_out, gc_rhs
from oracles.rk4 import rk4_block
from oracles.rk4_capped import rk4_block_capped
from rotor_twin.config import load_scenario
from rotor_twin.models.base import DivergenceError
from rotor_twin.models.gear_coupling_rotor import GearCouplingParams, GearCouplingRotor
from rotor_twin.models.gear_coupling_rotor.equations import N_OUT
from rotor_twin.models.gear_coupling_rotor.kernel import gc_rk4_block

CONFIG = Path(__file__).resolve().parents[3] / "config"
RTOL = 1e-9  # round-off: max |a - b| / max|a| per channel (the kernels are in fact bit-identical)


def _settled(name: str, blocks: int = 10):
    """Scenario model and its state after ``blocks`` blocks of 50 ms through advance()."""
    sc = load_scenario(CONFIG / f"{name}.yaml")
    model = sc.make_model()
    s = sc.speed.at(0.0, model.nominal_speed)
    y = model.initial_state()
    for k in range(blocks):
        model.advance(y, 0.05 * k, 500, 1e-4, s, s)
    return model, y, s


def _old_capped(model, y, dt, n, s0, s1, bound=1e12):
    Y = np.full((n, N_OUT), np.nan)
    good, steps = rk4_block_capped(gc_rhs, gc_out, gc_hcap, y, 0.0, dt, n, model.params.h_max,
                                   model.packed(), s0, s1, Y, bound)
    return good, steps, Y


def _new(model, y, dt, n, s0, s1, capped=True, h=None, bound=1e12):
    Y = np.full((n, N_OUT), np.nan)
    good, steps = gc_rk4_block(y, 0.0, dt, n, model.params.h_max if h is None else h,
                               model.packed(), s0, s1, Y, bound, capped)
    return good, steps, Y


def _max_rel(a: np.ndarray, b: np.ndarray) -> float:
    scale = np.maximum(np.max(np.abs(a), axis=0), 1e-300)
    return float(np.max(np.abs(a - b) / scale))


@pytest.mark.parametrize("name, ramp", [("gear_coupling_lock_4_5", 1.0),
                                        ("gear_coupling_torus", 1.0),
                                        ("gear_coupling_lock_4_5", 1.03)])
def test_capped_kernel_reproduces_rk4_block_capped(name: str, ramp: float) -> None:
    model, y0, s = _settled(name)
    n, dt = 2000, 1e-4  # 0.2 s, 2000 output samples at 10 kHz
    ya, yb = y0.copy(), y0.copy()
    ga, sa, Ya = _old_capped(model, ya, dt, n, s, ramp * s)
    gb, sb, Yb = _new(model, yb, dt, n, s, ramp * s)
    assert ga == gb == n
    assert sb == sa  # the same step sequence ...
    if name == "gear_coupling_lock_4_5":
        assert sa > 4 * n + 100  # ... including the cap (the Sect. 4 orbits touch sticking)
    assert _max_rel(Ya, Yb) < RTOL
    assert np.max(np.abs(ya - yb) / np.maximum(np.abs(ya), 1e-300)) < RTOL
    assert np.all(np.isfinite(Yb))


@pytest.mark.parametrize("kw", [dict(h_max=1e-3, Omega=2.0e4),  # the cap binds on most steps
                                dict(h_max=1e-4, h_cap=2.7, e_U=32e-6),
                                dict(h_max=1e-3, h_cap=0.15)])  # v_safe = inf: cap every step
def test_capped_kernel_reproduces_the_old_path_for_other_step_settings(kw: dict) -> None:
    model = GearCouplingRotor(GearCouplingParams(**kw))
    s = model.params.Omega
    y0 = model.initial_state()
    ya, yb = y0.copy(), y0.copy()
    ga, sa, Ya = _old_capped(model, ya, 1e-4, 1000, s, s)
    gb, sb, Yb = _new(model, yb, 1e-4, 1000, s, s)
    assert ga == gb == 1000 and sb == sa
    assert _max_rel(Ya, Yb) < RTOL


def test_advance_is_the_new_kernel_and_matches_the_old_path() -> None:
    model, y0, s = _settled("gear_coupling_lock_4_5")
    ya = y0.copy()
    _, steps_old, Ya = _old_capped(model, ya, 1e-4, 500, s, s)
    yb = y0.copy()
    blk = model.advance(yb, 0.5, 500, 1e-4, s, s)
    assert model.last_steps == steps_old
    assert _max_rel(Ya, blk.y) < RTOL
    assert np.max(np.abs(ya - yb) / np.maximum(np.abs(ya), 1e-300)) < RTOL
    assert blk.t[0] == pytest.approx(0.5001) and blk.t[-1] == pytest.approx(0.55)


@pytest.mark.parametrize("ramp", [1.0, 1.05])
def test_fixed_step_mode_reproduces_rk4_block(ramp: float) -> None:
    model, y0, s = _settled("gear_coupling_limit_cycle")
    n, dt = 1000, 1e-4
    Ya = np.full((n, N_OUT), np.nan)
    ya = y0.copy()
    ga = rk4_block(gc_rhs, gc_out, ya, 0.0, dt, n, 4, model.packed(), s, ramp * s, Ya, 1e12)
    yb = y0.copy()
    gb, steps, Yb = _new(model, yb, dt, n, s, ramp * s, capped=False, h=dt / 4)
    assert ga == gb == n
    assert steps == 4 * n
    assert _max_rel(Ya, Yb) < RTOL
    # a step that does not divide dt: ceil(dt/h_max) equal steps per sample
    gc, steps, _ = _new(model, y0.copy(), dt, 10, s, s, capped=False, h=0.3 * dt)
    assert gc == 10 and steps == 40


def test_blow_up_stops_at_the_same_sample_in_both_kernels() -> None:
    model, y0, s = _settled("gear_coupling_lock_4_5")
    h = 5e-3  # fixed step far beyond RK4's stability limit: the state blows up
    n = 200
    Ya = np.full((n, N_OUT), np.nan)
    ga = rk4_block(gc_rhs, gc_out, y0.copy(), 0.0, h, n, 1, model.packed(), s, s, Ya, 1e12)
    gb, _, Yb = _new(model, y0.copy(), h, n, s, s, capped=False, h=h)
    assert 0 < ga < n and gb == ga
    assert np.array_equal(Ya[:ga], Yb[:gb])


def test_bound_and_non_finite_state_stop_both_capped_kernels() -> None:
    model = GearCouplingRotor(GearCouplingParams(e_U=0.0))
    P = model.params
    y0 = model.initial_state()
    # the bound applies to every state; the shaft angle Φ = Ω t passes 50 rad at t = 49 ms
    n, dt, bound = 1000, 1e-4, 50.0
    ga, _, _ = _old_capped(model, y0.copy(), dt, n, P.Omega, P.Omega, bound)
    gb, _, Yb = _new(model, y0.copy(), dt, n, P.Omega, P.Omega, bound=bound)
    assert gb == ga == int(bound / P.Omega / dt)
    assert np.all(Yb[:gb, 9] <= bound) and np.all(np.isnan(Yb[gb:]))
    bad = y0.copy()
    bad[2] = math.nan
    assert _old_capped(model, bad.copy(), dt, 10, P.Omega, P.Omega)[0] == 0
    assert _new(model, bad.copy(), dt, 10, P.Omega, P.Omega)[0] == 0


def test_advance_raises_divergence_error_never_nan() -> None:
    model = GearCouplingRotor(GearCouplingParams(e_U=0.0, x_max=2e-5))  # below the cycle
    P = model.params
    y = model.initial_state()
    with pytest.raises(DivergenceError, match="x_max"):
        for k in range(20):
            model.advance(y, 0.05 * k, 500, 1e-4, P.Omega, P.Omega)
    assert np.all(np.isfinite(y))
    bad = model.initial_state()
    bad[3] = math.inf
    keep = bad.copy()
    with pytest.raises(DivergenceError, match="non-finite"):
        model.advance(bad, 0.0, 100, 1e-4, P.Omega, P.Omega)
    assert np.array_equal(bad, keep)  # the caller's state is left as it was

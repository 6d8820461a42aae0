"""The spiral bevel model's scalar-state block kernel reproduces the generic switched RK4 kernel.

``SpiralBevel.advance`` runs ``rotor_twin.models.spiral_bevel.kernel`` (state and RK stages in
registers, rhs inlined, guards evaluating only the tables a region needs). It must be the same
numerical method as the generic array integrator ``oracles.switched_rk4.switched_block`` with
the model's rhs, guards and outputs: same steps, same located dead-zone edges, same outputs to
round-off. Each
case compares the two from the same state on runs with drive-flank, separated and (with a
velocity kick) back-flank episodes, on a speed ramp (so the speed interpolation inside the step
and the event path are exercised), and checks that events really happened.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Literal

import numpy as np
import pytest

from oracles.spiral_bevel import use_generic_kernels
from rotor_twin.config import load_scenario
from rotor_twin.models.base import Block
from rotor_twin.models.spiral_bevel import SpiralBevel, SpiralBevelParams

Variant = Literal["sdof", "chain"]
CONFIG = Path(__file__).resolve().parents[3] / "config"


def _both(m: SpiralBevel, y0: np.ndarray, n: int, dt: float, sp0: float, sp1: float):
    w = m.params.omega_n
    s0, s1 = m.nd_speed(sp0), m.nd_speed(sp1)
    sub = max(1, math.ceil(w * dt / m._h_max(max(s0, s1)) - 1e-9))
    ya, yb = y0.copy(), y0.copy()
    g = use_generic_kernels(SpiralBevel(m.params))
    A = Block(t=np.empty(n), y=g._run(ya, 0.0, n, dt, s0, s1, sub, False))
    B = Block(t=np.empty(n), y=m._run(yb, 0.0, n, dt, s0, s1, sub, False))
    return A, B, ya, yb


def _maxrel(a: np.ndarray, b: np.ndarray) -> float:
    """Largest difference per channel relative to that channel's range (angles: their size)."""
    scale = np.maximum(np.max(np.abs(a), axis=0), 1e-300)
    return float(np.max(np.abs(a - b) / scale))


@pytest.mark.parametrize("variant", ["chain", "sdof"])
@pytest.mark.parametrize("gte", [0.2, 0.0])
def test_scalar_kernel_matches_generic_kernel(variant: Variant, gte: float) -> None:
    m = SpiralBevel(SpiralBevelParams(variant=variant, gte_scale=gte))
    y0 = m.equilibrium()
    y0[1 if variant == "sdof" else 3] -= 4.0   # kick: slam into the back flank, then rattle
    sp0, sp1 = m.speed_for_ratio(1.0), m.speed_for_ratio(0.9)
    A, B, ya, yb = _both(m, y0, 600, 2e-5, sp0, sp1)
    i_c = m.channel_index("contact")
    c = A.y[:, i_c]
    assert np.any(c == 1) and np.any(c == 0) and np.any(c == -1)   # all three regions visited
    assert np.count_nonzero(np.diff(c)) >= 20                       # many located edges
    np.testing.assert_array_equal(A.y[:, i_c], B.y[:, i_c])         # same region every sample
    assert _maxrel(A.y, B.y) < 1e-9
    assert np.max(np.abs(ya - yb) / np.maximum(np.abs(ya), 1.0)) < 1e-9


def test_scalar_kernel_matches_generic_on_the_chaotic_scenario() -> None:
    """Short span (the attractor is chaotic: differences would grow) at the benchmark's rate."""
    sc = load_scenario(CONFIG / "spiral_bevel_chaotic.yaml")
    m = sc.make_model()
    sp = m.speed_for_ratio(1.125)
    y = m.equilibrium()
    m.advance(y, 0.0, 2000, 1e-4, sp, sp)                      # onto the contact-loss orbit
    A, B, ya, yb = _both(m, y, 400, 1e-4, sp, sp)
    c = A.y[:, m.channel_index("contact")]
    assert np.count_nonzero(np.diff(c)) >= 50
    assert _maxrel(A.y, B.y) < 1e-9
    assert np.max(np.abs(ya - yb) / np.maximum(np.abs(ya), 1.0)) < 1e-9


@pytest.mark.parametrize("variant", ["chain", "sdof"])
@pytest.mark.parametrize("gte", [0.2, 0.0])
def test_scalar_benettin_matches_generic_benettin(variant: Variant, gte: float) -> None:
    """Benettin on the state + tangent: the same exponent from the model's kernel and the generic.
    """
    m = SpiralBevel(SpiralBevelParams(variant=variant, gte_scale=gte))
    sp = m.speed_for_ratio(1.0)
    y = m.equilibrium()
    y[1 if variant == "sdof" else 3] -= 4.0   # back-flank impact, then contact loss every cycle
    c = m.advance(y.copy(), 0.0, 400, 2e-5, sp, sp).y[:, m.channel_index("contact")]
    assert np.any(c == -1) and np.count_nonzero(np.diff(c)) >= 20
    a = use_generic_kernels(SpiralBevel(m.params)).lyapunov(y, 0.0, 0.01, sp)
    b = m.lyapunov(y, 0.0, 0.01, sp)
    assert math.isfinite(a) and a != 0.0
    assert abs(a - b) <= 1e-9 * abs(a)

"""The gear pair's scalar-state RKB5 kernels reproduce the generic array event integrator.

``GearPair.advance`` integrates with ``kernel.rkb5_block``, the dimensionless strobe study with
``kernel.rkb5_block_exact_phase`` (state, stages and contact regions in scalar tuples, built on
the blocks of ``rotor_twin.integrate.events``, cached compilation). The oracle is the generic
array integrator ``oracles.rkb5_events.rkb5_event_block(gp_rhs, gp_out, ..., locate=True)`` on
the array adapters of ``equations``. From the same state both must give the
same outputs to round-off and the same number of located clearance-edge crossings: on every
scenario (the chaotic ones over a short span: round-off grows there), along a speed ramp (where
the kernel is the generic arithmetic exactly), with the load fluctuation F_o switched on and
without clearances; a non-finite state must stop both at the same sample. At constant speed the
kernel rotates the STE phase between the RKB5 nodes instead of calling sin() per stage, the only
difference (round-off: < 1e-10 over 3000 samples of the periodic scenarios).
``first_exit`` (edge crossing on the Hermite cubic, rewritten without a heap array) is
checked against the array version it replaced.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from oracles.gear_pair import BOUND as _BOUND
from oracles.gear_pair import POS_A as _POS
from oracles.gear_pair import VEL_A as _VEL
from oracles.gear_pair import edges, gp_out, gp_rhs
from oracles.rkb5_events import rkb5_event_block
from rotor_twin.config import load_scenario
from rotor_twin.integrate.events import first_exit
from rotor_twin.models.base import DivergenceError
from rotor_twin.models.gear_pair import GearPair, GearPairParams
from rotor_twin.models.gear_pair.equations import N_OUT
from rotor_twin.models.gear_pair.kernel import rkb5_block, rkb5_block_exact_phase
from rotor_twin.models.gear_pair.studies import strobe_dimensionless

CONFIG = Path(__file__).resolve().parents[3] / "config"
SCENARIOS = sorted(p.stem for p in CONFIG.glob("gear_pair_*.yaml"))


def _both(m: GearPair, y0: np.ndarray, n: int, dt: float, w0: float, w1: float,
          t0: float = 0.0, sub: int | None = None):
    """[(good, events, Y, end state)] of the generic and of the model kernel (dimensionless)."""
    if sub is None:
        sub = m.substeps(dt / m.params.omega_n, m.omega_to_speed(max(abs(w0), abs(w1))))
    res = []
    for new in (False, True):
        y = y0.copy()
        Y = np.full((n, N_OUT), np.nan)
        if new:
            good, ev = rkb5_block(y, dt, n, sub, m.packed(), w0, w1, Y)
        else:
            good, ev = rkb5_event_block(gp_rhs, gp_out, y, _POS, _VEL, *edges(m), t0, dt, n,
                                        sub, m.packed(), w0, w1, Y, _BOUND, True)
        res.append((good, ev, Y, y))
    return res


def _assert_same(res, rtol: float = 1e-10) -> None:
    (ga, ea, Ya, ya), (gb, eb, Yb, yb) = res
    assert (ga, ea) == (gb, eb)
    scale = np.max(np.abs(Ya[:ga]), axis=0) + 1e-300
    assert np.max(np.abs(Ya[:ga] - Yb[:gb]) / scale) < rtol
    if ga == Ya.shape[0]:
        assert np.max(np.abs(ya - yb) / (np.abs(ya) + 1.0)) < rtol


@pytest.mark.parametrize("name", SCENARIOS)
def test_kernel_equals_generic_event_rkb5_on_every_scenario(name):
    m = load_scenario(CONFIG / f"{name}.yaml").make_model()
    w = m.params.omega_i
    y = m.initial_state()
    strobe_dimensionless(m, y, w, 200)  # past the transient
    dt = 1e-4 * m.params.omega_n  # 10 kHz output
    n = 100 if "chaos" in name else 3000  # chaotic: a short span (round-off grows there)
    res = _both(m, y, n, dt, w, w, t0=3.0)
    assert res[0][0] == n
    if name != "gear_pair_period1":
        assert res[0][1] > 0  # the span does cross clearance edges
    _assert_same(res, rtol=1e-9 if "chaos" in name else 1e-10)


def test_kernel_without_rotation_is_the_generic_arithmetic_over_a_chaotic_second():
    """rkb5_block_exact_phase (used by the strobe study): the generic numbers to the last bit;
    on the chaotic scenario over 1 s (thousands of edge crossings) any round-off difference
    would grow to O(1)."""
    m = load_scenario(CONFIG / "gear_pair_chaos.yaml").make_model()
    w = m.params.omega_i
    y = m.initial_state()
    strobe_dimensionless(m, y, w, 200)
    dt = 1e-4 * m.params.omega_n
    sub = m.substeps(1e-4, m.omega_to_speed(w))
    ya, yb = y.copy(), y.copy()
    Ya, Yb = np.empty((10000, N_OUT)), np.empty((10000, N_OUT))
    ra = rkb5_event_block(gp_rhs, gp_out, ya, _POS, _VEL, *edges(m), 0.0, dt, 10000, sub,
                          m.packed(), w, w, Ya, _BOUND, True)
    rb = rkb5_block_exact_phase(yb, dt, 10000, sub, m.packed(), w, w, Yb)
    assert ra == rb and ra[1] > 1000
    assert np.max(np.abs(Ya - Yb) / (np.max(np.abs(Ya), axis=0) + 1e-300)) < 1e-13


def test_kernel_equals_generic_along_a_speed_ramp_with_load_fluctuation():
    m = GearPair(GearPairParams(F_Ro=0.02, F_d=0.02, F_p=0.02, F_o=0.02, psi_o=0.3, psi_i=0.1))
    y = m.initial_state()
    strobe_dimensionless(m, y, 1.0, 100)
    res = _both(m, y, 800, 0.5, 0.9, 1.2)
    assert res[0][0] == 800 and res[0][1] > 10
    _assert_same(res, rtol=1e-13)  # a ramp: the generic arithmetic, to the last bits
    # the mesh phase integrates the ramp: φ(end) - φ(0) = mean ω × span
    phi = res[1][2][:, 17]
    assert abs(phi[-1] - y[6] - 0.5 * (0.9 + 1.2) * 800 * 0.5) < 1e-9 * phi[-1]


def test_kernel_equals_generic_without_clearances():
    m = GearPair(GearPairParams(beta_d=0.0, beta_p=0.0, beta_r=0.0))
    res = _both(m, m.initial_state(), 500, 0.3, 0.8675, 0.8675)
    assert res[0][0] == 500
    _assert_same(res)


def test_kernel_stops_at_the_same_sample_on_a_non_finite_state():
    m = GearPair()
    y = m.initial_state()
    y[4] = np.inf
    (ga, _, _, _), (gb, _, _, yb) = _both(m, y, 20, 0.5, 1.0, 1.0)
    assert ga == gb == 0
    assert not np.all(np.isfinite(yb))
    with pytest.raises(DivergenceError):
        m.advance(y, 0.0, 10, 1e-4, 100.0, 100.0)


def test_advance_and_strobe_study_equal_the_generic_path():
    m = GearPair(GearPairParams(F_Ro=0.02, F_d=0.02, F_p=0.02))
    w = 1.1
    # the strobe study: one generic block per excitation period (regions re-read at each period
    # start), bit for bit (the strobe study does not rotate the phase)
    ya = m.initial_state()
    yg = ya.copy()
    P = strobe_dimensionless(m, ya, w, 40, n_per=8, substeps=4)
    Y = np.empty((8, N_OUT))
    for k in range(40):
        assert rkb5_event_block(gp_rhs, gp_out, yg, _POS, _VEL, *edges(m), 0.0,
                                2 * math.pi / w / 8, 8, 4, m.packed(), w, w, Y, _BOUND,
                                True)[0] == 8
        assert np.max(np.abs(P[k] - yg) / (np.abs(yg) + 1.0)) < 1e-13  # no rotation
    # advance: SI in and out, the generic kernel on the dimensionless time
    speed = m.omega_to_speed(w)
    dt = m.strobe_period(speed) / 8
    y = ya.copy()
    blk = m.advance(y, 0.5, 320, dt, speed, speed)
    wn = m.params.omega_n
    (_, _, Yg, yend), _ = _both(m, ya, 320, dt * wn, w, w, t0=0.5 * wn,
                                sub=m.substeps(dt, speed))
    assert np.max(np.abs(blk.y - Yg) / (np.max(np.abs(Yg), axis=0) + 1e-300)) < 1e-10
    assert np.max(np.abs(y - yend) / (np.abs(yend) + 1.0)) < 1e-10


def _first_exit_reference(x0, d0, x1, d1, level, sgn):
    """The array version of ``first_exit`` before the scalar rewrite (pure Python)."""
    def herm(th):
        t2 = th * th
        t3 = t2 * th
        return ((2.0 * t3 - 3.0 * t2 + 1.0) * x0 + (t3 - 2.0 * t2 + th) * d0
                + (-2.0 * t3 + 3.0 * t2) * x1 + (t3 - t2) * d1)
    a = 6.0 * x0 + 3.0 * d0 - 6.0 * x1 + 3.0 * d1
    b = -6.0 * x0 - 4.0 * d0 + 6.0 * x1 - 2.0 * d1
    c = d0
    cr = [0.0]
    if abs(a) > 1e-300:
        disc = b * b - 4.0 * a * c
        if disc > 0.0:
            sq = math.sqrt(disc)
            r1, r2 = sorted(((-b - sq) / (2.0 * a), (-b + sq) / (2.0 * a)))
            cr += [r for r in (r1, r2) if 0.0 < r < 1.0]
    elif abs(b) > 1e-300:
        r1 = -c / b
        if 0.0 < r1 < 1.0:
            cr.append(r1)
    cr.append(1.0)
    for i in range(len(cr) - 1):
        ta, tb = cr[i], cr[i + 1]
        ga = sgn * (herm(ta) - level)
        gb = sgn * (herm(tb) - level)
        if ga > 0.0:
            if i == 0:
                if sgn * d0 > 0.0 or gb > ga:
                    return 0.0
                continue
            return ta
        if gb > 0.0:
            for _ in range(60):
                tm = 0.5 * (ta + tb)
                if sgn * (herm(tm) - level) > 0.0:
                    tb = tm
                else:
                    ta = tm
                if tb - ta < 1e-15:
                    break
            return tb
    return -1.0


def test_first_exit_scalar_rewrite_equals_the_array_algorithm():
    rng = np.random.default_rng(7)
    hits = 0
    for _ in range(3000):
        x0, x1 = rng.uniform(-1.5, 1.5, 2)
        d0, d1 = rng.normal(0.0, 1.0, 2)
        for level, sgn in ((1.0, 1.0), (-1.0, -1.0), (1.0, -1.0), (-1.0, 1.0)):
            ref = _first_exit_reference(x0, d0, x1, d1, level, sgn)
            assert first_exit(x0, d0, x1, d1, level, sgn) == ref
            hits += 0.0 < ref < 1.0
    assert hits > 1000  # interior crossings (the bisection branch) were exercised

"""The simulator core: keyphasor events at block seams, speed ramps, settle time, divergence."""
from __future__ import annotations

import numpy as np
import pytest

from rotor_twin.config import parse_scenario
from rotor_twin.simulation import Simulation, keyphasor_events, keyphasor_events_all

SCEN = """
scenario: {name: t}
model: {name: gear_coupling_rotor, params: {e_U: 32.0e-6, m_a: 1.0}}
speed: {profile: ramp, start: 900.0, end: 1100.0, t_start: 0.2, t_end: 1.2}
simulation: {sample_rate: 5000.0, block_duration: 0.013, settle_time: 0.2}
"""


def test_keyphasor_events_interpolate_and_neither_lose_nor_double_at_seams():
    t = np.linspace(0.0, 1.0, 1001)
    a = 2 * np.pi * 7.3 * t
    whole = keyphasor_events(-1e-3, -2 * np.pi * 7.3e-3, t, a)
    parts = np.concatenate([keyphasor_events(t[i - 1] if i else -1e-3,
                                             a[i - 1] if i else -2 * np.pi * 7.3e-3,
                                             t[i:i + 97], a[i:i + 97]) for i in range(0, 1001, 97)])
    np.testing.assert_allclose(whole, np.arange(0, 8) / 7.3, atol=1e-12)
    np.testing.assert_allclose(parts, whole, atol=1e-12)


def test_keyphasor_events_backwards_and_several_pulses_per_sample():
    # reverse rotation and an angle that passes several multiples of 2π between two samples
    t = np.array([0.1, 0.2, 0.3])
    a = 2 * np.pi * np.array([1.5, 0.5, 3.5])
    ev = keyphasor_events(0.0, 2 * np.pi * 0.5, t, a)
    # 0.5 -> 1.5 (k=1 at t=0.05), 1.5 -> 0.5 (k=1 at t=0.15), 0.5 -> 3.5 (k=1, 2, 3)
    np.testing.assert_allclose(ev, [0.05, 0.15, 0.2 + 0.1 * 0.5 / 3, 0.2 + 0.1 * 1.5 / 3,
                                    0.2 + 0.1 * 2.5 / 3], atol=1e-12)


def test_keyphasor_events_of_all_shafts_at_once_equal_shaft_by_shaft():
    # three shafts at different speeds (one turning backwards for a while, one passing two
    # pulses in a sample): the one-call version gives the per-shaft times bit for bit, in
    # time order with ties in shaft order
    rng = np.random.default_rng(3)
    t = 1e-3 * np.arange(1, 401)
    A = np.column_stack([2 * np.pi * 37.0 * t + 0.3,
                         2 * np.pi * (11.0 * t - 3.0 * np.maximum(0.0, t - 0.2) ** 2 * 50),
                         2 * np.pi * 600.0 * t * (1 + 0.5 * (t > 0.3)),
                         2 * np.pi * 37.0 * t + 0.3])  # a twin of column 0: equal times
    A += 1e-9 * rng.standard_normal(A.shape) * [[1, 1, 1, 0]]
    assert (np.diff(A[:, 1]) < 0).any() and (np.diff(np.floor(A[:, 2] / 2 / np.pi)) > 1).any()
    fast = np.column_stack([A[:, 0], 2 * np.pi * 11.0 * t, 2 * np.pi * 870.0 * t, A[:, 3]])
    for B in (A, fast, fast[:, :2]):  # the general path; the compiled one (its output grown)
        a0 = B[0] - (B[1] - B[0])
        te, which = keyphasor_events_all(0.0, a0, t, B)
        expect = [(float(x), j) for j in range(B.shape[1])
                  for x in keyphasor_events(0.0, a0[j], t, B[:, j])]
        expect.sort(key=lambda e: e[0])  # stable: ties stay in shaft order
        assert len(expect) > 10 and set(which.tolist()) == set(range(B.shape[1]))
        assert [(float(x), int(w)) for x, w in zip(te, which)] == expect


def test_ramp_speed_phase_and_keyphasor_follow_the_profile():
    sc = parse_scenario(SCEN)
    sim = Simulation(sc)
    blocks = list(sim.blocks(1.5))
    t = np.concatenate([b.t for b in blocks])
    y = np.concatenate([b.y for b in blocks])
    names = [c.name for c in sim.model.channels]
    om = y[:, names.index("Omega_rotor")]
    expect = np.interp(t, [0.2, 1.2], [900.0, 1100.0])
    # exact at the samples, corners included (the profile is split at its corners)
    np.testing.assert_allclose(om, expect, rtol=1e-9, atol=0.05)
    th = y[:, names.index("theta_rotor")]
    # the angle is the integral of the speed (continuous across the ramp's corners)
    np.testing.assert_allclose(np.diff(th), 0.5 * (om[1:] + om[:-1]) / 5000.0, rtol=1e-6)
    ev = np.array([e[1] for b in blocks for e in b.events])
    # events are where the angle passes multiples of 2π
    np.testing.assert_allclose(np.interp(ev, t, th) / (2 * np.pi),
                               np.round(np.interp(ev, t, th) / (2 * np.pi)), atol=1e-3)
    assert t[0] == pytest.approx(1 / 5000.0) and t[-1] == pytest.approx(1.5)
    assert sim.samples_out == 7500


def test_initial_state_of_wrong_length_is_a_config_error():
    from rotor_twin.errors import ConfigError

    sc = parse_scenario(SCEN.replace("settle_time: 0.2}",
                                     "settle_time: 0.2, initial_state: [0.0, 1.0]}"))
    with pytest.raises(ConfigError, match="simulation.initial_state: needs"):
        Simulation(sc)

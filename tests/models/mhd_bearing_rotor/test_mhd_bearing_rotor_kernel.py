"""The MHD rotor's compiled kernels reproduce the array-form RK4 and Benettin oracles.

``MHDBearingRotor.advance`` integrates with ``kernel.mhd_rk4_block`` (the shared tuple-state
RK4 step on ``equations.rhs``, cached compilation). The array-form oracle
``rk4_block(mhd_rhs, mhd_out, ...)`` of ``tests/oracles/rk4.py`` must give the same outputs from
the same state to round-off (the kernel rotates the excitation phase instead of calling sin() per
stage; the rest is the same arithmetic), for every formulation, at constant speed and along a
speed ramp, and fail at the same sample when the journal reaches the sleeve. The Benettin kernel
``kernel.mhd_benettin`` must give the array-form ``benettin(mhd_rhs, mhd_jac, ...)`` bit for bit,
and ``stroboscopic`` the base protocol (``advance`` one period at a time) bit for bit.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from oracles.mhd_bearing_rotor import mhd_out
from oracles.rk4 import benettin, rk4_block
from rotor_twin.config import load_scenario
from rotor_twin.models.base import DivergenceError, DrivetrainModel
from rotor_twin.models.mhd_bearing_rotor import MHDBearingRotor, MHDBearingRotorParams
from rotor_twin.models.mhd_bearing_rotor.equations import mhd_jac, mhd_rhs
from rotor_twin.models.mhd_bearing_rotor.kernel import mhd_benettin, mhd_rk4_block

CONFIG = Path(__file__).resolve().parents[3] / "config"


def _both(m: MHDBearingRotor, state: np.ndarray, n: int, dt: float, s0: float, s1: float,
          t0: float = 0.0):
    """(good, Y, end state) of the generic and of the model kernel from copies of ``state``."""
    sub = m.substeps(dt, s0, s1)
    res = []
    for new in (False, True):
        y = state.copy()
        Y = np.full((n, len(m.channels)), np.nan)
        if new:
            good = mhd_rk4_block(y, t0, dt, n, sub, m.packed(), s0, s1, Y)
        else:
            good = rk4_block(mhd_rhs, mhd_out, y, t0, dt, n, sub, m.packed(), s0, s1, Y, np.inf)
        res.append((good, Y, y))
    return res


def _assert_same(a, b, rtol: float = 1e-10) -> None:
    (ga, Ya, ya), (gb, Yb, yb) = a, b
    assert ga == gb
    scale = np.max(np.abs(Ya[:ga]), axis=0) + 1e-300
    assert np.max(np.abs(Ya[:ga] - Yb[:gb]) / scale) < rtol
    if ga == Ya.shape[0]:
        assert np.max(np.abs(ya - yb) / (np.abs(ya) + 1.0)) < rtol


@pytest.mark.parametrize("scenario", ["mhd_bearing_rotor_periodic", "mhd_bearing_rotor_saturation"])
def test_kernel_equals_generic_rk4_on_the_scenarios(scenario):
    sc = load_scenario(CONFIG / f"{scenario}.yaml")
    m = sc.make_model()
    s = m.nominal_speed
    st = m.initial_state()
    # settle with the generic path, then compare 600 samples at 10 kHz from the settled state
    rk4_block(mhd_rhs, mhd_out, st, 0.0, 1e-4, 5000, m.substeps(1e-4, s, s), m.packed(), s, s,
              np.empty((5000, len(m.channels))), np.inf)
    a, b = _both(m, st, 600, 1e-4, s, s, t0=0.5)
    assert a[0] == 600
    _assert_same(a, b)


def test_kernel_equals_generic_rk4_for_the_chaotic_scenario_over_a_short_span():
    m = load_scenario(CONFIG / "mhd_bearing_rotor_chaotic.yaml").make_model()
    s = m.nominal_speed
    a, b = _both(m, m.initial_state(), 300, 1e-4, s, s)
    _assert_same(a, b)


@pytest.mark.parametrize("kw", [dict(material="soft"), dict(material="rigid", n_BW=1.7),
                                dict(material="soft", squeeze_law="full_film",
                                     tangential_squeeze=True)])
def test_kernel_equals_generic_rk4_along_a_speed_ramp(kw):
    m = MHDBearingRotor(MHDBearingRotorParams(**kw))
    s = m.nominal_speed
    a, b = _both(m, m.initial_state(), 400, 2e-4, 0.8 * s, 1.1 * s, t0=0.3)
    assert a[0] == 400
    _assert_same(a, b)
    # the rotor angle channel really integrates the ramp: mean speed 0.95 s over the block
    i = m.channel_index("theta_rotor")
    th = a[1][:, i]
    assert abs((th[-1] - th[0]) / (399 * 2e-4) - 0.95 * s) < 1e-3 * s


def test_kernel_stops_at_the_same_sample_on_contact_and_advance_raises():
    m = MHDBearingRotor(MHDBearingRotorParams(Q=1.5))  # reaches the sleeve in ~2 periods
    s = m.nominal_speed
    a, b = _both(m, m.initial_state(), 2000, 1e-4, s, s)
    assert a[0] < 2000
    _assert_same(a, b)
    with pytest.raises(DivergenceError, match="rho_max"):
        m.advance(m.initial_state(), 0.0, 2000, 1e-4, s, s)


def test_advance_uses_the_kernel_and_matches_the_generic_path():
    m = MHDBearingRotor()
    s = m.nominal_speed
    st = m.initial_state()
    blk = m.advance(st.copy(), 0.0, 300, 1e-4, s, s)
    (_, Ya, _), _ = _both(m, st, 300, 1e-4, s, s)
    assert np.all(np.isfinite(blk.y))
    assert np.max(np.abs(blk.y - Ya) / (np.max(np.abs(Ya), axis=0) + 1e-300)) < 1e-10


def test_kernel_stays_at_round_off_of_the_generic_path_over_two_seconds_periodic():
    """The excitation phase is rotated, not re-evaluated: the drift stays at round-off."""
    m = load_scenario(CONFIG / "mhd_bearing_rotor_periodic.yaml").make_model()
    s = m.nominal_speed
    a, b = _both(m, m.initial_state(), 20000, 1e-4, s, s)
    assert a[0] == 20000
    _assert_same(a, b, rtol=1e-10)


VARIANTS = [dict(material="rigid"), dict(material="soft"),
            dict(material="rigid", n_BW=1.7, squeeze_law="full_film", tangential_squeeze=True),
            dict(formulation="quadratic", material="soft", Q=0.01, Omega=20.0)]


@pytest.mark.parametrize("kw", VARIANTS)
def test_benettin_kernel_equals_the_array_benettin_bit_for_bit(kw):
    m = MHDBearingRotor(MHDBearingRotorParams(**kw))
    s = 1.05 * m.nominal_speed
    n = m.n_state
    v0 = np.zeros(n)
    v0[: n - 2] = np.linspace(1.0, 0.5, n - 2)
    v0[2:4] *= m.params.omega
    h = m.params.h_max / s
    ya, yb = m.initial_state(), m.initial_state()
    lam_a, ok_a = benettin(mhd_rhs, mhd_jac, ya, 0.0, h, 3000, 7, m.packed(), s, v0)
    lam_b, ok_b = mhd_benettin(yb, h, 3000, 7, m.packed(), s, v0)
    assert ok_a and ok_b
    assert lam_a == lam_b
    assert np.array_equal(ya, yb)


@pytest.mark.parametrize("kw", VARIANTS)
def test_stroboscopic_equals_the_base_protocol_bit_for_bit(kw):
    m = MHDBearingRotor(MHDBearingRotorParams(**kw))
    s = m.nominal_speed
    a, b = m.initial_state(), m.initial_state()
    Xa = DrivetrainModel.stroboscopic(m, a, s, 12, t0=0.3)
    Xb = m.stroboscopic(b, s, 12, t0=0.3)
    assert Xb.shape == (12, m.n_state)
    assert np.array_equal(Xa, Xb) and np.array_equal(a, b)
    assert np.array_equal(Xb[-1], b)


def test_stroboscopic_raises_on_contact():
    m = MHDBearingRotor(MHDBearingRotorParams(Q=1.5))
    with pytest.raises(DivergenceError, match="rho_max"):
        m.stroboscopic(m.initial_state(), m.nominal_speed, 50)

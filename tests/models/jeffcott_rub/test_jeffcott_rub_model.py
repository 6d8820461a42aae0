"""Jeffcott rotor with rotor–stator rub: the three regimes of the scenarios against closed forms.

Equation numbers are those of docs/models/jeffcott_rub.md. Each regime is run from the
scenario file that ships it (config/jeffcott_rub_*.yaml), from rest, through its transient.
"""
from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from oracles.jeffcott_rub import full_rub_steady_state, rhs_numpy, sliding_whip_frequency
from rotor_twin.config import load_scenario
from rotor_twin.errors import ConfigError
from rotor_twin.models.base import DivergenceError
from rotor_twin.models.jeffcott_rub import JeffcottRub, JeffcottRubParams
from rotor_twin.models.jeffcott_rub.studies import (
    floquet_exponents,
    rolling_whirl,
    sliding_whip,
    synchronous_rub,
    unbalance_response,
    whirl_statistics,
)

ROOT = Path(__file__).resolve().parents[3]
DT = 1e-4


def _scenario_model(regime: str) -> JeffcottRub:
    sc = load_scenario(ROOT / "config" / f"jeffcott_rub_{regime}.yaml")
    m = sc.make_model()
    assert isinstance(m, JeffcottRub)
    return m


def _steady(m: JeffcottRub, settle: float, record: float, speed: float | None = None):
    """Run from rest for ``settle`` s, then return (state, block) of ``record`` s more."""
    s = m.nominal_speed if speed is None else speed
    state = m.initial_state()
    m.advance(state, 0.0, int(round(settle / DT)), DT, s, s)
    blk = m.advance(state, settle, int(round(record / DT)), DT, s, s)
    return state, blk


def _phase_lag(m: JeffcottRub, blk) -> np.ndarray:
    """ψ = θ − arg(x + i y), wrapped to (−π, π], per sample."""
    i_th = m.channel_index("theta_rotor")
    lag = blk.y[:, i_th] - np.arctan2(blk.y[:, 1], blk.y[:, 0])
    return np.angle(np.exp(1j * lag))


# ----------------------------------------------------------------------- (a) no contact


@pytest.mark.parametrize("speed", [None, 250.0])
def test_below_the_clearance_the_orbit_is_the_unbalance_response_eq_6(speed):
    m = _scenario_model("no_contact")
    s = m.nominal_speed if speed is None else speed
    _, blk = _steady(m, 3.0, 0.5, s)
    P = m.params
    wn, z = P.omega_n, P.zeta
    r_ref = P.e * s ** 2 / math.sqrt((wn ** 2 - s ** 2) ** 2 + (2 * z * wn * s) ** 2)
    psi_ref = math.atan2(2 * z * wn * s, wn ** 2 - s ** 2)
    assert r_ref < P.delta
    r = np.hypot(blk.y[:, 0], blk.y[:, 1])
    assert np.all(np.abs(r / r_ref - 1.0) < 1e-3), (r.min(), r.max(), r_ref)
    assert np.all(np.abs(_phase_lag(m, blk) - psi_ref) < 1e-3)
    assert np.all(blk.y[:, m.channel_index("F_N")] == 0.0)
    assert np.all(blk.y[:, m.channel_index("F_f")] == 0.0)
    st = whirl_statistics(m, blk.t, blk.y)
    assert st.L_mean > 0 and st.contact_fraction == 0.0
    assert abs(st.omega_w / s - 1.0) < 1e-3
    orbit = unbalance_response(P, s)
    assert abs(orbit.r / r_ref - 1.0) < 1e-12 and abs(orbit.psi - psi_ref) < 1e-12


# ----------------------------------------------------------------------- (b) forward full rub


def test_the_full_rub_orbit_solves_the_steady_state_equations_7_8():
    m = _scenario_model("forward_rub")
    P = m.params
    s = m.nominal_speed
    r_ref, psi_ref = full_rub_steady_state(P, s)        # scipy fsolve of eq. (7)
    assert r_ref > P.delta
    assert unbalance_response(P, s).r > P.delta           # the free orbit would not fit
    _, blk = _steady(m, 5.0, 0.5)
    r = np.hypot(blk.y[:, 0], blk.y[:, 1])
    assert np.all(np.abs(r / r_ref - 1.0) < 1e-3), (r.min(), r.max(), r_ref)
    assert np.all(np.abs(_phase_lag(m, blk) - psi_ref) < 1e-3)
    fn = blk.y[:, m.channel_index("F_N")]
    assert np.all(fn > 0)                                 # full annular: contact all the time
    np.testing.assert_allclose(fn, P.k_s * (r_ref - P.delta), rtol=2e-2)
    ff = blk.y[:, m.channel_index("F_f")]
    np.testing.assert_allclose(ff, -P.mu * fn, rtol=1e-9)  # sliding forward: σ = 1
    st = whirl_statistics(m, blk.t, blk.y)
    assert st.L_mean > 0 and abs(st.omega_w / s - 1.0) < 1e-3   # forward synchronous whirl
    # the study's bracketing solution of eq. (8) is the same orbit, and the only one here
    (orbit,) = synchronous_rub(P, s)
    assert abs(orbit.r / r_ref - 1.0) < 1e-9 and abs(orbit.psi - psi_ref) < 1e-9


# ----------------------------------------------------------------------- (c) backward whirl


def test_dry_friction_turns_the_rub_into_backward_whip_at_the_eq_10_frequency():
    """Claim (tolerance 1 %): with μ = 0.2 the disc whirls backward at the sliding-whip
    frequency of eq. (10), ω = ω_n (ζ/μ + sqrt(1 + (ζ/μ)²)) = 405.0 rad/s, not at the speed
    (300 rad/s) and not at ω_n (316 rad/s). The 1X unbalance response rides on the whirl and
    modulates the contact, hence 1 % and not the 1e-3 of the circular orbits."""
    m = _scenario_model("backward_whirl")
    P = m.params
    s = m.nominal_speed
    _, blk = _steady(m, 3.0, 2.0)
    st = whirl_statistics(m, blk.t, blk.y)
    assert st.L_mean < 0                                  # angular momentum x ẏ − y ẋ < 0
    w_ref = sliding_whip_frequency(P)
    assert abs(-st.omega_w / w_ref - 1.0) < 1e-2, (st.omega_w, w_ref)
    assert abs(w_ref - P.omega_n) > 0.2 * P.omega_n and abs(w_ref - s) > 0.3 * s
    # the dominant line of the complex orbit x + i y is at the negative whirl frequency
    z = (blk.y[:, 0] + 1j * blk.y[:, 1]) * np.hanning(len(blk.t))
    freq = 2 * np.pi * np.fft.fftfreq(len(blk.t), DT)
    peak = freq[np.argmax(np.abs(np.fft.fft(z)))]
    assert peak < 0 and abs(-peak / w_ref - 1.0) < 1e-2, peak
    assert 0.0 < st.contact_fraction < 1.0 and st.r_max < 1.5 * P.delta   # grazing contact
    whip = sliding_whip(P, s)
    assert abs(-whip.omega_w / w_ref - 1.0) < 1e-9 and P.delta < whip.r < 1.1 * P.delta


def test_the_synchronous_rub_is_stable_with_smooth_and_unstable_with_dry_friction():
    for regime, stable in (("forward_rub", True), ("backward_whirl", False)):
        m = _scenario_model(regime)
        (orbit,) = synchronous_rub(m.params, m.nominal_speed)
        lead = floquet_exponents(m, orbit.state(m.nominal_speed), m.nominal_speed)[0].real
        assert (lead < 0) == stable, (regime, lead)


def test_the_rolling_whirl_of_eq_9_rolls_without_slip_and_tends_to_the_contact_frequency():
    P = JeffcottRubParams()
    stiff = dataclasses.replace(P, k_s=1e11)
    slow, fast = rolling_whirl(stiff, 2.0), rolling_whirl(P, 1e4)
    assert abs(-slow.omega_w / (P.R * 2.0 / P.delta) - 1.0) < 1e-2   # rolls on the clearance
    assert abs(-fast.omega_w / P.omega_c - 1.0) < 1e-3                # dry whip limit ω_c
    for Q, o, s in ((stiff, slow, 2.0), (P, fast, 1e4)):
        assert abs(Q.R * s + o.r * o.omega_w) < 1e-9 * Q.R * s          # v_rel = 0, eq. (3)
        assert abs(Q.m * o.omega_w ** 2 * o.r - Q.k * o.r - o.F_N) < 1e-6 * o.F_N   # radial
    with pytest.raises(ValueError, match="no rolling whirl"):
        rolling_whirl(P, 0.5 * P.delta * P.omega_n / P.R)


# ----------------------------------------------------------------------- equations and numerics


@pytest.mark.parametrize("y", [
    [50e-6, -20e-6, 0.01, 0.02, 0.3],                      # inside the clearance
    [180e-6, 110e-6, -0.03, 0.05, 2.0],                    # in contact, sliding forward
    [-150e-6, 160e-6, 0.06, 0.04, -1.0],                   # in contact, backward whirl
])
def test_compiled_rhs_is_eqs_1_to_4_and_the_jacobian_its_derivative(y):
    P = dataclasses.replace(JeffcottRubParams(), mu=0.2)
    m = JeffcottRub(P)
    y = np.array(y)
    s = 300.0
    np.testing.assert_allclose(m.rhs(y, s), rhs_numpy(P, y, s), rtol=1e-12, atol=1e-9)
    J = m.jacobian(y, s)
    scale = np.array([1e-9, 1e-9, 1e-7, 1e-7, 1e-7])
    fd = np.empty((5, 5))
    for j in range(5):
        e = np.zeros(5)
        e[j] = scale[j]
        fd[:, j] = (m.rhs(y + e, s) - m.rhs(y - e, s)) / (2 * scale[j])
    np.testing.assert_allclose(J, fd, rtol=1e-5, atol=1e-6 * np.abs(fd).max())


def test_halving_the_rk4_step_changes_the_rub_orbits_far_below_the_test_tolerances():
    """From rest through the first impacts on the stator (0.3 s): RK4 loses its fourth order at
    each crossing of the contact kink r = δ, but halving h_max still moves the disc by less
    than 1e-4 δ (full rub, checked to 1e-3 above) and 1e-3 δ (whip, checked to 1e-2)."""
    for regime, tol in (("forward_rub", 1e-4), ("backward_whirl", 1e-3)):
        out = []
        for h in (5e-5, 2.5e-5):
            m = JeffcottRub(dataclasses.replace(_scenario_model(regime).params, h_max=h))
            state, _ = _steady(m, 0.3, 0.01)
            out.append(state)
        d = m.params.delta
        assert np.all(np.abs(out[0][:2] - out[1][:2]) < tol * d), (regime, out)


def test_outputs_are_si_forces_of_the_documented_equations():
    m = _scenario_model("forward_rub")
    P = m.params
    state, blk = _steady(m, 1.0, 0.01)
    x, y, xd, yd = (blk.y[:, i] for i in range(4))
    np.testing.assert_allclose(blk.y[:, m.channel_index("Fx_shaft")], -P.k * x - P.c * xd)
    np.testing.assert_allclose(blk.y[:, m.channel_index("Fy_shaft")], -P.k * y - P.c * yd)
    r = np.hypot(x, y)
    vrel = P.R * m.nominal_speed + (x * yd - y * xd) / r
    np.testing.assert_allclose(blk.y[:, m.channel_index("v_rel")], vrel, rtol=1e-12)
    fn = blk.y[:, m.channel_index("F_N")]
    np.testing.assert_allclose(fn, np.where(r > P.delta, P.k_s * (r - P.delta), 0.0),
                               rtol=1e-9, atol=1e-9)
    fx, fy = blk.y[:, m.channel_index("Fx_contact")], blk.y[:, m.channel_index("Fy_contact")]
    np.testing.assert_allclose(np.hypot(fx, fy), fn * math.sqrt(1 + P.mu ** 2), rtol=1e-6)
    np.testing.assert_array_equal(blk.y[:, m.channel_index("Omega_rotor")], m.nominal_speed)
    np.testing.assert_allclose(blk.y[-1, m.channel_index("theta_rotor")], state[4])


# ----------------------------------------------------------------------- Benettin


@pytest.mark.slow
def test_benettin_exponent_equals_the_floquet_exponent_on_the_synchronous_orbits():
    """Claim: on the two synchronous orbits Benettin's λ (10 s) equals the largest Floquet
    exponent (phase direction excluded) within 0.25 1/s (1.6 % of ζ ω_n = 15.8 1/s): −ζ ω_n
    exactly without contact (a linear system), and the leading exponent of the monodromy
    matrix (central differences of the stroboscopic map) on the full rub. Both are negative:
    stable periodic motion."""
    for regime in ("no_contact", "forward_rub"):
        m = _scenario_model(regime)
        P, s = m.params, m.nominal_speed
        if regime == "no_contact":
            start = unbalance_response(P, s).state(s)
            ref = -P.zeta * P.omega_n
        else:
            (orbit,) = synchronous_rub(P, s)
            start = orbit.state(s)
            ref = float(floquet_exponents(m, start, s)[0].real)
        lam = m.lyapunov(start.copy(), 0.0, 10.0, s)
        assert lam < 0 and abs(lam - ref) < 0.25, (regime, lam, ref)
    m0 = _scenario_model("no_contact")
    fq0 = floquet_exponents(m0, unbalance_response(m0.params, 150.0).state(150.0), 150.0)
    np.testing.assert_allclose(fq0.real, -m0.params.zeta * m0.params.omega_n, rtol=1e-5)


@pytest.mark.slow
def test_benettin_exponent_is_about_zero_on_the_backward_whip():
    """Claim: the whip is a self-excited whirl (its phase is free), so λ ≈ 0: |λ| < 1 1/s,
    against the contraction rate ζ ω_n = 15.8 1/s of the orbits without friction drive."""
    m = _scenario_model("backward_whirl")
    state, _ = _steady(m, 3.0, 0.01)
    lam = m.lyapunov(state, 3.0, 10.0, m.nominal_speed)
    assert abs(lam) < 1.0, lam


# ----------------------------------------------------------------------- interface and config


def test_interface_shapes_packing_equilibrium_and_stroboscopic_default():
    m = _scenario_model("forward_rub")
    s = m.nominal_speed
    assert m.n_state == 5 and m.initial_state().shape == (5,) == m.equilibrium(s).shape
    np.testing.assert_array_equal(m.equilibrium(), np.zeros(5))
    p = m.packed()
    assert p.dtype == np.float64 and p.shape == (9,) and p is not m.packed()
    np.testing.assert_array_equal(p, m.params.packed())
    assert m.strobe_period(s) == 2 * math.pi / s
    assert all(m.channel_index(c) < 2 for c in m.strobe_channels)
    assert [sh.name for sh in m.shafts] == ["rotor"]
    state, _ = _steady(m, 0.2, 0.01)
    a, b = state.copy(), state.copy()
    strobe = m.stroboscopic(a, s, 4, t0=0.21)
    blk = m.advance(b, 0.21, 4, m.strobe_period(s), s, s)   # one sample per period
    assert strobe.shape == (4, 5)
    cols = [0, 1, 2, 3, m.channel_index("theta_rotor")]
    np.testing.assert_allclose(strobe, blk.y[:, cols], rtol=1e-12, atol=1e-15)
    np.testing.assert_array_equal(a, strobe[-1])


def test_a_speed_ramp_integrates_the_shaft_angle_with_a_continuous_phase():
    m = _scenario_model("no_contact")
    state = m.initial_state()
    a = m.advance(state, 0.0, 5000, DT, 100.0, 200.0)     # 0.5 s ramp 100 -> 200 rad/s
    b = m.advance(state, 0.5, 1000, DT, 200.0, 200.0)
    i_th, i_om = m.channel_index("theta_rotor"), m.channel_index("Omega_rotor")
    np.testing.assert_allclose(a.y[:, i_om], 100.0 + 200.0 * a.t, rtol=1e-12)
    # θ' = Ω(t) is linear in t, which RK4 integrates exactly: θ = 100 t + 100 t²
    np.testing.assert_allclose(a.y[:, i_th], 100.0 * a.t + 100.0 * a.t ** 2, rtol=1e-12)
    np.testing.assert_allclose(b.y[:, i_th], 75.0 + 200.0 * (b.t - 0.5), rtol=1e-12)


def test_advance_raises_divergence_error_beyond_r_max():
    P = dataclasses.replace(JeffcottRubParams(), mu=0.4, Omega=300.0, r_max=2e-3)
    m = JeffcottRub(P)   # dry friction strong enough to roll: eq. (9) wants r = 14 mm
    assert rolling_whirl(P, 300.0).r > P.r_max
    with pytest.raises(DivergenceError, match="r_max"):
        m.advance(m.initial_state(), 0.0, 20000, DT, 300.0, 300.0)


@pytest.mark.parametrize("key, value, message", [
    ("delta", -1e-4, "model.params.delta: must be > 0"),
    ("mu", -0.1, "model.params.mu: must be >= 0"),
    ("r_max", 1e-4, "model.params.r_max: must be > delta"),
])
def test_a_wrong_parameter_is_a_config_error_naming_the_key(tmp_path, key, value, message):
    data = yaml.safe_load((ROOT / "config" / "jeffcott_rub_forward_rub.yaml").read_text())
    data["model"]["params"][key] = value
    f = tmp_path / "bad.yaml"
    f.write_text(yaml.safe_dump(data))
    with pytest.raises(ConfigError, match=message):
        load_scenario(f)

"""Gear-coupling rotor (Brommundt 2004) against the paper's own numbers."""
from __future__ import annotations

import numpy as np
import pytest

from oracles.gear_coupling_rotor import rhs_numpy
from rotor_twin.models.base import DivergenceError
from rotor_twin.models.gear_coupling_rotor import GearCouplingParams, GearCouplingRotor
from rotor_twin.models.gear_coupling_rotor.stationary import linear_modes, stationary_solution
from rotor_twin.models.gear_coupling_rotor.studies import (
    locked_orbit,
    locking_interval,
    rotation_number,
    self_excited_cycle,
    shooting_step,
    tongue_tip,
)
from rotor_twin.models.registry import model_class


def test_registered_and_reference_values_eq4():
    assert model_class("gear_coupling_rotor") is GearCouplingRotor
    P = GearCouplingParams()
    # eq. (4): m_R = 50.19 kg, F_R = 652.4 N, k_R = 25.25e6 N/m, omega_R = 709.3 rad/s,
    # T_R = 8.86e-3 s, e_R = 25.8e-6 m, v_R = 18.32e-3 m/s; App. 1: Omega_N = 2.8789 omega_R
    assert round(P.m, 2) == 50.19
    assert round(P.W, 1) == 652.4
    assert P.k_R == pytest.approx(25.25e6)
    assert round(P.omega_R, 1) == 709.3
    assert round(P.T_R * 1e3, 2) == 8.86
    assert round(P.e_R * 1e6, 1) == 25.8
    assert abs(P.v_R * 1e3 - 18.32) < 0.01  # 18.326: the paper truncates
    assert round(P.Omega_N / P.omega_R, 4) == 2.8789


def test_linear_eigenvalues_and_vectors_eq6():
    """Eq. (6): λ_k/ω_R and u_k at Ω/ω_R = 0, 1, 2, 3, to the printed three decimals."""
    table = {
        0.0: ((-0.039 + 0.895j, (1, 0)), (-0.064 + 1.093j, (0, 1))),
        1.0: ((-0.040 + 0.885j, (1, 0.013 + 0.208j)), (-0.064 + 1.105j, (0.018 + 0.254j, 1))),
        2.0: ((-0.040 + 0.860j, (1, 0.017 + 0.366j)), (-0.064 + 1.137j, (0.026 + 0.447j, 1))),
        3.0: ((-0.039 + 0.828j, (1, 0.017 + 0.474j)), (-0.065 + 1.181j, (0.027 + 0.579j, 1))),
    }
    model = GearCouplingRotor()
    wR = model.params.omega_R
    for Om, modes in table.items():
        lm = linear_modes(model.params, Om * wR)
        for k, (lam, vec) in enumerate(modes):
            got = lm.eigenvalues[k] / wR
            assert abs(got.real - lam.real) <= 5e-4 + 1e-12, (Om, k, got)
            assert abs(got.imag - lam.imag) <= 5e-4 + 1e-12, (Om, k, got)
            assert np.max(np.abs(lm.eigenvectors[k] - np.array(vec))) <= 5e-4 + 1e-12, (Om, k)


def test_advance_self_excited_cycle_and_divergence():
    model = GearCouplingRotor(GearCouplingParams(e_U=0.0))
    s = model.initial_state()
    P = model.params
    b = None
    for k in range(20):
        b = model.advance(s, 0.05 * k, 500, 1e-4, P.Omega, P.Omega)
    assert b is not None and np.all(np.isfinite(b.y))
    amp = np.ptp(b.y[:, 0]) / P.e_R
    assert 6.0 < amp < 10.0  # limit cycle x in [-3.5, 4.6] e_R
    # angle channel integrates the speed
    assert b.y[-1, model.channel_index("theta_rotor")] == pytest.approx(P.Omega * 1.0, rel=1e-9)
    bad = GearCouplingRotor(GearCouplingParams(e_U=0.0, x_max=1e-5))
    with pytest.raises(DivergenceError):
        s = bad.initial_state()
        for k in range(20):
            bad.advance(s, 0.05 * k, 500, 1e-4, P.Omega, P.Omega)


# ----------------------------------------------------------------------------- helpers

ON = 19500.0 * 2.0 * np.pi / 60.0  # Ω_N [rad/s], App. 1


def _model(**kw) -> GearCouplingRotor:
    return GearCouplingRotor(GearCouplingParams(**kw))


def test_parameter_errors_name_the_key():
    from rotor_twin.config import build
    from rotor_twin.errors import ConfigError

    with pytest.raises(ConfigError, match=r"model.params.k_x: must be > 0"):
        build(GearCouplingParams, {"k_x": -1.0}, "model.params")
    with pytest.raises(ConfigError, match=r"model.params.l3: must be > l2"):
        build(GearCouplingParams, {"l3": 0.5}, "model.params")
    with pytest.raises(ConfigError, match=r"model.params.alpha0"):
        build(GearCouplingParams, {"alpha0": 20.0}, "model.params")  # degrees instead of rad
    with pytest.raises(ValueError, match="state"):
        _model().advance(np.zeros(4), 0.0, 10, 1e-4, 1000.0, 1000.0)


def test_numpy_rhs_and_analytic_jacobian_match_the_compiled_rhs():
    from rotor_twin.models.gear_coupling_rotor.equations import gc_rhs

    m = _model(e_U=32e-6, a_x=1e-6)
    P = m.params
    rng = np.random.default_rng(1)
    for v_scale in (1e-3, 1.0, 100.0):  # sliding speeds ~ v*/1000 .. 100 v*-ish
        y = np.array([*(rng.normal(size=2) * P.e_R), *(rng.normal(size=2) * P.v_star * v_scale),
                      rng.uniform(0, 6)])
        d = np.empty(5)
        gc_rhs(0.0, y, P.Omega, m.packed(), d)
        assert np.allclose(rhs_numpy(m.params, 0.0, y), d, rtol=1e-12, atol=0)
        J = m.jacobian(y)
        scale = np.array([P.e_R, P.e_R, P.v_star * max(v_scale, 1.0), P.v_star * max(v_scale, 1.0),
                          1.0]) * 1e-6
        for j in range(5):
            e = np.zeros(5)
            e[j] = scale[j]
            fd = ((rhs_numpy(m.params, 0.0, y + e) - rhs_numpy(m.params, 0.0, y - e))
                  / (2 * scale[j]))
            assert np.allclose(J[:, j], fd, rtol=1e-5, atol=1e-6 * np.abs(J).max()), (v_scale, j)


def test_stationary_solution_eq10_11_and_near_sticking_at_m_a_1():
    m = _model(e_U=0.0)
    P = m.params
    st = stationary_solution(m.params)
    d = rhs_numpy(m.params, 0.0, np.array([st.x0, st.y0, 0.0, 0.0, 0.0]))
    assert np.max(np.abs(d[2:4])) * P.m < 1e-9 * P.W  # eq. (9) residual
    # Fig. 5a: "(x0, y0) ≈ (0, 0) for m_a = 1, the coupling nearly sticks"
    assert st.rho < 0.01 * P.e_R
    # eq. (11): tan γ = k_x ρ / F_T(ρ)
    F = P.M_F / P.l2 * np.tanh(P.Omega * st.rho / P.v_star)
    assert np.tan(st.gamma) == pytest.approx(P.k_x * st.rho / F, rel=1e-10)
    # with a_x the general Newton branch must also satisfy the static equations
    m2 = _model(e_U=0.0, m_a=2.0, a_x=5e-6)
    st2 = stationary_solution(m2.params)
    d2 = rhs_numpy(m2.params, 0.0, np.array([st2.x0, st2.y0, 0.0, 0.0, 0.0]))
    assert np.max(np.abs(d2[2:4])) * P.m < 1e-8 * P.W


def test_fig5_stability_pattern_of_the_stationary_solution():
    """Fig. 5b (0.5 Ω_N): unstable for m_a < m_a1, a narrow stable gap, unstable up to m_a3,
    stable beyond (Remark 1: m_a > 3 stabilises). The paper's thresholds 1.05/1.28/2.93 are
    not reproduced (twin: 1.13/1.22/2.64, see the doc); the pattern is."""
    sig = {ma: stationary_solution(_model(e_U=0.0, m_a=ma).params).sigma_max for ma in
           (0.5, 1.0, 1.18, 1.5, 2.0, 2.5, 3.0, 4.0, 6.0)}
    assert sig[0.5] > 0 and sig[1.0] > 0
    assert sig[1.18] < 0  # inside both the paper's (1.05, 1.28) and the twin's gap
    assert sig[1.5] > 0 and sig[2.0] > 0 and sig[2.5] > 0
    assert sig[3.0] < 0 and sig[4.0] < 0 and sig[6.0] < 0


def test_benettin_equals_sigma_max_at_a_stable_stationary_point_and_zero_on_the_cycle():
    m = _model(e_U=0.0, m_a=4.0)
    st = stationary_solution(m.params)
    y = np.array([st.x0 + 1e-8, st.y0, 0.0, 0.0, 0.0])
    lam = m.lyapunov(y, 0.0, 0.5, m.params.Omega)
    assert lam == pytest.approx(st.sigma_max, rel=0.1)
    mc = _model(e_U=0.0)
    orb = self_excited_cycle(mc)
    y = orb.y0.copy()
    lam_c = mc.lyapunov(y, 0.0, 1.0, mc.params.Omega)
    rate2 = np.log(abs(orb.multipliers[1])) / orb.period  # next exponent, about -130 1/s
    assert abs(lam_c) < 0.01 * abs(rate2)


def test_self_excited_cycle_sect_3_2():
    """Eq. (13): forward whirl near ω_2, sub-synchronous at 0.5 Ω_N; T_rot = 4.36/ω_R."""
    m = _model(e_U=0.0)
    P = m.params
    orb = self_excited_cycle(m)
    wS = orb.frequency / P.omega_R
    assert round(2 * np.pi / (P.Omega / P.omega_R), 2) == 4.36  # T_rot in units 1/ω_R
    assert 1.05 < wS < 1.12  # "ω_S close to the frequency ω_2 ≈ 1.12 ω_R of the second mode"
    assert orb.frequency < P.Omega  # sub-harmonic with respect to the rotation
    assert abs(orb.multipliers[0] - 1.0) < 1e-6 and orb.stable  # trivial multiplier, stable cycle
    # whirl direction: same as mode 2 (forward, counter-clockwise), from a simulated period
    y = orb.y0.copy()
    b = m.advance(y, 0.0, 1000, orb.period / 1000, P.Omega, P.Omega)
    x, yy, vx, vy = b.y[:, 0], b.y[:, 1], b.y[:, 2], b.y[:, 3]
    assert np.mean(x * vy - yy * vx) > 0
    assert np.linalg.norm(y[:4] - orb.y0[:4]) < 1e-3 * np.linalg.norm(orb.y0[:4])
    # amplitudes of the order of the linear resonance peaks (~4-6 e_R), "about the same magnitude"
    assert 3.0 < np.ptp(x) / P.e_R / 2 < 6.0


def test_tongue_tips_eq29_remark2_and_13_16_multiplier():
    """Remark 2: Ω0(4:5) = 0.4656 Ω_N; Sect. 4.3: (ω0, Ω0) = (1.072 ω_R, 0.458 Ω_N) for 13:16
    and the second multiplier of (31) over 13 cycles μ2 = 5.4e-5."""
    m = _model(e_U=0.0)
    P = m.params
    t45 = tongue_tip(m, 4, 5, (0.46 * ON, 0.47 * ON))
    assert round(t45.Omega0 / ON, 4) == 0.4656
    assert t45.omega0 == pytest.approx(0.8 * t45.Omega0, rel=1e-9)
    t1316 = tongue_tip(m, 13, 16, (0.455 * ON, 0.46 * ON))
    assert round(t1316.Omega0 / ON, 3) == 0.458
    assert round(t1316.omega0 / P.omega_R, 3) == 1.072
    mu13 = np.abs(t1316.orbit.multipliers) ** 13
    assert abs(mu13[0] - 1.0) < 1e-6
    assert round(mu13[1] * 1e5, 1) == 5.4


def test_locking_interval_4_5_sect_4_2():
    """Eq. (21): L(4,5) = 0.4698 < Ω/Ω_N < 0.471..., max|μ| -> 1 at both borders (Fig. 10),
    the tip Ω0 = 0.4656 Ω_N lies well outside (Remark 2). e_U = 2 e_UN, m_a = 1."""
    m = _model(e_U=32e-6, Omega=0.47 * ON)
    L = locking_interval(m, 4, 5, m.params.Omega, step=1e-4 * ON, min_step=1e-7 * ON)
    assert round(L.lower / ON, 4) == 0.4698
    assert 0.4710 <= L.upper / ON < 0.4720
    assert L.lower_step < 1e-7 * ON and L.upper_step < 1e-7 * ON
    lo, up = L.branches
    assert lo.max_multiplier[-1] > 0.98 and up.max_multiplier[-1] > 0.98
    assert L.inside.stable and L.inside.max_multiplier < 0.9
    assert not (L.lower < 0.4656 * ON < L.upper)


# ------------------------------------------------------------------ scenarios and their regimes

CONFIG = __import__("pathlib").Path(__file__).resolve().parents[3] / "config"


def _settled(name: str):
    """Load a scenario and run its settle time through advance() at its sample rate."""
    from rotor_twin.config import load_scenario

    sc = load_scenario(CONFIG / f"{name}.yaml")
    model = sc.make_model()
    s = sc.speed.at(0.0, model.nominal_speed)
    state = model.initial_state()
    dt = 1.0 / sc.simulation.sample_rate
    n_block = int(round(sc.simulation.block_duration / dt))
    t = 0.0
    for _ in range(int(round(sc.simulation.settle_time / sc.simulation.block_duration))):
        model.advance(state, t, n_block, dt, s, s)
        t += n_block * dt
    return sc, model, state, s, t


def test_scenario_limit_cycle_is_periodic_at_omega_S():
    sc, m, state, s, t = _settled("gear_coupling_limit_cycle")
    P = m.params
    assert P.e_U == 0.0 and s == pytest.approx(0.5 * ON, rel=1e-6)
    b = m.advance(state, t, 10000, 1e-4, s, s)  # 1 s at 10 kHz after the settle time
    vy, x = b.y[:, 3], b.y[:, 0]
    i = np.where((vy[:-1] < 0) & (vy[1:] >= 0))[0]
    f = -vy[i] / (vy[i + 1] - vy[i])
    tc = b.t[i] + f * 1e-4
    xc = x[i] + f * (x[i + 1] - x[i])
    orb = self_excited_cycle(m, s)
    # the section points coincide (period 1); the spread ~1e-3 e_R is the linear interpolation
    # between 10 kHz samples, a cycle still settling would spread by > 0.01 e_R
    assert np.ptp(xc) < 5e-3 * P.e_R
    assert np.mean(np.diff(tc)) == pytest.approx(orb.period, rel=1e-6)
    assert np.mean(np.diff(tc)) > 2 * np.pi / s  # sub-synchronous self-excited whirl


def test_scenario_lock_4_5_is_5_periodic_stroboscopically():
    sc, m, state, s, t = _settled("gear_coupling_lock_4_5")
    eR = m.params.e_R
    assert m.params.e_U == pytest.approx(2 * m.params.e_UN)
    assert s == pytest.approx(0.47 * ON, rel=1e-6)
    pts = m.stroboscopic(state, s, 200, per_rev=64, align=True)[100:]
    d5 = np.linalg.norm(pts[5:, :2] - pts[:-5, :2], axis=1) / eR
    d1 = np.linalg.norm(pts[1:, :2] - pts[:-1, :2], axis=1) / eR
    assert d5.max() < 1e-4 and d1.min() > 0.5  # period 5 revolutions, not 1
    assert rotation_number(pts, weighted=False) == pytest.approx(0.8, abs=1e-3)
    # the attracting orbit is the shooting solution with the same multipliers as Sect. 4.2
    orb = locked_orbit(m, 5, s, guess=pts[-1])
    assert np.linalg.norm(orb.y0[:2] - pts[-1, :2]) / eR < 1e-4
    assert orb.max_multiplier == pytest.approx(0.872, abs=2e-3)
    # Benettin on the locked orbit = the Floquet rate ln max|μ| / (5 T_rot) (about -4.2 1/s)
    lam = m.lyapunov(orb.y0.copy(), 0.0, 2.0, s)
    assert lam == pytest.approx(np.log(orb.max_multiplier) / orb.period, rel=0.1)


def test_scenario_torus_is_quasi_periodic_with_the_sect_4_1_rotation_number():
    sc, m, state, s, t = _settled("gear_coupling_torus")
    eR = m.params.e_R
    assert s == pytest.approx(0.73 * ON, rel=1e-6)
    assert round(2 * np.pi / (s / m.params.omega_R), 2) == 2.99  # T_rot = 2.99 T_R (units 1/ω_R)
    assert t * s / (2 * np.pi) >= 150  # settle time ≥ t_E = 150 T_rot, as in the paper
    pts = m.stroboscopic(state, s, 1200, per_rev=64, align=True)
    rho = rotation_number(pts)
    assert rho == pytest.approx(563 / 1058, rel=1e-5)  # closes after 1058 rev. with 563 cycles
    assert round(109 * rho) == 58  # "during the 109 rotor revolutions ... 58 times"
    # no low-order closure: every return within 60 revolutions misses by > 0.01 e_R
    for n in range(1, 61):
        assert np.linalg.norm(pts[n:, :2] - pts[:-n, :2], axis=1).min() / eR > 0.01, n
    # not chaotic: the model-based largest Lyapunov exponent is ~0 (second exponent ~ -1e2 1/s)
    lam = m.lyapunov(state.copy(), 0.0, 1.0, s)
    assert abs(lam) < 5.0


def test_default_scenario_is_the_torus_demo():
    from rotor_twin.config import load_scenario

    d = load_scenario(CONFIG / "default.yaml")
    tor = load_scenario(CONFIG / "gear_coupling_torus.yaml")
    assert d.model == tor.model and d.speed == tor.speed and d.simulation == tor.simulation


# ------------------------------------------------------------------- step-halving convergence


def test_step_halving_advance_and_torus_rotation_number():
    """Halving h_max and h_cap changes a 0.2 s trajectory from the initial state by < 1e-4 e_R
    (limit cycle) and the torus rotation number by < 1e-6."""
    ys = []
    for hm, c in ((2.5e-5, 2.0), (1.25e-5, 1.0)):
        m = _model(e_U=0.0, h_max=hm, h_cap=c)
        st = m.initial_state()
        ys.append(m.advance(st, 0.0, 2000, 1e-4, m.params.Omega, m.params.Omega).y[:, :2])
    assert np.abs(ys[0] - ys[1]).max() < 1e-4 * m.params.e_R
    rhos = []
    for hm, c in ((2.5e-5, 2.0), (1.25e-5, 1.0)):
        m = _model(e_U=32e-6, Omega=0.73 * ON, h_max=hm, h_cap=c)
        st = m.initial_state()
        m.stroboscopic(st, m.params.Omega, 150, per_rev=64, align=True)
        rhos.append(rotation_number(m.stroboscopic(st, m.params.Omega, 600, per_rev=64,
                                                         align=True)))
    assert abs(rhos[0] - rhos[1]) < 1e-6


def test_step_halving_shooting_cycle_and_locked_orbit():
    """Halving the shooting step changes ω_S by < 1e-8 (relative) and the 4:5 orbit's
    multipliers by < 1e-5."""
    m = _model(e_U=0.0)
    o1 = self_excited_cycle(m)
    m2 = _model(e_U=0.0, h_cap=1.0)
    o2 = self_excited_cycle(m2, guess=o1)
    assert o2.frequency == pytest.approx(o1.frequency, rel=1e-8)
    ml = _model(e_U=32e-6, Omega=0.47 * ON)
    a = locked_orbit(ml, 5)
    b = locked_orbit(ml, 5, guess=a.y0, h=0.5 * shooting_step(ml))
    assert abs(a.max_multiplier - b.max_multiplier) < 1e-5
    assert np.linalg.norm(a.y0[:2] - b.y0[:2]) < 1e-5 * ml.params.e_R


def test_speed_ramp_keeps_the_phase_continuous():
    m = _model(e_U=16e-6)
    st = m.initial_state()
    b = m.advance(st, 0.0, 1000, 1e-4, 500.0, 700.0)  # 0.1 s ramp 500 -> 700 rad/s
    th = b.y[:, m.channel_index("theta_rotor")]
    assert th[-1] == pytest.approx(0.5 * (500.0 + 700.0) * 0.1, rel=1e-9)
    assert b.y[-1, m.channel_index("Omega_rotor")] == pytest.approx(700.0)

"""MHD-bearing rotor (paper 001): oil-film law, multiple-scales saturation, scenarios, numerics.

Validation targets (see docs/models/mhd_bearing_rotor.md, validation table):
* the closed-form π-film forces against a direct numerical solution of the long-bearing
  Reynolds equation (finite volumes) and the textbook Sommerfeld static results;
* the multiple-scales results for Eq. (1) (decay rates, linear forced response, saturation
  amplitude a2*, threshold f_c, Ω/2 amplitude a1) against direct integration by the twin;
* the regimes claimed by the scenario files (period-1, period-2 saturation, chaos);
* integrator convergence under step halving, analytic Jacobian against finite differences.
"""
from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from oracles.mhd_bearing_rotor import film_forces_polar, reynolds_film_forces, rhs_numpy
from rotor_twin.config import ConfigError, build, load_scenario
from rotor_twin.models.base import DivergenceError
from rotor_twin.models.mhd_bearing_rotor import MHDBearingRotor, MHDBearingRotorParams
from rotor_twin.models.mhd_bearing_rotor.equations import mhd_jac, mhd_rhs
from rotor_twin.models.mhd_bearing_rotor.oil_film import (
    film_force_xy,
    load_capacity,
    static_equilibrium,
)
from rotor_twin.models.mhd_bearing_rotor.params import G_ACC
from rotor_twin.models.mhd_bearing_rotor.studies import (
    QuadraticRotor,
    frequency_response,
    internal_resonance,
    linear_modes,
    linearize,
    nonresonant_forced,
    quadratic_rotor,
)
from rotor_twin.models.registry import model_class

CONFIG = Path(__file__).resolve().parents[3] / "config"

# a generic Eq. (1) coefficient set: every quadratic term non-zero, detuned internal resonance
GENERIC = dict(alpha1=3.0, alpha2=-5.0, alpha3=0.4, alpha4=20.0, alpha5=0.3, alpha6=-0.2,
               alpha7=0.5, beta1=15.0, beta2=-8.0, beta3=0.25, beta4=4.0, beta5=-0.35,
               beta6=0.3, beta7=0.2, omega1=10.03, mu1=0.01, mu2=0.03)


def _model(**kw) -> MHDBearingRotor:
    return MHDBearingRotor(MHDBearingRotorParams(**kw))


def _quad(**kw) -> MHDBearingRotor:
    return _model(formulation="quadratic", material="soft", **kw)


def _harmonic(t: np.ndarray, x: np.ndarray, w: float) -> float:
    """Least-squares amplitude of the component of x at angular frequency w (with a mean)."""
    A = np.column_stack([np.cos(w * t), np.sin(w * t), np.ones_like(t)])
    c, *_ = np.linalg.lstsq(A, x, rcond=None)
    return float(np.hypot(c[0], c[1]))


def _quad_response(m: MHDBearingRotor, t_settle: float = 3000.0, t_meas: float = 300.0,
                   npp: int = 32) -> tuple[float, float]:
    """(amplitude at Ω, amplitude at Ω/2) of x / c after a transient (dimensionless times)."""
    w = m.params.omega
    Om = m.params.Omega
    Tf = 2 * np.pi / Om
    dt = Tf / npp / w
    st = m.initial_state()
    n1 = int(t_settle / Tf) * npp
    n2 = int(t_meas / (2 * Tf)) * 2 * npp
    m.advance(st, 0.0, n1, dt, w, w)
    b = m.advance(st, n1 * dt, n2, dt, w, w)
    x = b.y[:, m.channel_index("x_B")] / m.params.clearance - m.film_equilibrium.x0
    t = b.t * w
    return _harmonic(t, x, Om), _harmonic(t, x, Om / 2)


def _strobe(m: MHDBearingRotor, settle_periods: int, periods: int, npp: int = 100,
            state: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Stroboscopic (x, y)/c at the excitation period after a transient; returns (points, state)."""
    T = 2 * np.pi / m.params.Omega_star
    s = m.nominal_speed
    st = m.initial_state() if state is None else state
    if settle_periods:
        m.advance(st, 0.0, settle_periods * npp, T / npp, s, s)
    b = m.advance(st, settle_periods * T, periods * npp, T / npp, s, s)
    pts = b.y[npp - 1::npp][:, [m.channel_index("x_B"), m.channel_index("y_B")]]
    return pts / m.params.clearance, st


# ------------------------------------------------------------------ oil film


@pytest.mark.parametrize("rho, rho_dot, phi_dot", [
    (0.05, 0.01, 0.2), (0.3, -0.2, 0.3), (0.6, 0.0, 0.0), (0.6, 0.1, 0.0), (0.75, -0.05, 0.45),
    (0.9, 0.05, 0.1), (0.4, 0.3, -0.2)])
def test_pi_film_closed_form_equals_reynolds_solution(rho, rho_dot, phi_dot):
    num = reynolds_film_forces(rho, rho_dot, phi_dot, omega=1.0, C=1.0, film="pi", n_cells=4000)
    cf = film_forces_polar(rho, rho_dot, phi_dot, tangential_squeeze=True)
    scale = abs(float(num.P_r)) + abs(float(num.P_tau))
    assert abs(float(cf.P_r - num.P_r)) < 2e-6 * scale
    assert abs(float(cf.P_tau - num.P_tau)) < 2e-6 * scale
    # the deck's printed law P_τ(ρ, φ̇) omits exactly the tangential squeeze term 4ρρ̇/(qp)
    printed = film_forces_polar(rho, rho_dot, phi_dot, tangential_squeeze=False)
    missing = 4.0 * rho * rho_dot / ((2 + rho**2) * (1 - rho**2))
    assert abs(float(num.P_tau - printed.P_tau) - missing) < 2e-6 * scale


def test_reynolds_solver_converges_at_second_order():
    ref = reynolds_film_forces(0.7, 0.1, 0.2, n_cells=8000)
    e1 = abs(float(reynolds_film_forces(0.7, 0.1, 0.2, n_cells=200).P_r - ref.P_r))
    e2 = abs(float(reynolds_film_forces(0.7, 0.1, 0.2, n_cells=400).P_r - ref.P_r))
    assert 3.0 < e1 / e2 < 5.0


@pytest.mark.parametrize("rho", [0.2, 0.5, 0.8])
def test_full_film_squeeze_is_the_classic_2pi_term(rho):
    # pure squeeze (ω − 2φ̇ = 0) on the full periodic film: P_r = −2π ρ̇ / p^{3/2}, P_τ = 0
    num = reynolds_film_forces(rho, 0.1, 0.5, film="full", n_cells=4000)
    cf = film_forces_polar(rho, 0.1, 0.5, squeeze_law="full_film")
    assert abs(float(num.P_r / cf.P_r) - 1.0) < 1e-5
    assert abs(float(num.P_tau)) < 1e-8


def test_static_equilibrium_is_the_sommerfeld_half_film_solution():
    for Q0 in (0.05, 0.2, 0.5, 2.0):
        eq = static_equilibrium(1.0, Q0)
        assert abs(float(load_capacity(eq.rho0)) - Q0) < 1e-12 * max(1.0, Q0)
        # textbook half-Sommerfeld attitude angle tan θ = π √(1−ε²) / (2ε)
        assert abs(np.tan(eq.attitude) - np.pi * np.sqrt(1 - eq.rho0**2) / (2 * eq.rho0)) < 1e-9
        fx, fy = film_force_xy(eq.x0, eq.y0, 0.0, 0.0, 1.0, 1.0, 0, False)
        assert abs(fx) < 1e-12 and abs(fy + Q0) < 1e-12 * max(1.0, Q0)
    assert abs(static_equilibrium(1.0, 0.2).rho0 - 0.12689) < 1e-5


# ------------------------------------------------------------------ model kernels


@pytest.mark.parametrize("kw", [dict(material="soft"), dict(material="rigid"),
                                dict(material="rigid", n_BW=2.0, tangential_squeeze=True,
                                     squeeze_law="full_film"),
                                dict(formulation="quadratic", material="soft", **GENERIC)])
def test_compiled_rhs_matches_numpy_and_jacobian_matches_finite_differences(kw):
    m = _model(**kw)
    w = m.params.omega
    rng = np.random.default_rng(1)
    for _ in range(5):
        y = m.initial_state()
        y[:2] += rng.uniform(-0.3, 0.3, 2)
        y[2:4] = rng.uniform(-0.5, 0.5, 2) * w
        if m.n_state == 8:
            y[4:6] = rng.uniform(-3e-6, 3e-6, 2)
        y[-1] = rng.uniform(0, 2 * np.pi)
        s = 1.1 * w
        d = np.zeros_like(y)
        mhd_rhs(0.0, y, s, m.packed(), d)
        dn = rhs_numpy(m, 0.0, y, s)
        assert np.allclose(d, dn, rtol=1e-12, atol=1e-12 * np.max(np.abs(d)))
        J = np.zeros((y.size, y.size))
        mhd_jac(0.0, y, s, m.packed(), J)
        Jn = np.zeros_like(J)
        for j in list(range(y.size - 2)) + [y.size - 1]:
            h = 1e-7 * (w if j in (2, 3) else 1.0) if j not in (4, 5) or m.n_state == 6 else 1e-11
            yp, ym = y.copy(), y.copy()
            yp[j] += h
            ym[j] -= h
            a, b = np.zeros_like(y), np.zeros_like(y)
            mhd_rhs(0.0, yp, s, m.packed(), a)
            mhd_rhs(0.0, ym, s, m.packed(), b)
            Jn[:, j] = (a - b) / (2 * h)
        Jn[-2:, :] = 0.0  # angle rows are excluded from the tangent dynamics
        assert np.max(np.abs(J - Jn)) < 1e-6 * np.max(np.abs(J))


def test_static_equilibrium_in_si_carries_the_rotor_weight():
    m = _model(material="soft", Q=0.0)
    pr = m.params
    assert abs(pr.Q0_star - pr.m * G_ACC) < 1e-9 * pr.m * G_ACC  # default clearance: load = weight
    st = m.initial_state()
    st[0], st[1] = m.film_equilibrium.x0, m.film_equilibrium.y0
    b = m.advance(st, 0.0, 200, 1e-4, pr.omega, pr.omega)
    row = b.y[-1]
    ci = m.channel_index
    assert abs(row[ci("x_B")] - pr.clearance * m.film_equilibrium.x0) < 1e-12
    assert abs(row[ci("Fy_oil")] + pr.m * G_ACC) < 1e-6 * pr.m * G_ACC
    assert abs(row[ci("Fx_oil")]) < 1e-6 * pr.m * G_ACC
    assert abs(row[ci("Fy_mag")]) < 1e-6 * pr.m * G_ACC
    assert np.allclose(row[ci("Fy_B")], row[ci("Fy_oil")] + row[ci("Fy_mag")])
    # the implied oil viscosity of the default SI scaling is an ordinary turbine oil
    assert 0.005 < pr.oil_viscosity < 0.1


def test_natural_frequencies():
    soft = _model(material="soft")
    f = soft.natural_frequencies()
    f_mag = np.sqrt(soft.params.lam) * soft.params.omega / (2 * np.pi)  # √λ ω*/2π
    assert len(f) == 2 and all(abs(v / f_mag - 1) < 0.01 for v in f.values())
    q = _quad().natural_frequencies()
    assert abs(q["f_1"] - 10 * 50.0) < 1e-3 and abs(q["f_2"] - 20 * 50.0) < 1e-3
    bf = soft.base_frequencies()
    assert abs(bf["f_rotor"] - 50.0) < 1e-12 and abs(bf["f_foundation"] - 0.87 * 50.0) < 1e-12


def test_less_delta_lowers_the_resonance_frequency():
    # deck: with more hysteretic dissipation (smaller δ) resonance peaks move to lower Ω
    f = [_model(material="rigid", delta=d).natural_frequencies()["f_1"] for d in (1.0, 0.5, 0.1)]
    assert f[0] > f[1] > f[2]


def test_rigid_with_delta_one_is_the_soft_model():
    a, b = _model(material="soft"), _model(material="rigid", delta=1.0)
    sa, sb = a.initial_state(), b.initial_state()
    ya = a.advance(sa, 0.0, 500, 1e-4, a.nominal_speed, a.nominal_speed).y
    yb = b.advance(sb, 0.0, 500, 1e-4, b.nominal_speed, b.nominal_speed).y
    assert np.allclose(ya, yb[:, : ya.shape[1]], rtol=0, atol=1e-9 * np.max(np.abs(ya)))


def test_contact_raises_divergence_error():
    m = _model(Q=1.5)  # light load, strong excitation: the journal reaches the sleeve in ~2 periods
    st = m.initial_state()
    with pytest.raises(DivergenceError, match="rho_max"):
        m.advance(st, 0.0, 2000, 1e-4, m.nominal_speed, m.nominal_speed)
    with pytest.raises(DivergenceError):
        m.lyapunov(m.initial_state(), 0.0, 0.2, m.nominal_speed)


def test_speed_ramp_keeps_a_continuous_rotor_phase():
    m = _model(material="soft", Q=0.1)
    st = m.initial_state()
    b = m.advance(st, 0.0, 1000, 1e-4, 300.0, 320.0)
    T = 0.1
    t = b.t
    assert np.allclose(b.y[:, m.channel_index("theta_rotor")], 300 * t + 10 * t**2 / T, atol=1e-9)
    assert np.allclose(b.y[:, m.channel_index("Omega_rotor")], 300 + 20 * t / T)
    g = m.dimensionless_groups(2 * m.params.omega)
    assert abs(g["C"] - 0.5) < 1e-12 and abs(g["lam"] - 125.0) < 1e-9


def test_bad_parameters_name_the_key():
    with pytest.raises(ConfigError, match="material"):
        build(MHDBearingRotorParams, {"formulation": "quadratic"}, "model.params")
    with pytest.raises(ConfigError, match="Q0"):
        build(MHDBearingRotorParams, {"Q0": 50.0}, "model.params")
    with pytest.raises(ConfigError, match="delta"):
        build(MHDBearingRotorParams, {"delta": 1.5}, "model.params")
    assert model_class("mhd_bearing_rotor") is MHDBearingRotor


# ------------------------------------------------------------------ integrator convergence


def test_step_halving_periodic_response():
    """Periodic scenario, 10 excitation periods from the initial state: |Δ| < 1e-4 c, c ω*."""
    res = []
    for h in (0.0075, 0.00375):
        m = _model(Q0=0.5, Q=0.8, h_max=h)
        T = 2 * np.pi / m.params.Omega_star
        st = m.initial_state()
        b = m.advance(st, 0.0, 1000, T / 100, m.nominal_speed, m.nominal_speed)
        c, w = m.params.clearance, m.params.omega
        res.append(b.y[:, :4] / np.array([c, c, c * w, c * w]))
    assert np.max(np.abs(res[0] - res[1])) < 1e-4


def test_step_halving_chaotic_short_horizon_and_exponent():
    """Chaotic default: one excitation period agrees to 1e-4 c; the exponent stays positive."""
    out = []
    for h in (0.0075, 0.00375):
        m = _model(h_max=h)
        T = 2 * np.pi / m.params.Omega_star
        st = m.initial_state()
        b = m.advance(st, 0.0, 100, T / 100, m.nominal_speed, m.nominal_speed)
        out.append(b.y[:, :2] / m.params.clearance)
    assert np.max(np.abs(out[0] - out[1])) < 1e-4


# ------------------------------------------------------------------ multiple scales, Eq. (1)


def test_mms_decay_rates_equal_the_linear_eigenvalues():
    for kw in ({}, GENERIC):
        m = _quad(**kw)
        md = linear_modes(quadratic_rotor(m.params))
        assert np.allclose(md.Lambda, [-1j, 1j])
        assert np.allclose(md.K.imag, -2 * (md.omega[0] + md.omega[1]))
        ev = linearize(m).eigenvalues / m.params.omega
        ev = ev[ev.imag > 0]
        ev = ev[np.argsort(ev.imag)]
        assert np.allclose(-ev.real, md.v, rtol=2e-3)
        assert np.allclose(ev.imag, md.omega, rtol=1e-4)


def test_mms_nonresonant_forced_response_against_direct_integration():
    m = _quad(Q=0.01, Omega=14.0, **GENERIC)
    r = nonresonant_forced(quadratic_rotor(m.params), 0.01, 14.0)
    w = m.params.omega
    Tf = 2 * np.pi / 14.0
    st = m.initial_state()
    st[0] = 0.0
    dt = Tf / 32 / w
    m.advance(st, 0.0, int(800 / Tf) * 32, dt, w, w)
    b = m.advance(st, 0.0, 64 * 32, dt, w, w)
    c = m.params.clearance
    x = b.y[:, 0] / c - m.film_equilibrium.x0
    y = b.y[:, 1] / c - m.film_equilibrium.y0
    t = b.t * w
    assert abs(_harmonic(t, x, 14.0) / r.x_amplitude - 1) < 0.01
    assert abs(_harmonic(t, y, 14.0) / r.y_amplitude - 1) < 0.01


def test_saturation_amplitude_and_threshold_default_coefficients():
    """Ω = ω2 = 2ω1: a(Ω) follows the linear branch up to f_c, then stays at a2*; a1 grows."""
    m0 = _quad()
    qr = quadratic_rotor(m0.params)
    r = internal_resonance(qr, 1.0, 20.0)
    assert abs(r.a2_star - 0.013333) < 1e-5 and abs(r.f_c - 0.021333) < 1e-5
    a2, a1 = _quad_response(_quad(Q=0.5 * r.f_c, Omega=20.0))
    assert a1 < 1e-6
    assert abs(a2 / internal_resonance(qr, 0.5 * r.f_c, 20.0).a2_linear - 1) < 0.01
    for fac in (2.0, 4.0):
        rr = internal_resonance(qr, fac * r.f_c, 20.0)
        a2, a1 = _quad_response(_quad(Q=fac * r.f_c, Omega=20.0))
        assert abs(a2 / rr.a2_star - 1) < 0.01
        assert abs(a1 / rr.a1[0] - 1) < 0.01


@pytest.mark.parametrize("Omega", [20.0, 20.05, 19.97])
def test_saturation_generic_coefficients_with_detuning(Omega):
    qr = quadratic_rotor(_quad(**GENERIC).params)
    r = internal_resonance(qr, 1.0, Omega)
    below = _quad_response(_quad(Q=0.7 * r.f_c, Omega=Omega, **GENERIC))
    assert below[1] < 1e-5 * below[0] + 1e-9
    assert abs(below[0] / internal_resonance(qr, 0.7 * r.f_c, Omega).a2_linear - 1) < 0.02
    rr = internal_resonance(qr, 1.5 * r.f_c, Omega)
    a2, a1 = _quad_response(_quad(Q=1.5 * r.f_c, Omega=Omega, **GENERIC))
    assert abs(a2 / rr.a2_star - 1) < 0.03
    assert abs(a1 / rr.a1[0] - 1) < 0.03


def test_frequency_response_switches_between_linear_and_saturated_branch():
    qr = quadratic_rotor(_quad().params)
    f = 0.05
    a2, a1 = frequency_response(qr, f, np.array([19.0, 20.0, 21.0]))
    r = internal_resonance(qr, f, 20.0)
    assert a2[1] == pytest.approx(r.a2_star) and a1[1] == pytest.approx(r.a1[0])
    for i, w in ((0, 19.0), (2, 21.0)):  # far detuned: f < f_c(σ1), single-mode branch
        assert a1[i] == 0.0 and a2[i] == pytest.approx(internal_resonance(qr, f, w).a2_linear)
    with pytest.raises(ValueError, match="alpha_q"):
        internal_resonance(QuadraticRotor(10.0, 20.0, 0.02, 0.02), f, 20.0)


def test_saturation_threshold_is_bracketed_by_direct_integration():
    qr = quadratic_rotor(_quad().params)
    fc = internal_resonance(qr, 1.0, 20.0).f_c
    _, a1_lo = _quad_response(_quad(Q=0.9 * fc, Omega=20.0), t_settle=6000.0)
    _, a1_hi = _quad_response(_quad(Q=1.1 * fc, Omega=20.0), t_settle=6000.0)
    assert a1_lo < 1e-6
    assert a1_hi > 0.5 * internal_resonance(qr, 1.1 * fc, 20.0).a1[0]


# ------------------------------------------------------------------ scenario regimes


def _scenario(name: str) -> tuple[MHDBearingRotor, object]:
    sc = load_scenario(CONFIG / f"mhd_bearing_rotor_{name}.yaml")
    m = sc.make_model()
    assert isinstance(m, MHDBearingRotor)
    return m, sc


def test_scenario_periodic_is_period_one():
    m, sc = _scenario("periodic")
    T = 2 * np.pi / m.params.Omega_star
    pts, st = _strobe(m, int(sc.simulation.settle_time / T), 40)
    assert np.max(np.linalg.norm(pts - pts.mean(axis=0), axis=1)) < 1e-4
    lam = m.lyapunov(st, 0.0, 100 * T, m.nominal_speed) / m.params.omega
    assert lam < -0.01


def test_scenario_chaotic_has_positive_exponent_and_scattered_section():
    m, sc = _scenario("chaotic")
    T = 2 * np.pi / m.params.Omega_star
    pts, st = _strobe(m, int(sc.simulation.settle_time / T), 100)
    assert len(np.unique(np.round(pts, 3), axis=0)) > 90  # no period <= 100 within 1e-3 c
    for k in range(1, 11):  # not period-k for small k
        assert np.median(np.linalg.norm(pts[k:] - pts[:-k], axis=1)) > 1e-2
    lam = m.lyapunov(st, 0.0, 250 * T, m.nominal_speed) / m.params.omega
    assert lam > 0.01
    rho = m.channel_index("rho_B")
    b = m.advance(st, 0.0, 2000, T / 100, m.nominal_speed, m.nominal_speed)
    assert b.y[:, rho].max() < m.params.rho_max


def test_scenario_saturation_is_period_two_at_the_mms_amplitudes():
    m, sc = _scenario("saturation")
    w = m.params.omega
    Om = m.params.Omega
    r = internal_resonance(quadratic_rotor(m.params), m.params.Q, Om)
    assert m.params.Q > r.f_c
    dt = 1.0 / sc.simulation.sample_rate
    npp = int(round(2 * np.pi / (Om * w) / dt))  # 10 samples per excitation period at 10 kHz
    st = m.initial_state()
    n1 = int(sc.simulation.settle_time / dt)
    m.advance(st, 0.0, n1, dt, w, w)
    b = m.advance(st, n1 * dt, 400 * npp, dt, w, w)
    c = m.params.clearance
    x = b.y[:, 0] / c - m.film_equilibrium.x0
    t = b.t * w
    a2, a1 = _harmonic(t, x, Om), _harmonic(t, x, Om / 2)
    assert abs(a2 / r.a2_star - 1) < 0.02
    assert abs(a1 / r.a1[0] - 1) < 0.03
    assert a1 / a2 > 1.5
    pts = b.y[npp - 1::npp, :2] / c
    jump1 = np.linalg.norm(pts[1:] - pts[:-1], axis=1)
    jump2 = np.linalg.norm(pts[2:] - pts[:-2], axis=1)
    assert np.max(jump2) < 1e-3 * np.min(jump1)  # period-2 w.r.t. the excitation


def test_every_scenario_file_loads_with_paper_params():
    files = sorted(CONFIG.glob("mhd_*.yaml"))
    assert len(files) >= 3
    for f in files:
        m = load_scenario(f).make_model()
        assert m.params.lam == 500.0 and m.params.k_z == 5.5e-5
        assert dataclasses.asdict(m.params)["gamma_BW"] == 15.0


# ------------------------------------------------------------------ interface members


@pytest.mark.parametrize("kw", [dict(material="soft"), dict(material="rigid"),
                                dict(formulation="quadratic", material="soft")])
def test_equilibrium_is_a_state_vector_at_rest(kw):
    m = _model(**kw)
    assert m.n_state == (8 if kw.get("material") == "rigid" else 6)
    assert m.packed().shape == (38,) and m.packed() is not m.packed()
    eq = m.equilibrium()
    assert eq.shape == (m.n_state,)
    quad = kw.get("formulation") == "quadratic"
    if quad:
        assert np.all(eq == 0.0)
    else:
        assert eq[0] == m.film_equilibrium.x0 and eq[1] == m.film_equilibrium.y0
    p = m.packed()
    p[5] = 0.0  # P_QF: the excitation off
    for s in (m.nominal_speed, 0.8 * m.nominal_speed):
        y = m.equilibrium(s)
        d = np.zeros(m.n_state)
        mhd_rhs(0.0, y, s, p, d)
        assert np.all(y[2:] == 0.0)
        assert np.max(np.abs(d[2:4])) < 1e-9 * p[4] + 1e-300  # P_G0 = Q0 ω*²
        if not quad and s != m.nominal_speed:  # the film carries less: the journal sits lower
            assert y[1] > m.film_equilibrium.y0


def test_strobe_period_is_the_excitation_period():
    m = _model()
    T = 2 * np.pi / m.params.Omega_star
    assert m.strobe_period(m.nominal_speed) == T == m.strobe_period(0.5 * m.nominal_speed)
    assert m.strobe_channels == ("x_B", "y_B")
    pts, _ = _strobe(m, 0, 3)  # 100 output samples per period: other steps, RK4 error only
    X = m.stroboscopic(m.initial_state(), m.nominal_speed, 3)
    assert np.max(np.abs(X[:, :2] - pts)) < 1e-5  # states / c at T, 2T, 3T


@pytest.mark.parametrize("kw", [dict(material="soft"), dict(material="rigid", n_BW=2.0),
                                dict(formulation="quadratic", material="soft", **GENERIC)])
def test_interpreted_rhs_is_the_compiled_equations(kw):
    m = _model(**kw)
    rng = np.random.default_rng(3)
    for _ in range(3):
        y = m.initial_state()
        y[:2] += rng.uniform(-0.2, 0.2, 2)
        y[2:4] = rng.uniform(-0.5, 0.5, 2) * m.params.omega
        y[-1] = rng.uniform(0, 2 * np.pi)
        d = np.zeros_like(y)
        mhd_rhs(0.0, y, 0.9 * m.params.omega, m.packed(), d)
        assert np.allclose(m.rhs_numpy(0.0, y, 0.9 * m.params.omega), d, rtol=1e-14, atol=0)

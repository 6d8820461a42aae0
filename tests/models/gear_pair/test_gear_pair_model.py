"""Paper 002 gear pair: equations (11)-(14), the event-locating RKB5, outputs, paper regimes."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from oracles.gear_pair import BOUND as _BOUND
from oracles.gear_pair import POS_A as _POS
from oracles.gear_pair import VEL_A as _VEL
from oracles.gear_pair import edges, gp_out, gp_rhs, rhs_numpy
from oracles.rkb5_events import rkb5_event_block
from rotor_twin.config import load_scenario, parse_scenario
from rotor_twin.errors import ConfigError
from rotor_twin.models.base import DivergenceError
from rotor_twin.models.gear_pair import GearPair, GearPairParams
from rotor_twin.models.gear_pair.equations import N_OUT
from rotor_twin.models.gear_pair.studies import strobe_dimensionless
from rotor_twin.models.piecewise import backlash, backlash_region, backlash_slope
from rotor_twin.models.registry import model_class

CONFIG = Path(__file__).resolve().parents[3] / "config"
LIGHT = dict(F_Ro=0.02, F_d=0.02, F_p=0.02)  # light load: the teeth separate every period


def _settled(params: GearPairParams, omega: float, periods: int) -> tuple[GearPair, np.ndarray]:
    m = GearPair(params)
    y = m.initial_state()
    strobe_dimensionless(m, y, omega, periods)
    return m, y


def _run(m: GearPair, y0: np.ndarray, omega: float, periods: int, steps: int,
         locate: bool = True) -> np.ndarray:
    y = y0.copy()
    Y = np.empty((periods, N_OUT))
    good, _ = rkb5_event_block(gp_rhs, gp_out, y, _POS, _VEL, *edges(m), 0.0,
                               2 * np.pi / omega, periods, steps, m.packed(), omega, omega, Y,
                               _BOUND, locate)
    assert good == periods
    return y


# ----------------------------------------------------------------------------- structure
def test_dead_zone_functions_eq_12():
    x = np.array([-2.0, -1.0, -0.3, 0.0, 0.7, 1.0, 1.5])
    assert [backlash(v, 1.0) for v in x] == [-1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.5]
    assert [backlash_slope(v, 1.0) for v in x] == [1, 0, 0, 0, 0, 0, 1]
    assert [backlash_region(v, 1.0) for v in x] == [-1, 0, 0, 0, 0, 0, 1]
    assert backlash(0.4, 0.0) == 0.4  # no clearance: a linear spring


def test_registered_and_derived_constants_follow_eq_8_and_10():
    assert model_class("gear_pair") is GearPair
    P = GearPairParams()
    # eq. (8): m_e = I_d I_p / (R_d² I_p + R_p² I_d)  <=>  1/m_e = R_d²/I_d + R_p²/I_p
    assert 1.0 / P.m_e == pytest.approx(P.R_d**2 / P.I_d + P.R_p**2 / P.I_p, rel=1e-12)
    assert math.sqrt(P.k_r / P.m_e) == pytest.approx(P.omega_n, rel=1e-12)
    assert P.m_e / P.m_d == pytest.approx(P.k13) and P.m_e / P.m_p == pytest.approx(P.k23)
    assert P.c_r / (2 * P.m_d * P.omega_n) == pytest.approx(P.zeta13)   # ζ13 = k13 ζ33
    assert P.k_d / (P.m_d * P.omega_n**2) == pytest.approx(P.k11)
    assert P.R_p / P.R_d == pytest.approx(P.z_p / P.z_d)
    m = GearPair(P)
    assert m.speed_to_omega(m.nominal_speed) == pytest.approx(P.omega_i)
    assert m.base_frequencies()["f_mesh"] == pytest.approx(P.omega_i * P.omega_n / (2 * np.pi))


def test_bad_parameters_give_one_line_errors_naming_the_key():
    text = ("scenario: {name: x}\nmodel: {name: gear_pair, params: {k11: -1.0}}\n")
    with pytest.raises(ConfigError, match=r"model\.params\.k11: must be > 0"):
        parse_scenario(text)
    with pytest.raises(ConfigError, match=r"model\.params\.M32"):
        parse_scenario("scenario: {name: x}\nmodel: {name: gear_pair, params: {M32: 0.5}}\n")


def test_compiled_rhs_equals_numpy_reference_and_eq_14_matrices():
    """equations.field (frozen piece = true region; gp_rhs) equals the independent numpy
    rhs_numpy, as does the model's interpreted rhs_numpy, and M U'' + C U' + K f(U) = F(t)."""
    rng = np.random.default_rng(3)
    P = GearPairParams(k13=0.3, k23=0.2, zeta11=0.02, zeta22=0.03, F_o=0.04, psi_o=0.3,
                       beta_d=0.5, beta_p=0.8)
    m = GearPair(P)
    M, C, K = P.matrices()
    for _ in range(50):
        y = np.r_[rng.normal(scale=1.5, size=6), rng.uniform(0, 50)]
        mode = np.array([backlash_region(y[0], P.beta_d), backlash_region(y[1], P.beta_p),
                         backlash_region(y[2], P.beta_r)])
        w = rng.uniform(0.3, 2.0)
        dy = np.empty(7)
        gp_rhs(0.0, y, w, m.packed(), mode, dy)
        ref = rhs_numpy(m, 0.0, y, m.omega_to_speed(w)) / P.omega_n
        np.testing.assert_allclose(dy, ref, rtol=1e-12, atol=1e-12)
        own = m.rhs_numpy(0.0, y, m.omega_to_speed(w)) / P.omega_n
        np.testing.assert_allclose(own, ref, rtol=1e-12, atol=1e-12)
        f = np.array([backlash(y[0], P.beta_d), backlash(y[1], P.beta_p), backlash(y[2], P.beta_r)])
        F = np.array([-P.F_d, P.F_p, P.F_Ro - P.F_i * w * w * np.sin(y[6] + P.psi_i)
                      + P.F_o * np.sin(y[6] + P.psi_o)])
        np.testing.assert_allclose(M @ dy[3:6] + C @ y[3:6] + K @ f, F, atol=1e-12)


def test_static_equilibrium_is_a_fixed_point_without_excitation():
    m = GearPair(GearPairParams(F_i=0.0, ic_offset=0.0))
    y = m.equilibrium()
    dy = np.empty(7)
    mode = np.array([backlash_region(y[0], 1.0), backlash_region(y[1], 1.0),
                     backlash_region(y[2], 1.0)])
    gp_rhs(0.0, y, 1.0, m.packed(), mode, dy)
    assert np.max(np.abs(dy[:6])) < 1e-14
    blk = m.advance(y, 0.0, 200, 1e-4, 100.0, 100.0)
    assert np.ptp(blk.y[:, m.channel_index("dte")]) < 1e-15


# ------------------------------------------------------------------------------ integrator
def test_event_located_rkb5_is_fifth_order_through_tooth_impacts():
    """Halving the step (32 -> 64 steps per mesh period) changes the state after 10 periods with
    tooth separation and bearing-clearance crossings in every period by < 1e-6 b, and the error
    falls ~2^5 per halving; without locating the clearance edges the same scheme is
    first-order-like and 100x less accurate."""
    m, y0 = _settled(GearPairParams(**LIGHT), 1.1, 300)
    ref = _run(m, y0, 1.1, 10, 2048)
    err = {n: np.max(np.abs(_run(m, y0, 1.1, 10, n)[:6] - ref[:6])) for n in (16, 32, 64)}
    assert err[32] < 1e-6
    assert np.max(np.abs(_run(m, y0, 1.1, 10, 32)[:6] - _run(m, y0, 1.1, 10, 64)[:6])) < 1e-6
    assert err[16] / err[32] > 16.0 and err[32] / err[64] > 16.0
    plain = np.max(np.abs(_run(m, y0, 1.1, 10, 64, locate=False)[:6] - ref[:6]))
    assert plain > 100 * err[64]


def test_advance_matches_solve_ivp_on_the_numpy_reference():
    """advance() (SI, RKB5 + events) against DOP853 (rtol 1e-11) on the independent numpy
    rhs_numpy, 20 periods."""
    m, y0 = _settled(GearPairParams(**LIGHT), 1.1, 200)
    speed = m.omega_to_speed(1.1)
    T = m.strobe_period(speed)
    y = y0.copy()
    blk = m.advance(y, 0.0, 20 * 16, T / 16, speed, speed)
    sol = solve_ivp(lambda t, y, s: rhs_numpy(m, t, y, s), (0.0, 20 * T), y0, method="DOP853",
                    rtol=1e-11, atol=1e-13, args=(speed,), dense_output=True)
    ref = sol.sol(blk.t)
    b = m.params.b_c
    assert np.max(np.abs(blk.y[:, m.channel_index("dte")] / b - ref[2])) < 1e-6
    assert np.max(np.abs(y[:6] - sol.y[:6, -1])) < 1e-6
    contact = blk.y[:, m.channel_index("contact")]
    assert (contact == 0).any() and (contact == 1).any()  # the run did cross the backlash
    for ch in ("contact_d", "contact_p"):  # ... and both bearing clearances
        assert np.unique(blk.y[:, m.channel_index(ch)]).size == 2


def test_outputs_are_consistent_si_quantities():
    P = GearPairParams(**LIGHT)
    m, y = _settled(P, 1.1, 100)
    speed = m.omega_to_speed(1.1)
    blk = m.advance(y, 0.0, 400, 2e-5, speed, speed)
    c = {ch.name: blk.y[:, i] for i, ch in enumerate(m.channels)}
    b = P.b_c
    dte = c["dte"]
    f_r = np.array([backlash(v / b, P.beta_r) for v in dte]) * b
    np.testing.assert_allclose(c["F_mesh"], P.k_r * f_r + P.c_r * c["dte_rate"], rtol=1e-9,
                               atol=1e-9 * np.max(np.abs(c["F_mesh"])))
    np.testing.assert_array_equal(c["contact"], [backlash_region(v / b, P.beta_r) for v in dte])
    f_d = np.array([backlash(v / b, P.beta_d) for v in c["x_d"]]) * b
    np.testing.assert_allclose(c["Fx_d"], P.k_d * f_d + P.c_d * c["vx_d"], rtol=1e-9)
    # eq. (3): R_d θ_d - R_p θ_p = x̄_R = x̄_r - x̄_d + x̄_p + ē
    lhs = P.R_d * c["theta_d"] - P.R_p * c["theta_p"]
    np.testing.assert_allclose(lhs, dte - c["x_d"] + c["x_p"] + c["ste"], atol=1e-12)
    # the relative rotation splits so that the torque balance holds: I_d θ_d/R_d + I_p θ_p/R_p
    # follows the nominal rotation (no rigid-body drift)
    nominal = c["phi_mesh"] * (P.I_d / (P.R_d * P.z_d) + P.I_p / (P.R_p * P.z_p))
    np.testing.assert_allclose(P.I_d * c["theta_d"] / P.R_d + P.I_p * c["theta_p"] / P.R_p,
                               nominal, rtol=1e-12)
    assert np.allclose(c["omega_mesh"], P.z_d * speed)
    assert m.shafts[0].name == "mesh" and m.shafts[0].angle_channel == "phi_mesh"


def test_speed_ramp_keeps_a_continuous_mesh_phase():
    m = GearPair()
    y = m.initial_state()
    s0, s1 = 100.0, 200.0
    blk = m.advance(y, 0.0, 5000, 1e-4, s0, s1)
    t = blk.t
    phi = m.params.z_d * (s0 * t + 0.5 * (s1 - s0) / 0.5 * t**2)
    np.testing.assert_allclose(blk.y[:, m.channel_index("phi_mesh")], phi, rtol=1e-10)
    np.testing.assert_allclose(blk.y[:, m.channel_index("omega_mesh")],
                               m.params.z_d * (s0 + (s1 - s0) * t / 0.5), rtol=1e-12)


def test_non_finite_state_raises_divergence_error():
    m = GearPair()
    y = m.initial_state()
    y[3] = np.nan
    with pytest.raises(DivergenceError):
        m.advance(y, 0.0, 10, 1e-4, 100.0, 100.0)


# -------------------------------------------------------------------- linear cross-checks
def _linear_params(**kw) -> GearPairParams:
    return GearPairParams(beta_d=0.0, beta_p=0.0, beta_r=0.0, **kw)


def test_without_clearances_the_response_is_the_linear_frequency_response():
    """β = 0: eq. (11) is linear; the DTE amplitude is |e3ᵀ (K - ω² M + iω C)⁻¹ e3| F_i ω²."""
    P = _linear_params(k13=0.3, k23=0.2)
    M, C, K = P.matrices()
    m = GearPair(P)
    for w in (0.6, 0.8675, 1.3):
        y = m.initial_state()
        strobe_dimensionless(m, y, w, 600)
        speed = m.omega_to_speed(w)
        blk = m.advance(y, 0.0, 256, m.strobe_period(speed) / 64, speed, speed)
        x = blk.y[:, m.channel_index("dte")] / P.b_c
        amp = abs(2.0 * np.mean(x * np.exp(-1j * blk.y[:, m.channel_index("phi_mesh")])))
        H = np.linalg.solve(K - w**2 * M + 1j * w * C, np.array([0.0, 0.0, 1.0]))
        assert amp == pytest.approx(abs(H[2]) * P.F_i * w**2, rel=1e-4)


def test_natural_frequencies_are_the_eigenvalues_of_eq_14():
    P = GearPairParams()
    M, _, K = P.matrices()
    ev = np.sort(np.sqrt(np.linalg.eigvals(np.linalg.solve(M, K)).real))
    f = GearPair(P).natural_frequencies()
    got = np.array([f["f_nat1"], f["f_nat2"], f["f_nat3"]]) * 2 * np.pi / P.omega_n
    np.testing.assert_allclose(got, ev, rtol=1e-12)
    # k11 = k22, k13 = k23: the in-phase bearing mode (x_d = x_p, x_r = 0) is exactly sqrt(k11)
    assert np.min(np.abs(ev - math.sqrt(P.k11))) < 1e-12


def test_benettin_equals_the_least_damped_eigenvalue_of_the_linear_system():
    """Without clearances the tangent dynamics are linear: λ_max = max Re eig(A)."""
    P = _linear_params()
    M, C, K = P.matrices()
    A = np.block([[np.zeros((3, 3)), np.eye(3)],
                  [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    lam_exact = np.max(np.linalg.eigvals(A).real)
    m = GearPair(P)
    y = m.initial_state()
    lam = m.lyapunov_dimensionless(y, 0.8675, 30000.0)  # bias log|c|/duration < 1%
    assert lam == pytest.approx(lam_exact, rel=0.02)


def test_benettin_agrees_with_finite_differences_through_contact_changes():
    """Chaotic soft case ω = 1.40 (the teeth separate and re-engage every period): over 60
    periods (short enough that both runs follow the same trajectory) the tangent exponent equals
    the growth rate of a 1e-8 separation renormalised every period to 1e-3 relative; this
    checks the identity saltation at the contact changes."""
    m, y0 = _settled(GearPairParams(), 1.40, 1000)
    n = 60
    lam_tangent = m.lyapunov_dimensionless(y0.copy(), 1.40, n * 2 * np.pi / 1.40)
    ya, yb = y0.copy(), y0.copy()
    d0 = 1e-8
    u = np.array([1.0, -0.7, 0.4, 0.3, 0.2, -0.5])  # the direction lyapunov() starts from
    yb[:6] += d0 * u / np.linalg.norm(u)
    acc = 0.0
    for _ in range(n):
        strobe_dimensionless(m, ya, 1.40, 1)
        strobe_dimensionless(m, yb, 1.40, 1)
        d = np.linalg.norm(yb[:6] - ya[:6])
        acc += math.log(d / d0)
        yb[:6] = ya[:6] + (yb[:6] - ya[:6]) * d0 / d
    lam_fd = acc / (n * 2 * np.pi / 1.40)
    assert lam_tangent > 0.005
    assert lam_tangent == pytest.approx(lam_fd, rel=1e-3)


# ------------------------------------------------------------------ the paper's regimes
def _regime(m: GearPair, y: np.ndarray, w: float, settle: int) -> tuple[int, float, np.ndarray]:
    """(period n or 0, Lyapunov exponent in 1/t or NaN, strobe states) after ``settle`` periods."""
    from rotor_twin.integrate.sweep import classify_period

    strobe_dimensionless(m, y, w, settle)
    P = strobe_dimensionless(m, y, w, 48)
    per = classify_period(P[:, :6], np.ptp(P[:, 2]) + 1e-3, 12, 1e-4).period
    lam = math.nan if per else m.lyapunov_dimensionless(y.copy(), w, 300 * 2 * np.pi / w)
    return per, lam, P


def test_soft_bearings_fig_2_3_period_one_then_one_third_subharmonic():
    """k11 = k22 = 0.25, forward continuation from ω = 0.8675 (paper Fig. 2: period-1) to the
    1/3 sub-harmonic (paper Fig. 3 at ω = 1.1256; the twin's window is 1.08-1.12)."""
    m = GearPair(GearPairParams())
    y = m.initial_state()
    per, _, P = _regime(m, y, 0.8675, 1000)
    assert per == 1
    found = {}
    for w in (0.92, 0.96, 1.0, 1.04, 1.08, 1.10, 1.12):
        found[w] = _regime(m, y, w, 300)[0]
    assert found[0.92] == 1 and found[0.96] == 1
    assert all(found[w] == 3 for w in (1.08, 1.10, 1.12)), found
    # the three section points are distinct: a genuine 1/3 sub-harmonic, not a P1 repeated
    per, _, P = _regime(m, y, 1.10, 100)
    x = np.unique(np.round(P[:, 2], 6))
    assert per == 3 and x.size == 3 and np.ptp(x) > 0.01


def _dte_amplitude(m: GearPair, y: np.ndarray, w: float) -> float:
    speed = m.omega_to_speed(w)
    blk = m.advance(y, 0.0, 4 * 32, m.strobe_period(speed) / 32, speed, speed)
    return 0.5 * float(np.ptp(blk.y[:, m.channel_index("dte")]))


def test_soft_bearings_fig_6a_jump_near_omega_1_with_hysteresis():
    """Paper: "when ω_i is 1.0 ... the jumping phenomenon occurs" (soft bearings). The twin:
    forward, the small period-1 orbit (teeth in contact) jumps to the large one (teeth
    separating) between 0.95 and 0.97; backward, the large orbit persists down to 0.90."""
    m = GearPair(GearPairParams())
    ws = (0.90, 0.93, 0.95, 0.97, 0.99)
    amp = {}
    for d, seq in (("fwd", ws), ("bwd", ws[::-1])):
        y = m.initial_state()
        for i, w in enumerate(seq):
            per, lam, _ = _regime(m, y, w, 1000 if i == 0 else 300)
            assert per > 0 or lam < -0.002  # periodic (or still converging), not chaotic
            amp[d, w] = _dte_amplitude(m, y, w)
    assert amp["fwd", 0.97] > 2.5 * amp["fwd", 0.95]
    assert amp["bwd", 0.90] > 2.5 * amp["fwd", 0.90]  # coexisting branches: hysteresis
    assert amp["bwd", 0.97] == pytest.approx(amp["fwd", 0.97], rel=1e-3)


def test_soft_bearings_fig_5_chaos_band_up_to_near_1_415():
    """Paper: chaotic for 1.2335 <= ω <= 1.4057 and at ω = 1.4150 (Fig. 5). The twin: positive
    Lyapunov exponents over 1.25-1.40 (continuation); its band ends at 1.40-1.41 depending on
    the path, and ω = 1.415 itself is quasi-periodic in the twin (docs/models/gear_pair.md)."""
    m = GearPair(GearPairParams())
    y = m.initial_state()
    strobe_dimensionless(m, y, 1.24, 1000)
    lams = {}
    for w in (1.25, 1.28, 1.31, 1.34, 1.37, 1.40):
        per, lam, _ = _regime(m, y, w, 300)
        lams[w] = lam if per == 0 else -1.0
    chaotic = [w for w, l in lams.items() if l > 0.005]
    assert len(chaotic) >= 5, lams
    assert 1.40 in chaotic  # 0.015 below the paper's Fig. 5 value 1.4150


def test_stiff_bearings_fig_6b_period_doubling_route_and_return_to_periodic():
    """k11 = k22 = 1.75 (Fig. 6b): in increasing ω the twin shows P1 -> P2 -> chaos -> periodic
    (inverse period doubling P8, P4, P2 back to P1), found on the backward continuation branch
    from ω = 1.60 (the forward branch stays on a coexisting P1 orbit and jumps into the chaos)."""
    m = GearPair(GearPairParams(k11=1.75, k22=1.75))
    y = m.initial_state()
    ws = np.round(np.arange(1.60, 1.379, -0.01), 4)
    lab = {}
    for i, w in enumerate(ws):
        per, lam, _ = _regime(m, y, w, 1000 if i == 0 else 300)
        lab[w] = f"P{per}" if per else ("chaos" if lam > 0.005 else "other")
    seq = [lab[w] for w in sorted(lab)]
    # collapse the sequence in increasing ω and look for the paper's order
    runs = [s for i, s in enumerate(seq) if i == 0 or s != seq[i - 1]]
    i1 = runs.index("P1")
    i2 = runs.index("P2", i1)
    i3 = runs.index("chaos", i2)
    assert "P1" in runs[i3:], runs
    w_chaos = [w for w in sorted(lab) if lab[w] == "chaos"]
    assert min(w_chaos) > 1.40 and max(w_chaos) < 1.50  # paper: 1.3673-1.4923
    assert lab[1.6] == "P1" and lab[1.38] == "P1"


# -------------------------------------------------------------------------- scenario files
CLAIMS = {"gear_pair_period1": "period-1", "gear_pair_subharmonic3": "period-3",
          "gear_pair_chaos": "chaotic", "gear_pair_stiff_period2": "period-2",
          "gear_pair_stiff_chaos": "chaotic"}


def test_every_gear_pair_scenario_is_covered():
    assert {p.stem for p in CONFIG.glob("gear_pair_*.yaml")} == set(CLAIMS)


@pytest.mark.parametrize("name", sorted(CLAIMS))
def test_scenario_produces_its_claimed_regime(name):
    """Each scenario, run in SI through advance() from the model's initial state for its
    settle_time, then 48 mesh periods: the stroboscopic period (and Benettin where aperiodic)."""
    from rotor_twin.integrate.sweep import SweepSettings, run_branch

    sc = load_scenario(CONFIG / f"{name}.yaml")
    m = sc.make_model()
    for ch in sc.diagnostics.channels:
        m.channel_index(ch)
    assert sc.diagnostics.poincare_shaft in {s.name for s in m.shafts}
    speed = sc.speed.at(0.0, m.nominal_speed)
    T = m.strobe_period(speed)
    s = SweepSettings(warmup_periods=int(sc.simulation.settle_time / T), record_periods=48,
                      samples_per_period=16, rtol=1e-4, lyapunov=True, lyapunov_periods=300)
    (step,) = run_branch(type(m), m.params, None, [speed], s)
    assert step.regime == CLAIMS[name], (step.regime, step.lyapunov * T)
    if step.regime == "chaotic":
        assert step.lyapunov * T > 0.03  # per mesh period, well above the 0.01 threshold

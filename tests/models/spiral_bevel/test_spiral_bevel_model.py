"""Spiral bevel gear pair (paper 003): parameters, modal tables, Table 11 fit, numerics, Table 4.

Paper values quoted here are from the paper's tables and text: Table 9 (parameters),
Tables 2–3 and Eq. (41) (modes), Table 11 (FE mesh samples), Table 4 (separation and back-side
contact bands), §3.4 (Lyapunov exponents). Tolerances are stated next to each assertion and
collected in docs/models/spiral_bevel.md.
"""
from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path
from typing import Literal

import numpy as np
import pytest

from oracles.spiral_bevel import rhs_fourier
from rotor_twin.config import load_scenario, parse_scenario
from rotor_twin.errors import ConfigError
from rotor_twin.models.base import DivergenceError, DrivetrainModel
from rotor_twin.models.registry import model_class
from rotor_twin.models.spiral_bevel import (
    SpiralBevel,
    SpiralBevelParams,
    frequency_sweep,
    modal_analysis,
    poincare_period,
    shaft_stiffness_eq3,
)
from rotor_twin.models.spiral_bevel.mesh_stiffness import fit_fourier, fit_table11, table11

Variant = Literal["sdof", "chain"]
CONFIG = Path(__file__).resolve().parents[3] / "config"
P0 = SpiralBevelParams()


def rel(a: float, b: float) -> float:
    return abs(a - b) / abs(b)


# ----------------------------------------------------------------------------- parameters


def test_registered_and_derived_constants_match_table9():
    assert model_class("spiral_bevel") is SpiralBevel
    assert rel(P0.a, 0.76975) < 1e-5                      # Table 9: a = cos(alpha) cos(beta)
    assert rel(P0.m_eq, 0.377182) < 1e-3                  # Table 9 m_eq (0.07 % rounding)
    assert rel(P0.omega_n, 19592.0) < 1e-3                # Table 9 omega_n-SDOF
    assert rel(P0.T_l, 537.12) < 1e-9                     # Table 9: T_l = (N_g/N_p) T_m
    # Eq. (3) with G and tau_max reproduces the tabulated shaft stiffnesses (3 digits printed)
    assert rel(shaft_stiffness_eq3(P0.T_m, P0.G, P0.tau_max), P0.K_t_p) < 2e-3
    assert rel(shaft_stiffness_eq3(P0.T_l, P0.G, P0.tau_max), P0.K_t_g) < 2e-3
    nd = P0.nondimensional()
    assert rel(nd["K_t_g_bar"], 0.0227) < 5e-3            # §3.5
    assert rel(nd["K_t_p_bar"], 0.421) < 5e-3             # §3.5
    assert abs(P0.mu_p + P0.mu_g - 1.0) < 1e-12
    # the paper's linear static DTE is 0.175 (Fig. 12); Eq. (27) gives 0.1793 (2.4 % higher)
    assert rel(P0.T_eq, 0.175) < 0.03


def test_bad_parameters_and_inputs_name_the_key():
    with pytest.raises(ConfigError, match="model.params.variant"):
        parse_scenario("scenario: {name: x}\nmodel: {name: spiral_bevel, params: {variant: 3dof}}")
    with pytest.raises(ConfigError, match="model.params.b"):
        parse_scenario("scenario: {name: x}\nmodel: {name: spiral_bevel, params: {b: -1.0}}")
    with pytest.raises(ConfigError, match="model.params.S"):
        parse_scenario("scenario: {name: x}\nmodel: {name: spiral_bevel, params: {S: 12}}")
    m = SpiralBevel()
    with pytest.raises(ValueError, match="speed"):
        m.advance(m.initial_state(), 0.0, 10, 1e-4, -1.0, 100.0)
    with pytest.raises(ValueError, match="state"):
        m.advance(np.zeros(3), 0.0, 10, 1e-4, 100.0, 100.0)


# ----------------------------------------------------------------------------- Table 11 fit


def test_table11_fourier_fit():
    t = table11()
    assert t.s.shape == (20,)
    f = fit_table11(5)
    # Eq. (21): the mean of the forward stiffness is k0 of Table 9 (0.04 %)
    assert rel(f.K_F.c0, P0.k0) < 1e-3
    # five harmonics follow the FE samples (max residual / mean, see the model doc)
    assert f.K_F.max_rel_error < 0.02
    assert f.K_R.max_rel_error < 0.015
    assert f.e_F.max_rel_error < 0.025
    assert f.e_R.max_rel_error < 0.06
    # the series evaluates to the samples within its stated residual
    assert np.max(np.abs(f.K_F(t.s) - t.K_F)) <= f.K_F.max_error * (1 + 1e-12)
    # the fit equals the truncated DFT for equispaced samples
    c = np.fft.rfft(t.K_F) / 20
    assert np.allclose(f.K_F.a, 2 * c.real[1:6], rtol=1e-9, atol=1e-3)
    assert np.allclose(f.K_F.b, -2 * c.imag[1:6], rtol=1e-9, atol=1e-3)
    # the coast flank is about 42 % as stiff as the drive flank
    assert 0.40 < f.K_R.c0 / f.K_F.c0 < 0.44
    # derivative is consistent with the series
    s = np.linspace(0, 1, 7)
    d = (f.K_F(s + 1e-6) - f.K_F(s - 1e-6)) / 2e-6
    assert np.allclose(f.K_F.derivative(s), d, rtol=1e-5)
    with pytest.raises(ValueError, match="S"):
        fit_fourier(t.s, t.K_F, 10)


# ----------------------------------------------------------------------------- modal tables


def test_natural_frequencies_and_damping_match_tables_2_3():
    mod = modal_analysis(P0, "inertia")              # the paper's 4-DOF modal model (Eq. 33)
    for w, ref in zip(mod.omega, (2704.0, 17957.0, 35140.0)):      # Tables 2-3 [rad/s]
        assert rel(w, ref) < 0.01
    # damped eigenvalues of Table 3 (Duncan form, Eqs. 38-40) and their damping ratios
    for ev, ref_ev in zip(mod.eigenvalues,
                          (-55.1 + 2703.7j, -431.1 + 17952.3j, -1571.3 + 35105.2j)):
        assert rel(ev.imag, ref_ev.imag) < 0.01
        assert rel(-ev.real, -ref_ev.real) < 0.01
    zeta_paper = [-e.real / abs(e)
                  for e in (-55.1 + 2703.7j, -431.1 + 17952.3j, -1571.3 + 35105.2j)]
    for z, ref in zip(mod.zeta, zeta_paper):         # 0.0204, 0.0240, 0.0447 (Eq. 41 reversed)
        assert rel(z, ref) < 0.01
    # Table 2 mode shapes (motor, pinion, gear) with the gear scaled by r_g/r_p, load ~ 0
    order = [mod.dofs.index(d) for d in ("phi_m", "phi_p", "theta_g")]
    table2 = [(1.0, 0.993, 0.967), (1.0, 0.680, -0.140), (1.0, -0.222, 0.010)]
    for k, ref_shape in enumerate(table2):
        shape = mod.shapes[order, k] / mod.shapes[order[0], k]
        assert np.max(np.abs(shape - np.array(ref_shape))) < 0.006
    # the simulated chain (load clamped) has the same modes within 0.2 %
    cl = modal_analysis(P0, "clamped")
    assert np.max(np.abs(cl.omega / mod.omega - 1.0)) < 2e-3
    # §3.1: omega_SDOF is 9 % above the second (mesh) mode
    assert abs(P0.omega_n / mod.omega[1] - 1.0 - 0.09) < 0.005
    # §3.1 low shaft stiffness: the mesh mode tends to omega_SDOF, 19595 rad/s
    low = modal_analysis(replace(P0, K_t_p=27.6, K_t_g=82.7), "inertia")
    assert rel(low.omega[-1], 19595.0) < 0.01
    m = SpiralBevel()
    f = m.natural_frequencies()
    assert rel(2 * math.pi * f["f_2"], cl.omega[1]) < 1e-12


# ----------------------------------------------------------------------------- numerics


@pytest.mark.parametrize("variant", ["sdof", "chain"])
@pytest.mark.parametrize("gte", [0.0, 1.0])
def test_compiled_rhs_matches_numpy_reference(variant, gte):
    m = SpiralBevel(SpiralBevelParams(variant=variant, gte_scale=gte, psi_R=0.7))
    rng = np.random.default_rng(3)
    y0 = m.equilibrium()
    seen = set()
    for _ in range(60):
        y = y0 + rng.normal(0.0, 1.2, m.n_state)
        y[-1] = rng.uniform(0, 50.0)
        r = m.region(y)
        seen.add(r)
        dy = m.rhs_numpy(0.0, y, 1500.0) / m.params.omega_n
        ref = rhs_fourier(m, 0.0, y, 1500.0) / m.params.omega_n
        assert np.allclose(dy, ref, rtol=1e-8, atol=1e-8)      # tabulated vs series
    assert seen == {-1, 0, 1}


def test_static_equilibrium_outputs_in_si():
    m = SpiralBevel(SpiralBevelParams(K_m_harmonics=0.0, gte_scale=0.0))   # k0, no GTE
    y = m.equilibrium()
    blk = m.advance(y, 0.0, 5, 1e-5, 0.0, 0.0)        # at rest: stays at equilibrium
    row = blk.y[-1]
    q = m.params
    ix = m.channel_index
    Fn = q.T_m / (q.a * q.r_p)                         # F_n of the pinion moment balance
    assert rel(row[ix("F_mesh")], Fn) < 1e-9
    assert rel(row[ix("T_shaft_p")], q.T_m) < 1e-9
    assert rel(row[ix("T_shaft_g")], q.T_m * q.r_g / q.r_p) < 1e-9
    assert rel(row[ix("dte")], q.b + Fn / q.k0) < 1e-9
    assert row[ix("contact")] == 1.0
    assert rel(row[ix("K_mesh")], q.k0) < 1e-9


def test_speed_ramp_keeps_continuous_mesh_phase():
    m = SpiralBevel(SpiralBevelParams(variant="sdof"))
    y = m.equilibrium()
    n, dt = 2000, 1e-4
    blk = m.advance(y, 0.0, n, dt, 1000.0, 1400.0)
    t = blk.t
    T = n * dt
    om = 1000.0 + 400.0 * t / T
    phase = m.params.N_p * (1000.0 * t + 0.5 * 400.0 / T * t**2)
    assert np.max(np.abs(blk.y[:, m.channel_index("theta_mesh")] - phase)) < 1e-9
    assert np.allclose(blk.y[:, m.channel_index("omega_mesh")], m.params.N_p * om)
    # pinion / gear speeds are the rigid speeds plus a vibratory part of zero mean
    k = np.ones(200) / 200
    for name, ratio in (("Omega_p", 1.0), ("Omega_g", 1.0 / 3.0)):
        avg = np.convolve(blk.y[:, m.channel_index(name)], k, mode="valid")
        assert np.allclose(avg, np.convolve(om * ratio, k, mode="valid"), rtol=2e-3)
    # the vibratory rotations conserve r_g I_p phi_p + r_p I_g theta_g (rigid-shaft SDOF)
    q = m.params
    dphi = blk.y[:, m.channel_index("theta_p")] - blk.y[:, m.channel_index("theta_mesh")] / 12
    dth = blk.y[:, m.channel_index("theta_g")] - blk.y[:, m.channel_index("theta_mesh")] / 36
    assert np.max(np.abs(q.r_g * q.I_p * dphi + q.r_p * q.I_g * dth)) < 1e-12
    lam = q.a * (q.r_p * dphi - q.r_g * dth)
    assert np.allclose(lam, blk.y[:, m.channel_index("dte")], rtol=1e-9, atol=1e-15)
    f = m.base_frequencies(1400.0)
    assert rel(f["f_mesh"], 12 * 1400.0 / (2 * math.pi)) < 1e-12
    assert rel(f["f_gear"], 1400.0 / 3 / (2 * math.pi)) < 1e-12


def test_divergence_raises_instead_of_nan():
    m = SpiralBevel(SpiralBevelParams(max_dte=1.05))  # the static DTE is 1.18 b
    with pytest.raises(DivergenceError):
        m.advance(m.equilibrium(), 0.0, 10, 1e-4, 1800.0, 1800.0)


@pytest.mark.parametrize("variant,ratio", [("sdof", 1.0), ("chain", 1.0)])
def test_step_halving_converges_at_fourth_order_through_contact_loss(variant, ratio):
    """Halving the step changes the DTE by < 1e-3 b (at 32 steps/period) and ~16x less per halving.

    The ratio is in the separated regime, so every period crosses the dead-zone edge twice; a
    plain RK4 step straddling the kink would converge at second order only.
    """
    errs = []
    ref = None
    for n in (128, 32, 16):
        m = SpiralBevel(SpiralBevelParams(variant=variant, steps_per_mesh=n, steps_per_mode=4))
        sp = m.speed_for_ratio(ratio)
        y = m.equilibrium()
        m.stroboscopic(y, sp, 60)
        blk = m.mesh_aligned_block(y, sp, 10, per_period=8)
        x = blk.y[:, m.channel_index("dte")] / m.params.b
        assert blk.y[:, m.channel_index("contact")].min() == 0.0       # separation happens
        if ref is None:
            ref = x
        else:
            errs.append(np.max(np.abs(x - ref)))
    assert errs[0] < 1e-3                       # 32 steps per mesh period vs 128 (0.35 um)
    assert errs[1] / errs[0] > 10.0             # fourth order: 2^4 = 16 (second order: 4)


@pytest.mark.parametrize("variant", ["sdof", "chain"])
def test_stroboscopic_fast_path_equals_the_interface_default(variant):
    """The mesh-period-aligned stroboscopic run gives the states of ``advance`` period by period."""
    m = SpiralBevel(SpiralBevelParams(variant=variant))
    sp = m.speed_for_ratio(1.0)                 # contact loss every mesh period
    y0 = m.equilibrium()
    ya, yb = y0.copy(), y0.copy()
    fast = m.stroboscopic(ya, sp, 40)
    ref = DrivetrainModel.stroboscopic(m, yb, sp, 40)
    assert fast.shape == (40, m.n_state)
    assert np.max(np.abs(fast - ref) / np.maximum(np.abs(ref), 1.0)) < 1e-9
    assert np.array_equal(fast[-1], ya)
    assert abs(m.strobe_period(sp) - 1.0 / m.base_frequencies(sp)["f_mesh"]) < 1e-15
    assert m.packed().dtype == np.float64 and m.packed() is not m.packed()


# ----------------------------------------------------------------------------- Lyapunov


def test_benettin_equals_linear_decay_rate():
    """With constant stiffness and permanent contact the LLE is the slowest modal decay rate."""
    for variant in ("sdof", "chain"):
        q = SpiralBevelParams(variant=variant, K_m_harmonics=0.0, gte_scale=0.0)
        m = SpiralBevel(q)
        sp = 1800.0
        y = m.equilibrium()
        lam = m.lyapunov(y, 0.0, 0.3, sp)
        if variant == "sdof":
            ref = -q.xi_sdof * q.omega_n
        else:
            ref = float(np.max(modal_analysis(q, "clamped").eigenvalues.real))
        assert rel(lam, ref) < 0.02, (variant, lam, ref)


def test_poincare_period_detection():
    t = np.arange(64)
    p2 = np.column_stack([np.cos(np.pi * t), np.zeros(64)])
    assert poincare_period(p2, 2.0) == 2
    p1 = np.ones((64, 2))
    assert poincare_period(p1, 1.0) == 1
    qp = np.column_stack([np.cos(2 * np.pi * 0.5**0.5 * t), np.sin(2 * np.pi * 0.5**0.5 * t)])
    assert poincare_period(qp, 2.0) == 0


# ----------------------------------------------------------------------------- Table 4 sweeps


def _grid(lo: float, hi: float, edges: list[float], coarse: float = 0.01, fine: float = 0.0025,
          half: float = 0.02) -> np.ndarray:
    """Sweep grid: ``coarse`` steps, refined to ``fine`` within ``half`` of each expected edge."""
    pts = set(np.round(np.arange(lo, hi + 1e-9, coarse), 4))
    for e in edges:
        pts |= set(np.round(np.arange(e - half, e + half + 1e-9, fine), 4))
    return np.array(sorted(p for p in pts if lo - 1e-9 <= p <= hi + 1e-9))


def _sweeps(variant: Variant, fw_edges: list[float], bw_edges: list[float]):
    m = SpiralBevel(SpiralBevelParams(variant=variant, steps_per_mesh=32, steps_per_mode=12))
    fw = frequency_sweep(m, _grid(0.46, 2.12, fw_edges), n_transient=800, n_record=60,
                         per_period=32)
    bw = frequency_sweep(m, _grid(0.46, 2.12, bw_edges)[::-1], n_transient=800, n_record=60,
                         per_period=32)
    return fw, bw


def _check(got: float, paper: float, tol: float, what: str) -> None:
    assert rel(got, paper) <= tol, f"{what}: twin {got}, paper {paper}, tolerance {tol:.1%}"


@pytest.mark.slow
def test_table4_sdof_separation_and_backside_bands():
    """Table 4, SDOF (Eq. 28, xi = 0.024), frequency ratio omega_m/omega_n^SDOF.

    Contact loss: min (lambda - e)/b < 1; back-side contact: < -1. Band edges are the first and
    last sweep points of each band (grid 0.0025 near the edges, 800 transient mesh periods per
    point; the paper drops 10000). Case E's start is the calibration target of ``gte_scale``.
    """
    fw, bw = _sweeps("sdof", [0.49, 0.51, 0.845, 1.185, 1.905, 2.095], [2.095, 0.98, 0.95, 0.49])
    sep = fw.bands("x_min", 1.0)
    assert len(sep) == 3, sep
    (d0, d1), (e0, e1), (f0, f1) = sep
    _check(d0, 0.489, 0.025, "D start")          # super-harmonic separation, forward
    _check(d1, 0.507, 0.025, "D end")
    _check(e0, 0.849, 0.01, "E start")           # primary resonance jump, forward (calibrated)
    _check(e1, 1.148, 0.05, "E end")
    _check(f0, 1.900, 0.01, "F start")           # parametric resonance, forward
    _check(f1, 2.095, 0.01, "F end")
    assert fw.bands("x_min", -1.0) == []         # no back-side contact in the forward sweep
    sepb = bw.bands("x_min", 1.0)
    assert len(sepb) == 1, sepb                  # A + A' + B: one continuous band backward
    _check(sepb[0][0], 2.095, 0.01, "A start")
    _check(sepb[0][1], 0.484, 0.02, "B end")
    back = bw.bands("x_min", -1.0)
    assert len(back) == 1, back
    _check(back[0][0], 0.973, 0.02, "A' start")  # back-side contact only in the SDOF
    _check(back[0][1], 0.937, 0.02, "A' end")


@pytest.mark.slow
def test_table4_chain_separation_bands_and_no_backside_contact():
    """Table 4, three-DOF chain (Eqs. 22-24), frequency ratio omega_m/omega_n^No.2.

    Reproduced: the forward bands D, E, F; the backward onset A, the end of B and the
    super-harmonic band C; no back-side contact anywhere (the paper's main SDOF/chain
    difference). Not reproduced: the paper's backward gap without contact loss between 1.268
    and 1.132 (the twin's separated branch continues through it), see the model doc.
    """
    fw, bw = _sweeps("chain", [0.49, 0.505, 0.86, 1.16, 1.91, 2.085],
                     [2.085, 1.30, 1.105, 0.55, 0.50])
    sep = fw.bands("x_min", 1.0)
    assert len(sep) == 3, sep
    (d0, d1), (e0, e1), (f0, f1) = sep
    _check(d0, 0.490, 0.025, "D start")
    _check(d1, 0.505, 0.025, "D end")
    _check(e0, 0.859, 0.01, "E start")
    _check(e1, 1.132, 0.05, "E end")
    _check(f0, 1.907, 0.01, "F start")
    _check(f1, 2.087, 0.01, "F end")
    sepb = bw.bands("x_min", 1.0)
    assert len(sepb) == 2, sepb
    _check(sepb[0][0], 2.087, 0.01, "A start")
    _check(sepb[0][1], 0.513, 0.08, "B end")
    _check(sepb[1][0], 0.505, 0.025, "C start")
    _check(sepb[1][1], 0.480, 0.04, "C end")
    assert fw.bands("x_min", -1.0) == [] and bw.bands("x_min", -1.0) == []
    # the backward branch below the parametric resonance is 2T (Fig. 16, zone II)
    per = {round(p.ratio, 4): p.period for p in bw.points}
    assert all(per[r] == 2 for r in (2.0, 1.9, 1.8, 1.6, 1.5, 1.4))


# ----------------------------------------------------------------------------- scenarios


def _settle(path: Path) -> tuple[SpiralBevel, np.ndarray, float]:
    """Run a scenario's settle time through its speed profile (blocks of 50 ms, 1 ms samples)."""
    sc = load_scenario(path)
    m = sc.make_model()
    y = m.initial_state()
    nominal = m.nominal_speed
    T, blk = sc.simulation.settle_time, 0.05
    n = int(round(T / blk))
    for k in range(n):
        m.advance(y, k * blk, 50, blk / 50, sc.speed.at(k * blk, nominal),
                  sc.speed.at((k + 1) * blk, nominal))
    return m, y, sc.speed.at(T, nominal)


def _regime(m: SpiralBevel, y: np.ndarray, speed: float):
    # (a short transient: the sweep steps differ from the settle run's)
    sw = frequency_sweep(m, [m.frequency_ratio(speed)], n_transient=200, n_record=300, state=y,
                         per_period=32)
    fm = m.base_frequencies(speed)["f_mesh"]
    lam_T = m.lyapunov(sw.state, 0.0, 1500 / fm, speed) / fm      # per mesh period
    return sw.points[0], lam_T


def test_scenario_periodic():
    m, y, sp = _settle(CONFIG / "spiral_bevel_periodic.yaml")
    assert abs(m.frequency_ratio(sp) - 1.2) < 1e-4
    pt, lam_T = _regime(m, y, sp)
    assert pt.period == 1
    assert pt.x_min > 1.0 and pt.separated == 0.0          # permanent drive-flank contact
    assert lam_T < -0.005                                  # paper (Table 5): LLE weakly negative


def test_scenario_period2():
    m, y, sp = _settle(CONFIG / "spiral_bevel_period2.yaml")
    assert m.params.variant == "sdof" and abs(m.frequency_ratio(sp) - 2.0) < 1e-4
    pt, lam_T = _regime(m, y, sp)
    assert pt.period == 2
    assert pt.x_min < 1.0 and pt.backside == 0.0           # contact loss, no back-side contact
    assert lam_T < -0.001


@pytest.mark.slow
def test_scenario_chaotic():
    m, y, sp = _settle(CONFIG / "spiral_bevel_chaotic.yaml")
    assert abs(m.frequency_ratio(sp) - 1.125) < 1e-4
    pt, lam_T = _regime(m, y, sp)
    assert pt.period == 0
    assert lam_T > 0.005                                   # paper (Table 6): LLE > 0
    assert -1.0 < pt.x_min < 1.0                           # deep contact loss, no back-side
    # the same speed reached from rest gives the mildly separated period-1 branch instead
    y0 = m.initial_state()
    m.stroboscopic(y0, sp, 1500)
    pt0, lam0 = _regime(m, y0, sp)
    assert pt0.period == 1 and lam0 < 0.0

"""Dual rotor (Chen, Hou et al. 2024): FE pieces, bearing, calibration, reduction, C2 line."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg as sla

from oracles.dual_rotor import dr_jac, dr_rhs, hertz_force_numpy
from rotor_twin.config import build, load_scenario
from rotor_twin.errors import ConfigError
from rotor_twin.models.base import DivergenceError
from rotor_twin.models.dual_rotor import DualRotor, DualRotorParams
from rotor_twin.models.dual_rotor.equations import hertz_force, hertz_tangent
from rotor_twin.models.dual_rotor.fe import CASING, LP, Component, Disk, Section, Support, assemble
from rotor_twin.models.dual_rotor.params import ball_table
from rotor_twin.models.dual_rotor.studies import campbell, critical_speeds, unbalance_response
from rotor_twin.models.registry import model_class

CONFIG = Path(__file__).resolve().parents[3] / "config"


@pytest.fixture(scope="module")
def model() -> DualRotor:
    return DualRotor()


def _orders(z: np.ndarray, theta: np.ndarray, ks: np.ndarray) -> np.ndarray:
    """Order-tracked amplitudes |Z_k| of the complex signal z at orders k/10 of the LP angle."""
    w = np.hanning(len(z))
    zz = z - np.sum(w * z) / w.sum()
    E = np.exp(-1j * np.outer(ks / 10.0, theta))
    return np.abs(E @ (w * zz)) / w.sum()


def _run(m: DualRotor, w_start: float, w_end: float, settle: float, duration: float,
         fs: float = 10000.0):
    y = m.initial_state()
    dt = 1.0 / fs
    if settle > 0:
        m.advance(y, -settle, int(settle * fs), dt, w_start, w_start)
    return m.advance(y, 0.0, int(duration * fs), dt, w_start, w_end), y


# ------------------------------------------------------------------------ finite elements
def test_beam_elements_match_simply_supported_beam_and_timoshenko_is_softer():
    L_, D = 1.0, 0.05
    E, rho = 2.07e11, 7850.0
    z = np.linspace(0, L_, 21)
    A, I = math.pi * D**2 / 4, math.pi * D**4 / 64
    exact = [(k * math.pi / L_)**2 * math.sqrt(E * I / (rho * A)) for k in (1, 2, 3)]
    freqs = {}
    for tim in (False, True):
        a = assemble([Component("b", CASING, z, Section(D, 0.0, E, rho))], [], [], timoshenko=tim)
        free = np.setdiff1d(np.arange(a.n), [0, 1, a.n - 4, a.n - 3])
        w2 = sla.eigh(a.K[np.ix_(free, free)], a.M[np.ix_(free, free)], eigvals_only=True)
        freqs[tim] = np.sqrt(w2[::2][:3])
    # Euler-Bernoulli with rotary inertia: Rayleigh correction 1 - (kπ r_g / L)²/2
    rg = D / 4
    for k, (f, fe) in enumerate(zip(freqs[False], exact), start=1):
        assert f == pytest.approx(fe * (1 - 0.5 * (k * math.pi * rg / L_)**2), rel=2e-3)
    assert np.all(freqs[True] < freqs[False])
    assert freqs[True][2] / freqs[False][2] < 0.99  # shear matters for the 3rd mode


def test_gyroscopic_sign_forward_whirl_stiffens():
    # overhung disk on a short cantilever: forward frequency rises, backward falls with spin
    z = np.array([0.0, 0.3])
    comp = Component("r", LP, z, Section(0.04, 0.0))
    disk = Disk(node=1, m=10.0, Id=0.5, Ip=1.0)
    a = assemble([comp], [disk], [Support("g", 0, -1, 1e12, 0.0)])
    a.K[2, 2] += 1e12  # clamp the slopes at the root
    a.K[3, 3] += 1e12
    n = a.n
    f = []
    for W in (0.0, 500.0):
        A = np.block([[np.zeros((n, n)), np.eye(n)],
                      [-np.linalg.solve(a.M, a.K), -np.linalg.solve(a.M, W * a.G_L)]])
        lam = np.linalg.eigvals(A)
        f.append(np.sort(lam.imag[lam.imag > 1.0])[:2])
    assert f[1][0] < f[0][0] - 1.0 and f[1][1] > f[0][1] + 1.0


# ------------------------------------------------------------------------ bearing
def hertz_force_jac(dx, dy, th, Cb, n, d0, Nb, f, J):
    """equations.hertz_tangent in the (out, J) form: force into f, ∂F/∂Δ into J; balls in
    contact (equations.hertz_force)."""
    ball = ball_table(Nb)
    c, s = math.cos(th), math.sin(th)
    f[0], f[1], J[0, 0], J[0, 1], J[1, 1], _, _ = hertz_tangent(dx, dy, c, s, Cb, n, d0, ball)
    J[1, 0] = J[0, 1]
    return hertz_force(dx, dy, c, s, Cb, n, d0, n == 1.5, ball)[2]


def hertz_force_dtheta(dx, dy, th, Cb, n, d0, Nb, g):
    """∂F/∂θ_c of equations.hertz_tangent into g."""
    g[:] = hertz_tangent(dx, dy, math.cos(th), math.sin(th), Cb, n, d0, ball_table(Nb))[5:]


def test_hertz_force_numpy_jacobian_and_clearance():
    Cb, n, d0, Nb = 1e10, 1.5, 4e-6, 13
    f = np.empty(2)
    J = np.empty((2, 2))
    dx, dy, th = 9e-6, -5e-6, 0.3
    nc = hertz_force_jac(dx, dy, th, Cb, n, d0, Nb, f, J)
    Fx, Fy = hertz_force_numpy(dx, dy, th, Cb, n, d0, Nb)
    assert nc > 0 and f == pytest.approx([float(Fx), float(Fy)], rel=1e-12)
    h = 1e-11
    for k, (ddx, ddy) in enumerate(((h, 0.0), (0.0, h))):
        Fp = np.array(hertz_force_numpy(dx + ddx, dy + ddy, th, Cb, n, d0, Nb))
        Fm = np.array(hertz_force_numpy(dx - ddx, dy - ddy, th, Cb, n, d0, Nb))
        assert J[:, k] == pytest.approx((Fp - Fm) / (2 * h), rel=1e-5)
    g = np.empty(2)
    hertz_force_dtheta(dx, dy, th, Cb, n, d0, Nb, g)
    Fp = np.array(hertz_force_numpy(dx, dy, th + 1e-7, Cb, n, d0, Nb))
    Fm = np.array(hertz_force_numpy(dx, dy, th - 1e-7, Cb, n, d0, Nb))
    assert g == pytest.approx((Fp - Fm) / 2e-7, rel=1e-5)
    # inside the clearance: no force
    assert hertz_force_jac(3e-6, 0.0, th, Cb, n, d0, Nb, f, J) == 0 and not f.any()
    # 3/2 law: doubling the compression of a single ball multiplies its load by 2^1.5
    F1 = hertz_force_numpy(d0 + 1e-6, 0.0, 0.0, Cb, n, d0, 3)[0]
    F2 = hertz_force_numpy(d0 + 2e-6, 0.0, 0.0, Cb, n, d0, 3)[0]
    assert F2 / F1 == pytest.approx(2**1.5, rel=1e-12)


# ------------------------------------------------------------------------ calibration
def test_linear_critical_speeds_meet_the_paper_resonances(model):
    """P1 (HP-excited) at ω₁ ≈ 160 rad/s, P2 (LP-excited) at ω₁ ≈ 190 rad/s (Sect. 4.1)."""
    cs = critical_speeds(model)
    assert model.assembly.n == 284  # 71 nodes x 4 DOF (Sect. 2)
    assert cs.HP[0] == pytest.approx(160.0, abs=3.0)
    assert cs.LP[0] == pytest.approx(190.0, abs=3.0)
    # the same forward mode (≈ 191 rad/s) is met by both lines: ω₂ at P1 ≈ ω₁ at P2
    assert model.params.lam * cs.HP[0] == pytest.approx(cs.LP[0], rel=0.02)
    nf = model.natural_frequencies()
    assert nf["crit_LP_1"] == pytest.approx(cs.LP[0] / (2 * math.pi))


# ------------------------------------------------------------------------ reduction
def test_reduced_eigenfrequencies_and_unbalance_response_match_full_model(model):
    r = campbell(model, np.array([190.0]), k=10)[0]
    f = campbell(model, np.array([190.0]), k=10, reduced=False)[0]
    assert np.max(np.abs(r.freq / f.freq - 1)) < 1e-3
    assert np.allclose(r.zeta, f.zeta, rtol=0.02, atol=2e-4)
    for w in (160.0, 190.0, 205.7):
        a = unbalance_response(model, w)
        b = unbalance_response(model, w, reduced=False)
        for k in a:
            assert abs(a[k] / b[k] - 1) < 5e-3, (w, k)


@pytest.mark.slow
def test_nonlinear_response_converged_in_the_number_of_modes(model):
    """The default 16 modes vs 48 modes: same C2 response (Eq. 18 RMS) within 1 %."""
    big = DualRotor(DualRotorParams(n_modes=48))
    out = []
    for m in (model, big):
        blk, _ = _run(m, 205.7, 205.7, 2.0, 1.0)
        i = m.channel_index("x_LPT")
        j = m.channel_index("Fx_IS")
        x, y = blk.y[:, i], blk.y[:, i + 1]
        fx, fy = blk.y[:, j], blk.y[:, j + 1]
        out.append((np.sqrt(np.mean((x - x.mean())**2 + (y - y.mean())**2)),
                    np.sqrt(np.mean((fx - fx.mean())**2 + (fy - fy.mean())**2))))
    assert out[0][0] == pytest.approx(out[1][0], rel=0.01)
    assert out[0][1] == pytest.approx(out[1][1], rel=0.01)


# ------------------------------------------------------------------------ integration
def test_step_halving_changes_the_response_by_less_than_1e_4(model):
    dt = 1e-4
    n0 = model.substeps(dt)
    fine = DualRotor(DualRotorParams(h_max=dt / (2 * n0)))
    assert fine.substeps(dt) == 2 * n0  # the step really is halved
    res = []
    for m in (model, fine):
        blk, _ = _run(m, 205.7, 205.7, 0.0, 0.3)
        res.append(blk.y[:, m.channel_index("x_LPT")])
    scale = np.max(np.abs(res[1]))
    err = np.max(np.abs(res[0] - res[1]))
    assert 0.0 < err < 1e-4 * scale


def test_rhs_numpy_and_jacobian_agree_with_compiled(model):
    rng = np.random.default_rng(3)
    y = model.initial_state()
    y[:model.r] += 1e-6 * rng.normal(size=model.r)
    y[model.r:2 * model.r] += 1e-4 * rng.normal(size=model.r)
    y[-3:] = [0.4, 1.1, 2.0]
    dy = np.empty_like(y)
    s = 205.7
    p = model.packed()
    dr_rhs(0.0, y, s, p, dy)
    assert dy == pytest.approx(model.rhs_numpy(0.0, y, s), rel=1e-9, abs=1e-9 * np.abs(dy).max())
    T = model.T  # push the inter-shaft bearing into contact for the Jacobian check
    q_contact = np.linalg.lstsq(T, np.array([8e-6, 3e-6]), rcond=None)[0]
    y[:model.r] += q_contact
    J = np.empty((len(y), len(y)))
    dr_jac(0.0, y, s, p, J)
    Jn = np.empty_like(J)
    f1, f0 = np.empty_like(y), np.empty_like(y)
    for k in range(len(y)):
        h = 1e-9 if k < 2 * model.r else 1e-7
        yp, ym = y.copy(), y.copy()
        yp[k] += h
        ym[k] -= h
        dr_rhs(0.0, yp, s, p, f1)
        dr_rhs(0.0, ym, s, p, f0)
        Jn[:, k] = (f1 - f0) / (2 * h)
    assert np.max(np.abs(J - Jn)) < 1e-5 * np.max(np.abs(J))


def test_contract_channels_shafts_registry_and_errors(model):
    assert model_class("dual_rotor") is DualRotor
    names = [c.name for c in model.channels]
    assert len(names) == len(set(names))
    for req in ("x_S1", "Fx_S4", "dx_IS", "Fx_IS", "x_LPT", "theta_LP", "Omega_HP"):
        assert req in names
    assert [s.name for s in model.shafts] == ["LP", "HP"]
    blk = model.advance(model.initial_state(), 0.0, 50, 1e-4, 150.0, 160.0)
    assert blk.y.shape == (50, len(names))
    assert blk.y[-1, model.channel_index("Omega_HP")] == pytest.approx(1.2 * 160.0)
    bf = model.base_frequencies(200.0)
    assert bf["f_HP"] == pytest.approx(1.2 * bf["f_LP"]) and bf["f_cage"] == pytest.approx(
        1.1 * bf["f_LP"])
    tiny = DualRotor(DualRotorParams(x_max=1e-7))
    with pytest.raises(DivergenceError):
        tiny.advance(tiny.initial_state(), 0.0, 5000, 1e-4, 190.0, 190.0)
    with pytest.raises(ConfigError, match="d_LP"):
        build(DualRotorParams, {"d_LP": 0.08}, "model.params")
    with pytest.raises(ConfigError, match="delta0"):
        build(DualRotorParams, {"delta0": -1e-6}, "model.params")


# ------------------------------------------------------------------------ the paper's C2 line
def test_scenario_C2_is_periodic_and_carries_2w1_minus_w2(model):
    """Point A4 (ω₁ = 205.7 rad/s): periodic with T₀ = 10 LP revolutions; 2ω₁ − ω₂ is the
    largest line besides ω₁, ω₂ in the bearing force and at the LPT disk (Sect. 4.3.2)."""
    sc = load_scenario(CONFIG / "dual_rotor_combination_C2.yaml")
    m = sc.make_model()
    w = sc.speed.value
    assert w is not None  # a constant-speed scenario
    blk, y = _run(m, w, w, sc.simulation.settle_time, 2.0)
    th = blk.y[:, m.channel_index("theta_LP")]
    ks = np.arange(-40, 41)
    other = ~np.isin(ks, [0, 10, 12])
    for name in ("x_LPT", "Fx_IS", "dx_IS"):
        i = m.channel_index(name)
        A = _orders(blk.y[:, i] + 1j * blk.y[:, i + 1], th, ks)
        k_best = ks[other][np.argmax(A[other])]
        assert k_best == 8, (name, k_best)
        assert A[ks == 8][0] > 2.0 * np.sort(A[other])[-2], name
    # stroboscopic at the base period T0 = 20π/ω₁: the orbit repeats (periodic, not chaotic)
    i = m.channel_index("x_LPT")
    x = blk.y[:, i]
    T0 = 20 * math.pi / w
    t = blk.t - blk.t[0]
    pts = np.interp(np.arange(0.0, t[-1], T0), t, x)
    assert np.ptp(pts) < 0.02 * np.ptp(x)
    lam = m.lyapunov(y, 2.0, 1.0, w)
    assert lam < 0.0


@pytest.mark.slow
def test_scenario_ramp_200_210_shows_2w1_minus_w2_throughout():
    """Ramp ω₁ = 200 → 210 rad/s (region C2): in every 2 s window the 2ω₁ − ω₂ order (0.8) is
    the largest line of the LPT displacement besides ω₁ and ω₂, and grows towards 210 rad/s."""
    sc = load_scenario(CONFIG / "dual_rotor_ramp_200_210.yaml")
    m = sc.make_model()
    assert sc.speed.start is not None and sc.speed.end is not None  # a ramp scenario
    blk, _ = _run(m, sc.speed.start, sc.speed.end, sc.simulation.settle_time,
                  sc.simulation.duration)
    fs = sc.simulation.sample_rate
    W = int(sc.diagnostics.window * fs)
    th = blk.y[:, m.channel_index("theta_LP")]
    ks = np.arange(-40, 41)
    other = ~np.isin(ks, [0, 10, 12])
    amp = []
    for name in ("x_LPT", "Fx_IS"):
        i = m.channel_index(name)
        z = blk.y[:, i] + 1j * blk.y[:, i + 1]
        for s in range(0, len(z) - W + 1, W):
            A = _orders(z[s:s + W], th[s:s + W], ks)
            assert ks[other][np.argmax(A[other])] == 8, (name, s / fs)
            if name == "x_LPT":
                amp.append(A[ks == 8][0])
    assert amp[-1] > 1.5 * amp[0]

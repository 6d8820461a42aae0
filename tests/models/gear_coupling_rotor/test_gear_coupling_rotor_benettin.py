"""The gear-coupling Benettin kernel (gear_coupling_rotor.kernel.gc_benettin) against the oracle.

``GearCouplingRotor.lyapunov`` (Brommundt 2004, eq. (1) and its tangent dynamics) runs its own
Benettin kernel: state, tangent vector and RK4 stages in registers, J·v written from the
formulas of the Jacobian, and one pass that returns the log-growth at the discard point and at
the end. It must reproduce the array-form ``benettin(gc_rhs, gc_jac, ...)`` of the oracles (on
the independent array form of eq. (1)) run twice (the discard span from a copy of the state,
then the whole span). The old path is rebuilt here (``_old_lyapunov``,
the formula of the method before the change) and both must give the same exponent and the same
advanced state to round-off, on the quasi-periodic torus, on the 4:5 locked orbit (which touches
sticking every cycle) and on the growing transient from the unstable stationary point of the
limit-cycle scenario (a positive exponent; there is no chaotic gear-coupling scenario). The
kernel itself is checked on the branches of the friction gain (series below z = 1e-4 and 1e-3,
tanh above) and for other renormalisation intervals and discard points; divergence of the
tangent dynamics must still raise ``DivergenceError``.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from oracles.gear_coupling_rotor import gc_jac, gc_rhs
from oracles.rk4 import benettin
from rotor_twin.config import load_scenario
from rotor_twin.models.base import DivergenceError
from rotor_twin.models.gear_coupling_rotor import GearCouplingRotor
from rotor_twin.models.gear_coupling_rotor.kernel import gc_benettin

CONFIG = Path(__file__).resolve().parents[3] / "config"
RTOL = 1e-9  # round-off (the kernels are in fact bit-identical on x86-64)


def _scenario(name: str, blocks: int):
    """Scenario model, its speed and its state after ``blocks`` blocks of 50 ms of advance()."""
    sc = load_scenario(CONFIG / f"{name}.yaml")
    model = sc.make_model()
    s = sc.speed.at(0.0, model.nominal_speed)
    y = model.initial_state()
    for k in range(blocks):
        model.advance(y, 0.05 * k, 500, 1e-4, s, s)
    return model, y, s


def _old_lyapunov(model: GearCouplingRotor, state: np.ndarray, t0: float, duration: float,
                  speed: float, discard: float = 0.2) -> float:
    """GearCouplingRotor.lyapunov before gc_benettin: the shared benettin, run twice."""
    h = model.h_stiff
    n = max(40, 20 * int(math.ceil(duration / h / 20)))
    h = duration / n
    n1 = 20 * int(discard * n / 20)
    s = float(speed)
    v0 = np.array([1.0, 1.0, max(s, 1.0), max(s, 1.0), 0.0])
    y = np.array(state, dtype=np.float64)
    p = model.packed()
    lam1 = 0.0
    if n1 > 0:
        lam1, ok1 = benettin(gc_rhs, gc_jac, y.copy(), float(t0), h, n1, 20, p, s, v0)
        if not ok1:
            raise DivergenceError(model.name, t0, "tangent dynamics diverged")
    lam, ok = benettin(gc_rhs, gc_jac, y, float(t0), h, n, 20, p, s, v0)
    if not ok or not np.all(np.isfinite(y)):
        raise DivergenceError(model.name, t0 + duration, "tangent dynamics diverged")
    state[:] = y
    return float((lam * n - lam1 * n1) / (n - n1))


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a - b) / np.maximum(np.abs(a), 1e-300)))


@pytest.mark.parametrize("name, blocks, duration, sign", [
    ("gear_coupling_torus", 10, 0.4, 0),        # quasi-periodic: exponent ~ 0
    ("gear_coupling_lock_4_5", 10, 0.4, -1),    # locked orbit: negative Floquet rate
    ("gear_coupling_limit_cycle", 0, 0.2, 1),   # leaving the unstable stationary point: > 0
])
def test_lyapunov_reproduces_the_generic_benettin_run_twice(name, blocks, duration, sign):
    model, y0, s = _scenario(name, blocks)
    ya, yb = y0.copy(), y0.copy()
    lam_old = _old_lyapunov(model, ya, 0.0, duration, s)
    lam_new = model.lyapunov(yb, 0.0, duration, s)
    assert abs(lam_new - lam_old) <= RTOL * abs(lam_old)
    assert _rel(ya, yb) < RTOL  # the state is advanced identically ...
    assert not np.array_equal(yb, y0)  # ... by the duration
    if sign > 0:
        assert lam_new > 10.0  # the growth phase is exercised (sigma_max of (10), (11) > 0)
    elif sign < 0:
        assert lam_new < -1.0
    else:
        assert abs(lam_new) < 5.0


@pytest.mark.parametrize("z", [0.0, 5e-5, 5e-4, 5e-3, 30.0])
@pytest.mark.parametrize("n_steps, n1, every", [(60, 20, 20), (60, 0, 20), (60, 60, 20),
                                                (63, 30, 7), (40, 13, 1)])
def test_kernel_on_the_friction_gain_branches(z, n_steps, n1, every):
    """From a state with slip velocity v = z v*: acc1 = benettin(n1 steps) n1 h, acc = ... n h."""
    model, y0, s = _scenario("gear_coupling_lock_4_5", 2)
    P = model.params
    a = 0.7
    y = y0.copy()
    y[2] = -s * y[1] + z * P.v_star * math.cos(a)  # w = (x' + Ω y, y' - Ω x) = z v* (cos a, sin a)
    y[3] = s * y[0] + z * P.v_star * math.sin(a)
    h = model.h_stiff
    p = model.packed()
    v0 = np.array([0.3, -1.0, 0.5 * s, 2.0 * s, 0.25])  # non-zero Φ-component: J_24, J_34 count
    yk = y.copy()
    acc1, acc, fail = gc_benettin(yk, h, n_steps, n1, every, p, s, v0)
    assert fail == -1
    yg = y.copy()
    lam, ok = benettin(gc_rhs, gc_jac, yg, 0.0, h, n_steps, every, p, s, v0)
    assert ok
    assert abs(acc / (n_steps * h) - lam) <= RTOL * abs(lam)
    assert _rel(yg, yk) < RTOL
    if n1 > 0:
        lam1, ok1 = benettin(gc_rhs, gc_jac, y.copy(), 0.0, h, n1, every, p, s, v0)
        assert ok1
        assert abs(acc1 / (n1 * h) - lam1) <= RTOL * abs(lam1)
    else:
        assert acc1 == 0.0


def test_diverging_tangent_dynamics_raise_and_leave_the_state():
    model, y0, s = _scenario("gear_coupling_torus", 1)
    for k, value in ((3, math.inf), (4, math.nan)):  # non-finite slip velocity; angle
        bad = y0.copy()
        bad[k] = value
        keep = bad.copy()
        with pytest.raises(DivergenceError, match="tangent dynamics diverged"):
            _old_lyapunov(model, bad.copy(), 0.0, 0.01, s)
        with pytest.raises(DivergenceError, match="tangent dynamics diverged"):
            model.lyapunov(bad, 0.0, 0.01, s)
        assert np.array_equal(bad, keep, equal_nan=True)
    # the kernel reports the renormalisation at which |v| stopped being finite
    bad = y0.copy()
    bad[3] = math.inf
    _, _, fail = gc_benettin(bad, model.h_stiff, 100, 20, 20, model.packed(), s,
                             np.array([1.0, 1.0, s, s, 0.0]))
    assert fail == 20

"""Real-time factor of the spiral bevel model (paper 003) at a 10 kHz output rate.

Run: ``.venv/bin/python benchmarks/bench_spiral_bevel.py``. Prints

* for the benchmarked scenario (``config/spiral_bevel_chaotic.yaml`` at its final speed, the
  chaotic contact-loss attractor) the CPU time per simulated second of the model's scalar-state
  block kernel (``rotor_twin.models.spiral_bevel.kernel``, what ``advance`` runs) and of the
  generic array integrator of the test oracle ``tests/oracles/switched_rk4.py`` (same steps,
  same results to the bit), with the RK4 step and event counts;
* for both variants and a few pinion speeds, the simulated seconds per CPU second of ``advance``
  and, for a short window, the agreement with ``scipy.integrate.solve_ivp`` (Radau, the paper's
  integrator family) on ``rhs_numpy`` (an array adapter over the compiled equations).

CPU time (``time.process_time``), best of a few runs: the machine is shared.
"""
from __future__ import annotations

import importlib
import math
import sys
import time
from pathlib import Path
from typing import Literal

import numpy as np
from scipy.integrate import solve_ivp

from rotor_twin.config import load_scenario
from rotor_twin.models.spiral_bevel import SpiralBevel, SpiralBevelParams

Variant = Literal["sdof", "chain"]
ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / "config"


def realtime_factor(variant: Variant, ratio: float, seconds: float = 5.0,
                    rate: float = 10_000.0) -> float:
    m = SpiralBevel(SpiralBevelParams(variant=variant))
    sp = m.speed_for_ratio(ratio)
    y = m.equilibrium()
    m.advance(y, 0.0, 100, 1.0 / rate, sp, sp)            # compile
    n = int(seconds * rate)
    t = time.process_time()
    m.advance(y, 0.0, n, 1.0 / rate, sp, sp)
    return seconds / (time.process_time() - t)  # CPU time: robust to other load


def kernel_vs_generic(seconds: float = 2.0, rate: float = 10_000.0, repeats: int = 5) -> dict:
    """CPU ms per simulated second of the scalar and of the generic kernel (chaotic scenario)."""
    sys.path.insert(0, str(ROOT / "tests"))   # the generic kernel is a test oracle
    generic_kernels = importlib.import_module("oracles.spiral_bevel").generic_kernels
    sc = load_scenario(CONFIG / "spiral_bevel_chaotic.yaml")
    m = sc.make_model()
    sp = sc.speed.end
    dt = 1.0 / rate
    y = m.equilibrium()
    m.advance(y, 0.0, int(0.5 * rate), dt, sp, sp)        # onto the attractor (and compile)
    w = m.params.omega_n
    s = m.nd_speed(sp)
    sub = max(1, math.ceil(w * dt / m._h_max(s) - 1e-9))
    n = int(seconds * rate)
    Y = np.empty((n, len(m.channels)))
    out = {"substeps": sub, "steps_per_s": sub * rate}
    p = m.packed()
    for name, blk in (("generic", generic_kernels(m.params.variant)[0]), ("kernel", m._block)):
        blk(y.copy(), m.region(y), 0.0, w * dt, 10, sub, p, s, s, Y, 1e3, m.n_state - 1, 4, False)
        best = math.inf
        for _ in range(repeats):
            yy = y.copy()
            t = time.process_time()
            res = blk(yy, m.region(yy), 0.0, w * dt, n, sub, p, s, s, Y, 1e3, m.n_state - 1, 4,
                      False)
            best = min(best, time.process_time() - t)
        out[name] = 1e3 * best / seconds
        out["events_per_s"] = res[2] / seconds
    return out


def radau_agreement(variant: Variant, ratio: float, periods: int = 20) -> float:
    m = SpiralBevel(SpiralBevelParams(variant=variant, steps_per_mesh=64))
    sp = m.speed_for_ratio(ratio)
    T = m.strobe_period(sp)
    y0 = m.equilibrium()
    y = y0.copy()
    blk = m.advance(y, 0.0, periods * 8, T / 8, sp, sp)
    sol = solve_ivp(lambda t, x: m.rhs_numpy(t, x, sp), (0.0, periods * T), y0, method="Radau",
                    t_eval=blk.t, rtol=1e-10, atol=1e-12)
    lam = (sol.y[0] - sol.y[1]) if variant == "chain" else sol.y[0]
    return float(np.max(np.abs(lam * m.params.b - blk.y[:, 0])) / m.params.b)


if __name__ == "__main__":
    k = kernel_vs_generic()
    print(f"chaotic scenario, chain at its final speed, 10 kHz output ({k['substeps']} RK4 "
          f"steps per sample, {k['steps_per_s']:,.0f} steps and {k['events_per_s']:,.0f} located "
          f"edges per "
          f"simulated s): scalar kernel {k['kernel']:.2f} ms CPU per simulated s "
          f"({1e3 / k['kernel']:.0f} x real time), generic switched_block {k['generic']:.2f} ms "
          f"({1e3 / k['generic']:.0f} x), speed-up {k['generic'] / k['kernel']:.2f} x")
    for variant in ("sdof", "chain"):
        for ratio in (0.5, 1.0, 1.2, 2.0):
            f = realtime_factor(variant, ratio)
            print(f"{variant:5s} omega_m/omega_ref = {ratio:4.2f}: {f:7.1f} x real time at 10 kHz "
                  "(CPU)")
        print(f"{variant:5s} max |DTE - Radau| / b over 20 mesh periods at 1.2: "
              f"{radau_agreement(variant, 1.2):.2e}")

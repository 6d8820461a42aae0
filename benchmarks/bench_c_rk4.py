"""Gear-coupling rotor: the twin's compiled RK4 kernel against a plain C RK4 of the same equations.

Side by side in one process, same equations (Brommundt 2004 eq. (1)), same fixed step
h = ``h_max`` (25 µs), same number of steps, same settled start on the self-excited limit cycle
(``config/gear_coupling_limit_cycle.yaml``, where the coupling never sticks, so the fixed step is
stable):

* **C**: ``benchmarks/c/gc_rk4.c``, the 4-state nondimensional form (scaling of eq. (4)),
  compiled now with ``gcc -O3 -march=native`` and called through ctypes once for the whole span;
* **twin kernel**: ``rotor_twin.models.gear_coupling_rotor.kernel.gc_rk4_block``, the kernel that
  ``GearCouplingRotor.advance`` calls (5 SI states, 13 SI output channels per sample), in its
  fixed-step mode (``capped=False``: the stability cap is not evaluated, every step is h_max, as
  in the C file). The target is judged on this line. Same equations, same steps, same results
  to round-off, but not the same count of library calls: the kernel evaluates cos Φ, sin Φ once
  per distinct angle (2 pairs per step at constant speed, the C file 4), so part of its lead
  over C is that saving, not code generation (the numba scalar-state port below does what the C
  file does);
* **twin kernel, capped**: the same kernel exactly as ``advance`` runs it (``capped=True``: the
  step cap of ``equations.step_cap``, skipped where the slip velocity is safely above the
  sticking range; on this limit cycle it never binds, so the steps are the same and the
  difference is the cost of the cap);
* **generic shared kernel**: the array-form ``rk4_block`` of ``tests/oracles/rk4.py`` with the
  model's ``gc_rhs`` / ``gc_out`` passed as numba first-class functions (state and stages in small
  arrays; what ``advance`` used before its own kernel);
* **numba inlined**: a line-by-line numba port of the C file (same 4-state form, rhs inlined), to
  separate numba's code generation from the cost of calling the rhs through a function pointer;
* **numba scalar-state**: the same port with the state and the RK stages held in scalar locals
  (no arrays inside the step): what numba reaches when nothing goes through memory;
* **model.advance**: the model's real block integrator (``gc_rk4_block`` with the stability-capped
  step, plus the divergence checks and the time vector) over the same span, for context.

The trajectories are compared sample by sample (x, y, x', y' at 10 kHz) so the comparison is
honest: same equations, same arithmetic, agreement to round-off. Kernel speed is RHS
evaluations per second (4 per RK4 step), best of a few repeats (least disturbed by the load).
"""
from __future__ import annotations

import ctypes
import math
import shutil
import subprocess
import sys

import numpy as np
from numba import njit

from benchmarks.common import REPO, Context, best_of, fmt, timed

NAME = "c_rk4"
TITLE = "gear-coupling kernel: numba vs plain C RK4"
C_SOURCE = REPO / "benchmarks" / "c" / "gc_rk4.c"
CFLAGS = ["-O3", "-march=native", "-shared", "-fPIC"]
AGREE_TOL = 1e-6  # max |difference| over the span, in units of e_R (x, y) and v_R (x', y')


def nondimensional_coefficients(params, speed: float, phi0: float) -> np.ndarray:
    """The 12 coefficients of gc_rk4.c, computed from ``GearCouplingParams`` (eq. (4) scaling)."""
    P = params
    wR, eR, vR, W, m = P.omega_R, P.e_R, P.v_R, P.W, P.m
    return np.array([
        P.d_x / (m * wR), P.d_y / (m * wR), P.G / m,
        P.k_x / P.k_R, P.k_y / P.k_R, P.a_x / eR, P.a_y / eR,
        P.M_F / (P.l2 * W), P.v_star / vR,
        P.e_U * P.m_u * speed ** 2 / W, speed / wR, phi0,
    ])


@njit(cache=True)
def _gain(v, vs):  # pragma: no cover
    z = v / vs
    if z < 1e-4:
        return (1.0 - z * z / 3.0) / vs
    return math.tanh(z) / v


@njit(cache=True)
def _rhs(tau, u, c, tau0, du):  # pragma: no cover
    nu = c[10]
    w1 = u[2] + nu * u[1]
    w2 = u[3] - nu * u[0]
    v = math.sqrt(w1 * w1 + w2 * w2)
    f = c[7] * _gain(v, c[8])
    ph = c[11] + nu * (tau - tau0)
    du[0] = u[2]
    du[1] = u[3]
    du[2] = c[9] * math.cos(ph) - c[0] * u[2] - nu * c[2] * u[3] - c[3] * (u[0] - c[5]) - f * w1
    du[3] = (c[9] * math.sin(ph) - 1.0 - c[1] * u[3] + nu * c[2] * u[2] - c[4] * (u[1] - c[6])
             - f * w2)


@njit(cache=True)
def numba_rk4_inlined(c, u, tau0, h, n_steps, out_every, out):  # pragma: no cover
    """Line-by-line numba port of ``gc_rk4`` in gc_rk4.c (rhs inlined by numba)."""
    k1 = np.empty(4)
    k2 = np.empty(4)
    k3 = np.empty(4)
    k4 = np.empty(4)
    tmp = np.empty(4)
    row = 0
    for i in range(n_steps):
        tau = tau0 + i * h
        _rhs(tau, u, c, tau0, k1)
        for q in range(4):
            tmp[q] = u[q] + 0.5 * h * k1[q]
        _rhs(tau + 0.5 * h, tmp, c, tau0, k2)
        for q in range(4):
            tmp[q] = u[q] + 0.5 * h * k2[q]
        _rhs(tau + 0.5 * h, tmp, c, tau0, k3)
        for q in range(4):
            tmp[q] = u[q] + h * k3[q]
        _rhs(tau + h, tmp, c, tau0, k4)
        for q in range(4):
            u[q] += h / 6.0 * (k1[q] + 2.0 * k2[q] + 2.0 * k3[q] + k4[q])
        if not (np.isfinite(u[0]) and np.isfinite(u[1]) and np.isfinite(u[2])
                and np.isfinite(u[3])):
            return i
        if (i + 1) % out_every == 0:
            for q in range(4):
                out[row, q] = u[q]
            row += 1
    return n_steps


@njit(inline="always")
def _rhs_scalar(tau, a, b, ad, bd, c, tau0):  # pragma: no cover
    nu = c[10]
    w1 = ad + nu * b
    w2 = bd - nu * a
    v = math.sqrt(w1 * w1 + w2 * w2)
    f = c[7] * _gain(v, c[8])
    ph = c[11] + nu * (tau - tau0)
    return (ad, bd,
            c[9] * math.cos(ph) - c[0] * ad - nu * c[2] * bd - c[3] * (a - c[5]) - f * w1,
            c[9] * math.sin(ph) - 1.0 - c[1] * bd + nu * c[2] * ad - c[4] * (b - c[6]) - f * w2)


@njit(cache=True)
def numba_rk4_scalar(c, u, tau0, h, n_steps, out_every, out):  # pragma: no cover
    """The same RK4 with the state and stages in scalar locals (no arrays in the step)."""
    a, b, ad, bd = u[0], u[1], u[2], u[3]
    row = 0
    j = 0
    hh = 0.5 * h
    for i in range(n_steps):
        tau = tau0 + i * h
        k1 = _rhs_scalar(tau, a, b, ad, bd, c, tau0)
        k2 = _rhs_scalar(tau + hh, a + hh * k1[0], b + hh * k1[1], ad + hh * k1[2],
                         bd + hh * k1[3], c, tau0)
        k3 = _rhs_scalar(tau + hh, a + hh * k2[0], b + hh * k2[1], ad + hh * k2[2],
                         bd + hh * k2[3], c, tau0)
        k4 = _rhs_scalar(tau + h, a + h * k3[0], b + h * k3[1], ad + h * k3[2],
                         bd + h * k3[3], c, tau0)
        a += h / 6.0 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0])
        b += h / 6.0 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1])
        ad += h / 6.0 * (k1[2] + 2.0 * k2[2] + 2.0 * k3[2] + k4[2])
        bd += h / 6.0 * (k1[3] + 2.0 * k2[3] + 2.0 * k3[3] + k4[3])
        if not (np.isfinite(a) and np.isfinite(b) and np.isfinite(ad) and np.isfinite(bd)):
            return i
        j += 1
        if j == out_every:
            j = 0
            out[row, 0] = a
            out[row, 1] = b
            out[row, 2] = ad
            out[row, 3] = bd
            row += 1
    u[0], u[1], u[2], u[3] = a, b, ad, bd
    return n_steps


def compile_c(ctx: Context):
    """Compile gc_rk4.c into a shared library in the scratch folder; None if gcc is missing."""
    gcc = shutil.which("gcc")
    if gcc is None:
        ctx.note("gcc not found: the C reference is skipped")
        return None
    lib = ctx.scratch / "libgc_rk4.so"
    cmd = [gcc, *CFLAGS, "-o", str(lib), str(C_SOURCE), "-lm"]
    t = timed(lambda: subprocess.run(cmd, check=True, capture_output=True, text=True))
    ctx.note(f"compiled: {' '.join(cmd[:-4])} ... ({t.wall:.2f} s)")
    so = ctypes.CDLL(str(lib))
    dp = ctypes.POINTER(ctypes.c_double)
    so.gc_rk4.argtypes = [dp, dp, ctypes.c_double, ctypes.c_double, ctypes.c_long,
                          ctypes.c_long, dp]
    so.gc_rk4.restype = ctypes.c_long
    return so


def _ptr(a: np.ndarray):
    return a.ctypes.data_as(ctypes.POINTER(ctypes.c_double))


def run(ctx: Context) -> None:
    """Measure and print the kernel ratios (see the module docstring)."""
    from rotor_twin.config import load_scenario
    sys.path.insert(0, str(REPO / "tests"))  # the array-form generic RK4 is a test oracle
    from oracles.rk4 import rk4_block
    from rotor_twin.models.gear_coupling_rotor.equations import N_OUT, gc_out, gc_rhs
    from rotor_twin.models.gear_coupling_rotor.kernel import gc_rk4_block
    from rotor_twin.simulation import Simulation

    sc = load_scenario(REPO / "config" / "gear_coupling_limit_cycle.yaml")
    sim = Simulation(sc)
    sim.settle()
    model = sim.model
    P = model.params
    s = sim.speed_at(0.0)
    y0 = sim.state.copy()
    span = 4.0 if ctx.quick else 20.0
    repeat = 3 if ctx.quick else 5
    dt = sim.dt
    h = P.h_max
    sub = int(round(dt / h))
    if abs(sub * h - dt) > 1e-12 * dt:
        raise RuntimeError(f"h_max = {h:g} s does not divide the sample interval {dt:g} s")
    n_samples = int(round(span / dt))
    n_steps = n_samples * sub
    evals = 4 * n_steps
    ctx.note(f"limit cycle at Omega = {s:.2f} rad/s, span {span:g} s, h = {h * 1e6:g} us, "
             f"{n_steps:,} RK4 steps ({evals:,} rhs evaluations), output every {sub} steps")

    p = P.packed()

    # ---- twin kernel: the model's own gc_rk4_block (5 SI states in registers), fixed step
    Y = np.empty((n_samples, N_OUT))
    t_jit = timed(lambda: gc_rk4_block(y0.copy(), 0.0, dt, 10, h, p, s, s, Y[:10], 1e12, False))
    ctx.note(f"first call of gc_rk4_block (numba-cached, cache=True): {t_jit.wall:.3f} s")
    fixed_steps = 0

    def twin():
        nonlocal fixed_steps
        y = y0.copy()
        good, fixed_steps = gc_rk4_block(y, 0.0, dt, n_samples, h, p, s, s, Y, 1e12, False)
        if good != n_samples:
            raise RuntimeError("twin kernel diverged")
        return y

    tw = best_of(twin, repeat)
    if fixed_steps != n_steps:
        raise RuntimeError(f"fixed-step kernel took {fixed_steps} steps, expected {n_steps}")

    # ---- the same kernel in the capped mode of advance (the step cap evaluated every step)
    Ycap = np.empty((n_samples, N_OUT))
    capped_steps = 0

    def twin_capped():
        nonlocal capped_steps
        y = y0.copy()
        good, capped_steps = gc_rk4_block(y, 0.0, dt, n_samples, h, p, s, s, Ycap, 1e12, True)
        if good != n_samples:
            raise RuntimeError("twin kernel (capped) diverged")
        return y

    tcap = best_of(twin_capped, repeat)

    # ---- generic shared kernel: rk4_block with first-class gc_rhs/gc_out (stages in arrays)
    Yg = np.empty((n_samples, N_OUT))
    warm = y0.copy()
    t_jit = timed(lambda: rk4_block(gc_rhs, gc_out, warm, 0.0, dt, 10, sub, p, s, s,
                                    Yg[:10], 1e12))
    ctx.note(f"first call of rk4_block(gc_rhs, ...) incl. numba compilation: {t_jit.wall:.2f} s")

    def generic():
        y = y0.copy()
        good = rk4_block(gc_rhs, gc_out, y, 0.0, dt, n_samples, sub, p, s, s, Yg, 1e12)
        if good != n_samples:
            raise RuntimeError("generic kernel diverged")
        return y

    tg = best_of(generic, repeat)

    # ---- numba port of the C file (4-state nondimensional, rhs inlined)
    wR, eR, vR = P.omega_R, P.e_R, P.v_R
    c = nondimensional_coefficients(P, s, float(y0[4]))
    u0 = np.array([y0[0] / eR, y0[1] / eR, y0[2] / vR, y0[3] / vR])
    hn = h * wR
    Un = np.empty((n_samples, 4))
    numba_rk4_inlined(c, u0.copy(), 0.0, hn, 8, sub, Un[:2])  # compile

    def inlined():
        u = u0.copy()
        if numba_rk4_inlined(c, u, 0.0, hn, n_steps, sub, Un) != n_steps:
            raise RuntimeError("numba port diverged")
        return u

    tn = best_of(inlined, repeat)

    Us = np.empty((n_samples, 4))
    numba_rk4_scalar(c, u0.copy(), 0.0, hn, 8, sub, Us[:2])  # compile

    def scalar():
        u = u0.copy()
        if numba_rk4_scalar(c, u, 0.0, hn, n_steps, sub, Us) != n_steps:
            raise RuntimeError("numba scalar port diverged")
        return u

    tsc = best_of(scalar, repeat)

    # ---- plain C
    so = compile_c(ctx)
    tc = None
    Uc = np.empty((n_samples, 4))
    if so is not None:
        def c_run():
            u = u0.copy()
            if so.gc_rk4(_ptr(c), _ptr(u), 0.0, hn, n_steps, sub, _ptr(Uc)) != n_steps:
                raise RuntimeError("C kernel diverged")
            return u

        tc = best_of(c_run, repeat)

    # ---- model.advance (stability-capped gc_rk4_block, the model's real integrator)
    ym = y0.copy()
    model.advance(ym.copy(), 0.0, 10, dt, s, s)
    steps_adv = 0

    def adv():
        nonlocal steps_adv
        y = y0.copy()
        blk = model.advance(y, 0.0, n_samples, dt, s, s)
        steps_adv = model.last_steps
        return blk

    ta = best_of(adv, repeat)
    Ya = ta.value.y

    # ---- agreement (honesty check: same equations, same steps)
    def dev(U: np.ndarray) -> float:
        return float(max(np.max(np.abs(U[:, 0] * eR - Y[:, 0])) / eR,
                         np.max(np.abs(U[:, 1] * eR - Y[:, 1])) / eR,
                         np.max(np.abs(U[:, 2] * vR - Y[:, 2])) / vR,
                         np.max(np.abs(U[:, 3] * vR - Y[:, 3])) / vR))

    def dev_si(Z: np.ndarray) -> float:
        return dev(Z[:, :4] / np.array([eR, eR, vR, vR]))

    d_num = max(dev(Un), dev(Us), dev_si(Yg))
    ctx.figure("numba ports vs twin kernel, max deviation", d_num, "e_R",
               "numba ports and the generic shared kernel; x, y in e_R and x', y' in v_R, "
               "every sample", digits=2)
    ok = d_num < AGREE_TOL
    d_c = float("nan")
    if tc is not None:
        d_c = dev(Uc)
        ctx.figure("C vs twin kernel, max deviation", d_c, "e_R",
                   f"tolerance {AGREE_TOL:g}: {'agree' if d_c < AGREE_TOL else 'DISAGREE'}",
                   digits=2)
        ok = ok and d_c < AGREE_TOL
    d_cap = dev_si(Ycap)
    d_a = dev_si(Ya)
    ctx.figure("model.advance (capped step) vs fixed step, max deviation", d_a, "e_R",
               f"{steps_adv:,} capped steps vs {n_steps:,} fixed; the capped kernel alone "
               f"{d_cap:.2g} e_R, {capped_steps:,} steps", digits=2)
    if not ok:
        ctx.note("WARNING: the kernels disagree beyond the tolerance; the speed ratios compare "
                 "different computations")

    # ---- figures (kernel ratios on CPU time: both sides run in this process, and CPU time
    # does not count the time spent waiting for a core of the shared machine)
    def rate(t) -> float:
        return evals / t.cpu

    def wall(t) -> str:
        return f"{fmt(evals / t.wall)} evals/s by wall time"

    ctx.figure("twin kernel gc_rk4_block, fixed step", rate(tw), "rhs evals/s per CPU s",
               f"{span / tw.cpu:.0f}x real time; best CPU {tw.cpu:.3f} s, "
               f"best wall {tw.wall:.3f} s",
               cpu=wall(tw))
    ctx.figure("twin kernel gc_rk4_block, capped (as in advance)", 4 * capped_steps / tcap.cpu,
               "rhs evals/s per CPU s",
               f"{span / tcap.cpu:.0f}x real time; {capped_steps:,} steps; best CPU "
               f"{tcap.cpu:.3f} s, best wall {tcap.wall:.3f} s",
               cpu=f"{fmt(4 * capped_steps / tcap.wall)} evals/s by wall time")
    ctx.figure("generic shared kernel rk4_block(gc_rhs)", rate(tg), "rhs evals/s per CPU s",
               f"{span / tg.cpu:.0f}x real time; best CPU {tg.cpu:.3f} s, "
               f"best wall {tg.wall:.3f} s",
               cpu=wall(tg))
    ctx.figure("numba inlined port", rate(tn), "rhs evals/s per CPU s",
               f"best CPU {tn.cpu:.3f} s, best wall {tn.wall:.3f} s", cpu=wall(tn))
    ctx.figure("numba scalar-state port", rate(tsc), "rhs evals/s per CPU s",
               f"best CPU {tsc.cpu:.3f} s, best wall {tsc.wall:.3f} s", cpu=wall(tsc))
    ctx.figure("model.advance (capped RK4)", span / ta.cpu, "x real time per CPU s",
               f"best CPU {ta.cpu:.3f} s, best wall {ta.wall:.3f} s",
               cpu=f"{fmt(span / ta.wall)}x by wall time")
    ctx.data["c_rk4"] = {"twin_evals_per_cpu_s": rate(tw),
                         "twin_capped_evals_per_cpu_s": 4 * capped_steps / tcap.cpu,
                         "generic_evals_per_cpu_s": rate(tg), "inlined_evals_per_cpu_s": rate(tn),
                         "dev_c": d_c, "dev_inlined": d_num, "span": span, "steps": n_steps}
    ctx.ratio("twin kernel / generic shared kernel speed", tg.cpu / tw.cpu,
              "registers instead of stage arrays; same 5 SI states and 13 outputs")
    if tc is not None:
        ctx.figure("plain C gcc -O3", rate(tc), "rhs evals/s per CPU s",
                   f"best CPU {tc.cpu:.3f} s, best wall {tc.wall:.3f} s", cpu=wall(tc))
        ctx.data["c_rk4"]["c_evals_per_cpu_s"] = rate(tc)
        r = tc.cpu / tw.cpu
        ctx.ratio("twin kernel / C speed", r,
                  f"gc_rk4_block fixed step; same equations, same {n_steps:,} steps, CPU time; "
                  f"by wall time {tc.wall / tw.wall:.3f}",
                  cpu=f"{fmt(tc.wall / tw.wall)}× by wall time")
        rc = (4 * capped_steps / tcap.cpu) / rate(tc)
        ctx.ratio("twin kernel capped / C speed", rc,
                  "rhs evals per CPU s, incl. the step cap the C file does not compute",
                  cpu=f"{fmt((4 * capped_steps / tcap.wall) / (evals / tc.wall))}× by wall time")
        ctx.ratio("generic shared kernel / C speed", tc.cpu / tg.cpu,
                  f"by wall time {tc.wall / tg.wall:.3f}",
                  cpu=f"{fmt(tc.wall / tg.wall)}× by wall time")
        ctx.ratio("numba inlined / C speed", tc.cpu / tn.cpu,
                  f"by wall time {tc.wall / tn.wall:.3f}",
                  cpu=f"{fmt(tc.wall / tn.wall)}× by wall time")
        ctx.ratio("numba scalar-state / C speed", tc.cpu / tsc.cpu,
                  f"by wall time {tc.wall / tsc.wall:.3f}",
                  cpu=f"{fmt(tc.wall / tsc.wall)}× by wall time")
        ctx.ratio("generic shared kernel / numba inlined speed", tn.cpu / tg.cpu,
                  "cost of the rhs call through a function argument and the 13 SI outputs")
        ctx.target("twin kernel / C speed", r, 0.5, extra_ok=ok, why="trajectories disagree")
    else:
        ctx.ratio("twin kernel / numba scalar-state speed", tsc.cpu / tw.cpu)
        ctx.ratio("generic shared kernel / numba inlined speed", tn.cpu / tg.cpu)

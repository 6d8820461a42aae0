"""Every model that imports: real-time factor, end to end into a bag, and kernel vs solve_ivp.

For each registered model (a model that fails to import is skipped with its error), on one
scenario (``config/default.yaml`` for the gear-coupling rotor, else the model's first
``config/<model>_*.yaml``, else the model's nominal parameters at 10 kHz):

1. **first call**: the model's first ``advance`` (numba compilation of the block integrator;
   integrators that take functions are not cached across processes, so every process pays it);
2. **Simulation**: simulated seconds per wall second of ``rotor_twin.simulation.Simulation``
   (blocks of the scenario's size, keyphasor events) at the scenario's sample rate, after the
   settle time;
3. **end to end**: ``rotor_twin.offline.simulate_to_bag`` at 10 kHz into a new MCAP bag,
   without the diagnostics (``rotor-twin simulate``) and with them (``rotor-twin simulate
   --diagnostics``: the pipeline runs and its statuses are recorded; the best of 3 runs without,
   one with), from the settled state (settle time 0, so that only output seconds are counted);
   the CLI's own wall figure (after the model is built) is used. Beside the default (the model
   up to two blocks ahead in a second thread) the one-thread path (``ahead_blocks=0``), runs
   interleaved, and their ratio;
4. **kernel vs solve_ivp**: from the same settled state, a fixed simulated span integrated by
   ``model.advance`` (compiled) and by ``scipy.integrate.solve_ivp`` (RK45, rtol 1e-6, atol
   1e-8 of each state's size) on a pure-numpy right-hand side: the independent numpy form of the
   test oracles (``tests/oracles/<model>.py``, see ``NUMPY_RHS``) where there is one, else the
   model's ``rhs_numpy`` (a model's own ``rhs_numpy`` may be an adapter over its compiled
   equations, which is no "Python right-hand side" baseline). Printed: RHS evaluations
   per CPU second of both (the compiled count is the integrator's nominal stages x steps; event
   location adds a few more, so it is a lower bound), their ratio (target >= 100x), the wall
   ratio for the same span, and the agreement of the end states.

The real-time targets: papers 000-003 (gear coupling, MHD bearing, gear pair, spiral bevel)
>= 50x at 10 kHz end to end into a bag (``rotor-twin simulate``, no diagnostics; the run with
``--diagnostics`` is a figure beside it); the reduced dual rotor >= 5x. On a MISS the end-to-end
run is profiled (cProfile, top functions by own time) to show where the time goes.

``ROTOR_TWIN_BENCH_MODELS=gear_pair,spiral_bevel`` limits the run to those models.
"""
from __future__ import annotations

import cProfile
import importlib
import io
import math
import os
import pstats
import shutil
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from benchmarks.common import REPO, Context, best_of, fmt, timed

sys.path.insert(0, str(REPO / "tests"))  # the pure-numpy right-hand sides are test oracles

NAME = "models"
TITLE = "models: real time, end to end into a bag, kernel vs solve_ivp"
LOW_DOF = ("gear_coupling_rotor", "mhd_bearing_rotor", "gear_pair", "spiral_bevel")
PREFERRED = {"gear_coupling_rotor": "default.yaml",
             "mhd_bearing_rotor": "mhd_bearing_rotor_periodic.yaml",
             "dual_rotor": "dual_rotor_combination_C2.yaml",
             "jeffcott_rub": "jeffcott_rub_forward_rub.yaml"}
RTOL = 1e-6


def _numpy_rhs(model: Any) -> Callable[[float, np.ndarray, float], np.ndarray] | None:
    """The pure-numpy right-hand side ``f(t, y, speed)`` of the solve_ivp baseline."""
    try:
        oracle = importlib.import_module(f"oracles.{model.name}")
    except ImportError:
        oracle = None
    if model.name == "spiral_bevel" and oracle is not None:
        return lambda t, y, s: oracle.rhs_fourier(model, t, y, s)
    if model.name == "gear_coupling_rotor" and oracle is not None:
        return lambda t, y, s: oracle.rhs_numpy(model.params, t, y, s)
    if model.name == "jeffcott_rub" and oracle is not None:
        return lambda t, y, s: oracle.rhs_numpy(model.params, y, s)
    if model.name in ("gear_pair", "mhd_bearing_rotor") and oracle is not None:
        return lambda t, y, s: oracle.rhs_numpy(model, t, y, s)
    fn = getattr(model, "rhs_numpy", None)
    return None if fn is None else (lambda t, y, s: fn(t, y, s))


class _Budget(Exception):
    pass


def scenario_for(model: str):
    """The scenario benchmarked for ``model`` (see the module docstring) and its source."""
    from rotor_twin.config import load_scenario, parse_scenario

    cfg = REPO / "config"
    path = cfg / PREFERRED[model] if model in PREFERRED else None
    if path is None or not path.exists():
        found = sorted(cfg.glob(f"{model}_*.yaml"))
        path = found[0] if found else None
    if path is not None:
        return load_scenario(path), path.name
    text = (f"scenario: {{name: bench_{model}, description: nominal parameters}}\n"
            f"model: {{name: {model}, params: {{}}}}\n"
            "speed: {profile: constant}\n"
            "simulation: {sample_rate: 10000.0, settle_time: 0.5, duration: 10.0}\n"
            "diagnostics: {window: 4.0, update_period: 1.0}\n")
    return parse_scenario(text, f"<nominal {model}>"), "nominal parameters (no scenario file yet)"


def rhs_evals(model, n: int, dt: float, s: float) -> tuple[int | None, str]:
    """Nominal RHS evaluations of the model's last ``advance`` of ``n`` samples (None: unknown).

    A model that counts them itself sets ``last_rhs_evals = (count, how)`` in ``advance``; that
    count is used first.
    """
    own = getattr(model, "last_rhs_evals", None)
    if own is not None:
        return int(own[0]), str(own[1])
    try:
        if model.name == "gear_coupling_rotor":
            return 4 * int(model.last_steps), "4 x capped RK4 steps"
        if model.name == "mhd_bearing_rotor":
            return 4 * n * int(model.substeps(dt, s, s)), "4 x RK4 steps"
        if model.name == "gear_pair":
            return 6 * n * int(model.substeps(dt, s)), "6 x RKB5 steps, edge location not counted"
        if model.name == "spiral_bevel":
            sub = max(1, math.ceil(model.params.omega_n * dt / model._h_max(model.nd_speed(s))
                                   - 1e-9))
            return 4 * n * sub, "4 x RK4 steps, event location not counted"
        if model.name == "dual_rotor":
            return 4 * n * int(model.substeps(dt)), "4 x RK4 steps"
        if model.name == "jeffcott_rub":
            return 4 * n * int(model.substeps(dt)), "4 x RK4 steps"
    except Exception as e:  # a model in progress may rename its helpers
        return None, f"step count not available ({type(e).__name__}: {e})"
    return None, "unknown integrator"


def _profile(fn, top: int = 10) -> list[str]:
    pr = cProfile.Profile()
    pr.enable()
    fn()
    pr.disable()
    buf = io.StringIO()
    st = pstats.Stats(pr, stream=buf)
    total = st.total_tt
    rows = []
    for (file, line, func), (_cc, nc, tt, ct, _) in st.stats.items():
        rows.append((tt, ct, nc, f"{Path(file).name}:{line}({func})"))
    rows.sort(reverse=True)
    out = [f"profile (cProfile, total {total:.2f} s; own time, cumulative, calls):"]
    for tt, ct, nc, where in rows[:top]:
        out.append(f"  {100 * tt / total:5.1f} %  {tt:6.3f} s  cum {ct:6.3f} s  {nc:>8}  {where}")
    return out


def breakdown(sc, out: Path, duration: float) -> dict[str, float]:
    """Seconds spent per stage of a timed copy of the loop of ``simulate_to_bag``.

    Stages: ``set-up`` (bag, topics, scenario description), ``model``
    (``Simulation.next_block``: integration and keyphasor events), ``messages``
    (``StreamEncoder.block_msgs``: the messages, CDR-encoded), ``write`` (the bag writer),
    ``diagnostics`` (``DiagnosticsPipeline.feed`` and writing its statuses), ``close`` (the
    bag's summary). Same calls, same order, as ``rotor_twin.offline.simulate_to_bag`` with
    ``with_diagnostics=True, ahead_blocks=0`` (one thread, so that the stages add up).
    """
    from rclpy.serialization import serialize_message

    from rotor_twin.bag.writer import BagWriter
    from rotor_twin.pipeline import DiagnosticsPipeline
    from rotor_twin.simulation import Simulation
    from rotor_twin.streams import StreamEncoder, stamp
    from rotor_twin_msgs_py import topics as T
    from rotor_twin_msgs_py.blocks import SignalBlock, decode_scenario
    from rotor_twin_msgs_py.cdr import ns
    from rotor_twin_msgs_py.diagnostics import to_rclpy
    from rotor_twin_msgs_py.qos import profile

    sim = Simulation(sc)
    enc = StreamEncoder(sc, sim)
    pipe = DiagnosticsPipeline(sc.diagnostics, None)
    acc = {"model": 0.0, "messages": 0.0, "write": 0.0, "diagnostics": 0.0}
    pc = time.perf_counter
    w_all = pc()
    bag = BagWriter(out, custom_data={"rotor_twin": "benchmark"}).open()
    try:
        for t in (T.SCENARIO, T.CLOCK, T.SIGNALS, T.KEYPHASOR, T.JOINT_STATES, T.DIAGNOSTICS):
            bag.add_topic(t.name, t.msgtype, profile(t.qos))
        smsg = enc.scenario_msg()
        pipe.info = decode_scenario(smsg.data)
        bag.write(T.SCENARIO.name, 0, serialize_message(smsg))
        sim.settle()
        total = int(round(duration * sim.fs))
        done = 0
        acc["set-up"] = pc() - w_all
        while done < total:
            n = min(sim.block_samples, total - done)
            t0 = pc()
            blk = sim.next_block(n)
            t1 = pc()
            msgs = enc.block_msgs(blk)
            t2 = pc()
            bag.write_many([(topic, ns(t), raw) for topic, t, raw in msgs])
            t3 = pc()
            sb = SignalBlock(t=blk.t, y=blk.y, names=enc.names, units=enc.units, dt=sim.dt)
            for upd in pipe.feed(sb):
                bag.write(T.DIAGNOSTICS.name, max(0, int(round(upd.t * 1e9))), serialize_message(
                    to_rclpy(upd.statuses, sc.scenario.name, stamp(upd.t))))
            t4 = pc()
            acc["model"] += t1 - t0
            acc["messages"] += t2 - t1
            acc["write"] += t3 - t2
            acc["diagnostics"] += t4 - t3
            done += n
        w_close = pc()
    finally:
        bag.close()
    acc["close"] = pc() - w_close
    return acc


def _bag_size(path: Path) -> int:
    return sum(f.stat().st_size for f in Path(path).rglob("*") if f.is_file())


def bench_model(ctx: Context, name: str) -> None:
    """All figures for one model (see the module docstring)."""
    import dataclasses

    from scipy.integrate import solve_ivp

    from rotor_twin.offline import simulate_to_bag
    from rotor_twin.simulation import Simulation

    q = ctx.quick
    sc, src = scenario_for(name)
    ctx.note(f"{name}: scenario {sc.scenario.name} ({src}), {sc.simulation.sample_rate:g} Hz")
    tb = timed(lambda: Simulation(sc))
    sim = tb.value
    model = sim.model
    ctx.note(f"model built in {tb.wall:.2f} s ({len(model.channels)} channels, state "
             f"{sim.state.size})")
    s0 = sim.speed_at(0.0)
    tj = timed(lambda: model.advance(sim.state.copy(), -1.0, 10, sim.dt, s0, s0))
    ctx.figure(f"{name}: first advance in this process", tj.wall, "s",
               f"numba compilation of the block integrator, unless an earlier benchmark of this "
               f"run compiled it; CPU {tj.cpu:.2f} s")
    ts = timed(sim.settle)
    ctx.note(f"settle {sc.simulation.settle_time:g} s simulated in {ts.wall:.2f} s wall")

    # ---- 2. Simulation real-time factor at the scenario's rate
    T = (2.0 if q else 10.0) if name == "dual_rotor" else (5.0 if q else 20.0)

    def blocks():
        n = 0
        for blk in sim.blocks(T):
            n += len(blk.t)
        return n

    tsim = timed(blocks)
    rtf = T / tsim.wall
    ctx.figure(f"{name}: Simulation", rtf, "x real time",
               f"{T:g} s at {sim.fs:g} Hz in {tsim.wall:.2f} s wall, CPU {tsim.cpu:.2f} s",
               cpu=f"{fmt(T / tsim.cpu)}× per CPU s")
    y_set = sim.state.copy()
    t_set = sim.t

    # ---- 3. end to end into a bag at 10 kHz
    sc10 = dataclasses.replace(sc, simulation=dataclasses.replace(
        sc.simulation, sample_rate=10000.0, settle_time=0.0,
        initial_state=[float(v) for v in y_set]))
    Te = (2.0 if q else 10.0) if name == "dual_rotor" else (5.0 if q else 20.0)
    warm = ctx.scratch / f"{name}_warm"
    dg = sc.diagnostics
    # first use of the bag writer and of every analysis (the first update compiles them)
    simulate_to_bag(sc10, warm, 0.5 * dg.window + 1.05 * dg.update_period)
    shutil.rmtree(warm, ignore_errors=True)
    e2e = {}
    # (diagnostics, blocks computed ahead in the model thread): the default of `rotor-twin
    # simulate` (None: 2 ahead on more than one CPU) and the one-thread path (0) side by side,
    # runs interleaved; best of 3 (1 with diagnostics): a 20 s run takes a fraction of a second
    # of wall time, and the shared machine's hiccups move a single run by up to 1.5x
    variants = [(False, None), (False, 0), (True, None)]
    best: dict[tuple[bool, int | None], tuple] = {}
    for rep in range(3):
        for diag, ahead in variants:
            if diag and rep:
                continue
            out = ctx.scratch / f"{name}_e2e_{int(diag)}_{ahead}_{rep}"
            t = timed(lambda out=out, diag=diag, ahead=ahead: simulate_to_bag(
                sc10, out, Te, with_diagnostics=diag, ahead_blocks=ahead))
            key = (diag, ahead)
            if key not in best or t.value.wall_s < best[key][0].value.wall_s:
                if key in best:
                    shutil.rmtree(best[key][1], ignore_errors=True)
                best[key] = (t, out)
            else:
                shutil.rmtree(out, ignore_errors=True)
    for diag, ahead in variants:
        t, out = best[(diag, ahead)]
        res = t.value
        build = t.wall - res.wall_s
        cpu_run = max(t.cpu - build, 1e-9)  # model construction is single-threaded CPU
        e2e[(diag, ahead)] = Te / res.wall_s
        label = ("simulate_to_bag, diagnostics on" if diag else "simulate_to_bag, no diagnostics"
                 ) + ("" if ahead is None else ", one thread (ahead_blocks=0)")
        ctx.figure(f"{name}: {label}", e2e[(diag, ahead)], "x real time",
                   f"{Te:g} s at 10 kHz, {res.samples:,} samples, {res.messages:,} messages, "
                   f"{_bag_size(out) / 1e6:.1f} MB bag, {res.wall_s:.2f} s wall"
                   + (f" (+{build:.2f} s to build the model)" if build > 0.2 else ""),
                   cpu=f"{fmt(Te / cpu_run)}× per CPU s")
        shutil.rmtree(out, ignore_errors=True)
    ctx.ratio(f"{name}: simulate_to_bag, model thread vs one thread", e2e[(False, None)]
              / e2e[(False, 0)], "wall time, best of 3 each, the same messages")
    goal = 5.0 if name == "dual_rotor" else 50.0
    # the target is `rotor-twin simulate` into a bag; with --diagnostics the pipeline's
    # updates (one per update_period of simulated time) come on top and are a figure only
    ok = ctx.target(f"{name}: simulate_to_bag, no diagnostics", e2e[(False, None)], goal)
    out = ctx.scratch / f"{name}_breakdown"
    acc = breakdown(sc10, out, Te)
    shutil.rmtree(out, ignore_errors=True)
    fixed = {k: acc.pop(k) for k in ("set-up", "close")}
    tot = sum(acc.values())
    ctx.note(f"where the time goes ({Te:g} s simulated, {tot:.2f} s wall in the loop, ms per "
             "simulated s): " + ", ".join(f"{k} {1e3 * v / Te:.1f} ({100 * v / tot:.0f} %)"
                                           for k, v in acc.items())
             + f"; once per run: set-up {fixed['set-up']:.2f} s, close {fixed['close']:.2f} s")
    ctx.data.setdefault("breakdown", {})[name] = {**{k: v / Te for k, v in acc.items()}, **fixed}
    if not ok:
        out = ctx.scratch / f"{name}_prof"
        for line in _profile(lambda: simulate_to_bag(sc10, out, min(Te, 3.0)), top=8):
            ctx.note(line)
        shutil.rmtree(out, ignore_errors=True)

    # ---- 4. kernel vs solve_ivp on rhs_numpy, same span, same start
    dt = sim.dt
    span = (0.02 if q else 0.2) if name == "dual_rotor" else (0.05 if q else 0.5)
    n = max(1, int(round(span / dt)))
    span = n * dt
    yk = y_set.copy()

    def adv():
        y = yk.copy()
        model.advance(y, t_set, n, dt, s0, s0)
        return y

    ta = best_of(adv, 5)
    y_end = ta.value
    ev, how = rhs_evals(model, n, dt, s0)  # before the next advance changes last_steps
    n1 = max(1, n // 10)
    y_pre = yk.copy()
    model.advance(y_pre, t_set, n1, dt, s0, s0)
    t_pre = t_set + n1 * dt
    numpy_rhs = _numpy_rhs(model)
    if numpy_rhs is None:
        ctx.note(f"{name}: no numpy right-hand side: solve_ivp comparison skipped")
        return
    budget = 5.0 if q else 60.0
    count = [0]
    c_start = [0.0]

    seen = np.abs(yk)  # running size of each state along the trajectory (every 4th call)

    def f(t, y):
        count[0] += 1
        if count[0] % 4 == 0:
            np.maximum(seen, np.abs(y), out=seen)
            if count[0] % 256 == 0 and time.process_time() - c_start[0] > budget:
                raise _Budget
        return numpy_rhs(t, y, s0)

    scale = np.maximum(np.maximum(np.abs(yk), np.abs(y_end)), 1e-300)
    c_start[0] = time.process_time()
    w0 = time.perf_counter()
    finished = True
    sol = None
    try:
        sol = solve_ivp(f, (t_set, t_set + span), yk, method="RK45", rtol=RTOL, atol=1e-8 * scale,
                        t_eval=[t_pre, t_set + span])
    except _Budget:
        finished = False
    ivp_cpu = time.process_time() - c_start[0]
    ivp_wall = time.perf_counter() - w0
    ivp_rate = count[0] / ivp_cpu
    ctx.figure(f"{name}: solve_ivp RK45 + rhs_numpy", ivp_rate, "rhs evals/s per CPU s",
               f"{count[0]:,} evaluations in {ivp_cpu:.2f} s CPU, {ivp_wall:.2f} s wall"
               + ("" if finished else f", stopped at the {budget:g} s budget"),
               cpu=f"{fmt(count[0] / ivp_wall)} evals/s by wall time")
    if ev is not None:
        k_rate = ev / ta.cpu
        ctx.figure(f"{name}: compiled advance", k_rate, "rhs evals/s per CPU s",
                   f"{ev:,} evaluations ({how}) in {ta.cpu:.4f} s CPU",
                   cpu=f"{fmt(ev / ta.wall)} evals/s by wall time")
        ctx.ratio(f"{name}: kernel / solve_ivp rhs evals per s", k_rate / ivp_rate,
                  "CPU time")
        ctx.target(f"{name}: kernel / solve_ivp rhs evals per s", k_rate / ivp_rate, 100.0)
    else:
        ctx.note(f"{name}: {how}")
    if finished and sol is not None and sol.success:
        amp = np.maximum(seen, 1e-300)
        e1 = float(np.max(np.abs(sol.y[:, 0] - y_pre) / amp))
        e2 = float(np.max(np.abs(sol.y[:, -1] - y_end) / amp))
        ctx.ratio(f"{name}: solve_ivp / advance time for the same {span * 1e3:g} ms",
                  ivp_cpu / ta.cpu,
                  f"CPU time; {sol.nfev:,} evaluations vs {ev if ev is not None else '?'}; states "
                  f"agree to {e1:.1e} after {n1 * dt * 1e3:g} ms, {e2:.1e} at the end "
                  "(relative to each state's largest size over the span; chaotic runs separate)")
    else:
        ctx.ratio(f"{name}: solve_ivp / advance time for the same {span * 1e3:g} ms",
                  ivp_cpu / ta.cpu, f"lower bound: solve_ivp stopped at the {budget:g} s budget")


def run(ctx: Context) -> None:
    """Benchmark every registered model that imports (see the module docstring)."""
    from rotor_twin.models.registry import MODELS, model_class

    wanted = [m for m in os.environ.get("ROTOR_TWIN_BENCH_MODELS", "").split(",") if m]
    unknown = sorted(set(wanted) - set(MODELS))
    if unknown:
        raise SystemExit(f"ROTOR_TWIN_BENCH_MODELS: unknown model(s) {unknown}; "
                         f"known: {list(MODELS)}")
    for name in MODELS:
        if wanted and name not in wanted:
            continue
        try:
            model_class(name)
        except Exception as e:
            print(f"  SKIP {name}: does not import ({type(e).__name__}: {e})", flush=True)
            continue
        t0 = time.perf_counter()
        try:
            bench_model(ctx, name)
        except Exception as e:  # a model in progress must not stop the others
            import traceback

            traceback.print_exc()
            print(f"  SKIP {name}: failed ({type(e).__name__}: {e})", flush=True)
        ctx.note(f"({name}: {time.perf_counter() - t0:.1f} s)")

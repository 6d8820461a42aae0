"""Largest Lyapunov exponent from a series: the twin's estimator against ``nolds.lyap_r``.

Same series for both: x(t) of the Lorenz system (sigma 10, rho 28, beta 8/3), dt = 0.01, from
``tests/systems.lorenz_rk4`` (compiled RK4, 50 time units of transient dropped); the first
10,000 and the whole 100,000 samples. True value 0.9056 (Wolf et al. 1985; Sprott 2003).

* **twin**: ``rotor_twin.analysis.lyapunov.largest_lyapunov(x, dt)`` with its automatic
  embedding (AMI delay, FNN dimension), Theiler window and fit region; its numba kernels are
  compiled on a short series first (the compile time is printed separately).
* **nolds 0.5.2** ``lyap_r`` (Rosenstein's algorithm), ``tau = dt``, in two settings: its
  defaults (emb_dim 10, automatic lag and min_tsep, trajectory_len 20), and the twin's choices
  handed over (the same embedding dimension, delay, Theiler window, and trajectory_len = the
  end of the twin's fit region). The better of the two (by error) is compared. nolds runs in a
  child process with a time budget and an address-space cap, because it builds the full N x N
  distance matrix (N^2 x 8 bytes: 0.8 GB for 10,000 points, 80 GB for 100,000): at 100,000 it
  cannot run on this machine, and it is started (full mode only) to show that it fails.

Speed is compared on CPU time (each side's own process), error as |lambda - 0.9056| / 0.9056.
Target: the twin >= 10x faster at equal or better error.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np

from benchmarks.common import CACHE, REPO, Context, timed

NAME = "lyapunov"
TITLE = "largest Lyapunov exponent: twin vs nolds.lyap_r on Lorenz x(t)"
TRUE = 0.9056
DT = 0.01

_CHILD = r"""
import json, resource, sys, time, warnings
import numpy as np
cap, path, n, kw = int(sys.argv[1]), sys.argv[2], int(sys.argv[3]), json.loads(sys.argv[4])
resource.setrlimit(resource.RLIMIT_AS, (cap, cap))
import nolds
x = np.load(path)[:n]
c0, w0 = time.process_time(), time.perf_counter()
try:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        v = float(nolds.lyap_r(x, **kw))
    out = {"value": v}
except MemoryError:
    out = {"error": "MemoryError"}
out.update(cpu=time.process_time() - c0, wall=time.perf_counter() - w0,
           peak_mb=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024)
print(json.dumps(out))
"""


def lorenz_series(n: int) -> np.ndarray:
    """x(t) of the Lorenz system, ``n`` samples at dt = 0.01 (cached in benchmarks/.cache)."""
    CACHE.mkdir(parents=True, exist_ok=True)
    path = CACHE / f"lorenz_x_{n}.npy"
    if path.exists():
        return np.load(path)
    sys.path.insert(0, str(REPO / "tests"))
    try:
        import systems  # tests/systems.py, the shared reference generators
    finally:
        sys.path.pop(0)
    x = np.ascontiguousarray(systems.lorenz_rk4(n, DT)[:, 0])
    np.save(path, x)
    return x


def run_nolds(ctx: Context, series: np.ndarray, n: int, kw: dict, budget: float) -> dict:
    """``nolds.lyap_r`` on the first ``n`` samples in a child process (time budget, memory cap)."""
    path = ctx.scratch / "lorenz_x.npy"
    if not path.exists():
        np.save(path, series)
    avail = os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    cap = int(min(8 << 30, 0.4 * avail))
    try:
        proc = subprocess.run([sys.executable, "-c", _CHILD, str(cap), str(path), str(n),
                               json.dumps(kw)], capture_output=True, text=True, timeout=budget)
    except subprocess.TimeoutExpired:
        return {"error": f"> {budget:g} s budget", "cap_gb": cap / 2 ** 30}
    if proc.returncode != 0:
        tail = proc.stderr.strip().splitlines()[-1:] or ["?"]
        return {"error": f"exit {proc.returncode}: {tail[0][:200]}", "cap_gb": cap / 2 ** 30}
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    out["cap_gb"] = cap / 2 ** 30
    return out  # with tau = dt, lyap_r returns the exponent in 1/s already


def run(ctx: Context) -> None:
    """Measure and print (see the module docstring)."""
    from rotor_twin.analysis.lyapunov import largest_lyapunov

    N_all = 100_000
    tg = timed(lambda: lorenz_series(N_all))
    x_all = tg.value
    ctx.note(f"Lorenz series: {N_all:,} samples ({tg.wall:.2f} s, cached in benchmarks/.cache)")
    tc = timed(lambda: largest_lyapunov(x_all[:3000], dt=DT))
    ctx.note(f"first call of largest_lyapunov (numba compile): {tc.wall:.2f} s")
    sizes = (10_000,) if ctx.quick else (10_000, 100_000)
    budget = 120.0 if ctx.quick else 900.0
    for n in sizes:
        x = x_all[:n]
        tw = timed(lambda x=x: largest_lyapunov(x, dt=DT))
        r = tw.value
        err = abs(r.value - TRUE) / TRUE
        ctx.figure(f"twin largest_lyapunov, N = {n:,}", r.value, "1/s",
                   f"± {r.uncertainty:.2g}, error {100 * err:.1f} %, m = {r.dimension}, "
                   f"tau = {r.delay}, Theiler {r.theiler}, fit k = {r.fit_range}; "
                   f"{tw.cpu:.2f} s CPU, {tw.wall:.2f} s wall", cpu=f"{tw.cpu:.2f} s CPU")
        settings = {
            "nolds defaults": {"tau": DT},
            "nolds with the twin's embedding": {
                "tau": DT, "emb_dim": int(r.dimension), "lag": int(r.delay),
                "min_tsep": int(r.theiler), "trajectory_len": int(r.fit_range[1] + 1)},
        }
        best = None
        for label, kw in settings.items():
            need = 8.0 * n * n / 2 ** 30
            if n > 20_000 and label != "nolds defaults":
                ctx.note(f"{label}, N = {n:,}: not started (the same {need:.0f} GB matrix)")
                continue
            res = run_nolds(ctx, x_all, n, kw, budget)
            if "value" not in res:
                ctx.figure(f"{label}, N = {n:,}", float("nan"), "",
                           f"not computable: {res.get('error')} (the {n:,}² distance matrix "
                           f"needs {need:.1f} GB; child capped at {res['cap_gb']:.1f} GB)")
                continue
            e = abs(res["value"] - TRUE) / TRUE
            if label == "nolds defaults":
                ctx.data[f"nolds_cpu_{n // 1000}k"] = res["cpu"]
            ctx.figure(f"{label}, N = {n:,}", res["value"], "1/s",
                       f"error {100 * e:.1f} %; {res['cpu']:.2f} s CPU, {res['wall']:.2f} s wall, "
                       f"peak {res['peak_mb']:.0f} MB; "
                       f"{', '.join(f'{k}={v}' for k, v in kw.items())}",
                       cpu=f"{res['cpu']:.2f} s CPU")
            if best is None or e < best[1]:
                best = (label, e, res)
        if best is None:
            ref = ctx.data.get("nolds_cpu_10k")
            if ref is not None:
                ext = ref * (n / 10_000) ** 2
                ctx.note(f"N = {n:,}: nolds produced no estimate. Extrapolated from N = 10,000 "
                         f"by its O(N²) cost (not measured): ~{ext:.0f} s CPU if the memory "
                         f"existed, ~{ext / tw.cpu:.0f}x the twin's {tw.cpu:.2f} s")
            ctx.target(f"Lyapunov speed twin / nolds, N = {n:,}", None, 10.0,
                       why="nolds.lyap_r cannot run at this N (N x N distance matrix)")
            continue
        label, e_n, res = best
        sp = res["cpu"] / tw.cpu
        ctx.ratio(f"Lyapunov speed twin / nolds, N = {n:,}", sp,
                  f"CPU time, against '{label}'; wall-time ratio {res['wall'] / tw.wall:.1f}; "
                  f"errors: twin {100 * err:.1f} %, nolds {100 * e_n:.1f} %")
        ctx.target(f"Lyapunov speed twin / nolds, N = {n:,}", sp, 10.0,
                   extra_ok=err <= e_n,
                   why=f"twin error {100 * err:.1f} % > nolds {100 * e_n:.1f} %")
    ctx.data["lyapunov_true"] = TRUE

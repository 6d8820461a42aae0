"""The live path over DDS: samples per second from the simulator node, and latency to diagnostics.

Three processes, all on this machine, in this run's private ROS domain (localhost discovery;
``benchmarks.run`` isolates the environment before rclpy is imported, the children inherit it):

* ``rotor-twin node simulator`` with ``pacing:=fast`` (as fast as it can) on a copy of
  ``config/default.yaml`` (gear-coupling torus, 13 channels) at 10 kHz and at 50 kHz (a higher
  rate means more samples per block message), ``wait_for_subscribers:=2``;
* ``rotor-twin node diagnostics`` (the pipeline, publishing ``/diagnostics``);
* in this process, a plain rclpy subscriber on ``/rotor_twin/signals`` and ``/diagnostics``
  (the contract's QoS), which stamps every arrival with its wall clock.

Printed: samples received per wall second (first to last block arrival) and the count received
vs published (the simulator's final ``rotor_twin/model`` status says how many it published;
gaps in the sample times are counted too), and the end-to-end latency of the diagnostics:
for a ``/diagnostics`` message of simulated time t, its arrival time minus the arrival time (in
this subscriber) of the signal block that contains t. Each rate is run twice: the whole live
path (simulator + diagnostics node + subscriber, the scenario as it is, including the
simulator's model Lyapunov exponent every 5 s; the signals QoS is reliable, so a slow reader
throttles the simulator), and transport only (simulator without the model Lyapunov exponent,
+ subscriber); and once paced to the wall clock at 10 kHz with the diagnostics node, where
the latency is that of the processing rather than of a queue. CPU seconds of the children
and of this process are printed beside. With the diagnostics node, the simulator is started
once this subscriber has matched the node's ``/diagnostics`` writer (volatile QoS: an update
published before the match would not reach it), as a user's tool that is up before the run.
Target: >= 200,000 samples/s without loss; with the diagnostics node it is judged on the
slower of delivery to the subscriber and analysis by the diagnostics node (simulated time
between its first and last update over their arrival times), with every update received.
"""
from __future__ import annotations

import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import yaml

from benchmarks.common import REPO, Context, fmt

NAME = "live"
TITLE = "live path over DDS: simulator -> subscriber, latency to /diagnostics"


def _command() -> list[str]:
    exe = Path(sys.executable).parent / "rotor-twin"
    return [str(exe)] if exe.exists() else [sys.executable, "-m", "rotor_twin"]


def proc_cpu(pid: int) -> float:
    """CPU seconds (user + system) used so far by process ``pid`` (from /proc/<pid>/stat)."""
    import os

    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
    except (OSError, IndexError, ValueError):
        return float("nan")


def _stop(proc: subprocess.Popen, name: str) -> None:
    """End a child this benchmark started: SIGINT (clean shutdown), then SIGTERM, then SIGKILL."""
    if proc.poll() is not None:
        return
    for sig, wait in ((signal.SIGINT, 10.0), (signal.SIGTERM, 5.0)):
        proc.send_signal(sig)
        try:
            proc.wait(wait)
            return
        except subprocess.TimeoutExpired:
            continue
    print(f"  {name} (pid {proc.pid}) did not stop; killing it", flush=True)
    proc.kill()
    proc.wait(5)


def live_run(ctx: Context, rate: float, duration: float, with_diagnostics: bool = True,
             pacing: str = "fast") -> dict:
    """One run at ``rate`` [Hz] for ``duration`` simulated s (see the module docstring).

    Without ``with_diagnostics`` only the simulator and this subscriber run (transport only),
    and the simulator's periodic model Lyapunov exponent (``lyapunov_period``) is switched off.
    """
    import resource

    import rclpy
    from rclpy.executors import SingleThreadedExecutor

    from rotor_twin.nodes.common import import_msg
    from rotor_twin_msgs_py import topics as T
    from rotor_twin_msgs_py.qos import profile

    data = yaml.safe_load((REPO / "config" / "default.yaml").read_text())
    data["scenario"]["name"] = f"bench_live_{int(rate)}"
    data["simulation"].update(sample_rate=float(rate), duration=float(duration),
                              pacing=pacing, speedup=1.0, settle_time=1.0)
    if not with_diagnostics:
        data["simulation"]["lyapunov_period"] = 0.0
    scen = ctx.scratch / f"live_{int(rate)}_{int(with_diagnostics)}_{pacing}.yaml"
    scen.write_text(yaml.safe_dump(data))
    blocks: list[tuple[float, float, float, int]] = []  # arrival, t_first, t_last, n
    diags: list[tuple[float, float]] = []  # arrival, t
    final: dict = {}
    procs: dict[str, subprocess.Popen] = {}
    cpu_at: dict[str, list[float]] = {}  # child CPU seconds at the first and the last block

    def on_block(msg) -> None:
        now = time.perf_counter()
        n = msg.layout.dim[0].size
        c = msg.layout.dim[1].size
        blocks.append((now, msg.data[0], msg.data[(n - 1) * c], n))
        for name, p in procs.items():
            v = proc_cpu(p.pid)
            cpu_at.setdefault(name, [v, v])[1] = v

    def on_diag(msg) -> None:
        now = time.perf_counter()
        t = msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec
        names = [s.name for s in msg.status]
        if any(n == "rotor_twin/model" for n in names):
            for s in msg.status:
                vals = {kv.key: kv.value for kv in s.values}
                if "samples" in vals:
                    final["samples"] = int(float(vals["samples"]))
                    final["wall"] = float(vals.get("wall_s", "nan"))
            return
        diags.append((now, t))

    rclpy.init()
    node = rclpy.create_node("rotor_twin_bench_live")
    node.create_subscription(import_msg(T.SIGNALS.msgtype), T.SIGNALS.name, on_block,
                             profile(T.SIGNALS.qos).to_rclpy())
    diag_sub = node.create_subscription(import_msg(T.DIAGNOSTICS.msgtype), T.DIAGNOSTICS.name,
                                        on_diag, profile(T.DIAGNOSTICS.qos).to_rclpy())
    ex = SingleThreadedExecutor()
    ex.add_node(node)
    logs = ctx.scratch / f"live_{int(rate)}_{int(with_diagnostics)}_{pacing}"
    logs.mkdir(exist_ok=True)
    ru0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu0 = time.process_time()
    try:
        if with_diagnostics:
            procs["diagnostics"] = subprocess.Popen(
                _command() + ["node", "diagnostics", "--ros-args", "-p", f"scenario:={scen}"],
                cwd=REPO, stdout=open(logs / "diagnostics.out", "w"), stderr=subprocess.STDOUT)
        if with_diagnostics:
            # the node's /diagnostics writer matched by this subscriber before the stream
            # starts (volatile QoS: an update published before the match would be lost here)
            t_match = time.monotonic() + 60.0
            while diag_sub.get_publisher_count() < 1 and time.monotonic() < t_match:
                ex.spin_once(timeout_sec=0.05)
        procs["simulator"] = subprocess.Popen(
            _command() + ["node", "simulator", "--ros-args", "-p", f"scenario:={scen}",
                          "-p", f"pacing:={pacing}", "-p", f"duration:={duration}",
                          "-p", f"wait_for_subscribers:={2 if with_diagnostics else 1}",
                          "-p", "wait_timeout:=60.0"],
            cwd=REPO, stdout=open(logs / "simulator.out", "w"), stderr=subprocess.STDOUT)
        expected_updates = (int(duration / data["diagnostics"]["update_period"] + 1e-9)
                            if with_diagnostics else 0)
        deadline = time.monotonic() + 120.0 + 5.0 * duration
        sim_done_at = None
        while time.monotonic() < deadline:
            ex.spin_once(timeout_sec=0.02)
            if sim_done_at is None and procs["simulator"].poll() is not None:
                sim_done_at = time.monotonic()
            if sim_done_at is not None:
                idle = time.perf_counter() - (diags[-1][0] if diags else 0.0)
                if len(diags) >= expected_updates or (idle > 5.0 and
                                                       time.monotonic() - sim_done_at > 5.0):
                    break
        for _ in range(20):  # drain what is still queued
            ex.spin_once(timeout_sec=0.01)
    finally:
        for name in ("simulator", "diagnostics"):
            if name in procs:
                _stop(procs[name], name)
        ex.shutdown()
        node.destroy_node()
        rclpy.shutdown()
    ru1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    own_cpu = time.process_time() - cpu0
    child_cpu = (ru1.ru_utime - ru0.ru_utime) + (ru1.ru_stime - ru0.ru_stime)
    sim_rc = procs["simulator"].returncode if "simulator" in procs else None
    if sim_rc not in (0, None):
        tail = (logs / "simulator.out").read_text().strip().splitlines()[-3:]
        ctx.note(f"simulator exited {sim_rc}: " + " | ".join(tail))

    fs = float(rate)
    received = sum(b[3] for b in blocks)
    published = final.get("samples", int(round(duration * fs)))
    gaps = 0
    if len(blocks) > 1:
        tf = np.array([b[1] for b in blocks])
        tl = np.array([b[2] for b in blocks])
        gaps = int(np.sum(np.abs(tf[1:] - tl[:-1] - 1.0 / fs) > 0.5 / fs))
    span = blocks[-1][0] - blocks[0][0] if len(blocks) > 1 else float("nan")
    # throughput over the blocks after the first (the first arrival starts the clock)
    thr = (received - blocks[0][3]) / span if len(blocks) > 1 and span > 0 else float("nan")
    lat = []
    if blocks:
        arr = np.array([b[0] for b in blocks])
        tl = np.array([b[2] for b in blocks])
        for a, t in diags:
            k = int(np.searchsorted(tl, t - 0.5 / fs))  # first block whose last sample >= t
            if k < len(blocks):
                lat.append(a - arr[k])
    lat_a = np.array(lat) if lat else np.array([np.nan])
    # what the diagnostics node got through: simulated time between its first and last update
    # over their arrival times (it starts with the first block; a backlog it still works off
    # after the simulator is done counts against it)
    dthr = float("nan")
    if len(diags) > 1 and diags[-1][0] > diags[0][0]:
        dthr = fs * (diags[-1][1] - diags[0][1]) / (diags[-1][0] - diags[0][0])
    return {"rate": fs, "duration": duration, "blocks": len(blocks), "received": received,
            "published": published, "gaps": gaps, "throughput": thr, "span": span,
            "updates": len(diags), "expected_updates": expected_updates, "diag_throughput": dthr,
            "lat_median": float(np.median(lat_a)), "lat_p95": float(np.percentile(lat_a, 95)),
            "lat_max": float(np.max(lat_a)), "child_cpu": child_cpu, "own_cpu": own_cpu,
            "sim_wall": final.get("wall", float("nan")),
            "stream_cpu": {k: v[1] - v[0] for k, v in cpu_at.items()}}


def run(ctx: Context) -> None:
    """Measure and print (see the module docstring)."""
    import os

    if os.environ.get("ROS_AUTOMATIC_DISCOVERY_RANGE") != "LOCALHOST":
        raise RuntimeError("DDS isolation missing: run through python -m benchmarks.run")
    D = 10.0 if ctx.quick else 30.0
    runs = [(10_000.0, True, "fast"), (10_000.0, False, "fast"), (50_000.0, True, "fast"),
            (50_000.0, False, "fast"), (10_000.0, True, "realtime")]
    for rate, diag, pacing in runs:
        r = live_run(ctx, rate, D, diag, pacing)
        lossless = r["received"] == r["published"] and r["gaps"] == 0
        tag = (f"{rate / 1000:g} kHz" + (", with diagnostics node" if diag else ", transport only")
               + (", paced to the wall clock" if pacing == "realtime" else ""))
        ctx.figure(f"live {tag}: samples/s to a subscriber without loss", r["throughput"],
                   "samples/s",
                   f"{r['received']:,} of {r['published']:,} samples received in "
                   f"{r['blocks']} blocks, {r['gaps']} gaps, over {r['span']:.2f} s "
                   f"(= {r['throughput'] / rate:.1f}x real time); CPU while streaming: "
                   + ", ".join(f"{k} {v:.2f} s" for k, v in r["stream_cpu"].items())
                   + f"; whole run: children {r['child_cpu']:.1f} s (start-up included), "
                   f"subscriber {r['own_cpu']:.1f} s",
                   cpu=(f"{fmt(r['received'] / sc)} samples per simulator CPU s"
                        if (sc := r["stream_cpu"].get("simulator", 0.0)) > 0 else ""))
        if diag:
            ctx.figure(f"live {tag}: latency sample -> /diagnostics, median",
                       r["lat_median"] * 1e3, "ms",
                       f"p95 {r['lat_p95'] * 1e3:.0f} ms, max {r['lat_max'] * 1e3:.0f} ms "
                       f"over {r['updates']} of {r['expected_updates']} diagnostics updates")
        if diag:
            ctx.figure(f"live {tag}: samples/s analysed by the diagnostics node",
                       r["diag_throughput"], "samples/s",
                       "simulated time from its first to its last update over their arrival "
                       f"times x {rate:g} Hz (= {r['diag_throughput'] / rate:.1f}x real time)")
        if pacing == "fast":
            all_updates = not diag or r["updates"] >= r["expected_updates"]
            # with the diagnostics node the issue asks for the path "with the diagnostics
            # keeping up": judged on the slower of delivery and analysis
            value = min(r["throughput"], r["diag_throughput"]) if diag else r["throughput"]
            what = ("samples/s delivered and analysed, without loss" if diag
                    else "samples/s to a subscriber without loss")
            ctx.target(f"live {tag}: {what}", value, 200_000.0, " samples/s",
                       extra_ok=lossless and all_updates,
                       why=f"lost {r['published'] - r['received']:,} samples, {r['gaps']} gaps, "
                           f"{r['updates']} of {r['expected_updates']} updates")
        elif not lossless:
            ctx.note(f"LOSS: {r['published'] - r['received']:,} samples, {r['gaps']} gaps")
        ctx.data.setdefault("live", []).append({**r, "with_diagnostics": diag, "pacing": pacing})

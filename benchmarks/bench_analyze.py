"""Offline ``analyze`` over a bag: recorded seconds analysed per wall-clock second.

The bag is made first with ``rotor_twin.offline.simulate_to_bag`` from ``config/default.yaml``
(gear-coupling torus, 13 channels at 10 kHz; quick: the scenario's 20 s, full: 120 s). Then
``rotor_twin.offline.analyze_bag`` (what ``rotor-twin analyze`` runs: read every signal block,
decode it, feed the diagnostics pipeline with the scenario's settings) is timed, and, to show
where the time goes, the read + decode alone (the same ``open_bag`` / ``msg_to_block`` calls
without the pipeline). The analyses were compiled by the simulate step before (same process).
"""
from __future__ import annotations

import cProfile
import pstats
import shutil

from benchmarks.common import REPO, Context, fmt, timed

NAME = "analyze"
TITLE = "offline analyze over a bag"


def read_only(path) -> int:
    """Read and decode every signal block of the bag (no analysis); return the sample count."""
    from rotor_twin.bag.reader import open_bag
    from rotor_twin_msgs_py import topics as T
    from rotor_twin_msgs_py.blocks import msg_to_block

    n = 0
    with open_bag(path) as bag:
        for m in bag.messages([T.SIGNALS.name]):
            n += len(msg_to_block(m.decoded).t)
    return n


def run(ctx: Context) -> None:
    """Measure and print (see the module docstring)."""
    from rotor_twin.config import load_scenario
    from rotor_twin.offline import analyze_bag, simulate_to_bag

    sc = load_scenario(REPO / "config" / "default.yaml")
    D = sc.simulation.duration if ctx.quick else 120.0
    bag = ctx.scratch / "analyze_bag"
    ts = timed(lambda: simulate_to_bag(sc, bag, D))
    size = sum(f.stat().st_size for f in bag.rglob("*") if f.is_file())
    ctx.note(f"bag: {D:g} s of {sc.scenario.name} at {sc.simulation.sample_rate:g} Hz, "
             f"{ts.value.messages:,} messages, {size / 1e6:.1f} MB (made in {ts.wall:.1f} s)")
    ta = timed(lambda: analyze_bag(bag))
    res = ta.value
    ctx.figure("analyze_bag", D / ta.wall, "recorded s per wall s",
               f"{len(res.updates)} diagnostics updates, {ta.wall:.2f} s wall, {ta.cpu:.2f} s CPU",
               cpu=f"{fmt(D / ta.cpu)} recorded s per CPU s")
    tr = timed(lambda: read_only(bag))
    ctx.figure("bag read + decode only", D / tr.wall, "recorded s per wall s",
               f"{tr.value:,} samples, {tr.wall:.2f} s wall, {tr.cpu:.2f} s CPU",
               cpu=f"{fmt(D / tr.cpu)} recorded s per CPU s")
    per_update = max(ta.cpu - tr.cpu, 0.0) / max(len(res.updates), 1)
    ctx.note(f"where the time goes: read + decode {100 * tr.cpu / ta.cpu:.0f} % of the CPU time, "
             f"diagnostics pipeline {100 * (1 - tr.cpu / ta.cpu):.0f} % "
             f"({per_update * 1e3:.0f} ms CPU per update, one update per "
             f"{sc.diagnostics.update_period:g} s of data over a {sc.diagnostics.window:g} s "
             "window)")
    # which analysis costs what: cProfile of a second analyze, cumulative time of the
    # pipeline's per-analysis methods and the top functions by own time
    pr = cProfile.Profile()
    pr.enable()
    analyze_bag(bag)
    pr.disable()
    st = pstats.Stats(pr)
    # total_tt and stats: pstats keeps its numbers in attributes typeshed does not declare
    total = st.total_tt  # type: ignore[attr-defined]
    per = {}
    own = []
    for (file, line, func), (_, _nc, tt, ct, _) in st.stats.items():  # type: ignore[attr-defined]
        if file.endswith("pipeline.py") and func.startswith("_") and func not in (
                "__init__", "_rows", "_configure", "_shaft_speed"):
            per[func] = ct
        own.append((tt, f"{func} ({file.rsplit('/', 1)[-1]}:{line})"))
    own.sort(reverse=True)
    ranked = sorted(per.items(), key=lambda kv: -kv[1])
    ctx.note("per analysis (cumulative, under cProfile, total "
             f"{total:.2f} s): " + ", ".join(f"{k.lstrip('_')} {100 * v / total:.0f} %"
                                             for k, v in ranked))
    ctx.note("top functions by own time: " + ", ".join(f"{w} {100 * t / total:.0f} %"
                                                      for t, w in own[:5]))
    ctx.data["analyze"] = {"recorded_s": D, "wall": ta.wall, "cpu": ta.cpu,
                           "read_cpu": tr.cpu, "updates": len(res.updates)}
    shutil.rmtree(bag, ignore_errors=True)

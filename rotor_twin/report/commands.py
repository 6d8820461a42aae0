"""The ``rotor-twin report`` and ``rotor-twin sweep`` subcommands (argument parsing and logic).

``cli.py`` wires them with two lines each (the parsers set ``args.run`` to their function)::

    from rotor_twin.report.commands import add_report_parser, add_sweep_parser   # _parser()
    add_report_parser(sub), add_sweep_parser(sub)

    if args.command in ("report", "sweep"):                                     # main()
        return args.run(args)

Errors are raised as :class:`rotor_twin.errors.RotorTwinError` subclasses (one-line messages),
which ``cli.main`` prints without a traceback.

The report, the sweep and their plotting stack (matplotlib, the analyses, the integrators) are
imported inside :func:`run_report` and :func:`run_sweep`: every ``rotor-twin`` command builds
this parser, and those imports cost seconds. None of them hides an import cycle.
"""
from __future__ import annotations

import argparse
import contextlib
import dataclasses
import json
import sys
import time
from pathlib import Path
from typing import Any

from rotor_twin.errors import ConfigError

# --------------------------------------------------------------------------- report


def add_report_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Add ``report BAG [-o DIR] [--window S] [--max-samples N]`` to ``subparsers``."""
    p = subparsers.add_parser(
        "report",
        help="figures and an HTML page of a recorded run (any bag with the twin's topics)",
        description="Read a bag, run the diagnostics over it and write the report: time traces "
                    "with flags, orbits with keyphasor dots, labelled amplitude and full spectra, "
                    "the waterfall of a run-up, the Poincaré section, λ_max and the regime over "
                    "time, as PNG files and one self-contained report.html.")
    p.add_argument("bag", help="bag directory, .mcap or .db3 file")
    p.add_argument("-o", "--output", metavar="DIR", default=None,
                   help="output folder (default: <bag>-report beside the bag)")
    p.add_argument("--window", type=float, default=None, metavar="S",
                   help="seconds at the end for orbits and spectra (default: the scenario's "
                        "diagnostics window)")
    p.add_argument("--max-samples", type=int, default=1_000_000, metavar="N",
                   help="newest signal rows kept in memory (default 1000000)")
    p.add_argument("--screenshot", metavar="PNG", default=None,
                   help="also write one page with the main figures (header, two per row)")
    p.set_defaults(run=run_report)
    return p


def default_report_dir(bag: str | Path) -> Path:
    """``<bag>-report`` beside the bag (for a file: ``<stem>-report`` in its folder)."""
    b = Path(bag)
    if b.is_file():
        return b.with_name(b.stem + "-report")
    return b.parent / (b.name + "-report")


def run_report(args: argparse.Namespace) -> int:
    """Write the report of ``args.bag``; print what was written.

    Exit 0, or 3 for an incomplete bag."""
    from rotor_twin.report.html import write_report

    if args.window is not None and not args.window > 0:
        raise ConfigError(f"--window: must be > 0 (got {args.window:g}) [s]")
    if args.max_samples < 1000:
        raise ConfigError(f"--max-samples: must be >= 1000 (got {args.max_samples})")
    out = Path(args.output) if args.output else default_report_dir(args.bag)
    res = write_report(args.bag, out, window=args.window, max_samples=args.max_samples)
    for key, path in res.figures.items():
        print(f"  {key:<10} {path}")
    for key, why in res.missing.items():
        print(f"  {key:<10} not drawn: {why}")
    for note in res.notes:
        print(f"  note: {note}")
    if args.screenshot:
        from rotor_twin.report.screenshot import report_screenshot

        print(f"  screenshot {report_screenshot(res, args.screenshot)}")
    print(f"rotor-twin: report of {args.bag} -> {res.html}")
    complete = bool(res.analysis.read.get("complete", True)) if res.analysis is not None else True
    return 0 if complete else 3


# --------------------------------------------------------------------------- sweep


def add_sweep_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Add ``sweep CONFIG --param NAME --from A --to B --steps N ...`` to ``subparsers``."""
    p = subparsers.add_parser(
        "sweep", help="bifurcation diagram and amplitude-frequency curve of a scenario's model",
        description="Step one model parameter (or the speed) from A to B with numerical "
                    "continuation, forward (and backward), on the scenario's model, and write "
                    "bifurcation.png, amplitude.png, sweep_points.csv, sweep_steps.csv and "
                    "sweep_info.json.")
    p.add_argument("config", help="scenario YAML (its model and parameter overrides are used)")
    p.add_argument("--param", required=True, metavar="NAME",
                   help="parameter to sweep: a field of the model's parameters (paper symbol) "
                        "or the model's speed parameter")
    p.add_argument("--from", dest="start", type=float, required=True, metavar="A")
    p.add_argument("--to", dest="stop", type=float, required=True, metavar="B")
    p.add_argument("--steps", type=int, required=True, metavar="N", help="values from A to B")
    p.add_argument("--both-directions", action="store_true",
                   help="also sweep back from B to A (shows jumps and hysteresis)")
    p.add_argument("-o", "--output", metavar="DIR", default=None,
                   help="output folder (default: runs/sweep-<scenario>-<param>)")
    p.add_argument("--jobs", type=int, default=None, metavar="J",
                   help="worker processes (default: one per branch, at most the CPU count)")
    p.add_argument("--dask", metavar="ADDRESS", default=None,
                   help="run the branches on a Dask cluster: its scheduler (tcp://host:8786), "
                        "or 'local' for --jobs worker processes on this machine (needs the "
                        "'cluster' extra)")
    p.add_argument("--chunks", type=int, default=1, metavar="C",
                   help="contiguous pieces per direction run in parallel (breaks continuation "
                        "at the piece borders; default 1)")
    p.add_argument("--settle", type=int, default=None, metavar="P",
                   help="periods discarded at each step (default: SweepSettings, 300)")
    p.add_argument("--warmup", type=int, default=None, metavar="P",
                   help="periods discarded at the first step of a branch (default 1000)")
    p.add_argument("--record", type=int, default=None, metavar="P",
                   help="recorded periods = Poincaré points per step (default 64)")
    p.add_argument("--samples-per-period", type=int, default=None, metavar="K")
    p.add_argument("--n-max", type=int, default=None, metavar="N",
                   help="largest period n detected (default 12)")
    p.add_argument("--channels", nargs="+", default=None,
                   help="strobe channels (default: the model's strobe channels)")
    p.add_argument("--lyapunov", action="store_true",
                   help="compute the model's λ_max where no period is found (tells chaos from "
                        "quasi-periodic motion)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(run=run_sweep)
    return p


def _units(model: Any, param: str) -> tuple[str, dict[str, str]]:
    chans = {c.name: c.unit for c in model.channels}
    if param == model.speed_parameter:
        return model.speed_unit, chans
    for f in dataclasses.fields(model.params):
        if f.name == param:
            return str(f.metadata.get("unit", "")), chans
    return "", chans


def run_sweep(args: argparse.Namespace) -> int:
    """Run the sweep of ``args`` and write its plots and CSV files; print the regime runs."""
    import numpy as np

    from rotor_twin import __version__
    from rotor_twin.config import load_scenario
    from rotor_twin.integrate.sweep import SweepSettings, bifurcation_sweep
    from rotor_twin.report.sweep_plots import write_sweep_plots

    if args.steps < 1:
        raise ConfigError(f"--steps: must be >= 1 (got {args.steps})")
    if args.jobs is not None and args.jobs < 1:
        raise ConfigError(f"--jobs: must be >= 1 (got {args.jobs})")
    if not (np.isfinite(args.start) and np.isfinite(args.stop)):
        raise ConfigError("--from/--to: must be finite numbers")
    sc = load_scenario(args.config)
    model = sc.make_model()
    params = sc.model_params()
    knobs = {k: v for k, v in (("settle_periods", args.settle), ("warmup_periods", args.warmup),
                               ("record_periods", args.record),
                               ("samples_per_period", args.samples_per_period),
                               ("n_max", args.n_max)) if v is not None}
    if args.channels:
        knobs["channels"] = tuple(args.channels)
    if args.lyapunov:
        knobs["lyapunov"] = True
    settings = SweepSettings(**knobs)
    values = np.linspace(args.start, args.stop, args.steps)
    directions = ("forward", "backward") if args.both_directions else ("forward",)
    param = None if args.param == model.speed_parameter else args.param
    t0 = time.perf_counter()
    with contextlib.ExitStack() as stack:
        executor = None
        if args.dask:
            from rotor_twin.integrate.cluster import dask_executor

            executor = stack.enter_context(dask_executor(args.dask, args.jobs))
        result = bifurcation_sweep(type(model), values, param, params=params,
                                   directions=directions, settings=settings,
                                   n_workers=args.jobs, chunks=args.chunks,
                                   progress=False if args.no_progress else None,
                                   executor=executor)
    wall = time.perf_counter() - t0
    out = (Path(args.output) if args.output
           else Path("runs") / f"sweep-{sc.scenario.name}-{args.param}")
    p_unit, c_units = _units(model, result.param)
    plots = write_sweep_plots(result, out, param_unit=p_unit, channel_units=c_units,
                              title=f"{sc.scenario.name}: {model.name}, {result.channels[0]} "
                                    f"against {result.param}")
    info = {"scenario": sc.scenario.name, "config": str(args.config), "model": model.name,
            "paper": getattr(model, "paper", ""), "param": result.param, "param_unit": p_unit,
            "values": [float(v) for v in values], "directions": list(directions),
            "settings": {k: (list(v) if isinstance(v, tuple) else v)
                         for k, v in dataclasses.asdict(result.settings).items()},
            "model_params": {f.name: getattr(params, f.name) for f in dataclasses.fields(params)},
            "software": f"rotor-twin {__version__}", "command": " ".join(sys.argv),
            "wall_s": wall,
            "regimes": {d: [list(r) for r in runs] for d, runs in plots.regimes.items()}}
    (out / "sweep_info.json").write_text(json.dumps(info, indent=1, default=str))
    for d, runs in plots.regimes.items():
        text = ", ".join(f"{r} [{a:.5g}..{b:.5g}]" if a != b else f"{r} [{a:.5g}]"
                         for a, b, r in runs)
        print(f"  {d:<8} {text}")
    print(f"rotor-twin: {len(result)} steps in {wall:.1f} s -> {plots.bifurcation_png}, "
          f"{plots.amplitude_png}, {plots.points_csv}")
    return 0


__all__ = ["add_report_parser", "add_sweep_parser", "default_report_dir", "run_report",
           "run_sweep"]

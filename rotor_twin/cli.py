"""The ``rotor-twin`` command: launch the twin, run single nodes, record, replay, analyse.

Every error of the :class:`rotor_twin.errors.RotorTwinError` family (a wrong scenario, a bad
bag) ends as one line on stderr with a non-zero exit code, never a traceback.
"""
from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence

from rotor_twin import rosenv
from rotor_twin.errors import ConfigError, ModelError, RotorTwinError
from rotor_twin.report.commands import add_report_parser, add_sweep_parser

# Each command imports what it needs when it runs (the imports inside the functions below are
# deliberate, for start-up time): `rotor-twin --help` loads neither the models (numba), nor the
# bag library, nor rclpy; `record` and `play` load no model, `analyze` and `simulate` no node,
# and matplotlib is loaded only for a report.

NODES = ("simulator", "diagnostics", "recorder", "player")


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="rotor-twin", description=__doc__.splitlines()[0])
    p.add_argument("--multi-host", action="store_true",
                   help="opt in to DDS discovery beyond this machine (default: localhost only)")
    sub = p.add_subparsers(dest="command", required=True)

    up = sub.add_parser("up", help="start simulator, diagnostics (and recorder) as separate "
                        "processes")
    up.add_argument("config", help="scenario YAML file")
    up.add_argument("--duration", type=float, help="simulated seconds (default: the scenario's)")
    up.add_argument("--record", metavar="DIR", help="record every twin topic into this bag")
    up.add_argument("--pacing", choices=("realtime", "fast"), help="override the scenario's pacing")
    up.add_argument("--speedup", type=float,
                    help="simulated seconds per wall second (realtime pacing)")
    up.add_argument("--restart", choices=("never", "on-failure"), default="never",
                    help="what to do when a diagnostics/recorder node dies")
    up.add_argument("--run-dir", help="folder for logs and the generated parameter file")

    node = sub.add_parser("node", help="run one node (takes --ros-args ...)")
    node.add_argument("kind", choices=NODES)
    node.add_argument("ros_args", nargs=argparse.REMAINDER)

    chk = sub.add_parser("check", help="validate a scenario file and print the model's channels")
    chk.add_argument("config")

    rec = sub.add_parser("record", help="record topics into a rosbag2 (MCAP) bag until Ctrl-C")
    rec.add_argument("-o", "--output", default=None,
                     help="bag directory (default runs/bag-<time>)")
    rec.add_argument("--topics", nargs="+", default=[], help="topics (default: every twin topic)")
    rec.add_argument("--use-sim-time", action="store_true",
                     help="stamp messages with /clock time")
    rec.add_argument("--flush-period", type=float, default=0.5,
                     help="s between flushes (loss bound)")

    play = sub.add_parser("play", help="republish a bag with its recorded timing, and /clock")
    play.add_argument("bag")
    play.add_argument("--rate", type=float, default=1.0)
    play.add_argument("--loop", action="store_true")
    play.add_argument("--topics", nargs="+", default=[])
    play.add_argument("--start", type=float, default=0.0, help="s after the bag's first message")
    play.add_argument("--duration", type=float, default=0.0, help="s of bag time (0: to the end)")
    play.add_argument("--wait-for-subscribers", type=int, default=0,
                      help="start once this many nodes subscribe to the signals")

    an = sub.add_parser("analyze", help="run the diagnostics over a bag, without DDS")
    an.add_argument("bag")
    an.add_argument("--json", metavar="OUT", help="write the documented JSON here")
    an.add_argument("--plot", metavar="DIR", help="write the report figures here")
    an.add_argument("--quiet", action="store_true", help="only the summary line")

    simc = sub.add_parser("simulate", help="simulate a scenario straight into a bag, without DDS")
    simc.add_argument("config")
    simc.add_argument("--duration", type=float, help="simulated seconds (default: the scenario's)")
    simc.add_argument("-o", "--output", required=True, help="bag directory to create")
    simc.add_argument("--diagnostics", action="store_true",
                      help="also run the diagnostics and record /diagnostics (slower)")
    add_report_parser(sub), add_sweep_parser(sub)
    return p


def _ros_node(kind: str, params: dict) -> int:
    args = ["--ros-args"]
    for k, v in params.items():
        if isinstance(v, list):
            v = "[" + ",".join(f"'{x}'" for x in v) + "]"
        elif isinstance(v, bool):
            v = "true" if v else "false"
        args += ["-p", f"{k}:={v}"]
    return _node(kind, args)


def _record(a: argparse.Namespace) -> int:
    out = a.output or f"runs/bag-{time.strftime('%Y%m%d-%H%M%S')}"
    params: dict = {"output": out, "flush_period": a.flush_period, "use_sim_time": a.use_sim_time}
    if a.topics:
        params["topics"] = a.topics
    print(f"rotor-twin: recording to {out} (ROS_DOMAIN_ID={rosenv.domain_id()}); Ctrl-C stops",
          flush=True)
    return _ros_node("recorder", params)


def _play(a: argparse.Namespace) -> int:
    from rotor_twin.bag.reader import open_bag

    with open_bag(a.bag) as bag:  # fail fast, in one line, on a bad bag
        print(f"rotor-twin: {bag.describe()}", flush=True)
    params: dict = {"bag": a.bag, "rate": float(a.rate), "loop": a.loop, "start": float(a.start),
                    "duration": float(a.duration), "wait_for_subscribers": a.wait_for_subscribers}
    if a.topics:
        params["topics"] = a.topics
    return _ros_node("player", params)


def _analyze(a: argparse.Namespace) -> int:
    from rotor_twin.offline import analyze_bag, status_lines, write_json

    res = analyze_bag(a.bag)
    if not a.quiet:
        for line in status_lines(res):
            print(line)
        for tr in res.transitions():
            print(f"t={tr['t']:8.2f} s  flag {tr['flag']} {tr['event']}")
    if a.json:
        write_json(res, a.json)
    if a.plot:
        from rotor_twin.report.html import write_report

        write_report(a.bag, a.plot, analysis=res)
    print(f"rotor-twin: {len(res.updates)} updates; {res.read['summary']}")
    return 0 if res.read["complete"] else 3


def _simulate(a: argparse.Namespace) -> int:
    from rotor_twin.config import load_scenario
    from rotor_twin.offline import simulate_to_bag

    if a.duration is not None and not a.duration > 0:
        raise ConfigError(f"--duration: must be > 0 (got {a.duration:g}) [s]")
    sc = load_scenario(a.config)
    res = simulate_to_bag(sc, a.output, a.duration, with_diagnostics=a.diagnostics,
                          progress=True)
    print(f"rotor-twin: {res.simulated_s:g} s simulated ({res.samples} samples, {res.messages} "
          f"messages) in {res.wall_s:.2f} s = {res.simulated_s / res.wall_s:.1f}x real time "
          f"-> {res.path}")
    return 0


def _check(path: str) -> int:
    from rotor_twin.config import load_scenario

    sc = load_scenario(path)
    model = sc.make_model()
    print(f"{path}: OK — scenario {sc.scenario.name}, model {model.name} ({model.paper})")
    for c in model.channels:
        print(f"  {c.name:<16} [{c.unit}] {c.quantity}")
    return 0


def _node(kind: str, ros_args: list[str]) -> int:
    args = ["rotor-twin"] + ros_args
    if kind == "simulator":
        from rotor_twin.nodes.simulator import main as m
    elif kind == "diagnostics":
        from rotor_twin.nodes.diagnostics import main as m
    elif kind == "recorder":
        from rotor_twin.nodes.recorder import main as m
    else:
        from rotor_twin.nodes.player import main as m
    return m(args)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``rotor-twin`` console script."""
    args = _parser().parse_args(argv)
    try:
        rosenv.apply(multi_host=args.multi_host)
        if args.command == "up":
            from rotor_twin.launch import Launcher

            return Launcher(args.config, duration=args.duration, record=args.record,
                            restart=args.restart, multi_host=args.multi_host, pacing=args.pacing,
                            speedup=args.speedup, run_dir=args.run_dir).run()
        if args.command == "node":
            return _node(args.kind, args.ros_args)
        if args.command == "check":
            return _check(args.config)
        if args.command == "record":
            return _record(args)
        if args.command == "play":
            return _play(args)
        if args.command == "analyze":
            return _analyze(args)
        if args.command == "simulate":
            return _simulate(args)
        if args.command in ("report", "sweep"):  # arguments, logic: rotor_twin/report/commands.py
            return args.run(args)
    except RotorTwinError as e:
        print(f"rotor-twin: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130
    except ModelError as e:  # a diverging model: one line, never a traceback
        print(f"rotor-twin: error: {e}", file=sys.stderr)
        return 3
    return 1

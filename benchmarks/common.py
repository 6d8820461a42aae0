"""Shared helpers of the benchmark scripts: timing (wall and CPU), ratio and target lines, machine.

Every benchmark prints its figures as lines of three kinds, so that a reader (and the smoke
test) can pick them out of the output:

* ``ratio <what> = <value>x  (<detail>)``: a side-by-side ratio measured in this run;
* ``figure <what> = <value> <unit>  (<detail>)``: an absolute figure (time, rate, memory);
* ``target <what>: <value> vs <rule>: PASS|MISS|N/A [(short by ...)]``: a target of the issue
  (N/A: the comparison cannot be made, e.g. the alternative cannot run at that size).

A MISS never fails the run: the exit status is non-zero only if a benchmark crashed.
"""
from __future__ import annotations

import math
import os
import platform
import resource
import subprocess
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parents[1]
CACHE = REPO / "benchmarks" / ".cache"


@dataclass
class Timing:
    """Wall-clock and CPU (this process) seconds of one measured call, and its return value."""

    wall: float
    cpu: float
    value: Any = None

    @property
    def cpu_share(self) -> float:
        """CPU seconds per wall second (< 1: the process waited, e.g. for a busy core)."""
        return self.cpu / self.wall if self.wall > 0 else float("nan")


def timed(fn: Callable[[], Any]) -> Timing:
    """Run ``fn()`` once; wall time by ``perf_counter``, CPU time by ``process_time``."""
    c0, w0 = time.process_time(), time.perf_counter()
    v = fn()
    return Timing(time.perf_counter() - w0, time.process_time() - c0, v)


def best_of(fn: Callable[[], Any], repeat: int) -> Timing:
    """Least wall and least CPU time over ``repeat`` runs of ``fn()`` (least disturbed by load).

    The value is the last run's. On a shared machine the wall time of a run includes the time
    spent waiting for a core; its CPU time does not, so the two minima are kept separately.
    """
    runs = [timed(fn) for _ in range(max(1, repeat))]
    return Timing(min(r.wall for r in runs), min(r.cpu for r in runs), runs[-1].value)


def fmt(v: float, digits: int = 3) -> str:
    """A number with ``digits`` significant digits (thousands separated for large values)."""
    if v is None or not math.isfinite(v):
        return str(v)
    if abs(v) >= 10 ** digits:
        return f"{v:,.0f}"
    return f"{v:.{digits}g}"


@dataclass
class Row:
    """One line of the results table of docs/performance.md."""

    section: str
    what: str
    value: str
    cpu: str = ""
    target: str = ""
    verdict: str = ""


@dataclass
class Context:
    """What a benchmark receives: the mode, a scratch folder, and where results are collected."""

    quick: bool
    scratch: Path
    rows: list[Row] = field(default_factory=list)
    targets: list[dict[str, Any]] = field(default_factory=list)
    data: dict[str, Any] = field(default_factory=dict)
    section: str = ""

    def figure(self, what: str, value: float, unit: str, detail: str = "", *,
               cpu: str = "", digits: int = 3) -> None:
        """Print (and record) an absolute figure."""
        text = f"{fmt(value, digits)} {unit}".strip() if math.isfinite(value) else "—"
        print(f"figure {what} = {text}" + (f"  ({detail})" if detail else ""), flush=True)
        self.rows.append(Row(self.section, what, text, cpu))

    def ratio(self, what: str, value: float, detail: str = "", *, cpu: str = "") -> None:
        """Print (and record) a side-by-side ratio."""
        print(f"ratio {what} = {fmt(value)}x" + (f"  ({detail})" if detail else ""), flush=True)
        self.rows.append(Row(self.section, what, f"{fmt(value)}×", cpu))

    def note(self, text: str) -> None:
        """Print an explanatory line (not recorded)."""
        print(f"  {text}", flush=True)

    def target(self, what: str, value: float | None, threshold: float, unit: str = "x", *,
               higher_is_better: bool = True, extra_ok: bool = True, why: str = "") -> bool:
        """Print a target line with PASS/MISS (a MISS says by how much); never raises.

        ``extra_ok`` is a further condition of the target (e.g. "without loss", "at equal or
        better error"); ``why`` says what it was when it fails.
        """
        measured = value is not None and math.isfinite(value)
        if not measured:
            ok = False
            miss = "not measurable" + (f": {why}" if why else "")
            shown = "n/a"
        else:
            ok = (value >= threshold) if higher_is_better else (value <= threshold)
            ok = ok and extra_ok
            shown = f"{fmt(value)}{unit}"
            if not ((value >= threshold) if higher_is_better else (value <= threshold)):
                f = ((threshold / value if higher_is_better else value / threshold) if value
                     else math.inf)
                miss = f"short by a factor {fmt(f)}"
            elif not extra_ok:
                miss = why or "side condition failed"
            else:
                miss = ""
        rule = (">= " if higher_is_better else "<= ") + f"{fmt(threshold)}{unit}"
        verdict = "PASS" if ok else ("MISS" if measured else "N/A")
        print(f"target {what}: {shown} vs {rule}: {verdict}" + (f" ({miss})" if miss else ""),
              flush=True)
        self.targets.append({"section": self.section, "what": what, "value": shown, "rule": rule,
                             "verdict": verdict, "miss": miss})
        for r in reversed(self.rows):  # attach to the row of the same figure if there is one
            if r.what == what and not r.target:
                r.target, r.verdict = rule, verdict + (f" ({miss})" if miss else "")
                break
        else:
            self.rows.append(Row(self.section, what, shown, "", rule,
                                 verdict + (f" ({miss})" if miss else "")))
        return ok


def load_average() -> tuple[float, float, float]:
    """The 1, 5 and 15 minute load averages."""
    try:
        return os.getloadavg()
    except OSError:  # pragma: no cover
        return (float("nan"),) * 3


def rss_mb() -> float:
    """Current resident set size of this process [MB] (VmRSS of /proc/self/status)."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    except OSError:  # pragma: no cover
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def peak_rss_mb() -> float:
    """Peak resident set size of this process so far [MB] (getrusage ru_maxrss)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def machine() -> dict[str, Any]:
    """What the numbers were measured on: cores, CPU model, versions, load."""
    cpu = platform.processor() or "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:  # pragma: no cover
        pass
    import numba
    import numpy
    import scipy

    try:
        from importlib.metadata import version

        import nolds  # noqa: F401  (imported only to fail here when nolds is missing)

        nolds_v = version("nolds")
    except Exception:  # pragma: no cover
        nolds_v = "not installed"
    try:
        gcc = subprocess.run(["gcc", "--version"], capture_output=True, text=True,
                             timeout=10).stdout.splitlines()[0]
    except (OSError, IndexError, subprocess.SubprocessError):
        gcc = "not found"
    return {
        "nproc": os.cpu_count(),
        "cpu": cpu,
        "python": platform.python_version(),
        "numba": numba.__version__,
        "numpy": numpy.__version__,
        "scipy": scipy.__version__,
        "nolds": nolds_v,
        "gcc": gcc,
        "kernel": platform.release(),
        "load": load_average(),
    }


def print_machine(info: dict[str, Any]) -> None:
    """Print the machine block at the top of a run."""
    la = info["load"]
    print(f"machine: nproc={info['nproc']}, CPU {info['cpu']}, Linux {info['kernel']}")
    print(f"versions: Python {info['python']}, numba {info['numba']}, numpy {info['numpy']}, "
          f"scipy {info['scipy']}, nolds {info['nolds']}, {info['gcc']}")
    print(f"load average at start: {la[0]:.2f} {la[1]:.2f} {la[2]:.2f} (1/5/15 min) on "
          f"{info['nproc']} cores", flush=True)


def repo_python() -> str:
    """The interpreter running the benchmarks (the project's .venv one when run as documented)."""
    return sys.executable

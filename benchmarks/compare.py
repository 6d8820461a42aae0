"""Two checkouts benchmarked side by side: ``python -m benchmarks.compare --base DIR [--rounds N]``.

Runs ``benchmarks.run --json`` of the checkout ``--base`` (e.g. a ``git worktree`` of the commit
before a change) and of this one alternately, ``--rounds`` times each (base, this, base, this,
...), so that both see the same machine load, and prints every figure of both with the ratio
this/base and a verdict. Each side's figure is its best over the rounds (the least disturbed by
other work on a shared machine): the highest rate or speed-up, the lowest time or size. Other
arguments (``--quick``, ``--only NAME ...``) are passed to ``benchmarks.run``; ``--markdown
FILE`` writes the comparison as a Markdown table (for ``docs/performance.md``).

A figure is "worse" when this checkout's best is more than ``--tolerance`` (default 5 %) on the
wrong side of the base's best. The base is run with this checkout's interpreter and
``PYTHONPATH`` set to it, so the two differ only in their code.
"""
from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
_NUMBER = re.compile(r"^\s*([-+]?[0-9][0-9,]*\.?[0-9]*(?:[eE][-+]?[0-9]+)?)\s*(.*)$")
# units whose figure is better when lower (times, sizes, latencies); everything else (rates,
# speed-ups "x"/"×", samples/s, real-time factors) is better when higher
_ZERO = 1e-9  # figures smaller than this in magnitude are zero (no ratio is meaningful)
_LOWER = ("s", "ms", "µs", "us", "ns", "MB", "MiB", "GB", "KB", "kB", "B", "s/update")


def _parse(value: str) -> tuple[float, str] | None:
    m = _NUMBER.match(value.replace("×", "x"))
    if not m:
        return None
    try:
        return float(m.group(1).replace(",", "")), m.group(2).strip()
    except ValueError:
        return None


def _lower_is_better(unit: str) -> bool:
    head = unit.split()[0] if unit else ""
    return head in _LOWER


def _run(tree: Path, args: list[str], out: Path) -> dict:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(tree) + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH")
                                     else "")
    cmd = [sys.executable, "-m", "benchmarks.run", "--json", str(out), *args]
    print(f"-- {tree}: {' '.join(cmd[1:])}", flush=True)
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, cwd=tree, env=env, capture_output=True, text=True, timeout=7200)
    print(f"   {time.perf_counter() - t0:.0f} s, exit {proc.returncode}", flush=True)
    if not out.exists():
        raise RuntimeError(f"{tree}: benchmarks.run wrote no JSON:\n{proc.stderr[-2000:]}")
    return json.loads(out.read_text())


def _best(runs: list[dict]) -> dict[tuple[str, str], tuple[float, str]]:
    best: dict[tuple[str, str], tuple[float, str]] = {}
    for r in runs:
        for row in r["rows"]:
            p = _parse(row["value"])
            if p is None:
                continue
            key = (row["section"], row["what"])
            if key not in best:
                best[key] = p
            else:
                v, unit = best[key]
                better = min if _lower_is_better(unit) else max
                best[key] = (better(v, p[0]), unit)
    return best


def compare(base: dict[tuple[str, str], tuple[float, str]],
            new: dict[tuple[str, str], tuple[float, str]],
            tolerance: float) -> list[tuple[str, str, str, str, str, str]]:
    """Rows (section, what, base, this, this/base, verdict) for figures present in both."""
    rows = []
    for key in base:
        if key not in new:
            continue
        (b, unit), (n, _) = base[key], new[key]
        ratio = n / b if b else float("nan")
        low = _lower_is_better(unit)
        if max(abs(b), abs(n)) < _ZERO:  # e.g. a memory slope of 1e-13 MB/h: both are zero
            verdict = "same (both zero)"
        else:
            worse = (ratio > 1 + tolerance) if low else (ratio < 1 - tolerance)
            verdict = "worse" if worse else "same or better"
        rows.append((key[0], key[1], f"{b:.4g} {unit}", f"{n:.4g} {unit}", f"{ratio:.3f}",
                     verdict))
    return rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.compare",
                                 description=__doc__.splitlines()[0])
    ap.add_argument("--base", required=True, type=Path, help="the other checkout (the 'before')")
    ap.add_argument("--rounds", type=int, default=2, help="runs of each side (default 2)")
    ap.add_argument("--tolerance", type=float, default=0.05, help="worse beyond this (0.05)")
    ap.add_argument("--markdown", type=Path, help="write the comparison as a Markdown table")
    a, rest = ap.parse_known_args(argv)
    if a.rounds < 1:
        ap.error("--rounds: must be >= 1")
    runs: dict[str, list[dict]] = {"base": [], "this": []}
    with tempfile.TemporaryDirectory(prefix="rotor-twin-compare-") as tmp:
        for i in range(a.rounds):
            for side, tree in (("base", a.base.resolve()), ("this", REPO)):
                runs[side].append(_run(tree, rest, Path(tmp) / f"{side}{i}.json"))
    rows = compare(_best(runs["base"]), _best(runs["this"]), a.tolerance)
    width = max((len(f"{r[0]}: {r[1]}") for r in rows), default=10)
    print(f"\n{'figure':<{width}}  {'base':>16}  {'this':>16}  this/base  verdict")
    for r in rows:
        print(f"{r[0] + ': ' + r[1]:<{width}}  {r[2]:>16}  {r[3]:>16}  {r[4]:>9}  {r[5]}")
    n_worse = sum(r[5] == "worse" for r in rows)
    print(f"\n{len(rows)} figures, {n_worse} worse by more than {a.tolerance:.0%} "
          f"(best of {a.rounds} interleaved runs each)")
    if a.markdown:
        lines = ["| benchmark | figure | before | after | after/before | verdict |",
                 "|---|---|---|---|---|---|"]
        lines += [f"| {r[0]} | {r[1]} | {r[2]} | {r[3]} | {r[4]} | {r[5]} |" for r in rows]
        a.markdown.write_text("\n".join(lines) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())

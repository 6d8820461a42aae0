"""Read what a report plots from a bag: the signal channels, keyphasor events and the scenario.

Any bag with the twin's standard message types will do (live recording, replay, offline
``simulate``, a bag written by another tool with only ``/rotor_twin/signals``). Only the channels
the report draws are kept (displacements, bearing forces, the analysed pair, the shaft angle and
speed), and at most ``max_samples`` rows (the newest), so memory stays bounded for long bags;
what was left out is said in :attr:`BagData.notes`.
"""
from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from rotor_twin.bag.reader import open_bag
from rotor_twin.pipeline import KeyphasorShaft, keyphasor_shaft, pick_channels
from rotor_twin.report.errors import NoSignalError
from rotor_twin_msgs_py import topics as T
from rotor_twin_msgs_py.blocks import ContractError, decode_scenario, msg_to_block, stamp_to_ns

MAX_TRACES = 6      #: displacement traces drawn (analysed pair first)
MAX_FORCES = 6      #: force traces drawn
MAX_ORBITS = 4      #: bearings whose orbit is drawn


@dataclass(frozen=True)
class ChannelPlan:
    """Which channels the report draws, chosen from the stream's names, units and the scenario."""

    analysed: tuple[str, ...]
    displacements: tuple[str, ...]
    forces: tuple[str, ...]
    orbits: tuple[tuple[str, str], ...]
    shaft: KeyphasorShaft | None     #: the diagnostics' keyphasor shaft (:func:`keyphasor_shaft`)
    omitted: dict[str, int] = field(default_factory=dict)

    def columns(self) -> list[str]:
        """Every channel the report needs, without repeats, in a stable order."""
        names: list[str] = []
        for n in (*self.analysed, *self.displacements, *self.forces,
                  *(c for pair in self.orbits for c in pair)):
            if n not in names:
                names.append(n)
        if self.shaft is not None:
            for c in (self.shaft.angle, self.shaft.speed):
                if c and c not in names:
                    names.append(c)
        return names


def _quantities(info: dict[str, Any]) -> dict[str, str]:
    return {c.get("name", ""): c.get("quantity", "") for c in info.get("channels", []) or []
            if isinstance(c, dict)}


def _partner(name: str, names: tuple[str, ...]) -> str | None:
    for px, py in (("x", "y"), ("dx", "dy")):
        if name.startswith(px) and py + name[len(px):] in names:
            return py + name[len(px):]
    return None


def plan_channels(names: tuple[str, ...], units: tuple[str, ...], info: dict[str, Any],
                  wanted: list[str] | None = None) -> ChannelPlan:
    """Choose the channels to draw (see the module docstring); ``wanted`` = analysed channels."""
    unit = dict(zip(names, units))
    qty = _quantities(info)
    wanted = list(wanted or []) or list((info.get("diagnostics") or {}).get("channels") or [])
    try:
        analysed = tuple(pick_channels(names, units, [w for w in wanted if w in names]))
    except KeyError:
        analysed = tuple(pick_channels(names, units, []))

    def is_disp(n: str) -> bool:
        q = qty.get(n)
        return unit[n] == "m" and (q == "position" or (q is None and not n.startswith("v")))

    def is_force(n: str) -> bool:
        q = qty.get(n)
        return unit[n] in ("N", "N m") and (q == "effort" or q is None)

    disp_all = [n for n in names if is_disp(n)]
    disp = [n for n in analysed if unit.get(n) == "m"]
    disp += [n for n in disp_all if n not in disp]
    forces_all = [n for n in names if is_force(n)]
    pairs: list[tuple[str, str]] = []
    if len(analysed) >= 2 and unit.get(analysed[0]) == unit.get(analysed[1]) == "m":
        pairs.append((analysed[0], analysed[1]))
    for n in disp_all:
        p = _partner(n, names)
        if p is not None and (n, p) not in pairs and p in disp_all:
            pairs.append((n, p))
    shaft = keyphasor_shaft(names, units, info)
    omitted = {"displacements": max(0, len(disp) - MAX_TRACES),
               "forces": max(0, len(forces_all) - MAX_FORCES),
               "orbits": max(0, len(pairs) - MAX_ORBITS)}
    return ChannelPlan(analysed=analysed, displacements=tuple(disp[:MAX_TRACES]),
                       forces=tuple(forces_all[:MAX_FORCES]), orbits=tuple(pairs[:MAX_ORBITS]),
                       shaft=shaft, omitted={k: v for k, v in omitted.items() if v})


@dataclass
class BagData:
    """The samples and events a report draws (SI), with what the read found."""

    path: str
    scenario: dict[str, Any]
    t: np.ndarray
    y: np.ndarray
    names: tuple[str, ...]
    units: tuple[str, ...]
    dt: float
    plan: ChannelPlan
    keyphasor: dict[str, np.ndarray]
    notes: list[str]
    read_summary: str
    complete: bool
    recorded_span: tuple[float, float]

    @property
    def fs(self) -> float:
        """Sample rate [Hz]."""
        return 1.0 / self.dt

    def column(self, name: str) -> np.ndarray:
        """Samples of channel ``name``."""
        try:
            return self.y[:, self.names.index(name)]
        except ValueError:
            raise KeyError(f"no channel {name!r} (have: {', '.join(self.names)})") from None

    def unit(self, name: str) -> str:
        """SI unit of channel ``name``."""
        return self.units[self.names.index(name)]

    def segments(self) -> list[tuple[int, int]]:
        """Index ranges [a, b) without gaps (a gap: more than 1.5 sample periods)."""
        if self.t.size < 2:
            return [(0, int(self.t.size))]
        cut = np.nonzero(np.diff(self.t) > 1.5 * self.dt)[0] + 1
        edges = [0, *cut.tolist(), int(self.t.size)]
        return list(zip(edges[:-1], edges[1:]))

    def tail_segment(self) -> slice:
        """The last gap-free stretch (spectra, sections and waterfalls need uniform samples)."""
        a, b = self.segments()[-1]
        return slice(a, b)

    def pulses(self, shaft: str | None = None) -> np.ndarray:
        """Keyphasor times [s] of ``shaft`` from the keyphasor topic (empty if none)."""
        if not self.keyphasor:
            return np.empty(0)
        if shaft is not None and shaft in self.keyphasor:
            return self.keyphasor[shaft]
        if len(self.keyphasor) == 1 and shaft is None:
            return next(iter(self.keyphasor.values()))
        return np.empty(0)


def load_bag(path: str | Path, *, max_samples: int = 1_000_000,
             analysed: list[str] | None = None) -> BagData:
    """Read the report's channels, keyphasor events and scenario from a bag (see module doc)."""

    if max_samples < 16:
        raise ValueError(f"max_samples: must be >= 16 (got {max_samples})")
    info: dict[str, Any] = {}
    notes: list[str] = []
    blocks: deque[tuple[np.ndarray, np.ndarray]] = deque()
    rows = 0
    dropped_rows = 0
    layout: tuple[tuple[str, ...], tuple[str, ...]] | None = None
    plan: ChannelPlan | None = None
    cols: list[int] = []
    dt = float("nan")
    bad_blocks = 0
    other_layout = 0
    first_t = last_t = None
    kp: dict[str, list[float]] = {}
    with open_bag(path) as bag:
        if T.SIGNALS.name not in bag.topics:
            raise NoSignalError(f"{path}: no {T.SIGNALS.name} topic: nothing to plot (has: "
                                f"{', '.join(sorted(bag.topics)) or 'no topics'})")
        wanted = [n for n in (T.SCENARIO.name, T.SIGNALS.name, T.KEYPHASOR.name) if n in bag.topics]
        for m in bag.messages(wanted):
            if m.topic == T.SCENARIO.name:
                try:
                    info = decode_scenario(m.decoded.data)
                except (ContractError, AttributeError):
                    notes.append("the scenario message does not decode: header incomplete")
                continue
            if m.topic == T.KEYPHASOR.name:
                try:
                    d = m.decoded
                    kp.setdefault(str(d.source) or "shaft",
                                  []).append(stamp_to_ns(d.time_ref) * 1e-9)
                except AttributeError:
                    pass
                continue
            try:
                blk = msg_to_block(m.decoded)
            except (ContractError, AttributeError, ValueError):
                bad_blocks += 1
                continue
            if blk.t.size == 0:
                continue
            if layout is None:
                layout = (blk.names, blk.units)
                plan = plan_channels(blk.names, blk.units, info, analysed)
                cols = [blk.names.index(c) for c in plan.columns()]
                dt = blk.dt
            elif (blk.names, blk.units) != layout:
                other_layout += 1
                continue
            if first_t is None:
                first_t = float(blk.t[0])
            last_t = float(blk.t[-1])
            blocks.append((blk.t, blk.y[:, cols]))
            rows += blk.t.size
            while blocks and rows - blocks[0][0].size >= max_samples:
                dropped_rows += blocks[0][0].size
                rows -= blocks.popleft()[0].size
        report = bag.report
        summary, complete = report.summary(), bool(report.complete)
    if layout is None or plan is None or not blocks:
        raise NoSignalError(f"{path}: no decodable signal block on {T.SIGNALS.name}"
                            + (f" ({bad_blocks} did not follow the contract)" if bad_blocks
                               else ""))
    t = np.concatenate([b[0] for b in blocks])
    y = np.concatenate([b[1] for b in blocks])
    if t.size > max_samples:
        dropped_rows += t.size - max_samples
        t, y = t[-max_samples:], y[-max_samples:]
    if np.any(np.diff(t) <= 0):
        order = np.argsort(t, kind="stable")
        t, y = t[order], y[order]
        keep = np.concatenate(([True], np.diff(t) > 0))
        notes.append(f"signal blocks out of time order or repeated: sorted, {int((~keep).sum())} "
                     "duplicate samples dropped")
        t, y = t[keep], y[keep]
    if not (np.isfinite(dt) and dt > 0):
        dt = float(np.median(np.diff(t))) if t.size > 1 else 1.0
    if dropped_rows:
        notes.append(f"long bag: the report covers the last {t[-1] - t[0]:.4g} s of the "
                     f"{(last_t or 0) - (first_t or 0):.4g} s recorded (max_samples={max_samples})")
    if bad_blocks:
        notes.append(f"{bad_blocks} signal message(s) did not follow the block contract: skipped")
    if other_layout:
        notes.append(f"{other_layout} signal block(s) with another channel layout: skipped")
    names = tuple(plan.columns())
    units = tuple(layout[1][layout[0].index(n)] for n in names)
    data = BagData(path=str(path), scenario=info, t=t, y=y, names=names, units=units, dt=float(dt),
                   plan=plan, keyphasor={k: np.unique(np.asarray(v)) for k, v in kp.items()},
                   notes=notes, read_summary=summary, complete=complete,
                   recorded_span=(first_t or 0.0, last_t or 0.0))
    gaps = len(data.segments()) - 1
    if gaps:
        seg = data.tail_segment()
        notes.append(f"{gaps} gap(s) in the signal: spectra, sections and the waterfall use "
                     f"the last gap-free {t[seg.stop - 1] - t[seg.start]:.4g} s")
    return data


__all__ = ["BagData", "ChannelPlan", "MAX_FORCES", "MAX_ORBITS", "MAX_TRACES",
           "load_bag", "plan_channels"]

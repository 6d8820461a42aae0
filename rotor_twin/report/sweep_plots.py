"""Plots of a bifurcation sweep: the bifurcation diagram and the amplitude-frequency curve.

Input is a :class:`rotor_twin.integrate.sweep.SweepResult` (forward and/or backward branches of
a continuation in one parameter). The bifurcation diagram draws every stroboscopic Poincaré
point of the first strobe channel against the parameter, with a strip of the detected regime
per direction underneath; the amplitude-frequency curve draws half the peak-to-peak of that
channel, forward and backward, so jumps and hysteresis loops show as two branches.
:func:`write_sweep_plots` writes both PNGs and the CSV files of the result.
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Patch

from rotor_twin.report.style import axis_label, new_figure, save_png, si_scale, styled

_DIR_STYLE = {"forward": dict(color="#1f77b4", marker="o", label="forward (increasing)"),
              "backward": dict(color="#f4a3a3", marker="o", label="backward (decreasing)")}
_REGIME_COLORS = {"period-1": "#2ca02c", "period-2": "#98df8a", "period-3": "#bcbd22",
                  "quasi-periodic": "#1f77b4", "chaotic": "#d62728", "quasi/chaotic": "#9467bd",
                  "long-period": "#ff7f0e", "diverged": "#000000"}


_HIGHER_PERIODS = ("#17becf", "#8c564b", "#e377c2", "#aec7e8", "#c49c94", "#f7b6d2", "#dbdb8d",
                   "#9edae5")


def regime_color(label: str) -> str:
    """Colour of a sweep regime label ('period-n', 'quasi-periodic', 'chaotic', ...)."""
    if label in _REGIME_COLORS:
        return _REGIME_COLORS[label]
    if label.startswith("period-") and label[7:].isdigit():
        return _HIGHER_PERIODS[(int(label[7:]) - 4) % len(_HIGHER_PERIODS)]
    return "#7f7f7f"


def _regime_rank(label: str) -> tuple[int, int]:
    if label.startswith("period-") and label[7:].isdigit():
        return (0, int(label[7:]))
    order = ("quasi-periodic", "long-period", "quasi/chaotic", "chaotic", "diverged")
    return (1, order.index(label) if label in order else len(order))


def regime_runs(values: np.ndarray,
                regimes: tuple[str, ...] | list[str]) -> list[tuple[float, float, str]]:
    """Consecutive steps with the same regime as ``(first value, last value, regime)``."""
    runs: list[tuple[float, float, str]] = []
    for v, r in zip(np.asarray(values, dtype=float), regimes):
        if runs and runs[-1][2] == r:
            runs[-1] = (runs[-1][0], float(v), r)
        else:
            runs.append((float(v), float(v), r))
    return runs


def _directions(result: Any) -> list[str]:
    return [d for d in ("forward", "backward") if np.any(result.direction == d)]


def bifurcation_figure(result: Any, *, channel: int = 0, param_unit: str = "",
                       channel_unit: str = "", title: str = "") -> Figure:
    """Poincaré points of strobe channel ``channel`` against the swept parameter, per direction.

    Below the diagram, one strip per direction colours each step by its detected regime
    (period-n / quasi-periodic / chaotic / diverged) and names each run of equal regimes.
    """
    dirs = _directions(result)
    name = result.channels[channel]
    allp = [p[:, channel] for p in result.poincare if p.size]
    sc = si_scale(np.concatenate(allp) if allp else np.zeros(1), channel_unit)
    with styled():
        fig = new_figure(height=5.6)
        ax, axr = fig.subplots(2, 1, sharex=True, height_ratios=(5, 0.55 + 0.45 * len(dirs)))
        for d in [x for x in ("backward", "forward") if x in dirs]:  # forward drawn on top
            br = result.branch(d)
            xs = np.concatenate([np.full(p.shape[0], v) for v, p in zip(br.values, br.poincare)
                                 if p.size] or [np.empty(0)])
            ys = np.concatenate([p[:, channel] for p in br.poincare if p.size] or [np.empty(0)])
            st = _DIR_STYLE[d]
            ax.scatter(xs, ys * sc.factor, s=6 if d == "forward" else 18, c=st["color"],
                       marker=st["marker"], lw=0, label=st["label"])
        ax.set_ylabel(axis_label(f"{name} at the Poincaré section", sc.unit))
        ax.set_title(title or f"bifurcation diagram: {result.model}, {name} against {result.param}")
        handles, labels = ax.get_legend_handles_labels()
        ax.legend(handles[::-1], labels[::-1], loc="upper left", markerscale=2.0)
        _regime_strip(fig, axr, result, dirs)
        axr.set_xlabel(axis_label(result.param, param_unit))
    return fig


def _regime_strip(fig: Figure, ax: Any, result: Any, dirs: list[str]) -> None:
    seen: dict[str, str] = {}
    for row, d in enumerate(dirs):
        br = result.branch(d)
        order = np.argsort(br.values)
        v = br.values[order]
        regs = [br.regime[i] for i in order]
        if v.size > 1:
            edges = np.concatenate(([v[0] - 0.5 * (v[1] - v[0])], 0.5 * (v[1:] + v[:-1]),
                                    [v[-1] + 0.5 * (v[-1] - v[-2])]))
        else:
            edges = np.array([v[0] - 0.5, v[0] + 0.5])
        for i, r in enumerate(regs):
            ax.axvspan(edges[i], edges[i + 1], ymin=(row + 0.1) / len(dirs),
                       ymax=(row + 0.9) / len(dirs), color=regime_color(r), lw=0)
            seen.setdefault(r, regime_color(r))
    ax.set_ylim(0, len(dirs))
    ax.set_yticks([i + 0.5 for i in range(len(dirs))], [d for d in dirs])
    ax.set_ylabel("regime", fontsize=8)
    ax.grid(False)
    fig.legend(handles=[Patch(color=seen[r], label=r) for r in sorted(seen, key=_regime_rank)],
               loc="outside lower center", ncols=min(10, len(seen)), fontsize=7.5)


def amplitude_figure(result: Any, *, param_unit: str = "", channel_unit: str = "",
                     title: str = "") -> Figure:
    """Amplitude (half peak-to-peak of the first strobe channel) against the parameter.

    Forward steps are joined in increasing order, backward steps in decreasing order, so a
    jump shows where the two branches part (a hysteresis loop between coexisting attractors).
    """
    dirs = _directions(result)
    name = result.channels[0]
    sc = si_scale(result.amplitude, channel_unit)
    with styled():
        fig = new_figure(height=4.2)
        ax = fig.subplots()
        for d in dirs:
            br = result.branch(d)
            st = _DIR_STYLE[d]
            ax.plot(br.values, br.amplitude * sc.factor, marker=">" if d == "forward" else "<",
                    ms=4, lw=1.0, color=st["color"], label=st["label"])
        ax.set_xlabel(axis_label(result.param, param_unit))
        ax.set_ylabel(axis_label(f"amplitude of {name} (½ peak-to-peak)", sc.unit))
        ax.set_title(title or f"amplitude-frequency curve: {result.model}, {name} "
                              f"against {result.param}")
        ax.legend(loc="upper left")
    return fig


@dataclass(frozen=True)
class SweepPlots:
    """Files written by :func:`write_sweep_plots`, and the regime runs per direction."""

    out_dir: Path
    bifurcation_png: Path
    amplitude_png: Path
    points_csv: Path
    steps_csv: Path
    regimes: dict[str, list[tuple[float, float, str]]]


def write_sweep_plots(result: Any, out_dir: str | Path, *, param_unit: str = "",
                      channel_units: Mapping[str, str] | None = None, title: str = "",
                      dpi: float = 110.0) -> SweepPlots:
    """Write ``bifurcation.png``, ``amplitude.png``, ``sweep_points.csv`` and ``sweep_steps.csv``.

    ``sweep_points.csv`` has one line per Poincaré point (direction, parameter value, regime,
    period, amplitude, mean, Lyapunov exponent, k, strobe channels); ``sweep_steps.csv`` one
    line per step (see :meth:`rotor_twin.integrate.sweep.SweepResult.to_csv`).
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    unit = (channel_units or {}).get(result.channels[0], "")
    bif = save_png(bifurcation_figure(result, param_unit=param_unit, channel_unit=unit,
                                      title=title), out / "bifurcation.png", dpi=dpi)
    amp = save_png(amplitude_figure(result, param_unit=param_unit, channel_unit=unit),
                   out / "amplitude.png", dpi=dpi)
    pts = result.to_csv(out / "sweep_points.csv", points=True)
    steps = result.to_csv(out / "sweep_steps.csv", points=False)
    regimes = {}
    for d in _directions(result):
        br = result.branch(d)
        regimes[d] = regime_runs(br.values, br.regime)
    return SweepPlots(out_dir=out, bifurcation_png=bif, amplitude_png=amp, points_csv=pts,
                      steps_csv=steps, regimes=regimes)


__all__ = ["SweepPlots", "amplitude_figure", "bifurcation_figure", "regime_color", "regime_runs",
           "write_sweep_plots"]

"""One look for every report figure: Agg canvas, SI units with engineering prefixes, labelled axes.

Figures are built as :class:`matplotlib.figure.Figure` objects attached to an Agg canvas, never
through ``pyplot``: no GUI backend is touched, no global figure list grows, and the report can be
made on a headless machine or in a worker thread. The style is applied per figure through
:func:`new_figure` (an ``rc_context``), so importing this module changes nothing globally.

Values stay in SI; only the axis labels carry an engineering prefix chosen from the data
(``x_B [µm]`` with the data multiplied by 1e6), the way a rotor engineer reads a probe trace.
"""
from __future__ import annotations

import math
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from cycler import cycler
from matplotlib import rc_context
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

if TYPE_CHECKING:
    from matplotlib.typing import RcKeyType

#: matplotlib rc settings of every report figure (keys typed as rc_context takes them)
RC: dict[RcKeyType, Any] = {
    "font.size": 9.0,
    "axes.titlesize": 10.0,
    "axes.labelsize": 9.0,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "grid.linewidth": 0.6,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "legend.fontsize": 8.0,
    "legend.frameon": False,
    "lines.linewidth": 0.8,
    "xtick.labelsize": 8.0,
    "ytick.labelsize": 8.0,
    "figure.dpi": 100.0,
    "savefig.dpi": 100.0,
    "image.cmap": "viridis",
    "axes.prop_cycle": cycler(color=[
        "#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#17becf", "#7f7f7f"]),
}

#: colours with a fixed meaning across figures
COLORS = {
    "forward": "#1f77b4",
    "backward": "#d62728",
    "keyphasor": "#d62728",
    "warn": "#ff9f1c",
    "error": "#d62728",
    "order_line": "#ffffff",
    "peak": "#d62728",
}

#: default figure width [inch] (pages are ~1000 px wide at 100 dpi)
WIDTH = 10.0

_PREFIXES = ((1e-12, "p"), (1e-9, "n"), (1e-6, "µ"), (1e-3, "m"), (1.0, ""), (1e3, "k"),
             (1e6, "M"), (1e9, "G"))
# units that take an engineering prefix (angles in rad and ratios stay as they are)
_PREFIXABLE = {"m", "N", "N m", "m/s", "W", "Hz", "Pa", "s"}


@dataclass(frozen=True)
class Scaled:
    """A unit with an engineering prefix: multiply SI values by ``factor`` to plot in ``unit``."""

    factor: float
    unit: str


def si_scale(values: Any, unit: str) -> Scaled:
    """Engineering prefix for SI ``values`` in ``unit`` (largest |value| between 1 and 1000).

    Only plain SI units take a prefix (m, N, N m, m/s, W, Hz, Pa, s); others (rad, rad/s, 1)
    are returned unscaled. Non-finite values are ignored; all-zero data keep the base unit.
    """
    if unit not in _PREFIXABLE:
        return Scaled(1.0, unit)
    a = np.asarray(values, dtype=float)
    a = a[np.isfinite(a)] if a.size else a
    peak = float(np.max(np.abs(a))) if a.size else 0.0
    if not peak > 0.0:
        return Scaled(1.0, unit)
    exp3 = 3 * math.floor(math.log10(peak) / 3.0)
    exp3 = min(max(exp3, -12), 9)
    mult = 10.0 ** exp3
    prefix = dict(_PREFIXES).get(mult, "")
    if unit == "N m" and prefix:
        return Scaled(1.0 / mult, f"{prefix}N m")
    return Scaled(1.0 / mult, f"{prefix}{unit}")


def axis_label(name: str, unit: str) -> str:
    """``"name [unit]"`` (``"name [-]"`` for dimensionless quantities)."""
    u = unit if unit not in ("", "1") else "-"
    return f"{name} [{u}]"


def new_figure(width: float = WIDTH, height: float = 4.0) -> Figure:
    """A figure of the report style on its own Agg canvas (no pyplot state)."""
    with rc_context(RC):
        fig = Figure(figsize=(width, height), layout="constrained")
        FigureCanvasAgg(fig)
    return fig


@contextmanager
def styled() -> Iterator[None]:
    """Context in which axes are created and drawn with the report's rc settings."""
    with rc_context(RC):
        yield


def save_png(fig: Figure, path: str | Path, dpi: float = 100.0) -> Path:
    """Render ``fig`` to a PNG file and return the path."""
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    with rc_context(RC):
        fig.savefig(p, format="png", dpi=dpi)
    return p


def png_bytes(fig: Figure, dpi: float = 100.0) -> bytes:
    """Render ``fig`` to PNG bytes."""
    import io

    buf = io.BytesIO()
    with rc_context(RC):
        fig.savefig(buf, format="png", dpi=dpi)
    return buf.getvalue()


def note_axes(ax: Any, text: str) -> None:
    """Write ``text`` in the middle of ``ax`` and hide its frame (a panel without data)."""
    ax.set_axis_off()
    ax.text(0.5, 0.5, text, ha="center", va="center", transform=ax.transAxes, wrap=True,
            fontsize=9, color="#555555")


__all__ = ["COLORS", "RC", "Scaled", "WIDTH", "axis_label", "new_figure", "note_axes",
           "png_bytes", "save_png", "si_scale", "styled"]

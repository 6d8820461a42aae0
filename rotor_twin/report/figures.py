"""The figures rotor engineers read, one function each: numpy arrays and analysis results in,
a :class:`matplotlib.figure.Figure` out. No bag I/O here (see :mod:`rotor_twin.report.html`).

Every function draws in SI with engineering prefixes on the axis labels
(:func:`rotor_twin.report.style.si_scale`), labels every axis with the quantity and its unit, and
returns a figure on its own Agg canvas. Peak labels are drawn as annotations with the gid
``"peak-label"`` so that :func:`drawn_labels` can read back exactly what a figure shows.
"""
from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from matplotlib.figure import Figure
from matplotlib.ticker import NullLocator

from rotor_twin.report.style import COLORS, axis_label, new_figure, note_axes, si_scale, styled

PEAK_GID = "peak-label"
_MAX_LINE_POINTS = 60_000  # beyond this a trace is drawn as its min/max envelope (2000 bins)


# --------------------------------------------------------------------------- inputs


@dataclass(frozen=True)
class Trace:
    """One time series to plot: channel name, SI unit, samples (same length as the time axis)."""

    name: str
    unit: str
    values: np.ndarray


@dataclass(frozen=True)
class FlagBand:
    """A time interval [t0, t1) during which a flag (a status at WARN or ERROR) was raised."""

    t0: float
    t1: float
    name: str
    level: str = "WARN"
    message: str = ""


@dataclass(frozen=True)
class Orbit:
    """The x-y orbit of one bearing/probe pair, with the keyphasor samples (once per rev)."""

    name: str
    unit: str
    x: np.ndarray
    y: np.ndarray
    key_x: np.ndarray = field(default_factory=lambda: np.empty(0))
    key_y: np.ndarray = field(default_factory=lambda: np.empty(0))
    x_name: str = "x"
    y_name: str = "y"


@dataclass(frozen=True)
class PeakAnnotation:
    """A spectral line and the text drawn at it (order and combination labels)."""

    frequency: float
    amplitude: float
    text: str


# --------------------------------------------------------------------------- helpers


def drawn_labels(fig: Figure) -> list[str]:
    """Texts of the peak annotations drawn in ``fig`` (all axes, drawing order)."""
    return [t.get_text() for ax in fig.axes for t in ax.texts if t.get_gid() == PEAK_GID]


def _envelope(t: np.ndarray, v: np.ndarray, bins: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Min/max of ``v`` in ``bins`` nearly equal bins covering every sample (NaN bins stay NaN)."""
    edges = np.linspace(0, v.size, bins + 1).astype(int)
    starts = np.unique(edges[:-1])
    lo = np.minimum.reduceat(v, starts)
    hi = np.maximum.reduceat(v, starts)
    tc = 0.5 * (t[starts] + t[np.r_[starts[1:] - 1, v.size - 1]])
    return tc, lo, hi


def _draw_bands(ax: Any, bands: Sequence[FlagBand], seen: set[str]) -> None:
    for b in bands:
        key = f"{b.name} ({b.level})"
        color = COLORS["error"] if b.level == "ERROR" else COLORS["warn"]
        ax.axvspan(b.t0, b.t1, color=color, alpha=0.18, lw=0,
                   label=f"flag: {key}" if key not in seen else None)
        seen.add(key)


# --------------------------------------------------------------------------- time traces


def time_traces(t: np.ndarray, panels: Mapping[str, Sequence[Trace]],
                bands: Sequence[FlagBand] = (), *, zoom: tuple[float, float] | None = None,
                title: str = "") -> Figure:
    """Stacked time traces, one panel per group (e.g. displacements, bearing forces).

    Each panel shares one unit (the first trace's; traces of another unit are skipped). Traces
    longer than 60 000 samples are drawn as a min/max envelope so that every oscillation peak
    stays visible. ``bands`` (flags raised by the diagnostics) are shaded over all panels:
    orange for WARN, red for ERROR. ``zoom`` = (t0, t1) adds a right-hand column with the same
    traces over that interval (e.g. the last few revolutions), where the waveform can be read.
    """
    t = np.asarray(t, dtype=float)
    with styled():
        n = max(1, len(panels))
        fig = new_figure(height=1.0 + 2.0 * n)
        cols = 2 if zoom is not None else 1
        grid = fig.subplots(n, cols, sharex="col", squeeze=False,
                            width_ratios=(2.2, 1.0) if cols == 2 else None)
        seen: set[str] = set()
        for row, (group, traces) in enumerate(panels.items()):
            ax = grid[row, 0]
            if not traces:
                note_axes(ax, f"{group}: no channels")
                continue
            unit = traces[0].unit
            same = [tr for tr in traces if tr.unit == unit]
            sc = si_scale(np.concatenate([np.asarray(tr.values, float) for tr in same]), unit)
            for tr in same:
                v = np.asarray(tr.values, dtype=float) * sc.factor
                if v.size > _MAX_LINE_POINTS:
                    tc, lo, hi = _envelope(t, v, 2000)
                    ax.fill_between(tc, lo, hi, alpha=0.5, lw=0, label=tr.name)
                else:
                    ax.plot(t, v, lw=0.5, alpha=0.75, label=tr.name)
            _draw_bands(ax, bands, seen)
            ax.set_ylabel(axis_label(group, sc.unit))
            ax.legend(loc="lower left", bbox_to_anchor=(0.0, 1.0), borderaxespad=0.2,
                      ncols=min(8, len(same) + len(seen)))
            if cols == 2:
                az = grid[row, 1]
                assert zoom is not None
                i0, i1 = np.searchsorted(t, zoom[0]), np.searchsorted(t, zoom[1], side="right")
                for tr in same:
                    az.plot(t[i0:i1], np.asarray(tr.values, float)[i0:i1] * sc.factor,
                            label=tr.name)
                _draw_bands(az, bands, set(seen))
                az.set_xlim(zoom)
                az.sharey(ax)
        grid[-1, 0].set_xlabel(axis_label("time t", "s"))
        if cols == 2:
            grid[0, 1].set_title("zoom: end of the record", fontsize=9)
            grid[-1, 1].set_xlabel(axis_label("time t", "s"))
        if title:
            fig.suptitle(title)
    return fig


# --------------------------------------------------------------------------- orbits


def orbit_figure(orbits: Sequence[Orbit], *, title: str = "") -> Figure:
    """The x-y orbit of each bearing (equal axes) with its keyphasor dots.

    The keyphasor dot is the probe position at each once-per-revolution event: a steady 1X
    orbit shows one dot, a 1/2X whirl two, a quasi-periodic motion a closed curve of dots.
    """
    with styled():
        n = max(1, len(orbits))
        fig = new_figure(width=min(12.0, 1.0 + 3.6 * n) if n > 1 else 5.0, height=4.2)
        axes = fig.subplots(1, n, squeeze=False)[0]
        for ax, o in zip(axes, orbits):
            sc = si_scale(np.concatenate([o.x, o.y]), o.unit)
            ax.plot(np.asarray(o.x) * sc.factor, np.asarray(o.y) * sc.factor, lw=0.5,
                    alpha=0.7, color=COLORS["forward"], label="orbit")
            if len(o.key_x):
                ax.plot(np.asarray(o.key_x) * sc.factor, np.asarray(o.key_y) * sc.factor, "o",
                        ms=2.5, color=COLORS["keyphasor"], label=f"keyphasor ({len(o.key_x)})")
            ax.set_aspect("equal", adjustable="box")
            ax.set_xlabel(axis_label(o.x_name, sc.unit))
            ax.set_ylabel(axis_label(o.y_name, sc.unit))
            ax.set_title(f"{o.name}: {len(o.key_x)} keyphasor dots" if len(o.key_x)
                         else f"{o.name} (no keyphasor)", fontsize=9)
        if title:
            fig.suptitle(title)
    return fig


# --------------------------------------------------------------------------- spectra


def _annotate(ax: Any, peaks: Sequence[PeakAnnotation], factor: float, x0: float, x1: float,
              rows: int = 4) -> None:
    """Peak labels in rows above the data, each joined to its peak by a thin leader line.

    Strongest lines are placed first, in the lowest row where the text does not overlap a
    label already placed (widths estimated from the character count); the y range is raised
    so the highest peak sits below the label rows (log axis).
    """
    if not peaks:
        return
    lo, hi = ax.get_ylim()
    if lo > 0 and hi > 0:
        span = np.log10(hi / lo)
        ax.set_ylim(lo, lo * 10 ** (span / 0.62))
        # ticks only where the data are (the label rows above carry no scale)
        decades = 10.0 ** np.arange(np.ceil(np.log10(lo)), np.floor(np.log10(hi)) + 1)
        step = max(1, int(np.ceil(decades.size / 6)))
        ax.set_yticks(decades[::step])
        ax.yaxis.set_minor_locator(NullLocator())
    fig = ax.figure
    width_pt = max(1.0, 0.8 * fig.get_figwidth() * 72.0)
    occupied: list[list[tuple[float, float]]] = [[] for _ in range(rows)]
    order = sorted(range(len(peaks)), key=lambda i: -peaks[i].amplitude)
    for i in order:
        p = peaks[i]
        xf = (p.frequency - x0) / (x1 - x0) if x1 > x0 else 0.5
        if not 0.0 <= xf <= 1.0:
            continue
        half = 0.5 * (len(p.text) * 0.62 * 7.5 + 8.0) / width_pt
        iv = (xf - half, xf + half)

        def overlap(r: int, iv: tuple[float, float] = iv) -> float:
            return sum(max(0.0, min(iv[1], b) - max(iv[0], a)) for a, b in occupied[r])

        row = next((r for r in range(rows) if overlap(r) == 0.0), None)
        if row is None:
            row = min(range(rows), key=overlap)
        occupied[row].append(iv)
        a = p.amplitude * factor
        ax.plot([p.frequency], [a], "v", ms=4, color=COLORS["peak"])
        ax.annotate(p.text, xy=(p.frequency, a), xytext=(p.frequency, 0.68 + 0.075 * row),
                    textcoords=("data", "axes fraction"), ha="center", va="bottom",
                    fontsize=7.5, gid=PEAK_GID, color="#222222",
                    arrowprops=dict(arrowstyle="-", color="#aaaaaa", lw=0.5, shrinkA=1,
                                    shrinkB=3))


def spectrum_figure(frequencies: np.ndarray, amplitudes: np.ndarray,
                    peaks: Sequence[PeakAnnotation], *, channel: str, unit: str,
                    full_frequencies: np.ndarray | None = None,
                    full_amplitudes: np.ndarray | None = None,
                    full_peaks: Sequence[PeakAnnotation] = (), full_note: str = "",
                    fmax: float | None = None, subtitle: str = "") -> Figure:
    """Amplitude spectrum (top) and full spectrum (bottom), peaks labelled.

    The amplitude spectrum is one-sided (amplitude = peak value of a sine, log scale); the
    full spectrum is the two-sided spectrum of ``x + i y``: positive frequencies are forward
    whirl, negative backward whirl, the height is the whirl radius. Pass ``full_note``
    instead of full-spectrum data to explain why it is missing.
    """
    f = np.asarray(frequencies, dtype=float)
    a = np.asarray(amplitudes, dtype=float)
    has_full = full_frequencies is not None and full_amplitudes is not None
    with styled():
        fig = new_figure(height=6.4 if (has_full or full_note) else 3.6)
        axes = fig.subplots(2 if (has_full or full_note) else 1, 1, squeeze=False)[:, 0]
        sc = si_scale(a, unit)
        ax = axes[0]
        pos = a > 0
        ax.semilogy(f[pos], a[pos] * sc.factor, color=COLORS["forward"], lw=0.7)
        top = fmax if fmax is not None else float(f[-1])
        ax.set_xlim(0.0, top)
        _annotate(ax, peaks, sc.factor, 0.0, top)
        ax.set_xlabel(axis_label("frequency f", "Hz"))
        ax.set_ylabel(axis_label(f"amplitude of {channel}", sc.unit))
        ax.set_title("amplitude spectrum" + (f" — {subtitle}" if subtitle else ""))
        if has_full:
            ff = np.asarray(full_frequencies, dtype=float)
            fa = np.asarray(full_amplitudes, dtype=float)
            ax2 = axes[1]
            sf = si_scale(fa, unit)
            fwd = (ff > 0) & (fa > 0)
            bwd = (ff < 0) & (fa > 0)
            ax2.semilogy(ff[fwd], fa[fwd] * sf.factor, color=COLORS["forward"], lw=0.7,
                         label="forward whirl (f > 0)")
            ax2.semilogy(ff[bwd], fa[bwd] * sf.factor, color=COLORS["backward"], lw=0.7,
                         label="backward whirl (f < 0)")
            ax2.set_xlim(-top, top)
            _annotate(ax2, full_peaks, sf.factor, -top, top)
            ax2.axvline(0.0, color="#888888", lw=0.6)
            ax2.set_xlabel(axis_label("frequency f", "Hz"))
            ax2.set_ylabel(axis_label("whirl radius", sf.unit))
            ax2.set_title("full spectrum (orbit x + i y)")
            ax2.legend(loc="upper left")
        elif full_note:
            note_axes(axes[1], full_note)
    return fig


# --------------------------------------------------------------------------- waterfall


def waterfall_figure(times: np.ndarray, speeds_hz: np.ndarray, frequencies: np.ndarray,
                     amplitudes: np.ndarray, *, channel: str, unit: str,
                     orders: Sequence[float] = (0.5, 1.0, 2.0, 3.0),
                     natural_frequencies: Mapping[str, float] | None = None,
                     fmax: float | None = None, dynamic_range_db: float = 60.0) -> Figure:
    """Waterfall of a run-up/coast-down as a Campbell-style map: frequency against shaft speed.

    Colour is the slice amplitude in dB re the largest one (``dynamic_range_db`` shown).
    Order lines f = k × speed (k in ``orders``) are drawn in white and labelled (1X, 2X ...);
    the natural frequencies, if given, are vertical dashed lines: where an order line crosses
    one, a resonance is passed. Without speeds (NaN) the vertical axis is time.
    """
    sp = np.asarray(speeds_hz, dtype=float)
    amp = np.asarray(amplitudes, dtype=float)
    f = np.asarray(frequencies, dtype=float)
    use_speed = bool(np.all(np.isfinite(sp))) and sp.size > 1
    yv = sp if use_speed else np.asarray(times, dtype=float)
    order = np.argsort(yv, kind="stable")
    yv, amp = yv[order], amp[order]
    ref = float(np.max(amp)) if amp.size and np.max(amp) > 0 else 1.0
    db = 20.0 * np.log10(np.maximum(amp, ref * 10 ** (-dynamic_range_db / 20.0)) / ref)
    with styled():
        fig = new_figure(height=5.2)
        ax = fig.subplots()
        top = fmax if fmax is not None else float(f[-1])
        keep = f <= top * 1.02
        mesh = ax.pcolormesh(f[keep], yv, db[:, keep], shading="nearest", cmap="magma",
                             vmin=-dynamic_range_db, vmax=0.0, rasterized=True)
        rs = si_scale(ref, unit)
        fig.colorbar(mesh, ax=ax,
                     label=f"amplitude of {channel} [dB re {ref * rs.factor:.3g} {rs.unit}]")
        if use_speed:
            for k in orders:
                ax.plot(k * yv, yv, color=COLORS["order_line"], lw=0.9, ls=(0, (4, 3)), alpha=0.9)
                xk = min(k * yv[-1], top * 0.98)
                ax.annotate(_order_text(k), (xk, min(yv[-1], xk / k)), xytext=(0, 3),
                            textcoords="offset points", color="black", fontsize=8, ha="center",
                            va="bottom", annotation_clip=False)
            ax.set_ylabel(axis_label("shaft speed", "Hz"))
            # np.multiply / np.divide: the stubs type the conversions on ArrayLike
            sec = ax.secondary_yaxis("right", functions=(lambda x: np.multiply(x, 60.0),
                                                         lambda x: np.divide(x, 60.0)))
            sec.set_ylabel(axis_label("shaft speed", "rev/min"))
        else:
            ax.set_ylabel(axis_label("time t", "s"))
        for name, fn in (natural_frequencies or {}).items():
            if 0 < fn <= top:
                ax.axvline(fn, color="#00e5ff", lw=0.8, ls="--")
                ax.annotate(name, (fn, yv[0]), xytext=(2, 2), textcoords="offset points",
                            color="#00e5ff", fontsize=7, rotation=90, va="bottom")
        ax.set_xlim(0.0, top)
        ax.set_xlabel(axis_label("frequency f", "Hz"))
        ax.set_title(f"waterfall of {channel} with order lines" + (
            "" if use_speed else " (no shaft speed: against time)"))
        ax.grid(False)
    return fig


def _order_text(k: float) -> str:
    if abs(k - round(k)) < 1e-9:
        return f"{int(round(k))}X"
    if abs(2 * k - round(2 * k)) < 1e-9:
        return f"{int(round(2 * k))}/2X"
    return f"{k:g}X"


# --------------------------------------------------------------------------- Poincaré


def poincare_figure(points: np.ndarray, times: np.ndarray, *, names: tuple[str, str],
                    unit: str, verdict: str, detail: str = "") -> Figure:
    """Stroboscopic Poincaré section (first two coordinates), coloured by time, with the verdict.

    One point per revolution at a fixed keyphasor phase: period-n motion gives n points,
    quasi-periodic motion a closed curve, chaos a scattered (often folded) set; a drift of
    colour along the set shows a transient.
    """
    P = np.asarray(points, dtype=float)
    with styled():
        fig = new_figure(width=7.0, height=5.6)
        ax = fig.subplots()
        sc = si_scale(P[:, :2], unit)
        s = ax.scatter(P[:, 0] * sc.factor, P[:, 1] * sc.factor, c=np.asarray(times, float),
                       s=14 if P.shape[0] < 500 else (6 if P.shape[0] < 2000 else 3),
                       cmap="viridis", lw=0)
        ax.margins(0.1)
        fig.colorbar(s, ax=ax, label=axis_label("time t", "s"))
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel(axis_label(names[0], sc.unit))
        ax.set_ylabel(axis_label(names[1], sc.unit))
        ax.set_title(f"Poincaré section: {verdict}")
        if detail:
            ax.text(0.01, 0.01, detail, transform=ax.transAxes, fontsize=7.5, va="bottom",
                    color="#444444")
    return fig


# --------------------------------------------------------------------------- λ and regime


REGIME_ORDER = ("insufficient_data", "transient", "undetermined", "periodic", "quasi_periodic",
                "chaotic")


def regime_timeline(times: np.ndarray, lam: np.ndarray, lam_unc: np.ndarray,
                    regime_times: np.ndarray, regimes: Sequence[str],
                    confidence: np.ndarray | None = None, *,
                    lam_model: np.ndarray | None = None, bands: Sequence[FlagBand] = (),
                    lam_unit: str = "1/s", t_span: tuple[float, float] | None = None) -> Figure:
    """Largest Lyapunov exponent (with its 1σ) and the regime verdict over time.

    ``lam`` may hold NaN where no estimate was made. Regimes are drawn as categories
    (period-n labels are grouped under their period); the marker size follows ``confidence``.
    """
    t = np.asarray(times, dtype=float)
    lam = np.asarray(lam, dtype=float)
    unc = np.asarray(lam_unc, dtype=float)
    with styled():
        fig = new_figure(height=5.0)
        ax1, ax2 = fig.subplots(2, 1, sharex=True, height_ratios=(3, 2))
        ok = np.isfinite(lam)
        if ok.any():
            ax1.errorbar(t[ok], lam[ok], yerr=np.where(np.isfinite(unc[ok]), unc[ok], 0.0),
                         fmt="o-", ms=3.5, lw=0.8, capsize=2, label="λ_max from the signal")
        if lam_model is not None and np.isfinite(np.asarray(lam_model, float)).any():
            lm = np.asarray(lam_model, dtype=float)
            ax1.plot(t, lm, "s--", ms=3.5, lw=0.8, label="λ_max of the model (Benettin)")
        if not ok.any() and (lam_model is None
                             or not np.isfinite(np.asarray(lam_model, float)).any()):
            ax1.text(0.5, 0.5, "no Lyapunov estimate in the diagnostics", ha="center",
                     va="center", transform=ax1.transAxes, color="#555555")
        ax1.axhline(0.0, color="#888888", lw=0.7)
        seen: set[str] = set()
        _draw_bands(ax1, bands, seen)
        ax1.set_ylabel(axis_label("largest Lyapunov exponent λ_max", lam_unit))
        ax1.legend(loc="upper right")
        labels = [str(r) for r in regimes]
        cats = _regime_categories(labels)
        y = [cats.index(_regime_group(r)) for r in labels]
        conf = np.ones(len(labels)) if confidence is None else np.nan_to_num(
            np.asarray(confidence, dtype=float), nan=0.3)
        rt = np.asarray(regime_times, dtype=float)
        if len(labels):
            ax2.step(rt, y, where="post", color="#999999", lw=0.7)
            ax2.scatter(rt, y, s=10 + 40 * conf, c=[_regime_color(r) for r in labels], zorder=3)
            for ti, yi, lab, prev in zip(rt, y, labels, [None, *labels[:-1]]):
                if lab != prev:
                    ax2.annotate(lab, (ti, yi), xytext=(3, 4), textcoords="offset points",
                                 fontsize=7.5)
        else:
            ax2.text(0.5, 0.5, "no regime verdict in the diagnostics", ha="center", va="center",
                     transform=ax2.transAxes, color="#555555")
        ax2.set_yticks(range(len(cats)), cats)
        ax2.set_ylim(-0.6, len(cats) - 0.4)
        ax2.set_ylabel("regime")
        ax2.set_xlabel(axis_label("time t", "s"))
        if t_span is not None and t_span[1] > t_span[0]:
            ax2.set_xlim(t_span)
    return fig


def _regime_group(label: str) -> str:
    return "periodic" if label.startswith("period-") else label


def _regime_categories(labels: Sequence[str]) -> list[str]:
    present = {_regime_group(r) for r in labels}
    cats = [c for c in REGIME_ORDER
            if c in present or c in ("periodic", "quasi_periodic", "chaotic")]
    cats += sorted(present - set(cats))
    return cats


def _regime_color(label: str) -> str:
    g = _regime_group(label)
    return {"periodic": "#2ca02c", "quasi_periodic": "#1f77b4", "chaotic": "#d62728",
            "transient": "#ff7f0e"}.get(g, "#7f7f7f")


# --------------------------------------------------------------------------- montage


def montage(images: Sequence[np.ndarray], titles: Sequence[str] = (), *, columns: int = 2,
            width: float = 16.0, title: str = "") -> Figure:
    """Several rendered figures (RGB(A) arrays from ``matplotlib.image.imread``) on one page."""
    n = len(images)
    rows = max(1, -(-n // columns))
    heights = []
    for r in range(rows):
        row = images[r * columns:(r + 1) * columns]
        heights.append(max(im.shape[0] / im.shape[1] for im in row) if row else 0.5)
    with styled():
        fig = new_figure(width=width, height=width / columns * sum(heights) + (0.5 if title else 0))
        axes = fig.subplots(rows, columns, squeeze=False, height_ratios=heights)
        for k, ax in enumerate(axes.ravel()):
            ax.set_axis_off()
            if k < n:
                ax.imshow(images[k], interpolation="antialiased")
                if k < len(titles) and titles[k]:
                    ax.set_title(titles[k])
        if title:
            fig.suptitle(title, fontsize=12)
    return fig


__all__ = ["FlagBand", "Orbit", "PEAK_GID", "PeakAnnotation", "Trace", "drawn_labels",
           "montage", "orbit_figure", "poincare_figure", "regime_timeline", "spectrum_figure",
           "time_traces", "waterfall_figure"]

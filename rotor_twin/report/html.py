"""The report of a recorded run: figures from a bag, written as PNG files and one HTML page.

``write_report(bag, out_dir)`` reads the bag (:func:`rotor_twin.report.data.load_bag`), runs
(or takes) :func:`rotor_twin.offline.analyze_bag` — the very diagnostics pipeline of the live
node — and draws:

1. time traces of the displacements and bearing forces, with the raised flags shaded;
2. the orbit of each bearing with its keyphasor dots;
3. the amplitude and full spectra of the analysed channels over the last diagnostics window,
   peaks labelled with their shaft order (1X, 1/2X, 0.53X) and, when the scenario has two or
   more base frequencies, their combination (2 f_LP − f_HP);
4. during a run-up/coast-down (speed spread > ``ramp_threshold``), the waterfall with order lines;
5. the stroboscopic Poincaré section (keyphasor phase), coloured by time, with its verdict;
6. the largest Lyapunov exponent and the regime over time, from the diagnostics updates.

A panel that cannot be drawn (no keyphasor, no forces, constant speed for the waterfall) is
replaced by one sentence saying why; :attr:`ReportResult.missing` lists them. The page is
self-contained (PNG as base64 data URIs); the PNG files are written beside it. The panels
are made by :func:`rotor_twin.report.panels.build_figures`; this module writes them.
"""
from __future__ import annotations

import base64
import datetime as _dt
import html as _html
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from rotor_twin import __version__
from rotor_twin.offline import analyze_bag
from rotor_twin.report import figures as F
from rotor_twin.report.data import BagData, load_bag
from rotor_twin.report.panels import Panels, PeakLabel, build_figures
from rotor_twin.report.style import png_bytes
from rotor_twin_msgs_py.diagnostics import LEVEL_NAMES

#: file names of the figures, in page order
FIGURES = {
    "traces": "01_traces.png",
    "orbits": "02_orbits.png",
    "spectrum": "03_spectrum.png",
    "waterfall": "04_waterfall.png",
    "poincare": "05_poincare.png",
    "regime": "06_lyapunov_regime.png",
}
TITLES = {
    "traces": "Time traces and flags",
    "orbits": "Orbits with keyphasor dots",
    "spectrum": "Amplitude and full spectrum",
    "waterfall": "Waterfall (run-up / coast-down)",
    "poincare": "Poincaré section",
    "regime": "Largest Lyapunov exponent and regime over time",
}


@dataclass
class ReportResult:
    """What ``write_report`` wrote and drew (for the CLI, tests and notebooks)."""

    out_dir: Path
    html: Path
    figures: dict[str, Path]
    missing: dict[str, str]
    peak_labels: list[PeakLabel]
    full_peak_labels: list[PeakLabel]
    drawn_labels: dict[str, list[str]]
    spectrum_channel: str | None
    spectrum_window: tuple[float, float] | None
    spectrum_resolution: float | None
    shaft_hz: float | None
    bases_hz: dict[str, float]
    section_kind: str | None
    section_mode: str | None
    ramp: bool
    notes: list[str]
    header: dict[str, Any]
    analysis: Any = field(repr=False, default=None)


# --------------------------------------------------------------------------- HTML


def _header(data: BagData, analysis: Any) -> dict[str, Any]:
    info = data.scenario or {}
    return {
        "scenario": info.get("scenario", "(no scenario message in the bag)"),
        "description": info.get("description", ""),
        "model": info.get("model", ""),
        "paper": info.get("paper", ""),
        "source": info.get("source", ""),
        "recorded_with": info.get("software", ""),
        "report_software": f"rotor-twin {__version__}",
        "bag": data.path,
        "read": data.read_summary,
        "sample_rate_hz": data.fs,
        "speed_profile": info.get("speed_profile", {}),
        "params": info.get("params", {}),
        "base_frequencies_hz": info.get("base_frequencies_hz", {}),
        "natural_frequencies_hz": info.get("natural_frequencies_hz", {}),
        "analysed_channels": list(data.plan.analysed),
        "updates": len(analysis.updates) if analysis is not None else 0,
        "generated_utc": _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%d %H:%M:%S"),
    }


_CSS = """
body{font-family:system-ui,-apple-system,Segoe UI,Helvetica,Arial,sans-serif;margin:1.5em auto;
max-width:1040px;color:#222;line-height:1.35}
h1{font-size:1.5em;margin-bottom:.2em}
h2{font-size:1.15em;margin-top:1.6em;border-bottom:1px solid #ddd}
table{border-collapse:collapse;font-size:.85em;margin:.4em 0}
td,th{padding:.15em .6em;border-bottom:1px solid #eee;text-align:left;vertical-align:top}
img{max-width:100%;height:auto;display:block}
.caption{font-size:.85em;color:#555;margin:.2em 0 .8em}
.missing{background:#fff7e6;border-left:4px solid #ff9f1c;padding:.5em .8em;font-size:.9em}
.warn{color:#b36b00;font-weight:600}.error{color:#c00;font-weight:600}
.params{columns:3;font-size:.8em}.small{font-size:.8em;color:#666}
"""


def _kv_table(rows: list[tuple[str, Any]]) -> str:
    cells = "".join(f"<tr><th>{_html.escape(str(k))}</th><td>{_html.escape(_fmt(v))}</td></tr>"
                    for k, v in rows)
    return f"<table>{cells}</table>"


def _fmt(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.6g}"
    if isinstance(v, dict):
        return ", ".join(f"{k}={_fmt(x)}" for k, x in v.items() if x is not None)
    if isinstance(v, (list, tuple)):
        return ", ".join(_fmt(x) for x in v)
    return str(v)


def _page(header: dict[str, Any], b: Panels, pngs: dict[str, bytes], data: BagData,
          analysis: Any, notes: list[str]) -> str:
    h = header
    e = _html.escape
    out = ["<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>",
           f"<title>rotor-twin report — {e(str(h['scenario']))}</title>"
           f"<style>{_CSS}</style></head><body>",
           f"<h1>rotor-twin report: {e(str(h['scenario']))}</h1>"]
    if h["description"]:
        out.append(f"<p>{e(str(h['description']))}</p>")
    out.append(_kv_table([("model", h["model"]), ("paper", h["paper"]),
                          ("scenario file", h["source"]), ("recorded with", h["recorded_with"]),
                          ("report made with", h["report_software"]), ("bag", h["bag"]),
                          ("read", h["read"]), ("sample rate [Hz]", h["sample_rate_hz"]),
                          ("speed profile", h["speed_profile"]),
                          ("base frequencies [Hz]", h["base_frequencies_hz"]),
                          ("natural frequencies [Hz]", h["natural_frequencies_hz"]),
                          ("analysed channels", h["analysed_channels"]),
                          ("diagnostics updates", h["updates"]),
                          ("generated (UTC)", h["generated_utc"])]))
    if h["params"]:
        items = "".join(f"<div>{e(str(k))} = {e(_fmt(v))}</div>" for k, v in h["params"].items())
        out.append(f"<details><summary>model parameters ({len(h['params'])})</summary>"
                   f"<div class='params'>{items}</div></details>")
    for n in notes:
        out.append(f"<p class='missing'>{e(n)}</p>")
    # status summary
    if analysis is not None and analysis.updates:
        last = analysis.updates[-1]
        rows = "".join(
            f"<tr><td>{e(s.name)}</td><td class='{LEVEL_NAMES.get(s.level, '').lower()}'>"
            f"{e(LEVEL_NAMES.get(s.level, str(s.level)))}</td><td>{e(s.message)}</td></tr>"
            for s in last.statuses)
        out.append(f"<h2>Diagnostics at t = {last.t:.4g} s (last update)</h2><table>"
                   f"<tr><th>analysis</th><th>level</th><th>message</th></tr>{rows}</table>")
        tr = analysis.transitions()
        if tr:
            trs = "".join(f"<tr><td>{x['t']:.4g}</td><td>{e(x['flag'])}</td>"
                          f"<td>{e(x['event'])}</td></tr>" for x in tr)
            out.append(f"<p class='small'>flag transitions</p><table><tr><th>t [s]</th>"
                       f"<th>flag</th><th>event</th></tr>{trs}</table>")
        else:
            out.append("<p class='small'>no flag was raised during the run</p>")
    for key, title in TITLES.items():
        out.append(f"<h2>{e(title)}</h2>")
        if key in pngs:
            uri = base64.b64encode(pngs[key]).decode("ascii")
            out.append(f"<img alt='{e(title)}' src='data:image/png;base64,{uri}'>")
            if b.captions.get(key):
                out.append(f"<p class='caption'>{e(b.captions[key])}</p>")
        else:
            reason = b.missing.get(key, "not drawn")
            out.append(f"<p class='missing'>{e(reason)}</p>")
        if key == "spectrum" and b.peak_labels:
            rows = "".join(f"<tr><td>{p.frequency:.5g}</td><td>{p.amplitude:.4g}</td>"
                           f"<td>{e(p.order or '')}</td><td>{e(p.combination or '')}</td>"
                           f"<td>{e(p.kind or '')}</td></tr>" for p in b.peak_labels)
            out.append("<table><tr><th>f [Hz]</th><th>amplitude [SI]</th><th>order</th>"
                       f"<th>combination</th><th>kind</th></tr>{rows}</table>")
    out.append("</body></html>")
    return "\n".join(out)


def write_report(bag: str | Path, out_dir: str | Path, analysis: Any = None, *,
                 window: float | None = None, max_samples: int = 1_000_000,
                 ramp_threshold: float = 0.03, dpi: float = 100.0) -> ReportResult:
    """Read ``bag``, analyse it (unless ``analysis`` is given), write the PNGs and ``report.html``.

    ``analysis``: an :class:`rotor_twin.offline.AnalyzeResult` of this bag (None: run
    :func:`rotor_twin.offline.analyze_bag`). ``window``: seconds at the end of the record for
    the orbits and spectra (default: the scenario's diagnostics window, as the live monitor).
    ``max_samples``: newest rows kept (memory bound). ``ramp_threshold``: relative speed
    spread above which the run is a run-up/coast-down and the waterfall is drawn.
    """
    if window is not None and not window > 0:
        raise ValueError(f"window: must be > 0 s (got {window!r})")
    data = load_bag(bag, max_samples=max_samples,
                    analysed=list(analysis.channels) if analysis is not None else None)
    if analysis is None:
        analysis = analyze_bag(bag)
    b = build_figures(data, analysis, window=window, ramp_threshold=ramp_threshold)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    pngs: dict[str, bytes] = {}
    paths: dict[str, Path] = {}
    drawn: dict[str, list[str]] = {}
    for key, fig in b.figures.items():
        drawn[key] = F.drawn_labels(fig)
        pngs[key] = png_bytes(fig, dpi=dpi)
        p = out / FIGURES[key]
        p.write_bytes(pngs[key])
        paths[key] = p
    header = _header(data, analysis)
    notes = list(data.notes)
    if not data.complete:
        notes.insert(0, f"the bag is incomplete: {data.read_summary}")
    page = out / "report.html"
    page.write_text(_page(header, b, pngs, data, analysis, notes), encoding="utf-8")
    return ReportResult(out_dir=out, html=page, figures=paths, missing=dict(b.missing),
                        peak_labels=b.peak_labels, full_peak_labels=b.full_peak_labels,
                        drawn_labels=drawn, spectrum_channel=b.spectrum_channel,
                        spectrum_window=b.spectrum_window, spectrum_resolution=b.resolution,
                        shaft_hz=b.shaft_hz, bases_hz=b.bases, section_kind=b.section_kind,
                        section_mode=b.section_mode, ramp=b.ramp, notes=notes, header=header,
                        analysis=analysis)


__all__ = ["FIGURES", "TITLES", "ReportResult", "write_report"]

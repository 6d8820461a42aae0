"""The report's panels: figures and their captions from a bag and its diagnostics updates.

:func:`build_figures` draws each panel of the report (no file is written; the HTML page is
:mod:`rotor_twin.report.html`'s). It has no analysis of its own: the shaft speed, the base
frequencies, the keyphasor times and the order and combination labels are those of
:mod:`rotor_twin.analysis` (the functions the diagnostics pipeline calls), the section mode
and the small-torus check those of :mod:`rotor_twin.pipeline`, and λ and the regime are read
from the diagnostics updates. Here the data of the bag are chosen and handed to them, and
their results laid out as :mod:`rotor_twin.report.figures` draws them.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from rotor_twin import analysis as A
from rotor_twin.pipeline import FLAG_NAMES, forced_at, settle_interpolation_torus
from rotor_twin.report import figures as F
from rotor_twin.report.data import BagData
from rotor_twin_msgs_py.diagnostics import ERROR, LEVEL_NAMES, WARN

__all__ = ["MAX_SECTION_POINTS", "Panels", "PeakLabel", "build_figures", "flag_bands",
           "keyphasor_times", "label_peaks", "pretty_combination"]

#: newest section points drawn and classified
MAX_SECTION_POINTS = 5000


@dataclass(frozen=True)
class PeakLabel:
    """A labelled spectral line: the analysis labels and the text drawn at the peak."""

    frequency: float
    amplitude: float
    order: str | None
    """Order label of :func:`rotor_twin.analysis.label_orders` ("1X", "1/2X", "0.53X")."""
    combination: str | None
    """Label of :func:`rotor_twin.analysis.label_combinations` ("2*f_LP-f_HP"), if any."""
    kind: str | None
    """Combination kind ("harmonic", "combination", "ambiguous", "unexplained") or None."""
    text: str
    """What the figure shows at the peak."""



# --------------------------------------------------------------------------- labels and series


def pretty_combination(label: str) -> str:
    """``"2*f_LP-f_HP"`` -> ``"2f_LP − f_HP"`` (the analysis label, typeset)."""
    out = label.replace("*", "")
    parts = out.split(" | ")
    return " | ".join(p.replace("+", " + ").replace("-", " − ").strip() for p in parts)


def _shaft_speed(data: BagData, sl: slice) -> A.ShaftSpeed | None:
    """The keyphasor shaft's speed over ``sl`` by the diagnostics' estimator (angle channel,
    else keyphasor pulses, else speed channel: :func:`rotor_twin.analysis.estimate_shaft_speed`)."""
    sh = data.plan.shaft
    return A.estimate_shaft_speed(
        data.t[sl], angle=data.column(sh.angle)[sl] if sh is not None and sh.angle else None,
        pulses=data.pulses(sh.name if sh else None),
        speed=data.column(sh.speed)[sl] if sh is not None and sh.speed else None)


def keyphasor_times(data: BagData, sl: slice) -> tuple[np.ndarray, str]:
    """Once-per-revolution times in ``sl``: the keyphasor topic, else angle crossings of 2πk."""
    t = data.t[sl]
    sh = data.plan.shaft
    p = data.pulses(sh.name if sh else None)
    if p.size:
        return p[(p >= t[0]) & (p <= t[-1])], "keyphasor topic"
    if sh is not None and sh.angle:
        th = data.column(sh.angle)[sl]
        if th.size >= 2 and np.isfinite(th).all():
            return A.revolution_times(t, th), f"{sh.angle} crossing 2πk"
    return np.empty(0), ""


def _angle(data: BagData, sl: slice) -> tuple[np.ndarray | None, str]:
    """An unwrapped shaft angle over ``sl``: the angle channel, else built from the pulses."""
    sh = data.plan.shaft
    if sh is not None and sh.angle:
        return data.column(sh.angle)[sl], f"keyphasor angle {sh.angle}"
    ang = A.angle_from_pulses(data.t[sl], data.pulses(sh.name if sh else None))
    if ang is not None:
        return ang, "keyphasor pulses (angle interpolated between them)"
    return None, ""


def label_peaks(peaks: A.SpectralPeaks, shaft: A.ShaftSpeed | None, shaft_name: str,
                bases: dict[str, float], *, combinations: bool = True) -> list[PeakLabel]:
    """Order (and combination) labels of each line, and the text a figure draws at it."""
    orders: dict[float, str] = {}
    if shaft is not None and peaks.peaks:
        ol = A.label_orders(peaks, {shaft_name: shaft})
        orders = {e.frequency: e.label for e in ol.by_shaft(shaft_name)}
    combos: dict[float, A.CombinationLabel] = {}
    if combinations and len(bases) >= 2 and peaks.peaks:
        cl = A.label_combinations(peaks, bases)  # the pipeline's call: same labels as live
        combos = {c.frequency: c for c in cl.labels}
    first_base = f"f_{shaft_name}" if f"f_{shaft_name}" in bases else next(iter(bases), None)
    out = []
    for p in peaks.peaks:
        order = orders.get(p.frequency)
        c = combos.get(p.frequency)
        parts = [order] if order else []
        if c is not None and c.label and c.kind != "unexplained":
            redundant = (order is not None and c.coefficients is not None and first_base is not None
                         and all(v == 0 for k, v in zip(bases, c.coefficients) if k != first_base))
            if not redundant:  # ambiguous: the figure says so, the page's table lists them
                parts.append("(ambiguous)" if c.kind == "ambiguous"
                             else pretty_combination(c.label))
        if not parts:
            parts.append(f"{p.frequency:.4g} Hz")
        out.append(PeakLabel(frequency=p.frequency, amplitude=p.amplitude, order=order,
                             combination=c.label if c is not None else None,
                             kind=c.kind if c is not None else None, text="  ".join(parts)))
    return out


def flag_bands(updates: list[Any], end: float | None = None) -> list[F.FlagBand]:
    """Shaded intervals of the raised flags: each update's ``flags`` and its WARN/ERROR statuses.

    A WARN status is the flag of its analysis (``regime`` -> ``chaos``, named as the pipeline
    names it); an ERROR status (the analysis failed) is shaded red under its analysis name.

    An update at t holds until the next update (or ``end``); consecutive updates with the same
    flag at the same level merge into one band.
    """
    times = [float(u.t) for u in updates]
    if not times:
        return []
    step = float(np.median(np.diff(times))) if len(times) > 1 else 1.0
    open_: dict[tuple[str, str], tuple[float, str]] = {}
    bands: list[F.FlagBand] = []
    for i, u in enumerate(updates):
        t1 = times[i + 1] if i + 1 < len(times) else (end if end is not None and end > times[i]
                                                        else times[i] + step)
        active: dict[str, tuple[str, str]] = {}
        for s in u.statuses:  # a WARN status raises the pipeline's flag of that analysis
            if s.level == WARN:
                active[FLAG_NAMES.get(s.name, s.name)] = ("WARN", s.message)
            elif s.level == ERROR:  # an analysis that failed
                active[s.name] = (LEVEL_NAMES[ERROR], s.message)
        for f in u.flags:
            active.setdefault(f, ("WARN", ""))
        now = {(n, lv) for n, (lv, _) in active.items()}
        for key in list(open_):
            if key not in now:
                t0, msg = open_.pop(key)
                bands.append(F.FlagBand(t0, times[i], key[0], key[1], msg))
        for n, (lv, msg) in active.items():
            open_.setdefault((n, lv), (times[i], msg))
        if i + 1 == len(times):
            for key, (t0, msg) in open_.items():
                bands.append(F.FlagBand(t0, t1, key[0], key[1], msg))
    return sorted(bands, key=lambda b: (b.t0, b.name))


def _status_series(updates: list[Any]) -> dict[str, Any]:
    """λ and regime over time from the updates (missing values are NaN / skipped)."""
    t, lam, unc, lam_m = [], [], [], []
    rt, reg, conf = [], [], []

    def num(v: Any) -> float:
        return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else math.nan

    for u in updates:
        by = {s.name: s for s in u.statuses}
        ly = by.get("lyapunov")
        if ly is not None and ly.values:
            t.append(float(u.t))
            lam.append(num(ly.values.get("lambda_max")))
            unc.append(num(ly.values.get("uncertainty")))
            lam_m.append(num(ly.values.get("lambda_max_model")))
        rg = by.get("regime")
        if rg is not None and isinstance(rg.values.get("label"), str):
            rt.append(float(u.t))
            reg.append(rg.values["label"])
            conf.append(num(rg.values.get("confidence")))
    return {"t": np.array(t), "lam": np.array(lam), "unc": np.array(unc),
            "lam_model": np.array(lam_m), "rt": np.array(rt), "regimes": reg,
            "confidence": np.array(conf)}


# --------------------------------------------------------------------------- the report


@dataclass
class Panels:
    """The report's figures (not yet drawn to PNG), their captions and what they labelled."""

    figures: dict[str, Any] = field(default_factory=dict)
    missing: dict[str, str] = field(default_factory=dict)
    captions: dict[str, str] = field(default_factory=dict)
    peak_labels: list[PeakLabel] = field(default_factory=list)
    full_peak_labels: list[PeakLabel] = field(default_factory=list)
    spectrum_channel: str | None = None
    spectrum_window: tuple[float, float] | None = None
    resolution: float | None = None
    shaft_hz: float | None = None
    bases: dict[str, float] = field(default_factory=dict)
    section_kind: str | None = None
    section_mode: str | None = None
    ramp: bool = False
    peaks: A.SpectralPeaks | None = None


def _window_slice(data: BagData, window: float) -> slice:
    seg = data.tail_segment()
    t = data.t[seg]
    a = int(np.searchsorted(t, t[-1] - window, side="left"))
    return slice(seg.start + a, seg.stop)


def build_figures(data: BagData, analysis: Any, *, window: float | None = None,
                  ramp_threshold: float = 0.03, max_peaks: int = 12) -> Panels:
    """Make every figure of the report (no file is written); see the module docstring."""
    b = Panels()
    info = data.scenario or (analysis.scenario if analysis is not None else {}) or {}
    updates = list(analysis.updates) if analysis is not None else []
    plan = data.plan
    bands = flag_bands(updates, end=float(data.t[-1]))
    diag_window = float((info.get("diagnostics") or {}).get("window") or 4.0)
    win = float(window) if window is not None else diag_window
    wsl = _window_slice(data, win)
    tw = data.t[wsl]

    # 1. time traces --------------------------------------------------------------------
    panels: dict[str, list[F.Trace]] = {}
    if plan.displacements:
        panels["displacement"] = [F.Trace(n, data.unit(n),
                                          data.column(n)) for n in plan.displacements]
    if plan.forces:
        panels["bearing force"] = [F.Trace(n, data.unit(n), data.column(n)) for n in plan.forces]
    if not panels:
        panels["signal"] = [F.Trace(n, data.unit(n), data.column(n)) for n in plan.analysed]
    shaft = _shaft_speed(data, wsl)
    zoom = None
    if shaft is not None:
        span = min(5.0 / shaft.mean_hz, 0.25 * (data.t[-1] - data.t[0]))
        zoom = (float(data.t[-1] - span), float(data.t[-1]))
    elif data.t[-1] - data.t[0] > 0:
        zoom = (float(data.t[-1] - min(0.05, 0.25 * (data.t[-1] - data.t[0]))), float(data.t[-1]))
    gapped = {k: [F.Trace(tr.name, tr.unit, _gapped(data, tr.values)) for tr in v]
              for k, v in panels.items()}
    b.figures["traces"] = F.time_traces(_with_gaps(data), gapped, bands, zoom=zoom)
    cap = [f"{len(bands)} flag band(s) shaded" if bands else "no flag raised"]
    if zoom is not None:
        cap.append(f"right: the last {1e3 * (zoom[1] - zoom[0]):.3g} ms"
                   + (" (5 revolutions)"
                      if shaft and 5.0 / shaft.mean_hz <= zoom[1] - zoom[0] + 1e-12 else ""))
    if not plan.forces:
        cap.append("no force channels (unit N) in the bag: no bearing-force trace")
        b.missing["forces"] = "no force channels (unit N) in the bag"
    for k, v in plan.omitted.items():
        cap.append(f"{v} more {k} channel(s) not drawn")
    b.captions["traces"] = "; ".join(cap)

    # keyphasor, shaft speed, bases ------------------------------------------------------
    shaft_name = plan.shaft.name if plan.shaft is not None and plan.shaft.name else "shaft"
    b.shaft_hz = shaft.mean_hz if shaft is not None else None
    b.bases = A.base_frequencies(info.get("base_frequencies_hz"), b.shaft_hz, shaft_name)
    kt, ksrc = keyphasor_times(data, wsl)

    # 2. orbits ---------------------------------------------------------------------------
    if plan.orbits:
        orbits = []
        for xn, yn in plan.orbits:
            x, y = data.column(xn)[wsl], data.column(yn)[wsl]
            kx = np.interp(kt, tw, x) if kt.size else np.empty(0)
            ky = np.interp(kt, tw, y) if kt.size else np.empty(0)
            suffix = xn[1:] if xn.startswith("x") else xn[2:]
            orbits.append(F.Orbit(name=f"orbit {suffix.strip('_') or xn}", unit=data.unit(xn),
                                  x=x, y=y, key_x=kx, key_y=ky, x_name=xn, y_name=yn))
        b.figures["orbits"] = F.orbit_figure(orbits)
        b.captions["orbits"] = (f"last {tw[-1] - tw[0]:.3g} s; keyphasor dots from the {ksrc}"
                                if kt.size else f"last {tw[-1] - tw[0]:.3g} s; no keyphasor "
                                "(no keyphasor topic and no shaft angle channel): orbits without "
                                "dots")
        if not kt.size:
            b.missing["keyphasor"] = "no keyphasor topic and no shaft angle channel"
    else:
        b.missing["orbits"] = "no x-y displacement pair (x…/y… channels in m) in the bag"

    # 3. spectra ----------------------------------------------------------------------------
    ch = plan.analysed[0]
    x = data.column(ch)[wsl]
    b.spectrum_channel = ch
    b.spectrum_window = (float(tw[0]), float(tw[-1]))
    try:
        res = max(data.fs / x.size, _resolution(info, updates, win, window is None))
        spec = A.amplitude_spectrum(x, data.fs, resolution=res)
        peaks = A.find_peaks(spec, max_peaks=max_peaks)
        b.resolution = spec.resolution
        b.peaks = peaks
        b.peak_labels = label_peaks(peaks, shaft, shaft_name, b.bases)
        fmax = _fmax(data.fs, [p.frequency for p in peaks.peaks], b.shaft_hz)
        full_kw: dict[str, Any] = {}
        if len(plan.analysed) >= 2 and data.unit(plan.analysed[1]) == data.unit(ch):
            yv = data.column(plan.analysed[1])[wsl]
            full = A.full_spectrum(x, yv, data.fs, resolution=res)
            fpk = A.find_peaks(full, max_peaks=max_peaks)
            b.full_peak_labels = label_peaks(fpk, shaft, shaft_name, b.bases, combinations=False)
            full_kw = dict(full_frequencies=full.frequencies, full_amplitudes=full.amplitudes,
                           full_peaks=[F.PeakAnnotation(p.frequency, p.amplitude, p.text)
                                       for p in b.full_peak_labels])
        else:
            full_kw = dict(full_note="full spectrum: needs an x-y pair of the same unit "
                                     f"(only {ch} analysed)")
            b.missing["full_spectrum"] = full_kw["full_note"]
        sub = (f"{ch}, last {tw[-1] - tw[0]:.3g} s, Δf = {spec.resolution:.3g} Hz"
               + (f", shaft {b.shaft_hz:.4g} Hz" if b.shaft_hz else ", shaft speed unknown"))
        b.figures["spectrum"] = F.spectrum_figure(
            spec.frequencies, spec.amplitudes,
            [F.PeakAnnotation(p.frequency, p.amplitude, p.text) for p in b.peak_labels],
            channel=ch, unit=data.unit(ch), fmax=fmax, subtitle=sub, **full_kw)
        cap = []
        if shaft is None:
            cap.append("no shaft speed (no keyphasor, no angle or speed channel): lines "
                       "labelled by frequency, no orders")
        if len(b.bases) >= 2:
            cap.append("combinations of " + ", ".join(f"{k} = {v:.4g} Hz" for k,
                                                      v in b.bases.items()))
        b.captions["spectrum"] = "; ".join(cap)
    except A.AnalysisError as e:
        b.missing["spectrum"] = f"spectrum not computed: {e}"

    # 4. waterfall ----------------------------------------------------------------------
    _waterfall(b, data, info, ramp_threshold)

    # 5. Poincaré -----------------------------------------------------------------------
    _poincare(b, data, updates)

    # 6. Lyapunov and regime ---------------------------------------------------------------
    ser = _status_series(updates)
    if ser["t"].size or ser["rt"].size:
        lam_model = ser["lam_model"]
        lm = lam_model if lam_model.size and np.isfinite(lam_model).any() else None
        b.figures["regime"] = F.regime_timeline(ser["t"], ser["lam"], ser["unc"], ser["rt"],
                                                ser["regimes"], ser["confidence"],
                                                lam_model=lm, bands=bands,
                                                t_span=(float(data.recorded_span[0]),
                                                        float(data.recorded_span[1])))
        b.captions["regime"] = (f"{ser['rt'].size} regime verdicts, "
                                f"{int(np.isfinite(ser['lam']).sum())} λ estimates from the "
                                "diagnostics updates")
    else:
        b.missing["regime"] = ("no lyapunov or regime status in the diagnostics (the record is "
                               "shorter than half a diagnostics window, or no update ran)")
    return b


def _resolution(info: dict[str, Any], updates: list[Any], window: float,
                default_window: bool) -> float:
    """Line spacing [Hz]: the diagnostics' own (last spectrum status), else their rule."""
    if default_window:
        for u in reversed(updates):
            st = next((s for s in u.statuses if s.name == "spectrum"), None)
            r = st.values.get("resolution_hz") if st is not None else None
            if isinstance(r, (int, float)) and math.isfinite(r) and r > 0:
                return float(r)
    r = (info.get("diagnostics") or {}).get("resolution")
    if isinstance(r, (int, float)) and r > 0:
        return float(r)
    return 2.0 / window


def _fmax(fs: float, peak_f: list[float], shaft_hz: float | None) -> float:
    cands = [abs(f) for f in peak_f]
    top = max([1.25 * max(cands)] if cands else [0.0])
    if shaft_hz:
        top = max(top, 4.5 * shaft_hz)
    return min(fs / 2, top) if top > 0 else fs / 2


def _with_gaps(data: BagData) -> np.ndarray:
    segs = data.segments()
    if len(segs) == 1:
        return data.t
    parts: list[Any] = []
    for a, bb in segs:
        parts += [data.t[a:bb], [data.t[bb - 1] + data.dt / 2]]
    return np.concatenate(parts[:-1])


def _gapped(data: BagData, v: np.ndarray) -> np.ndarray:
    segs = data.segments()
    if len(segs) == 1:
        return v
    parts: list[Any] = []
    for a, bb in segs:
        parts += [v[a:bb], [np.nan]]
    return np.concatenate(parts[:-1])


def _waterfall(b: Panels, data: BagData, info: dict[str, Any], threshold: float) -> None:
    seg = data.tail_segment()
    t = data.t[seg]
    kt, _ = keyphasor_times(data, seg)
    sh = data.plan.shaft
    speeds = None
    if kt.size >= 4:
        speeds = 1.0 / np.diff(kt)
    elif sh is not None and sh.speed:
        speeds = data.column(sh.speed)[seg] / (2 * math.pi)
    if speeds is None or speeds.size < 3:
        b.missing["waterfall"] = ("no shaft speed (no keyphasor, angle or speed channel): "
                                  "cannot tell a speed ramp")
        return
    lo, hi = np.percentile(speeds, [2, 98])
    mean = float(np.mean(speeds))
    spread = (hi - lo) / mean if mean > 0 else 0.0
    if spread <= threshold:
        b.missing["waterfall"] = (f"shaft speed constant within {100 * spread:.2g} % "
                                  f"(≤ {100 * threshold:g} %): no run-up or coast-down, "
                                  "no waterfall")
        return
    b.ramp = True
    ch = data.plan.analysed[0]
    x = data.column(ch)[seg]
    dur = float(t[-1] - t[0])
    tseg = min(max(dur / 25.0, 0.1), 2.0)
    n = int(2 ** math.ceil(math.log2(max(16.0, tseg * data.fs))))
    if n > x.size:
        n = int(2 ** math.floor(math.log2(max(16, x.size // 2))))
    step = max(n // 4, (x.size - n) // 200 + 1)
    ang, _ = _angle(data, seg)
    try:
        if ang is not None and np.all(np.isfinite(ang)):
            wf = A.waterfall(t, x, segment_length=n, step=step, angle=ang)
        elif sh is not None and sh.speed:
            wf = A.waterfall(t, x, segment_length=n, step=step,
                             speed_hz=data.column(sh.speed)[seg] / (2 * math.pi))
        else:
            wf = A.waterfall(t, x, segment_length=n, step=step)
    except A.AnalysisError as e:
        b.missing["waterfall"] = f"waterfall not computed: {e}"
        return
    sp_max = float(np.nanmax(wf.speeds)) if np.isfinite(wf.speeds).any() else mean
    base_max = max((v for v in (info.get("base_frequencies_hz") or {}).values()
                    if isinstance(v, (int, float))), default=0.0)
    scale = sp_max / lo if lo > 0 else 1.0  # base frequencies are given at the start speed
    fmax = min(data.fs / 2, max(4.5 * sp_max, 1.2 * base_max * scale))
    nat = {k: float(v) for k, v in (info.get("natural_frequencies_hz") or {}).items()
           if isinstance(v, (int, float)) and v > 0}
    b.figures["waterfall"] = F.waterfall_figure(wf.times, wf.speeds, wf.frequencies, wf.amplitudes,
                                                channel=ch, unit=data.unit(ch),
                                                natural_frequencies=nat, fmax=fmax)
    b.captions["waterfall"] = (f"shaft speed {lo:.4g} → {hi:.4g} Hz ({100 * spread:.2g} % spread); "
                               f"{wf.amplitudes.shape[0]} slices of {n} samples "
                               f"(Δf = {wf.resolution:.3g} Hz)"
                               + ("; dashed: natural frequencies" if nat else ""))


def _poincare(b: Panels, data: BagData, updates: list[Any]) -> None:
    """Stroboscopic section at the keyphasor when the motion is forced at the shaft speed,
    else (autonomous motion, or no keyphasor) upward crossings of y = mean, as the pipeline."""
    seg = data.tail_segment()
    plan = data.plan
    t = data.t[seg]
    states = np.column_stack([data.column(c)[seg] for c in plan.analysed])
    info = data.scenario or {}
    mode = str((info.get("diagnostics") or {}).get("section") or "auto")
    ang, src = _angle(data, seg)
    if mode == "auto":
        forced = ang is not None and forced_at(b.peaks, b.shaft_hz)
        mode = "stroboscopic" if forced else "hyperplane"
    why = "" if ang is not None else "no keyphasor: "
    if mode == "stroboscopic" and ang is None:
        mode = "hyperplane"
    if mode == "hyperplane" and states.shape[1] < 2:
        b.missing["poincare"] = ("no keyphasor (no keyphasor topic and no shaft angle channel) "
                                 "and a single analysed channel: no section")
        return
    try:
        if mode == "stroboscopic":
            assert ang is not None
            ok = np.isfinite(ang)
            t, states, ang = t[ok], states[ok], ang[ok]
            sec = A.stroboscopic_section(t, states, angle=ang)
            where = f"one point per revolution ({src})"
        else:
            normal = [0.0, 1.0] + [0.0] * (states.shape[1] - 2)
            sec = A.hyperplane_section(t, states, normal=normal,
                                       offset=float(np.mean(states[:, 1])),
                                       direction="positive")
            where = (f"{why}upward crossings of {plan.analysed[1]} = its mean (hyperplane section"
                     + ("; the motion is not forced at the shaft speed"
                        if not why and ang is not None else "") + ")")
    except A.AnalysisError as e:
        b.missing["poincare"] = f"section not computed: {e}"
        return
    pts, times = sec.points, sec.times
    if pts.shape[0] > MAX_SECTION_POINTS:
        pts, times = pts[-MAX_SECTION_POINTS:], times[-MAX_SECTION_POINTS:]
    if pts.shape[0] < 2:
        b.missing["poincare"] = f"only {pts.shape[0]} section point(s) recorded: no section to draw"
        return
    try:
        cls = A.classify_section(A.PoincareSection(times=times, points=pts, kind=sec.kind,
                                                   reference_scale=sec.reference_scale,
                                                   method=sec.method))
        if mode == "stroboscopic":  # the diagnostics' check of a small torus
            assert ang is not None
            cls = settle_interpolation_torus(t, states, ang, cls)
    except A.AnalysisError as e:
        b.missing["poincare"] = f"section not classified: {e}"
        return
    b.section_kind = cls.kind
    b.section_mode = mode
    verdict = cls.kind + (f"-{cls.period}" if cls.kind == "periodic" and cls.period else "")
    regime = None
    for u in reversed(updates):
        st = next((s for s in u.statuses if s.name == "regime"), None)
        if st is not None and isinstance(st.values.get("label"), str):
            regime = (u.t, st.values["label"], st.values.get("confidence"))
            break
    detail = f"{pts.shape[0]} points; section verdict {verdict} (confidence {cls.confidence:.2f})"
    if regime is not None:
        c = regime[2]
        detail += (f"\nregime (diagnostics, t = {regime[0]:.4g} s): {regime[1]}"
                   + (f" (confidence {c:.2f})" if isinstance(c, (int, float)) else ""))
    if b.ramp:
        detail += "\nthe speed varies: the section moves with it"
    names = tuple(plan.analysed[:2])
    if pts.shape[1] < 2:  # one analysed channel: the return map x(k) -> x(k+1)
        pts, times = np.column_stack([pts[:-1, 0], pts[1:, 0]]), times[1:]
        names = (f"{plan.analysed[0]}(k)", f"{plan.analysed[0]}(k+1)")
    b.figures["poincare"] = F.poincare_figure(pts[:, :2], times, names=(names[0], names[1]),
                                              unit=data.unit(plan.analysed[0]),
                                              verdict=f"{verdict} ({mode})", detail=detail)
    b.captions["poincare"] = f"{where}, coloured by time"



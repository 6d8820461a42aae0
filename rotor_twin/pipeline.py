"""The diagnostics pipeline: signal blocks in, diagnostic statuses out, in simulation time.

One class serves the live diagnostics node, the replay through that node and the offline
``rotor-twin analyze``: it keeps a bounded sliding window of the analysed channels and, each
time the simulation time of the data passes a multiple of ``update_period``, runs the analyses
of :mod:`rotor_twin.analysis` on the window. Updates are triggered by the data's own time
stamps, never by the wall clock, so the same data give the same updates however fast they
arrive.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from rotor_twin import analysis as A  # imported up front: the first update must not stall
from rotor_twin.config import DiagnosticsSection, build
from rotor_twin_msgs_py.blocks import SignalBlock
from rotor_twin_msgs_py.diagnostics import ERROR, OK, STALE, WARN, Status

MIN_SAMPLES_PER_STROBE = 8
"""Fewer samples per keyphasor period alias the section (cubic interpolation needs ~10)."""

FLAG_NAMES = {"regime": "chaos", "combination": "combination_resonance"}
"""The flag raised by a WARN status of each analysis."""


@dataclass
class Update:
    """One diagnostics update at simulation time ``t``."""

    t: float
    statuses: list[Status]
    spectrum: tuple[np.ndarray, np.ndarray] | None = None
    poincare: np.ndarray | None = None
    flags: list[str] = field(default_factory=list)

    def to_dict(self) -> dict[str, Any]:
        """JSON-safe form (the ``analyze`` JSON's ``updates`` entries)."""
        return {"t": self.t, "flags": list(self.flags),
                "statuses": [s.to_dict() for s in self.statuses]}


@dataclass(frozen=True)
class KeyphasorShaft:
    """The keyphasor shaft of a stream: its name and its angle / speed channels (if recorded)."""

    name: str | None
    angle: str | None
    speed: str | None


def keyphasor_shaft(names: tuple[str, ...], units: tuple[str, ...], info: dict[str, Any],
                    shaft: str = "") -> KeyphasorShaft | None:
    """The shaft whose keyphasor the diagnostics (and the report) read.

    The scenario's shaft named ``shaft`` (else ``diagnostics.poincare_shaft``, else its first
    shaft), with the channels of it the stream carries; where the scenario names no shaft, or
    its angle channel is not in the stream, the first ``theta*`` channel in rad and the first
    ``Omega*`` channel in rad/s. None when there is neither a scenario shaft nor such a channel.
    """
    shafts = [s for s in info.get("shafts") or [] if isinstance(s, dict) and "name" in s]
    want = shaft or (info.get("diagnostics") or {}).get("poincare_shaft") or ""
    chosen = next((s for s in shafts if s["name"] == want), shafts[0] if shafts else None)
    if chosen is not None and chosen.get("angle") in names:
        speed = chosen.get("speed") if chosen.get("speed") in names else None
        return KeyphasorShaft(str(chosen["name"]), str(chosen["angle"]), speed)
    angle = next((n for n, u in zip(names, units) if u == "rad" and n.startswith("theta")), None)
    speed = next((n for n, u in zip(names, units) if u == "rad/s" and n.startswith("Omega")),
                 None)
    if chosen is None and angle is None and speed is None:
        return None
    return KeyphasorShaft(str(chosen["name"]) if chosen is not None else None, angle, speed)


def pick_channels(names: tuple[str, ...], units: tuple[str, ...], wanted: list[str]) -> list[str]:
    """The channels to analyse: ``wanted`` if given, else the first x-y position pair."""
    if wanted:
        missing = [w for w in wanted if w not in names]
        if missing:
            raise KeyError(f"diagnostics.channels: no channel {missing[0]!r} in the stream "
                           f"(have: {', '.join(names)})")
        return list(wanted)
    for i, n in enumerate(names):
        if n.startswith("x") and units[i] == "m":
            partner = "y" + n[1:]
            if partner in names:
                return [n, partner]
    for i, u in enumerate(units):
        if u in ("m", "rad") and not names[i].startswith("theta"):
            return [names[i]]
    return [names[0]]


def settings_from_info(info: dict[str, Any]) -> DiagnosticsSection:
    """The diagnostics settings carried by a scenario description (defaults where absent)."""
    d = dict(info.get("diagnostics", {}))
    fields = DiagnosticsSection.__dataclass_fields__
    return build(DiagnosticsSection, {k: v for k, v in d.items() if k in fields}, "diagnostics")


def warm_up(settings: DiagnosticsSection | None = None, fs: float = 2000.0) -> list[Update]:
    """Run every analysis once on two synthetic signals, so that the first real update is fast.

    A fresh process pays, at its first update, for loading the analyses' numba-cached kernels
    and for tabulating the spectral window kernels (0.5-1 s in all). The diagnostics node
    calls this before it subscribes, i.e. before a simulator that waits for its subscribers
    starts streaming, so that cost is not a stall in the middle of a live stream. The signals
    (``fs`` Hz, one window of ``settings.window`` s, at most 4 s): a forced whirl with a
    keyphasor angle (the stroboscopic section) and an autonomous two-frequency one without
    (the hyperplane section). Returns their updates (each with λ, the 0-1 test, spectrum,
    Poincaré section, combinations and regime).
    """
    base = settings if settings is not None else DiagnosticsSection()
    win = min(base.window, 4.0)
    cfg = dataclasses.replace(base, window=win, update_period=win, channels=[],
                              poincare_shaft="", lyapunov_min_samples=min(
                                  base.lyapunov_min_samples, int(0.5 * win * fs)))
    t = np.arange(1, int(round(win * fs)) + 1) / fs
    f1, f2 = 61.0, 61.0 * (math.sqrt(5.0) - 1.0) / 2.0
    noise = 1e-3 * np.random.default_rng(0).standard_normal((t.size, 2))
    x = np.cos(2 * np.pi * f1 * t) + 0.5 * np.cos(2 * np.pi * f2 * t) + noise[:, 0]
    y = np.sin(2 * np.pi * f1 * t) + 0.5 * np.sin(2 * np.pi * f2 * t) + noise[:, 1]
    forced = SignalBlock(t=t, y=1e-5 * np.column_stack((x, y, 2e5 * np.pi * f1 * t,
                                                        np.full(t.size, 2e5 * np.pi * f1))),
                         names=("x_B", "y_B", "theta_rotor", "Omega_rotor"),
                         units=("m", "m", "rad", "rad/s"), dt=1.0 / fs)
    free = SignalBlock(t=t, y=1e-5 * np.column_stack((x, y)), names=("x_B", "y_B"),
                       units=("m", "m"), dt=1.0 / fs)
    out: list[Update] = []
    for block in (forced, free):
        out += DiagnosticsPipeline(cfg, {}).feed(block)
    return out


def forced_at(peaks: A.SpectralPeaks | None, f_shaft: float | None) -> bool:
    """True if ``peaks`` has a line within 2 bins of the keyphasor frequency ``f_shaft``.

    The motion is then forced at the shaft speed, and the keyphasor strobe is its section;
    otherwise (autonomous motion) the section is a hyperplane.
    """
    if not f_shaft or peaks is None:
        return False
    tol = 2.0 * peaks.resolution
    return any(abs(p.frequency - f_shaft) <= tol for p in peaks.peaks)


def settle_interpolation_torus(t: np.ndarray, states: np.ndarray, angle: np.ndarray,
                               cls: A.SectionClassification) -> A.SectionClassification:
    """A "small torus" of a keyphasor section whose size depends on the interpolation is a
    periodic orbit.

    Sampled data strobed at an incommensurate keyphasor phase leave an interpolation error
    that varies smoothly with the sampling phase: a periodic orbit then shows tiny closed
    curves. Cubic and linear interpolation differ in error by orders of magnitude, a real
    torus does not depend on the method: if the spread changes by more than 2x, the curve
    is the interpolation's, and the orbit is period-n. ``cls`` is the classification of the
    (cubic) stroboscopic section of ``states`` at ``angle``; other verdicts are returned as
    they are.
    """
    if cls.kind != "quasi_periodic" or not cls.cluster_centres.shape[0]:
        return cls
    n = cls.cluster_centres.shape[0]
    lin = A.stroboscopic_section(t, states, angle=angle, method="linear")
    cub_spread = cls.group_spread[n - 1]
    lin_cls = A.classify_section(lin, max_period=n)
    lin_spread = lin_cls.group_spread[n - 1]
    if np.isfinite(lin_spread) and lin_spread > 2.0 * cub_spread:
        return dataclasses.replace(
            cls, kind="periodic", period=n, confidence=0.8,
            reasons=cls.reasons + (f"the invariant curves are interpolation error (spread "
                                   f"{cub_spread:.2g} cubic vs {lin_spread:.2g} linear x "
                                   f"scale): period-{n}",))
    return cls


class DiagnosticsPipeline:
    """Sliding-window diagnostics over signal blocks (see the module docstring)."""

    def __init__(self, settings: DiagnosticsSection, info: dict[str, Any] | None = None) -> None:
        self.settings = settings
        self.info = info or {}
        self.channels: list[str] | None = None
        self._cols: list[int] = []
        self._speed_col: int | None = None
        self._angle_col: int | None = None
        self._shaft_name: str | None = None
        self.fs: float | None = None
        self.next_t: float | None = None
        self.reset()

    def reset(self) -> None:
        """Forget the stream: window, update count, cached λ, flag states (a new run)."""
        self._ring: A.RingBuffer | None = None
        self.updates = 0
        self._lyap_last: tuple[int, Any, float | None, Status, int] | None = None
        self._embedding: _Embedding | None = None
        dwell = 2.5 * self.settings.update_period
        self.flag_chaos = A.Flag(0.5, 0.25, dwell, name="chaos")
        self.flag_comb = A.Flag(0.1, 0.05, dwell, name="combination_resonance")

    # ------------------------------------------------------------------ wiring
    def _configure(self, block: SignalBlock) -> None:
        wanted = (list(self.settings.channels)
                  or list(self.info.get("diagnostics", {}).get("channels", [])))
        self.channels = pick_channels(block.names, block.units, wanted)
        self._cols = [block.names.index(c) for c in self.channels]
        key = keyphasor_shaft(block.names, block.units, self.info, self.settings.poincare_shaft)
        if key is not None:
            self._shaft_name = key.name
            self._angle_col = block.names.index(key.angle) if key.angle else None
            self._speed_col = block.names.index(key.speed) if key.speed else None
        self.fs = 1.0 / block.dt if math.isfinite(block.dt) and block.dt > 0 else None
        if self.fs is None:
            raise ValueError("signal block without a sample period")
        cap = int(round(self.settings.window * self.fs))
        # time, the analysed channels, then the keyphasor angle and speed (NaN where absent):
        # the window's columns as the analyses read them (no copy per update)
        self._ring = A.RingBuffer(max(cap, 16), len(self._cols) + 3)
        up = self.settings.update_period
        self.next_t = (math.floor(block.t[0] / up) + 1) * up

    def feed(self, block: SignalBlock) -> list[Update]:
        """Add a block; return the updates whose time the block's samples passed."""
        if self._ring is not None and self._ring.last_time is not None \
                and block.t[0] <= self._ring.last_time:
            self.reset()  # time went back (a looped replay, a restarted run): start afresh
        if self._ring is None:
            self._configure(block)
        assert self._ring is not None and self.next_t is not None and self.fs is not None
        out: list[Update] = []
        t = block.t
        eps = 1e-6 / self.fs
        start = 0
        while t[-1] >= self.next_t - eps:
            k = int(np.searchsorted(t, self.next_t + eps, side="right"))
            self._append(block, start, k)
            start = k
            out.append(self.analyse(self.next_t))
            self.next_t += self.settings.update_period
        self._append(block, start, len(t))
        return out

    def _append(self, block: SignalBlock, a: int, b: int) -> None:
        if b <= a:
            return
        rows = np.empty((b - a, len(self._cols) + 3))
        rows[:, 0] = block.t[a:b]
        for j, c in enumerate(self._cols):
            rows[:, j + 1] = block.y[a:b, c]
        rows[:, -2] = block.y[a:b, self._angle_col] if self._angle_col is not None else np.nan
        rows[:, -1] = block.y[a:b, self._speed_col] if self._speed_col is not None else np.nan
        assert self._ring is not None
        self._ring.append(block.t[a:b], rows)

    # ------------------------------------------------------------------ analyses
    def analyse(self, t: float) -> Update:
        """Run every analysis on the current window (each failure is an ERROR status)."""
        assert self._ring is not None and self.fs is not None and self.channels is not None
        self.updates += 1
        w = self._ring.last().data  # columns: t, channels..., angle, speed
        need = int(0.5 * self.settings.window * self.fs)
        if w.shape[0] < need:
            st = Status("regime", STALE, "not enough data yet",
                        {"samples": int(w.shape[0]), "needed": need})
            return Update(t=t, statuses=[st])
        ctx = _Context(t=t, w=w, fs=self.fs)
        statuses: list[Status] = []
        for name, fn in (("spectrum", self._spectrum), ("poincare", self._poincare),
                         ("lyapunov", self._lyapunov), ("combination", self._combination),
                         ("regime", self._regime)):
            try:
                statuses.append(fn(ctx))
            except A.InsufficientDataError as e:
                statuses.append(Status(name, STALE, f"not enough data yet: {e}"))
            except (A.AnalysisError, ValueError, FloatingPointError) as e:
                statuses.append(Status(name, ERROR, f"{name} failed: {e}"))
        # flags are machine states (WARN), not analysis errors
        flags = [FLAG_NAMES.get(s.name, s.name) for s in statuses if s.level == WARN]
        return Update(t=t, statuses=statuses, spectrum=ctx.spectrum_xy, poincare=ctx.points,
                      flags=flags)

    # each analysis reads the window from ctx and may leave results there for the next one
    def _shaft_speed(self, w: np.ndarray) -> A.ShaftSpeed | None:
        """The keyphasor shaft's speed over the window (:func:`A.estimate_shaft_speed`)."""
        return A.estimate_shaft_speed(
            w[:, 0], angle=w[:, -2] if self._angle_col is not None else None,
            speed=w[:, -1] if self._speed_col is not None else None)

    def _spectrum(self, ctx: _Context) -> Status:
        x = ctx.w[:, 1]
        assert self.channels is not None
        res = max(ctx.fs / x.size, self.settings.resolution or 2.0 / self.settings.window)
        spec = A.amplitude_spectrum(x, ctx.fs, resolution=res)
        peaks = A.find_peaks(spec, max_peaks=12)
        ctx.spec, ctx.peaks = spec, peaks
        ctx.spectrum_xy = (spec.frequencies, spec.amplitudes)
        shaft = self._shaft_speed(ctx.w)
        f_shaft = shaft.mean_hz if shaft is not None else None
        ctx.f_shaft = f_shaft
        labels: dict[float, str] = {}
        if shaft is not None and peaks.peaks:
            ol = A.label_orders(peaks, {"shaft": shaft})
            labels = {lab.frequency: lab.label for lab in ol.by_shaft("shaft") if lab.label}
        lines = [{"f": p.frequency, "A": p.amplitude, "snr_db": p.snr_db,
                  **({"order": p.frequency / f_shaft, "label": labels.get(p.frequency, "")}
                     if f_shaft else {})} for p in peaks.peaks]
        values: dict[str, Any] = {"channel": self.channels[0], "resolution_hz": spec.resolution,
                                  "n_segments": spec.n_segments,
                                  "shaft_hz": f_shaft if f_shaft is not None else float("nan"),
                                  "lines": lines}
        if not lines:
            return Status("spectrum", OK, "no significant lines", values)
        dom = peaks.peaks[0]
        values["dominant_hz"] = dom.frequency
        values["dominant_amplitude"] = dom.amplitude
        if len(self.channels) >= 2:
            fs2 = A.full_spectrum(ctx.w[:, 1], ctx.w[:, 2], ctx.fs, resolution=res)
            wh = fs2.whirl(dom.frequency)
            values["whirl"] = wh.direction
            values["forward_radius"] = wh.forward_radius
            values["backward_radius"] = wh.backward_radius
        lab = labels.get(dom.frequency, "")
        msg = f"dominant {dom.frequency:.4g} Hz" + (f" ({lab})" if lab else "")
        return Status("spectrum", OK, msg, values)

    def _forced(self, ctx: _Context) -> bool:
        """True if the spectrum has a line at the keyphasor frequency (motion forced at it)."""
        return forced_at(ctx.peaks, ctx.f_shaft)

    def _poincare(self, ctx: _Context) -> Status:
        w = ctx.w
        states = w[:, 1:1 + len(self._cols)]
        mode = self.settings.section
        has_angle = self._angle_col is not None and np.isfinite(w[:, -2]).all()
        if mode == "auto":
            mode = "stroboscopic" if has_angle and self._forced(ctx) else "hyperplane"
        ctx.forced = mode == "stroboscopic"
        if mode == "stroboscopic" and has_angle and ctx.f_shaft:
            per_rev = ctx.fs / ctx.f_shaft
            if per_rev < MIN_SAMPLES_PER_STROBE:  # aliased: a section would be garbage
                raise A.AnalysisInputError(
                    f"{per_rev:.1f} samples per keyphasor period; a stroboscopic section needs "
                    f">= {MIN_SAMPLES_PER_STROBE}: raise simulation.sample_rate above "
                    f"{MIN_SAMPLES_PER_STROBE * ctx.f_shaft:.0f} Hz")
        if mode == "stroboscopic" and has_angle:
            sec = A.stroboscopic_section(w[:, 0], states, angle=w[:, -2])
            kind = "stroboscopic (keyphasor)"
        elif states.shape[1] >= 2:
            sec = A.hyperplane_section(w[:, 0], states,
                                       normal=[0.0, 1.0] + [0.0] * (states.shape[1] - 2),
                                       offset=float(np.mean(states[:, 1])), direction="positive")
            kind = "hyperplane y = mean, upward"
        else:
            raise A.InsufficientDataError("no keyphasor and a single channel: no section")
        cls = A.classify_section(sec)
        if mode == "stroboscopic":
            cls = settle_interpolation_torus(w[:, 0], states, w[:, -2], cls)
        ctx.section = cls
        ctx.points = sec.points[:,
                                :2] if sec.points.ndim == 2 and sec.points.shape[1] >= 2 else None
        label = cls.kind + (f"-{cls.period}" if cls.period and cls.kind == "periodic" else "")
        return Status("poincare", OK, f"{label} ({cls.n_points} points, {kind})", {
            "kind": cls.kind, "period": cls.period or 0, "confidence": cls.confidence,
            "n_points": cls.n_points, "section": kind})

    def _lyapunov(self, ctx: _Context) -> Status:
        """λ_max (Rosenstein) and the 0-1 test K, every ``lyapunov_every``-th update.

        They cost ~10x the rest of an update; in between, the last estimate is reported (with
        its time ``t_estimate``) and fed to the regime vote. The schedule counts updates, so
        live, replayed and offline runs estimate at the same updates.
        """
        w = ctx.w
        if w.shape[0] < self.settings.lyapunov_min_samples:
            raise A.InsufficientDataError(
                f"{w.shape[0]} samples < {self.settings.lyapunov_min_samples}")
        # due on schedule, and at every update while the window is still filling up (an
        # estimate from a short window must not stand in for a full one)
        due = (self._lyap_last is None
               or self.updates - self._lyap_last[0] >= self.settings.lyapunov_every
               or w.shape[0] > 1.05 * self._lyap_last[4])
        if not due:
            assert self._lyap_last is not None
            _, res, k01, status, _ = self._lyap_last
            ctx.lyap, ctx.chaos01 = res, k01
            return status
        x = w[:, 1]
        step_min = max(1, int(np.ceil(x.size / self.settings.max_samples)))
        emb = self._embedding_for(step_min, ctx)
        if emb is not None:
            step = emb.step  # the decimation goes with the embedding chosen for it
        else:
            step = step_min
            # resample to ~ 25 samples per dominant period when the signal is oversampled
            f_dom = self._dominant_hz(ctx)
            if f_dom is not None and f_dom > 0:
                step = max(step, int(ctx.fs / (25.0 * f_dom) + 1e-6))
        xs = x[::step]
        if emb is None:
            res = A.largest_lyapunov(xs, dt=step / ctx.fs)
            self._embedding = _Embedding(res.delay, res.dimension, step,
                                         self._dominant_hz(ctx), uses=1)
        else:
            res = A.largest_lyapunov(xs, dt=step / ctx.fs, delay=emb.delay,
                                     dimension=emb.dimension)
            emb.uses += 1
        ctx.lyap = res
        try:  # the noise-robust second opinion (Gottwald & Melbourne), fixed seed
            # subsampled by the embedding delay: the first AMI minimum that its "auto" rule
            # would compute again
            ctx.chaos01 = float(A.chaos01_test(xs, subsample=max(1, int(res.delay))).K)
        except A.AnalysisError:
            ctx.chaos01 = None
        values = {"lambda_max": res.value, "uncertainty": res.uncertainty,
                  "chaos01_K": ctx.chaos01 if ctx.chaos01 is not None else float("nan"),
                  "diverging": bool(res.diverging), "per_mean_period": res.per_mean_period,
                  "delay": res.delay, "dimension": res.dimension, "samples": int(xs.size),
                  "method": "rosenstein"}
        values["t_estimate"] = ctx.t
        status = Status("lyapunov", OK, f"λ_max = {res.value:.4g} ± {res.uncertainty:.2g} 1/s",
                        values)
        self._lyap_last = (self.updates, res, ctx.chaos01, status, w.shape[0])
        return status

    @staticmethod
    def _dominant_hz(ctx: _Context) -> float | None:
        return ctx.peaks.peaks[0].frequency if ctx.peaks is not None and ctx.peaks.peaks else None

    def _embedding_for(self, step_min: int, ctx: _Context) -> _Embedding | None:
        """The cached delay embedding (with its decimation step) if it still fits, else None.

        Choosing the embedding (first AMI minimum, false nearest neighbours) is about half the
        cost of a λ estimate and gives the same (delay, dimension) while the signal's time
        scale stays put. It is re-chosen every ``embedding_every`` estimates, when the window
        needs a coarser decimation than ``step`` (``step_min``: at most ``max_samples``), and
        when the dominant line moves by more than 5 % (a speed ramp, a regime change). The
        rule depends only on the data, so live, replayed and offline runs make the same choices.
        """
        e = self._embedding
        if e is None or e.step < step_min or e.uses >= self.settings.embedding_every:
            return None
        f = self._dominant_hz(ctx)
        if (f is None) != (e.f_dominant is None):
            return None
        if f is not None and e.f_dominant is not None \
                and abs(f - e.f_dominant) > 0.05 * e.f_dominant:
            return None
        return e

    def _combination(self, ctx: _Context) -> Status:
        bases = A.base_frequencies(self.info.get("base_frequencies_hz"), ctx.f_shaft,
                                   self._shaft_name)
        if ctx.peaks is None or not ctx.peaks.peaks:
            raise A.InsufficientDataError("no spectral lines")
        if len(bases) < 2:
            self.flag_comb.update(ctx.t, 0.0)
            return Status("combination", OK, "one base frequency: no combinations to label",
                          {"bases_hz": bases, "flagged": False})
        labels = A.label_combinations(ctx.peaks, bases)
        fn = [float(v) for v in (self.info.get("natural_frequencies_hz") or {}).values()
              if isinstance(v, (int, float)) and v > 0] or None
        det = A.detect_combination_resonance(labels, natural_frequencies=fn)
        upd = self.flag_comb.update(ctx.t, det.score if np.isfinite(det.score) else 0.0)
        lines = [{"f": lab.frequency, "A": lab.amplitude, "kind": lab.kind,
                  "label": lab.label or ""}
                 for lab in labels.labels]
        values = {"bases_hz": bases, "score": det.score, "flagged": bool(upd.state),
                  "lines": lines,
                  "ambiguous": [ln["label"] for ln in lines if ln["kind"] == "ambiguous"]}
        if upd.state:
            strongest = max(det.lines, key=lambda ln: ln.ratio, default=None) if det.lines else None
            lab = getattr(strongest, "label", "") if strongest is not None else ""
            return Status("combination", WARN, f"combination resonance {lab}".strip(), values)
        return Status("combination", OK, "no combination resonance", values)

    def _regime(self, ctx: _Context) -> Status:
        lines = None
        if ctx.spec is not None:
            try:
                forcing = (ctx.f_shaft or None) if ctx.forced else None
                lines = A.line_structure(ctx.spec, ctx.peaks, forcing_frequency=forcing)
            except A.AnalysisError:
                lines = None
        lam = ctx.lyap
        r = A.classify_regime(section=ctx.section, lines=lines,
                              lyapunov=lam.value if lam is not None else None,
                              lyapunov_uncertainty=lam.uncertainty if lam is not None else 0.0,
                              lyapunov_tolerance=self.lyapunov_tolerance(ctx),
                              chaos01_k=ctx.chaos01)
        label = r.regime.value if hasattr(r.regime, "value") else str(r.regime)
        if label == "periodic" and r.period:
            label = f"period-{r.period}"
        chaotic = label == "chaotic"
        upd = self.flag_chaos.update(ctx.t, r.confidence if chaotic else 0.0)
        values = {"label": label, "period": r.period or 0, "confidence": r.confidence,
                  "chaos_flag": bool(upd.state)}
        if label in ("insufficient_data",):
            return Status("regime", STALE, "not enough data yet", values)
        if upd.state:
            return Status("regime", WARN, f"chaotic (confidence {r.confidence:.2f})", values)
        return Status("regime", OK, f"{label} (confidence {r.confidence:.2f})", values)

    def lyapunov_tolerance(self, ctx: _Context) -> float:
        """The "zero" band of λ [1/s]: 0.05 e-foldings per period of the dominant line.

        Regular signals stay within it (|λ T| < 0.05); the chaotic references of the analysis
        tests sit at 0.4-1.5 e-foldings per mean period (docs/analysis.md).
        """
        f = self._dominant_hz(ctx)
        return 0.05 * (1.0 if f is None else f)


@dataclass
class _Embedding:
    """The delay embedding chosen for the λ estimates, and how often it has been used."""

    delay: int
    dimension: int
    step: int
    f_dominant: float | None
    uses: int


@dataclass
class _Context:
    """What one update's analyses share."""

    t: float
    w: np.ndarray
    fs: float
    spec: Any = None
    peaks: Any = None
    f_shaft: float | None = None
    section: Any = None
    lyap: Any = None
    chaos01: float | None = None
    points: np.ndarray | None = None
    forced: bool = True
    spectrum_xy: tuple[np.ndarray, np.ndarray] | None = None

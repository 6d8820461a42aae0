"""Shaft speed from a keyphasor angle, order labels, waterfalls and angle-domain order spectra.

An *order* is a frequency in multiples of a shaft's rotation frequency: 1X is once per
revolution, 2X twice, 1/2X a half-speed subharmonic (rub, looseness), 0.43X a typical
oil-whirl line. Labels are assigned per shaft, so a two-shaft drivetrain gets both views.

Order tracking by angle-domain resampling ("computed order tracking", Fyfe & Munck, 1997,
Mech. Syst. Signal Process. 11, 187-205): the signal is interpolated at equal increments of
the unwrapped shaft angle, so during a run-up each order stays in one bin instead of
smearing across the frequency axis.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any

import numpy as np
from numba import njit
from numpy.lib.stride_tricks import sliding_window_view
from scipy import fft as sfft
from scipy.interpolate import CubicSpline

from ._results import ResultMixin
from .errors import AnalysisError, InsufficientDataError, require
from .spectrum import (
    AmplitudeSpectrum,
    SpectralPeaks,
    _interp_offsets,
    _lines_of,
    _window_array,
    _window_key,
    amplitude_spectrum,
)

__all__ = [
    "ShaftSpeed",
    "OrderLabel",
    "OrderLabels",
    "Waterfall",
    "OrderTrack",
    "shaft_speed",
    "shaft_speed_from_pulses",
    "estimate_shaft_speed",
    "base_frequencies",
    "revolution_times",
    "angle_from_pulses",
    "label_orders",
    "waterfall",
    "order_spectrum",
]

TWO_PI = 2.0 * np.pi


# --------------------------------------------------------------------------------------
# speed
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class ShaftSpeed(ResultMixin):
    """Mean shaft speed over a window and its spread (Hz = rev/s)."""

    mean_hz: float          #: revolutions / elapsed time over the window
    uncertainty_hz: float   #: std of the per-revolution speeds (0 if < 3 revolutions)
    min_hz: float           #: slowest per-revolution speed
    max_hz: float           #: fastest per-revolution speed
    n_revolutions: float    #: revolutions in the window
    duration: float         #: window length (s)


def _speed_from_crossings(tc: np.ndarray, mean: float, n_rev: float, duration: float) -> ShaftSpeed:
    if tc.size >= 2:
        per_rev = 1.0 / np.diff(tc)
        unc = float(np.std(per_rev, ddof=1)) if per_rev.size >= 2 else 0.0
        lo, hi = float(per_rev.min()), float(per_rev.max())
    else:
        unc, lo, hi = 0.0, mean, mean
    return ShaftSpeed(mean_hz=float(mean), uncertainty_hz=unc, min_hz=lo, max_hz=hi,
                      n_revolutions=float(n_rev), duration=float(duration))


def shaft_speed(t: Sequence[float] | np.ndarray, angle: Sequence[float] | np.ndarray) -> ShaftSpeed:
    """Shaft speed from an unwrapped angle channel (rad) sampled at times t (s).

    The mean is the exact average over the window, (angle[-1]-angle[0]) / (2 pi T), which
    is what an averaged spectrum of the same window sees. The uncertainty is the spread of
    the per-revolution speeds (times between successive whole-revolution crossings), so a
    ramp or torsional fluctuation widens the order-label tolerance; encoder noise on the
    angle samples barely affects it.
    """
    t = np.asarray(t, dtype=float)
    th = np.asarray(angle, dtype=float)
    require(t.ndim == 1 and t.shape == th.shape, "t and angle must be 1-D arrays of equal length")
    require(t.size >= 2, "need at least 2 samples of the angle channel")
    sign = 1.0 if th[-1] >= th[0] else -1.0
    increasing, finite, monotonic, tc = _revolution_crossings(t, th, sign)
    require(increasing, "t must be strictly increasing")
    require(finite, "angle contains NaN or inf (it must be unwrapped, in rad)")
    require(monotonic, "angle must be unwrapped and monotonic (np.unwrap it)")
    duration = t[-1] - t[0]
    n_rev = (sign * th[-1] - sign * th[0]) / TWO_PI
    mean = n_rev / duration
    return _speed_from_crossings(tc, mean, n_rev, duration)


@njit(cache=True)
def _revolution_crossings(t, th, sign):  # pragma: no cover
    """The checks and the whole-revolution crossings of :func:`shaft_speed`, compiled.

    Returns (t strictly increasing, angle finite, ``x = sign * angle`` non-decreasing, the
    times at which x reaches ``x[0] + 2 pi k``, k = 0 .. floor(n_rev)). The checks are
    branch-free passes; each crossing is found by bisection and interpolated on the segment
    from the first sample of its run of equal angles to the next: the numbers of
    ``np.interp(levels, x[keep], t[keep])`` (``keep``: samples above their predecessor) bit
    for bit, without its temporaries (tests/analysis/test_analysis_speed_paths.py).
    """
    n = t.size
    empty = np.empty(0)
    bad = 0
    for i in range(n - 1):
        bad += 1 - (t[i + 1] - t[i] > 0.0)
    if bad:
        return False, False, False, empty
    for i in range(n):
        bad += 1 - (abs(th[i]) < np.inf)
    if bad:
        return True, False, False, empty
    for i in range(n - 1):
        bad += 1 - (sign * th[i + 1] - sign * th[i] >= 0.0)
    if bad:
        return True, True, False, empty
    x0 = sign * th[0]
    x_last = sign * th[n - 1]
    m = int(math.floor((x_last - x0) / TWO_PI)) + 1
    tc = np.empty(m)
    for k in range(m):
        level = x0 + TWO_PI * float(k)
        if level >= x_last:       # the last kept sample (np.interp's right end)
            j = n - 1
            while j > 0 and sign * th[j - 1] == x_last:
                j -= 1
            tc[k] = t[j]
            continue
        lo = 0
        hi = n - 1                # x[lo] <= level < x[hi]
        while hi - lo > 1:
            mid = (lo + hi) >> 1
            if sign * th[mid] <= level:
                lo = mid
            else:
                hi = mid
        a = lo
        xa = sign * th[a]
        while a > 0 and sign * th[a - 1] == xa:
            a -= 1
        tc[k] = (t[hi] - t[a]) / (sign * th[hi] - xa) * (level - xa) + t[a]
    return True, True, True, tc


def shaft_speed_from_pulses(pulse_times: Sequence[float] | np.ndarray) -> ShaftSpeed:
    """Shaft speed from once-per-revolution keyphasor pulse times (s)."""
    tc = np.asarray(pulse_times, dtype=float)
    require(tc.ndim == 1 and tc.size >= 2, "need at least 2 keyphasor pulse times")
    require(np.all(np.diff(tc) > 0), "pulse_times must be strictly increasing")
    duration = tc[-1] - tc[0]
    n_rev = tc.size - 1
    return _speed_from_crossings(tc, n_rev / duration, n_rev, duration)


def estimate_shaft_speed(t: Sequence[float] | np.ndarray, *,
                         angle: Sequence[float] | np.ndarray | None = None,
                         pulses: Sequence[float] | np.ndarray | None = None,
                         speed: Sequence[float] | np.ndarray | None = None) -> ShaftSpeed | None:
    """The shaft speed over the window ``t`` from the best keyphasor signal there is.

    The one rule of the diagnostics and the report, so that both label the same lines:

    1. ``angle`` (rad, unwrapped, sampled at ``t``), when every sample is finite and it is
       monotonic: :func:`shaft_speed`, the exact mean over the window;
    2. else ``pulses`` (keyphasor times, s) inside ``[t[0], t[-1]]``, at least 3 of them:
       :func:`shaft_speed_from_pulses`;
    3. else ``speed`` (rad/s, sampled at ``t``): its mean over the window, the spread its
       standard deviation (a speed channel is the commanded speed, no revolutions counted).

    Returns None when none of them gives a speed > 0 Hz (a shaft at rest, no keyphasor).
    """
    tt = np.asarray(t, dtype=float)
    if tt.size < 2:
        return None
    if angle is not None:
        th = np.asarray(angle, dtype=float)
        if th.shape == tt.shape:
            try:
                s: ShaftSpeed | None = shaft_speed(tt, th)
            except AnalysisError:   # not finite, not unwrapped, not monotonic: the others
                s = None
            if s is not None and s.mean_hz > 0:
                return s
    if pulses is not None:
        p = np.asarray(pulses, dtype=float)
        p = p[(p >= tt[0]) & (p <= tt[-1])]
        if p.size >= 3:
            try:
                return shaft_speed_from_pulses(p)
            except AnalysisError:   # repeated pulse times
                pass
    if speed is not None:
        w = np.asarray(speed, dtype=float)
        if w.size and bool(np.isfinite(w).all()):
            hz = float(np.mean(w)) / TWO_PI
            if hz > 0:
                duration = float(tt[-1] - tt[0])
                return ShaftSpeed(mean_hz=hz, uncertainty_hz=float(np.std(w)) / TWO_PI,
                                  min_hz=float(np.min(w)) / TWO_PI,
                                  max_hz=float(np.max(w)) / TWO_PI,
                                  n_revolutions=hz * duration, duration=duration)
    return None


def revolution_times(t: Sequence[float] | np.ndarray,
                     angle: Sequence[float] | np.ndarray) -> np.ndarray:
    """Once-per-revolution times (s): where the unwrapped ``angle`` (rad) crosses 2 pi k.

    The keyphasor mark at angle 0: the crossing times are interpolated linearly between the
    samples at t (for a negative rotation, the crossings of -2 pi k). Empty when fewer than 2
    samples or any non-finite angle.
    """
    tt = np.asarray(t, dtype=float)
    th = np.asarray(angle, dtype=float)
    if th.size < 2 or not bool(np.isfinite(th).all()):
        return np.empty(0)
    sign = 1.0 if th[-1] >= th[0] else -1.0
    k = np.floor(sign * th / TWO_PI)
    i = np.nonzero(np.diff(k) != 0)[0]
    lev = (k[i + 1] if sign > 0 else k[i]) * TWO_PI * sign
    a0, a1 = th[i], th[i + 1]
    w = np.where(a1 != a0, (lev - a0) / (a1 - a0), 0.0)
    return tt[i] + w * (tt[i + 1] - tt[i])


def angle_from_pulses(t: Sequence[float] | np.ndarray,
                      pulses: Sequence[float] | np.ndarray) -> np.ndarray | None:
    """An unwrapped shaft angle (rad) at the times t from once-per-revolution pulse times.

    2 pi per pulse interval, linear in time between pulses (the angle is 0 at the first pulse
    in the window); NaN outside the first and last pulse. None with fewer than 3 pulses inside
    ``[t[0], t[-1]]``.
    """
    tt = np.asarray(t, dtype=float)
    p = np.asarray(pulses, dtype=float)
    p = p[(p >= tt[0]) & (p <= tt[-1])] if p.size and tt.size else p[:0]
    if p.size < 3:
        return None
    inside = (tt >= p[0]) & (tt <= p[-1])
    ang = np.full(tt.size, np.nan)
    ang[inside] = TWO_PI * np.interp(tt[inside], p, np.arange(p.size, dtype=float))
    return ang


def base_frequencies(nominal: Mapping[str, Any] | None, shaft_hz: float | None,
                     shaft: str | None = None) -> dict[str, float]:
    """The base frequencies (Hz) of a window: the nominal ones rescaled by the measured speed.

    ``nominal``: the scenario's ``base_frequencies_hz`` (name -> Hz at the nominal speed;
    entries that are not finite numbers > 0 are ignored). The bases are fixed ratios of the
    driven speed, so the measured speed ``shaft_hz`` of the keyphasor shaft rescales all of
    them (a ramp moves them together): with ``key = "f_<shaft>"`` (``"f_shaft"`` for an
    unnamed shaft), every base is multiplied by ``shaft_hz / nominal[key]`` when the key is
    nominal, and ``key`` is set to ``shaft_hz``. Without a speed > 0 the nominal bases are
    returned as they are.
    """
    bases = {str(k): float(v) for k, v in (nominal or {}).items()
             if isinstance(v, (int, float)) and not isinstance(v, bool)
             and math.isfinite(v) and v > 0}
    if shaft_hz is not None and math.isfinite(shaft_hz) and shaft_hz > 0:
        key = f"f_{shaft}" if shaft else "f_shaft"
        if key in bases:
            ratio = shaft_hz / bases[key]
            bases = {k: v * ratio for k, v in bases.items()}
        bases[key] = float(shaft_hz)
    return bases


# --------------------------------------------------------------------------------------
# labels
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class OrderLabel(ResultMixin):
    """A spectral line expressed as an order of one shaft."""

    frequency: float          #: line frequency (Hz; negative = backward whirl)
    amplitude: float          #: line amplitude (NaN if unknown)
    shaft: str                #: shaft name
    shaft_speed_hz: float     #: shaft speed used
    order: float              #: frequency / shaft speed
    order_uncertainty: float  #: 1-sigma of the order (line and speed uncertainty)
    label: str                #: "1X", "2X", "1/2X", "-1X" (backward), or "0.43X"
    rational: bool            #: True when the order matches numerator/denominator
    numerator: int            #: of the matched rational order (0 if not rational)
    denominator: int          #: of the matched rational order (0 if not rational)


@dataclass(frozen=True)
class OrderLabels(ResultMixin):
    """Order labels of every line against every shaft."""

    entries: tuple[OrderLabel, ...]
    shafts: dict              #: shaft name -> speed (Hz)
    tolerance_bins: float     #: frequency tolerance in bins used for matching

    def by_shaft(self, shaft: str) -> tuple[OrderLabel, ...]:
        """Entries for one shaft, in peak order."""
        return tuple(e for e in self.entries if e.shaft == shaft)

    def labels(self, shaft: str) -> list[str]:
        """Label strings for one shaft, in peak order."""
        return [e.label for e in self.by_shaft(shaft)]


def _format_order(fr: Fraction) -> str:
    if fr.denominator == 1:
        return f"{fr.numerator}X"
    return f"{fr.numerator}/{fr.denominator}X"


def _normalise_shafts(shafts, speed_uncertainty) -> dict[str, tuple[float, float]]:
    if isinstance(shafts, (int, float, ShaftSpeed)):
        shafts = {"shaft": shafts}
    require(isinstance(shafts, Mapping) and len(shafts) > 0,
            "shafts must be a speed (Hz), a ShaftSpeed, or a mapping name -> speed")
    out = {}
    for name, v in shafts.items():
        if isinstance(v, ShaftSpeed):
            hz, unc = v.mean_hz, v.uncertainty_hz
        else:
            hz, unc = float(v), 0.0
        if isinstance(speed_uncertainty, Mapping):
            unc = max(unc, float(speed_uncertainty.get(name, 0.0)))
        else:
            unc = max(unc, float(speed_uncertainty))
        require(np.isfinite(hz) and hz > 0, f"shaft speed of {name!r}={hz} must be > 0 Hz")
        require(unc >= 0, f"speed_uncertainty of {name!r}={unc} must be >= 0")
        out[str(name)] = (hz, unc)
    return out


def label_orders(peaks: SpectralPeaks | Sequence[float], shafts, *,
                 denominators: Sequence[int] = (1, 2), max_order: float = 40.0,
                 tolerance_bins: float = 0.5, speed_uncertainty=0.0,
                 resolution: float | None = None) -> OrderLabels:
    """Label each line as an order of each shaft (1X, 2X, 1/2X, ..., else e.g. 0.43X).

    ``shafts``: a speed in Hz, a :class:`ShaftSpeed` (from :func:`shaft_speed` on the
    keyphasor angle), or a mapping name -> either. A line at f matches the rational order
    p/q (q in ``denominators``, simplest q first) when
    ``|f - (p/q) f_s| <= sqrt((tolerance_bins*df)^2 + sigma_f^2 + ((p/q) sigma_s)^2)``:
    the frequency resolution, the line's interpolation uncertainty and the speed spread
    (``ShaftSpeed.uncertainty_hz`` or ``speed_uncertainty``) all widen it. Unmatched
    lines get their decimal order ("0.43X"), which is how oil whirl or a foreign source
    shows. Lines of a full spectrum at negative frequency get negative orders ("-1X":
    backward whirl at running speed).
    """
    f, a, u, df, _ = _lines_of(peaks, resolution)
    sh = _normalise_shafts(shafts, speed_uncertainty)
    require(tolerance_bins >= 0, f"tolerance_bins={tolerance_bins} must be >= 0")
    require(len(denominators) > 0 and all(int(q) == q and q >= 1 for q in denominators),
            f"denominators={denominators} must be positive integers")
    entries = []
    for name, (hz, unc) in sh.items():
        for fi, ai, ui in zip(f, a, u):
            order = fi / hz
            base_tol = np.hypot(tolerance_bins * df, ui)
            match = None
            if abs(order) <= max_order:
                for q in sorted(set(int(q) for q in denominators)):
                    p = int(np.round(order * q))
                    if p == 0:
                        continue
                    r = p / q
                    tol = np.hypot(base_tol, r * unc)
                    if abs(fi - r * hz) <= tol:
                        match = Fraction(p, q)
                        break
            order_unc = float(np.hypot(ui / hz, abs(order) * unc / hz))
            if match is not None:
                label, rat = _format_order(match), True
                num, den = match.numerator, match.denominator
            else:
                label, rat, num, den = f"{order:.2f}X", False, 0, 0
            entries.append(OrderLabel(frequency=float(fi), amplitude=float(ai), shaft=name,
                                      shaft_speed_hz=hz, order=float(order),
                                      order_uncertainty=order_unc, label=label, rational=rat,
                                      numerator=num, denominator=den))
    return OrderLabels(entries=tuple(entries), shafts={k: v[0] for k, v in sh.items()},
                       tolerance_bins=float(tolerance_bins))


# --------------------------------------------------------------------------------------
# waterfall
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class OrderTrack(ResultMixin):
    """Amplitude of one order across the slices of a waterfall."""

    order: float
    times: np.ndarray         #: slice centre times (s)
    speeds: np.ndarray        #: slice mean speeds (Hz)
    frequencies: np.ndarray   #: interpolated line frequency per slice (Hz)
    amplitudes: np.ndarray    #: interpolated line amplitude per slice


@dataclass(frozen=True)
class Waterfall(ResultMixin):
    """Short-time amplitude spectra against time and shaft speed (run-up / coast-down)."""

    times: np.ndarray         #: slice centre times (s)
    speeds: np.ndarray        #: mean shaft speed per slice (Hz); NaN if no speed was given
    frequencies: np.ndarray   #: bin centres (Hz)
    amplitudes: np.ndarray    #: (n_slices, n_bins) amplitude spectra
    resolution: float         #: bin spacing (Hz)
    segment_length: int
    step: int
    window: str
    _window_key: object = field(default="hann", repr=False, compare=False)

    def track(self, order: float, search_bins: int = 2) -> OrderTrack:
        """Follow ``order`` x speed through the slices: largest bin within ``search_bins``
        of the expected bin, then the same sub-bin interpolation as :func:`find_peaks`."""
        require(np.all(np.isfinite(self.speeds)), "track() needs speeds: build the waterfall "
                "with speed_hz= or angle=")
        require(search_bins >= 0, f"search_bins={search_bins} must be >= 0")
        amp = self.amplitudes
        nb = amp.shape[1]
        expected = np.rint(np.abs(order) * self.speeds / self.resolution).astype(int)
        offs = np.arange(-search_bins, search_bins + 1)
        idx = np.clip(expected[:, None] + offs[None, :], 1, nb - 2)
        rows = np.arange(amp.shape[0])[:, None]
        k = idx[np.arange(idx.shape[0]), np.argmax(amp[rows, idx], axis=1)]
        r = np.arange(amp.shape[0])
        d, kd, _ = _interp_offsets(amp[r, k - 1], amp[r, k], amp[r, k + 1], self._window_key)
        return OrderTrack(order=float(order), times=self.times, speeds=self.speeds,
                          frequencies=self.frequencies[k] + d * self.resolution,
                          amplitudes=amp[r, k] / kd)


def _uniform_fs(t: np.ndarray) -> float:
    require(t.ndim == 1 and t.size >= 2, "t must be a 1-D array with >= 2 samples")
    dt = np.diff(t)
    require(np.all(dt > 0), "t must be strictly increasing")
    mdt = float(np.mean(dt))
    require(np.max(np.abs(dt - mdt)) <= 1e-3 * mdt,
            "t must be uniformly sampled (spread of dt > 0.1 %); resample first")
    return 1.0 / mdt


def waterfall(t: Sequence[float] | np.ndarray, x: Sequence[float] | np.ndarray, *,
              segment_length: int, step: int | None = None, speed_hz=None, angle=None,
              window="hann") -> Waterfall:
    """Short-time amplitude spectra of a uniformly sampled run-up or coast-down.

    Each slice of ``segment_length`` samples (one window, no averaging) is one spectrum;
    slices advance by ``step`` samples (default segment_length // 2). The slice speed is
    the mean of ``speed_hz`` (Hz samples) or the exact average of the unwrapped ``angle``
    (rad) over the slice. Choose segment_length so the speed changes by less than about
    one bin per slice at the highest order of interest (order x dSpeed/dt x T < fs/N),
    otherwise the lines smear; :func:`order_spectrum` avoids the smear by resampling.
    """
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    require(x.shape == t.shape, "t and x must have the same shape")
    fs = _uniform_fs(t)
    require(int(segment_length) == segment_length and segment_length >= 8,
            f"segment_length={segment_length} must be an integer >= 8")
    segment_length = int(segment_length)
    if segment_length > t.size:
        raise InsufficientDataError(f"segment_length={segment_length} exceeds the {t.size} samples")
    step = segment_length // 2 if step is None else int(step)
    require(step >= 1, f"step={step} must be >= 1")
    key = _window_key(window)
    w = _window_array(key, segment_length)
    starts = np.arange(0, t.size - segment_length + 1, step)
    segs = sliding_window_view(x, segment_length)[starts]
    segs = segs - segs.mean(axis=1, keepdims=True)
    amp = np.abs(sfft.rfft(segs * w, axis=1)) / w.sum()
    amp[:, 1:] *= 2.0
    if segment_length % 2 == 0:
        amp[:, -1] /= 2.0
    times = t[starts] + 0.5 * (segment_length - 1) / fs
    if angle is not None:
        th = np.asarray(angle, dtype=float)
        require(th.shape == t.shape, "angle must have the same shape as t")
        ends = starts + segment_length - 1
        speeds = np.abs(th[ends] - th[starts]) / (TWO_PI * (t[ends] - t[starts]))
    elif speed_hz is not None:
        sp = np.asarray(speed_hz, dtype=float)
        require(sp.shape == t.shape, "speed_hz must have the same shape as t")
        speeds = sliding_window_view(sp, segment_length)[starts].mean(axis=1)
    else:
        speeds = np.full(starts.size, np.nan)
    return Waterfall(times=times, speeds=speeds,
                     frequencies=sfft.rfftfreq(segment_length, d=1.0 / fs), amplitudes=amp,
                     resolution=fs / segment_length, segment_length=segment_length, step=step,
                     window=repr(key), _window_key=key)


# --------------------------------------------------------------------------------------
# angle-domain order spectrum
# --------------------------------------------------------------------------------------
def order_spectrum(t: Sequence[float] | np.ndarray, x: Sequence[float] | np.ndarray,
                   angle: Sequence[float] | np.ndarray, *, samples_per_rev: int = 64,
                   revolutions_per_segment: int | None = None, overlap: float = 0.5,
                   window="hann", interpolation: str = "cubic") -> AmplitudeSpectrum:
    """Order spectrum by angle-domain resampling (computed order tracking).

    ``x`` (at times t, need not be uniform) is interpolated at equal angle increments of
    2 pi / ``samples_per_rev`` of the unwrapped shaft ``angle`` (rad), then Welch-averaged
    over segments of ``revolutions_per_segment`` revolutions (default all). The result is an
    :class:`AmplitudeSpectrum` with ``axis_unit='order'``: its ``frequencies`` are orders
    (cycles per revolution) and the order resolution is 1 / revolutions_per_segment.

    Choose ``samples_per_rev`` >= 2 x the highest order present in the signal (no
    anti-alias filter is applied; at the lowest speed it should not exceed the original
    samples per revolution). ``interpolation`` is 'cubic' (not-a-knot spline, default) or
    'linear'.
    """
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    th = np.asarray(angle, dtype=float)
    require(t.shape == x.shape == th.shape and t.ndim == 1,
            "t, x, angle must be 1-D of equal length")
    require(int(samples_per_rev) == samples_per_rev and samples_per_rev >= 4,
            f"samples_per_rev={samples_per_rev} must be an integer >= 4")
    require(interpolation in ("cubic", "linear"),
            f"interpolation={interpolation!r} must be 'cubic' or 'linear'")
    if th[-1] < th[0]:
        th = -th
    require(np.all(np.diff(th) > 0), "angle must be unwrapped and strictly monotonic")
    n_rev = (th[-1] - th[0]) / TWO_PI
    n_out = int(np.floor(n_rev * samples_per_rev))
    if n_out < 8:
        raise InsufficientDataError(f"only {n_rev:.2f} revolutions: too few for an order spectrum")
    grid = th[0] + np.arange(n_out) * TWO_PI / samples_per_rev
    if interpolation == "cubic":
        xr = CubicSpline(th, x)(grid)
    else:
        xr = np.interp(grid, th, x)
    seg = (None if revolutions_per_segment is None
           else int(revolutions_per_segment * samples_per_rev))
    return amplitude_spectrum(xr, float(samples_per_rev), segment_length=seg, overlap=overlap,
                              window=window, axis_unit="order")

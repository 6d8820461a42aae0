"""Averaged amplitude spectra, full (whirl) spectra of x-y probe pairs, and peak picking.

Amplitude scaling
-----------------
Every spectrum here is an *amplitude* spectrum: a stationary sine ``A cos(2 pi f t)`` reads
``A`` at its (interpolated) peak, whatever the window, because the DFT is divided by the
window's coherent gain ``sum(w)`` (and doubled on the one-sided axis). Segments are averaged
in power (Welch, 1967, IEEE Trans. Audio Electroacoust. 15, 70-73) and the square root is
taken, so a stationary line keeps its amplitude and the noise variance drops with the number
of segments.

Peak interpolation
------------------
A line between bins is located from the ratio of the two neighbours of the local maximum,
inverting the window's own kernel ``K(d) = |W(d)| / W(0)`` (d in bins):
``log(X[k+1]/X[k-1]) = log(K(1-d)/K(1+d))``. For the Hann window this is the exact ratio
method of Grandke (1983, IEEE Trans. Instrum. Meas. 32, 350-355); for other windows it is
the same construction with the kernel tabulated numerically. The amplitude is then
``X[k] / K(d)`` (scalloping-loss correction). Without noise and leakage from other lines
the estimate is exact; the remaining bias comes from the negative-frequency image and from
neighbouring lines (a few 1e-3 bins for Hann when lines are > 10 bins apart).

Full spectrum
-------------
For a probe pair (x, y) at 90 degrees the complex signal ``z = x + i y`` is transformed
two-sided (Goldman & Muszynska, 1999, "Application of full spectrum to rotating machinery
diagnostics", Orbit 20(1), 17-21). A circular orbit ``R exp(+i 2 pi f t)`` (forward whirl)
gives a line of height R at +f, a backward whirl one at -f; an elliptical orbit at f is the
sum of a forward circle Rf and a backward circle Rb (semi-axes Rf+Rb and |Rf-Rb|).
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view
from scipy import fft as sfft
from scipy import ndimage, signal, stats

from ._results import ResultMixin
from .errors import AnalysisInputError, InsufficientDataError, require

__all__ = [
    "AmplitudeSpectrum",
    "FullSpectrum",
    "Peak",
    "SpectralPeaks",
    "WhirlComponents",
    "amplitude_spectrum",
    "full_spectrum",
    "find_peaks",
]

_KERNEL_GRID_STEPS = 2000  # grid points per bin
_KERNEL_GRID = np.linspace(-0.5, 0.5, _KERNEL_GRID_STEPS + 1)


# --------------------------------------------------------------------------------------
# window kernel
# --------------------------------------------------------------------------------------
def _window_array(window, n: int) -> np.ndarray:
    """Periodic (DFT-even) window of length n; raises a clear error for unknown names."""
    try:
        w = signal.get_window(window, n, fftbins=True)
    except (ValueError, TypeError) as exc:
        raise AnalysisInputError(
            f"window={window!r} is not a scipy.signal window name: {exc}") from exc
    return np.asarray(w, dtype=float)


@functools.lru_cache(maxsize=16)
def _cached_window(window_key, n: int) -> tuple[np.ndarray, float, float]:
    """(read-only window of length n, sum(w), sum(w**2)), cached by (window spec, n).

    A live pipeline asks for the same window at every update; scipy.signal recomputes it
    each time (``_general_cosine_impl``). The array is read-only so no caller can alter the
    cached copy.
    """
    w = _window_array(window_key, n)
    w.setflags(write=False)
    return w, float(w.sum()), float(np.sum(w ** 2))


def _window_and_sums(window_key, n: int) -> tuple[np.ndarray, float, float]:
    """:func:`_cached_window`, or the uncached window for an unhashable spec."""
    try:
        return _cached_window(window_key, n)
    except TypeError:   # unhashable window spec (e.g. a tuple holding a list)
        w = _window_array(window_key, n)
        return w, float(w.sum()), float(np.sum(w ** 2))


_KERNEL_N_REF = 512
"""Length of the reference window whose transform tabulates the kernel (bins do not depend
on N to O(1/N^2))."""


def _kernel_on_grid(window_key, step: int, d: np.ndarray) -> np.ndarray:
    """|W(d)| / W(0) at offsets ``d`` that are whole multiples of ``1 / step`` bins.

    One zero-padded FFT of the reference window (length N_ref * step) gives the transform at
    every multiple of 1/step bins; |W(-d)| = |W(d)| for a real window.
    """
    k = np.rint(np.abs(d) * step).astype(np.int64)
    return _kernel_spectrum(window_key, step)[k]


@functools.lru_cache(maxsize=8)
def _kernel_spectrum(window_key, step: int) -> np.ndarray:
    """|W| / W(0) of the reference window at every multiple of 1/step bins (read-only)."""
    w = _window_array(window_key, _KERNEL_N_REF)
    spec = np.abs(sfft.rfft(w, _KERNEL_N_REF * step)) / w.sum()
    spec.setflags(write=False)
    return spec


@functools.lru_cache(maxsize=32)
def _kernel_table(window_key) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Tabulate K(d), K(1-d)/K(1+d) for d in [-0.5, 0.5] (bins) for a named window.

    The kernel of a periodic window in bin units is, to O(1/N^2), independent of N; a
    512-point reference window is used, transformed by one zero-padded FFT (the grid is
    1/2000 bin; tests/analysis/test_analysis_speed_paths.py compares it with the direct sum).
    """
    d = _KERNEL_GRID
    step = _KERNEL_GRID_STEPS
    k0 = _kernel_on_grid(window_key, step, d)
    kl = _kernel_on_grid(window_key, step, 1.0 + d)   # neighbour at k-1 sees offset 1+d
    kr = _kernel_on_grid(window_key, step, 1.0 - d)   # neighbour at k+1 sees offset 1-d
    with np.errstate(divide="ignore"):
        log_ratio = np.log(np.maximum(kr, 1e-300)) - np.log(np.maximum(kl, 1e-300))
    return d, k0, log_ratio


@functools.lru_cache(maxsize=32)
def _kernel_slope(window_key) -> np.ndarray:
    """d(log ratio)/dd on the kernel grid (np.gradient of the cached table), read-only."""
    grid, _, log_ratio = _kernel_table(window_key)
    g = np.gradient(log_ratio, grid)
    g.setflags(write=False)
    return g


@functools.lru_cache(maxsize=32)
def _kernel_envelope(window_key) -> tuple[np.ndarray, np.ndarray, float]:
    """Leakage envelope E(d) = max_{d' >= d} K(d') on d in [0, 255] bins, and the main-lobe
    half-width (first null of K) in bins."""
    d = np.arange(0.0, 255.0, 0.05)
    k = _kernel_on_grid(window_key, 20, d)
    env = np.maximum.accumulate(k[::-1])[::-1]
    is_min = np.nonzero((k[1:-1] <= k[:-2]) & (k[1:-1] <= k[2:]))[0]
    half_width = float(d[is_min[0] + 1]) if is_min.size else 1.0
    return d, env, half_width


def _window_key(window):
    """Hashable form of a scipy window spec (str or tuple)."""
    if isinstance(window, (list, tuple)):
        return tuple(window)
    require(isinstance(window, str), f"window={window!r} must be a scipy.signal window name "
            "(e.g. 'hann', 'flattop', ('kaiser', 8.0))")
    return window


# --------------------------------------------------------------------------------------
# spectra
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class WhirlComponents(ResultMixin):
    """Forward/backward whirl radii of one orbit frequency from a full spectrum."""

    frequency: float          #: |f| of the line pair (Hz or order)
    forward_radius: float     #: amplitude at +f (same unit as x, y)
    backward_radius: float    #: amplitude at -f
    semi_major: float         #: forward + backward
    semi_minor: float         #: |forward - backward|
    direction: str            #: "forward", "backward" or "none" (both below the floor)


@dataclass(frozen=True)
class AmplitudeSpectrum(ResultMixin):
    """Averaged one-sided amplitude spectrum: a sine of amplitude A reads A at its peak."""

    frequencies: np.ndarray   #: bin centres (Hz, or orders for an order spectrum)
    amplitudes: np.ndarray    #: peak amplitude per bin (unit of the input)
    fs: float                 #: sample rate (Hz, or samples/revolution)
    resolution: float         #: bin spacing fs / segment_length
    segment_length: int       #: samples per segment
    n_segments: int           #: number of averaged segments
    overlap: float            #: segment overlap fraction
    window: str               #: window spec (repr)
    enbw_bins: float          #: equivalent noise bandwidth in bins
    axis_unit: str = "Hz"     #: "Hz" or "order"
    _window_key: object = field(default="hann", repr=False, compare=False)

    @property
    def onesided(self) -> bool:
        """True for a one-sided spectrum (real input)."""
        return True

    def peaks(self, **kwargs) -> SpectralPeaks:
        """Shortcut for :func:`find_peaks` (same keyword arguments)."""
        return find_peaks(self, **kwargs)

    def line_at(self, frequency: float, search_bins: int = 2) -> Peak:
        """Interpolated line nearest ``frequency``: the largest bin within ``search_bins``.

        Useful to read a known line (1X, a mesh frequency) even when it is below the peak
        threshold; ``snr_db`` tells whether it stands out of the floor.
        """
        require(search_bins >= 0, f"search_bins={search_bins} must be >= 0")
        f = np.asarray(self.frequencies)
        k0 = int(np.argmin(np.abs(f - frequency)))
        lo, hi = max(k0 - search_bins, 0), min(k0 + search_bins + 1, f.size)
        k = lo + int(np.argmax(self.amplitudes[lo:hi]))
        # the running-median floor is needed at bin k only (same number as _noise_floor[k])
        floor = np.zeros(f.size)
        floor[k] = _noise_floor_at(self, None, np.array([k]))[0]
        return _interpolate_peaks(self, np.array([k]), floor)[0]


@dataclass(frozen=True)
class FullSpectrum(AmplitudeSpectrum):
    """Two-sided amplitude spectrum of z = x + i y: +f forward whirl, -f backward whirl."""

    @property
    def onesided(self) -> bool:
        """False: frequencies run from -fs/2 to +fs/2."""
        return False

    def whirl(self, frequency: float, search_bins: int = 2, min_snr_db: float = 6.0
              ) -> WhirlComponents:
        """Forward and backward whirl radii of the orbit component at |frequency|."""
        require(frequency > 0, f"frequency={frequency} must be > 0 (use |f|)")
        fw = self.line_at(abs(frequency), search_bins)
        bw = self.line_at(-abs(frequency), search_bins)
        rf, rb = fw.amplitude, bw.amplitude
        if max(fw.snr_db, bw.snr_db) < min_snr_db:
            direction = "none"
        else:
            direction = "forward" if rf >= rb else "backward"
        return WhirlComponents(frequency=abs(frequency), forward_radius=rf, backward_radius=rb,
                               semi_major=rf + rb, semi_minor=abs(rf - rb), direction=direction)


def _segment_length(n: int, fs: float, segment_length: int | None, resolution: float | None) -> int:
    if segment_length is not None and resolution is not None:
        raise AnalysisInputError("give either segment_length or resolution, not both")
    if resolution is not None:
        require(resolution > 0, f"resolution={resolution} must be > 0 Hz")
        segment_length = int(np.ceil(fs / resolution))
    if segment_length is None:
        segment_length = n
    require(int(segment_length) == segment_length and segment_length >= 8,
            f"segment_length={segment_length} must be an integer >= 8 samples")
    if segment_length > n:
        raise InsufficientDataError(f"segment_length={segment_length} exceeds the {n} samples "
                                    "available (need more data or a coarser resolution)")
    return int(segment_length)


def _detrended_segments(z: np.ndarray, nseg: int, overlap: float, detrend: str) -> np.ndarray:
    """The overlapping length-``nseg`` segments of ``z``, detrended (a view if ``"none"``)."""
    step = max(1, int(round(nseg * (1.0 - overlap))))
    segs = sliding_window_view(z, nseg)[::step]
    if detrend == "constant":
        segs = segs - segs.mean(axis=1, keepdims=True)
    elif detrend == "linear":
        segs = signal.detrend(segs, axis=1, type="linear")
    return segs


def _welch(z: np.ndarray, fs: float, segment_length: int | None, resolution: float | None,
           overlap: float, window, detrend: str, onesided: bool):
    """Power-averaged |DFT|^2 / (sum w)^2 per bin plus segmentation facts."""
    require(fs > 0 and np.isfinite(fs), f"fs={fs} must be a finite sample rate > 0")
    require(0.0 <= overlap < 1.0, f"overlap={overlap} must be in [0, 1)")
    require(detrend in ("constant", "linear", "none"),
            f"detrend={detrend!r} must be 'constant', 'linear' or 'none'")
    require(z.ndim == 1, f"signal must be 1-D, got shape {z.shape}")
    require(np.all(np.isfinite(z)), "signal contains NaN or inf samples")
    n = z.size
    nseg = _segment_length(n, fs, segment_length, resolution)
    segs = _detrended_segments(z, nseg, overlap, detrend)
    key = _window_key(window)
    w, w_sum, w2_sum = _window_and_sums(key, nseg)
    if segs.flags.writeable and segs.flags.owndata:
        segs *= w           # the detrended copy is ours: window it in place
        tapered = segs
    else:
        tapered = segs * w
    if onesided:
        spec = sfft.rfft(tapered, axis=1)
    else:
        # the tapered copy is a temporary: transform it in place (same numbers, no new buffer)
        spec = sfft.fft(tapered, axis=1, overwrite_x=True)
    power = np.mean(np.abs(spec) ** 2, axis=0) / w_sum ** 2
    if not onesided:
        power = sfft.fftshift(power)   # shifting the averaged power = averaging the shifted
    enbw = nseg * w2_sum / w_sum ** 2
    return power, nseg, segs.shape[0], key, float(enbw)


def amplitude_spectrum(x: Sequence[float] | np.ndarray, fs: float, *,
                       segment_length: int | None = None, resolution: float | None = None,
                       overlap: float = 0.5, window="hann", detrend: str = "constant",
                       axis_unit: str = "Hz") -> AmplitudeSpectrum:
    """Welch-averaged one-sided amplitude spectrum of a real signal.

    Parameters
    ----------
    x : real samples, uniformly spaced at ``fs``.
    fs : sample rate in Hz (or samples per revolution for an order spectrum).
    segment_length / resolution : segment length in samples, or the bin spacing in Hz it
        implies (``ceil(fs/resolution)`` samples). Default: the whole record (one segment,
        finest resolution). Shorter segments average more (lower noise variance) at the
        cost of resolution; lines closer than ~2 bins (Hann) are not separated.
    overlap : fraction in [0, 1); 0.5 is standard for Hann.
    window : scipy.signal window spec; 'hann' (default) for general use, 'flattop' when raw
        bin heights must be amplitude-exact without interpolation.
    detrend : 'constant' (remove the mean per segment), 'linear' or 'none'.

    Returns an :class:`AmplitudeSpectrum`; a sine of amplitude A reads A at its
    interpolated peak (``find_peaks``) and within the window's scalloping loss at the raw
    bin (1.42 dB worst case for Hann).
    """
    z = np.asarray(x)
    require(not np.iscomplexobj(z), "x is complex: use full_spectrum(x.real, x.imag, fs)")
    require(axis_unit in ("Hz", "order"), f"axis_unit={axis_unit!r} must be 'Hz' or 'order'")
    power, nseg, nseg_count, key, enbw = _welch(z.astype(float), fs, segment_length, resolution,
                                                overlap, window, detrend, onesided=True)
    amp = np.sqrt(power)
    amp[1:] *= 2.0
    if nseg % 2 == 0:
        amp[-1] /= 2.0   # Nyquist bin is not doubled
    freqs = sfft.rfftfreq(nseg, d=1.0 / fs)
    return AmplitudeSpectrum(frequencies=freqs, amplitudes=amp, fs=float(fs),
                             resolution=float(fs) / nseg, segment_length=nseg,
                             n_segments=nseg_count, overlap=float(overlap), window=repr(key),
                             enbw_bins=enbw, axis_unit=axis_unit, _window_key=key)


def full_spectrum(x: Sequence[float] | np.ndarray, y: Sequence[float] | np.ndarray, fs: float, *,
                  segment_length: int | None = None, resolution: float | None = None,
                  overlap: float = 0.5, window="hann", detrend: str = "constant",
                  axis_unit: str = "Hz") -> FullSpectrum:
    """Full (two-sided) amplitude spectrum of the orbit z = x + i y of an x-y probe pair.

    ``x`` and ``y`` are the two probe signals (same unit, y leading x by 90 degrees in the
    sense of rotation, i.e. a forward-whirling orbit turns from +x towards +y). Positive
    frequencies are forward whirl, negative ones backward whirl, and each line height is
    the radius of that circular whirl component. Knobs as in :func:`amplitude_spectrum`.
    """
    xa, ya = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    require(xa.shape == ya.shape,
            f"x and y must have the same shape, got {xa.shape} and {ya.shape}")
    require(axis_unit in ("Hz", "order"), f"axis_unit={axis_unit!r} must be 'Hz' or 'order'")
    power, nseg, nseg_count, key, enbw = _welch(xa + 1j * ya, fs, segment_length, resolution,
                                                overlap, window, detrend, onesided=False)
    freqs = sfft.fftshift(sfft.fftfreq(nseg, d=1.0 / fs))
    return FullSpectrum(frequencies=freqs, amplitudes=np.sqrt(power), fs=float(fs),
                        resolution=float(fs) / nseg, segment_length=nseg, n_segments=nseg_count,
                        overlap=float(overlap), window=repr(key), enbw_bins=enbw,
                        axis_unit=axis_unit, _window_key=key)


# --------------------------------------------------------------------------------------
# peaks
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Peak(ResultMixin):
    """One spectral line: interpolated frequency and amplitude with 1-sigma uncertainties."""

    frequency: float              #: interpolated line frequency (negative = backward whirl)
    amplitude: float              #: scalloping-corrected line amplitude
    frequency_uncertainty: float  #: 1-sigma (noise) plus 0.01-bin interpolation-bias floor
    amplitude_uncertainty: float  #: 1-sigma (noise) plus 0.2 % scaling floor
    snr_db: float                 #: 20 log10(amplitude / local noise-floor amplitude)
    noise_floor: float            #: local noise-floor amplitude at the line
    bin_index: int                #: index of the local-maximum bin


@dataclass(frozen=True)
class SpectralPeaks(ResultMixin):
    """Significant lines of a spectrum, strongest first, with the thresholds used."""

    peaks: tuple[Peak, ...]
    resolution: float             #: bin spacing of the spectrum
    axis_unit: str                #: "Hz" or "order"
    onesided: bool                #: False for a full (whirl) spectrum
    n_segments: int               #: averages behind the spectrum
    min_snr_db: float             #: threshold relative to the local floor
    detection_threshold_db: float  #: effective threshold incl. the false-alarm criterion
    dynamic_range_db: float       #: lines below max - this are ignored
    median_noise_floor: float     #: median noise-floor amplitude over the band

    @property
    def frequencies(self) -> np.ndarray:
        """Peak frequencies, strongest first."""
        return np.array([p.frequency for p in self.peaks])

    @property
    def amplitudes(self) -> np.ndarray:
        """Peak amplitudes, strongest first."""
        return np.array([p.amplitude for p in self.peaks])

    def __len__(self) -> int:
        return len(self.peaks)

    def nearest(self, frequency: float) -> Peak | None:
        """The detected peak closest to ``frequency`` (None if there are no peaks)."""
        if not self.peaks:
            return None
        return min(self.peaks, key=lambda p: abs(p.frequency - frequency))


@functools.lru_cache(maxsize=64)
def _chi2_median(dof: float) -> float:
    """stats.chi2.median(dof), cached (the same dof at every update of a pipeline)."""
    return stats.chi2.median(dof)


@functools.lru_cache(maxsize=64)
def _chi2_mean_over_median(dof: float) -> float:
    return dof / _chi2_median(dof)


@functools.lru_cache(maxsize=256)
def _chi2_isf(q: float, dof: float) -> float:
    """stats.chi2.isf(q, dof), cached (find_peaks asks for the same one at every update)."""
    return stats.chi2.isf(q, dof)


def _floor_size(n: int, floor_bins: int | None) -> int:
    if floor_bins is None:
        floor_bins = int(min(max(33, n // 16), 257))
    return max(3, min(int(floor_bins), n))


def _noise_floor(spec: AmplitudeSpectrum, floor_bins: int | None) -> np.ndarray:
    """Local noise-floor amplitude per bin: bias-corrected running median of the power."""
    n = spec.amplitudes.size
    floor_bins = _floor_size(n, floor_bins)
    power = spec.amplitudes ** 2
    med = ndimage.median_filter(power, size=floor_bins, mode="reflect")
    dof = 2.0 * spec.n_segments
    return np.sqrt(med * _chi2_mean_over_median(dof))


def _noise_floor_at(spec: AmplitudeSpectrum, floor_bins: int | None, ks: np.ndarray
                    ) -> np.ndarray:
    """:func:`_noise_floor` at the bins ``ks`` only (the same numbers, O(len(ks) floor_bins)).

    Same window as ``ndimage.median_filter(size=s, mode="reflect")``: bins
    ``k - s//2 .. k - s//2 + s - 1``, mirrored about the edges (``d c b a | a b c d``), and the
    same order statistic (rank ``s//2`` of the sorted window, the upper median for even s).
    """
    amp = spec.amplitudes
    n = amp.size
    s = _floor_size(n, floor_bins)
    ks = np.asarray(ks, dtype=np.intp)
    j = ks[:, None] - s // 2 + np.arange(s)[None, :]
    j = np.mod(j, 2 * n)                  # reflect: period 2n, mirrored second half
    j = np.where(j >= n, 2 * n - 1 - j, j)
    win = amp[j] ** 2
    med = np.partition(win, s // 2, axis=1)[:, s // 2]
    dof = 2.0 * spec.n_segments
    return np.sqrt(med * _chi2_mean_over_median(dof))


def _interp_offsets(a: np.ndarray, b: np.ndarray, c: np.ndarray, window_key
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Vectorised sub-bin offset d, kernel gain K(d) and d(log ratio)/dd from bins k-1, k, k+1."""
    grid, k0, log_ratio = _kernel_table(window_key)
    tiny = 1e-300
    lr = np.log(np.maximum(c, tiny)) - np.log(np.maximum(a, tiny))
    d = np.interp(lr, log_ratio, grid)
    slope = np.interp(d, grid, _kernel_slope(window_key))
    kd = np.interp(d, grid, k0)
    return d, kd, slope


def _interpolate_peaks(spec: AmplitudeSpectrum, ks: np.ndarray, floor: np.ndarray) -> list[Peak]:
    """Sub-bin frequency and scalloping-corrected amplitude of local maxima ``ks``."""
    amp = spec.amplitudes
    n = amp.size
    ks = np.asarray(ks, dtype=int)
    if ks.size == 0:
        return []
    tiny = 1e-300
    inner = (ks > 0) & (ks < n - 1)
    b = amp[ks]
    a = np.where(inner, amp[np.clip(ks - 1, 0, n - 1)], b)
    c = np.where(inner, amp[np.clip(ks + 1, 0, n - 1)], b)
    d, kd, slope = _interp_offsets(a, b, c, spec._window_key)
    d = np.where(inner, d, 0.0)
    kd = np.where(inner, kd, 1.0)
    a_line = b / kd
    fl = floor[ks]
    m = np.sqrt(max(spec.n_segments, 1))
    # complex noise of rms nu on a bin of magnitude s gives sd(log|X|) ~ nu / (sqrt(2) s)
    s_la = fl / (np.sqrt(2.0) * np.maximum(a, tiny) * m)
    s_lc = fl / (np.sqrt(2.0) * np.maximum(c, tiny) * m)
    sd_d = np.where(inner & (slope > 0), np.minimum(np.hypot(s_la, s_lc) / np.maximum(slope, tiny),
                                                    0.5), 0.5)
    df = spec.resolution
    f_unc = df * np.hypot(sd_d, 0.01)
    a_unc = np.hypot(fl / (np.sqrt(2.0) * m * kd), 0.002 * a_line)
    freq = spec.frequencies[ks] + d * df
    snr = 20.0 * np.log10(np.maximum(a_line, tiny) / np.maximum(fl, tiny))
    return [Peak(frequency=float(freq[i]), amplitude=float(a_line[i]),
                 frequency_uncertainty=float(f_unc[i]), amplitude_uncertainty=float(a_unc[i]),
                 snr_db=float(snr[i]), noise_floor=float(fl[i]), bin_index=int(ks[i]))
            for i in range(ks.size)]


def _lines_of(peaks, resolution: float | None = None
              ) -> tuple[np.ndarray, np.ndarray, np.ndarray, float, bool]:
    """(frequencies, amplitudes, frequency 1-sigma, resolution, onesided) of a peak list.

    Accepts :class:`SpectralPeaks` or a plain sequence of frequencies (then ``resolution``
    is required, amplitudes are NaN and the uncertainties 0).
    """
    if isinstance(peaks, SpectralPeaks):
        f = np.array([p.frequency for p in peaks.peaks], dtype=float)
        a = np.array([p.amplitude for p in peaks.peaks], dtype=float)
        u = np.array([p.frequency_uncertainty for p in peaks.peaks], dtype=float)
        return f, a, u, float(resolution if resolution is not None else peaks.resolution), \
            peaks.onesided
    f = np.atleast_1d(np.asarray(peaks, dtype=float))
    require(f.ndim == 1, "peaks must be SpectralPeaks or a 1-D sequence of frequencies")
    if resolution is None or not resolution > 0:
        raise AnalysisInputError(
            "resolution (bin spacing, > 0) is required when peaks is a plain frequency list")
    return f, np.full(f.shape, np.nan), np.zeros(f.shape), float(resolution), bool(np.all(f >= 0))


def find_peaks(spectrum: AmplitudeSpectrum, *, min_snr_db: float = 10.0,
               false_alarm: float = 1e-3, dynamic_range_db: float = 100.0,
               max_peaks: int = 64, fmin: float | None = None, fmax: float | None = None,
               min_amplitude: float = 0.0, floor_bins: int | None = None) -> SpectralPeaks:
    """Significant spectral lines with sub-bin interpolation, strongest first.

    A bin is a line when it is a local maximum and exceeds the local noise floor by both
    ``min_snr_db`` (amplitude dB) and the false-alarm threshold: with ``K`` averaged
    segments the noise power per bin is ~ chi2(2K)/(2K) times its mean, so the threshold
    is chosen such that pure noise crosses it with probability ``false_alarm`` anywhere
    in the band (Bonferroni over bins). The floor is a running median of the power over
    ``floor_bins`` bins (default n/16 clipped to [33, 257]), scaled from median to mean;
    it follows coloured noise and is not lifted by a few lines.

    A local maximum lower than twice (6 dB) the window's leakage envelope of a stronger
    accepted line at that distance is a sidelobe and is dropped; the bins inside the main
    lobe around DC are excluded (the mean removal leaves a notch there).
    ``dynamic_range_db`` ignores everything more than that below the strongest line (the
    noise-free floor of float64 leakage), ``min_amplitude`` is an absolute floor in the
    signal unit, ``fmin``/``fmax`` restrict the band (for a full spectrum they apply to
    the signed frequency). Each :class:`Peak` carries its interpolated frequency and
    amplitude (see module docstring) and 1-sigma uncertainties.
    """
    require(isinstance(spectrum, AmplitudeSpectrum), "spectrum must come from "
            "amplitude_spectrum/full_spectrum")
    require(0 < false_alarm < 1, f"false_alarm={false_alarm} must be in (0, 1)")
    require(max_peaks >= 1, f"max_peaks={max_peaks} must be >= 1")
    require(dynamic_range_db > 0, f"dynamic_range_db={dynamic_range_db} must be > 0")
    amp = spectrum.amplitudes
    f = spectrum.frequencies
    n = amp.size
    floor = _noise_floor(spectrum, floor_bins)
    dof = 2.0 * spectrum.n_segments
    band = np.ones(n, dtype=bool)
    if fmin is not None:
        band &= f >= fmin
    if fmax is not None:
        band &= f <= fmax
    d_env, env, half_width = _kernel_envelope(spectrum._window_key)
    # the mean removal leaves a kernel-shaped notch at DC: no line inside its main lobe
    band &= np.abs(f) >= np.ceil(half_width) * spectrum.resolution - 1e-12 * spectrum.resolution
    n_band = max(int(band.sum()), 1)
    fa_ratio = _chi2_isf(false_alarm / n_band, dof) / dof   # power ratio
    thr_db = max(min_snr_db, 10.0 * np.log10(fa_ratio))
    thr = floor * 10.0 ** (thr_db / 20.0)
    amax = float(amp[band].max()) if band.any() else 0.0
    abs_thr = max(min_amplitude, amax * 10.0 ** (-dynamic_range_db / 20.0))
    left = np.concatenate(([-np.inf], amp[:-1]))
    right = np.concatenate((amp[1:], [-np.inf]))
    is_max = (amp >= left) & (amp > right)
    cand = np.nonzero(is_max & band & (amp > thr) & (amp > abs_thr))[0]
    cand = cand[np.argsort(amp[cand])[::-1]]
    # reject local maxima that are sidelobes of stronger accepted lines (6 dB margin)
    kept: list[int] = []
    for k in cand:
        if kept:
            offs = np.abs(k - np.asarray(kept, dtype=float))
            leak = np.max(amp[kept] * np.interp(offs, d_env, env))
            if amp[k] < 2.0 * leak:
                continue
        kept.append(int(k))
        if len(kept) >= 2 * max_peaks:  # raw bins rank lines only to within the scalloping loss
            break
    peaks = _interpolate_peaks(spectrum, np.asarray(kept, dtype=int), floor)
    peaks.sort(key=lambda p: -p.amplitude)
    del peaks[max_peaks:]  # the strongest by corrected amplitude
    return SpectralPeaks(peaks=tuple(peaks), resolution=spectrum.resolution,
                         axis_unit=spectrum.axis_unit, onesided=spectrum.onesided,
                         n_segments=spectrum.n_segments, min_snr_db=float(min_snr_db),
                         detection_threshold_db=float(thr_db),
                         dynamic_range_db=float(dynamic_range_db),
                         median_noise_floor=float(np.median(floor[band])) if band.any() else 0.0)

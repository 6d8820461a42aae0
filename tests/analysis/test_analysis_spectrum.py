"""Amplitude/full spectra, peak interpolation, order labels, waterfall and order tracking."""

from __future__ import annotations

import json

import numpy as np
import pytest

from rotor_twin.analysis import (
    AnalysisInputError,
    InsufficientDataError,
    amplitude_spectrum,
    find_peaks,
    full_spectrum,
    label_orders,
    order_spectrum,
    shaft_speed,
    shaft_speed_from_pulses,
    waterfall,
)

FS = 1000.0
T = np.arange(20000) / FS
LINES = [(50.37, 1.0, 0.3), (123.81, 0.2, 1.1), (7.77, 0.05, 2.0), (301.13, 0.5, -0.4)]


def _sines(lines=LINES, t=T):
    return sum(a * np.cos(2 * np.pi * f * t + ph) for f, a, ph in lines)


def _match(peaks, f):
    p = peaks.nearest(f)
    assert p is not None
    return p


@pytest.mark.parametrize("window", ["hann", "flattop", "blackmanharris", ("kaiser", 10.0)])
def test_sum_of_sines_noiseless(window):
    spec = amplitude_spectrum(_sines(), FS, segment_length=4096, window=window)
    peaks = find_peaks(spec)
    assert len(peaks) == len(LINES)          # no sidelobe or DC artefacts
    df = spec.resolution
    for f, a, _ in LINES:
        p = _match(peaks, f)
        assert abs(p.frequency - f) < 0.02 * df
        assert abs(p.amplitude - a) < 0.005 * a
        assert abs(p.frequency - f) <= 3 * p.frequency_uncertainty


def test_sum_of_sines_with_noise_welch():
    rng = np.random.default_rng(12345)
    x = _sines() + 0.05 * rng.standard_normal(T.size)
    spec = amplitude_spectrum(x, FS, segment_length=4096, overlap=0.5)
    assert spec.n_segments == 8
    peaks = find_peaks(spec)
    assert len(peaks) == len(LINES)
    df = spec.resolution
    for f, a, _ in LINES:
        p = _match(peaks, f)
        assert abs(p.frequency - f) < 0.1 * df
        assert abs(p.frequency - f) <= 4 * p.frequency_uncertainty
        assert abs(p.amplitude - a) < 0.02 * a
        assert abs(p.amplitude - a) <= 4 * p.amplitude_uncertainty
    # white noise sigma^2 -> amplitude-spectrum floor 2 sigma sqrt(ENBW/N) per bin
    expected_floor = 2 * 0.05 * np.sqrt(spec.enbw_bins / spec.segment_length)
    assert peaks.median_noise_floor == pytest.approx(expected_floor, rel=0.15)


def test_raw_bin_reads_amplitude_on_bin():
    f = 64 * FS / 4096                       # exactly on a bin
    spec = amplitude_spectrum(0.7 * np.sin(2 * np.pi * f * T[:4096]), FS, window="hann")
    k = int(np.argmax(spec.amplitudes))
    assert spec.frequencies[k] == pytest.approx(f)
    assert spec.amplitudes[k] == pytest.approx(0.7, rel=1e-9)


def test_pure_noise_gives_no_lines():
    rng = np.random.default_rng(7)
    spec = amplitude_spectrum(rng.standard_normal(T.size), FS, segment_length=2048)
    assert len(find_peaks(spec, false_alarm=1e-3)) == 0
    # ... while a modest line 10x the per-bin noise amplitude is found
    x = rng.standard_normal(T.size) + 0.2 * np.cos(2 * np.pi * 77.7 * T)
    peaks = find_peaks(amplitude_spectrum(x, FS, segment_length=2048))
    assert len(peaks) == 1 and abs(peaks.peaks[0].frequency - 77.7) < 0.1


def test_full_spectrum_separates_forward_and_backward_whirl():
    f = 10.3
    z = 3.0 * np.exp(2j * np.pi * f * T) + 1.0 * np.exp(-2j * np.pi * 2 * f * T + 0.5j)
    rng = np.random.default_rng(3)
    x = z.real + 0.01 * rng.standard_normal(T.size)
    y = z.imag + 0.01 * rng.standard_normal(T.size)
    spec = full_spectrum(x, y, FS, segment_length=4096)
    peaks = find_peaks(spec)
    assert len(peaks) == 2
    fwd, bwd = peaks.peaks
    assert fwd.frequency == pytest.approx(f, abs=0.05 * spec.resolution)
    assert fwd.amplitude == pytest.approx(3.0, rel=0.01)
    assert bwd.frequency == pytest.approx(-2 * f, abs=0.05 * spec.resolution)
    assert bwd.amplitude == pytest.approx(1.0, rel=0.01)
    w1, w2 = spec.whirl(f), spec.whirl(2 * f)
    assert w1.direction == "forward" and w1.forward_radius == pytest.approx(3.0, rel=0.01)
    assert w1.backward_radius < 0.01
    assert w2.direction == "backward" and w2.backward_radius == pytest.approx(1.0, rel=0.01)


def test_full_spectrum_of_ellipse():
    f, a, b = 25.0, 2.0, 0.5                       # x = a cos, y = b sin: forward ellipse
    x, y = a * np.cos(2 * np.pi * f * T), b * np.sin(2 * np.pi * f * T)
    w = full_spectrum(x, y, FS, segment_length=4000).whirl(f)
    assert w.forward_radius == pytest.approx((a + b) / 2, rel=1e-3)
    assert w.backward_radius == pytest.approx((a - b) / 2, rel=1e-3)
    assert w.semi_major == pytest.approx(a, rel=1e-3) and w.semi_minor == pytest.approx(b, rel=1e-3)
    assert full_spectrum(x, -y, FS, segment_length=4000).whirl(f).direction == "backward"


def test_order_labels_from_keyphasor_angle():
    fs = 2000.0
    t = np.arange(40000) / fs
    f0 = 24.7
    angle = 2 * np.pi * f0 * t + 0.01 * np.sin(2 * np.pi * 0.5 * t)   # torsional wobble
    x = (np.cos(angle) + 0.3 * np.cos(2 * angle + 1) + 0.2 * np.cos(0.5 * angle)
         + 0.1 * np.cos(2 * np.pi * 0.43 * f0 * t))
    sp = shaft_speed(t, angle)
    assert sp.mean_hz == pytest.approx(f0, rel=1e-6)
    assert 0 < sp.uncertainty_hz < 0.01
    peaks = find_peaks(amplitude_spectrum(x, fs, segment_length=8192))
    labels = label_orders(peaks, sp)

    def got(f):
        return min(labels.entries, key=lambda e: abs(e.frequency - f)).label

    assert len(labels.entries) == 4
    assert got(f0) == "1X"
    assert got(2 * f0) == "2X"
    assert got(0.5 * f0) == "1/2X"
    assert got(0.43 * f0) == "0.43X"
    # two shafts: the same lines as orders of a second shaft at ratio 19/41
    two = label_orders(peaks, {"in": sp, "out": f0 * 19 / 41})
    assert two.labels("in") == labels.labels("shaft")
    assert len(two.by_shaft("out")) == len(peaks)
    # pulses give the same speed
    pulses = np.interp(2 * np.pi * np.arange(1, 400), angle, t)
    assert shaft_speed_from_pulses(pulses).mean_hz == pytest.approx(f0, rel=1e-4)


def test_backward_order_label_in_full_spectrum():
    fs, f0 = 1000.0, 20.0
    t = np.arange(8000) / fs
    z = np.exp(2j * np.pi * f0 * t) + 0.4 * np.exp(-2j * np.pi * f0 * t)
    peaks = find_peaks(full_spectrum(z.real, z.imag, fs))
    assert sorted(label_orders(peaks, f0).labels("shaft")) == ["-1X", "1X"]


def test_waterfall_tracks_1x_during_ramp_and_order_spectrum():
    fs = 2000.0
    t = np.arange(40000) / fs
    speed = 5.0 + 2.0 * t                                     # 5 -> 45 Hz in 20 s
    angle = 2 * np.pi * np.cumsum(speed) / fs
    x = np.cos(angle) + 0.5 * np.cos(3 * angle) + 0.2 * np.cos(2 * np.pi * 60.0 * t)
    wf = waterfall(t, x, segment_length=1024, angle=angle)
    assert wf.amplitudes.shape == (wf.times.size, 513)
    assert np.all(np.diff(wf.speeds) > 0)
    assert wf.speeds[0] == pytest.approx(5.0 + 2.0 * wf.times[0], abs=0.01)
    tr = wf.track(1.0)
    assert np.max(np.abs(tr.frequencies - tr.speeds)) < 0.05 * wf.resolution
    assert np.all(np.abs(tr.amplitudes - 1.0) < 0.02)
    # the 1X ridge really is the maximum of each slice below the 60 Hz tone's band
    ridge = wf.frequencies[np.argmax(wf.amplitudes, axis=1)]
    assert np.all(np.abs(ridge - wf.speeds) <= wf.resolution)
    # angle-domain resampling: orders stay sharp, the fixed 60 Hz tone smears out
    osp = order_spectrum(t, x, angle, samples_per_rev=32)
    peaks = find_peaks(osp)
    assert osp.axis_unit == "order"
    assert peaks.peaks[0].frequency == pytest.approx(1.0, abs=1e-3)
    assert peaks.peaks[0].amplitude == pytest.approx(1.0, rel=0.01)
    assert peaks.peaks[1].frequency == pytest.approx(3.0, abs=1e-3)
    assert peaks.peaks[1].amplitude == pytest.approx(0.5, rel=0.01)
    assert all(p.amplitude < 0.05 for p in peaks.peaks[2:])


def test_bad_input_errors_name_the_parameter():
    with pytest.raises(AnalysisInputError, match="fs"):
        amplitude_spectrum(np.ones(100), fs=0.0)
    with pytest.raises(AnalysisInputError, match="overlap"):
        amplitude_spectrum(np.ones(100), 1.0, overlap=1.0)
    with pytest.raises(AnalysisInputError, match="window"):
        amplitude_spectrum(np.ones(100), 1.0, window="no-such-window")
    with pytest.raises(InsufficientDataError, match="segment_length"):
        amplitude_spectrum(np.ones(100), 1.0, segment_length=200)
    with pytest.raises(AnalysisInputError, match="complex"):
        amplitude_spectrum(np.ones(100, dtype=complex), 1.0)
    with pytest.raises(AnalysisInputError, match="NaN"):
        amplitude_spectrum(np.array([1.0, np.nan] * 50), 1.0)
    with pytest.raises(AnalysisInputError, match="shaft speed"):
        label_orders([1.0], {"a": -1.0}, resolution=0.1)


def test_results_are_json_safe_and_deterministic():
    x = _sines()
    a = find_peaks(amplitude_spectrum(x, FS, segment_length=4096)).to_dict()
    b = find_peaks(amplitude_spectrum(x, FS, segment_length=4096)).to_dict()
    assert json.dumps(a, allow_nan=False) == json.dumps(b, allow_nan=False)
    json.dumps(amplitude_spectrum(x, FS, segment_length=256).to_dict(), allow_nan=False)


def test_max_peaks_keeps_the_strongest_lines_after_scalloping_correction():
    """A line between two bins reads up to 1.4 dB low at its raw bin: it must still outrank a
    slightly weaker line that happens to sit on a bin when max_peaks cuts the list."""
    from rotor_twin.analysis import amplitude_spectrum, find_peaks

    fs, n = 1000.0, 4000  # 0.25 Hz bins
    t = np.arange(n) / fs
    x = 1.00 * np.sin(2 * np.pi * 100.125 * t) + 0.92 * np.sin(2 * np.pi * 200.0 * t)
    spec = amplitude_spectrum(x, fs)
    top = find_peaks(spec, max_peaks=1).peaks
    assert len(top) == 1 and abs(top[0].frequency - 100.125) < 0.01
    assert abs(top[0].amplitude - 1.0) < 0.01

"""Fast paths of the spectrum / Poincare / 0-1 / ring-buffer code against their oracles.

Every faster exact replacement (cached windows, in-place FFTs, a point-wise running median, a
compiled residue-class spread, a compiled variance, slice copies in the ring buffer) is
compared here with an oracle of tests/oracles/analysis.py (the original algorithm, or an
exactly rounded sum) on periodic, period-n, quasi-periodic and chaotic inputs: the numbers
agree to ~1e-12 (in practice bit for bit) and the derived decisions (peaks, classifications)
are the same.
"""

from __future__ import annotations

import dataclasses
import functools

import numpy as np
import pytest

import systems
from oracles.analysis import (
    explained_reference,
    group_spread_sequential,
    kc_reference,
    kernel_dtft,
    label_combinations_reference,
    reference_scale_exact,
    ring_buffer_last_reference,
    shaft_speed_numpy,
    welch_reference,
)
from rotor_twin.analysis import (
    amplitude_spectrum,
    classify_section,
    find_peaks,
    full_spectrum,
    stroboscopic_section,
)
from rotor_twin.analysis import poincare as P
from rotor_twin.analysis import spectrum as S

RTOL = 1e-12
TP = 2 * np.pi
FS = 1000.0


# --------------------------------------------------------------------------------------
# representative signals
# --------------------------------------------------------------------------------------
@functools.cache
def _signals() -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """(x, y) probe-like pairs: periodic, period-2, quasi-periodic, chaotic, noisy."""
    t = np.arange(16000) / FS
    rng = np.random.default_rng(2024)
    f1 = 37.3
    out = {
        "periodic": (np.cos(TP * f1 * t) + 0.2 * np.cos(TP * 3 * f1 * t + 0.4),
                     np.sin(TP * f1 * t) - 0.1 * np.sin(TP * 3 * f1 * t)),
        "period2": (np.cos(TP * f1 * t) + 0.3 * np.cos(TP * f1 / 2 * t + 0.3),
                    np.sin(TP * f1 * t) + 0.3 * np.sin(TP * f1 / 2 * t + 0.3)),
        "quasi": (np.cos(TP * f1 * t) + 0.4 * np.cos(TP * f1 * (np.sqrt(2) - 1) * t),
                  0.7 * np.sin(TP * f1 * t) - 0.4 * np.sin(TP * f1 * (np.sqrt(2) - 1) * t)),
    }
    lor = systems.lorenz_rk4(t.size, dt=0.005)
    out["chaotic"] = (lor[:, 0], lor[:, 1])
    x, y = out["periodic"]
    out["noisy"] = (x + 0.3 * rng.standard_normal(t.size), y + 0.3 * rng.standard_normal(t.size))
    return out


SIGNALS = ["periodic", "period2", "quasi", "chaotic", "noisy"]


# --------------------------------------------------------------------------------------
# spectrum: cached window, in-place FFT, shifted average
# --------------------------------------------------------------------------------------
@pytest.mark.parametrize("kind", SIGNALS)
@pytest.mark.parametrize("window,detrend,overlap,seg", [
    ("hann", "constant", 0.5, 4000), ("flattop", "linear", 0.25, 3000),
    (("kaiser", 8.0), "none", 0.0, 16000), ("blackmanharris", "constant", 0.75, 1024)])
def test_welch_matches_reference(kind, window, detrend, overlap, seg):
    x, y = _signals()[kind]
    for z, onesided in ((x, True), (x + 1j * y, False)):
        new = S._welch(z, FS, seg, None, overlap, window, detrend, onesided)
        ref = welch_reference(z, FS, seg, None, overlap, window, detrend, onesided)
        np.testing.assert_allclose(new[0], ref[0], rtol=RTOL, atol=0)
        assert new[1:4] == ref[1:4]
        assert new[4] == pytest.approx(ref[4], rel=RTOL)
    # the cached window is read-only and the input is left untouched
    w, _, _ = S._cached_window(S._window_key(window), seg)
    assert not w.flags.writeable
    assert np.array_equal(x, _signals()[kind][0])


@pytest.mark.parametrize("n,floor_bins", [(1, None), (2, None), (5, 4), (33, 3), (200, None),
                                          (200, 34), (1025, 257), (1025, 256), (300, 300),
                                          (10001, None)])
def test_pointwise_noise_floor_matches_median_filter(n, floor_bins):
    rng = np.random.default_rng(n)
    base = S.amplitude_spectrum(rng.standard_normal(64), FS, segment_length=16)
    spec = dataclasses.replace(base, amplitudes=rng.chisquare(2, n) ** 0.5)
    full = S._noise_floor(spec, floor_bins)
    ks = np.arange(spec.amplitudes.size)
    np.testing.assert_array_equal(S._noise_floor_at(spec, floor_bins, ks), full)


@pytest.mark.parametrize("kind", SIGNALS)
def test_line_at_and_whirl_match_full_floor(kind):
    x, y = _signals()[kind]
    fs2 = full_spectrum(x, y, FS, segment_length=4000)
    floor = S._noise_floor(fs2, None)
    for f in (37.3, -37.3, 18.65, -111.9, 15.45, 250.0):
        new = fs2.line_at(f)
        f_axis = np.asarray(fs2.frequencies)
        k0 = int(np.argmin(np.abs(f_axis - f)))
        lo, hi = max(k0 - 2, 0), min(k0 + 3, f_axis.size)
        k = lo + int(np.argmax(fs2.amplitudes[lo:hi]))
        ref = S._interpolate_peaks(fs2, np.array([k]), floor)[0]
        assert new == ref
    wh = fs2.whirl(37.3)
    assert wh.direction in ("forward", "backward", "none")


@pytest.mark.parametrize("kind", SIGNALS)
def test_find_peaks_unchanged_by_the_caches(kind):
    x, _ = _signals()[kind]
    spec = amplitude_spectrum(x, FS, segment_length=4000)
    peaks = find_peaks(spec)
    S._chi2_isf.cache_clear()
    S._chi2_mean_over_median.cache_clear()
    S._cached_window.cache_clear()
    again = find_peaks(amplitude_spectrum(x, FS, segment_length=4000))
    assert peaks == again
    # the reference spectrum gives the same lines
    power, nseg, nsegs, key, enbw = welch_reference(x, FS, 4000, None, 0.5, "hann",
                                                    "constant", True)
    amp = np.sqrt(power)
    amp[1:] *= 2.0
    amp[-1] /= 2.0
    ref_spec = dataclasses.replace(spec, amplitudes=amp, enbw_bins=enbw)
    ref = find_peaks(ref_spec)
    np.testing.assert_allclose(peaks.frequencies, ref.frequencies, rtol=RTOL)
    np.testing.assert_allclose(peaks.amplitudes, ref.amplitudes, rtol=RTOL)
    assert [p.bin_index for p in peaks.peaks] == [p.bin_index for p in ref.peaks]
    if kind != "chaotic":
        assert len(peaks) >= 1


# --------------------------------------------------------------------------------------
# Poincare: compiled variance and residue-class spreads
# --------------------------------------------------------------------------------------
def _section_inputs() -> dict[str, tuple[np.ndarray, np.ndarray]]:
    t = np.arange(0, 300 * TP, TP / 32)
    w = np.sqrt(2.0) - 1.0
    ueda = systems.duffing_rk4(t.size, TP / 32, delta=0.05, alpha=0.0, beta=1.0, gamma=7.5,
                               omega=1.0, y0=(3.0, 0.0), t_transient=100 * TP)
    noise = 0.02 * np.random.default_rng(5).standard_normal((t.size, 2))
    d = np.exp(-0.0004 * t)
    return {
        "p1": (t, np.column_stack([np.cos(t) + 0.3 * np.sin(3 * t),
                                   -np.sin(t) + 0.9 * np.cos(3 * t)])),
        "p3": (t, np.column_stack([np.cos(t) + 0.4 * np.cos(t / 3 + 0.3),
                                   -np.sin(t) - 0.4 / 3 * np.sin(t / 3 + 0.3)]) + noise),
        "qp": (t, np.column_stack([np.cos(t) + 0.4 * np.cos(w * t),
                                   -np.sin(t) - 0.4 * w * np.sin(w * t)])),
        "small_torus": (t, np.column_stack([np.cos(t) + 0.05 * np.cos(w * t),
                                            -np.sin(t) - 0.05 * w * np.sin(w * t)])),
        "spiral": (t, np.column_stack([d * np.cos(w * t), -d * w * np.sin(w * t)])),
        "chaotic": (t, ueda),
    }


SECTIONS = ["p1", "p3", "qp", "small_torus", "spiral", "chaotic"]


@pytest.mark.parametrize("layout", ["C", "F", "strided", "one_column", "four_columns"])
def test_reference_scale_matches_exact_sums(layout):
    t, x = _section_inputs()["chaotic"]
    wide = np.column_stack([t, x, x[:, ::-1] * 3.0, t])
    arr = {"C": np.ascontiguousarray(x), "F": np.asfortranarray(x), "strided": wide[:, 1:3],
           "one_column": x[:, :1], "four_columns": wide[:, 1:5]}[layout]
    assert P._reference_scale(arr) == pytest.approx(reference_scale_exact(arr), rel=RTOL)


@pytest.mark.parametrize("kind", SECTIONS)
@pytest.mark.parametrize("method", ["cubic", "linear"])
def test_group_spreads_match_the_row_by_row_oracle(kind, method):
    t, x = _section_inputs()[kind]
    sec = stroboscopic_section(t, x, excitation_period=TP, method=method)
    pts = sec.points
    for p in (pts, pts[pts.shape[0] // 2:], pts[:, :1], np.column_stack([pts, 2.0 * pts[:, ::-1]]),
              np.column_stack([pts] * 4)):          # d = 2, 2, 1, 4, 8 (numpy order path)
        n_max = min(16, p.shape[0] // 5)
        ref = np.array([group_spread_sequential(p, n) for n in range(1, n_max + 1)])
        np.testing.assert_allclose(P._group_spreads(p, n_max), ref, rtol=RTOL, atol=0)
        for n in range(1, n_max + 1):        # the per-n form the classification uses
            assert P._group_spread(p, n)[0] == pytest.approx(ref[n - 1], rel=RTOL)


def _fields(c):
    d = dataclasses.asdict(c)
    return {k: v for k, v in d.items()}


@pytest.mark.parametrize("kind", SECTIONS)
def test_classification_matches_the_oracle_path(kind, monkeypatch):
    t, x = _section_inputs()[kind]
    sec = stroboscopic_section(t, x, excitation_period=TP)
    new = classify_section(sec)
    monkeypatch.setattr(P, "_group_spreads", lambda p, n_max: np.array(
        [group_spread_sequential(p, n) for n in range(1, n_max + 1)], dtype=float))
    monkeypatch.setattr(P, "_reference_scale", reference_scale_exact)
    sec_ref = stroboscopic_section(t, x, excitation_period=TP)
    assert sec_ref.reference_scale == pytest.approx(sec.reference_scale, rel=RTOL)
    ref = classify_section(sec_ref)
    assert (new.kind, new.period, new.reasons) == (ref.kind, ref.period, ref.reasons)
    a, b = _fields(new), _fields(ref)
    for k in a:
        if isinstance(a[k], np.ndarray):
            np.testing.assert_allclose(a[k], b[k], rtol=RTOL, atol=0, err_msg=k)
        elif isinstance(a[k], float):
            assert a[k] == pytest.approx(b[k], rel=RTOL, nan_ok=True), k
    expected = {"p1": "periodic", "p3": "periodic", "qp": "quasi_periodic",
                "small_torus": "quasi_periodic", "spiral": "transient", "chaotic": "scattered"}
    assert new.kind == expected[kind], new.reasons


# --------------------------------------------------------------------------------------
# 0-1 test: blocked K_c, cached oscillatory term
# --------------------------------------------------------------------------------------
def _chaos01_series() -> dict[str, np.ndarray]:
    n = 4000
    k = np.arange(n)
    lor = systems.lorenz_rk4(4 * n, dt=0.01)[::4, 0]
    rng = np.random.default_rng(9)
    return {"periodic": np.cos(0.7 * k) + 0.3 * np.cos(2.1 * k + 0.2),
            "quasi": np.cos(0.7 * k) + 0.5 * np.cos(0.7 * (np.sqrt(5) - 1) * k),
            "chaotic": lor, "logistic": systems.logistic(n),
            "noisy": np.cos(0.7 * k) + 0.2 * rng.standard_normal(n)}


@pytest.mark.parametrize("kind", ["periodic", "quasi", "chaotic", "logistic", "noisy"])
@pytest.mark.parametrize("n_c,n", [(100, 4000), (37, 1200), (1, 500)])
def test_kc_blocks_match_reference(kind, n_c, n):
    from rotor_twin.analysis import chaos01 as C01
    phi = _chaos01_series()[kind][:n]
    c = np.sort(np.random.default_rng(0).uniform(np.pi / 5, 4 * np.pi / 5, n_c))
    n_cut = n // 10
    new = C01._kc(phi, c, n_cut)
    ref = kc_reference(phi, c, n_cut)
    np.testing.assert_allclose(new, ref, rtol=RTOL, atol=1e-13)
    assert float(np.median(new)) == pytest.approx(float(np.median(ref)), rel=RTOL, abs=1e-13)


def test_chaos01_verdicts_with_blocks():
    from rotor_twin.analysis import chaos01_test
    s = _chaos01_series()
    assert chaos01_test(s["periodic"], subsample=1).K < 0.2
    assert chaos01_test(s["logistic"], subsample=1).K > 0.8


# --------------------------------------------------------------------------------------
# combination labels: all lines at once, cached grid and labels
# --------------------------------------------------------------------------------------
@pytest.mark.parametrize("bases", [{"f1": 30.0, "f2": 36.0}, {"fa": 237.25, "fb": 126.2496},
                                   {"a": 25.0, "b": 13.9, "m": 575.0}, {"x": 10.0}])
@pytest.mark.parametrize("half_integer", [False, True])
def test_label_combinations_match_reference(bases, half_integer):
    from rotor_twin.analysis import combinations as CB
    rng = np.random.default_rng(1)
    fb = list(bases.values())
    exact = [fb[0], 2 * fb[0], fb[-1] - fb[0] if len(fb) > 1 else 3 * fb[0], 1.5 * fb[0]]
    f = np.concatenate([rng.uniform(1, 600, 25), exact, [60.0, 72.0, 132.0, 12.0, 6.0]])
    for freqs in (f, -f[:12], np.array([])):
        kw = dict(resolution=0.5, half_integer=half_integer, base_uncertainty=0.01)
        new = CB.label_combinations(freqs, bases, **kw)
        ref = label_combinations_reference(freqs, bases, **kw)
        assert repr(new) == repr(ref)      # repr: NaN amplitudes compare equal, floats exactly
    kinds = {lab.kind for lab in CB.label_combinations(f, bases, resolution=0.5).labels}
    assert "unexplained" in kinds and ({"harmonic", "ambiguous"} & kinds)


@pytest.mark.parametrize("kind", SIGNALS)
def test_label_combinations_on_spectral_peaks(kind):
    from rotor_twin.analysis import combinations as CB
    x, _ = _signals()[kind]
    peaks = find_peaks(amplitude_spectrum(x, FS, segment_length=4000))
    bases = {"fa": 37.3, "fb": 37.3 * (np.sqrt(2) - 1)}
    for kw in ({}, {"max_order": 6, "tolerance_bins": 0.2}):
        assert repr(CB.label_combinations(peaks, bases, **kw)) == \
            repr(label_combinations_reference(peaks, bases, **kw))


# --------------------------------------------------------------------------------------
# shaft speed: one compiled pass for the checks and the revolution crossings
# --------------------------------------------------------------------------------------
def _angles() -> dict[str, tuple[np.ndarray, np.ndarray]]:
    rng = np.random.default_rng(11)
    t = np.arange(1, 40_001) / 10_000.0
    steady = 2 * np.pi * 37.3 * t + 0.02 * np.sin(2 * np.pi * 3.1 * t)
    ramp = 2 * np.pi * (20.0 * t + 15.0 * t ** 2)
    held = np.repeat(steady[::4], 4)               # an encoder that updates every 4th sample
    jitter = np.sort(steady + 1e-4 * rng.standard_normal(t.size))
    exact = 2 * np.pi * np.arange(t.size) / 100.0  # samples on the whole revolutions
    return {"steady": (t, steady), "ramp": (t, ramp), "backward": (t, -ramp),
            "held": (t, held), "jitter": (t, jitter), "exact": (t, exact),
            "offset": (t, steady + 1e5), "short": (t[:3], steady[:3]),
            "strided": (np.column_stack([t, steady])[:, 0], np.column_stack([t, steady])[:, 1])}


@pytest.mark.parametrize("kind", ["steady", "ramp", "backward", "held", "jitter", "exact",
                                  "offset", "short", "strided"])
def test_shaft_speed_equals_the_numpy_crossings(kind):
    from rotor_twin.analysis import shaft_speed
    t, th = _angles()[kind]
    new, ref = shaft_speed(t, th), shaft_speed_numpy(t, th)
    assert dataclasses.astuple(new) == dataclasses.astuple(ref)   # bit for bit
    if kind not in ("short",):
        assert new.n_revolutions > 10


def test_shaft_speed_checks_in_their_order():
    from rotor_twin.analysis import AnalysisInputError, shaft_speed
    t, th = _angles()["steady"]
    bad_t, bad_th, back = t.copy(), th.copy(), th.copy()
    bad_t[5] = bad_t[4]
    bad_th[7] = np.nan
    back[9] = back[8] - 1e-3
    for args, msg in (((bad_t, bad_th), "strictly increasing"), ((t, bad_th), "NaN or inf"),
                      ((t, back), "monotonic")):
        with pytest.raises(AnalysisInputError, match=msg):
            shaft_speed(*args)


# --------------------------------------------------------------------------------------
# ring buffer: slice copies instead of fancy indexing
# --------------------------------------------------------------------------------------
def test_ring_buffer_slices_match_fancy_indexing():
    from rotor_twin.analysis import RingBuffer
    rng = np.random.default_rng(4)
    buf = RingBuffer(capacity=97, channels=["x", "y", "z"])
    ref_t, ref_x = np.empty(0), np.empty((0, 3))
    t0 = 0.0
    for m in [1, 5, 96, 97, 3, 200, 50, 13, 0, 1, 60, 97, 2]:
        t = t0 + np.arange(1, m + 1) * 0.01
        x = rng.standard_normal((m, 3))
        t0 = t[-1] if m else t0
        buf.append(t, x)
        ref_t, ref_x = np.concatenate([ref_t, t])[-97:], np.concatenate([ref_x, x])[-97:]
        for n in (None, 0, 1, 10, 96, 97, 500):
            w, r = buf.last(n), ring_buffer_last_reference(buf, n)
            np.testing.assert_array_equal(w.t, r.t)
            np.testing.assert_array_equal(w.data, r.data)
        np.testing.assert_array_equal(buf.last().t, ref_t)
        np.testing.assert_array_equal(buf.last().data, ref_x)
        assert buf.last_time == (ref_t[-1] if ref_t.size else None)
    w = buf.last()
    w.data[:] = 0.0                      # a copy: the buffer is not changed
    assert np.array_equal(buf.last().data, ref_x)


@pytest.mark.parametrize("kind", SIGNALS)
def test_line_structure_with_cached_quantiles(kind, monkeypatch):
    from scipy import stats

    from rotor_twin.analysis import line_structure
    from rotor_twin.analysis import regime as RG
    x, _ = _signals()[kind]
    spec = amplitude_spectrum(x, FS, segment_length=4000)
    peaks = find_peaks(spec)
    new = [line_structure(spec, peaks, forcing_frequency=ff) for ff in (None, 37.3)]
    monkeypatch.setattr(RG, "_chi2_median", lambda dof: stats.chi2.median(dof))
    monkeypatch.setattr(RG, "_explained_all", lambda f, f0s, *rest: [
        explained_reference(f, f0, *rest) for f0 in f0s])
    monkeypatch.setattr(RG, "label_combinations", label_combinations_reference)
    ref = [line_structure(spec, peaks, forcing_frequency=ff) for ff in (None, 37.3)]
    assert repr(new) == repr(ref)


@pytest.mark.parametrize("window", ["hann", "flattop", ("kaiser", 8.0)])
def test_cached_kernel_slope(window):
    key = S._window_key(window)
    grid, _, log_ratio = S._kernel_table(key)
    np.testing.assert_array_equal(S._kernel_slope(key), np.gradient(log_ratio, grid))
    assert not S._kernel_slope(key).flags.writeable


def test_finite_and_increasing_checks_match_numpy():
    rng = np.random.default_rng(8)
    t = np.cumsum(rng.uniform(0.1, 1.0, 500))
    x = rng.standard_normal((500, 3))
    cases = []
    for bad in (None, "nan_x", "inf_x", "nan_t", "tie", "back", "neg_inf_t"):
        tt, xx = t.copy(), x.copy()
        if bad == "nan_x":
            xx[123, 2] = np.nan
        elif bad == "inf_x":
            xx[499, 0] = np.inf
        elif bad == "nan_t":
            tt[7] = np.nan
        elif bad == "tie":
            tt[200] = tt[199]
        elif bad == "back":
            tt[300] = tt[299] - 1e-9
        elif bad == "neg_inf_t":
            tt[0] = -np.inf
        cases.append((tt, xx))
        cases.append((tt, xx[:, 1:3]))           # strided view
    for tt, xx in cases:
        ref = (bool(np.all(np.isfinite(xx)) and np.all(np.isfinite(tt))),
               bool(np.all(np.diff(tt) > 0)))
        got = P._finite_and_increasing(tt, xx)
        assert got[0] == ref[0]
        if ref[0]:
            assert got[1] == ref[1]
        assert P._strictly_increasing(tt) == bool(np.all(np.diff(tt) > 0))
    with pytest.raises(Exception, match="NaN or inf"):
        stroboscopic_section(cases[2][0], cases[2][1], excitation_period=1.0)
    with pytest.raises(Exception, match="strictly increasing"):
        stroboscopic_section(cases[8][0], cases[8][1], excitation_period=1.0)


def test_explained_all_matches_per_candidate():
    from rotor_twin.analysis import regime as RG
    rng = np.random.default_rng(12)
    f0 = 37.3
    f = np.concatenate([f0 * np.arange(1, 9) + rng.normal(0, 0.01, 8), rng.uniform(5, 400, 6)])
    tol = np.full(f.size, 0.05)
    snr = rng.uniform(10, 60, f.size)
    lp = rng.uniform(0, 1, f.size)
    f0s = np.array([f0 / n for n in range(1, 17)] + [f[9]])
    got = RG._explained_all(f, f0s, tol, snr, lp, float(lp.sum()))
    assert got == [explained_reference(f, x, tol, snr, lp, float(lp.sum())) for x in f0s]
    assert RG._explained_all(f, np.array([]), tol, snr, lp, 1.0) == []
    assert 0.0 < got[0][0] < 1.0 and len({e for e, _ in got}) > 2 and np.isfinite(got[0][1])


def test_ring_buffer_append_checks():
    from rotor_twin.analysis import AnalysisInputError, RingBuffer
    from rotor_twin.analysis._checks import _finite_and_increasing
    buf = RingBuffer(10, channels=2)
    for t in ([0.0, np.nan], [0.0, np.inf], [-np.inf, 1.0]):
        with pytest.raises(AnalysisInputError, match="NaN or inf"):
            buf.append(t, np.zeros((2, 2)))
    for t in ([1.0, 1.0], [1.0, 0.5]):
        with pytest.raises(AnalysisInputError, match="strictly increasing"):
            buf.append(t, np.zeros((2, 2)))
    with pytest.raises(AnalysisInputError, match="block must be"):
        buf.append([1.0, 2.0], np.zeros((3, 2)))
    assert len(buf) == 0
    rng = np.random.default_rng(3)
    for t in (np.cumsum(rng.uniform(0, 1, 50)), np.array([1.0]), np.array([2.0, 2.0 + 1e-300])):
        assert _finite_and_increasing(t) == (True, bool(np.all(np.diff(t) > 0)))


@pytest.mark.parametrize("window", ["hann", "flattop", "blackmanharris", "boxcar",
                                    ("kaiser", 8.0)])
def test_window_kernel_tables_from_one_fft_equal_the_direct_sums(window):
    # the interpolation table and the leakage envelope, tabulated by a zero-padded FFT of the
    # reference window, against the direct DTFT sums they replaced
    key = S._window_key(window)
    d, k0, log_ratio = S._kernel_table(key)
    np.testing.assert_allclose(k0, kernel_dtft(key, d), rtol=0, atol=1e-14)
    kl, kr = kernel_dtft(key, 1.0 + d), kernel_dtft(key, 1.0 - d)
    live = (kl > 1e-6) & (kr > 1e-6)  # away from exact nulls, where the log is round-off
    assert live.mean() > 0.99
    np.testing.assert_allclose(log_ratio[live], (np.log(kr) - np.log(kl))[live], rtol=0,
                               atol=1e-8)
    de, env, half_width = S._kernel_envelope(key)
    k = kernel_dtft(key, de)
    np.testing.assert_allclose(env, np.maximum.accumulate(k[::-1])[::-1], rtol=0, atol=1e-13)
    is_min = np.nonzero((k[1:-1] <= k[:-2]) & (k[1:-1] <= k[2:]))[0]
    assert half_width == pytest.approx(float(de[is_min[0] + 1]))

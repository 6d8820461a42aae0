"""Test oracles of rotor_twin.analysis: the original algorithms the fast paths replaced.

Each function here is the plain form of a production path (an uncached Welch average, a
single-block 0-1 correlation, a per-line combination search, a per-pair divergence sum, a
fancy-indexed ring-buffer read, a Theiler nearest-neighbour search by k-nearest queries alone,
brute-force neighbours, an exactly rounded column variance); the tests in tests/analysis/
compare the production functions with them. None of them is called by the package.
"""
from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np
from numba import njit
from scipy import fft as sfft
from scipy.spatial import cKDTree

from rotor_twin.analysis.chaos01 import _correlation_with_n, _translation
from rotor_twin.analysis.combinations import (
    CombinationCandidate,
    CombinationLabels,
    _checked_inputs,
    _coefficient_grid,
    _complexity,
    _format,
    _kind,
    _labels_result,
    _line_label,
)
from rotor_twin.analysis.orders import TWO_PI, ShaftSpeed, _speed_from_crossings
from rotor_twin.analysis.spectrum import (
    _KERNEL_N_REF,
    SpectralPeaks,
    _detrended_segments,
    _segment_length,
    _window_array,
    _window_key,
)
from rotor_twin.analysis.window import RingBuffer, WindowData

__all__ = ["explained_reference", "shaft_speed_numpy", "welch_reference", "kernel_dtft",
           "group_spread_sequential", "kc_reference", "label_combinations_reference",
           "divergence_sums_reference", "ring_buffer_last_reference", "theiler_nearest_knn",
           "theiler_nearest_brute_force", "reference_scale_exact"]


# ------------------------------------------------------------------------------- regime
def explained_reference(f: np.ndarray, f0: float, tol: np.ndarray, snr: np.ndarray,
                        lp: np.ndarray, line_power: float) -> tuple[float, float]:
    """``regime._explained_all`` for one fundamental f0: (explained power share, largest SNR
    of an unexplained line)."""
    h = np.rint(f / f0)
    ok = (h >= 1) & (np.abs(f - h * f0) <= tol)
    worst = float(snr[~ok].max()) if np.any(~ok) else -np.inf
    return float(lp[ok].sum() / line_power), worst


# ------------------------------------------------------------------------------- orders
def shaft_speed_numpy(t: np.ndarray, th: np.ndarray) -> ShaftSpeed:
    """The original numpy ``orders.shaft_speed`` (checked inputs: t increasing, angle finite
    and monotonic): the revolution crossings by ``np.interp`` on the strictly increasing
    samples."""
    t = np.asarray(t, dtype=float)
    th = np.asarray(th, dtype=float)
    sign = 1.0 if th[-1] >= th[0] else -1.0
    ths = sign * th
    duration = t[-1] - t[0]
    n_rev = (ths[-1] - ths[0]) / TWO_PI
    mean = n_rev / duration
    levels = ths[0] + TWO_PI * np.arange(0, np.floor(n_rev) + 1)
    keep = np.concatenate(([True], np.diff(ths) > 0))
    tc = np.interp(levels, ths[keep], t[keep])
    return _speed_from_crossings(tc, mean, n_rev, duration)


# ------------------------------------------------------------------------------- spectrum
def welch_reference(z: np.ndarray, fs: float, segment_length: int | None,
                    resolution: float | None, overlap: float, window, detrend: str,
                    onesided: bool):
    """The original (uncached, out-of-place) ``spectrum._welch``."""
    n = z.size
    nseg = _segment_length(n, fs, segment_length, resolution)
    segs = _detrended_segments(z, nseg, overlap, detrend)
    key = _window_key(window)
    w = _window_array(key, nseg)
    if onesided:
        spec = sfft.rfft(segs * w, axis=1)
    else:
        spec = sfft.fftshift(sfft.fft(segs * w, axis=1), axes=1)
    power = np.mean(np.abs(spec) ** 2, axis=0) / w.sum() ** 2
    enbw = nseg * np.sum(w ** 2) / w.sum() ** 2
    return power, nseg, segs.shape[0], key, float(enbw)


def kernel_dtft(window_key, d: np.ndarray) -> np.ndarray:
    """|W(d)| / W(0) of the spectrum's tabulation window at offsets ``d`` [bins], by direct
    DTFT sums (the oracle of the zero-padded FFT tabulation ``spectrum._kernel_on_grid``)."""
    w = _window_array(window_key, _KERNEL_N_REF)
    n = np.arange(_KERNEL_N_REF)
    out = np.empty(d.size)
    for i in range(0, d.size, 512):
        ph = np.exp(-2j * np.pi * np.outer(d[i:i + 512], n) / _KERNEL_N_REF)
        out[i:i + 512] = np.abs(ph @ w) / w.sum()
    return out


# ------------------------------------------------------------------------------- 0-1 test
def kc_reference(phi: np.ndarray, c: np.ndarray, n_cut: int) -> np.ndarray:
    """The original single-block ``chaos01._kc``."""
    N = phi.size
    # z_c(m) = sum_{j<=m} phi(j) exp(i j c), shape (len(c), N)
    z, S2 = _translation(np.ascontiguousarray(phi, dtype=float),
                         np.ascontiguousarray(c, dtype=float))
    n = np.arange(1, n_cut + 1)
    # sum_{j=1}^{N-n} |z(j+n) - z(j)|^2 = sum_{m>=n} |z(m)|^2 + sum_{m<N-n} |z(m)|^2
    #                                     - 2 Re sum_m z(m+n) conj z(m)     (0-based m)
    # lags 1..n_cut of a circular correlation of length >= N + n_cut are the linear ones
    nfft = 1 << int(math.ceil(math.log2(N + n_cut)))
    F = sfft.fft(z, nfft, axis=1)
    R = sfft.ifft(np.conj(F) * F, axis=1)[:, 1: n_cut + 1]
    tot = (S2[:, N][:, None] - S2[:, n]) + S2[:, N - n] - 2.0 * R.real
    M = tot / (N - n)[None, :]
    Ephi = phi.mean()
    V = Ephi ** 2 * (1.0 - np.cos(np.outer(c, n))) / (1.0 - np.cos(c))[:, None]
    return _correlation_with_n(M - V, n)


# ------------------------------------------------------------------------------- combinations
def label_combinations_reference(peaks: SpectralPeaks | Sequence[float],
                                 bases: Mapping[str, float], *,
                                 base_uncertainty: Mapping[str, float] | float = 0.0,
                                 max_order: int = 6, half_integer: bool = False,
                                 tolerance_bins: float = 0.5, ambiguity_margin: float = 1.0,
                                 resolution: float | None = None) -> CombinationLabels:
    """The original per-line ``label_combinations``."""
    f, a, u, df, onesided, names, fb, sb = _checked_inputs(
        peaks, bases, base_uncertainty, max_order, half_integer, tolerance_bins,
        ambiguity_margin, resolution)

    coefs = _coefficient_grid(len(names), max_order + ambiguity_margin, half_integer)
    pred = coefs @ fb
    cx = _complexity(coefs)
    spread = np.abs(coefs) @ sb
    if onesided:
        keep = pred > 0          # one representative of +-c
        coefs, pred, cx, spread = coefs[keep], pred[keep], cx[keep], spread[keep]
    labels = []
    for fi, ai, ui in zip(f, a, u, strict=True):
        tol = np.sqrt((tolerance_bins * df) ** 2 + ui ** 2 + spread ** 2)
        target = abs(fi) if onesided else fi
        err = target - pred
        hit = np.nonzero(np.abs(err) <= tol)[0]
        hit = hit[cx[hit] <= max_order + ambiguity_margin + 1e-9]
        if hit.size:
            best = float(np.min(cx[hit]))
        if hit.size == 0 or best > max_order + 1e-9:
            labels.append(_line_label(fi, ai, None, None))
            continue
        near = hit[cx[hit] <= best + ambiguity_margin + 1e-9]
        near = near[np.lexsort((np.abs(err[near]), cx[near]))]
        cands = tuple(CombinationCandidate(label=_format(coefs[j], names),
                                           coefficients=tuple(float(c) for c in coefs[j]),
                                           predicted_frequency=float(pred[j]),
                                           error_hz=float(err[j]), tolerance_hz=float(tol[j]),
                                           complexity=float(cx[j])) for j in near)
        labels.append(_line_label(fi, ai, cands,
                                  _kind(coefs[near[0]]) if len(cands) == 1 else None))
    return _labels_result(labels, names, fb, sb, max_order, half_integer, tolerance_bins,
                          ambiguity_margin, df)


# ------------------------------------------------------------------------------- lyapunov
@njit
def divergence_sums_reference(Y, V, ii, jj, ts, blk, n_blocks, k0, k1):  # pragma: no cover
    """``lyapunov._divergence_sums`` with one logarithm per pair and step, on (M, m) rows."""
    m = Y.shape[1]
    S = np.zeros((n_blocks, k1 - k0))
    C = np.zeros((n_blocks, k1 - k0))
    for p in range(ii.size):
        i = ii[p]
        j = jj[p]
        t = ts[p]
        b = blk[p]
        for k in range(k0, k1):
            acc = 0.0
            for q in range(m):
                d = Y[i + k, q] - Y[j + k, q] - t * V[j + k, q]
                acc += d * d
            if acc > 0.0:
                S[b, k - k0] += 0.5 * math.log(acc)
                C[b, k - k0] += 1.0
    return S, C


# ------------------------------------------------------------------------------- ring buffer
def ring_buffer_last_reference(buf: RingBuffer, n: int | None = None) -> WindowData:
    """The original fancy-indexed ``RingBuffer.last``."""
    n = buf._size if n is None else int(n)
    n = min(n, buf._size)
    idx = (buf._head - n + np.arange(n)) % buf.capacity
    return WindowData(t=buf._t[idx].copy(), data=buf._x[idx].copy(), channels=buf.channels)


# ------------------------------------------------------------------------------- neighbours
def theiler_nearest_knn(pts: np.ndarray, theiler: int, q: np.ndarray | None,
                        tree: cKDTree | None,
                        min_distance: float) -> tuple[np.ndarray, np.ndarray]:
    """Theiler-window nearest neighbours by k-nearest queries alone, k = 8, 32, 128, ...

    The definition of ``theiler_nearest_neighbors``'s result (ties resolved as scipy's
    k-nearest search resolves them): repeated only for the points whose k candidates were
    all inadmissible (without ``min_distance``, k = 2 theiler + 2 always suffices).
    """
    M = pts.shape[0]
    if tree is None:
        tree = cKDTree(pts)
    q = np.arange(M) if q is None else np.asarray(q, dtype=np.int64)
    nn = np.full(q.size, -1, dtype=np.int64)
    dist = np.full(q.size, np.inf)
    todo = np.arange(q.size)
    kcap = M if min_distance > 0.0 else min(M, 2 * theiler + 2)
    k = min(8, M)
    while todo.size:
        chunk = max(1, 4_000_000 // k)
        left = []
        for c0 in range(0, todo.size, chunk):
            tc = todo[c0: c0 + chunk]
            d, j = tree.query(pts[q[tc]], k=k)
            if k == 1:
                d = d[:, None]
                j = j[:, None]
            ok = (np.abs(j - q[tc, None]) > theiler) & (d > min_distance) & (j < M)
            has = ok.any(axis=1)
            first = ok.argmax(axis=1)
            sel = tc[has]
            nn[sel] = j[has, first[has]]
            dist[sel] = d[has, first[has]]
            left.append(tc[~has])
        todo = np.concatenate(left)
        if k >= kcap:
            break
        k = min(4 * k, kcap)
    return nn, dist


def theiler_nearest_brute_force(pts: np.ndarray, theiler: int, q: np.ndarray | None,
                                min_distance: float) -> tuple[np.ndarray, np.ndarray]:
    """Nearest admissible distance of each query point by comparison with every point.

    Admissible: more than ``theiler`` samples away and farther than ``min_distance`` (with the
    default 0, exact repeats are skipped). Returns ``(distance, repeats)``: inf where no point
    is admissible, and the number of exact repeats of the state outside the window. No tree,
    no search order: the independent check of the distances (at a tie the neighbour itself is
    not unique).
    """
    pts = np.asarray(pts, dtype=float)
    M = pts.shape[0]
    q = np.arange(M) if q is None else np.asarray(q, dtype=np.int64)
    out = np.full(q.size, np.inf)
    repeats = np.zeros(q.size, dtype=np.int64)
    idx = np.arange(M)
    chunk = max(1, 250_000 // max(M, 1))
    for c0 in range(0, q.size, chunk):
        qc = q[c0:c0 + chunk]
        d = np.sqrt(np.sum((pts[qc, None, :] - pts[None, :, :]) ** 2, axis=2))
        outside = np.abs(idx[None, :] - qc[:, None]) > theiler
        ok = outside & (d > min_distance)
        out[c0:c0 + chunk] = np.where(ok, d, np.inf).min(axis=1, initial=np.inf)
        repeats[c0:c0 + chunk] = np.sum(outside & (d == 0.0), axis=1)
    return out, repeats


# ------------------------------------------------------------------------------- Poincare
def group_spread_sequential(p: np.ndarray, n: int) -> float:
    """Median distance of p_k to the mean of its residue class k mod n, row by row.

    The class sums accumulate the rows in index order (so the centres are those of any
    in-order sum, bit for bit), the squared deviations of a row are summed exactly rounded
    (``math.fsum``: positive terms, any order is within an ulp of it).
    """
    p = np.asarray(p, dtype=float)
    m, d = p.shape
    centres = np.zeros((n, d))
    counts = np.zeros(n)
    for k in range(m):
        centres[k % n] += p[k]
        counts[k % n] += 1.0
    centres /= counts[:, None]
    dist = np.array([math.sqrt(math.fsum((p[k] - centres[k % n]) ** 2)) for k in range(m)])
    return float(np.median(dist))


def reference_scale_exact(x: np.ndarray) -> float:
    """RMS distance of the rows of x (n, d) to their mean, from exactly rounded sums.

    ``math.fsum`` per column (the mean, then the squared deviations): independent of the
    summation order of numpy's pairwise sums and of the compiled sequential loop alike.
    """
    x = np.asarray(x, dtype=float)
    n = x.shape[0]
    total = 0.0
    for col in x.T:
        mean = math.fsum(col) / n
        total += math.fsum((col - mean) ** 2) / n
    return math.sqrt(total)

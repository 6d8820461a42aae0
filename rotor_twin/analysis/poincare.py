"""Poincare sections (stroboscopic and hyperplane) and the classification of section points.

Sections
--------
* Stroboscopic: one point per revolution (or per excitation period) where the unwrapped
  angle (rad) crosses ``phase + k * period``. The state and time at the crossing are
  interpolated in the angle variable, linearly or with a 4-point Lagrange (cubic)
  interpolant, which is O(h^4) accurate for smooth trajectories.
* Hyperplane: points where ``normal . x - offset`` changes sign in the selected direction,
  the crossing located on a cubic Lagrange interpolant of the samples by Newton's method.
  Both are vectorised over crossings (no Python loop over samples).

Classification (Parker & Chua, 1989, "Practical Numerical Algorithms for Chaotic Systems",
ch. 6: a period-n orbit gives n points, a quasi-periodic one a closed curve, a chaotic one
a cloud or fractal set)
----------------------------------------------------------------------------------------
* period-n: group the sequence p_k by k mod n; the within-group spread r(n) (median
  distance to the group mean over the reference size of the trajectory) is small for the
  true period and its multiples. The smallest n with r(n) <= ``tolerance`` that is also
  within ``resolve_factor`` of the smallest spread seen is chosen, so a period-2 orbit whose
  two points are close is not mistaken for a noisy period-1.
* quasi-periodic: points projected on their two principal axes (whitened) and ordered by
  angle about the centroid trace a closed curve: radius is a smooth function of angle
  (low ``roughness``), the angle range is covered (``angular_coverage``), and the sequence
  p_k has a discrete spectrum (``line_fraction``: the section map on an invariant circle is
  conjugate to a rotation, so p_k = X(phi0 + k rho) is quasi-periodic in k).
  The same test on each residue class of a period-n orbit tells a small torus around the
  orbit (a weakly modulated response: each class is a small invariant circle) from noise.
* otherwise, with enough distinct points: a scattered set, candidate chaos.
* transient: the distances to the period-n points still shrink by > 10x across the record,
  only the second half of the record is periodic, or the points spiral (their distance to
  the centroid changes monotonically over six blocks by > 25 %).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numba import njit
from scipy import fft as sfft

from ._checks import _all_finite_2d, _strictly_increasing
from ._checks import _finite_and_increasing as _finite_and_increasing_1d
from ._results import ResultMixin
from .errors import AnalysisInputError, require

__all__ = [
    "PoincareSection",
    "SectionClassification",
    "stroboscopic_section",
    "hyperplane_section",
    "classify_section",
]

TWO_PI = 2.0 * np.pi


@dataclass(frozen=True)
class PoincareSection(ResultMixin):
    """Points of a Poincare section with their times."""

    times: np.ndarray           #: (m,) crossing times (s)
    points: np.ndarray          #: (m, d) interpolated states at the crossings
    kind: str                   #: "stroboscopic" or "hyperplane"
    reference_scale: float      #: RMS distance of the whole trajectory to its mean
    method: str                 #: "linear" or "cubic"

    def __len__(self) -> int:
        return int(self.times.size)

    def classify(self, **kwargs) -> SectionClassification:
        """Shortcut for :func:`classify_section` (same keyword arguments)."""
        return classify_section(self, **kwargs)


def _as_states(t, states) -> tuple[np.ndarray, np.ndarray]:
    t = np.asarray(t, dtype=float)
    x = np.asarray(states, dtype=float)
    if x.ndim == 1:
        x = x[:, None]
    require(t.ndim == 1 and x.ndim == 2 and x.shape[0] == t.size,
            f"states must be (n,) or (n, d) with n = len(t) = {t.size}, got {x.shape}")
    require(t.size >= 4, "need at least 4 samples")
    finite, increasing = _finite_and_increasing(t, x)
    require(finite, "t/states contain NaN or inf")
    require(increasing, "t must be strictly increasing")
    return t, x


def _finite_and_increasing(t: np.ndarray, x: np.ndarray) -> tuple[bool, bool]:
    """(all of t and x finite, t strictly increasing) by compiled passes.

    Same answers as ``np.all(np.isfinite(x)) and np.all(np.isfinite(t))`` and
    ``np.all(np.diff(t) > 0)`` without their (n, d) temporaries.
    """
    if x.dtype != np.float64 or t.dtype != np.float64:
        return (bool(np.all(np.isfinite(x)) and np.all(np.isfinite(t))),
                bool(np.all(np.diff(t) > 0)))
    finite_t, increasing = _finite_and_increasing_1d(t)
    return finite_t and _all_finite_2d(x), increasing


def _reference_scale(x: np.ndarray) -> float:
    """RMS distance of the samples x (n, d) to their mean: sqrt(sum of the column variances)."""
    n, d = x.shape
    if not (2 <= d < 8 and n > 0 and abs(x.strides[1]) < abs(x.strides[0])):
        # one column, or column-major data: numpy reduces along the memory axis (pairwise
        # summation) and is fast there; keep its numbers
        return _reference_scale_numpy(x)
    return float(math.sqrt(_column_variance_sum(x)))


def _reference_scale_numpy(x: np.ndarray) -> float:
    """:func:`_reference_scale` by numpy (one column, column-major data, d >= 8)."""
    return float(np.sqrt(np.sum(np.var(x, axis=0))))


@njit(cache=True)
def _column_variance_sum(x):  # pragma: no cover
    """sum_j var(x[:, j]), with numpy's operation order for np.var(axis=0) (d < 8).

    np.var(x, axis=0) on a row-major (n, d) array accumulates each column sequentially row by
    row (mean = sum / n, then sum of squared deviations / n), and np.sum of < 8 values is
    sequential: this loop does the same operations in the same order without numpy's
    strided (n x d) temporaries.
    """
    n, d = x.shape
    if d == 2:                    # the two sequential column sums interleaved (x, y probes)
        s0 = 0.0
        s1 = 0.0
        for i in range(n):
            s0 += x[i, 0]
            s1 += x[i, 1]
        m0 = s0 / n
        m1 = s1 / n
        q0 = 0.0
        q1 = 0.0
        for i in range(n):
            e0 = x[i, 0] - m0
            e1 = x[i, 1] - m1
            q0 += e0 * e0
            q1 += e1 * e1
        return q0 / n + q1 / n
    tot = 0.0
    for j in range(d):
        s = 0.0
        for i in range(n):
            s += x[i, j]
        mean = s / n
        q = 0.0
        for i in range(n):
            dev = x[i, j] - mean
            q += dev * dev
        v = q / n
        tot = v if j == 0 else tot + v
    return tot


def _lagrange4_weights(tau: np.ndarray) -> np.ndarray:
    """Weights (m, 4) of the cubic through nodes at tau = -1, 0, 1, 2, evaluated at tau."""
    s = tau[:, None]
    return np.concatenate([
        -s * (s - 1) * (s - 2) / 6.0,
        (s + 1) * (s - 1) * (s - 2) / 2.0,
        -(s + 1) * s * (s - 2) / 2.0,
        (s + 1) * s * (s - 1) / 6.0,
    ], axis=1)


def _nodes(i: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Node indices (m, 4) for the stencil around interval i, shifted inside [0, n-1];
    returns (idx, shift) where the interval start sits at stencil position 1 + shift."""
    start = np.clip(i - 1, 0, n - 4)
    shift = (i - 1) - start        # -1 at the left end, +1 at the right end, else 0
    idx = start[:, None] + np.arange(4)[None, :]
    return idx, shift


def stroboscopic_section(t: Sequence[float] | np.ndarray, states: Sequence | np.ndarray,
                         angle: Sequence[float] | np.ndarray | None = None, *,
                         excitation_period: float | None = None, period: float = TWO_PI,
                         phase: float = 0.0, method: str = "cubic") -> PoincareSection:
    """Stroboscopic section: the state once per revolution or once per excitation period.

    Give either ``angle`` (unwrapped shaft angle in rad, monotonic; a point each time it
    passes ``phase + k * period``, default once per revolution) or ``excitation_period``
    (s; a point at ``t = phase/(2 pi) * T + k T``, i.e. at the forcing phase ``phase``).
    ``states`` is (n,) or (n, d) sampled at ``t``; include velocities for a clean section
    (x alone folds the section onto a line). ``method``: 'cubic' (4-point Lagrange in the
    angle variable, default) or 'linear'. Sample at >= 20 points per period for 'linear'
    to be accurate to ~1 %, >= 10 for 'cubic' to ~1e-4.
    """
    t, x = _as_states(t, states)
    require(method in ("linear", "cubic"), f"method={method!r} must be 'linear' or 'cubic'")
    require(period > 0, f"period={period} must be > 0 rad")
    if (angle is None) == (excitation_period is None):
        raise AnalysisInputError("give exactly one of angle (rad) or excitation_period (s)")
    if excitation_period is not None:
        require(excitation_period > 0, f"excitation_period={excitation_period} must be > 0 s")
        th = TWO_PI * t / excitation_period
        per = TWO_PI
    else:
        th = np.asarray(angle, dtype=float)
        require(th.shape == t.shape, "angle must have the same length as t")
        per = float(period)
    if th[-1] < th[0]:
        th, ph = -th, -phase
    else:
        ph = phase
    require(_strictly_increasing(np.ascontiguousarray(th, dtype=float)),
            "angle must be unwrapped and strictly monotonic "
            "(np.unwrap it; a stopped shaft has no stroboscopic section)")
    k0 = int(np.ceil((th[0] - ph) / per))
    k1 = int(np.floor((th[-1] - ph) / per))
    levels = ph + per * np.arange(k0, k1 + 1)
    n = t.size
    i = np.clip(np.searchsorted(th, levels, side="right") - 1, 0, n - 2)
    if method == "linear":
        s = (levels - th[i]) / (th[i + 1] - th[i])
        tc = t[i] + s * (t[i + 1] - t[i])
        pc = x[i] + s[:, None] * (x[i + 1] - x[i])
    else:
        idx, _ = _nodes(i, n)
        # Lagrange in the (non-uniform) angle variable
        a = th[idx]                                      # (m, 4)
        w = np.ones((levels.size, 4))
        for j in range(4):
            for q in range(4):
                if q != j:
                    w[:, j] *= (levels - a[:, q]) / (a[:, j] - a[:, q])
        tc = np.sum(w * t[idx], axis=1)
        pc = np.einsum("mj,mjd->md", w, x[idx])
    return PoincareSection(times=tc, points=pc, kind="stroboscopic",
                           reference_scale=_reference_scale(x), method=method)


def hyperplane_section(t: Sequence[float] | np.ndarray, states: Sequence | np.ndarray,
                       normal: Sequence[float], offset: float = 0.0, *,
                       direction: str = "positive", method: str = "cubic") -> PoincareSection:
    """Hyperplane section: states where ``normal . x = offset`` is crossed.

    ``direction``: 'positive' (normal . x increasing through offset), 'negative' or 'both'.
    ``method``: 'cubic' (root of the 4-point Lagrange interpolant of the samples, found by
    Newton from the linear estimate; states and time interpolated with the same weights)
    or 'linear'. For an autonomous flow choose the plane transversal to the flow (e.g.
    x = 0 with dx/dt > 0 for Rossler).
    """
    t, x = _as_states(t, states)
    nv = np.asarray(normal, dtype=float).ravel()
    require(nv.size == x.shape[1], f"normal must have {x.shape[1]} components, got {nv.size}")
    require(np.linalg.norm(nv) > 0, "normal must be non-zero")
    require(direction in ("positive", "negative", "both"),
            f"direction={direction!r} must be 'positive', 'negative' or 'both'")
    require(method in ("linear", "cubic"), f"method={method!r} must be 'linear' or 'cubic'")
    g = x @ nv - offset
    up = (g[:-1] < 0) & (g[1:] >= 0)
    down = (g[:-1] > 0) & (g[1:] <= 0)
    sel = up if direction == "positive" else down if direction == "negative" else (up | down)
    i = np.nonzero(sel)[0]
    n = t.size
    s = g[i] / (g[i] - g[i + 1])
    if method == "linear" or i.size == 0:
        tc = t[i] + s * (t[i + 1] - t[i])
        pc = x[i] + s[:, None] * (x[i + 1] - x[i])
    else:
        idx, shift = _nodes(i, n)
        gi = g[idx]                                          # (m, 4) at tau = -1..2 (+shift)
        tau = s + shift                                      # position in stencil coordinates
        lo, hi = shift.astype(float), shift + 1.0
        for _ in range(8):
            h = 1e-6
            f0 = np.sum(_lagrange4_weights(tau) * gi, axis=1)
            f1 = np.sum(_lagrange4_weights(tau + h) * gi, axis=1)
            deriv = (f1 - f0) / h
            step = np.where(deriv != 0, f0 / np.where(deriv != 0, deriv, 1.0), 0.0)
            tau = np.clip(tau - step, lo, hi)
        bad = ~np.isfinite(tau)
        tau[bad] = (s + shift)[bad]
        w = _lagrange4_weights(tau)
        tc = np.sum(w * t[idx], axis=1)
        pc = np.einsum("mj,mjd->md", w, x[idx])
    return PoincareSection(times=tc, points=pc, kind="hyperplane",
                           reference_scale=_reference_scale(x), method=method)


# --------------------------------------------------------------------------------------
# classification
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class SectionClassification(ResultMixin):
    """What the section points look like: periodic(n), closed curve, cloud, or too few."""

    #: "periodic" | "quasi_periodic" | "scattered" | "transient" | "insufficient_data"
    kind: str
    period: int | None         #: n for periodic (and the settling period for transient)
    confidence: float          #: in [0, 1]
    n_points: int
    reference_scale: float     #: size the spreads are measured against
    group_spread: np.ndarray   #: r(n) for n = 1..len (NaN where too few points)
    roughness: float           #: radius roughness of the angle-ordered curve (NaN if not tested)
    angular_coverage: float    #: fraction of angle bins visited (NaN if not tested)
    #: excess variance share of the 6 strongest lines of the sequence p_k (NaN if not tested)
    line_fraction: float
    settling_ratio: float      #: median distance to the period-n points, first vs last quarter
    cluster_centres: np.ndarray  #: (n, d) period-n points (empty unless periodic/transient)
    reasons: tuple[str, ...]


def _group_spread(p: np.ndarray, n: int) -> tuple[float, np.ndarray, np.ndarray]:
    """Median distance of p_k to the mean of its residue class k mod n; centres; distances."""
    m = p.shape[0]
    cls = np.arange(m) % n
    centres = np.zeros((n, p.shape[1]))
    np.add.at(centres, cls, p)
    centres /= np.bincount(cls, minlength=n)[:, None]
    dist = np.linalg.norm(p - centres[cls], axis=1)
    return float(np.median(dist)), centres, dist


def _group_spreads(p: np.ndarray, n_max: int) -> np.ndarray:
    """``[_group_spread(p, n)[0] for n in 1..n_max]`` in one compiled call (the same numbers).

    The kernel sums each residue class in index order (as ``np.add.at``), divides by the
    class size, and sums the squared deviations over the d < 8 coordinates sequentially (as
    ``np.linalg.norm(axis=1)`` does for short rows); for d >= 8 numpy's pairwise order is
    kept by the per-n loop.
    """
    p = np.ascontiguousarray(p, dtype=float)
    if p.shape[1] >= 8 or n_max < 1:
        return np.array([_group_spread(p, n)[0] for n in range(1, n_max + 1)], dtype=float)
    return _group_spreads_kernel(p, int(n_max))


@njit(cache=True)
def _group_spreads_kernel(p, n_max):  # pragma: no cover
    """Median distance to the residue-class mean for every n = 1..n_max (see _group_spreads)."""
    m, d = p.shape
    out = np.empty(n_max)
    centres = np.empty((n_max, d))
    dist = np.empty(m)
    for n in range(1, n_max + 1):
        for c in range(n):          # class c = rows c, c + n, c + 2n, ... in index order
            for j in range(d):
                centres[c, j] = 0.0
            cnt = 0
            for k in range(c, m, n):
                cnt += 1
                for j in range(d):
                    centres[c, j] += p[k, j]
            for j in range(d):
                centres[c, j] /= float(cnt)
            for k in range(c, m, n):
                sq = 0.0
                for j in range(d):
                    dev = p[k, j] - centres[c, j]
                    sq += dev * dev
                dist[k] = math.sqrt(sq)
        out[n - 1] = np.median(dist)
    return out


def _curve_metrics(p: np.ndarray, bins: int) -> tuple[float, float]:
    """(roughness, angular coverage) of points ordered by angle about their centroid."""
    q = p - p.mean(axis=0)
    if q.shape[1] == 1:
        return float("inf"), 0.0
    _, sv, vt = np.linalg.svd(q, full_matrices=False)
    if sv[1] <= 1e-12 * max(sv[0], 1e-300):
        return float("inf"), 0.0
    uv = (q @ vt[:2].T) / (sv[:2] / np.sqrt(q.shape[0]))   # whitened principal coordinates
    theta = np.arctan2(uv[:, 1], uv[:, 0])
    rho = np.hypot(uv[:, 0], uv[:, 1])
    r = rho[np.argsort(theta)]
    dr = np.abs(np.diff(np.concatenate([r, r[:1]])))
    roughness = float(np.median(dr) / max(np.median(r), 1e-300))
    hist = np.histogram(theta, bins=bins, range=(-np.pi, np.pi))[0]
    return roughness, float(np.mean(hist > 0))


def _circle_test(p: np.ndarray, roughness_tolerance: float, coverage_tolerance: float,
                 line_tolerance: float) -> tuple[bool, float, float, float, float]:
    """(is invariant circle, roughness, coverage, line fraction, radius trend) of points p.

    The trend is the ratio (>= 1) of the median distance to the centroid in the first and
    last of six consecutive blocks when the six block medians change monotonically, else 1:
    a slowly converging (or diverging) spiral looks like a circle otherwise.
    """
    m = p.shape[0]
    rough, cov = _curve_metrics(p, bins=int(min(32, max(8, m // 4))))
    lines = _sequence_line_fraction(p)
    d = np.linalg.norm(p - p.mean(axis=0), axis=1)
    trend = 1.0
    if m >= 12:
        med = np.array([np.median(b) for b in np.array_split(d, 6)])
        steps = np.diff(med)
        if np.all(steps > 0) or np.all(steps < 0):
            trend = float(max(med[0], med[-1]) / max(min(med[0], med[-1]), 1e-300))
    ok = (rough <= roughness_tolerance and cov >= coverage_tolerance and lines >= line_tolerance
          and trend <= 1.25)
    return ok, rough, cov, lines, trend


def _sequence_line_fraction(p: np.ndarray, n_lines: int = 6, half_width: int = 2) -> float:
    """Excess fraction of the variance of the point sequence p_k (as a series in k) carried
    by its ``n_lines`` strongest spectral lines (Hann window, +-half_width bins each).

    Iterates on an invariant circle are X(phi0 + k rho): a discrete spectrum at multiples of
    the rotation number, almost all power in a few lines. A chaotic sequence has a
    continuous spectrum. The raw fraction F is rescaled as (F - b) / (1 - b), b the share of
    bins under the masks, so a white sequence scores ~0 whatever the number of points.
    """
    q = p - p.mean(axis=0)
    w = np.hanning(q.shape[0] + 2)[1:-1]
    power = np.sum(np.abs(sfft.rfft(q * w[:, None], axis=0)) ** 2, axis=1)
    power[0] = 0.0
    total = power.sum()
    if total <= 0:
        return 1.0
    is_max = np.nonzero((power[1:-1] >= power[:-2]) & (power[1:-1] > power[2:]))[0] + 1
    top = is_max[np.argsort(power[is_max])[::-1][:n_lines]]
    mask = np.zeros(power.size, dtype=bool)
    for k in top:
        mask[max(k - half_width, 0):k + half_width + 1] = True
    frac = power[mask].sum() / total
    b = mask[1:].mean()
    return float(max(frac - b, 0.0) / (1.0 - b)) if b < 1 else 0.0


def classify_section(section: PoincareSection | np.ndarray, *, reference_scale: float | None = None,
                     max_period: int = 16, tolerance: float = 0.05, resolve_factor: float = 3.0,
                     min_cycles: int = 5, min_points: int = 128, roughness_tolerance: float = 0.15,
                     coverage_tolerance: float = 0.9, line_tolerance: float = 0.75
                     ) -> SectionClassification:
    """Classify Poincare-section points as periodic(n), quasi-periodic, scattered or transient.

    Parameters
    ----------
    section : a :class:`PoincareSection`, or an (m,) / (m, d) array of successive points
        (then ``reference_scale`` is required: the RMS size of the underlying trajectory or
        attractor, against which "a cluster" is judged; a logistic-map orbit on [0, 1] has
        scale ~0.3).
    max_period : largest n tested (needs >= ``min_cycles`` * n points).
    tolerance : a residue class is a point when its median spread is <= tolerance x scale.
        Noise of RMS sigma on the section points gives spreads ~1.2 sigma / scale (2-D), so
        the default 0.05 tolerates noise up to ~4 % of the trajectory size.
    resolve_factor : the chosen n must also have a spread within this factor of the
        smallest spread over all n (finer structure wins over a coarse match).
    min_points : fewest points for a quasi-periodic or scattered verdict.
    roughness_tolerance, coverage_tolerance, line_tolerance : the invariant-circle
        criteria: median relative radius jump between angle-neighbours, fraction of 2 pi
        covered, and the (excess) share of the sequence variance in its 6 strongest lines (iterates
        on an invariant circle, X(phi0 + k rho), have a discrete spectrum; a folded chaotic
        set such as Henon's passes the first two but not this one).
    """
    if isinstance(section, PoincareSection):
        p = section.points
        scale = section.reference_scale if reference_scale is None else float(reference_scale)
    else:
        p = np.asarray(section, dtype=float)
        if p.ndim == 1:
            p = p[:, None]
        require(p.ndim == 2, f"section points must be (m,) or (m, d), got {p.shape}")
        if reference_scale is None:
            raise AnalysisInputError("reference_scale (RMS size of the trajectory) is required "
                                     "for raw points; PoincareSection carries it")
        scale = float(reference_scale)
    require(np.isfinite(scale) and scale > 0, f"reference_scale={scale} must be > 0")
    require(np.all(np.isfinite(p)), "section points contain NaN or inf")
    require(int(max_period) == max_period and max_period >= 1,
            f"max_period={max_period} must be >= 1")
    require(0 < tolerance < 1, f"tolerance={tolerance} must be in (0, 1)")
    require(resolve_factor >= 1, f"resolve_factor={resolve_factor} must be >= 1")
    require(min_cycles >= 2, f"min_cycles={min_cycles} must be >= 2")
    m = p.shape[0]
    empty = np.zeros((0, p.shape[1]))

    def result(kind, period, conf, spreads, rough=np.nan, cov=np.nan, settle=np.nan,
               centres=empty, reasons=(), lines=np.nan):
        return SectionClassification(kind=kind, period=period,
                                     confidence=float(np.clip(conf, 0, 1)),
                                     n_points=m, reference_scale=scale, group_spread=spreads,
                                     roughness=float(rough), angular_coverage=float(cov),
                                     line_fraction=float(lines),
                                     settling_ratio=float(settle), cluster_centres=centres,
                                     reasons=tuple(reasons))

    n_test = min(int(max_period), m // min_cycles)
    spreads = np.full(int(max_period), np.nan)
    if n_test < 1:
        return result("insufficient_data", None, 0.0, spreads,
                      reasons=(f"{m} section points; need >= {min_cycles} to test period 1",))
    spreads[:n_test] = _group_spreads(p, n_test) / scale
    period = _choose_period(spreads[:n_test], tolerance, resolve_factor)
    if period is not None:
        _, centres, dist = _group_spread(p, period)
        q = max(m // 4, 1)
        first, last = np.median(dist[:q]), np.median(dist[-q:])
        settle = first / max(last, 1e-300)
        conf = 1.0 - (spreads[period - 1] / tolerance) ** 2
        if settle > 10.0 and first > 1e-3 * scale:
            return result("transient", period, min(1.0, np.log10(settle) / 2.0), spreads,
                          settle=settle, centres=centres,
                          reasons=(f"distance to the period-{period} points shrinks {settle:.0f}x "
                                   "over the record: still settling",))
        # small invariant circles around the period-n points (a weakly modulated orbit)?
        classes = [p[k::period] for k in range(period)]
        if (min(c.shape[0] for c in classes) >= min_points // 2
                and spreads[period - 1] >= 1e-4):
            tests = [_circle_test(c, roughness_tolerance, coverage_tolerance, line_tolerance)
                     for c in classes]
            if all(tst[0] for tst in tests):
                rough = max(tst[1] for tst in tests)
                cov = min(tst[2] for tst in tests)
                lines = min(tst[3] for tst in tests)
                c = (1.0 - (rough / roughness_tolerance) ** 2) * min(
                    1.0, (lines - line_tolerance) / (1.0 - line_tolerance) * 2.0)
                return result("quasi_periodic", None, c, spreads, rough, cov, settle=settle,
                              centres=centres, lines=lines,
                              reasons=(f"the {period} residue classes are small invariant "
                                       f"circles (spread {spreads[period - 1]:.2g} x scale): "
                                       "a torus around a period-"
                                       f"{period} orbit, not noise",))
        return result("periodic", period, conf, spreads, settle=settle, centres=centres,
                      reasons=(f"{period} residue classes with spread "
                               f"{spreads[period - 1]:.2g} x scale <= {tolerance}",))
    # not periodic over the whole record: settling into a period in the second half?
    half = p[m // 2:]
    n_half = min(int(max_period), half.shape[0] // min_cycles)
    if n_half >= 1:
        sp_half = _group_spreads(half, n_half) / scale
        ph = _choose_period(sp_half, tolerance, resolve_factor)
        if ph is not None:
            return result("transient", ph, 1.0 - (sp_half[ph - 1] / tolerance) ** 2, spreads,
                          centres=_group_spread(half, ph)[1],
                          reasons=(f"only the second half of the record is period-{ph}",))
    if m < min_points:
        return result("insufficient_data", None, 0.0, spreads,
                      reasons=(f"no period <= {n_test} and only {m} points; need {min_points} "
                               "to tell a closed curve from a cloud",))
    is_circle, rough, cov, lines, trend = _circle_test(p, roughness_tolerance, coverage_tolerance,
                                                       line_tolerance)
    if trend > 1.25:
        return result("transient", None, min(1.0, trend - 1.0), spreads, rough, cov, lines=lines,
                      reasons=(f"the points spiral: their distance to the centroid changes "
                               f"monotonically, {trend:.2f}x over the record",))
    if is_circle:
        conf = (1.0 - (rough / roughness_tolerance) ** 2) * min(1.0, (cov - 0.5) / 0.5)
        conf *= min(1.0, (lines - line_tolerance) / (1.0 - line_tolerance) * 2.0)
        return result("quasi_periodic", None, conf, spreads, rough, cov, lines=lines,
                      reasons=(f"points ordered by angle form a closed curve (roughness "
                               f"{rough:.3f} <= {roughness_tolerance}, coverage {cov:.2f}) "
                               f"with a discrete sequence spectrum (line fraction {lines:.3f})",))
    min_spread = float(np.nanmin(spreads[:n_test]))
    c_spread = min(1.0, max(0.0, min_spread / tolerance - 1.0))
    c_curve = 1.0 if cov < coverage_tolerance else min(1.0, max(
        rough / roughness_tolerance - 1.0, (line_tolerance - lines) / line_tolerance * 4.0, 0.0))
    return result("scattered", None, c_spread * c_curve, spreads, rough, cov, lines=lines,
                  reasons=(f"no period <= {n_test} (smallest spread {min_spread:.2g} x scale), "
                           f"not an invariant circle (roughness {rough:.3f}, coverage "
                           f"{cov:.2f}, sequence line fraction {lines:.3f})",))


def _choose_period(spreads: np.ndarray, tolerance: float, resolve_factor: float) -> int | None:
    """Smallest n with spread <= tolerance and within resolve_factor of the best spread."""
    best = float(np.min(spreads))
    ok = np.nonzero((spreads <= tolerance) & (spreads <= resolve_factor * best + 1e-6))[0]
    return int(ok[0] + 1) if ok.size else None

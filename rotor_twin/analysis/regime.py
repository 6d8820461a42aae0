"""Dynamic-regime classification: periodic(n), quasi-periodic, chaotic, transient, or unknown.

The classifier combines independent pieces of evidence, each of which votes for a regime
with a confidence in [0, 1] and a fixed weight:

=====================  ======  =========================================================
evidence               weight  vote
=====================  ======  =========================================================
Poincare section       1.0     periodic(n) / quasi_periodic / chaotic (scattered) /
                               transient (:func:`~rotor_twin.analysis.poincare.classify_section`)
spectral lines         0.6     periodic(n) (all line power at harmonics of f_forcing / n),
                               quasi_periodic (two incommensurate bases explain the lines),
                               chaotic (a continuum above the white-noise floor)
largest Lyapunov exp.  0.8     chaotic if lambda > tol + 2 sigma, regular if lambda < tol - 2 sigma
0-1 test K             0.8     chaotic if K >= 0.8, regular if K <= 0.2 (Gottwald & Melbourne 2009)
section dimension D2   0.4     periodic if D2 < 0.3, quasi-periodic if |D2 - 1| <= 0.1,
                               chaotic if D2 >= 1.15
=====================  ======  =========================================================

A *regular* vote supports periodic and quasi-periodic alike. The regime with the largest
weighted score wins; its confidence is that score over the total weight of the evidence
supplied (so disagreement lowers it). Below ``min_confidence`` the answer is
``undetermined``; a transient section overrides everything (the other tests assume a
stationary record); with no usable evidence the answer is ``insufficient_data``.
"""

from __future__ import annotations

import enum
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ._results import ResultMixin
from .combinations import label_combinations
from .errors import InsufficientDataError, require
from .poincare import SectionClassification, classify_section, stroboscopic_section
from .spectrum import (
    AmplitudeSpectrum,
    SpectralPeaks,
    _chi2_median,
    _kernel_envelope,
    amplitude_spectrum,
    find_peaks,
)

__all__ = [
    "Regime",
    "Evidence",
    "LineStructure",
    "RegimeResult",
    "line_structure",
    "classify_regime",
    "regime_from_signal",
]


class Regime(str, enum.Enum):  # noqa: UP042 - StrEnum would change str() and format() of a label
    """The regime labels (their ``.value`` is what ``to_dict`` writes)."""

    PERIODIC = "periodic"
    QUASI_PERIODIC = "quasi_periodic"
    CHAOTIC = "chaotic"
    TRANSIENT = "transient"
    UNDETERMINED = "undetermined"
    INSUFFICIENT_DATA = "insufficient_data"


WEIGHTS = {"section": 1.0, "spectrum": 0.6, "lyapunov": 0.8, "chaos01": 0.8,
           "section_dimension": 0.4}


@dataclass(frozen=True)
class Evidence(ResultMixin):
    """One vote: which regime a test supports, how sure it is, and why."""

    source: str          #: "section", "spectrum", "lyapunov", "chaos01", "section_dimension"
    vote: str            #: a Regime value or "regular" (periodic or quasi-periodic)
    period: int | None
    confidence: float    #: in [0, 1]
    weight: float
    detail: str


@dataclass(frozen=True)
class LineStructure(ResultMixin):
    """How the spectral lines of a signal are organised."""

    #: "harmonic" | "two_base" | "continuum" | "unexplained" | "no_lines"
    kind: str
    fundamental: float           #: f0 for harmonic (Hz), NaN otherwise
    period: int | None           #: forcing_frequency / f0 when forcing_frequency is given
    bases: tuple[float, ...]     #: the two bases for two_base
    explained_fraction: float    #: share of the line power explained by the structure
    line_fraction: float         #: line power / total power
    continuum_fraction: float    #: broadband power above the white floor / total power
    n_lines: int


def _explained_all(f: np.ndarray, f0s: np.ndarray, tol: np.ndarray, snr: np.ndarray,
                   lp: np.ndarray, line_power: float) -> list[tuple[float, float]]:
    """(explained power share, largest SNR of an unexplained line) for each fundamental f0 in
    ``f0s``: the element-wise tests done for all candidates in one pass; the sum and max stay
    per candidate, over the same lines."""
    if f0s.size == 0:
        return []
    h = np.rint(f[None, :] / f0s[:, None])
    ok_all = (h >= 1) & (np.abs(f[None, :] - h * f0s[:, None]) <= tol[None, :])
    out = []
    for ok in ok_all:
        worst = float(snr[~ok].max()) if not ok.all() else -np.inf
        out.append((float(lp[ok].sum() / line_power), worst))
    return out


def line_structure(spectrum: AmplitudeSpectrum, peaks: SpectralPeaks | None = None, *,
                   forcing_frequency: float | None = None, max_period: int = 16,
                   tolerance_bins: float = 0.2, explained_fraction: float = 0.98,
                   continuum_threshold: float = 0.05, strict_snr_db: float = 30.0
                   ) -> LineStructure:
    """Describe the line structure of a one-sided spectrum: harmonic, two-base, continuum.

    * harmonic: lines carrying ``explained_fraction`` of the line power sit at multiples
      h f0 (within ``tolerance_bins`` bins and 3 sigma of the interpolated line frequency:
      interpolated lines are accurate to ~0.01 bin, so a tight default is safe and keeps an
      incommensurate line 0.7 bin from 5/12 of the forcing from passing as period-12),
      f0 = forcing/n for
      the smallest n <= max_period (or, without forcing, the largest f0 = f_line/k).
      n is the subharmonic order: a period-n response to the forcing. The remaining
      (1 - explained_fraction) tolerates stray weak lines, but no unexplained line may stand
      ``strict_snr_db`` above the floor (a weak incommensurate line 30 dB up is real).
    * two_base: not harmonic, but combinations m fa + n fb (|m|+|n| <= 6) of the
      forcing (or strongest line) and the strongest unexplained line explain it:
      incommensurate lines, quasi-periodic.
    * continuum: the power outside the lines exceeds the white-noise floor (median of the
      off-line bins, which measurement noise sets) by ``continuum_threshold`` of the total:
      broadband energy near the lines, the spectral signature of chaos (or of random
      excitation, which the Poincare section tells apart).
    f0 candidates closer than 4 x tolerance are not tested (the resolution cannot tell them).
    """
    require(isinstance(spectrum, AmplitudeSpectrum) and spectrum.onesided,
            "spectrum must be a one-sided AmplitudeSpectrum")
    require(int(max_period) == max_period and max_period >= 1,
            f"max_period={max_period} must be >= 1")
    require(0 < explained_fraction <= 1,
            f"explained_fraction={explained_fraction} must be in (0, 1]")
    if forcing_frequency is not None:
        require(forcing_frequency > 0, f"forcing_frequency={forcing_frequency} must be > 0 Hz")
    if peaks is None:
        peaks = find_peaks(spectrum)
    df = spectrum.resolution
    f = np.array([p.frequency for p in peaks.peaks])
    a = np.array([p.amplitude for p in peaks.peaks])
    u = np.array([p.frequency_uncertainty for p in peaks.peaks])
    # power bookkeeping (per-bin power of an amplitude spectrum over-counts a line by ENBW)
    _, _, half_width = _kernel_envelope(spectrum._window_key)
    pb = 0.5 * spectrum.amplitudes ** 2 / spectrum.enbw_bins
    valid = np.ones(pb.size, dtype=bool)
    valid[: int(np.ceil(half_width))] = False
    total = float(pb[valid].sum())
    line_mask = np.zeros(pb.size, dtype=bool)
    hw = int(np.ceil(half_width)) + 1
    for p in peaks.peaks:
        line_mask[max(p.bin_index - hw, 0):p.bin_index + hw + 1] = True
    off = valid & ~line_mask
    lp = 0.5 * a ** 2
    line_power = float(lp.sum())
    dof = 2.0 * spectrum.n_segments
    white = float(np.median(pb[off])) * dof / _chi2_median(dof) if off.any() else 0.0
    continuum = max(float(pb[off].sum()) - white * int(off.sum()), 0.0) if off.any() else 0.0
    line_fraction = min(line_power / total, 1.0) if total > 0 else 0.0
    continuum_fraction = continuum / total if total > 0 else 0.0
    if f.size == 0:
        return LineStructure(kind="no_lines", fundamental=float("nan"), period=None, bases=(),
                             explained_fraction=0.0, line_fraction=line_fraction,
                             continuum_fraction=continuum_fraction, n_lines=0)
    tol = np.hypot(tolerance_bins * df, 3.0 * u)

    snr = np.array([p.snr_db for p in peaks.peaks])

    cands: list[tuple[float, int | None]]
    if forcing_frequency is not None:
        cands = [(forcing_frequency / n, n) for n in range(1, int(max_period) + 1)]
    else:
        order = np.argsort(-a)[:3]
        unnumbered: set[tuple[float, int | None]] = {
            (float(f[j]) / k, None) for j in order for k in range(1, int(max_period) + 1)}
        cands = sorted(unnumbered,
                       key=lambda c: -c[0])
    cands = [(f0, n) for f0, n in cands if f0 >= 4.0 * float(tol.max())]
    shares = _explained_all(f, np.array([f0 for f0, _ in cands], dtype=float), tol, snr, lp,
                            line_power)
    tested = [(f0, n, e, worst) for (f0, n), (e, worst) in zip(cands, shares)]
    harmonic = None
    if tested:
        best_e = max(e for _, _, e, _ in tested)
        # the first (largest f0 / smallest n) candidate that explains as much as the best:
        # a weak but significant subharmonic line decides between period 2 and period 4;
        # an unexplained line standing strict_snr_db above the floor is real, so it vetoes
        for f0, n, e, worst in tested:
            if e >= explained_fraction and e >= best_e - 1e-3 and worst < strict_snr_db:
                harmonic = (f0, n, e)
                break
    common: dict[str, Any] = dict(line_fraction=line_fraction,
                                  continuum_fraction=continuum_fraction, n_lines=int(f.size))
    if continuum_fraction >= continuum_threshold:
        return LineStructure(kind="continuum", fundamental=float("nan"), period=None, bases=(),
                             explained_fraction=harmonic[2] if harmonic else 0.0, **common)
    if harmonic is not None:
        return LineStructure(kind="harmonic", fundamental=float(harmonic[0]), period=harmonic[1],
                             bases=(), explained_fraction=harmonic[2], **common)
    fa = forcing_frequency if forcing_frequency is not None else float(f[np.argmax(a)])
    h = np.rint(f / fa)
    unexpl = ~((h >= 1) & (np.abs(f - h * fa) <= tol))
    if np.any(unexpl):
        fb = float(f[unexpl][np.argmax(a[unexpl])])
        labs = label_combinations(peaks, {"fa": fa, "fb": fb}, max_order=6,
                                  tolerance_bins=tolerance_bins)
        ok = np.array([lab.kind != "unexplained" for lab in labs.labels])
        e2 = float(lp[ok].sum() / line_power)
        if e2 >= explained_fraction:
            return LineStructure(kind="two_base", fundamental=float("nan"), period=None,
                                 bases=(float(fa), fb), explained_fraction=e2, **common)
    return LineStructure(kind="unexplained", fundamental=float("nan"), period=None, bases=(),
                         explained_fraction=0.0, **common)


@dataclass(frozen=True)
class RegimeResult(ResultMixin):
    """The regime verdict with its confidence and every vote behind it."""

    regime: Regime
    period: int | None          #: n of a periodic (or settling) regime
    confidence: float           #: in [0, 1]
    scores: dict                #: weighted score per regime
    evidence: tuple[Evidence, ...]
    reasons: tuple[str, ...]


def _section_vote(sec: SectionClassification) -> Evidence:
    vote = {"periodic": "periodic", "quasi_periodic": "quasi_periodic", "scattered": "chaotic",
            "transient": "transient", "insufficient_data": "insufficient_data"}[sec.kind]
    return Evidence(source="section", vote=vote, period=sec.period, confidence=sec.confidence,
                    weight=WEIGHTS["section"], detail="; ".join(sec.reasons))


def _spectrum_vote(ls: LineStructure, continuum_threshold: float = 0.05) -> Evidence:
    w = WEIGHTS["spectrum"]
    if ls.kind == "harmonic":
        return Evidence("spectrum", "periodic", ls.period, ls.explained_fraction, w,
                        f"{ls.explained_fraction:.3f} of the line power at harmonics of "
                        f"{ls.fundamental:.6g} Hz")
    if ls.kind == "two_base":
        return Evidence("spectrum", "quasi_periodic", None, ls.explained_fraction, w,
                        f"lines are combinations of {ls.bases[0]:.6g} and {ls.bases[1]:.6g} Hz")
    if ls.kind == "continuum":
        c = min(1.0, ls.continuum_fraction / (2.0 * continuum_threshold))
        return Evidence("spectrum", "chaotic", None, c, w,
                        f"broadband continuum carries {ls.continuum_fraction:.3f} of the power")
    return Evidence("spectrum", "undetermined", None, 0.0, w,
                    f"line structure '{ls.kind}' ({ls.n_lines} lines)")


def _threshold_vote(source: str, value: float, sigma: float, tol: float) -> Evidence:
    w = WEIGHTS[source]
    s = max(float(sigma), 1e-12 * max(abs(value), 1.0))
    z = (value - tol) / s
    if z > 2:
        return Evidence(source, "chaotic", None, min(1.0, z / 4.0), w,
                        f"lambda_max = {value:.4g} +- {sigma:.2g} > {tol:.3g}")
    if z < -2:
        return Evidence(source, "regular", None, min(1.0, -z / 4.0), w,
                        f"lambda_max = {value:.4g} +- {sigma:.2g} < {tol:.3g}")
    return Evidence(source, "undetermined", None, 0.0, w,
                    f"lambda_max = {value:.4g} +- {sigma:.2g} not separated from {tol:.3g}")


def classify_regime(*, section: SectionClassification | None = None,
                    lines: LineStructure | None = None, lyapunov: float | None = None,
                    lyapunov_uncertainty: float = 0.0, lyapunov_tolerance: float = 0.01,
                    chaos01_k: float | None = None, section_dimension: float | None = None,
                    min_confidence: float = 0.5) -> RegimeResult:
    """Combine the available evidence into one regime with a confidence (see module doc).

    Every argument is optional; pass what you have. ``lyapunov`` is the largest Lyapunov
    exponent in any unit, with ``lyapunov_uncertainty`` (1 sigma) and ``lyapunov_tolerance``
    (the "zero" band, same unit: e.g. 0.01/s for a flow in seconds, 0.01 per iteration for
    a map) ; ``chaos01_k`` the median K of the 0-1 test; ``section_dimension`` a correlation
    dimension of the Poincare-section points.
    """
    require(0 <= min_confidence <= 1, f"min_confidence={min_confidence} must be in [0, 1]")
    ev: list[Evidence] = []
    if section is not None:
        require(isinstance(section, SectionClassification),
                "section must come from classify_section")
        ev.append(_section_vote(section))
    if lines is not None:
        require(isinstance(lines, LineStructure), "lines must come from line_structure")
        ev.append(_spectrum_vote(lines))
    if lyapunov is not None and np.isfinite(lyapunov):
        require(lyapunov_uncertainty >= 0, "lyapunov_uncertainty must be >= 0")
        require(lyapunov_tolerance >= 0, "lyapunov_tolerance must be >= 0")
        ev.append(_threshold_vote("lyapunov", float(lyapunov), float(lyapunov_uncertainty),
                                  float(lyapunov_tolerance)))
    if chaos01_k is not None and np.isfinite(chaos01_k):
        k = float(chaos01_k)
        w = WEIGHTS["chaos01"]
        if k >= 0.8:
            ev.append(Evidence("chaos01", "chaotic", None, min(1.0, 0.5 + (k - 0.8) / 0.3), w,
                               f"0-1 test K = {k:.3f} >= 0.8"))
        elif k <= 0.2:
            ev.append(Evidence("chaos01", "regular", None, min(1.0, 0.5 + (0.2 - k) / 0.3), w,
                               f"0-1 test K = {k:.3f} <= 0.2"))
        else:
            ev.append(Evidence("chaos01", "undetermined", None, 0.0, w,
                               f"0-1 test K = {k:.3f} between 0.2 and 0.8"))
    if section_dimension is not None and np.isfinite(section_dimension):
        d = float(section_dimension)
        w = WEIGHTS["section_dimension"]
        if d < 0.3:
            ev.append(Evidence("section_dimension", "periodic", None, 1.0, w,
                               f"D2 = {d:.2f} < 0.3"))
        elif abs(d - 1.0) <= 0.1:
            ev.append(Evidence("section_dimension", "quasi_periodic", None, 0.7, w,
                               f"D2 = {d:.2f} ~ 1 (closed curve)"))
        elif d >= 1.15:
            ev.append(Evidence("section_dimension", "chaotic", None, min(1.0, d - 0.65), w,
                               f"D2 = {d:.2f} >= 1.15 (fractal set)"))
        else:
            ev.append(Evidence("section_dimension", "undetermined", None, 0.0, w, f"D2 = {d:.2f}"))

    usable = [e for e in ev if e.vote != "insufficient_data"]
    scores = {r.value: 0.0 for r in (Regime.PERIODIC, Regime.QUASI_PERIODIC, Regime.CHAOTIC)}
    reasons = [f"{e.source}: {e.vote} ({e.confidence:.2f}) - {e.detail}" for e in ev]
    if not usable:
        return RegimeResult(regime=Regime.INSUFFICIENT_DATA, period=None, confidence=0.0,
                            scores=scores, evidence=tuple(ev),
                            reasons=tuple(reasons) or ("no evidence supplied",))
    trans = [e for e in usable if e.vote == "transient"]
    if trans:
        e = trans[0]
        return RegimeResult(regime=Regime.TRANSIENT, period=e.period, confidence=e.confidence,
                            scores=scores, evidence=tuple(ev), reasons=tuple(reasons))
    total_w = sum(e.weight for e in usable)
    for e in usable:
        if e.vote in scores:
            scores[e.vote] += e.weight * e.confidence
        elif e.vote == "regular":
            scores["periodic"] += e.weight * e.confidence
            scores["quasi_periodic"] += e.weight * e.confidence
    best = max(scores, key=lambda k: scores[k])
    conf = scores[best] / total_w
    # regular votes count for both regular regimes: do not let them alone decide between them
    if best in ("periodic", "quasi_periodic") \
            and abs(scores["periodic"] - scores["quasi_periodic"]) < 1e-12:
        return RegimeResult(regime=Regime.UNDETERMINED, period=None, confidence=conf,
                            scores=scores, evidence=tuple(ev),
                            reasons=tuple(reasons + ["regular, but nothing tells periodic from "
                                                     "quasi-periodic"]))
    if conf < min_confidence:
        return RegimeResult(regime=Regime.UNDETERMINED, period=None, confidence=conf,
                            scores=scores, evidence=tuple(ev),
                            reasons=tuple(reasons + [f"best '{best}' has confidence {conf:.2f} "
                                                     f"< {min_confidence}"]))
    period = None
    if best == "periodic":
        periods = [(e.source, e.period) for e in usable if e.vote == "periodic" and e.period]
        if periods:
            period = periods[0][1]
            if len({p for _, p in periods}) > 1:
                reasons.append(f"period disagreement {periods}; reporting the {periods[0][0]}'s")
                conf *= 0.75
    return RegimeResult(regime=Regime(best), period=period, confidence=float(conf), scores=scores,
                        evidence=tuple(ev), reasons=tuple(reasons))


def regime_from_signal(t: Sequence[float] | np.ndarray, states, *, angle=None,
                       excitation_period: float | None = None, channel: int = 0,
                       segment_length: int | None = None, max_period: int = 16,
                       lyapunov: float | None = None, lyapunov_uncertainty: float = 0.0,
                       lyapunov_tolerance: float = 0.01, chaos01_k: float | None = None,
                       section_dimension: float | None = None,
                       min_confidence: float = 0.5) -> RegimeResult:
    """Section + spectrum + optional numbers -> :func:`classify_regime`, in one call.

    ``states`` (n, d) sampled uniformly at ``t``; ``angle`` (unwrapped shaft angle, rad) or
    ``excitation_period`` (s) defines the stroboscopic section and the forcing frequency;
    the spectrum is taken of ``states[:, channel]`` (Hann, ``segment_length`` samples, default
    the whole record). Not enough revolutions gives ``insufficient_data``.
    """
    t = np.asarray(t, dtype=float)
    x = np.asarray(states, dtype=float)
    if x.ndim == 1:
        x = x[:, None]
    require(0 <= channel < x.shape[1], f"channel={channel} must be in [0, {x.shape[1] - 1}]")
    sec = stroboscopic_section(t, x, angle, excitation_period=excitation_period)
    cls = classify_section(sec, max_period=max_period)
    if excitation_period is not None:
        f_force = 1.0 / excitation_period
    else:
        th = np.asarray(angle, dtype=float)
        f_force = abs(th[-1] - th[0]) / (2.0 * np.pi * (t[-1] - t[0]))
    fs = (t.size - 1) / (t[-1] - t[0])
    lines = None
    try:
        spec = amplitude_spectrum(x[:, channel], fs, segment_length=segment_length)
        if spec.resolution < f_force / (4.0 * max_period):
            lines = line_structure(spec, forcing_frequency=f_force, max_period=max_period)
    except InsufficientDataError:
        lines = None
    return classify_regime(section=cls, lines=lines, lyapunov=lyapunov,
                           lyapunov_uncertainty=lyapunov_uncertainty,
                           lyapunov_tolerance=lyapunov_tolerance, chaos01_k=chaos01_k,
                           section_dimension=section_dimension, min_confidence=min_confidence)

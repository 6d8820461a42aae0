"""Combination-frequency labels |sum_i c_i f_i| and combination-resonance detection.

With several base frequencies (two shaft speeds, a gear-mesh frequency, a bearing cage
frequency) a nonlinear drivetrain responds at integer combinations m f1 + n f2 + ...
(Nayfeh & Mook, 1979, "Nonlinear Oscillations", ch. 4-5: combination resonances arise
when such a combination sits near a natural frequency). Every line gets the *simplest*
combination within tolerance, simplest meaning the smallest complexity sum |c_i| (half-
integer coefficients, when allowed, cost an extra 1/2 each).

Ambiguity: when the bases are commensurate (or nearly, within the resolution), the same
line has several simple explanations, e.g. f2/f1 = 1.2 gives 6 f1 = 5 f2 and
5 f1 = 5 f2 - f1. A line is then reported as ``kind='ambiguous'`` with all candidates whose
complexity is within ``ambiguity_margin`` of the simplest one; no label is guessed.
"""

from __future__ import annotations

import functools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from ._results import ResultMixin
from .errors import require
from .spectrum import SpectralPeaks, _lines_of

__all__ = [
    "CombinationCandidate",
    "CombinationLabel",
    "CombinationLabels",
    "CombinationLine",
    "CombinationResonance",
    "label_combinations",
    "detect_combination_resonance",
]


@dataclass(frozen=True)
class CombinationCandidate(ResultMixin):
    """One combination sum_i c_i f_i that explains a line within tolerance."""

    label: str                        #: e.g. "2*f1+f2", "3*f2/2", "f2-f1"
    coefficients: tuple[float, ...]   #: c_i in the order of the bases
    predicted_frequency: float        #: sum_i c_i f_i (Hz)
    error_hz: float                   #: line frequency - predicted
    tolerance_hz: float               #: tolerance used for this candidate
    complexity: float                 #: sum |c_i| (+ 1/2 per half-integer coefficient)


@dataclass(frozen=True)
class CombinationLabel(ResultMixin):
    """Label of one line: harmonic, subharmonic, combination, ambiguous or unexplained."""

    frequency: float
    amplitude: float
    #: "harmonic" | "subharmonic" | "combination" | "ambiguous" | "unexplained"
    kind: str
    #: the simplest candidate; "a | b" when ambiguous; None when unexplained
    label: str | None
    coefficients: tuple[float, ...] | None   #: None when ambiguous or unexplained
    candidates: tuple[CombinationCandidate, ...]  #: all candidates within the ambiguity margin

    @property
    def ambiguous(self) -> bool:
        """True when several comparably simple combinations explain the line."""
        return self.kind == "ambiguous"


@dataclass(frozen=True)
class CombinationLabels(ResultMixin):
    """Combination labels of a set of lines against named base frequencies."""

    labels: tuple[CombinationLabel, ...]
    bases: dict               #: name -> frequency (Hz)
    base_uncertainty: dict    #: name -> 1-sigma (Hz)
    max_order: int
    half_integer: bool
    tolerance_bins: float
    ambiguity_margin: float
    resolution: float

    def of(self, frequency: float) -> CombinationLabel | None:
        """Label of the line closest to ``frequency``."""
        if not self.labels:
            return None
        return min(self.labels, key=lambda lab: abs(lab.frequency - frequency))


def _coefficient_grid(n_bases: int, max_complexity: float, half_integer: bool) -> np.ndarray:
    """All coefficient vectors (in halves if half_integer) with complexity <= max_complexity."""
    step = 0.5 if half_integer else 1.0
    kmax = int(np.floor(max_complexity / step))
    rng = np.arange(-kmax, kmax + 1) * step
    c = np.zeros((1, 0))
    for _ in range(n_bases):   # grow one base at a time, pruning on partial complexity
        c = np.concatenate([np.repeat(c, rng.size, axis=0),
                            np.tile(rng, c.shape[0])[:, None]], axis=1)
        c = c[_complexity(c) <= max_complexity + 1e-9]
    return c[np.any(c != 0, axis=1)]


def _complexity(c: np.ndarray) -> np.ndarray:
    half = np.abs(c - np.round(c)) > 0.25
    return np.sum(np.abs(c), axis=-1) + 0.5 * np.sum(half, axis=-1)


def _format_coef(c: float, name: str) -> str:
    if abs(c - round(c)) < 1e-9:
        ci = int(round(c))
        mag = abs(ci)
        return name if mag == 1 else f"{mag}*{name}"
    num = int(round(2 * abs(c)))
    return f"{name}/2" if num == 1 else f"{num}*{name}/2"


def _format(coefs: np.ndarray, names: Sequence[str]) -> str:
    terms = [(c, n) for c, n in zip(coefs, names) if c != 0]
    terms.sort(key=lambda cn: cn[0] < 0)   # positive terms first
    out = ""
    for i, (c, n) in enumerate(terms):
        body = _format_coef(c, n)
        if i == 0:
            out = ("-" if c < 0 else "") + body
        else:
            out += ("-" if c < 0 else "+") + body
    return out


def _kind(coefs: np.ndarray) -> str:
    nz = np.count_nonzero(coefs)
    if nz == 1:
        c = coefs[np.nonzero(coefs)[0][0]]
        return "harmonic" if abs(c - round(c)) < 1e-9 else "subharmonic"
    return "combination"


@functools.lru_cache(maxsize=32)
def _grid(n_bases: int, max_complexity: float, half_integer: bool
          ) -> tuple[np.ndarray, np.ndarray, np.ndarray, tuple[tuple[float, ...], ...]]:
    """Cached (coefficient grid, complexities, |grid|, rows as float tuples), read-only."""
    coefs = _coefficient_grid(n_bases, max_complexity, half_integer)
    cx = _complexity(coefs)
    abs_coefs = np.abs(coefs)
    for arr in (coefs, cx, abs_coefs):
        arr.setflags(write=False)
    return coefs, cx, abs_coefs, tuple(tuple(float(c) for c in row) for row in coefs)


@functools.lru_cache(maxsize=4096)
def _format_row(coefs: tuple[float, ...], names: tuple[str, ...]) -> str:
    """:func:`_format` of one coefficient row, cached."""
    return _format(np.asarray(coefs), names)


@functools.lru_cache(maxsize=4096)
def _kind_row(coefs: tuple[float, ...]) -> str:
    """:func:`_kind` of one coefficient row, cached."""
    return _kind(np.asarray(coefs))


def _checked_inputs(peaks, bases, base_uncertainty, max_order, half_integer, tolerance_bins,
                    ambiguity_margin, resolution):
    """The lines and the validated bases of :func:`label_combinations` (errors name the key)."""
    f, a, u, df, onesided = _lines_of(peaks, resolution)
    require(isinstance(bases, Mapping) and len(bases) >= 1,
            "bases must be a mapping name -> frequency (Hz) with at least one entry")
    names = [str(k) for k in bases]
    fb = np.array([float(bases[k]) for k in bases])
    require(np.all(np.isfinite(fb) & (fb > 0)),
            f"base frequencies {dict(bases)} must all be > 0 Hz")
    if isinstance(base_uncertainty, Mapping):
        sb = np.array([float(base_uncertainty.get(k, 0.0)) for k in bases])
    else:
        sb = np.full(fb.shape, float(base_uncertainty))
    require(np.all(sb >= 0), "base_uncertainty must be >= 0")
    require(int(max_order) == max_order and 1 <= max_order <= 20,
            f"max_order={max_order} must be an integer in [1, 20]")
    require(tolerance_bins >= 0, f"tolerance_bins={tolerance_bins} must be >= 0")
    require(ambiguity_margin >= 0, f"ambiguity_margin={ambiguity_margin} must be >= 0")
    require(len(names) <= 4 or not half_integer, "half_integer is supported for <= 4 bases")
    require(len(names) <= 6, "at most 6 base frequencies")
    return f, a, u, df, onesided, names, fb, sb


def _line_label(fi: float, ai: float, cands: tuple[CombinationCandidate, ...] | None,
                kind: str | None) -> CombinationLabel:
    """The label of one line from its candidates: none -> unexplained, several -> ambiguous,
    one -> that one, of ``kind``."""
    if not cands:
        return CombinationLabel(frequency=float(fi), amplitude=float(ai), kind="unexplained",
                                label=None, coefficients=None, candidates=())
    if len(cands) > 1:
        return CombinationLabel(frequency=float(fi), amplitude=float(ai), kind="ambiguous",
                                label=" | ".join(c.label for c in cands), coefficients=None,
                                candidates=cands)
    assert kind is not None  # one candidate: its kind is given
    return CombinationLabel(frequency=float(fi), amplitude=float(ai), kind=kind,
                            label=cands[0].label, coefficients=cands[0].coefficients,
                            candidates=cands)


def _labels_result(labels: list[CombinationLabel], names: list[str], fb: np.ndarray,
                   sb: np.ndarray, max_order, half_integer, tolerance_bins, ambiguity_margin,
                   df: float) -> CombinationLabels:
    """The :class:`CombinationLabels` of ``labels`` with the settings that made them."""
    return CombinationLabels(labels=tuple(labels), bases=dict(zip(names, fb.tolist())),
                             base_uncertainty=dict(zip(names, sb.tolist())),
                             max_order=int(max_order), half_integer=bool(half_integer),
                             tolerance_bins=float(tolerance_bins),
                             ambiguity_margin=float(ambiguity_margin), resolution=df)


def label_combinations(peaks: SpectralPeaks | Sequence[float], bases: Mapping[str, float], *,
                       base_uncertainty: Mapping[str, float] | float = 0.0, max_order: int = 6,
                       half_integer: bool = False, tolerance_bins: float = 0.5,
                       ambiguity_margin: float = 1.0, resolution: float | None = None
                       ) -> CombinationLabels:
    """Label every line with the simplest combination sum_i c_i f_i of the base frequencies.

    Parameters
    ----------
    peaks : :class:`SpectralPeaks` (from ``find_peaks``) or plain frequencies (Hz, then
        ``resolution`` is required). Lines of a one-sided spectrum are matched to |sum c f|;
        lines of a full spectrum keep their sign (backward whirl is a negative combination).
    bases : name -> base frequency (Hz), e.g. ``{"f1": 30.0, "f2": 36.0}`` or
        ``{"shaft_in": 25, "shaft_out": 13.9, "mesh": 575}``.
    base_uncertainty : 1-sigma of each base (Hz), e.g. ``ShaftSpeed.uncertainty_hz``;
        a combination's tolerance grows with sum |c_i| sigma_i.
    max_order : largest complexity searched (sum |c_i|); lines not explained up to it are
        'unexplained'. Keep it small (<= 8): the number of combinations, and hence of chance
        matches, grows as max_order^n_bases.
    half_integer : also allow c_i in steps of 1/2 (subharmonics such as f1/2, 3 f1/2).
    tolerance_bins : the frequency tolerance in bins; the tolerance of a candidate is
        ``sqrt((tolerance_bins*df)^2 + sigma_line^2 + (sum |c_i| sigma_i)^2)``. Lines closer
        than ~1 bin cannot be told apart, hence the default 0.5.
    ambiguity_margin : candidates within this complexity of the simplest one (searched up to
        max_order + margin) make the line ambiguous.

    Returns :class:`CombinationLabels`.
    """
    f, a, u, df, onesided, names, fb, sb = _checked_inputs(
        peaks, bases, base_uncertainty, max_order, half_integer, tolerance_bins,
        ambiguity_margin, resolution)

    coefs, cx, abs_coefs, coef_rows = _grid(len(names), max_order + ambiguity_margin,
                                            half_integer)
    pred = coefs @ fb
    spread = abs_coefs @ sb
    if onesided:
        keep = pred > 0          # one representative of +-c
        sel = np.nonzero(keep)[0]
        coefs, pred, cx, spread = coefs[keep], pred[keep], cx[keep], spread[keep]
    else:
        sel = np.arange(coefs.shape[0])
    key_names = tuple(names)
    # all lines at once: the same element-wise operations as one line at a time
    tol_all = np.sqrt(((tolerance_bins * df) ** 2 + u[:, None] ** 2) + spread[None, :] ** 2)
    target = np.abs(f) if onesided else f
    err_all = target[:, None] - pred[None, :]
    hit_all = (np.abs(err_all) <= tol_all) & (cx <= max_order + ambiguity_margin + 1e-9)[None, :]
    labels = []
    for i, (fi, ai) in enumerate(zip(f, a)):
        hit = np.nonzero(hit_all[i])[0]
        if hit.size:
            best = float(np.min(cx[hit]))
        if hit.size == 0 or best > max_order + 1e-9:
            labels.append(_line_label(fi, ai, None, None))
            continue
        err, tol = err_all[i], tol_all[i]
        near = hit[cx[hit] <= best + ambiguity_margin + 1e-9]
        if near.size > 1:
            near = near[np.lexsort((np.abs(err[near]), cx[near]))]
        cands = tuple(CombinationCandidate(label=_format_row(coef_rows[sel[j]], key_names),
                                           coefficients=coef_rows[sel[j]],
                                           predicted_frequency=float(pred[j]),
                                           error_hz=float(err[j]), tolerance_hz=float(tol[j]),
                                           complexity=float(cx[j])) for j in near)
        labels.append(_line_label(fi, ai, cands, _kind_row(coef_rows[sel[near[0]]])
                                  if len(cands) == 1 else None))
    return _labels_result(labels, names, fb, sb, max_order, half_integer, tolerance_bins,
                          ambiguity_margin, df)


# --------------------------------------------------------------------------------------
# combination resonance
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class CombinationLine(ResultMixin):
    """A non-synchronous combination line and the evidence for a combination resonance."""

    label: str
    frequency: float
    amplitude: float
    ratio: float                      #: amplitude / reference synchronous amplitude
    nearest_natural_frequency: float  #: NaN if no natural frequencies were given
    #: (f - fn) / fn of the nearest natural frequency (NaN if none)
    detuning: float
    near_natural: bool                #: within natural_tolerance (True if none were given)
    ambiguous: bool                   #: True if one of several candidates is a combination
    flagged: bool                     #: strong enough, near a natural frequency, unambiguous


@dataclass(frozen=True)
class CombinationResonance(ResultMixin):
    """Whether a combination resonance is present, with the lines behind the decision."""

    flagged: bool                     #: at least one unambiguous flagged line
    score: float                      #: largest ratio among flagged lines (0 if none)
    reference_amplitude: float        #: strongest synchronous (1X of a base) line
    reference_label: str | None
    lines: tuple[CombinationLine, ...]  #: every combination (and ambiguous) line, strongest first
    min_ratio: float
    natural_tolerance: float


def detect_combination_resonance(labels: CombinationLabels, *,
                                 natural_frequencies: Sequence[float] | None = None,
                                 min_ratio: float = 0.1, natural_tolerance: float = 0.05
                                 ) -> CombinationResonance:
    """Flag a combination resonance from labelled lines.

    A line is flagged when it is a combination of >= 2 bases (not a harmonic or
    subharmonic of one), its amplitude is at least ``min_ratio`` times the reference
    synchronous amplitude (the strongest 1X line of any base; if no 1X line was detected,
    the strongest harmonic, else the strongest line) and, when ``natural_frequencies``
    (Hz) are given, it lies within ``natural_tolerance`` (relative) of one of them, or
    within its own label tolerance, whichever is wider. Ambiguous lines with a combination
    candidate are listed with ``ambiguous=True`` but never flagged: resolve them with a finer
    resolution or a speed change. ``score`` (largest flagged ratio) is the number to feed a
    :class:`~rotor_twin.analysis.flags.Flag`.
    """
    require(isinstance(labels, CombinationLabels), "labels must come from label_combinations")
    require(min_ratio >= 0, f"min_ratio={min_ratio} must be >= 0")
    require(natural_tolerance >= 0, f"natural_tolerance={natural_tolerance} must be >= 0")
    fn = None
    if natural_frequencies is not None:
        fn = np.asarray(natural_frequencies, dtype=float).ravel()
        require(fn.size > 0 and np.all(fn > 0), "natural_frequencies must be > 0 Hz")

    def is_1x(lab: CombinationLabel) -> bool:
        return (lab.kind == "harmonic" and lab.coefficients is not None
                and max(abs(c) for c in lab.coefficients) == 1)

    ok = [lab for lab in labels.labels if np.isfinite(lab.amplitude)]
    ref = [lab for lab in ok if is_1x(lab)] or [lab for lab in ok if lab.kind == "harmonic"] or ok
    if ref:
        r = max(ref, key=lambda lab: lab.amplitude)
        ref_amp, ref_label = r.amplitude, r.label
    else:
        ref_amp, ref_label = float("nan"), None
    lines = []
    for lab in ok:
        if lab.kind == "combination":
            amb = False
            tol = lab.candidates[0].tolerance_hz
        elif lab.kind == "ambiguous" and any(_kind(np.array(c.coefficients)) == "combination"
                                             for c in lab.candidates):
            amb = True
            tol = max(c.tolerance_hz for c in lab.candidates)
        else:
            continue
        ratio = lab.amplitude / ref_amp if ref_amp > 0 else float("nan")
        if fn is not None:
            j = int(np.argmin(np.abs(fn - abs(lab.frequency))))
            nat = float(fn[j])
            det = (abs(lab.frequency) - nat) / nat
            near = abs(abs(lab.frequency) - nat) <= max(natural_tolerance * nat, tol)
        else:
            nat, det, near = float("nan"), float("nan"), True
        flagged = (not amb) and near and bool(ratio >= min_ratio)
        lines.append(CombinationLine(label=lab.label or "", frequency=lab.frequency,
                                     amplitude=lab.amplitude, ratio=float(ratio),
                                     nearest_natural_frequency=nat, detuning=float(det),
                                     near_natural=bool(near), ambiguous=amb, flagged=bool(flagged)))
    lines.sort(key=lambda ln: -ln.amplitude)
    flagged_ratios = [ln.ratio for ln in lines if ln.flagged]
    return CombinationResonance(flagged=bool(flagged_ratios),
                                score=float(max(flagged_ratios)) if flagged_ratios else 0.0,
                                reference_amplitude=float(ref_amp), reference_label=ref_label,
                                lines=tuple(lines), min_ratio=float(min_ratio),
                                natural_tolerance=float(natural_tolerance))

"""Combination labels m f1 + n f2 (with ambiguity) and combination-resonance flags."""

from __future__ import annotations

import json

import numpy as np
import pytest

from rotor_twin.analysis import (
    AnalysisInputError,
    amplitude_spectrum,
    detect_combination_resonance,
    find_peaks,
    label_combinations,
)

FS = 2000.0
T = np.arange(2 ** 16) / FS
F1 = 25.0


def _two_shaft(f2, comps, noise=0.0, seed=0):
    x = sum(a * np.cos(2 * np.pi * (m * F1 + n * f2) * T + 0.7 * m - 0.3 * n) for m, n, a in comps)
    if noise:
        x = x + noise * np.random.default_rng(seed).standard_normal(T.size)
    return find_peaks(amplitude_spectrum(x, FS, segment_length=2 ** 14))


COMPS = [(1, 0, 1.0), (0, 1, 0.8), (1, 1, 0.1), (2, -1, 0.05), (-1, 2, 0.07), (2, 0, 0.2),
         (3, -2, 0.03), (0, 3, 0.04)]


@pytest.mark.parametrize("noise", [0.0, 0.02])
def test_incommensurate_two_shaft_lines_are_labelled(noise):
    f2 = 0.9 * np.sqrt(2.0) * F1            # incommensurate ratio 1.2728
    peaks = _two_shaft(f2, COMPS, noise)
    labels = label_combinations(peaks, {"f1": F1, "f2": f2})
    assert len(labels.labels) == len(COMPS)
    for m, n, _ in COMPS:
        lab = labels.of(abs(m * F1 + n * f2))
        sign = 1 if m * F1 + n * f2 > 0 else -1
        assert lab.kind != "ambiguous" and lab.coefficients == (sign * m, sign * n), lab
    kinds = {labels.of(F1).kind, labels.of(2 * F1).kind, labels.of(F1 + f2).kind}
    assert kinds == {"harmonic", "combination"}
    assert labels.of(F1 + f2).label == "f1+f2"
    assert labels.of(2 * f2 - F1).label == "2*f2-f1"


def test_commensurate_ratio_1_2_reports_ambiguous_lines():
    f2 = 1.2 * F1                            # 6 f1 = 5 f2 = 150 Hz
    comps = [(1, 0, 1.0), (0, 1, 0.8), (1, 1, 0.1), (6, 0, 0.05), (2, 0, 0.2)]
    peaks = _two_shaft(f2, comps)
    labels = label_combinations(peaks, {"f1": F1, "f2": f2})
    coincident = labels.of(150.0)
    assert coincident.kind == "ambiguous" and coincident.ambiguous
    assert coincident.coefficients is None                       # nothing guessed
    cands = {c.label for c in coincident.candidates}
    assert {"6*f1", "5*f2"} <= cands
    # the simple lines are still unambiguous
    assert labels.of(F1 + f2).label == "f1+f2" and not labels.of(F1 + f2).ambiguous
    assert labels.of(2 * F1).label == "2*f1"
    # a slightly detuned ratio, resolved by the frequency resolution, is no longer ambiguous
    f2b = 1.2 * F1 + 0.4                     # 5 f2 = 152 Hz vs 6 f1 = 150 Hz: 16 bins apart
    peaks_b = _two_shaft(f2b, [(1, 0, 1.0), (0, 1, 0.8), (6, 0, 0.05)])
    lab_b = label_combinations(peaks_b, {"f1": F1, "f2": f2b}).of(150.0)
    assert lab_b.kind == "harmonic" and lab_b.label == "6*f1"


def test_speed_uncertainty_widens_the_tolerance():
    # the nominal speed is 0.3 % off: 3 f1 is 0.225 Hz (1.8 bins) away from the line
    df = FS / 2 ** 14
    f_line = 3 * F1 * 1.003
    tight = label_combinations([f_line], {"f1": F1}, resolution=df)
    assert tight.labels[0].kind == "unexplained"
    loose = label_combinations([f_line], {"f1": F1}, base_uncertainty=0.1, resolution=df)
    assert loose.labels[0].label == "3*f1"


def test_half_integer_coefficients():
    labels = label_combinations([12.5, 37.5, 62.5], {"f1": F1}, resolution=0.1, half_integer=True)
    assert [lab.label for lab in labels.labels] == ["f1/2", "3*f1/2", "5*f1/2"]
    assert all(lab.kind == "subharmonic" for lab in labels.labels)
    plain = label_combinations([12.5], {"f1": F1}, resolution=0.1)
    assert plain.labels[0].kind == "unexplained" and plain.labels[0].label is None


def test_signed_lines_of_a_full_spectrum_and_three_bases():
    bases = {"in": 25.0, "out": 13.7, "mesh": 575.0}
    freqs = [-25.0, 575.0 - 25.0, 575.0 + 2 * 13.7, 25.0 - 13.7]
    labels = label_combinations(freqs, bases, resolution=0.05)
    assert [lab.label for lab in labels.labels][:1] == ["-in"]
    assert labels.of(550.0).label == "mesh-in"
    assert labels.of(602.4).label == "2*out+mesh"   # positive terms first, in base order
    assert labels.of(11.3).label == "in-out"


def test_combination_resonance_flag():
    f2 = 0.9 * np.sqrt(2.0) * F1
    fn = F1 + f2 + 0.3                        # a natural frequency near f1 + f2
    strong = _two_shaft(f2, [(1, 0, 1.0), (0, 1, 0.8), (1, 1, 0.3), (2, -1, 0.02)])
    labels = label_combinations(strong, {"f1": F1, "f2": f2})
    res = detect_combination_resonance(labels, natural_frequencies=[10.0, fn, 200.0])
    assert res.flagged and res.score == pytest.approx(0.3, rel=0.01)
    assert res.reference_label == "f1"
    top = res.lines[0]
    assert top.label == "f1+f2" and top.flagged and top.near_natural
    assert top.detuning == pytest.approx((F1 + f2 - fn) / fn, rel=1e-3)
    assert not [ln for ln in res.lines if ln.label == "2*f1-f2"][0].flagged   # weak line
    # far from every natural frequency -> no flag; too weak -> no flag
    assert not detect_combination_resonance(labels, natural_frequencies=[10.0, 200.0]).flagged
    assert not detect_combination_resonance(labels, min_ratio=0.5).flagged
    json.dumps(res.to_dict(), allow_nan=False)


def test_ambiguous_combination_is_listed_not_flagged():
    f2 = 1.2 * F1                             # 5 f1 = 5 f2 - f1 = 125 Hz
    peaks = _two_shaft(f2, [(1, 0, 1.0), (0, 1, 0.8), (5, 0, 0.4)])
    labels = label_combinations(peaks, {"f1": F1, "f2": f2})
    assert labels.of(125.0).ambiguous
    res = detect_combination_resonance(labels, natural_frequencies=[125.0])
    assert not res.flagged
    assert any(ln.ambiguous and ln.frequency == pytest.approx(125.0, abs=0.01) for ln in res.lines)


def test_bad_input():
    with pytest.raises(AnalysisInputError, match="resolution"):
        label_combinations([10.0], {"f1": 1.0})
    with pytest.raises(AnalysisInputError, match="base frequencies"):
        label_combinations([10.0], {"f1": 0.0}, resolution=0.1)
    with pytest.raises(AnalysisInputError, match="max_order"):
        label_combinations([10.0], {"f1": 1.0}, resolution=0.1, max_order=0)

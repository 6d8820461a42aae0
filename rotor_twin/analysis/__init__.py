"""Diagnostics on numpy arrays: spectra, orders, combinations, Poincare sections, regimes, flags.

Pure numerics (numpy/scipy/numba, no ROS): the diagnostics node, the bag analyzer, the
report and a researcher's notebook call the same functions on the same arrays and read the
same result fields. Every function returns a small frozen dataclass with ``to_dict()``.
See ``docs/analysis.md`` for the API with units.
"""

from __future__ import annotations

from .chaos01 import Chaos01Result, chaos01_test, subsample_step
from .combinations import (
    CombinationCandidate,
    CombinationLabel,
    CombinationLabels,
    CombinationLine,
    CombinationResonance,
    detect_combination_resonance,
    label_combinations,
)
from .dimension import CorrelationDimensionResult, correlation_dimension, correlation_sum
from .embedding import (
    DelayResult,
    EmbeddingResult,
    as_series,
    autocorrelation,
    average_mutual_information,
    choose_delay,
    choose_embedding,
    delay_embed,
    dominant_period,
    false_nearest_neighbors,
    mean_period,
    theiler_nearest_neighbors,
)
from .errors import AnalysisError, AnalysisInputError, InsufficientDataError
from .flags import Flag, FlagTransition, FlagUpdate
from .lyapunov import LyapunovResult, compare_exponents, largest_lyapunov
from .orders import (
    OrderLabel,
    OrderLabels,
    OrderTrack,
    ShaftSpeed,
    Waterfall,
    angle_from_pulses,
    base_frequencies,
    estimate_shaft_speed,
    label_orders,
    order_spectrum,
    revolution_times,
    shaft_speed,
    shaft_speed_from_pulses,
    waterfall,
)
from .poincare import (
    PoincareSection,
    SectionClassification,
    classify_section,
    hyperplane_section,
    stroboscopic_section,
)
from .regime import (
    Evidence,
    LineStructure,
    Regime,
    RegimeResult,
    classify_regime,
    line_structure,
    regime_from_signal,
)
from .spectrum import (
    AmplitudeSpectrum,
    FullSpectrum,
    Peak,
    SpectralPeaks,
    WhirlComponents,
    amplitude_spectrum,
    find_peaks,
    full_spectrum,
)
from .window import RingBuffer, WindowData

__all__ = [
    # spectrum
    "AmplitudeSpectrum", "FullSpectrum", "Peak", "SpectralPeaks", "WhirlComponents",
    "amplitude_spectrum", "full_spectrum", "find_peaks",
    # orders and shaft speed
    "ShaftSpeed", "OrderLabel", "OrderLabels", "Waterfall", "OrderTrack", "shaft_speed",
    "shaft_speed_from_pulses", "estimate_shaft_speed", "base_frequencies", "revolution_times",
    "angle_from_pulses", "label_orders", "waterfall", "order_spectrum",
    # combinations
    "CombinationCandidate", "CombinationLabel", "CombinationLabels", "CombinationLine",
    "CombinationResonance", "label_combinations", "detect_combination_resonance",
    # poincare
    "PoincareSection", "SectionClassification", "stroboscopic_section", "hyperplane_section",
    "classify_section",
    # regime
    "Regime", "Evidence", "LineStructure", "RegimeResult", "line_structure", "classify_regime",
    "regime_from_signal",
    # largest Lyapunov exponent from a series
    "LyapunovResult", "largest_lyapunov", "compare_exponents",
    # delay embedding and neighbours
    "EmbeddingResult", "DelayResult", "as_series", "delay_embed", "mean_period",
    "dominant_period", "autocorrelation", "average_mutual_information", "choose_delay",
    "false_nearest_neighbors", "choose_embedding", "theiler_nearest_neighbors",
    # 0-1 test for chaos
    "Chaos01Result", "chaos01_test", "subsample_step",
    # correlation dimension
    "CorrelationDimensionResult", "correlation_dimension", "correlation_sum",
    # flags, online windows, errors
    "Flag", "FlagTransition", "FlagUpdate", "RingBuffer", "WindowData",
    "AnalysisError", "AnalysisInputError", "InsufficientDataError",
]

"""Argument checks shared by the analysis modules (one-line errors naming the argument)."""
from __future__ import annotations

import math

import numpy as np

from rotor_twin.analysis.errors import AnalysisInputError


def _check_int(value, name: str, lo: int, hi: int | None = None) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise AnalysisInputError(f"{name} must be an integer, got {value!r}")
    v = int(value)
    if v < lo or (hi is not None and v > hi):
        rng = f">= {lo}" if hi is None else f"in [{lo}, {hi}]"
        raise AnalysisInputError(f"{name} must be {rng}, got {v}")
    return v


def _check_positive(value, name: str) -> float:
    v = float(value)
    if not (math.isfinite(v) and v > 0.0):
        raise AnalysisInputError(f"{name} must be a finite number > 0, got {value!r}")
    return v

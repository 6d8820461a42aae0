"""Input checks shared by the analysis modules: arguments (one-line errors naming them) and
compiled one-pass checks of arrays (no temporaries, same answers as the numpy expressions)."""
from __future__ import annotations

import math

import numpy as np
from numba import njit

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


@njit(cache=True)
def _finite_and_increasing(t):  # pragma: no cover
    """(np.all(np.isfinite(t)), np.all(np.diff(t) > 0)) of a 1-D float array, no temporaries."""
    for i in range(t.size):
        if not math.isfinite(t[i]):
            return False, False
    return True, _strictly_increasing(t)


@njit(cache=True)
def _all_finite_2d(x):  # pragma: no cover
    """np.all(np.isfinite(x)) of a 2-D float array (any strides), without the temporary."""
    n, d = x.shape
    for i in range(n):
        for j in range(d):
            if not math.isfinite(x[i, j]):
                return False
    return True


@njit(cache=True)
def _strictly_increasing(a):  # pragma: no cover
    """np.all(np.diff(a) > 0) for a 1-D float array, without the temporary."""
    for i in range(a.size - 1):
        if not (a[i + 1] - a[i] > 0):
            return False
    return True

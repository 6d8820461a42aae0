"""Exception family of ``rotor_twin.analysis``."""

from __future__ import annotations

import numpy as np


class AnalysisError(Exception):
    """Base class of every error raised by ``rotor_twin.analysis``."""


class AnalysisInputError(AnalysisError, ValueError):
    """A parameter or input array is outside its allowed range (the message names it)."""


class InsufficientDataError(AnalysisError):
    """Too little data for the requested analysis (the message says how much is needed)."""


def require(condition: bool | np.bool_, message: str) -> None:
    """Raise :class:`AnalysisInputError` with ``message`` unless ``condition`` holds."""
    if not condition:
        raise AnalysisInputError(message)

"""Top-level error family of the application: each one becomes a one-line message in the CLI."""
from __future__ import annotations


class RotorTwinError(Exception):
    """Base of every error the CLI reports as one line."""


class ConfigError(RotorTwinError):
    """A scenario or parameter file is wrong: the message names the key and what is allowed."""


class ModelError(Exception):
    """Base of every error of a model's numerics (the CLI reports it as one line, exit code 3)."""

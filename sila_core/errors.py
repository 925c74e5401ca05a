"""Exceptions with one-line messages, so a CLI can print them and exit 2."""

from __future__ import annotations


class SiLaError(Exception):
    """Base of every error SiLa raises on bad input. Its message is one line."""


class ConfigError(SiLaError, ValueError):
    """A config value or key is invalid."""


class MotionError(SiLaError, ValueError):
    """A reference motion file or array is unusable."""


class ExtractionError(SiLaError):
    """Motion extraction from video or images failed."""


class PolicyError(SiLaError):
    """A saved policy cannot be loaded or does not fit the environment."""

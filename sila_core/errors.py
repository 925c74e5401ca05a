"""Exceptions with one-line messages, so a CLI can print them and exit 2."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import fields
from typing import Any


class SiLaError(Exception):
    """Base of every error SiLa raises on bad input. Its message is one line."""


def shown(value: Any, limit: int = 80) -> str:
    """repr(value) cut to `limit` characters, for error messages about untrusted input."""
    if isinstance(value, str) and len(value) > 4 * limit:
        value = value[: 4 * limit]  # never build the repr of a huge string
    if isinstance(value, int) and value.bit_length() > 4 * limit:
        return f"an integer of about {int(value.bit_length() * 0.30103)} digits"  # repr would refuse or crawl
    try:
        text = repr(value)
    except (ValueError, RecursionError):
        return f"a {type(value).__name__}"
    return text if len(text) <= limit else text[: limit - 3] + "..."


class ConfigError(SiLaError, ValueError):
    """A config value or key is invalid."""


def reject_unknown_keys(where: str, data: Mapping[str, Any], config_class: type) -> None:
    """Raise a ConfigError naming the keys of `data` that are not fields of `config_class`."""
    known = {f.name for f in fields(config_class)}
    unknown = set(data) - known
    if unknown:
        raise ConfigError(f"{where}: unknown key(s) {', '.join(sorted(unknown))}, expected some of {', '.join(sorted(known))}")


class MotionError(SiLaError, ValueError):
    """A reference motion file or array is unusable."""


class ExtractionError(SiLaError):
    """Motion extraction from video or images failed."""


class PolicyError(SiLaError):
    """A saved policy cannot be loaded or does not fit the environment."""

"""Shared helpers for the ``mis-theory`` sub-commands: errors, JSON output, parsing."""

from __future__ import annotations

import json
import math
import sys
from typing import Any

import numpy as np

__all__ = ["CLIError", "emit_json", "jsonable", "parse_agent_list", "parse_float_list"]


class CLIError(Exception):
    """A user error: printed to stderr, exit status 2. The message names the bad field."""

    def __init__(self, message: str, field: str | None = None) -> None:
        super().__init__(f"{field}: {message}" if field else message)
        self.field = field


def jsonable(value: Any) -> Any:
    """Convert numpy scalars/arrays and non-finite floats to strict-JSON values.

    ``inf`` becomes the string ``"inf"`` (``"-inf"``), NaN becomes ``None``: the output is
    always valid JSON (no ``Infinity`` tokens).
    """
    if isinstance(value, dict):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return [jsonable(v) for v in value.tolist()]
    if isinstance(value, (np.bool_, bool)):
        return bool(value)
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        v = float(value)
        if math.isnan(v):
            return None
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return v
    return value


def emit_json(obj: Any, stream: Any = None) -> None:
    """Print exactly one strict-JSON object on stdout (or ``stream``)."""
    stream = sys.stdout if stream is None else stream
    stream.write(json.dumps(jsonable(obj), allow_nan=False) + "\n")
    stream.flush()


def parse_float_list(text: str, field: str) -> list[float]:
    """Parse ``"-0.9,-0.6,0.0"`` into floats, naming ``field`` on error."""
    try:
        values = [float(t) for t in text.split(",") if t.strip() != ""]
    except ValueError:
        raise CLIError(f"expected comma-separated numbers, got {text!r}", field) from None
    if not values:
        raise CLIError("expected at least one number", field)
    if not all(math.isfinite(v) for v in values):
        raise CLIError(f"numbers must be finite, got {text!r}", field)
    return values


def parse_agent_list(
    text: str, allowed: tuple[str, ...] | list[str], field: str = "--agents"
) -> list[str]:
    """Parse ``"optimist,ucb1"`` into distinct agent names from ``allowed``, naming ``field``."""
    agents = [a.strip() for a in str(text).split(",") if a.strip()]
    if not agents:
        raise CLIError("give at least one agent", field)
    bad = [a for a in agents if a not in allowed]
    if bad:
        raise CLIError(f"unknown agent(s) {bad}; choose from {', '.join(allowed)}", field)
    if len(set(agents)) != len(agents):
        raise CLIError(f"agents must be distinct, got {agents}", field)
    return agents

"""Input errors and physics warnings shared by every module.

``InputError`` names the offending parameter and its valid range in one line; the CLI turns it
into exit code 2 without a traceback. ``PhysicsWarning`` flags input that is legal but
physically dubious (a self-locking cone, a blocker that does not block).
"""

from __future__ import annotations

import math
import warnings

import numpy as np


class InputError(ValueError):
    """Bad input: ``parameter`` is the name of the offending input."""

    def __init__(self, parameter: str, message: str):
        self.parameter = parameter
        super().__init__(f"{parameter}: {message}")


class PhysicsWarning(UserWarning):
    """Input that is accepted but is physically dubious."""


def warn(message: str) -> None:
    warnings.warn(message, PhysicsWarning, stacklevel=3)


def _as_array(name: str, value) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(name, f"must be a number, got {value!r}") from None
    if not np.all(np.isfinite(arr)):
        raise InputError(name, f"must be finite, got {value!r}")
    return arr


def require_positive(name: str, value, unit: str = ""):
    """Return ``value`` (scalar or array) if every entry is finite and > 0."""
    arr = _as_array(name, value)
    if np.any(arr <= 0):
        bad = arr[arr <= 0].flat[0] if arr.ndim else float(arr)
        raise InputError(name, f"must be > 0 {unit}".rstrip() + f", got {bad:g}")
    return value


def require_nonnegative(name: str, value, unit: str = ""):
    arr = _as_array(name, value)
    if np.any(arr < 0):
        bad = arr[arr < 0].flat[0] if arr.ndim else float(arr)
        raise InputError(name, f"must be >= 0 {unit}".rstrip() + f", got {bad:g}")
    return value


def require_range(name: str, value, low: float, high: float, unit: str = "",
                  low_open: bool = False, high_open: bool = False):
    """Check low <= value <= high (open ends where asked)."""
    arr = _as_array(name, value)
    lo_bad = arr <= low if low_open else arr < low
    hi_bad = arr >= high if high_open else arr > high
    if np.any(lo_bad | hi_bad):
        bad = arr[lo_bad | hi_bad].flat[0] if arr.ndim else float(arr)
        lb = "(" if low_open else "["
        hb = ")" if high_open else "]"
        rng = f"{lb}{low:g}, {high:g}{hb}" if math.isfinite(high) else f"{lb}{low:g}, inf)"
        raise InputError(name, f"must be in {rng} {unit}".rstrip() + f", got {bad:g}")
    return value

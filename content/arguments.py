"""Argument checks the library's public functions share: a wrong type is a TypeError that names
the argument, a value out of range a ConfigError (a ValueError), each one line."""

from __future__ import annotations

import math
import numbers
import os
from pathlib import Path

from snhc.content.errors import ConfigError


def path_argument(value: object, name: str) -> Path:
    """`value` as a Path; a TypeError naming `name` for anything that is not a path."""
    if isinstance(value, bytes):
        value = os.fsdecode(value)
    if not isinstance(value, str | os.PathLike):
        raise TypeError(f"{name} must be a path (str or os.PathLike), not "
                        f"{type(value).__name__}")
    return Path(value)


def positive_number(value: object, name: str, *, most: float = math.inf) -> float:
    """A finite number in (0, most]: a TypeError for a non-number, a ConfigError out of range."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):  # numpy's floats are
        raise TypeError(f"{name} must be a number, not {type(value).__name__}")
    number = float(value)
    if not (math.isfinite(number) and 0 < number <= most):
        limit = "" if math.isinf(most) else f" up to {most:g}"
        raise ConfigError(f"{name} {number:g} is not a positive number{limit}")
    return number


def finite_number(value: object, name: str, *, least: float = -math.inf) -> float:
    """A finite number, at least `least`: a TypeError for a non-number, a ConfigError else."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name} must be a number, not {type(value).__name__}")
    number = float(value)
    if not (math.isfinite(number) and number >= least):
        limit = "" if math.isinf(least) else f" at least {least:g}"
        raise ConfigError(f"{name} {number:g} is not a finite number{limit}")
    return number

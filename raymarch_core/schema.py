"""The small validation vocabulary of the scene loader.

Every check takes a raw TOML value and the key path it was found at
(``objects[2].children[0].radius``) and returns the parsed value, or raises
:class:`KeyPathError`.  The loader adds the file name and turns it into a
:class:`SceneError`, whose one-line message is what users see.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from typing import Any

from .limits import MAGNITUDE, SMALLEST_DIVISOR
from .vec import unit

Check = Callable[[Any, str], Any]


class KeyPathError(ValueError):
    """A bad value at a key path; the file name is added by the loader."""

    def __init__(self, path: str, expected: str, got: Any = ..., problem: str = "") -> None:
        self.path = path
        self.expected = expected
        self.got = got
        self.problem = problem
        super().__init__(self.describe())

    def describe(self) -> str:
        problem = f"{self.problem}; " if self.problem else ""
        text = f"{printable(self.path) or '(top level)'}: {problem}expected {self.expected}"
        if self.got is not ...:
            text += f", got {_show(self.got)}"
        return text


class SceneError(ValueError):
    """A scene file that cannot be used: the file, the key path and what was expected."""

    def __init__(self, file: str, path: str, expected: str, got: Any = ..., problem: str = "") -> None:
        self.file = file
        self.path = path
        self.expected = expected
        detail = KeyPathError(path, expected, got, problem).describe()
        super().__init__(f"{printable(file)}: {detail}")


PRINTED_MAX = 300
"""The most characters of one name, path or key a message shows (its start and its end)."""


def printable(text: str) -> str:
    """``text`` with control characters (terminal escapes, newlines) written as escapes,
    so that a name from a file cannot clear the screen or fake a line of output, and cut
    to PRINTED_MAX characters, so that a huge one cannot flood it."""
    if not text.isprintable():
        text = "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)
    if len(text) > PRINTED_MAX:
        text = f"{text[:200]}...({len(text) - 280} characters)...{text[-80:]}"
    return text


def _show(value: Any) -> str:
    try:
        text = repr(value)  # repr escapes control characters inside strings
    except RecursionError:
        return "a value nested too deeply to show"
    return printable(text if len(text) <= 60 else text[:57] + "...")


REQUIRED = object()
"""Marks a key that has no default."""


def number(value: Any, path: str) -> float:
    """A finite number of magnitude at most 1e18 (see limits.MAGNITUDE), as a float."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise KeyPathError(path, "a number", value)
    if isinstance(value, float) and not math.isfinite(value):
        raise KeyPathError(path, "a finite number", value)
    if abs(value) > MAGNITUDE:  # compared before float(): a 400-digit integer has no float
        shown = value if isinstance(value, float) else f"an integer of {len(str(abs(value)))} digits"
        raise KeyPathError(path, f"a number of magnitude at most {MAGNITUDE:g} (the float32 fast path "
                                 "must be able to square it)", shown)
    return float(value)


def positive(value: Any, path: str) -> float:
    x = number(value, path)
    if x <= 0.0:
        raise KeyPathError(path, "a positive number", value)
    return x


def divisor(value: Any, path: str) -> float:
    """A positive number that the shader may divide by: at least limits.SMALLEST_DIVISOR."""
    x = positive(value, path)
    if x < SMALLEST_DIVISOR:
        raise KeyPathError(path, f"a positive number of at least {SMALLEST_DIVISOR:g} (its reciprocal must stay "
                                 "finite in float32)", value)
    return x


def smooth_radius(value: Any, path: str) -> float:
    """0 (sharp) or a divisor (the shader writes 1 / (4 k))."""
    x = non_negative(value, path)
    return divisor(value, path) if x != 0.0 else 0.0


def non_negative(value: Any, path: str) -> float:
    x = number(value, path)
    if x < 0.0:
        raise KeyPathError(path, "a number >= 0", value)
    return x


def unit_interval(value: Any, path: str) -> float:
    x = number(value, path)
    if not 0.0 <= x <= 1.0:
        raise KeyPathError(path, "a number in [0, 1]", value)
    return x


def integer(minimum: int, limit=None) -> Check:
    """An integer >= minimum; with a :class:`~raymarch_core.limits.Limit`, also at most its value."""

    def check(value: Any, path: str) -> int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise KeyPathError(path, f"an integer >= {minimum}", value)
        if value < minimum:
            raise KeyPathError(path, f"an integer >= {minimum}", value)
        if limit is not None and value > limit.value:
            shown = value if value < 10**18 else f"an integer of {len(str(value))} digits"
            raise KeyPathError(path, limit.advice(), shown)
        return value

    return check


def boolean(value: Any, path: str) -> bool:
    if not isinstance(value, bool):
        raise KeyPathError(path, "true or false", value)
    return value


def choice(*options: str) -> Check:
    def check(value: Any, path: str) -> str:
        if value not in options:
            listed = ", ".join(f'"{o}"' for o in options)
            raise KeyPathError(path, f"one of {listed}", value)
        return value

    return check


def string(value: Any, path: str) -> str:
    if not isinstance(value, str):
        raise KeyPathError(path, "a string", value)
    return value


def vec3(value: Any, path: str) -> tuple[float, float, float]:
    if not isinstance(value, list) or len(value) != 3:
        raise KeyPathError(path, "an array of 3 numbers", value)
    x, y, z = (number(v, f"{path}[{k}]") for k, v in enumerate(value))
    return (x, y, z)


def positive_vec3(value: Any, path: str) -> tuple[float, float, float]:
    v = vec3(value, path)
    for k, c in enumerate(v):
        if c <= 0.0:
            raise KeyPathError(f"{path}[{k}]", "a positive number", value[k])
    return v


def direction(value: Any, path: str) -> tuple[float, float, float]:
    """A non-zero vector, returned normalised."""
    v = vec3(value, path)
    if v == (0.0, 0.0, 0.0):
        raise KeyPathError(path, "a non-zero vector", value)
    return unit(v)


def colour(value: Any, path: str) -> tuple[float, float, float]:
    rgb = vec3(value, path)
    for k, c in enumerate(rgb):
        if not 0.0 <= c <= 1.0:
            raise KeyPathError(f"{path}[{k}]", "a linear RGB value in [0, 1]", value[k])
    return rgb


def table(value: Any, path: str) -> Mapping[str, Any]:
    if not isinstance(value, dict):
        raise KeyPathError(path, "a table", value)
    return value


def read_table(value: Any, path: str, spec: Mapping[str, tuple[Check, Any]]) -> dict[str, Any]:
    """Check every key of a table against ``spec``: key -> (check, default or REQUIRED)."""
    raw = table(value, path)
    prefix = f"{path}." if path else ""
    for key in raw:
        if key not in spec:
            known = ", ".join(sorted(spec))
            raise KeyPathError(f"{prefix}{key}", f"one of the known keys: {known}", problem="unknown key")
    out: dict[str, Any] = {}
    for key, (check, default) in spec.items():
        if key in raw:
            out[key] = check(raw[key], f"{prefix}{key}")
        elif default is REQUIRED:
            raise KeyPathError(f"{prefix}{key}", "this required key")
        else:
            out[key] = default
    return out

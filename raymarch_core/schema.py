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
        text = f"{self.path or '(top level)'}: {problem}expected {self.expected}"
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
        super().__init__(f"{file}: {detail}")


def _show(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


REQUIRED = object()
"""Marks a key that has no default."""


def number(value: Any, path: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise KeyPathError(path, "a number", value)
    if not math.isfinite(value):
        raise KeyPathError(path, "a finite number", value)
    return float(value)


def positive(value: Any, path: str) -> float:
    x = number(value, path)
    if x <= 0.0:
        raise KeyPathError(path, "a positive number", value)
    return x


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


def integer(minimum: int) -> Check:
    def check(value: Any, path: str) -> int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise KeyPathError(path, f"an integer >= {minimum}", value)
        if value < minimum:
            raise KeyPathError(path, f"an integer >= {minimum}", value)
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
    x, y, z = vec3(value, path)
    n = math.sqrt(x * x + y * y + z * z)
    if n == 0.0:
        raise KeyPathError(path, "a non-zero vector", value)
    return (x / n, y / n, z / n)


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

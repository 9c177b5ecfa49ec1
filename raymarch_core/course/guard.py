"""Calling a learner's function safely: whatever it does, the grader says what happened in
one line, in the learner's terms, and goes on.

* a function that loops forever is stopped after a stated time (``GRADER_SECONDS``,
  10 s a check, or RAYMARCH_GRADER_SECONDS);
* ``sys.exit()`` inside it is caught, so a check can never end the grader with exit 0;
* what it returns is looked at before it is used: None (a missing ``return``), a text,
  a list of the wrong length, NaN, an integer too large for a float each get a sentence;
* an exception names the line of the learner's file it came from.
"""

from __future__ import annotations

import contextlib
import math
import os
import signal
import threading
import traceback
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path


def grader_seconds() -> float:
    try:
        return max(0.1, float(os.environ.get("RAYMARCH_GRADER_SECONDS", "10")))
    except ValueError:
        return 10.0


class TookTooLong(Exception):  # noqa: N818 - reads better where it is raised
    """The learner's function did not return in time."""


class WrongReturn(Exception):  # noqa: N818
    """The learner's function returned something of the wrong kind; the message says what."""


@dataclass(frozen=True)
class Foreign:
    """A value the learner's code returned that does not leave the grader's child process as
    it is (an object of its own class, a numpy array, a list too long to send): what it
    was, in words.  It is never a number, so the verdict says what it was instead."""

    what: str


@contextlib.contextmanager
def time_limit(seconds: float) -> Iterator[None]:
    """Raise TookTooLong in this (main) thread after ``seconds``."""
    if threading.current_thread() is not threading.main_thread() or not hasattr(signal, "setitimer"):
        yield  # pragma: no cover - the grader runs in the main thread
        return

    def expire(signum, frame):
        raise TookTooLong

    previous = signal.signal(signal.SIGALRM, expire)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0.0)
        signal.signal(signal.SIGALRM, previous)


def describe(value) -> str:
    """What a value is, as a learner would say it."""
    if value is None:
        return "None (a function that ends without `return` gives None)"
    if isinstance(value, Foreign):
        return value.what
    if isinstance(value, bool):
        return f"{value} (a truth value)"
    if isinstance(value, str):
        return f"the text {value[:40]!r}"
    if isinstance(value, int) and abs(value) > 1e300:
        return f"an integer of {len(str(abs(value)))} digits, too large for a float"
    if isinstance(value, float) and math.isnan(value):
        return "NaN (not a number: a 0/0 or an inf - inf somewhere)"
    if isinstance(value, tuple | list):
        return f"a {type(value).__name__} of {len(value)} item{'s' if len(value) != 1 else ''}"
    if isinstance(value, int | float):
        return repr(value)
    return f"a {type(value).__name__}"


def number(value, what: str) -> float:
    """``value`` as a float, or WrongReturn saying why it is not one."""
    if value.__class__ is float and value == value:  # the common case, first: a float, not NaN
        return value
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise WrongReturn(f"{what} returned {describe(value)}; expected a number")
    if (isinstance(value, int) and abs(value) > 1e300) or (isinstance(value, float) and math.isnan(value)):
        raise WrongReturn(f"{what} returned {describe(value)}; expected a number")
    return float(value)


def vector(value, what: str, size: int = 3) -> tuple[float, ...]:
    if value.__class__ is tuple and len(value) == size and all(v.__class__ is float and v == v for v in value):
        return value  # the common case, first: a tuple of floats, none NaN
    if not isinstance(value, tuple | list) or len(value) != size:
        raise WrongReturn(f"{what} returned {describe(value)}; expected {size} numbers, like (x, y, z)")
    return tuple(number(v, f"{what}'s item {k}") for k, v in enumerate(value))


def learner_line(err: BaseException, path: Path | None) -> str:
    """' (line N of FILE)' for the deepest frame of the learner's file, or ''."""
    if path is None:
        return ""
    frames = [f for f in traceback.extract_tb(err.__traceback__) if Path(f.filename).resolve() == path.resolve()]
    if not frames:
        return ""
    frame = frames[-1]
    return f" (line {frame.lineno} of {path.name}: {frame.line.strip()})" if frame.line else f" (line {frame.lineno})"

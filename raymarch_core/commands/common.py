"""What every command shares: exit codes, the one-line usage error, --size, --set, --workers, loading."""

from __future__ import annotations

import argparse
import sys
import time
import tomllib
from typing import Any

from ..paths import lesson_scenes
from ..schema import printable

FAILED = 1


BAD_INPUT = 2


MISSING_PART = 3


INTERRUPTED = 130


TERMINATED = 143


class UsageError(Exception):
    """Bad command-line input: reported in one line, exit code 2."""


def workers_count(text: str) -> int:
    """--workers N, the same check for every command: 1 <= N <= the stated limit."""
    from .. import limits

    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number of processes, got {printable(text)!r}") from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"expected at least 1 process, got {n}")
    if n > limits.WORKERS.value:
        raise argparse.ArgumentTypeError(f"expected {limits.WORKERS.advice()}, got {n}")
    return n


def parse_size(text: str, option: str = "--size") -> tuple[int, int]:
    """WIDTHxHEIGHT, within the stated limits (raymarch_core/limits.py)."""
    from .. import limits

    try:
        return limits.parse_size(text)
    except ValueError as err:
        raise UsageError(f"{option} {printable(text)}: {err}") from None


SET_KEY_MAX = 200
SET_KEY_PARTS = 16
"""--set keys: the longest and deepest taken (every setting is render.KEY or camera.KEY)."""


def parse_overrides(items: list[str], size: str | None) -> dict[str, Any]:
    """--set KEY=VALUE: VALUE is read as a TOML value, or as a bare string."""
    overrides: dict[str, Any] = {}
    for item in items:
        key, sep, text = item.partition("=")
        if not sep or not key:
            raise UsageError(f"--set {printable(item)}: expected KEY=VALUE, e.g. render.max_steps=64")
        if len(key) > SET_KEY_MAX or key.count(".") >= SET_KEY_PARTS:
            raise UsageError(f"--set {printable(key)}: expected a key of at most {SET_KEY_PARTS} parts and "
                             f"{SET_KEY_MAX} characters, e.g. render.max_steps (no setting is deeper)")
        try:
            value = tomllib.loads(f"v = {text}")["v"]
        except tomllib.TOMLDecodeError:
            value = text
        overrides[key.strip()] = value
    if size:
        overrides["render.width"], overrides["render.height"] = parse_size(size)
    return overrides


WARNINGS_SHOWN = 8
"""The most warnings a command prints before its work (a scene of a thousand nodes could fill
the screen with them, and hide the line that matters)."""


def load(path: str, overrides: dict[str, Any] | None = None, shown: int = WARNINGS_SHOWN):
    """The scene, its warnings printed (the first ``shown``, and how many more)."""
    from ..scene import load_scene

    scene = load_scene(path, overrides)
    for warning in scene.warnings[:shown]:
        print(f"raymarch: warning: {printable(path)}: {printable(warning)}", file=sys.stderr)
    if len(scene.warnings) > shown:
        print(f"raymarch: warning: {printable(path)}: {len(scene.warnings) - shown} more warnings "
              "(raymarch check lists them all)", file=sys.stderr)
    return scene


def render_timed(scene, workers: int | None, progress: bool | None, label: str, engine: str = "reference"):
    """Render once with ``engine`` (the registry's, see engines.py); (frame, seconds).  A progress
    bar on stderr when it is a terminal (the reference reports its rows)."""
    from ..engines.registry import render
    from ..progress import ProgressBar

    show = sys.stderr.isatty() if progress is None else progress
    bar = ProgressBar(label) if show and engine == "reference" else None
    start = time.perf_counter()
    try:
        frame = render(scene, engine, workers, bar)
    finally:
        if bar:
            bar.close()
    return frame, time.perf_counter() - start


def engine_name(engine: str, precision: str = "single") -> str:
    """--engine gl with --precision: the registry's gl-single or gl-double."""
    return f"gl-{precision}" if engine == "gl" else engine


def require(engine: str) -> None:
    """Refuse an engine this machine cannot run, with its reason (exit code 3)."""
    from ..engines.gl import GLUnavailableError
    from ..engines.registry import engine as find
    from ..extras import need

    found = find(engine)
    if found.extra:
        need(found.extra, command=f"--engine {engine}")
    reason = found.missing()
    if reason:
        raise GLUnavailableError(reason)


def printable_lines(text: str) -> str:
    """Each line with its control characters escaped (names come from the file)."""
    return "\n".join(printable(line) for line in text.splitlines())


def chosen_engines(args: argparse.Namespace) -> list[str]:
    from ..engines.registry import MARCHERS

    for engine in args.engines:
        if engine not in MARCHERS:
            raise UsageError(f"--engine {engine}: expected one of {', '.join(MARCHERS)}")
    return args.engines or list(MARCHERS)


__all__ = ["lesson_scenes"]

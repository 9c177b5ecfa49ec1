"""Where the project's own files are: the one place that knows the checkout's layout."""

from __future__ import annotations

from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
"""The checkout: scenes/, lessons/, docs/ beside raymarch_core/."""
SCENES = ROOT / "scenes"
LESSONS = ROOT / "lessons"
STRESS = SCENES / "stress"


def lesson_scenes() -> list[Path]:
    """The lesson scenes, in lesson order: scenes/lesson1/*.toml, then lesson2, ..."""
    return sorted(SCENES.glob("lesson*/*.toml"))

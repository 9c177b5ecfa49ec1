"""Where the project's own files are: the one place that knows the checkout's layout."""

from __future__ import annotations

import hashlib
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
"""The checkout: scenes/, lessons/, docs/ beside raymarch_core/."""
SCENES = ROOT / "scenes"
LESSONS = ROOT / "lessons"
STRESS = SCENES / "stress"


def lesson_scenes() -> list[Path]:
    """The lesson scenes, in lesson order: scenes/lesson1/*.toml, then lesson2, ..."""
    return sorted(SCENES.glob("lesson*/*.toml"))


def code_hash() -> str:
    """A hash of the source of raymarch_core and of the scenes: what a cached render (the
    workbook's, the check's reference picture) depends on; a change anywhere makes it anew."""
    digest = hashlib.sha256()
    files = [*(ROOT / "raymarch_core").rglob("*"), *(ROOT / "scenes").rglob("*.toml")]
    for path in sorted(files):
        if path.suffix in (".py", ".js", ".toml") and "__pycache__" not in path.parts:
            digest.update(path.relative_to(ROOT).as_posix().encode())
            digest.update(path.read_bytes())
    return digest.hexdigest()[:16]

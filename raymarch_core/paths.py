"""Where the project's own files are: the one place that knows the course's layout.

Two layouts, the same tree in each:

* **the checkout** (development): scenes/ and lessons/ at the top, beside raymarch_core/;
* **an install** (a wheel, pipx): the build copies them into the package, as
  raymarch_core/_course/scenes and raymarch_core/_course/lessons (setup.py), and they are
  found through importlib.resources.

Everything the project reads of its own (scenes, lessons, their exercises and solutions)
comes from ``COURSE``; nothing is ever written there: commands write into the current
folder or the one they are given.
"""

from __future__ import annotations

import hashlib
from importlib.resources import files
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent
"""raymarch_core itself."""
CHECKOUT = PACKAGE.parent
"""The folder that holds raymarch_core: the checkout, or site-packages in an install."""


def _course_root() -> Path:
    if (CHECKOUT / "scenes").is_dir() and (CHECKOUT / "lessons").is_dir():
        return CHECKOUT  # the checkout, or the page worker's unpacked raymarch.zip
    return Path(str(files("raymarch_core") / "_course"))  # an install: real files, as a wheel unpacks them


COURSE = _course_root()
"""The folder that holds scenes/ and lessons/: the checkout, or the package's copy."""
SCENES = COURSE / "scenes"
LESSONS = COURSE / "lessons"
STRESS = SCENES / "stress"
INSTALLED = COURSE != CHECKOUT
"""Whether this is an install (the course inside the package) rather than a checkout."""


def package_file(*parts: str) -> Path:
    """A file the package carries (course/live.js, course/web/...), through importlib.resources."""
    return Path(str(files("raymarch_core").joinpath(*parts)))


def lesson_scenes() -> list[Path]:
    """The lesson scenes, in lesson order: scenes/lesson1/*.toml, then lesson2, ..."""
    return sorted(SCENES.glob("lesson*/*.toml"))


def code_hash() -> str:
    """A hash of the source of raymarch_core and of the scenes: what a cached render (the
    workbook's, the check's reference picture) depends on; a change anywhere makes it anew."""
    digest = hashlib.sha256()
    sources = [("raymarch_core/" + path.relative_to(PACKAGE).as_posix(), path) for path in PACKAGE.rglob("*")
               if "_course" not in path.relative_to(PACKAGE).parts]
    sources += [("scenes/" + path.relative_to(SCENES).as_posix(), path) for path in SCENES.rglob("*.toml")]
    for name, path in sorted(sources):
        if path.suffix in (".py", ".js", ".toml") and "__pycache__" not in path.parts:
            digest.update(name.encode())
            digest.update(path.read_bytes())
    return digest.hexdigest()[:16]

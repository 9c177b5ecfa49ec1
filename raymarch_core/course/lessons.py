"""The workbook's lessons: their folders and scenes, and the grading of a learner's file.

Each lesson has an ``exercise.py`` the learner edits (the functions raise
NotImplementedError until written) and a ``solution.py``.  ``raymarch lesson N
--check [FILE]`` loads the file, grades each of the lesson's functions (exercises/:
named cases, random points, a diagnosis of the mistake; grading.py), and renders the
lesson's check scene with the learner's functions (mine.py) beside the reference.
"""

from __future__ import annotations

import contextlib
import importlib.util
import math
import sys
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType

from ..paths import LESSONS as LESSON_DIR
from ..paths import SCENES
from ..render import CHANNELS, Frame, Parts, render
from ..scene import Scene, load_scene
from .exercises import EXERCISES
from .grading import Verdict, grade
from .guard import TookTooLong, grader_seconds, learner_line, time_limit


@dataclass(frozen=True)
class Lesson:
    number: int
    folder: str
    title: str
    french: str
    """The seed's own title for it; "" for a lesson beyond the seed."""
    check: tuple[str, ...]
    """The scenes (under scenes/, most in scenes/checks/) that ``--check`` draws with the learner's functions, side by
    side: together they use every function the lesson grades, so that a mistake that changes
    an answer changes the picture (the lesson's README lists the few that cannot)."""
    cover: str = ""
    """The scene whose picture stands for the lesson in the workbook's index; "": its first."""

    @property
    def from_seed(self) -> bool:
        """One of the seed's lessons (their speed goals are theirs alone)."""
        return bool(self.french)

    @property
    def heading(self) -> str:
        """The title, with the seed's in brackets where it has one."""
        return f"{self.title} ({self.french})" if self.french else self.title

    @property
    def readme(self) -> str:
        """Where to read the lesson: lessons/0N_*/README.md in a checkout, its installed copy
        otherwise (or the workbook's page: raymarch workbook -o DIR)."""
        from ..paths import INSTALLED

        return str(self.path / "README.md") if INSTALLED else f"lessons/{self.folder}/README.md"

    @property
    def path(self) -> Path:
        return LESSON_DIR / self.folder

    @property
    def scenes(self) -> list[Path]:
        return sorted((SCENES / f"lesson{self.number}").glob("*.toml"))


LESSONS = [
    Lesson(1, "01_marcher", "The bare marcher", "Algorithme Ray Marching", ("checks/lesson1",)),
    Lesson(2, "02_sdf", "Signed distance functions", "SDF", ("checks/lesson2",)),
    Lesson(3, "03_light_and_shadow", "Normals, lighting and shadows", "Effet 3D et gestion des ombres",
           ("checks/lesson3_hard", "checks/lesson3_soft")),
    Lesson(4, "04_reflection", "Reflection", "Réflexion", ("lesson4/mirrors",)),
    Lesson(5, "05_csg", "Union, intersection, difference", "Union, intersection, différence",
           ("checks/lesson5_sharp", "checks/lesson5_smooth"), cover="sphere_union_cube"),
    Lesson(6, "06_beyond_the_seed", "Beyond the seed", "", ("checks/lesson6_shapes", "checks/lesson6_aa"),
           cover="workshop"),
]


class ExerciseError(ValueError):
    """The exercise file cannot be loaded (exit code 2)."""


def load_exercise(path: Path) -> ModuleType:
    """Load a learner's file; any problem is one line naming the file (and the line)."""
    if not path.is_file():
        raise ExerciseError(f"{path}: no such exercise file")
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as err:
        raise ExerciseError(f"{path}: cannot be read: {err}") from None
    if not text.strip():
        raise ExerciseError(f"{path}: the file is empty; start from the lesson's exercise.py")
    try:
        compile(text, str(path), "exec")
    except SyntaxError as err:
        raise ExerciseError(f"{path}:{err.lineno}: SyntaxError: {err.msg}" + (
            f": {err.text.strip()}" if err.text else "")) from None
    spec = importlib.util.spec_from_file_location(f"exercise_{abs(hash(str(path)))}", path)
    module = importlib.util.module_from_spec(spec)
    writes_bytecode = sys.dont_write_bytecode
    sys.dont_write_bytecode = True  # no __pycache__ beside a learner's file (an installed exercise.py too)
    try:
        with time_limit(grader_seconds()):
            spec.loader.exec_module(module)
    except TookTooLong:
        raise ExerciseError(f"{path}: loading it did not finish within {grader_seconds():g} s (a loop at the "
                            "top level of the file?)") from None
    except SystemExit as err:
        raise ExerciseError(f"{path}: it calls sys.exit({err.code!r}) while loading{learner_line(err, path)}"
                            ) from None
    except Exception as err:  # a learner's file may raise anything while loading
        raise ExerciseError(f"{path}: it does not load: {type(err).__name__}: {err}{learner_line(err, path)}"
                            ) from None
    finally:
        sys.dont_write_bytecode = writes_bytecode
    module.__grader_path__ = path
    return module


# --- the grading -----------------------------------------------------------------------


def grade_lesson(lesson: int, module: ModuleType) -> list[Verdict]:
    """Each of the lesson's functions in the learner's file, graded (see grading.py)."""
    exercises = EXERCISES[lesson]
    path = getattr(module, "__grader_path__", None)
    missing = [ex.name for ex in exercises if not callable(getattr(module, ex.name, None))]
    if missing:
        where = f"{path}: " if path else ""
        raise ExerciseError(
            f"{where}the file has no function {', '.join(missing)}: lesson {lesson}'s exercises are "
            f"{', '.join(ex.signature for ex in exercises)} (`raymarch lesson {lesson} --new DIR` adds their stubs "
            "to DIR/mymarcher.py)")
    verdicts = []
    for ex in exercises:
        with project_functions(module, ex.uses):
            verdicts.append(grade(ex, getattr(module, ex.name), path))
    return with_dependency_notes(verdicts)


@contextlib.contextmanager
def project_functions(module: ModuleType, names: tuple[str, ...]) -> Iterator[None]:
    """The learner's module with the project's own functions in place of ``names``, for as
    long as a function that calls them is graded: follow_mirrors is graded with the
    project's reflect, so its verdict is about itself alone (the picture keeps the
    learner's reflect)."""
    if not names:
        yield
        return
    from .exercises import exercise

    saved = {name: module.__dict__[name] for name in names if name in module.__dict__}
    for name in names:
        module.__dict__[name] = exercise(name).reference
    try:
        yield
    finally:
        for name in names:
            module.__dict__.pop(name, None)
        module.__dict__.update(saved)


def with_dependency_notes(verdicts: list[Verdict]) -> list[Verdict]:
    """Once, on a function graded with the project's version of another that failed: say so."""
    failed = {v.exercise.name for v in verdicts if not v.passed}
    for v in verdicts:
        before = [name for name in v.exercise.uses if name in failed]
        if before:
            names = ", ".join(before)
            v.note = " ".join(filter(None, [f"{v.exercise.name} was graded with the project's {names}, since yours "
                                                 "failed above; the picture uses yours.", v.note]))
    return verdicts


def check_scenes(lesson: Lesson, size: tuple[int, int]) -> list[Scene]:
    """The lesson's check scenes, each at its cell of the check picture: the whole ``size``
    for one scene, a quarter of it (a 2 x 2 grid) for two to four."""
    w, h = size if len(lesson.check) == 1 else (max(1, size[0] // 2), max(1, size[1] // 2))
    return [load_scene(SCENES / f"{name}.toml").with_render(width=w, height=h)
            for name in lesson.check]


LESSONS_OWN = Parts(plane_steps=False)
"""The reference drawn with the lessons' own loops, as a learner's picture is (render.Parts.plane_steps)."""


def check_picture(scenes: list[Scene], size: tuple[int, int], parts: Callable[[Scene], Parts] | None = None):
    """The check scenes rendered (with ``parts(scene)``, or the reference's) into one frame
    of ``size``: one scene fills it, more sit in a 2 x 2 grid (mosaic), the rest black."""
    frames = [render(scene, parts=LESSONS_OWN) if parts is None else render(scene, parts=parts(scene), fork=True)
              for scene in scenes]
    return frames[0] if len(frames) == 1 else mosaic(frames, size)


def reference_picture(lesson: Lesson, size: tuple[int, int], folder: Path) -> Frame:
    """The reference's check picture, kept in ``folder`` under a hash of the project's code
    and scenes and the size, so that a check after the first renders only the learner's."""
    from array import array

    from ..files import OutputError, atomic_path
    from ..paths import code_hash

    path = folder / f".reference-{code_hash()}-{lesson.number}-{size[0]}x{size[1]}.frame"
    w, h = size
    try:
        data = array("d", path.read_bytes())
        if len(data) == w * h * len(CHANNELS):
            return Frame(w, h, data)
    except OSError:
        pass
    frame = check_picture(check_scenes(lesson, size), size)
    try:
        folder.mkdir(parents=True, exist_ok=True)
        for old in folder.glob(f".reference-*-{lesson.number}-*.frame"):
            old.unlink(missing_ok=True)
        with atomic_path(path) as temporary:
            temporary.write_bytes(frame.data.tobytes())
    except (OSError, OutputError):  # a folder that cannot be written: no cache, the same picture
        pass
    return frame


def mosaic(frames: list[Frame], size: tuple[int, int]) -> Frame:
    """Up to four frames of a quarter of ``size`` each, in a 2 x 2 grid, left to right, top to
    bottom; two frames sit side by side in the middle row."""
    from array import array

    width, height = size
    n = len(CHANNELS)
    data = array("d", bytes(8 * n * width * height))
    for k, frame in enumerate(frames):
        x0, y0 = (k % 2) * (width // 2), (k // 2) * (height // 2) if len(frames) > 2 else height // 4
        for j in range(frame.height):
            row = (y0 + j) * width + x0
            data[n * row: n * (row + frame.width)] = frame.data[n * j * frame.width: n * (j + 1) * frame.width]
    for k in range(width * height):  # an empty cell: no hit, so Z is +inf there
        if data[k * n + 3] == 0.0:
            data[k * n + 4] = math.inf
    return Frame(width, height, data)

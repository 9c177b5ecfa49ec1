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
from collections.abc import Callable, Iterator
from dataclasses import dataclass, replace
from pathlib import Path
from types import ModuleType

from ..image import frame_array, srgb_encode, write_pixels
from ..paths import ROOT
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
    def path(self) -> Path:
        return ROOT / "lessons" / self.folder

    @property
    def scenes(self) -> list[Path]:
        return sorted((ROOT / "scenes" / f"lesson{self.number}").glob("*.toml"))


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
    return [load_scene(ROOT / "scenes" / f"{name}.toml").with_render(width=w, height=h)
            for name in lesson.check]


def check_picture(scenes: list[Scene], size: tuple[int, int], parts: Callable[[Scene], Parts] | None = None):
    """The check scenes rendered (with ``parts(scene)``, or the reference's) into one frame
    of ``size``: one scene fills it, more sit in a 2 x 2 grid (mosaic), the rest black."""
    frames = [render(scene, workers=1) if parts is None else render(scene, parts=parts(scene), fork=True)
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


# --- the "What goes wrong" pictures ---------------------------------------------------
SIZE = {"width": 160, "height": 120}


def scene(name: str, **render_settings):
    return load_scene(ROOT / "scenes" / f"{name}.toml").with_render(**SIZE, **render_settings)


def changed(right, wrong) -> int:
    """How many pixels' colour differs by more than 1/255 between two frame arrays."""
    import numpy as np

    return int((np.abs(right[..., :3] - wrong[..., :3]) > 1 / 255).any(axis=2).sum())


def pair(root: Path, folder: str, name: str, right, wrong):
    import numpy as np

    a, b = frame_array(right), frame_array(wrong)
    image = np.concatenate([srgb_encode(a[..., :3]), srgb_encode(b[..., :3])], axis=1)
    (root / folder / "images").mkdir(parents=True, exist_ok=True)
    write_pixels(image, root / folder / "images" / f"wrong-{name}.png", ("R", "G", "B"))
    return a, b


def what_goes_wrong(root: Path = ROOT / "lessons") -> list[str]:
    """Render the "What goes wrong" pairs into root/0N_*/images/wrong-*.png; return the figures."""

    figures = []
    # Lesson 1: too few steps leave the silhouette unresolved.
    right, wrong = pair(root, "01_marcher", "max-steps", render(scene("lesson1/sphere_mask", max_steps=64)),
                        render(scene("lesson1/sphere_mask", max_steps=6)))
    hits = int(right[..., 3].sum()), int(wrong[..., 3].sum())
    figures.append(f"lesson 1: max_steps 64 hits {hits[0]} pixels, max_steps 6 hits {hits[1]}")

    # Lesson 2: the seed's torus formula marched as if it were a distance.
    torus = scene("lesson2/implicit_torus")
    node = torus.objects[0]
    r1, r2 = node.major_radius, node.minor_radius

    def raw(x, y, z):  # the seed's (sqrt(x^2 + z^2) - r1)^2 + y^2 - r2^2, axis y, not divided by |grad f|
        ring = math.sqrt(x * x + z * z) - r1
        return ring * ring + y * y - r2 * r2

    right, wrong = pair(root, "02_sdf", "naive-torus", render(torus), render(torus, parts=Parts(sdf=raw)))
    differ = changed(right, wrong)
    figures.append(f"lesson 2: marched naively, {differ} of {160 * 120} pixels differ; mean steps "
          f"{right[..., 5].mean():.1f} (f / |grad f|) against {wrong[..., 5].mean():.1f} (raw f)")

    # Lesson 3: a normal step far too large rounds the box's edges.
    right, wrong = pair(root, "03_light_and_shadow", "normal-epsilon", render(scene("lesson3/soft_shadows")),
                        render(scene("lesson3/soft_shadows", normal_epsilon=0.1)))
    differ = changed(right, wrong)
    figures.append(f"lesson 3: normal_epsilon 0.1 changes {differ} pixels (the box's edges and the sphere's rim)")

    # Lesson 4: ping-pong mirrors, 1 bounce against 64.
    mirrors = "stress/parallel_mirrors"
    right, wrong = pair(root, "04_reflection", "ping-pong", render(scene(mirrors, max_bounces=64)),
                        render(scene(mirrors, max_bounces=1)))
    brightest = right[..., :3].max(), wrong[..., :3].max()
    figures.append(f"lesson 4: brightest channel {brightest[0]:.3f} with 64 bounces, {brightest[1]:.3f} with 1")

    # Lesson 5: smooth against sharp CSG: the seam becomes a fillet.
    sharp = scene("lesson5/smooth_blend")
    def unsmooth(node):
        if not node.children:
            return node
        return replace(node, smooth=0.0, children=tuple(unsmooth(c) for c in node.children))

    sharp = replace(sharp, objects=tuple(unsmooth(o) for o in sharp.objects))
    right, wrong = pair(root, "05_csg", "sharp-seams", render(scene("lesson5/smooth_blend")), render(sharp))
    differ = changed(right, wrong)
    figures.append(f"lesson 5: without smoothing, {differ} pixels change (the seams)")
    figures += beyond_the_seed(root)
    return figures


def beyond_the_seed(root: Path) -> list[str]:
    """Lesson 6's pairs: the twist undivided, the repeat's own cell only, no AO, no AA."""
    import numpy as np

    from ..compile import scene_root
    from .exercises.lesson6 import repeat_point
    from .mine import learner_sdf

    figures = []
    folder = "06_beyond_the_seed"
    # The twist not divided by its bound: rays pass through the box (they miss it, or stop on a farther layer).
    twist = scene("stress/twist_bound")
    naive = replace(twist, objects=tuple(replace(o, divide=False) for o in twist.objects))
    right, wrong = pair(root, folder, "twist-undivided", render(twist), render(naive))
    hit = right[..., 3] > 0.5
    through = hit & ((wrong[..., 3] < 0.5) | (wrong[..., 4] > right[..., 4] + 0.01))
    figures.append(f"lesson 6: the twist undivided, {int(through.sum())} of {int(hit.sum())} rays that meet the box "
                   "pass through it")

    # A repeat evaluated in the point's own cell only, with its child off the cell's centre.
    grid = scene("gallery/repeat")
    one_cell = learner_sdf(scene_root(grid), lambda name: repeat_point if name == "repeat_point" else None)
    right, wrong = pair(root, folder, "repeat-own-cell", render(grid), render(grid, parts=Parts(sdf=one_cell)))
    differ = changed(right, wrong)
    figures.append(f"lesson 6: the repeat's own cell only, with the child off its centre: {differ} pixels change")

    # Ambient occlusion off, then on.
    occluded = scene("lesson6/repeat_occlusion")
    right, wrong = pair(root, folder, "no-occlusion", render(occluded),
                        render(replace(occluded, render=replace(occluded.render, ambient_occlusion=None))))
    darker = (wrong[..., :3] - right[..., :3]).max(axis=2)
    figures.append(f"lesson 6: ambient occlusion darkens {int((darker > 1 / 255).sum())} pixels, by up to "
                   f"{darker.max():.3f}")

    # Anti-aliasing: the same edges at 1 and at 3 x 3 rays a pixel, enlarged 4 times.
    right = frame_array(render(scene("lesson6/antialias")))
    wrong = frame_array(render(scene("lesson6/antialias", samples=1)))
    crop = (slice(34, 74), slice(66, 116))  # the sphere's right side and the box's top left corner
    image = np.concatenate([srgb_encode(wrong[crop][..., :3]), srgb_encode(right[crop][..., :3])], axis=1)
    image = image.repeat(4, axis=0).repeat(4, axis=1)
    write_pixels(image, root / folder / "images" / "edge-before-after.png", ("R", "G", "B"))
    differ = changed(right, wrong)
    figures.append(f"lesson 6: 3 x 3 rays a pixel change {differ} pixels, all on the edges")
    return figures

"""The workbook's lessons: their folders and scenes, and the grader of their exercises.

Each lesson has an ``exercise.py`` the learner edits (the functions raise
NotImplementedError until written) and a ``solution.py``.  ``raymarch lesson N
--check [FILE]`` loads the file, compares each function with the reference at many
test points (the first failing point is shown with the expected and the actual
value, and a hint), and renders the lesson's check scene with the learner's function
in place of the reference's (``render.Parts``), beside the reference render.
"""

from __future__ import annotations

import importlib.util
import math
import random
from collections.abc import Callable, Iterator
from dataclasses import dataclass, replace
from functools import partial
from pathlib import Path
from types import ModuleType

from .. import csg, light, march, reflect
from ..compile import compile_distance
from ..image import frame_array, srgb_encode, write_pixels
from ..paths import ROOT
from ..render import Parts, render
from ..scene import Scene, load_scene
from ..sdf import Box, Sphere
from .guard import TookTooLong, WrongReturn, describe, grader_seconds, learner_line, number, time_limit, vector


@dataclass(frozen=True)
class Lesson:
    number: int
    folder: str
    title: str
    french: str
    check_scene: str

    @property
    def path(self) -> Path:
        return ROOT / "lessons" / self.folder

    @property
    def scenes(self) -> list[Path]:
        return sorted((ROOT / "scenes" / f"lesson{self.number}").glob("*.toml"))


LESSONS = [
    Lesson(1, "01_marcher", "The bare marcher", "Algorithme Ray Marching", "lesson1/sphere_mask"),
    Lesson(2, "02_sdf", "Signed distance functions", "SDF", "lesson5/sphere_union_cube"),
    Lesson(3, "03_light_and_shadow", "Normals, lighting and shadows", "Effet 3D et gestion des ombres",
           "lesson3/shadows"),
    Lesson(4, "04_reflection", "Reflection", "Réflexion", "lesson4/mirrors"),
    Lesson(5, "05_csg", "Union, intersection, difference", "Union, intersection, différence",
           "lesson5/sphere_difference_cube"),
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


# --- the checks ------------------------------------------------------------------------

@dataclass
class Outcome:
    name: str
    passed: bool
    detail: str
    hint: str = ""


def close(a, b, tolerance: float) -> bool:
    if isinstance(a, tuple | list):
        return len(a) == len(b) and all(close(x, y, tolerance) for x, y in zip(a, b, strict=True))
    if isinstance(a, bool) or isinstance(b, bool):
        return a == b
    return abs(a - b) <= tolerance * max(1.0, abs(b))


def check(name: str, learner: Callable, reference: Callable, cases: Iterator[tuple], tolerance: float,
          hint: str, show: Callable[[tuple], str] = repr, path: Path | None = None) -> Outcome:
    """Compare the learner's function with the reference on each case; the first wrong one
    is shown.  Whatever the learner's code does (hang, exit, raise, return nonsense), the
    outcome is one line (see guard.py)."""
    count = 0
    args: tuple = ()
    try:
        with time_limit(grader_seconds()):
            for args in cases:
                expected = reference(*args)
                try:
                    actual = shaped(learner(*args), expected, name)
                except NotImplementedError:
                    return Outcome(name, False, "not written yet (it raises NotImplementedError)")
                except (TookTooLong, WrongReturn):
                    raise
                except SystemExit as err:
                    return Outcome(name, False, f"called sys.exit({err.code!r}) at {show(args)}"
                                                f"{learner_line(err, path)}: the grader stopped it; return a "
                                                "value instead")
                except Exception as err:
                    return Outcome(name, False, f"raised {type(err).__name__}: {err} at {show(args)}"
                                                f"{learner_line(err, path)}")
                if not close(actual, expected, tolerance):
                    return Outcome(name, False, f"wrong at {show(args)}: expected {fmt(expected)}, "
                                                f"got {fmt(actual)}", hint)
                count += 1
    except TookTooLong:
        return Outcome(name, False, f"did not return within {grader_seconds():g} s at {show(args)} (an endless "
                                    "loop? the grader stopped it; RAYMARCH_GRADER_SECONDS sets the limit)")
    except WrongReturn as err:
        return Outcome(name, False, f"{err} (at {show(args)})")
    return Outcome(name, True, f"ok ({count} test points)")


def shaped(actual, expected, name: str):
    """The learner's value, checked to be of the reference's kind (guard.WrongReturn if not)."""
    if isinstance(expected, bool):
        if not isinstance(actual, bool | int):
            raise WrongReturn(f"{name} returned {describe(actual)}; expected True or False")
        return bool(actual)
    if isinstance(expected, tuple):
        if not isinstance(actual, tuple | list) or len(actual) != len(expected):
            raise WrongReturn(f"{name} returned {describe(actual)}; expected {len(expected)} values, like "
                              f"{fmt(expected)}")
        return tuple(shaped(a, e, f"{name}'s item {k}") for k, (a, e) in enumerate(zip(actual, expected,
                                                                                         strict=True)))
    return number(actual, name)


def point_sdf(f: Callable) -> Callable:
    """An SDF for the learner's code that takes a point, sdf((x, y, z)), or its coordinates,
    sdf(x, y, z): both styles are in the lessons' texts."""

    def sdf(*args):
        p = args[0] if len(args) == 1 else args
        return f(*p)

    return sdf


def fmt(value) -> str:
    if isinstance(value, tuple | list):
        return "(" + ", ".join(fmt(v) for v in value) + ")"
    return f"{value:.6g}" if isinstance(value, float) else repr(value)


def points(n: int, spread: float = 2.0, seed: int = 1) -> list[tuple[float, float, float]]:
    rng = random.Random(seed)
    return [tuple(rng.uniform(-spread, spread) for _ in range(3)) for _ in range(n)]


def units(n: int, seed: int = 2) -> list[tuple[float, float, float]]:
    out = []
    for p in points(3 * n, 1.0, seed):
        norm = math.sqrt(sum(v * v for v in p))
        if norm > 0.1:
            out.append(tuple(v / norm for v in p))
    return out[:n]


SPHERE = ((0.2, -0.1, 0.3), 0.9)
BOX = ((0.1, 0.2, -0.1), (0.7, 0.4, 0.5))


def reference_march(sdf, origin, direction, max_steps, epsilon, max_distance):
    t, _, status = march.march(lambda x, y, z: sdf((x, y, z)), origin, direction, max_steps, epsilon, max_distance)
    return (t, True) if status == march.HIT else (0.0, False)


def learner_march(fn):
    def wrapped(sdf, origin, direction, max_steps, epsilon, max_distance):
        value = fn(sdf, origin, direction, max_steps, epsilon, max_distance)
        if not isinstance(value, tuple | list) or len(value) != 2:
            raise WrongReturn(f"march returned {describe(value)}; expected two values: (t, hit)")
        t, hit = value
        return (number(t, "march's t"), True) if hit else (0.0, False)

    return wrapped


def checks(lesson: int, ex: ModuleType) -> list[Outcome]:
    missing = [n for n in EXERCISES[lesson] if not callable(getattr(ex, n, None))]
    if missing:
        raise ExerciseError(f"the exercise file has no function {', '.join(missing)}")
    grade = partial(check, path=getattr(ex, "__grader_path__", None))
    if lesson == 1:
        sphere = compile_distance(Sphere(center=SPHERE[0], radius=SPHERE[1]))

        def rays():  # from the eye toward the sphere, some hitting, some missing
            for d in units(300):
                direction = _unit(tuple(0.3 * d[k] + (0.0, 0.0, -1.0)[k] for k in range(3)))
                yield (point_sdf(sphere), (0.0, 0.0, 5.0), direction, 256, 1e-4, 100.0)

        return [grade("march", learner_march(ex.march), reference_march, rays(), 1e-3,
                      "step by d, t = t + d; a hit is d < epsilon; stop with a miss once t >= max_distance",
                      show=lambda a: f"the ray from {fmt(a[1])} along {fmt(a[2])}")]
    if lesson == 2:
        sphere = compile_distance(Sphere(center=SPHERE[0], radius=SPHERE[1]))
        box = compile_distance(Box(center=BOX[0], half_size=BOX[1]))
        return [
            grade("sdf_sphere", ex.sdf_sphere, lambda p, c, r: sphere(*p), ((p, *SPHERE) for p in points(400)),
                  1e-9, "|p - c| - r: the length of p - c, less the radius", show=lambda a: f"p = {fmt(a[0])}"),
            grade("sdf_box", ex.sdf_box, lambda p, c, b: box(*p), ((p, *BOX) for p in points(400)), 1e-9,
                  "q = |p - c| - b per axis; |max(q, 0)| + min(max(q.x, q.y, q.z), 0): inside, the second term "
                  "makes it negative", show=lambda a: f"p = {fmt(a[0])}"),
        ]
    if lesson == 3:
        f = compile_distance(Box(center=BOX[0], half_size=BOX[1]))
        near = [p for p in points(600, 1.2, 3) if abs(f(*p)) > 0.05][:300]
        return [grade("estimate_normal", ex.estimate_normal,
                      lambda sdf, p, h: light.estimate_normal(sdf, p, h, (0.0, 0.0, 1.0)),
                      ((point_sdf(f), p, 1e-4) for p in near), 1e-6,
                      "central differences f(p + h e) - f(p - h e) on each axis, then divide by the length",
                      show=lambda a: f"p = {fmt(a[1])}")]
    if lesson == 4:
        pairs = list(zip(units(300, 4), units(300, 5), strict=True))
        return [grade("reflect", ex.reflect, reflect.reflect, pairs, 1e-12,
                      "r = d - 2 (d . n) n", show=lambda a: f"d = {fmt(a[0])}, n = {fmt(a[1])}")]
    rng = random.Random(6)
    pairs = [(rng.uniform(-2, 2), rng.uniform(-2, 2)) for _ in range(300)]
    return [grade(name, getattr(ex, name), getattr(csg, name), pairs, 0.0, hint, show=lambda a: f"(a, b) = {fmt(a)}")
            for name, hint in (("union", "the nearer surface: min(a, b)"),
                               ("intersection", "inside both: max(a, b)"),
                               ("difference", "inside a, outside b: max(a, -b)"))]


def _unit(v):
    n = math.sqrt(sum(x * x for x in v))
    return tuple(x / n for x in v)


EXERCISES = {1: ["march"], 2: ["sdf_sphere", "sdf_box"], 3: ["estimate_normal"], 4: ["reflect"],
             5: ["union", "intersection", "difference"]}


def learner_parts(lesson: int, ex: ModuleType, scene: Scene) -> Parts:
    """The renderer's parts with the learner's function in place of the reference's."""
    if lesson == 1:
        def step(sdf, o, d, max_steps, epsilon, max_distance, relative=False, before=0.0):
            t, hit = learner_march(ex.march)(point_sdf(sdf), o, d, max_steps, epsilon, max_distance)
            return t, 0, march.HIT if hit else march.MISS

        return Parts(march=step)
    if lesson == 2:
        union = scene.objects[0]
        (a, b) = union.children
        sphere, box = (a, b) if a.type_name == "sphere" else (b, a)  # the check scene: a sphere and a box
        return Parts(sdf=lambda x, y, z: min(ex.sdf_sphere((x, y, z), sphere.center, sphere.radius),
                                             ex.sdf_box((x, y, z), box.center, box.half_size)))
    if lesson == 3:
        def normal(sdf, p, h, fallback):
            n = vector(ex.estimate_normal(point_sdf(sdf), p, h), "estimate_normal")
            return tuple(n) if any(n) else fallback

        return Parts(estimate_normal=normal)
    if lesson == 4:
        return Parts(reflect=lambda d, n: tuple(ex.reflect(d, n)))
    node = scene.objects[0]
    first, second = (compile_distance(c) for c in node.children)
    return Parts(sdf=lambda x, y, z: ex.difference(first(x, y, z), second(x, y, z)))


def check_scene(lesson: Lesson, size: tuple[int, int]) -> Scene:
    return load_scene(ROOT / "scenes" / f"{lesson.check_scene}.toml").with_render(width=size[0], height=size[1])


# --- the "What goes wrong" pictures ---------------------------------------------------
SIZE = {"width": 160, "height": 120}


def scene(name: str, **render_settings):
    return load_scene(ROOT / "scenes" / f"{name}.toml").with_render(**SIZE, **render_settings)


def pair(root: Path, folder: str, name: str, right, wrong):
    import numpy as np

    a, b = frame_array(right), frame_array(wrong)
    image = np.concatenate([srgb_encode(a[..., :3]), srgb_encode(b[..., :3])], axis=1)
    (root / folder / "images").mkdir(parents=True, exist_ok=True)
    write_pixels(image, root / folder / "images" / f"wrong-{name}.png", ("R", "G", "B"))
    return a, b


def what_goes_wrong(root: Path = ROOT / "lessons") -> list[str]:
    """Render the "What goes wrong" pairs into root/0N_*/images/wrong-*.png; return the figures."""
    import numpy as np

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
    differ = int((np.abs(right[..., :3] - wrong[..., :3]) > 1 / 255).any(axis=2).sum())
    figures.append(f"lesson 2: marched naively, {differ} of {160 * 120} pixels differ; mean steps "
          f"{right[..., 5].mean():.1f} (f / |grad f|) against {wrong[..., 5].mean():.1f} (raw f)")

    # Lesson 3: a normal step far too large rounds the box's edges.
    right, wrong = pair(root, "03_light_and_shadow", "normal-epsilon", render(scene("lesson3/soft_shadows")),
                        render(scene("lesson3/soft_shadows", normal_epsilon=0.1)))
    differ = int((np.abs(right[..., :3] - wrong[..., :3]) > 1 / 255).any(axis=2).sum())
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
    differ = int((np.abs(right[..., :3] - wrong[..., :3]) > 1 / 255).any(axis=2).sum())
    figures.append(f"lesson 5: without smoothing, {differ} pixels change (the seams)")
    return figures

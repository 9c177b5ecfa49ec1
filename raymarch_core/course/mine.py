"""The learner's own marcher: the functions of their file, put together into a renderer.

A learner's file (a lesson's ``exercise.py``, or the ``mymarcher.py`` that grows lesson by
lesson) defines some of the course's functions: ``pixel_ray``, ``march``, ``sdf_box``,
``lambert``, ``reflect``, ``union``...  ``assemble`` builds the renderer's ``Parts`` from
them: each part the file defines is the learner's, each one it does not is the project's
own, and the assembly says which was which.  The image loop, the scene loader and the
materials are always the project's; so is any node no exercise covers (the seed's
implicit torus, smooth intersection and difference).

With every function of the six lessons written, the learner's marcher renders every
lesson scene as the reference does (tests/test_mymarcher.py checks it).
"""

from __future__ import annotations

import ast
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from types import ModuleType

from .. import axes
from ..camera import make_view
from ..compile import scene_root
from ..march import HIT, MISS
from ..nodes import SDF, Node
from ..render import Parts
from ..scene import Scene
from ..transform import rotation_matrix, transformed
from .grading import point_sdf
from .guard import number, vector

# --- which functions a scene needs -----------------------------------------------------

LEAVES = {"sphere": "sdf_sphere", "box": "sdf_box", "plane": "sdf_plane", "torus": "sdf_torus",
          "capsule": "sdf_capsule"}
SHARP = {"union": "union", "intersection": "intersection", "difference": "difference"}
UNARY = {"round": "op_round", "onion": "op_onion", "repeat": "repeat_point", "twist": "twist_bound"}
"""Lesson 6's operators: the learner writes the distance (round, onion), the point (repeat)
or the bound (twist); the rest of the node is the project's."""


def needed(scene: Scene) -> list[str]:
    """The course functions that rendering this scene calls, in the lessons' order."""
    names = ["camera_frame", "pixel_ray", "march"]
    r = scene.render
    stack = list(scene.objects)
    if len(scene.objects) > 1:
        names.append("union")
    while stack:
        node = stack.pop()
        stack.extend(node.children)
        names.append(_node_function(node))
        if node.has_transform:
            names.append("transformed")
    if r.shading in ("normals", "lit"):
        names.append("estimate_normal")
    if r.shading == "lit" and scene.lights:
        names += ["lambert", "blinn_phong"]
        if r.shadows != "none":
            names.append(f"{r.shadows}_shadow")
    if r.shading == "lit" and r.max_bounces > 0 and any(m.reflectivity > 0.0 for m in scene.materials):
        names += ["reflect", "follow_mirrors"]
    if r.shading == "lit" and r.ambient_occlusion is not None:
        names.append("ambient_occlusion")
    if r.samples > 1:
        names.append("sub_pixels")
    from .exercises import EXERCISES

    order = [ex.name for exercises in EXERCISES.values() for ex in exercises]
    return sorted({n for n in names if n}, key=lambda n: order.index(n) if n in order else len(order))


def _node_function(node: Node) -> str:
    kind = node.type_name
    if kind == "torus" and getattr(node, "formula", "exact") != "exact":
        return "the implicit torus"
    if kind in LEAVES:
        return LEAVES[kind]
    if kind in UNARY:
        return UNARY[kind]
    if kind in SHARP:
        smooth = getattr(node, "smooth", 0.0) > 0.0
        if not smooth:
            return SHARP[kind]
        return "smooth_union" if kind == "union" else f"smooth {kind}"
    return kind


# --- the assembly ------------------------------------------------------------------------


@dataclass
class Assembly:
    parts: Parts
    yours: list[str] = field(default_factory=list)
    """The learner's functions this scene's render calls."""
    project: list[str] = field(default_factory=list)
    """What it needs that the file does not define: the project's own."""


def assemble(module: ModuleType, scene: Scene, upto: int = 6, leave_out: frozenset[str] = frozenset()) -> Assembly:
    """The renderer's parts with the learner's functions wherever the file defines them,
    from lessons 1 to ``upto``; a stub not written yet counts as not defined, and so does
    each function in ``leave_out`` (those that crashed when graded)."""
    from .exercises import EXERCISES

    allowed = {ex.name for n, exercises in EXERCISES.items() if n <= upto for ex in exercises} - leave_out

    def mine(name: str) -> Callable | None:
        f = getattr(module, name, None)
        return f if callable(f) and name in allowed and not is_stub(f) else None

    need = needed(scene)
    yours = [n for n in need if mine(n) is not None]
    project = [n for n in need if n not in yours]
    parts: dict = {}
    if mine("camera_frame") or mine("pixel_ray"):
        parts["view"] = lambda s: LearnerView(s, mine("camera_frame"), mine("pixel_ray"))
    if mine("march"):
        parts["march"] = learner_march(mine("march"))
    if any(mine(n) for n in (*LEAVES.values(), *SHARP.values(), *UNARY.values(), "smooth_union", "transformed")):
        parts["sdf"] = learner_sdf(scene_root(scene), mine)
    if mine("estimate_normal"):
        normal = mine("estimate_normal")

        def estimate_normal(sdf, p, h, fallback):
            n = vector(normal(point_sdf(sdf), p, h), "estimate_normal")
            return n if any(n) else fallback

        parts["estimate_normal"] = estimate_normal
    for name in ("lambert", "blinn_phong"):
        if mine(name):
            f = mine(name)
            parts[name] = lambda *args, f=f, name=name: _float(f(*args), name)
    if mine("hard_shadow") or mine("soft_shadow"):
        parts["relaxed_shadow"] = None  # the learner's shadow rays, even where relaxation is set
    if mine("hard_shadow"):
        hard = mine("hard_shadow")
        parts["hard_shadow"] = lambda sdf, *args: number(hard(point_sdf(sdf), *args), "hard_shadow")
    if mine("soft_shadow"):
        soft = mine("soft_shadow")
        parts["soft_shadow"] = lambda sdf, *args: number(soft(point_sdf(sdf), *args), "soft_shadow")
    if mine("reflect"):
        mirror = mine("reflect")
        parts["reflect"] = lambda d, n: vector(mirror(d, n), "reflect")
    if mine("ambient_occlusion"):
        occlusion = mine("ambient_occlusion")
        parts["ambient_occlusion"] = lambda sdf, *args: number(occlusion(point_sdf(sdf), *args), "ambient_occlusion")
    if mine("sub_pixels"):
        parts["sub_pixels"] = learner_offsets(mine("sub_pixels"))
    if mine("follow_mirrors"):
        bounces = mine("follow_mirrors")
        parts["follow_mirrors"] = lambda *args: vector(bounces(*args), "follow_mirrors")
    return Assembly(Parts(**parts, plane_steps=False), yours, project)  # the lessons' own loops


def is_stub(f: Callable) -> bool:
    """Whether the function is still the exercise's stub: its body (after the docstring) is
    only ``raise NotImplementedError``."""
    import inspect
    import textwrap

    try:
        tree = ast.parse(textwrap.dedent(inspect.getsource(f)))
    except (OSError, TypeError, SyntaxError):
        return False
    body = tree.body[0].body if tree.body and isinstance(tree.body[0], ast.FunctionDef) else []
    if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant):
        body = body[1:]
    if len(body) != 1 or not isinstance(body[0], ast.Raise) or body[0].exc is None:
        return False
    exc = body[0].exc.func if isinstance(body[0].exc, ast.Call) else body[0].exc
    return isinstance(exc, ast.Name) and exc.id == "NotImplementedError"


class LearnerView:
    """The camera made of the learner's camera_frame and pixel_ray (either may be the project's)."""

    def __init__(self, scene: Scene, frame: Callable | None, ray: Callable | None):
        from .exercises.lesson1 import camera_frame, pixel_ray

        cam, r = scene.camera, scene.render
        self.width, self.height = r.width, r.height
        self.origin = cam.position
        self.fov = cam.fov
        made = (frame or camera_frame)(cam.position, cam.target, cam.up)
        if not isinstance(made, tuple | list) or len(made) != 3:
            from .guard import WrongReturn, describe

            raise WrongReturn(f"camera_frame returned {describe(made)}; expected three vectors: "
                              "(forward, right, true_up)")
        self.frame = tuple(vector(v, f"camera_frame's item {k + 1}") for k, v in enumerate(made))
        self.pixel_ray = ray or pixel_ray
        if frame is None:  # the project's frame: the camera of camera.py, parallel up handled
            view = make_view(cam.position, cam.target, cam.up, cam.fov, r.width, r.height)
            self.frame = (view.forward, view.right, view.true_up)

    def ray(self, i: int, j: int):
        d = self.pixel_ray(i, j, self.width, self.height, self.fov, *self.frame)
        return self.origin, vector(d, "pixel_ray")

    def ray_at(self, u: float, v: float):
        """The ray through the image point (u, v), as camera.View's: the learner's pixel_ray
        aims at (i + 0.5, j + 0.5), so it is given i = u - 0.5, j = v - 0.5."""
        return self.ray(u - 0.5, v - 0.5)


def learner_offsets(fn: Callable) -> Callable[[int], list[tuple[float, float]]]:
    """The learner's sub_pixels(n), each offset checked to be a pair of numbers."""

    def offsets(n: int) -> list[tuple[float, float]]:
        made = fn(n)
        if not isinstance(made, list | tuple) or not made:
            from .guard import WrongReturn, describe

            raise WrongReturn(f"sub_pixels returned {describe(made)}; expected a list of (du, dv) pairs")
        return [vector(pair, f"sub_pixels' item {k + 1}", 2) for k, pair in enumerate(made)]

    return offsets


def learner_march(fn: Callable) -> Callable:
    """The learner's march(sdf, origin, direction, max_steps, epsilon, max_distance) -> (t, hit)
    as the renderer's march; its steps are its SDF calls."""
    from .exercises.lesson1 import observe_march

    def step(sdf, o, d, max_steps, epsilon, max_distance):
        _, (t, hit, calls) = observe_march(fn, (sdf, o, d, max_steps, epsilon, max_distance))
        return t, calls, HIT if hit else MISS

    return step


def learner_sdf(node: Node | None, mine: Callable[[str], Callable | None]) -> SDF:
    """The scene's SDF built from the learner's primitives, operators and transform (the
    project's own for each the file lacks), as compile.compile_distance builds the reference's."""
    if node is None:
        return lambda x, y, z: 1e30
    children = tuple(learner_sdf(child, mine) for child in node.children)
    f = _learner_node(node, children, mine)
    if not node.has_transform:
        return f
    move = mine("transformed")
    if move is None:
        return transformed(node, f)
    t, r, s, local = node.translate, rotation_matrix(*node.rotate), node.scale, point_sdf(f)

    def moved(x, y, z):
        return _float(move(local, (x, y, z), t, r, s), "transformed")

    return moved


def _float(value, name: str) -> float:
    return value if value.__class__ is float else number(value, name)


def _learner_node(node: Node, children: tuple[SDF, ...], mine) -> SDF:
    kind = node.type_name
    name = _node_function(node)
    fn = mine(name)
    if fn is None:
        return node.distance(children)
    if kind == "sphere":
        c, r = node.center, node.radius
        return lambda x, y, z: _float(fn((x, y, z), c, r), name)
    if kind == "box":
        c, b = node.center, node.half_size
        return lambda x, y, z: _float(fn((x, y, z), c, b), name)
    if kind == "plane":
        n, d = node.normal, node.offset
        return lambda x, y, z: _float(fn((x, y, z), n, d), name)
    if kind == "torus":  # the learner's torus is about z: turn the point so the node's axis is z
        split, r1, r2 = axes.split(node.axis), node.major_radius, node.minor_radius
        c = split(*node.center)
        return lambda x, y, z: _float(fn(split(x, y, z), c, r1, r2), name)
    if kind == "capsule":
        a, b, r = node.a, node.b, node.radius
        return lambda x, y, z: _float(fn((x, y, z), a, b, r), name)
    if kind in ("round", "onion"):
        child, size = children[0], node.radius if kind == "round" else node.thickness
        return lambda x, y, z: _float(fn(child(x, y, z), size), name)
    if kind == "repeat":  # the point's own cell only: right for a child centred in its cell
        child, period, limit = children[0], node.period, node.limit

        def repeated(x, y, z):
            return child(*vector(fn((x, y, z), period, limit), name))

        return repeated
    if kind == "twist":
        k = math.radians(node.rate)
        return node.distance(children, stretch=lambda rho: _float(fn(k, rho), name))
    if name == "smooth_union":
        k = node.smooth

        def combine(a, b):
            return fn(a, b, k)
    else:
        combine = fn
    first, rest = children[0], children[1:]
    if len(rest) == 1:
        second = rest[0]
        return lambda x, y, z: _float(combine(first(x, y, z), second(x, y, z)), name)

    def folded(x, y, z):
        a = first(x, y, z)
        for g in rest:
            a = _float(combine(a, g(x, y, z)), name)
        return a

    return folded


# --- the growing file -------------------------------------------------------------------

MARKER = "# --- end of your marcher: `raymarch lesson N --new DIR` adds the next lesson's functions above ---"

HEADER = '''"""My marcher: the course's functions, written by me, lesson by lesson.

Grade a lesson's functions:      raymarch lesson N --check {folder}
... again at every save:         raymarch lesson N --check {folder} --watch
Add the next lesson's functions: raymarch lesson N --new {folder}
Render every lesson scene with what is written so far:  python {name}
"""

import math  # noqa: F401 - most lessons want math.sqrt
'''

FOOTER = f'''

{MARKER}

if __name__ == "__main__":
    from raymarch_core.course.mine import main

    main(__file__)
'''


def defined_functions(text: str) -> set[str]:
    try:
        tree = ast.parse(text)
    except SyntaxError:
        return set()
    return {n.name for n in tree.body if isinstance(n, ast.FunctionDef)}


def stubs(lesson: int) -> list[tuple[str, str]]:
    """(name, source) of each function stub in the lesson's exercise.py, in its order."""
    from .lessons import LESSONS

    source = (LESSONS[lesson - 1].path / "exercise.py").read_text(encoding="utf-8")
    tree = ast.parse(source)
    return [(n.name, ast.get_source_segment(source, n)) for n in tree.body if isinstance(n, ast.FunctionDef)]


def assembled(texts: dict[int, str], folder: str = ".") -> str:
    """One mymarcher.py from each lesson's exercise file: the learner's text where
    ``texts`` has it (by lesson number), the lesson's stubs elsewhere.  Every top-level
    import, assignment and function, lesson by lesson, in the growing file's layout (a
    function two lessons define is kept from the first), so that `python mymarcher.py` and
    `raymarch lesson N --check mymarcher.py` take it.  The page's "Download all" makes it."""
    from .lessons import LESSONS, ExerciseError

    imports: list[str] = []
    blocks: list[str] = []
    seen: set[str] = set()
    for lesson in LESSONS:
        source = texts.get(lesson.number) or (lesson.path / "exercise.py").read_text(encoding="utf-8")
        try:
            tree = ast.parse(source)
        except SyntaxError as err:
            raise ExerciseError(f"lesson {lesson.number}'s text: line {err.lineno}: {err.msg}") from None
        parts = []
        for node in tree.body:
            text = ast.get_source_segment(source, node) or ""
            if isinstance(node, ast.Import | ast.ImportFrom):
                if text not in imports:
                    imports.append(text)
            elif isinstance(node, ast.FunctionDef) and node.name not in seen:
                seen.add(node.name)
                parts.append(text)
            elif isinstance(node, ast.Assign | ast.AnnAssign):
                parts.append(text)
        blocks.append(f"\n\n# --- Lesson {lesson.number}: {lesson.title} ---\n" + "".join(f"\n\n{p}\n" for p in parts))
    header = HEADER.format(folder=folder, name="mymarcher.py")
    extra = "".join(f"{line}\n" for line in imports if line not in header)
    return header + extra + "".join(blocks) + FOOTER


def grow(folder: Path, lesson: int) -> tuple[Path, list[str]]:
    """Start DIR/mymarcher.py, or add lesson N's stubs to it (those not yet defined);
    returns the file and the functions added.  Written atomically: nothing is lost."""
    from ..files import atomic_path
    from .lessons import LESSONS

    path = folder / "mymarcher.py"
    text = path.read_text(encoding="utf-8") if path.exists() else HEADER.format(folder=folder, name=path) + FOOTER
    have = defined_functions(text)
    new = [(name, src) for name, src in stubs(lesson) if name not in have]
    if new:
        title = LESSONS[lesson - 1].title
        block = f"\n\n# --- Lesson {lesson}: {title} ---\n" + "".join(f"\n\n{src}\n" for _, src in new)
        if MARKER in text:
            before, after = text.split(MARKER, 1)
            text = before.rstrip("\n") + "\n" + block + "\n\n" + MARKER + after
        else:  # the learner removed the marker: add at the end
            text = text.rstrip("\n") + "\n" + block
        folder.mkdir(parents=True, exist_ok=True)
        with atomic_path(path) as temporary:
            temporary.write_text(text, encoding="utf-8")
    return path, [name for name, _ in new]


def main(path: str, argv: list[str] | None = None) -> None:
    """``python mymarcher.py [WxH]``: every lesson scene rendered with the file's functions
    (default 160x120), into ``out/`` beside it, each line saying whose functions drew it."""
    import sys

    from ..image import write_frame
    from ..limits import parse_size
    from ..render import render
    from ..scene import load_scene
    from ..schema import printable
    from .lessons import LESSONS, ExerciseError, load_exercise

    args = sys.argv[1:] if argv is None else argv
    here = Path(path).resolve()
    size = args[0] if args else "160x120"
    try:
        width, height = parse_size(size)
    except ValueError as err:
        print(f"{here.name}: error: the size {printable(size)}: {err}", file=sys.stderr)
        raise SystemExit(2) from None
    try:
        module = load_exercise(here)
    except ExerciseError as err:
        print(f"{here.name}: error: {err}", file=sys.stderr)
        raise SystemExit(2) from None
    out = here.parent / "out"
    out.mkdir(exist_ok=True)
    for lesson in LESSONS:
        for scene_path in lesson.scenes:
            scene = load_scene(scene_path).with_render(width=width, height=height)
            made = assemble(module, scene)
            written = write_frame(render(scene, parts=made.parts, fork=True), out / f"{scene_path.stem}.png")
            print(f"{written}: yours: {', '.join(made.yours) or 'nothing yet'}"
                  + (f"; the project's: {', '.join(made.project)}" if made.project else ""))

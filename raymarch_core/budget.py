"""The work budget: one estimate of a command's whole work, compared with a limit before it starts.

The limits in limits.py bound each key on its own.  Keys multiply: a legal size, sample
count, step count, light count and node count can together ask for years of work, and a
repeat evaluates its child once per cell that may be nearest, so repeats nested in
repeats multiply again.  Each estimate here is an upper bound on what the engine can do,
from the scene alone:

- **an SDF call** of a node evaluates the node once and each child
  ``node.calls_per_child()`` times (a repeat: its cells; every other node: once), so

      evaluations(node) = 1 + calls_per_child(node) * sum of evaluations(child)

- **a render** (both engines) marches rays = width x height x samples^2, and each ray makes
  at most ``(1 + bounces) x (max_steps + 7 + lights x max_steps + AO samples)`` SDF calls:
  the march, the normal (6) and the material (1) at the hit, a shadow march per light, AO;
- **a gl shader** holds every node's code once per place the scene's SDF is called from
  (the driver inlines them all): nodes x call sites, the size the compile time follows;
- **a mesh** evaluates each level-set node once per grid point (mesh.py checks its grid);
- **a study** makes every render of its sweep.

The defaults follow limits.py's rule: every scene of the project passes at the largest
image the pixel limit allows (the check is tests/test_budget.py), and the shader limit
takes the largest scene the node limit allows with one light.
"""

from __future__ import annotations

from dataclasses import dataclass

from .limits import GLSL_INT, Limit
from .nodes import Node
from .schema import printable

EVALUATIONS = Limit("RAYMARCH_MAX_EVALUATIONS", 10**14, "node evaluations for one command")
"""Forty times the heaviest scene of the project at the pixel limit (stress/parallel_mirrors at
4096x4096: 2.3e12).  An estimate is a bound: most rays stop long before max_steps."""

SHADER = Limit("RAYMARCH_MAX_SHADER", 10_000, "node copies in a gl shader (nodes x SDF call sites)")
"""On llvmpipe, 8,000 copies (999 spheres, one light) compile and draw in 20 s to over a
minute (the shading decides), 17,000 (the same with 8 soft-shadowed lights and mirrors) in nearly 4 minutes."""


class BudgetError(ValueError):
    """The estimated work is past a limit: bad input for this command (exit code 2)."""


def evaluations(node: Node) -> float:
    """Node evaluations of one SDF call of ``node`` (a float: nested repeats overflow ints' sense)."""
    return 1.0 + node.calls_per_child() * sum(evaluations(child) for child in node.children)


def paths(node: Node, path: str):
    """(key path, node) for a node and every node below it."""
    yield path, node
    for k, child in enumerate(node.children):
        yield from paths(child, f"{path}.children[{k}]")


def scene_evaluations(scene) -> float:
    """Node evaluations of one call of the scene's SDF: the union of its objects."""
    return sum(evaluations(obj) for obj in scene.objects) + (1.0 if len(scene.objects) > 1 else 0.0)


def calls_per_ray(scene) -> float:
    """SDF calls one pixel ray may make, with its bounces (see the module text)."""
    r = scene.render
    shadow_rays = len(scene.lights) if scene.lights and r.shadows != "none" else 0
    ao = r.ambient_occlusion.samples if r.ambient_occlusion is not None else 0
    at_hit = 7 + shadow_rays * r.max_steps + ao if r.shading in ("lit", "normals") else 1
    return (1 + r.max_bounces) * (r.max_steps + at_hit)


def rays(scene) -> float:
    r = scene.render
    return float(r.width * r.height * r.samples * r.samples)


def render_work(scene) -> float:
    """The most node evaluations a render of ``scene`` can make."""
    return rays(scene) * calls_per_ray(scene) * scene_evaluations(scene)


def call_sites(scene) -> int:
    """Places the gl shader calls the scene's SDF from (glsl/templates.py): the march (twice
    with mirrors), the normal and the material, a shadow per light, AO."""
    r = scene.render
    lit = r.shading == "lit"
    mirrors = lit and r.max_bounces > 0 and any(m.reflectivity > 0.0 for m in scene.materials)
    sites = 2 if mirrors else 1
    sites += 7 if r.shading in ("lit", "normals") else (1 if r.shading == "flat" else 0)
    if lit and r.shadows != "none":
        sites += len(scene.lights)
    if lit and r.ambient_occlusion is not None:
        sites += 1
    return sites


def shader_size(scene) -> int:
    """Node copies in the scene's gl shader: nodes x call sites."""
    return sum(1 for obj in scene.objects for _ in obj.walk()) * call_sites(scene)


@dataclass(frozen=True)
class Costliest:
    """The object that weighs most in an estimate, to name in the message."""

    path: str
    evaluations: float

    @classmethod
    def of(cls, scene) -> Costliest | None:
        if not scene.objects:
            return None
        k = max(range(len(scene.objects)), key=lambda j: evaluations(scene.objects[j]))
        return cls(f"objects[{k}]", evaluations(scene.objects[k]))

    def words(self) -> str:
        return f"; {self.path} costs {self.evaluations:,.3g} node evaluations per SDF call"


def check_render(scene, engine: str = "reference", renders: int = 1) -> None:
    """Refuse, before any work, a render (``renders`` of them, for a study) past the budget."""
    work = renders * render_work(scene)
    if work > EVALUATIONS.value:
        r = scene.render
        costliest = Costliest.of(scene)
        several = f"{renders} renders of " if renders > 1 else ""
        raise BudgetError(
            f"{printable(scene.source)}: {several}this scene may take up to {work:,.3g} node evaluations "
            f"({r.width}x{r.height} pixels x {r.samples}^2 samples, up to {calls_per_ray(scene):,.0f} SDF calls "
            f"a ray from render.max_steps, max_bounces, the lights' shadows and AO, "
            f"{scene_evaluations(scene):,.3g} node evaluations a call{costliest.words() if costliest else ''}); "
            f"expected {EVALUATIONS.advice()}: lower the size, samples or max_steps, or the copies a repeat "
            "evaluates (a child that fits its cell needs fewer)")
    if engine.startswith("gl"):
        check_shader(scene)


def check_shader(scene) -> None:
    """Refuse a gl shader the driver would take minutes to compile, or one whose loop bound
    (a node's calls per child) a GLSL int cannot hold."""
    for k, obj in enumerate(scene.objects):
        for path, node in paths(obj, f"objects[{k}]"):
            if node.calls_per_child() > GLSL_INT:
                raise BudgetError(
                    f"{printable(scene.source)}: {path}: one evaluation calls its child up to "
                    f"{node.calls_per_child():,.3g} times, past the gl shader's 32-bit loop counter "
                    f"({GLSL_INT:,}); give it a limit or a larger period, or --engine reference")
    size = shader_size(scene)
    if size > SHADER.value:
        nodes = size // max(call_sites(scene), 1)
        raise BudgetError(
            f"{printable(scene.source)}: the gl shader would hold {size:,} node copies ({nodes:,} nodes x "
            f"{call_sites(scene)} places the SDF is called from: the march, the normal, the material, one shadow "
            f"per light, AO); expected {SHADER.advice()}: fewer nodes or shadowed lights, or --engine reference")


def check_mesh(path: str, node: Node, grid_points: float) -> None:
    """Refuse a level set that would evaluate ``node`` past the budget (mesh.py)."""
    work = grid_points * evaluations(node)
    if work > EVALUATIONS.value:
        raise BudgetError(
            f"{path}: its level set would take up to {work:,.3g} node evaluations ({grid_points:,.0f} grid "
            f"points x {evaluations(node):,.3g} a point); expected {EVALUATIONS.advice()}")

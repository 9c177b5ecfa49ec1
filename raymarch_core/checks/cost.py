"""The cost of a picture, counted: primitive SDF evaluations per pixel, in both engines.

Every evaluation of a primitive (a sphere, a box, a plane, a torus) is counted once, and
so is every box test of culling (cull.py) and every shadow ray's escape (escape.py), by
what asked for it:

    primary      the march of the ray through the pixel
    normal       the central differences of the normal, at every hit
    shadow       every shadow ray
    reflection   every march after a mirror bounce

(the material lookup of a hit is not counted: it is one evaluation of the tree per hit,
not a march).  The reference counts in Python, with counting closures around each
primitive; gl counts in the shader, into a third float target (``CountingGenerator``).
The counts are the platform-independent figure a faster march is judged by
(``raymarch render --stats``, docs/PERFORMANCE.md); tests/test_cost.py checks that both
engines count the same.
"""

from __future__ import annotations

import inspect
import re
from typing import ClassVar

import numpy as np

from .. import along, escape
from ..compile import scene_root
from ..csg import box_distance
from ..cull import GLSL_BOUND
from ..engines.glsl import Generator
from ..nodes import SDF, Node
from ..render import REFERENCE, Parts, along_pieces, make_shader, view_of
from ..render import ray_escape as render_ray_escape
from ..render import shadow_escape as render_shadow_escape
from ..scene import Scene
from ..transform import transformed

PHASES = ("primary", "normal", "shadow", "reflection")


class Counter:
    """Counts per phase; ``phase`` is the index of the one now counting."""

    def __init__(self) -> None:
        self.counts = [0, 0, 0, 0]
        self.phase = 0


def counted(f: SDF, counter: Counter) -> SDF:
    counts = counter.counts

    def one(x: float, y: float, z: float) -> float:
        counts[counter.phase] += 1
        return f(x, y, z)

    return one


def counted_distance(node: Node | None, counter: Counter) -> SDF:
    """compile.compile_distance with each primitive, and each culling box test (cull.py),
    counted when it is evaluated."""
    if node is None:
        return lambda x, y, z: 1e30
    children = tuple(counted_distance(child, counter) for child in node.children)
    if "bound" in inspect.signature(node.distance).parameters:  # a node that culls: count its box tests
        f = node.distance(children, bound=lambda box: counted(box_distance(box), counter))
    else:
        f = node.distance(children)
    return transformed(node, counted(f, counter) if not node.children else f)


def reference_costs(scene: Scene, relaxed_shadows: bool = True) -> np.ndarray:
    """(height, width, 4): the reference's evaluations per pixel and phase, in this process,
    for the ray through each pixel's centre (with ``render.samples`` N, a pixel's N x N rays
    cost about N^2 times that).  ``relaxed_shadows`` False: plain shadow rays even where
    relaxation is set (to compare)."""
    from .. import light, reflect

    counter = Counter()

    def phase(k: int, f):
        def set_then_call(*args):
            counter.phase = k
            return f(*args)

        return set_then_call

    pieces = along_pieces(scene, REFERENCE)
    slab_tests = 0 if pieces is None else len(pieces.boxes)  # along.spans: one per boxed object and ray
    ray_escape = render_ray_escape(scene) is not None
    shadow_escape = render_shadow_escape(scene) is not None

    def escaped(march):
        if not ray_escape and not slab_tests:
            return march

        def escaped_then_marched(*args):  # render._lit_colour computed where the ray may stop
            counter.counts[3] += ray_escape + slab_tests
            return march(*args)

        return escaped_then_marched

    def bounces(o, d, t, march, surface, max_bounces, background):
        return reflect.follow_mirrors(o, d, t, phase(3, escaped(march)), surface, max_bounces, background)

    def shadow_ray(f, spans: int = 0):
        if not shadow_escape and not spans:
            return phase(2, f)

        def escaped_then_marched(*args):  # render._shadow computed where the ray may stop
            counter.counts[2] += shadow_escape + spans
            return phase(2, f)(*args)

        return escaped_then_marched

    parts = Parts(sdf=counted_distance(scene_root(scene), counter),
                  compile=lambda node: counted_distance(node, counter),
                  shadow_along=shadow_ray(along.shadow_along, slab_tests if scene.render.shadows == "hard" else 0),
                  estimate_normal=phase(1, light.estimate_normal), hard_shadow=shadow_ray(light.hard_shadow),
                  soft_shadow=shadow_ray(light.soft_shadow),
                  relaxed_shadow=shadow_ray(light.relaxed_shadow) if relaxed_shadows else None,
                  follow_mirrors=bounces)
    shader, view = make_shader(scene, parts), view_of(scene)
    primary_escape = int(ray_escape and scene.render.shading != "steps") + slab_tests
    r = scene.render
    out = np.zeros((r.height, r.width, 4), dtype=np.int64)
    for j in range(r.height):
        for i in range(r.width):
            counter.counts[:] = [primary_escape, 0, 0, 0]  # render.make_shader computed where it may stop
            counter.phase = 0
            shader(*view.ray(i, j))
            out[j, i] = counter.counts
    return out


COST_OUTPUT = "layout(location = 2) out vec4 out_cost;  // evaluations: primary, normal, shadow, reflection\n"


class CountingGenerator(Generator):
    """The scene's shader, counting: each primitive's function adds one to ``g_cost`` in the
    phase now running, and main writes the counts to a third target."""

    PHASE_AT: ClassVar[dict[str, int]] = {  # where each phase starts, in the templates' text
        "real h = u_normal_epsilon;\n": 1,
        "    real hit = 0.25 * delta;\n": 2,
        "        d = reflect_ray(d, n);\n": 3,
    }

    def source(self) -> str:
        self.tree.count = True
        text = super().source()
        first = GLSL_BOUND.strip("\n").split("\n")[0] + "\n"
        text = text.replace(first, first + "    g_cost[g_phase] += 1.0;\n")
        first = escape.GLSL.strip("\n").split("\n")[0] + "\n"
        for name, k in (("shadow_escape", "2"), ("ray_escape", "g_phase")):
            text = text.replace(first.replace("NAME", name), first.replace("NAME", name) + f"    g_cost[{k}] += 1.0;\n")
        if self.split is not None and self.split.boxes:  # along.spans: one slab test per boxed object
            first = "void along_spans(vec3r o, vec3r d, real hit) {  // along.spans\n"
            text = text.replace(first, first + f"    g_cost[g_phase] += {len(self.split.boxes)}.0;\n")
        head = "vec4 g_cost = vec4(0.0);\nint g_phase = 0;\n"
        text = text.replace("layout(location = 1) out vec4 out_aux;", "layout(location = 1) out vec4 out_aux;\n"
                            + COST_OUTPUT + head, 1)
        for anchor, k in self.PHASE_AT.items():
            indent = anchor[:len(anchor) - len(anchor.lstrip())]
            text = text.replace(anchor, f"{indent}g_phase = {k};\n{anchor}")
        text = text.replace("        out_aux = vec4(uintBitsToFloat(0x7F800000u)",
                            "        out_cost = g_cost;\n        out_aux = vec4(uintBitsToFloat(0x7F800000u)")
        text = text.replace("    out_aux = vec4(float(hit.t)",
                            "    out_cost = g_cost;\n    out_aux = vec4(float(hit.t)")
        # the material lookup is not counted (compile.compile_sample's closures are not either)
        return re.sub(r"int scene_material\(vec3r p\) \{ return (.*); \}",
                      r"int scene_material(vec3r p) { vec4 kept = g_cost; int m = \1; g_cost = kept; return m; }", text)


def gl_costs(scene: Scene) -> np.ndarray:
    """(height, width, 4): the gl engine's evaluations per pixel and phase."""
    from ..engines.gl import context, program, set_uniforms
    from ..engines.glsl import generate

    ctx = context()
    width, height = scene.render.width, scene.render.height
    prog = program(generate(scene, "single", CountingGenerator))
    targets = [ctx.texture((width, height), 4, dtype="f4") for _ in range(3)]
    fbo = ctx.framebuffer(color_attachments=targets)
    vao = ctx.vertex_array(prog, [])
    try:
        set_uniforms(prog, scene, width, height)
        fbo.use()
        ctx.viewport = (0, 0, width, height)
        vao.render(vertices=3)
        cost = np.frombuffer(targets[2].read(), dtype=np.float32).reshape(height, width, 4)[::-1]
    finally:
        for thing in (vao, fbo, *targets):
            thing.release()
    return np.rint(cost).astype(np.int64)


def summary(costs: np.ndarray) -> list[tuple[str, float, float]]:
    """(phase, mean, 95th percentile) per phase, then the total."""
    rows = [(name, float(costs[..., k].mean()), float(np.percentile(costs[..., k], 95)))
            for k, name in enumerate(PHASES)]
    total = costs.sum(axis=2)
    return [*rows, ("total", float(total.mean()), float(np.percentile(total, 95)))]

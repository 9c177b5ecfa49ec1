"""A probe shader for the tests: the scene's GLSL distance at given points.

Fragment (i, j) reads point (i, j) from a float texture and writes the scene's
distance there, so a test can compare the GLSL face of every node with its Python
face point by point (tests/test_registry.py).
"""

from __future__ import annotations

from raymarch_core.compile import scene_root
from raymarch_core.engines.gl import context, program
from raymarch_core.engines.glsl import Literals
from raymarch_core.engines.glsl.templates import HEADER_SINGLE
from raymarch_core.engines.glsl.tree import TreeWriter
from raymarch_core.scene import Scene


def probe_source(scene: Scene) -> str:
    tree = TreeWriter(scene, Literals(False))
    sdf = tree.scene_sdf(scene_root(scene))
    return (HEADER_SINGLE + "uniform sampler2D u_points;\nout vec4 out_value;\n" + "".join(tree.helpers())
            + "".join(tree.functions) + sdf + "void main() {\n"
            "    vec3 p = texelFetch(u_points, ivec2(gl_FragCoord.xy), 0).xyz;\n"
            "    out_value = vec4(scene_sdf(p), 0.0, 0.0, 0.0);\n}\n")


def evaluate_sdf(scene: Scene, points: list[tuple[float, float, float]]) -> list[float]:
    """The scene's GLSL SDF (float32) at each point, read back from a float texture."""
    import numpy as np

    ctx = context()
    prog = program(probe_source(scene))
    width = min(len(points), 1024)
    height = -(-len(points) // width)
    grid = np.zeros((height * width, 4), dtype=np.float32)
    grid[: len(points), :3] = points
    texture = ctx.texture((width, height), 4, grid.tobytes(), dtype="f4")
    out = ctx.texture((width, height), 4, dtype="f4")
    fbo = ctx.framebuffer(color_attachments=[out])
    vao = ctx.vertex_array(prog, [])
    try:
        texture.use(0)
        if "u_points" in prog:
            prog["u_points"].value = 0
        fbo.use()
        ctx.viewport = (0, 0, width, height)
        vao.render(vertices=3)
        values = np.frombuffer(out.read(), dtype=np.float32).reshape(-1, 4)[:, 0]
    finally:
        for thing in (vao, fbo, out, texture):
            thing.release()
    return [float(v) for v in values[: len(points)]]



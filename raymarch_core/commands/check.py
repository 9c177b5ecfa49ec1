"""``raymarch check``: validate a scene and summarise it."""

from __future__ import annotations

import argparse
from collections import Counter

from .. import budget, limits
from ..schema import printable
from .common import load, printable_lines


def run_check(args: argparse.Namespace) -> int:
    scene = load(args.scene, shown=limits.NODES.value * 4)  # all of them
    print(printable_lines(summary(scene)))
    return 0


def summary(scene) -> str:
    cam, r = scene.camera, scene.render
    eps = f"{r.epsilon:g} ({'relative: epsilon * t' if r.relative_epsilon else 'absolute'})"
    lines = [
        f"{printable(str(scene.source))}: valid, format 1",
        f"camera     {_v(cam.position)} -> {_v(cam.target)}, up {_v(cam.up)}, fov {cam.fov:g}",
        f"image      {r.width}x{r.height}, background {_v(r.background)}",
        f"shading    {r.shading}, shadows {r.shadows}"
        + (f" (k = {r.soft_shadow_k:g})" if r.shadows == "soft" else "")
        + f", max_bounces {r.max_bounces}",
        f"march      max_steps {r.max_steps}, epsilon {eps}, max_distance {r.max_distance:g}, "
        f"normal_epsilon {r.normal_epsilon:g}",
    ]
    for k, light in enumerate(scene.lights):
        where = f"direction {_v(light.direction)}" if light.type == "directional" else f"at {_v(light.position)}"
        lines.append(f"light {k}    {light.type} {where}, colour {_v(light.color)}, intensity {light.intensity:g}")
    if not scene.lights:
        lines.append("lights     none (lit surfaces show only their ambient term)")
    lines.append("materials  " + ", ".join(printable(m.name) for m in scene.materials))
    counts = Counter(node.type_name for node in scene.nodes())
    lines.append(f"objects    {len(scene.objects)} top-level, {sum(counts.values())} nodes: "
                 + ", ".join(f"{n} x{c}" for n, c in counts.items()))
    lines.append(f"work       up to {budget.render_work(scene):,.3g} node evaluations a render (the budget is "
                 f"{budget.EVALUATIONS.value:,.3g}); the gl shader holds {budget.shader_size(scene):,} node copies "
                 f"(the limit is {budget.SHADER.value:,})")
    return "\n".join(lines)


def _v(v) -> str:
    return "(" + ", ".join(f"{x:g}" for x in v) + ")"

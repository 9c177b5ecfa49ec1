"""``Unary.glsl_after`` gets the point in the node's own frame, as its docstring says: a
throwaway operator whose result uses that point (a cut at local y = 0.2) draws the same in
both engines when the node is rotated, scaled and moved, where the world point would not."""

from __future__ import annotations

import contextlib
from dataclasses import dataclass
from typing import ClassVar

from raymarch_core.checks.compare import compare_frames
from raymarch_core.nodes import CHILDREN, NODE_TYPES, register, unregister
from raymarch_core.operators import Unary
from raymarch_core.render import render
from raymarch_core.scene import loads_scene


@dataclass(frozen=True, kw_only=True)
class CutAbove(Unary):
    """The child cut flat above its own y = 0.2: max(d, y - 0.2).  A bound (Lipschitz 1)."""

    type_name: ClassVar[str] = "test_cut"
    KEYS: ClassVar = {"children": CHILDREN}

    def distance(self, children):
        f = children[0]
        return lambda x, y, z: max(f(x, y, z), y - 0.2)

    def glsl_after(self, p: str, lit) -> str:
        return f"max(d, {p}.y - {lit.num(0.2)})"

    def bounds(self, children):
        return children[0]


@contextlib.contextmanager
def registered():
    register(CutAbove)
    try:
        yield
    finally:
        unregister(CutAbove.type_name)


SCENE = """format = 1
[camera]
position = [0.0, 0.8, 3.5]
target = [0.0, 0.0, 0.0]
[render]
width = 64
height = 48
[[lights]]
type = "directional"
direction = [-0.5, -1.0, -0.6]
[[objects]]
type = "test_cut"
{move}
[[objects.children]]
type = "sphere"
center = [0.0, 0.0, 0.0]
radius = 0.7
"""


def test_glsl_after_uses_the_nodes_own_point_when_the_node_is_transformed():
    from raymarch_core.engines.gl import render_gl

    with registered():
        assert "test_cut" in NODE_TYPES
        for move in ("", 'scale = 1.3\nrotate = [70.0, 20.0, 0.0]\ntranslate = [0.3, 0.4, 0.0]'):
            scene = loads_scene(SCENE.format(move=move), "cut.toml")
            reference = render(scene, workers=1)
            comparison, _ = compare_frames(reference, render_gl(scene), "single")
            assert comparison.passed, f"moved {move!r}: {comparison.report()}"
        # the cut is seen: the moved node's picture differs from the unmoved one's
        plain = render(loads_scene(SCENE.format(move=""), "cut.toml"), workers=1)
        assert plain.data != reference.data

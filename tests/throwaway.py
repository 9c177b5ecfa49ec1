"""Two node types that exist only for the tests, defined and registered here alone.

They prove the node protocol (raymarch_core/nodes.py): by registering, without a line
anywhere else, a node type gets the loader's validation, the reference, the GLSL (and
so parity), the mesh, the analytic caster's clean refusal and the Blender build.
``registered()`` adds them for the length of a test and removes them after.
"""

from __future__ import annotations

import contextlib
from dataclasses import dataclass, replace
from math import pi
from typing import ClassVar

from raymarch_core.nodes import CHILDREN, NODE_TYPES, Node, register, unregister
from raymarch_core.schema import positive, vec3


@dataclass(frozen=True, kw_only=True)
class TestCapsuleY(Node):
    """A vertical capsule: |p - c - (0, clamp(y - c.y, -h, h), 0)| - r.  Exact."""

    # 1. its keys, its examples and its row in the docs
    type_name: ClassVar[str] = "test_capsule_y"
    KEYS: ClassVar = {"center": vec3, "half_height": positive, "radius": positive}
    EXAMPLES: ClassVar = ({"center": [0.1, 0.0, -0.2], "half_height": 0.5, "radius": 0.4},)
    DOC: ClassVar = ("`center`, `half_height`, `radius`", "every point within r of a vertical segment", "**exact**")
    center: tuple
    half_height: float
    radius: float

    # 2. its maths: exact or a bound, its Lipschitz constant (the default, 1), its volume
    def exact(self, children=()):
        return True

    def volume(self) -> float:
        r = self.radius
        return pi * r * r * 2.0 * self.half_height + 4.0 / 3.0 * pi * r ** 3

    # 3. its faces: the distance, the GLSL, the bounds, the mesh

    def distance(self, children=()):
        cx, cy, cz = self.center
        h, r = self.half_height, self.radius

        def capsule(x: float, y: float, z: float) -> float:
            dy = y - cy
            dy -= h if dy > h else (-h if dy < -h else dy)
            dx, dz = x - cx, z - cz
            return (dx * dx + dy * dy + dz * dz) ** 0.5 - r

        return capsule

    GLSL: ClassVar[str] = """
real sd_test_capsule_y(vec3r p, vec3r c, real h, real r) {
    vec3r q = p - c;
    q.y -= clamp(q.y, -h, h);
    return length(q) - r;
}
"""

    def glsl(self, p: str, lit) -> str:
        return f"sd_test_capsule_y({p}, {lit.vec(self.center)}, {lit.num(self.half_height)}, {lit.num(self.radius)})"

    def bounds(self, children=()):
        r, h = self.radius, self.half_height + self.radius
        c = self.center
        return ((c[0] - r, c[1] - h, c[2] - r), (c[0] + r, c[1] + h, c[2] + r))

    def mesh(self, ctx, children=()):
        lo, hi = self.bounds()
        pad = 8.0 * ctx.tolerance
        return ctx.level_set(self, tuple(v - pad for v in lo) + tuple(v + pad for v in hi))


@dataclass(frozen=True, kw_only=True)
class TestRound(Node):
    """A unary operator: its child dilated by r, d - r (the child rounded).  Exact outside
    when the child is."""

    type_name: ClassVar[str] = "test_round"
    KEYS: ClassVar = {"children": CHILDREN, "radius": positive}
    ARITY: ClassVar = (1, 1)
    EXAMPLES: ClassVar = ({"radius": 0.15, "children": [
        {"type": "box", "center": [0.0, 0.0, 0.0], "half_size": [0.5, 0.3, 0.4]}]},)
    DOC: ClassVar = ("`radius` (> 0)", "`d - r`", "exact outside, for an exact child")
    radius: float

    def exact(self, children):
        return children[0]

    def distance(self, children):
        f, r = children[0], self.radius
        return lambda x, y, z: f(x, y, z) - r

    def sample(self, children, material):
        g, r = children[0], self.radius

        def rounded(x: float, y: float, z: float) -> tuple[float, int]:
            d, m = g(x, y, z)
            return d - r, m

        return rounded

    def glsl_body(self, p, children, lit):
        return f"    return {children[0]}({p}) - {lit.num(self.radius)};\n"

    def glsl_sample_body(self, p, children, material, lit):
        return f"    vec2r s = {children[0]}({p});\n    return vec2r(s.x - {lit.num(self.radius)}, s.y);\n"

    def bounds(self, children):
        box = children[0]
        if box is None:
            return None
        r = self.radius
        return (tuple(v - r for v in box[0]), tuple(v + r for v in box[1]))

    def mesh(self, ctx, children):
        lo, hi = children[0].bounding_box()[:3], children[0].bounding_box()[3:]
        pad = self.radius + 8.0 * ctx.tolerance
        plain = replace(self, scale=1.0, rotate=(0.0, 0.0, 0.0), translate=(0.0, 0.0, 0.0))
        return ctx.level_set(plain, tuple(v - pad for v in lo) + tuple(v + pad for v in hi))


THROWAWAY = (TestCapsuleY, TestRound)


@contextlib.contextmanager
def registered():
    for cls in THROWAWAY:
        register(cls)
    try:
        yield THROWAWAY
    finally:
        for cls in THROWAWAY:
            unregister(cls.type_name)
        assert not [name for name in NODE_TYPES if name.startswith("test_")]


def scene_text(node_toml: str, width: int = 48, height: int = 36, shading: str = "lit") -> str:
    return (f'format = 1\n[camera]\nposition = [0.0, 0.8, 3.5]\ntarget = [0.0, 0.0, 0.0]\n[render]\n'
            f'width = {width}\nheight = {height}\nshading = "{shading}"\nmax_distance = 20.0\n'
            f'[[lights]]\ntype = "directional"\ndirection = [-1.0, -1.0, -0.5]\n'
            f'[materials.red]\ncolor = [0.8, 0.2, 0.1]\n' + node_toml)


CAPSULE = ('[[objects]]\ntype = "test_capsule_y"\ncenter = [0.0, 0.0, 0.0]\nhalf_height = 0.5\nradius = 0.4\n'
           'material = "red"\n')
ROUNDED = ('[[objects]]\ntype = "test_round"\nradius = 0.15\nrotate = [0.0, 30.0, 0.0]\n'
           '[[objects.children]]\ntype = "box"\ncenter = [0.0, 0.0, 0.0]\nhalf_size = [0.5, 0.3, 0.4]\n')

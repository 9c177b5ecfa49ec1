"""Turn a scene's node tree into the closures the reference marcher evaluates.

Compiling walks the tree once, so only the node types, operators and transforms
that the scene uses end up in the closures; nothing is looked up per sample.
"""

from __future__ import annotations

from collections.abc import Callable

from .csg import Operator, Union
from .nodes import SDF, Node
from .scene import Scene
from .transform import at_local, transformed

MaterialAt = Callable[[float, float, float], int]

EMPTY_DISTANCE = 1e30
"""What an empty scene returns everywhere: farther than any max_distance."""


def scene_root(scene: Scene) -> Node | None:
    """The top-level objects are unioned: one node, or None for an empty scene."""
    if not scene.objects:
        return None
    if len(scene.objects) == 1:
        return scene.objects[0]
    return Union(children=scene.objects)


def compile_distance(node: Node | None) -> SDF:
    """The world-space SDF of a node and everything below it."""
    if node is None:
        return lambda x, y, z: EMPTY_DISTANCE
    children = tuple(compile_distance(child) for child in node.children)
    return transformed(node, node.distance(children))


def compile_material(node: Node | None, scene: Scene) -> MaterialAt:
    """p -> index into scene.materials of the surface nearest p (see csg.py for the rule).

    A node's own material wins over everything below it; a primitive without one
    is "default"."""
    if node is None or node.material is not None or not node.children:
        index = scene.material_index(node.material if node is not None else None)
        return lambda x, y, z: index
    assert isinstance(node, Operator)
    distances = [compile_distance(child) for child in node.children]
    materials = [compile_material(child, scene) for child in node.children]

    def material_at(x: float, y: float, z: float) -> int:
        k = node.decider([f(x, y, z) for f in distances])
        return materials[k](x, y, z)

    return at_local(node, material_at)

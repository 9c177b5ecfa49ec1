"""Turn a scene's node tree into the closures the reference marcher evaluates.

Compiling walks the tree once, asking each node for its face (``distance``, or
``sample``: the distance with its material) and wrapping it in its transform, so only
the node types, operators and transforms that the scene uses end up in the closures;
nothing is looked up per sample.  The march uses the distance alone (it is faster);
the shading asks for the material where a ray hit, and both give the same distance.
"""

from __future__ import annotations

from collections.abc import Callable

from .csg import Union
from .nodes import SDF, Node, Sample
from .scene import Scene
from .transform import sampled, transformed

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


def compile_sample(node: Node | None, scene: Scene) -> Sample:
    """p -> (distance, index into scene.materials).  A node's own material wins over
    everything below it; a leaf without one shows "default"."""
    if node is None:
        return lambda x, y, z: (EMPTY_DISTANCE, 0)
    own = scene.material_index(node.material)
    children = tuple(compile_sample(child, scene) for child in node.children)
    sample = node.sample(children, own)
    if node.material is not None and node.children:
        inner = sample

        def sample(x: float, y: float, z: float) -> tuple[float, int]:
            return inner(x, y, z)[0], own

    return sampled(node, sample)


def compile_material(node: Node | None, scene: Scene) -> MaterialAt:
    """p -> the material the surface nearest p shows (compile_sample's second half)."""
    sample = compile_sample(node, scene)
    return lambda x, y, z: sample(x, y, z)[1]


def used_materials(scene: Scene) -> set[int]:
    """Indices of the materials some surface of the scene can show (the same rule)."""
    used: set[int] = set()
    stack = list(scene.objects)
    while stack:
        node = stack.pop()
        if node.material is not None or not node.children:
            used.add(scene.material_index(node.material))
        else:
            stack.extend(node.children)
    return used

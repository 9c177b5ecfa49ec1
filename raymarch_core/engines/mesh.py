"""Scene -> manifold3d meshes: the third mirror (for the Blender add-on and mesh tests).

Standard library only: the manifold3d module is handed in, so importing this file
needs nothing.  Each node type builds its own mesh (its ``mesh`` face, next to its
SDF and GLSL in sdf.py and csg.py); transform.placed applies the transforms in the
scene's order (scale, rotate X then Y then Z, translate: manifold's own order), and
this module walks the tree and chooses the tessellation.

The tessellation tolerance is the largest distance allowed between the mesh and
the true surface, relative to the camera's distance from its target (so a scene and
the same scene scaled by 1000 get the same meshes, scaled): tolerance 1e-4 at a
camera 5 units away allows 5e-4.  A circle of radius r cut into n straight segments
strays from it by r (1 - cos(pi / n)), so n = ceil(pi / acos(1 - tolerance / r)).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from ..compile import compile_distance
from ..limits import MESH_GRID
from ..nodes import MeshError, Node
from ..scene import Scene
from ..transform import placed
from ..vec import length, sub

DEFAULT_TOLERANCE = 1e-4
"""Relative to the camera's distance from its target."""
FINEST_TOLERANCE = 1e-6
"""The finest tolerance taken (the CLI's --tolerance and the add-on's setting): below it,
manifold3d's level-set refinement works ever longer (minutes at 1e-100, without end near
the smallest floats) for no mesh a marcher's epsilon could tell apart."""
MAX_SEGMENTS = 1024


@dataclass
class MeshContext:
    m3d: Any
    """the manifold3d module"""
    tolerance: float
    """Absolute: the largest distance from the mesh to the surface, in world units."""
    plane_half_size: float
    """Planes become slabs clipped to a cube of this half-size around the camera: all the
    marcher can reach (max_distance)."""
    plane_centre: tuple[float, float, float]
    reach: float = 1.0
    """The camera's distance from its target: what the relative tolerance is relative to."""

    def segments(self, radius: float, multiple: int = 1) -> int:
        """Segments for a circle of this radius within the tolerance (a multiple of ``multiple``)."""
        if self.tolerance >= radius:
            n = 8
        else:  # acos(1 - x) as 2 asin(sqrt(x / 2)): the same angle, without 1 - x rounding to 1
            angle = 2.0 * math.asin(math.sqrt(0.5 * self.tolerance / radius))
            n = MAX_SEGMENTS if angle * MAX_SEGMENTS <= math.pi else max(8, math.ceil(math.pi / angle))
        return -(-min(n, MAX_SEGMENTS) // multiple) * multiple

    def grid_edge(self, bounds: tuple[float, ...]) -> float:
        """The level-set grid's spacing in this box: a feature thinner than it may be lost."""
        size = max(bounds[3] - bounds[0], bounds[4] - bounds[1], bounds[5] - bounds[2])
        return max(size / 96.0, 4.0 * self.tolerance)

    def grid_points(self, bounds: tuple[float, ...]) -> float:
        edge = self.grid_edge(bounds)
        return math.prod(math.floor((bounds[k + 3] - bounds[k]) / edge) + 2 for k in range(3))

    def check_level_set(self, node: Node, bounds: tuple[float, ...]) -> None:
        """Refuse, before manifold3d starts, a grid past limits.MESH_GRID or a level set past the
        work budget (grid points x the node's evaluations a call, budget.py)."""
        from ..budget import EVALUATIONS, evaluations

        points, most = self.grid_points(bounds), MESH_GRID.value
        if points > most:
            size = max(bounds[3] - bounds[0], bounds[4] - bounds[1], bounds[5] - bounds[2])
            side = math.floor(most ** (1.0 / 3.0)) - 2
            fits = (f"a --tolerance of at least {size / (4.0 * side) / self.reach:.3g} fits" if side > 0
                    else "no tolerance fits")
            raise MeshError(f"its level set needs a grid of {points:,.0f} points; a mesh takes {MESH_GRID.advice()}: "
                            f"{fits}")
        work = points * evaluations(node)
        if work > EVALUATIONS.value:
            raise MeshError(f"its level set may take {work:,.3g} node evaluations ({points:,.0f} grid points x "
                            f"{evaluations(node):,.3g} a point); expected {EVALUATIONS.advice()}")

    def level_set(self, node: Node, bounds: tuple[float, ...]):
        """A mesh of an SDF's zero set (manifold's level_set counts positive as inside)."""
        self.check_level_set(node, bounds)
        f = compile_distance(node)
        edge = self.grid_edge(bounds)
        return self.m3d.Manifold.level_set(lambda x, y, z: -f(x, y, z), list(bounds), edge, 0.0, self.tolerance)


def context_for(scene: Scene, m3d, tolerance: float = DEFAULT_TOLERANCE) -> MeshContext:
    """``tolerance`` is relative (see the module text)."""
    reach = length(sub(scene.camera.target, scene.camera.position))
    return MeshContext(m3d, tolerance * reach, scene.render.max_distance, scene.camera.position, reach)


def build(node: Node, ctx: MeshContext, path: str = "node"):
    """The manifold of a node and all below it, transformed.  ``path`` names the node
    (objects[2].children[0]) in the error if manifold3d fails."""
    children = [build(child, ctx, f"{path}.children[{k}]") for k, child in enumerate(node.children)]
    try:
        solid = node.mesh(ctx, children)
        status = solid.status()
    except MeshError as err:  # the node's own reason (a repeat past its copies), with its key path
        raise MeshError(f"{path}: {err}") from None
    except manifold_error(ctx.m3d) as err:  # manifold3d >= 4 raises where 3.x set the status
        status = err.code
    if status != ctx.m3d.Error.NoError:
        raise MeshError(f"{path}: manifold3d could not build this {node.type_name}: {status.name}")
    return placed(node, solid)


def manifold_error(m3d) -> type[BaseException] | tuple[()]:
    """The exception manifold3d raises for a solid that failed (``ManifoldError``, whose
    ``code`` is the ``Error`` member that 3.x gave as ``status()``); 3.x has none."""
    return getattr(m3d, "ManifoldError", ())


def check_tree(node: Node, ctx: MeshContext, path: str) -> None:
    """Every node's ``check_mesh``, before anything is built: a repeat deep in the scene past
    its copies is refused in a moment, not after the meshes below it took minutes."""
    for k, child in enumerate(node.children):  # the deepest first: the one to fix
        check_tree(child, ctx, f"{path}.children[{k}]")
    try:
        node.check_mesh(ctx)
    except MeshError as err:
        raise MeshError(f"{path}: {err}") from None


def build_scene(scene: Scene, m3d, tolerance: float = DEFAULT_TOLERANCE) -> list:
    """One manifold per top-level object."""
    ctx = context_for(scene, m3d, tolerance)
    for k, obj in enumerate(scene.objects):
        check_tree(obj, ctx, f"{scene.source}: objects[{k}]")
    solids = []
    for k, obj in enumerate(scene.objects):
        solids.append(build(obj, ctx, f"{scene.source}: objects[{k}]"))
    return solids

"""Scene -> manifold3d meshes: the third mirror (for the Blender add-on and mesh tests).

Standard library only: the manifold3d module is handed in, so importing this file
needs nothing.  Each node type builds its own mesh (its ``mesh`` face, next to its
SDF and GLSL in sdf.py and csg.py); transform.placed applies the transforms in the
scene's order (scale, rotate X then Y then Z, translate: manifold's own order), and
this module walks the tree and chooses the tessellation.

The tessellation tolerance is the largest distance allowed between the mesh and
the true surface, relative to the camera's distance from its target (so a scene and
the same scene scaled by 1000 get the same meshes, scaled): tolerance 1e-3 at a
camera 5 units away allows 5e-3.  A circle of radius r cut into n straight segments
strays from it by r (1 - cos(pi / n)), so n = ceil(pi / acos(1 - tolerance / r)).
manifold3d's sphere of n segments strays further, by about 2.7 times that: its triangles
are measured once (``sphere_sag``), and its segments are those of a circle that much larger.
A surface of revolution (a torus, a capsule) strays by its outline's sag plus its
revolution's: each is given half the tolerance.  So is each side of a sharp boolean: where
two surfaces cross, the rim it cuts lies on both meshes, so their sags add up there.

A level set (smooth CSG, the operators) samples the node's SDF on a grid of spacing
h = 4 T (GRID_PER_TOLERANCE), whose triangles have their corners on the surface: where the
surface's curvature radius rho is at least h / 2, a triangle's sag h^2 / (8 rho) is at most
T.  At a sharp feature (a box's edge inside a twist) the mesh cuts the corner: its error
follows the grid, about h / 2 (docs/PERFORMANCE.md measures it).  A grid past
limits.MESH_GRID is refused with the finest tolerance that fits.

A slow build reports its progress to a hook (``Ticker``): between objects, and every
TICK_EVERY samples inside a pure-Python level set.  A hook that returns True stops the
build there with ``Cancelled``: raising out of manifold3d's level-set callback is safe
(the exception comes back out of ``Manifold.level_set``, tests/test_mesh.py checks it).
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from ..compile import compile_distance
from ..limits import MESH_GRID
from ..nodes import MeshError, Node
from ..scene import Scene
from ..transform import placed
from ..vec import length, sub

DEFAULT_TOLERANCE = 1e-3
"""Relative to the camera's distance from its target (5e-3 with the camera 5 away)."""
GRID_PER_TOLERANCE = 4.0
"""A level set's grid spacing h, in tolerances (the module text)."""
MARGIN = 8.0
"""The margin, in tolerances, a level set's box has around the solid each side."""
FINEST_TOLERANCE = 1e-6
"""The finest tolerance taken (the CLI's --tolerance and the add-on's setting): below it,
manifold3d's level-set refinement works ever longer (minutes at 1e-100, without end near
the smallest floats) for no mesh a marcher's epsilon could tell apart."""
MAX_SEGMENTS = 1024
TICK_EVERY = 4096
"""Level-set samples between two calls of the progress hook."""


class Cancelled(Exception):  # noqa: N818 - a stop asked for, not an error
    """The progress hook asked the build to stop."""


@dataclass
class Ticker:
    """A build's progress, reported to ``hook(fraction done, what is being built)``; a hook that
    returns True stops the build (``Cancelled``).  The build is cut into pieces (``piece``), each a
    share of the whole; ``report`` says how far into the current piece it is."""

    hook: Callable[[float, str], bool]
    start: float = 0.0
    width: float = 1.0
    label: str = ""
    done: float = 0.0

    def piece(self, start: float, width: float, label: str) -> None:
        self.start, self.width, self.label = start, width, label
        self.report(0.0)

    def report(self, within: float) -> None:
        self.done = max(self.done, self.start + self.width * min(max(within, 0.0), 1.0))
        if self.hook(self.done, self.label):
            raise Cancelled(f"{self.label}: stopped" if self.label else "stopped")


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
    batch: bool | None = None
    """Level sets evaluated in one batch by the gl engine and marched in numpy (levelset.py);
    False: manifold3d's level_set, one pure-Python call a point (the Blender add-on's way);
    None: the batch where numpy and the gl engine are there (levelset.available)."""
    ticker: Ticker | None = None
    """Where the build reports its progress, and may be stopped (the module text)."""

    def segments(self, radius: float, multiple: int = 1) -> int:
        """Segments for a circle of this radius within the tolerance (a multiple of ``multiple``)."""
        if self.tolerance >= radius:
            n = 8
        else:  # acos(1 - x) as 2 asin(sqrt(x / 2)): the same angle, without 1 - x rounding to 1
            angle = 2.0 * math.asin(math.sqrt(0.5 * self.tolerance / radius))
            n = MAX_SEGMENTS if angle * MAX_SEGMENTS <= math.pi else max(8, math.ceil(math.pi / angle))
        return -(-min(n, MAX_SEGMENTS) // multiple) * multiple

    def sphere_segments(self, radius: float) -> int:
        """Segments for manifold3d's sphere of this radius within the tolerance."""
        return self.segments(sphere_sag(self.m3d) * radius, multiple=4)

    def margin(self) -> float:
        """How far a level set's box reaches past the solid's each side: MARGIN tolerances."""
        return MARGIN * self.tolerance

    def grid_edge(self, bounds: tuple[float, ...]) -> float:
        """The level-set grid's spacing: GRID_PER_TOLERANCE times the tolerance (the module text)."""
        return GRID_PER_TOLERANCE * self.tolerance

    def grid_points(self, bounds: tuple[float, ...]) -> float:
        edge = self.grid_edge(bounds)
        return math.prod(math.floor((bounds[k + 3] - bounds[k]) / edge) + 2 for k in range(3))

    def check_level_set(self, node: Node, bounds: tuple[float, ...]) -> None:
        """Refuse, before manifold3d starts, a grid past limits.MESH_GRID or a level set past the
        work budget (grid points x the node's evaluations a call, budget.py)."""
        from ..budget import EVALUATIONS, evaluations

        points, most = self.grid_points(bounds), MESH_GRID.value
        if points > most:
            finest = self.finest_fitting(bounds, most)
            fits = (f"the finest --tolerance that fits is {round_up(finest)}" if finest < math.inf
                    else "no tolerance fits")
            raise MeshError(f"its level set at this tolerance needs a grid of {points:,.0f} points (a spacing of "
                            f"{GRID_PER_TOLERANCE:g} x the tolerance, {self.grid_edge(bounds):.3g}); a mesh takes "
                            f"{MESH_GRID.advice()}: {fits}")
        work = points * evaluations(node)
        if work > EVALUATIONS.value:
            raise MeshError(f"its level set may take {work:,.3g} node evaluations ({points:,.0f} grid points x "
                            f"{evaluations(node):,.3g} a point); expected {EVALUATIONS.advice()}")

    def finest_fitting(self, bounds: tuple[float, ...], most: int) -> float:
        """The smallest relative tolerance whose grid in this box has at most ``most`` points; the
        box has its margin of MARGIN tolerances each side, which grows with the tolerance."""
        sizes = [max(bounds[k + 3] - bounds[k] - 2.0 * MARGIN * self.tolerance, 0.0) for k in range(3)]
        grown = 2.0 * MARGIN / GRID_PER_TOLERANCE  # the margins, in grid spacings

        def points(edge: float) -> float:
            return math.prod(math.floor(size / edge + grown) + 2 for size in sizes)

        if points(max(sizes) * 2.0) > most:
            return math.inf
        low, high = max(sizes) * 1e-9, max(sizes) * 2.0  # spacings: too fine, and fitting
        for _ in range(200):
            middle = math.sqrt(low * high)
            low, high = (middle, high) if points(middle) > most else (low, middle)
        return high / GRID_PER_TOLERANCE / self.reach * (1.0 + 1e-9)

    def finest_edge(self, bounds: tuple[float, ...]) -> float:
        """The grid spacing at the finest tolerance that fits this box within limits.MESH_GRID."""
        return GRID_PER_TOLERANCE * self.finest_fitting(bounds, MESH_GRID.value) * self.reach

    def level_set(self, node: Node, bounds: tuple[float, ...]):
        """A mesh of an SDF's zero set (manifold's level_set counts positive as inside)."""
        self.check_level_set(node, bounds)
        edge = self.grid_edge(bounds)
        if self.batch is None:
            try:
                from .levelset import available
            except ImportError:  # the Blender add-on ships without it (tools/build_extension.py)
                self.batch = False
            else:
                self.batch = available()
        if self.batch:
            from .levelset import level_set

            return level_set(self.m3d, node, bounds, edge)
        f = compile_distance(node)
        inside = (lambda x, y, z: -f(x, y, z)) if self.ticker is None else self.counted(f, self.grid_points(bounds))
        return self.m3d.Manifold.level_set(inside, list(bounds), edge, 0.0, self.tolerance)

    def counted(self, f, expected: float):
        """-f, reporting to the ticker every TICK_EVERY calls (the grid's points, then the
        snapping of its vertices to the surface: the fraction stops at the piece's end)."""
        ticker, calls = self.ticker, 0

        def inside(x: float, y: float, z: float) -> float:
            nonlocal calls
            calls += 1
            if calls % TICK_EVERY == 0:
                ticker.report(calls / expected)
            return -f(x, y, z)

        return inside


def round_up(x: float, digits: int = 3) -> str:
    """x to ``digits`` significant digits, rounded up: a tolerance that fits still fits."""
    scale = 10.0 ** (math.floor(math.log10(x)) - digits + 1)
    return f"{math.ceil(x / scale * (1.0 - 1e-12)) * scale:.{digits}g}"


CALIBRATION_SEGMENTS = tuple(range(20, 68, 4))
SAG_MARGIN = 1.02
"""The ratio wavers by a few per cent with n (2.61 to 2.73 over these): the largest, and 2% more."""


@functools.cache
def sphere_sag(m3d) -> float:
    """How many times a circle's sag, r (1 - cos(pi / n)), manifold3d's sphere of n segments
    strays from the true sphere, measured on its unit spheres of CALIBRATION_SEGMENTS: the
    largest of 1 - (a triangle's plane's distance from the centre), which no point of the
    triangle comes nearer, and |v| - 1 of its vertices (the sag is about 1 / n^2 for any n)."""
    return SAG_MARGIN * max(max(1.0, _sag(m3d, n) / (1.0 - math.cos(math.pi / n))) for n in CALIBRATION_SEGMENTS)


def _sag(m3d, segments: int) -> float:
    mesh = m3d.Manifold.sphere(1.0, segments).to_mesh()
    vertices = [tuple(v[:3]) for v in mesh.vert_properties.tolist()]
    worst = max(math.sqrt(x * x + y * y + z * z) - 1.0 for x, y, z in vertices)
    for i, j, k in mesh.tri_verts.tolist():
        a, b, c = vertices[i], vertices[j], vertices[k]
        u = (b[0] - a[0], b[1] - a[1], b[2] - a[2])
        v = (c[0] - a[0], c[1] - a[1], c[2] - a[2])
        n = (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])
        size = math.sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2])
        if size > 0.0:
            worst = max(worst, 1.0 - abs(n[0] * a[0] + n[1] * a[1] + n[2] * a[2]) / size)
    return worst


def context_for(scene: Scene, m3d, tolerance: float = DEFAULT_TOLERANCE, batch: bool | None = None,
                ticker: Ticker | None = None) -> MeshContext:
    """``tolerance`` is relative (see the module text); ``batch``: MeshContext.batch."""
    reach = length(sub(scene.camera.target, scene.camera.position))
    return MeshContext(m3d, tolerance * reach, scene.render.max_distance, scene.camera.position, reach, batch,
                       ticker)


def build(node: Node, ctx: MeshContext, path: str = "node"):
    """The manifold of a node and all below it, transformed.  ``path`` names the node
    (objects[2].children[0]) in the error if manifold3d fails."""
    below = children_context(node, ctx)
    children = ([build(child, below, f"{path}.children[{k}]") for k, child in enumerate(node.children)]
                if node.mesh_uses_children() else [None] * len(node.children))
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


def children_context(node: Node, ctx: MeshContext) -> MeshContext:
    """The context the node's children are meshed in: its share of the tolerance."""
    share = node.mesh_child_share()
    return ctx if share == 1.0 else dataclasses.replace(ctx, tolerance=share * ctx.tolerance)


def manifold_error(m3d) -> type[BaseException] | tuple[()]:
    """The exception manifold3d raises for a solid that failed (``ManifoldError``, whose
    ``code`` is the ``Error`` member that 3.x gave as ``status()``); 3.x has none."""
    return getattr(m3d, "ManifoldError", ())


def check_tree(node: Node, ctx: MeshContext, path: str) -> None:
    """Every node's ``check_mesh``, before anything is built: a repeat deep in the scene past
    its copies is refused in a moment, not after the meshes below it took minutes.  The
    children of a node that does not read their meshes are never built, and not checked."""
    if node.mesh_uses_children():
        below = children_context(node, ctx)
        for k, child in enumerate(node.children):  # the deepest first: the one to fix
            check_tree(child, below, f"{path}.children[{k}]")
    try:
        node.check_mesh(ctx)
    except MeshError as err:
        raise MeshError(f"{path}: {err}") from None


def build_scene(scene: Scene, m3d, tolerance: float = DEFAULT_TOLERANCE, batch: bool | None = None,
                progress: Callable[[float, str], bool] | None = None) -> list:
    """One manifold per top-level object; ``progress``: the hook of ``Ticker``."""
    ticker = Ticker(progress) if progress else None
    ctx = context_for(scene, m3d, tolerance, batch, ticker)
    for k, obj in enumerate(scene.objects):
        check_tree(obj, ctx, f"{scene.source}: objects[{k}]")
    solids = []
    for k, obj in enumerate(scene.objects):
        path = f"{scene.source}: objects[{k}]"
        if ticker:
            ticker.piece(k / len(scene.objects), 1.0 / len(scene.objects), path)
        solids.append(build(obj, ctx, path))
    if ticker:
        ticker.report(1.0)
    return solids

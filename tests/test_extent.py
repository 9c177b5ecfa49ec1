"""A mesh holds the whole solid: for every registry example and every one-child operator over
every shape, the exported mesh reaches as far along each axis as the SDF's zero set, found by
marching rays along that axis, within the mesh's tolerance.

A level-set mesh samples the node's ``bounds`` box, so the box must hold the solid, a bound's
slack included (``Node.slack``): the rounded ellipsoid was once clipped flat at |x| = 0.923,
where its solid reaches 1.013, because its box was grown by the radius and not by the radius
times the ellipsoid's slack."""

from __future__ import annotations

import manifold3d
import pytest
from registry import ONE_CHILD, SHAPES, load_node, over, registry_nodes

from raymarch_core.compile import compile_distance
from raymarch_core.cull import placed_box
from raymarch_core.engines.mesh import MeshContext, build
from raymarch_core.nodes import Node, slack_of

TOLERANCE = 0.01
"""The meshes' tolerance (absolute: the test's context has reach 1)."""
ALLOWED = 3.0 ** 0.5 * 4.0 * TOLERANCE
"""How far a mesh's extent may differ from the solid's: the tolerance either way, and at a sharp
tip, which the grid cuts (a bent cone's apex), a level set's grid cell: marching cubes puts its
vertices on the cells' edges only, so a tip inside a cell of side 4 tolerances is cut off by up
to the cell's diagonal (the bent cone's: 1.03 cells along +y)."""
HIT = 1e-5


def bounded(name: str, node: Node) -> bool:
    return not name.startswith("plane")  # a plane's mesh is a slab as wide as the marcher's reach


def cases() -> list[tuple[str, Node]]:
    found = [(name, node) for name, node in registry_nodes() if bounded(name, node)]
    for op in ONE_CHILD:
        for shape in SHAPES:
            if shape == "plane":
                continue
            found.append((f"{op}-over-{shape}", load_node(over(op, shape))))
    return found


def march(f, axis: int, sign: float, start: float, across: tuple[float, float]) -> float | None:
    """The coordinate along ``axis`` where a ray from ``start`` toward -sign first meets the
    solid, on the line through ``across`` (the other two coordinates), or None."""
    t, end = 0.0, 2.0 * abs(start) + 8.0
    while t < end:
        p = [0.0, 0.0, 0.0]
        p[axis] = start - sign * t
        p[(axis + 1) % 3], p[(axis + 2) % 3] = across
        d = f(*p)
        if d < HIT:
            return p[axis]
        t += max(d, HIT)
    return None


def extent(f, axis: int, sign: float, box: tuple) -> float:
    """The farthest the solid reaches along sign * axis: rays on a grid of lines over ``box``'s
    other two sides (grown), then twice on a finer grid around the farthest line."""
    u, v = (axis + 1) % 3, (axis + 2) % 3
    start = sign * (max(abs(box[axis]), abs(box[axis + 3])) + 1.0)
    lo_u, hi_u, lo_v, hi_v = box[u] - 0.3, box[u + 3] + 0.3, box[v] - 0.3, box[v + 3] + 0.3
    best, at, n = None, None, 20
    step_u, step_v = (hi_u - lo_u) / n, (hi_v - lo_v) / n
    points = [(lo_u + i * step_u, lo_v + j * step_v) for i in range(n + 1) for j in range(n + 1)]
    for _ in range(3):
        for point in points:
            hit = march(f, axis, sign, start, point)
            if hit is not None and (best is None or sign * hit > sign * best):
                best, at = hit, point
        assert best is not None, "no ray met the solid"
        step_u, step_v = step_u / 4.0, step_v / 4.0
        points = [(at[0] + i * step_u, at[1] + j * step_v) for i in range(-4, 5) for j in range(-4, 5)]
    return best


CASES = cases()


def side(axis: int, sign: float) -> str:
    return f"{'-' if sign < 0 else '+'}{'xyz'[axis]}"


@pytest.mark.parametrize("name,node", CASES, ids=[c[0] for c in CASES])
def test_the_mesh_and_the_bounds_box_reach_as_far_as_the_solid(name, node):
    """The box with no margin at all (a level set adds 8 tolerances around it, which would
    hide a box too small by less at this test's coarse tolerance), the mesh within ALLOWED."""
    ctx = MeshContext(manifold3d, TOLERANCE, 10.0, (0.0, 0.0, 0.0), 1.0)
    mesh_box = build(node, ctx).bounding_box()
    lo, hi = placed_box(node)[0]
    f = compile_distance(node)
    for axis in range(3):
        for sign, mesh_side, box_side in ((-1.0, mesh_box[axis], lo[axis]), (1.0, mesh_box[axis + 3], hi[axis])):
            solid_side = extent(f, axis, sign, mesh_box)
            assert sign * (box_side - solid_side) >= -HIT, (
                f"{name}: along {side(axis, sign)} the bounds box ends at {box_side:.4f}, the solid reaches "
                f"{solid_side:.4f}: a level set in that box clips the mesh")
            assert abs(mesh_side - solid_side) <= ALLOWED, (
                f"{name}: along {side(axis, sign)} the mesh reaches {mesh_side:.4f}, the solid {solid_side:.4f}: "
                f"the mesh is {'clipped' if sign * (solid_side - mesh_side) > 0 else 'too big'}")


def test_the_rounded_ellipsoid_is_not_clipped_at_the_default_tolerance():
    """The issue's case: at 1e-3 the level set's margin is too thin to hide a box too small (here
    2.5e-3: a grid at 1e-3 is past the limit)."""
    node = load_node(over("round", "ellipsoid"))
    ctx = MeshContext(manifold3d, 2.5e-3, 10.0, (0.0, 0.0, 0.0), 1.0)
    mesh_box = build(node, ctx).bounding_box()
    reach = extent(compile_distance(node), 0, 1.0, mesh_box)
    assert reach == pytest.approx(0.8 * (1.0 + 0.12 / 0.45), abs=1e-3)  # min(radii) (k - 1) = r: k = 1 + r / 0.45
    assert mesh_box[3] == pytest.approx(reach, abs=3e-3), "the mesh is clipped short of the solid"


def test_every_box_comes_with_a_known_slack():
    """A box whose distance may dip below it by an unknown amount could not be grown by a round."""
    for name, node in CASES:
        for part in node.walk():
            if placed_box(part)[0] is not None:
                assert slack_of(part) is not None and slack_of(part) >= 1.0, name

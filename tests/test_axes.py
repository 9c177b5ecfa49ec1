"""The axis frame (axes.py) is one rule, and every face of every node with an ``axis`` key
follows it: for each axis value, the mesh's vertices lie on the distance's zero set."""

from __future__ import annotations

import copy

import manifold3d
import pytest
from registry import load_node

from raymarch_core import axes
from raymarch_core.compile import compile_distance
from raymarch_core.engines.mesh import MeshContext, build
from raymarch_core.nodes import NODE_TYPES

POINT = (0.3, -1.7, 2.9)


@pytest.mark.parametrize("axis", axes.NAMES)
def test_the_frame_is_one_turn_of_x_y_z(axis):
    a, b, h = axes.split(axis)(*POINT)
    assert axes.assemble(axis)(a, b, h) == POINT
    assert (a, b, h) == tuple(POINT[k] for k in axes.ORDER[axis])
    assert h == POINT["xyz".index(axis)] and axes.unit(axis)["xyz".index(axis)] == 1.0
    swizzled = tuple(POINT["xyz".index(c)] for c in axes.swizzle(axis))
    assert swizzled == (a, b, h)
    assert tuple((a, b, h)["xyz".index(c)] for c in axes.inverse_swizzle(axis)) == POINT
    m = axes.matrix(axis)
    assert tuple(sum(m[i][k] * (a, b, h)[k] for k in range(3)) for i in range(3)) == POINT
    det = (m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
           + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]))
    assert det == 1.0  # a rotation: a mesh turned by it keeps its handedness


AXIAL = [(name, k) for name, cls in NODE_TYPES.items() if "axis" in cls.KEYS for k in range(len(cls.EXAMPLES))]


@pytest.mark.parametrize("name,k", AXIAL, ids=[f"{n}-{k}" for n, k in AXIAL])
@pytest.mark.parametrize("axis", axes.NAMES)
def test_the_mesh_lies_on_the_distances_surface_for_every_axis(name, k, axis):
    table = dict(copy.deepcopy(NODE_TYPES[name].EXAMPLES[k]), type=name, axis=axis)
    node = load_node(table)
    ctx = MeshContext(manifold3d, 1e-2 if node.children else 1e-3, 10.0, (0.0, 0.0, 0.0), 1.0)
    solid = build(node, ctx)
    f = compile_distance(node)
    vertices = solid.to_mesh().vert_properties
    worst = max(abs(f(*(float(c) for c in v[:3]))) for v in vertices)
    # a primitive's vertices are on its surface (to manifold3d's float32); a level set's
    # within its grid (size / 96)
    allowed = 1e-6 if not node.children else 0.03
    assert worst <= allowed, f"{name} about {axis}: a mesh vertex lies {worst:.3g} off the surface"
    lo, hi = solid.bounding_box()[:3], solid.bounding_box()[3:]
    assert len(vertices) > 8 and all(h > lo_ for lo_, h in zip(lo, hi, strict=True))

"""Every manifold3d call the project makes, as it makes it, under the pinned version.

manifold3d changed behaviour between majors once already (4.0 raises ``ManifoldError``
where 3.x set ``status()``), so each call site is pinned here by what the project
relies on: the sign convention of ``level_set``, the units of ``ray_cast``'s distance,
the buffers of ``to_mesh`` as the Blender add-on casts them, and so on.  The suite runs
against the versions in constraints/ (tests/test_locks.py checks that this is what is
installed); tools/check-latest.sh runs it against the newest releases.
"""

from __future__ import annotations

import math

import pytest

m3d = pytest.importorskip("manifold3d")

from raymarch_core.engines.mesh import manifold_error  # noqa: E402

SEGMENTS = 64


def close_volume(solid, expected: float, rel: float) -> None:
    assert solid.status() == m3d.Error.NoError
    assert solid.volume() == pytest.approx(expected, rel=rel)


def test_the_error_members_the_messages_name():
    """engines/mesh.build writes the member's name (NotManifold) in its message."""
    assert m3d.Error.NoError.name == "NoError"
    assert m3d.Error.NotManifold.name == "NotManifold"
    assert m3d.Manifold.sphere(1.0, 16).status() == m3d.Error.NoError


def test_a_mesh_that_is_not_closed_fails_as_a_status_or_an_error():
    """3.x: a solid whose status() is NotManifold; 4.x: ManifoldError whose code is NotManifold."""
    import numpy as np

    verts = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], dtype=np.float32)
    tris = np.array([[0, 1, 2]], dtype=np.uint32)
    try:
        code = m3d.Manifold(m3d.Mesh(verts, tris)).status()
    except manifold_error(m3d) as err:
        code = err.code
    assert code == m3d.Error.NotManifold


def test_primitives_as_the_nodes_build_them():
    close_volume(m3d.Manifold.sphere(1.0, SEGMENTS), 4.0 / 3.0 * math.pi, 0.01)
    close_volume(m3d.Manifold.cube((2.0, 4.0, 6.0), True), 48.0, 1e-12)
    # cylinder(height, radius_low, radius_high, segments, center): the cylinder and cone nodes
    close_volume(m3d.Manifold.cylinder(2.0, 1.0, 1.0, SEGMENTS, True), 2.0 * math.pi, 0.01)
    close_volume(m3d.Manifold.cylinder(3.0, 1.0, 0.0, SEGMENTS, False), math.pi, 0.01)
    box = m3d.Manifold.cube((2.0, 2.0, 2.0), True).bounding_box()
    assert tuple(box) == pytest.approx((-1.0, -1.0, -1.0, 1.0, 1.0, 1.0))
    cone = m3d.Manifold.cylinder(3.0, 1.0, 0.0, SEGMENTS, False).bounding_box()
    assert (cone[2], cone[5]) == pytest.approx((0.0, 3.0))  # not centred: the base at z = 0


def test_transforms_in_the_scene_order():
    """transform.placed: scale, rotate (degrees about X, then Y, then Z), translate."""
    solid = m3d.Manifold.cube((2.0, 1.0, 1.0), True).scale((2.0, 2.0, 2.0)).rotate((0.0, 0.0, 90.0))
    solid = solid.translate((10.0, 0.0, 0.0))
    lo_x, lo_y, _, hi_x, hi_y, _ = solid.bounding_box()
    assert (lo_x, hi_x, lo_y, hi_y) == pytest.approx((9.0, 11.0, -2.0, 2.0), abs=1e-9)


def test_booleans_and_batch_boolean():
    a = m3d.Manifold.cube((2.0, 2.0, 2.0), True)
    b = m3d.Manifold.cube((2.0, 2.0, 2.0), True).translate((1.0, 0.0, 0.0))
    close_volume(a + b, 12.0, 1e-9)
    close_volume(a ^ b, 4.0, 1e-9)
    close_volume(a - b, 4.0, 1e-9)
    far = a.translate((10.0, 0.0, 0.0))
    close_volume(m3d.Manifold.batch_boolean([a, b, far], m3d.OpType.Add), 20.0, 1e-9)
    empty = a ^ far  # disjoint: an empty result, with no error
    assert empty.status() == m3d.Error.NoError and empty.num_vert() == 0 and empty.is_empty()


def test_hulls():
    """batch_hull of corner spheres (the rounded box), hull_points (the octahedron)."""
    corners = [(x, y, z) for x in (-1.0, 1.0) for y in (-1.0, 1.0) for z in (-1.0, 1.0)]
    hull = m3d.Manifold.batch_hull([m3d.Manifold.sphere(0.5, SEGMENTS).translate(c) for c in corners])
    rounded = 8.0 + 3 * 4.0 * 0.5 * 2.0 + 3 * math.pi * 0.25 * 2.0 + 4.0 / 3.0 * math.pi * 0.125
    close_volume(hull, rounded, 0.01)
    tips = [(s * (k == 0), s * (k == 1), s * (k == 2)) for k in range(3) for s in (-1.0, 1.0)]
    close_volume(m3d.Manifold.hull_points([tuple(float(v) for v in t) for t in tips]), 4.0 / 3.0, 1e-9)


def test_trim_by_plane_and_mirror():
    """operators.Mirror: keep the positive half, add its reflection."""
    ball = m3d.Manifold.sphere(1.0, SEGMENTS).translate((0.5, 0.0, 0.0))
    half = ball.trim_by_plane((1.0, 0.0, 0.0), 0.0)
    assert half.bounding_box()[0] == pytest.approx(0.0, abs=1e-9)
    both = half + half.mirror((1.0, 0.0, 0.0))
    assert both.volume() == pytest.approx(2.0 * half.volume(), rel=1e-9)
    assert both.bounding_box()[0] == pytest.approx(-both.bounding_box()[3], abs=1e-9)


def test_revolve_of_a_cross_section():
    """shapes.Capsule: an outline in (x, y) revolved about y, which becomes z."""
    square = m3d.CrossSection([[(0.0, 0.0), (1.0, 0.0), (1.0, 2.0), (0.0, 2.0)]])
    solid = square.revolve(SEGMENTS)
    close_volume(solid, 2.0 * math.pi, 0.01)
    lo_z, hi_z = solid.bounding_box()[2], solid.bounding_box()[5]
    assert (lo_z, hi_z) == pytest.approx((0.0, 2.0), abs=1e-9)
    circle = m3d.CrossSection.circle(0.25, SEGMENTS).translate((1.0, 0.0))
    close_volume(circle.revolve(SEGMENTS), 2.0 * math.pi ** 2 * 1.0 * 0.25 ** 2, 0.01)


def test_level_set_signature_and_sign():
    """level_set(f, bounds, edge, level, tolerance): positive is inside (engines/mesh negates the SDF)."""
    solid = m3d.Manifold.level_set(lambda x, y, z: 1.0 - math.sqrt(x * x + y * y + z * z),
                                   [-1.5, -1.5, -1.5, 1.5, 1.5, 1.5], 0.05, 0.0, 1e-4)
    close_volume(solid, 4.0 / 3.0 * math.pi, 0.02)


def test_ray_cast_distance_is_a_fraction_of_the_segment():
    """checks/meshcheck: the hit's distance times the segment's length is t."""
    ball = m3d.Manifold.sphere(1.0, SEGMENTS)
    hits = ball.ray_cast((0.0, 0.0, 5.0), (0.0, 0.0, -95.0))
    assert hits, "a ray through the centre hits the sphere"
    assert hits[0].distance * 100.0 == pytest.approx(4.0, abs=1e-9)  # a vertex sits at the pole
    assert hits == sorted(hits, key=lambda h: h.distance)
    assert not ball.ray_cast((5.0, 5.0, 5.0), (5.0, 5.0, -95.0))


def test_to_mesh_buffers_cast_as_the_blender_add_on_casts_them():
    """blender_addon/build.fill_mesh: flat float32 positions and uint32 triangles, no numpy."""
    solid = m3d.Manifold.cube((2.0, 2.0, 2.0), True)
    data = solid.to_mesh()
    verts = memoryview(data.vert_properties).cast("B").cast("f")
    tris = memoryview(data.tri_verts).cast("B").cast("I")
    width = data.vert_properties.shape[1]
    assert width == 3 and len(verts) == 3 * solid.num_vert() and len(tris) == 3 * solid.num_tri()
    assert solid.num_tri() == 12 and max(tris) == solid.num_vert() - 1
    assert sorted({abs(v) for v in verts}) == [1.0]

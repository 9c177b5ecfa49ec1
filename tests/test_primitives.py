"""Lesson 2: where the format says a primitive is exact, it is."""

from __future__ import annotations

import math
import random

import pytest

from raymarch_core.compile import compile_distance
from raymarch_core.sdf import Box, Plane, Sphere, Torus

rng = random.Random(1234)


def random_points(n: int, spread: float = 3.0) -> list[tuple[float, float, float]]:
    return [tuple(rng.uniform(-spread, spread) for _ in range(3)) for _ in range(n)]


def gradient_length(f, p, h=1e-6) -> float:
    x, y, z = p
    gx = (f(x + h, y, z) - f(x - h, y, z)) / (2 * h)
    gy = (f(x, y + h, z) - f(x, y - h, z)) / (2 * h)
    gz = (f(x, y, z + h) - f(x, y, z - h)) / (2 * h)
    return math.sqrt(gx * gx + gy * gy + gz * gz)


# Closest surface points, worked out geometrically (no SDF code shared).
def closest_on_sphere(p, c, r):
    v = [p[k] - c[k] for k in range(3)]
    n = math.sqrt(sum(x * x for x in v))
    return tuple(c[k] + r * v[k] / n for k in range(3))


def closest_on_box(p, c, b):
    lo = [c[k] - b[k] for k in range(3)]
    hi = [c[k] + b[k] for k in range(3)]
    inside = all(lo[k] < p[k] < hi[k] for k in range(3))
    if not inside:
        return tuple(min(max(p[k], lo[k]), hi[k]) for k in range(3))
    # inside: push the nearest face coordinate out
    options = []
    for k in range(3):
        for face in (lo[k], hi[k]):
            q = list(p)
            q[k] = face
            options.append((abs(p[k] - face), tuple(q)))
    return min(options)[1]


def closest_on_torus_z(p, c, r1, r2):
    x, y, z = (p[k] - c[k] for k in range(3))
    rho = math.hypot(x, y)
    ring = (r1 * x / rho, r1 * y / rho, 0.0)  # nearest point of the core circle
    v = (x - ring[0], y - ring[1], z - ring[2])
    n = math.sqrt(sum(t * t for t in v))
    return tuple(c[k] + ring[k] + r2 * v[k] / n for k in range(3))


EXACT = [
    (Sphere(center=(0.3, -0.2, 0.1), radius=1.2), lambda p: closest_on_sphere(p, (0.3, -0.2, 0.1), 1.2)),
    (Box(center=(0.1, 0.2, -0.3), half_size=(0.8, 0.5, 1.1)),
     lambda p: closest_on_box(p, (0.1, 0.2, -0.3), (0.8, 0.5, 1.1))),
    (Torus(center=(0.2, 0.0, -0.1), major_radius=1.3, minor_radius=0.4),
     lambda p: closest_on_torus_z(p, (0.2, 0.0, -0.1), 1.3, 0.4)),
]


@pytest.mark.parametrize("node,closest", EXACT, ids=lambda v: getattr(v, "type_name", ""))
def test_exact_primitive_equals_distance_to_its_surface(node, closest):
    f = compile_distance(node)
    for p in random_points(300):
        q = closest(p)
        assert abs(f(*q)) < 1e-9, "the closest point must lie on the zero set"
        distance = math.dist(p, q)
        assert abs(abs(f(*p)) - distance) < 1e-9


@pytest.mark.parametrize("node,closest", EXACT, ids=lambda v: getattr(v, "type_name", ""))
def test_exact_primitive_has_unit_gradient_off_the_surface(node, closest):
    f = compile_distance(node)
    checked = 0
    for p in random_points(300):
        if abs(f(*p)) > 0.05:  # away from the surface (and from creases inside a box)
            g = gradient_length(f, p)
            if isinstance(node, Box) and f(*p) < 0:
                continue  # inside a box the gradient is 1 but has creases on the medial planes
            assert g == pytest.approx(1.0, abs=1e-5)
            checked += 1
    assert checked > 100


def test_box_agrees_with_sampled_surface_points():
    """f(p) is the distance to the nearest of many points sampled on the box's faces."""
    box = Box(center=(0.0, 0.0, 0.0), half_size=(1.0, 0.5, 0.75))
    f = compile_distance(box)
    n = 40
    samples = []
    b = box.half_size
    for k in range(3):
        u, v = [a for a in range(3) if a != k]
        for sign in (-1.0, 1.0):
            for iu in range(n + 1):
                for iv in range(n + 1):
                    q = [0.0, 0.0, 0.0]
                    q[k] = sign * b[k]
                    q[u] = -b[u] + 2 * b[u] * iu / n
                    q[v] = -b[v] + 2 * b[v] * iv / n
                    samples.append(tuple(q))
    spacing = 2 * max(b) / n
    for p in random_points(40, spread=2.5):
        nearest = min(math.dist(p, q) for q in samples)
        assert abs(abs(f(*p)) - nearest) <= spacing


def test_plane_is_signed_distance():
    plane = Plane(normal=(0.0, 0.6, 0.8), offset=-0.5)
    f = compile_distance(plane)
    for p in random_points(100):
        # the distance to the plane n.x = 0.5, by projection
        assert f(*p) == pytest.approx(0.6 * p[1] + 0.8 * p[2] - 0.5, abs=1e-12)
        assert gradient_length(f, p) == pytest.approx(1.0, abs=1e-6)


@pytest.mark.parametrize("node,inside", [
    (EXACT[0][0], (0.3, -0.2, 0.1)),
    (EXACT[1][0], (0.1, 0.2, -0.3)),
    (EXACT[2][0], (1.5, 0.0, -0.1)),
    (Plane(normal=(0.0, 1.0, 0.0), offset=0.0), (0.0, -1.0, 0.0)),
], ids=["sphere", "box", "torus", "plane"])
def test_sign_convention_negative_inside_positive_outside(node, inside):
    f = compile_distance(node)
    assert f(*inside) < 0
    assert f(10.0, 10.0, 10.0) > 0


@pytest.mark.parametrize("axis", ["x", "y", "z"])
def test_torus_axis_is_the_axis_of_symmetry(axis):
    f = compile_distance(Torus(center=(0.0, 0.0, 0.0), major_radius=1.0, minor_radius=0.25, axis=axis))
    k = "xyz".index(axis)
    on_axis = [0.0, 0.0, 0.0]
    on_axis[k] = 0.7
    assert f(*on_axis) == pytest.approx(math.hypot(1.0, 0.7) - 0.25)
    across = [1.0, 1.0, 1.0]
    across[k] = 0.0
    across = [v / math.sqrt(2) if v else 0.0 for v in across]
    assert f(*across) == pytest.approx(-0.25)  # on the core circle


def test_implicit_torus_has_the_same_surface_and_is_a_safe_bound():
    exact = compile_distance(Torus(center=(0.0, 0.0, 0.0), major_radius=1.0, minor_radius=0.3))
    implicit = compile_distance(Torus(center=(0.0, 0.0, 0.0), major_radius=1.0, minor_radius=0.3,
                                      formula="implicit"))
    for p in random_points(500):
        e, i = exact(*p), implicit(*p)
        assert (e > 0) == (i > 0)
        if e > 0:
            assert 0 < i <= e + 1e-12, "outside, the estimate never exceeds the distance"
    # the seed's raw formula overshoots far away; f / |grad f| does not
    far = (5.0, 0.0, 0.0)
    raw = (math.hypot(5.0, 0.0) - 1.0) ** 2 - 0.3**2
    assert raw > exact(*far) > implicit(*far) > 0


def test_implicit_torus_where_the_gradient_vanishes_is_finite():
    implicit = compile_distance(Torus(center=(0.0, 0.0, 0.0), major_radius=1.0, minor_radius=0.3,
                                      formula="implicit"))
    value = implicit(1.0, 0.0, 0.0)  # on the core circle: grad f = 0
    assert math.isfinite(value) and value < 0


def test_transformed_box_matches_manual_inverse_transform():
    from raymarch_core.transform import rotation_matrix

    node = Box(center=(0.0, 0.0, 0.0), half_size=(0.5, 0.3, 0.2), scale=1.7, rotate=(20.0, -35.0, 50.0),
               translate=(0.4, -0.3, 1.0))
    f = compile_distance(node)
    plain = compile_distance(Box(center=(0.0, 0.0, 0.0), half_size=(0.5, 0.3, 0.2)))
    r = rotation_matrix(20.0, -35.0, 50.0)
    for p in random_points(100):
        q = [p[k] - node.translate[k] for k in range(3)]
        local = [sum(r[row][col] * q[row] for row in range(3)) / 1.7 for col in range(3)]  # R^T q / s
        assert f(*p) == pytest.approx(1.7 * plain(*local), abs=1e-12)
        if abs(f(*p)) > 0.05 and f(*p) > 0:
            assert gradient_length(f, p) == pytest.approx(1.0, abs=1e-5)


def test_rotation_order_is_x_then_y_then_z():
    from raymarch_core.transform import rotation_matrix

    r = rotation_matrix(90.0, 90.0, 0.0)
    # +Y rotated 90 degrees about X goes to +Z, then about Y goes to +X.
    v = [sum(r[i][j] * (0.0, 1.0, 0.0)[j] for j in range(3)) for i in range(3)]
    assert v == pytest.approx([1.0, 0.0, 0.0], abs=1e-12)

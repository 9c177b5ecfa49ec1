"""The shapes beyond the seed (shapes.py): each distance checked against the analytic caster,
an independent piece of code, and each mesh's volume against its closed form.

The registry walk (test_registry.py) already gives every shape its point-wise GLSL agreement,
parity in both engines, analytic depth agreement, mesh vertices on the zero set and bounds.
Here: an *exact* distance is the distance to the nearest surface point (the shortest of many
rays cast from p by the analytic caster, which shares no formula with it), a *bound* never
exceeds it, and the loader refuses what a shape cannot be."""

from __future__ import annotations

import math
import random

import pytest
from registry import load_node

from raymarch_core.checks.analytic import spans_of
from raymarch_core.compile import compile_distance
from raymarch_core.scene import loads_scene
from raymarch_core.schema import SceneError
from raymarch_core.vec import normalize

EXACT = {
    "capsule": {"a": [-0.5, -0.3, 0.1], "b": [0.4, 0.5, -0.2], "radius": 0.35},
    "cylinder": {"center": [0.1, 0.0, -0.1], "radius": 0.5, "half_height": 0.6, "axis": "z"},
    "cone": {"center": [0.0, -0.6, 0.0], "height": 1.2, "radius": 0.6},
    "frustum": {"center": [-0.5, 0.1, 0.0], "height": 1.0, "radius": 0.5, "top_radius": 0.25, "axis": "x"},
    "rounded_box": {"center": [0.0, 0.05, 0.0], "half_size": [0.6, 0.4, 0.5], "radius": 0.15},
    "octahedron": {"center": [0.05, 0.0, -0.05], "size": 0.85},
}


def node_of(name: str, table: dict):
    return load_node(dict(table, type="cone" if name == "frustum" else name))


def directions(n: int, seed: int):
    rng = random.Random(seed)
    return [normalize(tuple(rng.gauss(0.0, 1.0) for _ in range(3))) for _ in range(n)]


def nearest_by_rays(node, p, rays) -> float:
    """The shortest distance from p to the surface along any of the rays (the analytic caster)."""
    best = math.inf
    for d in rays:
        for span in spans_of(node, p, d, 0):
            for t in (span.t_in, span.t_out):
                if 0.0 < t < best:
                    best = t
    return best


def outside_points(f, n: int, seed: int):
    rng = random.Random(seed)
    found = []
    while len(found) < n:
        p = tuple(rng.uniform(-1.6, 1.6) for _ in range(3))
        if f(*p) > 0.02:
            found.append(p)
    return found


def downhill(f, p, h=1e-6):
    """-grad f at p, normalised: toward the nearest surface point, if f is a distance."""
    g = [(f(*[p[j] + (h if j == k else 0.0) for j in range(3)]) - f(*[p[j] - (h if j == k else 0.0)
                                                                     for j in range(3)])) for k in range(3)]
    return normalize(tuple(-v for v in g))


@pytest.mark.parametrize("name", list(EXACT))
def test_an_exact_shape_gives_the_distance_to_its_nearest_surface_point(name):
    node = node_of(name, EXACT[name])
    f = compile_distance(node)
    rays = directions(2000, 1)
    for p in outside_points(f, 25, 2):
        # no ray reaches the surface sooner than the SDF says (a bound) ...
        assert f(*p) <= nearest_by_rays(node, p, rays) + 1e-9, p
        # ... and the solid comes that near: the caster finds it within 1e-4 of the foot point
        # p + f(p) (-grad f), the nearest surface point if f is the distance
        foot = tuple(p[k] + f(*p) * g for k, g in enumerate(downhill(f, p)))
        assert any(inside(node, tuple(foot[k] + 1e-4 * v[k] for k in range(3))) for v in rays[:400]), p


def inside(node, q) -> bool:
    """Whether q is in the solid, by the analytic caster: a span around t = 0 on a ray from q."""
    return any(span.t_in <= 0.0 <= span.t_out for span in spans_of(node, q, (0.0, 0.0, 1.0), 0))


def test_the_ellipsoid_is_a_bound_and_exact_only_on_a_sphere():
    long = load_node({"type": "ellipsoid", "center": [0.0, 0.0, 0.0], "radii": [1.0, 0.4, 0.6]})
    f = compile_distance(long)
    rays = directions(3000, 3)
    under = []
    for p in outside_points(f, 12, 4):
        nearest = nearest_by_rays(long, p, rays)
        assert f(*p) <= nearest + 1e-9, (p, f(*p), nearest)  # a bound: never too long a step
        under.append(f(*p) / nearest)
    assert min(under) < 0.9  # and not exact: it underestimates somewhere
    round_one = load_node({"type": "ellipsoid", "center": [0.0, 0.0, 0.0], "radii": [0.5, 0.5, 0.5]})
    sphere = load_node({"type": "sphere", "center": [0.0, 0.0, 0.0], "radius": 0.5})
    for p in outside_points(compile_distance(sphere), 50, 5):
        assert compile_distance(round_one)(*p) == pytest.approx(compile_distance(sphere)(*p), abs=1e-12)


VOLUMES = {
    "capsule": lambda n: math.pi * n.radius ** 2 * math.dist(n.a, n.b) + 4 / 3 * math.pi * n.radius ** 3,
    "cylinder": lambda n: math.pi * n.radius ** 2 * 2 * n.half_height,
    "cone": lambda n: math.pi * n.height / 3 * (n.radius ** 2 + n.radius * n.top_radius + n.top_radius ** 2),
    "frustum": lambda n: math.pi * n.height / 3 * (n.radius ** 2 + n.radius * n.top_radius + n.top_radius ** 2),
    "rounded_box": lambda n: _rounded_box_volume([2 * (h - n.radius) for h in n.half_size], n.radius),
    "octahedron": lambda n: 4 / 3 * n.size ** 3,
}


def _rounded_box_volume(sides, r):
    a, b, c = sides  # Steiner: the box, its faces pushed out by r, its edges' quarter tubes, its corners' ball
    return a * b * c + 2 * r * (a * b + b * c + c * a) + math.pi * r * r * (a + b + c) + 4 / 3 * math.pi * r ** 3


@pytest.mark.parametrize("name", [*VOLUMES, "ellipsoid"])
def test_each_mesh_holds_the_volume_of_its_shape(name):
    manifold3d = pytest.importorskip("manifold3d")
    from raymarch_core.engines.mesh import build_scene

    table = EXACT.get(name, {"center": [0.0, 0.0, 0.1], "radii": [0.8, 0.45, 0.55]})
    node = node_of(name, table)
    scene = loads_scene('format = 1\n[camera]\nposition = [0.0, 0.8, 3.5]\ntarget = [0.0, 0.0, 0.0]\n')
    scene = scene.__class__(scene.camera, objects=(node,))
    solid = build_scene(scene, manifold3d)[0]
    expected = 4 / 3 * math.pi * 0.8 * 0.45 * 0.55 if name == "ellipsoid" else VOLUMES[name](node)
    assert solid.volume() == pytest.approx(expected, rel=2e-3)


def scene_with(node_toml: str) -> str:
    return ('format = 1\n[camera]\nposition = [0.0, 0.0, 5.0]\ntarget = [0.0, 0.0, 0.0]\n'
            f'[[objects]]\n{node_toml}')


@pytest.mark.parametrize(("node_toml", "path", "words"), [
    ('type = "rounded_box"\ncenter = [0, 0, 0]\nhalf_size = [0.5, 0.2, 0.5]\nradius = 0.3\n',
     "objects[0].radius", "at most the smallest half size, 0.2"),
    ('type = "rounded_box"\ncenter = [0, 0, 0]\nhalf_size = [0.5, 0.2, 0.5]\nradius = 0\n',
     "objects[0].radius", "a positive number"),
    ('type = "cone"\ncenter = [0, 0, 0]\nheight = 1\nradius = 0.5\ntop_radius = -0.1\n',
     "objects[0].top_radius", "a number >= 0"),
    ('type = "cone"\ncenter = [0, 0, 0]\nheight = 0\nradius = 0.5\n', "objects[0].height", "a positive number"),
    ('type = "cylinder"\ncenter = [0, 0, 0]\nradius = 0.5\nhalf_height = 1\naxis = "w"\n', "objects[0].axis",
     '"x"'),
    ('type = "capsule"\na = [0, 0, 0]\nb = [0, 0, 1e-30]\nradius = 0.5\n', "objects[0].b", "from a, or a itself"),
    ('type = "ellipsoid"\ncenter = [0, 0, 0]\nradii = [1, -1, 1]\n', "objects[0].radii[1]", "positive"),
    ('type = "octahedron"\ncenter = [0, 0, 0]\n', "objects[0].size", "required"),
])
def test_the_loader_refuses_what_a_shape_cannot_be(node_toml, path, words):
    with pytest.raises(SceneError) as caught:
        loads_scene(scene_with(node_toml), "bad.toml")
    message = str(caught.value)
    assert message.startswith("bad.toml: ") and f"{path}:" in message and words in message, message


def test_a_pointed_cone_and_a_capsule_of_one_point_still_work():
    capsule = load_node({"type": "capsule", "a": [0.1, 0.2, 0.3], "b": [0.1, 0.2, 0.3], "radius": 0.5})
    sphere = load_node({"type": "sphere", "center": [0.1, 0.2, 0.3], "radius": 0.5})
    f, g = compile_distance(capsule), compile_distance(sphere)
    for p in outside_points(g, 30, 6):
        assert f(*p) == pytest.approx(g(*p), abs=1e-12)
    cone = node_of("cone", EXACT["cone"])
    tip = (0.0, -0.6 + 1.2, 0.0)
    assert abs(compile_distance(cone)(*tip)) < 1e-12
    assert compile_distance(cone)(0.0, 0.7, 0.0) == pytest.approx(0.1)  # straight above the tip

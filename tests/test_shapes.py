"""The shapes beyond the seed (shapes.py): what the registry walk cannot derive.

The registry walk gives every shape its point-wise GLSL agreement, parity in both engines,
analytic depth agreement, mesh vertices on the zero set and bounds (test_registry.py), and
checks the maths each declares: exact or a bound, its Lipschitz constant and its volume
(test_maths.py).  Here: the ellipsoid's bound underestimates (the shortest of many rays cast
by the analytic caster, which shares no formula with it) and is exact on a sphere, and the
loader refuses what a shape cannot be."""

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
    cone = load_node({"type": "cone", "center": [0.0, -0.6, 0.0], "height": 1.2, "radius": 0.6})
    tip = (0.0, -0.6 + 1.2, 0.0)
    assert abs(compile_distance(cone)(*tip)) < 1e-12
    assert compile_distance(cone)(0.0, 0.7, 0.0) == pytest.approx(0.1)  # straight above the tip

"""The analytic ray caster: exact hits, checked against geometry it does not share."""

from __future__ import annotations

import math
import random

import pytest
from registry import registry_nodes

from raymarch_core.checks.analytic import NoGroundTruth, first_hit, real_roots, spans_of
from raymarch_core.compile import compile_distance
from raymarch_core.csg import Union
from raymarch_core.cull import placed_box
from raymarch_core.scene import Scene, loads_scene
from raymarch_core.sdf import Plane, Sphere
from raymarch_core.vec import normalize

CAMERA = loads_scene('format = 1\n[camera]\nposition = [0.0, 0.0, 5.0]\ntarget = [0.0, 0.0, 0.0]\n').camera


def rays(box, n=300, seed=7):
    """n rays from in front, each aimed at a point of ``box`` (the node's own, so that a small
    example is met as often as a large one); the same rays whichever test ran before."""
    rng = random.Random(seed)
    (lx, ly, lz), (hx, hy, hz) = box
    for _ in range(n):
        o = (rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(3, 6))
        target = (rng.uniform(lx, hx), rng.uniform(ly, hy), rng.uniform(lz, hz))
        yield o, normalize(tuple(target[k] - o[k] for k in range(3)))


def test_polynomial_roots_are_isolated_and_exact():
    # (t - 1)(t - 2)(t - 3)(t - 4): four close, well-separated roots
    c = [1.0, -10.0, 35.0, -50.0, 24.0]
    assert real_roots(c, -10.0, 10.0) == pytest.approx([1.0, 2.0, 3.0, 4.0], abs=1e-12)
    assert real_roots([1.0, 0.0, 1.0], -5.0, 5.0) == []  # t^2 + 1
    assert real_roots(c, 2.5, 10.0) == pytest.approx([3.0, 4.0], abs=1e-12)


def exact(node) -> bool:
    try:
        spans_of(node, (0.0, 0.0, 5.0), (0.0, 0.0, -1.0), 0)
    except NoGroundTruth:
        return False
    return True


NODES = [(name, node) for name, node in registry_nodes() if exact(node) and node.type_name != "plane"]


@pytest.mark.parametrize("node", [n for _, n in NODES], ids=[name for name, _ in NODES])
def test_exact_hits_lie_on_the_surface_and_nothing_is_nearer(node):
    """The hit point is on the zero set, and sphere tracing from the eye (with a tiny
    epsilon) finds the same first surface: no surface is nearer."""
    f = compile_distance(node)
    scene = Scene(CAMERA, objects=(node,))
    hits = 0
    for o, d in rays(placed_box(node)[0]):
        hit = first_hit(scene, o, d)
        t = 0.0
        for _ in range(20000):  # a plain sphere trace, as a cross-check
            dist = f(*(o[k] + t * d[k] for k in range(3)))
            if dist < 1e-10 or t > 50:
                break
            t += dist
        if hit is None:
            assert not (dist < 1e-10 and t < 49.0), "the cross-check found a surface the caster missed"
            continue
        hits += 1
        p = tuple(o[k] + hit.t * d[k] for k in range(3))
        assert abs(f(*p)) < 1e-7
        assert hit.t == pytest.approx(t, abs=1e-6)
        n = hit.normal
        assert math.isclose(sum(v * v for v in n), 1.0, abs_tol=1e-9)
        assert sum(n[k] * d[k] for k in range(3)) <= 1e-9  # it faces the ray
    assert hits > 30


def test_plane_half_space_and_camera_inside():
    plane = Plane(normal=(0.0, 1.0, 0.0), offset=0.0)
    scene = Scene(CAMERA, objects=(plane,))
    assert first_hit(scene, (0.0, 1.0, 0.0), normalize((0.0, -1.0, -1.0))).t == pytest.approx(math.sqrt(2))
    assert first_hit(scene, (0.0, 1.0, 0.0), (0.0, 1.0, 0.0)) is None
    inside = first_hit(scene, (0.0, -1.0, 0.0), (0.0, 1.0, 0.0))
    assert inside.t == 0.0 and inside.normal is None
    spans = spans_of(plane, (0.0, 1.0, 0.0), (0.0, -1.0, 0.0), 0)
    assert spans[0].t_in == pytest.approx(1.0) and spans[0].t_out == math.inf


def test_smooth_csg_has_no_ground_truth():
    node = Union(children=(Sphere(center=(0.0, 0.0, 0.0), radius=1.0), Sphere(center=(1.0, 0.0, 0.0), radius=1.0)),
                 smooth=0.2)
    with pytest.raises(NoGroundTruth):
        first_hit(Scene(CAMERA, objects=(node,)), (0.0, 0.0, 5.0), (0.0, 0.0, -1.0))

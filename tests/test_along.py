"""along.py: the step along a half-space or a box passes no surface, finds the truth at least
as well as the lesson's march, and is left out where the lessons' own loops are wanted."""

from __future__ import annotations

import random
from math import inf, isfinite

import pytest
from registry import registry_nodes

from raymarch_core import along
from raymarch_core.checks.analytic import ground_truth
from raymarch_core.compile import compile_distance, scene_root
from raymarch_core.course.lessons import LESSONS_OWN
from raymarch_core.engines.glsl import generate
from raymarch_core.march import HIT, MISS, march
from raymarch_core.paths import SCENES
from raymarch_core.render import REFERENCE, Parts, along_pieces, render, view_of
from raymarch_core.scene import load_scene, loads_scene

FLOOR_AND_BALLS = """format = 1
[camera]
position = [0.0, 0.6, 6.0]
target = [0.0, 0.3, 0.0]
[render]
width = 48
height = 36
shading = "depth"
[[objects]]
type = "plane"
normal = [0.0, 1.0, 0.0]
offset = 0.0
[[objects]]
type = "sphere"
center = [-0.8, 0.5, 0.0]
radius = 0.5
[[objects]]
type = "box"
half_size = [0.3, 0.3, 0.3]
center = [0.9, 0.3, -1.0]
rotate = [0.0, 30.0, 0.0]
"""


NO_FLOOR = (FLOOR_AND_BALLS.split('[[objects]]\ntype = "plane"')[0] + "[[objects]]"
            + FLOOR_AND_BALLS.split("[[objects]]", 2)[2])

ENDLESS = """[[objects]]
type = "repeat"
period = [2.0, 0.0, 2.0]
[[objects.children]]
type = "sphere"
center = [0.0, 0.5, 0.0]
radius = 0.4
"""
"""A repeat without a limit: unbounded, so neither a half-space nor boxed."""


def parse_scene(text: str, name: str):
    return loads_scene(text, name)


def floor_scene(**render_settings):
    return parse_scene(FLOOR_AND_BALLS, "floor.toml").with_render(**render_settings)


def random_rays(seed: int, count: int):
    rng = random.Random(seed)
    for _ in range(count):
        o = (rng.uniform(-3, 3), rng.uniform(0.05, 2.0), rng.uniform(2, 6))
        d = (rng.uniform(-1, 1), rng.uniform(-0.4, 0.1), rng.uniform(-1, 0.2))
        n = sum(c * c for c in d) ** 0.5
        yield o, (d[0] / n, d[1] / n, d[2] / n)


def test_the_step_never_passes_a_surface():
    """Random rays from random points above the floor: where the exact caster says the ray
    meets a surface at t, the march along the half-space and the boxes stops before or on it,
    at a point the true SDF calls a hit; a ray the caster says misses is not called a hit."""
    from raymarch_core.checks.analytic import first_hit

    scene = floor_scene()
    pieces = along.split(scene)
    assert len(pieces.boxes) == 2 and len(pieces.planes) == 1 and pieces.rest is None
    compiled = pieces.compiled(compile_distance)
    sdf = compile_distance(scene_root(scene))
    r = scene.render
    for o, d in random_rays(7, 400):
        t, _, status = along.march_along(compiled, o, d, r.max_steps, r.epsilon, r.max_distance)
        truth = first_hit(scene, o, d)
        if truth is None:
            assert status != HIT, (o, d)
            continue
        assert status == HIT, (o, d, truth.t)
        assert t <= truth.t + 1e-9, (o, d, t, truth.t)
        p = (o[0] + t * d[0], o[1] + t * d[1], o[2] + t * d[2])
        assert sdf(*p) < r.epsilon


def truth_errors(scene, frame):
    """(pixels whose hit or miss disagrees with the exact caster, the mean and the largest
    |t - t_true| of the others)."""
    truth = ground_truth(scene, view_of(scene))
    wrong, errors = 0, []
    for k, hit in enumerate(truth):
        z = frame.data[6 * k + 4]
        if (hit is None) != (z == inf):
            wrong += 1
        elif hit is not None:
            errors.append(abs(z - hit.t))
    return wrong, sum(errors) / len(errors), max(errors)


def test_a_shadow_ray_is_never_lit_through_a_solid():
    """Hard shadow rays stepped along the boxes: wherever the exact caster finds a solid
    between the point and the light, the ray is in shadow; and it agrees with the lesson's
    hard_shadow on all but the rays that graze a surface."""
    from raymarch_core.checks.analytic import first_hit
    from raymarch_core.light import hard_shadow

    scene = floor_scene()
    compiled = along.split(scene).compiled(compile_distance)
    sdf = compile_distance(scene_root(scene))
    delta, t_max, up = 4e-4, 20.0, (0.0, 1.0, 0.0)
    rng = random.Random(11)
    blocked = differ = 0
    for o, _ in random_rays(11, 400):
        aim = rng.choice([(-0.8, 0.5, 0.0), (0.9, 0.3, -1.0)])  # toward the sphere or the box, give or take
        l = tuple(aim[k] + rng.uniform(-0.7, 0.7) - o[k] for k in range(3))
        n = sum(c * c for c in l) ** 0.5
        l = (l[0] / n, l[1] / n, l[2] / n)
        shade = along.shadow_along(compiled, o, up, l, t_max, delta, 256, None)
        start = (o[0] + delta * up[0], o[1] + delta * up[1], o[2] + delta * up[2])
        truth = first_hit(scene, start, l)
        if truth is not None and delta <= truth.t < t_max:
            blocked += 1
            assert shade == 0.0, (o, l, truth.t)
        differ += shade != hard_shadow(sdf, o, up, l, t_max, delta, 256)
    assert blocked > 40  # the rays do meet the objects
    assert differ <= 4


def test_a_soft_shadow_evaluates_its_boxed_objects_everywhere():
    """The penumbra k f / t needs the true f: a soft shadow ray steps along the planes only,
    and its value is the same, bit for bit, as with the boxed objects in the always-evaluated rest."""
    scene = floor_scene()
    pieces = along.split(scene)
    boxed = pieces.compiled(compile_distance)
    merged = along.Split(along._union([node for node, _ in pieces.boxes]), (), pieces.planes).compiled(compile_distance)
    up = (0.0, 1.0, 0.0)
    for o, d in random_rays(5, 200):
        l = (d[0], -d[1] + 0.3, d[2])
        n = sum(c * c for c in l) ** 0.5
        l = (l[0] / n, l[1] / n, l[2] / n)
        assert (along.shadow_along(boxed, o, up, l, 20.0, 4e-4, 256, 8.0)
                == along.shadow_along(merged, o, up, l, 20.0, 4e-4, 256, 8.0))


def test_a_ray_past_every_box_that_leaves_every_plane_ends_at_once():
    """No escape is needed: past its last box, a ray that recedes from the floor steps to infinity."""
    scene = floor_scene()
    compiled = along.split(scene).compiled(compile_distance)
    t, steps, status = along.march_along(compiled, (0.0, 0.6, 6.0), (0.0, 0.6, 0.8), 256, 1e-4, 100.0)
    assert (steps, status) == (1, MISS) and t == inf
    ahead = along.stepper(compiled, (-3.0, 0.5, 0.0), (1.0, 0.0, 0.0), 1e-4)  # toward the sphere, ahead
    f, s = ahead(0.0)
    assert f == 0.5 and s == pytest.approx(1.7, abs=1e-12)  # straight onto the sphere (its exact meet)


@pytest.mark.parametrize("name", ["lesson2/primitives", "lesson3/shadows", "lesson4/mirrors",
                                  "lesson5/sphere_union_cube", "floor", "balls"])
def test_the_depth_against_the_exact_caster_gets_no_worse(name):
    """A ray toward the horizon that ran out of steps before the floor now lands on it; a
    ray that meets a plane lands on it rather than epsilon short of it; a ray that passes
    beside a box is not held back by it.  Where both find the surface, the depth error is the
    same: the stop rule is (f < epsilon); the error is largest on the rays that graze a
    silhouette, where it depends on where the last sample happens to land (within a few
    per cent either way, docs/PERFORMANCE.md)."""
    if name in ("floor", "balls"):
        scene = floor_scene() if name == "floor" else parse_scene(NO_FLOOR, "balls.toml")
    else:
        scene = load_scene(SCENES / f"{name}.toml").with_render(width=64, height=48)
    stepped, plain = render(scene, workers=1), render(scene, parts=LESSONS_OWN)
    assert stepped.data != plain.data  # the scene has a floor or a box: the step is taken
    wrong_now, mean_now, worst_now = truth_errors(scene, stepped)
    wrong_before, mean_before, worst_before = truth_errors(scene, plain)
    assert wrong_now <= wrong_before
    assert mean_now <= 1.02 * mean_before
    assert worst_now <= 1.05 * worst_before


def test_it_is_left_out_where_a_scene_does_not_need_it():
    scene = floor_scene()
    assert along_pieces(scene, REFERENCE) is not None
    assert "along_sdf" in generate(scene) and "along_spans" in generate(scene)
    no_floor = parse_scene(NO_FLOOR, "balls.toml")
    assert not along.split(no_floor).planes and "along_sdf" in generate(no_floor)
    endless = parse_scene(FLOOR_AND_BALLS.split("[[objects]]")[0] + ENDLESS, "endless.toml")
    assert along.split(endless) is None and "along_sdf" not in generate(endless)  # no plane, and no box
    floor_only = parse_scene("[[objects]]".join(FLOOR_AND_BALLS.split("[[objects]]")[:2]), "floor-only.toml")
    assert "along_spans" not in generate(floor_only) and "box_span" not in generate(floor_only)
    for settings in ({"shading": "steps"}, {"relaxation": 1.5}, {"enhanced_step": True}, {"relative_epsilon": True}):
        other = scene.with_render(**settings)
        assert along_pieces(other, REFERENCE) is None, settings
        assert "along_sdf" not in generate(other), settings


def test_the_lessons_own_loops_draw_the_check_pictures():
    """The check picture's reference and a learner's picture both march with the lesson's loops."""
    import types

    from raymarch_core.course.mine import assemble

    scene = floor_scene()
    assert along_pieces(scene, LESSONS_OWN) is None
    assert along_pieces(scene, assemble(types.ModuleType("mymarcher"), scene).parts) is None
    assert along_pieces(scene, Parts(march=march, plane_steps=False)) is None
    assert along_pieces(scene, Parts(sdf=compile_distance(None))) is None  # an SDF given whole cannot be split


def test_a_floor_alone_and_a_floor_seen_from_below():
    """All objects half-spaces (the rest is empty), and an eye under the floor (inside it: a hit at once)."""
    pieces = FLOOR_AND_BALLS.split("[[objects]]")
    scene = parse_scene(pieces[0] + "[[objects]]" + pieces[1], "floor-only.toml")
    zs = render(scene, workers=1).channel("Z")
    assert any(isfinite(z) for z in zs) and any(z == inf for z in zs)
    below = parse_scene(FLOOR_AND_BALLS.replace("position = [0.0, 0.6, 6.0]", "position = [0.0, -0.5, 6.0]"),
                        "below.toml")
    assert all(z == 0.0 for z in render(below, workers=1).channel("Z"))


ALONG_NODES = [(name, node) for name, node in registry_nodes() if node.ALONG]


@pytest.mark.parametrize("name,node", ALONG_NODES, ids=[name for name, _ in ALONG_NODES])
def test_an_along_span_is_the_exact_casters_entry_and_holds_every_near_point(name, node):
    """Node.along_span (a convex primitive's exact step), derived from the registry: on random
    rays, ``meet`` is where the exact caster (the spans face) says the ray enters the solid,
    None where it does not at t >= 0; and every point of the ray within ``grow`` of the
    surface lies in [enter, leave] (sampled: outside it, the exact SDF is at least grow)."""
    from raymarch_core.spans import spans_of
    from raymarch_core.transform import placed_along_span

    within, sdf = placed_along_span(node), compile_distance(node)
    rng = random.Random(3)
    grow, met, near = 0.05, 0, 0
    for _ in range(300):
        o = tuple(rng.uniform(-3.0, 3.0) for _ in range(3))
        aim = tuple(rng.uniform(-0.8, 0.8) - o[k] for k in range(3))
        n = sum(c * c for c in aim) ** 0.5
        d = tuple(c / n for c in aim)
        if sdf(*o) <= grow:
            continue  # from inside or beside it: evaluated from the start, not what this checks
        span = within(o, d, grow)
        entries = [s.t_in for s in spans_of(node, o, d, 0) if s.t_in >= 0.0]
        meet = None if span is None else span[1]
        if entries:
            met += 1
            assert meet == pytest.approx(min(entries), abs=1e-9), (o, d)
        else:
            assert meet is None, (o, d)
        for k in range(200):
            t = 6.0 * k / 199
            if sdf(o[0] + t * d[0], o[1] + t * d[1], o[2] + t * d[2]) < grow:
                near += 1
                assert span is not None and span[0] - 1e-9 <= t <= span[2] + 1e-9, (o, d, t, span)
    assert met > 50 and near > 100  # the rays do meet the shape, and pass near it

"""along.py: the step along a half-space passes no surface, finds the truth at least as well
as the lesson's march, and is left out where the lessons' own loops are wanted."""

from __future__ import annotations

import random
from math import inf, isfinite

import pytest

from raymarch_core import along
from raymarch_core.checks.analytic import ground_truth
from raymarch_core.compile import compile_distance, scene_root
from raymarch_core.course.lessons import LESSONS_OWN
from raymarch_core.engines.glsl import generate
from raymarch_core.march import HIT, march
from raymarch_core.paths import SCENES
from raymarch_core.render import REFERENCE, Parts, along_stepper, render, view_of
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


def parse_scene(text: str, name: str):
    return loads_scene(text, name)


def floor_scene(**render_settings):
    return parse_scene(FLOOR_AND_BALLS, "floor.toml").with_render(**render_settings)


def test_the_step_never_passes_a_surface():
    """Random rays from random points above the floor: where the exact caster says the ray
    meets a surface at t, the march along the half-space stops before or on it, at a point
    the true SDF calls a hit; a ray the caster says misses is not called a hit."""
    from raymarch_core.checks.analytic import first_hit

    scene = floor_scene()
    pieces = along.split(scene)
    rest, planes = compile_distance(pieces.rest), [(compile_distance(n), v) for n, v in pieces.planes]
    sdf = compile_distance(scene_root(scene))
    rng = random.Random(7)
    r = scene.render
    for _ in range(400):
        o = (rng.uniform(-3, 3), rng.uniform(0.05, 2.0), rng.uniform(2, 6))
        d = (rng.uniform(-1, 1), rng.uniform(-0.4, 0.1), rng.uniform(-1, 0.2))
        n = sum(c * c for c in d) ** 0.5
        d = (d[0] / n, d[1] / n, d[2] / n)
        t, _, status = along.march_along(along.stepper(rest, planes, d), o, d, r.max_steps, r.epsilon, r.max_distance)
        truth = first_hit(scene, o, d)
        if truth is None:
            assert status != HIT, (o, d)
            continue
        assert status == HIT, (o, d, truth.t)
        assert t <= truth.t + 1e-9, (o, d, t, truth.t)
        p = (o[0] + t * d[0], o[1] + t * d[1], o[2] + t * d[2])
        assert sdf(*p) < r.epsilon


def truth_errors(scene, frame):
    """(pixels whose hit or miss disagrees with the exact caster, the largest |t - t_true| of the others)."""
    truth = ground_truth(scene, view_of(scene))
    wrong, worst = 0, 0.0
    for k, hit in enumerate(truth):
        z = frame.data[6 * k + 4]
        if (hit is None) != (z == inf):
            wrong += 1
        elif hit is not None:
            worst = max(worst, abs(z - hit.t))
    return wrong, worst


@pytest.mark.parametrize("name", ["lesson2/primitives", "lesson3/shadows", "lesson4/mirrors", "floor"])
def test_the_depth_against_the_exact_caster_gets_no_worse(name):
    """A ray toward the horizon that ran out of steps before the floor now lands on it; a
    ray that meets a plane lands on it rather than epsilon short of it."""
    scene = floor_scene() if name == "floor" else load_scene(SCENES / f"{name}.toml").with_render(width=64, height=48)
    stepped, plain = render(scene, workers=1), render(scene, parts=LESSONS_OWN)
    assert stepped.data != plain.data  # the scene has a floor: the step is taken
    wrong_now, worst_now = truth_errors(scene, stepped)
    wrong_before, worst_before = truth_errors(scene, plain)
    assert wrong_now <= wrong_before
    assert worst_now <= worst_before + 1e-12


def test_it_is_left_out_where_a_scene_does_not_need_it():
    scene = floor_scene()
    assert along_stepper(scene, REFERENCE) is not None
    assert "along_sdf" in generate(scene)
    no_floor = parse_scene(FLOOR_AND_BALLS.split('[[objects]]\ntype = "plane"')[0]
                           + "[[objects]]" + FLOOR_AND_BALLS.split("[[objects]]", 2)[2], "balls.toml")
    assert along.split(no_floor) is None and "along_sdf" not in generate(no_floor)
    for settings in ({"shading": "steps"}, {"relaxation": 1.5}, {"enhanced_step": True}, {"relative_epsilon": True}):
        other = scene.with_render(**settings)
        assert along_stepper(other, REFERENCE) is None, settings
        assert "along_sdf" not in generate(other), settings


def test_the_lessons_own_loops_draw_the_check_pictures():
    """The check picture's reference and a learner's picture both march with the lesson's loops."""
    import types

    from raymarch_core.course.mine import assemble

    scene = floor_scene()
    assert along_stepper(scene, LESSONS_OWN) is None
    assert along_stepper(scene, assemble(types.ModuleType("mymarcher"), scene).parts) is None
    assert along_stepper(scene, Parts(march=march, plane_steps=False)) is None
    assert along_stepper(scene, Parts(sdf=compile_distance(None))) is None  # an SDF given whole cannot be split


def test_a_floor_alone_and_a_floor_seen_from_below():
    """All objects half-spaces (the rest is empty), and an eye under the floor (inside it: a hit at once)."""
    pieces = FLOOR_AND_BALLS.split("[[objects]]")
    scene = parse_scene(pieces[0] + "[[objects]]" + pieces[1], "floor-only.toml")
    zs = render(scene, workers=1).channel("Z")
    assert any(isfinite(z) for z in zs) and any(z == inf for z in zs)
    below = parse_scene(FLOOR_AND_BALLS.replace("position = [0.0, 0.6, 6.0]", "position = [0.0, -0.5, 6.0]"),
                        "below.toml")
    assert all(z == 0.0 for z in render(below, workers=1).channel("Z"))

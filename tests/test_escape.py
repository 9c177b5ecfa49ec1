"""A shadow ray's escape (escape.py) is exact: past it, no sample of the scene is a surface and
none lowers a soft shadow's penumbra, so stopping there leaves every picture unchanged."""

from __future__ import annotations

import dataclasses
import itertools
import math
import random

import numpy as np
import pytest

from raymarch_core import escape
from raymarch_core.compile import compile_distance, scene_root
from raymarch_core.paths import STRESS, lesson_scenes
from raymarch_core.render import render
from raymarch_core.scene import load_scene
from raymarch_core.transform import placed_halfspace, transformed
from raymarch_core.vec import normalize

SCENES = [*lesson_scenes(), *sorted(STRESS.glob("*.toml"))]
PLANNED = [p for p in SCENES if escape.plan(load_scene(p)) is not None]
SHADOWED = [p for p in PLANNED if load_scene(p).lights and load_scene(p).render.shadows != "none"]


def rays(seed: int, n: int, spread: float, centre=(0.0, 0.0, 0.0)):
    rng = random.Random(seed)
    for _ in range(n):
        o = tuple(c + rng.uniform(-spread, spread) for c in centre)
        yield o, normalize(tuple(rng.gauss(0.0, 1.0) for _ in range(3)))


def violations(sdf, way_out, o, l, hit, k):
    """Samples past the escape that would be a surface, or lower a penumbra below 1."""
    t_escape = escape.t_escape(way_out, o, l, hit, k)
    if math.isinf(t_escape):
        return None
    start = max(t_escape, 1e-3)
    ts = [start + 0.01 * i for i in range(200)] + [start * 1.05 ** i for i in range(1, 240)]
    bad = []
    for t in ts:
        f = sdf(o[0] + t * l[0], o[1] + t * l[1], o[2] + t * l[2])
        if f < hit or (k is not None and k * f / t < 1.0 - 1e-9):
            bad.append(t)
    return bad


def toward_lights(scene, o):
    for light in scene.lights:
        if light.type == "directional":
            yield tuple(-c for c in light.direction)
        else:
            yield normalize(tuple(light.position[k] - o[k] for k in range(3)))


def escapes_checked(scene, sdf, way_out, seed):
    """(rays whose escape was finite, how many of them broke the rule), for hard and soft: random
    rays, and rays toward the scene's lights (the ones a picture marches)."""
    finite = broken = 0
    for o, l in rays(seed, 120, max(3.0, 1.5 * way_out.radius), way_out.centre):
        if sdf(*o) <= 0.0:
            continue
        for direction in (l, *toward_lights(scene, o)):
            for k in (None, 2.0, 8.0, 32.0):
                bad = violations(sdf, way_out, o, direction, 0.001, k)
                if bad is not None:
                    finite += 1
                    broken += bool(bad)
    return finite, broken


@pytest.mark.parametrize("path", PLANNED, ids=lambda p: f"{p.parent.name}/{p.stem}")
def test_past_the_escape_nothing_is_hit_and_no_penumbra_falls(path):
    scene = load_scene(path)
    sdf = compile_distance(scene_root(scene))
    finite, broken = escapes_checked(scene, sdf, escape.plan(scene), 11)
    assert broken == 0
    assert finite >= 40  # the rule was tried on many rays that do escape


def test_the_check_above_catches_a_sphere_too_small():
    scene = load_scene(next(p for p in lesson_scenes() if p.stem == "soft_shadows"))
    sdf = compile_distance(scene_root(scene))
    right = escape.plan(scene)
    wrong = dataclasses.replace(right, radius=0.5 * right.radius)
    assert escapes_checked(scene, sdf, wrong, 11)[1] > 0


def shrunk(box, by=0.6):
    lo, hi = box
    mid = [0.5 * (a + b) for a, b in zip(lo, hi, strict=True)]
    return (tuple(m + by * (a - m) for m, a in zip(mid, lo, strict=True)),
            tuple(m + by * (b - m) for m, b in zip(mid, hi, strict=True)))


def test_the_check_above_catches_boxes_too_small():
    """The boxes' exits decide the escape where they come before the sphere's: shrunk, they break it."""
    scene = load_scene(next(p for p in lesson_scenes() if p.stem == "mirrors"))
    sdf = compile_distance(scene_root(scene))
    right = escape.plan(scene)
    assert len(right.boxes) == 3

    wrong = dataclasses.replace(right, boxes=tuple(shrunk(b) for b in right.boxes))
    aimed = []  # level rays (a ray nearing the floor never escapes) from 4 away through each box's middle
    for (lo, hi), (_, l) in itertools.product(right.boxes, rays(3, 20, 1.0)):
        mid = tuple(0.5 * (a + b) for a, b in zip(lo, hi, strict=True))
        u = normalize((l[0], 0.0, l[2]))
        aimed.append((tuple(m + 4.0 * c for m, c in zip(mid, u, strict=True)), tuple(-c for c in u)))
    assert not any(violations(sdf, right, o, l, 0.001, None) for o, l in aimed)
    assert sum(bool(violations(sdf, wrong, o, l, 0.001, None)) for o, l in aimed) > 10


def test_a_box_exit_is_where_the_ray_leaves_the_grown_box():
    lo, hi = (0.0, 0.0, 0.0), (1.0, 2.0, 3.0)
    assert escape.box_exit((-1.0, 1.0, 1.0), (1.0, 0.0, 0.0), lo, hi, 0.0) == 2.0  # along x, through
    assert escape.box_exit((-1.0, 1.0, 1.0), (1.0, 0.0, 0.0), lo, hi, 0.5) == 2.5  # grown
    assert escape.box_exit((0.5, 1.0, 1.0), (0.0, 0.0, -1.0), lo, hi, 0.0) == 1.0  # from inside
    assert escape.box_exit((-1.0, 5.0, 1.0), (1.0, 0.0, 0.0), lo, hi, 0.0) == 0.0  # beside it, parallel
    assert escape.box_exit((2.0, 1.0, 1.0), (1.0, 0.0, 0.0), lo, hi, 0.0) == 0.0  # behind the ray
    d = normalize((1.0, 1.0, 1.0))
    assert escape.box_exit((-1.0, -1.0, -1.0), d, lo, hi, 0.0) == pytest.approx(2.0 * math.sqrt(3.0))


def test_which_scenes_escape():
    stems = {p.stem for p in PLANNED if p.parent.name.startswith("lesson")}
    assert {"shadows", "soft_shadows", "mirrors", "smooth_blend", "sphere_union_cube"} <= stems
    # an intersection's value may dip below its box's, an implicit torus is only a bound
    assert not {"sphere_intersection_cube", "implicit_torus"} & stems


def test_a_placed_plane_is_the_half_space_it_says():
    from raymarch_core.sdf import Plane

    plane = Plane(normal=normalize((0.2, 1.0, -0.3)), offset=0.4, scale=1.7, rotate=(20.0, -35.0, 50.0),
                  translate=(0.3, -1.2, 2.0))
    n, offset = placed_halfspace(plane)
    f = transformed(plane, plane.distance())
    for (x, y, z), _ in rays(5, 200, 5.0):
        assert f(x, y, z) == pytest.approx(n[0] * x + n[1] * y + n[2] * z + offset, abs=1e-12)


MARCHES = {"plain": {}, "relaxed": {"relaxation": 1.6}, "enhanced": {"enhanced_step": True}}
CASES = [(p, "plain") for p in PLANNED] + [(p, kind) for p in PLANNED for kind in ("relaxed", "enhanced")
                                            if p.parent.name.startswith("lesson")]


@pytest.mark.parametrize(("path", "march"), CASES, ids=lambda v: v if isinstance(v, str) else
                         f"{v.parent.name}/{v.stem}")
def test_escaping_leaves_the_picture_unchanged_in_both_engines(path, march, monkeypatch):
    """Colour, alpha and depth bit for bit in the reference, with each march; the steps of a
    miss may only fall."""
    from raymarch_core.engines.gl import render_gl
    from raymarch_core.image import frame_array

    scene = load_scene(path).with_render(width=24, height=18, **MARCHES[march])
    escaped, escaped_gl = frame_array(render(scene, workers=1)), frame_array(render_gl(scene))
    monkeypatch.setattr(escape, "plan", lambda scene: None)
    marched, marched_gl = frame_array(render(scene, workers=1)), frame_array(render_gl(scene))
    assert np.array_equal(escaped[..., :5], marched[..., :5])
    assert np.abs(escaped_gl[..., :4] - marched_gl[..., :4]).max() <= 1e-6
    hits = marched[..., 3] > 0.5
    assert np.array_equal(escaped[..., 5][hits], marched[..., 5][hits])
    assert (escaped[..., 5] <= marched[..., 5]).all()
    if scene.render.shading == "steps":
        assert np.array_equal(escaped[..., 5], marched[..., 5])  # its picture is the count


def test_missing_rays_take_fewer_steps():
    """With the lesson's march (the step along boxes, along.py, ends a ray past its last box
    without an escape, in as few steps)."""
    from raymarch_core.course.lessons import LESSONS_OWN

    scene = load_scene(next(p for p in lesson_scenes() if p.stem == "sphere_mask")).with_render(width=32, height=24)
    escaped = render(scene, parts=LESSONS_OWN)
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(escape, "plan", lambda scene: None)
        marched = render(scene, parts=LESSONS_OWN)
    assert sum(escaped.channel("steps")) < 0.8 * sum(marched.channel("steps"))
    assert sum(render(scene, workers=1).channel("steps")) < 0.8 * sum(marched.channel("steps"))


def test_the_shader_escapes_only_where_it_can():
    from raymarch_core.engines.glsl import generate

    soft = load_scene(next(p for p in lesson_scenes() if p.stem == "soft_shadows"))
    assert "shadow_escape(origin, l, 0.25 * delta)" in generate(soft)
    assert "u_soft_k <= 1.0" in generate(soft)
    relaxed = soft.with_render(relaxation=1.5)
    assert "u_soft_k" not in generate(relaxed.with_render(shadows="hard")).split("real shadow_escape")[1]
    assert "shadow_escape" not in generate(soft.with_render(shadows="none"))
    for escaping in (relaxed, soft.with_render(enhanced_step=True)):
        assert "#define PRIMARY_REACH min(u_max_distance, ray_escape(" in generate(escaping)
    assert "#define PRIMARY_REACH u_max_distance" in generate(soft.with_render(shading="steps"))
    assert "ray_escape" not in generate(soft.with_render(relative_epsilon=True))
    # stepped along its boxes and floor (along.py), a ray ends past them without an escape:
    assert "ray_escape" not in generate(soft) and "#define PRIMARY_REACH u_max_distance" in generate(soft)
    assert "shadow_escape" not in generate(soft.with_render(shadows="hard"))


# --- clear pixels: every ray through them stops at its first sample ---------------------

def pixel_rays(view, i, j, n=4):
    """Rays through an n x n grid over pixel (i, j)'s square, its edges and corners included."""
    for a, b in itertools.product(range(n + 1), repeat=2):
        yield view.ray_at(i + a / n, j + b / n)


def clear_broken(scene, way_out, rows):
    """(clear pixels, how many have a ray through their square whose escape is not 0)."""
    from raymarch_core.render import view_of

    view = view_of(scene)
    clear = broken = 0
    for j, i in itertools.product(range(view.height), range(view.width)):
        if rows[j][i]:
            continue
        clear += 1
        broken += any(escape.reach(way_out, o, d, scene.render) != 0.0 for o, d in pixel_rays(view, i, j))
    return clear, broken


@pytest.mark.parametrize("path", PLANNED, ids=lambda p: f"{p.parent.name}/{p.stem}")
def test_every_ray_through_a_clear_pixel_stops_at_once(path):
    from raymarch_core.render import view_of

    scene = load_scene(path).with_render(width=32, height=24)
    way_out = escape.for_rays(scene)
    if way_out is None:
        pytest.skip("a relative epsilon: primary rays do not escape")
    rows = escape.clear_pixels(way_out, view_of(scene), scene.render.epsilon)
    if rows is None:
        pytest.skip("no pixel is sure here")
    assert clear_broken(scene, way_out, rows)[1] == 0


def test_clear_pixels_hold_for_random_cameras_rolled_and_tilted():
    """The lesson cameras are level (a floor's horizon is a row): rolled cameras and a tilted
    plane give horizons across the rows, on both sides."""
    from raymarch_core.render import view_of
    from raymarch_core.sdf import Plane

    base = load_scene(next(p for p in lesson_scenes() if p.stem == "shadows")).with_render(width=20, height=15)
    rng = random.Random(5)
    clear_total = tilted = 0
    for case in range(24):
        normal = normalize((rng.uniform(-0.6, 0.6), 1.0, rng.uniform(-0.6, 0.6)))
        objects = [o if not isinstance(o, Plane) else dataclasses.replace(o, normal=normal) for o in base.objects]
        position = (rng.uniform(-6.0, 6.0), rng.uniform(0.5, 3.0), rng.uniform(-6.0, 6.0))
        target = (rng.uniform(-1.0, 1.0), rng.uniform(0.0, 4.0), rng.uniform(-1.0, 1.0))
        up = normalize((rng.uniform(-1.0, 1.0), 1.0, rng.uniform(-1.0, 1.0)))
        camera = dataclasses.replace(base.camera, position=position, target=target, up=up)
        scene = dataclasses.replace(base, objects=objects, camera=camera)
        way_out = escape.for_rays(scene)
        rows = escape.clear_pixels(way_out, view_of(scene), scene.render.epsilon)
        if rows is None:
            continue
        clear, broken = clear_broken(scene, way_out, rows)
        assert broken == 0, f"case {case}"
        clear_total += clear
        tilted += any(0 < row.count(0) < len(row) and row[0] != row[-1] for row in rows)
    assert clear_total > 500 and tilted >= 5  # many clear pixels, and horizons that cross rows


def test_clear_pixels_are_found_where_rays_miss_everything():
    from raymarch_core.render import view_of

    share = {}
    for stem in ("sphere_mask", "antialias", "sphere_union_cube", "shadows"):
        scene = load_scene(next(p for p in lesson_scenes() if p.stem == stem)).with_render(width=64, height=48)
        rows = escape.clear_pixels(escape.for_rays(scene), view_of(scene), scene.render.epsilon)
        share[stem] = sum(row.count(0) for row in rows) / (64 * 48)
    assert share["sphere_mask"] > 0.6 and share["antialias"] > 0.6  # one object on an empty sky
    assert 0.1 < share["shadows"] < 0.5  # the sky above the floor's horizon, less the objects


def test_the_check_above_catches_boxes_too_small_on_screen():
    from raymarch_core.render import view_of

    scene = load_scene(next(p for p in lesson_scenes() if p.stem == "mirrors")).with_render(width=32, height=24)
    right = escape.for_rays(scene)
    wrong = dataclasses.replace(right, boxes=tuple(shrunk(b) for b in right.boxes))
    assert clear_broken(scene, right, escape.clear_pixels(wrong, view_of(scene), scene.render.epsilon))[1] > 10


def test_no_pixel_is_clear_with_a_box_around_the_camera_or_the_camera_at_a_plane():
    from raymarch_core.render import view_of

    scene = load_scene(next(p for p in lesson_scenes() if p.stem == "shadows")).with_render(width=16, height=12)
    way_out, view = escape.for_rays(scene), view_of(scene)
    hit = scene.render.epsilon
    assert escape.clear_pixels(way_out, view, hit) is not None
    around = (tuple(c - 1.0 for c in view.origin), tuple(c + 1.0 for c in view.origin))
    assert escape.clear_pixels(dataclasses.replace(way_out, boxes=(around,)), view, hit) is None
    (n, offset), = way_out.planes
    height = sum(a * b for a, b in zip(n, view.origin, strict=True)) + offset  # the camera's, above the floor

    def floor_at(above: float):  # the camera `above` over the floor
        return dataclasses.replace(way_out, planes=((n, offset - height + above),))

    assert escape.clear_pixels(floor_at(0.5 * hit), view, hit) is None
    assert escape.clear_pixels(floor_at(2.0 * hit), view, hit) is not None


def rendered_with_and_without_copies(scene, monkeypatch):
    from raymarch_core import render as render_module

    copied = render(scene, workers=1)
    with monkeypatch.context() as patch:
        patch.setattr(render_module, "_clear_rows", lambda *args: None)
        marched = render(scene, workers=1)
    return copied, marched


@pytest.mark.parametrize("path", [p for p in PLANNED if p.parent.name.startswith("lesson")],
                         ids=lambda p: f"{p.parent.name}/{p.stem}")
def test_copying_the_clear_pixels_leaves_the_picture_unchanged(path, monkeypatch):
    """Bit for bit, every channel and the coverage, with one ray a pixel and with 3 x 3."""
    for samples in (1, 3):
        scene = load_scene(path).with_render(width=24, height=18, samples=samples)
        copied, marched = rendered_with_and_without_copies(scene, monkeypatch)
        assert copied.data == marched.data
        assert copied.coverage == marched.coverage


def test_a_copy_that_hits_is_not_copied(monkeypatch):
    """Were every pixel called clear with the camera inside the sphere, the first one hits at
    once: each pixel is then rendered as itself, all 16 x 12 of them."""
    from raymarch_core import render as render_module

    scene = load_scene(STRESS / "camera_inside.toml").with_render(width=16, height=12)
    monkeypatch.setattr(escape, "clear_pixels", lambda plan, view, hit: [bytearray(view.width)
                                                                         for _ in range(view.height)])
    rays_shot = []
    shader_of = render_module.make_shader

    def counting(*args):
        shader = shader_of(*args)
        return lambda o, d: rays_shot.append(d) or shader(o, d)

    monkeypatch.setattr(render_module, "make_shader", counting)
    copied, marched = rendered_with_and_without_copies(scene, monkeypatch)
    assert copied.data == marched.data
    assert len(rays_shot) == 2 * 16 * 12

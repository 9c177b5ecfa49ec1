"""Culling by bounding boxes (cull.py) is exact: every node that says its distance is never
below its box's really is, and a culled union gives the same distance, hits and pictures."""

from __future__ import annotations

import random

import pytest
from registry import registry_nodes
from test_registry import world_bounds

from raymarch_core import cull
from raymarch_core.compile import compile_distance, scene_root
from raymarch_core.csg import Operator, Union, box_distance
from raymarch_core.paths import STRESS, lesson_scenes
from raymarch_core.render import render
from raymarch_core.scene import load_scene
from raymarch_core.transform import transformed

SCENES = [*lesson_scenes(), *sorted(STRESS.glob("*.toml"))]
NODES = registry_nodes()


def unculled(node):
    """The node's distance with every union folded plainly (Operator.distance), as before cull.py."""
    if node is None:
        return compile_distance(None)
    children = tuple(unculled(child) for child in node.children)
    f = Operator.distance(node, children) if isinstance(node, Union) else node.distance(children)
    return transformed(node, f)


def points(seed: int, n: int, spread: float):
    rng = random.Random(seed)
    return [tuple(rng.uniform(-spread, spread) for _ in range(3)) for _ in range(n)]


@pytest.mark.parametrize("node", [n for _, n in NODES], ids=[name for name, _ in NODES])
def test_a_node_bounded_below_is_never_below_its_box(node):
    box, exact = cull.placed_box(node)
    if not exact:
        return
    assert box == world_bounds(node)
    f, g = compile_distance(node), box_distance(box)
    for p in points(4, 3000, 3.0):
        assert f(*p) >= g(*p) - 1e-9, f"{node.type_name} at {p}: {f(*p)} below its box's {g(*p)}"


def test_the_bounds_that_are_only_bounds_say_so():
    from raymarch_core.sdf import Torus

    implicit = Torus(center=(0.0, 0.0, 0.0), major_radius=1.0, minor_radius=0.3, formula="implicit")
    assert not cull.placed_box(implicit)[1]
    assert cull.placed_box(Torus(center=(0.0, 0.0, 0.0), major_radius=1.0, minor_radius=0.3))[1]


@pytest.mark.parametrize("path", SCENES, ids=lambda p: f"{p.parent.name}/{p.stem}")
def test_a_culled_union_gives_the_same_distance_bit_for_bit(path):
    root = scene_root(load_scene(path))
    if root is None:
        return
    culled, plain = compile_distance(root), unculled(root)
    for p in points(7, 1500, 6.0):
        assert culled(*p) == plain(*p), p


TIES = {"format": 1, "camera": {"position": [0.0, 1.0, 6.0], "target": [0.0, 0.0, 0.0]},
        "materials": {name: {"color": colour} for name, colour in
                      (("a", [1.0, 0.0, 0.0]), ("b", [0.0, 1.0, 0.0]), ("c", [0.0, 0.0, 1.0]))},
        "objects": [{"type": "box", "center": [x, 0.0, z], "half_size": [0.5, 0.5, 0.5], "material": m}
                    for x, z, m in ((-1.0, 0.0, "a"), (1.0, 0.0, "b"), (0.0, 1.5, "c"), (0.0, -1.5, "a"))]}
"""Four boxes in mirror pairs: on the planes x = 0 and z = 0 two of them are exactly as far,
and a box's bound is its own formula, so a culled lookup meets ties at its box tests too."""


def sample_points():
    grid = [(0.25 * i, 0.25 * j, 0.25 * k) for i in range(-12, 13) for j in range(-4, 5) for k in range(-12, 13)]
    return grid + points(11, 1500, 6.0)


@pytest.mark.parametrize("path", [*SCENES, "ties"], ids=lambda p: p if p == "ties" else f"{p.parent.name}/{p.stem}")
def test_a_culled_union_gives_the_same_material_as_every_child_evaluated(path, monkeypatch):
    """Union.sample on the plan (cull.compile_sample_plan): the material of the first child, in
    the children's order, at the smallest distance, as Operator.sample evaluates it."""
    from raymarch_core.compile import compile_sample
    from raymarch_core.scene import scene_from_dict

    scene = scene_from_dict(TIES, "ties.toml") if path == "ties" else load_scene(path)
    root = scene_root(scene)
    if root is None:
        return
    culled = compile_sample(root, scene)
    monkeypatch.setattr(Union, "sample", Operator.sample)
    plain = compile_sample(root, scene)
    ties = 0
    for p in sample_points():
        got, want = culled(*p), plain(*p)
        assert got == want, f"at {p}: distance and material {got}, where every child evaluated gives {want}"
        ties += path == "ties" and p[0] == 0.0 and p[2] == 0.0
    assert path != "ties" or ties > 0


@pytest.mark.parametrize("path", [p for p in lesson_scenes() if scene_root(load_scene(p)) is not None],
                         ids=lambda p: p.stem)
def test_culling_gives_the_same_hits_and_picture(path):
    from raymarch_core.render import Parts

    scene = load_scene(path).with_render(width=24, height=18)
    culled = render(scene, workers=1)
    plain = render(scene, parts=Parts(sdf=unculled(scene_root(scene)), compile=unculled))  # along.py's pieces too
    assert list(culled.data) == list(plain.data)


def test_the_lesson_scenes_that_can_cull_do():
    planned = {p.stem for p in lesson_scenes() if getattr(scene_root(load_scene(p)), "cull_plan", lambda: None)()}
    assert {"primitives", "mirrors", "smooth_blend"} <= planned
    source = __import__("raymarch_core.engines.glsl", fromlist=["generate"]).generate(
        load_scene(next(p for p in lesson_scenes() if p.stem == "mirrors")))
    assert "bound_distance(p, " in source and "real bound_distance(" in source


def test_a_twist_or_bend_is_culled_by_its_box_whatever_its_child():
    """A turn's value is never below its region cylinder's, so it joins the boxes (workshop's
    twisted bar was evaluated at every step of every ray); its child may be a bound itself."""
    from raymarch_core.operators import Bend, Twist
    from raymarch_core.sdf import Box, Sphere, Torus

    implicit = Torus(center=(0.0, 0.0, 0.0), major_radius=0.5, minor_radius=0.2, formula="implicit")
    for turn in (Twist(rate=90.0, children=(Box(center=(0.0, 0.0, 0.0), half_size=(0.3, 0.5, 0.1)),)),
                 Bend(rate=40.0, axis="z", children=(implicit,))):
        assert cull.placed_box(turn)[1], turn.type_name
        balls = [Sphere(center=(2.0 * k, 0.0, 0.0), radius=0.3) for k in (1, 2, 3)]
        planned = cull.plan((balls[0], turn, *balls[1:]))  # the first child is always evaluated
        assert planned is not None and planned.always == (0,), planned


@pytest.mark.parametrize("path", SCENES, ids=lambda p: f"{p.parent.name}/{p.stem}")
def test_the_gl_engine_hits_the_same_with_and_without_culling(path, monkeypatch):
    import numpy as np

    from raymarch_core.engines.gl import render_gl
    from raymarch_core.image import frame_array

    scene = load_scene(path).with_render(width=24, height=18)
    culled = frame_array(render_gl(scene))
    monkeypatch.setattr(Union, "cull_plan", lambda self: None)
    plain = frame_array(render_gl(scene))
    hits = culled[..., 3] > 0.5
    assert (hits == (plain[..., 3] > 0.5)).all()
    assert np.abs(culled[..., :3] - plain[..., :3]).max() <= 1e-6

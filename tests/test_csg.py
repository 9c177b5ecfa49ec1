"""Lesson 5: CSG is min and max on distances, and materials follow the surface."""

from __future__ import annotations

import random

import pytest

from raymarch_core import csg
from raymarch_core.compile import compile_distance, compile_material
from raymarch_core.csg import Difference, Intersection, Union
from raymarch_core.scene import loads_scene
from raymarch_core.sdf import Box, Sphere

rng = random.Random(99)
A = Sphere(center=(0.0, 0.0, 0.0), radius=1.0)
B = Box(center=(0.5, 0.0, 0.0), half_size=(0.6, 0.6, 0.6))
C = Sphere(center=(-0.4, 0.3, 0.0), radius=0.5)


def points(n=400):
    return [tuple(rng.uniform(-2, 2) for _ in range(3)) for _ in range(n)]


@pytest.mark.parametrize("node,expected", [
    (Union(children=(A, B, C)), lambda a, b, c: min(a, b, c)),
    (Intersection(children=(A, B, C)), lambda a, b, c: max(a, b, c)),
    (Difference(children=(A, B, C)), lambda a, b, c: max(a, -b, -c)),
])
def test_sharp_csg_is_min_and_max(node, expected):
    f = compile_distance(node)
    fa, fb, fc = (compile_distance(n) for n in (A, B, C))
    for p in points():
        assert f(*p) == expected(fa(*p), fb(*p), fc(*p))


@pytest.mark.parametrize("cls,smooth_op,sharp_op", [
    (Union, csg.smooth_union, min),
    (Intersection, csg.smooth_intersection, max),
    (Difference, csg.smooth_difference, lambda a, b: max(a, -b)),
])
def test_smooth_csg_matches_the_formula_and_the_sharp_result_far_from_seams(cls, smooth_op, sharp_op):
    k = 0.3
    f = compile_distance(cls(children=(A, B), smooth=k))
    fa, fb = compile_distance(A), compile_distance(B)
    for p in points():
        a, b = fa(*p), fb(*p)
        assert f(*p) == pytest.approx(smooth_op(a, b, k), abs=1e-12)
        separation = abs(a - b) if cls is not Difference else abs(a + b)
        if separation >= k:
            assert f(*p) == pytest.approx(sharp_op(a, b), abs=1e-12)
        if cls is Union:
            assert f(*p) <= min(a, b) + 1e-15  # smin only adds material
    assert smooth_op(0.0, 0.0, k) != sharp_op(0.0, 0.0)


def test_module_formulas():
    assert csg.union(1.0, 2.0) == 1.0
    assert csg.intersection(1.0, 2.0) == 2.0
    assert csg.difference(1.0, 2.0) == 1.0 and csg.difference(-1.0, -0.5) == 0.5
    assert csg.smooth_union(0.0, 0.0, 0.4) == pytest.approx(-0.1)


SCENE = """
format = 1
[camera]
position = [0.0, 0.0, 5.0]
target = [0.0, 0.0, 0.0]
[materials.a]
color = [1.0, 0.0, 0.0]
[materials.b]
color = [0.0, 0.0, 1.0]
[materials.whole]
color = [0.0, 1.0, 0.0]
[[objects]]
type = "{op}"
{extra}
[[objects.children]]
type = "sphere"
center = [0.0, 0.0, 0.0]
radius = 1.0
material = "a"
[[objects.children]]
type = "sphere"
center = [1.0, 0.0, 0.0]
radius = 1.0
material = "b"
"""


def material_name(op: str, point, extra: str = "") -> str:
    scene = loads_scene(SCENE.format(op=op, extra=extra))
    at = compile_material(scene.objects[0], scene)
    return scene.materials[at(*point)].name


def test_materials_carry_through_csg():
    assert material_name("union", (-1.2, 0.0, 0.0)) == "a"
    assert material_name("union", (2.2, 0.0, 0.0)) == "b"
    assert material_name("intersection", (0.5, 0.0, 0.87)) in ("a", "b")
    assert material_name("intersection", (0.05, 0.0, 0.0)) == "b"  # b's surface is the farther
    assert material_name("difference", (-1.0, 0.0, 0.0)) == "a"
    assert material_name("difference", (0.0, 0.0, 0.0)) == "b"  # the face b carved
    assert material_name("union", (-1.2, 0.0, 0.0), 'material = "whole"') == "whole"

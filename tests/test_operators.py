"""The operators on one shape (operators.py): each checked against an identity with a shape it
must equal, and twist and bend against a finely stepped reference: divided by their
Lipschitz bound, no ray passes through the surface; undivided, rays do.

The registry walk (test_registry.py) gives each its GLSL agreement, parity in both engines,
bounds, mesh vertices on the zero set and the Blender import."""

from __future__ import annotations

import dataclasses
import math
import random

import pytest
from registry import load_node

from raymarch_core.compile import compile_distance
from raymarch_core.scene import loads_scene
from raymarch_core.schema import SceneError
from raymarch_core.vec import normalize


def points(n: int, seed: int, spread: float = 1.5):
    rng = random.Random(seed)
    return [tuple(rng.uniform(-spread, spread) for _ in range(3)) for _ in range(n)]


def same_everywhere(a: dict, b: dict, tolerance: float = 1e-12) -> None:
    f, g = compile_distance(load_node(a)), compile_distance(load_node(b))
    for p in points(2000, 1):
        assert f(*p) == pytest.approx(g(*p), abs=tolerance), p


def test_a_rounded_box_is_a_box_rounded():
    same_everywhere({"type": "round", "radius": 0.1, "children": [
                        {"type": "box", "center": [0.1, 0.0, 0.0], "half_size": [0.4, 0.3, 0.2]}]},
                    {"type": "rounded_box", "center": [0.1, 0.0, 0.0], "half_size": [0.5, 0.4, 0.3], "radius": 0.1})


def test_an_elongated_sphere_is_a_capsule():
    same_everywhere({"type": "elongate", "h": [0.3, 0.0, 0.0], "children": [
                        {"type": "sphere", "center": [0.0, 0.0, 0.0], "radius": 0.25}]},
                    {"type": "capsule", "a": [-0.3, 0.0, 0.0], "b": [0.3, 0.0, 0.0], "radius": 0.25})


def test_a_mirrored_sphere_is_the_sphere_and_its_reflection():
    same_everywhere({"type": "mirror", "axes": ["x"], "children": [
                        {"type": "sphere", "center": [0.45, 0.1, 0.0], "radius": 0.35}]},
                    {"type": "union", "children": [
                        {"type": "sphere", "center": [0.45, 0.1, 0.0], "radius": 0.35},
                        {"type": "sphere", "center": [-0.45, 0.1, 0.0], "radius": 0.35}]})


def test_an_onion_is_a_shell_with_the_volume_of_one():
    manifold3d = pytest.importorskip("manifold3d")
    from raymarch_core.engines.mesh import build_scene

    scene = loads_scene('format = 1\n[camera]\nposition = [0.0, 0.8, 3.5]\ntarget = [0.0, 0.0, 0.0]\n'
                        '[[objects]]\ntype = "onion"\nthickness = 0.1\n'
                        '[[objects.children]]\ntype = "sphere"\ncenter = [0.0, 0.0, 0.0]\nradius = 0.6\n')
    solid = build_scene(scene, manifold3d)[0]
    assert solid.volume() == pytest.approx(4 / 3 * math.pi * (0.7 ** 3 - 0.5 ** 3), rel=0.01)
    f = compile_distance(scene.objects[0])
    assert f(0.0, 0.0, 0.0) == pytest.approx(0.5)  # hollow: the centre is outside, 0.5 from the inner wall


# --- twist and bend: the bound, against fine stepping ----------------------------------------

TWIST = {"type": "twist", "rate": 120.0, "children": [
    {"type": "box", "center": [0.0, 0.0, 0.0], "half_size": [0.7, 0.6, 0.15]}]}
BEND = {"type": "bend", "rate": 70.0, "axis": "z", "children": [
    {"type": "box", "center": [0.0, 0.0, 0.0], "half_size": [0.9, 0.12, 0.3]}]}


def rays(n: int, seed: int, along: tuple[float, float, float]):
    """Rays from every side, 3 units away, toward points near the shape; and as many nearly
    along ``along``, the direction the turn stretches space most (a twist's axis, a bend's u):
    those are the rays an undivided turn overshoots on."""
    rng = random.Random(seed)
    for k in range(n):
        if k % 2:
            o = tuple(3.0 * c for c in normalize(tuple(rng.gauss(0.0, 1.0) for _ in range(3))))
        else:
            o = tuple(3.0 * a + rng.uniform(-0.7, 0.7) * (1.0 - abs(a)) for a in along)
        aim = tuple(rng.uniform(-0.6, 0.6) * (1.0 - abs(a)) for a in along)
        yield o, normalize(tuple(aim[k] - o[k] for k in range(3)))


def first_crossing(f, o, d, step: float = 0.002, far: float = 6.0) -> float | None:
    """The first t where f changes sign: fine steps, then bisection (the truth the march must
    not pass)."""
    def at(t: float) -> float:
        return f(*(o[k] + t * d[k] for k in range(3)))

    t = 0.0
    while t < far:
        if at(t + step) <= 0.0:
            lo, hi = t, t + step
            for _ in range(50):
                mid = 0.5 * (lo + hi)
                lo, hi = (lo, mid) if at(mid) <= 0.0 else (mid, hi)
            return hi
        t += step
    return None


def farthest_sample(f, o, d, epsilon: float = 1e-5, far: float = 6.0) -> float:
    """Sphere trace the ray; the largest t it evaluated f at (where it stopped, or gave up)."""
    t = 0.0
    for _ in range(4000):
        dist = f(*(o[k] + t * d[k] for k in range(3)))
        if dist < epsilon or t > far:
            return t
        t += dist
    return t


def overshoots(node, along, n_rays: int = 160) -> int:
    """Rays on which sphere tracing the node samples beyond the first surface crossing: a step
    longer than the free distance ahead (a march that passes through, or lands inside)."""
    f = compile_distance(node)
    sign = compile_distance(dataclasses.replace(node, divide=True))  # the same zero set either way
    count = 0
    for o, d in rays(n_rays, 3, along):
        truth = first_crossing(sign, o, d)
        if truth is not None and farthest_sample(f, o, d) > truth + 1e-7:
            count += 1
    return count


@pytest.mark.parametrize(("table", "along"), [(TWIST, (0.0, 1.0, 0.0)), (BEND, (1.0, 0.0, 0.0))],
                         ids=["twist", "bend"])
def test_divided_by_its_bound_no_ray_passes_through_and_undivided_some_do(table, along):
    node = load_node(table)
    assert overshoots(node, along) == 0
    assert overshoots(dataclasses.replace(node, divide=False), along) >= 3


@pytest.mark.parametrize("table", [TWIST, BEND], ids=["twist", "bend"])
def test_the_turns_bound_is_at_least_the_stretch_it_divides_by(table):
    """Measured: |f(p) - f(q)| / |p - q| of the undivided value inside the child's cylinder,
    never above L (and above 1: the turn does stretch)."""
    node = load_node(table)
    f = compile_distance(dataclasses.replace(node, divide=False))
    inside = node.region().distance()
    worst = 0.0
    for p in [p for p in points(6000, 8, 1.0) if inside(*p) < -1e-3]:
        q = tuple(v + 1e-4 * e for v, e in zip(p, normalize((1.0, 0.7, -0.4)), strict=True))
        worst = max(worst, abs(f(*p) - f(*q)) / 1e-4)
    assert 1.05 < worst <= node.turn_stretch() * (1 + 1e-3)


def scene_with(node_toml: str) -> str:
    return ('format = 1\n[camera]\nposition = [0.0, 0.0, 5.0]\ntarget = [0.0, 0.0, 0.0]\n'
            f'[[objects]]\n{node_toml}')


SPHERE_CHILD = '[[objects.children]]\ntype = "sphere"\ncenter = [0, 0, 0]\nradius = 0.5\n'


@pytest.mark.parametrize(("node_toml", "path", "words"), [
    ('type = "twist"\nrate = 0\n' + SPHERE_CHILD, "objects[0].rate", "other than 0"),
    ('type = "twist"\n' + SPHERE_CHILD, "objects[0].rate", "required"),
    ('type = "bend"\nrate = 30\n[[objects.children]]\ntype = "plane"\nnormal = [0, 1, 0]\noffset = 0\n',
     "objects[0].children[0]", "a bounded node"),
    ('type = "mirror"\naxes = ["x", "x"]\n' + SPHERE_CHILD, "objects[0].axes", "distinct axes"),
    ('type = "mirror"\naxes = []\n' + SPHERE_CHILD, "objects[0].axes", "at least one"),
    ('type = "elongate"\nh = [0.1, -0.2, 0]\n' + SPHERE_CHILD, "objects[0].h[1]", "a number >= 0"),
    ('type = "elongate"\nh = [0, 0, 0]\n' + SPHERE_CHILD, "objects[0].h", "other than 0 on at least one axis"),
    ('type = "round"\nradius = 0\n' + SPHERE_CHILD, "objects[0].radius", "a positive number"),
    ('type = "onion"\nthickness = -1\n' + SPHERE_CHILD, "objects[0].thickness", "a positive number"),
    ('type = "round"\nradius = 0.1\n', "objects[0].children", "exactly 1 node"),
])
def test_the_loader_refuses_what_an_operator_cannot_be(node_toml, path, words):
    with pytest.raises(SceneError) as caught:
        loads_scene(scene_with(node_toml), "bad.toml")
    message = str(caught.value)
    assert message.startswith("bad.toml: ") and f"{path}:" in message and words in message, message


# --- repeat --------------------------------------------------------------------------------

def union_of_copies(child: dict, offsets) -> dict:
    def moved(offset):
        table = dict(child)
        table["center"] = [c + o for c, o in zip(child["center"], offset, strict=True)]
        return table

    return {"type": "union", "children": [moved(o) for o in offsets]}


def test_a_limited_repeat_is_the_union_of_its_copies():
    ball = {"type": "sphere", "center": [0.0, 0.1, 0.0], "radius": 0.3}
    offsets = [(i * 0.8, 0.0, k * 0.9) for i in (-1, 0, 1) for k in (-1, 0, 1)]
    same_everywhere({"type": "repeat", "period": [0.8, 0.0, 0.9], "limit": [1, 0, 1], "children": [ball]},
                    union_of_copies(ball, offsets))


def test_a_repeat_on_all_three_axes_is_the_union_of_its_27_copies():
    """Repeat.distance takes one axis at a time (x, then y, then z): each axis's branch."""
    box = {"type": "box", "center": [0.05, -0.1, 0.1], "half_size": [0.2, 0.15, 0.25]}
    offsets = [(i * 0.7, j * 0.6, k * 0.9) for i in (-1, 0, 1) for j in (-1, 0, 1) for k in (-1, 0, 1)]
    same_everywhere({"type": "repeat", "period": [0.7, 0.6, 0.9], "limit": [1, 1, 1], "children": [box]},
                    union_of_copies(box, offsets))


def test_a_repeat_finds_the_nearest_copy_even_off_centre_or_too_wide():
    """The cell a point is in does not always hold its nearest copy: a child off the cell's
    centre, or wider than the cell, is nearer from the next one."""
    for ball in ({"type": "sphere", "center": [0.35, 0.0, 0.0], "radius": 0.04},   # off centre
                 {"type": "sphere", "center": [0.1, 0.0, 0.0], "radius": 0.55}):   # wider than its cell
        offsets = [(i * 0.8, 0.0, 0.0) for i in range(-8, 9)]
        same_everywhere({"type": "repeat", "period": [0.8, 0.0, 0.0], "children": [ball]},
                        union_of_copies(ball, offsets))


REPEAT_HEAD = 'format = 1\n[camera]\nposition = [0.0, 1.0, 5.0]\ntarget = [0.0, 0.0, 0.0]\n'


def test_a_child_wider_than_its_cell_gets_a_warning_with_its_key_path():
    wide = loads_scene(REPEAT_HEAD + '[[objects]]\ntype = "repeat"\nperiod = [0.5, 0, 0]\n'
                       '[[objects.children]]\ntype = "sphere"\ncenter = [0, 0, 0]\nradius = 0.4\n')
    assert any(w.startswith("objects[0].period: the child is wider than its cell") for w in wide.warnings)
    snug = loads_scene(REPEAT_HEAD + '[[objects]]\ntype = "repeat"\nperiod = [1, 0, 0]\n'
                       '[[objects.children]]\ntype = "sphere"\ncenter = [0, 0, 0]\nradius = 0.4\n')
    assert not snug.warnings


def test_an_infinite_repeats_mesh_holds_the_cells_in_reach_up_to_a_stated_limit():
    manifold3d = pytest.importorskip("manifold3d")
    from raymarch_core.engines.mesh import MeshError, build_scene

    text = (REPEAT_HEAD + '[render]\nmax_distance = {far}\n[[objects]]\ntype = "repeat"\nperiod = [1.5, 0, 1.5]\n'
            '[[objects.children]]\ntype = "sphere"\ncenter = [0, 0, 0]\nradius = 0.3\n')
    near = build_scene(loads_scene(text.format(far=4.0)), manifold3d, 1e-4)[0]
    reach = 4.0 + math.dist((0.0, 1.0, 5.0), (0.0, 0.0, 0.0))
    cells = 2 * int(reach / 1.5) + 1
    assert near.volume() == pytest.approx(cells * cells * 4 / 3 * math.pi * 0.3 ** 3, rel=0.01)
    with pytest.raises(MeshError, match=r"would need [\d,]+ copies .* at most 4,096 \(RAYMARCH_MAX_MESH_COPIES"):
        build_scene(loads_scene(text.format(far=200.0)), manifold3d)


@pytest.mark.parametrize(("node_toml", "path", "words"), [
    ('type = "repeat"\nperiod = [0, 0, 0]\n' + SPHERE_CHILD, "objects[0].period", "other than 0"),
    ('type = "repeat"\nperiod = [1, -1, 0]\n' + SPHERE_CHILD, "objects[0].period[1]", ">= 0"),
    ('type = "repeat"\nperiod = [1, 0, 0]\nlimit = [1.5, 0, 0]\n' + SPHERE_CHILD, "objects[0].limit[0]",
     "an integer >= 0"),
    ('type = "repeat"\nperiod = [1, 0, 0]\nlimit = [1, 0]\n' + SPHERE_CHILD, "objects[0].limit", "3 integers"),
    ('type = "repeat"\nperiod = [1, 0, 0]\n[[objects.children]]\ntype = "plane"\nnormal = [0, 1, 0]\noffset = 0\n',
     "objects[0].children[0]", "a bounded node"),
])
def test_the_loader_refuses_a_bad_repeat(node_toml, path, words):
    with pytest.raises(SceneError) as caught:
        loads_scene(scene_with(node_toml), "bad.toml")
    message = str(caught.value)
    assert message.startswith("bad.toml: ") and f"{path}:" in message and words in message, message

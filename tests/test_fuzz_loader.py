"""Thousands of malformed scenes never raise anything but the loader's own error."""

from __future__ import annotations

import copy
import tomllib

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from raymarch_core.scene import Scene, loads_scene, scene_from_dict
from raymarch_core.schema import SceneError

BASE = tomllib.loads("""
format = 1
[camera]
position = [0.0, 1.0, 6.0]
target = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]
fov = 45.0
[render]
width = 8
height = 6
shading = "lit"
shadows = "soft"
max_bounces = 1
[[lights]]
type = "directional"
direction = [-1.0, -1.0, -0.5]
[[lights]]
type = "point"
position = [1.0, 3.0, 2.0]
[materials.red]
color = [0.8, 0.1, 0.1]
reflectivity = 0.5
[[objects]]
type = "difference"
smooth = 0.1
material = "red"
[[objects.children]]
type = "box"
center = [0.0, 0.0, 0.0]
half_size = [1.0, 1.0, 1.0]
rotate = [0.0, 30.0, 0.0]
[[objects.children]]
type = "torus"
center = [0.0, 0.0, 0.0]
major_radius = 1.0
minor_radius = 0.3
formula = "implicit"
[[objects]]
type = "plane"
normal = [0.0, 1.0, 0.0]
offset = 1.0
""")

scalars = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(min_value=-10**6, max_value=10**6),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=8),
    st.sampled_from(["sphere", "box", "union", "lit", "soft", "x", "implicit", "default", "red", "point"]),
)
values = st.recursive(scalars, lambda inner: st.lists(inner, max_size=4) | st.dictionaries(
    st.text(max_size=6) | st.sampled_from(["type", "radius", "children", "center"]), inner, max_size=4),
    max_leaves=10)


def paths(node, prefix=()):
    yield prefix
    if isinstance(node, dict):
        for k, v in node.items():
            yield from paths(v, (*prefix, k))
    elif isinstance(node, list):
        for k, v in enumerate(node):
            yield from paths(v, (*prefix, k))


ALL_PATHS = [p for p in paths(BASE) if p]


@st.composite
def mutated(draw):
    data = copy.deepcopy(BASE)
    for _ in range(draw(st.integers(1, 4))):
        path = draw(st.sampled_from(ALL_PATHS))
        parent = data
        try:
            for key in path[:-1]:
                parent = parent[key]
            action = draw(st.sampled_from(["replace", "delete", "add"]))
            if action == "replace":
                parent[path[-1]] = draw(values)
            elif action == "delete":
                del parent[path[-1]]
            elif isinstance(parent, dict):
                parent[draw(st.text(max_size=6))] = draw(values)
            elif isinstance(parent, list):
                parent.append(draw(values))
        except (KeyError, IndexError, TypeError):
            pass  # an earlier mutation changed the shape; keep what we have
    return data


@settings(max_examples=3000, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(mutated())
def test_mutated_scenes_give_a_scene_or_a_scene_error(data):
    try:
        scene = scene_from_dict(data, "fuzz.toml")
    except SceneError as err:
        assert str(err).startswith("fuzz.toml: ")
    else:
        assert isinstance(scene, Scene)


@settings(max_examples=1000, deadline=None)
@given(st.text(alphabet=st.sampled_from(list('[]{}="., \n#abcdefrmotxyz0123456789-+_ij')), max_size=120))
def test_random_text_gives_a_scene_or_a_scene_error(text):
    try:
        loads_scene(text, "fuzz.toml")
    except SceneError as err:
        assert str(err).startswith("fuzz.toml: ")


def test_base_scene_is_valid():
    assert isinstance(scene_from_dict(copy.deepcopy(BASE)), Scene)

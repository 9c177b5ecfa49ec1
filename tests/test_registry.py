"""The node protocol, walked over the registry: every node type's faces agree with each
other, and a node type registered by a test alone (tests/throwaway.py) gets them all."""

from __future__ import annotations

import math
import random

import pytest
import throwaway
from probe import evaluate_sdf
from registry import load_node, registry_nodes

from raymarch_core.checks.analytic import NoGroundTruth, ground_truth
from raymarch_core.checks.compare import compare_frames
from raymarch_core.compile import compile_distance, compile_sample
from raymarch_core.engines.registry import render
from raymarch_core.nodes import NODE_TYPES
from raymarch_core.render import view_of
from raymarch_core.scene import loads_scene
from raymarch_core.schema import SceneError
from raymarch_core.transform import placed_bounds

NODES = registry_nodes()
IDS = [name for name, _ in NODES]


def points(seed: int, n: int = 600, spread: float = 2.0):
    rng = random.Random(seed)
    return [tuple(rng.uniform(-spread, spread) for _ in range(3)) for _ in range(n)]


def world_bounds(node):
    """The node's bounds face, through its children's and its transform (as the march will)."""
    return placed_bounds(node, node.bounds([world_bounds(c) for c in node.children]))


def test_every_registered_type_has_examples_and_faces():
    for name, cls in NODE_TYPES.items():
        assert cls.EXAMPLES, f"{name} has no EXAMPLES for the tests that walk the registry"
        least, most = cls.ARITY
        assert least >= 0 and (most is None or most >= least), name
        for table in cls.EXAMPLES:
            node = load_node(dict(table, type=name))
            assert callable(compile_distance(node))


@pytest.mark.parametrize("node", [n for _, n in NODES], ids=IDS)
def test_sample_gives_the_distance_bit_for_bit(node):
    scene = loads_scene('format = 1\n[camera]\nposition = [0.0, 0.0, 5.0]\ntarget = [0.0, 0.0, 0.0]\n')
    scene = scene.__class__(scene.camera, objects=(node,))
    f, s = compile_distance(node), compile_sample(node, scene)
    for p in points(1):
        assert s(*p)[0] == f(*p)


@pytest.mark.parametrize("node", [n for _, n in NODES], ids=IDS)
def test_the_bounds_face_holds_the_surface(node):
    box = world_bounds(node)
    f = compile_distance(node)
    if box is None:
        return
    lo, hi = box
    for p in points(2, 2000, 3.0):
        outside = any(p[k] < lo[k] - 1e-9 or p[k] > hi[k] + 1e-9 for k in range(3))
        if outside:
            assert f(*p) > 0.0, f"{p} is outside the bounds {box} but inside the solid"


@pytest.mark.parametrize("node", [n for _, n in NODES], ids=IDS)
def test_the_glsl_face_agrees_with_the_python_face(node):
    import numpy as np

    scene = loads_scene('format = 1\n[camera]\nposition = [0.0, 0.0, 5.0]\ntarget = [0.0, 0.0, 0.0]\n')
    scene = scene.__class__(scene.camera, objects=(node,))
    pts = [tuple(float(v) for v in np.float32(p)) for p in points(3, 2000)]
    f = compile_distance(node)
    for p, value in zip(pts, evaluate_sdf(scene, pts), strict=True):
        assert abs(value - f(*p)) <= 1e-5 * max(1.0, abs(f(*p))), (p, value, f(*p))


def scene_of(node_toml: str, shading: str = "lit"):
    return loads_scene(throwaway.scene_text(node_toml, shading=shading), "registry.toml")


def node_toml(node_id: str) -> str:
    from registry import example_table

    name, k = node_id.split("-")[0], int(node_id.split("-")[1])
    return toml_of(example_table(name, k, node_id.endswith("moved")), "objects")


def toml_of(table: dict, key: str) -> str:
    """A node table as TOML (children as sub-tables)."""
    lines = [f"[[{key}]]"]
    for k, v in table.items():
        if k != "children":
            lines.append(f"{k} = {toml_value(v)}")
    text = "\n".join(lines) + "\n"
    for child in table.get("children", []):
        text += toml_of(child, f"{key}.children")
    return text


def toml_value(v) -> str:
    if isinstance(v, str):
        return f'"{v}"'
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, bool):
        return repr(v).lower()
    return repr(float(v)) if isinstance(v, float) else repr(v)  # an int stays one (a repeat's limit)


@pytest.mark.parametrize("node_id", IDS)
@pytest.mark.parametrize("shading", ["lit", "flat"])
def test_parity_of_every_node_type(node_id, shading):
    """The float32 rule of docs/PARITY.md, on each example: lit (normals, shadows) and flat
    (the material that rides with the distance, in both engines)."""
    scene = scene_of(node_toml(node_id), shading)
    comparison, _ = compare_frames(render(scene, "reference", workers=1), render(scene, "gl-single"), "single")
    assert comparison.passed, comparison.report()


@pytest.mark.parametrize("node_id", IDS)
def test_the_analytic_face_agrees_or_refuses_cleanly(node_id):
    scene = scene_of(node_toml(node_id), "depth").with_render(width=24, height=18)
    try:
        truth = ground_truth(scene, view_of(scene))
    except NoGroundTruth:
        return
    frame = render(scene, "reference", workers=1)
    view = view_of(scene)
    z = frame.channel("Z")
    for k, (hit, t) in enumerate(zip(truth, z, strict=True)):
        if hit is not None and math.isfinite(t) and hit.t > 0 and hit.normal is not None:
            d = view.ray(k % view.width, k // view.width)[1]
            grazing = abs(sum(a * b for a, b in zip(hit.normal, d, strict=True)))
            # the march stops within epsilon of the surface: epsilon / cos along a slanted ray
            assert abs(t - hit.t) <= 2 * scene.render.epsilon / max(grazing, 1e-3) + 1e-9, (t, hit.t, grazing)


@pytest.mark.parametrize("node_id", IDS)
def test_the_mesh_face_lies_on_the_zero_set(node_id):
    manifold3d = pytest.importorskip("manifold3d")
    from raymarch_core.engines.mesh import DEFAULT_TOLERANCE, build_scene

    scene = scene_of(node_toml(node_id))
    solid = build_scene(scene, manifold3d)[0]
    node = scene.objects[0]
    f = compile_distance(node)
    mesh = solid.to_mesh()
    verts = mesh.vert_properties[:, :3]
    reach = math.dist(scene.camera.position, scene.camera.target)
    # a primitive's vertices lie on its surface; a boolean's seam vertices lie on two chords
    # that each stray by the tolerance, and a level set snaps them approximately
    limit = (4 if node.children else 1.5) * DEFAULT_TOLERANCE * reach
    if node.type_name == "plane" or any(c.type_name == "plane" for c in node.walk()):
        return  # a slab: its cut faces are not on the plane
    worst = max(abs(f(*v)) for v in verts[:: max(1, len(verts) // 400)])
    assert worst <= max(limit, 1e-6) * (8 if node.type_name.startswith("test_") else 1), worst


# --- a node type registered by a test alone gets every mirror --------------------------

def test_throwaway_nodes_get_the_loaders_validation():
    with throwaway.registered():
        for text, path, words in [
            (throwaway.CAPSULE.replace("radius = 0.4\n", ""), "objects[0].radius", "this required key"),
            (throwaway.CAPSULE.replace("radius = 0.4", "radius = -0.4"), "objects[0].radius", "a positive number"),
            (throwaway.CAPSULE + "colour = 1\n", "objects[0].colour", "unknown key"),
            (throwaway.ROUNDED + '[[objects.children]]\ntype = "sphere"\ncenter = [0.0, 0.0, 0.0]\nradius = 1.0\n',
             "objects[0].children", "exactly 1 node"),
            ('[[objects]]\ntype = "test_round"\nradius = 0.1\n', "objects[0].children", "exactly 1 node"),
            (throwaway.CAPSULE + '[[objects.children]]\ntype = "sphere"\ncenter = [0.0, 0.0, 0.0]\nradius = 1.0\n',
             "objects[0].children", "takes none"),
        ]:
            with pytest.raises(SceneError) as caught:
                scene_of(text)
            assert f"{path}:" in str(caught.value) and words in str(caught.value), str(caught.value)


@pytest.mark.parametrize("body", ["CAPSULE", "ROUNDED"])
@pytest.mark.parametrize("shading", ["lit", "flat", "normals"])
def test_throwaway_nodes_render_in_both_engines_within_the_parity_rule(body, shading):
    with throwaway.registered():
        scene = scene_of(getattr(throwaway, body), shading)
        reference = render(scene, "reference", workers=1)
        assert sum(reference.channel("A")) > 100
        comparison, _ = compare_frames(reference, render(scene, "gl-single"), "single")
        assert comparison.passed, comparison.report()
        with pytest.raises(NoGroundTruth, match="no exact ray intersection"):
            ground_truth(scene, view_of(scene))


@pytest.mark.parametrize("body", ["CAPSULE", "ROUNDED"])
def test_throwaway_nodes_get_a_mesh(body):
    manifold3d = pytest.importorskip("manifold3d")
    from raymarch_core.engines.mesh import build_scene

    with throwaway.registered():
        scene = scene_of(getattr(throwaway, body))
        solid = build_scene(scene, manifold3d)[0]
        f = compile_distance(scene.objects[0])
        verts = solid.to_mesh().vert_properties[:, :3]
        assert len(verts) > 100
        assert max(abs(f(*v)) for v in verts[::7]) < 5e-3
        expected = (math.pi * 0.4**2 * 1.0 + 4 / 3 * math.pi * 0.4**3) if body == "CAPSULE" else None
        if expected:
            assert solid.volume() == pytest.approx(expected, rel=0.01)

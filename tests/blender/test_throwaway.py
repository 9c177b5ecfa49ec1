"""The Blender half of the node protocol: node types registered by tests/throwaway.py alone
are built by the add-on, in both build modes, with nothing Blender-side to change."""

from __future__ import annotations

import math

import pytest
import throwaway
from registry import registry_nodes

from blender_addon import build
from raymarch_core.compile import compile_distance
from raymarch_core.engines.mesh import DEFAULT_TOLERANCE


def build_text(tmp_path, body: str, booleans: str):
    path = tmp_path / "throwaway.toml"
    path.write_text(throwaway.scene_text(body))
    collection = build.import_scene(path, None, options=build.Options(booleans=booleans))
    return [o for o in collection.objects if o.type == "MESH"]


@pytest.mark.parametrize("booleans", ["MANIFOLD3D", "MANIFOLD", "EXACT"])
@pytest.mark.parametrize("body", ["CAPSULE", "ROUNDED"])
def test_throwaway_nodes_are_built_by_the_addon(fresh, tmp_path, body, booleans):
    with throwaway.registered():
        objects = build_text(tmp_path, getattr(throwaway, body), booleans)
        assert len(objects) == 1 and len(objects[0].data.polygons) > 100
        node = build.scene.load_scene(tmp_path / "throwaway.toml").objects[0]
        f = compile_distance(node)
        worst = max(abs(f(*v.co)) for v in objects[0].data.vertices)
        assert worst < 5e-3, worst
        if body == "CAPSULE":
            import bmesh

            bm = bmesh.new()
            bm.from_mesh(objects[0].data)
            assert bm.calc_volume() == pytest.approx(math.pi * 0.16 * 1.0 + 4 / 3 * math.pi * 0.064, rel=0.01)
            bm.free()


@pytest.mark.parametrize("node_id", [name for name, node in registry_nodes() if node.type_name != "plane"])
def test_every_registered_example_imports_within_the_tolerance(fresh, tmp_path, node_id):
    from test_registry import node_toml

    path = tmp_path / "example.toml"
    path.write_text(throwaway.scene_text(node_toml(node_id)))
    collection = build.import_scene(path, fresh)
    obj = next(o for o in collection.objects if o.type == "MESH")
    f = compile_distance(build.scene.load_scene(path).objects[0])
    reach = math.dist((0.0, 0.8, 3.5), (0.0, 0.0, 0.0))
    worst = max(abs(f(*v.co)) for v in obj.data.vertices)
    assert worst <= 4 * DEFAULT_TOLERANCE * reach, worst  # seams of booleans: two chords, each within it


@pytest.mark.parametrize("booleans", ["MANIFOLD3D", "EXACT"])
@pytest.mark.parametrize("node_id", [name for name, node in registry_nodes() if node.type_name != "plane"])
def test_every_registered_example_has_manifold3ds_volume_in_blender(fresh, tmp_path, node_id, booleans):
    import bmesh
    import manifold3d
    from test_registry import node_toml

    from raymarch_core.engines.mesh import build_scene

    path = tmp_path / "example.toml"
    path.write_text(throwaway.scene_text(node_toml(node_id)))
    collection = build.import_scene(path, fresh, options=build.Options(booleans=booleans))
    obj = next(o for o in collection.objects if o.type == "MESH")
    bm = bmesh.new()
    bm.from_mesh(obj.data)
    blender_volume = bm.calc_volume()
    bm.free()
    expected = build_scene(build.scene.load_scene(path), manifold3d)[0].volume()
    assert blender_volume == pytest.approx(expected, rel=1e-6 if booleans == "MANIFOLD3D" else 0.01)

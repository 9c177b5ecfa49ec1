"""A GLB from `raymarch mesh` (engines/export.py) opens in Blender's own glTF importer, through
the real bpy module, with one object per top-level object and manifold3d's volume."""

from __future__ import annotations

import pytest

from raymarch_core.paths import lesson_scenes
from raymarch_core.scene import load_scene

pytest.importorskip("trimesh")


@pytest.mark.parametrize("stem", ["sphere_union_cube", "sphere_difference_cube"])
def test_a_lesson5_glb_opens_in_blenders_gltf_importer(fresh, tmp_path, stem):
    import bmesh
    import bpy
    import manifold3d

    from raymarch_core.engines.export import write_meshes
    from raymarch_core.engines.mesh import build_scene

    scene = load_scene(next(p for p in lesson_scenes() if p.stem == stem))
    path = tmp_path / f"{stem}.glb"
    write_meshes(scene, path, "glb")
    bpy.ops.import_scene.gltf(filepath=str(path))
    meshes = [o for o in bpy.context.scene.objects if o.type == "MESH"]
    assert len(meshes) == len(scene.objects)
    total = 0.0
    for obj in meshes:
        bm = bmesh.new()
        bm.from_mesh(obj.data)
        bm.transform(obj.matrix_world)  # glTF is Y-up: the importer turns it; a volume does not care
        assert all(edge.is_manifold for edge in bm.edges)
        total += bm.calc_volume(signed=True)
        bm.free()
    expected = sum(s.volume() for s in build_scene(scene, manifold3d))
    assert total == pytest.approx(expected, rel=1e-6)


def test_an_infinite_repeat_past_the_copy_limit_stops_the_blender_build_with_its_key_path(fresh, tmp_path):
    from blender_addon import build
    from raymarch_core.engines.mesh import MeshError

    path = tmp_path / "grid.toml"
    path.write_text('format = 1\n[camera]\nposition = [0.0, 1.0, 5.0]\ntarget = [0.0, 0.0, 0.0]\n'
                    '[[objects]]\ntype = "repeat"\nperiod = [1.0, 0.0, 1.0]\n'
                    '[[objects.children]]\ntype = "sphere"\ncenter = [0, 0, 0]\nradius = 0.3\n')
    wanted = r"objects\[0\]: a repeat would need .*RAYMARCH_MAX_MESH_COPIES.*give it a limit"
    with pytest.raises(MeshError, match=wanted):
        build.import_scene(path, fresh)

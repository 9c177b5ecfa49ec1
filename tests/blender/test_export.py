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

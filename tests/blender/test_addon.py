"""The Blender add-on, with the real bpy module: import, meshes, camera, booleans, errors."""

from __future__ import annotations

import math
import subprocess
import sys
import zipfile
from pathlib import Path

import bmesh
import bpy
import pytest
from bpy_extras.object_utils import world_to_camera_view
from conftest import ROOT, scene_of
from mathutils import Vector

import blender_addon
from blender_addon import build
from raymarch_core.camera import make_view
from raymarch_core.scene import load_scene
from raymarch_core.vec import dot, sub

SCENES = ROOT / "scenes"
ALL = sorted(SCENES.rglob("*.toml"))


def meshes(collection):
    return [o for o in collection.objects if o.type == "MESH"]


def is_manifold(obj) -> bool:
    bm = bmesh.new()
    bm.from_mesh(obj.data)
    ok = all(e.is_manifold for e in bm.edges) and not any(e.is_boundary for e in bm.edges)
    bm.free()
    return ok


@pytest.mark.parametrize("path", ALL, ids=lambda p: f"{p.parent.name}/{p.stem}")
def test_every_scene_imports_with_its_objects_camera_and_lights(fresh, path):
    scene = load_scene(path)
    collection = build.import_scene(path, fresh)
    objs = meshes(collection)
    assert len(objs) == len(scene.objects)
    assert all(is_manifold(o) for o in objs), "every mesh is closed and manifold"
    lights = [o for o in collection.objects if o.type == "LIGHT"]
    assert len(lights) == len(scene.lights)
    cameras = [o for o in collection.objects if o.type == "CAMERA"]
    into = scene_of(collection)  # the match look's own scene, beside the file's
    assert into != fresh and into.name == f"raymarch {path.stem}" and into.get(build.SOURCE) == str(path.resolve())
    assert len(cameras) == 1 and into.camera == cameras[0] and fresh.camera is None
    cam = cameras[0]
    p = scene.camera.position
    assert tuple(cam.matrix_world.translation) == pytest.approx((p[0], -p[2], p[1]), abs=1e-6)
    target = Vector(build.to_blender(scene.camera.target))
    looking = -cam.matrix_world.to_3x3().col[2]
    assert looking.angle(target - cam.matrix_world.translation) < 1e-6
    for light, obj in zip(scene.lights, lights, strict=True):
        if light.type == "point":
            assert tuple(obj.matrix_world.translation) == pytest.approx(tuple(build.to_blender(light.position)))
        else:
            shine = -obj.matrix_world.to_3x3().col[2]
            assert shine.angle(build.to_blender(light.direction)) < 1e-6
    assert into.render.resolution_x == scene.render.width and into.render.resolution_y == scene.render.height
    assert into.view_settings.view_transform == "Standard" and into.render.engine == "CYCLES"
    assert tuple(into.world.color) == pytest.approx(scene.render.background)


HEAD = 'format = 1\n[camera]\nposition = [0.0, 0.0, 5.0]\ntarget = [0.0, 0.0, 0.0]\n[render]\nmax_distance = 20.0\n'


def one_object(tmp_path, body: str) -> Path:
    path = tmp_path / "one.toml"
    path.write_text(HEAD + "[[objects]]\n" + body + "\n")
    return path


# The tessellation of every node type: tests/blender/test_throwaway.py walks the registry.


def volume(obj) -> float:
    bm = bmesh.new()
    bm.from_mesh(obj.data)
    v = bm.calc_volume()
    bm.free()
    return v


def cap(r: float, h: float) -> float:
    return math.pi * h * h * (3 * r - h) / 3


CSG = [
    # sphere of radius 1 minus a box that cuts away the cap beyond x = 0.5
    ('type = "difference"\n[[objects.children]]\ntype = "sphere"\ncenter = [0.0, 0.0, 0.0]\nradius = 1.0\n'
     '[[objects.children]]\ntype = "box"\ncenter = [1.5, 0.0, 0.0]\nhalf_size = [1.0, 2.0, 2.0]',
     4 / 3 * math.pi - cap(1.0, 0.5)),
    # sphere of radius 1 intersected with the slab |y| < 0.5: the sphere less two caps of height 0.5
    ('type = "intersection"\n[[objects.children]]\ntype = "sphere"\ncenter = [0.0, 0.0, 0.0]\nradius = 1.0\n'
     '[[objects.children]]\ntype = "box"\ncenter = [0.0, 0.0, 0.0]\nhalf_size = [2.0, 0.5, 2.0]',
     4 / 3 * math.pi - 2 * cap(1.0, 0.5)),
    # two unit spheres 1 apart: twice a sphere less the lens (two caps of height 0.5)
    ('type = "union"\n[[objects.children]]\ntype = "sphere"\ncenter = [-0.5, 0.0, 0.0]\nradius = 1.0\n'
     '[[objects.children]]\ntype = "sphere"\ncenter = [0.5, 0.0, 0.0]\nradius = 1.0',
     2 * 4 / 3 * math.pi - 2 * cap(1.0, 0.5)),
    # a torus minus the box above its mid-plane: half a torus, 2 pi^2 R r^2 / 2
    ('type = "difference"\n[[objects.children]]\ntype = "torus"\ncenter = [0.0, 0.0, 0.0]\nmajor_radius = 1.0\n'
     'minor_radius = 0.3\naxis = "y"\n[[objects.children]]\ntype = "box"\ncenter = [0.0, 1.0, 0.0]\n'
     'half_size = [2.0, 1.0, 2.0]', math.pi**2 * 1.0 * 0.09),
]


@pytest.mark.parametrize("solver", ["MANIFOLD3D", "MANIFOLD", "EXACT"])
@pytest.mark.parametrize("body,expected", CSG, ids=["sphere-minus-box", "sphere-and-slab", "two-spheres",
                                                    "half-torus"])
def test_csg_volumes_match_the_analytic_volume(fresh, tmp_path, body, expected, solver):
    obj = meshes(build.import_scene(one_object(tmp_path, body), fresh, solver))[0]
    assert volume(obj) == pytest.approx(expected, rel=0.01)
    assert is_manifold(obj)


def test_camera_projects_points_where_the_ray_rule_does(fresh):
    path = SCENES / "lesson3" / "soft_shadows.toml"
    scene = load_scene(path)
    into = scene_of(build.import_scene(path, fresh))
    view = make_view(scene.camera.position, scene.camera.target, scene.camera.up, scene.camera.fov,
                     scene.render.width, scene.render.height)
    for p in [(0.0, 0.6, 0.0), (1.5, 0.45, 1.0), (-1.0, 0.0, 2.0), (0.7, 1.9, -1.3)]:
        # the marcher's rule, inverted: where does the ray through p cross the image?
        rel = sub(p, view.origin)
        depth = dot(rel, view.forward)
        x, y = dot(rel, view.right) / depth, dot(rel, view.true_up) / depth
        i = ((x / (view.aspect * view.h)) + 1.0) * view.width / 2.0  # in pixel units, from the left
        j = (1.0 - y / view.h) * view.height / 2.0  # from the top
        ndc = world_to_camera_view(into, into.camera, build.to_blender(p))
        assert ndc.x * view.width == pytest.approx(i, abs=1e-4)
        assert (1.0 - ndc.y) * view.height == pytest.approx(j, abs=1e-4)


def test_materials_follow_the_csg_rule(fresh):
    collection = build.import_scene(SCENES / "lesson5" / "sphere_difference_cube.toml", fresh)
    obj = meshes(collection)[0]
    names = [obj.data.materials[p.material_index].name for p in obj.data.polygons]
    assert set(names) == {"cube", "sphere"}
    # the cut faces (inside the carved sphere's radius) are the sphere's
    for p, name in zip(obj.data.polygons, names, strict=True):
        r = math.sqrt(sum(c * c for c in p.center))
        if abs(r - 1.15) < 1e-3:
            assert name == "sphere"
        elif max(abs(c) for c in p.center) > 0.9 - 1e-4:
            assert name == "cube"


def test_bad_scene_is_refused_by_the_operator_and_leaves_nothing(fresh, tmp_path):
    blender_addon.register()
    try:
        bad = tmp_path / "bad.toml"
        bad.write_text(HEAD + '[[objects]]\ntype = "sphere"\ncenter = [0.0, 0.0, 0.0]\nradius = -1.0\n')
        before = (len(bpy.data.objects), len(bpy.data.meshes), len(bpy.data.materials), len(bpy.data.collections))
        # Blender turns an operator's ERROR report into a RuntimeError when run from a script
        with pytest.raises(RuntimeError, match=r"objects\[0\]\.radius: expected a positive number"):
            bpy.ops.import_scene.raymarch(filepath=str(bad))
        after = (len(bpy.data.objects), len(bpy.data.meshes), len(bpy.data.materials), len(bpy.data.collections))
        assert before == after
        good = bpy.ops.import_scene.raymarch(filepath=str(SCENES / "lesson1" / "sphere_mask.toml"))
        assert good == {"FINISHED"} and len(bpy.data.objects) == before[0] + 2
    finally:
        blender_addon.unregister()


def test_a_failure_midway_removes_what_was_built(fresh):
    made = build.Made()
    collection = made.add(bpy.data.collections.new("half"))
    fresh.collection.children.link(collection)
    me = made.add(bpy.data.meshes.new("m"))
    obj = made.add(bpy.data.objects.new("o", me))
    collection.objects.link(obj)
    made.add(bpy.data.materials.new("mat"))
    made.remove_all()
    assert "half" not in bpy.data.collections and "o" not in bpy.data.objects
    assert "m" not in bpy.data.meshes and "mat" not in bpy.data.materials


def test_headless_command_saves_and_renders(tmp_path):
    blend, png = tmp_path / "s.blend", tmp_path / "s.png"
    result = subprocess.run([sys.executable, "-m", "blender_addon.headless", str(SCENES / "lesson5" /
                             "sphere_union_cube.toml"), "-o", str(blend), "--render", str(png), "--size", "64x48",
                             "--samples", "4"], cwd=ROOT, capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert blend.stat().st_size > 10_000 and png.stat().st_size > 1_000
    image = bpy.data.images.load(str(png))
    assert tuple(image.size) == (64, 48)
    pixels = list(image.pixels)  # RGBA floats, rows from the bottom
    centre, corner = (24 * 64 + 32) * 4, 0
    assert pixels[centre:centre + 3] != pixels[corner:corner + 3]  # the object is in the middle
    bpy.data.images.remove(image)
    bad = tmp_path / "bad.toml"
    bad.write_text("format = 2\n")
    result = subprocess.run([sys.executable, "-m", "blender_addon.headless", str(bad), "-o",
                             str(tmp_path / "b.blend")], cwd=ROOT, capture_output=True, text=True)
    assert result.returncode == 2 and "format" in result.stderr
    assert not (tmp_path / "b.blend").exists()


def test_built_extension_uses_its_vendored_loader(tmp_path):
    subprocess.run([sys.executable, str(ROOT / "tools" / "build_extension.py"), "-o", str(tmp_path)], check=True)
    archive = next(tmp_path.glob("*.zip"))
    package = tmp_path / "raymarch_workbook"
    with zipfile.ZipFile(archive) as z:
        z.extractall(package)
    code = ("import sys; sys.path.insert(0, sys.argv[1]); import raymarch_workbook as a; "
            "from raymarch_workbook import _core; print(_core.scene.__file__)")
    out = subprocess.run([sys.executable, "-c", code, str(tmp_path)], capture_output=True, text=True,
                         cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    assert str(package / "raymarch_core" / "scene.py") in out.stdout

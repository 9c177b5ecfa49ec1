"""The add-on as a Blender user meets it, with the real bpy module: empty CSG results, shading
attributes, the extension package (Blender's own tools), re-import, the file's settings, and
the "match the marcher" look."""

from __future__ import annotations

import importlib.metadata
import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import bpy
import pytest
from conftest import ROOT, scene_of

from blender_addon import build

SCENES = ROOT / "scenes"
HEAD = 'format = 1\n[camera]\nposition = [0.0, 0.0, 5.0]\ntarget = [0.0, 0.0, 0.0]\n[render]\nwidth = 32\nheight = 24\n'


def sphere(x: float, r: float = 1.0) -> str:
    return f'[[objects.children]]\ntype = "sphere"\ncenter = [{x}, 0.0, 0.0]\nradius = {r}\n'


EMPTY = {
    "disjoint-intersection": '[[objects]]\ntype = "intersection"\n' + sphere(-2.0) + sphere(2.0),
    "difference-removes-all": '[[objects]]\ntype = "difference"\n' + sphere(0.0, 0.5) +
                              '[[objects.children]]\ntype = "box"\ncenter = [0.0, 0.0, 0.0]\n'
                              'half_size = [1.0, 1.0, 1.0]\n',
    "empty-inside-a-difference": '[[objects]]\ntype = "difference"\n' + sphere(0.0) +
                                 '[[objects.children]]\ntype = "intersection"\n'
                                 '[[objects.children.children]]\ntype = "sphere"\ncenter = [-3.0, 0.0, 0.0]\n'
                                 'radius = 0.5\n[[objects.children.children]]\ntype = "sphere"\n'
                                 'center = [3.0, 0.0, 0.0]\nradius = 0.5\n',
}


def write(tmp_path: Path, body: str, name: str = "scene.toml") -> Path:
    path = tmp_path / name
    path.write_text(HEAD + body)
    return path


def mesh_objects(collection):
    return [o for o in collection.objects if o.type == "MESH"]


@pytest.mark.parametrize("booleans", ["MANIFOLD3D", "MANIFOLD", "EXACT"])
@pytest.mark.parametrize("empty", ["KEEP", "SKIP"])
@pytest.mark.parametrize("case", EMPTY)
def test_empty_csg_results_import_with_a_warning_naming_the_key_path(fresh, tmp_path, case, empty, booleans):
    path = write(tmp_path, EMPTY[case])
    options = build.Options(booleans=booleans, empty=empty)
    collection = build.import_scene(path, fresh, options=options)
    objects = mesh_objects(collection)
    if case == "empty-inside-a-difference":  # the sphere minus nothing: the sphere, no warning
        assert len(objects) == 1 and len(objects[0].data.polygons) > 100 and options.warnings == []
        return
    assert [w for w in options.warnings if "objects[0]" in w and "empty" in w and str(path) in w]
    if empty == "KEEP":
        assert len(objects) == 1 and len(objects[0].data.vertices) == 0
    else:
        assert objects == []
        assert not [m for m in bpy.data.meshes if m.users == 0 and m.name.startswith("0_")]


def test_the_headless_command_warns_on_an_empty_result_and_fails_cleanly_on_bad_input(tmp_path):
    path = write(tmp_path, EMPTY["disjoint-intersection"])
    blend = tmp_path / "e.blend"
    result = subprocess.run([sys.executable, "-m", "blender_addon.headless", str(path), "-o", str(blend)],
                            cwd=ROOT, capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert "warning" in result.stderr and "objects[0]" in result.stderr and blend.exists()
    bad = write(tmp_path, '[[objects]]\ntype = "sphere"\ncenter = [0.0, 0.0]\nradius = 1.0\n', "bad.toml")
    result = subprocess.run([sys.executable, "-m", "blender_addon.headless", str(bad), "-o",
                             str(tmp_path / "b.blend")], cwd=ROOT, capture_output=True, text=True)
    assert result.returncode == 2 and "objects[0].center" in result.stderr
    assert "Traceback" not in result.stderr and not (tmp_path / "b.blend").exists()


def test_a_box_has_flat_faces_and_a_sphere_smooth_ones(fresh, tmp_path):
    path = write(tmp_path, '[[objects]]\ntype = "box"\ncenter = [-1.5, 0.0, 0.0]\nhalf_size = [0.5, 0.5, 0.5]\n'
                           '[[objects]]\ntype = "sphere"\ncenter = [1.5, 0.0, 0.0]\nradius = 0.7\n'
                           .replace("[[objects.children]]", "[[objects]]"))
    box, ball = mesh_objects(build.import_scene(path, fresh))
    for obj in (box, ball):
        faces = obj.data.attributes.get("sharp_face")
        assert faces is None or not any(v.value for v in faces.data), "faces are smooth-shaded"
    sharp = box.data.attributes["sharp_edge"]
    corners = [e for e, v in zip(box.data.edges, sharp.data, strict=True) if v.value]
    assert len(corners) == 12, "the box's 12 edges are sharp, the diagonals of its faces are not"
    ball_sharp = ball.data.attributes.get("sharp_edge")
    assert ball_sharp is None or not any(v.value for v in ball_sharp.data)
    normals = box.data.corner_normals
    for polygon in box.data.polygons:  # flat: every corner has its face's normal
        for k in polygon.loop_indices:
            assert (normals[k].vector - polygon.normal).length < 1e-5


def test_a_failure_late_in_the_build_leaves_the_file_as_it_was(fresh, monkeypatch):
    fresh.render.resolution_x = 77
    before = (len(bpy.data.objects), len(bpy.data.meshes), len(bpy.data.materials), len(bpy.data.worlds),
              len(bpy.data.collections))

    def broken(*args):
        raise ValueError("the render settings")

    monkeypatch.setattr(build, "match_cycles", broken)
    with pytest.raises(build.BuildError, match=r"shadows.toml: the build failed: ValueError"):
        build.import_scene(SCENES / "lesson3" / "shadows.toml", fresh)
    assert fresh.render.resolution_x == 77 and fresh.camera is None
    assert before == (len(bpy.data.objects), len(bpy.data.meshes), len(bpy.data.materials), len(bpy.data.worlds),
                      len(bpy.data.collections))


def render(bl_scene, path: Path, samples: int = 1) -> list[float]:
    bl_scene.render.engine = "CYCLES"
    bl_scene.cycles.device = "CPU"
    bl_scene.cycles.samples = samples
    bl_scene.cycles.use_denoising = False
    bl_scene.render.image_settings.file_format = "PNG"
    bl_scene.render.filepath = str(path)
    bpy.ops.render.render(write_still=True, scene=bl_scene.name)
    image = bpy.data.images.load(str(path))
    pixels = list(image.pixels)
    bpy.data.images.remove(image)
    return pixels


@pytest.mark.parametrize("shading,centre", [("flat", (0.8, 0.8, 0.8)), ("mask", (1.0, 1.0, 1.0))])
def test_debug_shadings_render_as_the_marcher_shows_them(fresh, tmp_path, shading, centre):
    """Emission of the marcher's debug colour: the flat shading is no longer nearly black."""
    path = tmp_path / "debug.toml"
    path.write_text(HEAD.replace("[render]\n", f'[render]\nshading = "{shading}"\n') +
                    '[[objects]]\ntype = "sphere"\ncenter = [0.0, 0.0, 0.0]\nradius = 1.0\n')
    pixels = render(scene_of(build.import_scene(path, fresh)), tmp_path / "out.png")
    k = (12 * 32 + 16) * 4
    corner = pixels[0:3]
    expected = [round(255 * (c * 12.92 if c <= 0.0031308 else 1.055 * c ** (1 / 2.4) - 0.055)) for c in centre]
    assert [round(255 * v) for v in pixels[k:k + 3]] == pytest.approx(expected, abs=2)
    assert corner == [0.0, 0.0, 0.0]


def test_match_look_is_within_4_of_255_of_the_marcher_on_a_lit_scene(tmp_path):
    """`raymarch compare --against blender` in the main environment's terms, run here on a small size."""
    main_python = ROOT / ".venv" / "bin" / "python"
    if not main_python.exists():
        pytest.skip("the main environment (.venv) is not made")
    result = subprocess.run([str(main_python), "-m", "raymarch_core", "compare", str(SCENES / "lesson3" /
                             "shadows.toml"), "--against", "blender", "--size", "96x72", "-o", str(tmp_path)],
                            cwd=ROOT, capture_output=True, text=True, env=dict(os.environ, RAYMARCH_BLENDER_PYTHON=
                                                                             sys.executable))
    assert result.returncode == 0, result.stderr
    line = next(line for line in result.stdout.splitlines() if line.startswith("look"))
    mean = float(line.split("|marcher - Blender| ")[1].split("/255")[0])
    assert mean <= 4.0, line


def test_the_built_zip_passes_blenders_validator_and_ships_nothing_that_cannot_run(tmp_path):
    subprocess.run([sys.executable, str(ROOT / "tools" / "build_extension.py"), "-o", str(tmp_path)], check=True,
                   capture_output=True)
    archive = next(tmp_path.glob("*.zip"))
    import zipfile

    names = zipfile.ZipFile(archive).namelist()
    assert "blender_manifest.toml" in names and "headless.py" not in names
    assert not [n for n in names if n.endswith("README.md") or "__pycache__" in n]
    manifest = zipfile.ZipFile(archive).read("blender_manifest.toml").decode()
    assert 'platforms = ["linux-x64"]' in manifest and "blender_version_max" in manifest
    tested = importlib.metadata.version("manifold3d")  # this suite's, installed through constraints/blender.txt
    shipped = [n for n in names if n.startswith("wheels/manifold3d-")]
    assert [n.split("-")[1] for n in shipped] == [tested], (shipped, tested)
    assert f'"./wheels/manifold3d-{tested}-' in manifest
    tool = next(Path(sys.prefix).glob("lib/python*/site-packages/bpy/*/scripts/addons_core/bl_pkg/cli/blender_ext.py"))
    result = subprocess.run([sys.executable, str(tool), "validate", str(archive)], capture_output=True, text=True)
    assert result.returncode == 0 and "Success" in result.stdout, result.stdout + result.stderr


INSTALL = textwrap.dedent("""
    import json, sys, bpy
    zip_path, scene_path = sys.argv[1], sys.argv[2]
    report = {}
    bpy.ops.extensions.package_install_files(filepath=zip_path, repo="user_default", enable_on_install=True)
    report["enabled"] = "bl_ext.user_default.raymarch_workbook" in bpy.context.preferences.addons
    report["menu"] = any(getattr(f, "__module__", "").endswith("raymarch_workbook")
                         for f in getattr(bpy.types.TOPBAR_MT_file_import.draw, "_draw_funcs", []))
    before = len([o for o in bpy.data.objects if o.type == "MESH"])  # the start-up file's cube
    report["import"] = list(bpy.ops.import_scene.raymarch(filepath=scene_path))
    report["objects"] = len([o for o in bpy.data.objects if o.type == "MESH"]) - before
    report["from_zip"] = "extensions" in sys.modules["bl_ext.user_default.raymarch_workbook"].__file__
    bpy.ops.preferences.addon_disable(module="bl_ext.user_default.raymarch_workbook")
    report["disabled"] = not hasattr(bpy.types, "IMPORT_SCENE_OT_raymarch")
    bpy.ops.extensions.package_uninstall(repo_index=[r.module for r in
                                         bpy.context.preferences.extensions.repos].index("user_default"),
                                         pkg_id="raymarch_workbook")
    print("REPORT " + json.dumps(report))
""")


def test_the_zip_installs_enables_imports_disables_and_uninstalls_through_blender(tmp_path):
    subprocess.run([sys.executable, str(ROOT / "tools" / "build_extension.py"), "-o", str(tmp_path / "dist")],
                   check=True, capture_output=True)
    archive = next((tmp_path / "dist").glob("*.zip"))
    home = tmp_path / "user"
    home.mkdir()
    script = tmp_path / "install.py"
    script.write_text(INSTALL)
    env = dict(os.environ, BLENDER_USER_RESOURCES=str(home), PYTHONPATH="")
    result = subprocess.run([sys.executable, str(script), str(archive), str(SCENES / "lesson5" /
                             "sphere_union_cube.toml")], capture_output=True, text=True, env=env, cwd=tmp_path,
                            timeout=300)
    assert result.returncode == 0, result.stdout + result.stderr
    report = json.loads(next(line for line in result.stdout.splitlines() if line.startswith("REPORT "))[7:])
    assert report == {"enabled": True, "menu": True, "import": ["FINISHED"], "objects": 1, "from_zip": True,
                      "disabled": True}
    left = [p for p in home.rglob("*") if "raymarch" in p.name]
    assert left == [], left


@pytest.mark.parametrize("booleans", ["MANIFOLD3D", "EXACT"])
def test_a_solid_manifold3d_refuses_names_its_key_path_and_leaves_nothing(fresh, tmp_path, monkeypatch, booleans):
    """manifold3d 3.x sets NotManifold as the status, 4.x raises ManifoldError: one MeshError either way."""
    import manifold3d
    import numpy as np

    from raymarch_core.engines.mesh import MeshError
    from raymarch_core.sdf import Box

    def open_mesh(self, ctx, children=()):  # a single triangle: not a closed solid
        verts = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], dtype=np.float32)
        return manifold3d.Manifold(manifold3d.Mesh(verts, np.array([[0, 1, 2]], dtype=np.uint32)))

    monkeypatch.setattr(Box, "mesh", open_mesh)
    path = write(tmp_path, '[[objects]]\ntype = "difference"\n' + sphere(0.0) +
                 '[[objects.children]]\ntype = "box"\ncenter = [0.0, 0.0, 0.0]\nhalf_size = [0.5, 0.5, 0.5]\n')
    before = (len(bpy.data.objects), len(bpy.data.meshes), len(bpy.data.materials), len(bpy.data.collections))
    with pytest.raises(MeshError, match=r"objects\[0\]\.children\[1\]: manifold3d could not build this box: "
                                        r"NotManifold"):
        build.import_scene(path, fresh, options=build.Options(booleans=booleans))
    assert (len(bpy.data.objects), len(bpy.data.meshes), len(bpy.data.materials),
            len(bpy.data.collections)) == before


@pytest.mark.parametrize("radius", [1e6, 1e12, 1e18])
def test_a_sphere_as_large_as_the_loader_takes_imports_or_is_refused_with_its_key_path(fresh, tmp_path, radius):
    """The segment count at a huge radius (acos(1 - tol / r) rounded to 0 once): it imports as a
    closed mesh, or it is one MeshError naming the object."""
    from raymarch_core.engines.mesh import MeshError

    path = write(tmp_path, f'[[objects]]\ntype = "sphere"\ncenter = [0.0, 0.0, 0.0]\nradius = {radius!r}\n')
    try:
        collection = build.import_scene(path, fresh, options=build.Options())
    except MeshError as err:
        assert str(err).startswith(f"{path}: objects[0]"), err
        return
    (solid,) = mesh_objects(collection)
    assert len(solid.data.polygons) > 0
    assert max(abs(c) for v in solid.data.vertices for c in v.co) == pytest.approx(radius, rel=0.01)


def test_a_thin_onion_is_refused_with_its_key_path_and_leaves_nothing(fresh, tmp_path):
    from raymarch_core.engines.mesh import MeshError

    path = write(tmp_path, '[[objects]]\ntype = "onion"\nthickness = 1e-9\n' + sphere(0.0, 0.7))
    before = (len(bpy.data.objects), len(bpy.data.meshes), len(bpy.data.materials))
    with pytest.raises(MeshError, match=r"objects\[0\]: its thickness makes a wall 2e-09 thick, thinner than"):
        build.import_scene(path, fresh, options=build.Options())
    assert (len(bpy.data.objects), len(bpy.data.meshes), len(bpy.data.materials)) == before


@pytest.mark.parametrize("booleans", ["MANIFOLD3D", "EXACT"])
def test_nested_repeats_past_the_copies_are_refused_before_any_mesh_and_leave_nothing(fresh, tmp_path, booleans):
    """The deepest repeat past limits.MESH_COPIES is named at once (mesh.check_tree), in both build
    modes, before the meshes below it are built."""
    import time

    from raymarch_core.engines.mesh import MeshError

    node = '{type = "sphere", center = [0.0, 0.0, 0.0], radius = 0.3}'
    for _ in range(5):
        node = f'{{type = "repeat", period = [1.0, 0.0, 1.0], limit = [2, 0, 2], children = [{node}]}}'
    path = tmp_path / "nested.toml"
    path.write_text(HEAD.replace("format = 1\n", f"format = 1\nobjects = [{node}]\n"))
    before = (len(bpy.data.objects), len(bpy.data.meshes), len(bpy.data.materials), len(bpy.data.collections))
    started = time.monotonic()
    with pytest.raises(MeshError, match=r"objects\[0\]\.children\[0\]\.children\[0\]: a repeat would "
                                        r"need 15,625 copies"):
        build.import_scene(path, fresh, options=build.Options(booleans=booleans))
    assert time.monotonic() - started < 10
    assert (len(bpy.data.objects), len(bpy.data.meshes), len(bpy.data.materials),
            len(bpy.data.collections)) == before


def test_an_elongate_far_past_its_child_is_refused_with_its_key_path(fresh, tmp_path):
    """h = 1e6 around a sphere 0.8 across: manifold3d's level set crashed the process (SIGSEGV)."""
    from raymarch_core.engines.mesh import MeshError

    path = write(tmp_path, '[[objects]]\ntype = "elongate"\nh = [1e6, 1e6, 1e6]\n' + sphere(0.0, 0.4))
    with pytest.raises(MeshError, match=r"objects\[0\]: its h stretches a child 0.8 across"):
        build.import_scene(path, fresh, options=build.Options())

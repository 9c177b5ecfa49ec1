"""The third mirror without Blender: manifold3d meshes against the marcher, and the add-on's shape."""

from __future__ import annotations

import ast
import math
import sys
import tomllib

import pytest
from conftest import ROOT, SCENES

from raymarch_core.cli import main
from raymarch_core.csg import Operator
from raymarch_core.nodes import NODE_TYPES
from raymarch_core.render import render
from raymarch_core.scene import load_scene

ADDON = ROOT / "blender_addon"


def csg_scenes():
    """The lesson and stress scenes with CSG.  (The gallery's twisted, bent and hollow shapes are
    level-set meshes of hundreds of thousands of triangles, whose ray casts take minutes here:
    tests/test_gallery.py builds them, and the registry walk checks their vertices; lesson 6's
    are checked here, smaller.)"""
    return [p for p in sorted(SCENES.rglob("*.toml"))
            if p.parent.name != "gallery" and any(isinstance(n, Operator) for n in load_scene(p).nodes())]


@pytest.mark.parametrize("path", csg_scenes(), ids=lambda p: f"{p.parent.name}/{p.stem}")
def test_mesh_silhouette_matches_the_marched_hit_mask(path):
    manifold3d = pytest.importorskip("manifold3d")
    from raymarch_core.checks.meshcheck import compare_mesh, mesh_depth
    from raymarch_core.engines.mesh import DEFAULT_TOLERANCE, build_scene
    from raymarch_core.operators import Onion, Round, Turn

    scene = load_scene(path)
    # lesson 6's twist, round and onion are level-set meshes of about 10^5 triangles, and a ray
    # cast is linear in them: fewer rays, a coarser mesh (the depth bound below still holds)
    level_sets = any(isinstance(n, Turn | Round | Onion) for n in scene.nodes())
    (width, height), tolerance = ((32, 24), 1e-3) if level_sets else ((160, 120), DEFAULT_TOLERANCE)
    scene = scene.with_render(width=width, height=height)
    result, _ = compare_mesh(render(scene), mesh_depth(scene, build_scene(scene, manifold3d, tolerance)),
                             scene.render.max_steps)
    assert result.iou_resolved >= 0.99, result.report()
    scale = math.dist(scene.camera.position, scene.camera.target)
    assert result.depth_mean < 2e-3 * scale, result.report()


def test_every_node_type_has_a_mesh_face():
    for name, cls in NODE_TYPES.items():
        assert callable(getattr(cls, "mesh", None)), name
        if issubclass(cls, Operator):
            assert "mesh_pair" in cls.__dict__, name


def test_the_addon_imports_no_numpy():
    allowed = {"bpy", "bmesh", "mathutils", "bpy_extras", "manifold3d", "raymarch_core", "blender_addon"}
    for path in ADDON.glob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            names = []
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0:
                names = [node.module]
            for name in names:
                top = name.split(".")[0]
                assert top in allowed or top in sys.stdlib_module_names, f"{path.name} imports {name}"
                assert top != "numpy"


def test_manifest_fields_and_wheels():
    manifest = tomllib.loads((ADDON / "blender_manifest.toml").read_text())
    assert manifest["schema_version"] == "1.0.0"
    assert tuple(int(v) for v in manifest["blender_version_min"].split(".")[:2]) >= (4, 2)
    assert manifest["type"] == "add-on" and manifest["id"].isidentifier()
    for wheel in manifest["wheels"]:
        assert wheel.startswith("./wheels/manifold3d-") and "cp311" in wheel and wheel.endswith(".whl")
    assert "website" not in manifest, "no website field until the project has a public page"


def test_make_extension_needs_only_the_blender_environment():
    """Every recipe `make extension` would run, made or not: no main venv, no test set-up."""
    import subprocess

    plan = subprocess.run(["make", "--dry-run", "--always-make", "extension"], cwd=ROOT, capture_output=True,
                          text=True, check=True).stdout
    assert "tools/build_extension.py" in plan and ".venv-blender/bin/python tools/build_extension.py" in plan
    assert ".venv/bin" not in plan and "-e \".[images" not in plan
    installs = [line for line in plan.splitlines() if "install-system.sh" in line]
    assert installs and all(line.rstrip().endswith("--base") for line in installs), installs


def test_build_step_produces_the_extension_zip(tmp_path):
    import subprocess
    import zipfile

    subprocess.run([sys.executable, str(ROOT / "tools" / "build_extension.py"), "-o", str(tmp_path)], check=True)
    archive = next(tmp_path.glob("*.zip"))
    names = set(zipfile.ZipFile(archive).namelist())
    manifest = tomllib.loads(zipfile.ZipFile(archive).read("blender_manifest.toml").decode())
    assert "blender_manifest.toml" in names and "__init__.py" in names
    assert {w.removeprefix("./") for w in manifest["wheels"]} <= names
    assert {"raymarch_core/scene.py", "raymarch_core/sdf.py", "raymarch_core/engines/mesh.py"} <= names
    assert {"build.py", "marcher.py", "job.py"} <= names and "headless.py" not in names
    assert not any("__pycache__" in n for n in names)


def test_compare_against_mesh_reports_iou_and_depth(tmp_path, capsys):
    pytest.importorskip("manifold3d")
    code = main(["compare", str(SCENES / "lesson5" / "sphere_union_cube.toml"), "--against", "mesh", "--size",
                 "48x36", "-o", str(tmp_path)])
    out = capsys.readouterr().out
    assert code == 0, out
    assert "silhouette IoU" in out and "|t_mesh - Z|" in out
    assert (tmp_path / "side_by_side.png").exists()


def test_blender_command_without_its_environment_says_how_to_make_it(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("RAYMARCH_BLENDER_PYTHON", str(tmp_path / "no-python"))
    code = main(["blender", str(SCENES / "lesson1" / "sphere_mask.toml"), "-o", str(tmp_path / "a.blend")])
    assert code == 3
    assert "make blender-env" in capsys.readouterr().err
    assert not (tmp_path / "a.blend").exists()


def test_blender_command_refuses_a_bad_scene_first(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text("format = 1\n")
    assert main(["blender", str(bad), "-o", str(tmp_path / "a.blend")]) == 2
    assert "camera" in capsys.readouterr().err


def test_a_failed_manifold_names_the_node():
    manifold3d = pytest.importorskip("manifold3d")
    import dataclasses

    import numpy as np

    from raymarch_core.csg import Union
    from raymarch_core.engines.mesh import MeshError, build_scene
    from raymarch_core.scene import Scene
    from raymarch_core.sdf import Sphere

    @dataclasses.dataclass(frozen=True, kw_only=True)
    class OpenSphere(Sphere):
        """A sphere whose mesh face returns a single triangle: not a closed solid."""

        def mesh(self, ctx, children=()):
            verts = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], dtype=np.float32)
            return ctx.m3d.Manifold(ctx.m3d.Mesh(verts, np.array([[0, 1, 2]], dtype=np.uint32)))

    camera = load_scene(SCENES / "lesson1" / "sphere_mask.toml").camera
    node = Union(children=(Sphere(center=(0.0, 0.0, 0.0), radius=1.0),
                           OpenSphere(center=(0.0, 0.0, 0.0), radius=1.0)))
    with pytest.raises(MeshError, match=r"scene.toml: objects\[0\]\.children\[1\]: manifold3d could not build "
                                        r"this sphere: NotManifold"):
        build_scene(Scene(camera, objects=(node,), source="scene.toml"), manifold3d)


@pytest.mark.parametrize("stop_after", [1, 3, 6])
def test_a_progress_hook_stops_a_pure_python_level_set_from_inside_manifold3ds_callback(stop_after):
    """Raising out of Manifold.level_set's callback is safe: the exception comes back out, and
    the next level set builds as if nothing happened (stop_after 1: between objects)."""
    manifold3d = pytest.importorskip("manifold3d")
    from raymarch_core.engines.mesh import Cancelled, build_scene

    scene = load_scene(SCENES / "lesson5" / "smooth_blend.toml")
    seen = []

    def hook(done: float, what: str) -> bool:
        seen.append((done, what))
        return len(seen) >= stop_after

    with pytest.raises(Cancelled, match=r"smooth_blend.toml: objects\[0\]: stopped"):
        build_scene(scene, manifold3d, 4e-3, batch=False, progress=hook)
    assert len(seen) == stop_after and all(0.0 <= d < 0.5 for d, _ in seen)  # within objects[0], of two
    reports = []
    solids = build_scene(scene, manifold3d, 4e-3, batch=False, progress=lambda d, w: reports.append(d) and False)
    assert len(solids) == 2 and solids[0].num_tri() > 1000 and solids[0].status() == manifold3d.Error.NoError
    assert reports == sorted(reports) and reports[-1] == 1.0 and len(reports) > 10

"""Importing into a user's real file, as Blender's own importers do (glTF, OBJ): nothing of the
user's changes unless an option says so, no traceback, no debris on re-import, every file of a
multi-file import tried, the light-by-light render inside Blender, and progress with a stop."""

from __future__ import annotations

import subprocess
import sys
import warnings
from pathlib import Path

import bpy
import pytest
from conftest import ROOT, scene_of

import blender_addon
from blender_addon import build, headless, marcher
from blender_addon.job import Job
from raymarch_core.scene import load_scene

SCENES = ROOT / "scenes"
HEAD = 'format = 1\n[camera]\nposition = [0.0, 0.0, 5.0]\ntarget = [0.0, 0.0, 0.0]\n[render]\nwidth = 32\nheight = 24\n'
TWO_CSG = ('[[objects]]\ntype = "difference"\n[[objects.children]]\ntype = "sphere"\ncenter = [-1.0, 0.0, 0.0]\n'
           'radius = 0.8\n[[objects.children]]\ntype = "box"\ncenter = [-1.0, 0.5, 0.0]\nhalf_size = [0.5, 0.5, 0.5]\n'
           '[[objects]]\ntype = "union"\n[[objects.children]]\ntype = "sphere"\ncenter = [1.0, 0.0, 0.0]\n'
           'radius = 0.5\n[[objects.children]]\ntype = "box"\ncenter = [1.0, -0.5, 0.0]\nhalf_size = [0.3, 0.3, 0.3]\n')
ALL_OFF = {"into": "CURRENT", "set_engine": False, "set_light_paths": False, "set_resolution": False,
           "set_world": False, "set_colour_management": False, "set_camera": False}
STORES = ("objects", "meshes", "materials", "worlds", "collections", "scenes", "images", "cameras", "lights")


def write(tmp_path: Path, body: str, name: str = "scene.toml") -> Path:
    path = tmp_path / name
    path.write_text(HEAD + body)
    return path


def counts() -> dict[str, int]:
    return {store: len(getattr(bpy.data, store)) for store in STORES}


def rna(struct, depth: int = 3, seen: frozenset = frozenset()) -> dict[str, object]:
    """Every property of a Blender struct, by path: values, and structs it owns (not other IDs) within depth."""
    values: dict[str, object] = {}
    for prop in struct.bl_rna.properties:
        key = prop.identifier
        if key == "rna_type" or (prop.is_readonly and prop.type != "POINTER"):  # derived, not a setting
            continue
        try:
            with warnings.catch_warnings():  # reading a deprecated setting (World.use_nodes) is still reading it
                warnings.simplefilter("ignore", DeprecationWarning)
                value = getattr(struct, key)
        except (AttributeError, RuntimeError):
            continue
        if prop.type == "POINTER":
            if value is None or isinstance(value, bpy.types.ID):
                values[key] = None if value is None else value.name
            elif depth > 0 and value.as_pointer() not in seen:
                for inner, v in rna(value, depth - 1, seen | {struct.as_pointer()}).items():
                    values[f"{key}.{inner}"] = v
        elif prop.type == "COLLECTION":
            values[key] = len(value)
        else:
            values[key] = tuple(value) if getattr(prop, "is_array", False) else value
    return values


def settings(bl_scene) -> dict[str, object]:
    """What the issue names: every property of scene.render, scene.cycles, scene.view_settings and scene.world."""
    out = {"camera": None if bl_scene.camera is None else bl_scene.camera.name}
    for name in ("render", "cycles", "view_settings", "display_settings", "world"):
        struct = getattr(bl_scene, name)
        out.update({f"{name}.{k}": v for k, v in (rna(struct).items() if struct is not None else [("", None)])})
    return out


def changed(before: dict, after: dict) -> dict:
    return {k: (before.get(k), after.get(k)) for k in before.keys() | after.keys() if before.get(k) != after.get(k)}


@pytest.fixture
def startup():
    """Blender's default startup file: the Cube, the Light and the Camera, EEVEE, AgX, a World."""
    bpy.ops.wm.read_factory_settings(use_empty=False)
    bl_scene = bpy.context.scene
    assert {o.name for o in bl_scene.objects} == {"Cube", "Light", "Camera"}
    return bl_scene


def test_with_every_option_off_not_one_render_cycles_view_or_world_setting_changes(startup):
    before = settings(startup)
    assert len(before) > 300  # the diff sees the whole of them
    options = build.Options(**ALL_OFF)
    collection = build.import_scene(SCENES / "lesson3" / "soft_shadows.toml", startup, options=options)
    assert scene_of(collection) == startup and options.scene == startup
    assert changed(before, settings(startup)) == {}
    # the engine is the user's, so one warning says the look wants Cycles; one more names the Cube and Light
    assert sum("built for Cycles" in w for w in options.warnings) == 1
    assert any("Cube" in w and "Light" in w for w in options.warnings)


def test_each_option_changes_only_what_it_names(startup):
    before = settings(startup)
    build.import_scene(SCENES / "lesson3" / "soft_shadows.toml", startup,
                       options=build.Options(**{**ALL_OFF, "set_engine": True}))
    assert changed(before, settings(startup)) == {"render.engine": (before["render.engine"], "CYCLES")}
    before = settings(startup)
    build.import_scene(SCENES / "lesson3" / "soft_shadows.toml", startup,
                       options=build.Options(**{**ALL_OFF, "set_light_paths": True}))
    assert {k.split(".")[0] for k in changed(before, settings(startup))} == {"cycles"}
    assert startup.cycles.diffuse_bounces == 0 and startup.cycles.filter_width == pytest.approx(0.01)


def test_the_match_look_goes_into_a_scene_of_its_own_and_selects_what_it_made(startup):
    mine = settings(startup)
    cube = bpy.data.objects["Cube"]
    cube_matrix = [tuple(row) for row in cube.matrix_world]
    options = build.Options()
    collection = build.import_scene(SCENES / "lesson5" / "sphere_difference_cube.toml", startup, options=options)
    into = options.scene
    assert into != startup and scene_of(collection) == into and bpy.context.scene == into
    assert {o.name for o in into.objects} == {o.name for o in collection.objects}  # no Cube, no Light
    assert changed(mine, settings(startup)) == {} and [tuple(row) for row in cube.matrix_world] == cube_matrix
    assert into.render.engine == "CYCLES" and into.camera.name == "camera" and into.world.name == "raymarch world"
    layer = into.view_layers[0]
    assert {o.name for o in layer.objects if o.select_get(view_layer=layer)} == {o.name for o in collection.objects}
    assert layer.objects.active.name == "0_difference"
    assert not options.warnings


def test_importing_into_the_current_scene_warns_once_of_the_objects_that_change_the_match(startup):
    options = build.Options(into="CURRENT")
    collection = build.import_scene(SCENES / "lesson3" / "shadows.toml", startup, options=options)
    warned = [w for w in options.warnings if "render with the import" in w]
    assert len(warned) == 1 and "Cube" in warned[0] and "Light" in warned[0] and "Camera" not in warned[0]
    selected = {o.name for o in bpy.context.view_layer.objects if o.select_get()}
    assert selected == {o.name for o in collection.objects} and bpy.context.view_layer.objects.active.type == "MESH"


def test_eight_imports_leave_one_world_stable_names_and_only_the_materials_used(startup):
    path = SCENES / "lesson2" / "primitives.toml"
    users_world = startup.world
    names, kinds = None, None
    for _ in range(4):
        build.import_scene(path, startup)  # its own scene, rebuilt each time
        build.import_scene(path, startup, options=build.Options(into="CURRENT"))  # and into the user's
        now = sorted(o.name for o in bpy.data.objects)
        assert names in (None, now), "object names do not flip between imports"
        names = now
        kinds = counts() if kinds is None else kinds
        assert counts() == kinds
    assert len(bpy.data.worlds) == 3  # the user's World, its scene's import world and the new scene's
    assert users_world.name in bpy.data.worlds and users_world.use_fake_user  # kept when saved
    assert len([s for s in bpy.data.scenes if s.get(build.SOURCE)]) == 1
    ours = [m for m in bpy.data.materials if m.get("raymarch_key")]
    assert ours and [m.name for m in ours if m.users == 0] == [], "only the materials used, none left behind"


def test_an_unused_default_material_is_not_made(fresh, tmp_path):
    path = write(tmp_path, '[materials.red]\ncolor = [1.0, 0.0, 0.0]\n[[objects]]\ntype = "sphere"\n'
                           'center = [0.0, 0.0, 0.0]\nradius = 1.0\nmaterial = "red"\n')
    build.import_scene(path, fresh)
    assert [m.name for m in bpy.data.materials] == ["red"]


@pytest.mark.parametrize("booleans", ["MANIFOLD3D", "MANIFOLD", "EXACT"])
def test_a_failure_in_a_later_object_leaves_no_traceback_and_the_file_as_it_was(startup, tmp_path, monkeypatch,
                                                                                  booleans):
    """The Boolean step deletes its operands: the clean-up must not touch them again."""
    path = write(tmp_path, TWO_CSG)
    calls = []
    real = build.assign_materials

    def second_fails(obj, *args):
        calls.append(obj.name)
        if len(calls) == 2:
            raise ValueError("a Blender refusal")
        return real(obj, *args)

    monkeypatch.setattr(build, "assign_materials", second_fails)
    before, mine = counts(), settings(startup)
    for into in ("NEW", "CURRENT"):
        with pytest.raises(build.BuildError, match=r"scene.toml: the build failed: ValueError: a Blender refusal"):
            build.import_scene(path, startup, options=build.Options(booleans=booleans, into=into))
        assert counts() == before and changed(mine, settings(startup)) == {}
        calls.clear()
    blender_addon.register()
    try:
        with pytest.raises(RuntimeError) as refused:
            bpy.ops.import_scene.raymarch(filepath=str(path), booleans=booleans)
        assert "a Blender refusal" in str(refused.value) and "Traceback" not in str(refused.value)
        assert counts() == before
    finally:
        blender_addon.unregister()


def test_a_multi_file_import_builds_every_file_it_can_and_ends_with_one_summary(fresh, tmp_path):
    sphere = '[[objects]]\ntype = "sphere"\ncenter = [0.0, 0.0, 0.0]\nradius = 1.0\n'
    write(tmp_path, sphere, "a_good.toml")
    write(tmp_path, '[[objects]]\ntype = "sphere"\nradius = 1.0\n', "b_bad.toml")
    write(tmp_path, sphere.replace("radius = 1.0", "radius = -1.0"), "c_bad.toml")
    write(tmp_path, sphere, "d_good.toml")
    blender_addon.register()
    try:
        with pytest.raises(RuntimeError) as failed:
            bpy.ops.import_scene.raymarch(directory=str(tmp_path), files=[{"name": n} for n in (
                "a_good.toml", "b_bad.toml", "c_bad.toml", "d_good.toml")])
    finally:
        blender_addon.unregister()
    message = str(failed.value)
    assert r"b_bad.toml: objects[0].center" in message and "c_bad.toml: objects[0].radius" in message
    assert "Imported 2 of 4 scene files; 2 failed: b_bad.toml, c_bad.toml" in message
    sources = {Path(c[build.SOURCE]).name for c in bpy.data.collections if c.get(build.SOURCE)}
    assert sources == {"a_good.toml", "d_good.toml"}


def test_render_as_the_marcher_equals_the_commands_png_on_the_two_light_scene(fresh, tmp_path):
    path = SCENES / "lesson3" / "soft_shadows.toml"
    sc = load_scene(path)
    assert len(sc.lights) == 2
    command = tmp_path / "command.png"
    result = subprocess.run([sys.executable, "-m", "blender_addon.headless", str(path), "-o", str(tmp_path / "c.blend"),
                             "--render", str(command), "--size", "40x30", "--samples", "4"], cwd=ROOT,
                            capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    bpy.ops.wm.read_factory_settings(use_empty=True)
    options = build.Options(into="CURRENT")
    build.import_scene(path, bpy.context.scene, options=options)
    headless.render_settings(options.scene, sc, "CYCLES", 4, (40, 30))
    options.scene.render.engine = "BLENDER_EEVEE_NEXT" if "BLENDER_EEVEE_NEXT" in engines() else "BLENDER_EEVEE"
    blender_addon.register()
    try:
        assert bpy.ops.render.raymarch_as_marcher() == {"FINISHED"}
    finally:
        blender_addon.unregister()
    assert options.scene.render.engine != "CYCLES"  # put back as it was
    assert all(not o.hide_render for o in options.scene.objects if o.type == "LIGHT")
    image = bpy.data.images[marcher.IMAGE]
    assert tuple(image.size) == (40, 30) and image.is_float
    mine = tmp_path / "operator.png"
    marcher.save_png(image, str(mine), options.scene)
    theirs, ours = (list(bpy.data.images.load(str(p)).pixels) for p in (command, mine))
    assert len(ours) == 40 * 30 * 4 and ours == theirs
    assert len({tuple(ours[k:k + 3]) for k in range(0, len(ours), 4)}) > 50  # a picture, not a flat colour


def engines() -> set[str]:
    return {e.identifier for e in bpy.types.RenderSettings.bl_rna.properties["engine"].enum_items}


LEVEL_SET = SCENES / "lesson5" / "smooth_blend.toml"


def test_the_progress_hook_is_called_inside_the_level_sets_and_ends_at_one(fresh):
    reports = []
    build.import_scene(LEVEL_SET, fresh, options=build.Options(tolerance=4e-3),
                       progress=lambda done, what: reports.append((done, what)) and False)
    fractions = [done for done, _ in reports]
    assert fractions == sorted(fractions) and fractions[-1] == pytest.approx(1.0)
    inside = [done for done, what in reports if "objects[0]" in what and 0.0 < done < build.PREPARED_SHARE]
    assert len(inside) >= 10, "the level set reports as it samples, not only between objects"


@pytest.mark.parametrize("stop_at", [0.3, 0.95], ids=["inside-a-level-set", "while-placing"])
def test_a_hook_that_asks_to_stop_leaves_the_file_as_it_was(startup, stop_at):
    before, mine = counts(), settings(startup)
    seen = []

    def hook(done, what):
        seen.append(done)
        return done >= stop_at

    with pytest.raises(build.Cancelled):
        build.import_scene(LEVEL_SET, startup, options=build.Options(tolerance=4e-3), progress=hook)
    assert seen[-1] >= stop_at and seen[-1] < 1.0
    assert counts() == before and changed(mine, settings(startup)) == {}
    assert bpy.context.scene == startup


def test_the_worker_thread_stops_mid_level_set_when_cancelled_and_the_next_import_works(fresh):
    job = Job(lambda hook: build.prepare(LEVEL_SET, build.Options(tolerance=2e-3), hook), str(LEVEL_SET)).start()
    while job.fraction < 0.05 and not job.finished():
        job.wait(0.05)
    job.cancel()
    assert job.wait(60)
    assert isinstance(job.error, build.Cancelled) and job.result is None and 0.0 < job.fraction < 1.0
    assert counts()["objects"] == 0  # prepare makes nothing in Blender
    done = Job(lambda hook: build.prepare(LEVEL_SET, build.Options(tolerance=1e-2), hook)).start()
    assert done.wait(120) and done.error is None
    collection = build.place(done.result, fresh, build.Options(tolerance=1e-2))
    assert len([o for o in collection.objects if o.type == "MESH"]) == len(load_scene(LEVEL_SET).objects)

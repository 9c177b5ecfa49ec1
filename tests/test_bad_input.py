"""Bad input gets one clear message naming the file and key path, exit code 2, nothing written."""

from __future__ import annotations

import pytest
from conftest import MINIMAL

from raymarch_core.cli import main
from raymarch_core.scene import load_scene
from raymarch_core.schema import SceneError

SPHERE = '[[objects]]\ntype = "sphere"\ncenter = [0.0, 0.0, 0.0]\n'
HEAD = 'format = 1\n[camera]\nposition = [0.0, 0.0, 5.0]\ntarget = [0.0, 0.0, 0.0]\n'

# (scene text, key path in the message, words of what was expected)
BAD = [
    ("format = 1\n[camera\nposition = 1", "", "valid TOML"),
    (HEAD.replace("format = 1\n", ""), "format", "required"),
    (HEAD.replace("format = 1", "format = 2"), "format", "1"),
    ("format = 1\n", "camera", "required"),
    (HEAD.replace("position = [0.0, 0.0, 5.0]\n", ""), "camera.position", "required"),
    (HEAD + SPHERE, "objects[0].radius", "required"),
    (HEAD + '[[objects]]\ncenter = [0.0, 0.0, 0.0]\n', "objects[0].type", "required"),
    (HEAD + "colour = 1\n", "camera.colour", "unknown key"),
    (HEAD + "[render]\nshadow = \"soft\"\n", "render.shadow", "unknown key"),
    (HEAD + SPHERE + "radius = 1.0\nradiuss = 2.0\n", "objects[0].radiuss", "unknown key"),
    (HEAD + '[[objects]]\ntype = "pyramid"\n', "objects[0].type", "one of sphere, box, plane, torus"),
    (HEAD + SPHERE + 'radius = "big"\n', "objects[0].radius", "a number"),
    (HEAD + SPHERE.replace("[0.0, 0.0, 0.0]", "[0.0, 0.0]") + "radius = 1.0\n", "objects[0].center",
     "an array of 3 numbers"),
    (HEAD + "[render]\nwidth = 1.5\n", "render.width", "an integer"),
    (HEAD + "[render]\nrelative_epsilon = 1\n", "render.relative_epsilon", "true or false"),
    (HEAD + SPHERE + "radius = inf\n", "objects[0].radius", "a finite number"),
    (HEAD + SPHERE + "radius = nan\n", "objects[0].radius", "a finite number"),
    (HEAD + SPHERE.replace("[0.0, 0.0, 0.0]", "[0.0, -inf, 0.0]") + "radius = 1.0\n", "objects[0].center[1]",
     "a finite number"),
    (HEAD + SPHERE + "radius = 0.0\n", "objects[0].radius", "a positive number"),
    (HEAD + SPHERE + "radius = -1.0\n", "objects[0].radius", "a positive number"),
    (HEAD + '[[objects]]\ntype = "box"\ncenter = [0.0, 0.0, 0.0]\nhalf_size = [1.0, 0.0, 1.0]\n',
     "objects[0].half_size[1]", "a positive number"),
    (HEAD + SPHERE + "radius = 1.0\nscale = 0.0\n", "objects[0].scale", "a positive number"),
    (HEAD + "fov = 0.0\n", "camera.fov", "a positive number"),
    (HEAD + "fov = 180.0\n", "camera.fov", "below 180"),
    (HEAD + SPHERE + 'radius = 1.0\nmaterial = "gold"\n', "objects[0].material", "a material defined"),
    (HEAD + '[[objects]]\ntype = "union"\n[[objects.children]]\ntype = "sphere"\ncenter = [0.0, 0.0, 0.0]\n'
     'radius = 1.0\n[[objects.children]]\ntype = "box"\ncenter = [0.0, 0.0, 0.0]\nhalf_size = [1.0, 1.0, -1.0]\n',
     "objects[0].children[1].half_size[2]", "a positive number"),
    (HEAD + '[[objects]]\ntype = "union"\n[[objects.children]]\ntype = "sphere"\ncenter = [0.0, 0.0, 0.0]\n'
     'radius = 1.0\n', "objects[0].children", "at least two"),
    (HEAD + SPHERE + "radius = 1.0\nchildren = []\n", "objects[0].children", "it takes none"),
    (HEAD + '[[lights]]\ntype = "point"\n', "lights[0].position", "required for a point light"),
    (HEAD + '[[lights]]\ntype = "directional"\ndirection = [0.0, 0.0, 0.0]\n', "lights[0].direction",
     "a non-zero vector"),
    (HEAD + '[materials.red]\ncolor = [1.5, 0.0, 0.0]\n', "materials.red.color[0]", "[0, 1]"),
    (HEAD + '[render]\nshading = "toon"\n', "render.shading", '"lit"'),
    (HEAD.replace("target = [0.0, 0.0, 0.0]", "target = [0.0, 0.0, 5.0]"), "camera.target", "different"),
]


@pytest.mark.parametrize("text,path,expected", BAD, ids=[b[1] or "toml" for b in BAD])
def test_loader_names_file_key_path_and_expectation(scene_file, text, path, expected):
    scene = scene_file(text)
    with pytest.raises(SceneError) as caught:
        load_scene(scene)
    message = str(caught.value)
    assert message.startswith(f"{scene}: ")
    assert f": {path}: " in message if path else "(top level)" in message
    assert expected in message
    assert "\n" not in message


@pytest.mark.parametrize("text,path,expected", BAD[::4], ids=[b[1] or "toml" for b in BAD[::4]])
def test_render_refuses_bad_scene_with_exit_2_and_writes_nothing(scene_file, tmp_path, capsys, text, path,
                                                                 expected):
    scene = scene_file(text)
    out = tmp_path / "out.png"
    assert main(["render", str(scene), "-o", str(out), "--workers", "1"]) == 2
    err = capsys.readouterr().err
    assert str(scene) in err and path in err
    assert not out.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["scene.toml"]


def test_check_refuses_bad_scene(scene_file, capsys):
    assert main(["check", str(scene_file(BAD[5][0]))]) == 2
    assert "objects[0].radius" in capsys.readouterr().err


def test_missing_scene_file(tmp_path, capsys):
    assert main(["check", str(tmp_path / "nope.toml")]) == 2
    assert "nope.toml" in capsys.readouterr().err


@pytest.mark.parametrize("output,words", [
    ("missing/dir/out.png", "does not exist"),
    ("out.jpg", ".png or .exr"),
    ("out", ".png or .exr"),
])
def test_bad_output_path_exit_2_nothing_written(scene_file, tmp_path, capsys, output, words):
    scene = scene_file(MINIMAL)
    assert main(["render", str(scene), "-o", str(tmp_path / output), "--workers", "1"]) == 2
    assert words in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.rglob("*")) == ["scene.toml"]


@pytest.mark.parametrize("setting,words", [
    ("render.colour=1", "render.colour"),
    ("objects.radius=2", "objects.radius"),
    ("render.max_steps", "KEY=VALUE"),
    ("render.max_steps=0", "an integer >= 1"),
    ("render.shading=toon", "render.shading"),
])
def test_bad_set_exit_2_nothing_written(scene_file, tmp_path, capsys, setting, words):
    scene = scene_file(MINIMAL)
    out = tmp_path / "out.png"
    assert main(["render", str(scene), "-o", str(out), "--set", setting]) == 2
    assert words in capsys.readouterr().err
    assert not out.exists()


def test_bad_size(scene_file, tmp_path, capsys):
    assert main(["render", str(scene_file()), "-o", str(tmp_path / "a.png"), "--size", "64by48"]) == 2
    assert "WIDTHxHEIGHT" in capsys.readouterr().err

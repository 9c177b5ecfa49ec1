"""The reference renderer: shading, shadows, mirrors, what it leaves out, and its output files."""

from __future__ import annotations

import math
import os
import signal
import subprocess
import sys
import time

import pytest
from conftest import ROOT, SCENES

import raymarch_core.render as render_module
from raymarch_core.cli import main
from raymarch_core.image import read_image, srgb_decode, srgb_encode
from raymarch_core.light import estimate_normal
from raymarch_core.render import CHANNELS, render
from raymarch_core.scene import load_scene, loads_scene

FLOOR = """
format = 1
[camera]
position = [0.0, 2.0, 4.0]
target = [0.0, 1.5, 0.0]
[render]
width = 24
height = 18
shading = "{shading}"
shadows = "{shadows}"
max_bounces = {bounces}
background = [0.2, 0.4, 0.6]
[[lights]]
type = "directional"
direction = [0.0, -1.0, 0.0]
[materials.floor]
reflectivity = {reflectivity}
[[objects]]
type = "plane"
normal = [0.0, 1.0, 0.0]
offset = 0.0
material = "floor"
{extra}
"""

BALL = """
[[objects]]
type = "sphere"
center = [0.0, 1.0, 0.0]
radius = 0.5
"""


def floor_scene(shading="lit", shadows="hard", bounces=0, reflectivity=0.0, extra=""):
    return loads_scene(FLOOR.format(shading=shading, shadows=shadows, bounces=bounces,
                                    reflectivity=reflectivity, extra=extra))


def floor_pixels(frame):
    return [frame.pixel(i, j) for j in range(frame.height) for i in range(frame.width)
            if frame.pixel(i, j)[3] == 1.0]


def test_lit_floor_has_no_shadow_acne():
    """Light straight down on a plane: ambient 0.1 * 0.8 + 0.9 * 0.8 * (n . l = 1) = 0.8 everywhere."""
    frame = render(floor_scene(), workers=1)
    floor = floor_pixels(frame)
    assert len(floor) > 100
    for r, g, b, *_ in floor:
        assert (r, g, b) == pytest.approx((0.8, 0.8, 0.8), abs=1e-9)


@pytest.mark.parametrize("shadows", ["hard", "soft"])
def test_ball_casts_a_shadow_straight_down(shadows):
    scene = floor_scene(shadows=shadows, extra=BALL)
    frame = render(scene, workers=1)
    below = [p for p in floor_pixels(frame) if p[0] < 0.09]
    assert below, "some floor pixels lie in the ball's shadow"
    assert min(p[0] for p in floor_pixels(frame)) == pytest.approx(0.08, abs=1e-9)  # ambient only
    if shadows == "soft":
        assert any(0.1 < p[0] < 0.79 for p in floor_pixels(frame)), "a penumbra"


def test_mirror_floor_reflects_the_background():
    """rho = 0.5: colour = 0.5 * 0.8 + 0.5 * background."""
    frame = render(floor_scene(bounces=1, reflectivity=0.5), workers=1)
    for r, g, b, *_ in floor_pixels(frame):
        assert (r, g, b) == pytest.approx((0.5, 0.6, 0.7), abs=1e-9)


def test_no_bounces_left_shades_the_mirror_locally():
    frame = render(floor_scene(bounces=0, reflectivity=0.5), workers=1)
    for r, g, b, *_ in floor_pixels(frame):
        assert (r, g, b) == pytest.approx((0.8, 0.8, 0.8), abs=1e-9)


def test_mirror_shows_the_ball_under_it():
    plain = render(floor_scene(bounces=1, reflectivity=0.5), workers=1)
    with_ball = render(floor_scene(bounces=1, reflectivity=0.5, extra=BALL), workers=1)
    changed = [k for k in range(0, len(plain.data), 6) if plain.data[k] != with_ball.data[k]]
    assert changed


def count_sdf_calls(monkeypatch):
    calls = [0]
    original = render_module.compile_distance

    def counting(node):
        f = original(node)

        def counted(x, y, z):
            calls[0] += 1
            return f(x, y, z)

        return counted

    monkeypatch.setattr(render_module, "compile_distance", counting)
    return calls


OWN_LOOPS = render_module.Parts(plane_steps=False)
"""The lessons' own loops: one call of the scene's SDF a step (along.py's step calls its pieces)."""


@pytest.mark.parametrize("shading,per_hit", [("mask", 0), ("depth", 0), ("steps", 0), ("flat", 0),
                                             ("normals", 6)])
def test_debug_shadings_do_only_their_own_work(monkeypatch, shading, per_hit):
    calls = count_sdf_calls(monkeypatch)
    frame = render(floor_scene(shading=shading, extra=BALL), parts=OWN_LOOPS)
    steps = sum(frame.channel("steps"))
    hits = sum(frame.channel("A"))
    assert calls[0] == steps + per_hit * hits


def test_lit_without_shadows_marches_no_shadow_rays(monkeypatch):
    calls = count_sdf_calls(monkeypatch)
    frame = render(floor_scene(shadows="none", extra=BALL), parts=OWN_LOOPS)
    assert calls[0] == sum(frame.channel("steps")) + 6 * sum(frame.channel("A"))
    calls[0] = 0
    render(floor_scene(shadows="hard", extra=BALL), parts=OWN_LOOPS)
    assert calls[0] > sum(frame.channel("steps")) + 6 * sum(frame.channel("A"))


def test_lit_scene_without_reflective_material_skips_the_mirror_loop(monkeypatch):
    monkeypatch.setattr(render_module, "follow_mirrors", None)  # would fail if called
    render(floor_scene(bounces=3, extra=BALL), workers=1)
    with pytest.raises(TypeError):
        render(floor_scene(bounces=3, reflectivity=0.5), workers=1)


def test_shading_modes_values():
    for shading in ("mask", "depth", "steps", "normals"):
        frame = render(floor_scene(shading=shading), workers=1)
        top = frame.pixel(12, 0)  # the sky
        bottom = frame.pixel(12, 17)  # the floor
        assert bottom[3] == 1.0 and top[3] == 0.0 and top[4] == math.inf
        if shading == "mask":
            assert bottom[:3] == (1.0, 1.0, 1.0) and top[:3] == (0.2, 0.4, 0.6)
        if shading == "depth":
            focus = math.sqrt(16.25)
            assert bottom[0] == pytest.approx(focus / (focus + bottom[4]))
        if shading == "steps":
            assert top[0] == pytest.approx(top[5] / 256)
        if shading == "normals":
            assert bottom[:3] == pytest.approx((0.5, 1.0, 0.5), abs=1e-9)


def test_zero_gradient_gives_a_finite_normal():
    from raymarch_core.compile import compile_distance
    from raymarch_core.sdf import Sphere

    f = compile_distance(Sphere(center=(0.0, 0.0, 0.0), radius=1.0))
    assert estimate_normal(f, (0.0, 0.0, 0.0), 1e-4, (0.0, 0.0, 1.0)) == (0.0, 0.0, 1.0)


@pytest.mark.parametrize("shading", ["normals", "lit"])
def test_camera_at_the_centre_of_a_sphere_gives_no_nan(shading):
    scene = loads_scene(f"""
format = 1
[camera]
position = [0.0, 0.0, 0.0]
target = [0.0, 0.0, -1.0]
[render]
width = 8
height = 6
shading = "{shading}"
[[lights]]
type = "point"
position = [0.0, 0.0, 0.0]
[[objects]]
type = "sphere"
center = [0.0, 0.0, 0.0]
radius = 1.0
""")
    frame = render(scene, workers=1)
    assert all(math.isfinite(v) for k, v in enumerate(frame.data) if k % 6 != 4)
    assert frame.channel("Z") == [0.0] * 48


def test_every_lesson_scene_renders_finite_pixels(engine):
    from raymarch_core.engines.registry import render as render_with

    for path in sorted(SCENES.glob("lesson*/*.toml")):
        scene = load_scene(path).with_render(width=12, height=9)
        frame = render_with(scene, engine, workers=1)
        for k, v in enumerate(frame.data):
            assert math.isfinite(v) or (k % 6 == 4 and v == math.inf), path


# --- output files ------------------------------------------------------------------

def test_png_bytes_identical_for_one_and_two_workers(tmp_path):
    scene = SCENES / "lesson4" / "mirrors.toml"
    one, two = tmp_path / "one.png", tmp_path / "two.png"
    assert main(["render", str(scene), "-o", str(one), "--size", "48x36", "--workers", "1"]) == 0
    assert main(["render", str(scene), "-o", str(two), "--size", "48x36", "--workers", "2"]) == 0
    assert one.read_bytes() == two.read_bytes()


def test_exr_has_the_format_channels(tmp_path):
    out = tmp_path / "a.exr"
    assert main(["render", str(SCENES / "lesson3" / "shadows.toml"), "-o", str(out), "--size", "32x24"]) == 0
    pixels, channels = read_image(out)
    assert channels[:6] == CHANNELS
    assert pixels.shape == (24, 32, 6)
    a, z, steps = pixels[..., 3], pixels[..., 4], pixels[..., 5]
    assert set(a.flatten()) == {0.0, 1.0}
    assert (z[a == 0] == math.inf).all() and (z[a == 1] > 0).all() and (z[a == 1] < 100).all()
    assert steps.min() >= 1 and (steps == steps.round()).all()


def test_png_is_srgb_encoded(tmp_path):
    import numpy as np

    out = tmp_path / "a.png"
    assert main(["render", str(SCENES / "lesson3" / "shadows.toml"), "-o", str(out), "--size", "32x24"]) == 0
    png, _ = read_image(out)
    frame = render(load_scene(SCENES / "lesson3" / "shadows.toml").with_render(width=32, height=24), workers=1)
    linear = np.array(frame.data).reshape(24, 32, 6)[..., :3]
    assert (png == srgb_encode(linear)).all()
    assert np.abs(srgb_decode(png) - np.clip(linear, 0, 1)).max() < 0.02
    assert srgb_encode(np.array([0.0, 0.0031308, 0.5, 1.0, 2.0])).tolist() == [0, 10, 188, 255, 255]


def test_set_and_size_override_the_scene(tmp_path, capsys):
    out = tmp_path / "n.exr"
    assert main(["render", str(SCENES / "lesson1" / "sphere_mask.toml"), "-o", str(out), "--size", "20x10",
                 "--set", "render.shading=normals", "--set", "render.background=[0.5, 0.5, 0.5]"]) == 0
    pixels, _ = read_image(out)
    assert pixels.shape[:2] == (10, 20)
    assert tuple(pixels[0, 0, :3]) == (0.5, 0.5, 0.5)
    assert pixels[5, 10, 2] > 0.9  # a normal facing the camera is blue
    assert "px/s" in capsys.readouterr().out


def test_progress_bar_and_final_line(tmp_path, capsys):
    out = tmp_path / "p.png"
    assert main(["render", str(SCENES / "lesson1" / "sphere_mask.toml"), "-o", str(out), "--size", "40x30",
                 "--progress", "--workers", "1"]) == 0
    captured = capsys.readouterr()
    assert "[" + "#" * 30 + "] 100%" in captured.err
    assert "40x30 in" in captured.out and "px/s" in captured.out


def test_ctrl_c_stops_cleanly_and_writes_nothing(tmp_path):
    out = tmp_path / "big.png"
    process = subprocess.Popen(
        [sys.executable, "-m", "raymarch_core", "render", str(SCENES / "lesson5" / "smooth_blend.toml"),
         "-o", str(out), "--size", "800x600", "--workers", "2"],
        cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(2.0)
    process.send_signal(signal.SIGINT)
    _, err = process.communicate(timeout=30)
    assert process.returncode == 130, err
    assert "interrupted" in err
    assert os.listdir(tmp_path) == []


def test_default_job_renders_every_lesson_scene(tmp_path, capsys):
    assert main(["lessons", "-o", str(tmp_path), "--size", "16x12"]) == 0
    written = sorted(p.relative_to(tmp_path).as_posix() for p in tmp_path.rglob("*.png"))
    expected = sorted(f"{p.parent.name}/{p.stem}.png" for p in SCENES.glob("lesson*/*.toml"))
    assert written == expected and len(written) >= 5
    table = capsys.readouterr().out
    for name in expected:
        assert name.removesuffix(".png") in table
    seed = sum(1 for name in expected if not name.startswith("lesson6/"))
    assert f"{len(expected)} scenes in " in table and f"the seed's lessons' {seed} in " in table
    assert f"the lessons beyond it {len(expected) - seed} in " in table


def test_console_script_help():
    result = subprocess.run([sys.executable, "-m", "raymarch_core", "--help"], capture_output=True, text=True,
                            cwd=ROOT)
    assert result.returncode == 0
    for command in ("render", "check", "lessons"):
        assert command in result.stdout


def test_check_prints_a_summary(capsys):
    assert main(["check", str(SCENES / "lesson5" / "smooth_blend.toml")]) == 0
    out = capsys.readouterr().out
    assert "valid" in out and "difference x1" in out and "sphere x3" in out and "soft" in out

"""The GLSL fast path, on real moderngl (Mesa llvmpipe through EGL here), against the reference."""

from __future__ import annotations

import math
import os
import re
import subprocess
import sys

import pytest
from conftest import ROOT, SCENES

from raymarch_core.checks.compare import compare_frames
from raymarch_core.cli import main
from raymarch_core.engines.glsl import generate
from raymarch_core.image import read_image
from raymarch_core.render import render
from raymarch_core.scene import load_scene, loads_scene

gl = pytest.importorskip("raymarch_core.engines.gl")
sys.path.insert(0, str(ROOT / "benchmarks"))
from general_shaders import VARIANTS  # noqa: E402 - the benchmarks' baselines


def parity_scenes():
    """Every scene, but the stress cases built to be beyond float32 (see stress.CASES)."""
    from raymarch_core.checks.stress import CASES

    beyond = {f"{c.name}.toml" for c in CASES if not c.float32_parity}
    return [p for p in sorted(SCENES.rglob("*.toml")) if not (p.parent.name == "stress" and p.name in beyond)]


ALL_SCENES = parity_scenes()
SMALL = {"width": 64, "height": 48}


@pytest.fixture(scope="module", autouse=True)
def need_context():
    gl.context()  # fails the module loudly (not a skip) if there is no GL here


@pytest.mark.parametrize("path", ALL_SCENES, ids=lambda p: f"{p.parent.name}/{p.stem}")
@pytest.mark.parametrize("precision", ["single", "double"])
def test_gl_matches_reference_on_every_scene(path, precision):
    scene = load_scene(path).with_render(**SMALL)
    reference = render(scene, workers=1)
    fast = gl.render_gl(scene, precision)
    comparison, _ = compare_frames(reference, fast, precision, scene.render.shading == "steps")
    assert comparison.passed, comparison.report()
    assert comparison.fraction_over <= 0.001
    if precision == "double":
        assert comparison.max_outside_band <= 1e-5


def test_compare_command_prints_figures_and_writes_images(tmp_path, capsys):
    code = main(["compare", str(SCENES / "lesson3" / "shadows.toml"), "--size", "48x36", "-o", str(tmp_path)])
    out = capsys.readouterr().out
    assert code == 0, out
    for words in ("PSNR", "% of pixels over 1/255", "hit in one engine", "|dZ|", "edge band", "faster", "PASS"):
        assert words in out
    for name in ("reference.png", "gl.png", "diff.png"):
        pixels, _ = read_image(tmp_path / name)
        assert pixels.shape == (36, 48, 3)


def test_compare_fails_when_the_engines_disagree(tmp_path, monkeypatch, capsys):
    """Plant a real disagreement: the gl engine gets a scene with a larger sphere."""
    import raymarch_core.cli as cli

    original = gl.time_gl

    def shifted(scene, precision="single", repeats=1):
        bigger = loads_scene(SHIFTED).with_render(width=scene.render.width, height=scene.render.height)
        return original(bigger, precision, repeats)

    monkeypatch.setattr(gl, "time_gl", shifted)
    path = tmp_path / "s.toml"
    path.write_text(SHIFTED.replace("1.1", "1.0"))
    assert cli.main(["compare", str(path), "--size", "32x24", "-o", str(tmp_path / "c")]) == 1
    assert "FAIL" in capsys.readouterr().out


SHIFTED = """
format = 1
[camera]
position = [0.0, 0.0, 5.0]
target = [0.0, 0.0, 0.0]
[render]
shading = "mask"
[[objects]]
type = "sphere"
center = [0.0, 0.0, 0.0]
radius = 1.1
"""


def test_render_engine_gl_writes_the_format_channels(tmp_path):
    out = tmp_path / "g.exr"
    assert main(["render", str(SCENES / "lesson1" / "sphere_mask.toml"), "-o", str(out), "--engine", "gl",
                 "--size", "40x30"]) == 0
    pixels, channels = read_image(out)
    assert channels == ("R", "G", "B", "A", "Z", "steps")
    miss = pixels[..., 3] == 0
    assert miss.any() and (~miss).any()
    assert (pixels[..., 4][miss] == math.inf).all()
    assert pixels[0, 0, 5] >= 1  # steps of a miss are still counted
    # rows come back bottom-up from GL: the top row must be the image's top row
    assert pixels[15, 20, 3] == 1 and pixels[0, 20, 3] == 0


def test_gl_rows_are_top_first():
    scene = loads_scene("""
format = 1
[camera]
position = [0.0, 0.0, 5.0]
target = [0.0, 0.0, 0.0]
[render]
width = 16
height = 12
shading = "mask"
[[objects]]
type = "sphere"
center = [0.0, 1.2, 0.0]
radius = 0.6
""")
    frame = gl.render_gl(scene)
    top, bottom = frame.channel("A")[: 16 * 3], frame.channel("A")[-16 * 3:]
    assert sum(top) > 0 and sum(bottom) == 0
    assert frame.data == render(scene, workers=1).data or frame.channel("A") == render(scene, workers=1).channel("A")


# --- point-wise parity of every node type: tests/test_registry.py walks the registry ---


# --- specialisation ----------------------------------------------------------------

def scene_text(shading="mask", extra="", render_extra=""):
    return f"""
format = 1
[camera]
position = [0.0, 1.0, 5.0]
target = [0.0, 0.0, 0.0]
[render]
shading = "{shading}"
{render_extra}
[[objects]]
type = "sphere"
center = [0.0, 0.0, 0.0]
radius = 1.0
{extra}
"""


LIGHT = '[[lights]]\ntype = "directional"\ndirection = [0.0, -1.0, 0.0]\n'
MIRROR = '[materials.m]\nreflectivity = 0.5\n'


def test_sphere_only_mask_shader_holds_nothing_else():
    source = generate(loads_scene(scene_text()))
    assert "sd_sphere" in source
    for absent in ("sd_box", "sd_plane", "sd_torus", "smin", "= min(d", "max(n", "estimate_normal", "shadow",
                   "follow_mirrors", "reflect", "MAT_", "blinn_phong", "scene_material", "u_epsilon * t"):
        assert absent not in source, absent


def test_source_grows_with_what_the_scene_uses():
    mask = generate(loads_scene(scene_text("mask")))
    normals = generate(loads_scene(scene_text("normals")))
    lit = generate(loads_scene(scene_text("lit", LIGHT, 'shadows = "none"')))
    shadows = generate(loads_scene(scene_text("lit", LIGHT, 'shadows = "hard"')))
    mirrors = generate(loads_scene(scene_text("lit", 'material = "m"\n' + LIGHT + MIRROR,
                                              'shadows = "hard"\nmax_bounces = 2')))
    assert len(mask) < len(normals) < len(lit) < len(shadows) < len(mirrors)
    assert "estimate_normal" in normals and "shadow(" not in lit and "shadow(" in shadows
    assert "follow_mirrors" in mirrors and "follow_mirrors" not in shadows
    two = generate(loads_scene(scene_text("mask", '[[objects]]\ntype = "box"\ncenter = [0.0, 0.0, 0.0]\n'
                                                  'half_size = [1.0, 1.0, 1.0]\n')))
    assert "sd_box" in two and "min(" in two and len(two) > len(mask)


def test_relative_epsilon_and_precision_change_the_code():
    relative = generate(loads_scene(scene_text(render_extra="relative_epsilon = true")))
    assert "u_epsilon * t_before + u_epsilon * t" in relative
    double = generate(loads_scene(scene_text()), "double")
    assert "GL_ARB_gpu_shader_fp64" in double and "#define real double" in double and "1.0lf" in double


def test_programs_are_cached_by_source():
    scene = load_scene(SCENES / "lesson1" / "sphere_mask.toml")
    first = gl.program(generate(scene))
    assert gl.program(generate(scene.with_render(width=10, height=10))) is first  # size is a uniform
    assert gl.program(generate(scene.with_render(shading="depth"))) is not first


def test_compile_errors_show_the_driver_message_and_the_source():
    broken = generate(load_scene(SCENES / "lesson1" / "sphere_mask.toml")).replace(
        "return length(p - c) - r;", "return length(p - c) - undefined_radius;")
    with pytest.raises(gl.ShaderError) as caught:
        gl.program(broken)
    message = str(caught.value)
    assert "undefined_radius" in message and ">>" in message and "| " in message


def test_without_egl_the_gl_engine_says_what_is_missing_and_reference_still_works(tmp_path):
    env = dict(os.environ, __EGL_VENDOR_LIBRARY_FILENAMES=str(tmp_path / "none.json"),
               __EGL_VENDOR_LIBRARY_DIRS=str(tmp_path))
    scene = str(SCENES / "lesson1" / "sphere_mask.toml")
    result = subprocess.run([sys.executable, "-m", "raymarch_core", "render", scene, "-o", str(tmp_path / "a.png"),
                             "--engine", "gl", "--size", "8x6"], cwd=ROOT, env=env, capture_output=True, text=True)
    assert result.returncode == 3, result.stderr
    assert "libegl1" in result.stderr and "--engine reference" in result.stderr
    assert not (tmp_path / "a.png").exists()
    result = subprocess.run([sys.executable, "-m", "raymarch_core", "render", scene, "-o", str(tmp_path / "b.png"),
                             "--size", "8x6"], cwd=ROOT, env=env, capture_output=True, text=True)
    assert result.returncode == 0 and (tmp_path / "b.png").exists()


@pytest.mark.parametrize("general", ["branching", "eager"])
@pytest.mark.parametrize("name", ["lesson1/sphere_mask", "lesson3/soft_shadows", "lesson4/mirrors",
                                  "lesson5/smooth_blend"])
def test_unspecialised_shaders_render_the_same_image(general, name):
    """The benchmark's baselines compute the same pixels, so their timings compare."""
    scene = load_scene(SCENES / f"{name}.toml").with_render(width=32, height=24)
    special = generate(scene)
    variant = VARIANTS[general]
    unspecialised = generate(scene, generator=variant)
    # every feature but the per-scene escape of shadow rays: the general shaders march them to the light
    shadow_escape = re.search(r"real shadow_escape\(.*?\n}\n", special, flags=re.S)
    assert len(unspecialised) > len(special) - (len(shadow_escape.group(0)) if shadow_escape else 0)
    assert gl.render_gl(scene, generator=variant).data == gl.render_gl(scene).data


def test_check_system_names_the_missing_packages(tmp_path):
    result = subprocess.run(["sh", str(ROOT / "tools" / "check-system.sh"), "no-such-python3.11"],
                            capture_output=True, text=True)
    assert result.returncode == 1 and "apt-get install python3.11" in result.stderr
    result = subprocess.run(["sh", str(ROOT / "tools" / "check-system.sh"), sys.executable, "--gl", "--window"],
                            capture_output=True, text=True)
    assert result.returncode == 0, result.stderr


def test_double_precision_without_fp64_is_refused_clearly(tmp_path):
    """Mesa can hide an extension (MESA_EXTENSION_OVERRIDE): then a real driver lacks fp64."""
    env = dict(os.environ, MESA_EXTENSION_OVERRIDE="-GL_ARB_gpu_shader_fp64")
    scene = str(SCENES / "lesson1" / "sphere_mask.toml")
    out = tmp_path / "d.exr"
    result = subprocess.run([sys.executable, "-m", "raymarch_core", "render", scene, "-o", str(out), "--engine",
                             "gl", "--precision", "double", "--size", "8x6"], cwd=ROOT, env=env,
                            capture_output=True, text=True)
    assert result.returncode == 3, result.stderr
    assert "GL_ARB_gpu_shader_fp64" in result.stderr and "does not offer" in result.stderr
    assert not out.exists()
    result = subprocess.run([sys.executable, "-m", "raymarch_core", "render", scene, "-o", str(out), "--engine",
                             "gl", "--size", "8x6"], cwd=ROOT, env=env, capture_output=True, text=True)
    assert result.returncode == 0, result.stderr  # single precision still works

"""Anti-aliasing (render.samples = N): N x N rays per pixel on camera.sub_pixels' grid,
colours averaged in linear light, A, Z and steps those of the centre ray, and a coverage
channel, in both engines with the same rule; its coverage approaches the pixel's true one."""

from __future__ import annotations

import numpy as np
import pytest

from raymarch_core.camera import sub_pixels
from raymarch_core.checks.compare import compare_frames
from raymarch_core.checks.coverage import coverage_error, edge_pixels, true_coverage
from raymarch_core.engines.gl import render_gl
from raymarch_core.image import frame_array, read_image, write_frame
from raymarch_core.paths import lesson_scenes
from raymarch_core.render import render
from raymarch_core.scene import load_scene, loads_scene
from raymarch_core.schema import SceneError


def lesson(stem: str, **keys):
    return load_scene(next(p for p in lesson_scenes() if p.stem == stem)).with_render(width=48, height=36, **keys)


def test_the_sub_pixel_grid():
    assert sub_pixels(1) == [(0.0, 0.0)]
    assert sub_pixels(2) == [(-0.25, -0.25), (0.25, -0.25), (-0.25, 0.25), (0.25, 0.25)]
    assert (0.0, 0.0) in sub_pixels(3) and len(sub_pixels(4)) == 16
    assert all(abs(du) < 0.5 and abs(dv) < 0.5 for du, dv in sub_pixels(7))


@pytest.mark.parametrize("n", [2, 3])
def test_alpha_depth_and_steps_stay_the_centre_rays_and_coverage_is_the_share_that_hit(n):
    scene = lesson("shadows")
    one, many = frame_array(render(scene, workers=1)), render(scene.with_render(samples=n), workers=1)
    assert np.array_equal(frame_array(many)[..., 3:], one[..., 3:])
    coverage = np.asarray(many.coverage).reshape(scene.render.height, scene.render.width)
    assert set(np.round(coverage * n * n, 9).ravel()) <= set(range(n * n + 1))
    assert (coverage[one[..., 3] > 0.5] > 0).all() or n % 2 == 0  # odd n: the centre ray is one of them
    assert 0.0 < coverage.mean() < 1.0 and ((coverage > 0) & (coverage < 1)).sum() > 20  # the edges
    assert not np.array_equal(frame_array(many)[..., :3], one[..., :3])  # the colours are averaged


@pytest.mark.parametrize("n", [2, 4])
def test_both_engines_anti_alias_alike(n):
    scene = lesson("shadows", samples=n)
    reference, gl = render(scene, workers=1), render_gl(scene)
    comparison, _ = compare_frames(reference, gl, "single")
    assert comparison.passed, comparison.report()
    assert (np.abs(np.asarray(reference.coverage) - np.asarray(gl.coverage)) > 1e-6).mean() < 0.005


def test_the_exr_carries_the_coverage(tmp_path):
    frame = render(lesson("sphere_mask", samples=2), workers=1)
    pixels, channels = read_image(write_frame(frame, tmp_path / "aa.exr"))
    assert sorted(channels) == sorted(["R", "G", "B", "A", "Z", "steps", "coverage"])  # EXR keeps its own order
    assert np.allclose(pixels[..., list(channels).index("coverage")].ravel(), np.asarray(frame.coverage))
    plain = render(lesson("sphere_mask"), workers=1)
    assert "coverage" not in read_image(write_frame(plain, tmp_path / "plain.exr"))[1]


def test_the_coverage_error_falls_as_samples_grow():
    scene = lesson("sphere_mask").with_render(width=24, height=18)
    pixels = edge_pixels(scene)
    assert len(pixels) > 20
    truth = {p: true_coverage(scene, *p, fine=16) for p in pixels}
    errors = [coverage_error(scene, n, pixels, truth)[0] for n in (1, 2, 4)]
    assert errors[0] > errors[1] > errors[2], errors


@pytest.mark.parametrize(("value", "words"), [("0", "an integer >= 1"), ("17", "RAYMARCH_MAX_SAMPLES"),
                                             ("2.5", "an integer >= 1")])
def test_a_bad_samples_is_named(value, words):
    with pytest.raises(SceneError) as caught:
        loads_scene('format = 1\n[camera]\nposition = [0, 0, 5]\ntarget = [0, 0, 0]\n[render]\n'
                    f'samples = {value}\n', "aa.toml")
    assert "aa.toml: render.samples:" in str(caught.value) and words in str(caught.value), str(caught.value)


def test_an_empty_scene_anti_aliases_in_both_engines():
    """The fuzz found it: with no objects the compiler drops u_jitter, which the passes set."""
    scene = loads_scene('format = 1\n[camera]\nposition = [0.0, 0.6, 5.0]\ntarget = [0.0, 0.0, 0.0]\n'
                        '[render]\nwidth = 8\nheight = 6\nsamples = 2\nbackground = [0.2, 0.3, 0.4]\n', "empty.toml")
    reference, gl = render(scene, workers=1), render_gl(scene)
    assert compare_frames(reference, gl, "single")[0].passed
    assert np.allclose(np.asarray(gl.coverage), 0.0)
    assert np.allclose(frame_array(gl)[..., :3], frame_array(reference)[..., :3], atol=1e-6)

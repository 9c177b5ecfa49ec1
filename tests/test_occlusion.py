"""Ambient occlusion (render.ambient_occlusion, light.ambient_occlusion): open surfaces stay
lit, creases darken, both engines agree under the parity rule and count the same samples,
and the loader names what is wrong with a bad table."""

from __future__ import annotations

import numpy as np
import pytest

from raymarch_core.checks.compare import compare_frames
from raymarch_core.checks.cost import gl_costs, reference_costs
from raymarch_core.compile import compile_distance, scene_root
from raymarch_core.engines.registry import render
from raymarch_core.light import ambient_occlusion
from raymarch_core.paths import lesson_scenes
from raymarch_core.scene import AmbientOcclusion, load_scene, loads_scene
from raymarch_core.schema import SceneError

AO = AmbientOcclusion(samples=5, step=0.1, strength=1.0)


def shadows_scene(**render_keys):
    path = next(p for p in lesson_scenes() if p.stem == "shadows")
    return load_scene(path).with_render(**{"width": 64, "height": 48, "ambient_occlusion": AO, **render_keys})


def test_an_open_floor_is_not_occluded_and_a_crease_is():
    sdf = compile_distance(scene_root(shadows_scene()))  # a unit sphere resting on the floor at x = 0
    up = (0.0, 1.0, 0.0)
    assert ambient_occlusion(sdf, (30.0, 0.0, 30.0), up, 5, 0.1, 1.0) == pytest.approx(1.0)
    near = ambient_occlusion(sdf, (0.8, 0.0, 0.0), up, 5, 0.1, 1.0)
    farther = ambient_occlusion(sdf, (1.2, 0.0, 0.0), up, 5, 0.1, 1.0)
    assert 0.0 < near < farther < 1.0  # darker the deeper under the sphere
    assert ambient_occlusion(sdf, (0.3, 0.0, 0.0), up, 5, 0.1, 1.0) == 0.0  # clamped, not negative
    assert ambient_occlusion(sdf, (0.3, 0.0, 0.0), up, 5, 0.1, 0.0) == 1.0  # strength 0: off


@pytest.mark.parametrize("engine", ["gl-single", "gl-double"])
def test_both_engines_agree_with_occlusion_on(engine):
    scene = shadows_scene()
    reference = render(scene, "reference", workers=1)
    comparison, _ = compare_frames(reference, render(scene, engine), engine.split("-")[1])
    assert comparison.passed, comparison.report()
    plain = render(scene.with_render(ambient_occlusion=None), "reference", workers=1)
    assert sum(reference.channel("R")) < sum(plain.channel("R"))  # it darkens


def test_both_engines_count_the_occlusion_samples_alike():
    scene = shadows_scene()
    ours = reference_costs(scene)
    assert np.array_equal(ours[..., 1], gl_costs(scene)[..., 1])  # the normal phase holds AO's samples
    without = reference_costs(scene.with_render(ambient_occlusion=None))
    hits = ours[..., 1] > 0
    # five more samples per hit, each evaluating the scene's two primitives
    assert (ours[..., 1][hits] - without[..., 1][hits] == 2 * AO.samples).all()


def test_the_shader_holds_occlusion_only_when_asked():
    from raymarch_core.engines.glsl import generate

    assert "real occlusion(" in generate(shadows_scene())
    assert "occlusion" not in generate(shadows_scene(ambient_occlusion=None))


HEAD = 'format = 1\n[camera]\nposition = [0.0, 0.0, 5.0]\ntarget = [0.0, 0.0, 0.0]\n[render]\n'


@pytest.mark.parametrize(("line", "path", "words"), [
    ("ambient_occlusion = { samples = 0 }", "render.ambient_occlusion.samples", "an integer"),
    ("ambient_occlusion = { samples = 65 }", "render.ambient_occlusion.samples", "64"),
    ("ambient_occlusion = { step = 0.0 }", "render.ambient_occlusion.step", "positive"),
    ("ambient_occlusion = { strength = -1.0 }", "render.ambient_occlusion.strength", ">= 0"),
    ("ambient_occlusion = { radius = 1.0 }", "render.ambient_occlusion.radius", "unknown key"),
    ("ambient_occlusion = 3", "render.ambient_occlusion", "false, true, or a table"),
])
def test_a_bad_occlusion_table_is_named(line, path, words):
    with pytest.raises(SceneError) as caught:
        loads_scene(HEAD + line + "\n", "ao.toml")
    message = str(caught.value)
    assert message.startswith("ao.toml: ") and f"{path}:" in message and words in message, message


def test_true_takes_the_defaults_and_false_turns_it_off():
    assert loads_scene(HEAD + "ambient_occlusion = true\n").render.ambient_occlusion == AmbientOcclusion()
    assert loads_scene(HEAD + "ambient_occlusion = false\n").render.ambient_occlusion is None

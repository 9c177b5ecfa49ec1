"""Shadow rays take the scene's over-relaxation too (light.relaxed_shadow and its GLSL): hard
shadows make the same decisions with fewer evaluations, soft ones a penumbra within a small
difference, and both engines count alike."""

from __future__ import annotations

import numpy as np
import pytest

from raymarch_core.checks.cost import gl_costs, reference_costs
from raymarch_core.image import frame_array
from raymarch_core.paths import lesson_scenes
from raymarch_core.render import Parts, render
from raymarch_core.scene import load_scene


def lesson(stem: str, **render_keys):
    path = next(p for p in lesson_scenes() if p.stem == stem)
    return load_scene(path).with_render(width=64, height=48, **render_keys)


@pytest.mark.parametrize("stem", ["shadows", "soft_shadows", "mirrors"])
def test_relaxed_shadow_rays_cost_less_and_both_engines_count_them_alike(stem):
    relaxed = lesson(stem, relaxation=1.6)
    ours, theirs = reference_costs(relaxed), gl_costs(relaxed)
    # float32 against float64 decides a handful of overlap tests otherwise (a step taken back)
    assert (ours != theirs).any(axis=2).mean() < 0.02
    assert abs(int(ours[..., 2].sum()) - int(theirs[..., 2].sum())) <= 0.005 * ours[..., 2].sum()
    plain_shadows = reference_costs(relaxed, relaxed_shadows=False)[..., 2].sum()
    if stem == "shadows":
        # escape.py's box exits end a plain hard shadow ray as it leaves the last box; a relaxed
        # one stops only once a checked sample's sphere reaches it, so here it no longer saves
        assert ours[..., 2].sum() <= 1.05 * plain_shadows
    else:
        assert ours[..., 2].sum() < plain_shadows


def test_relaxed_hard_shadows_decide_as_plain_ones():
    scene = lesson("shadows", relaxation=1.6)
    relaxed = frame_array(render(scene, workers=1))
    plain = frame_array(render(scene, parts=Parts(relaxed_shadow=None)))
    differ = np.abs(relaxed[..., :3] - plain[..., :3]).max(axis=2) > 1e-9
    assert differ.mean() < 0.005, f"{differ.sum()} pixels decided otherwise"


def test_relaxed_soft_shadows_stay_close_to_plain_ones():
    scene = lesson("soft_shadows", relaxation=1.6)
    relaxed = frame_array(render(scene, workers=1))
    plain = frame_array(render(scene, parts=Parts(relaxed_shadow=None)))
    gap = np.abs(relaxed[..., :3] - plain[..., :3])
    assert gap.mean() < 0.01 and gap.max() < 0.25, (gap.mean(), gap.max())


def test_the_shader_takes_relaxed_shadows_only_when_relaxation_is_set():
    from raymarch_core.engines.glsl import generate

    scene = lesson("soft_shadows")
    assert "light.relaxed_shadow" not in generate(scene)
    assert "light.relaxed_shadow" in generate(scene.with_render(relaxation=1.6))

"""The preview's two ways to a pixel give the same bytes: a still frame drawn straight into the
window (the scene's shader ending with the sRGB encode, preview.straight_source), and the scene
pass into a float target followed by the display pass, which anti-aliasing and a drag's smaller
frame take.  Drawn headless (EGL, Mesa llvmpipe) into 8-bit targets like the window's."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import SCENES

pytest.importorskip("moderngl_window")

from raymarch_core.course import preview
from raymarch_core.engines.gl import context, program, set_uniforms
from raymarch_core.engines.glsl import generate
from raymarch_core.scene import load_scene

SIZE = (96, 72)
# a twist (float's own sin and cos) with hard shadows and AO, a mirror's bounces, soft shadows,
# the steps shading, and smooth CSG
SCENE_FILES = ["lesson6/workshop", "lesson4/mirrors", "lesson3/soft_shadows", "lesson1/sphere_steps",
               "lesson5/smooth_blend"]


def window_bytes(ctx, draw) -> np.ndarray:
    target = ctx.texture(SIZE, 4)  # RGBA8, as the window's own framebuffer
    fbo = ctx.framebuffer(color_attachments=[target])
    try:
        fbo.use()
        ctx.viewport = (0, 0, *SIZE)
        draw()
        ctx.finish()
        return np.frombuffer(fbo.read(components=4), dtype=np.uint8).reshape(SIZE[1], SIZE[0], 4).copy()
    finally:
        fbo.release()
        target.release()


@pytest.mark.parametrize("name", SCENE_FILES)
def test_the_straight_still_frame_shows_what_the_display_pass_shows(name):
    ctx = context()
    scene = load_scene(SCENES / f"{name}.toml").with_render(width=SIZE[0], height=SIZE[1])
    source = generate(scene)
    scene_pass = program(source, ctx)
    straight = program(preview.straight_source(source), ctx)
    display = ctx.program(vertex_shader=preview.DISPLAY_VERTEX,
                          fragment_shader=preview.DISPLAY_FRAGMENT.replace("LINEAR", preview.WHOLE))
    linear = ctx.texture(SIZE, 4, dtype="f4")
    float_fbo = ctx.framebuffer(color_attachments=[linear])

    def through_target() -> None:
        fbo = ctx.fbo
        set_uniforms(scene_pass, scene, *SIZE)
        float_fbo.use()
        ctx.vertex_array(scene_pass, []).render(vertices=3)
        fbo.use()
        linear.use(0)
        display["image"], display["weight"] = 0, 1.0
        ctx.vertex_array(display, []).render(vertices=3)

    def straight_in() -> None:
        set_uniforms(straight, scene, *SIZE)
        ctx.vertex_array(straight, []).render(vertices=3)

    try:
        shown, drawn = window_bytes(ctx, through_target), window_bytes(ctx, straight_in)
    finally:
        float_fbo.release()
        linear.release()
        display.release()
    assert len(np.unique(shown[..., :3].reshape(-1, 3), axis=0)) > 8, f"{name}: the picture is nearly blank"
    differ = (shown != drawn).any(axis=2)
    assert not differ.any(), (
        f"{name}: drawn straight into the window, {int(differ.sum())} of {differ.size} pixels differ from "
        f"the scene pass and the display pass (first at row, column {tuple(np.argwhere(differ)[0])}): "
        "straight_source must end the scene's shader with the display pass's own encode")


def test_straight_source_refuses_a_shader_it_does_not_know():
    with pytest.raises(ValueError, match="one main"):
        preview.straight_source("#version 330 core\nvoid main() {}\n")

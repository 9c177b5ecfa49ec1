"""Render as the marcher: Cycles, one render per light, summed as the marcher sums its lights.

Cycles picks one light per sample, so with several lights a render converges slowly and
is speckled at any sample count a comparison can wait for; each light alone is exact
(hard shadows) or nearly so.  The terms no light makes (the ambient term, the background)
are in every pass: they are rendered once more with every light hidden and taken away
n - 1 times, so the sum is exact:

    image = sum_i pass_i - (n - 1) pass_none

One light or none is one render.  The result is a float Blender Image (IMAGE), in
linear light like Cycles' own render result; ``save_png`` encodes it through the scene's
colour management, as F12's "Save As" does.  ``raymarch blender --render`` and the
add-on's Render > Render as the Marcher both run this.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable

import bpy

IMAGE = "Render as the marcher"


def lights_of(bl_scene) -> list:
    return [o for o in bl_scene.objects if o.type == "LIGHT" and not o.hide_render]


def render_as_marcher(bl_scene, progress: Callable[[int, int], None] | None = None):
    """The light-by-light render of ``bl_scene``'s camera view, as the Image IMAGE (replaced
    if there).  ``progress(done, total)`` is called after each pass.  The scene's engine,
    output settings and lights are as they were afterwards."""
    lights = lights_of(bl_scene)
    alone = [*lights, None] if len(lights) > 1 else [False]  # False: one render, every light on
    passes = [render_pass(bl_scene, lights, light, progress, k, len(alone)) for k, light in enumerate(alone)]
    if len(passes) == 1:
        total = passes[0]
    else:
        *lit, none = passes
        n = len(lit)
        total = [sum(values) - (n - 1) * base for *values, base in zip(*lit, none, strict=True)]
        for k in range(3, len(total), 4):
            total[k] = 1.0
    r = bl_scene.render
    width, height = r.resolution_x * r.resolution_percentage // 100, r.resolution_y * r.resolution_percentage // 100
    if IMAGE in bpy.data.images:
        bpy.data.images.remove(bpy.data.images[IMAGE])
    image = bpy.data.images.new(IMAGE, width, height, float_buffer=True)
    image.pixels.foreach_set(total)
    return image


def render_pass(bl_scene, lights: list, alone, progress, k: int, total: int) -> list[float]:
    """One Cycles render with only ``alone`` lit (None: no light; False: every light), as floats."""
    r, settings = bl_scene.render, bl_scene.render.image_settings
    kept = (r.engine, r.filepath, settings.file_format, settings.color_mode, settings.color_depth,
            [light.hide_render for light in lights])
    try:
        r.engine = "CYCLES"
        settings.file_format, settings.color_mode, settings.color_depth = "OPEN_EXR", "RGB", "32"
        if alone is not False:
            for light in lights:
                light.hide_render = light is not alone
        with tempfile.TemporaryDirectory() as scratch:
            r.filepath = os.path.join(scratch, "pass.exr")
            bpy.ops.render.render(write_still=True, scene=bl_scene.name)
            image = bpy.data.images.load(r.filepath)
            try:
                pixels = list(image.pixels)
            finally:
                bpy.data.images.remove(image)
    finally:
        r.engine, r.filepath, settings.file_format, settings.color_mode, settings.color_depth, hidden = kept
        for light, was in zip(lights, hidden, strict=True):
            light.hide_render = was
    if progress:
        progress(k + 1, total)
    return pixels


def save_png(image, path: str, bl_scene) -> None:
    """The image as an 8-bit sRGB PNG, through the scene's view transform (Standard in the match look)."""
    settings = bl_scene.render.image_settings
    kept = (settings.file_format, settings.color_mode, settings.color_depth)
    settings.file_format, settings.color_mode, settings.color_depth = "PNG", "RGB", "8"
    try:
        image.save_render(path, scene=bl_scene)
    finally:
        settings.file_format, settings.color_mode, settings.color_depth = kept

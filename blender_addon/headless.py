"""``raymarch blender``: build a scene with the real bpy module, save it, render it.

    python -m blender_addon.headless SCENE -o OUT.blend [--render OUT.png]
        [--engine CYCLES|WORKBENCH] [--booleans MANIFOLD3D|MANIFOLD|EXACT]
        [--look MATCH|PRINCIPLED] [--empty KEEP|SKIP]
        [--size WxH] [--samples N] [--tolerance T]

Runs in the Blender environment (.venv-blender: bpy from PyPI, which pins numpy
1.26, apart from the main one).  Files are written to a temporary name and renamed.
Exit codes: 0 done, 1 a failure that is not the input's (one message, no traceback),
2 bad input (nothing written), 130 interrupted.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

ENGINES = {"CYCLES": "CYCLES", "WORKBENCH": "BLENDER_WORKBENCH"}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="raymarch blender", description=__doc__.splitlines()[0])
    parser.add_argument("scene")
    parser.add_argument("-o", "--output", required=True, help="the .blend file to write")
    parser.add_argument("--render", help="also render the camera's view to this PNG")
    parser.add_argument("--engine", choices=sorted(ENGINES), default="CYCLES")
    parser.add_argument("--booleans", choices=("MANIFOLD3D", "MANIFOLD", "EXACT"), default="MANIFOLD3D")
    parser.add_argument("--look", choices=("MATCH", "PRINCIPLED"), default="MATCH",
                        help="MATCH: the marcher's shading term by term (default); PRINCIPLED: Principled BSDFs")
    parser.add_argument("--empty", choices=("KEEP", "SKIP"), default="KEEP",
                        help="an empty CSG result: an empty mesh object (default) or none")
    parser.add_argument("--size", help="WxH, overriding the scene's resolution")
    parser.add_argument("--samples", type=int, default=None,
                        help="Cycles samples per pixel (default 4, or 64 with soft shadows or mirrors)")
    parser.add_argument("--tolerance", type=float, default=None, help="tessellation tolerance")
    args = parser.parse_args(argv)

    for target, suffix in ((args.output, ".blend"), (args.render, ".png")):
        if target and (Path(target).suffix.lower() != suffix or not Path(target).parent.is_dir()):
            return error(f"{target}: expected a {suffix} file in an existing folder")
    from raymarch_core.commands.common import UsageError, parse_size

    size = None
    if args.size:
        try:
            size = parse_size(args.size)
        except UsageError as err:
            return error(str(err))
    try:
        return build_and_render(args, size)
    except KeyboardInterrupt:
        print("raymarch blender: interrupted; nothing was written", file=sys.stderr)
        return 130
    except Exception as err:  # one message, never a traceback
        print(f"raymarch blender: internal error: {type(err).__name__}: {err}", file=sys.stderr)
        return 1


def error(message: str) -> int:
    print(f"raymarch blender: error: {message}", file=sys.stderr)
    return 2


def build_and_render(args, size) -> int:
    import bpy

    from blender_addon import build
    from blender_addon._core import mesh, schema

    bpy.ops.wm.read_factory_settings(use_empty=True)
    start = time.perf_counter()
    options = build.Options(booleans=args.booleans, tolerance=args.tolerance or mesh.DEFAULT_TOLERANCE,
                            empty=args.empty, look=args.look)
    try:
        build.import_scene(args.scene, bpy.context.scene, options=options)
    except (schema.SceneError, mesh.MeshError, build.BuildError) as err:
        return error(str(err))
    for warning in options.warnings:
        print(f"raymarch blender: warning: {warning}", file=sys.stderr)
    built = time.perf_counter() - start
    bl_scene = bpy.context.scene
    if size:
        bl_scene.render.resolution_x, bl_scene.render.resolution_y = size
    bl_scene.render.engine = ENGINES[args.engine]
    if args.engine == "CYCLES":
        bl_scene.cycles.device = "CPU"
        sc = build.scene.load_scene(args.scene)
        soft = sc.render.shadows == "soft" and bool(sc.lights)
        mirrors = sc.render.max_bounces > 0 and any(m.reflectivity > 0.0 for m in sc.materials)
        # Cycles picks one BSDF of a mix per sample: a mirror's mix, like an area light, needs samples
        bl_scene.cycles.samples = args.samples or (64 if soft or mirrors else 4)
        bl_scene.cycles.use_denoising = False
    else:
        bl_scene.display.shading.light = "FLAT"
        bl_scene.display.shading.color_type = "MATERIAL"
    save(args.output, lambda tmp: bpy.ops.wm.save_as_mainfile(filepath=tmp, check_existing=False))
    print(f"{args.output}: built in {built:.2f} s")
    if args.render:
        bl_scene.render.image_settings.file_format = "PNG"
        bl_scene.render.image_settings.color_mode = "RGB"
        bl_scene.render.image_settings.color_depth = "8"

        def render_to(tmp: str) -> None:
            lights = [o for o in bl_scene.objects if o.type == "LIGHT" and not o.hide_render]
            if args.engine == "CYCLES" and args.look == "MATCH" and len(lights) > 1:
                render_light_by_light(bl_scene, lights, tmp)
                return
            bl_scene.render.filepath = tmp
            bpy.ops.render.render(write_still=True)

        start = time.perf_counter()
        save(args.render, render_to)
        print(f"{args.render}: rendered with {args.engine} in {time.perf_counter() - start:.2f} s")
    return 0


def render_light_by_light(bl_scene, lights, path: str) -> None:
    """One render per light, summed, as the marcher sums its lights.  Cycles picks one light
    per sample, so with several lights a render converges slowly; each light alone is
    exact (hard shadows) or nearly so.  The terms no light makes (the ambient term, the
    background) are in every pass: they are rendered once more with every light hidden and
    taken away n - 1 times, so the sum is exact:  sum(pass_i) - (n - 1) pass_none."""
    import tempfile

    import bpy

    settings = bl_scene.render.image_settings
    kept = (settings.file_format, settings.color_mode, settings.color_depth)
    settings.file_format, settings.color_mode, settings.color_depth = "OPEN_EXR", "RGB", "32"
    passes = []
    try:
        with tempfile.TemporaryDirectory() as scratch:
            for k, alone in enumerate([*lights, None]):
                for light in lights:
                    light.hide_render = light is not alone
                bl_scene.render.filepath = os.path.join(scratch, f"pass{k}.exr")
                bpy.ops.render.render(write_still=True)
                image = bpy.data.images.load(bl_scene.render.filepath)
                passes.append(list(image.pixels))
                bpy.data.images.remove(image)
    finally:
        for light in lights:
            light.hide_render = False
        settings.file_format, settings.color_mode, settings.color_depth = kept
    *lit, none = passes
    n = len(lit)
    total = [sum(values) - (n - 1) * base for *values, base in zip(*lit, none, strict=True)]
    for k in range(3, len(total), 4):
        total[k] = 1.0
    width, height = bl_scene.render.resolution_x, bl_scene.render.resolution_y
    image = bpy.data.images.new("raymarch sum", width, height, float_buffer=True)
    image.pixels.foreach_set(total)
    image.save_render(path, scene=bl_scene)
    bpy.data.images.remove(image)


def save(path: str, write) -> None:
    """Write through ``write(temporary_path)``, then rename into place (files.atomic_path)."""
    from raymarch_core.files import atomic_path

    with atomic_path(path) as temporary:
        write(str(temporary))


if __name__ == "__main__":
    sys.exit(main())

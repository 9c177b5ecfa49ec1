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

    from blender_addon import build, marcher
    from blender_addon._core import mesh, schema

    bpy.ops.wm.read_factory_settings(use_empty=True)
    start = time.perf_counter()
    # The factory file is empty: the build goes into its scene, which the saved file opens on.
    options = build.Options(booleans=args.booleans, tolerance=args.tolerance or mesh.DEFAULT_TOLERANCE,
                            empty=args.empty, look=args.look, into="CURRENT")
    try:
        build.import_scene(args.scene, bpy.context.scene, options=options)
    except (schema.SceneError, mesh.MeshError, build.BuildError) as err:
        return error(str(err))
    for warning in options.warnings:
        print(f"raymarch blender: warning: {warning}", file=sys.stderr)
    built = time.perf_counter() - start
    bl_scene = options.scene
    render_settings(bl_scene, build.scene.load_scene(args.scene), args.engine, args.samples, size)
    save(args.output, lambda tmp: bpy.ops.wm.save_as_mainfile(filepath=tmp, check_existing=False))
    print(f"{args.output}: built in {built:.2f} s")
    if args.render:
        bl_scene.render.image_settings.file_format = "PNG"
        bl_scene.render.image_settings.color_mode = "RGB"
        bl_scene.render.image_settings.color_depth = "8"

        def render_to(tmp: str) -> None:
            if args.engine == "CYCLES" and args.look == "MATCH" and len(marcher.lights_of(bl_scene)) > 1:
                marcher.save_png(marcher.render_as_marcher(bl_scene), tmp, bl_scene)
                return
            bl_scene.render.filepath = tmp
            bpy.ops.render.render(write_still=True, scene=bl_scene.name)

        start = time.perf_counter()
        save(args.render, render_to)
        print(f"{args.render}: rendered with {args.engine} in {time.perf_counter() - start:.2f} s")
    return 0


def render_settings(bl_scene, sc, engine: str = "CYCLES", samples: int | None = None,
                    size: tuple[int, int] | None = None) -> None:
    """The command's render settings: the engine, Cycles on the CPU with no denoising, and
    samples by default 4, or 64 with soft shadows or mirrors (Cycles picks one BSDF of a mix
    per sample: a mirror's mix, like an area light, needs samples)."""
    if size:
        bl_scene.render.resolution_x, bl_scene.render.resolution_y = size
    bl_scene.render.engine = ENGINES[engine]
    if engine == "CYCLES":
        bl_scene.cycles.device = "CPU"
        soft = sc.render.shadows == "soft" and bool(sc.lights)
        mirrors = sc.render.max_bounces > 0 and any(m.reflectivity > 0.0 for m in sc.materials)
        bl_scene.cycles.samples = samples or (64 if soft or mirrors else 4)
        bl_scene.cycles.use_denoising = False
    else:
        bl_scene.display.shading.light = "FLAT"
        bl_scene.display.shading.color_type = "MATERIAL"


def save(path: str, write) -> None:
    """Write through ``write(temporary_path)``, then rename into place (files.atomic_path)."""
    from raymarch_core.files import atomic_path

    with atomic_path(path) as temporary:
        write(str(temporary))


if __name__ == "__main__":
    sys.exit(main())

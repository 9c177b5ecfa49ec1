"""``raymarch blender``: build a scene with the real bpy module, save it, render it.

    python -m blender_addon.headless SCENE -o OUT.blend [--render OUT.png]
        [--engine CYCLES|WORKBENCH] [--booleans MANIFOLD3D|MANIFOLD|EXACT]
        [--size WxH] [--samples N] [--tolerance T]

Runs in the Blender environment (.venv-blender: bpy from PyPI, which pins numpy
1.26, apart from the main one).  Files are written to a temporary name and renamed.
Exit codes: 0 done, 2 bad input (nothing written).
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
    parser.add_argument("--size", help="WxH, overriding the scene's resolution")
    parser.add_argument("--samples", type=int, default=32, help="Cycles samples per pixel (default 32)")
    parser.add_argument("--tolerance", type=float, default=None, help="tessellation tolerance")
    args = parser.parse_args(argv)

    for target, suffix in ((args.output, ".blend"), (args.render, ".png")):
        if target and (Path(target).suffix.lower() != suffix or not Path(target).parent.is_dir()):
            print(f"raymarch blender: error: {target}: expected a {suffix} file in an existing folder",
                  file=sys.stderr)
            return 2
    import bpy

    from blender_addon import build
    from blender_addon._core import mesh, schema

    bpy.ops.wm.read_factory_settings(use_empty=True)
    start = time.perf_counter()
    try:
        build.import_scene(args.scene, bpy.context.scene, args.booleans,
                           args.tolerance or mesh.DEFAULT_TOLERANCE)
    except (schema.SceneError, mesh.MeshError, build.BuildError) as err:
        print(f"raymarch blender: error: {err}", file=sys.stderr)
        return 2
    built = time.perf_counter() - start
    bl_scene = bpy.context.scene
    if args.size:
        w, _, h = args.size.lower().partition("x")
        bl_scene.render.resolution_x, bl_scene.render.resolution_y = int(w), int(h)
    bl_scene.render.engine = ENGINES[args.engine]
    if args.engine == "CYCLES":
        bl_scene.cycles.device = "CPU"
        bl_scene.cycles.samples = args.samples
        bl_scene.cycles.use_denoising = False
    else:
        bl_scene.display.shading.light = "FLAT"
        bl_scene.display.shading.color_type = "MATERIAL"
    save(args.output, lambda tmp: bpy.ops.wm.save_as_mainfile(filepath=tmp, check_existing=False))
    print(f"{args.output}: built in {built:.2f} s")
    if args.render:
        bl_scene.render.image_settings.file_format = "PNG"
        bl_scene.render.image_settings.color_mode = "RGB"

        def render_to(tmp: str) -> None:
            bl_scene.render.filepath = tmp
            bpy.ops.render.render(write_still=True)

        start = time.perf_counter()
        save(args.render, render_to)
        print(f"{args.render}: rendered with {args.engine} in {time.perf_counter() - start:.2f} s")
    return 0


def save(path: str, write) -> None:
    target = Path(path)
    temporary = target.with_name(f".{target.stem}.partial-{os.getpid()}{target.suffix}")
    try:
        write(str(temporary))
        os.replace(temporary, target)
    finally:
        if temporary.exists():
            temporary.unlink()


if __name__ == "__main__":
    sys.exit(main())

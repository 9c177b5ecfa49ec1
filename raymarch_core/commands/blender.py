"""``raymarch blender``: the scene built (and rendered) by the real bpy module, in .venv-blender."""

from __future__ import annotations

import argparse
import signal
from pathlib import Path

from .common import FAILED, INTERRUPTED, UsageError, load, parse_size, project_root


def blender_python() -> Path:
    """The Python of the Blender environment (bpy pins numpy 1.26, so it lives apart)."""
    import os

    path = Path(os.environ.get("RAYMARCH_BLENDER_PYTHON", project_root() / ".venv-blender" / "bin" / "python"))
    if not path.exists():
        from ..engines.gl import GLUnavailableError

        raise GLUnavailableError(f"the Blender environment is missing ({path}): run `make blender-env`, or set "
                                 "RAYMARCH_BLENDER_PYTHON to a Python with bpy and manifold3d")
    return path


def call_blender(arguments: list[str]) -> int:
    import os
    import subprocess

    env = dict(os.environ, PYTHONPATH=str(project_root()))
    code = subprocess.call([str(blender_python()), "-m", "blender_addon.headless", *arguments],
                           cwd=project_root(), env=env)
    if code < 0:  # killed by a signal
        return INTERRUPTED if code == -signal.SIGINT else FAILED
    return code


def run_blender(args: argparse.Namespace) -> int:
    from ..files import check_output_file

    load(args.scene)  # the same validation first, with its message and exit code 2
    check_output_file(args.output, (".blend",), (args.scene,))
    if args.render:
        check_output_file(args.render, (".png",), (args.scene, args.output), option="--render")
    arguments = [str(Path(args.scene).resolve()), "-o", str(Path(args.output).resolve()), "--engine", args.engine,
                 "--booleans", args.booleans, "--look", args.look, "--empty", args.empty]
    if args.samples is not None:
        if args.samples < 1:
            raise UsageError(f"--samples {args.samples}: expected at least 1")
        arguments += ["--samples", str(args.samples)]
    if args.render:
        arguments += ["--render", str(Path(args.render).resolve())]
    if args.size:
        parse_size(args.size)
        arguments += ["--size", args.size]
    return call_blender(arguments)


def blender_frame(scene):
    """The registry's blender engine: Cycles in the match look (RGB, decoded from its sRGB
    PNG), with A and Z from the meshes' ray casts (Blender's PNG has neither)."""
    import tempfile

    import manifold3d
    import numpy as np

    from ..checks.meshcheck import mesh_frame
    from ..engines.mesh import build_scene
    from ..image import read_image, srgb_decode
    from ..render import Frame

    source = Path(scene.source)
    if not source.is_file():
        raise UsageError(f"{scene.source}: the blender engine reads the scene file, and there is none")
    with tempfile.TemporaryDirectory() as scratch:
        png = Path(scratch) / "blender.png"
        code = call_blender([str(source.resolve()), "-o", str(Path(scratch) / "scene.blend"), "--render", str(png),
                             "--size", f"{scene.render.width}x{scene.render.height}"])
        if code:
            raise UsageError(f"{scene.source}: the Blender build failed (exit code {code})")
        rgb = srgb_decode(read_image(png)[0][..., :3])
    frame = mesh_frame(scene, build_scene(scene, manifold3d))
    pixels = np.frombuffer(frame.data, dtype=np.float64).reshape(scene.render.height, scene.render.width, 6).copy()
    pixels[..., :3] = rgb
    from array import array

    data = array("d")
    data.frombytes(pixels.tobytes())
    return Frame(scene.render.width, scene.render.height, data)

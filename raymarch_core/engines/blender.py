"""The blender engine: the real bpy module, in its own environment (.venv-blender: bpy pins
numpy 1.26), driven through ``python -m blender_addon.headless``."""

from __future__ import annotations

import signal
from pathlib import Path

from ..paths import CHECKOUT, INSTALLED


class BlenderError(ValueError):
    """The Blender build of a scene failed; its message names the scene (exit code 2)."""


def blender_python() -> Path:
    """The Python of the Blender environment (bpy pins numpy 1.26, so it lives apart)."""
    import os

    from ..extras import MissingPartError

    given = os.environ.get("RAYMARCH_BLENDER_PYTHON")
    path = Path(given) if given else CHECKOUT / ".venv-blender" / "bin" / "python"
    if not path.exists():
        if INSTALLED:  # bpy pins numpy 1.26 and cannot share an environment with the images extra
            raise MissingPartError(
                f"the Blender environment is missing ({path}): set RAYMARCH_BLENDER_PYTHON to the python of an "
                "environment with bpy and manifold3d (pip install 'raymarch-workbook[blender]' there, apart from this "
                "one); to work inside Blender itself, install the extension zip (make extension in a checkout)")
        raise MissingPartError(f"the Blender environment is missing ({path}): run `make blender-env`, or set "
                               "RAYMARCH_BLENDER_PYTHON to a Python with bpy and manifold3d")
    return path


def call_blender(arguments: list[str]) -> int:
    import os
    import subprocess
    import tempfile

    python = blender_python()
    with tempfile.TemporaryDirectory(prefix="raymarch-blender-") as only:
        if INSTALLED:  # site-packages would bring this environment's numpy 2 into bpy's: link just the two
            for name in ("raymarch_core", "blender_addon"):
                os.symlink(CHECKOUT / name, Path(only) / name)
        env = dict(os.environ, PYTHONPATH=only if INSTALLED else str(CHECKOUT))
        code = subprocess.call([str(python), "-m", "blender_addon.headless", *arguments], env=env)
    if code < 0:  # killed by a signal
        return 130 if code == -signal.SIGINT else 1  # the exit codes of Ctrl-C and of a failure
    return code


def blender_frame(scene):
    """The registry's blender engine: Cycles in the match look (RGB, decoded from its sRGB
    PNG), with A and Z from the meshes' ray casts (Blender's PNG has neither)."""
    import tempfile

    import manifold3d
    import numpy as np

    from ..engines.mesh import build_scene
    from ..image import read_image, srgb_decode
    from ..render import Frame
    from .raycast import mesh_frame

    source = Path(scene.source)
    if not source.is_file():
        raise BlenderError(f"{scene.source}: the blender engine reads the scene file, and there is none")
    with tempfile.TemporaryDirectory() as scratch:
        png = Path(scratch) / "blender.png"
        code = call_blender([str(source.resolve()), "-o", str(Path(scratch) / "scene.blend"), "--render", str(png),
                             "--size", f"{scene.render.width}x{scene.render.height}"])
        if code:
            raise BlenderError(f"{scene.source}: the Blender build failed (exit code {code})")
        rgb = srgb_decode(read_image(png)[0][..., :3])
    frame = mesh_frame(scene, build_scene(scene, manifold3d))
    pixels = np.frombuffer(frame.data, dtype=np.float64).reshape(scene.render.height, scene.render.width, 6).copy()
    pixels[..., :3] = rgb
    from array import array

    data = array("d")
    data.frombytes(pixels.tobytes())
    return Frame(scene.render.width, scene.render.height, data)

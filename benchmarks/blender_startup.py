"""The Blender import into a real file: Blender's default startup file (Cube, Light, Camera), each
scene imported with the defaults (a scene of its own) and into the startup scene, rendered as the
marcher, beside the marcher's own picture.

    .venv/bin/python benchmarks/blender_startup.py [--size 160x120] [--samples 16] [--markdown FILE]

Runs in the main environment (the marcher: ``raymarch render --engine gl`` as a process, and
OpenImageIO) and drives the Blender environment (.venv-blender, or $RAYMARCH_BLENDER_PYTHON) as a
process for the import and the render.  Prints, per scene and way in, the mean absolute difference
in 1/255 steps and the share of pixels whose largest channel is over 8/255 off.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from reference_speed import machine  # noqa: E402

from raymarch_core.image import read_image  # noqa: E402
from raymarch_core.limits import parse_size  # noqa: E402

SCENES = ["lesson3/shadows", "lesson3/soft_shadows", "lesson5/sphere_difference_cube"]
BLENDER_SIDE = """
import sys
sys.path.insert(0, sys.argv[1])
import bpy
from blender_addon import build, headless, marcher
from raymarch_core.scene import load_scene

path, into, out, width, height, samples = sys.argv[2:8]
bpy.ops.wm.read_factory_settings(use_empty=False)  # the startup file: Cube, Light, Camera
options = build.Options(into=into)
build.import_scene(path, bpy.context.scene, options=options)
headless.render_settings(options.scene, load_scene(path), "CYCLES", int(samples), (int(width), int(height)))
marcher.save_png(marcher.render_as_marcher(options.scene), out, options.scene)
"""


def pixels(path: Path) -> np.ndarray:
    return read_image(path)[0][:, :, :3].astype(int)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", default="160x120")
    parser.add_argument("--samples", type=int, default=16)
    parser.add_argument("--markdown")
    args = parser.parse_args()
    width, height = parse_size(args.size)
    blender = os.environ.get("RAYMARCH_BLENDER_PYTHON") or str(ROOT / ".venv-blender" / "bin" / "python")
    lines = [f"Machine: {machine()}; Cycles on the CPU, {args.samples} samples a pass, {args.size}.", "",
             "| scene | imported into | mean /255 | over 8/255 |", "|---|---|---:|---:|"]
    with tempfile.TemporaryDirectory() as scratch:
        for name in SCENES:
            scene = ROOT / "scenes" / f"{name}.toml"
            reference = Path(scratch) / "marcher.png"
            subprocess.run([sys.executable, "-m", "raymarch_core", "render", str(scene), "-o", str(reference),
                            "--engine", "gl", "--size", args.size], check=True, capture_output=True)
            for into, what in (("AUTO", "its own scene (the default)"), ("CURRENT", "the startup scene")):
                out = Path(scratch) / f"{into}.png"
                subprocess.run([blender, "-c", BLENDER_SIDE, str(ROOT), str(scene), into, str(out), str(width),
                                str(height), str(args.samples)], check=True, capture_output=True)
                d = np.abs(pixels(reference) - pixels(out))
                lines.append(f"| {name} | {what} | {d.mean():.2f} | {100 * (d.max(axis=2) > 8).mean():.1f}% |")
                print(lines[-1], flush=True)
    if args.markdown:
        Path(args.markdown).write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()

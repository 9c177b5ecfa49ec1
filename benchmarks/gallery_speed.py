"""The scenes beyond the seed (lesson 6's, and scenes/gallery: the new shapes, operators, repeat
with ambient occlusion, anti-aliasing) beside a lesson scene, measured side by side in one run: the
reference's pixels per second (one process and all cores) and the gl engine's frame time at
640x480 (Mesa llvmpipe here, or the machine's GPU).

    python benchmarks/gallery_speed.py [--size WxH] [--repeats N] [--markdown FILE]
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from reference_speed import best_time, machine, scenes_of  # noqa: E402

from raymarch_core.engines import gl  # noqa: E402
from raymarch_core.limits import parse_size  # noqa: E402
from raymarch_core.paths import SCENES, lesson_scenes  # noqa: E402
from raymarch_core.scene import load_scene  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", default="160x120", help="the reference's size (default 160x120)")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--markdown")
    args = parser.parse_args()
    width, height = parse_size(args.size)
    cores = os.cpu_count() or 1
    paths = [next(p for p in lesson_scenes() if p.stem == "soft_shadows"), *scenes_of("6"),
             *sorted((SCENES / "gallery").glob("*.toml"))]
    lines = [f"Machine: {machine()}; GL: {gl.renderer_name()}.", "",
             f"| scene | samples | reference px/s, 1 process ({args.size}) | px/s, {cores} processes | "
             "gl frame at 640x480 |", "|---|---:|---:|---:|---:|"]
    for path in paths:
        scene = load_scene(path).with_render(width=width, height=height)
        one = best_time(scene, 1, args.repeats)
        many = best_time(scene, cores, args.repeats)
        frame = gl.frame_time(scene.with_render(width=640, height=480), repeats=5)
        passes = scene.render.samples ** 2  # gl draws one pass per sub-pixel offset
        lines.append(f"| {path.parent.name}/{path.stem} | {scene.render.samples} | {width * height / one:,.0f} | "
                     f"{width * height / many:,.0f} | {1000 * frame * passes:.1f} ms |")
        print(lines[-1], flush=True)
    if args.markdown:
        Path(args.markdown).write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()

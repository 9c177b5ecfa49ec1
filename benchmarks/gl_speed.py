"""The GLSL fast path against the reference, and what specialising the shader buys.

    python benchmarks/gl_speed.py [--markdown FILE] [--quick]

1. Every lesson scene at its own size: the reference in one process and the gl
   engine (float32, read-back included), side by side, in pixels per second; and
   the gl drawing rate at 1920x1080, where its fixed costs weigh least.
2. gl frame time (draw + finish, no read-back) at 640x480 and 1920x1080.
3. The specialised shader against two general ones that render the same image:
   every feature compiled in and picked by uniforms ("branching"), and every stage
   computed on every hit before one is kept ("eager").
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from general_shaders import Branching, Eager  # noqa: E402
from reference_speed import machine, scenes_of  # noqa: E402

from raymarch_core.engines import gl  # noqa: E402
from raymarch_core.render import render  # noqa: E402
from raymarch_core.scene import load_scene  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--markdown", help="also write the tables to this Markdown file")
    parser.add_argument("--quick", action="store_true", help="fewer repeats, and no 1920x1080")
    args = parser.parse_args()
    repeats = 2 if args.quick else 5
    out: list[str] = [f"Machine: {machine()}; GL: {gl.renderer_name()}.", ""]

    def emit(line: str = "") -> None:
        print(line)
        out.append(line)

    emit("| scene | size | reference px/s (1 process) | gl px/s (with read-back) | ratio | "
         "gl px/s (drawing 1920x1080) | ratio |")
    emit("|---|---|---:|---:|---:|---:|---:|")
    for path in scenes_of("1-5"):
        scene = load_scene(path)
        pixels = scene.render.width * scene.render.height
        start = time.perf_counter()
        render(scene, workers=1)
        reference = pixels / (time.perf_counter() - start)
        _, seconds = gl.time_gl(scene, repeats=repeats)
        drawn = gl.frame_time(scene.with_render(width=1920, height=1080), repeats=repeats)
        rate = 1920 * 1080 / drawn
        emit(f"| {path.parent.name}/{path.stem} | {scene.render.width}x{scene.render.height} | {reference:,.0f} | "
             f"{pixels / seconds:,.0f} | {pixels / seconds / reference:,.0f}x | {rate:,.0f} | "
             f"{rate / reference:,.0f}x |")

    sizes = [(640, 480)] if args.quick else [(640, 480), (1920, 1080)]
    emit()
    emit("| scene | " + " | ".join(f"frame at {w}x{h}" for w, h in sizes) + " | fps at 640x480 |")
    emit("|---|" + "---:|" * (len(sizes) + 1))
    for path in scenes_of("1-5"):
        scene = load_scene(path)
        times = [gl.frame_time(scene.with_render(width=w, height=h), repeats=repeats) for w, h in sizes]
        emit(f"| {path.parent.name}/{path.stem} | " + " | ".join(f"{1000 * t:.1f} ms" for t in times)
             + f" | {1 / times[0]:.0f} |")

    emit()
    emit("| scene (640x480) | specialised | every feature, branching | ratio | every feature, eager | ratio |")
    emit("|---|---:|---:|---:|---:|---:|")
    for path in scenes_of("1-5"):
        scene = load_scene(path).with_render(width=640, height=480)
        special = gl.frame_time(scene, repeats=repeats)
        branching = gl.frame_time(scene, repeats=repeats, generator=Branching)
        eager = gl.frame_time(scene, repeats=repeats, generator=Eager)
        emit(f"| {path.parent.name}/{path.stem} | {1000 * special:.2f} ms | {1000 * branching:.2f} ms | "
             f"{branching / special:.2f}x | {1000 * eager:.2f} ms | {eager / special:.2f}x |")
    if args.markdown:
        Path(args.markdown).write_text("\n".join(out) + "\n")


if __name__ == "__main__":
    main()

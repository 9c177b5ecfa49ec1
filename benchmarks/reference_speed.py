"""Pixels per second of the reference marcher on each lesson scene, one process and all cores.

    python benchmarks/reference_speed.py [--repeats N] [--size WxH] [--lessons 1-5|6|all] [--markdown FILE]

Each scene is rendered at its own size (or --size), first in one process, then
with every core, side by side, the best of --repeats runs each.  The figures go to
stdout, and with --markdown as a table for docs/PERFORMANCE.md.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from raymarch_core.limits import parse_size  # noqa: E402
from raymarch_core.paths import lesson_scenes  # noqa: E402
from raymarch_core.render import render  # noqa: E402
from raymarch_core.scene import load_scene  # noqa: E402


def best_time(scene, workers: int, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        render(scene, workers=workers)
        times.append(time.perf_counter() - start)
    return min(times)


def add_lessons_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--lessons", default="1-5",
                        help="whose scenes: 1-5 (the seed's lessons, default: docs/PERFORMANCE.md's goals are "
                             "theirs), 6 (lesson 6, beyond the seed, which has its own figures), or all")


def lesson_numbers(lessons: str) -> range:
    """The lessons of --lessons: "all", one lesson "6", or a range "1-5"."""
    if lessons == "all":
        return range(1, 100)
    first, _, last = lessons.partition("-")
    return range(int(first), int(last or first) + 1)


def scenes_of(lessons: str) -> list[Path]:
    """The lesson scenes of --lessons."""
    wanted = {f"lesson{n}" for n in lesson_numbers(lessons)}
    return [path for path in lesson_scenes() if path.parent.name in wanted]


def machine() -> str:
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{cpu}, {os.cpu_count()} cores, Python {platform.python_version()}, {platform.system()}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--size", help="render every scene at WxH instead of its own size")
    parser.add_argument("--markdown", help="also write the table to this Markdown file")
    add_lessons_option(parser)
    args = parser.parse_args()
    cores = os.cpu_count() or 1
    rows = []
    print(f"machine: {machine()}")
    print(f"{'scene':<34} {'size':>9} {'1 proc px/s':>12} {f'{cores} procs px/s':>13} {'speed-up':>9} {'time':>7}")
    for path in scenes_of(args.lessons):
        scene = load_scene(path)
        if args.size:
            w, h = parse_size(args.size)
            scene = scene.with_render(width=w, height=h)
        pixels = scene.render.width * scene.render.height
        one = best_time(scene, 1, args.repeats)
        many = best_time(scene, cores, args.repeats)
        row = (f"{path.parent.name}/{path.stem}", f"{scene.render.width}x{scene.render.height}",
               pixels / one, pixels / many, one / many, many)
        rows.append(row)
        print(f"{row[0]:<34} {row[1]:>9} {row[2]:>12,.0f} {row[3]:>13,.0f} {row[4]:>8.2f}x {row[5]:>6.2f}s")
    if args.markdown:
        lines = [f"Machine: {machine()}.", "",
                 f"| scene | size | px/s, 1 process | px/s, {cores} processes | speed-up | time, {cores} processes |",
                 "|---|---|---:|---:|---:|---:|"]
        lines += [f"| {r[0]} | {r[1]} | {r[2]:,.0f} | {r[3]:,.0f} | {r[4]:.2f}x | {r[5]:.2f} s |" for r in rows]
        lines.append(f"| all {len(rows)} | | | | | {sum(r[5] for r in rows):.2f} s |")
        Path(args.markdown).write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()

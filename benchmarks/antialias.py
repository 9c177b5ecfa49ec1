"""Anti-aliasing against the truth: the edge profile of a sphere.  For each N, the mean and
largest |coverage - true coverage| over the silhouette's pixels, the true coverage from 32 x 32
exact ray casts per pixel (raymarch_core/checks/coverage.py), and the reference's time.

    python benchmarks/antialias.py [--size WxH] [--markdown FILE]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from reference_speed import machine  # noqa: E402

from raymarch_core.checks.coverage import coverage_error, edge_pixels, true_coverage  # noqa: E402
from raymarch_core.limits import parse_size  # noqa: E402
from raymarch_core.paths import lesson_scenes  # noqa: E402
from raymarch_core.render import render  # noqa: E402
from raymarch_core.scene import load_scene  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", default="96x72")
    parser.add_argument("--markdown")
    args = parser.parse_args()
    width, height = parse_size(args.size)
    path = next(p for p in lesson_scenes() if p.stem == "sphere_mask")
    scene = load_scene(path).with_render(width=width, height=height)
    pixels = edge_pixels(scene)
    truth = {p: true_coverage(scene, *p, fine=32) for p in pixels}
    lines = [f"Machine: {machine()}; lesson1/sphere_mask at {args.size}, {len(pixels)} silhouette pixels.", "",
             "| samples | rays a pixel | mean coverage error | largest | reference time |",
             "|---:|---:|---:|---:|---:|"]
    for n in (1, 2, 4, 8):
        start = time.perf_counter()
        render(scene.with_render(samples=n), workers=1)
        seconds = time.perf_counter() - start
        mean, worst = coverage_error(scene, n, pixels, truth)
        lines.append(f"| {n} | {n * n} | {mean:.4f} | {worst:.3f} | {seconds:.2f} s |")
        print(lines[-1], flush=True)
    if args.markdown:
        Path(args.markdown).write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()

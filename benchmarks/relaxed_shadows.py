"""Shadow rays with over-relaxation (light.relaxed_shadow): the shadow evaluations per pixel
with relaxation set, against the same scene's plain shadow rays, and how far the picture
moves, on the lesson scenes with shadows.

    python benchmarks/relaxed_shadows.py [--size WxH] [--relaxation OMEGA] [--markdown FILE]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402
from reference_speed import machine, scenes_of  # noqa: E402

from raymarch_core.checks import cost  # noqa: E402
from raymarch_core.image import frame_array  # noqa: E402
from raymarch_core.limits import parse_size  # noqa: E402
from raymarch_core.render import Parts, render  # noqa: E402
from raymarch_core.scene import load_scene  # noqa: E402


def shadow_evaluations(scene, relaxed: bool) -> float:
    return float(cost.reference_costs(scene, relaxed_shadows=relaxed)[..., 2].mean())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", default="160x120")
    parser.add_argument("--relaxation", type=float, default=1.6)
    parser.add_argument("--markdown")
    args = parser.parse_args()
    width, height = parse_size(args.size)
    lines = [f"Machine: {machine()}; {args.size}; relaxation = {args.relaxation}.", "",
             "| scene | shadow evaluations per pixel, plain rays | relaxed rays | change | "
             "largest colour change | pixels over 1/255 |", "|---|---:|---:|---:|---:|---:|"]
    for path in scenes_of("1-5"):
        scene = load_scene(path).with_render(width=width, height=height, relaxation=args.relaxation)
        if not scene.lights or scene.render.shadows == "none":
            continue
        plain, relaxed = shadow_evaluations(scene, False), shadow_evaluations(scene, True)
        a = frame_array(render(scene))
        b = frame_array(render(scene, parts=Parts(relaxed_shadow=None)))
        gap = np.abs(a[..., :3] - b[..., :3]).max(axis=2)
        lines.append(f"| {path.parent.name}/{path.stem} | {plain:.1f} | {relaxed:.1f} | "
                     f"{100 * (relaxed / plain - 1):+.0f}% | {gap.max():.3f} | {100 * (gap > 1 / 255).mean():.2f}% |")
        print(lines[-1], flush=True)
    if args.markdown:
        Path(args.markdown).write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()

"""Reference against gl on every scene, in both precisions: the table of docs/PARITY.md.

    python benchmarks/parity_table.py [--size WxH] [--only GLOB] [--markdown FILE]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from reference_speed import machine  # noqa: E402

from raymarch_core.checks.compare import compare_frames  # noqa: E402
from raymarch_core.engines import gl  # noqa: E402
from raymarch_core.limits import parse_size  # noqa: E402
from raymarch_core.render import render  # noqa: E402
from raymarch_core.scene import load_scene  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", help="WxH instead of each scene's own size")
    parser.add_argument("--markdown", help="also write the table to this Markdown file")
    parser.add_argument("--only", default="*/*.toml", help="the scenes under scenes/, as a glob (default: all)")
    args = parser.parse_args()
    lines = [f"Machine: {machine()}; GL: {gl.renderer_name()}.", "",
             "| scene | size | precision | max \\|diff\\| (R, G, B) | % over 1/255 | PSNR | hit/miss | "
             "max \\|dZ\\| | disagreeing in band / outside | max outside band | result |",
             "|---|---|---|---|---:|---:|---:|---:|---:|---:|---|"]
    print(lines[0])
    for path in sorted((ROOT / "scenes").glob(args.only)):
        scene = load_scene(path)
        if args.size:
            w, h = parse_size(args.size)
            scene = scene.with_render(width=w, height=h)
        reference = render(scene)
        for precision in ("single", "double"):
            c, _ = compare_frames(reference, gl.render_gl(scene, precision), precision,
                                  scene.render.shading == "steps")
            row = (f"| {path.parent.name}/{path.stem} | {c.width}x{c.height} | {precision} | "
                   + ", ".join(f"{v:.1e}" for v in c.channel_max)
                   + f" | {100 * c.fraction_over:.3f} | {c.psnr:.0f} dB | {c.hit_disagreements} | "
                   f"{c.depth_max:.1e} | {c.disagree_in_band} / {c.disagree_outside_band} | "
                   f"{c.max_outside_band:.1e} | {'pass' if c.passed else 'FAIL'} |")
            print(row)
            lines.append(row)
    if args.markdown:
        Path(args.markdown).write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()

"""The marcher against Blender (Cycles, "match the marcher" look), per lesson scene.

    python benchmarks/blender_look.py [--size 320x240] [--markdown docs/BLENDER-look.md]

Runs `raymarch compare SCENE --against blender` on every lesson scene, one after the
other on this machine, and prints the table of docs/BLENDER.md: the mean absolute sRGB
difference (in 1/255 steps), the share of pixels over 8/255 outside the 1-pixel
silhouette band, and where those come from.  The side-by-side pictures (marcher |
Blender | mesh depth against marched depth) are copied to docs/images/blender/.
"""

from __future__ import annotations

import argparse
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
LOOK = re.compile(r"look +mean \|marcher - Blender\| ([0-9.]+)/255; over 8/255 off the silhouette band: "
                  r"([0-9.]+)% of pixels(?: \((.*)\))?")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", default="320x240")
    parser.add_argument("--images", default=str(ROOT / "docs" / "images" / "blender"))
    args = parser.parse_args()
    images = Path(args.images)
    images.mkdir(parents=True, exist_ok=True)
    rows = []
    print("| scene | shading | mean /255 | over 8/255 | where | time |\n|---|---|---:|---:|---|---:|")
    for scene in sorted((ROOT / "scenes").glob("lesson*/*.toml")):
        shading = re.search(r'shading = "(\w+)"', scene.read_text())
        with tempfile.TemporaryDirectory() as out:
            start = time.perf_counter()
            result = subprocess.run([sys.executable, "-m", "raymarch_core", "compare", str(scene), "--against",
                                     "blender", "--size", args.size, "-o", out], capture_output=True, text=True,
                                    cwd=ROOT)
            seconds = time.perf_counter() - start
            found = LOOK.search(result.stdout)
            if result.returncode or not found:
                print(f"{scene}: failed\n{result.stdout}\n{result.stderr}", file=sys.stderr)
                return 1
            shutil.copy(Path(out) / "side_by_side.png", images / f"{scene.parent.name}-{scene.stem}.png")
        mean, over, where = float(found[1]), float(found[2]), found[3] or ""
        rows.append((scene, mean, over))
        print(f"| {scene.parent.name}/{scene.stem} | {shading[1] if shading else 'lit'} | {mean:.2f} | {over:.2f}% | "
              f"{where} | {seconds:.0f} s |", flush=True)
    lit = [r for r in rows if 'shading = "lit"' in r[0].read_text()]
    print(f"\nlit scenes: worst mean {max(r[1] for r in lit):.2f}/255 (target 4)")
    return 0


if __name__ == "__main__":
    sys.exit(main())

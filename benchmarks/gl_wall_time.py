"""Wall time of `raymarch render --engine gl` at a large size, against the GPU's draw time
and the PNG encode: how much the command adds to the work it must do.

    python benchmarks/gl_wall_time.py [--scene scenes/lesson4/mirrors.toml] [--size 2560x1920]
                                      [--before OTHER_CHECKOUT]

Each checkout (this one, and --before if given: an older commit checked out elsewhere)
runs the command three times, side by side in one run; the best wall time is printed
beside this checkout's draw time (gl.frame_time: the draw alone, waiting for the GPU,
no read-back) and encode time (write_frame of the rendered frame to PNG).
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))


def wall(checkout: Path, scene: Path, size: str, repeats: int = 3) -> float:
    best = float("inf")
    with tempfile.TemporaryDirectory() as scratch:
        for _ in range(repeats):
            start = time.perf_counter()
            subprocess.run([sys.executable, "-m", "raymarch_core", "render", str(scene), "-o",
                            str(Path(scratch) / "a.png"), "--engine", "gl", "--size", size], cwd=checkout,
                           check=True, capture_output=True)
            best = min(best, time.perf_counter() - start)
    return best


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scene", default=str(ROOT / "scenes" / "lesson4" / "mirrors.toml"))
    parser.add_argument("--size", default="2560x1920")
    parser.add_argument("--before", help="another checkout to time the same way")
    args = parser.parse_args()
    from raymarch_core.commands.common import parse_size
    from raymarch_core.engines import gl
    from raymarch_core.image import write_frame
    from raymarch_core.scene import load_scene

    w, h = parse_size(args.size)
    scene = load_scene(args.scene).with_render(width=w, height=h)
    draw = gl.frame_time(scene, repeats=3)
    frame = gl.render_gl(scene)
    encode = float("inf")
    with tempfile.TemporaryDirectory() as scratch:
        for _ in range(3):  # the best of three: the first pays for loading OpenImageIO
            start = time.perf_counter()
            write_frame(frame, Path(scratch) / "a.png")
            encode = min(encode, time.perf_counter() - start)
    print(f"{Path(args.scene).name} at {args.size} on {gl.renderer_name()}")
    print(f"GPU draw {draw:.3f} s, PNG encode {encode:.3f} s: together {draw + encode:.3f} s")
    for label, checkout in (("before", args.before), ("after", str(ROOT))):
        if checkout:
            seconds = wall(Path(checkout), Path(args.scene).resolve(), args.size)
            print(f"{label:<7} raymarch render --engine gl: {seconds:.3f} s wall, "
                  f"{seconds / (draw + encode):.2f}x the draw plus the encode")
    return 0


if __name__ == "__main__":
    sys.exit(main())

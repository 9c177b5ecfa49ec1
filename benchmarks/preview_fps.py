"""Frame time of `raymarch preview` in a real window at 640x480, on each lesson scene.

    python benchmarks/preview_fps.py [--markdown FILE] [--frames N]

Starts Xvfb (Mesa llvmpipe renders the window's GL), runs the preview with
``--benchmark N`` on every lesson scene (the scene pass, the display pass and the
overlay, drawn and finished), and prints the mean and median frame time.
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from reference_speed import machine  # noqa: E402

from raymarch_core.cli import lesson_scenes  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--markdown")
    parser.add_argument("--frames", type=int, default=30)
    args = parser.parse_args()
    number = next(n for n in range(120, 200) if not Path(f"/tmp/.X{n}-lock").exists())
    server = subprocess.Popen(["Xvfb", f":{number}", "-screen", "0", "1024x768x24", "-nolisten", "tcp"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    time.sleep(1.0)
    env = dict(os.environ, DISPLAY=f":{number}")
    lines = [f"Machine: {machine()}; Xvfb, Mesa llvmpipe.", "",
             "| scene | mean frame | median frame | fps (from the median) |", "|---|---:|---:|---:|"]
    try:
        for path in lesson_scenes():
            out = subprocess.run([sys.executable, "-m", "raymarch_core", "preview", str(path), "--size", "640x480",
                                  "--benchmark", str(args.frames), "-o", "/tmp/preview-bench"], env=env, cwd=ROOT,
                                 capture_output=True, text=True, timeout=300).stdout
            found = re.search(r"frame time ([\d.]+) ms mean, ([\d.]+) ms median", out)
            mean, median = (float(v) for v in found.groups())
            lines.append(f"| {path.parent.name}/{path.stem} | {mean:.1f} ms | {median:.1f} ms | {1000 / median:.0f} |")
            print(lines[-1], flush=True)
    finally:
        server.terminate()
    if args.markdown:
        Path(args.markdown).write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()

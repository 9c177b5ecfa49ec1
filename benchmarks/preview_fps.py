"""Frame time of `raymarch preview` in a real window at 640x480, on each lesson scene:
the full still frame and a drag frame, side by side, and the CPU an idle window uses.

    python benchmarks/preview_fps.py [--markdown FILE] [--frames N] [--runs R] [--baseline DIR] [--lessons 1-5|6|all]

Starts Xvfb (Mesa llvmpipe renders the window's GL), runs the preview with
``--benchmark N`` (full frames) and ``--benchmark-drag N`` (every frame a drag step, at
the drag's lower resolution) on every lesson scene (the scene pass, the display pass
and the overlay, drawn and finished), and prints the median frame time of each (an
anti-aliased scene's still frame adds one pass: the time until every pass is in is its
own column); then
opens one window, leaves it idle for 5 s and reads its CPU time from /proc.  With
--baseline DIR (another checkout, e.g. a git worktree of an older commit), its still
frame is measured too, in the same run.  With --runs R, each figure is the median of R
windows, the checkouts' taken in turns (the machine's speed drifts by a fifth and more
from minute to minute).
"""

from __future__ import annotations

import argparse
import os
import re
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from reference_speed import add_lessons_option, machine, scenes_of  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--markdown")
    parser.add_argument("--frames", type=int, default=30)
    parser.add_argument("--runs", type=int, default=1, help="windows per figure, their median")
    parser.add_argument("--baseline", help="another checkout whose still frames to measure beside these")
    add_lessons_option(parser)
    args = parser.parse_args()
    number = next(n for n in range(120, 200) if not Path(f"/tmp/.X{n}-lock").exists())
    server = subprocess.Popen(["Xvfb", f":{number}", "-screen", "0", "1024x768x24", "-nolisten", "tcp"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    time.sleep(1.0)
    env = dict(os.environ, DISPLAY=f":{number}")
    lines = [f"Machine: {machine()}; Xvfb, Mesa llvmpipe; median of {args.runs} window(s) a figure.", "",
             "| scene | still frame (median) | fps | anti-aliased picture complete | drag frame (median) | at | fps |"
             + (" baseline still frame | fps |" if args.baseline else ""),
             "|---|---:|---:|---:|---:|---|---:|" + ("---:|---:|" if args.baseline else "")]

    def frame(path: Path, option: str, root: Path = ROOT) -> tuple[float, str, float | None]:
        out = subprocess.run([sys.executable, "-m", "raymarch_core", "preview", str(path), "--size", "640x480",
                              option, str(args.frames), "-o", "/tmp/preview-bench"],
                             env=dict(env, PYTHONPATH=str(root)), cwd=root, capture_output=True, text=True,
                             timeout=300).stdout
        found = re.search(r"frame time ([\d.]+) ms mean, ([\d.]+) ms median over \d+ frames at (\S+)", out)
        whole = re.search(r"anti-aliased picture .* complete in ([\d.]+) ms", out)
        return float(found.group(2)), found.group(3), float(whole.group(1)) if whole else None

    try:
        for path in scenes_of(args.lessons):
            stills, drags, olds = [], [], []
            for _ in range(args.runs):
                stills.append(frame(path, "--benchmark"))
                drags.append(frame(path, "--benchmark-drag"))
                if args.baseline:
                    olds.append(frame(path, "--benchmark", Path(args.baseline))[0])
            still = statistics.median(s[0] for s in stills)
            wholes = [s[2] for s in stills if s[2] is not None]
            whole = statistics.median(wholes) if wholes else None
            drag, size = sorted(d[:2] for d in drags)[len(drags) // 2]
            lines.append(f"| {path.parent.name}/{path.stem} | {still:.1f} ms | {1000 / still:.0f} | "
                         f"{f'{whole:.0f} ms' if whole else ''} | {drag:.1f} ms | {size} | {1000 / drag:.0f} |")
            if args.baseline:
                old = statistics.median(olds)
                lines[-1] += f" {old:.1f} ms | {1000 / old:.0f} |"
            print(lines[-1], flush=True)
        lines += ["", idle(env)]
        print(lines[-1])
    finally:
        server.terminate()
    if args.markdown:
        Path(args.markdown).write_text("\n".join(lines) + "\n")


def idle(env: dict) -> str:
    """CPU seconds an idle preview window uses over 5 s."""
    scene = ROOT / "scenes" / "lesson5" / "smooth_blend.toml"
    window = subprocess.Popen([sys.executable, "-m", "raymarch_core", "preview", str(scene), "--size", "640x480",
                               "-o", "/tmp/preview-bench"], env=env, cwd=ROOT, stdout=subprocess.PIPE,
                              stderr=subprocess.DEVNULL, text=True)
    try:
        time.sleep(5.0)  # it starts and draws its first frame

        def cpu() -> float:
            fields = Path(f"/proc/{window.pid}/stat").read_text().rsplit(")", 1)[1].split()
            return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")

        before = cpu()
        time.sleep(5.0)
        used = cpu() - before
    finally:
        window.terminate()
        window.wait(20)
    return (f"An idle window (lesson5/smooth_blend, 640x480) used {used:.2f} s of CPU in 5 s "
            f"({100 * used / 5:.1f}%).")


if __name__ == "__main__":
    main()

"""One scene in one process, this checkout beside another: the reference's render time of
each named scene, the two checkouts taken in turns so both meet the same machine, median of
--runs each, and their ratio.

    python benchmarks/scene_time.py --baseline DIR [--runs 3] [--markdown FILE] lesson6/antialias ...

DIR is another checkout (e.g. a git worktree of an older commit); each scene is named as
its lesson folder and stem under scenes/, and rendered at its own size with one worker, in a
fresh process of the checkout it is timed in.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from reference_speed import machine  # noqa: E402

TIMED = """
import sys, time
from raymarch_core.render import render
from raymarch_core.scene import load_scene
scene = load_scene(sys.argv[1])
start = time.perf_counter()
render(scene, workers=1)
print(time.perf_counter() - start)
"""


def seconds(root: Path, scene: str) -> float:
    """One render of scenes/SCENE.toml by the checkout at root, in a process of its own."""
    result = subprocess.run([sys.executable, "-c", TIMED, str(root / "scenes" / f"{scene}.toml")], cwd=root,
                            env=dict(os.environ, PYTHONPATH=str(root)), capture_output=True, text=True, check=True)
    return float(result.stdout)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenes", nargs="+", metavar="SCENE", help="e.g. lesson6/antialias")
    parser.add_argument("--baseline", required=True, help="another checkout whose render to time beside this one")
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--markdown")
    args = parser.parse_args()
    roots = {"now": ROOT, "before": Path(args.baseline).resolve()}
    times: dict[tuple[str, str], list[float]] = {}
    for run in range(args.runs):
        for name, root in roots.items():
            for scene in args.scenes:
                times.setdefault((name, scene), []).append(seconds(root, scene))
        print(f"run {run + 1} of {args.runs} done", flush=True)
    lines = [f"Machine: {machine()}; one process, median of {args.runs} runs.", "",
             "| scene | now | before | ratio |", "|---|---:|---:|---:|"]
    for scene in args.scenes:
        now, before = (statistics.median(times[(name, scene)]) for name in roots)
        lines.append(f"| {scene} | {now:.2f} s | {before:.2f} s | {now / before:.2f} |")
    print("\n".join(lines))
    if args.markdown:
        Path(args.markdown).write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()

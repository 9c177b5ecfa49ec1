"""Primitive SDF evaluations per pixel on every lesson scene, per phase, counted by both
engines (raymarch_core/checks/cost.py): the figure a faster march is judged by.  Each
scene is counted as it is, and in the same run without the steps along its half-spaces and
boxes (along.py), without those or the escapes of primary, shadow and bounce rays (escape.py),
and without any of them or culling (cull.py): the baseline column.  With --baseline DIR
(another checkout, e.g. a git worktree of an older commit), that checkout's reference
counts each scene too, in the same run.

    python benchmarks/evaluations.py [--size WxH] [--lessons 1-5|6|all] [--markdown FILE] [--baseline DIR]
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from reference_speed import add_lessons_option, machine, scenes_of  # noqa: E402

from raymarch_core import along, escape  # noqa: E402
from raymarch_core.checks.cost import gl_costs, reference_costs, summary  # noqa: E402
from raymarch_core.compile import scene_root  # noqa: E402
from raymarch_core.csg import Union  # noqa: E402
from raymarch_core.engines.gl import forget_programs, time_gl  # noqa: E402
from raymarch_core.limits import parse_size  # noqa: E402
from raymarch_core.scene import load_scene  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", default="160x120")
    parser.add_argument("--markdown")
    parser.add_argument("--baseline", help="another checkout whose reference counts to show beside these")
    add_lessons_option(parser)
    args = parser.parse_args()
    width, height = parse_size(args.size)
    paths = scenes_of(args.lessons)
    theirs_then = checkout_totals(Path(args.baseline), paths, width, height) if args.baseline else None
    extra = " baseline checkout |" if theirs_then else ""
    lines = [f"Machine: {machine()}; {args.size}; mean evaluations per pixel (95th percentile of the total).", "",
             "| scene | primary | normal | shadow | reflection | total (reference) | p95 | total (gl) | "
             "without along steps | without those or escapes | baseline: without those or culling | change |"
             + extra, "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|" + ("---:|" if extra else "")]
    totals, befores = [], []
    for path in paths:
        scene = load_scene(path).with_render(width=width, height=height)
        ours = summary(reference_costs(scene))
        theirs = summary(gl_costs(scene))
        with no_plane_steps():
            no_steps = summary(reference_costs(scene))[-1][1]
            with no_escapes():
                culled_only = summary(reference_costs(scene))[-1][1]
                with no_culling():
                    before = summary(reference_costs(scene))[-1][1]
        totals.append(ours[-1][1])
        befores.append(before)
        then = f" {theirs_then[str(path)]:.1f} |" if theirs_then else ""
        lines.append(f"| {path.parent.name}/{path.stem} | " + " | ".join(f"{mean:.1f}" for _, mean, _ in ours[:4])
                     + f" | {ours[-1][1]:.1f} | {ours[-1][2]:.0f} | {theirs[-1][1]:.1f} | {no_steps:.1f} | "
                     f"{culled_only:.1f} | {before:.1f} | {100 * (ours[-1][1] / before - 1):+.0f}% |" + then)
        print(lines[-1], flush=True)
    mean, mean_before = sum(totals) / len(totals), sum(befores) / len(befores)
    ratio = sum(t / b for t, b in zip(totals, befores, strict=True)) / len(totals)
    then = f" {sum(theirs_then.values()) / len(theirs_then):.1f} |" if theirs_then else ""
    lines.append(f"| mean over the lesson scenes | | | | | {mean:.1f} | | | | | {mean_before:.1f} | "
                 f"{100 * (mean / mean_before - 1):+.0f}% ({100 * mean / mean_before:.0f}% of the baseline) |" + then)
    lines.append(f"| mean of the per-scene changes | | | | | | | | | | | {100 * (ratio - 1):+.0f}% |"
                 + (" |" if then else ""))
    print(lines[-2], lines[-1], sep="\n")
    lines += ["", "The gl engine's frame at 640x480 (Mesa llvmpipe, best of 5, read-back included) on the scenes "
              "that cull, escape or step along a plane or a box, measured side by side:", "",
              "| scene | now | without along steps or escapes | without those or culling | change |",
              "|---|---:|---:|---:|---:|"]
    for path in scenes_of(args.lessons):
        scene = load_scene(path).with_render(width=640, height=480)
        root = scene_root(scene)
        if (getattr(root, "cull_plan", lambda: None)() is None and escape.plan(scene) is None
                and along.split(scene) is None):
            continue
        times = []
        for switches in ((), (no_plane_steps, no_escapes), (no_plane_steps, no_escapes, no_culling)):
            with contextlib.ExitStack() as stack:
                for switch in switches:
                    stack.enter_context(switch())
                forget_programs()
                times.append(time_gl(scene, repeats=5)[1])
        lines.append(f"| {path.parent.name}/{path.stem} | {1000 * times[0]:.1f} ms | {1000 * times[1]:.1f} ms | "
                     f"{1000 * times[2]:.1f} ms | {100 * (times[0] / times[2] - 1):+.0f}% |")
        print(lines[-1], flush=True)
    if args.markdown:
        Path(args.markdown).write_text("\n".join(lines) + "\n")


@contextlib.contextmanager
def replaced(owner, name: str, value):
    """``owner.name`` is ``value`` for the block, then what it was."""
    keep = getattr(owner, name)
    setattr(owner, name, value)
    try:
        yield
    finally:
        setattr(owner, name, keep)


def no_culling():
    """Every union folded plainly, as before cull.py."""
    return replaced(Union, "cull_plan", lambda self: None)


def no_plane_steps():
    """Every ray marched with the lesson's plain step (no steps along planes or boxes), as before along.py."""
    return replaced(along, "split", lambda scene: None)


BASELINE_COUNT = """
import json, sys
from raymarch_core.checks.cost import reference_costs, summary
from raymarch_core.scene import load_scene
width, height = int(sys.argv[1]), int(sys.argv[2])
print(json.dumps({path: summary(reference_costs(load_scene(path).with_render(width=width, height=height)))[-1][1]
                  for path in sys.argv[3:]}))
"""


def checkout_totals(root: Path, paths: list[Path], width: int, height: int) -> dict[str, float]:
    """The mean total evaluations per pixel of each scene, counted by another checkout's code
    (its checks/cost.py) on this checkout's scene files."""
    out = subprocess.run([sys.executable, "-c", BASELINE_COUNT, str(width), str(height), *map(str, paths)],
                         env=dict(os.environ, PYTHONPATH=str(root.resolve())), cwd=root, capture_output=True,
                         text=True, check=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def no_escapes():
    """Shadow, primary and bounce rays marched to the light or max_distance, as before escape.py."""
    return replaced(escape, "plan", lambda scene: None)


if __name__ == "__main__":
    main()

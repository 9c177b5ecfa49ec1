"""How long a learner waits for `raymarch lesson N --check`: the wall time of a cold process
grading the lesson's own solution at the default --size, median of --runs, for this
checkout and (with --before REV) for another commit beside it, in one run; then the start-up
of the grader's child process, and `python mymarcher.py` (the six solutions in one file)
rendering every lesson scene at 160x120.

    python benchmarks/check_speed.py [--before REV] [--runs 3] [--no-marcher | --only-marcher]
"""

from __future__ import annotations

import argparse
import ast
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from reference_speed import machine  # noqa: E402

FOLDERS = ["01_marcher", "02_sdf", "03_light_and_shadow", "04_reflection", "05_csg", "06_beyond_the_seed"]


def timed(command: list[str], root: Path, cwd: Path) -> float:
    env = dict(os.environ, PYTHONPATH=str(root))
    started = time.monotonic()
    result = subprocess.run(command, cwd=cwd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    seconds = time.monotonic() - started
    if result.returncode != 0:
        raise SystemExit(f"{' '.join(command)} failed in {root}:\n{result.stdout[-2000:]}")
    return seconds


def check_time(root: Path, lesson: int, runs: int, scratch: Path) -> tuple[float, float]:
    """(the first check, into an empty output folder; the median of ``runs`` more): the
    reference's picture is cached in the output folder after the first."""
    answer = scratch / f"answer{lesson}.py"
    shutil.copy(root / "lessons" / FOLDERS[lesson - 1] / "solution.py", answer)
    out = scratch / f"out-{root.name}-{lesson}"
    command = [sys.executable, "-m", "raymarch_core", "lesson", str(lesson), "--check", str(answer), "-o", str(out)]
    first = timed(command, root, root)
    return first, statistics.median(timed(command, root, root) for _ in range(runs))


def child_start(runs: int = 5) -> float:
    """Seconds from spawning the grader's child to its first message (Python up, the grader imported)."""
    from raymarch_core.course.sandbox import Child

    times = []
    for _ in range(runs):
        started = time.monotonic()
        child = Child({"lesson": 1, "path": str(ROOT / "lessons" / FOLDERS[0] / "solution.py"), "exercises": []})
        try:
            while "ready" not in child.next(time.monotonic() + 30):
                pass
            times.append(time.monotonic() - started)
        finally:
            child.close()
    return statistics.median(times)


def marcher_time(scratch: Path, root: Path = ROOT) -> float:
    """`python mymarcher.py`, grown with --new and filled with the six solutions' functions
    (those of ``root``, run with ``root``'s package)."""
    folder = scratch / f"me-{root.name}"
    env = dict(os.environ, PYTHONPATH=str(root))
    for n in range(1, 7):
        subprocess.run([sys.executable, "-m", "raymarch_core", "lesson", str(n), "--new", str(folder)], cwd=root,
                       check=True, stdout=subprocess.DEVNULL, env=env)
    path = folder / "mymarcher.py"
    text = path.read_text()
    from raymarch_core.course.mine import MARKER

    def functions(source: str) -> dict[str, str]:
        tree = ast.parse(source)
        return {n.name: ast.get_source_segment(source, n) for n in tree.body if isinstance(n, ast.FunctionDef)}

    helpers = []
    for folder_name in FOLDERS:
        for name, source in functions((root / "lessons" / folder_name / "solution.py").read_text()).items():
            if name in functions(text):
                text = text.replace(functions(text)[name], source)
            elif source not in helpers:
                helpers.append(source)
    path.write_text(text.replace(MARKER, "\n\n".join(helpers) + "\n\n\n" + MARKER))
    return timed([sys.executable, str(path), "160x120"], root, folder)


def reference_time(scratch: Path) -> float:
    """The same scenes drawn by the project's own marcher (`raymarch render`, both cores), for scale."""
    from raymarch_core.course.lessons import LESSONS

    scenes = [str(p) for lesson in LESSONS for p in lesson.scenes]
    out = scratch / "reference"
    out.mkdir(exist_ok=True)
    started = time.monotonic()
    for k, scene in enumerate(scenes):
        timed([sys.executable, "-m", "raymarch_core", "render", scene, "-o", str(out / f"{k}.png"), "--size",
               "160x120"], ROOT, ROOT)
    return time.monotonic() - started


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--before", metavar="REV", help="also time this commit (a git worktree of it)")
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--no-marcher", action="store_true", help="leave out the mymarcher timing")
    parser.add_argument("--only-marcher", action="store_true", help="leave out the --check timings")
    args = parser.parse_args()
    scratch = Path(tempfile.mkdtemp(prefix="check-speed-"))
    roots = {"this checkout": ROOT}
    if args.before:
        worktree = scratch / "before"
        subprocess.run(["git", "worktree", "add", "--detach", str(worktree), args.before], cwd=ROOT, check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        roots = {f"before ({args.before})": worktree, **roots}
    try:
        rows = {} if args.only_marcher else {name: [check_time(root, n, args.runs, scratch) for n in range(1, 7)]
                                              for name, root in roots.items()}
        marchers = {} if args.no_marcher else {name: marcher_time(scratch, root) for name, root in roots.items()}
    finally:
        if args.before:
            subprocess.run(["git", "worktree", "remove", "--force", str(scratch / "before")], cwd=ROOT, check=False)
    print(f"Machine: {machine()}")
    if rows:
        print_checks(rows, args.runs)
        print(f"\nthe grader's child process, from spawn to its first message: {child_start():.2f} s (median of 5)")
    if marchers:
        reference = reference_time(scratch)
        print(f"\nevery lesson scene at 160x120, drawn by the project's marcher (`raymarch render`): {reference:.1f} s")
        for name, seconds in marchers.items():
            print(f"`python mymarcher.py 160x120` (the six solutions), {name}: {seconds:.1f} s, "
                  f"{seconds / reference:.2f}x the project's")


def print_checks(rows: dict, runs: int) -> None:
    print(f"`raymarch lesson N --check` on the lesson's solution, default --size, a cold process each: "
          f"the first check (an empty output folder), then the median of {runs} more:\n")
    print("| lesson | " + " | ".join(f"{name}: first, s | {name}: again, s" for name in rows) + " |")
    print("|---|" + "---:|---:|" * len(rows))
    for n in range(1, 7):
        print(f"| {n} | " + " | ".join(f"{times[n - 1][0]:.1f} | {times[n - 1][1]:.1f}" for times in rows.values())
              + " |")

if __name__ == "__main__":
    main()

"""The walk through the lessons (`raymarch` with no command), timed by its own line: the seed's
12 scenes and lesson 6's three, the median of --runs runs, on all cores; with --baseline DIR
(another checkout, e.g. a git worktree of an older commit), that checkout's walk too, the
runs taken in turns so both meet the same machine.

    python benchmarks/walk_time.py [--runs 3] [--baseline DIR] [--markdown FILE]
"""

from __future__ import annotations

import argparse
import os
import re
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from reference_speed import machine  # noqa: E402

LINE = re.compile(r"the seed's lessons' (\d+) in ([\d.]+) s, the lessons beyond it (\d+) in ([\d.]+) s")


def walk(root: Path) -> tuple[float, float]:
    """(the seed's scenes' seconds, the others'), from the walk's own last line."""
    with tempfile.TemporaryDirectory() as out:
        result = subprocess.run([sys.executable, "-m", "raymarch_core", "lessons", "-o", out], cwd=root,
                                env=dict(os.environ, PYTHONPATH=str(root)), capture_output=True, text=True,
                                check=True)
    found = LINE.search(result.stdout)
    return float(found.group(2)), float(found.group(4))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--baseline", help="another checkout whose walk to time beside this one")
    parser.add_argument("--markdown")
    args = parser.parse_args()
    roots = [("this checkout", ROOT)] + ([("baseline", Path(args.baseline).resolve())] if args.baseline else [])
    times: dict[str, list[tuple[float, float]]] = {name: [] for name, _ in roots}
    for run in range(args.runs):
        for name, root in roots:
            times[name].append(walk(root))
            print(f"run {run + 1}, {name}: seed {times[name][-1][0]:.2f} s, lesson 6 {times[name][-1][1]:.2f} s",
                  flush=True)
    lines = [f"Machine: {machine()}; the walk's own timing line, median of {args.runs} runs, on all cores.", "",
             "| checkout | the seed's 12 scenes | lesson 6's three |", "|---|---:|---:|"]
    for name, _ in roots:
        seed = statistics.median(t[0] for t in times[name])
        beyond = statistics.median(t[1] for t in times[name])
        lines.append(f"| {name} | {seed:.2f} s | {beyond:.2f} s |")
    print("\n".join(lines))
    if args.markdown:
        Path(args.markdown).write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()

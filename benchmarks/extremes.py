"""The whole extremes sweep: every size key of every node type at its legal extremes, through
every face (the loader, check, the reference, gl, the mesh), with the counts per face.

    .venv/bin/python benchmarks/extremes.py [--faces loader,check,reference,gl,mesh]

tests/test_extremes.py runs a part of it; docs/RELIABILITY.md has the last full run.  Exit 1
when any case ends in anything but a result or a clean one-line refusal."""

from __future__ import annotations

import argparse
import platform
import sys
import time
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))

from extremes import FACES, outcome  # noqa: E402
from registry import extreme_tables  # noqa: E402


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--faces", default=",".join(FACES))
    args = parser.parse_args()
    cases = extreme_tables()
    print(f"{len(cases)} cases on {platform.machine()}, {platform.python_version()}")
    failures = []
    for face in args.faces.split(","):
        start = time.perf_counter()
        counts: Counter = Counter()
        for name, table in cases:
            result = outcome(table, face)
            counts[result if result in ("ok", "refused") else "failed"] += 1
            if result not in ("ok", "refused"):
                failures.append(f"{face} {name}: {result.splitlines()[0][:200]}")
        print(f"{face:<10} ok {counts['ok']:4}  refused {counts['refused']:4}  failed {counts['failed']:3}"
              f"  ({time.perf_counter() - start:.0f} s)", flush=True)
    for line in failures:
        print("  " + line)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())

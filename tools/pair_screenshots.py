"""Screenshots of the workbook's Python | GLSL tables, as headless Chromium shows them.

    python tools/pair_screenshots.py [--workbook DIR] [--out docs/images/pairs]

Builds the workbook (small pictures: the tables are what is looked at) unless --workbook
names a built one, then saves each lesson page's tables, one PNG each,
``<lesson folder>-<k>.png``, and prints what it saved.  docs/ARCHITECTURE.md shows them.
"""

from __future__ import annotations

import argparse
import re
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from raymarch_core.checks.browser import Browser  # noqa: E402
from raymarch_core.course.lessons import LESSONS  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workbook", type=Path, help="a built workbook (default: build one in a temporary folder)")
    parser.add_argument("--out", type=Path, default=ROOT / "docs" / "images" / "pairs")
    args = parser.parse_args()
    workbook = args.workbook
    if workbook is None:
        workbook = Path(tempfile.mkdtemp(prefix="workbook-")) / "site"
        subprocess.run([sys.executable, "-m", "raymarch_core", "workbook", "-o", str(workbook), "--size", "64x48"],
                       cwd=ROOT, check=True, stdout=subprocess.DEVNULL)
    args.out.mkdir(parents=True, exist_ok=True)
    with Browser(flags=("--window-size=1200,900",)) as browser:
        for lesson in LESSONS:
            page = workbook / lesson.folder / "index.html"
            tables = len(re.findall(r'<table class="pair">', page.read_text(encoding="utf-8")))
            browser.goto(page.as_uri())
            browser.evaluate("document.querySelectorAll('table.pair').forEach((t, k) => { t.id = `pair-${k + 1}`; })")
            for k in range(1, tables + 1):
                shot = browser.screenshot(args.out / f"{lesson.folder}-{k}.png", f"#pair-{k}")
                print(f"{shot.relative_to(ROOT) if shot.is_relative_to(ROOT) else shot}: lesson {lesson.number}, "
                      f"table {k} of {tables}")


if __name__ == "__main__":
    main()

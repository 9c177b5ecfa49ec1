"""The exercise panel's speed in headless Chromium (SwiftShader), against the command: the
time from opening a lesson page to the first possible check, and the time of a check in
the page beside `raymarch lesson N --check` on the same answer (the lesson's solution), in
one run.

    python benchmarks/page_check.py [--workbook DIR] [--runs 2]

Without --workbook it builds one (64x48 pictures; the check draws at the command's default
160x120 either way) in a temporary folder.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from reference_speed import machine  # noqa: E402

from raymarch_core.checks.browser import Browser  # noqa: E402
from raymarch_core.commands.workbook import make_server  # noqa: E402
from raymarch_core.course.lessons import LESSONS  # noqa: E402


def ready_after(browser: Browser, url: str) -> tuple[float, dict]:
    """Seconds from opening the page to "Ready", and the worker's stages (ms: when the page
    started it, then from its start: checksums checked, Pyodide loaded, raymarch.zip
    unpacked, the grader imported)."""
    started = time.monotonic()
    browser.goto(url)
    while not browser.evaluate("(document.querySelector('.exercise-status') || {}).textContent?.startsWith('Ready')"):
        if time.monotonic() - started > 300:
            raise SystemExit(f"{url}: the panel never became ready")
        time.sleep(0.05)
    return time.monotonic() - started, browser.evaluate("raymarch.workerTimes")


def stages(times: dict) -> str:
    return (f"worker started {times['started'] / 1000:.1f} s after the page opened; then checksums "
            f"{times['checked'] / 1000:.1f} s, Pyodide loaded {times['loaded'] / 1000:.1f} s, raymarch.zip unpacked "
            f"{times['unpacked'] / 1000:.1f} s, the grader imported {times['imported'] / 1000:.1f} s (from the "
            "worker's start; the first three at once)")


def page_check(browser: Browser, number: int, text: str) -> float:
    import json

    started = time.monotonic()
    status = browser.evaluate(f"raymarch.check({number}, {json.dumps(text)}).then(r => r.status)")
    seconds = time.monotonic() - started
    if status != 0:
        raise SystemExit(f"lesson {number}: the solution did not pass in the page")
    return seconds


def command_check(number: int, answer: Path, out: Path) -> float:
    started = time.monotonic()
    subprocess.run([sys.executable, "-m", "raymarch_core", "lesson", str(number), "--check", str(answer), "-o",
                    str(out)], cwd=ROOT, check=True, stdout=subprocess.DEVNULL)
    return time.monotonic() - started


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workbook", type=Path)
    parser.add_argument("--runs", type=int, default=2)
    args = parser.parse_args()
    scratch = Path(tempfile.mkdtemp(prefix="page-check-"))
    site = args.workbook
    if site is None:
        site = scratch / "site"
        subprocess.run([sys.executable, "-m", "raymarch_core", "workbook", "-o", str(site), "--size", "64x48"],
                       cwd=ROOT, check=True, stdout=subprocess.DEVNULL)
    server = make_server(site, 0)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    base = f"http://127.0.0.1:{server.server_address[1]}"
    rows = []
    with Browser() as browser:
        first = ready_after(browser, f"{base}/{LESSONS[0].folder}/index.html")
        again = ready_after(browser, f"{base}/{LESSONS[0].folder}/index.html")
        for lesson in LESSONS:
            answer = scratch / f"lesson{lesson.number}" / "exercise.py"
            answer.parent.mkdir(parents=True, exist_ok=True)
            text = (lesson.path / "solution.py").read_text()
            answer.write_text(text)
            out = scratch / f"out{lesson.number}"
            command_check(lesson.number, answer, out)  # the first draws the reference: both keep it after
            page_check(browser, lesson.number, text)
            page = statistics.median(page_check(browser, lesson.number, text) for _ in range(args.runs))
            cli = statistics.median(command_check(lesson.number, answer, out) for _ in range(args.runs))
            rows.append((lesson.number, page, cli))
    server.shutdown()
    print(f"Machine: {machine()}; headless Chromium with SwiftShader, Pyodide 0.29.5\n")
    print(f"from opening a lesson page to the first possible check: {first[0]:.1f} s (a fresh browser), "
          f"{again[0]:.1f} s (the page opened again)\n")
    print(f"- a fresh browser: {stages(first[1])}")
    print(f"- opened again: {stages(again[1])}\n")
    print(f"a check of the lesson's solution at 160x120, the reference's picture kept, median of {args.runs}:\n")
    print("| lesson | in the page, s | `raymarch lesson N --check`, s | page / command |")
    print("|---|---:|---:|---:|")
    for number, page, cli in rows:
        print(f"| {number} | {page:.1f} | {cli:.1f} | {page / cli:.2f}x |")


if __name__ == "__main__":
    main()

"""raymarch workbook: HTML pages that a real headless Chromium loads with every picture."""

from __future__ import annotations

import re
import shutil
import subprocess

import pytest

from raymarch_core.cli import main
from raymarch_core.course.lessons import LESSONS
from raymarch_core.course.workbook import markdown

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking", "--disable-component-update",
         "--disable-sync", "--no-first-run", "--disable-quic", "--virtual-time-budget=10000"]


@pytest.fixture(scope="module")
def workbook(tmp_path_factory):
    out = tmp_path_factory.mktemp("workbook")
    assert main(["workbook", "-o", str(out), "--size", "48x36"]) == 0
    return out


def test_the_workbook_has_an_index_and_a_page_per_lesson(workbook):
    index = (workbook / "index.html").read_text()
    for lesson in LESSONS:
        page = workbook / lesson.folder / "index.html"
        assert f'href="{lesson.folder}/index.html"' in index
        text = page.read_text()
        assert f"Lesson {lesson.number}" in text and "<pre><code" in text
        if lesson.number != 2:  # the Python and its GLSL counterpart, side by side
            assert '<div class="pair"><div><pre><code class="python">' in text
        for image in re.findall(r'<img alt="[^"]*" src="([^"]+)"', text):
            assert (page.parent / image).exists(), image


def test_every_page_loads_with_every_image_in_chromium(workbook, tmp_path):
    if not CHROMIUM:
        pytest.fail("chromium is missing: apt-get install chromium (.ci/run does)")
    for page in [workbook / "index.html"] + [workbook / lesson.folder / "index.html" for lesson in LESSONS]:
        dom = subprocess.run([CHROMIUM, *FLAGS, f"--user-data-dir={tmp_path / 'profile'}", "--dump-dom",
                              page.as_uri()], capture_output=True, text=True, timeout=120).stdout
        found = re.search(r'data-images="(\d+)/(\d+)"', dom)
        assert found, f"{page}: the page did not finish loading"
        loaded, total = map(int, found.groups())
        assert loaded == total, f"{page}: only {loaded} of {total} images loaded"
        if page.name == "index.html" and page.parent != workbook:
            assert total >= 3, f"{page} shows its pictures"


def test_markdown_subset():
    html = markdown("# T\n\nA *b* **c** `d` [e](01_marcher/README.md).\n\n* one\n  two\n\n| x | y |\n|---|---|\n"
                    "| 1 | 2 |\n\n```python\na < b\n```\n")
    assert "<h1>T</h1>" in html and "<em>b</em>" in html and "<strong>c</strong>" in html
    assert "<code>d</code>" in html and 'href="../01_marcher/index.html"' in html
    assert "<li>one two</li>" in html and "<td>1</td>" in html and "a &lt; b" in html

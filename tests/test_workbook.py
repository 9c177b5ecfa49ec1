"""raymarch workbook: the pages' structure (the browser checks are in test_live_pages.py)."""

from __future__ import annotations

import re

from raymarch_core.cli import main
from raymarch_core.course.lessons import LESSONS
from raymarch_core.course.workbook import markdown


def test_the_workbook_has_an_index_and_a_page_per_lesson(workbook):
    index = (workbook / "index.html").read_text()
    for lesson in LESSONS:
        page = workbook / lesson.folder / "index.html"
        assert f'href="{lesson.folder}/index.html"' in index
        text = page.read_text()
        assert f"Lesson {lesson.number}" in text and "<pre><code" in text
        if lesson.number != 2:  # the Python and its GLSL counterpart, side by side, a row a line
            assert '<table class="pair"><tr><th>Python (the reference)</th><th>GLSL (the fast path)</th></tr>' in text
        for scene in lesson.scenes:  # each scene live, beside the reference's picture
            assert f'<figure class="live" data-scene="{scene.stem}"' in text
            assert f'<img src="images/{scene.stem}/reference.png" alt="{scene.stem}: the reference' in text
        assert (page.parent / "exercise.py").exists() and (page.parent / "solution.py").exists()
        assert 'alt=""' not in text and "<figcaption>" in text
        for image in re.findall(r'<img alt="[^"]*" src="([^"]+)"', text):
            assert (page.parent / image).exists(), image


def test_markdown_subset():
    html = markdown("# T\n\nA *b* **c** `d` [e](01_marcher/README.md).\n\n* one\n  two\n\n| x | y |\n|---|---|\n"
                    "| 1 | 2 |\n\n```python\na < b\n```\n")
    assert "<h1>T</h1>" in html and "<em>b</em>" in html and "<strong>c</strong>" in html
    assert "<code>d</code>" in html and 'href="../01_marcher/index.html"' in html
    assert "<li>one\ntwo</li>" in html and "<td>1</td>" in html and "a &lt; b" in html


def test_long_code_is_folded_and_pairs_align_line_by_line():
    long = "\n".join(f"x{k} = {k}" for k in range(40))
    html = markdown(f"```python\n{long}\n```\n")
    assert html.startswith("<details><summary>python: 40 lines (open)</summary>")
    html = markdown("```python\na = 1\nb = 2\n```\n\nIn GLSL:\n\n```glsl\nfloat a = 1.0;\n```\n")
    assert "<tr><td>a = 1</td><td>float a = 1.0;</td></tr><tr><td>b = 2</td><td></td></tr>" in html


def test_a_rebuild_with_nothing_changed_renders_nothing(workbook, capsys):
    assert main(["workbook", "-o", str(workbook), "--size", "64x48"]) == 0
    out = capsys.readouterr().out
    from raymarch_core.course.diagrams import DIAGRAMS
    from raymarch_core.course.lessons import LESSONS

    folders = 1 + sum(len(d) for d in DIAGRAMS.values()) + sum(len(lesson.scenes) for lesson in LESSONS)
    assert folders == 27  # "what goes wrong", 11 diagrams, 15 scenes
    assert f"renders: 0 made, {folders} reused" in out

"""raymarch workbook: the pages' structure (the browser checks are in test_live_pages.py)."""

from __future__ import annotations

import re
import shutil

import pytest
from conftest import ROOT

from raymarch_core.cli import main
from raymarch_core.course.lessons import LESSONS
from raymarch_core.course.workbook import PairError, markdown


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
    pair = ("<!-- excerpt: a.py A -->\n```python\na = 1\nb = 2\n```\n<!-- /excerpt -->\n\nIn GLSL:\n\n"
            "<!-- pair: a.py A -->\n<!-- excerpt: a.glsl A -->\n```glsl\nfloat a = 1.0;\n```\n<!-- /excerpt -->\n")
    html = markdown(pair)
    assert "<tr><td>a = 1</td><td>float a = 1.0;</td></tr><tr><td>b = 2</td><td></td></tr>" in html
    assert html.index("<p>In GLSL:</p>") < html.index('<table class="pair">') and "data-pair" not in html


def test_only_a_marked_pair_becomes_a_table():
    """A Python excerpt before a GLSL one is no pair unless the README marks it so: the camera
    code beside the march's GLSL was such a mistake."""
    unmarked = ("<!-- excerpt: a.py A -->\n```python\na = 1\n```\n<!-- /excerpt -->\n\n"
                "<!-- excerpt: a.glsl A -->\n```glsl\nfloat a = 1.0;\n```\n<!-- /excerpt -->\n")
    assert '<table class="pair">' not in markdown(unmarked)
    wrong_name = unmarked.replace("<!-- excerpt: a.glsl", "<!-- pair: a.py B -->\n<!-- excerpt: a.glsl")
    with pytest.raises(PairError, match="names no Python excerpt above it"):
        markdown(wrong_name)
    too_far = ("<!-- excerpt: a.py A -->\n```python\na = 1\n```\n<!-- /excerpt -->\n\nOne.\n\nTwo.\n\n"
               "<!-- pair: a.py A -->\n<!-- excerpt: a.glsl A -->\n```glsl\nfloat a = 1.0;\n```\n<!-- /excerpt -->\n")
    with pytest.raises(PairError, match="not one after the other"):
        markdown(too_far)


def test_every_lesson_pair_mark_makes_a_table():
    for lesson in LESSONS:
        text = (ROOT / "lessons" / lesson.folder / "README.md").read_text()
        marks = text.count("<!-- pair: ")
        assert markdown(text).count('<table class="pair">') == marks, lesson.folder
        assert marks == text.count("```glsl"), f"{lesson.folder}: every GLSL excerpt is paired with its Python"


def test_a_rebuild_with_nothing_changed_renders_nothing(workbook, tmp_path, capsys):
    again = tmp_path / "workbook"  # a copy: the other tests read the shared one meanwhile
    shutil.copytree(workbook, again, symlinks=True)
    mine = again / LESSONS[0].folder / "exercise.py"  # the learner's edits, which the page asks for
    mine.write_text(mine.read_text() + "\n# my answer so far\n")
    edited = mine.read_bytes()
    assert main(["workbook", "-o", str(again), "--size", "64x48"]) == 0
    out = capsys.readouterr().out
    assert mine.read_bytes() == edited, "a rebuild keeps the learner's edited exercise.py"
    assert mine.with_name("exercise.new.py").read_bytes() == (LESSONS[0].path / "exercise.py").read_bytes()
    assert f"  kept {LESSONS[0].folder}/exercise.py: it was changed since the workbook wrote it" in out
    assert out.count("  kept ") == 1, "the files nobody changed are written again as before"
    from raymarch_core.course.diagrams import DIAGRAMS

    folders = 1 + sum(len(d) for d in DIAGRAMS.values()) + sum(len(lesson.scenes) for lesson in LESSONS)
    assert folders == 27  # "what goes wrong", 11 diagrams, 15 scenes
    assert f"renders: 0 made, {folders} reused" in out


def _paragraphs(text: str) -> list[str]:
    """The README's paragraphs (outside lists and quotes too), as markdown-it renders their text."""
    from markdown_it import MarkdownIt

    md = MarkdownIt("commonmark", {"html": True}).enable("table")
    tokens = md.parse(re.sub(r"<!--.*?-->\n?", "", text, flags=re.S))
    return [md.renderer.renderInline(tokens[k + 1].children, md.options, {})
            for k, token in enumerate(tokens) if token.type == "paragraph_open"]


def test_every_page_keeps_code_and_prose_apart_and_in_the_readmes_order():
    """A code cell holds only its excerpt's lines (no tag, no prose); every paragraph of the
    README appears once, in order; each Python | GLSL table pairs two whole excerpts."""
    import html as html_module

    for lesson in LESSONS:
        text = (lesson.path / "README.md").read_text()
        page = markdown(text)
        for code in re.findall(r"<code[^>]*>(.*?)</code>", page, re.S):
            assert "<" not in code, (lesson.folder, code[:200])
        for table in re.findall(r'<table class="pair">(.*?)</table>', page, re.S):
            for cell in re.findall(r"<td>(.*?)</td>", table, re.S):
                assert "<" not in cell, (lesson.folder, cell[:200])
        excerpts = {lang: ["\n".join(block.rstrip("\n").split("\n")) for block in re.findall(
            rf"```{lang}\n(.*?)```", text, re.S)] for lang in ("python", "glsl")}
        for table in re.findall(r'<table class="pair">(.*?)</table>', page, re.S):
            rows = re.findall(r"<tr><td>(.*?)</td><td>(.*?)</td></tr>", table, re.S)
            python = "\n".join(html_module.unescape(a) for a, _ in rows).rstrip("\n")
            glsl = "\n".join(html_module.unescape(b) for _, b in rows).rstrip("\n")
            assert python in [e.rstrip("\n") for e in excerpts["python"]], (lesson.folder, python[:120])
            assert glsl in [e.rstrip("\n") for e in excerpts["glsl"]], (lesson.folder, glsl[:120])
        at = 0
        for paragraph in _paragraphs(text):
            if paragraph.startswith("<img "):  # a picture alone: the page makes it a figure
                continue
            found = page.find(paragraph, at)
            assert found >= 0 and page.count(paragraph) >= 1, (lesson.folder, paragraph[:120])
            at = found + len(paragraph)


def test_a_parity_failure_is_reported_again_by_an_unchanged_rebuild(tmp_path, monkeypatch, capsys):
    """The render cache keeps each scene's verdict: a rebuild that renders nothing still says
    which scene was over the tolerance, and the command's exit status stays 1."""
    from raymarch_core.course import diagrams, mistakes
    from raymarch_core.course.workbook import build

    monkeypatch.setenv("RAYMARCH_OFFLINE", "1")
    monkeypatch.setattr(diagrams, "DIAGRAMS", {})  # the scenes' pictures are what this is about
    monkeypatch.setattr(mistakes, "what_goes_wrong", lambda where: None)
    bad = LESSONS[2].scenes[0]

    def first(path, folder):
        (folder / "reference.png").write_bytes(b"")
        return path != bad

    failed: list = []
    build(tmp_path, "32x24", first, failed=failed)
    assert failed == [bad]

    def never(path, folder):
        raise AssertionError(f"{path} rendered again: nothing changed")

    again: list = []
    build(tmp_path, "32x24", never, echo=print, failed=again)
    assert again == [bad]
    assert f"{bad.parent.name}/{bad.stem}: OVER THE TOLERANCE (as when it was rendered" in capsys.readouterr().out
    assert not next(iter(tmp_path.rglob(".parity"))).is_relative_to(tmp_path / LESSONS[2].folder), \
        "the verdict stays in the cache, not in the pages' images"

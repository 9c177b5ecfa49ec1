"""The lesson READMEs: their code is the source's, their pictures exist, every lesson scene is shown."""

from __future__ import annotations

import re
import subprocess
import sys

from conftest import ROOT, SCENES

LESSONS = sorted((ROOT / "lessons").glob("0*_*/README.md"))


def test_the_seed_s_five_lessons_in_its_order_then_lesson_6():
    names = [p.parent.name for p in LESSONS]
    assert names == ["01_marcher", "02_sdf", "03_light_and_shadow", "04_reflection", "05_csg", "06_beyond_the_seed"]


def test_code_excerpts_match_the_source():
    result = subprocess.run([sys.executable, str(ROOT / "tools" / "sync_excerpts.py"), "--check"],
                            capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr
    for readme in LESSONS:
        text = readme.read_text()
        assert text.count("<!-- excerpt:") >= 2, f"{readme}: the lesson shows its code"
        assert "```glsl" in text or "GLSL" in text


def test_a_stale_excerpt_is_caught(tmp_path):
    sys.path.insert(0, str(ROOT / "tools"))
    import sync_excerpts

    readme = LESSONS[0].read_text()
    stale = readme.replace("for step in range(1, max_steps + 1):", "for step in range(max_steps):", 1)
    assert stale != readme
    assert sync_excerpts.sync(stale) == readme


def test_every_picture_exists_and_every_lesson_scene_is_shown():
    for readme in LESSONS:
        text = readme.read_text()
        for image in re.findall(r"!\[[^\]]*\]\(([^)]+)\)", text):
            assert (readme.parent / image).exists(), f"{readme}: missing {image}"
        n = readme.parent.name[1]
        for scene in (SCENES / f"lesson{n}").glob("*.toml"):
            assert f"images/{scene.stem}/reference.png" in text, f"{readme} does not show {scene.name}"

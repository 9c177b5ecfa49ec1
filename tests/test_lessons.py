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


def test_the_node_tables_and_lists_come_from_the_registry():
    """scenes/README.md's tables and the name lists in README.md, ARCHITECTURE.md and lesson 6
    are written from the registry: a node type added there appears in each, and a row that
    forgets one of its keys, or calls a bound exact, is caught here."""
    sys.path.insert(0, str(ROOT / "tools"))
    import sync_excerpts
    from maths import declared_exact
    from registry import load_node

    scenes_readme = (ROOT / "scenes" / "README.md").read_text()
    for module in ("shapes", "operators"):
        for cls in sync_excerpts.node_types(module):
            assert f"| `{cls.type_name}` |" in scenes_readme, cls.type_name
            keys, _, exactness = cls.DOC
            for key in cls.KEYS:
                assert key == "children" or f"`{key}`" in keys, f"{cls.type_name}'s DOC row leaves out {key}"
            if cls.ARITY == (0, 0):
                node = load_node(dict(cls.EXAMPLES[0], type=cls.type_name))
                assert ("**exact**" in exactness) == declared_exact(node), f"{cls.type_name}: {exactness}"
    names = sync_excerpts.node_names("shapes", "")
    for doc in (ROOT / "README.md", ROOT / "docs" / "ARCHITECTURE.md"):
        assert f"<!-- node-names: shapes -->{names}<!-- /node-names -->" in doc.read_text(), doc


def test_a_stale_node_table_is_caught():
    sys.path.insert(0, str(ROOT / "tools"))
    import sync_excerpts

    readme = (ROOT / "scenes" / "README.md").read_text()
    stale = readme.replace("| `octahedron` |", "| `octahedron_old` |", 1)
    assert stale != readme and sync_excerpts.sync(stale) == readme
    prose = "x (<!-- node-names: operators -round -->mirror<!-- /node-names -->) y"
    assert sync_excerpts.sync(prose) == f"x (<!-- node-names: operators -round -->" \
                                        f"{sync_excerpts.node_names('operators', '-round')}<!-- /node-names -->) y"
    assert "round" not in sync_excerpts.node_names("operators", "-round").split(", ")

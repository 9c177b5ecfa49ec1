"""The lesson command's grading, as a learner runs it: solutions pass with a picture equal to
the reference's, stubs say "not written yet", bad files exit 2, wrong answers show where."""

from __future__ import annotations

import ast
import re

import pytest
from conftest import ROOT
from learner import replace_function, solution, write

from raymarch_core.cli import main
from raymarch_core.course.exercises import EXERCISES
from raymarch_core.course.lessons import LESSONS
from raymarch_core.image import read_image


@pytest.mark.parametrize("number", range(1, 7))
def test_the_solution_passes_and_its_picture_matches(number, tmp_path, capsys):
    path = write(tmp_path, solution(number), "solution.py")
    assert main(["lesson", str(number), "--check", str(path), "-o", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "FAILED" not in out and "every one of the 19200 pixels agrees with the reference's to 1/255" in out
    assert f"{len(EXERCISES[number])} of {len(EXERCISES[number])} functions passed" in out
    for ex in EXERCISES[number]:
        assert f"  {ex.name:<16} ok" in out
        for case in ex.cases:
            assert f"ok      {case.name}" in out
    pixels, _ = read_image(tmp_path / f"lesson{number}" / "check.png")
    assert pixels.shape == (240, 320, 3)


@pytest.mark.parametrize("number", range(1, 7))
def test_the_unwritten_exercise_says_so_for_every_function(number, tmp_path, capsys):
    assert main(["lesson", str(number), "--check", "-o", str(tmp_path)]) == 1
    out = capsys.readouterr().out
    for ex in EXERCISES[number]:
        assert f"  {ex.name:<16} FAILED: not written yet (it raises NotImplementedError)" in out
    assert f"0 of {len(EXERCISES[number])} functions passed" in out


def test_the_exercise_files_define_every_exercise_with_its_signature():
    import ast

    for lesson in LESSONS:
        for name in ("exercise.py", "solution.py"):
            tree = ast.parse((lesson.path / name).read_text())
            defined = {n.name: n for n in tree.body if isinstance(n, ast.FunctionDef)}
            for ex in EXERCISES[lesson.number]:
                args = ", ".join(a.arg for a in defined[ex.name].args.args)
                assert f"{ex.name}({args})" == ex.signature, (lesson.folder, name)


def test_a_wrong_answer_shows_the_case_yours_and_the_reference_and_the_picture_differs(tmp_path, capsys):
    text = replace_function(solution(5), "def difference(a, b):\n    return max(-a, b)\n")
    assert main(["lesson", "5", "--check", str(write(tmp_path, text)), "-o", str(tmp_path)]) == 1
    out = capsys.readouterr().out
    assert "  difference       FAILED" in out
    assert ("FAILED  the carved solid fully inside: outside the result: yours gave 1, the reference 0.5" in out)
    assert "    diagnosis: your operands are swapped: max(-a, b) carves the first solid out of the second" in out
    assert "  union            ok" in out
    assert "3 of 4 functions passed; your picture is not the reference's yet" in out
    line = next(line for line in out.splitlines() if "of 19200 pixels differ" in line)
    assert int(line.split()[0]) > 100


def test_a_broken_exercise_file_exits_2(tmp_path, capsys):
    bad = tmp_path / "bad.py"
    bad.write_text("def reflect(d, n)\n    return d\n")
    assert main(["lesson", "4", "--check", str(bad)]) == 2
    assert "bad.py:1: SyntaxError: expected ':'" in capsys.readouterr().err
    assert main(["lesson", "4", "--check", str(tmp_path / "none.py")]) == 2
    other = tmp_path / "other.py"
    other.write_text("def reflect(d, n):\n    return d\n")
    assert main(["lesson", "4", "--check", str(other)]) == 2
    err = capsys.readouterr().err
    assert "the file has no function follow_mirrors: lesson 4's exercises are reflect(d, n), follow_mirrors(" in err


def test_the_lessons_readmes_list_each_exercise_with_its_command():
    for lesson in LESSONS:
        text = (lesson.path / "README.md").read_text()
        assert f"raymarch lesson {lesson.number} --check" in text
        for ex in EXERCISES[lesson.number]:
            assert f"`{ex.signature}`" in text, (lesson.folder, ex.name)


def test_lesson_command_renders_both_engines(tmp_path, capsys):
    assert main(["lesson", "4", "-o", str(tmp_path), "--size", "32x24"]) == 0
    out = capsys.readouterr().out
    assert "Lesson 4: Reflection" in out and "PASS" in out
    for name in ("reference.png", "gl.png", "diff.png"):
        assert (tmp_path / "lesson4" / "mirrors" / name).exists()


def test_sphere_difference_cube_is_the_cube_with_the_sphere_carved_out():
    from raymarch_core.compile import compile_distance
    from raymarch_core.scene import load_scene

    scene = load_scene(ROOT / "scenes" / "lesson5" / "sphere_difference_cube.toml")
    (node,) = scene.objects
    assert node.type_name == "difference"
    assert [c.type_name for c in node.children] == ["box", "sphere"]
    f = compile_distance(node)
    assert f(0.0, 0.0, 0.0) > 0.0  # the centre is carved away
    assert f(0.85, 0.85, 0.85) < 0.0  # the cube's corners stay
    text = (ROOT / "lessons" / "05_csg" / "README.md").read_text()
    assert "the cube with the sphere carved out" in text


EXCERPT = re.compile(r"<!-- excerpt: (\S+) ([\w.]+) -->\n```python\n(.*?)```\n<!-- /excerpt -->\n(\n?> .*)?", re.S)


def _returned_arity(function: ast.FunctionDef) -> set[int]:
    """The lengths of the tuples its return statements return (1 for anything else)."""
    return {len(node.value.elts) if isinstance(node.value, ast.Tuple) else 1
            for node in ast.walk(function) if isinstance(node, ast.Return) and node.value is not None}


@pytest.mark.parametrize("lesson", LESSONS, ids=[lesson.folder for lesson in LESSONS])
def test_the_code_a_readme_shows_for_an_exercise_has_its_signature_or_says_why_not(lesson):
    """The project's function shown for one the learner writes takes the exercise's arguments and
    returns as many values, or a one-line note right below it says how and why it differs."""
    text = (lesson.path / "README.md").read_text()
    exercises = {ex.name: ex for ex in EXERCISES[lesson.number]}
    for match in EXCERPT.finditer(text):
        name = match.group(2).split(".")[-1]
        if name not in exercises:
            continue
        ex = exercises[name]
        tree = ast.parse(match.group(3))
        function = next(n for n in ast.walk(tree) if isinstance(n, ast.FunctionDef) and n.name == name)
        arguments = f"{name}({', '.join(a.arg for a in function.args.args)})"
        value = ex.run(ex.reference, ex.cases[0].args)[0]
        wanted = len(value) if isinstance(value, tuple) else 1
        same = arguments == ex.signature and _returned_arity(function) <= {wanted}
        note = (match.group(4) or "").strip()
        if same:
            assert not note.startswith(f"> **Your `{name}`"), (lesson.folder, name, "a note for nothing")
        else:
            assert note.startswith(f"> **Your `{name}`"), (
                lesson.folder, f"{arguments} returning {sorted(_returned_arity(function))} values is not the "
                f"exercise's {ex.signature} returning {wanted}: say so in a line `> **Your `{name}`** ...` below it")

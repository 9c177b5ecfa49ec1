"""The graders: each passes the lesson's solution and fails typical wrong answers."""

from __future__ import annotations

import pytest
from conftest import ROOT

from raymarch_core.cli import main
from raymarch_core.course.lessons import LESSONS

SOLUTIONS = {n: (ROOT / "lessons" / lesson.folder / "solution.py").read_text()
             for n, lesson in enumerate(LESSONS, start=1)}

# (lesson, the wrong line put in place of a right one, the function that must fail)
WRONG = [
    (1, ("        t += d\n", "        t += 2.0 * d\n"), "march"),  # over-stepping jumps through the surface
    (1, ("        if d < epsilon:\n", "        if d > epsilon:\n"), "march"),  # the hit test turned round
    (2, ("    inside = min(max(q), 0.0)\n", "    inside = 0.0\n"), "sdf_box"),  # the seed's slide: no inside term
    (2, ("    return math.sqrt(sum((p[k] - center[k]) ** 2 for k in range(3))) - radius\n",
         "    return sum((p[k] - center[k]) ** 2 for k in range(3)) - radius ** 2\n"), "sdf_sphere"),  # implicit
    (3, ("    return tuple(v / length for v in g) if length else (0.0, 0.0, 0.0)\n", "    return g\n"),
     "estimate_normal"),  # not normalised
    (3, ("    g = (sdf((x + h, y, z)) - sdf((x - h, y, z)),\n",
         "    g = (sdf((x + h, y, z)) - sdf((x, y, z)),\n"), "estimate_normal"),  # a one-sided difference
    (4, ("    k = 2.0 * (", "    k = 1.0 * ("), "reflect"),  # a projection, not a mirror
    (4, ("    return (d[0] - k * n[0], d[1] - k * n[1], d[2] - k * n[2])\n",
         "    return (d[0] + k * n[0], d[1] + k * n[1], d[2] + k * n[2])\n"), "reflect"),  # the wrong sign
    (5, ("    return max(a, -b)\n", "    return max(-a, b)\n"), "difference"),  # b minus a
    (5, ("def intersection(a, b):\n    return max(a, b)\n", "def intersection(a, b):\n    return min(a, b)\n"),
     "intersection"),
]


@pytest.mark.parametrize("number", range(1, 6))
def test_the_solution_passes_and_its_picture_matches(number, tmp_path, capsys):
    path = tmp_path / "solution.py"
    path.write_text(SOLUTIONS[number])
    assert main(["lesson", str(number), "--check", str(path), "-o", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "FAILED" not in out and " 0 of 6912 pixels differ" in out
    assert (tmp_path / f"lesson{number}" / "check.png").exists()


@pytest.mark.parametrize("number,change,function", WRONG, ids=[f"{w[0]}-{w[2]}-{k}" for k, w in enumerate(WRONG)])
def test_a_typical_wrong_answer_fails_with_the_point_expected_and_actual(number, change, function, tmp_path,
                                                                        capsys):
    old, new = change
    assert old in SOLUTIONS[number]
    path = tmp_path / "wrong.py"
    path.write_text(SOLUTIONS[number].replace(old, new, 1))
    assert main(["lesson", str(number), "--check", str(path), "-o", str(tmp_path)]) == 1
    out = capsys.readouterr().out
    line = next(line for line in out.splitlines() if line.strip().startswith(function))
    assert "FAILED" in line and "expected" in line and "got" in line
    assert "hint:" in out


@pytest.mark.parametrize("number", range(1, 6))
def test_the_unwritten_exercise_says_so(number, tmp_path, capsys):
    assert main(["lesson", str(number), "--check", "-o", str(tmp_path)]) == 1
    assert "not written yet" in capsys.readouterr().out


def test_a_broken_exercise_file_exits_2(tmp_path, capsys):
    bad = tmp_path / "bad.py"
    bad.write_text("def reflect(d, n)\n    return d\n")
    assert main(["lesson", "4", "--check", str(bad)]) == 2
    assert "bad.py:1: SyntaxError: expected ':'" in capsys.readouterr().err
    assert main(["lesson", "4", "--check", str(tmp_path / "none.py")]) == 2
    other = tmp_path / "other.py"
    other.write_text("def something():\n    pass\n")
    assert main(["lesson", "4", "--check", str(other)]) == 2
    assert "no function reflect" in capsys.readouterr().err


def test_lesson_command_renders_both_engines(tmp_path, capsys):
    assert main(["lesson", "4", "-o", str(tmp_path), "--size", "32x24"]) == 0
    out = capsys.readouterr().out
    assert "Lesson 4: Reflection" in out and "PASS" in out
    for name in ("reference.png", "gl.png", "diff.png"):
        assert (tmp_path / "lesson4" / "mirrors" / name).exists()

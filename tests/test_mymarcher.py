"""The learner's own marcher: ``--new`` grows one file lesson by lesson, ``--check --watch``
grades it at every save, and, complete, it renders every lesson scene as the reference does."""

from __future__ import annotations

import os
import queue
import subprocess
import sys
import threading
import time

import pytest
from conftest import ROOT
from learner import functions, solution

from raymarch_core.cli import main
from raymarch_core.course.exercises import EXERCISES
from raymarch_core.course.lessons import LESSONS, LESSONS_OWN, ExerciseError, load_exercise
from raymarch_core.course.mine import MARKER, assemble, assembled, is_stub
from raymarch_core.course.panel import differing
from raymarch_core.render import render
from raymarch_core.scene import load_scene


def test_new_starts_the_file_and_each_lesson_adds_its_functions(tmp_path, capsys):
    folder = tmp_path / "me"
    assert main(["lesson", "1", "--new", str(folder)]) == 0
    path = folder / "mymarcher.py"
    assert "started" in capsys.readouterr().out
    first = path.read_text()
    assert [n for n in functions(first)] == [ex.name for ex in EXERCISES[1]]
    # the learner writes march, then adds lesson 2: march stays as written
    mine = first.replace(functions(first)["march"], functions(solution(1))["march"])
    path.write_text(mine)
    assert main(["lesson", "2", "--new", str(folder)]) == 0
    grown = path.read_text()
    assert functions(grown)["march"] == functions(solution(1))["march"]
    assert list(functions(grown)) == [ex.name for n in (1, 2) for ex in EXERCISES[n]]
    assert grown.index("# --- Lesson 2") < grown.index(MARKER) < grown.index("__main__")
    assert main(["lesson", "2", "--new", str(folder)]) == 0
    assert path.read_text() == grown and "already has" in capsys.readouterr().out


def test_a_stub_is_told_from_a_written_function(tmp_path):
    module = load_exercise(_write(tmp_path, (LESSONS[0].path / "exercise.py").read_text()))
    assert all(is_stub(getattr(module, ex.name)) for ex in EXERCISES[1])
    written = load_exercise(_write(tmp_path, solution(1), "s.py"))
    assert not any(is_stub(getattr(written, ex.name)) for ex in EXERCISES[1])


def _write(tmp_path, text, name="m.py"):
    path = tmp_path / name
    path.write_text(text)
    return path


def complete_marcher(folder) -> str:
    """mymarcher.py grown through the six lessons with --new, each stub then written as the
    solutions write it (with their helpers)."""
    for n in range(1, 7):
        assert main(["lesson", str(n), "--new", str(folder)]) == 0
    path = folder / "mymarcher.py"
    text = path.read_text()
    helpers = []
    for n in range(1, 7):
        for name, source in functions(solution(n)).items():
            if name in functions(text):
                text = text.replace(functions(text)[name], source)
            elif source not in helpers:
                helpers.append(source)
    text = text.replace(MARKER, "\n\n".join(helpers) + "\n\n\n" + MARKER)
    path.write_text(text)
    return text


def test_a_complete_mymarcher_passes_lessons_5_and_6_and_renders_every_lesson_scene(tmp_path, capsys):
    folder = tmp_path / "me"
    complete_marcher(folder)
    assert main(["lesson", "5", "--check", str(folder), "-o", str(tmp_path / "out"), "--size", "64x48"]) == 0
    out = capsys.readouterr().out
    assert "4 of 4 functions passed" in out and "every one of the 3072 pixels agrees" in out
    assert main(["lesson", "6", "--check", str(folder), "-o", str(tmp_path / "out"), "--size", "64x48"]) == 0
    out = capsys.readouterr().out
    assert "7 of 7 functions passed" in out and "every one of the 3072 pixels agrees" in out
    module = load_exercise(folder / "mymarcher.py")
    scenes = [path for lesson in LESSONS for path in lesson.scenes]
    assert len(scenes) == 15
    for path in scenes:
        scene = load_scene(path).with_render(width=40, height=30)
        made = assemble(module, scene)
        assert "march" in made.yours and "pixel_ray" in made.yours
        over = int(differing(render(scene, parts=LESSONS_OWN), render(scene, parts=made.parts)).sum())
        assert over == 0, (path.stem, over)
    with_mirrors = assemble(module, load_scene(ROOT / "scenes" / "lesson4" / "mirrors.toml"))
    assert {"follow_mirrors", "reflect", "hard_shadow", "blinn_phong"} <= set(with_mirrors.yours)
    smooth = assemble(module, load_scene(ROOT / "scenes" / "lesson5" / "smooth_blend.toml"))
    assert "smooth_union" in smooth.yours and "smooth difference" in smooth.project
    beyond = assemble(module, load_scene(ROOT / "scenes" / "lesson6" / "workshop.toml"))
    assert {"sdf_capsule", "op_round", "op_onion", "repeat_point", "twist_bound", "ambient_occlusion"} <= set(
        beyond.yours)
    assert "sub_pixels" in assemble(module, load_scene(ROOT / "scenes" / "lesson6" / "antialias.toml")).yours


def test_running_mymarcher_renders_the_lesson_scenes(tmp_path):
    folder = tmp_path / "me"
    complete_marcher(folder)
    result = subprocess.run([sys.executable, str(folder / "mymarcher.py"), "8x6"], capture_output=True, text=True,
                            timeout=300, cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert len(list((folder / "out").glob("*.png"))) == 15
    assert "primitives.png: yours: camera_frame, pixel_ray, march" in result.stdout


def _reader(stream, lines: queue.Queue):
    for line in stream:
        lines.put(line)


def _wait_for(lines: queue.Queue, text: str, seen: list[str], timeout: float = 120.0) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            line = lines.get(timeout=1.0)
        except queue.Empty:
            continue
        seen.append(line)
        if text in line:
            return
    pytest.fail(f"no {text!r} within {timeout} s; the output was:\n{''.join(seen)}")


def test_watch_grades_again_at_each_save(tmp_path):
    folder = tmp_path / "me"
    main(["lesson", "5", "--new", str(folder)])
    path = folder / "mymarcher.py"
    stubbed = path.read_text()
    right = stubbed
    for name, source in functions(solution(5)).items():
        right = right.replace(functions(stubbed)[name], source)
    wrong = right.replace("return max(a, -b)", "return max(-a, b)")
    assert wrong != right
    path.write_text(wrong)
    panel = tmp_path / "out" / "lesson5" / "check.png"
    process = subprocess.Popen([sys.executable, "-m", "raymarch_core", "lesson", "5", "--check", str(folder),
                                "--watch", "-o", str(tmp_path / "out"), "--size", "40x30"], cwd=ROOT,
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                               env=dict(os.environ, PYTHONUNBUFFERED="1"))
    lines: queue.Queue = queue.Queue()
    threading.Thread(target=_reader, args=(process.stdout, lines), daemon=True).start()
    seen: list[str] = []
    try:
        _wait_for(lines, "difference       FAILED", seen)
        _wait_for(lines, "diagnosis: your operands are swapped", seen)
        _wait_for(lines, "--- waiting for the next save", seen)
        first = panel.stat().st_mtime_ns
        path.write_text(right)
        os.utime(path, ns=(time.time_ns(), time.time_ns() + 10**9))  # a later stamp, whatever the clock's step
        _wait_for(lines, "4 of 4 functions passed", seen)
        _wait_for(lines, "--- waiting for the next save", seen)
        assert panel.stat().st_mtime_ns != first
        assert "difference       ok" in "".join(seen[seen.index(next(s for s in seen if "4 of 4" in s)) - 40:])
    finally:
        process.terminate()
        process.wait(timeout=30)


def test_the_pages_download_all_assembles_one_file_the_command_grades(tmp_path):
    """mine.assembled, behind the page's "Download all": the learner's texts where saved,
    the stubs elsewhere, in the growing file's layout."""
    text = assembled({5: (ROOT / "lessons" / "05_csg" / "solution.py").read_text()})
    assert text.count(MARKER) == 1 and text.index("# --- Lesson 1:") < text.index("# --- Lesson 6:")
    path = tmp_path / "mymarcher.py"
    path.write_text(text)
    run = subprocess.run([sys.executable, "-m", "raymarch_core", "lesson", "5", "--check", str(path), "-o",
                          str(tmp_path / "out")], capture_output=True, text=True, cwd=ROOT)
    assert run.returncode == 0, run.stdout + run.stderr
    with pytest.raises(ExerciseError, match="lesson 2's text: line 1"):
        assembled({2: "def sdf_sphere(:\n"})

"""A learner's own course folder: ``raymarch init`` makes it and never overwrites a learner's
file, ``raymarch progress`` lists every exercise (graded in the grader's child process, kept
by file hash), ``lesson N --check`` inside it grades its mymarcher.py, and ``--watch`` moves
on to the next lesson once one passes; bad input is one line, exit 2."""

from __future__ import annotations

import os
import select
import shutil
import subprocess
import sys
import time

from conftest import ROOT

from raymarch_core.cli import main

SOLUTION_1 = ROOT / "lessons" / "01_marcher" / "solution.py"


def test_init_makes_a_course_and_a_second_init_adds_only_what_is_missing(tmp_path, capsys):
    course = tmp_path / "course"
    assert main(["init", str(course)]) == 0
    said = capsys.readouterr().out
    assert "added mymarcher.py" in said and "lessons/ (6 files)" in said and "scenes/" in said
    for part in ("mymarcher.py", "README.md", ".raymarch/course.toml", "lessons/01_marcher/exercise.py",
                 "lessons/06_beyond_the_seed/exercise.py", "scenes/lesson1/sphere_mask.toml"):
        assert (course / part).is_file(), part
    assert "raymarch lesson 1 --check" in (course / "README.md").read_text()
    assert "def camera_frame" in (course / "mymarcher.py").read_text()

    (course / "mymarcher.py").write_text("# my own work\n")
    (course / "lessons" / "02_sdf" / "exercise.py").write_text("# mine too\n")
    (course / "scenes" / "lesson1" / "sphere_mask.toml").unlink()
    assert main(["init", str(course)]) == 0
    said = capsys.readouterr().out
    assert "added scenes/ (1 files)" in said and "mymarcher.py" not in said.split("next:")[0]
    assert (course / "mymarcher.py").read_text() == "# my own work\n"
    assert (course / "lessons" / "02_sdf" / "exercise.py").read_text() == "# mine too\n"
    assert (course / "scenes" / "lesson1" / "sphere_mask.toml").is_file()
    assert main(["init", str(course)]) == 0
    assert "nothing was changed" in capsys.readouterr().out


def test_init_into_a_file_or_an_unwritable_folder_is_one_line(tmp_path, capsys):
    a_file = tmp_path / "notes.txt"
    a_file.write_text("keep me")
    assert main(["init", str(a_file)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "this is a file" in err[0] and a_file.read_text() == "keep me"
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o500)
    try:
        if os.access(locked, os.W_OK):  # root writes anywhere: nothing to refuse
            return
        assert main(["init", str(locked / "course")]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and "cannot make the course there" in err[0]
    finally:
        locked.chmod(0o700)


def test_progress_lists_every_exercise_and_keeps_its_verdicts(tmp_path, capsys, monkeypatch):
    course = tmp_path / "course"
    main(["init", str(course)])
    shutil.copyfile(SOLUTION_1, course / "mymarcher.py")
    capsys.readouterr()
    assert main(["progress", str(course)]) == 0
    out = capsys.readouterr().out
    assert "3 passed, 0 failed, 23 not started" in out
    assert "ok camera_frame" in out and ".. sdf_sphere" in out
    kept = (course / ".raymarch" / "progress.json").read_text()
    assert '"passed"' in kept

    # a wrong sdf_sphere in lesson 2's own file: graded again (its hash changed), marked first
    exercise = course / "lessons" / "02_sdf" / "exercise.py"
    exercise.write_text(exercise.read_text().replace(
        'def sdf_sphere(p, center, radius):\n', 'def sdf_sphere(p, center, radius):\n    return 0.0\n', 1))
    monkeypatch.chdir(course)
    assert main(["progress"]) == 0
    out = capsys.readouterr().out
    assert "XX sdf_sphere" in out and "<- the first to fix" in out
    assert "next: raymarch lesson 2 --check" in out and "lessons/02_sdf/exercise.py" in out


def test_progress_gives_a_hanging_function_the_graders_own_verdict_and_goes_on(tmp_path, capsys, monkeypatch):
    course = tmp_path / "course"
    main(["init", str(course)])
    text = SOLUTION_1.read_text().replace("def march(", "def march_right(", 1)
    text += "\n\ndef march(*args, **kwargs):\n    while True:\n        pass\n"
    (course / "mymarcher.py").write_text(text)
    capsys.readouterr()
    monkeypatch.setenv("RAYMARCH_GRADER_SECONDS", "1")
    assert main(["progress", str(course)]) == 0
    out = capsys.readouterr().out
    march_line = next(line for line in out.splitlines() if " march " in f"{line} ")
    assert "failed" in march_line and ("did not return" in march_line or "within" in march_line), march_line
    assert "ok camera_frame" in out and "Lesson 6" in out  # the list goes on


def test_progress_on_a_folder_that_is_not_a_course_says_what_it_expected(tmp_path, capsys):
    assert main(["progress", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "not a course folder" in err[0] and "raymarch init" in err[0]


def test_check_inside_a_course_grades_its_mymarcher(tmp_path, capsys, monkeypatch):
    course = tmp_path / "course"
    main(["init", str(course)])
    monkeypatch.chdir(course)
    capsys.readouterr()
    assert main(["lesson", "1", "--check", "--size", "32x24"]) == 1
    out = capsys.readouterr().out
    assert "mymarcher.py" in out and "not written yet" in out


def test_check_and_progress_from_a_subfolder_find_the_course_above(tmp_path, capsys, monkeypatch):
    """As git finds its repository: from course/lessons/01_marcher, the course's mymarcher.py."""
    course = tmp_path / "course"
    main(["init", str(course)])
    shutil.copyfile(SOLUTION_1, course / "mymarcher.py")
    monkeypatch.chdir(course / "lessons" / "01_marcher")
    capsys.readouterr()
    assert main(["lesson", "1", "--check", "--size", "32x24", "-o", str(tmp_path / "out")]) == 0
    out = capsys.readouterr().out
    assert f"grading {course / 'mymarcher.py'}" in out  # passed: the package's own exercise.py would not
    assert main(["progress"]) == 0
    out = capsys.readouterr().out
    assert "3 passed" in out  # lesson 1's functions, from the course's mymarcher.py
    assert (course / ".raymarch" / "progress.json").is_file()
    assert not (course / "lessons" / "01_marcher" / ".raymarch").exists()


def test_progress_outside_any_course_says_so_in_one_line(tmp_path, capsys, monkeypatch):
    (tmp_path / "mymarcher.py").write_text("# not under a course that raymarch init made\n")
    below = tmp_path / "elsewhere" / "deeper"
    below.mkdir(parents=True)
    monkeypatch.chdir(below)
    assert main(["progress"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and str(below) in err[0] and "nor inside one" in err[0] and "raymarch init" in err[0]


def test_watch_moves_on_to_the_next_lesson_once_one_passes(tmp_path):
    course = tmp_path / "course"
    main(["init", str(course)])
    shutil.copyfile(SOLUTION_1, course / "mymarcher.py")
    process = subprocess.Popen([sys.executable, "-m", "raymarch_core", "lesson", "1", "--check", str(course),
                                "--watch", "--size", "32x24", "-o", str(tmp_path / "out")],
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, cwd=tmp_path)
    seen = []
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and process.poll() is None:
            ready, _, _ = select.select([process.stdout], [], [], 1.0)
            if not ready:
                continue
            line = process.stdout.readline()
            seen.append(line)
            if "waiting for the next save" in line and any("on to lesson 2" in s for s in seen):
                break
    finally:
        process.kill()
        process.wait()
    text = "".join(seen)
    assert "lesson 1 passes: on to lesson 2" in text, text[-2000:]
    assert "def sdf_sphere" in (course / "mymarcher.py").read_text()  # its stubs added, as --new does
    assert "not written yet" in text.split("on to lesson 2", 1)[1]  # and lesson 2 graded at once

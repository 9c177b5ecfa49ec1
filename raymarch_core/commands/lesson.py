"""``raymarch lesson N``: a lesson's scenes on both engines, or a learner's file graded.

    raymarch lesson N                     the lesson's scenes, reference against gl
    raymarch lesson N --check [FILE|DIR]  grade the lesson's functions, draw the check panel
    raymarch lesson N --check F --watch   ... again at every save of F
    raymarch lesson N --new DIR           start DIR/mymarcher.py, or add lesson N's functions
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from .common import FAILED, UsageError, load, parse_overrides, parse_size
from .compare import compare_with_gl

WATCH_INTERVAL = 0.2
"""Seconds between two looks at the watched file."""


def run_lesson(args: argparse.Namespace) -> int:
    from ..course.lessons import LESSONS
    from ..extras import need
    from ..files import check_output_dir

    lesson = LESSONS[args.number - 1]
    if args.new is None:  # the check's picture, or the lesson's scenes on both engines
        need("images", *(() if args.check is not None else ("gl",)), command=f"raymarch lesson {lesson.number}"
             + (" --check" if args.check is not None else ""))
    if args.watch and args.check is None:
        raise UsageError("--watch goes with --check: raymarch lesson N --check FILE --watch")
    if args.new is not None:
        if args.check is not None:
            raise UsageError("--new and --check are two steps: first --new DIR, then --check DIR")
        return grow_marcher(lesson, Path(args.new))
    out = check_output_dir(args.out) / f"lesson{lesson.number}"
    if args.check is not None:
        path = learner_file(lesson, args.check)
        size = parse_size(args.size)
        if args.watch:
            return watch(lesson, path, out, size)
        return check(lesson, path, out, size)
    from ..engines.gl import context

    context()  # no EGL: one message, before any scene
    print(f"Lesson {lesson.number}: {lesson.heading}; read {lesson.readme}")
    failed = False
    for path in lesson.scenes:
        print()
        scene = load(str(path), parse_overrides([], args.size))
        failed |= not compare_with_gl(scene, str(path), out / path.stem)
    print(f"\nimages in {out}/: reference.png, gl.png and diff.png for each scene")
    return FAILED if failed else 0


def learner_file(lesson, given: str) -> Path:
    """The file to grade: a folder means its mymarcher.py; by default, the mymarcher.py of
    the course folder this is, or is inside (raymarch init), else the lesson's own exercise.py."""
    from .course import find_course

    if not given:
        course = find_course(Path.cwd())
        return course / "mymarcher.py" if course is not None else lesson.path / "exercise.py"
    path = Path(given)
    return path / "mymarcher.py" if path.is_dir() else path


def grow_marcher(lesson, folder: Path) -> int:
    from ..course.mine import grow

    if folder.exists() and not folder.is_dir():
        raise UsageError(f"{folder}: --new takes a folder (the file is DIR/mymarcher.py), and this is a file")
    existed = (folder / "mymarcher.py").exists()
    try:
        path, added = grow(folder, lesson.number)
    except OSError as err:
        raise UsageError(f"{folder / 'mymarcher.py'}: cannot write it: {err.strerror or err}") from None
    except UnicodeDecodeError as err:
        raise UsageError(f"{folder / 'mymarcher.py'}: this is not UTF-8 text (byte 0x{err.object[err.start]:02x} at "
                         f"position {err.start}), so --new cannot add to it; it was left as it is (save it as "
                         "UTF-8, or choose another folder)") from None
    if added:
        print(f"{'added to' if existed else 'started'} {path}: lesson {lesson.number}'s "
              f"{', '.join(added)} (each raises NotImplementedError until you write it)")
    else:
        print(f"{path} already has lesson {lesson.number}'s functions")
    print(f"grade them: raymarch lesson {lesson.number} --check {folder} (add --watch to grade at every save)")
    return 0


def check(lesson, path: Path, out: Path, size: tuple[int, int]) -> int:
    from ..course.lessons import ExerciseError

    try:
        return grade_once(lesson, path, out, size)
    except ExerciseError as err:
        raise UsageError(str(err)) from None


def watch(lesson, path: Path, out: Path, size: tuple[int, int]) -> int:
    """Grade at every save of ``path`` until Ctrl-C; a file that cannot load is said, and waited on."""
    from ..course.lessons import ExerciseError

    print(f"watching {path}: each save grades it again and redraws {out / 'check.png'} (Ctrl-C stops)", flush=True)
    seen = None
    reference = {}
    while True:
        stamp = _stamp(path)
        if stamp != seen:
            seen = stamp
            try:
                passed = grade_once(lesson, path, out, size, reference) == 0
            except ExerciseError as err:
                print(f"error: {err}")
                passed = False
            following = next_lesson(lesson, path) if passed else None
            if following is not None:
                lesson, reference, seen = following, {}, None  # graded at once: the stubs just added
                out = out.parent / f"lesson{lesson.number}"
                continue
            print(f"--- waiting for the next save of {path.name} ---", flush=True)
        time.sleep(WATCH_INTERVAL)


def next_lesson(lesson, path: Path):
    """After a passing mymarcher.py: the next lesson, its functions added to the file (as
    --new does), said in one line; None after lesson 6, or for another file."""
    from ..course.lessons import LESSONS
    from ..course.mine import grow

    if path.name != "mymarcher.py" or lesson.number == len(LESSONS):
        if path.name == "mymarcher.py":
            print(f"lesson {lesson.number} passes: that is the whole course. Well done.")
        return None
    following = LESSONS[lesson.number]
    _, added = grow(path.parent, following.number)
    news = f"; its {', '.join(added)} added to {path.name}" if added else ""
    print(f"lesson {lesson.number} passes: on to lesson {following.number}, {following.title}{news}", flush=True)
    return following


def _stamp(path: Path):
    try:
        st = path.stat()
    except OSError:
        return None
    return (st.st_mtime_ns, st.st_size)


def grade_once(lesson, path: Path, out: Path, size: tuple[int, int], cache: dict | None = None) -> int:
    """Grade the file in the grader's child process (course/sandbox.py), print what it
    printed and then the verdicts, draw the panel: 0 when everything passed."""
    from ..course.sandbox import check as sandboxed

    early = reference_beside(lesson, out, size, cache if cache is not None else {})
    report = sandboxed(lesson, path, size)
    if early is not None:
        early.join()
    from ..course.verdicts import all_passed, report_lines, summary_line

    print("\n".join(report_lines(lesson, str(path), report)))
    crashed = frozenset(v.exercise.name for v in report.verdicts if v.crashed)
    picture_ok = draw(lesson, report, out, size, cache if cache is not None else {}, crashed)
    print(summary_line(report, picture_ok))
    sys.stdout.flush()
    return 0 if all_passed(report, picture_ok) else FAILED


def reference_beside(lesson, out: Path, size: tuple[int, int], cache: dict):
    """The reference's picture started in a process of its own while the learner's code is
    graded (the machine's other core), unless it is cached; the process to wait for, or None."""
    import multiprocessing
    import os


    if "reference" in cache or not hasattr(os, "fork") or (os.cpu_count() or 1) < 2:
        return None
    process = multiprocessing.get_context("fork").Process(target=_quietly_drawn, args=(lesson, size, out),
                                                          daemon=True)
    process.start()
    return process


def _quietly_drawn(lesson, size: tuple[int, int], out: Path) -> None:
    """reference_picture in the forked process: stopped without a word when the check ends
    early (a file that does not load, Ctrl+C), since the grader says what happened."""
    import signal

    from ..course.lessons import reference_picture

    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    reference_picture(lesson, size, out)


def draw(lesson, report, out: Path, size: tuple[int, int], cache: dict,
         crashed: frozenset[str] = frozenset()) -> bool:
    """The check panel: the lesson's scene drawn with the learner's functions (in the
    grader's child process) beside the reference's; those that crashed when graded are left
    out.  False when the learner's picture differs, could not be drawn, or left a function out."""
    from ..course.lessons import check_scenes, reference_picture
    from ..course.panel import differing, panel
    from ..image import write_pixels

    scenes = check_scenes(lesson, size)
    if "reference" not in cache:
        cache["reference"] = reference_picture(lesson, size, out)
    reference = cache["reference"]
    yours, why = report.picture, report.why
    if yours is not None and (yours.width, yours.height) != (reference.width, reference.height):
        yours, why = None, "the picture your functions drew has the wrong size"
    over = int(differing(reference, yours).sum()) if yours is not None else -1
    name = lesson.check[0].split("/")[-1] if len(lesson.check) == 1 else f"lesson {lesson.number}'s checks"
    captions = (f"reference: {name}", "yours" if yours is not None else "yours: not drawn",
                f"difference: {over} px" if yours is not None else "difference",
                "steps: your march" if "march" in report.yours else "steps: the project's march")
    out.mkdir(parents=True, exist_ok=True)
    written = write_pixels(panel(reference, yours, scenes[0].render.max_steps, captions), out / "check.png",
                           ("R", "G", "B"))
    from ..course.verdicts import picture_lines

    print("\n".join(picture_lines(report, size, over, why, crashed, str(written))))
    return yours is not None and over == 0 and not crashed

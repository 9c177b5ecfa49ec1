"""``raymarch lesson N``: a lesson's scenes on both engines, or its exercise graded."""

from __future__ import annotations

import argparse
from pathlib import Path

from .common import FAILED, UsageError, load, parse_overrides, parse_size
from .compare import compare_with_gl


def run_lesson(args: argparse.Namespace) -> int:
    from ..course.lessons import LESSONS
    from ..files import check_output_dir

    lesson = LESSONS[args.number - 1]
    size = parse_size(args.size)
    out = check_output_dir(args.out) / f"lesson{lesson.number}"
    if args.check is not None:
        return grade(lesson, Path(args.check) if args.check else lesson.path / "exercise.py", out)
    from ..engines.gl import context

    context()  # no EGL: one message, before any scene
    print(f"Lesson {lesson.number}: {lesson.title} ({lesson.french}); read lessons/{lesson.folder}/README.md")
    failed = False
    for path in lesson.scenes:
        print()
        scene = load(str(path), parse_overrides([], args.size))
        failed |= not compare_with_gl(scene, str(path), out / path.stem)
    print(f"\nimages in {out}/: reference.png, gl.png and diff.png for each scene")
    del size
    return FAILED if failed else 0


def grade(lesson, path: Path, out: Path) -> int:
    import numpy as np

    from ..course.guard import TookTooLong, WrongReturn, grader_seconds, learner_line, time_limit
    from ..course.lessons import ExerciseError, check_scene, checks, learner_parts, load_exercise
    from ..image import frame_array, srgb_encode, write_pixels
    from ..render import render

    try:
        exercise = load_exercise(path)
        outcomes = checks(lesson.number, exercise)
    except ExerciseError as err:
        raise UsageError(str(err)) from None
    print(f"lesson {lesson.number}: grading {path}")
    for o in outcomes:
        print(f"  {o.name:<16} {'ok' if o.passed else 'FAILED'}: {o.detail.removeprefix('ok ')}")
        if o.hint and not o.passed:
            print(f"  {'':<16} hint: {o.hint}")
    scene = check_scene(lesson, (96, 72))
    reference = srgb_encode(frame_array(render(scene, workers=1))[..., :3])
    yours = None
    try:
        with time_limit(4 * grader_seconds()):
            parts = learner_parts(lesson.number, exercise, scene)
            yours = srgb_encode(frame_array(render(scene, parts=parts))[..., :3])
    except NotImplementedError:
        print("  picture: none until the function is written")
    except TookTooLong:
        print(f"  picture: none: rendering with your function took over {4 * grader_seconds():g} s (stopped)")
    except WrongReturn as err:
        print(f"  picture: none: {err}")
    except SystemExit as err:
        print(f"  picture: none: your function called sys.exit({err.code!r}); the grader stopped it")
    except Exception as err:  # the learner's code, inside the renderer
        print(f"  picture: rendering with your function raised {type(err).__name__}: {err}"
              f"{learner_line(err, path)}")
    if yours is not None:
        out.mkdir(parents=True, exist_ok=True)
        picture = write_pixels(np.concatenate([reference, yours], axis=1), out / "check.png", ("R", "G", "B"))
        same = int((np.abs(reference.astype(int) - yours.astype(int)) > 1).any(axis=2).sum())
        print(f"  picture: {picture} (the reference | yours): {same} of {96 * 72} pixels differ")
    passed = sum(o.passed for o in outcomes)
    print(f"{passed} of {len(outcomes)} checks passed")
    return 0 if passed == len(outcomes) else FAILED

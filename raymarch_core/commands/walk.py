"""``raymarch`` with no command: the walk through the lessons, rendering their scenes."""

from __future__ import annotations

import argparse

from ..paths import SCENES
from .common import UsageError, lesson_scenes, load, parse_overrides, render_timed


def run_default(args: argparse.Namespace) -> int:
    """The walk through the lessons, in order: each lesson's scenes rendered into out/."""
    from ..extras import need

    need("images", command="raymarch (the walk through the lessons, written as PNG)")
    from ..course.lessons import LESSONS
    from ..files import check_output_dir
    from ..image import write_frame

    out = check_output_dir(args.out)
    if not lesson_scenes():
        raise UsageError(f"no lesson scenes found under {SCENES}")
    print(f"The ray-marching workbook: {len(LESSONS)} lessons, rendered by the reference marcher into {out}/")
    total = 0.0
    seed = {"scenes": 0, "seconds": 0.0}  # lessons 1 to 5, the seed's: their speed goals are theirs alone
    overrides = parse_overrides([], args.size)
    for lesson in LESSONS:
        print(f"\nLesson {lesson.number}: {lesson.heading}")
        print(f"  read {lesson.readme}; try: raymarch lesson {lesson.number} --check")
        print(f"  {'scene':<34} {'size':>9} {'time':>8} {'px/s':>9}")
        for path in lesson.scenes:
            scene = load(str(path), overrides)
            frame, seconds = render_timed(scene, args.workers, None, label=path.stem)
            target = out / path.parent.name / (path.stem + ".png")
            target.parent.mkdir(parents=True, exist_ok=True)
            write_frame(frame, target)
            total += seconds
            if lesson.from_seed:
                seed["scenes"] += 1
                seed["seconds"] += seconds
            name = f"{path.parent.name}/{path.stem}"
            rate = frame.width * frame.height / seconds
            print(f"  {name:<34} {frame.width:>4}x{frame.height:<4} {seconds:>7.2f}s {rate:>9,.0f}")
    beyond = len(lesson_scenes()) - seed["scenes"]
    print(f"\n{len(lesson_scenes())} scenes in {total:.2f} s: the seed's lessons' {seed['scenes']} in "
          f"{seed['seconds']:.2f} s, the lessons beyond it {beyond} in {total - seed['seconds']:.2f} s. Next: raymarch "
          "preview SCENE, raymarch lesson N, raymarch workbook -o out/workbook")
    return 0

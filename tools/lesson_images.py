"""Re-render the pictures of the lesson READMEs: reference, GLSL and their difference.

    python tools/lesson_images.py [--size 160x120]

For every scene of scenes/lessonN/ compares the reference with gl (the library's
compare_with_gl, what `raymarch compare` runs) into lessons/0N_*/images/SCENE/
(reference.png, gl.png, diff.png); then draws the lessons' diagrams
(lessons/0N_*/images/diagram-*.png, course/diagrams.py) and the "what goes wrong" pairs.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from raymarch_core.commands.common import load, parse_overrides
from raymarch_core.commands.compare import compare_with_gl
from raymarch_core.paths import LESSONS, SCENES


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", default="160x120")
    args = parser.parse_args()
    failed = False
    for lesson in sorted(LESSONS.glob("0*_*")):
        for path in sorted((SCENES / f"lesson{lesson.name[1]}").glob("*.toml")):
            scene = load(str(path), parse_overrides([], args.size))
            failed |= not compare_with_gl(scene, str(path), lesson / "images" / path.stem)
    from raymarch_core.course.diagrams import draw
    from raymarch_core.course.mistakes import what_goes_wrong

    draw(LESSONS)
    for line in what_goes_wrong(LESSONS):
        print(line)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())

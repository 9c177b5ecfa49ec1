"""Re-render the pictures of the lesson READMEs: reference, GLSL and their difference.

    python tools/lesson_images.py [--size 160x120]

For every scene of scenes/lessonN/ runs `raymarch compare` into
lessons/0N_*/images/SCENE/ (reference.png, gl.png, diff.png).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from raymarch_core.cli import main as raymarch  # noqa: E402


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", default="160x120")
    args = parser.parse_args()
    failed = 0
    for lesson in sorted((ROOT / "lessons").glob("0*_*")):
        for scene in sorted((ROOT / "scenes" / f"lesson{lesson.name[1]}").glob("*.toml")):
            failed |= raymarch(["compare", str(scene), "--size", args.size, "-o", str(lesson / "images" / scene.stem)])
    return failed


if __name__ == "__main__":
    sys.exit(main())

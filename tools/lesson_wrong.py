"""The pictures of the lessons' "What goes wrong" sections, and the figures beside them.

    python tools/lesson_wrong.py

Each case renders a lesson scene the right way and a wrong way (with the reference
marcher, at 160x120), writes both side by side into lessons/0N_*/images/wrong-*.png
and prints the measured difference (raymarch_core/course/lessons.py, what_goes_wrong).
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from raymarch_core.course.lessons import what_goes_wrong

if __name__ == "__main__":
    print("\n".join(what_goes_wrong()))

"""The exercises of the six lessons, in the lessons' order: each module is one lesson's
functions, their named cases and the beginner's mistakes the grader recognises.

``EXERCISES[n]`` is lesson n's list, in the order the lesson teaches them.
"""

from __future__ import annotations

from ..grading import Exercise
from . import lesson1, lesson2, lesson3, lesson4, lesson5, lesson6

EXERCISES: dict[int, list[Exercise]] = {
    1: lesson1.EXERCISES,
    2: lesson2.EXERCISES,
    3: lesson3.EXERCISES,
    4: lesson4.EXERCISES,
    5: lesson5.EXERCISES,
    6: lesson6.EXERCISES,
}


def exercise(name: str) -> Exercise:
    """The exercise of that function name, whichever lesson it is in."""
    for exercises in EXERCISES.values():
        for ex in exercises:
            if ex.name == name:
                return ex
    raise KeyError(name)

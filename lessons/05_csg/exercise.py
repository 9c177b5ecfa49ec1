"""Lesson 5 exercise: CSG on distances.

Check them with:  raymarch lesson 5 --check
"""


def union(a, b):
    """The distance to the union of two solids at distances a and b."""
    raise NotImplementedError


def intersection(a, b):
    raise NotImplementedError


def difference(a, b):
    """The first solid with the second carved out."""
    raise NotImplementedError

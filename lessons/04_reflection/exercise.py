"""Lesson 4 exercise: the mirror direction.

Check it with:  raymarch lesson 4 --check
"""


def reflect(d, n):
    """The direction d reflected by a mirror of unit normal n."""
    raise NotImplementedError

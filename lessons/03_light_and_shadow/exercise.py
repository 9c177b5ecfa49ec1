"""Lesson 3 exercise: the normal, by central differences.

Check it with:  raymarch lesson 3 --check
"""


def estimate_normal(sdf, p, h):
    """The unit normal at p: the normalised central-difference gradient of sdf, step h."""
    raise NotImplementedError

"""Lesson 2 exercise: the SDFs of a sphere and of a box.

Check them with:  raymarch lesson 2 --check
"""

import math  # noqa: F401 - you will want math.sqrt


def sdf_sphere(p, center, radius):
    """The signed distance from point p to the sphere: |p - c| - r."""
    raise NotImplementedError


def sdf_box(p, center, half_size):
    """The signed distance from p to the box of half-sizes b centred at c (exact, also inside)."""
    raise NotImplementedError
